"""Tight kernels written from docs/model.md alone, as yardsticks for the project's kernels.

Neither calls the project's code: :func:`lines_tight` evaluates the paper's
encoding the plainest fast way (the path in the S-T frame, where the model
states it; one pass per path, ``exp`` inline), and :func:`dda_blocked`
walks a segment through an occupancy grid cell by cell (Amanatides and Woo's
traversal) summing the length inside occupied cells. They are what the
project's kernels are timed against in ``bench_bound.py``; their results
agree with the project's to round-off (checked there), not bit for bit.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def _lines(X, step, src, d_min, d_max, beta, low, up, n_rows, prefix, F, G, col):
    n, m = X.shape
    k = src.shape[0]
    best = np.empty(k)
    for i in range(n):
        for j in range(k):
            best[j] = np.inf
        length = 0.0
        passed = 0
        occupied = 0
        x0, y0 = 0.0, 0.0
        r0 = min(max(int(math.floor((0.0 - low) / (up - low) * n_rows)), 0), n_rows - 1)
        before = False
        for s in range(m + 1):
            x1 = (s + 1) * step
            y1 = X[i, s] if s < m else 0.0
            dx, dy = x1 - x0, y1 - y0
            length += math.sqrt(dx * dx + dy * dy)
            dd = dx * dx + dy * dy
            for j in range(k):
                px, py = src[j, 0] - x0, src[j, 1] - y0
                t = min(max((px * dx + py * dy) / dd, 0.0), 1.0)
                gx, gy = px - t * dx, py - t * dy
                best[j] = min(best[j], gx * gx + gy * gy)
            r1 = min(max(int(math.floor((y1 - low) / (up - low) * n_rows)), 0), n_rows - 1)
            lo, hi = min(r0, r1), max(r0, r1)
            hits = prefix[s, hi + 1] - prefix[s, lo]
            occupied += hits
            passed += hi - lo + 1
            if s > 0:
                col[i, s - 1] = before or hits > 0
            before = hits > 0
            x0, y0, r0 = x1, y1, r1
        danger = 0.0
        for j in range(k):
            d = math.sqrt(best[j])
            if d <= d_min[j]:
                f = 1.0
            elif d >= d_max[j]:
                f = 0.0
            else:
                f = math.exp(-beta * (d - d_min[j]) / (d_max[j] - d_min[j]))
            danger = max(danger, f)
        F[i, 0] = length
        F[i, 1] = danger
        G[i, 0] = occupied / passed


def lines_setup(length, m, sources_local, d_min, d_max, beta, y_bounds, occupancy):
    """The yardstick's constants: the S-T distance, lines, sources in the S-T frame, the grid."""
    occupancy = np.asarray(occupancy, dtype=np.int64)  # (m + 1, rows)
    prefix = np.zeros((occupancy.shape[0], occupancy.shape[1] + 1), dtype=np.int64)
    np.cumsum(occupancy, axis=1, out=prefix[:, 1:])
    return (
        float(length) / (m + 1),
        np.ascontiguousarray(sources_local, dtype=np.float64).reshape(-1, 2),
        np.asarray(d_min, dtype=np.float64),
        np.asarray(d_max, dtype=np.float64),
        float(beta),
        float(y_bounds[0]),
        float(y_bounds[1]),
        int(occupancy.shape[1]),
        prefix,
    )


def lines_tight(X, setup):
    """``(F (N, 2), G (N, 1), collisions (N, m))`` of ordinates ``X`` from docs/model.md."""
    X = np.ascontiguousarray(X, dtype=np.float64)
    n, m = X.shape
    F, G = np.empty((n, 2)), np.empty((n, 1))
    col = np.empty((n, m), dtype=np.bool_)
    _lines(X, *setup, F, G, col)
    return F, G, col


@numba.njit(cache=True, nogil=True)
def _dda(pa, pb, occ, out):
    rows, cols = occ.shape
    for i in range(pa.shape[0]):
        u0, v0, u1, v1 = pa[i, 0], pa[i, 1], pb[i, 0], pb[i, 1]
        if math.isnan(u0):
            out[i] = 0.0
            continue
        du, dv = u1 - u0, v1 - v0
        # Start in the cell holding the first point a little way along the segment.
        c = min(max(int(math.floor(u0 + 1e-12 * du)), 0), cols - 1)
        r = min(max(int(math.floor(v0 + 1e-12 * dv)), 0), rows - 1)
        step_c = 1 if du > 0 else -1
        step_r = 1 if dv > 0 else -1
        t_c = ((c + (du > 0)) - u0) / du if du != 0 else np.inf
        t_r = ((r + (dv > 0)) - v0) / dv if dv != 0 else np.inf
        dt_c = abs(1.0 / du) if du != 0 else np.inf
        dt_r = abs(1.0 / dv) if dv != 0 else np.inf
        t = 0.0
        inside = 0.0
        while t < 1.0:
            t_next = min(t_c, t_r, 1.0)
            if occ[r, c]:
                inside += t_next - t
            t = t_next
            if t_c <= t_r:
                c += step_c
                t_c += dt_c
            else:
                r += step_r
                t_r += dt_r
            if c < 0 or c >= cols or r < 0 or r >= rows:
                break
        out[i] = inside * max(abs(du), abs(dv))  # the measure along the longer axis


def dda_blocked(pa, pb, occupied):
    """Per segment ``pa[i] -> pb[i]`` (cell units, inside the grid; NaN rows empty): its
    length inside occupied cells, measured along its longer axis."""
    out = np.empty(len(pa))
    _dda(
        np.ascontiguousarray(pa, dtype=np.float64),
        np.ascontiguousarray(pb, dtype=np.float64),
        np.ascontiguousarray(occupied, dtype=np.bool_),
        out,
    )
    return out
