"""The waypoint encoding's detour-graded violation (``violation = "detour"``).

References: the problem's own G (length inside obstacles) for the feasible set,
scipy's all-pairs shortest paths on the same grid for the landmark bound.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse.csgraph import dijkstra
from strategies import path_planning

import pathbench
from pathbench import ValidationError

pp = path_planning()
detour = path_planning("detour")
seeding = path_planning("seeding")
MAPS = pp.SCENARIO_DIR.parent / "maps"

# A 12 x 7 room split by a wall at column 6 with a one-cell door in its top row (the
# file's first row is the top: y in [6, 7]).
DOOR_MAP = """type octile
height 7
width 12
map
............
......@.....
......@.....
......@.....
......@.....
......@.....
......@.....
"""


def door_problem(tmp_path, violation="detour", k=1):
    (tmp_path / "door.map").write_text(DOOR_MAP)
    (tmp_path / "door.toml").write_text(
        'map = "door.map"\nstart = [1.5, 3.5]\ntarget = [10.5, 3.5]\n'
        f'encoding = "waypoints"\nwaypoints = {k}\nviolation = "{violation}"\n'
    )
    return pathbench.load_problem(str(tmp_path / "door.toml"))


def room(violation: str):
    return pathbench.load_problem(
        str(pp.SCENARIO_DIR.parent / "maps" / "room-32-32-4.map"),
        start=[1.5, 1.5],
        target=[30.5, 30.5],
        violation=violation,
    )


@pytest.fixture(scope="module")
def rooms():
    return room("length"), room("detour")


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), near=st.booleans())
def test_detour_keeps_the_feasible_paths_and_the_objectives(rooms, seed, near):
    """Same F, same feasibility, same exact check; G is 0 exactly where the length G is,
    and never below it."""
    plain, graded = rooms
    rng = np.random.default_rng(seed)
    X = rng.uniform(plain.xl, plain.xu, size=(64, plain.n_var))
    if near:  # waypoints on the straight line, nudged: many feasible and near-feasible paths
        t = np.linspace(0, 1, plain.k + 2)[1:-1]
        line = plain.start + t[:, None] * (plain.target - plain.start)
        X = np.clip(line.ravel() + rng.normal(0, 1.0, size=X.shape), plain.xl, plain.xu)
    a, b = plain.evaluate(X), graded.evaluate(X)
    np.testing.assert_array_equal(a.F, b.F)
    np.testing.assert_array_equal(a.feasible, b.feasible)
    np.testing.assert_array_equal(a.G[:, 0] == 0, b.G[:, 0] == 0)
    assert np.all(b.G[:, 0] >= a.G[:, 0] - 1e-12)
    np.testing.assert_array_equal(plain.exact_check(X), graded.exact_check(X))
    np.testing.assert_array_equal(a.extras["waypoint_collisions"], b.extras["waypoint_collisions"])


def test_landmark_bound_never_exceeds_the_grid_distance(rooms):
    """The ALT bound against scipy's all-pairs distances on the same grid, and exact where
    one end is a landmark (the target's cell)."""
    _, graded = rooms
    field = graded._detour
    grid = seeding.search_of(graded).grid
    free = np.flatnonzero(~grid.blocked.ravel())
    every = dijkstra(seeding.grid_graph(~grid.blocked, grid.cell), directed=True, indices=free)
    rng = np.random.default_rng(1)
    i, j = rng.integers(0, len(free), size=(2, 4000))
    true = every[i, free[j]]
    bound = field.lower_bound(free[i], free[j])
    joined = np.isfinite(true)
    assert joined.mean() > 0.9
    assert np.all(bound[joined] <= true[joined] * (1 + 1e-6) + 1e-4)
    target = int(field.cells(graded.target[None])[0])
    to_target = every[:, target]
    np.testing.assert_allclose(
        field.lower_bound(free, np.full(len(free), target))[np.isfinite(to_target)],
        to_target[np.isfinite(to_target)],
        rtol=1e-6,
        atol=1e-5,  # kept as float32
    )
    assert field.landmarks == detour.LANDMARKS + 2


def test_detour_grows_with_the_distance_from_the_door_where_the_length_does_not(tmp_path):
    """One waypoint beside a wall: crossing it further from the door costs the same length
    inside the wall, but a longer detour, so the graded G has the slope the length lacks."""
    plain, graded = door_problem(tmp_path, "length"), door_problem(tmp_path)
    # the waypoint right of the wall at heights 0.5 .. 4.5 (the door is the top row, y in [6, 7])
    heights = np.array([0.5, 1.5, 2.5, 3.5, 4.5])
    X = np.column_stack([np.full(len(heights), 7.5), heights])
    assert not plain.evaluate(X).feasible.any()
    g_len = plain.evaluate(X).G[:, 0]
    g_det = graded.evaluate(X).G[:, 0]
    assert np.all(np.diff(g_det) < 0)  # nearer the door (higher), smaller
    assert np.ptp(g_len) < 0.3 * np.ptp(g_det)
    through = np.array([[6.5, 6.5]])  # through the door: feasible, 0 under both
    assert plain.evaluate(through).feasible[0] and graded.evaluate(through).G[0, 0] == 0.0


def test_detour_is_a_scenario_key_an_option_and_checked(tmp_path):
    graded = door_problem(tmp_path)
    assert graded.violation == "detour" and graded.parameters["violation"] == "detour"
    plain = door_problem(tmp_path, "length")
    assert "violation" not in plain.parameters  # the default leaves a problem's hash alone
    again = plain.with_encoding("waypoints", violation="detour")
    assert again.violation == "detour"
    with pytest.raises(ValidationError, match=r"violation.*'detuor'.*did you mean 'detour'"):
        door_problem(tmp_path, "detuor")
    with pytest.raises(ValidationError, match=r"violation.*applies to the waypoints encoding"):
        pathbench.load_problem(str(pp.SCENARIO_DIR / "paper-exp1.toml"), violation="detour")
    with pytest.raises(ValidationError, match=r"applies to the waypoints encoding only"):
        again.with_encoding("lines", violation="detour")


def test_detour_on_a_polygon_world_keeps_feasibility():
    """The paper's scenario in the waypoints encoding: the grid is the rasterised polygons."""
    plain = pathbench.load_problem(str(pp.SCENARIO_DIR / "paper-exp1.toml"), encoding="waypoints")
    graded = plain.with_encoding("waypoints", violation="detour")
    rng = np.random.default_rng(3)
    X = rng.uniform(plain.xl, plain.xu, size=(500, plain.n_var))
    a, b = plain.evaluate(X), graded.evaluate(X)
    np.testing.assert_array_equal(a.feasible, b.feasible)
    assert (b.G[:, 0] >= a.G[:, 0] - 1e-12).all() and (b.G[~a.feasible, 0] > 0).all()
