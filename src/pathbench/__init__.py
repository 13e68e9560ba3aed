"""pathbench: benchmarking multi-objective algorithms on constrained problems."""

from __future__ import annotations

from .algorithm import Algorithm, Budget, Generation, RunResult
from .errors import PathbenchError, UnknownNameError, ValidationError
from .problem import CountingProblem, Evaluation, Problem
from .registry import get_registry

__all__ = [
    "Algorithm",
    "Budget",
    "CountingProblem",
    "Evaluation",
    "Generation",
    "PathbenchError",
    "Problem",
    "RunResult",
    "UnknownNameError",
    "ValidationError",
    "get_registry",
    "load_algorithm",
    "load_problem",
]

__version__ = "0.1.0"


def load_problem(name: str, **overrides) -> Problem:
    """A registered problem by name (or a scenario file by path), with overrides."""
    return get_registry().load_problem(name, **overrides)


def load_algorithm(name: str, **params) -> Algorithm:
    """A registered algorithm by name, with its parameters validated."""
    return get_registry().load_algorithm(name, **params)
