"""What every section of a study file shares: the list of reasons, value kinds, limits."""

from __future__ import annotations

from typing import Any

from ...errors import Reasons  # the reasons, each prefixed with the study file (``source``)

__all__ = [
    "MAX_RUNS",
    "MAX_GRID",
    "MAX_JOBS",
    "MAX_PROBLEM_BUILDS",
    "INT64",
    "Reasons",
    "is_int",
    "is_number",
    "type_name",
    "check_integers",
]

#: Limits on what a small file may ask for, far beyond any study we know of,
#: refused before anything is allocated: runs per entry, combinations of one
#: grid, runs of the whole study (problems x algorithms x runs). Integers
#: must fit 64 bits (the store's integers).
MAX_RUNS = 10_000
MAX_GRID = 10_000
MAX_JOBS = 200_000
#: Validating a study builds each problem combination its grids make, to have the plugin
#: check it, while the study's problem builds stay within this many (a build reads the
#: scenario and lays out its grid: up to about a second each for a large one). Beyond, each
#: distinct value of a grid is built once (its entry's first combination with that value),
#: the other combinations only by their runs; a study whose distinct values alone are more
#: is refused. Algorithms are built for every combination (up to MAX_GRID per entry): an
#: algorithm's construction only stores its parameters.
MAX_PROBLEM_BUILDS = 200
INT64 = (-(2**63), 2**63 - 1)


def is_int(value: Any) -> bool:
    """An integer that is not a boolean."""
    return isinstance(value, int) and not isinstance(value, bool)


def is_number(value: Any) -> bool:
    """An integer or a float that is not a boolean."""
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def type_name(value: Any) -> str:
    """The TOML name of a value's type (table, array, string, boolean, ...)."""
    return {dict: "table", list: "array", str: "string", bool: "boolean"}.get(
        type(value), type(value).__name__
    )


def check_integers(value: Any, where: str, reasons: Reasons) -> None:
    """A reason for every integer in ``value`` (nested) that does not fit 64 bits."""
    if isinstance(value, dict):
        for key, item in value.items():
            check_integers(item, f"{where}.{key}" if where else str(key), reasons)
    elif isinstance(value, list):
        for i, item in enumerate(value):
            check_integers(item, f"{where}[{i}]", reasons)
    elif is_int(value) and not INT64[0] <= value <= INT64[1]:
        reasons.add(where, f"is an integer beyond 64 bits ({value.bit_length()} bits)")
