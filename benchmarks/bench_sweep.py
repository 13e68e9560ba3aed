"""Time of the danger sweep on the paper's scenarios and on a 256 x 256 city map.

Paper scenarios: the ``danger-sweep`` algorithm (default parameters) against
the ``lattice`` solver (201 levels) run alternately on the same problem;
median wall times of whole runs and their ratio, front sizes, hypervolumes
for the reference (200, 2), and how many points of each front the other
dominates.

Boston_0_256 (the Moving AI city map bundled in ``problems/path_planning/maps``):
the whole run of ``danger-sweep`` (plan, encode, evaluate) on a waypoint
problem with the start and goal of the first pair of the map's "random-1"
scenario and four danger sources of this script's own (d_min 5, d_max 15
cells, beta 3) at 20, 40, 60 and 80 % of the straight segment, each moved
to the nearest free cell centre. Its peer is one Dijkstra search on the
map's corner graph (the sweep's unit of work), measured in the same run;
the shortest path found (cap 1) is compared with the scenario's octile
distance, which no any-angle path exceeds.

    python benchmarks/bench_sweep.py [--quick]

Prints ``uptime`` beside the numbers.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import pathbench
from pathbench.dominance import dominates
from pathbench.indicators import hypervolume

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ("paper-exp1", "paper-exp2")
REF = (200.0, 2.0)
BOSTON = "Boston_0_256.map"
# Octile distance of the first pair of Boston_0_256-random-1.scen (its last field).
BOSTON_OCTILE = 120.46803741


def _sweep_package(registry):
    module = registry.entry("algorithm", "danger-sweep").factory.__module__
    return sys.modules[module.rsplit(".", 1)[0]]


def _dominated(F, by) -> int:
    if len(F) == 0 or len(by) == 0:
        return 0
    return int(dominates(by[:, None, :], F[None, :, :]).any(axis=0).sum())


def measure_paper(repeats: int = 3) -> dict:
    """``{scenario: {...}}`` for the sweep and the lattice, alternating runs."""
    registry = pathbench.get_registry(ROOT)
    out = {}
    for name in SCENARIOS:
        problem = registry.load_problem(name)
        sweep = registry.load_algorithm("danger-sweep")
        lattice = registry.load_algorithm("lattice", levels=201)
        times = {"sweep": [], "lattice": []}
        for _ in range(repeats):
            s = sweep.run(problem, seed=0)
            lat = lattice.run(problem, seed=0)
            times["sweep"].append(s.wall_time)
            times["lattice"].append(lat.wall_time)
        t_s, t_l = statistics.median(times["sweep"]), statistics.median(times["lattice"])
        out[name] = {
            "sweep_s": t_s,
            "lattice_s": t_l,
            "ratio": t_s / t_l,
            "sweep_front": len(s.F),
            "lattice_front": len(lat.F),
            "sweep_hv": hypervolume(s.F, REF),
            "lattice_hv": hypervolume(lat.F, REF),
            "sweep_points_dominated_by_lattice": _dominated(s.F, lat.F),
            "lattice_points_dominated_by_sweep": _dominated(lat.F, s.F),
        }
    return out


def boston_problem(registry, waypoints: int):
    """The Boston problem of the module docstring (its scenario file written to a temporary
    folder)."""
    path = ROOT / "problems" / "path_planning" / "maps" / BOSTON
    base = registry.load_problem(
        str(path.with_name("Boston_0_256-random-1.scen")), pair=0, encoding="waypoints"
    )
    raster = base.world.raster
    start, goal = base.world.start, base.world.target
    free = np.argwhere(~raster.occupied) + 0.5  # (row, col) cell centres
    sources = []
    for t in (0.2, 0.4, 0.6, 0.8):
        p = start + t * (goal - start)
        row, col = free[np.argmin(np.hypot(free[:, 1] - p[0], free[:, 0] - p[1]))]
        sources.append(f"[[danger.sources]]\nat = [{col}, {row}]\nd_min = 5.0\nd_max = 15.0\n")
    text = (
        f'name = "boston-sweep"\nmap = "{path.as_posix()}"\n'
        f"start = [{start[0]}, {start[1]}]\ntarget = [{goal[0]}, {goal[1]}]\n"
        f'encoding = "waypoints"\nwaypoints = {waypoints}\n[danger]\nbeta = 3.0\n'
        + "".join(sources)
    )
    folder = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    scenario = folder / "boston.toml"
    scenario.write_text(text)
    return registry.load_problem(str(scenario))


def measure_boston(levels: int = 32, waypoints: int = 24, repeats: int = 1) -> dict:
    """The sweep on Boston end to end (plan, encode, evaluate) and one corner-graph search."""
    registry = pathbench.get_registry(ROOT)
    package = _sweep_package(registry)
    problem = boston_problem(registry, waypoints)
    raster = problem.world.raster
    planner = package.RasterPlanner(raster.occupied, raster.origin, raster.resolution)
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    def one_dijkstra():
        padded = np.pad(np.asarray(raster.occupied), 1, constant_values=False)
        src, dst, w, _ = planner._graph(padded)
        n = (planner.rows + 1) * (planner.cols + 1)
        graph = coo_matrix((w, (src, dst)), shape=(n, n)).tocsr()
        dijkstra(graph, directed=False, indices=0)

    algorithm = registry.load_algorithm("danger-sweep", levels=levels)
    sweep_times, peer_times = [], []
    for _ in range(repeats):
        result = algorithm.run(problem, seed=0)
        sweep_times.append(result.wall_time)
        t = time.perf_counter()
        one_dijkstra()
        peer_times.append(time.perf_counter() - t)
    t_s, t_p = statistics.median(sweep_times), statistics.median(peer_times)
    return {
        "levels": levels,
        "waypoints": waypoints,
        "searches": result.info["searches"],
        "sweep_s": t_s,
        "dijkstra_s": t_p,
        "ratio": t_s / t_p,
        "free_front": result.info["free_front_size"],
        "front": len(result.F),
        "shortest": float(result.F[0, 0]) if len(result.F) else float("nan"),
        "shortest_over_octile": float(result.F[0, 0]) / BOSTON_OCTILE
        if len(result.F)
        else float("nan"),
        "rejected": result.info["rejected"],
    }


def uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return "uptime not available"


def markdown(paper: dict, boston: dict, repeats: int) -> str:
    lines = [
        f"Danger sweep (median of {repeats}); `uptime`: {uptime()}",
        "",
        "| scenario | sweep | lattice (201) | ratio | sweep front | lattice front | "
        "sweep HV | lattice HV | sweep pts dominated by lattice | lattice pts dominated by "
        "sweep |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for name, r in paper.items():
        lines.append(
            f"| {name} | {r['sweep_s']:.2f} s | {r['lattice_s']:.2f} s | {r['ratio']:.1f} | "
            f"{r['sweep_front']} | {r['lattice_front']} | {r['sweep_hv']:.4f} | "
            f"{r['lattice_hv']:.4f} | {r['sweep_points_dominated_by_lattice']} | "
            f"{r['lattice_points_dominated_by_sweep']} |"
        )
    b = boston
    lines += [
        "",
        f"Boston_0_256, waypoint encoding (K = {b['waypoints']}), {b['levels']} levels "
        f"({b['searches']} searches): sweep {b['sweep_s']:.1f} s, one corner-graph Dijkstra "
        f"{b['dijkstra_s']:.3f} s (ratio {b['ratio']:.0f}); free front {b['free_front']} "
        f"points, {b['rejected']} rejected by the exact checks, {b['front']} after encoding; "
        f"shortest {b['shortest']:.3f} = {b['shortest_over_octile']:.4f} x the octile distance.",
    ]
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one timed run per case")
    args = parser.parse_args(argv)
    repeats = 1 if args.quick else 3
    paper = measure_paper(repeats)
    boston = measure_boston(repeats=1 if args.quick else 2)
    print(markdown(paper, boston, repeats))


if __name__ == "__main__":
    main()
