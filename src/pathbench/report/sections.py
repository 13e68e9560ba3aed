"""The report's sections on runtimes, attainment and ranks across problems.

Per scenario: the fixed-target table and ECDF (:mod:`pathbench.report.runtime`)
and the attainment figures (:mod:`pathbench.report.attainment`). Across
scenarios: the critical-difference diagram, and the ECDFs pooled over all
problems and over each problem class. A problem's class is its ``problem_class``
attribute when its entry has one, else the group of a parameter grid it was
expanded from (a group of one problem is no class).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import indicators, stats
from . import runtime
from . import suite_figures as sfig
from .data import BOUND_RATIO, ScenarioData, problem_variants
from .formats import DASH, Table, fmt
from .tables import DIRECTIONS, REFERENCE_INDICATORS, _slug, present_indicators

__all__ = ["fixed_target_table", "problem_classes"]


def fixed_target_table(data: ScenarioData, targets: runtime.Targets, hits: pd.DataFrame) -> Table:
    """Per target and algorithm: the runs that reached it and those censored by a timeout,
    the expected running time in CPU seconds and in evaluations (with their unit), and the
    median evaluations of the runs that reached it."""
    rows = []
    for level, target in zip(targets.levels, targets.values, strict=True):
        for a in data.algorithms:
            own = hits[(hits["algorithm"] == a) & (hits["level"] == level)]
            reached = own["evals"].notna()
            units = sorted(set(own["unit"]))
            rows.append(
                {
                    "problem": data.label,
                    "level": level,
                    "target_hv": float(target),
                    "reference": targets.source,
                    "algorithm": a,
                    "runs": len(own),
                    "reached": int(reached.sum()),
                    "timeouts": int((own["status"] == runtime.CENSORED).sum()),
                    "ert_cpu": runtime.ert(own, "cpu"),
                    "ert_evals": runtime.ert(own, "evals"),
                    "cost_unit": " / ".join(units),
                    "median_evals_reached": float(own.loc[reached, "evals"].median())
                    if reached.any()
                    else np.nan,
                    "cpu_approximate": bool(own["cpu_approximate"].any()),
                    "cpu_recorded": runtime.clock_known(own, "cpu") if len(own) else True,
                }
            )
    frame = pd.DataFrame(rows)
    once = data.deterministic
    display = pd.DataFrame(
        {
            "target (HV ratio)": [f"{v:g}" for v in frame["level"]],
            "algorithm": frame["algorithm"],
            "reached / runs": [
                f"{r.reached} / "
                + ("1 run (deterministic)" if r.algorithm in once and r.runs == 1 else str(r.runs))
                for r in frame.itertuples()
            ],
            "timeouts": [str(n) for n in frame["timeouts"]],
            "ERT (CPU s)": [
                fmt(v, 3) + (" ≈" if approx and np.isfinite(v) else "")
                for v, approx in zip(frame["ert_cpu"], frame["cpu_approximate"], strict=True)
            ],
            "ERT (evaluations)": [fmt(v, 5) for v in frame["ert_evals"]],
            "cost unit": [u or DASH for u in frame["cost_unit"]],
            "median evaluations (reached)": [fmt(v, 5) for v in frame["median_evals_reached"]],
        }
    )
    note = (
        "A run reaches a target at the first generation whose feasible front has at "
        f"least that share of the reference's hypervolume ({fmt(targets.reference_hv)}). "
        "ERT: what every run spent on the target (up to its first hit; all it spent when it "
        "did not reach it) over the number of runs that reached it (∞: none did). Runs "
        "stopped at the study's timeout are censored, after COCO: they count as not reaching "
        "the targets they had not reached by their last stored generation, with all they "
        "spent charged to the ERT (— where what a censored run spent on that clock is not "
        "recorded). CPU seconds compare every algorithm; evaluations compare only algorithms "
        "of the same cost unit."
    )
    if frame["cpu_approximate"].any():
        note += (
            " ≈: the store records no CPU time per generation, so a generation's CPU time "
            "is approximated as linear in evaluations (the run's CPU time × the share of its "
            "evaluations spent)."
        )
    if not frame["cpu_recorded"].all():
        missing = sorted(set(frame.loc[~frame["cpu_recorded"], "algorithm"]))
        note += (
            f" No CPU time is recorded for {', '.join(missing)} (a store written before it "
            "was), so their ERT in CPU seconds is —."
        )
    return Table(
        name=f"{_slug(data.label)}-fixed-target",
        title=f"{data.label}: runtimes to reach each target ({targets.text})",
        data=frame,
        display=display,
        note=note,
    )


def _cpu_note(hits: pd.DataFrame) -> str:
    if hits.empty or not hits["cpu_approximate"].any():
        return ""
    return "approximated as linear in evaluations\n(no per-generation CPU time stored)"


def _by_algorithm(hits: pd.DataFrame, algorithms: list[str]) -> dict[str, pd.DataFrame]:
    return {a: hits[hits["algorithm"] == a] for a in algorithms}


def _units(hits: pd.DataFrame, algorithms: list[str]) -> dict[str, list[str]]:
    """The algorithms of ``hits`` grouped by the cost unit of their evaluations."""
    return runtime.unit_groups(
        {a: list(pd.unique(hits.loc[hits["algorithm"] == a, "unit"])) for a in algorithms}
    )


def units_text(units: dict[str, list[str]]) -> str:
    """A sentence saying how the evaluations view groups the algorithms."""
    if list(units) == [runtime.UNKNOWN_UNIT]:
        return (
            "The store records no cost unit (it was written before units were recorded), "
            "so every algorithm's evaluations are drawn on one axis: they compare only as "
            "far as the algorithms count the same thing."
        )
    parts = "; ".join(f"{unit}: {', '.join(members)}" for unit, members in units.items())
    return (
        "Evaluations are compared only among algorithms whose evaluations count the same "
        f"thing, one panel per cost unit ({parts}); CPU seconds compare them all."
    )


def write_fixed_target(w, report, data: ScenarioData, colors, curves) -> pd.DataFrame | None:
    w("### Runtimes to targets", "")
    targets = runtime.targets_of(data)
    if targets is None:
        reason = (
            "the study gives no hypervolume reference point"
            if not data.ref
            else "no run found a feasible point inside the reference box"
        )
        w(f"_No fixed-target view: {reason}._", "")
        return None
    hits = runtime.first_hits(data, targets, curves)
    w.table(report, fixed_target_table(data, targets, hits))
    slug = _slug(data.label)
    units = _units(hits, data.algorithms)
    w(f"_{units_text(units)}_", "")
    w.figure(
        report,
        "ecdf",
        lambda: sfig.ecdf_figure(
            _by_algorithm(hits, data.algorithms),
            colors,
            units=units,
            cpu_note=_cpu_note(hits),
        ),
        f"{slug}-ecdf",
        f"{data.label}: fraction of (run, target) pairs reached against CPU seconds (every "
        "algorithm) and against evaluations (one panel per cost unit), targets "
        f"{', '.join(f'{q:g}' for q in targets.levels)} as {targets.text}; timed-out runs "
        "count as not reaching what they had not reached; the algorithm's marker and the "
        "dotted line mark its largest spending",
    )
    return hits


def write_attainment(w, report, data: ScenarioData, colors, baseline: str) -> None:
    if not w.kinds & {"eaf", "eafdiff"}:
        return
    w("### Attainment", "")
    slug = _slug(data.label)
    w.figure(
        report,
        "eaf",
        lambda: sfig.eaf_figure(data, colors),
        f"{slug}-eaf",
        f"{data.label}: each algorithm's 50 % attainment surface (the region attained "
        "by at least half of its successful runs lies above and right of it)",
    )
    others = [a for a in data.algorithms if a != baseline and data.n_ok(a)]
    if not w.wants("eafdiff"):
        return
    if not data.n_ok(baseline) or not others:
        w(
            f"_No EAF difference: {baseline if not data.n_ok(baseline) else 'no other algorithm'}"
            " has no successful run here._",
            "",
        )
        return
    w.figure(
        report,
        "eafdiff",
        lambda: sfig.eafdiff_figure(data, colors, baseline, others),
        f"{slug}-eafdiff",
        f"{data.label}: EAF differences of {baseline} against each other algorithm; "
        f"left, where {baseline} attains more often, right, where the other does "
        "(grey level: difference of the shares of runs); lines: 50 % surfaces",
    )


_CD_INDICATORS = {"hv": "hypervolume", **REFERENCE_INDICATORS}
MIN_CD_PROBLEMS = 3


def write_critical_difference(
    w, report, tidy: pd.DataFrame, colors, alpha: float, n_problems: int
) -> None:
    if not w.wants("cd"):
        return
    w("### Critical difference", "")
    shown = ["hv", *present_indicators(tidy, ["hv_ratio"])]
    if n_problems < MIN_CD_PROBLEMS:
        line = (
            f"No critical-difference diagram: it ranks algorithms over problems, and "
            f"this study has {n_problems} problem{'' if n_problems == 1 else 's'} (at "
            f"least {MIN_CD_PROBLEMS} are needed for mean ranks to say anything)."
        )
        w(f"_{line}_", "")
        report.notes.append(line)
        return
    for indicator in shown:
        result = stats.friedman(tidy, indicator, higher_is_better=DIRECTIONS)
        name = _CD_INDICATORS[indicator]
        if result.posthoc is None or len(result.problems) < MIN_CD_PROBLEMS:
            reason = (
                result.reason
                if not result.applicable
                else f"only {len(result.problems)} problems have a value of every algorithm"
            )
            w(f"_No critical-difference diagram of {name}: {reason}._", "")
            continue
        w.figure(
            report,
            "cd",
            lambda result=result, name=name: sfig.cd_figure(
                result.mean_ranks,
                result.posthoc.astype(float),
                alpha=alpha,
                colors=colors,
                n_problems=len(result.problems),
            ),
            f"{indicator.replace('_', '-')}-cd",
            f"Critical-difference diagram of {name}: mean ranks over "
            f"{len(result.problems)} problems (1 = best); algorithms joined by a bar are not "
            f"significantly different (Nemenyi after Friedman, level {alpha:g}); the bar "
            "above the axis is the critical difference",
        )


def problem_classes(results, problems: list[str]) -> dict[str, list[str]]:
    """The classes of the study's problems with at least two members, in order."""
    entries = {e.label: e for e in results.study.problems}
    variants = problem_variants(results)
    classes: dict[str, list[str]] = {}
    for label in problems:
        entry = entries.get(label)
        name = getattr(entry, "problem_class", None) or variants.group.get(label, label)
        classes.setdefault(str(name), []).append(label)
    return {c: members for c, members in classes.items() if len(members) >= 2}


def write_pooled_ecdfs(w, report, results, hits: dict, algorithms: list[str], colors) -> None:
    if not w.wants("ecdf"):
        return
    present = {p: h for p, h in hits.items() if h is not None}
    if len(present) < 2:
        return
    w("### Runtimes to targets over problems", "")
    groups = {"all problems": list(present)}
    for name, members in problem_classes(results, list(hits)).items():
        members = [m for m in members if m in present]
        if len(members) >= 2 and len(members) < len(present):
            groups[f"class {name}"] = members
    everything = pd.concat(list(present.values()), ignore_index=True)
    w(f"_{units_text(_units(everything, algorithms))}_", "")
    for title, members in groups.items():
        pooled = pd.concat([present[m] for m in members], ignore_index=True)
        slug = "all-problems" if title == "all problems" else f"{_slug(title[6:])}-class"
        w.figure(
            report,
            "ecdf",
            lambda pooled=pooled, title=title, members=members: sfig.ecdf_figure(
                _by_algorithm(pooled, algorithms),
                colors,
                units=_units(pooled, algorithms),
                cpu_note=_cpu_note(pooled),
            ),
            f"{slug}-ecdf",
            f"{title} ({len(members)} problems: {', '.join(members)}): fraction of (run, "
            "target) pairs reached against CPU seconds (every algorithm) and evaluations (per "
            "cost unit), targets pooled over the problems; each problem's targets are relative "
            "to its own reference"
            + (
                " (the HV ratio to the union of all runs' final fronts where a problem has no "
                "reference front)"
                if (pooled["reference"] == "union").any()
                else ""
            ),
        )


def problem_sections(results, problems: list[str]) -> dict[str, str]:
    """The class of each scenario section's heading, for the HTML page's navigation."""
    classes = problem_classes(results, problems)
    of = {m: c for c, members in classes.items() for m in members}
    return {f"Scenario {p}": of.get(p, "") for p in problems}


def common_budget_column(summary: Table, data: ScenarioData, curves=None) -> None:
    """Add "HV at the common budget" to a summary table, in place: at a CPU time common to
    every algorithm, and at an evaluation count common to the algorithms of each cost unit
    (see :func:`pathbench.report.runtime.common_budget`)."""
    curves = runtime.run_curves(data) if curves is None else curves
    frame, display = summary.data, summary.display
    reference = data.reference
    reference_hv = (
        indicators.hypervolume(reference, data.ref)
        if reference is not None and len(reference) and data.ref
        else np.nan
    )
    cpu_budget = runtime.common_budget(curves, "cpu")
    at_cpu = _medians_at(curves, "cpu", cpu_budget)
    by_unit: dict[str, list] = {}
    for c in curves:
        by_unit.setdefault(c.unit, []).append(c)
    eval_budget: dict[str, float] = {}
    at_evals: dict[str, float] = {}
    for unit, members in by_unit.items():
        eval_budget[unit] = runtime.common_budget(members, "evals")
        at_evals |= _medians_at(members, "evals", eval_budget[unit])
    unit_of = {c.algorithm: c.unit for c in curves}

    def column(values: dict[str, float]) -> list[float]:
        out = []
        for row in frame.itertuples():
            value = values.get(row.algorithm, np.nan)
            if row.indicator == "hv":
                out.append(value)
            elif row.indicator == "hv_ratio" and reference_hv > 0:
                out.append(value / reference_hv)
            elif row.indicator == BOUND_RATIO and data.hv_upper is not None:
                out.append(value / data.hv_upper)
            else:
                out.append(np.nan)
        return out

    frame["common_cpu"] = cpu_budget
    frame["at_common_cpu"] = column(at_cpu)
    frame["cost_unit"] = [unit_of.get(a, "") for a in frame["algorithm"]]
    frame["common_evals"] = [
        eval_budget.get(unit_of.get(a, ""), np.nan) for a in frame["algorithm"]
    ]
    frame["at_common_evals"] = column(at_evals)
    # An algorithm whose every run timed out holds no front at any budget: said, not blank.
    stopped = {a for a in data.algorithms if data.n_ok(a) == 0 and data.n_timeouts(a)}

    hv_rows = frame["indicator"].isin(["hv", "hv_ratio", BOUND_RATIO]).to_numpy()

    def cells(values) -> list[str]:
        return [
            fmt(v) if np.isfinite(v) else ("timed out" if a in stopped and hv else DASH)
            for v, a, hv in zip(values, frame["algorithm"], hv_rows, strict=True)
        ]

    display["HV at the common CPU time"] = cells(frame["at_common_cpu"])
    display["HV at the common evaluations"] = cells(frame["at_common_evals"])
    ratio = " (and HV ratio)" if frame["indicator"].isin(["hv_ratio", BOUND_RATIO]).any() else ""
    budgets = "; ".join(
        f"{fmt(b, 6)} {unit} ({', '.join(sorted({c.algorithm for c in by_unit[unit]}))})"
        for unit, b in eval_budget.items()
    )
    if np.isfinite(cpu_budget):
        cpu_text = f"{fmt(cpu_budget, 3)} CPU seconds for every algorithm"
    elif not any(c.status == runtime.FINISHED for c in curves):
        cpu_text = "not given: no run finished"
    else:
        cpu_text = "not given: the store records no CPU time for some run (written before it was)"
    summary.note += (
        f" HV at the common budget: median over the finished runs of the hypervolume{ratio} "
        "of the front each held at a spending common to all runs compared: the smallest "
        "total any of them spent, or the latest first record of any when that comes later (a "
        "run that finished earlier holds its final front). At the common CPU time: "
        f"{cpu_text}. At the common evaluations, within each cost unit: {budgets or '—'}."
    )


def _medians_at(curves, clock: str, budget: float) -> dict[str, float]:
    """The median over each algorithm's finished runs of the hypervolume at ``budget``."""
    if not np.isfinite(budget):
        return {}
    values = runtime.hv_at_budget(curves, clock, budget)
    return {str(a): float(v) for a, v in values.groupby("algorithm")["hv"].median().items()}
