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

    def __init__(self, F: np.ndarray):
        self.F = F.T.tolist()  # per objective, a list of values
        self.alive = list(range(F.shape[0]))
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
    """
    if len(F) == 0:
        return archive
    X = np.concatenate([archive.X, X])
    F = np.concatenate([archive.F, F])
    cr = np.concatenate([archive.cr, cr])
    keep = np.flatnonzero(constrained_non_dominated(F, cr) if constrained else non_dominated(F))
    keep = keep[drop_duplicates(F[keep])]
    keep = keep[truncate(F[keep], capacity, truncation)]
    return Archive.of(X[keep], F[keep], cr[keep])
