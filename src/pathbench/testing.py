"""Conformance checks that every problem and every algorithm plugin must pass.

Two ways to use them:

* call :func:`check_problem` / :func:`check_algorithm` directly (each raises
  ``AssertionError`` with the reason on the first failed check);
* subclass :class:`ProblemConformance` / :class:`AlgorithmConformance` in a
  test module and provide the fixtures they leave abstract (``problem``;
  ``algorithm_entry`` and ``conformance_problem``), so that every plugin found
  by the registry is tested by the same suite without anyone keeping a list.

A plugin that is known to fail a check declares it on itself, as a mapping
``conformance_xfail = {"check_name": "reason"}`` on its class; the suite then
marks that check as an expected failure.

The parameters of an algorithm are checked from its declarations
(:func:`check_algorithm_parameters`): every parameter its constructor takes
(read from the signature) must be declared in ``parameter_constraints``,
every default must satisfy its declaration, and every value the declaration
derives as invalid (:meth:`pathbench.params.Constraint.invalid_examples`)
must be refused, by building the plugin by name, with a ValidationError
whose reasons name the parameter.
"""

from __future__ import annotations

import inspect
import random
import re
from collections.abc import Callable
from typing import Any

import numpy as np

from .algorithm import Algorithm, Budget, Generation, RunResult
from .dominance import non_dominated
from .errors import ValidationError
from .params import declared_constraints
from .problem import CountingProblem, Evaluation, Problem
from .registry import PluginEntry

__all__ = [
    "PROBLEM_CHECKS",
    "ALGORITHM_CHECKS",
    "check_problem",
    "check_algorithm",
    "check_algorithm_entry",
    "check_algorithm_parameters",
    "ProblemConformance",
    "AlgorithmConformance",
]

SMALL_BUDGET = Budget(evaluations=800)
#: The CPU seconds of the seconds-budget check: a small part of what an algorithm
#: that ignored it would spend at its default budget.
SMALL_SECONDS = 0.1


def _sample(problem: Problem, n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    xl, xu = np.asarray(problem.xl, float), np.asarray(problem.xu, float)
    return xl + rng.random((n, problem.n_var)) * (xu - xl)


# -- problem checks ----------------------------------------------------------


def check_problem_attributes(problem: Problem) -> None:
    assert problem.n_obj == 2, f"n_obj must be 2, is {problem.n_obj}"
    assert isinstance(problem.n_var, (int, np.integer)) and problem.n_var >= 1, "n_var must be >= 1"
    assert isinstance(problem.n_constr, (int, np.integer)) and problem.n_constr >= 0
    xl, xu = np.asarray(problem.xl, float), np.asarray(problem.xu, float)
    assert xl.shape == (problem.n_var,) and xu.shape == (problem.n_var,), "xl, xu must be (n_var,)"
    assert np.all(np.isfinite(xl)) and np.all(np.isfinite(xu)), "bounds must be finite"
    assert np.all(xl < xu), "every lower bound must be below its upper bound"


def check_problem_shapes(problem: Problem) -> None:
    for n in (1, 7):
        ev = problem.evaluate(_sample(problem, n))
        assert isinstance(ev, Evaluation)
        assert ev.F.shape == (n, 2), f"F has shape {ev.F.shape}, expected ({n}, 2)"
        assert ev.G.shape == (n, problem.n_constr), f"G has shape {ev.G.shape}"
        assert np.all(np.isfinite(ev.F)), "F must be finite inside the bounds"
        assert np.all(np.isfinite(ev.G)), "G must be finite inside the bounds"
        for key, value in ev.extras.items():
            assert len(value) == n, f"extra {key!r} has {len(value)} rows for {n}"


def check_problem_bounds_inclusive(problem: Problem) -> None:
    xl, xu = np.asarray(problem.xl, float), np.asarray(problem.xu, float)
    ev = problem.evaluate(np.vstack([xl, xu]))
    assert np.all(np.isfinite(ev.F)), "F must be finite on the bounds themselves"


def check_problem_batch_equals_rows(problem: Problem) -> None:
    X = _sample(problem, 16, seed=1)
    batch = problem.evaluate(X)
    for i in range(len(X)):  # the point of the check: one row at a time
        row = problem.evaluate(X[i : i + 1])
        np.testing.assert_allclose(row.F[0], batch.F[i], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(row.G[0], batch.G[i], rtol=1e-12, atol=1e-12)
        for key in batch.extras:
            np.testing.assert_array_equal(row.extras[key][0], batch.extras[key][i])


def check_problem_deterministic(problem: Problem) -> None:
    X = _sample(problem, 10, seed=2)
    a, b = problem.evaluate(X), problem.evaluate(X.copy())
    np.testing.assert_array_equal(a.F, b.F)
    np.testing.assert_array_equal(a.G, b.G)


def check_problem_input_untouched(problem: Problem) -> None:
    X = _sample(problem, 10, seed=3)
    before = X.copy()
    problem.evaluate(X)
    np.testing.assert_array_equal(X, before, err_msg="evaluate must not modify its input")


def check_problem_rejects_bad_shape(problem: Problem) -> None:
    bad = np.zeros((3, problem.n_var + 1))
    try:
        problem.evaluate(bad)
    except ValueError:
        return
    raise AssertionError("evaluate must refuse X with the wrong number of columns")


PROBLEM_CHECKS: dict[str, Callable[[Problem], None]] = {
    "attributes": check_problem_attributes,
    "shapes": check_problem_shapes,
    "bounds_inclusive": check_problem_bounds_inclusive,
    "batch_equals_rows": check_problem_batch_equals_rows,
    "deterministic": check_problem_deterministic,
    "input_untouched": check_problem_input_untouched,
    "rejects_bad_shape": check_problem_rejects_bad_shape,
}


def check_problem(problem: Problem) -> None:
    """Run every problem check; raise AssertionError naming the first that fails."""
    for name, check in PROBLEM_CHECKS.items():
        try:
            check(problem)
        except AssertionError as exc:
            raise AssertionError(f"{problem.name}: {name}: {exc}") from exc


# -- algorithm checks --------------------------------------------------------


def _run(algorithm: Algorithm, problem: Problem, seed: int, budget: Budget = SMALL_BUDGET):
    return algorithm.run(problem, seed=seed, budget=budget)


def check_algorithm_result(algorithm: Algorithm, problem: Problem) -> None:
    result = _run(algorithm, problem, seed=0)
    assert isinstance(result, RunResult)
    assert result.X.shape == (len(result.F), problem.n_var), "X must be (k, n_var)"
    assert result.F.shape[1] == 2, "F must be (k, 2)"
    if len(result.F):
        xl, xu = np.asarray(problem.xl), np.asarray(problem.xu)
        assert np.all(result.X >= xl - 1e-12) and np.all(result.X <= xu + 1e-12), "X out of bounds"
        ev = problem.evaluate(result.X)
        assert np.all(ev.feasible), "the returned front must hold feasible solutions only"
        np.testing.assert_allclose(
            ev.F, result.F, rtol=1e-9, atol=1e-12, err_msg="F must be the objectives of X"
        )
        assert np.all(non_dominated(result.F)), "the front must be mutually non-dominated"
    assert result.wall_time > 0
    assert result.cpu_time > 0, "the run's CPU time must be recorded"
    assert result.n_generations >= 1, "a run does at least one generation"


def check_algorithm_history(algorithm: Algorithm, problem: Problem) -> None:
    seen: list[Generation] = []
    result = algorithm.run(problem, seed=0, budget=SMALL_BUDGET, callback=seen.append)
    assert len(result.history) >= 1, "the history must have a record per generation"
    assert len(seen) == len(result.history), "the callback is called once per generation"
    evals = [g.n_evals for g in result.history]
    assert all(a <= b for a, b in zip(evals, evals[1:], strict=False)), "n_evals must not decrease"
    assert evals[-1] <= result.n_evals
    for g in result.history:
        assert g.F.ndim == 2 and g.F.shape[1] == 2
    _check_cpu_times(result)


def _check_cpu_times(result: RunResult) -> list[float]:
    times = [g.cpu_time for g in result.history]
    assert all(t is not None for t in times), "every generation must carry its cpu_time"
    cpu = [float(t) for t in times if t is not None]
    assert all(a <= b for a, b in zip(cpu, cpu[1:], strict=False)), "cpu_time must not decrease"
    assert cpu[-1] <= result.cpu_time + 1e-9, (
        f"the last generation's cpu_time ({cpu[-1]:.6g} s) passes the run's "
        f"({result.cpu_time:.6g} s)"
    )
    return cpu


def check_algorithm_deterministic(algorithm: Algorithm, problem: Problem) -> None:
    a = _run(algorithm, problem, seed=7)
    np.random.random(3)  # global state moves between the runs: it must not matter
    b = _run(algorithm, problem, seed=7)
    np.testing.assert_array_equal(a.F, b.F, err_msg="same seed must give the same front")
    np.testing.assert_array_equal(a.X, b.X)
    assert a.n_evals == b.n_evals


def check_algorithm_seed_matters(algorithm: Algorithm, problem: Problem) -> None:
    """Two seeds give two fronts; for an algorithm that declares itself deterministic, the
    same one (the claim that lets a study run it once)."""
    a, b = _run(algorithm, problem, seed=1), _run(algorithm, problem, seed=2)
    same = a.F.shape == b.F.shape and np.array_equal(a.F, b.F) and np.array_equal(a.X, b.X)
    if algorithm.deterministic:
        assert same, (
            "declares deterministic = True, but seeds 1 and 2 gave different fronts "
            f"({len(a.F)} and {len(b.F)} points)"
        )
        return
    assert not same or len(a.F) == 0, "two seeds gave identical fronts: is the seed used?"


def check_algorithm_declarations(algorithm: Algorithm, problem: Problem) -> None:
    """``deterministic`` is a bool and ``cost_unit`` names what an evaluation counts."""
    assert isinstance(algorithm.deterministic, bool), "deterministic must be True or False"
    unit = algorithm.cost_unit
    assert isinstance(unit, str) and unit.strip(), "cost_unit must be a non-empty string"


def check_algorithm_seconds_budget(algorithm: Algorithm, problem: Problem) -> None:
    """Under ``Budget(seconds=S)`` no generation starts once S CPU seconds are spent.

    The run may overrun S by its last generation (a step is not cut short), so
    the check reads the history: the CPU time at the end of the last generation
    but one, where the last one started, must be below S. An algorithm that
    ignores the budget runs its generations past S and fails; a run of one
    generation is within one generation of any budget.
    """
    budget = Budget(seconds=SMALL_SECONDS)
    result = algorithm.run(problem, seed=6, budget=budget)
    assert result.budget == budget
    assert result.n_generations >= 1, "a run does at least one generation"
    cpu = _check_cpu_times(result)
    if len(cpu) >= 2:
        assert cpu[-2] < SMALL_SECONDS, (
            f"under a budget of {budget} a generation started at {cpu[-2]:.3f} CPU seconds "
            f"(the run did {len(cpu)} generations in {result.cpu_time:.3f} s): the seconds "
            "budget is not checked each generation"
        )


def check_algorithm_global_random_state(algorithm: Algorithm, problem: Problem) -> None:
    np.random.seed(12345)
    random.seed(12345)
    np_state: Any = np.random.get_state()
    py_state = random.getstate()
    _run(algorithm, problem, seed=3)
    after: Any = np.random.get_state()
    assert (
        after[0] == np_state[0]
        and np.array_equal(after[1], np_state[1])
        and after[2:] == np_state[2:]
    ), "the run changed numpy's global random state"
    assert random.getstate() == py_state, "the run changed Python's global random state"


def check_algorithm_counts_evaluations(algorithm: Algorithm, problem: Problem) -> None:
    counter = CountingProblem(problem)
    result = _run(algorithm, counter, seed=4)
    assert result.n_evals == counter.count, (
        f"reported {result.n_evals} evaluations, {counter.count} were made"
    )
    assert result.n_evals <= SMALL_BUDGET.evaluations, "the evaluation budget was exceeded"


def check_algorithm_generation_budget(algorithm: Algorithm, problem: Problem) -> None:
    result = _run(algorithm, problem, seed=5, budget=Budget(generations=3))
    assert result.n_generations == 3, f"asked for 3 generations, did {result.n_generations}"


ALGORITHM_CHECKS: dict[str, Callable[[Algorithm, Problem], None]] = {
    "result": check_algorithm_result,
    "history": check_algorithm_history,
    "deterministic": check_algorithm_deterministic,
    "seed_matters": check_algorithm_seed_matters,
    "global_random_state": check_algorithm_global_random_state,
    "counts_evaluations": check_algorithm_counts_evaluations,
    "generation_budget": check_algorithm_generation_budget,
    "seconds_budget": check_algorithm_seconds_budget,
    "declarations": check_algorithm_declarations,
}


def check_algorithm_entry(entry: PluginEntry) -> None:
    """Construction by name: default-constructible, unknown parameters refused."""
    algorithm = entry.build()
    assert isinstance(algorithm, Algorithm), f"{entry.name} does not build an Algorithm"
    assert entry.description, f"{entry.name} has no one-line description"
    try:
        entry.build(no_such_parameter=1)
    except ValidationError as exc:
        assert "no_such_parameter" in str(exc)
    else:
        raise AssertionError(f"{entry.name} accepted an unknown parameter")


def _defaults(factory: Callable[..., Any]) -> dict[str, Any]:
    target = factory.__init__ if inspect.isclass(factory) else factory
    return {
        p.name: p.default
        for p in inspect.signature(target).parameters.values()
        if p.default is not p.empty and p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)
    }


def check_algorithm_parameters(entry: PluginEntry) -> None:
    """Every parameter declared, every default valid, every derived invalid value refused by name.

    The parameters the plugin takes are those of its constructor's signature
    (:meth:`PluginEntry.parameter_names`); a factory that takes ``**kwargs``
    without a signature naming them cannot be checked and fails. A declared
    parameter the constructor does not take fails too.
    """
    who = entry.name
    accepted = entry.parameter_names()
    target = entry.factory.__init__ if inspect.isclass(entry.factory) else entry.factory
    if any(p.kind is p.VAR_KEYWORD for p in inspect.signature(target).parameters.values()):
        accepted = None
    assert accepted is not None, (
        f"{who} takes **kwargs: its parameters cannot be read from its signature "
        "(give __init__ a __signature__ naming them)"
    )
    constraints = declared_constraints(entry.factory) or {}
    undeclared = [name for name in accepted if name not in constraints]
    assert not undeclared, (
        f"{who} takes parameters it does not declare in parameter_constraints: "
        + ", ".join(undeclared)
    )
    stale = [name for name in constraints if name not in accepted]
    assert not stale, f"{who} declares parameters its constructor does not take: " + ", ".join(
        stale
    )
    defaults = _defaults(entry.factory)
    for name, constraint in constraints.items():
        if name in defaults:
            assert constraint.accepts(defaults[name]), (
                f"{who}: the default {name}={defaults[name]!r} is not {constraint.describe()}"
            )
        examples = constraint.invalid_examples()
        assert examples, f"{who}: the declaration of {name} derives no invalid value"
        named = re.compile(rf"(?<![\w.]){re.escape(name)}(?![\w])")
        for bad in examples:
            assert not constraint.accepts(bad), (
                f"{who}: {name}'s declaration derives {bad!r} as invalid but accepts it"
            )
            try:
                entry.build(**{name: bad})
            except ValidationError as exc:
                assert any(named.search(reason) for reason in exc.reasons), (
                    f"{who}: {name}={bad!r} was refused without naming {name}: {exc}"
                )
            else:
                raise AssertionError(
                    f"{who} accepted {name}={bad!r}, which its declaration "
                    f"({constraint.describe()}) refuses"
                )


def check_algorithm(algorithm: Algorithm, problem: Problem) -> None:
    """Run every algorithm check on ``problem``; raise AssertionError naming the first failure."""
    for name, check in ALGORITHM_CHECKS.items():
        try:
            check(algorithm, problem)
        except AssertionError as exc:
            who = algorithm.name or type(algorithm).__name__
            raise AssertionError(f"{who}: {name}: {exc}") from exc


# -- pytest suites -------------------------------------------------------------


def _expect(plugin: object, check: str) -> None:
    owner = plugin if inspect.isclass(plugin) else type(plugin)
    reasons = getattr(owner, "conformance_xfail", {}) or {}
    if check in reasons:
        import pytest

        pytest.xfail(reasons[check])


class ProblemConformance:
    """Every problem check as a test; subclasses provide the ``problem`` fixture."""

    def _do(self, problem: Problem, check: str) -> None:
        _expect(problem, check)
        PROBLEM_CHECKS[check](problem)

    def test_attributes(self, problem):
        self._do(problem, "attributes")

    def test_shapes(self, problem):
        self._do(problem, "shapes")

    def test_bounds_inclusive(self, problem):
        self._do(problem, "bounds_inclusive")

    def test_batch_equals_rows(self, problem):
        self._do(problem, "batch_equals_rows")

    def test_deterministic(self, problem):
        self._do(problem, "deterministic")

    def test_input_untouched(self, problem):
        self._do(problem, "input_untouched")

    def test_rejects_bad_shape(self, problem):
        self._do(problem, "rejects_bad_shape")


class AlgorithmConformance:
    """Every algorithm check as a test.

    Subclasses provide ``algorithm_entry`` (a registry :class:`PluginEntry`)
    and ``conformance_problem`` (a small problem to run on).
    """

    def _do(self, entry: PluginEntry, problem: Problem, check: str) -> None:
        algorithm = entry.build()
        _expect(algorithm, check)
        ALGORITHM_CHECKS[check](algorithm, problem)

    def test_construction(self, algorithm_entry):
        check_algorithm_entry(algorithm_entry)

    def test_parameters(self, algorithm_entry):
        _expect(algorithm_entry.factory, "parameters")
        check_algorithm_parameters(algorithm_entry)

    def test_result(self, algorithm_entry, conformance_problem):
        self._do(algorithm_entry, conformance_problem, "result")

    def test_history(self, algorithm_entry, conformance_problem):
        self._do(algorithm_entry, conformance_problem, "history")

    def test_deterministic(self, algorithm_entry, conformance_problem):
        self._do(algorithm_entry, conformance_problem, "deterministic")

    def test_seed_matters(self, algorithm_entry, conformance_problem):
        self._do(algorithm_entry, conformance_problem, "seed_matters")

    def test_global_random_state(self, algorithm_entry, conformance_problem):
        self._do(algorithm_entry, conformance_problem, "global_random_state")

    def test_counts_evaluations(self, algorithm_entry, conformance_problem):
        self._do(algorithm_entry, conformance_problem, "counts_evaluations")

    def test_generation_budget(self, algorithm_entry, conformance_problem):
        self._do(algorithm_entry, conformance_problem, "generation_budget")

    def test_seconds_budget(self, algorithm_entry, conformance_problem):
        self._do(algorithm_entry, conformance_problem, "seconds_budget")

    def test_declarations(self, algorithm_entry, conformance_problem):
        self._do(algorithm_entry, conformance_problem, "declarations")
