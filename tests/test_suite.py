"""The frozen suite pathbench-v1: its data files, its fronts, and studies over it.

``PATHBENCH_SUITE_ALL=1 python -m pytest tests/test_suite.py`` recomputes the
reference front of every instance and encoding (a few minutes); by default a
fast subset is recomputed.
"""

from __future__ import annotations

import math
import os
import shutil
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from helpers import write

from pathbench import ValidationError
from pathbench.cli import main
from pathbench.dominance import non_dominated
from pathbench.indicators import hypervolume
from pathbench.registry import get_registry
from pathbench.study import load_results, run_study
from pathbench.study.spec import load_study

from pathbench_plugins.problems.path_planning import suite as suite_module  # isort: skip

# Slow: suite fronts recomputed (skipped by `pytest -m "not slow"`).
pytestmark = pytest.mark.slow

ROOT = suite_module.SUITES_DIR.parents[2]
sys.path.insert(0, str(ROOT))  # the release tooling, tools/path_suites, is not installed
from tools.path_suites import v1 as v1_tools  # noqa: E402  # isort: skip
from tools.path_suites import v2 as v2_tools  # noqa: E402  # isort: skip
from tools.path_suites import v3 as v3_tools  # noqa: E402  # isort: skip
from tools.path_suites.common import scenario_toml, v1_front_source  # noqa: E402  # isort: skip

SUITE = suite_module.load_suite("pathbench-v1")
PAIRS = [(i, e) for i in SUITE.instances for e in i.encodings]
#: Recomputed in every test run (about 3 s together); the rest with PATHBENCH_SUITE_ALL=1.
FAST = {("paper-exp1", "lines"), ("traps-2", "lines"), ("traps-2", "waypoints")}
ALL = bool(os.environ.get("PATHBENCH_SUITE_ALL"))
#: Confirmed by re-evaluation in every test run: all but the lines encoding on maps (its fine
#: grids take seconds to build), which PATHBENCH_SUITE_ALL=1 adds.
CONFIRM = [(i, e) for i, e in PAIRS if ALL or not (i.cls == "maps" and e == "lines")]
#: Fronts are recomputed by deterministic solvers: equal up to rounding (relative).
RTOL = 1e-9


def test_the_suite_has_its_classes_ids_notes_and_both_encodings_where_feasible():
    classes = [i.cls for i in SUITE.instances]
    assert set(classes) == set(suite_module.CLASSES)
    assert classes.count("paper") == 2 and classes.count("maps") == 6
    assert 20 <= len(SUITE.instances) <= 30
    ids = [i.id for i in SUITE.instances]
    assert len(set(ids)) == len(ids) and all(i.startswith("pathbench-v1/") for i in ids)
    for instance in SUITE.instances:
        assert instance.note and instance.scenario.is_file()
        assert instance.encodings, f"{instance.id} has no encoding with a feasible path"
        for encoding in suite_module.ENCODINGS:
            assert (encoding in instance.encodings) != (encoding in instance.excluded)
    # every non-map instance has a feasible path in both encodings
    assert all(len(i.encodings) == 2 for i in SUITE.instances if i.cls != "maps")


def test_the_instance_files_are_what_the_generator_makes():
    """The stored scenarios are exactly the generator's output (the suite is frozen)."""
    for (cls, note, data), instance in zip(v1_tools.generate_v1(), SUITE.instances, strict=True):
        stored = tomllib.loads(instance.scenario.read_text(encoding="utf-8"))
        assert (cls, note, data["name"]) == (instance.cls, instance.note, instance.name)
        assert tomllib.loads(scenario_toml(data, "")) == stored


def test_hv_reference_rule_gives_the_papers_point_and_scales_on_maps():
    for instance in SUITE.instances:
        shortest = [instance.reference(e)["F"][0, 0] for e in instance.encodings]
        expected = v1_tools.hv_reference(instance.straight, min(shortest))
        assert instance.hv_ref == pytest.approx(expected, abs=1e-6)
        assert instance.hv_ref[0] >= 2 * instance.straight - 1e-5  # both rounded to 1e-6
        assert instance.hv_ref[0] > min(shortest)
    for name in ("paper-exp1", "paper-exp2"):
        (paper,) = [i for i in SUITE.instances if i.name == name]
        assert paper.hv_ref == (200.0, 2.0)
    assert v1_tools.hv_reference(10.0, 30.0) == (50.0, 2.0)
    assert v1_tools.hv_reference(10.0, 15.0) == (20.0, 2.0)  # where both branches meet


@pytest.mark.parametrize("instance,encoding", CONFIRM, ids=[f"{i.name}.{e}" for i, e in CONFIRM])
def test_stored_fronts_are_confirmed_by_the_problem(instance, encoding):
    """Every stored point re-evaluates to its objectives, is feasible and non-dominated."""
    ref = instance.reference(encoding)
    problem = instance.load_problem(encoding)
    ev = problem.evaluate(ref["X"])
    np.testing.assert_allclose(ev.F, ref["F"], rtol=1e-9, atol=1e-12)
    assert ev.feasible.all() and non_dominated(ref["F"]).all()
    assert ref["provider"] == suite_module.REFERENCE_PROVIDERS[encoding]["algorithm"]
    assert ref["params"] == suite_module.REFERENCE_PROVIDERS[encoding]["params"]
    assert ref["hv"] == pytest.approx(hypervolume(ref["F"], instance.hv_ref), rel=1e-12)
    assert {"python", "numpy", "pathbench"} <= set(ref["versions"])


#: v1's waypoints fronts on maps came from danger-sweep's earlier raster planner, since
#: replaced (pathbench-v2's are recomputed below); like every v1 front they are re-evaluated
#: above, and their files are pinned by test_v1_is_byte_identical.
EARLIER_PLANNER = {(i.name, "waypoints") for i in SUITE.instances if i.cls == "maps"}
REGENERATE = [
    (i, e) for i, e in PAIRS if (ALL and (i.name, e) not in EARLIER_PLANNER) or (i.name, e) in FAST
]


@pytest.mark.parametrize(
    "instance,encoding", REGENERATE, ids=[f"{i.name}.{e}" for i, e in REGENERATE]
)
def test_recomputed_fronts_equal_the_stored_ones(instance, encoding):
    stored = instance.reference(encoding)
    again = v1_tools.compute_front(instance.load_problem(encoding), encoding)
    np.testing.assert_allclose(np.asarray(again["F"]).reshape(-1, 2), stored["F"], rtol=RTOL)


def test_left_out_encodings_are_proved_or_invalid():
    """An encoding is left out only with a stated reason; a lines encoding left out by the
    lattice is proved infeasible (the lattice is complete for feasibility)."""
    for instance in SUITE.instances:
        for encoding, reason in instance.excluded.items():
            assert encoding == "lines" and instance.cls == "maps"
            assert "complete lattice" in reason or "not a problem of the lines encoding" in reason


STUDY = """
name = "suite-small"
runs = 1
seed = 3
budget = {{ generations = 4 }}
[problems]
suite = "pathbench-v1"
{select}
[algorithms.mpso]
swarm_size = 10
"""


def test_a_study_names_the_suite_in_one_line(tmp_path):
    spec = load_study(write(tmp_path, STUDY.format(select="")), get_registry(ROOT))
    assert [p.label for p in spec.problems] == [f"{i.name}.{e}" for i, e in PAIRS]
    assert "hv" not in spec.indicators
    for entry, (instance, _) in zip(spec.problems, PAIRS, strict=True):
        assert spec.hv_ref_of(entry.label) == instance.hv_ref
        assert spec.reference_of(entry.label)["provider"] == "suite"
    chosen = load_study(
        write(
            tmp_path, STUDY.format(select='classes = ["traps", "maps"]\nencodings = ["waypoints"]')
        ),
        get_registry(ROOT),
    )
    assert [p.label for p in chosen.problems] == [
        f"{i.name}.waypoints" for i in SUITE.instances if i.cls in ("traps", "maps")
    ]


def test_a_bad_suite_selection_names_the_field_and_the_closest_name(tmp_path):
    with pytest.raises(ValidationError) as err:
        load_study(write(tmp_path, STUDY.format(select='classes = ["trap"]')), get_registry(ROOT))
    assert "problems" in str(err.value) and "'traps'" in str(err.value)
    text = STUDY.format(select="").replace('"pathbench-v1"', '"pathbench-1"')
    with pytest.raises(ValidationError) as err:
        load_study(write(tmp_path, text), get_registry(ROOT))
    assert "problems.suite" in str(err.value) and "'pathbench-v1'" in str(err.value)


def test_a_suite_study_uses_the_stored_fronts_and_each_instances_reference_point(
    tmp_path, monkeypatch
):
    from pathbench.study import providers

    def refuse(*args, **kwargs):
        raise AssertionError("a suite's reference front is never recomputed")

    monkeypatch.setattr(providers, "algorithm_front", refuse)
    study = write(
        tmp_path, STUDY.format(select='classes = ["paper", "maps"]\nencodings = ["waypoints"]')
    )
    done = run_study(study, out=tmp_path / "r", workers=1, workspace=ROOT, quiet=True)
    assert done.complete
    results = load_results(tmp_path / "r")
    spec = results.study
    for row in results.runs.itertuples():
        instance = next(i for i in SUITE.instances if row.problem == f"{i.name}.waypoints")
        stored = instance.reference("waypoints")
        Z = results.reference_front(row.problem)
        np.testing.assert_array_equal(Z, stored["F"])
        _, F = results.front(row.problem, row.algorithm, row.run)
        assert spec.hv_ref_of(row.problem) == instance.hv_ref
        assert row.hv == pytest.approx(hypervolume(F, instance.hv_ref), rel=1e-12, abs=0)
        expected = hypervolume(F, instance.hv_ref) / stored["hv"]
        assert row.hv_ratio == pytest.approx(expected, rel=1e-12, abs=1e-15)
    maps = results.runs[results.runs["problem"].str.startswith("maps-")]
    assert len(maps) == 6 and math.isfinite(float(maps["hv_ratio"].max()))


def test_list_suite_prints_every_instance(capsys):
    assert main(["--workspace", str(ROOT), "list", "--suite", "pathbench-v1"]) == 0
    out = capsys.readouterr().out
    for instance in SUITE.instances:
        assert instance.id in out
    assert "ref (200, 2)" in out
    assert main(["--workspace", str(ROOT), "list"]) == 0
    assert "pathbench-v1" in capsys.readouterr().out


def test_a_suite_beside_other_problems_needs_the_studys_reference_point_for_them(tmp_path):
    mixed = STUDY.format(select='classes = ["paper"]\n[problems.exp1]\nname = "paper-exp1"')
    with pytest.raises(ValidationError) as err:
        load_study(write(tmp_path, mixed), get_registry(ROOT))
    assert "indicators.hv.ref" in str(err.value)
    spec = load_study(
        write(tmp_path, mixed + "[indicators.hv]\nref = [300.0, 3.0]\n"), get_registry(ROOT)
    )
    assert spec.hv_ref_of("exp1") == (300.0, 3.0) and spec.reference_of("exp1") is None
    assert spec.hv_ref_of("paper-exp1.lines") == (200.0, 2.0)
    assert [p.label for p in spec.problems][-1] == "exp1"


def test_a_stored_front_whose_content_changed_is_refused(tmp_path):
    from pathbench.study.references import stored_front

    spec = load_study(
        write(tmp_path, STUDY.format(select='classes = ["paper"]')), get_registry(ROOT)
    )
    config = dict(spec.reference_of("paper-exp1.lines"))
    X, F = stored_front(get_registry(ROOT), config)
    np.testing.assert_array_equal(F, SUITE.instances[0].reference("lines")["F"])
    config["sha256"] = "0" * 64
    with pytest.raises(ValidationError, match="has changed since the study was read"):
        stored_front(get_registry(ROOT), config)


# -- pathbench-v2 ---------------------------------------------------------------------------

V2 = suite_module.load_suite("pathbench-v2")
V2_WAYPOINTS = [i for i in V2.instances if "waypoints" in i.encodings]
#: SHA-256 over pathbench-v1's files (path and content, in sorted order): v1 is frozen.
V1_DIGEST = "638c2b8a3ed47f2531c0c845341ffa14f623ac9f41637fb507daf403aec0eb76"


def _folder_digest(folder):
    import hashlib

    digest = hashlib.sha256()
    for path in sorted(p for p in folder.rglob("*") if p.is_file()):
        digest.update(path.relative_to(folder).as_posix().encode() + b"\0")
        digest.update(path.read_bytes())
    return digest.hexdigest()


def _same_instances(new_suite, old_suite):
    """The (new, old) instance pairs of two versions, after checking what a new version keeps:
    names, ids, classes, notes, reference points, scenario files, encodings, and each
    reference point as the rule gives it from the new version's own fronts."""
    assert new_suite.name in suite_module.available_suites()
    assert [i.name for i in new_suite.instances] == [i.name for i in old_suite.instances]
    pairs = list(zip(new_suite.instances, old_suite.instances, strict=True))
    for new, old in pairs:
        assert new.id == f"{new_suite.name}/{old.name}"
        assert (new.cls, new.note, new.hv_ref, new.straight, new.waypoints) == (
            old.cls,
            old.note,
            old.hv_ref,
            old.straight,
            old.waypoints,
        )
        assert new.scenario.resolve() == old.scenario.resolve()
        assert new.encodings == old.encodings and new.excluded == old.excluded
        shortest = [new.reference(e)["F"][0, 0] for e in new.encodings]
        assert new.hv_ref == pytest.approx(
            v1_tools.hv_reference(new.straight, min(shortest)), abs=1e-6
        )
    return pairs


def test_v1_is_byte_identical():
    """Every file of pathbench-v1 is as released (a new front makes a new version)."""
    assert _folder_digest(suite_module.SUITES_DIR / "pathbench-v1") == V1_DIGEST


def test_v2_has_v1s_instances_scenarios_lines_fronts_and_reference_points():
    """v2 changes only the waypoints fronts: same scenario files, lines fronts and points."""
    for new, old in _same_instances(V2, SUITE):
        if "lines" in old.encodings:
            assert new.fronts["lines"].resolve() == old.fronts["lines"].resolve()
    assert V2.providers["waypoints"]["algorithm"] == "best-known"
    assert V2.providers["lines"] == suite_module.REFERENCE_PROVIDERS["lines"]


@pytest.mark.parametrize("instance", V2_WAYPOINTS, ids=[i.name for i in V2_WAYPOINTS])
def test_v2_waypoints_fronts_are_exact_with_provenance_and_dominate_v1s(instance):
    """Every v2 point re-evaluates to its objectives, is feasible (also exactly) and
    non-dominated, names its source, and the front's hypervolume is at least v1's."""
    ref = instance.reference("waypoints")
    problem = instance.load_problem("waypoints")
    ev = problem.evaluate(ref["X"])
    np.testing.assert_allclose(ev.F, ref["F"], rtol=1e-9, atol=1e-12)
    assert ev.feasible.all() and problem.exact_check(ref["X"]).all()
    assert non_dominated(ref["F"]).all()
    assert ref["hv"] == pytest.approx(hypervolume(ref["F"], instance.hv_ref), rel=1e-12)
    assert len(ref["source"]) == len(ref["F"])
    assert all(0 <= s < len(ref["sources"]) for s in ref["source"])
    names = get_registry(ROOT).names("algorithm")
    for source in ref["sources"]:
        assert source["algorithm"] in names or source["algorithm"] == "pathbench-v1"
        assert source["fit"] in ("run", "encode", "keep-danger", "planner", "v1-front")
    old = next(i for i in SUITE.instances if i.name == instance.name).reference("waypoints")
    assert ref["hv"] >= old["hv"] - 1e-9


#: v2 points recomputed from one of their sources in every test run (cheap settings).
V2_FAST = (("danger-3", (8, 16)), ("paper-exp2", (16, 16)), ("maps-6", (8, 16)))


@pytest.mark.parametrize("name,setting", V2_FAST, ids=[n for n, _ in V2_FAST])
def test_v2_points_are_recomputed_from_their_source(name, setting):
    """The points a cheap danger-sweep setting contributed to a v2 front come out of that
    setting again (fronts of every setting: PATHBENCH_SUITE_ALL=1)."""
    instance = next(i for i in V2.instances if i.name == name)
    ref = instance.reference("waypoints")
    problem = instance.load_problem("waypoints")
    levels, sides = setting
    front = v2_tools.best_known_front(problem, sweeps=(setting,), planners=())
    again = np.asarray(front["F"]).reshape(-1, 2)
    mine = [
        k
        for k, s in enumerate(ref["sources"])
        if s["algorithm"] == "danger-sweep" and s["params"] == {"levels": levels, "sides": sides}
    ]
    stored = ref["F"][np.isin(ref["source"], mine)]
    assert len(stored), f"{name}: no point of danger-sweep {setting} in the v2 front"
    for point in stored:
        assert np.isclose(again, point, rtol=RTOL, atol=0).all(axis=1).any(), point


#: v2 fronts recomputed in full: traps-4 (one point) in every run, all with
#: PATHBENCH_SUITE_ALL=1 (several minutes).
V2_REGENERATE = V2_WAYPOINTS if ALL else [i for i in V2_WAYPOINTS if i.name == "traps-4"]


@pytest.mark.parametrize("instance", V2_REGENERATE, ids=[i.name for i in V2_REGENERATE])
def test_v2_fronts_recomputed_equal_the_stored_ones(instance):
    stored = instance.reference("waypoints")
    old = next(i for i in SUITE.instances if i.name == instance.name)
    again = v2_tools.best_known_front(
        instance.load_problem("waypoints"), planners=(), known=[v1_front_source(old, "waypoints")]
    )
    np.testing.assert_allclose(np.asarray(again["F"]).reshape(-1, 2), stored["F"], rtol=RTOL)
    assert again["source"] == stored["source"]


def test_fit_waypoints_keeps_the_danger_where_encode_raises_it():
    """On danger-3, whose swept paths wind round many discs, every path fitted to K = 8
    waypoints is feasible and no more dangerous than the swept path; the plain encoding
    makes some of them more dangerous."""
    instance = next(i for i in V2.instances if i.name == "danger-3")
    problem = instance.load_problem("waypoints")
    free = get_registry(ROOT).load_algorithm("danger-sweep", levels=8, sides=16).free_front(problem)
    assert max(len(p) - 2 for p in free.paths) > problem.k
    fitted = [
        v2_tools.fit_waypoints(problem, p, d) for p, d in zip(free.paths, free.F[:, 1], strict=True)
    ]
    assert all(x is not None for x in fitted)
    ev = problem.evaluate(np.asarray(fitted))
    assert ev.feasible.all() and problem.exact_check(np.asarray(fitted)).all()
    assert (ev.F[:, 1] <= free.F[:, 1] + 1e-12).all()
    X, ok = problem.encode(free.paths)
    plain = problem.evaluate(X[ok])
    assert (plain.F[:, 1] > free.F[ok, 1] + 1e-6).any()


def test_a_study_names_v2_and_list_prints_it(tmp_path, capsys):
    text = STUDY.format(select='classes = ["danger"]').replace("pathbench-v1", "pathbench-v2")
    spec = load_study(write(tmp_path, text), get_registry(ROOT))
    danger = [i for i in V2.instances if i.cls == "danger"]
    assert [p.label for p in spec.problems] == [
        f"{i.name}.{e}" for i in danger for e in i.encodings
    ]
    reference = spec.reference_of("danger-3.waypoints")
    assert reference["suite"] == "pathbench-v2" and reference["algorithm"] == "best-known"
    assert main(["--workspace", str(ROOT), "list", "--suite", "pathbench-v2"]) == 0
    out = capsys.readouterr().out
    assert all(i.id in out for i in V2.instances)


# -- pathbench-v3 ---------------------------------------------------------------------------

V3 = suite_module.load_suite("pathbench-v3")
#: Lines fronts re-evaluated in every run: all but the maps' (PATHBENCH_SUITE_ALL=1 adds them).
V3_LINES = [i for i in V3.instances if "lines" in i.encodings and (ALL or i.cls != "maps")]
#: SHA-256 over pathbench-v2's files: v2 is frozen as well.
V2_DIGEST = "9f132919a2537bac04562a97ad39ee997cd7804c4b7f8f8dc960b74943782a7e"


def test_v2_is_byte_identical():
    assert _folder_digest(suite_module.SUITES_DIR / "pathbench-v2") == V2_DIGEST


def test_v3_has_v2s_instances_waypoints_fronts_and_reference_points():
    """v3 changes only the lines fronts: same scenarios, waypoints fronts and points."""
    for new, old in _same_instances(V3, V2):
        if "waypoints" in old.encodings:
            assert new.fronts["waypoints"].resolve() == old.fronts["waypoints"].resolve()
        if "lines" in old.encodings:
            assert new.fronts["lines"].parent.parent.name == "pathbench-v3"
    assert V3.providers["lines"]["algorithm"] == "best-known"
    assert V3.providers["waypoints"] == V2.providers["waypoints"]


@pytest.mark.parametrize("instance", V3_LINES, ids=[i.name for i in V3_LINES])
def test_v3_lines_fronts_are_exact_with_provenance_and_cover_the_lattice(instance):
    """Every v3 lines point re-evaluates to its objectives, is feasible (also exactly) and
    non-dominated, names its source; every point of v1's lattice front is weakly dominated
    by one of v3's, so no run can beat a lattice point that v3 does not answer."""
    ref = instance.reference("lines")
    problem = instance.load_problem("lines")
    ev = problem.evaluate(ref["X"])
    np.testing.assert_allclose(ev.F, ref["F"], rtol=1e-9, atol=1e-12)
    assert ev.feasible.all() and problem.exact_check(ref["X"]).all()
    assert non_dominated(ref["F"]).all()
    assert ref["hv"] == pytest.approx(hypervolume(ref["F"], instance.hv_ref), rel=1e-12)
    assert len(ref["source"]) == len(ref["F"])
    assert all(0 <= s < len(ref["sources"]) for s in ref["source"])
    assert {s["fit"] for s in ref["sources"]} <= {"run", "v1-front"}
    lattice = next(i for i in SUITE.instances if i.name == instance.name).reference("lines")
    covered = np.all(ref["F"][None] <= lattice["F"][:, None] * (1 + 1e-12), axis=2).any(axis=1)
    assert covered.all()
    assert ref["hv"] >= lattice["hv"] - 1e-9


#: v3 lines points recomputed from a cheap sweep setting in every run.
V3_FAST = (("paper-exp1", (8, 16)), ("passages-2", (8, 16)))


@pytest.mark.parametrize("name,setting", V3_FAST, ids=[n for n, _ in V3_FAST])
def test_v3_points_are_recomputed_from_their_source(name, setting):
    instance = next(i for i in V3.instances if i.name == name)
    ref = instance.reference("lines")
    front = v3_tools.best_known_lines_front(instance.load_problem("lines"), sweeps=(setting,))
    again = np.asarray(front["F"]).reshape(-1, 2)
    levels, sides = setting
    mine = [
        k
        for k, s in enumerate(ref["sources"])
        if s["algorithm"] == "danger-sweep" and s["params"] == {"levels": levels, "sides": sides}
    ]
    stored = ref["F"][np.isin(ref["source"], mine)]
    assert len(stored), f"{name}: no point of danger-sweep {setting} in the v3 front"
    for point in stored:
        assert np.isclose(again, point, rtol=RTOL, atol=0).all(axis=1).any(), point


#: v3 lines fronts recomputed in full: traps-1 in every run, all with PATHBENCH_SUITE_ALL=1.
V3_REGENERATE = [i for i in V3.instances if "lines" in i.encodings and (ALL or i.name == "traps-1")]


@pytest.mark.parametrize("instance", V3_REGENERATE, ids=[i.name for i in V3_REGENERATE])
def test_v3_lines_fronts_recomputed_equal_the_stored_ones(instance):
    stored = instance.reference("lines")
    old = next(i for i in SUITE.instances if i.name == instance.name)
    again = v3_tools.best_known_lines_front(
        instance.load_problem("lines"), known=[v1_front_source(old, "lines")]
    )
    np.testing.assert_allclose(np.asarray(again["F"]).reshape(-1, 2), stored["F"], rtol=RTOL)
    assert again["source"] == stored["source"]


@pytest.mark.parametrize("name", ["pathbench-v2", "pathbench-v3"])
def test_the_recipes_manifests_regenerate_the_released_ones_byte_for_byte(tmp_path, name):
    """From its stored fronts, each release's tool writes the suite.toml that was released."""
    released = suite_module.SUITES_DIR / name
    folder = tmp_path / name
    shutil.copytree(released / "fronts", folder / "fronts")
    build = {"pathbench-v2": v2_tools.build, "pathbench-v3": v3_tools.build}[name]
    assert build(None, folder) == folder
    assert (folder / "suite.toml").read_bytes() == (released / "suite.toml").read_bytes()


def test_no_release_tool_is_imported_at_run_time():
    import ast

    plugin = Path(suite_module.__file__).parent
    imported = {
        (path.name, node.module if isinstance(node, ast.ImportFrom) else alias.name)
        for path in plugin.glob("*.py")
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8")))
        if isinstance(node, (ast.Import, ast.ImportFrom))
        for alias in node.names
    }
    assert [(f, m) for f, m in imported if m and m.split(".")[0] == "tools"] == []
    assert ("__init__.py", "suite") in imported  # the loader is what the plugin imports
    assert len((plugin / "suite.py").read_text(encoding="utf-8").splitlines()) <= 300
