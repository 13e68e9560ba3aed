"""The report's figures keep their layout from 2 to 16 algorithms with 40-character names.

Each kind of figure is drawn (Agg, laid out as the report lays it out) from a small
synthetic store and measured with matplotlib's renderer: every visible text lies inside
the figure, and no legend covers a plotted data point.
"""

from __future__ import annotations

import functools
import itertools

import numpy as np
import pandas as pd
import pytest
from report_stores import stored_results

from pathbench import indicators, load_problem
from pathbench.report import figures as fig
from pathbench.report import sections as suite_views
from pathbench.report import suite_figures as sfig
from pathbench.report import tables
from pathbench.report.build import FIGURE_KINDS
from pathbench.report.data import ScenarioData
from pathbench.report.palette import algorithm_colors
from pathbench.report.runtime import first_hits, run_curves, targets_of
from pathbench.study.spec import AlgorithmEntry, ProblemEntry, StudySpec

# Slow: every figure kind drawn and measured (skipped by `pytest -m "not slow"`).
pytestmark = pytest.mark.slow

REF = [200.0, 2.0]
COUNTS = (2, 11, 16)
# Every kind a report draws, and the suite-scale small multiples: a kind added to the
# report without a case here fails below.
KINDS = (*FIGURE_KINDS, "class-fronts", "class-hypervolume")
#: Pixels a text may pass the figure's edge by (antialiasing of a glyph's bounding box).
SLACK = 1.0


def long_names(n: int) -> list[str]:
    """n labels of 40 characters, each distinct."""
    return [f"algorithm-{i:02d}-with-a-long-descriptive-name"[:40].ljust(40, "x") for i in range(n)]


@functools.cache
def scenario(n: int) -> tuple[ScenarioData, dict]:
    """A one-problem store of ``n`` algorithms, two runs each, with CPU time and history."""
    rng = np.random.default_rng(n)
    problem = load_problem("paper-exp1")
    names = long_names(n)
    runs, fronts, history = [], [], []
    for a, r in itertools.product(range(n), range(2)):
        k = 3
        f1 = np.sort(rng.uniform(100, 180, k))
        f2 = np.sort(rng.uniform(0.05, 1.8, k))[::-1]
        X = rng.uniform(problem.xl, problem.xu, (k, problem.n_var))
        hv = indicators.hypervolume(np.column_stack([f1, f2]), REF)
        evals = 100 * (a + 1)
        runs.append(
            {
                "problem": "p",
                "algorithm": names[a],
                "run": r,
                "seed": r,
                "status": "ok",
                "error": None,
                "n_evals": evals,
                "n_generations": 4,
                "wall_time": 0.1 * (a + 1),
                "cpu_time": 0.1 * (a + 1),
                "cost_unit": "paths" if a % 2 else "fronts",
                "front_size": k,
            }
        )
        fronts += [
            {
                "problem": "p",
                "algorithm": names[a],
                "run": r,
                "point": i,
                "f1": f1[i],
                "f2": f2[i],
                "x": X[i],
            }
            for i in range(k)
        ]
        history += [
            {
                "problem": "p",
                "algorithm": names[a],
                "run": r,
                "generation": g,
                "n_evals": (g + 1) * evals // 4,
                "cpu_time": 0.025 * (g + 1) * (a + 1),
                "hv": hv * (g + 1) / 4,
                "front_size": k,
            }
            for g in range(4)
        ]
    study = StudySpec(
        name="layout",
        description="",
        runs=2,
        seed=1,
        indicators={"hv": {"ref": REF}},
        reference_front=None,
        problems=[ProblemEntry("p", "toy-map", {})],
        algorithms=[AlgorithmEntry(a, "a", {}, None) for a in names],
    )
    data = ScenarioData(stored_results(study, runs, fronts, history), "p")
    data.__dict__["problem"] = problem  # drawn by the path-planning plugin's own map
    return data, algorithm_colors(names)


def build(kind: str, n: int):
    data, colors = scenario(n)
    names = data.algorithms
    if kind == "map":
        return fig.map_figure(data, colors)
    if kind == "hypervolume":
        return fig.hypervolume_figure(data, colors)
    if kind == "fronts":
        return fig.fronts_figure(data, colors)
    if kind == "convergence":
        return fig.convergence_figure(data, colors)
    if kind == "coverage":
        tidy = tables.with_cpu_time(data.results, data.results.tidy())
        coverage = tables.coverage_table(data, tidy)
        return fig.coverage_figure(tables.coverage_matrices(coverage, names))
    if kind == "sensitivity":
        matrix = pd.DataFrame(
            np.linspace(0, 1, 3 * n).reshape(3, n),
            index=[f"problem-variant-{i}-of-a-long-family-name" for i in range(3)],
            columns=names,
        )
        return fig.sensitivity_figure(matrix, value_label="HV ratio")
    if kind == "ecdf":
        curves = run_curves(data)
        targets = targets_of(data)
        assert targets is not None
        hits = first_hits(data, targets, curves)
        return sfig.ecdf_figure(
            suite_views._by_algorithm(hits, names),
            colors,
            units=suite_views._units(hits, names),
        )
    if kind == "eaf":
        return sfig.eaf_figure(data, colors)
    if kind == "eafdiff":
        return sfig.eafdiff_figure(data, colors, names[0], names[1:3])
    if kind == "cd":
        ranks = pd.Series(np.linspace(1.2, n - 0.3, n), index=names)
        pvalues = pd.DataFrame(
            [[1.0 if abs(i - j) <= 2 else 0.001 for j in range(n)] for i in range(n)],
            index=names,
            columns=names,
        )
        return sfig.cd_figure(ranks, pvalues, alpha=0.05, colors=colors, n_problems=12)
    if kind == "class-fronts":
        return fig.fronts_grid_figure([data] * 7, colors)
    if kind == "class-hypervolume":
        return fig.hypervolume_grid_figure([data] * 7, colors)
    raise AssertionError(kind)


def _texts(figure):
    """The figure's texts that a draw shows (tick labels only of the ticks drawn)."""
    ticks, drawn = set(), set()
    for ax in figure.axes:
        for axis in (ax.xaxis, ax.yaxis):
            for tick in [*axis.majorTicks, *axis.minorTicks]:
                ticks |= {id(tick.label1), id(tick.label2)}
            if ax.get_visible() and ax.axison and axis.get_visible():
                for tick in axis._update_ticks():
                    drawn |= {id(t) for t in (tick.label1, tick.label2) if t.get_visible()}
    for artist in figure.findobj(lambda a: hasattr(a, "get_text") and hasattr(a, "get_visible")):
        if id(artist) in ticks and id(artist) not in drawn:
            continue
        if artist.get_visible() and str(artist.get_text()).strip():
            axes = getattr(artist, "axes", None)
            if axes is not None and not axes.get_visible():
                continue  # hidden with its axes
            yield artist


def _data_points(ax) -> np.ndarray:
    """The display coordinates of the axes' plotted points inside its view."""
    points = []
    for line in ax.get_lines():
        xy = np.asarray(line.get_xydata(), dtype=float).reshape(-1, 2)
        if len(xy):
            points.append(line.get_transform().transform(xy))
    for collection in ax.collections:
        offsets = np.asarray(collection.get_offsets(), dtype=float).reshape(-1, 2)
        if len(offsets) and collection.get_offset_transform() is not None:
            points.append(collection.get_offset_transform().transform(offsets))
    if not points:
        return np.empty((0, 2))
    xy = np.vstack(points)
    xy = xy[np.isfinite(xy).all(axis=1)]
    box = ax.get_window_extent()
    inside = (xy[:, 0] >= box.x0) & (xy[:, 0] <= box.x1)
    inside &= (xy[:, 1] >= box.y0) & (xy[:, 1] <= box.y1)
    return xy[inside]


@pytest.mark.parametrize("n", COUNTS)
@pytest.mark.parametrize("kind", KINDS)
def test_texts_inside_and_legends_clear_of_data(kind, n):
    figure = build(kind, n)
    assert figure is not None
    canvas = fig.draw_laid_out(figure, dpi=60)
    renderer = canvas.get_renderer()
    width, height = canvas.get_width_height()
    cut = []
    for text in _texts(figure):
        box = text.get_window_extent(renderer)
        if box.x0 < -SLACK or box.y0 < -SLACK or box.x1 > width + SLACK or box.y1 > height + SLACK:
            cut.append(repr(text.get_text()[:50]))
    assert not cut, f"{kind}, {n} algorithms: text cut at the figure's edge: {cut}"
    legends = [ax.get_legend() for ax in figure.axes if ax.get_legend() is not None]
    legends += list(figure.legends)
    for legend in legends:
        box = legend.get_window_extent(renderer)
        for ax in figure.axes:
            if not ax.get_visible():
                continue
            xy = _data_points(ax)
            over = (xy[:, 0] > box.x0) & (xy[:, 0] < box.x1)
            over &= (xy[:, 1] > box.y0) & (xy[:, 1] < box.y1)
            assert not over.any(), (
                f"{kind}, {n} algorithms: a legend covers {int(over.sum())} data point(s)"
            )


@pytest.mark.parametrize("n", COUNTS)
def test_the_cd_diagram_has_the_whole_rank_axis_and_the_critical_difference(n):
    """Every rank from 1 to k is written on the axis, and the critical difference (Nemenyi,
    over the problems ranked) is drawn with its value."""
    from pathbench.report.suite_figures import nemenyi_cd

    figure = build("cd", n)
    fig.draw_laid_out(figure, dpi=60)
    texts = [t.get_text() for t in figure.axes[0].texts]
    assert [str(r) for r in range(1, n + 1)] == [t for t in texts if t.isdigit()]
    cd = nemenyi_cd(n, 12, 0.05)
    assert f"CD = {cd:.2f} (N = 12)" in texts
    # Demšar (2006), table 5: q_0.05 = 1.960 for two algorithms, 3.219 for eleven.
    assert nemenyi_cd(2, 12, 0.05) == pytest.approx(1.960 * (2 * 3 / 72) ** 0.5, rel=1e-3)
    assert nemenyi_cd(11, 12, 0.05) == pytest.approx(3.219 * (11 * 12 / 72) ** 0.5, rel=1e-3)
