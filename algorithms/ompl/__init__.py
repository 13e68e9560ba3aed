"""OMPL's sampling-based planners as pathbench algorithms (needs the optional ``ompl`` package).

Without ``ompl`` installed the plugin offers nothing and leaves a note for
``pathbench list`` saying how to install it.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator

__all__ = ["INSTALL_NOTE", "available", "register"]

INSTALL_NOTE = (
    "OMPL planners (ompl-rrtstar, ompl-informed-rrtstar, ompl-bitstar, ompl-aorrtc, ompl-fmt, "
    "ompl-rrtconnect) need the ompl package: pip install 'pathbench[ompl]'"
)


def available() -> bool:
    """Whether the ``ompl`` Python bindings can be imported.

    Ctrl-C is held back while they load: a KeyboardInterrupt raised inside
    the C++ module's initialisation aborts the interpreter (``terminate``)
    instead of unwinding. The signal is delivered as soon as the import ends.
    """
    with _sigint_deferred():
        try:
            import ompl.base  # noqa: F401
            import ompl.geometric  # noqa: F401
        except ImportError:
            return False
    return True


@contextlib.contextmanager
def _sigint_deferred() -> Iterator[None]:
    """Hold a Ctrl-C that arrives during the block and raise it when the block ends.

    Only in the main thread, where Python runs signal handlers; elsewhere the
    block runs as it is.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if caught and callable(previous):
        previous(signal.SIGINT, None)


def register(registry) -> None:
    if not available():
        add_note = getattr(registry, "add_note", None)
        if add_note is not None:
            add_note(INSTALL_NOTE)
        return
    from .solver import ALGORITHMS

    for cls in ALGORITHMS:
        registry.add_algorithm(cls.name, cls)
