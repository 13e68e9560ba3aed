"""The danger sweep: shortest paths under a cap on the danger degree, for many caps.

A path's danger degree is ``DF = max_j F_j(d_j)`` with ``d_j`` its closest
approach to source ``j``. Each ``F_j`` is non-increasing in ``d``, so
``DF <= tau`` exactly when, for every source, ``F_j(d_j) <= tau``, that is
when the path avoids the open disc of radius ``r_j(tau)`` around the source
(:func:`admissible_radii`). For each cap of :func:`danger_levels` the sweep
asks a planner for the shortest path avoiding those discs, evaluates every
path found exactly (length and danger of the polyline), checks it exactly,
and keeps the non-dominated ones.

Exact: the evaluation of every returned path, and its feasibility check.
Approximate: the planners' paths around the discs (see ``visibility.py`` and
``grid.py``), and the caps, which are a finite grid: between two caps the
front is not explored.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from pathbench.dominance import non_dominated

from .visibility import Stopped

__all__ = [
    "DISC_MARGIN",
    "SweepFront",
    "admissible_radii",
    "anytime_order",
    "danger_levels",
    "length_danger",
    "sweep",
]

# Discs handed to the planners are this much (relative) larger than the
# admissible radius, so that rounding never puts a path a hair inside one
# (at the cap 0 that would make its danger jump from 0 to exp(-beta)).
DISC_MARGIN = 1e-9


# The cap just below 1: the discs of radius d_min (plus a hair), the limit of the graded part.
NEAR_ONE = 1.0 - 1e-9


def danger_levels(beta: float, levels: int) -> np.ndarray:
    """The caps swept, sorted: the breakpoints of the admissible radii and a grid between.

    The caps are 0 and ``exp(-beta)`` (no path has a danger degree strictly
    between them: each ``F_j`` jumps from ``exp(-beta)`` to 0 at ``d_max``,
    so both ask for the discs of radius ``d_max`` and share one search),
    ``levels`` caps evenly spaced strictly inside ``(exp(-beta), 1)``,
    ``NEAR_ONE`` (discs of radius ``d_min`` plus a hair: where the radius
    tends as the cap tends to 1) and 1 (no disc: the shortest path, whatever
    its danger).
    """
    low = float(np.exp(-beta))
    inner = low + (1.0 - low) * np.arange(1, levels + 1) / (levels + 1)
    return np.unique(np.concatenate([[0.0, low], inner, [NEAR_ONE, 1.0]]))


def admissible_radii(tau: float, d_min, d_max, beta: float) -> np.ndarray:
    """``(K,)`` radii ``r_j`` with ``F_j(d) > tau`` exactly when ``d < r_j``.

    ``r_j = d_max_j`` for ``0 <= tau <= exp(-beta)`` (``F_j`` is at least
    ``exp(-beta)`` below ``d_max`` and 0 from it on);
    ``r_j = d_min_j + (d_max_j - d_min_j) ln(1/tau) / beta`` for
    ``exp(-beta) <= tau < 1`` (the inverse of the graded part; it tends to
    ``d_min_j`` as ``tau`` tends to 1); ``r_j = 0`` for ``tau >= 1`` (no
    path is above the cap).
    """
    d_min = np.asarray(d_min, dtype=float)
    d_max = np.asarray(d_max, dtype=float)
    if tau >= 1.0:
        return np.zeros_like(d_min)
    if tau <= np.exp(-beta):
        return d_max.copy()
    return d_min + (d_max - d_min) * np.log(1.0 / tau) / beta


def length_danger(path, positions, d_min, d_max, beta: float) -> tuple[float, float]:
    """Length and danger degree of one polyline ``(V, 2)`` (docs/model.md's formulas, exactly)."""
    path = np.asarray(path, dtype=float)
    seg = np.diff(path, axis=0)
    length = float(np.hypot(seg[:, 0], seg[:, 1]).sum())
    positions = np.asarray(positions, dtype=float).reshape(-1, 2)
    if len(positions) == 0:
        return length, 0.0
    ap = positions[:, None, :] - path[None, :-1, :]  # (K, S, 2)
    dd = (seg * seg).sum(axis=1)
    t = np.where(dd > 0, (ap * seg).sum(axis=2) / np.where(dd > 0, dd, 1.0), 0.0)
    np.clip(t, 0.0, 1.0, out=t)
    g = ap - t[..., None] * seg[None]
    d = np.hypot(g[..., 0], g[..., 1]).min(axis=1)
    d_min, d_max = np.asarray(d_min, float), np.asarray(d_max, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        graded = np.exp(-beta * (d - d_min) / (d_max - d_min))
    danger = np.where(d <= d_min, 1.0, np.where(d >= d_max, 0.0, graded))
    return length, float(danger.max())


@dataclass
class SweepFront:
    """The non-dominated paths of a sweep, sorted by length, and what the sweep saw."""

    paths: list[np.ndarray]
    F: np.ndarray  # (n, 2) exact (length, danger) of each path
    caps: np.ndarray  # (n,) the cap under which each path was found
    info: dict = field(default_factory=dict)


Planner = Callable[[np.ndarray, np.ndarray], "np.ndarray | None"]
Checker = Callable[[np.ndarray], bool]


def anytime_order(n: int) -> list[int]:
    """The order in which the ``n`` sorted caps are visited: both ends first, then bisection.

    The last cap (1: no disc, the shortest path) and the first (0: no danger)
    come first; then, breadth first, the middle cap of each gap between caps
    already visited. Stopped after any number of caps, the caps visited are
    spread over the whole range, so the front found spans it.
    """
    if n <= 0:
        return []
    order = [n - 1] if n == 1 else [n - 1, 0]
    gaps = [(0, n - 1)]
    while gaps:
        nxt = []
        for lo, hi in gaps:
            if hi - lo < 2:
                continue
            mid = (lo + hi) // 2
            order.append(mid)
            nxt += [(lo, mid), (mid, hi)]
        gaps = nxt
    return order


def sweep(
    planner: Planner,
    checker: Checker,
    sources,
    beta: float,
    caps,
    stop: Callable[[], bool] | None = None,
    planned: dict | None = None,
) -> SweepFront:
    """Run ``planner(centres, radii)`` for every cap and keep the non-dominated checked paths.

    ``planner`` returns a polyline avoiding the open discs (or None);
    ``checker(path)`` is the exact feasibility check of the world (obstacles
    and bounds; the discs need no check, the danger is evaluated exactly).
    ``sources`` is ``(positions (K, 2), d_min (K,), d_max (K,))``. The caps
    are visited in :func:`anytime_order`; ``stop()``, when given, is asked
    before each cap, and a True ends the sweep there (the front of the caps
    visited, perhaps none, is returned; ``info["stopped"]`` says so). A
    planner may also raise :class:`Stopped` (its own reading of the stop,
    inside a search): that cap then counts as not visited and the sweep ends.
    ``planned`` caches the planner's paths by discs: given, it is read and
    filled, so that sweeps of one run sharing caps plan each only once.
    """
    positions, d_min, d_max = (np.asarray(a, dtype=float) for a in sources)
    positions = positions.reshape(-1, 2)
    paths: list[np.ndarray] = []
    rows: list[tuple[float, float]] = []
    found_caps: list[float] = []
    infeasible = unreachable = 0
    # Caps with the same discs share one search.
    planned = {} if planned is None else planned
    searches = 0
    caps = np.asarray(caps, dtype=float)
    visited = 0
    stopped = False
    for index in anytime_order(len(caps)):
        if stop is not None and stop():
            stopped = True
            break
        visited += 1
        tau = caps[index]
        radii = admissible_radii(float(tau), d_min, d_max, beta)
        active = radii > 0
        key = np.where(active, radii, 0.0).tobytes()
        if key not in planned:
            searches += 1
            try:
                planned[key] = planner(positions[active], radii[active] * (1.0 + DISC_MARGIN))
            except Stopped:
                visited -= 1
                stopped = True
                break
        path = planned[key]
        if path is None:
            unreachable += 1
            continue
        if not checker(path):
            infeasible += 1
            continue
        paths.append(path)
        rows.append(length_danger(path, positions, d_min, d_max, beta))
        found_caps.append(float(tau))
    # Back in the caps' order, so that the front does not depend on the order of the visits.
    by_cap = np.argsort(np.asarray(found_caps, dtype=float), kind="stable")
    paths = [paths[i] for i in by_cap]
    rows = [rows[i] for i in by_cap]
    found_caps = [found_caps[i] for i in by_cap]
    F = np.asarray(rows, dtype=float).reshape(-1, 2)
    info = {
        "caps": len(caps),
        "caps_visited": visited,
        "stopped": stopped,
        "searches": searches,
        "unreachable": unreachable,
        "rejected": infeasible,
        "paths": len(paths),
    }
    if len(F) == 0:
        return SweepFront([], F, np.empty(0), info)
    keep = np.flatnonzero(non_dominated(F))
    _, first = np.unique(F[keep], axis=0, return_index=True)
    keep = keep[np.sort(first)]
    keep = keep[np.lexsort((F[keep, 1], F[keep, 0]))]
    return SweepFront([paths[i] for i in keep], F[keep], np.asarray(found_caps)[keep], info)
