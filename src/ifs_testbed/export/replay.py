"""The bit comparison (issue 26): a flight's logged inputs through the exported step, against the
commands the Python controller logged, and the Python controller stepped on any inputs.

:func:`history_inputs` reads the step's inputs from a time history (a ``FlightResult.history``
or a ``timeseries.csv``) in the manifest's order; :func:`python_commands` runs the Python
controller itself (the chain stepped, (11)–(12), K) on the same rows; :func:`deviations`
measures the difference of each column against that column's peak.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from .contract import ExportedController, ExportError


def history_inputs(history, ec: ExportedController) -> np.ndarray:
    """The step's inputs, N × inputs, from the columns of ``history`` (a DataFrame or a mapping
    of column → array) named in ``ec.inputs``; a missing column is a one-line error."""
    missing = [s.column for s in ec.inputs if s.column not in history]
    if missing:
        raise ExportError(f"the time history has no column(s) {', '.join(missing)} for the "
                          "exported step's inputs")
    return np.column_stack([np.asarray(history[s.column], dtype=float) for s in ec.inputs])


def python_commands(flight_ctl, tp, limits, inputs: np.ndarray,
                    ec: ExportedController) -> tuple[np.ndarray, list]:
    """The Python controller on ``inputs`` (rows in ``ec.inputs`` order): the chain stepped
    (:meth:`~ifs_testbed.controllers.chain.ModelMatchingController.simulate`), trim added, then
    the configuration's sampled laws in turn (as ``FlightController.law`` chains them) with the
    host's absolute measurements rebuilt from the ``host_*`` deviations. Returns the N × 5
    commands (``cmd_*`` order) and the laws as flown (their state after the last row)."""
    from ..controllers.base import FlightContext
    from ..signals import DEG_PER_RAD

    npil = ec.n_pilot
    cmds, model = flight_ctl.chain.simulate(inputs[:, :npil])
    trim_cmd = np.asarray(ec.trim_commands)
    context = FlightContext(trim=tp, trim_commands=trim_cmd, model=model,
                            model_names=flight_ctl.chain.model_names, limits=limits)
    laws = [make(flight_ctl.design, context) for make in flight_ctl.laws]
    u0, w0, th0 = ec.trim_host
    out = np.empty((len(inputs), 5))
    for k, (c, row) in enumerate(zip((cmds + trim_cmd).tolist(), inputs[:, npil:].tolist(),
                                     strict=True)):
        du, dw, dth, v, phi = row
        y = (u0 + du, w0 + dw, th0 + dth / DEG_PER_RAD, v, phi / DEG_PER_RAD, 0.0)
        for law in laws:
            c = law(k, c, y)
        out[k] = c
    return out, laws


def deviations(reference: Mapping, got: np.ndarray, columns) -> dict[str, float]:
    """Per column: max |got − reference| over the rows, divided by the column's peak
    |reference| (the absolute difference where the peak is 0)."""
    out = {}
    for j, name in enumerate(columns):
        ref = np.asarray(reference[name], dtype=float)
        peak = float(np.max(np.abs(ref))) if len(ref) else 0.0
        diff = float(np.max(np.abs(got[:, j] - ref))) if len(ref) else 0.0
        out[name] = diff / peak if peak > 0 else diff
        if not math.isfinite(out[name]):
            out[name] = math.inf
    return out
