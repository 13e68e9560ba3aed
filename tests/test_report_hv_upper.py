"""The report's certified bounds: each run's HV ratio to its problem's hv_upper, recomputed
here from the stored fronts and the suite's own bound, "no bound" where a problem has none,
and a run or a reference front above its bound listed at the top, with exit status 1.

The study is real and small: pathbench-v4's four danger members in the waypoint encoding
(each with a certified hv_upper) and danger-1's scenario as a plain problem judged against
the union of its runs (no bound), MPSO with 200 evaluations, 2 runs each.
"""

from __future__ import annotations

import argparse
import functools
import json
import shutil
import sqlite3
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from helpers import one_clear_line, write

from pathbench.indicators import hypervolume
from pathbench.registry import get_registry
from pathbench.report import build_report
from pathbench.report.data import BOUND_RATIO, BOUND_TOLERANCE
from pathbench.study import load_results, run_study
from pathbench.study.spec import load_study
from pathbench.study.spec.problems import member_bound_problem

# Slow: a real suite study run and reported (skipped by `pytest -m "not slow"`).
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = (
    ROOT / "problems" / "path_planning" / "suites" / "pathbench-v1" / "instances" / "danger-1.toml"
)
STUDY = f"""
name = "v4-bounds"
runs = 2
seed = 3
budget = {{ evaluations = 200 }}
reference_front = "union"
[problems]
suite = "pathbench-v4"
classes = ["danger"]
encodings = ["waypoints"]
[problems.plain]
file = "{SCENARIO.as_posix()}"
hv_ref = [200.0, 2.0]
encoding = "waypoints"
[algorithms.mpso]
swarm_size = 10
"""
MEMBERS = ("danger-1.waypoints", "danger-2.waypoints")


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """The study file and its store, run once."""
    folder = tmp_path_factory.mktemp("v4-bounds")
    path = write(folder, STUDY)
    done = run_study(path, out=folder / "results", workers=1, workspace=ROOT, quiet=True)
    assert done.complete
    return path, folder / "results"


@pytest.fixture(scope="module")
def suite_bounds():
    """label -> (the suite's own hv_upper, its hv_ref, its gap), read from the suite."""
    members = get_registry(ROOT).suite("pathbench-v4").members(["danger"], ["waypoints"])
    return {m["label"]: (m["hv_upper"], m["hv_ref"], m["gap"]) for m in members}


def _copy(store: Path, tmp_path: Path) -> Path:
    out = tmp_path / "copy"
    shutil.copytree(store, out, ignore=shutil.ignore_patterns("report"))
    return out


def _edit_spec(store: Path, edit) -> None:
    """Apply ``edit`` to the study stored in ``store``'s meta table."""
    with sqlite3.connect(store / "results.sqlite") as conn:
        spec = json.loads(conn.execute("SELECT value FROM meta WHERE key = 'spec'").fetchone()[0])
        edit(spec)
        conn.execute("UPDATE meta SET value = ? WHERE key = 'spec'", (json.dumps(spec),))


def _run_hvs(results, label: str) -> dict[tuple[str, int], float]:
    ok = results.runs[(results.runs["problem"] == label) & (results.runs["status"] == "ok")]
    ref = results.study.hv_ref_of(label)
    return {
        (a, int(r)): hypervolume(results.front(label, a, int(r))[1], ref)
        for a, r in zip(ok["algorithm"], ok["run"], strict=True)
    }


def _report_command(store: Path, monkeypatch):
    """``pathbench report STORE`` (its figures left out: they do not bear on the exit)."""
    from pathbench.report import build
    from pathbench.report.cli import add_report_arguments, report_command

    monkeypatch.setattr(build, "build_report", functools.partial(build_report, figures=False))
    parser = argparse.ArgumentParser()
    add_report_arguments(parser)
    return report_command(parser.parse_args([str(store)]))


def test_the_member_carries_its_bound_and_the_store_records_it(study, suite_bounds):
    path, store = study
    spec = load_study(path, get_registry(ROOT))
    for label, (bound, _, _) in suite_bounds.items():
        assert spec.reference_of(label)["hv_upper"] == bound
    assert "hv_upper" not in (spec.reference_of("plain") or {})
    with sqlite3.connect(store / "results.sqlite") as conn:
        configs = dict(conn.execute("SELECT problem, config FROM reference_problems").fetchall())
    for label, (bound, _, _) in suite_bounds.items():
        assert json.loads(configs[label])["hv_upper"] == bound
    assert "hv_upper" not in json.loads(configs["plain"])


def test_the_bound_is_outside_the_configuration_hash(study):
    path, _ = study
    spec = load_study(path, get_registry(ROOT))
    without = json.loads(json.dumps(spec.normalised()))
    for problem in without["problems"].values():
        (problem.get("reference") or {}).pop("hv_upper", None)
    from pathbench.study.spec import StudySpec

    assert StudySpec.from_normalised(without).config_hash() == spec.config_hash()


def test_the_report_shows_each_problems_hv_ratio_to_hv_upper(study, suite_bounds, tmp_path):
    _, store = study
    results = load_results(store)
    out = tmp_path / "report"
    report = build_report(results, out, figures=False)
    assert report.errors == []
    ratios = pd.read_csv(out / "tables" / "hv-ratios.csv")
    for label, (bound, hv_ref, gap) in suite_bounds.items():
        hvs = _run_hvs(results, label)
        expected = np.array([hv / bound for hv in hvs.values()])
        row = ratios[(ratios["problem"] == label) & (ratios["algorithm"] == "mpso")].iloc[0]
        assert row["hv_upper"] == bound
        assert row["hv_upper_ratio_median"] == pytest.approx(np.median(expected), rel=1e-12)
        assert row["hv_upper_ratio_max"] == pytest.approx(expected.max(), rel=1e-12)
        reference = get_registry(ROOT).suite("pathbench-v4")
        instance = next(i for i in reference.instances if f"{i.name}.waypoints" == label)
        ref_hv = hypervolume(instance.reference("waypoints")["F"], hv_ref)
        assert row["reference_hv"] == pytest.approx(ref_hv, rel=1e-12)
        assert row["reference_gap"] == pytest.approx(gap, abs=1e-12)
        summary = pd.read_csv(out / "tables" / f"{label}-summary.csv")
        bound_rows = summary[summary["indicator"] == BOUND_RATIO]
        assert bound_rows["median"].iloc[0] == pytest.approx(np.median(expected), rel=1e-12)
        assert bound_rows["count"].iloc[0] == len(expected) == 2
    text = report.path.read_text(encoding="utf-8")
    assert "| HV ratio to hv_upper | mpso |" in text
    assert "Certified bounds: 4 of 5 problems state hv_upper" in text
    assert "## Errors" not in text


def test_a_problem_without_a_bound_says_no_bound(study, tmp_path):
    _, store = study
    out = tmp_path / "report"
    report = build_report(load_results(store), out, figures=False)
    lines = report.path.read_text(encoding="utf-8").splitlines()
    at = next(i for i, x in enumerate(lines) if x.startswith("### HV ratio to the reference"))
    plain = next(line for line in lines[at:] if line.startswith("| plain |"))
    cells = [c.strip() for c in plain.strip("|").split("|")]
    assert cells[2] == cells[3] == cells[7] == cells[8] == "no bound"
    assert cells[6] not in ("", "no bound")  # the ratio to its (union) reference is there
    notes = {}
    for label in ("plain", *MEMBERS):
        at = lines.index(f"#### {label}: indicators per algorithm, tested against mpso")
        notes[label] = next(x for x in lines[at:] if x.startswith("_Over the successful runs. +"))
    assert "HV ratio to hv_upper: no bound" in notes["plain"]
    assert all("no bound" not in notes[m] and "over hv_upper = " in notes[m] for m in MEMBERS)
    ratios = pd.read_csv(out / "tables" / "hv-ratios.csv")
    assert ratios.loc[ratios["problem"] == "plain", "hv_upper"].isna().all()


def test_a_run_above_its_bound_is_listed_and_the_command_exits_1(
    study, tmp_path, monkeypatch, capsys
):
    _, store = study
    copy = _copy(store, tmp_path)
    label = MEMBERS[0]
    hvs = _run_hvs(load_results(store), label)
    low, high = min(hvs.values()), max(hvs.values())
    assert high > low > 0, "the two runs must differ for the bound to split them"
    bound = (low + high) / 2

    def shrink(spec):
        spec["problems"][label]["reference"]["hv_upper"] = bound

    _edit_spec(copy, shrink)
    assert _report_command(copy, monkeypatch) == 1
    err = capsys.readouterr().err
    one_clear_line(err, "1 run(s) and 1 reference front(s)", "hv_upper", "report.md", only=True)
    listed = pd.read_csv(copy / "report" / "tables" / "hv-above-bound.csv")
    above = [(a, r) for (a, r), hv in hvs.items() if hv > bound]
    assert sorted(zip(listed["algorithm"], listed["run"], strict=True)) == sorted(
        [("(reference front)", -1), *above]
    )
    assert (listed["problem"] == label).all() and (listed["hv_upper"] == bound).all()
    run = listed[listed["run"] >= 0].iloc[0]
    assert run["hv"] == pytest.approx(hvs[("mpso", int(run["run"]))], rel=1e-12)
    text = (copy / "report" / "report.md").read_text(encoding="utf-8")
    assert text.index("## Errors: hypervolume above the certified bound") < text.index("## Study")
    assert "## Across scenarios" in text and (copy / "report" / "report.html").is_file()


def test_the_reference_front_is_checked_with_the_stated_tolerance(study, tmp_path):
    _, store = study
    results = load_results(store)
    label = MEMBERS[1]
    ref_hv = hypervolume(results.reference_front(label), results.study.hv_ref_of(label))
    found = {}
    for name, bound in {
        "inside": ref_hv / (1 + BOUND_TOLERANCE / 10),
        "beyond": ref_hv / (1 + 10 * BOUND_TOLERANCE),
    }.items():
        copy = _copy(store, tmp_path / name)

        def set_bound(spec, bound=bound):
            spec["problems"][label]["reference"]["hv_upper"] = bound

        _edit_spec(copy, set_bound)
        found[name] = build_report(load_results(copy), copy / "report", figures=False).errors
    assert found["inside"] == []
    assert len(found["beyond"]) == 1 and "1 reference front(s)" in found["beyond"][0]


def test_a_store_without_bounds_reads_as_no_bound_and_resumes(study, tmp_path):
    path, store = study
    copy = _copy(store, tmp_path)

    def forget(spec):
        for problem in spec["problems"].values():
            (problem.get("reference") or {}).pop("hv_upper", None)

    _edit_spec(copy, forget)
    with sqlite3.connect(copy / "results.sqlite") as conn:
        rows = conn.execute("SELECT problem, config FROM reference_problems").fetchall()
        for problem, config in rows:
            old = {k: v for k, v in json.loads(config).items() if k != "hv_upper"}
            conn.execute(
                "UPDATE reference_problems SET config = ? WHERE problem = ?",
                (json.dumps(old, sort_keys=True), problem),
            )
    old = build_report(load_results(copy), tmp_path / "old", figures=False)
    text = old.path.read_text(encoding="utf-8")
    assert old.errors == [] and "Certified bounds" not in text
    ratios = pd.read_csv(tmp_path / "old" / "tables" / "hv-ratios.csv")
    assert ratios["hv_upper"].isna().all()
    assert "| HV ratio to hv_upper |" not in text
    done = run_study(path, out=copy, workers=1, workspace=ROOT, quiet=True)  # same hash
    assert done.complete and len(load_results(copy).runs) == len(load_results(store).runs)
    with sqlite3.connect(copy / "results.sqlite") as conn:
        config = conn.execute(
            "SELECT config FROM reference_problems WHERE problem = ?", (MEMBERS[0],)
        ).fetchone()[0]
    assert "hv_upper" in json.loads(config)
    resumed = build_report(load_results(copy), tmp_path / "resumed", figures=False)
    assert "Certified bounds: 4 of 5 problems" in resumed.path.read_text(encoding="utf-8")


@pytest.mark.parametrize(
    ("value", "reason"),
    [
        ("180", "must be a number"),
        (True, "must be a number"),
        (float("nan"), "finite number above 0"),
        (0.0, "finite number above 0"),
        (-1, "finite number above 0"),
    ],
)
def test_a_bound_that_cannot_be_one_is_refused(value, reason):
    assert reason in member_bound_problem({"hv_upper": value})


def test_a_suite_whose_member_states_a_bad_bound_is_refused_with_one_reason():
    from pathbench.errors import Reasons
    from pathbench.study.spec.problems import suite_entries

    member = get_registry(ROOT).suite("pathbench-v4").members(["danger"], ["waypoints"])[0]

    class Suite:
        def members(self, classes=None, encodings=None, *, where=""):
            return [{**member, "hv_upper": -2.0}]

    class Registry:
        def suite(self, name):
            return Suite()

    reasons = Reasons("study.toml")
    entries, _ = suite_entries({"suite": "bounded"}, Registry(), reasons)
    assert entries == [] and len(reasons) == 1
    one_clear_line(
        reasons[0], "study.toml: problems.suite", member["label"], "hv_upper", "-2.0", only=True
    )


def test_a_member_without_a_bound_or_with_a_number_passes():
    assert member_bound_problem({}) == "" and member_bound_problem({"hv_upper": 183.4}) == ""
