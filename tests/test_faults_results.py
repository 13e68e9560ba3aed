"""A wrong front is never stored as a result: Algorithm.run re-evaluates what it returns."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import WORKSPACE, copy_workspace, write
from hypothesis import given, settings
from hypothesis import strategies as st

from pathbench import Algorithm, Budget, RunResult
from pathbench.algorithm import FRONT_ATOL, FRONT_RTOL, check_front
from pathbench.dominance import non_dominated
from pathbench.errors import InvalidFront
from pathbench.registry import get_registry
from pathbench.study import load_results, run_study

HOSTILE = """
name = "hostile"
runs = 1
[problems.toy]
[algorithms.honest]
name = "hostile"
[algorithms.transposed]
name = "hostile"
mode = "transpose"
[algorithms.transposed3]
name = "hostile"
mode = "transpose"
points = 3
[algorithms.zeros]
name = "hostile"
mode = "zeros"
[algorithms.dominated]
name = "hostile"
mode = "dominated"
[algorithms.outside]
name = "hostile"
mode = "outside"
[indicators.hv]
ref = [4.0, 4.0]
"""


@pytest.fixture(scope="module")
def toy():
    return get_registry(WORKSPACE).load_problem("toy")


def honest_front(problem, seed: int, n: int = 40):
    rng = np.random.default_rng(seed)
    X = problem.xl + rng.random((n, problem.n_var)) * (problem.xu - problem.xl)
    ev = problem.evaluate(X)
    X, F = X[ev.feasible], ev.F[ev.feasible]
    keep = non_dominated(F)
    return X[keep], F[keep]


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    row=st.integers(0, 100),
    col=st.integers(0, 1),
    factor=st.floats(2.0, 1e6),
    sign=st.sampled_from([-1.0, 1.0]),
)
def test_an_honest_front_passes_and_any_changed_objective_fails(toy, seed, row, col, factor, sign):
    """A front of evaluated feasible non-dominated points passes; moving one objective by
    more than the tolerance makes it fail, naming that row."""
    X, F = honest_front(toy, seed)
    cX, cF = check_front(toy, X, F)
    assert np.array_equal(cX, X) and np.array_equal(cF, F)
    wrong = F.copy()
    row %= F.shape[0]
    wrong[row, col] += sign * factor * (FRONT_ATOL + FRONT_RTOL * abs(F[row, col]))
    with pytest.raises(InvalidFront, match=f"F\\[{row}\\]"):
        check_front(toy, X, wrong)


def test_the_check_is_not_charged_to_the_budget(toy):
    result = get_registry(WORKSPACE).load_algorithm("hostile").run(toy, seed=1)
    assert result.n_evals == 32 and result.n_check_evals == result.F.shape[0] == 2


def test_an_empty_front_passes_and_shapes_are_never_guessed(toy):
    X, F = check_front(toy, np.empty((0,)), np.empty((0, 2)))
    assert X.shape == (0, 3) and F.shape == (0, 2)
    X, F = honest_front(toy, 1)
    for bad in (F.reshape(-1), F[:, :1], F[:-1]):
        with pytest.raises(InvalidFront, match="shape"):
            check_front(toy, X, bad)


class ClaimsTheOrigin(Algorithm):
    """Returns F = [[0, 0]] beside an infeasible path, as a broken plugin did."""

    name = "claims-the-origin"

    def _run(self, problem, *, rng, seed, budget, callback):
        return RunResult(X=np.zeros((1, problem.n_var)), F=np.zeros((1, 2)))


def test_a_claimed_ideal_point_beside_an_infeasible_path_fails_on_the_paper_problem():
    problem = get_registry().load_problem("paper-exp1")
    assert not problem.evaluate(np.zeros((1, problem.n_var))).feasible[0]
    with pytest.raises(InvalidFront) as info:
        ClaimsTheOrigin().run(problem, seed=0, budget=Budget(evaluations=1))
    assert "do not have" in str(info.value) and "infeasible" in str(info.value)


def test_a_study_records_wrong_fronts_as_failed_with_the_reason(tmp_path_factory):
    workspace = copy_workspace(tmp_path_factory, "hostile")
    study = write(workspace.parent, HOSTILE)
    run = run_study(study, out=workspace.parent / "r", workers=1, workspace=workspace, quiet=True)
    assert run.counts == {"ok": 1, "failed": 5}
    runs = load_results(workspace.parent / "r").runs.set_index("algorithm")
    assert runs.loc["honest", "status"] == "ok" and runs.loc["honest", "n_evals"] == 32
    expected = {
        "transposed": "objectives that its decision vectors do not have",
        "transposed3": "F of shape (2, 3)",
        "zeros": "infeasible point",
        "dominated": "dominated points",
        "outside": "outside the problem's bounds",
    }
    for label, reason in expected.items():
        row = runs.loc[label]
        assert row["status"] == "failed" and reason in row["error"], (label, row["error"])
        assert "InvalidFront" in row["error"] and np.isnan(row["hv"]) and row["front_size"] == 0
