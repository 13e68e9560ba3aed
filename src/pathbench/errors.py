"""Errors raised by pathbench for bad input: each says what was wrong and where."""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Sequence

__all__ = [
    "PathbenchError",
    "ValidationError",
    "UnknownNameError",
    "InvalidFront",
    "closest",
    "check_known_keys",
]


class PathbenchError(Exception):
    """Base class of every error pathbench raises on purpose."""


class ValidationError(PathbenchError, ValueError):
    """One or more reasons why an input (a file, a parameter set) is invalid.

    Each reason is a full sentence that names where it applies, such as
    ``"paper.toml: obstacles[2].vertices: polygon has 2 vertices; at least 3 are needed"``.
    """

    def __init__(self, reasons: str | Sequence[str]):
        self.reasons = [reasons] if isinstance(reasons, str) else list(reasons)
        if not self.reasons:
            raise ValueError("ValidationError needs at least one reason")
        super().__init__("\n".join(self.reasons))


class UnknownNameError(PathbenchError, LookupError):
    """A name (plugin, parameter, key) that is not known, with the known ones."""

    def __init__(self, what: str, name: str, known: Iterable[str], where: str = ""):
        self.what, self.name, self.known = what, name, sorted(known)
        self.suggestion = closest(name, self.known)
        prefix = f"{where}: " if where else ""
        hint = f"; did you mean {self.suggestion!r}?" if self.suggestion else ""
        listed = ", ".join(self.known) if self.known else "none"
        super().__init__(f"{prefix}unknown {what} {name!r}{hint} (known: {listed})")

    def __str__(self) -> str:  # LookupError would quote the message
        return self.args[0]


class InvalidFront(PathbenchError, RuntimeError):
    """An algorithm returned a final front that its problem does not confirm.

    Raised by :meth:`pathbench.Algorithm.run` when the front has the wrong
    shape, non-finite values, points outside the bounds, objectives that
    re-evaluating its decision vectors does not reproduce, infeasible points
    or dominated points.
    """


def closest(name: str, known: Iterable[str]) -> str | None:
    """The known name closest to ``name``, or None when none is close."""
    matches = difflib.get_close_matches(name, list(known), n=1, cutoff=0.5)
    return matches[0] if matches else None


def check_known_keys(
    keys: Iterable[str], known: Iterable[str], *, what: str, where: str
) -> list[str]:
    """Reasons, one per unknown key, each naming the closest known key."""
    known = list(known)
    reasons = []
    for key in keys:
        if key not in known:
            reasons.append(str(UnknownNameError(what, key, known, where=where)))
    return reasons
