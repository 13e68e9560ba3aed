"""Warm-start seeds for path problems: grid routes, then noise, in the problem's encoding.

An optimiser with a warm start begins from a population drawn around a few
routes a graph search finds, as robot planners do when they hand a global
search's path to a local optimiser. This module finds those routes and turns
them into decision vectors; ``problem.seed_paths(n, rng)`` calls
:meth:`Seeder.sample`.

The search. An 8-connected grid over the world: the world's raster at its
own resolution, or, for a polygon world, a grid of :data:`POLYGON_CELLS`
cells along the longer side of its bounds with every cell that touches an
obstacle (closed polygon against closed cell) blocked. The paper's lines
encoding is searched on the problem's own grid instead (the columns between
the lines by its rows, in the S-T frame): a route there, read at the lines,
is feasible under the paper's blocked-degree rule, which a route of a finer
grid need not be. A diagonal step is
allowed only when both cells beside it are free (no corner cutting), so a
polyline through the centres of the cells of a found path never touches an
obstacle of a polygon world, nor a blocked cell or a corner where two
blocked cells meet in a raster world. Steps cost their length; Dijkstra's
algorithm (``scipy.sparse.csgraph``) gives the shortest grid path, which is
neither the shortest path in the plane (grid paths turn only by multiples of
45 degrees) nor, after the conservative rasterisation, always the shortest
grid path of the exact world: it only seeds, so it need not be exact.

The routes, in this order (identical grid paths are kept once):

1. the shortest grid path;
2. under danger caps tau = exp(-beta f) for f in :data:`CAP_FRACTIONS`: the
   shortest grid path that keeps out of each source's disc of admissible
   radius r_j(tau) (``F_j(d) > tau`` exactly when ``d < r_j``; cells that
   come nearer than r_j to the source are blocked), so the route's danger
   is at most tau; f = 1 gives the radius d_max (danger 0), smaller f radii
   nearer d_min;
3. for each source, the shortest grid path forced past either side of it:
   the cells within d_min of the source and those crossed by a ray from it
   perpendicular to S-T, to one side, up to the bounds, are blocked, so the
   route passes on the other side.

A cap or a side whose blocking covers the start's or the target's cell, or
that leaves no path, gives no route; routes that end as the same decision
vector are kept once.

Encodings. ``waypoints``: each route is first shortened by string pulling
(from each kept vertex, jump to the furthest later vertex that the world's
``segments_free`` sees in one straight segment), which keeps it feasible
and gives it few vertices, then goes through ``problem.encode``; a route
encode cannot bring to K vertices is resampled at K points evenly spaced
along its length instead (feasibility then not kept). ``lines``: the search may
only step forward or sideways along the S-T direction (a directed graph), so
every route is x-monotone in the S-T frame, and its ordinates at the lines
are the decision vector (through ``problem.encode`` where the problem has
one); when no monotone route exists, :meth:`Seeder.sample` draws uniformly
random vectors instead, and :attr:`Seeder.notes` says so.

Noise. Sample ``i`` is drawn around route ``i mod R`` (R routes); the first
sample of each route is the route itself, every later one adds Gaussian
noise to every coordinate with a standard deviation drawn uniformly in
``[0, NOISE_CELLS]`` search cells, then is clipped to the problem's box. All
randomness comes from the generator given; the routes involve none. The
seeding evaluates no objective and no constraint (it asks the world only
whether segments are free): it spends no evaluation of the budget, and its
time is part of the run's wall time. The routes are found once per problem
object and kept on it.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from pathbench.abilities import Planar

__all__ = [
    "CAP_FRACTIONS",
    "NOISE_CELLS",
    "POLYGON_CELLS",
    "Route",
    "SearchGrid",
    "Seeder",
    "admissible_radius",
    "block_discs",
    "block_segments",
    "cell_path_polyline",
    "grid_graph",
    "grid_shortest_path",
    "monotone_ordinates",
    "rasterise_polygons",
    "find_routes",
    "search_of",
    "seed_paths",
    "string_pull",
]

#: Cells along the longer side of a polygon world's bounds, for the search grid.
POLYGON_CELLS = 200
#: Danger caps tau = exp(-beta f), one route each.
CAP_FRACTIONS = (1.0, 0.75, 0.5, 0.25)
#: The largest standard deviation of the noise, in search cells.
NOISE_CELLS = 0.5

# Grid steps (d_row, d_col): four straight, then four diagonal.
STEPS = np.array([(0, 1), (1, 0), (0, -1), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1)])


@dataclass(frozen=True)
class SearchGrid:
    """A bool raster of blocked cells over the plane: row 0 is the bottom row.

    Cell ``(r, c)`` is ``[x0 + c w, x0 + (c + 1) w] x [y0 + r h, y0 + (r + 1) h]``
    with ``cell = (w, h)`` (square cells but on the paper's grid).
    """

    blocked: np.ndarray
    origin: tuple[float, float]
    cell: tuple[float, float]

    @property
    def shape(self) -> tuple[int, int]:
        return self.blocked.shape

    def centres(self, cells) -> np.ndarray:
        """World coordinates ``(P, 2)`` of the centres of cells ``(P, 2)`` given as (row, col)."""
        cells = np.asarray(cells, dtype=float).reshape(-1, 2)
        x = self.origin[0] + (cells[:, 1] + 0.5) * self.cell[0]
        y = self.origin[1] + (cells[:, 0] + 0.5) * self.cell[1]
        return np.column_stack([x, y])

    def cell_of(self, point) -> tuple[int, int] | None:
        """The (row, col) of the closed cell holding ``point``, or None outside the grid."""
        x, y = np.asarray(point, dtype=float)
        w, h = self.cell
        col = int(np.floor((x - self.origin[0]) / w))
        row = int(np.floor((y - self.origin[1]) / h))
        rows, cols = self.shape
        # A point on the grid's top or right edge belongs to the last cell.
        col = cols - 1 if col == cols and np.isclose(x, self.origin[0] + cols * w) else col
        row = rows - 1 if row == rows and np.isclose(y, self.origin[1] + rows * h) else row
        if 0 <= row < rows and 0 <= col < cols:
            return row, col
        return None

    def cell_boxes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``x0, y0, x1, y1`` of every cell, each of shape ``(rows, cols)``."""
        rows, cols = self.shape
        x_edges = self.origin[0] + np.arange(cols + 1) * self.cell[0]
        y_edges = self.origin[1] + np.arange(rows + 1) * self.cell[1]
        x0, y0 = np.meshgrid(x_edges[:-1], y_edges[:-1])
        x1, y1 = np.meshgrid(x_edges[1:], y_edges[1:])
        return x0, y0, x1, y1

    def adding(self, extra: np.ndarray) -> SearchGrid:
        """This grid with the cells of ``extra`` blocked as well."""
        return SearchGrid(self.blocked | extra, self.origin, self.cell)


# -- the graph search -----------------------------------------------------------------


@functools.lru_cache(maxsize=16)
def _steps(rows: int, cols: int, cell: tuple[float, float], forward: tuple[float, float] | None):
    """Every step of the full grid, by tail: (tail, head, length, side_a, side_b) node arrays.

    ``side_a`` and ``side_b`` are the cells beside a diagonal step (the tail for
    a straight one), which must be free for the step to be allowed.
    """
    index = np.arange(rows * cols).reshape(rows, cols)
    parts = []
    for dr, dc in STEPS:
        if forward is not None and forward[0] * dc * cell[0] + forward[1] * dr * cell[1] < -1e-12:
            continue
        r0, r1 = max(0, -dr), rows - max(0, dr)
        c0, c1 = max(0, -dc), cols - max(0, dc)
        if r1 <= r0 or c1 <= c0:
            continue
        tail = index[r0:r1, c0:c1].ravel()
        head = index[r0 + dr : r1 + dr, c0 + dc : c1 + dc].ravel()
        side_a = index[r0 + dr : r1 + dr, c0:c1].ravel()
        side_b = index[r0:r1, c0 + dc : c1 + dc].ravel()
        length = np.full(tail.size, np.hypot(dc * cell[0], dr * cell[1]))
        parts.append((tail, head, length, side_a, side_b))
    if not parts:
        return tuple(np.zeros(0, dtype=np.intp if i != 2 else float) for i in range(5))
    arrays = [np.concatenate(a) for a in zip(*parts, strict=True)]
    order = np.argsort(arrays[0], kind="stable")
    return tuple(a[order] for a in arrays)


def grid_graph(free: np.ndarray, cell=(1.0, 1.0), forward=None) -> csr_matrix:
    """The 8-connected graph of the free cells, as a sparse matrix (node = row * cols + col).

    An edge joins two free neighbours, a diagonal one only when both cells
    beside the step are free too; it weighs the step's length, cells being
    ``cell = (width, height)``. With ``forward`` (a direction (x, y)), only
    steps whose component along it is not negative are edges: every path
    then never goes back along ``forward``.
    """
    free = np.asarray(free, dtype=bool)
    rows, cols = free.shape
    n = rows * cols
    key = None if forward is None else (float(forward[0]), float(forward[1]))
    tail, head, length, side_a, side_b = _steps(rows, cols, (float(cell[0]), float(cell[1])), key)
    flat = free.ravel()
    ok = flat[tail] & flat[head] & flat[side_a] & flat[side_b]
    indptr = np.zeros(n + 1, dtype=np.intp)
    np.cumsum(np.bincount(tail[ok], minlength=n), out=indptr[1:])
    return csr_matrix((length[ok], head[ok], indptr), shape=(n, n))


def grid_shortest_path(
    free: np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    *,
    cell=(1.0, 1.0),
    forward=None,
) -> tuple[np.ndarray, float] | None:
    """The shortest path of :func:`grid_graph` from cell ``start`` to ``goal`` (row, col).

    Returns the cells ``(P, 2)`` from start to goal and the path's length, or
    None when a cell is blocked or no path joins them.
    """
    free = np.asarray(free, dtype=bool)
    if not (free[start] and free[goal]):
        return None
    cols = free.shape[1]
    s, g = start[0] * cols + start[1], goal[0] * cols + goal[1]
    if s == g:
        return np.array([start]), 0.0
    graph = grid_graph(free, cell, forward)
    dist, pred = dijkstra(graph, directed=True, indices=s, return_predecessors=True)
    if not np.isfinite(dist[g]):
        return None
    nodes = [g]
    while nodes[-1] != s:
        nodes.append(int(pred[nodes[-1]]))
    order = np.array(nodes[::-1])
    return np.column_stack([order // cols, order % cols]), float(dist[g])


def cell_path_polyline(grid: SearchGrid, cells: np.ndarray, start, target) -> np.ndarray:
    """``start``, the centres of ``cells`` where the path turns, ``target``: a polyline (V, 2)."""
    cells = np.asarray(cells).reshape(-1, 2)
    keep = np.ones(len(cells), dtype=bool)
    if len(cells) > 2:
        step = np.diff(cells, axis=0)
        keep[1:-1] = np.any(step[1:] != step[:-1], axis=1)
    centres = grid.centres(cells[keep])
    return np.vstack([np.asarray(start, float), centres, np.asarray(target, float)])


# -- blocking -----------------------------------------------------------------------


def rasterise_polygons(grid: SearchGrid, polygons: Sequence[np.ndarray]) -> np.ndarray:
    """The cells whose closed box meets a closed polygon (conservative: touching blocks)."""
    blocked = np.zeros(grid.shape, dtype=bool)
    shapes = [shapely.Polygon(p) for p in polygons]
    if not shapes:
        return blocked
    x0, y0, x1, y1 = grid.cell_boxes()
    boxes = shapely.box(x0.ravel(), y0.ravel(), x1.ravel(), y1.ravel())
    _, cell = shapely.STRtree(boxes).query(np.array(shapes, dtype=object), predicate="intersects")
    blocked.ravel()[cell] = True
    return blocked


def block_discs(grid: SearchGrid, centres, radii) -> np.ndarray:
    """The cells whose closed box comes nearer than ``radii[j]`` to ``centres[j]``, any j."""
    x0, y0, x1, y1 = grid.cell_boxes()
    blocked = np.zeros(grid.shape, dtype=bool)
    for (px, py), r in zip(
        np.asarray(centres, float).reshape(-1, 2), np.asarray(radii, float).ravel(), strict=True
    ):
        dx = np.maximum(np.maximum(x0 - px, px - x1), 0.0)
        dy = np.maximum(np.maximum(y0 - py, py - y1), 0.0)
        blocked |= np.hypot(dx, dy) < r
    return blocked


def block_segments(grid: SearchGrid, a, b) -> np.ndarray:
    """The cells whose closed box meets a segment ``a[i] -> b[i]`` ((M, 2) each).

    Column by column: the segment's ordinates over the column's closed x-range
    give the rows it meets there. A cell within 1e-9 cell sides of the
    segment counts as met (rounding errs on the blocked side).
    """
    blocked = np.zeros(grid.shape, dtype=bool)
    rows, cols = grid.shape
    (ox, oy), (w, h) = grid.origin, grid.cell
    eps = 1e-9 * max(w, h)  # a touch lost to rounding still blocks
    a, b = np.asarray(a, float).reshape(-1, 2), np.asarray(b, float).reshape(-1, 2)
    for (ax, ay), (bx, by) in zip(a, b, strict=True):
        xlo, xhi = min(ax, bx), max(ax, bx)
        c = np.arange(
            max(0, int(np.floor((xlo - ox) / w)) - 1), min(cols, int(np.floor((xhi - ox) / w)) + 2)
        )
        x0, x1 = ox + c * w, ox + (c + 1) * w
        meets = (x0 <= xhi + eps) & (x1 >= xlo - eps)
        c, x0, x1 = c[meets], x0[meets], x1[meets]
        if bx == ax:
            ylo, yhi = np.full(len(c), min(ay, by)), np.full(len(c), max(ay, by))
        else:
            ya = _ordinate(np.maximum(x0, xlo), ax, ay, bx, by)
            yb = _ordinate(np.minimum(x1, xhi), ax, ay, bx, by)
            ylo, yhi = np.minimum(ya, yb), np.maximum(ya, yb)
        for col, lo, hi in zip(c, ylo, yhi, strict=True):
            r = np.arange(
                max(0, int(np.floor((lo - oy) / h)) - 1),
                min(rows, int(np.floor((hi - oy) / h)) + 2),
            )
            r = r[(oy + r * h <= hi + eps) & (oy + (r + 1) * h >= lo - eps)]
            blocked[r, col] = True
    return blocked


def _ordinate(x, ax, ay, bx, by):
    """The ordinate at ``x`` of the segment (ax, ay) -> (bx, by), ax != bx; exact at its ends."""
    slope = (by - ay) / (bx - ax)
    return np.where(x == ax, ay, np.where(x == bx, by, ay + slope * (x - ax)))


def block_outside(grid: SearchGrid, bounds) -> np.ndarray:
    """The cells whose centre lies outside ``bounds`` (xmin, ymin, xmax, ymax).

    Enough for the routes: they join S, cell centres and T, all inside the
    rectangle, by segments, so they stay inside it.
    """
    x0, y0, x1, y1 = grid.cell_boxes()
    xmin, ymin, xmax, ymax = bounds
    cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    return (cx < xmin) | (cy < ymin) | (cx > xmax) | (cy > ymax)


def admissible_radius(tau: float, d_min, d_max, beta: float) -> np.ndarray:
    """The radius r_j with ``F_j(d) > tau`` exactly when ``d < r_j`` (``World.danger_radius``
    on plain data, for worlds given without one).

    ``r = d_min + (d_max - d_min) ln(1 / tau) / beta`` for ``exp(-beta) <= tau
    < 1``; ``d_max`` below exp(-beta) (F_j drops from exp(-beta) to 0 at
    d_max); 0 for ``tau >= 1`` (no distance gives more than 1).
    """
    d_min, d_max = np.asarray(d_min, float), np.asarray(d_max, float)
    if not tau >= 0.0:
        raise ValueError(f"tau must be a number >= 0, got {tau!r}")
    if tau >= 1.0:
        return np.zeros_like(d_min)
    if tau < np.exp(-beta):
        return d_max.copy()
    r = d_min + (d_max - d_min) * np.log(1.0 / tau) / beta
    return np.clip(r, d_min, d_max)


def monotone_ordinates(polyline_st: np.ndarray, x_lines: np.ndarray) -> np.ndarray | None:
    """The ordinates at ``x_lines`` of a polyline in the S-T frame whose x never decreases.

    Where the polyline runs along a line (a vertical piece), the first
    crossing is taken. None when x decreases somewhere or does not span the lines.
    """
    x, y = polyline_st[:, 0], polyline_st[:, 1]
    tol = 1e-9 * max(1.0, float(np.ptp(x)))
    if np.any(np.diff(x) < -tol) or x[0] > x_lines[0] + tol or x[-1] < x_lines[-1] - tol:
        return None
    x = np.maximum.accumulate(x)
    # The first vertex at or past each line, then interpolation on the segment before it.
    j = np.clip(np.searchsorted(x, x_lines, side="left"), 1, len(x) - 1)
    x_a, x_b, y_a, y_b = x[j - 1], x[j], y[j - 1], y[j]
    width = x_b - x_a
    t = np.divide(x_lines - x_a, width, out=np.ones_like(x_lines), where=width > tol)
    return y_a + np.clip(t, 0.0, 1.0) * (y_b - y_a)


# -- the search space of a problem ------------------------------------------------------


@dataclass(frozen=True)
class _Search:
    """A search grid with what the routes need, all in the grid's own coordinates."""

    grid: SearchGrid
    start: np.ndarray
    target: np.ndarray
    positions: np.ndarray
    d_min: np.ndarray
    danger_radius: Callable[[float], np.ndarray]
    beta: float
    side: np.ndarray  # unit vector to the left of S -> T
    forward: np.ndarray | None  # routes never go back along it (lines encoding)
    to_world: Callable[[np.ndarray], np.ndarray]
    noise: float  # one noise unit (a cell side; for the paper's grid, a row's height)
    ends: tuple[tuple[int, int], tuple[int, int]] | None = None  # cells of S and T, if given


def _paper_search(problem) -> _Search:
    """The paper's grid (columns between the lines, rows across the band), in the S-T frame.

    A route through the centres of this grid's cells, read at the lines, is
    feasible in the paper's model: in each column it spans only rows that
    the search found free there (see the tests).
    """
    low, up = problem.y_bounds
    cell = (problem.length / (problem.m + 1), (up - low) / problem.n_rows)
    grid = SearchGrid(np.asarray(problem.occupancy, bool).T, (0.0, float(low)), cell)
    r0 = int(problem.rows_of(np.zeros(1))[0])
    sources = problem.sources
    world = getattr(problem, "world", None)
    radius = (
        world.danger_radius
        if world is not None
        else lambda tau: admissible_radius(tau, sources.d_min, sources.d_max, problem.beta)
    )
    return _Search(
        grid,
        np.zeros(2),
        np.array([problem.length, 0.0]),
        np.asarray(problem.sources_st, float).reshape(-1, 2),
        np.asarray(sources.d_min, float),
        radius,
        float(problem.beta),
        np.array([0.0, 1.0]),
        np.array([1.0, 0.0]),
        problem.frame.to_world,
        cell[1],
        # S and T in the rows the problem itself gives them (the same arithmetic).
        ends=((r0, 0), (r0, problem.m)),
    )


def _world_search(problem) -> _Search:
    """A grid over ``problem.world``: its raster, or its polygons rasterised conservatively."""
    world = problem.world
    start, target = np.asarray(world.start, float), np.asarray(world.target, float)
    xmin, ymin, xmax, ymax = (float(v) for v in world.bounds)
    raster = world.raster
    if raster is not None:
        side = float(raster.resolution)
        x0, y0 = (float(v) for v in raster.origin)
        grid = SearchGrid(np.asarray(raster.occupied, bool), (x0, y0), (side, side))
        grid = grid.adding(block_outside(grid, world.bounds))
    else:
        side = max(xmax - xmin, ymax - ymin) / POLYGON_CELLS
        shape = (
            max(1, int(np.ceil((ymax - ymin) / side - 1e-9))),
            max(1, int(np.ceil((xmax - xmin) / side - 1e-9))),
        )
        grid = SearchGrid(np.zeros(shape, bool), (xmin, ymin), (side, side))
        grid = grid.adding(block_outside(grid, world.bounds))
        obstacles = rasterise_polygons(grid, world.polygons)
        # Conservative blocking may cover the cell of S or T when they lie near an
        # obstacle; those two cells stay free (near them a route may then touch it).
        for point in (start, target):
            cell = grid.cell_of(point)
            if cell is not None:
                obstacles[cell] = False
        grid = grid.adding(obstacles)
    u = (target - start) / np.hypot(*(target - start))
    v = np.array([-u[1], u[0]])
    forward = None
    if getattr(problem, "encoding", "lines") == "lines":
        forward = u
        grid = grid.adding(_outside_band(grid, start, v, np.min(problem.xl), np.max(problem.xu)))
    sources = world.sources
    return _Search(
        grid,
        start,
        target,
        np.asarray(sources.positions, float).reshape(-1, 2),
        np.asarray(sources.d_min, float),
        world.danger_radius,
        float(world.beta),
        v,
        forward,
        lambda points: np.asarray(points, float),
        side,
    )


def _outside_band(grid: SearchGrid, start, v, low: float, up: float) -> np.ndarray:
    """The cells reaching outside the band of ordinates ``[low, up]`` (along ``v`` from S)."""
    x0, y0, x1, y1 = grid.cell_boxes()
    outside = np.zeros(grid.shape, bool)
    tol = 1e-9 * min(grid.cell)
    for x, y in ((x0, y0), (x0, y1), (x1, y0), (x1, y1)):
        ordinate = (x - start[0]) * v[0] + (y - start[1]) * v[1]
        outside |= (ordinate < low - tol) | (ordinate > up + tol)
    return outside


def search_of(problem) -> _Search:
    """The search space of a path problem: the paper's grid for its lines encoding, else the
    world's."""
    paper_grid = all(hasattr(problem, a) for a in ("occupancy", "x_lines", "sources_st"))
    if getattr(problem, "encoding", "lines") == "lines" and paper_grid:
        return _paper_search(problem)
    if getattr(problem, "world", None) is None:
        raise ValueError(f"{getattr(problem, 'name', problem)!r}: no world to search")
    return _world_search(problem)


# -- routes and samples --------------------------------------------------------------


@dataclass(frozen=True)
class Route:
    """A route found by the search: its kind, its world polyline and its grid length."""

    kind: str
    polyline: np.ndarray
    length: float


def find_routes(search: _Search) -> list[Route]:
    """The routes of the module note, in its order, each grid path once."""
    grid = search.grid
    start, goal = search.ends or (grid.cell_of(search.start), grid.cell_of(search.target))
    if start is None or goal is None:
        return []
    height, width = grid.shape
    reach = 2.0 * float(np.hypot(width * grid.cell[0], height * grid.cell[1]))
    candidates: list[tuple[str, np.ndarray]] = [("shortest", np.zeros(grid.shape, bool))]
    for f in CAP_FRACTIONS:
        tau = float(np.exp(-search.beta * f))
        radii = np.asarray(search.danger_radius(tau), float)
        candidates.append((f"danger<={tau:.3g}", block_discs(grid, search.positions, radii)))
    for j, p in enumerate(search.positions):
        disc = block_discs(grid, p[None], search.d_min[j : j + 1])
        for side, sign in (("right", 1.0), ("left", -1.0)):
            # A ray to the left of S -> T forces the route past the source's right.
            ray = block_segments(grid, p[None], (p + sign * reach * search.side)[None])
            candidates.append((f"source {j} {side}", disc | ray))
    routes, seen = [], set()
    for kind, extra in candidates:
        free = ~(grid.blocked | extra)
        found = grid_shortest_path(free, start, goal, cell=grid.cell, forward=search.forward)
        if found is None:
            continue
        cells, length = found
        key = cells.tobytes()
        if key in seen:
            continue
        seen.add(key)
        polyline = cell_path_polyline(grid, cells, search.start, search.target)
        routes.append(Route(kind, search.to_world(polyline), length))
    return routes


@dataclass
class Seeder:
    """The routes of one problem (found once) and samples drawn around them."""

    #: A path problem of either encoding, read by its attributes (``n_var``, ``xl``, ``xu``,
    #: ``name``; ``frame`` in the lines encoding).
    problem: Any
    notes: list[str] = field(default_factory=list)
    _routes: list[Route] | None = None
    _encoded: np.ndarray | None = None
    _noise: float = 0.0

    @property
    def encoding(self) -> str:
        return getattr(self.problem, "encoding", "lines")

    @property
    def routes(self) -> list[Route]:
        if self._routes is None:
            search = search_of(self.problem)
            self._noise = search.noise
            self._routes = find_routes(search)
            if not self._routes:
                what = (
                    "x-monotone route in the S-T frame" if search.forward is not None else "route"
                )
                self.notes.append(f"the grid search found no {what}: seeds are uniformly random")
        return self._routes

    def encoded(self) -> np.ndarray:
        """The decision vectors of the routes ``(R, n_var)``, without noise."""
        if self._encoded is None:
            polylines = [r.polyline for r in self.routes]
            world = getattr(self.problem, "world", None)
            if self.encoding == "waypoints" and world is not None:
                polylines = [string_pull(p, world.segments_free) for p in polylines]
            X = self._encode(polylines)
            # Routes that became one vector (after string pulling) are kept once.
            _, first = np.unique(X.round(12), axis=0, return_index=True)
            self._encoded = X[np.sort(first)]
        return self._encoded

    def _encode(self, polylines: list[np.ndarray]) -> np.ndarray:
        problem = self.problem
        n_var = problem.n_var
        if not polylines:
            return np.zeros((0, n_var))
        if isinstance(problem, Planar):
            X, ok = problem.encode(polylines)
            X = np.array(X, dtype=float).reshape(len(polylines), n_var)
            ok = np.asarray(ok, bool).reshape(len(polylines))
        else:
            X, ok = np.zeros((len(polylines), n_var)), np.zeros(len(polylines), bool)
        for i in np.flatnonzero(~ok):
            X[i] = self._fallback(polylines[i])
        return X

    def _fallback(self, polyline: np.ndarray) -> np.ndarray:
        """A route's vector where the problem has no ``encode`` or it refused the route."""
        problem = self.problem
        if self.encoding == "lines":
            x_lines = getattr(problem, "x_lines", None)
            if x_lines is None:
                x_lines = np.linspace(0.0, problem.frame.length, problem.n_var + 2)
            y = monotone_ordinates(problem.frame.to_local(polyline), np.asarray(x_lines)[1:-1])
            if y is None:  # cannot happen: the search only steps forward
                raise RuntimeError(f"{problem.name}: a route of the lines encoding goes back")
            return y
        return _resample(polyline, problem.n_var // 2).ravel()

    def sample(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` decision vectors around the routes (see the module note), in the box."""
        problem = self.problem
        xl, xu = np.asarray(problem.xl, float), np.asarray(problem.xu, float)
        base = self.encoded()
        if len(base) == 0:
            return xl + rng.random((n, problem.n_var)) * (xu - xl)
        X = base[np.arange(n) % len(base)].copy()
        noisy = np.arange(n) >= len(base)
        sigma = rng.uniform(0.0, NOISE_CELLS, size=n) * self._noise
        X += (noisy * sigma)[:, None] * rng.standard_normal(X.shape)
        return np.clip(X, xl, xu)


def seed_paths(problem, n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` decision vectors of ``problem`` around its routes; the routes are kept on it."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"seed_paths: n must be a positive integer, got {n!r}")
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"seed_paths: rng must be a numpy Generator, got {type(rng).__name__}")
    seeder = problem.__dict__.get("_seeder")
    if seeder is None:
        seeder = problem.__dict__["_seeder"] = Seeder(problem)
    return seeder.sample(int(n), rng)


def string_pull(polyline: np.ndarray, segments_free) -> np.ndarray:
    """The polyline with vertices skipped where one straight segment is free (greedy, from S).

    From each kept vertex the next one kept is the furthest later vertex it
    sees; the next vertex is always kept when even that segment is not
    free, so the result is never less feasible than the input.
    """
    polyline = np.asarray(polyline, dtype=float)
    kept = [0]
    last = len(polyline) - 1
    while kept[-1] < last:
        i = kept[-1]
        later = np.arange(i + 1, last + 1)
        free = np.asarray(
            segments_free(np.repeat(polyline[i : i + 1], len(later), axis=0), polyline[later]),
            dtype=bool,
        )
        free[0] = True
        kept.append(int(later[np.flatnonzero(free)[-1]]))
    return polyline[kept]


def _resample(polyline: np.ndarray, k: int) -> np.ndarray:
    """``k`` interior points ``(k, 2)`` evenly spaced along the polyline's length."""
    seg = np.hypot(*np.diff(polyline, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    at = np.linspace(0.0, s[-1], k + 2)[1:-1]
    return np.column_stack([np.interp(at, s, polyline[:, 0]), np.interp(at, s, polyline[:, 1])])
