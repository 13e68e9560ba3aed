"""Statistics over tidy frames: properties of Holm and A12, and example tests of every table."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
import scikit_posthocs
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats as sps
from strategies import objective_arrays, pvalue_arrays, samples

from pathbench.errors import UnknownNameError
from pathbench.indicators import coverage
from pathbench.stats import (
    COLUMNS,
    MARK_BETTER,
    MARK_TIE,
    MARK_WORSE,
    a12_magnitude,
    best_runs,
    bootstrap_median_ci,
    coverage_matrix,
    feasible_share,
    friedman,
    holm,
    pairwise,
    summary,
    vargha_delaney_a12,
)


def tidy(data: dict) -> pd.DataFrame:
    """A tidy frame from {(problem, algorithm, indicator): [values of runs 0, 1, ...]}."""
    rows = [
        (problem, algorithm, run, indicator, value)
        for (problem, algorithm, indicator), values in data.items()
        for run, value in enumerate(values)
    ]
    return pd.DataFrame(rows, columns=list(COLUMNS))


def holm_by_definition(p: np.ndarray) -> np.ndarray:
    """Holm's adjusted p-values, one at a time from the sorted list."""
    order = np.argsort(p, kind="stable")
    m = len(p)
    out = np.empty(m)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p[i]))
        out[i] = running
    return out


# -- Holm ----------------------------------------------------------------------


@given(pvalue_arrays())
def test_holm_is_at_least_raw_at_most_one_and_keeps_the_order(p):
    """Holm-adjusted p-values are >= the raw ones, <= 1, and ordered like the raw ones."""
    adjusted = holm(p)
    assert np.all(adjusted >= p) and np.all(adjusted <= 1.0)
    i, j = np.meshgrid(np.arange(len(p)), np.arange(len(p)), indexing="ij")
    raw_less = p[i] < p[j]
    assert np.all(adjusted[i][raw_less] <= adjusted[j][raw_less])


@given(pvalue_arrays())
def test_holm_matches_the_step_down_definition(p):
    """Holm's vectorised adjustment equals the step-down computed one p-value at a time."""
    np.testing.assert_allclose(holm(p), holm_by_definition(p), rtol=1e-12, atol=0)


def test_holm_examples_and_nan():
    np.testing.assert_allclose(holm([0.01, 0.04, 0.03]), [0.03, 0.06, 0.06])
    np.testing.assert_allclose(holm([0.5, 0.4]), [0.8, 0.8])
    out = holm([0.01, np.nan, 0.04])
    np.testing.assert_allclose(out, [0.02, np.nan, 0.04])
    assert holm([]).shape == (0,)
    with pytest.raises(ValueError, match=r"pvalues\[1\] is 1.5"):
        holm([0.1, 1.5])
    with pytest.raises(ValueError, match="one-dimensional"):
        holm([[0.1]])


# -- A12 -----------------------------------------------------------------------


@given(samples(min_size=1))
def test_a12_of_a_sample_with_itself_is_one_half(x):
    """A12(x, x) = 0.5 for every non-empty sample."""
    assert vargha_delaney_a12(x, x) == 0.5


@given(samples(min_size=1), samples(min_size=1))
def test_a12_is_complementary_and_matches_its_definition(x, y):
    """A12(x, y) + A12(y, x) = 1, and A12(x, y) = P(X > Y) + 0.5 P(X = Y)."""
    a, b = vargha_delaney_a12(x, y), vargha_delaney_a12(y, x)
    assert a + b == pytest.approx(1.0, abs=1e-12)
    greater = (x[:, None] > y[None, :]).mean()
    equal = (x[:, None] == y[None, :]).mean()
    assert a == pytest.approx(greater + 0.5 * equal, abs=1e-12)


@settings(max_examples=30)
@given(samples(min_size=1, max_size=15), samples(min_size=1, max_size=15))
def test_pairwise_is_antisymmetric_and_agrees_with_scipy(x, y):
    """Swapping two algorithms swaps + and −, gives 1 − A12, the same p and the same magnitude."""
    df = tidy({("p", "a", "hypervolume"): x, ("p", "b", "hypervolume"): y})
    ab = pairwise(df).iloc[0]
    ba = pairwise(df.iloc[::-1]).iloc[0]  # b appears first, so the pair is (b, a)
    assert (ab["algorithm"], ab["versus"], ba["algorithm"], ba["versus"]) == ("a", "b", "b", "a")
    expected = sps.mannwhitneyu(x, y, alternative="two-sided")
    assert ab["p"] == pytest.approx(expected.pvalue, rel=1e-12)
    assert ab["a12"] == pytest.approx(vargha_delaney_a12(x, y), abs=1e-12)
    assert ba["a12"] == pytest.approx(1 - ab["a12"], abs=1e-12)
    assert ba["p"] == pytest.approx(ab["p"], rel=1e-9)
    assert ba["magnitude"] == ab["magnitude"]
    flipped = {MARK_BETTER: MARK_WORSE, MARK_WORSE: MARK_BETTER, MARK_TIE: MARK_TIE}
    assert ba["mark"] == flipped[ab["mark"]]


def test_a12_magnitude_thresholds_are_symmetric():
    for a12, label in [
        (0.5, "negligible"),
        (0.559, "negligible"),
        (0.56, "small"),
        (0.639, "small"),
        (0.64, "medium"),
        (0.709, "medium"),
        (0.71, "large"),
        (1.0, "large"),
    ]:
        assert a12_magnitude(a12) == label
    for a12, label in [(0.45, "negligible"), (0.40, "small"), (0.32, "medium"), (0.0, "large")]:
        assert a12_magnitude(a12) == label
    assert a12_magnitude(float("nan")) == "n/a"
    with pytest.raises(ValueError, match="lies in"):
        a12_magnitude(1.2)


def test_a12_of_empty_sample_is_nan():
    assert math.isnan(vargha_delaney_a12([], [1.0]))
    assert math.isnan(vargha_delaney_a12([np.nan], [1.0]))
    assert vargha_delaney_a12([2.0, np.nan], [1.0]) == 1.0


# -- pairwise ------------------------------------------------------------------


def separated() -> pd.DataFrame:
    low, mid, high = np.arange(10.0), np.arange(10.0) + 20, np.arange(10.0) + 40
    return tidy(
        {
            ("p", "low", "hypervolume"): low,
            ("p", "mid", "hypervolume"): mid,
            ("p", "high", "hypervolume"): high,
            ("p", "low", "spacing"): low,
            ("p", "mid", "spacing"): mid,
            ("p", "high", "spacing"): high,
        }
    )


def test_pairwise_marks_honour_the_direction():
    out = pairwise(separated()).set_index(["indicator", "algorithm", "versus"])
    assert len(out) == 6
    assert out.loc[("hypervolume", "low", "high"), "mark"] == MARK_WORSE
    assert out.loc[("hypervolume", "mid", "high"), "mark"] == MARK_WORSE
    assert out.loc[("spacing", "low", "high"), "mark"] == MARK_BETTER
    assert out.loc[("spacing", "low", "mid"), "a12"] == 0.0
    assert out.loc[("spacing", "low", "mid"), "magnitude"] == "large"
    assert (out["n_a"] == 10).all() and (out["n_b"] == 10).all()
    # The Holm family is the three pairs of one (problem, indicator).
    hv = out.loc["hypervolume"]
    np.testing.assert_allclose(hv["p_holm"], holm(hv["p"].to_numpy()))
    assert (out["p_holm"] >= out["p"]).all()


def test_pairwise_with_baseline_and_alpha():
    out = pairwise(separated(), baseline="mid")
    pairs = set(zip(out["algorithm"], out["versus"], strict=True))
    assert pairs == {("low", "mid"), ("high", "mid")}
    tiny = pairwise(separated(), alpha=1e-12)
    assert (tiny["mark"] == MARK_TIE).all()
    with pytest.raises(UnknownNameError, match="did you mean 'mid'"):
        pairwise(separated(), baseline="mdi")
    with pytest.raises(ValueError, match="alpha is 1.5"):
        pairwise(separated(), alpha=1.5)


def test_pairwise_empty_sample_gets_nan_and_a_tie_and_leaves_the_family():
    df = tidy(
        {
            ("p", "a", "spacing"): [1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            ("p", "b", "spacing"): [7.0, 8.0, 9.0, 10.0, 11.0, 12.0],
            ("p", "none", "spacing"): [np.nan, np.nan],
        }
    )
    out = pairwise(df).set_index(["algorithm", "versus"])
    for pair in [("a", "none"), ("b", "none")]:
        row = out.loc[pair]
        assert math.isnan(row["p"]) and math.isnan(row["p_holm"]) and math.isnan(row["U"])
        assert row["mark"] == MARK_TIE and row["magnitude"] == "n/a" and row["n_b"] == 0
    # With one valid pair in the family, Holm leaves its p-value as it is.
    assert out.loc[("a", "b"), "p_holm"] == out.loc[("a", "b"), "p"]
    assert out.loc[("a", "b"), "mark"] == MARK_BETTER


def test_pairwise_constant_samples_tie():
    df = tidy({("p", "a", "front_size"): [3.0] * 5, ("p", "b", "front_size"): [3.0] * 5})
    row = pairwise(df).iloc[0]
    assert row["p"] == 1.0 and row["a12"] == 0.5 and row["mark"] == MARK_TIE


def test_pairwise_needs_a_direction_for_unregistered_indicators():
    df = tidy({("p", "a", "wall_time"): [1.0, 2.0], ("p", "b", "wall_time"): [3.0, 4.0]})
    with pytest.raises(UnknownNameError, match="higher_is_better"):
        pairwise(df)
    out = pairwise(df, higher_is_better={"wall_time": False})
    assert out.iloc[0]["higher_is_better"] == False  # noqa: E712 (numpy bool)


# -- summary -------------------------------------------------------------------


def test_summary_statistics_and_nonempty_share():
    values = [1.0, 2.0, np.nan, 4.0, 10.0]
    df = tidy({("p", "a", "spacing"): values, ("p", "b", "spacing"): [np.nan, np.nan]})
    out = summary(df).set_index("algorithm")
    defined = np.array([1.0, 2.0, 4.0, 10.0])
    row = out.loc["a"]
    assert row["n_runs"] == 5 and row["count"] == 4
    assert row["mean"] == pytest.approx(defined.mean())
    assert row["std"] == pytest.approx(defined.std(ddof=1))
    assert row["median"] == pytest.approx(3.0)
    assert row["q1"] == pytest.approx(np.quantile(defined, 0.25))
    assert row["q3"] == pytest.approx(np.quantile(defined, 0.75))
    assert row["iqr"] == pytest.approx(row["q3"] - row["q1"])
    assert (row["min"], row["max"]) == (1.0, 10.0)
    assert row["nonempty_share"] == pytest.approx(0.8)
    assert out.loc["b", "count"] == 0 and out.loc["b", "nonempty_share"] == 0.0
    assert math.isnan(out.loc["b", "median"])


def test_feasible_share_counts_nonempty_fronts():
    df = tidy(
        {
            ("p", "a", "front_size"): [0.0, 3.0, 5.0, 0.0],
            ("p", "a", "hypervolume"): [0.0, 1.0, 2.0, 0.0],
            ("p", "b", "front_size"): [1.0, 1.0],
        }
    )
    out = feasible_share(df).set_index("algorithm")
    assert out.loc["a", "n_nonempty"] == 2 and out.loc["a", "feasible_share"] == 0.5
    assert out.loc["b", "feasible_share"] == 1.0
    with pytest.raises(UnknownNameError, match="front_size"):
        feasible_share(df[df["indicator"] == "hypervolume"])


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d.rename(columns={"value": "values"}), r"'value' \(did you mean 'values'\?\)"),
        (lambda d: d.drop(columns="run"), "missing column"),
        (lambda d: pd.concat([d, d.iloc[[1]]], ignore_index=True), r"row 4 repeats .*run=1"),
        (lambda d: d.assign(value=["x", 1.0, 2.0, 3.0]), "'value' must be numeric"),
        (lambda d: d.assign(value=[1.0, np.inf, 2.0, 3.0]), "value at row 1 is inf"),
    ],
    ids=["misspelt", "missing", "duplicate", "text", "infinite"],
)
def test_bad_frames_are_rejected(change, message):
    df = tidy({("p", "a", "spacing"): [1.0, 2.0], ("p", "b", "spacing"): [3.0, 4.0]})
    with pytest.raises(ValueError, match=message):
        summary(change(df))


def test_not_a_frame_is_rejected():
    with pytest.raises(TypeError, match="DataFrame"):
        summary({"problem": []})


# -- Friedman ------------------------------------------------------------------


def study(n_problems: int, algorithms: dict[str, float], indicator="hypervolume", runs=5):
    """Per-algorithm offsets plus a per-problem perturbation that is not rank-preserving."""
    data = {}
    for i in range(n_problems):
        for j, (name, offset) in enumerate(algorithms.items()):
            jitter = ((i * 7 + j * 3) % 5) * 0.3
            data[(f"p{i}", name, indicator)] = offset + jitter + np.arange(runs) * 0.01
    return tidy(data)


def test_friedman_agrees_with_scipy_and_ranks_best_first():
    df = study(4, {"a": 0.0, "b": 1.0, "c": 2.0})
    res = friedman(df, "hypervolume")
    assert res.applicable and res.reason == ""
    table = df.groupby(["problem", "algorithm"])["value"].median().unstack()
    expected = sps.friedmanchisquare(*(table[c] for c in res.algorithms))
    assert res.chi2 == pytest.approx(expected.statistic)
    assert res.p == pytest.approx(expected.pvalue)
    assert list(res.mean_ranks.index) == ["c", "b", "a"]  # higher hypervolume is better
    assert res.mean_ranks.iloc[0] >= 1.0 and res.mean_ranks.sum() == pytest.approx(6.0)
    nemenyi = scikit_posthocs.posthoc_nemenyi_friedman(table[list(res.algorithms)].to_numpy())
    np.testing.assert_allclose(res.posthoc.to_numpy(), nemenyi.to_numpy())
    assert list(res.posthoc.columns) == list(res.algorithms)
    assert np.allclose(np.diag(res.posthoc), 1.0)


def test_friedman_lower_is_better_and_mean_statistic():
    df = study(3, {"a": 0.0, "b": 1.0, "c": 2.0}, indicator="spacing")
    res = friedman(df, "spacing", statistic="mean")
    assert res.statistic == "mean"
    assert list(res.mean_ranks.index) == ["a", "b", "c"]


def test_friedman_not_applicable_cases_say_why():
    two = friedman(study(3, {"a": 0.0, "b": 1.0}), "hypervolume")
    assert not two.applicable and "3 algorithms" in two.reason and math.isnan(two.p)
    assert two.posthoc is None and len(two.mean_ranks) == 2
    one = friedman(study(1, {"a": 0.0, "b": 1.0, "c": 2.0}), "hypervolume")
    assert not one.applicable and "2 problems" in one.reason
    flat = tidy({(f"p{i}", a, "front_size"): [4.0, 4.0] for i in range(3) for a in "abc"})
    tie = friedman(flat, "front_size")
    assert not tie.applicable and "ties" in tie.reason
    assert (tie.mean_ranks == 2.0).all()


def test_friedman_drops_problems_with_an_undefined_cell():
    df = study(4, {"a": 0.0, "b": 1.0, "c": 2.0}, indicator="spacing")
    df.loc[(df["problem"] == "p2") & (df["algorithm"] == "b"), "value"] = np.nan
    res = friedman(df, "spacing")
    assert res.dropped_problems == ("p2",) and res.problems == ("p0", "p1", "p3")
    with pytest.raises(UnknownNameError, match="did you mean 'spacing'"):
        friedman(df, "spasing")
    with pytest.raises(UnknownNameError, match="statistic"):
        friedman(df, "spacing", statistic="mode")


# -- bootstrap -----------------------------------------------------------------


def test_bootstrap_median_ci_brackets_the_median_and_is_seeded():
    x = np.random.default_rng(3).normal(size=30)
    ci = bootstrap_median_ci(x, n_resamples=999)
    assert ci.low <= ci.median <= ci.high and ci.median == np.median(x)
    assert bootstrap_median_ci(x, n_resamples=999) == ci
    assert bootstrap_median_ci(x, n_resamples=999, seed=1) != ci
    wider = bootstrap_median_ci(x, confidence=0.99, n_resamples=999)
    assert wider.high - wider.low >= ci.high - ci.low


def test_bootstrap_median_ci_small_and_constant_samples():
    empty = bootstrap_median_ci([])
    assert all(math.isnan(v) for v in empty)
    one = bootstrap_median_ci([2.0, np.nan])
    assert one.median == 2.0 and math.isnan(one.low) and math.isnan(one.high)
    assert bootstrap_median_ci([5.0] * 7) == (5.0, 5.0, 5.0)
    tied = bootstrap_median_ci([0.0, 0.0, 0.0, 1.0, 1.0, 2.0], n_resamples=500)
    assert 0.0 <= tied.low <= tied.high <= 2.0
    with pytest.raises(ValueError, match="confidence is 95"):
        bootstrap_median_ci([1.0, 2.0], confidence=95)
    with pytest.raises(ValueError, match="n_resamples is 0"):
        bootstrap_median_ci([1.0, 2.0], n_resamples=0)


# -- best runs and coverage matrix --------------------------------------------


def test_best_runs_honour_the_direction():
    df = tidy(
        {
            ("p", "a", "hypervolume"): [1.0, 3.0, np.nan, 3.0],
            ("p", "b", "hypervolume"): [5.0, 2.0],
            ("p", "a", "spacing"): [1.0, 0.5, 2.0],
            ("q", "a", "hypervolume"): [9.0],
        }
    )
    assert best_runs(df, "p") == {"a": 1, "b": 0}
    assert best_runs(df, "p", "spacing") == {"a": 1}
    with pytest.raises(UnknownNameError, match="problem"):
        best_runs(df, "r")


@settings(max_examples=25)
@given(
    st.lists(objective_arrays(max_rows=6), min_size=1, max_size=4),
    st.lists(objective_arrays(max_rows=6), min_size=1, max_size=4),
)
def test_coverage_matrix_averages_coverage_over_defined_run_pairs(runs_a, runs_b):
    """The mean reading is the mean of C(A_i, B_j) over the pairs where B_j is not empty."""
    out = coverage_matrix({"a": runs_a, "b": runs_b}, best={"a": 0, "b": len(runs_b) - 1})
    out = out.set_index(["algorithm", "versus", "reading"])
    for first, second, A, B in [("a", "b", runs_a, runs_b), ("b", "a", runs_b, runs_a)]:
        values = [coverage(x, y) for x in A for y in B]
        defined = [v for v in values if not math.isnan(v)]
        row = out.loc[(first, second, "mean over run pairs")]
        assert row["n_pairs"] == len(defined)
        if defined:
            assert row["C"] == pytest.approx(np.mean(defined), abs=1e-12)
        else:
            assert math.isnan(row["C"])
    best_ab = coverage(runs_a[0], runs_b[-1])
    got = out.loc[("a", "b", "best runs"), "C"]
    assert (math.isnan(got) and math.isnan(best_ab)) or got == pytest.approx(best_ab)


def test_coverage_matrix_readings_and_errors():
    fronts = {
        "a": [np.array([[1.0, 1.0]]), np.empty((0, 2))],
        "b": [np.array([[2.0, 2.0], [0.0, 3.0]]), np.array([[0.5, 0.5]])],
        "c": [[]],
    }
    out = coverage_matrix(fronts, best={"a": 0, "b": 1, "c": 0})
    assert len(out) == 12 and set(out["reading"]) == {"mean over run pairs", "best runs"}
    row = out.set_index(["algorithm", "versus", "reading"])
    # a_0 covers half of b_0 and none of b_1; a_1 (empty) covers nothing.
    assert row.loc[("a", "b", "mean over run pairs"), "C"] == pytest.approx(0.125)
    assert row.loc[("a", "b", "best runs"), "C"] == 0.0
    assert math.isnan(row.loc[("a", "c", "mean over run pairs"), "C"])
    assert row.loc[("a", "c", "mean over run pairs"), "n_pairs"] == 0
    # b_1 covers a_0, b_0 does not; pairs with the empty a_1 are left out.
    assert row.loc[("b", "a", "mean over run pairs"), "C"] == 0.5
    assert row.loc[("b", "a", "mean over run pairs"), "n_pairs"] == 2
    assert row.loc[("c", "b", "best runs"), "C"] == 0.0
    assert "best runs" not in set(coverage_matrix(fronts)["reading"])
    with pytest.raises(ValueError, match=r"best\['b'\] is 2, but fronts\['b'\] has 2 runs"):
        coverage_matrix(fronts, best={"a": 0, "b": 2, "c": 0})
    with pytest.raises(ValueError, match=r"best: no run given for 'c'"):
        coverage_matrix(fronts, best={"a": 0, "b": 0})
    with pytest.raises(UnknownNameError, match="did you mean 'b'"):
        coverage_matrix(fronts, best={"a": 0, "bb": 0, "c": 0})
    with pytest.raises(ValueError, match=r"fronts\['a'\]\[1\]\[0, 0\] is nan"):
        coverage_matrix({"a": [[[1.0, 1.0]], [[np.nan, 1.0]]], "b": [[]]})
    with pytest.raises(ValueError, match=r"fronts\['a'\]: has no run"):
        coverage_matrix({"a": [], "b": [[]]})
    with pytest.raises(ValueError, match="at least two"):
        coverage_matrix({"a": [[]]})
    with pytest.raises(ValueError, match="different numbers of objectives"):
        coverage_matrix({"a": [np.ones((1, 2))], "b": [np.ones((1, 3))]})
