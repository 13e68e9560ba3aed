"""``claims``: pairs (subject, rival) of algorithm groups the sensitivity view tests."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ...errors import UnknownNameError
from ._base import Reasons, type_name
from .model import AlgorithmEntry

__all__ = ["parse_claims"]

SHAPE = 'must be a list of [subject, rival] algorithm groups such as [["new", "baseline"]]'


def _claim(
    i: int, pair: Any, groups: list[str], check: bool, reasons: Reasons
) -> tuple[str, str] | None:
    """Claim ``i`` as a pair of known groups (``check``: there are groups to know), else None."""
    if not (isinstance(pair, list) and len(pair) == 2 and all(isinstance(g, str) for g in pair)):
        reasons.add(f"claims[{i}]", f"{SHAPE}, got {pair!r}")
        return None
    if pair[0] == pair[1]:
        reasons.add(f"claims[{i}]", f"compares {pair[0]!r} with itself")
        return None
    bad = False
    for j, group in enumerate(pair):
        if check and group not in groups:
            unknown = UnknownNameError("algorithm group", group, groups, where=f"claims[{i}][{j}]")
            reasons.append(f"{reasons.source}: {unknown}")
            bad = True
    return None if bad else (pair[0], pair[1])


def parse_claims(
    value: Any, algorithms: Sequence[AlgorithmEntry], reasons: Reasons
) -> tuple[tuple[str, str], ...]:
    """``[["mpso", "wmpso"], ...]``: pairs (subject, rival) of algorithm groups."""
    if value is None:
        return ()
    if not isinstance(value, list):
        reasons.add("claims", f"{SHAPE}, got {type_name(value)}")
        return ()
    groups = list(dict.fromkeys(a.group for a in algorithms))
    claims = (_claim(i, pair, groups, bool(algorithms), reasons) for i, pair in enumerate(value))
    return tuple(c for c in claims if c is not None)
