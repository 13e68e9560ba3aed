"""Start-up: what importing pathbench and discovering its plugins import, and plugins whose
factories are imported only when they are first needed ("module:attribute" references)."""

from __future__ import annotations

import inspect
import json
import subprocess
import sys
from pathlib import Path

import pytest
from test_registry import make_workspace

from pathbench.registry import PluginLoadError, discover

ROOT = Path(__file__).resolve().parent.parent

#: Libraries that only some commands use: the report's, and the heavy parts of scipy.
HEAVY = ("matplotlib", "pandas", "seaborn", "scipy.optimize", "scipy.sparse", "scikit_posthocs")


def _imported_after(code: str) -> set[str]:
    """The modules a fresh interpreter has imported after running ``code`` from the root."""
    script = f"import json, sys\n{code}\nprint(json.dumps(sorted(sys.modules)))\n"
    done = subprocess.run(
        [sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, check=False
    )
    assert done.returncode == 0, done.stderr
    return set(json.loads(done.stdout.splitlines()[-1]))


def _heavy(modules: set[str], names=HEAVY) -> list[str]:
    return sorted(name for name in names if name in modules)


def test_importing_pathbench_imports_no_plugin_library():
    modules = _imported_after("import pathbench")
    assert _heavy(modules, (*HEAVY, "scipy", "shapely", "numba", "pymoo", "moocore")) == []


def test_discovering_the_plugins_imports_none_of_the_heavy_libraries():
    modules = _imported_after(f"import pathbench; pathbench.get_registry({str(ROOT)!r})")
    assert _heavy(modules) == []


def test_references_are_imported_only_when_the_factory_is_needed(tmp_path):
    root = make_workspace(
        tmp_path / "ws",
        {
            "algorithms/late/__init__.py": (
                "def register(registry):\n"
                "    registry.add_problem('late', f'{__name__}.impl:Late', description='Late.')\n"
            ),
            "algorithms/late/impl.py": (
                "import pathbench\n"
                "IMPORTED = True\n"
                "class Late:\n"
                '    """Late."""\n'
                "    def __init__(self, *, size=1):\n"
                "        self.size = size\n"
            ),
        },
    )
    registry = discover(root, entry_points=False)
    entry = registry.entry("problem", "late")
    assert entry.description == "Late."
    assert not any(name.endswith(".algorithms.late.impl") for name in sys.modules)
    assert entry.parameter_names() == ["size"]
    assert any(name.endswith(".algorithms.late.impl") for name in sys.modules)
    assert registry.load_problem("late", size=3).size == 3
    assert entry.factory.__name__ == "Late"


@pytest.mark.parametrize(
    "factory, description, message",
    [
        ("'no-colon'", "'A.'", "a factory given by name is 'module:attribute'"),
        ("'pkg.mod:not an attribute'", "'A.'", "a factory given by name is 'module:attribute'"),
        ("'pkg.mod:Thing'", "None", "needs a description"),
    ],
)
def test_malformed_references_are_refused_when_registered(tmp_path, factory, description, message):
    root = make_workspace(
        tmp_path / "ws",
        {
            "problems/bad.py": (
                "def register(registry):\n"
                f"    registry.add_problem('bad', {factory}, description={description})\n"
            )
        },
    )
    with pytest.raises(PluginLoadError, match=message):
        discover(root, entry_points=False)


def test_a_reference_that_cannot_be_imported_names_the_entry_when_it_is_built(tmp_path):
    root = make_workspace(
        tmp_path / "ws",
        {
            "problems/gone.py": (
                "def register(registry):\n"
                "    registry.add_problem('gone', 'no_such_module_x:Thing', description='Gone.')\n"
                "    registry.add_problem('none', f'{__name__}:VALUE', description='None.')\n"
                "VALUE = 3\n"
            )
        },
    )
    registry = discover(root, entry_points=False)  # nothing imported yet: no error
    with pytest.raises(PluginLoadError, match=r"problem 'gone'.*gone\.py.*no_such_module_x"):
        registry.load_problem("gone")
    with pytest.raises(PluginLoadError, match=r"problem 'none'.*is not callable"):
        registry.load_problem("none")


def test_every_description_given_with_a_reference_is_its_factory_s_first_docstring_line():
    """``pathbench list`` prints for a plugin registered by reference what it printed when the
    description was read from the factory."""
    from pathbench import get_registry

    registry = get_registry(ROOT)
    by_reference = [
        entry
        for kind in ("problem", "algorithm")
        for entry in registry.entries(kind)
        if isinstance(entry.target, str)
    ]
    assert any(entry.name == "danger-sweep" for entry in by_reference)
    for entry in by_reference:
        doc = inspect.cleandoc(entry.factory.__doc__ or "")
        assert entry.description == doc.splitlines()[0], entry.name


def test_building_paper_exp1_imports_none_of_the_heavy_libraries_nor_numba():
    modules = _imported_after(
        f"import pathbench; pathbench.get_registry({str(ROOT)!r}).load_problem('paper-exp1')"
    )
    assert _heavy(modules, (*HEAVY, "numba")) == []


def test_the_sweep_package_s_certify_is_the_function_whichever_is_imported_first():
    """The sweep package imports its submodules on first use; its ``certify`` (a function of
    the submodule ``certify``) stays the function once that submodule is imported."""
    import importlib

    from pathbench import get_registry

    module = get_registry(ROOT).entry("algorithm", "danger-sweep").factory.__module__
    package = sys.modules[module.rsplit(".", 1)[0]]
    assert callable(package.hv_upper_bound)  # imports the submodule certify
    submodule = importlib.import_module(f"{package.__name__}.certify")
    assert package.certify is submodule.certify and inspect.isfunction(package.certify)
