"""Properties of Pareto and constrained dominance, the non-dominated filter and crowding."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from strategies import objective_arrays, small_ints, vectors

from pathbench.dominance import (
    constrained_dominance_matrix,
    constrained_dominates,
    constrained_non_dominated,
    crowding_distance,
    dominance_matrix,
    dominates,
    non_dominated,
)

violations = st.one_of(st.just(0.0), st.floats(0, 1, allow_nan=False))


@given(vectors())
def test_pareto_is_irreflexive(a):
    """No vector dominates itself."""
    assert not dominates(a, a)


@given(vectors(), vectors())
def test_pareto_is_asymmetric(a, b):
    """If a dominates b, b does not dominate a."""
    assert not (dominates(a, b) and dominates(b, a))


@given(vectors(), vectors(), vectors())
def test_pareto_is_transitive(a, b, c):
    """a ≺ b and b ≺ c imply a ≺ c."""
    if dominates(a, b) and dominates(b, c):
        assert dominates(a, c)


def test_pareto_by_hand():
    assert dominates([1, 2], [1, 3])
    assert not dominates([1, 2], [1, 2])
    assert not dominates([1, 3], [2, 2])
    np.testing.assert_array_equal(dominates([[0, 0], [2, 2]], [1, 1]), [True, False])


@given(vectors(), violations)
def test_constrained_is_irreflexive(a, cr):
    """No solution c-dominates itself."""
    assert not constrained_dominates(a, cr, a, cr)


@given(vectors(), violations, vectors(), violations)
def test_constrained_is_asymmetric(a, cra, b, crb):
    """If a c-dominates b, b does not c-dominate a."""
    assert not (constrained_dominates(a, cra, b, crb) and constrained_dominates(b, crb, a, cra))


@given(vectors(), vectors(), violations)
def test_constrained_equals_pareto_on_equal_cr(a, b, cr):
    """With equal blocked degree, c-dominance is Pareto dominance."""
    assert constrained_dominates(a, cr, b, cr) == dominates(a, b)


@given(objective_arrays(max_rows=12))
def test_constrained_on_feasible_sets_is_pareto(F):
    """On a feasible set (cr = 0 everywhere) the c-dominance matrix is the Pareto one."""
    np.testing.assert_array_equal(
        constrained_dominance_matrix(F, np.zeros(len(F))), dominance_matrix(F)
    )


def test_constrained_is_not_debs_rule():
    """A feasible point does not c-dominate an infeasible one whose objectives dominate it."""
    feasible, infeasible = np.array([5.0, 5.0]), np.array([1.0, 1.0])
    assert not constrained_dominates(feasible, 0.0, infeasible, 0.3)
    assert not constrained_dominates(infeasible, 0.3, feasible, 0.0)
    # Mutually non-dominated objectives: the smaller blocked degree wins.
    assert constrained_dominates([1.0, 5.0], 0.0, [5.0, 1.0], 0.2)
    # Dominating objectives need a blocked degree no larger.
    assert constrained_dominates([1.0, 1.0], 0.2, [2.0, 2.0], 0.2)


@given(objective_arrays(max_rows=12), st.data())
def test_constrained_matrix_matches_pairwise(F, data):
    """The c-dominance matrix agrees with the pairwise relation entry by entry."""
    cr = data.draw(hnp.arrays(np.float64, (len(F),), elements=st.sampled_from([0.0, 0.1, 0.5])))
    D = constrained_dominance_matrix(F, cr)
    for i in range(len(F)):
        for j in range(len(F)):
            assert D[i, j] == constrained_dominates(F[i], cr[i], F[j], cr[j])


@given(objective_arrays(max_rows=40))
def test_non_dominated_output_is_mutually_non_dominated(F):
    """No kept point dominates another kept point."""
    kept = F[non_dominated(F)]
    assert not dominance_matrix(kept).any()


@given(objective_arrays(max_rows=40))
def test_every_removed_point_is_dominated_by_a_kept_one(F):
    """Each removed point is dominated by at least one kept point."""
    mask = non_dominated(F)
    kept, removed = F[mask], F[~mask]
    for point in removed:
        assert dominates(kept, point).any()


@given(objective_arrays(max_rows=40, n_obj=2))
def test_two_objective_sweep_equals_the_matrix(F):
    """The O(n log n) sweep gives the same mask as the dominance matrix."""
    expected = ~dominance_matrix(F).any(axis=0) if len(F) else np.zeros(0, bool)
    np.testing.assert_array_equal(non_dominated(F), expected)


@given(objective_arrays(max_rows=20, n_obj=3))
def test_non_dominated_in_three_objectives(F):
    """The filter works for more than two objectives too."""
    mask = non_dominated(F)
    assert not dominance_matrix(F[mask]).any()


def test_duplicates_are_all_kept():
    F = np.array([[1.0, 1.0], [1.0, 1.0], [2.0, 2.0]])
    np.testing.assert_array_equal(non_dominated(F), [True, True, False])


@given(objective_arrays(max_rows=12), st.data())
def test_constrained_non_dominated_keeps_exactly_the_undominated(F, data):
    """A row is kept iff no row c-dominates it."""
    cr = data.draw(hnp.arrays(np.float64, (len(F),), elements=st.sampled_from([0.0, 0.2])))
    mask = constrained_non_dominated(F, cr)
    for j in range(len(F)):
        beaten = any(constrained_dominates(F[i], cr[i], F[j], cr[j]) for i in range(len(F)))
        assert mask[j] == (not beaten)


@given(objective_arrays(min_rows=0, max_rows=2))
def test_crowding_two_or_fewer_are_infinite(F):
    """With two points or fewer every crowding distance is infinite."""
    assert np.all(np.isinf(crowding_distance(F)))


@given(objective_arrays(min_rows=3, max_rows=30))
def test_crowding_is_non_negative_and_extremes_infinite(F):
    """Distances are >= 0; per objective with a non-zero range, a minimum and a maximum are
    infinite."""
    d = crowding_distance(F)
    assert np.all(d >= 0)
    for j in range(F.shape[1]):
        if np.ptp(F[:, j]) > 0:
            assert np.isinf(d[F[:, j] == F[:, j].min()]).any()
            assert np.isinf(d[F[:, j] == F[:, j].max()]).any()


@given(objective_arrays(min_rows=3, max_rows=30), st.data())
def test_crowding_is_permutation_equivariant_without_ties(F, data):
    """Reordering points with no tie in any objective reorders their distances."""
    _, first = np.unique(F[:, 0], return_index=True)
    F = F[np.sort(first)]
    _, first = np.unique(F[:, 1], return_index=True)
    F = F[np.sort(first)]
    perm = data.draw(st.permutations(range(len(F))))
    np.testing.assert_allclose(crowding_distance(F)[list(perm)], crowding_distance(F[list(perm)]))


def test_crowding_by_hand():
    F = np.array([[0.0, 4.0], [1.0, 2.0], [3.0, 1.0], [4.0, 0.0]])
    d = crowding_distance(F)
    assert np.isinf(d[0]) and np.isinf(d[3])
    assert d[1] == pytest.approx(3 / 4 + 3 / 4)
    assert d[2] == pytest.approx(3 / 4 + 2 / 4)


def test_crowding_skips_an_objective_of_zero_range():
    F = np.array([[0.0, 1.0], [1.0, 1.0], [3.0, 1.0]])
    d = crowding_distance(F)
    assert d[1] == pytest.approx(1.0)


@given(hnp.arrays(np.float64, (5, 2), elements=small_ints))
def test_dominance_matrix_diagonal_is_false(F):
    """The dominance matrix has a false diagonal."""
    assert not np.diag(dominance_matrix(F)).any()


@given(objective_arrays(min_rows=1, max_rows=10), objective_arrays(min_rows=1, max_rows=10))
def test_two_objective_fast_path_equals_the_general_rule(A, B):
    """For two objectives, dominates agrees with the all/any definition on every pair."""
    expected = np.all(A[:, None] <= B[None], axis=-1) & np.any(A[:, None] < B[None], axis=-1)
    np.testing.assert_array_equal(dominates(A[:, None], B[None]), expected)
