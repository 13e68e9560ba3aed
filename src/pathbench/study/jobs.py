"""One job per (problem label, algorithm label, run), and what running one returns.

A job is plain data: names, parameters, a seed and the workspace path. A
worker (a local process, a Dask worker, a child interpreter) rebuilds the
problem and the algorithm from the registry by name; no class loaded by
path is ever pickled. What comes back is plain data too: numbers, the final
front as arrays, and the history reduced to indicator values.
"""

from __future__ import annotations

import collections
import datetime as _dt
import functools
import importlib.metadata
import os
import pickle
import platform
import signal
import subprocess
import sys
import time
import traceback
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import indicators as _indicators
from ..algorithm import Budget
from .seeds import job_seed
from .spec import StudySpec

__all__ = [
    "Job",
    "RunOutcome",
    "make_jobs",
    "declarations",
    "machine",
    "execute_job",
    "execute_job_isolated",
    "own_cpu_time",
    "process_cpu_time",
    "versions",
]

#: The key of a history row's ``info`` holding the wall time (s) from the start of the run to
#: the end of that generation, taken when the algorithm reports the generation, and shifted
#: so that the last generation ends within the run's ``wall_time`` (whose clock starts after
#: the set-up of Algorithm.run). Stores written before it was recorded lack it; the report
#: then approximates it.
HISTORY_WALL_TIME = "wall_time"


@dataclass(frozen=True)
class Job:
    """Everything a worker needs to do one run, as plain data."""

    problem: str
    problem_name: str
    problem_overrides: Mapping[str, Any]
    algorithm: str
    algorithm_name: str
    algorithm_params: Mapping[str, Any]
    budget: Mapping[str, int | float] | None
    run: int
    seed: int
    hv_ref: tuple[float, ...]
    workspace: str | None = None
    config_hash: str = ""
    #: Seconds the run may take from its start in the worker (None: no limit).
    timeout: float | None = None
    #: The algorithm's declarations (see :class:`pathbench.Algorithm`), as the runner read
    #: them; the worker records those of the algorithm it builds.
    deterministic: bool = False
    cost_unit: str | None = None

    @property
    def key(self) -> tuple[str, str, int]:
        return (self.problem, self.algorithm, self.run)

    def __str__(self) -> str:
        return f"{self.problem}/{self.algorithm}/run {self.run}"


def make_jobs(
    spec: StudySpec,
    *,
    runs: int | None = None,
    workspace: str | None = None,
    timeout: float | None = None,
    declarations: Mapping[str, tuple[bool, str]] | None = None,
) -> list[Job]:
    """Every job of a study, problem by problem, algorithm by algorithm, run by run.

    ``declarations`` maps an algorithm label to its ``(deterministic, cost_unit)``
    (see :func:`declarations`); a deterministic algorithm runs once (run 0) per
    problem, whatever ``runs`` says. ``timeout`` overrides every entry's own and the
    study's.
    """
    runs = spec.runs if runs is None else runs
    config_hash = spec.config_hash()
    declared = dict(declarations or {})
    return [
        Job(
            problem=p.label,
            problem_name=p.name,
            problem_overrides=dict(p.overrides),
            algorithm=a.label,
            algorithm_name=a.name,
            algorithm_params=dict(a.params),
            budget=a.budget.as_dict() if a.budget is not None else None,
            run=run,
            seed=job_seed(spec.seed, p.label, a.label, run),
            hv_ref=spec.hv_ref_of(p.label),
            workspace=workspace,
            config_hash=config_hash,
            timeout=timeout if timeout is not None else spec.timeout_of(a.label),
            deterministic=declared.get(a.label, (False, None))[0],
            cost_unit=declared.get(a.label, (False, None))[1],
        )
        for p in spec.problems
        for a in spec.algorithms
        for run in range(1 if declared.get(a.label, (False, None))[0] else runs)
    ]


def declarations(spec: StudySpec, registry) -> dict[str, tuple[bool, str]]:
    """``(deterministic, cost_unit)`` of each algorithm label of ``spec``, read from the
    algorithm built from ``registry`` with the entry's parameters."""
    out = {}
    for entry in spec.algorithms:
        algorithm = registry.load_algorithm(entry.name, **entry.params)
        out[entry.label] = (
            bool(getattr(algorithm, "deterministic", False)),
            str(getattr(algorithm, "cost_unit", "")),
        )
    return out


def versions() -> dict[str, str]:
    """Versions of the interpreter and of the libraries that decide a run's numbers.

    Read once per process (installed versions do not change under a running
    worker): reading package metadata cost about a quarter of a short job.
    """
    return dict(_versions())


@functools.cache
def _versions() -> tuple[tuple[str, str], ...]:
    out = {"python": platform.python_version()}
    for package in ("numpy", "pymoo", "pathbench"):
        try:
            out[package] = importlib.metadata.version(package)
        except importlib.metadata.PackageNotFoundError:
            out[package] = "not installed"
    return tuple(out.items())


#: How many problems a worker keeps built (the most recently used ones).
PROBLEM_CACHE_SIZE = 8
_PROBLEMS: collections.OrderedDict[tuple, Any] = collections.OrderedDict()


def _problem_key(job: Job) -> tuple | None:
    """The key of a job's problem definition, or None when its overrides cannot be keyed."""
    try:
        overrides = pickle.dumps(sorted(job.problem_overrides.items()), protocol=4)
    except Exception:  # an override that does not pickle: build it every time
        return None
    return (job.workspace, job.config_hash, job.problem_name, overrides)


def built_problem(job: Job, registry) -> Any:
    """The job's problem, built once per problem definition in this process.

    Keyed by the workspace, the study's configuration hash (which pins the
    scenario and map files by digest) and the problem's name and overrides; the
    :data:`PROBLEM_CACHE_SIZE` most recently used are kept. A run sees the
    problem through its own counting wrapper, so runs share nothing but the
    built problem; building it (reading files, triangulating obstacles, grid
    tables) was about 40 % of a short job. A problem pinned to file contents is reused
    only while its files still have them (their digests are checked on every reuse).
    """
    key = _problem_key(job)
    if key is not None and key in _PROBLEMS:
        # A file edited since the study read it is refused as on a fresh build.
        registry.check_pinned(job.problem_name)
        _PROBLEMS.move_to_end(key)
        return _PROBLEMS[key]
    problem = registry.load_problem(job.problem_name, **job.problem_overrides)
    if key is not None:
        _PROBLEMS[key] = problem
        while len(_PROBLEMS) > PROBLEM_CACHE_SIZE:
            _PROBLEMS.popitem(last=False)
    return problem


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as lines:
            for line in lines:
                if line.lower().startswith(("model name", "hardware", "cpu model")):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def _memory_bytes() -> int | None:
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):
        return None


def load_average() -> list[float] | None:
    """The 1, 5 and 15 minute load averages of the machine (None where not known)."""
    try:
        return [round(v, 2) for v in os.getloadavg()]
    except (AttributeError, OSError):
        return None


def machine() -> dict[str, Any]:
    """The machine a study runs on, as plain data: what a result in seconds depends on.

    ``cpu`` (the model), ``cores`` (``os.cpu_count()``), ``usable_cores`` (those
    this process may run on), ``memory_bytes``, ``host``, ``system``, ``python``,
    ``versions`` (:func:`versions`), ``packages`` (every installed distribution and its
    version) and ``load_start``, the load averages now; the runner adds ``load_end``.
    """
    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        usable = os.cpu_count() or 1
    packages = {}
    for dist in importlib.metadata.distributions():
        name = dist.metadata["Name"]
        if name:
            packages[str(name)] = str(dist.version)
    return {
        "cpu": _cpu_model(),
        "cores": os.cpu_count(),
        "usable_cores": usable,
        "memory_bytes": _memory_bytes(),
        "host": platform.node(),
        "system": f"{platform.system()} {platform.release()} ({platform.machine()})",
        "python": f"{platform.python_implementation()} {platform.python_version()}",
        "versions": versions(),
        "packages": dict(sorted(packages.items(), key=lambda kv: kv[0].lower())),
        "load_start": load_average(),
    }


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


@dataclass
class RunOutcome:
    """What one job gives back to the runner, which writes it to the store.

    ``values`` holds the per-run indicators known when the run ends (by
    name: every registered indicator that needs no reference front); those
    against a reference front are added by the runner. ``history`` holds one
    dict per generation (``generation``, ``n_evals``, ``hv``, ``front_size``,
    ``info``, ``cpu_time``).

    ``wall_time`` and ``cpu_time`` are the run's own (see
    :attr:`pathbench.RunResult.cpu_time`); for a run that timed out, what it
    had spent when it was stopped (``cpu_time`` None where that is not known).
    ``cost_unit`` and ``deterministic`` are the algorithm's declarations.
    """

    status: str
    error: str | None
    wall_time: float
    n_evals: int | None = None
    n_generations: int | None = None
    budget_kind: str | None = None
    budget_value: int | float | None = None
    cpu_time: float | None = None
    cost_unit: str | None = None
    deterministic: bool | None = None
    values: dict[str, float] = field(default_factory=dict)
    front_size: int = 0
    X: np.ndarray = field(default_factory=lambda: np.empty((0, 0)))
    F: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))
    history: list[dict[str, Any]] = field(default_factory=list)
    versions: dict[str, str] = field(default_factory=dict)
    finished_at: str = ""


def _blank(job: Job, status: str, error: str | None, wall_time: float) -> RunOutcome:
    budget = job.budget or {}
    ((kind, value),) = budget.items() if budget else ((None, None),)
    return RunOutcome(
        status=status,
        error=error,
        wall_time=wall_time,
        budget_kind=kind,
        budget_value=value,
        cost_unit=job.cost_unit,
        deterministic=job.deterministic,
        versions=versions(),
        finished_at=_now(),
    )


def run_values(indicators, F: np.ndarray, ref) -> dict[str, float]:
    """The values of the per-run ``indicators`` (name -> Indicator) that need no reference front."""
    context = _indicators.IndicatorContext(ref=np.asarray(ref, dtype=float))
    out = {}
    for name, indicator in indicators.items():
        if indicator.compute is None or indicator.needs_reference_front:
            continue
        try:
            out[name] = float(indicator.compute(F, context))
        except Exception as exc:
            raise RuntimeError(f"indicator {name!r} failed on the run's front: {exc}") from exc
    return out


def failed(
    job: Job,
    error: str,
    *,
    status: str = "failed",
    wall_time: float = float("nan"),
    cpu_time: float | None = None,
):
    """The outcome of a job that did not finish (raised, timed out, lost its worker)."""
    outcome = _blank(job, status, error, wall_time)
    outcome.cpu_time = cpu_time
    return outcome


def _numeric_info(info: Mapping[str, Any]) -> dict[str, float]:
    out = {}
    for key, value in info.items():
        if isinstance(value, (bool, np.bool_)):
            out[key] = float(value)
        elif isinstance(value, (int, float, np.integer, np.floating)):
            out[key] = float(value)
    return out


def history_records(
    generations, ref: np.ndarray, elapsed: dict[int, float] | None = None
) -> list[dict[str, Any]]:
    """The history of a run as plain records: each generation's hypervolume and front size.

    ``elapsed`` maps a generation's index to the seconds from the run's start
    to the end of that generation, kept in the record's info when given.

    Non-finite rows of a front are left out. A front equal to one already
    seen in the run (an archive often stays the same for many generations)
    reuses that front's hypervolume: the same numbers, computed once.
    """
    records = []
    seen: dict[bytes, float] = {}
    for gen in generations:
        GF = np.asarray(gen.F, dtype=float).reshape(-1, 2)
        GF = GF[np.all(np.isfinite(GF), axis=1)]
        key = np.ascontiguousarray(GF).tobytes()
        hv = seen.get(key)
        if hv is None:
            hv = seen[key] = float(_indicators.hypervolume(GF, ref))
        records.append(
            {
                "generation": int(gen.index),
                "n_evals": int(gen.n_evals),
                "hv": hv,
                "front_size": int(GF.shape[0]),
                "cpu_time": None if gen.cpu_time is None else float(gen.cpu_time),
                "info": _numeric_info(gen.info)
                | (
                    {HISTORY_WALL_TIME: elapsed[int(gen.index)]}
                    if elapsed and int(gen.index) in elapsed
                    else {}
                ),
            }
        )
    return records


def _warm_up(problem) -> None:
    """Evaluate one point of the problem (the centre of its bounds), uncounted, so that
    what a problem does once per process on its first evaluation (loading compiled code,
    building caches) is not charged to the run's clocks."""
    xl, xu = np.asarray(problem.xl, dtype=float), np.asarray(problem.xu, dtype=float)
    try:
        problem.evaluate(((xl + xu) / 2).reshape(1, -1))
    except Exception:  # the run itself meets and records whatever this is
        pass


def execute_job(job: Job, on_start: Callable[[], Any] | None = None) -> RunOutcome:
    """Run one job and measure it; an exception becomes a "failed" outcome with its traceback.

    ``on_start`` is called once the problem and the algorithm are built (their plugins
    imported) and warmed up, just before the run starts: a timeout is measured from there.
    """
    from ..registry import get_registry

    start = time.perf_counter()
    algorithm = None
    try:
        registry = get_registry(job.workspace)
        problem = built_problem(job, registry)
        algorithm = registry.load_algorithm(job.algorithm_name, **job.algorithm_params)
        budget = Budget.from_dict(job.budget) if job.budget else None
        _warm_up(problem)
        if on_start is not None:
            on_start()
        elapsed: dict[int, float] = {}  # generation index -> seconds since the run started
        started = time.perf_counter()

        def stamp(generation) -> None:
            elapsed[int(generation.index)] = time.perf_counter() - started

        result = algorithm.run(problem, seed=job.seed, budget=budget, callback=stamp)
        # On the run's own clock, which starts after Algorithm.run's set-up: shifted so
        # that the last generation ends within the run's wall time.
        setup = max(0.0, max(elapsed.values(), default=0.0) - float(result.wall_time))
        elapsed = {g: max(0.0, t - setup) for g, t in elapsed.items()}
        # Algorithm.run has confirmed the front (check_front): shapes, finite
        # values, bounds, objectives and feasibility by re-evaluation, no
        # dominated point; a front that fails is an InvalidFront, recorded below.
        X = np.asarray(result.X, dtype=np.float64)
        F = np.asarray(result.F, dtype=np.float64)
        ref = np.asarray(job.hv_ref, dtype=float)
        history = history_records(result.history, ref, elapsed)
        outcome = _blank(job, "ok", None, float(result.wall_time))
        outcome.cpu_time = float(result.cpu_time)
        outcome.cost_unit = str(algorithm.cost_unit)
        outcome.deterministic = bool(algorithm.deterministic)
        outcome.n_evals = int(result.n_evals)
        outcome.n_generations = int(result.n_generations or len(result.history))
        outcome.budget_kind = result.budget.kind
        outcome.budget_value = result.budget.value
        outcome.values = run_values(registry.indicators(), F, ref)
        outcome.front_size = int(F.shape[0])
        outcome.X, outcome.F, outcome.history = X, F, history
        return outcome
    except Exception:
        outcome = failed(job, traceback.format_exc(), wall_time=time.perf_counter() - start)
        if algorithm is not None:
            outcome.cost_unit = str(algorithm.cost_unit)
            outcome.deterministic = bool(algorithm.deterministic)
        return outcome


def own_cpu_time() -> float:
    """User and system CPU seconds of this process so far."""
    times = os.times()
    return times.user + times.system


def process_cpu_time(pid: int) -> float | None:
    """User and system CPU seconds of process ``pid`` so far (None where not readable:
    no ``/proc``, or the process is gone)."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as stat:
            text = stat.read().decode(errors="replace")
        fields = text[text.rindex(")") + 2 :].split()
        ticks = os.sysconf("SC_CLK_TCK")
        return (int(fields[11]) + int(fields[12])) / ticks  # utime and stime
    except (OSError, ValueError, IndexError):
        return None


#: With a timeout, the seconds a run may take to start in its worker (its problem and
#: algorithm built, their plugins imported) beyond the timeout itself, not charged to it.
START_LIMIT = 120.0


def _line(pipe, deadline: float | None) -> bytes | None:
    """The next line from the unbuffered ``pipe``, b"" at its end, None past ``deadline``
    (monotonic seconds; None: no limit)."""
    import select

    out = b""
    while not out.endswith(b"\n"):
        if deadline is not None:
            ready, _, _ = select.select([pipe], [], [], max(0.0, deadline - time.monotonic()))
            if not ready:
                return None
        byte = pipe.read(1)
        if not byte:
            return b""
        out += byte
    return out


def _kill_group(proc: subprocess.Popen) -> None:
    """SIGKILL a child interpreter and its process group (what its run started)."""
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError, AttributeError):
        proc.kill()


def execute_job_isolated(job: Job, timeout: float | None) -> RunOutcome:
    """Run a job in a child interpreter that is killed past ``timeout`` seconds.

    For executors whose workers cannot be killed one at a time (Dask runs
    tasks in threads): the child is a plain subprocess, so this also works
    inside daemonic worker processes. The timeout counts from the moment the
    run starts in the child (it writes that moment and its CPU seconds to a
    pipe) to the moment its outcome is written (a second line), so the
    child's start, imports and exit are not charged.
    """
    if timeout is None:
        return execute_job(job)
    import threading

    start = time.perf_counter()
    reader, writer = os.pipe()
    proc = subprocess.Popen(
        [sys.executable, "-m", "pathbench.study._child", str(writer)],
        env={**os.environ, "PATHBENCH_PARENT_PID": str(os.getpid())},
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        pass_fds=(writer,),
        start_new_session=True,  # its own process group: killed whole with what it started
    )
    os.close(writer)
    done: dict[str, bytes] = {}

    def talk() -> None:
        done["out"], done["err"] = proc.communicate(pickle.dumps(job))

    talker = threading.Thread(target=talk, daemon=True)
    talker.start()
    with os.fdopen(reader, "rb", buffering=0) as pipe:
        # The run's start; b"" once the child has gone, None past START_LIMIT.
        line = _line(pipe, time.monotonic() + START_LIMIT + timeout)
        if line is None:
            _kill_group(proc)
            talker.join()
            return failed(
                job,
                f"did not start within {START_LIMIT + timeout:g} s (building its problem "
                "and algorithm)",
                status="timeout",
                wall_time=time.perf_counter() - start,
            )
        if line:
            started, cpu_at_start = (float(v) for v in line.split())
            # The run ends when the child says its outcome is written, not when it exits.
            if _line(pipe, started + timeout) is None:  # b"": it died, reported below
                cpu = process_cpu_time(proc.pid)
                _kill_group(proc)
                talker.join()
                return failed(
                    job,
                    f"timed out after {timeout:g} s from the start of the run",
                    status="timeout",
                    wall_time=time.monotonic() - started,
                    cpu_time=None if cpu is None else max(0.0, cpu - cpu_at_start),
                )
    talker.join()
    if proc.returncode != 0:
        return failed(
            job,
            f"worker interpreter exited with code {proc.returncode}:\n"
            + done.get("err", b"").decode(errors="replace"),
            wall_time=time.perf_counter() - start,
        )
    return pickle.loads(done["out"])
