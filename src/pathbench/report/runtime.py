"""Fixed-target views of the runs' histories, after COCO: when did a run first reach a target?

A target is a share of the hypervolume of the problem's reference front
(:data:`TARGET_LEVELS`): a run reaches the target at level ``q`` at the first
generation whose feasible front has a hypervolume of at least ``q`` times
that of the reference. Without a reference front in the study, the
reference is the union of every successful run's final front on the
problem (of every algorithm), and the report says so.

For every (successful run, target) pair :func:`first_hits` gives the
evaluations spent, and the wall time elapsed, when it was first reached.
The wall time of a generation is the one the store records (the history's
``wall_time``, seconds from the start of the run to the end of the
generation); for a store written before that was recorded it is
approximated as linear in evaluations (the run's wall time times the share
of its evaluations spent), and flagged so.

:func:`ecdf` turns the first hits into the fraction of (run, target) pairs
reached against budget, and :func:`ert` into the expected running time
(the evaluations of all runs, reached or not, over the number that reached
it). The hypervolumes come from the store's history; only the reference
front's own hypervolume is computed here, with :mod:`pathbench.indicators`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from .. import indicators
from .data import ScenarioData

__all__ = [
    "TARGET_LEVELS",
    "Targets",
    "targets_of",
    "first_hits",
    "ecdf",
    "ert",
    "common_budget",
    "hv_at_budget",
]

#: The targets, as shares of the reference front's hypervolume.
TARGET_LEVELS = (0.5, 0.7, 0.8, 0.9, 0.95, 0.99)

#: The history column holding the wall time of a generation (see pathbench.study.jobs).
HISTORY_WALL_TIME = "wall_time"

_HIT_COLUMNS = [
    "problem",
    "algorithm",
    "run",
    "level",
    "target",
    "evals",
    "time",
    "time_approximate",
    "budget_evals",
    "budget_time",
    "reference",
]


@dataclass(frozen=True)
class Targets:
    """The targets of one problem: ``levels`` times ``reference_hv``.

    ``source`` says which reference they are relative to: ``"reference"``
    (the study's reference front) or ``"union"`` (the union of every run's
    final front, when the study has no reference front).
    """

    problem: str
    source: str
    reference_hv: float
    levels: tuple[float, ...] = TARGET_LEVELS

    @property
    def values(self) -> np.ndarray:
        return np.asarray(self.levels, dtype=float) * self.reference_hv

    @property
    def text(self) -> str:
        """How the targets are defined, for captions."""
        if self.source == "reference":
            return "HV ratio to the study's reference front"
        return "HV ratio to the union of all runs' final fronts; the study has no reference front"


def targets_of(data: ScenarioData, levels=TARGET_LEVELS) -> Targets | None:
    """The targets of ``data``'s problem, or None when no target can be defined (no
    hypervolume reference point, or a reference of hypervolume 0)."""
    if not data.ref:
        return None
    reference = data.reference
    if reference is not None and len(reference):
        source, points = "reference", reference
    else:
        source = "union"
        points = data.ok_fronts[["f1", "f2"]].to_numpy(dtype=float).reshape(-1, 2)
    hv = indicators.hypervolume(points, data.ref) if len(points) else 0.0
    if not hv > 0:
        return None
    return Targets(data.label, source, float(hv), tuple(float(q) for q in levels))


def _run_curves(data: ScenarioData):
    """Per successful run: (algorithm, run, evals, hv, time, time approximate, budget
    evaluations, budget time), the history sorted by evaluations."""
    history = data.ok_history
    has_time = HISTORY_WALL_TIME in history.columns
    for (algorithm, run), rows in history.sort_values(["n_evals", "generation"]).groupby(
        ["algorithm", "run"], sort=True
    ):
        evals = rows["n_evals"].to_numpy(dtype=float)
        hv = rows["hv"].to_numpy(dtype=float)
        budget_evals = data.run_value(algorithm, run, "n_evals")
        budget_time = data.run_value(algorithm, run, "wall_time")
        if np.isnan(budget_evals):
            budget_evals = float(evals[-1]) if len(evals) else np.nan
        recorded = rows[HISTORY_WALL_TIME].to_numpy(dtype=float) if has_time else None
        if recorded is not None and len(recorded) and not np.isnan(recorded).any():
            time, approximate = recorded, False
        else:
            time = budget_time * evals / budget_evals if budget_evals > 0 else evals * np.nan
            approximate = True
        yield algorithm, int(run), evals, hv, time, approximate, budget_evals, budget_time


def first_hits(data: ScenarioData, targets: Targets) -> pd.DataFrame:
    """One row per (successful run with a history, target): the evaluations and wall time
    at the first generation whose hypervolume reaches the target (NaN when never
    reached), whether that time is approximated, the run's whole budget, and the
    targets' source (:attr:`Targets.source`)."""
    rows = []
    values = targets.values
    for algorithm, run, evals, hv, time, approximate, budget_evals, budget_time in _run_curves(
        data
    ):
        reached = hv[None, :] >= values[:, None]  # (targets, generations)
        first = np.where(reached.any(axis=1), reached.argmax(axis=1), -1)
        for level, target, g in zip(targets.levels, values, first, strict=True):
            rows.append(
                (
                    data.label,
                    algorithm,
                    run,
                    level,
                    target,
                    evals[g] if g >= 0 else np.nan,
                    time[g] if g >= 0 else np.nan,
                    approximate,
                    budget_evals,
                    budget_time,
                    targets.source,
                )
            )
    return pd.DataFrame(rows, columns=_HIT_COLUMNS)


def ecdf(hits: pd.DataFrame, column: str = "evals") -> tuple[np.ndarray, np.ndarray]:
    """The fraction of ``hits``' (run, target) pairs reached within each budget.

    Returns the budgets at which the fraction steps up (sorted) and the
    fraction reached at each; unreached pairs count in the denominator.
    """
    n = len(hits)
    if n == 0:
        return np.empty(0), np.empty(0)
    reached = np.sort(hits[column].to_numpy(dtype=float))
    reached = reached[~np.isnan(reached)]
    return reached, np.arange(1, reached.size + 1) / n


def ert(hits: pd.DataFrame, column: str = "evals") -> float:
    """Expected running time: what all runs spent on the target (the budget when
    unreached) over the number of runs that reached it; inf when none did."""
    if hits.empty:
        return np.nan
    budget = "budget_evals" if column == "evals" else "budget_time"
    value = hits[column].to_numpy(dtype=float)
    reached = ~np.isnan(value)
    if not reached.any():
        return np.inf
    spent = np.where(reached, value, hits[budget].to_numpy(dtype=float))
    return float(spent.sum() / reached.sum())


def common_budget(data: ScenarioData) -> float:
    """The smallest final evaluation count over the successful runs of the problem
    (every run, of every algorithm, spent at least this much); NaN without runs."""
    values = data.ok_runs["n_evals"].to_numpy(dtype=float)
    values = values[~np.isnan(values)]
    return float(values.min()) if values.size else np.nan


def hv_at_budget(data: ScenarioData, budget: float) -> pd.DataFrame:
    """Per successful run: the hypervolume of its front at the last generation that had
    spent at most ``budget`` evaluations (NaN when its first generation spent more)."""
    rows = []
    for algorithm, run, evals, hv, *_ in _run_curves(data):
        within = np.flatnonzero(evals <= budget)
        rows.append((algorithm, run, hv[within[-1]] if within.size else np.nan))
    return pd.DataFrame(rows, columns=["algorithm", "run", "hv"])
