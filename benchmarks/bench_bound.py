"""The compiled kernels against tight yardsticks written from docs/model.md (yardsticks.py).

    python benchmarks/bench_bound.py [--quick]

* The lines kernel (``kernels.evaluate_lines``: the paper encoding's F, G
  and collisions) against ``yardsticks.lines_tight`` on paper-exp1 at 9
  and 49 lines, batches of 50, 1,000 and 100,000, in both of its roundings
  (``PATHBENCH_LINES_ROUNDING``): ``numpy``, the default, NumPy's bits;
  ``fast``, lengths by ``sqrt`` and ``exp`` inline (F within 1e-15).
* The raster walk (``kernels.band_walk``, what ``Raster._band_walk`` runs
  under numba) against ``yardsticks.dda_blocked``, a cell-by-cell grid
  traversal, on the same clipped segments of Boston_0_256 (waypoint-like
  segments with uniform ends, and short ones of up to 8 cells); the NumPy
  walk (the fallback without numba) is timed beside them.

The two sides take turns in one process; each figure is the median of the
repeats' CPU time (this process's). The lines kernel's rounding is set
before each turn, outside its timing (each call still reads it). The ratio
is the yardstick's time over the kernel's: the kernel's speed as a fraction
of the yardstick's (target >= 0.8). Results are checked to agree before timing: the lines to 1e-12
relative (F; G and collisions exactly), the walk's blocked measure to 1e-9
cells.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import pathbench

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
MAPS = ROOT / "problems" / "path_planning" / "maps"
TARGET = 0.8


def _cpu(fn, inner: int) -> float:
    start = time.process_time()
    for _ in range(inner):
        fn()
    return (time.process_time() - start) / inner


def _no_setup() -> None:
    return None


def _alternate(fns: dict, repeats: int, inner: int, setups: dict | None = None) -> dict:
    """Median CPU time per call of each of ``fns``, taking turns; ``setups[name]``, when
    given, runs before each turn of ``name``, outside its timing (the lines kernel's
    rounding is an environment variable, and writing it costs about a microsecond)."""
    setups = setups or {}
    for name, fn in fns.items():
        setups.get(name, _no_setup)()
        fn()
    times: dict[str, list[float]] = {name: [] for name in fns}
    for _ in range(repeats):
        for name, fn in fns.items():
            setups.get(name, _no_setup)()
            times[name].append(_cpu(fn, inner))
    return {name: statistics.median(t) for name, t in times.items()}


def lines_rows(quick: bool, seed: int = 0) -> list[dict]:
    import yardsticks

    registry = pathbench.get_registry(ROOT)
    rows = []
    for m in (9, 49):
        problem = registry.load_problem("paper-exp1", lines=m)
        kernels = sys.modules[type(problem).__module__.rpartition(".")[0] + ".kernels"]
        kernels.warm_up()
        s = problem.sources
        local = problem.frame.to_local(s.positions)
        setup = yardsticks.lines_setup(
            problem.frame.length,
            m,
            local,
            s.d_min,
            s.d_max,
            problem.beta,
            problem.y_bounds,
            problem.occupancy,
        )
        rng = np.random.default_rng(seed)
        X = rng.uniform(problem.xl, problem.xu, (100_000, problem.n_var))
        F2, G2, col2 = yardsticks.lines_tight(X, setup)
        for rounding in kernels.ROUNDINGS:
            os.environ[kernels.ROUNDING_ENV] = rounding
            F, G, col = kernels.evaluate_lines(problem, X)
            if not (
                np.allclose(F, F2, rtol=1e-12, atol=1e-12)
                and np.array_equal(G, G2)
                and np.array_equal(col, col2)
            ):
                raise RuntimeError(f"the yardstick disagrees with the lines kernel at {m} lines")
        os.environ.pop(kernels.ROUNDING_ENV)

        def rounding_is(rounding, kernels=kernels):
            return lambda: os.environ.__setitem__(kernels.ROUNDING_ENV, rounding)

        for n in (50, 1_000, 100_000):
            batch = X[:n]
            inner = max(1, (2_000 if quick else 20_000) // n)
            t = _alternate(
                {
                    "numpy": lambda batch=batch, problem=problem, kernels=kernels: (
                        kernels.evaluate_lines(problem, batch)
                    ),
                    "fast": lambda batch=batch, problem=problem, kernels=kernels: (
                        kernels.evaluate_lines(problem, batch)
                    ),
                    "yardstick": lambda batch=batch, setup=setup: yardsticks.lines_tight(
                        batch, setup
                    ),
                },
                3 if quick else 7,
                inner,
                {"numpy": rounding_is("numpy"), "fast": rounding_is("fast")},
            )
            os.environ.pop(kernels.ROUNDING_ENV)
            for rounding in kernels.ROUNDINGS:
                rows.append(
                    {
                        "what": f"lines ({rounding} rounding)",
                        "case": f"{m} lines",
                        "batch": n,
                        "kernel": t[rounding],
                        "yardstick": t["yardstick"],
                    }
                )
    return rows


def walk_rows(quick: bool, seed: int = 0) -> list[dict]:
    import yardsticks

    registry = pathbench.get_registry(ROOT)
    problem = registry.load_problem(
        str(MAPS / "Boston_0_256-random-1.scen"), pair=0, encoding="waypoints"
    )
    raster = problem.world.raster
    kernels = sys.modules[type(problem).__module__.rpartition(".")[0] + ".kernels"]
    kernels.warm_up()
    world_module = sys.modules[type(raster).__module__]
    rows_, cols_ = raster.shape
    rng = np.random.default_rng(seed)
    rows = []
    for label, half in (("uniform ends", None), ("up to 8 cells", 8.0)):
        a = rng.uniform(0, (cols_, rows_), (20_000, 2))
        if half is None:
            b = rng.uniform(0, (cols_, rows_), (20_000, 2))
        else:
            b = a + rng.uniform(-half, half, (20_000, 2))
        ua, ub = raster._clip(a, b)
        d = ub - ua
        row_mode = np.abs(d[:, 1]) <= np.abs(d[:, 0])
        ua, ub = ua[row_mode], ub[row_mode]
        tables = raster._row_tables(False)
        tables.setdefault("contact_c", np.ascontiguousarray(tables["contact"]))
        occupied = raster.occupied
        measure, _ = kernels.band_walk(ua, ub, tables, world_module.TOLERANCE)
        dda = yardsticks.dda_blocked(ua, ub, occupied)
        worst = float(np.nanmax(np.abs(measure - dda)))
        if worst > 1e-9:
            raise RuntimeError(f"the DDA disagrees with the walk by {worst:g} cells ({label})")
        t = _alternate(
            {
                "kernel": lambda ua=ua, ub=ub, tables=tables: kernels.band_walk(
                    ua, ub, tables, world_module.TOLERANCE
                ),
                "numpy": lambda ua=ua, ub=ub: raster._band_walk_numpy(ua, ub, False),
                "yardstick": lambda ua=ua, ub=ub, occupied=occupied: yardsticks.dda_blocked(
                    ua, ub, occupied
                ),
            },
            3 if quick else 9,
            5 if quick else 40,
        )
        case = f"Boston_0_256, {label}"
        rows.append(
            {
                "what": "raster walk",
                "case": case,
                "batch": len(ua),
                "kernel": t["kernel"],
                "yardstick": t["yardstick"],
            }
        )
        rows.append(
            {
                "what": "raster walk (NumPy, the fallback)",
                "case": case,
                "batch": len(ua),
                "kernel": t["numpy"],
                "yardstick": t["yardstick"],
            }
        )
    return rows


def measure(quick: bool = False) -> dict:
    saved = os.environ.get("PATHBENCH_KERNELS")
    os.environ["PATHBENCH_KERNELS"] = "numba"
    try:
        rows = lines_rows(quick) + walk_rows(quick)
    finally:
        if saved is None:
            os.environ.pop("PATHBENCH_KERNELS", None)
        else:
            os.environ["PATHBENCH_KERNELS"] = saved
    for r in rows:
        r["ratio"] = r["yardstick"] / r["kernel"]
    return {"rows": rows, "load": os.getloadavg()}


def markdown(result: dict) -> str:
    load = "{:.2f} {:.2f} {:.2f}".format(*result["load"])
    lines = [
        "The compiled kernels against the tight yardsticks of benchmarks/yardsticks.py, taking "
        f"turns in one process, medians of CPU time per call; load average at the end "
        f"(1, 5, 15 min): {load}.",
        "",
        "| kernel | case | batch | kernel | yardstick | speed as a fraction of the yardstick |",
        "|---|---|---:|---:|---:|---:|",
    ]
    for r in result["rows"]:
        met = "met" if r["ratio"] >= TARGET else "not met"
        lines.append(
            f"| {r['what']} | {r['case']} | {r['batch']:,} | {r['kernel'] * 1e3:.3f} ms | "
            f"{r['yardstick'] * 1e3:.3f} ms | **{r['ratio']:.2f}** ({met}) |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args(argv)
    print(markdown(measure(args.quick)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
