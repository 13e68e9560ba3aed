"""Parameter grids in study files (``key = { grid = [...] }``): expansion, labels, validation
per combination, the earlier spelling refused, columns."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from helpers import copy_workspace, write

import pathbench
from pathbench import ValidationError
from pathbench.registry import discover
from pathbench.study import load_results, run_study
from pathbench.study.jobs import make_jobs
from pathbench.study.seeds import job_seed
from pathbench.study.spec import StudySpec, load_study

ROOT = Path(__file__).parents[1]

GRID = """
name = "grid"
runs = 2
seed = 3
budget = { generations = 3 }
[problems.toy]
shift = { grid = [0.0, 0.5] }
n_var = { grid = [2, 3] }
[problems.plain]
name = "toy"
[algorithms.search]
pop_size = { grid = [4, 8, 16] }
[algorithms.fixed]
name = "search"
[indicators.hv]
ref = [4.0, 4.0]
"""

TOY_LABELS = ["toy[shift=0.0,n_var=2]", "toy[shift=0.0,n_var=3]",
              "toy[shift=0.5,n_var=2]", "toy[shift=0.5,n_var=3]", "plain"]
SEARCH_LABELS = ["search[pop_size=4]", "search[pop_size=8]", "search[pop_size=16]", "fixed"]


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    return copy_workspace(tmp_path_factory, "grid")


@pytest.fixture(scope="module")
def registry(workspace):
    return discover(workspace, entry_points=False)


def test_grid_expands_to_the_product_with_labels_in_file_order(tmp_path, registry):
    spec = load_study(write(tmp_path, GRID), registry)
    assert [p.label for p in spec.problems] == TOY_LABELS
    assert [a.label for a in spec.algorithms] == SEARCH_LABELS
    first = spec.problems[1]
    assert (first.group, first.grid, first.overrides) == (
        "toy", {"shift": 0.0, "n_var": 3}, {"shift": 0.0, "n_var": 3})
    plain = spec.problems[-1]
    assert (plain.group, plain.grid) == ("plain", {})
    assert all(a.budget == pathbench.Budget(generations=3) for a in spec.algorithms)
    jobs = make_jobs(spec)
    assert len(jobs) == 5 * 4 * 2
    assert all(j.seed == job_seed(3, j.problem, j.algorithm, j.run) for j in jobs)
    assert len({j.seed for j in jobs}) == len(jobs)
    again = StudySpec.from_normalised(spec.normalised())
    assert again.problems == spec.problems and again.algorithms == spec.algorithms


def test_a_bad_value_inside_a_grid_names_its_combination(tmp_path, registry):
    text = GRID.replace("[4, 8, 16]", "[4, -2, 16]")
    text = text.replace("n_var = { grid = [2, 3] }", "n_var = { grid = [2, 1] }")
    with pytest.raises(ValidationError) as info:
        load_study(write(tmp_path, text), registry)
    reasons = info.value.reasons
    assert any("algorithms.search[pop_size=-2]: search: pop_size must be a positive" in r
               for r in reasons), reasons
    assert any("problems.toy[shift=0.5,n_var=1]:" in r and "n_var" in r for r in reasons)
    assert any("problems.toy[shift=0.0,n_var=1]:" in r for r in reasons)
    assert not any("pop_size=4]" in r or "n_var=2]" in r for r in reasons)
    assert len(reasons) == 3


@pytest.mark.parametrize(("old", "new", "message"), [
    ("[4, 8, 16]", "[]", "algorithms.search.pop_size: is an empty grid"),
    ("[4, 8, 16]", "[4, 4]",
     "algorithms.search[pop_size=4]: label 'search[pop_size=4]' is also"),
    ("pop_size = { grid = [4, 8, 16] }", "pop_sise = { grid = [4, 8] }",
     "did you mean 'pop_size'"),
    ("[algorithms.fixed]", '[algorithms."search[pop_size=8]"]', "is also the label of"),
])
def test_grid_mistakes_are_named(tmp_path, registry, old, new, message):
    with pytest.raises(ValidationError) as info:
        load_study(write(tmp_path, GRID.replace(old, new)), registry)
    assert any(message in r for r in info.value.reasons), info.value.reasons


PATHS = """
name = "paths"
runs = 1
[problems.exp1]
name = "paper-exp1"
{lines}
[algorithms.mpso]
budget = {{ generations = 5 }}
swarm_size = 10
[indicators.hv]
ref = [200.0, 2.0]
"""


def test_a_list_valued_parameter_is_one_value_and_a_grid_of_lists_expands(tmp_path):
    one = load_study(write(tmp_path, PATHS.format(lines="y_bounds = [-50, 50]")), workspace=ROOT)
    assert [(p.label, p.overrides, p.grid) for p in one.problems] == [
        ("exp1", {"y_bounds": [-50, 50]}, {})]
    assert "grid" not in one.normalised()["problems"]["exp1"]  # hash of plain studies unchanged
    two = load_study(write(tmp_path, PATHS.format(
        lines="y_bounds = { grid = [[-50, 50], [-60, 60.5]] }\nlines = { grid = [4, 9] }")), workspace=ROOT)
    assert [p.label for p in two.problems] == [
        "exp1[y_bounds=[-50,50],lines=4]", "exp1[y_bounds=[-50,50],lines=9]",
        "exp1[y_bounds=[-60,60.5],lines=4]", "exp1[y_bounds=[-60,60.5],lines=9]"]
    assert two.problems[2].overrides == {"y_bounds": [-60, 60.5], "lines": 4}
    with pytest.raises(ValidationError) as info:
        load_study(write(tmp_path, PATHS.format(lines="y_bounds = { grid = [[-50, 50], [50, -50]] }")),
                   workspace=ROOT)
    assert all("problems.exp1[y_bounds=[50,-50]]" in r for r in info.value.reasons), \
        info.value.reasons


def test_grid_columns_and_expanded_entries_in_the_results(tmp_path, workspace):
    study = write(tmp_path, GRID)
    run = run_study(study, out=tmp_path / "r", workers=1, workspace=workspace, quiet=True)
    assert run.complete and run.total == 40
    results = load_results(tmp_path / "r")
    runs = results.runs
    assert {"problem_group", "algorithm_group", "problem.shift", "problem.n_var",
            "algorithm.pop_size"} <= set(runs.columns)
    assert results.grid_columns == ["problem.shift", "problem.n_var", "algorithm.pop_size"]
    assert set(runs["problem_group"]) == {"toy", "plain"}
    assert set(runs["algorithm_group"]) == {"search", "fixed"}
    row = runs[(runs["problem"] == "toy[shift=0.5,n_var=3]")
               & (runs["algorithm"] == "search[pop_size=16]")].iloc[0]
    assert (row["problem.shift"], row["problem.n_var"], row["algorithm.pop_size"]) == (0.5, 3, 16)
    assert runs["problem.n_var"].dtype == "Int64" and runs["problem.shift"].dtype == float
    plain = runs[runs["problem"] == "plain"]
    assert plain["problem.shift"].isna().all() and plain["problem.n_var"].isna().all()
    assert runs.loc[runs["algorithm"] == "fixed", "algorithm.pop_size"].isna().all()
    # the grid values are the values the runs had
    wide = runs[runs["algorithm"] == "search[pop_size=16]"]
    assert (wide["n_evals"] == 16 * 3).all()
    X, _ = results.front("toy[shift=0.0,n_var=2]", "fixed", 0)
    assert X.shape[1] == 2
    assert [p.group for p in results.study.problems] == ["toy"] * 4 + ["plain"]
    assert results.study.algorithms[2].grid == {"pop_size": 16}
    tidy = results.tidy(grid=True)
    assert list(tidy.columns[:8]) == ["problem", "algorithm", "run", "problem_group",
                                      "algorithm_group", *results.grid_columns]
    assert list(results.tidy().columns) == ["problem", "algorithm", "run", "indicator", "value"]


def test_each_grid_point_gets_its_own_lattice_reference(tmp_path):
    text = PATHS.format(lines="lines = { grid = [4, 9] }").replace(
        'name = "paths"', 'name = "paths"\nreference_front = { provider = "lattice", levels = 41 }')
    study = write(tmp_path, text)
    assert run_study(study, out=tmp_path / "r", workers=1, workspace=ROOT, quiet=True).complete
    results = load_results(tmp_path / "r")
    for lines in (4, 9):
        problem = pathbench.load_problem("paper-exp1", lines=lines)
        F = pathbench.load_algorithm("lattice", levels=41, rows=True).run(problem, seed=0).F
        F = F[np.lexsort((F[:, 1], F[:, 0]))]
        np.testing.assert_array_equal(results.reference_front(f"exp1[lines={lines}]"), F)
    assert pd.api.types.is_integer_dtype(results.runs["problem.lines"])
