"""An exact reference: the Pareto front of a path problem with ordinates on a lattice."""

from __future__ import annotations

from pathbench.study import providers
from pathbench.study.providers import ReferenceProvider, needs_algorithm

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


def _check_levels(config, registry) -> list[tuple[str, str]]:
    levels = config["levels"]
    reasons = []
    if isinstance(levels, bool) or not isinstance(levels, int) or levels < 2:
        reasons.append(("levels", f"must be an integer of at least 2, got {levels!r}"))
    return reasons + needs_algorithm("lattice", "lattice", registry)


def _lattice_front(registry, entry, config):
    """The lattice with an ordinate in every grid row (``rows=True``): an empty front proves
    that no path of the problem is feasible."""
    return providers.algorithm_front(
        registry, entry, "lattice", levels=int(config["levels"]), rows=True
    )


def register(registry) -> None:
    registry.add_algorithm("lattice", LatticeSolver)
    registry.add_reference_provider(
        ReferenceProvider(
            "lattice",
            {"levels": 201},
            _lattice_front,
            _check_levels,
            "the exact (length, danger) front of each problem on a lattice of ordinates",
        )
    )
