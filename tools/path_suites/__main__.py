"""``python -m tools.path_suites SUITE [INSTANCE ...] [--out FOLDER]``: build a release."""

from __future__ import annotations

import argparse
import importlib
from pathlib import Path

from pathbench.errors import UnknownNameError

from .common import RECIPES, recipe, record_digests


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tools.path_suites", description=__doc__)
    parser.add_argument("suite", help="the release, by its recipe's name (e.g. pathbench-v3)")
    parser.add_argument("instances", nargs="*", help="instances to (re)compute; default all")
    parser.add_argument(
        "--out", type=Path, default=None, help="folder to write (default: the suite's)"
    )
    parser.add_argument(
        "--digests-only",
        action="store_true",
        help="only record the SHA-256 of the release's files as they are, in digests.json "
        "beside the suite's folder (a release's own build records them too)",
    )
    args = parser.parse_args(argv)
    if args.digests_only:
        print(record_digests(args.suite, args.out.parent if args.out else None))
        return 0
    known = sorted(p.stem for p in RECIPES.glob("*.toml"))
    if args.suite not in known:
        raise SystemExit(f"error: {UnknownNameError('suite recipe', args.suite, known)}")
    builder = importlib.import_module(f"{__package__}.{recipe(args.suite)['builder']}")
    builder.build(args.instances or None, args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
