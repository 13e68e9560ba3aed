"""MPSO and WMPSO, the particle swarms of Gong, Zhang & Zhang (2011), as pathbench algorithms."""

from __future__ import annotations

from .swarm import MPSO, WMPSO

__all__ = ["MPSO", "WMPSO", "register"]


def register(registry) -> None:
    registry.add_algorithm("mpso", MPSO)
    registry.add_algorithm("wmpso", WMPSO)
