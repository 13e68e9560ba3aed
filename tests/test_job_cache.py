"""A worker builds each problem definition once: the same runs, fewer builds."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from helpers import write

from pathbench.registry import get_registry
from pathbench.study import jobs
from pathbench.study.spec import load_study

ROOT = Path(__file__).resolve().parents[1]

STUDY = """
name = "cache"
runs = 2
seed = 3
budget = { generations = 15 }
[problems.exp1]
name = "paper-exp1"
[problems.exp1-19]
name = "paper-exp1"
lines = 19
[algorithms.mpso]
swarm_size = 10
[algorithms.nsga2]
pop_size = 10
[indicators.hv]
ref = [200.0, 2.0]
"""


@pytest.fixture
def study_jobs(tmp_path):
    spec = load_study(write(tmp_path, STUDY), workspace=ROOT)
    return jobs.make_jobs(spec, workspace=str(ROOT))


@pytest.fixture(autouse=True)
def empty_cache():
    jobs._PROBLEMS.clear()
    yield
    jobs._PROBLEMS.clear()


def test_each_problem_definition_is_built_once_and_runs_are_unchanged(study_jobs, monkeypatch):
    """Eight jobs on two definitions build two problems, and every outcome equals the one
    of a job that built its problem afresh."""
    registry = get_registry(str(ROOT))
    built = []
    load = registry.load_problem

    def counting(name, **overrides):
        built.append((name, overrides))
        return load(name, **overrides)

    monkeypatch.setattr(type(registry), "load_problem", lambda self, n, **o: counting(n, **o))
    cached = [jobs.execute_job(job) for job in study_jobs]
    assert len(study_jobs) == 8 and all(o.status == "ok" for o in cached)
    assert built == [("paper-exp1", {}), ("paper-exp1", {"lines": 19})]
    for job, outcome in zip(study_jobs, cached, strict=True):
        jobs._PROBLEMS.clear()
        fresh = jobs.execute_job(job)
        assert fresh.F.tobytes() == outcome.F.tobytes()
        assert fresh.X.tobytes() == outcome.X.tobytes()
        assert fresh.n_evals == outcome.n_evals
        np.testing.assert_equal(fresh.values, outcome.values)  # NaN equals NaN here
    assert any(o.F.shape[0] > 0 for o in cached)  # runs with fronts to compare


def test_the_cache_keeps_the_most_recently_used_definitions(study_jobs, monkeypatch):
    monkeypatch.setattr(jobs, "PROBLEM_CACHE_SIZE", 1)
    registry = get_registry(str(ROOT))
    first, other = study_jobs[0], next(j for j in study_jobs if j.problem != study_jobs[0].problem)
    a = jobs.built_problem(first, registry)
    assert jobs.built_problem(first, registry) is a
    jobs.built_problem(other, registry)
    assert len(jobs._PROBLEMS) == 1 and jobs.built_problem(first, registry) is not a


def test_versions_are_read_once_per_process(monkeypatch):
    jobs._versions.cache_clear()
    calls = []
    real = jobs.importlib.metadata.version
    monkeypatch.setattr(jobs.importlib.metadata, "version", lambda p: calls.append(p) or real(p))
    assert jobs.versions() == jobs.versions()
    assert calls == ["numpy", "pymoo", "pathbench"]
    jobs._versions.cache_clear()
