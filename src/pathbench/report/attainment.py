"""Empirical attainment functions of the runs' final fronts, computed by moocore.

The EAF of an algorithm at a point z of objective space is the share of its
runs whose final front weakly dominates z (both objectives minimised). Its
k %-attainment surface bounds the region attained by at least k % of the
runs; the 50 % surface is the "median front". The EAF difference of two
algorithms, per region of objective space, is the share of the first's
runs attaining it minus that of the second's.

moocore counts the sets it is given; a run with an empty final front gives
it no point, so it is counted here: the k % surface is the level "attained
by at least ceil(k n / 100) of the n runs", and the difference is divided
by the runs of each side.
"""

from __future__ import annotations

import math

import moocore
import numpy as np

__all__ = ["attainment_surface", "eaf_difference"]


def _stacked(fronts: list[np.ndarray]) -> np.ndarray:
    """The non-empty fronts as rows ``f1, f2, set`` (sets numbered from 1)."""
    parts = [
        np.column_stack([np.asarray(F, float).reshape(-1, 2), np.full(len(F), i + 1.0)])
        for i, F in enumerate(fronts)
        if len(F)
    ]
    return np.vstack(parts) if parts else np.empty((0, 3))


def attainment_surface(fronts: list[np.ndarray], percentile: float = 50.0) -> np.ndarray:
    """The points of the ``percentile`` %-attainment surface of ``fronts`` (one per run),
    sorted by the first objective; empty when fewer runs than that attain anything."""
    n = len(fronts)
    if n == 0:
        return np.empty((0, 2))
    needed = max(1, math.ceil(percentile * n / 100.0 - 1e-9))
    data = _stacked(fronts)
    sets = np.unique(data[:, 2]).size
    if needed > sets:
        return np.empty((0, 2))
    surfaces = moocore.eaf(data[:, :2], data[:, 2])
    level = 100.0 * needed / sets  # moocore's levels are shares of the sets it was given
    points = surfaces[np.isclose(surfaces[:, 2], level), :2]
    return points[np.argsort(points[:, 0], kind="stable")]


def eaf_difference(left: list[np.ndarray], right: list[np.ndarray]) -> np.ndarray:
    """Rectangles ``x0, y0, x1, y1, d`` of objective space (``x1``, ``y1`` may be inf)
    where the EAF of the ``left`` runs minus that of the ``right`` runs is ``d`` (a share
    between -1 and 1). Empty when neither side has a point.

    moocore gives the difference in numbers of runs; to make it a difference of
    shares when the sides have different numbers of runs, each side's runs are
    repeated up to the least common multiple of the two numbers (the EAF, a
    share, is unchanged by that). A run with an empty front stands as one point
    beyond every real one, so that it is counted and attains nothing drawn.
    """
    if not left or not right:
        return np.empty((0, 5))
    real = [np.asarray(F, float).reshape(-1, 2) for F in (*left, *right) if len(F)]
    if not real:
        return np.empty((0, 5))
    stacked = np.vstack(real)
    beyond = stacked.max(axis=0) + 10.0 * (np.ptp(stacked, axis=0) + 1.0)  # far outside any view
    total = math.lcm(len(left), len(right))

    def side(fronts):
        filled = [F if len(F) else beyond[None, :] for F in fronts]
        return _stacked(filled * (total // len(fronts)))

    try:
        rect = np.asarray(moocore.eafdiff(side(left), side(right), rectangles=True), dtype=float)
    except ValueError as exc:  # moocore fails to shape an empty answer: no region differs
        if "size 0" not in str(exc):
            raise
        return np.empty((0, 5))
    if not len(rect):
        return np.empty((0, 5))
    rect = rect[(rect[:, 0] < beyond[0]) & (rect[:, 1] < beyond[1])].copy()
    rect[:, 4] /= total
    return rect
