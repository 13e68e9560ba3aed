"""danger-sweep's per-problem visibility graph, its anytime order and its early stop.

The graph built once from the obstacles and asked for paths among extra
polygons must give the shortest path of a brute-force visibility graph over
every vertex of both (shapely's line of sight); the sweep's fronts at the
suite study's settings must be no worse than those of the solver that
rebuilt the whole graph for every cap (hypervolumes recorded from it).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from test_sweep import REGISTRY, brute_shortest, path_length, shapely_free, sweep

from pathbench import Budget
from pathbench.indicators import hypervolume

TOL = 1e-9


@st.composite
def worlds_with_extras(draw):
    """Up to three rectangles and triangles in a 10 x 10 box and two sets of up to two octagons
    (the extras of two caps, overlapping the obstacles at will); S and T free of all."""
    obstacles = []
    for _ in range(draw(st.integers(1, 3))):
        x, y = draw(st.integers(1, 7)), draw(st.integers(1, 7))
        w, h = draw(st.integers(1, 3)), draw(st.integers(1, 3))
        if draw(st.booleans()):
            obstacles.append(np.array([[x, y], [x + w, y], [x + w, y + h], [x, y + h]], float))
        else:
            top = x + draw(st.integers(0, w))
            obstacles.append(np.array([[x, y], [x + w, y], [top, y + h]], float))
    caps = []
    for _ in range(2):
        extras = []
        for _ in range(draw(st.integers(0, 2))):
            centre = [draw(st.floats(1.0, 9.0)), draw(st.floats(1.0, 9.0))]
            extras += sweep.circumscribed_polygons([centre], [draw(st.floats(0.3, 2.0))], 8)
        caps.append(extras)
    start = np.array([draw(st.floats(0.0, 10.0)), draw(st.floats(0.0, 10.0))])
    target = np.array([draw(st.floats(0.0, 10.0)), draw(st.floats(0.0, 10.0))])
    union = shapely.unary_union([shapely.Polygon(p) for p in obstacles + caps[0] + caps[1]])
    box = shapely.box(0.0, 0.0, 10.0, 10.0)
    for p in (start, target):
        # Clear of the polygons and the bounds' edges by more than the graph's tolerances:
        # an end 1e-9 off the frame, with its segment along it, is a case the graph
        # answers conservatively (a longer free path), not the exact shortest.
        point = shapely.Point(p)
        assume(shapely.distance(union, point) > 1e-6)
        assume(shapely.distance(box.exterior, point) > 1e-6)
    return (0.0, 0.0, 10.0, 10.0), obstacles, caps, start, target


@settings(max_examples=60, deadline=None)
@given(worlds_with_extras())
def test_graph_built_once_gives_the_brute_force_shortest_path_for_each_cap(world):
    bounds, obstacles, caps, start, target = world
    graph = sweep.VisibilityGraph(start, target, bounds, obstacles)
    for extras in caps:
        polys = obstacles + extras
        union = shapely.unary_union([shapely.Polygon(p) for p in polys])
        free = shapely_free(bounds, union)
        expected = brute_shortest(start, target, np.unique(np.concatenate(polys), axis=0), free)
        path = graph.shortest_path(extras)
        if not np.isfinite(expected):
            assert path is None
            continue
        assert path is not None
        # Within the graph's orientation tolerance (1e-10) an edge may graze a polygon (an
        # end 1e-10 off a corner, a nearly level edge along a side): each edge is free of
        # the polygons shrunk by 1e-7, as shapely tests it exactly.
        grazing = shapely_free(bounds, shapely.buffer(union, -1e-7))
        assert all(grazing(a, b) for a, b in itertools.pairwise(path))
        assert path_length(path) == pytest.approx(expected, rel=TOL, abs=TOL)


@pytest.mark.parametrize("n", [1, 2, 3, 12, 13, 37])
def test_anytime_order_visits_the_ends_first_then_halves_every_gap(n):
    order = sweep.anytime_order(n)
    assert sorted(order) == list(range(n))
    assert order[0] == n - 1
    if n > 1:
        assert order[1] == 0
    # After the ends and 2^j - 1 bisections, no gap between visited caps exceeds (n-1) / 2^j.
    j = 0
    while n > 1 and 2 + 2**j - 1 <= n:
        seen = sorted(order[: 2 + 2**j - 1])
        assert max(np.diff(seen)) <= np.ceil((n - 1) / 2**j)
        j += 1


def _world():
    obstacles = (np.array([[4.0, -3.0], [6.0, -3.0], [6.0, 3.0], [4.0, 3.0]]),)
    return sweep.PlainWorld(
        np.array([0.0, 0.0]),
        np.array([10.0, 0.0]),
        (-1.0, -6.0, 11.0, 6.0),
        obstacles,
        None,
        np.array([[3.0, 2.5], [7.0, -3.5]]),
        np.array([0.5, 0.8]),
        np.array([2.0, 2.5]),
        3.0,
    )


def test_a_sweep_stopped_early_keeps_both_ends_of_the_front():
    world = _world()
    full = sweep.free_path_front(world, levels=12, sides=32)
    never = sweep.free_path_front(world, levels=12, sides=32, stop=lambda: False)
    np.testing.assert_array_equal(full.F, never.F)
    planned: dict = {}

    def stop() -> bool:
        # Asked before each cap and inside each search: True once two caps are planned.
        return len(planned) >= 2

    early = sweep.free_path_front(world, levels=12, sides=32, stop=stop, planned=planned)
    assert early.info["stopped"] and early.info["caps_visited"] == 2
    assert not full.info["stopped"] and full.info["caps_visited"] == full.info["caps"]
    # The two caps visited are 1 and 0: the shortest path and the shortest path of no danger.
    assert early.F[0, 0] == pytest.approx(full.F[0, 0], rel=1e-12)
    assert early.F[-1, 1] == 0.0 and early.F[-1, 0] == pytest.approx(full.F[-1, 0], rel=1e-12)


def test_a_seconds_budget_stops_the_sweep_between_caps():
    from pathbench_plugins.problems.path_planning.suite import load_suite

    (instance,) = [i for i in load_suite("pathbench-v3").instances if i.name == "paper-exp1"]
    problem = instance.load_problem("waypoints")
    solver = REGISTRY.load_algorithm("danger-sweep", levels=8, sides=16)
    assert solver.stop_rule(problem, Budget(generations=3)) is None
    full = solver.run(problem, seed=0)
    # Roomy: the passes at levels 0, 1, 3, 7 and 8, every cap of each; their union is no worse.
    roomy = solver.run(problem, seed=0, budget=Budget(seconds=1e6))
    assert roomy.info["passes"] == 5 and not roomy.info["stopped"]
    assert roomy.info["caps_visited"] == roomy.info["caps"]
    ref = instance.hv_ref
    assert hypervolume(roomy.F, ref) >= hypervolume(full.F, ref) * (1 - 1e-12)
    # Spent before the first cap: none is visited (the stop is asked before each, the first
    # included), and the run returns an empty front.
    spent = solver.run(problem, seed=0, budget=Budget(seconds=1e-9))
    assert spent.info["passes"] == 1
    assert spent.info["stopped"] and spent.info["caps_visited"] == 0
    assert len(spent.F) == 0


# Hypervolumes at each instance's reference point of danger-sweep (levels 8, sides 16: the suite
# study's settings) as computed by the solver that rebuilt the visibility graph for every cap and
# polished with the default BLAS threads (tools/sweep/measure.py before the change).
BEFORE = {
    "paper-exp1.lines": 181.48455035823926,
    "paper-exp1.waypoints": 189.69616889466778,
    "traps-2.lines": 179.44459209695776,
    "scattered-3.waypoints": 184.60387955873037,
    "danger-2.lines": 168.4113468232983,
    "danger-4.lines": 174.07004258420085,
}


@pytest.mark.parametrize("label", sorted(BEFORE))
def test_fronts_at_the_suite_settings_are_no_worse_than_before(label):
    from pathbench_plugins.problems.path_planning.suite import load_suite

    name, encoding = label.split(".")
    (instance,) = [i for i in load_suite("pathbench-v3").instances if i.name == name]
    problem = instance.load_problem(encoding)
    result = REGISTRY.load_algorithm("danger-sweep", levels=8, sides=16).run(problem, seed=0)
    assert hypervolume(result.F, instance.hv_ref) >= BEFORE[label] * (1 - 1e-9)


def test_finer_settings_give_no_worse_front_on_danger_2_waypoints():
    """The paths round many discs have more vertices than K = 8 waypoints; the encoding's
    simplification cut into the discs (levels 32, sides 32 reached 0.942 of the reference where
    levels 4, sides 8 reached 0.979). Reduced off the discs, each finer setting is no worse."""
    from pathbench_plugins.problems.path_planning.suite import load_suite

    (instance,) = [i for i in load_suite("pathbench-v3").instances if i.name == "danger-2"]
    problem = instance.load_problem("waypoints")
    hv = []
    for levels, sides in [(4, 8), (8, 16), (16, 16), (32, 32)]:
        run = REGISTRY.load_algorithm("danger-sweep", levels=levels, sides=sides).run(
            problem, seed=0
        )
        hv.append(hypervolume(run.F, instance.hv_ref))
    assert all(b >= a for a, b in itertools.pairwise(hv))
    assert hv[-1] >= 0.99 * instance.reference("waypoints")["hv"]
