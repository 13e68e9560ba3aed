"""Running a study: jobs out to an executor, outcomes into the store, resumable.

The runner validates the study, opens (or creates) the store in the output
folder, refuses a store written by a different configuration, skips every
run already recorded, and commits each outcome as it arrives. Ctrl-C stops
the executor and keeps every run committed so far. Reference fronts (see
:mod:`pathbench.study.references`) are brought up to date before the jobs
start and after they end.

One runner at a time writes to an output folder (:class:`~.store.StoreLock`).
A store that cannot be read or written ends the runner with a
:class:`~.store.StoreError` that names the file and what to do; a failure of
the executor itself (:class:`~.executors.InfrastructureError`) records
nothing for the runs it left undone.
"""

from __future__ import annotations

import datetime as _dt
import shutil
import sqlite3
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import PathbenchError
from .executors import make_executor
from .jobs import declarations, load_average, machine, make_jobs
from .progress import Progress
from .references import finish_references, indicators_of, prepare_references
from .spec import MAX_JOBS, MAX_RUNS, StudySpec, load_study, resolve_workspace, spec_diff
from .store import STORE_NAME, Store, StoreLock, store_error

__all__ = ["ConfigurationChanged", "StudyRun", "Terminated", "run_study", "default_out_dir"]


class Terminated(KeyboardInterrupt):
    """Raised in the runner by SIGTERM (see the ``pathbench run`` command): stop as on Ctrl-C."""


STUDY_COPY = "study.toml"


class ConfigurationChanged(PathbenchError):
    """The output folder holds results of a study configured differently."""

    def __init__(self, out_dir: Path, changes: list[str]):
        self.changes = changes
        listed = "\n".join(f"  {line}" for line in changes) or "  (the configuration hash differs)"
        super().__init__(
            f"{out_dir / STORE_NAME} holds results of a different configuration of this study; "
            f"what changed:\n{listed}\n"
            "Run again with --fresh to move the old results aside and start anew, "
            "or choose another --out folder."
        )


@dataclass
class StudyRun:
    """What one invocation of the runner did."""

    spec: StudySpec
    out_dir: Path
    total: int
    skipped: int
    done: int = 0
    counts: dict[str, int] = field(default_factory=dict)
    problems: list[tuple] = field(default_factory=list)
    interrupted: bool = False
    #: The interruption was a SIGTERM (:class:`Terminated`), not Ctrl-C.
    terminated: bool = False
    wall_time: float = 0.0
    moved_aside: Path | None = None

    @property
    def unsuccessful(self) -> int:
        return self.counts.get("failed", 0) + self.counts.get("timeout", 0)

    @property
    def complete(self) -> bool:
        return not self.interrupted and sum(self.counts.values()) == self.total


def default_out_dir(spec: StudySpec) -> Path:
    return Path("results") / spec.name


def _move_aside(out_dir: Path) -> Path | None:
    """Move the store and the study copy into ``out_dir/previous-<UTC time>/``."""
    names = [STORE_NAME, f"{STORE_NAME}-wal", f"{STORE_NAME}-shm", STUDY_COPY]
    present = [n for n in names if (out_dir / n).exists()]
    if not present:
        return None
    stamp = _dt.datetime.now(_dt.UTC).strftime("%Y%m%dT%H%M%S%fZ")
    target = out_dir / f"previous-{stamp}"
    target.mkdir()
    for name in present:
        shutil.move(str(out_dir / name), str(target / name))
    return target


def run_study(
    study: str | Path,
    *,
    out: str | Path | None = None,
    workers: int | None = None,
    runs: int | None = None,
    executor: str = "local",
    scheduler: str | None = None,
    timeout: float | None = None,
    fresh: bool = False,
    retry_failed: bool = False,
    workspace: str | Path | None = None,
    quiet: bool = False,
    stream=None,
) -> StudyRun:
    """Run (or resume) the study in the file ``study``; returns what was done.

    ``runs`` overrides the study's number of runs (an algorithm that declares itself
    deterministic runs once per problem whatever it is); ``timeout`` (seconds per run,
    from the run's start in its worker) overrides the study's and each algorithm's own.
    ``fresh`` moves earlier results aside into ``previous-<time>/`` inside the
    output folder. ``retry_failed`` runs again the runs recorded as failed or timed out.
    """
    from ..registry import get_registry

    study = Path(study)
    root = resolve_workspace(study, workspace)
    registry = get_registry(root)
    spec = load_study(study, registry)
    if runs is not None and (isinstance(runs, bool) or not isinstance(runs, int) or runs < 1):
        raise PathbenchError(f"--runs must be a positive integer, got {runs!r}")
    if runs is not None and runs > MAX_RUNS:
        raise PathbenchError(
            f"--runs {runs} is beyond the limit of {MAX_RUNS:,} runs per study entry "
            "(a safeguard against a typo exhausting memory)"
        )
    if timeout is not None and not timeout > 0:
        raise PathbenchError(f"--timeout must be a positive number of seconds, got {timeout!r}")
    n_runs = runs if runs is not None else spec.runs
    n_jobs = n_runs * len(spec.problems) * len(spec.algorithms)
    if n_jobs > MAX_JOBS:
        raise PathbenchError(
            f"{study}: {n_runs} runs of {len(spec.problems)} problem(s) and "
            f"{len(spec.algorithms)} algorithm(s) make {n_jobs:,} runs, beyond the limit of "
            f"{MAX_JOBS:,} runs per study; split the study or give fewer runs"
        )
    # The CLI's timeout wins over every entry's own and the study's (see make_jobs).
    declared = declarations(spec, registry)
    out_dir = Path(out) if out is not None else default_out_dir(spec)
    try:
        study_bytes = study.read_bytes()  # the copy is written from these (see below)
    except OSError as exc:
        raise PathbenchError(f"{study}: cannot be read ({exc.strerror or exc})") from None
    if out_dir.exists() and not out_dir.is_dir():
        raise PathbenchError(
            f"--out {out_dir}: is a file, not a folder; name a folder for the results"
        )
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PathbenchError(
            f"--out {out_dir}: the folder cannot be created ({exc.strerror or exc}); "
            "name a folder that can be written"
        ) from None

    # Files SQLite may create beside a store it then cannot use: removed again on failure.
    companions = [out_dir / f"{STORE_NAME}{suffix}" for suffix in ("-wal", "-shm")]
    existed = {p for p in companions if p.exists()}
    with StoreLock(out_dir):
        try:
            return _run_locked(
                study,
                study_bytes,
                spec,
                registry,
                root,
                out_dir,
                n_runs,
                declared,
                executor=executor,
                workers=workers,
                scheduler=scheduler,
                timeout=timeout,
                fresh=fresh,
                retry_failed=retry_failed,
                quiet=quiet,
                stream=stream,
            )
        except sqlite3.Error as exc:
            wal, shm = companions
            if wal not in existed and wal.exists() and wal.stat().st_size == 0:
                wal.unlink()
            if shm not in existed and shm.exists() and not wal.exists():
                shm.unlink()
            raise store_error(out_dir / STORE_NAME, exc) from None


def _run_locked(
    study: Path,
    study_bytes: bytes,
    spec: StudySpec,
    registry,
    root,
    out_dir: Path,
    n_runs: int,
    declared: dict[str, tuple[bool, str]],
    *,
    executor,
    workers,
    scheduler,
    timeout,
    fresh,
    retry_failed,
    quiet,
    stream,
) -> StudyRun:
    """What :func:`run_study` does once the output folder is locked."""
    import time

    moved = _move_aside(out_dir) if fresh else None
    store = Store(out_dir / STORE_NAME)
    try:
        stored_hash = store.get_meta("config_hash")
        if stored_hash is not None and stored_hash != spec.config_hash():
            raise ConfigurationChanged(
                out_dir, spec_diff(store.get_meta("spec"), spec.normalised())
            )
        normalised = spec.normalised()
        normalised["runs"] = max(n_runs, (store.get_meta("spec") or {}).get("runs", 0))
        store.set_meta(
            config_hash=spec.config_hash(),
            spec=normalised,
            study_file=str(study),
            workspace=str(root) if root else None,
            declarations={
                label: {
                    "deterministic": det,
                    "cost_unit": unit,
                    "runs": 1 if det else normalised["runs"],
                }
                for label, (det, unit) in declared.items()
            },
        )
        copy = out_dir / STUDY_COPY
        # From the bytes read at the start: the study may be this very copy,
        # just moved aside by --fresh.
        if not (copy.exists() and copy.samefile(study)):
            try:
                copy.write_bytes(study_bytes)
            except OSError as exc:
                raise store_error(copy, exc) from None
        references = prepare_references(spec, store, registry, source=str(study))

        jobs = make_jobs(
            spec,
            runs=n_runs,
            workspace=str(root) if root else None,
            timeout=timeout,
            declarations=declared,
        )
        keys = {job.key for job in jobs}
        statuses = ("ok",) if retry_failed else ("ok", "failed", "timeout")
        finished = store.finished(statuses) & keys
        todo = [job for job in jobs if job.key not in finished]
        result = StudyRun(spec, out_dir, total=len(jobs), skipped=len(finished), moved_aside=moved)
        start = time.perf_counter()
        if todo:
            workers = min(workers or 0, len(todo)) or None
            if workers is None:
                import os

                workers = min(os.cpu_count() or 1, len(todo))
            pool = make_executor(
                executor,
                workers=workers,
                scheduler=scheduler,
                workspace=str(root) if root else None,
                timeout=timeout if timeout is not None else spec.timeout,
            )
            record = machine()
            record["started_at"] = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
            try:
                with Progress(len(todo), label=spec.name, quiet=quiet, stream=stream) as bar:
                    for job, outcome in pool.run(todo):
                        store.record(
                            job, outcome, indicators_of(references, spec, job.problem, outcome)
                        )
                        result.done += 1
                        bar.update(outcome.status)
            except KeyboardInterrupt as exc:
                result.interrupted = True
                result.terminated = isinstance(exc, Terminated)
            finally:
                pool.close()
                record["load_end"] = load_average()
                record["ended_at"] = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
                record["runs"] = result.done
                store.add_machine(record)
        finish_references(spec, store, registry=registry)
        result.wall_time = time.perf_counter() - start
        result.counts = store.status_counts(keys)
        result.problems = store.problems_of(keys)
        return result
    finally:
        store.close()
