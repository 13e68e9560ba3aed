"""Declared parameters: the constraint objects, the one check, and the conformance of plugins."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from strategies import (
    constraints,
    integer_constraints,
    option_names,
    options_constraints,
    real_constraints,
)

import pathbench
from pathbench import Algorithm, RunResult, ValidationError
from pathbench.errors import Reasons, closest, did_you_mean
from pathbench.params import (
    AnyOf,
    Boolean,
    Integer,
    NoneValue,
    Optional,
    Options,
    Real,
    validate_params,
)
from pathbench.registry import PluginEntry
from pathbench.testing import check_algorithm_parameters


def _names(reason: str, name: str) -> bool:
    return re.search(rf"(?<![\w.]){re.escape(name)}(?!\w)", reason) is not None


# -- the constraint objects -------------------------------------------------------


@given(integer_constraints(), st.data())
def test_an_integer_inside_the_range_is_accepted(constraint, data):
    """Every integer between the bounds (inclusive) is accepted, NumPy's too."""
    low = constraint.ge if constraint.ge is not None else -(10**6)
    high = constraint.le if constraint.le is not None else 10**6
    value = data.draw(st.integers(low, high))
    assert constraint.accepts(value)
    assert constraint.accepts(np.int64(value))


@given(integer_constraints(), st.integers(1, 10**6))
def test_an_integer_outside_the_range_is_refused(constraint, distance):
    """An integer below ``ge`` or above ``le`` by any distance is refused."""
    assume(constraint.ge is not None or constraint.le is not None)
    if constraint.ge is not None:
        assert not constraint.accepts(constraint.ge - distance)
    if constraint.le is not None:
        assert not constraint.accepts(constraint.le + distance)


@given(real_constraints(), st.data())
def test_a_real_inside_the_range_is_accepted(constraint, data):
    """Every finite float inside the interval (open ends excluded) is accepted."""
    value = data.draw(
        st.floats(
            min_value=constraint.low,
            max_value=constraint.high,
            exclude_min=constraint.low is not None and constraint.low_open,
            exclude_max=constraint.high is not None and constraint.high_open,
            allow_nan=False,
            allow_infinity=False,
        )
    )
    assert constraint.accepts(value)


@given(real_constraints(), st.floats(0.0, 1e6, allow_nan=False))
def test_a_real_outside_the_range_is_refused(constraint, distance):
    """A float beyond a bound by any distance is refused; the bound itself iff that end is open."""
    if constraint.low is not None:
        assert constraint.accepts(constraint.low) is not constraint.low_open
        assert not constraint.accepts(float(np.nextafter(constraint.low, -np.inf)) - distance)
    if constraint.high is not None:
        assert constraint.accepts(constraint.high) is not constraint.high_open
        assert not constraint.accepts(float(np.nextafter(constraint.high, np.inf)) + distance)


@given(real_constraints())
def test_a_real_refuses_non_finite_values_and_booleans(constraint):
    """NaN, the infinities, booleans and strings are never a real."""
    for value in (math.nan, math.inf, -math.inf, np.float64("nan"), True, False, "1", None):
        assert not constraint.accepts(value)


@given(options_constraints(), st.data())
def test_an_option_is_accepted_and_a_typo_suggests_a_choice(constraint, data):
    """Each choice is accepted; another string is refused, and any suggestion is a choice."""
    choice = data.draw(st.sampled_from(constraint.choices))
    assert constraint.accepts(choice)
    other = data.draw(option_names.filter(lambda s: s not in constraint.choices))
    assert not constraint.accepts(other)
    reason = constraint.reason("mode", other)
    suggestion = re.search(r"did you mean '([^']*)'\?", reason)
    assert suggestion is None or suggestion.group(1) in constraint.choices
    assert (suggestion is None) is (closest(other, constraint.choices) is None)


@given(constraints())
def test_every_derived_invalid_example_is_refused_by_name(constraint):
    """Each value a constraint derives as invalid is refused by it and by the check, by name."""
    examples = constraint.invalid_examples()
    assert examples
    for value in examples:
        assert not constraint.accepts(value)
        with pytest.raises(ValidationError) as info:
            validate_params(
                {"rate": constraint, "other": Boolean()},
                {"rate": value, "other": True},
                where="algo",
            )
        (reason,) = info.value.reasons
        assert reason.startswith("algo: rate must be ") and repr(value)[:40] in reason


@given(constraints())
def test_a_union_accepts_exactly_what_one_of_its_parts_accepts(constraint):
    """``AnyOf`` and ``Optional`` accept a value iff one part does; None only with NoneValue."""
    parts = constraint.constraints if isinstance(constraint, AnyOf) else (constraint,)
    for value in [None, 0, 1, -1, 2.5, True, "x", *constraint.invalid_examples()]:
        assert constraint.accepts(value) is any(p.accepts(value) for p in parts)
    assert constraint.accepts(None) is any(isinstance(p, NoneValue) for p in parts)


def test_the_phrases_keep_the_wording_of_the_errors():
    """Each constraint says what a value must be in the words the plugins' errors have used."""
    assert Integer(ge=2).describe() == "an integer >= 2"
    assert Integer(ge=0, le=9).describe() == "an integer in [0, 9]"
    assert Real(ge=0.0, le=1.0).describe() == "a number in [0.0, 1.0]"
    assert Real(gt=0.0, le=1.0).describe() == "a number in (0.0, 1.0]"
    assert Real(gt=0.0).describe() == "a number > 0.0"
    assert Real().describe() == "a finite number"
    assert Optional(Integer(ge=1)).describe() == "None or an integer >= 1"
    assert Boolean().describe() == "True or False"
    assert AnyOf(Integer(ge=2), Options(["rows"])).describe() == "an integer >= 2 or 'rows'"
    assert Options(["a", "b"]).reason("leader", "bb") == (
        "leader must be one of 'a', 'b', got 'bb'; did you mean 'b'?"
    )


def test_booleans_are_not_numbers_nor_options():
    """True is neither the integer 1, nor a real, nor the option 1; NumPy's booleans are flags."""
    assert not Integer().accepts(True) and not Real().accepts(np.bool_(True))
    assert not Options([1, 2]).accepts(True) and Options([1, 2]).accepts(1)
    assert Boolean().accepts(np.bool_(False)) and not Boolean().accepts(0)


def test_numbers_beyond_floats_and_arrays_are_judged_without_an_error():
    """An integer past the float range is an integer but no real; an array is neither."""
    assert Integer(ge=0).accepts(10**400) and not Real().accepts(10**400)
    for constraint in (Integer(), Real(), Boolean(), Options(["a"])):
        assert not constraint.accepts(np.array([1, 2])) and not constraint.accepts([1])


def test_a_constraint_refuses_an_empty_or_malformed_range():
    """A declaration that no value could satisfy is a mistake of the plugin, caught at once."""
    for make in (
        lambda: Integer(ge=3, le=2),
        lambda: Real(gt=1.0, lt=1.0),
        lambda: Real(ge=0.0, gt=0.0),
        lambda: Integer(ge=1.5),
        lambda: Real(le=math.nan),
        lambda: Options([]),
        lambda: AnyOf(),
    ):
        with pytest.raises((TypeError, ValueError)):
            make()


# -- the one check ----------------------------------------------------------------


DECLARED = {"pop_size": Integer(ge=2), "rate": Real(gt=0.0, le=1.0), "mode": Options(["a", "b"])}


def test_every_bad_parameter_is_one_reason_in_declaration_order():
    """Unknown names first (with the closest), then each refused value in declaration order."""
    with pytest.raises(ValidationError) as info:
        validate_params(
            DECLARED,
            {"mode": "c", "pop_sise": 3, "rate": 0.0, "pop_size": 1},
            where="algo",
            known=list(DECLARED),
        )
    assert [r.split()[1] for r in info.value.reasons] == ["unknown", "pop_size", "rate", "mode"]
    assert "'pop_sise'; did you mean 'pop_size'?" in info.value.reasons[0]


def test_relations_run_only_when_every_value_passed():
    """The rule between parameters is asked only of values that each passed their own check."""
    asked = []

    def relations(values):
        asked.append(dict(values))
        return ["rate must not exceed pop_size"] if values["rate"] > values["pop_size"] else []

    with pytest.raises(ValidationError, match="pop_size must be"):
        validate_params(DECLARED, {"pop_size": 0, "rate": 0.5}, where="a", relations=relations)
    assert asked == []
    validate_params(DECLARED, {"pop_size": 2, "rate": 0.5}, where="a", relations=relations)
    assert asked == [{"pop_size": 2, "rate": 0.5}]


def test_one_collector_and_one_suggestion():
    """Reasons prefix their source and field; a suggestion is worded one way, or not at all."""
    reasons = Reasons("study.toml")
    reasons.add("algorithms.mpso", "bad")
    reasons.add("", "worse")
    reasons.unknown_keys({"seeed": 1}, ["seed"], what="key")
    assert reasons == [
        "study.toml: algorithms.mpso: bad",
        "study.toml: worse",
        "study.toml: unknown key 'seeed'; did you mean 'seed'? (known: seed)",
    ]
    with pytest.raises(ValidationError) as info:
        reasons.raise_if_any()
    assert info.value.reasons == list(reasons)
    Reasons("empty").raise_if_any()
    assert did_you_mean("lne", ["lines", "line"]) == "; did you mean 'line'?"
    assert did_you_mean("zzz", ["lines"]) == "" and did_you_mean(3, ["3"]) == ""  # type: ignore
    assert did_you_mean("lne", ["line"], " (did you mean {!r}?)") == " (did you mean 'line'?)"


# -- plugins: the check on construction, and conformance ----------------------------------


class _Base(Algorithm):
    def _run(self, problem, *, rng, seed, budget, callback):  # pragma: no cover - never run
        return RunResult(X=np.empty((0, problem.n_var)), F=np.empty((0, 2)))


class Declared(_Base):
    """Declares both of its parameters."""

    name = "declared"
    parameter_constraints = {"batch": Integer(ge=1), "keep": Options(["front", "all"])}

    def __init__(self, batch: int = 10, *, keep: str = "front"):
        self.batch, self.keep = batch, keep


class Undeclared(_Base):
    """Takes a parameter it does not declare."""

    name = "undeclared"
    parameter_constraints = {"batch": Integer(ge=1)}

    def __init__(self, *, batch: int = 10, rate: float = 0.5):
        self.batch, self.rate = batch, rate


class BadDefault(Declared):
    """Its default breaks its own declaration."""

    name = "bad-default"

    def __init__(self, batch: int = 0, *, keep: str = "front"):
        super().__init__(batch, keep=keep)


class Stale(Declared):
    """Declares a parameter it no longer takes."""

    name = "stale"
    parameter_constraints = {**Declared.parameter_constraints, "gone": Boolean()}


class AnyKeywords(_Base):
    """Takes ``**kwargs``: its parameters cannot be read."""

    name = "any-keywords"

    def __init__(self, **params):
        self.params_given = params


def _entry(cls) -> PluginEntry:
    return PluginEntry("algorithm", cls.name, cls, cls.__doc__.splitlines()[0], "tests")


def test_construction_checks_the_declared_parameters_however_they_are_given():
    """Positional, keyword or by the registry: a refused value is a ValidationError by name."""
    assert Declared(3, keep="all").params == {"batch": 3, "keep": "all"}
    for call in (
        lambda: Declared(0),
        lambda: Declared(batch=0),
        lambda: _entry(Declared).build(batch=0),
    ):
        with pytest.raises(ValidationError, match="declared: batch must be an integer >= 1"):
            call()
    with pytest.raises(ValidationError, match="unknown parameter 'kep'; did you mean 'keep'"):
        Declared(kep="all")
    with pytest.raises(TypeError):  # a Python error of the call itself stays Python's
        Declared(1, 2)


def test_a_signature_given_after_the_first_construction_is_the_one_checked():
    """The constructor's signature is read again once ``__init__.__signature__`` changes."""
    import inspect

    class Late(Declared):
        """Takes what its signature says."""

        name = "late"

        def __init__(self, **params):
            super().__init__(**params)

    Late(batch=2)  # **params: any name passes to __init__ unchecked
    Late.__init__.__signature__ = inspect.signature(Declared.__init__)  # type: ignore[attr-defined]
    with pytest.raises(ValidationError, match="late: unknown parameter 'size'"):
        Late(size=2)


def test_the_class_keeps_the_signature_of_its_constructor():
    """``inspect.signature`` of an algorithm class lists ``__init__``'s parameters, self aside."""
    import inspect

    assert list(inspect.signature(Declared).parameters) == ["batch", "keep"]
    assert inspect.signature(Declared).parameters["batch"].default == 10
    wmpso = type(pathbench.load_algorithm("wmpso"))
    assert "mutation" not in inspect.signature(wmpso).parameters


def test_a_plugin_that_declares_its_parameters_conforms():
    """The check of a well-declared plugin passes."""
    check_algorithm_parameters(_entry(Declared))


@pytest.mark.parametrize(
    ("cls", "message"),
    [
        (Undeclared, "does not declare in parameter_constraints: rate"),
        (BadDefault, "the default batch=0 is not an integer >= 1"),
        (Stale, "declares parameters its constructor does not take: gone"),
        (AnyKeywords, "takes \\*\\*kwargs"),
    ],
)
def test_a_plugin_with_missing_or_wrong_declarations_fails_conformance(cls, message):
    """Undeclared, stale or unreadable parameters, or a default its declaration refuses, fail."""
    with pytest.raises(AssertionError, match=message):
        check_algorithm_parameters(_entry(cls))


def test_a_factory_that_ignores_its_declaration_is_still_checked_by_the_registry():
    """A plain function declaring constraints has them checked when built by name."""
    built = []

    def factory(*, size: int = 4):
        built.append(size)
        return Declared(batch=max(size, 1))

    factory.parameter_constraints = {"size": Integer(ge=1)}  # type: ignore[attr-defined]
    entry = PluginEntry("algorithm", "fn", factory, "A function.", "tests")
    check_algorithm_parameters(entry)
    assert built == []  # no refused value reached the factory


def test_a_plugin_that_does_not_refuse_what_it_declares_fails_conformance():
    """A plugin whose construction skips the check is caught by the derived invalid values."""

    class Lax(Declared):
        """Overrides the check away."""

        name = "lax"

        @classmethod
        def check_parameters(cls, values):
            return None

    with pytest.raises(AssertionError, match="lax accepted batch=0"):
        check_algorithm_parameters(_entry(Lax))


def test_every_registered_algorithm_declares_what_its_constructor_takes():
    """Each built-in algorithm's declarations cover its signature exactly (see test_conformance)."""
    registry = pathbench.get_registry()
    for entry in registry.entries("algorithm"):
        constraints = entry.factory.parameter_constraints
        assert list(constraints) and set(constraints) == set(entry.parameter_names()), entry.name
