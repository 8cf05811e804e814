"""The feedforward chain as the 50 Hz loop runs it, and the blocks every chain shares.

A chain is ONE discrete ``StateSpace`` (both axes, block-diagonal by :func:`combine`) from the
pilot inputs ``pilot_<role>`` to the five host command deviations and the model outputs
``model_<y>``, so a controller step is a single update ``[x⁺; y] = [[A, B], [C, D]] [x; u]``
(:class:`ModelMatchingController`). The two feedforwards build it: :mod:`.lmi` (the paper's,
section III: filter → target → Ḡ) and :mod:`.exact` (from the target's own states).

The model's height deviation Δh is an extra integrator state ḣ → Δh appended to the continuous
target before its ZOH discretization, so it is the exact integral of the model's ḣ for inputs held
over each sample (no separate quadrature).

The feedbacks (11)–(12) on the host's own θ and φ are not part of this chain (they act on the host's
measurements): see :mod:`ifs_testbed.loop`.
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from ..discrete import lifted_response
from ..signals import COMMANDS, LAT_COMMANDS, LON_COMMANDS


@dataclass
class ModelMatchingController:
    """Runs a chain (:func:`combine`'s I/O): one discrete system with a one-update :meth:`step`.

    ``system`` inputs: ``pilot_<role>`` for the longitudinal then lateral roles; outputs: the five
    host command deviations ``de_c, ddlc_c, dpl_c, da_c, dr_c`` then the model outputs.
    """

    system: ct.StateSpace

    def __post_init__(self) -> None:
        s = self.system
        self.dt = float(s.dt)
        self.roles = tuple(name.removeprefix("pilot_") for name in s.input_labels)
        self.model_names = tuple(y.removeprefix("model_") for y in s.output_labels[len(COMMANDS):])
        self._n = s.nstates
        self._M = np.ascontiguousarray(np.block([[s.A, s.B], [s.C, s.D]]))
        self._z = np.zeros(s.nstates + s.ninputs)
        self.reset()

    def reset(self) -> None:
        """All states to zero: target at its trim, chain at rest."""
        self._z[:] = 0.0

    @property
    def state(self) -> np.ndarray:
        return self._z[: self._n].copy()

    def step(self, pilot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One 20 ms update: pilot inputs (order ``roles``) → (5 command deviations, model outputs).

        The outputs are those at the current sample; the state then advances to the next one.
        """
        n = self._n
        self._z[n:] = pilot
        out = self._M @ self._z
        self._z[:n] = out[:n]
        return out[n : n + len(COMMANDS)], out[n + len(COMMANDS) :]

    def simulate(self, pilot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Repeated :meth:`step` from rest over rows of ``pilot`` (N × roles)."""
        self.reset()
        pilot = np.atleast_2d(np.asarray(pilot, dtype=float))
        cmds = np.empty((len(pilot), len(COMMANDS)))
        model = np.empty((len(pilot), len(self.model_names)))
        for k, u in enumerate(pilot):
            cmds[k], model[k] = self.step(u)
        self.reset()
        return cmds, model

    def simulate_lifted(self, pilot: np.ndarray, block: int = 10) -> tuple[np.ndarray, np.ndarray]:
        """The same outputs as :meth:`simulate`, computed ``block`` samples at a time.

        The chain takes nothing from the host (feedforward only, Fig. 2), so for a scripted run
        its whole output can be computed before the flight (``discrete.lifted_response``).
        Agrees with :meth:`simulate` to rounding (a test).
        """
        Y = lifted_response(self.system, pilot, block)
        nc = len(COMMANDS)
        return Y[:, :nc], Y[:, nc:]


def combine(lon: ct.StateSpace, lat: ct.StateSpace) -> ct.StateSpace:
    """Block-diagonal join of the two axis chains, outputs ordered commands first, then model."""
    both = ct.append(lon, lat)
    nl = len(LON_COMMANDS)
    outs_lon, outs_lat = list(lon.output_labels), list(lat.output_labels)
    order = (
        list(range(nl))
        + [len(outs_lon) + k for k in range(len(LAT_COMMANDS))]
        + list(range(nl, len(outs_lon)))
        + [len(outs_lon) + k for k in range(len(LAT_COMMANDS), len(outs_lat))]
    )
    names = [(outs_lon + outs_lat)[i] for i in order]
    return ct.ss(
        both.A, both.B, both.C[order], both.D[order], both.dt,
        inputs=[*lon.input_labels, *lat.input_labels], outputs=names,
        states=[*(f"lon_{x}" for x in lon.state_labels), *(f"lat_{x}" for x in lat.state_labels)],
        name="model_matching_chain",
    )
