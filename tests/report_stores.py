"""Real results stores holding synthetic runs, for the report tests.

The runs, fronts and history are given as rows (dicts); they are written
through :class:`pathbench.study.store.Store` as a runner writes them and read
back with :func:`pathbench.study.load_results`, so a report test reads what a
report of a real study reads.
"""

from __future__ import annotations

import atexit
import shutil
import tempfile
from pathlib import Path

import numpy as np

from pathbench import indicators
from pathbench.study import load_results
from pathbench.study.jobs import Job, RunOutcome
from pathbench.study.store import STORE_NAME, Store

WORKSPACE = Path(__file__).parent / "plugins_for_tests" / "report_workspace"
_ROOT = Path(tempfile.mkdtemp(prefix="pathbench-report-stores-"))
atexit.register(shutil.rmtree, _ROOT, ignore_errors=True)


def stored_results(spec, runs, fronts, history, *, reference=None):
    """Write the rows into a new store of ``spec`` and read it back as Results.

    ``runs`` rows carry ``problem, algorithm, run, seed, status, error, n_evals,
    n_generations, wall_time, front_size`` and may carry ``cpu_time, cost_unit,
    deterministic``; ``fronts`` rows ``problem, algorithm, run, point, f1, f2, x``;
    ``history`` rows ``problem, algorithm, run, generation, n_evals, hv, front_size``
    and may carry ``cpu_time``. ``reference`` is the reference front of every problem
    (the study's reference point bounds its hypervolume).
    """
    out = Path(tempfile.mkdtemp(dir=_ROOT))
    entries = {e.label: e for e in spec.problems}
    algorithms = {e.label: e for e in spec.algorithms}
    ref = np.asarray(spec.hv_ref, dtype=float)
    with Store(out / STORE_NAME) as store:
        store.set_meta(
            spec=spec.normalised(), config_hash=spec.config_hash(), workspace=str(WORKSPACE)
        )
        reference_hv = None
        if reference is not None:
            reference_hv = indicators.hypervolume(reference, ref)
            for label in entries:
                store.set_reference(
                    label,
                    spec.reference_front,
                    None,
                    reference,
                    reference_hv,
                    "2011-01-01T00:00:00+00:00",
                )
        for row in runs:
            key = (row["problem"], row["algorithm"], row["run"])
            points = [f for f in fronts if (f["problem"], f["algorithm"], f["run"]) == key]
            points.sort(key=lambda f: f["point"])
            F = np.array([[f["f1"], f["f2"]] for f in points], dtype=float).reshape(-1, 2)
            X = np.array([f["x"] for f in points], dtype=float) if points else np.empty((0, 0))
            ok = row["status"] == "ok"
            problem, algorithm = entries[row["problem"]], algorithms[row["algorithm"]]
            job = Job(
                problem=problem.label,
                problem_name=problem.name,
                problem_overrides=problem.overrides,
                algorithm=algorithm.label,
                algorithm_name=algorithm.name,
                algorithm_params=algorithm.params,
                budget=None,
                run=row["run"],
                seed=row["seed"],
                hv_ref=tuple(ref),
                config_hash=spec.config_hash(),
            )
            outcome = RunOutcome(
                status=row["status"],
                error=row["error"],
                wall_time=row["wall_time"],
                n_evals=row["n_evals"],
                n_generations=row["n_generations"],
                cpu_time=row.get("cpu_time"),
                cost_unit=row.get("cost_unit"),
                deterministic=row.get("deterministic"),
                values=(
                    {
                        "hv": indicators.hypervolume(F, ref),
                        "spacing": indicators.spacing(F) if len(F) >= 2 else float("nan"),
                        "front_size": float(len(F)),
                    }
                    if ok
                    else {}
                ),
                front_size=row["front_size"],
                X=X,
                F=F,
                history=[
                    {**h, "info": {}}
                    for h in history
                    if (h["problem"], h["algorithm"], h["run"]) == key
                ],
                versions={"python": "test"},
                finished_at="2011-01-01T00:00:00+00:00",
            )
            values = None
            if reference is not None and ok:
                values = {
                    "igd_plus": indicators.igd_plus(F, reference) if len(F) else np.nan,
                    "hv_ratio": indicators.hypervolume(F, ref) / reference_hv,
                }
            store.record(job, outcome, values)
    return load_results(out, workspace=WORKSPACE)
