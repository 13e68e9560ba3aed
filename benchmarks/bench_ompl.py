"""OMPL's planners against pymoo's NSGA-II on paper-exp1 at the same budget.

Every algorithm gets ``Budget(evaluations=E)`` (16 000 by default, the OMPL
planners' default): NSGA-II spends it on problem evaluations, an OMPL
planner on segment checks plus one evaluation per solve of its sweep (see
``algorithms/ompl/solver.py``). For each algorithm, over the same seeds, the
median wall time and its ratio to NSGA-II's (measured in the same run,
alternating algorithms seed by seed), the median hypervolume (reference
(200, 2)) and IGD+ to the lattice solver's exact front on 201 levels, and
the median front size. The machine's load (``uptime``) is printed with the
table, since every timing here shares the machine with whatever else runs.

    python benchmarks/bench_ompl.py [--quick] [--evaluations E] [--caps N] [--encoding waypoints]

With ``--encoding waypoints`` every algorithm runs on paper-exp1 in the
waypoints encoding (8 free waypoints) and IGD+ is still taken to the lattice
front of the lines encoding (a front of a more restricted problem).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
from pathlib import Path

import pathbench
from pathbench import Budget
from pathbench.indicators import hypervolume, igd_plus

ROOT = Path(__file__).resolve().parents[1]
PEER = "nsga2"
PLANNERS = (
    "ompl-rrtstar",
    "ompl-informed-rrtstar",
    "ompl-bitstar",
    "ompl-aorrtc",
    "ompl-fmt",
    "ompl-rrtconnect",
)
REF = (200.0, 2.0)


def compare(
    evaluations: int = 16_000,
    seeds=range(3),
    caps: int = 8,
    scenario: str = "paper-exp1",
    encoding: str = "lines",
) -> dict:
    """``{algorithm: {"seconds", "ratio", "hv", "igd_plus", "front"}}`` (medians over seeds)."""
    registry = pathbench.get_registry(ROOT)
    names = [PEER] + [n for n in PLANNERS if n in registry.names("algorithm")]
    lines = registry.load_problem(scenario)
    exact = registry.load_algorithm("lattice", levels=201).run(lines, seed=0).F
    problem = lines if encoding == "lines" else registry.load_problem(scenario, encoding=encoding)
    budget = Budget(evaluations=evaluations)
    runs: dict[str, list] = {n: [] for n in names}
    for seed in seeds:
        for name in names:
            params = {} if name == PEER else {"caps": caps}
            runs[name].append(
                registry.load_algorithm(name, **params).run(problem, seed=seed, budget=budget)
            )
    peer_time = statistics.median(r.wall_time for r in runs[PEER])
    out = {}
    for name, results in runs.items():
        seconds = statistics.median(r.wall_time for r in results)
        out[name] = {
            "seconds": seconds,
            "ratio": seconds / peer_time,
            "hv": statistics.median(hypervolume(r.F, REF) if len(r.F) else 0.0 for r in results),
            "igd_plus": statistics.median(
                igd_plus(r.F, exact) if len(r.F) else float("inf") for r in results
            ),
            "front": statistics.median(len(r.F) for r in results),
        }
    return out


def _uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "load average " + " ".join(f"{v:.2f}" for v in os.getloadavg())


def markdown(result: dict, evaluations: int, n_seeds: int, caps: int, encoding="lines") -> str:
    lines = [
        f"paper-exp1 ({encoding}), Budget(evaluations={evaluations}), median of {n_seeds} seeds, "
        f"OMPL caps={caps}; hypervolume for the reference {REF}, IGD+ to the lattice front "
        f"(201 levels); time ratio to {PEER} measured in the same run",
        "",
        "| algorithm | time | time / nsga2 | hypervolume | IGD+ | front points |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for name, r in result.items():
        lines.append(
            f"| {name} | {r['seconds']:.2f} s | {r['ratio']:.2f} | {r['hv']:.2f} | "
            f"{r['igd_plus']:.3f} | {r['front']:g} |"
        )
    lines += ["", f"`uptime`: {_uptime()}"]
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one seed instead of three")
    parser.add_argument("--evaluations", type=int, default=16_000)
    parser.add_argument("--caps", type=int, default=8)
    parser.add_argument("--encoding", choices=("lines", "waypoints"), default="lines")
    args = parser.parse_args(argv)
    seeds = range(1 if args.quick else 3)
    result = compare(args.evaluations, seeds, args.caps, encoding=args.encoding)
    print(markdown(result, args.evaluations, len(seeds), args.caps, args.encoding))


if __name__ == "__main__":
    main()
