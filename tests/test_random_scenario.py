"""The random scenario family: validity, determinism by seed, parameters, scale."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import pathbench
from pathbench import ValidationError

ROOT = Path(__file__).resolve().parents[1]
REGISTRY = pathbench.get_registry(ROOT)
rs = sys.modules[REGISTRY.entry("problem", "random").factory.__module__]
pp = sys.modules[REGISTRY.entry("problem", "paper-exp1").factory.__module__]


def random_problem(**params):
    return REGISTRY.load_problem("random", **params)


def endpoint_cells(problem):
    """The grid cells of S and T in the S-T frame, as shapely boxes."""
    row = int(problem.rows_of(np.zeros(1))[0])
    x, y = problem.x_lines, problem.y_edges
    return [
        shapely.box(x[0], y[row], x[1], y[row + 1]),
        shapely.box(x[-2], y[row], x[-1], y[row + 1]),
    ]


def assert_valid(problem, obstacles: int, sources: int) -> None:
    assert problem.n_obstacles == obstacles and len(problem.sources_st) == sources
    low, up = problem.y_bounds
    polygons = [shapely.Polygon(v) for v in problem.obstacles_st]
    cells = endpoint_cells(problem)
    for k, (vertices, polygon) in enumerate(zip(problem.obstacles_st, polygons, strict=True)):
        assert polygon.is_valid and polygon.area > 0, k
        assert shapely.LinearRing(vertices).is_simple, k
        assert np.all((vertices[:, 1] >= low) & (vertices[:, 1] <= up)), k
        assert np.all((vertices[:, 0] >= 0) & (vertices[:, 0] <= problem.length)), k
        assert not any(polygon.intersects(cell) for cell in cells), k
    for source in problem.sources_st:
        assert not any(p.intersects(shapely.Point(source)) for p in polygons)
    row = int(problem.rows_of(np.zeros(1))[0])
    assert not problem.occupancy[0, row] and not problem.occupancy[-1, row]
    ev = problem.evaluate(np.zeros((1, problem.m)))
    assert np.all(np.isfinite(ev.F))


@settings(max_examples=40)
@given(
    seed=st.integers(0, 2**32 - 1),
    obstacles=st.integers(0, 25),
    sources=st.integers(0, 4),
    radius=st.floats(0.5, 20.0),
    spread=st.floats(0.0, 10.0),
)
def test_every_seed_gives_a_valid_scenario(seed, obstacles, sources, radius, spread):
    """For any seed and sizes, the scenario has the asked counts and valid, well-placed parts."""
    size = [radius, min(radius + spread, 40.0)]
    problem = random_problem(seed=seed, obstacles=obstacles, sources=sources, size=size)
    assert_valid(problem, obstacles, sources)


def test_the_data_passes_the_file_validation():
    """The generated data is a scenario file's structure, accepted by the file loader's rules."""
    data = rs.random_scenario_data(seed=5, obstacles=9, sources=3)
    problem = pp.build_problem(data, origin="copy.toml")
    direct = random_problem(seed=5, obstacles=9, sources=3)
    np.testing.assert_array_equal(problem.occupancy, direct.occupancy)


def test_same_seed_same_scenario():
    a = rs.random_scenario_data(seed=11, obstacles=12)
    b = rs.random_scenario_data(seed=11, obstacles=12)
    assert a == b
    np.random.random()  # the global generator is not used
    assert rs.random_scenario_data(seed=11, obstacles=12) == a


def test_different_seeds_differ():
    scenarios = [rs.random_scenario_data(seed=s)["obstacles"] for s in range(10)]
    assert all(scenarios[i] != scenarios[j] for i in range(10) for j in range(i))


def test_defaults_and_grid_parameters():
    problem = random_problem()
    assert (problem.n_obstacles, len(problem.sources_st)) == (6, 2)
    assert (problem.m, problem.n_rows) == (9, 100)
    fine = random_problem(lines=19, rows=200)
    assert (fine.m, fine.n_rows) == (19, 200)


def test_a_fixed_radius_is_accepted():
    problem = random_problem(size=5.0, obstacles=4)
    for vertices in problem.obstacles_st:
        centre_span = np.ptp(vertices, axis=0).max()
        assert centre_span <= 10.0 + 1e-9


@pytest.mark.parametrize(
    ("params", "match"),
    [
        ({"obstacles": -1}, "obstacles"),
        ({"obstacles": 2.5}, "obstacles"),
        ({"sources": True}, "sources"),
        ({"seed": -4}, "seed"),
        ({"size": [5.0, 2.0]}, "size"),
        ({"size": 0.0}, "size"),
        ({"size": 60.0}, "size"),
        ({"size": "big"}, "size"),
        ({"lines": 0}, "lines"),
        ({"rows": 0}, "rows"),
        ({"obstacle": 3}, "obstacles"),
    ],
)
def test_bad_parameters_are_refused(params, match):
    with pytest.raises(ValidationError, match=match):
        random_problem(**params)


def test_builds_600_obstacles():
    # Its set-up time is measured in benchmarks/bench_scaling.py, not asserted here.
    problem = random_problem(obstacles=600, seed=3)
    assert_valid(problem, 600, 2)
