"""Vectorised segment tests and path shortcutting for planners that work in the plane.

Every function takes segments as two ``(M, 2)`` arrays of end points
``a[i] -> b[i]`` and answers for all of them at once; a zero-length segment
(``a[i] == b[i]``) is the point itself.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = [
    "SegmentTest",
    "segments_clear_of_boxes",
    "segments_clear_of_discs",
    "segments_inside_bounds",
    "shortcut",
]

SegmentTest = Callable[[np.ndarray, np.ndarray], np.ndarray]


def segments_clear_of_discs(a, b, centers, radii) -> np.ndarray:
    """(M,) True where segment ``a[i] -> b[i]`` enters no open disc.

    A segment enters disc ``j`` when its distance to ``centers[j]`` is below
    ``radii[j]``; touching the circle is allowed. With no discs every segment
    is clear.
    """
    a = np.asarray(a, dtype=float).reshape(-1, 2)
    b = np.asarray(b, dtype=float).reshape(-1, 2)
    centers = np.asarray(centers, dtype=float).reshape(-1, 2)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    if len(centers) == 0:
        return np.ones(len(a), dtype=bool)
    d = b - a  # (M, 2)
    dd = np.einsum("ij,ij->i", d, d)[:, None]  # (M, 1)
    ac = centers[None, :, :] - a[:, None, :]  # (M, K, 2)
    dot = np.einsum("mkj,mj->mk", ac, d)
    t = np.divide(dot, dd, out=np.zeros_like(dot), where=dd > 0)
    np.clip(t, 0.0, 1.0, out=t)
    gap = ac - t[..., None] * d[:, None, :]
    squared = np.einsum("mkj,mkj->mk", gap, gap)
    return np.all(squared >= radii[None, :] ** 2, axis=1)


def segments_clear_of_boxes(a, b, boxes) -> np.ndarray:
    """(M,) True where segment ``a[i] -> b[i]`` meets no closed box ``(xmin, ymin, xmax, ymax)``.

    Liang-Barsky clipping: the segment meets a box when the parameter
    intervals on which it lies within the box's x and y slabs overlap
    inside ``[0, 1]``. Touching a box's edge counts as meeting it.
    """
    a = np.asarray(a, dtype=float).reshape(-1, 2)
    b = np.asarray(b, dtype=float).reshape(-1, 2)
    boxes = np.asarray(boxes, dtype=float).reshape(-1, 4)
    if len(boxes) == 0:
        return np.ones(len(a), dtype=bool)
    lo = np.zeros((len(a), len(boxes)))
    hi = np.ones((len(a), len(boxes)))
    for axis in (0, 1):
        start = a[:, axis : axis + 1]  # (M, 1)
        step = (b - a)[:, axis : axis + 1]
        low, high = boxes[None, :, axis], boxes[None, :, axis + 2]
        moving = step != 0
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            t1 = np.where(moving, (low - start) / step, -np.inf)
            t2 = np.where(moving, (high - start) / step, np.inf)
        inside_slab = (start >= low) & (start <= high)
        enter = np.where(moving, np.minimum(t1, t2), np.where(inside_slab, -np.inf, np.inf))
        leave = np.where(moving, np.maximum(t1, t2), np.where(inside_slab, np.inf, -np.inf))
        np.maximum(lo, enter, out=lo)
        np.minimum(hi, leave, out=hi)
    return ~np.any(lo <= hi, axis=1)


def segments_inside_bounds(a, b, bounds) -> np.ndarray:
    """(M,) True where both ends (hence, the box being convex, the segment) lie in ``bounds``."""
    xmin, ymin, xmax, ymax = bounds
    a = np.asarray(a, dtype=float).reshape(-1, 2)
    b = np.asarray(b, dtype=float).reshape(-1, 2)
    pts = np.concatenate([a[:, None], b[:, None]], axis=1)  # (M, 2, 2)
    inside = (
        (pts[..., 0] >= xmin)
        & (pts[..., 0] <= xmax)
        & (pts[..., 1] >= ymin)
        & (pts[..., 1] <= ymax)
    )
    return inside.all(axis=1)


def shortcut(path, free: SegmentTest, allowance: int) -> tuple[np.ndarray, int]:
    """Greedy shortcut of a free polyline: from each kept vertex, jump to the farthest visible one.

    From the current vertex ``i`` every later vertex ``j > i + 1`` is tested
    in one vectorised call (``free(a, b)`` over the segments ``p_i -> p_j``)
    and the farthest free one is kept; the segment to ``i + 1`` is free
    already, since the input is. The result is feasible whenever the input
    is, no longer than it (triangle inequality) and keeps both ends. Returns
    ``(path, tests)``; it stops shortcutting, keeping the rest of the path
    as it is, before a call would take the tests past ``allowance``.
    """
    path = np.asarray(path, dtype=float)
    kept = [0]
    tests = 0
    i, last = 0, len(path) - 1
    while i < last:
        candidates = np.arange(last, i + 1, -1)  # farthest first, i + 2 .. last
        if len(candidates) == 0 or tests + len(candidates) > allowance:
            kept.extend(range(i + 1, last + 1))
            break
        ok = np.asarray(free(np.repeat(path[i : i + 1], len(candidates), axis=0), path[candidates]))
        tests += len(candidates)
        hits = np.flatnonzero(ok)
        i = int(candidates[hits[0]]) if len(hits) else i + 1
        kept.append(i)
    return path[kept], tests
