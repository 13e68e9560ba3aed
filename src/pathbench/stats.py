"""Statistics of a study over tidy DataFrames of indicator values.

The input of :func:`summary`, :func:`pairwise`, :func:`friedman` and
:func:`best_runs` is a tidy frame with one row per run and indicator and the
columns ``problem, algorithm, run, indicator, value``. A value may be NaN
where the indicator is undefined for that run (the spacing of a front with
fewer than two points, IGD+ of an empty front); NaNs are dropped sample by
sample, and :func:`summary` reports how many were left. The test statistics
come from scipy.stats and the post-hoc test from scikit-posthocs; only the
Holm step-down and the Vargha–Delaney effect size are written here.

Which direction is better comes from :data:`pathbench.indicators.INDICATORS`;
an indicator that is not registered there (a run time, say) is given with
``higher_is_better={"wall_time": False}``.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from itertools import combinations
from typing import Any, NamedTuple, cast

import numpy as np
import pandas as pd
import scikit_posthocs
from scipy import stats as sps

from . import indicators
from .errors import UnknownNameError, did_you_mean

__all__ = [
    "COLUMNS",
    "MARK_BETTER",
    "MARK_WORSE",
    "MARK_TIE",
    "summary",
    "feasible_share",
    "holm",
    "vargha_delaney_a12",
    "a12_magnitude",
    "pairwise",
    "FriedmanResult",
    "friedman",
    "MedianCI",
    "bootstrap_median_ci",
    "best_runs",
    "coverage_matrix",
]

COLUMNS = ("problem", "algorithm", "run", "indicator", "value")

#: Marks of :func:`pairwise`, from the point of view of ``algorithm`` against ``versus``.
MARK_BETTER, MARK_WORSE, MARK_TIE = "+", "\u2212", "\u2248"

_GROUP = ["problem", "algorithm", "indicator"]


# -- input ---------------------------------------------------------------------


def _check_tidy(df: pd.DataFrame, name: str = "df") -> pd.DataFrame:
    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"{name}: expected a pandas DataFrame, got {type(df).__name__}")
    missing = [c for c in COLUMNS if c not in df.columns]
    if missing:
        hints = []
        for c in missing:
            near = [str(x) for x in df.columns if x not in COLUMNS]
            hints.append(f"{c!r}" + did_you_mean(c, near, " (did you mean {!r}?)"))
        raise ValueError(
            f"{name}: missing column(s) {', '.join(hints)};"
            f" a tidy frame has columns {', '.join(COLUMNS)}"
        )
    try:
        value = pd.to_numeric(df["value"], errors="raise").astype(float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: column 'value' must be numeric ({exc})") from None
    infinite = np.isinf(value.to_numpy())
    if infinite.any():
        label = df.index[int(np.argmax(infinite))]
        raise ValueError(f"{name}: value at row {label!r} is {value[label]}; use NaN for undefined")
    key = ["problem", "algorithm", "run", "indicator"]
    repeated = df.duplicated(key, keep="first").to_numpy()
    if repeated.any():
        label = df.index[int(np.argmax(repeated))]
        row = ", ".join(f"{k}={_plain(df.at[label, k])!r}" for k in key)
        raise ValueError(f"{name}: row {label!r} repeats ({row})")
    out = df.loc[:, list(COLUMNS)].copy()
    out["value"] = value
    return out


def _plain(value):
    """A numpy scalar as the Python value it holds, for readable messages."""
    return value.item() if isinstance(value, np.generic) else value


def _direction(indicator: str, overrides: Mapping[str, bool] | None) -> bool:
    if overrides and indicator in overrides:
        return bool(overrides[indicator])
    try:
        return indicators.higher_is_better(indicator)
    except UnknownNameError as exc:
        raise UnknownNameError(
            "indicator",
            indicator,
            exc.known,
            where="higher_is_better (give it for indicators that are not registered)",
        ) from None


def _pick_indicator(df: pd.DataFrame, indicator: str) -> pd.DataFrame:
    present = pd.unique(df["indicator"]).tolist()
    if indicator not in present:
        raise UnknownNameError("indicator", indicator, [str(x) for x in present], where="df")
    return df[df["indicator"] == indicator]


# -- summaries -----------------------------------------------------------------


def summary(df: pd.DataFrame) -> pd.DataFrame:
    """One row per (problem, algorithm, indicator) with the usual descriptive statistics.

    Columns: ``n_runs`` (rows of the group), ``count`` (values that are not
    NaN), ``mean``, ``std`` (sample, ``ddof = 1``), ``median``, ``q1``,
    ``q3``, ``iqr``, ``min``, ``max`` (all over the defined values), and
    ``nonempty_share = count / n_runs``, the share of runs for which the
    indicator is defined. For the share of runs that found a non-empty
    front, see :func:`feasible_share`. Groups keep their order of appearance.
    """
    tidy = _check_tidy(df)
    grouped = tidy.groupby(_GROUP, sort=False)["value"]
    out = grouped.agg(["size", "count", "mean", "std", "median", "min", "max"])
    out = out.rename(columns={"size": "n_runs"})
    out["q1"] = grouped.quantile(0.25)
    out["q3"] = grouped.quantile(0.75)
    out["iqr"] = out["q3"] - out["q1"]
    out["nonempty_share"] = out["count"] / out["n_runs"]
    order = ["n_runs", "count", "mean", "std", "median", "q1", "q3", "iqr", "min", "max"]
    return out[[*order, "nonempty_share"]].reset_index()


def feasible_share(df: pd.DataFrame, indicator: str = "front_size") -> pd.DataFrame:
    """Share of runs per (problem, algorithm) whose final front is not empty.

    Read from the rows of ``indicator`` (the number of points of each run's
    front): columns ``problem, algorithm, n_runs, n_nonempty, feasible_share``.
    """
    rows = _pick_indicator(_check_tidy(df), indicator)
    nonempty = rows.assign(nonempty=rows["value"] > 0)
    grouped = nonempty.groupby(["problem", "algorithm"], sort=False)["nonempty"]
    out = grouped.agg(n_runs="size", n_nonempty="sum").reset_index()
    out["n_nonempty"] = out["n_nonempty"].astype(int)
    out["feasible_share"] = out["n_nonempty"] / out["n_runs"]
    return out


# -- pairwise comparisons ------------------------------------------------------


def holm(pvalues) -> np.ndarray:
    """Holm's step-down adjustment of a family of p-values.

    The i-th smallest of ``m`` p-values becomes ``max_{j <= i} (m - j + 1) p_(j)``,
    capped at 1, which keeps the family-wise error rate. NaN entries stay NaN
    and are not counted in ``m``.
    """
    p = np.asarray(pvalues, dtype=float)
    if p.ndim != 1:
        raise ValueError(f"pvalues: must be one-dimensional, got shape {p.shape}")
    outside = (p < 0) | (p > 1) | np.isinf(p)
    if outside.any():
        i = int(np.argmax(outside))
        raise ValueError(f"pvalues[{i}] is {p[i]}; a p-value lies in [0, 1]")
    out = np.full(p.shape, np.nan)
    valid = np.flatnonzero(~np.isnan(p))
    m = valid.size
    if m == 0:
        return out
    order = valid[np.argsort(p[valid], kind="stable")]
    stepped = np.maximum.accumulate((m - np.arange(m)) * p[order])
    out[order] = np.minimum(stepped, 1.0)
    return out


def _clean_sample(values, name: str) -> np.ndarray:
    x = np.asarray(values, dtype=float).reshape(-1)
    if np.isinf(x).any():
        i = int(np.argmax(np.isinf(x)))
        raise ValueError(f"{name}[{i}] is {x[i]}; values must be finite or NaN")
    return x[~np.isnan(x)]


def _u_of_first(x: np.ndarray, y: np.ndarray) -> float:
    """Mann–Whitney U of ``x``: pairs with x > y plus half the ties, through joint ranks."""
    ranks = sps.rankdata(np.concatenate([x, y]))
    n = x.size
    return float(ranks[:n].sum() - n * (n + 1) / 2)


def vargha_delaney_a12(x, y) -> float:
    """Vargha–Delaney A12 of ``x`` over ``y``: ``P(X > Y) + 0.5 P(X = Y)``.

    0.5 means no effect; NaNs are dropped; NaN when either sample is empty.
    """
    x, y = _clean_sample(x, "x"), _clean_sample(y, "y")
    if x.size == 0 or y.size == 0:
        return float("nan")
    return _u_of_first(x, y) / (x.size * y.size)


def a12_magnitude(a12: float) -> str:
    """Vargha and Delaney's label of an A12: negligible, small, medium or large.

    The thresholds 0.56, 0.64, 0.71 apply to ``max(A12, 1 - A12)``, so the
    label is symmetric around 0.5. NaN gives ``"n/a"``.
    """
    if np.isnan(a12):
        return "n/a"
    if not 0.0 <= a12 <= 1.0:
        raise ValueError(f"a12 is {a12}; an A12 lies in [0, 1]")
    return _magnitude_of(max(a12, 1.0 - a12))


def _magnitude_of(strength: float) -> str:
    if strength < 0.56:
        return "negligible"
    if strength < 0.64:
        return "small"
    if strength < 0.71:
        return "medium"
    return "large"


def pairwise(
    df: pd.DataFrame,
    *,
    alpha: float = 0.05,
    baseline: str | None = None,
    higher_is_better: Mapping[str, bool] | None = None,
) -> pd.DataFrame:
    """Mann–Whitney U, Holm correction, A12 and a mark for pairs of algorithms.

    For each (problem, indicator), every pair of algorithms in their order of
    appearance, or each algorithm against ``baseline`` when it is given, is
    compared with scipy's two-sided Mann–Whitney U test on the runs' values
    (NaNs dropped). The family for Holm's correction is the pairs of one
    (problem, indicator). ``a12`` is A12 of ``algorithm`` over ``versus``;
    ``mark`` is ``+`` when ``algorithm`` is significantly better (``p_holm <
    alpha``, in the indicator's direction), ``−`` when significantly worse,
    ``≈`` otherwise. A pair with an empty sample has NaN ``U``, ``p``,
    ``p_holm`` and ``a12``, magnitude ``"n/a"`` and mark ``≈``; it is left
    out of its family.
    """
    if not 0.0 < alpha < 1.0:
        raise ValueError(f"alpha is {alpha}; it must lie strictly between 0 and 1")
    tidy = _check_tidy(df)
    if baseline is not None and baseline not in set(tidy["algorithm"]):
        known = [str(a) for a in pd.unique(tidy["algorithm"])]
        raise UnknownNameError("algorithm", str(baseline), known, where="baseline")
    rows = []
    for (problem, indicator), group in tidy.groupby(["problem", "indicator"], sort=False):
        # Indicator names are strings; pandas types the keys of a group as Hashable.
        better_high = _direction(cast(str, indicator), higher_is_better)
        samples = {
            a: _clean_sample(g["value"].to_numpy(), f"{a}")
            for a, g in group.groupby("algorithm", sort=False)
        }
        if baseline is None:
            pairs = list(combinations(samples, 2))
        elif baseline in samples:
            pairs = [(a, baseline) for a in samples if a != baseline]
        else:
            raise ValueError(
                f"baseline {baseline!r} has no runs on problem {problem!r}"
                f" for indicator {indicator!r}"
            )
        for a, b in pairs:
            rows.append(_compare(problem, indicator, a, b, samples[a], samples[b], better_high))
    columns = [
        "problem",
        "indicator",
        "algorithm",
        "versus",
        "n_a",
        "n_b",
        "U",
        "p",
        "p_holm",
        "a12",
        "magnitude",
        "mark",
        "higher_is_better",
    ]
    if not rows:
        return pd.DataFrame(columns=columns)
    out = pd.DataFrame(rows)
    out["p_holm"] = out.groupby(["problem", "indicator"], sort=False)["p"].transform(
        lambda p: holm(p.to_numpy())
    )
    significant = (out["p_holm"] < alpha).to_numpy()
    a12 = out["a12"].to_numpy()
    a_better = np.where(out["higher_is_better"].to_numpy(), a12 > 0.5, a12 < 0.5)
    a_worse = np.where(out["higher_is_better"].to_numpy(), a12 < 0.5, a12 > 0.5)
    out["mark"] = np.select(
        [significant & a_better, significant & a_worse], [MARK_BETTER, MARK_WORSE], MARK_TIE
    )
    return out[columns]


def _compare(problem, indicator, a, b, x, y, better_high) -> dict:
    row = {
        "problem": problem,
        "indicator": indicator,
        "algorithm": a,
        "versus": b,
        "n_a": x.size,
        "n_b": y.size,
        "higher_is_better": better_high,
    }
    if x.size == 0 or y.size == 0:
        return row | {"U": np.nan, "p": np.nan, "a12": np.nan, "magnitude": "n/a"}
    test = sps.mannwhitneyu(x, y, alternative="two-sided")
    pairs = x.size * y.size
    u = float(test.statistic)  # scipy's U is that of the first sample
    return row | {
        "U": u,
        "p": float(test.pvalue),
        "a12": u / pairs,
        # max(U, n_a n_b - U) is exact in both orders, so the label is symmetric.
        "magnitude": _magnitude_of(max(u, pairs - u) / pairs),
    }


# -- across problems -----------------------------------------------------------


@dataclass(frozen=True)
class FriedmanResult:
    """Friedman's test of one indicator across problems, with Nemenyi's post-hoc.

    ``table`` holds the per-(problem, algorithm) statistic (rows: problems
    used as blocks); ``mean_ranks`` the mean rank of each algorithm, 1 the
    best, sorted best first; ``posthoc`` the matrix of Nemenyi p-values
    (None when the test does not apply). When ``applicable`` is False,
    ``reason`` says why and ``chi2`` and ``p`` are NaN.
    """

    indicator: str
    statistic: str
    applicable: bool
    reason: str
    chi2: float
    p: float
    algorithms: tuple[str, ...]
    problems: tuple[str, ...]
    mean_ranks: pd.Series
    table: pd.DataFrame
    posthoc: pd.DataFrame | None = None
    dropped_problems: tuple[str, ...] = field(default=())


def friedman(
    df: pd.DataFrame,
    indicator: str,
    *,
    statistic: str = "median",
    higher_is_better: Mapping[str, bool] | None = None,
) -> FriedmanResult:
    """Friedman's test of ``indicator`` with problems as blocks and algorithms as treatments.

    Each (problem, algorithm) cell is the median of its runs (``statistic =
    "mean"`` takes the mean); a problem on which some algorithm has no
    defined value is dropped (listed in ``dropped_problems``). The test
    (``scipy.stats.friedmanchisquare``) needs at least 3 algorithms and 2
    problems and some problem that does not tie all algorithms; otherwise the
    result says it is not applicable. The post-hoc is Nemenyi's test
    (``scikit_posthocs.posthoc_nemenyi_friedman``): it compares every pair
    through the same mean ranks, is corrected for all pairs by its
    studentised-range distribution, and is the test behind critical-difference
    diagrams. Mean ranks honour the indicator's direction.
    """
    if statistic not in ("median", "mean"):
        raise UnknownNameError("statistic", str(statistic), ["median", "mean"], where="friedman")
    tidy = _pick_indicator(_check_tidy(df), indicator)
    better_high = _direction(indicator, higher_is_better)
    cells = tidy.groupby(["problem", "algorithm"], sort=False)["value"].agg(statistic)
    table = cells.unstack("algorithm")
    incomplete = table.isna().any(axis=1)
    dropped = tuple(str(p) for p in table.index[incomplete])
    table = table[~incomplete]
    algorithms = tuple(str(a) for a in table.columns)
    problems = tuple(str(p) for p in table.index)
    ranks = (-table if better_high else table).rank(axis=1, method="average")
    mean_ranks = ranks.mean(axis=0).sort_values(kind="stable").rename("mean_rank")

    def result(applicable: bool, reason: str, chi2=np.nan, p=np.nan, posthoc=None):
        return FriedmanResult(
            indicator,
            statistic,
            applicable,
            reason,
            float(chi2),
            float(p),
            algorithms,
            problems,
            mean_ranks,
            table,
            posthoc,
            dropped,
        )

    if len(algorithms) < 3:
        return result(False, f"needs at least 3 algorithms, has {len(algorithms)}")
    if len(problems) < 2:
        return result(False, f"needs at least 2 problems with every algorithm, has {len(problems)}")
    values = table.to_numpy()
    if np.all(values == values[:, :1]):
        return result(False, "every problem ties all algorithms")
    test = sps.friedmanchisquare(*values.T)
    posthoc = scikit_posthocs.posthoc_nemenyi_friedman(values)
    posthoc.index, posthoc.columns = list(algorithms), list(algorithms)
    return result(True, "", test.statistic, test.pvalue, posthoc)


# -- confidence interval -------------------------------------------------------


class MedianCI(NamedTuple):
    median: float
    low: float
    high: float


_RNG_KEYWORD = "rng" if "rng" in inspect.signature(sps.bootstrap).parameters else "random_state"


def bootstrap_median_ci(
    values, confidence: float = 0.95, seed: int = 0, n_resamples: int = 9999
) -> MedianCI:
    """The median of ``values`` and a bootstrap confidence interval for it.

    ``scipy.stats.bootstrap`` with the percentile method (BCa's acceleration
    is unstable for the median of small samples with ties), resampling from
    ``numpy.random.default_rng(seed)``. NaNs are dropped. No value gives NaN
    throughout; one value gives its median with NaN bounds (one value says
    nothing about spread); a constant sample gives ``(v, v, v)``.
    """
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence is {confidence}; it must lie strictly between 0 and 1")
    if isinstance(n_resamples, bool) or not isinstance(n_resamples, (int, np.integer)):
        raise ValueError(f"n_resamples is {n_resamples!r}; it must be a positive integer")
    if n_resamples < 1:
        raise ValueError(f"n_resamples is {n_resamples}; it must be a positive integer")
    x = _clean_sample(values, "values")
    if x.size == 0:
        return MedianCI(np.nan, np.nan, np.nan)
    median = float(np.median(x))
    if x.size == 1:
        return MedianCI(median, np.nan, np.nan)
    if np.all(x == x[0]):
        return MedianCI(median, median, median)
    rng: dict[str, Any] = {_RNG_KEYWORD: np.random.default_rng(seed)}
    res = sps.bootstrap(
        (x,),
        np.median,
        confidence_level=confidence,
        n_resamples=int(n_resamples),
        method="percentile",
        vectorized=True,
        **rng,
    )
    ci = res.confidence_interval
    return MedianCI(median, float(ci.low), float(ci.high))


# -- best runs and coverage between algorithms --------------------------------


def best_runs(
    df: pd.DataFrame,
    problem: str,
    indicator: str = "hypervolume",
    *,
    higher_is_better: Mapping[str, bool] | None = None,
) -> dict[str, object]:
    """For one problem, the run of each algorithm with the best value of ``indicator``.

    Best honours the indicator's direction; NaN values are skipped; among
    equal values the first run in the frame wins. An algorithm whose values
    are all NaN is left out.
    """
    tidy = _pick_indicator(_check_tidy(df), indicator)
    rows = tidy[tidy["problem"] == problem]
    if rows.empty:
        known = [str(p) for p in pd.unique(tidy["problem"])]
        raise UnknownNameError("problem", str(problem), known, where="df")
    rows = rows.dropna(subset=["value"])
    if _direction(indicator, higher_is_better):
        picked = rows.loc[rows.groupby("algorithm", sort=False)["value"].idxmax()]
    else:
        picked = rows.loc[rows.groupby("algorithm", sort=False)["value"].idxmin()]
    return dict(zip(picked["algorithm"], picked["run"], strict=True))


def _runs_of(fronts: Mapping[str, Sequence], label) -> list[np.ndarray]:
    runs = fronts[label]
    if isinstance(runs, np.ndarray) or not isinstance(runs, Sequence):
        raise ValueError(
            f"fronts[{label!r}]: expected a list of (n, 2) arrays, one per run,"
            f" got {type(runs).__name__}"
        )
    if len(runs) == 0:
        raise ValueError(f"fronts[{label!r}]: has no run")
    return [indicators._as_front(F, f"fronts[{label!r}][{i}]") for i, F in enumerate(runs)]


def _coverage_of_runs(A_runs: list[np.ndarray], B_runs: list[np.ndarray]) -> np.ndarray:
    """``C[i, j] = C(A_i, B_j)``, NaN where ``B_j`` is empty."""
    sizes = np.array([B.shape[0] for B in B_runs])
    owner = np.repeat(np.arange(len(B_runs)), sizes)
    B_all = np.concatenate(B_runs, axis=0)
    C = np.empty((len(A_runs), len(B_runs)))
    with np.errstate(invalid="ignore", divide="ignore"):
        for i, A in enumerate(A_runs):  # one pass per run of A over all points of B
            covered = np.bincount(
                owner,
                weights=indicators._weakly_dominated_by(A, B_all),
                minlength=len(B_runs),
            )
            C[i] = np.where(sizes > 0, covered / sizes, np.nan)
    return C


def coverage_matrix(
    fronts: Mapping[str, Sequence], best: Mapping[str, int] | None = None
) -> pd.DataFrame:
    """C(A, B) between every ordered pair of algorithms, in the paper's two readings.

    ``fronts`` maps an algorithm label to its runs' fronts (a list of
    ``(n, k)`` arrays, possibly empty). The reading ``"mean over run pairs"``
    averages ``C(A_i, B_j)`` over every pair of runs, ignoring the pairs
    where ``B_j`` is empty (C undefined); ``n_pairs`` counts the pairs used,
    and C is NaN when none is left. When ``best`` maps each label to a
    position in its list (the run of largest hypervolume, say), the reading
    ``"best runs"`` gives ``C(A_best, B_best)``. Columns: ``algorithm``
    (A), ``versus`` (B), ``reading``, ``C``, ``n_pairs``.
    """
    if not isinstance(fronts, Mapping) or len(fronts) < 2:
        raise ValueError("fronts: expected a mapping of at least two algorithm labels to runs")
    runs = {label: _runs_of(fronts, label) for label in fronts}
    widths = {F.shape[1] for rs in runs.values() for F in rs if F.shape[0]}
    if len(widths) > 1:
        raise ValueError(
            f"fronts: the fronts have different numbers of objectives {sorted(widths)}"
        )
    width = widths.pop() if widths else 2
    runs = {
        label: [F if F.shape[0] else np.empty((0, width)) for F in rs] for label, rs in runs.items()
    }
    chosen = _check_best(best, runs) if best is not None else None
    rows = []
    for a, b in ((a, b) for a in runs for b in runs if a != b):
        C = _coverage_of_runs(runs[a], runs[b])
        defined = ~np.isnan(C)
        n_pairs = int(defined.sum())
        mean = float(C[defined].sum() / n_pairs) if n_pairs else float("nan")
        rows.append((a, b, "mean over run pairs", mean, n_pairs))
        if chosen is not None:
            c = C[chosen[a], chosen[b]]
            rows.append((a, b, "best runs", float(c), int(not np.isnan(c))))
    return pd.DataFrame(rows, columns=["algorithm", "versus", "reading", "C", "n_pairs"])


def _check_best(best: Mapping[str, int], runs: Mapping[str, list]) -> dict[str, int]:
    unknown = [label for label in best if label not in runs]
    if unknown:
        raise UnknownNameError("algorithm", str(unknown[0]), [str(r) for r in runs], where="best")
    missing = [label for label in runs if label not in best]
    if missing:
        raise ValueError(f"best: no run given for {', '.join(map(repr, missing))}")
    chosen = {}
    for label, index in best.items():
        if isinstance(index, bool) or not isinstance(index, (int, np.integer)):
            raise ValueError(f"best[{label!r}] is {index!r}; expected a run position (integer)")
        if not 0 <= index < len(runs[label]):
            raise ValueError(
                f"best[{label!r}] is {index}, but fronts[{label!r}] has {len(runs[label])} runs"
            )
        chosen[label] = int(index)
    return chosen
