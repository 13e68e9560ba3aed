"""The ``algorithms`` section: each entry's registry name, parameters (with grids) and budget."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ...algorithm import Budget
from ...warmstart import WARM, is_warm
from ._base import Reasons, is_number, type_name
from .entries import Expander, entry_tables, known_entry
from .grids import grid_label
from .model import AlgorithmEntry
from .settings import check_timeout, parse_budget

if TYPE_CHECKING:
    from ...registry import Registry

__all__ = ["parse_algorithms"]


def _warm_label(label: str, grid: dict[str, Any], params: dict[str, Any]) -> str | None:
    """A warm start is another track: its label says so, grid or not."""
    if is_warm(params) and WARM[0] not in grid:
        return grid_label(label, {**grid, WARM[0]: WARM[1]})
    return None


def _table_entries(
    label: str,
    table: dict[str, Any],
    study_budget: Budget | None,
    registry: Registry | None,
    expander: Expander,
) -> list[AlgorithmEntry]:
    reasons = expander.reasons
    where = f"algorithms.{label}"
    name = table.get("name", label)
    if not isinstance(name, str):
        reasons.add(f"{where}.name", f"must be a string, got {type_name(name)}")
        return []
    params = {k: v for k, v in table.items() if k not in ("name", "budget", "timeout")}
    plugin = known_entry(registry, "algorithm", name, params, where, reasons)
    if registry is not None and plugin is None:
        return []
    combinations = expander.expand(label, name, params, plugin, relabel=_warm_label)
    if not combinations:
        return []
    budget = (
        parse_budget(table["budget"], f"{where}.budget", reasons)
        if "budget" in table
        else study_budget
    )
    given = table.get("timeout")
    check_timeout(given, f"{where}.timeout", reasons)
    timeout = float(given) if given is not None and is_number(given) else None
    return [
        AlgorithmEntry(c.label, name, c.params, budget, label, c.grid, timeout)
        for c in combinations
    ]


def parse_algorithms(
    data: dict[str, Any],
    study_budget: Budget | None,
    registry: Registry | None,
    reasons: Reasons,
) -> list[AlgorithmEntry]:
    """Every algorithm entry of the study, grids expanded; an entry's own ``budget`` wins
    over the study's."""
    if "algorithms" not in data:
        reasons.add("algorithms", "is missing: a study needs at least one algorithm")
        return []
    value = data["algorithms"]
    expander = Expander("algorithm", reasons)
    algorithms = []
    for label, table in entry_tables(value, "algorithm", reasons):
        algorithms.extend(_table_entries(label, table, study_budget, registry, expander))
    if not algorithms and isinstance(value, (dict, list)) and not value:
        reasons.add("algorithms", "is empty: a study needs at least one algorithm")
    return algorithms
