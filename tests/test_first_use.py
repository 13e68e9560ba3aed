"""What a first use of pathbench meets: the version, a registered scenario's encoding in a
study, problems without danger sources, the suites' listing, the default encoding and K."""

from __future__ import annotations

import pytest

import pathbench
from pathbench.cli import main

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
