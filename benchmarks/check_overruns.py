"""Which runs of a study under a seconds budget took longer than their algorithm's promise.

    python benchmarks/check_overruns.py STORE [--allow-other-kinds]

STORE is a study output folder (or its ``results.sqlite``), read through
``pathbench.study.results.load_results``. Every run whose budget is in
seconds is held to ``cpu_time <= budget + stated overrun`` of its algorithm
(``STATED_OVERRUN`` in ``bench_budgets.py``, the figures
``benchmarks/results.md`` records). Listed, one line each: the runs over
that, the runs with no ``cpu_time``, the runs not ``ok``, the runs of an
algorithm with no stated overrun, and (unless ``--allow-other-kinds``) the
runs whose budget is not in seconds. Exits 1 when any run is listed, 0 when
every run kept to its promise; a summary line per algorithm (runs, largest
overrun, the promise) is printed either way.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd
from bench_budgets import STATED_OVERRUN

from pathbench.errors import PathbenchError
from pathbench.study.results import load_results
from pathbench.study.store import STORE_NAME


@dataclass
class Check:
    """The outcome of checking a store: the runs listed, and per algorithm the largest overrun."""

    listed: list[str] = field(default_factory=list)
    runs: dict[str, int] = field(default_factory=dict)
    largest: dict[str, float] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return not self.listed


def _label(row) -> str:
    return f"{row['problem']} / {row['algorithm']} / run {int(row['run'])}"


def check_runs(runs, stated: dict[str, float], other_kinds: bool = False) -> Check:
    """Check the rows of a runs table (a DataFrame with the store's ``runs`` columns)."""
    out = Check()
    for _, row in runs.iterrows():
        name = str(row["algorithm_name"])
        label = _label(row)
        kind = row["budget_kind"]
        if kind != "seconds":
            if not other_kinds:
                value = row["budget_value"]
                shown = "" if value is None or pd.isna(value) else f" {float(value):g}"
                out.listed.append(f"{label}: budget is {kind}{shown}, not seconds")
            continue
        out.runs[name] = out.runs.get(name, 0) + 1
        if row["status"] != "ok":
            out.listed.append(f"{label}: status {row['status']}")
        cpu = row["cpu_time"]
        if cpu is None or (isinstance(cpu, float) and math.isnan(cpu)):
            out.listed.append(f"{label}: no cpu_time")
            continue
        over = float(cpu) - float(row["budget_value"])
        out.largest[name] = max(out.largest.get(name, -math.inf), over)
        promise = stated.get(name)
        if promise is None:
            out.listed.append(f"{label}: no stated overrun for {name}")
        elif over > promise:
            out.listed.append(
                f"{label}: cpu_time {float(cpu):.3f} s is {over:+.3f} s past its "
                f"{float(row['budget_value']):g} s, over the stated {promise:.3f} s"
            )
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("store", help=f"a study output folder or its {STORE_NAME}")
    parser.add_argument(
        "--allow-other-kinds",
        action="store_true",
        help="skip runs whose budget is not in seconds instead of listing them",
    )
    args = parser.parse_args(argv)
    folder = Path(args.store)
    if folder.name == STORE_NAME:
        folder = folder.parent
    try:
        results = load_results(folder)
    except PathbenchError as exc:
        print(f"check_overruns: {exc}", file=sys.stderr)
        return 2
    check = check_runs(results.runs, STATED_OVERRUN, args.allow_other_kinds)
    for line in check.listed:
        print(line)
    for name in sorted(check.runs):
        largest = check.largest.get(name)
        promise = STATED_OVERRUN.get(name)
        print(
            f"{name}: {check.runs[name]} runs, largest overrun "
            + ("—" if largest is None else f"{largest:+.3f} s")
            + ", stated "
            + ("none" if promise is None else f"{promise:.3f} s"),
            file=sys.stderr,
        )
    total = sum(check.runs.values())
    verdict = "every run kept to its stated overrun" if check.ok else f"{len(check.listed)} listed"
    print(f"{total} runs under a seconds budget: {verdict}", file=sys.stderr)
    return 0 if check.ok else 1


if __name__ == "__main__":
    sys.exit(main())
