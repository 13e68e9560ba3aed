"""An exact reference: the Pareto front of a path problem with ordinates on a lattice."""

from __future__ import annotations

from .solver import LatticeSolver
from .sweep import LatticeFront, pareto_sweep, shortest_under_cap
from .tables import SegmentTables, path_model, segment_tables

__all__ = [
    "LatticeFront",
    "LatticeSolver",
    "SegmentTables",
    "pareto_sweep",
    "path_model",
    "register",
    "segment_tables",
    "shortest_under_cap",
]


def register(registry) -> None:
    registry.add_algorithm("lattice", LatticeSolver)
