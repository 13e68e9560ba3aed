"""Vectorised segment tests and path shortcutting for planners that work in the plane.

Every function takes segments as two ``(M, 2)`` arrays of end points
``a[i] -> b[i]`` and answers for all of them at once; a zero-length segment
(``a[i] == b[i]``) is the point itself.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

__all__ = [
    "RasterScreen",
    "SegmentTest",
    "best_subsequence",
    "densify",
    "screened",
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


#: Under a stop rule, :func:`best_subsequence` tests its pairs in batches of this many,
#: asking the rule before each (a batch on a fine lines grid is a few hundredths of a
#: second here).
PAIR_BATCH = 256


def best_subsequence(
    path,
    free: SegmentTest,
    *,
    max_edges: int | None = None,
    forward=None,
    allowance=None,
    stop: Callable[[], bool] | None = None,
) -> tuple[np.ndarray | None, int]:
    """The shortest sub-polyline of a free polyline with at most ``max_edges`` edges.

    A sub-polyline keeps the first and last vertex and some of the vertices
    between, in order; it may use the edge ``p_i -> p_j`` (``i < j``) when
    ``free`` says so (the input's own edges ``p_i -> p_i+1`` are free already,
    the input being feasible, and are not tested again) and, when
    ``forward`` (a ``(V,)`` key per vertex) is given, only when the key
    strictly increases from ``p_i`` to ``p_j``. A dynamic programme over
    (vertex, number of edges) finds the shortest such sub-polyline, hence
    also the one with the fewest vertices when no shorter one fits: it is
    feasible under ``free`` and no longer than the input when the input is
    admissible. All pairs are tested in one vectorised call. Returns
    ``(path, tests)``, or ``(None, tests)`` when no sub-polyline fits;
    with ``allowance`` below the number of pairs to test, nothing is
    tested and the input is judged on its own edges.

    With ``stop`` (a predicate, True once the time for the search is spent)
    the pairs that ``forward`` allows are tested, shortest spans first, in
    batches of :data:`PAIR_BATCH`, ``stop()`` asked before each; once it says
    so the rest count as blocked, and the programme runs on the pairs tested
    (its path is as feasible, perhaps longer, or None). When it never says so,
    the result is the one without ``stop``: the same pairs end up free. The
    pairs left out by ``forward`` are not tested (nor counted) then.
    """
    path = np.asarray(path, dtype=float).reshape(-1, 2)
    v = len(path)
    limit = v - 1 if max_edges is None else int(max_edges)
    keys = None if forward is None else np.asarray(forward, dtype=float).reshape(v)
    ok = np.zeros((v, v), dtype=bool)
    idx = np.arange(v - 1)
    ok[idx, idx + 1] = True
    i, j = np.triu_indices(v, k=2)
    tests = 0
    if stop is not None:
        tests = _test_until(path, free, i, j, keys, ok, allowance, stop)
    elif len(i) and (allowance is None or len(i) <= allowance):
        ok[i, j] = np.asarray(free(path[i], path[j]), dtype=bool)
        tests = len(i)
    if keys is not None:
        ok &= keys[None, :] > keys[:, None]
    ok = np.triu(ok, k=1)
    length = np.hypot(*(path[None, :, :] - path[:, None, :]).transpose(2, 0, 1))
    # best[h, j]: the shortest way from vertex 0 to vertex j in exactly h edges.
    h_max = max(1, min(limit, v - 1))
    best = np.full((h_max + 1, v), np.inf)
    came = np.full((h_max + 1, v), -1, dtype=np.int64)
    best[0, 0] = 0.0
    cost = np.where(ok, length, np.inf)
    for h in range(1, h_max + 1):
        total = best[h - 1][:, None] + cost  # (from, to)
        came[h] = np.argmin(total, axis=0)
        best[h] = total[came[h], np.arange(v)]
    if v < 2 or limit < 1 or not np.isfinite(best[1:, -1]).any():
        return None, tests
    h = 1 + int(np.argmin(best[1:, -1]))
    order = [v - 1]
    while h > 0:
        order.append(int(came[h, order[-1]]))
        h -= 1
    return path[order[::-1]], tests


def _test_until(path, free, i, j, keys, ok, allowance, stop) -> int:
    """The pairs ``(i, j)`` tested into ``ok`` in batches until ``stop()``; the tests made."""
    if keys is not None:
        ahead = keys[j] > keys[i]
        i, j = i[ahead], j[ahead]
    if allowance is not None and len(i) > allowance:
        return 0
    order = np.argsort(j - i, kind="stable")
    i, j = i[order], j[order]
    tests = 0
    for lo in range(0, len(i), PAIR_BATCH):
        if stop():
            break
        a, b = i[lo : lo + PAIR_BATCH], j[lo : lo + PAIR_BATCH]
        ok[a, b] = np.asarray(free(path[a], path[b]), dtype=bool)
        tests += len(a)
    return tests


class RasterScreen:
    """A quick answer for the easy segments of an occupancy grid, "don't know" for the rest.

    ``occupied`` is ``(rows, cols)`` with row 0 at the smallest y, cell
    ``(r, c)`` the square of side ``resolution`` whose lower-left corner is
    ``origin + (c, r) * resolution``; ``box`` the free rectangle (outside it
    everything is blocked). :meth:`classify` samples each segment at most
    ``STEP`` cells apart, so every point of the segment lies within
    ``STEP / 2`` (in each axis) of a sample, and every cell whose closed
    square holds a point of the segment meets the square of half-side
    ``STEP / 2`` around a sample. Hence:

    * free (1) when both ends lie inside the box (by ``margin``) and every
      cell meeting those squares is inside the grid and free: the segment
      then touches no occupied cell, so it enters no obstacle and passes no
      corner where two occupied cells meet;
    * blocked (0) when a sample lies inside an occupied cell by ``margin``
      (the segment then runs inside an obstacle over a positive length) or
      outside the box by ``margin``;
    * unknown (-1) otherwise, to be asked of the exact test.
    """

    STEP = 0.25

    def __init__(
        self, occupied, origin, resolution, box, margin: float = 1e-6, box_margin: float = 0.0
    ):
        occ = np.asarray(occupied, dtype=bool)
        self.occupied = occ
        # Padded by one blocked cell all round: a cell outside the grid is never "free".
        self.padded = np.pad(occ, 1, constant_values=True)
        self.origin = np.asarray(origin, dtype=float).reshape(2)
        self.resolution = float(resolution)
        self.box = tuple(float(v) for v in box)
        self.margin = float(margin)
        self.box_margin = max(float(box_margin), self.margin * self.resolution)
        self._rows = [bytes(row) for row in self.padded.astype(np.uint8)]

    def classify(self, a, b) -> np.ndarray:
        """(M,) int8 per segment ``a[i] -> b[i]``: 1 free, 0 blocked, -1 unknown."""
        a = np.asarray(a, dtype=float).reshape(-1, 2)
        b = np.asarray(b, dtype=float).reshape(-1, 2)
        n = len(a)
        if n == 1:  # the planners' case: one edge per call, in plain Python
            return np.array([self.classify_one(*a[0], *b[0])], dtype=np.int8)
        ua = (a - self.origin) / self.resolution
        ub = (b - self.origin) / self.resolution
        span = np.abs(ub - ua).max(axis=1) if n else np.zeros(0)
        counts = (np.ceil(span / self.STEP).astype(np.int64) + 1).clip(min=2)
        owner = np.repeat(np.arange(n), counts)
        first = np.cumsum(counts) - counts
        t = (np.arange(int(counts.sum())) - first[owner]) / (counts[owner] - 1)
        pts = ua[owner] + t[:, None] * (ub - ua)[owner]
        rows, cols = self.occupied.shape
        # Keep the indices in the padded grid (far-off points are blocked or unknown anyway).
        limit = np.array([cols, rows]) + 1
        half = 0.5 * self.STEP + 1e-9
        lo = np.clip(np.ceil(pts - half).astype(np.int64), 0, limit)  # padded index = cell + 1
        hi = np.clip(np.floor(pts + half).astype(np.int64) + 1, 0, limit)
        pad = self.padded
        touched = (
            pad[lo[:, 1], lo[:, 0]]
            | pad[lo[:, 1], hi[:, 0]]
            | pad[hi[:, 1], lo[:, 0]]
            | pad[hi[:, 1], hi[:, 0]]
        )
        cell = np.clip(np.floor(pts).astype(np.int64) + 1, 0, limit)
        frac = pts - np.floor(pts)
        deep = np.all((frac > self.margin) & (frac < 1.0 - self.margin), axis=1)
        inside = np.all((pts >= 0) & (pts < np.array([cols, rows])), axis=1)
        in_obstacle = inside & deep & pad[cell[:, 1], cell[:, 0]]
        xmin, ymin, xmax, ymax = self.box
        m = self.box_margin
        world = pts * self.resolution + self.origin
        out_box = (
            (world[:, 0] < xmin - m)
            | (world[:, 0] > xmax + m)
            | (world[:, 1] < ymin - m)
            | (world[:, 1] > ymax + m)
        )
        ends = np.concatenate([a, b], axis=1)
        ends_in = np.all(
            (ends[:, [0, 2]] > xmin + m)
            & (ends[:, [0, 2]] < xmax - m)
            & (ends[:, [1, 3]] > ymin + m)
            & (ends[:, [1, 3]] < ymax - m),
            axis=1,
        )
        all_clear = np.bincount(owner, weights=touched, minlength=n) == 0
        blocked = np.bincount(owner, weights=in_obstacle | out_box, minlength=n) > 0
        out = np.full(n, -1, dtype=np.int8)
        out[all_clear & ends_in] = 1
        out[blocked] = 0
        return out

    def classify_one(self, ax: float, ay: float, bx: float, by: float) -> int:
        """:meth:`classify` of one segment, the same steps on plain floats."""
        x0, y0 = float(self.origin[0]), float(self.origin[1])
        res = self.resolution
        uax, uay = (ax - x0) / res, (ay - y0) / res
        dx, dy = (bx - x0) / res - uax, (by - y0) / res - uay
        count = max(2, math.ceil(max(abs(dx), abs(dy)) / self.STEP) + 1)
        rows_n, cols_n = self.occupied.shape
        lim_x, lim_y = cols_n + 1, rows_n + 1
        half = 0.5 * self.STEP + 1e-9
        xmin, ymin, xmax, ymax = self.box
        m = self.box_margin
        margin = self.margin
        rows = self._rows
        touched = False
        for k in range(count):
            t = k / (count - 1)
            px, py = uax + t * dx, uay + t * dy
            fx, fy = math.floor(px), math.floor(py)
            wx, wy = px * res + x0, py * res + y0
            if wx < xmin - m or wx > xmax + m or wy < ymin - m or wy > ymax + m:
                return 0
            if (
                0 <= px < cols_n
                and 0 <= py < rows_n
                and margin < px - fx < 1.0 - margin
                and margin < py - fy < 1.0 - margin
                and rows[fy + 1][fx + 1]
            ):
                return 0
            if not touched:
                lx = min(max(math.ceil(px - half), 0), lim_x)
                hx = min(max(math.floor(px + half) + 1, 0), lim_x)
                ly = min(max(math.ceil(py - half), 0), lim_y)
                hy = min(max(math.floor(py + half) + 1, 0), lim_y)
                lo_row, hi_row = rows[ly], rows[hy]
                touched = bool(lo_row[lx] or lo_row[hx] or hi_row[lx] or hi_row[hx])
        ends_in = (
            xmin + m < ax < xmax - m
            and xmin + m < bx < xmax - m
            and ymin + m < ay < ymax - m
            and ymin + m < by < ymax - m
        )
        return 1 if (ends_in and not touched) else -1


def screened(screen: RasterScreen, exact: SegmentTest) -> SegmentTest:
    """``exact`` asked only about the segments ``screen`` cannot classify; same answers."""

    def free(a, b):
        a = np.asarray(a, dtype=float).reshape(-1, 2)
        b = np.asarray(b, dtype=float).reshape(-1, 2)
        known = screen.classify(a, b)
        out = known == 1
        unknown = known < 0
        if unknown.any():
            out[unknown] = np.asarray(exact(a[unknown], b[unknown]), dtype=bool)
        return out

    return free


def densify(path, spacing: float, most: int) -> np.ndarray:
    """The polyline with points added on its edges, at most ``spacing`` apart where ``most``
    vertices allow (the spacing grows until they do); the same curve, so as free as it."""
    path = np.asarray(path, dtype=float).reshape(-1, 2)
    seg = np.hypot(*np.diff(path, axis=0).T)
    total = float(seg.sum())
    step = max(float(spacing), total / max(1, most - len(path)), 1e-12)
    pieces = np.maximum(1, np.ceil(seg / step).astype(np.int64))
    out = [path[:1]]
    for p, q, n in zip(path[:-1], path[1:], pieces, strict=True):
        t = (np.arange(1, n + 1) / n)[:, None]
        out.append(p + t * (q - p))
    return np.vstack(out)
