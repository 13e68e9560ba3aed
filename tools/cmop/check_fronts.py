"""Check cmop-v1's fronts against long runs of several solvers (a release check).

``python tools/cmop/check_fronts.py [evaluations]`` runs NSGA-II and SMS-EMOA (two
seeds each, 20,000 evaluations by default) on every member and prints, per member, the
largest additive epsilon (in range-normalised objectives) by which a run's point lies
beyond the stored front, and the largest ratio of a run's hypervolume to the front's.
A front is suspect when the first is well above its spacing or the second above 1.
"""

from __future__ import annotations

import sys

import numpy as np
from pathbench_plugins.problems.cmop import load_suite

import pathbench
from pathbench import Budget
from pathbench.indicators import hypervolume

SOLVERS = ("nsga2", "sms-emoa")


def main(evaluations: int = 20000) -> None:
    registry = pathbench.get_registry()
    for member in load_suite("cmop-v1").problems:
        front = member.reference()
        Z = front["F"]
        scale = Z.max(axis=0) - Z.min(axis=0)
        problem = registry.load_problem(member.name)
        gap, ratio = -np.inf, 0.0
        for name in SOLVERS:
            for seed in (0, 1):
                result = registry.load_algorithm(name).run(
                    problem, seed=seed, budget=Budget(evaluations=evaluations)
                )
                F = np.asarray(result.F)
                beyond = np.min(np.max((Z[None] - F[:, None]) / scale, axis=2), axis=1)
                gap = max(gap, float(beyond.max()))
                ratio = max(ratio, hypervolume(F, member.hv_ref) / front["hv"])
        print(f"{member.name:5s}  largest gap {gap:+.2e}  largest HV ratio {ratio:.5f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 20000)
