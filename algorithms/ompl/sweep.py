"""The danger caps of the epsilon-constraint sweep, as plain numbers.

The sweep turns "minimise (length, danger)" into a few single-objective
problems: for a cap ``tau`` on the danger degree, every point within which a
source's danger ``F_j(d)`` exceeds ``tau`` is forbidden, which (``F_j``
falling with the distance ``d``) is an open disc of radius ``r_j(tau)``
around source ``j`` (``World.danger_radius``); a path that stays out of every
disc has danger at most ``tau``, and the planner minimises its length.
"""

from __future__ import annotations

import numpy as np

__all__ = ["cap_levels"]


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
