"""The core names no plugin and no concept of a problem domain (docstrings and comments aside)."""

import ast
import re
from pathlib import Path

import pytest

CORE = Path(__file__).resolve().parents[1] / "src" / "pathbench"

#: Fragments of plugin names, of their suites and file formats, and of the path domain.
FORBIDDEN = (
    "lattice",
    "sweep",
    "danger",
    "ompl",
    "mpso",
    "path_planning",
    "path-planning",
    "path planning",
    "waypoint",
    "obstacle",
    "robot",
    "pathbench-v",
    ".scen",
    ".map",
    ".yaml",
    ".yml",
)


#: Each fragment at the start of a word (``lattice_front``, ``waypoints``, not ``incomplete``);
#: a file suffix also at its end (``.map``, not ``.mapping``).
PATTERNS = {
    f: re.compile(r"(?<![a-z0-9])" + re.escape(f) + (r"(?![a-z0-9])" if f[0] == "." else ""))
    for f in FORBIDDEN
}


def _docstrings(tree: ast.AST) -> set[int]:
    """The ids of the string constants that are docstrings (of the module, classes, functions)."""
    ids = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                ids.add(id(body[0].value))
    return ids


def _words(tree: ast.AST):
    """``(line, text)`` of every string constant (docstrings aside) and every name in code."""
    docstrings = _docstrings(tree)
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            if id(node) not in docstrings:
                yield node.lineno, node.value
        elif isinstance(node, ast.Name):
            yield node.lineno, node.id
        elif isinstance(node, ast.Attribute):
            yield node.lineno, node.attr
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            yield node.lineno, node.name
        elif isinstance(node, ast.arg):
            yield node.lineno, node.arg
        elif isinstance(node, ast.alias):
            yield node.lineno, node.name
        elif isinstance(node, ast.keyword) and node.arg:
            yield node.value.lineno, node.arg
        elif isinstance(node, ast.ImportFrom) and node.module:
            yield node.lineno, node.module


def domain_words(source: str) -> list[tuple[int, str, str]]:
    """``(line, forbidden fragment, text)`` of each name or string in ``source``'s code that
    holds a forbidden fragment."""
    return [
        (line, fragment, text)
        for line, text in _words(ast.parse(source))
        for fragment, pattern in PATTERNS.items()
        if pattern.search(text.lower())
    ]


@pytest.mark.parametrize("path", sorted(CORE.rglob("*.py")), ids=lambda p: str(p.relative_to(CORE)))
def test_the_core_names_no_plugin_and_no_domain(path):
    found = domain_words(path.read_text(encoding="utf-8"))
    assert not found, "\n".join(f"{path.name}:{line}: {f!r} in {t!r}" for line, f, t in found)


def test_the_check_finds_a_plugin_or_a_file_suffix_put_back():
    assert domain_words('PROVIDER = "danger-sweep"\n')
    assert domain_words('if path.suffix in (".toml", ".scen"):\n    pass\n')
    assert domain_words("def f():\n    return lattice_front\n")
    assert not domain_words('def f():\n    """Such as the danger-sweep front of .scen files."""\n')
    assert not domain_words("incomplete = as_completed(mapping)\n")
