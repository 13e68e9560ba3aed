"""Reporting a study together with archived stores: ``pathbench report NEW --against OLD...``.

The runs of each archived store on the problems of the new study are added
to the new study's results, so a new algorithm is compared with stored
baselines without running them again. What is checked, and decided:

- A problem is matched by its label. Its definition is the plugin name and
  the parameters (overrides) its runs were stored with; its hash is
  :func:`problem_hash`. When an archived store holds a problem of the same
  label with another definition, the merge is refused, naming the problem
  and both definitions. Problems of an archived store that the new study
  does not have are left out (and said).
- Each shared problem must have the same hypervolume reference point in
  both stores (its own ``hv_ref``, a suite member's, or the study's), since
  its hypervolumes are measured against it; otherwise the merge is refused,
  naming the problem and both points.
- The same store twice (the new study's folder given with ``--against``, or
  one archive given twice) is refused: every run would count twice.
- An archived algorithm keeps its label unless the label is taken (by the
  new study or an earlier archive): then it is suffixed with ``@`` and the
  archived store's folder name (``mpso@paper-2024``), and the report says so.
- An archived algorithm contributes only the cells it has: it is expected on
  the shared problems only (``absent_cells`` holds the other cells, which the
  report neither counts as not run nor shows), and the report says so.
- Budgets and algorithm definitions that differ are named in the report: an
  archived algorithm whose budget differs from the new study's algorithms'
  (each budget as its store gives it; "its default" when none), and one
  whose label the new study also has with other parameters or budget.
- The new study's reference front, if any, is the reference of every run:
  the archived runs' IGD+ and HV ratio are recomputed against it with
  :mod:`pathbench.indicators` (their stored values were against their own
  store's reference).

Wall times of runs from another store come from another machine or load
and are comparable only as far as those are; the report says so.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

import numpy as np
import pandas as pd

from .. import indicators
from ..errors import PathbenchError

__all__ = ["problem_hash", "problem_definitions", "merge_results", "same_store"]


def problem_hash(name: str, params) -> str:
    """A short hash of a problem's definition: its plugin name and stored parameters."""
    if isinstance(params, str):
        params = json.loads(params)
    text = json.dumps({"name": str(name), "params": dict(params or {})}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def problem_definitions(results) -> dict[str, tuple[str, str]]:
    """Per problem label of a store: ``(hash, text)`` of its definition, from its runs (or,
    for a problem without a stored run, from the study's entry)."""
    out = {}
    runs = results.runs
    for entry in results.study.problems:
        rows = runs[runs["problem"] == entry.label]
        if len(rows) and "problem_name" in rows.columns:
            defs = {
                (str(n), json.dumps(json.loads(p) if isinstance(p, str) else p, sort_keys=True))
                for n, p in zip(rows["problem_name"], rows["problem_params"], strict=True)
            }
            if len(defs) > 1:
                raise PathbenchError(
                    f"{results.directory}: problem {entry.label!r} was stored "
                    f"with {len(defs)} different definitions"
                )
            ((name, params),) = defs
        else:
            name, params = entry.name, json.dumps(dict(entry.overrides), sort_keys=True)
        out[entry.label] = (problem_hash(name, params), f"{name} {params}")
    return out


def _reference_point(results, label: str) -> tuple[float, ...]:
    """The hypervolume reference point of problem ``label`` in a store: the problem's own
    (``hv_ref`` in its table, or a suite member's), else the study's."""
    try:
        return tuple(results.study.hv_ref_of(label))
    except KeyError:  # no point of its own and no [indicators.hv]: the study was refused
        raise PathbenchError(
            f"{results.directory}: problem {label!r} has no hypervolume reference point"
        ) from None


def same_store(a, b) -> bool:
    """Whether two results come from the one store folder (by its resolved path, or the same
    file under two names)."""
    first, second = Path(a.directory), Path(b.directory)
    if first.resolve() == second.resolve():
        return True
    try:
        return first.samefile(second)
    except OSError:
        return False


def _budget_text(entry) -> str:
    return str(entry.budget) if entry.budget is not None else "its default budget"


def _definition_text(entry) -> str:
    params = json.dumps(dict(entry.params), sort_keys=True, default=str)
    return f"{entry.name} with {params if entry.params else 'its defaults'} for " + (
        _budget_text(entry)
    )


def _differences(new, old, store: str, rename: dict[str, str]) -> list[str]:
    """Sentences naming the budgets and algorithm definitions of ``old`` that differ from
    the new study's."""
    notes = []
    ours = {e.label: e for e in new.study.algorithms}
    our_budgets = sorted({_budget_text(e) for e in new.study.algorithms})
    their_budgets = sorted({_budget_text(e) for e in old.study.algorithms})
    if our_budgets != their_budgets:
        notes.append(
            f"**Budgets differ**: {old.directory} ran with {', '.join(their_budgets)}, this "
            f"study with {', '.join(our_budgets)}; its runs are compared at their own budget."
        )
    for entry in old.study.algorithms:
        mine = ours.get(entry.label)
        if mine is not None and _definition_text(mine) != _definition_text(entry):
            notes.append(
                f"**{rename[entry.label]} is not {entry.label}**: {store} ran "
                f"{_definition_text(entry)}, this study {_definition_text(mine)}."
            )
    return notes


def _store_name(results) -> str:
    return Path(results.directory).resolve().name or str(results.study.name)


def _recomputed_reference_indicators(runs, fronts, new) -> pd.DataFrame:
    """``igd_plus`` and ``hv_ratio`` of the archived ``runs`` against the new study's
    reference fronts (NaN where a run failed or a reference is missing or empty)."""
    runs = runs.copy()
    igd, ratio = [], []
    by_run = {key: rows for key, rows in fronts.groupby(["problem", "algorithm", "run"])}
    for row in runs.itertuples():
        ref = _reference_point(new, row.problem)
        R = new.reference_front(row.problem) if row.status == "ok" else None
        if R is None or not len(R):
            igd.append(np.nan)
            ratio.append(np.nan)
            continue
        rows = by_run.get((row.problem, row.algorithm, row.run))
        F = (
            rows.sort_values("point")[["f1", "f2"]].to_numpy(float)
            if rows is not None
            else np.empty((0, 2))
        )
        igd.append(indicators.igd_plus(F, R))
        ratio.append(
            indicators.hv_ratio(F, ref, R) if indicators.hypervolume(R, ref) > 0 else np.nan
        )
    runs["igd_plus"], runs["hv_ratio"] = igd, ratio
    return runs


def _kept(frame: pd.DataFrame, problems: list[str], rename: dict[str, str]) -> pd.DataFrame:
    """The rows of ``frame`` on ``problems``, algorithms relabelled by ``rename``."""
    kept = frame[frame["problem"].isin(problems)].copy()
    kept["algorithm"] = [rename.get(a, a) for a in kept["algorithm"]]
    return kept


def merge_results(new, archived: list):
    """The new study's results with the runs of each ``archived`` store on its problems
    added (see the module's docstring for what is checked); a Results of its own, with
    ``merge_notes`` (sentences for the report) and ``expected_runs`` (per algorithm)."""
    from ..study.results import Results

    definitions = problem_definitions(new)
    labels = [a.label for a in new.study.algorithms]
    expected = {a: int(new.study.runs) for a in labels}
    notes = []
    runs, fronts, history = [new.runs.assign(store=_store_name(new))], [new.fronts], [new.history]
    entries = list(new.study.algorithms)
    renames: list[dict[str, str]] = []
    absent: set[tuple[str, str]] = set()
    for i, old in enumerate(archived):
        for other in (new, *archived[:i]):
            if same_store(old, other):
                raise PathbenchError(
                    f"--against {old.directory}: it is the store "
                    f"{'being reported' if other is new else 'given before it'} "
                    f"({other.directory}); every run would count twice"
                )
        store = _store_name(old)
        theirs = problem_definitions(old)
        shared = [p for p in theirs if p in definitions]
        for p in shared:
            if theirs[p][0] != definitions[p][0]:
                raise PathbenchError(
                    f"--against {old.directory}: problem {p!r} is defined differently there "
                    f"({theirs[p][1]}, hash {theirs[p][0]}) than in {new.directory} "
                    f"({definitions[p][1]}, hash {definitions[p][0]})"
                )
            mine, their_ref = _reference_point(new, p), _reference_point(old, p)
            if mine != their_ref:
                raise PathbenchError(
                    f"--against {old.directory}: problem {p!r} has the hypervolume reference "
                    f"point {list(their_ref)} there and {list(mine)} in {new.directory}; "
                    "their hypervolumes cannot be compared"
                )
        left_out = [p for p in theirs if p not in definitions]
        if not shared:
            raise PathbenchError(
                f"--against {old.directory}: it shares no problem with "
                f"{new.directory} (it has {', '.join(theirs) or 'none'})"
            )
        rename = {}
        for entry in old.study.algorithms:
            label = entry.label
            if label in labels:
                label = f"{entry.label}@{store}"
                k = 2
                while label in labels:
                    label, k = f"{entry.label}@{store}-{k}", k + 1
            rename[entry.label] = label
            labels.append(label)
            expected[label] = int(old.study.runs)
            entries.append(
                dataclasses.replace(
                    entry, label=label, group=label if entry.group == entry.label else entry.group
                )
            )
        renames.append(rename)
        not_there = [p for p in definitions if p not in shared]
        absent.update((p, label) for p in not_there for label in rename.values())
        differences = _differences(new, old, store, rename)
        old_runs, old_fronts, old_history = (
            _kept(frame, shared, rename) for frame in (old.runs, old.fronts, old.history)
        )
        if new.study.reference_front is not None:
            old_runs = _recomputed_reference_indicators(old_runs, old_fronts, new)
        else:  # measured against the archive's own reference: not comparable here
            old_runs = old_runs.drop(columns=["igd_plus", "hv_ratio"], errors="ignore")
        runs.append(old_runs.assign(store=store))
        fronts.append(old_fronts)
        history.append(old_history)
        renamed = [f"{a} as {b}" for a, b in rename.items() if a != b]
        notes.append(
            f"Runs merged from {old.directory} (study {old.study.name}) on "
            f"{', '.join(shared)}: {', '.join(rename.values())}"
            + (
                f"; labels taken by another store are suffixed with @{store}: {', '.join(renamed)}"
                if renamed
                else ""
            )
            + (
                f"; its problems {', '.join(left_out)} are not in this study and are left out"
                if left_out
                else ""
            )
            + (
                f"; it holds no run on {', '.join(not_there)}, where its algorithms are "
                "neither expected nor shown"
                if not_there
                else ""
            )
            + ". Problem definitions checked equal (plugin and stored parameters); wall and "
            "CPU times come from that store's machine."
        )
        notes.extend(differences)
    columns = list(dict.fromkeys(c for frame in runs for c in frame.columns))
    merged_runs = pd.concat([f.reindex(columns=columns) for f in runs], ignore_index=True)
    merged_runs["algorithm_group"] = merged_runs["algorithm"].map(
        {e.label: e.group for e in entries}
    )
    study = dataclasses.replace(new.study, algorithms=entries)
    results = Results(
        study,
        merged_runs,
        pd.concat(fronts, ignore_index=True),
        pd.concat(history, ignore_index=True),
        new.directory,
        new.workspace,
        new.reference_fronts,
    )
    results._reference_sizes = dict(new._reference_sizes)
    results.indicator_names = [
        n
        for n in dict.fromkeys(
            [*new.indicator_names, *(n for old in archived for n in old.indicator_names)]
        )
        if n in merged_runs.columns
    ]
    results.merge_notes = notes
    results.absent_cells = frozenset(absent)
    results.expected_runs = expected | {
        rename_of.get(label, label): n
        for store_results, rename_of in ((new, {}), *zip(archived, renames, strict=True))
        for label, n in store_results.expected_runs.items()
    }
    results.machines = [
        {**record, "store": _store_name(store_results)}
        for store_results in (new, *archived)
        for record in store_results.machines
    ]
    results.declarations = {
        rename_of.get(label, label): declared
        for store_results, rename_of in ((new, {}), *zip(archived, renames, strict=True))
        for label, declared in store_results.declarations.items()
    }
    results.cpu_time_recorded = bool(merged_runs["cpu_time"].notna().any())
    return results
