"""Studies that are fair to every run: timeouts on the run's own clock, censored timeouts,
deterministic algorithms run once, and the machine recorded."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from helpers import copy_workspace, write

from pathbench.study import run_study
from pathbench.study.results import load_machines, load_results

# Slow: studies run in worker processes, on a loaded machine (skipped by `pytest -m "not slow"`).
pytestmark = pytest.mark.slow

# A random search built by a factory that imports a module sleeping 2 s: the import
# happens when a worker builds the algorithm for its first run, before the run starts.
LAZY = '''
"""An algorithm whose class lives in a module that takes 2 s to import."""

import importlib


def build(**params):
    return importlib.import_module(__package__ + "._heavy").Quick(**params)


def register(registry):
    registry.add_algorithm("lazy", build, description="Random search behind a slow import.")
'''

HEAVY = '''
"""Imported by lazy.py when the algorithm is built."""

import time

import numpy as np

from pathbench import Algorithm, Generation, RunResult
from pathbench.dominance import non_dominated

time.sleep(2)


class Quick(Algorithm):
    """Eight random points, kept if feasible and non-dominated."""

    name = "lazy"

    def _run(self, problem, *, rng, seed, budget, callback):
        X = problem.xl + rng.random((8, problem.n_var)) * (problem.xu - problem.xl)
        ev = problem.evaluate(X)
        X, F = X[ev.feasible], ev.F[ev.feasible]
        keep = non_dominated(F)
        generation = Generation(0, problem.count, F[keep])
        callback(generation)
        return RunResult(X=X[keep], F=F[keep], history=[generation], n_generations=1)
'''

# Spins the CPU until it is stopped.
SPIN = '''
"""An algorithm that never ends, spending CPU."""

from pathbench import Algorithm


class Spin(Algorithm):
    """Spins until killed."""

    name = "spin"

    def _run(self, problem, *, rng, seed, budget, callback):
        while True:
            pass


def register(registry):
    registry.add_algorithm("spin", Spin)
'''


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    root = copy_workspace(tmp_path_factory, "fair")
    (root / "algorithms" / "lazy.py").write_text(textwrap.dedent(LAZY))
    (root / "algorithms" / "_heavy.py").write_text(textwrap.dedent(HEAVY))
    (root / "algorithms" / "spin.py").write_text(textwrap.dedent(SPIN))
    return root


@pytest.mark.slow
def test_a_slow_import_is_not_charged_to_the_runs_timeout(workspace, tmp_path):
    """The worker imports the plugin (2 s) when it builds the algorithm, before the run
    starts: a timeout of 1 s, the entry's own, counts from there."""
    study = write(
        tmp_path,
        """
name = "lazy"
runs = 2
timeout = 30
problems = ["toy"]
indicators = { hv = { ref = [4, 4] } }
[algorithms.lazy]
timeout = 1
""",
    )
    result = run_study(study, out=tmp_path / "out", workers=1, workspace=workspace, quiet=True)
    assert result.counts == {"ok": 2}, result.problems
    runs = load_results(tmp_path / "out").runs
    assert (runs["wall_time"] < 1).all() and (runs["cpu_time"] < 1).all()


def test_a_timed_out_run_is_censored_with_the_time_it_spent(workspace, tmp_path):
    """A run past its timeout is stored as "timeout" with its wall and CPU seconds, never
    as a result; the next run of the replaced worker is not charged its start."""
    study = write(
        tmp_path,
        """
name = "censored"
runs = 1
budget = { generations = 2 }
problems = ["toy"]
indicators = { hv = { ref = [4, 4] } }
[algorithms.spin]
timeout = 0.5
[algorithms.search]
timeout = 0.5
""",
    )
    result = run_study(study, out=tmp_path / "out", workers=1, workspace=workspace, quiet=True)
    assert result.counts == {"ok": 1, "timeout": 1}
    runs = load_results(tmp_path / "out").runs.set_index("algorithm")
    spin = runs.loc["spin"]
    assert spin["status"] == "timeout" and "from the start of the run" in spin["error"]
    assert spin["wall_time"] >= 0.5
    assert 0 < spin["cpu_time"] <= spin["wall_time"] + 0.05  # it spun on one core at most
    assert np.isnan(spin["hv"]) and spin["front_size"] == 0  # censored: no indicator
    assert runs.loc["search", "status"] == "ok"


@pytest.mark.slow
def test_short_runs_on_a_loaded_machine_do_not_time_out(tmp_path):
    """With two CPU-bound processes per core beside it, a study of 16 MPSO runs of 0.01 CPU
    seconds each, with a timeout of 0.5 s, records no timeout."""
    study = write(
        tmp_path,
        """
name = "loaded"
runs = 16
budget = { seconds = 0.01 }
timeout = 0.5
problems = ["paper-exp1"]
algorithms = ["mpso"]
indicators = { hv = { ref = [200.0, 2.0] } }
""",
    )
    hogs = [
        subprocess.Popen([sys.executable, "-c", "while True: pass"])
        for _ in range(2 * (os.cpu_count() or 1))
    ]
    try:
        result = run_study(study, out=tmp_path / "out", workers=2, quiet=True)
    finally:
        for hog in hogs:
            hog.kill()
            hog.wait()
    assert result.counts == {"ok": 16}, result.problems
    runs = load_results(tmp_path / "out").runs
    assert (runs["budget_kind"] == "seconds").all() and (runs["budget_value"] == 0.01).all()
    assert (runs["cpu_time"] >= 0.01).all()  # each ran to its budget


def test_a_deterministic_algorithm_runs_once_per_problem(workspace, tmp_path):
    """lattice declares deterministic = True: one run per problem whatever ``runs`` says,
    stored with its flag and unit, and read back as expected once."""
    study = write(
        tmp_path,
        """
name = "once"
runs = 3
problems = ["paper-exp1"]
indicators = { hv = { ref = [200.0, 2.0] } }
[algorithms.lattice]
levels = 11
[algorithms.mpso]
budget = { generations = 3 }
""",
    )
    first = run_study(study, out=tmp_path / "out", workers=2, quiet=True)
    assert first.total == 4 and first.counts == {"ok": 4}
    again = run_study(study, out=tmp_path / "out", workers=2, quiet=True)
    assert again.total == 4 and again.skipped == 4 and again.done == 0
    results = load_results(tmp_path / "out")
    runs = results.runs.set_index("algorithm")
    assert list(runs.loc[["lattice"], "run"]) == [0] and sorted(runs.loc["mpso", "run"]) == [
        0,
        1,
        2,
    ]
    assert (
        bool(runs.loc["lattice", "deterministic"]) and not runs.loc["mpso", "deterministic"].any()
    )
    assert runs.loc["lattice", "cost_unit"] == "front re-evaluations"
    assert set(runs.loc["mpso", "cost_unit"]) == {"problem evaluations"}
    assert results.expected_runs == {"lattice": 1}
    assert results.declarations["lattice"] == {
        "deterministic": True,
        "cost_unit": "front re-evaluations",
        "runs": 1,
    }
    assert results.declarations["mpso"]["runs"] == 3


def test_the_machine_is_recorded_for_each_invocation(workspace, tmp_path):
    """The store keeps the machine a study ran on: CPU, cores, load at start and end,
    library versions; one record per invocation that ran runs."""
    study = write(
        tmp_path,
        """
name = "machine"
runs = 1
budget = { generations = 2 }
problems = ["toy"]
algorithms = ["search"]
indicators = { hv = { ref = [4, 4] } }
""",
    )
    run_study(study, out=tmp_path / "out", workers=1, workspace=workspace, quiet=True)
    run_study(study, out=tmp_path / "out", workers=1, workspace=workspace, quiet=True, runs=2)
    machines = load_machines(tmp_path / "out")
    assert len(machines) == 2 and [m["runs"] for m in machines] == [1, 1]
    record = machines[0]
    assert record["cores"] == os.cpu_count() and record["cpu"]
    assert len(record["load_start"]) == 3 and len(record["load_end"]) == 3
    assert record["versions"]["numpy"] == np.__version__ and "numpy" in record["packages"]
    assert record["started_at"] <= record["ended_at"]
    assert load_results(tmp_path / "out").machines == machines


@pytest.mark.slow
def test_the_isolated_child_starts_the_clock_at_the_run(workspace, tmp_path):
    """The child interpreter that Dask's timeouts use imports the slow plugin (2 s) before
    its run starts, and a timeout of 1 s counts from the run; a spinning run is stopped."""
    from pathbench.study.jobs import execute_job_isolated, make_jobs
    from pathbench.study.spec import load_study

    study = """
name = "child"
runs = 1
problems = ["toy"]
algorithms = ["lazy", "spin"]
indicators = { hv = { ref = [4, 4] } }
"""
    spec = load_study(write(tmp_path, study), workspace=workspace)
    jobs = {job.algorithm: job for job in make_jobs(spec, workspace=str(workspace))}
    lazy = execute_job_isolated(jobs["lazy"], 1.0)
    assert lazy.status == "ok" and lazy.cpu_time is not None and lazy.cpu_time < 1, lazy.error
    spin = execute_job_isolated(jobs["spin"], 0.3)
    assert spin.status == "timeout" and spin.wall_time >= 0.3
    assert spin.cpu_time is not None and 0 < spin.cpu_time <= spin.wall_time + 0.05


STUCK = '''
"""An algorithm whose construction never ends in a worker process."""

import multiprocessing
import time

from pathbench import Algorithm


class Stuck(Algorithm):
    """Hangs when built in a worker."""

    name = "stuck"

    def __init__(self):
        if multiprocessing.parent_process() is not None:
            time.sleep(1000)

    def _run(self, problem, *, rng, seed, budget, callback):
        raise AssertionError("never reached")


def register(registry):
    registry.add_algorithm("stuck", Stuck)
'''


def test_a_run_that_never_starts_is_stopped(tmp_path_factory, tmp_path, monkeypatch):
    """Building a run's problem and algorithm is not charged to its timeout, but a build
    that hangs is stopped START_LIMIT seconds past it and recorded as a timeout."""
    from pathbench.study import executors

    workspace = copy_workspace(tmp_path_factory, "stuck")  # a registry of its own
    (workspace / "algorithms" / "stuck.py").write_text(textwrap.dedent(STUCK))
    monkeypatch.setattr(executors, "START_LIMIT", 0.5)
    study = write(
        tmp_path,
        """
name = "stuck"
runs = 1
timeout = 0.5
problems = ["toy"]
algorithms = ["stuck"]
indicators = { hv = { ref = [4, 4] } }
""",
    )
    result = run_study(study, out=tmp_path / "out", workers=1, workspace=workspace, quiet=True)
    assert result.counts == {"timeout": 1}
    (error,) = load_results(tmp_path / "out").runs["error"]
    assert "did not start within 1 s of its dispatch" in error
