"""A random search whose runs can be made to raise, return NaN, hang or leave processes."""

import subprocess
import time

import numpy as np

from pathbench import Algorithm, Budget, Generation, RunResult
from pathbench.dominance import non_dominated

MODES = ("ok", "raise", "nan", "hang", "spawn")


class Search(Algorithm):
    """Random search keeping the feasible non-dominated points it has seen."""

    name = "search"

    def __init__(self, pop_size: int = 8, mode: str = "ok", delay: float = 0.0, pidfile: str = ""):
        if mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
        if not isinstance(pop_size, int) or pop_size < 1:
            raise ValueError(f"pop_size must be a positive integer, got {pop_size!r}")
        self.pop_size, self.mode, self.delay = pop_size, mode, float(delay)
        self.pidfile = pidfile

    def default_budget(self, problem):
        return Budget(generations=problem.default_generations or 5)

    def _run(self, problem, *, rng, seed, budget, callback):
        if self.mode == "spawn":  # a child and, through a shell, a grandchild, both left running
            child = subprocess.Popen(["sleep", "400"])
            shell = subprocess.Popen(["sh", "-c", "sleep 400 & echo $!"], stdout=subprocess.PIPE)
            grandchild = int(shell.stdout.readline())
            with open(self.pidfile, "a") as fh:
                fh.write(f"{child.pid} {grandchild}\n")
        if self.mode == "hang":
            while True:
                time.sleep(0.05)
        if budget.evaluations is not None:
            generations = budget.evaluations // self.pop_size
        else:  # generations, or as many as the seconds allow
            generations = budget.generations
        span = problem.xu - problem.xl
        X = np.empty((0, problem.n_var))
        F = np.empty((0, 2))
        history = []
        g = 0
        while g < generations if generations is not None else not budget.exhausted(problem):
            if self.delay:
                time.sleep(self.delay)
            Xn = problem.xl + rng.random((self.pop_size, problem.n_var)) * span
            ev = problem.evaluate(Xn)
            X = np.vstack([X, Xn[ev.feasible]])
            F = np.vstack([F, ev.F[ev.feasible]])
            keep = non_dominated(F)
            X, F = X[keep], F[keep]
            info = {"archive": float(len(F))}
            history.append(Generation(g, problem.count, F.copy(), info, problem.cpu_time()))
            if self.mode == "raise" and g == 1:
                raise RuntimeError("flaky search gave up on purpose")
            g += 1
        if self.mode == "nan":
            F = F.copy()
            F[0, 0] = np.nan
        return RunResult(X=X, F=F, history=history, n_generations=g)


def register(registry):
    registry.add_algorithm("search", Search)
