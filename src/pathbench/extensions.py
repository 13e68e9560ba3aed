"""What plugins add to the core beyond problems and algorithms, for readers without a registry.

A :class:`~pathbench.registry.Registry` records each addition with its
source (and refuses a name offered twice); it also publishes the addition
here, process-wide, for the code that holds no registry: an algorithm's
default budget (:func:`default_budget_of`) and the report's figure kinds
(:func:`figure_kinds`). The first addition of a name is kept: the same
plugin discovered again (by a second registry) adds nothing new.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

__all__ = [
    "DEFAULT_EVALUATIONS",
    "add_default_budget",
    "add_figure_kind",
    "default_budget_of",
    "figure_kinds",
]

#: The evaluations of a run given no budget, on a problem that suggests none.
DEFAULT_EVALUATIONS = 15_000

#: ``(kind, rule)``: problems that are instances of ``kind`` get ``rule(problem)``.
_BUDGETS: list[tuple[type, Callable[[Any], Any]]] = []
#: Figure kinds added by plugins, by name, with their one-line descriptions.
_FIGURE_KINDS: dict[str, str] = {}


def add_default_budget(kind: type, rule: Callable[[Any], Any]) -> None:
    """Give problems of ``kind`` (a class or a runtime-checkable Protocol) the default budget
    ``rule(problem)`` (a :class:`~pathbench.Budget`); the first rule added for a kind is
    kept."""
    if not any(known is kind for known, _ in _BUDGETS):
        _BUDGETS.append((kind, rule))


def default_budget_of(problem: Any) -> Any:
    """The budget of the first rule whose kind ``problem`` (or the problem a counting wrapper
    holds) is, or None."""
    while True:
        for kind, rule in _BUDGETS:
            if isinstance(problem, kind):
                return rule(problem)
        inner = vars(problem).get("inner") if hasattr(problem, "__dict__") else None
        if inner is None:
            return None
        problem = inner


def add_figure_kind(name: str, description: str) -> None:
    """Add a kind of figure that reports accept in ``figures=`` and link."""
    _FIGURE_KINDS.setdefault(name, description)


def figure_kinds() -> dict[str, str]:
    """The figure kinds plugins added, by name (the report's own come first, in the report)."""
    return dict(_FIGURE_KINDS)
