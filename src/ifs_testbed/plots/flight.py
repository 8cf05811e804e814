"""Flight-test comparison figures in the paper's layout (Figs. 5–12).

``comparison.png``: one panel per matched variable of the manoeuvre's axis, model as flown
(dashed) against host (solid), stacked over a common time axis as in the paper, with the target
itself on the raw pilot input (dotted, issue 24); the longitudinal manoeuvres add Δh.
``inputs.png``: the pilot inputs the scenario applied to the target, and the host's total surface
and power-lever commands. ``gust.png`` (in turbulence, issue 25): the gust as the host
measured it against JSBSim's own, and for each matched variable the host against the target in
the same air and the target's gust response alone. Deviations from trim; angles in degrees on the
figures only.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ..signals import LAT_MATCHED as LAT
from ..signals import LON_MATCHED as LON
from . import fixed_layout

LABELS = {
    "u": "u (m/s)",
    "w": "w (m/s)",
    "theta_deg": "θ (deg)",
    "v": "v (m/s)",
    "phi_deg": "φ (deg)",
    "dh": "Δh (m)",
}


def _axis_of(metrics: dict[str, Any]) -> str:
    judged = metrics.get("judged") or []
    return "lateral" if any(v in LAT for v in judged) else "longitudinal"


def _nrmse_text(metrics: dict[str, Any], var: str) -> str:
    v = metrics.get("variables", {}).get(var, {})
    nr = v.get("nrmse")
    if nr is None:
        return ""
    tag = " (judged)" if v.get("judged") else ""
    return f"NRMSE {100 * nr:.2f} %{tag}"


def plot_comparison(history: pd.DataFrame, metrics: dict[str, Any], path: Path,
                    title: str = "") -> Path:
    """Model vs host for each matched variable of the manoeuvre's axis (+ Δh, longitudinal)."""
    axis = _axis_of(metrics)
    variables = [*LON, "dh"] if axis == "longitudinal" else list(LAT)
    t = history["t"].to_numpy()
    fig, axes = plt.subplots(len(variables), 1, figsize=(7.5, 1.9 * len(variables) + 0.6),
                             sharex=True, squeeze=False)
    for ax, var in zip(axes[:, 0], variables, strict=True):
        ax.plot(t, history[f"host_{var}"], color="tab:blue", lw=1.4, label="host (MuPAL-α)")
        ax.plot(t, history[f"model_{var}"], color="k", lw=1.1, ls="--",
                label="model as flown")
        if f"target_in_gust_{var}" in history:  # the target in the same air (issue 25)
            ax.plot(t, history[f"target_in_gust_{var}"], color="tab:orange", lw=0.9, ls=":",
                    label="target itself, same air")
        elif f"target_{var}" in history:  # the target itself, on the raw pilot input (issue 24)
            ax.plot(t, history[f"target_{var}"], color="tab:orange", lw=0.9, ls=":",
                    label="target itself")
        ax.set_ylabel(LABELS[var])
        ax.grid(True, alpha=0.3)
        note = _nrmse_text(metrics, var)
        if note:
            ax.text(0.99, 0.92, note, transform=ax.transAxes, ha="right", va="top", fontsize=8)
    axes[0, 0].legend(loc="lower right", fontsize=8, ncol=3)
    axes[-1, 0].set_xlabel("time (s)")
    flag = "" if metrics.get("ok") else "  [NOT OK]"
    sat = "  [actuator saturated]" if metrics.get("saturated") else ""
    fig.suptitle(f"{title}{flag}{sat}", fontsize=10)
    fixed_layout(fig)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_inputs(history: pd.DataFrame, path: Path, title: str = "") -> Path:
    """Pilot inputs (target units) and host commands (total, as sent to the actuators)."""
    t = history["t"].to_numpy()
    fig, axes = plt.subplots(4, 1, figsize=(7.5, 7.0), sharex=True)
    ax = axes[0]
    for role, color in (("elevator", "tab:blue"), ("aileron", "tab:green"),
                        ("rudder", "tab:red")):
        ax.plot(t, np.degrees(history[f"pilot_{role}"]), color=color, label=role)
    ax.set_ylabel("pilot (deg)")
    ax.legend(loc="upper right", fontsize=8, ncol=3)
    ax = axes[1]
    ax.plot(t, history["pilot_throttle"] / 1e3, color="tab:purple", label="throttle")
    ax.set_ylabel("pilot thrust\ncommand (kN)")
    ax = axes[2]
    for name, label, color in (("cmd_de", "δe_c", "tab:blue"), ("cmd_ddlc", "δDLC_c", "tab:orange"),
                               ("cmd_da", "δa_c", "tab:green"), ("cmd_dr", "δr_c", "tab:red")):
        ax.plot(t, np.degrees(history[name]), color=color, label=label)
    ax.set_ylabel("host commands\n(deg)")
    ax.legend(loc="upper right", fontsize=8, ncol=4)
    ax = axes[3]
    ax.plot(t, history["cmd_dpl"], color="tab:purple", label="δpl_c")
    ax.set_ylabel("host power\nlever (mm)")
    ax.set_xlabel("time (s)")
    for a in axes:
        a.grid(True, alpha=0.3)
    fig.suptitle(f"{title}\npilot inputs and host commands", fontsize=10)
    fixed_layout(fig, 2)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_gust(history: pd.DataFrame, path: Path, title: str = "") -> Path:
    """In turbulence: the gust measured (solid) and true (dotted), then per matched variable the
    host, the target in the same air and the target's gust response alone (the difference of
    the target in the same air and on the pilot input alone)."""
    t = history["t"].to_numpy()
    matched = [*LON, *LAT]
    fig, axes = plt.subplots(2 + len(matched), 1, figsize=(7.5, 1.6 * (2 + len(matched)) + 0.6),
                             sharex=True)
    for ax, comps, unit, scale in ((axes[0], "uwv", "m/s", 1.0),
                                   (axes[1], "pqr", "deg/s", np.degrees(1.0))):
        for c, color in zip(comps, ("tab:blue", "tab:green", "tab:red"), strict=True):
            ax.plot(t, scale * history[f"gust_{c}"], color=color, lw=1.0, label=f"{c}_g measured")
            ax.plot(t, scale * history[f"gust_true_{c}"], color="k", lw=0.6, ls=":")
        ax.set_ylabel(f"gust ({unit})")
        ax.legend(loc="upper right", fontsize=7, ncol=3)
    for ax, var in zip(axes[2:], matched, strict=True):
        ax.plot(t, history[f"host_{var}"], color="tab:blue", lw=1.2, label="host")
        ax.plot(t, history[f"target_in_gust_{var}"], color="tab:orange", lw=1.0, ls="--",
                label="target, same air")
        ax.plot(t, history[f"target_in_gust_{var}"] - history[f"target_{var}"], color="0.5",
                lw=0.8, label="target's gust response")
        ax.set_ylabel(LABELS[var])
    axes[2].legend(loc="upper right", fontsize=7, ncol=3)
    for a in axes:
        a.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(f"{title}\nthe gust (measured, true: dotted) and the responses to it",
                 fontsize=10)
    fixed_layout(fig, 3)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def plot_flight(history: pd.DataFrame, metrics: dict[str, Any], out_dir: Path,
                title: str = "") -> list[Path]:
    """The figures into ``out_dir`` (``gust.png`` in turbulence); returns their paths."""
    out_dir = Path(out_dir)
    paths = [
        plot_comparison(history, metrics, out_dir / "comparison.png", title),
        plot_inputs(history, out_dir / "inputs.png", title),
    ]
    if "gust_u" in history:
        paths.append(plot_gust(history, out_dir / "gust.png", title))
    return paths
