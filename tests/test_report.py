"""The report: every table equals a recomputation from the store, every figure is an image.

The figures and the numbers are checked on the smoke study (studies/smoke.toml)
run into a temporary folder. The gaps a report must show (a failed run, an
algorithm that finds nothing on one scenario) are checked on a small
synthetic Results object built like the store builds one.
"""

from __future__ import annotations

import dataclasses
import itertools
import struct
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from report_stores import stored_results

from pathbench import indicators
from pathbench.report import build_report
from pathbench.report.formats import fmt, to_latex
from pathbench.report.tables import slug
from pathbench.study.spec import AlgorithmEntry, ProblemEntry, StudySpec

# Slow: real studies reported, figures drawn (skipped by `pytest -m "not slow"`).
pytestmark = pytest.mark.slow

REF = [200.0, 2.0]
ALGORITHMS = ["A", "B", "C"]
PROBLEMS = ["open", "trap"]
N_RUNS = 4


def _front(rng, n):
    """n mutually non-dominated points inside the reference box."""
    f1 = np.sort(rng.uniform(100, 180, n))
    f2 = np.sort(rng.uniform(0.05, 1.8, n))[::-1]
    return np.column_stack([f1, f2])


def make_results(seed=0):
    """A real store of synthetic runs: a failed run, an algorithm that finds nothing on
    one problem."""
    rng = np.random.default_rng(seed)
    runs, fronts, history = [], [], []
    for p, a, r in itertools.product(PROBLEMS, ALGORITHMS, range(N_RUNS)):
        failed = (p, a, r) == ("open", "B", 2)
        empty = p == "trap" and a == "C"
        n = 0 if (failed or empty) else int(rng.integers(1, 7))
        F = _front(rng, n)
        X = rng.uniform(-20, 20, (n, 3))
        n_evals = 200 + 10 * r
        runs.append(
            {
                "problem": p,
                "algorithm": a,
                "run": r,
                "seed": 100 + r,
                "status": "failed" if failed else "ok",
                "error": "Traceback (most recent call last):\n  File x\nRuntimeError: boom"
                if failed
                else None,
                "n_evals": n_evals,
                "n_generations": 10,
                "wall_time": float(rng.uniform(0.1, 1)),
                "hv": np.nan if failed else indicators.hypervolume(F, REF),
                "spacing": np.nan if failed else indicators.spacing(F),
                "front_size": 0 if failed else n,
            }
        )
        for i in range(n):
            fronts.append(
                {
                    "problem": p,
                    "algorithm": a,
                    "run": r,
                    "point": i,
                    "f1": F[i, 0],
                    "f2": F[i, 1],
                    "x": X[i],
                }
            )
        if not failed:
            final = runs[-1]["hv"]
            for g in range(10):
                history.append(
                    {
                        "problem": p,
                        "algorithm": a,
                        "run": r,
                        "generation": g,
                        "n_evals": (g + 1) * n_evals // 10,
                        "hv": final * (g + 1) / 10,
                        "front_size": n,
                    }
                )
    study = StudySpec(
        name="toy-study",
        description="",
        runs=N_RUNS,
        seed=7,
        indicators={"hv": {"ref": REF}},
        reference_front=None,
        problems=[ProblemEntry(p, "toy-map", {}) for p in PROBLEMS],
        algorithms=[AlgorithmEntry(a, a.lower(), {"n": 5}, None) for a in ALGORITHMS],
    )
    return stored_results(study, runs, fronts, history)


@pytest.fixture(scope="module", autouse=True)
def low_dpi():
    """PNGs at half the resolution: the same drawing, written faster."""
    from pathbench.report import figures

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(figures, "PNG_DPI", 100)
        yield


#: The figures these tests look at; the suite's views (runtimes, attainment, ranks) are
#: tested in test_report_suite.py.
FIGURES = ("map", "hypervolume", "fronts", "convergence", "coverage", "sensitivity")


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    results = make_results()
    out = tmp_path_factory.mktemp("report")
    report = build_report(results, out, figures=FIGURES)
    return results, out, report


ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    """The smoke study, run and reported once."""
    from pathbench.study import load_results, run_study

    folder = tmp_path_factory.mktemp("smoke")
    run_study(
        ROOT / "studies" / "smoke.toml",
        out=folder / "results",
        workers=2,
        quiet=True,
        workspace=ROOT,
    )
    results = load_results(folder / "results", workspace=ROOT)
    report = build_report(results, folder / "results" / "report", figures=FIGURES)
    return results, folder / "results" / "report", report


@pytest.fixture(scope="module")
def smoke_lattice(smoke, tmp_path_factory):
    """The smoke study's runs given a lattice reference front afterwards (no run repeated),
    reported with the fronts figure only."""
    import shutil

    from pathbench.study import load_results, run_study

    folder = tmp_path_factory.mktemp("smoke-lattice")
    shutil.copytree(smoke[1].parent, folder / "results", ignore=shutil.ignore_patterns("report"))
    text = (ROOT / "studies" / "smoke.toml").read_text()
    study = folder / "smoke-lattice.toml"
    study.write_text('reference_front = { provider = "lattice", levels = 21 }\n' + text)
    done = run_study(study, out=folder / "results", workers=1, quiet=True, workspace=ROOT)
    results = load_results(folder / "results", workspace=ROOT)
    assert len(results.runs) == len(smoke[0].runs), done
    report = build_report(results, folder / "report", figures=("fronts",))
    return results, folder / "report", report


# -- images ------------------------------------------------------------------------


def _png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    return struct.unpack(">II", head[16:24])


def test_every_figure_is_a_png_and_an_svg_of_sensible_size(smoke):
    import matplotlib.image

    results, _, report = smoke
    names = set(report.figures)
    for p in [e.label for e in results.study.problems]:
        assert {
            f"{p}-map",
            f"{p}-hypervolume",
            f"{p}-fronts",
            f"{p}-convergence",
            f"{p}-coverage",
        } <= names
    for paths in report.figures.values():
        width, height = _png_size(paths["png"])
        assert 300 <= width <= 4000 and 200 <= height <= 4000, (paths["png"], width, height)
        pixels = matplotlib.image.imread(paths["png"])
        assert pixels.shape[:2] == (height, width)
        assert pixels.std() > 0.01  # not a blank canvas
        root = ET.parse(paths["svg"]).getroot()
        assert root.tag.endswith("svg")


# -- tables against a recomputation -----------------------------------------------------


def _csv(out, name):
    return pd.read_csv(out / "tables" / f"{name}.csv", keep_default_na=True)


def _ok_fronts(results, p, a):
    ok = results.runs[
        (results.runs["problem"] == p)
        & (results.runs["algorithm"] == a)
        & (results.runs["status"] == "ok")
    ]
    return {int(r): results.front(p, a, int(r))[1] for r in ok["run"]}


def _labels(results):
    return [e.label for e in results.study.problems], [e.label for e in results.study.algorithms]


def _ref(results):
    return results.study.indicators["hv"]["ref"]


@pytest.mark.parametrize("which", ["smoke", "built"])
def test_coverage_and_spacing_table_equals_recomputation(which, request):
    results, out, _ = request.getfixturevalue(which)
    PROBLEMS, ALGORITHMS = _labels(results)
    for p in PROBLEMS:
        table = _csv(out, f"{p}-coverage-spacing").fillna({"b": ""})
        fronts = {a: _ok_fronts(results, p, a) for a in ALGORITHMS}
        best = {a: results.best_run(p, a) for a in ALGORITHMS}
        for a, b in itertools.permutations(ALGORITHMS, 2):
            row = table[(table["measure"] == "C") & (table["a"] == a) & (table["b"] == b)]
            assert len(row) == 1
            values = [
                indicators.coverage(fa, fb)
                for fa in fronts[a].values()
                for fb in fronts[b].values()
                if len(fb)
            ]
            expected = np.mean(values) if values else np.nan
            np.testing.assert_allclose(row["all_runs"].iloc[0], expected, rtol=1e-12)
            expected_best = indicators.coverage(fronts[a][best[a]], fronts[b][best[b]])
            np.testing.assert_allclose(row["best_runs"].iloc[0], expected_best, rtol=1e-12)
        for a in ALGORITHMS:
            row = table[(table["measure"] == "SP") & (table["a"] == a)]
            sps = [indicators.spacing(f) for f in fronts[a].values()]
            sps = [s for s in sps if not np.isnan(s)]
            np.testing.assert_allclose(
                row["all_runs"].iloc[0], np.mean(sps) if sps else np.nan, rtol=1e-12
            )
            np.testing.assert_allclose(
                row["best_runs"].iloc[0], indicators.spacing(fronts[a][best[a]]), rtol=1e-12
            )


@pytest.mark.parametrize("which", ["smoke", "built"])
def test_hypervolume_table_equals_recomputation(which, request):
    results, out, _ = request.getfixturevalue(which)
    PROBLEMS, ALGORITHMS = _labels(results)
    REF = _ref(results)
    for p in PROBLEMS:
        table = _csv(out, f"{p}-hypervolume").set_index("algorithm")
        for a in ALGORITHMS:
            fronts = _ok_fronts(results, p, a)
            hv = [indicators.hypervolume(F, REF) for F in fronts.values()]
            ok = results.runs[
                (results.runs["problem"] == p)
                & (results.runs["algorithm"] == a)
                & (results.runs["status"] == "ok")
            ]
            np.testing.assert_allclose(
                table.loc[a, ["hv_max", "hv_min", "hv_mean"]].to_numpy(dtype=float),
                [max(hv), min(hv), np.mean(hv)],
                rtol=1e-12,
            )
            np.testing.assert_allclose(table.loc[a, "time_mean"], ok["wall_time"].mean())
            assert table.loc[a, "ok"] == len(fronts)


@pytest.mark.parametrize("which", ["smoke", "built"])
def test_summary_table_equals_recomputation(which, request):
    from scipy.stats import mannwhitneyu

    from pathbench.stats import holm

    results, out, _ = request.getfixturevalue(which)
    PROBLEMS, ALGORITHMS = _labels(results)
    baseline = ALGORITHMS[0]
    for p in PROBLEMS:
        table = _csv(out, f"{p}-summary").set_index(["indicator", "algorithm"])
        fronts = {a: _ok_fronts(results, p, a) for a in ALGORITHMS}
        hv = {
            a: np.array([indicators.hypervolume(F, _ref(results)) for F in fronts[a].values()])
            for a in ALGORITHMS
        }
        for a in ALGORITHMS:
            row = table.loc[("hv", a)]
            q1, median, q3 = np.quantile(hv[a], [0.25, 0.5, 0.75])
            np.testing.assert_allclose(
                row[["median", "q1", "q3", "mean", "std"]].to_numpy(dtype=float),
                [median, q1, q3, hv[a].mean(), hv[a].std(ddof=1)],
                rtol=1e-9,
            )
            share = np.mean([len(F) > 0 for F in fronts[a].values()])
            np.testing.assert_allclose(row["feasible_share"], share)
        others = [a for a in ALGORITHMS if a != baseline]
        p_raw = [mannwhitneyu(hv[a], hv[baseline]).pvalue for a in others]
        for a, p_holm in zip(others, holm(p_raw), strict=True):
            row = table.loc[("hv", a)]
            np.testing.assert_allclose(row["p_holm"], p_holm, rtol=1e-9)
            wins = (hv[a][:, None] > hv[baseline][None, :]).mean()
            ties = (hv[a][:, None] == hv[baseline][None, :]).mean()
            np.testing.assert_allclose(row["a12"], wins + 0.5 * ties, rtol=1e-9)


def test_friedman_needs_three_algorithms_and_two_problems(smoke, built):
    """With 3 algorithms on 2 problems the test runs; the report says so either way."""
    for _, out, _ in (smoke, built):
        text = (out / "report.md").read_text()
        assert "Friedman test on hypervolume" in text
        ranks = _csv(out, "ranks")
        assert set(ranks.columns) >= {"algorithm", "mean_rank_hv", "mean_rank_spacing"}
        assert np.isclose(ranks["mean_rank_hv"].sum(), 6.0)  # ranks 1+2+3 on each problem


def test_friedman_not_applicable_is_said(tmp_path):
    results = _only_open(make_results(seed=2))
    keep = results.runs["algorithm"] != "C"
    results.runs = results.runs[keep]
    results.study = dataclasses.replace(results.study, algorithms=results.study.algorithms[:2])
    text = build_report(results, tmp_path, figures=False).path.read_text()
    assert "not applicable (needs at least 3 algorithms, has 2)" in text


# -- gaps ---------------------------------------------------------------------------


def test_failed_run_and_empty_algorithm_are_shown(built):
    _, out, _ = built
    text = (out / "report.md").read_text()
    assert "## Failures" in text
    failures = _csv(out, "failures")
    assert failures[["problem", "algorithm", "run", "status"]].values.tolist() == [
        ["open", "B", 2, "failed"]
    ]
    assert failures["error"].iloc[0] == "RuntimeError: boom"
    assert "RuntimeError: boom" in text
    assert "C found no feasible path in any run" in text
    hv = _csv(out, "trap-hypervolume").set_index("algorithm")
    assert hv.loc["C", "hv_max"] == 0.0
    cov = _csv(out, "trap-coverage-spacing")
    covered_c = cov[(cov["measure"] == "C") & (cov["b"] == "C")]
    assert covered_c["all_runs"].isna().all() and covered_c["best_runs"].isna().all()
    tex = (out / "tables" / "trap-coverage-spacing.tex").read_text()
    assert "---" in tex and r"\toprule" in tex and r"\bottomrule" in tex


def _only_open(results):
    for name in ("runs", "fronts", "history"):
        frame = getattr(results, name)
        setattr(results, name, frame[frame["problem"] == "open"])
    results.study = dataclasses.replace(results.study, problems=results.study.problems[:1])
    return results


def test_a_problem_without_draw_gets_a_note(tmp_path):
    results = _only_open(make_results(seed=1))
    results.study = dataclasses.replace(
        results.study,
        problems=[dataclasses.replace(e, name="blind") for e in results.study.problems],
    )
    report = build_report(results, tmp_path, figures=("map", "fronts"))
    text = report.path.read_text()
    assert "_No map:" in text and "open-map" not in report.figures
    assert "open-fronts" in report.figures


def test_unknown_baseline_names_the_closest(tmp_path):
    from pathbench.errors import UnknownNameError

    with pytest.raises(UnknownNameError, match="did you mean 'B'"):
        build_report(make_results(), tmp_path, baseline="BB")
    with pytest.raises(UnknownNameError, match="did you mean 'fronts'"):
        build_report(make_results(), tmp_path, figures=["front"])


def test_the_study_files_baseline_is_the_default(tmp_path):
    """Without --baseline the report tests against the study's baseline; the flag overrides it."""
    results = make_results()
    results.study = dataclasses.replace(results.study, baseline="B")
    report = build_report(results, tmp_path / "study", figures=False)
    assert "Baseline of the tests: B;" in report.path.read_text()
    report = build_report(results, tmp_path / "flag", baseline="C", figures=False)
    assert "Baseline of the tests: C;" in report.path.read_text()


# -- formatting -------------------------------------------------------------------------


def test_fmt_marks_missing_values_with_a_dash():
    """NaN and None are shown as an em dash; numbers keep four significant digits."""
    assert fmt(float("nan")) == "—" and fmt(None) == "—"
    assert fmt(123.456) == "123.5" and fmt(3) == "3"


def test_latex_is_booktabs_and_escapes_specials():
    frame = pd.DataFrame({"a_b": ["x & y", "50%"], "v": ["1 ± 2", "—"]})
    tex = to_latex(frame, caption="C_1", label="t1")
    assert r"a\_b" in tex and r"x \& y" in tex and r"50\%" in tex and r"$\pm$" in tex
    assert tex.index(r"\toprule") < tex.index(r"\midrule") < tex.index(r"\bottomrule")


# -- command line -------------------------------------------------------------------------


def _args(add, argv):
    import argparse

    parser = argparse.ArgumentParser()
    add(parser)
    return parser.parse_args(argv)


def test_show_writes_the_map_of_a_registered_problem_and_of_a_file(tmp_path, monkeypatch):
    from pathbench.report.cli import add_show_arguments, show_command

    monkeypatch.chdir(ROOT)
    out = tmp_path / "exp1.png"
    assert show_command(_args(add_show_arguments, ["paper-exp1", "--out", str(out)])) == 0
    width, height = _png_size(out)
    assert width > 300 and height > 300
    scenario = ROOT / "problems" / "path_planning" / "scenarios" / "paper-exp2.toml"
    svg = tmp_path / "exp2.svg"
    args = _args(add_show_arguments, [str(scenario), "--out", str(svg), "--grid"])
    assert show_command(args) == 0
    assert ET.parse(svg).getroot().tag.endswith("svg")


def test_report_command_refuses_a_missing_folder_and_a_bad_alpha(tmp_path, capsys):
    from pathbench.report.cli import add_report_arguments, report_command

    assert report_command(_args(add_report_arguments, [str(tmp_path / "none")])) == 1
    assert "no such folder" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        _args(add_report_arguments, [str(tmp_path), "--alpha", "2"])


# -- reference fronts, ablations and parameter grids ------------------------------------
#
# A synthetic study laid out as the grid contract says: a problem grid exp[lines=4|9]
# and a plain problem, MPSO and WMPSO over vmax, one NSGA-II, and a reference front.

GRID_ALGORITHMS = {  # label -> (group, grid, plugin, params, shift of the front: 0 is best)
    "mpso[vmax=0.02]": ("mpso", {"vmax": 0.02}, "mpso", {"vmax": 0.02}, 0.0),
    "mpso[vmax=0.1]": ("mpso", {"vmax": 0.1}, "mpso", {"vmax": 0.1}, 1.0),
    "wmpso[vmax=0.02]": ("wmpso", {"vmax": 0.02}, "wmpso", {"vmax": 0.02}, 1.0),
    "wmpso[vmax=0.1]": ("wmpso", {"vmax": 0.1}, "wmpso", {"vmax": 0.1}, 1.0),
    "nsga2": ("nsga2", {}, "nsga2", {}, 1.0),
}
GRID_PROBLEMS = {
    "exp[lines=4]": ("exp", {"lines": 4}),
    "exp[lines=9]": ("exp", {"lines": 9}),
    "plain": ("plain", {}),
}
GRID_RUNS = 6


def _reference_front():
    f1 = np.linspace(95.0, 185.0, 40)
    return np.column_stack([f1, 0.02 + 1.7 * ((185.0 - f1) / 90.0) ** 2])


def make_grid_results(seed=0, *, reference="lattice", algorithms=GRID_ALGORITHMS):
    """A real store of the grid design (with a reference front unless ``reference`` is
    None)."""
    rng = np.random.default_rng(seed)
    R = _reference_front() if reference else None
    runs, fronts, history = [], [], []
    for (p, (pgroup, pgrid)), (a, (agroup, agrid, _, _, shift)), r in itertools.product(
        GRID_PROBLEMS.items(), algorithms.items(), range(GRID_RUNS)
    ):
        n = 6
        f1 = np.linspace(100.0, 180.0, n)
        F = np.column_stack([f1, 0.05 + 1.7 * ((180.0 - f1) / 80.0) ** 2])
        F = F + (shift + rng.uniform(0, 0.4)) * np.array([12.0, 0.12])
        X = rng.uniform(-20, 20, (n, 3))
        row = {
            "problem": p,
            "algorithm": a,
            "run": r,
            "seed": 100 + r,
            "status": "ok",
            "error": None,
            "n_evals": 500,
            "n_generations": 10,
            "wall_time": float(rng.uniform(0.1, 1)),
            "hv": indicators.hypervolume(F, REF),
            "spacing": indicators.spacing(F),
            "front_size": n,
            "problem_group": pgroup,
            "algorithm_group": agroup,
            "problem.lines": pgrid.get("lines", np.nan),
            "algorithm.vmax": agrid.get("vmax", np.nan),
        }
        if R is not None:
            row |= {
                "igd_plus": indicators.igd_plus(F, R),
                "hv_ratio": indicators.hv_ratio(F, REF, R),
            }
        runs.append(row)
        fronts += [
            {
                "problem": p,
                "algorithm": a,
                "run": r,
                "point": i,
                "f1": F[i, 0],
                "f2": F[i, 1],
                "x": X[i],
            }
            for i in range(n)
        ]
        history += [
            {
                "problem": p,
                "algorithm": a,
                "run": r,
                "generation": g,
                "n_evals": 50 * (g + 1),
                "hv": row["hv"] * (g + 1) / 4,
                "front_size": n,
            }
            for g in range(4)
        ]

    study = StudySpec(
        name="grid-study",
        description="",
        runs=GRID_RUNS,
        seed=7,
        indicators={"hv": {"ref": REF}},
        claims=(("mpso", "wmpso"), ("mpso", "nsga2")),
        reference_front={"provider": reference, "levels": 201} if reference else None,
        problems=[
            ProblemEntry(p, "toy-map", dict(grid), g, grid)
            for p, (g, grid) in GRID_PROBLEMS.items()
        ],
        algorithms=[
            AlgorithmEntry(a, name, params, None, g, grid)
            for a, (g, grid, name, params, _) in algorithms.items()
        ],
    )
    return stored_results(study, runs, fronts, history, reference=R)


@pytest.fixture(scope="module")
def grid_built(tmp_path_factory):
    results = make_grid_results()
    out = tmp_path_factory.mktemp("grid-report")
    report = build_report(
        results, out, baseline="mpso[vmax=0.02]", figures=("fronts", "sensitivity")
    )
    return results, out, report


@pytest.fixture(scope="module")
def grid_raw(tmp_path_factory):
    """The same design without a reference front; tables only."""
    results = make_grid_results(seed=1, reference=None)
    out = tmp_path_factory.mktemp("grid-raw")
    return results, out, build_report(results, out, figures=False)


def _values(results, p, a, column):
    runs = results.runs
    return runs.loc[
        (runs["problem"] == p) & (runs["algorithm"] == a) & (runs["status"] == "ok"), column
    ].to_numpy(dtype=float)


def _recomputed(results, p, a, indicator):
    """An indicator of each successful run, recomputed from the fronts and the reference."""
    fronts = _ok_fronts(results, p, a).values()
    R = results.reference_front(p)
    if indicator == "hv":
        return np.array([indicators.hypervolume(F, _ref(results)) for F in fronts])
    if indicator == "hv_ratio":
        return np.array([indicators.hv_ratio(F, _ref(results), R) for F in fronts])
    return np.array([indicators.igd_plus(F, R) for F in fronts])


def test_summary_has_the_reference_indicators_against_the_baseline(grid_built):
    from scipy.stats import mannwhitneyu

    from pathbench.stats import holm

    results, out, _ = grid_built
    baseline = "mpso[vmax=0.02]"
    others = [a for a in GRID_ALGORITHMS if a != baseline]
    for p in GRID_PROBLEMS:
        table = _csv(out, f"{slug(p)}-summary").set_index(["indicator", "algorithm"])
        assert {"hv", "hv_ratio", "igd_plus"} <= set(table.index.get_level_values(0))
        for indicator in ("hv_ratio", "igd_plus"):
            values = {a: _recomputed(results, p, a, indicator) for a in GRID_ALGORITHMS}
            for a in GRID_ALGORITHMS:
                np.testing.assert_allclose(
                    table.loc[(indicator, a), "median"], np.median(values[a]), rtol=1e-12
                )
            p_holm = holm([mannwhitneyu(values[a], values[baseline]).pvalue for a in others])
            np.testing.assert_allclose(
                table.loc[[(indicator, a) for a in others], "p_holm"], p_holm, rtol=1e-9
            )
    text = (out / "report.md").read_text()
    assert "Reference front: lattice" in text
    assert "Smaller is better for IGD+, spacing" in text


def test_ablation_table_reads_each_variant_against_the_baseline(grid_built):
    from scipy.stats import mannwhitneyu

    from pathbench.stats import a12_magnitude, holm, vargha_delaney_a12

    results, out, _ = grid_built
    baseline = "mpso[vmax=0.02]"
    others = [a for a in GRID_ALGORITHMS if a != baseline]
    for p in GRID_PROBLEMS:
        table = _csv(out, f"{slug(p)}-ablation").set_index("algorithm")
        assert list(table.index) == list(GRID_ALGORITHMS)  # one row per variant
        assert table.loc[baseline, "differs"] == "(baseline)"
        assert table.loc["wmpso[vmax=0.02]", "differs"] == "plugin wmpso"
        assert table.loc["mpso[vmax=0.1]", "differs"] == "vmax=0.1"
        assert table.loc["nsga2", "differs"] == "plugin nsga2, vmax default"
        for indicator, higher in (("hv", True), ("hv_ratio", True), ("igd_plus", False)):
            values = {a: _recomputed(results, p, a, indicator) for a in GRID_ALGORITHMS}
            p_holm = holm([mannwhitneyu(values[a], values[baseline]).pvalue for a in others])
            for a, expected in zip(others, p_holm, strict=True):
                row = table.loc[a]
                a12 = vargha_delaney_a12(values[a], values[baseline])
                np.testing.assert_allclose(row[f"{indicator}_p_holm"], expected, rtol=1e-9)
                np.testing.assert_allclose(row[f"{indicator}_a12"], a12, rtol=1e-12)
                assert row[f"{indicator}_magnitude"] == a12_magnitude(a12)
                better = a12 > 0.5 if higher else a12 < 0.5
                mark = ("+" if better else "\u2212") if expected < 0.05 else "\u2248"
                assert row[f"{indicator}_mark"] == mark
                np.testing.assert_allclose(row[f"{indicator}_median"], np.median(values[a]))
    # the baseline beats every variant here, significantly on the hypervolume
    assert set(_csv(out, "plain-ablation")["hv_mark"].dropna()) == {"\u2212"}
    tex = (out / "tables" / "plain-ablation.tex").read_text()
    assert r"\multicolumn{4}{c}{HV ratio}" in tex and r"\cmidrule(lr){5-8}" in tex


def test_ranks_include_the_reference_indicators(grid_built):
    results, out, _ = grid_built
    ranks = _csv(out, "ranks").set_index("algorithm")
    tidy = results.tidy()
    for indicator, higher in (("hv_ratio", True), ("igd_plus", False)):
        medians = (
            tidy[tidy["indicator"] == indicator]
            .groupby(["problem", "algorithm"])["value"]
            .median()
            .unstack()
        )
        expected = (-medians if higher else medians).rank(axis=1).mean()
        np.testing.assert_allclose(
            ranks[f"mean_rank_{indicator}"], expected[ranks.index], rtol=1e-12
        )
    text = (out / "report.md").read_text()
    assert "Friedman test on IGD+" in text and "Friedman test on HV ratio" in text


def _claims_expected(results, group, indicator, alpha=0.05):
    from scipy.stats import mannwhitneyu

    from pathbench.stats import holm, vargha_delaney_a12

    pairs = []
    for p in (p for p, (g, _) in GRID_PROBLEMS.items() if g == group):
        for v in (0.02, 0.1):
            s = f"mpso[vmax={v}]"
            pairs += [(p, s, "mpso_vs_wmpso", f"wmpso[vmax={v}]"), (p, s, "mpso_vs_nsga2", "nsga2")]
    values = {
        (p, a): _values(results, p, a, indicator) for p in GRID_PROBLEMS for a in GRID_ALGORITHMS
    }
    raw = [mannwhitneyu(values[(p, s)], values[(p, r)]).pvalue for p, s, _, r in pairs]
    out = {}
    for (p, s, key, r), p_holm in zip(pairs, holm(raw), strict=True):
        a12 = vargha_delaney_a12(values[(p, s)], values[(p, r)])
        out[(p, s, key)] = (r, p_holm, a12, bool(p_holm < alpha and a12 > 0.5))
    return out


@pytest.mark.parametrize("which, indicator", [("grid_built", "hv_ratio"), ("grid_raw", "hv")])
def test_sensitivity_tables_equal_recomputation(which, indicator, request):
    results, out, _ = request.getfixturevalue(which)
    for group in ("exp", "plain"):
        means = _csv(out, f"{group}-sensitivity-{indicator}")
        members = [p for p, (g, _) in GRID_PROBLEMS.items() if g == group]
        assert sorted(set(means["problem"])) == sorted(members)
        for row in means.itertuples():
            expected = _values(results, row.problem, row.algorithm, indicator)
            np.testing.assert_allclose(row.mean, expected.mean(), rtol=1e-12)
            assert row.n == len(expected)
        claims = _csv(out, f"{group}-claims").set_index(["problem", "algorithm"])
        expected = _claims_expected(results, group, indicator)
        assert len(claims) == 2 * len(members)  # cells: problem variant x vmax setting
        for (p, s, key), (rival, p_holm, a12, holds) in expected.items():
            row = claims.loc[(p, s)]
            assert row[f"{key}_rival"] == rival
            np.testing.assert_allclose(row[f"{key}_p_holm"], p_holm, rtol=1e-9)
            np.testing.assert_allclose(row[f"{key}_a12"], a12, rtol=1e-12)
            assert bool(row[f"{key}_holds"]) == holds
    # by construction MPSO at vmax = 0.02 beats both rivals everywhere, at 0.1 neither
    claims = _csv(out, "exp-claims").set_index("algorithm_grid")
    assert claims.loc["vmax=0.02", ["mpso_vs_wmpso_holds", "mpso_vs_nsga2_holds"]].all(axis=None)
    assert not claims.loc["vmax=0.1", ["mpso_vs_wmpso_holds", "mpso_vs_nsga2_holds"]].any(axis=None)
    text = (out / "report.md").read_text()
    assert "## Sensitivity to the parameters" in text and "exp (lines), mpso (vmax)" in text


def test_claims_without_their_groups_are_skipped_with_a_note(tmp_path):
    algorithms = {k: v for k, v in GRID_ALGORITHMS.items() if not k.startswith("wmpso")}
    results = make_grid_results(algorithms=algorithms)
    report = build_report(results, tmp_path, figures=False)
    text = report.path.read_text()
    assert "claim \"mpso beats wmpso\" not tested: the study has no algorithm group 'wmpso'" in text
    claims = _csv(tmp_path, "exp-claims")
    assert "mpso_vs_nsga2_holds" in claims and "mpso_vs_wmpso_holds" not in claims
    report = build_report(results, tmp_path / "none", figures=False, claims=[("ga", "pso")])
    assert not (tmp_path / "none" / "tables" / "exp-claims.csv").exists()
    assert "no algorithm group 'ga' or 'pso'" in report.path.read_text()


def test_reference_front_and_heatmaps_are_drawn(grid_built):
    import matplotlib.image

    _, _, report = grid_built
    for name in ("exp-sensitivity", "plain-sensitivity", "exp-lines-4-fronts"):
        paths = report.figures[name]
        width, height = _png_size(paths["png"])
        assert 300 <= width <= 4000 and 150 <= height <= 4000, (name, width, height)
        assert matplotlib.image.imread(paths["png"]).std() > 0.01
        assert ET.parse(paths["svg"]).getroot().tag.endswith("svg")
    svg = report.figures["exp-lines-4-fronts"]["svg"].read_text()
    assert "reference (lattice)" in svg
    assert "exp-lines-4-hypervolume" not in report.figures  # only the kinds asked for


def test_a_study_without_reference_or_grids_reports_as_before(built, smoke):
    for results, out, report in (built, smoke):
        text = (out / "report.md").read_text()
        assert "Reference front" not in text and "Sensitivity" not in text
        assert "-ablation" in text  # the ablation view needs no grid
        assert not any(name.endswith("sensitivity") for name in report.figures)
        for p in _labels(results)[0]:
            summary = _csv(out, f"{slug(p)}-summary")
            # the smoke study's store records CPU time, the synthetic one does not
            cpu = {"cpu_time"} if results is smoke[0] else set()
            assert set(summary["indicator"]) == {
                "hv",
                "spacing",
                "front_size",
                "n_evals",
                "wall_time",
                *cpu,
            }
            assert "reference (" not in report.figures[f"{slug(p)}-fronts"]["svg"].read_text()


def test_a_real_study_with_a_lattice_reference_is_reported_against_it(smoke_lattice):
    results, out, report = smoke_lattice
    problems, algorithms = _labels(results)
    baseline = algorithms[0]
    for p in problems:
        R = results.reference_front(p)
        assert R is not None and len(R)
        table = _csv(out, f"{slug(p)}-summary").set_index(["indicator", "algorithm"])
        ablation = _csv(out, f"{slug(p)}-ablation").set_index("algorithm")
        for a in algorithms:
            fronts = list(_ok_fronts(results, p, a).values())
            ratio = [indicators.hv_ratio(F, _ref(results), R) for F in fronts]
            igd = [v for v in (indicators.igd_plus(F, R) for F in fronts) if not np.isnan(v)]
            np.testing.assert_allclose(
                table.loc[("hv_ratio", a), "mean"], np.mean(ratio), rtol=1e-9
            )
            np.testing.assert_allclose(
                table.loc[("igd_plus", a), "median"], np.median(igd) if igd else np.nan, rtol=1e-9
            )
            for ind in ("hv", "hv_ratio", "igd_plus"):
                np.testing.assert_allclose(
                    ablation.loc[a, f"{ind}_p_holm"], table.loc[(ind, a), "p_holm"], equal_nan=True
                )
        assert ablation.loc[baseline, "differs"] == "(baseline)"
        svg = report.figures[f"{slug(p)}-fronts"]["svg"].read_text()
        assert "reference (lattice)" in svg
    text = (out / "report.md").read_text()
    assert "- Reference front: lattice (" in text and "Friedman test on IGD+" in text


GRID_STUDY = """
name = "tiny-grid"
runs = 3
seed = 5
budget = { generations = 8 }
reference_front = "union"
claims = [["mpso", "wmpso"], ["mpso", "nsga2"]]

[problems.exp1]
name = "paper-exp1"
lines = { grid = [4, 9] }

[algorithms.mpso]
vmax = { grid = [0.05, 0.2] }

[algorithms.wmpso]
vmax = { grid = [0.05, 0.2] }

[algorithms.nsga2]
budget = { evaluations = 400 }

[indicators.hv]
ref = [200.0, 2.0]
"""


def test_a_real_grid_study_gets_its_sensitivity_view(tmp_path):
    from pathbench.study import load_results, run_study

    (tmp_path / "grid.toml").write_text(GRID_STUDY)
    run_study(
        tmp_path / "grid.toml", out=tmp_path / "results", workers=2, quiet=True, workspace=ROOT
    )
    results = load_results(tmp_path / "results", workspace=ROOT)
    report = build_report(results, tmp_path / "report", figures=("sensitivity",))
    out = tmp_path / "report"
    means = _csv(out, "exp1-sensitivity-hv_ratio")
    assert set(means["problem"]) == {"exp1[lines=4]", "exp1[lines=9]"}
    assert len(means) == 2 * 5
    for row in means.itertuples():
        expected = _values(results, row.problem, row.algorithm, "hv_ratio")
        np.testing.assert_allclose(row.mean, expected.mean(), rtol=1e-12)
    claims = _csv(out, "exp1-claims").set_index(["problem", "algorithm"])
    assert list(claims["algorithm_grid"]) == ["vmax=0.05", "vmax=0.2"] * 2
    assert (
        claims.loc[("exp1[lines=9]", "mpso[vmax=0.2]"), "mpso_vs_wmpso_rival"] == "wmpso[vmax=0.2]"
    )
    assert (claims["mpso_vs_nsga2_rival"] == "nsga2").all()
    assert "exp1-sensitivity" in report.figures
    text = (out / "report.md").read_text()
    assert (
        "- Reference front: union (" in text and "exp1 (lines), mpso (vmax), wmpso (vmax)" in text
    )
