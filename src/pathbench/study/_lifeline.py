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

__all__ = ["watch_pipe", "watch_parent", "kill_on_parent_death"]


def _die() -> None:
    os.kill(os.getpid(), signal.SIGKILL)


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
