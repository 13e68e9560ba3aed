"""A reference front of free paths: shortest paths under a sweep of danger caps."""

from __future__ import annotations

from .certify import certify, hv_upper_bound, inscribed_polygons, lower_lengths
from .front import (
    SweepFront,
    admissible_radii,
    anytime_order,
    danger_levels,
    length_danger,
    sweep,
)
from .grid import RasterPlanner
from .lines import grid_world
from .simplify import reduce_vertices
from .solver import DangerSweep
from .visibility import VisibilityGraph, circumscribed_polygons, shortest_path
from .worlds import PlainWorld, RasterData, free_path_front, plain_world, polygon_checker

__all__ = [
    "DangerSweep",
    "PlainWorld",
    "RasterData",
    "RasterPlanner",
    "SweepFront",
    "VisibilityGraph",
    "admissible_radii",
    "certify",
    "anytime_order",
    "circumscribed_polygons",
    "danger_levels",
    "free_path_front",
    "hv_upper_bound",
    "inscribed_polygons",
    "grid_world",
    "length_danger",
    "lower_lengths",
    "plain_world",
    "polygon_checker",
    "reduce_vertices",
    "register",
    "shortest_path",
    "sweep",
]


def register(registry) -> None:
    registry.add_algorithm("danger-sweep", DangerSweep)
