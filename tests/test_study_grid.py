"""Parameter grids in study files (``key = { grid = [...] }``): expansion, labels, validation
per combination, the earlier spelling refused, columns."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from helpers import copy_workspace, write
from hypothesis import given
from hypothesis import strategies as st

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

TOY_LABELS = [
    "toy[shift=0.0,n_var=2]",
    "toy[shift=0.0,n_var=3]",
    "toy[shift=0.5,n_var=2]",
    "toy[shift=0.5,n_var=3]",
    "plain",
]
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
        "toy",
        {"shift": 0.0, "n_var": 3},
        {"shift": 0.0, "n_var": 3},
    )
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
    assert any(
        "algorithms.search[pop_size=-2]: search: pop_size must be a positive" in r for r in reasons
    ), reasons
    assert any("problems.toy[shift=0.5,n_var=1]:" in r and "n_var" in r for r in reasons)
    assert any("problems.toy[shift=0.0,n_var=1]:" in r for r in reasons)
    assert not any("pop_size=4]" in r or "n_var=2]" in r for r in reasons)
    assert len(reasons) == 3


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("[4, 8, 16]", "[]", "algorithms.search.pop_size: is an empty grid"),
        (
            "[4, 8, 16]",
            "[4, 4]",
            "algorithms.search.pop_size: the grid holds 4 more than once",
        ),
        (
            "pop_size = { grid = [4, 8, 16] }",
            "pop_sise = { grid = [4, 8] }",
            "did you mean 'pop_size'",
        ),
        ("[algorithms.fixed]", '[algorithms."search[pop_size=8]"]', "is also the label of"),
    ],
)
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
        ("exp1", {"y_bounds": [-50, 50]}, {})
    ]
    assert "grid" not in one.normalised()["problems"]["exp1"]  # hash of plain studies unchanged
    two = load_study(
        write(
            tmp_path,
            PATHS.format(
                lines="y_bounds = { grid = [[-50, 50], [-60, 60.5]] }\nlines = { grid = [4, 9] }"
            ),
        ),
        workspace=ROOT,
    )
    assert [p.label for p in two.problems] == [
        "exp1[y_bounds=[-50,50],lines=4]",
        "exp1[y_bounds=[-50,50],lines=9]",
        "exp1[y_bounds=[-60,60.5],lines=4]",
        "exp1[y_bounds=[-60,60.5],lines=9]",
    ]
    assert two.problems[2].overrides == {"y_bounds": [-60, 60.5], "lines": 4}
    with pytest.raises(ValidationError) as info:
        load_study(
            write(tmp_path, PATHS.format(lines="y_bounds = { grid = [[-50, 50], [50, -50]] }")),
            workspace=ROOT,
        )
    assert all("problems.exp1[y_bounds=[50,-50]]" in r for r in info.value.reasons), (
        info.value.reasons
    )


def test_grid_columns_and_expanded_entries_in_the_results(tmp_path, workspace):
    study = write(tmp_path, GRID)
    run = run_study(study, out=tmp_path / "r", workers=1, workspace=workspace, quiet=True)
    assert run.complete and run.total == 40
    results = load_results(tmp_path / "r")
    runs = results.runs
    assert {
        "problem_group",
        "algorithm_group",
        "problem.shift",
        "problem.n_var",
        "algorithm.pop_size",
    } <= set(runs.columns)
    assert results.grid_columns == ["problem.shift", "problem.n_var", "algorithm.pop_size"]
    assert set(runs["problem_group"]) == {"toy", "plain"}
    assert set(runs["algorithm_group"]) == {"search", "fixed"}
    row = runs[
        (runs["problem"] == "toy[shift=0.5,n_var=3]") & (runs["algorithm"] == "search[pop_size=16]")
    ].iloc[0]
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
    assert list(tidy.columns[:8]) == [
        "problem",
        "algorithm",
        "run",
        "problem_group",
        "algorithm_group",
        *results.grid_columns,
    ]
    assert list(results.tidy().columns) == ["problem", "algorithm", "run", "indicator", "value"]


def test_each_grid_point_gets_its_own_lattice_reference(tmp_path):
    text = PATHS.format(lines="lines = { grid = [4, 9] }").replace(
        'name = "paths"', 'name = "paths"\nreference_front = { provider = "lattice", levels = 41 }'
    )
    study = write(tmp_path, text)
    assert run_study(study, out=tmp_path / "r", workers=1, workspace=ROOT, quiet=True).complete
    results = load_results(tmp_path / "r")
    for lines in (4, 9):
        problem = pathbench.load_problem("paper-exp1", lines=lines)
        F = pathbench.load_algorithm("lattice", levels=41, rows=True).run(problem, seed=0).F
        F = F[np.lexsort((F[:, 1], F[:, 0]))]
        np.testing.assert_array_equal(results.reference_front(f"exp1[lines={lines}]"), F)
    assert pd.api.types.is_integer_dtype(results.runs["problem.lines"])


# -- the explicit spelling -----------------------------------------------------------------


def test_the_sensitivity_study_expands_to_the_jobs_the_bare_array_spelling_gave():
    """The converted sensitivity study has the jobs, seeds and hash recorded before the change."""
    import json

    old = json.loads((ROOT / "tests" / "data" / "sensitivity-jobs.json").read_text())
    spec = load_study(ROOT / "studies" / "sensitivity.toml", workspace=ROOT)
    assert spec.config_hash() == old["config_hash"]  # a store of the old spelling resumes
    cells: dict = {}
    for job in make_jobs(spec):
        cell = cells.setdefault(
            (job.problem, job.algorithm),
            {
                "problem": job.problem,
                "problem_name": job.problem_name,
                "problem_overrides": dict(job.problem_overrides),
                "algorithm": job.algorithm,
                "algorithm_name": job.algorithm_name,
                "algorithm_params": dict(job.algorithm_params),
                "budget": job.budget,
                "hv_ref": list(job.hv_ref),
                "seeds": [],
            },
        )
        assert job.run == len(cell["seeds"])
        cell["seeds"].append(job.seed)
    assert list(cells.values()) == old["cells"]
    assert len(old["cells"]) == 12 * 9 and all(len(c["seeds"]) == old["runs"] for c in old["cells"])


def test_the_paper_study_keeps_its_configuration_hash():
    """A study without grids hashes as before the grid spelling changed (resume depends on it)."""
    spec = load_study(ROOT / "studies" / "paper.toml", workspace=ROOT)
    assert spec.config_hash() == "707c3f60fdfe20f5"


@pytest.mark.parametrize(
    ("old", "new", "field", "spelling"),
    [
        (
            "pop_size = { grid = [4, 8, 16] }",
            "pop_size = [4, 8, 16]",
            "algorithms.search.pop_size: is an array, but pop_size takes one value "
            "(its default is 8)",
            "pop_size = { grid = [4, 8, 16] }",
        ),
        (
            "shift = { grid = [0.0, 0.5] }",
            "shift = [0.0, 0.5]",
            "problems.toy.shift: is an array",
            "shift = { grid = [0.0, 0.5] }",
        ),
        (
            '[algorithms.fixed]\nname = "search"',
            '[algorithms.fixed]\nname = "search"\ndelay = [0, 0.5]',
            "algorithms.fixed.delay: is an array",
            "delay = { grid = [0, 0.5] }",
        ),
    ],
)
def test_the_bare_array_spelling_of_a_grid_is_refused_with_the_one_to_write(
    tmp_path, registry, old, new, field, spelling
):
    with pytest.raises(ValidationError) as info:
        load_study(write(tmp_path, GRID.replace(old, new)), registry)
    reasons = info.value.reasons
    assert any(field in r and f"write {spelling}" in r for r in reasons), reasons
    assert len(reasons) == 1, reasons  # refused once, nothing else follows from it


@pytest.mark.parametrize(
    ("lines", "field", "spelling"),
    [
        ("lines = [4, 9]", "problems.exp1.lines", "lines = { grid = [4, 9] }"),
        (
            "y_bounds = [[-50, 50], [-60, 60]]",
            "problems.exp1.y_bounds",
            "y_bounds = { grid = [[-50, 50], [-60, 60]] }",
        ),
    ],
)
def test_a_refused_array_without_a_default_to_compare_is_told_the_grid_spelling(
    tmp_path, lines, field, spelling
):
    # The path problem's signature gives no defaults: its own check refuses the array.
    with pytest.raises(ValidationError) as info:
        load_study(write(tmp_path, PATHS.format(lines=lines)), workspace=ROOT)
    reasons = info.value.reasons
    assert any(
        r.endswith(
            f"{field}: an array is one value of {field.rsplit('.', 1)[1]}; if it "
            f"is meant as a grid, one entry per value, write {spelling}"
        )
        for r in reasons
    ), reasons
    assert any("problems.exp1: paper-exp1.toml: grid." in r for r in reasons), reasons


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("{ grid = [] }", "algorithms.search.pop_size: is an empty grid: give at least one value"),
        (
            '{ grid = "x" }',
            "algorithms.search.pop_size: a grid must be an array of values such as "
            "{ grid = [1, 2] }, got string 'x'",
        ),
        ("{ grid = 4 }", "algorithms.search.pop_size: a grid must be an array of values"),
        (
            "{ gird = [4, 8] }",
            "algorithms.search.pop_size: unknown key of a grid table 'gird'; did you mean 'grid'?",
        ),
        ("{ Grid = [4, 8] }", "did you mean 'grid'?"),
        (
            "{ grid = [4, 8], step = 2 }",
            "algorithms.search.pop_size: unknown key of a grid table 'step'",
        ),
    ],
)
def test_a_malformed_grid_table_is_refused_by_its_field(tmp_path, registry, value, message):
    text = GRID.replace("pop_size = { grid = [4, 8, 16] }", f"pop_size = {value}")
    with pytest.raises(ValidationError) as info:
        load_study(write(tmp_path, text), registry)
    assert any(message in r for r in info.value.reasons), info.value.reasons


def test_grids_of_a_scenario_file_and_a_one_value_grid(tmp_path):
    (tmp_path / "maps").mkdir()
    scenario = (ROOT / "problems" / "path_planning" / "scenarios" / "paper-exp1.toml").read_text()
    (tmp_path / "maps" / "world.toml").write_text(scenario)
    text = PATHS.format(lines="").replace(
        'name = "paper-exp1"',
        'file = "maps/world.toml"\nlines = { grid = [4, 9] }\nbeta = { grid = [3.0] }',
    )
    spec = load_study(write(tmp_path, text), workspace=ROOT)
    assert [p.label for p in spec.problems] == ["exp1[lines=4,beta=3.0]", "exp1[lines=9,beta=3.0]"]
    assert [(p.grid, p.file) for p in spec.problems] == [
        ({"lines": 4, "beta": 3.0}, "maps/world.toml"),
        ({"lines": 9, "beta": 3.0}, "maps/world.toml"),
    ]


def test_which_values_are_grids():
    """Only a grid table varies; an array whose default is an array, or that has no default
    to compare with, is one value; a table without a key like ``grid`` is one value."""
    from pathbench.study.spec._base import Reasons
    from pathbench.study.spec.grids import grid_axes

    reasons = Reasons("s.toml")
    params = {"ref": [200, 2], "weights": [1.0, 2.0], "opts": {"id": 1}, "k": {"grid": [1, 2]}}
    axes = grid_axes(params, {"weights": (1.0, 1.0), "k": 3}, "algorithms.a", reasons)
    assert axes == {"k": [1, 2]} and reasons == []
    assert grid_axes({"k": [1, 2]}, {"k": 3}, "algorithms.a", reasons) == {"k": [1, 2]}
    assert reasons == [
        "s.toml: algorithms.a.k: is an array, but k takes one value (its default "
        "is 3); for one entry per value write k = { grid = [1, 2] }"
    ]
    assert grid_axes({"k": []}, {"k": 3}, "algorithms.a", reasons) is None


@given(
    st.lists(
        st.lists(st.integers(-3, 3), min_size=1, max_size=3, unique=True), min_size=0, max_size=3
    )
)
def test_a_grid_expands_to_the_product_of_its_values_in_file_order(lists):
    """Expanding grids gives one combination per element of the Cartesian product, in
    itertools order, each holding the fixed parameters and its values, with distinct labels."""
    import itertools

    from pathbench.study.spec._base import Reasons
    from pathbench.study.spec.grids import expand, grid_axes

    params = {"fixed": 1, **{f"p{i}": {"grid": values} for i, values in enumerate(lists)}}
    reasons = Reasons("s.toml")
    axes = grid_axes(params, {}, "algorithms.a", reasons)
    assert axes is not None
    out = expand("a", params, axes, "algorithms.a", reasons)
    product = list(itertools.product(*lists))
    assert len(out) == len(product) and reasons == []
    assert len({label for label, _, _ in out}) == len(out)
    for (label, grid, combination), values in zip(out, product, strict=True):
        assert list(grid.values()) == list(values)
        assert combination == {**params, **grid} and combination["fixed"] == 1
        assert label == (
            "a" if not lists else "a[" + ",".join(f"p{i}={v}" for i, v in enumerate(values)) + "]"
        )
