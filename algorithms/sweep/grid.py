"""Any-angle shortest paths on an occupancy raster, with an exact line-of-sight test.

The raster's cell ``(r, c)`` is the closed square
``[x0 + c*res, x0 + (c+1)*res] x [y0 + r*res, y0 + (r+1)*res]`` (row 0 at the
bottom). The blocked region is the union of the occupied cells; a path may
touch its boundary but not enter its interior (so it may not run along the
edge between two occupied cells), may not pass through a corner where two
occupied cells meet only diagonally, and must stay inside the raster. The
outside of the raster is blocked too (one ring of occupied cells around
it): the raster's border may be touched and run along next to a free cell,
but not along an occupied one (that edge lies inside the blocked union).

The search (:meth:`RasterPlanner.shortest_path`) runs Dijkstra
(``scipy.sparse.csgraph``) on a graph of two kinds of nodes. The first are
the cell corners of the raster, joined along cell edges and across free
cells' diagonals; only the map closes cells (this graph is built once per
raster), and an edge is dropped when it comes closer to a disc centre than
the disc's radius (the exact segment-to-point distance). The second are the
vertices of each disc's circumscribed regular ``sides``-gon (as on polygon
worlds), S and T: each is joined to the corners and to the other such nodes
within a few cells of it that it sees (exact line of sight, discs
included), so the search follows a disc's outline and threads gaps between
a disc and a wall, or between two discs, narrower than a cell. The path is
then shortened by string pulling: each vertex is joined to the farthest
later vertex in exact line of sight, and each remaining vertex is moved to
the path vertex that shortens its two segments most. Last, a visibility
graph over the convex corners of the map and the disc polygons' vertices
within two cells of that path (with exact line of sight) gives the shortest
path in that corridor. Line of sight (:meth:`RasterPlanner.segments_free`)
is exact: it checks every piece of the segment between consecutive grid
lines and every grid corner it passes, and the true distance to each disc.
With numba installed (and ``PATHBENCH_KERNELS`` not ``numpy``) its raster
part runs compiled, one segment at a time (:func:`_raster_walk`, the same
arithmetic, so the same answers); numpy's vectorised version is kept for
when it is not, and keeps the raster verdicts of long segments (the caps'
searches test most of the same corner pairs; the verdict does not depend on
the discs).
The result is a feasible path whose length is an upper bound of the
shortest one. Without discs it is optimal when the shortest path lies in
the corridor (the shortest path bends only at convex corners of the blocked
region); it is not guaranteed to be, and no error bound is known. A gap
narrower than what the polygons leave (they stand ``r (1 / cos(pi / sides)
- 1)`` outside each disc) is not found.
"""

from __future__ import annotations

import math
import os
import threading

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

__all__ = ["RasterPlanner", "segment_disc_distance"]

_ON_LINE = 1e-9  # in cells: a coordinate this close to an integer lies on a grid line
_KEPT_SPAN = 24  # numpy's line of sight keeps the verdicts of segments of this many crossings


def _raster_walk(ga, gb, lo, hi, padded, rows, cols):  # pragma: no cover - compiled
    """The raster part of the line-of-sight test, one segment at a time (compiled by numba).

    The same arithmetic as :meth:`RasterPlanner._raster_free` (the parameters of the grid
    lines' crossings, clipped to [0, 1], the pieces' midpoints, the corners), so the same
    answer: the crossings of the vertical and of the horizontal lines are each monotone in
    their index, so they are merged instead of sorted, and a segment stops at its first hit.
    """
    m = ga.shape[0]
    free = np.ones(m, dtype=np.bool_)
    tx = np.empty(cols + 2)
    ty = np.empty(rows + 2)
    ts = np.empty(rows + cols + 6)
    for s in range(m):
        ax, ay = ga[s, 0], ga[s, 1]
        bx, by = gb[s, 0], gb[s, 1]
        # The quick test of RasterPlanner._samples_blocked first (the same 16 points).
        sampled = False
        for k in range(1, 17):
            t = k / 17.0
            px = ax + t * (bx - ax)
            py = ay + t * (by - ay)
            if abs(px - np.rint(px)) > 1e-9 and abs(py - np.rint(py)) > 1e-9:
                c = int(math.floor(px))
                r = int(math.floor(py))
                if 0 <= c < cols and 0 <= r < rows and padded[r + 1, c + 1]:
                    sampled = True
                    break
        if sampled:
            free[s] = False
            continue
        dx, dy = bx - ax, by - ay
        nx = 0
        if dx != 0.0:
            x = np.ceil(lo[s, 0])
            while x <= hi[s, 0]:
                t = (x - ax) / dx
                tx[nx] = min(max(t, 0.0), 1.0)
                nx += 1
                x += 1.0
            if dx < 0.0:
                tx[:nx] = tx[:nx][::-1].copy()
        ny = 0
        if dy != 0.0:
            y = np.ceil(lo[s, 1])
            while y <= hi[s, 1]:
                t = (y - ay) / dy
                ty[ny] = min(max(t, 0.0), 1.0)
                ny += 1
                y += 1.0
            if dy < 0.0:
                ty[:ny] = ty[:ny][::-1].copy()
        # 0, the merged crossings, 1 (every crossing lies in [0, 1]).
        ts[0] = 0.0
        n, i, j = 1, 0, 0
        while i < nx or j < ny:
            if j >= ny or (i < nx and tx[i] <= ty[j]):
                ts[n] = tx[i]
                i += 1
            else:
                ts[n] = ty[j]
                j += 1
            n += 1
        ts[n] = 1.0
        n += 1
        ok = True
        for k in range(n - 1):
            t0, t1 = ts[k], ts[k + 1]
            if not (t1 - t0 > 0.0):
                continue
            tm = 0.5 * (t0 + t1)
            px = ax + tm * dx
            py = ay + tm * dy
            rx, ry = np.rint(px), np.rint(py)
            on_vx = abs(px - rx) < 1e-9
            on_hy = abs(py - ry) < 1e-9
            if on_vx and on_hy:
                continue
            cx = int(math.floor(px))
            cy = int(math.floor(py))
            if on_vx:
                c = int(rx)
                r = min(max(cy + 1, 0), rows + 1)
                hit = (
                    padded[r, min(max(c, 0), cols + 1)] and padded[r, min(max(c + 1, 0), cols + 1)]
                )
            elif on_hy:
                r = int(ry)
                c = min(max(cx + 1, 0), cols + 1)
                hit = (
                    padded[min(max(r, 0), rows + 1), c] and padded[min(max(r + 1, 0), rows + 1), c]
                )
            else:
                hit = padded[min(max(cy + 1, 0), rows + 1), min(max(cx + 1, 0), cols + 1)]
            if hit:
                ok = False
                break
        if ok:
            for k in range(n):
                t = ts[k]
                qx = ax + t * dx
                qy = ay + t * dy
                qxr, qyr = np.rint(qx), np.rint(qy)
                if abs(qx - qxr) < 1e-9 and abs(qy - qyr) < 1e-9:
                    ci = min(max(int(qyr), 0), rows)
                    cj = min(max(int(qxr), 0), cols)
                    bl, br = padded[ci, cj], padded[ci, cj + 1]
                    tl, tr = padded[ci + 1, cj], padded[ci + 1, cj + 1]
                    inside = bl and br and tl and tr
                    pinch = (bl and tr and not br and not tl) or (br and tl and not bl and not tr)
                    if inside or pinch:
                        ok = False
                        break
        free[s] = ok
    return free


_compiled_lock = threading.Lock()
_compiled_walk: list = []  # [the compiled _raster_walk, or None without numba], once built


def compiled_walk():
    """The compiled :func:`_raster_walk`, or None: numba is missing, or ``PATHBENCH_KERNELS``
    is ``numpy`` (the path problem's switch between its numpy and numba kernels).

    The first call compiles it (or loads it from numba's cache on disk, written by the first
    compilation): a one-segment call on a one-cell raster, so that a caller may do it before
    timing anything."""
    if os.environ.get("PATHBENCH_KERNELS", "").strip().lower() == "numpy":
        return None
    if not _compiled_walk:
        with _compiled_lock:
            if not _compiled_walk:
                try:
                    import numba
                except ImportError:
                    _compiled_walk.append(None)
                else:
                    try:
                        fn = numba.njit(cache=True, nogil=True)(_raster_walk)
                    except RuntimeError:  # no writable cache folder: compile in memory
                        fn = numba.njit(nogil=True)(_raster_walk)
                    one = np.zeros((1, 2))
                    fn(one, one, one, one, np.ones((3, 3), dtype=bool), 1, 1)
                    _compiled_walk.append(fn)
    return _compiled_walk[0]


def segment_disc_distance(a, b, centres) -> np.ndarray:
    """``(M, K)`` distances from each centre to each segment ``a[i] -> b[i]`` (may be a point)."""
    a, b = np.asarray(a, float).reshape(-1, 2), np.asarray(b, float).reshape(-1, 2)
    c = np.asarray(centres, float).reshape(-1, 2)
    d = (b - a)[:, None, :]
    ap = c[None, :, :] - a[:, None, :]
    dd = np.einsum("mkx,mkx->mk", d, d)
    t = np.where(dd > 0, np.einsum("mkx,mkx->mk", ap, d) / np.where(dd > 0, dd, 1.0), 0.0)
    np.clip(t, 0.0, 1.0, out=t)
    g = ap - t[..., None] * d
    return np.hypot(g[..., 0], g[..., 1])


class RasterPlanner:
    """Shortest paths on one occupancy raster, for any set of danger discs."""

    def __init__(self, occupied, origin, resolution: float, sides: int = 64):
        self.occupied = np.asarray(occupied, dtype=bool)
        if self.occupied.ndim != 2:
            raise ValueError(f"occupied must be a 2-D array, got shape {self.occupied.shape}")
        self.rows, self.cols = self.occupied.shape
        self.origin = np.asarray(origin, dtype=float).reshape(2)
        self.res = float(resolution)
        if not self.res > 0:
            raise ValueError(f"resolution must be positive, got {resolution!r}")
        # Padded with blocked cells all round: the outside of the raster is blocked, so the
        # border next to an occupied cell is blocked interior (segments_free also checks the
        # extent itself).
        self._padded = np.pad(self.occupied, 1, constant_values=True)
        if isinstance(sides, bool) or not isinstance(sides, int | np.integer) or sides < 8:
            raise ValueError(f"sides must be an integer >= 8, got {sides!r}")
        self.sides = int(sides)
        self._base: tuple[np.ndarray, ...] | None = None  # the map's corner graph, built once
        self._by_node: tuple[np.ndarray, np.ndarray] | None = None  # its edges by their src
        self._bends_of_map: np.ndarray | None = None  # refine's candidate corners, by the map
        self._verdicts: dict[bytes, bool] = {}  # numpy's raster test of long segments, kept

    # -- geometry --------------------------------------------------------
    def to_grid(self, points) -> np.ndarray:
        return (np.asarray(points, float) - self.origin) / self.res

    def corners(self) -> np.ndarray:
        """World coordinates of every cell corner, ``((rows+1)*(cols+1), 2)``, row-major."""
        i, j = np.mgrid[0 : self.rows + 1, 0 : self.cols + 1]
        return self.origin + self.res * np.column_stack([j.ravel(), i.ravel()]).astype(float)

    def disc_cells(self, centres, radii, margin: int = 0) -> np.ndarray:
        """Cells whose closed square meets an open disc ``(centre, radius)``.

        With ``margin`` m the array covers rows and columns ``-m .. n + m - 1``
        (cells outside the raster too), shape ``(rows + 2m, cols + 2m)``.
        """
        rows, cols = self.rows + 2 * margin, self.cols + 2 * margin
        out = np.zeros((rows, cols), dtype=bool)
        for (cx, cy), r in zip(
            np.asarray(centres, float).reshape(-1, 2), np.ravel(radii), strict=True
        ):
            if r <= 0:
                continue
            gx = (cx - self.origin[0]) / self.res + margin
            gy = (cy - self.origin[1]) / self.res + margin
            gr = r / self.res
            c0, c1 = max(0, int(np.floor(gx - gr)) - 1), min(cols, int(np.ceil(gx + gr)) + 1)
            r0, r1 = max(0, int(np.floor(gy - gr)) - 1), min(rows, int(np.ceil(gy + gr)) + 1)
            if c0 >= c1 or r0 >= r1:
                continue
            cc = np.arange(c0, c1)
            rr = np.arange(r0, r1)
            dx = np.maximum(np.maximum(cc - gx, 0.0), gx - (cc + 1))
            dy = np.maximum(np.maximum(rr - gy, 0.0), gy - (rr + 1))
            out[r0:r1, c0:c1] |= dy[:, None] ** 2 + dx[None, :] ** 2 < gr**2
        return out

    def _corner_rule(self, blocked_padded, i, j) -> np.ndarray:
        """True where corner (i, j) may be passed: not inside, not a diagonal contact."""
        bl, br = blocked_padded[i, j], blocked_padded[i, j + 1]
        tl, tr = blocked_padded[i + 1, j], blocked_padded[i + 1, j + 1]
        inside = bl & br & tl & tr
        pinch = (bl & tr & ~br & ~tl) | (br & tl & ~bl & ~tr)
        return ~inside & ~pinch

    def segments_free(self, a, b, centres=(), radii=()) -> np.ndarray:
        """``(M,)`` True where segment ``a[i] -> b[i]`` obeys the raster's rule and every disc.

        A segment is free when no piece of it between consecutive grid lines
        lies in the interior of the blocked region (inside an occupied cell,
        or along the edge between two occupied cells), it passes no grid
        corner that is inside or a diagonal contact, it stays inside the
        raster, and its distance to each disc centre is at least the radius.
        """
        a, b = np.asarray(a, float).reshape(-1, 2), np.asarray(b, float).reshape(-1, 2)
        m = len(a)
        if m == 0:
            return np.zeros(0, dtype=bool)
        ga, gb = self.to_grid(a), self.to_grid(b)
        free = np.ones(m, dtype=bool)
        lo, hi = np.minimum(ga, gb), np.maximum(ga, gb)
        free &= (lo[:, 0] >= -_ON_LINE) & (lo[:, 1] >= -_ON_LINE)
        free &= (hi[:, 0] <= self.cols + _ON_LINE) & (hi[:, 1] <= self.rows + _ON_LINE)
        centres = np.asarray(centres, float).reshape(-1, 2)
        walk = compiled_walk()
        if walk is not None:
            # The same tests, compiled: the raster's first (it is cheap there), the discs' on
            # the segments it leaves.
            idx = np.flatnonzero(free)
            if len(idx):
                free[idx] = walk(
                    ga[idx], gb[idx], lo[idx], hi[idx], self._padded, self.rows, self.cols
                )
            if len(centres):
                idx = np.flatnonzero(free)
                dist = segment_disc_distance(a[idx], b[idx], centres)
                free[idx] = np.all(dist >= np.asarray(radii, float)[None, :], axis=1)
            return free
        if len(centres):
            dist = segment_disc_distance(a, b, centres)
            free &= np.all(dist >= np.asarray(radii, float)[None, :], axis=1)
        idx = np.flatnonzero(free)
        if len(idx):
            # A quick necessary test first: sample points strictly inside an occupied cell.
            hit = self._samples_blocked(ga[idx], gb[idx])
            free[idx[hit]] = False
            idx = idx[~hit]
        # Chunks keep the (segments x crossings) arrays small.
        span = np.ceil(hi - lo).sum(axis=1) + 4
        # The verdicts of long segments are kept (the caps' searches share most of their
        # corners; the raster's part of the test does not depend on the discs).
        long = idx[span[idx] >= _KEPT_SPAN]
        known = {}
        if len(long):
            raw = np.hstack([ga[long], gb[long]]).tobytes()
            width = 32  # four float64 per segment
            keys = [raw[k * width : (k + 1) * width] for k in range(len(long))]
            seen = self._verdicts
            for n, key in zip(long.tolist(), keys, strict=True):
                if key in seen:
                    free[n] = seen[key]
                    known[n] = True
                else:
                    known[n] = False
            if any(known.values()):
                idx = np.array([n for n in idx.tolist() if not known.get(n, False)], dtype=np.intp)
        start = 0
        while start < len(idx):
            budget, stop = 0.0, start
            while stop < len(idx) and (stop == start or budget + span[idx[stop]] < 2e5):
                budget += span[idx[stop]]
                stop += 1
            sel = idx[start:stop]
            free[sel] = self._raster_free(ga[sel], gb[sel], lo[sel], hi[sel])
            start = stop
        if known:
            new = [n for n, hit in known.items() if not hit]
            if new:
                raw = np.hstack([ga[new], gb[new]]).tobytes()
                for k, n in enumerate(new):
                    self._verdicts[raw[k * 32 : (k + 1) * 32]] = bool(free[n])
        return free

    def _samples_blocked(self, ga, gb, samples: int = 16) -> np.ndarray:
        """``(M,)`` True where one of ``samples`` points evenly inside the segment (grid
        coordinates) lies strictly inside an occupied cell: such a segment is not free. False
        says nothing."""
        t = np.arange(1, samples + 1) / (samples + 1)
        px = ga[:, 0:1] + t[None] * (gb[:, 0:1] - ga[:, 0:1])
        py = ga[:, 1:2] + t[None] * (gb[:, 1:2] - ga[:, 1:2])
        off = (np.abs(px - np.rint(px)) > _ON_LINE) & (np.abs(py - np.rint(py)) > _ON_LINE)
        c = np.floor(px).astype(np.intp)
        r = np.floor(py).astype(np.intp)
        inside = off & (c >= 0) & (c < self.cols) & (r >= 0) & (r < self.rows)
        occupied = self.occupied[np.clip(r, 0, self.rows - 1), np.clip(c, 0, self.cols - 1)]
        return np.any(inside & occupied, axis=1)

    def _raster_free(self, ga, gb, lo, hi) -> np.ndarray:
        m = len(ga)
        d = gb - ga
        kx = int(np.max(np.floor(hi[:, 0]) - np.ceil(lo[:, 0]))) + 1
        ky = int(np.max(np.floor(hi[:, 1]) - np.ceil(lo[:, 1]))) + 1
        kx, ky = max(kx, 0), max(ky, 0)
        # Parameters where the segment meets a vertical (x = integer) or horizontal line.
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            xs = np.ceil(lo[:, 0])[:, None] + np.arange(kx)[None, :]
            tx = (xs - ga[:, 0:1]) / d[:, 0:1]
            tx[(xs > hi[:, 0:1]) | (d[:, 0:1] == 0)] = np.nan
            ys = np.ceil(lo[:, 1])[:, None] + np.arange(ky)[None, :]
            ty = (ys - ga[:, 1:2]) / d[:, 1:2]
            ty[(ys > hi[:, 1:2]) | (d[:, 1:2] == 0)] = np.nan
        t = np.concatenate([np.zeros((m, 1)), np.ones((m, 1)), tx, ty], axis=1)
        t = np.clip(t, 0.0, 1.0)
        t.sort(axis=1)  # NaN last
        valid = ~np.isnan(t)
        free = np.ones(m, dtype=bool)
        padded = self._padded

        # Pieces between consecutive crossings: the midpoint tells the cell (or the edge).
        t0, t1 = t[:, :-1], t[:, 1:]
        piece = valid[:, 1:] & (t1 - t0 > 0)
        tm = np.where(piece, 0.5 * (t0 + t1), 0.0)
        px = ga[:, 0:1] + tm * d[:, 0:1]
        py = ga[:, 1:2] + tm * d[:, 1:2]
        rx, ry = np.rint(px), np.rint(py)
        on_vx = np.abs(px - rx) < _ON_LINE
        on_hy = np.abs(py - ry) < _ON_LINE
        cx = np.floor(px).astype(np.intp)
        cy = np.floor(py).astype(np.intp)

        # Padded index of a cell (r, c) is (r + 1, c + 1); clip so that lookups stay inside.
        def cell(r, c):
            return padded[np.clip(r + 1, 0, self.rows + 1), np.clip(c + 1, 0, self.cols + 1)]

        rxi, ryi = rx.astype(np.intp), ry.astype(np.intp)
        in_cell = cell(cy, cx)
        along_v = cell(cy, rxi - 1) & cell(cy, rxi)  # on a vertical line between two cells
        along_h = cell(ryi - 1, cx) & cell(ryi, cx)
        hit = np.where(on_vx & ~on_hy, along_v, np.where(on_hy & ~on_vx, along_h, in_cell))
        hit &= piece & ~(on_vx & on_hy)
        free &= ~hit.any(axis=1)

        # Grid corners on the segment (its ends included).
        tv = np.where(valid, t, 0.0)
        qx = ga[:, 0:1] + tv * d[:, 0:1]
        qy = ga[:, 1:2] + tv * d[:, 1:2]
        qxr, qyr = np.rint(qx), np.rint(qy)
        corner = valid & (np.abs(qx - qxr) < _ON_LINE) & (np.abs(qy - qyr) < _ON_LINE)
        if corner.any():
            rows, cols = np.nonzero(corner)
            i = np.clip(qyr[rows, cols].astype(np.intp), 0, self.rows)
            j = np.clip(qxr[rows, cols].astype(np.intp), 0, self.cols)
            bad = ~self._corner_rule(padded, i, j)
            free[rows[bad]] = False
        return free

    # -- search ----------------------------------------------------------
    def _graph(self, blocked_padded):
        """Sparse corner graph (edges along cell edges and across free cells' diagonals).

        ``blocked_padded`` has one ring of closed cells outside the raster (its
        outside is blocked), so the search runs along the raster's border only
        next to free cells, as the exact rule allows.
        """
        R, C = self.rows, self.cols
        bp = blocked_padded
        blocked = bp[1:-1, 1:-1]
        i, j = np.mgrid[0 : R + 1, 0 : C + 1]
        ok = self._corner_rule(bp, i, j)
        node = i * (C + 1) + j
        src, dst, w = [], [], []

        def add(mask, n1, n2, length):
            mask = mask & ok.ravel()[n1] & ok.ravel()[n2]
            src.append(n1[mask])
            dst.append(n2[mask])
            w.append(np.full(int(mask.sum()), length))

        # Horizontal (i, j)-(i, j+1): cells below (i-1, j) and above (i, j).
        ii, jj = i[:, :-1], j[:, :-1]
        add(
            (~(bp[ii, jj + 1] & bp[ii + 1, jj + 1])).ravel(),
            node[:, :-1].ravel(),
            node[:, 1:].ravel(),
            self.res,
        )
        # Vertical (i, j)-(i+1, j): cells left (i, j-1) and right (i, j).
        ii, jj = i[:-1, :], j[:-1, :]
        add(
            (~(bp[ii + 1, jj] & bp[ii + 1, jj + 1])).ravel(),
            node[:-1, :].ravel(),
            node[1:, :].ravel(),
            self.res,
        )
        # Diagonals across cell (i, j).
        free_cell = ~blocked.ravel()
        diag = self.res * np.sqrt(2.0)
        add(free_cell, node[:-1, :-1].ravel(), node[1:, 1:].ravel(), diag)
        add(free_cell, node[:-1, 1:].ravel(), node[1:, :-1].ravel(), diag)
        return np.concatenate(src), np.concatenate(dst), np.concatenate(w), ok.ravel()

    def _base_graph(self) -> tuple[np.ndarray, ...]:
        """The corner graph of the map alone ``(src, dst, w, ok, corner coordinates)``."""
        if self._base is None:
            src, dst, w, ok = self._graph(self._padded)
            self._base = (src, dst, w, ok, self.corners())
        return self._base

    def _edges_near(self, centres, radii) -> np.ndarray:
        """Sorted positions in the corner graph's edge list of every edge that may come closer
        to a centre than its radius: those with an end within ``radius + 3`` cells of it (in
        both coordinates; an edge spans at most one cell each way, so every edge within the
        radius is among them), found by rows of corners in the edges sorted by their end."""
        if self._by_node is None:
            src = self._base_graph()[0]
            order = np.argsort(src, kind="stable")
            starts = np.searchsorted(src[order], np.arange((self.rows + 1) * (self.cols + 1) + 1))
            self._by_node = (order, starts)
        order, starts = self._by_node
        width = self.cols + 1
        pieces = []
        g = self.to_grid(centres)
        for (gx, gy), r in zip(g, np.asarray(radii, float) / self.res, strict=True):
            j0, j1 = max(0, int(np.floor(gx - r)) - 3), min(self.cols, int(np.ceil(gx + r)) + 3)
            i0, i1 = max(0, int(np.floor(gy - r)) - 3), min(self.rows, int(np.ceil(gy + r)) + 3)
            if j0 > j1 or i0 > i1:  # a disc off the raster
                continue
            for i in range(i0, i1 + 1):
                lo, hi = starts[i * width + j0], starts[i * width + j1 + 1]
                pieces.append(order[lo:hi])
        # An edge's other end is at most one row and one column from its src: the margin of 3
        # cells covers an edge whose dst is the end near the disc.
        return np.unique(np.concatenate(pieces)) if pieces else np.zeros(0, dtype=np.intp)

    def corners_of(self, nodes) -> np.ndarray:
        nodes = np.asarray(nodes, dtype=np.intp)
        i, j = np.divmod(nodes, self.cols + 1)
        return self.origin + self.res * np.column_stack([j, i]).astype(float)

    def disc_vertices(self, centres, radii) -> np.ndarray:
        """Vertices ``(V, 2)`` of the discs' circumscribed ``sides``-gons that may be passed.

        Each polygon's edges stay outside its disc (its vertices lie a hair
        beyond ``radius / cos(pi / sides)``, so rounding never puts an edge
        inside); vertices inside another disc, outside the raster or strictly
        inside an occupied cell are left out.
        """
        centres = np.asarray(centres, float).reshape(-1, 2)
        radii = np.asarray(radii, float).reshape(-1)
        if len(centres) == 0:
            return np.empty((0, 2))
        angles = 2.0 * np.pi * np.arange(self.sides) / self.sides
        unit = np.column_stack([np.cos(angles), np.sin(angles)])
        outer = radii * (1.0 + 1e-12) / np.cos(np.pi / self.sides)
        pts = (centres[:, None, :] + outer[:, None, None] * unit[None]).reshape(-1, 2)
        keep = np.all(
            np.hypot(*(pts[:, None, :] - centres[None]).transpose(2, 0, 1)) >= radii[None], axis=1
        )
        g = self.to_grid(pts)
        keep &= (g[:, 0] >= -_ON_LINE) & (g[:, 0] <= self.cols + _ON_LINE)
        keep &= (g[:, 1] >= -_ON_LINE) & (g[:, 1] <= self.rows + _ON_LINE)
        c = np.clip(np.floor(g[:, 0]).astype(np.intp), 0, self.cols - 1)
        r = np.clip(np.floor(g[:, 1]).astype(np.intp), 0, self.rows - 1)
        on_line = (np.abs(g - np.rint(g)) < _ON_LINE).any(axis=1)
        keep &= on_line | ~self.occupied[r, c]
        return pts[keep]

    def _reach(self, radii) -> float:
        """How far (world units) a disc vertex, S or T is joined to the nodes around it."""
        edge = 2.0 * float(np.max(radii, initial=0.0)) * np.tan(np.pi / self.sides)
        return max(1.01 * edge, float(np.hypot(0.5 * edge, 2.0 * self.res)) + self.res)

    def _extra_edges(self, extra, ok, centres, radii, reach):
        """Edges from each extra node to the corners and extra nodes within ``reach`` it sees."""
        R, C = self.rows, self.cols
        g = self.to_grid(extra)
        k = int(np.ceil(reach / self.res)) + 1
        di, dj = np.mgrid[-k : k + 1, -k : k + 1]
        i = np.floor(g[:, 1])[:, None].astype(np.intp) + di.ravel()[None]
        j = np.floor(g[:, 0])[:, None].astype(np.intp) + dj.ravel()[None]
        inside = (i >= 0) & (i <= R) & (j >= 0) & (j <= C)
        node = np.where(inside, i * (C + 1) + j, 0)
        xy = self.origin + self.res * np.stack([j, i], axis=-1).astype(float)
        near = inside & ok[node] & (np.hypot(*(xy - extra[:, None, :]).transpose(2, 0, 1)) <= reach)
        rows, cols = np.nonzero(near)
        a_idx, b_node = rows, node[rows, cols]
        # Extra nodes among themselves.
        gap = np.hypot(*(extra[:, None, :] - extra[None]).transpose(2, 0, 1))
        p, q = np.nonzero(np.triu(gap <= reach, k=1))
        n = (R + 1) * (C + 1)
        a = np.concatenate([extra[a_idx], extra[p]])
        b = np.concatenate([xy[rows, cols], extra[q]])
        u = np.concatenate([n + a_idx, n + p])
        v = np.concatenate([b_node, n + q])
        free = self.segments_free(a, b, centres, radii)
        return u[free], v[free], np.hypot(*(b[free] - a[free]).T)

    def shortest_path(self, start, target, centres=(), radii=()) -> np.ndarray | None:
        """A short free polyline from ``start`` to ``target`` avoiding the open discs, or None.

        None when an end is blocked or inside a disc, or when the graph does
        not connect them.
        """
        start = np.asarray(start, float).reshape(2)
        target = np.asarray(target, float).reshape(2)
        centres = np.asarray(centres, float).reshape(-1, 2)
        radii = np.asarray(radii, float).reshape(-1)
        if len(centres):
            near = segment_disc_distance(
                np.vstack([start, target]), np.vstack([start, target]), centres
            )
            if np.any(near < radii[None, :]):
                return None
        if self.segments_free(start[None], target[None], centres, radii)[0]:
            return np.vstack([start, target])
        src, dst, w, ok, xy = self._base_graph()
        if len(centres):
            # Drop the corner edges that enter a disc (exact distance; only edges near one).
            idx = self._edges_near(centres, radii)
            dist = segment_disc_distance(xy[src[idx]], xy[dst[idx]], centres)
            keep = np.ones(len(src), dtype=bool)
            keep[idx] = np.all(dist >= radii[None, :], axis=1)
            src, dst, w = src[keep], dst[keep], w[keep]
        discs = self.disc_vertices(centres, radii)
        extra = np.vstack([start, target, discs])
        u, v, wx = self._extra_edges(extra, ok, centres, radii, self._reach(radii))
        n = (self.rows + 1) * (self.cols + 1)
        graph = coo_matrix(
            (np.concatenate([w, wx]), (np.concatenate([src, u]), np.concatenate([dst, v]))),
            shape=(n + len(extra), n + len(extra)),
        ).tocsr()
        dist, pred = dijkstra(graph, directed=False, indices=n, return_predecessors=True)
        if not np.isfinite(dist[n + 1]):
            return None
        order = [n + 1]
        while order[-1] != n:
            order.append(int(pred[order[-1]]))
        coords = np.vstack([xy, extra])
        path = self.pull(coords[np.array(order[::-1])], centres, radii)
        return self.refine(path, self.occupied, centres, radii, extra=discs)

    def refine(self, path, blocked, centres=(), radii=(), width: int = 2, extra=None) -> np.ndarray:
        """The shortest path through the convex corners near ``path`` (or ``path`` itself).

        Candidates are the path's own vertices, every corner within ``width``
        cells of it where exactly one of the four cells is closed to the search
        (``blocked``) -- the corners a taut path bends at -- and the points of
        ``extra`` (the disc polygons' vertices) within ``width`` cells of it. A
        visibility graph on them, with exact line of sight, gives a path no
        longer than ``path``.
        """
        path = np.asarray(path, float)
        if len(path) <= 2:
            return path
        # Cells near the path: sample its segments at a quarter of a cell.
        pts = [path[:1]]
        for a, b in zip(path[:-1], path[1:], strict=True):
            k = max(1, int(np.ceil(4 * np.hypot(*(b - a)) / self.res)))
            pts.append(a + np.linspace(0.0, 1.0, k + 1)[1:, None] * (b - a))
        g = np.floor(self.to_grid(np.concatenate(pts))).astype(np.intp)
        near = np.zeros((self.rows + 1, self.cols + 1), dtype=bool)  # corners near the path
        for di in range(-width, width + 2):
            for dj in range(-width, width + 2):
                i = np.clip(g[:, 1] + di, 0, self.rows)
                j = np.clip(g[:, 0] + dj, 0, self.cols)
                near[i, j] = True
        convex = near & self._bends(blocked)
        i, j = np.nonzero(convex)
        corners = self.origin + self.res * np.column_stack([j, i]).astype(float)
        if extra is not None and len(extra):
            ge = np.floor(self.to_grid(extra)).astype(np.intp)
            ie = np.clip(ge[:, 1], 0, self.rows)
            je = np.clip(ge[:, 0], 0, self.cols)
            corners = np.vstack([corners, np.asarray(extra, float)[near[ie, je]]])
        nodes = np.unique(np.vstack([path[1:-1], corners]), axis=0)
        nodes = np.vstack([path[:1], path[-1:], nodes])
        a, b = np.triu_indices(len(nodes), k=1)
        free = self.segments_free(nodes[a], nodes[b], centres, radii)
        a, b = a[free], b[free]
        w = np.hypot(*(nodes[b] - nodes[a]).T)
        n = len(nodes)
        graph = coo_matrix((w, (a, b)), shape=(n, n)).tocsr()
        # scipy-stubs' dijkstra takes no int ``indices``; scipy does (a scalar source).
        dist, pred = dijkstra(  # type: ignore[call-overload]
            graph, directed=False, indices=0, return_predecessors=True
        )
        current = float(np.hypot(*np.diff(path, axis=0).T).sum())
        if not np.isfinite(dist[1]) or dist[1] >= current:
            return path
        order = [1]
        while order[-1] != 0:
            order.append(int(pred[order[-1]]))
        return nodes[order[::-1]].copy()

    def _bends(self, blocked) -> np.ndarray:
        """``(rows + 1, cols + 1)`` True at the corners where exactly one of the four cells is
        closed (``blocked``) and the map's corner rule lets a path pass; kept for the map's own
        ``occupied`` (every cap's :meth:`refine` asks for it)."""
        if blocked is self.occupied and self._bends_of_map is not None:
            return self._bends_of_map
        bp = np.pad(blocked, 1, constant_values=True)
        closed = bp[:-1, :-1].astype(int) + bp[:-1, 1:] + bp[1:, :-1] + bp[1:, 1:]
        bends = (closed == 1) & self._corner_rule(
            self._padded, *np.mgrid[0 : self.rows + 1, 0 : self.cols + 1]
        )
        if blocked is self.occupied:
            self._bends_of_map = bends
        return bends

    # -- string pulling --------------------------------------------------
    def pull(self, path, centres=(), radii=(), passes: int = 2) -> np.ndarray:
        """Shorten a free polyline by string pulling over its own vertices (it stays free)."""
        path = np.asarray(path, float)
        n = len(path)
        keep = [0]
        i = 0
        while i < n - 1:
            later = np.arange(i + 1, n)
            free = self.segments_free(
                np.repeat(path[i][None], len(later), 0), path[later], centres, radii
            )
            free[0] = True  # consecutive vertices are joined by a free edge of the search
            i = int(later[np.flatnonzero(free)[-1]])
            keep.append(i)
        # Move each kept vertex to the original vertex between its neighbours that shortens most.
        for _ in range(passes):
            moved = False
            for k in range(1, len(keep) - 1):
                lo, hi = keep[k - 1], keep[k + 1]
                cand = np.arange(lo + 1, hi)
                p, q = path[lo], path[hi]
                cost = np.hypot(*(path[cand] - p).T) + np.hypot(*(q - path[cand]).T)
                current = cost[cand == keep[k]][0]
                better = cand[cost < current - 1e-12 * max(1.0, current)]
                if len(better) == 0:
                    continue
                better = better[np.argsort(cost[np.isin(cand, better)], kind="stable")]
                m = len(better)
                ok1 = self.segments_free(np.repeat(p[None], m, 0), path[better], centres, radii)
                ok2 = self.segments_free(path[better], np.repeat(q[None], m, 0), centres, radii)
                good = np.flatnonzero(ok1 & ok2)
                if len(good):
                    keep[k] = int(better[good[0]])
                    moved = True
            if not moved:
                break
        return path[np.array(keep)].copy()
