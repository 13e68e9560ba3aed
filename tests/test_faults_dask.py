"""Losing the Dask scheduler mid-study records nothing for the runs it left undone: the
same command, on any executor, does them."""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from helpers import copy_workspace, write
from test_study_interrupt import committed

from pathbench.study import load_results
from pathbench.study.cli import add_run_arguments, run_command

# Slow: it starts Dask schedulers and workers (skipped by `pytest -m "not slow"`).
pytestmark = pytest.mark.slow

distributed = pytest.importorskip("distributed")

RUNS = 8
STUDY = f"""
name = "lost"
runs = {RUNS}
budget = {{ generations = 2 }}
[problems.toy]
[algorithms.search]
delay = 0.1
[indicators.hv]
ref = [4.0, 4.0]
"""


def dask_process(*args: str) -> subprocess.Popen:
    exe = Path(sys.executable).with_name("dask")
    return subprocess.Popen(
        [str(exe), *args, "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )


def run(workspace: Path, study: Path, out: Path, *extra: str, capsys) -> tuple[int, str]:
    parser = argparse.ArgumentParser()
    add_run_arguments(parser)
    args = parser.parse_args(
        [str(study), "--out", str(out), "--workspace", str(workspace), "--quiet", *extra]
    )
    code = run_command(args)
    return code, capsys.readouterr().err


def test_a_lost_scheduler_records_nothing_for_unfinished_runs(tmp_path_factory, capsys):
    import dask

    workspace = copy_workspace(tmp_path_factory, "dask")
    base = workspace.parent
    study, out, address_file = write(base, STUDY), base / "r", base / "scheduler.json"
    scheduler = dask_process("scheduler", "--scheduler-file", str(address_file), "--port", "0")
    worker = None
    try:
        deadline = time.monotonic() + 60
        address = None
        while address is None and time.monotonic() < deadline:
            try:
                address = json.loads(address_file.read_text())["address"]
            except (OSError, ValueError, KeyError):  # not there, or not fully written yet
                time.sleep(0.05)
        assert address is not None, "the scheduler did not start"
        worker = dask_process("worker", address, "--nthreads", "1", "--death-timeout", "10")

        def kill_scheduler_after_two_runs():
            while committed(out) < 2 and time.monotonic() < deadline:
                time.sleep(0.02)
            scheduler.kill()

        killer = threading.Thread(target=kill_scheduler_after_two_runs, daemon=True)
        killer.start()
        with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):
            code, err = run(
                workspace, study, out, "--executor", "dask", "--scheduler", address, capsys=capsys
            )
        killer.join(5)
    finally:
        for process in (scheduler, worker):
            if process is not None:
                process.kill()
                process.wait(10)
    assert code == 1, err
    assert f"lost the Dask scheduler at {address}" in err and "Traceback" not in err
    kept = load_results(out).runs
    assert 2 <= len(kept) < RUNS and set(kept["status"]) == {"ok"}, kept[["run", "status"]]
    code, err = run(workspace, study, out, "--workers", "2", capsys=capsys)
    assert code == 0, err
    assert f"{RUNS - len(kept)} run now" in err
    again = load_results(out).runs
    assert len(again) == RUNS and set(again["status"]) == {"ok"}
    assert os.path.exists(out / "results.sqlite")
