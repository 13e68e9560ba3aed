"""The danger sweep's geometry against independent references on tiny worlds.

Exact geometry comes from shapely (line of sight, distances); shortest paths
from brute-force visibility graphs over every candidate vertex, with
shapely's line of sight and scipy's Dijkstra.
"""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

import pathbench

ROOT = Path(__file__).resolve().parents[1]
REGISTRY = pathbench.get_registry(ROOT)
sweep = sys.modules[
    REGISTRY.entry("algorithm", "danger-sweep").factory.__module__.rsplit(".", 1)[0]
]

TOL = 1e-9


# -- independent references ---------------------------------------------------


def shapely_free(bounds, blocked, pinches=()) -> callable:
    """Line of sight by shapely: inside ``bounds``, not into ``blocked``'s interior, no pinch.

    The outside of ``bounds`` is blocked: a frame polygon around them is united with ``blocked``,
    so an edge of ``blocked`` lying on the bounds is interior.
    """
    box = shapely.box(*bounds)
    xmin, ymin, xmax, ymax = bounds
    frame = shapely.difference(shapely.box(xmin - 1, ymin - 1, xmax + 1, ymax + 1), box)
    blocked = frame if blocked is None else shapely.union(blocked, frame)
    pinch = shapely.MultiPoint(list(pinches)) if len(pinches) else None

    def free(a, b) -> bool:
        line = shapely.LineString([a, b]) if np.any(a != b) else shapely.Point(a)
        if not shapely.covers(box, line):
            return False
        if blocked is not None and not blocked.is_empty:
            if shapely.relate_pattern(line, blocked, "T********"):
                return False
        return pinch is None or not shapely.intersects(line, pinch)

    return free


def brute_shortest(start, target, candidates, free) -> float:
    """Length of the shortest path through ``candidates`` (any subset, any order) by Dijkstra."""
    nodes = np.vstack([start, target, np.asarray(candidates, float).reshape(-1, 2)])
    rows, cols, w = [], [], []
    for i, j in itertools.combinations(range(len(nodes)), 2):
        if free(nodes[i], nodes[j]):
            rows.append(i)
            cols.append(j)
            w.append(float(np.hypot(*(nodes[j] - nodes[i]))))
    graph = coo_matrix((w, (rows, cols)), shape=(len(nodes), len(nodes))).tocsr()
    return float(dijkstra(graph, directed=False, indices=0)[1])


def path_length(path) -> float:
    return float(np.hypot(*np.diff(np.asarray(path), axis=0).T).sum())


def reference_danger(path, positions, d_min, d_max, beta) -> float:
    """docs/model.md's danger degree with distances from shapely."""
    line = shapely.LineString(path)
    out = 0.0
    for p, lo, hi in zip(positions, d_min, d_max, strict=True):
        d = shapely.distance(shapely.Point(p), line)
        f = 1.0 if d <= lo else 0.0 if d >= hi else float(np.exp(-beta * (d - lo) / (hi - lo)))
        out = max(out, f)
    return out


# -- danger levels and radii ----------------------------------------------------


@settings(max_examples=200)
@given(
    st.floats(0.1, 20.0),
    st.floats(0.0, 50.0),
    st.floats(0.01, 50.0),
    st.floats(0.0, 1.0),
    st.floats(0.0, 120.0),
)
def test_admissible_radius_separates_the_danger_cap(d_min, width, beta, tau, d):
    """F(d) > tau exactly when d < r(tau), for every cap and distance."""
    d_max = d_min + width + 1e-3
    r = float(sweep.admissible_radii(tau, [d_min], [d_max], beta)[0])
    f = 1.0 if d <= d_min else 0.0 if d >= d_max else np.exp(-beta * (d - d_min) / (d_max - d_min))
    # Away from the boundary itself (rounding of the inverse), the two tests agree.
    assume(abs(d - r) > 1e-9 * max(1.0, r))
    assert (f > tau) == (d < r)


def test_danger_levels_span_the_graded_range():
    caps = sweep.danger_levels(3.0, 10)
    assert caps[0] == 0.0 and caps[1] == np.exp(-3.0) and caps[-1] == 1.0 and len(caps) == 14
    assert np.all(np.diff(caps) > 0)
    radii = [sweep.admissible_radii(t, [5.0], [15.0], 3.0)[0] for t in caps]
    assert radii[0] == radii[1] == 15.0 and radii[-1] == 0.0
    assert 5.0 < radii[-2] < 5.0 + 1e-8  # the limit d_min, approached from above
    assert np.all(np.diff(radii[1:-1]) < 0)


# -- polygon worlds -----------------------------------------------------------


@st.composite
def polygon_worlds(draw):
    """Up to three rectangles and triangles and two octagons in a 10 x 10 box, S and T free."""
    polys = []
    for _ in range(draw(st.integers(1, 3))):
        x, y = draw(st.integers(1, 7)), draw(st.integers(1, 7))
        w, h = draw(st.integers(1, 3)), draw(st.integers(1, 3))
        if draw(st.booleans()):
            polys.append(np.array([[x, y], [x + w, y], [x + w, y + h], [x, y + h]], float))
        else:
            polys.append(
                np.array([[x, y], [x + w, y], [x + draw(st.integers(0, w)), y + h]], float)
            )
    for _ in range(draw(st.integers(0, 2))):  # discs as octagons, overlapping the rest at will
        centre = [draw(st.floats(1.0, 9.0)), draw(st.floats(1.0, 9.0))]
        polys += sweep.circumscribed_polygons([centre], [draw(st.floats(0.3, 2.0))], 8)
    start = np.array([draw(st.floats(0.0, 10.0)), draw(st.floats(0.0, 10.0))])
    target = np.array([draw(st.floats(0.0, 10.0)), draw(st.floats(0.0, 10.0))])
    union = shapely.unary_union([shapely.Polygon(p) for p in polys])
    for p in (start, target):
        assume(not shapely.covers(union, shapely.Point(p)))
    return (0.0, 0.0, 10.0, 10.0), polys, start, target


@settings(max_examples=60, deadline=None)
@given(polygon_worlds())
def test_visibility_graph_path_is_the_brute_force_shortest(world):
    """The reduced visibility graph finds a free path as short as the full one (every vertex)."""
    bounds, polys, start, target = world
    union = shapely.unary_union([shapely.Polygon(p) for p in polys])
    free = shapely_free(bounds, union)
    vertices = np.unique(np.concatenate(polys), axis=0)
    expected = brute_shortest(start, target, vertices, free)
    path = sweep.shortest_path(start, target, bounds, polys)
    if not np.isfinite(expected):
        assert path is None
        return
    assert path is not None
    assert all(free(a, b) for a, b in itertools.pairwise(path))
    assert path_length(path) == pytest.approx(expected, rel=TOL, abs=TOL)


@pytest.mark.parametrize("sides", [8, 32, 64])
def test_disc_path_lies_between_the_exact_bounds(sides):
    """Around a disc, the polygon path is no shorter than the exact one and no longer than the
    exact one around the disc of radius r / cos(pi / sides)."""

    def exact(r, d=3.0):  # S = (-d, 0), T = (d, 0), disc of radius r at the origin
        return 2 * np.sqrt(d * d - r * r) + 2 * r * (np.pi / 2 - np.arccos(r / d))

    r = 1.0
    discs = sweep.circumscribed_polygons([[0.0, 0.0]], [r], sides)
    path = sweep.shortest_path([-3.0, 0.0], [3.0, 0.0], (-5, -5, 5, 5), discs)
    length = path_length(path)
    assert exact(r) - TOL <= length <= exact(r / np.cos(np.pi / sides)) + TOL
    line = shapely.LineString(path)
    assert shapely.distance(shapely.Point(0, 0), line) >= r - TOL


def test_polygon_sweep_front_is_exactly_evaluated_feasible_and_non_dominated():
    """Every front path is free by shapely, its (length, danger) recomputed by shapely agree, and
    the front's ends are the shortest path (cap 1) and the shortest path of danger 0."""
    obstacles = (np.array([[4.0, -3.0], [6.0, -3.0], [6.0, 3.0], [4.0, 3.0]]),)
    positions = np.array([[3.0, 2.5], [7.0, -3.5]])
    d_min, d_max, beta = np.array([0.5, 0.8]), np.array([2.0, 2.5]), 3.0
    world = sweep.PlainWorld(
        np.array([0.0, 0.0]),
        np.array([10.0, 0.0]),
        (-1.0, -6.0, 11.0, 6.0),
        obstacles,
        None,
        positions,
        d_min,
        d_max,
        beta,
    )
    front = sweep.free_path_front(world, levels=12, sides=32)
    assert len(front.paths) >= 3
    union = shapely.unary_union([shapely.Polygon(p) for p in obstacles])
    free = shapely_free(world.bounds, union)
    for path, (length, danger) in zip(front.paths, front.F, strict=True):
        assert all(free(a, b) for a, b in itertools.pairwise(path))
        assert length == pytest.approx(path_length(path), rel=1e-12)
        assert danger == pytest.approx(
            reference_danger(path, positions, d_min, d_max, beta), abs=1e-9
        )
    assert pathbench.dominance.non_dominated(front.F).all()
    shortest = sweep.shortest_path(world.start, world.target, world.bounds, obstacles)
    assert front.F[0, 0] == pytest.approx(path_length(shortest), rel=1e-12)
    assert front.F[-1, 1] == 0.0


# -- rasters ------------------------------------------------------------------


def raster_geometry(occupied, origin=(0.0, 0.0), res=1.0):
    """The blocked union of a raster's cells and its diagonal-contact corners, by shapely."""
    rows, cols = occupied.shape
    x0, y0 = origin
    boxes = [
        shapely.box(x0 + c * res, y0 + r * res, x0 + (c + 1) * res, y0 + (r + 1) * res)
        for r, c in zip(*np.nonzero(occupied), strict=True)
    ]
    blocked = shapely.unary_union(boxes) if boxes else None
    padded = np.pad(occupied, 1, constant_values=True)
    pinches = []
    for i in range(rows + 1):
        for j in range(cols + 1):
            bl, br, tl, tr = padded[i, j], padded[i, j + 1], padded[i + 1, j], padded[i + 1, j + 1]
            if (bl and tr and not br and not tl) or (br and tl and not bl and not tr):
                pinches.append((x0 + j * res, y0 + i * res))
    bounds = (x0, y0, x0 + cols * res, y0 + rows * res)
    return bounds, blocked, pinches


rasters = st.integers(3, 6).flatmap(
    lambda n: st.lists(st.booleans(), min_size=n * n, max_size=n * n).map(
        lambda v: np.array(v, dtype=bool).reshape(n, n)
    )
)
# Multiples of 1/8: exact in binary, so segments along grid lines and through corners are exact
# for both implementations (below the tolerance of 1e-9 cells they may differ, by design).
coordinates = st.integers(0, 48).map(lambda k: k / 8.0)


@settings(max_examples=200, deadline=None)
@given(
    rasters,
    st.lists(
        st.tuples(coordinates, coordinates, coordinates, coordinates), min_size=1, max_size=12
    ),
)
def test_raster_line_of_sight_matches_shapely(occupied, segments):
    """segments_free agrees with shapely on every segment: not into the blocked interior, not
    through a diagonal contact, inside the raster."""
    planner = sweep.RasterPlanner(occupied, (0.0, 0.0), 1.0)
    bounds, blocked, pinches = raster_geometry(occupied)
    free = shapely_free(bounds, blocked, pinches)
    seg = np.array(segments, dtype=float)
    a, b = seg[:, :2], seg[:, 2:]
    got = planner.segments_free(a, b)
    expected = [free(p, q) for p, q in zip(a, b, strict=True)]
    assert got.tolist() == expected


def test_raster_line_of_sight_respects_discs():
    planner = sweep.RasterPlanner(np.zeros((4, 4), bool), (0.0, 0.0), 1.0)
    a, b = np.array([[0.0, 2.0], [0.0, 3.0]]), np.array([[4.0, 2.0], [4.0, 3.0]])
    assert planner.segments_free(a, b, [[2.0, 2.0]], [0.9]).tolist() == [False, True]


@settings(max_examples=40, deadline=None)
@given(rasters, st.data())
def test_raster_path_is_free_and_close_to_the_any_angle_optimum(occupied, data):
    """The raster path is free by shapely and at most 10 % longer than the brute-force any-angle
    shortest path (the visibility graph over every grid corner)."""
    rows, cols = occupied.shape
    free_cells = np.argwhere(~occupied)
    assume(len(free_cells) >= 2)
    i, j = data.draw(
        st.lists(st.integers(0, len(free_cells) - 1), min_size=2, max_size=2, unique=True)
    )
    (r0, c0), (r1, c1) = free_cells[i], free_cells[j]
    start, target = np.array([c0 + 0.5, r0 + 0.5]), np.array([c1 + 0.5, r1 + 0.5])
    bounds, blocked, pinches = raster_geometry(occupied)
    free = shapely_free(bounds, blocked, pinches)
    corners = np.array([(x, y) for x in range(cols + 1) for y in range(rows + 1)], float)
    expected = brute_shortest(start, target, corners, free)
    path = sweep.RasterPlanner(occupied, (0.0, 0.0), 1.0).shortest_path(start, target)
    if not np.isfinite(expected):
        assert path is None
        return
    assert path is not None
    assert all(free(a, b) for a, b in itertools.pairwise(path))
    assert expected - TOL <= path_length(path) <= 1.10 * expected + TOL


def test_raster_search_keeps_off_the_edge_past_a_border_wall():
    """A wall on the bottom edge of a corridor map: the segment along the outer edge past it is
    not in line of sight (the outside is blocked), and the search goes over the wall, not along
    the edge; shapely with a frame around the map agrees on both."""
    occ = np.zeros((3, 6), dtype=bool)
    occ[0, 1:5] = True  # wall cells [1, 5] x [0, 1] on the bottom edge
    occ[2, 1:5] = True  # and on the top edge: the free corridor is the middle row
    planner = sweep.RasterPlanner(occ, (0.0, 0.0), 1.0)
    bounds, blocked, pinches = raster_geometry(occ)
    free = shapely_free(bounds, blocked, pinches)
    a = np.array([[1.0, 0.0], [1.0, 1.0], [0.0, 0.0], [0.0, 3.0]])
    b = np.array([[5.0, 0.0], [5.0, 1.0], [0.0, 3.0], [1.0, 3.0]])
    got = planner.segments_free(a, b)
    assert got.tolist() == [free(p, q) for p, q in zip(a, b, strict=True)]
    assert got.tolist() == [False, True, True, True]
    path = planner.shortest_path([0.5, 0.5], [5.5, 0.5])
    assert path is not None and all(free(p, q) for p, q in zip(path[:-1], path[1:], strict=True))
    assert np.hypot(*np.diff(path, axis=0).T).sum() == pytest.approx(2 * np.hypot(0.5, 0.5) + 4)


def test_visibility_keeps_off_the_bounds_past_an_obstacle_on_them():
    """An obstacle standing on the bottom of the bounds: the shortest path between two points on
    that edge goes over it, not along the edge under it (the outside of the bounds is blocked)."""
    square = np.array([[2.0, 0.0], [5.0, 0.0], [5.0, 2.0], [2.0, 2.0]])
    path = sweep.shortest_path([0.0, 0.0], [7.0, 0.0], (0.0, 0.0, 7.0, 4.0), [square])
    assert path is not None
    assert np.hypot(*np.diff(path, axis=0).T).sum() == pytest.approx(2 * np.hypot(2, 2) + 3)
    free = shapely_free((0.0, 0.0, 7.0, 4.0), shapely.Polygon(square))
    assert all(free(p, q) for p, q in zip(path[:-1], path[1:], strict=True))
    assert not free(np.array([0.0, 0.0]), np.array([7.0, 0.0]))


def test_polygon_check_forgives_rounding_at_a_corner_but_not_a_cut():
    """A segment through the point where two cells meet corner to corner touches both only
    there; on these rounded coordinates shapely sees it enter one by about 1e-16. With a depth
    tolerance the check lets it pass; one moved 1e-6 into a cell is still refused."""
    w, h, x0, y0 = 0.3087249982930846, 0.3870144847575537, 4.263414216486129, 1.0109540006805924
    cx, cy = x0 + w, y0 + h
    lower_right = np.array([[cx, cy - h], [cx + w, cy - h], [cx + w, cy], [cx, cy]])
    upper_left = np.array([[cx - w, cy], [cx, cy], [cx, cy + h], [cx - w, cy + h]])
    bounds = (0.0, 0.0, 10.0, 10.0)
    path = np.array([[cx - 3 * w, cy - 3 * h], [cx + 2 * w, cy + 2 * h]])
    cells = [lower_right, upper_left]
    assert not sweep.polygon_checker(bounds, cells)(path)  # the rounding this test is about
    assert sweep.polygon_checker(bounds, cells, 1e-11)(path)
    assert not sweep.polygon_checker(bounds, cells, 1e-11)(path + [1e-6, -1e-6])


@pytest.mark.slow
def test_lines_sweep_on_a_room_map_is_feasible_and_beats_the_lattice():
    """The suite's room instance (maps-1) in the lines encoding: its grid's occupied cells
    form staircases whose lowered corners once made every planned path graze a cell by 1e-8
    (refused, so the front was empty). Now the front is non-empty, feasible by the grid rule
    and not dominated by the suite's stored lattice front (it dominates it: the lattice's
    ordinates are the rows' centres)."""
    import json

    instance = ROOT / "problems/path_planning/suites/pathbench-v1/instances/maps-1.toml"
    problem = pathbench.load_problem(str(instance), encoding="lines")
    result = REGISTRY.load_algorithm("danger-sweep", levels=0, sides=8).run(problem, seed=0)
    assert len(result.F) >= 1 and result.info["rejected"] == 0
    assert np.all(problem.evaluate(result.X).feasible) and np.all(problem.exact_check(result.X))
    stored = json.loads((instance.parents[1] / "fronts" / "maps-1.lines.json").read_text())
    lattice = np.asarray(stored["F"], float)
    dominated = np.all(lattice[:, None] <= result.F[None], axis=2) & np.any(
        lattice[:, None] < result.F[None], axis=2
    )
    assert not dominated.any()
    assert result.F[:, 0].min() < lattice[:, 0].min()


# -- discs on rasters: exact, against a fine grid -------------------------------------------


def fine_grid_connects(occupied, start, target, centres, radii, split: int = 5) -> bool:
    """Whether S and T are joined in the free cells minus the closed discs, on a grid of
    ``split`` x ``split`` sub-cells per cell (a sub-cell is open when its closed square lies in a
    free cell and meets no closed disc; open sub-cells sharing an edge are joined). A join
    proves a path keeping off every closed disc exists (centres joined across shared edges)."""
    from collections import deque

    rows, cols = occupied.shape
    sub = 1.0 / split
    open_ = np.repeat(np.repeat(~occupied, split, 0), split, 1)
    lo = np.arange(rows * split) * sub, np.arange(cols * split) * sub
    for (cx, cy), r in zip(centres, radii, strict=True):
        dy = np.maximum(np.maximum(lo[0] - cy, 0.0), cy - (lo[0] + sub))
        dx = np.maximum(np.maximum(lo[1] - cx, 0.0), cx - (lo[1] + sub))
        open_ &= ~(dy[:, None] ** 2 + dx[None, :] ** 2 <= r * r)
    a = (int(start[1] // sub), int(start[0] // sub))
    b = (int(target[1] // sub), int(target[0] // sub))
    if not (open_[a] and open_[b]):
        return False
    seen = {a}
    queue = deque([a])
    while queue:
        i, j = queue.popleft()
        if (i, j) == b:
            return True
        for u, v in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
            if (
                0 <= u < rows * split
                and 0 <= v < cols * split
                and open_[u, v]
                and (u, v) not in seen
            ):
                seen.add((u, v))
                queue.append((u, v))
    return False


@settings(max_examples=60, deadline=None)
@given(
    st.integers(4, 7).flatmap(
        lambda n: st.lists(st.booleans(), min_size=n * n, max_size=n * n).map(
            lambda v: (
                np.array(v, dtype=bool).reshape(n, n) & (np.arange(n * n) % 3 == 0).reshape(n, n)
            )
        )
    ),
    st.data(),
)
def test_raster_search_passes_every_gap_a_fine_grid_finds(occupied, data):
    """With one or two discs, where a fine sub-cell grid joins S and T around the closed discs,
    the raster search finds a path, and every path it returns keeps off the open discs and the
    blocked cells (exact distances, shapely's line of sight)."""
    rows, cols = occupied.shape
    free_cells = np.argwhere(~occupied)
    assume(len(free_cells) >= 2)
    i, j = data.draw(
        st.lists(st.integers(0, len(free_cells) - 1), min_size=2, max_size=2, unique=True)
    )
    (r0, c0), (r1, c1) = free_cells[i], free_cells[j]
    start, target = np.array([c0 + 0.5, r0 + 0.5]), np.array([c1 + 0.5, r1 + 0.5])
    count = data.draw(st.integers(1, 2))
    centres = np.array(
        [[data.draw(st.floats(0.0, cols)), data.draw(st.floats(0.0, rows))] for _ in range(count)]
    )
    radii = np.array([data.draw(st.floats(0.2, 1.6)) for _ in range(count)])
    path = sweep.RasterPlanner(occupied, (0.0, 0.0), 1.0, sides=32).shortest_path(
        start, target, centres, radii
    )
    if fine_grid_connects(occupied, start, target, centres, radii):
        assert path is not None
    if path is None:
        return
    bounds, blocked, pinches = raster_geometry(occupied)
    free = shapely_free(bounds, blocked, pinches)
    assert all(free(a, b) for a, b in itertools.pairwise(path))
    for a, b in itertools.pairwise(path):
        line = shapely.LineString([a, b])
        for c, r in zip(centres, radii, strict=True):
            assert line.distance(shapely.Point(c)) >= r - 1e-9


def test_raster_search_threads_a_gap_narrower_than_a_cell():
    """A disc leaving 0.3 cells between itself and a wall: the only way through is found (the
    old rule, closing every cell that meets the disc, shut it)."""
    occupied = np.zeros((5, 7), dtype=bool)
    occupied[3:, :] = True  # a corridor of rows 0 .. 2
    centre, radius = np.array([3.5, 1.2]), 1.5  # 0.3 below the wall at y = 3, 0 .. 1.2 free below
    planner = sweep.RasterPlanner(occupied, (0.0, 0.0), 1.0)
    path = planner.shortest_path([0.5, 1.5], [6.5, 1.5], [centre], [radius])
    assert path is not None
    assert all(
        shapely.LineString([a, b]).distance(shapely.Point(centre)) >= radius - 1e-12
        for a, b in itertools.pairwise(path)
    )
    assert planner.segments_free(path[:-1], path[1:], [centre], [radius]).all()


@settings(max_examples=40, deadline=None)
@given(st.integers(3, 40), st.floats(0.5, 3.0), st.integers(1, 6))
def test_reduce_vertices_keeps_a_polygon_path_off_its_disc(sides, radius, k):
    """A path round a disc along its circumscribed polygon, brought to k inner vertices by drops
    and merges, keeps off the disc (exact distance), runs from S to T and is no shorter than the
    exact shortest path round the disc (two tangents and an arc)."""
    centre = np.zeros(2)
    start, target = np.array([-3.0 * radius, 0.0]), np.array([3.0 * radius, 0.0])
    half = np.linspace(np.pi, 0.0, sides + 1)  # the upper half of the polygon
    outer = radius / np.cos(np.pi / (2 * sides)) * (1 + 1e-12)
    mids = (half[:-1] + half[1:]) / 2
    arc = np.column_stack([np.cos(mids), np.sin(mids)]) * outer
    path = np.vstack(
        [start, [-radius * (1 + 1e-12), 0.0]] + list(arc) + [[radius * (1 + 1e-12), 0.0], target]
    )

    def free(a, b):
        return np.ones(len(a), dtype=bool)

    test = sweep.simplify.disc_free(free, [centre], [radius])
    assert test(path[:-1], path[1:]).all()
    reduced = sweep.simplify.reduce_vertices(path, k, test)
    assert reduced is not None and len(reduced) - 2 <= k
    assert np.array_equal(reduced[0], start) and np.array_equal(reduced[-1], target)
    assert test(reduced[:-1], reduced[1:]).all()
    for a, b in itertools.pairwise(reduced):
        assert shapely.LineString([a, b]).distance(shapely.Point(centre)) >= radius - 1e-9
    shortest = radius * (2.0 * np.sqrt(8.0) + np.pi - 2.0 * np.arccos(1.0 / 3.0))
    assert path_length(reduced) >= shortest - 1e-9
