"""Cold starts under other violation measures: does a graded G with a slope through walls help?

The waypoint problem's constraint is G = the length of the path inside
obstacles. Along a wall it is flat (a segment crossing a one-cell wall
costs about 1 wherever it crosses), so a cold start that cuts a wall near a
door sees no gain in sliding toward the door. This experiment compares
measures that are all 0 exactly on the feasible paths (the feasible set,
the objectives and ``exact_check`` are the problem's own):

* ``length``: the problem's own G (the baseline);
* ``detour``: the problem's ``violation = "detour"`` (``detour.py``): over
  the blocked segments a -> b, their blocked length plus
  ``max(0, D(a, b) - |ab|)``, D the landmark lower bound of the grid
  distance between the ends;
* ``all-pairs``: the same with D the grid distance itself (all pairs of
  free cells; only maps of a few thousand free cells), to see what the
  bound loses;
* ``progress``: the grid distance to T from the last vertex of the path's
  free prefix, plus the path's blocked length.

The grid is the one ``detour.py`` uses (``seeding.search_of``); a point is
read at its cell, a point in a blocked cell at the nearest cell joined to T.
Each run is an algorithm (``init = "random"``) at its default budget; a run
is feasible when its front is non-empty and passes ``exact_check``.

    python benchmarks/bench_cold_violations.py [--maps room-32-32-4 ...]
        [--modes length detour all-pairs progress] [--algorithms mpso nsga2]
        [--seeds 5] [--workers 2]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

MODES = ("length", "detour", "all-pairs", "progress")
# All-pairs distances are kept for at most this many free cells (64 MB of float64 at 2,900).
DETOUR_CELLS = 3000


class TooLarge(ValueError):
    """The all-pairs distances of a map are too large to keep."""


def with_violation(problem, mode: str):
    """``problem`` with its G replaced by ``mode``'s measure (in place); returns it."""
    from problems.path_planning.detour import DetourField
    from scipy.sparse.csgraph import dijkstra

    from pathbench.problem import Evaluation

    if mode in ("length", "detour"):
        return problem  # the problem's own measures (detour: loaded with violation="detour")
    field = DetourField(problem)  # its grid, graph and cell-to-joined-cell map
    grid, graph = field.grid, field.graph
    if mode == "all-pairs":
        free = int((~grid.blocked).sum())
        if free > DETOUR_CELLS:
            raise TooLarge(f"all-pairs: {free} free cells, more than {DETOUR_CELLS}")
        keep = np.flatnonzero(~grid.blocked.ravel())
        sub = dijkstra(graph[keep][:, keep], directed=True)
        where = np.full(grid.blocked.size, -1)
        where[keep] = np.arange(len(keep))

        def distance(a, b):
            return sub[where[a], where[b]]
    elif mode == "progress":
        to_t = field.to_target
    else:
        raise SystemExit(f"unknown mode {mode!r}; one of {', '.join(MODES)}")
    inner = problem._evaluate

    def evaluate(X):
        ev = inner(X)
        pts = problem.to_world(X)
        seg = problem.world.segments_blocked(pts)
        blocked = seg > 0
        node = field.nearest[field.cells(pts)]
        if mode == "progress":
            last = np.where(blocked.any(axis=1), blocked.argmax(axis=1), pts.shape[1] - 1)
            g = to_t[node[np.arange(len(X)), last]] + seg.sum(axis=1)
            g = np.where(blocked.any(axis=1), g, 0.0)
        else:
            length = np.hypot(*np.diff(pts, axis=1).transpose(2, 0, 1))
            gap = np.maximum(distance(node[:, :-1], node[:, 1:]) - length, 0.0)
            g = np.where(blocked, seg + gap, 0.0).sum(axis=1)
        G = ev.G.copy()
        G[:, 0] = g
        return Evaluation(ev.F, G, ev.extras)

    problem._evaluate = evaluate
    return problem


def one_run(job):
    map_name, algo, mode, seed = job
    from bench_cold_starts import map_files

    import pathbench

    file, _, _ = map_files()[map_name]
    try:
        options = {"violation": "detour"} if mode == "detour" else {}
        problem = with_violation(pathbench.load_problem(str(file), **options), mode)
    except TooLarge:
        return None
    algorithm = pathbench.load_algorithm(algo)
    start = time.perf_counter()
    result = algorithm.run(problem, seed=seed, budget=algorithm.default_budget(problem))
    plain = pathbench.load_problem(str(file))
    feasible = bool(len(result.F)) and bool(np.all(plain.exact_check(result.X)))
    length = float(result.F[:, 0].min()) if len(result.F) else None
    return map_name, algo, mode, seed, feasible, length, time.perf_counter() - start


def main(argv=None) -> int:
    from bench_cold_starts import MAPS

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", nargs="+", default=["room-32-32-4", "maze-32-32-4"])
    parser.add_argument("--modes", nargs="+", default=list(MODES), choices=MODES)
    parser.add_argument("--algorithms", nargs="+", default=["mpso", "nsga2"])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    unknown = [m for m in args.maps if m not in MAPS]
    if unknown:
        parser.error(f"unknown map {unknown[0]!r}; one of {', '.join(MAPS)}")
    jobs = [
        (m, a, mode, seed)
        for m in args.maps
        for a in args.algorithms
        for mode in args.modes
        for seed in range(args.seeds)
    ]
    print(subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip(), flush=True)
    with ProcessPoolExecutor(args.workers) as pool:
        rows = [r for r in pool.map(one_run, jobs) if r is not None]
    print(subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip())
    print("| map | algorithm | violation | feasible runs | median shortest length | median s/run |")
    print("|---|---|---|---:|---:|---:|")
    for m in args.maps:
        for a in args.algorithms:
            for mode in args.modes:
                cell = [r for r in rows if r[:3] == (m, a, mode)]
                if not cell:
                    continue  # all-pairs on a map too large for it
                ok = [r[5] for r in cell if r[4]]
                med = f"{np.median(ok):.2f}" if ok else "-"
                secs = np.median([r[6] for r in cell])
                print(f"| {m} | {a} | {mode} | {len(ok)}/{len(cell)} | {med} | {secs:.1f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
