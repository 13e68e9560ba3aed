"""How evaluation cost and scenario set-up grow with the number of obstacles and of lines.

Obstacles: the ``random`` problem with 6, 60 and 600 obstacles (same seed,
same grid, same random paths). Lines: ``paper-exp1`` with ``lines`` = 9, 19,
49 and 99. Each number is the median of repeats; ratios are to the smallest
case of the same run, so machine speed cancels.

    python benchmarks/bench_scaling.py [--quick]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

import pathbench

ROOT = Path(__file__).resolve().parents[1]
OBSTACLES = (6, 60, 600)
LINES = (9, 19, 49, 99)
# Evaluation cost should not depend on the number of obstacles (grid prefix sums).
OBSTACLE_TARGET = 1.2


def _median_time(fn, repeats: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _case(build, batch: int, repeats: int, seed: int) -> dict:
    setup = _median_time(build, repeats)
    problem = build()
    X = np.random.default_rng(seed).uniform(problem.xl, problem.xu, (batch, problem.n_var))
    seconds = _median_time(lambda: problem.evaluate(X), repeats)
    return {"setup_s": setup, "eval_s": seconds, "us_per_path": seconds / batch * 1e6}


def measure(
    obstacles=OBSTACLES, lines=LINES, batch: int = 10_000, repeats: int = 5, seed: int = 0
) -> dict:
    """Set-up and evaluation times per case, with ratios to the first case of each series.

    Returns ``{"batch", "repeats", "obstacles": {n: case}, "lines": {m: case}}``
    where a case holds ``setup_s``, ``eval_s``, ``us_per_path``, ``eval_ratio``
    and ``setup_ratio``.
    """
    registry = pathbench.get_registry(ROOT)
    out = {"batch": batch, "repeats": repeats, "obstacles": {}, "lines": {}}
    for n in obstacles:

        def build(n=n):
            return registry.load_problem("random", obstacles=n, seed=seed)

        out["obstacles"][n] = _case(build, batch, repeats, seed)
    for m in lines:
        out["lines"][m] = _case(
            lambda m=m: registry.load_problem("paper-exp1", lines=m), batch, repeats, seed
        )
    for series in ("obstacles", "lines"):
        cases = out[series]
        first = cases[next(iter(cases))]
        for case in cases.values():
            case["eval_ratio"] = case["eval_s"] / first["eval_s"]
            case["setup_ratio"] = case["setup_s"] / first["setup_s"]
    return out


def markdown(result: dict) -> str:
    """The numbers of :func:`measure` as two Markdown tables."""
    lines = [
        f"Evaluation of {result['batch']:,} random paths and scenario set-up "
        f"(medians of {result['repeats']})",
        "",
        "| series | value | set-up | ratio | evaluation per path | ratio |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for series, label in (("obstacles", "obstacles (random)"), ("lines", "lines (paper-exp1)")):
        for value, case in result[series].items():
            lines.append(
                f"| {label} | {value} | {case['setup_s'] * 1e3:.1f} ms | "
                f"{case['setup_ratio']:.2f}x | "
                f"{case['us_per_path']:.3f} us | {case['eval_ratio']:.2f}x |"
            )
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, smaller batch")
    args = parser.parse_args(argv)
    result = measure(batch=2_000 if args.quick else 10_000, repeats=3 if args.quick else 7)
    print(markdown(result))


if __name__ == "__main__":
    main()
