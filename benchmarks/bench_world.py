"""Waypoint evaluation throughput: the world's vectorised evaluator against per-path shapely.

Run ``python benchmarks/bench_world.py`` to print a Markdown table;
:func:`measure` returns the numbers as a dict for ``benchmarks/run.py``.

Each problem is evaluated in the waypoint encoding (K = 8 waypoints drawn
uniformly in the world bounds, batch 10,000): length, danger degree and the
exact blocked length G. The peer, timed in the same run, computes the same
three numbers one path at a time with shapely: the LineString's length,
shapely's point-to-line distances for the danger, and the length of the
polyline inside the obstacles (the union of the polygons, or of a map's
occupied cells, prepared once) for G. The two agree on the reference paths
(checked before timing). The world's evaluation is timed with the compiled
kernels (when numba is installed) and with the NumPy reference
(``PATHBENCH_KERNELS``), in the same run.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import shapely

import pathbench

ROOT = Path(__file__).resolve().parents[1]
MAPS = ROOT / "problems" / "path_planning" / "maps"
PROBLEMS = {
    "paper-exp1": lambda k: pathbench.get_registry(ROOT).load_problem(
        "paper-exp1", encoding="waypoints", waypoints=k
    ),
    "paper-exp2": lambda k: pathbench.get_registry(ROOT).load_problem(
        "paper-exp2", encoding="waypoints", waypoints=k
    ),
    "Boston_0_256 (pair 0)": lambda k: pathbench.get_registry(ROOT).load_problem(
        str(MAPS / "Boston_0_256-random-1.scen"), pair=0, encoding="waypoints", waypoints=k
    ),
}


def shapely_evaluate(problem, X) -> np.ndarray:
    """(length, danger, blocked length) per path, one shapely LineString at a time."""
    world = problem.world
    obstacles = world.obstacle_geometry()
    boundary = obstacles.boundary
    shapely.prepare(obstacles)
    sources = [shapely.Point(p) for p in world.sources.positions]
    d_min, d_max = world.sources.d_min, world.sources.d_max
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
                f = float(np.exp(-world.beta * (d - d_min[j]) / (d_max[j] - d_min[j])))
            danger = max(danger, f)
        blocked = 0.0
        if obstacles.intersects(line):
            blocked = line.intersection(obstacles).length - line.intersection(boundary).length
        out[i] = (line.length, danger, blocked)
    return out


def _time(fn, repeats: int) -> tuple[float, float]:
    """Median wall time and median CPU time of ``fn()`` over ``repeats`` calls, after a warm-up.

    On a shared machine the CPU time (this process only) shows the single-core cost
    that the wall time hides under other load.
    """
    fn()
    wall, cpu = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return statistics.median(wall), statistics.median(cpu)


def measure(
    batch: int = 10_000, k: int = 8, reference_paths: int = 300, repeats: int = 5, seed: int = 0
) -> dict:
    """Paths per second of the world's evaluation and of the shapely peer, per problem."""
    rows = {}
    for name, build in PROBLEMS.items():
        problem = build(k)
        rng = np.random.default_rng(seed)
        X = problem.xl + rng.random((batch, problem.n_var)) * (problem.xu - problem.xl)
        reference = shapely_evaluate(problem, X[:reference_paths])
        ev = problem.evaluate(X[:reference_paths])
        ours = np.column_stack([ev.F, ev.G[:, 0]])
        # Within the world's boundary tolerance (1e-9 of its size) and point penalties.
        if not np.allclose(ours, reference, rtol=1e-6, atol=1e-6 * problem.world.scale):
            raise RuntimeError(f"{name}: the world's evaluation disagrees with shapely")
        kernels = sys.modules[type(problem).__module__.rpartition(".")[0] + ".kernels"]
        backends = ["numba", "numpy"] if kernels.numba_available() else ["numpy"]
        saved = os.environ.get(kernels.ENV)
        timed = {}
        try:
            for which in backends:
                os.environ[kernels.ENV] = which
                timed[which] = _time(lambda problem=problem, X=X: problem.evaluate(X), repeats)
        finally:
            if saved is None:
                os.environ.pop(kernels.ENV, None)
            else:
                os.environ[kernels.ENV] = saved
        seconds, cpu = timed[backends[0]]
        ref_seconds, ref_cpu = _time(
            lambda problem=problem, X=X: shapely_evaluate(problem, X[:reference_paths]), 1
        )
        ref_rate = reference_paths / ref_seconds
        rows[name] = {
            "kernels": backends[0],
            "seconds": seconds,
            "paths_per_s": batch / seconds,
            "paths_per_cpu_s": batch / cpu,
            "numpy_paths_per_cpu_s": batch / timed["numpy"][1],
            "shapely_paths_per_s": ref_rate,
            "ratio": batch / seconds / ref_rate,
            "cpu_ratio": (batch / cpu) / (reference_paths / ref_cpu),
        }
    return {
        "batch": batch,
        "k": k,
        "reference_paths": reference_paths,
        "rows": rows,
        "load": os.getloadavg(),
    }


def markdown(result: dict) -> str:
    load = result.get("load")
    load = "{:.2f} {:.2f} {:.2f}".format(*load) if load else "not recorded"
    lines = [
        f"Waypoint evaluation (K = {result['k']}, batch {result['batch']:,}, waypoints uniform "
        f"in the bounds; shapely peer on {result['reference_paths']} of them); load average "
        f"at the end (1, 5, 15 min): {load}",
        "",
        "| problem | kernels | time per batch | paths/s | paths per CPU s | NumPy kernels: "
        "paths per CPU s | shapely paths/s | ratio (wall) | ratio (CPU) |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for name, r in result["rows"].items():
        lines.append(
            f"| {name} | {r.get('kernels', '')} | {r['seconds'] * 1e3:.1f} ms | "
            f"{r['paths_per_s']:,.0f} | {r['paths_per_cpu_s']:,.0f} | "
            f"{r.get('numpy_paths_per_cpu_s', float('nan')):,.0f} | "
            f"{r['shapely_paths_per_s']:,.0f} | {r['ratio']:,.0f}x | {r['cpu_ratio']:,.0f}x |"
        )
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch", type=int, default=10_000)
    parser.add_argument("--waypoints", type=int, default=8)
    parser.add_argument("--reference-paths", type=int, default=300)
    args = parser.parse_args(argv)
    print(markdown(measure(args.batch, args.waypoints, args.reference_paths)))


if __name__ == "__main__":
    main()
