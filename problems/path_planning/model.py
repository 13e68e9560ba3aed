"""The path-planning problem of MODEL.md, vectorised over a batch of paths.

A decision vector is ``y = (y_1, ..., y_m)``, the ordinates where the path
crosses the inner vertical lines of the S-T frame. Evaluating a batch
``(N, m)`` gives ``F = (length D, danger DF)``, ``G = cr`` (the blocked
degree of the grid cells the path passes through; feasible iff 0) and the
extra ``collisions``, a boolean ``(N, m)`` mask of the waypoints that end a
segment through an occupied cell.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import NamedTuple

import numpy as np
import shapely

from pathbench.errors import ValidationError
from pathbench.problem import Evaluation, Problem

from . import kernels as _kernels
from .geometry import AREA_TOLERANCE, Frame, polylines_entering
from .gridcache import cached_occupancy_grid
from .scenario import Scenario

__all__ = ["DangerSources", "PathPlanningProblem"]

_BLOCK_ROWS = 4096


class DangerSources(NamedTuple):
    """Danger sources as arrays: world positions ``(K, 2)`` and radii ``(K,)``."""

    positions: np.ndarray
    d_min: np.ndarray
    d_max: np.ndarray


class PathPlanningProblem(Problem):
    """Minimise path length and danger degree subject to crossing no occupied grid cell."""

    n_obj = 2
    n_constr = 1
    objective_labels = ("path length (map units)", "danger degree")

    def __init__(self, scenario: Scenario):
        self.scenario = scenario
        self.name = scenario.name
        self.description = scenario.description
        self.parameters = MappingProxyType(scenario.as_parameters())

        self.start = np.array(scenario.start, dtype=float)
        self.target = np.array(scenario.target, dtype=float)
        self.frame = Frame(self.start, self.target)
        self.length = self.frame.length

        self.m = scenario.lines
        self.n_rows = scenario.rows
        self.y_bounds = tuple(scenario.y_bounds)
        self.beta = float(scenario.beta)
        self.n_var = self.m
        self.xl = np.full(self.m, self.y_bounds[0])
        self.xu = np.full(self.m, self.y_bounds[1])

        self.obstacles_world = tuple(np.array(v, dtype=float) for v in scenario.obstacles)
        self.obstacles_st = tuple(self.frame.to_local(v) for v in self.obstacles_world)
        self.obstacle_polygons = np.empty(len(self.obstacles_world), dtype=object)
        self.obstacle_polygons[:] = [shapely.Polygon(v) for v in self.obstacles_world]
        self.n_obstacles = len(self.obstacles_world)
        self.default_generations = 50 * max(self.n_obstacles, 1)

        positions = np.array([s.at for s in scenario.sources], dtype=float).reshape(-1, 2)
        self.sources = DangerSources(
            positions,
            np.array([s.d_min for s in scenario.sources], dtype=float),
            np.array([s.d_max for s in scenario.sources], dtype=float),
        )
        self.sources_st = self.frame.to_local(positions).reshape(-1, 2)

        # Grid in the S-T frame: columns between the lines x_i, rows across the band.
        self.x_lines = np.linspace(0.0, self.length, self.m + 2)
        self.y_edges = np.linspace(self.y_bounds[0], self.y_bounds[1], self.n_rows + 1)
        # Cached per process (gridcache.py): a study builds the same problem for every job.
        self.occupancy, self.occupancy_owner = cached_occupancy_grid(
            self.obstacles_st, self.x_lines, self.y_edges, AREA_TOLERANCE
        )
        # prefix[c, k] = number of occupied cells among rows 0 .. k-1 of column c.
        prefix = np.zeros((self.m + 1, self.n_rows + 1), dtype=np.int64)
        np.cumsum(self.occupancy, axis=1, out=prefix[:, 1:])
        self._prefix_flat = prefix.ravel()
        self._column_offset = np.arange(self.m + 1) * (self.n_rows + 1)
        self._check_endpoints()
        _kernels.warm_up()  # load or compile the kernels now, outside any run's timer

    # -- construction checks ------------------------------------------------
    def _check_endpoints(self) -> None:
        r0 = int(self.rows_of(np.zeros(1))[0])
        reasons = []
        for key, column in (("start", 0), ("target", self.m)):
            owner = self.occupancy_owner[column, r0]
            if owner >= 0:
                reasons.append(
                    f"{self.scenario.origin}: {self.scenario.field_label(key)}: lies in an "
                    f"occupied grid cell (column {column}, row {r0}) overlapping obstacles[{owner}]"
                )
        if reasons:
            raise ValidationError(reasons)

    # -- frame --------------------------------------------------------------
    def waypoints_st(self, X) -> np.ndarray:
        """The polylines ``(N, m + 2, 2)`` of a batch in the S-T frame, S and T included."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        n = X.shape[0]
        pts = np.empty((n, self.m + 2, 2))
        pts[:, :, 0] = self.x_lines
        pts[:, 0, 1] = 0.0
        pts[:, -1, 1] = 0.0
        pts[:, 1:-1, 1] = X
        return pts

    def to_world(self, X) -> np.ndarray:
        """The polylines ``(N, m + 2, 2)`` of a batch in world coordinates, S and T included."""
        return self.frame.to_world(self.waypoints_st(X))

    def rows_of(self, y) -> np.ndarray:
        """The grid row of each ordinate, clamped to the grid.

        The row is ``floor((y - y_low) / (y_up - y_low) * (n + 1))``.
        """
        low, up = self.y_bounds
        rows = np.floor((np.asarray(y, dtype=float) - low) / (up - low) * self.n_rows)
        return np.clip(rows, 0, self.n_rows - 1).astype(np.intp)

    # -- evaluation ---------------------------------------------------------
    def _evaluate(self, X: np.ndarray) -> Evaluation:
        # The compiled twin of the code below (kernels.py; PATHBENCH_KERNELS=numpy forces this).
        if _kernels.backend() == "numba":
            F, G, collisions = _kernels.evaluate_lines(self, X)
            return Evaluation(F, G, {"collisions": collisions})
        n = X.shape[0]
        F = np.empty((n, 2))
        G = np.empty((n, 1))
        collisions = np.empty((n, self.m), dtype=bool)
        # Blocks of rows keep the (rows, sources, segments) temporaries in cache;
        # each block is evaluated as a whole.
        for lo in range(0, n, _BLOCK_ROWS):
            hi = min(lo + _BLOCK_ROWS, n)
            Y = np.zeros((hi - lo, self.m + 2))
            Y[:, 1:-1] = X[lo:hi]
            dy = np.diff(Y, axis=1)  # (rows, m + 1)
            F[lo:hi, 0] = np.hypot(self.length / (self.m + 1), dy).sum(axis=1)
            F[lo:hi, 1] = self._danger(Y, dy)
            G[lo:hi, 0], colliding = self._blocked(Y)
            # Waypoint k (1..m) ends segments k - 1 and k.
            np.logical_or(colliding[:, :-1], colliding[:, 1:], out=collisions[lo:hi])
        return Evaluation(F, G, {"collisions": collisions})

    def _danger(self, Y: np.ndarray, dy: np.ndarray) -> np.ndarray:
        n = Y.shape[0]
        if len(self.sources_st) == 0:
            return np.zeros(n)
        d = np.sqrt(self._squared_source_distances(Y, dy))  # (N, K)
        return self._source_danger(d).max(axis=1)

    def _source_danger(self, d: np.ndarray) -> np.ndarray:
        """``F_j`` of distances ``d`` whose last axis runs over the K sources."""
        d_min, d_max = self.sources.d_min, self.sources.d_max
        graded = np.exp(-self.beta * (d - d_min) / (d_max - d_min))
        return np.where(d <= d_min, 1.0, np.where(d >= d_max, 0.0, graded))

    def _squared_source_distances(self, Y: np.ndarray, dy: np.ndarray) -> np.ndarray:
        """Squared distance from each source to each path ``(N, K)``, over all segments.

        Segment i runs from ``(x_i, y_i)`` to ``(x_{i+1}, y_{i+1})`` and every
        segment has the same width ``dx``, so the x parts are batch constants.
        """
        dx = self.length / (self.m + 1)
        dy = dy[:, None, :]  # (N, 1, S)
        apx = (self.sources_st[:, 0:1] - self.x_lines[None, :-1])[None]  # (1, K, S)
        apy = self.sources_st[None, :, 1:2] - Y[:, None, :-1]  # (N, K, S)
        return _point_segment_squared(apx, apy, dx, dy).min(axis=2)

    def _blocked(self, Y: np.ndarray):
        rows = self.rows_of(Y)
        lo = np.minimum(rows[:, :-1], rows[:, 1:])
        hi = np.maximum(rows[:, :-1], rows[:, 1:])
        occupied = self._occupied_cells(self._column_offset, lo, hi)
        passed = hi - lo + 1
        cr = occupied.sum(axis=1) / passed.sum(axis=1)
        return cr, occupied > 0

    def _occupied_cells(self, column_offset, lo, hi) -> np.ndarray:
        """Occupied cells in rows ``lo .. hi`` (inclusive) of the columns at ``column_offset``."""
        return self._prefix_flat[column_offset + hi + 1] - self._prefix_flat[column_offset + lo]

    def segment_quantities(self, column: int, y_from, y_to):
        """Length, danger and occupied-cell count of segments in one column (arrays broadcast).

        A segment of ``column`` ``i`` runs from ``(x_i, y_from)`` to
        ``(x_{i+1}, y_to)``. The path's length is the sum of its segments'
        lengths, its danger the largest of their dangers (``F_j`` decreases
        with distance), and it is feasible iff no segment has an occupied
        cell: the same arithmetic as :meth:`_evaluate`, segment by segment.
        """
        if not 0 <= column <= self.m:
            raise ValueError(f"column must be in 0 .. {self.m}, got {column}")
        y_from, y_to = np.broadcast_arrays(np.asarray(y_from, float), np.asarray(y_to, float))
        dx = self.length / (self.m + 1)
        dy = y_to - y_from
        length = np.hypot(dx, dy)
        if len(self.sources_st) == 0:
            danger = np.zeros(dy.shape)
        else:
            apx = self.sources_st[:, 0] - self.x_lines[column]  # (K,)
            apy = self.sources_st[:, 1] - y_from[..., None]  # (..., K)
            squared = _point_segment_squared(apx, apy, dx, dy[..., None])
            danger = self._source_danger(np.sqrt(squared)).max(axis=-1)
        rows_from, rows_to = self.rows_of(y_from), self.rows_of(y_to)
        lo, hi = np.minimum(rows_from, rows_to), np.maximum(rows_from, rows_to)
        occupied = self._occupied_cells(column * (self.n_rows + 1), lo, hi)
        return length, danger, occupied

    # -- exact geometry and drawing ------------------------------------------
    def exact_check(self, X) -> np.ndarray:
        """True for each path whose polyline enters no obstacle's interior.

        Exact geometry, in the world frame.
        """
        return ~polylines_entering(self.to_world(X), self.obstacle_polygons)

    def draw(self, ax, X=None, *, grid: bool = False, path_kwargs=None):
        """Draw the scenario (and paths ``X``, if given) on a matplotlib Axes; returns ``ax``."""
        from .drawing import draw_problem

        return draw_problem(self, ax, X, grid=grid, path_kwargs=path_kwargs)


def _point_segment_squared(px, py, dx, dy):
    """Squared distance from points to segments, given the point minus the segment start (px, py)
    and the segment vector (dx, dy), all broadcast; dx > 0 so no segment is degenerate."""
    t = (px * dx + py * dy) / (dx * dx + dy * dy)
    np.clip(t, 0.0, 1.0, out=t)
    gx = px - t * dx
    gy = py - t * dy
    return gx * gx + gy * gy
