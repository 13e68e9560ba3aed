"""The Algorithm protocol, the budget of a run, and what a run returns.

An algorithm is constructed with its parameters only (each stored under its
own name, as scikit-learn estimators do) and does all its work in
:meth:`Algorithm.run`. The base class owns what every algorithm must get
right the same way: the budget, the random generator made from the seed, the
count of evaluations (taken from a counting wrapper, never from the
algorithm's own bookkeeping), the wall time, and the check that the returned
front is feasible.
"""

from __future__ import annotations

import abc
import inspect
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from .problem import CountingProblem, Problem

__all__ = ["Budget", "Generation", "RunResult", "Algorithm", "BudgetExceeded"]


@dataclass(frozen=True)
class Budget:
    """How long a run may go: a number of generations or of evaluations (exactly one)."""

    generations: int | None = None
    evaluations: int | None = None

    def __post_init__(self):
        given = [v for v in (self.generations, self.evaluations) if v is not None]
        if len(given) != 1:
            raise ValueError("Budget takes exactly one of generations=… or evaluations=…")
        (value,) = given
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            kind = "generations" if self.generations is not None else "evaluations"
            raise ValueError(f"Budget {kind} must be a positive integer, got {value!r}")

    @property
    def kind(self) -> str:
        return "generations" if self.generations is not None else "evaluations"

    @property
    def value(self) -> int:
        return int(self.generations if self.generations is not None else self.evaluations)

    def as_dict(self) -> dict[str, int]:
        return {self.kind: self.value}

    def __str__(self) -> str:
        return f"{self.value} {self.kind}"


@dataclass(frozen=True)
class Generation:
    """One generation of a run, as recorded in the history.

    ``F`` holds the objective vectors of the feasible non-dominated solutions
    the algorithm knew at the end of the generation (its feasible archive, or
    the feasible non-dominated members of its population); ``n_evals`` is
    cumulative; ``info`` carries algorithm-specific numbers (archive sizes).
    """

    index: int
    n_evals: int
    F: np.ndarray
    info: Mapping[str, float] = field(default_factory=dict)


@dataclass
class RunResult:
    """The outcome of one run: the final feasible front and how it was reached."""

    X: np.ndarray
    F: np.ndarray
    n_evals: int = 0
    wall_time: float = 0.0
    history: list[Generation] = field(default_factory=list)
    budget: Budget | None = None
    n_generations: int = 0
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def empty(self) -> bool:
        return self.F.shape[0] == 0


class BudgetExceeded(RuntimeError):
    """An algorithm spent more evaluations than its budget allowed."""


Callback = Callable[[Generation], Any]


class Algorithm(abc.ABC):
    """Base class of every algorithm plugin.

    Subclasses declare their parameters as keyword arguments of ``__init__``
    with defaults, validate and store each under its own name, and implement
    :meth:`_run`. The first line of the class docstring is the one-line
    description shown by ``pathbench list``.
    """

    name: ClassVar[str] = ""

    # -- parameters -------------------------------------------------------
    @classmethod
    def parameter_names(cls) -> list[str]:
        sig = inspect.signature(cls.__init__)
        return [
            p.name
            for p in sig.parameters.values()
            if p.name != "self" and p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)
        ]

    @property
    def params(self) -> dict[str, Any]:
        """The parameters this algorithm was constructed with."""
        return {name: getattr(self, name) for name in self.parameter_names()}

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.params.items())
        return f"{type(self).__name__}({args})"

    # -- running ----------------------------------------------------------
    def default_budget(self, problem: Problem) -> Budget:
        """The budget used when ``run`` is given none.

        The evaluations of a population of 50 over the problem's
        ``default_generations``, else 15,000 (50 x 300, the paper's).
        """
        generations = getattr(problem, "default_generations", None)
        return Budget(evaluations=50 * int(generations) if generations else 15_000)

    def run(
        self,
        problem: Problem,
        *,
        seed: int,
        budget: Budget | None = None,
        callback: Callback | None = None,
    ) -> RunResult:
        """Run once on ``problem`` with all randomness drawn from ``seed``."""
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
        if budget is None:
            budget = self.default_budget(problem)
        elif not isinstance(budget, Budget):
            raise TypeError(f"budget must be a pathbench.Budget, got {type(budget).__name__}")
        counted = CountingProblem(problem)
        rng = np.random.default_rng(seed)
        start = time.perf_counter()
        result = self._run(counted, rng=rng, seed=int(seed), budget=budget, callback=callback)
        wall = time.perf_counter() - start
        if budget.evaluations is not None and counted.count > budget.evaluations:
            raise BudgetExceeded(
                f"{self.name}: spent {counted.count} evaluations, budget was {budget.evaluations}"
            )
        result.n_evals = counted.count
        result.wall_time = wall
        result.budget = budget
        result.X = np.asarray(result.X, dtype=float).reshape(-1, problem.n_var)
        result.F = np.asarray(result.F, dtype=float).reshape(-1, problem.n_obj)
        if result.X.shape[0] != result.F.shape[0]:
            raise RuntimeError(f"{self.name}: front has {len(result.X)} X rows, {len(result.F)} F")
        return result

    @abc.abstractmethod
    def _run(
        self,
        problem: CountingProblem,
        *,
        rng: np.random.Generator,
        seed: int,
        budget: Budget,
        callback: Callback | None,
    ) -> RunResult:
        """Do the run. ``problem.count`` is the number of evaluations spent so far.

        Return a :class:`RunResult` with the final feasible front (``X``,
        ``F``), the history and the number of generations; ``n_evals``,
        ``wall_time`` and ``budget`` are filled in by :meth:`run`.
        """
