"""Plugin discovery: workspace folders, entry points, duplicates, unknown names."""

from __future__ import annotations

import sys
import textwrap

import pytest

import pathbench
from pathbench.errors import UnknownNameError, ValidationError
from pathbench.registry import (
    DuplicatePluginError,
    PluginLoadError,
    discover,
    find_workspace,
)

PLUGIN = '''
import numpy as np
import pathbench


class Line(pathbench.Problem):
    """A straight-line toy problem with one constraint."""

    def __init__(self, *, n_var=3):
        if n_var < 1:
            raise ValueError("n_var must be >= 1")
        self.name = "line"
        self.n_var, self.n_constr = n_var, 1
        self.xl, self.xu = np.zeros(n_var), np.ones(n_var)

    def _evaluate(self, X):
        F = np.stack([X.sum(axis=1), (1 - X).sum(axis=1)], axis=1)
        return pathbench.Evaluation(F, X[:, :1] - 0.9)


def register(registry):
    registry.add_problem("{name}", Line)
'''


def make_workspace(root, plugins: dict[str, str], table: str = ""):
    root.mkdir(parents=True, exist_ok=True)
    (root / "pyproject.toml").write_text(f"[project]\nname = 'ws'\n[tool.pathbench]\n{table}\n")
    for rel, source in plugins.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(source))
    return root


def test_workspace_plugins_are_found_by_name(tmp_path):
    root = make_workspace(tmp_path / "ws", {"problems/line.py": PLUGIN.format(name="line")})
    registry = discover(root, entry_points=False)
    assert registry.names("problem") == ["line"]
    problem = registry.load_problem("line", n_var=4)
    assert problem.n_var == 4
    entry = registry.entry("problem", "line")
    assert entry.description == "A straight-line toy problem with one constraint."
    assert str(root / "problems" / "line.py") in entry.source


def test_plugins_are_not_importable_as_top_level_modules(tmp_path):
    root = make_workspace(tmp_path / "ws", {"problems/line.py": PLUGIN.format(name="line")})
    discover(root, entry_points=False)
    assert "problems" not in sys.modules and "line" not in sys.modules
    assert any(
        name.endswith(".problems.line") and name.startswith("_pathbench_ws_")
        for name in sys.modules
    )


def test_package_plugins_use_relative_imports(tmp_path):
    root = make_workspace(
        tmp_path / "ws",
        {
            "algorithms/pkg/__init__.py": "from .impl import register\n",
            "algorithms/pkg/impl.py": PLUGIN.format(name="pkg-line"),
        },
    )
    assert discover(root, entry_points=False).names("problem") == ["pkg-line"]


def test_two_plugins_with_one_name_are_an_error_naming_both(tmp_path):
    root = make_workspace(
        tmp_path / "ws",
        {"problems/a.py": PLUGIN.format(name="same"), "problems/b.py": PLUGIN.format(name="same")},
    )
    with pytest.raises(DuplicatePluginError) as info:
        discover(root, entry_points=False)
    message = str(info.value)
    assert "a.py" in message and "b.py" in message and "'same'" in message


def test_unknown_names_list_the_known_ones_and_the_closest(tmp_path):
    root = make_workspace(tmp_path / "ws", {"problems/line.py": PLUGIN.format(name="line")})
    registry = discover(root, entry_points=False)
    with pytest.raises(UnknownNameError) as info:
        registry.load_problem("lnie")
    assert "did you mean 'line'" in str(info.value)
    assert "known: line" in str(info.value)


def test_unknown_parameters_are_refused_with_the_closest(tmp_path):
    root = make_workspace(tmp_path / "ws", {"problems/line.py": PLUGIN.format(name="line")})
    registry = discover(root, entry_points=False)
    with pytest.raises(ValidationError) as info:
        registry.load_problem("line", n_vars=2)
    assert "'n_vars'" in str(info.value) and "did you mean 'n_var'" in str(info.value)
    with pytest.raises(ValidationError, match="n_var must be >= 1"):
        registry.load_problem("line", n_var=0)


def test_a_broken_plugin_names_its_file(tmp_path):
    root = make_workspace(tmp_path / "ws", {"problems/broken.py": "raise RuntimeError('boom')\n"})
    with pytest.raises(PluginLoadError, match=r"broken\.py.*boom"):
        discover(root, entry_points=False)


def test_plugin_dirs_come_from_the_workspace_table(tmp_path):
    root = make_workspace(
        tmp_path / "ws",
        {"mine/line.py": PLUGIN.format(name="line"), "problems/other.py": PLUGIN.format(name="x")},
        table='plugin_dirs = ["mine"]',
    )
    assert discover(root, entry_points=False).names("problem") == ["line"]


def test_the_workspace_is_found_upward_from_a_subfolder(tmp_path, monkeypatch):
    root = make_workspace(tmp_path / "ws", {})
    deep = root / "a" / "b"
    deep.mkdir(parents=True)
    monkeypatch.delenv("PATHBENCH_WORKSPACE", raising=False)
    assert find_workspace(deep) == root.resolve()
    (tmp_path / "plain").mkdir()
    (tmp_path / "plain" / "pyproject.toml").write_text("[project]\nname='x'\n")
    assert find_workspace(tmp_path / "plain") is None


def test_the_environment_variable_names_the_workspace(tmp_path, monkeypatch):
    root = make_workspace(tmp_path / "ws", {})
    monkeypatch.setenv("PATHBENCH_WORKSPACE", str(root))
    assert find_workspace() == root.resolve()


def test_entry_points_of_installed_packages_are_found(tmp_path, monkeypatch):
    site = tmp_path / "site"
    (site / "extra_plugins").mkdir(parents=True)
    (site / "extra_plugins" / "__init__.py").write_text(PLUGIN.format(name="installed-line"))
    dist = site / "extra_plugins-1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: extra-plugins\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text("[pathbench.problems]\nextra = extra_plugins\n")
    monkeypatch.syspath_prepend(str(site))
    registry = discover(tmp_path / "nowhere-without-workspace")
    assert "installed-line" in registry.names("problem")
    assert "entry point extra" in registry.entry("problem", "installed-line").source


def test_public_loaders_use_the_current_workspace():
    problem = pathbench.load_problem("paper-exp1")
    assert problem.n_var == 9
