"""Processes that die with the runner: a worker must not outlive the process that started it.

:func:`watch_pipe` is for pool workers: the runner keeps the writing end of a
pipe it never writes to, the worker a thread blocked reading the other end;
when the runner is gone for any reason (SIGKILL included) the read ends and
the worker kills itself, whatever its job is doing. :func:`watch_parent` is
for child interpreters whose parent cannot hand them a pipe: a thread that
polls the parent's pid. On Linux both also ask the kernel
(``PR_SET_PDEATHSIG``) to kill the process when its parent dies.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from collections.abc import Collection

__all__ = [
    "watch_pipe",
    "watch_parent",
    "kill_on_parent_death",
    "lead_process_group",
    "become_subreaper",
    "children",
    "end_children",
]


def _die() -> None:
    # A process that leads its own process group (a pool worker, a child interpreter)
    # takes what its runs started with it.
    if hasattr(os, "killpg") and os.getpgid(0) == os.getpid():
        os.killpg(os.getpid(), signal.SIGKILL)
    os.kill(os.getpid(), signal.SIGKILL)


def lead_process_group() -> None:
    """Make this process the leader of a new process group (where the system has them), so
    that the processes its runs start, and theirs, can be ended together."""
    if hasattr(os, "setpgid"):
        try:
            os.setpgid(0, 0)
        except OSError:
            pass


def become_subreaper() -> bool:
    """Ask Linux to re-parent this process's orphaned descendants to it (instead of init),
    so that what a run left behind can still be found and ended; False where unavailable."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        PR_SET_CHILD_SUBREAPER = 36
        return libc.prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def children() -> set[int]:
    """The pids of this process's children (Linux's /proc; empty elsewhere)."""
    me = os.getpid()
    found: set[int] = set()
    try:
        tasks = os.listdir(f"/proc/{me}/task")
    except OSError:
        return found
    for task in tasks:
        try:
            with open(f"/proc/{me}/task/{task}/children") as fh:
                found.update(int(pid) for pid in fh.read().split())
        except (OSError, ValueError):
            continue
    return found


def end_children(keep: Collection[int] = ()) -> int:
    """Kill and reap every child of this process but those in ``keep``, again until none is
    left (a killed child's own children come back to a subreaper); how many were ended."""
    ended = 0
    for _ in range(64):
        extra = children() - set(keep)
        if not extra:
            break
        for pid in extra:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        for pid in extra:
            try:
                os.waitpid(pid, 0)
            except ChildProcessError:
                pass
        ended += len(extra)
    return ended


def kill_on_parent_death() -> bool:
    """Ask Linux to SIGKILL this process when its parent dies; False where unavailable."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        PR_SET_PDEATHSIG = 1
        return libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def watch_pipe(reader) -> None:
    """Kill this process once ``reader`` (a multiprocessing Connection) reaches end of file."""

    def watch():
        try:
            while True:
                reader.recv_bytes()  # nothing is ever sent: returns only at EOF
        except (EOFError, OSError):
            pass
        _die()

    threading.Thread(target=watch, name="pathbench-lifeline", daemon=True).start()


def watch_parent(parent: int, interval: float = 0.5) -> None:
    """Kill this process once its parent is no longer ``parent`` (it died)."""
    kill_on_parent_death()
    if os.getppid() != parent:
        _die()

    def watch():
        while True:
            time.sleep(interval)
            if os.getppid() != parent:
                _die()

    threading.Thread(target=watch, name="pathbench-lifeline", daemon=True).start()
