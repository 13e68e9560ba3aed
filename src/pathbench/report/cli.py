"""The ``pathbench report`` and ``pathbench show`` subcommands.

Matplotlib and the table code are imported when a command runs, not when
the ``pathbench`` parser is built, so ``pathbench list`` stays quick.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

__all__ = ["add_report_arguments", "report_command", "add_show_arguments", "show_command"]


def _alpha(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--alpha: {text!r} is not a number") from None
    if not 0.0 < value < 1.0:
        raise argparse.ArgumentTypeError(f"--alpha: must be between 0 and 1, got {value}")
    return value


def add_report_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``pathbench report RESULTS_DIR [--out DIR] [--baseline LABEL] [--alpha A]
    [--against OLD_DIR ...]``."""
    parser.add_argument(
        "results_dir",
        type=Path,
        metavar="RESULTS_DIR",
        help="a study output folder (holding results.sqlite and study.toml)",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=None,
        metavar="DIR",
        help="where to write report.md, tables/ and figures/ (default: RESULTS_DIR/report)",
    )
    parser.add_argument(
        "--baseline",
        default=None,
        metavar="LABEL",
        help="algorithm label the others are tested against (default: the study's first algorithm)",
    )
    parser.add_argument(
        "--alpha",
        type=_alpha,
        default=0.05,
        metavar="A",
        help="significance level of the tests, Holm-corrected (default: 0.05)",
    )
    parser.add_argument(
        "--against",
        type=Path,
        nargs="+",
        default=[],
        metavar="OLD_DIR",
        help="archived study folders whose runs on the same problems are "
        "merged in (problem definitions must match; a label taken already "
        "is suffixed with @<folder name>)",
    )
    parser.add_argument(
        "--per-problem-figures",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="draw the figures of every problem (default: only up to 12 problems; a larger "
        "study draws each class of problems as small multiples)",
    )


def report_command(args: argparse.Namespace) -> int:
    """Build the report of a study's results folder; 0 on success, 1 when it cannot be
    built or when it lists an error (a hypervolume above its problem's certified bound:
    everything is written all the same)."""
    from ..errors import PathbenchError
    from .build import build_report

    results_dir = Path(args.results_dir)
    if not results_dir.is_dir():
        print(f"error: {results_dir}: no such folder", file=sys.stderr)
        return 1
    try:
        from ..study import load_results
    except ImportError as exc:  # the study package is part of pathbench; this is a broken install
        print(f"error: cannot load results: {exc}", file=sys.stderr)
        return 1
    try:
        results = load_results(results_dir)
    except (PathbenchError, OSError) as exc:
        print(f"error: {results_dir}: cannot load results: {exc}", file=sys.stderr)
        return 1
    against = list(getattr(args, "against", None) or [])
    if against:
        from .merge import merge_results

        archived = []
        for folder in against:
            if not Path(folder).is_dir():
                print(f"error: --against {folder}: no such folder", file=sys.stderr)
                return 1
            try:
                archived.append(load_results(folder))
            except (PathbenchError, OSError) as exc:
                print(f"error: --against {folder}: cannot load results: {exc}", file=sys.stderr)
                return 1
        try:
            results = merge_results(results, archived)
        except PathbenchError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 1
    out = Path(args.out) if args.out is not None else results_dir / "report"
    try:
        report = build_report(
            results,
            out,
            baseline=args.baseline,
            alpha=args.alpha,
            per_problem_figures=getattr(args, "per_problem_figures", None),
        )
    except PathbenchError as exc:  # an unknown baseline label, among others
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {report.path} and {report.html}")
    print(f"  {len(report.tables)} tables (CSV and LaTeX) in {out / 'tables'}")
    print(f"  {len(report.figures)} figures (PNG and SVG) in {out / 'figures'}")
    for note in report.notes:
        print(f"  note: {note}")
    for error in report.errors:  # everything is written; the report holds an error
        print(f"error: {error}", file=sys.stderr)
    return 1 if report.errors else 0


def add_show_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``pathbench show SCENARIO [--out FILE] [--grid]``."""
    parser.add_argument(
        "scenario", metavar="SCENARIO", help="a scenario file or a registered problem name"
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=None,
        metavar="FILE",
        help="image to write, its format from the suffix (default: <name>.png)",
    )
    parser.add_argument("--grid", action="store_true", help="draw the problem's grid too")
    parser.add_argument(
        "--pair",
        type=int,
        default=None,
        metavar="K",
        help="which problem of a file that holds several (0-based)",
    )


def show_command(args: argparse.Namespace) -> int:
    """Draw the map of a scenario or a problem into an image file; 0 on success."""
    from ..abilities import Drawable
    from ..registry import get_registry
    from .figures import scenario_map

    pair = {} if getattr(args, "pair", None) is None else {"pair": args.pair}
    problem = get_registry(getattr(args, "workspace", None)).load_problem(args.scenario, **pair)
    if not isinstance(problem, Drawable):
        print(
            f"error: {args.scenario}: problem {type(problem).__name__} has no map to draw "
            "(no draw method)",
            file=sys.stderr,
        )
        return 1
    name = getattr(problem, "name", "") or Path(args.scenario).stem
    out = Path(args.out) if args.out is not None else Path(f"{Path(name).name}.png")
    fig = scenario_map(problem, grid=args.grid, title=name)
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        fig.savefig(out, dpi=200)
    except ValueError as exc:  # unknown image format from the suffix
        print(f"error: {out}: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {out}")
    return 0
