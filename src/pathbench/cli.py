"""The ``pathbench`` command: list, validate, run, report, show."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from . import __version__
from .errors import PathbenchError, ValidationError
from .extensions import DEFAULT_EVALUATIONS, default_budget_of
from .registry import WORKSPACE_ENV, get_registry


def _registry(args):
    return get_registry(getattr(args, "workspace", None))


def default_budget_text(entry) -> str:
    """A problem's default budget, as ``pathbench list`` shows it ("?" when it cannot be built).

    Algorithms that count generations (the swarms) run the problem's
    ``default_generations``; the others, by default, the budget a plugin registered for
    the problem's kind, else 50 times as many evaluations.
    """
    try:
        problem = entry.build()
    except Exception:  # a problem with required parameters, or a broken plugin
        return "?"
    generations = getattr(problem, "default_generations", None)
    if generations:
        return f"{int(generations):,} gen"
    registered = default_budget_of(problem)
    if registered is not None:
        unit = {"generations": "gen", "evaluations": "evals"}.get(registered.kind, registered.kind)
        return f"{registered.value:,} {unit}"
    return f"{DEFAULT_EVALUATIONS:,} evals"


def list_suite(registry, name: str) -> int:
    """Each instance of a suite: id, class, its members' variants (the part of their labels
    after the instance's name, if any), hypervolume reference point, note."""
    suite = registry.suite(name)
    members = suite.members()
    print(f"{name}: {getattr(suite, 'description', '')}")
    by_id: dict[str, list[dict]] = {}
    for member in members:
        by_id.setdefault(member["id"], []).append(member)
    width = max((len(i) for i in by_id), default=0)
    listed_note = getattr(suite, "listed_note", None)  # the suite's own wording, if it has one
    for ident, group in by_id.items():
        first = group[0]
        note = listed_note(first) if callable(listed_note) else first.get("note", "")
        variants = ",".join(m["label"].partition(".")[2] or m["label"] for m in group)
        ref = "(" + ", ".join(f"{v:g}" for v in first["hv_ref"]) + ")"
        print(
            f"  {ident:<{width}}  {first.get('class', ''):<9}  {variants:<15}  ref {ref:<16}  "
            f"{note}"
        )
    excluded = getattr(suite, "excluded", None)
    if callable(excluded):
        for line in excluded():
            print(f"  left out: {line}")
    print(
        f"{len(by_id)} instances, {len(members)} problems; a study "
        f'takes them with [problems] suite = "{name}"'
    )
    return 0


def list_command(args) -> int:
    registry = _registry(args)
    if getattr(args, "suite", None):
        return list_suite(registry, args.suite)
    sections = [("problems", "problem"), ("algorithms", "algorithm")]
    for title, kind in sections:
        entries = registry.entries(kind)
        if kind == "problem":
            print(f"{title} (with the default budget in generations of a swarm of 50):")
        else:
            print(f"{title}:")
        if not entries:
            print("  (none found)")
        width = max((len(e.name) for e in entries), default=0)
        for entry in entries:
            if kind == "problem":
                print(
                    f"  {entry.name:<{width}}  {default_budget_text(entry):>9}  {entry.description}"
                )
            else:
                print(f"  {entry.name:<{width}}  {entry.description}")
    suites = registry.suite_names()
    if suites:
        print("suites (pathbench list --suite NAME lists the instances):")
        for suite in suites:
            print(f"  {suite}")
    for note in registry.notes:
        print(f"note: {note}")
    indicators = registry.indicators()
    print("indicators:")
    width = max((len(n) for n in indicators), default=0)
    for name, info in indicators.items():
        direction = {True: "higher is better", False: "lower is better"}.get(
            info.higher_is_better, "compares two fronts"
        )
        aliases = f" (also {', '.join(info.aliases)})" if info.aliases else ""
        print(f"  {name:<{width}}  {info.description}; {direction}{aliases}")
    if registry.workspace is not None:
        print(f"workspace: {registry.workspace}")
    return 0


def problem_notes(problem) -> list[str]:
    """The notes a problem offers on itself (its ``notes()``, one sentence each), if any."""
    notes = getattr(problem, "notes", None)
    return [str(note) for note in notes()] if callable(notes) else []


def study_problem_notes(spec, registry) -> list[str]:
    """``<label>: <note>`` for each problem of a study that offers notes (problems that
    cannot be built are left to the study's own checks)."""
    lines: list[str] = []
    for entry in spec.problems:
        try:
            problem = registry.load_problem(entry.name, **entry.overrides)
        except Exception:  # noqa: BLE001 - reported by whatever builds it for the runs
            continue
        lines.extend(f"{entry.label}: {note}" for note in problem_notes(problem))
    return lines


def validate_command(args) -> int:
    registry = _registry(args)
    path = Path(args.file)
    try:
        if not path.is_file():
            raise ValidationError(f"{path}: no such file")
        from .study import spec as study_spec

        if study_spec.is_study_file(path):
            study = study_spec.load_study(path, registry=registry)
            print(f"{path}: valid study {study.name!r}")
            notes = study_problem_notes(study, registry)
        else:
            pair = {} if args.pair is None else {"pair": args.pair}
            problem = registry.read_scenario(path, **pair)
            print(f"{path}: valid scenario {problem.name!r}")
            notes = problem_notes(problem)
        for note in notes:
            print(f"note: {note}")
    except ValidationError as exc:
        summary = getattr(exc, "valid_summary", None)
        if summary:  # a valid file that is no problem by itself
            print(f"{path}: {summary}")
            return 0
        for reason in exc.reasons:
            print(reason, file=sys.stderr)
        return 1
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pathbench",
        description="Benchmark multi-objective algorithms on constrained problems.",
    )
    parser.add_argument("--version", action="version", version=f"pathbench {__version__}")
    parser.add_argument(
        "--workspace",
        type=Path,
        default=None,
        help=f"workspace root with problems/ and algorithms/ (default: found from the current "
        f"folder, or ${WORKSPACE_ENV})",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("list", help="problems, algorithms and indicators, one line each")
    p.add_argument(
        "--suite",
        default=None,
        metavar="NAME",
        help="list the members of a suite (pathbench list names the suites) instead",
    )
    p.set_defaults(handler=list_command)

    p = sub.add_parser("validate", help="check a scenario or a study file")
    p.add_argument("file", help="a study TOML file, or a file a problem plugin reads")
    p.add_argument(
        "--pair",
        type=int,
        default=None,
        metavar="K",
        help="which problem of a file that holds several (0-based)",
    )
    p.set_defaults(handler=validate_command)

    from .report import cli as report_cli
    from .study import cli as study_cli

    p = sub.add_parser("run", help="run a study (parallel, resumable)")
    study_cli.add_run_arguments(p)
    p.set_defaults(handler=run_command)

    p = sub.add_parser("report", help="tables and figures of a study's results")
    report_cli.add_report_arguments(p)
    p.set_defaults(handler=report_cli.report_command)

    p = sub.add_parser("show", help="draw the map of a scenario file or a registered problem")
    report_cli.add_show_arguments(p)
    p.set_defaults(handler=show_command)
    return parser


def run_command(args) -> int:
    """``pathbench run``, after the notes the study's problems offer on themselves."""
    from .study import cli as study_cli
    from .study.spec import load_study
    from .study.spec.reading import resolve_workspace

    study = Path(args.study)
    try:
        registry = get_registry(resolve_workspace(study, getattr(args, "workspace", None)))
        notes = study_problem_notes(load_study(study, registry), registry)
    except (PathbenchError, OSError):  # the run itself says what is wrong with the study
        notes = []
    for note in notes:
        print(f"note: {note}", file=sys.stderr)
    return study_cli.run_command(args)


def show_command(args) -> int:
    """``pathbench show``; an invalid scenario file is sketched with its faults marked, exit 1."""
    from .report import cli as report_cli

    try:
        return report_cli.show_command(args)
    except ValidationError as exc:
        path = Path(args.scenario)
        if not path.is_file():
            raise
        summary = getattr(exc, "valid_summary", None)
        if summary:  # a valid map without a start and a target
            return _show_map(args, path, summary)
        return _show_invalid(args, path, exc.reasons)


def _show_map(args, path: Path, summary: str) -> int:
    """Draw a valid map file that is no problem by itself (no start and target); 0 if drawn."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.5, 6.5), layout="constrained")
    if not _registry(args).sketch_scenario(path, fig.subplots(), []):
        print(f"(no plugin can draw {path}: nothing written)", file=sys.stderr)
        return 1
    out = Path(args.out) if args.out is not None else Path(f"{path.stem}.png")
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        fig.savefig(out, dpi=150)
    except ValueError as exc:  # unknown image format from the suffix
        print(f"error: {out}: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {out} ({summary})")
    return 0


def _show_invalid(args, path: Path, reasons: list[str]) -> int:
    """Draw what can be read of an invalid scenario file, list every reason, return 1."""
    import textwrap

    from matplotlib.figure import Figure

    count = f"{len(reasons)} reason{'s' if len(reasons) != 1 else ''}"
    print(f"error: {path}: invalid scenario ({count}):", file=sys.stderr)
    for number, reason in enumerate(reasons, start=1):
        print(f"  [{number}] {reason}", file=sys.stderr)
    lines = [
        textwrap.fill(f"[{n}] {r}", width=95, subsequent_indent="     ")
        for n, r in enumerate(reasons, start=1)
    ]
    text = "\n".join(lines)
    n_lines = text.count("\n") + 1
    width, notes_height = 6.5, 0.3 + 0.13 * n_lines
    fig = Figure(figsize=(width, width + notes_height), layout="constrained")
    ax, notes = fig.subplots(2, 1, height_ratios=[width, notes_height])
    notes.axis("off")
    if not _registry(args).sketch_scenario(path, ax, reasons):
        print(f"(no plugin can draw {path}: nothing written)", file=sys.stderr)
        return 1
    # Fit the figure to the map's aspect (the map's axes keep equal units).
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    map_height = min(max(width * abs(y1 - y0) / max(abs(x1 - x0), 1e-12), 2.5), 8.0)
    ax.get_gridspec().set_height_ratios([map_height, notes_height])
    fig.set_size_inches(width, map_height + notes_height + 0.6)
    notes.text(
        0.0,
        1.0,
        text,
        va="top",
        ha="left",
        fontsize=6.5,
        family="monospace",
        transform=notes.transAxes,
    )
    out = Path(args.out) if args.out is not None else Path(f"{path.stem}.png")
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        fig.savefig(out, dpi=150)
    except ValueError as exc:  # unknown image format from the suffix
        print(f"error: {out}: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {out} (what could be drawn; the faulty parts marked in red)")
    return 1


#: Exit status after the reader of the output went away (128 + SIGPIPE, as a shell reports).
EXIT_BROKEN_PIPE = 141
#: Exit status after Ctrl-C (128 + SIGINT).
EXIT_INTERRUPTED = 130


def _silence_stdout() -> None:
    """Point stdout at the null device, so that flushing it at exit raises nothing."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


def main(argv: list[str] | None = None) -> int:
    """Run one command; user errors, a closed output pipe and Ctrl-C end without a traceback."""
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if args.workspace is not None:
            os.environ[WORKSPACE_ENV] = str(args.workspace.resolve())
        try:
            return int(args.handler(args) or 0)
        except ValidationError as exc:
            for reason in exc.reasons:
                print(f"error: {reason}", file=sys.stderr)
            return 1
        except PathbenchError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 1
        finally:
            sys.stdout.flush()  # a closed pipe shows here, while it can still be caught
    except BrokenPipeError:
        _silence_stdout()
        return EXIT_BROKEN_PIPE
    except KeyboardInterrupt:
        try:
            print("interrupted", file=sys.stderr)
        except OSError:
            pass
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
