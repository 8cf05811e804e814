"""Exact model following from the target's own states: a second feedforward beside the LMI Ḡ.

The paper filters its inverse (section II) because an exact inverse of G would differentiate the
model output. In this loop the model output is not an unknown signal: it is the output of the
pilot filter 1/(0.03s+1)³ and the target, both run by our computer. With them as one known
*exosystem* (per axis, inputs the pilot's p, states z)

    ż = F z + Gp p,    y_model = H z                                     (X1)

every derivative of y_model up to the filter's order is a linear function of z, so the input that
makes the host plant G = (A, B, C, D) (airframe, actuators (9)–(10), feedbacks (11)–(12))
reproduce y_model exactly is a function of z, obtained by a linear solve and no differentiator:

* **Regulator (Francis) equations** ``Π F = A Π + B Γ``, ``C Π + D Γ = H``  (X2). With
  ``x = Π z`` and ``u = u_ref = Γ z``: ``d/dt(x − Πz) = A(x − Πz) − Π Gp p`` and
  ``y − y_model = C(x − Πz)`` (the plants here have D = 0, but the solve keeps D). The
  solution is unique when G is square and no eigenvalue of F is a transmission zero of G
  (the Sylvester operator is then invertible: the check names the coinciding pair).
* **Zero dynamics.** ``Π Gp = 0`` when G has no finite zeros and the exosystem's relative degree
  is at least G's (the filter gives 3). When G has finite zeros (the lateral G has one, at about
  −36 rad/s) the exact inverse G⁻¹(s)·y_model(s) has poles there too, which ``Γ z`` (poles of F
  only) cannot produce, and ``Π Gp ≠ 0``. They get states of their own: with the zero subspace
  of G, ``A V + B W = V Λ``, ``C V = 0`` (Λ has the zeros as eigenvalues; from the Rosenbrock
  pencil's finite deflating subspace), take ``η̇ = Λ η + M p``, ``x = Π z + V η``,
  ``u_ref = Γ z + W η`` (X3). Then ``d/dt(x − Πz − Vη) = A(x − Πz − Vη) − (Π Gp + V M) p``, so
  ``M`` solves ``V M = −Π Gp``. A term ``K z`` in ``η̇`` adds nothing (``η + Φz`` with
  ``ΛΦ − ΦF = K`` removes it), and if ``Π Gp`` is not in the range of V the exact inverse would
  need derivatives of p itself: refused, naming the axis. The zeros are the poles of η, so an
  unstable zero is refused (u_ref would grow without bound).
* **Sampling (50 Hz).** The ZOH image of G has sampling zeros outside the unit circle, so an
  inverse exact at the samples would be unstable; the continuous u_ref is sampled instead.
  Filter, target and η are discretized as ONE system with the pilot input held (exact ZOH of p
  into the continuous exosystem: the derivative chain stays intact), and the command held over
  sample k is the average of u_ref over [t_k, t_k + dt], an exact matrix-exponential function of
  (z_k, η_k, p_k): with ζ = [z; η], exp([[F_a, G_a, 0], [0, 0, 0], [I, 0, 0]]·dt) gives
  ζ_{k+1} and ∫ζ over the sample in one exponential (X4).

Δh (``model.with_height``) is an exosystem state and output (``model_dh``) that no matched
output depends on: its columns of Π and Γ are zero, so the regulator is solved without it (and a
zero of G at 0 would not be mistaken for a coincidence with Δh's integrator).

Its sampled form (X4), with exactly the inputs and outputs of the paper's chain, is flown by
:mod:`ifs_testbed.controllers.exact`; ``controllers.chain.ModelMatchingController`` runs it
unchanged. Equation labels (X1)–(X4) refer to docs/exact-inverse.md.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import control as ct
import numpy as np
import scipy.linalg

from ..errors import PlantError, RegulatorError
from ..model import PAPER_FILTER, PilotFilter, check_target_axis, with_height
from ..signals import DT

INVERTIBLE_RCOND = 1e-10
"""G is taken as invertible if its Rosenbrock matrix at a generic s has σ_min/σ_max above this."""
COINCIDE_RTOL = 1e-6
"""An exosystem pole within this relative distance of a zero of G makes (X2) singular."""
MINIMAL_TAU_S: float | None = None
"""The minimal pilot filter's time constant on the stick and pedals (elevator, aileron, rudder),
s, if fixed; None (the default): chosen at the design's rate by
:func:`ifs_testbed.controllers.exact.minimal_filter_as_flown` (``benchmarks/bench_pilot_filter.py``
fixes it to each point of its grid)."""
MINIMAL_ROLE_TAU_S: tuple[tuple[str, float], ...] = (("throttle", 0.010),)
"""The minimal filter's own time constant on the power lever, s: its step in the climb-descent
drives the host's power lever to 88 % of its rate limit behind 5 ms (108 % at 100 Hz), 71 %
behind 7.5 ms, 56 % (61 %) behind 10 ms, the smallest of the grid within the 70 % budget."""
RESIDUAL_RTOL = 1e-8
"""Relative residual allowed in V M = −Π Gp (X3) before the exact inverse is refused."""


@dataclass(frozen=True)
class ExactAxis:
    """One axis of the exact feedforward, continuous: the solution of (X1)–(X3).

    ``reference``: inputs ``pilot_<role>``; outputs the command deviations u_ref (``commands``)
    then the model outputs ``model_<name>``; states z (filter, target, Δh) then η (zero dynamics).
    """

    label: str
    exosystem: ct.StateSpace
    Pi: np.ndarray
    Gamma: np.ndarray
    V: np.ndarray
    W: np.ndarray
    Lam: np.ndarray
    M: np.ndarray
    reference: ct.StateSpace

    @property
    def zeros(self) -> np.ndarray:
        """The finite transmission zeros of G (eigenvalues of Λ)."""
        return np.sort_complex(np.linalg.eigvals(self.Lam)) if self.Lam.size else np.zeros(0)


def exosystem(target_axis: ct.StateSpace, label: str = "axis",
              pilot: PilotFilter = PAPER_FILTER) -> ct.StateSpace:
    """(X1): the pilot filter (the paper's 1/(0.03s+1)³, or ``pilot``'s order for the axis
    ``label``) per role in series with the target axis (with Δh).

    Inputs ``pilot_<role>``, outputs ``model_<name>`` for every target output (and ``model_dh``),
    states ``filter_<role>_<k>`` then ``target_<state>``; continuous, no direct term.
    """
    roles = list(target_axis.input_labels)
    filt = pilot.block(roles, label)
    targ = with_height(target_axis)
    Dt = np.asarray(targ.D, dtype=float)
    nf, nt = filt.nstates, targ.nstates
    A = np.block([[filt.A, np.zeros((nf, nt))], [targ.B @ filt.C, targ.A]])
    B = np.vstack([filt.B, targ.B @ filt.D])
    C = np.hstack([Dt @ filt.C, targ.C])
    D = Dt @ filt.D
    if np.abs(D).max(initial=0.0) > 0:  # pragma: no cover - the filter is strictly proper
        raise RegulatorError(f"{label} exosystem has a direct term")
    return ct.ss(
        A, B, C, np.zeros((targ.noutputs, len(roles))),
        inputs=[f"pilot_{r}" for r in roles],
        outputs=[f"model_{y}" for y in targ.output_labels],
        states=[*filt.state_labels, *(f"target_{x}" for x in targ.state_labels)],
        name=f"{label}_exosystem",
    )


def _matrices(G: ct.StateSpace) -> tuple[np.ndarray, ...]:
    return tuple(np.atleast_2d(np.asarray(X, dtype=float)) for X in (G.A, G.B, G.C, G.D))


def _is_finite(alpha, beta) -> np.ndarray:
    return np.abs(beta) > 1e-9 * np.maximum(np.abs(alpha), 1.0)


def check_square_invertible(G: ct.StateSpace, label: str) -> None:
    """G square and invertible (regular Rosenbrock pencil); raises PlantError naming the cause."""
    A, B, C, D = _matrices(G)
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    if m != p:
        raise PlantError(
            f"{label} G is {p}x{m} (outputs x inputs): the exact inverse needs a square plant, "
            "as many host commands as matched outputs"
        )
    rcond = 0.0
    for s in (0.37 + 1.21j, 2.9 + 0.43j, 11.3 + 7.7j):  # generic points: one is enough
        R = np.block([[A - s * np.eye(n), B], [C, D]])
        sv = np.linalg.svd(R, compute_uv=False)
        rcond = max(rcond, sv[-1] / sv[0])
    if rcond < INVERTIBLE_RCOND:
        raise PlantError(
            f"{label} G is not invertible (its transfer matrix is rank deficient at every s): "
            "some command moves no matched output independently; check the plant's B and C"
        )


def zero_dynamics(G: ct.StateSpace, label: str = "axis") -> tuple[np.ndarray, ...]:
    """(Λ, V, W) with A V + B W = V Λ, C V + D W = 0, eig Λ = the finite transmission zeros.

    From the finite right deflating subspace of the Rosenbrock pencil
    [[A, B], [C, D]] − λ [[I, 0], [0, 0]] (real ordered QZ). Raises PlantError, naming the zero,
    if a zero is not in the open left half plane.
    """
    A, B, C, D = _matrices(G)
    n = A.shape[0]
    Mp = np.block([[A, B], [C, D]])
    Np = np.zeros_like(Mp)
    Np[:n, :n] = np.eye(n)
    AA, BB, alpha, beta, _, Z = scipy.linalg.ordqz(Mp, Np, sort=_is_finite, output="real")
    k = int(np.count_nonzero(_is_finite(alpha, beta)))
    Z1 = Z[:, :k]
    Lam = np.linalg.solve(BB[:k, :k], AA[:k, :k]) if k else np.zeros((0, 0))
    V, W = Z1[:n], Z1[n:]
    for z in np.linalg.eigvals(Lam) if k else ():
        if not z.real < 0:
            raise PlantError(
                f"{label} G has an unstable transmission zero at {_fmt(z)} rad/s: the exact "
                "inverse's zero dynamics would grow without bound; use the LMI inverse here"
            )
    return Lam, V, W


def _fmt(z: complex) -> str:
    z = complex(z)
    if abs(z.imag) < 1e-9 * max(1.0, abs(z)):
        return f"{z.real:.4g}"
    return f"{z.real:.4g}{z.imag:+.4g}j"


def check_resonance(zeros: np.ndarray, poles: dict[str, np.ndarray], label: str = "axis") -> None:
    """Refuse an exosystem pole within COINCIDE_RTOL of a zero of G, naming both: (X2) is then
    singular. ``poles`` maps a source ("pilot filter", "target 'b747'") to its poles."""
    for source, lams in poles.items():
        for lam in lams:
            for z in zeros:
                if abs(lam - z) <= COINCIDE_RTOL * max(1.0, abs(z)):
                    raise RegulatorError(
                        f"{label}: the {source} pole {_fmt(lam)} rad/s coincides with the "
                        f"transmission zero {_fmt(z)} rad/s of G, so the regulator equations "
                        "have no solution; change the target's model or use the LMI inverse"
                    )


def regulator(G: ct.StateSpace, F: np.ndarray, H: np.ndarray,
              E: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Solve (X2) Π F = A Π + B Γ + E, C Π + D Γ = H for (Π, Γ) (Kronecker form, one linear
    solve). ``E`` (default 0) is a disturbance of G driven by the exosystem: the host's own
    response to a measured gust (:mod:`.gust`).

    Unique when G is square and invertible and no eigenvalue of F is a zero of G
    (:func:`check_resonance`)."""
    A, B, C, D = _matrices(G)
    n, m, q = A.shape[0], B.shape[1], F.shape[0]
    Iq = np.eye(q)
    K = np.block([
        [np.kron(Iq, A) - np.kron(F.T, np.eye(n)), np.kron(Iq, B)],
        [np.kron(Iq, C), np.kron(Iq, D)],
    ])
    top = np.zeros(n * q) if E is None else -np.asarray(E, dtype=float).reshape(-1, order="F")
    rhs = np.concatenate([top, H.reshape(-1, order="F")])
    sol = np.linalg.solve(K, rhs)
    Pi = sol[: n * q].reshape((n, q), order="F")
    Gamma = sol[n * q :].reshape((m, q), order="F")
    return Pi, Gamma


def pilot_terms(G: ct.StateSpace, V: np.ndarray, PiGp: np.ndarray, Pi: np.ndarray,
                Gp: np.ndarray, label: str, order: int) -> tuple[np.ndarray, np.ndarray]:
    """(X3) and the direct term: (M, D_p) with V M = −Π Gp and D_p = 0 when the filter gives
    enough derivatives (the paper's 3rd order does, and is solved exactly as before); otherwise
    [B, −V]·[D_p; M] = Π Gp with D·D_p = 0, a command proportional to the pilot input. Refused,
    naming the axis, when neither holds: the command would need derivatives of p itself."""
    _, B, _, D = _matrices(G)
    m, nz, k = B.shape[1], V.shape[1], Gp.shape[1]
    scale = max(np.abs(Pi).max() * np.abs(Gp).max(), 1e-300)
    if nz:
        M = np.linalg.lstsq(V, -PiGp, rcond=None)[0]
        resid = np.abs(PiGp + V @ M).max()
    else:
        M, resid = np.zeros((0, k)), np.abs(PiGp).max(initial=0.0)
    if resid <= RESIDUAL_RTOL * scale:
        return M, np.zeros((m, k))
    lhs = np.block([[B, -V], [D, np.zeros((D.shape[0], nz))]])
    rhs = np.vstack([PiGp, np.zeros((D.shape[0], k))])
    sol = np.linalg.lstsq(lhs, rhs, rcond=None)[0]
    resid = np.abs(lhs @ sol - rhs).max()
    if resid > RESIDUAL_RTOL * scale:
        raise RegulatorError(
            f"{label}: the exact inverse of G would need derivatives of the pilot input itself "
            f"(relative residual {resid / scale:.2g}); the target's relative degree plus the "
            f"pilot filter's {order} is below G's. Give the filter a higher order or use the LMI "
            "inverse for this target")
    return sol[m:], sol[:m]


def exact_axis(
    target_axis: ct.StateSpace,
    G: ct.StateSpace,
    matched: Sequence[str],
    commands: Sequence[str],
    label: str,
    pilot: PilotFilter = PAPER_FILTER,
) -> ExactAxis:
    """(X1)–(X3) for one axis: checks, regulator, zero dynamics, the continuous reference.

    ``G``'s outputs are the ``matched`` variables in order (``signals.LON_MATCHED`` /
    ``LAT_MATCHED``) and its inputs the ``commands``; ``pilot`` is the pilot filter (the
    axis ``label``'s order). Where the filter is too short for the plant's structure, the command
    takes a direct term in the pilot input, u_ref = Γz + Wη + D_p·p (:func:`pilot_terms`).
    """
    check_target_axis(target_axis, matched, label)
    check_square_invertible(G, label)
    if G.noutputs != len(matched) or G.ninputs != len(commands):
        raise PlantError(
            f"{label} G is {G.noutputs}x{G.ninputs}, expected {len(matched)}x{len(commands)} "
            f"(outputs {', '.join(matched)}; inputs {', '.join(commands)})"
        )
    exo = exosystem(target_axis, label, pilot)
    return solve_reference(exo, G, matched, commands, label, pilot.order(label), {
        "pilot filter": np.array([-1.0 / pilot.tau(r) for r in target_axis.input_labels]),
        f"target {label}": np.linalg.eigvals(np.asarray(target_axis.A, dtype=float)),
    })


def solve_reference(exo: ct.StateSpace, G: ct.StateSpace, matched: Sequence[str],
                    commands: Sequence[str], label: str, order: int,
                    poles: dict[str, np.ndarray]) -> ExactAxis:
    """(X2)–(X3) for an exosystem (X1) ``exo`` (outputs ``model_<y>``, a ``target_dh`` state if
    any) and G: the continuous reference.
    ``order``: the filter's, for the refusal's message; ``poles``: the exosystem's, by source,
    for :func:`check_resonance`."""
    Lam, V, W = zero_dynamics(G, label)
    zeros = np.linalg.eigvals(Lam) if Lam.size else np.zeros(0)
    # Δh (the last state if present) drives no matched output: solve without it, pad zeros.
    outs = list(exo.output_labels)
    keep = [i for i, s in enumerate(exo.state_labels) if s != "target_dh"]
    F_all, Gp_all, H_all = (np.asarray(X, dtype=float) for X in (exo.A, exo.B, exo.C))
    Hm = H_all[[outs.index(f"model_{y}") for y in matched]]
    F, H = F_all[np.ix_(keep, keep)], Hm[:, keep]
    check_resonance(zeros, poles, label)
    Pi_k, Gamma_k = regulator(G, F, H)
    q = exo.nstates
    Pi = np.zeros((G.nstates, q))
    Gamma = np.zeros((G.ninputs, q))
    Pi[:, keep], Gamma[:, keep] = Pi_k, Gamma_k
    M, Dp = pilot_terms(G, V, Pi @ Gp_all, Pi, Gp_all, label, order)
    nz = Lam.shape[0]
    Fa = scipy.linalg.block_diag(F_all, Lam)
    Ga = np.vstack([Gp_all, M])
    Cu = np.hstack([Gamma, W])
    Cy = np.hstack([H_all, np.zeros((H_all.shape[0], nz))])
    ref = ct.ss(
        Fa, Ga, np.vstack([Cu, Cy]), np.vstack([Dp, np.zeros((len(outs), exo.ninputs))]),
        inputs=list(exo.input_labels), outputs=[*commands, *outs],
        states=[*exo.state_labels, *(f"eta{k}" for k in range(nz))],
        name=f"{label}_exact_reference",
    )
    return ExactAxis(label, exo, Pi, Gamma, V, W, Lam, M, ref)


# --------------------------------------------------------------------------- figures as flown


def flown_axis(G: ct.StateSpace, chain_axis: ct.StateSpace, matched: Sequence[str],
               dt: float = DT) -> ct.StateSpace:
    """The linear loop as flown at ``dt``: a discrete feedforward chain (exact or LMI) → held
    commands → G with its feedbacks (11)–(12) closed on the *sampled* states, as ``loop.py``
    does it (:func:`ifs_testbed.plant.sampled_plant`, gains from
    :func:`ifs_testbed.plant.feedback_gain`). Inputs ``pilot_<role>``; outputs ``host_<y>``
    (samples of G's matched outputs), ``model_<y>``, and ``cmd_<input>`` (feedforward +
    feedback, the total deviation command held over the sample).
    """
    from ..plant import feedback_gain, sampled_plant

    C = _matrices(G)[2]
    K = feedback_gain(G)
    n = K.shape[1]
    Gs = sampled_plant(G, dt)
    Afb, Bd = np.asarray(Gs.A), np.asarray(Gs.B)  # Afb = A_d + B_d K
    Ac, Bc, Cc, Dc = _matrices(chain_axis)
    outs = list(chain_axis.output_labels)
    cu = [outs.index(c) for c in G.input_labels]
    cy = [outs.index(f"model_{y}") for y in matched]
    nc = Ac.shape[0]
    # state [x_chain; x]: the command at sample k is Cu xc + Du p + K x.
    Acl = np.block([[Ac, np.zeros((nc, n))], [Bd @ Cc[cu], Afb]])
    Bcl = np.vstack([Bc, Bd @ Dc[cu]])
    Ccl = np.vstack([
        np.hstack([np.zeros((len(matched), nc)), C]),
        np.hstack([Cc[cy], np.zeros((len(cy), n))]),
        np.hstack([Cc[cu], K]),
    ])
    Dcl = np.vstack([np.zeros((len(matched), Bc.shape[1])), Dc[cy], Dc[cu]])
    return ct.ss(Acl, Bcl, Ccl, Dcl, dt, inputs=list(chain_axis.input_labels),
                 outputs=[*(f"host_{y}" for y in matched), *(f"model_{y}" for y in matched),
                          *(f"cmd_{c}" for c in G.input_labels)],
                 name=f"{chain_axis.name}_flown")


def mismatch(flown: ct.StateSpace, pilot: str, output: str, omega: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray]:
    """Host as flown over model, ``host_<output>/model_<output>`` per ``pilot_<pilot>`` input,
    at the frequencies ``omega`` (rad/s): (gain dB, phase deg, unwrapped)."""
    sub = flown[[f"host_{output}", f"model_{output}"], f"pilot_{pilot}"]
    z = np.exp(1j * np.asarray(omega, dtype=float) * float(flown.dt))
    A, B, C, D = _matrices(sub)
    resp = np.array([C @ np.linalg.solve(zk * np.eye(A.shape[0]) - A, B) + D for zk in z])[..., 0]
    ratio = resp[:, 0] / resp[:, 1]
    return 20 * np.log10(np.abs(ratio)), np.degrees(np.unwrap(np.angle(ratio)))


DELAY_BAND = (1.0, 10.0)
"""Band (rad/s) over which the added equivalent delay is fitted to the mismatch phase."""


def equivalent_delay(omega: np.ndarray, phase_deg: np.ndarray) -> float:
    """Added equivalent delay τ (s): the least-squares fit of −ωτ to the mismatch phase."""
    w = np.asarray(omega, dtype=float)
    ph = np.radians(np.asarray(phase_deg, dtype=float))
    return float(-(w @ ph) / (w @ w))


def minimal_filter(target, plants, tau_s: float,
                   role_tau_s: tuple[tuple[str, float], ...] | None = None) -> PilotFilter:
    """The shortest pilot filter the exact feedforward can fly for (target, plants): per axis the
    lowest order (1, 2 or 3) whose regulator equations (X2)–(X3), with a direct term where the
    structure allows one, have a solution; time constants ``tau_s`` on the stick and pedals and
    ``role_tau_s`` (None: :data:`MINIMAL_ROLE_TAU_S`, read at the call) (issue 24)."""
    from ..signals import LAT_COMMANDS, LAT_MATCHED, LON_COMMANDS, LON_MATCHED

    role_tau_s = MINIMAL_ROLE_TAU_S if role_tau_s is None else tuple(role_tau_s)
    orders = []
    for axis, matched, commands in (("longitudinal", LON_MATCHED, LON_COMMANDS),
                                    ("lateral", LAT_MATCHED, LAT_COMMANDS)):
        for order in (1, 2, 3):
            try:
                exact_axis(getattr(target, axis), getattr(plants, axis), matched, commands, axis,
                           PilotFilter(tau_s, (order, order), role_tau_s))
            except RegulatorError:
                continue
            orders.append(order)
            break
        else:
            raise RegulatorError(f"{axis}: no pilot filter of order 1-3 lets the exact "
                                 "feedforward follow this target; use the LMI inverse")
    return PilotFilter(tau_s, (orders[0], orders[1]), role_tau_s)
