"""The world model's polyline evaluator against shapely's exact geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import example, given, settings
from hypothesis import strategies as st
from strategies import (
    lattice_polylines,
    occupancy_rasters,
    path_planning,
    polygon_worlds,
    polylines,
)

world_module = path_planning("world")
POINT_PENALTY = world_module.POINT_PENALTY
DangerSources = world_module.DangerSources
Raster = world_module.Raster
World = world_module.World
polyline_length_danger = world_module.polyline_length_danger
source_danger = world_module.source_danger

# -- length and danger ---------------------------------------------------------------


@settings(max_examples=80, deadline=None)
@given(lines=polylines(), data=st.data())
def test_length_and_danger_match_shapely(lines, data):
    """Length is shapely's length; danger is max_j F_j of shapely's point-to-line distance."""
    k = data.draw(st.integers(0, 3))
    positions = np.array(
        [[data.draw(st.floats(-60, 60)), data.draw(st.floats(-60, 60))] for _ in range(k)]
    ).reshape(-1, 2)
    d_min = np.array([data.draw(st.floats(0.0, 10.0)) for _ in range(k)])
    d_max = d_min + np.array([data.draw(st.floats(0.1, 20.0)) for _ in range(k)])
    beta = data.draw(st.floats(0.1, 10.0))
    length, danger = polyline_length_danger(lines, positions, d_min, d_max, beta)
    geoms = shapely.linestrings(lines)
    np.testing.assert_allclose(length, shapely.length(geoms), rtol=1e-12, atol=1e-12)
    expected = np.zeros(len(lines))
    for j in range(k):
        d = shapely.distance(geoms, shapely.points(positions[j]))
        # Compare away from the two thresholds, where F_j is discontinuous or kinked.
        f = source_danger(d[:, None], d_min[j : j + 1], d_max[j : j + 1], beta)[:, 0]
        expected = np.maximum(expected, f)
    near_jump = np.zeros(len(lines), dtype=bool)
    for j in range(k):
        d = shapely.distance(geoms, shapely.points(positions[j]))
        near_jump |= np.abs(d - d_max[j]) < 1e-9
    np.testing.assert_allclose(danger[~near_jump], expected[~near_jump], rtol=1e-9, atol=1e-12)


def test_danger_of_a_zero_length_segment_is_the_distance_to_the_point():
    points = np.array([[[0.0, 0.0], [0.0, 0.0], [10.0, 0.0]]])
    _, danger = polyline_length_danger(points, [[-4.0, 3.0]], [1.0], [9.0], 2.0)
    assert danger[0] == pytest.approx(math.exp(-2.0 * (5.0 - 1.0) / 8.0), rel=1e-14)
    _, none = polyline_length_danger(points, np.zeros((0, 2)), [], [], 2.0)
    assert none.tolist() == [0.0]


@given(tau=st.floats(-0.5, 1.5), d=st.floats(0.0, 40.0), beta=st.floats(0.1, 8.0))
def test_danger_radius_is_the_exact_threshold(tau, d, beta):
    """F_j(d) > tau exactly when d < r_j (tested away from float ties at r_j)."""
    world = World(
        (0, 0),
        (1, 0),
        (-50, -50, 50, 50),
        beta=beta,
        sources=DangerSources(np.array([[0.0, 0.0]]), np.array([5.0]), np.array([15.0])),
    )
    r = world.danger_radius(tau)[0]
    if abs(d - r) > 1e-9:
        f = source_danger(np.array([[d]]), world.sources.d_min, world.sources.d_max, beta)[0, 0]
        assert (f > tau) == (d < r)
    assert world.danger_breakpoints().tolist() == pytest.approx([0.0, math.exp(-beta), 1.0])


# -- polygons ------------------------------------------------------------------------


# A segment running into a vertex at 7e-5 rad from one of its edges: it lies within the
# tolerance (4e-8) of that edge's line over 5.6e-4 of its length, which counts as on the edge.
_SHALLOW = np.array(
    [
        [-2.098621246562713, 13.352650615011566],
        [-22.87499548132849, 4.541634134302109],
        [-24.373168995422702, -11.018113939397214],
        [-3.51031280726158, -23.396179099989592],
        [12.15625, -4.875000000000004],
    ]
)


@settings(max_examples=60, deadline=None)
@given(case=polygon_worlds())
@example(
    case=(
        World((-20, -20), (20, 20), (-20, -20, 20, 20), polygons=[_SHALLOW]),
        np.array([[[0.0, 0.0], [-42.9375, 0.0], _SHALLOW[3]]]),
    )
)
def test_polygon_blocked_length_matches_shapely(case):
    """Blocked length = length inside the obstacles (disjoint, convex or not) plus length outside
    the bounds, up to the tolerance band; feasible iff the polyline meets no obstacle's interior
    and stays in bounds. (Overlapping and touching obstacles are tested by hand below: GEOS is
    not robust there.)

    Error analysis: points within ``world.tolerance`` of an edge of an obstacle's convex parts
    (its boundary, or an inner edge of its triangulation) count as on it, so the blocked length
    lies between the exact length inside minus the length of the segment within that band, and
    the exact length. A segment meeting an edge at angle theta loses up to tolerance / sin(theta)
    there: no fixed tolerance bounds it, the band does. Beyond the band only float round-off is
    left: a few ulps of the coordinates per clip, below 1e-12 of the world's scale; 1e-9 of the
    scale is allowed (shapely's own overlay rounds too).
    """
    world, lines = case
    geoms = shapely.linestrings(lines)
    union = shapely.union_all(world.shapely_polygons)
    box = shapely.box(*world.bounds)
    # Segment by segment (a path may run over the same ground twice), obstacle by obstacle
    # (they are disjoint): inside means in it and not on its boundary.
    segs = shapely.linestrings(np.stack([lines[:, :-1], lines[:, 1:]], axis=2))
    inner = sum(
        shapely.length(shapely.intersection(segs, p))
        - shapely.length(shapely.intersection(segs, shapely.boundary(p)))
        for p in world.shapely_polygons
    )
    out = shapely.length(segs) - shapely.length(shapely.intersection(segs, box))
    expected = (inner + out).sum(axis=1)
    # A zero-length segment strictly inside an obstacle (or out of bounds) costs the penalty.
    a, b = lines[:, :-1], lines[:, 1:]
    still = np.all(a == b, axis=2)
    points = shapely.points(a)
    inside = shapely.contains_properly(union, points)
    point_hits = (still & inside).sum(axis=1) + (still & ~shapely.covers(box, points)).sum(axis=1)
    blocked = world.blocked_length(lines)
    # The band: the segments' length inside the obstacles within the tolerance of an edge of
    # their convex parts (the obstacles' boundaries and the inner edges of triangulations).
    edges = [shapely.boundary(p) for p in world.shapely_polygons]
    edges += [shapely.LineString(e) for e in world._diagonals]
    band = shapely.buffer(shapely.union_all(edges), world.tolerance)
    in_band = sum(
        shapely.length(shapely.intersection(segs, shapely.intersection(band, p)))
        for p in world.shapely_polygons
    ).sum(axis=1)
    round_off = 1e-9 * world.scale
    exact = expected + POINT_PENALTY * point_hits
    assert np.all(blocked <= exact + round_off), (blocked, exact)
    assert np.all(blocked >= exact - in_band - round_off), (blocked, exact, in_band)
    moving = ~np.all(lines == lines[:, :1], axis=(1, 2))
    entering = np.zeros(len(lines), dtype=bool)
    for p in world.shapely_polygons:
        entering |= shapely.relate_pattern(geoms, p, "T********")
    entering &= moving
    outside = ~shapely.covers(box, geoms)
    expected_free = ~entering & ~outside & (point_hits == 0)
    assert world.exact_feasible(lines).tolist() == expected_free.tolist()


def test_running_along_edges_and_touching_vertices_is_free():
    square = np.array([[2.0, 2.0], [6.0, 2.0], [6.0, 6.0], [2.0, 6.0]])
    notch = np.array([[8, 0], [12, 0], [12, 4], [10, 2], [8, 4]], dtype=float)  # non-convex
    world = World((0, 0), (14, 8), (0, 0, 14, 8), polygons=[square, notch])
    lines = np.array(
        [
            [[0, 2], [6, 2], [6, 6], [14, 6]],  # along two edges of the square
            [[0, 0], [2, 2], [6, 6], [14, 8]],  # the square's diagonal: inside
            [[7, 0], [8, 0], [8, 4], [10, 2]],  # along the notch's edges
            [[7, 7], [10, 2], [12, 4], [14, 8]],  # into the notch and out at a vertex
            [[0, 0], [4, 4], [4, 4], [14, 8]],  # a repeated vertex inside
            [[0, 8], [14, 8], [14, 8], [14, 8]],  # along the top bound
        ]
    )
    assert world.exact_feasible(lines).tolist() == [True, False, True, True, False, True]
    np.testing.assert_allclose(
        world.blocked_length(lines)[[1, 4]],
        # The repeated vertex inside adds the point penalty.
        [4 * math.sqrt(2), 2 * math.sqrt(2) + math.hypot(2, 0.8) + POINT_PENALTY],
        rtol=1e-7,
    )


def test_overlapping_polygons_count_their_common_part_once():
    a = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], dtype=float)
    b = a + 2.0
    world = World((-1, -1), (7, 7), (-1, -1, 7, 7), polygons=[a, b])
    line = np.array([[[-1.0, 3.0], [7.0, 3.0]]])
    assert world.blocked_length(line)[0] == pytest.approx(6.0)


def test_a_subnormal_coordinate_is_read_as_zero():
    # Found by hypothesis: GEOS overflowed in simplifying the union of these pieces
    # (a RuntimeWarning, an error under the tests' warning filter).
    square = [[1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0]]
    tiny = 2.225073858507e-311
    flat = [[1.0, tiny], [3.0, tiny], [3.0, 0.5], [1.0, 0.5]]
    world = World((0, -3), (12, -3), (0, -4, 12, 4), polygons=[square, square, square, flat])
    assert world.polygons[3][0].tolist() == [1.0, 0.0]
    line = np.array([[[0.0, 0.25], [12.0, 0.25]]])
    assert world.blocked_length(line)[0] == pytest.approx(2.0)


def test_the_common_edge_of_touching_polygons_is_blocked():
    a = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], dtype=float)
    b = a + [2.0, 0.0]
    world = World((-1, -1), (5, 5), (-1, -1, 5, 5), polygons=[a, b])
    lines = np.array([[[2.0, -1.0], [2.0, 3.0]], [[-1.0, 2.0], [5.0, 2.0]]])
    assert world.blocked_length(lines).tolist() == pytest.approx([2.0, 0.0])


def test_leaving_the_bounds_is_blocked():
    world = World((0, 0), (10, 0), (0, -5, 10, 5))
    lines = np.array([[[0, 0], [5, 8], [10, 0]], [[0, 0], [5, 5], [10, 0]]], dtype=float)
    blocked = world.blocked_length(lines)
    assert blocked[1] == 0.0
    assert blocked[0] == pytest.approx(2 * math.hypot(5, 8) * 3 / 8)


# -- rasters -------------------------------------------------------------------------


def _raster_reference(raster: Raster, bounds=None):
    """The union of the occupied cells and the diagonal contact points, built cell by cell.

    With ``bounds``, the union also holds everything outside the free box (the bounds cut to
    the raster's extent) as a frame polygon: the outside of a map and of the bounds is blocked.
    """
    occ = raster.occupied
    rows, cols = occ.shape
    x0, y0 = raster.origin
    res = raster.resolution
    boxes = [
        shapely.box(x0 + c * res, y0 + r * res, x0 + (c + 1) * res, y0 + (r + 1) * res)
        for r in range(rows)
        for c in range(cols)
        if occ[r, c]
    ]
    if bounds is not None:
        ex = raster.extent
        free_box = shapely.box(
            max(bounds[0], ex[0]),
            max(bounds[1], ex[1]),
            min(bounds[2], ex[2]),
            min(bounds[3], ex[3]),
        )
        boxes.append(shapely.difference(shapely.box(-1e3, -1e3, 1e3, 1e3), free_box))
    union = shapely.union_all(boxes) if boxes else shapely.GeometryCollection()

    def cell(r, c):
        return 0 <= r < rows and 0 <= c < cols and bool(occ[r, c])

    contacts = [
        (x0 + c * res, y0 + k * res)
        for k in range(rows + 1)
        for c in range(cols + 1)
        if (cell(k - 1, c - 1) and cell(k, c) and not cell(k - 1, c) and not cell(k, c - 1))
        or (cell(k - 1, c) and cell(k, c - 1) and not cell(k - 1, c - 1) and not cell(k, c))
    ]
    return union, shapely.MultiPoint(contacts) if contacts else None


@settings(max_examples=80, deadline=None)
@given(case=occupancy_rasters(), data=st.data())
def test_raster_matches_the_union_of_cell_boxes(case, data):
    """Against shapely's union of the closed occupied cells: blocked length is the length inside
    it (plus the point penalties), and a polyline is feasible iff its interior meets no interior
    of the union and it passes no diagonal contact point."""
    raster = case
    x0, y0, x1, y1 = raster.extent
    res = raster.resolution
    # Bounds far outside the map, on its extent, or one cell inside it (where it is wide enough).
    choices = [(-100, -100, 100, 100), (x0, y0, x1, y1)]
    if min(raster.shape) >= 3:
        choices.append((x0 + res, y0 + res, x1 - res, y1 - res))
    bounds = data.draw(st.sampled_from(choices))
    world = World((0, 0), (1, 1), bounds, raster=raster)
    lines = data.draw(lattice_polylines(raster))
    geoms = shapely.linestrings(lines)
    union, contacts = _raster_reference(raster, world.bounds)
    # Segment by segment (a path may run over the same ground twice); length along the
    # boundary of the union is not inside it.
    segs = shapely.linestrings(np.stack([lines[:, :-1], lines[:, 1:]], axis=2))
    inner = np.zeros(len(lines))
    if not union.is_empty:
        inner = (
            shapely.length(shapely.intersection(segs, union))
            - shapely.length(shapely.intersection(segs, shapely.boundary(union)))
        ).sum(axis=1)
    # Length inside occupied cells and outside the bounds counts twice (as both).
    cells, _ = _raster_reference(raster)
    if not cells.is_empty:
        out = shapely.difference(segs, shapely.box(*world.bounds))
        inner += (
            shapely.length(shapely.intersection(out, cells))
            - shapely.length(shapely.intersection(out, shapely.boundary(cells)))
        ).sum(axis=1)
    blocked = world.blocked_length(lines)
    entering = (
        shapely.relate_pattern(geoms, union, "T********")
        if not union.is_empty
        else np.zeros(len(lines), dtype=bool)
    )
    corner = (
        shapely.intersects(geoms, contacts)
        if contacts is not None
        else np.zeros(len(lines), dtype=bool)
    )
    expected_free = ~entering & ~corner
    assert world.exact_feasible(lines).tolist() == expected_free.tolist()
    # Point penalties come on top of the covered length, per segment meeting a point.
    penalty = POINT_PENALTY * raster.resolution
    slack = penalty * 2 * lines.shape[1] * (lines.shape[1] + 2)
    assert np.all(blocked >= inner - 1e-9)
    assert np.all(blocked <= inner + np.where(corner | entering, slack, 0.0) + 1e-9)


def _frame_reference(bounds, obstacles):
    """Shapely: the union of closed obstacles and the outside of ``bounds`` (a frame polygon)."""
    xmin, ymin, xmax, ymax = bounds
    frame = shapely.difference(
        shapely.box(xmin - 10, ymin - 10, xmax + 10, ymax + 10), shapely.box(*bounds)
    )
    return shapely.union_all([frame, *obstacles])


def test_a_path_along_the_map_edge_past_a_wall_is_blocked():
    """A wall of cells along the bottom edge of a tiny raster: the path along the outer edge
    past it runs in the interior of (cells + outside) and is infeasible, with the wall's length
    blocked; a path through the interior, or along the edge next to free cells, is feasible.
    Shapely's union of the closed cell boxes and a frame polygon around the extent agrees."""
    occ = np.zeros((3, 5), dtype=bool)
    occ[0, 1:4] = True  # cells [1, 4] x [0, 1]: a wall on the bottom edge
    occ[2, 0] = True  # a wall cell in the top-left corner
    raster = Raster(occ)
    lines = np.array(
        [
            [[0.5, 0.5], [1.0, 0.0], [4.0, 0.0], [4.5, 0.5]],  # along the edge past the wall
            [[0.5, 0.5], [1.0, 1.0], [4.0, 1.0], [4.5, 0.5]],  # along the wall's inner side
            [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [4.5, 1.5]],  # along the edge next to a free cell
            [[0.0, 2.0], [1.0, 2.0], [1.0, 3.0], [2.0, 3.0]],  # round the corner cell's inner edges
            [[0.0, 1.0], [0.0, 3.0], [1.0, 3.0], [2.0, 3.0]],  # along the corner cell on the edges
            [[0.5, 1.5], [0.0, 2.5], [0.0, 2.5], [0.5, 1.5]],  # into the edge of the corner cell
            [[0.0, 3.0], [0.0, 3.0], [0.0, 3.0], [0.0, 3.0]],  # the map's corner, in the wall
            [[5.0, 3.0], [5.0, 3.0], [5.0, 0.0], [5.0, 0.0]],  # the right edge, next to free cells
        ]
    )
    reference = _frame_reference(raster.extent, [raster.polygons()])
    expected_blocked = [3.0, 0.0, 0.0, 0.0, 2.0, None, 3 * POINT_PENALTY, 0.0]
    for bounds in (raster.extent, (-5.0, -5.0, 10.0, 10.0)):  # the map's outside is blocked
        world = World((0.5, 0.5), (4.5, 0.5), bounds, raster=raster)
        blocked = world.blocked_length(lines)
        for i, want in enumerate(expected_blocked):
            if want is not None:
                assert blocked[i] == pytest.approx(want, abs=1e-9), i
        free = world.exact_feasible(lines)
        assert free.tolist() == [False, True, True, True, False, False, False, True]
        for i, line in enumerate(lines):
            segs = [
                shapely.LineString(line[k : k + 2])
                if np.any(line[k] != line[k + 1])
                else shapely.Point(line[k])
                for k in range(len(line) - 1)
            ]
            # Every piece (a zero-length one is a point) must stay out of the interior.
            ok = not any(shapely.relate_pattern(g, reference, "T********") for g in segs)
            assert free[i] == ok, i


def test_a_polygon_on_the_bounds_closes_the_edge_beside_it():
    """A square obstacle standing on the bottom of the bounds: a path along the bounds' edge
    past it is in the interior of (obstacle + outside) and blocked for the obstacle's width;
    along its top, or along the bounds beside it, it is free. Shapely with a frame agrees."""
    bounds = (0.0, 0.0, 10.0, 6.0)
    square = np.array([[2.0, 0.0], [5.0, 0.0], [5.0, 2.0], [2.0, 2.0]])
    world = World((0, 0), (10, 0), bounds, polygons=[square])
    lines = np.array(
        [
            [[0.0, 0.0], [10.0, 0.0]],  # along the bottom edge past the square
            [[0.0, 0.0], [2.0, 0.0]],  # along the edge up to its corner
            [[5.0, 0.0], [5.0, 2.0]],  # up its side
            [[3.0, 0.0], [3.0, 0.0]],  # a point on the closed gap
            [[2.0, 0.0], [2.0, 0.0]],  # its corner on the edge: touching
            [[0.0, 6.0], [10.0, 6.0]],  # along the free top edge
        ]
    )
    blocked = world.blocked_length(lines)
    np.testing.assert_allclose(blocked, [3.0, 0.0, 0.0, POINT_PENALTY, 0.0, 0.0], atol=1e-12)
    reference = _frame_reference(bounds, [shapely.Polygon(square)])
    expected = [
        not shapely.relate_pattern(
            shapely.LineString(p) if np.any(p[0] != p[1]) else shapely.Point(p[0]),
            reference,
            "T********",
        )
        for p in lines
    ]
    assert (
        world.exact_feasible(lines).tolist() == expected == [False, True, True, False, True, True]
    )


def test_corner_contacts_by_hand():
    occ = np.zeros((4, 4), dtype=bool)
    occ[1, 2] = occ[2, 1] = True  # cells (row 1, col 2) and (row 2, col 1) meet at (2, 2)
    world = World((0.5, 0.5), (3.5, 3.5), (0, 0, 4, 4), raster=Raster(occ))
    diagonal = np.array([[[0.5, 0.5], [3.5, 3.5]]])  # through the zero-width gap at (2, 2)
    assert world.blocked_length(diagonal)[0] == pytest.approx(POINT_PENALTY)
    assert world.points_free(np.array([[2.0, 2.0], [2.0, 1.0]])).tolist() == [False, True]
    occ[1, 1] = True  # three cells around (2, 2): the diagonal now crosses cell (1, 1)
    world = World((0.5, 0.5), (3.5, 3.5), (0, 0, 4, 4), raster=Raster(occ))
    assert world.blocked_length(diagonal)[0] == pytest.approx(math.sqrt(2))
    along = np.array(
        [
            [[0.5, 2.0], [3.5, 2.0]],  # on y = 2 between rows 1 and 2: blocked where both occupied
            [[0.0, 1.0], [4.0, 1.0]],  # on y = 1 below row 1, above free row 0: free
            [[1.0, 0.5], [1.0, 3.5]],  # on x = 1 left of cells (1, 1), (2, 1): free
        ]
    )
    assert world.blocked_length(along).tolist() == pytest.approx([1.0, 0.0, 0.0])
    assert world.points_free(
        np.array([[1.5, 1.5], [1.0, 1.0], [2.0, 2.0], [0.5, 0.5]])
    ).tolist() == [False, True, True, True]  # (2, 2) is now a corner of the blocked region


def test_raster_origin_and_resolution_place_the_cells():
    occ = np.zeros((2, 3), dtype=bool)
    occ[1, 2] = True  # x in [-1 + 2 * 0.5, -1 + 3 * 0.5], y in [3 + 0.5, 3 + 1.0]
    raster = Raster(occ, origin=(-1.0, 3.0), resolution=0.5)
    world = World((-1, 3), (0.5, 4), raster.extent, raster=raster)
    assert raster.extent == (-1.0, 3.0, 0.5, 4.0)
    line = np.array([[[-1.0, 3.75], [0.5, 3.75]]])
    assert world.blocked_length(line)[0] == pytest.approx(0.5)


def test_a_big_city_raster_evaluates_in_one_batch():
    """Many blocked regions: on a 256 x 256 random map the raster walk gives the length that
    shapely finds inside the cells (summed cell by cell: random segments run along no edge)."""
    rng = np.random.default_rng(3)
    occ = rng.random((256, 256)) < 0.2
    raster = Raster(occ)
    assert raster.blocked_regions() > 1000
    world = World((0, 0), (1, 1), raster.extent, raster=raster)
    lines = rng.uniform(0, 256, (50, 6, 2))
    rows, cols = np.nonzero(occ)
    cells = shapely.box(cols, rows, cols + 1, rows + 1)
    segs = shapely.linestrings(np.stack([lines[:, :-1], lines[:, 1:]], axis=2)).ravel()
    seg_idx, cell_idx = shapely.STRtree(cells).query(segs, predicate="intersects")
    inside = shapely.length(shapely.intersection(segs[seg_idx], cells[cell_idx]))
    expected = np.bincount(seg_idx, weights=inside, minlength=len(segs)).reshape(50, 5).sum(axis=1)
    np.testing.assert_allclose(world.blocked_length(lines), expected, rtol=1e-9)


# -- the paper's encoding over the world -----------------------------------------------


@pytest.fixture(scope="module")
def paper():
    pp = path_planning()
    return pp.load_scenario(pp.SCENARIO_DIR / "paper-exp1.toml")


def test_the_lines_encoding_takes_its_objectives_and_exact_check_from_the_world(paper):
    rng = np.random.default_rng(0)
    X = rng.uniform(-50, 50, (200, paper.m))
    ev = paper.evaluate(X)
    polylines = paper.to_world(X)
    length, danger = paper.world.objectives(polylines)
    np.testing.assert_array_equal(ev.F[:, 0], length)
    np.testing.assert_array_equal(ev.F[:, 1], danger)
    assert paper.exact_check(X).tolist() == paper.world.exact_feasible(polylines).tolist()
    assert paper.encoding == "lines"
    assert paper.world.bounds == (0.0, -50.0, 100.0, 50.0)


def test_lines_encode_inverts_to_world(paper):
    """encode(to_world(X)) gives X back; a path that turns back cannot be encoded."""
    rng = np.random.default_rng(1)
    X = rng.uniform(-50, 50, (20, paper.m))
    back, ok = paper.encode(list(paper.to_world(X)))
    assert ok.all()
    np.testing.assert_allclose(back, X, atol=1e-9)
    turning = np.array([[0.0, 0.0], [60.0, 10.0], [40.0, 20.0], [100.0, 0.0]])
    outside = np.array([[0.0, 0.0], [50.0, 70.0], [100.0, 0.0]])
    _, ok = paper.encode([turning, outside])
    assert ok.tolist() == [False, False]
