"""The loop rate as a parameter (issue 24, item 2): designed and flown at 100 Hz beside the
paper's 50 Hz."""

from __future__ import annotations

import json

import control as ct
import numpy as np
import pytest

from ifs_testbed.cli import main
from ifs_testbed.condition import NOMINAL
from ifs_testbed.controllers import exact as xc
from ifs_testbed.errors import DesignFileError
from ifs_testbed.flight import fly
from ifs_testbed.flightspec import FlightSpec
from ifs_testbed.signals import LON_COMMANDS, LON_MATCHED
from ifs_testbed.synthesis import exact
from ifs_testbed.targets import load_target

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def design_100(tmp_path_factory):
    from ifs_testbed.design import design, load_design, save_design

    path = save_design(design(NOMINAL, dt=0.01), tmp_path_factory.mktemp("d100") / "d.json")
    return path, load_design(path)


def test_a_design_at_100_hz_is_verified_at_100_hz(design_100):
    path, d = design_100
    assert d.dt == 0.01
    for name in ("longitudinal", "lateral"):
        a = d.axis(name)
        assert a.inverse_discrete.dt == 0.01 and d.feedback[name].K.dt == 0.01
        assert a.gamma < 1.0 and a.gamma_discrete < 1.0, name  # Definition 1 as flown
    raw = json.loads(path.read_text())
    assert raw["lateral"]["inverse_discrete"]["dt"] == 0.01
    with pytest.raises(DesignFileError, match="made for a 100 Hz loop and this flight asks 50"):
        fly(FlightSpec("b747", "turn", duration_s=1.0), d)


def _pitch_delay(design, target, dt: float) -> float:
    """Linear delay of θ per elevator against the raw target, exact + minimal filter, at dt."""
    G = design.longitudinal.plant
    pilot = exact.minimal_filter(target, design.plants, 0.005)  # one τ at both rates
    chain = xc.exact_axis_chain(target.longitudinal, G, LON_MATCHED, LON_COMMANDS,
                                "longitudinal", dt, pilot)
    omega = np.linspace(1.0, 8.0, 50)
    host = ct.frequency_response(exact.flown_axis(G, chain, LON_MATCHED, dt)[
        "host_theta_deg", "pilot_elevator"], omega).complex.ravel()
    ta = target.longitudinal
    ref = ct.frequency_response(ta[list(ta.output_labels).index("theta_deg"),
                                   list(ta.input_labels).index("elevator")], omega).complex.ravel()
    return exact.equivalent_delay(omega, np.degrees(np.unwrap(np.angle(host / ref))))


def test_100_hz_halves_the_hold(design_100, session_design):
    """The 50 Hz hold of the pilot input is the floor of the added delay; at 100 Hz it is half
    (about 5 ms less), the filter's share unchanged."""
    target = load_target("b747")
    d50 = _pitch_delay(session_design, target, 0.02)
    d100 = _pitch_delay(design_100[1], target, 0.01)
    assert 0.003 <= d50 - d100 <= 0.008, (d50, d100)


def test_the_minimal_filter_is_chosen_at_the_loops_rate(design_100, session_design):
    """The stick's τ is the shortest of the grid that keeps the host within 0.2 dB of its model
    as flown at the design's rate: 5 ms at 50 Hz, 1 ms at 100 Hz, where the hold is half; the
    next shorter grid point at 50 Hz is beyond the bound, and the power lever keeps its 10 ms."""
    target = load_target("b747")
    p50 = xc.minimal_filter_as_flown(target, session_design.plants, 0.02)
    p100 = xc.minimal_filter_as_flown(target, design_100[1].plants, 0.01)
    assert (p50.tau_s, p100.tau_s) == (0.005, 0.001)
    assert p50.tau("throttle") == p100.tau("throttle") == 0.010
    for pilot, d, dt in ((p50, session_design, 0.02), (p100, design_100[1], 0.01)):
        assert xc.model_gain_error_db(target, d.plants, pilot, dt) <= xc.MODEL_GAIN_DB_MAX
    shorter = exact.minimal_filter(target, session_design.plants, 0.0025)
    assert xc.model_gain_error_db(target, session_design.plants, shorter, 0.02) > 0.2


def test_the_best_configuration_flies_at_100_hz(design_100, tmp_path, capsys):
    path, d = design_100
    r = fly(FlightSpec("b747", "elevator-doublet", feedforward="exact", feedback="2dof",
                       pilot_filter="minimal", rate_hz=100.0), d)
    assert len(r.history) == 3001 and r.history["t"].iloc[1] == pytest.approx(0.01)
    assert r.info["n_sub"] == 3 and not r.saturation
    v = r.metrics["variables"]
    assert max(v[x]["nrmse_target"] for x in ("u", "w", "theta_deg")) <= 0.01
    out = tmp_path / "run"
    rc = main(["fly", "--target", "jetstar", "--scenario", "rudder-doublet", "--design",
               str(path), "--rate-hz", "100", "--duration", "4", "--no-plots", "--out",
               str(out)])
    assert rc == 0
    summary = json.loads((out / "metrics.json").read_text())
    assert summary["info"]["n_sub"] == 3 and len(summary["variables"]) > 0
