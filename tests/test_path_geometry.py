"""Geometry of the path problem: the S-T frame, polygon checks, the grid against exact geometry."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from strategies import feasible_path_sample, path_scenario_data

import pathbench

ROOT = Path(__file__).resolve().parents[1]
pp = sys.modules[pathbench.get_registry(ROOT).entry("problem", "paper-exp1").factory.__module__]
geometry = sys.modules[pp.__name__ + ".geometry"]
PAPER = {
    name: pp.load_scenario(pp.SCENARIO_DIR / f"{name}.toml")
    for name in ("paper-exp1", "paper-exp2")
}

coordinates = st.floats(-1e3, 1e3)
points = st.tuples(coordinates, coordinates)


@given(start=points, target=points, cloud=st.lists(points, min_size=1, max_size=6))
def test_frame_is_an_isometry_that_round_trips(start, target, cloud):
    """to_world inverts to_local, S maps to the origin, T to (L, 0), and distances are kept."""
    assume(np.hypot(target[0] - start[0], target[1] - start[1]) > 1e-3)
    frame = geometry.Frame(start, target)
    cloud = np.array(cloud)
    local = frame.to_local(cloud)
    np.testing.assert_allclose(frame.to_world(local), cloud, atol=1e-9)
    np.testing.assert_allclose(
        frame.to_local(np.array([start, target])), [[0, 0], [frame.length, 0]], atol=1e-9
    )
    d_world = np.linalg.norm(cloud[:, None] - cloud[None], axis=2)
    d_local = np.linalg.norm(local[:, None] - local[None], axis=2)
    np.testing.assert_allclose(d_local, d_world, atol=1e-9)


def test_frame_y_axis_is_counter_clockwise():
    frame = geometry.Frame((1.0, 1.0), (1.0, 5.0))  # x axis points up, so y points left
    np.testing.assert_allclose(frame.to_local([[0.0, 1.0]]), [[0.0, 1.0]], atol=1e-15)


@pytest.mark.parametrize(
    ("vertices", "defect"),
    [
        ([[0, 0], [1, 0]], "polygon has 2 vertices; at least 3 are needed"),
        ([[0, 0], [1, 1], [2, 2]], "zero area"),
        ([[0, 0], [1, 1], [1, 0], [0, 1]], "self-intersects"),
        ([[0, 0], [2, 0], [2, 2], [0, 2], [1, -1]], "self-intersects"),
    ],
)
def test_polygon_defects(vertices, defect):
    assert any(defect in d for d in geometry.polygon_defects(np.array(vertices, dtype=float)))


def test_simple_polygons_have_no_defects():
    notched = np.array([[0, 0], [2, 0], [1, 1], [2, 2], [0, 2]], dtype=float)
    assert geometry.polygon_defects(notched) == []


def test_occupancy_matches_cell_by_cell_areas():
    """Occupied iff the exact intersection area with some obstacle is positive, cell by cell."""
    for problem in PAPER.values():
        expected = np.zeros_like(problem.occupancy)
        polygons = [shapely.Polygon(v) for v in problem.obstacles_st]
        for c in range(problem.m + 1):
            for r in range(problem.n_rows):
                cell = shapely.box(
                    problem.x_lines[c],
                    problem.y_edges[r],
                    problem.x_lines[c + 1],
                    problem.y_edges[r + 1],
                )
                expected[c, r] = any(cell.intersection(p).area > 1e-9 for p in polygons)
        assert np.array_equal(problem.occupancy, expected)


def test_exact_check_treats_touching_as_outside():
    problem = pp.build_problem(
        {
            "start": [0.0, 0.0],
            "target": [10.0, 0.0],
            "grid": {"lines": 3, "rows": 2, "y_bounds": [-5.0, 5.0]},
            "obstacles": [{"vertices": [[4.0, 2.0], [6.0, 2.0], [5.0, 4.0]]}],
        },
        origin="touch.toml",
    )
    # A V touching the bottom edge at (5, 2), a run along that edge: touching only.
    X = [[1.0, 2.0, 1.0], [2.0, 2.0, 2.0], [3.0, 3.0, 3.0], [-5.0, -5.0, -5.0], [1.0, 3.0, 1.0]]
    assert problem.exact_check(X).tolist() == [True, True, False, True, False]


def _assert_conservative(problem, X):
    feasible = problem.evaluate(X).G[:, 0] == 0
    outside = problem.exact_check(X)
    bad = np.flatnonzero(feasible & ~outside)
    assert bad.size == 0, (
        f"{problem.name}: cr = 0 but the path enters an obstacle: {X[bad[0]].tolist()}"
    )


@settings(max_examples=20)
@given(name=st.sampled_from(sorted(PAPER)), seed=st.integers(0, 2**32 - 1))
def test_grid_is_conservative_on_the_paper_scenarios(name, seed):
    """A path with cr = 0 never enters an obstacle's interior by exact geometry (paper
    scenarios)."""
    problem = PAPER[name]
    rng = np.random.default_rng(seed)
    X = feasible_path_sample(problem, rng, 200)
    assert len(X) > 0
    _assert_conservative(problem, X)


@settings(max_examples=15)
@given(seed=st.integers(0, 2**32 - 1), lines=st.integers(1, 12), rows=st.integers(1, 150))
def test_grid_is_conservative_on_other_grids_of_the_paper(seed, lines, rows):
    """Conservativeness holds for any grid resolution on paper-exp1, not only the default one."""
    try:
        problem = pp.load_scenario(pp.SCENARIO_DIR / "paper-exp1.toml", lines=lines, rows=rows)
    except pathbench.ValidationError:
        assume(False)
    X = feasible_path_sample(problem, np.random.default_rng(seed), 100)
    _assert_conservative(problem, X)


@settings(max_examples=60)
@given(data=path_scenario_data(min_obstacles=1), seed=st.integers(0, 2**32 - 1))
def test_grid_is_conservative_on_random_scenarios(data, seed):
    """A path with cr = 0 never enters an obstacle's interior, on random small scenarios in any
    frame."""
    try:
        problem = pp.build_problem(data, origin="random.toml")
    except pathbench.ValidationError:
        assume(False)
    rng = np.random.default_rng(seed)
    low, up = problem.y_bounds
    X = np.vstack([rng.uniform(low, up, (100, problem.m)), feasible_path_sample(problem, rng, 100)])
    _assert_conservative(problem, X)
