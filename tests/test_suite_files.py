"""A suite's files are checked against the digests its release records, every time they are
read (problems/path_planning/suite_files.py)."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from pathbench.cli import main

from pathbench_plugins.problems.path_planning import suite as suite_module  # isort: skip
from pathbench_plugins.problems.path_planning.suite_files import SuiteFileError, _file_key  # isort: skip

SUITES = suite_module.SUITES_DIR
RELEASES = ["pathbench-v1", "pathbench-v2", "pathbench-v3", "pathbench-v4"]


@pytest.fixture
def copy(tmp_path):
    """A copy of the suites folder and of the maps its scenario files name (``../maps``)."""
    shutil.copytree(SUITES, tmp_path / "suites")
    shutil.copytree(SUITES.parent / "maps", tmp_path / "maps")
    return tmp_path / "suites"


def test_every_release_records_every_file_it_reads_and_the_untouched_suites_load():
    record = json.loads((SUITES / suite_module.DIGESTS_FILE).read_text(encoding="utf-8"))
    assert sorted(record) == suite_module.available_suites() == RELEASES
    for name in RELEASES:
        suite = suite_module.load_suite(name)
        assert f"{name}/suite.toml" in record[name]
        named = {m["front"] for m in suite.members()} | {i.scenario for i in suite.instances}
        keys = {_file_key(path, SUITES) for path in named}
        assert keys <= set(record[name]) and len(keys) >= 43
    assert any(key.startswith("../maps/") for key in record["pathbench-v1"])


def test_a_tampered_reference_front_is_an_error_naming_the_file(copy):
    """Issue 29's case: v3's paper-exp1 lines front, its F multiplied by 1.2."""
    path = copy / "pathbench-v3" / "fronts" / "paper-exp1.lines.json"
    data = json.loads(path.read_text(encoding="utf-8"))
    assert suite_module.load_suite("pathbench-v3", copy).instances[0].reference("lines")["hv"]
    data["F"] = (np.asarray(data["F"]) * 1.2).tolist()
    path.write_text(json.dumps(data) + "\n", encoding="utf-8")
    with pytest.raises(SuiteFileError, match="paper-exp1.lines.json: a file of suite"):
        suite_module.load_suite("pathbench-v3", copy)
    # v1's own files are untouched: it still loads from the copy
    assert len(suite_module.load_suite("pathbench-v1", copy).members()) == 43


def test_a_file_changed_after_the_suite_was_loaded_is_refused_when_it_is_read(copy):
    suite = suite_module.load_suite("pathbench-v1", copy)
    instance = suite.instances[0]
    front = instance.fronts["waypoints"]
    front.write_bytes(front.read_bytes().replace(b'"F": [[', b'"F": [[1', 1))
    with pytest.raises(SuiteFileError, match=f"{front.name}: a file of suite pathbench-v1"):
        instance.reference("waypoints")
    scenario = instance.scenario
    scenario.write_bytes(scenario.read_bytes() + b"\n")
    with pytest.raises(SuiteFileError, match=f"{scenario.name}: a file of suite pathbench-v1"):
        instance.load_problem("lines")


def test_a_changed_map_manifest_or_record_is_an_error(copy):
    map_file = copy.parent / "maps" / "room-32-32-4.map"
    released = map_file.read_bytes()
    map_file.write_text("type octile\n", encoding="utf-8")
    with pytest.raises(SuiteFileError, match="room-32-32-4.map"):
        suite_module.load_suite("pathbench-v2", copy)
    map_file.write_bytes(released)
    manifest = copy / "pathbench-v4" / "suite.toml"
    manifest.write_text(manifest.read_text(encoding="utf-8").replace("200.0", "300.0"))
    with pytest.raises(SuiteFileError, match="pathbench-v4/suite.toml"):
        suite_module.load_suite("pathbench-v4", copy)
    record_file = copy / suite_module.DIGESTS_FILE
    record = json.loads(record_file.read_text(encoding="utf-8"))
    del record["pathbench-v3"]["pathbench-v3/fronts/danger-1.lines.json"]
    del record["pathbench-v1"]
    record_file.write_text(json.dumps(record), encoding="utf-8")
    with pytest.raises(SuiteFileError, match="danger-1.lines.json: .* does not record"):
        suite_module.load_suite("pathbench-v3", copy)
    with pytest.raises(SuiteFileError, match="suite pathbench-v1 has no digests recorded"):
        suite_module.load_suite("pathbench-v1", copy)


def test_a_study_of_a_tampered_suite_stops_with_the_files_name(tmp_path, copy, monkeypatch, capsys):
    """What a study reads goes through the same check (the plugin's registered loader)."""
    from suite_digests import ROOT

    path = copy / "pathbench-v3" / "fronts" / "paper-exp1.lines.json"
    path.write_bytes(path.read_bytes().replace(b"181.9", b"182.9"))
    loader = suite_module.load_suite
    monkeypatch.setattr(
        "pathbench_plugins.problems.path_planning.load_suite",
        lambda name, root=copy: loader(name, root),
    )
    study = tmp_path / "study.toml"
    study.write_text(
        'name = "t"\nruns = 1\nbudget = { evaluations = 100 }\n'
        '[problems]\nsuite = "pathbench-v3"\nclasses = ["paper"]\n'
        '[algorithms.sweep]\nname = "danger-sweep"\n',
        encoding="utf-8",
    )
    assert main(["--workspace", str(ROOT), "validate", str(study)]) != 0
    err = capsys.readouterr().err
    assert "paper-exp1.lines.json: a file of suite pathbench-v3 differs" in err
    assert "Traceback" not in err
