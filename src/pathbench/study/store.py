"""The results store: one SQLite file (WAL mode) per study output folder.

Tables: ``meta`` (the normalised study and its configuration hash), ``runs``
(one row per finished job, keyed by problem, algorithm and run), ``fronts``
(one row per point of each final front, ``x`` as a float64 blob) and
``history`` (one row per generation, algorithm info numbers as JSON). Each
run is written in one transaction, so a killed runner leaves either the
whole run or none of it.

``run_values`` holds one row per (run, indicator, value), for every
registered indicator (so a plugin's indicator needs no new column; a value
of an indicator whose plugin is not installed now is kept and read by
name); ``reference`` is 1 for values computed against the problem's
reference front. With a reference front: ``reference_fronts`` (its points
per problem label, ``x`` as a blob) and ``reference_problems`` (per label:
the provider configuration it was computed with, as JSON, and its size).

Schema 4 added the CPU clock and the algorithm's declarations: ``runs``
gained ``cpu_time`` (CPU seconds of the run; for a timed-out run what it had
spent when stopped, NULL where unknown), ``cost_unit`` (what its evaluations
count) and ``deterministic`` (1 for an algorithm that declares it, run once
per problem); ``history`` gained ``cpu_time`` (cumulative, at the end of the
generation); ``budget_value`` holds a float for a ``seconds`` budget. The
meta key ``machines`` holds one record per runner invocation that ran runs
(see :func:`pathbench.study.jobs.machine`, with ``load_end``,
``started_at``, ``ended_at`` and ``runs``), and ``declarations`` each
algorithm label's ``deterministic``, ``cost_unit`` and ``runs`` (the runs a
study makes of it). A store of schema 3 gains the columns (NULL for its
runs) when a :class:`Store` opens it, and is read as it is by
:func:`pathbench.study.load_results`.

Schema 3 replaced the ``hv`` and ``spacing`` columns of ``runs`` and the
``run_indicators`` table (``igd_plus``, ``hv_ratio``) of schema 2 by
``run_values``; a store of schema 2 is migrated when a :class:`Store` opens
it (in one transaction), and read as it is by
:func:`pathbench.study.load_results`.
"""

from __future__ import annotations

import datetime as _dt
import errno
import json
import os
import socket
import sqlite3
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import PathbenchError
from .jobs import Job, RunOutcome

__all__ = [
    "Store",
    "STORE_NAME",
    "SCHEMA_VERSION",
    "LOCK_NAME",
    "StoreLock",
    "StoreBusy",
    "StoreError",
    "store_error",
]

STORE_NAME = "results.sqlite"
#: The lock file beside the store, held by the one runner writing to it.
LOCK_NAME = "results.sqlite.lock"
SCHEMA_VERSION = 4

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs (
    problem TEXT NOT NULL,
    algorithm TEXT NOT NULL,
    run INTEGER NOT NULL,
    seed INTEGER NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('ok', 'failed', 'timeout')),
    error TEXT,
    n_evals INTEGER,
    n_generations INTEGER,
    wall_time REAL,
    budget_kind TEXT,
    budget_value INTEGER,
    front_size INTEGER NOT NULL,
    problem_name TEXT NOT NULL,
    algorithm_name TEXT NOT NULL,
    problem_params TEXT NOT NULL,
    algorithm_params TEXT NOT NULL,
    config_hash TEXT NOT NULL,
    versions TEXT NOT NULL,
    finished_at TEXT NOT NULL,
    cpu_time REAL,
    cost_unit TEXT,
    deterministic INTEGER,
    PRIMARY KEY (problem, algorithm, run)
);
CREATE TABLE IF NOT EXISTS fronts (
    problem TEXT NOT NULL,
    algorithm TEXT NOT NULL,
    run INTEGER NOT NULL,
    point INTEGER NOT NULL,
    f1 REAL NOT NULL,
    f2 REAL NOT NULL,
    x BLOB NOT NULL,
    PRIMARY KEY (problem, algorithm, run, point)
);
CREATE TABLE IF NOT EXISTS history (
    problem TEXT NOT NULL,
    algorithm TEXT NOT NULL,
    run INTEGER NOT NULL,
    generation INTEGER NOT NULL,
    n_evals INTEGER NOT NULL,
    hv REAL,
    front_size INTEGER NOT NULL,
    info TEXT NOT NULL,
    cpu_time REAL,
    PRIMARY KEY (problem, algorithm, run, generation)
);
CREATE TABLE IF NOT EXISTS reference_problems (
    problem TEXT PRIMARY KEY,
    provider TEXT NOT NULL,
    config TEXT NOT NULL,
    size INTEGER NOT NULL,
    hv REAL NOT NULL,
    computed_at TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS reference_fronts (
    problem TEXT NOT NULL,
    provider TEXT NOT NULL,
    point INTEGER NOT NULL,
    f1 REAL NOT NULL,
    f2 REAL NOT NULL,
    x BLOB,
    PRIMARY KEY (problem, point)
);
CREATE TABLE IF NOT EXISTS run_values (
    problem TEXT NOT NULL,
    algorithm TEXT NOT NULL,
    run INTEGER NOT NULL,
    indicator TEXT NOT NULL,
    value REAL,
    reference INTEGER NOT NULL DEFAULT 0,
    PRIMARY KEY (problem, algorithm, run, indicator)
);
"""

#: The tables keyed by (problem, algorithm, run), cleared together when a run is rewritten.
RUN_TABLES = ("runs", "fronts", "history", "run_values")
#: The run columns and the table of schema 2 that schema 3 keeps in ``run_values``.
_SCHEMA2_RUN_COLUMNS = ("hv", "spacing")
_SCHEMA2_REFERENCE_COLUMNS = ("igd_plus", "hv_ratio")
#: The columns schema 4 added, by table: added (NULL) to a store of an older schema.
SCHEMA4_COLUMNS = {
    "runs": (("cpu_time", "REAL"), ("cost_unit", "TEXT"), ("deterministic", "INTEGER")),
    "history": (("cpu_time", "REAL"),),
}


def _columns(conn: sqlite3.Connection, table: str) -> list[str]:
    return [row[1] for row in conn.execute(f"PRAGMA table_info({table})")]


def _tables(conn: sqlite3.Connection) -> set[str]:
    return {row[0] for row in conn.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}


def is_schema2(conn: sqlite3.Connection) -> bool:
    """Whether the store holds its runs' indicators in the columns of schema 2."""
    return "hv" in _columns(conn, "runs")


def _migrate_schema2(conn: sqlite3.Connection) -> None:
    """Move schema 2's ``hv``/``spacing`` columns and ``run_indicators`` into ``run_values``.

    Values of runs that did not succeed are dropped (they were NULL); the
    front size stays a column of ``runs`` and becomes a value too.
    """
    conn.execute("BEGIN IMMEDIATE")
    try:
        for column in (*_SCHEMA2_RUN_COLUMNS, "front_size"):
            conn.execute(
                "INSERT OR REPLACE INTO run_values (problem, algorithm, run, indicator, value) "
                f"SELECT problem, algorithm, run, ?, {column} FROM runs WHERE status = 'ok'",
                (column,),
            )
        if "run_indicators" in _tables(conn):
            for column in _SCHEMA2_REFERENCE_COLUMNS:
                conn.execute(
                    "INSERT OR REPLACE INTO run_values "
                    "(problem, algorithm, run, indicator, value, reference) "
                    f"SELECT problem, algorithm, run, ?, {column}, 1 FROM run_indicators",
                    (column,),
                )
            conn.execute("DROP TABLE run_indicators")
        for column in _SCHEMA2_RUN_COLUMNS:
            conn.execute(f"ALTER TABLE runs DROP COLUMN {column}")
        conn.execute(
            "INSERT OR REPLACE INTO meta (key, value) VALUES ('schema_version', ?)",
            (json.dumps(SCHEMA_VERSION),),
        )
        conn.execute("COMMIT")
    except BaseException:
        conn.execute("ROLLBACK")
        raise


def _add_schema4_columns(conn: sqlite3.Connection) -> None:
    """Add the columns of schema 4 that the tables lack (NULL in every existing row)."""
    missing = [
        (table, name, kind)
        for table, columns in SCHEMA4_COLUMNS.items()
        for name, kind in columns
        if name not in _columns(conn, table)
    ]
    if not missing:
        return
    conn.execute("BEGIN IMMEDIATE")
    try:
        for table, name, kind in missing:
            conn.execute(f"ALTER TABLE {table} ADD COLUMN {name} {kind}")
        conn.execute("COMMIT")
    except BaseException:
        conn.execute("ROLLBACK")
        raise


def _nan_to_none(value):
    if value is None:
        return None
    value = float(value)
    return None if np.isnan(value) else value


def connect(path: Path) -> sqlite3.Connection:
    """A connection to the store at ``path`` in WAL mode, with explicit transactions."""
    conn = sqlite3.connect(str(path), timeout=60.0, isolation_level=None)
    conn.execute("PRAGMA journal_mode=WAL")
    conn.execute("PRAGMA synchronous=NORMAL")
    conn.execute("PRAGMA busy_timeout=60000")
    return conn


def connect_readonly(path: Path) -> sqlite3.Connection:
    """A connection that only reads the store at ``path``; works on a read-only file or folder.

    Read-only first (``mode=ro``, which sees what a runner is writing); where
    even that needs a write (a WAL store in a folder that cannot be written),
    as an immutable file, which is then safe since nobody can write it either.
    """
    uri = Path(path).resolve().as_uri()
    try:
        conn = sqlite3.connect(f"{uri}?mode=ro", uri=True, timeout=60.0, isolation_level=None)
        conn.execute("SELECT count(*) FROM sqlite_master").fetchone()
        return conn
    except sqlite3.OperationalError as exc:
        if "unable to open" not in str(exc) and "readonly" not in str(exc):
            raise
    return sqlite3.connect(f"{uri}?immutable=1", uri=True, isolation_level=None)


class Store:
    """Writes runs to the SQLite file of a study output folder."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.conn = connect(self.path)
        self.conn.executescript(_SCHEMA)
        if is_schema2(self.conn):
            _migrate_schema2(self.conn)
        _add_schema4_columns(self.conn)
        if (self.get_meta("schema_version") or 0) < SCHEMA_VERSION:
            self.set_meta(schema_version=SCHEMA_VERSION)

    # -- meta ------------------------------------------------------------------
    def get_meta(self, key: str, default=None):
        row = self.conn.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        return json.loads(row[0]) if row else default

    def set_meta(self, **values: Any) -> None:
        with self._transaction():
            self.conn.executemany(
                "INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)",
                [(k, json.dumps(v)) for k, v in values.items()],  # key order kept: labels
            )

    def add_machine(self, record: Mapping[str, Any]) -> None:
        """Append ``record`` (see :func:`pathbench.study.jobs.machine`) to meta ``machines``."""
        self.set_meta(machines=[*(self.get_meta("machines") or []), dict(record)])

    # -- runs ------------------------------------------------------------------
    def finished(self, statuses: tuple[str, ...] = ("ok", "failed", "timeout")) -> set[tuple]:
        """The (problem, algorithm, run) keys already recorded with one of ``statuses``."""
        marks = ",".join("?" * len(statuses))
        rows = self.conn.execute(
            f"SELECT problem, algorithm, run FROM runs WHERE status IN ({marks})", statuses
        )
        return {(p, a, int(r)) for p, a, r in rows}

    def status_counts(self, keys: set[tuple] | None = None) -> dict[str, int]:
        rows = self.conn.execute("SELECT problem, algorithm, run, status FROM runs").fetchall()
        counts: dict[str, int] = {}
        for p, a, r, status in rows:
            if keys is None or (p, a, int(r)) in keys:
                counts[status] = counts.get(status, 0) + 1
        return counts

    def problems_of(self, keys: set[tuple]) -> list[tuple[str, str, int, str, str]]:
        """(problem, algorithm, run, status, error) of the runs in ``keys`` that did not succeed."""
        rows = self.conn.execute(
            "SELECT problem, algorithm, run, status, error FROM runs WHERE status != 'ok' "
            "ORDER BY problem, algorithm, run"
        ).fetchall()
        return [row for row in rows if (row[0], row[1], int(row[2])) in keys]

    def record(
        self, job: Job, outcome: RunOutcome, reference_values: Mapping[str, float] | None = None
    ) -> None:
        """Write one finished run, its front, its history and its values, in one transaction.

        ``reference_values`` are its indicators against its problem's
        reference front (name -> value), when that is known already.
        """
        key = (job.problem, job.algorithm, job.run)
        X = np.asarray(outcome.X, dtype=np.float64)
        F = np.asarray(outcome.F, dtype=np.float64).reshape(-1, 2)
        X = X.reshape(F.shape[0], -1) if F.shape[0] else X.reshape(0, 0)
        columns = (
            "problem, algorithm, run, seed, status, error, n_evals, n_generations, wall_time, "
            "budget_kind, budget_value, front_size, problem_name, algorithm_name, "
            "problem_params, algorithm_params, config_hash, versions, finished_at, "
            "cpu_time, cost_unit, deterministic"
        )
        row = (
            *key,
            int(job.seed),
            outcome.status,
            outcome.error,
            outcome.n_evals,
            outcome.n_generations,
            _nan_to_none(outcome.wall_time),
            outcome.budget_kind,
            outcome.budget_value,
            int(outcome.front_size),
            job.problem_name,
            job.algorithm_name,
            json.dumps(dict(job.problem_overrides), sort_keys=True),
            json.dumps(dict(job.algorithm_params), sort_keys=True),
            job.config_hash,
            json.dumps(outcome.versions, sort_keys=True),
            outcome.finished_at,
            _nan_to_none(outcome.cpu_time),
            outcome.cost_unit,
            None if outcome.deterministic is None else int(outcome.deterministic),
        )
        with self._transaction():
            for table in RUN_TABLES:
                self.conn.execute(
                    f"DELETE FROM {table} WHERE problem = ? AND algorithm = ? AND run = ?", key
                )
            marks = ",".join("?" * len(row))
            self.conn.execute(f"INSERT INTO runs ({columns}) VALUES ({marks})", row)
            self.conn.executemany(
                "INSERT INTO fronts VALUES (?,?,?,?,?,?,?)",
                [
                    (*key, i, float(F[i, 0]), float(F[i, 1]), X[i].tobytes())
                    for i in range(F.shape[0])
                ],
            )
            self.conn.executemany(
                "INSERT INTO history (problem, algorithm, run, generation, n_evals, hv, "
                "front_size, info, cpu_time) VALUES (?,?,?,?,?,?,?,?,?)",
                [
                    (
                        *key,
                        g["generation"],
                        g["n_evals"],
                        _nan_to_none(g["hv"]),
                        g["front_size"],
                        json.dumps(g["info"], sort_keys=True),
                        _nan_to_none(g.get("cpu_time")),
                    )
                    for g in outcome.history
                ],
            )
            self._write_values(key, outcome.values, reference=False)
            if reference_values is not None:
                self._write_values(key, reference_values, reference=True)

    def _write_values(self, key, values: Mapping[str, float], *, reference: bool) -> None:
        self.conn.executemany(
            "INSERT OR REPLACE INTO run_values VALUES (?,?,?,?,?,?)",
            [
                (key[0], key[1], int(key[2]), str(name), _nan_to_none(value), int(reference))
                for name, value in values.items()
            ],
        )

    # -- reference fronts ------------------------------------------------------
    def reference_configs(self) -> dict[str, dict]:
        """Per problem label, the provider configuration its stored reference was computed with."""
        rows = self.conn.execute("SELECT problem, config FROM reference_problems").fetchall()
        return {problem: json.loads(config) for problem, config in rows}

    def reference(self, problem: str) -> tuple[np.ndarray, float] | None:
        """``(F, hv)`` of the stored reference front of ``problem``, or None."""
        row = self.conn.execute(
            "SELECT hv FROM reference_problems WHERE problem = ?", (problem,)
        ).fetchone()
        if row is None:
            return None
        points = self.conn.execute(
            "SELECT f1, f2 FROM reference_fronts WHERE problem = ? ORDER BY point", (problem,)
        ).fetchall()
        return np.asarray(points, dtype=np.float64).reshape(-1, 2), float(row[0])

    def set_reference(
        self, problem: str, config: Mapping[str, Any], X, F, hv: float, computed_at: str
    ) -> None:
        """Replace the reference front of ``problem`` (and forget its runs' indicators)."""
        F = np.asarray(F, dtype=np.float64).reshape(-1, 2)
        if X is not None and F.shape[0]:
            X = np.asarray(X, dtype=np.float64).reshape(F.shape[0], -1)
        else:
            X = None
        with self._transaction():
            self._delete_reference(problem)
            self.conn.execute(
                "INSERT INTO reference_problems VALUES (?,?,?,?,?,?)",
                (
                    problem,
                    config["provider"],
                    json.dumps(dict(config), sort_keys=True),
                    int(F.shape[0]),
                    float(hv),
                    computed_at,
                ),
            )
            self.conn.executemany(
                "INSERT INTO reference_fronts VALUES (?,?,?,?,?,?)",
                [
                    (
                        problem,
                        config["provider"],
                        i,
                        float(F[i, 0]),
                        float(F[i, 1]),
                        None if X is None else X[i].tobytes(),
                    )
                    for i in range(F.shape[0])
                ],
            )

    def delete_references(self, problems=None) -> None:
        """Forget the reference fronts (of ``problems``, else all) and indicators against them."""
        if problems is None:
            problems = [
                row[0]
                for row in self.conn.execute(
                    "SELECT problem FROM reference_problems"
                    " UNION SELECT problem FROM run_values WHERE reference = 1"
                )
            ]
        with self._transaction():
            for problem in problems:
                self._delete_reference(problem)

    def _delete_reference(self, problem: str) -> None:
        for table in ("reference_problems", "reference_fronts"):
            self.conn.execute(f"DELETE FROM {table} WHERE problem = ?", (problem,))
        self.conn.execute("DELETE FROM run_values WHERE problem = ? AND reference = 1", (problem,))

    def ok_fronts(self, problem: str, *, missing_indicators: bool = False):
        """``{(algorithm, run): F}`` of the successful runs of ``problem``.

        With ``missing_indicators``, only of the runs that have no value
        against the reference front yet. An empty front is an array of shape (0, 2).
        """
        extra = (
            (
                " AND NOT EXISTS (SELECT 1 FROM run_values i WHERE i.problem = r.problem"
                " AND i.algorithm = r.algorithm AND i.run = r.run AND i.reference = 1)"
            )
            if missing_indicators
            else ""
        )
        runs = self.conn.execute(
            f"SELECT r.algorithm, r.run FROM runs r WHERE r.problem = ? AND r.status = 'ok'{extra}"
            " ORDER BY r.algorithm, r.run",
            (problem,),
        ).fetchall()
        fronts: dict[tuple[str, int], list[tuple[float, float]]] = {
            (a, int(r)): [] for a, r in runs
        }
        rows = self.conn.execute(
            "SELECT algorithm, run, f1, f2 FROM fronts WHERE problem = ? "
            "ORDER BY algorithm, run, point",
            (problem,),
        )
        for a, r, f1, f2 in rows:
            points = fronts.get((a, int(r)))
            if points is not None:
                points.append((f1, f2))
        return {
            key: np.asarray(points, dtype=np.float64).reshape(-1, 2)
            for key, points in fronts.items()
        }

    def union_points(self, problem: str) -> tuple[np.ndarray, np.ndarray]:
        """``(X, F)``: every point of every successful run's final front of ``problem``."""
        rows = self.conn.execute(
            "SELECT f.f1, f.f2, f.x FROM fronts f JOIN runs r ON r.problem = f.problem "
            "AND r.algorithm = f.algorithm AND r.run = f.run "
            "WHERE f.problem = ? AND r.status = 'ok' ORDER BY f.algorithm, f.run, f.point",
            (problem,),
        ).fetchall()
        F = np.asarray([(f1, f2) for f1, f2, _ in rows], dtype=np.float64).reshape(-1, 2)
        vectors = [np.frombuffer(blob, dtype=np.float64) for _, _, blob in rows]
        X = np.stack(vectors) if vectors else np.empty((0, 0))
        return X, F

    def set_indicators(self, rows) -> None:
        """Write ``(problem, algorithm, run, {indicator: value})`` rows of values against the
        reference front, in one transaction."""
        with self._transaction():
            for p, a, r, values in rows:
                self._write_values((p, a, r), values, reference=True)

    # -- plumbing --------------------------------------------------------------
    def _transaction(self):
        return _Transaction(self.conn)

    def close(self) -> None:
        self.conn.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class _Transaction:
    def __init__(self, conn: sqlite3.Connection):
        self.conn = conn

    def __enter__(self):
        self.conn.execute("BEGIN IMMEDIATE")
        return self.conn

    def __exit__(self, exc_type, exc, tb):
        self.conn.execute("COMMIT" if exc_type is None else "ROLLBACK")
        return False


# -- faults and the lock ---------------------------------------------------------


class StoreError(PathbenchError):
    """The store cannot be read or written; the message says which file and what to do."""


def store_error(path: Path, exc: BaseException) -> StoreError:
    """A :class:`StoreError` for an SQLite or OS error met on the store at ``path``."""
    text = str(exc).strip() or type(exc).__name__
    lowered = text.lower()
    if (isinstance(exc, OSError) and exc.errno == errno.ENOSPC) or "full" in lowered:
        return StoreError(
            f"{path}: cannot be written, the disk is full ({text}); free some space and run "
            "the same command again: every run recorded so far is kept and only the rest run"
        )
    if "disk i/o error" in lowered:
        return StoreError(
            f"{path}: cannot be written ({text}: the disk is full, over a quota or failing); "
            "free some space or mend the disk and run the same command again: every run "
            "recorded so far is kept and only the rest run"
        )
    if "not a database" in lowered or "malformed" in lowered or "corrupt" in lowered:
        return StoreError(
            f"{path}: is not a readable results store ({text}); it was left as it is. "
            "Move it aside (or run again with --fresh, which moves it into "
            "previous-<time>/), or choose another --out folder"
        )
    if (
        "readonly" in lowered
        or "read-only" in lowered
        or "unable to open" in lowered
        or (isinstance(exc, PermissionError))
    ):
        return StoreError(
            f"{path}: cannot be written ({text}); check the permissions of the file and of "
            "its folder, or choose another --out folder (pathbench report only reads it)"
        )
    return StoreError(f"{path}: the results store failed ({text}); it was left as it is")


class StoreBusy(PathbenchError):
    """Another runner holds the store of this output folder."""


class StoreLock:
    """An exclusive lock on an output folder's store, held while a runner writes to it.

    The lock is an advisory ``flock`` on ``results.sqlite.lock``, whose text
    says who holds it (pid, host, since when). The kernel releases it when
    its process ends in any way, so the lock of a dead runner is simply taken
    over; the file itself stays. On a system without ``fcntl`` no lock is
    taken.
    """

    def __init__(self, out_dir: str | Path):
        self.path = Path(out_dir) / LOCK_NAME
        self.fd: int | None = None

    def holder(self) -> dict[str, Any]:
        """What the lock file says about its holder (empty when it says nothing)."""
        try:
            return json.loads(self.path.read_text() or "{}")
        except (OSError, ValueError):
            return {}

    def acquire(self) -> StoreLock:
        try:
            import fcntl
        except ImportError:  # not POSIX
            return self
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise store_error(self.path.parent / STORE_NAME, exc) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            os.close(fd)
            if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise store_error(self.path, exc) from None
            who = self.holder()
            by = (
                f"pid {who.get('pid', '?')} on {who.get('host', '?')}, "
                f"since {who.get('since', '?')}"
                if who
                else "a process that has not said who it is yet"
            )
            raise StoreBusy(
                f"{self.path.parent / STORE_NAME} is being written by another pathbench run "
                f"({by}); wait for it to end (or stop it), or choose another --out folder"
            ) from None
        self.fd = fd
        since = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
        text = json.dumps({"pid": os.getpid(), "host": socket.gethostname(), "since": since})
        try:
            os.ftruncate(fd, 0)
            os.pwrite(fd, text.encode(), 0)
        except OSError:  # who holds it is a courtesy: the lock itself is held
            pass
        return self

    def release(self) -> None:
        if self.fd is None:
            return
        try:
            os.ftruncate(self.fd, 0)
        except OSError:
            pass
        os.close(self.fd)  # closing drops the flock
        self.fd = None

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()
