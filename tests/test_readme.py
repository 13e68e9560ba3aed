"""The README's and the plugin guide's examples work as written."""

from __future__ import annotations

import re
from pathlib import Path

from pathbench.registry import discover
from pathbench.testing import check_algorithm, check_algorithm_entry, check_algorithm_parameters

README = Path(__file__).resolve().parents[1] / "README.md"
PLUGINS = README.parent / "docs" / "plugins.md"


def code_blocks(language: str, page: Path = README) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", page.read_text(), flags=re.S)


def test_the_readme_opens_with_the_two_commands():
    """The first two code blocks install and run the paper study, then install and test."""
    first, second = code_blocks("bash")[:2]
    assert "pip install ." in first and "pathbench run studies/paper.toml" in first
    assert "pathbench report" in first
    assert 'pip install ".[test]"' in second and "python -m pytest" in second
    ci = (README.parent / ".ci" / "run").read_text()
    assert ".venv/bin/python -m pytest" in ci and 'pip install --quiet ".[test]"' in ci


def test_the_plugin_example_passes_the_conformance_suite(tmp_path):
    """The algorithm plugin shown in docs/plugins.md is found by name and conforms."""
    (example,) = [b for b in code_blocks("python", PLUGINS) if b.startswith("# algorithms/")]
    (tmp_path / "pyproject.toml").write_text("[project]\nname = 'mine'\n[tool.pathbench]\n")
    (tmp_path / "algorithms").mkdir()
    (tmp_path / "algorithms" / "random_search.py").write_text(example)
    (tmp_path / "problems").symlink_to(README.parent / "problems", target_is_directory=True)
    registry = discover(tmp_path, entry_points=False)
    check_algorithm_entry(registry.entry("algorithm", "random-search"))
    check_algorithm_parameters(registry.entry("algorithm", "random-search"))
    check_algorithm(registry.load_algorithm("random-search"), registry.load_problem("paper-exp1"))
