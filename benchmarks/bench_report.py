"""Time of ``build_report`` after imports on a study's store, and the share of it in figures.

    python benchmarks/bench_report.py [RESULTS_DIR] [--repeats 3]

Without RESULTS_DIR the smoke study is run into a temporary folder first
(seconds); for the paper study's figure, run ``pathbench run studies/paper.toml
--runs 5 --out /tmp/paper`` and pass ``/tmp/paper``. Each repeat builds the
whole report and then the same report without figures (the peer), one after
the other, so that the load of the machine weighs on both alike; the medians
and their ratio are printed with the load average. Beside the wall time, the
CPU time of each build (this process's and that of the processes it forked to
write figures) is printed: on a loaded machine it is the number to read.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]


def cpu_time() -> float:
    """CPU seconds of this process and of its children that have been waited for."""
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + children.ru_utime + children.ru_stime


def measure(results_dir: Path, repeats: int = 3) -> dict[str, float]:
    from pathbench.report import build_report
    from pathbench.study import load_results

    results = load_results(results_dir)
    cases: dict[str, dict[str, Any]] = {
        "whole": {},
        "whole_one_process": {"workers": 1},
        "tables_only": {"figures": False},
    }
    times: dict[str, list[float]] = {case: [] for case in cases}
    cpu: dict[str, list[float]] = {case: [] for case in cases}
    with tempfile.TemporaryDirectory() as out:
        for i in range(repeats):
            for case, options in cases.items():
                start, start_cpu = time.perf_counter(), cpu_time()
                report = build_report(results, Path(out) / f"{case}-{i}", **options)
                times[case].append(time.perf_counter() - start)
                cpu[case].append(cpu_time() - start_cpu)
                if case == "whole":
                    n_figures, n_tables = len(report.figures), len(report.tables)
    medians = {case: statistics.median(values) for case, values in times.items()}
    cpu_medians = {case: statistics.median(values) for case, values in cpu.items()}
    return {
        "figures": n_figures,
        "tables": n_tables,
        **{f"{case}_s": value for case, value in medians.items()},
        **{f"{case}_cpu_s": value for case, value in cpu_medians.items()},
        "figures_share_one_process": 1 - medians["tables_only"] / medians["whole_one_process"],
        "ratio_whole_to_one_process": medians["whole"] / medians["whole_one_process"],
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
        run_study(
            ROOT / "studies" / "smoke.toml", out=folder, workers=2, quiet=True, workspace=ROOT
        )
    numbers = measure(folder, args.repeats)
    print(
        f"report of {folder}: {numbers['figures']} figures, {numbers['tables']} tables "
        f"(medians of {args.repeats})"
    )
    print(
        f"  whole report {numbers['whole_s']:.2f} s; in one process "
        f"{numbers['whole_one_process_s']:.2f} s (ratio "
        f"{numbers['ratio_whole_to_one_process']:.2f}); without figures "
        f"{numbers['tables_only_s']:.2f} s, so figures are "
        f"{100 * numbers['figures_share_one_process']:.0f} % of the one-process time"
    )
    print(
        f"  CPU time (with children): whole report {numbers['whole_cpu_s']:.2f} s; in one "
        f"process {numbers['whole_one_process_cpu_s']:.2f} s; without figures "
        f"{numbers['tables_only_cpu_s']:.2f} s"
    )
    print(f"  load average (1 min): {numbers['load_average_1min']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
