"""The report's figures, each a matplotlib Figure saved as PNG and SVG.

Figures are built on :class:`matplotlib.figure.Figure` directly, never
through pyplot: nothing is shown, no global figure is left open, and no GUI
backend is touched. Each function takes a Results-like object (see
``pathbench.study.load_results``), a problem label and the fixed colour of
each algorithm, and draws what the store holds; gaps (a failed algorithm, an
empty front) are drawn as notes in the panel rather than left out.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg", force=False)

import matplotlib.image  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import seaborn as sns  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.layout_engine import TightLayoutEngine  # noqa: E402

from .data import ScenarioData, objective_labels  # noqa: E402
from .palette import (  # noqa: E402
    COLUMN_WIDTH,
    PANEL_HEIGHT,
    algorithm_marker,
    paper_style,
    tight_layout,
)

__all__ = [
    "FIGURE_FORMATS",
    "save_figure",
    "draw_laid_out",
    "map_figure",
    "map_drawable",
    "hypervolume_figure",
    "fronts_figure",
    "convergence_figure",
    "coverage_figure",
    "sensitivity_figure",
    "scenario_map",
    "step_quantiles",
    "column_quantiles",
]

FIGURE_FORMATS = ("png", "svg")
PNG_DPI = 150
#: zlib's level for the PNGs: 3 writes them in about two thirds of the time of Pillow's
#: default (6), for files about 5 % larger; the pixels are the same.
PNG_COMPRESSION = 3
MAX_GRID_POINTS = 1000
#: Half the width of the band over which a box plot's points are spread, and the seed of
#: that spread (fixed: the files of a report do not change between builds).
JITTER = 0.18
JITTER_SEED = 0
#: How matplotlib words a tight layout it could not apply (its warnings, lower-cased).
_TIGHT_FAILED = "tight layout not applied"


def save_figure(fig: Figure, folder: Path, name: str) -> dict[str, Path]:
    """Write ``fig`` as ``<name>.png`` and ``<name>.svg`` in ``folder``.

    The figure is drawn once for each file and laid out once: it is drawn on
    an Agg canvas at the PNG's resolution, its layout engine running inside
    that draw with the same renderer (so the sizes of its texts, measured for
    the layout, are reused by the draw), and the PNG is written from that
    canvas's pixels; the layout engine is then switched off and the SVG drawn
    from the same layout. Both files are at the figure's own size (no tight
    bounding box, which would draw each file twice more).

    Most figures are laid out by matplotlib's tight layout (see
    :func:`pathbench.report.palette.tight_layout`), which measures each axes
    once where constrained layout measures it twice; a figure that tight
    layout cannot lay out (its texts larger than the figure) is laid out again
    by constrained layout and drawn once more.
    """
    folder.mkdir(parents=True, exist_ok=True)
    paths = {ext: folder / f"{name}.{ext}" for ext in FIGURE_FORMATS}
    own_dpi = fig.dpi  # the SVG's (and its rasterized parts') resolution, as before
    with matplotlib.rc_context(_SAVE_RC):
        canvas = draw_laid_out(fig, PNG_DPI)
        # What savefig does for a PNG after its own draw (backend_agg's print_png).
        matplotlib.image.imsave(
            paths["png"],
            canvas.buffer_rgba(),
            format="png",
            origin="upper",
            dpi=fig.dpi,
            metadata=_metadata("png"),
            pil_kwargs={"compress_level": PNG_COMPRESSION},
        )
        fig.savefig(paths["svg"], dpi=own_dpi, metadata=_metadata("svg"), bbox_inches=None)
    return paths


def draw_laid_out(fig: Figure, dpi: float = PNG_DPI) -> FigureCanvasAgg:
    """Lay ``fig`` out and draw it once on an Agg canvas at ``dpi``; the layout engine is
    then switched off (a later draw, such as the SVG's, keeps that layout).

    A figure whose tight layout fails (its texts larger than the figure) is laid out
    again by constrained layout and drawn once more. The canvas's renderer measures
    the figure's texts as they are in its files.
    """
    fig.set_dpi(dpi)
    canvas = FigureCanvasAgg(fig)
    if isinstance(fig.get_layout_engine(), TightLayoutEngine):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            canvas.draw()  # runs the layout engine first, then draws
        failed = [w for w in caught if _TIGHT_FAILED in str(w.message).lower()]
        redrawn = False
        if failed:
            try:  # not possible once a colour bar was made for tight layout
                fig.set_layout_engine("constrained")
            except RuntimeError:
                pass
            else:
                canvas.draw()
                redrawn = True
        for warning in caught:  # passed on: any other warning, and a failure not mended
            if not (redrawn and warning in failed):
                warnings.warn_explicit(
                    warning.message, warning.category, warning.filename, warning.lineno
                )
    else:
        canvas.draw()
    with matplotlib.rc_context(
        {"figure.autolayout": False, "figure.constrained_layout.use": False}
    ):
        fig.set_layout_engine(None)  # None, not "none": drawn again as laid out
    return canvas


#: Settings read when a file is written (not when the figure is drawn): text stays text
#: in the SVG (smaller, quicker to write, searchable), with reproducible ids.
_SAVE_RC: dict[Any, Any] = {
    "svg.fonttype": "none",
    "svg.hashsalt": "pathbench",
    "savefig.bbox": None,
}


def _metadata(ext: str) -> dict:
    # Dates in the files would make two builds of one study differ.
    if ext == "svg":
        return {"Date": None}
    if ext == "png":
        return {"Software": None}
    return {}


def axes_note(ax, text: str, y: float = 0.5) -> None:
    ax.text(
        0.5,
        y,
        text,
        transform=ax.transAxes,
        ha="center",
        va="center",
        fontsize=8,
        bbox={"boxstyle": "round", "facecolor": "white", "edgecolor": "0.6", "alpha": 0.9},
    )


#: Inches per character of a legend entry or tick label at 7 to 8 points (DejaVu Sans).
CHAR_WIDTH = 0.058


def _legend(ax, **options) -> None:
    """The axes' legend, when something in it has a label (matplotlib warns of an empty one)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(**options)


def legend_beside(fig: Figure, ax, width: float, height: float) -> None:
    """The axes' legend beside it on the right, outside the data area, the figure of
    ``width`` × ``height`` inches made wider by the legend's width (and taller when the
    entries need it): the rule of every figure whose legend would otherwise cover its
    curves or points."""
    handles, names = ax.get_legend_handles_labels()
    if not handles:
        return
    longest = max(len(n) for n in names)
    extra = 0.55 + CHAR_WIDTH * 0.9 * longest
    fig.set_size_inches(width + extra, max(height, 0.6 + 0.16 * len(names)))
    ax.legend(
        handles,
        names,
        frameon=False,
        loc="upper left",
        bbox_to_anchor=(1.02, 1.0),
        fontsize=7,
        borderaxespad=0.0,
    )


def _tick_labels_x(ax, labels: Sequence[str]) -> None:
    """Category labels under the x axis, slanted when they would run into each other."""
    ax.set_xticks(range(len(labels)), labels)
    if sum(len(label) for label in labels) > 40:
        ax.tick_params(axis="x", rotation=40)
        for tick in ax.get_xticklabels():
            tick.set_horizontalalignment("right")
            tick.set_rotation_mode("anchor")


def label_inches(labels) -> float:
    """About the width in inches of the longest of ``labels`` at 8 points."""
    return CHAR_WIDTH * max((len(str(label)) for label in labels), default=1)


def nonnegative_axis(ax, axis: str, values) -> None:
    """An objective that is never negative (a length, a danger) has its axis start at 0 or
    above it; all values 0 (a map without danger sources) gives the axis 0 to 1."""
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    if not values.size or values.min() < 0:
        return
    get, set_ = (ax.get_xlim, ax.set_xlim) if axis == "x" else (ax.get_ylim, ax.set_ylim)
    lo, hi = get()
    if values.max() <= 0:
        set_(0.0, 1.0)
    elif lo < 0:
        set_(0.0, hi)


def _grid_shape(n: int, max_cols: int = 3) -> tuple[int, int]:
    cols = max(1, min(n, max_cols))
    return math.ceil(max(n, 1) / cols), cols


# -- the map ------------------------------------------------------------------


def scenario_map(problem, *, grid: bool = False, title: str | None = None) -> Figure:
    """The map of a problem (obstacles, danger sources, start and target) alone."""
    with paper_style():
        aspect = _map_aspect(problem)
        fig = Figure(figsize=(COLUMN_WIDTH, COLUMN_WIDTH * aspect + 0.6), layout="constrained")
        ax = fig.add_subplot()
        problem.draw(ax, None, grid=grid)
        _units_on_map_axes(ax)
        ax.set_title(title or getattr(problem, "name", "") or "")
        _map_key(fig, [ax])
    return fig


def map_figure(data: ScenarioData, colors: Mapping[str, tuple]) -> Figure | None:
    """Each algorithm's paths of its run of largest hypervolume on the map, a panel each.

    None when the problem cannot draw itself (it has no ``draw`` method).
    """
    if not map_drawable(data):
        return None
    problem = data.problem
    labels = data.algorithms
    rows, cols = _grid_shape(len(labels), max_cols=4)
    aspect = _map_aspect(problem)  # height / width of the map
    # Each panel as wide as a column at most, as tall as the map's aspect asks, with room
    # for its two-line heading and its axis labels.
    panel = 3.0 if cols > 3 else COLUMN_WIDTH
    with paper_style():
        fig = Figure(
            figsize=(panel * cols, (panel - 0.5) * aspect * rows + 0.75 * rows + 0.3),
            # Constrained: it keeps room for the key of the map under the panels.
            layout="constrained",
        )
        axes = fig.subplots(rows, cols, squeeze=False).ravel()
        for ax, label in zip(axes, labels, strict=False):
            best = data.best_run(label)
            X = None
            if best is not None:
                X, _F = data.front(label, best)
            if best is not None and X is not None and len(X):
                problem.draw(
                    ax,
                    X,
                    grid=False,
                    path_kwargs={"color": colors[label], "linewidth": 1.0, "alpha": 0.85},
                )
                hv = data.run_value(label, best, "hv")
                paths = f"{len(X)} path{'' if len(X) == 1 else 's'}"
                ax.set_title(f"{label}\nrun {best}, HV = {hv:.4g}, {paths}", fontsize=7)
            else:
                problem.draw(ax, None, grid=False)
                ax.set_title(f"{label}\n", fontsize=7)
                axes_note(
                    ax,
                    "no successful run" if data.n_ok(label) == 0 else "no feasible path in any run",
                    y=_note_height(ax, problem),
                )
            _units_on_map_axes(ax)
            ax.tick_params(labelsize=7)
        for ax in axes[len(labels) :]:
            ax.set_visible(False)
        _map_key(fig, list(axes[: len(labels)]), colors)
    return fig


def _map_key(fig: Figure, axes, colors: Mapping[str, tuple] | None = None) -> None:
    """One key under the map's panels: every artist the problem's ``draw`` labelled (its
    points, regions and marks), each label once, in the order drawn; those drawn in an
    algorithm's colour (its paths, which each panel's heading names) are left out."""
    own = {tuple(round(float(v), 4) for v in c[:3]) for c in (colors or {}).values()}
    found: dict[str, Any] = {}
    for ax in axes:
        for handle, name in zip(*ax.get_legend_handles_labels(), strict=True):
            if own and _rgb(handle) in own:
                continue
            found.setdefault(name, handle)
    if not found:
        return
    fig.legend(
        list(found.values()),
        list(found),
        loc="outside lower center",
        ncols=min(len(found), 6),
        frameon=False,
        fontsize=7,
    )


def _rgb(handle) -> tuple | None:
    """The colour of a key's handle (a line's, or a collection's first edge colour)."""
    from matplotlib.colors import to_rgb

    try:
        if hasattr(handle, "get_color") and not hasattr(handle, "get_edgecolor"):
            color = handle.get_color()
        else:
            edges = np.asarray(handle.get_edgecolor(), dtype=float).reshape(-1, 4)
            color = tuple(edges[0][:3]) if len(edges) else None
        return None if color is None else tuple(round(float(v), 4) for v in to_rgb(color))
    except (TypeError, ValueError, AttributeError):
        return None


def _note_height(ax, problem) -> float:
    """The height (axes fraction) of a note across a map that keeps it farthest from S and T:
    near the top, at mid-height or near the bottom."""
    world = getattr(problem, "world", None)
    points = [getattr(world, name, None) for name in ("start", "target")]
    y0, y1 = ax.get_ylim()
    heights = []
    for point in points:
        try:
            heights.append((float(point[1]) - y0) / (y1 - y0))  # type: ignore[index]
        except (TypeError, IndexError, ValueError, ZeroDivisionError):
            continue
    if not heights:
        return 0.92
    return max((0.92, 0.5, 0.08), key=lambda y: min(abs(y - h) for h in heights))


def _map_aspect(problem) -> float:
    """Height over width of the problem's map (its world's bounds), 1 when unknown."""
    world = getattr(problem, "world", None)
    bounds = getattr(world, "bounds", None)
    try:
        xmin, ymin, xmax, ymax = (float(v) for v in bounds)  # type: ignore[union-attr]
    except (TypeError, ValueError):
        return 1.0
    if not (xmax > xmin and ymax > ymin):
        return 1.0
    return float(np.clip((ymax - ymin) / (xmax - xmin), 0.3, 2.0))


def map_drawable(data: ScenarioData) -> bool:
    """Whether :func:`map_figure` draws a map of ``data`` (its problem has a ``draw`` method)."""
    problem = data.problem
    return problem is not None and callable(getattr(problem, "draw", None))


def _units_on_map_axes(ax) -> None:
    """Say the unit of bare coordinate labels: a map is drawn in its own length unit."""
    for get, set_ in ((ax.get_xlabel, ax.set_xlabel), (ax.get_ylabel, ax.set_ylabel)):
        if get().strip() in ("x", "y"):
            set_(f"{get().strip()} (map units)")


# -- hypervolume per algorithm ----------------------------------------------------


def hypervolume_figure(data: ScenarioData, colors: Mapping[str, tuple]) -> Figure:
    """Box plot of the final hypervolume of each algorithm's runs, the runs as points."""
    runs = data.ok_runs[["algorithm", "hv"]].dropna()
    labels = data.algorithms
    slanted = sum(len(label) for label in labels) > 40
    with paper_style():
        width = max(COLUMN_WIDTH, 1.0 + 0.32 * len(labels)) + (
            0.8 * label_inches(labels[:1]) if slanted else 0.0
        )
        height = PANEL_HEIGHT + (0.6 * label_inches(labels) if slanted else 0.0)
        fig = Figure(figsize=(width, height), layout=tight_layout())
        ax = fig.add_subplot()
        if runs.empty:
            axes_note(ax, "no successful run")
        else:
            # Matplotlib's own box plot: seaborn 0.13 passes an argument matplotlib 3.11 deprecates.
            present = [i for i, label in enumerate(labels) if (runs["algorithm"] == label).any()]
            boxes = ax.boxplot(
                [runs.loc[runs["algorithm"] == labels[i], "hv"].to_numpy() for i in present],
                positions=present,
                widths=0.6,
                patch_artist=True,
                showfliers=False,
                medianprops={"color": "0.1", "linewidth": 1.0},
            )
            for i, box in zip(present, boxes["boxes"], strict=True):
                box.set(facecolor=(*colors[labels[i]], 0.4), edgecolor="0.25", linewidth=0.8)
            # The runs as points jittered across their box, from a generator seeded here so
            # that two builds of one report draw the same file.
            rng = np.random.default_rng(JITTER_SEED)
            for i in present:
                values = runs.loc[runs["algorithm"] == labels[i], "hv"].to_numpy()
                ax.scatter(
                    i + rng.uniform(-JITTER, JITTER, len(values)),
                    values,
                    s=10,
                    marker=algorithm_marker(colors, labels[i]),
                    color=colors[labels[i]],
                    edgecolors="0.2",
                    linewidths=0.3,
                    zorder=3,
                )
        for i, label in enumerate(labels):
            if data.n_ok(label) == 0:
                ax.annotate(
                    "no run",
                    (i, 0),
                    xycoords=("data", "axes fraction"),
                    xytext=(0, 4),
                    textcoords="offset points",
                    ha="center",
                    fontsize=8,
                )
        _tick_labels_x(ax, labels)
        ax.set_xlim(-0.5, len(labels) - 0.5)
        ax.set_xlabel("algorithm")
        ax.set_ylabel(f"hypervolume (ref = {data.ref_text})")
    return fig


# -- fronts ---------------------------------------------------------------------


def fronts_figure(data: ScenarioData, colors: Mapping[str, tuple]) -> Figure:
    """The best run's front of each algorithm over the faded points of all its runs,
    and the study's reference front in black when it has one.

    The axes are set by the best fronts and the reference (the points of all runs beyond
    them are clipped, so that a few poor runs do not squeeze the fronts into a corner);
    an objective that is never negative keeps its axis at 0 or above; the legend is
    beside the axes."""
    xlabel, ylabel = objective_labels(data.problem)
    shown: list[np.ndarray] = []
    with paper_style():
        fig = Figure(figsize=(COLUMN_WIDTH, PANEL_HEIGHT), layout=tight_layout())
        ax = fig.add_subplot()
        drawn = False
        reference = data.reference
        if reference is not None and len(reference):
            R = reference[np.argsort(reference[:, 0], kind="stable")]
            ax.plot(
                R[:, 0],
                R[:, 1],
                drawstyle="steps-post",
                color="black",
                linewidth=0.8,
                marker="o",
                markersize=1.5,
                zorder=1,
                label=f"reference ({data.reference_provider or 'given'})",
            )
            shown.append(R)
        for label in data.algorithms:
            points = data.fronts_of(label)
            color = colors[label]
            if len(points):
                ax.scatter(
                    points["f1"],
                    points["f2"],
                    s=4,
                    color=color,
                    alpha=0.18,
                    linewidths=0,
                    rasterized=len(points) > 5000,
                    clip_on=True,
                )
            best = data.best_run(label)
            F = data.front(label, best)[1] if best is not None else np.empty((0, 2))
            if len(F):
                F = F[np.argsort(F[:, 0], kind="stable")]
                ax.plot(
                    F[:, 0],
                    F[:, 1],
                    drawstyle="steps-post",
                    color=color,
                    linewidth=1.0,
                    marker=algorithm_marker(colors, label),
                    markersize=3.5,
                    markeredgecolor="0.15",
                    markeredgewidth=0.3,
                    label=f"{label} (run {best})",
                )
                shown.append(F)
                drawn = True
            else:
                ax.plot([], [], color=color, label=f"{label}: no feasible point")
        if not drawn:
            # Near the top: a reference of one point sits at the centre of the axes.
            axes_note(ax, "no feasible point in any run", y=0.9)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        if shown:
            _fit_axes(ax, np.vstack(shown))
        legend_beside(fig, ax, COLUMN_WIDTH, PANEL_HEIGHT)
    return fig


def _fit_axes(ax, points: np.ndarray, pad: float = 0.06) -> None:
    """The axes' limits around ``points`` (a margin of ``pad`` of their span each side),
    never below 0 for an objective whose points are all at or above 0."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    span = np.where(hi > lo, hi - lo, np.maximum(np.abs(hi), 1.0))
    low, high = lo - pad * span, hi + pad * span
    for k, set_ in enumerate((ax.set_xlim, ax.set_ylim)):
        bottom = max(low[k], 0.0) if lo[k] >= 0 else low[k]
        set_(bottom, high[k])


# -- convergence ------------------------------------------------------------------


def step_quantiles(
    curves: Sequence[tuple[np.ndarray, np.ndarray]],
    quantiles=(0.25, 0.5, 0.75),
    *,
    before: float = np.nan,
) -> tuple[np.ndarray, np.ndarray]:
    """Step curves ``(x_i, y_i)`` resampled onto one grid, and their quantiles there.

    Each curve holds its last value until its next x (a step function), is
    ``before`` before its first x (NaN: undefined, left out of the quantiles
    there), and keeps its final value after its last
    x (a finished run stays at what it reached, so the quantiles do not
    drift towards the runs that spent the most evaluations); the quantiles
    at a grid point are taken over the curves defined there. Returns the
    grid and an array of shape ``(len(quantiles), len(grid))``.
    """
    curves = [(np.asarray(x, float), np.asarray(y, float)) for x, y in curves if len(x)]
    if not curves:
        return np.empty(0), np.empty((len(quantiles), 0))
    grid = np.unique(np.concatenate([x for x, _ in curves]))
    if grid.size > MAX_GRID_POINTS:
        grid = np.unique(
            np.concatenate(
                [np.linspace(grid[0], grid[-1], MAX_GRID_POINTS), [x[-1] for x, _ in curves]]
            )
        )
    values = np.full((len(curves), grid.size), float(before))
    for i, (x, y) in enumerate(curves):
        order = np.argsort(x, kind="stable")
        x, y = x[order], y[order]
        idx = np.searchsorted(x, grid, side="right") - 1
        inside = idx >= 0
        values[i, inside] = y[idx[inside]]
    defined = ~np.isnan(values).all(axis=0)
    out = np.full((len(quantiles), grid.size), np.nan)
    out[:, defined] = column_quantiles(values[:, defined], quantiles)
    return grid, out


def column_quantiles(values: np.ndarray, quantiles) -> np.ndarray:
    """``np.nanquantile(values, quantiles, axis=0)`` (its "linear" method), bit for bit,
    for columns that each hold at least one number.

    NumPy computes a quantile of a 2-D array with NaNs one column at a time in
    Python; here all columns go at once: each is sorted (NaNs last), and the
    same virtual index ``(n - 1) q`` over its ``n`` numbers, the same
    neighbours and the same interpolation formula as NumPy's are applied.
    """
    values = np.asarray(values, dtype=float)
    q = np.asarray(quantiles, dtype=float).reshape(-1, 1)
    ordered = np.sort(values, axis=0)
    n = np.count_nonzero(~np.isnan(values), axis=0)
    virtual = (n - 1) * q  # one row per quantile
    below = np.floor(virtual)
    last = np.broadcast_to(n - 1, virtual.shape)
    above = virtual >= last  # NumPy takes the largest number there
    lo = np.where(above, last, below).astype(np.intp)
    hi = np.where(above, last, below + 1).astype(np.intp)
    columns = np.arange(values.shape[1])
    a, b = ordered[lo, columns], ordered[hi, columns]
    gamma = virtual - np.where(above, -1.0, below)  # as NumPy's (its index -1 past the top)
    diff = b - a
    result = a + diff * gamma
    upper = gamma >= 0.5
    result[upper] = (b - diff * (1 - gamma))[upper]
    return result


def convergence_clock(curves) -> str:
    """The clock of the convergence curves: ``"cpu"`` when every finished run of
    ``curves`` (:func:`pathbench.report.runtime.run_curves`) has its CPU time, a clock
    common to every algorithm; else ``"evals"`` (a store written before CPU time was)."""
    from .runtime import FINISHED

    finished = [c for c in curves if c.status == FINISHED]
    known = all(len(c.cpu) and np.isfinite(c.cpu).all() for c in finished)
    return "cpu" if finished and known else "evals"


def convergence_figure(data: ScenarioData, colors: Mapping[str, tuple], curves=None) -> Figure:
    """Hypervolume of the feasible front against CPU seconds (evaluations for a store without
    CPU time; see :func:`convergence_clock`): median and IQR over the finished runs.

    A run counts from the start (hypervolume 0 before its first generation) to the
    end of the longest run (its final value after its own last generation), so
    that a quantile is always over every run.
    """
    from .runtime import FINISHED, run_curves

    curves = run_curves(data) if curves is None else curves
    clock = convergence_clock(curves)
    approximate = clock == "cpu" and any(c.cpu_approximate for c in curves)
    with paper_style():
        fig = Figure(figsize=(COLUMN_WIDTH, PANEL_HEIGHT), layout=tight_layout())
        ax = fig.add_subplot()
        drawn = False
        for label in data.algorithms:
            own = [
                (c.clock(clock), c.hv)
                for c in curves
                if c.algorithm == label and c.status == FINISHED and len(c.hv)
            ]
            # Before its first generation a run knows no front: hypervolume 0.
            grid, (q1, median, q3) = step_quantiles(own, before=0.0)
            if grid.size == 0:
                ax.plot([], [], color=colors[label], label=f"{label}: no history")
                continue
            ax.fill_between(grid, q1, q3, step="post", color=colors[label], alpha=0.25, linewidth=0)
            ax.plot(
                grid,
                median,
                drawstyle="steps-post",
                color=colors[label],
                linewidth=1.2,
                marker=algorithm_marker(colors, label),
                markevery=[len(grid) - 1],  # the marker at the curve's end only
                markersize=4,
                markeredgecolor="0.15",
                markeredgewidth=0.3,
                label=f"{label} ({len(own)} run{'' if len(own) == 1 else 's'})",
            )
            drawn = True
        if not drawn:
            axes_note(ax, "no history recorded")
        ax.set_xlabel(
            "CPU time (s)"
            + ("\n(some approximated as linear in evaluations)" if approximate else "")
            if clock == "cpu"
            else "evaluations"
        )
        ax.set_ylabel(f"hypervolume of feasible front\n(ref = {data.ref_text})")
        ax.set_ylim(bottom=0.0)
        legend_beside(fig, ax, COLUMN_WIDTH, PANEL_HEIGHT)
    return fig


# -- heatmaps -------------------------------------------------------------------


def _annotated_heatmap(
    ax, matrix: pd.DataFrame, number_format: str, *, annot_size: float, **options
) -> None:
    """A viridis heatmap of ``matrix`` with each value written in its cell, a dash where none."""
    values = matrix.to_numpy(dtype=float)
    annot = np.where(np.isnan(values), "", np.vectorize(lambda v: format(v, number_format))(values))
    sns.heatmap(
        matrix.astype(float),
        ax=ax,
        cmap="viridis",
        annot=annot,
        fmt="",
        linewidths=0.5,
        annot_kws={"fontsize": annot_size},
        **options,
    )
    for (i, j), value in np.ndenumerate(values):
        if np.isnan(value):
            ax.text(j + 0.5, i + 0.5, "—", ha="center", va="center", fontsize=8)


# -- C matrix -------------------------------------------------------------------


def coverage_figure(matrices: Mapping[str, pd.DataFrame]) -> Figure:
    """Heatmaps of C(row, column), one panel per reading (all run pairs, best runs)."""
    n = max(len(matrices), 1)
    names = [str(a) for m in matrices.values() for a in [*m.index, *m.columns]]
    margin = label_inches(names)  # the slanted and the row labels
    with paper_style():
        cells = max((len(m) for m in matrices.values()), default=1)
        size = max(COLUMN_WIDTH * 0.9 - margin, 0.42 * cells)
        fig = Figure(
            figsize=(n * (size + margin + 0.5) + 1.0, size + 0.8 * margin + 0.7),
            layout=tight_layout(),
        )
        axes = fig.subplots(1, n, squeeze=False).ravel()
        for ax, (title, matrix) in zip(axes, matrices.items(), strict=False):
            _annotated_heatmap(
                ax,
                matrix,
                ".2f",
                annot_size=8,
                vmin=0.0,
                vmax=1.0,
                square=True,
                cbar=ax is axes[-1],
                cbar_kws={"label": "C(row, column)"},
            )
            ax.set_title(title)
            ax.set_xlabel("B (covered)")
            ax.set_ylabel("A (covering)")
            ax.tick_params(axis="x", rotation=40)
            for tick in ax.get_xticklabels():
                tick.set_horizontalalignment("right")
                tick.set_rotation_mode("anchor")
            ax.tick_params(axis="y", rotation=0)
    return fig


# -- sensitivity heatmap ------------------------------------------------------------


def sensitivity_figure(
    matrix: pd.DataFrame,
    *,
    value_label: str,
    vmin: float | None = None,
    vmax: float | None = None,
) -> Figure:
    """Heatmap of a (problem variant × algorithm variant) matrix of mean values.

    Rows are the problem variants, columns the algorithm variants; a cell
    without value is drawn as a dash on the background.
    """
    values = matrix.to_numpy(dtype=float)
    rows, cols = values.shape
    with paper_style():
        columns, index = label_inches(matrix.columns), label_inches(matrix.index)
        width = max(COLUMN_WIDTH, 1.6 + 0.62 * cols + index + 0.5 * columns)
        height = max(1.8, 1.3 + 0.42 * rows + 0.75 * columns)
        fig = Figure(figsize=(width, height), layout=tight_layout())
        ax = fig.add_subplot()
        _annotated_heatmap(
            ax, matrix, ".3g", annot_size=7, vmin=vmin, vmax=vmax, cbar_kws={"label": value_label}
        )
        ax.set_xlabel("algorithm variant")
        ax.set_ylabel("problem variant")
        ax.tick_params(axis="x", rotation=45)
        for tick in ax.get_xticklabels():
            tick.set_horizontalalignment("right")
            tick.set_rotation_mode("anchor")
        ax.tick_params(axis="y", rotation=0)
    return fig


# -- small multiples of a class of problems -------------------------------------------


#: Panels per row of a class's small multiples, and the size of one panel in inches.
GRID_COLUMNS = 5
GRID_PANEL = (2.0, 1.6)


def _grid_figure(datas: Sequence[ScenarioData], colors: Mapping[str, tuple]):
    """A figure of one small panel per problem of ``datas`` and the key of the algorithms
    under them (constrained layout keeps its room)."""
    rows, cols = math.ceil(max(len(datas), 1) / GRID_COLUMNS), min(len(datas), GRID_COLUMNS)
    cols = max(cols, 1)
    width = max(GRID_PANEL[0] * cols, 2 * COLUMN_WIDTH)
    key_rows = math.ceil(len(colors) / _key_columns(colors, width))
    fig = Figure(
        figsize=(width, GRID_PANEL[1] * rows + 0.2 + 0.16 * key_rows), layout="constrained"
    )
    axes = fig.subplots(rows, cols, squeeze=False).ravel()
    for ax in axes[len(datas) :]:
        ax.set_visible(False)
    return fig, axes


def _key_columns(labels, width: float) -> int:
    """The columns of a key of ``labels`` that fit in ``width`` inches."""
    entry = 0.5 + CHAR_WIDTH * 0.9 * max((len(str(label)) for label in labels), default=1)
    return max(1, min(len(labels), int(width / entry)))


def _grid_key(fig: Figure, colors: Mapping[str, tuple], labels: Sequence[str]) -> None:
    from matplotlib.lines import Line2D

    handles = [
        Line2D(
            [],
            [],
            color=colors[label],
            marker=algorithm_marker(colors, label),
            markersize=4,
            markeredgecolor="0.15",
            markeredgewidth=0.3,
            linewidth=1.0,
        )
        for label in labels
    ]
    fig.legend(
        handles,
        list(labels),
        loc="outside lower center",
        ncols=_key_columns(labels, fig.get_size_inches()[0]),
        frameon=False,
        fontsize=7,
    )


def fronts_grid_figure(datas: Sequence[ScenarioData], colors: Mapping[str, tuple]) -> Figure:
    """The best run's front of each algorithm on each problem of a class, a small panel per
    problem (headed by its label), the axes set by those fronts and one key under them."""
    with paper_style():
        fig, axes = _grid_figure(datas, colors)
        labels = list(datas[0].algorithms) if datas else []
        for ax, data in zip(axes, datas, strict=False):
            shown = []
            for label in data.algorithms:
                best = data.best_run(label)
                F = data.front(label, best)[1] if best is not None else np.empty((0, 2))
                if not len(F):
                    continue
                F = F[np.argsort(F[:, 0], kind="stable")]
                ax.plot(
                    F[:, 0],
                    F[:, 1],
                    drawstyle="steps-post",
                    color=colors[label],
                    linewidth=0.8,
                    marker=algorithm_marker(colors, label),
                    markersize=2.5,
                    markeredgewidth=0.2,
                    markeredgecolor="0.15",
                )
                shown.append(F)
            if shown:
                _fit_axes(ax, np.vstack(shown))
            else:
                axes_note(ax, "no feasible point")
            ax.set_title(data.label, fontsize=7)
            ax.tick_params(labelsize=6)
        if datas:
            xlabel, ylabel = objective_labels(datas[0].problem)
            fig.supxlabel(xlabel, fontsize=8)
            fig.supylabel(ylabel, fontsize=8)
        _grid_key(fig, colors, labels)
    return fig


def hypervolume_grid_figure(datas: Sequence[ScenarioData], colors: Mapping[str, tuple]) -> Figure:
    """The final hypervolume of every run of each algorithm on each problem of a class, a
    small panel per problem: the median as the algorithm's marker, the range of its runs as
    a line; one key under the panels."""
    with paper_style():
        fig, axes = _grid_figure(datas, colors)
        labels = list(datas[0].algorithms) if datas else []
        for ax, data in zip(axes, datas, strict=False):
            runs = data.ok_runs[["algorithm", "hv"]].dropna()
            for i, label in enumerate(data.algorithms):
                values = runs.loc[runs["algorithm"] == label, "hv"].to_numpy(dtype=float)
                if not values.size:
                    continue
                ax.plot([i, i], [values.min(), values.max()], color=colors[label], linewidth=0.8)
                ax.plot(
                    [i],
                    [float(np.median(values))],
                    marker=algorithm_marker(colors, label),
                    color=colors[label],
                    markersize=3.5,
                    markeredgecolor="0.15",
                    markeredgewidth=0.3,
                    linestyle="none",
                )
            ax.set_xticks([])
            ax.set_xlim(-0.7, len(data.algorithms) - 0.3)
            ax.set_title(data.label, fontsize=7)
            ax.tick_params(labelsize=6)
        fig.supylabel("final hypervolume", fontsize=8)
        _grid_key(fig, colors, labels)
    return fig
