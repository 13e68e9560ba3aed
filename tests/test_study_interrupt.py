"""A study killed or interrupted mid-way resumes with no lost and no duplicated run."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from helpers import copy_workspace, default_sigint, write

from pathbench.study import load_results, run_study

# Slow: it interrupts real study processes with signals (skipped by `pytest -m "not slow"`).
pytestmark = pytest.mark.slow

RUNS = 16

STUDY = f"""
name = "slow"
runs = {RUNS}
seed = 3
budget = {{ generations = 4 }}
[problems.toy]
[algorithms.search]
delay = 0.03
[indicators.hv]
ref = [4.0, 4.0]
"""


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    base = copy_workspace(tmp_path_factory, "interrupt").parent
    study = write(base, STUDY, "slow.toml")
    run_study(study, out=base / "reference", workers=1, workspace=base / "ws", quiet=True)
    return base, study, load_results(base / "reference")


def start(base: Path, study: Path, out: Path) -> subprocess.Popen:
    env = {k: v for k, v in os.environ.items() if k != "PATHBENCH_WORKSPACE"}
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "pathbench.cli",
            "run",
            str(study),
            "--out",
            str(out),
            "--workers",
            "2",
            "--workspace",
            str(base / "ws"),
            "--quiet",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=env,
        cwd=base,
        preexec_fn=default_sigint,
    )


def committed(out: Path) -> int:
    path = out / "results.sqlite"
    if not path.exists():
        return 0
    conn = sqlite3.connect(path, timeout=10)
    try:
        return conn.execute("SELECT count(*) FROM runs").fetchone()[0]
    except sqlite3.OperationalError:  # the tables are not there yet
        return 0
    finally:
        conn.close()


def wait_for(proc: subprocess.Popen, out: Path, n: int, limit: float = 30.0) -> int:
    deadline = time.monotonic() + limit
    while time.monotonic() < deadline:
        done = committed(out)
        if done >= n:
            return done
        if proc.poll() is not None:
            pytest.fail(f"the runner exited early: {proc.communicate()[1].decode()}")
        time.sleep(0.02)
    proc.kill()
    pytest.fail(f"fewer than {n} runs committed after {limit} s")


def same(a, b) -> None:
    drop = ["wall_time", "cpu_time", "finished_at", "versions"]
    pd.testing.assert_frame_equal(a.runs.drop(columns=drop), b.runs.drop(columns=drop))
    pd.testing.assert_frame_equal(
        a.history.drop(columns="cpu_time"), b.history.drop(columns="cpu_time")
    )
    pd.testing.assert_frame_equal(
        a.fronts.assign(x=[x.tobytes() for x in a.fronts["x"]]),
        b.fronts.assign(x=[x.tobytes() for x in b.fronts["x"]]),
    )


def test_sigkill_then_resume_loses_and_duplicates_nothing(setup):
    base, study, reference = setup
    out = base / "killed"
    proc = start(base, study, out)
    wait_for(proc, out, 3)
    proc.send_signal(signal.SIGKILL)
    proc.communicate()
    partial = committed(out)
    assert 3 <= partial < RUNS
    again = start(base, study, out)
    _, err = again.communicate(timeout=60)
    assert again.returncode == 0, err.decode()
    assert f"{RUNS - partial} run now" in err.decode() or committed(out) == RUNS
    results = load_results(out)
    assert len(results.runs) == RUNS and not results.runs.duplicated(["run"]).any()
    same(reference, results)


def test_sigint_keeps_finished_runs_and_reading_while_writing_works(setup):
    base, study, reference = setup
    out = base / "interrupted"
    proc = start(base, study, out)
    wait_for(proc, out, 1)
    reads = 0
    while committed(out) < 5 and proc.poll() is None:
        results = load_results(out)  # while the runner writes
        ok = results.runs[results.runs["status"] == "ok"]
        sizes = results.fronts.groupby("run").size().reindex(ok["run"], fill_value=0)
        assert sizes.tolist() == ok["front_size"].tolist()
        generations = results.history.groupby("run").size().reindex(ok["run"], fill_value=0)
        assert generations.tolist() == ok["n_generations"].tolist()
        reads += 1
    assert reads >= 1
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err.decode()
    assert "interrupted" in err.decode()
    kept = committed(out)
    assert kept >= 5
    again = start(base, study, out)
    _, err = again.communicate(timeout=60)
    assert again.returncode == 0, err.decode()
    assert f"{kept} already done" in err.decode()
    assert "next: pathbench report" in err.decode()
    same(reference, load_results(out))
