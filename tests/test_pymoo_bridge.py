"""The pymoo bridge: budgets, counting, fronts, history, seeding and parameters."""

from __future__ import annotations

import random

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pathbench
from pathbench import (
    Budget,
    CountingProblem,
    Evaluation,
    Problem,
    UnknownNameError,
    ValidationError,
)
from pathbench.dominance import non_dominated

NAMES = ["nsga2", "sms-emoa", "spea2", "rvea", "gde3", "mopso-cd", "cmopso"]
SETUP_EVALUATIONS = {"mopso-cd": 50}  # pymoo's MOPSO-CD evaluates one swarm in setup()


class BandedZDT1(Problem):
    """ZDT1 with the band 0.3 < f1 < 0.5 made infeasible (one constraint)."""

    name = "banded-zdt1"

    def __init__(self, n_var: int = 6):
        self.n_var, self.n_constr = n_var, 1
        self.xl, self.xu = np.zeros(n_var), np.ones(n_var)

    def _evaluate(self, X):
        f1 = X[:, 0]
        g = 1.0 + 9.0 * X[:, 1:].mean(axis=1)
        f2 = g * (1.0 - np.sqrt(f1 / g))
        return Evaluation(np.column_stack([f1, f2]), (0.01 - (f1 - 0.4) ** 2)[:, None])


class NeverFeasible(BandedZDT1):
    """Every point violates the constraint."""

    name = "never-feasible"

    def _evaluate(self, X):
        ev = super()._evaluate(X)
        return Evaluation(ev.F, np.ones_like(ev.G))


class Unconstrained(BandedZDT1):
    """ZDT1 without constraints."""

    name = "unconstrained"

    def __init__(self):
        super().__init__()
        self.n_constr = 0

    def _evaluate(self, X):
        return Evaluation(super()._evaluate(X).F, np.zeros((len(X), 0)))


def _entry(name):
    return pathbench.get_registry().entry("algorithm", name)


def _paper(name):
    try:
        return pathbench.load_problem(name)
    except UnknownNameError:
        pytest.skip(f"problem {name!r} is not registered")


def _assert_valid_front(problem, result):
    assert result.X.shape == (len(result.F), problem.n_var)
    assert result.F.shape == (len(result.X), 2)
    if len(result.F):
        ev = problem.evaluate(result.X)
        assert np.all(ev.feasible), "the front must hold feasible solutions only"
        np.testing.assert_array_equal(ev.F, result.F)
        assert np.all(non_dominated(result.F)), "the front must be mutually non-dominated"
        assert len(np.unique(result.X, axis=0)) == len(result.X), "each point once"


def _same_run(a, b):
    np.testing.assert_array_equal(a.X, b.X)
    np.testing.assert_array_equal(a.F, b.F)
    assert a.n_evals == b.n_evals and a.n_generations == b.n_generations
    assert len(a.history) == len(b.history)
    for g, h in zip(a.history, b.history, strict=True):
        assert g.n_evals == h.n_evals and g.info == h.info
        np.testing.assert_array_equal(g.F, h.F)


def test_the_registry_offers_every_bridged_algorithm():
    names = pathbench.get_registry().names("algorithm")
    for name in NAMES:
        assert name in names
        entry = _entry(name)
        assert entry.description and "pymoo" in entry.description
        algorithm = entry.build()
        assert algorithm.name == name
        assert algorithm.pop_size == 50


@pytest.mark.parametrize("name", NAMES)
def test_run_counts_every_evaluation_and_spends_the_budget(name):
    problem = BandedZDT1()
    counter = CountingProblem(problem)
    seen = []
    result = pathbench.load_algorithm(name).run(
        counter, seed=1, budget=Budget(evaluations=530), callback=seen.append
    )
    assert result.n_evals == counter.count == 530  # the last batch is cut to fit
    _assert_valid_front(problem, result)
    assert len(result.F) > 0
    assert seen == result.history and result.n_generations == len(result.history)
    evals = [g.n_evals for g in result.history]
    assert evals[0] == 50 + SETUP_EVALUATIONS.get(name, 0)
    assert all(a < b for a, b in zip(evals, evals[1:], strict=False)) and evals[-1] == 530
    assert [g.index for g in result.history] == list(range(len(result.history)))
    for g in result.history:
        assert g.F.ndim == 2 and g.F.shape[1] == 2 and np.all(non_dominated(g.F))
        assert 0 <= g.info["population_feasible"] <= result.history[0].n_evals


@pytest.mark.parametrize("name", NAMES)
def test_generation_budget_is_a_number_of_ask_tell_rounds(name):
    counter = CountingProblem(BandedZDT1())
    result = pathbench.load_algorithm(name).run(counter, seed=2, budget=Budget(generations=4))
    assert result.n_generations == len(result.history) == 4
    assert result.n_evals == counter.count == 4 * 50 + SETUP_EVALUATIONS.get(name, 0)


def test_default_budget_is_15000_evaluations():
    algorithm = pathbench.load_algorithm("nsga2")
    assert algorithm.default_budget(BandedZDT1()) == Budget(evaluations=15_000)


def test_a_cut_last_batch_joins_the_front_but_is_not_told_to_pymoo():
    problem = BandedZDT1()
    cut = pathbench.load_algorithm("nsga2").run(problem, seed=4, budget=Budget(evaluations=120))
    whole = pathbench.load_algorithm("nsga2").run(problem, seed=4, budget=Budget(generations=2))
    assert cut.n_evals == 120 and cut.n_generations == 3
    assert [g.n_evals for g in cut.history] == [50, 100, 120]
    for g, h in zip(cut.history[:2], whole.history, strict=True):
        np.testing.assert_array_equal(g.F, h.F)
    # The front of the cut run is the front of the two whole rounds plus the 20 extra points.
    both = np.vstack([whole.F, cut.F])
    assert np.all(non_dominated(both)[len(whole.F) :])


@pytest.mark.parametrize(
    ("name", "evaluations"), [("nsga2", 30), ("mopso-cd", 60), ("mopso-cd", 20)]
)
def test_a_budget_that_cannot_hold_the_first_generation_is_refused(name, evaluations):
    counter = CountingProblem(BandedZDT1())
    with pytest.raises(ValueError, match=f"budget of {evaluations} evaluations"):
        pathbench.load_algorithm(name).run(counter, seed=0, budget=Budget(evaluations=evaluations))
    assert counter.count <= evaluations


@pytest.mark.parametrize("name", NAMES)
def test_same_seed_same_run_and_global_random_state_untouched(name):
    problem = BandedZDT1()
    algorithm = pathbench.load_algorithm(name)
    np.random.seed(99)
    random.seed(99)
    np_before, py_before = np.random.get_state(), random.getstate()
    first = algorithm.run(problem, seed=5, budget=Budget(evaluations=600))
    np_after = np.random.get_state()
    assert np_after[0] == np_before[0] and np.array_equal(np_after[1], np_before[1])
    assert np_after[2:] == np_before[2:], "the run moved numpy's global random state"
    assert random.getstate() == py_before, "the run moved Python's global random state"
    np.random.random(17)
    random.random()
    second = algorithm.run(problem, seed=5, budget=Budget(evaluations=600))
    _same_run(first, second)
    other = algorithm.run(problem, seed=6, budget=Budget(evaluations=600))
    assert not np.array_equal(first.history[0].F, other.history[0].F)


class _Unseeded:
    """Stands for a generator made without a seed: drawing from it fails the test."""

    def __getattr__(self, name):
        raise AssertionError(f"pymoo drew {name!r} from a generator not made from the seed")


@pytest.mark.parametrize("name", NAMES)
def test_pymoo_never_draws_from_an_unseeded_generator(name, monkeypatch):
    real = np.random.default_rng

    def default_rng(seed=None):
        return _Unseeded() if seed is None else real(seed)

    monkeypatch.setattr(np.random, "default_rng", default_rng)
    # A small population fills CMOPSO's elite archive quickly, so it gets truncated.
    algorithm = pathbench.load_algorithm(name, pop_size=10)
    algorithm.run(BandedZDT1(), seed=0, budget=Budget(generations=40))


def test_cmopso_elite_truncation_is_seeded():
    algorithm = pathbench.load_algorithm("cmopso", pop_size=10)
    runs = [algorithm.run(BandedZDT1(), seed=8, budget=Budget(generations=40)) for _ in range(2)]
    _same_run(*runs)


@pytest.mark.parametrize("name", NAMES)
def test_no_feasible_point_gives_an_empty_front(name):
    problem = NeverFeasible()
    result = pathbench.load_algorithm(name).run(problem, seed=0, budget=Budget(generations=2))
    assert result.X.shape == (0, problem.n_var) and result.F.shape == (0, 2)
    assert result.empty
    for g in result.history:
        assert g.F.shape == (0, 2) and g.info["population_feasible"] == 0


def test_the_problem_is_evaluated_under_the_callers_floating_point_settings():
    class Dividing(BandedZDT1):
        def _evaluate(self, X):
            np.zeros(1) / np.zeros(1)
            return super()._evaluate(X)

    with pytest.raises(RuntimeWarning, match="invalid value"):
        pathbench.load_algorithm("nsga2").run(Dividing(), seed=0, budget=Budget(generations=1))


class FlatWhereFeasible(BandedZDT1):
    """Feasible only where x0 <= 0.1, and there every point has the same objectives."""

    name = "flat-where-feasible"

    def _evaluate(self, X):
        ev = super()._evaluate(X)
        F = np.where((X[:, :1] <= 0.1), 1.0, ev.F)
        return Evaluation(F, X[:, :1] - 0.1)


@pytest.mark.parametrize("name", ["spea2", "rvea"])
def test_a_feasible_set_of_zero_range_does_not_stop_the_run(name):
    """SPEA2's normalisation and RVEA's vector adaptation divide by the feasible range."""
    problem = FlatWhereFeasible()
    result = pathbench.load_algorithm(name).run(problem, seed=0, budget=Budget(generations=12))
    assert result.n_generations == 12
    assert len(result.F) > 0 and np.all(result.F == 1.0)


def test_an_unconstrained_problem_runs():
    problem = Unconstrained()
    result = pathbench.load_algorithm("spea2").run(problem, seed=0, budget=Budget(generations=3))
    _assert_valid_front(problem, result)
    assert len(result.F) > 0 and result.history[0].info["population_feasible"] == 50


@settings(max_examples=8, deadline=None)
@given(evaluations=st.integers(min_value=50, max_value=260))
def test_any_evaluation_budget_is_spent_exactly(evaluations):
    """Every evaluation budget that holds the initial population is spent to the last evaluation."""
    counter = CountingProblem(BandedZDT1())
    result = pathbench.load_algorithm("nsga2").run(
        counter, seed=3, budget=Budget(evaluations=evaluations)
    )
    assert result.n_evals == counter.count == evaluations
    assert result.history[-1].n_evals == evaluations
    assert result.n_generations == -(-evaluations // 50)


# -- parameters ------------------------------------------------------------------


@pytest.mark.parametrize("name", NAMES)
def test_parameters_are_listed_and_round_trip(name):
    entry = _entry(name)
    algorithm = entry.build()
    assert entry.parameter_names() == list(algorithm.params)
    assert "pop_size" in algorithm.params
    assert type(algorithm)(**algorithm.params).params == algorithm.params


@pytest.mark.parametrize("name", NAMES)
def test_an_unknown_parameter_is_refused_with_the_closest_name(name):
    with pytest.raises(ValidationError, match="pop_sise.*did you mean 'pop_size'"):
        pathbench.load_algorithm(name, pop_sise=20)


@pytest.mark.parametrize(
    ("name", "params", "message"),
    [
        ("nsga2", {"pop_size": 1}, r"pop_size must be an integer in \[2, 2000\], got 1"),
        ("nsga2", {"pop_size": 20.0}, "pop_size must be an integer"),
        ("nsga2", {"pop_size": True}, "pop_size must be an integer"),
        ("nsga2", {"crossover_prob": 1.5}, r"crossover_prob must be a number in \[0.0, 1.0\]"),
        ("nsga2", {"mutation_eta": 0}, "mutation_eta must be a number > 0.0"),
        ("nsga2", {"crossover_eta": float("nan")}, "crossover_eta must be a number"),
        ("nsga2", {"eliminate_duplicates": "yes"}, "eliminate_duplicates must be True or False"),
        (
            "sms-emoa",
            {"n_offsprings": 0},
            r"n_offsprings must be None or an integer in \[1, 2000\]",
        ),
        ("rvea", {"adapt_freq": 0.0}, "adapt_freq must be a number in"),
        ("gde3", {"variant": "DE/rand/1/bon"}, "variant must be one of .*mean 'DE/rand/1/bin'"),
        ("gde3", {"scale_low": 0.9, "scale_high": 0.5}, "scale_low .* must not exceed scale_high"),
        ("gde3", {"pop_size": 5}, r"pop_size must be an integer in \[6, 2000\]"),
        ("mopso-cd", {"max_velocity_rate": 0}, "max_velocity_rate must be a number in"),
        ("mopso-cd", {"archive_size": 0}, r"archive_size must be an integer in \[1, 2000\]"),
        ("cmopso", {"initial_velocity": "randon"}, "initial_velocity must be one .*mean 'random'"),
        ("cmopso", {"mutation_rate": -0.1}, "mutation_rate must be a number in"),
    ],
)
def test_a_bad_parameter_value_is_refused(name, params, message):
    with pytest.raises(ValidationError, match=f"{name}: {message}"):
        pathbench.load_algorithm(name, **params)


def test_every_bad_parameter_is_reported_at_once():
    with pytest.raises(ValidationError) as info:
        pathbench.load_algorithm("mopso-cd", pop_size=0, w=-1, c2="fast")
    assert [r.split(":")[1].split()[0] for r in info.value.reasons] == ["pop_size", "w", "c2"]


# -- the paper's problems --------------------------------------------------------


@pytest.mark.parametrize("name", NAMES)
def test_runs_on_paper_exp1(name):
    problem = _paper("paper-exp1")
    counter = CountingProblem(problem)
    result = pathbench.load_algorithm(name).run(counter, seed=0, budget=Budget(evaluations=500))
    assert result.n_evals == counter.count == 500
    _assert_valid_front(problem, result)


@pytest.mark.slow
def test_nsga2_on_paper_exp2_at_the_default_budget():
    problem = _paper("paper-exp2")
    result = pathbench.load_algorithm("nsga2").run(problem, seed=0)
    assert result.n_evals == 15_000 and result.n_generations == 300
    _assert_valid_front(problem, result)
    assert len(result.F) > 0


@pytest.mark.parametrize("name", ["spea2", "rvea"])
def test_under_settings_that_raise_pymoo_still_runs_and_the_problem_still_raises(name):
    """With np.seterr(all="raise") pymoo's own divisions by a zero range are still ignored
    (it runs under np.errstate there), and the problem is evaluated under "raise"."""

    class Dividing(FlatWhereFeasible):
        def _evaluate(self, X):
            np.ones(1) / np.zeros(1)
            return super()._evaluate(X)

    with np.errstate(all="raise"):
        result = pathbench.load_algorithm(name).run(
            FlatWhereFeasible(), seed=0, budget=Budget(generations=12)
        )
        assert result.n_generations == 12 and np.all(result.F == 1.0)
        with pytest.raises(FloatingPointError, match="divide by zero"):
            pathbench.load_algorithm(name).run(Dividing(), seed=0, budget=Budget(generations=1))
