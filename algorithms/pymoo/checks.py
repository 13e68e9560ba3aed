"""Validation of algorithm parameters: every bad value is reported, each with its name."""

from __future__ import annotations

import numbers
from collections.abc import Iterable

from pathbench import ValidationError
from pathbench.errors import closest

__all__ = ["Checks"]


def _is_int(value) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def _is_real(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


class Checks:
    """Collects the reasons why parameters are invalid, then raises them all at once."""

    def __init__(self, where: str):
        self.where = where
        self.reasons: list[str] = []

    def _fail(self, name: str, expected: str, value) -> None:
        self.reasons.append(f"{self.where}: {name} must be {expected}, got {value!r}")

    def integer(self, name: str, value, *, minimum: int) -> None:
        if not _is_int(value) or value < minimum:
            self._fail(name, f"an integer >= {minimum}", value)

    def optional_integer(self, name: str, value, *, minimum: int) -> None:
        if value is not None and (not _is_int(value) or value < minimum):
            self._fail(name, f"None or an integer >= {minimum}", value)

    def real(
        self,
        name: str,
        value,
        *,
        low: float | None = None,
        high: float | None = None,
        low_open: bool = False,
    ) -> None:
        ok = _is_real(value) and value == value  # refuses NaN
        if ok and low is not None:
            ok = value > low if low_open else value >= low
        if ok and high is not None:
            ok = value <= high
        if not ok:
            self._fail(name, _describe_range(low, high, low_open), value)

    def boolean(self, name: str, value) -> None:
        if not isinstance(value, bool):
            self._fail(name, "True or False", value)

    def choice(self, name: str, value, choices: Iterable[str]) -> None:
        choices = list(choices)
        if value not in choices:
            hint = closest(str(value), choices) if isinstance(value, str) else None
            also = f"; did you mean {hint!r}?" if hint else ""
            self._fail(name, "one of " + ", ".join(map(repr, choices)), value)
            self.reasons[-1] += also

    def done(self) -> None:
        """Raise :class:`~pathbench.ValidationError` with every reason found, if any."""
        if self.reasons:
            raise ValidationError(self.reasons)


def _describe_range(low, high, low_open) -> str:
    if low is not None and high is not None:
        bracket = "(" if low_open else "["
        return f"a number in {bracket}{low}, {high}]"
    if low is not None:
        return f"a number {'>' if low_open else '>='} {low}"
    if high is not None:
        return f"a number <= {high}"
    return "a number"
