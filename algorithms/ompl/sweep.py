"""The danger caps of the epsilon-constraint sweep, as plain numbers.

The sweep turns "minimise (length, danger)" into a few single-objective
problems: for a cap ``tau`` on the danger degree, every point within which a
source's danger ``F_j(d)`` exceeds ``tau`` is forbidden, which (``F_j``
falling with the distance ``d``) is an open disc of radius ``r_j(tau)``
around source ``j``; a path that stays out of every disc has danger at most
``tau``, and the planner minimises its length.
"""

from __future__ import annotations

import numpy as np

__all__ = ["cap_levels", "danger_radius"]


def danger_radius(tau: float, d_min, d_max, beta: float) -> np.ndarray:
    """(K,) radii ``r_j`` with ``F_j(d) > tau`` exactly when ``d < r_j``.

    ``F_j`` is 1 up to ``d_min_j``, ``exp(-beta (d - d_min_j) / (d_max_j - d_min_j))``
    between, and drops from ``exp(-beta)`` to 0 at ``d_max_j``. Hence
    ``r_j = d_max_j`` for ``tau < exp(-beta)`` (tau = 0 included: any
    positive danger is refused), ``r_j = d_min_j + (d_max_j - d_min_j) ln(1/tau) / beta``
    for ``exp(-beta) <= tau < 1``, and ``r_j = 0`` (no disc) for ``tau >= 1``.
    """
    d_min = np.asarray(d_min, dtype=float)
    d_max = np.asarray(d_max, dtype=float)
    if tau >= 1.0:
        return np.zeros_like(d_min)
    if tau < np.exp(-beta):
        return d_max.copy()
    return d_min + (d_max - d_min) * np.log(1.0 / tau) / beta


def cap_levels(n: int, breakpoints) -> list[float | None]:
    """The ``n`` danger caps of a sweep, ``None`` standing for "no cap", in solve order.

    ``breakpoints`` are the danger levels where the admissible radii jump
    (0, ``exp(-beta)`` and 1 for the paper's danger model). The caps are:
    no cap (the shortest path, whatever its danger); then ``n - 2`` levels
    spaced geometrically from the top breakpoint (1) down towards the
    smallest positive one (``exp(-beta)``), both excluded, which for the
    paper's model makes the disc radii evenly spaced between ``d_min`` and
    ``d_max``; and last ``tau = 0``, no danger at all. ``n = 1`` is the
    shortest path alone, ``n = 2`` adds the danger-free one.
    """
    if n < 1:
        raise ValueError(f"a sweep needs at least one cap, got {n}")
    levels = np.asarray(sorted(float(b) for b in breakpoints), dtype=float)
    positive = levels[levels > 0]
    if len(positive) == 0:
        raise ValueError("danger breakpoints hold no positive level")
    low, high = float(positive[0]), float(levels[-1])
    caps: list[float | None] = [None]
    if n >= 2:
        inner = n - 2
        fractions = np.arange(1, inner + 1) / (inner + 1)
        caps.extend(float(high * (low / high) ** f) for f in fractions)
        caps.append(0.0)
    return caps
