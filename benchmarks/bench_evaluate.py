"""Evaluation throughput of the path problem: the vectorised model against plain per-path shapely.

Run ``python benchmarks/bench_evaluate.py`` to print a Markdown table;
:func:`measure` returns the same numbers as a dict for other benchmark suites.

The shapely baseline computes the same objectives one path at a time: the
length of the polyline, the danger degree from shapely's point-to-line
distances, and feasibility as "the polyline's interior meets no obstacle's
interior" (exact, so it is not the grid's cr, but it is the check the grid
stands in for).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import shapely

import pathbench

ROOT = Path(__file__).resolve().parents[1]


def shapely_evaluate(problem, X) -> np.ndarray:
    """(length, danger, feasible) per path, one shapely LineString at a time."""
    polygons = [shapely.Polygon(v) for v in problem.obstacles_world]
    sources = [shapely.Point(p) for p in problem.sources.positions]
    d_min, d_max = problem.sources.d_min, problem.sources.d_max
    out = np.empty((len(X), 3))
    for i, path in enumerate(problem.to_world(X)):
        line = shapely.LineString(path)
        danger = 0.0
        for j, source in enumerate(sources):
            d = line.distance(source)
            if d <= d_min[j]:
                f = 1.0
            elif d >= d_max[j]:
                f = 0.0
            else:
                f = float(np.exp(-problem.beta * (d - d_min[j]) / (d_max[j] - d_min[j])))
            danger = max(danger, f)
        feasible = not any(line.relate_pattern(poly, "T********") for poly in polygons)
        out[i] = (line.length, danger, feasible)
    return out


def _time(fn, repeats: int) -> float:
    """Median wall time of ``fn()`` over ``repeats`` calls, after one warm-up call."""
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def measure(
    problem_name: str = "paper-exp1",
    batch_sizes=(50, 100_000),
    reference_paths: int = 2_000,
    seed: int = 0,
) -> dict:
    """Paths per second of the vectorised evaluation (per batch size) and of the shapely baseline.

    Returns ``{"problem", "vectorised": {batch: {"seconds", "paths_per_s"}},
    "shapely": {"paths", "seconds", "paths_per_s"}, "speedup": {batch: ratio}}``.
    """
    problem = pathbench.get_registry(ROOT).load_problem(problem_name)
    rng = np.random.default_rng(seed)
    X = rng.uniform(problem.xl, problem.xu, (max(max(batch_sizes), reference_paths), problem.n_var))

    # The two evaluations agree on the objectives (checked on the reference paths).
    reference = shapely_evaluate(problem, X[:reference_paths])
    ours = problem.evaluate(X[:reference_paths]).F
    if not np.allclose(ours, reference[:, :2], rtol=1e-9, atol=1e-12):
        raise RuntimeError("the vectorised objectives disagree with the shapely baseline")

    vectorised = {}
    for n in batch_sizes:
        batch = X[:n]
        repeats = max(3, min(200, 20_000 // n))
        seconds = _time(lambda batch=batch: problem.evaluate(batch), repeats=repeats)
        vectorised[n] = {"seconds": seconds, "paths_per_s": n / seconds}
    ref_seconds = _time(lambda: shapely_evaluate(problem, X[:reference_paths]), repeats=3)
    ref_rate = reference_paths / ref_seconds
    kernels = sys.modules[type(problem).__module__.rpartition(".")[0] + ".kernels"]
    return {
        "problem": problem_name,
        "kernels": kernels.backend(),
        "vectorised": vectorised,
        "shapely": {"paths": reference_paths, "seconds": ref_seconds, "paths_per_s": ref_rate},
        "speedup": {n: v["paths_per_s"] / ref_rate for n, v in vectorised.items()},
    }


def markdown(result: dict) -> str:
    """The numbers of :func:`measure` as a Markdown table."""
    lines = [
        f"Evaluation throughput on {result['problem']}",
        "",
        "| evaluation | batch | time per batch | paths/s | ratio to shapely |",
        "|---|---:|---:|---:|---:|",
    ]
    for n, v in result["vectorised"].items():
        lines.append(
            f"| vectorised (grid cr, {result['kernels']}) | {n:,} | {v['seconds'] * 1e3:.3f} ms | "
            f"{v['paths_per_s']:,.0f} | {result['speedup'][n]:,.1f}x |"
        )
    ref = result["shapely"]
    lines.append(
        f"| per-path shapely (exact) | 1 (x {ref['paths']:,}) | "
        f"{ref['seconds'] / ref['paths'] * 1e6:.1f} us/path | "
        f"{ref['paths_per_s']:,.0f} | 1.0x |"
    )
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problem", default="paper-exp1")
    parser.add_argument("--reference-paths", type=int, default=2_000)
    args = parser.parse_args(argv)
    print(markdown(measure(args.problem, reference_paths=args.reference_paths)))


if __name__ == "__main__":
    main()
