"""Fewer vertices for a free path, keeping it free of the obstacles and of its cap's discs.

A path planned around a disc follows the disc's circumscribed polygon, one
vertex per side, so it may have many more vertices than a "waypoints"
encoding holds. The encoding's own simplification drops vertices by
shortcuts that are free of obstacles only, so a shortcut may cut into the
disc and raise the danger degree above the cap. :func:`reduce_vertices`
brings a path to at most ``k`` inner vertices with two moves, each taken
only when the segments it makes pass the exact test ``free(a, b)``
(obstacles and the cap's discs):

* **drop** inner vertex ``v_i`` for the segment ``v_{i-1} v_{i+1}``
  (never longer);
* **merge** inner vertices ``v_i, v_{i+1}`` into the point where the lines
  ``v_{i-1} v_i`` and ``v_{i+2} v_{i+1}`` meet, ahead of both: around a disc
  those lines are tangents of the disc, and so are the longer segments on
  them (this coarsens the polygon; the path gets longer).

Each step takes the move that adds the least length (drops first). The
result is free by the same test as each move; it is a heuristic (no bound on
how much longer it is than the shortest path with ``k`` inner vertices).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["disc_free", "reduce_vertices"]

SegmentTest = Callable[[np.ndarray, np.ndarray], np.ndarray]


def disc_free(free: SegmentTest, centres, radii) -> SegmentTest:
    """``free`` and, for each segment, a distance of at least ``radii[j]`` to ``centres[j]``."""
    from .grid import segment_disc_distance

    centres = np.asarray(centres, float).reshape(-1, 2)
    radii = np.asarray(radii, float).reshape(-1)

    def test(a, b) -> np.ndarray:
        ok = np.asarray(free(a, b), bool)
        if len(centres):
            ok &= np.all(segment_disc_distance(a, b, centres) >= radii[None, :], axis=1)
        return ok

    return test


def _lengths(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.hypot(*(np.asarray(b) - np.asarray(a)).T)


def _merge_points(path: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each i in 1..n-3: where lines (v_{i-1}, v_i) and (v_{i+2}, v_{i+1}) meet, and
    whether they meet ahead of v_i and v_{i+1} (NaN and False where they do not)."""
    p, q = path[:-3], path[3:]
    d1, d2 = path[1:-2] - p, path[2:-1] - q
    cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    rel = q - p
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (rel[:, 0] * d2[:, 1] - rel[:, 1] * d2[:, 0]) / cross
        t = (rel[:, 0] * d1[:, 1] - rel[:, 1] * d1[:, 0]) / cross
    ok = np.isfinite(s) & np.isfinite(t) & (s >= 1.0 - 1e-12) & (t >= 1.0 - 1e-12)
    x = np.where(ok[:, None], p + np.where(ok, s, 0.0)[:, None] * d1, np.nan)
    return x, ok


def reduce_vertices(path, k: int, free: SegmentTest) -> np.ndarray | None:
    """``path`` with at most ``k`` inner vertices, by drops and merges free by ``free``; None
    when no move is left before that."""
    path = np.asarray(path, float).reshape(-1, 2)
    while len(path) - 2 > k:
        n = len(path)
        seg = _lengths(path[:-1], path[1:])
        # Drops: the cost is the length added (<= 0).
        drop_cost = _lengths(path[:-2], path[2:]) - seg[:-1] - seg[1:]
        drop_ok = free(path[:-2], path[2:])
        best_drop = np.where(drop_ok, drop_cost, np.inf)
        i = int(np.argmin(best_drop))
        if np.isfinite(best_drop[i]) and best_drop[i] <= 1e-12:
            path = np.delete(path, i + 1, axis=0)
            continue
        # Merges (n >= 4 here, since k >= 1 is exceeded): vertices i+1, i+2 by point x[i].
        merge_cost = np.full(n - 3, np.inf)
        x, ahead = _merge_points(path) if n >= 4 else (np.empty((0, 2)), np.zeros(0, bool))
        idx = np.flatnonzero(ahead)
        if len(idx):
            ok = free(path[idx], x[idx]) & free(x[idx], path[idx + 3])
            idx = idx[ok]
            merge_cost[idx] = (
                _lengths(path[idx], x[idx])
                + _lengths(x[idx], path[idx + 3])
                - seg[idx]
                - seg[idx + 1]
                - seg[idx + 2]
            )
        candidates = np.concatenate([best_drop, merge_cost])
        j = int(np.argmin(candidates))
        if not np.isfinite(candidates[j]):
            return None
        if j < len(best_drop):
            path = np.delete(path, j + 1, axis=0)
        else:
            m = j - len(best_drop)
            path = np.vstack([path[: m + 1], x[m][None], path[m + 3 :]])
    return path
