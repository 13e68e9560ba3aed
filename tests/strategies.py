"""Hypothesis strategies shared by the property tests (one section per subject)."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

# -- objective vectors and fronts -------------------------------------------

finite = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False, allow_infinity=False)
small_ints = st.integers(min_value=0, max_value=5).map(float)


def objective_arrays(min_rows: int = 0, max_rows: int = 30, n_obj: int = 2, elements=None):
    """Arrays of shape (n, n_obj); coarse integer values by default so ties and duplicates occur."""
    elements = elements if elements is not None else st.one_of(small_ints, finite)
    return st.integers(min_rows, max_rows).flatmap(
        lambda n: hnp.arrays(np.float64, (n, n_obj), elements=elements)
    )


def vectors(n_obj: int = 2):
    return hnp.arrays(np.float64, (n_obj,), elements=st.one_of(small_ints, finite))


# -- indicators and statistics ----------------------------------------------

integral = st.integers(min_value=-20, max_value=20).map(float)


@st.composite
def fronts_with_reference(draw, min_rows: int = 0, max_rows: int = 30, n_obj: int = 2):
    """A front and a reference point near its upper corner, so some points may lie beyond it."""
    F = draw(objective_arrays(min_rows, max_rows, n_obj))
    top = F.max(axis=0) if F.shape[0] else np.zeros(n_obj)
    shift = draw(hnp.arrays(np.float64, (n_obj,), elements=st.floats(-3.0, 10.0)))
    return F, top + shift


def samples(min_size: int = 0, max_size: int = 25):
    """Samples of indicator values; coarse values mixed with wide ones so that ties occur."""
    values = st.one_of(st.integers(0, 4).map(float), st.floats(-1e3, 1e3, allow_nan=False))
    return st.lists(values, min_size=min_size, max_size=max_size).map(np.array)


def pvalue_arrays(max_size: int = 20):
    """Arrays of p-values in [0, 1], with repeated values and the bounds themselves."""
    p = st.one_of(st.sampled_from([0.0, 0.01, 0.05, 0.5, 1.0]), st.floats(0.0, 1.0))
    return st.lists(p, min_size=0, max_size=max_size).map(np.array)


# -- path planning -------------------------------------------------------------


@st.composite
def path_scenario_data(draw, min_obstacles: int = 0, max_obstacles: int = 3, max_sources: int = 3):
    """A small random path-planning scenario (the TOML structure as a dict), anywhere in the plane.

    Geometry is drawn in the S-T frame and moved by a random rotation and
    translation; obstacles are star-shaped polygons (simple, positive area).
    The start or target may still fall in an occupied cell: building it can
    raise ValidationError, and tests ``assume`` it does not.
    """
    length = draw(st.floats(5.0, 200.0))
    half = length / 2
    low = -half * draw(st.floats(0.1, 1.0))
    up = half * draw(st.floats(0.1, 1.0))
    lines = draw(st.integers(1, 6))
    rows = draw(st.integers(1, 30))
    theta = draw(st.floats(0.0, 2 * np.pi))
    shift = np.array([draw(st.floats(-100.0, 100.0)), draw(st.floats(-100.0, 100.0))])
    rot = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])

    def world(points):
        return (np.asarray(points, dtype=float) @ rot.T + shift).tolist()

    obstacles = []
    for _ in range(draw(st.integers(min_obstacles, max_obstacles))):
        centre = np.array([draw(st.floats(0.0, length)), draw(st.floats(low, up))])
        radius = length * draw(st.floats(0.02, 0.25))
        k = draw(st.integers(3, 7))
        # Gaps under half a turn keep the star polygon simple around its centre.
        gaps = np.array([draw(st.floats(0.6, 1.0)) for _ in range(k)])
        angles = draw(st.floats(0.0, 2 * np.pi)) + 2 * np.pi * np.cumsum(gaps) / gaps.sum()
        radii = radius * np.array([draw(st.floats(0.3, 1.0)) for _ in range(k)])
        local = centre + radii[:, None] * np.column_stack([np.cos(angles), np.sin(angles)])
        obstacles.append({"vertices": world(local)})
    sources = []
    for _ in range(draw(st.integers(0, max_sources))):
        at = [draw(st.floats(-0.2 * length, 1.2 * length)), draw(st.floats(low, up))]
        d_min = length * draw(st.floats(0.0, 0.2))
        sources.append(
            {
                "at": world([at])[0],
                "d_min": d_min,
                "d_max": d_min + length * draw(st.floats(0.01, 0.3)),
            }
        )
    start, target = world([[0.0, 0.0], [length, 0.0]])
    return {
        "name": "random",
        "start": start,
        "target": target,
        "grid": {"lines": lines, "rows": rows, "y_bounds": [low, up]},
        "danger": {"beta": draw(st.floats(0.1, 10.0)), "sources": sources},
        "obstacles": obstacles,
    }


def feasible_path_sample(problem, rng, n: int) -> np.ndarray:
    """Up to ``n`` random paths with cr = 0 on ``problem``'s grid (empty if none exists).

    Rows of the waypoints are drawn backward from T over the rows reachable
    from S through free cells; each ordinate is uniform in its row, sometimes
    exactly on the row's lower edge, so paths graze occupied cells.
    """
    m, n_rows = problem.m, problem.n_rows
    r0 = int(problem.rows_of(np.zeros(1))[0])
    free = ~problem.occupancy  # (m + 1, n_rows)
    prefix = np.concatenate([np.zeros((m + 1, 1), int), np.cumsum(~free, axis=1)], axis=1)
    a, b = np.meshgrid(np.arange(n_rows), np.arange(n_rows), indexing="ij")
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    # ok[c, a, b]: a segment of column c from row a to row b meets no occupied cell.
    ok = (prefix[:, hi + 1] - prefix[:, lo]) == 0
    reach = [np.zeros(n_rows, bool)]
    reach[0][r0] = True
    for c in range(m):
        reach.append((reach[c][:, None] & ok[c]).any(axis=0))
    if not (reach[m][:, None] & ok[m][:, [r0]]).any():
        return np.empty((0, m))
    chosen = np.full((n, m + 2), r0)
    for i in range(m, 0, -1):
        allowed = reach[i][None, :] & ok[i][:, chosen[:, i + 1]].T  # (n, n_rows)
        keys = np.where(allowed, rng.random((n, n_rows)), -1.0)
        chosen[:, i] = keys.argmax(axis=1)
    rows = chosen[:, 1:-1]
    low, up = problem.y_bounds
    height = (up - low) / n_rows
    frac = np.where(rng.random(rows.shape) < 0.2, 0.0, rng.random(rows.shape))
    X = low + (rows + frac) * height
    # Keep only those that the problem's own row function agrees with.
    return X[problem.evaluate(X).G[:, 0] == 0]


def path_batches(m: int, low: float, up: float, max_rows: int = 20):
    """Batches (N, m) of ordinates in [low, up], with the bounds, 0 and repeats likely."""
    elements = st.one_of(st.sampled_from([low, up, 0.0]), st.floats(low, up))
    return st.integers(1, max_rows).flatmap(
        lambda n: hnp.arrays(np.float64, (n, m), elements=elements)
    )


# -- the world model -----------------------------------------------------------------


def path_planning(submodule: str = ""):
    """The path-planning plugin package as the registry imported it (or one of its submodules)."""
    import importlib
    import sys
    from pathlib import Path

    import pathbench

    root = Path(__file__).resolve().parents[1]
    entry = pathbench.get_registry(root).entry("problem", "paper-exp1")
    package = sys.modules[entry.factory.__module__]
    return importlib.import_module(f"{package.__name__}.{submodule}") if submodule else package


# Rounded to 1e-6, so a vertex is either exactly on a feature or clearly off it (the world
# counts anything within 1e-9 of a boundary as on it).
coordinates = st.floats(-60.0, 60.0, allow_nan=False, allow_infinity=False).map(
    lambda x: round(x, 6)
)


def polylines(max_rows: int = 8, max_vertices: int = 6):
    """Batches (N, V, 2) of polylines, V >= 2; repeated vertices (zero-length segments) occur."""

    @st.composite
    def build(draw):
        n = draw(st.integers(1, max_rows))
        v = draw(st.integers(2, max_vertices))
        pool = [[draw(coordinates), draw(coordinates)] for _ in range(draw(st.integers(1, 8)))]
        pts = [
            [
                draw(st.sampled_from(pool))
                if draw(st.booleans())
                else [draw(coordinates), draw(coordinates)]
                for _ in range(v)
            ]
            for _ in range(n)
        ]
        return np.array(pts, dtype=float)

    return build()


def _star(draw, centre, radius, convex: bool) -> np.ndarray:
    k = draw(st.integers(3, 7))
    gaps = np.array([draw(st.floats(0.6, 1.0)) for _ in range(k)])
    angles = draw(st.floats(0.0, 2 * np.pi)) + 2 * np.pi * np.cumsum(gaps) / gaps.sum()
    radii = radius * (
        np.ones(k) if convex else np.array([draw(st.floats(0.3, 1.0)) for _ in range(k)])
    )
    return np.asarray(centre) + radii[:, None] * np.column_stack([np.cos(angles), np.sin(angles)])


@st.composite
def polygon_worlds(draw, max_obstacles: int = 4):
    """A World with disjoint convex and non-convex (star) obstacles, and polylines whose
    vertices are often obstacle vertices (so they run along edges, along the chords of a
    non-convex obstacle's triangulation, and touch corners)."""
    World = path_planning("world").World

    import shapely

    polygons = []
    for _ in range(draw(st.integers(1, max_obstacles))):
        centre = [draw(st.floats(-30, 30)), draw(st.floats(-30, 30))]
        star = _star(draw, centre, draw(st.floats(2.0, 20.0)), draw(st.booleans()))
        # Disjoint obstacles only (those meeting an earlier one are left out).
        if not any(shapely.Polygon(star).intersects(shapely.Polygon(p)) for p in polygons):
            polygons.append(star)
    bounds = (
        -draw(st.floats(20, 60)),
        -draw(st.floats(20, 60)),
        draw(st.floats(20, 60)),
        draw(st.floats(20, 60)),
    )
    world = World((bounds[0], bounds[1]), (bounds[2], bounds[3]), bounds, polygons=polygons)
    corners = np.vstack(polygons)
    n = draw(st.integers(1, 6))
    v = draw(st.integers(2, 5))
    lines = np.empty((n, v, 2))
    for i in range(n):
        for j in range(v):
            if draw(st.booleans()):
                lines[i, j] = corners[draw(st.integers(0, len(corners) - 1))]
            else:
                lines[i, j] = [draw(coordinates), draw(coordinates)]
    return world, lines


@st.composite
def occupancy_rasters(draw, max_side: int = 7):
    """A small Raster: random occupancy, an integer origin and a power-of-two resolution, so
    half-cell coordinates are exact floats."""
    Raster = path_planning("world").Raster

    rows, cols = draw(st.integers(1, max_side)), draw(st.integers(1, max_side))
    density = draw(st.sampled_from([0.2, 0.4, 0.6]))
    bits = [draw(st.floats(0.0, 1.0)) < density for _ in range(rows * cols)]
    origin = (float(draw(st.integers(-3, 3))), float(draw(st.integers(-3, 3))))
    resolution = draw(st.sampled_from([0.5, 1.0, 2.0]))
    return Raster(np.array(bits).reshape(rows, cols), origin, resolution)


def lattice_polylines(raster, max_rows: int = 6, max_vertices: int = 5):
    """Polylines over a raster whose vertices are mostly on the half-cell lattice (cell centres,
    edges, corners, one cell beyond the raster), sometimes anywhere near it."""
    rows, cols = raster.shape
    x0, y0 = raster.origin
    res = raster.resolution
    xs = st.integers(-2, 2 * cols + 2).map(lambda k: x0 + k * res / 2)
    ys = st.integers(-2, 2 * rows + 2).map(lambda k: y0 + k * res / 2)
    fx = st.floats(x0 - res, x0 + (cols + 1) * res).map(lambda x: round(x, 6))
    fy = st.floats(y0 - res, y0 + (rows + 1) * res).map(lambda x: round(x, 6))
    vertex = st.one_of(st.tuples(xs, ys), st.tuples(xs, ys), st.tuples(fx, fy))

    @st.composite
    def build(draw):
        n = draw(st.integers(1, max_rows))
        v = draw(st.integers(2, max_vertices))
        return np.array([[draw(vertex) for _ in range(v)] for _ in range(n)], dtype=float)

    return build()


# -- declared parameters --------------------------------------------------------


@st.composite
def integer_constraints(draw):
    """``pathbench.params.Integer`` with each bound present or not, never an empty range."""
    from pathbench.params import Integer

    ge = draw(st.none() | st.integers(-1000, 1000))
    le = draw(st.none() | st.integers(ge if ge is not None else -1000, 1000))
    return Integer(ge=ge, le=le)


@st.composite
def real_constraints(draw):
    """``pathbench.params.Real`` with each bound absent, inclusive or exclusive, never empty."""
    from pathbench.params import Real

    bound = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)
    low, high = draw(st.none() | bound), draw(st.none() | bound)
    if low is not None and high is not None and high - low < 1.0:
        low, high = min(low, high), max(low, high) + 1.0  # room for values strictly inside
    low_key = draw(st.sampled_from(["ge", "gt"]))
    high_key = draw(st.sampled_from(["le", "lt"]))
    kwargs = {}
    if low is not None:
        kwargs[low_key] = low
    if high is not None:
        kwargs[high_key] = high
    return Real(**kwargs)


option_names = st.text(alphabet="abcdefghij-_", min_size=1, max_size=8)


def options_constraints():
    """``pathbench.params.Options`` over one to six distinct short names."""
    from pathbench.params import Options

    return st.lists(option_names, min_size=1, max_size=6, unique=True).map(Options)


def constraints():
    """Any constraint: a number, a flag, options, optional ones and unions of two."""
    from pathbench.params import AnyOf, Boolean, Optional

    simple = st.one_of(
        integer_constraints(), real_constraints(), options_constraints(), st.just(Boolean())
    )
    return st.one_of(
        simple,
        simple.map(Optional),
        st.tuples(simple, simple).map(lambda pair: AnyOf(*pair)),
    )
