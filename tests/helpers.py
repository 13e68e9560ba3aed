"""Helpers shared by the study tests: the test workspace, a toy study, study files."""

from __future__ import annotations

import shutil
import signal
from pathlib import Path

__all__ = ["WORKSPACE", "TOY_STUDY", "copy_workspace", "default_sigint", "write"]

WORKSPACE = Path(__file__).parent / "plugins_for_tests" / "workspace"

# Two problems (one with an override) and two algorithms (one with its own
# parameters and budget) of the test workspace, three runs each.
TOY_STUDY = """
name = "toy"
runs = 3
seed = 7
budget = { generations = 4 }
[problems.toy]
[problems.toy-shift]
name = "toy"
shift = 0.2
[algorithms.search]
[algorithms.big]
name = "search"
pop_size = 16
budget = { evaluations = 64 }
[indicators.hv]
ref = [4.0, 4.0]
"""


def copy_workspace(tmp_path_factory, prefix: str) -> Path:
    """A private copy of the test workspace, as ``ws`` in a fresh temporary folder."""
    root = tmp_path_factory.mktemp(prefix) / "ws"
    shutil.copytree(WORKSPACE, root)
    return root


def write(folder: Path, text: str, name: str = "study.toml") -> Path:
    """Write ``text`` to ``folder / name`` and return the path."""
    path = folder / name
    path.write_text(text)
    return path


def default_sigint() -> None:
    """Give a child process the default Ctrl-C handling (for ``preexec_fn``).

    A job started in the background by a non-interactive shell inherits SIGINT
    ignored, and Python then installs no KeyboardInterrupt handler: a test that
    sends Ctrl-C to its child would wait for nothing.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def one_clear_line(err: str, *needles: str, only: bool = False) -> None:
    """``err`` is a message, not a traceback: its first line is under 600 characters and the
    ``needles`` are in it (with ``only``, in its one and only line)."""
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    if only:
        assert len(lines) == 1, err
    for needle in needles:
        assert needle in (lines[0] if only else err), (needle, err)
    assert len(lines[0]) < 600, lines[0]
