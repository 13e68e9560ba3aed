"""Studies that name scenario files: paths, errors, the hash over the content, workers."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

import pathbench
from pathbench.study.jobs import execute_job, make_jobs
from pathbench.study.runner import ConfigurationChanged, run_study
from pathbench.study.spec import StudySpec, load_study

ROOT = Path(__file__).resolve().parents[1]
REGISTRY = pathbench.get_registry(ROOT)
SCENARIO = ROOT / "problems" / "path_planning" / "scenarios" / "paper-exp1.toml"

STUDY = """
name = "files"
runs = 1
seed = 5
budget = { generations = 3 }

[problems.world]
file = "maps/world.toml"
lines = 5

[algorithms.mpso]
swarm_size = 10

[indicators.hv]
ref = [200.0, 2.0]
"""


def study_folder(root: Path, text: str = STUDY) -> Path:
    (root / "maps").mkdir(parents=True)
    shutil.copyfile(SCENARIO, root / "maps" / "world.toml")
    (root / "study.toml").write_text(text)
    return root / "study.toml"


def edit_scenario(study: Path) -> None:
    world = study.parent / "maps" / "world.toml"
    world.write_text(world.read_text().replace("d_max = 15.0", "d_max = 16.0", 1))


def test_a_study_names_a_file_relative_to_itself(tmp_path, monkeypatch):
    study = study_folder(tmp_path / "here")
    monkeypatch.chdir(tmp_path)  # not the study's folder
    spec = load_study(study, REGISTRY)
    (entry,) = spec.problems
    assert entry.file == "maps/world.toml" and entry.overrides == {"lines": 5}
    world = (study.parent / "maps" / "world.toml").resolve()
    assert entry.name == f"{world}@sha256:{entry.sha256}"
    assert REGISTRY.load_problem(entry.name, **entry.overrides).n_var == 5
    again = StudySpec.from_normalised(spec.normalised())
    assert again.problems == spec.problems and again.config_hash() == spec.config_hash()


def test_the_hash_covers_the_content_not_the_place(tmp_path):
    first = load_study(study_folder(tmp_path / "a"), REGISTRY)
    moved = load_study(study_folder(tmp_path / "b"), REGISTRY)
    assert moved.problems[0].name != first.problems[0].name
    assert moved.config_hash() == first.config_hash()
    edit_scenario(tmp_path / "b" / "study.toml")
    edited = load_study(tmp_path / "b" / "study.toml", REGISTRY)
    assert edited.config_hash() != first.config_hash()


def test_a_registered_problem_keeps_its_hash():
    """Studies without files hash as before: file fields appear only for file entries."""
    spec = load_study(ROOT / "studies" / "paper.toml", REGISTRY)
    assert all("file" not in p for p in spec.normalised()["problems"].values())


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        ('file = "maps/world.toml"', 'file = "maps/nowhere.toml"'),
        ('file = "maps/world.toml"', "file = 3"),
        ('file = "maps/world.toml"', 'file = "maps/world.toml"\nname = "paper-exp1"'),
        ("lines = 5", "lines = 0"),
        ("lines = 5", "line = 5"),
    ],
    ids=["missing", "not-a-string", "with-name", "bad-override", "unknown-override"],
)
def test_errors_name_the_study_field_and_the_scenario_field(tmp_path, change, expected):
    study = study_folder(tmp_path, STUDY.replace(change, expected))
    with pytest.raises(pathbench.ValidationError) as info:
        load_study(study, REGISTRY)
    reasons = info.value.reasons
    prefix = f"{study}: problems.world."
    assert all(r.startswith(prefix) for r in reasons), reasons
    text = "\n".join(reasons)
    if "nowhere" in expected:
        assert "problems.world.file: maps/nowhere.toml: no such file" in text
    elif "file = 3" in expected:
        assert "problems.world.file: must be the path of a scenario file" in text
    elif "name" in expected:
        assert "problems.world.name: give either name" in text
    elif "lines = 0" in expected:
        assert "problems.world.file: world.toml: grid.lines (override lines=0)" in text
    else:
        assert "problems.world.file: world.toml: unknown override 'line'" in text


def test_an_invalid_scenario_lists_its_own_fields(tmp_path):
    study = study_folder(tmp_path)
    world = tmp_path / "maps" / "world.toml"
    world.write_text(
        world.read_text().replace("d_max = 15.0", "d_max = 1.0", 1)
        + "\n[[obstacles]]\nvertices = [[1.0, 1.0], [2.0, 2.0]]\n"
    )
    with pytest.raises(pathbench.ValidationError) as info:
        load_study(study, REGISTRY)
    text = "\n".join(info.value.reasons)
    assert "problems.world.file: world.toml: danger.sources[0].d_min: d_min must be < d_max" in text
    assert "problems.world.file: world.toml: obstacles[6].vertices" in text


def test_an_edited_scenario_is_a_changed_study_on_resume(tmp_path):
    study = study_folder(tmp_path)
    out = tmp_path / "out"
    first = run_study(study, out=out, workers=1, quiet=True)
    assert first.complete and first.counts == {"ok": 1}
    assert run_study(study, out=out, workers=1, quiet=True).skipped == 1
    edit_scenario(study)
    with pytest.raises(ConfigurationChanged) as info:
        run_study(study, out=out, workers=1, quiet=True)
    assert "problems.world.sha256" in str(info.value)


def test_a_worker_refuses_a_file_edited_after_the_study_was_read(tmp_path):
    """The job pins the content: a worker that finds another file records a failure."""
    study = study_folder(tmp_path)
    (job,) = make_jobs(load_study(study, REGISTRY))
    assert execute_job(job).status == "ok"
    edit_scenario(study)
    outcome = execute_job(job)
    assert outcome.status == "failed" and "changed since the study read it" in outcome.error


# -- scenarios that read a map -------------------------------------------------------------

MAPS = ROOT / "problems" / "path_planning" / "maps"
MAP_SCENARIO = """
map = "empty.map"
start = [31.5, 3.5]
target = [0.5, 10.5]
encoding = "waypoints"
waypoints = 2

[danger]
beta = 3.0

[[danger.sources]]
at = [12.5, 18.5]
d_min = 1.0
d_max = 3.0
"""


def map_study_folder(root: Path) -> Path:
    text = STUDY.replace("lines = 5\n", "")
    study = study_folder(root, text)
    (study.parent / "maps" / "world.toml").write_text(MAP_SCENARIO)
    shutil.copyfile(MAPS / "empty-32-32.map", study.parent / "maps" / "empty.map")
    return study


def block_a_cell(study: Path) -> None:
    grid = study.parent / "maps" / "empty.map"
    lines = grid.read_text().splitlines(keepends=True)
    row = lines[10]
    lines[10] = "@" + row[1:]
    grid.write_text("".join(lines))


def test_a_scenario_is_pinned_with_the_map_it_reads(tmp_path):
    """The entry's name pins the map's content too: a worker refuses a map edited after the
    study was read, naming it, and a resume sees a changed study."""
    study = map_study_folder(tmp_path)
    spec = load_study(study, REGISTRY)
    (entry,) = spec.problems
    world = (study.parent / "maps" / "world.toml").resolve()
    assert entry.name.startswith(f"{world}@sha256:{entry.sha256}@files:")
    assert [p.name for p in REGISTRY.scenario_files(world)] == ["empty.map"]
    out = tmp_path / "out"
    assert run_study(study, out=out, workers=1, quiet=True).counts == {"ok": 1}
    (job,) = make_jobs(spec)
    block_a_cell(study)
    outcome = execute_job(job)
    assert outcome.status == "failed"
    assert "a file this scenario reads (empty.map) changed since the study read it" in (
        outcome.error
    )
    with pytest.raises(ConfigurationChanged) as info:
        run_study(study, out=out, workers=1, quiet=True)
    assert "problems.world.files_sha256" in str(info.value)


def test_a_scenario_without_other_files_keeps_its_plain_pin(tmp_path):
    """A scenario that reads no other file is pinned by its own digest alone, as before."""
    study = study_folder(tmp_path)
    (entry,) = load_study(study, REGISTRY).problems
    assert "@files:" not in entry.name and entry.name.endswith(f"@sha256:{entry.sha256}")


def test_the_files_of_a_scen_file_and_of_a_ros_map(tmp_path):
    """A .scen file reads the map beside it; a map_server YAML its image; a TOML naming the
    YAML reads both."""
    scen = REGISTRY.scenario_files(MAPS / "den312d-random-1.scen")
    assert [p.name for p in scen] == ["den312d.map"]
    assert [p.name for p in REGISTRY.scenario_files(MAPS / "house.yaml")] == ["house.pgm"]
    house = ROOT / "studies" / "maps" / "house.toml"
    assert [p.name for p in REGISTRY.scenario_files(house)] == ["house.yaml", "house.pgm"]
