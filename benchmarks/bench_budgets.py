"""How far each algorithm overruns a seconds budget: the largest overrun per algorithm.

    python benchmarks/bench_budgets.py [--quick] [--all] [--seconds 0.5 ...]
                                       [--algorithms mpso nsga2 ...] [--seeds N]

Every registered algorithm (or those named) runs under ``Budget(seconds=S)``
on members of the suite pathbench-v3 (by default paper-exp1 and maps-1, in
both encodings; ``--all`` takes every member of the classes "paper" and
"maps"), for each S and seed (a deterministic algorithm, one seed). A run
may overrun S by its last generation or step, which is not cut short; the
table gives, per algorithm, over all its runs:

* the largest overrun, ``cpu_time - S`` (seconds), and the largest ratio
  ``cpu_time / S``;
* the largest step (the CPU seconds of one generation, from the history),
  which bounds the overrun of an algorithm that checks its budget each step;
* how many generations started once S was spent (0 for an algorithm that
  honours the budget);
* the stated overrun (:data:`STATED_OVERRUN`, the promise that
  ``benchmarks/results.md`` records and ``check_overruns.py`` holds a study's
  runs to) and whether every run kept to it.

An algorithm that does not apply to a member (the lattice on the waypoints
encoding) is counted under "not applicable", not as a failure.

CPU seconds are the run's own clock (``RunResult.cpu_time``: this process's
CPU from the start of the run and that of the child processes it waited for),
so the machine's load changes them little; ``uptime`` is printed before and
after.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from collections import defaultdict
from dataclasses import dataclass, field

import pathbench
from pathbench import Budget

#: The most a run under ``Budget(seconds=S)`` may take past S, in CPU seconds, per
#: registry name: the promise, measured by this benchmark on every member of the
#: classes "paper" and "maps" of pathbench-v3 at S = 0.5 and 0.25 (see
#: benchmarks/results.md). Population algorithms stop between generations (a few
#: milliseconds each on these problems); the OMPL planners and the lattice read the
#: clock inside their steps too. danger-sweep's step is one cap's search, which on the
#: raster maps in the waypoints encoding is not cut (up to 0.12 s here), followed by
#: the encoding and evaluation of the pass it ends (up to 0.04 s): 0.2 s. AORRTC's
#: solves run in a forked child, whose start and exit are on the run's clock but
#: outside the planner's own (not measured apart): 0.2 s,
#: after one run of the suite study's 301 (+0.161 s) passed 0.1 s.
STATED_OVERRUN: dict[str, float] = {
    "cmopso": 0.1,
    "danger-sweep": 0.2,
    "gde3": 0.1,
    "lattice": 0.1,
    "mopso-cd": 0.1,
    "mpso": 0.1,
    "nsga2": 0.1,
    "ompl-aorrtc": 0.2,
    "ompl-bitstar": 0.1,
    "ompl-fmt": 0.1,
    "ompl-informed-rrtstar": 0.1,
    "ompl-rrtconnect": 0.1,
    "ompl-rrtstar": 0.1,
    "rvea": 0.1,
    "sms-emoa": 0.1,
    "spea2": 0.1,
    "wmpso": 0.1,
}

SUITE = "pathbench-v3"
CLASSES = ("paper", "maps")
DEFAULT_MEMBERS = ("paper-exp1.lines", "paper-exp1.waypoints", "maps-1.lines", "maps-1.waypoints")


def _uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "load average " + " ".join(f"{v:.2f}" for v in os.getloadavg())


def members(registry, every: bool) -> list[dict]:
    """The suite members to run on: the default few, or every member of CLASSES."""
    found = [m for m in registry.suite(SUITE).members() if m["class"] in CLASSES]
    if every:
        return found
    chosen = [m for m in found if m["label"] in DEFAULT_MEMBERS]
    missing = set(DEFAULT_MEMBERS) - {m["label"] for m in chosen}
    if missing:
        raise SystemExit(f"{SUITE} has no member {sorted(missing)}; try --all")
    return chosen


@dataclass
class Overruns:
    """What the runs of one algorithm spent against their budgets."""

    runs: int = 0
    overrun: float = float("-inf")
    ratio: float = 0.0
    step: float = 0.0
    late_starts: int = 0
    worst: str = ""
    failures: list[str] = field(default_factory=list)
    not_applicable: int = 0

    def add(self, label: str, seconds: float, result) -> None:
        self.runs += 1
        over = result.cpu_time - seconds
        if over > self.overrun:
            self.overrun, self.worst = over, label
        self.ratio = max(self.ratio, result.cpu_time / seconds)
        ends = [0.0] + [float(g.cpu_time) for g in result.history]
        self.step = max(self.step, max(b - a for a, b in zip(ends, ends[1:], strict=False)))
        # A generation starts where the one before it ends; the first starts at 0.
        self.late_starts += sum(1 for start in ends[1:-1] if start >= seconds)


def measure(names, problems, budgets, n_seeds, progress) -> dict[str, Overruns]:
    registry = pathbench.get_registry()
    out: dict[str, Overruns] = defaultdict(Overruns)
    for member in problems:
        problem = pathbench.load_problem(str(member["scenario"]), **member["overrides"])
        for name in names:
            algorithm = registry.load_algorithm(name)
            seeds = range(1 if algorithm.deterministic else n_seeds)
            for seconds in budgets:
                for seed in seeds:
                    label = f"{member['label']}, S = {seconds:g}, seed {seed}"
                    try:
                        result = algorithm.run(problem, seed=seed, budget=Budget(seconds=seconds))
                    except pathbench.ValidationError:  # the algorithm refuses this problem
                        out[name].not_applicable += 1
                        continue
                    except Exception as exc:  # recorded, and the others go on
                        out[name].failures.append(f"{label}: {type(exc).__name__}: {exc}")
                        continue
                    out[name].add(label, seconds, result)
                    progress(
                        f"{name:24s} {label:44s} cpu {result.cpu_time:7.3f} s  "
                        f"{len(result.history):5d} generations"
                    )
    return dict(out)


def markdown(result: dict[str, Overruns], problems, budgets, n_seeds, before, after) -> str:
    labels = ", ".join(m["label"] for m in problems)
    lines = [
        f"Budget(seconds=S) for S in {', '.join(f'{s:g}' for s in budgets)} on {labels} "
        f"({SUITE}); {n_seeds} seed(s), one for a deterministic algorithm",
        "",
        "| algorithm | runs | largest overrun | stated overrun | kept | largest cpu / S "
        "| largest step | steps started past S | not applicable | worst run |",
        "|---|---:|---:|---:|---|---:|---:|---:|---:|---|",
    ]
    for name, r in sorted(result.items()):
        stated = STATED_OVERRUN.get(name)
        promise = "none stated" if stated is None else f"{stated:.3f} s"
        if not r.runs:
            lines.append(
                f"| {name} | 0 | — | {promise} | — | — | — | — | {r.not_applicable} "
                f"| {len(r.failures)} failed |"
            )
            continue
        kept = "—" if stated is None else ("yes" if r.overrun <= stated else "**no**")
        lines.append(
            f"| {name} | {r.runs} | {r.overrun:+.3f} s | {promise} | {kept} | {r.ratio:.2f} "
            f"| {r.step:.3f} s | {r.late_starts} | {r.not_applicable} | {r.worst} |"
        )
    failures = [f for r in result.values() for f in r.failures]
    if failures:
        lines += ["", "Failed runs:", *(f"- {f}" for f in failures)]
    lines += ["", f"`uptime` before: {before}", f"`uptime` after: {after}"]
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="paper-exp1 only, one seed")
    parser.add_argument("--all", action="store_true", help=f"every member of {CLASSES}")
    parser.add_argument("--seconds", type=float, nargs="+", default=[0.5])
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--algorithms", nargs="+", help="registry names (default: all)")
    args = parser.parse_args(argv)
    registry = pathbench.get_registry()
    names = args.algorithms or registry.names("algorithm")
    problems = members(registry, args.all)
    if args.quick:
        problems = [m for m in problems if m["label"].startswith("paper-exp1.")]
    n_seeds = 1 if args.quick else args.seeds
    before = _uptime()
    print(before, file=sys.stderr, flush=True)
    result = measure(
        names, problems, args.seconds, n_seeds, lambda line: print(line, file=sys.stderr)
    )
    print(markdown(result, problems, args.seconds, n_seeds, before, _uptime()))


if __name__ == "__main__":
    main()
