"""OMPL planners as pathbench algorithms: an epsilon-constraint sweep of shortest-path solves.

Each run solves ``caps`` single-objective problems (see ``sweep.py``): the
shortest path with no cap, with caps on the danger degree between, and with
no danger at all; a cap becomes disc obstacles around the danger sources.
Each solve is one OMPL planner minimising path length in the plane of the
problem's world (``planner.py``); its path is shortcut (``geometry.py``), put
into the problem's encoding by ``problem.encode`` and evaluated by the
problem. The front returned is the non-dominated set of the feasible ones,
with ``F`` the problem's own objectives (never OMPL's costs).

Budget. ``Budget(evaluations=E)`` counts *checks* (one per segment test a
planner asks for: an edge, or a sampled state for the planners that check
states) plus the problem evaluations of the encoded paths. Caps that
forbid the same discs (all caps when there is no source) are solved once.
One evaluation per solve is set aside for its path; the other checks are
shared among the solves in order, each taking an even share of what is
left (so checks a solve did not need, as RRT-Connect stopping at its first
solution, go to the solves after it). Within a share
90% goes to the planner and the rest, with the planner's unused checks, to
shortening its path: the shortest sub-polyline of its vertices that the
encoding can hold (at most K + 1 edges for K waypoints, moving forward for
the lines), every pair of vertices tested in one batch (see ``_fit``).
``RunResult.n_evals`` (counted by pathbench) is the number of
problem evaluations only; ``info["checks"]`` is the number of checks, and
the two together never pass E, extended solves (below) included.
``Budget(generations=G)`` makes each of G solves one generation (G caps,
replacing ``caps``) with :data:`CHECKS_PER_GENERATION` checks each (an
extended solve taking those of the generations after it).
``Budget(seconds=S)`` shares CPU seconds as an evaluation budget shares
checks: the ``caps`` solves in order, each taking an even share of the
seconds left when it starts (read on the run's clock, so an AORRTC solve's
child process is charged), 90% of it for the planner (on the CPU clock of the
process that runs it); the path's shortening gets a tenth of the planner's
checks on top, as under checks. A solve starts only while seconds are left, so
a run overruns S by at most one solve; the caps not reached are not solved.
The fitting of a path through points added on its edges (``_fit``, thousands
of pair tests, seconds on a fine lines grid) reads the clock between batches
of pairs: it keeps to what is left of its solve's share of the seconds (while
the front is empty, of the run's), and fits over the pairs tested by then.
The extended-solve rule below holds in seconds as it does in checks. FMT*
and BIT* size their samples on the checks the share would hold at the run's
pace so far (:data:`CHECKS_PER_SECOND` before the first solve). The default budget is
every algorithm's (:meth:`pathbench.Algorithm.default_budget`): the evaluations
of a population of 50 over the problem's default generations, so that the
planners and the population-based algorithms get the same number by default
(15,000 on the paper's scenarios, 26,700 for K = 8 waypoints, 53,350 for
K = 16, 106,700 for K = 32: about 1,900, 3,300, 6,700 and 13,300 checks per
solve at 8 caps). It was 16,000 for every problem before; RRT* spends a
few dozen checks on each sample (its neighbours), and on maze-32-32-4
(K = 16, seed 0) its first path took 28,388.

Extended solves. While the front holds no feasible point yet, a planner
that holds no exact solution when its part of the share is spent goes on,
into the checks of the solves after it, until it holds one (and stops
there: see ``planner.solve``) or until it has spent all the checks left
but the 10% of its share meant for shortening; the solve's share then grows
to its planner's checks over 0.9 (within what is left), the rest of it again
for shortening the path
(``info["solves"]`` marks such a solve ``extended``). So on a map whose
passages an even share does not get through (a maze), the first, loosest
cap may take most of the budget, the caps after it sharing what it left;
once the front holds a point every solve keeps to its share, so a tight cap
with no path cannot take the budget of the caps after it. FMT*'s samples
and BIT*'s batches are still sized on the share.

Checks on raster maps. A raster screen (``geometry.RasterScreen``) settles
most segments of a map made of cells alone, free or blocked, in plain
Python, and asks the world's exact test only about the rest; it never
answers otherwise than the exact test would, so runs are the same with or
without it, only faster. Tree planners take steps of at most two cells (or
1/24 of the map's diagonal, if longer) on raster maps (``RANGE_CELLS``).

Assumptions. The lines encoding keeps the paper's grid constraint, so for it
the occupied grid cells are obstacles too (as closed boxes), which keeps an
x-monotone path feasible once put on the lines; only x-monotone paths fit
that encoding, the others are dropped (``info["unencodable"]``). Encoding
itself (padding, simplifying under the problem's own feasibility test) is the
problem's and is not charged; nor is the fitting of a path whose own
vertices hold no sub-polyline of K + 1 edges (``_fit``: the same search over
the path with points added along its edges), which stands in for the
problem's simplification and keeps feasibility where that may not.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np

from pathbench import Algorithm, Budget, Generation, RunResult, ValidationError
from pathbench.abilities import Planar
from pathbench.dominance import non_dominated
from pathbench.params import Integer

from .geometry import (
    RasterScreen,
    best_subsequence,
    densify,
    screened,
    segments_clear_of_boxes,
    segments_clear_of_discs,
    segments_inside_bounds,
    shortcut,
)
from .planner import PlanningSpace, TimeLimit, solve
from .sweep import cap_levels

__all__ = [
    "ALGORITHMS",
    "CHECKS_PER_GENERATION",
    "OmplAlgorithm",
    "WorldView",
    "raster_screen",
    "world_view",
]

CHECKS_PER_GENERATION = 1_000
PLANNER_SHARE = 0.9
#: Under a seconds budget, the checks a CPU second is taken to hold before a run has
#: measured its own pace (about what the planners spend on the paper's scenarios here:
#: 8,000 to 10,000): FMT* and BIT* size their samples on checks.
CHECKS_PER_SECOND = 10_000
# Occupied grid cells are grown by this fraction of the frame's length, so that
# a path touching a cell's edge, which the grid's floor() rounding may put in
# that cell, is refused.
CELL_MARGIN = 1e-9
# On a raster map a tree planner grows edges of at most RANGE_CELLS cells or
# RANGE_DIAGONAL of the map's diagonal, whichever is longer (OMPL's range; its
# default, a fifth of the diagonal, makes most steps through a one-cell
# doorway fail). An assumption sized on the 32 x 32 room and maze maps, whose
# doorways and corridors are one to four cells wide (two cells there), that
# keeps the steps on large maps from shrinking to a few of their cells.
RANGE_CELLS = 2.0
RANGE_DIAGONAL = 1.0 / 24.0
# Fitting a path to the encoding: points every 1/64 of the map's size on its
# edges, at most 160 vertices (about 12,700 pairs tested in one batch).
FIT_SPACING = 1.0 / 64.0
FIT_VERTICES = 160
# The tolerance of ``problem.encode`` on S and T, as a fraction of the S-T length.
ENDPOINT_TOLERANCE = 1e-9


@dataclass(frozen=True)
class WorldView:
    """What a sweep needs of a problem, as plain data and callables.

    ``space`` is the plane the planner searches (its own coordinates);
    ``sources`` the danger sources' centres in those coordinates;
    ``radius(tau)`` their forbidden radii under a cap; ``breakpoints`` the
    danger levels the caps are chosen from; ``encode(paths)`` puts a list of
    ``(V, 2)`` polylines from S to T into decision vectors ``(X, ok)``.
    ``max_edges`` is the most edges an encodable polyline may have (K + 1
    for K waypoints, None for no limit) and ``forward(points)`` a key per
    vertex that must strictly increase along an encodable polyline (the S-T
    abscissa for the lines encoding), or None.
    """

    space: PlanningSpace
    sources: np.ndarray
    radius: Callable[[float], np.ndarray]
    breakpoints: np.ndarray
    encode: Callable[[list[np.ndarray]], tuple[np.ndarray, np.ndarray]]
    max_edges: int | None = None
    forward: Callable[[np.ndarray], np.ndarray] | None = None


def _grid_boxes(problem) -> np.ndarray:
    """The occupied cells of the lines encoding's grid as boxes in the S-T frame.

    Runs of occupied cells one above the other in a column make one box (the
    union of closed cells is the same), so a segment test has fewer boxes.
    """
    occupancy = np.asarray(problem.occupancy, dtype=bool)  # (columns, rows)
    padded = np.zeros((occupancy.shape[0], occupancy.shape[1] + 2), dtype=bool)
    padded[:, 1:-1] = occupancy
    step = np.diff(padded.astype(np.int8), axis=1)
    cols, first = np.nonzero(step == 1)  # a run starts at row `first`
    cols_end, stop = np.nonzero(step == -1)  # and ends before row `stop`
    assert np.array_equal(cols, cols_end)
    x, y = np.asarray(problem.x_lines, float), np.asarray(problem.y_edges, float)
    pad = CELL_MARGIN * float(problem.length)
    return np.column_stack([x[cols] - pad, y[first] - pad, x[cols + 1] + pad, y[stop] + pad])


def _encoding_grid(problem):
    """For the lines encoding: the band of the S-T frame and its occupied cells, else None."""
    encoding = problem.encoding if isinstance(problem, Planar) else None
    if encoding != "lines":
        return None
    needed = ("frame", "length", "y_bounds", "occupancy", "x_lines", "y_edges")
    if not all(hasattr(problem, name) for name in needed):
        return None
    low, up = (float(v) for v in problem.y_bounds)
    # S and T lie on the band's ends; the frame's rotation puts them there only
    # up to rounding (which differs between a batch and a single point), so the
    # ends get the encoding's own tolerance, or T may test as outside the band.
    tol = ENDPOINT_TOLERANCE * max(float(problem.length), 1.0)
    band = (-tol, low, float(problem.length) + tol, up)
    return band, _grid_boxes(problem), problem.frame.to_local


def _and(first, then):
    """``first(a, b) & then(a, b)``, asking ``then`` only about the segments ``first`` lets pass."""

    def free(a, b):
        a, b = np.asarray(a, float).reshape(-1, 2), np.asarray(b, float).reshape(-1, 2)
        ok = np.array(first(a, b), dtype=bool)
        if ok.any():
            ok[ok] = np.asarray(then(a[ok], b[ok]), dtype=bool)
        return ok

    return free


def world_view(problem) -> WorldView:
    """The planning view of a path problem: its world's plane, exact test and sources.

    The planner works in world coordinates with ``world.segments_free`` as
    the exact test and ``problem.encode`` as the encoder; under the lines
    encoding the band of the S-T frame and the grid's occupied cells are
    obstacles too.
    """
    if not isinstance(problem, Planar):
        raise ValidationError(
            f"{problem.name}: OMPL planners need a path problem (one with a world and an encode)"
        )
    world = problem.world
    xmin, ymin, xmax, ymax = (float(v) for v in world.bounds)
    bounds = (xmin, ymin, xmax, ymax)
    free = world.segments_free
    screen = raster_screen(world)
    if screen is not None:
        free = screened(screen, free)
    grid = _encoding_grid(problem)
    if grid is not None:
        band, boxes, to_local = grid

        def in_band(a, b):
            la, lb = to_local(a).reshape(-1, 2), to_local(b).reshape(-1, 2)
            return segments_inside_bounds(la, lb, band) & segments_clear_of_boxes(la, lb, boxes)

        free = _and(in_band, free)
    forward = None
    if grid is not None:
        to_local = grid[2]

        def forward(points):
            return to_local(np.asarray(points, float)).reshape(-1, 2)[:, 0]

    k = getattr(problem, "k", None) if problem.encoding == "waypoints" else None
    raster = getattr(world, "raster", None)
    space = PlanningSpace(
        bounds,
        np.asarray(world.start, float),
        np.asarray(world.target, float),
        free,
        range=None
        if raster is None
        else max(
            RANGE_CELLS * float(raster.resolution),
            RANGE_DIAGONAL * float(np.hypot(bounds[2] - bounds[0], bounds[3] - bounds[1])),
        ),
    )
    return WorldView(
        space=space,
        sources=np.asarray(world.sources.positions, float).reshape(-1, 2),
        radius=lambda tau: np.asarray(world.danger_radius(tau), float),
        breakpoints=np.asarray(world.danger_breakpoints(), float),
        encode=lambda paths: problem.encode(paths),
        max_edges=None if k is None else int(k) + 1,
        forward=forward,
    )


def raster_screen(world) -> RasterScreen | None:
    """The quick screen of a world that is an occupancy grid alone (no polygons), else None.

    Its free box is the world's bounds cut to the grid's extent, as in the
    world's own test, whose answers it never contradicts (``RasterScreen``).
    """
    raster = getattr(world, "raster", None)
    if raster is None or len(getattr(world, "polygons", ())) > 0:
        return None
    ex = raster.extent
    xmin, ymin, xmax, ymax = (float(v) for v in world.bounds)
    box = (max(xmin, ex[0]), max(ymin, ex[1]), min(xmax, ex[2]), min(ymax, ex[3]))
    # A thousand times the world's own tolerance (1e-9 of its scale) around the box.
    margin = 1e-6 * float(getattr(world, "scale", 1.0))
    return RasterScreen(raster.occupied, raster.origin, raster.resolution, box, box_margin=margin)


def _with_discs(space: PlanningSpace, centers, radii) -> PlanningSpace:
    keep = radii > 0
    centers, radii = centers[keep], radii[keep]
    if len(radii) == 0:
        return space
    free = _and(lambda a, b: segments_clear_of_discs(a, b, centers, radii), space.free)
    return replace(space, free=free)


class OmplAlgorithm(Algorithm):
    """Base of the OMPL planners; subclasses set ``name`` and ``planner``.

    Parameter ``caps`` (integer >= 1, default 8): the number of danger levels
    of the sweep, hence of solves under an evaluation budget (see the module
    docstring for the levels, the budget and the history: one generation per
    solve, ``info["solves"]`` with each solve's cap, status and checks).
    """

    planner: ClassVar[str] = ""
    # What the run's counted evaluations are: the problem's evaluations of the paths the
    # planner hands back, one or a few per solve. The planner's own cost, its motion
    # checks, happens inside OMPL and is recorded per solve in info["solves"], not in
    # the count, so these evaluations are compared with nobody else's.
    cost_unit: ClassVar[str] = "planned-path evaluations"

    parameter_constraints = {"caps": Integer(ge=1)}  # danger levels of the sweep

    def __init__(self, *, caps: int = 8):
        self.caps = int(caps)

    def _sweep(self, view: WorldView, budget: Budget):
        """The solves' caps ``[(tau, radii)]`` and the checks for all of them under ``budget``.

        Under an evaluation budget a cap whose radii equal an earlier cap's
        (every cap when there is no source) is the same problem and is
        solved once, its checks going to the others.
        Under a generation budget each of the G caps is a solve (a repeated
        cap is solved again from another seed), so a run has G generations.
        """

        def radii(tau):
            if tau is None:
                return np.zeros(len(view.sources))
            return np.asarray(view.radius(tau), float)

        if budget.generations is not None:
            levels = cap_levels(budget.generations, view.breakpoints)
            return [(t, radii(t)) for t in levels], budget.generations * CHECKS_PER_GENERATION
        if budget.seconds is not None:
            n = self.caps
        else:
            assert budget.evaluations is not None
            n = max(1, min(self.caps, budget.evaluations // 2))
        caps: list[tuple[float | None, np.ndarray]] = []
        for tau in cap_levels(n, view.breakpoints):
            r = radii(tau)
            if not any(np.array_equal(r, seen) for _, seen in caps):
                caps.append((tau, r))
        if budget.evaluations is None:
            return caps, 0  # seconds: no checks to share
        return caps, budget.evaluations - len(caps)

    def _run(self, problem, *, rng, seed, budget, callback):
        view = world_view(problem)
        caps, checks_left = self._sweep(view, budget)
        n_solves = len(caps)
        found_X: list[np.ndarray] = []
        found_F: list[np.ndarray] = []
        history: list[Generation] = []
        solves = []
        checks_total = 0
        seconds = budget.seconds
        for k, (tau, radii) in enumerate(caps):
            if seconds is not None:
                time_left = seconds - problem.cpu_time()
                if time_left <= 0:
                    break  # the caps not reached yet are not solved
                # Checks stand in for time where a planner sizes its batches on them:
                # the pace of the solves so far, else CHECKS_PER_SECOND.
                spent = problem.cpu_time()
                pace = checks_total / spent if checks_total and spent > 0 else CHECKS_PER_SECOND
                checks_left = max(1, int(time_left * pace))
            share = checks_left // (n_solves - k)
            space = _with_discs(view.space, view.sources, radii)
            ompl_seed = int(rng.integers(1, 2**32 - 1))
            planner_checks = int(share * PLANNER_SHARE)
            # Until the front holds a point, a solve may go past its share
            # (into the later solves') to reach its first exact solution,
            # keeping the shortening part of its share for the path.
            limit = planner_checks if found_F else checks_left - (share - planner_checks)
            timed = None
            if seconds is not None:
                time_share = time_left / (n_solves - k)
                planner_time = time_share * PLANNER_SHARE
                timed = TimeLimit(
                    planner_time,
                    planner_time if found_F else time_left - (time_share - planner_time),
                )
            if timed is None:
                result = solve(
                    space, self.planner, seed=ompl_seed, checks=planner_checks, limit=limit
                )
            else:
                result = solve(
                    space,
                    self.planner,
                    seed=ompl_seed,
                    checks=max(planner_checks, 1),
                    seconds=timed,
                )
            used = result.checks
            record = {"tau": -1.0 if tau is None else float(tau), "status": result.status}
            if timed is not None:
                # Shortening gets the checks of the planner's over PLANNER_SHARE, as a
                # share of checks would (time is not split inside the step).
                share = math.ceil(used / PLANNER_SHARE)
                if result.extended:
                    record["extended"] = True
            elif used > planner_checks:
                # An extended solve's share grows with it, the planner keeping
                # its PLANNER_SHARE of it, within what is left.
                share = min(checks_left, max(share, math.ceil(used / PLANNER_SHARE)))
                record["extended"] = True
            path = None
            fit_stop = None
            if seconds is not None:
                # The fit keeps to what is left of the solve's share of the seconds; while
                # the front is empty, to what is left of the run's (as an extended solve).
                until = seconds - time_left + time_share if found_F else seconds
                fit_stop = _clock_past(problem, until)
            if result.path is not None:
                path, tests = _fit(result.path, space.free, view, share - used, fit_stop)
                used += tests
            if path is not None:
                record["vertices"] = len(path)
                X, ok = view.encode([path])
                record["encoded"] = bool(ok[0])
                if ok[0]:
                    ev = problem.evaluate(X[:1])
                    record["feasible"] = bool(ev.feasible[0])
                    if ev.feasible[0]:
                        found_X.append(X[0])
                        found_F.append(ev.F[0])
            checks_left -= used
            checks_total += used
            record["checks"] = used
            solves.append(record)
            front_X, front_F = _front(found_X, found_F, problem.n_var)
            generation = Generation(
                k,
                getattr(problem, "count", 0),
                front_F.copy(),
                {"checks": float(checks_total), "front_size": float(len(front_F))},
                problem.cpu_time(),
            )
            history.append(generation)
            if callback is not None:
                callback(generation)
        front_X, front_F = _front(found_X, found_F, problem.n_var)
        info = {
            "checks": checks_total,
            "solves": solves,
            "unencodable": sum(1 for s in solves if s.get("encoded") is False),
        }
        return RunResult(
            X=front_X, F=front_F, history=history, n_generations=len(history), info=info
        )


def _fit(
    path, free, view: WorldView, allowance: int, stop: Callable[[], bool] | None = None
) -> tuple[np.ndarray | None, int]:
    """A planner's path made as short as its own vertices allow and fitted to the encoding.

    First, charged to the budget: the shortest sub-polyline of the planner's
    vertices (``best_subsequence``) with at most ``view.max_edges`` edges,
    moving forward when the encoding asks it, every edge free under the
    solve's own test; with the pairs of its greedy shortcut instead when
    ``allowance`` does not cover the pairs of all its vertices. When no
    sub-polyline of those vertices fits in the waypoints' K + 1 edges (a
    wiggly path has more turns than the encoding holds) or, for the lines,
    none moves forward all the way (the planner's path steps back somewhere,
    and only a shortcut between points along its edges skips that), the path
    is fitted
    as ``problem.encode`` would simplify it, and like the encoding that is
    not charged: the same search over the planner's path with points added
    every :data:`FIT_SPACING` of the map's size (at most
    :data:`FIT_VERTICES` vertices), which may turn at points along its
    edges. Returns ``(path or None, tests charged)``.

    ``stop`` (under a seconds budget: True once the fit's time is spent)
    bounds that search over the added points, which is up to 12,720 pair
    tests, seconds on a fine lines grid: its pairs are tested in batches
    while ``stop()`` is False (``best_subsequence``), and the fit is the best
    over the pairs tested (or None).
    """
    keys = view.forward
    raw = path
    pairs = (len(path) - 1) * (len(path) - 2) // 2
    tests = 0
    if pairs > allowance:
        path, tests = shortcut(path, free, allowance)
    fitted, more = best_subsequence(
        path,
        free,
        max_edges=view.max_edges,
        forward=None if keys is None else keys(path),
        allowance=allowance - tests,
    )
    if fitted is None and (view.max_edges is not None or keys is not None):
        xmin, ymin, xmax, ymax = view.space.bounds
        spacing = FIT_SPACING * max(xmax - xmin, ymax - ymin)
        dense = densify(raw, spacing, FIT_VERTICES)
        fitted, _ = best_subsequence(
            dense,
            free,
            max_edges=view.max_edges,
            forward=None if keys is None else keys(dense),
            stop=stop,
        )
    return fitted, tests + more


def _clock_past(problem, until: float) -> Callable[[], bool]:
    """Whether the run's CPU seconds (``problem.cpu_time()``) have reached ``until``."""
    return lambda: problem.cpu_time() >= until


def _front(X_list, F_list, n_var) -> tuple[np.ndarray, np.ndarray]:
    if not F_list:
        return np.zeros((0, n_var)), np.zeros((0, 2))
    X, F = np.asarray(X_list), np.asarray(F_list)
    _, first = np.unique(F, axis=0, return_index=True)
    first = np.sort(first)
    X, F = X[first], F[first]
    keep = non_dominated(F)
    order = np.argsort(F[keep, 0], kind="stable")
    return X[keep][order], F[keep][order]


class OmplRRTstar(OmplAlgorithm):
    """OMPL's RRT* in an epsilon-constraint sweep of shortest paths under danger caps."""

    name = "ompl-rrtstar"
    planner = "rrtstar"


class OmplInformedRRTstar(OmplAlgorithm):
    """OMPL's Informed RRT* (samples where shorter paths can be) in an epsilon-constraint sweep."""

    name = "ompl-informed-rrtstar"
    planner = "informed-rrtstar"


class OmplBITstar(OmplAlgorithm):
    """OMPL's BIT* (batch informed trees) in an epsilon-constraint sweep of shortest paths."""

    name = "ompl-bitstar"
    planner = "bitstar"


class OmplAORRTC(OmplAlgorithm):
    """OMPL's AORRTC (asymptotically optimal RRT-Connect) in an epsilon-constraint sweep."""

    name = "ompl-aorrtc"
    planner = "aorrtc"


class OmplFMTstar(OmplAlgorithm):
    """OMPL's FMT* (fast marching trees) in an epsilon-constraint sweep of shortest paths.

    FMT* draws its samples up front: one per eight checks of the solve's
    share (at least 16), so a larger budget means a denser sample set.
    """

    name = "ompl-fmt"
    planner = "fmt"


class OmplRRTConnect(OmplAlgorithm):
    """OMPL's RRT-Connect (first feasible path, not length-optimal) in an epsilon-constraint sweep.

    It stops at its first solution, so most of a share is left to the
    solves after it; its paths are far from shortest until shortcut.
    """

    name = "ompl-rrtconnect"
    planner = "rrtconnect"


ALGORITHMS = [
    OmplRRTstar,
    OmplInformedRRTstar,
    OmplBITstar,
    OmplAORRTC,
    OmplFMTstar,
    OmplRRTConnect,
]
