"""A reference front of free paths: shortest paths under a sweep of danger caps."""

from __future__ import annotations

from pathbench.study import providers
from pathbench.study.providers import ReferenceProvider, needs_algorithm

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


def _sweep_front(registry, entry, config):
    params = {k: v for k, v in config.items() if k != "provider"}
    return providers.algorithm_front(registry, entry, "danger-sweep", **params)


def register(registry) -> None:
    registry.add_algorithm("danger-sweep", DangerSweep)
    registry.add_reference_provider(
        ReferenceProvider(
            "sweep",
            {"levels": 64, "sides": 64},
            _sweep_front,
            lambda config, registry: needs_algorithm("sweep", "danger-sweep", registry),
            "the best-known front of free paths, from shortest paths under a sweep of danger caps",
        )
    )
