"""What the framework adds around the algorithms, each against a peer measured in the same run.

    python benchmarks/bench_overheads.py [--quick]

* NSGA-II through the pymoo adapter against the same pymoo algorithm object
  driven by ``pymoo.optimize.minimize`` (paper-exp1, 300 generations,
  population 50, the same seed on both sides), in interleaved pairs whose
  order alternates; the median of the pairs' ratios, target adapter <= 1.02
  x raw pymoo.
* The same two runs counted in instructions (``--instructions``, needs
  valgrind, its headers and a C compiler): both sides in one interpreter
  under callgrind, each run's count between two client requests. Counts do
  not depend on the machine's load, so this ratio is the firm one on a
  shared machine; the CPU-time pairs say the same only on a quiet one.
* The adapter's own per-generation work (its history front), timed inside
  its runs, as a share of the run: a bound on what it adds that does not
  depend on two runs meeting the same load.
* MPSO's archive upkeep: the archive updates of a 300-generation run,
  replayed through ``update_archive`` and through the array-based version it
  replaced (kept here as the peer), and the share of the run they take.
* A study job's overhead: ``execute_job`` minus the run's own wall time,
  and its parts (building the problem the first time and again, the
  history's hypervolumes, the version record).

Times are CPU times of this process (a shared machine delays calls far more
than it slows them), medians of alternating repeats.
"""

from __future__ import annotations

import argparse
import copy
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

import pathbench
from pathbench import Budget
from pathbench.dominance import constrained_non_dominated, crowding_distance, non_dominated

ROOT = Path(__file__).resolve().parents[1]
ADAPTER_TARGET = 1.02


def _cpu(fn) -> float:
    start = time.process_time()
    fn()
    return time.process_time() - start


# -- the pymoo adapter ---------------------------------------------------------------


def adapter_against_pymoo(repeats: int = 9, generations: int = 300) -> dict:
    """CPU seconds of NSGA-II through the adapter and through ``pymoo.optimize.minimize``.

    The same pymoo algorithm, problem and seed (both draw from
    ``default_rng(seed)``, so the two runs make the same evaluations) in
    ``repeats`` interleaved pairs, the order inside a pair alternating
    (adapter first, then raw first) so that a drift of the machine's speed
    does not favour one side. Reported: the medians of each side and their
    ratio, and the median of the pairs' ratios (the headline: each pair
    ran at nearly the same time).
    """
    from pymoo.optimize import minimize

    problem = pathbench.get_registry(ROOT).load_problem("paper-exp1")
    algorithm = pathbench.get_registry(ROOT).load_algorithm("nsga2")
    pymoo_problem = problem.to_pymoo()

    def adapter(seed):
        algorithm.run(problem, seed=seed, budget=Budget(generations=generations))

    def raw(seed):
        pymoo_algorithm = copy.deepcopy(algorithm._pymoo_algorithm(problem))
        minimize(
            pymoo_problem, pymoo_algorithm, ("n_gen", generations), seed=np.random.default_rng(seed)
        )

    adapter(10_000)
    raw(10_000)
    a, r = [], []
    for seed in range(repeats):
        if seed % 2 == 0:
            a.append(_cpu(lambda s=seed: adapter(s)))
            r.append(_cpu(lambda s=seed: raw(s)))
        else:
            r.append(_cpu(lambda s=seed: raw(s)))
            a.append(_cpu(lambda s=seed: adapter(s)))
    pairs = sorted(x / y for x, y in zip(a, r, strict=True))
    return {
        "adapter": statistics.median(a),
        "raw": statistics.median(r),
        "ratio": statistics.median(pairs),
        "ratio_of_medians": statistics.median(a) / statistics.median(r),
        "pair_range": (pairs[0], pairs[-1]),
        "repeats": repeats,
    }


_PHASES = """
import copy, ctypes, sys
import numpy as np
import pathbench
from pathbench import Budget
from pymoo.optimize import minimize
control, root, generations = ctypes.CDLL(sys.argv[1]), sys.argv[2], int(sys.argv[3])
problem = pathbench.get_registry(root).load_problem("paper-exp1")
algorithm = pathbench.get_registry(root).load_algorithm("nsga2")
pymoo_problem = problem.to_pymoo()
algorithm.run(problem, seed=1, budget=Budget(generations=2))  # warm-up of both ways
minimize(pymoo_problem, copy.deepcopy(algorithm._pymoo_algorithm(problem)), ("n_gen", 2),
         seed=np.random.default_rng(1))

def adapter():
    algorithm.run(problem, seed=0, budget=Budget(generations=generations))

def raw():
    pymoo_algorithm = copy.deepcopy(algorithm._pymoo_algorithm(problem))
    minimize(pymoo_problem, pymoo_algorithm, ("n_gen", generations), seed=np.random.default_rng(0))

# A first whole run of each way is left out: the first run in a process costs about 1 %
# more than the ones after it (whichever way it is), which is not the adapter's cost.
phases = [("warm-up", adapter), ("warm-up", raw)] + [("adapter", adapter), ("raw", raw)] * 2
for name, run in phases:
    control.zero()
    run()
    control.dump(name.encode())
"""

_CONTROL = """
#include <valgrind/callgrind.h>
void zero(void) { CALLGRIND_ZERO_STATS; }
void dump(const char *name) { CALLGRIND_DUMP_STATS_AT(name); }
"""


def adapter_instructions(generations: int = 300) -> dict:
    """Instructions of NSGA-II through the adapter and through ``minimize``, under callgrind.

    One interpreter under valgrind's callgrind imports everything, builds
    the problem and warms both ways up (a whole run of each, not counted:
    the first whole run in a process costs about 1 % more, whichever way it
    is), then runs adapter, raw, adapter, raw
    (seed 0 each, so both make the same evaluations), its counters zeroed
    before each run and dumped after it through callgrind's client requests
    (a small C helper compiled here). The counts are the interpreter's,
    pymoo's and the problem's together; the two repeats of a side differ by
    a few parts in ten thousand.
    """
    compiler = shutil.which("cc") or shutil.which("gcc")
    valgrind = shutil.which("valgrind")
    assert compiler is not None and valgrind is not None
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        (folder / "control.c").write_text(_CONTROL)
        library = folder / "control.so"
        subprocess.run(
            [compiler, "-O2", "-shared", "-fPIC", "-o", str(library), str(folder / "control.c")],
            check=True,
        )
        subprocess.run(
            [valgrind, "--tool=callgrind", f"--callgrind-out-file={folder / 'out'}"]
            + [sys.executable, "-c", _PHASES, str(library), str(ROOT), str(generations)],
            capture_output=True,
            text=True,
            env={**os.environ, "PYTHONHASHSEED": "0"},  # the same dict and set orders
            check=True,
        )
        counts: dict[str, list[int]] = {"adapter": [], "raw": []}
        for dump in sorted(folder.glob("out.*"), key=lambda p: int(p.suffix[1:])):
            text = dump.read_text(errors="replace")
            name = re.search(r"^desc: Trigger: Client Request: (\S+)", text, re.M)
            total = re.search(r"^(?:summary|totals): (\d+)", text, re.M)
            if name and total and name.group(1) in counts:
                counts[name.group(1)].append(int(total.group(1)))
    if not all(len(v) == 2 for v in counts.values()):
        raise RuntimeError(f"callgrind gave counts {counts}, expected two runs of each side")
    adapter, raw = statistics.mean(counts["adapter"]), statistics.mean(counts["raw"])
    return {
        "adapter": adapter,
        "raw": raw,
        "ratio": adapter / raw,
        "spread": max(max(v) / min(v) - 1 for v in counts.values()),
        "generations": generations,
    }


def adapter_bookkeeping(repeats: int = 3, generations: int = 300) -> dict:
    """CPU time of the adapter's per-generation record (its history front) within its runs.

    The record is the adapter's own work between pymoo's ask and tell (the
    budget guard adds two calls); its share of the run bounds what the
    adapter adds, without the noise of comparing two separate runs. Timed
    with the front read from pymoo's optimum (the adapter's way where pymoo's
    rule allows it) and, alternating, with the general gathering of every
    member (the way before, and the adapter's way for other algorithms).
    """
    problem = pathbench.get_registry(ROOT).load_problem("paper-exp1")
    algorithm = pathbench.get_registry(ROOT).load_algorithm("nsga2")
    base: Any = next(c for c in type(algorithm).__mro__ if c.__name__ == "PymooAlgorithm")
    module: Any = sys.modules[base.__module__]
    original, quick = base._record, module._front_from_optimum
    spent = [0.0]

    def timed(self, *args, **kwargs):
        start = time.process_time()
        try:
            return original(self, *args, **kwargs)
        finally:
            spent[0] += time.process_time() - start

    out: dict[str, dict[str, list[float]]] = {
        way: {"share": [], "per_generation": []} for way in ("optimum", "general")
    }
    base._record = timed
    try:
        for seed in range(repeats):
            for way in ("optimum", "general") if seed % 2 == 0 else ("general", "optimum"):
                module._front_from_optimum = quick if way == "optimum" else (lambda *a: None)
                spent[0] = 0.0
                total = _cpu(
                    lambda s=seed: algorithm.run(
                        problem, seed=s, budget=Budget(generations=generations)
                    )
                )
                out[way]["share"].append(spent[0] / total)
                out[way]["per_generation"].append(spent[0] / generations)
    finally:
        base._record = original
        module._front_from_optimum = quick
    result = {way: {k: statistics.median(v) for k, v in d.items()} for way, d in out.items()}
    return {**result["optimum"], "general": result["general"], "repeats": repeats}


# -- MPSO's archive upkeep --------------------------------------------------------------


def _array_update(archive_module, old, X, F, cr, *, capacity, constrained, truncation="iterative"):
    """The archive update as first written, on arrays (the peer)."""
    if len(F) == 0:
        return old
    X = np.concatenate([old.X, X])
    F = np.concatenate([old.F, F])
    cr = np.concatenate([old.cr, cr])
    keep = np.flatnonzero(constrained_non_dominated(F, cr) if constrained else non_dominated(F))
    keep = keep[archive_module.drop_duplicates(F[keep])]
    keep = keep[archive_module.truncate(F[keep], capacity, truncation)]
    Fk = F[keep]
    return archive_module.Archive(
        X[keep], Fk, cr[keep], crowding_distance(Fk) if len(Fk) else np.empty(0)
    )


def archive_upkeep(repeats: int = 5) -> dict:
    registry = pathbench.get_registry(ROOT)
    problem = registry.load_problem("paper-exp1")
    mpso = registry.load_algorithm("mpso")
    package = sys.modules[type(mpso).__module__.rpartition(".")[0]]
    swarm, archive = package.swarm, package.archive
    calls = []
    original = swarm.update_archive

    def recording(*args, **kwargs):
        calls.append((args, kwargs))
        return original(*args, **kwargs)

    swarm.update_archive = recording
    try:
        run = mpso.run(problem, seed=0, budget=Budget(generations=300))
    finally:
        swarm.update_archive = original
    run_seconds = statistics.median(
        _cpu(lambda: mpso.run(problem, seed=0, budget=Budget(generations=300)))
        for _ in range(repeats)
    )

    def replay(update):
        for args, kwargs in calls:
            update(*args, **kwargs)

    new, old = [], []
    for _ in range(repeats):
        new.append(_cpu(lambda: replay(archive.update_archive)))
        old.append(_cpu(lambda: replay(lambda *a, **k: _array_update(archive, *a, **k))))
    new_s, old_s = statistics.median(new), statistics.median(old)
    return {
        "calls": len(calls),
        "new": new_s,
        "old": old_s,
        "ratio": old_s / new_s,
        "run": run_seconds,
        "share": new_s / run_seconds,
        "generations": run.n_generations,
    }


# -- per-job overhead ---------------------------------------------------------------------


def job_overhead(repeats: int = 5) -> dict:
    from pathbench.study import jobs as J
    from pathbench.study.spec import load_study

    spec = load_study(ROOT / "studies" / "paper.toml")
    job = next(j for j in J.make_jobs(spec, workspace=str(ROOT)) if j.algorithm == "mpso")
    registry = pathbench.get_registry(ROOT)
    pp = sys.modules[type(registry.load_problem("paper-exp1")).__module__.rpartition(".")[0]]
    gridcache = pp.gridcache

    def build():
        return registry.load_problem(job.problem_name, **job.problem_overrides)

    def build_fresh():
        gridcache.clear()
        return build()

    problem = build()
    result = registry.load_algorithm(job.algorithm_name, **job.algorithm_params).run(
        problem, seed=job.seed, budget=Budget(**job.budget) if job.budget else None
    )
    ref = np.asarray(job.hv_ref, dtype=float)

    def each_generation():
        from pathbench import indicators

        for gen in result.history:
            F = np.asarray(gen.F, dtype=float).reshape(-1, 2)
            indicators.hypervolume(F[np.all(np.isfinite(F), axis=1)], ref)

    parts = {
        "build the problem (grid computed)": build_fresh,
        "build the problem (grid cached)": build,
        "history hypervolumes (once per distinct front)": lambda: J.history_records(
            result.history, ref
        ),
        "history hypervolumes (one per generation, before)": each_generation,
        "version record": J.versions,
    }
    times = {
        name: statistics.median(_cpu(fn) for _ in range(repeats * 4)) for name, fn in parts.items()
    }
    overhead = []
    for _ in range(repeats):
        start = time.perf_counter()  # wall time here, as the run's own is
        outcome = J.execute_job(job)
        overhead.append(time.perf_counter() - start - outcome.wall_time)
    times["execute_job's wall time minus the run's (wall)"] = statistics.median(overhead)
    return {"parts": times, "generations": len(result.history)}


# -- report ------------------------------------------------------------------------------


def measure(quick: bool = False) -> dict:
    repeats = 3 if quick else 5
    return {
        "adapter": adapter_against_pymoo(5 if quick else 9, 100 if quick else 300),
        "bookkeeping": adapter_bookkeeping(2 if quick else 3, 100 if quick else 300),
        "upkeep": archive_upkeep(repeats),
        "job": job_overhead(repeats),
        "load": os.getloadavg(),
    }


def markdown(result: dict) -> str:
    a, u, j = result["adapter"], result["upkeep"], result["job"]
    nan = {"per_generation": float("nan"), "share": float("nan")}
    b = result.get("bookkeeping", {**nan, "general": nan})
    g = b["general"]
    met = "met" if a["ratio"] <= ADAPTER_TARGET else "not met"
    load = "{:.2f} {:.2f} {:.2f}".format(*result["load"])
    lines = [
        f"CPU times, medians; load average at the end (1, 5, 15 min): {load}.",
        "",
        "| measured | time | peer | ratio |",
        "|---|---:|---:|---:|",
        f"| NSGA-II run through the adapter (paper-exp1, population 50) against "
        f"`pymoo.optimize.minimize`, {a['repeats']} interleaved pairs | {a['adapter']:.3f} s | "
        f"{a['raw']:.3f} s | **{a['ratio']:.3f}** median of the pairs' ratios (range "
        f"{a['pair_range'][0]:.3f} to {a['pair_range'][1]:.3f}; ratio of the medians "
        f"{a['ratio_of_medians']:.3f}; target <= {ADAPTER_TARGET}: {met}) |",
        f"| the adapter's per-generation record (history front) inside its runs, front read "
        f"from pymoo's optimum, against the general gathering | {b['per_generation'] * 1e6:.0f} "
        f"us per generation | {g['per_generation'] * 1e6:.0f} us | **{100 * b['share']:.1f} %** "
        f"of the run's CPU time (general: {100 * g['share']:.1f} %) |",
        f"| MPSO archive upkeep, {u['calls']} updates of a {u['generations']}-generation run, "
        f"against the array version | {u['new'] * 1e3:.1f} ms | {u['old'] * 1e3:.1f} ms | "
        f"**{u['ratio']:.2f}x** faster; {100 * u['share']:.0f} % of the run |",
        "",
        f"A study job (paper-exp1, MPSO, {j['generations']} generations):",
        "",
        "| part | time |",
        "|---|---:|",
    ]
    lines += [f"| {name} | {seconds * 1e3:.2f} ms |" for name, seconds in j["parts"].items()]
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument(
        "--instructions",
        action="store_true",
        help="only the adapter against raw pymoo, counted in instructions (needs valgrind)",
    )
    parser.add_argument("--generations", type=int, default=300, help="with --instructions")
    args = parser.parse_args(argv)
    if args.instructions:
        if shutil.which("valgrind") is None:
            print(
                "--instructions needs valgrind (Debian: apt-get install valgrind)", file=sys.stderr
            )
            return 2
        r = adapter_instructions(args.generations)
        met = "met" if r["ratio"] <= ADAPTER_TARGET else "not met"
        print(
            f"| NSGA-II through the adapter against `pymoo.optimize.minimize` (paper-exp1, "
            f"{r['generations']} generations of 50), instructions under callgrind, mean of 2 "
            f"runs each | {r['adapter'] / 1e9:.3f} G | {r['raw'] / 1e9:.3f} G | "
            f"**{r['ratio']:.4f}** (repeats within {100 * r['spread']:.3f} %; target <= "
            f"{ADAPTER_TARGET}: {met}) |"
        )
        return 0
    print(markdown(measure(args.quick)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
