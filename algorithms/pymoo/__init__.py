"""pymoo's multi-objective algorithms as pathbench plugins (see ``adapter`` and ``catalog``)."""

from __future__ import annotations

from .adapter import PymooAlgorithm
from .catalog import ALGORITHMS

__all__ = ["PymooAlgorithm", "ALGORITHMS", "register"]


def register(registry) -> None:
    """Offer every algorithm of the catalogue under its name."""
    for cls in ALGORITHMS:
        registry.add_algorithm(cls.name, cls)
