"""One colour per algorithm across every figure, and the figure style.

The mapping label → colour is fixed by the order of the algorithms in the
study, so MPSO is the same colour in the map, the box plot, the fronts and
the convergence curves. The palette is seaborn's colour-blind-safe one (ten
colours), then darker hues.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Sequence
from typing import Any

import matplotlib as mpl
import seaborn as sns
from matplotlib.layout_engine import TightLayoutEngine

__all__ = ["COLUMN_WIDTH", "PANEL_HEIGHT", "tight_layout", "algorithm_colors", "paper_style"]

#: Width of one panel in inches: a column of a two-column paper.
COLUMN_WIDTH = 3.5
PANEL_HEIGHT = 2.8

_RC: dict[Any, Any] = {
    "font.size": 8,
    "axes.titlesize": 9,
    "axes.labelsize": 8,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "legend.fontsize": 8,
    "figure.titlesize": 9,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "savefig.bbox": "tight",
    "savefig.pad_inches": 0.03,
    "svg.fonttype": "none",  # text stays text in the SVG
    "svg.hashsalt": "pathbench",  # reproducible SVG ids
}


#: The colours after the colour-blind palette's ten, from seaborn's "dark" palette: dark
#: red, cyan, olive and purple first, the hues farthest from the first ten.
_EXTRA = (3, 9, 8, 4, 0, 1, 2, 5, 6, 7)


def algorithm_colors(labels: Sequence[str]) -> dict[str, tuple[float, float, float]]:
    """A colour for each algorithm label, in the given order: colour-blind safe up to ten;
    an eleventh and later take darker hues, so no two labels share a colour up to twenty
    (a suite study has eleven algorithms)."""
    labels = list(dict.fromkeys(labels))
    colors = list(sns.color_palette("colorblind", n_colors=10))
    dark = sns.color_palette("dark", n_colors=10)
    colors += [dark[i] for i in _EXTRA]
    rgb = [(float(r), float(g), float(b)) for r, g, b in colors]
    return {label: rgb[i % len(rgb)] for i, label in enumerate(labels)}


def tight_layout() -> TightLayoutEngine:
    """The layout engine of the figures whose axes are all in one grid.

    Matplotlib's tight layout without a ``rect`` measures each axes once (with
    its default ``rect`` it measures twice, and constrained layout twice too);
    the margins it leaves are those of ``Figure.tight_layout()``. Figures with a
    colour bar beside several axes, or drawn by another library, keep
    constrained layout.
    """
    # None is what matplotlib's own default of tight_layout() passes; its stubs omit it.
    return TightLayoutEngine(rect=None)  # type: ignore[arg-type]


@contextlib.contextmanager
def paper_style() -> Iterator[None]:
    """Matplotlib settings for figures readable at the width of a paper column."""
    with mpl.rc_context(_RC):
        yield
