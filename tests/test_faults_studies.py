"""Hostile studies and archives: sizes beyond what a machine holds, grids that would build
thousands of problems, archives merged twice or on problems they never ran, and the
smaller messages that pointed the wrong way."""

from __future__ import annotations

import tracemalloc

import pytest
from helpers import copy_workspace, write

from pathbench.errors import ValidationError
from pathbench.params import SIZE_LIMIT
from pathbench.registry import PluginEntry, discover, get_registry
from pathbench.study.spec import MAX_PROBLEM_BUILDS, load_study

SMALL = """
name = "small"
runs = 2
budget = { generations = 2 }
[problems.toy]
[algorithms.search]
[indicators.hv]
ref = [4.0, 4.0]
"""

PAPER = """
name = "sizes"
runs = 1
budget = { generations = 2 }
[problems.paper-exp1]
[algorithms.under-test]
name = "ALGORITHM"
KEY = VALUE
[indicators.hv]
ref = [200.0, 2.0]
"""


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    return copy_workspace(tmp_path_factory, "studies")


@pytest.fixture(scope="module")
def registry(workspace):
    return discover(workspace, entry_points=False)


def refusal(path, registry) -> list[str]:
    with pytest.raises(ValidationError) as info:
        load_study(path, registry)
    return list(info.value.reasons)


# -- 3. sizes that no machine holds are refused at validate ---------------------------------


@pytest.mark.parametrize(
    "algorithm, key, value, needle",
    [
        ("mpso", "swarm_size", 10**9, f"swarm_size must be an integer in [1, {SIZE_LIMIT}]"),
        ("mpso", "swarm_size", 10**7, f"swarm_size must be an integer in [1, {SIZE_LIMIT}], got"),
        ("wmpso", "archive_size", 10**9, f"archive_size must be an integer in [1, {SIZE_LIMIT}]"),
        ("nsga2", "pop_size", 10**8, "pop_size must be an integer in [2, 2000]"),
        ("sms-emoa", "n_offsprings", 10**8, "n_offsprings must be None or an integer in [1, 2000]"),
        ("mopso-cd", "archive_size", 10**6, "archive_size must be an integer in [1, 2000]"),
    ],
)
def test_algorithm_sizes_beyond_their_cap_are_refused_at_validate_without_allocating(
    tmp_path, algorithm, key, value, needle
):
    installed = get_registry()
    if algorithm not in installed.names("algorithm"):
        pytest.skip(f"{algorithm} is not installed")
    text = PAPER.replace("ALGORITHM", algorithm).replace("KEY", key).replace("VALUE", str(value))
    path = write(tmp_path, text)
    installed.load_problem("paper-exp1")  # its first build (kernels, caches) is not counted
    tracemalloc.start()
    try:
        reasons = refusal(path, installed)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert len(reasons) == 1 and f"algorithms.under-test: {algorithm}: {needle}" in reasons[0]
    assert peak < 50 * 2**20


def test_the_largest_sizes_are_accepted():
    installed = get_registry()
    assert installed.load_algorithm("mpso", swarm_size=SIZE_LIMIT).swarm_size == SIZE_LIMIT
    if "nsga2" in installed.names("algorithm"):
        assert installed.load_algorithm("nsga2", pop_size=2000).pop_size == 2000


# -- 4. a grid of many problem values builds each at most once, within a stated limit ------


@pytest.fixture
def builds(monkeypatch):
    """The problems built while a test runs (by their parameters)."""
    built: list[dict] = []
    original = PluginEntry.build

    def counted(self, **params):
        if self.kind == "problem":
            built.append(params)
        return original(self, **params)

    monkeypatch.setattr(PluginEntry, "build", counted)
    return built


def test_a_grid_of_more_problem_values_than_the_limit_is_refused_before_any_build(
    tmp_path, registry, builds
):
    values = ", ".join(f"{0.001 * i:.3f}" for i in range(MAX_PROBLEM_BUILDS + 1))
    text = SMALL.replace("[problems.toy]", f"[problems.toy]\nshift = {{ grid = [{values}] }}")
    reasons = refusal(write(tmp_path, text), registry)
    assert len(reasons) == 1, reasons
    n = MAX_PROBLEM_BUILDS + 1
    assert f"problems.toy: its grids make {n:,} combinations" in reasons[0]
    assert (
        f"{n:,} builds, beyond pathbench's limit of {MAX_PROBLEM_BUILDS:,} problems" in reasons[0]
    )
    assert builds == []


def test_a_large_product_of_problem_grids_builds_each_distinct_value_once(
    tmp_path, registry, builds
):
    shifts = [round(0.01 * i, 2) for i in range(16)]
    n_vars = list(range(2, 18))  # 16 x 16 = 256 combinations, beyond the limit of builds
    assert len(shifts) * len(n_vars) > MAX_PROBLEM_BUILDS
    text = SMALL.replace(
        "[problems.toy]",
        f"[problems.toy]\nshift = {{ grid = {shifts} }}\nn_var = {{ grid = {n_vars} }}",
    )
    spec = load_study(write(tmp_path, text), registry)
    assert len(spec.problems) == 256
    assert len(builds) == 1 + 15 + 15
    assert {(b["shift"], b["n_var"]) for b in builds} == {
        *((s, 2) for s in shifts),
        *((0.0, n) for n in n_vars),
    }


def test_a_bad_value_of_a_large_grid_is_named_by_the_combination_built_for_it(tmp_path, registry):
    n_vars = [*range(2, 17), 1]  # n_var = 1 is refused by the toy problem
    text = SMALL.replace(
        "[problems.toy]",
        f"[problems.toy]\nshift = {{ grid = {[0.01 * i for i in range(16)]} }}\n"
        f"n_var = {{ grid = {n_vars} }}",
    )
    reasons = refusal(write(tmp_path, text), registry)
    assert len(reasons) == 1 and "problems.toy[shift=0.0,n_var=1]:" in reasons[0], reasons


def test_a_small_grid_still_builds_every_combination(tmp_path, registry, builds):
    text = SMALL.replace(
        "[problems.toy]", "[problems.toy]\nshift = { grid = [0.0, 0.5] }\nn_var = { grid = [2, 3] }"
    )
    load_study(write(tmp_path, text), registry)
    assert len(builds) == 4


# -- 10. smaller messages ---------------------------------------------------------------------


def test_a_value_given_twice_in_a_grid_is_named_as_such_not_as_a_label_collision(
    tmp_path, registry
):
    text = SMALL.replace("[problems.toy]", "[problems.toy]\nshift = { grid = [0.5, 0.0, 0.5] }")
    reasons = refusal(write(tmp_path, text), registry)
    assert len(reasons) == 1, reasons
    assert "problems.toy.shift: the grid holds 0.5 more than once" in reasons[0]
    assert "label" not in reasons[0]


def test_a_scenario_file_given_as_name_is_told_to_use_file(tmp_path):
    scenario = tmp_path / "maps" / "world.toml"
    scenario.parent.mkdir()
    scenario.write_text("start = [0, 0]\n")
    for given in ("maps/world.toml", "world.toml"):
        if given == "world.toml":
            (tmp_path / "world.toml").write_text("start = [0, 0]\n")
        text = PAPER.replace("[problems.paper-exp1]", f'[problems.w]\nname = "{given}"')
        text = text.replace('name = "ALGORITHM"\nKEY = VALUE\n', 'name = "mpso"\n')
        reasons = refusal(write(tmp_path, text), get_registry())
        assert reasons == [
            f"{tmp_path / 'study.toml'}: problems.w.name: {given!r} is not a registered problem; "
            f'a scenario file is given with file = "{given}"'
        ]


# -- 6. a reference point that no feasible point can dominate --------------------------------


@pytest.mark.parametrize(
    "ref, own", [("[-1, -1]", False), ("[200.0, 0.0]", False), ("[99.0, 2.0]", True)]
)
def test_a_reference_point_no_path_can_dominate_is_refused(tmp_path, ref, own):
    text = PAPER.replace('name = "ALGORITHM"\nKEY = VALUE\n', 'name = "mpso"\n')
    if own:
        text = text.replace("[problems.paper-exp1]", f"[problems.paper-exp1]\nhv_ref = {ref}")
    else:
        text = text.replace("ref = [200.0, 2.0]", f"ref = {ref}")
    reasons = refusal(write(tmp_path, text), get_registry())
    field = "problems.paper-exp1.hv_ref" if own else "indicators.hv.ref"
    assert len(reasons) == 1 and f"{field}: " in reasons[0], reasons
    assert "is dominated by no feasible point of problem 'paper-exp1'" in reasons[0]
    assert "none is below [100, 0] in both objectives" in reasons[0]
    assert (
        "every hypervolume would be 0: give a point above it in both, such as [200, 1]"
        in (reasons[0])
    )


def test_a_reference_point_beyond_the_straight_line_is_accepted(tmp_path):
    text = PAPER.replace('name = "ALGORITHM"\nKEY = VALUE\n', 'name = "mpso"\n')
    text = text.replace("ref = [200.0, 2.0]", "ref = [100.5, 0.1]")
    assert load_study(write(tmp_path, text), get_registry()).indicators["hv"]["ref"] == [
        100.5,
        0.1,
    ]


# -- 9. archives merged: only the cells they have, never twice, differences named ------------

TWO_PROBLEMS = """
name = "NAME"
runs = 2
budget = { generations = GENERATIONS }
[problems.toy]
[problems.toy-shift]
name = "toy"
shift = 0.2
[algorithms.search]
[indicators.hv]
ref = [4.0, 4.0]
"""


def _run(folder, text, workspace):
    from pathbench.study import load_results, run_study

    run_study(
        write(folder.parent, text, f"{folder.name}.toml"),
        out=folder,
        workers=1,
        workspace=workspace,
        quiet=True,
    )
    return load_results(folder, workspace=workspace)


@pytest.fixture(scope="module")
def stores(workspace, tmp_path_factory):
    """A study on two problems, and an archive that ran one of them with another budget."""
    base = tmp_path_factory.mktemp("archives")
    new = _run(
        base / "new", TWO_PROBLEMS.replace("NAME", "new").replace("GENERATIONS", "2"), workspace
    )
    old_text = TWO_PROBLEMS.replace("NAME", "old").replace("GENERATIONS", "3")
    old_text = old_text.replace('[problems.toy-shift]\nname = "toy"\nshift = 0.2\n', "")
    old = _run(base / "old", old_text, workspace)
    return new, old


def test_a_store_merged_with_itself_is_refused(stores, workspace):
    from pathbench.errors import PathbenchError
    from pathbench.report.merge import merge_results
    from pathbench.study import load_results

    new, old = stores
    with pytest.raises(PathbenchError, match="it is the store being reported .* count twice"):
        merge_results(new, [load_results(new.directory, workspace=workspace)])
    with pytest.raises(PathbenchError, match="it is the store given before it"):
        merge_results(new, [old, load_results(old.directory, workspace=workspace)])


def test_an_archive_contributes_only_its_cells_and_its_other_budget_is_named(stores, tmp_path):
    from pathbench.report.build import build_report
    from pathbench.report.cells import cell_counts, incomplete_lines
    from pathbench.report.data import ScenarioData
    from pathbench.report.merge import merge_results

    new, old = stores
    merged = merge_results(new, [old])
    counts = cell_counts(merged)
    assert set(zip(counts["problem"], counts["algorithm"], strict=True)) == {
        ("toy", "search"),
        ("toy-shift", "search"),
        ("toy", "search@old"),
    }
    assert incomplete_lines(counts) == []
    assert ScenarioData(merged, "toy-shift").algorithms == ["search"]
    assert ScenarioData(merged, "toy").algorithms == ["search", "search@old"]
    report = build_report(merged, tmp_path / "r", figures=False)
    text = report.path.read_text()
    assert "not run" not in text and "Incomplete store" not in text
    assert "**Budgets differ**: " in text and "ran with 3 generations, this study with 2" in text
    assert (
        "**search@old is not search**: old ran search with its defaults for 3 generations, "
        "this study search with its defaults for 2 generations." in text
    )
    assert "it holds no run on toy-shift" in text


# -- 10. the report of an empty store ---------------------------------------------------------


def test_the_report_of_an_empty_store_does_not_say_every_run_finished(workspace, tmp_path):
    from pathbench.report.build import build_report
    from pathbench.study import load_results
    from pathbench.study.store import STORE_NAME, Store

    spec = load_study(write(tmp_path, SMALL), discover(workspace, entry_points=False))
    folder = tmp_path / "empty"
    folder.mkdir()
    with Store(folder / STORE_NAME) as store:
        store.set_meta(
            spec=spec.normalised(), config_hash=spec.config_hash(), workspace=str(workspace)
        )
    results = load_results(folder, workspace=workspace)
    text = build_report(results, tmp_path / "r", figures=False).path.read_text()
    assert "Every run finished with status ok" not in text
    assert "The store holds no run" in text
