"""Qualification study (issue 24): the objective tests of a ground simulator, run on the host
against the target itself, per target and configuration, with the tolerances of 14 CFR Part 60
(:mod:`ifs_testbed.analysis.qualification`). Its runs are full-length manoeuvres
(``qual-phugoid``, ``qual-dutch-roll``, ``qual-roll-step`` and the elevator doublet) in
``DIR/qualification/``; the table is ``DIR/qualification.csv``."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from ..analysis.qualification import SOURCE, TESTS, TRANSPORT_DELAY_S
from ..runs import RunSpec, run_all
from . import StudyContext


@dataclass(frozen=True)
class QualificationStudy:
    """Every test of :data:`~ifs_testbed.analysis.qualification.TESTS` for every target ×
    configuration of the context."""

    name: str = "qualification"

    def run(self, ctx: StudyContext) -> pd.DataFrame:
        scenarios = sorted({scenario for scenario, _ in TESTS.values()})
        specs = [RunSpec(target=t, scenario=s, design_path=str(ctx.design_path), feedforward=ff,
                         feedback=fb, **ctx.flight)
                 for ff, fb in ctx.configs for t in ctx.targets for s in scenarios]
        outcomes = run_all(specs, Path(ctx.out_dir) / self.name, ctx.executor,
                           progress=ctx.progress)
        rows: list[dict] = []
        for o in outcomes:
            rows += _rows(o)
        return pd.DataFrame(rows)

    def figure(self, table: pd.DataFrame, path: Path) -> Path | None:
        return None  # the manoeuvres' time histories are in DIR/qualification/runs/

    def section(self, table: pd.DataFrame, figure: Path | None, out_dir: Path) -> list[str]:
        return report_section(table)


def _rows(o) -> list[dict]:
    """The test rows of one finished run (or one row saying why it did not finish)."""
    spec = o.spec
    who = {"target": Path(spec.target).stem, "feedforward": spec.feedforward,
           "feedback": spec.feedback}
    if not o.finished:
        return [who | {"entry": "–", "test": Path(spec.scenario).stem, "quantity": "not flown",
                       "error": o.error, "pass": False}]
    history = pd.read_csv(o.path / "timeseries.csv")
    trim = json.loads((o.path / "metrics.json").read_text())["info"]["trim"]
    context = {"dt": spec.dt, "u0": trim["u_mps"], "theta0": trim["theta_rad"]}
    rows = []
    for scenario, test in TESTS.values():
        if scenario == Path(spec.scenario).stem:
            rows += [who | r for r in test(history, context)]
    return rows


def _num(x) -> str:
    return "–" if x is None or x != x else f"{x:.3g}"


def report_section(table: pd.DataFrame) -> list[str]:
    """The qualification table: each test with its tolerance, host against target, pass/fail."""
    lines = ["## Qualification: the objective tests of a ground simulator, host against target",
             "", f"Tolerances from {SOURCE}: 2.c.9 phugoid dynamics, 2.c.10 short period "
             "dynamics, 2.d.2 roll response (rate), 2.d.7 Dutch roll. The transport-delay test "
             f"is ours, in the same form (≤ {1e3 * TRANSPORT_DELAY_S:.0f} ms after the target; "
             "docs/exact-inverse.md). An in-flight simulator's test differs from a ground "
             "simulator's: the validation data are the target's own response to the same pilot "
             "input (the `target_*` columns), the simulator is the host in flight at its own "
             "condition, and only the motion is compared (no control forces).", ""]
    if table.empty:
        return [*lines, "No test was run.", ""]
    lines += ["| target | feedforward + feedback | passed | tests |", "|---|---|---|---|"]
    for (t, ff, fb), g in table.groupby(["target", "feedforward", "feedback"], sort=False):
        failed = sorted(set(g.loc[~g["pass"], "test"]))
        lines.append(f"| {t} | {ff} + {fb} | {int(g['pass'].sum())} of {len(g)} | "
                     + ("all pass" if not failed else "fails: " + ", ".join(failed)) + " |")
    lines += ["", "| target | feedforward + feedback | entry | test | quantity | host | "
              "target | tolerance | pass |", "|---|---|---|---|---|---|---|---|---|"]
    for r in table.to_dict("records"):
        lines.append(f"| {r['target']} | {r['feedforward']} + {r['feedback']} | {r['entry']} | "
                     f"{r['test']} | {r['quantity']} | {_num(r.get('host_value'))} | "
                     f"{_num(r.get('target_value'))} | {r.get('tolerance', '–')} | "
                     f"{'pass' if r['pass'] else 'FAIL'} |")
    lines.append("")
    return lines
