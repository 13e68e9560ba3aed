"""One BLAS thread while many tiny problems are solved (the lines encoding's polishing).

SLSQP on a problem of a few dozen variables calls BLAS and LAPACK on tiny
matrices; OpenBLAS wakes its worker threads for each call, and on a busy
machine their spinning costs several times the work itself in CPU time
(danger-4 in the lines encoding: 0.4 s of CPU with one thread, 2 to 6 s with
the default two on a loaded two-core machine). :func:`one_blas_thread` sets
the OpenBLAS libraries loaded in the process to one thread and restores
their setting on exit. It uses ``threadpoolctl`` when installed; otherwise
it finds the loaded OpenBLAS libraries (Linux: ``/proc/self/maps``) and
calls their ``*_set_num_threads``; where neither works it does nothing (the
results are the same, only the time differs).
"""

from __future__ import annotations

import ctypes
import functools
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = ["one_blas_thread"]

# (getter, setter) names exported by OpenBLAS builds (plain, 64-bit-integer, scipy's wheels).
_SYMBOLS = (
    ("openblas_get_num_threads", "openblas_set_num_threads"),
    ("openblas_get_num_threads64_", "openblas_set_num_threads64_"),
    ("scipy_openblas_get_num_threads", "scipy_openblas_set_num_threads"),
    ("scipy_openblas_get_num_threads64_", "scipy_openblas_set_num_threads64_"),
)


@functools.cache
def _controls() -> tuple[tuple[Callable[[], int], Callable[[int], None]], ...]:
    maps = Path("/proc/self/maps")
    try:
        text = maps.read_text()
    except OSError:
        return ()
    paths = sorted({line.split()[-1] for line in text.splitlines() if "openblas" in line.lower()})
    out = []
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for get_name, set_name in _SYMBOLS:
            get, put = getattr(lib, get_name, None), getattr(lib, set_name, None)
            if get is not None and put is not None:
                get.restype = ctypes.c_int
                put.argtypes = [ctypes.c_int]
                out.append((get, put))
                break
    return tuple(out)


@contextmanager
def one_blas_thread() -> Iterator[None]:
    """Run the body with one BLAS thread (see the module)."""
    try:
        from threadpoolctl import threadpool_limits  # type: ignore[import-not-found]
    except ImportError:
        threadpool_limits = None
    if threadpool_limits is not None:
        with threadpool_limits(limits=1, user_api="blas"):
            yield
        return
    controls = _controls()
    before = [get() for get, _ in controls]
    for _, put in controls:
        put(1)
    try:
        yield
    finally:
        for (_, put), n in zip(controls, before, strict=True):
            put(n)
