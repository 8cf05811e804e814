"""The reference in turbulence (issue 25): the target's gust response, and the host's suppressed.

With ``--gust-response target`` the host flies what the target would do in the air it meets.
The gust g that the host measures (:func:`ifs_testbed.airdata.gust_estimate`, body axes) drives,
besides the pilot's exosystem (X1), a second one per axis:

    ż = F z + G_g g:  a lag filter 1/(τ_c s + 1)^r on each gust component c, then the target
                      driven by its point gust B_g,t·R·g_f (pointgust.py; R takes the host's
                      body axes into the target's), with Δh;
    y_model,g = H z   (the target's response to the filtered gust: the reference's increment)

and the host's own point gust B_g,h·g_f (its linearization, :mod:`ifs_testbed.linearize`) is a
disturbance of G, known from z. The regulator equations take it as such,

    Π F = A Π + B Γ + B_g,h C_f,   C Π + D Γ = H                                  (X2g)

and the zero dynamics and the direct term follow as for the pilot (:mod:`.exact`, (X3)): with
u_ref,g = Γz + Wη (+ D_g g), d/dt(x − Πz − Vη) = A(x − Πz − Vη) − (Π G_g + V M) g, so the host's
response to the filtered gust is cancelled and the target's put in its place. The filter exists
because the gust is not known ahead: (X2g) needs its derivatives, as many as the host's
structure (longitudinally the gust enters u̇ directly, and the power lever reaches u through three
integrations: 3rd order; laterally 2nd). What the filter leaves (the gust above 1/τ, and the
gust's own direct effect on the host) is for the feedback (``--feedback 2dof``), which tracks the
gust-augmented reference.

Only the translational gust (u_g, w_g, v_g) drives the target: its point gust has no rotary
input. A real target would respond to the rotary gust too (its p_g mostly in roll); the host's
own response to the rotary gust is suppressed when the rotary gust is measured (``rotary``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import control as ct
import numpy as np
import scipy.linalg

from ..errors import RegulatorError
from ..model import pilot_filter, with_height
from ..pointgust import GUSTS, TRANSLATIONAL, in_target_axes
from ..signals import AXES, LAT_COMMANDS, LAT_MATCHED, LON_COMMANDS, LON_MATCHED
from .exact import (
    ExactAxis,
    check_resonance,
    check_square_invertible,
    pilot_terms,
    regulator,
    zero_dynamics,
)

GUST_TAU_S = {"u": 0.05, "w": 0.10, "q": 0.05, "v": 0.035, "p": 0.035, "r": 0.035}
"""The gust filter's time constant per component, s: the feasibility study's of issue 25 (w_g's
0.10 s keeps the power lever's rate near 110 mm/s of its 200 mm/s limit; 0.05 s asks ~300)."""
GUST_ORDERS = {"longitudinal": 3, "lateral": 2}
"""The gust filter's order per axis: the lowest that (X2g) admits (module docstring)."""


@dataclass(frozen=True)
class GustFilter:
    """1/(τ_c s + 1)^r on each measured gust component c; ``rotary`` False measures the
    translational gust only (the host's response to the rotary gust is then left to the
    feedback)."""

    tau_s: Mapping[str, float] = field(default_factory=lambda: dict(GUST_TAU_S))
    orders: Mapping[str, int] = field(default_factory=lambda: dict(GUST_ORDERS))
    rotary: bool = True

    def components(self, axis: str) -> tuple[str, ...]:
        return GUSTS[axis] if self.rotary else TRANSLATIONAL[axis]

    def describe(self) -> dict:
        return {"tau_s": dict(self.tau_s), "orders": dict(self.orders), "rotary": self.rotary}


def _lag_filter(gust: GustFilter, axis: str) -> ct.StateSpace:
    comps = gust.components(axis)
    filters = [pilot_filter([c], gust.tau_s[c], gust.orders[axis]) for c in comps]
    return ct.append(*filters) if len(filters) > 1 else filters[0]


def gust_axis(target_axis: ct.StateSpace, Bg_target: np.ndarray, G: ct.StateSpace,
              Bg_host: np.ndarray, axis: str, gust: GustFilter) -> ExactAxis:
    """(X2g)–(X3g) for one axis (module docstring): the continuous reference from the measured
    gust to the command deviations and the model's increments. ``target_axis``: outputs in the
    host's frame; ``Bg_target``: its point gust for a host-axis gust (columns
    ``TRANSLATIONAL[axis]``); ``Bg_host``: G's (columns ``GUSTS[axis]``,
    ``plant.Plants.gust_input``). States: the filter's, the target's (and Δh), then η."""
    matched, commands = ((LON_MATCHED, LON_COMMANDS) if axis == "longitudinal"
                         else (LAT_MATCHED, LAT_COMMANDS))
    label = f"{axis} gust"
    check_square_invertible(G, label)
    comps = gust.components(axis)
    targ = with_height(target_axis)
    outs = list(targ.output_labels)
    At, Ct = np.asarray(targ.A, dtype=float), np.asarray(targ.C, dtype=float)
    Bt = np.zeros((targ.nstates, len(comps)))  # the target's point gust; no rotary input
    for j, c in enumerate(TRANSLATIONAL[axis]):
        if c in comps:
            Bt[: Bg_target.shape[0], comps.index(c)] = Bg_target[:, j]
    Lam, V, W = zero_dynamics(G, label)
    zeros = np.linalg.eigvals(Lam) if Lam.size else np.zeros(0)
    filt = _lag_filter(gust, axis)
    Ff, Bf, Cf = (np.asarray(X, dtype=float) for X in (filt.A, filt.B, filt.C))
    check_resonance(zeros, {"gust filter": np.array([-1.0 / gust.tau_s[c] for c in comps]),
                            f"target {axis}": np.linalg.eigvals(np.asarray(target_axis.A))},
                    label)
    # (X2t) the target's states, driven by the raw gust: Δh drives no matched output.
    keep = [i for i, x in enumerate(targ.state_labels) if x != "dh"]
    Hm = Ct[[outs.index(y) for y in matched]]
    Pi_t = np.zeros((G.nstates, targ.nstates))
    Gam_t = np.zeros((G.ninputs, targ.nstates))
    Pi_t[:, keep], Gam_t[:, keep] = regulator(G, At[np.ix_(keep, keep)], Hm[:, keep])
    # (X2f) what the host's own gust response does not supply, from the filtered gust.
    Bh = np.asarray(Bg_host, dtype=float)[:, [GUSTS[axis].index(c) for c in comps]]
    delta = Bh - Pi_t @ Bt
    Pi_f, Gam_f = regulator(G, Ff, np.zeros((G.noutputs, Ff.shape[0])), delta @ Cf)
    try:
        M, Dg = pilot_terms(G, V, Pi_f @ Bf, Pi_f, Bf, label, gust.orders[axis])
    except RegulatorError as exc:
        raise RegulatorError(str(exc).replace("pilot input", "gust").replace(
            "pilot filter", "gust filter")) from None
    nf, nt, nz = Ff.shape[0], targ.nstates, Lam.shape[0]
    Fa = scipy.linalg.block_diag(Ff, At, Lam)
    Ga = np.vstack([Bf, Bt, M])
    Cu = np.hstack([Gam_f, Gam_t, W])
    Cy = np.hstack([np.zeros((len(outs), nf)), Ct, np.zeros((len(outs), nz))])
    ref = ct.ss(Fa, Ga, np.vstack([Cu, Cy]), np.vstack([Dg, np.zeros((len(outs), len(comps)))]),
                inputs=[f"gust_{c}" for c in comps],
                outputs=[*commands, *(f"model_{y}" for y in outs)],
                states=[*(f"gustfilter_{c}_{k}" for c in comps for k in range(gust.orders[axis])),
                        *(f"target_{x}" for x in targ.state_labels),
                        *(f"eta{k}" for k in range(nz))],
                name=f"{axis}_gust_reference")
    exo = ct.ss(Fa[: nf + nt, : nf + nt], Ga[: nf + nt], Cy[:, : nf + nt],
                np.zeros((len(outs), len(comps))), inputs=list(ref.input_labels),
                outputs=[f"model_{y}" for y in outs], states=list(ref.state_labels)[: nf + nt],
                name=f"{axis}_gust_exosystem")
    return ExactAxis(label, exo, np.hstack([Pi_f, Pi_t]), np.hstack([Gam_f, Gam_t]), V, W, Lam,
                     M, ref)


def target_gust_inputs(target, alpha0_host_rad: float) -> dict[str, np.ndarray]:
    """Per axis the target's point gust B_g for a gust in the HOST's body axes (columns
    ``TRANSLATIONAL[axis]``): ``Target.gust_input`` rotated by α0_t − α0_h longitudinally."""
    from ..frames import target_alpha0

    R = in_target_axes(target_alpha0(target), alpha0_host_rad)
    return {"longitudinal": target.gust_input("longitudinal") @ R,
            "lateral": target.gust_input("lateral")}


def gust_references(target_host_frame, Bg_target: Mapping[str, np.ndarray], plants,
                    gust: GustFilter) -> dict[str, ExactAxis]:
    """Both axes' :func:`gust_axis` (``plants``: ``plant.Plants`` with a gust model)."""
    return {axis: gust_axis(getattr(target_host_frame, axis), Bg_target[axis],
                            getattr(plants, axis), plants.gust_input(axis), axis, gust)
            for axis in AXES}


__all__: Sequence[str] = ("GUST_ORDERS", "GUST_TAU_S", "GustFilter", "gust_axis",
                          "gust_references", "target_gust_inputs")
