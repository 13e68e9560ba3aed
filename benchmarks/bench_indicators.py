"""Time the indicators and statistics of a synthetic study.

3 algorithms x 2 problems x 30 runs, each run a front of 0 to 100 points
near a convex trade-off inside the paper's reference point (200, 2). The
timed part computes every indicator of every run, the summary, the pairwise
tests, Friedman's test, a bootstrap interval per group and the coverage
matrix in both readings.

    python benchmarks/bench_indicators.py
"""

from __future__ import annotations

import time

import numpy as np
import pandas as pd

from pathbench import indicators, stats
from pathbench.dominance import non_dominated

ALGORITHMS = ("mpso", "wmpso", "nsga2")
PROBLEMS = ("exp1", "exp2")
RUNS = 30
MAX_POINTS = 100
REF = np.array([200.0, 2.0])


def synthetic_fronts(seed: int = 0) -> dict[str, dict[str, list[np.ndarray]]]:
    """problem -> algorithm -> one front per run; some fronts are empty or tiny."""
    rng = np.random.default_rng(seed)
    fronts: dict[str, dict[str, list[np.ndarray]]] = {}
    for problem in PROBLEMS:
        fronts[problem] = {}
        for quality, algorithm in enumerate(ALGORITHMS):
            runs = []
            for _ in range(RUNS):
                n = int(rng.integers(0, MAX_POINTS + 1))
                t = rng.random(n)
                length = 40.0 + 100.0 * t + rng.normal(0.0, 3.0, n) + 5.0 * quality
                danger = 1.6 * (1.0 - t) ** 2 + np.abs(rng.normal(0.0, 0.05, n))
                front = np.column_stack([length, danger])
                runs.append(front[non_dominated(front)])
            fronts[problem][algorithm] = runs
    return fronts


def study_statistics(fronts: dict[str, dict[str, list[np.ndarray]]]) -> dict[str, object]:
    """Every indicator of every run, then every statistic of pathbench.stats over them."""
    rows = []
    out: dict[str, object] = {"coverage": {}, "bootstrap": {}}
    for problem, by_algorithm in fronts.items():
        pooled = np.concatenate([F for runs in by_algorithm.values() for F in runs])
        reference = pooled[non_dominated(pooled)]
        for algorithm, runs in by_algorithm.items():
            for run, F in enumerate(runs):
                values = {
                    "hypervolume": indicators.hypervolume(F, REF),
                    "spacing": indicators.spacing(F),
                    "igd_plus": indicators.igd_plus(F, reference),
                    "front_size": indicators.front_size(F),
                }
                rows += [(problem, algorithm, run, k, v) for k, v in values.items()]
        df_problem = pd.DataFrame(
            [r for r in rows if r[0] == problem and r[3] == "hypervolume"], columns=stats.COLUMNS
        )
        best = stats.best_runs(df_problem, problem)
        out["coverage"][problem] = stats.coverage_matrix(by_algorithm, best=best)
    df = pd.DataFrame(rows, columns=stats.COLUMNS)
    out["summary"] = stats.summary(df)
    out["feasible"] = stats.feasible_share(df)
    out["pairwise"] = stats.pairwise(df)
    out["friedman"] = stats.friedman(df, "hypervolume")
    for (problem, algorithm), group in df[df["indicator"] == "hypervolume"].groupby(
        ["problem", "algorithm"]
    ):
        out["bootstrap"][problem, algorithm] = stats.bootstrap_median_ci(group["value"])
    return out


def run_benchmark(seed: int = 0) -> float:
    """Seconds spent on the indicators and statistics of the synthetic study."""
    fronts = synthetic_fronts(seed)
    start = time.perf_counter()
    study_statistics(fronts)
    return time.perf_counter() - start


def main() -> None:
    study_statistics(synthetic_fronts(1))  # warm imports and caches
    seconds = min(run_benchmark(seed) for seed in range(3))
    runs = len(ALGORITHMS) * len(PROBLEMS) * RUNS
    print(
        f"indicators and statistics of {len(ALGORITHMS)} algorithms x {len(PROBLEMS)} problems"
        f" x {RUNS} runs ({runs} fronts of up to {MAX_POINTS} points): {seconds:.3f} s"
        " (best of 3)"
    )


if __name__ == "__main__":
    main()
