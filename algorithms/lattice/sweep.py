"""The exact bi-objective sweep over a lattice: layered shortest paths under a danger cap.

Length adds over segments and danger is the largest segment danger, so the
Pareto front of (length, danger) over lattice paths is traced by solving,
for a cap ``tau`` on segment danger, the shortest path through segments of
danger at most ``tau``, with ties in length broken by the smaller bottleneck
danger (the lexicographic order is kept by both operations, so a layered
dynamic programme is exact). The path found is a front point ``(L, D)``;
every path with danger below ``D`` is longer than ``L``, so the next cap is
the largest segment danger below ``D``. The sweep stops when no path fits
under the cap: it solves one programme per front point, plus one.

Lengths that are equal in exact arithmetic may differ by rounding once
summed in another order; two lengths within ``tol`` count as tied.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .tables import SegmentTables, Stopped, check

__all__ = ["CappedLattice", "LatticeFront", "Stopped", "shortest_under_cap", "pareto_sweep"]


@dataclass(frozen=True)
class LatticeFront:
    """Front points by decreasing danger: level indices ``(k, m)``, lengths, dangers."""

    indices: np.ndarray
    length: np.ndarray
    danger: np.ndarray
    sweeps: int
    #: The sweep was stopped (its stop rule) before its last programme: the points are
    #: front points, the most dangerous ones, but the front may go on below them.
    stopped: bool = False


def _relax(best_len, best_bot, seg_len, seg_danger, tol):
    """One layer of the programme: the best (length, bottleneck) label of each next node.

    ``best_len``/``best_bot`` are ``(levels,)`` over the previous layer's
    nodes; ``seg_len`` ``(levels, k)`` holds the lengths of the segments to
    the ``k`` next nodes, ``inf`` where a segment is over the cap. A label's
    length is the shortest into the node; its bottleneck is the smallest
    among the tight segments into it, those whose candidate length is within
    ``tol`` of the shortest. Only the dense pass finds the shortest; the
    bottleneck works on the few tight segments. Returns the labels and the
    tight segments ``(parent, node, bottleneck)``.
    """
    cand = best_len[:, None] + seg_len
    shortest = cand.min(axis=0)
    # An unreachable node (shortest = inf) has no tight segment.
    limit = np.where(np.isfinite(shortest), shortest + tol, -np.inf)
    parent, node = np.divmod(np.flatnonzero(cand <= limit), cand.shape[1])  # 1-d is much faster
    bottleneck = np.maximum(best_bot[parent], seg_danger[parent, node])
    best_bot = np.full(seg_len.shape[1], np.inf)
    np.minimum.at(best_bot, node, bottleneck)
    return shortest, best_bot, (parent, node, bottleneck)


def _parent(tight, node: int) -> int:
    """The parent of ``node`` along its label: the tight segment into it of least bottleneck."""
    parent, into, bottleneck = tight
    candidates = np.flatnonzero(into == node)
    return int(parent[candidates[bottleneck[candidates].argmin()]])


class CappedLattice:
    """Segment tables with the segments over a danger cap masked out, for a decreasing cap.

    The masked lengths are kept per column and only the segments newly over
    the cap are masked at each lowering, so across a whole sweep every
    segment is masked once.

    ``stop`` (a predicate, True once the time is spent) is asked column by
    column while the lattice is built, lowered or searched; once it says so,
    :class:`Stopped` is raised. Without it the work is the same, in one go.
    """

    def __init__(self, tables: SegmentTables, stop: Callable[[], bool] | None = None):
        self.tables = tables
        self.stop = stop
        self.first = tables.first_length.copy()
        self.last = tables.last_length[:, None].copy()
        self.inner = tables.inner_length.copy()
        inner_danger = tables.inner_danger.reshape(len(self.inner), tables.levels**2)
        # Per column, flat indices of its segments by decreasing danger (blocked first).
        if stop is None:
            self._order = np.argsort(-inner_danger, axis=1, kind="stable")
        else:  # the same sort, a column at a time
            self._order = np.empty(inner_danger.shape, dtype=np.intp)
            for c in range(len(inner_danger)):
                check(stop)
                self._order[c] = np.argsort(-inner_danger[c], kind="stable")
        self._negated = -np.take_along_axis(inner_danger, self._order, axis=1)  # ascending
        self._masked = np.zeros(len(self.inner), dtype=np.intp)
        self.cap = np.inf
        self.lower(np.inf)

    def lower(self, cap: float) -> None:
        """Mask every segment of danger above ``cap`` (never unmasks)."""
        if cap > self.cap:
            raise ValueError(f"the cap only goes down: {cap} after {self.cap}")
        self.cap = cap
        t = self.tables
        self.first[t.first_danger > cap] = np.inf
        self.last[t.last_danger > cap, 0] = np.inf
        flat = self.inner.reshape(len(self.inner), t.levels**2)
        for c in range(len(flat)):
            check(self.stop)
            over = int(np.searchsorted(self._negated[c], -cap, side="left"))
            if over > self._masked[c]:
                flat[c, self._order[c, self._masked[c] : over]] = np.inf
                self._masked[c] = over

    def shortest(self, tol: float):
        """The lexicographically best path under the cap, ``(indices (m,), length, danger)``.

        None when no path fits under the cap.
        """
        t = self.tables
        best_len, best_bot = self.first, t.first_danger
        tight = []
        for c in range(len(self.inner)):
            check(self.stop)
            best_len, best_bot, edges = _relax(
                best_len, best_bot, self.inner[c], t.inner_danger[c], tol
            )
            tight.append(edges)
        total, _, edges = _relax(best_len, best_bot, self.last, t.last_danger[:, None], tol)
        if not np.isfinite(total[0]):
            return None
        indices = np.empty(len(tight) + 1, dtype=np.intp)
        indices[-1] = _parent(edges, 0)
        for c in range(len(tight) - 1, -1, -1):  # walk back along the labels
            indices[c] = _parent(tight[c], indices[c + 1])
        length, danger = t.path_objectives(indices)
        return indices, length, danger


def shortest_under_cap(tables: SegmentTables, tau: float, tol: float):
    """The lexicographically best lattice path using segments of danger <= ``tau``, or None.

    Returns ``(indices (m,), length, danger)``.
    """
    lattice = CappedLattice(tables)
    lattice.lower(tau)
    return lattice.shortest(tol)


def pareto_sweep(
    tables: SegmentTables, tol: float, stop: Callable[[], bool] | None = None
) -> LatticeFront:
    """The exact Pareto front of (length, danger) over the feasible lattice paths.

    With ``stop`` (see :class:`CappedLattice`), a sweep stopped inside a
    programme returns the points found before it (``stopped`` True); one
    stopped while the lattice is built raises :class:`Stopped`.
    """
    thresholds = tables.thresholds()
    found_indices, lengths, dangers = [], [], []
    sweeps = 0
    position = len(thresholds) - 1
    lattice = CappedLattice(tables, stop)
    stopped = False
    while position >= 0:
        sweeps += 1
        try:
            lattice.lower(thresholds[position])
            best = lattice.shortest(tol)
        except Stopped:
            stopped = True
            break
        if best is None:
            break
        indices, length, danger = best
        found_indices.append(indices)
        lengths.append(length)
        dangers.append(danger)
        position = int(np.searchsorted(thresholds, danger, side="left")) - 1
    m = tables.n_lines
    if not lengths:
        return LatticeFront(
            np.empty((0, m), dtype=np.intp), np.empty(0), np.empty(0), sweeps, stopped
        )
    length = np.array(lengths)
    danger = np.array(dangers)
    # A point is dropped when a later (less dangerous) point is no longer, up to tol.
    later_shortest = np.minimum.accumulate(length[::-1])[::-1]
    keep = np.ones(len(length), dtype=bool)
    keep[:-1] = length[:-1] < later_shortest[1:] - tol
    return LatticeFront(np.array(found_indices)[keep], length[keep], danger[keep], sweeps, stopped)
