"""Per-column segment tables of a path problem restricted to a lattice of ordinates.

With every ordinate ``y_1 .. y_m`` restricted to ``levels`` evenly spaced
values from ``y_low`` to ``y_up``, a path is a walk through ``m`` layers and
each of its ``m + 1`` segments is an entry of one column's table: a vector for
the first column (from S, ``y_0 = 0``) and the last (to T), a
``levels x levels`` matrix for each inner column. The numbers come from the
problem's own :meth:`segment_quantities`, so they are the model's.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pathbench import CountingProblem, ValidationError

__all__ = [
    "SegmentTables",
    "Stopped",
    "check",
    "covers_every_row",
    "lattice_values",
    "path_model",
    "row_midpoints",
    "segment_tables",
]


class Stopped(Exception):  # noqa: N818 - a signal, not an error
    """A lattice's work was stopped by its stop rule (a seconds budget spent)."""


def check(stop: Callable[[], bool] | None) -> None:
    """Raise :class:`Stopped` when ``stop`` is given and says the time is spent."""
    if stop is not None and stop():
        raise Stopped


@dataclass(frozen=True)
class SegmentTables:
    """Segment length and danger per column; a blocked segment has danger ``inf``.

    ``inner_*[c, a, b]`` is the segment of column ``c + 1`` from level ``a``
    on line ``c + 1`` to level ``b`` on line ``c + 2``.
    """

    values: np.ndarray  # (levels,)
    first_length: np.ndarray  # (levels,)
    first_danger: np.ndarray
    inner_length: np.ndarray  # (m - 1, levels, levels)
    inner_danger: np.ndarray
    last_length: np.ndarray  # (levels,)
    last_danger: np.ndarray

    @property
    def levels(self) -> int:
        return len(self.values)

    @property
    def n_lines(self) -> int:
        return self.inner_length.shape[0] + 1

    def thresholds(self) -> np.ndarray:
        """Every distinct finite segment danger, ascending."""
        parts = [self.first_danger, self.last_danger, self.inner_danger.ravel()]
        values = np.unique(np.concatenate(parts))
        return values[np.isfinite(values)]

    def path_objectives(self, indices: np.ndarray) -> tuple[float, float]:
        """Length and danger of the lattice path with level ``indices`` (m,), from the tables."""
        indices = np.asarray(indices)
        columns = np.arange(len(indices) - 1)
        length = (
            self.first_length[indices[0]]
            + self.inner_length[columns, indices[:-1], indices[1:]].sum()
            + self.last_length[indices[-1]]
        )
        danger = max(
            self.first_danger[indices[0]],
            self.inner_danger[columns, indices[:-1], indices[1:]].max(initial=0.0),
            self.last_danger[indices[-1]],
        )
        return float(length), float(danger)


def path_model(problem):
    """The path-planning problem behind ``problem`` (unwrapping counters), or a ValidationError."""
    inner = problem
    while isinstance(inner, CountingProblem):
        inner = inner.inner
    needed = ("segment_quantities", "m", "y_bounds", "x_lines", "n_rows", "rows_of")
    missing = [name for name in needed if not hasattr(inner, name)]
    if missing:
        raise ValidationError(
            f"lattice: works on path-planning problems only; problem "
            f"{getattr(problem, 'name', '') or type(inner).__name__!r} ({type(inner).__name__}) "
            f"has no per-segment model (missing {', '.join(missing)})"
        )
    return inner


def _with_blocked(length, danger, occupied):
    return length, np.where(occupied > 0, np.inf, danger)


def row_midpoints(model) -> np.ndarray:
    """The ordinate in the middle of each grid row of ``model``, ascending (one per row)."""
    low, up = model.y_bounds
    n = int(model.n_rows)
    return low + (np.arange(n) + 0.5) * ((up - low) / n)


def lattice_values(model, levels: int | str, *, rows: bool = False) -> np.ndarray:
    """The ordinates of a lattice, ascending and distinct.

    ``levels`` evenly spaced values from ``y_low`` to ``y_up`` inclusive, plus,
    with ``rows``, the midpoint of every grid row that holds none of them; or,
    for ``levels="rows"``, the row midpoints alone.
    """
    if isinstance(levels, str):
        return row_midpoints(model)
    low, up = model.y_bounds
    values = np.linspace(low, up, int(levels))
    if rows:
        missing = np.setdiff1d(np.arange(model.n_rows), model.rows_of(values))
        values = np.union1d(values, row_midpoints(model)[missing])
    return values


def covers_every_row(model, values: np.ndarray) -> bool:
    """Whether every grid row holds at least one of ``values`` (the lattice is then complete).

    The constraint cr of a path depends only on the row of each of its
    ordinates, so a path is feasible iff the lattice path through one
    ordinate of the same rows is: a lattice holding an ordinate in every row
    has a feasible path iff the problem has one.
    """
    return bool(np.unique(model.rows_of(values)).size == model.n_rows)


def segment_tables(
    model, levels: int | np.ndarray, stop: Callable[[], bool] | None = None
) -> SegmentTables:
    """The segment tables of a path-planning problem on a lattice.

    ``levels`` is a number of evenly spaced ordinates from ``y_low`` to ``y_up``,
    or the ordinates themselves (ascending). ``stop`` is asked before each
    column's table (:class:`Stopped` is raised once it says the time is spent).
    """
    low, up = model.y_bounds
    if np.ndim(levels) == 0:
        values = np.linspace(low, up, int(levels))
    else:
        values = np.asarray(levels, dtype=float)
    m = model.m
    first_length, first_danger = _with_blocked(*model.segment_quantities(0, 0.0, values))
    last_length, last_danger = _with_blocked(*model.segment_quantities(m, values, 0.0))
    inner_length = np.empty((m - 1, len(values), len(values)))
    inner_danger = np.empty((m - 1, len(values), len(values)))
    for c in range(1, m):  # one vectorised table per column
        check(stop)
        inner_length[c - 1], inner_danger[c - 1] = _with_blocked(
            *model.segment_quantities(c, values[:, None], values[None, :])
        )
    return SegmentTables(
        values, first_length, first_danger, inner_length, inner_danger, last_length, last_danger
    )
