"""A certificate for a front: an upper bound of the hypervolume any path can reach.

For a cap ``tau``, a path of danger degree at most ``tau`` avoids the open
disc of radius ``r_j(tau)`` around every source (``front.admissible_radii``).
A regular polygon inscribed in that circle (its vertices on the circle, here
a hair inside) lies in the closed disc, so its interior lies in the open
disc: such a path avoids the polygons' interiors too. The shortest path
among the obstacles and those polygons (``visibility.VisibilityGraph``,
exact up to its rounding tolerance) is therefore no longer than any path of
danger at most ``tau``: a lower bound ``lower(tau)`` of the length at that
cap. The bound is taken from the obstacles of the true problem (never
enlarged):

* polygon worlds: the world's polygons and bounds;
* rasters: the occupied cells themselves (one rectangle per run of occupied
  cells in a column) and the raster's extent within the bounds -- the
  world's rule blocks more (the corner where two occupied cells meet
  diagonally), so every path it accepts is free among the rectangles;
* the paper's "lines" encoding: the grid's occupied cells, in the S-T frame
  (``lines.grid_world(problem, drop=0)``). A lines path is a polyline
  S -> (x_i, y_i) -> T, and the grid's rule accepts a segment only when
  every cell of its column between its end rows is free; the segment then
  lies in the closed union of those free cells, which meets no interior of
  an occupied cell, and inside the band. So every feasible lines path is a
  free path of that world, and the free-path bound holds for it.

The caps are ``front.danger_levels(beta, levels)``, sorted:
``0 = t_0 < t_1 = exp(-beta) < ... < t_n = 1``. Since the shortest length
under a cap does not increase with the cap, ``lower`` is made monotone from
above: ``low_k = max_{j >= k} lower(t_j)`` (still at most the true shortest
length at ``t_k``). Any path P with danger ``D <= y`` and ``t_{k-1} < y <=
t_k`` has ``D <= t_k``, so its length is at least ``low_k``; for ``y > 1``,
at least ``low_n``. The region any set of paths dominates, within the
reference box ``[0, R_L] x [0, R_D]``, therefore lies in the staircase
``{(x, y): x >= low_k(y)}``, whose area is

    hv_upper = sum_k (t_k - t_{k-1}) (R_L - low_k)^+ + (R_D - 1) (R_L - low_n)^+

(the danger degree lies in [0, 1]). A cap with no path in the relaxation
has ``lower = inf`` and adds nothing. The lengths are multiplied by
``1 - LENGTH_SLACK`` against rounding. The bound is tight where the caps are
dense and the polygons fine: the gap to the true front's hypervolume comes
from the strips (a strip is credited with the length of its upper cap) and
from the polygons standing inside the discs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .front import admissible_radii, danger_levels
from .lines import grid_world
from .visibility import VisibilityGraph
from .worlds import PlainWorld, plain_world

__all__ = [
    "LENGTH_SLACK",
    "Certificate",
    "certify",
    "certificate_world",
    "hv_upper_bound",
    "inscribed_polygons",
    "lower_lengths",
    "strip_excess",
]

#: Relative slack taken off every lower length (rounding of the geometry).
LENGTH_SLACK = 1e-9
#: Radii of the inscribed polygons, relative (their vertices a hair inside the circle).
_INSIDE = 1.0 - 1e-12


def inscribed_polygons(centres, radii, sides: int) -> list[np.ndarray]:
    """Regular ``sides``-gons with their vertices on (a hair inside) the circles: each lies in
    its closed disc."""
    centres = np.asarray(centres, dtype=float).reshape(-1, 2)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    angles = 2.0 * np.pi * np.arange(sides) / sides
    unit = np.column_stack([np.cos(angles), np.sin(angles)])
    return [c + r * _INSIDE * unit for c, r in zip(centres, radii, strict=True) if r > 0]


def _raster_cells(
    raster, bounds
) -> tuple[tuple[np.ndarray, ...], tuple[float, float, float, float]]:
    """The occupied cells as rectangles (runs in a column) and the raster's extent in bounds."""
    occ = np.asarray(raster.occupied, dtype=bool)  # (rows, cols), row 0 at the bottom
    x0, y0 = (float(v) for v in raster.origin)
    res = float(raster.resolution)
    polygons = []
    for c in range(occ.shape[1]):
        column = np.r_[False, occ[:, c], False].astype(np.int8)
        edges = np.flatnonzero(np.diff(column))
        for r0, r1 in zip(edges[::2], edges[1::2], strict=True):
            xa, xb, ya, yb = x0 + c * res, x0 + (c + 1) * res, y0 + r0 * res, y0 + r1 * res
            polygons.append(np.array([[xa, ya], [xb, ya], [xb, yb], [xa, yb]]))
    extent = (x0, y0, x0 + occ.shape[1] * res, y0 + occ.shape[0] * res)
    box = (
        max(bounds[0], extent[0]),
        max(bounds[1], extent[1]),
        min(bounds[2], extent[2]),
        min(bounds[3], extent[3]),
    )
    return tuple(polygons), box


def certificate_world(problem) -> tuple[PlainWorld, str]:
    """The world whose free paths include every feasible path of ``problem``, and its name."""
    if getattr(problem, "encoding", "lines") == "lines":
        return grid_world(problem, drop=0.0), "lines grid: occupied cells, S-T frame"
    world = plain_world(problem.world)
    if world.raster is None:
        return world, "polygons"
    polygons, box = _raster_cells(world.raster, world.bounds)
    return (
        PlainWorld(
            world.start,
            world.target,
            box,
            polygons,
            None,
            world.positions,
            world.d_min,
            world.d_max,
            world.beta,
        ),
        "raster: occupied cells",
    )


def lower_lengths(world: PlainWorld, caps, sides: int, graph=None) -> np.ndarray:
    """``(len(caps),)`` lower bounds of the shortest length of a path of danger at most each
    cap (``inf`` where even the relaxation has no path)."""
    if graph is None:
        graph = VisibilityGraph(world.start, world.target, world.bounds, world.polygons)
    out = np.full(len(caps), np.inf)
    done: dict[bytes, float] = {}
    for k, tau in enumerate(np.asarray(caps, dtype=float)):
        radii = admissible_radii(float(tau), world.d_min, world.d_max, world.beta)
        active = radii > 0
        key = np.where(active, radii, 0.0).tobytes()
        if key not in done:
            path = graph.shortest_path(
                inscribed_polygons(world.positions[active], radii[active], sides)
            )
            length = np.inf if path is None else float(np.hypot(*np.diff(path, axis=0).T).sum())
            done[key] = length * (1.0 - LENGTH_SLACK)
        out[k] = done[key]
    return out


def hv_upper_bound(caps, lower, ref) -> float:
    """The staircase area of the module docstring: caps sorted from 0 to 1, ``lower`` their
    lower lengths, ``ref = (R_L, R_D)`` with ``R_D >= 1``."""
    caps = np.asarray(caps, dtype=float)
    lower = np.asarray(lower, dtype=float)
    order = np.argsort(caps)
    caps, lower = caps[order], lower[order]
    if caps[0] != 0.0 or caps[-1] != 1.0:
        raise ValueError("the caps must run from 0 to 1")
    r_len, r_dan = (float(v) for v in ref)
    low = np.maximum.accumulate(lower[::-1])[::-1]  # monotone: max over the caps above
    width = np.maximum(r_len - low, 0.0)  # inf lengths give 0
    strips = np.diff(np.minimum(caps, r_dan))
    return float((strips * width[1:]).sum() + max(r_dan - 1.0, 0.0) * width[-1])


@dataclass(frozen=True)
class Certificate:
    """``hv_upper`` and what it was computed from."""

    hv_upper: float
    provenance: dict


def strip_excess(caps, lower, ref) -> np.ndarray:
    """Per strip ``(t_{k-1}, t_k]`` (caps sorted), ``(t_k - t_{k-1}) (min(R_L, low_{k-1}) -
    low_k)^+``: how much the strip's credit would fall if the length at its lower cap held
    over the whole strip. It is large where the lower length jumps (a cap closing a passage);
    the refinement of :func:`certify` bisects the largest first. A priority, not a bound."""
    caps = np.asarray(caps, dtype=float)
    low = np.maximum.accumulate(np.asarray(lower, dtype=float)[::-1])[::-1]
    r_len = float(ref[0])
    top = np.minimum(low[:-1], r_len)
    with np.errstate(invalid="ignore"):
        rise = np.where(np.isfinite(low[1:]), np.maximum(top - low[1:], 0.0), 0.0)
    return np.diff(caps) * rise


def certify(
    problem, ref, *, levels: int = 32, sides: int = 128, refine: int = 64
) -> tuple[float, dict]:
    """``(hv_upper, provenance)``: an upper bound of the hypervolume at ``ref`` of any set of
    feasible paths of ``problem`` (a path-planning problem of either encoding).

    ``levels`` caps strictly inside ``(exp(-beta), 1)`` besides the
    breakpoints (``front.danger_levels``), then ``refine`` more, each the
    midpoint of the strip whose credit may exceed the truth most
    (:func:`strip_excess`: where the shortest length jumps, as when a cap
    closes a passage); the discs are replaced by inscribed regular
    ``sides``-gons. Every cap added can only lower the bound (the staircase
    over more caps lies inside the one over fewer). The provenance lists the
    method, the world, the parameters and the lower length at each cap.
    """
    world, kind = certificate_world(problem)
    graph = VisibilityGraph(world.start, world.target, world.bounds, world.polygons)
    caps = danger_levels(world.beta, levels)
    lower = lower_lengths(world, caps, sides, graph)
    for _ in range(int(refine)):
        excess = strip_excess(caps, lower, ref)
        if len(excess) == 0 or not excess.max() > 0:
            break
        k = int(np.argmax(excess))  # the strip (caps[k], caps[k + 1]]
        mid = 0.5 * (caps[k] + caps[k + 1])
        if not caps[k] < mid < caps[k + 1]:
            break
        caps = np.insert(caps, k + 1, mid)
        lower = np.insert(lower, k + 1, lower_lengths(world, [mid], sides, graph)[0])
    hv = hv_upper_bound(caps, lower, ref)
    provenance = {
        "method": "shortest free paths among the obstacles and inscribed polygons of the discs",
        "world": kind,
        "levels": int(levels),
        "refine": int(refine),
        "sides": int(sides),
        "ref": [float(v) for v in ref],
        "length_slack": LENGTH_SLACK,
        "caps": [float(c) for c in caps],
        "lower": [float(v) for v in lower],
        "caps_excess": float(strip_excess(caps, lower, ref).sum()),
    }
    return hv, provenance
