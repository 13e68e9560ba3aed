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

from .. import stats
from .data import ScenarioData, first_line, problem_labels
from .formats import DASH, Table, fmt

__all__ = [
    "coverage_table",
    "coverage_matrices",
    "hypervolume_table",
    "summary_table",
    "ranks_table",
    "failures_table",
    "SUMMARY_INDICATORS",
]

#: The indicators of the per-scenario summary, in order, with their display names.
SUMMARY_INDICATORS = {
    "hv": "hypervolume",
    "spacing": "spacing SP",
    "front_size": "front size",
    "n_evals": "evaluations",
    "wall_time": "run time (s)",
}

READINGS = {"all_runs": "mean over all run pairs", "best_runs": "runs of largest HV"}


# -- Table I / III: set coverage and spacing ----------------------------------------

#: The columns of pathbench.stats.coverage_matrix's readings, named as the report names them.
_READING_OF_STATS = {"mean over run pairs": "all_runs", "best runs": "best_runs"}


def coverage_table(data: ScenarioData, tidy: pd.DataFrame) -> Table:
    """C between every ordered pair of algorithms and SP of each, in both readings."""
    present = [a for a in data.algorithms if data.n_ok(a) > 0]
    fronts = {a: data.fronts_by_run(a) for a in present}
    best = {a: data.best_run(a) for a in present}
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
        rows.append({"problem": data.label, "measure": "C", "a": a, "b": b,
                     "all_runs": cell.get("all_runs", np.nan),
                     "best_runs": cell.get("best_runs", np.nan), "n": cell.get("n", 0)})
    sp = _summary_rows(tidy, data.label, "spacing")
    for a in data.algorithms:
        mean, count = (sp.loc[a, "mean"], sp.loc[a, "count"]) if a in sp.index else (np.nan, 0)
        best_sp = data.run_value(a, best[a], "spacing") if a in best else np.nan
        rows.append({"problem": data.label, "measure": "SP", "a": a, "b": "",
                     "all_runs": float(mean), "best_runs": best_sp, "n": int(count)})
    frame = pd.DataFrame(rows, columns=["problem", "measure", "a", "b", "all_runs", "best_runs",
                                        "n"])
    display = pd.DataFrame({
        "measure": [f"C({r.a}, {r.b})" if r.measure == "C" else f"SP({r.a})"
                    for r in frame.itertuples()],
        READINGS["all_runs"]: [fmt(v) for v in frame["all_runs"]],
        READINGS["best_runs"]: [fmt(v) for v in frame["best_runs"]],
        "pairs / runs": [str(n) for n in frame["n"]],
    })
    return Table(
        name=f"{_slug(data.label)}-coverage-spacing",
        title=f"{data.label}: set coverage C(A, B) and spacing SP",
        data=frame, display=display,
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
    rows = []
    for a in data.algorithms:
        has = a in hv.index
        rows.append({
            "problem": data.label, "algorithm": a,
            "runs": int((data.runs["algorithm"] == a).sum()), "ok": data.n_ok(a),
            "hv_max": float(hv.loc[a, "max"]) if has else np.nan,
            "hv_min": float(hv.loc[a, "min"]) if has else np.nan,
            "hv_mean": float(hv.loc[a, "mean"]) if has else np.nan,
            "time_mean": float(time.loc[a, "mean"]) if a in time.index else np.nan,
        })
    frame = pd.DataFrame(rows)
    display = pd.DataFrame({
        "algorithm": frame["algorithm"],
        "runs (ok / all)": [f"{r.ok} / {r.runs}" for r in frame.itertuples()],
        "HV max": [fmt(v) for v in frame["hv_max"]],
        "HV min": [fmt(v) for v in frame["hv_min"]],
        "HV mean": [fmt(v) for v in frame["hv_mean"]],
        "time per run (s)": [fmt(v, 3) for v in frame["time_mean"]],
    })
    return Table(
        name=f"{_slug(data.label)}-hypervolume",
        title=f"{data.label}: hypervolume (ref = {data.ref_text}) and run time",
        data=frame, display=display,
        note="Over the successful runs; an empty front has hypervolume 0.",
    )


# -- summary against the baseline ----------------------------------------------------

#: Directions of the recorded quantities that are not registered indicators.
DIRECTIONS = {"n_evals": False, "wall_time": False}


def summary_table(data: ScenarioData, tidy: pd.DataFrame, *, baseline: str,
                  alpha: float) -> tuple[Table, list[str]]:
    """Per indicator and algorithm: median (IQR), mean ± std, feasible share, evaluations,
    and the test against the baseline (mark, Holm-corrected p, A12)."""
    own = tidy[tidy["problem"] == data.label]
    notes = []
    described = stats.summary(own) if len(own) else pd.DataFrame(
        columns=["algorithm", "indicator"])
    described = described.set_index(["indicator", "algorithm"])
    share = stats.feasible_share(own).set_index("algorithm") if len(own) else pd.DataFrame()
    evals = _summary_rows(tidy, data.label, "n_evals")
    tests = pd.DataFrame(columns=["indicator", "algorithm"])
    if data.n_ok(baseline) == 0:
        notes.append(f"{data.label}: no test against {baseline}, which has no successful run "
                     "here.")
    elif own["algorithm"].nunique() >= 2:
        tests = stats.pairwise(own, alpha=alpha, baseline=baseline, higher_is_better=DIRECTIONS)
    tests = tests.set_index(["indicator", "algorithm"])
    rows = []
    for indicator in SUMMARY_INDICATORS:
        for a in data.algorithms:
            d = described.loc[(indicator, a)] if (indicator, a) in described.index else None
            t = tests.loc[(indicator, a)] if (indicator, a) in tests.index else None
            rows.append({
                "problem": data.label, "indicator": indicator, "algorithm": a,
                "runs_ok": data.n_ok(a),
                "count": int(d["count"]) if d is not None else 0,
                "median": d["median"] if d is not None else np.nan,
                "q1": d["q1"] if d is not None else np.nan,
                "q3": d["q3"] if d is not None else np.nan,
                "mean": d["mean"] if d is not None else np.nan,
                "std": d["std"] if d is not None else np.nan,
                "feasible_share": share.loc[a, "feasible_share"] if a in share.index else np.nan,
                "evaluations": evals.loc[a, "mean"] if a in evals.index else np.nan,
                "mark": t["mark"] if t is not None else "",
                "p_holm": t["p_holm"] if t is not None else np.nan,
                "a12": t["a12"] if t is not None else np.nan,
            })
    frame = pd.DataFrame(rows)
    display = pd.DataFrame({
        "indicator": [SUMMARY_INDICATORS[i] for i in frame["indicator"]],
        "algorithm": frame["algorithm"],
        "median (IQR)": [f"{fmt(r.median)} ({fmt(r.q3 - r.q1)})" if r.count else DASH
                         for r in frame.itertuples()],
        "mean ± std": [f"{fmt(r.mean)} ± {fmt(r.std)}" if r.count else DASH
                       for r in frame.itertuples()],
        "feasible runs": [f"{fmt(100 * v, 3)} %" if not np.isnan(v) else DASH
                          for v in frame["feasible_share"]],
        "evaluations": [fmt(v, 5) for v in frame["evaluations"]],
        f"vs {baseline}": [m or ("(baseline)" if a == baseline else DASH)
                           for m, a in zip(frame["mark"], frame["algorithm"], strict=True)],
        "p (Holm)": [fmt(v, 3) for v in frame["p_holm"]],
        "A12": [fmt(v, 3) for v in frame["a12"]],
    })
    table = Table(
        name=f"{_slug(data.label)}-summary",
        title=f"{data.label}: indicators per algorithm, tested against {baseline}",
        data=frame, display=display,
        note=f"Over the successful runs. + / − / ≈: the algorithm is significantly better / "
        f"worse than {baseline} / neither (two-sided Mann–Whitney U, Holm-corrected over the "
        f"comparisons of one indicator, level {alpha:g}); A12 is the Vargha–Delaney "
        f"probability that the algorithm's value exceeds {baseline}'s. Feasible runs: share "
        "of runs with a non-empty front (a feasible path). Evaluations: mean per run. "
        "Smaller is better for spacing, evaluations and run time.",
    )
    return table, notes


# -- across scenarios ------------------------------------------------------------------

RANKED_INDICATORS = {"hv": "hypervolume", "spacing": "spacing SP"}


def ranks_table(results, tidy: pd.DataFrame) -> tuple[list[Table], list[str]]:
    """Mean ranks over the problems per indicator, Friedman's test of each, and the
    Nemenyi post-hoc p-values where the test applies."""
    notes, columns, posthocs = [], {}, []
    for indicator, title in RANKED_INDICATORS.items():
        if not (tidy["indicator"] == indicator).any():
            notes.append(f"Friedman test on {title}: not applicable (no values)")
            continue
        result = stats.friedman(tidy, indicator, higher_is_better=DIRECTIONS)
        columns[indicator] = result.mean_ranks
        if result.applicable:
            notes.append(f"Friedman test on {title} (problems as blocks, median of the runs per "
                         f"cell): χ² = {fmt(result.chi2)}, p = {fmt(result.p, 3)} over "
                         f"{len(result.problems)} problems and {len(result.algorithms)} "
                         "algorithms.")
        else:
            notes.append(f"Friedman test on {title}: not applicable ({result.reason}).")
        if result.dropped_problems:
            notes.append(f"Left out of the ranks of {title}: "
                         f"{', '.join(result.dropped_problems)} (an algorithm has no value).")
        if result.posthoc is not None:
            matrix = result.posthoc.astype(float)
            frame = matrix.rename_axis("algorithm").reset_index()
            display = frame.assign(**{c: [fmt(v, 3) for v in frame[c]] for c in matrix.columns})
            posthocs.append(Table(
                name=f"nemenyi-{indicator}",
                title=f"Nemenyi post-hoc p-values after Friedman's test on {title}",
                data=frame, display=display))
    if not columns:
        return posthocs, notes
    labels = [a for a in _labels(results) if any(a in c.index for c in columns.values())]
    frame = pd.DataFrame({"algorithm": labels})
    for indicator, ranks in columns.items():
        frame[f"mean_rank_{indicator}"] = [ranks.get(a, np.nan) for a in labels]
    display = pd.DataFrame({"algorithm": frame["algorithm"]})
    for indicator in columns:
        display[f"mean rank, {RANKED_INDICATORS[indicator]}"] = [
            fmt(v, 3) for v in frame[f"mean_rank_{indicator}"]]
    table = Table(name="ranks", title="Mean ranks across scenarios (1 = best)", data=frame,
                  display=display,
                  note="Each algorithm ranked on each problem by the median over its runs, in "
                  "the indicator's direction (larger hypervolume, smaller spacing is better).")
    return [table, *posthocs], notes


def _labels(results) -> list[str]:
    from .data import algorithm_labels

    return algorithm_labels(results)


# -- failures ----------------------------------------------------------------------


def failures_table(results) -> Table:
    """Every run whose status is not ok, with the first line of its error."""
    runs = results.runs
    failed = runs[runs["status"] != "ok"]
    order = {label: i for i, label in enumerate(problem_labels(results))}
    failed = failed.assign(_order=failed["problem"].map(order)).sort_values(
        ["_order", "algorithm", "run"]).drop(columns="_order")
    frame = pd.DataFrame({
        "problem": failed["problem"], "algorithm": failed["algorithm"],
        "run": failed["run"].astype(int), "seed": failed["seed"].astype("int64"),
        "status": failed["status"], "error": [first_line(e) for e in failed["error"]],
    })
    display = frame.assign(error=[e or DASH for e in frame["error"]],
                           run=frame["run"].astype(str), seed=frame["seed"].astype(str))
    return Table(name="failures", title="Runs that did not finish", data=frame,
                 display=display)


def _slug(label: str) -> str:
    keep = "".join(ch if ch.isalnum() or ch in "-_." else "-" for ch in str(label))
    return keep.strip("-") or "problem"
