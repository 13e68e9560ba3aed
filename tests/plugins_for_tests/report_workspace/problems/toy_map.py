"""Problems of the report tests: one with a map (one square obstacle between S and T),
one without a draw method."""

import numpy as np

from pathbench import Evaluation, Problem


class Blind(Problem):
    """Two conflicting quadratics on three ordinates, with no map to draw."""

    name = "blind"

    def __init__(self, **overrides):
        self.n_var, self.n_constr = 3, 0
        self.xl, self.xu = np.full(3, -50.0), np.full(3, 50.0)
        self.parameters = dict(overrides)

    def _evaluate(self, X):
        return Evaluation(np.column_stack([np.sum(X**2, axis=1), np.sum((X - 1) ** 2, axis=1)]))


class ToyMap(Blind):
    """The same, drawn as paths through three ordinates around one square obstacle."""

    name = "toy"

    def draw(self, ax, X=None, *, grid=False, path_kwargs=None):
        ax.fill([40, 60, 60, 40], [-10, -10, 10, 10], color="0.5")
        ax.plot([0, 100], [0, 0], "k*", markersize=6)
        if X is not None:
            xs = np.linspace(0, 100, X.shape[1] + 2)
            for row in np.atleast_2d(X):
                ax.plot(xs, np.r_[0.0, row, 0.0], **(path_kwargs or {}))
        ax.set_xlabel("x (map units)")
        ax.set_ylabel("y (map units)")
        return ax


def register(registry):
    registry.add_problem("toy-map", ToyMap)
    registry.add_problem("blind", Blind)
