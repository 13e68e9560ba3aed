"""Time of the danger sweep on the paper's scenarios and on a 256 x 256 city map.

Paper scenarios: the ``danger-sweep`` algorithm (default parameters) against
the ``lattice`` solver (201 levels) run alternately on the same problem;
median wall times of whole runs and their ratio, front sizes, hypervolumes
for the reference (200, 2), and how many points of each front the other
dominates.

Boston_0_256 (a Moving AI city map, ``benchmarks/data/``): the free-path
front of a raster world with the start and goal of the first line of the
map's "random-1" scenario and four danger sources of this script's own
(d_min 5, d_max 15 cells, beta 3) at 20, 40, 60 and 80 % of the straight
segment, each moved to the nearest free cell centre. Its peer is one
Dijkstra search on the map's corner graph (the sweep's unit of work),
measured in the same run; the shortest path found (cap 1) is compared with
the scenario's octile distance, which no any-angle path exceeds.

    python benchmarks/bench_sweep.py [--quick]

Prints ``uptime`` beside the numbers.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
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
# First line of Boston_0_256-random-1.scen: start and goal (column, row from the top), octile.
BOSTON_START, BOSTON_GOAL, BOSTON_OCTILE = (144, 184), (45, 213), 120.46803741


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


def read_moving_ai(path: Path) -> np.ndarray:
    """A Moving AI ``.map`` as ``occupied[r, c]`` with row 0 at the bottom."""
    lines = path.read_text().splitlines()
    height = int(lines[1].split()[1])
    width = int(lines[2].split()[1])
    rows = lines[4 : 4 + height]
    grid = np.array([[ch not in ".G" for ch in row[:width]] for row in rows], dtype=bool)
    return grid[::-1].copy()


def boston_world(package):
    """The plain-data raster world of the module docstring."""
    candidates = [
        ROOT / "problems" / "path_planning" / "maps" / BOSTON,
        ROOT / "benchmarks" / "data" / BOSTON,
    ]
    path = next(p for p in candidates if p.exists())
    occupied = read_moving_ai(path)
    height = occupied.shape[0]

    def centre(col, row_from_top):
        return np.array([col + 0.5, height - 1 - row_from_top + 0.5])

    start, goal = centre(*BOSTON_START), centre(*BOSTON_GOAL)
    free = np.argwhere(~occupied) + 0.5  # (row, col) centres
    positions = []
    for t in (0.2, 0.4, 0.6, 0.8):
        p = start + t * (goal - start)
        nearest = free[np.argmin(np.hypot(free[:, 1] - p[0], free[:, 0] - p[1]))]
        positions.append([nearest[1], nearest[0]])
    k = len(positions)
    return package.PlainWorld(
        start,
        goal,
        (0.0, 0.0, float(occupied.shape[1]), float(height)),
        (),
        package.RasterData(occupied, (0.0, 0.0), 1.0),
        np.array(positions),
        np.full(k, 5.0),
        np.full(k, 15.0),
        3.0,
    ), path


def measure_boston(levels: int = 32, repeats: int = 1) -> dict:
    registry = pathbench.get_registry(ROOT)
    package = _sweep_package(registry)
    world, path = boston_world(package)
    planner = package.RasterPlanner(world.raster.occupied, world.raster.origin, 1.0)
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    def one_dijkstra():
        padded = np.pad(world.raster.occupied, 1, constant_values=False)
        src, dst, w, _ = planner._graph(padded)
        n = (planner.rows + 1) * (planner.cols + 1)
        graph = coo_matrix((w, (src, dst)), shape=(n, n)).tocsr()
        dijkstra(graph, directed=False, indices=0)

    sweep_times, peer_times = [], []
    for _ in range(repeats):
        t = time.perf_counter()
        front = package.free_path_front(world, levels=levels)
        sweep_times.append(time.perf_counter() - t)
        t = time.perf_counter()
        one_dijkstra()
        peer_times.append(time.perf_counter() - t)
    t_s, t_p = statistics.median(sweep_times), statistics.median(peer_times)
    return {
        "map": str(path.relative_to(ROOT)),
        "levels": levels,
        "caps": front.info["caps"],
        "sweep_s": t_s,
        "dijkstra_s": t_p,
        "ratio": t_s / t_p,
        "front": len(front.F),
        "shortest": float(front.F[0, 0]),
        "shortest_over_octile": float(front.F[0, 0]) / BOSTON_OCTILE,
        "rejected": front.info["rejected"],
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
        f"Boston_0_256 ({b['map']}), {b['caps']} caps: sweep {b['sweep_s']:.1f} s, "
        f"one corner-graph Dijkstra {b['dijkstra_s']:.3f} s (ratio {b['ratio']:.0f}); "
        f"front {b['front']} points, "
        f"{b['rejected']} paths rejected by the exact check; shortest path {b['shortest']:.3f} "
        f"= {b['shortest_over_octile']:.4f} x the octile distance.",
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
