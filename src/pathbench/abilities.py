"""Abilities a problem may have beyond the :class:`~pathbench.problem.Problem` protocol.

Each is a runtime-checkable Protocol, declared once here and read with
``isinstance`` wherever the ability is used (never guessed with ``hasattr``):

* :class:`Seedable`: draws a warm-start population (``init = "seeded"``);
* :class:`Drawable`: draws itself, and paths, on a matplotlib Axes (``pathbench show``,
  the report's maps);
* :class:`Reencodable`: the same problem in another encoding of its decision vectors
  (``load_problem(name, encoding=...)``);
* :class:`ExactCheckable`: an exact feasibility test beside the evaluated constraints;
* :class:`Floored`: a point no feasible point is below in every objective;
* :class:`Planar`: decision vectors that are polylines in a plane, with the world they
  lie in (planners that work in that world, and put their polylines back into the
  problem's encoding);
* :class:`WarmsUp`: loads what its evaluation needs once per process (compiled code)
  when asked, which :meth:`~pathbench.Algorithm.run` does before a run's clocks start.

A wrapper that forwards attributes to the problem it wraps
(:class:`~pathbench.problem.CountingProblem`) has the abilities of that problem.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

__all__ = [
    "Drawable",
    "ExactCheckable",
    "Floored",
    "Planar",
    "Reencodable",
    "Seedable",
    "WarmsUp",
]


@runtime_checkable
class Seedable(Protocol):
    """A problem that draws ``n`` decision vectors ``(n, n_var)`` to start a population from."""

    def seed_paths(self, n: int, rng: np.random.Generator) -> np.ndarray: ...


@runtime_checkable
class Drawable(Protocol):
    """A problem that draws itself (and the solutions ``X``, if given) on an Axes ``ax``."""

    def draw(self, ax: Any, X: Any = None, **options: Any) -> Any: ...


@runtime_checkable
class Reencodable(Protocol):
    """A problem with several encodings: ``encoding`` names its own, ``with_encoding``
    builds the same problem in another (with that encoding's options)."""

    encoding: str

    def with_encoding(self, encoding: str, **options: Any) -> Any: ...


@runtime_checkable
class ExactCheckable(Protocol):
    """A problem that tells, exactly, which rows of a batch ``X`` are feasible."""

    def exact_check(self, X: Any) -> np.ndarray: ...


@runtime_checkable
class Planar(Protocol):
    """A problem whose solutions are polylines in a plane.

    ``world`` is what they lie in (its ``bounds``, ``start``, ``target`` and an
    exact ``segments_free`` test); ``to_world(X)`` gives the polylines
    ``(N, vertices, 2)`` of a batch and ``encode(polylines)`` the decision
    vectors of polylines, ``(X, ok)`` with ``ok`` False where a polyline has
    none; ``encoding`` names the encoding.
    """

    world: Any
    encoding: str

    def to_world(self, X: Any) -> np.ndarray: ...

    def encode(self, polylines: Any) -> tuple[np.ndarray, np.ndarray]: ...


@runtime_checkable
class Floored(Protocol):
    """Knows a point that no feasible point is below in every objective (a study refuses a
    hypervolume reference point at or under it: every hypervolume would be 0)."""

    def objective_floor(self) -> tuple[float, ...]: ...


@runtime_checkable
class WarmsUp(Protocol):
    """A problem whose first evaluation in a process loads something (compiled kernels):
    ``warm_up()`` loads it now, and does nothing once it is loaded. Building the problem
    need not load it, so that a process that only builds or lists problems does not pay."""

    def warm_up(self) -> None: ...
