"""The paper's "lines" problems: their grid model as a polygon world, encoding, polishing.

A "lines" problem judges a path by its ordinates at the inner lines and by
the paper's grid (a segment is feasible when every cell of its column
between its end rows is free). The sweep plans on that grid's occupied
cells (:func:`grid_world`), puts each path into the encoding (its ordinates
at the lines, :func:`encode_lines`), and then polishes the encoded path
(:func:`polish_lines`): the chords between the lines cut the corners the
planned path took between them, so an encoded path can come closer to a
source than the cap it was planned under. Polishing minimises the length
of the lines path subject to its distance to every source being at least
that cap's admissible radius, each ordinate kept inside the free run of
rows it is in (so the path stays feasible), by SLSQP from the encoded path.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize

from .blas import one_blas_thread
from .front import DISC_MARGIN, admissible_radii, length_danger
from .worlds import PlainWorld

__all__ = [
    "POLISH_MARGIN",
    "encode_lines",
    "grid_checker",
    "rounding_depth",
    "grid_world",
    "lines_danger",
    "lines_feasible",
    "polish_lines",
]

# Radii used when polishing are this much (relative) larger than admissible,
# so that the solver's own tolerance never leaves a path inside a disc.
POLISH_MARGIN = 1e-7

# Relative depth by which an occupied cell of the paper's grid is extended
# downward: a row's lower edge belongs to that row (r(y) = floor), so a path
# touching an occupied cell from below is infeasible there; one touching it
# from above is not. The depth must stand well above the visibility planner's
# tolerance (``ANGLE_TOL`` times the coordinates' scale, about 1e-8 of a row on
# the suite's maps): a segment from a lowered corner across a diagonal of n
# cells passes the lattice corners between by depth / n, and at 1e-7 of a row
# the planner took that for touching while the grid rule saw a cell entered
# (every planned path of the room map in the lines encoding was refused). At
# 1e-4 of a row the planned paths keep that much below occupied cells, which
# the polishing (exact free intervals) takes back.
_ROW_EDGE = 1e-4


def grid_world(problem, drop: float = _ROW_EDGE) -> PlainWorld:
    """The paper's grid model of a "lines" problem as a polygon world, in the S-T frame.

    The obstacles are the occupied cells (runs of occupied rows in a column
    as one rectangle, each reaching ``_ROW_EDGE`` of a row below its lower
    edge), the bounds are ``[0, L] x [y_low, y_up]``. A polyline avoiding
    them, put into the encoding (its ordinates at the lines), passes only
    free cells: within a column the chord between two lines spans no row the
    polyline did not cross inside that column. ``drop`` is that reach, in
    rows (0: the occupied cells themselves, as the certificate needs).
    """
    occ = np.asarray(problem.occupancy, dtype=bool)  # (columns, rows)
    xs = np.asarray(problem.x_lines, dtype=float)
    ys = np.asarray(problem.y_edges, dtype=float)
    drop = float(drop) * float(ys[1] - ys[0])
    polygons = []
    for c in range(occ.shape[0]):
        column = np.r_[False, occ[c], False].astype(np.int8)
        edges = np.flatnonzero(np.diff(column))
        for r0, r1 in zip(edges[::2], edges[1::2], strict=True):
            x0, x1, y0, y1 = xs[c], xs[c + 1], ys[r0] - drop, ys[r1]
            polygons.append(np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]))
    low, up = problem.y_bounds
    return PlainWorld(
        start=np.zeros(2),
        target=np.array([float(problem.length), 0.0]),
        bounds=(0.0, float(low), float(problem.length), float(up)),
        polygons=tuple(polygons),
        raster=None,
        positions=np.asarray(problem.sources_st, dtype=float).reshape(-1, 2),
        d_min=np.asarray(problem.sources.d_min, dtype=float),
        d_max=np.asarray(problem.sources.d_max, dtype=float),
        beta=float(problem.beta),
    )


def column_boxes(problem, centres, radii) -> list[np.ndarray]:
    """Per disc and per column it meets, the rectangle spanning the disc's part of that column.

    The rectangle is as wide as the column, so a path avoiding it and bending
    only on the lines (as one among such rectangles and the grid's cells does)
    has chords that avoid the disc: a conservative, encodable stand-in.
    """
    xs = np.asarray(problem.x_lines, dtype=float)
    out = []
    for (cx, cy), r in zip(np.asarray(centres, float).reshape(-1, 2), np.ravel(radii), strict=True):
        for c in range(len(xs) - 1):
            x0, x1 = xs[c], xs[c + 1]
            gap = max(x0 - cx, 0.0, cx - x1)
            if gap >= r:
                continue
            half = float(np.sqrt(r * r - gap * gap))
            out.append(
                np.array([[x0, cy - half], [x1, cy - half], [x1, cy + half], [x0, cy + half]])
            )
    return out


def encode_lines(problem, paths_st):
    """Ordinates at the inner lines of x-monotone S-T paths; ``ok`` False where not encodable."""
    xs = np.asarray(problem.x_lines, float)[1:-1]
    low, up = problem.y_bounds
    X = np.zeros((len(paths_st), len(xs)))
    ok = np.zeros(len(paths_st), dtype=bool)
    for k, p in enumerate(paths_st):
        if np.all(np.diff(p[:, 0]) > 0):
            X[k] = np.interp(xs, p[:, 0], p[:, 1])
            ok[k] = bool(np.all((X[k] >= low) & (X[k] <= up)))
    return X, ok


def _free_boxes(problem, y) -> tuple[np.ndarray, np.ndarray]:
    """Per ordinate, the interval of values keeping the lines path ``y`` feasible (see module)."""
    occ = np.asarray(problem.occupancy, dtype=bool)  # (columns, rows)
    edges = np.asarray(problem.y_edges, dtype=float)
    n_rows = occ.shape[1]
    h = float(edges[1] - edges[0])
    rows = problem.rows_of(y)
    lo = np.empty(len(y))
    hi = np.empty(len(y))
    for k, r in enumerate(rows):  # ordinate k lies on line k + 1, between columns k and k + 1
        a, b = 0, n_rows - 1
        for c in (k, k + 1):
            free = ~occ[c]
            below = np.flatnonzero(~free[: r + 1])
            above = np.flatnonzero(~free[r:])
            a = max(a, below[-1] + 1 if len(below) else 0)
            b = min(b, r + above[0] - 1 if len(above) else n_rows - 1)
        lo[k] = edges[a] + (1e-9 * h if a > 0 else 0.0)
        hi[k] = edges[b + 1] - (1e-9 * h if b < n_rows - 1 else 0.0)
    return lo, hi


def lines_feasible(problem, y) -> bool:
    """Whether the lines path ``y`` passes only free cells of the problem's grid."""
    occ = np.asarray(problem.occupancy, dtype=bool)
    rows = problem.rows_of(np.concatenate([[0.0], np.asarray(y, float), [0.0]]))
    for c in range(occ.shape[0]):
        lo, hi = sorted((rows[c], rows[c + 1]))
        if occ[c, lo : hi + 1].any():
            return False
    return True


def rounding_depth(world: PlainWorld) -> float:
    """The polygon check's tolerance on a grid world: 1e-12 of its coordinates' scale, far
    above rounding and far below ``_ROW_EDGE`` of a row divided by a diagonal's cells."""
    return 1e-12 * max(1.0, *(abs(float(v)) for v in world.bounds))


def grid_checker(problem):
    """The exact check of a planned S-T path in the paper's model: within the band, bending
    only on the lines (so that it is its own encoding), and feasible by the grid rule."""
    xs = np.asarray(problem.x_lines, dtype=float)
    low, up = problem.y_bounds
    tol = 1e-9 * float(xs[-1] - xs[0])

    def check(path) -> bool:
        path = np.asarray(path, dtype=float)
        if len(path) < 2 or np.any(np.diff(path[:, 0]) <= 0):
            return False
        if np.any(path[:, 1] < low) or np.any(path[:, 1] > up):
            return False
        on_line = np.abs(path[:, 0, None] - xs[None]).min(axis=1) <= tol
        if not on_line.all():
            return False
        return lines_feasible(problem, np.interp(xs[1:-1], path[:, 0], path[:, 1]))

    return check


def lines_danger(problem, y) -> float:
    """Danger degree of the lines path ``y`` (the problem's formula, on the S-T polyline)."""
    path = np.column_stack([problem.x_lines, np.concatenate([[0.0], np.asarray(y, float), [0.0]])])
    s = problem.sources
    return length_danger(path, problem.sources_st, s.d_min, s.d_max, problem.beta)[1]


def polish_lines(problem, y0, tau: float) -> np.ndarray | None:
    """A short feasible lines path near ``y0`` with danger at most ``tau``; or None.

    ``y0`` must be feasible. SLSQP minimises the length from ``y0`` with every
    segment at least the admissible radius (times ``1 + POLISH_MARGIN``) from
    every source and each ordinate in its free box; the result is returned
    when it is at least the admissible radius (times ``1 + DISC_MARGIN``)
    from every source, else None.
    """
    y0 = np.asarray(y0, dtype=float)
    radii = admissible_radii(tau, problem.sources.d_min, problem.sources.d_max, problem.beta)
    centres = np.asarray(problem.sources_st, float).reshape(-1, 2)[radii > 0]
    radii = radii[radii > 0] * (1.0 + POLISH_MARGIN)
    radii_solver_sq = np.tile(radii**2, len(y0) + 1)
    radii_check_sq = radii_solver_sq * ((1.0 + DISC_MARGIN) / (1.0 + POLISH_MARGIN)) ** 2
    lo, hi = _free_boxes(problem, y0)
    start = np.clip(y0, lo, hi)
    x = np.asarray(problem.x_lines, dtype=float)
    dx = float(x[1] - x[0])
    m = len(y0)
    k = len(centres)

    def full(y):
        return np.concatenate([[0.0], y, [0.0]])

    def length(y):
        dy = np.diff(full(y))
        seg = np.hypot(dx, dy)
        grad = dy[:-1] / seg[:-1] - dy[1:] / seg[1:]
        return seg.sum(), grad

    def parts(y):
        Y = full(y)
        sy = np.diff(Y)[:, None]
        px, py = centres[None, :, 0] - x[:-1, None], centres[None, :, 1] - Y[:-1, None]
        t = np.clip((px * dx + py * sy) / (dx * dx + sy * sy), 0.0, 1.0)
        return px - t * dx, py - t * sy, t

    def clearance(y):
        gx, gy, _ = parts(y)
        return ((gx * gx + gy * gy) - radii[None, :] ** 2).ravel()

    # A segment's abscissae are fixed, so one whose column lies farther than the radius from a
    # source in x can never come closer: the solver is given only the other (segment, source)
    # pairs (the same problem, with far fewer constraints on a fine grid).
    gap = np.maximum(x[:-1, None] - centres[None, :, 0], centres[None, :, 0] - x[1:, None])
    gap = np.maximum(gap, 0.0)
    near = (gap < radii[None, :] * (1.0 + 1e-6)).ravel()

    def near_clearance(y):
        return clearance(y)[near]

    def clearance_jac(y):
        # d|g|^2 / d(start y) = -2 g_y (1 - t), d|g|^2 / d(end y) = -2 g_y t (S, T are fixed).
        _, gy, t = parts(y)
        jac = np.zeros((m + 1, k, m + 2))
        seg = np.arange(m + 1)
        jac[seg, :, seg] = -2.0 * gy * (1.0 - t)
        jac[seg, :, seg + 1] = -2.0 * gy * t
        return jac[:, :, 1:-1].reshape((m + 1) * k, m)[near]

    result = minimize(
        length,
        start,
        jac=True,
        method="SLSQP",
        bounds=list(zip(lo, hi, strict=True)),
        constraints=(
            [{"type": "ineq", "fun": near_clearance, "jac": clearance_jac}]
            if k and near.any()
            else []
        ),
        options={"ftol": 1e-11, "maxiter": 200},
    )
    y = np.clip(result.x, lo, hi)
    # Accepted when at least the admissible radius (with the sweep's own margin) from each source.
    if k and (clearance(y) + radii_solver_sq - radii_check_sq).min() < 0:
        return None
    return y


# Routes carried from one cap to the next while polishing.
LINEAGES = 2
# A polished path this far below its cap did not touch it (its constraints were inactive).
SLACK = 1e-6
# A planned path joins the polishing at the first cap above its danger less this.
JOIN_TOLERANCE = 1e-6


def lines_candidates(problem, X, caps, stop=None) -> np.ndarray:
    """Polished lines paths from the planned paths ``X`` (planned under ``caps``); feasible only.

    The caps are visited from the most cautious up. A planned path joins at
    the first cap at least its own danger (an encoded path may be more
    dangerous than planned). At each cap every path carried from the cap
    before and every path joining there is polished under the cap, and the
    ``LINEAGES`` shortest distinct results are carried on (a route that is
    long under a low cap may be the shortest under a higher one); the
    shortest is returned as the cap's path. Returning only that one matters:
    another route's path may be below the cap by mere rounding and yet be
    far longer. A path whose polishing fails is carried on unpolished; one
    that ended clear of its cap (all clearance constraints slack) is carried
    on without polishing again, as a higher cap leaves it optimal. No
    evaluation of the problem is made; the result is deduplicated.

    ``stop`` (a predicate, True once the time is spent), when given, is asked
    before each polishing; once it says so the caps polished to the end are
    returned (the cap being polished adds nothing).
    """
    caps = np.asarray(caps, dtype=float)
    if len(caps) == 0:
        return np.empty((0, len(problem.x_lines) - 2))
    X = np.asarray(X, dtype=float).reshape(len(caps), -1)
    feasible = np.array([lines_feasible(problem, y) for y in X], dtype=bool)
    X, caps = X[feasible], caps[feasible]
    if len(X) == 0:
        return X
    dx = float(problem.x_lines[1] - problem.x_lines[0])

    def length(y):
        return float(np.hypot(dx, np.diff(np.concatenate([[0.0], y, [0.0]]))).sum())

    grid = np.unique(np.concatenate([caps, [1.0]]))
    danger = np.array([lines_danger(problem, y) for y in X])
    # Planned paths touch their discs: their danger may exceed the cap by rounding.
    joins = np.searchsorted(grid, np.maximum(caps, danger) - JOIN_TOLERANCE)
    carried: list[np.ndarray] = []
    settled: list[bool] = []  # polished under an earlier cap without touching it
    out = []
    stopped = False
    for k, tau in enumerate(grid):
        results = []
        starts = [*zip(carried, settled, strict=True), *((y, False) for y in X[joins == k])]
        for y0, done in starts:
            if done:  # a local optimum the cap never constrained: a higher cap keeps it
                results.append((y0, True))
                continue
            if stop is not None and stop():
                stopped = True
                break
            with one_blas_thread():
                y = polish_lines(problem, y0, float(tau))
            if y is None or not lines_feasible(problem, y):
                results.append((y0, False))
            else:
                results.append((y, lines_danger(problem, y) < float(tau) - SLACK))
        if stopped:
            break
        results.sort(key=lambda r: length(r[0]))
        carried, settled = [], []
        for y, done in results:
            if not any(np.allclose(y, z, rtol=0, atol=1e-7) for z in carried):
                carried.append(y)
                settled.append(done)
            if len(carried) == LINEAGES:
                break
        if carried:
            out.append(carried[0])
    if not out:
        return np.empty((0, X.shape[1]))
    return np.unique(np.asarray(out), axis=0)
