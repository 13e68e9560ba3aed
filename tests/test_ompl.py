"""OMPL planners: segment tests against shapely, the planner layer on tiny worlds, the sweep.

Planner solves take milliseconds at the budgets used here (a few hundred checks).
"""

from __future__ import annotations

import importlib
import pickle
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import pathbench
import pathbench.cli as cli
from pathbench import Budget, ValidationError

# Slow: OMPL's planners on real maps (skipped by `pytest -m "not slow"`).
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
REGISTRY = pathbench.get_registry(ROOT)
solver = sys.modules[REGISTRY.entry("algorithm", "ompl-rrtstar").factory.__module__]
package = sys.modules[solver.__name__.rsplit(".", 1)[0]]
pp = sys.modules[REGISTRY.entry("problem", "paper-exp1").factory.__module__]
geometry = sys.modules[f"{package.__name__}.geometry"]
planner = sys.modules[f"{package.__name__}.planner"]
sweep = sys.modules[f"{package.__name__}.sweep"]

OMPL_NAMES = [cls.name for cls in solver.ALGORITHMS]
BOUNDS = (0.0, -50.0, 100.0, 50.0)
BOX = (40.0, -30.0, 60.0, 30.0)


def random_segments(rng, n, low=-10.0, high=110.0):
    a = rng.uniform(low, high, (n, 2))
    # Short and long segments, and some of zero length.
    step = rng.normal(0.0, 1.0, (n, 1)) * rng.uniform(0, 40, (n, 2))
    b = a + step * rng.choice([0, 1], (n, 1), p=[0.1, 0.9])
    return a, b


def shapely_segments(a, b):
    out = np.empty(len(a), dtype=object)
    point = np.all(a == b, axis=1)
    out[point] = shapely.points(a[point])
    out[~point] = shapely.linestrings(np.stack([a[~point], b[~point]], axis=1))
    return out


# -- segment tests against shapely -----------------------------------------------


def test_disc_test_agrees_with_shapely_distances():
    """A segment is clear of the discs exactly when shapely's distance to every centre is >= r."""
    rng = np.random.default_rng(0)
    a, b = random_segments(rng, 400, 0, 30)
    centers = rng.uniform(0, 30, (3, 2))
    radii = np.array([2.0, 5.0, 0.5])
    dist = shapely.distance(shapely_segments(a, b)[:, None], shapely.points(centers)[None, :])
    # Exclude near-ties, where float rounding may fall either way.
    clear = np.abs(dist - radii).min(axis=1) > 1e-9
    expected = np.all(dist >= radii, axis=1)
    got = geometry.segments_clear_of_discs(a, b, centers, radii)
    np.testing.assert_array_equal(got[clear], expected[clear])
    assert expected.any() and not expected.all()


def test_box_test_agrees_with_shapely_intersects():
    """A segment is clear of the closed boxes exactly when shapely says it meets none."""
    rng = np.random.default_rng(1)
    a, b = random_segments(rng, 400, 0, 30)
    # Axis-parallel segments along box edges are the hard case.
    a[:40, 0] = b[:40, 0] = 10.0
    boxes = np.array([[10.0, 5.0, 14.0, 9.0], [20.0, 20.0, 21.0, 28.0]])
    shapes = shapely.box(boxes[:, 0], boxes[:, 1], boxes[:, 2], boxes[:, 3])
    expected = ~shapely.intersects(shapely_segments(a, b)[:, None], shapes[None, :]).any(axis=1)
    got = geometry.segments_clear_of_boxes(a, b, boxes)
    np.testing.assert_array_equal(got, expected)
    assert expected.any() and not expected.all()


@pytest.mark.parametrize("encoding", ["lines", "waypoints"])
@pytest.mark.parametrize("tau", [None, 0.3, 0.0])
def test_the_validator_of_a_cap_agrees_with_shapely_on_paper_exp1(tau, encoding):
    """The planner's segment test (world, cap discs, and the grid for lines) matches shapely's."""
    problem = pathbench.load_problem("paper-exp1", encoding=encoding)
    view = solver.world_view(problem)
    radii = np.zeros(2) if tau is None else view.radius(tau)
    free = solver._with_discs(view.space, view.sources, radii).free
    rng = np.random.default_rng(2)
    a, b = random_segments(rng, 1500, -5, 105)
    segs = shapely_segments(a, b)
    inside = shapely.covers(shapely.box(*problem.world.bounds), segs)
    polygons = np.array([shapely.Polygon(p) for p in problem.obstacles_world], dtype=object)
    enters = shapely.relate_pattern(segs[:, None], polygons[None, :], "T********").any(axis=1)
    dist = shapely.distance(segs[:, None], shapely.points(problem.sources.positions)[None, :])
    in_disc = np.any(dist < radii, axis=1)
    expected = inside & ~enters & ~in_disc
    if encoding == "lines":  # the grid's occupied cells, as closed boxes (paper-exp1: S-T = world)
        cols, rows = np.nonzero(problem.occupancy)
        x, y = problem.x_lines, problem.y_edges
        cells = shapely.box(x[cols], y[rows], x[cols + 1], y[rows + 1])
        expected &= ~shapely.intersects(segs[:, None], cells[None, :]).any(axis=1)
    np.testing.assert_array_equal(free(a, b), expected)
    assert expected.sum() > 20 and (~expected).sum() > 20


# -- shortcut ---------------------------------------------------------------------


@settings(max_examples=40)
@given(st.lists(st.tuples(st.floats(0, 100), st.floats(-50, 50)), min_size=0, max_size=8))
def test_shortcut_keeps_a_free_path_free_and_no_longer(inner):
    """Shortcutting a free polyline keeps its ends, stays free and is never longer."""
    free = lambda a, b: geometry.segments_clear_of_boxes(a, b, [BOX])  # noqa: E731
    # A free path: S, then each inner point only if reachable freely, then around the box.
    path = [np.array([0.0, 0.0])]
    for p in inner:
        p = np.array(p)
        if free(path[-1][None], p[None])[0]:
            path.append(p)
    tail = [np.array([40.0, 60.0]), np.array([60.0, 60.0]), np.array([100.0, 0.0])]
    if not free(path[-1][None], tail[0][None])[0]:
        path = path[:1]
    path = np.array(path + tail)
    short, tests = geometry.shortcut(path, free, allowance=1000)
    np.testing.assert_array_equal(short[0], path[0])
    np.testing.assert_array_equal(short[-1], path[-1])
    assert np.all(free(short[:-1], short[1:]))
    length = lambda p: np.linalg.norm(np.diff(p, axis=0), axis=1).sum()  # noqa: E731
    assert length(short) <= length(path) + 1e-9
    assert tests <= len(path) ** 2


def test_shortcut_stops_at_its_allowance():
    path = np.array([[0.0, 0.0], [1.0, 5.0], [2.0, -5.0], [3.0, 5.0], [4.0, 0.0]])
    everything_free = lambda a, b: np.ones(len(a), dtype=bool)  # noqa: E731
    straight, tests = geometry.shortcut(path, everything_free, allowance=1000)
    assert straight.tolist() == [[0.0, 0.0], [4.0, 0.0]] and tests == 3
    kept, tests = geometry.shortcut(path, everything_free, allowance=2)
    np.testing.assert_array_equal(kept, path)
    assert tests == 0


# -- the planner layer on a tiny world ----------------------------------------------


def box_space(goal=(100.0, 0.0), boxes=(BOX,)):
    def free(a, b):
        return geometry.segments_inside_bounds(a, b, BOUNDS) & geometry.segments_clear_of_boxes(
            a, b, boxes
        )

    return planner.PlanningSpace(BOUNDS, np.array([0.0, 0.0]), np.array(goal), free)


@pytest.mark.parametrize("name", sorted(planner.PLANNERS))
def test_each_planner_goes_around_the_box_within_its_checks(name):
    """The path is free (shapely), joins S to T, is no shorter than the way round, within budget."""
    result = planner.solve(box_space(), name, seed=5, checks=400)
    assert result.path is not None, result.status
    assert result.checks <= 400
    line = shapely.LineString(result.path)
    assert not shapely.intersects(line, shapely.box(*BOX))
    np.testing.assert_array_equal(result.path[[0, -1]], [[0.0, 0.0], [100.0, 0.0]])
    shortest = 2 * np.hypot(40.0, 30.0) + 20.0  # over a corner pair of the box
    assert line.length >= shortest - 1e-9


def test_same_seed_same_path_and_other_seed_other_path():
    runs = [planner.solve(box_space(), "rrtstar", seed=s, checks=300).path for s in (9, 9, 10)]
    np.testing.assert_array_equal(runs[0], runs[1])
    assert runs[0].shape != runs[2].shape or not np.array_equal(runs[0], runs[2])


def test_an_unreachable_goal_gives_no_path():
    """OMPL's approximate solution for an enclosed goal is not returned as a path."""
    walls = [(80.0, -10.0, 90.0, 10.0), (90.0, -10.0, 110.0, -5.0), (90.0, 5.0, 110.0, 10.0)]
    walls.append((95.0, -10.0, 110.0, 10.0))
    result = planner.solve(box_space(goal=(91.0, 0.0), boxes=walls), "rrtstar", seed=1, checks=200)
    assert result.path is None and result.checks <= 200
    blocked = planner.solve(box_space(goal=(50.0, 0.0)), "rrtstar", seed=1, checks=200)
    assert blocked.path is None and blocked.checks == 0 and "not free" in blocked.status


# -- the sweep's caps -----------------------------------------------------------------


def test_cap_levels_space_the_radii_evenly():
    world = pathbench.load_problem("paper-exp1").world  # beta = 3, d_min = 5, d_max = 15
    levels = sweep.cap_levels(6, world.danger_breakpoints())
    assert levels[0] is None and levels[-1] == 0.0 and len(levels) == 6
    radii = np.array([world.danger_radius(t) for t in levels[1:-1]])
    np.testing.assert_allclose(radii, [[7.0, 7.0], [9.0, 9.0], [11.0, 11.0], [13.0, 13.0]])
    np.testing.assert_allclose(world.danger_radius(levels[-1]), [15.0, 15.0])
    assert sweep.cap_levels(1, [0.0, 0.1, 1.0]) == [None]
    assert sweep.cap_levels(2, [0.0, 0.1, 1.0]) == [None, 0.0]


# -- the algorithms ------------------------------------------------------------------


def test_checks_and_evaluations_stay_within_the_budget():
    problem = pathbench.load_problem("paper-exp1")
    result = pathbench.load_algorithm("ompl-bitstar", caps=2).run(
        problem, seed=0, budget=Budget(evaluations=600)
    )
    assert result.n_evals + result.info["checks"] <= 600
    assert result.n_evals <= 2 and len(result.history) == 2
    assert len(result.F) >= 1
    assert result.info["solves"][0]["tau"] == -1.0 and result.info["solves"][1]["tau"] == 0.0


def test_the_zero_cap_path_has_no_danger_and_the_front_is_the_problems():
    problem = pathbench.load_problem("paper-exp1")
    result = pathbench.load_algorithm("ompl-rrtstar", caps=2).run(
        problem, seed=1, budget=Budget(evaluations=800)
    )
    ev = problem.evaluate(result.X)
    assert np.all(ev.feasible)
    np.testing.assert_array_equal(ev.F, result.F)
    assert result.F[:, 1].min() == 0.0


def test_on_the_waypoints_encoding_the_front_is_the_problems():
    problem = pathbench.load_problem("paper-exp1", encoding="waypoints", waypoints=4)
    result = pathbench.load_algorithm("ompl-aorrtc", caps=2).run(
        problem, seed=0, budget=Budget(evaluations=800)
    )
    assert len(result.F) >= 1 and result.info["unencodable"] == 0
    ev = problem.evaluate(result.X)
    assert np.all(ev.feasible)
    np.testing.assert_array_equal(ev.F, result.F)
    assert result.n_evals + result.info["checks"] <= 800


def test_without_sources_every_cap_is_one_solve_with_the_whole_budget():
    """Caps with the same radii are one problem: solved once under an evaluation budget."""
    data = {
        "start": [0.0, 0.0],
        "target": [12.0, 0.0],
        "grid": {"lines": 3, "rows": 16, "y_bounds": [-4.0, 4.0]},
        "danger": {"beta": 2.0, "sources": []},
        "obstacles": [{"vertices": [[5.0, -1.0], [7.0, -1.0], [7.0, 3.0], [5.0, 3.0]]}],
    }
    problem = pp.build_problem(data, origin="tiny.toml")
    algorithm = pathbench.load_algorithm("ompl-rrtstar", caps=4)
    result = algorithm.run(problem, seed=0, budget=Budget(evaluations=300))
    assert len(result.info["solves"]) == 1 and result.info["solves"][0]["tau"] == -1.0
    assert result.info["checks"] > 250 and result.n_evals + result.info["checks"] <= 300
    assert len(result.F) == 1 and result.F[0, 1] == 0.0
    by_generation = algorithm.run(problem, seed=0, budget=Budget(generations=2))
    assert by_generation.n_generations == 2 and len(by_generation.info["solves"]) == 2


def test_an_algorithm_pickles_and_runs_the_same_after():
    """Only plain parameters are kept between runs, so executors can ship an algorithm."""
    problem = pathbench.load_problem("paper-exp1")
    algorithm = pathbench.load_algorithm("ompl-fmt", caps=2)
    copy = pickle.loads(pickle.dumps(algorithm))
    a = algorithm.run(problem, seed=4, budget=Budget(evaluations=300))
    b = copy.run(problem, seed=4, budget=Budget(evaluations=300))
    np.testing.assert_array_equal(a.F, b.F)
    assert a.info["checks"] == b.info["checks"]


def test_caps_is_validated():
    with pytest.raises(ValidationError, match="caps"):
        pathbench.load_algorithm("ompl-fmt", caps=0)


def test_without_ompl_pathbench_list_names_no_planner_but_says_how_to_install(monkeypatch, capsys):
    """With ``ompl`` unimportable the plugin offers nothing, and ``pathbench list`` says why."""
    monkeypatch.setitem(sys.modules, "ompl", None)  # import ompl now raises ImportError
    assert not package.available()
    registry = pathbench.registry.Registry()
    package.register(registry)
    assert registry.names("algorithm") == []
    assert registry.notes == [package.INSTALL_NOTE]
    assert "pip install 'pathbench[ompl]'" in package.INSTALL_NOTE
    monkeypatch.setattr(cli, "get_registry", lambda workspace=None: registry)
    assert cli.main(["list"]) == 0
    assert f"note: {package.INSTALL_NOTE}" in capsys.readouterr().out


def test_all_six_planners_are_registered():
    found = [n for n in REGISTRY.names("algorithm") if n.startswith("ompl-")]
    assert sorted(OMPL_NAMES) == found
    assert len(OMPL_NAMES) == 6


def _suite_problem(name, encoding):
    suite = importlib.import_module(f"{pp.__name__}.suite")
    instance = next(i for i in suite.load_suite("pathbench-v1").instances if i.name == name)
    return instance.load_problem(encoding)


def test_the_ends_of_a_rotated_lines_band_are_free_one_point_at_a_time():
    """S and T of a tilted S-T frame (maps-1) pass the planner's test alone and in a batch.

    The rotation puts T on the band's end only up to rounding, which differs between a batch
    and a single point; a goal the state checker refuses made RRT-Connect, AORRTC and BIT*
    wait for a valid goal forever.
    """
    problem = _suite_problem("maps-1", "lines")
    space = solver.world_view(problem).space
    ends = np.vstack([space.start, space.goal])
    assert space.free(ends, ends).all()
    assert all(space.free(p[None], p[None])[0] for p in ends)
    result = pathbench.load_algorithm("ompl-rrtconnect", caps=2).run(
        problem, seed=0, budget=Budget(evaluations=200)
    )
    assert result.info["checks"] > 0 and result.n_evals + result.info["checks"] <= 200


# -- the shortest sub-polyline within K vertices ---------------------------------------


@settings(max_examples=60, deadline=None)
@given(
    st.integers(2, 7),
    st.integers(0, 2**32 - 1),
    st.integers(1, 6),
    st.booleans(),
)
def test_best_subsequence_is_the_brute_force_shortest(v, seed, max_edges, with_keys):
    """The DP's sub-polyline is as short as the shortest one brute force finds among all."""
    import itertools

    rng = np.random.default_rng(seed)
    path = rng.uniform(0, 10, (v, 2))
    visible = rng.random((v, v)) < 0.5
    keys = rng.permutation(v).astype(float) if with_keys else None
    index = {tuple(p): n for n, p in enumerate(path)}

    def free(a, b):
        pairs = zip(a, b, strict=True)
        return np.array([visible[index[tuple(p)], index[tuple(q)]] for p, q in pairs])

    def allowed(i, j):
        return (j == i + 1 or visible[i, j]) and (keys is None or keys[j] > keys[i])

    best = np.inf
    for r in range(v - 1):
        for inner in itertools.combinations(range(1, v - 1), r):
            order = (0, *inner, v - 1)
            if len(order) - 1 > max_edges or not all(map(allowed, order[:-1], order[1:])):
                continue
            best = min(best, np.linalg.norm(np.diff(path[list(order)], axis=0), axis=1).sum())
    got, tests = geometry.best_subsequence(path, free, max_edges=max_edges, forward=keys)
    assert tests == max(0, (v - 1) * (v - 2) // 2)
    if not np.isfinite(best):
        assert got is None
        return
    assert got is not None and len(got) - 1 <= max_edges
    np.testing.assert_array_equal(got[[0, -1]], path[[0, -1]])
    rows = [index[tuple(p)] for p in got]
    assert rows == sorted(rows) and all(map(allowed, rows[:-1], rows[1:]))
    assert np.linalg.norm(np.diff(got, axis=0), axis=1).sum() == pytest.approx(best)


# -- the raster screen ---------------------------------------------------------------


@pytest.mark.parametrize("scenario", ["room-32-32-4"])
def test_the_raster_screen_never_contradicts_the_worlds_exact_test(scenario):
    """Where the screen answers (free or blocked), the world's exact test gives the same answer.

    Segments of all lengths, some with ends on grid lines or corners and some of zero length;
    the screen must also settle most of them, or it would save nothing. Its one-segment path
    (plain Python) answers as its batch path does.
    """
    world = pathbench.load_problem(scenario).world
    screen = solver.raster_screen(world)
    assert screen is not None
    rng = np.random.default_rng(3)
    lo, hi = np.array(world.bounds[:2]), np.array(world.bounds[2:])
    n = 6000
    a = rng.uniform(lo - 1, hi + 1, (n, 2))
    b = a + rng.normal(0, 1, (n, 1)) * rng.uniform(0, 0.3, (n, 2)) * (hi - lo)
    a[:1500], b[:1500] = np.round(a[:1500]), np.round(b[:1500])  # on grid lines and corners
    b[:200] = a[:200]
    b[1500:2500] = a[1500:2500] + rng.uniform(-2, 2, (1000, 2))  # short, planner-sized edges
    exact = world.segments_free(a, b)
    known = screen.classify(a, b)
    np.testing.assert_array_equal(exact[known >= 0], known[known >= 0] == 1)
    one_by_one = [screen.classify_one(*p, *q) for p, q in zip(a, b, strict=True)]
    np.testing.assert_array_equal(one_by_one, known)  # the planners' one-edge path
    assert (known == 1).sum() > 50 and (known == 0).sum() > 0.5 * n
    free = solver.world_view(pathbench.load_problem(scenario)).space.free
    np.testing.assert_array_equal(free(a, b), exact)


def test_a_planners_path_on_the_room_map_is_fitted_into_k_waypoints_and_stays_feasible():
    """Fitted paths have at most K + 1 edges, are exactly feasible, no longer, and encode.

    RRT-Connect's paths on room-32-32-4 wind through doorways with more vertices than the
    K = 8 waypoints hold; with no checks left for shortening (allowance 0) each is fitted as
    the encoding would simplify it.
    """
    problem = pathbench.load_problem("room-32-32-4")
    view = solver.world_view(problem)
    assert view.max_edges == problem.k + 1 and view.space.range == 2.0
    length = lambda p: np.linalg.norm(np.diff(p, axis=0), axis=1).sum()  # noqa: E731
    fitted_any = 0
    for seed in (1, 2, 3):
        found = planner.solve(view.space, "rrtconnect", seed=seed, checks=3000)
        assert found.path is not None, found.status
        fitted, tests = solver._fit(found.path, view.space.free, view, allowance=0)
        assert tests == 0
        if fitted is None:
            continue
        fitted_any += 1
        assert len(fitted) - 1 <= problem.k + 1 < len(found.path) - 1
        assert problem.world.exact_feasible(fitted[None])[0]
        assert length(fitted) <= length(found.path) + 1e-9
        X, ok = problem.encode([fitted])
        assert ok[0] and problem.evaluate(X).feasible[0]
    assert fitted_any >= 2


def test_a_path_that_steps_back_is_fitted_to_the_lines_through_points_on_its_edges():
    """On the room map in the lines encoding, RRT-Connect's paths step back somewhere: no
    forward sub-polyline of their own vertices is free. Points along their edges give one
    that moves forward all the way, is no longer, encodes and is feasible by the problem."""
    problem = REGISTRY.load_problem(
        str(ROOT / "problems/path_planning/suites/pathbench-v1/instances/maps-1.toml"),
        encoding="lines",
    )
    view = solver.world_view(problem)
    assert view.max_edges is None and view.forward is not None
    length = lambda p: np.linalg.norm(np.diff(p, axis=0), axis=1).sum()  # noqa: E731
    for seed in (6, 10, 11):
        found = planner.solve(view.space, "rrtconnect", seed=seed, checks=20_000)
        assert found.path is not None, found.status
        plain, _ = geometry.best_subsequence(
            found.path, view.space.free, forward=view.forward(found.path)
        )
        assert plain is None
        fitted, tests = solver._fit(found.path, view.space.free, view, allowance=0)
        assert fitted is not None and tests == 0
        assert np.all(np.diff(view.forward(fitted)) > 0)
        assert length(fitted) <= length(found.path) + 1e-9
        X, ok = view.encode([fitted])
        assert ok[0] and problem.evaluate(X).feasible[0]


# -- a solve that goes past its share while the front is empty ------------------------

# A serpentine of corridors two cells wide (row 0 of the file at the top): S at the
# bottom left, T at the top left, the way between them five times across the map.
SERPENTINE = """type octile
height 14
width 16
map
................
................
@@@@@@@@@@@@@@..
................
................
..@@@@@@@@@@@@@@
................
................
@@@@@@@@@@@@@@..
................
................
..@@@@@@@@@@@@@@
................
................
"""


@pytest.fixture(scope="module")
def serpentine(tmp_path_factory):
    """The serpentine as a waypoints problem (K = 8), a danger source in its middle corridor."""
    folder = tmp_path_factory.mktemp("serpentine")
    (folder / "serpentine.map").write_text(SERPENTINE, encoding="utf-8")
    (folder / "serpentine.toml").write_text(
        'name = "serpentine"\nmap = "serpentine.map"\nstart = [1.0, 1.0]\n'
        'target = [1.0, 13.0]\nencoding = "waypoints"\nwaypoints = 8\n\n'
        "[danger]\nbeta = 3.0\n\n[[danger.sources]]\nat = [8.0, 7.0]\nd_min = 0.5\nd_max = 1.0\n",
        encoding="utf-8",
    )
    return REGISTRY.load_problem(str(folder / "serpentine.toml"))


@pytest.mark.parametrize("name", ["bitstar", "fmt"])
def test_a_solve_with_a_limit_goes_on_to_its_first_exact_solution(serpentine, name):
    """Its 100 checks hold no path through the serpentine; with a limit it finds one and stops."""
    space = solver.world_view(serpentine).space
    short = planner.solve(space, name, seed=1, checks=100)
    assert short.path is None and short.checks <= 100
    longer = planner.solve(space, name, seed=1, checks=100, limit=4000)
    assert longer.path is not None, longer.status
    assert 100 < longer.checks < 4000
    again = planner.solve(space, name, seed=1, checks=100, limit=4000)
    np.testing.assert_array_equal(longer.path, again.path)
    assert again.checks == longer.checks


def test_the_first_solve_takes_the_later_ones_checks_until_the_front_holds_a_path(
    serpentine, monkeypatch
):
    """Split evenly, no share gets through the serpentine; extended, the first solve does.

    The front is then exact-feasible, the budget kept, the run the same from the same seed,
    and the solves after the first feasible path keep to their even shares.
    """
    budget = Budget(evaluations=1000)
    algorithm = pathbench.load_algorithm("ompl-bitstar", caps=8)
    result = algorithm.run(serpentine, seed=1, budget=budget)
    assert len(result.F) >= 1
    ev = serpentine.evaluate(result.X)
    assert np.all(ev.feasible)
    np.testing.assert_array_equal(ev.F, result.F)
    assert result.n_evals + result.info["checks"] <= 1000
    solves = result.info["solves"]
    assert solves[0].get("extended") and solves[0].get("feasible")
    left = 1000 - len(solves)
    for k, record in enumerate(solves):
        if k > 0:
            assert not record.get("extended")
            assert record["checks"] <= left // (len(solves) - k)
        left -= record["checks"]
    again = algorithm.run(serpentine, seed=1, budget=budget)
    np.testing.assert_array_equal(again.F, result.F)
    assert again.info["checks"] == result.info["checks"]
    # The same run with every solve held to its even share finds no path.
    held = solver.solve

    def even(space, name, *, seed, checks, limit=None):
        return held(space, name, seed=seed, checks=checks)

    monkeypatch.setattr(solver, "solve", even)
    split = algorithm.run(serpentine, seed=1, budget=budget)
    assert len(split.F) == 0 and not any(s.get("extended") for s in split.info["solves"])


# -- solves in a child process (AORRTC) ------------------------------------------------


def test_an_isolated_solve_gives_what_the_same_solve_in_process_gives():
    """AORRTC's solves run in a forked child; the path, checks and status are the same."""
    assert "aorrtc" in planner.ISOLATED
    child = planner.solve(box_space(), "aorrtc", seed=7, checks=400)
    here = planner._solve(box_space(), "aorrtc", 7, 400, None)
    assert child.path is not None and child.status == here.status
    np.testing.assert_array_equal(child.path, here.path)
    assert child.checks == here.checks


def test_a_crash_in_the_child_is_replayed_to_the_check_before_it(monkeypatch):
    """A segmentation fault inside a solve ends its child only; the solve is replayed from
    the same seed, stopped one check before the crash, and returns what it then holds. Both
    children's checks are charged; a replay that crashes too gives no path."""
    import os
    import signal

    def crashing_at(when):
        def fake(space, name, seed, checks, limit, published=None, stop=None, seconds=None):
            counter = planner.CheckCounter(checks if stop is None else stop, published)
            while counter.take():
                if counter.used == when:
                    os.kill(os.getpid(), signal.SIGSEGV)
            return planner.Solve(np.array([[0.0, 0.0], [100.0, 0.0]]), counter.used, "Exact")

        return fake

    monkeypatch.setattr(planner, "_solve", crashing_at(37))
    result = planner.solve(box_space(), "aorrtc", seed=3, checks=400)
    np.testing.assert_array_equal(result.path, [[0.0, 0.0], [100.0, 0.0]])
    assert result.checks == 37 + 36
    assert result.status == "Exact, replayed to check 36 after OMPL crashed (SIGSEGV) at check 37"

    def always(space, name, seed, checks, limit, published=None, stop=None, seconds=None):
        counter = planner.CheckCounter(checks, published)
        for _ in range(5):
            counter.take()
        os.kill(os.getpid(), signal.SIGSEGV)

    monkeypatch.setattr(planner, "_solve", always)
    result = planner.solve(box_space(), "aorrtc", seed=3, checks=400)
    assert result.path is None and result.checks == 10
    assert result.status.startswith("OMPL crashed (SIGSEGV), replayed to check 4")
    # A crash that leaves no room for a replay within the limit is the crash alone.
    monkeypatch.setattr(planner, "_solve", crashing_at(300))
    result = planner.solve(box_space(), "aorrtc", seed=3, checks=300)
    assert result == planner.Solve(None, 300, "OMPL crashed (SIGSEGV)")


def test_an_exception_in_the_child_is_raised_here():
    """A bad argument found in the child (the seed) is the same ValueError here."""
    with pytest.raises(ValueError, match="OMPL seed must be in 1"):
        planner.solve(box_space(), "aorrtc", seed=0, checks=100)


def test_aorrtc_on_the_boston_map_survives_its_crashing_solves():
    """OMPL 2.0.1's AORRTC crashes (SIGSEGV in its neighbour search) in four of the eight
    solves of this run; replayed, they and the others give an exact-feasible front within
    the budget. (If a later OMPL no longer crashes, the run still has to hold.)"""
    problem = REGISTRY.load_problem(str(ROOT / "studies" / "maps" / "Boston_0_256.toml"))
    algorithm = REGISTRY.load_algorithm("ompl-aorrtc", caps=8)
    result = algorithm.run(problem, seed=0, budget=Budget(evaluations=16_000))
    assert len(result.F) >= 1
    assert np.all(problem.evaluate(result.X).feasible)
    assert result.info["checks"] + result.n_evals <= 16_000
    crashed = [r for r in result.info["solves"] if "OMPL crashed" in r["status"]]
    for record in crashed:
        assert record["checks"] > 0
        if record["status"].startswith("OMPL crashed"):  # the replay crashed too
            assert "feasible" not in record
