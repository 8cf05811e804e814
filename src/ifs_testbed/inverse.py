"""The right inverse Ḡ of (G, W): generalized plant (5), LMIs (7)–(8), formula (6), and the
strategy that makes the solve reliable on badly scaled plants (docs/inverse.md).

``design_inverse(G, W)`` returns an :class:`AxisDesign` only after :mod:`verify` has checked it
independently (H∞ norm two ways, stability, D = 0, full order, the 50 Hz cascade, Lemma 1).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field, replace
from typing import Any

import control as ct
import cvxpy as cp
import numpy as np
import scipy.linalg as sla

from . import ssjson, verify
from .errors import DesignError, PlantError
from .weights import user_weight

SPEC = 0.15
"""The paper's design specification: every Lemma-1 figure over 0–2 rad/s below 15 % (II.B)."""


# ----------------------------------------------------------------------------------------------
# Input checks


def check_plant(G: ct.StateSpace) -> None:
    """Refuse a G for which no stable right inverse (Definition 1) exists, saying why."""
    if not isinstance(G, ct.StateSpace):
        raise PlantError(f"plant must be a control.StateSpace, got {type(G).__name__}")
    if G.dt not in (0, None):
        raise PlantError("plant must be continuous-time (dt = 0); the inverse is designed in s")
    p, m = G.noutputs, G.ninputs
    if p != m:
        raise PlantError(
            f"plant is {p}x{m} (outputs x inputs); the method needs a square G: "
            "match as many outputs as there are inputs"
        )
    mats = [np.asarray(M, dtype=float) for M in (G.A, G.B, G.C, G.D)]
    if not all(np.all(np.isfinite(M)) for M in mats):
        raise PlantError("plant has non-finite entries")
    if G.nstates == 0:
        raise PlantError("plant has no states; a static plant needs no dynamic inverse")
    eig = np.linalg.eigvals(G.A)
    if np.any(eig.real >= 0):
        worst = eig[np.argmax(eig.real)]
        raise PlantError(
            f"plant is unstable (pole {worst:.4g}); Definition 1 needs a stable G: "
            "close a stabilizing feedback first (the paper's (11)-(12))"
        )
    # Normal rank: G(s) must be invertible at generic points.
    A, B, C, D = mats
    for s in (0.37 + 1.3j, 2.9 + 0.4j, 11.0 + 7.0j):
        H = C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, B) + D
        sv = np.linalg.svd(H, compute_uv=False)
        if sv[-1] <= 1e-10 * sv[0]:
            raise PlantError(
                f"plant is not right-invertible (G(s) has rank {int(np.sum(sv > 1e-10 * sv[0]))} "
                f"< {p} at s = {s}): an input or output is redundant"
            )
    from .plant import transmission_zeros

    z = np.asarray(transmission_zeros(G), dtype=complex)
    scale = max(1.0, float(np.max(np.abs(eig))))
    bad = z[z.real >= -1e-9 * scale]
    if bad.size:
        raise PlantError(
            "plant has right-half-plane (or imaginary-axis) transmission zeros "
            f"{', '.join(f'{x:.4g}' for x in bad)}: a stable right inverse would cancel them; "
            "choose other outputs or inputs"
        )


# ----------------------------------------------------------------------------------------------
# Generalized plant (5), LMIs (7)-(8), formula (6)


@dataclass
class GeneralizedPlant:
    """{A, B1, B2, C1, D11, D12} of (5); C2 = 0, D21 = I, D22 = 0 (the controller sees w only)."""

    A: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    C1: np.ndarray
    D11: np.ndarray
    D12: np.ndarray


def generalized_plant(G: ct.StateSpace, W: ct.StateSpace) -> GeneralizedPlant:
    """Eq. (5): states [x_p; x_w], inputs [w; u], outputs z = W(Gu − w) and y = w."""
    Ap, Bp, Cp, Dp = (np.asarray(M, dtype=float) for M in (G.A, G.B, G.C, G.D))
    Aw, Bw, Cw, Dw = (np.asarray(M, dtype=float) for M in (W.A, W.B, W.C, W.D))
    n1, n2, p = Ap.shape[0], Aw.shape[0], Cp.shape[0]
    A = np.block([[Ap, np.zeros((n1, n2))], [Bw @ Cp, Aw]])
    B1 = np.vstack([np.zeros((n1, p)), -Bw])
    B2 = np.vstack([Bp, Bw @ Dp])
    C1 = np.hstack([Dw @ Cp, Cw])
    return GeneralizedPlant(A, B1, B2, C1, -Dw, Dw @ Dp)


def solve_lmis(P: GeneralizedPlant, eps: float) -> tuple[str, dict | None]:
    """Feasibility of (7) ≥ εI and (8) ≤ −εI (γ = 1) in cvxpy + Clarabel.

    Returns (solver status, the decision variables or None).
    """
    A, B1, B2, C1, D11, D12 = P.A, P.B1, P.B2, P.C1, P.D11, P.D12
    n, m, pw, pz = A.shape[0], B2.shape[1], B1.shape[1], C1.shape[0]
    Pf = cp.Variable((n, n), symmetric=True)
    Pg = cp.Variable((n, n), symmetric=True)
    L = cp.Variable((n, n))
    Wf = cp.Variable((m, n))
    Wg = cp.Variable((n, pw))
    Qf = A @ Pf + Pf @ A.T + B2 @ Wf + Wf.T @ B2.T
    Q31 = C1 @ Pf + D12 @ Wf
    Qg = Pg @ A + A.T @ Pg
    Q24 = Pg @ B1 + Wg
    M8 = cp.bmat([
        [Qf, L.T + A, Q31.T, B1],
        [L + A.T, Qg, C1.T, Q24],
        [Q31, C1, -np.eye(pz), D11],
        [B1.T, Q24.T, D11.T, -np.eye(pw)],
    ])
    M7 = cp.bmat([[Pf, np.eye(n)], [np.eye(n), Pg]])
    cons = [
        (M8 + M8.T) / 2 << -eps * np.eye(M8.shape[0]),
        (M7 + M7.T) / 2 >> eps * np.eye(2 * n),
    ]
    prob = cp.Problem(cp.Minimize(0), cons)
    try:
        with warnings.catch_warnings():  # "inaccurate" is reported in the status instead
            warnings.simplefilter("ignore", UserWarning)
            prob.solve(solver=cp.CLARABEL)
    except cp.error.SolverError:
        return "Clarabel numerical error", None
    if prob.status not in ("optimal", "optimal_inaccurate") or Pf.value is None:
        return str(prob.status), None
    return str(prob.status), {"Pf": Pf.value, "Pg": Pg.value, "L": L.value, "Wf": Wf.value,
                              "Wg": Wg.value}


def controller_from_lmi(P: GeneralizedPlant, X: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Formula (6): Ak = (−Pg⁻¹L + B2 Wf + A Pf) S⁻¹, Bk = −Pg⁻¹ Wg, Ck = Wf S⁻¹, S = Pf − Pg⁻¹."""
    Pf, Pg, L, Wf, Wg = (np.asarray(X[k]) for k in ("Pf", "Pg", "L", "Wf", "Wg"))
    Pf = (Pf + Pf.T) / 2
    Pg = (Pg + Pg.T) / 2
    Pgi = np.linalg.inv(Pg)
    S = Pf - Pgi
    Si = np.linalg.inv(S)
    Ak = (-Pgi @ L + P.B2 @ Wf + P.A @ Pf) @ Si
    Bk = -Pgi @ Wg
    Ck = Wf @ Si
    return Ak, Bk, Ck


# ----------------------------------------------------------------------------------------------
# Strategy: scalings, DC correction, balancing


@dataclass(frozen=True)
class Strategy:
    """One way of posing the solve (docs/inverse.md)."""

    name: str
    input_scaling_radps: float | None = 20.0  # None: no input scaling
    state_scaling: bool = True  # diagonal scaling from the Gramians of (5)
    eps: float = 1e-7  # strict margin of (7)-(8)
    gamma: float = 1.0  # the LMI bound; >1 only as a documented fallback
    freq_scale: float = 1.0  # solve in s~ = s/alpha (time scaling), undone on Ak, Bk
    weight_floor: float = 0.0  # solve with Aw shifted to at most -floor (rad/s); verify with W

    def describe(self) -> dict:
        return {"name": self.name, "input_scaling_radps": self.input_scaling_radps,
                "state_scaling": self.state_scaling, "eps": self.eps, "gamma_bound": self.gamma,
                "freq_scale": self.freq_scale, "weight_floor_radps": self.weight_floor}


STRATEGIES: tuple[Strategy, ...] = (
    Strategy("frequency scaling 8", freq_scale=8.0),
    Strategy("frequency scaling 8, input scaling at 60 rad/s, solve-weight pole 0.05 rad/s",
             freq_scale=8.0, input_scaling_radps=60.0, weight_floor=0.05),
    Strategy("frequency scaling 10, input scaling at 60 rad/s", freq_scale=10.0,
             input_scaling_radps=60.0),
    Strategy("frequency scaling 5, LMI bound 1.05, eps 1e-6", freq_scale=5.0, gamma=1.05,
             eps=1e-6),
)
"""The conditionings of the solve, tried in order (:func:`design_inverse`). Each is there because
measurement needs it (docs/inverse.md, "Why these four"; ``benchmarks/bench_design.py --matrix``
solves every conditioning at every bound on 39 conditions): the first alone gives a verified
longitudinal design at 37 of 39 conditions (3 lateral); the second is the lateral axis's (39 of
39) and gives no longitudinal design at its bound 1, the phugoid sitting in the band its relaxed
weight stops weighting; the third and fourth rescue the longitudinal conditions the first
misses. The 14-entry ladder this replaces gave the same hit rate (39/39 both axes) with a
higher longitudinal γ_d (median 0.811 against 0.804, ≤ 0.8 at 17 against 19 of 39) in more time.

The LMI bound is only a means: a design is judged by its verified norm after the DC correction,
which is often well below the bound."""

GOOD_GAMMA_D = 0.8
"""Strategies are tried, and bounds tightened, until a candidate's screened 50 Hz γ_d as flown is
at or below this (issue 11's goal); then the candidate with the smallest γ_d that passes the full
verification is returned."""
POLISH_TRIES = 2
"""At most this many strategies after the first that gives γ, γ_d < 1."""
TIGHTEN_BOUNDS = (0.8, 0.65, 0.5)
"""LMI bounds tried in turn below a strategy's own once it gives γ < 1, while each solves,
verifies and lowers γ_d: the bound is minimized by a descending search, because Clarabel stops
with a numerical failure near the optimum, where S = Pf − Pg⁻¹ turns singular (docs/inverse.md)."""

FALLBACK_BOUNDS = (1.3, 1.6, 2.0, 3.0)
"""LMI bounds tried (frequency scaling 5) if no strategy reaches γ < 1: the result must still
meet the paper's 15 % Lemma-1 spec and is flagged ``meets_definition1 = False``. Never reached on
this host's 39 measured conditions; kept for other hosts and weights, where it costs nothing
unless every strategy has failed."""

ACCEPTANCE: dict[str, tuple[float, float]] = {
    "definition 1 at 50 Hz": (1.0, 1.0),
    "definition 1": (1.0, np.inf),
    "spec only": (np.inf, np.inf),
}
"""Acceptance tiers, best first, and the (γ, γ_d) each one requires to be below."""


def acceptance_tier(gamma: float, gamma_d: float) -> str:
    """The best tier of :data:`ACCEPTANCE` that (γ, γ_d as flown) meets."""
    return next(k for k, (g, gd) in ACCEPTANCE.items() if gamma < g and gamma_d < gd)


def input_scaling(G: ct.StateSpace, w: float) -> np.ndarray:
    """Diagonal Su so that the rows of (G·Su)⁻¹(jw) = Su⁻¹G⁻¹(jw) have equal size.

    Each input is measured in units of the command it takes to move the outputs at ``w`` rad/s,
    so that the inverse's output channels, hence Ck, have comparable entries.
    """
    H = verify.freqresp(G, np.array([w]))[0]
    Gi = np.linalg.inv(H)
    rows = np.linalg.norm(Gi, axis=1)
    return np.diag(rows / np.exp(np.mean(np.log(rows))))


def gramian_scaling(P: GeneralizedPlant) -> np.ndarray:
    """Diagonal T (x̃ = T x) equalizing the diagonals of the controllability and observability
    Gramians of (A, [B1 B2], C1): T_ii = (Wo_ii / Wc_ii)^(1/4)."""
    B = np.hstack([P.B1, P.B2])
    Wc = sla.solve_continuous_lyapunov(P.A, -B @ B.T)
    Wo = sla.solve_continuous_lyapunov(P.A.T, -P.C1.T @ P.C1)
    dc, do = np.abs(np.diag(Wc)), np.abs(np.diag(Wo))
    tiny = 1e-300
    t = ((do + tiny) / (dc + tiny)) ** 0.25
    t = t / np.exp(np.mean(np.log(t)))
    return np.diag(t)


def _transform(P: GeneralizedPlant, T: np.ndarray) -> GeneralizedPlant:
    Ti = np.linalg.inv(T)
    return GeneralizedPlant(T @ P.A @ Ti, T @ P.B1, T @ P.B2, P.C1 @ Ti, P.D11, P.D12)


def dc_correct(G: ct.StateSpace, Ak: np.ndarray, Bk: np.ndarray, Ck: np.ndarray) -> np.ndarray:
    """Bk·(G(0)Ḡ(0))⁻¹, so that G(0)Ḡ(0) = I exactly (W(0) = 1e4 amplifies any DC residue)."""
    G0 = np.asarray(ct.dcgain(G)).reshape(G.noutputs, G.ninputs)
    K0 = -Ck @ np.linalg.solve(Ak, Bk)
    return Bk @ np.linalg.inv(G0 @ K0)


def balance(K: ct.StateSpace) -> ct.StateSpace:
    """A balanced realization of the stable inverse, same order (square-root method on the
    Gramians); falls back to the input if the Gramians are not positive definite."""
    try:
        Kb = ct.balred(K, K.nstates, method="truncate")
    except Exception as exc:  # slycot raises its own error types
        raise DesignError(f"cannot balance the inverse ({exc})") from None
    if Kb.nstates != K.nstates:
        raise DesignError(f"balancing changed the inverse's order ({K.nstates} -> {Kb.nstates})")
    return ct.ss(Kb.A, Kb.B, Kb.C, np.zeros_like(np.asarray(Kb.D)))


def raw_inverse(G: ct.StateSpace, W: ct.StateSpace, s: Strategy
                ) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray] | None, dict]:
    """LMIs (7)–(8) under strategy ``s`` and formula (6), in G's own units and time: (Ak, Bk, Ck)
    before the DC correction, or None, and a record. The LMI certifies ‖W(GḠ − I)‖∞ < the bound
    of ``s`` for this Ḡ (with the solve weight if ``s`` moves W's pole)."""
    rec: dict[str, Any] = s.describe()
    t0 = time.perf_counter()
    m = G.ninputs
    Su = input_scaling(G, s.input_scaling_radps) if s.input_scaling_radps else np.eye(m)
    a = s.freq_scale
    Gs = ct.ss(G.A / a, G.B @ Su / a, G.C, G.D @ Su)
    Aw = np.asarray(W.A, dtype=float)
    if s.weight_floor and Aw.size:
        Aw = Aw - np.diag(np.maximum(0.0, s.weight_floor + np.diag(Aw)))
    Wl = ct.ss(Aw / a, W.B / a, W.C / s.gamma, W.D / s.gamma)
    P = generalized_plant(Gs, Wl)
    T = gramian_scaling(P) if s.state_scaling else np.eye(P.A.shape[0])
    Pt = _transform(P, T)
    status, X = solve_lmis(Pt, s.eps)
    rec["solver_status"] = status
    rec["solve_time_s"] = time.perf_counter() - t0
    if X is None:
        rec["outcome"] = f"LMI infeasible or failed ({status})"
        return None, rec
    try:
        Ak, Bk, Ck = controller_from_lmi(Pt, X)
    except np.linalg.LinAlgError as exc:
        rec["outcome"] = f"formula (6) failed ({exc})"
        return None, rec
    # undo the input scaling on Ck and the frequency scaling on Ak, Bk
    return (Ak * a, Bk * a, Su @ Ck), rec


def attempt(G: ct.StateSpace, W: ct.StateSpace, s: Strategy) -> tuple[ct.StateSpace | None, dict]:
    """One solve with strategy ``s`` (:func:`raw_inverse`), DC-corrected and balanced: returns
    (continuous Ḡ or None, a record)."""
    t0 = time.perf_counter()
    raw, rec = raw_inverse(G, W, s)
    if raw is None:
        return None, rec
    Ak, Bk, Ck = raw
    m = G.ninputs
    try:
        rec["raw_max_entry"] = float(max(np.abs(Ak).max(), np.abs(Bk).max(), np.abs(Ck).max()))
        if np.any(np.linalg.eigvals(Ak).real >= 0):
            rec["outcome"] = "formula (6) gave an unstable Ak"
            return None, rec
        Bk = dc_correct(G, Ak, Bk, Ck)
        K = balance(ct.ss(Ak, Bk, Ck, np.zeros((m, G.noutputs))))
    except (np.linalg.LinAlgError, DesignError) as exc:
        rec["outcome"] = f"controller construction failed ({exc})"
        return None, rec
    rec["balanced_max_entry"] = float(max(np.abs(K.A).max(), np.abs(K.B).max(),
                                          np.abs(K.C).max()))
    rec["time_s"] = time.perf_counter() - t0
    return K, rec


# ----------------------------------------------------------------------------------------------
# The result


@dataclass
class AxisDesign:
    """A verified right inverse of one axis (Definition 1), with its certificate."""

    plant: ct.StateSpace
    weight: ct.StateSpace
    inverse: ct.StateSpace  # continuous, balanced, D = 0
    inverse_discrete: ct.StateSpace  # Tustin at 0.02 s
    gamma: float  # independent ‖W(GḠ − I)‖∞ (max of SLICOT and sweep)
    gamma_discrete: float  # ‖W_d(Q_d − I)‖∞ of the 50 Hz cascade as flown (sampled feedbacks)
    lemma1: dict  # {"continuous"|"discrete": {"0-2"|"2-10": figures}}
    solve_time_s: float
    strategy: list[dict] = field(default_factory=list)  # every attempt, in order
    acceptance: str = ""  # "definition 1 at 50 Hz" | "definition 1" | "spec only"
    verification: dict = field(default_factory=dict)

    @property
    def meets_definition1(self) -> bool:
        return self.gamma < 1.0

    def to_dict(self) -> dict:
        return {
            "plant": ssjson.to_dict(self.plant),
            "weight": ssjson.to_dict(self.weight),
            "inverse": ssjson.to_dict(self.inverse),
            "inverse_discrete": ssjson.to_dict(self.inverse_discrete),
            "gamma": self.gamma,
            "gamma_discrete": self.gamma_discrete,
            "lemma1": self.lemma1,
            "solve_time_s": self.solve_time_s,
            "strategy": self.strategy,
            "acceptance": self.acceptance,
            "meets_definition1": self.meets_definition1,
            "verification": self.verification,
        }

    @classmethod
    def from_dict(cls, d: dict) -> AxisDesign:
        return cls(
            plant=ssjson.from_dict(d["plant"], "plant"),
            weight=ssjson.from_dict(d["weight"], "weight"),
            inverse=ssjson.from_dict(d["inverse"], "inverse"),
            inverse_discrete=ssjson.from_dict(d["inverse_discrete"], "inverse_discrete"),
            gamma=float(d["gamma"]),
            gamma_discrete=float(d.get("gamma_discrete", float("nan"))),
            lemma1=dict(d.get("lemma1", {})),
            solve_time_s=float(d.get("solve_time_s", float("nan"))),
            strategy=list(d.get("strategy", [])),
            acceptance=str(d.get("acceptance", "")),
            verification=dict(d.get("verification", {})),
        )


def _label(K: ct.StateSpace, G: ct.StateSpace, dt: float = 0.0) -> ct.StateSpace:
    return ct.ss(K.A, K.B, K.C, K.D, dt,
                 states=[f"xk{i}" for i in range(K.nstates)],
                 inputs=[f"{y}_ref" for y in G.output_labels],
                 outputs=list(G.input_labels), name="Gbar_d" if dt else "Gbar")


@dataclass
class _Candidate:
    K: ct.StateSpace
    Kd: ct.StateSpace
    v: verify.Verification
    rec: dict

    @property
    def tier(self) -> str:
        return acceptance_tier(self.v.gamma, self.v.gamma_discrete)


def _try(G: ct.StateSpace, W: ct.StateSpace, s: Strategy, order: int,
         records: list[dict]) -> _Candidate | None:
    """One attempt, screened (SLICOT norms, stability, order, D = 0, the Lemma-1 spec; no
    sweeps); its record is appended to ``records``."""
    K, rec = attempt(G, W, s)
    records.append(rec)
    if K is None:
        return None
    t_screen = time.perf_counter()
    Kd = verify.discretize_inverse(K)
    v = verify.check_design(G, W, K, Kd, order=order, gamma_max=np.inf, spec=SPEC, sweep=False)
    rec["gamma"] = v.gamma
    rec["gamma_discrete"] = v.gamma_discrete
    rec["failures"] = v.failures
    rec["outcome"] = "screened" if v.ok else "failed screening"
    rec["screen_time_s"] = time.perf_counter() - t_screen
    return _Candidate(K, Kd, v, rec) if v.ok else None


def _tightened(G: ct.StateSpace, W: ct.StateSpace, s: Strategy, first: _Candidate, order: int,
               records: list[dict]) -> list[_Candidate]:
    """``first`` and the candidates of ``s`` at the lower bounds :data:`TIGHTEN_BOUNDS`, for as
    long as γ_d > :data:`GOOD_GAMMA_D` and each solves, screens with γ < 1 and lowers γ_d."""
    out = [first]
    for bound in (b for b in TIGHTEN_BOUNDS if b < s.gamma):
        if out[-1].v.gamma_discrete <= GOOD_GAMMA_D:
            break
        c = _try(G, W, replace(s, name=f"{s.name}, LMI bound {bound:g}", gamma=bound), order,
                 records)
        if c is None or c.v.gamma >= 1.0 or c.v.gamma_discrete >= out[-1].v.gamma_discrete:
            break
        out.append(c)
    return out


def _search(G: ct.StateSpace, W: ct.StateSpace, strategies: tuple[Strategy, ...], order: int,
            records: list[dict]) -> list[_Candidate]:
    """Every screened candidate of the strategies tried (docs/inverse.md, "The search")."""
    found: list[_Candidate] = []
    extra = 0
    for s in strategies:
        best = [c for c in found if c.tier == "definition 1 at 50 Hz"]
        if best:
            if min(c.v.gamma_discrete for c in best) <= GOOD_GAMMA_D or extra >= POLISH_TRIES:
                break
            extra += 1
        c = _try(G, W, s, order, records)
        if c is None:
            continue
        found.extend(_tightened(G, W, s, c, order, records) if c.v.gamma < 1.0 else [c])
    if not any(c.tier != "spec only" for c in found):
        for g in FALLBACK_BOUNDS:
            c = _try(G, W, Strategy(f"fallback: frequency scaling 5, LMI bound {g:g}",
                                    freq_scale=5.0, gamma=g), order, records)
            if c is not None:
                found.append(c)
                break
    return found


def _verified(G: ct.StateSpace, W: ct.StateSpace, found: list[_Candidate], order: int
              ) -> tuple[_Candidate, verify.Verification, str] | None:
    """The screened candidate of the best tier (:data:`ACCEPTANCE`), smallest γ_d within it,
    that passes the full verification (:func:`verify.check_design`: SLICOT and sweeps agreeing,
    the Lemma-1 spec) *in that tier*, judged on the full figures. A candidate that the full
    check demotes is kept in reserve; failures are put in the candidates' records."""
    tiers = list(ACCEPTANCE)
    reserve: list[tuple[_Candidate, verify.Verification, str]] = []
    for c in sorted(found, key=lambda c: (tiers.index(c.tier), c.v.gamma_discrete)):
        t = time.perf_counter()
        v = verify.check_design(G, W, _label(c.K, G), _label(c.Kd, G, c.Kd.dt), order=order,
                                gamma_max=np.inf, spec=SPEC)
        c.rec["verify_time_s"] = time.perf_counter() - t
        c.rec.update(gamma=v.gamma, gamma_discrete=v.gamma_discrete, failures=v.failures)
        if not v.ok:
            c.rec["outcome"] = "failed verification"
            continue
        tier = acceptance_tier(v.gamma, v.gamma_discrete)
        if tier == c.tier:
            return c, v, tier
        c.rec["outcome"] = f"verified, demoted to '{tier}'"
        reserve.append((c, v, tier))
    return min(reserve, key=lambda r: (tiers.index(r[2]), r[1].gamma_discrete), default=None)


def _no_design_message(records: list[dict]) -> str:
    lines = []
    for r in records:
        got = (f", gamma {r['gamma']:.3g}, 50 Hz {r['gamma_discrete']:.3g}"
               if "gamma" in r else "")
        fails = f" [{'; '.join(r['failures'])}]" if r.get("failures") else ""
        lines.append(f"{r['name']}: {r.get('outcome')}{got}{fails}")
    return "no strategy produced a verified right inverse: " + " | ".join(lines)


def design_inverse(G: ct.StateSpace, W: ct.StateSpace | None = None,
                   strategies: tuple[Strategy, ...] = STRATEGIES) -> AxisDesign:
    """The verified full-order right inverse of (G, W) (Definition 1, LMIs (7)–(8), formula (6)).

    ``W`` defaults to the paper's (13)/(14). Every candidate is screened (stable, D = 0, order
    n_G + n_W, SLICOT norms continuous and for the 50 Hz cascade as flown, Tustin Ḡ stable,
    Lemma-1 figures over 0–2 rad/s ≤ 15 %). Strategies are tried in order; one that gives γ < 1
    has its LMI bound tightened (:data:`TIGHTEN_BOUNDS`); the search stops once a candidate has
    γ_d ≤ :data:`GOOD_GAMMA_D` or :data:`POLISH_TRIES` more strategies were tried. The candidate
    of the best acceptance tier (:data:`ACCEPTANCE`) with the smallest γ_d as flown that passes
    the full, independent verification (:func:`verify.check_design`: SLICOT and the sweeps agree
    within 1 %, continuous and as flown) is returned:

    1. ``"definition 1 at 50 Hz"``: γ < 1 and γ_d < 1;
    2. ``"definition 1"``: γ < 1;
    3. ``"spec only"``: a fallback bound (:data:`FALLBACK_BOUNDS`) whose design meets the 15 %
       spec (γ ≥ 1, ``meets_definition1`` False).

    Raises :class:`DesignError` listing what every strategy achieved if none is acceptable.
    """
    t_start = time.perf_counter()
    check_plant(G)
    W = user_weight(W, G.noutputs)
    order = G.nstates + W.nstates
    records: list[dict] = []
    found = _search(G, W, strategies, order, records)
    chosen = _verified(G, W, found, order)
    if chosen is None:
        raise DesignError(_no_design_message(records))
    c, v, acceptance = chosen
    c.rec["outcome"] = "checks passed"  # the full verification, with its tier's thresholds
    c.rec["accepted"] = acceptance
    Gbar, Gbar_d = _label(c.K, G), _label(c.Kd, G, c.Kd.dt)
    return AxisDesign(
        plant=G,
        weight=W,
        inverse=Gbar,
        inverse_discrete=Gbar_d,
        gamma=v.gamma,
        gamma_discrete=v.gamma_discrete,
        lemma1=v.lemma1,
        solve_time_s=time.perf_counter() - t_start,
        strategy=records,
        acceptance=acceptance,
        verification=v.to_dict(),
    )
