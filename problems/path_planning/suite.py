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
REFERENCE_PROVIDERS = {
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
            raise ValidationError(f"{self.id}: no reference front for encoding {encoding!r}"
                                  + (f" ({self.excluded[encoding]})" if encoding in
                                     self.excluded else ""))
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
            out.append({
                "label": f"{instance.name}.{encoding}",
                "id": instance.id,
                "class": instance.cls,
                "note": instance.note,
                "encoding": encoding,
                "scenario": instance.scenario,
                "overrides": instance.problem_overrides(encoding),
                "hv_ref": list(instance.hv_ref),
                "front": instance.fronts[encoding],
                "provider": REFERENCE_PROVIDERS[encoding]["algorithm"],
            })
        return out


    def excluded(self) -> list[str]:
        """One line per (instance, encoding) left out of the suite, with the reason."""
        return [f"{i.id} {encoding}: {reason}" for i in self.instances
                for encoding, reason in i.excluded.items()]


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
        instances.append(Instance(
            suite=name, name=item["name"], cls=item["class"], note=item["note"],
            scenario=folder / item["scenario"], hv_ref=tuple(item["hv_ref"]),
            fronts=fronts, excluded=excluded, straight=float(item["straight"]),
            waypoints=int(item["waypoint_count"]),
        ))
    return Suite(name, data.get("description", ""), dict(data.get("rules", {})),
                 tuple(instances))


# -- the generator of pathbench-v1 ------------------------------------------------------------


def _u_trap(rng, x_back: float, y_mid: float) -> list[list[float]]:
    """A U-shaped obstacle opening toward -x (toward S): back wall at ``x_back``."""
    depth = float(rng.uniform(10.0, 16.0))     # how far the arms reach toward S
    height = float(rng.uniform(16.0, 26.0))    # outer height
    wall = float(rng.uniform(2.0, 3.0))        # thickness of the back wall and the arms
    x0, x1 = x_back - depth, x_back
    y0, y1 = y_mid - height / 2, y_mid + height / 2
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y1 - wall], [x1 - wall, y1 - wall],
            [x1 - wall, y0 + wall], [x0, y0 + wall]]


def _sources(rng, n: int, obstacles, *, x=(15.0, 85.0), y=(-20.0, 20.0)) -> list[dict]:
    """``n`` sources (radii 5, 15) uniform over ``x`` by ``y``, each 1 unit clear of obstacles."""
    import shapely

    polygons = [shapely.Polygon(o) for o in obstacles]
    out = []
    while len(out) < n:
        at = [float(rng.uniform(*x)), float(rng.uniform(*y))]
        if not any(p.buffer(1.0).contains(shapely.Point(at)) for p in polygons):
            out.append({"at": [round(at[0], 3), round(at[1], 3)], "d_min": 5.0, "d_max": 15.0})
    return out


def _plain(name: str, description: str, obstacles, sources) -> dict:
    return {
        "name": name, "description": description,
        "start": [0.0, 0.0], "target": [100.0, 0.0],
        "grid": {"lines": 9, "rows": 100, "y_bounds": [-50.0, 50.0]},
        "danger": {"beta": 3.0, "sources": sources},
        "obstacles": [{"vertices": [[round(a, 3), round(b, 3)] for a, b in o]}
                      for o in obstacles],
    }


def _traps(index: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    count = 2 + index % 2
    backs = np.sort(rng.uniform(30.0, 85.0, count))
    obstacles = []
    for x_back in backs:
        obstacles.append(_u_trap(rng, float(x_back), float(rng.uniform(-8.0, 8.0))))
    return _plain(f"traps-{index}", f"{count} U-shaped traps opening toward S (seed {seed})",
                  obstacles, _sources(rng, 2, obstacles))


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
    return _plain(f"passages-{index}",
                  f"{count} walls across the band with narrow gaps (seed {seed})",
                  obstacles, _sources(rng, 2, obstacles))


def _random(name: str, *, obstacles: int, sources: int, size, seed: int, what: str,
            y=(-20.0, 20.0)) -> dict:
    """The random family's obstacles; its sources redrawn near the S-T line (:func:`_sources`,
    ``numpy.random.default_rng(seed + 10000)``), where they bear on the trade-off."""
    data = random_scenario_data(obstacles=obstacles, sources=0, size=size, seed=seed)
    rng = np.random.default_rng(seed + 10000)
    data["danger"]["sources"] = _sources(
        rng, sources, [o["vertices"] for o in data["obstacles"]], y=y)
    data["name"] = name
    data["description"] = f"{what}: " + data["description"]
    return data


#: The map instances: (map stem, .scen index) at fixed indices.
#: Among the first 30 pairs of each .scen file, the two of longest optimal length (the
#: file's last column), so that each path has to wind through the map.
MAP_PAIRS = (("room-32-32-4", 5), ("room-32-32-4", 15), ("maze-32-32-4", 1),
             ("maze-32-32-4", 12), ("random-32-32-10", 7), ("random-32-32-10", 29))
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
    grid = {"lines": math.ceil(straight / MAP_GRID_CELL) - 1,
            "rows": math.ceil(2 * half / MAP_GRID_CELL), "y_bounds": [-half, half]}
    return {
        "name": f"maps-{index}",
        "description": f"{stem}-random-1.scen pair {pair} with {MAP_SOURCES} danger sources",
        "map": f"../../../maps/{stem}.map",
        "start": list(chosen.start), "target": list(chosen.goal), "grid": grid,
        "danger": {"beta": 3.0, "sources": [
            {"at": [float(free[i][0]), float(free[i][1])], "d_min": MAP_D_MIN,
             "d_max": MAP_D_MAX} for i in sorted(picks)]},
    }


def generate_v1() -> list[tuple[str, str, dict]]:
    """``(class, note, scenario data)`` of every instance of pathbench-v1, in order."""
    from . import SCENARIO_DIR

    out = []
    for name, note in (("paper-exp1", "the paper's first scenario: six convex obstacles, two "
                        "sources beside the straight line"),
                       ("paper-exp2", "the paper's second: two U-shaped traps opening toward S")):
        data = tomllib.loads((SCENARIO_DIR / f"{name}.toml").read_text(encoding="utf-8"))
        out.append(("paper", note, data))
    for i, (n, seed) in enumerate(((10, 101), (25, 102), (45, 103)), start=1):
        out.append(("scattered", f"{n} random star-shaped obstacles (density {i} of 3): "
                    "many homotopy classes, short detours",
                    _random(f"scattered-{i}", obstacles=n, sources=3, size=(3.0, 9.0), seed=seed,
                            what="scattered")))
    for i in range(1, 5):
        out.append(("traps", "U-shaped traps opening toward S: the straight line leads into "
                    "a dead end", _traps(i, 200 + i)))
    for i in range(1, 5):
        out.append(("passages", "walls across the band: every path threads narrow gaps "
                    "(few feasible rows per wall)", _passages(i, 300 + i)))
    for i, (n, seed) in enumerate(((2, 401), (3, 402), (3, 403), (4, 404)), start=1):
        out.append(("danger", f"{10 + 2 * i} danger sources, {n} small obstacles: the trade-off "
                    "is the whole problem", _random(f"danger-{i}", obstacles=n,
                                                    sources=10 + 2 * i, size=(3.0, 7.0),
                                                    seed=seed, what="danger",
                                                    y=(-30.0, 30.0))))
    maps = Path(__file__).resolve().parent / "maps"
    for i, (stem, pair) in enumerate(MAP_PAIRS, start=1):
        out.append(("maps", f"{stem} map: walls force turning back; the paper's encoding "
                    "cannot express the path", _map_instance(i, stem, pair, maps)))
    return out


def compute_front(problem, encoding: str, registry=None) -> dict[str, Any]:
    """The reference front of ``problem`` in ``encoding`` by the suite's provider (seed 0)."""
    import time

    from pathbench.registry import get_registry
    from pathbench.study.jobs import versions

    registry = registry or get_registry()
    provider = REFERENCE_PROVIDERS[encoding]
    algorithm = registry.load_algorithm(provider["algorithm"], **provider["params"])
    started = time.perf_counter()
    result = algorithm.run(problem, seed=0)
    elapsed = time.perf_counter() - started
    F = np.asarray(result.F, dtype=np.float64).reshape(-1, 2)
    X = np.asarray(result.X, dtype=np.float64).reshape(F.shape[0], problem.n_var)
    order = np.lexsort((F[:, 1], F[:, 0]))
    return {"provider": provider["algorithm"], "params": provider["params"],
            "info": {k: v for k, v in (result.info or {}).items()
                     if isinstance(v, (bool, int, float, str))},
            "seconds": round(elapsed, 2), "versions": versions(),
            "F": F[order].tolist(), "X": X[order].tolist()}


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
        path.write_text(scenario_toml(data, f"pathbench-v1/{name} ({cls}): {note}"),
                        encoding="utf-8")
        start, target = data["start"], data["target"]
        straight = math.dist(start, target)
        fronts, shortest = {}, []
        for encoding in ENCODINGS:
            k = MAP_WAYPOINTS if cls == "maps" else WAYPOINTS
            overrides = ({"encoding": "waypoints", "waypoints": k}
                         if encoding == "waypoints" else {"encoding": "lines"})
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
        entry = {"name": name, "class": cls, "note": note,
                 "scenario": f"instances/{name}.toml", "straight": round(straight, 6),
                 "waypoint_count": MAP_WAYPOINTS if cls == "maps" else WAYPOINTS,
                 "hv_ref": [round(hv_ref[0], 6), hv_ref[1]]}
        from pathbench.indicators import hypervolume

        for encoding, front in fronts.items():
            if "invalid" in front:
                entry[encoding] = {"excluded": "not a problem of the lines encoding: "
                                   + front["invalid"]}
                continue
            if not front["F"]:
                complete = front["info"].get("complete")
                entry[encoding] = {"excluded": (
                    "no feasible path: the complete lattice (an ordinate in every grid row) "
                    "has an empty front" if encoding == "lines" and complete else
                    f"the reference provider {front['provider']} found no feasible path")}
                continue
            front["hv_ref"] = entry["hv_ref"]
            front["hv"] = float(hypervolume(np.asarray(front["F"]), entry["hv_ref"]))
            file = f"fronts/{name}.{encoding}.json"
            (folder / file).write_text(json.dumps(front, indent=None) + "\n", encoding="utf-8")
            entry[encoding] = {"front": file, "points": len(front["F"]),
                               "hv": round(front["hv"], 6), "shortest": round(front["F"][0][0], 6)}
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
        'the instance\'s reference fronts (both encodings)"',
        f'map_danger = "{MAP_SOURCES} sources per map instance, d_min = {MAP_D_MIN:g}, d_max = '
        f"{MAP_D_MAX:g}: free cells more than d_max from S and T, drawn uniformly without "
        'replacement by numpy.random.default_rng(3000 + i) for maps-i"',
    ]
    for entry in entries:
        lines += ["", "[[instances]]"]
        for key in ("name", "class", "note", "scenario", "straight", "waypoint_count",
                    "hv_ref"):
            lines.append(f"{key} = {_toml_value(entry[key])}")
        for encoding in ENCODINGS:
            table = entry[encoding]
            lines.append(f"{encoding} = {{ " + ", ".join(
                f"{k} = {_toml_value(v)}" for k, v in table.items()) + " }")
    (folder / "suite.toml").write_text("\n".join(lines) + "\n", encoding="utf-8")


if __name__ == "__main__":
    import sys

    write_v1(only=sys.argv[1:] or None)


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
        if ax.get_legend() is not None:
            ax.get_legend().remove()
        path = out / f"{instance.name}.png"
        fig.savefig(path, dpi=80, bbox_inches="tight")
        plt.close(fig)
        written.append(path)
    return written
