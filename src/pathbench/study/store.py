"""The results store: one SQLite file (WAL mode) per study output folder.

Tables: ``meta`` (the normalised study and its configuration hash), ``runs``
(one row per finished job, keyed by problem, algorithm and run), ``fronts``
(one row per point of each final front, ``x`` as a float64 blob) and
``history`` (one row per generation, algorithm info numbers as JSON). Each
run is written in one transaction, so a killed runner leaves either the
whole run or none of it.
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .jobs import Job

__all__ = ["Store", "STORE_NAME", "SCHEMA_VERSION"]

STORE_NAME = "results.sqlite"
SCHEMA_VERSION = 1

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
    hv REAL,
    spacing REAL,
    front_size INTEGER NOT NULL,
    problem_name TEXT NOT NULL,
    algorithm_name TEXT NOT NULL,
    problem_params TEXT NOT NULL,
    algorithm_params TEXT NOT NULL,
    config_hash TEXT NOT NULL,
    versions TEXT NOT NULL,
    finished_at TEXT NOT NULL,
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
    PRIMARY KEY (problem, algorithm, run, generation)
);
"""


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


class Store:
    """Writes runs to the SQLite file of a study output folder."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.conn = connect(self.path)
        self.conn.executescript(_SCHEMA)
        if self.get_meta("schema_version") is None:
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
        """(problem, algorithm, run, status, error) of the runs among ``keys`` that did not succeed."""
        rows = self.conn.execute(
            "SELECT problem, algorithm, run, status, error FROM runs WHERE status != 'ok' "
            "ORDER BY problem, algorithm, run"
        ).fetchall()
        return [row for row in rows if (row[0], row[1], int(row[2])) in keys]

    def record(self, job: Job, outcome: Mapping[str, Any]) -> None:
        """Write one finished run, its front and its history, in one transaction."""
        key = (job.problem, job.algorithm, job.run)
        X = np.asarray(outcome["X"], dtype=np.float64)
        F = np.asarray(outcome["F"], dtype=np.float64).reshape(-1, 2)
        X = X.reshape(F.shape[0], -1) if F.shape[0] else X.reshape(0, 0)
        with self._transaction():
            for table in ("runs", "fronts", "history"):
                self.conn.execute(
                    f"DELETE FROM {table} WHERE problem = ? AND algorithm = ? AND run = ?", key
                )
            self.conn.execute(
                "INSERT INTO runs VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
                (
                    *key,
                    int(job.seed),
                    outcome["status"],
                    outcome["error"],
                    outcome["n_evals"],
                    outcome["n_generations"],
                    _nan_to_none(outcome["wall_time"]),
                    outcome["budget_kind"],
                    outcome["budget_value"],
                    _nan_to_none(outcome["hv"]),
                    _nan_to_none(outcome["spacing"]),
                    int(outcome["front_size"]),
                    job.problem_name,
                    job.algorithm_name,
                    json.dumps(dict(job.problem_overrides), sort_keys=True),
                    json.dumps(dict(job.algorithm_params), sort_keys=True),
                    job.config_hash,
                    json.dumps(outcome["versions"], sort_keys=True),
                    outcome["finished_at"],
                ),
            )
            self.conn.executemany(
                "INSERT INTO fronts VALUES (?,?,?,?,?,?,?)",
                [
                    (*key, i, float(F[i, 0]), float(F[i, 1]), X[i].tobytes())
                    for i in range(F.shape[0])
                ],
            )
            self.conn.executemany(
                "INSERT INTO history VALUES (?,?,?,?,?,?,?,?)",
                [
                    (
                        *key,
                        g["generation"],
                        g["n_evals"],
                        _nan_to_none(g["hv"]),
                        g["front_size"],
                        json.dumps(g["info"], sort_keys=True),
                    )
                    for g in outcome["history"]
                ],
            )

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
