"""Versioned, frozen suites of path-planning instances (``pathbench-v1``).

A suite is a folder ``suites/<name>/`` of data files:

* ``suite.toml``: the suite's name, its rules, and one ``[[instances]]``
  table per instance (``id``, ``class``, ``note``, ``scenario``, the
  hypervolume reference point ``hv_ref`` and, per encoding, the stored
  reference front or the statement that the encoding has no feasible path);
* ``instances/<id>.toml``: each instance as a scenario file (maps referenced
  by ``map =``, relative to the file);
* ``fronts/<id>.<encoding>.json``: each reference front, with the provider,
  its parameters, the versions it was computed with, the reference point,
  its hypervolume, ``F`` and ``X``.

A released suite never changes: the data files are what a study measures
against, and ``tests/test_suite.py`` recomputes fronts and checks them. A
better solver, a fixed model or new instances make a new version
(``pathbench-v2``) beside it.

The reference front of an instance is that of the ``lattice`` algorithm
(``levels = 201``, ``rows = true``: an ordinate in every grid row, so an
empty front proves the encoding infeasible) in the paper's ``lines``
encoding, and that of ``danger-sweep`` (``levels = 64``, ``sides = 64``) in
the ``waypoints`` encoding. The hypervolume reference point follows one
rule (:func:`hv_reference`).

This module also holds the generator of ``pathbench-v1`` (:func:`generate_v1`
writes the instance files; :func:`compute_front` the fronts), run once when
the suite was made; regenerate and compare with
``PATHBENCH_SUITE_ALL=1 python -m pytest tests/test_suite.py``.
"""

from __future__ import annotations

import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pathbench.errors import UnknownNameError, ValidationError

from .random_scenario import random_scenario_data

__all__ = [
    "SUITES_DIR",
    "ENCODINGS",
    "CLASSES",
    "Instance",
    "Suite",
    "available_suites",
    "load_suite",
    "hv_reference",
    "generate_v1",
    "compute_front",
    "REFERENCE_PROVIDERS",
]

SUITES_DIR = Path(__file__).resolve().parent / "suites"
ENCODINGS = ("lines", "waypoints")
CLASSES = ("paper", "scattered", "traps", "passages", "danger", "maps")
#: The provider of each encoding's reference front, with its parameters.
REFERENCE_PROVIDERS: dict[str, dict[str, Any]] = {
    "lines": {"algorithm": "lattice", "params": {"levels": 201, "rows": True}},
    "waypoints": {"algorithm": "danger-sweep", "params": {"levels": 64, "sides": 64}},
}
#: Waypoints K of the waypoint encoding: 8 (the encoding's default), 16 on maps, whose
#: shortest paths turn more than 8 times.
WAYPOINTS = 8
MAP_WAYPOINTS = 16


def hv_reference(straight: float, shortest: float | None) -> tuple[float, float]:
    """The hypervolume reference point of an instance: ``(max(2L, 2l - L), 2)``.

    ``L`` is the straight start-target distance and ``l`` the shortest length
    on the instance's reference fronts (both encodings together; ``None``
    when both are empty, then ``l = L``). Up to ``l = 1.5 L`` the point is
    ``(2L, 2)``, the paper's (200, 2) for its S-T distance of 100; beyond, it
    is the shortest path plus its detour once more (``l + (l - L)``), so that
    on maps where the shortest path is several times ``L`` a path up to about
    twice the shortest still counts. The danger degree lies in [0, 1], so 2
    bounds it with the same margin on every instance.
    """
    low = float(straight) if shortest is None else float(shortest)
    return (max(2.0 * straight, 2.0 * low - straight), 2.0)


@dataclass(frozen=True)
class Instance:
    """One instance of a suite: its id, class, note, scenario file and references."""

    suite: str
    name: str
    cls: str
    note: str
    scenario: Path
    hv_ref: tuple[float, float]
    #: encoding -> front file (Path), or None when the encoding has no feasible path.
    fronts: dict[str, Path | None] = field(default_factory=dict)
    #: encoding -> a sentence on why the encoding is left out (e.g. proved infeasible).
    excluded: dict[str, str] = field(default_factory=dict)
    straight: float = 0.0
    waypoints: int = WAYPOINTS

    @property
    def id(self) -> str:
        return f"{self.suite}/{self.name}"

    @property
    def encodings(self) -> list[str]:
        return [e for e in ENCODINGS if self.fronts.get(e) is not None]

    def problem_overrides(self, encoding: str) -> dict[str, Any]:
        """Overrides that put the scenario file into ``encoding``."""
        if encoding == "waypoints":
            return {"encoding": "waypoints", "waypoints": self.waypoints}
        return {"encoding": "lines"}

    def load_problem(self, encoding: str):
        from .loading import read_problem_file

        return read_problem_file(self.scenario, **self.problem_overrides(encoding))

    def reference(self, encoding: str) -> dict[str, Any]:
        """The stored reference front of ``encoding``: the JSON data, ``F`` and ``X`` as arrays."""
        path = self.fronts.get(encoding)
        if path is None:
            raise ValidationError(
                f"{self.id}: no reference front for encoding {encoding!r}"
                + (f" ({self.excluded[encoding]})" if encoding in self.excluded else "")
            )
        data = json.loads(path.read_text(encoding="utf-8"))
        data["F"] = np.asarray(data["F"], dtype=np.float64).reshape(-1, 2)
        data["X"] = np.asarray(data["X"], dtype=np.float64).reshape(data["F"].shape[0], -1)
        return data


@dataclass(frozen=True)
class Suite:
    name: str
    description: str
    rules: dict[str, str]
    instances: tuple[Instance, ...]
    #: encoding -> the provider of its reference fronts (``algorithm``, ``params``).
    providers: dict[str, dict[str, Any]] = field(default_factory=lambda: dict(REFERENCE_PROVIDERS))

    def select(
        self, classes=None, encodings=None, *, where: str = ""
    ) -> list[tuple[Instance, str]]:
        """``(instance, encoding)`` pairs of the chosen classes and encodings, in suite order."""
        reasons = []
        prefix = f"{where}: " if where else ""
        for value, known, what in ((classes, CLASSES, "class"), (encodings, ENCODINGS, "encoding")):
            for item in value or ():
                if item not in known:
                    reasons.append(f"{prefix}{UnknownNameError(f'suite {what}', item, known)}")
        if reasons:
            raise ValidationError(reasons)
        out = []
        for instance in self.instances:
            if classes and instance.cls not in classes:
                continue
            for encoding in instance.encodings:
                if encodings and encoding not in encodings:
                    continue
                out.append((instance, encoding))
        return out

    def members(self, classes=None, encodings=None, *, where: str = "") -> list[dict[str, Any]]:
        """One problem per chosen (instance, encoding): what a study needs to run and judge it.

        ``label`` is ``<instance>.<encoding>`` (``traps-3.lines``); the
        reference is the stored front (``front``), never recomputed.
        """
        out = []
        for instance, encoding in self.select(classes, encodings, where=where):
            out.append(
                {
                    "label": f"{instance.name}.{encoding}",
                    "id": instance.id,
                    "class": instance.cls,
                    "note": instance.note,
                    "encoding": encoding,
                    "scenario": instance.scenario,
                    "overrides": instance.problem_overrides(encoding),
                    "hv_ref": list(instance.hv_ref),
                    "front": instance.fronts[encoding],
                    "provider": self.providers[encoding]["algorithm"],
                }
            )
        return out

    def excluded(self) -> list[str]:
        """One line per (instance, encoding) left out of the suite, with the reason."""
        return [
            f"{i.id} {encoding}: {reason}"
            for i in self.instances
            for encoding, reason in i.excluded.items()
        ]


def available_suites() -> list[str]:
    return sorted(p.name for p in SUITES_DIR.glob("*") if (p / "suite.toml").is_file())


def load_suite(name: str) -> Suite:
    """The suite called ``name`` (e.g. ``"pathbench-v1"``), read from its data files."""
    known = available_suites()
    if name not in known:
        raise UnknownNameError("suite", name, known)
    folder = SUITES_DIR / name
    data = tomllib.loads((folder / "suite.toml").read_text(encoding="utf-8"))
    instances = []
    for item in data["instances"]:
        fronts, excluded = {}, {}
        for encoding in ENCODINGS:
            table = item.get(encoding, {})
            if "front" in table:
                fronts[encoding] = folder / table["front"]
            else:
                fronts[encoding] = None
                excluded[encoding] = table.get("excluded", "not in the suite")
        instances.append(
            Instance(
                suite=name,
                name=item["name"],
                cls=item["class"],
                note=item["note"],
                scenario=folder / item["scenario"],
                hv_ref=tuple(item["hv_ref"]),
                fronts=fronts,
                excluded=excluded,
                straight=float(item["straight"]),
                waypoints=int(item["waypoint_count"]),
            )
        )
    providers = {
        **REFERENCE_PROVIDERS,
        **{
            encoding: {"algorithm": table["algorithm"], "params": dict(table.get("params", {}))}
            for encoding, table in data.get("providers", {}).items()
        },
    }
    return Suite(
        name, data.get("description", ""), dict(data.get("rules", {})), tuple(instances), providers
    )


# -- the generator of pathbench-v1 ------------------------------------------------------------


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
    import shapely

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
#: Among the first 30 pairs of each .scen file, the two of longest optimal length (the
#: file's last column), so that each path has to wind through the map.
MAP_PAIRS = (
    ("room-32-32-4", 5),
    ("room-32-32-4", 15),
    ("maze-32-32-4", 1),
    ("maze-32-32-4", 12),
    ("random-32-32-10", 7),
    ("random-32-32-10", 29),
)
#: Danger on maps: sources per map instance and their radii (cells of side 1).
MAP_SOURCES, MAP_D_MIN, MAP_D_MAX = 6, 1.0, 3.0
#: The largest side of a cell of the lines encoding's grid on a map, in map cells.
MAP_GRID_CELL = 0.3


def _map_instance(index: int, stem: str, pair: int, maps: Path) -> dict:
    """A .scen pair with ``MAP_SOURCES`` danger sources, by the rule of the suite.

    The rule: with ``numpy.random.default_rng(3000 + index)``, draw free cells
    uniformly among those whose centre is more than ``d_max`` from both S and
    T, without replacement; the sources sit at those cells' centres.
    """
    from .mapfiles import read_map, read_scen_pair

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
    from . import SCENARIO_DIR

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
    maps = Path(__file__).resolve().parent / "maps"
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
    import time

    from pathbench.dominance import non_dominated
    from pathbench.registry import get_registry
    from pathbench.study.jobs import versions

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


# -- writing the data files ---------------------------------------------------------------------


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(float(value)) if isinstance(value, float) else str(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} as TOML")


def scenario_toml(data: dict, comment: str) -> str:
    """A scenario's data (the TOML structure of scenario files) as TOML text."""
    lines = [f"# {comment}"]
    for key, value in data.items():
        if not isinstance(value, dict) and key != "obstacles":
            lines.append(f"{key} = {_toml_value(value)}")
    for key in ("grid", "danger"):
        table = data.get(key)
        if not table:
            continue
        lines += ["", f"[{key}]"]
        lines += [f"{k} = {_toml_value(v)}" for k, v in table.items() if k != "sources"]
        for source in table.get("sources", ()):
            lines += ["", f"[[{key}.sources]]"]
            lines += [f"{k} = {_toml_value(v)}" for k, v in source.items()]
    for obstacle in data.get("obstacles", ()):
        lines += ["", "[[obstacles]]", f"vertices = {_toml_value(obstacle['vertices'])}"]
    return "\n".join(lines) + "\n"


def write_v1(folder: Path | None = None, *, only=None, log=print) -> Path:
    """Generate pathbench-v1 into ``folder`` (instances, fronts, suite.toml); its path.

    Run once when the suite was made; a released suite is not regenerated in
    place (see the module docstring).
    """
    folder = Path(folder) if folder is not None else SUITES_DIR / "pathbench-v1"
    (folder / "instances").mkdir(parents=True, exist_ok=True)
    (folder / "fronts").mkdir(parents=True, exist_ok=True)
    from .loading import read_problem_file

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
        from pathbench.indicators import hypervolume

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


def draw_thumbnails(suite: Suite, out: Path, *, size: float = 2.6) -> list[Path]:
    """A PNG per instance in ``out``: its map (the problem's own drawing) with the shortest and
    the safest path of its reference front (waypoints encoding where it has one)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .drawing import draw_problem

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for instance in suite.instances:
        encoding = "waypoints" if "waypoints" in instance.encodings else instance.encodings[0]
        problem = instance.load_problem(encoding)
        X = instance.reference(encoding)["X"]
        X = X[[0, -1]] if len(X) > 1 else X
        fig, ax = plt.subplots(figsize=(size, size))
        draw_problem(problem, ax, X)
        ax.set_title(instance.name, fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
        legend = ax.get_legend()
        if legend is not None:
            legend.remove()
        path = out / f"{instance.name}.png"
        fig.savefig(path, dpi=80, bbox_inches="tight")
        plt.close(fig)
        written.append(path)
    return written


# -- pathbench-v2: best-known waypoints fronts -------------------------------------------------

#: The danger-sweep settings (levels, sides) whose fronts pathbench-v2's waypoints reference
#: unites: the v1 reference's (64, 64), finer caps with coarser discs, and the suite study's
#: own (8, 16).
V2_SWEEPS = ((64, 64), (64, 16), (32, 32), (16, 16), (8, 16))
#: OMPL planners added to the union at a large budget, each with a few seeds (if installed).
V2_PLANNERS = (("ompl-bitstar", {"caps": 16}), ("ompl-aorrtc", {"caps": 16}))
V2_PLANNER_SEEDS = (0, 1, 2)
V2_PLANNER_EVALUATIONS = 20_000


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
    from pathbench.algorithm import Budget
    from pathbench.registry import get_registry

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


class _Candidates:
    """Blocks of candidate decision vectors, each with its source, for a best-known front."""

    def __init__(self, problem):
        import time

        self.problem = problem
        self.started = time.perf_counter()
        self.sources: list[dict[str, Any]] = []
        self.Xs: list[np.ndarray] = []
        self.tags: list[np.ndarray] = []

    def add(self, source: dict[str, Any], X) -> None:
        X = np.asarray(X, dtype=np.float64).reshape(-1, self.problem.n_var)
        self.sources.append(source)
        self.Xs.append(X)
        self.tags.append(np.full(len(X), len(self.sources) - 1))

    def front(self, params: dict[str, Any]) -> dict[str, Any]:
        """The non-dominated union (:func:`union_front`) as a front file's data."""
        import time

        from pathbench.study.jobs import versions

        X, F, tag = union_front(self.problem, self.Xs, self.tags)
        return {
            "provider": "best-known",
            "params": params,
            "sources": self.sources,
            "source": [int(t) for t in tag],
            "seconds": round(time.perf_counter() - self.started, 2),
            "versions": versions(),
            "F": F.tolist(),
            "X": X.tolist(),
        }


def union_front(problem, Xs, tags):
    """``(X, F, tag)``: the non-dominated union of the candidate blocks ``Xs`` (``tags`` their
    source indices), each evaluated by ``problem`` and kept if feasible and exactly feasible;
    of a point found twice the first is kept; sorted by length, then danger."""
    from pathbench.dominance import non_dominated

    X = np.concatenate(Xs) if len(Xs) else np.empty((0, problem.n_var))
    tag = np.concatenate(tags) if len(tags) else np.empty(0, dtype=int)
    F = np.empty((0, 2))
    if len(X):
        ev = problem.evaluate(X)
        keep = ev.feasible & np.asarray(problem.exact_check(X), bool)
        X, F, tag = X[keep], ev.F[keep], tag[keep]
    if len(F):
        nd = np.flatnonzero(non_dominated(F))
        _, first = np.unique(F[nd], axis=0, return_index=True)
        nd = nd[np.sort(first)]
        nd = nd[np.lexsort((F[nd, 1], F[nd, 0]))]
        X, F, tag = X[nd], F[nd], tag[nd]
    return X, F, tag


V2 = "pathbench-v2"


def v1_known(instance) -> tuple[dict[str, Any], np.ndarray]:
    """pathbench-v1's waypoints front of ``instance`` as a known source of the v2 union."""
    return (
        {
            "algorithm": "pathbench-v1",
            "params": {"front": f"fronts/{instance.name}.waypoints.json"},
            "seed": 0,
            "fit": "v1-front",
        },
        instance.reference("waypoints")["X"],
    )


def write_v2_front(name: str, folder: Path | None = None, *, log=print, **options) -> Path:
    """Compute pathbench-v2's waypoints front of instance ``name`` (:func:`best_known_front`)
    into ``folder/fronts/<name>.waypoints.json``, with v1's reference point; its path.

    The reference point is v1's: the rule's shortest length comes from both encodings'
    fronts, and :func:`write_v2_manifest` checks that the new front leaves it unchanged.
    """
    instance = {i.name: i for i in load_suite("pathbench-v1").instances}[name]
    front = best_known_front(
        instance.load_problem("waypoints"), log=log, known=[v1_known(instance)], **options
    )
    return _write_front(front, instance, "waypoints", folder or SUITES_DIR / V2, log)


def _write_front(front: dict[str, Any], instance, encoding: str, folder, log) -> Path:
    """``front`` with ``instance``'s reference point and its hypervolume there, written to
    ``folder/fronts/<name>.<encoding>.json``; its path."""
    from pathbench.indicators import hypervolume

    folder = Path(folder)
    (folder / "fronts").mkdir(parents=True, exist_ok=True)
    front["hv_ref"] = list(instance.hv_ref)
    front["hv"] = float(hypervolume(np.asarray(front["F"]), instance.hv_ref)) if front["F"] else 0.0
    path = folder / "fronts" / f"{instance.name}.{encoding}.json"
    path.write_text(json.dumps(front, indent=None) + "\n", encoding="utf-8")
    log(
        f"{instance.name} {encoding}: {len(front['F'])} points, HV {front['hv']:.6f} "
        f"in {front['seconds']} s"
    )
    return path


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
    if reasons:
        raise ValidationError(reasons)
    (folder / "suite.toml").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return folder


def _take_new_front(entry: dict, encoding: str, folder: Path, version: str, reasons) -> bool:
    """Point ``entry``'s table of ``encoding`` at the new front in ``folder/fronts`` (when the
    encoding has one), after checking that it leaves the instance's reference point as the
    rule gives it with the other encoding's shortest length; False (and a reason) when the
    front file is missing."""
    if "front" not in entry[encoding]:
        return True
    name = entry["name"]
    file = folder / "fronts" / f"{name}.{encoding}.json"
    if not file.is_file():
        reasons.append(f"{file}: missing (write_{version}_front({name!r}))")
        return False
    front = json.loads(file.read_text(encoding="utf-8"))
    other = entry["lines" if encoding == "waypoints" else "waypoints"]
    shortest = [front["F"][0][0]] + ([other["shortest"]] if "shortest" in other else [])
    ref = hv_reference(entry["straight"], min(shortest))
    if abs(ref[0] - entry["hv_ref"][0]) > 1e-6 or front["hv_ref"] != entry["hv_ref"]:
        reasons.append(f"{name}: the {version} front moves the reference point to {ref}")
    entry[encoding] = {
        "front": f"fronts/{name}.{encoding}.json",
        "points": len(front["F"]),
        "hv": round(front["hv"], 6),
        "shortest": round(front["F"][0][0], 6),
    }
    return True


def _instance_toml(entry: dict) -> list[str]:
    """The ``[[instances]]`` table of a manifest entry, as TOML lines."""
    out = ["", "[[instances]]"]
    for key in ("name", "class", "note", "scenario", "straight", "waypoint_count", "hv_ref"):
        out.append(f"{key} = {_toml_value(entry[key])}")
    for encoding in ENCODINGS:
        out.append(
            f"{encoding} = {{ "
            + ", ".join(f"{k} = {_toml_value(v)}" for k, v in entry[encoding].items())
            + " }"
        )
    return out


# -- pathbench-v3: best-known lines fronts ----------------------------------------------------

V3 = "pathbench-v3"
#: The danger-sweep settings (levels, sides) whose lines fronts pathbench-v3's lines
#: reference unites with the lattice's: the sweep's default (32, 64), finer caps (64, 64)
#: and the suite study's own (8, 16).
V3_LINES_SWEEPS = ((32, 64), (64, 64), (8, 16))


def best_known_lines_front(
    problem, *, sweeps=V3_LINES_SWEEPS, known=(), registry=None, log=None
) -> dict[str, Any]:
    """pathbench-v3's reference front of a lines problem, with each point's provenance.

    The candidates: the front of danger-sweep's run at every setting of
    ``sweeps`` (``fit = "run"``: shortest free paths on the problem's grid
    model, put into the encoding and polished by SLSQP within the free rows,
    see ``algorithms/sweep/lines.py``), then the ``known`` ``(source, X)``
    pairs (pathbench-v3 passes v1's lattice front, exact on its lattice of
    ordinates). Every candidate is evaluated by the problem and kept only if
    feasible and exactly feasible; the front is their non-dominated union
    (:func:`union_front`), so it weakly dominates every known front.
    """
    from pathbench.registry import get_registry

    registry = registry or get_registry()
    candidates = _Candidates(problem)
    for levels, sides in sweeps:
        algorithm = registry.load_algorithm("danger-sweep", levels=levels, sides=sides)
        params = {"levels": levels, "sides": sides}
        X = algorithm.run(problem, seed=0).X
        candidates.add({"algorithm": "danger-sweep", "params": params, "seed": 0, "fit": "run"}, X)
        if log:
            log(f"  danger-sweep {params}: {len(X)} points")
    for source, X in known:
        candidates.add(dict(source), X)
    return candidates.front({})


def v1_lattice_known(instance) -> tuple[dict[str, Any], np.ndarray]:
    """pathbench-v1's lines front of ``instance`` (the lattice's) as a known source."""
    return (
        {
            "algorithm": "pathbench-v1",
            "params": {"front": f"fronts/{instance.name}.lines.json"},
            "seed": 0,
            "fit": "v1-front",
        },
        instance.reference("lines")["X"],
    )


def write_v3_front(name: str, folder: Path | None = None, *, log=print, **options) -> Path:
    """Compute pathbench-v3's lines front of instance ``name`` (:func:`best_known_lines_front`)
    into ``folder/fronts/<name>.lines.json``, with v1's reference point; its path."""
    instance = {i.name: i for i in load_suite("pathbench-v1").instances}[name]
    front = best_known_lines_front(
        instance.load_problem("lines"), log=log, known=[v1_lattice_known(instance)], **options
    )
    return _write_front(front, instance, "lines", folder or SUITES_DIR / V3, log)


def write_v3_manifest(folder: Path | None = None) -> Path:
    """pathbench-v3's ``suite.toml``: v2's instances and waypoints fronts (their files, by
    relative path), the lines fronts of ``folder/fronts``; refuses a front that moves a
    reference point by the suite's rule."""
    folder = Path(folder) if folder is not None else SUITES_DIR / V3
    v2 = tomllib.loads((SUITES_DIR / V2 / "suite.toml").read_text(encoding="utf-8"))
    up = Path("..") / V2
    reasons: list[str] = []
    lines = [
        f"# {V3}: a frozen suite of path-planning instances. Never edited in place:",
        "# a change of instance, model or reference solver makes the next version.",
        f'name = "{V3}"',
        f"description = \"pathbench-v1's {len(v2['instances'])} instances with best-known "
        'reference fronts in both encodings"',
        "",
        "[rules]",
        'instances = "pathbench-v1\'s scenario files, unchanged"',
        "lines = \"reference front: the non-dominated union of danger-sweep's lines front at "
        "(levels, sides) in " + ", ".join(f"({a}, {b})" for a, b in V3_LINES_SWEEPS) + " and "
        "pathbench-v1's lattice front (levels = 201, rows = true); every point feasible and "
        'exactly feasible"',
        "waypoints = \"pathbench-v2's, unchanged (" + v2["rules"]["waypoints"] + ')"',
        f'hv_ref = "{v2["rules"]["hv_ref"]}"',
        f'map_danger = "{v2["rules"]["map_danger"]}"',
        "",
        "[providers.lines]",
        'algorithm = "best-known"',
        "params = {}",
        "",
        "[providers.waypoints]",
        'algorithm = "best-known"',
        "params = { waypoints = 8, map_waypoints = 16 }",
    ]
    for entry in v2["instances"]:
        entry = dict(entry)
        # v2's scenario paths lead into pathbench-v1 from a sibling folder: the same from here.
        if "front" in entry["waypoints"]:
            front_file = (up / entry["waypoints"]["front"]).as_posix()
            entry["waypoints"] = {**entry["waypoints"], "front": front_file}
        if not _take_new_front(entry, "lines", folder, "v3", reasons):
            continue
        lines += _instance_toml(entry)
    if reasons:
        raise ValidationError(reasons)
    (folder / "suite.toml").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return folder


if __name__ == "__main__":
    import sys

    if sys.argv[1:2] == ["v2"]:
        for name in sys.argv[2:]:
            write_v2_front(name)
        write_v2_manifest()
    elif sys.argv[1:2] == ["v3"]:
        for name in sys.argv[2:]:
            write_v3_front(name)
        write_v3_manifest()
    else:
        write_v1(only=sys.argv[1:] or None)
