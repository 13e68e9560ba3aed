"""The Problem protocol: constrained bi-objective problems evaluated in batches.

A problem maps a batch of decision vectors ``X`` of shape ``(N, n_var)`` to an
:class:`Evaluation`: objectives ``F`` ``(N, n_obj)`` (all minimised) and
constraints ``G`` ``(N, n_constr)``, a row being feasible iff every ``G <= 0``.
Subclasses implement :meth:`Problem._evaluate`; the public
:meth:`Problem.evaluate` validates input and output around it.
"""

from __future__ import annotations

import abc
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

try:
    import resource
except ImportError:  # not POSIX: child processes' CPU is not known
    resource = None  # type: ignore[assignment]

__all__ = ["Evaluation", "Problem", "CountingProblem", "as_pymoo", "children_cpu_time"]


@dataclass(frozen=True)
class Evaluation:
    """The result of evaluating a batch: objectives, constraints, named extras.

    ``extras`` holds problem-specific per-row arrays whose first axis is the
    batch (the path problem adds ``collisions`` of shape ``(N, m)``).
    """

    F: np.ndarray
    G: np.ndarray
    extras: Mapping[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "extras", MappingProxyType(dict(self.extras)))

    def __len__(self) -> int:
        return self.F.shape[0]

    @property
    def violation(self) -> np.ndarray:
        """Total constraint violation per row: the sum of the positive parts of ``G``."""
        if self.G.shape[1] == 0:
            return np.zeros(self.F.shape[0])
        return np.maximum(self.G, 0.0).sum(axis=1)

    @property
    def feasible(self) -> np.ndarray:
        """Boolean mask of rows with every ``G <= 0``."""
        return np.all(self.G <= 0.0, axis=1)

    def take(self, index) -> Evaluation:
        """The rows selected by ``index`` (a mask or integer array)."""
        extras = {k: v[index] for k, v in self.extras.items()}
        return Evaluation(self.F[index], self.G[index], extras)

    @staticmethod
    def concatenate(parts: list[Evaluation]) -> Evaluation:
        """The rows of several evaluations, in order."""
        keys = parts[0].extras.keys()
        return Evaluation(
            np.concatenate([p.F for p in parts]),
            np.concatenate([p.G for p in parts]),
            {k: np.concatenate([p.extras[k] for p in parts]) for k in keys},
        )


class Problem(abc.ABC):
    """A constrained bi-objective minimisation problem over a box.

    Attributes a subclass sets in ``__init__``: ``n_var``, ``n_constr``,
    ``xl`` and ``xu`` (arrays of shape ``(n_var,)``). ``n_obj`` is 2.
    Optional: ``default_generations`` (a generation budget that the problem
    suggests to algorithms that scale their run length with it) and
    ``parameters`` (the values the problem was built with, for the record);
    ``objective_labels`` (axis labels with units, for reports).
    """

    name: str = ""
    n_obj: int = 2
    n_var: int
    n_constr: int
    xl: np.ndarray
    xu: np.ndarray
    default_generations: int | None = None
    parameters: Mapping[str, Any] = MappingProxyType({})
    objective_labels: tuple[str, ...] = ("objective 1", "objective 2")

    def evaluate(self, X) -> Evaluation:
        """Evaluate a batch ``X`` of shape ``(N, n_var)`` (a single vector is a batch of one)."""
        X = np.asarray(X, dtype=float)
        if X.ndim == 1:
            X = X[None, :]
        if X.ndim != 2 or X.shape[1] != self.n_var:
            raise ValueError(
                f"{self.name or type(self).__name__}: X must have shape (N, {self.n_var}), "
                f"got {X.shape}"
            )
        if not np.all(np.isfinite(X)):
            bad = np.argwhere(~np.isfinite(X))[0]
            raise ValueError(
                f"{self.name or type(self).__name__}: X[{bad[0]}, {bad[1]}] is not finite"
            )
        ev = self._evaluate(X)
        n = X.shape[0]
        if ev.F.shape != (n, self.n_obj) or ev.G.shape != (n, self.n_constr):
            raise RuntimeError(
                f"{self.name or type(self).__name__}._evaluate returned F {ev.F.shape} and "
                f"G {ev.G.shape}; expected ({n}, {self.n_obj}) and ({n}, {self.n_constr})"
            )
        return ev

    @abc.abstractmethod
    def _evaluate(self, X: np.ndarray) -> Evaluation:
        """Compute the evaluation of a validated batch."""

    def to_pymoo(self):
        """This problem as a pymoo ``Problem`` (vectorised, ``G <= 0`` feasible)."""
        return as_pymoo(self)

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name!r} n_var={self.n_var} n_constr={self.n_constr}>"


class CountingProblem(Problem):
    """A problem that forwards to another and counts the rows it evaluates.

    Used by the conformance checks and by adapters that must count
    evaluations themselves rather than trust a library's counter.

    It also keeps the run's CPU clock (:meth:`cpu_time`), started by
    :meth:`start_clock` when :meth:`Algorithm.run` hands the problem to the
    algorithm.
    """

    def __init__(self, inner: Problem):
        self.inner = inner
        self.name = inner.name
        self.n_obj, self.n_var, self.n_constr = inner.n_obj, inner.n_var, inner.n_constr
        self.xl, self.xu = inner.xl, inner.xu
        self.default_generations = inner.default_generations
        self.parameters = inner.parameters
        self.objective_labels = inner.objective_labels
        self.count = 0
        self.calls = 0
        self._clock: tuple[float, float] | None = None

    # -- the run's CPU clock ---------------------------------------------------
    def start_clock(self) -> None:
        """Start (or restart) the run's CPU clock from now."""
        self._clock = (time.process_time(), children_cpu_time())

    def cpu_time(self) -> float:
        """CPU seconds spent since :meth:`start_clock` (0 before it): this process's
        (``time.process_time()``, every thread of it) plus that of the child processes
        it started and waited for in that time (``RUSAGE_CHILDREN``)."""
        if self._clock is None:
            return 0.0
        own, children = self._clock
        return (time.process_time() - own) + (children_cpu_time() - children)

    def _evaluate(self, X: np.ndarray) -> Evaluation:
        self.count += X.shape[0]
        self.calls += 1
        return self.inner.evaluate(X)

    def evaluate_checked(self, X: np.ndarray) -> Evaluation:
        """Count and evaluate a batch that a caller's :meth:`Problem.evaluate` has checked
        and whose result it will check: the inner problem's ``_evaluate`` directly, the
        batch not checked a second time (a wrapper of this problem saves that per batch).
        An inner problem that overrides ``evaluate`` itself is evaluated through it."""
        self.count += X.shape[0]
        self.calls += 1
        if type(self.inner).evaluate is not Problem.evaluate:
            return self.inner.evaluate(X)
        return self.inner._evaluate(X)

    def __getattr__(self, name):
        # Problem-specific helpers (drawing, geometry) stay reachable through the wrapper.
        if name == "inner":
            raise AttributeError(name)
        return getattr(self.inner, name)


def children_cpu_time() -> float:
    """User and system CPU seconds of this process's children that ended and were waited
    for (0 where the platform does not say: no ``resource`` module)."""
    if resource is None:
        return 0.0
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def as_pymoo(problem: Problem):
    """Wrap a pathbench problem as a pymoo ``Problem``.

    The wrapper keeps the last extras in ``out`` under their own names, so
    pymoo algorithms see ``F`` and ``G`` exactly as pathbench computes them.
    """
    from pymoo.core.problem import Problem as PymooProblem

    class _Bridge(PymooProblem):
        def __init__(self):
            super().__init__(
                n_var=problem.n_var,
                n_obj=problem.n_obj,
                n_ieq_constr=problem.n_constr,
                xl=np.asarray(problem.xl, dtype=float),
                xu=np.asarray(problem.xu, dtype=float),
                vtype=float,
            )
            self.pathbench_problem = problem

        def _evaluate(self, x, out, *args, **kwargs):
            ev = problem.evaluate(x)
            out["F"] = ev.F
            if problem.n_constr:
                out["G"] = ev.G

    return _Bridge()
