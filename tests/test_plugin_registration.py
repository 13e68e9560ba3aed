"""A family other than path planning crosses the boundary through the registry alone: its
suite is listed and run, its files are read by suffix, and its provider, default budget,
figure kind and executor are found by name."""

from pathlib import Path

import pytest
from helpers import write

from pathbench import Budget, load_algorithm
from pathbench.cli import main
from pathbench.errors import UnknownNameError, ValidationError
from pathbench.registry import DuplicatePluginError, Registry, discover, get_registry
from pathbench.report.build import _figure_kinds
from pathbench.study import load_results, load_study, run_study
from pathbench.study.executors import executor_factory
from pathbench.study.providers import ReferenceProvider

FAMILY = Path(__file__).parent / "plugins_for_tests" / "family_workspace"

STUDY = """
name = "toy-suite"
runs = 1
seed = 5
budget = {{ evaluations = 200 }}
{reference}
[problems]
suite = "toy-v1"
[problems.plain]
file = "{bnh}"
[algorithms.nsga2]
pop_size = 20
[indicators.hv]
ref = [140.0, 50.0]
"""


@pytest.fixture(scope="module")
def registry():
    return get_registry(FAMILY)


def test_the_suite_of_another_family_is_listed(capsys, registry):
    assert main(["--workspace", str(FAMILY), "list", "--suite", "toy-v1"]) == 0
    out = capsys.readouterr().out
    assert "toy-v1/bnh-1" in out and "ref (280, 100)" in out and "2 instances" in out


def test_the_suite_of_another_family_runs_against_its_stored_fronts(tmp_path, registry):
    bnh = FAMILY / "problems" / "toy_family" / "suite" / "bnh-1.bnh"
    study = write(tmp_path, STUDY.format(reference='reference_front = "corners"', bnh=bnh))
    spec = load_study(study, registry)
    assert [p.label for p in spec.problems] == ["bnh-1", "bnh-2", "plain"]
    assert spec.reference_of("bnh-2")["member"] == "bnh-2"
    assert spec.reference_of("plain") == {"provider": "corners"}
    done = run_study(study, out=tmp_path / "r", workers=1, workspace=FAMILY, quiet=True)
    assert done.complete
    runs = load_results(tmp_path / "r").runs.set_index("problem")
    assert set(runs.index) == {"bnh-1", "bnh-2", "plain"}
    # Judged against the two ends of the front (stored, or from the provider): a run's
    # front dominates more than they do, so the ratio is finite and above 1.
    assert (runs["hv_ratio"] > 1.0).all() and runs["hv_ratio"].lt(float("inf")).all()


def test_files_are_read_by_the_reader_of_their_suffix(tmp_path, registry):
    assert ".bnh" in registry.scenario_suffixes() and ".toml" in registry.scenario_suffixes()
    problem = registry.load_problem(str(FAMILY / "problems/toy_family/suite/bnh-2.bnh"))
    assert problem.scale == 2.0
    with pytest.raises(ValidationError, match="no such file, and no problem of that name"):
        registry.load_problem("missing.bnh")
    other = tmp_path / "x.other"
    other.write_text("scale = 1\n")
    with pytest.raises(ValidationError, match="no problem plugin reads this kind"):
        registry.load_problem(str(other))


def test_a_registered_default_budget_applies_to_its_problems(capsys, registry):
    problem = registry.load_problem("toy-bnh")
    assert load_algorithm("nsga2").default_budget(problem) == Budget(evaluations=400)
    assert main(["--workspace", str(FAMILY), "list"]) == 0
    assert [line.split() for line in capsys.readouterr().out.splitlines() if "toy-bnh" in line][0][
        :3
    ] == ["toy-bnh", "400", "evals"]


def test_figure_kinds_and_executors_are_found_by_name(registry):
    assert "bnh-constraints" in _figure_kinds(["bnh-constraints", "fronts"])
    with pytest.raises(UnknownNameError, match="bnh-constraint"):
        _figure_kinds(["bnh-constraint"])
    assert registry.executors()["local-again"] is executor_factory("local-again", str(FAMILY))
    with pytest.raises(UnknownNameError, match="local-again"):
        executor_factory("local-agian", str(FAMILY))


def test_an_executor_named_like_pathbenchs_own_is_refused(monkeypatch):
    import pathbench.registry

    registry = Registry()
    with registry._loading("workspace shadow.py"):
        registry.add_executor("local", print)
    monkeypatch.setattr(pathbench.registry, "get_registry", lambda workspace=None: registry)
    with pytest.raises(DuplicatePluginError, match="'local': one of pathbench, one from work"):
        executor_factory("local")


def test_a_name_offered_twice_is_refused_with_both_sources():
    registry = Registry()
    provider = ReferenceProvider("corners", {}, None)
    registry.add_reference_provider(provider)
    with pytest.raises(DuplicatePluginError, match="two reference-front providers"):
        registry.add_reference_provider(provider)
    with pytest.raises(DuplicatePluginError, match="one of pathbench"):
        registry.add_reference_provider(ReferenceProvider("union", {}, None))
    registry.add_figure_kind("extra", "an extra figure")
    with pytest.raises(DuplicatePluginError, match="two figure kinds"):
        registry.add_figure_kind("extra", "again")
    assert discover(FAMILY).reference_providers()["corners"].name == "corners"
