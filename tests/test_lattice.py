"""The lattice solver: its front against brute-force enumeration, its protocol, its errors."""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import pathbench
from pathbench import Budget, Evaluation, Problem, ValidationError
from pathbench.dominance import non_dominated

ROOT = Path(__file__).resolve().parents[1]
REGISTRY = pathbench.get_registry(ROOT)
pp = sys.modules[REGISTRY.entry("problem", "paper-exp1").factory.__module__]
_solver_module = REGISTRY.entry("algorithm", "lattice").factory.__module__
lattice = sys.modules[_solver_module.rsplit(".", 1)[0]]

TOL = 1e-9


def scenario(lines=2, rows=6, sources=(), obstacles=(), length=12.0):
    """A small scenario from S=(0,0) to T=(length,0) in the band [-4, 4]."""
    data = {
        "start": [0.0, 0.0],
        "target": [length, 0.0],
        "grid": {"lines": lines, "rows": rows, "y_bounds": [-4.0, 4.0]},
        "danger": {"beta": 2.0, "sources": list(sources)},
        "obstacles": [{"vertices": v} for v in obstacles],
    }
    return pp.build_problem(data, origin="tiny.toml")


def brute_force_front(problem, levels: int) -> np.ndarray:
    """The non-dominated objective vectors of every feasible lattice path, by enumeration."""
    values = np.linspace(*problem.y_bounds, levels)
    X = np.array(list(itertools.product(values, repeat=problem.m)))
    ev = problem.evaluate(X)
    F = ev.F[ev.feasible]
    return F[non_dominated(F)] if len(F) else F


def clean(F: np.ndarray, tol: float = TOL) -> np.ndarray:
    """The points of F not dominated by another beyond ``tol`` (rounding-level ties merged)."""
    keep = []
    for p in F:
        better = np.all(F <= p + tol, axis=1) & np.any(F < p - tol, axis=1)
        keep.append(not better.any())
    return F[np.array(keep, dtype=bool)] if len(F) else F


def assert_same_front(A: np.ndarray, B: np.ndarray, tol: float = TOL) -> None:
    A, B = clean(A, tol), clean(B, tol)
    for P, Q, label in (
        (A, B, "solver point missing from brute force"),
        (B, A, "brute-force point missing from solver"),
    ):
        for p in P:
            assert len(Q) and np.abs(Q - p).max(axis=1).min() <= tol, f"{label}: {p}"


def solve(problem, levels, **run):
    return pathbench.load_algorithm("lattice", levels=levels).run(problem, seed=0, **run)


SOURCE = {"at": [5.0, -1.0], "d_min": 1.0, "d_max": 4.0}
FAR_SOURCE = {"at": [9.0, 3.0], "d_min": 0.5, "d_max": 2.5}
BLOCK = [[3.5, 1.5], [7.5, 1.5], [7.5, 3.5], [3.5, 3.5]]
TRIANGLE = [[6.0, -4.0], [8.0, -1.5], [9.0, -4.0]]


@pytest.mark.parametrize(
    ("lines", "levels", "sources", "obstacles"),
    [
        (1, 7, [SOURCE], [BLOCK]),
        (2, 7, [SOURCE], [BLOCK]),
        (3, 5, [SOURCE, FAR_SOURCE], [BLOCK, TRIANGLE]),
        (3, 7, [SOURCE], [TRIANGLE]),
        (2, 6, [], [BLOCK]),
    ],
)
def test_front_equals_brute_force(lines, levels, sources, obstacles):
    """On small instances the solver's front is the front of all feasible lattice paths."""
    problem = scenario(lines=lines, sources=sources, obstacles=obstacles)
    result = solve(problem, levels)
    assert len(result.F) > 0
    assert_same_front(result.F, brute_force_front(problem, levels))
    # What it returns is already clean: no point dominated even up to rounding.
    assert len(clean(result.F)) == len(result.F)


@st.composite
def tiny_instances(draw):
    lines = draw(st.integers(1, 3))
    levels = draw(st.integers(2, {1: 9, 2: 7, 3: 6}[lines]))
    coordinate = st.floats(-3.5, 3.5)
    sources = [
        {
            "at": [draw(st.floats(0.0, 12.0)), draw(coordinate)],
            "d_min": d_min,
            "d_max": d_min + draw(st.floats(0.5, 4.0)),
        }
        for d_min in draw(st.lists(st.floats(0.0, 2.0), max_size=2))
    ]
    obstacles = []
    for _ in range(draw(st.integers(0, 2))):
        cx, cy = draw(st.floats(2.0, 10.0)), draw(coordinate)
        w, h = draw(st.floats(0.3, 2.5)), draw(st.floats(0.3, 2.5))
        obstacles.append([[cx - w, cy - h], [cx + w, cy - h], [cx, cy + h]])
    rows = draw(st.integers(2, 8))
    return lines, levels, rows, sources, obstacles


@settings(max_examples=40)
@given(tiny_instances())
def test_front_equals_brute_force_on_random_instances(instance):
    """For any small scenario, the solver's front equals the brute-force lattice front."""
    lines, levels, rows, sources, obstacles = instance
    try:
        problem = scenario(lines=lines, rows=rows, sources=sources, obstacles=obstacles)
    except ValidationError:
        assume(False)
    result = solve(problem, levels)
    assert_same_front(result.F, brute_force_front(problem, levels))


def test_returned_paths_are_evaluated_and_feasible():
    """X lies on the lattice, and the problem's own evaluation of X is the returned F with G = 0."""
    problem = pp.load_scenario(pp.SCENARIO_DIR / "paper-exp1.toml")
    result = solve(problem, 41)
    values = np.linspace(*problem.y_bounds, 41)
    assert np.all(np.isin(result.X, values))
    ev = problem.evaluate(result.X)
    np.testing.assert_allclose(ev.F, result.F, rtol=0, atol=TOL)
    assert np.all(ev.G == 0)
    assert np.all(non_dominated(result.F))
    assert np.all(np.diff(result.F[:, 0]) > 0) and np.all(np.diff(result.F[:, 1]) < 0)
    assert result.n_evals == len(result.F) and result.info["verified"]
    assert result.n_generations == 1 and len(result.history) == 1


def test_a_finer_lattice_is_never_worse():
    """Levels 9 contain levels 5, so the fine front weakly dominates every coarse front point."""
    problem = scenario(lines=3, sources=[SOURCE], obstacles=[TRIANGLE])
    coarse, fine = solve(problem, 5).F, solve(problem, 9).F
    for p in coarse:
        assert np.any(np.all(fine <= p + TOL, axis=1)), p


def test_blocked_band_gives_an_empty_front():
    """A wall across the band in a middle column leaves no feasible path: the front is empty."""
    wall = [[5.5, -4.5], [6.5, -4.5], [6.5, 4.5], [5.5, 4.5]]
    problem = scenario(lines=3, obstacles=[wall])
    result = solve(problem, 5)
    assert result.F.shape == (0, 2) and result.X.shape == (0, 3)
    assert result.n_evals == 0


def test_seed_is_ignored_and_runs_repeat():
    problem = scenario(lines=2, sources=[SOURCE], obstacles=[BLOCK])
    algorithm = pathbench.load_algorithm("lattice", levels=7)
    a, b = algorithm.run(problem, seed=1), algorithm.run(problem, seed=99)
    np.testing.assert_array_equal(a.X, b.X)
    np.testing.assert_array_equal(a.F, b.F)


def test_budget_smaller_than_front_skips_the_re_evaluation():
    """With fewer evaluations than front points, nothing is evaluated; F is the search's."""
    problem = scenario(lines=3, sources=[SOURCE, FAR_SOURCE], obstacles=[TRIANGLE])
    full = solve(problem, 7)
    assert len(full.F) >= 2
    short = solve(problem, 7, budget=Budget(evaluations=len(full.F) - 1))
    assert short.n_evals == 0 and not short.info["verified"]
    np.testing.assert_allclose(short.F, full.F, rtol=0, atol=TOL)
    np.testing.assert_array_equal(short.X, full.X)
    # A generation budget does not limit an exact solver.
    assert len(solve(problem, 7, budget=Budget(generations=1)).F) == len(full.F)


def test_segment_tables_match_the_evaluation_of_lattice_paths():
    """Summed segment lengths and the largest segment danger are the model's D and DF."""
    problem = scenario(lines=3, sources=[SOURCE, FAR_SOURCE], obstacles=[BLOCK])
    tables = lattice.segment_tables(problem, 5)
    combos = np.array(list(itertools.product(range(5), repeat=3)))
    ev = problem.evaluate(tables.values[combos])
    for k, indices in enumerate(combos):  # a few hundred paths, for a readable oracle
        length, danger = tables.path_objectives(indices)
        feasible = np.isfinite(danger)
        assert feasible == ev.feasible[k]
        assert abs(length - ev.F[k, 0]) <= TOL
        if feasible:
            assert danger == ev.F[k, 1]


class Sphere(Problem):
    """A problem that is not a path problem."""

    name = "sphere"
    n_var, n_constr = 2, 0
    xl, xu = np.zeros(2), np.ones(2)

    def _evaluate(self, X):
        return Evaluation(np.column_stack([X[:, 0], (X**2).sum(axis=1)]), np.zeros((len(X), 0)))


def test_other_problems_are_refused():
    with pytest.raises(ValidationError, match="path-planning problems only.*sphere"):
        pathbench.load_algorithm("lattice").run(Sphere(), seed=0)


@pytest.mark.parametrize("levels", [1, 0, -3, 2.5, True, "201"])
def test_levels_is_validated(levels):
    with pytest.raises(ValidationError, match="levels"):
        pathbench.load_algorithm("lattice", levels=levels)


def test_unknown_parameter_suggests_levels():
    with pytest.raises(ValidationError, match="levels"):
        pathbench.load_algorithm("lattice", level=5)
