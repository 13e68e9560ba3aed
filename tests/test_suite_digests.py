"""Every released path suite loads what it loaded when it was recorded (tests/suite_digests.py)."""

import json
from pathlib import Path

import pytest
from suite_digests import ROOT, suite_digests

from pathbench.registry import get_registry

from pathbench_plugins.problems.path_planning import suite as suite_module  # isort: skip

# Slow: every released suite read and its problems built (skipped by `pytest -m "not slow"`).
pytestmark = pytest.mark.slow

RECORD = Path(__file__).parent / "data" / "suite_digests.json"
# The suites as the installed plugin reads them (a plain install reads its own copy).
SUITES = suite_module.SUITES_DIR


def test_every_released_suite_loads_the_recorded_members_files_and_problems():
    recorded = json.loads(RECORD.read_text(encoding="utf-8"))
    assert {key.split("/")[0] for key in recorded} >= {
        "pathbench-v1",
        "pathbench-v2",
        "pathbench-v3",
    }
    # The suites of the record: a suite released later (or of another family) is not in it.
    names = sorted({key.split("/")[0] for key in recorded})
    now = suite_digests(get_registry(ROOT), SUITES, names)
    changed = sorted(
        key for key in recorded.keys() | now.keys() if recorded.get(key) != now.get(key)
    )
    assert not changed, f"loaded differently from the record: {changed}"
