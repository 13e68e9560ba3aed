"""The store's CPU times and declarations (schema 4), and stores written before them."""

from __future__ import annotations

import json
import sqlite3

import numpy as np
import pandas as pd
import pytest
from helpers import TOY_STUDY, copy_workspace, write

from pathbench.study import run_study
from pathbench.study.results import load_results
from pathbench.study.store import SCHEMA4_COLUMNS, STORE_NAME, Store


@pytest.fixture(scope="module")
def study_out(tmp_path_factory):
    workspace = copy_workspace(tmp_path_factory, "cpu")
    folder = tmp_path_factory.mktemp("cpu-study")
    study = write(folder, TOY_STUDY)
    run_study(study, out=folder / "out", workers=1, workspace=workspace, quiet=True)
    return folder / "out"


def _as_schema3(out):
    """The store with the columns and meta keys of schema 4 taken away."""
    with sqlite3.connect(out / STORE_NAME) as conn:
        for table, columns in SCHEMA4_COLUMNS.items():
            for name, _ in columns:
                conn.execute(f"ALTER TABLE {table} DROP COLUMN {name}")
        conn.execute("DELETE FROM meta WHERE key IN ('machines', 'declarations')")
        conn.execute("UPDATE meta SET value = '3' WHERE key = 'schema_version'")


def test_runs_and_generations_store_their_cpu_time(study_out):
    results = load_results(study_out)
    runs, history = results.runs, results.history
    assert (runs["cpu_time"] > 0).all() and (runs["cpu_time"] <= runs["wall_time"] + 0.05).all()
    assert set(runs["cost_unit"]) == {"problem evaluations"}
    assert not runs["deterministic"].any() and runs["deterministic"].dtype == "boolean"
    last = history.groupby(["problem", "algorithm", "run"])["cpu_time"].max()
    merged = runs.set_index(["problem", "algorithm", "run"])["cpu_time"]
    assert (last <= merged.loc[last.index] + 1e-9).all()
    assert (history["cpu_time"] >= 0).all()
    assert len(results.machines) == 1 and results.cpu_time_recorded


def test_a_store_without_cpu_times_reads_as_before(study_out, tmp_path):
    """A store of schema 3 reads with NaN CPU times, no units, no flags and no machine;
    its tidy frame is that of the new store; a Store opening it adds the columns."""
    import shutil

    old = tmp_path / "old"
    shutil.copytree(study_out, old)
    _as_schema3(old)
    new, before = load_results(study_out), load_results(old)
    assert before.runs["cpu_time"].isna().all() and before.history["cpu_time"].isna().all()
    assert before.runs["cost_unit"].isna().all() and before.runs["deterministic"].isna().all()
    assert before.machines == [] and before.declarations == {} and not before.cpu_time_recorded
    pd.testing.assert_frame_equal(before.tidy(), new.tidy())
    same = ["problem", "algorithm", "run", "status", "n_evals", "hv", "budget_value"]
    pd.testing.assert_frame_equal(before.runs[same], new.runs[same])
    Store(old / STORE_NAME).close()  # migrates: the columns come back, NULL
    with sqlite3.connect(old / STORE_NAME) as conn:
        columns = [row[1] for row in conn.execute("PRAGMA table_info(runs)")]
        version = json.loads(
            conn.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()[0]
        )
    assert {"cpu_time", "cost_unit", "deterministic"} <= set(columns) and version == 4
    after = load_results(old)
    assert after.runs["cpu_time"].isna().all()
    pd.testing.assert_frame_equal(after.tidy(), new.tidy())


def test_a_seconds_budget_is_stored_as_a_float(tmp_path_factory, tmp_path):
    workspace = copy_workspace(tmp_path_factory, "seconds")
    study = write(
        tmp_path,
        TOY_STUDY.replace("budget = { generations = 4 }", "budget = { seconds = 0.02 }"),
    )
    run_study(study, out=tmp_path / "out", workers=1, workspace=workspace, quiet=True, runs=1)
    runs = load_results(tmp_path / "out").runs
    search = runs[runs["algorithm"] == "search"]
    assert set(search["budget_kind"]) == {"seconds"} and runs["budget_value"].dtype == float
    np.testing.assert_array_equal(search["budget_value"], 0.02)
    assert (search["cpu_time"] >= 0.02).all()
