"""A reference front of free paths: shortest paths under a sweep of danger caps."""

from __future__ import annotations

import importlib
import sys
import types
from typing import Any

from pathbench.study import providers
from pathbench.study.providers import ReferenceProvider, needs_algorithm

# Each public name and its submodule, imported when the name is first read (the
# submodules import scipy's optimisers and sparse graphs, which discovering the
# plugin does not need).
_SUBMODULES = {
    "certify": "certify",
    "hv_upper_bound": "certify",
    "inscribed_polygons": "certify",
    "lower_lengths": "certify",
    "SweepFront": "front",
    "admissible_radii": "front",
    "anytime_order": "front",
    "danger_levels": "front",
    "length_danger": "front",
    "sweep": "front",
    "RasterPlanner": "grid",
    "grid_world": "lines",
    "reduce_vertices": "simplify",
    "DangerSweep": "solver",
    "VisibilityGraph": "visibility",
    "circumscribed_polygons": "visibility",
    "shortest_path": "visibility",
    "PlainWorld": "worlds",
    "RasterData": "worlds",
    "free_path_front": "worlds",
    "plain_world": "worlds",
    "polygon_checker": "worlds",
}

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


class _Package(types.ModuleType):
    """This package, whose ``certify`` is the function even once its submodule ``certify`` is
    imported (importing a submodule sets the package's attribute of its name)."""

    def __setattr__(self, name: str, value: Any) -> None:
        if name == "certify" and isinstance(value, types.ModuleType):
            value = value.certify
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


def __getattr__(name: str) -> Any:
    if name not in _SUBMODULES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{_SUBMODULES[name]}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_SUBMODULES))


def _sweep_front(registry, entry, config):
    params = {k: v for k, v in config.items() if k != "provider"}
    return providers.algorithm_front(registry, entry, "danger-sweep", **params)


def register(registry) -> None:
    registry.add_algorithm(
        "danger-sweep",
        f"{__name__}.solver:DangerSweep",
        description="Best-known front of free paths: shortest paths under a sweep of danger caps.",
    )
    registry.add_reference_provider(
        ReferenceProvider(
            "sweep",
            {"levels": 64, "sides": 64},
            _sweep_front,
            lambda config, registry: needs_algorithm("sweep", "danger-sweep", registry),
            "the best-known front of free paths, from shortest paths under a sweep of danger caps",
        )
    )
