"""Cold starts: MPSO's ``mutant_choice`` (``feasibility`` never drops a feasible mutant)."""

from __future__ import annotations

import sys

import numpy as np
import pytest

import pathbench
from pathbench import Budget, Evaluation, Problem
from pathbench.dominance import constrained_dominates

REGISTRY = pathbench.get_registry()
MPSO = REGISTRY.entry("algorithm", "mpso").factory
rules = sys.modules[MPSO.__module__.rpartition(".")[0]].rules


class Wall(Problem):
    """Minimise (x0 + x1^2, x0 + (1 - x1)^2); the strip 0.2 < x0 < 0.6 is blocked.

    ``cr`` is how deep in the strip x0 lies, and a point in it collides on
    coordinate 0 only. Both objectives grow with x0, so a mutant in the strip
    dominates one to the right of it: c-dominance then ranks neither above
    the other, the particle becomes its reverse mutant, and a feasible
    forward mutant is lost whenever the reverse one is in the strip.
    """

    name = "wall"

    def __init__(self):
        self.n_var, self.n_constr = 2, 1
        self.xl, self.xu = np.zeros(2), np.ones(2)

    def _evaluate(self, X):
        F = np.stack([X[:, 0] + X[:, 1] ** 2, X[:, 0] + (1.0 - X[:, 1]) ** 2], axis=1)
        inside = np.clip(np.minimum(X[:, 0] - 0.2, 0.6 - X[:, 0]), 0.0, None)
        collisions = np.zeros_like(X, dtype=bool)
        collisions[:, 0] = inside > 0
        return Evaluation(F, inside[:, None], {"collisions": collisions})


class Recorder(Problem):
    """Forwards to a problem and keeps every batch it evaluates with its evaluation."""

    def __init__(self, inner: Problem):
        self.inner, self.name = inner, inner.name
        self.n_var, self.n_constr = inner.n_var, inner.n_constr
        self.xl, self.xu = inner.xl, inner.xu
        self.batches: list[tuple[np.ndarray, Evaluation]] = []

    def _evaluate(self, X):
        ev = self.inner.evaluate(X)
        self.batches.append((X.copy(), ev))
        return ev


def test_forward_mutant_rules():
    FM = np.array([[1.0, 1.0], [1.0, 1.0], [2.0, 2.0], [1.0, 1.0], [3.0, 3.0]])
    FN = np.array([[2.0, 2.0], [2.0, 2.0], [1.0, 1.0], [2.0, 2.0], [1.0, 1.0]])
    crM = np.array([0.0, 0.5, 0.0, 0.3, 0.2])
    crN = np.array([0.0, 0.0, 0.4, 0.3, 0.2])
    paper = constrained_dominates(FM, crM, FN, crN)
    np.testing.assert_array_equal(rules.forward_mutant(FM, crM, FN, crN), paper)
    np.testing.assert_array_equal(rules.forward_mutant(FM, crM, FN, crN, "c-dominance"), paper)
    # Row 1: XM dominates on objectives but is infeasible; c-dominance keeps neither above
    # the other (XN is kept), feasibility keeps XN too. Row 2: the feasible XM is dominated
    # on objectives by the infeasible XN: c-dominance keeps XN, feasibility XM. Rows 0, 3, 4:
    # equal violations, the paper's rule.
    np.testing.assert_array_equal(paper, [True, False, False, True, False])
    np.testing.assert_array_equal(
        rules.forward_mutant(FM, crM, FN, crN, "feasibility"), [True, False, True, True, False]
    )
    with pytest.raises(ValueError, match="mutant_choice"):
        rules.forward_mutant(FM, crM, FN, crN, "deb")


def test_the_default_is_the_papers_rule():
    assert MPSO().mutant_choice == "c-dominance"
    assert MPSO.parameter_defaults()["mutant_choice"] == "c-dominance"
    problem = pathbench.load_problem("paper-exp1")
    budget = Budget(generations=25)
    a = MPSO().run(problem, seed=4, budget=budget)
    b = MPSO(mutant_choice="c-dominance").run(problem, seed=4, budget=budget)
    np.testing.assert_array_equal(a.X, b.X)
    assert a.n_evals == b.n_evals


def _mutants(problem: Recorder, swarm_size: int):
    """Per mutation batch of a run (the batches that are not a swarm): violations and
    objectives of the forward and of the reverse mutants."""
    for X, ev in problem.batches:
        if X.shape[0] != swarm_size:
            n = X.shape[0] // 2
            yield ev.violation[:n], ev.violation[n:], ev.F[:n], ev.F[n:]


@pytest.mark.parametrize("choice", ["c-dominance", "feasibility"])
def test_each_mutating_particle_becomes_the_chosen_mutant(choice):
    problem = Recorder(Wall())
    algo = MPSO(swarm_size=21, mutant_choice=choice)  # odd: a mutation batch is never a swarm
    rng = np.random.default_rng(8)
    X = 0.2 + 0.4 * rng.random((21, 2))  # every particle inside the wall
    X[:, 1] = rng.random(21)
    ev = problem.evaluate(X)
    span = problem.xu - problem.xl
    X2, F2, cr2, n = algo._mutate(
        problem, X, ev.F, ev.violation, ev, 1, 10, span, problem.xl, problem.xu, rng, None
    )
    Y, evY = problem.batches[-1]
    assert n == Y.shape[0] // 2 > 0
    forward = rules.forward_mutant(
        evY.F[:n], evY.violation[:n], evY.F[n:], evY.violation[n:], choice
    )
    kept = np.where(forward[:, None], Y[:n], Y[n:])
    changed = np.flatnonzero(np.any(X2 != X, axis=1))
    assert set(map(tuple, X2[changed])) <= set(map(tuple, kept))
    np.testing.assert_array_equal(problem.evaluate(X2).violation, cr2)
    if choice == "feasibility":
        least = np.minimum(evY.violation[:n], evY.violation[n:])
        for row in changed:
            (match,) = np.flatnonzero(np.all(kept == X2[row], axis=1))[:1]
            assert cr2[row] == least[match]


def test_feasibility_never_drops_a_feasible_mutant_for_an_infeasible_one():
    """Over whole runs on the wall, c-dominance drops feasible mutants; feasibility never."""
    dropped = {}
    for choice in ("c-dominance", "feasibility"):
        problem = Recorder(Wall())
        algo = MPSO(swarm_size=21, mutant_choice=choice)
        algo.run(problem, seed=2, budget=Budget(generations=30))
        lost = 0
        for crM, crN, FM, FN in _mutants(problem, 21):
            forward = rules.forward_mutant(FM, crM, FN, crN, choice)
            kept = np.where(forward, crM, crN)
            lost += int(np.sum((np.minimum(crM, crN) == 0) & (kept > 0)))
        dropped[choice] = lost
    assert dropped["c-dominance"] > 0
    assert dropped["feasibility"] == 0
