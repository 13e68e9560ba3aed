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
from .data import ScenarioData, problem_variants
from .formats import DASH, Table, fmt
from .tables import DIRECTIONS, REFERENCE_INDICATORS, _slug, present_indicators

__all__ = ["fixed_target_table", "problem_classes"]


def fixed_target_table(data: ScenarioData, targets: runtime.Targets, hits: pd.DataFrame) -> Table:
    """Per target and algorithm: the runs that reached it, the expected running time in
    evaluations and in seconds, and the median evaluations of the runs that reached it."""
    rows = []
    for level, target in zip(targets.levels, targets.values, strict=True):
        for a in data.algorithms:
            own = hits[(hits["algorithm"] == a) & (hits["level"] == level)]
            reached = own["evals"].notna()
            rows.append(
                {
                    "problem": data.label,
                    "level": level,
                    "target_hv": float(target),
                    "reference": targets.source,
                    "algorithm": a,
                    "runs": len(own),
                    "reached": int(reached.sum()),
                    "ert_evals": runtime.ert(own, "evals"),
                    "ert_time": runtime.ert(own, "time"),
                    "median_evals_reached": float(own.loc[reached, "evals"].median())
                    if reached.any()
                    else np.nan,
                    "time_approximate": bool(own["time_approximate"].any()),
                }
            )
    frame = pd.DataFrame(rows)
    display = pd.DataFrame(
        {
            "target (HV ratio)": [f"{v:g}" for v in frame["level"]],
            "algorithm": frame["algorithm"],
            "reached (runs)": [f"{r.reached} / {r.runs}" for r in frame.itertuples()],
            "ERT (evaluations)": [fmt(v, 5) for v in frame["ert_evals"]],
            "ERT (s)": [
                fmt(v, 3) + (" ≈" if approx and np.isfinite(v) else "")
                for v, approx in zip(frame["ert_time"], frame["time_approximate"], strict=True)
            ],
            "median evaluations (reached)": [fmt(v, 5) for v in frame["median_evals_reached"]],
        }
    )
    approx = frame["time_approximate"].any()
    return Table(
        name=f"{_slug(data.label)}-fixed-target",
        title=f"{data.label}: runtimes to reach each target ({targets.text})",
        data=frame,
        display=display,
        note="A run reaches a target at the first generation whose feasible front has at "
        "least that share of the reference's hypervolume "
        f"({fmt(targets.reference_hv)}). ERT: the evaluations (seconds) of every run on the "
        "target, its whole budget when unreached, over the number of runs that reached it "
        "(∞: none did). Over the successful runs."
        + (
            " ≈: the store records no wall time per generation, so a generation's time is "
            "approximated as linear in evaluations (the run's wall time × the share of its "
            "evaluations spent)."
            if approx
            else ""
        ),
    )


def _time_note(hits: pd.DataFrame) -> str:
    if hits.empty or not hits["time_approximate"].any():
        return ""
    return "approximated as linear in evaluations\n(no per-generation time stored)"


def _by_algorithm(hits: pd.DataFrame, algorithms: list[str]) -> dict[str, pd.DataFrame]:
    return {a: hits[hits["algorithm"] == a] for a in algorithms}


def _fixed_target(w, report, data: ScenarioData, colors) -> pd.DataFrame | None:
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
    hits = runtime.first_hits(data, targets)
    w.table(report, fixed_target_table(data, targets, hits))
    slug = _slug(data.label)
    w.figure(
        report,
        "ecdf",
        lambda: sfig.ecdf_figure(
            _by_algorithm(hits, data.algorithms),
            colors,
            title=f"{data.label}: targets {', '.join(f'{q:g}' for q in targets.levels)}\n"
            f"{targets.text}",
            time_note=_time_note(hits),
        ),
        f"{slug}-ecdf",
        f"{data.label}: fraction of (run, target) pairs reached against evaluations (left) "
        f"and wall time (right), targets as {targets.text}; × and the dotted line mark each "
        "algorithm's largest budget",
    )
    return hits


def _attainment(w, report, data: ScenarioData, colors, baseline: str) -> None:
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


def _critical_difference(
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
                title=f"Mean ranks of {name} over {len(result.problems)} problems",
            ),
            f"{indicator.replace('_', '-')}-cd",
            f"Critical-difference diagram of {name}: mean ranks over "
            f"{len(result.problems)} problems (1 = best); algorithms joined by a bar are not "
            f"significantly different (Nemenyi after Friedman, level {alpha:g})",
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


def _suite_ecdfs(w, report, results, hits: dict, algorithms: list[str], colors) -> None:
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
    for title, members in groups.items():
        pooled = pd.concat([present[m] for m in members], ignore_index=True)
        slug = "all-problems" if title == "all problems" else f"{_slug(title[6:])}-class"
        w.figure(
            report,
            "ecdf",
            lambda pooled=pooled, title=title, members=members: sfig.ecdf_figure(
                _by_algorithm(pooled, algorithms),
                colors,
                title=f"{title}: {len(members)} problems, targets pooled"
                + (
                    "\nHV ratio to the union of all runs' final fronts where a problem has no "
                    "reference front"
                    if (pooled["reference"] == "union").any()
                    else ""
                ),
                time_note=_time_note(pooled),
            ),
            f"{slug}-ecdf",
            f"{title} ({', '.join(members)}): fraction of (run, target) pairs reached against "
            "evaluations and wall time, pooled over the problems; each problem's targets are "
            "relative to its own reference",
        )


def _sections(results, problems: list[str]) -> dict[str, str]:
    """The class of each scenario section's heading, for the HTML page's navigation."""
    classes = problem_classes(results, problems)
    of = {m: c for c, members in classes.items() for m in members}
    return {f"Scenario {p}": of.get(p, "") for p in problems}


def common_budget_column(summary: Table, data: ScenarioData) -> None:
    """Add "HV at the common budget" to a summary table, in place (see
    :func:`pathbench.report.tables.add_common_budget`)."""
    budget = runtime.common_budget(data)
    frame, display = summary.data, summary.display
    frame["common_budget"] = budget
    values = (
        runtime.hv_at_budget(data, budget)
        if np.isfinite(budget)
        else pd.DataFrame(columns=["algorithm", "run", "hv"])
    )
    medians = values.groupby("algorithm")["hv"].median()
    reference = data.reference
    reference_hv = (
        indicators.hypervolume(reference, data.ref)
        if reference is not None and len(reference) and data.ref
        else np.nan
    )
    column = []
    for row in frame.itertuples():
        value = float(medians.get(row.algorithm, np.nan))
        if row.indicator == "hv":
            column.append(value)
        elif row.indicator == "hv_ratio" and reference_hv > 0:
            column.append(value / reference_hv)
        else:
            column.append(np.nan)
    frame["at_common_budget"] = column
    display["HV at the common budget"] = [
        fmt(v) if np.isfinite(v) else DASH for v in frame["at_common_budget"]
    ]
    ratio = " (and HV ratio)" if (frame["indicator"] == "hv_ratio").any() else ""
    summary.note += (
        f" HV at the common budget: median over the runs of the hypervolume{ratio} "
        f"of the front at the last generation within {fmt(budget, 6)} evaluations, the "
        "smallest final evaluation count of any successful run on this problem, so that "
        "algorithms of different budgets are compared at the same spending."
    )
