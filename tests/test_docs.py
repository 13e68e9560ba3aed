"""The documentation stands on its own: no reference leaves the repository, every relative
link resolves, and the values the docs state are the code's."""

from __future__ import annotations

import importlib
import inspect
import re
from pathlib import Path

import pytest

import pathbench

HERE = Path(__file__).resolve()
ROOT = HERE.parents[1]
DOCS = ROOT / "docs"
PAGES = sorted([ROOT / "README.md", *DOCS.glob("*.md")])

# Files that live outside the repository (the original specification, design and
# style notes), and ways of pointing outside it.
OUTSIDE = [
    re.compile(r"\b(?:MODEL|METRICS|MPSO|DESIGN|STYLE)\.md\b"),
    re.compile(r"\.\./shared\b"),
    re.compile(r"/work/"),
    re.compile(r"\bshared/(?:spec|maps|scenarios)\b"),
]
# Where code, tests, studies and benchmarks may name a document.
SOURCE_DIRS = ("src", "problems", "algorithms", "tests", "studies", "benchmarks")
SOURCE_SUFFIXES = (".py", ".md", ".toml")

_FENCE = re.compile(r"^(```|~~~).*?^\1", re.S | re.M)
_INLINE_CODE = re.compile(r"`[^`\n]*`")
_LINK = re.compile(r"!?\[[^\]\n]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
_REFERENCE = re.compile(r"^\s{0,3}\[[^\]\n]+\]:\s*<?(\S+?)>?(?:\s+\"[^\"]*\")?\s*$", re.M)
_HEADING = re.compile(r"^#{1,6}\s+(.+?)\s*#*\s*$", re.M)


def _prose(text: str) -> str:
    """Markdown without code blocks and inline code, where brackets are not links."""
    return _INLINE_CODE.sub("", _FENCE.sub("", text))


def links(text: str) -> list[str]:
    """The targets of the inline, image and reference links of a Markdown text."""
    prose = _prose(text)
    return _LINK.findall(prose) + _REFERENCE.findall(prose)


def anchors(text: str) -> set[str]:
    """GitHub's anchors of a Markdown text's headings (lower case, punctuation dropped)."""
    out = set()
    for heading in _HEADING.findall(_FENCE.sub("", text)):
        plain = re.sub(r"[`*_]", "", heading).strip().lower()
        out.add(re.sub(r"[^\w\- ]", "", plain).replace(" ", "-"))
    return out


def broken_links(page: Path, root: Path = ROOT) -> list[str]:
    """Why each relative link of ``page`` does not resolve to a file (or heading) in ``root``."""
    text = page.read_text(encoding="utf-8")
    reasons = []
    for target in links(text):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.I):  # http:, https:, mailto: ...
            if target.lower().startswith("file:"):
                reasons.append(f"{page.name}: {target}: a file URL points outside the repository")
            continue
        path_part, _, anchor = target.partition("#")
        if path_part.startswith("/"):
            reasons.append(f"{page.name}: {target}: an absolute path")
            continue
        resolved = (page.parent / path_part).resolve() if path_part else page.resolve()
        if not resolved.is_relative_to(root.resolve()):
            reasons.append(f"{page.name}: {target}: leaves the repository")
        elif not resolved.exists():
            reasons.append(f"{page.name}: {target}: no such file")
        elif anchor and resolved.suffix == ".md":
            if anchor not in anchors(resolved.read_text(encoding="utf-8")):
                reasons.append(f"{page.name}: {target}: no heading with anchor #{anchor}")
    return reasons


def outside_references(text: str) -> list[str]:
    """The strings of ``text`` that refer to files outside the repository."""
    return [m.group(0) for pattern in OUTSIDE for m in pattern.finditer(text)]


# -- the checks themselves -------------------------------------------------------


def test_docs_pages_exist():
    """The model, the algorithms and the metrics each have a page, and the index lists them."""
    index = (DOCS / "README.md").read_text(encoding="utf-8")
    for name in ("model.md", "mpso.md", "metrics.md"):
        assert (DOCS / name).is_file(), name
        assert f"]({name})" in index, f"docs/README.md does not link {name}"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_page_refers_to_nothing_outside_the_repository(page):
    """No README or docs page names a file that lives outside the repository."""
    assert outside_references(page.read_text(encoding="utf-8")) == []


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_resolve(page):
    """Every relative link of the README and the docs pages names an existing file (heading)."""
    assert broken_links(page) == []


def test_code_refers_to_docs_inside_the_repository():
    """Docstrings, comments, tests and studies name the docs pages, not the specification's
    files outside the repository (this file is left out: its checker test holds such names)."""
    found = []
    for folder in SOURCE_DIRS:
        for path in sorted((ROOT / folder).rglob("*")):
            if path.suffix not in SOURCE_SUFFIXES or not path.is_file() or path == HERE:
                continue
            text = path.read_text(encoding="utf-8", errors="replace")
            found += [f"{path.relative_to(ROOT)}: {m}" for m in OUTSIDE[0].findall(text)]
    assert found == []


def test_docs_paths_named_in_code_exist():
    """A ``docs/<page>.md`` named in code or tests is a page of docs/."""
    named = set()
    for folder in SOURCE_DIRS:
        for path in (ROOT / folder).rglob("*"):
            if path.suffix in SOURCE_SUFFIXES and path.is_file():
                text = path.read_text(encoding="utf-8", errors="replace")
                named |= set(re.findall(r"\bdocs/([\w.-]+\.md)\b", text))
    assert named, "no code names a docs page (the reference edits are missing)"
    assert sorted(n for n in named if not (DOCS / n).is_file()) == []


# -- the checkers catch what they are for --------------------------------------------


def test_checkers_catch_broken_and_outside_links(tmp_path):
    """A missing file, a missing heading, an absolute path and a link out of the tree are
    each reported; links inside code are not links."""
    (tmp_path / "other.md").write_text("# A heading, with punctuation\n", encoding="utf-8")
    page = tmp_path / "page.md"
    page.write_text(
        "[ok](other.md) [ok](other.md#a-heading-with-punctuation) [ok](#top) [web](https://x.org)\n"
        "# Top\n"
        "[gone](missing.md) [bad](other.md#nowhere) [abs](/etc/passwd) [up](../elsewhere.md)\n"
        "![img](missing.png)\n"
        "[ref]: gone-too.md\n"
        "`[code](not-a-link.md)`\n"
        "```\n[block](not-a-link-either.md)\n```\n",
        encoding="utf-8",
    )
    reasons = broken_links(page, root=tmp_path)
    assert [r.split(": ")[1] for r in reasons] == [
        "missing.md",
        "other.md#nowhere",
        "/etc/passwd",
        "../elsewhere.md",
        "missing.png",
        "gone-too.md",
    ]
    text = "see MODEL.md, ../shared/maps and /work/shared/spec; docs/model.md is fine"
    assert outside_references(text) == [
        "MODEL.md",
        "../shared",
        "/work/",
        "shared/maps",
        "shared/spec",
    ]


# -- the values the docs state are the code's ----------------------------------------


def _table_rows(text: str, header_start: str) -> list[list[str]]:
    """The body rows (cells stripped) of the Markdown table whose header starts as given."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(header_start))
    rows = []
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        rows.append([cell.strip() for cell in line.strip().strip("|").split("|")])
    return rows


def _numbers(cell: str) -> list[float]:
    return [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?", cell.replace("\u2212", "-"))]


def _names(cell: str) -> list[str]:
    return re.findall(r"`([a-z_][a-z0-9_]*)`", cell)


def test_model_defaults_table_matches_the_code():
    """docs/model.md's table of assumed defaults gives the scenario's default values."""
    problem = pathbench.load_problem("paper-exp1")
    scenario = importlib.import_module(type(problem).__module__.rpartition(".")[0] + ".scenario")
    expected = {**scenario.DEFAULTS, "waypoints": scenario.DEFAULT_WAYPOINTS}
    rows = _table_rows((DOCS / "model.md").read_text(encoding="utf-8"), "| parameter | default")
    seen = set()
    for row in rows:
        names, values = _names(row[0]), _numbers(row[1])
        assert names, row
        flat = []
        for name in names:
            value = expected[name]
            flat += list(value) if isinstance(value, tuple) else [value]
        assert values == [float(v) for v in flat], row
        seen |= set(names)
    assert seen == set(expected)


def test_mpso_parameter_table_matches_the_code():
    """docs/mpso.md's parameter table names every MPSO parameter with its default."""
    MPSO = pathbench.get_registry().entry("algorithm", "mpso").factory
    signature = inspect.signature(MPSO.__init__).parameters
    defaults = {n: p.default for n, p in signature.items() if n != "self"}
    rows = _table_rows((DOCS / "mpso.md").read_text(encoding="utf-8"), "| parameter |")
    seen = set()
    for row in rows:
        names, cell = _names(row[0]), row[2]
        assert names, row
        values = [defaults[n] for n in names]
        if all(isinstance(v, bool) for v in values):
            assert cell.split()[0] == ("on" if all(values) else "off"), row
        elif all(isinstance(v, str) for v in values):
            assert all(f"`{v}`" in cell for v in values), row
        elif all(isinstance(v, (int, float)) for v in values):
            assert _numbers(cell)[: len(values)] == [float(v) for v in values], row
        seen |= set(names)
    assert seen == set(defaults)
