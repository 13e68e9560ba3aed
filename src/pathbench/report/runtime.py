"""Anytime views of the runs' histories on a common clock, after COCO: when did a run
first reach a target, and what front did it hold at a given spending?

A target is a share of the hypervolume of the problem's reference front
(:data:`TARGET_LEVELS`): a run reaches the target at level ``q`` at the first
generation whose feasible front has a hypervolume of at least ``q`` times
that of the reference. Without a reference front in the study, the
reference is the union of every successful run's final front on the
problem (of every algorithm), and the report says so.

A run's spending is read on two clocks (:data:`CLOCKS`):

- ``"cpu"``, the run's CPU seconds, comparable across every algorithm. A
  generation's CPU time is the one the store records (the history's
  ``cpu_time``, cumulative); when only the run's total is recorded it is
  approximated as linear in evaluations, and flagged so; a store written
  before CPU time was recorded has none, and the views that need it say so.
- ``"evals"``, the evaluations the run spent, comparable only among
  algorithms whose evaluations count the same thing: each run carries its
  algorithm's cost unit (:func:`unit_groups` groups the algorithms by it).

A run that timed out is censored, not failed (COCO's rule): it counts as
not reaching the targets it had not reached by its last stored generation,
with all it spent charged to the expected running time. Runs that failed
with an error are left out (the report lists them).

:func:`first_hits` gives, for every (run, target) pair, the evaluations and
the CPU seconds at the first hit; :func:`ecdf` turns them into the fraction
of pairs reached against spending, :func:`ert` into the expected running
time (what all runs spent on the target over the number that reached it).
:func:`common_budget` and :func:`hv_at_budget` give the hypervolume every
run held at a spending common to all. The hypervolumes come from the
store; only the reference front's own hypervolume is computed here, with
:mod:`pathbench.indicators`.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .. import indicators
from .data import ScenarioData

__all__ = [
    "TARGET_LEVELS",
    "CLOCKS",
    "UNKNOWN_UNIT",
    "FINISHED",
    "CENSORED",
    "Targets",
    "RunCurve",
    "targets_of",
    "run_curves",
    "unit_groups",
    "first_hits",
    "clock_known",
    "ecdf",
    "ert",
    "common_budget",
    "hv_at_budget",
]

#: The targets, as shares of the reference front's hypervolume.
TARGET_LEVELS = (0.5, 0.7, 0.8, 0.9, 0.95, 0.99)

#: The clocks a run's spending is read on, with their axis labels.
CLOCKS = {"cpu": "CPU time (s)", "evals": "evaluations"}

#: The column of the runs and of the history holding CPU seconds (see pathbench.study).
CPU_TIME = "cpu_time"
#: The column of the runs naming what the algorithm's evaluations count.
COST_UNIT = "cost_unit"
#: The unit of a run whose store records none (written before units were recorded).
UNKNOWN_UNIT = "evaluations (unit not recorded)"
#: The statuses of the runs the anytime views read: finished, and censored by a timeout.
FINISHED, CENSORED = "ok", "timeout"

_HIT_COLUMNS = [
    "problem",
    "algorithm",
    "run",
    "status",
    "unit",
    "level",
    "target",
    "reached",
    "evals",
    "cpu",
    "cpu_approximate",
    "spent_evals",
    "spent_cpu",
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


@dataclass(frozen=True)
class RunCurve:
    """One run's anytime record: at each stored generation (sorted by evaluations), the
    cumulative ``evals``, ``cpu`` seconds (NaN where not known) and the ``hv`` of its
    feasible front; what the run spent in all on each clock (NaN when not known); its
    ``status`` (``"ok"``, or ``"timeout"`` for a censored run) and cost ``unit``.

    A finished run whose store holds no history is one record: its final spending and
    front. ``cpu_approximate`` says the per-generation CPU time is the run's total
    spread linearly over its evaluations (the store records no CPU time per generation).
    """

    algorithm: str
    run: int
    status: str
    unit: str
    evals: np.ndarray
    cpu: np.ndarray
    hv: np.ndarray
    spent_evals: float
    spent_cpu: float
    cpu_approximate: bool

    def clock(self, name: str) -> np.ndarray:
        """The spending at each record on clock ``name`` (a key of :data:`CLOCKS`)."""
        return self.cpu if name == "cpu" else self.evals

    def spent(self, name: str) -> float:
        return self.spent_cpu if name == "cpu" else self.spent_evals


def _number(value) -> float:
    """A stored number as a float, NaN for a missing one (None, NA, NaN)."""
    try:
        return float("nan") if pd.isna(value) else float(value)
    except (TypeError, ValueError):
        return float("nan")


def _unit(value) -> str:
    if value is None or (not isinstance(value, str) and pd.isna(value)) or not str(value):
        return UNKNOWN_UNIT
    return str(value)


def run_curves(data: ScenarioData) -> list[RunCurve]:
    """The :class:`RunCurve` of every finished or censored run of ``data``'s problem, in
    the order of (algorithm, run)."""
    runs = data.runs[data.runs["status"].isin([FINISHED, CENSORED])]
    history = data.results.history
    history = history[history["problem"] == data.label]
    history_cpu = CPU_TIME in history.columns
    rows_of = {
        key: rows
        for key, rows in history.sort_values(["n_evals", "generation"]).groupby(
            ["algorithm", "run"], sort=False
        )
    }
    curves = []
    for row in runs.to_dict("records"):
        key = (row["algorithm"], row["run"])
        rows = rows_of.get(key)
        status = str(row["status"])
        spent_evals = _number(row.get("n_evals"))
        spent_cpu = _number(row.get(CPU_TIME))
        if rows is not None and len(rows):
            evals = rows["n_evals"].to_numpy(dtype=float)
            hv = rows["hv"].to_numpy(dtype=float)
            cpu = rows[CPU_TIME].to_numpy(dtype=float) if history_cpu else evals * np.nan
        elif status == FINISHED:
            evals, hv = np.array([spent_evals]), np.array([_number(row.get("hv"))])
            cpu = np.array([spent_cpu])
        else:  # a censored run with nothing stored of its way
            evals = cpu = hv = np.empty(0)
        if status == FINISHED and np.isnan(spent_evals) and len(evals):
            spent_evals = float(evals[-1])
        approximate = False
        if len(cpu) and np.isnan(cpu).any():
            if np.isfinite(spent_cpu) and status == FINISHED:
                # Linear in evaluations; a run that counts none has it all at its end.
                share = evals / spent_evals if spent_evals > 0 else np.ones(len(evals))
                cpu, approximate = spent_cpu * np.minimum(share, 1.0), True
            else:
                cpu = evals * np.nan
        curves.append(
            RunCurve(
                str(row["algorithm"]),
                int(row["run"]),
                status,
                _unit(row.get(COST_UNIT)),
                evals,
                cpu,
                hv,
                spent_evals,
                spent_cpu,
                approximate,
            )
        )
    return curves


def unit_groups(units: dict[str, Iterable[str]]) -> dict[str, list[str]]:
    """The algorithms grouped by the cost unit of their evaluations, in order of first
    appearance: ``units`` maps an algorithm to the units of its runs. An algorithm whose
    runs count several units (stores merged from different versions) is a group of its own,
    named by all of them."""
    groups: dict[str, list[str]] = {}
    for algorithm, own in units.items():
        names = sorted(set(own))
        if not names:
            continue
        groups.setdefault(" / ".join(names), []).append(algorithm)
    return groups


def first_hits(data: ScenarioData, targets: Targets, curves=None) -> pd.DataFrame:
    """One row per (finished or censored run, target): whether the run reached it, the
    evaluations and CPU seconds at the first generation whose hypervolume reaches it (NaN
    when never reached, which is how a censored run's unreached targets count; the CPU
    seconds NaN too where the store records none), whether that CPU time is
    approximated, what the run spent in all on each clock, its status and cost unit, and
    the targets' source (:attr:`Targets.source`)."""
    rows = []
    values = targets.values
    for c in run_curves(data) if curves is None else curves:
        reached = c.hv[None, :] >= values[:, None]  # (targets, generations)
        first = (
            np.where(reached.any(axis=1), reached.argmax(axis=1), -1)
            if len(c.hv)
            else np.full(len(values), -1)  # a censored run with nothing stored of its way
        )
        for level, target, g in zip(targets.levels, values, first, strict=True):
            rows.append(
                (
                    data.label,
                    c.algorithm,
                    c.run,
                    c.status,
                    c.unit,
                    level,
                    target,
                    bool(g >= 0),
                    c.evals[g] if g >= 0 else np.nan,
                    c.cpu[g] if g >= 0 else np.nan,
                    c.cpu_approximate,
                    c.spent_evals,
                    c.spent_cpu,
                    targets.source,
                )
            )
    return pd.DataFrame(rows, columns=_HIT_COLUMNS)


def clock_known(hits: pd.DataFrame, clock: str) -> bool:
    """Whether every finished run of ``hits`` has its spending on ``clock``, so that an
    ECDF on it can be drawn (a store without CPU time has none)."""
    finished = hits[hits["status"] == FINISHED]
    return bool(np.isfinite(finished[f"spent_{clock}"].to_numpy(dtype=float)).all())


def ecdf(hits: pd.DataFrame, column: str = "evals") -> tuple[np.ndarray, np.ndarray]:
    """The fraction of ``hits``' (run, target) pairs reached within each spending on clock
    ``column`` (``"evals"`` or ``"cpu"``).

    Returns the spendings at which the fraction steps up (sorted) and the
    fraction reached at each; unreached pairs, those of censored runs among
    them, count in the denominator only.
    """
    n = len(hits)
    if n == 0:
        return np.empty(0), np.empty(0)
    reached = np.sort(hits[column].to_numpy(dtype=float))
    reached = reached[~np.isnan(reached)]
    return reached, np.arange(1, reached.size + 1) / n


def ert(hits: pd.DataFrame, column: str = "evals") -> float:
    """Expected running time on clock ``column``: what all runs spent on the target (up to
    the first hit, or all they spent when they did not reach it, censored runs included)
    over the number of runs that reached it. inf when none did; NaN without runs, when a
    finished run has no record of what it spent on this clock (a store without CPU time),
    or when a censored run has none and some run reached the target."""
    if hits.empty:
        return np.nan
    value = hits[column].to_numpy(dtype=float)
    reached = hits["reached"].to_numpy(dtype=bool) if "reached" in hits else ~np.isnan(value)
    total = hits[f"spent_{column}"].to_numpy(dtype=float)
    finished = (hits["status"] == FINISHED).to_numpy() if "status" in hits else reached | True
    if np.isnan(total[finished]).any():  # the clock is not recorded
        return np.nan
    if not reached.any():
        return np.inf
    spent = np.where(reached, value, total)
    if np.isnan(spent).any():
        return np.nan
    return float(spent.sum() / reached.sum())


def common_budget(curves: Iterable[RunCurve], clock: str) -> float:
    """A spending on ``clock`` at which every finished run of ``curves`` holds a front: the
    smallest total any of them spent, raised to the latest first record of any of them when
    some run records its first front only later (a deterministic solver recording one front
    at its end, a run whose first generation costs more than another run's whole budget).
    NaN without finished runs, or when one has no record on the clock."""
    finished = [c for c in curves if c.status == FINISHED]
    if not finished:
        return np.nan
    first, total = [], []
    for c in finished:
        spent = c.clock(clock)
        if not len(spent) or np.isnan(spent).any() or np.isnan(c.spent(clock)):
            return np.nan
        first.append(float(spent[0]))
        total.append(c.spent(clock))
    return float(max(min(total), max(first)))


def hv_at_budget(curves: Iterable[RunCurve], clock: str, budget: float) -> pd.DataFrame:
    """Per finished run of ``curves``: the hypervolume of its front at the last record
    within ``budget`` on ``clock`` (a run that finished within it: its final front), NaN
    when its first record is beyond it. Censored runs are left out (they have no front)."""
    rows = []
    for c in curves:
        if c.status != FINISHED:
            continue
        within = np.flatnonzero(c.clock(clock) <= budget)
        rows.append((c.algorithm, c.run, c.hv[within[-1]] if within.size else np.nan))
    return pd.DataFrame(rows, columns=["algorithm", "run", "hv"])
