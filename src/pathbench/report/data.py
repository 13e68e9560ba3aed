"""A per-scenario view of a study's results, shared by tables and figures.

:class:`ScenarioData` selects one problem label's rows of a Results-like
object (see ``pathbench.study.load_results``) and answers the questions the
report asks of it: which runs succeeded, which is the best run of an
algorithm, what its front is. It computes no indicator: the hypervolume of
a run is the one the store holds.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np
import pandas as pd

__all__ = [
    "ReportResults",
    "ReportStudy",
    "ScenarioData",
    "objective_labels",
    "algorithm_labels",
    "problem_labels",
    "reference_provider",
    "hv_upper_of",
    "BOUND_RATIO",
    "BOUND_LABEL",
    "BOUND_TOLERANCE",
    "Variants",
    "algorithm_variants",
    "problem_variants",
    "has_grids",
    "deterministic_algorithms",
    "one_run_of_deterministic",
]

GENERIC_OBJECTIVES = ("objective $f_1$", "objective $f_2$")


class ReportStudy(Protocol):
    """What a report reads of a study (:class:`pathbench.study.StudySpec` is one)."""

    name: str
    description: str
    runs: int
    problems: Sequence[Any]  # entries with label, name, overrides, group, grid, file
    algorithms: Sequence[Any]  # entries with label, name, params, budget, group, grid
    indicators: Mapping[str, Mapping[str, Any]]
    reference_front: Mapping[str, Any] | None
    baseline: str | None
    claims: Sequence[tuple[str, str]]

    @property
    def hv_ref(self) -> tuple[float, ...]: ...


@runtime_checkable
class ReportResults(Protocol):
    """What a report reads of a study's results (:class:`pathbench.study.Results` is one,
    and so is what :func:`pathbench.report.merge.merge_results` returns)."""

    study: ReportStudy
    runs: pd.DataFrame
    fronts: pd.DataFrame
    history: pd.DataFrame
    directory: Path
    merge_notes: list[str]
    expected_runs: Mapping[str, int]

    def tidy(self) -> pd.DataFrame: ...

    def front(self, problem: str, algorithm: str, run: int) -> tuple[np.ndarray, np.ndarray]: ...

    def best_run(self, problem: str, algorithm: str) -> int: ...

    def problem(self, label: str) -> Any: ...

    def reference_front(self, problem: str) -> np.ndarray | None: ...

    def indicators(self) -> dict[str, Any]: ...


def objective_labels(problem) -> tuple[str, str]:
    """Axis labels (with units) of a problem's two objectives.

    A problem names them in an ``objective_labels`` attribute; otherwise
    generic labels are used.
    """
    labels = getattr(problem, "objective_labels", None)
    if labels is not None and len(labels) == 2:
        return str(labels[0]), str(labels[1])
    return GENERIC_OBJECTIVES


def algorithm_labels(results) -> list[str]:
    """The algorithm labels in the study's order (then any others found in the runs)."""
    labels = [a.label for a in results.study.algorithms]
    extra = [a for a in pd.unique(results.runs["algorithm"]) if a not in labels]
    return labels + sorted(map(str, extra))


def problem_labels(results) -> list[str]:
    """The problem labels in the study's order (then any others found in the runs)."""
    labels = [p.label for p in results.study.problems]
    extra = [p for p in pd.unique(results.runs["problem"]) if p not in labels]
    return labels + sorted(map(str, extra))


def reference_point(results: ReportResults) -> list[float] | None:
    """The study's hypervolume reference point, if it declares one."""
    ref = (results.study.indicators.get("hv") or {}).get("ref")
    return [float(v) for v in ref] if ref is not None else None


#: The per-run indicator the report derives from a problem's certified bound: the run's
#: hypervolume over ``hv_upper`` (:func:`hv_upper_of`), and its display name.
BOUND_RATIO = "hv_upper_ratio"
BOUND_LABEL = "HV ratio to hv_upper"
#: How far above ``hv_upper`` (relative) a hypervolume may lie before it is an error.
BOUND_TOLERANCE = 1e-9


def hv_upper_of(results: ReportResults, label: str) -> float | None:
    """The certified bound of problem ``label``: ``hv_upper`` of its reference
    configuration, a proven upper bound of the hypervolume any feasible point set can reach
    at the problem's reference point, when the problem's provider states one; else None
    (and for a store written before the bound was recorded)."""
    for entry in getattr(results.study, "problems", ()):
        if entry.label != label:
            continue
        reference = getattr(entry, "reference", None) or {}
        value = reference.get("hv_upper") if isinstance(reference, Mapping) else None
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if np.isfinite(value) and value > 0:
                return float(value)
        return None
    return None


def reference_provider(results: ReportResults) -> str | None:
    """The name of the study's reference-front provider ("lattice", "union", ...), or None."""
    value = results.study.reference_front
    return str(value["provider"]) if value else None


@dataclass(frozen=True)
class Variants:
    """The expanded entries of a study's problems or algorithms, by group.

    ``group[label]`` is the label before a parameter grid was expanded (the
    label itself when the entry is not a grid) and ``grid[label]`` the
    varied parameters of that label (empty when none is varied).
    """

    labels: tuple[str, ...]
    group: dict[str, str]
    grid: dict[str, dict]

    @property
    def groups(self) -> list[str]:
        """The groups in the order of their first label."""
        return list(dict.fromkeys(self.group[label] for label in self.labels))

    def members(self, group: str) -> list[str]:
        return [label for label in self.labels if self.group[label] == group]

    @property
    def varied(self) -> bool:
        """Whether some entry comes from a parameter grid."""
        return any(self.grid[label] for label in self.labels)


def _variants(results: ReportResults, entries, labels: list[str], side: str) -> Variants:
    """The group and grid of each label: from its study entry; a label without one (runs
    from elsewhere) is its own group, its grid read from the runs' parameter columns."""
    runs = results.runs
    by_label = {e.label: e for e in entries}
    prefix = f"{side}."
    params = [c for c in runs.columns if str(c).startswith(prefix)]
    groups, grids = {}, {}
    for label in labels:
        entry = by_label.get(label)
        if entry is not None:
            groups[label], grids[label] = entry.group, dict(entry.grid)
            continue
        rows = runs[runs[side] == label]
        group = rows[f"{side}_group"].iloc[0] if len(rows) and f"{side}_group" in rows else None
        groups[label] = str(group) if group is not None and not _missing(group) else label
        first = rows.iloc[0] if len(rows) else None
        grids[label] = (
            {c[len(prefix) :]: first[c] for c in params if not _missing(first[c])}
            if first is not None
            else {}
        )
    return Variants(tuple(labels), groups, grids)


def _missing(value) -> bool:
    if value is None:
        return True
    try:
        return bool(pd.isna(value))
    except (TypeError, ValueError):  # a list value is never missing
        return False


def algorithm_variants(results) -> Variants:
    """The study's algorithms grouped by the entry (grid) they were expanded from."""
    return _variants(results, results.study.algorithms, algorithm_labels(results), "algorithm")


def problem_variants(results) -> Variants:
    """The study's problems grouped by the entry (grid) they were expanded from."""
    return _variants(results, results.study.problems, problem_labels(results), "problem")


def has_grids(results) -> bool:
    """Whether some problem or algorithm of the study is a parameter grid."""
    return problem_variants(results).varied or algorithm_variants(results).varied


def grid_text(grid: dict) -> str:
    """A grid's varied values as ``k=v, k2=v2`` (empty for no grid)."""
    return ", ".join(f"{k}={_value_text(v)}" for k, v in grid.items())


def _value_text(value) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def _declared(results, name: str, trait: str):
    """What the plugin registered as ``name`` declares of ``trait`` (a class attribute), or
    None when the registry or the plugin cannot be found (a report of an archive)."""
    from ..registry import get_registry

    try:
        factory = get_registry(getattr(results, "workspace", None)).entry("algorithm", name).factory
    except Exception:  # the plugin is not installed here: nothing is declared
        return None
    return getattr(factory, trait, None)


def deterministic_algorithms(results) -> frozenset[str]:
    """The labels of the study's algorithms whose plugin declares ``deterministic = True``:
    as the store records it (the study's declarations, else the runs' ``deterministic``
    column), else, for a store written before it was recorded, as the plugin declares it
    now (through the registry)."""
    runs = results.runs
    declared = getattr(results, "declarations", None) or {}
    out = set()
    for label in algorithm_labels(results):
        if label in declared and declared[label].get("deterministic") is not None:
            if declared[label]["deterministic"]:
                out.add(label)
            continue
        rows = runs[runs["algorithm"] == label]
        if "deterministic" in rows.columns and rows["deterministic"].notna().any():
            if bool(rows["deterministic"].dropna().astype(bool).any()):
                out.add(label)
            continue
        entry = next((a for a in results.study.algorithms if a.label == label), None)
        name = entry.name if entry is not None else None
        if name is None and "algorithm_name" in rows.columns and len(rows):
            name = str(rows["algorithm_name"].iloc[0])
        if name is not None and _declared(results, name, "deterministic") is True:
            out.add(label)
    return frozenset(out)


def one_run_of_deterministic(results) -> tuple[Any, list[str]]:
    """``results`` with one run per problem of each deterministic algorithm (its first
    successful run, else its first run), and sentences saying what was left out.

    A store written before deterministic algorithms were run once holds as many runs of
    them as the study asked for, each the same front: counted as runs, they would weigh
    one front many times in the medians and tests. Runs that differ (hypervolumes not all
    equal) are kept, and the sentence says the claim did not hold.
    """
    import copy

    runs = results.runs
    drop = np.zeros(len(runs), dtype=bool)
    notes = []
    for label in sorted(deterministic_algorithms(results)):
        own = runs[runs["algorithm"] == label]
        repeated = own.groupby("problem", sort=False)["run"].transform("size") > 1
        if not repeated.any():
            continue
        ok = own[own["status"] == "ok"]
        spread = ok.groupby("problem")["hv"].agg(lambda v: v.max() - v.min())
        differing = [str(p) for p, d in spread.items() if d > 1e-12 * max(1.0, abs(d))]
        kept = (
            own.assign(_ok=own["status"] != "ok")
            .sort_values(["_ok", "run"], kind="stable")
            .groupby("problem", sort=False)
            .head(1)
        )
        extra = own.index.difference(kept.index)
        extra = extra[~own.loc[extra, "problem"].isin(differing)]
        if len(extra):
            drop |= runs.index.isin(extra)
            notes.append(
                f"{label} is deterministic: of the {len(own)} runs stored on "
                f"{own['problem'].nunique()} problem(s), one per problem is reported "
                f"({len(extra)} repeats of the same front left out)."
            )
        if differing:
            notes.append(
                f"{label} is declared deterministic, but its runs differ on "
                f"{', '.join(differing)}: all of them are reported there."
            )
    if not drop.any():
        return results, notes
    kept_runs = runs[~drop]
    keys = kept_runs[["problem", "algorithm", "run"]]
    out = copy.copy(results)
    out.runs = kept_runs
    out.fronts = results.fronts.merge(keys, on=["problem", "algorithm", "run"])
    out.history = results.history.merge(keys, on=["problem", "algorithm", "run"])
    return out, notes


@dataclass
class ScenarioData:
    """The results of one problem label, for all algorithms of the study."""

    results: ReportResults
    label: str
    problem_error: str | None = field(default=None, init=False)

    @cached_property
    def algorithms(self) -> list[str]:
        absent: frozenset = getattr(self.results, "absent_cells", frozenset())  # report.merge
        return [a for a in algorithm_labels(self.results) if (self.label, a) not in absent]

    @cached_property
    def runs(self) -> pd.DataFrame:
        runs = self.results.runs
        return runs[runs["problem"] == self.label].sort_values(["algorithm", "run"])

    @cached_property
    def deterministic(self) -> frozenset[str]:
        """The algorithms that declare themselves deterministic (one run per problem)."""
        return deterministic_algorithms(self.results)

    def n_timeouts(self, algorithm: str) -> int:
        """The runs of ``algorithm`` on this problem censored by a timeout."""
        own = self.runs[self.runs["algorithm"] == algorithm]
        return int((own["status"] == "timeout").sum())

    def runs_text(self, algorithm: str) -> str:
        """The runs of ``algorithm`` for a table: ``ok / all``, or "1 run (deterministic)" (and
        how it ended when it did not finish)."""
        own = self.runs[self.runs["algorithm"] == algorithm]
        if algorithm in self.deterministic and len(own) == 1:
            status = str(own["status"].iloc[0])
            return "1 run (deterministic)" + {"ok": "", "timeout": ", timed out"}.get(
                status, f", {status}"
            )
        return f"{self.n_ok(algorithm)} / {len(own)}"

    @cached_property
    def ok_runs(self) -> pd.DataFrame:
        return self.runs[self.runs["status"] == "ok"]

    @cached_property
    def ok_history(self) -> pd.DataFrame:
        history = self.results.history
        history = history[history["problem"] == self.label]
        keys = self.ok_runs[["algorithm", "run"]]
        return history.merge(keys, on=["algorithm", "run"], how="inner")

    @cached_property
    def ok_fronts(self) -> pd.DataFrame:
        fronts = self.results.fronts
        fronts = fronts[fronts["problem"] == self.label]
        return fronts.merge(self.ok_runs[["algorithm", "run"]], on=["algorithm", "run"])

    @cached_property
    def problem(self):
        """The problem rebuilt from the registry, or None (the reason kept in ``problem_error``)."""
        try:
            return self.results.problem(self.label)
        except Exception as exc:  # a report still gets written without the map
            self.problem_error = f"{type(exc).__name__}: {exc}"
            return None

    @cached_property
    def ref(self) -> list[float] | None:
        """The problem's hypervolume reference point: a suite member's own, else the study's."""
        for entry in getattr(self.results.study, "problems", ()):
            if entry.label == self.label and getattr(entry, "hv_ref", None) is not None:
                return [float(v) for v in entry.hv_ref]
        return reference_point(self.results)

    @cached_property
    def reference(self) -> np.ndarray | None:
        """The study's reference front of this problem (objectives), or None."""
        F = self.results.reference_front(self.label)
        if F is None:
            return None
        return np.asarray(F, dtype=float).reshape(-1, 2)

    @cached_property
    def reference_provider(self) -> str | None:
        return reference_provider(self.results)

    @cached_property
    def hv_upper(self) -> float | None:
        """The problem's certified bound of the hypervolume (:func:`hv_upper_of`), or None."""
        return hv_upper_of(self.results, self.label)

    @property
    def ref_text(self) -> str:
        return "(" + ", ".join(f"{v:g}" for v in self.ref) + ")" if self.ref else "study reference"

    def n_ok(self, algorithm: str) -> int:
        return int((self.ok_runs["algorithm"] == algorithm).sum())

    def ok_run_indices(self, algorithm: str) -> list[int]:
        runs = self.ok_runs[self.ok_runs["algorithm"] == algorithm]
        return [int(r) for r in runs["run"]]

    def best_run(self, algorithm: str) -> int | None:
        """The run of largest hypervolume among the successful runs, or None if there is none."""
        if self.n_ok(algorithm) == 0:
            return None
        return int(self.results.best_run(self.label, algorithm))

    @cached_property
    def _ok_front_points(self) -> tuple[dict[tuple[str, int], tuple[int, int]], np.ndarray, list]:
        """The rows of :attr:`ok_fronts` of each successful run, grouped once: each run's
        ``(start, stop)`` in the sorted points, their objectives and their decision vectors."""
        fronts = self.ok_fronts.sort_values(["algorithm", "run", "point"], kind="stable")
        F = fronts[["f1", "f2"]].to_numpy(dtype=float).reshape(-1, 2)
        xs = fronts["x"].tolist()
        if len(fronts) == 0:
            return {}, F, xs
        algorithms = fronts["algorithm"].astype(str).to_numpy()
        runs = fronts["run"].to_numpy().astype(np.int64)
        change = np.flatnonzero((algorithms[1:] != algorithms[:-1]) | (runs[1:] != runs[:-1])) + 1
        starts, stops = np.r_[0, change].tolist(), np.r_[change, len(fronts)].tolist()
        spans = {
            (str(algorithms[i]), int(runs[i])): (i, j) for i, j in zip(starts, stops, strict=True)
        }
        return spans, F, xs

    def front(self, algorithm: str, run: int) -> tuple[np.ndarray, np.ndarray]:
        spans, F, xs = self._ok_front_points
        span = spans.get((algorithm, int(run)))
        if span is None:  # an empty front, or a run that did not succeed: ask the store
            X, Fs = self.results.front(self.label, algorithm, run)
            return np.asarray(X, dtype=float), np.asarray(Fs, dtype=float).reshape(-1, 2)
        i, j = span
        X = np.stack([np.asarray(x, dtype=float) for x in xs[i:j]])
        return X, F[i:j].copy()

    def front_objectives(self, algorithm: str, run: int) -> np.ndarray:
        """The objectives of :meth:`front` (its decision vectors are not gathered)."""
        spans, F, _ = self._ok_front_points
        span = spans.get((algorithm, int(run)))
        if span is None:
            return self.front(algorithm, run)[1]
        return F[span[0] : span[1]].copy()

    def fronts_by_run(self, algorithm: str) -> dict[int, np.ndarray]:
        """The final front (objectives) of each successful run, by run index."""
        return {r: self.front_objectives(algorithm, r) for r in self.ok_run_indices(algorithm)}

    def fronts_of(self, algorithm: str) -> pd.DataFrame:
        """Every point of every successful run's final front."""
        return self.ok_fronts[self.ok_fronts["algorithm"] == algorithm]

    @cached_property
    def _run_rows(self) -> dict[tuple[str, int], int]:
        """The position in :attr:`runs` of each (algorithm, run): its first row."""
        positions: dict[tuple[str, int], int] = {}
        for i, key in enumerate(zip(self.runs["algorithm"], self.runs["run"], strict=True)):
            positions.setdefault((key[0], key[1]), i)
        return positions

    def run_value(self, algorithm: str, run: int, column: str) -> float:
        i = self._run_rows.get((algorithm, run))
        return float(self.runs[column].iat[i]) if i is not None else float("nan")


def error_summary(text) -> str:
    """The line of a stored error that says what went wrong: a traceback's last non-empty line
    (the exception), else a message's first non-empty line; "" for no error."""
    if text is None or (isinstance(text, float) and np.isnan(text)):
        return ""
    lines = [line.strip() for line in str(text).strip().splitlines() if line.strip()]
    if not lines:
        return ""
    if lines[0].startswith("Traceback"):
        return lines[-1]
    return lines[0]


def params_text(value) -> str:
    """Parameters stored as JSON text, as ``key=value`` pairs."""
    if value is None or (isinstance(value, float) and np.isnan(value)):
        return ""
    try:
        params = json.loads(value) if isinstance(value, str) else dict(value)
    except (TypeError, ValueError):
        return str(value)
    if not isinstance(params, dict):
        return str(params)
    return ", ".join(f"{k}={v}" for k, v in params.items())
