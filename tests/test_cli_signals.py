"""The command line on a closed pipe, on Ctrl-C, and on an invalid scenario to show."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from helpers import default_sigint

from pathbench.cli import EXIT_BROKEN_PIPE, EXIT_INTERRUPTED

# Slow: it sends signals to command-line subprocesses (skipped by `pytest -m "not slow"`).
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]

# A problem whose construction takes long enough to be interrupted.
SLOW_PLUGIN = '''
import sys
import time

import numpy as np
import pathbench


class Slow(pathbench.Problem):
    """A problem that takes a minute to build."""

    def __init__(self):
        print("building", file=sys.stderr, flush=True)
        time.sleep(60)
        self.name, self.n_var, self.n_constr = "slow", 2, 0
        self.xl, self.xu = np.zeros(2), np.ones(2)

    def _evaluate(self, X):
        return pathbench.Evaluation(np.stack([X.sum(1), (1 - X).sum(1)], 1), np.zeros((len(X), 0)))


def register(registry):
    registry.add_problem("slow", Slow)
'''

SLOW_STUDY = """
name = "slow"
runs = 1
problems = ["slow"]
algorithms = ["mpso"]
[indicators.hv]
ref = [4.0, 4.0]
"""

# Imports pathbench, says so, then runs the command line: a signal sent after
# "ready" reaches the command itself, not the interpreter's start-up.
LAUNCH = (
    "import sys, pathbench.cli as cli; print('ready', file=sys.stderr, flush=True); "
    "sys.exit(cli.main(sys.argv[1:]))"
)


@pytest.fixture(scope="module")
def slow_workspace(tmp_path_factory):
    root = tmp_path_factory.mktemp("slow") / "ws"
    (root / "problems").mkdir(parents=True)
    (root / "problems" / "slow.py").write_text(SLOW_PLUGIN)
    (root / "pyproject.toml").write_text("[project]\nname = 'slow'\n[tool.pathbench]\n")
    (root / "study.toml").write_text(SLOW_STUDY)
    return root


def env(workspace: Path | None = None) -> dict[str, str]:
    out = {k: v for k, v in os.environ.items() if k != "PATHBENCH_WORKSPACE"}
    if workspace is not None:
        out["PATHBENCH_WORKSPACE"] = str(workspace)
    return out


@pytest.mark.parametrize(
    "args",
    [["list"], ["validate", "study.toml"], ["show", "slow", "--out", "slow.png"]],
    ids=["list", "validate", "show"],
)
def test_ctrl_c_ends_the_command_without_a_traceback(slow_workspace, args):
    process = subprocess.Popen(
        [sys.executable, "-c", LAUNCH, *args],
        cwd=slow_workspace,
        env=env(slow_workspace),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=default_sigint,
    )
    try:
        assert process.stderr.readline().strip() == "ready"
        # Inside the command: the slow problem says when its minute-long build starts
        # (a signal sent at a fixed delay could land in an import on a loaded machine).
        assert process.stderr.readline().strip() == "building"
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=30)
    finally:
        process.kill()
        process.communicate()
    assert process.returncode == EXIT_INTERRUPTED, err
    assert "Traceback" not in err and "interrupted" in err


def test_a_closed_pipe_ends_list_without_a_traceback():
    """``pathbench list | head -1``: one line out, nothing on stderr."""
    done = subprocess.run(
        f"'{sys.executable}' -m pathbench.cli list | head -1",
        shell=True,
        cwd=ROOT,
        env=env(),
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert len(done.stdout.splitlines()) == 1 and done.stdout.startswith("problems")
    assert done.stderr == ""


def test_a_reader_that_goes_away_first_gets_the_broken_pipe_status(slow_workspace):
    """The output's reader closes before anything is written: exit 141, no traceback."""
    read, write = os.pipe()
    os.close(read)
    done = subprocess.run(
        [sys.executable, "-m", "pathbench.cli", "list"],
        cwd=ROOT,
        env=env(),
        stdout=write,
        stderr=subprocess.PIPE,
        text=True,
        timeout=120,
        check=False,
    )
    os.close(write)
    assert done.returncode == EXIT_BROKEN_PIPE
    assert "Traceback" not in done.stderr and "Exception ignored" not in done.stderr


INVALID = """
name = "broken"
start = [0.0, 0.0]
target = [100.0, 0.0]

[[danger.sources]]
at = [40.0, -9.6]
d_min = 15.0
d_max = 5.0

[[danger.sources]]
at = [70.0, 6.4]

[[obstacles]]
vertices = [[20.0, 14.0], [30.0, -10.0], [20.0, -10.0], [30.0, 14.0]]

[[obstacles]]
vertices = [[50.0, 10.0], [60.0, -5.0], [70.0, 0.0]]

[[obstacles]]
vertices = [[90.0, -5.0], [110.0, -5.0], [110.0, 5.0], [90.0, 5.0]]

[[obstacles]]
vertices = [[40.0, 30.0], [50.0, 30.0]]
"""


def test_show_draws_an_invalid_scenario_and_lists_every_reason(tmp_path, capsys):
    from pathbench.cli import main

    scenario = tmp_path / "broken.toml"
    scenario.write_text(INVALID)
    assert main(["show", str(scenario), "--out", str(tmp_path / "broken.png")]) == 1
    err = capsys.readouterr().err
    reasons = [line for line in err.splitlines() if line.startswith("  [")]
    assert [r.split("]")[0] for r in reasons] == ["  [1", "  [2", "  [3", "  [4"]
    joined = "\n".join(reasons)
    for part in (
        "danger.sources[0].d_min",
        "obstacles[0].vertices: polygon self-intersects",
        "target: lies inside obstacles[2]",
        "obstacles[3].vertices",
    ):
        assert part in joined
    image = tmp_path / "broken.png"
    assert image.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and image.stat().st_size > 10_000


def test_the_sketch_marks_the_parts_the_reasons_name(tmp_path):
    """Every faulty part is outlined in red; the valid ones are drawn as usual."""
    import matplotlib.colors as mcolors
    from matplotlib.figure import Figure

    import pathbench

    registry = pathbench.get_registry(ROOT)
    scenario = tmp_path / "broken.toml"
    scenario.write_text(INVALID)
    with pytest.raises(pathbench.ValidationError) as info:
        registry.load_problem(str(scenario))
    ax = Figure().add_subplot()
    assert registry.sketch_scenario(scenario, ax, info.value.reasons)
    red = mcolors.to_rgba("tab:red")
    edges = [
        mcolors.to_rgba(p.get_edgecolor()[:3])
        for p in ax.patches
        if p.__class__.__name__ == "Polygon"
    ]
    # The obstacles come first: 0 (self-intersecting), 2 (holds T) and 3 (two vertices) are
    # faulty, 1 is not; then the grid's band, not red either.
    assert [e[:3] == red[:3] for e in edges] == [True, False, True, True, False]
    assert not registry.sketch_scenario(tmp_path / "missing.toml", ax, ["x"])
