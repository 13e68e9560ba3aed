"""Writing a table as Markdown, CSV and LaTeX (booktabs).

A :class:`Table` carries two frames: ``data``, the numbers at full precision
(written to CSV, what a reader or a test recomputes), and ``display``, the
same rows as formatted text (written to Markdown and LaTeX). Missing values
show as an em dash.

The LaTeX emitter is a few lines of our own rather than
``DataFrame.to_latex``, which needs jinja2, a dependency pathbench does not
otherwise have.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["DASH", "Table", "fmt", "to_markdown", "to_latex", "latex_escape"]

DASH = "—"


def fmt(value, digits: int = 4) -> str:
    """A number as text with ``digits`` significant digits; NaN and None as an em dash."""
    if value is None:
        return DASH
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    try:
        number = float(value)
    except (TypeError, ValueError):
        return str(value)
    if math.isnan(number):
        return DASH
    if math.isinf(number):
        return "∞" if number > 0 else "−∞"
    if number == 0:
        return "0"
    if abs(number) >= 10**digits or abs(number) < 10 ** -(digits - 1):
        return f"{number:.{digits - 1}e}"
    return f"{number:.{digits}g}" if abs(number) >= 1 else f"{number:.{digits - 1}f}"


@dataclass
class Table:
    """A named table: numbers for CSV, text for Markdown and LaTeX."""

    name: str
    title: str
    data: pd.DataFrame
    display: pd.DataFrame
    note: str = ""
    #: Column groups as (title, number of columns), left to right; a grouped column's
    #: display name starts with "<title>: ", which LaTeX moves into the group header.
    groups: list[tuple[str, int]] | None = None
    files: dict[str, Path] = field(default_factory=dict)

    def write(self, folder: Path) -> dict[str, Path]:
        """Write ``<name>.csv`` and ``<name>.tex`` into ``folder``; return the paths."""
        folder.mkdir(parents=True, exist_ok=True)
        csv_path, tex_path = folder / f"{self.name}.csv", folder / f"{self.name}.tex"
        self.data.to_csv(csv_path, index=False, float_format="%.17g")
        tex_path.write_text(
            to_latex(self.display, caption=self.title, label=self.name, groups=self.groups)
        )
        self.files = {"csv": csv_path, "tex": tex_path}
        return self.files

    def markdown(self) -> str:
        return to_markdown(self.display)


def _cell(value) -> str:
    if isinstance(value, str):
        return value
    return fmt(value)


def to_markdown(frame: pd.DataFrame) -> str:
    """A pipe table; cells already formatted are kept, numbers are formatted."""
    if frame.empty:
        return "_(no rows)_"
    header = [str(c) for c in frame.columns]
    rows = [[_cell(v).replace("|", "\\|") for v in row] for row in frame.itertuples(index=False)]
    align = ["---" if frame[c].map(lambda v: isinstance(v, str)).all() else "---:" for c in frame]
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(align) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


_LATEX_SPECIAL = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
    DASH: "---",
    "±": r"$\pm$",
    "−": r"$-$",
    "≈": r"$\approx$",
    "∞": r"$\infty$",
    "→": r"$\rightarrow$",
}


def latex_escape(text: str) -> str:
    """``text`` with LaTeX's special characters and our symbols escaped."""
    return "".join(_LATEX_SPECIAL.get(ch, ch) for ch in str(text))


def to_latex(
    frame: pd.DataFrame,
    *,
    caption: str = "",
    label: str = "",
    groups: list[tuple[str, int]] | None = None,
) -> str:
    """A booktabs ``tabular`` (inside a ``table`` float when a caption is given).

    ``groups`` puts a header row of column groups, ``(title, span)`` from the
    left, above the column names, each titled group underlined with a
    ``cmidrule``; the ``"<title>: "`` prefix of a grouped column's name is dropped.
    """
    align = "".join("l" if frame[c].map(lambda v: isinstance(v, str)).all() else "r" for c in frame)
    lines = [rf"\begin{{tabular}}{{{align or 'l'}}}", r"\toprule"]
    names = [str(c) for c in frame.columns]
    if groups:
        if sum(span for _, span in groups) != len(names):
            raise ValueError(
                f"groups: spans add up to {sum(s for _, s in groups)}, "
                f"the table has {len(names)} columns"
            )
        cells, rules, start = [], [], 0
        for title, span in groups:
            cells.append(
                rf"\multicolumn{{{span}}}{{c}}{{{latex_escape(title)}}}"
                if title
                else " & ".join([""] * span)
            )
            if title:
                rules.append(rf"\cmidrule(lr){{{start + 1}-{start + span}}}")
                prefix = f"{title}: "
                names[start : start + span] = [
                    n[len(prefix) :] if n.startswith(prefix) else n
                    for n in names[start : start + span]
                ]
            start += span
        lines.append(" & ".join(cells) + r" \\")
        lines.append(" ".join(rules))
    lines.append(" & ".join(latex_escape(c) for c in names) + r" \\")
    lines.append(r"\midrule")
    for row in frame.itertuples(index=False):
        lines.append(" & ".join(latex_escape(_cell(v)) for v in row) + r" \\")
    lines += [r"\bottomrule", r"\end{tabular}"]
    body = "\n".join(lines)
    if not caption:
        return body + "\n"
    head = [r"\begin{table}[t]", r"\centering", rf"\caption{{{latex_escape(caption)}}}"]
    if label:
        head.append(rf"\label{{tab:{latex_escape(label)}}}")
    return "\n".join([*head, body, r"\end{table}"]) + "\n"
