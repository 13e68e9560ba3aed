"""Comparing two normalised studies field by field (what a resume refuses)."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from .model import UNHASHED

__all__ = ["spec_diff"]


def _flatten(value: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(value, dict) and value:
        flat = {}
        for key, item in value.items():
            flat.update(_flatten(item, f"{prefix}.{key}" if prefix else str(key)))
        return flat
    return {prefix: value}


def spec_diff(
    old: Mapping[str, Any], new: Mapping[str, Any], *, ignore: Iterable[str] = UNHASHED
) -> list[str]:
    """One line per field that differs between two normalised specs."""
    ignored = set(ignore)
    a = {k: v for k, v in _flatten(dict(old)).items() if k.split(".")[0] not in ignored}
    b = {k: v for k, v in _flatten(dict(new)).items() if k.split(".")[0] not in ignored}
    lines = []
    for key in sorted(a.keys() | b.keys()):
        if key not in b:
            lines.append(f"{key}: removed (was {a[key]!r})")
        elif key not in a:
            lines.append(f"{key}: added ({b[key]!r})")
        elif a[key] != b[key]:
            lines.append(f"{key}: {a[key]!r} -> {b[key]!r}")
    return lines
