"""Right-inverse design time per axis and the certificate figures, printed as tables.

Usage: python benchmarks/bench_design.py [--grid] [--repeat N] [--compare] [--matrix [--workers N]]

Times ``inverse.design_inverse`` (every strategy tried, each candidate's independent
verification, the final re-verification) per axis at the nominal condition, or on the 12-condition
grid (TAS 60, 66.5, 73, 80 m/s × altitude 0, 1520, 3000 m) with ``--grid``. Trim and linearization
are timed separately. The issue's target: both axes together in ≤ 5 s wall on 2 cores.

``--compare`` designs both axes on the 35-condition set (TAS 55–85 m/s × altitude 0–3000 m)
and the paper's four flight-test conditions twice: with the 14-strategy ladder that
``inverse.STRATEGIES`` replaced (:data:`LADDER_14`) and with ``inverse.STRATEGIES``, the same
search around both, and prints the hit rate (Definition 1 at 50 Hz: γ < 1 and γ_d < 1 as flown),
γ, γ_d as flown, solve time and the fastest pole of the inverse for each.

``--matrix`` is the measurement behind ``inverse.STRATEGIES``: every conditioning of
:data:`LADDER_14` solved at its own bound and at 0.8, 0.65 and 0.5 on the same 39 conditions, each
candidate screened and verified like a design, with no search around it. It prints, per axis, the
hit rate of every (conditioning, bound), and the best γ_d as flown that any of them reaches at each
condition (what no search over these conditionings can beat). About an hour of one core;
``--workers 2`` splits the conditions over two processes.
"""

from __future__ import annotations

import argparse
import itertools
import platform
import time

import numpy as np

from ifs_testbed import inverse, verify
from ifs_testbed.condition import NOMINAL, FlightCondition
from ifs_testbed.inverse import design_inverse
from ifs_testbed.plant import plants_at

GRID = [FlightCondition(t, h) for t, h in itertools.product((60.0, 66.5, 73.0, 80.0),
                                                            (0.0, 1520.0, 3000.0))]


def worst(fig: dict) -> float:
    return max(fig["diag_gain_error"], fig["phase_delay_fraction"], fig["offdiag_gain"])


def bench(condition: FlightCondition, repeat: int) -> list[dict]:
    t0 = time.perf_counter()
    P = plants_at(condition)
    t_plant = time.perf_counter() - t0
    rows = []
    for name in ("longitudinal", "lateral"):
        G = getattr(P, name)
        times = []
        for _ in range(repeat):
            t = time.perf_counter()
            d = design_inverse(G)
            times.append(time.perf_counter() - t)
        k = next(i for i, r in enumerate(d.strategy) if r.get("accepted"))
        rows.append({
            "condition": str(condition), "axis": name, "plant_s": t_plant,
            "wall_s": float(np.median(times)), "attempts": len(d.strategy),
            "lmi_s": sum(r.get("solve_time_s", 0.0) for r in d.strategy),
            "verify_s": sum(r.get("verify_time_s", 0.0) + r.get("screen_time_s", 0.0)
                            for r in d.strategy),
            "strategy": d.strategy[k]["name"], "gamma": d.gamma, "gamma_d": d.gamma_discrete,
            "acceptance": d.acceptance,
            "fastest_pole": float(np.abs(np.linalg.eigvals(d.inverse.A)).max()),
            "max_entry": float(max(np.abs(d.inverse.A).max(), np.abs(d.inverse.B).max(),
                                   np.abs(d.inverse.C).max())),
            **{f"{kind[0]}{band}": d.lemma1[kind][band]
               for kind in ("continuous", "discrete") for band in ("0-2", "2-10")},
        })
    return rows


COMPARE = [FlightCondition(t, h) for t, h in itertools.product(
    (55.0, 60.0, 65.0, 70.0, 75.0, 80.0, 85.0), (0.0, 750.0, 1500.0, 2250.0, 3000.0))] + [
    FlightCondition(65.0, 2000.0), FlightCondition(67.0, 1800.0), FlightCondition(70.0, 2200.0),
    FlightCondition(73.0, 2500.0)]


S = inverse.Strategy
LADDER_14 = (
    S("frequency scaling 5, input scaling at 60 rad/s", freq_scale=5.0, input_scaling_radps=60.0),
    S("frequency scaling 8", freq_scale=8.0),
    S("frequency scaling 8, input scaling at 60 rad/s, solve-weight pole 0.05 rad/s",
      freq_scale=8.0, input_scaling_radps=60.0, weight_floor=0.05),
    S("frequency scaling 5, input scaling at 60 rad/s, solve-weight pole 0.05 rad/s",
      freq_scale=5.0, input_scaling_radps=60.0, weight_floor=0.05),
    S("frequency scaling 5, eps 1e-8", freq_scale=5.0, eps=1e-8),
    S("frequency scaling 5", freq_scale=5.0),
    S("frequency scaling 5, input scaling at 60 rad/s, solve-weight pole 0.15 rad/s",
      freq_scale=5.0, input_scaling_radps=60.0, weight_floor=0.15),
    S("frequency scaling 10, input scaling at 60 rad/s", freq_scale=10.0,
      input_scaling_radps=60.0),
    S("frequency scaling 5, LMI bound 1.05, eps 1e-6", freq_scale=5.0, gamma=1.05, eps=1e-6),
    S("frequency scaling 5, solve-weight pole 0.015 rad/s, eps 1e-6", freq_scale=5.0,
      weight_floor=0.015, eps=1e-6),
    S("solve-weight pole 0.015 rad/s", weight_floor=0.015),
    S("frequency scaling 3, input scaling at 60 rad/s, solve-weight pole 0.15 rad/s",
      freq_scale=3.0, input_scaling_radps=60.0, weight_floor=0.15),
    S("frequency scaling 5, LMI bound 1.15", freq_scale=5.0, gamma=1.15),
    S("design.md recipe as is (no frequency scaling)"),
)
"""The ladder ``inverse.STRATEGIES`` had until the end of issue 11, in its order, for comparison."""
LADDERS = {"14-strategy ladder": LADDER_14, "inverse.STRATEGIES": inverse.STRATEGIES}


def compare() -> None:
    from ifs_testbed.errors import DesignError, TrimError

    print("\n| condition | axis | search | tier | γ | γ_d as flown | attempts | s | fastest pole |")
    print("|---|---|---|---|---|---|---|---|---|")
    stats: dict[tuple, list] = {}
    for c in COMPARE:
        try:
            P = plants_at(c)
        except TrimError as exc:
            print(f"| {c} | – | – | no trim: {exc} | | | | | |")
            continue
        for name in ("longitudinal", "lateral"):
            for kind, ladder in LADDERS.items():
                t = time.perf_counter()
                try:
                    d = design_inverse(getattr(P, name), strategies=ladder)
                except DesignError:
                    d = None
                dt = time.perf_counter() - t
                row = stats.setdefault((name, kind), [])
                if d is None:
                    row.append((False, np.nan, np.nan, dt))
                    print(f"| {c} | {name} | {kind} | none | | | | {dt:.2f} | |")
                    continue
                hit = d.acceptance == "definition 1 at 50 Hz"
                row.append((hit, d.gamma, d.gamma_discrete, dt))
                pole = float(np.abs(np.linalg.eigvals(d.inverse.A)).max())
                print(f"| {c} | {name} | {kind} | {d.acceptance} | {d.gamma:.3f} | "
                      f"{d.gamma_discrete:.3f} | {len(d.strategy)} | {dt:.2f} | {pole:.0f} |",
                      flush=True)
    print("\n| axis | search | hit rate | median γ_d | max γ_d | γ_d ≤ 0.8 | median s | max s |")
    print("|---|---|---|---|---|---|---|---|")
    for (name, kind), row in stats.items():
        hits = [r for r in row if r[0]]
        gd = np.array([r[2] for r in row])
        ts = np.array([r[3] for r in row])
        print(f"| {name} | {kind} | {len(hits)}/{len(row)} | {np.nanmedian(gd):.3f} | "
              f"{np.nanmax(gd):.3f} | {int(np.sum(gd <= 0.8))}/{len(row)} | "
              f"{np.median(ts):.2f} | {ts.max():.2f} |")


def _matrix_rows(c: FlightCondition) -> list[dict]:
    """Every conditioning of :data:`LADDER_14` at every bound, on both axes at ``c``."""
    import dataclasses
    import warnings

    from ifs_testbed.weights import user_weight

    warnings.simplefilter("ignore")
    P = plants_at(c)
    rows = []
    for name in ("longitudinal", "lateral"):
        G = getattr(P, name)
        W = user_weight(None, G.noutputs)
        for k, s in enumerate(LADDER_14):
            for bound in sorted({s.gamma, *inverse.TIGHTEN_BOUNDS}, reverse=True):
                t = time.perf_counter()
                K, _ = inverse.attempt(G, W, dataclasses.replace(s, gamma=bound))
                row = {"condition": str(c), "axis": name, "k": k, "bound": bound, "hit": False,
                       "lmi_s": time.perf_counter() - t}
                if K is not None:
                    v = verify.check_design(G, W, K, verify.discretize_inverse(K),
                                            gamma_max=np.inf, spec=inverse.SPEC)
                    row.update(hit=v.ok and v.gamma < 1 and v.gamma_discrete < 1,
                               gamma_d=v.gamma_discrete,
                               fastest=float(np.abs(np.linalg.eigvals(K.A)).max()))
                rows.append(row)
    return rows


def matrix(workers: int) -> None:
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    # spawn, not fork: Clarabel's threads do not survive a fork after a solve in the parent
    with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn")) as pool:
        rows = [r for rows in pool.map(_matrix_rows, COMPARE) for r in rows]
    for name in ("longitudinal", "lateral"):
        mine = [r for r in rows if r["axis"] == name]
        print(f"\n## {name}: (conditioning, bound) by hit rate over {len(COMPARE)} conditions")
        print("\n| conditioning | bound | hits | median γ_d of hits | γ_d ≤ 0.8 | median LMI s | "
              "median fastest pole |")
        print("|---|---|---|---|---|---|---|")
        keys = sorted({(r["k"], r["bound"]) for r in mine})
        table = []
        for k, b in keys:
            hits = [r for r in mine if (r["k"], r["bound"]) == (k, b) and r["hit"]]
            gd = [r["gamma_d"] for r in hits]
            table.append((len(hits), k, b, gd, np.median([r["lmi_s"] for r in mine
                                                          if (r["k"], r["bound"]) == (k, b)]),
                          [r["fastest"] for r in hits]))
        for n, k, b, gd, lmi, fast in sorted(table, key=lambda x: -x[0]):
            if n:
                print(f"| {LADDER_14[k].name} | {b:g} | {n} | {np.median(gd):.3f} | "
                      f"{sum(g <= 0.8 for g in gd)} | {lmi:.2f} | {np.median(fast):.0f} |")
        best = [min([r["gamma_d"] for r in mine if r["condition"] == str(c) and r["hit"]],
                    default=np.inf) for c in COMPARE]
        print(f"\nbest γ_d as flown reachable per condition: median {np.median(best):.3f}, "
              f"max {np.max(best):.3f}, ≤ 0.8 at {sum(b <= 0.8 for b in best)}/{len(best)}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", action="store_true", help="all 12 grid conditions")
    ap.add_argument("--repeat", type=int, default=3, help="timings per axis (median shown)")
    ap.add_argument("--compare", action="store_true",
                    help="the 14-strategy ladder against inverse.STRATEGIES on 35 + 4 conditions")
    ap.add_argument("--matrix", action="store_true",
                    help="every conditioning at every bound on 35 + 4 conditions (the evidence "
                         "behind inverse.STRATEGIES)")
    ap.add_argument("--workers", type=int, default=1, help="processes for --matrix")
    args = ap.parse_args()
    if args.matrix:
        matrix(args.workers)
        return
    if args.compare:
        compare()
        return
    conditions = GRID if args.grid else [NOMINAL]
    print(f"# bench_design on {platform.processor() or platform.machine()}, "
          f"python {platform.python_version()}, median of {args.repeat}")
    rows = [r for c in conditions for r in bench(c, args.repeat)]

    print("\n| condition | axis | wall s | attempts | LMI s | verify s | accepted strategy | "
          "γ | γ 50 Hz | fastest pole rad/s | max entry |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['condition']} | {r['axis']} | {r['wall_s']:.2f} | {r['attempts']} | "
              f"{r['lmi_s']:.2f} | {r['verify_s']:.2f} | {r['strategy']} | {r['gamma']:.3f} | "
              f"{r['gamma_d']:.3f} | {r['fastest_pole']:.0f} | {r['max_entry']:.0f} |")

    print("\nLemma-1 figures (max over the band): gain error |‖Qii‖−1|, delay as a fraction of "
          "the cycle |∠Qii|/2π, off-diagonal |Qij|")
    print("\n| condition | axis | band | cont. gain err | cont. delay | cont. off-diag | "
          "50 Hz gain err | 50 Hz delay | 50 Hz off-diag |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        for band in ("0-2", "2-10"):
            c, d = r[f"c{band}"], r[f"d{band}"]
            print(f"| {r['condition']} | {r['axis']} | {band} rad/s | "
                  f"{c['diag_gain_error']:.2%} | {c['phase_delay_fraction']:.2%} | "
                  f"{c['offdiag_gain']:.2%} | {d['diag_gain_error']:.2%} | "
                  f"{d['phase_delay_fraction']:.2%} | {d['offdiag_gain']:.2%} |")

    print("\n| condition | both axes wall s | ≤ 5 s |")
    print("|---|---|---|")
    by_cond: dict[str, float] = {}
    for r in rows:
        by_cond[r["condition"]] = by_cond.get(r["condition"], 0.0) + r["wall_s"]
    for c, t in by_cond.items():
        print(f"| {c} | {t:.2f} | {'yes' if t <= 5.0 else 'NO'} |")
    print(f"\nworst 0-2 rad/s figure over all rows: "
          f"{max(worst(r[k]) for r in rows for k in ('c0-2', 'd0-2')):.2%}; "
          f"largest γ {max(r['gamma'] for r in rows):.3f}, "
          f"largest 50 Hz γ {max(r['gamma_d'] for r in rows):.3f}")


if __name__ == "__main__":
    main()
