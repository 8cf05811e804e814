"""The mismatch Bode plot of one axis: gain and phase with the MUAD envelopes, and coherence."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..analysis import muad
from . import fixed_layout, no_minor_labels


def plot_mismatch(entry: dict, path: Path, title: str = "") -> Path:
    """Draw ``entry["mismatch"]`` (a fidelity.json axis) with the envelopes into ``path``."""
    fig = mismatch_figure(entry, title)  # selects the Agg backend before pyplot is imported
    import matplotlib.pyplot as plt

    path = Path(path)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def mismatch_figure(entry: dict, title: str = ""):
    """The figure of :func:`plot_mismatch`: gain, phase and coherence over log ω (open)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    m = entry["mismatch"]
    w = np.asarray(m["omega_radps"])
    gain, coh = np.asarray(m["gain_db"]), np.asarray(m["coherence"])
    phase = (np.asarray(m["phase_deg"]) + 180.0) % 360.0 - 180.0
    env = muad.envelopes(w)
    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(7, 8))
    ax[0].semilogx(w, gain, "k", label="host/model")
    ax[0].semilogx(w, env["gain_low_db"], "r--", label="MUAD envelope")
    ax[0].semilogx(w, env["gain_high_db"], "r--")
    ax[0].set_ylabel("gain, dB")
    ax[1].semilogx(w, phase, "k")
    ax[1].semilogx(w, env["phase_low_deg"], "r--")
    ax[1].semilogx(w, env["phase_high_deg"], "r--")
    ax[1].set_ylabel("phase, deg")
    ax[2].semilogx(w, coh, "b")
    ax[2].axhline(muad.COHERENCE_MIN, color="gray", ls=":", label="γ² = 0.6")
    ax[2].set_ylim(0, 1.05)
    ax[2].set_ylabel("coherence γ²")
    ax[2].set_xlabel("ω, rad/s")
    for a in ax:
        a.grid(True, which="both", alpha=0.3)
    no_minor_labels(ax)
    ax[0].legend(loc="best", fontsize=8)
    ax[2].legend(loc="lower left", fontsize=8)
    v = entry.get("muad") or {}
    verdict = {True: "inside", False: "OUTSIDE", None: "not judged"}[v.get("inside")]
    ax[0].set_title(f"{title}\nMUAD: {verdict}; J = {entry.get('cost_J') or float('nan'):.1f}",
                    fontsize=9)
    fixed_layout(fig, 2 + title.count("\n"), hspace=0.15)
    return fig
