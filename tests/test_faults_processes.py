"""A run that crashes its interpreter is recorded, never ends the runner; a runner that is
killed or terminated leaves no process behind; one runner at a time writes a store."""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from helpers import copy_workspace, write

from pathbench.study import load_results, run_study
from pathbench.study.cli import add_run_arguments, run_command
from pathbench.study.store import StoreBusy, StoreLock

# Slow: it kills and signals real runner processes (skipped by `pytest -m "not slow"`).
pytestmark = [
    pytest.mark.skipif(sys.platform != "linux", reason="reads /proc"),
    pytest.mark.slow,
]

CRASHES = """
name = "crashes"
runs = 1
[problems.toy]
[algorithms.honest]
name = "hostile"
[algorithms.exits]
name = "hostile"
mode = "exit"
[algorithms.segfaults]
name = "hostile"
mode = "segfault"
[indicators.hv]
ref = [4.0, 4.0]
"""

HANGS = """
name = "hangs"
runs = 2
[problems.toy]
[algorithms.honest]
name = "hostile"
[algorithms.hangs]
name = "hostile"
mode = "hang"
[indicators.hv]
ref = [4.0, 4.0]
"""


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    return copy_workspace(tmp_path_factory, "processes")


def test_a_crashing_run_is_recorded_with_one_worker_and_again_on_retry(workspace, tmp_path):
    # This test's own process is the runner: were a job run in it, pytest would die here.
    study = write(tmp_path, CRASHES)
    first = run_study(study, out=tmp_path / "r", workers=1, workspace=workspace, quiet=True)
    assert first.counts == {"ok": 1, "failed": 2}
    runs = load_results(tmp_path / "r").runs.set_index("algorithm")
    assert "exit code 3" in runs.loc["exits", "error"]
    assert f"exit code -{int(signal.SIGSEGV)}" in runs.loc["segfaults", "error"]
    again = run_study(
        study, out=tmp_path / "r", workers=1, workspace=workspace, quiet=True, retry_failed=True
    )
    assert (again.done, again.counts) == (2, {"ok": 1, "failed": 2})


def children() -> dict[int, int]:
    """``{pid: parent pid}`` of every live (not zombie) process, from /proc."""
    out = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        state, ppid = stat.rsplit(")", 1)[1].split()[:2]
        if state not in ("Z", "X"):
            out[int(entry.name)] = int(ppid)
    return out


def descendants(root: int) -> set[int]:
    table = children()
    found, frontier = set(), {root}
    while frontier:
        frontier = {pid for pid, ppid in table.items() if ppid in frontier} - found
        found |= frontier
    return found


def alive(pid: int) -> bool:
    return pid in children()


def start_runner(workspace: Path, study: Path, out: Path) -> subprocess.Popen:
    """The runner in a subprocess, its messages in ``<out>.err`` (a pipe would be held
    open by any process it leaves behind)."""
    env = {k: v for k, v in os.environ.items() if k != "PATHBENCH_WORKSPACE"}
    with open(f"{out}.err", "wb") as err:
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
                str(workspace),
                "--quiet",
            ],
            stdout=subprocess.DEVNULL,
            stderr=err,
            env=env,
        )


def messages(out: Path) -> str:
    return Path(f"{out}.err").read_text()


def wait_for_hung_workers(proc: subprocess.Popen, out: Path, limit: float = 60.0) -> set[int]:
    """The runner's descendants once both workers are in a hanging run (one honest run done)."""
    from test_study_interrupt import committed

    deadline = time.monotonic() + limit
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            pytest.fail(f"the runner exited early: {messages(out)}")
        family = descendants(proc.pid)
        # The forkserver and two workers at least; the honest runs are quick.
        if committed(out) >= 2 and len(family) >= 3:
            time.sleep(0.3)  # both workers are now in their hanging run
            return descendants(proc.pid)
        time.sleep(0.05)
    proc.kill()
    pytest.fail("the workers did not start")


def wait_gone(pids: set[int], limit: float = 10.0) -> set[int]:
    deadline = time.monotonic() + limit
    while time.monotonic() < deadline and any(alive(p) for p in pids):
        time.sleep(0.05)
    return {p for p in pids if alive(p)}


def test_sigkill_of_the_runner_leaves_no_process_and_its_lock_is_taken_over(
    workspace, tmp_path, capsys
):
    study = write(tmp_path, HANGS)
    out = tmp_path / "r"
    proc = start_runner(workspace, study, out)
    family = wait_for_hung_workers(proc, out)

    # A second runner on the same folder is refused, naming the first.
    parser = argparse.ArgumentParser()
    add_run_arguments(parser)
    args = parser.parse_args(
        [str(study), "--out", str(out), "--workspace", str(workspace), "--quiet"]
    )
    assert run_command(args) == 1
    err = capsys.readouterr().err
    assert f"pid {proc.pid} on " in err and "since 20" in err and "--out" in err
    with pytest.raises(StoreBusy):
        StoreLock(out).acquire()

    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    assert wait_gone(family) == set(), "processes outlived the killed runner"
    lock = StoreLock(out).acquire()  # the dead runner's lock is taken over
    try:
        assert lock.holder()["pid"] == os.getpid()
    finally:
        lock.release()


def test_sigterm_stops_like_ctrl_c_keeps_finished_runs_and_leaves_no_process(workspace, tmp_path):
    study = write(tmp_path, HANGS)
    out = tmp_path / "r"
    proc = start_runner(workspace, study, out)
    family = wait_for_hung_workers(proc, out)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=30) == 143, messages(out)
    assert "terminated" in messages(out) and "the same command resumes" in messages(out)
    assert wait_gone(family) == set(), "processes outlived the terminated runner"
    runs = load_results(out).runs
    assert set(runs["algorithm"]) == {"honest"} and set(runs["status"]) == {"ok"}


SPAWNS = """
name = "spawns"
runs = 2
[problems.toy]
[algorithms.spawns]
name = "search"
mode = "spawn"
pidfile = "{pidfile}"
[indicators.hv]
ref = [4.0, 4.0]
"""


def left_behind(pidfile: Path) -> tuple[set[int], set[int]]:
    """The pids a run wrote (its child and its grandchild), and those still alive."""
    pids = {int(p) for p in pidfile.read_text().split()}
    return pids, wait_gone(pids, limit=5.0)


def test_a_runs_child_and_grandchild_end_with_the_run(workspace, tmp_path):
    """A plugin that starts `sleep 400`, and through a shell a grandchild, leaves nothing
    running once its run is over, in the pool's workers and in the child interpreter."""
    from pathbench.study.jobs import execute_job_isolated, make_jobs
    from pathbench.study.spec import load_study

    pidfile = tmp_path / "pids"
    study = write(tmp_path, SPAWNS.format(pidfile=pidfile))
    done = run_study(study, out=tmp_path / "r", workers=1, workspace=workspace, quiet=True)
    assert done.counts == {"ok": 2}
    pids, alive_now = left_behind(pidfile)
    assert len(pids) == 4 and alive_now == set()
    # The child interpreter of the Dask executor's timeouts: the same.
    pidfile.unlink()
    spec = load_study(study, workspace=workspace)
    job = make_jobs(spec, runs=1, workspace=str(workspace))[0]
    assert execute_job_isolated(job, 60.0).status == "ok"
    pids, alive_now = left_behind(pidfile)
    assert len(pids) == 2 and alive_now == set()
