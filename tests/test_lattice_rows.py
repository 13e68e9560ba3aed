"""The lattice with an ordinate in every grid row: a certificate of (in)feasibility.

Checked against brute force on tiny grids (every row combination
enumerated), against random continuous paths, and on a corridor that an
evenly spaced lattice misses.
"""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import pathbench
from pathbench import ValidationError
from pathbench.dominance import non_dominated

ROOT = Path(__file__).resolve().parents[1]
REGISTRY = pathbench.get_registry(ROOT)
pp = sys.modules[REGISTRY.entry("problem", "paper-exp1").factory.__module__]
tables = sys.modules[
    REGISTRY.entry("algorithm", "lattice").factory.__module__.rsplit(".", 1)[0] + ".tables"
]

TOL = 1e-9


def scenario(lines, rows, obstacles=(), sources=(), length=12.0, bounds=(-4.0, 4.0)):
    data = {
        "start": [0.0, 0.0],
        "target": [length, 0.0],
        "grid": {"lines": lines, "rows": rows, "y_bounds": list(bounds)},
        "danger": {"beta": 2.0, "sources": list(sources)},
        "obstacles": [{"vertices": v} for v in obstacles],
    }
    return pp.build_problem(data, origin="tiny.toml")


def lattice(problem, **params):
    return pathbench.load_algorithm("lattice", **params).run(problem, seed=0)


def row_combinations(problem) -> np.ndarray:
    """Every path whose ordinates are row midpoints: one per combination of rows, ``(n^m, m)``."""
    mid = tables.row_midpoints(problem)
    return np.array(list(itertools.product(mid, repeat=problem.m)))


def brute_force_rows_front(problem) -> np.ndarray:
    ev = problem.evaluate(row_combinations(problem))
    F = ev.F[ev.feasible]
    return F[non_dominated(F)] if len(F) else F


def clean(F, tol=TOL):
    """The points of F not dominated by another beyond ``tol`` (rounding-level ties merged)."""
    keep = [not (np.all(F <= p + tol, axis=1) & np.any(F < p - tol, axis=1)).any() for p in F]
    return F[np.array(keep, dtype=bool)] if len(F) else F


def same_points(A, B, tol=TOL):
    """The same front up to ``tol``: every point of each is within ``tol`` of one of the other."""
    A, B = clean(A), clean(B)
    if len(A) == 0 or len(B) == 0:
        return len(A) == len(B)
    distance = np.abs(A[:, None, :] - B[None, :, :]).max(axis=2)
    return bool(distance.min(axis=1).max() <= tol and distance.min(axis=0).max() <= tol)


@st.composite
def tiny_grids(draw):
    """Small scenarios whose obstacles often leave few (or no) feasible row sequences."""
    lines = draw(st.integers(1, 3))
    rows = draw(st.integers(2, {1: 12, 2: 8, 3: 5}[lines]))
    obstacles = []
    for _ in range(draw(st.integers(0, 4))):
        x0 = draw(st.floats(0.5, 10.5))
        y0 = draw(st.floats(-4.5, 3.5))
        w, h = draw(st.floats(0.3, 4.0)), draw(st.floats(0.3, 5.0))
        obstacles.append([[x0, y0], [x0 + w, y0], [x0 + w, y0 + h], [x0, y0 + h]])
    sources = (
        [
            {
                "at": [draw(st.floats(0.0, 12.0)), draw(st.floats(-3.5, 3.5))],
                "d_min": 0.5,
                "d_max": 3.0,
            }
        ]
        if draw(st.booleans())
        else []
    )
    return lines, rows, obstacles, sources


def build(instance):
    lines, rows, obstacles, sources = instance
    try:
        return scenario(lines, rows, obstacles, sources)
    except ValidationError:  # S or T inside an obstacle or its cell
        assume(False)


@settings(max_examples=30)
@given(tiny_grids())
def test_the_rows_lattice_front_is_the_front_over_every_row_combination(instance):
    """On tiny grids the front of levels="rows" is the front of all n^m row-midpoint paths."""
    problem = build(instance)
    result = lattice(problem, levels="rows")
    assert result.info["complete"]
    assert same_points(result.F, brute_force_rows_front(problem))


@settings(max_examples=30)
@given(tiny_grids(), st.integers(0, 2**32 - 1))
def test_a_feasible_path_anywhere_means_a_non_empty_rows_front(instance, seed):
    """A feasible continuous path has a feasible row-midpoint twin: the rows front is not empty.

    The twin passes through the same grid rows, so it has the same cr; and
    when no row combination is feasible, no continuous sample is either.
    """
    problem = build(instance)
    rng = np.random.default_rng(seed)
    X = problem.xl + rng.random((400, problem.m)) * (problem.xu - problem.xl)
    twins = tables.row_midpoints(problem)[problem.rows_of(X)]
    np.testing.assert_array_equal(problem.evaluate(X).G, problem.evaluate(twins).G)
    any_feasible_row_path = bool(problem.evaluate(row_combinations(problem)).feasible.any())
    front = lattice(problem, levels="rows").F
    assert (len(front) > 0) == any_feasible_row_path
    if problem.evaluate(X).feasible.any():
        assert len(front) > 0


@settings(max_examples=30)
@given(tiny_grids(), st.integers(2, 7))
def test_rows_true_adds_the_missing_rows_to_an_even_lattice(instance, levels):
    """With rows=True every row holds an ordinate, and the even levels are all kept."""
    problem = build(instance)
    values = tables.lattice_values(problem, levels, rows=True)
    assert tables.covers_every_row(problem, values)
    assert np.all(np.isin(np.linspace(*problem.y_bounds, levels), values))
    assert np.all(np.diff(values) > 0)
    result = lattice(problem, levels=levels, rows=True)
    assert result.info["complete"] and result.info["levels"] == len(values)
    assert (len(result.F) > 0) == bool(problem.evaluate(row_combinations(problem)).feasible.any())


def corridor():
    """Three columns; the middle one is blocked but for one row, [10, 12), that 5 levels miss."""
    wall = [
        [[34.0, -50.0], [66.0, -50.0], [66.0, 10.0], [34.0, 10.0]],
        [[34.0, 12.0], [66.0, 12.0], [66.0, 50.0], [34.0, 50.0]],
    ]
    return scenario(2, 50, wall, length=100.0, bounds=(-50.0, 50.0))


def test_an_even_lattice_can_miss_the_only_corridor():
    """5 even levels give an empty front (and say they are incomplete); the row lattices do not."""
    problem = corridor()
    coarse = lattice(problem, levels=5)
    assert len(coarse.F) == 0 and not coarse.info["complete"]
    for params in ({"levels": "rows"}, {"levels": 5, "rows": True}):
        result = lattice(problem, **params)
        assert result.info["complete"] and len(result.F) > 0
        assert np.all(problem.rows_of(result.X) == 30)  # through the corridor's row
        assert np.all(problem.evaluate(result.X).feasible)


def test_the_study_reference_front_is_a_complete_lattice():
    """reference_front = "lattice" finds the corridor even with levels = 5."""
    from pathbench.study.spec import ProblemEntry

    class Registry:  # the real lattice, on the corridor problem
        def load_problem(self, name, **overrides):
            return corridor()

        def load_algorithm(self, name, **params):
            return REGISTRY.load_algorithm(name, **params)

    lattice = REGISTRY.reference_providers()["lattice"]
    X, F = lattice.compute(Registry(), ProblemEntry("corridor", "corridor"), {"levels": 5})
    assert len(F) > 0 and np.all(corridor().evaluate(X).feasible)


def test_paper_lattice_fronts_are_complete_and_empty_where_the_readme_says():
    """paper-exp2 with 4 lines or 20 rows has no feasible path: a complete lattice proves it."""
    for overrides in ({"lines": 4}, {"rows": 20}):
        problem = REGISTRY.load_problem("paper-exp2", **overrides)
        result = lattice(problem, levels="rows")
        assert result.info["complete"] and len(result.F) == 0
    assert lattice(REGISTRY.load_problem("paper-exp1"), levels=201).info["complete"]


@pytest.mark.parametrize("levels", ["row", "201", 1])
def test_bad_levels_are_refused(levels):
    with pytest.raises(ValidationError, match="levels"):
        pathbench.load_algorithm("lattice", levels=levels)


def test_bad_rows_flag_is_refused():
    with pytest.raises(ValidationError, match="rows"):
        pathbench.load_algorithm("lattice", rows="yes")
