"""Put a cmop study's report into the docs: ``docs/cmop-report.md`` and ``docs/cmop-report/``.

``python tools/cmop/docs_report.py RESULTS_DIR tools/cmop/report-summary.md`` writes the page as the
summary (hand-written), the table of mean HV ratios with the check that no run's
hypervolume exceeds its reference front's (recomputed here from the stored fronts, not read
from the report), then ``RESULTS_DIR/report/report.md``, its headings one level down, with
the fronts figures, the hypervolume box plots and the critical-difference diagrams copied
next to the page and every other figure, SVG and table link left in the results folder.
"""

from __future__ import annotations

import re
import shutil
import sqlite3
import sys
from pathlib import Path

import numpy as np
from pathbench_plugins.problems.cmop import load_suite

from pathbench.indicators import hypervolume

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


def hv_ratios(store: Path) -> dict[tuple[str, str], list[float]]:
    """(problem, algorithm) -> the HV ratio of each successful run, recomputed from its stored
    front, the suite's front and the member's reference point."""
    members = {m.name: m for m in load_suite("cmop-v1").problems}
    db = sqlite3.connect(f"file:{store}?mode=ro", uri=True)
    runs = db.execute("SELECT problem, algorithm, run FROM runs WHERE status = 'ok'").fetchall()
    out: dict[tuple[str, str], list[float]] = {}
    for problem, algorithm, run in runs:
        F = np.asarray(
            db.execute(
                "SELECT f1, f2 FROM fronts WHERE problem = ? AND algorithm = ? AND run = ?",
                (problem, algorithm, run),
            ).fetchall(),
            dtype=float,
        ).reshape(-1, 2)
        member = members[problem]
        ratio = hypervolume(F, member.hv_ref) / member.reference()["hv"]
        out.setdefault((problem, algorithm), []).append(ratio)
    return out


def best_subset_ratio(F: np.ndarray, ref, k: int) -> float:
    """The largest share of the hypervolume of the front ``F`` (sorted by f1) that ``k`` of
    its points hold: dynamic programming over the leftmost chosen point, exact for 2-D."""
    r = np.asarray(ref, dtype=float)
    best = (r[0] - F[:, 0]) * (r[1] - F[:, 1])  # one point: i alone
    for _ in range(k - 1):
        nxt = np.full_like(best, -np.inf)
        for i in range(len(F) - 1):
            j = slice(i + 1, None)
            nxt[i] = np.max((F[j, 0] - F[i, 0]) * (r[1] - F[i, 1]) + best[j])
        best = np.maximum(best, nxt)
    return float(best.max() / hypervolume(F, r))


def ratio_table(ratios: dict[tuple[str, str], list[float]], archive: int = 8) -> str:
    """Markdown: the mean HV ratio per problem and algorithm (best in bold), the largest
    ratio that ``archive`` points of the front reach, each problem's largest ratio of any run,
    and the check that none exceeds 1."""
    members = {m.name: m for m in load_suite("cmop-v1").problems}
    problems = list(dict.fromkeys(p for p, _ in ratios))
    algorithms = list(dict.fromkeys(a for _, a in ratios))
    lines = [
        "| problem | "
        + " | ".join(algorithms)
        + f" | {archive} front points at most | largest of any run |",
        "|---|" + "---|" * (len(algorithms) + 2),
    ]
    for p in problems:
        means = [float(np.mean(ratios[p, a])) for a in algorithms]
        best = max(means)
        cells = [f"**{m:.3f}**" if m == best else f"{m:.3f}" for m in means]
        top = max(max(ratios[p, a]) for a in algorithms)
        F, ref = members[p].reference()["F"], members[p].hv_ref
        cap = best_subset_ratio(F, ref, archive)
        lines.append(f"| {p} | " + " | ".join(cells) + f" | {cap:.3f} | {top:.4f} |")
    means = [float(np.mean([np.mean(ratios[p, a]) for p in problems])) for a in algorithms]
    cells = [f"**{m:.3f}**" if m == max(means) else f"{m:.3f}" for m in means]
    lines.append("| all | " + " | ".join(cells) + " | | |")
    top = max((max(v), p, a) for (p, a), v in ratios.items())
    verdict = "no run exceeds its reference front" if top[0] <= 1 else "**a run exceeds its front**"
    runs = sum(len(v) for v in ratios.values())
    lines += [
        "",
        f"Largest HV ratio of any of the {runs} runs: {top[0]:.4f} ({top[2]} on {top[1]}): "
        f"{verdict}.",
    ]
    return "\n".join(lines) + "\n"


def main(results: Path, summary: Path) -> None:
    report = (results / "report" / "report.md").read_text(encoding="utf-8")
    table = ratio_table(hv_ratios(results / "results.sqlite"))
    body, kept = convert(report, str(results))
    if FIGURES.exists():
        shutil.rmtree(FIGURES)
    FIGURES.mkdir(parents=True)
    for name in kept:
        shutil.copy2(results / "report" / "figures" / name, FIGURES / name)
    head = summary.read_text(encoding="utf-8").rstrip().replace("{{ratios}}", table.rstrip())
    PAGE.write_text(head + "\n\n" + body, encoding="utf-8")
    print(f"wrote {PAGE.relative_to(ROOT)} and {len(kept)} figures in {FIGURES.relative_to(ROOT)}")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
