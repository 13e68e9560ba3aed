"""Warm starts: ``init = "random" | "seeded"`` on MPSO, WMPSO and the pymoo algorithms."""

from __future__ import annotations

import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import pathbench
from pathbench import Budget, Evaluation, Problem, ValidationError
from pathbench.warmstart import INITS, initial_population, is_warm

ROOT = Path(__file__).resolve().parents[1]
pp = sys.modules[pathbench.get_registry(ROOT).entry("problem", "paper-exp1").factory.__module__]
PYMOO = ["nsga2", "sms-emoa", "spea2", "rvea", "gde3", "mopso-cd", "cmopso"]
SWARMS = ["mpso", "wmpso"]
MARK = 0.875  # the first coordinate of every seed of the toy problem


class Band(Problem):
    """Coordinates inside (-0.2, 0.3) are blocked; no seeds offered."""

    name = "band"

    def __init__(self, n_var: int = 4):
        self.n_var, self.n_constr = n_var, 1
        self.xl, self.xu = np.full(n_var, -1.0), np.full(n_var, 1.0)
        self.batches: list[np.ndarray] = []

    def _evaluate(self, X):
        self.batches.append(X.copy())
        F = np.stack([((X - 0.5) ** 2).sum(axis=1), ((X + 0.5) ** 2).sum(axis=1)], axis=1)
        blocked = (X > -0.2) & (X < 0.3)
        return Evaluation(F, blocked.mean(axis=1, keepdims=True))


class SeededBand(Band):
    """The band problem with seeds: first coordinate MARK, the others drawn from the rng."""

    name = "seeded-band"

    def __init__(self, n_var: int = 4):
        super().__init__(n_var)
        self.seed_calls = 0

    def seed_paths(self, n, rng):
        self.seed_calls += 1
        X = rng.uniform(0.3, 1.0, size=(n, self.n_var))
        X[:, 0] = MARK
        return X


def paper():
    return pp.load_scenario(pp.SCENARIO_DIR / "paper-exp1.toml")


# -- parameters ----------------------------------------------------------------------


@pytest.mark.parametrize("name", SWARMS + PYMOO)
def test_init_defaults_to_random_and_a_bad_value_is_named(name):
    assert pathbench.load_algorithm(name).init == "random"
    assert pathbench.load_algorithm(name, init="seeded").params["init"] == "seeded"
    with pytest.raises(ValidationError, match=r"init.*'seded'.*did you mean 'seeded'"):
        pathbench.load_algorithm(name, init="seded")


def test_is_warm_reads_parameters():
    assert INITS[0] == "random"
    assert is_warm({"init": "seeded"}) and not is_warm({"init": "random"})
    assert not is_warm({}) and not is_warm(None)


@pytest.mark.parametrize("name", SWARMS + PYMOO)
def test_seeded_without_seed_paths_is_a_clear_error(name):
    algorithm = pathbench.load_algorithm(name, init="seeded", **pop(name, 10))
    with pytest.raises(
        ValidationError,
        match=r"init='seeded' needs a problem that offers "
        r"seed_paths.*'band'",
    ):
        algorithm.run(Band(), seed=0, budget=Budget(generations=2))


def pop(name: str, size: int) -> dict:
    return {"swarm_size": size} if name in SWARMS else {"pop_size": size}


# -- what a seeded run starts from ----------------------------------------------------------


@pytest.mark.parametrize("name", SWARMS)
def test_swarm_starts_from_the_seeds_drawn_first_from_the_run_generator(name):
    problem = SeededBand()
    pathbench.load_algorithm(name, swarm_size=12, init="seeded").run(
        problem, seed=5, budget=Budget(generations=3)
    )
    expected = SeededBand().seed_paths(12, np.random.default_rng(5))
    assert np.array_equal(problem.batches[0], expected)
    assert problem.seed_calls == 1


@pytest.mark.parametrize("name", SWARMS)
def test_random_swarm_is_the_uniform_draw(name):
    problem = Band()
    pathbench.load_algorithm(name, swarm_size=12).run(problem, seed=5, budget=Budget(generations=2))
    rng = np.random.default_rng(5)
    assert np.array_equal(problem.batches[0], -1.0 + rng.random((12, 4)) * 2.0)


@pytest.mark.parametrize("name", PYMOO)
def test_pymoo_initial_population_comes_from_the_seeds_and_is_counted(name):
    problem = SeededBand()
    size = 12
    result = pathbench.load_algorithm(name, init="seeded", **pop(name, size)).run(
        problem, seed=3, budget=Budget(evaluations=60)
    )
    first = problem.batches[0]
    assert len(first) == size and np.all(first[:, 0] == MARK)
    # The run's own evaluations, then run()'s re-evaluation of the front it returns.
    assert result.n_evals + result.n_check_evals == sum(len(b) for b in problem.batches)
    assert result.n_evals <= 60
    again = SeededBand()
    other = pathbench.load_algorithm(name, init="seeded", **pop(name, size)).run(
        again, seed=3, budget=Budget(evaluations=60)
    )
    assert np.array_equal(result.F, other.F)
    assert all(np.array_equal(a, b) for a, b in zip(problem.batches, again.batches, strict=True))


def test_initial_population_checks_what_seed_paths_returns():
    class Wrong(SeededBand):
        def seed_paths(self, n, rng):
            return np.zeros((n, self.n_var + 1))

    with pytest.raises(RuntimeError, match=r"seed_paths\(5, rng\) returned an array of shape"):
        initial_population(Wrong(), 5, np.random.default_rng(0), "seeded", where="test")

    class Far(SeededBand):
        def seed_paths(self, n, rng):
            return np.full((n, self.n_var), 7.0)

    X = initial_population(Far(), 3, np.random.default_rng(0), "seeded", where="test")
    assert np.all(X == 1.0)  # clipped into the box


# -- on the paper's problem -------------------------------------------------------------


@pytest.mark.parametrize("name", ["mpso", "nsga2"])
def test_seeded_run_on_the_paper_problem_is_feasible_from_the_first_generation(name):
    """A cold start on paper-exp1 has no feasible path in its first population; a warm start
    has several, and ends with a feasible front."""
    budget = Budget(evaluations=90)
    cold = pathbench.load_algorithm(name, **pop(name, 30)).run(paper(), seed=1, budget=budget)
    warm = pathbench.load_algorithm(name, init="seeded", **pop(name, 30)).run(
        paper(), seed=1, budget=budget
    )
    assert len(cold.history[0].F) == 0
    assert len(warm.history[0].F) >= 1 and len(warm.F) >= 1
    problem = paper()
    assert np.all(problem.evaluate(warm.X).feasible) and np.all(problem.exact_check(warm.X))
    assert warm.n_evals <= 90 and cold.n_evals <= 90


def test_seeded_swarm_same_seed_same_run():
    runs = [
        pathbench.load_algorithm("mpso", swarm_size=20, init="seeded").run(
            paper(), seed=4, budget=Budget(evaluations=200)
        )
        for _ in range(2)
    ]
    assert np.array_equal(runs[0].F, runs[1].F) and runs[0].n_evals == runs[1].n_evals <= 200
    assert runs[0].info["init"] == "seeded"


# -- studies and reports keep the tracks apart --------------------------------------------

STUDY = """
name = "tracks"
runs = 1
[problems.paper-exp1]
[algorithms.nsga2]
init = { grid = ["random", "seeded"] }
[algorithms.fast]
name = "mpso"
init = "seeded"
[algorithms.wide]
name = "mpso"
swarm_size = { grid = [10, 20] }
init = "seeded"
[algorithms.mpso]
[indicators.hv]
ref = [200.0, 2.0]
"""


def test_a_warm_start_always_shows_in_its_label():
    import tomllib

    from pathbench.study.spec import parse_study

    spec = parse_study(tomllib.loads(STUDY), registry=pathbench.get_registry(ROOT))
    labels = [a.label for a in spec.algorithms]
    assert labels == [
        "nsga2[init=random]",
        "nsga2[init=seeded]",
        "fast[init=seeded]",
        "wide[swarm_size=10,init=seeded]",
        "wide[swarm_size=20,init=seeded]",
        "mpso",
    ]
    fast = spec.algorithms[2]
    assert (fast.group, fast.grid, fast.params) == ("fast", {}, {"init": "seeded"})


def test_the_report_marks_warm_rows_and_says_what_a_cross_track_test_compares():
    import pandas as pd

    from pathbench.report.data import ScenarioData
    from pathbench.report.tables import hypervolume_table, summary_table, warm_starts

    algorithms = [("nsga2", {}), ("nsga2[init=seeded]", {"init": "seeded"})]
    runs = pd.DataFrame(
        [
            {
                "problem": "p",
                "algorithm": a,
                "run": r,
                "status": "ok",
                "hv": 10.0 + r + i,
                "spacing": 1.0,
                "front_size": 3,
                "n_evals": 100,
                "wall_time": 0.5,
            }
            for i, (a, _) in enumerate(algorithms)
            for r in range(4)
        ]
    )
    tidy = runs.melt(
        id_vars=["problem", "algorithm", "run"],
        value_vars=["hv", "spacing", "front_size", "n_evals", "wall_time"],
        var_name="indicator",
        value_name="value",
    )
    study = SimpleNamespace(
        algorithms=[
            SimpleNamespace(label=a, name="nsga2", params=p, budget=None) for a, p in algorithms
        ],
        problems=[SimpleNamespace(label="p", name="p", overrides={})],
        indicators={"hv": {"ref": [200.0, 2.0]}},
        reference_front=None,
    )
    from pathbench.indicators import INDICATORS

    data = ScenarioData(
        SimpleNamespace(study=study, runs=runs, indicators=lambda: dict(INDICATORS)), "p"
    )
    assert warm_starts(data) == ["nsga2[init=seeded]"]
    hv = hypervolume_table(data, tidy)
    assert list(hv.display["algorithm"]) == ["nsga2", "nsga2[init=seeded] (warm start)"]
    assert "seeded paths" in hv.note and "compares the tracks" not in hv.note
    summary, _ = summary_table(data, tidy, baseline="nsga2", alpha=0.05)
    assert "nsga2[init=seeded] (warm start)" in set(summary.display["algorithm"])
    assert "A test between a warm and a cold start compares the tracks" in summary.note


def test_the_maps_study_holds_both_tracks_of_each_algorithm_at_both_k():
    from pathbench.study.spec import load_study

    spec = load_study(ROOT / "studies" / "maps-warm.toml", pathbench.get_registry(ROOT))
    assert [a.label for a in spec.algorithms] == [
        "mpso[init=random]",
        "mpso[init=seeded]",
        "nsga2[init=random]",
        "nsga2[init=seeded]",
        "danger-sweep",
    ]
    assert {p.grid["waypoints"] for p in spec.problems} == {8, 16} and len(spec.problems) == 6
    for entry in spec.problems:
        problem = pathbench.get_registry(ROOT).load_problem(entry.name, **entry.overrides)
        assert problem.encoding == "waypoints" and problem.n_var == 2 * entry.grid["waypoints"]
        assert len(problem.world.sources.positions) == 1
