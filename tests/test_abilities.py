"""Abilities beyond the Problem protocol are declared once and read with isinstance."""

import numpy as np
import pytest

import pathbench
from pathbench.abilities import Drawable, ExactCheckable, Planar, Reencodable, Seedable
from pathbench.errors import ValidationError
from pathbench.problem import CountingProblem, Evaluation, Problem
from pathbench.registry import Registry
from pathbench.warmstart import initial_population

ABILITIES = (Seedable, Drawable, Reencodable, ExactCheckable, Planar)


class Sphere(Problem):
    """Two shifted spheres over [0, 1]^2, unconstrained: no ability beyond the protocol."""

    name, n_var, n_constr = "sphere", 2, 0
    xl, xu = np.zeros(2), np.ones(2)

    def _evaluate(self, X):
        return Evaluation(np.column_stack([(X**2).sum(1), ((X - 1) ** 2).sum(1)]), X[:, :0])


@pytest.mark.parametrize("encoding", ["lines", "waypoints"])
def test_both_path_encodings_have_every_ability_also_through_a_counter(encoding):
    problem = pathbench.load_problem("paper-exp1", encoding=encoding)
    assert problem.encoding == encoding
    for wrapped in (problem, CountingProblem(problem)):
        assert [a.__name__ for a in ABILITIES if not isinstance(wrapped, a)] == []


def test_a_plain_problem_has_none_and_is_refused_where_one_is_needed():
    problem = Sphere()
    assert [a.__name__ for a in ABILITIES if isinstance(problem, a)] == []
    with pytest.raises(ValidationError, match="seed_paths"):
        initial_population(problem, 4, np.random.default_rng(0), "seeded", where="test")
    registry = Registry()
    registry.add_problem("sphere", Sphere)
    with pytest.raises(ValidationError, match="only one encoding"):
        registry.load_problem("sphere", encoding="other")
