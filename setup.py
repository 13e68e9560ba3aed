"""Which packages pathbench installs, and from which folders.

The framework is ``src/pathbench``. Each built-in plugin is an entry point of
``pyproject.toml`` whose value is ``pathbench_plugins.<folder>.<name>``; it is
installed from the folder ``<folder>/<name>`` of this repository (with its
subpackages and every data file in it, such as scenario TOML files), so the
top-level ``problems/`` and ``algorithms/`` folders stay the plugins' source
and an editable install runs them in place. Everything else is in
``pyproject.toml``.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

from setuptools import find_packages, setup

ROOT = Path(__file__).resolve().parent
PREFIX = "pathbench_plugins"
SKIPPED_SUFFIXES = (".py", ".pyc", ".pyo")


def builtin_plugins() -> dict[str, str]:
    """``{package: folder}`` of every entry point under ``pathbench_plugins``."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    plugins = {}
    for group, entries in project.get("entry-points", {}).items():
        for name, value in entries.items():
            module = value.split(":")[0].strip()
            if not module.startswith(PREFIX + "."):
                continue
            folder = module[len(PREFIX) + 1 :].replace(".", "/")
            if not (ROOT / folder / "__init__.py").is_file():
                raise SystemExit(
                    f"pyproject.toml: [project.entry-points.{group!r}] {name} = {value!r}: "
                    f"no package at {folder}/ (a folder with __init__.py)"
                )
            plugins[module] = folder
    return plugins


def data_files(folder: Path) -> list[str]:
    """Every file under ``folder`` that is not Python source or bytecode, relative to it."""
    return sorted(
        str(path.relative_to(folder))
        for path in folder.rglob("*")
        if path.is_file()
        and path.suffix not in SKIPPED_SUFFIXES
        and "__pycache__" not in path.parts
    )


packages = find_packages("src")
package_dir = {"": "src"}
package_data = {"pathbench": ["py.typed"]}
for module, folder in builtin_plugins().items():
    for sub in ["", *find_packages(folder)]:
        name = f"{module}.{sub}" if sub else module
        path = f"{folder}/{sub.replace('.', '/')}" if sub else folder
        packages.append(name)
        package_dir[name] = path
    # Data files of subpackages are listed from the plugin's root as well; setuptools
    # keeps each file once.
    package_data[module] = data_files(ROOT / folder)

setup(packages=packages, package_dir=package_dir, package_data=package_data)
