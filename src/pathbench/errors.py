"""Errors raised by pathbench for bad input: each says what was wrong and where."""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Sequence

__all__ = [
    "PathbenchError",
    "ValidationError",
    "UnknownNameError",
    "InvalidFront",
    "InvalidHistory",
    "Reasons",
    "closest",
    "did_you_mean",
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
        hint = did_you_mean(name, self.known)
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


class InvalidHistory(PathbenchError, RuntimeError):
    """An algorithm's history disagrees with the evaluations the framework counted.

    Raised by :meth:`pathbench.Algorithm.run` when a generation's cumulative
    ``n_evals`` decreases, exceeds the counted total, or the last generation's
    is not the counted total: the fixed-target views read costs from the
    history, so a history that lies would make them lie.
    """


def closest(name: str, known: Iterable[str]) -> str | None:
    """The known name closest to ``name``, or None when none is close (or it is no string)."""
    if not isinstance(name, str):
        return None
    matches = difflib.get_close_matches(
        name, [k for k in known if isinstance(k, str)], n=1, cutoff=0.5
    )
    return matches[0] if matches else None


def did_you_mean(name: str, known: Iterable[str], template: str = "; did you mean {!r}?") -> str:
    """The suggestion of the known name closest to ``name``, as ``template`` says, or ``""``.

    The one way pathbench words a suggestion: ``"; did you mean 'pop_size'?"``
    by default, ``" (did you mean 'pop_size'?)"`` with that template.
    """
    suggestion = closest(name, known)
    return template.format(suggestion) if suggestion is not None else ""


class Reasons(list[str]):
    """Reasons about one source (a file, a plugin), collected and then raised together.

    Each reason reads ``"source: where: message"`` (``"source: message"``
    when ``where`` is empty, ``"where: message"`` without a source).
    """

    def __init__(self, source: str = ""):
        super().__init__()
        self.source = source

    def add(self, where: str, message: str) -> None:
        """Add ``message`` about the field ``where`` of the source."""
        self.append(": ".join(part for part in (self.source, where, message) if part))

    def extend_sourced(self, messages: Iterable[str]) -> None:
        """Add reasons that already name their field, each prefixed with the source."""
        self.extend(f"{self.source}: {m}" if self.source else m for m in messages)

    def unknown_keys(
        self, keys: Iterable[str], known: Iterable[str], *, what: str, where: str = ""
    ) -> None:
        """Add one reason per key outside ``known``, each naming the closest known one."""
        label = ": ".join(part for part in (self.source, where) if part)
        self.extend(check_known_keys(keys, known, what=what, where=label))

    def raise_if_any(self) -> None:
        """Raise :class:`ValidationError` with every reason, if there is one."""
        if self:
            raise ValidationError(list(self))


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
