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


def drawn_minor_grid(ax, lo: float, hi: float, **style) -> None:
    """The minor grid of a logarithmic x axis over [lo, hi] as one line collection, without
    minor ticks: matplotlib builds a full tick object (two marks, two labels) for each of the
    ~40 minor ticks of a four-decade axis, half of a multi-panel Bode figure's cost (issue 27).
    The major grid and tick labels are matplotlib's; ``style``: the grid lines' (lw, alpha)."""
    import numpy as np
    from matplotlib.collections import LineCollection
    from matplotlib.ticker import NullLocator

    ax.xaxis.set_minor_locator(NullLocator())
    decades = np.arange(np.floor(np.log10(lo)), np.ceil(np.log10(hi)) + 1)
    x = (np.arange(2, 10)[None, :] * 10.0 ** decades[:, None]).ravel()
    x = x[(x >= lo) & (x <= hi)]
    segments = [((xi, 0.0), (xi, 1.0)) for xi in x]
    ax.add_collection(LineCollection(segments, transform=ax.get_xaxis_transform(),
                                     colors=style.pop("color", "0.8"), zorder=0.5, **style),
                      autolim=False)
