"""The qualification tests (issue 24): the fit on known answers and on the targets' published
modes, the tolerance logic, and the study through the campaign."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from ifs_testbed.analysis import qualification as Q  # noqa: N812
from ifs_testbed.model import target_response
from ifs_testbed.signals import DT
from ifs_testbed.targets import load_target

ROLES = ("elevator", "throttle", "aileron", "rudder")


@pytest.mark.parametrize("sigma", [0.05, -0.02])
def test_the_oscillation_fit_finds_a_known_answer(sigma):
    t = np.arange(0.0, 60.0, DT)
    w = 0.7
    x = 2.0 * np.exp(-sigma * t) * np.cos(w * t + 0.3) + 0.1
    osc = Q.oscillation(t, x)
    assert osc.period_s == pytest.approx(2 * math.pi / w, rel=1e-6)
    assert osc.zeta == pytest.approx(sigma / math.hypot(sigma, w), rel=1e-5)
    assert osc.time_to_half_s == pytest.approx(math.log(2) / sigma, rel=1e-5)  # < 0: doubles


@pytest.mark.parametrize("name", ["b747", "jetstar"])
def test_the_fit_reads_the_targets_published_modes(name):
    """The target's own linear response to an elevator pulse and a rudder doublet: the fitted
    phugoid and Dutch roll agree with the eigenvalues of the target's model (modes.py)."""
    target = load_target(name)
    modes = {m: mode for _, m, mode in target.named_modes()}
    t = np.arange(0.0, 200.0, DT)
    p = np.zeros((len(t), 4))
    p[(t >= 2.0) & (t < 4.0), 0] = 0.01
    p[(t >= 2.0) & (t < 3.0), 3] = 0.02
    p[(t >= 3.0) & (t < 4.0), 3] = -0.02
    y = target_response(target, p, ROLES, DT, ("u", "v"))
    for signal, mode, start in (("u", "phugoid", 20.0), ("v", "Dutch roll", 10.0)):
        keep = t >= start
        osc = Q.oscillation(t[keep], y[signal][keep])
        assert osc.period_s == pytest.approx(modes[mode].period_s, rel=0.01), (signal, mode)
        assert osc.zeta == pytest.approx(modes[mode].zeta, abs=0.005), (signal, mode)


def _history(t, host_phi, target_phi):
    return pd.DataFrame({"t": t, "host_phi_deg": host_phi, "target_phi_deg": target_phi})


def test_the_tolerances_are_the_regulations():
    """2.d.2 passes within ±2 °/s or ±10 %, and fails beyond both; the transport delay counts
    from the pilot's first input."""
    t = np.arange(0.0, 10.0, DT)
    target = 10.0 * np.sin(0.5 * t)  # peak roll rate 5 °/s
    near = target + 1.5 * np.sin(0.5 * t) / 0.5 * 0.9  # roll-rate error ≤ 1.35 °/s
    far = target + 3.0 * np.sin(0.5 * t) / 0.5  # roll-rate error 3 °/s > max(2, 0.5)
    assert Q.roll_rate(_history(t, near, target), DT)[0]["pass"]
    assert not Q.roll_rate(_history(t, far, target), DT)[0]["pass"]
    pilot = np.where(t >= 1.0, 1.0, 0.0)
    h = pd.DataFrame({"t": t, "pilot_elevator": pilot,
                      "target_theta_deg": np.where(t >= 1.0, t - 1.0, 0.0),
                      "host_theta_deg": np.where(t >= 1.2, t - 1.2, 0.0)})
    row = Q.transport_delay(h, "elevator", "theta_deg")[0]
    assert row["host_value"] == pytest.approx(0.2, abs=DT / 2) and not row["pass"]


@pytest.mark.slow
def test_the_study_passes_the_best_configuration_and_says_what_the_papers_fails(campaign_dir):
    from ifs_testbed.campaign import Studies, run_campaign

    for ff, fb, pf in (("exact", "2dof", "minimal"), ("lmi", "none", "paper")):
        out = campaign_dir(f"{ff}-{pf}")  # the session's nominal design, not designed again
        run_campaign(out, workers=2, targets=["b747"], scenarios=["elevator-doublet"],
                     progress=False, feedforwards=(ff,), feedbacks=(fb,), pilot_filter=pf,
                     studies=Studies(fidelity=False, qualification=True))
        table = pd.read_csv(out / "qualification.csv")
        assert set(table["target"]) == {"b747"}  # the aircraft, not a test's value
        assert {"host_value", "target_value"} <= set(table.columns)
        assert set(table["entry"]) == {"2.c.9", "2.c.10", "2.d.2", "2.d.7", "transport delay"}
        failed = set(table.loc[~table["pass"], "entry"])
        report = (out / "report.md").read_text()
        assert "## Qualification" in report and "1-1-14 edition" in report
        if pf == "minimal":
            assert failed == set()
        else:  # every Table A2A entry passes; the filter's ~0.14 s fails our delay test
            assert failed == {"transport delay"}
            delays = table.loc[table["entry"] == "transport delay", "host_value"]
            assert (delays > Q.TRANSPORT_DELAY_S).all()
