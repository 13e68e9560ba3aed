"""The free-path front of a world given as plain data (no problem, no encoding).

:func:`free_path_front` is the whole method on plain arrays: start, target,
bounds, obstacle polygons or an occupancy raster, danger sources and beta.
It picks the planner (visibility graph for polygons, corner-graph search and
string pulling for a raster), the exact checker, and runs the sweep.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from pathbench import ValidationError

from .front import SweepFront, danger_levels, sweep
from .grid import RasterPlanner
from .visibility import VisibilityGraph, circumscribed_polygons, frame_polygons

__all__ = ["PlainWorld", "RasterData", "free_path_front", "plain_world", "polygon_checker"]


@dataclass(frozen=True)
class RasterData:
    """An occupancy raster: ``occupied[r, c]`` with row 0 at the bottom."""

    occupied: np.ndarray
    origin: tuple[float, float]
    resolution: float


@dataclass(frozen=True)
class PlainWorld:
    """What the sweep needs of a world, as plain data."""

    start: np.ndarray
    target: np.ndarray
    bounds: tuple[float, float, float, float]
    polygons: tuple[np.ndarray, ...]
    raster: RasterData | None
    positions: np.ndarray  # (K, 2) danger sources
    d_min: np.ndarray
    d_max: np.ndarray
    beta: float


def polygon_checker(bounds, polygons, depth: float = 0.0):
    """Exact check (shapely): the polyline stays in ``bounds`` and enters no polygon's interior.

    The polygons are united first, with the outside of the bounds
    (:func:`frame_polygons`), so a path along the edge two obstacles share,
    or along an obstacle's edge on the bounds, is refused (it runs inside
    their union). With ``depth > 0`` a path is refused only where it enters
    the union shrunk by ``depth``: shapely's predicates on rounded
    coordinates see a path through a point where two obstacles' corners
    meet as entering them by 1e-16, which a tolerance far below any real
    feature of the world forgives.
    """
    box = shapely.box(*bounds)
    union = shapely.unary_union([shapely.Polygon(p) for p in (*polygons, *frame_polygons(bounds))])
    core = union if depth <= 0 else shapely.buffer(union, -depth, join_style="mitre")
    shapely.prepare(core)

    def check(path) -> bool:
        line = shapely.LineString(np.asarray(path, float))
        if not shapely.covers(box, line):
            return False
        return not shapely.relate_pattern(line, core, "T********")

    return check


def plain_world(world) -> PlainWorld:
    """A world with the World interface (``problem.world``) as plain data."""
    raster = None
    if world.raster is not None:
        r = world.raster
        raster = RasterData(np.asarray(r.occupied, bool), tuple(r.origin), float(r.resolution))
    s = world.sources
    xmin, ymin, xmax, ymax = world.bounds
    return PlainWorld(
        start=np.asarray(world.start, float),
        target=np.asarray(world.target, float),
        bounds=(float(xmin), float(ymin), float(xmax), float(ymax)),
        polygons=tuple(np.asarray(p, float) for p in world.polygons),
        raster=raster,
        positions=np.asarray(s.positions, float).reshape(-1, 2),
        d_min=np.asarray(s.d_min, float),
        d_max=np.asarray(s.d_max, float),
        beta=float(world.beta),
    )


def free_path_front(
    world: PlainWorld,
    *,
    levels: int = 64,
    sides: int = 64,
    checker=None,
    depth: float = 0.0,
    graph: VisibilityGraph | None = None,
    stop=None,
    planned: dict | None = None,
    checkers: dict | None = None,
) -> SweepFront:
    """The non-dominated (length, danger) paths of ``world`` found by the danger sweep.

    On a polygon world each disc is replaced by its circumscribed regular
    ``sides``-gon; on a raster world the map alone closes cells, the discs
    are kept exact in the line-of-sight test and their ``sides``-gons'
    vertices join the search (``grid.py``). ``levels`` caps
    lie strictly between ``exp(-beta)`` and 1, besides the breakpoints
    (:func:`danger_levels`).
    ``checker(path) -> bool``, when given, is required of every path on top
    of this module's own exact check (a World's ``exact_feasible``, say).
    ``depth`` is the polygon check's tolerance (:func:`polygon_checker`).
    ``graph`` is the world's :class:`VisibilityGraph` when already built (a
    polygon world; it is built here otherwise), ``stop`` the sweep's early stop
    and ``planned`` its cache of paths (:func:`front.sweep`). On a polygon
    world the exact check (the union of the obstacles, a tenth of a second on
    a fine lines grid) is built when the first path is checked, and kept in
    ``checkers`` when given (a run's sweeps share it).
    """
    start, target = np.asarray(world.start, float), np.asarray(world.target, float)
    caps = danger_levels(world.beta, levels)
    sources = (world.positions, world.d_min, world.d_max)
    if world.raster is not None:
        if len(world.polygons):
            raise ValidationError(
                "danger-sweep: a world with both a raster and polygons is not supported "
                f"(this one has a raster and {len(world.polygons)} polygons)"
            )
        raster = RasterPlanner(
            world.raster.occupied, world.raster.origin, world.raster.resolution, sides=sides
        )

        def planner(centres, radii):
            return raster.shortest_path(start, target, centres, radii)

        def own(path) -> bool:
            path = np.asarray(path, float)
            box = shapely.box(*world.bounds)
            inside = shapely.covers(box, shapely.LineString(path))
            return bool(inside and raster.segments_free(path[:-1], path[1:]).all())
    else:
        obstacles = tuple(np.asarray(p, float) for p in world.polygons)
        vis = (
            graph if graph is not None else VisibilityGraph(start, target, world.bounds, obstacles)
        )

        def planner(centres, radii):
            return vis.shortest_path(circumscribed_polygons(centres, radii, sides), stop=stop)

        kept = {} if checkers is None else checkers

        def own(path) -> bool:
            if "polygons" not in kept:
                kept["polygons"] = polygon_checker(world.bounds, obstacles, depth)
            return bool(kept["polygons"](path))

    def check(path) -> bool:
        return bool(own(path)) and (checker is None or bool(checker(path)))

    front = sweep(planner, check, sources, world.beta, caps, stop=stop, planned=planned)
    front.info.update(
        levels=levels, sides=sides, planner="raster" if world.raster is not None else "visibility"
    )
    return front
