"""Figures across runs and problems: fixed-target ECDFs, attainment surfaces, EAF
differences and the critical-difference diagram.

Built on :class:`matplotlib.figure.Figure` like :mod:`pathbench.report.figures`;
they draw what :mod:`pathbench.report.runtime`, :mod:`pathbench.report.attainment`
and :mod:`pathbench.stats` computed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, cast

import numpy as np
import pandas as pd
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, LogLocator

from .attainment import attainment_surface, eaf_difference
from .data import ScenarioData, objective_labels
from .figures import axes_note, legend_beside
from .palette import COLUMN_WIDTH, PANEL_HEIGHT, algorithm_marker, paper_style, tight_layout
from .runtime import CENSORED, clock_known, ecdf

__all__ = ["ecdf_figure", "eaf_figure", "eafdiff_figure", "cd_figure"]


def ecdf_figure(
    hits: Mapping[str, pd.DataFrame],
    colors: Mapping[str, tuple],
    *,
    units: Mapping[str, list[str]],
    cpu_note: str = "",
) -> Figure:
    """Fraction of (run, target) pairs reached against spending (log axis), one curve per
    algorithm: the first panel in CPU seconds with every algorithm, then one panel per
    cost unit (``units`` maps a unit to its algorithms) in evaluations, with only the
    algorithms whose evaluations count that unit.

    Each curve ends at the algorithm's largest spending (censored runs' included), marked
    with its marker. The legend, in a panel of its own, is the CPU panel's: every algorithm,
    with its runs and timeouts; one whose store records no CPU time is named there and not
    drawn. Like every figure of the report it has no title of its own (the caption says
    what it shows); its panels are headed by what differs between them.
    """
    panels = [("cpu", "CPU time (s)", "every algorithm", list(hits))]
    panels += [
        ("evals", unit, f"only the algorithms counting {unit}", members)
        for unit, members in units.items()
    ]
    # The legend in a panel of its own (after the last), so that it covers no curve.
    rows = math.ceil((len(panels) + 1) / 2)
    # The key panel as tall as its entries need (two rows of panels may not hold 17 of them).
    entries = len(hits) + 1
    height = max(PANEL_HEIGHT * rows, 0.5 + 0.15 * entries + PANEL_HEIGHT * (rows - 1))
    with paper_style():
        fig = Figure(figsize=(2 * COLUMN_WIDTH, height), layout=tight_layout())
        axes = np.atleast_1d(fig.subplots(rows, 2, squeeze=False)).reshape(-1)
        for ax, (column, xlabel, heading, members) in zip(axes, panels, strict=False):
            drawn = False
            for label in members:
                drawn |= _ecdf_curve(
                    ax, hits[label], column, label, colors[label], algorithm_marker(colors, label)
                )
            if drawn:
                ax.set_xscale("log")
                # Plain numbers (mathtext labels, 10^k, cost a parse per file written);
                # minor ticks at 2 and 5 of each decade only (each tick is several artists
                # to lay out and draw twice), labelled when the axis spans a decade or less.
                ax.xaxis.set_minor_locator(LogLocator(subs=(2.0, 5.0)))
                ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
                ax.xaxis.set_minor_formatter(FuncFormatter(_minor_label(ax)))
            else:
                axes_note(
                    ax,
                    "the store records no CPU time\n(written before it was recorded)"
                    if column == "cpu"
                    else "no run to draw",
                )
            ax.set_xlabel(xlabel + (f"\n{cpu_note}" if column == "cpu" and cpu_note else ""))
            ax.set_title(heading, fontsize=7)
            ax.set_ylim(-0.02, 1.02)
            ax.grid(True, linewidth=0.3, alpha=0.5)
            ax.set_ylabel("fraction of (run, target) pairs")
        key = axes[len(panels)]
        key.axis("off")
        handles, names = axes[0].get_legend_handles_labels()
        if handles:
            key.legend(
                handles, names, loc="upper left", frameon=False, fontsize=7, borderaxespad=0.0
            )
        for ax in axes[len(panels) + 1 :]:
            ax.set_visible(False)
    return fig


def _ecdf_curve(ax, own: pd.DataFrame, column: str, label: str, color, marker: str) -> bool:
    """Draw one algorithm's ECDF on clock ``column``; whether a curve was drawn."""
    if own.empty:
        ax.plot([], [], color=color, label=f"{label}: no run")
        return False
    if not clock_known(own, column):
        ax.plot([], [], color=color, linestyle=":", label=f"{label}: no CPU time stored")
        return False
    x, y = ecdf(own, column)
    spent = own[f"spent_{column}"].to_numpy(dtype=float)
    spent = spent[np.isfinite(spent) & (spent > 0)]
    end = float(spent.max()) if spent.size else (float(x[-1]) if x.size else np.nan)
    if not np.isfinite(end) or end <= 0:
        return False
    positive = x > 0
    x, y = x[positive], y[positive]
    start = float(x[0]) if x.size else end
    xs = np.concatenate([[start], x, [end]])
    ys = np.concatenate([[0.0], y, [y[-1] if y.size else 0.0]])
    runs = own[[c for c in ("problem", "run") if c in own]].drop_duplicates()
    censored = own[own["status"] == CENSORED][["problem", "run"]].drop_duplicates()
    text = f"{label} ({len(runs)} run{'' if len(runs) == 1 else 's'}" + (
        f", {len(censored)} timed out)" if len(censored) else ")"
    )
    ax.plot(
        xs,
        ys,
        drawstyle="steps-post",
        color=color,
        linewidth=1.2,
        marker=marker,
        markevery=[len(xs) - 1],
        markersize=5,
        markeredgecolor="0.15",
        markeredgewidth=0.4,
        label=text,
    )
    ax.axvline(end, color=color, linewidth=0.6, linestyle=":")
    return True


def _minor_label(ax):
    """Labels of the minor ticks 2 and 5 of each decade of a log x axis spanning at most
    about one decade (wider axes have their decades labelled)."""

    def label(value, _position) -> str:
        lo, hi = ax.get_xlim()
        if not (lo > 0 and hi / lo <= 12.0):
            return ""
        mantissa = value / 10 ** np.floor(np.log10(value) + 1e-9)
        return f"{value:g}" if np.isclose(mantissa, 2.0) or np.isclose(mantissa, 5.0) else ""

    return label


def _limits(points: np.ndarray) -> tuple[tuple[float, float], tuple[float, float]]:
    lo, hi = points.min(axis=0), points.max(axis=0)
    pad = 0.05 * np.where(hi > lo, hi - lo, np.maximum(np.abs(hi), 1.0))
    return (float(lo[0] - pad[0]), float(hi[0] + pad[0])), (
        float(lo[1] - pad[1]),
        float(hi[1] + pad[1]),
    )


def _surface(ax, S: np.ndarray, xmax: float, ymax: float, **style) -> None:
    """An attainment surface as the staircase bounding the region it attains."""
    if not len(S):
        return
    S = S[np.argsort(S[:, 0], kind="stable")]
    xs = np.concatenate([[S[0, 0]], S[:, 0], [xmax]])
    ys = np.concatenate([[ymax], S[:, 1], [S[-1, 1]]])
    ax.plot(xs, ys, drawstyle="steps-post", **style)


def eaf_figure(data: ScenarioData, colors: Mapping[str, tuple]) -> Figure:
    """Each algorithm's 50 % attainment surface (over its successful runs) on one panel."""
    fronts = {a: list(data.fronts_by_run(a).values()) for a in data.algorithms}
    points = [F for runs in fronts.values() for F in runs if len(F)]
    xlabel, ylabel = objective_labels(data.problem)
    with paper_style():
        fig = Figure(figsize=(COLUMN_WIDTH, PANEL_HEIGHT), layout=tight_layout())
        ax = fig.add_subplot()
        if not points:
            axes_note(ax, "no feasible point in any run")
        else:
            (x0, x1), (y0, y1) = _limits(np.vstack(points))
            for label, runs in fronts.items():
                S = attainment_surface(runs, 50.0)
                if len(S):
                    _surface(
                        ax,
                        S,
                        x1,
                        y1,
                        color=colors[label],
                        linewidth=1.2,
                        marker=algorithm_marker(colors, label),
                        markersize=3.5,
                        markeredgecolor="0.15",
                        markeredgewidth=0.3,
                        label=f"{label} ({len(runs)} run{'' if len(runs) == 1 else 's'})",
                    )
                else:
                    ax.plot(
                        [],
                        [],
                        color=colors[label],
                        label=f"{label}: attained by fewer than half of its runs"
                        if runs
                        else f"{label}: no successful run",
                    )
            ax.set_xlim(max(x0, 0.0) if _nonnegative(points, 0) else x0, x1)
            ax.set_ylim(max(y0, 0.0) if _nonnegative(points, 1) else y0, y1)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        legend_beside(fig, ax, COLUMN_WIDTH, PANEL_HEIGHT)
    return fig


def _nonnegative(fronts, column: int) -> bool:
    """Whether every point of ``fronts`` is at or above 0 in objective ``column``."""
    return all((np.asarray(F)[:, column] >= 0).all() for F in fronts if len(F))


def _rectangles(ax, rect: np.ndarray, x1: float, y1: float, cmap, norm) -> None:
    if not len(rect):
        return
    r = rect.copy()
    r[:, 2] = np.minimum(r[:, 2], x1)
    r[:, 3] = np.minimum(r[:, 3], y1)
    verts = np.stack([r[:, [0, 1]], r[:, [2, 1]], r[:, [2, 3]], r[:, [0, 3]]], axis=1)
    ax.add_collection(
        PolyCollection(
            cast(Any, verts),
            facecolors=cmap(norm(np.abs(r[:, 4]))),
            edgecolors="none",
            linewidths=0,
            zorder=1,
            rasterized=True,
        )
    )  # thousands of rectangles: an image


def eafdiff_figure(
    data: ScenarioData, colors: Mapping[str, tuple], baseline: str, others: list[str]
) -> Figure:
    """One row per other algorithm: left, where the baseline's EAF exceeds the other's;
    right, where the other's exceeds the baseline's (darker: larger difference). The
    50 % attainment surfaces of both are drawn over the regions."""
    import matplotlib as mpl

    fronts = {a: list(data.fronts_by_run(a).values()) for a in [baseline, *others]}
    points = [F for runs in fronts.values() for F in runs if len(F)]
    xlabel, ylabel = objective_labels(data.problem)
    cmap = mpl.colormaps["Greys"]
    norm = mpl.colors.Normalize(vmin=0.0, vmax=1.0)
    rows = max(len(others), 1)
    with paper_style():
        fig = Figure(figsize=(2 * COLUMN_WIDTH + 0.6, PANEL_HEIGHT * rows), layout=tight_layout())
        # The colour bar in a column of the panels' own grid (tight layout lays out only
        # axes in a grid), over the middle four fifths of its height.
        grid = fig.add_gridspec(rows, 3, width_ratios=(1.0, 1.0, 0.05))
        first = fig.add_subplot(grid[0, 0])
        axes = np.array(
            [
                [
                    first
                    if (r, c) == (0, 0)
                    else fig.add_subplot(grid[r, c], sharex=first, sharey=first)
                    for c in range(2)
                ]
                for r in range(rows)
            ]
        )
        for ax in axes.flat:
            ax.label_outer()
        cax = fig.add_subplot(grid[:, 2].subgridspec(3, 1, height_ratios=(0.1, 0.8, 0.1))[1])
        limits = _limits(np.vstack(points)) if points else None
        for row, other in zip(axes, others, strict=False):
            base_runs, other_runs = fronts[baseline], fronts[other]
            diff = eaf_difference(base_runs, other_runs)
            for ax, sign, winner, loser in (
                (row[0], 1.0, baseline, other),
                (row[1], -1.0, other, baseline),
            ):
                ax.set_title(
                    f"{winner} ({'solid' if winner == baseline else 'dashed'}) better\n"
                    f"than {loser} ({'dashed' if winner == baseline else 'solid'})",
                    fontsize=7,
                )
                if limits is None or not len(diff):
                    axes_note(ax, "no feasible point on one side")
                    continue
                (x0, x1), (y0, y1) = limits
                _rectangles(ax, diff[sign * diff[:, 4] > 0], x1, y1, cmap, norm)
                for label, runs, style in ((baseline, base_runs, "-"), (other, other_runs, "--")):
                    _surface(
                        ax,
                        attainment_surface(runs, 50.0),
                        x1,
                        y1,
                        color=colors[label],
                        linestyle=style,
                        linewidth=1.0,
                        label=f"{label} 50 %",
                        zorder=3,
                    )
                ax.set_xlim(max(x0, 0.0) if _nonnegative(points, 0) else x0, x1)
                ax.set_ylim(max(y0, 0.0) if _nonnegative(points, 1) else y0, y1)
            row[0].set_ylabel(ylabel)
            # No legend over the regions: the headings say which line is which.
        for ax in axes[-1]:
            ax.set_xlabel(xlabel)
        fig.colorbar(
            mpl.cm.ScalarMappable(norm=norm, cmap=cmap),
            cax=cax,
            label="difference of the EAFs (share of runs)",
        )
    return fig


def nemenyi_cd(k: int, n_problems: int, alpha: float) -> float:
    """The critical difference of mean ranks of ``k`` algorithms over ``n_problems``
    problems at level ``alpha`` (Nemenyi; Demšar 2006): ``q_alpha sqrt(k (k+1) / (6 N))``,
    ``q_alpha`` the studentized range's quantile over ``sqrt 2``."""
    from scipy.stats import studentized_range

    if k < 2 or n_problems < 1:
        return float("nan")
    q = float(studentized_range.ppf(1.0 - alpha, k, 1e6)) / math.sqrt(2.0)
    return q * math.sqrt(k * (k + 1) / (6.0 * n_problems))


def cliques(order: list[str], pvalues: pd.DataFrame, alpha: float) -> list[tuple[int, int]]:
    """The maximal runs ``(first, last)`` of ``order`` (algorithms by mean rank) in which no
    pair differs significantly (every p-value above ``alpha``), of two or more members."""
    runs: list[tuple[int, int]] = []
    for i in range(len(order)):
        j = i
        while j + 1 < len(order) and all(
            float(pvalues.loc[order[m], order[j + 1]]) > alpha for m in range(i, j + 1)
        ):
            j += 1
        if j > i and not any(a <= i and j <= b for a, b in runs):
            runs.append((i, j))
    return runs


def cd_figure(
    ranks: pd.Series,
    pvalues: pd.DataFrame,
    *,
    alpha: float,
    colors: Mapping[str, tuple],
    n_problems: int,
) -> Figure:
    """The critical-difference diagram: the rank axis from 1 to k, each algorithm's mean
    rank marked in its colour and marker and named (better half on the left, the other on
    the right), algorithms not significantly different (Nemenyi, level ``alpha``, from
    ``pvalues``) joined by a bar, and the critical difference over ``n_problems`` drawn
    as a bar of its length with its value."""
    order = [str(a) for a in ranks.sort_values(kind="stable").index]
    k = len(order)
    half = math.ceil(k / 2)
    groups = cliques(order, pvalues, alpha)
    cd = nemenyi_cd(k, n_problems, alpha)
    with paper_style():
        height = 1.0 + 0.17 * (half + len(groups))
        fig = Figure(figsize=(2 * COLUMN_WIDTH, height), layout="constrained")
        ax = fig.add_subplot()
        ax.set_axis_off()
        top = 0.0
        ax.plot([1, k], [top, top], color="0.2", linewidth=0.8)
        for r in range(1, k + 1):
            ax.plot([r, r], [top, top + 0.12], color="0.2", linewidth=0.8)
            ax.text(r, top + 0.18, str(r), ha="center", va="bottom", fontsize=7)
        if np.isfinite(cd):
            ax.plot([1, 1 + cd], [top + 0.75, top + 0.75], color="0.1", linewidth=1.2)
            for end in (1, 1 + cd):
                ax.plot([end, end], [top + 0.67, top + 0.83], color="0.1", linewidth=0.8)
            ax.text(
                1 + cd / 2,
                top + 0.88,
                f"CD = {cd:.2f} (N = {n_problems})",
                ha="center",
                va="bottom",
                fontsize=7,
            )
        for g, (i, j) in enumerate(groups):
            y = top - 0.25 - 0.22 * g
            lo, hi = float(ranks[order[i]]), float(ranks[order[j]])
            ax.plot([lo - 0.03, hi + 0.03], [y, y], color="0.1", linewidth=2.0)
        base = top - 0.25 - 0.22 * len(groups)
        for n, label in enumerate(order):
            rank = float(ranks[label])
            left = n < half
            row = n if left else k - 1 - n
            y = base - 0.3 * (row + 1)
            x = 0.6 if left else k + 0.4
            ax.plot([rank, rank, x], [top, y, y], color="0.45", linewidth=0.7, zorder=1)
            ax.plot(
                [rank],
                [top],
                marker=algorithm_marker(colors, label),
                color=colors.get(label, "0.3"),
                markeredgecolor="0.15",
                markeredgewidth=0.4,
                markersize=5,
                linestyle="none",
                zorder=3,
            )
            ax.text(
                x + (-0.08 if left else 0.08),
                y,
                f"{label} ({rank:.2f})" if left else f"({rank:.2f}) {label}",
                ha="right" if left else "left",
                va="center",
                fontsize=7,
            )
        ax.set_xlim(0.6, k + 0.4)
        ax.set_ylim(base - 0.3 * (half + 0.6), top + 1.2)
    return fig
