"""The detour-graded violation of the waypoint encoding (``violation = "detour"``).

The waypoint problem's own constraint, G = the length of the path inside
obstacles, is flat along a wall: a segment through a one-cell wall costs
about one cell wherever it crosses it, so an optimiser whose path cuts a
wall next to a door gains nothing by sliding toward the door, and a path
through a maze's walls is never worse for being far from the maze's way.
``violation = "detour"`` keeps the feasible set, the objectives and
``exact_check`` as they are and grades the infeasible paths by how far each
blocked segment is from a free way round::

    G = sum over the segments a -> b with blocked length l > 0 of
        l + max(0, D(a, b) - |ab|)

where D(a, b) is a lower bound of the free-space distance between the two
ends, from landmarks (the "ALT" bound of A* search): with d_L the distance
from landmark L on the grid of free cells, D(a, b) = max over L of
|d_L(a) - d_L(b)|, which never exceeds the grid distance from a to b (the
triangle inequality). So G is 0 exactly when the path is feasible (each
blocked segment adds at least its blocked length), G is at least the
length-inside-obstacles G, and a segment cut through a wall between two
places far apart along the free space costs about that far. The bound is
a lower bound and the grid is the map's: G is a guide for the search, not
a distance.

The grid is the one the warm start searches (``seeding.search_of``): the
map's raster at its own resolution, or for a polygon world a grid of
``seeding.POLYGON_CELLS`` cells along the longer side with every cell that
touches an obstacle blocked; 8-connected, a diagonal step only where both
cells beside it are free, steps weighing their length in world units. The
landmarks are the target's cell, the start's cell and :data:`LANDMARKS`
more free cells, each the one farthest (by grid distance) from those
chosen before (the first of several at the same distance, in the raster's
row-major order), all in the target's connected part of the free cells. A
point is read at its cell; a point in a blocked cell, outside the grid or
in a free part the target cannot be reached from takes the values of the
nearest cell (Euclidean, between cell centres) that the target's part
holds. Built once per problem (one Dijkstra per landmark: about 2 s on a
256 x 256 map), kept as float32 (18 values per cell).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage
from scipy.sparse.csgraph import dijkstra

from .seeding import grid_graph, search_of

__all__ = ["LANDMARKS", "DetourField"]

#: Landmarks chosen farthest-first, besides the target and the start.
LANDMARKS = 16


def _from(graph, node: int) -> np.ndarray:
    """Grid distances from one node to every node."""
    return np.asarray(dijkstra(graph, directed=True, indices=[node]))[0]


class DetourField:
    """The landmark distances of a waypoint problem's world, and the graded violation."""

    def __init__(self, problem, landmarks: int = LANDMARKS):
        search = search_of(problem)
        grid = search.grid
        self.origin = (float(grid.origin[0]), float(grid.origin[1]))
        self.cell = (float(grid.cell[0]), float(grid.cell[1]))
        self.shape = grid.shape
        rows, cols = grid.shape
        graph = grid_graph(~grid.blocked, grid.cell)

        def node(point) -> int:
            cell = grid.cell_of(point)
            if cell is None:  # S and T lie in the bounds, hence in the grid
                raise ValueError(f"{problem.name!r}: an end point lies outside the search grid")
            return cell[0] * cols + cell[1]

        target, start = node(search.target), node(search.start)
        fields = [_from(graph, target)]
        joined = np.isfinite(fields[0])
        if joined[start] and start != target:
            fields.append(_from(graph, start))
        closest = np.min(fields, axis=0)
        for _ in range(landmarks):
            far = np.where(joined, closest, -1.0)
            pick = int(np.argmax(far))
            if far[pick] <= 0.0:
                break  # every joined cell is a landmark already
            fields.append(_from(graph, pick))
            closest = np.minimum(closest, fields[-1])
        # Every cell reads the nearest cell of the target's part (itself, if in it).
        _, (near_r, near_c) = ndimage.distance_transform_edt(
            ~joined.reshape(rows, cols), return_indices=True
        )
        nearest = (near_r * cols + near_c).ravel()
        #: The search grid and its graph of free cells (flat cell index = row * cols + col).
        self.grid, self.graph = grid, graph
        #: Per flat cell, the cell of the target's part it reads.
        self.nearest = nearest
        #: Grid distance from the target's cell to every cell (inf outside its part).
        self.to_target = fields[0]
        self.landmarks = len(fields)
        self.distances = np.asarray(fields)[:, nearest].astype(np.float32)

    def cells(self, points) -> np.ndarray:
        """The flat cell index of every point ``(..., 2)`` (clipped into the grid)."""
        rows, cols = self.shape
        c = np.floor((points[..., 0] - self.origin[0]) / self.cell[0])
        r = np.floor((points[..., 1] - self.origin[1]) / self.cell[1])
        c = np.clip(c, 0, cols - 1).astype(np.intp)
        r = np.clip(r, 0, rows - 1).astype(np.intp)
        return r * cols + c

    def lower_bound(self, a, b) -> np.ndarray:
        """The landmark bound of the grid distance between flat cells ``a`` and ``b``."""
        a, b = np.asarray(a, np.intp), np.asarray(b, np.intp)
        bound = np.zeros(np.broadcast(a, b).shape, dtype=np.float32)
        for row in self.distances:
            np.maximum(bound, np.abs(row[a] - row[b]), out=bound)
        return bound.astype(float)

    def violation(self, points, blocked) -> np.ndarray:
        """``(N,)`` the graded G of polylines ``(N, V, 2)`` whose segments have blocked
        lengths ``blocked`` ``(N, V - 1)`` (see the module note)."""
        points = np.asarray(points, dtype=float)
        out = np.zeros(points.shape[0])
        hit = np.flatnonzero((blocked > 0).any(axis=1))
        if hit.size == 0:
            return out
        pts, cut = points[hit], blocked[hit]
        node = self.cells(pts)
        gap = self.lower_bound(node[:, :-1], node[:, 1:]) - np.hypot(
            *np.diff(pts, axis=1).transpose(2, 0, 1)
        )
        out[hit] = np.where(cut > 0, cut + np.maximum(gap, 0.0), 0.0).sum(axis=1)
        return out
