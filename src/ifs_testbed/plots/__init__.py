"""Figures: Bode plots of Q (bode.py) and flight-test comparisons (flight.py)."""

from __future__ import annotations

from collections.abc import Iterable


def fixed_layout(fig, title_lines: int = 1, hspace: float = 0.12) -> None:
    """Margins in inches, not measured from the drawn text (issue 27): ``tight_layout`` draws
    every tick label of every panel to measure it, a third of a run figure's cost; the labels
    of these figures are short and alike in every run (``title_lines``: lines of the title)."""
    w, h = fig.get_size_inches()
    fig.subplots_adjust(left=0.95 / w, right=1 - 0.15 / w, bottom=0.5 / h,
                        top=1 - (0.25 + 0.2 * title_lines) / h, hspace=hspace)


def no_minor_labels(axes: Iterable) -> None:
    """Label only the decades of a logarithmic ω axis: matplotlib also labels the minor ticks
    when the axis spans little more than a decade, and those labels overlap
    ("3×10⁻¹4×10⁻¹…"). The minor ticks and their grid lines stay."""
    from matplotlib.ticker import NullFormatter

    for ax in axes:
        ax.xaxis.set_minor_formatter(NullFormatter())
