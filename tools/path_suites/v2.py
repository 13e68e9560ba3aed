"""pathbench-v2: best-known waypoints fronts of pathbench-v1's instances.

``recipes/pathbench-v2.toml`` holds the danger-sweep settings and the planners united;
``python -m tools.path_suites pathbench-v2 [INSTANCE ...]`` writes the named instances'
fronts, then the manifest.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from pathbench.algorithm import Budget
from pathbench.registry import get_registry

from pathbench_plugins.problems.path_planning.suite import SUITES_DIR, load_suite  # isort: skip

from .common import (
    _Candidates,
    _instance_toml,
    _take_new_front,
    _write_front,
    recipe,
    v1_front_source,
    write_manifest,
)

RECIPE = recipe("pathbench-v2")

#: The danger-sweep settings (levels, sides) and the planners the waypoints reference
#: unites (see the recipe).
V2_SWEEPS = tuple((int(a), int(b)) for a, b in RECIPE["waypoints"]["sweeps"])
V2_PLANNERS = tuple((str(name), dict(params)) for name, params in RECIPE["waypoints"]["planners"])
V2_PLANNER_SEEDS = tuple(int(s) for s in RECIPE["waypoints"]["planner_seeds"])
V2_PLANNER_EVALUATIONS = int(RECIPE["waypoints"]["planner_evaluations"])


def _segments_clear(world, a, b, radii) -> np.ndarray:
    """``(M,)`` bool: segments ``a[i] -> b[i]`` free of obstacles and outside every disc.

    The discs are the open discs of radius ``radii[j]`` around the world's danger
    sources (a path outside all of them has a danger degree at most the cap they stand
    for; distances are compared with a relative slack of 1e-12).
    """
    a = np.asarray(a, dtype=float).reshape(-1, 2)
    b = np.asarray(b, dtype=float).reshape(-1, 2)
    ok = world.segments_free(a, b)
    positions = np.asarray(world.sources.positions, dtype=float).reshape(-1, 2)
    if len(positions) and len(a):
        d = b - a
        dd = (d * d).sum(axis=1)
        ap = positions[:, None, :] - a[None, :, :]
        t = np.clip(
            np.where(dd > 0, (ap * d).sum(axis=2) / np.where(dd > 0, dd, 1.0), 0.0), 0.0, 1.0
        )
        gap = ap - t[..., None] * d[None]
        dist = np.hypot(gap[..., 0], gap[..., 1])  # (sources, segments)
        ok &= (dist >= np.asarray(radii, float)[:, None] * (1.0 - 1e-12)).all(axis=0)
    return ok


def fit_waypoints(problem, path, danger: float):
    """A waypoints decision vector for ``path`` that keeps its danger degree, or None.

    ``problem.encode`` brings a polyline with more than K inner vertices to K by
    removing the vertices whose shortcut is free of obstacles, which may cut
    into the discs the path went round: its danger degree can rise up to 1.
    Here every move keeps each new segment free of obstacles and outside the
    discs of radius ``world.danger_radius(danger)``, so the danger degree stays
    at most ``danger``. The moves, repeated until K inner vertices are left:
    remove the inner vertex whose shortcut saves the most length; where no
    shortcut is clear, replace two consecutive inner vertices by the
    intersection of the lines of their outer segments (it moves the path away
    from a convex disc it went round), choosing the one adding the least length.
    Fewer than K inner vertices are padded by ``problem.encode``.
    """
    world = problem.world
    pts = np.asarray(path, dtype=float).reshape(-1, 2)
    radii = np.asarray(world.danger_radius(float(danger)), dtype=float)
    lo, hi = problem.xl.reshape(-1, 2)[0], problem.xu.reshape(-1, 2)[0]
    while len(pts) - 2 > problem.k:
        prev, mid, nxt = pts[:-2], pts[1:-1], pts[2:]
        clear = _segments_clear(world, prev, nxt, radii)
        if clear.any():
            saving = (
                np.hypot(*(mid - prev).T) + np.hypot(*(nxt - mid).T) - np.hypot(*(nxt - prev).T)
            )
            j = int(np.argmax(np.where(clear, saving, -np.inf)))
            pts = np.delete(pts, j + 1, axis=0)
            continue
        a, b, c, d = pts[:-3], pts[1:-2], pts[2:-1], pts[3:]
        u, v = b - a, c - d  # b + s u = c + t v, s, t >= 0
        det = u[:, 0] * (-v[:, 1]) + v[:, 0] * u[:, 1]
        rhs = c - b
        with np.errstate(divide="ignore", invalid="ignore"):
            s = (rhs[:, 0] * (-v[:, 1]) + v[:, 0] * rhs[:, 1]) / det
            t = (u[:, 0] * rhs[:, 1] - u[:, 1] * rhs[:, 0]) / det
        finite = np.isfinite(s) & np.isfinite(t)
        q = b + np.where(finite, s, 0.0)[:, None] * u
        good = finite & (s >= 0) & (t >= 0) & (q >= lo).all(axis=1) & (q <= hi).all(axis=1)
        if good.any():
            idx = np.flatnonzero(good)
            ok = _segments_clear(world, a[idx], q[idx], radii) & _segments_clear(
                world, q[idx], d[idx], radii
            )
            good[idx] = ok
        if not good.any():
            return None
        added = (
            np.hypot(*(q - a).T)
            + np.hypot(*(d - q).T)
            - np.hypot(*(b - a).T)
            - np.hypot(*(c - b).T)
            - np.hypot(*(d - c).T)
        )
        j = int(np.argmin(np.where(good, added, np.inf)))
        pts = np.concatenate([pts[: j + 1], q[j][None], pts[j + 3 :]])
    X, ok = problem.encode([pts])
    return X[0] if ok[0] else None


def best_known_front(
    problem,
    *,
    sweeps=V2_SWEEPS,
    planners=V2_PLANNERS,
    planner_seeds=V2_PLANNER_SEEDS,
    known=(),
    registry=None,
    log=None,
) -> dict[str, Any]:
    """pathbench-v2's reference front of a waypoints problem, with each point's provenance.

    The candidates: for every danger-sweep setting of ``sweeps``, the front
    its run returns (``fit = "run"``), its free paths put into the encoding by
    ``problem.encode`` (``"encode"``, v1's way) and the same free paths fitted
    to K waypoints by :func:`fit_waypoints` (``"keep-danger"``); and the
    fronts of the OMPL ``planners`` (each at ``V2_PLANNER_EVALUATIONS``
    evaluations, seeds ``planner_seeds``) where OMPL is installed; and last
    the ``known`` ``(source, X)`` pairs (pathbench-v2 passes v1's front). Every
    candidate is evaluated by the problem and kept only if feasible and
    exactly feasible (``problem.exact_check``); the front is their
    non-dominated union (the first source of a point found twice is kept),
    sorted by length. ``sources`` lists the settings, ``source`` gives each
    point's index into it.
    """
    registry = registry or get_registry()
    candidates = _Candidates(problem)
    add, Xs = candidates.add, candidates.Xs

    for levels, sides in sweeps:
        algorithm = registry.load_algorithm("danger-sweep", levels=levels, sides=sides)
        params = {"levels": levels, "sides": sides}
        # danger-sweep's own front, as a study's run of it returns it
        add(
            {"algorithm": "danger-sweep", "params": params, "seed": 0, "fit": "run"},
            algorithm.run(problem, seed=0).X,
        )
        free = algorithm.free_front(problem)
        # the free paths put into the encoding by the encoding's own simplification (v1's way)
        encoded, ok = problem.encode(free.paths) if free.paths else (np.empty((0, 0)), [])
        add(
            {"algorithm": "danger-sweep", "params": params, "seed": 0, "fit": "encode"},
            np.asarray(encoded)[np.asarray(ok, bool)] if free.paths else [],
        )
        fitted = [
            fit_waypoints(problem, path, danger)
            for path, danger in zip(free.paths, free.F[:, 1], strict=True)
        ]
        add(
            {"algorithm": "danger-sweep", "params": params, "seed": 0, "fit": "keep-danger"},
            [x for x in fitted if x is not None],
        )
        if log:
            log(f"  danger-sweep {params}: {len(Xs[-2])} encoded, {len(Xs[-1])} fitted")
    names = set(registry.names("algorithm"))
    for name, params in planners:
        if name not in names:
            continue
        for seed in planner_seeds:
            try:
                algorithm = registry.load_algorithm(name, **params)
            except Exception as exc:  # OMPL not installed: the planners are optional
                if log:
                    log(f"  {name}: left out ({exc})")
                break
            result = algorithm.run(
                problem, seed=seed, budget=Budget(evaluations=V2_PLANNER_EVALUATIONS)
            )
            add(
                {
                    "algorithm": name,
                    "params": {**params, "evaluations": V2_PLANNER_EVALUATIONS},
                    "seed": seed,
                    "fit": "planner",
                },
                result.X,
            )
            if log:
                log(f"  {name} seed {seed}: {len(result.X)} points")
    for source, X in known:
        add(dict(source), X)
    return candidates.front({"waypoints": int(problem.k)})


V2 = "pathbench-v2"


def write_v2_front(name: str, folder: Path | None = None, *, log=print, **options) -> Path:
    """Compute pathbench-v2's waypoints front of instance ``name`` (:func:`best_known_front`)
    into ``folder/fronts/<name>.waypoints.json``, with v1's reference point; its path.

    The reference point is v1's: the rule's shortest length comes from both encodings'
    fronts, and :func:`write_v2_manifest` checks that the new front leaves it unchanged.
    """
    instance = {i.name: i for i in load_suite("pathbench-v1").instances}[name]
    front = best_known_front(
        instance.load_problem("waypoints"),
        log=log,
        known=[v1_front_source(instance, "waypoints")],
        **options,
    )
    return _write_front(front, instance, "waypoints", folder or SUITES_DIR / V2, log)


def write_v2_manifest(folder: Path | None = None) -> Path:
    """pathbench-v2's ``suite.toml``: v1's instances and lines fronts (its files, by relative
    path), the waypoints fronts of ``folder/fronts``; refuses a front that moves a reference
    point by the suite's rule."""
    folder = Path(folder) if folder is not None else SUITES_DIR / V2
    v1_folder = SUITES_DIR / "pathbench-v1"
    v1 = tomllib.loads((v1_folder / "suite.toml").read_text(encoding="utf-8"))
    up = Path("..") / "pathbench-v1"
    reasons: list[str] = []
    lines = [
        f"# {V2}: a frozen suite of path-planning instances. Never edited in place:",
        "# a change of instance, model or reference solver makes the next version.",
        f'name = "{V2}"',
        f"description = \"pathbench-v1's {len(v1['instances'])} instances with best-known "
        'waypoints reference fronts"',
        "",
        "[rules]",
        'instances = "pathbench-v1\'s scenario files, unchanged"',
        "lines = \"reference front: pathbench-v1's (lattice, levels = 201, rows = true), "
        'unchanged"',
        'waypoints = "reference front: the non-dominated union of danger-sweep at (levels, '
        "sides) in " + ", ".join(f"({a}, {b})" for a, b in V2_SWEEPS) + ": each run's "
        "front, and each sweep's free paths put into the encoding by problem.encode and by "
        "fit_waypoints (which keeps each path's danger degree), and pathbench-v1's front; "
        'every point feasible and exactly feasible; K = 8 waypoints, 16 on maps"',
        f'hv_ref = "{v1["rules"]["hv_ref"]}"',
        f'map_danger = "{v1["rules"]["map_danger"]}"',
        "",
        "[providers.lines]",
        'algorithm = "lattice"',
        "params = { levels = 201, rows = true }",
        "",
        "[providers.waypoints]",
        'algorithm = "best-known"',
        "params = { waypoints = 8, map_waypoints = 16 }",
    ]
    for entry in v1["instances"]:
        entry = dict(entry)
        entry["scenario"] = (up / entry["scenario"]).as_posix()
        if "front" in entry["lines"]:
            entry["lines"] = {**entry["lines"], "front": (up / entry["lines"]["front"]).as_posix()}
        if not _take_new_front(entry, "waypoints", folder, "v2", reasons):
            continue
        lines += _instance_toml(entry)
    return write_manifest(folder, lines, reasons)


def build(only: list[str] | None = None, folder: Path | None = None) -> Path:
    """The recipe's build: the waypoints fronts of the instances ``only``, then the manifest."""
    for name in only or ():
        write_v2_front(name, folder)
    return write_v2_manifest(folder)
