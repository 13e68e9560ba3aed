"""The default budget: from the problem's size, never from how its obstacles are cut."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import pathbench
from pathbench import Budget

ROOT = Path(__file__).resolve().parents[1]
REGISTRY = pathbench.get_registry(ROOT)
pp = sys.modules[REGISTRY.entry("problem", "paper-exp1").factory.__module__]
model = sys.modules[pp.__name__ + ".model"]


def rectangle_scenario(pieces: int, lines: int = 9):
    """One rectangle obstacle [30, 70] x [-20, 20], cut into ``pieces`` vertical strips."""
    edges = np.linspace(30.0, 70.0, pieces + 1)
    obstacles = [
        {"vertices": [[a, -20.0], [b, -20.0], [b, 20.0], [a, 20.0]]}
        for a, b in zip(edges[:-1], edges[1:], strict=True)
    ]
    data = {
        "start": [0.0, 30.0],
        "target": [100.0, 30.0],
        "grid": {"lines": lines},
        "obstacles": obstacles,
    }
    return pp.build_problem(data, origin="rectangle.toml")


def test_the_paper_scenarios_keep_300_generations():
    for name in ("paper-exp1", "paper-exp2"):
        problem = REGISTRY.load_problem(name)
        assert problem.default_generations == 300
        assert REGISTRY.load_algorithm("mpso").default_budget(problem) == Budget(generations=300)
        assert REGISTRY.load_algorithm("nsga2").default_budget(problem) == Budget(
            evaluations=15_000
        )


def test_cutting_the_obstacles_into_pieces_changes_nothing():
    """The same map cut cell by cell has the same grid and the same default budget."""
    whole, cut = rectangle_scenario(1), rectangle_scenario(40)
    assert (whole.occupancy == cut.occupancy).all()
    assert whole.default_generations == cut.default_generations == 300


@settings(max_examples=30)
@given(st.integers(1, 60))
def test_the_default_grows_with_the_decision_variables(lines):
    """ceil(300 m / 9): linear in m, 300 at the paper's 9 lines, never below one generation."""
    generations = model.default_generations_for(lines)
    assert generations == -(-300 * lines // 9) >= 1
    assert model.default_generations_for(lines + 1) >= generations
    assert rectangle_scenario(4, lines=lines).default_generations == generations
