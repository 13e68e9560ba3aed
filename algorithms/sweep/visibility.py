"""Shortest paths among polygons by a reduced visibility graph.

The free space is the bounds rectangle minus the union of the obstacle
polygons (and, for a danger level, the polygons standing for the discs); a
path may touch the bounds and the obstacles. The outside of the bounds is
blocked and united with the obstacles (:func:`frame_polygons`): a path may
run along the bounds next to free space, not along an obstacle's edge that
lies on the bounds (a zero-width gap between the outside and the obstacle).
A shortest path in it that avoids the interiors of the obstacles bends only
at vertices where the free space has a reflex angle (convex corners of the
obstacles), and each of its segments is tangent to the boundary at both
ends. The graph therefore has S, T and those vertices as nodes, and as edges
the pairs that are mutually visible and tangent at both ends; Dijkstra on it
(``scipy.sparse.csgraph``) gives the exact shortest path up to the rounding
tolerance of the orientation tests (``ANGLE_TOL``).

A segment is visible when it enters no interior of the blocked region:
touching the boundary, running along an edge or passing through a vertex
without turning into the obstacle is allowed. Everything is vectorised over
(segments x boundary edges) with numpy; shapely builds the free space.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

__all__ = [
    "Stopped",
    "ANGLE_TOL",
    "circumscribed_polygons",
    "blocked_rings",
    "frame_polygons",
    "segments_blocked",
    "shortest_path",
]

# Sine of the smallest angle told apart from zero by the orientation tests.
ANGLE_TOL = 1e-10


class Stopped(Exception):  # noqa: N818 - a signal, not an error
    """The building of a :class:`VisibilityGraph` was stopped by its stop rule."""


#: Pairs of nodes tested at a time while a graph is built under a stop rule.
PAIR_BATCH = 20_000


def circumscribed_polygons(centres, radii, sides: int) -> list[np.ndarray]:
    """Regular ``sides``-gons whose edges touch the circles ``(centre, radius)`` from outside.

    Each polygon contains its closed disc; its vertices lie at
    ``radius / cos(pi / sides)`` from the centre.
    """
    centres = np.asarray(centres, dtype=float).reshape(-1, 2)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    angles = 2.0 * np.pi * np.arange(sides) / sides
    unit = np.column_stack([np.cos(angles), np.sin(angles)])
    outer = radii / np.cos(np.pi / sides)
    return [c + R * unit for c, R in zip(centres, outer, strict=True) if R > 0]


def frame_polygons(bounds) -> list[np.ndarray]:
    """Four rectangles around the closed ``bounds`` (the blocked outside), one bounds size wide.

    United with obstacles that touch the bounds from inside, they close the
    zero-width gap along the common edge.
    """
    xmin, ymin, xmax, ymax = (float(v) for v in bounds)
    w = max(xmax - xmin, ymax - ymin, 1.0)
    boxes = (
        (xmin - w, ymin - w, xmax + w, ymin),
        (xmin - w, ymax, xmax + w, ymax + w),
        (xmin - w, ymin, xmin, ymax),
        (xmax, ymin, xmax + w, ymax),
    )
    return [np.array([(x0, y0), (x1, y0), (x1, y1), (x0, y1)]) for x0, y0, x1, y1 in boxes]


def blocked_rings(polygons) -> tuple[shapely.Geometry, list[np.ndarray]]:
    """The union of ``polygons`` and its boundary rings, oriented with the free side on the left.

    Each ring is a ``(k, 2)`` array (not closed): the union's exteriors run
    clockwise, its holes (free pockets) counter-clockwise.
    """
    blocked = shapely.unary_union([shapely.Polygon(p) for p in polygons if len(p) >= 3])
    oriented = shapely.orient_polygons(blocked, exterior_cw=True)
    rings = []
    for part in shapely.get_parts(oriented):
        if part.is_empty:
            continue
        for ring in (part.exterior, *part.interiors):
            xy = np.asarray(ring.coords)[:-1]
            if len(xy) >= 3:
                rings.append(xy)
    return blocked, rings


def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


def _boundary(rings):
    """Per boundary vertex: its position, previous and next vertex along its ring."""
    if not rings:
        empty = np.empty((0, 2))
        return empty, empty, empty
    w = np.concatenate(rings)
    prev = np.concatenate([np.roll(r, 1, axis=0) for r in rings])
    nxt = np.concatenate([np.roll(r, -1, axis=0) for r in rings])
    return w, prev, nxt


def _strictly_in_blocked_cone(vx, vy, w, prev, nxt):
    """Whether direction ``v`` (unit, (M, E)) at each vertex points strictly into the blocked side.

    With free space on the left of the ring, the free cone at ``w`` turns
    counter-clockwise from ``next - w`` to ``prev - w``; the blocked cone is the
    rest, from ``prev - w`` to ``next - w``.
    """
    ax, ay = (prev - w).T  # cone start
    bx, by = (nxt - w).T  # cone end
    na, nb = np.hypot(ax, ay), np.hypot(bx, by)
    ax, ay, bx, by = ax / na, ay / na, bx / nb, by / nb
    ab = _cross(ax, ay, bx, by)
    av = _cross(ax, ay, vx, vy)
    vb = _cross(vx, vy, bx, by)
    narrow = (av > ANGLE_TOL) & (vb > ANGLE_TOL)  # cone below 180 degrees
    wide = ~((_cross(bx, by, vx, vy) >= -ANGLE_TOL) & (_cross(vx, vy, ax, ay) >= -ANGLE_TOL))
    straight = av > ANGLE_TOL  # 180 degrees: the half-plane left of prev - w
    dot = ax * bx + ay * by
    return np.where(ab > ANGLE_TOL, narrow, np.where(ab < -ANGLE_TOL, wide, straight & (dot < 0)))


def edge_index(rings):
    """``(w, prev, nxt, tree)`` of ``rings``: their vertices and an R-tree of their edges, for
    :func:`segments_blocked` (built once when the same rings are tested many times)."""
    w, prev, nxt = _boundary(rings)
    edges = shapely.linestrings(np.stack([w, nxt], axis=1)) if len(w) else np.empty(0, object)
    assert isinstance(edges, np.ndarray)  # coordinates (n, 2, 2) give n lines, not one
    return w, prev, nxt, shapely.STRtree(edges)


def segments_blocked(a, b, rings, index=None) -> np.ndarray:
    """``(M,)`` True where segment ``a[i] -> b[i]`` enters the blocked side of ``rings``.

    ``rings`` are oriented with the free side on the left (see :func:`blocked_rings`).
    A segment is blocked when it properly crosses a boundary edge, when at a
    boundary vertex on it (its own ends included) it heads strictly into the
    blocked cone, or when one of its ends lies inside a boundary edge and it
    leaves that end toward the blocked side; one shorter than the tolerance
    never is (its ends are free). Segments lying wholly inside the
    blocked region are not detected here: their ends are never free. Only
    (segment, edge) pairs whose bounding boxes meet are examined. ``index``
    is :func:`edge_index` of ``rings`` when already built.
    """
    a, b = np.asarray(a, float).reshape(-1, 2), np.asarray(b, float).reshape(-1, 2)
    w, prev, nxt, tree = edge_index(rings) if index is None else index
    blocked = np.zeros(len(a), dtype=bool)
    if len(a) == 0 or len(w) == 0:
        return blocked
    scale = max(1.0, float(np.abs(w).max()), float(np.abs(a).max()), float(np.abs(b).max()))
    tol = ANGLE_TOL * scale
    slo, shi = np.minimum(a, b) - tol, np.maximum(a, b) + tol
    # (segment, edge) pairs whose bounding boxes meet, from an R-tree of the edges.
    si, ei = tree.query(shapely.box(slo[:, 0], slo[:, 1], shi[:, 0], shi[:, 1]))
    order = np.lexsort((ei, si))
    si, ei = si[order], ei[order]
    if len(si) == 0:
        return blocked
    A, B, W, P, Q = a[si], b[si], w[ei], prev[ei], nxt[ei]
    dx, dy = (B - A).T
    length = np.hypot(dx, dy)
    ux, uy = dx / length, dy / length
    ex, ey = (Q - W).T
    elen = np.hypot(ex, ey)
    eux, euy = ex / elen, ey / elen
    # Orientation of the edge ends about the segment, and of the segment ends about the edge,
    # as signed distances (so one tolerance serves every scale).
    pax, pay = W[:, 0] - A[:, 0], W[:, 1] - A[:, 1]
    sp = _cross(ux, uy, pax, pay)
    sq = _cross(ux, uy, Q[:, 0] - A[:, 0], Q[:, 1] - A[:, 1])
    sa = _cross(eux, euy, -pax, -pay)
    bpx, bpy = B[:, 0] - W[:, 0], B[:, 1] - W[:, 1]
    sb = _cross(eux, euy, bpx, bpy)
    proper = (((sp > tol) & (sq < -tol)) | ((sp < -tol) & (sq > tol))) & (
        ((sa > tol) & (sb < -tol)) | ((sa < -tol) & (sb > tol))
    )
    hit = proper

    # Contacts: the segment meets the boundary at a point without crossing it (at a vertex
    # of a ring, or with an end inside an edge) and leaves that point in one direction. It
    # enters the blocked region there only if the direction is blocked for every ring piece
    # through that point (several rings may touch at one point: their free cones add up).
    # (segment, x, y, direction: 0 forward / 1 backward, blocked)
    records: list[tuple[Any, ...]] = []
    t = (pax * ux + pay * uy) / length
    tl = tol / length
    on = (np.abs(sp) <= tol) & (t >= -tl) & (t <= 1 + tl)
    if on.any():
        k = np.flatnonzero(on)
        forward = t[k] < 1 - tl[k]
        backward = t[k] > tl[k]
        into_f = _strictly_in_blocked_cone(ux[k], uy[k], W[k], P[k], Q[k])
        into_b = _strictly_in_blocked_cone(-ux[k], -uy[k], W[k], P[k], Q[k])
        records.append((si[k][forward], *W[k][forward].T, 0, into_f[forward]))
        records.append((si[k][backward], *W[k][backward].T, 1, into_b[backward]))
    ta = -(pax * eux + pay * euy) / elen
    tb = (bpx * eux + bpy * euy) / elen
    te = tol / elen
    heading = _cross(eux, euy, ux, uy)  # > 0: the segment heads to the free (left) side
    a_on = (np.abs(sa) <= tol) & (ta > te) & (ta < 1 - te)
    b_on = (np.abs(sb) <= tol) & (tb > te) & (tb < 1 - te)
    records.append((si[a_on], *A[a_on].T, 0, heading[a_on] < -ANGLE_TOL))
    records.append((si[b_on], *B[b_on].T, 1, heading[b_on] > ANGLE_TOL))
    seg = np.concatenate([np.asarray(r[0], dtype=np.intp) for r in records])
    if len(seg):
        qx = np.rint(np.concatenate([r[1] for r in records]) / tol).astype(np.int64)
        qy = np.rint(np.concatenate([r[2] for r in records]) / tol).astype(np.int64)
        way = np.concatenate([np.full(len(r[0]), r[3]) for r in records])
        into = np.concatenate([np.asarray(r[4], dtype=bool) for r in records])
        order = np.lexsort((way, qy, qx, seg))
        seg, qx, qy, way, into = seg[order], qx[order], qy[order], way[order], into[order]
        new = np.r_[
            True,
            (np.diff(seg) != 0) | (np.diff(qx) != 0) | (np.diff(qy) != 0) | (np.diff(way) != 0),
        ]
        starts = np.flatnonzero(new)
        all_into = np.logical_and.reduceat(into, starts)
        hit_contact = np.zeros(len(a), dtype=bool)
        hit_contact[seg[starts][all_into]] = True
    else:
        hit_contact = np.zeros(len(a), dtype=bool)
    # A segment shorter than the tolerance is a point: its ends are free nodes.
    hit &= length > tol
    blocked[si[hit]] = True
    blocked |= hit_contact & (np.hypot(*(b - a).T) > tol)
    return blocked


def _tangent(nodes, is_vertex, prev, nxt, i, j):
    """Whether segment node i -> node j is tangent to the boundary at i (always true for S, T).

    Tangent: the two boundary neighbours of node i lie on the same closed side
    of the segment's line.
    """
    out = np.ones(len(i), dtype=bool)
    at_vertex = is_vertex[i]
    i, j = i[at_vertex], j[at_vertex]
    w = nodes[i]
    v = nodes[j] - w
    v /= np.hypot(v[:, 0], v[:, 1])[:, None]
    p, q = prev[i] - w, nxt[i] - w
    sp = _cross(v[:, 0], v[:, 1], p[:, 0], p[:, 1]) / np.hypot(p[:, 0], p[:, 1])
    sq = _cross(v[:, 0], v[:, 1], q[:, 0], q[:, 1]) / np.hypot(q[:, 0], q[:, 1])
    crossing = ((sp > ANGLE_TOL) & (sq < -ANGLE_TOL)) | ((sp < -ANGLE_TOL) & (sq > ANGLE_TOL))
    out[at_vertex] = ~crossing
    return out


def shortest_path(start, target, bounds, polygons) -> np.ndarray | None:
    """The shortest polyline from ``start`` to ``target`` avoiding the polygons' interiors.

    ``bounds`` is ``(xmin, ymin, xmax, ymax)``; the path stays inside it.
    Polygons may overlap each other. Returns a ``(V, 2)`` array (S and T
    included) or None when S or T is not free or no path exists.
    """
    start = np.asarray(start, float).reshape(2)
    target = np.asarray(target, float).reshape(2)
    blocked, rings = blocked_rings(list(polygons) + frame_polygons(bounds))
    ends = shapely.points(np.vstack([start, target]))
    box = shapely.box(*bounds)
    if not shapely.covers(box, ends).all() or shapely.contains(blocked, ends).any():
        return None
    if np.array_equal(start, target):
        return np.vstack([start, target])
    w, prev, nxt = _boundary(rings)
    # Reflex vertices of the free space (a right turn along a ring with free space on the left)
    # inside the closed bounds; the bounds need no vertices of their own: the box is convex, so
    # a segment between points inside it stays inside, and no shortest path bends at a corner
    # of the box or where an obstacle edge meets it (the free angle there is below 180 degrees).
    turn = _cross(*(w - prev).T, *(nxt - w).T)
    reflex = turn < -ANGLE_TOL * np.hypot(*(w - prev).T) * np.hypot(*(nxt - w).T)
    xmin, ymin, xmax, ymax = bounds
    slack = ANGLE_TOL * max(1.0, abs(xmin), abs(ymin), abs(xmax), abs(ymax))
    reflex &= (w[:, 0] >= xmin - slack) & (w[:, 0] <= xmax + slack)
    reflex &= (w[:, 1] >= ymin - slack) & (w[:, 1] <= ymax + slack)
    nodes = np.vstack([start, target, w[reflex]])
    is_vertex = np.r_[False, False, np.ones(int(reflex.sum()), dtype=bool)]
    nprev = np.vstack([start, target, prev[reflex]])
    nnext = np.vstack([start, target, nxt[reflex]])
    n = len(nodes)
    i, j = np.triu_indices(n, k=1)
    distinct = np.hypot(*(nodes[j] - nodes[i]).T) > 0
    i, j = i[distinct], j[distinct]
    keep = _tangent(nodes, is_vertex, nprev, nnext, i, j)
    keep &= _tangent(nodes, is_vertex, nprev, nnext, j, i)
    i, j = i[keep], j[keep]
    # A quick necessary test first: a segment with a sample point inside the blocked region
    # shrunk by a margin (so that rounding on a boundary edge never counts) is not free.
    core = shapely.buffer(
        blocked, -1e-7 * max(1.0, float(np.abs(w).max(initial=0.0))), join_style="mitre"
    )
    shapely.prepare(core)
    t = np.arange(1, 8) / 8.0
    px = nodes[i, 0][:, None] + t[None] * (nodes[j, 0] - nodes[i, 0])[:, None]
    py = nodes[i, 1][:, None] + t[None] * (nodes[j, 1] - nodes[i, 1])[:, None]
    inside = shapely.contains_xy(core, px.ravel(), py.ravel()).reshape(px.shape).any(axis=1)
    visible = np.zeros(len(i), dtype=bool)
    rest = np.flatnonzero(~inside)
    chunk = 20_000
    for lo in range(0, len(rest), chunk):
        sl = rest[lo : lo + chunk]
        visible[sl] = ~segments_blocked(nodes[i[sl]], nodes[j[sl]], rings)
    return _dijkstra_path(nodes, i[visible], j[visible])


def _reflex(w, prev, nxt, bounds) -> np.ndarray:
    """Which ring vertices are reflex vertices of the free space inside the closed bounds."""
    turn = _cross(*(w - prev).T, *(nxt - w).T)
    reflex = turn < -ANGLE_TOL * np.hypot(*(w - prev).T) * np.hypot(*(nxt - w).T)
    xmin, ymin, xmax, ymax = bounds
    slack = ANGLE_TOL * max(1.0, abs(xmin), abs(ymin), abs(xmax), abs(ymax))
    reflex &= (w[:, 0] >= xmin - slack) & (w[:, 0] <= xmax + slack)
    reflex &= (w[:, 1] >= ymin - slack) & (w[:, 1] <= ymax + slack)
    return reflex


def _core(blocked, scale: float):
    """``blocked`` shrunk by a margin (so that rounding on a boundary edge never counts), for
    the quick necessary test of :func:`_visible`."""
    core = shapely.buffer(blocked, -1e-7 * max(1.0, scale), join_style="mitre")
    shapely.prepare(core)
    return core


def _visible(a, b, core, rings, index) -> np.ndarray:
    """``(M,)`` True where segment ``a[i] -> b[i]`` enters no interior of the blocked region.

    A quick necessary test first: a segment that meets ``core`` (the region
    shrunk by a margin) is not free; the others are tested exactly
    (:func:`segments_blocked`).
    """
    if len(a) == 0:
        return np.zeros(0, dtype=bool)
    inside = shapely.intersects(core, shapely.linestrings(np.stack([a, b], axis=1)))
    visible = np.zeros(len(a), dtype=bool)
    rest = np.flatnonzero(~inside)
    chunk = 20_000
    for lo in range(0, len(rest), chunk):
        sl = rest[lo : lo + chunk]
        visible[sl] = ~segments_blocked(a[sl], b[sl], rings, index)
    return visible


def _tangent_at(w, prev, nxt, other) -> np.ndarray:
    """Whether segment ``w[k] -> other[k]`` is tangent at the boundary vertex ``w[k]`` (its ring
    neighbours ``prev[k]``, ``nxt[k]`` on one closed side of the segment's line)."""
    v = other - w
    v = v / np.hypot(v[:, 0], v[:, 1])[:, None]
    p, q = prev - w, nxt - w
    sp = _cross(v[:, 0], v[:, 1], p[:, 0], p[:, 1]) / np.hypot(p[:, 0], p[:, 1])
    sq = _cross(v[:, 0], v[:, 1], q[:, 0], q[:, 1]) / np.hypot(q[:, 0], q[:, 1])
    return ~(((sp > ANGLE_TOL) & (sq < -ANGLE_TOL)) | ((sp < -ANGLE_TOL) & (sq > ANGLE_TOL)))


def _dijkstra_path(nodes, i, j) -> np.ndarray | None:
    """The shortest path from node 0 to node 1 over the undirected edges ``(i, j)``."""
    n = len(nodes)
    weight = np.hypot(*(nodes[j] - nodes[i]).T)
    graph = coo_matrix((weight, (i, j)), shape=(n, n)).tocsr()
    # scipy-stubs' dijkstra takes no int ``indices``; scipy does (a scalar source).
    dist, pred = dijkstra(  # type: ignore[call-overload]
        graph, directed=False, indices=0, return_predecessors=True
    )
    if not np.isfinite(dist[1]):
        return None
    order = [1]
    while order[-1] != 0:
        order.append(int(pred[order[-1]]))
    return nodes[order[::-1]].copy()


class VisibilityGraph:
    """The reduced visibility graph of one world's obstacles, built once; a shortest path for
    any set of extra polygons (the discs of a cap) by adding only what they change.

    The map's part -- the union of the obstacles with the blocked outside, its
    reflex vertices, S and T, and the visible pairs among them tangent at both
    ends -- is built in the constructor (and an R-tree of its edges). For a
    set of extra polygons (:meth:`shortest_path`), the nodes are the map's
    nodes outside the extras' union and the reflex vertices of that union
    outside the map's blocked region (the free space of the union of both has
    no other reflex vertex: where a boundary of one crosses the other's, the
    blocked angle is above 180 degrees); the edges are the map's edges that no
    extra polygon blocks (only those whose segment meets the extras' union are
    tested) and the pairs with an extra node that are tangent at both ends and
    blocked neither by the map nor by the extras. Each test is that of
    :func:`shortest_path` (``segments_blocked`` on the one region or the
    other), so the path is the same as from :func:`shortest_path` on the
    obstacles and the extras together, except where an extra polygon and an
    obstacle touch along an edge or at a point, which the two regions' tests
    see apart (a segment may then pass between them): every path found is
    checked exactly by the caller.

    ``stop`` (a predicate, True once the time is spent) makes the building
    of the map's part stoppable: its node pairs are then tested in batches
    of :data:`PAIR_BATCH`, ``stop()`` asked before each, and :class:`Stopped`
    is raised once it says so. Every test is per pair, so a graph built to
    the end is the one built without ``stop``.
    """

    def __init__(self, start, target, bounds, polygons, stop: Callable[[], bool] | None = None):
        self.start = np.asarray(start, float).reshape(2)
        self.target = np.asarray(target, float).reshape(2)
        xmin, ymin, xmax, ymax = (float(v) for v in bounds)
        self.bounds = (xmin, ymin, xmax, ymax)
        blocked, rings = blocked_rings(list(polygons) + frame_polygons(self.bounds))
        self.blocked = blocked
        shapely.prepare(self.blocked)
        self.rings = rings
        self.index = edge_index(rings)
        w, prev, nxt = self.index[:3]
        ends = shapely.points(np.vstack([self.start, self.target]))
        box = shapely.box(*self.bounds)
        self.ends_free = bool(
            shapely.covers(box, ends).all() and not shapely.contains(blocked, ends).any()
        )
        reflex = _reflex(w, prev, nxt, self.bounds)
        self.nodes = np.vstack([self.start, self.target, w[reflex]])
        self.prev = np.vstack([self.start, self.target, prev[reflex]])
        self.next = np.vstack([self.start, self.target, nxt[reflex]])
        self.is_vertex = np.r_[False, False, np.ones(int(reflex.sum()), dtype=bool)]
        self.scale = max(1.0, float(np.abs(w).max(initial=0.0)))
        self.core = _core(blocked, self.scale)
        n = len(self.nodes)
        i, j = np.triu_indices(n, k=1)
        if stop is None:
            self.edges = self._visible_pairs(i, j)
        else:
            parts = []
            for lo in range(0, len(i), PAIR_BATCH):
                if stop():
                    raise Stopped
                parts.append(self._visible_pairs(i[lo : lo + PAIR_BATCH], j[lo : lo + PAIR_BATCH]))
            self.edges = (
                np.concatenate([p[0] for p in parts] or [i[:0]]),
                np.concatenate([p[1] for p in parts] or [j[:0]]),
            )
        lines = shapely.linestrings(
            np.stack([self.nodes[self.edges[0]], self.nodes[self.edges[1]]], 1)
        )
        self.edge_tree = shapely.STRtree(np.asarray(lines).reshape(-1))

    def _visible_pairs(self, i, j) -> tuple[np.ndarray, np.ndarray]:
        """The node pairs ``(i, j)`` that are edges of the map's graph: distinct, tangent at
        both ends and visible."""
        distinct = np.hypot(*(self.nodes[j] - self.nodes[i]).T) > 0
        i, j = i[distinct], j[distinct]
        keep = _tangent(self.nodes, self.is_vertex, self.prev, self.next, i, j)
        keep &= _tangent(self.nodes, self.is_vertex, self.prev, self.next, j, i)
        i, j = i[keep], j[keep]
        visible = _visible(self.nodes[i], self.nodes[j], self.core, self.rings, self.index)
        return i[visible], j[visible]

    def shortest_path(self, extras=(), stop: Callable[[], bool] | None = None) -> np.ndarray | None:
        """The shortest polyline from S to T avoiding the obstacles and the ``extras`` polygons'
        interiors, or None (S or T not free, or no path).

        With ``stop``, the pairs with an extra node are tested against the map in
        batches of :data:`PAIR_BATCH`, ``stop()`` asked before each (and before the map's
        edges near the extras are tested); :class:`Stopped` is raised once it says so.
        The path of a search not stopped is the one without ``stop``."""
        if not self.ends_free:
            return None
        if np.array_equal(self.start, self.target):
            return np.vstack([self.start, self.target])
        extras = [np.asarray(p, float) for p in extras if len(p) >= 3]
        if not extras:
            return _dijkstra_path(self.nodes, *self.edges)
        ext_blocked, ext_rings = blocked_rings(extras)
        shapely.prepare(ext_blocked)
        if shapely.contains_xy(ext_blocked, *np.vstack([self.start, self.target]).T).any():
            return None
        ext_index = edge_index(ext_rings)
        ew, eprev, enxt = ext_index[:3]
        ext_core = _core(ext_blocked, self.scale)
        # The map's nodes and edges that stay.
        alive = ~shapely.contains_xy(ext_blocked, *self.nodes.T)
        alive[:2] = True
        i, j = self.edges
        ok = alive[i] & alive[j]
        near = self.edge_tree.query(ext_blocked, predicate="intersects")
        near = near[ok[near]]
        if stop is not None and stop():
            raise Stopped
        ok[near] = _visible(
            self.nodes[i[near]], self.nodes[j[near]], ext_core, ext_rings, ext_index
        )
        i, j = i[ok], j[ok]
        # The extras' reflex vertices outside the map's blocked region.
        reflex = _reflex(ew, eprev, enxt, self.bounds)
        reflex &= ~shapely.contains_xy(self.blocked, *ew.T)
        xw, xp, xn = ew[reflex], eprev[reflex], enxt[reflex]
        n, m = len(self.nodes), len(xw)
        if m:
            base = np.flatnonzero(alive)
            # Extra node a -> map node b, and extra node a -> extra node b (a < b).
            ea, eb = np.repeat(np.arange(m), len(base)), np.tile(base, m)
            pa, pb = np.triu_indices(m, k=1)
            a_idx = np.concatenate([ea, pa])
            b_all = np.concatenate([eb, n + pb])
            nodes = np.vstack([self.nodes, xw])
            prev = np.vstack([self.prev, xp])
            nxt = np.vstack([self.next, xn])
            is_vertex = np.r_[self.is_vertex, np.ones(m, dtype=bool)]
            a_all = n + a_idx
            distinct = np.hypot(*(nodes[b_all] - nodes[a_all]).T) > 0
            a_all, b_all = a_all[distinct], b_all[distinct]
            keep = _tangent(nodes, is_vertex, prev, nxt, a_all, b_all)
            keep &= _tangent(nodes, is_vertex, prev, nxt, b_all, a_all)
            a_all, b_all = a_all[keep], b_all[keep]
            A, B = nodes[a_all], nodes[b_all]
            vis = _visible(A, B, ext_core, ext_rings, ext_index)
            sel = np.flatnonzero(vis)
            if stop is None:
                vis[sel] = _visible(A[sel], B[sel], self.core, self.rings, self.index)
            else:
                for lo in range(0, len(sel), PAIR_BATCH):
                    if stop():
                        raise Stopped
                    part = sel[lo : lo + PAIR_BATCH]
                    vis[part] = _visible(A[part], B[part], self.core, self.rings, self.index)
            i = np.concatenate([i, a_all[vis]])
            j = np.concatenate([j, b_all[vis]])
        else:
            nodes = self.nodes
        return _dijkstra_path(nodes, i, j)
