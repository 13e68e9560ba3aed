"""Compiled evaluation kernels of the path problem, each with a NumPy reference.

The kernels:

* :func:`polyline_length_danger`: length and danger degree of general
  polylines ``(N, V, 2)`` in world coordinates (any encoding);
* :func:`convex_length` and :func:`convex_length_indexed`: the length of
  segments inside convex parts (the polygon worlds' half-plane clip), the
  second with candidates from a uniform grid over the parts
  (:func:`part_index`, two :func:`part_grid`), whose cost grows with the grid cells a segment
  passes rather than with the parts whose bounding boxes meet its own;
* :func:`band_walk`: the raster's row-band walk (``Raster._band_walk``);
* :func:`evaluate_lines`: the whole evaluation of the paper's encoding
  (ordinates on the lines of the S-T frame) in one pass over each path:
  its vertices in world coordinates, their length and the squared distance
  to each source as the polyline kernel computes them, the blocked degree
  ``cr`` from the occupancy grid's prefix sums and the collision mask,
  without temporaries (the danger grade then takes one NumPy ``exp`` over
  the ``(N, K)`` arguments). Its reference is the NumPy code of
  :meth:`PathPlanningProblem._evaluate` (the world's evaluator on
  ``to_world``, and the grid). ``PATHBENCH_LINES_ROUNDING=fast`` trades
  NumPy's bits for speed there (:func:`lines_rounding`).

The compiled twins need numba (``pip install "pathbench[fast]"``). Which
implementation runs is chosen by the environment variable
``PATHBENCH_KERNELS``: ``auto`` (the default: numba when it can be imported,
NumPy otherwise), ``numpy`` (always the reference) or ``numba`` (an error
when numba is missing). It is read at every call, so a test or a run can
switch it at any time.

What the compiled code gives, against the NumPy reference: the same bits.
The kernels do the reference's operations in its order (no fused
multiply-adds where NumPy has none, NumPy's pairwise summation of the
segment lengths, the C library's ``hypot`` as NumPy calls it, the world
vertices rounded as NumPy's matrix product rounds them, see
:func:`_frame_rounding`), and leave the one step whose routine differs to
NumPy itself: ``exp`` of the danger grades (NumPy's is its own vectorised
routine), one call per batch on the arguments the kernels computed. So a
run gives the same numbers whether numba is installed or not (the tests
compare bit for bit; a platform whose numba and NumPy reached different
``hypot`` routines, or whose BLAS rounds a 2 x 2 product in another order,
would differ in the last bits of a length or a danger, within the 1e-15
relative the tests also state).

Compilation is cached on disk (numba's ``cache=True``; when the package
folder is read-only numba writes to its user-wide cache folder, and when no
folder is writable the kernels are compiled in memory for the process). The
first use in a process loads or compiles them: :func:`warm_up` does that
ahead of time (a path problem's ``warm_up``, which
:meth:`pathbench.Algorithm.run` calls before a run's clocks start, so no
run's measured time includes it; building a problem does not import numba).
The kernels run on one thread: studies run jobs in parallel processes already.
"""

from __future__ import annotations

import hashlib
import math
import os
import sys
import threading
import types
from pathlib import Path
from typing import NamedTuple

import numpy as np

__all__ = [
    "BACKENDS",
    "ENV",
    "backend",
    "convex_length",
    "band_walk",
    "convex_length_indexed",
    "part_grid",
    "part_index",
    "near_lines",
    "evaluate_lines",
    "lines_rounding",
    "numba_available",
    "polyline_length_danger",
    "polyline_length_danger_numpy",
    "warm_up",
]

ENV = "PATHBENCH_KERNELS"
BACKENDS = ("auto", "numpy", "numba")
_BLOCK_ROWS = 4096
_PAIRWISE_BLOCK = 128  # NumPy's block size of pairwise summation

_lock = threading.Lock()
_compiled = None  # the namespace of compiled functions once built, False when numba is missing
# The last value of PATHBENCH_KERNELS read and what it chose.
_UNREAD = object()  # no entry read yet (an unset variable reads as None)
_resolved: tuple[object, str] = (_UNREAD, "")


# -- choosing the implementation ----------------------------------------------------


def numba_available() -> bool:
    """Whether the compiled kernels can be built (numba imports)."""
    return _kernels() is not None


# The switches' keys in the mapping behind os.environ (CPython: encoded names).
try:
    _ENVIRONMENT_KEYS = {
        name: os.environ.encodekey(name) for name in (ENV, "PATHBENCH_LINES_ROUNDING")
    }
except AttributeError:  # another Python: os.environ.get
    _ENVIRONMENT_KEYS = {}


def _raw_environment(name: str):
    """The entry ``name`` of the environment as ``os.environ`` holds it (None when unset): in
    CPython from the mapping behind ``os.environ`` by its encoded key, a tenth of the time of
    ``os.environ.get`` (which decodes), as these switches are read at every call."""
    key = _ENVIRONMENT_KEYS.get(name)
    data = getattr(os.environ, "_data", None)
    if key is None or not isinstance(data, dict):
        return os.environ.get(name)
    return data.get(key)


def backend() -> str:
    """The implementation that runs now: ``"numba"`` or ``"numpy"`` (see ``PATHBENCH_KERNELS``)."""
    global _resolved
    raw = _raw_environment(ENV)
    if raw == _resolved[0]:
        return _resolved[1]
    value = os.environ.get(ENV, "")
    choice = value.strip().lower() or "auto"
    if choice == "numpy":
        chosen = "numpy"
    elif choice == "auto":
        chosen = "numba" if numba_available() else "numpy"
    elif choice == "numba":
        if not numba_available():
            from pathbench.errors import ValidationError

            raise ValidationError(
                [
                    f'{ENV}=numba: numba is not installed (pip install "pathbench[fast]"), '
                    f"or set {ENV}=numpy"
                ]
            )
        chosen = "numba"
    else:
        from pathbench.errors import ValidationError, did_you_mean

        hint = did_you_mean(choice, BACKENDS)
        raise ValidationError(
            [f"{ENV}={value!r} is not one of {', '.join(repr(b) for b in BACKENDS)}{hint}"]
        )
    _resolved = (raw, chosen)
    return chosen


ROUNDING_ENV = "PATHBENCH_LINES_ROUNDING"
ROUNDINGS = ("numpy", "fast")
_rounding: tuple[object, str] = (_UNREAD, "")  # the last entry read and what it chose
# Stand-ins for the grade arrays the fast rounding does not use.
_NO_GRADES = np.empty((0, 0))
_NO_CASES = np.empty((0, 0), dtype=np.int8)


def lines_rounding() -> str:
    """How the compiled lines kernel rounds: ``"numpy"`` or ``"fast"`` (the environment).

    ``PATHBENCH_LINES_ROUNDING``: ``numpy`` (the default), NumPy's bits (the
    module note); ``fast``, the segment lengths by ``sqrt`` and ``exp`` in
    the kernel's own pass (see :func:`evaluate_lines`): G and collisions
    the same, F within 1e-15 relative of NumPy's, up to about twice as fast
    (``benchmarks/bench_bound.py``). Read at every call, as
    ``PATHBENCH_KERNELS`` is.
    """
    global _rounding
    raw = _raw_environment(ROUNDING_ENV)
    if raw == _rounding[0]:
        return _rounding[1]
    value = os.environ.get(ROUNDING_ENV, "")
    choice = value.strip().lower() or "numpy"
    if choice not in ROUNDINGS:
        from pathbench.errors import ValidationError, did_you_mean

        hint = did_you_mean(choice, ROUNDINGS)
        raise ValidationError(
            [
                f"{ROUNDING_ENV}={value!r} is not one of "
                f"{', '.join(repr(r) for r in ROUNDINGS)}{hint}"
            ]
        )
    _rounding = (raw, choice)
    return choice


WARM_GROUPS = ("lines", "world")


def warm_up(*groups: str) -> None:
    """Load (or compile) kernels now if the compiled backend is in use; else nothing.

    ``groups``: ``"lines"`` (the paper encoding's pass) and/or ``"world"``
    (the polyline length and danger, the polygon clip); none means both. A
    problem warms the groups its evaluation uses when it is built; any other
    kernel loads on its first call.
    """
    if backend() != "numba":
        return
    wanted = set(groups or WARM_GROUPS)
    unknown = wanted - set(WARM_GROUPS)
    if unknown:
        raise ValueError(f"unknown kernel groups {sorted(unknown)}; known: {WARM_GROUPS}")
    k = _kernels()
    if wanted <= k.warm:
        return
    with _lock:
        # One tiny call per kernel and argument type compiles or loads it.
        points = np.zeros((1, 2, 2))
        points[0, 1] = 1.0
        if "lines" in wanted - k.warm:
            X = np.zeros((1, 1))
            F, G, col = np.empty((1, 2)), np.empty((1, 1)), np.empty((1, 1), dtype=np.bool_)
            frame = np.array([1.0, 0.0, 0.0, 1.0, 0.0, 0.0, -1.0, 1.0, 2.0, 1.0, 1.0])
            graded, case = np.empty((1, 1)), np.empty((1, 1), dtype=np.int8)
            k.lines(
                X,
                np.array([0.0, 0.5, 1.0]),
                frame,
                np.array([[0.0], [0.0], [0.1], [1.0]]),
                np.zeros(6, dtype=np.int64),
                F,
                G,
                col,
                graded,
                case,
                False,
            )
            k.largest_grade_into(graded, case, F)
            k.frame_points(points, np.eye(2), np.zeros(2), 1.0, np.empty_like(points))
            k.warm.add("lines")
        if "world" in wanted - k.warm:
            _polyline_compiled(k, points, np.zeros((1, 2)), np.zeros(1), np.ones(1), 1.0)
            seg = np.zeros((1, 2))
            k.convex(
                seg,
                seg,
                seg,
                np.zeros(1),
                np.zeros((1, 1, 2)),
                np.ones((1, 1)),
                np.zeros((1, 4)),
                0.0,
                np.zeros(0, dtype=np.int64),
                np.zeros(0, dtype=np.int64),
                np.empty(1),
            )
            k.near_lines(seg, seg, np.zeros(1), seg, seg, 0.0, np.empty(1, dtype=np.bool_))
            one = np.zeros((2, 2), dtype=np.bool_)
            k.band_walk(
                np.full((1, 2), 0.5),
                np.full((1, 2), 0.5),
                1,
                1,
                np.zeros(3, dtype=np.float32),
                np.zeros(3, dtype=np.int8),
                np.zeros(6, dtype=np.int16),
                np.zeros(6, dtype=np.int8),
                one[:, :1].copy(),
                np.zeros((2, 2), dtype=np.float32),
                one,
                np.zeros((2, 3), dtype=np.int32),
                0.0,
                np.empty(1),
                np.empty(1),
            )
            grid = part_grid(
                np.array([[0.0, 0.0, 1.0, 1.0]]), 0.0, np.zeros((1, 1, 2)), np.ones((1, 1))
            )
            k.convex_grid(seg, seg, seg, np.zeros(1), 0.0, 0, *grid.kernel_args(), np.empty(1))
            k.warm.add("world")


# -- polylines: the NumPy reference ------------------------------------------------


def _check_polylines(points, positions, d_min, d_max, beta):
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 3 or points.shape[2] != 2 or points.shape[1] < 2:
        raise ValueError(f"points must have shape (N, V >= 2, 2), got {points.shape}")
    positions = np.asarray(positions, dtype=np.float64).reshape(-1, 2)
    k = positions.shape[0]
    d_min = np.asarray(d_min, dtype=np.float64).reshape(-1)
    d_max = np.asarray(d_max, dtype=np.float64).reshape(-1)
    if d_min.shape != (k,) or d_max.shape != (k,):
        raise ValueError(
            f"d_min and d_max must have one value per source ({k}), got {d_min.shape[0]} "
            f"and {d_max.shape[0]}"
        )
    beta = float(beta)
    if not beta > 0:
        raise ValueError(f"beta must be > 0, got {beta!r}")
    return points, positions, d_min, d_max, beta


def polyline_length_danger_numpy(points, positions, d_min, d_max, beta):
    """The NumPy reference of :func:`polyline_length_danger` (same arguments, same result)."""
    points, positions, d_min, d_max, beta = _check_polylines(points, positions, d_min, d_max, beta)
    n = points.shape[0]
    length = np.empty(n)
    danger = np.zeros(n)
    for lo in range(0, n, _BLOCK_ROWS):
        hi = min(lo + _BLOCK_ROWS, n)
        P = points[lo:hi]
        seg = P[:, 1:] - P[:, :-1]  # (rows, S, 2)
        dx, dy = seg[..., 0], seg[..., 1]
        length[lo:hi] = np.hypot(dx, dy).sum(axis=1)
        if positions.shape[0] == 0:
            continue
        px = positions[None, :, 0:1] - P[:, None, :-1, 0]  # (rows, K, S)
        py = positions[None, :, 1:2] - P[:, None, :-1, 1]
        sx, sy = dx[:, None, :], dy[:, None, :]
        denom = sx * sx + sy * sy
        t = np.divide(px * sx + py * sy, denom, out=np.zeros(px.shape), where=denom > 0)
        np.clip(t, 0.0, 1.0, out=t)
        gx = px - t * sx
        gy = py - t * sy
        danger[lo:hi] = _danger((gx * gx + gy * gy).min(axis=2), d_min, d_max, beta)
    return length, danger


def _danger(squared, d_min, d_max, beta):
    """The largest ``F_j`` over sources, from the squared distances ``(N, K)`` to them."""
    d = np.sqrt(squared)
    # Clipped so that sources far inside d_min cannot overflow exp; unchanged where used.
    inner = np.clip(d, d_min, d_max)
    graded = np.exp(-beta * (inner - d_min) / (d_max - d_min))
    F = np.where(d <= d_min, 1.0, np.where(d >= d_max, 0.0, graded))
    return F.max(axis=1)


def polyline_length_danger(points, positions, d_min, d_max, beta):
    """Length and danger degree of polylines.

    ``points`` (N, V, 2) float64 polylines (V >= 2 vertices, world
    coordinates); ``positions`` (K, 2), ``d_min`` (K,), ``d_max`` (K,)
    danger sources; ``beta > 0``. Returns ``(length (N,), danger (N,))``:
    length is the sum of the segment lengths; danger is the largest over
    sources j of ``F_j(d_j)``, ``d_j`` the smallest distance from source j to
    any segment of the polyline, with ``F_j(d) = 1`` if ``d <= d_min_j``,
    ``0`` if ``d >= d_max_j`` and ``exp(-beta (d - d_min_j) / (d_max_j -
    d_min_j))`` otherwise; danger is 0 when there are no sources.
    Zero-length segments are allowed (the distance to their point).

    Compiled when ``PATHBENCH_KERNELS`` allows it (module note), else
    :func:`polyline_length_danger_numpy`.
    """
    if backend() == "numpy":
        return polyline_length_danger_numpy(points, positions, d_min, d_max, beta)
    args = _check_polylines(points, positions, d_min, d_max, beta)
    return _polyline_compiled(_kernels(), *args)


def _compiled_danger(k, best, d_min, d_max, beta, out):
    """The danger degrees into ``out`` from the squared distances ``best`` (N, K), overwritten.

    The reference's arithmetic in the kernels, with NumPy's own ``exp`` (a
    vectorised routine of its own, elementwise) on the graded arguments.
    """
    if best.shape[1] == 0:
        out[:] = 0.0
        return
    case = np.empty(best.shape, dtype=np.int8)
    k.grade_arguments(best, d_min, d_max, float(beta), case)
    np.exp(best, out=best)
    k.largest_grade(best, case, out)


def _polyline_compiled(k, points, positions, d_min, d_max, beta):
    n = points.shape[0]
    length, best = np.empty(n), np.empty((n, positions.shape[0]))
    k.polyline(
        np.ascontiguousarray(points),
        np.ascontiguousarray(positions[:, 0]),
        np.ascontiguousarray(positions[:, 1]),
        length,
        best,
    )
    danger = np.empty(n)
    _compiled_danger(k, best, d_min, d_max, beta, danger)
    return length, danger


# -- the paper's encoding ------------------------------------------------------------


def evaluate_lines(problem, X):
    """``(F (N, 2), G (N, 1), collisions (N, m))`` of ordinates ``X`` (N, m), compiled.

    One pass over each path gives everything: its vertices in world
    coordinates (as :meth:`Frame.to_world` rounds them, see
    :func:`_frame_rounding`), the length and the squared distance from each
    source as :func:`polyline_length_danger` computes them on those
    vertices, and the blocked degree ``cr`` and the collisions from the
    ordinates and the grid's prefix sums, as the NumPy code of
    :meth:`PathPlanningProblem._evaluate` does; the danger degree follows
    with NumPy's ``exp`` (see :func:`_compiled_danger`).

    With ``PATHBENCH_LINES_ROUNDING=fast`` (:func:`lines_rounding`) the same
    pass takes each segment's length as ``sqrt(dx^2 + dy^2)`` instead of
    the C library's ``hypot`` and the grades' ``exp`` from the C library in
    the pass, instead of NumPy's: G and the collisions are the same, F
    differs from NumPy's in the last bits (each length and ``exp`` within
    an ulp or two; within 1e-15 relative).
    """
    X = np.ascontiguousarray(X, dtype=np.float64)
    n, m = X.shape
    args = problem.__dict__.get("_lines_kernel_args")
    if args is None:
        args = problem.__dict__["_lines_kernel_args"] = _lines_arguments(problem)
    x_lines, frame, sources, prefix = args
    F = np.empty((n, 2))
    G = np.empty((n, 1))
    collisions = np.empty((n, m), dtype=np.bool_)
    k = _kernels()
    if lines_rounding() == "fast":
        k.lines(X, x_lines, frame, sources, prefix, F, G, collisions, _NO_GRADES, _NO_CASES, True)
        return F, G, collisions
    graded = np.empty((n, sources.shape[1]))
    case = np.empty((n, sources.shape[1]), dtype=np.int8)
    k.lines(X, x_lines, frame, sources, prefix, F, G, collisions, graded, case, False)
    if sources.shape[1]:
        np.exp(graded, out=graded)
        k.largest_grade_into(graded, case, F)
    else:
        F[:, 1] = 0.0
    return F, G, collisions


def _lines_arguments(problem) -> tuple:
    """The problem's constants as the lines kernel takes them (computed once per problem).

    ``frame``: the S-T frame's rotation (row-major), origin, the grid band's
    bounds and rows, the danger's beta and whether the frame's rounding is
    fused (:func:`_frame_rounding`); ``sources``: rows x, y, d_min, d_max.
    """
    low, up = problem.y_bounds
    f = problem.frame
    frame = np.array([*f.rotation.ravel(), *f.origin, low, up, problem.n_rows, problem.beta, 0.0])
    frame[-1] = _frame_rounding(problem)
    s = problem.sources
    sources = np.ascontiguousarray(
        np.vstack([s.positions[:, 0], s.positions[:, 1], s.d_min, s.d_max]), dtype=np.float64
    ).reshape(4, -1)
    return (
        np.ascontiguousarray(problem.x_lines, dtype=np.float64),
        frame,
        sources,
        np.ascontiguousarray(problem._prefix_flat, dtype=np.int64),
    )


def _frame_rounding(problem) -> float:
    """1.0 when NumPy's ``to_world`` rounds ``x r0 + y r1`` as ``fma(y, r1, x r0)``, else 0.0.

    ``Frame.to_world`` is a matrix product, which NumPy hands to its BLAS:
    one whose kernels use fused multiply-adds rounds each coordinate once
    less than two products and a sum. Which one this NumPy does is found
    on a probe batch of the problem's own frame and shape; the lines kernel
    then rounds the same way, so its world vertices are NumPy's bit for bit
    (when neither form matches, a BLAS of another order, they differ in the
    last bit, within the tolerance the tests state).
    """
    k = _kernels()
    rng = np.random.default_rng(0)
    low, up = problem.y_bounds
    X = rng.uniform(low, up, (64, problem.m))
    expected = problem.to_world(X)
    matches = []
    for fused in (1.0, 0.0):
        got = np.empty_like(expected)
        k.frame_points(
            np.ascontiguousarray(problem.waypoints_st(X)),
            np.ascontiguousarray(problem.frame.rotation, dtype=np.float64),
            np.ascontiguousarray(problem.frame.origin, dtype=np.float64),
            fused,
            got,
        )
        matches.append(np.count_nonzero(got == expected))
    return 1.0 if matches[0] >= matches[1] else 0.0


# -- blocked length inside convex obstacles ---------------------------------------------


def _f64(values) -> np.ndarray:
    """``values`` as a C-contiguous float64 array, as the compiled kernels take them."""
    return np.ascontiguousarray(values, dtype=np.float64)


def convex_length(a, b, d, seg_len, normals, offsets, bbox, tolerance, candidates=None):
    """Length of each segment ``a[i] -> b[i]`` inside the open interiors of convex parts, compiled.

    The compiled twin of the half-plane clip of ``World._polygon_length``
    (``_ConvexSet.intervals`` on the candidates of each part, the fractions
    summed per segment in the parts' order and multiplied by the segment's
    length), bit for bit: ``d = b - a``, ``seg_len`` its length; ``normals``
    ``(P, E, 2)``, ``offsets`` ``(P, E)`` the parts' padded half-planes,
    ``bbox`` ``(P, 4)`` their bounding boxes; ``tolerance`` the boundary
    band. ``candidates``: None to test every part's bounding box against the
    segment's, else ``(segment, part)`` index pairs to clip (an R-tree's
    answer, for many parts).
    """
    m = len(a)
    out = np.empty(m)
    if candidates is None:
        ptr, parts = np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    else:
        seg_idx, part_idx = candidates
        order = np.lexsort((part_idx, seg_idx))
        parts = np.ascontiguousarray(np.asarray(part_idx)[order], dtype=np.int64)
        ptr = np.zeros(m + 1, dtype=np.int64)
        np.cumsum(np.bincount(np.asarray(seg_idx), minlength=m), out=ptr[1:])
    _kernels().convex(
        _f64(a),
        _f64(b),
        _f64(d),
        _f64(seg_len),
        _f64(normals),
        _f64(offsets),
        _f64(bbox),
        float(tolerance),
        ptr,
        parts,
        out,
    )
    return out


class PartGrid(NamedTuple):
    """A uniform grid over the convex parts' bounding boxes: which parts each cell meets.

    ``frame``: the grid's lower-left corner x, y, its cell side, its columns
    and rows, the margin its cells were widened by and the number of parts.
    The parts are renumbered along the grid (by the column, then the row, of
    their boxes' lower-left corner), so the parts near each other in the world
    are near each other in memory: ``rank`` ``(P,)`` gives each renumbered
    part's original index, ``normals`` and ``offsets`` its half-planes (the
    parts' own, so the clip is the same). The cells are stored column by
    column (cell ``column * rows + row``), so the cells a segment passes in a
    column are one run of the lists: ``ptr`` ``(cells + 1,)`` and ``parts``
    the renumbered parts each cell lists, as ``parts[ptr[c] : ptr[c + 1]]``
    (a CSR list of ``int32``, in increasing order), and per listed part, in
    the same order, ``boxes``: the corners ``(x0, y0, x1, y1)`` of its
    bounding box widened by the margin, in single precision rounded outwards
    (a filter: the clip itself is exact), half the bytes to read.
    """

    frame: np.ndarray
    ptr: np.ndarray
    parts: np.ndarray
    boxes: np.ndarray
    rank: np.ndarray
    normals: np.ndarray
    offsets: np.ndarray

    def kernel_args(self) -> tuple[np.ndarray, ...]:
        """The grid as the compiled ``convex_grid`` takes it, after the segments and the
        axis: frame, ptr, parts, the boxes flat, rank, normals, offsets."""
        return (
            self.frame,
            self.ptr,
            self.parts,
            self.boxes.ravel(),
            self.rank,
            self.normals,
            self.offsets,
        )


# Grid cells per convex part (about; measured in benchmarks/bench_polygons.py), and the
# largest grid built.
_GRID_CELLS_PER_PART = 0.5
_GRID_MAX_CELLS = 1 << 22


def part_grid(bbox, margin: float, normals, offsets) -> PartGrid:
    """The :class:`PartGrid` of parts with bounding boxes ``bbox`` ``(P, 4)``.

    ``normals`` ``(P, E, 2)`` and ``offsets`` ``(P, E)``: the parts'
    half-planes (``_ConvexSet``). A part is listed in every cell its
    bounding box, widened by ``margin``, meets (closed), so a segment that
    enters a part's interior passes a cell that lists it. The cells are
    squares, about ``P / 2`` of them over the boxes' extent.
    """
    bbox = np.asarray(bbox, dtype=np.float64).reshape(-1, 4)
    normals = _f64(normals)
    offsets = _f64(offsets)
    n = len(bbox)
    if n == 0:
        return PartGrid(
            np.array([0.0, 0.0, 1.0, 1.0, 1.0, float(margin), 0.0]),
            np.zeros(2, dtype=np.int64),
            np.zeros(0, dtype=np.int32),
            np.zeros((0, 4), dtype=np.float32),
            np.zeros(0, dtype=np.int64),
            normals[:0],
            offsets[:0],
        )
    x0, y0 = bbox[:, 0].min() - margin, bbox[:, 1].min() - margin
    x1, y1 = bbox[:, 2].max() + margin, bbox[:, 3].max() + margin
    width, height = max(x1 - x0, 1e-300), max(y1 - y0, 1e-300)
    cells = min(max(_GRID_CELLS_PER_PART * n, 1.0), _GRID_MAX_CELLS)
    side = math.sqrt(width * height / cells)
    # Not thinner than the extent allows (a long thin extent still gets square cells).
    side = max(side, width / cells, height / cells)
    cols = max(1, min(int(math.ceil(width / side)), _GRID_MAX_CELLS))
    rows = max(1, min(int(math.ceil(height / side)), _GRID_MAX_CELLS // cols))
    side = max(width / cols, height / rows)
    c0 = np.clip(np.floor((bbox[:, 0] - margin - x0) / side), 0, cols - 1).astype(np.int64)
    c1 = np.clip(np.floor((bbox[:, 2] + margin - x0) / side), 0, cols - 1).astype(np.int64)
    r0 = np.clip(np.floor((bbox[:, 1] - margin - y0) / side), 0, rows - 1).astype(np.int64)
    r1 = np.clip(np.floor((bbox[:, 3] + margin - y0) / side), 0, rows - 1).astype(np.int64)
    # Renumbered along the grid: new part k is original part rank[k].
    rank = np.lexsort((np.arange(n), r0, c0)).astype(np.int64)
    c0, c1, r0, r1 = c0[rank], c1[rank], r0[rank], r1[rank]
    nc, nr = c1 - c0 + 1, r1 - r0 + 1
    count = nc * nr
    part = np.repeat(np.arange(n, dtype=np.int64), count)
    first = np.zeros(n, dtype=np.int64)
    np.cumsum(count[:-1], out=first[1:])
    k = np.arange(int(count.sum()), dtype=np.int64) - np.repeat(first, count)
    row = np.repeat(r0, count) + k % np.repeat(nr, count)
    col = np.repeat(c0, count) + k // np.repeat(nr, count)
    cell = col * rows + row
    order = np.argsort(cell, kind="stable")  # parts stay in increasing order within a cell
    ptr = np.zeros(rows * cols + 1, dtype=np.int64)
    np.cumsum(np.bincount(cell, minlength=rows * cols), out=ptr[1:])
    frame = np.array([x0, y0, side, float(cols), float(rows), float(margin), float(n)])
    listed = np.ascontiguousarray(part[order].astype(np.int32))
    box = bbox[rank]
    low = np.column_stack([box[:, 0] - margin, box[:, 1] - margin])
    high = np.column_stack([box[:, 2] + margin, box[:, 3] + margin])
    # In single precision, rounded outwards: each box still holds the widened box.
    low32, high32 = low.astype(np.float32), high.astype(np.float32)
    low32 = np.where(low32 > low, np.nextafter(low32, np.float32(-np.inf)), low32)
    high32 = np.where(high32 < high, np.nextafter(high32, np.float32(np.inf)), high32)
    boxes = np.ascontiguousarray(np.hstack([low32, high32])[listed])
    return PartGrid(
        frame,
        ptr,
        listed,
        boxes,
        rank,
        np.ascontiguousarray(normals[rank]),
        np.ascontiguousarray(offsets[rank]),
    )


class PartIndex(NamedTuple):
    """Two :class:`PartGrid` of the same parts: ``columns`` over (x, y) and ``rows`` over
    (y, x), its half-planes' normals swapped alike. A segment walks the one whose lists it
    reads in fewer runs: ``columns`` when it is steeper than 45 degrees, else ``rows``."""

    columns: PartGrid
    rows: PartGrid


def part_index(bbox, margin: float, normals, offsets) -> PartIndex:
    """The :class:`PartIndex` of parts with bounding boxes ``bbox`` ``(P, 4)`` and half-planes
    ``normals`` ``(P, E, 2)``, ``offsets`` ``(P, E)``."""
    bbox = np.asarray(bbox, dtype=np.float64).reshape(-1, 4)
    normals = _f64(normals)
    return PartIndex(
        part_grid(bbox, margin, normals, offsets),
        part_grid(bbox[:, [1, 0, 3, 2]], margin, normals[..., ::-1], offsets),
    )


def convex_length_indexed(a, b, d, seg_len, tolerance, index: PartIndex):
    """:func:`convex_length` with candidates from a :class:`PartIndex`, compiled.

    Each segment visits the grid cells it passes (widened by the grid's
    margin), in the grid of ``index`` it reads in fewer runs, clips against
    the parts they list whose boxes its line meets, and sums the fractions in
    the parts' order, so the result is :func:`convex_length`'s bit for bit (a
    part the segment does not enter adds nothing either way; in the ``rows``
    grid the clip takes x and y the other way round, and a sum of two
    products rounds the same in either order). Its cost grows with the cells
    a segment passes and the parts listed there, not with the parts whose
    bounding boxes meet the segment's.
    """
    out = np.empty(len(a))
    args = (_f64(a), _f64(b), _f64(d), _f64(seg_len), float(tolerance))
    for axis, grid in enumerate(index):
        _kernels().convex_grid(*args, axis, *grid.kernel_args(), out)
    return out


def band_walk(pa, pb, tables, tolerance):
    """``Raster._band_walk`` compiled: ``(measure, contacts)`` of segments with ``|dv| <= |du|``.

    ``pa``, ``pb`` ``(M, 2)`` the clipped segments in cell units (NaN rows
    empty), ``tables`` the raster's row tables (``Raster._row_tables``).
    Segment by segment, the NumPy walk's arithmetic in its order (the end
    terms from the prefix sums, the crossed lines' terms summed as
    ``np.add.reduceat`` sums them: the first plus the pairwise sum of the
    others; the same contacts), so
    the same bits.
    """
    m = len(pa)
    measure, contacts = np.empty(m), np.empty(m)
    _kernels().band_walk(
        _f64(pa),
        _f64(pb),
        tables["rows"],
        tables["cols"],
        tables["pre"],
        tables["occ"],
        tables["qpre"],
        tables["qocc"],
        tables["both"],
        tables["line_pre"],
        tables["contact_c"],
        tables["contact_pre"],
        float(tolerance),
        measure,
        contacts,
    )
    return measure, contacts


def near_lines(a, d, seg_len, points, directions, tolerance):
    """Whether each segment ``a[i] + t d[i]`` (positive length) has both ends within
    ``tolerance`` of one of the lines ``points[e] + s directions[e]`` (unit directions), compiled.

    The test of ``World._along_diagonals``, in its arithmetic: a segment it
    finds on an inner edge is one this finds.
    """
    out = np.empty(len(a), dtype=np.bool_)
    _kernels().near_lines(
        _f64(a),
        _f64(d),
        _f64(seg_len),
        _f64(points),
        _f64(directions),
        float(tolerance),
        out,
    )
    return out


# -- the kernels (plain Python, compiled by numba) ------------------------------------


def _pairwise_sum(a, n):
    """``a[:n].sum()`` in NumPy's order: pairwise, eight partial sums per block of 128."""
    if n < 8:
        total = 0.0
        for i in range(n):
            total += a[i]
        return total
    if n <= _PAIRWISE_BLOCK:
        r0, r1, r2, r3 = a[0], a[1], a[2], a[3]
        r4, r5, r6, r7 = a[4], a[5], a[6], a[7]
        i = 8
        while i < n - (n % 8):
            r0 += a[i]
            r1 += a[i + 1]
            r2 += a[i + 2]
            r3 += a[i + 3]
            r4 += a[i + 4]
            r5 += a[i + 5]
            r6 += a[i + 6]
            r7 += a[i + 7]
            i += 8
        total = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
        while i < n:
            total += a[i]
            i += 1
        return total
    half = n // 2
    half -= half % 8
    return _pairwise_sum(a, half) + _pairwise_sum(a[half:], n - half)


def _grade_arguments(best, d_min, d_max, beta, case):
    """Turn the squared distances ``best`` (N, K) into ``exp``'s arguments, in place.

    ``case[i, j]`` is 1 where ``F_j = 1`` (``d <= d_min``), 0 where ``F_j = 0``
    (``d >= d_max``) and 2 where ``F_j`` is graded; there ``best[i, j]``
    becomes ``-beta (d - d_min) / (d_max - d_min)`` (the reference's
    arithmetic), elsewhere 0.
    """
    n, k = best.shape
    for i in range(n):
        for j in range(k):
            d = math.sqrt(best[i, j])
            if d <= d_min[j]:
                case[i, j] = 1
                best[i, j] = 0.0
            elif d >= d_max[j]:
                case[i, j] = 0
                best[i, j] = 0.0
            else:
                case[i, j] = 2
                best[i, j] = -beta * (d - d_min[j]) / (d_max[j] - d_min[j])


def _largest_grade(graded, case, out):
    """``out[i]``: the largest ``F_j`` of row ``i``, from the exp of the arguments and the cases."""
    n, k = graded.shape
    for i in range(n):
        top = 0.0
        for j in range(k):
            c = case[i, j]
            f = 1.0 if c == 1 else (graded[i, j] if c == 2 else 0.0)
            if j == 0 or f > top:
                top = f
        out[i] = top


def _polyline_kernel(points, src_x, src_y, length, best):
    n, v = points.shape[0], points.shape[1]
    k = src_x.shape[0]
    seg = np.empty(v - 1)
    for i in range(n):
        for j in range(k):
            best[i, j] = np.inf
        for s in range(v - 1):
            x0, y0 = points[i, s, 0], points[i, s, 1]
            dx = points[i, s + 1, 0] - x0
            dy = points[i, s + 1, 1] - y0
            seg[s] = math.hypot(dx, dy)
            denom = dx * dx + dy * dy
            for j in range(k):
                px = src_x[j] - x0
                py = src_y[j] - y0
                t = (px * dx + py * dy) / denom if denom > 0 else 0.0
                t = min(max(t, 0.0), 1.0)  # selects, not branches: t is random
                gx = px - t * dx
                gy = py - t * dy
                q = gx * gx + gy * gy
                best[i, j] = min(best[i, j], q)
        length[i] = _pairwise_sum(seg, v - 1)


def _row_of(y, low, up, n_rows):
    """The grid row of ordinate ``y``, as :meth:`PathPlanningProblem.rows_of` computes it."""
    r = np.floor((y - low) / (up - low) * n_rows)
    if r < 0.0:
        r = 0.0
    elif r > n_rows - 1:
        r = float(n_rows - 1)
    return int(r)


def _fma(a, b, c):
    """``a b + c`` rounded once (exact rationals; the compiled kernels use LLVM's ``fma``)."""
    from fractions import Fraction

    return float(Fraction(a) * Fraction(b) + Fraction(c))


def _to_world(x, y, r00, r01, r10, r11, ox, oy, fused):
    """A point of the S-T frame in world coordinates, rounded as ``Frame.to_world`` does."""
    if fused:
        return _fma(y, r10, x * r00) + ox, _fma(y, r11, x * r01) + oy
    return (x * r00 + y * r10) + ox, (x * r01 + y * r11) + oy


def _frame_points(local, rotation, origin, fused, out):
    """``out[...] = Frame.to_world(local)`` for points ``(N, V, 2)``, rounded per ``fused``."""
    n, v = local.shape[0], local.shape[1]
    r00, r01, r10, r11 = rotation[0, 0], rotation[0, 1], rotation[1, 0], rotation[1, 1]
    for i in range(n):
        for s in range(v):
            out[i, s, 0], out[i, s, 1] = _to_world(
                local[i, s, 0],
                local[i, s, 1],
                r00,
                r01,
                r10,
                r11,
                origin[0],
                origin[1],
                fused != 0.0,
            )


def _lines_kernel(X, x_lines, frame, sources, prefix, F, G, col, graded, case, fast):
    """The paper's encoding, path by path: see :func:`evaluate_lines`.

    Per segment: its world ends, its length (summed in NumPy's pairwise
    order), the squared distance from each source (the reference's
    arithmetic of :func:`polyline_length_danger_numpy`), and the occupied
    cells of its grid column between its ends' rows. Per path, the
    arguments of ``exp`` and the cases of each source (:func:`_grade_row`);
    ``fast``: lengths by ``sqrt`` and the danger degree itself, into ``F``.
    """
    n, m = X.shape
    k = sources.shape[1]
    r00, r01, r10, r11 = frame[0], frame[1], frame[2], frame[3]
    ox, oy, low, up = frame[4], frame[5], frame[6], frame[7]
    n_rows, beta, fused = int(frame[8]), frame[9], frame[10] != 0.0
    stride = n_rows + 1
    seg = np.empty(m + 1)
    best = np.empty(k)
    r_zero = _row_of(0.0, low, up, n_rows)
    x_start, y_start = _to_world(x_lines[0], 0.0, r00, r01, r10, r11, ox, oy, fused)
    for i in range(n):
        for j in range(k):
            best[j] = np.inf
        occupied_total = 0
        passed_total = 0
        r0 = r_zero
        wx0, wy0 = x_start, y_start
        before = False  # whether the previous segment passes an occupied cell
        for s in range(m + 1):
            y1 = X[i, s] if s < m else 0.0
            wx1, wy1 = _to_world(x_lines[s + 1], y1, r00, r01, r10, r11, ox, oy, fused)
            dx = wx1 - wx0
            dy = wy1 - wy0
            denom = dx * dx + dy * dy
            seg[s] = math.sqrt(denom) if fast else math.hypot(dx, dy)
            for j in range(k):
                px = sources[0, j] - wx0
                py = sources[1, j] - wy0
                t = (px * dx + py * dy) / denom if denom > 0 else 0.0
                t = min(max(t, 0.0), 1.0)  # selects, not branches: t is random
                gx = px - t * dx
                gy = py - t * dy
                q = gx * gx + gy * gy
                best[j] = min(best[j], q)
            r1 = _row_of(y1, low, up, n_rows)
            lo, hi = min(r0, r1), max(r0, r1)
            occupied = prefix[s * stride + hi + 1] - prefix[s * stride + lo]
            occupied_total += occupied
            passed_total += hi - lo + 1
            here = occupied > 0
            if s > 0:
                col[i, s - 1] = before | here  # waypoint s ends segments s - 1 and s
            before = here
            r0 = r1
            wx0, wy0 = wx1, wy1
        F[i, 0] = _pairwise_sum(seg, m + 1)
        G[i, 0] = occupied_total / passed_total
        if fast:
            F[i, 1] = _danger_row(best, sources[2], sources[3], beta)
        else:
            _grade_row(best, sources[2], sources[3], beta, graded[i], case[i])


def _grade_row(best, d_min, d_max, beta, graded, case):
    """One row of :func:`_grade_arguments`: squared distances ``best`` (K,) into ``graded``."""
    for j in range(best.shape[0]):
        d = math.sqrt(best[j])
        if d <= d_min[j]:
            case[j] = 1
            graded[j] = 0.0
        elif d >= d_max[j]:
            case[j] = 0
            graded[j] = 0.0
        else:
            case[j] = 2
            graded[j] = -beta * (d - d_min[j]) / (d_max[j] - d_min[j])


def _danger_row(best, d_min, d_max, beta):
    """The danger degree from the squared distances ``best`` (K,), ``exp`` inline (0 if K = 0)."""
    top = 0.0
    for j in range(best.shape[0]):
        d = math.sqrt(best[j])
        if d <= d_min[j]:
            f = 1.0
        elif d >= d_max[j]:
            f = 0.0
        else:
            f = math.exp(-beta * (d - d_min[j]) / (d_max[j] - d_min[j]))
        if j == 0 or f > top:
            top = f
    return top


def _largest_grade_into(graded, case, F):
    """``F[i, 1]``: the largest ``F_j`` of row ``i`` (:func:`_largest_grade`)."""
    n, k = graded.shape
    for i in range(n):
        top = 0.0
        for j in range(k):
            c = case[i, j]
            f = 1.0 if c == 1 else (graded[i, j] if c == 2 else 0.0)
            if j == 0 or f > top:
                top = f
        F[i, 1] = top


def _clip_fraction(ax, ay, dx, dy, normals, offsets, j, tol):
    """The fraction of ``a + t d``, t in [0, 1], inside part ``j`` (``_ConvexSet.intervals``)."""
    t_lo, t_hi = 0.0, 1.0
    for e in range(normals.shape[1]):
        nx, ny = normals[j, e, 0], normals[j, e, 1]
        if nx == 0.0 and ny == 0.0:
            continue  # padding
        s_a = ax * nx + ay * ny - offsets[j, e]
        slope = dx * nx + dy * ny
        if slope == 0.0:
            ratio = -np.inf if s_a < -tol else np.inf
        else:
            ratio = (-tol - s_a) / slope
        if slope > 0.0:
            t_hi = min(t_hi, ratio)
        else:
            t_lo = max(t_lo, ratio)
        if t_hi <= t_lo:
            return 0.0  # empty: the other edges only shrink it
    frac = t_hi - t_lo
    return frac if frac > 0.0 else 0.0


def _convex_kernel(a, b, d, seg_len, normals, offsets, bbox, tol, ptr, parts, out):
    m = a.shape[0]
    n_parts = normals.shape[0]
    pairs = ptr.shape[0] > 0
    for i in range(m):
        ax, ay, dx, dy = a[i, 0], a[i, 1], d[i, 0], d[i, 1]
        lox, hix = min(ax, b[i, 0]), max(ax, b[i, 0])
        loy, hiy = min(ay, b[i, 1]), max(ay, b[i, 1])
        total = 0.0
        count = ptr[i + 1] - ptr[i] if pairs else n_parts
        for c in range(count):
            if pairs:
                j = parts[ptr[i] + c]
            else:
                j = c
                if not (
                    lox <= bbox[j, 2]
                    and hix >= bbox[j, 0]
                    and loy <= bbox[j, 3]
                    and hiy >= bbox[j, 1]
                ):
                    continue
            frac = _clip_fraction(ax, ay, dx, dy, normals, offsets, j, tol)
            # Round-off along an edge (parallel only up to an ulp): touching.
            if frac * seg_len[i] <= tol:
                frac = 0.0
            total += frac
        out[i] = total * seg_len[i]


def _band_walk_kernel(
    pa, pb, rows, cols, pre, occ, qpre, qocc, both, line_pre, contact, contact_pre, tol, out, hits
):
    """The row-band walk of ``Raster._band_walk``, one segment at a time (see :func:`band_walk`)."""
    width = cols + 2
    q = np.empty(rows + 2)
    for j in range(pa.shape[0]):
        ua, va, ub, vb = pa[j, 0], pa[j, 1], pb[j, 0], pb[j, 1]
        if math.isnan(ua):
            out[j] = 0.0
            hits[j] = 0.0
            continue
        if va > vb:  # walk from the end with the smaller v
            ua, va, ub, vb = ub, vb, ua, va
        dv = vb - va
        flat = dv == 0
        slope = 0.0 if flat else (ub - ua) / dv
        row0 = min(math.floor(va), rows - 1.0)
        kmin = row0 + 1.0
        crossings = 0 if flat else int(max(math.ceil(vb) - kmin, 0.0))
        # End terms: P_last(u_end) - P_first(u_start).
        up = ub + 1.0
        c = int(up)
        f = int(row0 + crossings) * width + c
        last = pre[f] + (up - c) * occ[f]
        up = ua + 1.0
        c = int(up)
        f = int(row0) * width + c
        measure = last - (pre[f] + (up - c) * occ[f])
        count = 0.0
        if crossings > 0:
            if crossings > q.shape[0]:  # not inside the raster: the clip puts it there
                q = np.empty(crossings)
            base = (ua + (kmin - va) * slope) + 1.0
            k0 = int(kmin)
            for i in range(crossings):
                k = k0 + i
                u = base + i * slope
                u = min(max(u, 0.0), width - 1.0)
                c = int(u)
                frac = u - c
                f = k * width + c
                q[i] = qpre[f] + frac * qocc[f]
                if abs(frac - 0.5) >= 0.5 - tol:
                    if contact[k, int(np.rint(u)) - 1]:
                        count += 1.0
            # np.add.reduceat's order: the first term, plus the pairwise sum of the others.
            measure += q[0] + _pairwise_sum(q[1:], crossings - 1)
        measure = abs(measure)
        if measure <= tol:
            measure = 0.0
        on_line = flat and va == np.rint(va)
        if on_line:
            # On a grid line: the interior is where both neighbouring rows are occupied.
            k = int(va)
            lo_u, hi_u = min(ua, ub), max(ua, ub)
            c = min(int(hi_u), cols - 1)
            at_hi = line_pre[k, c] + (hi_u - c) * both[k, c]
            c = min(int(lo_u), cols - 1)
            measure = at_hi - (line_pre[k, c] + (lo_u - c) * both[k, c])
            c_lo = int(math.ceil(lo_u))
            c_hi = int(math.floor(hi_u)) + 1
            count = float(contact_pre[k, c_hi] - contact_pre[k, min(c_lo, c_hi)])
        else:
            # End points on a grid point that is a corner contact.
            if ua == np.rint(ua) and va == np.rint(va) and contact[int(va), int(ua)]:
                count += 1.0
            if ub == np.rint(ub) and vb == np.rint(vb) and contact[int(vb), int(ub)]:
                count += 1.0
        out[j] = measure
        hits[j] = count


def _cell_index(x, n):
    """``floor(x)`` as an integer clamped to ``-1 .. n`` (x finite or not)."""
    if not x >= 0.0:  # below the grid, or NaN
        return -1
    if x >= n:
        return n
    return int(math.floor(x))


def _trailing_zeros(x):
    """The number of trailing zero bits of ``x > 0`` (LLVM's ``cttz`` in compiled code)."""
    x = int(x)
    return (x & -x).bit_length() - 1


def _sum_by_rank(hit_rank, hit_frac, hits, words, summary, by_rank):
    """The sum of ``hit_frac[:hits]`` in increasing ``hit_rank`` (distinct ranks), added in
    that order: insertion for a few, else the ranks' bits, read in order, in two levels
    (``words``: bit r of the ranks, ``summary``: bit w of the nonzero words; both left 0)."""
    if hits <= 12:
        for h in range(1, hits):
            r, f = hit_rank[h], hit_frac[h]
            g = h
            while g > 0 and hit_rank[g - 1] > r:
                hit_rank[g] = hit_rank[g - 1]
                hit_frac[g] = hit_frac[g - 1]
                g -= 1
            hit_rank[g] = r
            hit_frac[g] = f
        total = 0.0
        for h in range(hits):
            total += hit_frac[h]
        return total
    one, six, low_bits = np.uint64(1), np.uint64(6), np.uint64(63)
    first, last = by_rank.shape[0], 0
    for h in range(hits):
        r = np.uint64(hit_rank[h])
        by_rank[r] = hit_frac[h]
        w = r >> six
        words[w] |= one << (r & low_bits)
        summary[w >> six] |= one << (w & low_bits)
        first, last = min(first, hit_rank[h]), max(last, hit_rank[h])
    total = 0.0
    for s in range(first >> 12, (last >> 12) + 1):  # the summary words holding a bit
        top = summary[s]
        summary[s] = 0
        while top:
            w = np.uint64(s * 64 + int(_trailing_zeros(top)))
            top &= top - one
            bits = words[w]
            words[w] = 0
            while bits:
                total += by_rank[(w << six) + np.uint64(_trailing_zeros(bits))]
                bits &= bits - one
    return total


def _convex_grid_kernel(
    a, b, d, seg_len, tol, axis, frame, ptr, parts, boxes, rank, normals, offsets, out
):
    """The clip of :func:`_convex_kernel` on the parts listed in the cells each segment passes.

    Column by column of the grid, the rows the segment spans there (its ends'
    x widened by the margin, the y it has at them, widened again): one run of
    the lists, as the cells are stored column by column. A part is a candidate
    when the segment's line and extent meet its widened box (a property of the
    part, the same in every cell that lists it) and the segment has not met it
    in an earlier cell (``seen``); the candidates are clipped once each, and
    the fractions of the parts the segment enters are summed in the parts'
    original order (``rank``), as the sorted candidates of
    :func:`convex_length` are. ``boxes``: the grid's single-precision boxes,
    flat (``PartGrid.boxes.ravel()``); the line test is the centre form
    doubled, ``|(x0 + x1 - 2 ax) dy - (y0 + y1 - 2 ay) dx| <= (x1 - x0) |dy| +
    (y1 - y0) |dx|`` (plus twice the slack). Indices are unsigned where they
    index arrays, so the compiled loop carries no negative-index fix-ups.
    """
    m = a.shape[0]
    x0, y0, side = frame[0], frame[1], frame[2]
    cols, rows, margin, n_parts = int(frame[3]), int(frame[4]), frame[5], int(frame[6])
    inverse = 1.0 / side
    one, two, three = np.uint64(1), np.uint64(2), np.uint64(3)
    seen = np.full(n_parts, -1, dtype=np.int64)
    cand = np.empty(n_parts + 1, dtype=np.uint64)
    run_start = np.empty(cols, dtype=np.int64)
    run_end = np.empty(cols, dtype=np.int64)
    hit_rank = np.empty(n_parts, dtype=np.int64)
    hit_frac = np.empty(n_parts)
    by_rank = np.empty(n_parts)
    words = np.zeros((n_parts >> 6) + 1, dtype=np.uint64)
    summary = np.zeros((words.shape[0] >> 6) + 1, dtype=np.uint64)
    sx, sy = axis, 1 - axis
    for i in range(m):
        ax, ay, dx, dy = a[i, sx], a[i, sy], d[i, sx], d[i, sy]
        adx, ady = abs(dx), abs(dy)
        # In the grid it crosses fewer columns of: x is the columns' axis here.
        if (adx > ady) if axis == 0 else not (ady > adx):
            continue  # the other grid's segment (NaN: in the first)
        lox, hix = min(ax, b[i, sx]), max(ax, b[i, sx])
        loy, hiy = min(ay, b[i, sy]), max(ay, b[i, sy])
        slack = margin * seg_len[i]  # round-off in the line test, far above it
        ax2, ay2, slack2 = 2.0 * ax, 2.0 * ay, 2.0 * slack
        k = 0
        gx0 = _cell_index((lox - margin - x0) * inverse, cols)
        gx1 = _cell_index((hix + margin - x0) * inverse, cols)
        gy0 = _cell_index((loy - margin - y0) * inverse, rows)
        gy1 = _cell_index((hiy + margin - y0) * inverse, rows)
        finite = math.isfinite(lox + hix + loy + hiy)  # else no part (as the R-tree finds)
        if finite and gx1 >= 0 and gx0 < cols and gy1 >= 0 and gy0 < rows:
            c_lo, c_hi = max(gx0, 0), min(gx1, cols - 1)
            slope = dy / dx if dx != 0.0 else 0.0
            runs = 0
            for c in range(c_lo, c_hi + 1):
                # The segment's y over this column (widened by the margin), within its extent.
                if dx != 0.0 and c_lo < c_hi:
                    xa = max(x0 + c * side - margin, lox)
                    xb = min(x0 + (c + 1) * side + margin, hix)
                    ya = ay + (xa - ax) * slope
                    yb = ay + (xb - ax) * slope
                    ylo = max(min(ya, yb) - margin, loy)
                    yhi = min(max(ya, yb) + margin, hiy)
                else:
                    ylo, yhi = loy, hiy
                r_lo = max(_cell_index((ylo - margin - y0) * inverse, rows), 0)
                r_hi = min(_cell_index((yhi + margin - y0) * inverse, rows), rows - 1)
                if r_hi < r_lo:
                    continue
                start, end = ptr[c * rows + r_lo], ptr[c * rows + r_hi + 1]
                if end > start:
                    run_start[runs] = start
                    run_end[runs] = end
                    runs += 1
                    for q in range(start, min(end, start + 16), 4):
                        _prefetch(boxes, 4 * q)
                    _prefetch(parts, start)
            for run in range(runs):
                for q in range(run_start[run], run_end[run]):
                    # A part whose widened box the segment's line or extent misses is not
                    # entered: its clip would give nothing (within the tolerance). Without
                    # branches: the test fails or passes for a part in every cell alike.
                    u = np.uint64(4 * q)
                    bx0, by0 = np.float64(boxes[u]), np.float64(boxes[u + one])
                    bx1, by1 = np.float64(boxes[u + two]), np.float64(boxes[u + three])
                    meets = (
                        (
                            abs((bx0 + bx1 - ax2) * dy - (by0 + by1 - ay2) * dx)
                            <= (bx1 - bx0) * ady + (by1 - by0) * adx + slack2
                        )
                        & (bx0 <= hix)
                        & (bx1 >= lox)
                        & (by0 <= hiy)
                        & (by1 >= loy)
                    )
                    j = np.uint64(parts[np.uint64(q)])
                    new = seen[j] != i
                    seen[j] = i
                    cand[np.uint64(k)] = j
                    k += meets & new
        edges = normals.shape[1]
        for h in range(k):
            _prefetch(normals, cand[h] * 2 * edges)
            _prefetch(offsets, cand[h] * edges)
        hits = 0
        for h in range(k):
            j = cand[h]
            frac = _clip_fraction(ax, ay, dx, dy, normals, offsets, j, tol)
            # Round-off along an edge (parallel only up to an ulp): touching.
            if frac * seg_len[i] <= tol:
                continue
            hit_rank[hits] = rank[j]
            hit_frac[hits] = frac
            hits += 1
        # The sum in the parts' original order.
        out[i] = _sum_by_rank(hit_rank, hit_frac, hits, words, summary, by_rank) * seg_len[i]


def _near_lines_kernel(a, d, seg_len, points, directions, tol, out):
    for i in range(a.shape[0]):
        hit = False
        if seg_len[i] > 0:
            for e in range(points.shape[0]):
                ux, uy = directions[e, 0], directions[e, 1]
                off_a = (a[i, 0] - points[e, 0]) * uy - (a[i, 1] - points[e, 1]) * ux
                off_b = off_a + d[i, 0] * uy - d[i, 1] * ux
                if abs(off_a) <= tol and abs(off_b) <= tol:
                    hit = True
                    break
        out[i] = hit


def _stable_namespace():
    """This file's code, run again as a module of a name that does not change between processes.

    A plugin module's name depends on the workspace it was loaded from, and
    numba's disk cache records the module of each compiled function and
    imports it when the cache is loaded. Compiling functions of a module
    named after this file's path (and registered in ``sys.modules``) lets
    any process that loads this file, from any workspace, use the cache.
    """
    path = Path(__file__).resolve()
    name = "_pathbench_kernels_" + hashlib.sha256(str(path).encode()).hexdigest()[:16]
    module = sys.modules.get(name)
    if module is None:
        module = types.ModuleType(name)
        module.__file__ = str(path)
        # The same file, so the same line numbers and source stamp numba's cache checks.
        code = compile(path.read_text(encoding="utf-8"), str(path), "exec")
        sys.modules[name] = module
        exec(code, module.__dict__)
    return module


class _Compiled:
    """The compiled kernels of one process."""

    def __init__(self, numba, ns):
        def jit(fn):
            try:
                return numba.njit(cache=True, nogil=True)(fn)
            except RuntimeError:  # no writable cache folder: compile in memory
                return numba.njit(nogil=True)(fn)

        # The helpers are compiled into the kernels that call them: the kernels' globals
        # are read when they are compiled, so they must name the compiled helpers.
        ns._fma = _fused_multiply_add(numba)
        ns._pairwise_sum = jit(ns._pairwise_sum)
        ns._row_of = jit(ns._row_of)
        ns._to_world = jit(ns._to_world)
        ns._grade_row = jit(ns._grade_row)
        ns._danger_row = jit(ns._danger_row)
        ns._clip_fraction = jit(ns._clip_fraction)
        ns._cell_index = jit(ns._cell_index)
        ns._trailing_zeros = _trailing_zeros_intrinsic()
        ns._sum_by_rank = jit(ns._sum_by_rank)
        ns._prefetch = _prefetch_intrinsic()
        self.grade_arguments = jit(ns._grade_arguments)
        self.largest_grade = jit(ns._largest_grade)
        self.largest_grade_into = jit(ns._largest_grade_into)
        self.polyline = jit(ns._polyline_kernel)
        self.frame_points = jit(ns._frame_points)
        self.lines = jit(ns._lines_kernel)
        self.convex = jit(ns._convex_kernel)
        self.convex_grid = jit(ns._convex_grid_kernel)
        self.band_walk = jit(ns._band_walk_kernel)
        self.near_lines = jit(ns._near_lines_kernel)
        self.warm: set[str] = set()  # the groups of warm_up done


def _prefetch(values, index):
    """A hint that ``values.flat[index]`` is read soon (LLVM's ``prefetch`` in compiled code)."""


def _prefetch_intrinsic():
    """``_prefetch`` for compiled code: LLVM's ``prefetch`` of an array's element, for reading."""
    from llvmlite import ir
    from numba.core import cgutils
    from numba.core import types as nb_types
    from numba.extending import intrinsic

    @intrinsic
    def prefetch(typingctx, values, index):
        sig = nb_types.void(values, index)

        def codegen(context, builder, signature, args):
            array = context.make_array(signature.args[0])(context, builder, args[0])
            address = builder.bitcast(
                builder.gep(array.data, [args[1]]), ir.IntType(8).as_pointer()
            )
            i32 = ir.IntType(32)
            fnty = ir.FunctionType(ir.VoidType(), [address.type, i32, i32, i32])
            fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.prefetch.p0i8")
            builder.call(fn, [address, i32(0), i32(3), i32(1)])  # read, keep, data
            return context.get_dummy_value()

        return sig, codegen

    return prefetch


def _trailing_zeros_intrinsic():
    """``cttz``: the number of trailing zero bits of an integer, for compiled code."""
    from numba.cpython.unsafe.numbers import trailing_zeros

    return trailing_zeros


def _fused_multiply_add(numba):
    """``fma(a, b, c)``, ``a b + c`` rounded once, for compiled code (LLVM's ``llvm.fma``)."""
    from llvmlite import ir
    from numba.core import types as nb_types
    from numba.extending import intrinsic

    @intrinsic
    def fma(typingctx, a, b, c):
        sig = nb_types.float64(nb_types.float64, nb_types.float64, nb_types.float64)

        def codegen(context, builder, signature, args):
            double = ir.DoubleType()
            fnty = ir.FunctionType(double, [double, double, double])
            fn = builder.module.declare_intrinsic("llvm.fma", [double], fnty)
            return builder.call(fn, args)

        return sig, codegen

    return fma


def _kernels():
    """The compiled kernels (built on first use), or None when numba is missing."""
    global _compiled
    if _compiled is None:
        with _lock:
            if _compiled is None:
                try:
                    import numba
                except ImportError:
                    _compiled = False
                else:
                    # One set per file and process, shared by every copy of this module
                    # (a plugin loaded from two workspaces).
                    ns = _stable_namespace()
                    if not isinstance(ns.__dict__.get("_shared_kernels"), ns._Compiled):
                        ns._shared_kernels = ns._Compiled(numba, ns)
                    _compiled = ns._shared_kernels
    return _compiled or None
