"""Compiled evaluation kernels against their NumPy references, and the switch between them."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from strategies import (
    feasible_path_sample,
    lattice_polylines,
    occupancy_rasters,
    path_scenario_data,
    polygon_worlds,
)

import pathbench
from pathbench import Budget, ValidationError

# Slow: the compiled kernels against the NumPy code, compiling each on first use
# (skipped by `pytest -m "not slow"`).
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
pp = sys.modules[pathbench.get_registry(ROOT).entry("problem", "paper-exp1").factory.__module__]
kernels = sys.modules[pp.__name__ + ".kernels"]
HAVE_NUMBA = kernels.numba_available()
needs_numba = pytest.mark.skipif(not HAVE_NUMBA, reason="numba is not installed")
RTOL = 1e-15  # the tolerance the compiled kernels are held to (kernels.py's note)


def evaluate_with(problem, X, which: str):
    """The problem's evaluation of ``X`` with the kernels ``which`` ("numpy" or "numba")."""
    saved = os.environ.get(kernels.ENV)
    os.environ[kernels.ENV] = which
    try:
        assert kernels.backend() == which
        kernels.warm_up()  # loading the kernels is not part of any example's time
        return problem.evaluate(X)
    finally:
        if saved is None:
            del os.environ[kernels.ENV]
        else:
            os.environ[kernels.ENV] = saved


def assert_same_evaluation(a, b):
    np.testing.assert_array_equal(a.G, b.G)
    np.testing.assert_array_equal(a.extras["collisions"], b.extras["collisions"])
    np.testing.assert_allclose(a.F, b.F, rtol=RTOL, atol=0.0)
    np.testing.assert_array_equal(a.F, b.F)  # in fact the same bits here (kernels.py's note)


def build_or_reject(data):
    try:
        return pp.build_problem(data, origin="random.toml")
    except ValidationError:
        assume(False)


@st.composite
def scenario_and_batch(draw):
    """A random scenario and a batch of ordinates: inside the band, on grid edges, or outside."""
    problem = build_or_reject(draw(path_scenario_data(max_obstacles=4, max_sources=3)))
    low, up = problem.y_bounds
    edges = problem.y_edges.tolist()
    elements = st.one_of(
        st.sampled_from(edges + [0.0]),  # exactly on a row boundary
        st.floats(low, up),
        st.floats(low - (up - low), up + (up - low)),  # clamped to the first or last row
    )
    n = draw(st.integers(1, 30))
    X = draw(hnp.arrays(np.float64, (n, problem.m), elements=elements))
    return problem, X


@needs_numba
@settings(max_examples=60, deadline=None)
@given(scenario_and_batch())
def test_lines_kernel_matches_the_numpy_evaluation(case):
    """On any scenario and batch, the compiled evaluation gives the NumPy code's G and
    collisions bit for bit, and its length and danger within 1e-15 relative (in fact the
    same bits)."""
    problem, X = case
    assert_same_evaluation(evaluate_with(problem, X, "numpy"), evaluate_with(problem, X, "numba"))


@needs_numba
@settings(max_examples=40, deadline=None)
@given(scenario_and_batch())
def test_fast_rounding_of_the_lines_kernel_stays_within_1e15(case):
    """PATHBENCH_LINES_ROUNDING=fast (lengths by sqrt, exp inline): the NumPy evaluation's G
    and collisions bit for bit, its F within 1e-15 relative."""
    problem, X = case
    ref = evaluate_with(problem, X, "numpy")
    saved = os.environ.get(kernels.ROUNDING_ENV)
    os.environ[kernels.ROUNDING_ENV] = "fast"
    try:
        got = evaluate_with(problem, X, "numba")
    finally:
        if saved is None:
            del os.environ[kernels.ROUNDING_ENV]
        else:
            os.environ[kernels.ROUNDING_ENV] = saved
    np.testing.assert_array_equal(got.G, ref.G)
    np.testing.assert_array_equal(got.extras["collisions"], ref.extras["collisions"])
    np.testing.assert_allclose(got.F, ref.F, rtol=1e-15, atol=0.0)


def test_an_unknown_rounding_is_an_error_naming_it(monkeypatch):
    monkeypatch.setenv(kernels.ROUNDING_ENV, "fsat")
    with pytest.raises(ValidationError, match="did you mean 'fast'"):
        kernels.lines_rounding()
    monkeypatch.delenv(kernels.ROUNDING_ENV)
    assert kernels.lines_rounding() == "numpy"


def test_the_switches_follow_every_change_of_the_environment(monkeypatch):
    """Both switches are read at every call: set, changed, set to blanks and unset again."""
    monkeypatch.delenv(kernels.ROUNDING_ENV, raising=False)
    monkeypatch.delenv(kernels.ENV, raising=False)
    auto = "numba" if HAVE_NUMBA else "numpy"
    seen = [(kernels.lines_rounding(), kernels.backend())]
    for rounding, which in (("fast", "numpy"), (" FAST ", "NumPy"), ("", " "), ("numpy", "auto")):
        monkeypatch.setenv(kernels.ROUNDING_ENV, rounding)
        monkeypatch.setenv(kernels.ENV, which)
        seen.append((kernels.lines_rounding(), kernels.backend()))
    monkeypatch.delenv(kernels.ROUNDING_ENV)
    monkeypatch.delenv(kernels.ENV)
    seen.append((kernels.lines_rounding(), kernels.backend()))
    assert seen == [
        ("numpy", auto),
        ("fast", "numpy"),
        ("fast", "numpy"),
        ("numpy", auto),
        ("numpy", auto),
        ("numpy", auto),
    ]


@needs_numba
@pytest.mark.parametrize("name", ["paper-exp1", "paper-exp2"])
@pytest.mark.parametrize("lines", [9, 49])
def test_lines_kernel_on_the_paper_scenarios(name, lines):
    """The paper's scenarios at 9 and 49 lines, 50,000 random paths (some with every ordinate
    on a grid edge) and feasible ones (over 200,000 paths in all): the same G, collisions and
    F, bit for bit."""
    problem = pp.load_scenario(pp.SCENARIO_DIR / f"{name}.toml", lines=lines)
    rng = np.random.default_rng(lines)
    X = rng.uniform(problem.xl, problem.xu, (50_000, problem.n_var))
    X[:5_000] = rng.choice(problem.y_edges, size=(5_000, problem.n_var))
    # Feasible paths too, some grazing occupied cells along row edges.
    X = np.concatenate([X, feasible_path_sample(problem, rng, 2_000)])
    a = evaluate_with(problem, X, "numpy")
    b = evaluate_with(problem, X, "numba")
    assert_same_evaluation(a, b)
    assert 0 < a.feasible.sum() < len(X)  # both kinds of path were seen


# -- polylines --------------------------------------------------------------------


@st.composite
def polylines_and_sources(draw):
    """Polylines (N, V, 2) with repeated vertices (zero-length segments) and 0 to 4 sources."""
    n, v, k = draw(st.integers(0, 12)), draw(st.integers(2, 7)), draw(st.integers(0, 4))
    coord = st.one_of(st.sampled_from([0.0, 1.0, -2.5]), st.floats(-50.0, 50.0))
    points = draw(hnp.arrays(np.float64, (n, v, 2), elements=coord))
    if n and v > 2 and draw(st.booleans()):
        points[:, 1] = points[:, 0]  # a degenerate first segment
    positions = draw(hnp.arrays(np.float64, (k, 2), elements=coord))
    d_min = draw(hnp.arrays(np.float64, (k,), elements=st.floats(0.0, 20.0)))
    width = draw(hnp.arrays(np.float64, (k,), elements=st.floats(0.01, 30.0)))
    beta = draw(st.floats(0.1, 10.0))
    return points, positions, d_min, d_min + width, beta


@settings(max_examples=60)
@given(polylines_and_sources())
def test_polyline_reference_agrees_with_shapely(case):
    """The NumPy reference's length and danger equal those computed from shapely's exact
    lengths and point-to-line distances, polyline by polyline (within 1e-9)."""
    points, positions, d_min, d_max, beta = case
    length, danger = kernels.polyline_length_danger_numpy(points, positions, d_min, d_max, beta)
    for i, path in enumerate(points):
        line = shapely.LineString(path)  # repeated vertices are fine for length and distance
        assert math.isclose(length[i], line.length, rel_tol=1e-9, abs_tol=1e-9)
        expected = 0.0
        for j, at in enumerate(positions):
            d = shapely.Point(at).distance(line)
            if d <= d_min[j] + 1e-9 * max(1.0, d_min[j]) and d > d_min[j]:
                continue  # on the edge of the inner radius: rounding may fall either side
            if abs(d - d_max[j]) <= 1e-9 * max(1.0, d_max[j]):
                continue  # on the jump at d_max: either side is right
            if d <= d_min[j]:
                f = 1.0
            elif d >= d_max[j]:
                f = 0.0
            else:
                f = math.exp(-beta * (d - d_min[j]) / (d_max[j] - d_min[j]))
            expected = max(expected, f)
        assert danger[i] >= expected - 1e-9


@settings(max_examples=60, deadline=None)
@given(polylines_and_sources())
def test_polyline_kernel_matches_its_reference(case):
    """The compiled polyline kernel gives the reference's length and danger (within 1e-15
    relative, in fact bit for bit), zero-length segments and sourceless worlds included."""
    if not HAVE_NUMBA:
        pytest.skip("numba is not installed")
    points, positions, d_min, d_max, beta = case
    ref = kernels.polyline_length_danger_numpy(points, positions, d_min, d_max, beta)
    os.environ[kernels.ENV] = "numba"
    try:
        kernels.warm_up()
        got = kernels.polyline_length_danger(points, positions, d_min, d_max, beta)
    finally:
        del os.environ[kernels.ENV]
    np.testing.assert_allclose(got[0], ref[0], rtol=RTOL, atol=0.0)
    np.testing.assert_allclose(got[1], ref[1], rtol=RTOL, atol=0.0)
    np.testing.assert_array_equal(got[0], ref[0])
    np.testing.assert_array_equal(got[1], ref[1])


def test_polyline_danger_equals_the_problem_danger():
    """On the paper's scenario, the polylines of a batch in world coordinates get the danger
    and length the problem computes in its own frame (within 1e-9: the frames differ)."""
    problem = PAPER_EXP1
    X = np.random.default_rng(3).uniform(problem.xl, problem.xu, (500, problem.n_var))
    F = problem.evaluate(X).F
    s = problem.sources
    length, danger = kernels.polyline_length_danger(
        problem.to_world(X), s.positions, s.d_min, s.d_max, problem.beta
    )
    np.testing.assert_allclose(length, F[:, 0], rtol=1e-9)
    np.testing.assert_allclose(danger, F[:, 1], rtol=1e-9, atol=1e-12)


def test_polyline_arguments_are_checked():
    with pytest.raises(ValueError, match="V >= 2"):
        kernels.polyline_length_danger(np.zeros((3, 1, 2)), np.zeros((0, 2)), [], [], 1.0)
    with pytest.raises(ValueError, match="one value per source"):
        kernels.polyline_length_danger(np.zeros((3, 2, 2)), np.zeros((2, 2)), [1.0], [2.0], 1.0)
    with pytest.raises(ValueError, match="beta"):
        kernels.polyline_length_danger(np.zeros((3, 2, 2)), np.zeros((0, 2)), [], [], 0.0)


# -- blocked length against polygons ----------------------------------------------------

World = sys.modules[pp.__name__ + ".world"].World


def blocked_with(world, lines, which: str):
    """Per-segment blocked lengths of polylines with the kernels ``which``."""
    saved = os.environ.get(kernels.ENV)
    os.environ[kernels.ENV] = which
    try:
        return world.segments_blocked(lines)
    finally:
        if saved is None:
            del os.environ[kernels.ENV]
        else:
            os.environ[kernels.ENV] = saved


@needs_numba
@settings(max_examples=60, deadline=None)
@given(polygon_worlds())
def test_polygon_kernels_match_the_numpy_clip(case):
    """On worlds of convex and non-convex obstacles and polylines along their edges, chords and
    corners, the compiled clip and inner-edge test give the NumPy code's blocked length of
    every segment, bit for bit."""
    world, lines = case
    np.testing.assert_array_equal(
        blocked_with(world, lines, "numba"), blocked_with(world, lines, "numpy")
    )


@needs_numba
def test_polygon_kernels_with_many_parts_match_the_numpy_clip():
    """With more than 32 convex parts (candidates from the R-tree) and segments between their
    vertices, on edges and anywhere: the same blocked lengths, bit for bit, and the paths the
    kernels find free are those shapely finds in no obstacle's interior."""
    rng = np.random.default_rng(5)
    polygons, vertices = [], []
    for cx in range(7):
        for cy in range(7):
            k = int(rng.integers(3, 7))
            angles = np.sort(rng.uniform(0, 2 * np.pi, k))
            poly = np.column_stack([np.cos(angles), np.sin(angles)]) * rng.uniform(1, 4)
            poly += [cx * 10.0, cy * 10.0]
            if shapely.Polygon(poly).area > 0.5:
                polygons.append(poly)
                vertices.append(poly)
    vertices = np.concatenate(vertices)
    world = World((-5, -5), (65, 65), (-5, -5, 65, 65), polygons=polygons)
    assert world._n_parts > 32
    anywhere = rng.uniform(-5, 65, (3_000, 3, 2))
    short = anywhere[:, :1] + rng.uniform(-3, 3, (3_000, 3, 2))
    on_vertices = vertices[rng.integers(0, len(vertices), (3_000, 3))]
    lines = np.concatenate([anywhere, short, on_vertices])
    got = blocked_with(world, lines, "numba")
    np.testing.assert_array_equal(got, blocked_with(world, lines, "numpy"))
    free = got.sum(axis=1) <= 0.0
    union = shapely.union_all(world.shapely_polygons)
    entering = shapely.relate_pattern(shapely.linestrings(lines[free]), union, "T********")
    assert 0 < free.sum() < len(lines) and not entering.any()


@st.composite
def many_part_worlds(draw):
    """Worlds of 33 to 90 convex parts: rectangles on a jittered lattice (some touching or
    overlapping a neighbour, so united and triangulated), in lattice or random order, and
    polylines between their corners,
    along their edges, across the whole world, beyond the parts' extent and of zero length."""
    cols, rows = draw(st.integers(4, 10)), draw(st.integers(4, 9))
    size = draw(st.sampled_from([0.3, 0.6, 1.0, 1.2]))  # 1.0 touches, 1.2 overlaps
    jitter = st.floats(0.0, 0.5).map(lambda x: round(x, 3))
    polygons = []
    for c in range(cols):
        for r in range(rows):
            x0, y0 = c * 10.0 + draw(jitter), r * 10.0 + draw(jitter)
            w, h = 10.0 * size * draw(st.floats(0.5, 1.0)), 10.0 * size * draw(st.floats(0.5, 1.0))
            polygons.append(np.array([[x0, y0], [x0 + w, y0], [x0 + w, y0 + h], [x0, y0 + h]]))
    if draw(st.booleans()):  # numbered in no spatial order (the grid renumbers them)
        polygons = [polygons[k] for k in draw(st.permutations(range(len(polygons))))]
    bounds = (-15.0, -15.0, cols * 10.0 + 15.0, rows * 10.0 + 15.0)
    world = World(bounds[:2], bounds[2:], bounds, polygons=polygons)
    assume(world._n_parts > 32)
    corners = np.vstack(polygons)
    n, v = draw(st.integers(1, 8)), draw(st.integers(2, 5))
    vertex = st.one_of(
        st.integers(0, len(corners) - 1).map(lambda k: tuple(corners[k])),
        st.tuples(
            st.floats(bounds[0] - 5, bounds[2] + 5).map(lambda x: round(x, 6)),
            st.floats(bounds[1] - 5, bounds[3] + 5).map(lambda x: round(x, 6)),
        ),
    )
    lines = np.array([[draw(vertex) for _ in range(v)] for _ in range(n)], dtype=float)
    if draw(st.booleans()):  # along a rectangle's edge and on to the next
        k = draw(st.integers(0, len(polygons) - 1))
        p = polygons[k]
        lines[0, :2] = [p[0], p[0] + (p[1] - p[0]) * draw(st.floats(0.0, 3.0))]
    return world, lines


@needs_numba
@settings(max_examples=40, deadline=None)
@given(many_part_worlds())
def test_indexed_polygon_clip_matches_the_numpy_clip(case):
    """With more than 32 convex parts the compiled clip takes its candidates from a uniform
    grid over the parts: every segment's blocked length is the NumPy code's (R-tree
    candidates), bit for bit, and a polyline it finds free runs inside the obstacles for
    no more than the world's tolerance (shapely; the model forgives less than that, e.g.
    a 5e-11 step into a corner of the union, which hypothesis found)."""
    world, lines = case
    got = blocked_with(world, lines, "numba")
    np.testing.assert_array_equal(got, blocked_with(world, lines, "numpy"))
    free = got.sum(axis=1) <= 0.0
    union = shapely.union_all(world.shapely_polygons)
    geoms = shapely.linestrings(lines[free]) if free.any() else []
    # The length strictly inside: along an edge is free, so the boundary's share is taken off.
    inside = (
        shapely.length(shapely.intersection(geoms, union))
        - shapely.length(shapely.intersection(geoms, union.boundary))
        if free.any()
        else np.zeros(0)
    )
    assert np.all(inside <= world.tolerance), inside.max()


@needs_numba
def test_indexed_polygon_clip_sums_many_hits_in_the_parts_order():
    """5,000 small rectangles numbered in random order and long segments that enter dozens of
    them: the fractions are summed in the parts' order (not the order the grid meets them),
    so the blocked lengths are the NumPy code's bit for bit; summing them in the order the
    segments meet the parts changes some in the last bits, so the order is what is tested."""
    rng = np.random.default_rng(5)
    cols = rows = 71
    cells = rng.permutation(cols * rows)[:5_000]
    lo = np.column_stack([cells % cols, cells // cols]) + rng.uniform(0.05, 0.4, (5_000, 2))
    hi = lo + rng.uniform(0.2, 0.55, (5_000, 2))
    polygons = [
        np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
        for (x0, y0), (x1, y1) in zip(lo, hi, strict=True)
    ]
    world = World((-1.0, -1.0), (72.0, 72.0), (-2.0, -2.0, 73.0, 73.0), polygons=polygons)
    assert world._n_parts == 5_000
    lines = rng.uniform(-2.0, 73.0, (300, 4, 2))
    lines[:50, :, 1] = np.round(lines[:50, :, 1])  # along lattice lines, past many edges
    got = blocked_with(world, lines, "numba")
    np.testing.assert_array_equal(got, blocked_with(world, lines, "numpy"))
    # The segments enter many parts, and the order of the sum shows in the bits.
    a, b = lines[:, :-1].reshape(-1, 2), lines[:, 1:].reshape(-1, 2)
    segs = shapely.linestrings(np.stack([a, b], axis=1))
    tree = shapely.STRtree(world.shapely_polygons)
    seg_idx, part_idx = tree.query(segs, predicate="crosses")
    assert np.bincount(seg_idx, minlength=len(a)).max() > 32
    d = b - a
    length = np.hypot(d[:, 0], d[:, 1])
    frac = np.zeros(len(a))
    grid = world._part_grid().columns
    new_number = np.argsort(grid.rank)
    met = np.lexsort((new_number[part_idx], seg_idx))  # the parts in grid order instead
    for i, j in zip(seg_idx[met], part_idx[met], strict=True):
        t_lo, t_hi = world._convex.intervals(a[i : i + 1], d[i : i + 1], j)
        frac[i] += max(t_hi[0] - t_lo[0], 0.0)
    assert np.any(frac * length != got.ravel())


@needs_numba
def test_the_part_index_walks_steep_segments_in_columns_and_the_others_in_rows():
    """Each segment is measured in one grid of the index: ``columns`` for the steep ones (and
    those with NaN), ``rows`` (x and y swapped) for the others; each grid alone gives the
    clip of every part (``convex_length``, the NumPy clip's bits) on its own segments and
    leaves the others' as they were."""
    rng = np.random.default_rng(3)
    lo = rng.uniform(0, 50, (60, 2))
    hi = lo + rng.uniform(0.5, 4, (60, 2))
    polygons = [
        np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
        for (x0, y0), (x1, y1) in zip(lo, hi, strict=True)
    ]
    world = World((-1.0, -1.0), (60.0, 60.0), (-2.0, -2.0, 62.0, 62.0), polygons=polygons)
    assert world._n_parts > 32
    a = rng.uniform(0, 55, (400, 2))
    b = a + rng.normal(0, 20, (400, 2))
    b[:20, 1] = a[:20, 1]  # flat
    b[20:40, 0] = a[20:40, 0]  # vertical
    a[40:60] = np.round(a[40:60])
    b[40:60] = a[40:60] + 7.0  # 45 degrees: steep
    a[60] = np.nan
    d = b - a
    length = np.hypot(d[:, 0], d[:, 1])
    convex = world._convex
    want = kernels.convex_length(
        a, b, d, length, convex.normals, convex.offsets, world._bbox, world.tolerance
    )
    steep = ~(np.abs(d[:, 0]) > np.abs(d[:, 1]))
    assert steep[20:61].all() and not steep[:20].any() and 0 < (want > 0).sum() < 400
    index = world._part_grid()
    compiled = kernels._kernels()
    for axis, grid, mine in ((0, index.columns, steep), (1, index.rows, ~steep)):
        out = np.full(len(a), -1.0)
        compiled.convex_grid(a, b, d, length, world.tolerance, axis, *grid.kernel_args(), out)
        np.testing.assert_array_equal(out[mine], want[mine])
        assert np.all(out[~mine] == -1.0)
    rows = kernels.part_grid(
        world._bbox[:, [1, 0, 3, 2]], world.tolerance, convex.normals[..., ::-1], convex.offsets
    )
    for got, expected in zip(index.rows, rows, strict=True):
        np.testing.assert_array_equal(got, expected)


def test_the_part_grid_lists_every_part_its_box_meets():
    """Each part is listed, once per cell, in every cell its widened bounding box meets, in
    increasing order of its new number within a cell; the new numbers follow the grid's
    columns, and each carries its part's own half-planes (``rank``: the original part) and
    a single-precision box holding its widened box."""
    rng = np.random.default_rng(2)
    lo = rng.uniform(0, 50, (200, 2))
    bbox = np.hstack([lo, lo + rng.uniform(0.1, 8, (200, 2))])
    normals = rng.normal(size=(200, 3, 2))
    offsets = rng.normal(size=(200, 3))
    grid = kernels.part_grid(bbox, 1e-7, normals, offsets)
    assert sorted(grid.rank.tolist()) == list(range(200))
    np.testing.assert_array_equal(grid.normals, normals[grid.rank])
    np.testing.assert_array_equal(grid.offsets, offsets[grid.rank])
    x0, y0, side, cols, rows = grid.frame[:5]
    first_column = np.floor((bbox[grid.rank, 0] - 1e-7 - x0) / side)
    assert np.all(np.diff(first_column) >= 0)
    for cell in range(int(cols * rows)):
        listed = grid.parts[grid.ptr[cell] : grid.ptr[cell + 1]]
        assert np.all(np.diff(listed) > 0)
        c, r = divmod(cell, int(rows))
        meets = (
            (bbox[:, 0] - 1e-7 <= x0 + (c + 1) * side)
            & (bbox[:, 2] + 1e-7 >= x0 + c * side)
            & (bbox[:, 1] - 1e-7 <= y0 + (r + 1) * side)
            & (bbox[:, 3] + 1e-7 >= y0 + r * side)
        )
        assert set(np.flatnonzero(meets)) <= set(grid.rank[listed].tolist())
        # Its box, widened by the margin, within the single-precision box listed.
        box = bbox[grid.rank[listed]]
        listed_box = grid.boxes[grid.ptr[cell] : grid.ptr[cell + 1]].astype(np.float64)
        assert np.all(listed_box[:, :2] <= box[:, :2] - 1e-7)
        assert np.all(listed_box[:, 2:] >= box[:, 2:] + 1e-7)
        assert np.all(listed_box[:, :2] >= box[:, :2] - 1e-7 - 1e-5 * (1 + abs(box[:, :2])))
        assert np.all(listed_box[:, 2:] <= box[:, 2:] + 1e-7 + 1e-5 * (1 + abs(box[:, 2:])))


# -- the raster walk ---------------------------------------------------------------------

Raster = sys.modules[pp.__name__ + ".world"].Raster


@needs_numba
@settings(max_examples=80, deadline=None)
@given(case=occupancy_rasters(max_side=9), data=st.data())
def test_compiled_raster_walk_matches_the_numpy_walk(case, data):
    """On random rasters (any origin and resolution) and polylines on the half-cell lattice
    (along grid lines, through corners and contacts, beyond the map) or anywhere, the compiled
    walk gives the NumPy walk's blocked length of every segment, bit for bit."""
    raster = case
    world = World((0, 0), (1, 1), (-100, -100, 100, 100), raster=raster)
    lines = data.draw(lattice_polylines(raster, max_rows=8))
    np.testing.assert_array_equal(
        blocked_with(world, lines, "numba"), blocked_with(world, lines, "numpy")
    )


@needs_numba
def test_compiled_raster_walk_on_a_large_map():
    """A 300 x 200 random map, long segments anywhere and on the lattice (crossing hundreds of
    lines, the pairwise order of the sum included): the NumPy walk's bits."""
    rng = np.random.default_rng(4)
    raster = Raster(rng.random((200, 300)) < 0.3, (-7.0, 3.0), 0.5)
    world = World((0, 0), (1, 1), raster.extent, raster=raster)
    x0, y0, x1, y1 = raster.extent
    lines = rng.uniform((x0 - 5, y0 - 5), (x1 + 5, y1 + 5), (2_000, 4, 2))
    lines[:500] = np.round(lines[:500] * 4) / 4
    lines[500:700, :, 1] = np.round(lines[500:700, :, 1])  # some along grid lines
    np.testing.assert_array_equal(
        blocked_with(world, lines, "numba"), blocked_with(world, lines, "numpy")
    )


@needs_numba
@pytest.mark.parametrize("name", ["paper-exp1", "paper-exp2"])
def test_waypoint_runs_agree_between_the_implementations(name, monkeypatch):
    """The paper's worlds in the waypoint encoding (paper-exp2's obstacles are triangulated):
    20,000 random paths get the same F, G and collisions, bit for bit."""
    problem = pathbench.get_registry(ROOT).load_problem(name, encoding="waypoints", waypoints=8)
    rng = np.random.default_rng(1)
    X = problem.xl + rng.random((20_000, problem.n_var)) * (problem.xu - problem.xl)
    a = evaluate_with(problem, X, "numpy")
    b = evaluate_with(problem, X, "numba")
    np.testing.assert_array_equal(a.F, b.F)
    np.testing.assert_array_equal(a.G, b.G)
    np.testing.assert_array_equal(a.extras["collisions"], b.extras["collisions"])
    assert 0 < a.feasible.sum() < len(X)


# -- choosing the implementation ---------------------------------------------------------

PAPER_EXP1 = pp.load_scenario(pp.SCENARIO_DIR / "paper-exp1.toml")


def test_the_variable_forces_the_reference(monkeypatch):
    """PATHBENCH_KERNELS=numpy runs the NumPy code; an unknown value is an error naming it."""
    monkeypatch.setenv(kernels.ENV, "numpy")
    assert kernels.backend() == "numpy"
    monkeypatch.setenv(kernels.ENV, "numbaa")
    with pytest.raises(ValidationError, match="did you mean 'numba'"):
        kernels.backend()
    monkeypatch.setenv(kernels.ENV, "")
    assert kernels.backend() == ("numba" if HAVE_NUMBA else "numpy")


def test_without_numba_everything_falls_back(monkeypatch):
    """With numba missing, auto picks NumPy and a run gives the NumPy run's result;
    asking for numba explicitly is a clear error."""
    monkeypatch.setenv(kernels.ENV, "numpy")
    mpso = pathbench.load_algorithm("mpso")
    expected = mpso.run(PAPER_EXP1, seed=4, budget=Budget(generations=15))
    monkeypatch.setattr(kernels, "_compiled", False)  # as if `import numba` had failed
    monkeypatch.setattr(kernels, "_resolved", (None, ""))
    monkeypatch.setenv(kernels.ENV, "auto")
    assert kernels.backend() == "numpy" and not kernels.numba_available()
    kernels.warm_up()  # nothing to do, and no error
    got = mpso.run(PAPER_EXP1, seed=4, budget=Budget(generations=15))
    np.testing.assert_array_equal(got.F, expected.F)
    monkeypatch.setenv(kernels.ENV, "numba")
    with pytest.raises(ValidationError, match="numba is not installed"):
        kernels.backend()


def test_a_fresh_interpreter_without_numba_runs():
    """A child interpreter in which numba cannot be imported builds and evaluates problems."""
    code = (
        "import sys; sys.modules['numba'] = None\n"
        "import numpy as np, pathbench\n"
        f"p = pathbench.get_registry({str(ROOT)!r}).load_problem('paper-exp1')\n"
        "k = sys.modules[type(p).__module__.rsplit('.', 1)[0] + '.kernels']\n"
        "ev = p.evaluate(np.zeros((3, p.n_var)))\n"
        "print(k.backend(), ev.F[0, 0])\n"
    )
    env = {k: v for k, v in os.environ.items() if k != kernels.ENV}
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=False
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["numpy", "100.0"]


@needs_numba
@pytest.mark.parametrize(
    "encoding, groups", [(None, ("lines", "world")), ("waypoints", ("world",))]
)
def test_a_run_warms_the_kernels_before_its_clocks(monkeypatch, encoding, groups):
    """Algorithm.run loads the compiled kernels a problem uses before it starts the run's
    clocks, so no run pays for them (building the problem does not load them): a lines
    problem its pass and its world's (which planners' segment tests call)."""
    monkeypatch.setenv(kernels.ENV, "auto")
    problem = pathbench.get_registry(ROOT).load_problem("paper-exp2", encoding=encoding)
    events: list[tuple] = []
    warm_up, start_clock = kernels.warm_up, pathbench.CountingProblem.start_clock

    def watched_warm_up(*groups):
        events.append(("warm", groups))
        warm_up(*groups)

    def watched_start_clock(self):
        events.append(("clock",))
        start_clock(self)

    monkeypatch.setattr(kernels, "warm_up", watched_warm_up)
    monkeypatch.setattr(pathbench.CountingProblem, "start_clock", watched_start_clock)
    pathbench.load_algorithm("mpso").run(problem, seed=1, budget=Budget(generations=1))
    assert events[:2] == [("warm", groups), ("clock",)]
    assert set(groups) <= kernels._kernels().warm


def test_building_a_path_problem_imports_no_numba():
    """Listing and validating problems builds them; that needs no compiled kernels."""
    code = (
        "import sys, pathbench\n"
        f"r = pathbench.get_registry({str(ROOT)!r})\n"
        "r.load_problem('paper-exp1'); r.load_problem('paper-exp2', encoding='waypoints')\n"
        "r.load_problem('room-32-32-4')\n"
        "print('numba' in sys.modules)\n"
    )
    env = {k: v for k, v in os.environ.items() if k != kernels.ENV}
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=False
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["False"]


@needs_numba
def test_runs_agree_between_the_implementations(monkeypatch):
    """MPSO and NSGA-II runs with the compiled kernels are the NumPy runs, bit for bit."""
    for name in ("mpso", "nsga2"):
        algorithm = pathbench.load_algorithm(name)
        runs = {}
        for which in ("numpy", "numba"):
            monkeypatch.setenv(kernels.ENV, which)
            runs[which] = algorithm.run(PAPER_EXP1, seed=11, budget=Budget(generations=40))
        np.testing.assert_array_equal(runs["numba"].F, runs["numpy"].F)
        np.testing.assert_array_equal(runs["numba"].X, runs["numpy"].X)
        for a, b in zip(runs["numba"].history, runs["numpy"].history, strict=True):
            np.testing.assert_array_equal(a.F, b.F)


@needs_numba
def test_the_disk_cache_serves_a_plugin_loaded_from_another_workspace(tmp_path):
    """A fresh interpreter that loads the path problem from another workspace (so under
    another module name) uses the compiled kernels and gets the same numbers."""
    (tmp_path / "pyproject.toml").write_text("[project]\nname = 'other'\n[tool.pathbench]\n")
    (tmp_path / "problems").symlink_to(ROOT / "problems", target_is_directory=True)
    code = (
        "import sys, numpy as np, pathbench\n"
        f"p = pathbench.get_registry({str(tmp_path)!r}).load_problem('paper-exp1')\n"
        "k = sys.modules[type(p).__module__.rsplit('.', 1)[0] + '.kernels']\n"
        "X = np.linspace(-20, 20, 9 * 4).reshape(4, 9)\n"
        "print(k.backend(), *p.evaluate(X).F.ravel().tolist())\n"
    )
    env = {k: v for k, v in os.environ.items() if k != kernels.ENV}
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=False
    )
    assert done.returncode == 0, done.stderr
    backend, *values = done.stdout.split()
    X = np.linspace(-20, 20, 9 * 4).reshape(4, 9)
    assert backend == "numba"
    assert [float(v) for v in values] == evaluate_with(PAPER_EXP1, X, "numpy").F.ravel().tolist()
