"""The pymoo adapter's fronts: the quick gathering gives what the plain one gave, bit for bit."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from test_pymoo_bridge import NAMES, BandedZDT1

import pathbench
from pathbench import Budget
from pathbench.dominance import non_dominated


class Coarse(BandedZDT1):
    """BandedZDT1 on a coarse lattice of decision vectors, so that equal points recur."""

    name = "coarse-zdt1"

    def _evaluate(self, X):
        return super()._evaluate(np.round(X * 4) / 4)


def distinct_members(*groups):
    """The individuals of the groups, each object once, and how many came from the first."""
    seen = dict.fromkeys(groups[0] if groups[0] is not None else ())
    n_first = len(seen)
    for group in groups[1:]:
        if group is not None:
            seen.update(dict.fromkeys(group))
    return list(seen), n_first


def plain_front(algorithm, problem, extra=None):
    """The adapter's front as it was first written: gather everything, drop equal decision
    vectors with np.unique, then keep the non-dominated (the reference)."""
    n_var, n_obj, n_constr = problem.n_var, problem.n_obj, problem.n_constr
    members, n_pop = distinct_members(algorithm.pop, algorithm.opt, extra)
    n = len(members)
    if n == 0:
        return np.zeros((0, n_var)), np.zeros((0, n_obj)), 0
    X = np.array([ind.X for ind in members], dtype=float).reshape(n, n_var)
    F = np.array([ind.F for ind in members], dtype=float).reshape(n, n_obj)
    if n_constr:
        G = np.array([ind.G for ind in members], dtype=float).reshape(n, n_constr)
        feasible = np.all(G <= 0.0, axis=1)
    else:
        feasible = np.ones(n, dtype=bool)
    n_pop_feasible = int(feasible[:n_pop].sum())
    X, F = X[feasible], F[feasible]
    _, first = np.unique(X, axis=0, return_index=True)
    keep = np.sort(first)
    X, F = X[keep], F[keep]
    nd = non_dominated(F)
    return X[nd], F[nd], n_pop_feasible


def run_both(name, problem, budget, seed, monkeypatch, **params):
    algorithm = pathbench.load_algorithm(name, **params)
    quick = algorithm.run(problem, seed=seed, budget=budget)
    with monkeypatch.context() as m:
        m.setattr(
            type(algorithm), "_front", lambda self, a, p, extra=None, **_: plain_front(a, p, extra)
        )
        plain = algorithm.run(problem, seed=seed, budget=budget)
    return quick, plain


def assert_same_run(quick, plain):
    np.testing.assert_array_equal(quick.X, plain.X)
    np.testing.assert_array_equal(quick.F, plain.F)
    assert quick.n_evals == plain.n_evals
    assert len(quick.history) == len(plain.history)
    for a, b in zip(quick.history, plain.history, strict=True):
        assert (a.index, a.n_evals, dict(a.info)) == (b.index, b.n_evals, dict(b.info))
        np.testing.assert_array_equal(a.F, b.F)


@pytest.mark.parametrize("name", NAMES)
def test_fronts_and_histories_are_those_of_the_plain_gathering(name, monkeypatch):
    """For every bridged algorithm, with a cut last batch, the final front and every
    history front (order included) equal the plain gathering's."""
    budget = Budget(evaluations=1_234)
    quick, plain = run_both(name, BandedZDT1(), budget, 5, monkeypatch)
    assert_same_run(quick, plain)


@pytest.mark.parametrize("name", ["nsga2", "spea2", "mopso-cd"])
def test_repeated_points_count_once_as_before(name, monkeypatch):
    """On a problem where many decision vectors repeat (and duplicates are kept), the
    fronts still equal the plain gathering's."""
    params = {"eliminate_duplicates": False} if name != "mopso-cd" else {}
    quick, plain = run_both(name, Coarse(), Budget(generations=30), 2, monkeypatch, **params)
    assert_same_run(quick, plain)


def test_the_paper_problem_gives_the_same_nsga2_run(monkeypatch):
    """NSGA-II on paper-exp1, 60 generations: the same run with either gathering."""
    problem = pathbench.load_problem("paper-exp1")
    quick, plain = run_both("nsga2", problem, Budget(generations=60), 9, monkeypatch)
    assert_same_run(quick, plain)
    assert len(quick.F) > 0


@given(
    n=st.integers(min_value=1, max_value=12),
    picks=st.lists(st.integers(min_value=0, max_value=14), min_size=1, max_size=8),
    in_order=st.booleans(),
)
def test_positions_of_the_optimum_in_the_population(n, picks, in_order):
    """The positions the quick gathering reads: ascending, each member once, with the
    chosen in that order; None when a chosen object is not a member (an index past ``n``)
    or is chosen twice, in any order, or when the population holds an object twice."""
    positions = sys.modules[type(pathbench.load_algorithm("nsga2"))._record.__module__]._positions
    members = [object() for _ in range(n)]
    outsider = object()
    if in_order:  # as NSGA-II's optimum comes: a mask of the population (the quick walk)
        picks = sorted(picks)
    chosen = [members[i] if i < n else outsider for i in picks]
    expected = None
    if all(i < n for i in picks) and len(set(picks)) == len(picks):
        expected = sorted(picks)
    found = positions(members, chosen)
    if expected is None:
        assert found is None
    else:
        assert found is not None and found[0] == expected
        assert found[1] == [members[i] for i in expected]  # the chosen, in that order
    duplicated = [members[0], *members]
    assert positions(duplicated, [members[0]]) is None  # one object twice in the population
