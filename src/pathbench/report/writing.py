"""Writing a report's figures, in two processes where the platform forks.

Drawing and writing the figures is most of a report's time, and each figure
is independent of the others. The figures are written after the text and
tables are known: on a platform with ``fork`` the list is split between this
process and forked children (which inherit the figures' builders, so nothing
is pickled); elsewhere, in a daemonic process, or for a single figure, they
are written here one after another. The files do not depend on which
process wrote them (the figures' SVG ids are salted, PNGs carry no date).

While a report is built Python's cyclic garbage collector is paused
(:func:`gc_paused`): matplotlib makes many objects, and each automatic pass
of the collector walks every object alive, pandas' and matplotlib's own
included, so that about a tenth of the time went into it. The cycles a
figure leaves are collected after it is written, in one pass over the
objects made since the previous one.
"""

from __future__ import annotations

import contextlib
import gc
import multiprocessing
import os
import traceback
import warnings
from collections.abc import Iterator
from pathlib import Path

from . import figures as fig

__all__ = ["FigureJob", "figure_paths", "write_figures", "default_workers", "gc_paused"]

#: (file name without suffix, a Figure or a callable building one).
FigureJob = tuple


def figure_paths(folder: Path, name: str) -> dict[str, Path]:
    """Where :func:`pathbench.report.figures.save_figure` writes ``name``."""
    return {ext: folder / f"{name}.{ext}" for ext in fig.FIGURE_FORMATS}


def default_workers() -> int:
    """Two processes where there are at least two cores and about one of them is idle
    (the load average of the last minute is at most the cores less one), else one: on a
    busy machine a second process only competes with the first."""
    cores = os.cpu_count() or 1
    try:
        load = os.getloadavg()[0]
    except (AttributeError, OSError):  # not on this platform
        load = 0.0
    return 2 if cores >= 2 and load <= cores - 1 else 1


@contextlib.contextmanager
def gc_paused() -> Iterator[None]:
    """Pause the automatic garbage collection inside the block (restored after it, as it
    was); :func:`write_figures` collects what each figure leaves."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def _can_fork() -> bool:
    return (
        "fork" in multiprocessing.get_all_start_methods()
        and not multiprocessing.current_process().daemon
    )


def _write(jobs, folder: Path) -> None:
    for name, figure in jobs:
        if callable(figure):
            figure = figure()
        fig.save_figure(figure, folder, name)
        del figure
        gc.collect(0)  # the figure's cycles, among the objects made since the last pass


def _child(jobs, folder: Path, connection) -> None:
    try:
        _write(jobs, folder)
        connection.send(None)
    except BaseException:  # reported to the parent, which raises it
        connection.send(traceback.format_exc())
    finally:
        connection.close()


def write_figures(jobs: list, folder: Path, workers: int = 1) -> None:
    """Build and write every ``(name, figure or builder)`` of ``jobs`` into ``folder``,
    split over ``workers`` processes when forking is possible."""
    folder.mkdir(parents=True, exist_ok=True)
    workers = max(1, min(int(workers), len(jobs)))
    if workers == 1 or not _can_fork():
        _write(jobs, folder)
        return
    context = multiprocessing.get_context("fork")
    batches = [jobs[i::workers] for i in range(workers)]
    children = []
    with warnings.catch_warnings():
        # Python 3.12+ warns of fork() in a process with threads; the children only draw
        # with matplotlib and exit, taking no lock another thread may hold.
        warnings.filterwarnings(
            "ignore",
            message=".*use of fork\\(\\) may lead to deadlocks",
            category=DeprecationWarning,
        )
        for batch in batches[1:]:
            reader, writer = context.Pipe(duplex=False)
            process = context.Process(target=_child, args=(batch, folder, writer))
            process.start()
            writer.close()
            children.append((process, reader))
    errors = []
    try:
        _write(batches[0], folder)
    finally:
        for process, reader in children:
            try:
                message = reader.recv()
            except EOFError:
                message = f"the process writing figures exited with code {process.exitcode}"
            process.join()
            reader.close()
            if message is not None:
                errors.append(message)
    if errors:
        raise RuntimeError("writing the report's figures failed:\n" + "\n".join(errors))
