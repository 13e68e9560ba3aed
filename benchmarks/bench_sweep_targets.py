"""CPU time of danger-sweep where it was slow: the suite study's settings on pathbench-v3's
fine grids, and the reference settings on the largest maps of studies/maps.

    python benchmarks/bench_sweep_targets.py [--repeats 3] [--maps]

Suite members at ``levels = 8``, ``sides = 16`` (studies/suite.toml), each
with its target: maps-1, maps-5 and maps-6 in the lines encoding (3 s; the
solver that rebuilt the visibility graph for every cap took 17.7, 42.0 and
81.8 s), danger-1 to danger-4 in the lines encoding (1 s; 1.0 to 1.5 s on a
machine at load 3, 5 to 6.5 s loaded, most of it OpenBLAS threads spinning in
SLSQP). With ``--maps``, the raster maps of studies/maps (Boston_0_256,
den312d, warehouse, willow) in the waypoints encoding at the reference
settings (``levels = 64``, ``sides = 64``; target 15 s on Boston_0_256 and willow). Each run
is a whole ``Algorithm.run``; the median CPU time (``time.process_time``) of the repeats is
printed with the front's hypervolume at the instance's reference point (the suite's; for a map,
its ``hv_ref`` in studies/maps.toml) and the ``uptime`` load before and after.

On rasters the sweep's line of sight runs compiled when numba is installed
(``PATHBENCH_KERNELS=numpy`` runs numpy's instead); it is compiled once and cached on disk,
and that first compilation (several seconds) is done before the timings
(``grid.compiled_walk``), as the problem's kernels are by their ``warm_up``.
"""

from __future__ import annotations

import argparse
import importlib
import statistics
import subprocess
import time
import tomllib
from pathlib import Path

import numpy as np

import pathbench
from pathbench.indicators import hypervolume

ROOT = Path(__file__).resolve().parents[1]
SUITE_TARGETS = {
    "maps-1.lines": 3.0,
    "maps-5.lines": 3.0,
    "maps-6.lines": 3.0,
    "danger-1.lines": 1.0,
    "danger-2.lines": 1.0,
    "danger-3.lines": 1.0,
    "danger-4.lines": 1.0,
}
MAP_TARGETS = {"Boston_0_256": 15.0, "willow-2010-02-18-0.10": 15.0}
MAPS = ("Boston_0_256", "den312d", "warehouse-10-20-10-2-1", "willow-2010-02-18-0.10")


def _uptime() -> str:
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def _time(algorithm, problem, repeats: int):
    times, result = [], None
    for _ in range(repeats):
        t0 = time.process_time()
        result = algorithm.run(problem, seed=0)
        times.append(time.process_time() - t0)
    assert result is not None
    return statistics.median(times), np.asarray(result.F, float).reshape(-1, 2)


def main(argv=None) -> int:
    from pathbench_plugins.problems.path_planning.suite import load_suite

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--maps", action="store_true")
    args = parser.parse_args(argv)
    registry = pathbench.get_registry(ROOT)
    print("uptime:", _uptime())
    sweep = registry.load_algorithm("danger-sweep", levels=8, sides=16)
    for instance, encoding in load_suite("pathbench-v3").select():
        label = f"{instance.name}.{encoding}"
        if label not in SUITE_TARGETS:
            continue
        cpu, F = _time(sweep, instance.load_problem(encoding), args.repeats)
        hv = hypervolume(F, instance.hv_ref)
        print(
            f"{label:16s} cpu {cpu:6.2f} s (target {SUITE_TARGETS[label]:g} s)  hv {hv:.6f}  "
            f"points {len(F)}"
        )
    if args.maps:
        reference = registry.load_algorithm("danger-sweep", levels=64, sides=64)
        grid = importlib.import_module(type(reference).__module__.rsplit(".", 1)[0] + ".grid")
        walk = grid.compiled_walk()  # compiled (or loaded from numba's cache) before timing
        print("raster line of sight:", "numpy" if walk is None else "compiled (numba)")
        study = tomllib.loads((ROOT / "studies" / "maps.toml").read_text(encoding="utf-8"))
        refs = {
            Path(entry["file"]).stem: tuple(entry["hv_ref"])
            for entry in study["problems"].values()
            if entry["file"].startswith("maps/")
        }
        for name in MAPS:
            problem = registry.load_problem(str(ROOT / "studies" / "maps" / f"{name}.toml"))
            cpu, F = _time(reference, problem, args.repeats)
            target = f" (target {MAP_TARGETS[name]:g} s)" if name in MAP_TARGETS else ""
            print(
                f"{name:24s} waypoints, levels 64, sides 64: cpu {cpu:6.2f} s{target}  "
                f"hv {hypervolume(F, refs[name]):.6f}  points {len(F)}"
            )
    print("uptime:", _uptime())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
