"""Study files: parsing, validation errors naming file and field, seeds, hashes."""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers import TOY_STUDY as GOOD
from helpers import copy_workspace, write

from pathbench import Budget, ValidationError
from pathbench.registry import discover
from pathbench.study.seeds import job_seed
from pathbench.study.spec import is_study_file, load_study, spec_diff


@pytest.fixture(scope="module")
def registry(tmp_path_factory):
    return discover(copy_workspace(tmp_path_factory, "ws"), entry_points=False)


def test_good_study_parses_with_labels_budgets_and_overrides(tmp_path, registry):
    spec = load_study(write(tmp_path, GOOD), registry)
    assert [p.label for p in spec.problems] == ["toy", "toy-shift"]
    assert spec.problems[1].name == "toy" and spec.problems[1].overrides == {"shift": 0.2}
    search, big = spec.algorithms
    assert (search.label, search.name, search.budget) == ("search", "search", Budget(generations=4))
    assert (big.name, big.params, big.budget) == (
        "search",
        {"pop_size": 16},
        Budget(evaluations=64),
    )
    assert spec.hv_ref == (4.0, 4.0) and spec.runs == 3 and spec.seed == 7


def test_arrays_of_names_and_study_table(tmp_path, registry):
    text = """
problems = ["toy"]
algorithms = ["search"]
indicators = { hv = { ref = [1, 1] } }
[study]
name = "arr"
runs = 1
"""
    path = write(tmp_path, text)
    assert is_study_file(path)
    spec = load_study(path, registry)
    assert spec.algorithms[0].budget is None  # the algorithm's own default
    assert spec.seed == 0


def test_is_study_file_false_for_a_scenario_and_for_garbage(tmp_path):
    assert not is_study_file(write(tmp_path, 'name = "x"\nstart = [0, 0]\n', "s.toml"))
    assert not is_study_file(write(tmp_path, "not [ toml", "g.toml"))
    assert not is_study_file(tmp_path / "missing.toml")


def test_normalised_round_trip_and_hash_ignores_runs(tmp_path, registry):
    from pathbench.study.spec import StudySpec

    spec = load_study(write(tmp_path, GOOD), registry)
    again = StudySpec.from_normalised(spec.normalised())
    assert again.normalised() == spec.normalised()
    more_runs = load_study(
        write(tmp_path, GOOD.replace("runs = 3", "runs = 9"), "b.toml"), registry
    )
    assert more_runs.config_hash() == spec.config_hash()
    changed = load_study(
        write(tmp_path, GOOD.replace("pop_size = 16", "pop_size = 8"), "c.toml"), registry
    )
    assert changed.config_hash() != spec.config_hash()
    assert spec_diff(spec.normalised(), changed.normalised()) == [
        "algorithms.big.params.pop_size: 16 -> 8"
    ]


BAD = [
    ("runs = 3", "runs = 0", "runs: must be at least 1"),
    ("runs = 3", 'runs = "3"', "runs: must be an integer"),
    ("seed = 7", "seed = -1", "seed: must be non-negative"),
    ('name = "toy"', "", "name: is missing"),
    ("[problems.toy]", "[problems.toy]\nshfit = 1.0", "problems.toy.shfit: unknown parameter"),
    ("[problems.toy]", "[problems.toyy]", "did you mean 'toy'"),
    ("[algorithms.search]", "[algorithms.serch]", "algorithms.serch.name: unknown algorithm"),
    ("pop_size = 16", "pop_sise = 16", "did you mean 'pop_size'"),
    ("pop_size = 16", "pop_size = -2", "algorithms.big: search: pop_size must be a positive"),
    ("budget = { generations = 4 }", "budget = { generations = 0 }", "budget.generations: must be"),
    ("budget = { generations = 4 }", "budget = { gens = 4 }", "unknown budget key 'gens'"),
    (
        "budget = { generations = 4 }",
        "budget = { generations = 4, evaluations = 9 }",
        "budget: needs exactly one of",
    ),
    ("budget = { evaluations = 64 }", "budget = 64", "algorithms.big.budget: must be a table"),
    ("ref = [4.0, 4.0]", "ref = [4.0]", "indicators.hv.ref: must be an array of 2"),
    ("ref = [4.0, 4.0]", "", "indicators.hv.ref: is missing"),
    ("[indicators.hv]", "[indicators.igd]\n[indicators.hv]", "unknown indicator 'igd'"),
    ("seed = 7", "seed = 7\nrun = 3", "unknown key 'run'; did you mean 'runs'"),
    ("seed = 7", "seed = 7\ntimeout = -5", "timeout: must be a positive number"),
]


@pytest.mark.parametrize(("old", "new", "message"), BAD, ids=[b[2] for b in BAD])
def test_malformed_study_gets_its_error(tmp_path, registry, old, new, message):
    path = write(tmp_path, GOOD.replace(old, new, 1))
    with pytest.raises(ValidationError) as info:
        load_study(path, registry)
    assert any(message in reason for reason in info.value.reasons), info.value.reasons
    assert all(reason.startswith(str(path)) for reason in info.value.reasons)


def test_every_reason_is_collected(tmp_path, registry):
    text = GOOD.replace("runs = 3", "runs = 0").replace("[algorithms.search]", "[algorithms.srch]")
    text = text.replace("ref = [4.0, 4.0]", "ref = 5")
    with pytest.raises(ValidationError) as info:
        load_study(write(tmp_path, text), registry)
    joined = "\n".join(info.value.reasons)
    assert "runs:" in joined and "algorithms.srch" in joined and "indicators.hv.ref" in joined


def test_missing_file_and_bad_toml(tmp_path, registry):
    with pytest.raises(ValidationError, match="no such file"):
        load_study(tmp_path / "nope.toml", registry)
    with pytest.raises(ValidationError, match="not valid TOML"):
        load_study(write(tmp_path, "name = "), registry)


def test_seeds_depend_on_labels_and_run_only():
    """A run's seed is fixed by base seed, problem label, algorithm label and run index."""
    a = job_seed(2011, "paper-exp1", "mpso", 3)
    assert a == job_seed(2011, "paper-exp1", "mpso", 3)
    others = {
        job_seed(2011, "paper-exp1", "mpso", 4),
        job_seed(2011, "paper-exp2", "mpso", 3),
        job_seed(2011, "paper-exp1", "wmpso", 3),
        job_seed(2012, "paper-exp1", "mpso", 3),
    }
    assert a not in others and len(others) == 4
    assert 0 <= a < 2**63


def test_shipped_study_files_are_valid_studies():
    root = Path(__file__).parents[1]
    paper = load_study(root / "studies" / "paper.toml", workspace=root)
    assert [a.label for a in paper.algorithms] == ["mpso", "wmpso", "nsga2"]
    assert [p.label for p in paper.problems] == ["paper-exp1", "paper-exp2"]
    assert paper.runs == 30 and paper.hv_ref == (200.0, 2.0)
    budgets = {a.label: a.budget for a in paper.algorithms}
    assert budgets == {
        "mpso": Budget(generations=300),
        "wmpso": Budget(generations=300),
        "nsga2": Budget(evaluations=15_000),
    }
    smoke = load_study(root / "studies" / "smoke.toml", workspace=root)
    assert smoke.runs == 2 and smoke.algorithms[0].budget == Budget(generations=10)
    assert is_study_file(root / "studies" / "paper.toml")


def test_smoke_study_runs_on_the_real_plugins(tmp_path):
    from pathbench.study import load_results, run_study

    root = Path(__file__).parents[1]
    run = run_study(
        root / "studies" / "smoke.toml", out=tmp_path, runs=1, workers=1, workspace=root, quiet=True
    )
    assert run.complete and run.counts == {"ok": 6}, run.problems
    results = load_results(tmp_path)
    assert (results.runs["hv"] >= 0).all() and (results.runs["hv"] > 0).any()
    mpso = results.runs[results.runs["algorithm"] == "mpso"]
    assert set(mpso["n_generations"]) == {10}
    label = results.runs["problem"].iloc[0]
    assert results.problem(label).n_var == results.front(label, "mpso", 0)[0].shape[1]


def test_shipped_ablation_and_sensitivity_studies_are_valid():
    root = Path(__file__).parents[1]
    ablation = load_study(root / "studies" / "ablation.toml", workspace=root)
    assert [a.label for a in ablation.algorithms] == [
        "mpso",
        "wmpso",
        "mpso-no-infeasible-archive",
        "mpso-tournament",
        "mpso-one-shot",
        "mpso-bounds-zero",
        "mpso-bounds-absorb",
        "nsga2",
    ]
    assert ablation.runs == 30 and ablation.hv_ref == (200.0, 2.0)
    assert ablation.reference_front == {"provider": "lattice", "levels": 201}
    params = {a.label: a.params for a in ablation.algorithms}
    assert params["mpso-bounds-zero"] == {"bounds": "zero"}
    assert params["mpso-no-infeasible-archive"] == {"infeasible_archive": False}
    assert {a.label: a.budget for a in ablation.algorithms}["nsga2"] == Budget(evaluations=15_000)
    assert all(a.budget == Budget(generations=300) for a in ablation.algorithms[:-1])

    sensitivity = load_study(root / "studies" / "sensitivity.toml", workspace=root)
    assert sensitivity.reference_front == {"provider": "lattice", "levels": 201}
    vmax = {a.grid.get("vmax") for a in sensitivity.algorithms if a.group != "nsga2"}
    assert vmax == {0.02, 0.05, 0.1, 0.2}
    assert {a.group for a in sensitivity.algorithms} == {"mpso", "wmpso", "nsga2"}
    lines = {(p.name, p.grid["lines"]) for p in sensitivity.problems if "lines" in p.grid}
    assert lines == {
        ("paper-exp1", 4),
        ("paper-exp1", 9),
        ("paper-exp1", 19),
        ("paper-exp2", 9),
        ("paper-exp2", 19),
    }
    rows = {(p.name, p.grid["rows"]) for p in sensitivity.problems if "rows" in p.grid}
    assert rows == {
        ("paper-exp1", 20),
        ("paper-exp1", 100),
        ("paper-exp1", 200),
        ("paper-exp2", 100),
        ("paper-exp2", 200),
    }


@pytest.mark.parametrize("overrides", [{"lines": 4}, {"rows": 20}])
def test_cells_dropped_from_the_sensitivity_study_have_no_feasible_path(overrides):
    """The lattice has a level in every grid row, so its empty front means no feasible path."""
    import pathbench

    problem = pathbench.load_problem("paper-exp2", **overrides)
    assert len(pathbench.load_algorithm("lattice").run(problem, seed=0).F) == 0


def test_baseline_names_an_algorithm_label_and_leaves_the_hash_alone(tmp_path, registry):
    """A study's baseline must be one of its labels; it is not part of the configuration."""
    spec = load_study(write(tmp_path, GOOD), registry)
    assert spec.baseline is None
    chosen = load_study(write(tmp_path, 'baseline = "big"\n' + GOOD, "b.toml"), registry)
    assert chosen.baseline == "big"
    assert chosen.config_hash() == spec.config_hash()
    assert _baseline_after_round_trip(chosen) == "big"
    with pytest.raises(ValidationError) as info:
        load_study(write(tmp_path, 'baseline = "bgi"\n' + GOOD, "c.toml"), registry)
    assert "baseline: unknown algorithm label 'bgi'; did you mean 'big'?" in str(info.value)
    with pytest.raises(ValidationError, match="baseline: must be an algorithm label"):
        load_study(write(tmp_path, "baseline = 3\n" + GOOD, "d.toml"), registry)


def _baseline_after_round_trip(spec):
    from pathbench.study.spec import StudySpec

    return StudySpec.from_normalised(spec.normalised()).baseline


def test_a_problem_table_may_carry_its_own_reference_point(tmp_path, registry):
    """``hv_ref`` in a problem table is that problem's point, in its jobs and its hash."""
    from pathbench.study.jobs import make_jobs

    text = GOOD.replace("[problems.toy-shift]\n", "[problems.toy-shift]\nhv_ref = [8.0, 2.5]\n")
    spec = load_study(write(tmp_path, text), registry)
    assert spec.hv_ref_of("toy") == (4.0, 4.0)
    assert spec.hv_ref_of("toy-shift") == (8.0, 2.5)
    refs = {job.problem: job.hv_ref for job in make_jobs(spec, runs=1)}
    assert refs == {"toy": (4.0, 4.0), "toy-shift": (8.0, 2.5)}
    plain = load_study(write(tmp_path, GOOD, "plain.toml"), registry)
    assert spec.config_hash() != plain.config_hash()
    # With a point in every problem table, [indicators.hv] may be left out.
    own = text.replace("[problems.toy]\n", "[problems.toy]\nhv_ref = [4.0, 4.0]\n")
    own = own.replace("[indicators.hv]\nref = [4.0, 4.0]\n", "")
    assert load_study(write(tmp_path, own, "own.toml"), registry).hv_ref_of("toy") == (4.0, 4.0)


@pytest.mark.parametrize("value", ["[1.0]", '[1.0, "x"]', '"far"', "[1e308, 1e308]"])
def test_a_bad_own_reference_point_is_refused_by_field(tmp_path, registry, value):
    text = GOOD.replace("[problems.toy-shift]\n", f"[problems.toy-shift]\nhv_ref = {value}\n")
    with pytest.raises(ValidationError, match=r"problems\.toy-shift\.hv_ref"):
        load_study(write(tmp_path, text), registry)
