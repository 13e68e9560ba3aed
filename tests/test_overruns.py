"""The steps that read a seconds budget's clock inside them stop when told to.

Each of these steps was one unbounded piece of work under ``Budget(seconds=S)``
(seconds on a fine "lines" grid): the OMPL planners' fit of a path through
points on its edges, danger-sweep's visibility graph and polishing, the
lattice's tables and sweeps. Each now takes a stop predicate; here the
predicate is a counter, so the tests assert how much work was done after it
said stop (never a time), and that a predicate that never says stop changes
nothing. The checker of a study's overruns is tested on a runs table.
"""

from __future__ import annotations

import importlib.util
import math
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import pathbench
from pathbench import Budget

ROOT = Path(__file__).resolve().parents[1]
REGISTRY = pathbench.get_registry(ROOT)
solver = sys.modules[REGISTRY.entry("algorithm", "ompl-rrtstar").factory.__module__]
geometry = sys.modules[solver.__name__.rsplit(".", 1)[0] + ".geometry"]
planner = sys.modules[solver.__name__.rsplit(".", 1)[0] + ".planner"]
sweep_solver = sys.modules[REGISTRY.entry("algorithm", "danger-sweep").factory.__module__]
sweep_pkg = sweep_solver.__name__.rsplit(".", 1)[0]
visibility = importlib.import_module(sweep_pkg + ".visibility")
lines = importlib.import_module(sweep_pkg + ".lines")
lattice_solver = sys.modules[REGISTRY.entry("algorithm", "lattice").factory.__module__]
lattice_pkg = lattice_solver.__name__.rsplit(".", 1)[0]
tables = importlib.import_module(lattice_pkg + ".tables")
lattice_sweep = importlib.import_module(lattice_pkg + ".sweep")

MAPS_1 = ROOT / "problems/path_planning/suites/pathbench-v1/instances/maps-1.toml"


class Asks:
    """A stop predicate that says stop from its ``after + 1``-th question on."""

    def __init__(self, after: int):
        self.after = after
        self.asked = 0

    def __call__(self) -> bool:
        self.asked += 1
        return self.asked > self.after


def counted(free):
    """``free`` with a count of the segments it was asked about."""

    def test(a, b):
        test.segments += len(np.asarray(a).reshape(-1, 2))
        return free(a, b)

    test.segments = 0
    return test


@pytest.fixture(scope="module")
def stepping_back():
    """A fine-grid lines problem (maps-1) and an RRT-Connect path on it that steps back, so
    that its fit searches points added along its edges (160 vertices, 12,720 pairs)."""
    problem = REGISTRY.load_problem(str(MAPS_1), encoding="lines")
    view = solver.world_view(problem)
    found = planner.solve(view.space, "rrtconnect", seed=6, checks=20_000)
    assert found.path is not None, found.status
    return problem, view, found.path


def test_the_fit_through_added_points_stops_within_one_batch_of_pair_tests(stepping_back):
    problem, view, path = stepping_back
    free = counted(view.space.free)
    stop = Asks(after=2)
    fitted, tests = solver._fit(path, free, view, allowance=0, stop=stop)
    # Two batches were tested, then the third question stopped the search.
    assert tests == 0  # the search over added points is not charged
    assert stop.asked == 3
    assert free.segments == 2 * geometry.PAIR_BATCH
    # What it returns, if anything, is a forward path made of free segments.
    if fitted is not None:
        assert np.all(np.diff(view.forward(fitted)) > 0)
        assert view.space.free(fitted[:-1], fitted[1:]).all()


def test_a_fit_told_to_stop_at_once_tests_no_pair(stepping_back):
    _, view, path = stepping_back
    free = counted(view.space.free)
    fitted, _ = solver._fit(path, free, view, allowance=0, stop=lambda: True)
    assert free.segments == 0
    assert fitted is None  # the path steps back: its own edges hold no forward fit


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("with_keys", [False, True])
def test_best_subsequence_never_stopped_is_the_one_without_a_stop(seed, with_keys):
    rng = np.random.default_rng(seed)
    path = np.cumsum(rng.normal(size=(30, 2)), axis=0)
    blocked = rng.random((30, 30)) < 0.4  # an arbitrary free test, fixed per pair
    index = {tuple(p): k for k, p in enumerate(path)}

    def free(a, b):
        return np.array(
            [not blocked[index[tuple(p)], index[tuple(q)]] for p, q in zip(a, b, strict=True)]
        )

    keys = path[:, 0] if with_keys else None
    plain, _ = geometry.best_subsequence(path, free, max_edges=6, forward=keys)
    never, tests = geometry.best_subsequence(
        path, free, max_edges=6, forward=keys, stop=lambda: False
    )
    if plain is None:
        assert never is None
    else:
        np.testing.assert_array_equal(plain, never)
    pairs = 28 * 29 // 2
    ahead = sum(1 for i in range(30) for j in range(i + 2, 30) if keys is None or keys[j] > keys[i])
    assert tests == (pairs if keys is None else ahead)


def test_a_planner_under_a_spent_seconds_budget_fits_within_its_time(monkeypatch):
    """In a run under seconds, the fit is handed a stop that reads the run's clock: once the
    budget is spent it says stop at its first question."""
    problem = REGISTRY.load_problem(str(MAPS_1), encoding="lines")
    seen = []
    fit = solver._fit

    def spy(path, free, view, allowance, stop=None):
        assert stop is not None
        seen.append(stop)
        return fit(path, free, view, allowance, stop)

    monkeypatch.setattr(solver, "_fit", spy)
    algorithm = REGISTRY.load_algorithm("ompl-rrtconnect", caps=2)
    result = algorithm.run(problem, seed=6, budget=Budget(seconds=0.05))
    assert result.cpu_time >= 0.05 or not seen
    assert all(stop() for stop in seen)  # the run's seconds are spent now


# -- danger-sweep ---------------------------------------------------------------------


def _grid(problem):
    inner = problem
    while hasattr(inner, "inner"):
        inner = inner.inner
    return inner, lines.grid_world(inner)


def test_the_visibility_graph_stops_between_batches_of_pairs():
    problem = REGISTRY.load_problem("paper-exp1", encoding="lines")
    _, world = _grid(problem)
    args = (world.start, world.target, world.bounds, world.polygons)
    plain = visibility.VisibilityGraph(*args)
    never = visibility.VisibilityGraph(*args, stop=lambda: False)
    for a, b in zip(plain.edges, never.edges, strict=True):
        np.testing.assert_array_equal(a, b)
    n = len(plain.nodes)
    batches = math.ceil(n * (n - 1) // 2 / visibility.PAIR_BATCH)
    stop = Asks(after=0)
    with pytest.raises(visibility.Stopped):
        visibility.VisibilityGraph(*args, stop=stop)
    assert stop.asked == 1 <= batches


def test_danger_sweep_stopped_while_its_graph_is_built_returns_an_empty_front():
    problem = REGISTRY.load_problem("paper-exp1", encoding="lines")
    algorithm = REGISTRY.load_algorithm("danger-sweep", levels=4, sides=16)
    result = algorithm.run(problem, seed=0, budget=Budget(seconds=1e-9))
    assert len(result.F) == 0 and result.info["stopped"]
    assert result.info["caps_visited"] == 0


def test_the_polishing_stops_before_a_solve_and_keeps_the_caps_finished():
    problem = REGISTRY.load_problem("paper-exp1", encoding="lines")
    inner, _ = _grid(problem)
    algorithm = REGISTRY.load_algorithm("danger-sweep", levels=4, sides=16)
    front = algorithm.box_front(inner)
    X, ok = lines.encode_lines(inner, front.paths)
    X, caps = X[ok], front.caps[ok]
    full = lines.lines_candidates(inner, X, caps)
    never = lines.lines_candidates(inner, X, caps, stop=lambda: False)
    np.testing.assert_array_equal(full, never)
    assert len(lines.lines_candidates(inner, X, caps, stop=lambda: True)) == 0
    stop = Asks(after=1)
    part = lines.lines_candidates(inner, X, caps, stop=stop)
    assert stop.asked == 2 and len(part) <= 1
    for y in part:
        assert lines.lines_feasible(inner, y)


# -- the lattice ----------------------------------------------------------------------


def test_the_lattice_stops_column_by_column_and_keeps_the_points_it_found():
    problem = REGISTRY.load_problem("paper-exp1", encoding="lines")
    model = tables.path_model(problem)
    values = tables.lattice_values(model, 9)
    stop = Asks(after=2)
    with pytest.raises(tables.Stopped):
        tables.segment_tables(model, values, stop)
    assert stop.asked == 3  # two columns' tables, then stopped
    built = tables.segment_tables(model, values)
    full = lattice_sweep.pareto_sweep(built, tol=1e-9)
    never = lattice_sweep.pareto_sweep(built, tol=1e-9, stop=lambda: False)
    np.testing.assert_array_equal(full.indices, never.indices)
    assert not never.stopped
    # Stopped inside the second programme: the first point found is kept, and is the full
    # front's first (the shortest path).
    columns = built.n_lines - 1
    lowering = len(built.inner_length)
    first = lowering + 2 * columns + lowering  # init's sorts, one lowering, one search...
    stop = Asks(after=first)
    part = lattice_sweep.pareto_sweep(built, tol=1e-9, stop=stop)
    assert part.stopped and 1 <= len(part.length) < len(full.length)
    assert part.length[0] == full.length[0] and part.danger[0] == full.danger[0]


def test_a_lattice_run_under_a_spent_budget_solves_nothing():
    problem = REGISTRY.load_problem("paper-exp1", encoding="lines")
    algorithm = REGISTRY.load_algorithm("lattice", levels=9)
    result = algorithm.run(problem, seed=0, budget=Budget(seconds=1e-9))
    assert len(result.F) == 0 and result.info["lattices"] == 0
    roomy = algorithm.run(problem, seed=0, budget=Budget(seconds=1e6))
    assert roomy.info["lattices"] == 3 and "stopped" not in roomy.info  # 3, 5, 9 levels


# -- the checker of a study's store ---------------------------------------------------


def _checker():
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        spec = importlib.util.spec_from_file_location(
            "check_overruns", ROOT / "benchmarks/check_overruns.py"
        )
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules["check_overruns"] = module  # its dataclasses look their module up
        spec.loader.exec_module(module)
        return module
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))


def _runs(rows):
    keys = ("problem", "algorithm", "run", "algorithm_name", "status", "budget_kind")
    keys += ("budget_value", "cpu_time")
    return pd.DataFrame([dict(zip(keys, r, strict=True)) for r in rows])


def test_the_checker_lists_the_runs_past_their_stated_overrun():
    check = _checker()
    runs = _runs(
        [
            ("p1", "mpso", 0, "mpso", "ok", "seconds", 0.5, 0.55),
            ("p1", "sweep", 0, "danger-sweep", "ok", "seconds", 0.5, 0.75),
            ("p2", "sweep", 0, "danger-sweep", "ok", "seconds", 0.5, None),
            ("p2", "mpso", 0, "mpso", "failed", "seconds", 0.5, 0.2),
            ("p2", "mine", 0, "my-own", "ok", "seconds", 0.5, 0.5),
            ("p3", "mpso", 0, "mpso", "ok", "evaluations", 100, 3.0),
        ]
    )
    stated = {"mpso": 0.1, "danger-sweep": 0.1}
    out = check.check_runs(runs, stated)
    assert not out.ok
    listed = "\n".join(out.listed)
    assert len(out.listed) == 5
    assert "p1 / sweep / run 0: cpu_time 0.750 s is +0.250 s" in listed
    assert "p2 / sweep / run 0: no cpu_time" in listed
    assert "p2 / mpso / run 0: status failed" in listed
    assert "no stated overrun for my-own" in listed
    assert "budget is evaluations 100, not seconds" in listed
    assert "p1 / mpso" not in listed
    assert out.largest["mpso"] == pytest.approx(0.05)
    skipped = check.check_runs(runs.iloc[:1], stated)
    assert skipped.ok and skipped.runs == {"mpso": 1}
    others = check.check_runs(runs.iloc[[0, 5]], stated, other_kinds=True)
    assert others.ok


def test_the_checker_says_so_in_one_line_when_the_folder_is_no_study(tmp_path, capsys):
    check = _checker()
    assert check.main([str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no results.sqlite here" in err[0]


def test_a_pass_reuses_the_reductions_of_the_passes_before(monkeypatch):
    """Under a seconds budget each pass encodes its whole front again; the reductions to
    k inner vertices (a search per path) are kept by cap and path, so a path reduced by
    one pass is not reduced again by the next."""
    problem = REGISTRY.load_problem("paper-exp1", encoding="waypoints")
    world = problem.world
    k = problem.k
    # A free path with more inner vertices than k: the straight line S-T cut into pieces
    # is not free here, so take the sweep's own shortest path and add points on its edges.
    algorithm = REGISTRY.load_algorithm("danger-sweep", levels=2, sides=16)
    front = algorithm.free_front(problem)
    base = front.paths[0]
    path = geometry.densify(base, 1e-3, k + 12)
    assert len(path) - 2 > k and world.exact_feasible(path[None])[0]
    calls = []
    reduce = sweep_solver.reduce_vertices

    def counting(*args, **kwargs):
        calls.append(1)
        return reduce(*args, **kwargs)

    monkeypatch.setattr(sweep_solver, "reduce_vertices", counting)
    cap = float(front.caps[0])
    plain = algorithm._within_k(problem, [path], [cap])
    assert len(calls) == 1
    algorithm._memo = {}
    first = algorithm._within_k(problem, [path], [cap])
    again = algorithm._within_k(problem, [path.copy()], [cap])
    assert len(calls) == 2  # the second call found the first's reduction
    np.testing.assert_array_equal(first[0], plain[0])
    np.testing.assert_array_equal(again[0], plain[0])


def test_a_cap_search_stopped_inside_counts_as_not_visited():
    """The search of one cap on a polygon world asks the stop between its batches of pair
    tests; a search stopped there raises Stopped, which ends the sweep with that cap not
    visited (and nothing of it cached)."""
    problem = REGISTRY.load_problem("paper-exp1", encoding="waypoints")
    algorithm = REGISTRY.load_algorithm("danger-sweep", levels=4, sides=16)
    graph = algorithm.planning_graph(problem)
    full = algorithm.free_front(problem, graph)
    planned: dict = {}
    asked = Asks(after=1)  # before cap 1, then inside its search (no extras: not asked)...
    part = algorithm.free_front(problem, graph, stop=asked, planned=planned)
    assert part.info["stopped"]
    assert part.info["caps_visited"] == len(planned) <= 1
    assert len(part.F) <= len(planned)
    never = algorithm.free_front(problem, graph, stop=lambda: False)
    np.testing.assert_array_equal(never.F, full.F)


def test_a_search_among_discs_raises_stopped_when_told_and_is_unchanged_otherwise():
    problem = REGISTRY.load_problem("paper-exp1", encoding="waypoints")
    algorithm = REGISTRY.load_algorithm("danger-sweep")
    graph = algorithm.planning_graph(problem)
    centres = np.asarray(problem.world.sources.positions, float).reshape(-1, 2)
    extras = visibility.circumscribed_polygons(centres, np.full(len(centres), 10.0), 16)
    plain = graph.shortest_path(extras)
    assert plain is not None
    np.testing.assert_array_equal(graph.shortest_path(extras, stop=lambda: False), plain)
    with pytest.raises(visibility.Stopped):
        graph.shortest_path(extras, stop=lambda: True)


def test_a_check_counter_past_its_deadline_refuses_and_is_spent():
    """Under a seconds budget the checks themselves stop a planner that polls its
    termination seldom; without a deadline the counter counts as before."""
    late = planner.CheckCounter(1_000, deadline=time.process_time() - 1.0)
    assert not late.take() and late.spent and late.used == 0 and late.refused == 1
    plain = planner.CheckCounter(1_000)
    assert all(plain.take() for _ in range(1_000)) and plain.spent and not plain.take()
    ahead = planner.CheckCounter(1_000, deadline=time.process_time() + 3600.0)
    assert all(ahead.take() for _ in range(1_000)) and ahead.used == 1_000


def test_a_solve_under_seconds_gives_its_checks_the_deadline_and_others_none(
    stepping_back, monkeypatch
):
    """The solve's checks carry its CPU deadline (its start plus its limit) under a
    seconds budget, and none under a budget of checks (which then runs as before)."""
    _, view, _ = stepping_back
    made = []

    class Spy(planner.CheckCounter):
        def __init__(self, limit, published=None, deadline=None):
            super().__init__(limit, published, deadline)
            made.append((deadline, time.process_time()))

    monkeypatch.setattr(planner, "CheckCounter", Spy)
    found = planner.solve(
        view.space, "rrtstar", seed=3, checks=200, seconds=planner.TimeLimit(0.05, 0.2)
    )
    deadline, built = made[-1]
    assert found.checks > 0 and deadline is not None and built < deadline <= built + 0.2
    planner.solve(view.space, "rrtstar", seed=3, checks=200)
    assert made[-1][0] is None
