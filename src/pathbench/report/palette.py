"""One colour per algorithm across every figure, and the figure style.

The mapping label → (colour, marker) is fixed by the order of the algorithms in
the study, so MPSO is the same colour and marker in the map, the box plot, the
fronts and the convergence curves. The colours are seaborn's colour-blind-safe
ten, then six to ten darker hues; each of the twenty pairs has its own marker as
well, so that two algorithms are told apart by shape where colours come close
(the eleventh and later) or are not seen (a print in grey).

Tick labels are plain numbers: no offset ("1e4" over the axis) and no
scientific notation below a million.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Mapping, Sequence
from typing import Any

import matplotlib as mpl
import seaborn as sns
from matplotlib.layout_engine import TightLayoutEngine

__all__ = [
    "COLUMN_WIDTH",
    "PANEL_HEIGHT",
    "MARKERS",
    "tight_layout",
    "algorithm_colors",
    "algorithm_marker",
    "paper_style",
]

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
    "axes.formatter.useoffset": False,
    "axes.formatter.limits": (-4, 6),
}


#: The colours after the colour-blind palette's ten, from seaborn's "dark" palette: dark
#: red, cyan, olive and purple first, the hues farthest from the first ten.
_EXTRA = (3, 9, 8, 4, 0, 1, 2, 5, 6, 7)


#: One marker per position in the palette, all distinct over its twenty colours.
MARKERS = (
    "o",
    "s",
    "^",
    "D",
    "v",
    "P",
    "X",
    "<",
    ">",
    "p",
    "h",
    "*",
    "d",
    "8",
    "H",
    "o",
    "s",
    "^",
    "D",
    "v",
)


def algorithm_colors(labels: Sequence[str]) -> dict[str, tuple[float, float, float]]:
    """A colour for each algorithm label, in the given order: colour-blind safe up to ten;
    an eleventh and later take darker hues, so no two labels share a colour up to twenty
    (a suite study has eleven algorithms). Each label's marker is
    :func:`algorithm_marker` of this mapping."""
    labels = list(dict.fromkeys(labels))
    colors = list(sns.color_palette("colorblind", n_colors=10))
    dark = sns.color_palette("dark", n_colors=10)
    colors += [dark[i] for i in _EXTRA]
    rgb = [(float(r), float(g), float(b)) for r, g, b in colors]
    return {label: rgb[i % len(rgb)] for i, label in enumerate(labels)}


def algorithm_marker(colors: Mapping[str, object], label: str) -> str:
    """The marker of ``label``: that of its position in ``colors`` (the mapping
    :func:`algorithm_colors` made, in the study's order), so colour and marker go together."""
    try:
        index = list(colors).index(label)
    except ValueError:
        return "o"
    return MARKERS[index % len(MARKERS)]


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
