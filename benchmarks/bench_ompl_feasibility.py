"""Whether the OMPL planners return exact-feasible fronts, run by run, at their default budget.

A run counts as exact-feasible when its front is non-empty and every point
of it is feasible by the problem's own evaluation; the run must also keep
to its budget (``info["checks"]`` plus the evaluations at most E). The
problems: every problem of ``studies/maps.toml`` (the paper's two scenarios
in both encodings, the sample maps, the lines variants), and with
``--suite`` the map instances of the suite ``pathbench-v2`` in each of their
encodings. The table gives, per problem and planner, the exact-feasible runs
over the runs, with the load of the machine (``uptime``) beside it.

    python benchmarks/bench_ompl_feasibility.py [--seeds 3] [--caps 8] [--evaluations E]
        [--suite] [--only NAME ...] [--planners NAME ...] [--jobs 2]
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import pickle
import subprocess
import sys
import time
import tomllib
from pathlib import Path

from bench_ompl import PLANNERS  # the six planners, as bench_ompl.py runs them

ROOT = Path(__file__).resolve().parents[1]
SUITE = "pathbench-v2"


def problems(suite: bool) -> dict[str, tuple[str, dict]]:
    """``{label: (scenario file, overrides)}``: the maps study's problems, and the suite's maps."""
    study = ROOT / "studies" / "maps.toml"
    data = tomllib.loads(study.read_text(encoding="utf-8"))
    out = {}
    for label, entry in data["problems"].items():
        overrides = {k: v for k, v in entry.items() if k not in ("file", "hv_ref")}
        out[label] = (str((study.parent / entry["file"]).resolve()), overrides)
    if suite:
        registry = _registry()
        for member in registry.suite(SUITE).members(classes=["maps"]):
            overrides = dict(member["overrides"])
            overrides.setdefault("encoding", member["encoding"])
            entry = (str(Path(member["scenario"]).resolve()), overrides)
            # A member the study has already (the same file and overrides) is run once.
            same = [label for label, seen in out.items() if seen == entry]
            if same:
                out[f"{same[0]} = {member['label']}"] = out.pop(same[0])
            else:
                out[member["label"]] = entry
    return out


_REGISTRY = None


def _registry():
    """The plugins of this script's checkout alone (not the installed package's entry points),
    so that a copy of another version of the checkout runs its own planners."""
    global _REGISTRY
    if _REGISTRY is None:
        from pathbench.registry import discover

        _REGISTRY = discover(ROOT, entry_points=False)
    return _REGISTRY


def _run(task) -> tuple[str, str, int, bool, str]:
    """One run in a forked child of the pool's worker, so that a run that crashes its
    process is a failed run in the table, not a pool waiting for it forever."""
    label, _, _, planner, seed, _, _ = task
    reader, writer = os.pipe()
    pid = os.fork()
    if pid == 0:
        try:
            os.close(reader)
            try:
                outcome = _run_here(task)
            except Exception as exc:  # the table says what went wrong
                outcome = (label, planner, seed, False, f"{type(exc).__name__}: {exc}")
            with os.fdopen(writer, "wb") as out:
                pickle.dump(outcome, out)
        finally:
            os._exit(0)
    os.close(writer)
    with os.fdopen(reader, "rb") as source:
        data = source.read()
    _, status = os.waitpid(pid, 0)
    if not data:
        return label, planner, seed, False, f"the run's process died (wait status {status})"
    return pickle.loads(data)


def _run_here(task) -> tuple[str, str, int, bool, str]:
    """One run: ``(label, planner, seed, exact-feasible, note)``."""
    import numpy as np

    from pathbench import Budget

    label, scenario, overrides, planner, seed, caps, evaluations = task
    registry = _registry()
    problem = registry.load_problem(scenario, **overrides)
    algorithm = registry.load_algorithm(planner, caps=caps)
    start = time.perf_counter()
    if evaluations is None:  # the planner's default budget on this problem
        evaluations = int(algorithm.default_budget(problem).evaluations)
    result = algorithm.run(problem, seed=seed, budget=Budget(evaluations=evaluations))
    seconds = time.perf_counter() - start
    checks = int(result.info.get("checks", 0))
    within = checks + result.n_evals <= evaluations
    feasible = len(result.F) > 0 and bool(np.all(problem.evaluate(result.X).feasible))
    crashed = sum("OMPL crashed" in str(s["status"]) for s in result.info["solves"])
    note = f"E {evaluations}, {len(result.F)} pts, {checks} checks, {seconds:.1f} s"
    if crashed:
        note += f", {crashed} solves crashed inside OMPL"
    if not within:
        note += f", OVER BUDGET ({checks} + {result.n_evals})"
    return label, planner, seed, feasible and within, note


def _uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "load average " + " ".join(f"{v:.2f}" for v in os.getloadavg())


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--caps", type=int, default=8)
    parser.add_argument(
        "--evaluations", type=int, default=None, help="default: each problem's default budget"
    )
    parser.add_argument("--suite", action="store_true", help=f"add {SUITE}'s map instances")
    parser.add_argument("--only", nargs="*", help="problem labels to run (default: all)")
    parser.add_argument("--planners", nargs="*", default=list(PLANNERS))
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--verbose", action="store_true", help="one line per run on stderr")
    args = parser.parse_args(argv)
    chosen = problems(args.suite)
    if args.only:
        chosen = {k: v for k, v in chosen.items() if set(k.split(" = ")) & set(args.only)}
    tasks = [
        (label, scenario, overrides, planner, seed, args.caps, args.evaluations)
        for label, (scenario, overrides) in chosen.items()
        for planner in args.planners
        for seed in range(args.seeds)
    ]
    before = _uptime()
    start = time.perf_counter()
    cells: dict[tuple[str, str], list[bool]] = {}
    with multiprocessing.get_context("spawn").Pool(args.jobs) as pool:
        for label, planner, seed, ok, note in pool.imap_unordered(_run, tasks):
            cells.setdefault((label, planner), []).append(ok)
            if args.verbose:
                print(
                    f"{label} {planner} seed {seed}: {'ok' if ok else 'FAIL'} ({note})",
                    file=sys.stderr,
                    flush=True,
                )
    wall = time.perf_counter() - start
    short = [p.removeprefix("ompl-") for p in args.planners]
    lines = [
        f"Exact-feasible runs / runs, Budget(evaluations={args.evaluations or 'the default'}), "
        f"caps={args.caps}, "
        f"seeds 0..{args.seeds - 1}",
        "",
        "| problem | " + " | ".join(short) + " |",
        "|---|" + "---:|" * len(short),
    ]
    total = [0, 0]
    for label in chosen:
        row = []
        for planner in args.planners:
            runs = cells.get((label, planner), [])
            total[0] += sum(runs)
            total[1] += len(runs)
            mark = "" if all(runs) else " **"
            row.append(f"{sum(runs)}/{len(runs)}{mark}")
        lines.append(f"| {label} | " + " | ".join(row) + " |")
    lines += [
        "",
        f"All: {total[0]}/{total[1]} runs exact-feasible; {wall:.0f} s with {args.jobs} processes.",
        f"`uptime` before: {before}",
        f"`uptime` after: {_uptime()}",
    ]
    print("\n".join(lines))


if __name__ == "__main__":
    main()
