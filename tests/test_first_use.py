"""What a first use of pathbench meets: the version, a registered scenario's encoding in a
study, problems without danger sources, the suites' listing, the default encoding and K."""

from __future__ import annotations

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
