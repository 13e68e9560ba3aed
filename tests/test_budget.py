"""Budgets of three kinds, the run's CPU clock, and the study file's budget and timeout keys."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import time

import numpy as np
import pytest
from helpers import copy_workspace, write

from pathbench import Algorithm, Budget, Evaluation, Generation, Problem, RunResult, ValidationError
from pathbench.dominance import non_dominated
from pathbench.params import Boolean, Options
from pathbench.problem import CountingProblem
from pathbench.registry import discover
from pathbench.study.spec import load_study
from pathbench.testing import (
    check_algorithm_history,
    check_algorithm_seconds_budget,
    check_algorithm_seed_matters,
)


class Quadrants(Problem):
    """Two objectives on [0, 1]^2, feasible where x0 + x1 >= 0.5."""

    name = "quadrants"
    n_var, n_constr = 2, 1
    xl, xu = np.zeros(2), np.ones(2)

    def _evaluate(self, X):
        F = np.stack([X[:, 0], 1 - X[:, 0] + X[:, 1]], axis=1)
        return Evaluation(F, (0.5 - X.sum(axis=1)).reshape(-1, 1))


@pytest.fixture
def toy_problem():
    return Quadrants()


def _spin(seconds: float) -> None:
    """Spend about ``seconds`` of this process's CPU."""
    end = time.process_time() + seconds
    while time.process_time() < end:
        pass


def test_a_seconds_budget_is_a_third_kind():
    budget = Budget(seconds=0.5)
    assert (budget.kind, budget.value, str(budget)) == ("seconds", 0.5, "0.5 seconds")
    assert budget.as_dict() == {"seconds": 0.5}
    assert Budget.from_dict(budget.as_dict()) == budget
    assert Budget(seconds=2).value == 2.0 and isinstance(Budget(seconds=2).value, float)
    for kind, value in (("generations", 3), ("evaluations", 40)):
        other = Budget.from_dict({kind: value})
        assert (other.kind, other.value, other.as_dict()) == (kind, value, {kind: value})


@pytest.mark.parametrize("value", [0, -1.0, math.inf, math.nan, True, "1"])
def test_a_seconds_budget_must_be_positive_and_finite(value):
    with pytest.raises(ValueError, match="seconds must be a positive finite number"):
        Budget(seconds=value)


def test_a_budget_takes_exactly_one_kind():
    with pytest.raises(ValueError, match="exactly one of generations"):
        Budget(evaluations=10, seconds=1.0)
    with pytest.raises(ValueError, match="unknown budget kind 'second'"):
        Budget.from_dict({"second": 1.0})


def test_the_cpu_clock_agrees_with_os_times(toy_problem):
    """The clock's reading equals the CPU that os.times() sees spent in the same span,
    this process's and that of a child process it waited for."""
    counted = CountingProblem(toy_problem)
    assert counted.cpu_time() == 0.0  # not started
    before = os.times()
    counted.start_clock()
    _spin(0.2)
    code = "import time\nend = time.process_time() + 0.3\nwhile time.process_time() < end: pass"
    subprocess.run([sys.executable, "-c", code], check=True)
    reading = counted.cpu_time()
    after = os.times()
    own = (after.user - before.user) + (after.system - before.system)
    children = (after.children_user - before.children_user) + (
        after.children_system - before.children_system
    )
    assert children >= 0.25  # the child's 0.3 s are seen by the reference too
    # os.times() counts in clock ticks (10 ms): the two agree within a few of them
    assert reading == pytest.approx(own + children, abs=0.05)


def test_exhausted_reads_the_budget_of_its_kind(toy_problem):
    counted = CountingProblem(toy_problem)
    counted.start_clock()
    counted.evaluate(np.full((5, toy_problem.n_var), 0.5))
    assert Budget(evaluations=5).exhausted(counted) and not Budget(evaluations=6).exhausted(counted)
    assert Budget(generations=3).exhausted(counted, 3)
    assert not Budget(generations=3).exhausted(counted, 2)
    seconds = Budget(seconds=0.05)
    assert not seconds.exhausted(counted)
    _spin(0.06)
    assert seconds.exhausted(counted)


# -- the study file -------------------------------------------------------------------------

STUDY = """
name = "budgets"
runs = 2
budget = {{ seconds = 0.25 }}
timeout = 30
problems = ["toy"]
indicators = {{ hv = {{ ref = [4, 4] }} }}
[algorithms.search]
{search}
[algorithms.big]
name = "search"
pop_size = 16
budget = {{ evaluations = 64 }}
"""


@pytest.fixture(scope="module")
def registry(tmp_path_factory):
    return discover(copy_workspace(tmp_path_factory, "ws"), entry_points=False)


def test_a_study_takes_a_seconds_budget_and_a_timeout_per_algorithm(tmp_path, registry):
    spec = load_study(write(tmp_path, STUDY.format(search="timeout = 2.5")), registry)
    search, big = spec.algorithms
    assert search.budget == Budget(seconds=0.25) and big.budget == Budget(evaluations=64)
    assert (search.timeout, big.timeout) == (2.5, None)
    assert (spec.timeout_of("search"), spec.timeout_of("big")) == (2.5, 30.0)
    assert "timeout" not in search.params
    again = type(spec).from_normalised(spec.normalised())
    assert again.algorithms == spec.algorithms
    # a timeout is a limit, not what a run holds: the configuration hash ignores it
    plain = load_study(write(tmp_path, STUDY.format(search=""), "plain.toml"), registry)
    assert plain.config_hash() == spec.config_hash()


@pytest.mark.parametrize(
    "search, reason",
    [
        ("timeout = 0", "algorithms.search.timeout: must be a positive number of seconds"),
        ('timeout = "1"', "algorithms.search.timeout: must be a positive number of seconds"),
        ("budget = { seconds = -1 }", "algorithms.search.budget.seconds: must be a positive"),
        ("budget = { seconds = inf }", "algorithms.search.budget.seconds: must be a positive"),
        ("budget = { second = 1 }", "'seconds'"),
    ],
)
def test_bad_budgets_and_timeouts_are_named(tmp_path, registry, search, reason):
    with pytest.raises(ValidationError) as caught:
        load_study(write(tmp_path, STUDY.format(search=search)), registry)
    assert reason in str(caught.value)
    assert "study.toml" in str(caught.value) or str(tmp_path) in str(caught.value)


# -- the conformance checks of budgets and declarations ------------------------------------


class Spinner(Algorithm):
    """Random search spending a little CPU per generation; ``honours`` the seconds or not."""

    name = "spinner"
    spin = 0.01  # CPU seconds per generation
    parameter_constraints = {
        "honours": Boolean(),
        "seeded": Boolean(),
        "stamps": Options(["clock", "none", "backwards"]),
    }

    def __init__(self, *, honours: bool = True, seeded: bool = True, stamps: str = "clock"):
        self.honours, self.seeded, self.stamps = honours, seeded, stamps

    def _run(self, problem, *, rng, seed, budget, callback):
        rng = rng if self.seeded else np.random.default_rng(0)
        history, X, F = [], np.empty((0, 2)), np.empty((0, 2))
        g = 0
        while g < 40 and not (self.honours and budget.exhausted(problem, g)):
            _spin(self.spin)
            Xn = rng.random((4, 2))
            ev = problem.evaluate(Xn)
            X, F = np.vstack([X, Xn[ev.feasible]]), np.vstack([F, ev.F[ev.feasible]])
            keep = non_dominated(F)
            X, F = X[keep], F[keep]
            stamp = {"clock": problem.cpu_time(), "none": None, "backwards": 1.0 / (g + 1)}
            generation = Generation(g, problem.count, F.copy(), {}, stamp[self.stamps])
            history.append(generation)
            callback(generation)
            g += 1
        return RunResult(X=X, F=F, history=history, n_generations=g)


def test_the_seconds_check_fails_a_plugin_that_ignores_the_budget(toy_problem):
    check_algorithm_seconds_budget(Spinner(), toy_problem)
    with pytest.raises(AssertionError, match="budget is not checked each generation"):
        check_algorithm_seconds_budget(Spinner(honours=False), toy_problem)


def test_every_generation_carries_the_cpu_time_of_its_end(toy_problem):
    """A generation reported without its CPU time gets the clock's reading when it is
    reported; one that goes back in time fails the history check."""
    result = Spinner(stamps="none").run(toy_problem, seed=0, budget=Budget(generations=5))
    times = [g.cpu_time for g in result.history]
    assert all(t is not None for t in times) and times == sorted(times)
    assert 0.04 <= times[-1] <= result.cpu_time  # five generations of 0.01 s each
    check_algorithm_history(Spinner(), toy_problem)
    with pytest.raises(AssertionError, match="cpu_time must not decrease"):
        check_algorithm_history(Spinner(stamps="backwards"), toy_problem)


def test_a_deterministic_claim_is_checked_with_two_seeds(toy_problem):
    class Quick(Spinner):
        spin = 0.0

    class Claims(Quick):
        deterministic = True

    check_algorithm_seed_matters(Claims(seeded=False), toy_problem)
    with pytest.raises(AssertionError, match="declares deterministic = True"):
        check_algorithm_seed_matters(Claims(), toy_problem)
    check_algorithm_seed_matters(Quick(), toy_problem)  # not claimed: seeds differ


def test_a_run_keeps_the_heap_before_it_out_of_the_collector_and_gives_it_back():
    """During a run the objects that existed before it are frozen out of the garbage
    collector (a full collection then scans only the run's own), and after it they are
    back; a process that froze objects itself is left as it was."""
    import gc

    import pathbench

    during = []
    problem = pathbench.load_problem("paper-exp1")
    algorithm = pathbench.load_algorithm("mpso")
    assert gc.get_freeze_count() == 0
    algorithm.run(
        problem,
        seed=1,
        budget=Budget(generations=2),
        callback=lambda g: during.append(gc.get_freeze_count()),
    )
    assert during and min(during) > 0 and gc.get_freeze_count() == 0
    gc.freeze()
    try:
        mine = gc.get_freeze_count()
        during.clear()
        algorithm.run(
            problem,
            seed=1,
            budget=Budget(generations=2),
            callback=lambda g: during.append(gc.get_freeze_count()),
        )
        # Not frozen again (a count above this process's own) nor lifted (a count of 0);
        # frozen objects freed by their references meanwhile lower it.
        assert 0 < min(during) <= max(during) <= mine and 0 < gc.get_freeze_count() <= mine
    finally:
        gc.unfreeze()


def test_an_algorithms_warm_up_comes_before_the_runs_clocks(monkeypatch):
    """Algorithm.run calls the algorithm's own warm_up on the problem before it starts the
    run's clocks, so what a first run in a process loads is not charged to it."""
    import pathbench

    events: list[str] = []
    start_clock = CountingProblem.start_clock

    def watched_start_clock(self):
        events.append("clock")
        start_clock(self)

    algorithm = pathbench.load_algorithm("mpso")
    monkeypatch.setattr(CountingProblem, "start_clock", watched_start_clock)
    monkeypatch.setattr(
        type(algorithm), "warm_up", lambda self, problem: events.append(f"warm {problem.name}")
    )
    algorithm.run(pathbench.load_problem("paper-exp1"), seed=1, budget=Budget(generations=1))
    assert events[:2] == ["warm paper-exp1", "clock"]
