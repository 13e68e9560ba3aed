"""Where jobs run: in a pool of local processes, or on Dask (or, for debugging, in this process).

Every executor takes jobs and yields ``(job, outcome)`` pairs as they finish,
in completion order; the caller writes each outcome to the store. Closing an
executor stops whatever still runs (the local pool kills its processes).

A run's own failure (it raised, timed out, or killed the process running it)
is an outcome; a failure of the machinery itself (a worker that cannot
start, a lost Dask scheduler) is :class:`InfrastructureError`, raised so that
nothing is recorded for the runs it left undone and a rerun does them.
"""

from __future__ import annotations

import collections
import multiprocessing
import multiprocessing.connection
import os
import signal
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from typing import Protocol

from ..errors import PathbenchError, UnknownNameError
from ._lifeline import become_subreaper, children, end_children, lead_process_group, watch_pipe
from .jobs import (
    START_LIMIT,
    Job,
    RunOutcome,
    execute_job,
    execute_job_isolated,
    failed,
    own_cpu_time,
    process_cpu_time,
)

__all__ = [
    "InProcessExecutor",
    "ProcessPoolExecutor",
    "DaskExecutor",
    "InfrastructureError",
    "make_executor",
    "Executor",
    "EXECUTORS",
    "executor_factory",
]


class InfrastructureError(PathbenchError):
    """The executor itself failed; the runs it had not finished are not recorded."""


Outcome = RunOutcome


class Executor(Protocol):
    """What the runner needs of an executor: the outcome of each job as it finishes, in any
    order, and a close that stops whatever it started."""

    def run(self, jobs: Iterable[Job]) -> Iterator[tuple[Job, RunOutcome]]: ...

    def close(self) -> None: ...


class InProcessExecutor:
    """Runs jobs one after another in this process: for debugging only.

    A run that crashes the interpreter (a segfault, ``os._exit``) ends this
    process with it, so :func:`make_executor` never chooses this one: the
    runner runs every job in a child process.
    """

    def __init__(self, workspace: str | None = None):
        self.workspace = workspace

    def run(self, jobs: Iterable[Job]) -> Iterator[tuple[Job, Outcome]]:
        for job in jobs:
            yield job, execute_job(job)

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _worker_main(conn, lifeline, workspace: str | None) -> None:
    """A pool process: build the registry once, then run jobs until told to stop."""
    # Dies with the runner however it ends, even mid-job (see _lifeline).
    watch_pipe(lifeline)
    # A run's processes end with the run: the worker leads its own process group (killed
    # whole with the worker) and takes in their orphans, which it ends after each job.
    lead_process_group()
    become_subreaper()
    own = children()
    # Ctrl-C reaches the runner's process group; only the parent decides what stops.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    try:
        from ..registry import get_registry

        get_registry(workspace)
        conn.send(("ready", None))
    except BaseException:
        conn.send(("init-error", traceback.format_exc()))
        return
    while True:
        try:
            job = conn.recv()
        except (EOFError, OSError):
            return  # the parent is gone
        if job is None:
            return

        def started() -> None:
            # The run's clock starts now, after the plugins' imports and the problem's
            # build: the runner's timeout counts from the moment sent here.
            conn.send(("started", (time.monotonic(), own_cpu_time())))

        outcome = execute_job(job, on_start=started)
        end_children(keep=own)
        try:
            conn.send(("done", outcome))
        except (BrokenPipeError, OSError):
            return


def _kill_group(pid: int | None) -> None:
    """SIGKILL the process group that ``pid`` leads (a worker and what its run started)."""
    if pid is None or not hasattr(os, "killpg"):
        return
    try:
        if os.getpgid(pid) == pid:
            os.killpg(pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


class _Worker:
    def __init__(self, context, workspace):
        self.conn, child = context.Pipe(duplex=True)
        # The runner holds the writing end and never writes: at its end, the worker's read ends.
        lifeline, self.lifeline = context.Pipe(duplex=False)
        self.process = context.Process(
            target=_worker_main,
            args=(child, lifeline, workspace),
            daemon=True,
            name="pathbench-worker",
        )
        self.process.start()
        child.close()
        lifeline.close()
        self.ready = False
        self.job: Job | None = None
        self.timeout: float | None = None
        self.deadline = float("inf")
        self.dispatched = 0.0
        #: When the run of :attr:`job` started (monotonic) and the worker's CPU seconds
        #: then, from its "started" message (None before it).
        self.started: float | None = None
        self.cpu_at_start = 0.0

    def spent(self, now: float) -> tuple[float, float | None]:
        """Wall and CPU seconds of the current run (from its start, else its dispatch)."""
        since = self.started if self.started is not None else self.dispatched
        cpu = process_cpu_time(self.process.pid) if self.process.pid else None
        if cpu is not None and self.started is not None:
            return now - since, max(0.0, cpu - self.cpu_at_start)
        return now - since, None

    def kill(self) -> None:
        if self.process.is_alive():
            _kill_group(self.process.pid)
            self.process.kill()
        self.process.join(5)
        self.conn.close()
        self.lifeline.close()


class ProcessPoolExecutor:
    """A pool of processes (forkserver, else spawn), each running one job at a time.

    Each process builds the registry from the workspace path once. A job's
    timeout (its own, else the executor's) counts from the moment the run
    starts in its process, once the problem and the algorithm are built: the
    imports of a process's first job, and the start of a process that
    replaces a killed one, are never charged to a run. A job past its
    timeout is recorded as "timeout" with the wall and CPU seconds it had
    spent, and its process is killed and replaced; a process that dies
    mid-job is recorded as a failed run and replaced, so the pool always
    recovers. Each process holds the reading end
    of a pipe whose writing end only this executor holds: when the runner
    ends in any way (SIGKILL included) every process of the pool kills
    itself, even mid-job (see :mod:`pathbench.study._lifeline`).
    """

    def __init__(
        self,
        workers: int,
        *,
        workspace: str | None = None,
        timeout: float | None = None,
        start_method: str | None = None,
    ):
        if workers < 1:
            raise ValueError(f"workers must be at least 1, got {workers}")
        self.workers = workers
        self.workspace = workspace
        self.timeout = timeout
        if start_method is None:
            methods = multiprocessing.get_all_start_methods()
            start_method = "forkserver" if "forkserver" in methods else "spawn"
        self.context = multiprocessing.get_context(start_method)
        if start_method == "forkserver":
            # Workers fork from a server that imported these once, so starting
            # (and replacing a killed) worker costs no fresh imports.
            self.context.set_forkserver_preload(["pathbench.study.jobs", "pathbench.registry"])
        self._pool: list[_Worker] = []

    def _spawn(self) -> _Worker:
        worker = _Worker(self.context, self.workspace)
        self._pool.append(worker)
        return worker

    def _retire(self, worker: _Worker) -> None:
        worker.kill()
        self._pool.remove(worker)

    def run(self, jobs: Iterable[Job]) -> Iterator[tuple[Job, Outcome]]:
        pending = collections.deque(jobs)
        for _ in range(min(self.workers, len(pending))):
            self._spawn()
        while pending or any(w.job is not None for w in self._pool):
            for worker in self._pool:
                if worker.ready and worker.job is None and pending:
                    given = pending.popleft()
                    worker.job = given
                    worker.timeout = given.timeout if given.timeout is not None else self.timeout
                    worker.dispatched = time.monotonic()
                    worker.started = None
                    # Until the run starts: building its problem and algorithm is not
                    # charged, but a build that hangs is stopped (START_LIMIT).
                    worker.deadline = (
                        worker.dispatched + START_LIMIT + worker.timeout
                        if worker.timeout
                        else float("inf")
                    )
                    worker.conn.send(given)
            waits = [w.deadline for w in self._pool if w.job is not None]
            wait_for = max(0.0, min(waits) - time.monotonic()) if waits else None
            if wait_for == float("inf"):
                wait_for = None
            handles = [w.conn for w in self._pool] + [w.process.sentinel for w in self._pool]
            multiprocessing.connection.wait(handles, timeout=wait_for)
            now = time.monotonic()
            for worker in list(self._pool):
                job = worker.job
                message = None
                if worker.conn.poll():
                    try:
                        message = worker.conn.recv()
                    except (EOFError, OSError):
                        message = None
                if message is not None:
                    kind, payload = message
                    if kind == "ready":
                        worker.ready = True
                    elif kind == "started":
                        worker.started, worker.cpu_at_start = payload
                        assert worker.started is not None
                        worker.deadline = worker.started + (worker.timeout or float("inf"))
                    elif kind == "init-error":
                        last = [ln for ln in str(payload).strip().splitlines() if ln.strip()]
                        raise InfrastructureError(
                            "a worker process could not start: "
                            + (last[-1].strip() if last else "no reason given")
                        )
                    else:
                        assert job is not None, "a worker sends an outcome only for its job"
                        worker.job = None
                        yield job, payload
                    continue
                if not worker.process.is_alive():
                    code = worker.process.exitcode
                    wall, _ = worker.spent(now)
                    self._retire(worker)
                    if job is not None:
                        yield (
                            job,
                            failed(
                                job,
                                f"the worker process died (exit code {code}) during the run",
                                wall_time=wall,
                            ),
                        )
                    elif not worker.ready:
                        raise InfrastructureError(
                            f"a worker process exited at start (exit code {code})"
                        )
                    if pending:
                        self._spawn()
                    continue
                if job is not None and now >= worker.deadline:
                    wall, cpu = worker.spent(now)
                    never_started = worker.started is None
                    self._retire(worker)
                    assert worker.timeout is not None  # a deadline is set by a timeout
                    why = (
                        f"did not start within {START_LIMIT + worker.timeout:g} s of its "
                        "dispatch (building its problem and algorithm)"
                        if never_started
                        else f"timed out after {worker.timeout:g} s from the start of the run"
                    )
                    yield (
                        job,
                        failed(
                            job,
                            f"{why}; its worker process was killed",
                            status="timeout",
                            wall_time=wall,
                            cpu_time=cpu,
                        ),
                    )
                    if pending:
                        self._spawn()

    def close(self) -> None:
        for worker in list(self._pool):
            if worker.job is None and worker.process.is_alive():
                try:
                    worker.conn.send(None)
                except OSError:
                    pass
        deadline = time.monotonic() + 0.5
        for worker in list(self._pool):
            if worker.job is None:
                worker.process.join(max(0.0, deadline - time.monotonic()))
            self._retire(worker)  # kills what has not exited by now: an idle worker holds nothing

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class DaskExecutor:
    """Jobs as Dask tasks, on a scheduler at ``scheduler`` or on a new local cluster.

    Dask workers import pathbench and rebuild the plugins by name from the
    workspace path that travels with each job (the path must be valid on the
    workers). With a timeout each job runs in a child interpreter on its
    worker, killed at the deadline, since Dask cannot stop a running task;
    the limit counts from the start of the run in that child, as in the
    local pool (not the child's start nor its imports).
    """

    def __init__(
        self,
        workers: int | None = None,
        *,
        scheduler: str | None = None,
        workspace: str | None = None,
        timeout: float | None = None,
    ):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise InfrastructureError(
                '--executor dask needs Dask distributed: pip install "pathbench[dask]"'
            ) from None

        self.timeout = timeout
        self.cluster = None
        self.scheduler = scheduler
        if scheduler:
            try:
                self.client = Client(scheduler)
            except (OSError, TimeoutError, ValueError) as exc:
                raise InfrastructureError(
                    f"cannot reach the Dask scheduler at {scheduler} ({_first_line(exc)}); "
                    "start it or correct --scheduler, or leave --scheduler out to run "
                    "on a new local cluster"
                ) from None
        else:
            self.cluster = LocalCluster(
                n_workers=workers or os.cpu_count() or 1,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
            )
            self.client = Client(self.cluster)

    def run(self, jobs: Iterable[Job]) -> Iterator[tuple[Job, Outcome]]:
        from distributed import as_completed

        try:
            from distributed import KilledWorker
        except ImportError:  # older distributed
            from distributed.scheduler import KilledWorker

        futures = {}
        for job in jobs:
            future = self.client.submit(
                execute_job_isolated,
                job,
                job.timeout if job.timeout is not None else self.timeout,
                pure=False,
                key=f"pathbench-{job.config_hash}-{job.problem}-{job.algorithm}-{job.run}-{time.time_ns()}",
            )
            futures[future] = job
        try:
            for future in as_completed(futures):
                job = futures[future]
                # A task's own exception is the run's failure ("error"); a
                # cancelled or lost future is Dask's, and the run is not done.
                if future.status == "error":
                    exc = future.exception()
                    if isinstance(exc, KilledWorker):
                        error = (
                            "the run killed every Dask worker that ran it "
                            f"(distributed's KilledWorker: {exc})"
                        )
                    else:
                        error = "".join(traceback.format_exception(exc))
                    outcome = failed(job, error)
                elif future.status == "finished":
                    try:
                        outcome = future.result()
                    except Exception as exc:  # lost between the status and the result
                        raise self._lost(len(futures), exc) from None
                else:
                    raise self._lost(len(futures), None)
                del futures[future]
                yield job, outcome
        finally:
            if futures:
                try:
                    self.client.cancel(list(futures))
                except Exception:  # the scheduler is gone: nothing left to cancel
                    pass

    def _lost(self, pending: int, exc: BaseException | None) -> InfrastructureError:
        import logging

        # The client's own reconnection attempts would log tracebacks from here on.
        logging.getLogger("distributed.client").setLevel(logging.CRITICAL)
        where = f"the Dask scheduler at {self.scheduler}" if self.scheduler else "the Dask cluster"
        why = f" ({_first_line(exc)})" if exc is not None else ""
        return InfrastructureError(
            f"lost {where}{why}; {pending} unfinished run(s) were not recorded and "
            "the same command runs them once the scheduler is back"
        )

    def close(self) -> None:
        try:
            self.client.close(timeout=10)
        except Exception:  # a lost scheduler: the client is closed already
            pass
        if self.cluster is not None:
            self.cluster.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


def _local_executor(*, workers, scheduler, workspace, timeout) -> Executor:
    if scheduler:
        raise ValueError("--scheduler needs --executor dask")
    workers = workers or os.cpu_count() or 1
    # Even one worker is a child process: a run that crashes its interpreter
    # (a segfault, os._exit) is then recorded as failed, never ends the study.
    return ProcessPoolExecutor(workers, workspace=workspace, timeout=timeout)


def _dask_executor(*, workers, scheduler, workspace, timeout) -> Executor:
    return DaskExecutor(workers, scheduler=scheduler, workspace=workspace, timeout=timeout)


#: The executors ``pathbench run --executor`` offers, by name: each builds an
#: :class:`Executor` from ``workers``, ``scheduler``, ``workspace`` and ``timeout``.
EXECUTORS: dict[str, Callable[..., Executor]] = {
    "local": _local_executor,
    "dask": _dask_executor,
}


def executor_factory(kind: str, workspace: str | None = None) -> Callable[..., Executor]:
    """The factory of the executor named ``kind``, pathbench's own or one a plugin of the
    workspace registered; UnknownNameError (with the closest) else."""
    from ..registry import DuplicatePluginError, get_registry

    registry = get_registry(workspace)
    registered = registry.executors()
    for name in registered:
        if name in EXECUTORS:
            raise DuplicatePluginError(
                f"two executors named {name!r}: one of pathbench, one from "
                f"{registry.executor_source(name)}"
            )
    known = EXECUTORS | registered
    try:
        return known[kind]
    except (KeyError, TypeError):
        raise UnknownNameError("executor", str(kind), list(known)) from None


def make_executor(
    kind: str = "local",
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    workspace: str | None = None,
    timeout: float | None = None,
) -> Executor:
    """The executor named ``kind`` (a key of :data:`EXECUTORS`)."""
    return executor_factory(kind, workspace)(
        workers=workers, scheduler=scheduler, workspace=workspace, timeout=timeout
    )
