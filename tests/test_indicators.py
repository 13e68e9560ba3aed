"""Indicators: properties against independent definitions and libraries, and every edge case."""

from __future__ import annotations

import math

import moocore
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from pymoo.indicators.hv import HV
from pymoo.indicators.igd_plus import IGDPlus
from pymoo.indicators.spacing import SpacingIndicator
from strategies import fronts_with_reference, integral, objective_arrays

from pathbench import indicators
from pathbench.errors import UnknownNameError
from pathbench.indicators import (
    ALIASES,
    INDICATORS,
    coverage,
    front_size,
    higher_is_better,
    hv_ratio,
    hypervolume,
    igd_plus,
    indicator_info,
    spacing,
)

REL = 1e-9


def staircase_area(F: np.ndarray, ref: np.ndarray) -> float:
    """Area dominated by F within ref, summed slab by slab in a plain loop."""
    inside = F[np.all(F < ref, axis=1)]
    area, lowest = 0.0, ref[1]
    for f0, f1 in sorted(map(tuple, inside)):
        if f1 < lowest:
            area += (ref[0] - f0) * (lowest - f1)
            lowest = f1
    return area


def covered_share(A: np.ndarray, B: np.ndarray) -> float:
    """C(A, B) straight from the definition, one point of B at a time."""
    if len(B) == 0:
        return math.nan
    return sum(any(np.all(a <= b) for a in A) for b in B) / len(B)


# -- hypervolume ---------------------------------------------------------------


@given(fronts_with_reference(), st.randoms(use_true_random=False))
def test_hypervolume_ignores_order_and_duplicates(front_ref, rnd):
    """Hypervolume is the same after shuffling the front and duplicating some of its points."""
    F, ref = front_ref
    rows = list(range(len(F))) + [i for i in range(len(F)) if rnd.random() < 0.3]
    rnd.shuffle(rows)
    assert hypervolume(F[rows], ref) == pytest.approx(hypervolume(F, ref), rel=REL, abs=1e-12)


@given(fronts_with_reference(), hnp.arrays(np.float64, (2,), elements=st.floats(-1e3, 1e3)))
def test_hypervolume_never_shrinks_when_a_point_is_added(front_ref, point):
    """Adding a point to a front never lowers its hypervolume."""
    F, ref = front_ref
    before = hypervolume(F, ref)
    after = hypervolume(np.vstack([F, point]), ref)
    assert after >= before * (1 - REL) - 1e-12


@given(fronts_with_reference())
def test_hypervolume_equals_staircase_sum(front_ref):
    """In 2-D, hypervolume equals the sum of the rectangles of the front's staircase."""
    F, ref = front_ref
    assert hypervolume(F, ref) == pytest.approx(staircase_area(F, ref), rel=REL, abs=1e-9)


@given(fronts_with_reference(min_rows=1))
def test_hypervolume_agrees_with_moocore_and_pymoo(front_ref):
    """Hypervolume equals moocore's on the points inside ref and pymoo's HV on the whole front."""
    F, ref = front_ref
    ours = hypervolume(F, ref)
    inside = F[np.all(F < ref, axis=1)]
    theirs = moocore.hypervolume(inside, ref=ref) if len(inside) else 0.0
    assert ours == pytest.approx(theirs, rel=REL, abs=1e-12)
    assert ours == pytest.approx(HV(ref_point=ref).do(F), rel=REL, abs=1e-12)


@given(fronts_with_reference(n_obj=3, max_rows=12))
def test_hypervolume_in_three_objectives_agrees_with_pymoo(front_ref):
    """With three objectives, hypervolume equals pymoo's HV."""
    F, ref = front_ref
    expected = HV(ref_point=ref).do(F) if len(F) else 0.0
    assert hypervolume(F, ref) == pytest.approx(expected, rel=REL, abs=1e-12)


def test_hypervolume_edge_cases():
    ref = np.array([200.0, 2.0])
    assert hypervolume(np.empty((0, 2)), ref) == 0.0
    assert hypervolume([], ref) == 0.0
    assert hypervolume([[150.0, 1.5]], ref) == pytest.approx(50.0 * 0.5)
    assert hypervolume([[150.0, 1.5], [150.0, 1.5]], ref) == pytest.approx(25.0)
    # On or beyond the reference point in any objective: no contribution.
    assert hypervolume([[200.0, 1.0], [100.0, 2.0], [250.0, 0.0]], ref) == 0.0
    assert hypervolume([[250.0, 0.0], [100.0, 1.0]], ref) == pytest.approx(100.0)
    # A dominated point adds nothing.
    assert hypervolume([[100.0, 1.0], [150.0, 1.5]], ref) == pytest.approx(100.0)


# -- coverage ------------------------------------------------------------------


@given(objective_arrays(), objective_arrays())
def test_coverage_is_a_share_matching_the_definition(A, B):
    """C(A, B) lies in [0, 1] and equals the share of B weakly dominated by some point of A."""
    c = coverage(A, B)
    expected = covered_share(A, B)
    if len(B) == 0:
        assert math.isnan(c)
    else:
        assert 0.0 <= c <= 1.0
        assert c == pytest.approx(expected, abs=1e-12)


@given(objective_arrays(n_obj=3, max_rows=12), objective_arrays(n_obj=3, max_rows=12))
def test_coverage_in_three_objectives_matches_the_definition(A, B):
    """With three objectives, C(A, B) equals the share of B weakly dominated by A."""
    c, expected = coverage(A, B), covered_share(A, B)
    assert (math.isnan(c) and math.isnan(expected)) or c == pytest.approx(expected, abs=1e-12)


@given(objective_arrays(min_rows=1))
def test_coverage_of_a_front_by_itself_is_one(A):
    """C(A, A) = 1 for every non-empty front A."""
    assert coverage(A, A) == 1.0


@given(
    objective_arrays(min_rows=1),
    st.lists(st.tuples(st.integers(0, 1000), st.floats(0, 10), st.floats(0, 10)), max_size=20),
)
def test_coverage_is_one_when_every_point_of_b_is_dominated(A, picks):
    """C(A, B) = 1 when each point of B is a point of A moved up by nonnegative amounts."""
    B = np.array([A[i % len(A)] + (d0, d1) for i, d0, d1 in picks]).reshape(-1, 2)
    if len(B):
        assert coverage(A, B) == 1.0


def test_coverage_edge_cases():
    A = np.array([[1.0, 3.0], [3.0, 1.0]])
    assert math.isnan(coverage(A, np.empty((0, 2))))
    assert math.isnan(coverage([], []))
    assert coverage(np.empty((0, 2)), A) == 0.0
    assert coverage([], A) == 0.0
    assert coverage([], np.ones((1, 3))) == 0.0  # an empty list takes the other's width
    # Equal points cover each other (weak dominance); duplicates of B each count.
    assert coverage([[2.0, 2.0]], [[2.0, 2.0], [2.0, 2.0], [1.0, 5.0]]) == pytest.approx(2 / 3)
    assert coverage(A, [[2.0, 2.0]]) == 0.0
    assert coverage([[2.0, 2.0]], A) == 0.0
    assert coverage(A, [[3.0, 3.0], [0.0, 0.0]]) == 0.5


# -- spacing -------------------------------------------------------------------


@given(objective_arrays(min_rows=2))
def test_spacing_is_nonnegative_and_pymoo_scaled_by_bessel(F):
    """SP >= 0 and equals pymoo's L1 spacing (which divides by n) times sqrt(n / (n - 1))."""
    sp = spacing(F)
    n = len(F)
    assert sp >= 0.0
    theirs = SpacingIndicator().do(F) * math.sqrt(n / (n - 1))
    assert sp == pytest.approx(theirs, rel=1e-7, abs=1e-9)


@given(
    hnp.arrays(np.float64, (2,), elements=st.floats(-100, 100)),
    st.floats(0.01, 10),
    st.floats(0.01, 10),
    st.integers(2, 40),
)
def test_spacing_is_zero_for_evenly_spaced_fronts(start, step0, step1, n):
    """Points at equal steps along a descending line have SP = 0 (up to rounding)."""
    i = np.arange(n)[:, None]
    F = start + i * np.array([step0, -step1])
    assert spacing(F) <= 1e-9 * (step0 + step1 + np.abs(start).max())


@given(
    objective_arrays(min_rows=2, elements=integral),
    hnp.arrays(np.float64, (2,), elements=integral),
)
def test_spacing_is_invariant_to_translation(F, shift):
    """Translating a front leaves SP unchanged."""
    assert spacing(F + shift) == spacing(F)


@given(objective_arrays(min_rows=2, elements=integral))
def test_spacing_normalised_is_spacing_of_the_mapped_front(F):
    """With bounds (l, u), SP equals the SP of (F - l) / (u - l)."""
    lower, upper = np.array([-20.0, -30.0]), np.array([30.0, 10.0])
    mapped = (F - lower) / (upper - lower)
    assert spacing(F, normalise=(lower, upper)) == pytest.approx(spacing(mapped), abs=1e-12)


def test_spacing_edge_cases():
    assert math.isnan(spacing(np.empty((0, 2))))
    assert math.isnan(spacing([[1.0, 2.0]]))
    assert spacing([[1.0, 2.0], [3.0, 0.0]]) == 0.0
    # Duplicates are each other's nearest neighbours: d = (0, 0, 4), mean 4/3,
    # SP = sqrt((16/9 + 16/9 + 64/9) / 2).
    F = [[0.0, 2.0], [0.0, 2.0], [2.0, 0.0]]
    assert spacing(F) == pytest.approx(math.sqrt(48 / 9))
    assert spacing([[0.0, 2.0], [0.0, 2.0]]) == 0.0
    # Hand computed: d = (2, 2, 3), mean 7/3, SP = sqrt((1/9 + 1/9 + 4/9) / 2).
    assert spacing([[0.0, 4.0], [1.0, 3.0], [3.0, 2.0]]) == pytest.approx(math.sqrt(1 / 3))
    # Normalising by bounds rescales each objective.
    F = [[0.0, 0.0], [10.0, 0.0], [30.0, 0.0]]
    assert spacing(F, normalise=([0.0, 0.0], [10.0, 1.0])) == pytest.approx(spacing(F) / 10)


# -- IGD+ ----------------------------------------------------------------------


@given(objective_arrays(min_rows=1), objective_arrays(min_rows=1))
def test_igd_plus_is_nonnegative_and_agrees_with_moocore_and_pymoo(F, Z):
    """IGD+ >= 0 and equals moocore's igd_plus and pymoo's IGDPlus."""
    value = igd_plus(F, Z)
    assert value >= 0.0
    assert value == pytest.approx(moocore.igd_plus(F, ref=Z), rel=1e-9, abs=1e-9)
    assert value == pytest.approx(IGDPlus(Z).do(F), rel=1e-9, abs=1e-9)


@given(objective_arrays(min_rows=1), objective_arrays())
def test_igd_plus_is_zero_when_the_front_contains_the_reference(Z, extra):
    """IGD+ is 0 when every point of the reference front belongs to the front."""
    assert igd_plus(np.vstack([extra, Z]), Z) == 0.0


def test_igd_plus_in_blocks_equals_in_one_go(monkeypatch):
    rng = np.random.default_rng(5)
    F, Z = rng.random((40, 2)), rng.random((37, 2))
    whole = igd_plus(F, Z)
    monkeypatch.setattr(indicators, "_BLOCK_ELEMENTS", 2 * 40 * 3)  # blocks of 3 points of Z
    assert igd_plus(F, Z) == pytest.approx(whole, rel=1e-12)


def test_igd_plus_edge_cases():
    Z = np.array([[0.0, 2.0], [2.0, 0.0]])
    assert math.isnan(igd_plus(np.empty((0, 2)), Z))
    assert math.isnan(igd_plus([], Z))
    # One point: distances to (0, 2) and (2, 0) are |(1, 0)| and |(0, 1)|.
    assert igd_plus([[1.0, 1.0]], Z) == pytest.approx(1.0)
    # Better than the reference in every objective: distance 0.
    assert igd_plus([[-1.0, -1.0]], Z) == 0.0
    assert igd_plus([[1.0, 1.0], [1.0, 1.0]], Z) == igd_plus([[1.0, 1.0]], Z)
    # Duplicated reference points each count.
    assert igd_plus([[0.0, 2.0]], [[0.0, 2.0], [2.0, 0.0], [2.0, 0.0]]) == pytest.approx(4 / 3)
    with pytest.raises(ValueError, match="reference: the reference front is empty"):
        igd_plus(Z, np.empty((0, 2)))


# -- front size and hypervolume ratio -----------------------------------------


def test_front_size_and_hv_ratio():
    assert front_size([]) == 0
    assert front_size([[1.0, 2.0], [1.0, 2.0]]) == 2
    ref = [4.0, 4.0]
    reference = [[1.0, 1.0]]
    assert hv_ratio([[2.0, 2.0]], ref, reference) == pytest.approx(4 / 9)
    assert hv_ratio([], ref, reference) == 0.0
    with pytest.raises(ValueError, match="reference: has no point strictly dominating ref"):
        hv_ratio([[1.0, 1.0]], ref, [[5.0, 0.0]])


# -- bad input -----------------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: hypervolume([[1.0, np.nan]], [2.0, 2.0]), r"F\[0, 1\] is nan"),
        (lambda: hypervolume([[1.0, 1.0], [0.0, np.inf]], [2.0, 2.0]), r"F\[1, 1\] is inf"),
        (lambda: hypervolume([[1.0, 1.0]], [2.0, np.nan]), r"ref\[1\] is nan"),
        (lambda: hypervolume([[1.0, 1.0]], [2.0, 2.0, 2.0]), r"ref: must have shape \(2,\)"),
        (lambda: hypervolume([1.0, 1.0], [2.0, 2.0]), r"F: must have shape \(n, k\)"),
        (lambda: hypervolume(np.ones((2, 2, 2)), [2.0, 2.0]), r"F: must have shape \(n, k\)"),
        (lambda: hypervolume([["a", "b"]], [2.0, 2.0]), r"F: cannot be read"),
        (lambda: coverage([[1.0, 2.0]], [[1.0, -np.inf]]), r"B\[0, 1\] is -inf"),
        (lambda: coverage([[1.0, 2.0]], [[1.0, 2.0, 3.0]]), r"B: has 3 objectives where 2"),
        (lambda: coverage(np.ones((3, 0)), []), r"A: must have at least one objective"),
        (lambda: spacing([[1.0, 2.0], [np.nan, 1.0]]), r"F\[1, 0\] is nan"),
        (lambda: spacing([[0.0, 1.0]] * 2, normalise=(0.0, 1.0)), r"normalise.lower: must have"),
        (lambda: spacing([[0.0, 1.0]] * 2, normalise=[0.0]), r"normalise: must be None or"),
        (
            lambda: spacing([[0.0, 1.0]] * 2, normalise=([0.0, 1.0], [1.0, 1.0])),
            r"upper\[1\] = 1.0 must be greater than lower\[1\] = 1.0",
        ),
        (lambda: igd_plus([[0.0, 1.0]], [[0.0, np.nan]]), r"reference\[0, 1\] is nan"),
        (lambda: igd_plus([[0.0, 1.0, 2.0]], [[0.0, 1.0]]), r"reference: has 2 objectives"),
    ],
    ids=[
        "F-nan",
        "F-inf",
        "ref-nan",
        "ref-shape",
        "F-1d",
        "F-3d",
        "F-text",
        "B-inf",
        "B-width",
        "A-no-objective",
        "spacing-nan",
        "bounds-scalar",
        "bounds-not-pair",
        "bounds-empty-range",
        "reference-nan",
        "reference-width",
    ],
)
def test_bad_input_names_the_argument_and_index(call, message):
    with pytest.raises(ValueError, match=message):
        call()


# -- metadata ------------------------------------------------------------------


def test_registry_metadata():
    assert higher_is_better("hypervolume") is True
    assert higher_is_better("hv") is True
    assert higher_is_better("spacing") is False
    assert higher_is_better("igd_plus") is False
    assert higher_is_better("IGD+") is False
    assert higher_is_better("front_size") is True
    assert higher_is_better("hv_ratio") is True
    assert INDICATORS["coverage"].higher_is_better is None
    assert indicator_info("sp").function is spacing
    for info in INDICATORS.values():
        assert callable(info.function) and info.description and "\n" not in info.description
    assert set(ALIASES.values()) <= set(INDICATORS)


def test_binary_indicator_has_no_direction():
    with pytest.raises(ValueError, match="coverage"):
        higher_is_better("coverage")


def test_unknown_indicator_suggests_the_closest():
    with pytest.raises(UnknownNameError, match="did you mean 'spacing'"):
        higher_is_better("spasing")
