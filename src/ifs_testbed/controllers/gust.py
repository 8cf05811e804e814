"""The gust feedforward as flown (issue 25, ``--gust-response target``): a sampled law.

The reference in turbulence is the target's response to the pilot's input plus its response to
the gust that the host measures (:mod:`ifs_testbed.synthesis.gust`). The pilot's part is planned
ahead (the feedforward chain); the gust is known only as it is measured, so its part is a
discrete system stepped every sample: the measured gust (held over the sample) → the command
deviations that put the target's gust response in place of the host's own, and the increments of
the model outputs. Sampled as the exact feedforward is ((X4): the gust held, each command
averaged over its sample).

The law runs first among the sampled laws: it adds its commands to the row and its increments to
the reference that the feedback (``2dof``) follows and the time history logs.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache

import control as ct
import numpy as np

from ..condition import FlightCondition
from ..signals import COMMANDS, DT, MATCHED
from ..synthesis.gust import GustFilter, gust_references, target_gust_inputs
from .base import FlightContext
from .chain import combine
from .exact import sample_average

MEASURED = ("u", "w", "v", "p", "q", "r")
"""The gust estimate's components as the loop passes them, after the host's six matched
readings (``host.Host.read_with_gust``): y[6 + MEASURED.index(c)]."""


@lru_cache(maxsize=4)
def _host_plants(condition: FlightCondition):
    """The nominal host's plants with their gust model at ``condition`` (trim, linearize)."""
    from ..plant import plants_at

    return plants_at(condition)


def gust_chain(target, condition: FlightCondition, host_alpha0_rad: float,
               gust: GustFilter | None = None, dt: float = DT) -> ct.StateSpace:
    """Both axes' gust reference sampled at ``dt`` (:func:`.exact.sample_average`), joined by
    :func:`.chain.combine`: inputs ``gust_<c>``, outputs the 5 command deviations then the model
    increments ``model_<y>``; the target's u, w in the host's body axes at ``host_alpha0_rad``."""
    from ..frames import in_host_frame

    gust = gust or GustFilter()
    plants = _host_plants(condition)
    refs = gust_references(in_host_frame(target, host_alpha0_rad),
                           target_gust_inputs(target, host_alpha0_rad), plants, gust)
    lon = sample_average(refs["longitudinal"].reference, 3, dt)
    lat = sample_average(refs["lateral"].reference, 2, dt)
    return combine(lon, lat)


class GustFeedforward:
    """The per-sample law ``(k, c, y) -> c + u_ref,g`` (the SampledLaw protocol), ``y`` carrying
    the gust estimate after the six matched readings; adds the model increments to
    ``context.model`` (the time history's ``model_*``) and to ``context.reference`` (what the
    feedback follows)."""

    def __init__(self, chain: ct.StateSpace, context: FlightContext) -> None:
        s = chain
        self.components = tuple(n.removeprefix("gust_") for n in s.input_labels)
        self._take = [6 + MEASURED.index(c) for c in self.components]
        self._n = s.nstates
        self._M = np.ascontiguousarray(np.block([[s.A, s.B], [s.C, s.D]]))
        self._z = np.zeros(s.nstates + s.ninputs)
        names = list(context.model_names)
        outs = [y.removeprefix("model_") for y in s.output_labels[len(COMMANDS):]]
        pairs = [(i, names.index(y)) for i, y in enumerate(outs) if y in names]
        self._out = [self._n + len(COMMANDS) + i for i, _ in pairs]
        self._cols = [j for _, j in pairs]
        self._model = context.model
        self._ref = context.reference
        self._ref_pairs = [(MATCHED.index(outs[i]), len(COMMANDS) + i) for i, _ in pairs
                           if outs[i] in MATCHED]

    @classmethod
    def factory(cls, chain: ct.StateSpace):
        """The factory ``(design, context) -> law`` of a ``base.FlightController``."""
        def make(design, context: FlightContext) -> GustFeedforward:
            return cls(chain, context)
        return make

    def __call__(self, k: int, c: Sequence[float], y: Sequence[float]) -> tuple:
        n, z = self._n, self._z
        z[n:] = [y[i] for i in self._take]
        out = self._M @ z
        z[:n] = out[:n]
        self._model[k, self._cols] += out[self._out]
        if self._ref is not None:
            row = self._ref[k]
            for j, i in self._ref_pairs:
                row[j] += out[n + i]
        d = out[n : n + 5].tolist()
        return (c[0] + d[0], c[1] + d[1], c[2] + d[2], c[3] + d[3], c[4] + d[4])
