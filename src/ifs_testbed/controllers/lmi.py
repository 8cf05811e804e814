"""The paper's feedforward (section III), at 50 Hz: pilot filter → target → right inverse Ḡ.

Per axis: pilot inputs → filter 1/(0.03s+1)³ on each input (ZOH, 0.02 s) → target model M
(ZOH, 0.02 s) → model outputs y_m (u, w, θ_deg; v, φ_deg) → right inverse Ḡ (Tustin, 0.02 s, from
the design) → host commands (deviations from the host's trim). The three discrete blocks are
joined by python-control ``interconnect`` into one discrete ``StateSpace`` per axis, the two axes
by :func:`~ifs_testbed.controllers.chain.combine`.
"""

from __future__ import annotations

from collections.abc import Sequence

import control as ct

from ..errors import DesignFileError
from ..model import PAPER_FILTER, PilotFilter, check_target_axis, relabel, with_height
from ..signals import DT, LAT_COMMANDS, LAT_MATCHED, LON_COMMANDS, LON_MATCHED
from .chain import combine


def _check_inverse(inv: ct.StateSpace, n_in: int, n_out: int, dt: float, label: str) -> None:
    if inv.ninputs != n_in or inv.noutputs != n_out:
        raise DesignFileError(
            f"{label} inverse_discrete is {inv.noutputs}x{inv.ninputs} (outputs x inputs), "
            f"expected {n_out}x{n_in}"
        )
    if not inv.isdtime(strict=True) or abs(float(inv.dt) - dt) > 1e-12:
        raise DesignFileError(f"{label} inverse_discrete has dt = {inv.dt}, expected {dt} s")


def axis_chain(
    target_axis: ct.StateSpace,
    inverse_discrete: ct.StateSpace,
    matched: Sequence[str],
    commands: Sequence[str],
    label: str,
    dt: float = DT,
    pilot: PilotFilter = PAPER_FILTER,
) -> ct.StateSpace:
    """One axis: filter (ZOH) → target (ZOH, with Δh) → Ḡ (Tustin), as one discrete system; the
    filter is ``pilot``'s (the paper's 1/(0.03s+1)³ by default).

    Inputs ``pilot_<role>`` (the target's input roles, in order); outputs the host command
    deviations ``commands`` then every model output as ``model_<name>`` (including ``model_dh`` if
    the target has ``hdot``).
    """
    check_target_axis(target_axis, matched, label)
    _check_inverse(inverse_discrete, len(matched), len(commands), dt, label)
    roles = list(target_axis.input_labels)
    filt = pilot.block(roles, label)
    filt_d = ct.sample_system(filt, dt, method="zoh", name="filter")
    targ = with_height(target_axis)
    model_names = [f"model_{y}" for y in targ.output_labels]
    targ_d = relabel(
        ct.sample_system(targ, dt, method="zoh"),
        [f"filt_{r}" for r in roles], model_names, "target_x", "target",
    )
    inv_d = relabel(
        inverse_discrete, [f"model_{y}" for y in matched], list(commands), "inverse_x", "inverse"
    )
    chain = ct.interconnect(
        [filt_d, targ_d, inv_d],
        inplist=[f"pilot_{r}" for r in roles],
        outlist=[*commands, *model_names],
        inputs=[f"pilot_{r}" for r in roles],
        outputs=[*commands, *model_names],
    )
    states = [
        *filt_d.state_labels,
        *(f"target_{x}" for x in targ.state_labels),
        *(f"inverse_x{k}" for k in range(inv_d.nstates)),
    ]
    return ct.ss(chain.A, chain.B, chain.C, chain.D, dt, inputs=chain.input_labels,
                 outputs=chain.output_labels, states=states, name=f"{label}_chain")


def continuous_axis_chain(
    target_axis: ct.StateSpace,
    inverse: ct.StateSpace,
    matched: Sequence[str],
    commands: Sequence[str],
    label: str,
    pilot: PilotFilter = PAPER_FILTER,
) -> ct.StateSpace:
    """The continuous counterpart of :func:`axis_chain` (for checks): F(s) → M(s) → Ḡ(s)."""
    roles = list(target_axis.input_labels)
    targ = with_height(target_axis)
    model_names = [f"model_{y}" for y in targ.output_labels]
    targ_c = relabel(targ, [f"filt_{r}" for r in roles], model_names, "target_x", "target")
    inv_c = relabel(
        inverse, [f"model_{y}" for y in matched], list(commands), "inverse_x", "inverse"
    )
    return ct.interconnect(
        [pilot.block(roles, label), targ_c, inv_c],
        inplist=[f"pilot_{r}" for r in roles],
        outlist=[*commands, *model_names],
        inputs=[f"pilot_{r}" for r in roles],
        outputs=[*commands, *model_names],
        name=f"{label}_chain_continuous",
    )


def lmi_chain(target, design, pilot: PilotFilter = PAPER_FILTER, dt: float = DT) -> ct.StateSpace:
    """Both axes of the paper's chain for a ``targets.Target`` and a ``design.Design`` (its
    ``inverse_discrete``), joined by :func:`~ifs_testbed.controllers.chain.combine`."""
    lon = axis_chain(target.longitudinal, design.longitudinal.inverse_discrete,
                     LON_MATCHED, LON_COMMANDS, "longitudinal", dt, pilot)
    lat = axis_chain(target.lateral, design.lateral.inverse_discrete,
                     LAT_MATCHED, LAT_COMMANDS, "lateral", dt, pilot)
    return combine(lon, lat)
