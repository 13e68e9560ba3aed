"""The compiled evaluation kernels against their NumPy references, measured in the same run.

    python benchmarks/bench_kernels.py [--quick]

For the paper's encoding (``PathPlanningProblem.evaluate``) at 9 and 49
lines and batches of 50, 1,000 and 100,000 paths, and for general polylines
(``polyline_length_danger``), the two implementations alternate in one
process (``PATHBENCH_KERNELS=numpy`` and ``=numba``), and the ratio of their
median CPU times (this process's, so that other processes on the machine
delay both without being counted) is reported. Also the cost of getting the kernels ready in a
fresh interpreter: compiling them (no disk cache) and loading them from the
disk cache. Targets: >= 5x at batch 1,000 and >= 3x at batch 50 on 9 lines;
>= 3x on 49 lines.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import pathbench

ROOT = Path(__file__).resolve().parents[1]
TARGETS = {(9, 50): 3.0, (9, 1_000): 5.0, (49, 50): 3.0, (49, 1_000): 3.0, (49, 100_000): 3.0}


def _kernels_module(problem):
    return sys.modules[type(problem).__module__.rpartition(".")[0] + ".kernels"]


def _median_time(fn, repeats: int, inner: int) -> float:
    # CPU time of this process: other processes on a shared machine delay a call
    # (wall time) far more than they slow it down (CPU time).
    times = []
    for _ in range(repeats):
        start = time.process_time()
        for _ in range(inner):
            fn()
        times.append((time.process_time() - start) / inner)
    return statistics.median(times)


def _alternate(fns: dict, repeats: int, inner: int) -> dict:
    """Median time per call of each function, the functions taking turns repeat by repeat."""
    for fn in fns.values():
        fn()  # warm
    times: dict[str, list[float]] = {name: [] for name in fns}
    for _ in range(repeats):
        for name, fn in fns.items():
            times[name].append(_median_time(fn, 1, inner))
    return {name: statistics.median(t) for name, t in times.items()}


def _with_backend(which, fn):
    def call():
        os.environ[ENV] = which
        fn()

    return call


ENV = "PATHBENCH_KERNELS"


def _evaluations(problem, batch) -> dict:
    return {
        which: _with_backend(which, lambda: problem.evaluate(batch)) for which in ("numpy", "numba")
    }


def _polylines(problem, kernels, points) -> dict:
    s = problem.sources

    def call():
        kernels.polyline_length_danger(points, s.positions, s.d_min, s.d_max, problem.beta)

    return {which: _with_backend(which, call) for which in ("numpy", "numba")}


def measure(quick: bool = False, batches=(50, 1_000, 100_000), lines=(9, 49), seed=0) -> dict:
    """Times and ratios of the two implementations; see the module note."""
    registry = pathbench.get_registry(ROOT)
    saved = os.environ.get(ENV)
    rows = []
    try:
        for m in lines:
            problem = registry.load_problem("paper-exp1", lines=m)
            kernels = _kernels_module(problem)
            if not kernels.numba_available():
                raise RuntimeError("numba is not installed: pip install 'pathbench[fast]'")
            rng = np.random.default_rng(seed)
            X = rng.uniform(problem.xl, problem.xu, (max(batches), problem.n_var))
            for n in batches:
                inner = max(1, (2_000 if quick else 20_000) // n)
                t = _alternate(_evaluations(problem, X[:n]), 3 if quick else 7, inner)
                rows.append(
                    {"kind": "lines", "lines": m, "batch": n, **t, "ratio": t["numpy"] / t["numba"]}
                )
            # General polylines, the same paths in world coordinates.
            t = _alternate(
                _polylines(problem, kernels, problem.to_world(X[:1_000])),
                3 if quick else 7,
                2 if quick else 20,
            )
            rows.append(
                {
                    "kind": "polylines",
                    "lines": m,
                    "batch": 1_000,
                    **t,
                    "ratio": t["numpy"] / t["numba"],
                }
            )
    finally:
        if saved is None:
            os.environ.pop(ENV, None)
        else:
            os.environ[ENV] = saved
    return {"rows": rows, "startup": startup_costs(), "load": os.getloadavg()}


_STARTUP = """
import os, time, sys
start = time.perf_counter()
import numba  # noqa: F401
imported = time.perf_counter()
import pathbench
os.environ["PATHBENCH_KERNELS"] = "numpy"  # build the problem without touching the kernels
p = pathbench.get_registry(sys.argv[1]).load_problem("paper-exp1")
k = sys.modules[type(p).__module__.rpartition(".")[0] + ".kernels"]
os.environ["PATHBENCH_KERNELS"] = "numba"
t0 = time.perf_counter(); k.warm_up(); t1 = time.perf_counter()
print(imported - start, t1 - t0)
"""


def startup_costs() -> dict:
    """Seconds to import numba and to get the kernels ready: compiled, then from the disk cache.

    Both in fresh interpreters sharing an empty cache folder (``NUMBA_CACHE_DIR``): the
    first compiles and writes the cache, the second loads it.
    """
    out = {}
    with tempfile.TemporaryDirectory(prefix="pathbench-numba-") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        env.pop(ENV, None)
        for label in ("compile", "cached"):
            done = subprocess.run(
                [sys.executable, "-c", _STARTUP, str(ROOT)],
                env=env,
                capture_output=True,
                text=True,
                check=False,
            )
            if done.returncode != 0:
                out[label] = float("nan")
                continue
            imported, ready = map(float, done.stdout.split())
            out["import numba"] = imported
            out[label] = ready
    return out


def markdown(result: dict) -> str:
    load = "{:.2f} {:.2f} {:.2f}".format(*result["load"])
    lines = [
        "paper-exp1; compiled (numba) against the NumPy reference, alternating in one process, "
        f"medians of CPU time per call; load average at the end (1, 5, 15 min): {load}.",
        "",
        "| evaluation | lines | batch | NumPy | numba | ratio | target |",
        "|---|---:|---:|---:|---:|---:|---|",
    ]
    for r in result["rows"]:
        target = TARGETS.get((r["lines"], r["batch"])) if r["kind"] == "lines" else None
        met = ""
        if target is not None:
            met = f">= {target:g}x: {'met' if r['ratio'] >= target else 'not met'}"
        lines.append(
            f"| {r['kind']} | {r['lines']} | {r['batch']:,} | {r['numpy'] * 1e3:.3f} ms | "
            f"{r['numba'] * 1e3:.3f} ms | **{r['ratio']:.1f}x** | {met} |"
        )
    s = {k: result["startup"].get(k, float("nan")) for k in ("import numba", "compile", "cached")}
    lines += [
        "",
        f"Getting the kernels ready in a fresh interpreter (wall time): importing numba "
        f"{s['import numba']:.2f} s, then compiling {s['compile']:.2f} s or loading them from "
        f"the disk cache {s['cached']:.2f} s (done when a problem is built, before any run's "
        "timer starts).",
    ]
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args(argv)
    print(markdown(measure(args.quick)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
