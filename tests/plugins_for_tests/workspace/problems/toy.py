"""A small constrained bi-objective problem for the study tests."""

import numpy as np

from pathbench import Evaluation, Problem


class Toy(Problem):
    """Two conflicting quadratics with one linear constraint."""

    name = "toy"

    def __init__(self, n_var: int = 3, shift: float = 0.0):
        if not isinstance(n_var, int) or n_var < 2:
            raise ValueError(f"n_var must be an integer of at least 2, got {n_var!r}")
        self.n_var, self.n_constr = n_var, 1
        self.xl, self.xu = np.zeros(n_var), np.ones(n_var)
        self.shift = float(shift)
        self.default_generations = 5
        self.parameters = {"n_var": n_var, "shift": self.shift}

    def _evaluate(self, X):
        f1 = np.sum((X - self.shift) ** 2, axis=1)
        f2 = np.sum((X - 1.0) ** 2, axis=1)
        G = (X[:, 1] - 0.9)[:, None]
        return Evaluation(np.column_stack([f1, f2]), G)


def register(registry):
    registry.add_problem("toy", Toy)
