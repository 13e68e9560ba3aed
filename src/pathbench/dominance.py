"""Pareto dominance, the paper's constrained dominance, non-dominated filters, crowding.

All objectives are minimised. Functions take objective arrays of shape
``(n, k)`` and are vectorised over the rows.
"""

from __future__ import annotations

from typing import cast

import numpy as np

__all__ = [
    "dominates",
    "dominance_matrix",
    "constrained_dominates",
    "constrained_dominance_matrix",
    "non_dominated",
    "constrained_non_dominated",
    "crowding_distance",
]


def _as_2d(F) -> np.ndarray:
    F = np.asarray(F, dtype=float)
    if F.ndim == 1:
        F = F[None, :]
    if F.ndim != 2:
        raise ValueError(f"objective array must have shape (n, k), got {F.shape}")
    return F


def dominates(a, b) -> np.ndarray:
    """Pareto dominance of ``a`` over ``b``, row by row (broadcasting like numpy).

    ``a ≺ b`` iff ``a_k <= b_k`` for every k and ``a_k < b_k`` for at least one.
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape[-1] == 2 and b.shape[-1] == 2:
        # Two objectives, the common case on hot paths (archive upkeep):
        # element-wise comparisons avoid two reductions over a length-2 axis.
        a0, a1, b0, b1 = a[..., 0], a[..., 1], b[..., 0], b[..., 1]
        return (a0 <= b0) & (a1 <= b1) & ((a0 < b0) | (a1 < b1))
    return np.all(a <= b, axis=-1) & np.any(a < b, axis=-1)


def dominance_matrix(F) -> np.ndarray:
    """``D[i, j]`` is True iff row ``i`` Pareto-dominates row ``j``."""
    F = _as_2d(F)
    return dominates(F[:, None, :], F[None, :, :])


def constrained_dominates(Fa, cra, Fb, crb) -> np.ndarray:
    """The paper's constrained dominance of ``a`` over ``b``, row by row.

    ``a`` c-dominates ``b`` iff (1) ``f(a) ≺ f(b)`` and ``cr(a) <= cr(b)``, or
    (2) neither of ``f(a)``, ``f(b)`` dominates the other and ``cr(a) < cr(b)``.
    Unlike Deb's rule, a feasible solution does not beat an infeasible one
    whose objectives dominate it.
    """
    Fa, Fb = np.asarray(Fa, dtype=float), np.asarray(Fb, dtype=float)
    cra, crb = np.asarray(cra, dtype=float), np.asarray(crb, dtype=float)
    ab = dominates(Fa, Fb)
    ba = dominates(Fb, Fa)
    return (ab & (cra <= crb)) | (~ab & ~ba & (cra < crb))


def constrained_dominance_matrix(F, cr) -> np.ndarray:
    """``D[i, j]`` is True iff row ``i`` c-dominates row ``j``.

    C-dominance as in :func:`constrained_dominates`.
    """
    F = _as_2d(F)
    cr = np.asarray(cr, dtype=float).reshape(-1)
    if cr.shape[0] != F.shape[0]:
        raise ValueError(f"cr has {cr.shape[0]} values for {F.shape[0]} rows")
    P = dominance_matrix(F)
    less = cr[:, None] < cr[None, :]
    less_eq = cr[:, None] <= cr[None, :]
    return (P & less_eq) | (~P & ~P.T & less)


def non_dominated(F) -> np.ndarray:
    """Boolean mask of the rows that no other row Pareto-dominates.

    Equal rows do not dominate each other, so duplicates are all kept. Two
    objectives take an O(n log n) sweep; more take the O(n²) matrix.
    """
    F = _as_2d(F)
    n = F.shape[0]
    if n == 0:
        return np.zeros(0, dtype=bool)
    if F.shape[1] != 2:
        # A 2-D matrix reduced along one axis is an array, not the scalar the stubs allow.
        return cast(np.ndarray, ~dominance_matrix(F).any(axis=0))
    order = np.lexsort((F[:, 1], F[:, 0]))
    S = F[order]
    # A row is dominated iff some row before its group of equal rows (in
    # lexicographic order) has a second objective no larger than its own.
    new_group = np.ones(n, dtype=bool)
    new_group[1:] = np.any(S[1:] != S[:-1], axis=1)
    group_start = np.maximum.accumulate(np.where(new_group, np.arange(n), 0))
    prefix_min = np.minimum.accumulate(S[:, 1])
    before = np.full(n, np.inf)
    has_before = group_start > 0
    before[has_before] = prefix_min[group_start[has_before] - 1]
    keep_sorted = before > S[:, 1]
    mask = np.empty(n, dtype=bool)
    mask[order] = keep_sorted
    return mask


def constrained_non_dominated(F, cr) -> np.ndarray:
    """Boolean mask of the rows that no other row c-dominates."""
    F = _as_2d(F)
    if F.shape[0] == 0:
        return np.zeros(0, dtype=bool)
    # A 2-D matrix reduced along one axis is an array, not the scalar the stubs allow.
    return cast(np.ndarray, ~constrained_dominance_matrix(F, cr).any(axis=0))


def crowding_distance(F) -> np.ndarray:
    """NSGA-II crowding distance of each row.

    Per objective, the rows are sorted; the two extremes get infinity and the
    others the gap between their neighbours divided by the objective's range.
    An objective of zero range is skipped. With two rows or fewer, every
    distance is infinite. Among equal values the sort is stable, so the
    result is deterministic.
    """
    F = _as_2d(F)
    n, k = F.shape
    if n <= 2:
        return np.full(n, np.inf)
    distance = np.zeros(n)
    for j in range(k):  # k is the number of objectives (2), not the population
        order = np.argsort(F[:, j], kind="stable")
        values = F[order, j]
        span = values[-1] - values[0]
        if span <= 0:
            continue
        distance[order[0]] = np.inf
        distance[order[-1]] = np.inf
        distance[order[1:-1]] += (values[2:] - values[:-2]) / span
    return distance
