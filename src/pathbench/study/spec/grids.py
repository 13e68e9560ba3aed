"""Parameter grids: ``key = { grid = [v1, v2, ...] }`` and their expansion into entries.

A parameter of a problem or an algorithm entry written as a table with the
one key ``grid`` (an array of at least one value) is a grid; an entry stands
for the Cartesian product of its grids, one entry per combination, labelled
``<label>[k=v,k2=v2]`` with the varied keys in file order. Any other value,
an array included, is one value of the parameter. An array given to a
parameter whose default (in the plugin's signature) is a single number,
string or boolean is refused with the grid spelling to write instead: it is
the earlier way of writing a grid, and taking it as one value would change
what such a study runs.
"""

from __future__ import annotations

import difflib
import inspect
import itertools
import math
from collections.abc import Mapping
from typing import Any

from ...errors import UnknownNameError
from ._base import MAX_GRID, Reasons, type_name

__all__ = [
    "GRID_KEY",
    "format_value",
    "grid_label",
    "toml_value",
    "grid_spelling",
    "grid_axes",
    "expand",
    "signature_defaults",
]

GRID_KEY = "grid"
#: Values shown in full in the spelling a message suggests; longer arrays are cut.
SPELLED_VALUES = 8


def format_value(value: Any) -> str:
    """A parameter value as it appears in an expanded label (TOML-like, no spaces)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(format_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ",".join(f"{k}={format_value(v)}" for k, v in value.items()) + "}"
    return str(value)


def grid_label(label: str, grid: Mapping[str, Any]) -> str:
    """``label[k=v,k2=v2]``, or ``label`` for an empty grid."""
    if not grid:
        return label
    return f"{label}[" + ",".join(f"{k}={format_value(v)}" for k, v in grid.items()) + "]"


def toml_value(value: Any) -> str:
    """A value as TOML text (inline), the way a study file would write it."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        shown = [toml_value(v) for v in value[:SPELLED_VALUES]]
        if len(value) > SPELLED_VALUES:
            shown.append("...")
        return "[" + ", ".join(shown) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + " }"
    return repr(value) if isinstance(value, float) else str(value)


def grid_spelling(key: str, values: Any) -> str:
    """``key = { grid = [...] }``: how a study file writes a grid of ``values``."""
    return f"{key} = {{ {GRID_KEY} = {toml_value(values)} }}"


def signature_defaults(entry: Any) -> dict[str, Any]:
    """The defaults in a plugin factory's signature (None and missing ones left out)."""
    try:
        signature = inspect.signature(entry.factory)
    except (TypeError, ValueError):
        return {}
    return {
        name: param.default
        for name, param in signature.parameters.items()
        if param.default is not param.empty and param.default is not None
    }


#: How close (difflib's ratio, case ignored) a table's key must be to ``grid`` to be
#: read as a misspelt grid rather than as a table-valued parameter: "gird", "grids"
#: and "Grid" are; "id" is not.
NEAR_GRID = 0.75


def _is_grid_table(value: Any) -> bool:
    """A table that holds ``grid`` or a key close to it (a misspelt grid)."""
    return isinstance(value, dict) and any(
        difflib.SequenceMatcher(None, str(key).lower(), GRID_KEY).ratio() >= NEAR_GRID
        for key in value
    )


def _grid_values(table: dict[str, Any], where: str, reasons: Reasons) -> list[Any] | None:
    """The values of a grid table, or None after a reason naming ``where``."""
    bad = False
    for key in table:
        if key != GRID_KEY:
            unknown = UnknownNameError("key of a grid table", str(key), [GRID_KEY], where=where)
            reasons.append(f"{reasons.source}: {unknown}; a grid is written {{ grid = [...] }}")
            bad = True
    if bad:
        return None
    values = table[GRID_KEY]
    if not isinstance(values, list):
        reasons.add(
            where,
            f"a grid must be an array of values such as {{ grid = [1, 2] }}, "
            f"got {type_name(values)} {values!r}",
        )
        return None
    if not values:
        reasons.add(where, "is an empty grid: give at least one value")
        return None
    seen: set[str] = set()
    twice: dict[str, None] = {}
    for text in map(format_value, values):  # as the labels show them
        if text in seen:
            twice[text] = None
        seen.add(text)
    if twice:
        reasons.add(
            where,
            f"the grid holds {', '.join(twice)} more than once (each value is one entry): "
            "give each value once",
        )
        return None
    return values


def _takes_one_value(default: Any) -> bool:
    return isinstance(default, (bool, int, float, str))


def grid_axes(
    params: Mapping[str, Any], defaults: Mapping[str, Any], where: str, reasons: Reasons
) -> dict[str, list[Any]] | None:
    """The grids among ``params`` (key -> values, file order), or None after a reason.

    ``defaults`` are the plugin's signature defaults: an array for a parameter
    whose default is a single value is refused with the grid spelling (and
    expanded as a grid, so that no other reason follows from it).
    """
    axes: dict[str, list[Any]] = {}
    ok = True
    for key, value in params.items():
        at = f"{where}.{key}"
        if _is_grid_table(value):
            values = _grid_values(value, at, reasons)
            ok = ok and values is not None
            if values is not None:
                axes[key] = values
        elif isinstance(value, list) and _takes_one_value(defaults.get(key)):
            spelling = grid_spelling(key, value) if value else f"{key} = {{ grid = [...] }}"
            reasons.add(
                at,
                f"is an array, but {key} takes one value (its default is "
                f"{toml_value(defaults[key])}); for one entry per value write {spelling}",
            )
            # Refused; expanded all the same, so that labels named elsewhere in the
            # file (baseline, claims) do not add reasons of their own.
            ok = ok and bool(value)
            axes[key] = value
    return axes if ok else None


def expand(
    label: str,
    params: Mapping[str, Any],
    axes: Mapping[str, list[Any]],
    where: str,
    reasons: Reasons,
) -> list[tuple[str, dict[str, Any], dict[str, Any]]]:
    """``(label, grid, params)`` per combination of ``axes`` (file order)."""
    if not axes:
        return [(label, {}, dict(params))]
    combinations = math.prod(len(v) for v in axes.values())
    if combinations > MAX_GRID:
        reasons.add(
            where,
            f"its grids make {combinations:,} combinations, beyond pathbench's limit of "
            f"{MAX_GRID:,} per entry",
        )
        return []
    out = []
    for values in itertools.product(*axes.values()):
        grid = dict(zip(axes, values, strict=True))
        out.append((grid_label(label, grid), grid, {**params, **grid}))
    return out


def grid_hints(
    params: Mapping[str, Any],
    axes: Mapping[str, Any],
    refusals: list[str],
    where: str,
    reasons: Reasons,
) -> None:
    """After a plugin refused ``params``: for each array it was given (not a grid) that a
    refusal names, the grid spelling, in case a grid was meant."""
    for key, value in params.items():
        if key in axes or not isinstance(value, list) or not value:
            continue
        if any(key in refusal for refusal in refusals):
            reasons.add(
                f"{where}.{key}",
                f"an array is one value of {key}; if it is meant as a grid, one entry per "
                f"value, write {grid_spelling(key, value)}",
            )
