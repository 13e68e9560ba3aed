"""MPSO's archive upkeep and personal-best rule against their first, array-based versions."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import pathbench
from pathbench import Budget
from pathbench.dominance import (
    constrained_dominates,
    constrained_non_dominated,
    crowding_distance,
    non_dominated,
)

MPSO = type(pathbench.load_algorithm("mpso"))
_package = sys.modules[MPSO.__module__.rpartition(".")[0]]
archive, rules, swarm = _package.archive, _package.rules, _package.swarm


def reference_update(old, X, F, cr, *, capacity, constrained, truncation="iterative"):
    """The archive update as first written: dominance masks, duplicates and truncation on
    arrays, crowding recomputed from scratch (the reference)."""
    if len(F) == 0:
        return old
    X = np.concatenate([old.X, X])
    F = np.concatenate([old.F, F])
    cr = np.concatenate([old.cr, cr])
    keep = np.flatnonzero(constrained_non_dominated(F, cr) if constrained else non_dominated(F))
    keep = keep[archive.drop_duplicates(F[keep])]
    if truncation == "iterative":
        keep = keep[archive.truncate_naive(F[keep], capacity)]
    else:
        keep = keep[archive.truncate(F[keep], capacity, truncation)]
    Fk = F[keep]
    return archive.Archive(X[keep], Fk, cr[keep], crowding_distance(Fk) if len(Fk) else np.empty(0))


def reference_pbest(F, cr, PF, Pcr, rng):
    """The personal-best rule as first written (the reference)."""
    new_wins = constrained_dominates(F, cr, PF, Pcr)
    old_wins = constrained_dominates(PF, Pcr, F, cr)
    coin = rng.random(F.shape[0]) < 0.5
    return new_wins | (~old_wins & coin)


def assert_same_archive(a, b):
    for name in ("X", "F", "cr", "crowding"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


coarse = st.one_of(st.integers(0, 4).map(float), st.floats(0.0, 10.0))


@st.composite
def upkeep_cases(draw):
    """An archive and candidates with coarse values (ties, duplicates, equal cr), the options."""
    n_old, n_new = draw(st.integers(0, 10)), draw(st.integers(0, 60))
    F = draw(hnp.arrays(np.float64, (n_old + n_new, 2), elements=coarse))
    cr = draw(
        hnp.arrays(
            np.float64,
            (n_old + n_new,),
            elements=st.one_of(st.sampled_from([0.0, 0.25, 0.5]), st.floats(0, 1)),
        )
    )
    X = np.arange((n_old + n_new) * 3, dtype=float).reshape(-1, 3)
    capacity = draw(st.integers(1, 10))
    constrained = draw(st.booleans())
    truncation = draw(st.sampled_from(archive.TRUNCATIONS))
    # The old archive is itself a result of an update, as in a run.
    options = dict(capacity=capacity, constrained=constrained, truncation=truncation)
    old = reference_update(archive.Archive.empty(3, 2), X[:n_old], F[:n_old], cr[:n_old], **options)
    return old, X[n_old:], F[n_old:], cr[n_old:], options


@settings(max_examples=150)
@given(upkeep_cases())
def test_archive_update_equals_the_array_version(case):
    """Any merge of candidates into an archive gives the reference's members in the same
    order, and the same crowding distances, bit for bit."""
    old, X, F, cr, options = case
    assert_same_archive(
        archive.update_archive(old, X, F, cr, **options), reference_update(old, X, F, cr, **options)
    )


@given(
    hnp.arrays(np.float64, st.tuples(st.integers(0, 40), st.just(2)), elements=coarse), st.data()
)
def test_c_non_dominated_sweep_equals_the_matrix(F, data):
    """The O(n log n) constrained non-dominated filter keeps exactly the rows the pairwise
    matrix keeps."""
    cr = data.draw(hnp.arrays(np.float64, (F.shape[0],), elements=st.sampled_from([0.0, 0.5, 1.0])))
    f0, f1 = F.T.tolist() if len(F) else ([], [])
    expected = np.flatnonzero(constrained_non_dominated(F, cr)).tolist()
    assert archive._c_non_dominated_2d(f0, f1, cr.tolist()) == expected


@settings(max_examples=40)
@given(
    hnp.arrays(np.float64, st.tuples(st.integers(0, 40), st.just(2)), elements=coarse),
    hnp.arrays(np.float64, st.tuples(st.just(40), st.just(2)), elements=coarse),
    st.integers(0, 2**32),
)
def test_pbest_replacement_equals_the_two_way_rule(F, PF, seed):
    """The personal-best rule with shared comparisons replaces the same particles and draws
    the same numbers as the rule written with constrained_dominates both ways."""
    n = F.shape[0]
    PF = PF[:n]
    rng = np.random.default_rng(seed)
    cr, Pcr = rng.choice([0.0, 0.5, 1.0], n), rng.choice([0.0, 0.5, 1.0], n)
    a, b = np.random.default_rng(seed), np.random.default_rng(seed)
    np.testing.assert_array_equal(
        rules.pbest_replacement(F, cr, PF, Pcr, a), reference_pbest(F, cr, PF, Pcr, b)
    )
    assert a.random() == b.random()


@pytest.mark.parametrize(
    "params",
    [
        {},
        {"truncation": "one-shot"},
        {"mutation": False},
        {"leader": "tournament", "archive_size": 3},
    ],
)
def test_runs_equal_those_of_the_array_versions(params, monkeypatch):
    """MPSO runs on paper-exp1 give, seed for seed, the fronts and histories (every
    generation's front and numbers) of runs with the reference upkeep."""
    problem = pathbench.load_problem("paper-exp1")
    algorithm = pathbench.load_algorithm("mpso", **params)
    budget = Budget(generations=60)
    quick = algorithm.run(problem, seed=3, budget=budget)
    monkeypatch.setattr(swarm, "update_archive", reference_update)
    monkeypatch.setattr(swarm, "pbest_replacement", reference_pbest)
    plain = algorithm.run(problem, seed=3, budget=budget)
    np.testing.assert_array_equal(quick.X, plain.X)
    np.testing.assert_array_equal(quick.F, plain.F)
    assert quick.info == plain.info and quick.n_evals == plain.n_evals
    for a, b in zip(quick.history, plain.history, strict=True):
        assert (a.index, a.n_evals, dict(a.info)) == (b.index, b.n_evals, dict(b.info))
        np.testing.assert_array_equal(a.F, b.F)
