"""danger-sweep on every instance and encoding of a suite: CPU time, hypervolume, front.

    python tools/sweep/measure.py [--suite pathbench-v3] [--levels 8] [--sides 16]
        [--only maps-1.lines,danger-4.lines] [--out fronts.json]

Each run is the ``danger-sweep`` algorithm with the given parameters (the
suite study's are ``levels = 8``, ``sides = 16``) on the instance's problem;
its CPU time (``time.process_time``) and the hypervolume of its front at the
instance's own reference point are printed, one line per member, with the
``uptime`` load first. ``--out`` writes ``{label: {cpu_s, hv, F}}`` as JSON,
so that two versions of the solver can be compared front by front.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import pathbench
from pathbench.indicators import hypervolume

ROOT = Path(__file__).resolve().parents[2]


def members(suite_name: str, only: set[str] | None):
    from pathbench_plugins.problems.path_planning.suite import load_suite

    for instance, encoding in load_suite(suite_name).select():
        label = f"{instance.name}.{encoding}"
        if only and label not in only:
            continue
        yield label, instance, encoding


def run_one(registry, instance, encoding, levels: int, sides: int) -> dict:
    problem = instance.load_problem(encoding)
    algorithm = registry.load_algorithm("danger-sweep", levels=levels, sides=sides)
    t0 = time.process_time()
    result = algorithm.run(problem, seed=0)
    cpu = time.process_time() - t0
    F = np.asarray(result.F, float).reshape(-1, 2)
    return {"cpu_s": cpu, "hv": hypervolume(F, instance.hv_ref), "F": F.tolist()}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default="pathbench-v3")
    parser.add_argument("--levels", type=int, default=8)
    parser.add_argument("--sides", type=int, default=16)
    parser.add_argument("--only", default="")
    parser.add_argument("--out", default="")
    args = parser.parse_args(argv)
    registry = pathbench.get_registry(ROOT)
    only = set(filter(None, args.only.split(","))) or None
    print("uptime:", subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip())
    out = {}
    for label, instance, encoding in members(args.suite, only):
        row = run_one(registry, instance, encoding, args.levels, args.sides)
        out[label] = row
        print(f"{label:24s} cpu {row['cpu_s']:7.2f} s  hv {row['hv']:.6f}  points {len(row['F'])}")
        sys.stdout.flush()
    print("uptime:", subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip())
    if args.out:
        Path(args.out).write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
