"""Declared parameters: small constraint objects, checked in one place.

A plugin says what each of its parameters may be in a mapping from the
parameter's name to a :class:`Constraint`::

    class RandomSearch(pathbench.Algorithm):
        parameter_constraints = {
            "batch": Integer(ge=1),
            "keep": Options(["front", "all"]),
            "rate": Real(gt=0.0, le=1.0),
        }

and :func:`validate_params` checks a mapping of values against it: one
reason per refused parameter, each naming the parameter, what it must be
and the value it got (``"nsga2: pop_size must be an integer >= 2, got 1"``),
an unknown name refused with the closest known one, and every reason raised
at once as a :class:`~pathbench.errors.ValidationError`.
:class:`~pathbench.Algorithm` runs it on every construction, so a plugin
never checks its own parameters one by one; a rule between two parameters,
which a per-parameter constraint cannot say, goes in the class's
``check_parameter_relations`` hook.

Every constraint also derives values it refuses
(:meth:`Constraint.invalid_examples`: values just outside an interval, the
wrong type, an unknown option), which the conformance suite in
:mod:`pathbench.testing` hands to each plugin to confirm that the plugin
really refuses them, by name.

Conventions, chosen to match what a study file can hold: booleans are not
numbers (``True`` is not an integer, nor a real); an integer is any
``numbers.Integral`` (Python's or NumPy's); a real is any finite
``numbers.Real`` (integers included; NaN and infinities refused).

Sizes. A parameter that sets how many solutions an algorithm holds at once (a
population, a swarm, an archive) is declared with an upper bound, so that a
typo such as ``swarm_size = 1000000000`` is refused by name when the study is
validated instead of allocating gigabytes when its first run starts.
:data:`SIZE_LIMIT` is the bound of a size whose memory grows linearly with it;
a plugin whose memory grows faster (a matrix of every pair of solutions)
declares a smaller bound of its own and says why.
"""

from __future__ import annotations

import abc
import math
import numbers
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from .errors import Reasons, did_you_mean

__all__ = [
    "Constraint",
    "Integer",
    "Real",
    "Boolean",
    "Options",
    "NoneValue",
    "AnyOf",
    "Optional",
    "validate_params",
    "declared_constraints",
    "show_value",
    "SIZE_LIMIT",
    "Size",
]

#: The largest population, swarm or archive a plugin's size parameter accepts when its
#: memory grows linearly with the size: 100,000 solutions of a few hundred variables are
#: some hundreds of MB, 2,000 times the paper's swarm of 50.
SIZE_LIMIT = 100_000

#: The longest rendering of a refused value in a reason, in characters.
VALUE_WIDTH = 60


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= VALUE_WIDTH else text[: VALUE_WIDTH - 3] + "..."


#: The one rendering of a refused value in a reason (at most VALUE_WIDTH characters).
show_value = _show


def _is_bool(value: Any) -> bool:
    return isinstance(value, (bool, np.bool_))


class Constraint(abc.ABC):
    """What one parameter may be: a test, a phrase for errors, and values it refuses."""

    @abc.abstractmethod
    def accepts(self, value: Any) -> bool:
        """Whether ``value`` satisfies the constraint."""

    @abc.abstractmethod
    def describe(self) -> str:
        """What a value must be, as the end of "``name`` must be ...", e.g. "an integer >= 1"."""

    @abc.abstractmethod
    def invalid_examples(self) -> list[Any]:
        """Values the constraint refuses: just outside its range, of a wrong type, unknown."""

    def hint(self, value: Any) -> str:
        """A suggestion appended to the reason (``"; did you mean 'x'?"``), or ``""``."""
        return ""

    def reason(self, name: str, value: Any) -> str:
        """The sentence that refuses ``value`` for the parameter ``name``."""
        return f"{name} must be {self.describe()}, got {_show(value)}{self.hint(value)}"

    def __repr__(self) -> str:
        return f"<{type(self).__name__}: {self.describe()}>"


def _bound(value: float | int | None, what: str) -> None:
    if value is not None and (
        _is_bool(value) or not isinstance(value, numbers.Real) or not math.isfinite(value)
    ):
        raise TypeError(f"the bound {what} must be a finite number, got {value!r}")


class Integer(Constraint):
    """An integer (not a boolean) with optional inclusive bounds ``ge <= value <= le``."""

    def __init__(self, *, ge: int | None = None, le: int | None = None):
        for what, bound in (("ge", ge), ("le", le)):
            if bound is not None and (_is_bool(bound) or not isinstance(bound, numbers.Integral)):
                raise TypeError(f"Integer: the bound {what} must be an integer, got {bound!r}")
        if ge is not None and le is not None and ge > le:
            raise ValueError(f"Integer: empty range, ge={ge} > le={le}")
        self.ge, self.le = ge, le

    def accepts(self, value: Any) -> bool:
        if _is_bool(value) or not isinstance(value, numbers.Integral):
            return False
        number = int(value)
        return (self.ge is None or number >= self.ge) and (self.le is None or number <= self.le)

    def describe(self) -> str:
        if self.ge is not None and self.le is not None:
            return f"an integer in [{self.ge}, {self.le}]"
        if self.ge is not None:
            return f"an integer >= {self.ge}"
        if self.le is not None:
            return f"an integer <= {self.le}"
        return "an integer"

    def invalid_examples(self) -> list[Any]:
        examples: list[Any] = []
        if self.ge is not None:
            examples.append(self.ge - 1)
        if self.le is not None:
            examples.append(self.le + 1)
        inside = self.ge if self.ge is not None else (self.le if self.le is not None else 0)
        examples += [inside + 0.5, float(inside), True, str(inside), None]
        return examples


def Size(*, ge: int = 1, le: int = SIZE_LIMIT) -> Integer:  # noqa: N802 -- reads as a type
    """How many solutions an algorithm holds at once: an integer in ``[ge, le]`` (at most
    :data:`SIZE_LIMIT` unless given a smaller bound)."""
    return Integer(ge=ge, le=le)


class Real(Constraint):
    """A finite real number (not a boolean) within optional bounds.

    ``ge``/``gt`` bound it below (inclusive/exclusive), ``le``/``lt`` above;
    at most one of each pair.
    """

    def __init__(
        self,
        *,
        ge: float | None = None,
        gt: float | None = None,
        le: float | None = None,
        lt: float | None = None,
    ):
        if ge is not None and gt is not None:
            raise ValueError("Real: give at most one of ge and gt")
        if le is not None and lt is not None:
            raise ValueError("Real: give at most one of le and lt")
        for what, bound in (("ge", ge), ("gt", gt), ("le", le), ("lt", lt)):
            _bound(bound, what)
        self.low = ge if ge is not None else gt
        self.low_open = gt is not None
        self.high = le if le is not None else lt
        self.high_open = lt is not None
        if (
            self.low is not None
            and self.high is not None
            and (
                self.low > self.high
                or (self.low == self.high and (self.low_open or self.high_open))
            )
        ):
            raise ValueError(f"Real: empty range between {self.low} and {self.high}")

    def accepts(self, value: Any) -> bool:
        if _is_bool(value) or not isinstance(value, numbers.Real):
            return False
        try:
            number = float(value)
        except OverflowError:  # an integer beyond any float
            return False
        if not math.isfinite(number):
            return False
        if self.low is not None and (number <= self.low if self.low_open else number < self.low):
            return False
        if self.high is not None and (
            number >= self.high if self.high_open else number > self.high
        ):
            return False
        return True

    def describe(self) -> str:
        if self.low is not None and self.high is not None:
            left, right = "(" if self.low_open else "[", ")" if self.high_open else "]"
            return f"a number in {left}{self.low}, {self.high}{right}"
        if self.low is not None:
            return f"a number {'>' if self.low_open else '>='} {self.low}"
        if self.high is not None:
            return f"a number {'<' if self.high_open else '<='} {self.high}"
        return "a finite number"

    def invalid_examples(self) -> list[Any]:
        examples: list[Any] = []
        if self.low is not None:
            examples.append(
                float(self.low) if self.low_open else float(np.nextafter(self.low, -np.inf))
            )
        if self.high is not None:
            examples.append(
                float(self.high) if self.high_open else float(np.nextafter(self.high, np.inf))
            )
        examples += [math.nan, math.inf, -math.inf, True, "1.0", None]
        return examples


class Boolean(Constraint):
    """``True`` or ``False`` (a NumPy boolean too; not 0 or 1, not a string)."""

    def accepts(self, value: Any) -> bool:
        return _is_bool(value)

    def describe(self) -> str:
        return "True or False"

    def invalid_examples(self) -> list[Any]:
        return [1, 0, "yes", None]


class Options(Constraint):
    """One of a fixed set of values (in practice strings); an unknown one gets the closest."""

    def __init__(self, choices: Iterable[Any]):
        self.choices = tuple(choices)
        if not self.choices:
            raise ValueError("Options needs at least one choice")

    def accepts(self, value: Any) -> bool:
        # The same value of the same kind: True is not the option 1, nor 1.0 the option 1.
        return any(
            isinstance(value, type(choice))
            and not (_is_bool(value) and not _is_bool(choice))
            and value == choice
            for choice in self.choices
        )

    def describe(self) -> str:
        if len(self.choices) == 1:
            return repr(self.choices[0])
        return "one of " + ", ".join(repr(c) for c in self.choices)

    def hint(self, value: Any) -> str:
        if not isinstance(value, str):
            return ""
        return did_you_mean(value, [c for c in self.choices if isinstance(c, str)])

    def invalid_examples(self) -> list[Any]:
        first = str(self.choices[0])
        typo = first[:-1] if len(first) > 1 else first + "x"
        while typo in self.choices:
            typo += "x"
        examples: list[Any] = [typo, None, 0]
        return [v for v in examples if not self.accepts(v)]


class NoneValue(Constraint):
    """``None`` only; with another constraint in :class:`AnyOf`, an optional parameter."""

    def accepts(self, value: Any) -> bool:
        return value is None

    def describe(self) -> str:
        return "None"

    def invalid_examples(self) -> list[Any]:
        return [0, "None", False]


class AnyOf(Constraint):
    """A value that satisfies at least one of several constraints."""

    def __init__(self, *constraints: Constraint):
        if not constraints or not all(isinstance(c, Constraint) for c in constraints):
            raise TypeError("AnyOf takes one or more Constraint objects")
        self.constraints = constraints

    def accepts(self, value: Any) -> bool:
        return any(c.accepts(value) for c in self.constraints)

    def describe(self) -> str:
        return " or ".join(c.describe() for c in self.constraints)

    def hint(self, value: Any) -> str:
        return next((h for c in self.constraints if (h := c.hint(value))), "")

    def invalid_examples(self) -> list[Any]:
        examples: list[Any] = []
        for constraint in self.constraints:
            for value in constraint.invalid_examples():
                if not self.accepts(value) and not any(
                    value is seen or (type(value) is type(seen) and value == seen)
                    for seen in examples
                ):
                    examples.append(value)
        return examples


def Optional(constraint: Constraint) -> AnyOf:  # noqa: N802 -- reads as a type, like typing's
    """``None`` or a value that satisfies ``constraint`` ("None or an integer >= 1")."""
    return AnyOf(NoneValue(), constraint)


Relations = Callable[[Mapping[str, Any]], Iterable[str]]


def validate_params(
    constraints: Mapping[str, Constraint],
    values: Mapping[str, Any],
    *,
    where: str,
    known: Sequence[str] | None = None,
    relations: Relations | None = None,
) -> None:
    """Check ``values`` against ``constraints``; a ValidationError with every reason otherwise.

    The reasons, each prefixed with ``where`` (the plugin's name): first one
    per name of ``values`` outside ``known`` (when given; None checks no
    name), with the closest known name; then one per declared
    parameter whose value (as given in ``values``; a parameter missing there
    is not checked) its constraint refuses, in the order of ``constraints``;
    then, only when every value passed, the sentences of
    ``relations(values)``: the rules between parameters.
    """
    reasons = Reasons(where)
    if known is not None:
        reasons.unknown_keys(values, known, what="parameter")
    for name, constraint in constraints.items():
        if name in values and not constraint.accepts(values[name]):
            reasons.add("", constraint.reason(name, values[name]))
    if not reasons and relations is not None:
        for sentence in relations(values):
            reasons.add("", sentence)
    reasons.raise_if_any()


def declared_constraints(factory: Any) -> Mapping[str, Constraint] | None:
    """The ``parameter_constraints`` a plugin's factory declares, or None if it declares none."""
    constraints = getattr(factory, "parameter_constraints", None)
    if constraints is None:
        return None
    if not isinstance(constraints, Mapping) or not all(
        isinstance(k, str) and isinstance(c, Constraint) for k, c in constraints.items()
    ):
        raise TypeError(
            f"{getattr(factory, '__name__', factory)}: parameter_constraints must map "
            "parameter names to pathbench.params constraints"
        )
    return constraints
