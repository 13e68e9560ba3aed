"""What a study spends per job beyond its runs: a study of one-generation MPSO runs.

    python benchmarks/bench_jobs.py [--jobs 120] [--repeats 3]

* In one process, ``execute_job`` on 120 one-generation MPSO jobs on paper-exp1,
  minus each run's own recorded CPU time, with the worker's problem cache (the
  problem built once per definition) and, as the peer in the same run, with the
  cache emptied before every job (every job builds its problem, as before the
  cache). CPU time of this process; median of alternating repeats.
* The same jobs as a study with ``--workers 1``: the marginal wall time per job
  beyond the runs' recorded wall time, ``(T(n) - T(1) - (W(n) - W(1))) / (n - 1)``,
  so the worker's start-up is left out (its worker is a grandchild of this
  process, so its CPU time cannot be read here; on a loaded machine this figure
  is noisy). Target: at most 2 ms a job.

The load average (``uptime``) is printed before and after.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

STUDY = """
name = "jobs"
runs = {runs}
seed = 1
budget = {{ generations = 1 }}
[problems.exp1]
name = "paper-exp1"
[algorithms.mpso]
[indicators.hv]
ref = [200.0, 2.0]
"""


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def in_process(n: int, repeats: int) -> dict[str, float]:
    from pathbench.study import jobs as J
    from pathbench.study.spec import load_study

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "study.toml"
        path.write_text(STUDY.format(runs=n))
        spec = load_study(path, workspace=ROOT)
        work = J.make_jobs(spec, workspace=str(ROOT))
    J.execute_job(work[0])  # plugins imported, kernels loaded

    def per_job(cached: bool) -> float:
        J._PROBLEMS.clear()
        spent = 0.0
        for job in work:
            if not cached:
                J._PROBLEMS.clear()
            start = time.process_time()
            outcome = J.execute_job(job)
            spent += time.process_time() - start - outcome.cpu_time
        return spent / len(work)

    cached, fresh = [], []
    for _ in range(repeats):
        cached.append(per_job(True))
        fresh.append(per_job(False))
    return {"cached": statistics.median(cached), "fresh": statistics.median(fresh)}


def as_study(n: int) -> float:
    from pathbench.study import load_results, run_study

    def one(runs: int) -> tuple[float, float]:
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "study.toml"
            path.write_text(STUDY.format(runs=runs))
            start = time.perf_counter()
            run_study(path, out=Path(tmp) / "out", workers=1, workspace=ROOT, quiet=True)
            total = time.perf_counter() - start
            walls = float(load_results(Path(tmp) / "out").runs["wall_time"].sum())
        return total, walls

    one(1)  # the runner's own imports, paid once
    t1, c1 = one(1)
    tn, cn = one(n)
    return (tn - t1 - (cn - c1)) / (n - 1)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=120)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    print(f"load average before: {load()}")
    inner = in_process(args.jobs, args.repeats)
    print(
        f"execute_job beyond the run, CPU per job ({args.jobs} one-generation MPSO jobs, "
        f"paper-exp1): {1e3 * inner['cached']:.2f} ms with the problem cache, "
        f"{1e3 * inner['fresh']:.2f} ms building every problem "
        f"(ratio {inner['cached'] / inner['fresh']:.2f})"
    )
    study = as_study(args.jobs)
    print(
        f"a study with --workers 1, wall per job beyond the runs (start-up left out): "
        f"{1e3 * study:.2f} ms (target <= 2 ms)"
    )
    print(f"load average after: {load()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
