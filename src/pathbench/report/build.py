"""Writing a study's report: ``report.md``, ``report.html``, ``tables/`` (CSV, LaTeX) and
``figures/`` (PNG, SVG)."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import UnknownNameError
from . import figures as fig
from . import tables
from .bounds import bound_violations, bounds_table, violations_table, with_bound_ratios
from .cells import cell_counts, cell_state, incomplete_lines
from .data import (
    ReportResults,
    ScenarioData,
    algorithm_labels,
    algorithm_variants,
    deterministic_algorithms,
    grid_text,
    has_grids,
    one_run_of_deterministic,
    params_text,
    problem_labels,
    problem_variants,
    reference_provider,
)
from .formats import Table
from .machine import machine_lines
from .palette import algorithm_colors
from .runtime import run_curves
from .sections import (
    common_budget_column,
    problem_sections,
    write_attainment,
    write_critical_difference,
    write_fixed_target,
    write_pooled_ecdfs,
)
from .writing import default_workers, figure_paths, gc_paused, write_figures

__all__ = ["FIGURE_KINDS", "Report", "build_report"]


@dataclass
class Report:
    """What :func:`build_report` wrote."""

    path: Path
    html: Path | None = None
    tables: list[Table] = field(default_factory=list)
    figures: dict[str, dict[str, Path]] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    #: What makes the report an error (``pathbench report`` then ends with status 1): one
    #: line per kind, naming the count and where the list is.
    errors: list[str] = field(default_factory=list)


#: The kinds of figure a report draws (each figure says its kind; ``figures=`` picks kinds).
FIGURE_KINDS = (
    "map",
    "hypervolume",
    "fronts",
    "convergence",
    "coverage",
    "sensitivity",
    "ecdf",
    "eaf",
    "eafdiff",
    "cd",
)


#: The kinds of figure drawn once per problem; a study of more than :data:`SUITE_SCALE`
#: problems draws the fronts and final hypervolumes of each class of problems as small
#: multiples instead (``per_problem_figures=True`` draws them per problem as well).
PER_PROBLEM_KINDS = frozenset(
    {"map", "hypervolume", "fronts", "convergence", "coverage", "ecdf", "eaf", "eafdiff"}
)
SUITE_SCALE = 12


def known_figure_kinds() -> list[str]:
    """:data:`FIGURE_KINDS`, then the kinds plugins added (``Registry.add_figure_kind``)."""
    from ..extensions import figure_kinds

    return list(FIGURE_KINDS) + [k for k in figure_kinds() if k not in FIGURE_KINDS]


def _figure_kinds(figures) -> frozenset[str]:
    known = known_figure_kinds()
    if figures is True:
        return frozenset(known)
    if figures is False or figures is None:
        return frozenset()
    kinds = [figures] if isinstance(figures, str) else list(figures)
    for kind in kinds:
        if kind not in known:
            raise UnknownNameError("figure kind", str(kind), known, where="figures")
    return frozenset(kinds)


class _Writer:
    def __init__(self, out: Path, figures=True):
        self.out = out
        self.kinds = _figure_kinds(figures)
        self.figures = bool(self.kinds)
        self.lines: list[str] = []
        #: What was written, in order, for the HTML page: ("lines", [...]),
        #: ("table", Table, heading) and ("figure", name, caption, paths).
        self.items: list[tuple] = []
        self.pending: list[tuple] = []

    def flush(self, workers: int) -> None:
        """Build and write the figures linked so far."""
        write_figures(self.pending, self.out / "figures", workers)
        self.pending = []

    def wants(self, kind: str) -> bool:
        return kind in self.kinds

    def __call__(self, *lines: str) -> None:
        self.lines.extend(lines)
        if self.items and self.items[-1][0] == "lines":
            self.items[-1][1].extend(lines)
        else:
            self.items.append(("lines", list(lines)))

    def table(self, report: Report, table: Table, heading: str = "####") -> None:
        table.write(self.out / "tables")
        report.tables.append(table)
        links = ", ".join(f"[{k}]({self.rel(p)})" for k, p in table.files.items())
        self.lines.extend([f"{heading} {table.title}", "", table.markdown(), ""])
        self.items.append(("table", table, heading))
        if table.note:
            self(f"_{table.note}_", "")
        self(f"Files: {links}", "")

    def figure(self, report: Report, kind: str, figure, name: str, caption: str) -> None:
        """Link a figure of ``kind`` (one of :data:`FIGURE_KINDS`) saved as ``name``, which
        :meth:`flush` builds (when ``figure`` is callable) and writes later."""
        if kind not in known_figure_kinds():
            raise UnknownNameError("figure kind", str(kind), known_figure_kinds(), where=name)
        if not self.wants(kind):
            return
        self.pending.append((name, figure))
        paths = figure_paths(self.out / "figures", name)
        report.figures[name] = paths
        self.lines.extend(
            [
                f"![{caption}]({self.rel(paths['png'])})",
                "",
                f"_{caption}_ ([SVG]({self.rel(paths['svg'])}))",
                "",
            ]
        )
        self.items.append(("figure", name, caption, paths))

    def rel(self, path: Path) -> str:
        return Path(os.path.relpath(path, self.out)).as_posix()


def _check_baseline(baseline: str | None, labels: list[str]) -> str:
    if baseline is None:
        return labels[0]
    if baseline not in labels:
        raise UnknownNameError("baseline algorithm", baseline, labels, where="--baseline")
    return baseline


def build_report(
    results: ReportResults,
    out,
    *,
    baseline: str | None = None,
    alpha: float = 0.05,
    claims=None,
    figures=True,
    workers: int | None = None,
    per_problem_figures: bool | None = None,
) -> Report:
    """Write the report of ``results`` (a :class:`~pathbench.report.data.ReportResults`,
    such as what :func:`pathbench.study.load_results` returns) into the folder ``out``.

    ``baseline`` is the algorithm label the others are tested against
    (default: the study file's ``baseline``, else its first algorithm);
    ``alpha`` the significance level after Holm's correction. Failed runs
    and empty fronts are reported, not dropped. A study with parameter
    grids gets a sensitivity section whose claims are ``claims``, pairs
    ``(subject group, rival group)`` read as "subject beats rival" (default:
    the study file's ``claims``, none when it names none). ``figures=False``
    writes the text and tables only; a collection of kinds of
    :data:`FIGURE_KINDS` draws only those. The figures are written by
    ``workers`` processes (default: two where two cores are there and one is
    idle; see :mod:`pathbench.report.writing`). A study of more than
    :data:`SUITE_SCALE` problems draws the fronts and final hypervolumes of each class of
    problems as small multiples, one panel per problem, in place of the per-problem figures
    (:data:`PER_PROBLEM_KINDS`); ``per_problem_figures`` True draws those for every problem
    too, False never (default: by the number of problems). ``report.html`` is written beside
    ``report.md`` (its path in ``Report.html``). The top of the report says
    which (problem, algorithm) cells have runs missing or failed, and lists every
    successful run and reference front whose hypervolume is above its problem's certified
    bound ``hv_upper`` (see :mod:`pathbench.report.bounds`), an error also kept in
    ``Report.errors``.
    """
    with gc_paused():  # see pathbench.report.writing
        return _build_report(
            results,
            out,
            baseline=baseline,
            alpha=alpha,
            claims=claims,
            figures=figures,
            workers=workers,
            per_problem_figures=per_problem_figures,
        )


def _build_report(
    results: ReportResults,
    out,
    *,
    baseline: str | None,
    alpha: float,
    claims,
    figures,
    workers: int | None,
    per_problem_figures: bool | None = None,
) -> Report:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results, once_notes = one_run_of_deterministic(results)
    algorithms = algorithm_labels(results)
    problems = problem_labels(results)
    if not algorithms or not problems:
        raise UnknownNameError("algorithm", "", [], where="the study has no algorithm or problem")
    if baseline is None:  # the study file may name one; else the first algorithm
        baseline = results.study.baseline
    baseline = _check_baseline(baseline, algorithms)
    colors = algorithm_colors(algorithms)
    tidy = with_bound_ratios(results, tables.with_cpu_time(results, results.tidy()))
    report = Report(out / "report.md")
    w = _Writer(out, figures=figures)
    study = results.study

    counts = cell_counts(results)
    w(f"# Study report: {study.name}", "")
    for line in incomplete_lines(counts):
        w(line, "")
        report.notes.append(line.replace("**", ""))
    for line in [*results.merge_notes, *once_notes]:
        w(f"- {line}")
        report.notes.append(line)
    if results.merge_notes or once_notes:
        w("")
    datas = {label: ScenarioData(results, label) for label in problems}
    above = bound_violations(datas)
    if len(above):
        _bound_errors(w, report, above)
    if study.description:
        w(study.description, "")
    _overview(w, results, algorithms, problems, baseline, alpha, _bounds_lines(datas, above))
    _failures(w, report, results)

    per_problem = (
        len(problems) <= SUITE_SCALE if per_problem_figures is None else per_problem_figures
    )
    kinds = w.kinds
    if not per_problem:
        w.kinds = kinds - PER_PROBLEM_KINDS
    hits = {}
    for label in problems:
        data = datas[label]
        hits[label] = _scenario(w, report, data, tidy, colors, baseline, alpha, counts)
    w.kinds = kinds
    if not per_problem:
        _class_figures(w, report, results, datas, colors)

    if has_grids(results):
        _sensitivity(
            w,
            report,
            results,
            tidy,
            alpha,
            tuple(study.claims) if claims is None else tuple(claims),
        )

    w("## Across scenarios", "")
    ratios = bounds_table(datas, tidy)
    if ratios is not None:
        w.table(report, ratios, heading="###")
    ranked, notes = tables.ranks_table(results, tidy)
    for note in notes:
        w(f"- {note}")
    w("")
    for table in ranked:
        w.table(report, table, heading="###")
    write_critical_difference(w, report, tidy, colors, alpha, len(problems))
    write_pooled_ecdfs(w, report, results, hits, algorithms, colors)

    w.flush(default_workers() if workers is None else workers)
    report.path.write_text("\n".join(w.lines).rstrip() + "\n", encoding="utf-8")
    from .html import write_html

    report.html = write_html(
        w.items,
        out / "report.html",
        title=f"Study report: {study.name}",
        sections=problem_sections(results, problems),
    )
    return report


def _bound_errors(w, report: Report, above: pd.DataFrame) -> None:
    """The error section at the top: every run and reference front above its problem's
    certified bound, and the report's error line."""
    table = violations_table(above)
    fronts = int((above["run"] < 0).sum())
    runs = len(above) - fronts
    what = " and ".join(
        part
        for part in (
            f"{runs} run(s)" if runs else "",
            f"{fronts} reference front(s)" if fronts else "",
        )
        if part
    )
    w(
        "## Errors: hypervolume above the certified bound",
        "",
        f"**{what} have a hypervolume above their problem's hv_upper, a proven upper bound "
        "of the hypervolume any feasible point set can reach: the bound or the front is "
        "wrong. The rest of the report is written as usual; read these problems' numbers "
        "with that in mind.**",
        "",
    )
    w.table(report, table, heading="###")
    report.errors.append(
        f"{what} above the certified bound hv_upper: listed at the top of "
        f"{report.path} and in {table.files['csv']}"
    )


def _bounds_lines(datas: dict[str, ScenarioData], above: pd.DataFrame) -> list[str]:
    """The overview's line on the problems' certified bounds (none when no problem has one)."""
    bounded = [label for label, data in datas.items() if data.hv_upper is not None]
    if not bounded:
        return []
    others = " (the others: no bound)" if len(bounded) < len(datas) else ""
    state = (
        "every successful run and every reference front lies at or below its bound"
        if above.empty
        else f"**{len(above)} hypervolume(s) lie above it (see the errors at the top)**"
    )
    return [
        f"- Certified bounds: {len(bounded)} of {len(datas)} problems state hv_upper, a "
        "proven upper bound of the hypervolume any feasible point set reaches at their "
        f"reference point{others}; {state}. Each run's HV ratio to hv_upper "
        "is in its problem's summary and in the table of HV ratios across scenarios."
    ]


def _overview(w, results, algorithms, problems, baseline, alpha, bounds=()) -> None:
    study = results.study
    runs = results.runs
    counts = runs["status"].value_counts()
    status = ", ".join(f"{counts[s]} {s}" for s in counts.index) or "none"
    w("## Study", "")
    once = sorted(deterministic_algorithms(results))
    w(
        f"- Runs per algorithm and problem: {study.runs}; base seed: {study.seed}"
        + (
            f"; 1 run (deterministic) of {', '.join(once)}, whose front depends on no seed"
            if once
            else ""
        )
    )
    w(f"- Jobs in the store: {len(runs)} ({status})")
    refs = {label: ScenarioData(results, label).ref_text for label in problems}
    distinct = set(refs.values())
    if len(distinct) == 1:
        w(f"- Hypervolume reference point: {refs[problems[0]]}")
    else:
        w(
            f"- Hypervolume reference points: each problem's own ({len(distinct)} different; "
            "see the problems' table below)"
        )
    provider = reference_provider(results)
    if provider is not None:
        w(
            f"- Reference front: {provider} ({_provider_text(provider)}); "
            "IGD+ and the HV ratio of each run are measured against it"
        )
    for line in bounds:
        w(line)
    w(
        f"- Baseline of the tests: {baseline}; significance level {alpha:g}, Holm-corrected "
        "over each family of comparisons"
    )
    for line in machine_lines(results):
        w(line)
    w("", "| algorithm | plugin | parameters | budget |", "|---|---|---|---|")
    entries = {a.label: a for a in study.algorithms}
    for label in algorithms:
        entry = entries.get(label)
        if entry is None:
            w(f"| {label} | — | — | — |")
            continue
        w(
            f"| {label} | {entry.name} | {params_text(entry.params) or '—'} | "
            f"{entry.budget if entry.budget is not None else 'default'} |"
        )
    if len(distinct) == 1:
        w("", "| problem | plugin | overrides |", "|---|---|---|")
    else:
        w(
            "",
            "| problem | plugin | overrides | HV reference point |",
            "|---|---|---|---|",
        )
    pentries = {p.label: p for p in study.problems}
    for label in problems:
        entry = pentries.get(label)
        name = entry.name if entry is not None else "—"
        if entry is not None and entry.file:  # a scenario file, as named
            name = f"file {entry.file} (sha256 {entry.sha256[:12]})"
        over = params_text(entry.overrides) if entry is not None else ""
        ref_cell = f" {refs[label]} |" if len(distinct) > 1 else ""
        w(f"| {label} | {name} | {over or '—'} |{ref_cell}")
    w("")


def _class_figures(w, report, results, datas: dict[str, ScenarioData], colors) -> None:
    """The small multiples of each class of problems (the problems in no class of two or
    more together): fronts of the best runs and final hypervolumes, a panel per problem."""
    if not w.kinds & {"fronts", "hypervolume"}:
        return
    from .sections import problem_classes

    problems = list(datas)
    classes = problem_classes(results, problems)
    placed = {p for members in classes.values() for p in members}
    rest = [p for p in problems if p not in placed]
    if rest:
        classes["other problems" if classes else "all problems"] = rest
    w("## Problems by class", "")
    w(
        f"_{len(problems)} problems: their fronts and hypervolumes are drawn as small "
        "multiples, a panel per problem, in place of figures per problem (`pathbench "
        "report --per-problem-figures` draws those too)._",
        "",
    )
    for name, members in classes.items():
        w(f"### {name} ({len(members)} problems)", "")
        slug = tables._slug(name)
        group = [datas[p] for p in members]
        w.figure(
            report,
            "fronts",
            lambda group=group: fig.fronts_grid_figure(group, colors),
            f"{slug}-class-fronts",
            f"{name}: the front of each algorithm's best run on each problem",
        )
        w.figure(
            report,
            "hypervolume",
            lambda group=group: fig.hypervolume_grid_figure(group, colors),
            f"{slug}-class-hypervolume",
            f"{name}: final hypervolume of each algorithm on each problem, median (marker) "
            "and range of its runs (line)",
        )


def _provider_text(provider: str) -> str:
    from ..study.providers import PROVIDERS

    known = PROVIDERS.get(provider)
    return (
        known.description if known is not None and known.description else ("as the study gives it")
    )


def _failures(w, report, results) -> None:
    w("## Failures", "")
    table = tables.failures_table(results)
    if table.data.empty:
        w(
            "Every run finished with status ok."
            if len(results.runs)
            else "The store holds no run.",
            "",
        )
        return
    timeouts = int((table.data["status"] == "timeout").sum())
    failed = len(table.data) - timeouts
    parts = []
    if failed:
        parts.append(
            f"{failed} run(s) failed with an error; they are left out of every table and "
            "figure below (the tables count them in *runs (ok / all)*)."
        )
    if timeouts:
        parts.append(
            f"{timeouts} run(s) were stopped at the study's timeout. They are censored, not "
            "scored: every summary table counts them in its *timeouts* column and in no mean "
            "or median, and the runtime views count them as not reaching the targets they "
            "had not reached, with the time they spent."
        )
    w(" ".join(parts), "")
    w.table(report, table, heading="###")


def _scenario(
    w, report, data: ScenarioData, tidy: pd.DataFrame, colors, baseline, alpha, counts
) -> pd.DataFrame | None:
    """The section of one scenario; returns its first hits of the targets (None without
    targets), for the ECDFs across scenarios."""
    slug = tables._slug(data.label)
    w(f"## Scenario {data.label}", "")
    notes = getattr(data.problem, "notes", None)  # what the problem says of itself, if anything
    for note in notes() if callable(notes) else ():
        w(f"_Note: {note}._", "")
    empty = [
        a
        for a in data.algorithms
        if data.n_ok(a)
        and not (data.ok_runs.loc[data.ok_runs["algorithm"] == a, "front_size"] > 0).any()
    ]
    for a in empty:
        w(f"- **{a} found no feasible path in any run.**")
    for a in data.algorithms:
        if data.n_ok(a) == 0:
            state = cell_state(counts, data.label, a)
            if state == "not run":
                w(f"- **{a} was not run on this scenario (the store holds no run of it).**")
            else:
                row = counts[(counts["problem"] == data.label) & (counts["algorithm"] == a)]
                failed, stopped = int(row["failed"].iloc[0]), int(row["timeout"].iloc[0])
                how = (
                    f"all {failed} of its runs failed"
                    if not stopped
                    else "its run timed out"
                    if failed == 1
                    else f"all {failed} of its runs failed or timed out ({stopped} timed out)"
                )
                w(f"- **{a} has no successful run on this scenario: {how}.**")
    if empty or any(data.n_ok(a) == 0 for a in data.algorithms):
        w("")

    if w.wants("map"):
        w("### Paths of the run of largest hypervolume", "")
        if not fig.map_drawable(data):
            reason = data.problem_error or (
                f"problem {type(data.problem).__name__} has no draw method"
            )
            w(f"_No map: {reason}._", "")
            report.notes.append(f"{data.label}: no map ({reason})")
        else:  # drawn with the other figures, in whichever process writes it
            w.figure(
                report,
                "map",
                lambda: fig.map_figure(data, colors),
                f"{slug}-map",
                f"{data.label}: the paths of each algorithm's run of largest hypervolume "
                "(its whole final front)",
            )

    w("### Tables", "")
    coverage = tables.coverage_table(data, tidy)
    w.table(report, coverage)
    w.table(report, tables.hypervolume_table(data, tidy))
    tests, notes = tables.baseline_tests(data, tidy, baseline=baseline, alpha=alpha)
    summary, _ = tables.summary_table(data, tidy, baseline=baseline, alpha=alpha, tests=tests)
    curves = run_curves(data)
    common_budget_column(summary, data, curves)
    w.table(report, summary)
    for note in notes:
        w(f"_{note}_", "")
        report.notes.append(note)
    if len(data.algorithms) >= 2 and not tests.empty:
        ablation = tables.ablation_table(data, tidy, tests, baseline=baseline, alpha=alpha)
        if ablation is not None:
            w.table(report, ablation)

    if w.kinds & {"hypervolume", "fronts", "convergence", "coverage"}:
        w("### Figures", "")
    w.figure(
        report,
        "hypervolume",
        lambda: fig.hypervolume_figure(data, colors),
        f"{slug}-hypervolume",
        f"{data.label}: final hypervolume of each run",
    )
    reference = (
        f", and the {data.reference_provider or 'given'} reference front (black)"
        if data.reference is not None and len(data.reference)
        else ""
    )
    w.figure(
        report,
        "fronts",
        lambda: fig.fronts_figure(data, colors),
        f"{slug}-fronts",
        f"{data.label}: the front of each algorithm's best run over all runs' points "
        f"(faded){reference}",
    )
    over = (
        "CPU seconds"
        if fig.convergence_clock(curves) == "cpu"
        else "evaluations (the store records no CPU time; evaluations of different cost "
        "units compare only as far as they count the same thing)"
    )
    w.figure(
        report,
        "convergence",
        lambda: fig.convergence_figure(data, colors, curves),
        f"{slug}-convergence",
        f"{data.label}: hypervolume of the feasible front against {over}, median "
        "and interquartile range over the finished runs",
    )
    if len(data.algorithms) >= 2:
        w.figure(
            report,
            "coverage",
            lambda: fig.coverage_figure(tables.coverage_matrices(coverage, data.algorithms)),
            f"{slug}-coverage",
            f"{data.label}: set coverage C(row, column)",
        )
    hits = write_fixed_target(w, report, data, colors, curves)
    write_attainment(w, report, data, colors, baseline)
    return hits


def _sensitivity(w, report, results, tidy, alpha, claims) -> None:
    """Per problem group: the heatmap and table of mean HV ratio (or hypervolume) over
    (problem variant, algorithm variant), and whether the claims hold in each cell."""
    problems, algorithms = problem_variants(results), algorithm_variants(results)
    indicator = tables.sensitivity_indicator(tidy)
    name = tables.SENSITIVITY_NAMES[indicator]
    w("## Sensitivity to the parameters", "")
    varied = [
        f"{g} ({', '.join(sorted({k for m in v.members(g) for k in v.grid[m]}))})"
        for v in (problems, algorithms)
        for g in v.groups
        if any(v.grid[m] for m in v.members(g))
    ]
    w(
        f"Parameter grids of this study: {', '.join(varied)}. Each cell below is the mean "
        f"{name} of one problem variant and one algorithm variant"
        + (
            " (the reference front is the study's; 1 is as good as the reference)."
            if indicator == "hv_ratio"
            else " (no HV ratio to a reference front is defined in this study, so the raw "
            "hypervolume is shown)."
        ),
        "",
    )
    for group in problems.groups:
        slug = tables._slug(group)
        members = problems.members(group)
        w(f"### Problem {group}", "")
        if len(members) > 1:
            w(
                "Variants: "
                + "; ".join(f"{m} ({grid_text(problems.grid[m]) or 'no grid'})" for m in members)
                + ".",
                "",
            )
        means, matrix = tables.sensitivity_means(
            results, tidy, group, indicator, problems, algorithms
        )
        w.figure(
            report,
            "sensitivity",
            lambda matrix=matrix, group=group: fig.sensitivity_figure(
                matrix,
                value_label=f"mean {name}",
                vmin=0.0 if indicator == "hv_ratio" else None,
                vmax=max(1.0, float(np.nanmax(matrix.to_numpy(dtype=float), initial=0.0)))
                if indicator == "hv_ratio"
                else None,
            ),
            f"{slug}-sensitivity",
            f"{group}: mean {name} per problem variant and algorithm variant",
        )
        w.table(report, means)
        claims_table, notes = tables.claims_table(
            tidy, group, indicator, problems, algorithms, alpha=alpha, claims=claims
        )
        for note in notes:
            w(f"- {note}")
            if note not in report.notes:
                report.notes.append(note)
        if notes:
            w("")
        if claims_table is not None:
            w.table(report, claims_table)
