"""The ``pathbench`` command: list, validate, run, report, show."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from .errors import PathbenchError, ValidationError
from .registry import WORKSPACE_ENV, get_registry


def _registry(args):
    return get_registry(getattr(args, "workspace", None))


def list_command(args) -> int:
    registry = _registry(args)
    sections = [("problems", "problem"), ("algorithms", "algorithm")]
    for title, kind in sections:
        entries = registry.entries(kind)
        print(f"{title}:")
        if not entries:
            print("  (none found)")
        width = max((len(e.name) for e in entries), default=0)
        for entry in entries:
            print(f"  {entry.name:<{width}}  {entry.description}")
    try:
        from .indicators import INDICATORS
    except ImportError:
        INDICATORS = {}
    if INDICATORS:
        print("indicators:")
        width = max(len(n) for n in INDICATORS)
        for name, info in INDICATORS.items():
            print(f"  {name:<{width}}  {getattr(info, 'description', '')}")
    if registry.workspace is None:
        print(
            f"(no workspace found: run inside a folder whose pyproject.toml has [tool.pathbench], "
            f"or set {WORKSPACE_ENV})",
            file=sys.stderr,
        )
    return 0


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
        else:
            pair = {} if args.pair is None else {"pair": args.pair}
            problem = registry.read_scenario(path, **pair)
            print(f"{path}: valid scenario {problem.name!r}")
    except ValidationError as exc:
        if getattr(exc, "valid_summary", None):  # a valid file that is no problem by itself
            print(f"{path}: {exc.valid_summary}")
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
    parser.add_argument(
        "--workspace",
        type=Path,
        default=None,
        help=f"workspace root with problems/ and algorithms/ (default: found from the current "
        f"folder, or ${WORKSPACE_ENV})",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("list", help="problems, algorithms and indicators, one line each")
    p.set_defaults(handler=list_command)

    p = sub.add_parser("validate", help="check a scenario or a study file")
    p.add_argument("file", help="a scenario or study TOML file, or a map (.map, .yaml, .scen)")
    p.add_argument("--pair", type=int, default=None, metavar="K",
                   help="the start/goal pair of a .scen file (0-based)")
    p.set_defaults(handler=validate_command)

    from .report import cli as report_cli
    from .study import cli as study_cli

    p = sub.add_parser("run", help="run a study (parallel, resumable)")
    study_cli.add_run_arguments(p)
    p.set_defaults(handler=study_cli.run_command)

    p = sub.add_parser("report", help="tables and figures of a study's results")
    report_cli.add_report_arguments(p)
    p.set_defaults(handler=report_cli.report_command)

    p = sub.add_parser("show", help="draw the map of a scenario file or a registered problem")
    report_cli.add_show_arguments(p)
    p.set_defaults(handler=report_cli.show_command)
    return parser


def main(argv: list[str] | None = None) -> int:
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
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
