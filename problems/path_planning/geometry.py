"""Plane geometry of the path problem: the S-T frame, the occupancy grid, exact checks.

Everything here works on numpy arrays and shapely 2 geometry arrays; nothing
loops over paths in Python.
"""

from __future__ import annotations

import numpy as np
import shapely

__all__ = [
    "AREA_TOLERANCE",
    "Frame",
    "polygon_defects",
    "occupancy_grid",
    "polylines_entering",
]

# A cell is occupied when its overlap with an obstacle exceeds this fraction of
# the cell's area. Exactly touching cells give overlaps of a few ulps once
# coordinates have been rotated; this keeps them free without hiding any overlap
# a path could actually pass through.
AREA_TOLERANCE = 1e-9


class Frame:
    """The S-T frame: origin at S, x axis toward T, y axis counter-clockwise from it."""

    def __init__(self, start, target):
        self.origin = np.asarray(start, dtype=float).reshape(2)
        delta = np.asarray(target, dtype=float).reshape(2) - self.origin
        self.length = float(np.hypot(delta[0], delta[1]))
        if not self.length > 0.0:
            raise ValueError("the S-T frame needs S != T")
        self.u = delta / self.length
        self.v = np.array([-self.u[1], self.u[0]])
        # Rows of the matrix are the frame axes, so local = (world - S) @ R.T.
        self.rotation = np.vstack([self.u, self.v])

    def to_local(self, points) -> np.ndarray:
        """World points ``(..., 2)`` in S-T coordinates."""
        return (np.asarray(points, dtype=float) - self.origin) @ self.rotation.T

    def to_world(self, points) -> np.ndarray:
        """S-T points ``(..., 2)`` in world coordinates."""
        return np.asarray(points, dtype=float) @ self.rotation + self.origin


def polygon_defects(vertices: np.ndarray) -> list[str]:
    """Why the vertex list ``(k, 2)`` (finite numbers) is not a simple polygon of positive area."""
    if len(vertices) < 3:
        return [f"polygon has {len(vertices)} vertices; at least 3 are needed"]
    if shapely.MultiPoint(vertices).convex_hull.area <= 0.0:
        return ["polygon has zero area (its vertices are collinear)"]
    if not shapely.LinearRing(vertices).is_simple:
        return ["polygon self-intersects"]
    if shapely.Polygon(vertices).area <= 0.0:
        return ["polygon has zero area"]
    return []


def occupancy_grid(polygons, x_edges, y_edges, tolerance: float = AREA_TOLERANCE):
    """Which cells overlap an obstacle with positive area.

    ``polygons`` is a sequence of shapely polygons in the grid's frame; the
    cells are the rectangles between consecutive ``x_edges`` (columns) and
    ``y_edges`` (rows). Returns ``(occupied, owner)``, both of shape
    ``(columns, rows)``: a boolean grid, and for each occupied cell the index
    of the first obstacle occupying it (-1 when free).
    """
    x_edges = np.asarray(x_edges, dtype=float)
    y_edges = np.asarray(y_edges, dtype=float)
    n_cols, n_rows = len(x_edges) - 1, len(y_edges) - 1
    x0, y0 = np.meshgrid(x_edges[:-1], y_edges[:-1], indexing="ij")
    x1, y1 = np.meshgrid(x_edges[1:], y_edges[1:], indexing="ij")
    cells = shapely.box(x0.ravel(), y0.ravel(), x1.ravel(), y1.ravel())
    cell_area = (x1 - x0).ravel() * (y1 - y0).ravel()
    owner: np.ndarray = np.full(n_cols * n_rows, -1, dtype=np.intp)
    polygons = np.asarray(list(polygons), dtype=object)
    if len(polygons):
        # Only pairs whose bounding boxes meet need an intersection.
        poly_idx, cell_idx = shapely.STRtree(cells).query(polygons, predicate="intersects")
        overlap = shapely.area(shapely.intersection(cells[cell_idx], polygons[poly_idx]))
        hit = overlap > tolerance * cell_area[cell_idx]
        # Walk obstacles from last to first so the first occupying one wins.
        order = np.argsort(-poly_idx[hit], kind="stable")
        owner[cell_idx[hit][order]] = poly_idx[hit][order]
    owner = owner.reshape(n_cols, n_rows)
    return owner >= 0, owner


def polylines_entering(polylines, polygons) -> np.ndarray:
    """Which polylines ``(N, P, 2)`` meet the interior of some polygon, by exact geometry.

    Touching a polygon's boundary (an edge or a vertex) is not entering.
    """
    polylines = np.asarray(polylines, dtype=float)
    entering = np.zeros(len(polylines), dtype=bool)
    polygons = np.asarray(list(polygons), dtype=object)
    if len(polylines) == 0 or len(polygons) == 0:
        return entering
    lines = shapely.linestrings(polylines)
    line_idx, poly_idx = shapely.STRtree(polygons).query(lines, predicate="intersects")
    # DE-9IM: the line's interior meets the polygon's interior.
    inside = shapely.relate_pattern(lines[line_idx], polygons[poly_idx], "T********")
    entering[line_idx[inside]] = True
    return entering
