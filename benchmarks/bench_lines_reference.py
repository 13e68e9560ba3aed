"""The suite's lines reference fronts (the lattice's) against danger-sweep's lines front.

For every instance of ``pathbench-v1`` with a ``lines`` front (the same
files in ``pathbench-v2``), danger-sweep runs in the lines encoding at its
default settings; the table gives the stored lattice front's hypervolume at
the instance's reference point, the sweep's, their non-dominated union's,
how many lattice points a sweep point dominates, and the sweep's time. The
lattice's front is exact on its lattice of ordinates (201 per line plus the
midpoint of every row that holds none); a continuous path between them can
be shorter, so the sweep can dominate it. Every sweep point is checked
feasible by the problem (``evaluate``) before it counts.

    python benchmarks/bench_lines_reference.py [--instances paper-exp1 ...]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import time
import tomllib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
SUITE = ROOT / "problems" / "path_planning" / "suites" / "pathbench-v1"


def main(argv=None) -> int:
    import pathbench
    from pathbench.dominance import non_dominated
    from pathbench.indicators import hypervolume

    spec = tomllib.loads((SUITE / "suite.toml").read_text())
    names = [i["name"] for i in spec["instances"] if "front" in i.get("lines", {})]
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instances", nargs="+", default=names, choices=names)
    args = parser.parse_args(argv)
    print(subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip(), flush=True)
    print(
        "| instance | lattice points | lattice HV | sweep points | sweep HV | union HV "
        "| lattice points dominated | sweep s |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for inst in spec["instances"]:
        if inst["name"] not in args.instances:
            continue
        lattice = np.asarray(json.loads((SUITE / inst["lines"]["front"]).read_text())["F"], float)
        problem = pathbench.load_problem(str(SUITE / inst["scenario"]), encoding="lines")
        start = time.perf_counter()
        run = pathbench.load_algorithm("danger-sweep").run(problem, seed=0)
        seconds = time.perf_counter() - start
        F = run.F
        if len(F) and not np.all(problem.evaluate(run.X).feasible):
            raise SystemExit(f"{inst['name']}: a sweep point is infeasible")
        ref = inst["hv_ref"]
        union = np.vstack([lattice, F])
        union = union[non_dominated(union)]
        dominated = (
            np.any(
                np.all(F[None] <= lattice[:, None], axis=2)
                & np.any(F[None] < lattice[:, None], axis=2),
                axis=1,
            ).sum()
            if len(F)
            else 0
        )
        print(
            f"| {inst['name']} | {len(lattice)} | {hypervolume(lattice, ref):.3f} | {len(F)} "
            f"| {hypervolume(F, ref) if len(F) else 0.0:.3f} | {hypervolume(union, ref):.3f} "
            f"| {dominated} | {seconds:.1f} |",
            flush=True,
        )
    print(subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
