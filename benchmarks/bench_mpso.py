"""MPSO's run time against pymoo's NSGA-II at equal evaluations, on one paper scenario.

Each repeat runs MPSO at the paper's budget (N = 50, 300 generations), then
NSGA-II (population 50) with as many evaluations as that MPSO run spent;
the two alternate in one process so that machine load hits both alike.
Prints the medians and their ratio (the target is MPSO <= 0.25 x NSGA-II).

    python benchmarks/bench_mpso.py [--repeats 5] [--scenario paper-exp1]
"""

from __future__ import annotations

import argparse
import statistics
import time

import pathbench
from pathbench import Budget


def compare(repeats: int = 5, scenario: str = "paper-exp1", generations: int = 300) -> dict:
    """Median wall times of MPSO and NSGA-II over ``repeats`` alternating runs, and their ratio."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.optimize import minimize

    if repeats < 1:
        raise ValueError(f"repeats must be >= 1, got {repeats}")
    problem = pathbench.load_problem(scenario)
    mpso = pathbench.load_algorithm("mpso", swarm_size=50)
    pymoo_problem = problem.to_pymoo()
    budget = Budget(generations=generations)

    # One untimed run of each, so that imports and first-call costs are not measured.
    mpso.run(problem, seed=10_000, budget=Budget(generations=5))
    minimize(pymoo_problem, NSGA2(pop_size=50), ("n_gen", 5), seed=10_000)

    mpso_times, nsga2_times, mpso_evals, nsga2_evals = [], [], [], []
    for seed in range(repeats):
        result = mpso.run(problem, seed=seed, budget=budget)
        mpso_times.append(result.wall_time)
        mpso_evals.append(result.n_evals)
        start = time.perf_counter()
        res = minimize(pymoo_problem, NSGA2(pop_size=50), ("n_eval", result.n_evals), seed=seed)
        nsga2_times.append(time.perf_counter() - start)
        nsga2_evals.append(int(res.algorithm.evaluator.n_eval))
    mpso_median = statistics.median(mpso_times)
    nsga2_median = statistics.median(nsga2_times)
    return {
        "scenario": scenario,
        "repeats": repeats,
        "generations": generations,
        "mpso_seconds": mpso_times,
        "nsga2_seconds": nsga2_times,
        "mpso_evaluations": mpso_evals,
        "nsga2_evaluations": nsga2_evals,
        "mpso_median": mpso_median,
        "nsga2_median": nsga2_median,
        "ratio": mpso_median / nsga2_median,
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="runs of each algorithm (default 5)")
    parser.add_argument("--scenario", default="paper-exp1", help="problem (default paper-exp1)")
    parser.add_argument("--generations", type=int, default=300, help="MPSO generations (300)")
    args = parser.parse_args(argv)
    out = compare(args.repeats, args.scenario, args.generations)
    print(f"{out['scenario']}: {out['repeats']} runs each, MPSO {out['generations']} generations")
    print(f"  MPSO    median {out['mpso_median']:.3f} s  evaluations {out['mpso_evaluations']}")
    print(f"  NSGA-II median {out['nsga2_median']:.3f} s  evaluations {out['nsga2_evaluations']}")
    print(f"  ratio MPSO / NSGA-II = {out['ratio']:.3f} (target <= 0.25)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
