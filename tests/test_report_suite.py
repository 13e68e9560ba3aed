"""The report's suite views, each against an independent recomputation.

Fixed-target runtimes against a scan of the history, attainment surfaces and
EAF differences (moocore) against brute force, the common-budget column,
the critical-difference diagram, the incomplete-store notes, report.html
and the merge of archived stores. The synthetic results come from
tests/test_report.py; the real store is the smoke study.
"""

from __future__ import annotations

import json
import math
import re
import shutil
import sqlite3
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_report import REF, make_grid_results, make_results

from pathbench import indicators
from pathbench.report import build_report
from pathbench.report.attainment import attainment_surface, eaf_difference
from pathbench.report.data import ScenarioData
from pathbench.report.runtime import TARGET_LEVELS, clock_known, ecdf, first_hits, targets_of

# Slow: real studies reported, figures drawn (skipped by `pytest -m "not slow"`).
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module", autouse=True)
def low_dpi():
    from pathbench.report import figures

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(figures, "PNG_DPI", 60)
        yield


@pytest.fixture(scope="module")
def toy(tmp_path_factory):
    """The synthetic study of test_report (a failed run, an algorithm with empty fronts),
    reported with the suite's figures and the fronts."""
    results = make_results()
    out = tmp_path_factory.mktemp("suite")
    return (
        results,
        out,
        build_report(results, out, figures=("fronts", "ecdf", "eaf", "eafdiff", "cd")),
    )


@pytest.fixture(scope="module")
def smoke_store(tmp_path_factory):
    """The smoke study run once (stores the wall time of each generation)."""
    from pathbench.study import run_study

    folder = tmp_path_factory.mktemp("smoke-suite") / "results"
    run_study(ROOT / "studies" / "smoke.toml", out=folder, workers=2, quiet=True, workspace=ROOT)
    return folder


def _csv(out, name):
    return pd.read_csv(out / "tables" / f"{name}.csv")


def _union_hv(results, problem):
    runs = results.runs
    ok = runs[(runs["problem"] == problem) & (runs["status"] == "ok")]
    F = [
        results.front(problem, a, int(r))[1]
        for a, r in zip(ok["algorithm"], ok["run"], strict=True)
    ]
    return indicators.hypervolume(np.vstack(F), REF)


# -- fixed-target runtimes ------------------------------------------------------------


def _scan(history, target):
    """The evaluations of the first history row (in generation order) at or above target."""
    for row in history.sort_values("generation").itertuples():
        if row.hv >= target:
            return float(row.n_evals)
    return math.nan


def test_first_hits_equal_a_scan_of_the_history(toy):
    results, out, _ = toy
    runs, history = results.runs, results.history
    for problem in ("open", "trap"):
        reference_hv = _union_hv(results, problem)
        table = _csv(out, f"{problem}-fixed-target").set_index(["level", "algorithm"])
        for algorithm in "ABC":
            ok = runs[
                (runs["problem"] == problem)
                & (runs["algorithm"] == algorithm)
                & (runs["status"] == "ok")
            ]
            for level in TARGET_LEVELS:
                target = level * reference_hv
                hits = [
                    _scan(
                        history[
                            (history["problem"] == problem)
                            & (history["algorithm"] == algorithm)
                            & (history["run"] == r)
                        ],
                        target,
                    )
                    for r in ok["run"]
                ]
                reached = [h for h in hits if not math.isnan(h)]
                spent = sum(
                    h if not math.isnan(h) else float(n)
                    for h, n in zip(hits, ok["n_evals"], strict=True)
                )
                row = table.loc[(level, algorithm)]
                assert row["runs"] == len(ok) and row["reached"] == len(reached)
                np.testing.assert_allclose(row["target_hv"], target, rtol=1e-12)
                expected = spent / len(reached) if reached else math.inf
                np.testing.assert_allclose(row["ert_evals"], expected, rtol=1e-12)
                assert row["reference"] == "union"


def test_without_a_stored_cpu_time_the_cpu_views_say_so(toy):
    """A store written before CPU time was recorded: no CPU clock, and every view that needs
    one says so instead of drawing or averaging nothing."""
    results, out, report = toy
    data = ScenarioData(results, "open")
    hits = first_hits(data, targets_of(data))
    assert hits["cpu"].isna().all() and not clock_known(hits, "cpu")
    assert not hits["cpu_approximate"].any()
    text = (out / "report.md").read_text()
    assert "No CPU time is recorded for A, B, C" in text
    assert "union of all runs' final fronts" in text
    assert "HV at the common CPU time" in text and "the store records no CPU time" in text
    assert {"open-ecdf", "trap-ecdf", "all-problems-ecdf"} <= set(report.figures)
    svg = report.figures["open-ecdf"]["svg"].read_text()
    assert "A: no CPU time stored" in svg and "(written before it was recorded)" in svg
    table = _csv(out, "open-fixed-target")
    assert table["ert_cpu"].isna().all() and not table["cpu_recorded"].any()


def test_ecdf_is_the_share_of_pairs_reached():
    hits = pd.DataFrame({"evals": [10.0, np.nan, 30.0, 10.0], "budget_evals": [40.0] * 4})
    x, y = ecdf(hits)
    assert x.tolist() == [10.0, 10.0, 30.0] and y.tolist() == [0.25, 0.5, 0.75]


def test_a_real_store_records_the_wall_time_of_each_generation(smoke_store):
    from pathbench.study import load_results

    results = load_results(smoke_store, workspace=ROOT)
    history = results.history
    assert "wall_time" in history.columns and history["wall_time"].notna().all()
    for (p, a, r), rows in history.groupby(["problem", "algorithm", "run"]):
        times = rows.sort_values("generation")["wall_time"].to_numpy()
        assert np.all(np.diff(times) >= 0) and times[0] >= 0
        total = results.runs.set_index(["problem", "algorithm", "run"]).loc[(p, a, r), "wall_time"]
        assert times[-1] <= total + 1e-6


def test_a_real_store_gives_the_cpu_clock_and_the_cost_unit(smoke_store):
    """The smoke study's store: a CPU time per generation (cumulative, within the run's),
    so no view approximates it, and each run's cost unit."""
    from pathbench.study import load_results

    results = load_results(smoke_store, workspace=ROOT)
    runs = results.runs.set_index(["problem", "algorithm", "run"])
    assert runs["cost_unit"].notna().all() and (runs["cpu_time"] > 0).all()
    for (p, a, r), rows in results.history.groupby(["problem", "algorithm", "run"]):
        cpu = rows.sort_values("generation")["cpu_time"].to_numpy()
        assert np.all(np.diff(cpu) >= 0) and cpu[-1] <= runs.loc[(p, a, r), "cpu_time"] + 1e-9
    data = ScenarioData(results, "paper-exp1")
    hits = first_hits(data, targets_of(data))
    assert clock_known(hits, "cpu") and not hits["cpu_approximate"].any()


def test_hv_at_the_common_budget_equals_recomputation(toy):
    results, out, _ = toy
    runs, history = results.runs, results.history
    for problem in ("open", "trap"):
        ok = runs[(runs["problem"] == problem) & (runs["status"] == "ok")]
        budget = ok["n_evals"].min()
        summary = _csv(out, f"{problem}-summary").set_index(["indicator", "algorithm"])
        for algorithm in "ABC":
            values = []
            for r in ok.loc[ok["algorithm"] == algorithm, "run"]:
                h = history[
                    (history["problem"] == problem)
                    & (history["algorithm"] == algorithm)
                    & (history["run"] == r)
                    & (history["n_evals"] <= budget)
                ]
                values.append(h.sort_values("n_evals")["hv"].iloc[-1])
            row = summary.loc[("hv", algorithm)]
            assert row["common_evals"] == budget
            np.testing.assert_allclose(row["at_common_evals"], np.median(values), rtol=1e-12)
            assert np.isnan(summary.loc[("spacing", algorithm), "at_common_evals"])
            assert np.isnan(row["at_common_cpu"])  # the store records no CPU time


def test_hv_ratio_at_the_common_budget_is_against_the_reference_front(tmp_path):
    results = make_grid_results()
    build_report(results, tmp_path, baseline="nsga2", figures=False)
    whole = indicators.hypervolume(results.reference_front("plain"), REF)
    summary = _csv(tmp_path, "plain-summary").set_index(["indicator", "algorithm"])
    history = results.history[results.history["problem"] == "plain"]
    for algorithm in results.runs["algorithm"].unique():
        last = (
            history[history["algorithm"] == algorithm]
            .sort_values("n_evals")
            .groupby("run")["hv"]
            .last()
        )
        np.testing.assert_allclose(
            summary.loc[("hv_ratio", algorithm), "at_common_evals"],
            np.median(last) / whole,
            rtol=1e-12,
        )


# -- attainment -------------------------------------------------------------------------

runs_of_fronts = st.lists(
    st.lists(st.tuples(st.integers(0, 6), st.integers(0, 6)), min_size=0, max_size=4).map(
        lambda pts: np.array(pts, dtype=float).reshape(-1, 2)
    ),
    min_size=1,
    max_size=5,
)


def _attained(fronts, z):
    """How many of the runs have a point weakly dominating z."""
    return sum(bool(len(F)) and bool(np.any(np.all(F <= z, axis=1))) for F in fronts)


@settings(max_examples=60)
@given(runs_of_fronts, st.sampled_from([25.0, 50.0, 75.0, 100.0]))
def test_attainment_surface_bounds_what_enough_runs_attain(fronts, percentile):
    """A point is attained by at least ceil(k n / 100) of the n runs exactly when some point
    of the k % surface weakly dominates it (empty runs count in n)."""
    S = attainment_surface(fronts, percentile)
    needed = math.ceil(percentile * len(fronts) / 100)
    for z in np.array(np.meshgrid(np.arange(-0.5, 7.5), np.arange(-0.5, 7.5))).reshape(2, -1).T:
        by_surface = bool(len(S)) and bool(np.any(np.all(S <= z, axis=1)))
        assert by_surface == (_attained(fronts, z) >= needed), (z, S)


@settings(max_examples=60)
@given(runs_of_fronts, runs_of_fronts)
def test_eaf_difference_is_the_difference_of_shares(left, right):
    """Inside each rectangle, the share of left runs attaining a point minus that of right runs
    is the rectangle's value, whatever the numbers of runs and empty fronts."""
    rect = eaf_difference(left, right)
    covered = np.zeros(64, dtype=bool)
    grid = np.array(np.meshgrid(np.arange(-0.5, 7.5), np.arange(-0.5, 7.5))).reshape(2, -1).T
    for x0, y0, x1, y1, _ in rect:
        covered |= (grid[:, 0] >= x0) & (grid[:, 0] < x1) & (grid[:, 1] >= y0) & (grid[:, 1] < y1)
    for z in grid[~covered]:  # outside every rectangle the two EAFs agree
        assert _attained(left, z) / len(left) == pytest.approx(_attained(right, z) / len(right))
    for x0, y0, x1, y1, d in rect:
        z = np.array([(x0 + min(x1, x0 + 1)) / 2, (y0 + min(y1, y0 + 1)) / 2])
        expected = _attained(left, z) / len(left) - _attained(right, z) / len(right)
        assert d == pytest.approx(expected, abs=1e-12), (x0, y0, x1, y1)


def test_attainment_figures_are_drawn(toy):
    _, out, report = toy
    assert {"open-eaf", "open-eafdiff", "trap-eaf", "trap-eafdiff"} <= set(report.figures)
    svg = report.figures["trap-eafdiff"]["svg"].read_text()
    assert "A (solid) better" in svg and "C (dashed) better" in svg


# -- ranks across problems --------------------------------------------------------------


def test_critical_difference_needs_three_problems(toy, tmp_path):
    _, out, report = toy
    assert "No critical-difference diagram" in (out / "report.md").read_text()
    assert not any(name.endswith("-cd") for name in report.figures)
    grid = build_report(make_grid_results(), tmp_path, baseline="nsga2", figures=("cd",))
    assert {"hv-cd", "hv-ratio-cd"} <= set(grid.figures)
    assert "nsga2" in grid.figures["hv-cd"]["svg"].read_text()


# -- incomplete stores ------------------------------------------------------------------


def test_missing_and_failed_cells_are_said_at_the_top(tmp_path):
    results = make_results()
    runs = results.runs
    never = (runs["problem"] == "trap") & (runs["algorithm"] == "B")
    results.runs = runs[~never].copy()
    broken = (results.runs["problem"] == "open") & (results.runs["algorithm"] == "A")
    results.runs.loc[broken, "status"] = "failed"
    text = build_report(results, tmp_path, figures=False).path.read_text()
    top = text.split("## Study")[0]
    assert "Incomplete store: 4 of 24 runs" in top and "trap × B: 4 of 4 not run" in top
    assert "open × A: 4 failed" in top and "open × B: 1 failed" in top
    assert "B was not run on this scenario" in text
    assert "A has no successful run on this scenario: all 4 of its runs failed" in text


# -- the HTML page -------------------------------------------------------------------------


class _Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids, self.tables, self.figures, self.svgs = set(), [], [], 0
        self.refs, self.scripts_with_src, self.stack = [], 0, []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if "id" in attrs:  # unique on the page, the figures' own ids included
            assert attrs["id"] not in self.ids, f"id {attrs['id']} twice"
            self.ids.add(attrs["id"])
        if tag == "table" and attrs.get("id", "").startswith("table-"):
            self.tables.append(attrs["id"][6:])
        if tag == "figure":
            self.figures.append(attrs.get("id", "")[7:])
        if tag == "svg" and self.stack[-1:] == ["figure"]:
            self.svgs += 1
        for key in ("href", "src", "xlink:href"):
            if key in attrs:
                self.refs.append(attrs[key])
        if tag == "script" and "src" in attrs:
            self.scripts_with_src += 1
        if tag in ("figure", "table"):
            self.stack.append(tag)
        elif tag == "svg" and self.stack[-1:] == ["figure"]:
            self.stack.append("svg")

    def handle_endtag(self, tag):
        if self.stack and self.stack[-1] == tag:
            self.stack.pop()


def test_report_html_holds_every_table_and_figure_and_loads_nothing(toy):
    _, out, report = toy
    page = _Page()
    text = report.html.read_text()
    page.feed(text)
    assert report.html == out / "report.html"
    assert sorted(page.tables) == sorted(t.name for t in report.tables)
    assert sorted(page.figures) == sorted(report.figures)
    assert page.svgs == len(report.figures)
    md = (out / "report.md").read_text()
    for table in report.tables:
        assert f"#### {table.title}" in md or f"### {table.title}" in md
    for name in report.figures:
        assert f"figures/{name}.png" in md
    assert page.scripts_with_src == 0 and "<link" not in text and "@import" not in text
    for ref in page.refs:  # in-page anchors and images, the tables' files, nothing remote
        assert ref.startswith(("#", "data:image/png;base64,")) or (
            not ref.startswith(("http:", "https:", "//", "data:")) and (out / ref).is_file()
        ), ref
    bare = re.sub(r'xmlns(:\w+)?="[^"]*"', "", text)  # XML namespaces name, never fetch
    assert not re.findall(r"https?://", bare)
    assert 'href="#scenario-open"' in text and 'class="sortable"' in text


# -- archived stores -------------------------------------------------------------------------


def _report(argv):
    import argparse

    from pathbench.report.cli import add_report_arguments, report_command

    parser = argparse.ArgumentParser()
    add_report_arguments(parser)
    return report_command(parser.parse_args(argv))


@pytest.fixture
def tables_only(monkeypatch):
    """``pathbench report`` writing its text and tables only (the figures are tested above)."""
    import functools

    from pathbench.report import build

    monkeypatch.setattr(build, "build_report", functools.partial(build.build_report, figures=False))


def test_against_merges_archived_runs_with_suffixed_labels(smoke_store, tmp_path, tables_only):
    from pathbench.study import load_results

    old = tmp_path / "archive"
    shutil.copytree(smoke_store, old, ignore=shutil.ignore_patterns("report"))
    out = tmp_path / "merged"
    assert _report([str(smoke_store), "--against", str(old), "--out", str(out)]) == 0
    text = (out / "report.md").read_text()
    assert "suffixed with @archive" in text and "mpso as mpso@archive" in text
    assert "- Machine (2 of 2), store archive: CPU " in text  # each store's machine
    own = load_results(smoke_store, workspace=ROOT)
    hv = _csv(out, "paper-exp1-hypervolume").set_index("algorithm")
    for label in ("mpso", "wmpso", "nsga2"):
        values = own.runs[(own.runs["problem"] == "paper-exp1") & (own.runs["algorithm"] == label)][
            "hv"
        ]
        for shown in (label, f"{label}@archive"):
            np.testing.assert_allclose(hv.loc[shown, "hv_mean"], values.mean(), rtol=1e-12)
    assert "Incomplete store" not in text


def test_against_refuses_a_problem_defined_differently(smoke_store, tmp_path, capsys, tables_only):
    old = tmp_path / "archive"
    shutil.copytree(smoke_store, old, ignore=shutil.ignore_patterns("report"))
    with sqlite3.connect(old / "results.sqlite") as conn:
        conn.execute(
            "UPDATE runs SET problem_params = ? WHERE problem = 'paper-exp2'",
            (json.dumps({"lines": 9}),),
        )
    assert _report([str(smoke_store), "--against", str(old), "--out", str(tmp_path / "r")]) == 1
    err = capsys.readouterr().err
    assert "problem 'paper-exp2' is defined differently" in err and '"lines": 9' in err
    assert _report([str(smoke_store), "--against", str(tmp_path / "none")]) == 1
    assert "no such folder" in capsys.readouterr().err


def _set_reference_points(store, points: dict[str, list[float]], *, drop_global: bool) -> None:
    """Give problems of a stored study their own ``hv_ref`` (and drop ``[indicators.hv]``)."""
    with sqlite3.connect(store / "results.sqlite") as conn:
        (text,) = conn.execute("SELECT value FROM meta WHERE key = 'spec'").fetchone()
        spec = json.loads(text)
        for label, point in points.items():
            spec["problems"][label]["hv_ref"] = point
        if drop_global:
            spec["indicators"].pop("hv", None)
        conn.execute("UPDATE meta SET value = ? WHERE key = 'spec'", (json.dumps(spec),))


def test_against_compares_each_problems_own_reference_point(
    smoke_store, tmp_path, capsys, tables_only
):
    """Stores whose problems carry their own points (no [indicators.hv]) merge when the
    points agree, and are refused, naming the problem and both points, when one differs."""
    new, old = tmp_path / "new", tmp_path / "archive"
    for folder in (new, old):
        shutil.copytree(smoke_store, folder, ignore=shutil.ignore_patterns("report"))
        _set_reference_points(
            folder, {"paper-exp1": [200.0, 2.0], "paper-exp2": [200.0, 2.0]}, drop_global=True
        )
    out = tmp_path / "merged"
    assert _report([str(new), "--against", str(old), "--out", str(out)]) == 0
    hv = _csv(out, "paper-exp2-hypervolume").set_index("algorithm")
    assert hv.loc["mpso", "hv_mean"] == pytest.approx(hv.loc["mpso@archive", "hv_mean"], rel=1e-12)
    _set_reference_points(old, {"paper-exp2": [150.0, 2.0]}, drop_global=True)
    capsys.readouterr()
    assert _report([str(new), "--against", str(old), "--out", str(tmp_path / "r")]) == 1
    err = capsys.readouterr().err
    assert "problem 'paper-exp2' has the hypervolume reference point [150.0, 2.0] there" in err
    assert "[200.0, 2.0] in" in err and "Traceback" not in err


def test_the_header_lists_each_problems_own_reference_point(smoke_store, tmp_path, tables_only):
    """Problems with different points: the header says so and the problems' table gives
    each one's point; with one point for all, the header states it once."""
    store = tmp_path / "own"
    shutil.copytree(smoke_store, store, ignore=shutil.ignore_patterns("report"))
    _set_reference_points(
        store, {"paper-exp1": [200.0, 2.0], "paper-exp2": [30.0, 2.0]}, drop_global=True
    )
    assert _report([str(store), "--out", str(tmp_path / "r")]) == 0
    text = (tmp_path / "r" / "report.md").read_text()
    assert "- Hypervolume reference points: each problem's own (2 different" in text
    assert "| problem | plugin | overrides | HV reference point |" in text
    rows = [line for line in text.splitlines() if line.startswith("| paper-exp")]
    assert any(r.startswith("| paper-exp1 |") and r.endswith(" (200, 2) |") for r in rows)
    assert any(r.startswith("| paper-exp2 |") and r.endswith(" (30, 2) |") for r in rows)
    _set_reference_points(store, {"paper-exp2": [200.0, 2.0]}, drop_global=True)
    assert _report([str(store), "--out", str(tmp_path / "s")]) == 0
    text = (tmp_path / "s" / "report.md").read_text()
    assert "- Hypervolume reference point: (200, 2)" in text
    assert "HV reference point |" not in text


def test_a_study_of_many_problems_draws_each_class_as_small_multiples(tmp_path, monkeypatch):
    """Above SUITE_SCALE problems the per-problem figures give way to one fronts figure and
    one hypervolume figure per class, a panel per problem; per_problem_figures=True draws
    both, and False draws only the classes' whatever the number of problems."""
    from pathbench.report import build

    results = make_results(seed=4)
    kinds = ("fronts", "hypervolume", "eaf")
    small = build_report(results, tmp_path / "small", figures=kinds, workers=1)
    assert {"open-fronts", "trap-hypervolume", "open-eaf"} <= set(small.figures)
    assert not any("class" in name for name in small.figures)
    monkeypatch.setattr(build, "SUITE_SCALE", 1)
    many = build_report(results, tmp_path / "many", figures=kinds, workers=1)
    assert sorted(many.figures) == ["all-problems-class-fronts", "all-problems-class-hypervolume"]
    text = (tmp_path / "many" / "report.md").read_text()
    assert "## Problems by class" in text and "--per-problem-figures" in text
    both = build_report(
        results, tmp_path / "both", figures=kinds, workers=1, per_problem_figures=True
    )
    assert set(small.figures) == set(both.figures)
    assert not any("class" in name for name in both.figures)
    monkeypatch.setattr(build, "SUITE_SCALE", 12)
    never = build_report(
        results, tmp_path / "never", figures=kinds, workers=1, per_problem_figures=False
    )
    assert set(never.figures) == set(many.figures)


# -- figures written in two processes -------------------------------------------------------


def test_figures_written_in_two_processes_equal_those_written_in_one(tmp_path):
    results = make_results(seed=3)
    kinds = ("fronts", "eaf", "ecdf")
    serial = build_report(results, tmp_path / "serial", figures=kinds, workers=1)
    parallel = build_report(results, tmp_path / "parallel", figures=kinds, workers=2)
    assert list(serial.figures) == list(parallel.figures) and len(serial.figures) >= 4
    for name, paths in serial.figures.items():
        for ext, path in paths.items():
            assert path.read_bytes() == parallel.figures[name][ext].read_bytes(), (name, ext)
    assert (tmp_path / "serial" / "report.md").read_text() == (
        tmp_path / "parallel" / "report.md"
    ).read_text()


def test_two_builds_write_the_same_box_plots(tmp_path):
    """The box plots' jittered points come from a seeded generator: two builds of one report
    write the same files, whatever numpy's global generator holds."""
    results = make_results(seed=4)
    state = np.random.get_state()  # noqa: NPY002 (the global generator, left as it was)
    try:
        np.random.seed(1)  # noqa: NPY002
        first = build_report(results, tmp_path / "first", figures=("hypervolume",), workers=1)
        np.random.seed(2)  # noqa: NPY002
        second = build_report(results, tmp_path / "second", figures=("hypervolume",), workers=1)
    finally:
        np.random.set_state(state)  # noqa: NPY002
    assert len(first.figures) == 2
    for name, paths in first.figures.items():
        for ext, path in paths.items():
            assert path.read_bytes() == second.figures[name][ext].read_bytes(), (name, ext)


def test_a_figure_tight_layout_cannot_fit_is_laid_out_by_constrained_layout(tmp_path):
    """A figure whose texts tight layout cannot fit is handed to constrained layout: the
    warning that reaches the caller is constrained layout's, not tight layout's."""
    from matplotlib.figure import Figure

    from pathbench.report.figures import save_figure
    from pathbench.report.palette import tight_layout

    fig = Figure(figsize=(2.0, 1.5), layout=tight_layout())
    fig.add_subplot().set_ylabel("\n".join(["a label of many lines"] * 12))
    with pytest.warns(UserWarning) as caught:
        paths = save_figure(fig, tmp_path, "crowded")
    messages = [str(w.message) for w in caught]
    assert any(m.startswith("constrained_layout not applied") for m in messages), messages
    assert not any("tight layout not applied" in m.lower() for m in messages), messages
    assert paths["png"].stat().st_size > 0 and paths["svg"].stat().st_size > 0


def test_a_figure_failing_in_the_other_process_is_raised(tmp_path):
    from matplotlib.figure import Figure

    from pathbench.report.writing import write_figures

    def broken():
        raise ValueError("no such data")

    with pytest.raises(RuntimeError, match="no such data"):
        write_figures([("fine", Figure), ("broken", broken)], tmp_path, workers=2)
    assert (tmp_path / "fine.svg").is_file()


def test_an_eaf_difference_with_no_50_percent_surface_names_none():
    """Each side feasible in one run of four: the EAFs differ, no 50 % surface exists, and
    the figure is drawn without an empty legend (matplotlib warns of one; warnings fail)."""
    import warnings

    from pathbench.report.suite_figures import eaf_figure, eafdiff_figure

    class OneRunInFour:
        problem = None

        def fronts_by_run(self, algorithm):
            F = np.array([[1.0, 0.5], [2.0, 0.2]]) if algorithm == "A" else np.array([[1.5, 0.4]])
            return {0: F, 1: np.zeros((0, 2)), 2: np.zeros((0, 2)), 3: np.zeros((0, 2))}

    class NoFeasiblePoint:
        problem, label, algorithms = None, "none", ["A", "B"]

        def fronts_by_run(self, algorithm):
            return {0: np.zeros((0, 2)), 1: np.zeros((0, 2))}

    colors = {"A": "black", "B": "red"}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        figure = eafdiff_figure(OneRunInFour(), colors, "A", ["B"])
        empty = eaf_figure(NoFeasiblePoint(), colors)
    assert figure.axes[0].get_legend() is None
    assert empty.axes[0].get_legend() is None


@pytest.mark.parametrize("n", [3, 11])
def test_the_fronts_legend_goes_beside_the_axes(n):
    """The legend sits beside the axes, outside the data area, in a figure made wider by
    its width, however many entries it has. With no feasible point the note keeps off the
    axes' centre, where a one-point reference front is drawn."""
    from pathbench.report import figures

    class Fronts:
        problem = None
        reference = np.array([[2.0, 0.0]])
        reference_provider = "union"
        algorithms = [f"algo-{i}" for i in range(n)]

        def fronts_of(self, label):
            return pd.DataFrame({"f1": [], "f2": []})

        def best_run(self, label):
            return None

    colors = {label: "C0" for label in Fronts.algorithms}
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = figures.fronts_figure(Fronts(), colors)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    ax = fig.axes[0]
    legend = ax.get_legend()
    renderer = canvas.get_renderer()
    beside = legend.get_window_extent(renderer).x0 >= ax.get_window_extent(renderer).x1
    assert beside
    assert fig.get_size_inches()[0] > figures.COLUMN_WIDTH + 0.5
    note = [t for t in ax.texts if t.get_text() == "no feasible point in any run"]
    assert len(note) == 1 and note[0].get_position()[1] > 0.8
