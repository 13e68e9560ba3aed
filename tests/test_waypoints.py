"""The waypoint encoding: evaluation over the world, encode/to_world round trips, algorithms."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from strategies import path_planning

import pathbench
from pathbench import Budget
from pathbench.testing import check_problem

pp = path_planning()
MAPS = pp.SCENARIO_DIR.parent / "maps"


def scen_problem(name: str, pair: int, k: int = 4):
    return pathbench.load_problem(
        str(MAPS / f"{name}-random-1.scen"), pair=pair, encoding="waypoints", waypoints=k
    )


@pytest.fixture(scope="module")
def paper():
    return pathbench.load_problem("paper-exp1", encoding="waypoints", waypoints=8)


@pytest.fixture(scope="module")
def room():
    return scen_problem("room-32-32-4", 0, k=8)


def test_paper_scenario_in_waypoints(paper):
    assert (paper.n_var, paper.n_constr, paper.encoding) == (16, 1, "waypoints")
    assert paper.xl.tolist() == [0.0, -50.0] * 8 and paper.xu.tolist() == [100.0, 50.0] * 8
    rng = np.random.default_rng(0)
    X = paper.xl + rng.random((300, 16)) * (paper.xu - paper.xl)
    ev = paper.evaluate(X)
    polylines = paper.to_world(X)
    assert polylines.shape == (300, 10, 2)
    assert (polylines[:, 0] == [0.0, 0.0]).all() and (polylines[:, -1] == [100.0, 0.0]).all()
    length, danger = paper.world.objectives(polylines)
    np.testing.assert_array_equal(ev.F, np.column_stack([length, danger]))
    np.testing.assert_array_equal(ev.G[:, 0], paper.world.blocked_length(polylines))
    assert ev.feasible.tolist() == paper.exact_check(X).tolist()
    # A waypoint collides iff a segment it ends has positive blocked length.
    seg = paper.world.segments_blocked(polylines) > 0
    assert ev.extras["waypoint_collisions"].tolist() == (seg[:, :-1] | seg[:, 1:]).tolist()
    assert ev.extras["collisions"].shape == (300, 16)
    np.testing.assert_array_equal(ev.extras["collisions"][:, ::2], ev.extras["waypoint_collisions"])


def test_the_constraint_is_graded():
    """A V-shaped path dipping deeper into a square obstacle gets a larger G: a slope."""
    problem = pp.build_problem(
        {
            "start": [0.0, 3.0],
            "target": [10.0, 3.0],
            "encoding": "waypoints",
            "waypoints": 1,
            "obstacles": [{"vertices": [[4.0, -1.0], [6.0, -1.0], [6.0, 1.0], [4.0, 1.0]]}],
        },
        origin="v.toml",
    )
    X = np.array([[5.0, y] for y in (3.0, 0.9, 0.5, 0.0, -0.9)])
    G = problem.evaluate(X).G[:, 0]
    assert G[0] == 0.0 and np.all(np.diff(G) > 0)


def test_a_waypoint_problem_passes_the_problem_conformance_checks(room):
    check_problem(room)
    check_problem(pathbench.load_problem("paper-exp2", encoding="waypoints", waypoints=3))


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_encode_inverts_to_world(room, seed):
    """encode(to_world(X)) == X for any decision vector X in the bounds."""
    rng = np.random.default_rng(seed)
    X = room.xl + rng.random((5, room.n_var)) * (room.xu - room.xl)
    back, ok = room.encode(list(room.to_world(X)))
    assert ok.all()
    np.testing.assert_array_equal(back, X)


def test_encode_pads_short_paths_on_their_own_segments(room):
    line = room.to_world(np.tile([21.5, 24.5], (1, 8)))[0][[0, 1, -1]]  # S, one corner, T
    X, ok = room.encode([line])
    assert ok.all()
    padded = room.to_world(X)
    np.testing.assert_allclose(
        room.world.objectives(padded)[0], room.world.objectives(line[None])[0], rtol=1e-12
    )
    assert room.exact_check(X).tolist() == room.world.exact_feasible(line[None]).tolist()


def _grid_path(problem):
    """A shortest 8-connected path between cell centres that never cuts a corner (Dijkstra)."""
    occ = problem.world.raster.occupied
    rows, cols = occ.shape
    idx = np.arange(rows * cols).reshape(rows, cols)
    src, dst, w = [], [], []
    for dr, dc in [(0, 1), (1, 0), (1, 1), (1, -1)]:
        r0, r1 = max(0, -dr), rows - max(0, dr)
        c0, c1 = max(0, -dc), cols - max(0, dc)
        a = idx[r0:r1, c0:c1]
        b = idx[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
        ok = ~occ[r0:r1, c0:c1] & ~occ[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
        if dr and dc:  # both cells beside a diagonal move must be free
            ok &= ~occ[r0 + dr : r1 + dr, c0:c1] & ~occ[r0:r1, c0 + dc : c1 + dc]
        src += [a[ok]]
        dst += [b[ok]]
        w += [np.full(ok.sum(), np.hypot(dr, dc))]
    src, dst, w = np.concatenate(src), np.concatenate(dst), np.concatenate(w)
    graph = coo_matrix((np.r_[w, w], (np.r_[src, dst], np.r_[dst, src])), shape=(idx.size,) * 2)
    start = idx[int(problem.start[1]), int(problem.start[0])]
    goal = idx[int(problem.target[1]), int(problem.target[0])]
    dist, pred = dijkstra(graph.tocsr(), indices=start, return_predecessors=True)
    path = [goal]
    while path[-1] != start:
        path.append(pred[path[-1]])
    cells = np.array(path[::-1])
    return np.column_stack([cells % cols + 0.5, cells // cols + 0.5]), dist[goal]


def test_encode_simplifies_a_long_grid_path_keeping_it_free_and_no_longer(room):
    """A Moving AI optimal grid path (many vertices) becomes K waypoints: still exactly free,
    no longer; and the grid path's length is the scenario's octile optimum."""
    line, length = _grid_path(room)
    assert length == pytest.approx(room.parameters["octile_optimal"], abs=1e-6)
    assert room.world.exact_feasible(line[None]).all()
    wide = scen_problem("room-32-32-4", 0, k=12)
    assert len(line) - 2 > wide.k
    X, ok = wide.encode([line])
    assert ok.all()
    ev = wide.evaluate(X)
    assert ev.feasible.all() and wide.exact_check(X).all()
    assert ev.F[0, 0] <= length + 1e-9
    # Removing vertices alone cannot bring this path round the doorways' corners with 8.
    _, ok = room.encode([line])
    assert ok.tolist() == [False]


def test_encode_refuses_paths_not_from_s_to_t(room):
    _, ok = room.encode([np.array([[0.5, 0.5], [9.5, 31.5]]), np.array([room.start])])
    assert ok.tolist() == [False, False]


@pytest.mark.parametrize("name", ["mpso", "nsga2"])
def test_algorithms_find_exactly_free_paths_on_a_sample_map(name):
    problem = scen_problem("random-32-32-10", 0, k=4)
    result = pathbench.load_algorithm(name).run(problem, seed=0, budget=Budget(generations=60))
    assert len(result.X) > 0
    assert problem.exact_check(result.X).all()
    assert problem.evaluate(result.X).feasible.all()
