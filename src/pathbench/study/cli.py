"""The ``pathbench run`` command: arguments and what it does with them."""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from pathlib import Path

from ..errors import PathbenchError, ValidationError

__all__ = ["add_run_arguments", "run_command"]


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def _executor_name(text: str) -> str:
    """A name of :data:`pathbench.study.executors.EXECUTORS`, else an error with the closest."""
    from .executors import executor_factory

    try:
        executor_factory(text)
    except PathbenchError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def _executor_names() -> list[str]:
    from .executors import EXECUTORS

    return list(EXECUTORS)


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a positive number of seconds, got {text}")
    return value


def add_run_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the arguments of ``pathbench run`` to ``parser``."""
    parser.add_argument("study", metavar="STUDY", help="the study file (TOML)")
    parser.add_argument(
        "--out", metavar="DIR", help="output folder (default: results/<study name>)"
    )
    parser.add_argument(
        "--workers", type=_positive_int, metavar="N", help="worker processes (default: all cores)"
    )
    parser.add_argument(
        "--runs", type=_positive_int, metavar="K", help="number of runs, overriding the study's"
    )
    parser.add_argument(
        "--executor",
        type=_executor_name,
        default="local",
        metavar="{" + ",".join(_executor_names()) + "}",
        help="local process pool (default) or Dask distributed",
    )
    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="Dask scheduler address (default: a new local cluster)",
    )
    parser.add_argument(
        "--timeout",
        type=_positive_float,
        metavar="SECONDS",
        help="per-run time limit, overriding the study's",
    )
    parser.add_argument(
        "--fresh",
        action="store_true",
        help="move earlier results aside into DIR/previous-<time>/ and start anew",
    )
    parser.add_argument(
        "--retry-failed",
        action="store_true",
        help="run again the runs recorded as failed or timed out",
    )
    # SUPPRESS: when not given here, a --workspace given before the command stands.
    parser.add_argument(
        "--workspace",
        metavar="DIR",
        type=Path,
        default=argparse.SUPPRESS,
        help="workspace root whose problems/ and algorithms/ hold plugins",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def _last_line(text: str | None) -> str:
    lines = [line for line in (text or "").strip().splitlines() if line.strip()]
    return lines[-1].strip() if lines else ""


def _raise_terminated(signum, frame):
    from .runner import Terminated

    raise Terminated()


def run_command(args: argparse.Namespace, *, stream=None) -> int:
    """Run the study.

    Exit code: 0 when every run succeeded, 1 when any did not or when the
    store or the executor failed, 2 on bad input, 130 on Ctrl-C and 143 on
    SIGTERM (both keep every finished run).
    """
    out = stream if stream is not None else sys.stderr
    if args.scheduler and args.executor != "dask":
        print("pathbench run: --scheduler needs --executor dask", file=out)
        return 2
    # SIGTERM stops the runner as Ctrl-C does: finished runs kept, workers stopped.
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _raise_terminated) if main else None
    try:
        return _run_command(args, out)
    finally:
        if main and previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _run_command(args: argparse.Namespace, out) -> int:
    from .executors import InfrastructureError
    from .runner import Terminated, run_study
    from .store import StoreBusy, StoreError

    try:
        result = run_study(
            args.study,
            out=args.out,
            workers=args.workers,
            runs=args.runs,
            executor=args.executor,
            scheduler=args.scheduler,
            timeout=args.timeout,
            fresh=args.fresh,
            retry_failed=getattr(args, "retry_failed", False),
            workspace=getattr(args, "workspace", None),
            quiet=args.quiet,
        )
    except ValidationError as exc:
        print(f"pathbench run: {args.study} is not a valid study:", file=out)
        for reason in exc.reasons:
            print(f"  {reason}", file=out)
        return 2
    except (StoreError, StoreBusy, InfrastructureError) as exc:
        print(f"pathbench run: {exc}", file=out)
        return 1
    except PathbenchError as exc:
        print(f"pathbench run: {exc}", file=out)
        return 2
    except Terminated:
        print("pathbench run: terminated", file=out)
        return 143
    except KeyboardInterrupt:
        print("pathbench run: interrupted", file=out)
        return 130

    counts = result.counts
    recorded = sum(counts.values())
    if result.moved_aside is not None:
        print(f"earlier results moved to {result.moved_aside}", file=out)
    print(
        f"{result.spec.name}: {recorded} of {result.total} runs recorded "
        f"({counts.get('ok', 0)} ok, {counts.get('failed', 0)} failed, "
        f"{counts.get('timeout', 0)} timed out); {result.done} run now in "
        f"{result.wall_time:.1f} s, {result.skipped} already done",
        file=out,
    )
    for problem, algorithm, run, status, error in result.problems[:10]:
        print(f"  {status}: {problem}/{algorithm}/run {run}: {_last_line(error)}", file=out)
    if len(result.problems) > 10:
        print(f"  … and {len(result.problems) - 10} more", file=out)
    if result.interrupted:
        print(
            f"{'terminated' if result.terminated else 'interrupted'}: the finished runs are "
            f"kept in {result.out_dir}; the same command resumes",
            file=out,
        )
        return 143 if result.terminated else 130
    print(f"results in {result.out_dir}", file=out)
    if result.unsuccessful:
        print(
            "some runs did not succeed (see above); rerun with --retry-failed to try them again",
            file=out,
        )
        return 1
    print(f"next: pathbench report {result.out_dir}", file=out)
    return 0
