"""A per-process cache of occupancy grids, so that building the same problem again is cheap.

A study builds its problem afresh for every job; the occupancy grid (a
shapely intersection of every obstacle with the cells it may overlap) is
most of that cost. Grids are kept per process, keyed on everything they are
computed from, byte for byte: the obstacles' vertices in the S-T frame, the
line abscissae, the row edges and the area tolerance. A hit therefore
returns exactly what computing the grid again would. The cache holds the
last :data:`MAX_GRIDS` grids (least recently used out); the arrays it
returns are read-only, since every problem built from the same definition
shares them.
"""

from __future__ import annotations

import threading
from collections import OrderedDict

import numpy as np
import shapely

from .geometry import occupancy_grid

__all__ = ["MAX_GRIDS", "cached_occupancy_grid", "clear"]

MAX_GRIDS = 32

_grids: OrderedDict[tuple, tuple[np.ndarray, np.ndarray]] = OrderedDict()
_lock = threading.Lock()


def _key(obstacles, x_edges, y_edges, tolerance) -> tuple:
    def exact(a):
        a = np.ascontiguousarray(a, dtype=np.float64)
        return a.shape, a.tobytes()

    return (tuple(exact(v) for v in obstacles), exact(x_edges), exact(y_edges), float(tolerance))


def cached_occupancy_grid(obstacles, x_edges, y_edges, tolerance):
    """:func:`geometry.occupancy_grid` of the polygons with vertex arrays ``obstacles``, cached.

    Returns ``(occupied, owner)`` as read-only arrays.
    """
    key = _key(obstacles, x_edges, y_edges, tolerance)
    with _lock:
        hit = _grids.get(key)
        if hit is not None:
            _grids.move_to_end(key)
            return hit
    polygons = [shapely.Polygon(v) for v in obstacles]
    occupied, owner = occupancy_grid(polygons, x_edges, y_edges, tolerance)
    occupied.flags.writeable = False
    owner.flags.writeable = False
    with _lock:
        _grids[key] = (occupied, owner)
        _grids.move_to_end(key)
        while len(_grids) > MAX_GRIDS:
            _grids.popitem(last=False)
    return occupied, owner


def clear() -> None:
    """Forget every cached grid."""
    with _lock:
        _grids.clear()
