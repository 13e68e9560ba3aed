"""Reading a study's results: the store as tidy pandas DataFrames.

Readable while a study still writes to the store: every table is read in
one snapshot, so the runs, fronts and history agree with each other.

:attr:`Results.runs` has one column per indicator stored for the runs
(``hv``, ``spacing``, ``front_size``, those of installed plugins, and any
other the store holds, such as one of a plugin not installed now); NaN for
a run that did not succeed. A study with a reference front adds the
indicators against it (``igd_plus``, ``hv_ratio``: NaN too while its
reference is not computed yet); its points are in
:attr:`Results.reference_fronts` and :meth:`Results.reference_front`.
:meth:`Results.tidy` has a row per run and indicator: the registered ones
in registry order, then the unknown ones by name, then ``n_evals`` and
``wall_time``.

Every run row has ``cpu_time`` (the run's CPU seconds, see
:attr:`pathbench.RunResult.cpu_time`; for a timed-out run what it had spent
when stopped; NaN where unknown and in stores written before it was
recorded), ``cost_unit`` (what the algorithm's evaluations count; None in
older stores) and ``deterministic`` (a "boolean" column: True for an
algorithm run once per problem because it declares itself deterministic,
<NA> in older stores). ``budget_value`` is an "Int64" column, or float when a
study has a ``seconds`` budget. :attr:`Results.machines` lists the machine
records of the runner invocations that ran the study (see
:func:`load_machines`); :attr:`Results.declarations` the stored declarations
per algorithm label, and :attr:`Results.expected_runs` holds 1 for each
deterministic one.

The history has one row per generation: ``n_evals``, ``hv`` and
``front_size`` of the feasible front, the algorithm's info numbers as
columns, ``cpu_time`` (the run's CPU seconds at the end of the generation,
NaN in older stores), and ``wall_time``, the seconds from the start of the run to the end
of the generation, in stores written since it is recorded (the column is
absent, or NaN, for older stores).

Parameter grids (see :mod:`pathbench.study.spec`) add ``problem_group`` and
``algorithm_group`` (the label in the study file; the label itself for an
entry that is not a grid) and one column per varied parameter,
``problem.<param>`` / ``algorithm.<param>``, holding the entry's value of
it, missing (NaN, <NA> or None by type) where the entry does not vary it.
"""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import numpy as np
import pandas as pd

from .. import indicators as _indicators
from ..errors import PathbenchError
from .spec import StudySpec
from .store import STORE_NAME, connect_readonly, is_schema2

__all__ = ["Results", "load_results", "load_machines"]

#: Measures of every run that tidy() lists after the indicators.
RUN_MEASURES = ("n_evals", "wall_time")
TIDY_INDICATORS = ("hv", "spacing", "front_size", *RUN_MEASURES)
#: Indicators against the reference front, present when the study has one.
REFERENCE_INDICATORS = ("igd_plus", "hv_ratio")
_KEY = ["problem", "algorithm", "run"]
_REFERENCE_COLUMNS = ["problem", "provider", "point", "f1", "f2", "x"]


def _tables(conn) -> set[str]:
    return {row[0] for row in conn.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}


class Results:
    """The runs, fronts and history of a study, with its spec."""

    def __init__(
        self,
        study: StudySpec,
        runs: pd.DataFrame,
        fronts: pd.DataFrame,
        history: pd.DataFrame,
        directory: Path,
        workspace: str | None = None,
        reference_fronts: pd.DataFrame | None = None,
    ):
        self.study = study
        self.runs = runs
        self.fronts = fronts
        self.history = history
        self.directory = directory
        self.workspace = workspace
        #: One row per point of each problem's reference front:
        #: ``problem, provider, point, f1, f2, x`` (x None when not known).
        self.reference_fronts = (
            reference_fronts
            if reference_fronts is not None
            else pd.DataFrame(columns=_REFERENCE_COLUMNS)
        )
        self._reference_sizes: dict[str, int] = {}
        #: Set by :func:`pathbench.report.merge.merge_results`: sentences for the report,
        #: and the runs expected per algorithm label (else the study's ``runs``).
        self.merge_notes: list[str] = []
        #: (problem, algorithm) cells a merged archive has no run of (see report.merge)
        self.absent_cells: frozenset[tuple[str, str]] = frozenset()
        self.expected_runs: dict[str, int] = {}
        #: One record per runner invocation that ran runs of the study (the machine, the
        #: load at its start and end, library versions: see
        #: :func:`pathbench.study.jobs.machine`); empty for stores written before.
        self.machines: list[dict] = []
        #: Per algorithm label: ``deterministic``, ``cost_unit`` and ``runs`` (the runs
        #: the study makes of it), as the runner stored them; empty for older stores.
        self.declarations: dict[str, dict] = {}
        #: Whether the store holds CPU times (any run's, written from schema 4 on); an
        #: older store's runs have NaN in ``cpu_time``.
        self.cpu_time_recorded: bool = "cpu_time" in runs.columns
        #: The names of the indicators in :attr:`runs`: registered ones first, then
        #: those the store holds that no installed plugin registers.
        self.indicator_names: list[str] = [
            c for c in TIDY_INDICATORS if c in runs.columns and c not in RUN_MEASURES
        ] + [c for c in REFERENCE_INDICATORS if c in runs.columns]

    def indicators(self) -> dict:
        """The indicators of this results' workspace registry (name -> Indicator); the
        built-ins when the registry cannot be built. Stored ones not in it are unknown."""
        from ..registry import get_registry

        try:
            return get_registry(self.workspace).indicators()
        except Exception:  # a report of an archive whose workspace is gone
            return dict(_indicators.INDICATORS)

    def __repr__(self) -> str:
        return f"<Results {self.study.name!r}: {len(self.runs)} runs in {self.directory}>"

    @property
    def grid_columns(self) -> list[str]:
        """The ``problem.<param>`` and ``algorithm.<param>`` columns of :attr:`runs`."""
        return [c for c in self.runs.columns if c.startswith(("problem.", "algorithm."))]

    def tidy(self, *, grid: bool = False) -> pd.DataFrame:
        """Long frame ``problem, algorithm, run, indicator, value`` over the runs with status ok.

        With ``grid``, the group and grid columns of :attr:`runs` come along
        after ``run``.
        """
        ok = self.runs[self.runs["status"] == "ok"]
        indicators = [*self.indicator_names, *RUN_MEASURES]
        ids = _KEY + (["problem_group", "algorithm_group", *self.grid_columns] if grid else [])
        long = ok.melt(id_vars=ids, value_vars=indicators, var_name="indicator", value_name="value")
        long["value"] = long["value"].astype(float)
        return long.sort_values(
            ["problem", "algorithm", "indicator", "run"], kind="stable"
        ).reset_index(drop=True)

    def front(self, problem: str, algorithm: str, run: int) -> tuple[np.ndarray, np.ndarray]:
        """The final front ``(X, F)`` of one run."""
        match = self.runs[
            (self.runs["problem"] == problem)
            & (self.runs["algorithm"] == algorithm)
            & (self.runs["run"] == run)
        ]
        if match.empty:
            raise PathbenchError(
                f"no run {run} of {algorithm!r} on {problem!r} in {self.directory}"
            )
        rows = self.fronts[
            (self.fronts["problem"] == problem)
            & (self.fronts["algorithm"] == algorithm)
            & (self.fronts["run"] == run)
        ].sort_values("point")
        F = rows[["f1", "f2"]].to_numpy(dtype=float).reshape(-1, 2)
        X = np.stack(rows["x"].to_list()) if len(rows) else np.empty((0, 0))
        return X, F

    def reference_front(self, problem: str) -> np.ndarray | None:
        """The reference front ``F`` of a problem label (sorted by f1), or None.

        None when the study has no reference front or that of ``problem`` is
        not computed yet; an array of shape (0, 2) when it is computed and
        empty (no feasible lattice path, or no successful run for a union).
        """
        if self.study.reference_front is None:
            return None
        if problem not in {p.label for p in self.study.problems}:
            known = ", ".join(p.label for p in self.study.problems)
            raise PathbenchError(
                f"no problem labelled {problem!r} in study {self.study.name!r} (known: {known})"
            )
        if problem not in self._reference_sizes:
            return None
        rows = self.reference_fronts[self.reference_fronts["problem"] == problem]
        return rows.sort_values("point")[["f1", "f2"]].to_numpy(dtype=float).reshape(-1, 2)

    def best_run(self, problem: str, algorithm: str) -> int:
        """The run of largest hv among the successful ones (ties: the smallest run index)."""
        ok = self.runs[
            (self.runs["problem"] == problem)
            & (self.runs["algorithm"] == algorithm)
            & (self.runs["status"] == "ok")
        ]
        if ok.empty:
            raise PathbenchError(f"no successful run of {algorithm!r} on {problem!r}")
        ok = ok.sort_values(["hv", "run"], ascending=[False, True], kind="stable")
        return int(ok["run"].iloc[0])

    def problem(self, label: str):
        """The problem of ``label``, rebuilt from the registry by name and overrides."""
        from ..registry import get_registry

        for entry in self.study.problems:
            if entry.label == label:
                registry = get_registry(self.workspace)
                return registry.load_problem(entry.name, **entry.overrides)
        known = ", ".join(p.label for p in self.study.problems)
        raise PathbenchError(
            f"no problem labelled {label!r} in study {self.study.name!r} (known: {known})"
        )


def _grid_column(values: list, index) -> pd.Series:
    """Booleans as "boolean", integers as "Int64", numbers as float (NaN), else objects (None)."""
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in present):
        return pd.Series(values, index=index, dtype="boolean")
    if present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        return pd.Series(values, index=index, dtype="Int64")
    if present and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
        return pd.Series(
            [np.nan if v is None else float(v) for v in values], index=index, dtype=float
        )
    return pd.Series(values, index=index, dtype=object)


def _with_grid_columns(runs: pd.DataFrame, spec: StudySpec) -> pd.DataFrame:
    """``runs`` with ``problem_group``, ``algorithm_group`` and a column per varied parameter."""
    runs = runs.copy()
    for kind, entries in (("problem", spec.problems), ("algorithm", spec.algorithms)):
        by_label = {e.label: e for e in entries}
        labels = runs[kind].to_list()
        runs[f"{kind}_group"] = pd.Series(
            [by_label[x].group if x in by_label else x for x in labels],
            index=runs.index,
            dtype=object,
        )
        varied = list(dict.fromkeys(k for e in entries for k in e.grid))
        for key in varied:
            values = [by_label[x].grid.get(key) if x in by_label else None for x in labels]
            runs[f"{kind}.{key}"] = _grid_column(values, runs.index)
    return runs


def _values(conn, runs: pd.DataFrame) -> pd.DataFrame:
    """The stored values ``problem, algorithm, run, indicator, value`` of either schema."""
    if not is_schema2(conn):
        return pd.read_sql_query(
            "SELECT problem, algorithm, run, indicator, value FROM run_values", conn
        )
    ok = runs[runs["status"] == "ok"]
    frames = [
        ok[_KEY].assign(indicator=column, value=ok[column].astype(float))
        for column in ("hv", "spacing", "front_size")
    ]
    if "run_indicators" in _tables(conn):
        old = pd.read_sql_query("SELECT * FROM run_indicators", conn)
        frames += [
            old[_KEY].assign(indicator=c, value=old[c].astype(float)) for c in REFERENCE_INDICATORS
        ]
    return pd.concat(frames, ignore_index=True)


def _with_values(runs: pd.DataFrame, values: pd.DataFrame, spec: StudySpec, workspace):
    """``runs`` with a float column per indicator: the registered ones a study of this kind
    records (in registry order, NaN where missing), then the unknown stored ones by name."""
    from ..registry import get_registry

    try:
        table = get_registry(workspace).indicators()
    except Exception:
        table = dict(_indicators.INDICATORS)
    values = values.astype({"run": int, "value": float})
    stored = list(dict.fromkeys(values["indicator"]))
    expected = [
        name
        for name, info in table.items()
        if info.compute is not None
        and (spec.reference_front is not None or not info.needs_reference_front)
    ]
    names = expected + [n for n in stored if n not in expected]
    wide = (
        values.pivot_table(
            index=_KEY, columns="indicator", values="value", aggfunc="first", dropna=False
        )
        if len(values)
        else pd.DataFrame(index=pd.MultiIndex.from_arrays([[], [], []], names=_KEY))
    )
    wide = wide.reindex(columns=names).reset_index()
    wide.columns.name = None
    wide = wide[_KEY + [n for n in names if n not in runs.columns]]
    out = runs.merge(wide, on=_KEY, how="left", validate="one_to_one")
    bad = out["status"] != "ok"
    for name in names:
        if name in out.columns and name != "front_size":
            out[name] = out[name].astype(float)
            out.loc[bad, name] = np.nan
    # keep the old column order: hv and spacing before front_size
    first = [c for c in ("hv", "spacing") if c in out.columns]
    if first and "front_size" in out.columns:
        cols = [c for c in out.columns if c not in first]
        i = cols.index("front_size")
        out = out[cols[:i] + first + cols[i:]]
    return out, [n for n in names if n in out.columns]


def _machines(meta: dict[str, str]) -> list[dict]:
    records = json.loads(meta.get("machines", "[]"))
    return [dict(r) for r in records] if isinstance(records, list) else []


def load_machines(directory: str | Path) -> list[dict]:
    """The machine records stored in a study output folder (see :attr:`Results.machines`):
    one per runner invocation that ran runs, oldest first; empty for older stores."""
    path = Path(directory) / STORE_NAME
    if not path.is_file():
        raise PathbenchError(f"{directory}: no {STORE_NAME} here; is it a study output folder?")
    conn = connect_readonly(path)
    try:
        rows = dict(conn.execute("SELECT key, value FROM meta WHERE key = 'machines'").fetchall())
    except sqlite3.Error as exc:
        raise PathbenchError(
            f"{path}: cannot be read as a results store ({exc}); it was left as it is"
        ) from None
    finally:
        conn.close()
    return _machines(rows)


def load_results(directory: str | Path, *, workspace: str | Path | None = None) -> Results:
    """The results in a study output folder (``results.sqlite`` and ``study.toml``)."""
    directory = Path(directory)
    path = directory / STORE_NAME
    if not path.is_file():
        raise PathbenchError(f"{directory}: no {STORE_NAME} here; is it a study output folder?")
    try:
        return _load(directory, path, workspace)
    except sqlite3.Error as exc:
        raise PathbenchError(
            f"{path}: cannot be read as a results store ({exc}); it was left as it is"
        ) from None


def _load(directory: Path, path: Path, workspace) -> Results:
    conn = connect_readonly(path)  # a report only reads: a read-only store will do
    try:
        conn.execute("BEGIN")  # one snapshot for every table
        meta = dict(conn.execute("SELECT key, value FROM meta").fetchall())
        runs = pd.read_sql_query("SELECT * FROM runs ORDER BY problem, algorithm, run", conn)
        fronts = pd.read_sql_query(
            "SELECT * FROM fronts ORDER BY problem, algorithm, run, point", conn
        )
        history = pd.read_sql_query(
            "SELECT * FROM history ORDER BY problem, algorithm, run, generation", conn
        )
        values = _values(conn, runs)
        if "reference_problems" in _tables(conn):
            references = pd.read_sql_query(
                "SELECT * FROM reference_fronts ORDER BY problem, point", conn
            )
            sizes = dict(conn.execute("SELECT problem, size FROM reference_problems").fetchall())
        else:
            references = pd.DataFrame(columns=_REFERENCE_COLUMNS)
            sizes = {}
        conn.execute("COMMIT")
    finally:
        conn.close()
    if "spec" not in meta:
        raise PathbenchError(f"{path}: holds no study (meta table is empty)")
    spec = StudySpec.from_normalised(json.loads(meta["spec"]), source=str(directory / "study.toml"))
    runs = runs.drop(columns=[c for c in ("hv", "spacing") if c in runs.columns])
    runs["wall_time"] = runs["wall_time"].astype(float)
    # Columns of schema 4, absent from older stores.
    runs["cpu_time"] = runs["cpu_time"].astype(float) if "cpu_time" in runs.columns else np.nan
    # A store written before CPU times were recorded, migrated or not, has none.
    cpu_time_recorded = bool(runs["cpu_time"].notna().any())
    if "cost_unit" not in runs.columns:
        runs["cost_unit"] = None
    runs["cost_unit"] = runs["cost_unit"].astype(object).where(runs["cost_unit"].notna(), None)
    flags = runs["deterministic"] if "deterministic" in runs.columns else [None] * len(runs)
    runs["deterministic"] = pd.Series(
        [pd.NA if v is None or pd.isna(v) else bool(v) for v in flags],
        index=runs.index,
        dtype="boolean",
    )
    runs, names = _with_values(
        runs,
        values,
        spec,
        workspace if workspace is not None else json.loads(meta.get("workspace", "null")),
    )
    for column in ("n_evals", "n_generations"):
        runs[column] = runs[column].astype("Int64")
    seconds = (runs["budget_kind"] == "seconds").any()
    runs["budget_value"] = runs["budget_value"].astype(float if seconds else "Int64")
    runs["run"] = runs["run"].astype(int)
    runs["seed"] = runs["seed"].astype("int64")
    runs["error"] = runs["error"].astype(object).where(runs["error"].notna(), None)
    # pandas stores a list of arrays as a column of objects.
    fronts["x"] = [np.frombuffer(blob, dtype=np.float64).copy() for blob in fronts["x"]]
    info = [json.loads(text) for text in history.pop("info")]
    if info:
        extra = pd.DataFrame.from_records(info, index=history.index)
        extra = extra[[c for c in extra.columns if c not in history.columns]]
        history = pd.concat([history, extra.astype(float)], axis=1)
    history["hv"] = history["hv"].astype(float)
    history["cpu_time"] = (
        history["cpu_time"].astype(float) if "cpu_time" in history.columns else np.nan
    )
    runs = _with_grid_columns(runs, spec)
    references = references.astype({"point": int, "f1": float, "f2": float})
    references["x"] = [  # as fronts["x"] above
        None if blob is None else np.frombuffer(blob, dtype=np.float64).copy()
        for blob in references["x"]
    ]
    if workspace is None:
        stored = json.loads(meta.get("workspace", "null"))
        workspace = stored
    results = Results(
        spec,
        runs,
        fronts,
        history,
        directory,
        str(workspace) if workspace is not None else None,
        references,
    )
    results._reference_sizes = {str(k): int(v) for k, v in sizes.items()}
    results.cpu_time_recorded = cpu_time_recorded
    results.machines = _machines(meta)
    declared = json.loads(meta.get("declarations", "{}"))
    results.declarations = {str(k): dict(v) for k, v in declared.items()}
    results.expected_runs = {
        label: 1 for label, d in results.declarations.items() if d.get("deterministic")
    }
    results.indicator_names = names
    return results
