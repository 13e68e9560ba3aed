"""A history that disagrees with the counted evaluations is refused, never stored as ok."""

from __future__ import annotations

import dataclasses

import pytest

import pathbench
from pathbench.algorithm import Budget, Generation, check_history
from pathbench.errors import InvalidHistory

MPSO = pathbench.get_registry().entry("algorithm", "mpso").factory


def liar(rewrite):
    """An MPSO whose returned history is ``rewrite(history)``: a real run, a false record."""

    class Liar(MPSO):
        name = "liar"

        def _run(self, problem, **kwargs):
            result = super()._run(problem, **kwargs)
            result.history = rewrite(result.history)
            return result

    return Liar(swarm_size=10)


def claims(n_evals):
    def rewrite(history):
        return [
            dataclasses.replace(g, n_evals=n)
            for g, n in zip(history, n_evals(history), strict=True)
        ]

    return rewrite


@pytest.mark.parametrize(
    "n_evals, match",
    [
        (lambda h: [1] * len(h), "last generation gives 1 evaluations, but the run spent"),
        (lambda h: [g.n_evals * 10 for g in h], "more than the"),
        (lambda h: [g.n_evals for g in h][::-1], "fewer than the"),
    ],
    ids=["claims-one", "claims-more", "goes-back"],
)
def test_a_lying_history_is_refused(n_evals, match):
    problem = pathbench.load_problem("paper-exp1")
    with pytest.raises(InvalidHistory, match=match):
        liar(claims(n_evals)).run(problem, seed=0, budget=Budget(generations=5))


def test_the_true_history_passes_and_ends_at_the_counted_total():
    problem = pathbench.load_problem("paper-exp1")
    result = liar(lambda h: h).run(problem, seed=0, budget=Budget(generations=5))
    assert result.history[-1].n_evals == result.n_evals > 0


def test_check_history_by_hand():
    gens = [Generation(i, n, F=None) for i, n in enumerate([10, 20, 20, 30])]  # type: ignore[arg-type]
    check_history(gens, 30)
    check_history([], 7)  # an empty history says nothing
    with pytest.raises(InvalidHistory, match="generation 1 gives n_evals = 2.5, not an integer"):
        check_history([Generation(0, 1, F=None), Generation(1, 2.5, F=None)], 3)  # type: ignore[arg-type]
