"""Per-job savings: the occupancy-grid cache and the history's hypervolumes."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from strategies import path_scenario_data

import pathbench
from pathbench import ValidationError, indicators
from pathbench.algorithm import Generation
from pathbench.study.jobs import history_records

ROOT = Path(__file__).resolve().parents[1]
pp = sys.modules[pathbench.get_registry(ROOT).entry("problem", "paper-exp1").factory.__module__]
gridcache = sys.modules[pp.__name__ + ".gridcache"]
geometry = sys.modules[pp.__name__ + ".geometry"]


@settings(max_examples=40)
@given(path_scenario_data(max_obstacles=4), st.integers(1, 8), st.integers(1, 40))
def test_cached_grids_are_the_computed_ones(data, lines, rows):
    """Whatever the scenario and grid, the problem's (possibly cached) occupancy grid equals
    the grid computed afresh from its obstacles."""
    data["grid"].update(lines=lines, rows=rows)
    try:
        problem = pp.build_problem(data, origin="random.toml")
    except ValidationError:
        assume(False)
    polygons = [shapely.Polygon(v) for v in problem.obstacles_st]
    occupied, owner = geometry.occupancy_grid(
        polygons, problem.x_lines, problem.y_edges, geometry.AREA_TOLERANCE
    )
    np.testing.assert_array_equal(problem.occupancy, occupied)
    np.testing.assert_array_equal(problem.occupancy_owner, owner)


def test_the_same_problem_shares_its_grid_and_others_do_not():
    """Building a scenario twice reuses its grid (read-only); an override gets its own."""
    path = pp.SCENARIO_DIR / "paper-exp1.toml"
    a, b = pp.load_scenario(path), pp.load_scenario(path)
    assert a.occupancy is b.occupancy and not a.occupancy.flags.writeable
    c = pp.load_scenario(path, rows=101)
    assert c.occupancy.shape == (10, 101) and c.occupancy is not a.occupancy
    d = pp.load_scenario(path, start=[0.0, 0.5])  # moves the frame: another grid
    assert d.occupancy is not a.occupancy


def test_the_cache_is_bounded(monkeypatch):
    """The cache keeps at most MAX_GRIDS grids, dropping the least recently used."""
    monkeypatch.setattr(gridcache, "MAX_GRIDS", 3)
    gridcache.clear()
    path = pp.SCENARIO_DIR / "paper-exp1.toml"
    first = pp.load_scenario(path, rows=50)
    for rows in (51, 52, 53):
        pp.load_scenario(path, rows=rows)
    assert len(gridcache._grids) == 3
    assert pp.load_scenario(path, rows=50).occupancy is not first.occupancy  # was dropped
    assert pp.load_scenario(path, rows=53).occupancy is pp.load_scenario(path, rows=53).occupancy


fronts = st.lists(
    st.sampled_from(
        [
            [],
            [[10.0, 1.0]],
            [[10.0, 1.0], [20.0, 0.5]],
            [[20.0, 0.5], [10.0, 1.0]],
            [[5.0, np.nan], [30.0, 0.1]],
            [[250.0, 0.1]],
        ]
    ),
    max_size=30,
)


@given(fronts)
def test_history_records_equal_one_hypervolume_per_generation(history):
    """The history's records equal those of computing every generation's hypervolume on its
    own (non-finite rows left out), however fronts repeat."""
    ref = np.array([200.0, 2.0])
    generations = [
        Generation(
            i,
            50 * (i + 1),
            np.array(F, dtype=float).reshape(-1, 2),
            {"size": float(len(F))},
            None if i % 2 else 0.01 * i,
        )
        for i, F in enumerate(history)
    ]
    records = history_records(generations, ref)
    assert len(records) == len(generations)
    for gen, record in zip(generations, records, strict=True):
        F = gen.F[np.all(np.isfinite(gen.F), axis=1)]
        assert record == {
            "generation": gen.index,
            "n_evals": gen.n_evals,
            "hv": indicators.hypervolume(F, ref),
            "front_size": F.shape[0],
            "cpu_time": gen.cpu_time,
            "info": {"size": float(gen.F.shape[0])},
        }


@pytest.mark.parametrize("name", ["mpso", "nsga2"])
def test_history_records_of_a_run(name):
    """On a real run, the records equal the per-generation computation."""
    problem = pathbench.load_problem("paper-exp1")
    result = pathbench.load_algorithm(name).run(
        problem, seed=1, budget=pathbench.Budget(generations=40)
    )
    ref = np.array([200.0, 2.0])
    records = history_records(result.history, ref)
    expected = [indicators.hypervolume(g.F, ref) for g in result.history]
    assert [r["hv"] for r in records] == expected


def test_a_checked_batch_through_the_counter_is_counted_and_evaluated_as_before():
    """``evaluate_checked`` gives what ``evaluate`` gives, counts the rows, and goes through
    the inner problem's own ``evaluate`` when that is overridden."""
    from pathbench.problem import CountingProblem, Problem

    problem = pathbench.load_problem("paper-exp1")
    X = np.random.default_rng(3).uniform(problem.xl, problem.xu, (7, problem.n_var))
    counted = CountingProblem(problem)
    quick, plain = counted.evaluate_checked(X), problem.evaluate(X)
    np.testing.assert_array_equal(quick.F, plain.F)
    np.testing.assert_array_equal(quick.G, plain.G)
    assert (counted.count, counted.calls) == (7, 1)

    class Own(type(problem)):
        def evaluate(self, X):
            self.seen = len(X)
            return Problem.evaluate(self, X)

    own = object.__new__(Own)
    own.__dict__.update(problem.__dict__)
    CountingProblem(own).evaluate_checked(X)
    assert own.seen == 7
