"""A reference front of free paths: shortest paths under a sweep of danger caps."""

from __future__ import annotations

from .front import SweepFront, admissible_radii, danger_levels, length_danger, sweep
from .grid import RasterPlanner
from .solver import DangerSweep, grid_world, problem_world
from .visibility import circumscribed_polygons, shortest_path
from .worlds import PlainWorld, RasterData, free_path_front, polygon_checker

__all__ = [
    "DangerSweep",
    "PlainWorld",
    "RasterData",
    "RasterPlanner",
    "SweepFront",
    "admissible_radii",
    "circumscribed_polygons",
    "danger_levels",
    "free_path_front",
    "grid_world",
    "length_danger",
    "polygon_checker",
    "problem_world",
    "register",
    "shortest_path",
    "sweep",
]


def register(registry) -> None:
    registry.add_algorithm("danger-sweep", DangerSweep)
