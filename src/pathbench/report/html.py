"""``report.html``: the report as one self-contained page.

The page holds what ``report.md`` holds, in the same order: its text, every
table (sortable by a click on a column head, a few lines of inline
JavaScript) and every figure as inline SVG. It loads nothing: no external
script, style sheet, font or image, so it opens from disk with no server and
no network. A side bar links to each section, with the scenarios grouped by
their class when they have one. Links to the tables' CSV and LaTeX files are
relative, beside the page.

The text is the Markdown the report writes, turned into HTML by the small
converter below, which knows the constructs the report uses (headings,
lists, pipe tables, emphasis, strong text, links) and escapes the rest.
"""

from __future__ import annotations

import html
import re
from pathlib import Path

__all__ = ["write_html", "markdown_to_html"]

_STYLE = """
body{font-family:sans-serif;margin:0;display:flex;color:#222;line-height:1.4}
nav{position:sticky;top:0;height:100vh;overflow-y:auto;min-width:15em;max-width:18em;
background:#f4f4f4;padding:1em;box-sizing:border-box;font-size:90%}
nav ul{list-style:none;padding-left:.8em;margin:.2em 0}nav a{text-decoration:none;color:#0645ad}
main{padding:1em 2em;max-width:75em;overflow-x:auto}
table{border-collapse:collapse;margin:.5em 0;font-size:85%}
th,td{border:1px solid #ccc;padding:.2em .5em;text-align:right}
th{background:#eee;cursor:pointer;user-select:none}td.t,th.t{text-align:left}
th[data-order=asc]::after{content:" \\25B2"}th[data-order=desc]::after{content:" \\25BC"}
figure{margin:1em 0}figure svg{max-width:100%;height:auto}
figcaption{font-style:italic;font-size:90%}.note{font-size:90%;color:#444}
"""

# Sorts a table by the clicked column: numbers (the first number in a cell) as numbers,
# the rest as text; a dash (no value) sorts last either way.
_SCRIPT = """
document.querySelectorAll("table.sortable th").forEach(function(th){
 th.addEventListener("click",function(){
  var table=th.closest("table"),body=table.tBodies[0],i=th.cellIndex;
  var asc=th.getAttribute("data-order")!=="asc";
  table.querySelectorAll("th").forEach(function(h){h.removeAttribute("data-order");});
  th.setAttribute("data-order",asc?"asc":"desc");
  function key(row){var t=row.cells[i].textContent.trim();
   var m=t.replace(/\\u2212/g,"-").match(/^[^0-9.\\-]*(-?[0-9.]+(?:e[-+]?[0-9]+)?)/i);
   return {n:m?parseFloat(m[1]):NaN,t:t};}
  var rows=Array.from(body.rows);
  rows.sort(function(a,b){var x=key(a),y=key(b);
   if(isNaN(x.n)!==isNaN(y.n))return isNaN(x.n)?1:-1;
   var c=isNaN(x.n)?x.t.localeCompare(y.t):x.n-y.n;return asc?c:-c;});
  rows.forEach(function(r){body.appendChild(r);});
 });
});
"""

_INLINE = [
    (re.compile(r"\*\*(.+?)\*\*"), r"<strong>\1</strong>"),
    (re.compile(r"(?<![\w])_(.+?)_(?![\w])"), r"<em>\1</em>"),
    (re.compile(r"\[([^\]]+)\]\(([^)\s]+)\)"), r'<a href="\2">\1</a>'),
]


def _inline(text: str) -> str:
    out = html.escape(text, quote=False)
    for pattern, repl in _INLINE:
        out = pattern.sub(repl, out)
    return out


def anchor(text: str) -> str:
    """An id for a heading: lower-case letters, digits and dashes."""
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "section"


def _row_cells(line: str) -> list[str]:
    cells = re.split(r"(?<!\\)\|", line.strip().strip("|"))
    return [c.strip().replace("\\|", "|") for c in cells]


def _pipe_table(lines: list[str], table_id: str | None = None) -> str:
    head, body = _row_cells(lines[0]), [_row_cells(x) for x in lines[2:]]
    align = _row_cells(lines[1]) if len(lines) > 1 else []
    text = [not a.endswith(":") for a in align] + [True] * len(head)
    ident = f' id="{html.escape(table_id)}"' if table_id else ""
    parts = [f'<table class="sortable"{ident}><thead><tr>']
    parts += [
        f'<th class="{"t" if text[i] else "n"}">{_inline(c)}</th>' for i, c in enumerate(head)
    ]
    parts.append("</tr></thead><tbody>")
    for row in body:
        parts.append(
            "<tr>"
            + "".join(
                f'<td class="{"t" if i < len(text) and text[i] else "n"}">{_inline(c)}</td>'
                for i, c in enumerate(row)
            )
            + "</tr>"
        )
    parts.append("</tbody></table>")
    return "".join(parts)


def _unique(ident: str, used: dict[str, int] | None) -> str:
    """``ident``, suffixed with -2, -3, ... when ``used`` has seen it already."""
    if used is None:
        return ident
    used[ident] = used.get(ident, 0) + 1
    return ident if used[ident] == 1 else f"{ident}-{used[ident]}"


def markdown_to_html(
    lines: list[str], headings: list | None = None, used: dict[str, int] | None = None
) -> str:
    """The report's Markdown lines as HTML; each heading's (level, text, id) is appended
    to ``headings`` when given; ``used`` counts the ids given so far, to keep them
    unique on a page."""
    out, i = [], 0
    while i < len(lines):
        line = lines[i]
        if not line.strip():
            i += 1
            continue
        match = re.match(r"^(#{1,6}) (.*)$", line)
        if match:
            level, text = len(match.group(1)), match.group(2)
            ident = _unique(anchor(text), used)
            if headings is not None:
                headings.append((level, text, ident))
            out.append(f'<h{level} id="{ident}">{_inline(text)}</h{level}>')
            i += 1
        elif line.startswith("|"):
            block = []
            while i < len(lines) and lines[i].startswith("|"):
                block.append(lines[i])
                i += 1
            out.append(_pipe_table(block))
        elif line.startswith("- "):
            items = []
            while i < len(lines) and lines[i].startswith("- "):
                items.append(f"<li>{_inline(lines[i][2:])}</li>")
                i += 1
            out.append("<ul>" + "".join(items) + "</ul>")
        else:
            note = line.startswith("Files: ") or (
                line.startswith("_") and line.rstrip().endswith("_")
            )
            css = ' class="note"' if note else ""
            out.append(f"<p{css}>{_inline(line)}</p>")
            i += 1
    return "\n".join(out)


_METADATA = re.compile(r"<metadata>.*?</metadata>\s*", re.S)
_XML_HEAD = re.compile(r"^\s*(<\?xml[^>]*\?>\s*)?(<!DOCTYPE[^>]*>\s*)?", re.S)


def inline_svg(path: Path, prefix: str) -> str:
    """The SVG file's element, its ids prefixed so that figures on one page never clash, and
    without its metadata."""
    text = _XML_HEAD.sub("", path.read_text(encoding="utf-8"), count=1)
    text = _METADATA.sub("", text, count=1)  # the creator's name and web address
    text = re.sub(r'\bid="([^"]+)"', lambda m: f'id="{prefix}{m.group(1)}"', text)
    text = re.sub(r'(url\(#|href="#)([^")]+)', lambda m: f"{m.group(1)}{prefix}{m.group(2)}", text)
    return text


def _figure(name: str, caption: str, paths: dict, index: int) -> str:
    svg = inline_svg(Path(paths["svg"]), f"f{index}-")
    return (
        f'<figure id="figure-{html.escape(name)}">{svg}'
        f"<figcaption>{_inline(caption)}</figcaption></figure>"
    )


def _table(table, heading: str, ident: str) -> str:
    level = len(heading)
    title = f'<h{level} id="{ident}">{_inline(table.title)}</h{level}>'
    return (
        title + _pipe_table(table.markdown().splitlines(), f"table-{table.name}")
        if not table.display.empty
        else title + "<p><em>(no rows)</em></p>"
    )


def _nav(headings: list, sections: dict[str, str]) -> str:
    """Links to the level-2 sections; scenarios under their class when they have one."""
    parts, open_class = ["<nav><strong>Contents</strong><ul>"], None
    for level, text, ident in headings:
        if level != 2:
            continue
        cls = sections.get(text, "")
        if cls != open_class:
            if open_class:
                parts.append("</ul></li>")
            if cls:
                parts.append(f"<li>class {html.escape(cls)}<ul>")
            open_class = cls or None
        parts.append(f'<li><a href="#{ident}">{_inline(text)}</a></li>')
    if open_class:
        parts.append("</ul></li>")
    parts.append("</ul></nav>")
    return "".join(parts)


def write_html(
    items: list[tuple], path: Path, *, title: str, sections: dict[str, str] | None = None
) -> Path:
    """Write the page of the report's ``items`` (see the report writer) to ``path``."""
    path = Path(path)
    headings: list = []
    used: dict[str, int] = {}
    body, figures = [], 0
    for item in items:
        kind = item[0]
        if kind == "lines":
            body.append(markdown_to_html(item[1], headings, used))
        elif kind == "table":
            _, table, heading = item
            ident = _unique(anchor(table.title), used)
            body.append(_table(table, heading, ident))
            headings.append((len(heading), table.title, ident))
        elif kind == "figure":
            _, name, caption, paths = item
            body.append(_figure(name, caption, paths, figures))
            figures += 1
    page = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{html.escape(title)}</title>",
        f"<style>{_STYLE}</style></head><body>",
        _nav(headings, sections or {}),
        "<main>",
        *body,
        "</main>",
        f"<script>{_SCRIPT}</script>",
        "</body></html>",
    ]
    path.write_text("\n".join(page) + "\n", encoding="utf-8")
    return path
