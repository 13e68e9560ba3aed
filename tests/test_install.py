"""The installed package: built-in plugins through entry points, from any folder.

The first test runs the installed ``pathbench`` from an empty temporary folder
(no workspace): in CI the package is a plain install, so this is what a user
gets after ``pip install .``.
"""

from __future__ import annotations

import importlib.resources
import os
import re
import shutil
import subprocess
import sys
import textwrap
import tomllib
from pathlib import Path

import pytest

import pathbench
from pathbench.registry import DuplicatePluginError, discover, same_plugin

# Slow: it installs the package into fresh virtual environments (skipped by
# `pytest -m "not slow"`).
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
BUILTIN_PROBLEMS = ("paper-exp1", "paper-exp2", "random")
BUILTIN_ALGORITHMS = ("mpso", "wmpso", "nsga2", "lattice")


def outside_env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "PATHBENCH_WORKSPACE"}
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


def pathbench_cli(*args, cwd: Path, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "pathbench.cli", *args],
        cwd=cwd,
        env=outside_env(),
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


def installed_scenario(name: str) -> Path:
    """A scenario file as the installed package holds it (its package data)."""
    package = importlib.resources.files("pathbench_plugins.problems.path_planning")
    return Path(str(package / "scenarios" / f"{name}.toml"))


STUDY = """
name = "world"
runs = 2
seed = 3
budget = { generations = 4 }
reference_front = { provider = "lattice", levels = 11 }

[problems.world]
file = "maps/world.toml"
lines = 11

[algorithms.mpso]
[algorithms.nsga2]
budget = { evaluations = 200 }

[indicators.hv]
ref = [200.0, 2.0]
"""


def test_the_installed_package_works_from_an_empty_folder(tmp_path):
    """list, load_problem(FILE, lines=11) and a study naming the file, outside any workspace."""
    listed = pathbench_cli("list", cwd=tmp_path)
    assert listed.returncode == 0, listed.stderr
    names = set(re.findall(r"^  (\S+)", listed.stdout, flags=re.M))
    assert set(BUILTIN_PROBLEMS + BUILTIN_ALGORITHMS) <= names
    assert "workspace:" not in listed.stdout
    assert re.search(r"^  paper-exp1\s+300 gen\s", listed.stdout, flags=re.M)

    (tmp_path / "maps").mkdir()
    shutil.copyfile(installed_scenario("paper-exp1"), tmp_path / "maps" / "world.toml")
    code = textwrap.dedent("""
        import pathbench
        problem = pathbench.load_problem("maps/world.toml", lines=11)
        registry = pathbench.get_registry()
        print(problem.n_var, problem.default_generations, registry.workspace)
        print(registry.entry("algorithm", "mpso").source)
    """)
    loaded = subprocess.run(
        [sys.executable, "-c", code],
        cwd=tmp_path,
        env=outside_env(),
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert loaded.returncode == 0, loaded.stderr
    first, second = loaded.stdout.splitlines()
    assert first == "11 367 None"
    assert second.startswith("entry point mpso = pathbench_plugins.algorithms.mpso")

    (tmp_path / "study.toml").write_text(STUDY)
    ran = pathbench_cli("run", "study.toml", "--out", "out", "--workers", "1", cwd=tmp_path)
    assert ran.returncode == 0, ran.stdout + ran.stderr
    assert "4 of 4 runs recorded (4 ok" in ran.stdout + ran.stderr
    reported = pathbench_cli("report", "out", cwd=tmp_path)
    assert reported.returncode == 0, reported.stderr
    report = (tmp_path / "out" / "report" / "report.md").read_text()
    assert "world" in report and "mpso" in report and "nsga2" in report


def test_the_repository_as_a_workspace_adds_no_duplicates():
    """The built-ins come once, through their entry points, with the repository as workspace."""
    registry = discover(ROOT)
    for name in BUILTIN_PROBLEMS:
        assert registry.entry("problem", name).source.startswith("entry point path_planning")
    for name in BUILTIN_ALGORITHMS:
        assert registry.entry("algorithm", name).source.startswith("entry point")


def test_every_plugin_folder_of_the_repository_is_installed():
    """Each package in problems/ and algorithms/ that registers is an entry point of pyproject."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    values = {
        value
        for group in ("pathbench.problems", "pathbench.algorithms")
        for value in project["entry-points"][group].values()
    }
    folders = [
        p
        for kind in ("problems", "algorithms")
        for p in sorted((ROOT / kind).iterdir())
        if (p / "__init__.py").is_file() and "def register" in (p / "__init__.py").read_text()
    ]
    assert len(folders) >= 4
    for folder in folders:
        module = "pathbench_plugins." + ".".join(folder.relative_to(ROOT).parts)
        assert module in values, f"{folder.relative_to(ROOT)} has no entry point in pyproject.toml"


def test_installed_packages_hold_the_scenarios_as_package_data():
    for name in ("paper-exp1", "paper-exp2"):
        installed = installed_scenario(name)
        source = ROOT / "problems" / "path_planning" / "scenarios" / f"{name}.toml"
        assert installed.read_bytes() == source.read_bytes()


# -- the same module found twice ------------------------------------------------------------

PLUGIN = '''
import numpy as np
import pathbench


class Line(pathbench.Problem):
    """A straight-line toy problem."""

    def __init__(self, *, n_var=2):
        self.name, self.n_var, self.n_constr = "line", n_var, 1
        self.xl, self.xu = np.zeros(n_var), np.ones(n_var)

    def _evaluate(self, X):
        return pathbench.Evaluation(np.stack([X.sum(1), (1 - X).sum(1)], 1), X[:, :1] - 0.9)


def register(registry):
    registry.add_problem("line", Line)
'''


def install_fake(site: Path, package: str, source: str | None = None) -> None:
    """A distribution in ``site`` whose entry point loads ``package`` (written there if given)."""
    if source is not None:
        (site / package).mkdir(parents=True)
        (site / package / "__init__.py").write_text(source)
    dist = site / f"fake_{package}-1.0.dist-info"
    dist.mkdir(parents=True)
    (dist / "METADATA").write_text(f"Metadata-Version: 2.1\nName: fake-{package}\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text(f"[pathbench.problems]\n{package} = {package}\n")


def workspace(root: Path, source: str = PLUGIN) -> Path:
    (root / "problems" / "lineplug").mkdir(parents=True)
    (root / "problems" / "lineplug" / "__init__.py").write_text(source)
    (root / "pyproject.toml").write_text("[project]\nname = 'ws'\n[tool.pathbench]\n")
    return root


def test_an_editable_install_of_the_workspace_is_one_plugin(tmp_path, monkeypatch):
    """The entry point's module is the workspace's own file: it is loaded once."""
    root = workspace(tmp_path / "ws")
    install_fake(root / "problems", "lineplug")  # the package is importable from its folder
    monkeypatch.syspath_prepend(str(root / "problems"))
    registry = discover(root)
    assert registry.entry("problem", "line").source.startswith("entry point lineplug")


def test_a_plain_install_of_the_workspace_is_one_plugin(tmp_path, monkeypatch):
    """An unchanged copy in site-packages and the workspace's folder are one module."""
    root = workspace(tmp_path / "ws")
    install_fake(tmp_path / "site", "lineplug", PLUGIN)
    monkeypatch.syspath_prepend(str(tmp_path / "site"))
    assert same_plugin(root / "problems" / "lineplug", tmp_path / "site" / "lineplug")
    assert discover(root).names("problem").count("line") == 1


def test_a_changed_workspace_copy_is_a_duplicate_with_a_hint(tmp_path, monkeypatch):
    """Once the workspace's copy differs from the installed one, both are named, with a hint."""
    root = workspace(tmp_path / "ws", PLUGIN + "\n# edited since the install\n")
    install_fake(tmp_path / "site", "lineplug", PLUGIN)
    monkeypatch.syspath_prepend(str(tmp_path / "site"))
    assert not same_plugin(root / "problems" / "lineplug", tmp_path / "site" / "lineplug")
    with pytest.raises(DuplicatePluginError, match="reinstall") as info:
        discover(root)
    assert "entry point lineplug" in str(info.value) and "workspace" in str(info.value)


def test_a_workspace_package_with_an_extra_python_file_is_not_the_installed_one(tmp_path):
    ours, theirs = tmp_path / "ws" / "plug", tmp_path / "site" / "plug"
    for folder in (ours, theirs):
        folder.mkdir(parents=True)
        (folder / "__init__.py").write_text("x = 1\n")
    (ours / "NOTES.md").write_text("not installed\n")  # workspace files beyond the copy are fine
    assert same_plugin(ours, theirs)
    (ours / "extra.py").write_text("y = 2\n")
    assert not same_plugin(ours, theirs)
    (ours / "extra.py").unlink()
    (theirs / "data.toml").write_text("k = 1\n")  # installed data the folder lacks
    assert not same_plugin(ours, theirs)
    assert not same_plugin(ours, tmp_path / "site")  # another name is another module


# -- scenario files by path ------------------------------------------------------------------


def test_a_scenario_file_takes_the_overrides_of_a_registered_scenario(tmp_path, monkeypatch):
    shutil.copyfile(installed_scenario("paper-exp1"), tmp_path / "world.toml")
    monkeypatch.chdir(tmp_path)
    by_file = pathbench.load_problem("world.toml", lines=11, rows=50)
    by_name = pathbench.get_registry(ROOT).load_problem("paper-exp1", lines=11, rows=50)
    assert (by_file.n_var, by_file.n_rows) == (11, 50)
    assert (by_file.occupancy == by_name.occupancy).all()
    with pytest.raises(pathbench.ValidationError, match="did you mean 'lines'"):
        pathbench.load_problem("world.toml", line=11)
    with pytest.raises(pathbench.ValidationError, match="no such file"):
        pathbench.load_problem("maps/missing.toml")


def test_a_pinned_scenario_file_is_refused_once_edited(tmp_path):
    path = tmp_path / "world.toml"
    shutil.copyfile(installed_scenario("paper-exp1"), path)
    registry = pathbench.get_registry(ROOT)
    entry = registry.scenario_file_entry(path)
    assert entry.name.startswith(str(path.resolve()) + "@sha256:")
    assert registry.load_problem(entry.name, lines=5).n_var == 5
    path.write_text(path.read_text().replace("lines = 9 ", "lines = 7 "))
    with pytest.raises(pathbench.ValidationError, match="changed since the study read it"):
        registry.load_problem(entry.name)
