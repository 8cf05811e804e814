"""A configuration built as ``flight.fly`` builds it, for ``ifs-testbed export``: target and
design loaded and checked (aircraft, loop rate), host trimmed, controller built, then taken apart
(:func:`~.contract.exported_controller`)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from types import SimpleNamespace

from ..signals import DT
from .contract import ExportedController, exported_controller


def for_configuration(target, design, feedforward: str, feedback: str, condition=None,
                      pilot_filter: str | None = None, rate_hz: float | None = None,
                      ) -> ExportedController:
    """Build the configuration as ``flight.fly`` would (target and design loaded and checked,
    host trimmed at ``condition``) and take it apart; ``design`` is a loaded design or a path."""
    from .. import controllers, flight, paths
    from ..condition import NOMINAL
    from ..host import MODEL, aircraft_sha256
    from ..names import DEFAULT_PILOT_FILTER
    from ..saturation import actuator_limits

    condition = condition or NOMINAL
    pilot_filter = pilot_filter or DEFAULT_PILOT_FILTER
    target = flight._as_target(target)
    d = flight._as_design(design, 1.0 / rate_hz if rate_hz else DT)
    sha = aircraft_sha256()
    flight.check_design_aircraft(d, sha)
    dt = 1.0 / rate_hz if rate_hz else d.dt
    flight.check_design_rate(d, SimpleNamespace(dt=dt, rate_hz=1.0 / dt))
    tp = flight._trimmed(condition, sha)
    flight_ctl = controllers.build(target, d, feedforward, feedback, host_alpha0_rad=tp.alpha_rad,
                                   pilot_filter=pilot_filter, dt=dt)
    limits = actuator_limits(paths.aircraft_root() / MODEL / f"{MODEL}.xml")
    meta = {"target": target.name, "target_sha256": getattr(target, "sha256", ""),
            "feedforward": feedforward, "feedback": feedback, "pilot_filter": pilot_filter,
            "condition": condition.to_dict(), "aircraft_sha256": sha,
            "design_sha256": design_sha256(design, d)}
    return exported_controller(flight_ctl, tp, limits, meta)


def design_sha256(design, loaded) -> str:
    """SHA-256 of the design file's bytes, or of the loaded design's JSON form."""
    if isinstance(design, (str, Path)):
        return hashlib.sha256(Path(design).read_bytes()).hexdigest()
    return hashlib.sha256(json.dumps(loaded.to_dict(), sort_keys=True,
                                     default=str).encode()).hexdigest()
