"""Waypoint evaluation on maps of many polygons: its cost against the number of rectangles.

    python benchmarks/bench_polygons.py [--quick] [--counts 6 600 6000 18000]

Each world holds n disjoint axis-parallel rectangles, one in each cell of a
jittered lattice over [0, 100]^2 (about a quarter of the area blocked), and
three danger sources. A batch of paths S -> 8 waypoints -> T (waypoints
uniform in the bounds) is evaluated as the waypoint encoding does: length
and danger (``World.objectives``), the blocked length of every segment
(``World.segments_blocked``), in blocks of 4,096 paths. Reported per n: the
median CPU time per path (this process's, so other processes on a shared
machine delay it without being counted; the worlds take turns in every
repeat, so a change of the machine's load reaches them alike), its ratio to
the smallest n of the same run, and the peak memory the evaluation of one batch allocates
(tracemalloc). With numba installed the polygon clip runs compiled
(``PATHBENCH_KERNELS``); ``--backend numpy`` times the NumPy reference.

Target: at 18,000 rectangles at most 20 times the cost per path at 6, and at
most 300 MB.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

COUNTS = (6, 600, 6_000, 18_000)
RATIO_TARGET = 20.0
MEMORY_TARGET = 300e6
BLOCK = 4_096


def _world_module():
    from strategies import path_planning

    return path_planning("world"), path_planning("kernels")


def rectangles(n: int, seed: int = 0) -> list[np.ndarray]:
    """``n`` disjoint rectangles, one per cell of a jittered lattice over [0, 100]^2."""
    rng = np.random.default_rng(seed)
    cols = max(1, int(round(np.sqrt(n * 1.25))))
    rows = -(-n // cols)
    w, h = 100.0 / cols, 100.0 / rows
    cells = rng.permutation(rows * cols)[:n]
    out = []
    for cell in cells:
        r, c = divmod(int(cell), cols)
        sx, sy = rng.uniform(0.3, 0.7, 2) * (w, h)
        x0 = c * w + rng.uniform(0.05, 0.95 - sx / w) * w
        y0 = r * h + rng.uniform(0.05, 0.95 - sy / h) * h
        out.append(np.array([[x0, y0], [x0 + sx, y0], [x0 + sx, y0 + sy], [x0, y0 + sy]]))
    return out


def build_world(n: int, seed: int = 0):
    world_module, _ = _world_module()
    sources = world_module.DangerSources(
        np.array([[30.0, 40.0], [70.0, 60.0], [50.0, 20.0]]),
        np.array([3.0, 4.0, 5.0]),
        np.array([10.0, 12.0, 15.0]),
    )
    return world_module.World(
        (0.0, 0.0), (100.0, 100.0), (0, 0, 100, 100), polygons=rectangles(n, seed), sources=sources
    )


def paths(n_paths: int, k: int = 8, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    pts = np.empty((n_paths, k + 2, 2))
    pts[:, 0] = 0.0
    pts[:, -1] = 100.0
    pts[:, 1:-1] = rng.uniform(0.0, 100.0, (n_paths, k, 2))
    return pts


def evaluate(world, pts):
    """Length, danger and blocked length per path, as the waypoint encoding computes them."""
    n = len(pts)
    out = np.empty((n, 3))
    for lo in range(0, n, BLOCK):
        block = pts[lo : lo + BLOCK]
        out[lo : lo + BLOCK, 0], out[lo : lo + BLOCK, 1] = world.objectives(block)
        out[lo : lo + BLOCK, 2] = world.segments_blocked(block).sum(axis=1)
    return out


def _cpu_per_call(fns: list, repeats: int) -> list[float]:
    """Median CPU time of each of ``fns``, the functions taking turns in every repeat (so a
    change of the machine's load reaches them all alike)."""
    for fn in fns:
        fn()  # warm
    times: list[list[float]] = [[] for _ in fns]
    for _ in range(repeats):
        for fn, t in zip(fns, times, strict=True):
            start = time.process_time()
            fn()
            t.append(time.process_time() - start)
    return [statistics.median(t) for t in times]


def _peak_bytes(fn) -> int:
    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def measure(counts=COUNTS, batch: int = 10_000, repeats: int = 9, backend: str = "auto") -> dict:
    _, kernels = _world_module()
    saved = os.environ.get(kernels.ENV)
    os.environ[kernels.ENV] = backend
    rows = []
    try:
        kernels.warm_up()
        pts = paths(batch)
        worlds = [build_world(n) for n in counts]
        reps = repeats if max(counts) < 10_000 or backend != "numpy" else 1
        seconds = _cpu_per_call(
            [lambda world=world: evaluate(world, pts) for world in worlds], reps
        )
        for n, world, s in zip(counts, worlds, seconds, strict=True):
            peak = _peak_bytes(lambda world=world: evaluate(world, pts))
            rows.append({"n": n, "parts": world._n_parts, "per_path": s / batch, "peak": peak})
        used = kernels.backend()
    finally:
        if saved is None:
            os.environ.pop(kernels.ENV, None)
        else:
            os.environ[kernels.ENV] = saved
    base = rows[0]["per_path"]
    for r in rows:
        r["ratio"] = r["per_path"] / base
    return {
        "rows": rows,
        "batch": batch,
        "backend": used,
        "load": os.getloadavg(),
        "max_rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
    }


def markdown(result: dict) -> str:
    load = "{:.2f} {:.2f} {:.2f}".format(*result["load"])
    lines = [
        f"Waypoint evaluation (K = 8, batch {result['batch']:,}) among n disjoint rectangles, "
        f"kernels: {result['backend']}; medians of CPU time; load average at the end "
        f"(1, 5, 15 min): {load}",
        "",
        "| rectangles | CPU per path | ratio to the first | peak memory of a batch |",
        "|---:|---:|---:|---:|",
    ]
    for r in result["rows"]:
        lines.append(
            f"| {r['n']:,} | {r['per_path'] * 1e6:.2f} us | {r['ratio']:.2f}x | "
            f"{r['peak'] / 1e6:.1f} MB |"
        )
    last = result["rows"][-1]
    met = last["ratio"] <= RATIO_TARGET and last["peak"] <= MEMORY_TARGET
    lines += [
        "",
        f"At {last['n']:,} rectangles: {last['ratio']:.2f}x the cost at {result['rows'][0]['n']:,} "
        f"(target <= {RATIO_TARGET:g}x) and {last['peak'] / 1e6:.0f} MB "
        f"(target <= {MEMORY_TARGET / 1e6:.0f} MB): {'met' if met else 'not met'}. The "
        f"process's largest resident set (every world built, the evaluations): "
        f"{result['max_rss'] / 1e6:.0f} MB.",
    ]
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--counts", type=int, nargs="+", default=list(COUNTS))
    parser.add_argument("--backend", default="auto", choices=("auto", "numpy", "numba"))
    args = parser.parse_args(argv)
    batch = 2_000 if args.quick else 10_000
    print(markdown(measure(args.counts, batch, 3 if args.quick else 9, args.backend)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
