"""OMPL's sampling-based planners as pathbench algorithms (needs the optional ``ompl`` package).

Without ``ompl`` installed the plugin offers nothing and leaves a note for
``pathbench list`` saying how to install it.
"""

from __future__ import annotations

__all__ = ["INSTALL_NOTE", "available", "register"]

INSTALL_NOTE = (
    "OMPL planners (ompl-rrtstar, ompl-informed-rrtstar, ompl-bitstar, ompl-aorrtc, ompl-fmt, "
    "ompl-rrtconnect) need the ompl package: pip install 'pathbench[ompl]'"
)


def available() -> bool:
    """Whether the ``ompl`` Python bindings can be imported."""
    try:
        import ompl.base  # noqa: F401
        import ompl.geometric  # noqa: F401
    except ImportError:
        return False
    return True


def register(registry) -> None:
    if not available():
        add_note = getattr(registry, "add_note", None)
        if add_note is not None:
            add_note(INSTALL_NOTE)
        return
    from .solver import ALGORITHMS

    for cls in ALGORITHMS:
        registry.add_algorithm(cls.name, cls)
