"""The danger-sweep solver: a reference front of free paths, put into a problem's encoding."""

from __future__ import annotations

import numpy as np

from pathbench import Algorithm, Generation, RunResult, ValidationError
from pathbench.abilities import Planar
from pathbench.dominance import non_dominated
from pathbench.params import Integer
from pathbench.problem import CountingProblem

from . import grid
from .front import DISC_MARGIN, admissible_radii, danger_levels, sweep
from .lines import (
    column_boxes,
    encode_lines,
    grid_checker,
    grid_world,
    lines_candidates,
    rounding_depth,
)
from .simplify import disc_free, reduce_vertices
from .visibility import Stopped, VisibilityGraph, circumscribed_polygons
from .worlds import free_path_front, plain_world

__all__ = ["DangerSweep"]


def _path_problem(problem):
    """The path-planning problem behind ``problem`` (unwrapping counters), or a ValidationError."""
    inner = problem
    while isinstance(inner, CountingProblem):
        inner = inner.inner
    needed: tuple[str, ...] = ()
    if _is_lines(inner):  # the paper's grid; a problem of another encoding is Planar
        needed = ("occupancy", "x_lines", "y_edges", "y_bounds", "sources_st", "frame")
    missing = [name for name in needed if not hasattr(inner, name)]
    if missing:
        raise ValidationError(
            f"danger-sweep: works on path-planning problems only; problem "
            f"{getattr(problem, 'name', '') or type(inner).__name__!r} ({type(inner).__name__}) "
            f"lacks {', '.join(missing)}"
        )
    return inner


def _is_lines(problem) -> bool:
    return not isinstance(problem, Planar) or problem.encoding == "lines"


class DangerSweep(Algorithm):
    """Best-known front of free paths: shortest paths under a sweep of danger caps.

    The danger degree is at most a cap ``tau`` exactly when the path avoids,
    around each source, the open disc of the admissible radius ``r_j(tau)``.
    For the caps 0, ``exp(-beta)``, ``levels`` caps evenly spaced strictly
    between ``exp(-beta)`` and 1, ``1 - 1e-9`` and 1 (``front.danger_levels``),
    the solver finds the shortest path avoiding
    the obstacles and those discs, evaluates each path exactly and keeps the
    non-dominated ones; they are then put into the problem's encoding
    (``problem.encode``), evaluated by the problem, and the feasible
    non-dominated ones returned.

    Where it plans:

    * "lines" problems (the paper's): on the problem's own grid model, whose
      obstacles are the occupied cells, in the S-T frame; only x-monotone
      paths are encodable. The encoded path (chords between the lines) can
      come closer to a source than planned, so the planned paths (and those
      of a second sweep with each disc replaced by column-wide boxes, whose
      chords avoid it) start a polishing by SLSQP: the shortest lines path
      under each cap, routes carried from cap to cap (``lines.py``). One
      path per cap is returned.
    * "waypoints" problems: on ``problem.world`` -- polygons by a visibility
      graph, a raster by a corner-graph search with exact string pulling
      and a corridor visibility graph; every path must also pass the
      World's ``exact_feasible``.

    Exact: each path's evaluation and feasibility check (and, finally, the
    problem's own). Approximate, with the bound where one is known: on
    polygons each disc is replaced by its circumscribed regular
    ``sides``-gon, so the path at a cap is feasible, no shorter than the
    exact shortest path avoiding discs of radius ``r_j`` and no longer than
    the one avoiding discs of radius ``r_j / cos(pi / sides)`` (along an arc
    the polygon adds at most a factor ``1 / cos(pi / sides)``); on a raster
    and after polishing (a local optimum) no bound is known. The caps are a
    grid: the front between them is not explored.

    Deterministic, ignores the seed; no generations (a run records one).
    The search makes no evaluation; the front is evaluated once by the
    problem (one evaluation per candidate path). Under an evaluation budget
    smaller than the number of candidates, that many candidates, evenly
    spread along the sweep's front, are evaluated. Under a seconds budget it
    sweeps 0, 1, 3, 7, ... (``2 m + 1`` after ``m``) levels below ``levels``,
    then ``levels``, one generation each, while CPU seconds are left, and
    returns the non-dominated union of their fronts. The passes share one
    visibility graph and the paths planned so far (their caps are nested:
    each pass bisects every gap of the one before, so it plans only its new
    caps), and within a pass the caps are visited from both ends, then by
    bisection (``front.anytime_order``), with the budget checked before each
    cap, the first included. The building of the visibility graph (on a fine
    "lines" grid, most of a second here) is stopped too, between batches of
    node pairs, and on "lines" problems the polishing before each SLSQP
    solve; a run stopped there returns what the passes before held (nothing,
    if the graph was not built). So a run overruns its seconds by at most one
    cap's search, one polishing solve or one batch of pairs, plus the
    encoding and evaluation of the pass it stopped; a pass reuses the earlier
    passes' reductions to ``k`` inner vertices (by cap and path), so that its
    encoding costs only its new paths.
    """

    name = "danger-sweep"
    deterministic = True
    cost_unit = "sweep candidates"
    conformance_xfail = {
        "generation_budget": "a sweep runs to completion; it has no generations to count",
    }

    parameter_constraints = {"levels": Integer(ge=0), "sides": Integer(ge=8)}

    def __init__(self, *, levels: int = 32, sides: int = 64):
        self.levels = int(levels)
        self.sides = int(sides)
        #: Under a seconds budget, the reductions to ``k`` inner vertices made by the passes
        #: of a run so far, by cap and path (:meth:`_within_k`, :meth:`_reduced`), so that
        #: a pass redoes none of an earlier pass's; None otherwise (nothing is kept).
        self._memo: dict | None = None

    def free_front(
        self,
        problem,
        graph: VisibilityGraph | None = None,
        stop=None,
        planned=None,
        checkers: dict | None = None,
    ):
        """The sweep's front in the planning frame (S-T for "lines", world otherwise).

        ``graph`` is the planning world's visibility graph when already built
        (:meth:`planning_graph`), ``stop`` the early stop between caps,
        ``planned`` the run's cache of planned paths (``front.sweep``),
        ``checkers`` that of its exact check (``worlds.free_path_front``).
        """
        if _is_lines(problem):
            world = grid_world(problem)
            return free_path_front(
                world,
                levels=self.levels,
                sides=self.sides,
                depth=rounding_depth(world),
                graph=graph,
                stop=stop,
                planned=planned,
                checkers=checkers,
            )
        world = problem.world

        def exact(path) -> bool:
            return bool(world.exact_feasible(np.asarray(path, float)[None])[0])

        return free_path_front(
            plain_world(world),
            levels=self.levels,
            sides=self.sides,
            checker=exact,
            graph=graph,
            stop=stop,
            planned=planned,
            checkers=checkers,
        )

    @staticmethod
    def planning_graph(problem, stop=None) -> VisibilityGraph | None:
        """The visibility graph of the world the sweep plans in (None on a raster): built once
        per run, shared by every cap (and, on "lines" problems, by both sweeps). ``stop``
        makes its building stoppable (``VisibilityGraph``: :class:`Stopped` is raised)."""
        if _is_lines(problem):
            world = grid_world(problem)
        else:
            world = plain_world(problem.world)
            if world.raster is not None:
                return None
        return VisibilityGraph(world.start, world.target, world.bounds, world.polygons, stop)

    def box_front(self, problem, graph: VisibilityGraph | None = None, stop=None, planned=None):
        """On a "lines" problem: the sweep with each disc replaced by its column boxes.

        Those paths bend only on the lines, so they are encoded exactly and
        their chords avoid the discs; they start the polishing (``lines.py``).
        """
        world = grid_world(problem)
        if graph is None:
            graph = VisibilityGraph(world.start, world.target, world.bounds, world.polygons)
        vis = graph

        def planner(centres, radii):
            return vis.shortest_path(column_boxes(problem, centres, radii), stop=stop)

        return sweep(
            planner,
            grid_checker(problem),
            (world.positions, world.d_min, world.d_max),
            world.beta,
            danger_levels(world.beta, self.levels),
            stop=stop,
            planned=planned,
        )

    @staticmethod
    def stop_rule(problem, budget):
        """The early stop of a run: a predicate asked between caps, True once a seconds budget
        (``budget.kind == "seconds"``) is spent (``budget.exhausted(problem)``: the run's CPU
        seconds, ``problem.cpu_time()``); None under any other budget (every cap is visited)."""
        if budget is None or getattr(budget, "kind", None) != "seconds":
            return None
        return lambda: bool(budget.exhausted(problem))

    def _encode(self, problem, paths, caps=None):
        if _is_lines(problem):
            planar = isinstance(problem, Planar)
            if planar:
                to_world = problem.frame.to_world
                return problem.encode([to_world(p) for p in paths])
            return encode_lines(problem, paths)
        if caps is not None and getattr(problem.world, "raster", None) is not None:
            paths = self._within_k(problem, paths, caps)
        return problem.encode(paths)

    def _reduced(self, problem, paths, caps, graph):
        """On a polygon world, decision vectors of the paths with more than ``k`` inner
        vertices brought to ``k`` off their caps' discs (:meth:`_within_k`), beside the
        encoding's own simplification (which keeps off obstacles only: round a disc it cuts
        in, and the finer the polygons, the more vertices it drops, so that finer settings
        gave worse fronts).

        A path that cannot be reduced (round many discs, its merges run into
        other discs or obstacles) is planned again at its cap with polygons of
        half as many sides, then a quarter, down to 8 (each still contains its
        disc; fewer vertices to drop), and the first one reduced is taken: at a
        cap that two settings share, the finer one thus also finds the coarser
        one's path.
        """
        k = getattr(problem, "k", None)
        reduced = self._within_k(problem, paths, caps)
        world = problem.world
        s = world.sources
        positions = np.asarray(s.positions, float).reshape(-1, 2)
        for n, (path, cap) in enumerate(zip(paths, caps, strict=True)):
            if graph is None or not isinstance(k, int) or len(path) - 2 <= k:
                continue
            if reduced[n] is not path:
                continue
            key = ("coarse", float(cap), path.shape, path.tobytes())
            if self._memo is not None and key in self._memo:
                if self._memo[key] is not None:
                    reduced[n] = self._memo[key]
                continue
            radii = admissible_radii(float(cap), s.d_min, s.d_max, float(world.beta))
            active = radii > 0
            sides = self.sides // 2
            while sides >= 8:
                polygons = circumscribed_polygons(
                    positions[active], radii[active] * (1.0 + DISC_MARGIN), sides
                )
                coarse = graph.shortest_path(polygons)
                sides //= 2
                if coarse is None or not world.exact_feasible(coarse[None])[0]:
                    continue
                (again,) = self._within_k(problem, [coarse], [cap])
                if len(again) - 2 <= k:
                    reduced[n] = again
                    break
            if self._memo is not None:
                self._memo[key] = reduced[n] if reduced[n] is not path else None
        extra = [r for r, p in zip(reduced, paths, strict=True) if r is not p]
        if not extra:
            return np.empty((0, problem.n_var))
        X, ok = problem.encode(extra)
        return np.asarray(X, dtype=float).reshape(len(extra), -1)[np.asarray(ok, bool)]

    def _within_k(self, problem, paths, caps) -> list[np.ndarray]:
        """Each path brought to ``k`` inner vertices off its cap's discs.

        The encoding's own simplification keeps off obstacles only, so a path
        round a disc (one vertex per polygon side) could lose its danger cap;
        ``simplify.reduce_vertices`` keeps it. A path it cannot reduce (or
        with at most ``k`` inner vertices) is returned as it is (the same
        object). On a raster world the reduced paths replace the paths; on a
        polygon world they join them (:meth:`_reduced`).
        """
        k = getattr(problem, "k", None)
        world = problem.world
        if not isinstance(k, int):
            return list(paths)
        s = world.sources
        out = []
        for path, cap in zip(paths, caps, strict=True):
            if len(path) - 2 <= k:
                out.append(path)
                continue
            key = (float(cap), path.shape, path.tobytes())
            if self._memo is not None and key in self._memo:
                reduced = self._memo[key]
            else:
                radii = admissible_radii(float(cap), s.d_min, s.d_max, float(world.beta))
                active = radii > 0
                test = disc_free(
                    world.segments_free,
                    np.asarray(s.positions).reshape(-1, 2)[active],
                    radii[active] * (1.0 + DISC_MARGIN),
                )
                reduced = reduce_vertices(path, k, test)
                if self._memo is not None:
                    self._memo[key] = reduced
            out.append(path if reduced is None else reduced)
        return out

    def warm_up(self, problem) -> None:
        """On a raster world, the compiled line of sight loaded (or compiled, 5 to 8 s of CPU
        the first time after an install) before the run's clocks start."""
        world = getattr(problem, "world", None)
        if getattr(world, "raster", None) is not None:
            grid.compiled_walk()

    def _run(self, problem, *, rng, seed, budget, callback):
        if budget.seconds is None:
            return self._sweep_once(problem, budget, callback)
        steps, levels = [], 0
        while levels < self.levels:
            steps.append(levels)
            levels = 2 * levels + 1
        history, X, F = [], np.empty((0, problem.n_var)), np.empty((0, 2))
        result = None
        # One graph and one cache of planned paths for every pass: the levels 0, 1, 3, 7, ...
        # give nested caps (each pass bisects every gap of the one before), so a pass plans
        # only its new caps, visited in the anytime order between stops.
        shared: dict = {}
        for index, levels in enumerate([*steps, self.levels]):
            if index and budget.exhausted(problem):
                break
            sweeper = DangerSweep(levels=levels, sides=self.sides)
            sweeper._memo = shared.setdefault("reduced", {})
            result = sweeper._sweep_once(problem, budget, shared=shared)
            X, F = np.vstack([X, result.X]), np.vstack([F, result.F])
            keep = np.flatnonzero(non_dominated(F))
            _, first = np.unique(F[keep], axis=0, return_index=True)
            keep = keep[np.sort(first)]
            keep = keep[np.argsort(F[keep, 0], kind="stable")]
            X, F = X[keep], F[keep]
            generation = Generation(index, problem.count, F.copy(), result.info, problem.cpu_time())
            history.append(generation)
            if callback is not None:
                callback(generation)
        assert result is not None  # the first sweep always runs
        info = {**result.info, "front_size": len(F), "passes": len(history)}
        return RunResult(X=X, F=F, history=history, n_generations=len(history), info=info)

    def _nothing(self, problem) -> RunResult:
        """The result of a sweep stopped before its graph was built: no path, one generation."""
        info = {"stopped": True, "caps_visited": 0, "free_front_size": 0, "front_size": 0}
        generation = Generation(0, getattr(problem, "count", 0), np.empty((0, 2)), info)
        return RunResult(
            X=np.empty((0, problem.n_var)),
            F=np.empty((0, 2)),
            history=[generation],
            n_generations=1,
            info=info,
        )

    def _sweep_once(self, problem, budget, callback=None, shared: dict | None = None):
        """One sweep at ``self.levels``; ``shared`` (kept by the caller across sweeps of one
        run) holds the planning graph and the planned paths of both sweeps."""
        inner = _path_problem(problem)
        lines = _is_lines(inner)
        stop = self.stop_rule(problem, budget)
        shared = {} if shared is None else shared
        if "graph" not in shared:
            try:
                shared["graph"] = self.planning_graph(inner, stop)
            except Stopped:  # the seconds were spent before the graph was built
                return self._nothing(problem)
        graph = shared["graph"]
        front = self.free_front(
            inner, graph, stop, shared.setdefault("free", {}), shared.setdefault("checkers", {})
        )
        X = np.empty((0, problem.n_var))
        caps = front.caps
        if front.paths:
            X, ok = self._encode(inner, front.paths, caps)
            ok = np.asarray(ok, bool)
            X = np.asarray(X, dtype=float).reshape(len(front.paths), -1)[ok]
            caps = caps[ok]
            if not lines and getattr(inner.world, "raster", None) is None:
                Xr = self._reduced(inner, front.paths, front.caps, graph)
                X = np.vstack([X, Xr])
        encoded = len(X)
        if lines:
            boxed = self.box_front(inner, graph, stop, shared.setdefault("box", {}))
            if boxed.paths:
                Xb, okb = encode_lines(inner, boxed.paths)
                X = np.vstack([X, Xb[okb]])
                caps = np.concatenate([caps, boxed.caps[okb]])
            X = lines_candidates(inner, X, caps, stop)
        candidates = len(X)
        if budget.evaluations is not None and budget.evaluations < len(X):
            pick = np.unique(np.linspace(0, len(X) - 1, budget.evaluations).round().astype(int))
            X = X[pick]
        Xs, Fs = [np.empty((0, problem.n_var))], [np.empty((0, 2))]
        if len(X):
            ev = problem.evaluate(X)
            Xs.append(X[ev.feasible])
            Fs.append(ev.F[ev.feasible])
        X, F = np.concatenate(Xs), np.concatenate(Fs)
        if len(F):
            keep = np.flatnonzero(non_dominated(F))
            _, first = np.unique(F[keep], axis=0, return_index=True)
            keep = keep[np.sort(first)]
            keep = keep[np.lexsort((F[keep, 1], F[keep, 0]))]
            X, F = X[keep], F[keep]
        info = dict(front.info)
        info.update(
            free_front_size=len(front.paths),
            encoded=encoded,
            candidates=candidates,
            front_size=len(F),
        )
        generation = Generation(0, getattr(problem, "count", 0), F.copy(), info)
        if callback is not None:
            callback(generation)
        return RunResult(X=X, F=F, history=[generation], n_generations=1, info=info)
