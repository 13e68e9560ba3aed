"""The danger-sweep algorithm: its front against other algorithms, its parameters, its reference."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
from helpers import write
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import path_planning

import pathbench
from pathbench import Budget, ValidationError
from pathbench.dominance import dominates, non_dominated
from pathbench.study import load_results, run_study

# Slow: danger-sweep run on whole problems (skipped by `pytest -m "not slow"`).
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
REGISTRY = pathbench.get_registry(ROOT)
_module = REGISTRY.entry("algorithm", "danger-sweep").factory.__module__
sweep = sys.modules[_module.rsplit(".", 1)[0]]

PAPER = ("paper-exp1", "paper-exp2")


@pytest.fixture(scope="module", params=PAPER)
def paper(request):
    problem = REGISTRY.load_problem(request.param)
    algorithm = REGISTRY.load_algorithm("danger-sweep", levels=16)
    return problem, algorithm.run(problem, seed=0), algorithm.free_front(problem)


def dominated_points(F, others) -> np.ndarray:
    """Which rows of F some row of ``others`` Pareto-dominates."""
    if len(others) == 0 or len(F) == 0:
        return np.zeros(len(F), dtype=bool)
    return dominates(others[:, None, :], F[None, :, :]).any(axis=0)


def test_paper_front_is_feasible_evaluated_and_non_dominated(paper):
    problem, result, _ = paper
    assert len(result.F) >= 10
    ev = problem.evaluate(result.X)
    assert ev.feasible.all()
    np.testing.assert_array_equal(ev.F, result.F)
    assert non_dominated(result.F).all()
    assert problem.exact_check(result.X).all()


@pytest.mark.parametrize(
    "name, budget",
    [
        ("lattice", None),
        ("mpso", Budget(evaluations=4000)),
        ("nsga2", Budget(evaluations=4000)),
    ],
)
def test_no_run_dominates_a_point_of_the_paper_front(paper, name, budget):
    """No point of the lattice front or of short MPSO (two seeds) and NSGA-II runs dominates a
    point of the sweep's front or of its free-path front."""
    problem, result, free = paper
    seeds = {"lattice": [0], "mpso": [1, 2], "nsga2": [1]}[name]
    for seed in seeds:
        kwargs = {"levels": 101} if name == "lattice" else {}
        other = REGISTRY.load_algorithm(name, **kwargs).run(problem, seed=seed, budget=budget)
        assert not dominated_points(result.F, other.F).any(), f"{name} seed {seed}"
        assert not dominated_points(free.F, other.F).any(), f"{name} seed {seed} (free front)"


def test_free_front_of_the_paper_grid_dominates_or_equals_the_encoded_front(paper):
    """The free-path front (the grid's occupied cells as obstacles) is no worse than the encoded
    front: each encoded point is weakly dominated by, or within 1 % of, a free-front point."""
    _, result, free = paper
    covered = np.all(free.F[None, :, :] <= result.F[:, None, :] * (1 + 1e-2), axis=2).any(axis=1)
    assert covered.all()


def test_budget_smaller_than_the_front_spreads_the_evaluations():
    problem = REGISTRY.load_problem("paper-exp1")
    result = REGISTRY.load_algorithm("danger-sweep", levels=16).run(
        problem, seed=0, budget=Budget(evaluations=5)
    )
    assert result.n_evals <= 5
    assert 1 <= len(result.F) <= 5
    assert problem.evaluate(result.X).feasible.all()


@pytest.mark.parametrize(
    "params, word",
    [
        ({"levels": -1}, "levels"),
        ({"levels": True}, "levels"),
        ({"levels": 2.5}, "levels"),
        ({"sides": 4}, "sides"),
    ],
)
def test_bad_parameters_are_refused_by_name(params, word):
    with pytest.raises(ValidationError, match=word):
        REGISTRY.entry("algorithm", "danger-sweep").build(**params)


def test_unknown_parameter_suggests_the_closest():
    with pytest.raises(ValidationError, match="levels"):
        REGISTRY.entry("algorithm", "danger-sweep").build(level=3)


def test_problem_without_a_path_model_is_refused():
    problem = REGISTRY.load_problem("paper-exp1")

    class Bare(pathbench.Problem):
        n_var, n_obj, n_constr = problem.n_var, 2, 1
        xl, xu = problem.xl, problem.xu
        encoding = "waypoints"

        def _evaluate(self, X):
            return problem.evaluate(X)

    with pytest.raises(ValidationError, match="path-planning problems only"):
        REGISTRY.load_algorithm("danger-sweep").run(Bare(), seed=0)


def test_raster_world_front_is_free_and_exactly_evaluated():
    """On a raster with two sources, every front path is free by shapely (cells, diagonal
    contacts, extent) and its danger equals shapely's; the front reaches danger 0."""
    occupied = np.zeros((16, 16), dtype=bool)
    occupied[2:10, 6:8] = True
    occupied[9, 10] = occupied[10, 11] = True  # a diagonal contact
    positions = np.array([[5.0, 10.5], [9.0, 1.0]])
    d_min, d_max, beta = np.array([1.0, 1.0]), np.array([3.0, 2.5]), 3.0
    world = sweep.PlainWorld(
        np.array([1.5, 6.5]),
        np.array([14.5, 6.5]),
        (0.0, 0.0, 16.0, 16.0),
        (),
        sweep.RasterData(occupied, (0.0, 0.0), 1.0),
        positions,
        d_min,
        d_max,
        beta,
    )
    front = sweep.free_path_front(world, levels=12)
    assert len(front.paths) >= 2 and front.F[-1, 1] == 0.0
    boxes = [shapely.box(c, r, c + 1, r + 1) for r, c in zip(*np.nonzero(occupied), strict=True)]
    blocked = shapely.unary_union(boxes)
    pinch = shapely.Point(11.0, 10.0)
    for path, (length, danger) in zip(front.paths, front.F, strict=True):
        line = shapely.LineString(path)
        assert shapely.covers(shapely.box(*world.bounds), line)
        assert not shapely.relate_pattern(line, blocked, "T********")
        assert not shapely.intersects(line, pinch)
        assert length == pytest.approx(line.length, rel=1e-12)
        d = [shapely.distance(shapely.Point(p), line) for p in positions]
        F = [
            1.0 if x <= lo else 0.0 if x >= hi else np.exp(-beta * (x - lo) / (hi - lo))
            for x, lo, hi in zip(d, d_min, d_max, strict=True)
        ]
        assert danger == pytest.approx(max(F), abs=1e-9)
    # sorted by length, so a non-dominated front has strictly falling danger
    assert np.all(np.diff(front.F[:, 0]) > 0) and np.all(np.diff(front.F[:, 1]) < 0)


STUDY = """
name = "sweep-ref"
runs = 1
seed = 3
reference_front = {reference}
[problems.exp1]
name = "paper-exp1"
lines = 4
[algorithms.mpso]
budget = {{ generations = 10 }}
swarm_size = 10
[indicators.hv]
ref = [200.0, 2.0]
"""


def test_sweep_reference_is_the_sweep_front(tmp_path):
    study = write(tmp_path, STUDY.format(reference='{ provider = "sweep", levels = 8 }'))
    run = run_study(study, out=tmp_path / "r", workers=1, workspace=ROOT, quiet=True)
    assert run.complete
    results = load_results(tmp_path / "r")
    problem = pathbench.load_problem("paper-exp1", lines=4)
    F = pathbench.load_algorithm("danger-sweep", levels=8).run(problem, seed=0).F
    F = F[np.lexsort((F[:, 1], F[:, 0]))]
    np.testing.assert_array_equal(results.reference_front("exp1"), F)
    X = np.stack(results.reference_fronts["x"].to_list())
    np.testing.assert_allclose(problem.evaluate(X).F, F, rtol=0, atol=1e-9)
    assert results.study.reference_front == {"provider": "sweep", "levels": 8, "sides": 64}
    assert (results.runs["hv_ratio"] <= 1.0).all()


def test_sweep_reference_with_a_bad_parameter_is_refused(tmp_path):
    study = write(tmp_path, STUDY.format(reference='{ provider = "sweep", levels = -2 }'))
    with pytest.raises(ValidationError, match="reference_front: sweep on problems.exp1"):
        run_study(study, out=tmp_path / "r", workers=1, workspace=ROOT, quiet=True)


# -- worlds of the World interface ---------------------------------------------

world_module = path_planning("world")


def world_front(world, levels=10):
    def exact(path):
        return bool(world.exact_feasible(np.asarray(path)[None])[0])

    return sweep.free_path_front(sweep.plain_world(world), levels=levels, checker=exact)


@pytest.mark.parametrize("kind", ["polygons", "raster"])
def test_world_front_agrees_with_the_world_evaluator(kind):
    """On a World (polygons, or a raster with a diagonal contact), every front path is feasible
    by the World's exact check and its objectives equal the World's evaluator."""
    W = world_module
    sources = W.DangerSources(
        np.array([[5.0, 9.0], [10.0, 3.0]]), np.array([1.0, 1.5]), np.array([3.0, 3.5])
    )
    if kind == "polygons":
        polygons = (
            np.array([[6.0, 1.0], [8.0, 1.0], [8.0, 11.0], [6.0, 11.0]]),
            np.array([[8.0, 11.0], [10.0, 11.0], [9.0, 13.0]]),
        )
        world = W.World(
            (1.5, 6.5),
            (14.5, 6.5),
            (0.0, 0.0, 16.0, 16.0),
            polygons=polygons,
            sources=sources,
            beta=3.0,
        )
    else:
        occupied = np.zeros((16, 16), dtype=bool)
        occupied[1:11, 6:8] = True
        occupied[11, 8] = True  # touches (7, 10) only at a corner
        world = W.World(
            (1.5, 6.5),
            (14.5, 6.5),
            (0.0, 0.0, 16.0, 16.0),
            raster=W.Raster(occupied),
            sources=sources,
            beta=3.0,
        )
    front = world_front(world)
    assert len(front.paths) >= 2
    V = max(len(p) for p in front.paths)
    padded = np.array([np.vstack([p, np.repeat(p[-1:], V - len(p), 0)]) for p in front.paths])
    assert world.exact_feasible(padded).all()
    length, danger = world.objectives(padded)
    np.testing.assert_allclose(np.column_stack([length, danger]), front.F, rtol=1e-12, atol=1e-12)


@settings(max_examples=100)
@given(st.floats(0.0, 1.0), st.floats(0.2, 10.0))
def test_admissible_radii_equal_the_worlds(tau, beta):
    """The sweep's admissible radii and the World's danger_radius are the same function."""
    W = world_module
    sources = W.DangerSources(
        np.zeros((3, 2)), np.array([1.0, 2.0, 0.5]), np.array([3.0, 2.5, 9.0])
    )
    world = W.World((0, 0), (1, 1), (-1, -1, 2, 2), sources=sources, beta=beta)
    ours = sweep.admissible_radii(tau, sources.d_min, sources.d_max, beta)
    np.testing.assert_allclose(ours, world.danger_radius(tau), rtol=1e-12)


# -- waypoint problems -----------------------------------------------------------


@pytest.mark.parametrize(
    "name, options",
    [
        ("paper-exp1", {"encoding": "waypoints", "waypoints": 8}),
        ("paper-exp2", {"encoding": "waypoints", "waypoints": 12}),
    ],
)
def test_waypoint_front_is_not_dominated_by_short_runs(name, options):
    """On the paper's scenarios in the waypoint encoding, the returned front is feasible and
    evaluated by the problem, and no point of short MPSO and NSGA-II runs dominates one of it."""
    problem = REGISTRY.load_problem(name, **options)
    result = REGISTRY.load_algorithm("danger-sweep", levels=8).run(problem, seed=0)
    assert len(result.F) >= 5
    ev = problem.evaluate(result.X)
    assert ev.feasible.all() and problem.exact_check(result.X).all()
    np.testing.assert_array_equal(ev.F, result.F)
    for other in ("mpso", "nsga2"):
        run = REGISTRY.load_algorithm(other).run(problem, seed=1, budget=Budget(evaluations=2000))
        assert not dominated_points(result.F, run.F).any(), other


def test_room_map_path_is_shorter_than_the_octile_distance():
    """On the bundled room map (no sources) the front is one path of danger 0, no longer than the
    scenario's octile distance (23.65685425; octile paths are feasible any-angle paths)."""
    problem = REGISTRY.load_problem("room-32-32-4")
    result = REGISTRY.load_algorithm("danger-sweep").run(problem, seed=0)
    assert result.info["searches"] == 1
    assert result.F.shape == (1, 2) and result.F[0, 1] == 0.0
    assert result.F[0, 0] <= 23.65685425 + 1e-9
    assert problem.exact_check(result.X).all()


# -- the sample maps: paths stay inside the map ------------------------------------------

MAPS = ROOT / "problems" / "path_planning" / "maps"
SCEN_PAIRS = [
    ("room-32-32-4", 0),
    ("room-32-32-4", 1),
    ("room-32-32-4", 3),
    ("maze-32-32-4", 0),
    ("maze-32-32-4", 6),
    ("random-32-32-10", 0),
    ("random-32-32-10", 7),
    ("Boston_0_256", 0),
]


def _shapely_map_check(world):
    """Exact feasibility by shapely: the union of the closed occupied cells and a frame polygon
    around the map's extent (its outside is blocked); a path may not meet its interior nor a
    corner where two occupied cells meet diagonally only."""
    raster = world.raster
    x0, y0, x1, y1 = raster.extent
    frame = shapely.difference(
        shapely.box(x0 - 5, y0 - 5, x1 + 5, y1 + 5), shapely.box(x0, y0, x1, y1)
    )
    blocked = shapely.union(raster.polygons(), frame)
    k, c = np.nonzero(raster.corner_contacts())
    pinches = shapely.MultiPoint(
        np.column_stack([x0 + c * raster.resolution, y0 + k * raster.resolution])
    )

    def free(path) -> bool:
        line = shapely.LineString(path)
        return not (
            shapely.relate_pattern(line, blocked, "T********") or shapely.intersects(line, pinches)
        )

    return free


@pytest.mark.parametrize("name, pair", SCEN_PAIRS)
def test_map_fronts_stay_inside_the_map(name, pair):
    """On every sample .scen pair used in the tests, the front is non-empty and exact-feasible
    (by the world and by shapely with the map's outside blocked), and its shortest path lies
    between the straight distance S-T and the scenario's octile optimum (any-angle paths are no
    longer than octile ones, and no shorter than the straight line)."""
    scen = MAPS / f"{name}-random-1.scen"
    mapfiles = path_planning("mapfiles")
    optimum = mapfiles.read_scen_pair(scen, pair).optimal_length
    problem = pathbench.load_problem(str(scen), pair=pair, encoding="waypoints", waypoints=8)
    result = REGISTRY.load_algorithm("danger-sweep", levels=8).run(problem, seed=0)
    assert len(result.F) >= 1
    assert problem.exact_check(result.X).all()
    world = problem.world
    straight = float(np.hypot(*(world.target - world.start)))
    shortest = float(result.F[:, 0].min())
    assert straight - 1e-9 <= shortest <= optimum + 1e-6
    free = _shapely_map_check(world)
    assert all(free(p) for p in problem.to_world(result.X))


@pytest.mark.parametrize(
    "scenario", sorted((ROOT / "studies" / "maps-warm").glob("*.toml")), ids=lambda p: p.stem
)
def test_maps_warm_scenarios_have_interior_sweep_fronts(scenario):
    """On the maps-warm scenarios (no bounds inside the map's edge), danger-sweep returns a
    non-empty front of paths feasible by the world and by shapely with the outside blocked,
    the shortest no shorter than the straight line S-T."""
    problem = pathbench.load_problem(str(scenario), waypoints=16)
    assert problem.world.bounds == problem.world.raster.extent
    result = REGISTRY.load_algorithm("danger-sweep", levels=8).run(problem, seed=0)
    assert len(result.F) >= 2  # the shortest path and at least one lower danger
    assert problem.exact_check(result.X).all()
    world = problem.world
    assert result.F[:, 0].min() >= float(np.hypot(*(world.target - world.start))) - 1e-9
    free = _shapely_map_check(world)
    assert all(free(p) for p in problem.to_world(result.X))


def test_maze_front_reaches_danger_zero_with_eight_waypoints():
    """On the maze of maps-warm a path of danger 0 exists (the source's d_max disc leaves a
    corridor round it); the sweep's front, put into K = 8 waypoints, reaches danger 0 and is
    exact-feasible."""
    problem = pathbench.load_problem(
        str(ROOT / "studies" / "maps-warm" / "maze-32-32-4-danger.toml"), waypoints=8
    )
    result = REGISTRY.load_algorithm("danger-sweep", levels=4).run(problem, seed=0)
    assert result.F[:, 1].min() == 0.0
    assert problem.exact_check(result.X).all()
    assert problem.evaluate(result.X).feasible.all()
