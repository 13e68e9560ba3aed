"""Cold and warm starts: the ``init`` parameter that population-based algorithms share.

``init = "random"`` (every algorithm's default, and the paper's) draws the
initial population uniformly in the problem's box. ``init = "seeded"`` asks
the problem for it: a problem that offers ``seed_paths(n, rng)`` returns
``n`` decision vectors (the path problems draw them around routes a graph
search finds). A warm start is a different track from a cold start: the
study's labels say so (``nsga2[init=seeded]``) and the report marks the rows.

Seeds are not evaluations: a problem's ``seed_paths`` must not evaluate
objectives or constraints outside the counted problem; whatever the
algorithm then evaluates of the seeds is counted in its budget as usual.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from .abilities import Seedable
from .errors import ValidationError

__all__ = ["INITS", "WARM", "initial_population", "is_warm", "refuse_unseedable"]

#: The values of ``init``, the default first.
INITS = ("random", "seeded")
#: The parameter and value of a warm start.
WARM = ("init", "seeded")


def is_warm(params: Mapping[str, Any] | None) -> bool:
    """Whether parameters ask for a warm start."""
    return params is not None and params.get(WARM[0]) == WARM[1]


def refuse_unseedable(problem, where: str) -> None:
    """Raise :class:`ValidationError` when ``problem`` cannot seed a population."""
    if not isinstance(problem, Seedable):
        name = getattr(problem, "name", "") or type(problem).__name__
        raise ValidationError(
            f"{where}: init='seeded' needs a problem that offers seed_paths(n, rng); "
            f"problem {name!r} does not (use init='random')"
        )


def initial_population(
    problem, n: int, rng: np.random.Generator, init: str, *, where: str
) -> np.ndarray:
    """``n`` initial decision vectors ``(n, n_var)`` for ``init``, inside the box.

    ``random``: ``xl + U[0, 1) (xu - xl)``, one ``rng.random((n, n_var))``
    draw. ``seeded``: ``problem.seed_paths(n, rng)``, checked for its shape
    and finiteness and clipped to the box.
    """
    xl = np.asarray(problem.xl, dtype=float)
    xu = np.asarray(problem.xu, dtype=float)
    if init == "random":
        return xl + rng.random((n, problem.n_var)) * (xu - xl)
    if init != "seeded":
        raise ValueError(f"{where}: init must be one of {INITS}, got {init!r}")
    refuse_unseedable(problem, where)
    X = np.asarray(problem.seed_paths(n, rng), dtype=float)
    if X.shape != (n, problem.n_var) or not np.all(np.isfinite(X)):
        raise RuntimeError(
            f"{where}: {problem.name}.seed_paths({n}, rng) returned an array of shape "
            f"{X.shape}{'' if np.all(np.isfinite(X)) else ' with non-finite values'}; "
            f"expected ({n}, {problem.n_var}) finite values"
        )
    return np.clip(X, xl, xu)
