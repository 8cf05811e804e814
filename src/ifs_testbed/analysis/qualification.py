"""Qualification tests in the form of a ground simulator's objective tests (issue 24): the host
against the target itself, with the tolerances of 14 CFR Part 60.

Source: 14 CFR Part 60, Appendix A, Table A2A (Full Flight Simulator objective tests), the
1–1–14 edition of 14 CFR Ch. I: entries 2.c.9 (phugoid dynamics), 2.c.10 (short period
dynamics), 2.d.2 (roll response, rate) and 2.d.7 (Dutch roll, yaw damper off). The transport
delay test is our own, in the same form (below, :data:`TRANSPORT_DELAY_S`).

How an in-flight simulator's test differs from a ground simulator's: the validation data are
the target's own response to the same pilot input (the ``target_*`` columns: the target's linear
model on the raw pilot input), not flight-test data of the airplane; the "simulator" is the host
in flight, flown at its own condition, so only the motion the controller reproduces is compared
(there are no control forces, the host's cockpit controls are not the target's); and each test
is one recorded manoeuvre of each configuration, not a set of airplane flight conditions.

Pure: plain arrays and time histories in, plain data out.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from scipy.optimize import curve_fit

from ..signals import DEG_PER_RAD

G0 = 9.80665
SOURCE = ("14 CFR Part 60, Appendix A, Table A2A (Full Flight Simulator objective tests), "
          "14 CFR Ch. I, 1-1-14 edition")
TRANSPORT_DELAY_S = 0.100
"""Our transport-delay test's bound, s: the host's first response to a pilot input may come at
most this much after the target's. 100 ms is the strictest figure of Part 60's transport-delay
entries that we could read (Appendix C, helicopters, 1-1-19 edition: "100 ms (or less) after
controller movement"); the airplane entry of Appendix A was not in the text available here."""
FIRST_RESPONSE = 0.05
"""A response has begun when it exceeds this fraction of the target's peak (transport delay
test; the same level for host and target)."""


@dataclass(frozen=True)
class Oscillation:
    """A damped oscillation A·e^(−σt)·cos(ω_d t + φ) + c fitted to a free response."""

    period_s: float
    zeta: float
    sigma: float
    omega_d: float
    phase: float

    @property
    def time_to_half_s(self) -> float:
        """Time to half amplitude (σ > 0) or to double amplitude (σ < 0, returned negative)."""
        return math.log(2.0) / self.sigma if self.sigma else math.inf


def oscillation(t: np.ndarray, x: np.ndarray) -> Oscillation:
    """Least-squares fit (``scipy.optimize.curve_fit``) of a damped sinusoid to ``x(t)``, started
    from the dominant frequency of its spectrum and the decay of its envelope."""
    t = np.asarray(t, dtype=float) - float(t[0])
    x = np.asarray(x, dtype=float)
    dx = x - x.mean()
    spectrum = np.abs(np.fft.rfft(dx * np.hanning(len(dx))))
    freqs = np.fft.rfftfreq(len(dx), float(t[1] - t[0]))
    w0 = 2 * math.pi * freqs[1 + int(np.argmax(spectrum[1:]))]
    a0 = float(np.max(np.abs(dx)))

    def model(tt, a, s, w, ph, c):
        return a * np.exp(-s * tt) * np.cos(w * tt + ph) + c

    best = None
    for ph0 in (0.0, math.pi / 2, math.pi, -math.pi / 2):
        try:
            p, _ = curve_fit(model, t, x, p0=(a0, 0.05 * w0, w0, ph0, float(x.mean())),
                             maxfev=20000)
        except RuntimeError:
            continue
        err = float(np.sum((model(t, *p) - x) ** 2))
        if best is None or err < best[0]:
            best = (err, p)
    if best is None:
        raise ValueError("no damped oscillation could be fitted to this response")
    a, s, w, ph, _ = best[1]
    if a < 0:
        a, ph = -a, ph + math.pi
    w = abs(w)
    return Oscillation(2 * math.pi / w, s / math.hypot(s, w), float(s), float(w),
                       float(math.remainder(ph, 2 * math.pi)))


def _row(entry: str, title: str, quantity: str, host: float, target: float, tolerance: str,
         passed: bool) -> dict[str, Any]:
    return {"entry": entry, "test": title, "quantity": quantity, "host_value": host,
            "target_value": target, "tolerance": tolerance, "pass": bool(passed)}


def _damping_rows(entry: str, title: str, h: Oscillation, g: Oscillation) -> list[dict]:
    """±10 % of time to half (or double) amplitude, or ±0.02 of damping ratio (one criterion)."""
    half_ok = (math.isfinite(h.time_to_half_s) and math.isfinite(g.time_to_half_s)
               and abs(h.time_to_half_s - g.time_to_half_s) <= 0.10 * abs(g.time_to_half_s))
    zeta_ok = abs(h.zeta - g.zeta) <= 0.02
    tol = "±10 % of time to 1/2 or double amplitude, or ±0.02 of damping ratio"
    return [_row(entry, title, "time to half amplitude, s", h.time_to_half_s, g.time_to_half_s,
                 tol, half_ok or zeta_ok),
            _row(entry, title, "damping ratio", h.zeta, g.zeta, tol, half_ok or zeta_ok)]


def phugoid(history: pd.DataFrame, free_from_s: float = 10.0) -> list[dict]:
    """2.c.9: ±10 % period, ±10 % of time to 1/2 or double amplitude or ±0.02 of damping ratio;
    from the free response of u after the pulse."""
    free = history[history["t"] >= free_from_s]
    h = oscillation(free["t"].to_numpy(), free["host_u"].to_numpy())
    g = oscillation(free["t"].to_numpy(), free["target_u"].to_numpy())
    title = "phugoid dynamics"
    return [_row("2.c.9", title, "period, s", h.period_s, g.period_s, "±10 % period",
                 abs(h.period_s - g.period_s) <= 0.10 * g.period_s),
            *_damping_rows("2.c.9", title, h, g)]


def dutch_roll(history: pd.DataFrame, free_from_s: float = 8.0) -> list[dict]:
    """2.d.7: ±0.5 s or ±10 % of period, ±10 % of time to 1/2 or double amplitude or ±0.02 of
    damping ratio, ±20 % or ±1 s of time difference between peaks of bank and sideslip; from the
    free response of v (sideslip) and φ after the doublet."""
    free = history[history["t"] >= free_from_s]
    t = free["t"].to_numpy()
    h, g = (oscillation(t, free[f"{s}_v"].to_numpy()) for s in ("host", "target"))
    hb, gb = (oscillation(t, free[f"{s}_phi_deg"].to_numpy()) for s in ("host", "target"))

    def bank_lag(beta: Oscillation, bank: Oscillation) -> float:
        """Time from a sideslip peak to the next bank peak, s (phases of the two fits)."""
        return (math.remainder(beta.phase - bank.phase, 2 * math.pi) % (2 * math.pi)) / beta.omega_d

    lag_h, lag_g = bank_lag(h, hb), bank_lag(g, gb)
    title = "Dutch roll"
    d_period = abs(h.period_s - g.period_s)
    return [_row("2.d.7", title, "period, s", h.period_s, g.period_s, "±0.5 s or ±10 % of period",
                 d_period <= 0.5 or d_period <= 0.10 * g.period_s),
            *_damping_rows("2.d.7", title, h, g),
            _row("2.d.7", title, "time between peaks of sideslip and bank, s", lag_h, lag_g,
                 "±20 % or ±1 s", abs(lag_h - lag_g) <= max(1.0, 0.20 * abs(lag_g)))]


def roll_rate(history: pd.DataFrame, dt: float) -> list[dict]:
    """2.d.2: ±10 % or ±2 °/s roll rate, over the whole record (roll rate p = dφ/dt, wings near
    level)."""
    p_h = np.gradient(history["host_phi_deg"].to_numpy(), dt)
    p_g = np.gradient(history["target_phi_deg"].to_numpy(), dt)
    err = float(np.max(np.abs(p_h - p_g)))
    peak = float(np.max(np.abs(p_g)))
    return [_row("2.d.2", "roll response (rate)", "worst roll-rate difference, °/s", err, peak,
                 "±10 % or ±2 °/s roll rate", err <= max(2.0, 0.10 * peak))]


def normal_acceleration_g(history: pd.DataFrame, prefix: str, dt: float, u0: float,
                          theta0: float) -> np.ndarray:
    """Normal load factor increment, g: −Δf_z/g with the body-axis specific force
    f_z = ẇ − u q − g cosθ (wings level, host's trim speed), q = dθ/dt."""
    w = history[f"{prefix}_w"].to_numpy()
    theta = history[f"{prefix}_theta_deg"].to_numpy() / DEG_PER_RAD
    q = np.gradient(theta, dt)
    return -(np.gradient(w, dt) - u0 * q + G0 * np.sin(theta0) * theta) / G0


def short_period(history: pd.DataFrame, dt: float, u0: float, theta0: float,
                 until_s: float = 15.0) -> list[dict]:
    """2.c.10: ±1.5° pitch angle or ±2 °/s pitch rate, ±0.10 g acceleration; over the doublet
    and its short-period response (the first ``until_s``)."""
    h = history[history["t"] <= until_s]
    d_theta = float(np.max(np.abs(h["host_theta_deg"] - h["target_theta_deg"])))
    q_h = np.gradient(h["host_theta_deg"].to_numpy(), dt)
    q_g = np.gradient(h["target_theta_deg"].to_numpy(), dt)
    d_q = float(np.max(np.abs(q_h - q_g)))
    n_h, n_g = (normal_acceleration_g(h, s, dt, u0, theta0) for s in ("host", "target"))
    d_n = float(np.max(np.abs(n_h - n_g)))
    title = "short period dynamics"
    attitude_ok = d_theta <= 1.5 or d_q <= 2.0
    return [_row("2.c.10", title, "worst pitch-angle difference, °", d_theta,
                 float(np.max(np.abs(h["target_theta_deg"]))), "±1.5° pitch angle or ±2 °/s "
                 "pitch rate", attitude_ok),
            _row("2.c.10", title, "worst pitch-rate difference, °/s", d_q,
                 float(np.max(np.abs(q_g))), "±1.5° pitch angle or ±2 °/s pitch rate",
                 attitude_ok),
            _row("2.c.10", title, "worst normal-acceleration difference, g", d_n,
                 float(np.max(np.abs(n_g))), "±0.10 g acceleration", d_n <= 0.10)]


def first_response_s(t: np.ndarray, y: np.ndarray, after_s: float,
                     level: float | None = None) -> float:
    """The first time after ``after_s`` that |y| exceeds ``level`` (default FIRST_RESPONSE of
    its own peak)."""
    y = np.abs(np.asarray(y, dtype=float))
    level = FIRST_RESPONSE * y.max() if level is None else level
    idx = np.nonzero((np.asarray(t) >= after_s) & (y > level))[0]
    return float(t[idx[0]]) if idx.size else math.nan


def transport_delay(history: pd.DataFrame, role: str, output: str) -> list[dict]:
    """Our transport-delay test: from the pilot's first input to the first response of
    ``output``, host against target (:data:`TRANSPORT_DELAY_S`)."""
    t = history["t"].to_numpy()
    start = first_response_s(t, history[f"pilot_{role}"].to_numpy(), 0.0)
    target_y = history[f"target_{output}"].to_numpy()
    level = FIRST_RESPONSE * float(np.max(np.abs(target_y)))  # one level for both
    host = first_response_s(t, history[f"host_{output}"].to_numpy(), start, level)
    target = first_response_s(t, target_y, start, level)
    added = host - target
    return [_row("transport delay", f"transport delay ({role} → {output})",
                 "first response after the target's, s", added, 0.0,
                 f"≤ {1e3 * TRANSPORT_DELAY_S:.0f} ms (ours)", added <= TRANSPORT_DELAY_S)]


TESTS: dict[str, tuple[str, Callable[..., list[dict]]]] = {
    "phugoid": ("qual-phugoid", lambda h, ctx: phugoid(h)),
    "short period": ("elevator-doublet",
                     lambda h, ctx: short_period(h, ctx["dt"], ctx["u0"], ctx["theta0"])),
    "roll response": ("qual-roll-step", lambda h, ctx: roll_rate(h, ctx["dt"])),
    "Dutch roll": ("qual-dutch-roll", lambda h, ctx: dutch_roll(h)),
    "transport delay, pitch": ("elevator-doublet",
                               lambda h, ctx: transport_delay(h, "elevator", "theta_deg")),
    "transport delay, roll": ("qual-roll-step",
                              lambda h, ctx: transport_delay(h, "aileron", "phi_deg")),
}
"""Test → (the scenario it is read from, ``(history, context) -> rows``); the context holds the
sample time ``dt`` and the host's trim ``u0`` (m/s) and ``theta0`` (rad)."""
