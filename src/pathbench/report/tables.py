"""The report's tables, built from a Results-like object.

Every number comes from the store or from :mod:`pathbench.indicators` and
:mod:`pathbench.stats`; this module only selects, arranges and formats.
Each table is a :class:`~pathbench.report.formats.Table` with the numbers
(for CSV) and their text (for Markdown and LaTeX).
"""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
from scipy import stats as sps

from .. import indicators, stats
from ..warmstart import is_warm
from .data import (
    BOUND_LABEL,
    BOUND_RATIO,
    ScenarioData,
    Variants,
    error_summary,
    grid_text,
    hv_upper_of,
    problem_labels,
)
from .formats import DASH, Table, fmt

__all__ = [
    "coverage_table",
    "coverage_matrices",
    "hypervolume_table",
    "summary_table",
    "ranks_table",
    "failures_table",
    "baseline_tests",
    "ablation_table",
    "sensitivity_indicator",
    "sensitivity_means",
    "claims_table",
    "SUMMARY_INDICATORS",
    "REFERENCE_INDICATORS",
    "ABLATION_INDICATORS",
    "slug",
]

#: The indicators of the per-scenario summary, in order, with their display names.
SUMMARY_INDICATORS = {
    "hv": "hypervolume",
    "spacing": "spacing SP",
    "front_size": "front size",
    "n_evals": "evaluations",
    "wall_time": "run time (s)",
    "cpu_time": "CPU time (s)",
}

#: Indicators measured against a reference front, shown when the study has one.
REFERENCE_INDICATORS = {"hv_ratio": "HV ratio", "igd_plus": "IGD+"}

#: The indicators of the ablation view (those absent from a study are left out).
ABLATION_INDICATORS = {"hv": "HV", "hv_ratio": "HV ratio", "igd_plus": "IGD+"}


def present_indicators(tidy: pd.DataFrame, names) -> list[str]:
    """The indicators of ``names`` that have at least one defined value in ``tidy``."""
    defined = tidy.loc[tidy["value"].notna(), "indicator"]
    have = set(pd.unique(defined))
    return [name for name in names if name in have]


#: The run measures the summary shows after the indicators (CPU time where the store has it).
RUN_MEASURES = {"n_evals": "evaluations", "wall_time": "run time (s)", "cpu_time": "CPU time (s)"}
#: The run measures every store holds.
ALWAYS_MEASURED = ("n_evals", "wall_time")


def with_cpu_time(results, tidy: pd.DataFrame) -> pd.DataFrame:
    """``tidy`` with a ``cpu_time`` row per successful run, where the store records CPU time
    and ``tidy`` holds none, so that the summary shows it beside the wall time."""
    runs = results.runs
    if "cpu_time" not in runs.columns or (tidy["indicator"] == "cpu_time").any():
        return tidy
    ok = runs[(runs["status"] == "ok") & runs["cpu_time"].notna()]
    if ok.empty:
        return tidy
    rows = ok[["problem", "algorithm", "run"]].assign(
        indicator="cpu_time", value=ok["cpu_time"].astype(float)
    )
    return pd.concat([tidy, rows[tidy.columns]], ignore_index=True)


def registered(results) -> dict:
    """The indicators registered where ``results`` were made (name -> Indicator)."""
    return results.indicators()


def summary_indicators(tidy: pd.DataFrame, table=None) -> dict[str, str]:
    """The summary's indicators with their labels: the registered per-run ones in registry
    order (those against a reference front when present), then the unknown ones that
    ``tidy`` holds (by name), then the run measures."""
    table = indicators.INDICATORS if table is None else table
    have = set(present_indicators(tidy, pd.unique(tidy["indicator"])))
    out = {
        name: info.label
        for name, info in table.items()
        if info.compute is not None and (not info.needs_reference_front or name in have)
    }
    derived = {BOUND_RATIO: BOUND_LABEL}  # what the report derives, by its display name
    out |= {
        name: derived.get(name, name)
        for name in pd.unique(tidy["indicator"])
        if name not in out and name not in RUN_MEASURES and name in have
    }
    if BOUND_RATIO in out:  # beside the HV ratio to the reference (else the hypervolume)
        after = "hv_ratio" if "hv_ratio" in out else "hv"
        label = out.pop(BOUND_RATIO)
        items = list(out.items())
        at = next((i + 1 for i, (n, _) in enumerate(items) if n == after), len(items))
        out = dict(items[:at] + [(BOUND_RATIO, label)] + items[at:])
    present = set(pd.unique(tidy["indicator"]))
    return out | {
        name: label
        for name, label in RUN_MEASURES.items()
        if name in ALWAYS_MEASURED or name in present
    }


def directions(table=None) -> dict[str, bool]:
    """Whether larger is better, for the registered per-run indicators and the run measures."""
    table = indicators.INDICATORS if table is None else table
    return {
        name: bool(info.higher_is_better)
        for name, info in table.items()
        if info.higher_is_better is not None
    } | DIRECTIONS


READINGS = {"all_runs": "mean over all run pairs", "best_runs": "runs of largest HV"}


def warm_starts(data: ScenarioData) -> list[str]:
    """The algorithms of ``data`` that start warm (``init = "seeded"``): another track."""
    entries = {e.label: e for e in data.results.study.algorithms}
    return [a for a in data.algorithms if a in entries and is_warm(entries[a].params)]


def _warm_text(data: ScenarioData, baseline: str | None = None) -> tuple[list[str], str]:
    """Display names marking warm starts, and the sentence of the note that explains them."""
    warm = warm_starts(data)
    names = [f"{a} (warm start)" if a in warm else a for a in data.algorithms]
    if not warm:
        return names, ""
    note = (
        " Rows marked (warm start) began from the problem's seeded paths (init = seeded): "
        "a separate track from the cold starts' uniform initial population."
    )
    if baseline is not None and len(warm) < len(data.algorithms):
        note += (
            " A test between a warm and a cold start compares the tracks, not the algorithms alone."
        )
    return names, note


# -- Table I / III: set coverage and spacing ----------------------------------------

#: The columns of pathbench.stats.coverage_matrix's readings, named as the report names them.
_READING_OF_STATS = {"mean over run pairs": "all_runs", "best runs": "best_runs"}


def coverage_table(data: ScenarioData, tidy: pd.DataFrame) -> Table:
    """C between every ordered pair of algorithms and SP of each, in both readings."""
    present = [a for a in data.algorithms if data.n_ok(a) > 0]
    fronts = {a: data.fronts_by_run(a) for a in present}
    # Every algorithm in ``present`` has a successful run, so each has a best one.
    best: dict[str, int] = {}
    for a in present:
        run = data.best_run(a)
        assert run is not None, "present algorithms have a successful run"
        best[a] = run
    cells: dict[tuple[str, str], dict] = {}
    if len(present) >= 2:
        matrix = stats.coverage_matrix(
            {a: list(fronts[a].values()) for a in present},
            best={a: list(fronts[a]).index(best[a]) for a in present},
        )
        for row in matrix.itertuples(index=False):
            cell = cells.setdefault((row.algorithm, row.versus), {})
            cell[_READING_OF_STATS[row.reading]] = row.C
            if row.reading == "mean over run pairs":
                cell["n"] = row.n_pairs
    rows = []
    for a, b in itertools.permutations(data.algorithms, 2):
        cell = cells.get((a, b), {})
        rows.append(
            {
                "problem": data.label,
                "measure": "C",
                "a": a,
                "b": b,
                "all_runs": cell.get("all_runs", np.nan),
                "best_runs": cell.get("best_runs", np.nan),
                "n": cell.get("n", 0),
            }
        )
    sp = _summary_rows(tidy, data.label, "spacing")
    for a in data.algorithms:
        mean, count = (sp.loc[a, "mean"], sp.loc[a, "count"]) if a in sp.index else (np.nan, 0)
        best_sp = data.run_value(a, best[a], "spacing") if a in best else np.nan
        rows.append(
            {
                "problem": data.label,
                "measure": "SP",
                "a": a,
                "b": "",
                "all_runs": float(mean),
                "best_runs": best_sp,
                "n": int(count),
            }
        )
    frame = pd.DataFrame(
        rows, columns=["problem", "measure", "a", "b", "all_runs", "best_runs", "n"]
    )
    display = pd.DataFrame(
        {
            "measure": [
                f"C({r.a}, {r.b})" if r.measure == "C" else f"SP({r.a})" for r in frame.itertuples()
            ],
            READINGS["all_runs"]: [fmt(v) for v in frame["all_runs"]],
            READINGS["best_runs"]: [fmt(v) for v in frame["best_runs"]],
            "pairs / runs": [str(n) for n in frame["n"]],
        }
    )
    return Table(
        name=f"{_slug(data.label)}-coverage-spacing",
        title=f"{data.label}: set coverage C(A, B) and spacing SP",
        data=frame,
        display=display,
        note="C(A, B) is the share of B's points weakly dominated by A's; SP is Schott's "
        "spacing (smaller is more even). The first reading averages over every pair of runs "
        "(SP: over runs) where the value is defined; the second takes each algorithm's run "
        "of largest hypervolume. — marks a value that is undefined (an empty front).",
    )


def coverage_matrices(table: Table, algorithms: list[str]) -> dict[str, pd.DataFrame]:
    """The C values of a coverage table as square matrices (row covers column), per reading."""
    c = table.data[table.data["measure"] == "C"]
    out = {}
    for column, title in READINGS.items():
        matrix = pd.DataFrame(np.nan, index=algorithms, columns=algorithms, dtype=float)
        for row in c.itertuples():
            matrix.loc[row.a, row.b] = getattr(row, column)
        matrix.index.name, matrix.columns.name = "A", "B"
        out[title] = matrix
    return out


def _summary_rows(tidy: pd.DataFrame, problem: str, indicator: str) -> pd.DataFrame:
    """pathbench.stats.summary of one problem and indicator, indexed by algorithm."""
    rows = tidy[(tidy["problem"] == problem) & (tidy["indicator"] == indicator)]
    if rows.empty:
        return pd.DataFrame(columns=["mean"]).rename_axis("algorithm")
    return stats.summary(rows).set_index("algorithm")


# -- Table II / IV: hypervolume and run time -----------------------------------------


def hypervolume_table(data: ScenarioData, tidy: pd.DataFrame) -> Table:
    """Hypervolume maximum, minimum and mean over the successful runs, and the mean run time."""
    hv = _summary_rows(tidy, data.label, "hv")
    time = _summary_rows(tidy, data.label, "wall_time")
    ok = data.ok_runs
    cpu = (
        ok.groupby("algorithm")["cpu_time"].mean()
        if "cpu_time" in ok.columns
        else pd.Series(dtype=float)
    )
    rows = []
    for a in data.algorithms:
        has = a in hv.index
        rows.append(
            {
                "problem": data.label,
                "algorithm": a,
                "runs": int((data.runs["algorithm"] == a).sum()),
                "ok": data.n_ok(a),
                "timeouts": data.n_timeouts(a),
                "deterministic": a in data.deterministic,
                "hv_max": float(hv.loc[a, "max"]) if has else np.nan,
                "hv_min": float(hv.loc[a, "min"]) if has else np.nan,
                "hv_mean": float(hv.loc[a, "mean"]) if has else np.nan,
                "time_mean": float(time.loc[a, "mean"]) if a in time.index else np.nan,
                "cpu_mean": float(cpu.get(a, np.nan)),
            }
        )
    frame = pd.DataFrame(rows)
    names, warm_note = _warm_text(data)
    display = pd.DataFrame(
        {
            "algorithm": names,
            "runs (ok / all)": [data.runs_text(a) for a in frame["algorithm"]],
            "timeouts": [str(n) for n in frame["timeouts"]],
            "HV max": [fmt(v) for v in frame["hv_max"]],
            "HV min": [fmt(v) for v in frame["hv_min"]],
            "HV mean": [fmt(v) for v in frame["hv_mean"]],
            "time per run (s)": [fmt(v, 3) for v in frame["time_mean"]],
            "CPU per run (s)": [fmt(v, 3) for v in frame["cpu_mean"]],
        }
    )
    return Table(
        name=f"{_slug(data.label)}-hypervolume",
        title=f"{data.label}: hypervolume (ref = {data.ref_text}) and run time",
        data=frame,
        display=display,
        note="Over the successful runs; an empty front has hypervolume 0. Time per run: wall "
        "seconds; CPU per run: CPU seconds of the run (— for a store written before CPU time "
        "was recorded). " + TIMEOUT_NOTE + warm_note,
    )


# -- summary against the baseline ----------------------------------------------------

#: How every summary table treats the runs censored by a timeout.
TIMEOUT_NOTE = (
    "Timeouts: runs stopped at the study's timeout, counted apart and in no mean, median "
    "or test (they are censored, not scored)."
)


def single_runs(data: ScenarioData) -> set[str]:
    """The deterministic algorithms with at most one successful run on ``data``'s problem:
    a rank test of one value against another algorithm's runs says nothing, so none is made."""
    return {a for a in data.deterministic if data.n_ok(a) <= 1}


#: Directions of the recorded quantities that are not registered indicators.
DIRECTIONS = {"n_evals": False, "wall_time": False, "cpu_time": False, BOUND_RATIO: True}


def _higher(indicator: str) -> bool:
    """Whether a larger value of ``indicator`` is better."""
    if indicator in DIRECTIONS:
        return DIRECTIONS[indicator]
    return indicators.higher_is_better(indicator)


def baseline_tests(
    data: ScenarioData, tidy: pd.DataFrame, *, baseline: str, alpha: float
) -> tuple[pd.DataFrame, list[str]]:
    """pathbench.stats.pairwise of every algorithm against ``baseline`` on one problem,
    indexed by (indicator, algorithm); and notes on tests that could not be made.

    The family of Holm's correction is the comparisons of one indicator.
    Shared by the summary and the ablation view, so both show the same numbers.
    """
    own = tidy[tidy["problem"] == data.label]
    known = directions(registered(data.results))
    own = own[own["indicator"].isin(list(known))]
    notes = []
    tests = pd.DataFrame(columns=["indicator", "algorithm"])
    single = single_runs(data)
    own = own[~own["algorithm"].isin(single - {baseline})]
    if data.n_ok(baseline) == 0:
        notes.append(f"{data.label}: no test against {baseline}, which has no successful run here.")
    elif baseline in single:
        notes.append(
            f"{data.label}: no test against {baseline}, which is deterministic (one run): "
            "a rank test of one value says nothing; compare the medians."
        )
    elif own["algorithm"].nunique() >= 2:
        tests = stats.pairwise(own, alpha=alpha, baseline=baseline, higher_is_better=known)
    return tests.set_index(["indicator", "algorithm"]), notes


def _described(data: ScenarioData, tidy: pd.DataFrame) -> pd.DataFrame:
    own = tidy[tidy["problem"] == data.label]
    described = stats.summary(own) if len(own) else pd.DataFrame(columns=["algorithm", "indicator"])
    return described.set_index(["indicator", "algorithm"])


def summary_table(
    data: ScenarioData,
    tidy: pd.DataFrame,
    *,
    baseline: str,
    alpha: float,
    tests: pd.DataFrame | None = None,
) -> tuple[Table, list[str]]:
    """Per indicator and algorithm: median (IQR), mean ± std, feasible share, evaluations,
    and the test against the baseline (mark, Holm-corrected p, A12).

    ``tests`` is :func:`baseline_tests`'s frame when already computed.
    """
    own = tidy[tidy["problem"] == data.label]
    notes: list[str] = []
    if tests is None:
        tests, notes = baseline_tests(data, tidy, baseline=baseline, alpha=alpha)
    described = _described(data, tidy)
    share = stats.feasible_share(own).set_index("algorithm") if len(own) else pd.DataFrame()
    evals = _summary_rows(tidy, data.label, "n_evals")
    shown = summary_indicators(tidy, registered(data.results))
    rows = []
    for indicator in shown:
        for a in data.algorithms:
            d = described.loc[(indicator, a)] if (indicator, a) in described.index else None
            t = tests.loc[(indicator, a)] if (indicator, a) in tests.index else None
            rows.append(
                {
                    "problem": data.label,
                    "indicator": indicator,
                    "algorithm": a,
                    "runs_ok": data.n_ok(a),
                    "timeouts": data.n_timeouts(a),
                    "count": int(d["count"]) if d is not None else 0,
                    "median": d["median"] if d is not None else np.nan,
                    "q1": d["q1"] if d is not None else np.nan,
                    "q3": d["q3"] if d is not None else np.nan,
                    "mean": d["mean"] if d is not None else np.nan,
                    "std": d["std"] if d is not None else np.nan,
                    "feasible_share": share.loc[a, "feasible_share"]
                    if a in share.index
                    else np.nan,
                    "evaluations": evals.loc[a, "mean"] if a in evals.index else np.nan,
                    "mark": t["mark"] if t is not None else "",
                    "p_holm": t["p_holm"] if t is not None else np.nan,
                    "a12": t["a12"] if t is not None else np.nan,
                }
            )
    frame = pd.DataFrame(rows)
    single = single_runs(data)
    names, warm_note = _warm_text(data, baseline)
    marked = dict(zip(data.algorithms, names, strict=True))
    display = pd.DataFrame(
        {
            "indicator": [shown[i] for i in frame["indicator"]],
            "algorithm": [marked[a] for a in frame["algorithm"]],
            "runs (ok / all)": [data.runs_text(a) for a in frame["algorithm"]],
            "timeouts": [str(n) for n in frame["timeouts"]],
            "median (IQR)": [
                f"{fmt(r.median)} ({fmt(r.q3 - r.q1)})" if r.count else DASH
                for r in frame.itertuples()
            ],
            "mean ± std": [
                f"{fmt(r.mean)} ± {fmt(r.std)}" if r.count else DASH for r in frame.itertuples()
            ],
            "feasible runs": [
                f"{fmt(100 * v, 3)} %" if not np.isnan(v) else DASH for v in frame["feasible_share"]
            ],
            "evaluations": [fmt(v, 5) for v in frame["evaluations"]],
            f"vs {baseline}": [
                m or _untested(a, baseline, single)
                for m, a in zip(frame["mark"], frame["algorithm"], strict=True)
            ],
            "p (Holm)": [fmt(v, 3) for v in frame["p_holm"]],
            "A12": [fmt(v, 3) for v in frame["a12"]],
        }
    )
    table_ = registered(data.results)
    smaller = [
        table_[i].label.replace(" SP", "")
        for i in shown
        if i in table_ and table_[i].higher_is_better is False
    ]
    smaller += ["evaluations", "run time", *(["CPU time"] if "cpu_time" in shown else [])]
    reference = (
        " HV ratio and IGD+ are measured against the study's reference front."
        if "hv_ratio" in shown or "igd_plus" in shown
        else ""
    )
    if data.hv_upper is not None:
        reference += (
            f" {BOUND_LABEL}: the run's hypervolume over hv_upper = {fmt(data.hv_upper, 10)}, "
            "a proven upper bound of the hypervolume any feasible point set reaches at this "
            "problem's reference point (no run can pass 1)."
        )
    elif any(hv_upper_of(data.results, p) is not None for p in problem_labels(data.results)):
        reference += (
            f" {BOUND_LABEL}: no bound (this problem's reference provider states no "
            "upper bound of the hypervolume)."
        )
    table = Table(
        name=f"{_slug(data.label)}-summary",
        title=f"{data.label}: indicators per algorithm, tested against {baseline}",
        data=frame,
        display=display,
        note=f"Over the successful runs. + / − / ≈: the algorithm is significantly better / "
        f"worse than {baseline} / neither (two-sided Mann–Whitney U, Holm-corrected over the "
        f"comparisons of one indicator, level {alpha:g}); A12 is the Vargha–Delaney "
        f"probability that the algorithm's value exceeds {baseline}'s. Feasible runs: share "
        "of runs with a non-empty front (a feasible path). Evaluations: mean per run. "
        f"Smaller is better for {', '.join(smaller[:-1])} and {smaller[-1]}.{reference} "
        f"{TIMEOUT_NOTE}"
        + (
            " A deterministic algorithm has one run per problem: its median is its value, and "
            "it is not tested (one run)."
            if single
            else ""
        )
        + warm_note,
    )
    return table, notes


def _untested(algorithm: str, baseline: str, single: set[str]) -> str:
    if algorithm == baseline:
        return "(baseline)"
    return "not tested (1 run)" if algorithm in single else DASH


# -- ablation: each variant against the baseline ---------------------------------------


def _entry_difference(entry, base) -> str:
    """How an algorithm entry differs from the baseline's: plugin, parameters, budget."""
    if entry is None or base is None:
        return DASH
    parts = []
    if entry.name != base.name:
        parts.append(f"plugin {entry.name}")
    mine, theirs = dict(entry.params or {}), dict(base.params or {})
    for key in dict.fromkeys([*theirs, *mine]):
        if key not in mine:
            parts.append(f"{key} default")
        elif key not in theirs or mine[key] != theirs[key]:
            parts.append(f"{key}={mine[key]}")
    if entry.budget != base.budget:
        parts.append(f"budget {entry.budget if entry.budget is not None else 'default'}")
    return ", ".join(parts) or "same settings"


def ablation_table(
    data: ScenarioData, tidy: pd.DataFrame, tests: pd.DataFrame, *, baseline: str, alpha: float
) -> Table | None:
    """Each variant against the baseline, one row per variant, a column group per
    indicator: the variant's median, the mark, the Holm-corrected p and A12 with its
    magnitude. None when no indicator of :data:`ABLATION_INDICATORS` has values.

    The numbers are those of :func:`baseline_tests` (the summary's tests), arranged
    so that a variant reads along one row.
    """
    shown = present_indicators(tidy[tidy["problem"] == data.label], ABLATION_INDICATORS)
    if not shown:
        return None
    described = _described(data, tidy)
    entries = {e.label: e for e in data.results.study.algorithms}
    rows = []
    for a in data.algorithms:
        row = {
            "problem": data.label,
            "algorithm": a,
            "versus": baseline,
            "is_baseline": a == baseline,
            "timeouts": data.n_timeouts(a),
            "differs": "(baseline)"
            if a == baseline
            else _entry_difference(entries.get(a), entries.get(baseline)),
        }
        for ind in shown:
            d = described.loc[(ind, a)] if (ind, a) in described.index else None
            t = tests.loc[(ind, a)] if (ind, a) in tests.index else None
            row |= {
                f"{ind}_n": int(d["count"]) if d is not None else 0,
                f"{ind}_median": float(d["median"]) if d is not None else np.nan,
                f"{ind}_mark": t["mark"] if t is not None else "",
                f"{ind}_p_holm": float(t["p_holm"]) if t is not None else np.nan,
                f"{ind}_a12": float(t["a12"]) if t is not None else np.nan,
                f"{ind}_magnitude": t["magnitude"] if t is not None else "",
            }
        rows.append(row)
    frame = pd.DataFrame(rows)
    display = pd.DataFrame(
        {
            "algorithm": frame["algorithm"],
            "differs from baseline": frame["differs"],
            "runs (ok / all)": [data.runs_text(a) for a in frame["algorithm"]],
            "timeouts": [str(n) for n in frame["timeouts"]],
        }
    )
    groups = [("", 4)]
    for ind in shown:
        name = ABLATION_INDICATORS[ind]
        display[f"{name}: median"] = [fmt(v) for v in frame[f"{ind}_median"]]
        display[f"{name}: vs baseline"] = [
            m or ("(baseline)" if b else DASH)
            for m, b in zip(frame[f"{ind}_mark"], frame["is_baseline"], strict=True)
        ]
        display[f"{name}: p (Holm)"] = [fmt(v, 3) for v in frame[f"{ind}_p_holm"]]
        display[f"{name}: A12"] = [
            f"{fmt(v, 3)} ({m})" if not np.isnan(v) else DASH
            for v, m in zip(frame[f"{ind}_a12"], frame[f"{ind}_magnitude"], strict=True)
        ]
        groups.append((name, 4))
    directions = ", ".join(
        f"{ABLATION_INDICATORS[i]} {'larger' if _higher(i) else 'smaller'}" for i in shown
    )
    return Table(
        name=f"{_slug(data.label)}-ablation",
        title=f"{data.label}: each variant against {baseline}",
        data=frame,
        display=display,
        groups=groups,
        note=f"One row per algorithm; the numbers are those of the summary table. + / − / ≈: "
        f"significantly better / worse than {baseline} / neither (two-sided Mann–Whitney U, "
        f"Holm over the variants of one indicator, level {alpha:g}); A12 is the probability "
        f"that the variant's value exceeds {baseline}'s, its magnitude after Vargha and "
        f"Delaney. Better is {directions}. {TIMEOUT_NOTE}",
    )


# -- sensitivity: parameter grids --------------------------------------------------

# The claims of the sensitivity view come from the study file's ``claims``: (subject
# group, rival group), each read as "subject beats rival". A subject's grid variant is
# compared with the rival's variant of the same shared parameter values, or with the
# rival's only entry.

SENSITIVITY_NAMES = {"hv_ratio": "HV ratio", "hv": "hypervolume"}


def sensitivity_indicator(tidy: pd.DataFrame) -> str:
    """The indicator of the sensitivity view: the HV ratio to the reference front when the
    study has one, otherwise the raw hypervolume."""
    return "hv_ratio" if present_indicators(tidy, ["hv_ratio"]) else "hv"


def sensitivity_means(
    results,
    tidy: pd.DataFrame,
    group: str,
    indicator: str,
    problems: Variants,
    algorithms: Variants,
) -> tuple[Table, pd.DataFrame]:
    """Mean of ``indicator`` over the successful runs of every (problem variant of
    ``group``, algorithm) cell; the table and the matrix (problems × algorithms)."""
    values = tidy[tidy["indicator"] == indicator]
    cells = values.groupby(["problem", "algorithm"])["value"].agg(["count", "mean"])
    runs = results.runs
    timeouts = runs[runs["status"] == "timeout"].groupby(["problem", "algorithm"]).size()
    rows = []
    for p in problems.members(group):
        for a in algorithms.labels:
            has = (p, a) in cells.index
            rows.append(
                {
                    "problem": p,
                    "problem_group": group,
                    "problem_grid": grid_text(problems.grid[p]),
                    "algorithm": a,
                    "algorithm_group": algorithms.group[a],
                    "algorithm_grid": grid_text(algorithms.grid[a]),
                    "n": int(cells.loc[(p, a), "count"]) if has else 0,
                    "timeouts": int(timeouts.get((p, a), 0)),
                    "mean": float(cells.loc[(p, a), "mean"]) if has else np.nan,
                }
            )
    frame = pd.DataFrame(rows)
    matrix = frame.pivot(index="problem", columns="algorithm", values="mean")
    matrix = matrix.loc[problems.members(group), list(algorithms.labels)]
    shown = frame.assign(
        text=[
            fmt(m) + (f" ({k} timed out)" if k else "")
            for m, k in zip(frame["mean"], frame["timeouts"], strict=True)
        ]
    ).pivot(index="problem", columns="algorithm", values="text")
    shown = shown.loc[problems.members(group), list(algorithms.labels)]
    display = shown.rename_axis(None, axis=1).reset_index()
    name = SENSITIVITY_NAMES[indicator]
    table = Table(
        name=f"{_slug(group)}-sensitivity-{indicator}",
        title=f"{group}: mean {name} per problem variant (rows) and algorithm (columns)",
        data=frame,
        display=display,
        note="Mean over the successful runs of each cell; (k timed out): runs of the cell "
        "stopped at the study's timeout, in no mean (censored, not scored). "
        + (
            "HV ratio: hypervolume of the run's front over that of the reference front."
            if indicator == "hv_ratio"
            else "No HV ratio to a reference front is defined in this study, so the raw "
            "hypervolume is shown; it is not comparable across problem variants."
        ),
    )
    return table, matrix


def _match_rival(subject: str, rivals: list[str], algorithms: Variants) -> list[str]:
    """The rival variants sharing the subject's values of the parameters both vary."""
    if len(rivals) == 1:
        return rivals
    mine = algorithms.grid[subject]
    return [
        r for r in rivals if all(k in mine and mine[k] == v for k, v in algorithms.grid[r].items())
    ]


def claims_table(
    tidy: pd.DataFrame,
    group: str,
    indicator: str,
    problems: Variants,
    algorithms: Variants,
    *,
    alpha: float,
    claims=(),
) -> tuple[Table | None, list[str]]:
    """For each cell (problem variant of ``group`` × variant of the subject), whether
    each claim "subject beats rival" holds: two-sided Mann–Whitney U on ``indicator``,
    Holm over every comparison of the table, significant at ``alpha`` with A12 > 0.5
    in the subject's favour (in the indicator's direction)."""
    notes = []
    usable = []
    for subject, rival in claims:
        missing = [g for g in (subject, rival) if g not in algorithms.groups]
        if missing:
            notes.append(
                f'{group}: claim "{subject} beats {rival}" not tested: the study '
                f"has no algorithm group {' or '.join(map(repr, missing))}."
            )
        else:
            usable.append((subject, rival))
    if not usable:
        return None, notes
    higher = _higher(indicator)
    values = tidy[tidy["indicator"] == indicator]
    samples = {
        k: g["value"].to_numpy(dtype=float) for k, g in values.groupby(["problem", "algorithm"])
    }
    subjects = list(dict.fromkeys(s for s, _ in usable))
    rows: list[dict[str, object]] = []
    tests: list[tuple[int, str]] = []
    for p in problems.members(group):
        for subject in subjects:
            for s in algorithms.members(subject):
                row: dict[str, object] = {
                    "problem": p,
                    "problem_grid": grid_text(problems.grid[p]),
                    "algorithm": s,
                    "algorithm_grid": grid_text(algorithms.grid[s]),
                }
                for subj, rival in usable:
                    if subj != subject:
                        continue
                    key = f"{subject}_vs_{rival}"
                    matched = _match_rival(s, algorithms.members(rival), algorithms)
                    if len(matched) != 1:
                        notes.append(
                            f"{group}: {s} against {rival}: "
                            + (
                                "no variant of " + rival + " shares its settings"
                                if not matched
                                else f"ambiguous ({', '.join(matched)} all match)"
                            )
                            + "."
                        )
                        row |= {f"{key}_rival": "", f"{key}_p": np.nan, f"{key}_a12": np.nan}
                        continue
                    r = matched[0]
                    x = samples.get((p, s), np.empty(0))
                    y = samples.get((p, r), np.empty(0))
                    x, y = x[~np.isnan(x)], y[~np.isnan(y)]
                    pvalue = (
                        float(sps.mannwhitneyu(x, y, alternative="two-sided").pvalue)
                        if x.size and y.size
                        else np.nan
                    )
                    row |= {
                        f"{key}_rival": r,
                        f"{key}_n_a": x.size,
                        f"{key}_n_b": y.size,
                        f"{key}_p": pvalue,
                        f"{key}_a12": stats.vargha_delaney_a12(x, y),
                    }
                    tests.append((len(rows), key))
                rows.append(row)
    frame = pd.DataFrame(rows)
    pvalues = [frame.at[i, f"{key}_p"] for i, key in tests]
    adjusted: list[float] = list(stats.holm(pvalues)) if tests else []
    for subj, rival in usable:
        key = f"{subj}_vs_{rival}"
        frame[f"{key}_p_holm"] = np.nan
    for (i, key), p_holm in zip(tests, adjusted, strict=True):
        frame.at[i, f"{key}_p_holm"] = p_holm
    display = pd.DataFrame(
        {"problem": frame["problem"], "setting": [g or DASH for g in frame["algorithm_grid"]]}
    )
    groups = [("", 2)]
    for subj, rival in usable:
        key = f"{subj}_vs_{rival}"
        a12 = frame[f"{key}_a12"].to_numpy(dtype=float)
        favour = a12 > 0.5 if higher else a12 < 0.5
        frame[f"{key}_holds"] = (frame[f"{key}_p_holm"] < alpha).to_numpy() & favour
        title = f"{subj} beats {rival}"
        display[f"{title}: holds"] = [
            DASH if np.isnan(p) else ("yes" if h else "no")
            for p, h in zip(frame[f"{key}_p_holm"], frame[f"{key}_holds"], strict=True)
        ]
        display[f"{title}: p (Holm), A12"] = [
            DASH if np.isnan(p) else f"{fmt(p, 3)}, {fmt(a, 3)}"
            for p, a in zip(frame[f"{key}_p_holm"], frame[f"{key}_a12"], strict=True)
        ]
        groups.append((title, 2))
    name = SENSITIVITY_NAMES[indicator]
    table = Table(
        name=f"{_slug(group)}-claims",
        title=f"{group}: do the claims hold at each setting? ({name})",
        data=frame,
        display=display,
        groups=groups,
        note=f"A claim holds in a cell when the two-sided Mann–Whitney U test on the runs' "
        f"{name} is significant after Holm's correction over all {len(tests)} comparisons "
        f"of this table (level {alpha:g}) and A12 (the probability that the first "
        f"algorithm's value exceeds the second's) is {'above' if higher else 'below'} 0.5. "
        "A variant is compared with the rival's variant of the same shared settings, or "
        "with the rival's only entry (the CSV names it).",
    )
    return table, notes


# -- across scenarios ------------------------------------------------------------------

RANKED_INDICATORS = {"hv": "hypervolume", "spacing": "spacing SP"}


def ranks_table(results, tidy: pd.DataFrame) -> tuple[list[Table], list[str]]:
    """Mean ranks over the problems per indicator, Friedman's test of each, and the
    Nemenyi post-hoc p-values where the test applies."""
    notes: list[str] = []
    columns: dict[str, pd.Series] = {}
    posthocs: list[Table] = []
    registry_table = registered(results)
    ranked = {
        **RANKED_INDICATORS,
        **{i: REFERENCE_INDICATORS[i] for i in present_indicators(tidy, REFERENCE_INDICATORS)},
    }
    # plugins' per-run indicators
    ranked |= {
        name: info.label
        for name, info in registry_table.items()
        if name not in ranked
        and name not in indicators.INDICATORS
        and info.compute is not None
        and info.higher_is_better is not None
        and (tidy["indicator"] == name).any()
    }
    for indicator, title in ranked.items():
        if not (tidy["indicator"] == indicator).any():
            notes.append(f"Friedman test on {title}: not applicable (no values)")
            continue
        result = stats.friedman(tidy, indicator, higher_is_better=directions(registry_table))
        columns[indicator] = result.mean_ranks
        if result.applicable:
            notes.append(
                f"Friedman test on {title} (problems as blocks, median of the runs per "
                f"cell): χ² = {fmt(result.chi2)}, p = {fmt(result.p, 3)} over "
                f"{len(result.problems)} problems and {len(result.algorithms)} "
                "algorithms."
            )
        else:
            notes.append(f"Friedman test on {title}: not applicable ({result.reason}).")
        if result.dropped_problems:
            notes.append(
                f"Left out of the ranks of {title}: "
                f"{', '.join(result.dropped_problems)} (an algorithm has no value)."
            )
        if result.posthoc is not None:
            matrix = result.posthoc.astype(float)
            frame = matrix.rename_axis("algorithm").reset_index()
            display = frame.assign(**{c: [fmt(v, 3) for v in frame[c]] for c in matrix.columns})
            posthocs.append(
                Table(
                    name=f"nemenyi-{indicator}",
                    title=f"Nemenyi post-hoc p-values after Friedman's test on {title}",
                    data=frame,
                    display=display,
                )
            )
    if not columns:
        return posthocs, notes
    labels = [a for a in _labels(results) if any(a in c.index for c in columns.values())]
    frame = pd.DataFrame({"algorithm": labels})
    for indicator, ranks in columns.items():
        frame[f"mean_rank_{indicator}"] = [ranks.get(a, np.nan) for a in labels]
    display = pd.DataFrame({"algorithm": frame["algorithm"]})
    for indicator in columns:
        display[f"mean rank, {ranked[indicator]}"] = [
            fmt(v, 3) for v in frame[f"mean_rank_{indicator}"]
        ]
    table = Table(
        name="ranks",
        title="Mean ranks across scenarios (1 = best)",
        data=frame,
        display=display,
        note="Each algorithm ranked on each problem by the median over its runs, in "
        "the indicator's direction (larger hypervolume"
        + (" and HV ratio" if "hv_ratio" in columns else "")
        + ", smaller spacing"
        + (" and IGD+" if "igd_plus" in columns else "")
        + " is better).",
    )
    return [table, *posthocs], notes


def _labels(results) -> list[str]:
    from .data import algorithm_labels

    return algorithm_labels(results)


# -- failures ----------------------------------------------------------------------


def failures_table(results) -> Table:
    """Every run whose status is not ok, with the line of its error that says what went wrong."""
    runs = results.runs
    failed = runs[runs["status"] != "ok"]
    order = {label: i for i, label in enumerate(problem_labels(results))}
    failed = (
        failed.assign(_order=failed["problem"].map(order))
        .sort_values(["_order", "algorithm", "run"])
        .drop(columns="_order")
    )
    frame = pd.DataFrame(
        {
            "problem": failed["problem"],
            "algorithm": failed["algorithm"],
            "run": failed["run"].astype(int),
            "seed": failed["seed"].astype("int64"),
            "status": failed["status"],
            "error": [error_summary(e) for e in failed["error"]],
        }
    )
    display = frame.assign(
        error=[e or DASH for e in frame["error"]],
        run=frame["run"].astype(str),
        seed=frame["seed"].astype(str),
    )
    return Table(name="failures", title="Runs that did not finish", data=frame, display=display)


def slug(label: str) -> str:
    """A label as a file name: letters, digits and ``-_.`` kept, anything else a dash."""
    keep = "".join(ch if ch.isalnum() or ch in "-_." else "-" for ch in str(label))
    return keep.strip("-") or "problem"


_slug = slug
