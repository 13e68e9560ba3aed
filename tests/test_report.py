"""The report: every table equals a recomputation from the store, every figure is an image.

The figures and the numbers are checked on the smoke study (studies/smoke.toml)
run into a temporary folder. The gaps a report must show (a failed run, an
algorithm that finds nothing on one scenario) are checked on a small
synthetic Results object built like the store builds one.
"""

from __future__ import annotations

import itertools
import struct
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from pathbench import indicators
from pathbench.report import build_report
from pathbench.report.formats import fmt, to_latex

REF = [200.0, 2.0]
ALGORITHMS = ["A", "B", "C"]
PROBLEMS = ["open", "trap"]
N_RUNS = 4


class ToyMap:
    """A problem-like object with a map: one square obstacle between S and T."""

    name = "toy"
    n_var = 3

    def draw(self, ax, X=None, *, grid=False, path_kwargs=None):
        ax.fill([40, 60, 60, 40], [-10, -10, 10, 10], color="0.5")
        ax.plot([0, 100], [0, 0], "k*", markersize=6)
        if X is not None:
            xs = np.linspace(0, 100, X.shape[1] + 2)
            for row in np.atleast_2d(X):
                ax.plot(xs, np.r_[0.0, row, 0.0], **(path_kwargs or {}))
        ax.set_xlabel("x (map units)")
        ax.set_ylabel("y (map units)")
        return ax


def _front(rng, n):
    """n mutually non-dominated points inside the reference box."""
    f1 = np.sort(rng.uniform(100, 180, n))
    f2 = np.sort(rng.uniform(0.05, 1.8, n))[::-1]
    return np.column_stack([f1, f2])


@dataclass
class FakeResults:
    """The results contract, held in memory."""

    study: SimpleNamespace
    runs: pd.DataFrame
    fronts: pd.DataFrame
    history: pd.DataFrame
    problems: dict = field(default_factory=dict)

    def tidy(self):
        ok = self.runs[self.runs["status"] == "ok"]
        cols = ["hv", "spacing", "front_size", "n_evals", "wall_time"]
        return ok.melt(id_vars=["problem", "algorithm", "run"], value_vars=cols,
                       var_name="indicator", value_name="value")

    def front(self, problem, algorithm, run):
        rows = self.fronts[(self.fronts["problem"] == problem)
                           & (self.fronts["algorithm"] == algorithm)
                           & (self.fronts["run"] == run)].sort_values("point")
        X = np.array(list(rows["x"]), dtype=float).reshape(len(rows), 3)
        return X, rows[["f1", "f2"]].to_numpy(dtype=float)

    def best_run(self, problem, algorithm):
        runs = self.runs[(self.runs["problem"] == problem) & (self.runs["algorithm"] == algorithm)
                         & (self.runs["status"] == "ok")].sort_values("run")
        return int(runs.loc[runs["hv"].idxmax(), "run"])

    def problem(self, label):
        return self.problems[label]


def make_results(seed=0) -> FakeResults:
    rng = np.random.default_rng(seed)
    runs, fronts, history = [], [], []
    for p, a, r in itertools.product(PROBLEMS, ALGORITHMS, range(N_RUNS)):
        failed = (p, a, r) == ("open", "B", 2)
        empty = p == "trap" and a == "C"
        n = 0 if (failed or empty) else int(rng.integers(1, 7))
        F = _front(rng, n)
        X = rng.uniform(-20, 20, (n, 3))
        n_evals = 200 + 10 * r
        runs.append({
            "problem": p, "algorithm": a, "run": r, "seed": 100 + r,
            "status": "failed" if failed else "ok",
            "error": "Traceback (most recent call last):\n  File x\nRuntimeError: boom"
            if failed else None,
            "n_evals": n_evals, "n_generations": 10, "wall_time": float(rng.uniform(0.1, 1)),
            "hv": np.nan if failed else indicators.hypervolume(F, REF),
            "spacing": np.nan if failed else indicators.spacing(F),
            "front_size": 0 if failed else n,
        })
        for i in range(n):
            fronts.append({"problem": p, "algorithm": a, "run": r, "point": i,
                           "f1": F[i, 0], "f2": F[i, 1], "x": X[i]})
        if not failed:
            final = runs[-1]["hv"]
            for g in range(10):
                history.append({"problem": p, "algorithm": a, "run": r, "generation": g,
                                "n_evals": (g + 1) * n_evals // 10,
                                "hv": final * (g + 1) / 10, "front_size": n})
    study = SimpleNamespace(
        name="toy-study", description="", runs=N_RUNS, seed=7,
        indicators={"hv": {"ref": REF}}, reference_front=None,
        problems=[SimpleNamespace(label=p, name="toy", overrides={}) for p in PROBLEMS],
        algorithms=[SimpleNamespace(label=a, name=a.lower(), params={"n": 5}, budget=None)
                    for a in ALGORITHMS],
    )
    return FakeResults(study, pd.DataFrame(runs), pd.DataFrame(fronts), pd.DataFrame(history),
                       {p: ToyMap() for p in PROBLEMS})


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    results = make_results()
    out = tmp_path_factory.mktemp("report")
    report = build_report(results, out)
    return results, out, report


ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    """The smoke study, run and reported once."""
    from pathbench.study import load_results, run_study

    folder = tmp_path_factory.mktemp("smoke")
    run_study(ROOT / "studies" / "smoke.toml", out=folder / "results", workers=2, quiet=True,
              workspace=ROOT)
    results = load_results(folder / "results", workspace=ROOT)
    report = build_report(results, folder / "results" / "report")
    return results, folder / "results" / "report", report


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
        assert {f"{p}-map", f"{p}-hypervolume", f"{p}-fronts", f"{p}-convergence",
                f"{p}-coverage"} <= names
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
    ok = results.runs[(results.runs["problem"] == p) & (results.runs["algorithm"] == a)
                      & (results.runs["status"] == "ok")]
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
            values = [indicators.coverage(fa, fb) for fa in fronts[a].values()
                      for fb in fronts[b].values() if len(fb)]
            expected = np.mean(values) if values else np.nan
            np.testing.assert_allclose(row["all_runs"].iloc[0], expected, rtol=1e-12)
            expected_best = indicators.coverage(fronts[a][best[a]], fronts[b][best[b]])
            np.testing.assert_allclose(row["best_runs"].iloc[0], expected_best, rtol=1e-12)
        for a in ALGORITHMS:
            row = table[(table["measure"] == "SP") & (table["a"] == a)]
            sps = [indicators.spacing(f) for f in fronts[a].values()]
            sps = [s for s in sps if not np.isnan(s)]
            np.testing.assert_allclose(row["all_runs"].iloc[0],
                                       np.mean(sps) if sps else np.nan, rtol=1e-12)
            np.testing.assert_allclose(row["best_runs"].iloc[0],
                                       indicators.spacing(fronts[a][best[a]]), rtol=1e-12)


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
            ok = results.runs[(results.runs["problem"] == p) & (results.runs["algorithm"] == a)
                              & (results.runs["status"] == "ok")]
            np.testing.assert_allclose(table.loc[a, ["hv_max", "hv_min", "hv_mean"]].to_numpy(
                dtype=float), [max(hv), min(hv), np.mean(hv)], rtol=1e-12)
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
        hv = {a: np.array([indicators.hypervolume(F, _ref(results)) for F in fronts[a].values()])
              for a in ALGORITHMS}
        for a in ALGORITHMS:
            row = table.loc[("hv", a)]
            q1, median, q3 = np.quantile(hv[a], [0.25, 0.5, 0.75])
            np.testing.assert_allclose(row[["median", "q1", "q3", "mean", "std"]].to_numpy(
                dtype=float), [median, q1, q3, hv[a].mean(), hv[a].std(ddof=1)], rtol=1e-9)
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
    results.study.algorithms = results.study.algorithms[:2]
    text = build_report(results, tmp_path).path.read_text()
    assert "not applicable (needs at least 3 algorithms, has 2)" in text


# -- gaps ---------------------------------------------------------------------------


def test_failed_run_and_empty_algorithm_are_shown(built):
    _, out, _ = built
    text = (out / "report.md").read_text()
    assert "## Failures" in text
    failures = _csv(out, "failures")
    assert failures[["problem", "algorithm", "run", "status"]].values.tolist() == [
        ["open", "B", 2, "failed"]]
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
    results.study.problems = results.study.problems[:1]
    return results


def test_a_problem_without_draw_gets_a_note(tmp_path):
    results = _only_open(make_results(seed=1))
    results.problems = {p: SimpleNamespace(name="blind") for p in PROBLEMS}
    report = build_report(results, tmp_path)
    text = report.path.read_text()
    assert "_No map:" in text and "open-map" not in report.figures
    assert "open-fronts" in report.figures


def test_unknown_baseline_names_the_closest(tmp_path):
    from pathbench.errors import UnknownNameError

    with pytest.raises(UnknownNameError, match="did you mean 'B'"):
        build_report(make_results(), tmp_path, baseline="BB")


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
