"""The cmop family: its problems, the frozen suite cmop-v1 and its reference fronts."""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from pathbench_plugins.problems.cmop import PROBLEMS, load_suite, read_problem_file

import pathbench
from pathbench import Budget, ValidationError
from pathbench.dominance import non_dominated
from pathbench.indicators import hypervolume

# Slow: the test problems' fronts regenerated and run (skipped by `pytest -m "not slow"`).
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
REGISTRY = pathbench.get_registry()
SUITE = load_suite("cmop-v1")
MEMBERS = {m.name: m for m in SUITE.problems}
#: How far (in range-normalised objectives, by the additive epsilon) a solver's point may
#: lie beyond the stored front: the front's spacing, about 1/700 of its range at most.
SPACING = 3e-3


def _tool(name: str):
    """A module of tools/cmop (release tooling, not installed)."""
    spec = importlib.util.spec_from_file_location(f"cmop_{name}", ROOT / f"tools/cmop/{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault(f"cmop_{name}", module)
    spec.loader.exec_module(module)
    return module


def test_the_suite_lists_at_least_ten_problems_each_read_from_its_file():
    """cmop-v1 has at least ten members; each member's problem file reads to its problem."""
    members = REGISTRY.suite("cmop-v1").members()
    assert len(members) >= 10
    for member in members:
        problem = REGISTRY.load_problem(str(member["scenario"]))
        assert type(problem) is PROBLEMS[member["label"]]
        assert member["encoding"] == "real" and member["overrides"] == {}


@pytest.mark.parametrize("name", sorted(MEMBERS))
def test_every_front_point_is_feasible_and_reproduces_its_objectives(name):
    """Each stored front point evaluates, through the problem's own evaluate, to its stored F,
    feasible; the points are distinct and mutually non-dominated; the stored hypervolume is
    that of the front at the member's reference point, which follows the suite's rule."""
    member = MEMBERS[name]
    front = member.reference()
    problem = PROBLEMS[name]()
    ev = problem.evaluate(front["X"])
    np.testing.assert_allclose(ev.F, front["F"], rtol=1e-12, atol=1e-12)
    assert ev.feasible.all(), f"{name}: {int((~ev.feasible).sum())} infeasible front points"
    assert non_dominated(front["F"]).all()
    assert len(np.unique(front["F"], axis=0)) == len(front["F"])
    F = front["F"]
    rule = F.max(axis=0) + (F.max(axis=0) - F.min(axis=0)) / 10
    np.testing.assert_allclose(member.hv_ref, rule, rtol=1e-12)
    assert math.isclose(front["hv"], hypervolume(F, member.hv_ref), rel_tol=1e-9)
    assert front["provenance"] and front["provider"] == member.provider


@pytest.mark.parametrize("name", ["tnk", "ctp2", "ctp3", "ctp4", "ctp5", "ctp6", "ctp7", "ctp8"])
def test_front_points_off_the_unconstrained_front_lie_on_a_constraint_boundary(name):
    """Where a front point is not on the unconstrained front (TNK: all of them; CTP: g > 1),
    a constraint is active: its largest G is within 1e-8 of 0."""
    front = MEMBERS[name].reference()
    G = PROBLEMS[name]().evaluate(front["X"]).G
    off = np.ones(len(G), bool) if name == "tnk" else front["X"][:, 1] > 0
    assert off.any()
    assert np.all(G[off].max(axis=1) > -1e-8)


def test_the_analytic_fronts_regenerate_to_the_stored_ones():
    """The generator's fronts of BNH, SRN, TNK, OSY and CTP1 (formulas, no search) are the
    stored ones, point for point."""
    generator = _tool("make_suite")
    for name in ("bnh", "srn", "tnk", "osy", "ctp1"):
        X, F = generator.front_of(name)
        stored = MEMBERS[name].reference()
        assert MEMBERS[name].provider == "analytic"
        np.testing.assert_array_equal(F, stored["F"])
        np.testing.assert_array_equal(X, stored["X"])


def test_the_problems_agree_with_pymoo():
    """Objectives equal pymoo's and feasibility is pymoo's, on random points of each box
    (pymoo's CTP2-CTP8 divide by a term that can vanish: those rows are left out)."""
    from pymoo.problems import get_problem

    rng = np.random.default_rng(5)
    for name, cls in PROBLEMS.items():
        ours, theirs = cls(), get_problem(name)
        X = ours.xl + rng.random((500, ours.n_var)) * (ours.xu - ours.xl)
        ev = ours.evaluate(X)
        with np.errstate(all="ignore"):
            F, G = theirs.evaluate(X, return_values_of=["F", "G"])
        G = np.asarray(G).reshape(len(X), -1)
        finite = np.isfinite(G).all(axis=1)
        np.testing.assert_allclose(ev.F, F, rtol=1e-12, atol=1e-12, err_msg=name)
        assert finite.mean() > 0.9
        np.testing.assert_array_equal(ev.feasible[finite], (G[finite] <= 0).all(axis=1))


@pytest.mark.parametrize("name", sorted(MEMBERS))
def test_no_solver_point_lies_beyond_the_front(name):
    """No point of an NSGA-II run (3,000 evaluations) is better than the stored front by
    more than its spacing: the front weakly dominates each, up to that additive epsilon."""
    front = MEMBERS[name].reference()["F"]
    scale = front.max(axis=0) - front.min(axis=0)
    problem = REGISTRY.load_problem(name)
    result = REGISTRY.load_algorithm("nsga2").run(problem, seed=1, budget=Budget(evaluations=3000))
    F = np.asarray(result.F)
    assert len(F)
    gap = np.min(np.max((front[None] - F[:, None]) / scale, axis=2), axis=1)
    assert gap.max() <= SPACING
    assert hypervolume(F, MEMBERS[name].hv_ref) <= MEMBERS[name].reference()["hv"]


def test_the_srn_front_extends_beyond_the_often_quoted_pareto_set():
    """SRN's front is not only x1 = -2.5: points on the second constraint's boundary with
    x1 up to 1.1 and on the circle down to x1 = -4.84 are on it, and none of them is dominated
    by the x1 = -2.5 piece."""
    X = MEMBERS["srn"].reference()["X"]
    assert X[:, 0].max() == pytest.approx(1.1) and X[:, 0].min() == pytest.approx(-4.84, abs=0.01)
    line = np.column_stack([np.full(200, -2.5), np.linspace(2.5, math.sqrt(218.75) - 1e-9, 200)])
    problem = PROBLEMS["srn"]()
    F, L = problem.evaluate(X).F, problem.evaluate(line).F
    off = np.abs(X[:, 0] + 2.5) > 1e-9
    dominated = np.all(L[None] <= F[off, None], axis=2).any(axis=1)
    assert off.sum() > 100 and not dominated.any()


def test_the_swarms_run_and_world_planners_refuse_in_one_line():
    """MPSO and WMPSO run on a cmop problem (they need only bounds and evaluate); the lattice,
    danger-sweep and an OMPL planner refuse it with a ValidationError of one line."""
    problem = REGISTRY.load_problem("ctp2")
    for name in ("mpso", "wmpso"):
        result = REGISTRY.load_algorithm(name).run(problem, seed=0, budget=Budget(generations=5))
        assert len(result.F) and problem.evaluate(result.X).feasible.all()
    for name in ("lattice", "danger-sweep", "ompl-rrtconnect"):
        if name not in REGISTRY.names("algorithm"):
            continue
        with pytest.raises(ValidationError) as caught:
            REGISTRY.load_algorithm(name).run(problem, seed=0, budget=Budget(evaluations=100))
        assert "\n" not in str(caught.value)


def test_the_reader_takes_cmop_files_only(tmp_path):
    """A TOML file without a [cmop] table is another reader's (None); an unknown problem or
    an option is refused with the file's name."""
    other = tmp_path / "other.toml"
    other.write_text("start = [0, 0]\n", encoding="utf-8")
    assert read_problem_file(other) is None
    assert read_problem_file(tmp_path / "x.scen") is None
    wrong = tmp_path / "wrong.toml"
    wrong.write_text('[cmop]\nproblem = "ctp9"\n', encoding="utf-8")
    with pytest.raises(ValidationError, match="wrong.toml: unknown cmop problem 'ctp9'"):
        read_problem_file(wrong)
    nested = tmp_path / "nested.toml"
    nested.write_bytes(b"start = " + b"[" * 5000)
    assert read_problem_file(nested) is None  # too deep to parse: the other readers explain
    right = tmp_path / "right.toml"
    right.write_text('[cmop]\nproblem = "ctp9"\n'.replace("ctp9", "bnh"), encoding="utf-8")
    assert type(read_problem_file(right)) is PROBLEMS["bnh"]
    with pytest.raises(ValidationError, match="takes no options"):
        read_problem_file(right, n_var=3)


def test_the_best_subset_bound_is_the_best_of_every_subset():
    """The k-point bound of the report's summary equals the best hypervolume over every
    k-subset of a small front (brute force)."""
    from itertools import combinations

    rng = np.random.default_rng(3)
    f1 = np.sort(rng.random(9))
    F = np.column_stack([f1, 1 - np.sqrt(f1) + 0.05 * rng.random(9)])
    F = F[non_dominated(F)]
    ref = (1.1, 1.2)
    brute = max(hypervolume(F[list(c)], ref) for c in combinations(range(len(F)), 3))
    bound = _tool("docs_report").best_subset_ratio(F, ref, 3)
    assert bound == pytest.approx(brute / hypervolume(F, ref), rel=1e-12)


def test_the_summary_flags_a_run_beyond_its_front():
    """The report summary's check says so when a run's HV ratio is above 1."""
    docs_report = _tool("docs_report")
    good = {("bnh", "mpso"): [0.9, 0.95], ("bnh", "nsga2"): [0.99]}
    assert "no run exceeds its reference front" in docs_report.ratio_table(good)
    bad = {("bnh", "mpso"): [0.9, 1.001], ("bnh", "nsga2"): [0.99]}
    assert "a run exceeds its front" in docs_report.ratio_table(bad)
