"""What a first use of pathbench meets: the version, a registered scenario's encoding in a
study, problems without danger sources, the suites' listing, the default encoding and K."""

from __future__ import annotations

from pathlib import Path

import pytest

import pathbench
from pathbench.cli import main
from pathbench.errors import ValidationError

STUDY = """
name = "encodings"
runs = 1
budget = {{ evaluations = 100 }}

[problems.paper-exp1]
{problem}

[algorithms.nsga2]

[indicators.hv]
ref = [200.0, 2.0]
"""


def test_version_prints_the_version_and_exits_0(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out.strip() == f"pathbench {pathbench.__version__}"


def _study(tmp_path, problem: str):
    from pathbench.study.spec import load_study

    path = tmp_path / "study.toml"
    path.write_text(STUDY.format(problem=problem))
    return load_study(path)


def test_a_registered_scenario_takes_its_encoding_in_a_study(tmp_path):
    spec = _study(tmp_path, 'encoding = "waypoints"\nwaypoints = 12\nviolation = "detour"')
    (entry,) = spec.problems
    problem = pathbench.load_problem(entry.name, **entry.overrides)  # as a run builds it
    assert (problem.encoding, problem.n_var, problem.violation) == ("waypoints", 24, "detour")
    with pytest.raises(ValidationError, match=r"encoding.*did you mean 'waypoints'"):
        _study(tmp_path, 'encoding = "waypoint"')
    with pytest.raises(ValidationError, match=r"applies to the waypoints encoding only"):
        _study(tmp_path, 'encoding = "lines"\nviolation = "detour"')
    with pytest.raises(ValidationError, match=r"applies to the waypoints encoding only"):
        pathbench.load_problem("paper-exp1", encoding="lines", violation="detour")


@pytest.mark.parametrize("suite", ["pathbench-v1", "pathbench-v3"])
def test_the_suite_listing_never_says_a_listed_encoding_cannot_express_the_path(suite, capsys):
    from pathbench_plugins.problems.path_planning.suite import load_suite

    assert main(["list", "--suite", suite]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines() if "/maps-" in line]
    assert len(rows) >= 6
    for line in rows:
        lines_listed = " lines,waypoints " in line or " lines " in line
        assert not (lines_listed and "cannot express" in line), line
    # What the listing says instead holds: the lines front's shortest path is the longer.
    suite_ = load_suite(suite)
    instances = {i.id: i for i in suite_.instances}
    for member in suite_.members():
        instance = instances[member["id"]]
        if "(paths that never turn back) is feasible" in suite_.listed_note(member):
            lines, waypoints = (instance.reference(e)["F"][:, 0].min() for e in instance.encodings)
            assert lines > waypoints


ROOM_MAP = Path(__file__).resolve().parents[1] / "problems/path_planning/maps"


def _room_scenario(tmp_path, k: int, sources: str = "") -> Path:
    """pathbench-v1/maps-2's start and target on the room map, without its danger sources."""
    path = tmp_path / f"room-k{k}.toml"
    path.write_text(
        f'map = "{ROOM_MAP / "room-32-32-4.map"}"\nstart = [15.5, 29.5]\ntarget = [30.5, 2.5]\n'
        f'encoding = "waypoints"\nwaypoints = {k}\n{sources}'
    )
    return path


def test_validate_says_a_problem_has_no_danger_sources_and_k_is_below_the_turns(tmp_path, capsys):
    assert main(["validate", str(_room_scenario(tmp_path, 8))]) == 0
    out = capsys.readouterr().out
    assert "note: no danger sources" in out and "a single point" in out
    assert "note: K = 8 waypoints, fewer than the 9 turns" in out and "waypoints = 9" in out
    source = "[[danger.sources]]\nat = [20.5, 10.5]\n"
    assert main(["validate", str(_room_scenario(tmp_path, 16, source))]) == 0
    assert "note:" not in capsys.readouterr().out


def test_run_and_report_say_a_problem_has_no_danger_sources(tmp_path, capsys):
    from pathbench.report.build import build_report
    from pathbench.study import load_results

    _room_scenario(tmp_path, 16)
    study = tmp_path / "study.toml"
    study.write_text(
        'name = "room"\nruns = 1\nbudget = { evaluations = 100 }\n'
        '[problems.room]\nfile = "room-k16.toml"\nhv_ref = [60.0, 2.0]\n[algorithms.nsga2]\n'
    )
    out = tmp_path / "results"
    assert main(["run", str(study), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    assert "note: room: no danger sources" in capsys.readouterr().err
    text = build_report(load_results(out), tmp_path / "report", figures=False).path.read_text()
    assert "_Note: no danger sources" in text


def test_one_rule_for_the_default_encoding_waypoints_on_a_map_else_lines(tmp_path):
    room = ROOM_MAP / "room-32-32-4.map"
    ends = "start = [15.5, 29.5]\ntarget = [30.5, 2.5]\n"
    (tmp_path / "with-map.toml").write_text(f'map = "{room}"\n{ends}')
    (tmp_path / "plain.toml").write_text("start = [0.0, 0.0]\ntarget = [100.0, 0.0]\n")
    on_map = pathbench.load_problem(str(tmp_path / "with-map.toml"))
    bare = pathbench.load_problem(str(room), start=[15.5, 29.5], target=[30.5, 2.5])
    scen = pathbench.load_problem(str(ROOM_MAP / "room-32-32-4-random-1.scen"), pair=0)
    assert on_map.encoding == bare.encoding == scen.encoding == "waypoints"
    assert on_map.n_var == bare.n_var == 16  # K = 8
    assert pathbench.load_problem(str(tmp_path / "plain.toml")).encoding == "lines"
    assert pathbench.load_problem("paper-exp1").encoding == "lines"
    asked = pathbench.load_problem(str(tmp_path / "plain.toml"), encoding="waypoints")
    assert asked.encoding == "waypoints"
