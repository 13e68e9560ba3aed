"""The world of a path problem and the evaluator of polylines in it.

A :class:`World` holds what a robot's path lives in: the start S, the target
T, a rectangle of world bounds the path must stay inside, obstacles (convex
or non-convex polygons, and/or an occupancy :class:`Raster` read from a map
file) and point danger sources. Its methods evaluate batches of polylines
``(N, V, 2)`` with any number of vertices V >= 2, without a Python loop per
path:

* :func:`polyline_length_danger`: length and danger degree (docs/model.md's DF:
  the largest, over the sources, of the danger at the closest approach);
* :meth:`World.blocked_length`: the length of each polyline inside obstacles
  or outside the bounds, 0 exactly when the polyline is feasible;
* :meth:`World.exact_feasible`, :meth:`World.segments_free`.

The blocked set (what a path may not touch)
-------------------------------------------
* Polygons block the interior of their union: running along an edge or
  touching a vertex is allowed, running along the common edge of two
  touching obstacles is not. (Two polygons that touch at a single point
  leave that point free.)
* A raster blocks the interior of the union of its closed occupied cells
  (so the common edge of two occupied cells is blocked, the edge between an
  occupied and a free cell is not), plus every grid point where two occupied
  cells meet only at a corner (the other two cells around it free): such a
  gap has zero width and no robot passes it. That is the rule of Moving AI's
  octile optimal lengths, which never cut such a corner.
* Everything outside the closed bounds rectangle is blocked, and so is
  everything outside a raster's extent (a map's outside is not traversable,
  as in Moving AI's and ROS maps). The outside counts as one more obstacle in
  the union: a path may touch or run along the edge of the free box (the
  bounds, cut to the raster's extent) where the cell or polygon next to it
  inside is free, but the length it runs along that edge where an occupied
  cell or an obstacle polygon touches the edge from inside is blocked (a
  zero-width gap between the outside and the obstacle, exactly like the
  common edge of two occupied cells). A single point where an obstacle
  touches the edge is left free, as for two polygons touching at a point;
  a corner of the free box filled by an obstacle is interior (blocked).

Distances within ``TOLERANCE`` (relative to the world's size; in cell units
for a raster) of a boundary count as on it, so a path built along an
obstacle's edge from the obstacle's own vertices is not rejected by round-off.
For polygons the band lies along every edge of an obstacle's convex parts
(its boundary and the inner edges of its triangulation): a segment meeting
such an edge at angle theta has up to ``tolerance / sin(theta)`` of its
length there counted as on the edge, not inside.

A path that passes through a blocked point without covering any length there
(a zero-width corner gap, or a zero-length segment inside an obstacle) gets
the penalty ``POINT_PENALTY`` (in cell sides for a raster, in world units for
polygons and bounds) per segment that meets such a point, so its blocked
length is positive. (Touching such a corner point counts as passing it.)

How it is computed
------------------
* Polygons: touching or overlapping obstacles are united first; non-convex
  pieces are triangulated (GEOS constrained Delaunay) and the triangles
  merged while convex. A segment's length inside each convex part is a
  half-plane clip; the inner edges between parts are interior too, so the
  length a segment runs along them is added (overlaps counted once).
* A raster: each segment is cut at the grid lines of its shorter axis; in a
  band it stays in one row (or column), where prefix sums give the occupied
  length, and the pieces telescope into one table look-up per crossed line.
  The cost per segment is the number of grid lines it crosses on its shorter
  axis, in chunks of crossings sized for the cache, without a loop per path.
* The outside: the length outside the free box (Liang-Barsky); a segment
  inside it that runs along one of its sides gets the length of its overlap
  with the intervals of that side where an obstacle touches it from inside
  (found once with shapely from the polygons and the raster cells next to
  each side). Length both inside an obstacle and outside the box counts
  twice.
* Danger and length: point-to-segment distances for all sources and
  segments of a block of rows at once.

Where numba is installed (``PATHBENCH_KERNELS``, see ``kernels.py``) the
length and danger, the half-plane clip against the convex parts (beyond 32
parts with candidates from uniform grids over them instead of the R-tree),
the first test of the inner-edge check and the raster walk run compiled,
with the same results bit for bit; the rest is NumPy either way.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import shapely

if TYPE_CHECKING:
    from shapely.geometry.base import BaseGeometry

__all__ = [
    "POINT_PENALTY",
    "TOLERANCE",
    "DangerSources",
    "Raster",
    "World",
    "polyline_length_danger",
    "source_danger",
]

TOLERANCE = 1e-9
POINT_PENALTY = 1e-3

# Rows of a batch evaluated at once: keeps the temporaries of the danger
# kernel (rows x sources x segments) small enough for the cache.
_BLOCK_ROWS = 4096
# Triangulated obstacles with more triangles than this are not merged into larger convex
# parts (the greedy merge is quadratic).
_MERGE_LIMIT = 64
# Grid-line crossings expanded at once by the raster walk (cache-sized).
_CHUNK = 1 << 13


class DangerSources(NamedTuple):
    """Danger sources as arrays: world positions ``(K, 2)`` and radii ``(K,)``."""

    positions: np.ndarray
    d_min: np.ndarray
    d_max: np.ndarray


def source_danger(d, d_min, d_max, beta: float) -> np.ndarray:
    """``F_j(d)`` of distances ``d`` whose last axis runs over the K sources.

    ``F_j(d) = 1`` for ``d <= d_min_j``, ``0`` for ``d >= d_max_j`` and
    ``exp(-beta (d - d_min_j) / (d_max_j - d_min_j))`` in between.
    """
    # The ratio is clipped to [0, 1] (only used there) so far-away points do not overflow.
    graded = np.exp(-beta * np.clip((d - d_min) / (d_max - d_min), 0.0, 1.0))
    return np.where(d <= d_min, 1.0, np.where(d >= d_max, 0.0, graded))


def polyline_length_danger(points, positions, d_min, d_max, beta):
    """Length and danger degree of a batch of polylines.

    ``points`` is ``(N, V, 2)`` float64 polylines (V >= 2 vertices, world
    coordinates); ``positions`` ``(K, 2)``, ``d_min`` ``(K,)``, ``d_max``
    ``(K,)`` the danger sources; ``beta > 0``. Returns ``(length (N,),
    danger (N,))``: the length is the sum of the segment lengths; the danger
    is the largest over sources j of ``F_j(d_j)``, ``d_j`` being the smallest
    distance from source j to any segment of the polyline (see
    :func:`source_danger`); it is 0 when K = 0. Zero-length segments are
    allowed (their distance is the distance to the point).

    The arithmetic lives in :mod:`.kernels`: its NumPy reference
    (``polyline_length_danger_numpy``), or its compiled twin, which gives
    the same bits, where numba is installed (``PATHBENCH_KERNELS``).
    """
    from . import kernels

    return kernels.polyline_length_danger(points, positions, d_min, d_max, beta)


@dataclass(frozen=True, eq=False)
class Raster:
    """An occupancy grid in world coordinates.

    ``occupied`` is ``(rows, cols)`` bool with row 0 the BOTTOM row (smallest
    y); ``origin`` is the world (x, y) of the lower-left corner of cell
    (0, 0); cell (r, c) is the square ``[x0 + c res, x0 + (c + 1) res] x
    [y0 + r res, y0 + (r + 1) res]``.
    """

    occupied: np.ndarray
    origin: tuple[float, float] = (0.0, 0.0)
    resolution: float = 1.0
    _tables: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self):
        occ = np.asarray(self.occupied, dtype=bool)
        if occ.ndim != 2 or occ.shape[0] < 1 or occ.shape[1] < 1:
            raise ValueError(f"occupied must be a non-empty 2-D array, got shape {occ.shape}")
        if not (np.isfinite(self.resolution) and self.resolution > 0):
            raise ValueError(f"resolution must be > 0, got {self.resolution}")
        occ = np.array(occ, dtype=bool, order="C", copy=True)
        occ.setflags(write=False)
        object.__setattr__(self, "occupied", occ)
        object.__setattr__(self, "origin", (float(self.origin[0]), float(self.origin[1])))
        object.__setattr__(self, "resolution", float(self.resolution))

    @property
    def shape(self) -> tuple[int, int]:
        return self.occupied.shape

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of the raster in world coordinates."""
        rows, cols = self.shape
        x0, y0 = self.origin
        return (x0, y0, x0 + cols * self.resolution, y0 + rows * self.resolution)

    def to_cells(self, points) -> np.ndarray:
        """World points ``(..., 2)`` in cell units ``(u, v)``: u along columns, v along rows."""
        return (np.asarray(points, dtype=float) - np.asarray(self.origin)) / self.resolution

    def corner_contacts(self) -> np.ndarray:
        """``(rows + 1, cols + 1)`` bool: points where two occupied cells meet at a corner only.

        Point (k, c) is the corner shared by cells (k-1, c-1), (k-1, c),
        (k, c-1), (k, c); cells outside the raster count as free.
        """
        occ = np.pad(self.occupied, 1)
        a, b = occ[:-1, :-1], occ[:-1, 1:]  # below-left, below-right
        c, d = occ[1:, :-1], occ[1:, 1:]  # above-left, above-right
        return (a & d & ~b & ~c) | (b & c & ~a & ~d)

    def blocked_regions(self) -> int:
        """The number of 8-connected components of occupied cells."""
        from scipy import ndimage

        return int(ndimage.label(self.occupied, structure=np.ones((3, 3)))[1])

    def polygons(self):
        """The occupied cells as shapely polygons (the union of the closed cells), world coords."""
        rows, cols = np.nonzero(self.occupied)
        if len(rows) == 0:
            return shapely.GeometryCollection()
        x0, y0 = self.origin
        res = self.resolution
        boxes = shapely.box(
            x0 + cols * res, y0 + rows * res, x0 + (cols + 1) * res, y0 + (rows + 1) * res
        )
        return shapely.union_all(boxes)

    def _row_tables(self, transposed: bool):
        """Tables of the row-band walk (of the raster, or of its transpose).

        With ``P_r(u)`` the occupied measure of columns ``[0, u]`` in row r
        (0 outside the raster), ``P_r(u) = pre[r, c] + (u - c) occ[r, c]``,
        ``c = floor(u)``; the difference across grid line k,
        ``Q_k(u) = P_{k-1}(u) - P_k(u)``, is ``qpre[k, c] + (u - c) qocc[k, c]``.
        ``both[k, c]``: rows k-1 and k both occupied in column c (their common
        edge is blocked interior), ``line_pre`` its prefix sums along the line;
        ``contact_pre[k, c]`` counts the corner contacts among points
        ``0 .. c-1`` of line k. The first four are flattened, ``cols + 1`` wide.
        """
        key = "T" if transposed else "N"
        if key not in self._tables:
            occ = self.occupied.T if transposed else self.occupied
            contact = self.corner_contacts()
            if transposed:
                contact = contact.T
            rows, cols = occ.shape
            # Rows -1 .. rows; column j + 1 holds cell column j, columns 0 and
            # cols + 1 are guards (u just outside [0, cols] by round-off).
            occ_pad = np.zeros((rows + 2, cols + 2))
            occ_pad[1:-1, 1:-1] = occ
            pre_pad = np.zeros((rows + 2, cols + 2))
            np.cumsum(occ_pad[:, 1:-1], axis=1, out=pre_pad[:, 2:])
            qpre = pre_pad[:-1] - pre_pad[1:]  # line k lies between padded rows k and k + 1
            qocc = occ_pad[:-1] - occ_pad[1:]
            both = np.zeros((rows + 1, cols), dtype=bool)
            both[1:-1] = occ[:-1] & occ[1:]
            line_pre = np.zeros((rows + 1, cols + 1))
            np.cumsum(both, axis=1, out=line_pre[:, 1:])
            contact_pre = np.zeros((rows + 1, cols + 2))
            np.cumsum(contact, axis=1, out=contact_pre[:, 1:])
            # Small integer types (exact: counts are at most 4096 per row) keep a large map's
            # tables in memory; arithmetic on them is done in float64.
            self._tables[key] = dict(
                rows=rows,
                cols=cols,
                occ=occ_pad[1:-1].ravel().astype(np.int8),
                pre=pre_pad[1:-1].ravel().astype(np.float32),
                qpre=qpre.ravel().astype(np.int16 if cols < 32767 else np.int32),
                qocc=qocc.ravel().astype(np.int8),
                both=both,
                line_pre=line_pre.astype(np.float32),
                contact=contact,
                contact_pre=contact_pre.astype(np.int32),
            )
        return self._tables[key]

    def blocked_cells_length(self, a, b) -> np.ndarray:
        """Per segment ``a[i] -> b[i]`` ``(M, 2)`` world points: the blocked length (world units).

        The length inside the interior of the union of the closed occupied
        cells, exactly, plus ``POINT_PENALTY * resolution`` for each corner
        contact the segment meets and for a zero-length segment in the blocked
        set. Each segment is walked along its shorter axis: one step per
        grid line it crosses, with prefix sums along the longer axis.
        """
        a = np.asarray(a, dtype=float).reshape(-1, 2)
        b = np.asarray(b, dtype=float).reshape(-1, 2)
        seg_len = np.hypot(b[:, 0] - a[:, 0], b[:, 1] - a[:, 1])
        ca, cb = self.to_cells(a), self.to_cells(b)
        # Snap coordinates within the tolerance of a grid line onto it.
        for arr in (ca, cb):
            near = np.rint(arr)
            snap = np.abs(arr - near) <= TOLERANCE
            arr[snap] = near[snap]
        du = cb[:, 0] - ca[:, 0]
        dv = cb[:, 1] - ca[:, 1]
        ua, ub = self._clip(ca, cb)
        out = np.zeros(len(ua))
        row_mode = np.abs(dv) <= np.abs(du)
        moving = (du != 0) | (dv != 0)
        for transposed, mask in ((False, row_mode), (True, ~row_mode)):
            idx = np.flatnonzero(mask & moving)
            if len(idx) == 0:
                continue
            if transposed:
                pa, pb = ua[idx][:, ::-1], ub[idx][:, ::-1]
                major = np.abs(dv[idx])
            else:
                pa, pb = ua[idx], ub[idx]
                major = np.abs(du[idx])
            measure, contacts = self._band_walk(pa, pb, transposed)
            # World length per cell unit along the long axis.
            out[idx] = measure * (seg_len[idx] / major) + POINT_PENALTY * self.resolution * contacts
        still = np.flatnonzero(~moving)
        if len(still):
            inside = self._points_blocked(ca[still])
            out[still] = np.where(inside, POINT_PENALTY * self.resolution, 0.0)
        return out

    def _clip(self, ua, ub):
        """The parts of segments (cell units) inside the raster; NaN rows for segments outside it.

        A segment that lies inside is returned unchanged (bit for bit).
        """
        rows, cols = self.shape
        d = ub - ua
        t_lo = np.zeros(len(ua))
        t_hi = np.ones(len(ua))
        with np.errstate(all="ignore"):
            for axis, up in ((0, cols), (1, rows)):
                p, q = ua[:, axis], d[:, axis]
                t1, t2 = -p / q, (up - p) / q
                moving = q != 0
                t_lo = np.where(moving, np.maximum(t_lo, np.minimum(t1, t2)), t_lo)
                t_hi = np.where(moving, np.minimum(t_hi, np.maximum(t1, t2)), t_hi)
                t_hi = np.where(~moving & ((p < 0) | (p > up)), -1.0, t_hi)
        ua, ub = ua.copy(), ub.copy()
        cut_lo, cut_hi = t_lo > 0, t_hi < 1
        if cut_lo.any() or cut_hi.any():
            new_a = ua + t_lo[:, None] * d
            new_b = ua + t_hi[:, None] * d
            ua[cut_lo] = new_a[cut_lo]
            ub[cut_hi] = new_b[cut_hi]
            gone = t_hi < t_lo
            ua[gone] = np.nan
            ub[gone] = np.nan
            # Clipped ends sit on the border up to round-off: put them on it.
            np.clip(ua, [0.0, 0.0], [cols, rows], out=ua)
            np.clip(ub, [0.0, 0.0], [cols, rows], out=ub)
        return ua, ub

    def _points_blocked(self, uv: np.ndarray) -> np.ndarray:
        """Whether points in cell units are in the blocked set (interior or a corner contact)."""
        occ = np.pad(self.occupied, 1)  # index shift +1
        u, v = uv[:, 0], uv[:, 1]
        blocked = np.ones(len(uv), dtype=bool)
        ui, vi = np.rint(u), np.rint(v)
        on_u, on_v = u == ui, v == vi
        # Every closed cell containing the point must be occupied.
        for du in (0, 1):
            for dv in (0, 1):
                cu = np.where(on_u, ui - du, np.floor(u))
                cv = np.where(on_v, vi - dv, np.floor(v))
                cu = np.clip(cu + 1, 0, occ.shape[1] - 1).astype(np.intp)
                cv = np.clip(cv + 1, 0, occ.shape[0] - 1).astype(np.intp)
                blocked &= occ[cv, cu]
        contact = self.corner_contacts()
        corner = on_u & on_v
        ki = np.clip(vi, 0, contact.shape[0] - 1).astype(np.intp)
        ci = np.clip(ui, 0, contact.shape[1] - 1).astype(np.intp)
        inside = (vi >= 0) & (vi < contact.shape[0]) & (ui >= 0) & (ui < contact.shape[1])
        return blocked | (corner & inside & contact[ki, ci])

    def _band_walk(self, pa: np.ndarray, pb: np.ndarray, transposed: bool):
        """Blocked measure along u (cell units) and contact count of segments with |dv| <= |du|.

        Compiled where ``PATHBENCH_KERNELS`` allows it (``kernels.band_walk``, the same bits),
        else :meth:`_band_walk_numpy`.
        """
        from . import kernels

        if kernels.backend() == "numba":
            tb = self._row_tables(transposed)
            if "contact_c" not in tb:
                tb["contact_c"] = np.ascontiguousarray(tb["contact"])
            return kernels.band_walk(pa, pb, tb, TOLERANCE)
        return self._band_walk_numpy(pa, pb, transposed)

    def _band_walk_numpy(self, pa: np.ndarray, pb: np.ndarray, transposed: bool):
        """Blocked measure along u (cell units) and contact count of segments with |dv| <= |du|.

        The segments lie inside the raster (clipped; NaN rows are empty).
        Cut at the horizontal grid lines it crosses, a segment stays in one
        row per piece, where the occupied measure of its u-range is a
        difference of the row's prefix sums. As u is monotone along the
        segment the pieces telescope: measure = |P_last(u_end) - P_first(u_start)
        + sum over the crossed lines k of Q_k(u_k)|. For a free segment every
        term is an integer, so the sum is exactly 0.
        """
        tb = self._row_tables(transposed)
        rows, cols = tb["rows"], tb["cols"]
        width = cols + 2
        m = len(pa)
        empty = np.isnan(pa[:, 0])
        pa = np.where(empty[:, None], 0.5, pa)
        pb = np.where(empty[:, None], 0.5, pb)
        swap = pa[:, 1] > pb[:, 1]
        lo = np.where(swap[:, None], pb, pa)  # the end with the smaller v
        hi = np.where(swap[:, None], pa, pb)
        v0, v1 = lo[:, 1], hi[:, 1]
        u0, u1 = lo[:, 0], hi[:, 0]
        dv = v1 - v0
        flat = dv == 0
        slope = np.where(flat, 0.0, (u1 - u0) / np.where(flat, 1.0, dv))  # du per unit v
        row0 = np.minimum(np.floor(v0), rows - 1)
        kmin = row0 + 1.0
        crossings = np.maximum(np.ceil(v1) - kmin, 0.0).astype(np.intp)
        crossings[flat] = 0

        def prefix(row, u):
            up = u + 1.0  # guard column 0 holds u in [-1, 0)
            c = up.astype(np.intp)
            flat_i = row.astype(np.intp) * width + c
            return tb["pre"][flat_i] + (up - c) * tb["occ"][flat_i]

        # End terms: P_last(u_end) - P_first(u_start).
        measure = prefix(row0 + crossings, u1) - prefix(row0, u0)

        contacts = np.zeros(m)
        segs = np.flatnonzero(crossings > 0)
        if len(segs):
            base = (u0 + (kmin - v0) * slope)[segs] + 1.0  # u + 1 at the first crossing
            measure[segs] += self._crossings(
                tb, segs, crossings[segs], kmin[segs].astype(np.intp), base, slope[segs], contacts
            )
        measure = np.abs(measure)
        # Round-off at a crossing next to a cell edge: within the tolerance is touching.
        measure[measure <= TOLERANCE] = 0.0

        # Horizontal segments lying on a grid line: the interior there is
        # where both neighbouring rows are occupied.
        line_flat = flat & (v0 == np.rint(v0)) & ~empty
        on_line = np.flatnonzero(line_flat)
        if len(on_line):
            k = v0[on_line].astype(np.intp)
            ua_ = np.minimum(u0, u1)[on_line]
            ub_ = np.maximum(u0, u1)[on_line]
            both, line_pre = tb["both"], tb["line_pre"]

            def at(u):
                c = np.minimum(u.astype(np.intp), cols - 1)
                return line_pre[k, c] + (u - c) * both[k, c]

            measure[on_line] = at(ub_) - at(ua_)
            # Contact points on the line with ua_ <= c <= ub_.
            c_lo = np.ceil(ua_).astype(np.intp)
            c_hi = np.floor(ub_).astype(np.intp) + 1
            contact_pre = tb["contact_pre"]
            contacts[on_line] = contact_pre[k, c_hi] - contact_pre[k, np.minimum(c_lo, c_hi)]

        # End points on a grid point that is a corner contact.
        ends = np.concatenate([lo, hi])
        ends_seg = np.concatenate([np.arange(m), np.arange(m)])
        grid_pt = (ends[:, 0] == np.rint(ends[:, 0])) & (ends[:, 1] == np.rint(ends[:, 1]))
        grid_pt &= ~np.tile(line_flat | empty, 2)  # counted above, or outside
        if grid_pt.any():
            ks = ends[grid_pt, 1].astype(np.intp)
            cs = ends[grid_pt, 0].astype(np.intp)
            found = tb["contact"][ks, cs]
            np.add.at(contacts, ends_seg[grid_pt][found], 1.0)
        measure[empty] = 0.0
        contacts[empty] = 0.0
        return measure, contacts

    @staticmethod
    def _crossings(tb, segs, counts, kmin, base, slope, contacts):
        """Sum of ``Q_k(u_k)`` over the grid lines each segment crosses; counts contacts met.

        Segment j crosses lines ``kmin[j] .. kmin[j] + counts[j] - 1`` at
        ``u + 1 = base[j] + i slope[j]``. The crossings are expanded in chunks
        that stay in the cache.
        """
        width = tb["cols"] + 2
        qpre, qocc, contact = tb["qpre"], tb["qocc"], tb["contact"]
        ends = np.cumsum(counts)
        out = np.empty(len(segs))
        lo = 0
        while lo < len(segs):
            start = ends[lo - 1] if lo else 0
            hi = int(np.searchsorted(ends, start + _CHUNK, side="right"))
            hi = max(hi, lo + 1)
            cnt = counts[lo:hi]
            total = int(ends[hi - 1] - start)
            first = np.zeros(hi - lo, dtype=np.intp)
            np.cumsum(cnt[:-1], out=first[1:])
            ar = np.arange(total)
            i = ar - np.repeat(first, cnt)
            k = np.repeat(kmin[lo:hi], cnt) + i
            sl = np.repeat(slope[lo:hi], cnt)
            u = np.repeat(base[lo:hi], cnt) + i * sl
            np.clip(u, 0.0, width - 1.0, out=u)
            c = u.astype(np.intp)
            frac = u - c
            flat_i = k * width + c
            q = qpre[flat_i] + frac * qocc[flat_i]
            out[lo:hi] = np.add.reduceat(q, first)
            hit = np.flatnonzero(np.abs(frac - 0.5) >= 0.5 - TOLERANCE)
            if len(hit):
                cc = np.rint(u[hit]).astype(np.intp) - 1
                found = contact[k[hit], cc]
                owner = np.searchsorted(first, hit[found], side="right") - 1
                np.add.at(contacts, segs[lo + owner], 1.0)
            lo = hi
        return out


class _ConvexSet:
    """Convex polygons as padded half-plane arrays, for exact clipping of many segments."""

    def __init__(self, polygons: list[np.ndarray], tolerance: float):
        self.count = len(polygons)
        kmax = max((len(p) for p in polygons), default=1)
        normals = np.zeros((self.count, kmax, 2))
        # Padding rows have normal 0 and offset 1: s = 0 - 1 = -1 < -tol, never binding.
        offsets = np.ones((self.count, kmax))
        for j, v in enumerate(polygons):
            if _signed_area(v) < 0:
                v = v[::-1]
            e = np.roll(v, -1, axis=0) - v
            keep = np.hypot(e[:, 0], e[:, 1]) > 0  # repeated vertices give no edge
            v, e = v[keep], e[keep]
            n = np.column_stack([e[:, 1], -e[:, 0]])
            n /= np.hypot(n[:, 0], n[:, 1])[:, None]
            normals[j, : len(v)] = n
            offsets[j, : len(v)] = np.einsum("ij,ij->i", n, v)
        self.normals, self.offsets = normals, offsets
        self.tolerance = tolerance

    def intervals(self, a, d, j: int):
        """Open-interior parameter intervals ``(t_lo, t_hi)`` of segments ``a + t d`` in polygon j.

        Empty when ``t_hi <= t_lo``. A point is inside when it lies more than
        the tolerance inside every edge's line.
        """
        ax, ay, dx, dy = a[:, 0], a[:, 1], d[:, 0], d[:, 1]
        t_lo = np.zeros(len(a))
        t_hi = np.ones(len(a))
        tol = self.tolerance
        # Edge by edge on whole columns: short reductions over k are slow in NumPy.
        for (nx, ny), off in zip(self.normals[j], self.offsets[j], strict=True):
            if nx == 0.0 and ny == 0.0:
                continue  # padding
            s_a = ax * nx + ay * ny - off  # signed distance of the start, > 0 outside
            slope = dx * nx + dy * ny
            with np.errstate(all="ignore"):
                ratio = (-tol - s_a) / slope
            # slope < 0: t > ratio; slope > 0: t < ratio; slope == 0: all or nothing.
            zero = slope == 0
            if zero.any():
                ratio[zero] = np.where(s_a[zero] < -tol, -np.inf, np.inf)
            rising = slope > 0
            np.maximum(t_lo, np.where(rising, -np.inf, ratio), out=t_lo)
            np.minimum(t_hi, np.where(rising, ratio, np.inf), out=t_hi)
        return t_lo, t_hi


def _normal(values: np.ndarray) -> np.ndarray:
    """``values`` with every subnormal number (magnitude below 2.2e-308) set to 0, in place.

    GEOS overflows on such coordinates (seen in simplifying a union), and they
    lie far below the world's tolerance, so reading them as 0 moves nothing a
    path can tell apart.
    """
    values[np.abs(values) < np.finfo(float).tiny] = 0.0
    return values


def _disjoint_pieces(polygons) -> np.ndarray:
    """The obstacles as polygons with disjoint interiors: touching or overlapping ones united."""
    polygons = np.asarray(polygons, dtype=object)
    if len(polygons) < 2:
        return polygons
    tree = shapely.STRtree(polygons)
    i, j = tree.query(polygons, predicate="intersects")
    if not np.any(i != j):
        return polygons
    # Connected groups of intersecting obstacles, each replaced by its union's parts.
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    graph = coo_matrix((np.ones(len(i)), (i, j)), shape=(len(polygons), len(polygons)))
    _, label = connected_components(graph, directed=False)
    pieces = []
    for group in np.unique(label):
        members = polygons[label == group]
        if len(members) == 1:
            pieces.append(members[0])
            continue
        union = shapely.union_all(members)
        pieces.extend(shapely.get_parts(union))
    out = np.empty(len(pieces), dtype=object)
    out[:] = pieces
    return out


def _triangulate(polygon):
    """Convex parts ``(k, 2)`` of a polygon (holes allowed; triangles merged while convex) and
    the inner edges ``(2, 2)`` between them."""
    triangles = [
        np.asarray(t.exterior.coords)[:-1]
        for t in shapely.get_parts(shapely.constrained_delaunay_triangles(polygon))
    ]
    if not np.isclose(
        sum(abs(_signed_area(t)) for t in triangles), polygon.area, rtol=1e-9, atol=1e-12
    ):
        raise shapely.errors.GEOSException("the triangles do not cover the polygon")

    def key(p, q):
        return tuple(sorted((tuple(p), tuple(q))))

    # The triangulation adds no vertex, so an edge not on a ring of the polygon is inner.
    rings = [np.asarray(r.coords) for r in (polygon.exterior, *polygon.interiors)]
    boundary = {key(r[i], r[i + 1]) for r in rings for i in range(len(r) - 1)}
    edges = {key(t[i], t[(i + 1) % 3]) for t in triangles for i in range(3)} - boundary
    # Merge neighbours while the union stays convex (fewer parts to clip against).
    if len(triangles) > _MERGE_LIMIT:  # a large union: its triangles as they are
        return triangles, [np.array(e) for e in sorted(edges)]
    parts = [shapely.Polygon(t) for t in triangles]
    merged = True
    while merged and len(parts) > 1:
        merged = False
        for i in range(len(parts)):
            for j in range(i + 1, len(parts)):
                common = parts[i].intersection(parts[j])
                if common.length > 0:
                    union = shapely.union(parts[i], parts[j])
                    if isinstance(union, shapely.Polygon) and _is_convex(union):
                        parts[i] = shapely.simplify(union, 0.0)
                        del parts[j]
                        merged = True
                        break
            if merged:
                break
    # An inner edge stays one only where it lies on the boundary of a merged part.
    merged_rings = shapely.union_all([p.boundary for p in parts])
    inner = [
        np.array(e)
        for e in sorted(edges)
        if merged_rings.distance(shapely.Point(np.mean(e, axis=0))) <= 1e-12
    ]
    return [np.asarray(p.exterior.coords)[:-1] for p in parts], inner


def _is_convex(polygon) -> bool:
    """Whether a shapely polygon is convex and has no holes (up to round-off in its area)."""
    if len(polygon.interiors):
        return False
    return abs(shapely.convex_hull(polygon).area - polygon.area) <= 1e-12 * max(polygon.area, 1.0)


def _signed_area(v: np.ndarray) -> float:
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


class World:
    """S, T, bounds, obstacles (polygons and/or a raster) and danger sources.

    ``polygons`` are simple polygons ``(k_i, 2)`` in world coordinates;
    ``raster`` an optional :class:`Raster`; ``sources`` a
    :class:`DangerSources` (None: no sources); ``bounds`` ``(xmin, ymin,
    xmax, ymax)``, a path must stay inside the closed rectangle, and inside a
    raster's extent (the two must overlap); the outside of both is blocked
    like an obstacle (the module docstring's rule).
    """

    def __init__(
        self,
        start,
        target,
        bounds,
        *,
        polygons=(),
        raster: Raster | None = None,
        sources: DangerSources | None = None,
        beta: float = 3.0,
    ):
        self.start = np.array(start, dtype=float).reshape(2)
        self.target = np.array(target, dtype=float).reshape(2)
        xmin, ymin, xmax, ymax = (float(b) for b in bounds)
        if not (xmin < xmax and ymin < ymax):
            raise ValueError(
                f"bounds must be (xmin, ymin, xmax, ymax) with xmin < xmax and "
                f"ymin < ymax, got {tuple(bounds)}"
            )
        self.bounds = (xmin, ymin, xmax, ymax)
        self.polygons = tuple(_normal(np.array(p, dtype=float).reshape(-1, 2)) for p in polygons)
        self.raster = raster
        if sources is None:
            sources = DangerSources(np.zeros((0, 2)), np.zeros(0), np.zeros(0))
        self.sources = DangerSources(
            np.asarray(sources.positions, dtype=float).reshape(-1, 2),
            np.asarray(sources.d_min, dtype=float).reshape(-1),
            np.asarray(sources.d_max, dtype=float).reshape(-1),
        )
        self.beta = float(beta)
        self.scale = max(xmax - xmin, ymax - ymin, 1.0)
        self.tolerance = TOLERANCE * self.scale

        self.shapely_polygons = np.empty(len(self.polygons), dtype=object)
        self.shapely_polygons[:] = [shapely.Polygon(p) for p in self.polygons]
        self._pieces = _disjoint_pieces(self.shapely_polygons)
        # Convex parts with disjoint interiors: non-convex pieces are triangulated; the
        # inner edges of a triangulation are interior too and are kept apart.
        convex_parts, diagonals, others = [], [], []
        for piece in self._pieces:
            if _is_convex(piece):
                convex_parts.append(np.asarray(piece.exterior.coords)[:-1])
                continue
            try:
                triangles, inner = _triangulate(piece)
            except shapely.errors.GEOSException:
                others.append(piece)  # GEOS cannot triangulate it: exact geometry below
                continue
            convex_parts += triangles
            diagonals += inner
        self._others = np.empty(len(others), dtype=object)
        self._others[:] = others
        self._convex = _ConvexSet(convex_parts, self.tolerance)
        self._diagonals = np.array(diagonals, dtype=float).reshape(-1, 2, 2)
        parts = np.empty(len(convex_parts), dtype=object)
        parts[:] = [shapely.Polygon(v) for v in convex_parts]
        self._n_parts = len(convex_parts)
        self._tree = shapely.STRtree(parts) if self._n_parts else None
        self._bbox = shapely.bounds(parts).reshape(-1, 4)
        # The free box: the bounds, cut to the raster's extent (its outside is blocked).
        box = self.bounds
        if raster is not None:
            ex = raster.extent
            box = (max(xmin, ex[0]), max(ymin, ex[1]), min(xmax, ex[2]), min(ymax, ex[3]))
            if not (box[0] < box[2] and box[1] < box[3]):
                raise ValueError(f"bounds {self.bounds} do not overlap the raster's extent {ex}")
        self._box = box
        self._frame = self._frame_intervals()

    def _frame_intervals(self):
        """Per side of the free box: ``(axis, coordinate, intervals (n, 2))`` along it.

        The intervals are where an obstacle touches the side from inside
        along a length (its boundary runs on the side): there the side lies in
        the interior of obstacles plus outside. Portions of a side inside an
        obstacle's interior are left out (the obstacle's own length counts
        them). Computed exactly with shapely from the polygons and the raster
        cells within one cell of each side.
        """
        xmin, ymin, xmax, ymax = self._box
        box = shapely.box(xmin, ymin, xmax, ymax)
        sides = (
            (1, ymin, (xmin, ymin, xmax, ymin)),
            (1, ymax, (xmin, ymax, xmax, ymax)),
            (0, xmin, (xmin, ymin, xmin, ymax)),
            (0, xmax, (xmax, ymin, xmax, ymax)),
        )
        out = []
        for axis, coord, (x0, y0, x1, y1) in sides:
            line = shapely.LineString([(x0, y0), (x1, y1)])
            parts = [p for p in self._pieces if shapely.intersects(p, line)]
            if self.raster is not None:
                parts += self._raster_cells_near(axis, coord)
            if not parts:
                continue
            geom = shapely.union_all(parts)
            inner = shapely.intersection(geom, box)
            areas: list[BaseGeometry] = [
                g for g in shapely.get_parts(inner) if isinstance(g, shapely.Polygon)
            ]
            inner = shapely.union_all(areas or [shapely.GeometryCollection()])
            touch = shapely.intersection(shapely.intersection(inner, line), geom.boundary)
            ivs = []
            for g in shapely.get_parts(
                shapely.line_merge(touch) if isinstance(touch, shapely.MultiLineString) else touch
            ):
                if isinstance(g, shapely.LineString) and g.length > 0:
                    c = np.asarray(g.coords)[:, 1 - axis]
                    ivs.append((c.min(), c.max()))
            if ivs:
                out.append((axis, coord, np.array(ivs, dtype=float)))
        return out

    def _raster_cells_near(self, axis, coord):
        """The raster's occupied cells whose closed square is within one cell of a side line."""
        r = self.raster
        assert r is not None  # called for a world with a raster only
        rows, cols = r.shape
        k = (coord - r.origin[axis]) / r.resolution
        lo, hi = int(np.floor(k)) - 1, int(np.ceil(k)) + 1
        occ = r.occupied
        if axis == 0:
            sel = occ[:, max(lo, 0) : min(hi, cols)]
            rr, cc = np.nonzero(sel)
            cc = cc + max(lo, 0)
        else:
            sel = occ[max(lo, 0) : min(hi, rows), :]
            rr, cc = np.nonzero(sel)
            rr = rr + max(lo, 0)
        if len(rr) == 0:
            return []
        x0, y0 = r.origin
        res = r.resolution
        return list(
            shapely.box(x0 + cc * res, y0 + rr * res, x0 + (cc + 1) * res, y0 + (rr + 1) * res)
        )

    def _frame_length(self, a, b, seg_len):
        """Length each segment runs along the free box's edge where an obstacle touches it.

        Plus ``POINT_PENALTY`` for a zero-length segment strictly inside such an interval.
        """
        out = np.zeros(len(a))
        tol = self.tolerance
        for axis, coord, ivs in self._frame:
            on = np.flatnonzero(
                (np.abs(a[:, axis] - coord) <= tol) & (np.abs(b[:, axis] - coord) <= tol)
            )
            if len(on) == 0:
                continue
            other = 1 - axis
            s0 = np.minimum(a[on, other], b[on, other])[:, None]
            s1 = np.maximum(a[on, other], b[on, other])[:, None]
            cover = np.clip(
                np.minimum(s1, ivs[None, :, 1]) - np.maximum(s0, ivs[None, :, 0]), 0.0, None
            ).sum(axis=1)
            # Along the edge the segment's length is its extent along the side.
            span = (s1 - s0)[:, 0]
            length = np.where(span > 0, cover * seg_len[on] / np.where(span > 0, span, 1.0), 0.0)
            length[length <= tol] = 0.0
            out[on] += length
        # A point is blocked strictly inside an interval, or at a corner of the box where
        # intervals of both sides end (the obstacle fills the corner).
        still = np.flatnonzero(seg_len == 0)
        if len(still) and self._frame:
            p = a[still]
            strict = np.zeros(len(still), dtype=bool)
            closed = np.zeros(len(still), dtype=int)
            for axis, coord, ivs in self._frame:
                on = np.abs(p[:, axis] - coord) <= tol
                c = p[:, 1 - axis][:, None]
                strict |= on & np.any(
                    (c > ivs[None, :, 0] + tol) & (c < ivs[None, :, 1] - tol), axis=1
                )
                closed += on & np.any(
                    (c >= ivs[None, :, 0] - tol) & (c <= ivs[None, :, 1] + tol), axis=1
                )
            out[still[strict | (closed >= 2)]] = POINT_PENALTY
        return out

    # -- objectives ---------------------------------------------------------
    def objectives(self, points) -> tuple[np.ndarray, np.ndarray]:
        """(length, danger) of polylines ``(N, V, 2)``: :func:`polyline_length_danger` here."""
        s = self.sources
        return polyline_length_danger(points, s.positions, s.d_min, s.d_max, self.beta)

    # -- feasibility --------------------------------------------------------
    def segment_blocked_length(self, a, b) -> np.ndarray:
        """``(M,)`` blocked length of segments ``a[i] -> b[i]`` (``(M, 2)`` each).

        The length inside obstacles (each polygon's open interior, the
        raster's blocked interior) plus the length outside the bounds, plus
        the point penalties of the module docstring. 0 iff the segment is free.
        """
        a = np.asarray(a, dtype=float).reshape(-1, 2)
        b = np.asarray(b, dtype=float).reshape(-1, 2)
        if len(a) == 0:
            return np.zeros(0)
        d = b - a
        seg_len = np.hypot(d[:, 0], d[:, 1])
        out = self._outside_length(a, d, seg_len)
        if self._frame:
            out += self._frame_length(a, b, seg_len)
        if len(self._pieces):
            out += self._polygon_length(a, b, d, seg_len)
        if self.raster is not None:
            out += self.raster.blocked_cells_length(a, b)
        return out

    def blocked_length(self, points) -> np.ndarray:
        """``(N,)`` total length of each polyline inside obstacles or outside the bounds.

        Exact (up to the tolerance of the module docstring); 0 iff the
        polyline is feasible. Passing a raster's zero-width corner gap counts
        as blocked (a positive penalty), so does leaving the bounds.
        """
        points = np.asarray(points, dtype=float)
        n, v = points.shape[0], points.shape[1]
        a = points[:, :-1].reshape(-1, 2)
        b = points[:, 1:].reshape(-1, 2)
        return self.segment_blocked_length(a, b).reshape(n, v - 1).sum(axis=1)

    def segments_blocked(self, points) -> np.ndarray:
        """``(N, V - 1)`` blocked length of each segment of polylines ``(N, V, 2)``."""
        points = np.asarray(points, dtype=float)
        n, v = points.shape[0], points.shape[1]
        a = points[:, :-1].reshape(-1, 2)
        b = points[:, 1:].reshape(-1, 2)
        return self.segment_blocked_length(a, b).reshape(n, v - 1)

    def exact_feasible(self, points) -> np.ndarray:
        """``(N,)`` bool: the polyline enters no obstacle interior, passes no zero-width
        corner gap of a raster, and stays within the bounds."""
        return self.blocked_length(points) <= 0.0

    def segments_free(self, a, b) -> np.ndarray:
        """``(M,)`` bool for segments ``a[i] -> b[i]``: the rule of :meth:`exact_feasible`."""
        return self.segment_blocked_length(a, b) <= 0.0

    def points_free(self, points) -> np.ndarray:
        """``(M,)`` bool: whether each point ``(M, 2)`` is in free space (a zero-length path)."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        return self.segments_free(points, points)

    def _outside_length(self, a, d, seg_len):
        """Length of each segment outside the closed free box (Liang-Barsky): the bounds,
        cut to a raster's extent."""
        xmin, ymin, xmax, ymax = self._box
        tol = self.tolerance
        b = a + d
        ends = np.concatenate([a, b])
        if (
            ends[:, 0].min() >= xmin - tol
            and ends[:, 0].max() <= xmax + tol
            and ends[:, 1].min() >= ymin - tol
            and ends[:, 1].max() <= ymax + tol
        ):
            return np.zeros(len(a))  # every end inside the (convex) rectangle

        def outside(slack):
            t_lo = np.zeros(len(a))
            t_hi = np.ones(len(a))
            never = np.zeros(len(a), dtype=bool)
            with np.errstate(all="ignore"):
                for axis, low, up in (
                    (0, xmin - slack, xmax + slack),
                    (1, ymin - slack, ymax + slack),
                ):
                    p, q = a[:, axis], d[:, axis]
                    t1 = (low - p) / q
                    t2 = (up - p) / q
                    moving = q != 0
                    t_lo = np.where(moving, np.maximum(t_lo, np.minimum(t1, t2)), t_lo)
                    t_hi = np.where(moving, np.minimum(t_hi, np.maximum(t1, t2)), t_hi)
                    never |= ~moving & ((p < low) | (p > up))
            inside = np.where(never, 0.0, np.clip(t_hi - t_lo, 0.0, 1.0))
            return seg_len * (1.0 - inside), never

        # Within the tolerance of the box counts as on it; a segment that does leave the
        # widened box gets its exact length outside the box.
        loose, never = outside(tol)
        exact, _ = outside(0.0)
        out = np.where(loose > 0, exact, 0.0)
        point_out = (seg_len == 0) & never
        return np.where(point_out, POINT_PENALTY, out)

    def _polygon_length(self, a, b, d, seg_len):
        """Length of each segment inside the interior of the union of the obstacle polygons."""
        m = len(a)
        lo = np.minimum(a, b)
        hi = np.maximum(a, b)
        # Convex obstacles: clip against half-planes, obstacle by obstacle.
        from . import kernels

        if kernels.backend() == "numba" and self._n_parts > 32:
            # The compiled clip on the parts listed in the grid cells each segment passes: the
            # clip below, bit for bit, at a cost that grows with the cells a segment passes.
            out = kernels.convex_length_indexed(a, b, d, seg_len, self.tolerance, self._part_grid())
        elif kernels.backend() == "numba":  # the compiled twin of the clip below, bit for bit
            out = kernels.convex_length(
                a,
                b,
                d,
                seg_len,
                self._convex.normals,
                self._convex.offsets,
                self._bbox,
                self.tolerance,
            )
        else:
            out = np.zeros(m)
            out += self._convex_length(a, d, seg_len, lo, hi)
        # Inner edges of triangulated obstacles: length run along them is inside too.
        if len(self._diagonals):
            out += self._along_diagonals(a, d, seg_len)
        # Pieces GEOS could not triangulate (rare): interior = all minus boundary.
        for piece in self._others:
            x0, y0, x1, y1 = piece.bounds
            s = np.flatnonzero(
                (lo[:, 0] <= x1) & (hi[:, 0] >= x0) & (lo[:, 1] <= y1) & (hi[:, 1] >= y0)
            )
            if len(s) == 0:
                continue
            lines = shapely.linestrings(np.stack([a[s], b[s]], axis=1))
            inner = shapely.length(shapely.intersection(lines, piece)) - shapely.length(
                shapely.intersection(lines, piece.boundary)
            )
            out[s] += np.where(inner > self.tolerance, inner, 0.0)
        # A zero-length segment strictly inside an obstacle: one penalty.
        still = np.flatnonzero(seg_len == 0)
        if len(still):
            points = shapely.points(a[still])
            inside = np.zeros(len(still), dtype=bool)
            for piece in self._pieces:
                inside |= shapely.contains_properly(piece, points)
            out[still[inside]] = POINT_PENALTY
        return out

    def _part_grid(self):
        """The grids of the convex parts (``kernels.part_index``), built on first use."""
        grid = self.__dict__.get("_part_grid_index")
        if grid is None:
            from . import kernels

            grid = self.__dict__["_part_grid_index"] = kernels.part_index(
                self._bbox, self.tolerance, self._convex.normals, self._convex.offsets
            )
        return grid

    def _convex_length(self, a, d, seg_len, lo, hi):
        """Per segment, its length inside the convex parts (half-plane clips, NumPy)."""
        m = len(a)
        if self._n_parts <= 32:
            bb = self._bbox

            def candidates(j):
                return np.flatnonzero(
                    (lo[:, 0] <= bb[j, 2])
                    & (hi[:, 0] >= bb[j, 0])
                    & (lo[:, 1] <= bb[j, 3])
                    & (hi[:, 1] >= bb[j, 1])
                )
        else:  # bounding boxes of the segments against the obstacles' tree
            assert self._tree is not None  # built whenever there are parts
            boxes = shapely.box(lo[:, 0], lo[:, 1], hi[:, 0], hi[:, 1])
            seg_idx, poly_idx = self._tree.query(boxes)
            order = np.argsort(poly_idx, kind="stable")
            seg_idx, poly_idx = seg_idx[order], poly_idx[order]
            cut = np.searchsorted(poly_idx, np.arange(self._n_parts + 1))

            def candidates(j):
                return seg_idx[cut[j] : cut[j + 1]]

        # Convex obstacles: clip against half-planes, obstacle by obstacle.
        parts = []
        for j in range(self._n_parts):
            s = candidates(j)
            if len(s):
                parts.append((s, *self._convex.intervals(a[s], d[s], j)))
        if parts:
            s = np.concatenate([p[0] for p in parts])
            t_lo = np.concatenate([p[1] for p in parts])
            t_hi = np.concatenate([p[2] for p in parts])
        else:
            s, t_lo, t_hi = (np.zeros(0, dtype=np.intp), np.zeros(0), np.zeros(0))
        frac = np.clip(t_hi - t_lo, 0.0, None)
        # Round-off along an edge (the direction is parallel only up to an ulp): touching.
        frac[frac * seg_len[s] <= self.tolerance] = 0.0
        return np.bincount(s, weights=frac, minlength=m) * seg_len

    def _along_diagonals(self, a, d, seg_len):
        """Length of each segment lying on an inner edge of a triangulated obstacle."""
        from . import kernels

        tol = self.tolerance
        units = []
        for p, q in self._diagonals:
            e = q - p
            e_len = float(np.hypot(*e))
            units.append(e / e_len)
        # The segments to test: all, or (compiled) those the same test finds near some edge.
        near, an, dn, ln = None, a, d, seg_len
        if kernels.backend() == "numba" and len(a):
            near = np.flatnonzero(
                kernels.near_lines(a, d, seg_len, self._diagonals[:, 0], np.array(units), tol)
            )
            an, dn, ln = a[near], d[near], seg_len[near]
        hits = []  # (segment, t_from, t_to) along some inner edge; edges may overlap
        for (p, q), u in zip(self._diagonals, units, strict=True):
            # Both ends of the segment within the tolerance of the edge's line.
            off_a = (an[:, 0] - p[0]) * u[1] - (an[:, 1] - p[1]) * u[0]
            off_b = off_a + dn[:, 0] * u[1] - dn[:, 1] * u[0]
            close = (np.abs(off_a) <= tol) & (np.abs(off_b) <= tol) & (ln > 0)
            on = np.flatnonzero(close) if near is None else near[close]
            if len(on) == 0:
                continue
            # The edge's ends in the segment's parameter t.
            dd = seg_len[on] ** 2
            t_p = ((p[0] - a[on, 0]) * d[on, 0] + (p[1] - a[on, 1]) * d[on, 1]) / dd
            t_q = ((q[0] - a[on, 0]) * d[on, 0] + (q[1] - a[on, 1]) * d[on, 1]) / dd
            lo = np.clip(np.minimum(t_p, t_q), 0.0, 1.0)
            hi = np.clip(np.maximum(t_p, t_q), 0.0, 1.0)
            keep = hi > lo
            hits.append((on[keep], lo[keep], hi[keep]))
        out = np.zeros(len(a))
        if not hits:
            return out
        s = np.concatenate([h[0] for h in hits])
        lo = np.concatenate([h[1] for h in hits])
        hi = np.concatenate([h[2] for h in hits])
        # The union of the intervals of each segment: sorted by (segment, start), a running
        # maximum of the ends (offset by 4 per segment so segments do not mix).
        order = np.lexsort((lo, s))
        s, lo, hi = s[order], lo[order], hi[order]
        reach = np.maximum.accumulate(hi + 4.0 * s)
        before = np.concatenate([[-np.inf], reach[:-1]]) - 4.0 * s
        covered = np.clip(hi - np.maximum(lo, before), 0.0, None)
        np.add.at(out, s, covered * seg_len[s])
        out[out <= tol] = 0.0  # an end point on the edge's line, up to round-off: touching
        return out

    # -- danger levels ------------------------------------------------------
    def danger_radius(self, tau: float) -> np.ndarray:
        """``(K,)`` radii ``r_j`` with ``F_j(d) > tau`` exactly when ``d < r_j``.

        F_j is 1 up to d_min_j, falls from 1 to exp(-beta) on (d_min_j,
        d_max_j) and jumps to 0 at d_max_j. So:

        * ``tau < 0``: every distance qualifies, ``r_j = inf``;
        * ``0 <= tau < exp(-beta)``: ``r_j = d_max_j`` (below the jump);
        * ``exp(-beta) <= tau < 1``: ``r_j = d_min_j + (d_max_j - d_min_j) / beta * ln(1 / tau)``
          (``d_max_j`` at ``tau = exp(-beta)``, tending to ``d_min_j`` as tau -> 1);
        * ``tau >= 1``: no distance gives F_j > 1, ``r_j = 0``.

        A path has danger degree <= tau iff it keeps distance >= r_j from
        every source j.
        """
        s = self.sources
        tau = float(tau)
        if tau < 0:
            return np.full(len(s.positions), np.inf)
        if tau >= 1.0:
            return np.zeros(len(s.positions))
        if tau < np.exp(-self.beta):
            return s.d_max.copy()
        r = s.d_min + (s.d_max - s.d_min) / self.beta * np.log(1.0 / tau)
        return np.clip(r, s.d_min, s.d_max)

    def danger_breakpoints(self) -> np.ndarray:
        """Sorted danger levels where some source's radius jumps or the front may jump:
        0, exp(-beta) (the jump of F_j at d_max_j) and 1."""
        return np.unique([0.0, float(np.exp(-self.beta)), 1.0])

    # -- shapely view -------------------------------------------------------
    def obstacle_geometry(self):
        """All obstacles as one shapely geometry (polygons and the raster's cells), world coords."""
        parts = list(self.shapely_polygons)
        if self.raster is not None:
            parts.append(self.raster.polygons())
        return shapely.union_all(parts) if parts else shapely.GeometryCollection()

    @property
    def obstacle_pieces(self):
        """The obstacles as shapely polygons with disjoint interiors (touching ones united)."""
        return self._pieces

    def __repr__(self) -> str:
        raster = "none" if self.raster is None else "x".join(map(str, self.raster.shape))
        return (
            f"<World S={self.start.tolist()} T={self.target.tolist()} bounds={self.bounds} "
            f"polygons={len(self.polygons)} raster={raster} sources={len(self.sources[0])}>"
        )
