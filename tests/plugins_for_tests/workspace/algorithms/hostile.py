"""An algorithm whose runs return wrong fronts or crash the interpreter, on purpose.

``mode`` picks the fault: ``"ok"`` returns an honest front; ``"transpose"``
returns its F transposed (so only its shape, or only its values, betray
it); ``"zeros"`` claims F = [[0, 0]] beside an infeasible X; ``"dominated"``
adds a true but dominated point; ``"outside"`` a point beyond the bounds;
``"exit"`` calls ``os._exit(3)``; ``"segfault"`` sends itself SIGSEGV;
``"hang"`` sleeps for ever, ignoring SIGTERM (in a main thread).
"""

import os
import signal
import threading
import time

import numpy as np

from pathbench import Algorithm, Budget, RunResult
from pathbench.dominance import non_dominated

MODES = ("ok", "transpose", "zeros", "dominated", "outside", "exit", "segfault", "hang")


class Hostile(Algorithm):
    """Random search that returns a wrong front or crashes, as ``mode`` says."""

    name = "hostile"

    def __init__(self, mode: str = "ok", points: int = 2):
        if mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
        self.mode, self.points = mode, int(points)

    def default_budget(self, problem):
        return Budget(evaluations=64)

    def _honest(self, problem, rng, budget):
        X = problem.xl + rng.random((budget.value // 2, problem.n_var)) * (problem.xu - problem.xl)
        ev = problem.evaluate(X)
        X, F = X[ev.feasible], ev.F[ev.feasible]
        keep = non_dominated(F)
        X, F = X[keep], F[keep]
        _, first = np.unique(F, axis=0, return_index=True)
        X, F = X[np.sort(first)], F[np.sort(first)]
        return X[: self.points], F[: self.points]

    def _run(self, problem, *, rng, seed, budget, callback):
        if self.mode == "exit":
            os._exit(3)
        if self.mode == "segfault":
            os.kill(os.getpid(), signal.SIGSEGV)
        if self.mode == "hang":
            if threading.current_thread() is threading.main_thread():
                signal.signal(signal.SIGTERM, signal.SIG_IGN)
            while True:
                time.sleep(0.05)
        X, F = self._honest(problem, rng, budget)
        if self.mode == "transpose":
            F = F.T.copy()
        elif self.mode in ("zeros", "dominated"):
            n = budget.value // 2
            Xs = problem.xl + rng.random((n, problem.n_var)) * (problem.xu - problem.xl)
            ev = problem.evaluate(Xs)
            if self.mode == "zeros":
                worst = int(np.argmax(ev.violation))
                assert ev.violation[worst] > 0, "no infeasible point drawn"
                X, F = Xs[worst : worst + 1], np.zeros((1, 2))
            else:
                X, F = Xs[ev.feasible], ev.F[ev.feasible]  # true, but not all non-dominated
                assert not np.all(non_dominated(F)), "every point drawn is non-dominated"
        elif self.mode == "outside":
            X = X.copy()
            X[0, 0] = problem.xu[0] + 1.0
            F = problem.evaluate(X).F
        return RunResult(X=X, F=F, n_generations=1)


def register(registry):
    registry.add_algorithm("hostile", Hostile)
