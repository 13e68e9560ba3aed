"""The generator of pathbench-v1: its instances from fixed seeds, and their reference fronts.

``recipes/pathbench-v1.toml`` holds the map pairs and the rule of the maps' danger sources;
``python -m tools.path_suites pathbench-v1 [INSTANCE ...]`` writes the suite's files.
"""

from __future__ import annotations

import json
import math
import time
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from pathbench.dominance import non_dominated
from pathbench.errors import ValidationError
from pathbench.indicators import hypervolume
from pathbench.registry import get_registry
from pathbench.study.jobs import versions

from pathbench_plugins.problems.path_planning import SCENARIO_DIR  # isort: skip
from pathbench_plugins.problems.path_planning.loading import read_problem_file  # isort: skip
from pathbench_plugins.problems.path_planning.mapfiles import read_map, read_scen_pair  # isort: skip
from pathbench_plugins.problems.path_planning.random_scenario import random_scenario_data  # isort: skip
from pathbench_plugins.problems.path_planning.suite import (  # isort: skip
    ENCODINGS,
    MAP_WAYPOINTS,
    REFERENCE_PROVIDERS,
    SUITES_DIR,
    WAYPOINTS,
)

from .common import _toml_value, hv_reference, recipe, scenario_toml

RECIPE = recipe("pathbench-v1")


def _u_trap(rng, x_back: float, y_mid: float) -> list[list[float]]:
    """A U-shaped obstacle opening toward -x (toward S): back wall at ``x_back``."""
    depth = float(rng.uniform(10.0, 16.0))  # how far the arms reach toward S
    height = float(rng.uniform(16.0, 26.0))  # outer height
    wall = float(rng.uniform(2.0, 3.0))  # thickness of the back wall and the arms
    x0, x1 = x_back - depth, x_back
    y0, y1 = y_mid - height / 2, y_mid + height / 2
    return [
        [x0, y0],
        [x1, y0],
        [x1, y1],
        [x0, y1],
        [x0, y1 - wall],
        [x1 - wall, y1 - wall],
        [x1 - wall, y0 + wall],
        [x0, y0 + wall],
    ]


def _sources(rng, n: int, obstacles, *, x=(15.0, 85.0), y=(-20.0, 20.0)) -> list[dict]:
    """``n`` sources (radii 5, 15) uniform over ``x`` by ``y``, each 1 unit clear of obstacles."""
    polygons = [shapely.Polygon(o) for o in obstacles]
    out: list[dict] = []
    while len(out) < n:
        at = [float(rng.uniform(*x)), float(rng.uniform(*y))]
        if not any(p.buffer(1.0).contains(shapely.Point(at)) for p in polygons):
            out.append({"at": [round(at[0], 3), round(at[1], 3)], "d_min": 5.0, "d_max": 15.0})
    return out


def _plain(name: str, description: str, obstacles, sources) -> dict:
    return {
        "name": name,
        "description": description,
        "start": [0.0, 0.0],
        "target": [100.0, 0.0],
        "grid": {"lines": 9, "rows": 100, "y_bounds": [-50.0, 50.0]},
        "danger": {"beta": 3.0, "sources": sources},
        "obstacles": [{"vertices": [[round(a, 3), round(b, 3)] for a, b in o]} for o in obstacles],
    }


def _traps(index: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    count = 2 + index % 2
    backs = np.sort(rng.uniform(30.0, 85.0, count))
    obstacles = []
    for x_back in backs:
        obstacles.append(_u_trap(rng, float(x_back), float(rng.uniform(-8.0, 8.0))))
    return _plain(
        f"traps-{index}",
        f"{count} U-shaped traps opening toward S (seed {seed})",
        obstacles,
        _sources(rng, 2, obstacles),
    )


def _passages(index: int, seed: int) -> dict:
    """Walls across the band, each cut by narrow gaps (3 to 5 units) at random heights."""
    rng = np.random.default_rng(seed)
    count = 2 + index % 2
    # walls two columns apart or more: a column between walls lets the path change height
    columns = np.sort(rng.choice(np.array([2, 4, 6, 8]), size=count, replace=False))
    obstacles = []
    for column in columns:
        x0 = 10.0 * column + float(rng.uniform(3.0, 5.0))
        x1 = x0 + 2.0
        gaps = int(rng.integers(1, 3))
        centres = np.sort(rng.uniform(-40.0, 40.0, gaps))
        edges = [-50.0]
        for c in centres:
            width = float(rng.uniform(3.0, 5.0))
            edges += [c - width / 2, c + width / 2]
        edges.append(50.0)
        for y0, y1 in zip(edges[0::2], edges[1::2], strict=True):
            if y1 - y0 > 0.5:
                obstacles.append([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    return _plain(
        f"passages-{index}",
        f"{count} walls across the band with narrow gaps (seed {seed})",
        obstacles,
        _sources(rng, 2, obstacles),
    )


def _random(
    name: str, *, obstacles: int, sources: int, size, seed: int, what: str, y=(-20.0, 20.0)
) -> dict:
    """The random family's obstacles; its sources redrawn near the S-T line (:func:`_sources`,
    ``numpy.random.default_rng(seed + 10000)``), where they bear on the trade-off."""
    data = random_scenario_data(obstacles=obstacles, sources=0, size=size, seed=seed)
    rng = np.random.default_rng(seed + 10000)
    data["danger"]["sources"] = _sources(
        rng, sources, [o["vertices"] for o in data["obstacles"]], y=y
    )
    data["name"] = name
    data["description"] = f"{what}: " + data["description"]
    return data


#: The map instances: (map stem, .scen index) at fixed indices.
#: The map instances' (map, pair) and the rules of their danger and grid (see the recipe).
MAP_PAIRS = tuple((str(stem), int(pair)) for stem, pair in RECIPE["maps"]["pairs"])
MAP_SOURCES = int(RECIPE["maps"]["sources"])
MAP_D_MIN, MAP_D_MAX = float(RECIPE["maps"]["d_min"]), float(RECIPE["maps"]["d_max"])
MAP_GRID_CELL = float(RECIPE["maps"]["grid_cell"])


def _map_instance(index: int, stem: str, pair: int, maps: Path) -> dict:
    """A .scen pair with ``MAP_SOURCES`` danger sources, by the rule of the suite.

    The rule: with ``numpy.random.default_rng(3000 + index)``, draw free cells
    uniformly among those whose centre is more than ``d_max`` from both S and
    T, without replacement; the sources sit at those cells' centres.
    """
    chosen = read_scen_pair(maps / f"{stem}-random-1.scen", pair)
    raster = read_map(maps / f"{stem}.map")
    rows, cols = raster.shape
    free = []
    for r in range(rows):
        for c in range(cols):
            if raster.occupied[r, c]:
                continue
            x = raster.origin[0] + (c + 0.5) * raster.resolution
            y = raster.origin[1] + (r + 0.5) * raster.resolution
            if min(math.dist((x, y), chosen.start), math.dist((x, y), chosen.goal)) > MAP_D_MAX:
                free.append((x, y))
    rng = np.random.default_rng(3000 + index)
    picks = rng.choice(len(free), size=MAP_SOURCES, replace=False)
    # The paper's grid for the lines encoding: cells at most MAP_GRID_CELL map cells on a side
    # (so the grid cells of S and T stay inside their own free map cells), over a band of
    # half-width the map's diagonal (it covers the whole map in the S-T frame).
    straight = math.dist(chosen.start, chosen.goal)
    half = math.hypot(rows, cols) * raster.resolution
    grid = {
        "lines": math.ceil(straight / MAP_GRID_CELL) - 1,
        "rows": math.ceil(2 * half / MAP_GRID_CELL),
        "y_bounds": [-half, half],
    }
    return {
        "name": f"maps-{index}",
        "description": f"{stem}-random-1.scen pair {pair} with {MAP_SOURCES} danger sources",
        "map": f"../../../maps/{stem}.map",
        "start": list(chosen.start),
        "target": list(chosen.goal),
        "grid": grid,
        "danger": {
            "beta": 3.0,
            "sources": [
                {
                    "at": [float(free[i][0]), float(free[i][1])],
                    "d_min": MAP_D_MIN,
                    "d_max": MAP_D_MAX,
                }
                for i in sorted(picks)
            ],
        },
    }


def generate_v1() -> list[tuple[str, str, dict]]:
    """``(class, note, scenario data)`` of every instance of pathbench-v1, in order."""
    out = []
    for name, note in (
        (
            "paper-exp1",
            "the paper's first scenario: six convex obstacles, two "
            "sources beside the straight line",
        ),
        ("paper-exp2", "the paper's second: two U-shaped traps opening toward S"),
    ):
        data = tomllib.loads((SCENARIO_DIR / f"{name}.toml").read_text(encoding="utf-8"))
        out.append(("paper", note, data))
    for i, (n, seed) in enumerate(((10, 101), (25, 102), (45, 103)), start=1):
        out.append(
            (
                "scattered",
                f"{n} random star-shaped obstacles (density {i} of 3): "
                "many homotopy classes, short detours",
                _random(
                    f"scattered-{i}",
                    obstacles=n,
                    sources=3,
                    size=(3.0, 9.0),
                    seed=seed,
                    what="scattered",
                ),
            )
        )
    for i in range(1, 5):
        out.append(
            (
                "traps",
                "U-shaped traps opening toward S: the straight line leads into a dead end",
                _traps(i, 200 + i),
            )
        )
    for i in range(1, 5):
        out.append(
            (
                "passages",
                "walls across the band: every path threads narrow gaps "
                "(few feasible rows per wall)",
                _passages(i, 300 + i),
            )
        )
    for i, (n, seed) in enumerate(((2, 401), (3, 402), (3, 403), (4, 404)), start=1):
        out.append(
            (
                "danger",
                f"{10 + 2 * i} danger sources, {n} small obstacles: the trade-off "
                "is the whole problem",
                _random(
                    f"danger-{i}",
                    obstacles=n,
                    sources=10 + 2 * i,
                    size=(3.0, 7.0),
                    seed=seed,
                    what="danger",
                    y=(-30.0, 30.0),
                ),
            )
        )
    maps = SCENARIO_DIR.parent / "maps"
    for i, (stem, pair) in enumerate(MAP_PAIRS, start=1):
        out.append(
            (
                "maps",
                f"{stem} map: walls force turning back; the paper's encoding "
                "cannot express the path",
                _map_instance(i, stem, pair, maps),
            )
        )
    return out


def compute_front(problem, encoding: str, registry=None) -> dict[str, Any]:
    """The reference front of ``problem`` in ``encoding`` by pathbench-v1's provider (seed 0).

    In the waypoints encoding that is danger-sweep as it was when v1 was made:
    its free paths put into the encoding by ``problem.encode`` (the encoding's
    own simplification), evaluated by the problem, the feasible non-dominated
    ones kept. (danger-sweep's run now brings each path to K waypoints off its
    cap's discs first, which gives a better front: see pathbench-v2.)
    """
    registry = registry or get_registry()
    provider = REFERENCE_PROVIDERS[encoding]
    algorithm = registry.load_algorithm(provider["algorithm"], **provider["params"])
    started = time.perf_counter()
    if encoding == "waypoints":
        free = algorithm.free_front(problem)
        X, ok = problem.encode(free.paths) if free.paths else (np.empty((0, problem.n_var)), [])
        X = np.asarray(X, dtype=np.float64).reshape(-1, problem.n_var)[np.asarray(ok, bool)]
        ev = problem.evaluate(X)
        X, F = X[ev.feasible], ev.F[ev.feasible]
        keep = np.flatnonzero(non_dominated(F)) if len(F) else np.empty(0, dtype=int)
        _, first = np.unique(F[keep], axis=0, return_index=True)
        X, F = X[keep[np.sort(first)]], F[keep[np.sort(first)]]
        info = dict(free.info)
    else:
        result = algorithm.run(problem, seed=0)
        F = np.asarray(result.F, dtype=np.float64).reshape(-1, 2)
        X = np.asarray(result.X, dtype=np.float64).reshape(F.shape[0], problem.n_var)
        info = dict(result.info or {})
    elapsed = time.perf_counter() - started
    order = np.lexsort((F[:, 1], F[:, 0]))
    return {
        "provider": provider["algorithm"],
        "params": provider["params"],
        "info": {k: v for k, v in info.items() if isinstance(v, (bool, int, float, str))},
        "seconds": round(elapsed, 2),
        "versions": versions(),
        "F": F[order].tolist(),
        "X": X[order].tolist(),
    }


def write_v1(folder: Path | None = None, *, only=None, log=print) -> Path:
    """Generate pathbench-v1 into ``folder`` (instances, fronts, suite.toml); its path.

    Run once when the suite was made; a released suite is not regenerated in
    place (see the module docstring).
    """
    folder = Path(folder) if folder is not None else SUITES_DIR / "pathbench-v1"
    (folder / "instances").mkdir(parents=True, exist_ok=True)
    (folder / "fronts").mkdir(parents=True, exist_ok=True)
    entries = []
    kept = {}
    if only is not None and (folder / "suite.toml").is_file():
        old = tomllib.loads((folder / "suite.toml").read_text(encoding="utf-8"))
        kept = {e["name"]: e for e in old["instances"]}
    for cls, note, data in generate_v1():
        name = data["name"]
        if only is not None and name not in only and name in kept:
            entries.append(kept[name])
            continue
        path = folder / "instances" / f"{name}.toml"
        path.write_text(
            scenario_toml(data, f"pathbench-v1/{name} ({cls}): {note}"), encoding="utf-8"
        )
        start, target = data["start"], data["target"]
        straight = math.dist(start, target)
        fronts: dict[str, dict[str, Any]] = {}
        shortest: list[float] = []
        for encoding in ENCODINGS:
            k = MAP_WAYPOINTS if cls == "maps" else WAYPOINTS
            overrides = (
                {"encoding": "waypoints", "waypoints": k}
                if encoding == "waypoints"
                else {"encoding": "lines"}
            )
            try:
                problem = read_problem_file(path, **overrides)
            except ValidationError as exc:
                if encoding != "lines":
                    raise
                fronts[encoding] = {"F": [], "invalid": exc.reasons[0].split(": ", 1)[-1]}
                log(f"{name} {encoding}: not a valid lines problem: {exc.reasons[0]}")
                continue
            front = compute_front(problem, encoding)
            fronts[encoding] = front
            if front["F"]:
                shortest.append(min(f[0] for f in front["F"]))
            log(f"{name} {encoding}: {len(front['F'])} points in {front['seconds']} s")
        hv_ref = hv_reference(straight, min(shortest) if shortest else None)
        entry = {
            "name": name,
            "class": cls,
            "note": note,
            "scenario": f"instances/{name}.toml",
            "straight": round(straight, 6),
            "waypoint_count": MAP_WAYPOINTS if cls == "maps" else WAYPOINTS,
            "hv_ref": [round(hv_ref[0], 6), hv_ref[1]],
        }
        for encoding, front in fronts.items():
            if "invalid" in front:
                entry[encoding] = {
                    "excluded": "not a problem of the lines encoding: " + front["invalid"]
                }
                continue
            if not front["F"]:
                complete = front["info"].get("complete")
                entry[encoding] = {
                    "excluded": (
                        "no feasible path: the complete lattice (an ordinate in every grid row) "
                        "has an empty front"
                        if encoding == "lines" and complete
                        else f"the reference provider {front['provider']} found no feasible path"
                    )
                }
                continue
            front["hv_ref"] = entry["hv_ref"]
            front["hv"] = float(hypervolume(np.asarray(front["F"]), entry["hv_ref"]))
            file = f"fronts/{name}.{encoding}.json"
            (folder / file).write_text(json.dumps(front, indent=None) + "\n", encoding="utf-8")
            entry[encoding] = {
                "front": file,
                "points": len(front["F"]),
                "hv": round(front["hv"], 6),
                "shortest": round(front["F"][0][0], 6),
            }
        entries.append(entry)
    _write_manifest(folder, entries)
    return folder


def _write_manifest(folder: Path, entries: list[dict]) -> None:
    lines = [
        "# pathbench-v1: a frozen suite of path-planning instances. Never edited in place:",
        "# a change of instance, model or reference solver makes pathbench-v2.",
        'name = "pathbench-v1"',
        f'description = "{len(entries)} path-planning instances in six classes, each with its '
        'reference front"',
        "",
        "[rules]",
        'lines = "reference front: lattice, levels = 201, rows = true (complete for feasibility)"',
        'waypoints = "reference front: danger-sweep, levels = 64, sides = 64; K = 8 waypoints, '
        '16 on maps"',
        'hv_ref = "(max(2 L, 2 l - L), 2): L the straight S-T distance, l the shortest length on '
        "the instance's reference fronts (both encodings)\"",
        f'map_danger = "{MAP_SOURCES} sources per map instance, d_min = {MAP_D_MIN:g}, d_max = '
        f"{MAP_D_MAX:g}: free cells more than d_max from S and T, drawn uniformly without "
        'replacement by numpy.random.default_rng(3000 + i) for maps-i"',
    ]
    for entry in entries:
        lines += ["", "[[instances]]"]
        for key in ("name", "class", "note", "scenario", "straight", "waypoint_count", "hv_ref"):
            lines.append(f"{key} = {_toml_value(entry[key])}")
        for encoding in ENCODINGS:
            table = entry[encoding]
            lines.append(
                f"{encoding} = {{ "
                + ", ".join(f"{k} = {_toml_value(v)}" for k, v in table.items())
                + " }"
            )
    (folder / "suite.toml").write_text("\n".join(lines) + "\n", encoding="utf-8")


def build(only: list[str] | None = None, folder: Path | None = None) -> Path:
    """The recipe's build: the instances ``only`` (all when None) and the manifest."""
    return write_v1(folder, only=only)
