"""The initial population of a pymoo algorithm for ``init = "random" | "seeded"``.

``random`` keeps pymoo's own ``FloatRandomSampling`` (the algorithm's
default, so a cold start is the run it always was). ``seeded`` hands pymoo a
:class:`SeededSampling` bound to the pathbench problem, which asks the
problem's ``seed_paths`` for the vectors, drawing from the generator pymoo
passes (the run's own). The seeds are evaluated by pymoo as any initial
population is, through the counted problem, so they are in the budget.
"""

from __future__ import annotations

import functools

from pathbench.warmstart import initial_population, refuse_unseedable

__all__ = ["seeded_sampling_class", "sampling_options"]


def sampling_options(init: str, problem, where: str) -> dict:
    """Keyword arguments for the pymoo algorithm's constructor: none for a cold start."""
    if init == "random":
        return {}
    refuse_unseedable(problem, where)
    return {"sampling": seeded_sampling_class()(problem, where)}


class _SeededSampling:
    """pymoo sampling that returns ``problem.seed_paths(n, random_state)``."""

    def __init__(self, problem, where: str):
        super().__init__()
        self.source = problem
        self.where = where

    def _do(self, problem, n_samples, *args, random_state=None, **kwargs):
        return initial_population(
            self.source, int(n_samples), random_state, "seeded", where=self.where
        )

    def __deepcopy__(self, memo):
        # The adapter deep-copies the pymoo algorithm before each run; the problem
        # it seeds from is the run's own and must stay shared, not copied.
        return type(self)(self.source, self.where)


@functools.cache
def seeded_sampling_class() -> type:
    """``SeededSampling``, a pymoo ``Sampling`` subclass (built on first use)."""
    from pymoo.core.sampling import Sampling

    return type(
        "SeededSampling",
        (_SeededSampling, Sampling),
        {"__doc__": _SeededSampling.__doc__, "__module__": __name__},
    )
