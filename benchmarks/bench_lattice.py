"""Time, peak memory and hypervolume of the lattice solver against its number of levels.

For each paper scenario and each ``levels``, the median wall time of whole
runs (tables, sweep and the front's re-evaluation), the peak memory traced
in a separate run (numpy's buffers are traced by tracemalloc), the front's
size, the number of sweeps, and its hypervolume for the reference (200, 2).

    python benchmarks/bench_lattice.py [--quick]
"""

from __future__ import annotations

import argparse
import statistics
import tracemalloc
from pathlib import Path

import pathbench
from pathbench.indicators import hypervolume

ROOT = Path(__file__).resolve().parents[1]
LEVELS = (51, 101, 201, 401)
SCENARIOS = ("paper-exp1", "paper-exp2")
REF = (200.0, 2.0)


def measure(levels=LEVELS, scenarios=SCENARIOS, repeats: int = 3) -> dict:
    """``{scenario: {levels: {"seconds", "peak_mb", "front", "sweeps", "hv"}}}``."""
    registry = pathbench.get_registry(ROOT)
    out = {}
    for name in scenarios:
        problem = registry.load_problem(name)
        out[name] = {}
        for n in levels:
            solver = registry.load_algorithm("lattice", levels=n)
            runs = [solver.run(problem, seed=0) for _ in range(repeats)]
            tracemalloc.start()
            solver.run(problem, seed=0)
            _, peak = tracemalloc.get_traced_memory()
            tracemalloc.stop()
            result = runs[0]
            out[name][n] = {
                "seconds": statistics.median(r.wall_time for r in runs),
                "peak_mb": peak / 2**20,
                "front": len(result.F),
                "sweeps": result.info["sweeps"],
                "hv": hypervolume(result.F, REF),
            }
    return out


def markdown(result: dict, repeats: int | None = None) -> str:
    """The numbers of :func:`measure` as a Markdown table."""
    note = f" (median of {repeats})" if repeats else ""
    lines = [
        f"Lattice solver{note}; hypervolume for the reference {REF}",
        "",
        "| scenario | levels | time | peak memory | front points | sweeps | hypervolume |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for name, by_levels in result.items():
        for n, r in by_levels.items():
            lines.append(
                f"| {name} | {n} | {r['seconds']:.3f} s | {r['peak_mb']:.1f} MB | {r['front']} | "
                f"{r['sweeps']} | {r['hv']:.4f} |"
            )
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one timed run per case")
    args = parser.parse_args(argv)
    repeats = 1 if args.quick else 3
    print(markdown(measure(repeats=repeats), repeats))


if __name__ == "__main__":
    main()
