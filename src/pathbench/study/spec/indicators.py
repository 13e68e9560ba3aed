"""The ``[indicators]`` section: which indicators a study configures, and the hypervolume's
reference point."""

from __future__ import annotations

import math
from typing import Any

from ...errors import check_known_keys
from ._base import Reasons, is_number, type_name

__all__ = ["INDICATORS", "parse_indicators", "check_reachable_references"]

#: Indicators a study may configure, with their parameters. Spacing and the
#: front size are always recorded; the hypervolume needs its reference point.
INDICATORS: dict[str, tuple[str, ...]] = {"hv": ("ref",), "spacing": ()}


def _check_names(value: dict[str, Any], reasons: Reasons) -> None:
    """A reason per key that is no configurable indicator (an earlier spelling is named)."""
    from ...indicators import canonical_name

    for key in value:
        if key not in INDICATORS and canonical_name(key) in INDICATORS:
            reasons.add(
                f"indicators.{key}",
                f"{key!r} is another name of {canonical_name(key)!r}; "
                f"write [indicators.{canonical_name(key)}]",
            )
            continue
        reasons.extend_sourced(
            check_known_keys([key], INDICATORS, what="indicator", where="indicators")
        )


def _tables(value: dict[str, Any], reasons: Reasons) -> dict[str, dict[str, Any]]:
    """The table of every known indicator, its keys checked."""
    out: dict[str, dict[str, Any]] = {}
    for key, table in value.items():
        if key not in INDICATORS:
            continue
        where = f"indicators.{key}"
        if not isinstance(table, dict):
            reasons.add(where, f"must be a table, got {type_name(table)}")
            continue
        reasons.extend_sourced(
            check_known_keys(table, INDICATORS[key], what=f"parameter of {key}", where=where)
        )
        out[key] = dict(table)
    return out


def reference_point_problem(ref: Any) -> str | None:
    """Why ``ref`` is no usable reference point, or None."""
    if (
        not isinstance(ref, list)
        or len(ref) != 2
        or not all(is_number(v) and math.isfinite(v) for v in ref)
    ):
        return f"must be an array of 2 finite numbers, got {ref!r}"
    if not math.isfinite(4.0 * abs(float(ref[0])) * abs(float(ref[1]))):
        # The hypervolume multiplies spans up to the reference point: keep its area finite.
        return f"spans an area that overflows double precision, got {ref!r}"
    return None


def parse_indicators(
    value: Any, reasons: Reasons, *, required: bool = True
) -> dict[str, dict[str, Any]]:
    """The ``[indicators]`` tables; ``hv.ref`` may be left out when ``required`` is false
    (every problem is a suite member with its own reference point)."""
    missing = "is missing: the hypervolume needs a reference point"
    if value is None:
        if required:
            reasons.add("indicators.hv.ref", missing)
        return {}
    if not isinstance(value, dict):
        reasons.add("indicators", f"must be a table, got {type_name(value)}")
        return {}
    _check_names(value, reasons)
    out = _tables(value, reasons)
    if "hv" in value and "hv" not in out:
        return out  # its table was of the wrong type, already reported
    ref = out.get("hv", {}).get("ref")
    if ref is None:
        if required:
            reasons.add("indicators.hv.ref", missing)
        else:
            out.pop("hv", None)
        return out
    problem = reference_point_problem(ref)
    if problem is not None:
        reasons.add("indicators.hv.ref", problem)
    else:
        out["hv"]["ref"] = [float(v) for v in ref]
    return out


def _above(value: float) -> str:
    """A round number above ``value`` (twice it, or 1 above it when it is not positive)."""
    return f"{2 * value:.6g}" if value > 0 else f"{value + 1:.6g}"


def check_reachable_references(
    problems: list[Any],
    indicators: dict[str, dict[str, Any]],
    floors: dict[str, tuple[float, float]],
    reasons: Reasons,
) -> None:
    """A reason per problem (one per entry of a grid) whose hypervolume reference point no
    feasible point can dominate: every hypervolume would be 0 without a word.

    ``floors`` holds, per problem label, what no feasible point is below in both
    objectives (see :func:`~.problems.objective_floor`); a problem without one is not
    checked. Strictly above in both: a point of the floor on the reference point's
    boundary adds no area either.
    """
    study_ref = indicators.get("hv", {}).get("ref")
    named: set[str] = set()
    for entry in problems:
        floor = floors.get(entry.label)
        ref = entry.hv_ref if entry.hv_ref is not None else study_ref
        if floor is None or ref is None or entry.group in named:
            continue
        if all(float(r) > f for r, f in zip(ref, floor, strict=True)):
            continue
        named.add(entry.group)
        field = (
            f"problems.{entry.group}.hv_ref" if entry.hv_ref is not None else "indicators.hv.ref"
        )
        reasons.add(
            field,
            f"{[float(v) for v in ref]} is dominated by no feasible point of problem "
            f"{entry.label!r} (none is below [{floor[0]:.6g}, {floor[1]:.6g}] in both "
            "objectives), so every hypervolume would be 0: give a point above it in both, "
            f"such as [{_above(floor[0])}, {_above(floor[1])}]",
        )
