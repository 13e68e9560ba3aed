"""The waypoint encoding: a path is S -> w_1 -> ... -> w_K -> T, w_k anywhere in the bounds.

Unlike the paper's encoding (ordinates on lines between S and T, so a path
never turns back), this one holds the paths real robots take around rooms
and mazes. The decision vector is ``(x_1, y_1, ..., x_K, y_K)`` within the
world bounds; ``F = (length, danger degree)`` from the same evaluator as the
paper's encoding; one constraint ``G`` = the length of the path inside
obstacles or outside the bounds (exact, :meth:`World.blocked_length`),
feasible iff 0 and graded otherwise, so constraint-handling algorithms have
a slope. With ``violation = "detour"`` (a scenario key or an option of
``with_encoding``/``load_problem``) G is instead graded by how far each
blocked segment is from a free way round (``detour.py``): the same feasible
paths, objectives and ``exact_check``, a different slope. The extra
``waypoint_collisions`` ``(N, K)`` marks the waypoints that end a segment
with positive blocked length; ``collisions`` ``(N, 2K)`` repeats each
waypoint's flag on its two coordinates, the per-dimension form MPSO's
mutation reads (it mutates a coordinate of a colliding waypoint).
"""

from __future__ import annotations

import numpy as np

from pathbench.errors import ValidationError
from pathbench.problem import Evaluation

from . import kernels as _kernels
from .base import PathProblem, default_generations_for, endpoint_reasons, world_of
from .scenario import Scenario
from .world import World

__all__ = ["WaypointProblem"]

# Rows of a batch evaluated at once (keeps the raster walk's temporaries small).
_BLOCK_ROWS = 8192


#: The most route cells :meth:`WaypointProblem.path_turns` counts turns through.
_TURN_POINTS = 600


def _fewest_turns(points: np.ndarray, segments_free) -> int:
    """The fewest interior vertices of a polyline through a subsequence of ``points`` (first
    and last kept) whose every segment is free: a shortest-path count over the visible pairs."""
    n = len(points)
    i, j = np.triu_indices(n, 1)
    visible = np.zeros((n, n), dtype=bool)
    visible[i, j] = np.asarray(segments_free(points[i], points[j]), dtype=bool)
    visible[np.arange(n - 1), np.arange(1, n)] = True  # consecutive points always join
    segments = np.full(n, n, dtype=int)
    segments[0] = 0
    for b in range(1, n):
        segments[b] = segments[:b][visible[:b, b]].min() + 1
    return int(segments[-1]) - 1


class WaypointProblem(PathProblem):
    """Minimise path length and danger degree over K free waypoints, subject to G = 0."""

    encoding = "waypoints"

    def __init__(self, scenario: Scenario, world: World | None = None):
        super().__init__(scenario)
        self.world = world if world is not None else world_of(scenario)
        reasons = endpoint_reasons(scenario, self.world)
        if reasons:
            raise ValidationError(reasons)
        self.start = self.world.start
        self.target = self.world.target
        self.sources = self.world.sources
        self.beta = self.world.beta
        self.obstacles_world = self.world.polygons
        self.k = int(scenario.waypoints)
        self.n_var = 2 * self.k
        xmin, ymin, xmax, ymax = self.world.bounds
        self.xl = np.tile([xmin, ymin], self.k).astype(float)
        self.xu = np.tile([xmax, ymax], self.k).astype(float)
        self.n_obstacles = len(self.world.polygons)
        # The same size rule as the paper's encoding (an assumption, see
        # default_generations_for): it depends on the number of decision
        # variables, never on how the obstacles are cut.
        self.default_generations = default_generations_for(self.n_var)
        self.violation = scenario.violation
        self._detour = None
        if self.violation == "detour":
            from .detour import DetourField  # scipy's graph search, loaded when first used

            self._detour = DetourField(self)

    def warm_up(self) -> None:
        """Load (or compile) the kernels of the world's evaluator if this process has not yet
        (see :meth:`PathPlanningProblem.warm_up`)."""
        _kernels.warm_up("world")

    # -- encoding -----------------------------------------------------------
    def path_turns(self) -> int | None:
        """An estimate of the turns of a shortest path from S to T, or None when the grid
        search finds no path: the fewest interior vertices of a free polyline through the
        centres of the cells of the grid's shortest route, in order (at most
        :data:`_TURN_POINTS` of them, evenly spaced along the route).

        The grid is the seeding's (:func:`.seeding.search_of`: the map's cells, or the
        polygons rasterised conservatively). The route's cells need not hold the any-angle
        shortest path, so this is an estimate, not a bound.
        """
        from .seeding import grid_shortest_path, search_of

        search = search_of(self)
        grid = search.grid
        start, goal = grid.cell_of(search.start), grid.cell_of(search.target)
        if start is None or goal is None:
            return None
        found = grid_shortest_path(~grid.blocked, start, goal, cell=grid.cell)
        if found is None:
            return None
        cells = found[0]
        if len(cells) > _TURN_POINTS:  # the count's pairs grow as the square of the points
            cells = cells[np.linspace(0, len(cells) - 1, _TURN_POINTS).round().astype(int)]
        points = np.vstack([search.start, grid.centres(cells), search.target])
        return _fewest_turns(points, self.world.segments_free)

    def _notes(self):
        yield from super()._notes()
        if self.world.raster is None:
            return  # checked on maps only: polygon worlds' rasterising costs ~0.1 s a problem
        turns = self.path_turns()
        if turns is not None and turns > self.k:
            yield (
                f"K = {self.k} waypoints, fewer than the {turns} turns a path through the "
                f"cells of the map's shortest grid route needs: the encoding may not hold a "
                f"shortest path of this map (give waypoints = {turns} or more)"
            )

    def to_world(self, X) -> np.ndarray:
        """The polylines ``(N, K + 2, 2)`` of a batch, S and T included."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        n = X.shape[0]
        pts = np.empty((n, self.k + 2, 2))
        pts[:, 0] = self.start
        pts[:, -1] = self.target
        pts[:, 1:-1] = X.reshape(n, self.k, 2)
        return pts

    def encode(self, polylines):
        """Decision vectors of world polylines from S to T: ``(X (N, 2K), ok (N,) bool)``.

        A polyline with fewer than K inner vertices is padded with points on
        its own segments (the longest segment is halved first), which changes
        neither its length nor its feasibility. One with more is simplified
        by removing, one at a time, the inner vertex whose shortcut saves the
        most length among those whose shortcut segment is free; the result
        is feasible if the input was, and no longer. ``ok`` is False (and
        the row NaN) when the polyline does not run from S to T, a vertex
        leaves the bounds, or it cannot be brought to K inner vertices.
        """
        X = np.full((len(polylines), self.n_var), np.nan)
        ok = np.zeros(len(polylines), dtype=bool)
        tol = 1e-9 * self.world.scale
        for i, line in enumerate(polylines):
            pts = np.asarray(line, dtype=float).reshape(-1, 2)
            if (
                len(pts) < 2
                or np.abs(pts[0] - self.start).max() > tol
                or np.abs(pts[-1] - self.target).max() > tol
            ):
                continue
            pts = pts.copy()
            pts[0], pts[-1] = self.start, self.target
            inner = self._to_k(pts)
            if inner is None:
                continue
            if np.any(inner < self.xl.reshape(-1, 2)) or np.any(inner > self.xu.reshape(-1, 2)):
                continue
            X[i], ok[i] = inner.ravel(), True
        return X, ok

    def _to_k(self, pts: np.ndarray):
        while len(pts) - 2 < self.k:
            seg = np.hypot(*np.diff(pts, axis=0).T)
            j = int(np.argmax(seg))
            pts = np.insert(pts, j + 1, 0.5 * (pts[j] + pts[j + 1]), axis=0)
        while len(pts) - 2 > self.k:
            prev, mid, nxt = pts[:-2], pts[1:-1], pts[2:]
            free = self.world.segments_free(prev, nxt)
            if not free.any():
                return None
            saving = (
                np.hypot(*(mid - prev).T) + np.hypot(*(nxt - mid).T) - np.hypot(*(nxt - prev).T)
            )
            j = int(np.argmax(np.where(free, saving, -np.inf)))
            pts = np.delete(pts, j + 1, axis=0)
        return pts[1:-1]

    # -- evaluation ---------------------------------------------------------
    def _evaluate(self, X: np.ndarray) -> Evaluation:
        n = X.shape[0]
        F = np.empty((n, 2))
        G = np.empty((n, 1))
        waypoint_hits = np.empty((n, self.k), dtype=bool)
        for lo in range(0, n, _BLOCK_ROWS):
            hi = min(lo + _BLOCK_ROWS, n)
            pts = self.to_world(X[lo:hi])
            F[lo:hi, 0], F[lo:hi, 1] = self.world.objectives(pts)
            blocked = self.world.segments_blocked(pts)  # (rows, K + 1)
            if self._detour is None:
                G[lo:hi, 0] = blocked.sum(axis=1)
            else:
                G[lo:hi, 0] = self._detour.violation(pts, blocked)
            hit = blocked > 0
            # Waypoint k (1..K) ends segments k - 1 and k.
            np.logical_or(hit[:, :-1], hit[:, 1:], out=waypoint_hits[lo:hi])
        collisions = np.repeat(waypoint_hits, 2, axis=1)
        return Evaluation(F, G, {"collisions": collisions, "waypoint_collisions": waypoint_hits})
