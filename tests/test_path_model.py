"""The path-planning model: objectives, blocked degree, collisions, frames, drawing."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from matplotlib.figure import Figure
from strategies import feasible_path_sample, path_batches, path_scenario_data

import pathbench

ROOT = Path(__file__).resolve().parents[1]
pp = sys.modules[pathbench.get_registry(ROOT).entry("problem", "paper-exp1").factory.__module__]
PAPER = {
    name: pp.load_scenario(pp.SCENARIO_DIR / f"{name}.toml")
    for name in ("paper-exp1", "paper-exp2")
}


def small(sources=(), obstacles=(), **grid):
    """A scenario from S=(0,0) to T=(10,0) with the given sources and obstacles."""
    data = {
        "start": [0.0, 0.0],
        "target": [10.0, 0.0],
        "grid": {"lines": 1, "rows": 4, "y_bounds": [-4.0, 4.0], **grid},
        "danger": {"beta": 2.0, "sources": list(sources)},
        "obstacles": [{"vertices": v} for v in obstacles],
    }
    return pp.build_problem(data, origin="small.toml")


def build_or_reject(data):
    try:
        return pp.build_problem(data, origin="random.toml")
    except pathbench.ValidationError:
        assume(False)


# -- hand-computed cases ------------------------------------------------------


def test_straight_path_on_paper_exp1_by_hand():
    """y = 0 has length L = 100; its row-50 cells (y in [0, 1]) are occupied in columns
    2, 5, 6, 7."""
    problem = PAPER["paper-exp1"]
    ev = problem.evaluate(np.zeros(9))
    assert ev.F[0, 0] == 100.0
    # Column 2: obstacles[0] spans x 20..30 across y = 0. Columns 5 and 6: obstacles[2]
    # spans x 50.1..70.3 there. Column 7: obstacles[2]'s vertex (70.257, 0.0853) pokes
    # past x = 70 inside row 50. So GV = 4 of GS = 10 cells.
    assert list(np.flatnonzero(problem.occupancy[:, 50])) == [2, 5, 6, 7]
    assert ev.G[0, 0] == pytest.approx(0.4, abs=1e-15)
    # Nearest source: (69.971, 6.3993), at distance 6.3993 in (5, 15); the other is 9.6416 away.
    assert ev.F[0, 1] == pytest.approx(math.exp(-3.0 * (6.3993 - 5.0) / 10.0), rel=1e-12)
    # Segments 2, 5, 6, 7 collide; their inner endpoints are waypoints 2, 3, 5, 6, 7, 8.
    assert list(np.flatnonzero(ev.extras["collisions"][0]) + 1) == [2, 3, 5, 6, 7, 8]


@pytest.mark.parametrize(
    ("at", "expected"),
    [
        ([5.0, 3.0], 1.0),  # exactly d_min
        ([5.0, 2.0], 1.0),  # inside d_min
        ([5.0, 4.5], math.exp(-2.0 * (4.5 - 3.0) / (7.0 - 3.0))),  # between
        ([5.0, 7.0], 0.0),  # exactly d_max
        ([5.0, -9.0], 0.0),  # beyond d_max
        ([-6.0, 0.0], math.exp(-2.0 * (6.0 - 3.0) / 4.0)),  # nearest point is the endpoint S
    ],
)
def test_danger_of_one_source_by_hand(at, expected):
    """On the straight path the distance to (5, d) is |d|; F has docs/model.md's three cases."""
    problem = small(sources=[{"at": at, "d_min": 3.0, "d_max": 7.0}], rows=1)
    assert problem.evaluate(np.zeros(1)).F[0, 1] == pytest.approx(expected, rel=1e-14, abs=0)


def test_danger_degree_is_the_worst_source_and_zero_without_sources():
    sources = [
        {"at": [5.0, 5.0], "d_min": 3.0, "d_max": 7.0},
        {"at": [5.0, -4.0], "d_min": 3.0, "d_max": 7.0},
    ]
    assert small(sources=sources).evaluate([0.0]).F[0, 1] == pytest.approx(math.exp(-2.0 * 1 / 4))
    assert small().evaluate([[0.0], [3.0]]).F[:, 1].tolist() == [0.0, 0.0]


def test_blocked_degree_by_hand():
    """Three columns of width 10/3 and four rows of height 2; one occupied cell in
    columns 1 and 2."""
    problem = small(
        obstacles=[
            [[4.0, 0.5], [6.0, 0.5], [6.0, 1.5], [4.0, 1.5]],  # column 1, row 2 (y in [0, 2])
            [[7.0, -3.5], [9.0, -3.5], [9.0, -2.5], [7.0, -2.5]],  # column 2, row 0
        ],
        lines=2,
    )
    assert problem.occupancy.tolist() == [
        [False] * 4,
        [False, False, True, False],
        [True] + [False] * 3,
    ]
    X = [[0.0, 0.0], [-3.0, -3.0], [3.9, 4.0], [0.0, -3.0], [-3.0, 3.9], [-1.0, -1.0]]
    ev = problem.evaluate(X)
    # Rows passed per column, e.g. for (-3, -3): column 0 rows 0..2, column 1 row 0,
    # column 2 rows 0..2, so GS = 7 with one occupied cell (column 2, row 0).
    # y = 4.0 is clamped to the top row 3.
    assert ev.G[:, 0].tolist() == pytest.approx([1 / 3, 1 / 7, 0 / 5, 2 / 7, 1 / 9, 0 / 5])
    assert ev.extras["collisions"].tolist() == [
        [True, True],
        [False, True],
        [False, False],
        [True, True],
        [True, True],
        [False, False],
    ]


def test_touching_an_obstacle_does_not_occupy_a_cell():
    """An obstacle whose edges lie on grid lines occupies exactly the cells it covers."""
    problem = small(obstacles=[[[5.0, 2.0], [10.0, 2.0], [10.0, 4.0], [5.0, 4.0]]])
    assert problem.occupancy.tolist() == [[False] * 4, [False, False, False, True]]


# -- structure ----------------------------------------------------------------


def test_problem_attributes_on_the_paper_defaults():
    problem = PAPER["paper-exp1"]
    assert (problem.n_var, problem.n_obj, problem.n_constr) == (9, 2, 1)
    assert problem.xl.tolist() == [-50.0] * 9 and problem.xu.tolist() == [50.0] * 9
    assert problem.default_generations == 300
    assert problem.name == "paper-exp1"
    assert problem.n_rows == 100 and problem.m == 9 and problem.y_bounds == (-50.0, 50.0)
    assert problem.beta == 3.0 and problem.n_obstacles == 6
    assert problem.occupancy.shape == (10, 100)
    assert problem.sources.positions.shape == (2, 2)
    assert problem.parameters["lines"] == 9 and problem.parameters["rows"] == 100
    assert len(problem.parameters["obstacles"]) == 6


def test_load_problem_with_overrides():
    problem = pathbench.get_registry(ROOT).load_problem("paper-exp1", lines=19, rows=200)
    assert problem.n_var == 19 and problem.occupancy.shape == (20, 200)
    ev = problem.evaluate(np.zeros((3, 19)))
    assert ev.F.shape == (3, 2) and ev.extras["collisions"].shape == (3, 19)


def test_to_world_includes_start_and_target():
    problem = small()
    world = problem.to_world([[1.0], [-2.0]])
    assert world.shape == (2, 3, 2)
    assert world[:, 0].tolist() == [[0.0, 0.0]] * 2 and world[:, -1].tolist() == [[10.0, 0.0]] * 2
    assert world[1, 1].tolist() == [5.0, -2.0]


# -- properties ---------------------------------------------------------------


@settings(max_examples=40)
@given(name=st.sampled_from(sorted(PAPER)), X=path_batches(9, -50.0, 50.0))
def test_batch_equals_row_by_row(name, X):
    """Evaluating a batch gives, row for row, what evaluating each path alone gives."""
    problem = PAPER[name]
    ev = problem.evaluate(X)
    for i, x in enumerate(X):
        one = problem.evaluate(x)
        assert np.array_equal(one.F[0], ev.F[i]) and np.array_equal(one.G[0], ev.G[i])
        assert np.array_equal(one.extras["collisions"][0], ev.extras["collisions"][i])


@settings(max_examples=40)
@given(name=st.sampled_from(sorted(PAPER)), X=path_batches(9, -50.0, 50.0, max_rows=5))
def test_objectives_equal_shapely_geometry(name, X):
    """D is shapely's length of the world polyline and DF follows shapely's source distances."""
    problem = PAPER[name]
    ev = problem.evaluate(X)
    positions, d_min, d_max = problem.sources
    for i, path in enumerate(problem.to_world(X)):
        line = shapely.LineString(path)
        d = shapely.distance(line, shapely.points(positions))
        graded = np.exp(-problem.beta * (d - d_min) / (d_max - d_min))
        danger = np.where(d <= d_min, 1.0, np.where(d >= d_max, 0.0, graded)).max()
        assert ev.F[i, 0] == pytest.approx(line.length, rel=1e-12)
        assert ev.F[i, 1] == pytest.approx(danger, rel=1e-9, abs=1e-12)


@settings(max_examples=30)
@given(
    name=st.sampled_from(sorted(PAPER)),
    theta=st.floats(0.0, 2 * np.pi),
    shift=st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)),
    seed=st.integers(0, 2**32 - 1),
)
def test_rigid_motion_of_the_scenario_changes_nothing(name, theta, shift, seed):
    """Rotating and translating a whole scenario leaves objectives, cr and collisions unchanged."""
    problem = PAPER[name]
    rot = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])

    def move(points):
        return (np.asarray(points, dtype=float) @ rot.T + np.asarray(shift)).tolist()

    p = problem.parameters
    data = {
        "start": move(p["start"]),
        "target": move(p["target"]),
        "grid": {"lines": p["lines"], "rows": p["rows"], "y_bounds": p["y_bounds"]},
        "danger": {
            "beta": p["beta"],
            "sources": [{**s, "at": move(s["at"])} for s in p["sources"]],
        },
        "obstacles": [{"vertices": move(v)} for v in p["obstacles"]],
    }
    moved = pp.build_problem(data, origin="moved.toml")
    assert np.array_equal(moved.occupancy, problem.occupancy)
    rng = np.random.default_rng(seed)
    X = np.vstack([rng.uniform(-50, 50, (20, 9)), feasible_path_sample(problem, rng, 20)])
    a, b = problem.evaluate(X), moved.evaluate(X)
    np.testing.assert_allclose(b.F, a.F, rtol=1e-9, atol=1e-12)
    assert np.array_equal(a.G, b.G)
    assert np.array_equal(a.extras["collisions"], b.extras["collisions"])
    np.testing.assert_allclose(moved.to_world(X), move(problem.to_world(X)), atol=1e-9)


def _collisions_by_definition(problem, X):
    """Waypoints 1..m that end a segment passing an occupied cell, one path at a time."""
    out = np.zeros(X.shape, dtype=bool)
    for p, x in enumerate(X):
        y = np.concatenate([[0.0], x, [0.0]])
        rows = problem.rows_of(y)
        for i in range(problem.m + 1):
            lo, hi = sorted((rows[i], rows[i + 1]))
            if problem.occupancy[i, lo : hi + 1].any():
                for k in (i, i + 1):
                    if 1 <= k <= problem.m:
                        out[p, k - 1] = True
    return out


@settings(max_examples=40)
@given(data=path_scenario_data(), seed=st.integers(0, 2**32 - 1))
def test_collisions_and_cr_follow_their_definition(data, seed):
    """The collision mask marks exactly the endpoints of colliding segments, and cr = 0 iff
    none collide."""
    problem = build_or_reject(data)
    rng = np.random.default_rng(seed)
    low, up = problem.y_bounds
    X = np.vstack([rng.uniform(low, up, (15, problem.m)), feasible_path_sample(problem, rng, 5)])
    ev = problem.evaluate(X)
    assert np.array_equal(ev.extras["collisions"], _collisions_by_definition(problem, X))
    assert np.all((ev.G >= 0) & (ev.G <= 1))
    assert np.array_equal(ev.G[:, 0] == 0, ~ev.extras["collisions"].any(axis=1))


# -- drawing ------------------------------------------------------------------


def test_draw_puts_everything_on_the_given_axes():
    problem = PAPER["paper-exp2"]
    fig = Figure()
    ax = fig.add_subplot()
    X = np.zeros((3, 9))
    out = problem.draw(ax, X, grid=True, path_kwargs={"color": "black"})
    assert out is ax
    # Six obstacles plus two rings per source.
    assert len(ax.patches) == 6 + 2 * 2
    assert len(ax.collections) == 2  # the grid lines and the paths
    assert ax.get_aspect() == 1.0
    assert ax.get_xlabel() and ax.get_ylabel()
    fig.savefig(__import__("io").BytesIO(), format="png")


def test_large_batches_equal_their_parts():
    """A batch larger than the evaluation's internal block gives what its parts give."""
    problem = PAPER["paper-exp2"]
    X = np.random.default_rng(7).uniform(-50.0, 50.0, (10_001, 9))
    whole = problem.evaluate(X)
    parts = pathbench.Evaluation.concatenate(
        [problem.evaluate(X[i : i + 999]) for i in range(0, len(X), 999)]
    )
    assert np.array_equal(whole.F, parts.F) and np.array_equal(whole.G, parts.G)
    assert np.array_equal(whole.extras["collisions"], parts.extras["collisions"])
    assert problem.evaluate(np.empty((0, 9))).F.shape == (0, 2)
