"""The two external archives of MPSO: feasible and infeasible non-dominated sets.

An archive is a small set (capacity 8 by default, at most capacity + swarm
size points while it is being updated), so the upkeep works on whole arrays
and recomputes crowding distances from scratch after each removal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pathbench.dominance import constrained_non_dominated, crowding_distance, non_dominated

__all__ = ["Archive", "drop_duplicates", "truncate", "truncate_naive", "update_archive"]

TRUNCATIONS = ("iterative", "one-shot")


@dataclass(frozen=True)
class Archive:
    """Members' positions ``X`` (n, d), objectives ``F`` (n, k), blocked degrees ``cr`` (n,).

    ``crowding`` holds the members' crowding distances, computed once when the
    archive is built, since leader selection reads them for every particle.
    """

    X: np.ndarray
    F: np.ndarray
    cr: np.ndarray
    crowding: np.ndarray

    @classmethod
    def empty(cls, n_var: int, n_obj: int) -> Archive:
        return cls(np.empty((0, n_var)), np.empty((0, n_obj)), np.empty(0), np.empty(0))

    @classmethod
    def of(cls, X: np.ndarray, F: np.ndarray, cr: np.ndarray) -> Archive:
        return cls(X, F, cr, crowding_distance(F) if len(F) else np.empty(0))

    def __len__(self) -> int:
        return self.F.shape[0]


def drop_duplicates(F: np.ndarray) -> np.ndarray:
    """Indices of the rows of ``F`` that equal no earlier row (first occurrences, in order)."""
    n = F.shape[0]
    if n < 2:
        return np.arange(n)
    order = np.lexsort(F.T[::-1])  # stable: equal rows keep their original order
    S = F[order]
    repeated = np.zeros(n, dtype=bool)
    repeated[1:] = np.all(S[1:] == S[:-1], axis=1)
    return np.sort(order[~repeated])


def truncate(F: np.ndarray, capacity: int, method: str = "iterative") -> np.ndarray:
    """Indices (in increasing order) of the ``capacity`` rows of ``F`` kept by crowding.

    ``iterative`` removes the row of smallest crowding distance, recomputes the
    distances of the rest, and repeats; ``one-shot`` computes the distances
    once and keeps the largest. Ties go to the earlier row (archive members
    come before newcomers), so the result is deterministic.
    """
    n = F.shape[0]
    if n <= capacity:
        return np.arange(n)
    if method == "one-shot":
        order = np.argsort(-crowding_distance(F), kind="stable")
        return np.sort(order[:capacity])
    if method != "iterative":
        raise ValueError(f"truncation must be one of {TRUNCATIONS}, got {method!r}")
    return _IterativeCrowding(F).truncate(capacity)


def truncate_naive(F: np.ndarray, capacity: int) -> np.ndarray:
    """Iterative truncation by recomputing every distance after each removal (the reference)."""
    keep = np.arange(F.shape[0])
    while keep.size > capacity:
        keep = np.delete(keep, np.argmin(crowding_distance(F[keep])))
    return keep


class _IterativeCrowding:
    """Crowding distances kept up to date while rows are removed one at a time.

    Gives exactly what recomputing :func:`crowding_distance` on the remaining
    rows gives (same values, same ties, same order of summation), but a
    removal costs O(k) plus a scan: per objective the rows sit in a doubly
    linked list in sorted order (the stable order of a subset is the
    subsequence of the stable order of the whole), and removing an inner row
    changes only its two neighbours. When the smallest distance is infinite
    (every remaining row is an extreme), a removal can change a range, and
    everything is rebuilt. Plain Python floats: on a few dozen rows this is
    several times faster than numpy calls on tiny arrays.
    """

    def __init__(self, F: np.ndarray | None, columns: list[list[float]] | None = None):
        # Per objective, a list of values (given as such, or taken from the array F).
        if columns is None:
            assert F is not None, "_IterativeCrowding needs F or columns"
            columns = F.T.tolist()
        self.F = columns
        self.alive = list(range(len(self.F[0]) if self.F else 0))
        self._build()

    def _build(self) -> None:
        F, alive = self.F, self.alive
        k, n = len(F), len(F[0]) if F else 0
        self.prev = [[-1] * n for _ in range(k)]
        self.next = [[-1] * n for _ in range(k)]
        self.span = [0.0] * k
        self.C = [[0.0] * n for _ in range(k)]
        inf = float("inf")
        for j, values in enumerate(F):  # objectives, not rows
            if len(alive) <= 2:
                for i in alive:
                    self.C[j][i] = inf
                continue
            order = sorted(alive, key=values.__getitem__)  # stable, like argsort(kind="stable")
            prev, nxt, C = self.prev[j], self.next[j], self.C[j]
            for a, b in zip(order, order[1:], strict=False):
                nxt[a], prev[b] = b, a
            span = values[order[-1]] - values[order[0]]
            self.span[j] = span
            if span > 0:
                for p, i, q in zip(order, order[1:], order[2:], strict=False):
                    C[i] = (values[q] - values[p]) / span
                C[order[0]] = C[order[-1]] = inf
        self.distance = [0.0] * n
        for i in alive:
            total = 0.0
            for j in range(k):
                total += self.C[j][i]
            self.distance[i] = total

    def _refresh(self, j: int, i: int) -> None:
        p, q = self.prev[j][i], self.next[j][i]
        if p < 0 or q < 0:
            return  # an extreme stays infinite
        values = self.F[j]
        self.C[j][i] = (values[q] - values[p]) / self.span[j]
        total = 0.0
        for Cj in self.C:
            total += Cj[i]
        self.distance[i] = total

    def remove_one(self) -> None:
        distance = self.distance
        r = min(self.alive, key=distance.__getitem__)  # the first of equal minima
        self.alive.remove(r)
        if distance[r] == float("inf") or len(self.alive) <= 2:
            self._build()
            return
        for j, span in enumerate(self.span):
            if span > 0:
                p, q = self.prev[j][r], self.next[j][r]
                self.next[j][p], self.prev[j][q] = q, p
                self._refresh(j, p)
                self._refresh(j, q)

    def truncate(self, capacity: int) -> np.ndarray:
        while len(self.alive) > capacity:
            self.remove_one()
        return np.array(self.alive, dtype=np.intp)


def update_archive(
    archive: Archive,
    X: np.ndarray,
    F: np.ndarray,
    cr: np.ndarray,
    *,
    capacity: int,
    constrained: bool,
    truncation: str = "iterative",
) -> Archive:
    """The archive after merging the candidates ``(X, F, cr)`` into it.

    Keeps the non-dominated members of the union (Pareto dominance on ``F``
    for the feasible archive, the paper's constrained dominance with ``cr``
    when ``constrained``), drops repeated objective vectors (the first
    occurrence stays, so an existing member beats a newcomer), and truncates
    to ``capacity`` by crowding distance.

    With two objectives the whole upkeep runs on Python floats (a few dozen
    rows, where the fixed cost of each NumPy call dominates); it gives
    exactly what the array functions of :mod:`pathbench.dominance` give,
    which other numbers of objectives use.
    """
    if len(F) == 0:
        return archive
    X = np.concatenate([archive.X, X])
    F = np.concatenate([archive.F, F])
    cr = np.concatenate([archive.cr, cr])
    if F.shape[1] != 2:
        rows = np.flatnonzero(constrained_non_dominated(F, cr) if constrained else non_dominated(F))
        rows = rows[drop_duplicates(F[rows])]
        rows = rows[truncate(F[rows], capacity, truncation)]
        return Archive.of(X[rows], F[rows], cr[rows])
    f0, f1 = F.T.tolist()
    if constrained:
        keep = _c_non_dominated_2d(f0, f1, cr.tolist())
    else:
        keep = _non_dominated_2d(f0, f1, range(len(f0)))
    keep = _first_of_equal(f0, f1, keep)
    if len(keep) > capacity:
        if truncation not in TRUNCATIONS:
            raise ValueError(f"truncation must be one of {TRUNCATIONS}, got {truncation!r}")
        if truncation == "one-shot":
            kept = truncate(F[keep], capacity, truncation).tolist()
        else:
            crowd = _IterativeCrowding(None, [[f0[i] for i in keep], [f1[i] for i in keep]])
            crowd.truncate(capacity)
            kept = crowd.alive
        keep = [keep[i] for i in kept]
    crowding = _crowding_2d([f0[i] for i in keep], [f1[i] for i in keep])
    index = np.array(keep, dtype=np.intp)
    return Archive(X[index], F[index], cr[index], np.array(crowding, dtype=float))


def _non_dominated_2d(f0, f1, rows) -> list[int]:
    """The ``rows`` that no other of ``rows`` Pareto-dominates, in order (two objectives).

    :func:`pathbench.dominance.non_dominated`'s sweep: in lexicographic
    order, a row is dominated iff some row before its group of equal rows
    has a second objective no larger than its own.
    """
    order = sorted(rows, key=lambda i: (f0[i], f1[i]))  # stable, like lexsort
    kept = []
    best = float("inf")  # smallest second objective before the current group
    group_best = float("inf")  # ... within the current group
    previous = None
    for i in order:
        point = (f0[i], f1[i])
        if point != previous:
            best = min(best, group_best)
            group_best = float("inf")
            previous = point
        if best > point[1]:
            kept.append(i)
        group_best = min(group_best, point[1])
    kept.sort()
    return kept


def _c_non_dominated_2d(f0, f1, cr) -> list[int]:
    """The rows that no other row c-dominates, in order (two objectives).

    ``a`` c-dominates ``b`` iff (``f(a) ≺ f(b)`` and ``cr(a) <= cr(b)``) or
    (neither dominates and ``cr(a) < cr(b)``). That is: some ``a`` of equal
    ``cr`` Pareto-dominates ``b``, or some ``a`` of smaller ``cr`` is not
    Pareto-dominated by ``b``. So ``b`` survives iff it is non-dominated
    among the rows of its ``cr`` and dominates every row of smaller ``cr``
    (no larger than their smallest objectives, and equal to none of them).
    The same mask as :func:`pathbench.dominance.constrained_non_dominated`,
    in O(n log n) instead of a pairwise matrix.
    """
    n = len(cr)
    by_cr = sorted(range(n), key=cr.__getitem__)
    kept = []
    low0 = low1 = float("inf")  # smallest objectives over the rows of smaller cr
    seen = set()  # their points
    start = 0
    while start < n:
        stop = start + 1
        while stop < n and cr[by_cr[stop]] == cr[by_cr[start]]:
            stop += 1
        group = by_cr[start:stop]
        # Mostly one row per cr (blocked degrees rarely tie): no sweep needed there.
        for i in group if stop - start == 1 else _non_dominated_2d(f0, f1, group):
            if f0[i] <= low0 and f1[i] <= low1 and (f0[i], f1[i]) not in seen:
                kept.append(i)
        for i in group:
            low0, low1 = min(low0, f0[i]), min(low1, f1[i])
            seen.add((f0[i], f1[i]))
        start = stop
    kept.sort()
    return kept


def _first_of_equal(f0, f1, rows) -> list[int]:
    """The ``rows`` whose objective vector equals that of no earlier one of ``rows``."""
    seen = set()
    out = []
    for i in rows:
        point = (f0[i], f1[i])
        if point not in seen:
            seen.add(point)
            out.append(i)
    return out


def _crowding_2d(f0, f1) -> list[float]:
    """:func:`pathbench.dominance.crowding_distance` of two objectives, on Python floats."""
    n = len(f0)
    inf = float("inf")
    if n <= 2:
        return [inf] * n
    distance = [0.0] * n
    for values in (f0, f1):
        order = sorted(range(n), key=values.__getitem__)  # stable, like argsort(kind="stable")
        span = values[order[-1]] - values[order[0]]
        if span <= 0:
            continue
        distance[order[0]] = inf
        distance[order[-1]] = inf
        for p, i, q in zip(order, order[1:], order[2:], strict=False):
            distance[i] += (values[q] - values[p]) / span
    return distance
