"""The seeding service: the grid search on plain data, the routes, the paper problem's seeds."""

from __future__ import annotations

import heapq
import importlib
import math
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from strategies import path_scenario_data

import pathbench
from pathbench.abilities import Planar
from pathbench.errors import ValidationError

ROOT = Path(__file__).resolve().parents[1]
pp = sys.modules[pathbench.get_registry(ROOT).entry("problem", "paper-exp1").factory.__module__]
seeding = importlib.import_module(pp.__name__ + ".seeding")
PAPER = {
    name: pp.load_scenario(pp.SCENARIO_DIR / f"{name}.toml")
    for name in ("paper-exp1", "paper-exp2")
}


# -- an independent search to compare with ---------------------------------------------


def reference_dijkstra(free, start, goal, cell=(1.0, 1.0), forward=None):
    """Textbook Dijkstra with a heap over the 8 neighbours, written from the rules alone."""
    rows, cols = free.shape
    best = {start: 0.0}
    heap = [(0.0, start)]
    done = set()
    while heap:
        d, (r, c) = heapq.heappop(heap)
        if (r, c) in done:
            continue
        done.add((r, c))
        if (r, c) == goal:
            return d
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                if dr == dc == 0:
                    continue
                nr, nc = r + dr, c + dc
                if not (0 <= nr < rows and 0 <= nc < cols and free[nr, nc]):
                    continue
                if dr and dc and not (free[r + dr, c] and free[r, c + dc]):
                    continue  # would cut a corner
                fx, fy = (0.0, 0.0) if forward is None else forward
                along = fx * dc * cell[0] + fy * dr * cell[1]
                if along < 0:
                    continue
                nd = d + math.hypot(dc * cell[0], dr * cell[1])
                if nd < best.get((nr, nc), math.inf):
                    best[(nr, nc)] = nd
                    heapq.heappush(heap, (nd, (nr, nc)))
    return None


@st.composite
def tiny_grids(draw):
    rows, cols = draw(st.integers(1, 7)), draw(st.integers(1, 7))
    free = draw(hnp.arrays(np.bool_, (rows, cols), elements=st.booleans()))
    start = (draw(st.integers(0, rows - 1)), draw(st.integers(0, cols - 1)))
    goal = (draw(st.integers(0, rows - 1)), draw(st.integers(0, cols - 1)))
    free[start] = free[goal] = True
    cell = draw(st.sampled_from([(1.0, 1.0), (2.5, 0.5), (0.3, 1.7)]))
    forward = draw(st.sampled_from([None, (1.0, 0.0), (0.6, 0.8), (-0.7071, 0.7071)]))
    return free, start, goal, cell, forward


@given(tiny_grids())
@settings(max_examples=150, deadline=None)
def test_search_length_equals_an_independent_dijkstra(case):
    """On any tiny grid, the search's length equals a heap Dijkstra's, and both agree on reach."""
    free, start, goal, cell, forward = case
    found = seeding.grid_shortest_path(free, start, goal, cell=cell, forward=forward)
    expected = reference_dijkstra(free, start, goal, cell, forward)
    if expected is None:
        assert found is None
    else:
        assert found is not None
        assert found[1] == pytest.approx(expected, rel=1e-12, abs=1e-12)


@given(tiny_grids())
@settings(max_examples=150, deadline=None)
def test_search_path_is_a_legal_walk(case):
    """A found path runs from start to goal through free cells by single steps, never cutting
    a blocked corner nor going back along ``forward``, and its length is the sum of its steps."""
    free, start, goal, cell, forward = case
    found = seeding.grid_shortest_path(free, start, goal, cell=cell, forward=forward)
    assume(found is not None)
    cells, length = found
    assert tuple(cells[0]) == start and tuple(cells[-1]) == goal
    assert free[cells[:, 0], cells[:, 1]].all()
    steps = np.diff(cells, axis=0)
    assert np.abs(steps).max(initial=1) == 1 and not np.any(np.all(steps == 0, axis=1))
    for (r, c), (dr, dc) in zip(cells[:-1], steps, strict=True):
        if dr and dc:
            assert free[r + dr, c] and free[r, c + dc], "cut a corner"
        if forward is not None:
            assert forward[0] * dc * cell[0] + forward[1] * dr * cell[1] >= -1e-12
    assert length == pytest.approx(np.hypot(steps[:, 1] * cell[0], steps[:, 0] * cell[1]).sum())


def test_search_refuses_a_diagonal_gap_between_two_blocked_cells():
    """Two blocked cells meeting at a corner close the way: the only way round is refused."""
    free = np.array([[True, False], [False, True]])
    assert seeding.grid_shortest_path(free, (0, 0), (1, 1)) is None
    free[0, 1] = True
    cells, length = seeding.grid_shortest_path(free, (0, 0), (1, 1))
    assert [tuple(c) for c in cells] == [(0, 0), (0, 1), (1, 1)] and length == 2.0


def test_search_takes_the_diagonal_where_both_sides_are_free():
    free = np.ones((3, 3), bool)
    cells, length = seeding.grid_shortest_path(free, (0, 0), (2, 2))
    assert len(cells) == 3 and length == pytest.approx(2 * math.sqrt(2))


# -- blocking on plain data --------------------------------------------------------------


@st.composite
def polygon_worlds(draw):
    """Up to four random triangles and boxes in [0, 10]^2, and two free points."""
    polygons = []
    for _ in range(draw(st.integers(0, 4))):
        x, y = draw(st.floats(0.5, 9.5)), draw(st.floats(0.5, 9.5))
        w, h = draw(st.floats(0.3, 4.0)), draw(st.floats(0.3, 4.0))
        if draw(st.booleans()):
            polygons.append(np.array([[x, y], [x + w, y], [x + w, y + h], [x, y + h]]))
        else:
            polygons.append(np.array([[x, y], [x + w, y + draw(st.floats(-2, 2))], [x, y + h]]))
    points = [np.array([draw(st.floats(0.0, 10.0)), draw(st.floats(0.0, 10.0))]) for _ in range(2)]
    return polygons, points


@given(polygon_worlds(), st.sampled_from([0.25, 0.5, 1.0]))
@settings(max_examples=60, deadline=None)
def test_route_through_cell_centres_never_touches_a_polygon(world, side):
    """The polyline S, cell centres, T of a route on the conservative raster keeps a positive
    distance from every polygon (exact geometry), when S and T are off the polygons' cells."""
    polygons, (s, t) = world
    grid = seeding.SearchGrid(
        np.zeros((int(10 / side), int(10 / side)), bool), (0.0, 0.0), (side, side)
    )
    blocked = seeding.rasterise_polygons(grid, polygons)
    a, b = grid.cell_of(s), grid.cell_of(t)
    assume(not blocked[a] and not blocked[b])
    found = seeding.grid_shortest_path(~blocked, a, b, cell=grid.cell)
    assume(found is not None)
    line = shapely.LineString(seeding.cell_path_polyline(grid, found[0], s, t))
    for p in polygons:
        assert shapely.distance(line, shapely.Polygon(p)) > 0.0


def test_rasterisation_blocks_every_cell_a_polygon_touches():
    grid = seeding.SearchGrid(np.zeros((4, 4), bool), (0.0, 0.0), (1.0, 1.0))
    blocked = seeding.rasterise_polygons(
        grid, [np.array([[1.0, 1.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0]])]
    )
    # The unit square [1, 2]^2 touches the cells around it along edges and corners.
    assert blocked[0:3, 0:3].all() and blocked.sum() == 9


@given(st.floats(0.0, 5.0), st.floats(0.0, 5.0), st.floats(0.05, 3.0))
@settings(max_examples=60, deadline=None)
def test_disc_blocking_keeps_free_cells_out_of_the_disc(px, py, r):
    """Every point of a free cell is at least r from the disc's centre, and every blocked cell
    has a point nearer than r."""
    grid = seeding.SearchGrid(np.zeros((10, 10), bool), (0.0, 0.0), (0.5, 0.5))
    blocked = seeding.block_discs(grid, [[px, py]], [r])
    x0, y0, x1, y1 = grid.cell_boxes()
    near = np.hypot(np.clip(px, x0, x1) - px, np.clip(py, y0, y1) - py)  # nearest point
    assert np.all(near[~blocked] >= r) and np.all(near[blocked] < r)


def test_admissible_radius_is_where_the_danger_passes_tau():
    """F_j(d) > tau exactly when d < r_j, on the paper's danger function."""
    p = PAPER["paper-exp1"]
    for tau in (0.0, 0.01, np.exp(-p.beta), 0.2, 0.5, 0.9):
        r = seeding.admissible_radius(tau, p.sources.d_min, p.sources.d_max, p.beta)
        assert np.all(p._source_danger(r + 1e-6) <= tau + 1e-9)
        assert np.all(p._source_danger(r - 1e-6) > tau)
        assert np.all(p._source_danger(r) <= tau + 1e-12)
    assert np.all(seeding.admissible_radius(1.0, p.sources.d_min, p.sources.d_max, p.beta) == 0)
    with pytest.raises(ValueError, match="tau"):
        seeding.admissible_radius(-0.5, p.sources.d_min, p.sources.d_max, p.beta)


def test_monotone_ordinates_take_the_first_crossing_and_refuse_going_back():
    poly = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, 0.0]])
    y = seeding.monotone_ordinates(poly, np.array([0.5, 1.0, 2.0, 3.5]))
    assert y == pytest.approx([0.0, 0.0, 2.0, 1.0])
    back = np.array([[0.0, 0.0], [2.0, 1.0], [1.0, 2.0], [4.0, 0.0]])
    assert seeding.monotone_ordinates(back, np.array([1.0, 3.0])) is None


# -- routes and seeds of the paper's problem ---------------------------------------------


@pytest.mark.parametrize("name", sorted(PAPER))
def test_paper_routes_are_feasible_and_distinct(name):
    """Every route of a paper scenario, read at the lines, has cr = 0; the capped routes keep
    their danger cap on the grid; no two routes are the same vector."""
    p = pp.load_scenario(pp.SCENARIO_DIR / f"{name}.toml")
    seeder = seeding.Seeder(p)
    X = seeder.encoded()
    assert len(seeder.routes) >= 4 and not seeder.notes
    ev = p.evaluate(X)
    assert np.all(ev.G == 0.0)
    assert len(np.unique(X.round(9), axis=0)) == len(X)
    kinds = [r.kind for r in seeder.routes]
    assert kinds[0] == "shortest" and any(k.startswith("danger") for k in kinds)
    for route in seeder.routes:  # through the grid's centres: out of the cap's discs
        if not route.kind.startswith("danger"):
            continue
        tau = float(route.kind.split("<=")[1])
        radii = seeding.admissible_radius(
            tau * (1 + 1e-6), p.sources.d_min, p.sources.d_max, p.beta
        )
        line = shapely.LineString(route.polyline)
        for at, r in zip(p.sources.positions, radii, strict=True):
            assert shapely.distance(line, shapely.Point(at)) >= r - 1e-6


def test_paper_route_sides_pass_the_source_on_the_side_named():
    p = PAPER["paper-exp1"]
    for route in seeding.Seeder(p).routes:
        if not route.kind.startswith("source"):
            continue
        _, j, side = route.kind.split()
        local = p.frame.to_local(route.polyline)
        sx, sy = p.sources_st[int(j)]
        y_at = np.interp(sx, local[:, 0], local[:, 1])
        assert (y_at < sy) if side == "right" else (y_at > sy)


def paper_path_exists(problem) -> bool:
    """Whether some choice of one row per line gives cr = 0: the rows each line can reach from
    S, line by line, through columns free over the rows a segment spans."""
    m, n = problem.m, problem.n_rows
    r0 = int(problem.rows_of(np.zeros(1))[0])
    free = ~problem.occupancy  # (m + 1 columns, rows)

    def spans_free(column, a, b):
        return free[column, min(a, b) : max(a, b) + 1].all()

    reach = {r0}
    for column in range(m):
        reach = {b for b in range(n) if any(spans_free(column, a, b) for a in reach)}
    return any(spans_free(m, a, r0) for a in reach)


@given(path_scenario_data(max_obstacles=4, max_sources=2))
@settings(max_examples=40, deadline=None)
def test_a_route_exists_exactly_when_a_feasible_path_does(data):
    """On random scenarios, the search finds a route iff the paper's model has a feasible path,
    and every route's vector is feasible."""
    try:
        p = pp.build_problem(data)
    except ValidationError:
        assume(False)
    seeder = seeding.Seeder(p)
    exists = paper_path_exists(p)
    assert (len(seeder.routes) > 0) == exists
    if exists:
        assert np.all(p.evaluate(seeder.encoded()).G == 0.0)
    else:
        assert seeder.notes and "random" in seeder.notes[0]


def test_seed_paths_shape_box_and_determinism():
    p = pp.load_scenario(pp.SCENARIO_DIR / "paper-exp1.toml")
    a = p.seed_paths(50, np.random.default_rng(3))
    b = p.seed_paths(50, np.random.default_rng(3))
    c = p.seed_paths(50, np.random.default_rng(4))
    assert a.shape == (50, p.n_var) and np.array_equal(a, b) and not np.array_equal(a, c)
    assert np.all(a >= p.xl) and np.all(a <= p.xu)
    routes = seeding.Seeder(p).encoded()
    assert np.array_equal(a[: len(routes)], routes)  # each route once, without noise
    assert np.array_equal(p.seed_paths(2, np.random.default_rng(0)), routes[:2])
    # Seeds beat uniform sampling by far at finding feasible paths.
    random = p.xl + np.random.default_rng(3).random((50, p.n_var)) * (p.xu - p.xl)
    assert p.evaluate(a).feasible.mean() > 0.3 > p.evaluate(random).feasible.mean()


def test_seed_paths_falls_back_to_uniform_samples_without_a_route():
    wall = {"vertices": [[40.0, -60.0], [45.0, -60.0], [45.0, 60.0], [40.0, 60.0]]}
    p = pp.build_problem({"start": [0.0, 0.0], "target": [100.0, 0.0], "obstacles": [wall]})
    X = p.seed_paths(200, np.random.default_rng(0))
    assert X.shape == (200, p.n_var) and np.all(X >= p.xl) and np.all(X <= p.xu)
    assert X.std(axis=0).min() > 20.0  # spread over the band, not around a route
    assert "uniformly random" in p.__dict__["_seeder"].notes[0]


@pytest.mark.parametrize("n", [0, -1, 2.5, True])
def test_seed_paths_refuses_a_bad_count(n):
    with pytest.raises(ValueError, match="n must be a positive integer"):
        PAPER["paper-exp1"].seed_paths(n, np.random.default_rng(0))


# -- a world given as plain data (the World interface) --------------------------------------


def raster_world(occupied, start, target, sources=((5.0, 5.0, 1.0, 2.0),), beta=3.0):
    occupied = np.asarray(occupied, bool)
    rows, cols = occupied.shape
    sources = pp.DangerSources(
        np.array([s[:2] for s in sources], float).reshape(-1, 2),
        np.array([s[2] for s in sources], float),
        np.array([s[3] for s in sources], float),
    )
    return pp.World(
        start,
        target,
        (0.0, 0.0, float(cols), float(rows)),
        raster=pp.Raster(occupied, (0.0, 0.0), 1.0),
        sources=sources,
        beta=beta,
    )


def waypoint_problem(world, k):
    xmin, ymin, xmax, ymax = world.bounds
    return SimpleNamespace(
        world=world,
        encoding="waypoints",
        n_var=2 * k,
        name="plain",
        xl=np.tile([xmin, ymin], k),
        xu=np.tile([xmax, ymax], k),
    )


def points_free(occupied, polyline, step=0.01):
    """Whether densely spaced points of the polyline all lie in free cells."""
    rows, cols = occupied.shape
    for a, b in zip(polyline[:-1], polyline[1:], strict=True):
        t = np.linspace(0.0, 1.0, max(2, int(np.hypot(*(b - a)) / step)))[:, None]
        pts = a + t * (b - a)
        c = np.clip(np.floor(pts[:, 0]).astype(int), 0, cols - 1)
        r = np.clip(np.floor(pts[:, 1]).astype(int), 0, rows - 1)
        if occupied[r, c].any():
            return False
    return True


def test_raster_world_routes_avoid_blocked_cells_and_go_round_a_wall():
    occupied = np.zeros((10, 10), bool)
    occupied[2:10, 4] = True  # a wall from the top, open at the bottom
    world = raster_world(occupied, (1.5, 8.5), (8.5, 8.5), sources=((6.0, 1.0, 0.5, 1.5),))
    problem = waypoint_problem(world, 4)
    seeder = seeding.Seeder(problem)
    assert seeder.routes, seeder.notes
    for route in seeder.routes:
        assert points_free(occupied, route.polyline)
        assert world.exact_feasible(route.polyline[None])[0]
        assert route.polyline[:, 1].min() < 2.0  # under the wall
    X = seeder.sample(12, np.random.default_rng(1))
    assert X.shape == (12, 8) and np.all((X >= problem.xl) & (X <= problem.xu))
    # Without an encode on the problem, a pulled route becomes K points evenly spaced along it.
    first = seeding.string_pull(seeder.routes[0].polyline, world.segments_free)
    assert np.allclose(X[0].reshape(4, 2), seeding._resample(first, 4))


def test_world_encode_is_used_when_the_problem_is_planar():
    world = raster_world(np.zeros((6, 6), bool), (0.5, 0.5), (5.5, 5.5), sources=())
    problem = waypoint_problem(world, 2)
    calls = []

    def encode(polylines):
        calls.append(len(polylines))
        return np.full((len(polylines), 4), 3.0), np.ones(len(polylines), bool)

    problem.encode = encode
    problem.to_world = lambda X: np.asarray(X, float).reshape(len(X), -1, 2)
    assert isinstance(problem, Planar)
    X = seeding.Seeder(problem).sample(3, np.random.default_rng(0))
    assert calls == [1] and np.all(X[0] == 3.0)


@given(
    st.lists(st.floats(-1.0, 6.0), min_size=4, max_size=4),
    st.sampled_from([(0.5, 0.5), (1.0, 0.25)]),
    st.booleans(),
)
@settings(max_examples=80, deadline=None)
def test_segment_blocking_equals_exact_intersection(ends, cell, vertical):
    """The cells a segment blocks are the closed cells shapely finds it meets, and only cells
    it touches up to rounding besides (the blocking errs on the blocked side)."""
    ax, ay, bx, by = (round(v, 6) for v in ends)  # no lengths that GEOS divides by as zero
    if vertical:
        bx = ax
    grid = seeding.SearchGrid(np.zeros((12, 10), bool), (0.0, 0.0), cell)
    got = seeding.block_segments(grid, [[ax, ay]], [[bx, by]])
    x0, y0, x1, y1 = grid.cell_boxes()
    boxes = shapely.box(x0, y0, x1, y1)
    line = (
        shapely.LineString([(ax, ay), (bx, by)]) if (ax, ay) != (bx, by) else shapely.Point(ax, ay)
    )
    exact = shapely.intersects(boxes, line)
    assert np.all(got[exact])
    assert np.all(shapely.distance(boxes[got & ~exact], line) <= 1e-8)


def test_admissible_radius_agrees_with_the_world():
    p = PAPER["paper-exp2"]
    s = p.world.sources
    for tau in (0.0, 0.01, np.exp(-p.beta), 0.3, 0.999, 1.0, 2.0):
        assert np.allclose(
            seeding.admissible_radius(tau, s.d_min, s.d_max, p.beta), p.world.danger_radius(tau)
        )


@given(
    hnp.arrays(np.bool_, (8, 8), elements=st.sampled_from([False, False, False, True])),
    st.integers(0, 63),
    st.integers(0, 63),
)
@settings(max_examples=40, deadline=None)
def test_routes_on_a_raster_world_are_exactly_feasible_and_pulling_keeps_them_so(occ, a, b):
    """On random 8 x 8 rasters, every route is feasible by the world's exact rule, and string
    pulling keeps it feasible with no more vertices and no greater length."""
    occ = occ.copy()
    s, t = divmod(a, 8), divmod(b, 8)
    assume(s != t)
    occ[s] = occ[t] = False
    world = raster_world(
        occ, (s[1] + 0.5, s[0] + 0.5), (t[1] + 0.5, t[0] + 0.5), sources=((4.0, 4.0, 0.5, 1.5),)
    )
    for route in seeding.find_routes(seeding.search_of(waypoint_problem(world, 3))):
        assert world.exact_feasible(route.polyline[None])[0]
        pulled = seeding.string_pull(route.polyline, world.segments_free)
        assert world.exact_feasible(pulled[None])[0] and len(pulled) <= len(route.polyline)
        (pulled_length,), _ = world.objectives(pulled[None])
        (route_length,), _ = world.objectives(route.polyline[None])
        assert pulled_length <= route_length + 1e-9


def test_routes_stay_inside_bounds_set_within_the_map():
    """Bounds just inside the raster's edge keep the border cells usable by their centres, and
    every route stays inside the bounds."""
    occupied = np.zeros((6, 6), bool)
    occupied[1:6, 2] = True  # a wall from the top edge down to row 1
    world = raster_world(occupied, (0.5, 5.5), (5.5, 5.5), sources=())
    inner = pp.World(world.start, world.target, (0.01, 0.01, 5.99, 5.99), raster=world.raster)
    routes = seeding.find_routes(seeding.search_of(waypoint_problem(inner, 2)))
    assert routes and routes[0].polyline[:, 1].min() == pytest.approx(0.5)  # through row 0
    for route in routes:
        assert inner.exact_feasible(route.polyline[None])[0]
