"""Hostile inputs and a broken store get one clear line naming the file, never a traceback,
and leave what is stored as it was."""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import os
import resource
import shutil
import signal
import socket
import subprocess
import sys
import tracemalloc
from pathlib import Path

import pytest
from helpers import copy_workspace, one_clear_line, write

from pathbench.errors import ValidationError
from pathbench.registry import get_registry
from pathbench.study import load_results, run_study
from pathbench.study.cli import add_run_arguments, run_command
from pathbench.study.spec import MAX_GRID, MAX_JOBS, MAX_RUNS

# Slow: studies run against damaged inputs (skipped by `pytest -m "not slow"`).
pytestmark = pytest.mark.slow

SMALL = """
name = "small"
runs = 2
budget = { generations = 2 }
[problems.toy]
[algorithms.search]
[indicators.hv]
ref = [4.0, 4.0]
"""


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    return copy_workspace(tmp_path_factory, "inputs")


@pytest.fixture(scope="module")
def stored(workspace, tmp_path_factory):
    """A finished study's output folder; tests copy it before damaging it."""
    base = tmp_path_factory.mktemp("stored")
    study = write(base, SMALL)
    run_study(study, out=base / "r", workers=1, workspace=workspace, quiet=True)
    return base / "r"


def cli(workspace, *argv) -> tuple[int, str]:
    """Exit code and messages of ``pathbench run`` with ``argv``, run in this process."""
    parser = argparse.ArgumentParser()
    add_run_arguments(parser)
    args = parser.parse_args([*map(str, argv), "--workspace", str(workspace), "--quiet"])
    err = []

    class Stream:
        def write(self, text):
            err.append(text)

        def flush(self):
            pass

    return run_command(args, stream=Stream()), "".join(err)


def digest(folder: Path) -> dict[str, str]:
    return {
        p.name: hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.iterdir())
        if p.is_file() and not p.name.endswith(".lock")
    }


# -- sizes -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "override, limit",
    [
        ({"rows": 10_000_000}, "100,000"),
        ({"lines": 1_000_000}, "1,000"),
        ({"lines": 999, "rows": 50_000}, "1,000,000"),
    ],
)
def test_grid_sizes_beyond_the_limits_are_refused_before_anything_is_allocated(override, limit):
    registry = get_registry()
    registry.load_problem("paper-exp1")  # plugins and their modules loaded before measuring
    tracemalloc.start()
    try:
        with pytest.raises(ValidationError) as info:
            registry.load_problem("paper-exp1", **override)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    # Memory, not time: a grid of that size would take hundreds of MB to allocate.
    assert peak < 20 * 2**20, f"peak {peak / 2**20:.1f} MiB before the refusal"
    assert limit in str(info.value) and "limit" in str(info.value)


def test_run_counts_beyond_the_limits_are_refused(workspace, tmp_path):
    study = write(tmp_path, SMALL)
    code, err = cli(workspace, study, "--runs", 1_000_000_000, "--out", tmp_path / "r")
    assert code == 2 and f"{MAX_RUNS:,}" in err and not (tmp_path / "r").exists()
    code, err = cli(workspace, write(tmp_path, SMALL.replace("runs = 2", "runs = 20000"), "b.toml"))
    assert code == 2 and "runs" in err and f"{MAX_RUNS:,}" in err
    many = SMALL.replace("runs = 2", f"runs = {MAX_RUNS}").replace(
        "[algorithms.search]",
        "[algorithms.search]\npop_size = { grid = ["
        + ",".join(str(i) for i in range(1, 2 + MAX_JOBS // MAX_RUNS))
        + "] }",
    )
    code, err = cli(workspace, write(tmp_path, many, "c.toml"))
    assert code == 2 and f"{MAX_JOBS:,}" in err
    values = "[" + ",".join(str(i) for i in range(1, 102)) + "]"
    grid = SMALL.replace(
        "[algorithms.search]",
        f"[algorithms.search]\npop_size = {{ grid = {values} }}\ndelay = {{ grid = {values} }}",
    )
    code, err = cli(workspace, write(tmp_path, grid, "d.toml"))
    assert code == 2 and f"{MAX_GRID:,}" in err and "10,201 combinations" in err


def test_overflowing_coordinates_are_refused_by_their_arithmetic():
    with pytest.raises(ValidationError, match="y_up - y_low overflows"):
        get_registry().load_problem("paper-exp1", y_bounds=[-1e308, 1e308])
    with pytest.raises(ValidationError, match="squared distances overflow"):
        get_registry().load_problem("paper-exp1", start=[0.0, 0.0], target=[1e200, 0.0])
    with pytest.raises(ValidationError, match="indicators.hv.ref: spans an area that overflows"):
        from pathbench.study.spec import parse_study

        parse_study(
            {
                "name": "x",
                "runs": 1,
                "problems": ["toy"],
                "algorithms": ["search"],
                "indicators": {"hv": {"ref": [1e300, 1e300]}},
            }
        )
    problem = get_registry().load_problem("paper-exp1", y_bounds=[-1e150, 1e150])
    import numpy as np

    X = problem.xl + np.random.default_rng(0).random((20, problem.n_var)) * (
        problem.xu - problem.xl
    )
    assert np.all(np.isfinite(problem.evaluate(X).F))


# -- files that are not what they say -----------------------------------------------------


@pytest.mark.parametrize(
    "content, needle",
    [
        (bytes(range(256)) * 4, "not a text file in UTF-8"),
        (b'name = "\xff\xfe"\n', "not a text file in UTF-8"),
        (b"x = " + b"[" * 5000 + b"]" * 5000, "nested too deeply"),
        (
            SMALL.replace("runs = 2", "runs = 2\nseed = 1180591620717411303424").encode(),
            "seed: is an integer beyond 64 bits",
        ),
        (
            SMALL.replace(
                "[algorithms.search]", "[algorithms.search]\npop_size = 99999999999999999999"
            ).encode(),
            "algorithms.search.pop_size: is an integer beyond 64 bits",
        ),
    ],
)
def test_unreadable_study_files_get_one_line_naming_the_file(workspace, tmp_path, content, needle):
    study = tmp_path / "bad.toml"
    study.write_bytes(content)
    code, err = cli(workspace, study, "--out", tmp_path / "r")
    assert code == 2
    one_clear_line(err, str(study), needle)


def test_unreadable_scenario_files_are_validation_errors(tmp_path):
    for content, needle in [(bytes(range(256)), "UTF-8"), (b"start = " + b"[" * 5000, "nested")]:
        path = tmp_path / "s.toml"
        path.write_bytes(content)
        with pytest.raises(ValidationError, match=needle):
            get_registry().read_scenario(path)


# -- output folders and stores --------------------------------------------------------------


def test_out_naming_a_file_is_refused(workspace, tmp_path):
    study = write(tmp_path, SMALL)
    (tmp_path / "file").write_text("mine")
    code, err = cli(workspace, study, "--out", tmp_path / "file")
    assert code == 2 and (tmp_path / "file").read_text() == "mine"
    one_clear_line(err, str(tmp_path / "file"), "is a file, not a folder")


def test_running_the_copy_of_the_study_in_its_own_folder_works_even_with_fresh(
    workspace, stored, tmp_path
):
    out = tmp_path / "r"
    shutil.copytree(stored, out)
    before = (out / "study.toml").read_bytes()
    code, err = cli(workspace, out / "study.toml", "--out", out)
    assert code == 0, err
    code, err = cli(workspace, out / "study.toml", "--out", out, "--fresh")
    assert code == 0, err
    assert (out / "study.toml").read_bytes() == before
    (aside,) = out.glob("previous-*")
    assert (aside / "study.toml").read_bytes() == before
    assert len(load_results(out).runs) == 2


@pytest.mark.parametrize("damage", ["garbage", "truncated", "zeroed"])
def test_a_damaged_store_is_named_and_left_as_it_is(workspace, stored, tmp_path, damage):
    out = tmp_path / "r"
    shutil.copytree(stored, out)
    path = out / "results.sqlite"
    data = path.read_bytes()
    if damage == "garbage":
        path.write_bytes(b"this is not a database " * 100)
    elif damage == "truncated":
        path.write_bytes(data[: len(data) // 3])
    else:
        path.write_bytes(data[:100] + bytes(len(data) - 100))
    before = digest(out)
    code, err = cli(workspace, out / "study.toml", "--out", out)
    assert code == 1, err
    one_clear_line(err, str(path), "--fresh")
    assert digest(out) == before


@contextlib.contextmanager
def read_only(*paths: Path):
    """Make ``paths`` unwritable, for root too (immutable), and writable again after."""
    root = os.geteuid() == 0
    if root and shutil.which("chattr") is None:
        pytest.fail("running as root needs chattr to make a file read-only")
    for p in paths:
        if root:
            subprocess.run(["chattr", "+i", str(p)], check=True)
        else:
            p.chmod(0o555 if p.is_dir() else 0o444)
    try:
        yield
    finally:
        for p in paths:
            if root:
                subprocess.run(["chattr", "-i", str(p)], check=True)
            else:
                p.chmod(0o755 if p.is_dir() else 0o644)


def test_a_read_only_store_is_refused_for_running_and_works_for_reading(
    workspace, stored, tmp_path
):
    out = tmp_path / "r"
    shutil.copytree(stored, out)
    (out / "results.sqlite.lock").unlink(missing_ok=True)
    before = digest(out)
    with read_only(out / "results.sqlite", out / "study.toml", out):
        code, err = cli(workspace, out / "study.toml", "--out", out, "--runs", 3)
        assert code == 1, err
        one_clear_line(err, str(out / "results.sqlite"), "cannot be written")
        results = load_results(out)
        assert len(results.runs) == 2 and set(results.runs["status"]) == {"ok"}
    assert digest(out) == before


def test_a_full_disk_is_named_and_the_same_command_resumes(workspace, stored, tmp_path):
    out = tmp_path / "r"
    shutil.copytree(stored, out)
    study = out / "study.toml"
    size = (out / "results.sqlite").stat().st_size

    def small_disk():
        # Files may not grow past what the store holds now: its next write finds the disk full.
        resource.setrlimit(resource.RLIMIT_FSIZE, (size, size))
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)

    env = {k: v for k, v in os.environ.items() if k != "PATHBENCH_WORKSPACE"}
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "pathbench.cli",
            "run",
            str(study),
            "--out",
            str(out),
            "--runs",
            "6",
            "--workers",
            "1",
            "--workspace",
            str(workspace),
            "--quiet",
        ],
        capture_output=True,
        env=env,
        preexec_fn=small_disk,
        timeout=120,
    )
    err = done.stderr.decode()
    assert done.returncode == 1, err
    one_clear_line(err, str(out / "results.sqlite"), "the same command")
    kept = load_results(out).runs
    assert set(kept["status"]) == {"ok"} and 2 <= len(kept) < 6
    code, err = cli(workspace, study, "--out", out, "--runs", 6)
    assert code == 0, err
    assert len(load_results(out).runs) == 6


def test_an_unreachable_scheduler_is_named_quickly(workspace, tmp_path):
    pytest.importorskip("distributed")
    import dask

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]  # nothing listens here once closed
    study = write(tmp_path, SMALL)
    with dask.config.set({"distributed.comm.timeouts.connect": "2s"}):
        code, err = cli(
            workspace,
            study,
            "--out",
            tmp_path / "r",
            "--executor",
            "dask",
            "--scheduler",
            f"tcp://127.0.0.1:{port}",
        )
    assert code == 1
    one_clear_line(err, f"tcp://127.0.0.1:{port}", "--scheduler")
