"""Time of ``build_report`` after imports on a study's store, and the share of it in figures.

    python benchmarks/bench_report.py [RESULTS_DIR] [--repeats 3]
    python benchmarks/bench_report.py --synthetic-suite [--repeats 1]

Without RESULTS_DIR the smoke study is run into a temporary folder first
(seconds); for the paper study's figure, run ``pathbench run studies/paper.toml
--runs 5 --out /tmp/paper`` and pass ``/tmp/paper``. Each repeat builds the
whole report and then the same report without figures (the peer), one after
the other, so that the load of the machine weighs on both alike; the medians
and their ratio are printed with the load average. Beside the wall time, the
CPU time of each build (this process's and that of the processes it forked to
write figures) is printed: on a loaded machine it is the number to read. The peak
resident memory of this process and of its largest child, and ``uptime``, are printed
after the builds.

``--synthetic-suite`` writes a store of the suite study's scale first (138 problems in
six classes, 11 algorithms, about 7,100 runs: 5 runs of 10 algorithms and 1 of a
deterministic one per problem; fronts of 1 to 12 points, 12 generations of history each,
CPU times recorded), through the study's own Store, as the report tests do
(``tests/report_stores.py``), and builds its report (class small multiples, the default at
that scale) and the same without figures.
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

ROOT = Path(__file__).resolve().parents[1]


def cpu_time() -> float:
    """CPU seconds of this process and of its children that have been waited for."""
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + children.ru_utime + children.ru_stime


SUITE_CLASSES = ("open", "maze", "rooms", "cluttered", "traps", "scattered")
SUITE_PROBLEMS = 138
SUITE_ALGORITHMS = 11
SUITE_RUNS = 5


def synthetic_suite_store(out: Path, seed: int = 0) -> Path:
    """A results store of the suite study's scale (see the module's docstring) in ``out``."""
    import numpy as np

    from pathbench import indicators
    from pathbench.study.jobs import Job, RunOutcome
    from pathbench.study.spec import AlgorithmEntry, ProblemEntry, StudySpec
    from pathbench.study.store import STORE_NAME, Store

    workspace = ROOT / "tests" / "plugins_for_tests" / "report_workspace"
    rng = np.random.default_rng(seed)
    ref = (200.0, 2.0)
    problems = [
        ProblemEntry(
            f"{SUITE_CLASSES[i % len(SUITE_CLASSES)]}-{i:03d}",
            "toy-map",
            {},
            problem_class=SUITE_CLASSES[i % len(SUITE_CLASSES)],
        )
        for i in range(SUITE_PROBLEMS)
    ]
    names = [f"algorithm-{k:02d}" for k in range(SUITE_ALGORITHMS)]
    algorithms = [AlgorithmEntry(a, a, {}, None) for a in names]
    spec = StudySpec(
        name="synthetic-suite",
        description="",
        runs=SUITE_RUNS,
        seed=1,
        indicators={"hv": {"ref": list(ref)}},
        reference_front=None,
        problems=problems,
        algorithms=algorithms,
    )
    out.mkdir(parents=True, exist_ok=True)
    with Store(out / STORE_NAME) as store:
        store.set_meta(
            spec=spec.normalised(), config_hash=spec.config_hash(), workspace=str(workspace)
        )
        for problem in problems:
            for k, algorithm in enumerate(algorithms):
                deterministic = k == len(algorithms) - 1
                for run in range(1 if deterministic else SUITE_RUNS):
                    n = int(rng.integers(1, 13))
                    F = np.column_stack(
                        [
                            np.sort(rng.uniform(100, 190, n)),
                            np.sort(rng.uniform(0.0, 1.9, n))[::-1],
                        ]
                    )
                    hv = indicators.hypervolume(F, ref)
                    cpu = float(rng.uniform(0.1, 0.3))
                    evals = int(rng.integers(500, 5000))
                    job = Job(
                        problem=problem.label,
                        problem_name=problem.name,
                        problem_overrides={},
                        algorithm=algorithm.label,
                        algorithm_name=algorithm.name,
                        algorithm_params={},
                        budget=None,
                        run=run,
                        seed=run,
                        hv_ref=ref,
                        config_hash=spec.config_hash(),
                    )
                    outcome = RunOutcome(
                        status="ok",
                        error=None,
                        wall_time=cpu,
                        n_evals=evals,
                        n_generations=12,
                        cpu_time=cpu,
                        cost_unit="paths" if k < 6 else "checks",
                        deterministic=deterministic,
                        values={
                            "hv": hv,
                            "spacing": indicators.spacing(F) if n >= 2 else float("nan"),
                            "front_size": float(n),
                        },
                        front_size=n,
                        X=rng.uniform(-50, 50, (n, 3)),
                        F=F,
                        history=[
                            {
                                "generation": g,
                                "n_evals": (g + 1) * evals // 12,
                                "cpu_time": cpu * (g + 1) / 12,
                                "hv": hv * (g + 1) / 12,
                                "front_size": n,
                                "info": {},
                            }
                            for g in range(12)
                        ],
                        versions={"python": "bench"},
                        finished_at="2011-01-01T00:00:00+00:00",
                    )
                    store.record(job, outcome, None)
    return out


def peak_memory_mb() -> tuple[float, float]:
    """Peak resident memory (MB) of this process and of its largest waited-for child."""
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    child = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    return own, child


def measure(results_dir: Path, repeats: int = 3, cases=None) -> dict[str, float]:
    from pathbench.report import build_report
    from pathbench.study import load_results

    workspace = None
    if (results_dir / ".synthetic-suite").exists():
        workspace = ROOT / "tests" / "plugins_for_tests" / "report_workspace"
    results = load_results(results_dir, workspace=workspace)
    cases = cases or {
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
    own, child = peak_memory_mb()
    numbers = {
        "figures": n_figures,
        "tables": n_tables,
        **{f"{case}_s": value for case, value in medians.items()},
        **{f"{case}_cpu_s": value for case, value in cpu_medians.items()},
        "load_average_1min": os.getloadavg()[0],
        "peak_mb": own,
        "peak_child_mb": child,
    }
    if "whole_one_process" in medians:
        numbers["figures_share_one_process"] = (
            1 - medians["tables_only"] / medians["whole_one_process"]
        )
        numbers["ratio_whole_to_one_process"] = medians["whole"] / medians["whole_one_process"]
    return numbers


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results_dir", nargs="?", type=Path, default=None)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument(
        "--synthetic-suite",
        action="store_true",
        help="write a store of the suite study's scale first and build its report",
    )
    args = parser.parse_args(argv)
    folder = args.results_dir
    if args.synthetic_suite:
        folder = Path(tempfile.mkdtemp()) / "synthetic-suite"
        start = time.perf_counter()
        synthetic_suite_store(folder)
        (folder / ".synthetic-suite").touch()
        print(f"wrote a synthetic suite store in {time.perf_counter() - start:.1f} s: {folder}")
        numbers = measure(folder, args.repeats, {"whole": {}, "tables_only": {"figures": False}})
        print(
            f"report of {folder}: {numbers['figures']} figures, {numbers['tables']} tables "
            f"(medians of {args.repeats})"
        )
        print(
            f"  whole report {numbers['whole_s']:.1f} s wall, {numbers['whole_cpu_s']:.1f} s "
            f"CPU (with children); without figures {numbers['tables_only_s']:.1f} s wall, "
            f"{numbers['tables_only_cpu_s']:.1f} s CPU"
        )
        _footer(numbers)
        return 0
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
    _footer(numbers)
    return 0


def _footer(numbers: dict[str, float]) -> None:
    import subprocess

    print(
        f"  peak resident memory: {numbers['peak_mb']:.0f} MB (this process), "
        f"{numbers['peak_child_mb']:.0f} MB (largest figure-writing child)"
    )
    print(f"  load average (1 min): {numbers['load_average_1min']:.2f}")
    uptime = subprocess.run(["uptime"], capture_output=True, text=True, check=False)
    print(f"  uptime: {uptime.stdout.strip()}")


if __name__ == "__main__":
    sys.exit(main())
