"""The anytime views on a common clock, against cases computed by hand.

ERT and the ECDF with a censored run (COCO's rule: not reached, with what it spent),
the hypervolume at a common budget when one algorithm records its only front late, the
grouping of evaluations by cost unit, timeouts counted apart in the summary tables, and
a deterministic algorithm reported as one run.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from test_report import make_results

from pathbench.report import build_report
from pathbench.report.runtime import (
    CENSORED,
    FINISHED,
    UNKNOWN_UNIT,
    RunCurve,
    Targets,
    common_budget,
    ecdf,
    ert,
    first_hits,
    hv_at_budget,
    unit_groups,
)

# Slow: studies reported on their clocks (skipped by `pytest -m "not slow"`).
pytestmark = pytest.mark.slow


def _curve(algorithm, run, status, evals, cpu, hv, spent_evals, spent_cpu, unit="u"):
    return RunCurve(
        algorithm,
        run,
        status,
        unit,
        np.asarray(evals, dtype=float),
        np.asarray(cpu, dtype=float),
        np.asarray(hv, dtype=float),
        float(spent_evals),
        float(spent_cpu),
        False,
    )


#: Three runs of one algorithm on targets 0.5 and 0.9 (a reference of hypervolume 1):
#: run 0 reaches both (at 20 evaluations / 0.2 s and 40 / 0.4 s), run 1 reaches 0.5 only
#: (30 / 0.5 s, its last record), run 2 timed out after 25 evaluations and 1.0 s of CPU
#: having reached neither.
HAND = [
    _curve("A", 0, FINISHED, [10, 20, 40], [0.1, 0.2, 0.4], [0.3, 0.6, 0.95], 40, 0.4),
    _curve("A", 1, FINISHED, [10, 20, 30], [0.1, 0.3, 0.5], [0.2, 0.4, 0.55], 30, 0.5),
    _curve("A", 2, CENSORED, [10, 20], [0.2, 0.6], [0.1, 0.2], 25, 1.0),
]
TARGETS = Targets("p", "reference", 1.0, (0.5, 0.9))


def _hits(curves=HAND):
    return first_hits(SimpleNamespace(label="p"), TARGETS, curves)


def test_ert_charges_a_censored_run_all_it_spent():
    """ERT = what all three runs spent on the target over the runs that reached it:
    target 0.5: (0.2 + 0.5 + 1.0) / 2 s and (20 + 30 + 25) / 2 evaluations; target 0.9:
    (0.4 + 0.5 + 1.0) / 1 s and (40 + 30 + 25) / 1 evaluations."""
    hits = _hits()
    half, most = hits[hits["level"] == 0.5], hits[hits["level"] == 0.9]
    assert ert(half, "cpu") == pytest.approx(0.85, rel=1e-12)
    assert ert(half, "evals") == pytest.approx(37.5, rel=1e-12)
    assert ert(most, "cpu") == pytest.approx(1.9, rel=1e-12)
    assert ert(most, "evals") == pytest.approx(95.0, rel=1e-12)
    assert hits.loc[hits["run"] == 2, ["evals", "cpu"]].isna().all().all()


def test_ert_is_unknown_when_a_censored_run_has_no_record_of_its_spending():
    """The timed-out run's evaluations are not recorded: its share of the ERT in
    evaluations is unknown (NaN), in CPU seconds it is known; with no run reaching the
    target, the ERT is infinite whatever was spent."""
    censored = _curve("A", 2, CENSORED, [10, 20], [0.2, 0.6], [0.1, 0.2], np.nan, 1.0)
    hits = _hits([*HAND[:2], censored])
    half = hits[hits["level"] == 0.5]
    assert np.isnan(ert(half, "evals")) and ert(half, "cpu") == pytest.approx(0.85)
    never = first_hits(SimpleNamespace(label="p"), Targets("p", "reference", 10.0, (0.5,)), HAND)
    assert ert(never, "cpu") == np.inf and ert(never, "evals") == np.inf


def test_ecdf_counts_a_censored_run_as_not_reaching():
    """Six (run, target) pairs, three reached, at 0.2, 0.4 and 0.5 s: the ECDF steps to
    1/6, 2/6 and 3/6 (leaving the censored run out would end it at 3/4)."""
    x, y = ecdf(_hits(), "cpu")
    np.testing.assert_allclose(x, [0.2, 0.4, 0.5])
    np.testing.assert_allclose(y, [1 / 6, 2 / 6, 3 / 6])
    x, y = ecdf(_hits(), "evals")
    np.testing.assert_allclose(x, [20, 30, 40])
    np.testing.assert_allclose(y, [1 / 6, 2 / 6, 3 / 6])


def test_the_common_budget_is_never_before_an_algorithm_holds_a_front():
    """A solver that spends one evaluation and records its front then (S), beside an
    algorithm whose first generation costs 50 (A): the smallest total spent is 1, but A
    holds no front before 50, so the common budget is 50, where S holds its final front
    (0.9) and A's runs their first (0.2, 0.1). The timed-out run is left out."""
    curves = [
        _curve("A", 0, FINISHED, [50, 100, 150], [1, 2, 3], [0.2, 0.5, 0.7], 150, 3),
        _curve("A", 1, FINISHED, [50, 100, 200], [1, 2, 4], [0.1, 0.4, 0.8], 200, 4),
        _curve("S", 0, FINISHED, [1], [0.5], [0.9], 1, 0.5),
        _curve("T", 0, CENSORED, [], [], [], np.nan, 10.0),
    ]
    assert common_budget(curves, "evals") == 50.0
    at = hv_at_budget(curves, "evals", 50.0)
    assert at.values.tolist() == [["A", 0, 0.2], ["A", 1, 0.1], ["S", 0, 0.9]]
    # on the CPU clock the smallest total (0.5 s) is before A's first record (1 s)
    assert common_budget(curves, "cpu") == 1.0
    assert hv_at_budget(curves, "cpu", 1.0)["hv"].tolist() == [0.2, 0.1, 0.9]


def test_the_common_budget_is_the_smallest_total_when_every_run_holds_a_front_by_then():
    """B spends 120 in all, its first record at 100; A's runs are at 100 and 100 by then:
    the budget is 120, where A's runs hold 0.5 and 0.4 and B its final 0.6."""
    curves = [
        _curve("A", 0, FINISHED, [50, 100, 150], [1, 2, 3], [0.2, 0.5, 0.7], 150, 3),
        _curve("A", 1, FINISHED, [50, 100, 200], [1, 2, 4], [0.1, 0.4, 0.8], 200, 4),
        _curve("B", 0, FINISHED, [100, 120], [1.5, 2.5], [0.3, 0.6], 120, 2.5),
    ]
    assert common_budget(curves, "evals") == 120.0
    assert hv_at_budget(curves, "evals", 120.0)["hv"].tolist() == [0.5, 0.4, 0.6]
    no_cpu = [*curves[:2], _curve("B", 0, FINISHED, [100], [np.nan], [0.3], 100, np.nan)]
    assert np.isnan(common_budget(no_cpu, "cpu"))


def test_units_group_the_algorithms_in_order():
    units = {"a": ["path evaluations"], "b": ["motion checks"], "c": ["path evaluations"]}
    assert unit_groups(units | {"d": ["x", "y"], "e": []}) == {
        "path evaluations": ["a", "c"],
        "motion checks": ["b"],
        "x / y": ["d"],
    }


# -- in the report ------------------------------------------------------------------------


def _csv(out, name):
    return pd.read_csv(out / "tables" / f"{name}.csv")


def test_evaluations_are_compared_only_within_a_cost_unit(tmp_path):
    """C counts motion checks, A and B path evaluations: the common evaluations are C's own
    smallest total for C, A's and B's for them; the text says how the view is grouped."""
    results = make_results()
    results.runs["cost_unit"] = np.where(
        results.runs["algorithm"] == "C", "motion checks", "path evaluations"
    )
    build_report(results, tmp_path, figures=False)
    text = (tmp_path / "report.md").read_text()
    assert "path evaluations: A, B; motion checks: C" in text
    summary = _csv(tmp_path, "open-summary").set_index(["indicator", "algorithm"])
    ok = results.runs[(results.runs["problem"] == "open") & (results.runs["status"] == "ok")]
    for a, members in (("A", ["A", "B"]), ("B", ["A", "B"]), ("C", ["C"])):
        row = summary.loc[("hv", a)]
        assert row["common_evals"] == ok.loc[ok["algorithm"].isin(members), "n_evals"].min()
        assert row["cost_unit"] == ("motion checks" if a == "C" else "path evaluations")
    table = _csv(tmp_path, "open-fixed-target")
    assert set(table.loc[table["algorithm"] == "C", "cost_unit"]) == {"motion checks"}


def test_an_old_store_has_one_unknown_unit_and_says_so(tmp_path):
    build_report(make_results(), tmp_path, figures=False)
    text = (tmp_path / "report.md").read_text()
    assert "The store records no cost unit" in text
    assert set(_csv(tmp_path, "open-summary")["cost_unit"]) == {UNKNOWN_UNIT}


def test_timeouts_are_counted_apart_in_every_summary_table(tmp_path):
    """Run 1 of A on open timed out: the tables count it as a timeout, and every mean and
    median is over A's three finished runs (not four with an HV of 0)."""
    results = make_results()
    runs = results.runs
    stopped = (runs["problem"] == "open") & (runs["algorithm"] == "A") & (runs["run"] == 1)
    results.runs.loc[stopped, ["status", "error"]] = ["timeout", "timed out after 10 s"]
    finished = runs[(runs["problem"] == "open") & (runs["algorithm"] == "A") & ~stopped]
    build_report(results, tmp_path, figures=False)
    hv = _csv(tmp_path, "open-hypervolume").set_index("algorithm")
    assert hv.loc["A", "timeouts"] == 1 and hv.loc["B", "timeouts"] == 0
    assert hv.loc["A", "hv_mean"] == pytest.approx(finished["hv"].mean(), rel=1e-12)
    summary = _csv(tmp_path, "open-summary").set_index(["indicator", "algorithm"])
    assert summary.loc[("hv", "A"), "timeouts"] == 1
    assert summary.loc[("hv", "A"), "median"] == pytest.approx(finished["hv"].median())
    ablation = _csv(tmp_path, "open-ablation").set_index("algorithm")
    assert ablation.loc["A", "timeouts"] == 1
    target = _csv(tmp_path, "open-fixed-target")
    row = target[(target["algorithm"] == "A") & (target["level"] == 0.5)].iloc[0]
    assert row["runs"] == 4 and row["timeouts"] == 1  # censored, counted as not reached
    text = (tmp_path / "report.md").read_text()
    assert "1 run(s) were stopped at the study's timeout. They are censored" in text
    assert "**1 run(s) timed out, in 1 cell(s)** — open × A: 1 of 4 timed out." in text
    # the timeout is not a failure: B's error is the one failed run
    assert "**1 run(s) failed, in 1 cell(s)** — open × B: 1 failed." in text
    assert text.count("counted apart and in no mean") >= 3  # the tables' captions


def _markdown(report, name):
    (table,) = [t for t in report.tables if t.name == name]
    return table.markdown()


def _deterministic_c(results, runs=None):
    """Declare C deterministic, its runs on each problem one front (run 0's)."""
    results.runs["deterministic"] = results.runs["algorithm"] == "C"
    if runs is not None:
        keep = (results.runs["algorithm"] != "C") | (results.runs["run"] < runs)
        results.runs = results.runs[keep].copy()
    for p in ("open", "trap"):
        c = (results.runs["algorithm"] == "C") & (results.runs["problem"] == p)
        first = results.runs.loc[c & (results.runs["run"] == 0), "hv"].iloc[0]
        results.runs.loc[c, "hv"] = first
    return results


def test_a_deterministic_algorithm_is_one_run_not_a_sample(tmp_path):
    """C stored four times per problem (a store from before it was run once): the report
    keeps run 0, says "1 run (deterministic)", asks for no more runs, and tests it
    against nothing; its median is run 0's value."""
    results = _deterministic_c(make_results())
    report = build_report(results, tmp_path, figures=False)
    text = report.path.read_text()
    assert "C is deterministic: of the 8 runs stored on 2 problem(s), one per problem" in text
    assert "Incomplete store" not in text and "1 run (deterministic) of C" in text
    hv = _csv(tmp_path, "open-hypervolume").set_index("algorithm")
    assert hv.loc["C", "runs"] == 1 and hv.loc["A", "runs"] == 4
    summary = _csv(tmp_path, "open-summary").set_index(["indicator", "algorithm"])
    run0 = results.runs[(results.runs["algorithm"] == "C") & (results.runs["problem"] == "open")]
    assert summary.loc[("hv", "C"), "median"] == pytest.approx(run0["hv"].iloc[0])
    assert pd.isna(summary.loc[("hv", "C"), "p_holm"]) and pd.isna(summary.loc[("hv", "C"), "mark"])
    md = _markdown(report, "open-summary")
    assert "| 1 run (deterministic) |" in md and "not tested (1 run)" in md


def test_a_store_with_one_run_of_a_deterministic_algorithm_is_complete(tmp_path):
    results = _deterministic_c(make_results(), runs=1)
    report = build_report(results, tmp_path, figures=False)
    text = report.path.read_text()
    assert "Incomplete store" not in text and "C is deterministic: of the" not in text
    assert "1 run (deterministic)" in _markdown(report, "trap-hypervolume")


def test_runs_of_a_deterministic_algorithm_that_differ_are_all_kept(tmp_path):
    results = make_results()
    results.runs["deterministic"] = results.runs["algorithm"] == "C"
    text = build_report(results, tmp_path, figures=False).path.read_text()
    assert "C is declared deterministic, but its runs differ on open" in text
    assert _csv(tmp_path, "open-hypervolume").set_index("algorithm").loc["C", "runs"] == 4


def test_the_machine_is_printed_and_a_seconds_budget_names_the_reproducible_view(tmp_path):
    results = make_results()
    text = build_report(results, tmp_path / "old", figures=False).path.read_text()
    assert "- Machine: not recorded in the store" in text and "reproducible" not in text
    results.machines = [
        {
            "cpu": "Test CPU 3000",
            "cores": 2,
            "memory_bytes": 8 * 2**30,
            "load_start": [0.5, 0.25, 0.1],
            "load_end": [2.0, 1.5, 1.0],
            "versions": {"pathbench": "9.9"},
            "packages": {"numpy": "2.0"},
        }
    ]
    results.runs["budget_kind"] = "seconds"
    text = build_report(results, tmp_path / "new", figures=False).path.read_text()
    assert (
        "- Machine: CPU Test CPU 3000; cores 2; memory 8.0 GiB; load average (1, 5, 15 min) "
        "at the start 0.5, 0.25, 0.1; at the end 2, 1.5, 1; versions: pathbench 9.9" in text
    )
    assert "numpy" not in text and "The evaluations view is the reproducible one" in text


# -- a store with the CPU clock, cost units, a timeout and a deterministic algorithm --------

#: (algorithm, run, unit, final point, history as (evals, cpu, hv)); every final front is one
#: point weakly dominated by S's (100, 0.5), so the union's hypervolume is S's: 150.
STORE = [
    ("A", 0, "path evaluations", (100, 0.9), [(50, 0.1, 60), (100, 0.2, 80), (150, 0.3, 110)]),
    ("A", 1, "path evaluations", (110, 1.0), [(50, 0.1, 50), (100, 0.25, 70), (150, 0.4, 90)]),
    ("P", 0, "motion checks", (100, 1.0), [(10, 0.2, 80), (20, 0.5, 100)]),
    ("P", 1, "motion checks", (140, 1.0), [(10, 0.3, 40), (20, 0.45, 60)]),
    ("P", 2, "motion checks", (160, 1.0), [(10, 0.2, 30), (20, 0.35, 40)]),
    ("S", 0, "path evaluations", (100, 0.5), [(5, 0.05, 150)]),
]


def _clock_store():
    from report_stores import stored_results
    from test_report import REF

    from pathbench.study.spec import AlgorithmEntry, ProblemEntry, StudySpec

    runs, fronts, history = [], [], []
    for a, r, unit, point, steps in STORE:
        last = steps[-1]
        runs.append(
            {
                "problem": "p",
                "algorithm": a,
                "run": r,
                "seed": r,
                "status": "ok",
                "error": None,
                "n_evals": last[0],
                "n_generations": len(steps),
                "wall_time": last[1] * 1.5,
                "cpu_time": last[1],
                "cost_unit": unit,
                "deterministic": a == "S",
                "front_size": 1,
            }
        )
        fronts.append(
            {"problem": "p", "algorithm": a, "run": r, "point": 0, "f1": point[0]}
            | {"f2": point[1], "x": np.zeros(2)}
        )
        history += [
            {"problem": "p", "algorithm": a, "run": r, "generation": g, "n_evals": e}
            | {"cpu_time": c, "hv": h, "front_size": 1}
            for g, (e, c, h) in enumerate(steps)
        ]
    runs.append(  # stopped at the timeout after 0.6 s of CPU, its evaluations unknown
        runs[0]
        | {"run": 2, "seed": 2, "status": "timeout", "error": "timed out after 1 s"}
        | {"n_evals": None, "n_generations": None, "wall_time": 1.0, "cpu_time": 0.6}
        | {"front_size": 0}
    )
    study = StudySpec(
        name="clock",
        description="",
        runs=3,
        seed=1,
        indicators={"hv": {"ref": REF}},
        reference_front=None,
        problems=[ProblemEntry("p", "toy-map", {})],
        algorithms=[AlgorithmEntry(a, a.lower(), {}, None) for a in "APS"],
    )
    results = stored_results(study, runs, fronts, history)
    results.declarations = {a: {"deterministic": a == "S"} for a in "APS"}
    return results


@pytest.fixture(scope="module")
def clock_report(tmp_path_factory):
    results = _clock_store()
    out = tmp_path_factory.mktemp("clock")
    return results, out, build_report(results, out, figures=("ecdf",))


def test_the_store_gives_every_run_its_cpu_clock_and_unit(clock_report):
    from pathbench.report.data import ScenarioData
    from pathbench.report.runtime import run_curves

    results, _, _ = clock_report
    curves = {(c.algorithm, c.run): c for c in run_curves(ScenarioData(results, "p"))}
    assert len(curves) == 7 and curves[("A", 2)].status == CENSORED
    assert curves[("A", 2)].spent_cpu == 0.6 and np.isnan(curves[("A", 2)].spent_evals)
    np.testing.assert_array_equal(curves[("P", 1)].cpu, [0.3, 0.45])
    assert not any(c.cpu_approximate for c in curves.values())
    assert curves[("P", 0)].unit == "motion checks" and curves[("S", 0)].unit == "path evaluations"


def test_the_fixed_target_table_equals_the_hand_computed_case(clock_report):
    """Targets 0.5 and 0.7 of the union's 150: 75 and 105. A: run 0 reaches 75 at 0.2 s and
    105 at 0.3 s, run 1 reaches 75 at 0.4 s (its end) and never 105, run 2 timed out after
    0.6 s: ERT (0.2 + 0.4 + 0.6) / 2 = 0.6 s and (0.3 + 0.4 + 0.6) / 1 = 1.3 s, in
    evaluations unknown (run 2's are not recorded). P: only run 0 reaches 75, at 0.2 s and
    10 checks: (0.2 + 0.45 + 0.35) / 1 = 1.0 s, (10 + 20 + 20) / 1 = 50 checks. S: 0.05 s."""
    _, out, _ = clock_report
    table = _csv(out, "p-fixed-target").set_index(["level", "algorithm"])
    expected = {
        (0.5, "A"): (2, 3, 1, 0.6, np.nan),
        (0.7, "A"): (1, 3, 1, 1.3, np.nan),
        (0.5, "P"): (1, 3, 0, 1.0, 50.0),
        (0.5, "S"): (1, 1, 0, 0.05, 5.0),
    }
    for key, (reached, runs, timeouts, cpu, evals) in expected.items():
        row = table.loc[key]
        assert (row["reached"], row["runs"], row["timeouts"]) == (reached, runs, timeouts), key
        assert row["ert_cpu"] == pytest.approx(cpu, rel=1e-12), key
        np.testing.assert_allclose(row["ert_evals"], evals, rtol=1e-12)


def test_hv_at_the_common_budget_equals_the_hand_computed_case(clock_report):
    """CPU: the smallest total is S's 0.05 s, the latest first record P1's 0.3 s, so at
    0.3 s: A's runs hold 110 and 70 (median 90), P's 80, 40 and 30 (40), S its 150. Path
    evaluations: at 50 (A's first generation; S spent 5): A 60 and 50 (55), S 150. Motion
    checks: at 20: P 100, 60, 40 (60). Nothing is blank."""
    _, out, report = clock_report
    summary = _csv(out, "p-summary").set_index(["indicator", "algorithm"])
    for a, cpu, evals, budget in (("A", 90, 55, 50), ("P", 40, 60, 20), ("S", 150, 150, 50)):
        row = summary.loc[("hv", a)]
        assert row["common_cpu"] == pytest.approx(0.3) and row["at_common_cpu"] == cpu, a
        assert row["common_evals"] == budget and row["at_common_evals"] == evals, a
    md = _markdown(report, "p-summary")
    assert "| A | 2 / 3 | 1 |" in md and "| S | 1 run (deterministic) | 0 |" in md
    hv_rows = [line for line in md.splitlines() if line.startswith("| hypervolume |")]
    assert len(hv_rows) == 3 and not any(line.rstrip().endswith("— |") for line in hv_rows)


def test_the_cpu_ecdf_draws_every_algorithm_and_the_evaluations_one_per_unit(clock_report):
    _, out, report = clock_report
    svg = report.figures["p-ecdf"]["svg"].read_text()
    assert "A (3 runs, 1 timed out)" in svg and "P (3 runs)" in svg and "S (1 run)" in svg
    assert "only the algorithms counting motion checks" in svg
    assert "only the algorithms counting path evaluations" in svg
    text = (out / "report.md").read_text()
    assert "path evaluations: A, S; motion checks: P" in text
    assert "Incomplete store" not in text


def test_the_cpu_time_of_the_finished_runs_is_summarised(clock_report):
    """A's finished runs spent 0.3 and 0.4 s (its timed-out run's 0.6 s is in no mean)."""
    _, out, _ = clock_report
    hv = _csv(out, "p-hypervolume").set_index("algorithm")
    assert hv.loc["A", "cpu_mean"] == pytest.approx(0.35) and hv.loc["S", "cpu_mean"] == 0.05
    summary = _csv(out, "p-summary").set_index(["indicator", "algorithm"])
    assert summary.loc[("cpu_time", "A"), "median"] == pytest.approx(0.35)
    assert summary.loc[("cpu_time", "P"), "count"] == 3


def test_a_generation_without_cpu_time_is_placed_by_its_evaluations(clock_report):
    """Without per-generation CPU time, A1's generations at 50, 100 and 150 of its 150
    evaluations and 0.4 s are at 0.4/3, 0.8/3 and 0.4 s (marked approximate); a run that
    counts no evaluation has its one front at its end."""
    import copy

    from pathbench.report.data import ScenarioData
    from pathbench.report.runtime import run_curves

    results = copy.copy(clock_report[0])
    history, runs = results.history.copy(), results.runs.copy()
    history["cpu_time"] = np.nan
    history.loc[history["algorithm"] == "S", "n_evals"] = 0
    runs.loc[runs["algorithm"] == "S", "n_evals"] = 0
    results.history, results.runs = history, runs
    curves = {(c.algorithm, c.run): c for c in run_curves(ScenarioData(results, "p"))}
    np.testing.assert_allclose(curves[("A", 1)].cpu, [0.4 / 3, 0.8 / 3, 0.4])
    assert curves[("A", 1)].cpu_approximate
    np.testing.assert_array_equal(curves[("S", 0)].cpu, [0.05])
    assert np.isnan(curves[("A", 2)].cpu).all() or len(curves[("A", 2)].cpu) == 0


def test_eleven_algorithms_have_eleven_colours():
    """A suite study's eleven algorithms share one ECDF panel: no two get one colour."""
    from pathbench.report.palette import algorithm_colors

    colors = algorithm_colors([f"a{i}" for i in range(20)])
    assert len(set(colors.values())) == 20
    assert list(colors.values())[:10] == list(
        algorithm_colors([f"b{i}" for i in range(10)]).values()
    )


def test_an_algorithm_whose_runs_all_timed_out_is_said_so_at_the_common_budget(tmp_path):
    results = make_results()
    runs = results.runs
    stopped = (runs["problem"] == "open") & (runs["algorithm"] == "A")
    results.runs.loc[stopped, ["status", "error"]] = ["timeout", "timed out after 10 s"]
    report = build_report(results, tmp_path, figures=False)
    rows = {
        line.split("|")[1].strip(): line
        for line in _markdown(report, "open-summary").splitlines()
        if "| A |" in line
    }
    assert rows["hypervolume"].rstrip().endswith("| timed out | timed out |")
    assert rows["spacing SP"].rstrip().endswith("| — | — |")
    assert "A has no successful run on this scenario: all 4 of its runs failed or timed out" in (
        report.path.read_text()
    )


def test_convergence_is_drawn_on_the_cpu_clock_when_the_store_has_it(clock_report):
    """A's finished runs on the CPU clock: run 0 at 60, 80, 110 at 0.1, 0.2, 0.3 s, run 1 at
    50, 70, 90 at 0.1, 0.25, 0.4 s; the median steps 55, 65, 75, 90, 100. The toy store
    has no CPU time: its curves stay on evaluations."""
    from pathbench.report.data import ScenarioData
    from pathbench.report.figures import convergence_clock, convergence_figure
    from pathbench.report.palette import algorithm_colors
    from pathbench.report.runtime import run_curves

    results = clock_report[0]
    data = ScenarioData(results, "p")
    figure = convergence_figure(data, algorithm_colors(data.algorithms))
    ax = figure.axes[0]
    (line,) = [x for x in ax.get_lines() if x.get_label() == "A (2 runs)"]
    np.testing.assert_allclose(line.get_xdata(), [0.1, 0.2, 0.25, 0.3, 0.4])
    np.testing.assert_allclose(line.get_ydata(), [55, 65, 75, 90, 100])
    assert ax.get_xlabel() == "CPU time (s)"
    toy = ScenarioData(make_results(), "open")
    assert convergence_clock(run_curves(toy)) == "evals"


def test_an_old_store_reads_determinism_from_the_plugin(tmp_path):
    """A store written before algorithms' declarations were recorded: C's entry names
    danger-sweep, whose plugin declares itself deterministic, so its repeated runs (one
    front) are reported as one."""
    import dataclasses

    results = make_results()
    assert results.declarations == {} and results.runs["deterministic"].isna().all()
    results.study = dataclasses.replace(
        results.study,
        algorithms=[
            dataclasses.replace(e, name="danger-sweep") if e.label == "C" else e
            for e in results.study.algorithms
        ],
    )
    for p in ("open", "trap"):
        c = (results.runs["algorithm"] == "C") & (results.runs["problem"] == p)
        results.runs.loc[c, "hv"] = results.runs.loc[c, "hv"].iloc[0]
    text = build_report(results, tmp_path, figures=False).path.read_text()
    assert "C is deterministic: of the 8 runs stored on 2 problem(s), one per problem" in text


def test_a_sensitivity_cell_counts_its_timeouts_apart(tmp_path):
    """Run 0 of nsga2 on exp[lines=4] timed out: its cell's mean is over the other runs,
    and the cell says one timed out."""
    from test_report import make_grid_results

    results = make_grid_results()
    runs = results.runs
    stopped = (
        (runs["problem"] == "exp[lines=4]") & (runs["algorithm"] == "nsga2") & (runs["run"] == 0)
    )
    results.runs.loc[stopped, ["status", "error"]] = ["timeout", "timed out after 10 s"]
    cell = runs[(runs["problem"] == "exp[lines=4]") & (runs["algorithm"] == "nsga2")]
    report = build_report(results, tmp_path, baseline="nsga2", figures=False)
    means = _csv(tmp_path, "exp-sensitivity-hv_ratio").set_index(["problem", "algorithm"])
    row = means.loc[("exp[lines=4]", "nsga2")]
    assert row["timeouts"] == 1 and row["n"] == len(cell) - 1
    assert row["mean"] == pytest.approx(cell.loc[~stopped[cell.index], "hv_ratio"].mean())
    assert " (1 timed out) |" in _markdown(report, "exp-sensitivity-hv_ratio")
