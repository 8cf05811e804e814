"""``ifs-testbed plot``: draw the figures of flown runs and fidelity sweeps from their files.

A run folder (``timeseries.csv``, ``metrics.json``: what ``fly`` and ``campaign`` write) gets its
comparison and input figures; a fidelity folder (``fidelity.json``) its mismatch Bode figures; a
campaign folder, those of every run and fidelity folder in it. Nothing is flown again. The
campaign draws only the figures its report shows (``--figures``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import IfsError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("plot", help="draw the figures of flown run or fidelity folders",
                       description=__doc__)
    p.add_argument("folders", nargs="+", type=Path, metavar="FOLDER",
                   help="run folders (DIR/runs/<run_id>), fidelity folders "
                        "(DIR/fidelity/<name>) or campaign folders (DIR)")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    for folder in args.folders:
        for path in draw(folder):
            print(f"wrote {path}")
    return 0


def draw(folder: Path) -> list[Path]:
    """The figures of one run, fidelity or campaign folder, drawn from its files."""
    import json

    if (folder / "runs").is_dir():  # a campaign: every folder of a flown run or fidelity set
        inner = [d for sub in ("runs", "fidelity") if (folder / sub).is_dir()
                 for d in sorted((folder / sub).iterdir())
                 if (d / "metrics.json").exists() or (d / "fidelity.json").exists()]
        return [p for d in inner for p in draw(d)]

    if (folder / "fidelity.json").exists():
        from ..studies.fidelity import draw_mismatch

        try:
            doc = json.loads((folder / "fidelity.json").read_text())
            configuration = (doc["feedforward"], doc["feedback"])
        except (OSError, ValueError, KeyError) as exc:
            raise IfsError(f"{folder}/fidelity.json is not a fidelity result ({exc})") from None
        return draw_mismatch(doc, folder, doc.get("target", folder.name), configuration)
    from ..flight import draw_figures
    from ..plots.flight import plot_flight

    return draw_figures(folder, plot_flight)
