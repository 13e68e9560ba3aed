"""The conformance suite of pathbench.testing, over every plugin the registry finds."""

from __future__ import annotations

import pytest

import pathbench
from pathbench.testing import AlgorithmConformance, ProblemConformance

# Slow: every registered plugin through the conformance suite (skipped by `pytest -m "not slow"`).
pytestmark = pytest.mark.slow

REGISTRY = pathbench.get_registry()
PROBLEMS = REGISTRY.names("problem")
ALGORITHMS = REGISTRY.names("algorithm")


@pytest.fixture(scope="module", params=PROBLEMS, ids=PROBLEMS)
def problem(request):
    return REGISTRY.load_problem(request.param)


@pytest.fixture(params=ALGORITHMS, ids=ALGORITHMS)
def algorithm_entry(request):
    return REGISTRY.entry("algorithm", request.param)


@pytest.fixture(scope="module")
def conformance_problem():
    name = "paper-exp1" if "paper-exp1" in PROBLEMS else PROBLEMS[0]
    return REGISTRY.load_problem(name)


@pytest.mark.skipif(not PROBLEMS, reason="no problem plugin found")
class TestProblem(ProblemConformance):
    pass


@pytest.mark.skipif(not (ALGORITHMS and PROBLEMS), reason="no algorithm or problem plugin found")
class TestAlgorithm(AlgorithmConformance):
    pass


def test_the_workspace_offers_the_paper_plugins():
    """The paper's scenarios and algorithms are found by name."""
    for name in ("paper-exp1", "paper-exp2"):
        assert name in PROBLEMS
    for name in ("mpso", "wmpso", "nsga2"):
        assert name in ALGORITHMS
