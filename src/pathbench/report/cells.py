"""How complete a store is: per (problem, algorithm) cell, the runs ok, failed and not run.

A study asks for ``study.runs`` runs of every algorithm on every problem
(run indices 0 to runs - 1). A run in the store is *ok* or *failed* (its
status is "failed" or "timeout"); a run the study asks for that the store
does not hold was *not run* (the study was interrupted, or run with fewer
``--runs``). Runs the store holds beyond the study's number (a larger
``--runs``) count as they are. Runs merged from an archived store are
expected as many times as that store's study asks. A deterministic
algorithm is run once per problem, whatever the study's number: one run
of it is expected.
"""

from __future__ import annotations

import pandas as pd

from .data import algorithm_labels, deterministic_algorithms, problem_labels

__all__ = ["cell_counts", "incomplete_lines", "cell_state"]


def cell_counts(results) -> pd.DataFrame:
    """One row per (problem, algorithm) of the study: ``expected``, ``ok``, ``failed``
    (of which ``timeout``), ``not_run``, in the study's order."""
    runs = results.runs
    study_runs = int(results.study.runs)
    per_algorithm = results.expected_runs  # merged stores: per algorithm
    once = deterministic_algorithms(results)
    absent: frozenset = getattr(results, "absent_cells", frozenset())  # see report.merge
    rows = []
    for p in problem_labels(results):
        for a in algorithm_labels(results):
            if (p, a) in absent:
                continue
            expected_runs = 1 if a in once else int(per_algorithm.get(a, study_runs))
            own = runs[(runs["problem"] == p) & (runs["algorithm"] == a)]
            status = own["status"].value_counts()
            present = set(int(r) for r in own["run"])
            missing = [r for r in range(expected_runs) if r not in present]
            ok = int(status.get("ok", 0))
            timeout = int(status.get("timeout", 0))
            rows.append(
                {
                    "problem": p,
                    "algorithm": a,
                    "expected": expected_runs,
                    "ok": ok,
                    "failed": len(own) - ok,
                    "timeout": timeout,
                    "not_run": len(missing),
                }
            )
    return pd.DataFrame(
        rows, columns=["problem", "algorithm", "expected", "ok", "failed", "timeout", "not_run"]
    )


def cell_state(counts: pd.DataFrame, problem: str, algorithm: str) -> str:
    """``"not run"`` (no run in the store), ``"failed"`` (runs, none ok), or ``"ok"``."""
    row = counts[(counts["problem"] == problem) & (counts["algorithm"] == algorithm)]
    if row.empty or int(row["ok"].iloc[0]) + int(row["failed"].iloc[0]) == 0:
        return "not run"
    return "ok" if int(row["ok"].iloc[0]) else "failed"


def incomplete_lines(counts: pd.DataFrame) -> list[str]:
    """Sentences for the top of a report: how many runs are missing, which failed and which
    timed out, in which cells. Empty when every cell has all its runs and all finished."""
    lines = []
    missing = counts[counts["not_run"] > 0]
    if len(missing):
        total = int(counts["expected"].sum())
        cells = "; ".join(
            f"{r.problem} × {r.algorithm}: {r.not_run} of {r.expected} not run"
            + (" (none run)" if r.ok + r.failed == 0 else "")
            for r in missing.itertuples()
        )
        lines.append(
            f"**Incomplete store: {int(missing['not_run'].sum())} of {total} runs "
            f"the study asks for are not in it, in {len(missing)} of {len(counts)} "
            f"cells** — {cells}."
        )
    errors = counts.assign(errors=counts["failed"] - counts["timeout"])
    failed = errors[errors["errors"] > 0]
    if len(failed):
        cells = "; ".join(
            f"{r.problem} × {r.algorithm}: {r.errors} failed" for r in failed.itertuples()
        )
        lines.append(
            f"**{int(failed['errors'].sum())} run(s) failed, in {len(failed)} "
            f"cell(s)** — {cells}. Failed runs are left out of every table and figure."
        )
    stopped = counts[counts["timeout"] > 0]
    if len(stopped):
        cells = "; ".join(
            f"{r.problem} × {r.algorithm}: {r.timeout} of {r.ok + r.failed} timed out"
            for r in stopped.itertuples()
        )
        lines.append(
            f"**{int(stopped['timeout'].sum())} run(s) timed out, in {len(stopped)} "
            f"cell(s)** — {cells}. They are censored, not scored: counted apart in every "
            "summary table, in no mean, and as not reaching the targets in the runtime views."
        )
    return lines
