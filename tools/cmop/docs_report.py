"""Put a cmop study's report into the docs: ``docs/cmop-report.md`` and ``docs/cmop-report/``.

``python tools/cmop/docs_report.py RESULTS_DIR SUMMARY.md`` writes the page as the
summary (hand-written) followed by ``RESULTS_DIR/report/report.md``, its headings one level
down, with the fronts figures, the hypervolume box plots and the critical-difference diagrams
copied next to the page and every other figure, SVG and table link left in the results folder.
"""

from __future__ import annotations

import re
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "cmop-report.md"
FIGURES = ROOT / "docs" / "cmop-report"
COPIED = re.compile(r"-(fronts|hypervolume|cd)\.png$")
IMAGE = re.compile(r"^!\[(?P<alt>[^\]]*)\]\(figures/(?P<name>[^)]+)\)$")


def convert(report: str, results: str) -> tuple[str, list[str]]:
    """The report's Markdown for the docs page and the figures it keeps."""
    lines, kept = [], []
    for line in report.splitlines():
        if line.startswith("#"):
            line = "#" + line
        if line.startswith("Files: ["):
            continue
        line = re.sub(r" \(\[SVG\]\(figures/[^)]+\)\)", "", line)
        image = IMAGE.match(line)
        if image:
            name = image["name"]
            if COPIED.search(name):
                kept.append(name)
                line = f"![{image['alt']}](cmop-report/{name})"
            else:
                line = f"(figure `{name}` not copied here: `pathbench report {results}` makes it)"
        lines.append(line)
    return "\n".join(lines) + "\n", kept


def main(results: Path, summary: Path) -> None:
    report = (results / "report" / "report.md").read_text(encoding="utf-8")
    body, kept = convert(report, str(results))
    if FIGURES.exists():
        shutil.rmtree(FIGURES)
    FIGURES.mkdir(parents=True)
    for name in kept:
        shutil.copy2(results / "report" / "figures" / name, FIGURES / name)
    PAGE.write_text(summary.read_text(encoding="utf-8").rstrip() + "\n\n" + body, "utf-8")
    print(f"wrote {PAGE.relative_to(ROOT)} and {len(kept)} figures in {FIGURES.relative_to(ROOT)}")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
