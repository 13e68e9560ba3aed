"""pathbench-v4: v3's instances and fronts, united with today's danger-sweep where it adds to
them, each front with its certified bound ``hv_upper`` and gap."""

from __future__ import annotations

import json
import shutil
import sys

import numpy as np
import pytest
from suite_digests import ROOT

from pathbench.cli import main
from pathbench.dominance import non_dominated
from pathbench.indicators import hypervolume

from pathbench_plugins.problems.path_planning import suite as suite_module  # isort: skip

sys.path.insert(0, str(ROOT))
from tools.path_suites import v4 as v4_tools  # noqa: E402  # isort: skip

V3 = suite_module.load_suite("pathbench-v3")
V4 = suite_module.load_suite("pathbench-v4")
V3_BY_NAME = {i.name: i for i in V3.instances}
PAIRS = V4.select()


def test_v4_has_v3s_instances_reference_points_and_encodings():
    assert [i.name for i in V4.instances] == [i.name for i in V3.instances]
    for instance in V4.instances:
        old = V3_BY_NAME[instance.name]
        assert instance.scenario.resolve() == old.scenario.resolve()
        assert instance.hv_ref == old.hv_ref and instance.encodings == old.encodings
        assert instance.excluded == old.excluded
    assert len(PAIRS) == 43


def test_every_front_carries_hv_and_hv_upper_and_lies_below_its_bound():
    for instance, encoding in PAIRS:
        front = instance.reference(encoding)
        hv = hypervolume(front["F"], instance.hv_ref)
        assert front["hv"] == pytest.approx(hv, rel=1e-12)
        assert 0 < front["hv"] <= front["hv_upper"], f"{instance.name}.{encoding}"
        assert front["gap"] == pytest.approx(1 - front["hv"] / front["hv_upper"], abs=1e-15)
        assert instance.hv_upper[encoding] == front["hv_upper"]  # the manifest's, unrounded
        assert instance.gaps[encoding] == front["gap"]
        certificate = front["certificate"]
        assert certificate["params"] == v4_tools.V4_CERTIFICATE
        assert len(certificate["caps"]) == len(certificate["lower"]) > 32
        assert certificate["ref"] == list(instance.hv_ref)


def test_a_front_not_united_is_v3s_point_for_point_and_a_united_one_dominates_it():
    for instance, encoding in PAIRS:
        front = instance.reference(encoding)
        old = V3_BY_NAME[instance.name].reference(encoding)
        if front.get("united"):
            assert front["hv"] > old["hv"]
            assert front["united"]["hv_v3"] == pytest.approx(old["hv"], rel=1e-12)
            # every v3 point is weakly dominated by a v4 point
            F, G = front["F"], old["F"]
            covered = (F[None, :, :] <= G[:, None, :] + 1e-12).all(axis=2).any(axis=1)
            assert covered.all(), f"{instance.name}.{encoding}"
            assert len(front["sources"]) > len(old["sources"])
            assert max(front["source"]) < len(front["sources"])
        else:
            np.testing.assert_array_equal(front["F"], old["F"])
            np.testing.assert_array_equal(front["X"], old["X"])
            assert front["sources"] == old["sources"]


class _Trimmed:
    """A v3 instance whose stored front lost every other point (so the sweep adds to it)."""

    def __init__(self, instance, encoding):
        self._instance, self._encoding = instance, encoding

    def __getattr__(self, name):
        return getattr(self._instance, name)

    def reference(self, encoding):
        data = self._instance.reference(encoding)
        for key in ("F", "X"):
            data[key] = data[key][::2]
        data["source"] = data["source"][::2]
        return data


def test_a_front_the_sweep_adds_to_is_the_re_evaluated_union_with_its_provenance():
    """The union rule of tools/path_suites/v4.py, on a v3 front with half its points gone."""
    trimmed = _Trimmed(V3_BY_NAME["scattered-1"], "waypoints")
    old = trimmed.reference("waypoints")
    front = v4_tools.v4_front(trimmed, "waypoints", log=lambda line: None)
    F, X = np.asarray(front["F"]), np.asarray(front["X"])
    assert front["united"]["hv_v3"] == pytest.approx(hypervolume(old["F"], trimmed.hv_ref))
    assert front["hv"] > front["united"]["hv_v3"] and front["hv"] <= front["hv_upper"]
    problem = trimmed.load_problem("waypoints")
    ev = problem.evaluate(X)
    np.testing.assert_allclose(ev.F, F, rtol=1e-9, atol=1e-12)
    assert ev.feasible.all() and np.asarray(problem.exact_check(X), bool).all()
    assert non_dominated(F).all()
    covered = (F[None, :, :] <= old["F"][:, None, :] + 1e-12).all(axis=2).any(axis=1)
    assert covered.all()  # the union weakly dominates every point it started from
    sources = [front["sources"][t] for t in front["source"]]
    assert any(s.get("via") == "pathbench-v2/fronts/scattered-1.waypoints.json" for s in sources)
    assert any(s["algorithm"] == "danger-sweep" and "via" not in s for s in sources)


def test_members_carry_hv_upper_and_the_listing_prints_the_gaps(capsys):
    members = V4.members()
    assert all(m["hv_upper"] >= 0 and 0 <= m["gap"] < 1 for m in members)
    assert all("hv_upper" not in m and "gap" not in m for m in V3.members())
    assert main(["--workspace", str(ROOT), "list", "--suite", "pathbench-v4"]) == 0
    out = capsys.readouterr().out
    for instance in V4.instances:
        gaps = ", ".join(f"{e} {100 * instance.gaps[e]:.3f} %" for e in instance.encodings)
        assert f"certified gap {gaps}" in out
    assert out.count("; certified gap ") == len(V4.instances) == 23


def test_the_recipes_manifest_regenerates_the_released_one_byte_for_byte(tmp_path):
    released = suite_module.SUITES_DIR / "pathbench-v4"
    folder = tmp_path / "pathbench-v4"
    shutil.copytree(released / "fronts", folder / "fronts")
    v4_tools.write_v4_manifest(folder)
    assert (folder / "suite.toml").read_bytes() == (released / "suite.toml").read_bytes()


def test_the_manifest_refuses_a_front_above_its_bound(tmp_path):
    released = suite_module.SUITES_DIR / "pathbench-v4"
    folder = tmp_path / "pathbench-v4"
    shutil.copytree(released / "fronts", folder / "fronts")
    path = folder / "fronts" / "traps-4.waypoints.json"
    data = json.loads(path.read_text(encoding="utf-8"))
    data["hv_upper"] = data["hv"] * (1 - 1e-9)
    path.write_text(json.dumps(data), encoding="utf-8")
    with pytest.raises(Exception, match="traps-4 waypoints: HV"):
        v4_tools.write_v4_manifest(folder)


def test_a_study_names_v4_and_judges_each_member_against_its_v4_front(tmp_path):
    from helpers import write

    from pathbench.registry import get_registry
    from pathbench.study.spec import load_study

    study = (
        'name = "v4-small"\nruns = 1\nseed = 3\nbudget = { generations = 4 }\n'
        '[problems]\nsuite = "pathbench-v4"\nclasses = ["danger"]\n'
        "[algorithms.mpso]\nswarm_size = 10\n"
    )
    spec = load_study(write(tmp_path, study), get_registry(ROOT))
    chosen = [(i, e) for i, e in PAIRS if i.cls == "danger"]
    assert [p.label for p in spec.problems] == [f"{i.name}.{e}" for i, e in chosen]
    for entry, (instance, encoding) in zip(spec.problems, chosen, strict=True):
        reference = spec.reference_of(entry.label)
        assert reference["suite"] == "pathbench-v4"
        assert reference["front"] == f"fronts/{instance.name}.{encoding}.json"
        assert spec.hv_ref_of(entry.label) == instance.hv_ref


def test_the_docs_table_is_the_suites():
    docs = (ROOT / "docs" / "suite.md").read_text(encoding="utf-8")
    assert v4_tools.gaps_table(V4) in docs
