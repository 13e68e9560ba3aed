"""Time of ``build_report`` after imports on a study's store, and the share of it in figures.

    python benchmarks/bench_report.py [RESULTS_DIR] [--repeats 3]

Without RESULTS_DIR the smoke study is run into a temporary folder first
(seconds); for the paper study's figure, run ``pathbench run studies/paper.toml
--runs 5 --out /tmp/paper`` and pass ``/tmp/paper``. Each repeat builds the
whole report and then the same report without figures (the peer), one after
the other, so that the load of the machine weighs on both alike; the medians
and their ratio are printed with the load average.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def measure(results_dir: Path, repeats: int = 3) -> dict[str, float]:
    from pathbench.report import build_report, figures
    from pathbench.study import load_results

    results = load_results(results_dir)
    spent_in_figures = []
    original = figures.save_figure

    def timed(fig, folder, name):
        start = time.perf_counter()
        try:
            return original(fig, folder, name)
        finally:
            spent_in_figures[-1] += time.perf_counter() - start

    whole, tables_only = [], []
    with tempfile.TemporaryDirectory() as out:
        figures.save_figure = timed
        try:
            for i in range(repeats):
                spent_in_figures.append(0.0)
                start = time.perf_counter()
                report = build_report(results, Path(out) / f"all-{i}")
                whole.append(time.perf_counter() - start)
                start = time.perf_counter()
                build_report(results, Path(out) / f"tables-{i}", figures=False)
                tables_only.append(time.perf_counter() - start)
        finally:
            figures.save_figure = original
    return {
        "figures": len(report.figures),
        "tables": len(report.tables),
        "whole_s": statistics.median(whole),
        "tables_only_s": statistics.median(tables_only),
        "writing_figures_s": statistics.median(spent_in_figures),
        "ratio_whole_to_tables_only": statistics.median(whole) / statistics.median(tables_only),
        "load_average_1min": os.getloadavg()[0],
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results_dir", nargs="?", type=Path, default=None)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    folder = args.results_dir
    if folder is None:
        from pathbench.study import run_study

        folder = Path(tempfile.mkdtemp()) / "smoke"
        run_study(ROOT / "studies" / "smoke.toml", out=folder, workers=2, quiet=True,
                  workspace=ROOT)
    numbers = measure(folder, args.repeats)
    print(f"report of {folder}: {numbers['figures']} figures, {numbers['tables']} tables")
    print(f"  whole report {numbers['whole_s']:.2f} s (median of {args.repeats}), of which "
          f"{numbers['writing_figures_s']:.2f} s writing figures; without figures "
          f"{numbers['tables_only_s']:.2f} s; ratio {numbers['ratio_whole_to_tables_only']:.2f}")
    print(f"  load average (1 min): {numbers['load_average_1min']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
