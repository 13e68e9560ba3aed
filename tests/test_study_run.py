"""Running studies: parallel equals serial, failures are recorded, resume and refusal."""

from __future__ import annotations

import argparse
import sqlite3
import time

import numpy as np
import pandas as pd
import pytest
from helpers import TOY_STUDY as STUDY
from helpers import copy_workspace, write

from pathbench.study import load_results, run_study
from pathbench.study.cli import add_run_arguments, run_command
from pathbench.study.runner import ConfigurationChanged

# Slow: studies run in worker processes and on Dask (skipped by `pytest -m "not slow"`).
pytestmark = pytest.mark.slow

FLAKY = """
name = "flaky"
runs = 2
timeout = 3
[problems.toy]
[algorithms.good]
name = "search"
[algorithms.raises]
name = "search"
mode = "raise"
[algorithms.nan]
name = "search"
mode = "nan"
[algorithms.hangs]
name = "search"
mode = "hang"
[indicators.hv]
ref = [4.0, 4.0]
"""


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    return copy_workspace(tmp_path_factory, "study")


def comparable(results):
    """The numbers of a study that must not depend on how it was run."""
    runs = results.runs.drop(columns=["wall_time", "cpu_time", "finished_at", "versions"])
    history = results.history.drop(columns=["cpu_time"])
    fronts = results.fronts.assign(x=[x.tobytes() for x in results.fronts["x"]])
    return runs, fronts, history


def assert_same_results(a, b):
    for left, right in zip(comparable(a), comparable(b), strict=True):
        pd.testing.assert_frame_equal(left, right, check_exact=True)


@pytest.fixture(scope="module")
def serial(workspace, tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    study = write(out, STUDY)
    run = run_study(study, out=out / "results", workers=1, workspace=workspace, quiet=True)
    assert run.complete and run.counts == {"ok": 12}
    return load_results(out / "results")


def test_results_follow_the_contract(serial):
    runs = serial.runs
    assert len(runs) == 12 and set(runs["status"]) == {"ok"}
    assert set(runs["problem"]) == {"toy", "toy-shift"} and set(runs["algorithm"]) == {
        "search",
        "big",
    }
    big = runs[runs["algorithm"] == "big"]
    assert set(big["budget_kind"]) == {"evaluations"} and set(big["n_evals"]) == {64}
    assert set(runs.loc[runs["algorithm"] == "search", "n_generations"]) == {4}
    assert (runs["seed"].nunique() == 12) and runs["error"].isna().all()
    for _, row in runs.iterrows():
        X, F = serial.front(row["problem"], row["algorithm"], row["run"])
        assert F.shape == (row["front_size"], 2) and X.shape == (row["front_size"], 3)
        from pathbench.indicators import hypervolume

        assert hypervolume(F, [4.0, 4.0]) == row["hv"]
    hist = serial.history
    assert {"generation", "n_evals", "hv", "front_size", "archive"} <= set(hist.columns)
    assert len(hist) == 12 * 4
    last = hist.sort_values("generation").groupby(["problem", "algorithm", "run"]).tail(1)
    merged = last.merge(runs, on=["problem", "algorithm", "run"], suffixes=("_h", ""))
    np.testing.assert_array_equal(merged["hv_h"], merged["hv"])
    tidy = serial.tidy()
    assert set(tidy["indicator"]) == {"hv", "spacing", "front_size", "n_evals", "wall_time"}
    assert (runs["cpu_time"] > 0).all() and runs["cost_unit"].notna().all()
    assert hist["cpu_time"].notna().all()
    assert len(tidy) == 12 * 5
    best = serial.best_run("toy", "search")
    toy = runs[(runs["problem"] == "toy") & (runs["algorithm"] == "search")]
    assert toy.loc[toy["hv"].idxmax(), "run"] == best
    assert serial.problem("toy-shift").shift == 0.2
    assert serial.study.algorithms[1].params == {"pop_size": 16}


def test_two_workers_give_the_same_results_as_one(serial, workspace, tmp_path):
    study = write(tmp_path, STUDY)
    run_study(study, out=tmp_path / "r", workers=2, workspace=workspace, quiet=True)
    assert_same_results(serial, load_results(tmp_path / "r"))


@pytest.mark.slow
def test_dask_cluster_gives_the_same_results(serial, workspace, tmp_path):
    distributed = pytest.importorskip("distributed")
    import dask

    study = write(tmp_path, STUDY)
    # Worker processes start slowly on a loaded two-core machine; the default
    # 30 s connection timeout is not what this test is about.
    patience = {
        "distributed.comm.timeouts.connect": "180s",
        "distributed.comm.timeouts.tcp": "180s",
    }
    with (
        dask.config.set(patience),
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
    ):
        run = run_study(
            study,
            out=tmp_path / "r",
            executor="dask",
            scheduler=cluster.scheduler_address,
            workspace=workspace,
            quiet=True,
        )
    assert run.complete
    assert_same_results(serial, load_results(tmp_path / "r"))


def test_failures_are_recorded_and_the_study_completes(workspace, tmp_path, capsys):
    study = write(tmp_path, FLAKY)
    parser = argparse.ArgumentParser()
    add_run_arguments(parser)
    args = parser.parse_args(
        [
            str(study),
            "--out",
            str(tmp_path / "r"),
            "--workers",
            "2",
            "--workspace",
            str(workspace),
            "--quiet",
        ]
    )
    assert run_command(args) == 1
    err = capsys.readouterr().err
    assert "2 failed" not in err and "4 failed" in err and "2 timed out" in err
    runs = load_results(tmp_path / "r").runs.set_index(["algorithm", "run"])
    assert set(runs.loc["good", "status"]) == {"ok"}
    assert set(runs.loc["hangs", "status"]) == {"timeout"}
    assert all("timed out after 3 s" in e for e in runs.loc["hangs", "error"])
    assert set(runs.loc["raises", "status"]) == {"failed"}
    assert all(
        "RuntimeError: flaky search gave up on purpose" in e for e in runs.loc["raises", "error"]
    )
    assert all("Traceback" in e for e in runs.loc["raises", "error"])
    assert set(runs.loc["nan", "status"]) == {"failed"}
    assert all("non-finite objectives" in e for e in runs.loc["nan", "error"])
    assert runs.loc[["raises", "nan", "hangs"], "hv"].isna().all()

    # Resuming runs nothing again; --retry-failed runs the six that failed again.
    assert run_command(args) == 1
    assert "0 run now" in capsys.readouterr().err


def test_resume_skips_finished_runs_and_extends(serial, workspace, tmp_path):
    study = write(tmp_path, STUDY)
    first = run_study(study, out=tmp_path / "r", runs=1, workers=1, workspace=workspace, quiet=True)
    assert (first.done, first.total) == (4, 4)
    second = run_study(study, out=tmp_path / "r", workers=1, workspace=workspace, quiet=True)
    assert (second.done, second.skipped, second.total) == (8, 4, 12)
    again = run_study(study, out=tmp_path / "r", workers=1, workspace=workspace, quiet=True)
    assert again.done == 0 and again.complete
    assert_same_results(serial, load_results(tmp_path / "r"))


def test_changed_study_is_refused_with_what_changed_and_fresh_starts_anew(workspace, tmp_path):
    study = write(tmp_path, STUDY.replace("runs = 3", "runs = 1"))
    run_study(study, out=tmp_path / "r", workers=1, workspace=workspace, quiet=True)
    write(tmp_path, STUDY.replace("runs = 3", "runs = 1").replace("shift = 0.2", "shift = 0.3"))
    with pytest.raises(ConfigurationChanged) as info:
        run_study(study, out=tmp_path / "r", workers=1, workspace=workspace, quiet=True)
    assert "problems.toy-shift.overrides.shift: 0.2 -> 0.3" in str(info.value)
    assert "--fresh" in str(info.value)
    run = run_study(
        study, out=tmp_path / "r", workers=1, workspace=workspace, quiet=True, fresh=True
    )
    assert run.done == 4 and run.moved_aside is not None
    assert (run.moved_aside / "results.sqlite").is_file()
    assert (run.moved_aside / "study.toml").read_text() != study.read_text()
    assert load_results(tmp_path / "r").problem("toy-shift").shift == 0.3


def test_store_has_no_duplicates_and_wal_mode(serial):
    conn = sqlite3.connect(serial.directory / "results.sqlite")
    try:
        assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
        with pytest.raises(sqlite3.IntegrityError):
            conn.execute("INSERT INTO runs SELECT * FROM runs LIMIT 1")
    finally:
        conn.close()


def test_isolated_job_matches_in_process_and_is_killed_past_its_timeout(workspace, tmp_path):
    """The child-interpreter path that Dask uses for timeouts gives the same outcome."""
    from pathbench.study.jobs import execute_job, execute_job_isolated, make_jobs
    from pathbench.study.spec import load_study

    spec = load_study(write(tmp_path, FLAKY), workspace=workspace)
    jobs = {job.algorithm: job for job in make_jobs(spec, runs=1, workspace=str(workspace))}
    here, there = execute_job(jobs["good"]), execute_job_isolated(jobs["good"], 60.0)
    assert there.status == "ok" and there.values["hv"] == here.values["hv"]
    assert there.F.tobytes() == here.F.tobytes()
    start = time.monotonic()
    hung = execute_job_isolated(jobs["hangs"], 0.5)
    assert hung.status == "timeout" and "timed out after 0.5 s" in hung.error
    assert time.monotonic() - start < 10
