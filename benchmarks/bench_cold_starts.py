"""Cold starts on the sample maps: how often MPSO and NSGA-II find a feasible path at all.

Each run is one algorithm (``init = "random"``, the default) at its default
budget (``algorithm.default_budget(problem)``: MPSO's ``default_generations``
generations of a swarm of 50, NSGA-II's 50 times as many evaluations) on one
map problem of ``studies/maps/*.toml`` in the waypoints encoding, with the
map's K (the study file's ``waypoints``) or with K = 8. A run is feasible
when its returned front is non-empty (the front is re-evaluated through the
problem by ``Algorithm.run``, so every point has G = 0) and every point of
it passes the problem's ``exact_check``. Besides the feasible share the
table gives the mean hypervolume over all runs (an empty front counts 0; the
reference point is the map's ``hv_ref`` of ``studies/maps.toml``), the
smallest constraint violation (length inside obstacles) any evaluation of a
run reached, as a median over the runs, and the evaluations spent before
the first feasible one (median over the feasible runs). ``--violation detour``
runs the problems with the detour-graded constraint (same feasible paths;
"min G" is then that measure).

Every run is a subprocess of its own with a time limit, at most
``--workers`` at a time; results are appended to a JSON-lines file
(``--results``), and a rerun skips the runs already there, so the grid may
be run in parts (``--maps``) and the table printed from everything recorded.

    python benchmarks/bench_cold_starts.py [--maps room-32-32-4 ...] [--k map 8]
        [--algorithms mpso nsga2] [--seeds 5] [--workers 2] [--timeout 900]
        [--evaluations E] [--param mpso:name=value ...] [--violation detour]
        [--results FILE]
        [--table-only]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
import tomllib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
STUDY = ROOT / "studies" / "maps.toml"
# The study's map problems (those whose scenario file is one of studies/maps/), in its order.
MAPS = [
    name
    for name, entry in tomllib.loads(STUDY.read_text())["problems"].items()
    if entry["file"].startswith("maps/")
]
DEFAULT_RESULTS = ROOT / "results" / "bench" / "cold_starts.jsonl"


def map_files() -> dict[str, tuple[Path, list[float], int]]:
    """The study's map problems: name -> (scenario file, hypervolume reference point, K)."""
    spec = tomllib.loads(STUDY.read_text())
    out = {}
    for name in MAPS:
        entry = spec["problems"][name]
        file = (STUDY.parent / entry["file"]).resolve()
        k = int(tomllib.loads(file.read_text())["waypoints"])
        out[name] = (file, [float(v) for v in entry["hv_ref"]], k)
    return out


def _value(text: str):
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    return {"true": True, "false": False}.get(text.lower(), text)


def parse_params(items: list[str]) -> dict[str, dict]:
    """``algo:name=value`` options -> {algo: {name: value}}."""
    out: dict[str, dict] = {}
    for item in items:
        algo, _, rest = item.partition(":")
        name, _, value = rest.partition("=")
        if not algo or not name or not value:
            raise SystemExit(f"--param takes algo:name=value, got {item!r}")
        out.setdefault(algo, {})[name] = _value(value)
    return out


def one_run(
    map_name: str,
    algo: str,
    k: str,
    seed: int,
    evaluations: int | None,
    params: dict,
    violation: str = "length",
) -> dict:
    """Run once in this process; the record of the run."""
    import pathbench
    from pathbench import Budget
    from pathbench.indicators import hypervolume
    from pathbench.problem import CountingProblem

    class Tracking(CountingProblem):
        """Forwards evaluations; keeps the smallest violation and when G = 0 first came."""

        def __init__(self, inner):
            super().__init__(inner)
            self.best = np.inf
            self.first_feasible: int | None = None

        def _evaluate(self, X):
            ev = super()._evaluate(X)
            cr = ev.violation
            self.best = min(self.best, float(cr.min()))
            if self.first_feasible is None and np.any(cr <= 0.0):
                self.first_feasible = (
                    self.count - X.shape[0] + int(np.flatnonzero(cr <= 0.0)[0]) + 1
                )
            return ev

    file, hv_ref, _ = map_files()[map_name]
    overrides: dict = {} if k == "map" else {"waypoints": int(k)}
    if violation != "length":
        overrides["violation"] = violation
    problem = pathbench.load_problem(str(file), **overrides)
    algorithm = pathbench.load_algorithm(algo, **params)
    budget = Budget(evaluations=evaluations) if evaluations else algorithm.default_budget(problem)
    tracked = Tracking(problem)
    result = algorithm.run(tracked, seed=seed, budget=budget)
    exact = bool(result.F.shape[0]) and bool(np.all(problem.exact_check(result.X)))
    return {
        "map": map_name,
        "algorithm": algo,
        "k": k,
        "K": int(problem.k),
        "seed": seed,
        "budget": str(budget),
        "evaluations_option": evaluations,
        "params": params,
        "violation": violation,
        "n_evals": int(result.n_evals),
        "wall_time": result.wall_time,
        "front": int(result.F.shape[0]),
        "feasible": exact,
        "hv": hypervolume(result.F, hv_ref) if result.F.shape[0] else 0.0,
        "min_violation": tracked.best,
        "first_feasible": tracked.first_feasible,
        "min_length": float(result.F[:, 0].min()) if result.F.shape[0] else None,
    }


def key(rec: dict) -> tuple:
    return (
        rec["map"],
        rec["algorithm"],
        rec["k"],
        rec["seed"],
        rec["evaluations_option"],
        json.dumps(rec["params"], sort_keys=True),
        rec.get("violation", "length"),
    )


def read_results(path: Path) -> list[dict]:
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def load() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return "load: " + " ".join(f"{v:.2f}" for v in os.getloadavg())


def table(records: list[dict]) -> str:
    groups: dict[tuple, list[dict]] = {}
    for rec in records:
        label = rec["algorithm"] + "".join(f" {n}={v}" for n, v in sorted(rec["params"].items()))
        if rec.get("violation", "length") != "length":
            label += f" (violation={rec['violation']})"
        budget = rec["budget"]
        groups.setdefault((rec["map"], rec["K"], label, budget), []).append(rec)
    order = {m: i for i, m in enumerate(MAPS)}
    lines = [
        "| map | K | algorithm | budget | feasible runs | mean HV | median min G "
        "| median evals to 1st feasible | median s/run |",
        "|---|---:|---|---|---:|---:|---:|---:|---:|",
    ]
    for (m, k, label, budget), recs in sorted(
        groups.items(), key=lambda kv: (order.get(kv[0][0], 99), -kv[0][1], kv[0][2], kv[0][3])
    ):
        ok = [r for r in recs if r["feasible"]]
        firsts = [r["first_feasible"] for r in ok if r["first_feasible"] is not None]
        lines.append(
            f"| {m} | {k} | {label} | {budget} | {len(ok)}/{len(recs)} "
            f"| {np.mean([r['hv'] for r in recs]):.3f} "
            f"| {np.median([r['min_violation'] for r in recs]):.3g} "
            f"| {int(np.median(firsts)) if firsts else '-'} "
            f"| {np.median([r['wall_time'] for r in recs]):.1f} |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", nargs="+", default=MAPS, choices=MAPS)
    parser.add_argument("--k", nargs="+", default=["map", "8"], help="'map' or an integer K")
    parser.add_argument("--algorithms", nargs="+", default=["mpso", "nsga2"])
    parser.add_argument("--seeds", type=int, default=5, help="seeds 0 .. n-1 (default 5)")
    parser.add_argument("--workers", type=int, default=2, help="parallel runs (default 2)")
    parser.add_argument("--timeout", type=float, default=900, help="seconds per run (900)")
    parser.add_argument("--evaluations", type=int, default=None, help="budget (default: own)")
    parser.add_argument("--param", action="append", default=[], help="algo:name=value")
    parser.add_argument(
        "--violation",
        choices=("length", "detour"),
        default="length",
        help="the waypoint problem's constraint measure (default: length)",
    )
    parser.add_argument("--results", type=Path, default=DEFAULT_RESULTS)
    parser.add_argument("--table-only", action="store_true")
    parser.add_argument("--one", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    params = parse_params(args.param)

    if args.one:  # a child: one run, its record on stdout
        m, algo, k, seed = json.loads(args.one)
        rec = one_run(m, algo, k, seed, args.evaluations, params.get(algo, {}), args.violation)
        print(json.dumps(rec))
        return 0

    args.results.parent.mkdir(parents=True, exist_ok=True)
    if not args.table_only:
        done = {key(r) for r in read_results(args.results)}
        todo = []
        files = map_files()
        for m in args.maps:
            for k in args.k:
                if k != "map" and int(k) == files[m][2]:
                    continue  # the map's own K, run as "map"
                for algo in args.algorithms:
                    for seed in range(args.seeds):
                        probe = {
                            "map": m,
                            "algorithm": algo,
                            "k": k,
                            "seed": seed,
                            "evaluations_option": args.evaluations,
                            "params": params.get(algo, {}),
                            "violation": args.violation,
                        }
                        if key(probe) not in done:
                            todo.append((m, algo, k, seed))
        print(f"start: {load()}; {len(todo)} runs to do", flush=True)
        started = time.perf_counter()

        def child(job):
            cmd = [sys.executable, __file__, "--one", json.dumps(job)]
            cmd += ["--violation", args.violation]
            if args.evaluations:
                cmd += ["--evaluations", str(args.evaluations)]
            for p in args.param:
                cmd += ["--param", p]
            try:
                out = subprocess.run(
                    cmd, capture_output=True, text=True, timeout=args.timeout, check=True
                )
            except subprocess.TimeoutExpired:
                print(f"timeout: {job}", flush=True)
                return
            except subprocess.CalledProcessError as exc:
                print(f"failed: {job}: {exc.stderr.strip().splitlines()[-1:]}", flush=True)
                return
            rec = json.loads(out.stdout.strip().splitlines()[-1])
            with args.results.open("a") as fh:
                fh.write(json.dumps(rec) + "\n")
            print(
                f"{rec['map']} K={rec['K']} {rec['algorithm']} seed {rec['seed']}: "
                f"front {rec['front']} feasible {rec['feasible']} "
                f"min G {rec['min_violation']:.3g} {rec['wall_time']:.1f} s",
                flush=True,
            )

        with ThreadPoolExecutor(max_workers=max(1, args.workers)) as pool:
            list(pool.map(child, todo))
        print(f"end: {load()}; {time.perf_counter() - started:.0f} s wall", flush=True)

    selected = [
        r
        for r in read_results(args.results)
        if r["map"] in args.maps
        and r["k"] in args.k
        and r["algorithm"] in args.algorithms
        and r["evaluations_option"] == args.evaluations
        and r["params"] == params.get(r["algorithm"], {})
        and r.get("violation", "length") == args.violation
    ]
    print()
    print(table(selected))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
