"""MPSO and WMPSO: each rule of docs/mpso.md on its own, then whole runs."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import pathbench
from pathbench import Budget, CountingProblem, Evaluation, Problem, ValidationError
from pathbench.dominance import (
    constrained_dominates,
    constrained_non_dominated,
    crowding_distance,
    non_dominated,
)

REGISTRY = pathbench.get_registry()
MPSO = REGISTRY.entry("algorithm", "mpso").factory
_package = sys.modules[MPSO.__module__.rpartition(".")[0]]
rules = _package.rules
archive = _package.archive


class Band(Problem):
    """A toy constrained problem: coordinates inside a band (-0.2, 0.3) are blocked.

    ``cr`` is the share of blocked coordinates and the blocked ones are the
    collision points, like the path problem's waypoints on occupied cells.
    """

    name = "band"

    def __init__(self, n_var: int = 5, collisions: bool = True, scale: float = 1.0):
        self.n_var, self.n_constr, self.scale = n_var, 1, scale
        self.xl, self.xu = np.full(n_var, -1.0), np.full(n_var, 1.0)
        self.default_generations = 40
        self.report_collisions = collisions

    def _evaluate(self, X):
        F = np.stack([((X - 0.5) ** 2).sum(axis=1), ((X + 0.5) ** 2).sum(axis=1)], axis=1)
        blocked = (X > -0.2) & (X < 0.3)
        extras = {"collisions": blocked} if self.report_collisions else {}
        return Evaluation(F, self.scale * blocked.mean(axis=1, keepdims=True), extras)


class Recorder(Problem):
    """Forwards to a problem and keeps every batch it evaluates with its evaluation."""

    def __init__(self, inner: Problem):
        self.inner, self.name = inner, inner.name
        self.n_var, self.n_constr = inner.n_var, inner.n_constr
        self.xl, self.xu = inner.xl, inner.xu
        self.default_generations = inner.default_generations
        self.batches: list[tuple[np.ndarray, Evaluation]] = []

    def _evaluate(self, X):
        ev = self.inner.evaluate(X)
        self.batches.append((X.copy(), ev))
        return ev


def small(**params):
    return MPSO(swarm_size=20, **params)


# -- construction --------------------------------------------------------------


def test_registered_names_and_wmpso_is_mpso_without_mutation():
    mpso, wmpso = pathbench.load_algorithm("mpso"), pathbench.load_algorithm("wmpso")
    assert isinstance(wmpso, MPSO) and mpso.mutation and not wmpso.mutation
    expected = {k: v for k, v in mpso.params.items() if k != "mutation"}
    assert wmpso.params == expected
    assert pathbench.load_algorithm("wmpso", **wmpso.params).params == wmpso.params
    with pytest.raises(ValidationError, match="mutation"):
        pathbench.load_algorithm("wmpso", mutation=True)


@pytest.mark.parametrize(
    "param, value",
    [
        ("swarm_size", 0),
        ("swarm_size", 2.5),
        ("c1", -1.0),
        ("c2", float("nan")),
        ("w_max", "x"),
        ("gamma", 0.0),
        ("archive_size", 0),
        ("infeasible_archive_size", True),
        ("vmax", -0.1),
        ("generations", 0),
        ("mutation", 1),
        ("infeasible_archive", "yes"),
    ],
)
def test_bad_parameter_is_named(param, value):
    with pytest.raises(ValidationError, match=param):
        MPSO(**{param: value})


def test_w_min_above_w_max_refused():
    with pytest.raises(ValidationError, match="w_min"):
        MPSO(w_max=0.4, w_min=0.9)


@pytest.mark.parametrize(
    "param, value, suggestion",
    [
        ("leader", "crowdng", "crowding"),
        ("truncation", "oneshot", "one-shot"),
        ("bounds", "revers", "reverse"),
    ],
)
def test_unknown_choice_suggests_the_closest(param, value, suggestion):
    with pytest.raises(ValidationError, match=f"did you mean '{suggestion}'"):
        MPSO(**{param: value})


def test_default_budget_follows_the_problem():
    assert MPSO().default_budget(Band()) == Budget(generations=40)
    assert MPSO(generations=7).default_budget(Band()) == Budget(generations=7)
    bare = Band()
    bare.default_generations = None
    assert MPSO().default_budget(bare) == Budget(generations=300)


# -- step 3: leaders -------------------------------------------------------------


def test_leader_archive_is_a_fair_coin_and_the_member_the_most_isolated():
    rng = np.random.default_rng(0)
    feasible_cd = np.array([np.inf, 0.3, 0.9, np.inf, 0.1])
    infeasible_cd = np.array([0.2, np.inf, 0.5, np.inf, np.inf])
    n = 40_000
    from_feasible, member = rules.choose_leaders(n, feasible_cd, infeasible_cd, rng, "crowding")
    assert abs(from_feasible.mean() - 0.5) < 0.02  # 5.7 standard deviations, fixed seed
    assert set(member[from_feasible]) == {0, 3}
    assert set(member[~from_feasible]) == {1, 3, 4}
    # Ties among the largest distances are broken uniformly.
    assert abs((member[from_feasible] == 0).mean() - 1 / 2) < 0.02
    assert abs((member[~from_feasible] == 4).mean() - 1 / 3) < 0.02


def test_leader_with_one_archive_empty_uses_the_other():
    rng = np.random.default_rng(1)
    from_feasible, member = rules.choose_leaders(100, np.empty(0), np.array([1.0, 2.0, 0.5]), rng)
    assert not from_feasible.any() and np.all(member == 1)
    from_feasible, member = rules.choose_leaders(100, np.array([np.inf]), np.empty(0), rng)
    assert from_feasible.all() and np.all(member == 0)
    with pytest.raises(ValueError):
        rules.choose_leaders(3, np.empty(0), np.empty(0), rng)


def test_tournament_leader_frequencies():
    rng = np.random.default_rng(2)
    cd = np.array([np.inf, 0.4, 0.1, 0.7, np.inf])
    n = 60_000
    _, member = rules.choose_leaders(n, cd, np.empty(0), rng, "tournament")
    size = cd.size
    # Member i wins when drawn first against one no better, or second against one worse.
    expected = [((cd <= c).sum() + (cd < c).sum()) / size**2 for c in cd]
    observed = np.bincount(member, minlength=size) / n
    np.testing.assert_allclose(observed, expected, atol=0.01)


# -- step 4: flight --------------------------------------------------------------


def test_inertia_is_linear_from_w_max_to_w_min():
    assert rules.inertia(0, 300, 0.9, 0.4) == pytest.approx(0.9)
    assert rules.inertia(150, 300, 0.9, 0.4) == pytest.approx(0.65)
    assert rules.inertia(300, 300, 0.9, 0.4) == pytest.approx(0.4)


def test_velocity_is_clamped_and_draws_are_per_dimension():
    rng = np.random.default_rng(3)
    X = np.zeros((4, 3))
    P = np.full((4, 3), 10.0)
    G = np.full((4, 3), -10.0)
    vmax = np.array([0.5, 1.0, 100.0])
    lo, hi = np.full(3, -50.0), np.full(3, 50.0)
    X2, V = rules.move(
        X, np.zeros((4, 3)), P, G, w=0.9, c1=2.0, c2=2.0, vmax=vmax, xl=lo, xu=hi, rng=rng
    )
    assert np.all(np.abs(V) <= vmax)
    np.testing.assert_array_equal(X2, V)
    # The third dimension is not clamped: r1, r2 differ between particles.
    assert np.unique(V[:, 2]).size == 4


@pytest.mark.parametrize(
    "mode, expected_v",
    [("reverse", [-2.0, 3.0, -1.0]), ("zero", [0.0, 3.0, 0.0]), ("absorb", [2.0, 3.0, 1.0])],
)
def test_bound_handling(mode, expected_v):
    X = np.array([[1.5, 0.2, -3.0]])
    V = np.array([[2.0, 3.0, 1.0]])
    X2, V2 = rules.apply_bounds(X, V, np.full(3, -1.0), np.full(3, 1.0), mode)
    np.testing.assert_array_equal(X2, [[1.0, 0.2, -1.0]])
    np.testing.assert_array_equal(V2, [expected_v])


# -- step 5: mutation ------------------------------------------------------------


def test_mutation_probability_formula():
    cr = np.array([0.0, 0.1, 0.5, 1.0])
    p = rules.mutation_probability(cr, 7.0)
    assert p[0] == 0.0
    np.testing.assert_allclose(p, (1 - np.exp(-7 * cr)) / (1 + np.exp(-7 * cr)))
    np.testing.assert_allclose(p, np.tanh(3.5 * cr))
    assert np.all(np.diff(p) > 0) and p[-1] < 1


def test_mutation_dimension_uniform_among_collision_points():
    rng = np.random.default_rng(4)
    allowed = np.zeros((30_000, 6), dtype=bool)
    allowed[:, [1, 4, 5]] = True
    allowed[:10_000] = False  # rows without collision points: any dimension
    dims = rules.mutation_dimensions(allowed, rng)
    np.testing.assert_allclose(
        np.bincount(dims[10_000:], minlength=6) / 20_000, [0, 1 / 3, 0, 0, 1 / 3, 1 / 3], atol=0.015
    )
    np.testing.assert_allclose(np.bincount(dims[:10_000], minlength=6) / 10_000, 1 / 6, atol=0.015)


def test_mutation_step_shrinks_with_t():
    steps = [rules.mutation_step(0.5, 100.0, t, 300) for t in range(1, 300)]
    assert steps[0] == pytest.approx(50.0 * (1 - 1 / 300))
    assert np.all(np.diff(steps) < 0) and steps[-1] > 0
    assert rules.mutation_step(0.5, 100.0, 300, 300) == 0.0


def test_mutation_candidates_move_one_coordinate_both_ways_and_clip():
    X = np.array([[0.0, 0.0, 0.0], [0.9, 0.0, 0.0]])
    dims, step, z = np.array([1, 0]), np.array([0.25, 0.5]), np.array([1.0, 1.0])
    XM, XN = rules.mutation_candidates(X, dims, step, z, np.full(3, -1.0), np.full(3, 1.0))
    np.testing.assert_array_equal(XM, [[0.0, 0.25, 0.0], [1.0, 0.0, 0.0]])
    np.testing.assert_array_equal(XN, [[0.0, -0.25, 0.0], [0.4, 0.0, 0.0]])


def test_a_run_mutates_only_infeasible_particles_at_collision_points():
    # A small cr keeps p_m and the steps small, so that clipping rarely truncates a step.
    problem = Recorder(Band(scale=0.05))
    algo = MPSO(swarm_size=51)  # odd: a mutation batch (2 rows each) never looks like a swarm
    tmax = 60
    algo.run(problem, seed=5, budget=Budget(generations=tmax))
    span = problem.xu - problem.xl
    t, early, late = 0, [], []
    for (X, ev), (Y, _) in zip(problem.batches, problem.batches[1:], strict=False):
        if X.shape[0] == algo.swarm_size:
            t += 1  # counts swarm batches; the first is the initialisation
        if Y.shape[0] == algo.swarm_size or X.shape[0] != algo.swarm_size:
            continue
        iteration = t - 1  # the mutation follows the swarm batch of this iteration
        half = Y.shape[0] // 2
        XM, XN = Y[:half], Y[half:]
        differs = (XM[:, None, :] != X[None, :, :]).sum(axis=2)
        for row in range(half):
            (source,) = np.flatnonzero(differs[row] <= 1)
            (j,) = np.flatnonzero((XM[row] != X[source]) | (XN[row] != X[source]))
            cr = ev.violation[source]
            assert cr > 0, "a feasible particle was mutated"
            assert ev.extras["collisions"][source, j], "mutated off a collision point"
            forward, reverse = XM[row, j] - X[source, j], XN[row, j] - X[source, j]
            lo, hi = problem.xl[j], problem.xu[j]
            if lo < XM[row, j] < hi and lo < XN[row, j] < hi:
                assert forward == pytest.approx(-reverse)
                step = span[j] * rules.mutation_probability(cr, algo.gamma) * (1 - iteration / tmax)
                (early if iteration < tmax / 2 else late).append(abs(forward) / step)
    # |forward| / s is |z| for z ~ N(0, 1), early and late alike: the step shrinks as (1 - t/Tmax).
    assert len(early) > 80 and len(late) > 80
    for ratios in (early, late):
        assert abs(np.mean(ratios) - np.sqrt(2 / np.pi)) < 0.15


def test_mutation_keeps_the_forward_mutant_iff_it_c_dominates_the_reverse():
    problem = Recorder(Band())
    algo = small()
    rng = np.random.default_rng(6)
    X = problem.xl + rng.random((20, 5)) * (problem.xu - problem.xl)
    ev = problem.evaluate(X)
    span = problem.xu - problem.xl
    X2, F2, cr2, n = algo._mutate(
        problem, X, ev.F, ev.violation, ev, 3, 10, span, problem.xl, problem.xu, rng, None
    )
    Y, evY = problem.batches[-1]
    assert n == Y.shape[0] // 2 > 0
    changed = np.flatnonzero(np.any(X2 != X, axis=1))
    XM, XN = Y[:n], Y[n:]
    forward = constrained_dominates(evY.F[:n], evY.violation[:n], evY.F[n:], evY.violation[n:])
    expected = np.where(forward[:, None], XM, XN)
    assert set(map(tuple, X2[changed])) <= set(map(tuple, expected))
    np.testing.assert_array_equal(problem.evaluate(X2).F, F2)
    np.testing.assert_array_equal(problem.evaluate(X2).violation, cr2)


def test_mutation_without_collision_extra_picks_any_dimension():
    result = small().run(Band(collisions=False), seed=7, budget=Budget(generations=10))
    assert sum(g.info["mutations"] for g in result.history) > 0


# -- step 6: personal best ---------------------------------------------------------


def test_pbest_rule_with_the_coin():
    rng = np.random.default_rng(8)
    n = 30_000
    PF = np.tile([1.0, 1.0], (n, 1))
    Pcr = np.zeros(n)
    F = np.tile([0.5, 0.5], (n, 1))  # dominates: always replaces
    assert rules.pbest_replacement(F, Pcr, PF, Pcr, rng).all()
    F = np.tile([2.0, 2.0], (n, 1))  # dominated: never
    assert not rules.pbest_replacement(F, Pcr, PF, Pcr, rng).any()
    F = np.tile([0.5, 2.0], (n, 1))  # incomparable, same cr: a fair coin
    assert abs(rules.pbest_replacement(F, Pcr, PF, Pcr, rng).mean() - 0.5) < 0.02
    # Incomparable objectives with a lower cr: c-dominates, always replaces.
    assert rules.pbest_replacement(F, Pcr, PF, Pcr + 0.1, rng).all()
    # Dominating objectives but a higher cr: neither c-dominates, so the coin decides.
    F = np.tile([0.5, 0.5], (n, 1))
    assert abs(rules.pbest_replacement(F, Pcr + 0.1, PF, Pcr, rng).mean() - 0.5) < 0.02


# -- step 7: archives ------------------------------------------------------------

_values = st.sampled_from([0.0, 1.0, 2.0, 3.0]) | st.floats(0, 10, allow_nan=False)


@given(
    old=hnp.arrays(np.float64, st.tuples(st.integers(0, 8), st.just(3)), elements=_values),
    new=hnp.arrays(np.float64, st.tuples(st.integers(0, 50), st.just(3)), elements=_values),
    capacity=st.integers(1, 8),
    constrained=st.booleans(),
    truncation=st.sampled_from(["iterative", "one-shot"]),
)
def test_archive_update_keeps_capacity_non_dominance_and_uniqueness(
    old, new, capacity, constrained, truncation
):
    """An updated archive is within capacity, (c-)non-dominated and free of repeated objectives."""

    def cr(rows):
        return rows[:, 2] if constrained else np.zeros(len(rows))

    options = dict(capacity=capacity, constrained=constrained, truncation=truncation)
    empty = archive.Archive.empty(1, 2)
    start = archive.update_archive(empty, np.zeros((len(old), 1)), old[:, :2], cr(old), **options)
    result = archive.update_archive(start, np.zeros((len(new), 1)), new[:, :2], cr(new), **options)
    assert len(result) <= capacity
    assert len(result) >= min(1, len(new) + len(start))
    if constrained:
        assert constrained_non_dominated(result.F, result.cr).all()
    else:
        assert non_dominated(result.F).all()
    assert np.unique(result.F, axis=0).shape[0] == len(result)
    np.testing.assert_array_equal(result.crowding, crowding_distance(result.F))


@given(
    F=hnp.arrays(np.float64, st.tuples(st.integers(1, 40), st.integers(1, 3)), elements=_values),
    capacity=st.integers(1, 40),
)
def test_fast_iterative_truncation_equals_recomputing(F, capacity):
    """Incremental crowding truncation keeps the rows that recomputing after each removal keeps."""
    fast, reference = archive.truncate(F, capacity), archive.truncate_naive(F, capacity)
    np.testing.assert_array_equal(fast, reference)


def test_one_shot_truncation_drops_a_whole_cluster_iterative_keeps_one():
    F = np.array([[0, 10], [2, 8], [5, 5], [5.1, 4.9], [5.2, 4.8], [8, 2], [10, 0]])
    np.testing.assert_array_equal(archive.truncate(F, 4, "one-shot"), [0, 1, 5, 6])
    iterative = archive.truncate(F, 4, "iterative")
    assert np.isin(iterative, [2, 3, 4]).sum() == 1 and {0, 6} <= set(iterative)


def test_duplicates_keep_the_first_occurrence():
    F = np.array([[1.0, 2.0], [0.0, 3.0], [1.0, 2.0], [0.0, 3.0], [2.0, 1.0]])
    np.testing.assert_array_equal(archive.drop_duplicates(F), [0, 1, 4])


# -- whole runs ------------------------------------------------------------------


def test_initial_archive_is_the_non_dominated_feasible_part_of_the_first_swarm():
    problem = Recorder(Band())
    result = small(archive_size=50).run(problem, seed=9, budget=Budget(generations=1))
    X, ev = problem.batches[0]
    ok = ev.feasible
    front = np.unique(ev.F[ok][non_dominated(ev.F[ok])], axis=0)
    np.testing.assert_array_equal(np.unique(result.history[0].F, axis=0), front)
    assert result.n_generations == 1 and result.n_evals == 20


def test_generation_budget_means_tmax_swarms_and_evaluations_are_counted():
    for mutation in (True, False):
        counter = CountingProblem(Band())
        seen = []
        result = small(mutation=mutation).run(
            counter, seed=10, budget=Budget(generations=12), callback=seen.append
        )
        assert result.n_generations == len(result.history) == len(seen) == 12
        assert [g.index for g in result.history] == list(range(12))
        mutations = sum(g.info["mutations"] for g in result.history)
        assert result.n_evals == counter.count == 20 * 12 + 2 * mutations
        assert result.history[-1].n_evals == result.n_evals
        assert (mutations > 0) == mutation
        assert all(
            g.info["feasible_archive"] <= 8 and g.info["infeasible_archive"] <= 8
            for g in result.history
        )


@pytest.mark.parametrize("evaluations", [20, 57, 333, 1000])
def test_evaluation_budget_is_never_exceeded(evaluations):
    mpso = small().run(Band(), seed=11, budget=Budget(evaluations=evaluations))
    wmpso = small(mutation=False).run(Band(), seed=11, budget=Budget(evaluations=evaluations))
    assert mpso.n_evals <= evaluations
    assert wmpso.n_evals == 20 * (evaluations // 20) and wmpso.n_generations == evaluations // 20
    with pytest.raises(ValueError, match="initial swarm"):
        small().run(Band(), seed=11, budget=Budget(evaluations=19))


def test_same_seed_same_run_other_seed_other_run_global_state_untouched():
    np.random.seed(0)
    state = np.random.get_state()
    a = small().run(Band(), seed=12, budget=Budget(generations=15))
    b = small().run(Band(), seed=12, budget=Budget(generations=15))
    c = small().run(Band(), seed=13, budget=Budget(generations=15))
    after = np.random.get_state()
    assert np.array_equal(after[1], state[1]) and after[2:] == state[2:]
    np.testing.assert_array_equal(a.X, b.X)
    np.testing.assert_array_equal(a.F, b.F)
    assert a.n_evals == b.n_evals
    assert all(np.array_equal(g.F, h.F) for g, h in zip(a.history, b.history, strict=True))
    assert not (a.F.shape == c.F.shape and np.array_equal(a.F, c.F))


@pytest.mark.parametrize(
    "params",
    [
        dict(infeasible_archive=False),
        dict(leader="tournament"),
        dict(truncation="one-shot"),
        dict(bounds="zero"),
        dict(bounds="absorb"),
    ],
)
def test_options_run_and_return_a_feasible_front(params):
    problem = Band()
    result = small(**params).run(problem, seed=14, budget=Budget(generations=15))
    assert len(result.F) > 0
    ev = problem.evaluate(result.X)
    assert ev.feasible.all() and np.all(non_dominated(result.F))
    np.testing.assert_array_equal(ev.F, result.F)
    if params.get("infeasible_archive") is False:
        assert all(g.info["infeasible_archive"] == 0 for g in result.history)


@pytest.mark.parametrize("scenario", ["paper-exp1", "paper-exp2"])
@pytest.mark.parametrize("name", ["mpso", "wmpso"])
def test_paper_scenarios_give_collision_free_paths(scenario, name):
    problem = pathbench.load_problem(scenario)
    result = pathbench.load_algorithm(name).run(problem, seed=0, budget=Budget(generations=30))
    assert result.n_generations == 30
    if len(result.X):
        assert problem.exact_check(result.X).all()
        assert problem.evaluate(result.X).feasible.all()
    for seed in (1, 2):
        more = pathbench.load_algorithm(name).run(problem, seed=seed, budget=Budget(generations=30))
        assert problem.exact_check(more.X).all()
