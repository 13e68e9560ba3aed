"""Reference fronts of studies: lattice and union providers, per-run IGD+ and HV ratio."""

from __future__ import annotations

import shutil
import sqlite3
from pathlib import Path

import numpy as np
import pytest
from helpers import WORKSPACE, copy_workspace, write

import pathbench
from pathbench import ValidationError
from pathbench.indicators import hv_ratio, hypervolume, igd_plus
from pathbench.registry import discover
from pathbench.study import load_results, run_study
from pathbench.study.spec import load_study

ROOT = Path(__file__).parents[1]

UNION = """
name = "toy-union"
runs = {runs}
seed = 5
budget = {{ generations = 3 }}
reference_front = "union"
[problems.toy]
[problems.toy-shift]
name = "toy"
shift = 0.3
[algorithms.search]
[algorithms.wide]
name = "search"
pop_size = 20
[indicators.hv]
ref = [4.0, 4.0]
"""

LATTICE = """
name = "lattice-ref"
runs = 2
seed = 11
reference_front = {reference}
[problems.exp1]
name = "paper-exp1"
lines = 4
[algorithms.mpso]
budget = {{ generations = 60 }}
swarm_size = 20
[indicators.hv]
ref = [200.0, 2.0]
"""


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    return copy_workspace(tmp_path_factory, "refs")


def assert_indicators_recomputed(results):
    """Every ok run's igd_plus and hv_ratio equal a recomputation from its stored front."""
    ref = results.study.hv_ref
    ok = results.runs[results.runs["status"] == "ok"]
    assert len(ok) > 0
    for row in ok.itertuples():
        Z = results.reference_front(row.problem)
        _, F = results.front(row.problem, row.algorithm, row.run)
        expected_igd = igd_plus(F, Z) if len(F) else np.nan
        np.testing.assert_equal(row.igd_plus, expected_igd)
        assert row.hv_ratio == hv_ratio(F, ref, Z)


@pytest.fixture(scope="module")
def union(workspace, tmp_path_factory):
    out = tmp_path_factory.mktemp("union")
    study = write(out, UNION.format(runs=1))
    first = run_study(study, out=out / "r", workers=1, workspace=workspace, quiet=True)
    assert first.complete
    before = load_results(out / "r")
    write(out, UNION.format(runs=3))
    more = run_study(study, out=out / "r", workers=1, workspace=workspace, quiet=True)
    assert (more.done, more.skipped) == (8, 4)
    return before, load_results(out / "r")


def test_union_reference_holds_every_runs_non_dominated_points(union):
    _, results = union
    for problem in ("toy", "toy-shift"):
        Z = results.reference_front(problem)
        assert Z.shape[1] == 2 and len(Z) > 0
        points = results.fronts[results.fronts["problem"] == problem][["f1", "f2"]].to_numpy()
        # every run point is weakly dominated by a reference point ...
        covered = np.all(Z[None, :, :] <= points[:, None, :], axis=2).any(axis=1)
        assert covered.all()
        # ... every reference point is a point of some run, and no two dominate each other
        assert all((points == z).all(axis=1).any() for z in Z)
        assert pathbench.dominance.non_dominated(Z).all()
        assert len(np.unique(Z, axis=0)) == len(Z)
        assert set(
            results.reference_fronts.loc[results.reference_fronts["problem"] == problem, "provider"]
        ) == {"union"}


def test_union_indicators_equal_a_recomputation_and_follow_an_extension(union):
    before, after = union
    assert_indicators_recomputed(before)
    assert_indicators_recomputed(after)
    assert (after.runs["hv_ratio"] <= 1.0).all()  # the union dominates every run
    # extending the study refreshed the indicators of the runs recorded first
    first = after.runs[after.runs["run"] == 0].reset_index(drop=True)
    assert not np.array_equal(first["igd_plus"], before.runs["igd_plus"])
    tidy = after.tidy()
    assert {"igd_plus", "hv_ratio"} <= set(tidy["indicator"])
    assert len(tidy) == len(after.runs) * 7


def test_lattice_reference_is_the_lattice_front_and_follows_its_configuration(tmp_path):
    study = write(tmp_path, LATTICE.format(reference='"lattice"'))
    run = run_study(study, out=tmp_path / "r", workers=1, workspace=ROOT, quiet=True)
    assert run.complete
    results = load_results(tmp_path / "r")
    problem = pathbench.load_problem("paper-exp1", lines=4)
    F = pathbench.load_algorithm("lattice").run(problem, seed=0).F
    F = F[np.lexsort((F[:, 1], F[:, 0]))]
    np.testing.assert_array_equal(results.reference_front("exp1"), F)
    stored = results.reference_fronts
    X = np.stack(stored["x"].to_list())
    np.testing.assert_allclose(problem.evaluate(X).F, F, rtol=0, atol=1e-9)
    assert results.study.reference_front == {"provider": "lattice", "levels": 201}
    assert_indicators_recomputed(results)
    hv_lattice = hypervolume(F, [200.0, 2.0])

    # A coarser lattice: nothing runs again, the reference and indicators are recomputed.
    write(tmp_path, LATTICE.format(reference='{ provider = "lattice", levels = 21 }'))
    again = run_study(study, out=tmp_path / "r", workers=1, workspace=ROOT, quiet=True)
    assert again.done == 0 and again.complete
    coarse = load_results(tmp_path / "r")
    assert coarse.study.reference_front["levels"] == 21
    assert hypervolume(coarse.reference_front("exp1"), [200.0, 2.0]) < hv_lattice
    assert_indicators_recomputed(coarse)
    assert not np.array_equal(coarse.runs["hv_ratio"], results.runs["hv_ratio"])

    # No reference front any more: the columns and the stored references go.
    write(tmp_path, LATTICE.format(reference='"union"').replace('reference_front = "union"\n', ""))
    run_study(study, out=tmp_path / "r", workers=1, workspace=ROOT, quiet=True)
    plain = load_results(tmp_path / "r")
    assert "igd_plus" not in plain.runs.columns and plain.reference_front("exp1") is None
    assert plain.reference_fronts.empty
    assert "igd_plus" not in set(plain.tidy()["indicator"])


def test_lattice_on_a_problem_that_is_not_a_path_problem_is_refused_before_any_run(tmp_path):
    ws = tmp_path / "ws"
    shutil.copytree(WORKSPACE, ws)
    shutil.copytree(ROOT / "algorithms" / "lattice", ws / "algorithms" / "lattice")
    study = write(tmp_path, UNION.format(runs=1).replace('"union"', '"lattice"'))
    with pytest.raises(ValidationError) as info:
        run_study(study, out=tmp_path / "r", workers=1, workspace=ws, quiet=True)
    reasons = info.value.reasons
    assert any("reference_front: lattice on problems.toy:" in r for r in reasons), reasons
    assert any("problems.toy-shift" in r for r in reasons)
    conn = sqlite3.connect(tmp_path / "r" / "results.sqlite")
    try:
        assert conn.execute("SELECT count(*) FROM runs").fetchone()[0] == 0
    finally:
        conn.close()


BAD = [
    (
        '"union"',
        '"latice"',
        "reference_front: unknown reference-front provider 'latice' (known: union, suite)",
    ),
    (
        '"union"',
        '{ provider = "unoin" }',
        "reference_front.provider: unknown reference-front provider 'unoin'; did you mean 'union'?",
    ),
    ('"union"', "{ levels = 5 }", "reference_front.provider: is missing"),
    ('"union"', '{ provider = "union", levels = 5 }', "unknown parameter of provider 'union'"),
    ('"union"', "3", "reference_front: must be a provider's name"),
    # The lattice plugin offers the provider: a workspace without it knows no such provider.
    ('"union"', '"lattice"', "unknown reference-front provider 'lattice'"),
]


@pytest.mark.parametrize(("old", "new", "message"), BAD, ids=[b[2][:40] for b in BAD])
def test_bad_reference_front_is_named(tmp_path, workspace, old, new, message):
    registry = discover(workspace, entry_points=False)
    path = write(tmp_path, UNION.format(runs=1).replace(old, new))
    with pytest.raises(ValidationError) as info:
        load_study(path, registry)
    assert any(message in reason for reason in info.value.reasons), info.value.reasons


def test_bad_lattice_levels_is_named(tmp_path):
    text = LATTICE.format(reference='"latice"')
    with pytest.raises(ValidationError, match="did you mean 'lattice'"):
        load_study(write(tmp_path, text), workspace=ROOT)
    for bad, message in [
        ("1", "reference_front.levels: must be an integer of at least 2"),
        ("2.5", "reference_front.levels: must be an integer"),
        ('"x", level = 3', "did you mean 'levels'"),
    ]:
        text = LATTICE.format(reference=f'{{ provider = "lattice", levels = {bad} }}')
        with pytest.raises(ValidationError) as info:
            load_study(write(tmp_path, text), workspace=ROOT)
        assert any(message in r for r in info.value.reasons), info.value.reasons
