"""The path-planning problem of docs/model.md, vectorised over a batch of paths.

A decision vector is ``y = (y_1, ..., y_m)``, the ordinates where the path
crosses the inner vertical lines of the S-T frame. Evaluating a batch
``(N, m)`` gives ``F = (length D, danger DF)``, ``G = cr`` (the blocked
degree of the grid cells the path passes through; feasible iff 0) and the
extra ``collisions``, a boolean ``(N, m)`` mask of the waypoints that end a
segment through an occupied cell.
"""

from __future__ import annotations

import numpy as np
import shapely

from pathbench.errors import ValidationError
from pathbench.problem import Evaluation

from . import kernels as _kernels
from .base import PathProblem, default_generations_for, endpoint_reasons, world_of
from .geometry import AREA_TOLERANCE, Frame, occupancy_grid
from .gridcache import cached_occupancy_grid
from .scenario import Scenario
from .world import DangerSources, World, polyline_length_danger, source_danger

__all__ = [
    "DangerSources",
    "PathPlanningProblem",
    "PathProblem",
    "default_generations_for",
    "endpoint_reasons",
    "polyline_length_danger",
    "world_of",
]

_BLOCK_ROWS = 4096


class PathPlanningProblem(PathProblem):
    """Minimise path length and danger degree subject to crossing no occupied grid cell."""

    encoding = "lines"

    def __init__(self, scenario: Scenario):
        super().__init__(scenario)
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
        # Assumed: the default run length grows linearly with the number of decision
        # variables, 300 generations at the paper's m = 9 (the paper's Tmax = 50 x obstacles
        # gives the same 300 on the paper's six-obstacle scenarios, but depends on how a
        # map's obstacles are cut). See default_generations_for.
        self.default_generations = default_generations_for(self.n_var)

        positions = np.array([s.at for s in scenario.sources], dtype=float).reshape(-1, 2)
        self.sources = DangerSources(
            positions,
            np.array([s.d_min for s in scenario.sources], dtype=float),
            np.array([s.d_max for s in scenario.sources], dtype=float),
        )
        self.sources_st = self.frame.to_local(positions).reshape(-1, 2)
        self.world = world_of(scenario, self._band_bounds())

        # Grid in the S-T frame: columns between the lines x_i, rows across the band.
        self.x_lines = np.linspace(0.0, self.length, self.m + 2)
        self.y_edges = np.linspace(self.y_bounds[0], self.y_bounds[1], self.n_rows + 1)
        # A map's blocked cells, and the outside of explicit bounds, occupy cells too.
        self._extra_obstacles = _extra_obstacles(scenario, self.world)
        if not self._extra_obstacles:
            # Cached per process (gridcache.py): a study builds the same problem for every job.
            self.occupancy, self.occupancy_owner = cached_occupancy_grid(
                self.obstacles_st, self.x_lines, self.y_edges, AREA_TOLERANCE
            )
        else:
            local_polygons = [shapely.Polygon(v) for v in self.obstacles_st]
            local_polygons += [
                shapely.transform(g, self.frame.to_local) for g in self._extra_obstacles
            ]
            self.occupancy, self.occupancy_owner = occupancy_grid(
                local_polygons, self.x_lines, self.y_edges, AREA_TOLERANCE
            )
        # prefix[c, k] = number of occupied cells among rows 0 .. k-1 of column c.
        prefix = np.zeros((self.m + 1, self.n_rows + 1), dtype=np.int64)
        np.cumsum(self.occupancy, axis=1, out=prefix[:, 1:])
        self._prefix_flat = prefix.ravel()
        self._column_offset = np.arange(self.m + 1) * (self.n_rows + 1)
        self._check_endpoints()

    def warm_up(self) -> None:
        """Load (or compile) the kernels of this encoding's evaluation if this process has not
        yet: :meth:`pathbench.Algorithm.run` calls it before a run's clocks start (building
        the problem does not, so listing or validating problems needs no numba). The world's
        kernels too: algorithms that test segments against the world (``world.segments_free``:
        the OMPL planners' motion checks, danger-sweep's fits) call them on a lines problem,
        and their first call would otherwise compile or load them inside the run (about
        1.4 s of a planner's first 0.25 s run in a fresh process)."""
        _kernels.warm_up("lines", "world")

    # -- construction checks ------------------------------------------------
    def _check_endpoints(self) -> None:
        r0 = int(self.rows_of(np.zeros(1))[0])
        reasons = []
        names = [f"obstacles[{k}]" for k in range(self.n_obstacles)] + [
            label for label, _ in self._extra_obstacles_labels()
        ]
        for key, column in (("start", 0), ("target", self.m)):
            owner = self.occupancy_owner[column, r0]
            if owner >= 0:
                reasons.append(
                    f"{self.scenario.origin}: {self.scenario.field_label(key)}: lies in an "
                    f"occupied grid cell (column {column}, row {r0}) overlapping {names[owner]}"
                )
        if reasons and self.scenario.raster is not None:
            reasons.append(
                f"{self.scenario.origin}: the paper's grid ({self.m + 1} columns x "
                f"{self.n_rows} rows across the S-T band) is coarse on a map: "
                'encoding="waypoints" has no grid'
            )
        reasons += endpoint_reasons(self.scenario, self.world)
        if reasons:
            raise ValidationError(reasons)

    def _band_bounds(self) -> tuple[float, float, float, float]:
        """The world rectangle around the grid's band (the band itself for an axis-aligned S-T)."""
        low, up = self.y_bounds
        corners = self.frame.to_world(
            np.array([[0.0, low], [0.0, up], [self.length, low], [self.length, up]])
        )
        xmin, ymin = corners.min(axis=0)
        xmax, ymax = corners.max(axis=0)
        return (float(xmin), float(ymin), float(xmax), float(ymax))

    def _extra_obstacles_labels(self):
        labels = []
        if self.scenario.raster is not None:
            labels.append((f"the blocked cells of {self.scenario.map or 'the map'}", None))
        if len(self._extra_obstacles) > len(labels):
            labels.append(("the outside of the bounds", None))
        return labels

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
            # One pass per path: the world's length and danger of its polyline (as the
            # world's evaluator computes them below), the grid constraint, the collisions.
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
            F[lo:hi, 0], F[lo:hi, 1] = self.world.objectives(self.to_world(X[lo:hi]))
            G[lo:hi, 0], colliding = self._blocked(Y)
            # Waypoint k (1..m) ends segments k - 1 and k.
            np.logical_or(colliding[:, :-1], colliding[:, 1:], out=collisions[lo:hi])
        return Evaluation(F, G, {"collisions": collisions})

    def _source_danger(self, d: np.ndarray) -> np.ndarray:
        """``F_j`` of distances ``d`` whose last axis runs over the K sources."""
        return source_danger(d, self.sources.d_min, self.sources.d_max, self.beta)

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
        shape = y_from.shape
        local = np.empty((y_from.size, 2, 2))
        local[:, 0, 0] = self.x_lines[column]
        local[:, 1, 0] = self.x_lines[column + 1]
        local[:, 0, 1] = y_from.ravel()
        local[:, 1, 1] = y_to.ravel()
        length, danger = self.world.objectives(self.frame.to_world(local))
        length, danger = length.reshape(shape), danger.reshape(shape)
        rows_from, rows_to = self.rows_of(y_from), self.rows_of(y_to)
        lo, hi = np.minimum(rows_from, rows_to), np.maximum(rows_from, rows_to)
        occupied = self._occupied_cells(column * (self.n_rows + 1), lo, hi)
        return length, danger, occupied

    # -- encoding -----------------------------------------------------------
    def encode(self, polylines):
        """Decision vectors of world polylines from S to T: ``(X (N, m), ok (N,) bool)``.

        A polyline must be strictly increasing along the S-T direction (x in
        the S-T frame), start at S and end at T; X holds its ordinates where
        it crosses the lines. ``ok`` is False (and the row NaN) when the
        polyline is not of that form or an ordinate leaves ``y_bounds``.
        """
        X = np.full((len(polylines), self.m), np.nan)
        ok = np.zeros(len(polylines), dtype=bool)
        tol = 1e-9 * max(self.length, 1.0)
        for i, line in enumerate(polylines):
            local = self.frame.to_local(np.asarray(line, dtype=float).reshape(-1, 2))
            x, y = local[:, 0], local[:, 1]
            if len(local) < 2 or np.any(np.diff(x) <= 0):
                continue
            if (
                abs(x[0]) > tol
                or abs(y[0]) > tol
                or abs(x[-1] - self.length) > tol
                or abs(y[-1]) > tol
            ):
                continue
            ordinates = np.interp(self.x_lines[1:-1], x, y)
            low, up = self.y_bounds
            if np.all((ordinates >= low) & (ordinates <= up)):
                X[i], ok[i] = ordinates, True
        return X, ok


def _extra_obstacles(scenario: Scenario, world: World) -> list:
    """Shapely geometries (world coordinates) that occupy grid cells beyond the polygons:
    the map's blocked cells, and the outside of the world's bounds when those were given
    or come from a map (the paper's scenarios have neither)."""
    extra = []
    if scenario.raster is not None:
        cells = scenario.raster.polygons()
        if not cells.is_empty:
            extra.append(cells)
    if scenario.bounds is not None or scenario.raster is not None:
        xmin, ymin, xmax, ymax = world.bounds
        span = 1e3 * world.scale
        outside = shapely.box(xmin - span, ymin - span, xmax + span, ymax + span).difference(
            shapely.box(xmin, ymin, xmax, ymax)
        )
        extra.append(outside)
    return extra
