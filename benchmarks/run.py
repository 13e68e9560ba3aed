"""Run the benchmark suite and write its results as one Markdown file.

    python benchmarks/run.py [--quick] [--out benchmarks/results.md]

Sections: the machine and versions; evaluation throughput against per-path
shapely (bench_evaluate); waypoint evaluation on the paper's scenarios and a
city map against per-path shapely (bench_world); the compiled kernels against their NumPy
references (bench_kernels); the adapter, archive upkeep and per-job costs
against their peers (bench_overheads); MPSO against NSGA-II at equal evaluations
(bench_mpso); the paper study with 1 and 2 workers (``pathbench run`` as a
subprocess); evaluation cost and set-up against obstacles and lines
(bench_scaling); the lattice solver against its levels (bench_lattice);
indicators and statistics of a synthetic study (bench_indicators). A section
whose module is missing or fails is reported as such and the others still
run. Ratios are taken against a peer measured in the same run; the load
average (``os.getloadavg``, what ``uptime`` prints) is recorded at the start,
after every section and around every study run, since other processes on the
machine shift absolute times.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import importlib.util
import os
import platform
import subprocess
import sys
import tempfile
import time
import traceback
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
STUDY = ROOT / "studies" / "paper.toml"
MPSO_TARGET = 0.25
OBSTACLE_TARGET = 1.2


def load_bench(name: str):
    """A benchmark module of this folder, imported by path (None when the file is missing)."""
    path = HERE / f"{name}.py"
    if not path.exists():
        return None
    spec = importlib.util.spec_from_file_location(f"_pathbench_benchmarks_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# -- the machine ---------------------------------------------------------------


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _memory_gb() -> str:
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal:"):
                return f"{int(line.split()[1]) / 2**20:.1f} GB"
    except OSError:
        pass
    return "unknown"


def _version(package: str) -> str:
    try:
        return importlib.metadata.version(package)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def load_average() -> str:
    """The load averages over 1, 5 and 15 minutes, as ``uptime`` prints them."""
    try:
        return "{:.2f} {:.2f} {:.2f}".format(*os.getloadavg())
    except OSError:
        return "unknown"


def machine_section() -> str:
    load = load_average()
    rows = [
        ("CPU", _cpu_model()),
        ("cores", str(os.cpu_count())),
        ("memory", _memory_gb()),
        ("load average at start (1, 5, 15 min)", load),
        ("OS", platform.platform()),
        ("python", platform.python_version()),
    ] + [
        (p, _version(p))
        for p in ("numpy", "pymoo", "pathbench", "shapely", "moocore", "scipy", "numba")
    ]
    lines = ["## Machine and versions", "", "| | |", "|---|---|"]
    lines += [f"| {k} | {v} |" for k, v in rows]
    return "\n".join(lines)


# -- sections --------------------------------------------------------------------


def evaluation_section(quick: bool) -> str:
    bench = load_bench("bench_evaluate")
    if bench is None:
        return "## Evaluation throughput\n\nnot measured: benchmarks/bench_evaluate.py is missing"
    result = bench.measure(batch_sizes=(50, 100_000), reference_paths=500 if quick else 2_000)
    return "## Evaluation throughput\n\n" + bench.markdown(result)


def world_section(quick: bool) -> str:
    bench = load_bench("bench_world")
    if bench is None:
        return "## Waypoint evaluation\n\nnot measured: benchmarks/bench_world.py is missing"
    result = bench.measure(reference_paths=100 if quick else 300, repeats=3 if quick else 5)
    return "## Waypoint evaluation\n\n" + bench.markdown(result)


def mpso_section(quick: bool) -> str:
    bench = load_bench("bench_mpso")
    if bench is None:
        return "## MPSO against NSGA-II\n\nnot measured: benchmarks/bench_mpso.py is missing"
    out = bench.compare(repeats=3 if quick else 5)
    met = "met" if out["ratio"] <= MPSO_TARGET else "not met"
    return "\n".join(
        [
            "## MPSO against NSGA-II at equal evaluations",
            "",
            f"{out['scenario']}, MPSO with {out['generations']} generations, "
            f"NSGA-II (population 50) with as many evaluations; medians of "
            f"{out['repeats']} alternating runs.",
            "",
            "| algorithm | median time | evaluations per run |",
            "|---|---:|---|",
            f"| MPSO | {out['mpso_median']:.3f} s | "
            f"{', '.join(map(str, out['mpso_evaluations']))} |",
            f"| NSGA-II (pymoo) | {out['nsga2_median']:.3f} s | "
            f"{', '.join(map(str, out['nsga2_evaluations']))} |",
            "",
            f"Ratio MPSO / NSGA-II = **{out['ratio']:.3f}** (target <= {MPSO_TARGET}: {met}).",
        ]
    )


def _pathbench_command() -> list[str]:
    script = Path(sys.executable).with_name("pathbench")
    return [str(script)] if script.exists() else [sys.executable, "-m", "pathbench.cli"]


def study_section(quick: bool) -> str:
    title = "## The paper study with 1 and 2 workers"
    if not STUDY.exists():
        return f"{title}\n\nnot measured: {STUDY.relative_to(ROOT)} is missing"
    extra = ["--runs", "3"] if quick else []
    rows = []
    loads = {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory(prefix="pathbench-study-") as tmp:
            command = _pathbench_command() + [
                "run",
                str(STUDY),
                "--out",
                str(Path(tmp) / "out"),
                "--workers",
                str(workers),
                "--quiet",
                *extra,
            ]
            load_before = load_average()
            start = time.perf_counter()
            done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
            seconds = time.perf_counter() - start
            loads[workers] = (load_before, load_average())
        if done.returncode != 0:
            tail = (done.stderr or done.stdout).strip().splitlines()[-5:]
            rows.append(f"| {workers} | failed (exit {done.returncode}): {' / '.join(tail)} | | |")
            continue
        rows.append((workers, seconds))
    timed = {r[0]: r[1] for r in rows if isinstance(r, tuple)}
    lines = [
        title,
        "",
        f"`pathbench run studies/paper.toml --workers N{' --runs 3' if quick else ''}`, wall time "
        "of the whole command (one measurement each).",
        "",
        "| workers | wall time | speed-up over 1 worker | load average before, after |",
        "|---:|---:|---:|---|",
    ]
    for row in rows:
        if isinstance(row, str):
            lines.append(row)
        else:
            workers, seconds = row
            speedup = f"{timed[1] / seconds:.2f}x" if 1 in timed else "n/a"
            before, after = loads[workers]
            lines.append(f"| {workers} | {seconds:.1f} s | {speedup} | {before}; {after} |")
    return "\n".join(lines)


def scaling_section(quick: bool) -> str:
    bench = load_bench("bench_scaling")
    result = bench.measure(batch=2_000 if quick else 10_000, repeats=3 if quick else 7)
    ratio = result["obstacles"][max(result["obstacles"])]["eval_ratio"]
    met = "met" if ratio <= OBSTACLE_TARGET else "not met"
    return "\n".join(
        [
            "## Scaling with obstacles and lines",
            "",
            bench.markdown(result),
            "",
            f"Evaluation cost at {max(result['obstacles'])} obstacles = **{ratio:.2f}x** "
            f"the cost at {min(result['obstacles'])} (target <= {OBSTACLE_TARGET}x: {met}).",
        ]
    )


def lattice_section(quick: bool) -> str:
    bench = load_bench("bench_lattice")
    repeats = 1 if quick else 3
    return "## Lattice solver\n\n" + bench.markdown(bench.measure(repeats=repeats), repeats)


def indicators_section(quick: bool) -> str:
    bench = load_bench("bench_indicators")
    if bench is None:
        return "## Indicators\n\nnot measured: benchmarks/bench_indicators.py is missing"
    bench.run_benchmark(1)  # warm imports and caches
    seconds = min(bench.run_benchmark(seed) for seed in range(1 if quick else 3))
    runs = len(bench.ALGORITHMS) * len(bench.PROBLEMS) * bench.RUNS
    return (
        "## Indicators and statistics\n\n"
        f"Every indicator and statistic of a synthetic study of {runs} fronts "
        f"({len(bench.ALGORITHMS)} algorithms x {len(bench.PROBLEMS)} problems "
        f"x {bench.RUNS} runs): "
        f"**{seconds:.3f} s**{' (best of 3)' if not quick else ''}."
    )


def kernels_section(quick: bool) -> str:
    bench = load_bench("bench_kernels")
    if bench is None:
        return "## Compiled kernels\n\nnot measured: benchmarks/bench_kernels.py is missing"
    return "## Compiled kernels against the NumPy reference\n\n" + bench.markdown(
        bench.measure(quick)
    )


def overheads_section(quick: bool) -> str:
    bench = load_bench("bench_overheads")
    if bench is None:
        return "## Overheads\n\nnot measured: benchmarks/bench_overheads.py is missing"
    return "## The framework's overheads\n\n" + bench.markdown(bench.measure(quick))


SECTIONS = (
    ("evaluation", evaluation_section),
    ("world", world_section),
    ("kernels", kernels_section),
    ("overheads", overheads_section),
    ("mpso", mpso_section),
    ("study", study_section),
    ("scaling", scaling_section),
    ("lattice", lattice_section),
    ("indicators", indicators_section),
)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--quick", action="store_true", help="fewer repeats; the study with --runs 3"
    )
    parser.add_argument(
        "--out", type=Path, default=HERE / "results.md", help="Markdown file to write"
    )
    parser.add_argument(
        "--only", nargs="+", choices=[name for name, _ in SECTIONS], help="run only these sections"
    )
    args = parser.parse_args(argv)
    os.environ.setdefault("PATHBENCH_WORKSPACE", str(ROOT))

    started = time.strftime("%Y-%m-%d %H:%M:%S")
    parts = [
        "# pathbench benchmarks",
        "",
        f"`python benchmarks/run.py{' --quick' if args.quick else ''}`, started {started}.",
        "",
        machine_section(),
    ]
    failures = 0
    for name, section in SECTIONS:
        if args.only and name not in args.only:
            continue
        print(f"[{name}] ...", file=sys.stderr, flush=True)
        start = time.perf_counter()
        try:
            text = section(args.quick)
        except Exception as exc:  # one broken piece must not hide the others' numbers
            failures += 1
            last = traceback.format_exception_only(exc)[-1].strip()
            text = f"## {name}\n\nfailed: `{last}`"
        print(f"[{name}] {time.perf_counter() - start:.1f} s", file=sys.stderr, flush=True)
        load = f"Load average (1, 5, 15 min) after this section: {load_average()}."
        parts += ["", text, "", load]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(parts) + "\n", encoding="utf-8")
    print(f"wrote {args.out}", file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
