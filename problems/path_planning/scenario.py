"""Path-planning scenarios: the TOML format, its validation, and overrides.

A scenario file looks like::

    name = "paper-exp1"
    start = [0.0, 0.0]
    target = [100.0, 0.0]

    [grid]
    lines = 9                 # m, inner vertical lines
    rows = 100                # n + 1, rows between y_low and y_up
    y_bounds = [-50.0, 50.0]  # in the S-T frame

    [danger]
    beta = 3.0

    [[danger.sources]]
    at = [40.0, -9.6]
    d_min = 5.0
    d_max = 15.0

    [[obstacles]]
    vertices = [[20.0, 14.0], [20.2, -10.0], [29.9, -9.8]]

``start`` and ``target`` are required; the other values default to
:data:`DEFAULTS`. Keys beyond the paper's model:

* ``map = "house.yaml"`` (relative to the TOML file): a Moving AI ``.map`` or
  ROS map_server ``.yaml`` whose blocked cells are obstacles too, or a table
  ``map = { file = "house.yaml", unknown = "free" }`` (unknown cells of a ROS
  map are blocked by default);
* ``bounds = [xmin, ymin, xmax, ymax]``: the rectangle paths must stay in
  (default: the map's extent, else the rectangle around the grid's band);
* ``encoding = "lines"`` (the paper's) or ``"waypoints"``, and ``waypoints = 8``,
  the number K of free waypoints of that encoding; a scenario that names no
  encoding is in ``waypoints`` when it has a map, else in ``lines``;
* ``violation = "length"`` (default) or ``"detour"``, the waypoint
  encoding's constraint measure: the length inside obstacles, or that
  graded by how far each blocked segment is from a free way round (same
  feasible paths, see ``detour.py``).

Every reason a file is invalid is collected and raised at once as a
:class:`pathbench.ValidationError` whose lines name the file, the field and
the index (``paper.toml: obstacles[2].vertices: polygon self-intersects``).
"""

from __future__ import annotations

import math
import numbers
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from pathbench.errors import Reasons, ValidationError, did_you_mean
from pathbench.params import show_value

from .geometry import polygon_defects
from .mapfiles import read_map

__all__ = [
    "DEFAULTS",
    "OVERRIDES",
    "DangerSource",
    "Scenario",
    "read_toml",
    "is_scenario_data",
    "parse_scenario",
    "read_scenario",
]

# The values the paper leaves out (docs/model.md, "Assumed defaults"): all assumed.
DEFAULTS: dict[str, Any] = {
    "lines": 9,
    "rows": 100,
    "y_bounds": (-50.0, 50.0),
    "beta": 3.0,
    "d_min": 5.0,
    "d_max": 15.0,
}

# Sizes beyond any study we know of (the paper's grid is 9 lines and 100 rows),
# refused before the grid is allocated: a problem's memory grows with
# (lines + 1) * rows cells, about half a gigabyte at MAX_CELLS.
MAX_LINES = 1_000
MAX_ROWS = 100_000
MAX_CELLS = 1_000_000
# Obstacles too are bounded beyond any scenario we know of (the suites' largest has 45):
# building the world costs about 0.25 ms of CPU per obstacle, and reading a file of
# 100,000 of them took about a minute and 690 MB before it could be refused. The file
# size is checked before parsing, the counts before any polygon is built.
MAX_OBSTACLES = 10_000
MAX_VERTICES = 100_000
MAX_FILE_BYTES = 4 * 2**20

# Keyword overrides accepted by the factories, and the field each replaces.
OVERRIDES = {
    "lines": "grid.lines",
    "rows": "grid.rows",
    "y_bounds": "grid.y_bounds",
    "beta": "danger.beta",
    "d_min": "danger.sources[*].d_min",
    "d_max": "danger.sources[*].d_max",
    "start": "start",
    "target": "target",
    "encoding": "encoding",
    "waypoints": "waypoints",
    "violation": "violation",
    "bounds": "bounds",
    "unknown": "map.unknown",
}

TOP_KEYS = (
    "name",
    "description",
    "start",
    "target",
    "grid",
    "danger",
    "obstacles",
    "map",
    "bounds",
    "encoding",
    "waypoints",
    "violation",
)
MAP_KEYS = ("file", "unknown")
ENCODINGS = ("lines", "waypoints")
DEFAULT_WAYPOINTS = 8
#: The waypoint encoding's constraint measures: its own G, and the graded one of detour.py.
VIOLATIONS = ("length", "detour")
GRID_KEYS = ("lines", "rows", "y_bounds")
DANGER_KEYS = ("beta", "sources")
SOURCE_KEYS = ("at", "d_min", "d_max")
OBSTACLE_KEYS = ("vertices",)
# Top-level keys by which a TOML file is recognised as a path-planning scenario.
CHARACTERISTIC_KEYS = ("start", "target", "grid", "obstacles", "map")


@dataclass(frozen=True)
class DangerSource:
    """A point danger source in world coordinates with its two radii."""

    at: tuple[float, float]
    d_min: float
    d_max: float


@dataclass(frozen=True)
class Scenario:
    """A validated scenario, in world coordinates.

    ``origin`` names where it came from (a file name) and prefixes every
    error message about it. ``rows`` is n + 1 and ``lines`` is m.
    """

    name: str
    origin: str
    start: tuple[float, float]
    target: tuple[float, float]
    lines: int = DEFAULTS["lines"]
    rows: int = DEFAULTS["rows"]
    y_bounds: tuple[float, float] = DEFAULTS["y_bounds"]
    beta: float = DEFAULTS["beta"]
    sources: tuple[DangerSource, ...] = ()
    obstacles: tuple[tuple[tuple[float, float], ...], ...] = ()
    description: str = ""
    overridden: tuple[str, ...] = field(default=())
    bounds: tuple[float, float, float, float] | None = None
    map: str | None = None
    raster: Any = field(default=None, compare=False, repr=False)
    encoding: str = "lines"
    waypoints: int = DEFAULT_WAYPOINTS
    violation: str = "length"
    extra: dict = field(default_factory=dict, compare=False)

    def field_label(self, name: str) -> str:
        """How a field is named in messages, marking values that came from an override."""
        return f"{name} (override)" if name in self.overridden else name

    def as_parameters(self) -> dict[str, Any]:
        """The scenario as plain, JSON-ready values."""
        return {
            "name": self.name,
            "origin": self.origin,
            "start": list(self.start),
            "target": list(self.target),
            "lines": self.lines,
            "rows": self.rows,
            "y_bounds": list(self.y_bounds),
            "beta": self.beta,
            "sources": [
                {"at": list(s.at), "d_min": s.d_min, "d_max": s.d_max} for s in self.sources
            ],
            "obstacles": [[list(v) for v in poly] for poly in self.obstacles],
            **({"bounds": list(self.bounds)} if self.bounds is not None else {}),
            **({"map": self.map} if self.map is not None else {}),
            **(
                {"encoding": self.encoding, "waypoints": self.waypoints}
                if self.encoding != "lines"
                else {}
            ),
            **({"violation": self.violation} if self.violation != "length" else {}),
            **self.extra,
        }


def _number(value, where: str, reasons: Reasons) -> float | None:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        reasons.add(where, f"must be a number, got {show_value(value)}")
        return None
    value = float(value)
    if not math.isfinite(value):
        reasons.add(where, f"must be finite, got {value}")
        return None
    return value


def _integer(value, where: str, reasons: Reasons, minimum: int, meaning: str) -> int | None:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        reasons.add(where, f"must be an integer, got {show_value(value)}")
        return None
    if value < minimum:
        reasons.add(where, f"must be at least {minimum} ({meaning}), got {value}")
        return None
    return int(value)


def _pair(value, where: str, reasons: Reasons, expected: str) -> tuple[float, float] | None:
    """Two finite numbers given as a list, tuple or array; ``expected`` names the form."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, list | tuple) or len(value) != 2:
        reasons.add(where, f"must be {expected}, got {show_value(value)}")
        return None
    first = _number(value[0], f"{where}[0]", reasons)
    second = _number(value[1], f"{where}[1]", reasons)
    return None if first is None or second is None else (first, second)


def _point(value, where: str, reasons: Reasons) -> tuple[float, float] | None:
    return _pair(value, where, reasons, "a point [x, y]")


def _table(value, where: str, reasons: Reasons) -> dict | None:
    if not isinstance(value, dict):
        reasons.add(where, f"must be a table, got {show_value(value)}")
        return None
    return value


def _tables(value, where: str, reasons: Reasons) -> list[dict]:
    if not isinstance(value, list):
        reasons.add(where, f"must be an array of tables, got {show_value(value)}")
        return []
    out = []
    for i, item in enumerate(value):
        table = _table(item, f"{where}[{i}]", reasons)
        out.append(table if table is not None else {})
    return out


def _vertices(value, where: str, reasons: Reasons):
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, list | tuple):
        reasons.add(where, f"must be a list of [x, y] points, got {show_value(value)}")
        return None
    before = len(reasons)
    points = [_point(v, f"{where}[{i}]", reasons) for i, v in enumerate(value)]
    if len(reasons) > before:
        return None
    for defect in polygon_defects(np.asarray(points, dtype=float).reshape(-1, 2)):
        reasons.add(where, defect)
    return tuple(points) if len(reasons) == before else None


def _check_bounds(bounds, where: str, reasons: Reasons):
    pair = _pair(bounds, where, reasons, "[y_low, y_up]")
    if pair is None:
        return None
    low, up = pair
    if not low < 0.0 < up:
        reasons.add(where, f"must contain 0 strictly (y_low < 0 < y_up), got [{low}, {up}]")
        return None
    return (low, up)


def _check_size(lines, rows, lines_at: str, rows_at: str, reasons: Reasons) -> None:
    """Reasons for a grid beyond :data:`MAX_LINES`, :data:`MAX_ROWS` or :data:`MAX_CELLS`."""
    if lines is not None and lines > MAX_LINES:
        reasons.add(lines_at, f"must be at most {MAX_LINES:,} (pathbench's limit), got {lines:,}")
    elif rows is not None and rows > MAX_ROWS:
        reasons.add(rows_at, f"must be at most {MAX_ROWS:,} (pathbench's limit), got {rows:,}")
    elif lines is not None and rows is not None and (lines + 1) * rows > MAX_CELLS:
        reasons.add(
            rows_at,
            f"(lines + 1) x rows = {(lines + 1) * rows:,} grid cells, beyond pathbench's limit "
            f"of {MAX_CELLS:,}",
        )


def _check_overflow(start, target, y_bounds, lines, sources, obstacles, bounds_at, reasons):
    """Reasons when the model's arithmetic on these numbers overflows double precision.

    Done with that arithmetic: the band's span ``y_up - y_low``, the squared
    extent of everything the model measures (S, T, the band's corners, the
    danger sources, the obstacles), a path's length bound (``lines + 1``
    segments across that extent) and each ``d_max`` squared.
    """
    with np.errstate(all="ignore"):
        low, up = np.float64(y_bounds[0]), np.float64(y_bounds[1])
        span = up - low
        if not np.isfinite(span):
            reasons.add(bounds_at, f"y_up - y_low overflows double precision ({low} to {up})")
            return
        S, T = np.asarray(start, dtype=float), np.asarray(target, dtype=float)
        points = [S, T, *(np.asarray(s.at, dtype=float) for s in sources)]
        points += [np.asarray(v, dtype=float) for poly in obstacles for v in poly]
        d = T - S
        length = np.hypot(d[0], d[1])
        if np.isfinite(length) and length > 0:
            normal = np.array([-d[1], d[0]]) / length
            points += [S + low * normal, S + up * normal, T + low * normal, T + up * normal]
        P = np.vstack(points)
        extent = P.max(axis=0) - P.min(axis=0)
        squared = float(extent @ extent)
        path = np.sqrt(squared) * (lines + 1)
        if not (np.isfinite(length * length) and np.isfinite(squared) and np.isfinite(path)):
            reasons.add(
                "(coordinates)",
                f"start, target, grid.y_bounds, danger sources and obstacles span "
                f"{extent.tolist()}, whose squared distances overflow double precision; "
                "use coordinates of a smaller magnitude (a unit change)",
            )
            return
        for j, source in enumerate(sources):
            if not np.isfinite(np.float64(source.d_max) ** 2):
                reasons.add(f"danger.sources[{j}].d_max", "squared overflows double precision")


def read_toml(path: Path) -> dict:
    """The parsed TOML of ``path``; a syntax error becomes a ValidationError naming the file."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ValidationError(
                f"{path.name}: {size:,} bytes, beyond pathbench's limit of {MAX_FILE_BYTES:,} "
                "bytes for a scenario file"
            )
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ValidationError(f"{path.name}: TOML syntax error: {exc}") from None
    except UnicodeDecodeError as exc:
        raise ValidationError(
            f"{path.name}: not a text file in UTF-8 (byte {exc.start} cannot be decoded); "
            "a scenario is TOML text"
        ) from None
    except RecursionError:
        raise ValidationError(f"{path.name}: arrays are nested too deeply to read") from None
    except OSError as exc:
        raise ValidationError(f"{path}: cannot be read: {exc.strerror or exc}") from None


def is_scenario_data(data: dict) -> bool:
    """Whether parsed TOML looks like a path-planning scenario (has a characteristic key)."""
    return isinstance(data, dict) and any(key in data for key in CHARACTERISTIC_KEYS)


def parse_scenario(
    data: dict,
    *,
    origin: str,
    default_name: str = "",
    overrides: dict[str, Any] | None = None,
    base_dir: Path | None = None,
    raster=None,
    extra: dict | None = None,
) -> Scenario:
    """Validate parsed scenario data (and keyword overrides) into a :class:`Scenario`.

    Every reason found is collected and raised together. Geometric relations
    that need the grid (S or T in an occupied cell) are checked when the
    problem is built.
    """
    overrides = {k: v for k, v in (overrides or {}).items() if v is not None}
    reasons = Reasons(origin)
    reasons.unknown_keys(overrides, OVERRIDES, what="override")
    if not isinstance(data, dict):
        reasons.add("(top level)", "must be a table")
        reasons.raise_if_any()
    reasons.unknown_keys(data, TOP_KEYS, what="key")
    fields = _Fields(overrides, reasons)
    name, description = _read_names(data, default_name, fields)
    start, target = _read_endpoints(data, fields)
    lines, rows, y_bounds = _read_grid(data, fields)
    beta, sources = _read_danger(data, fields)
    obstacles = _read_obstacles(data, start, target, fields)
    map_name, raster = _parse_map(data, overrides, base_dir, raster, reasons)
    bounds = None
    if "bounds" in data or "bounds" in overrides:
        bounds = _rectangle(
            fields.pick(data, "bounds", "bounds", None), fields.label("bounds", "bounds"), reasons
        )
    on_map = "map" in data or raster is not None
    encoding, waypoints, violation = _read_encoding(data, fields, on_map)
    label = fields.label

    if not reasons:
        _check_overflow(
            start,
            target,
            y_bounds,
            lines,
            sources,
            obstacles,
            label("grid.y_bounds", "y_bounds"),
            reasons,
        )
    reasons.raise_if_any()
    # Each check above that gives None also adds a reason, so none is None here.
    assert start is not None and target is not None
    assert lines is not None and rows is not None and beta is not None
    assert waypoints is not None
    return Scenario(
        name=name,
        origin=origin,
        start=start,
        target=target,
        lines=lines,
        rows=rows,
        y_bounds=y_bounds,
        beta=beta,
        sources=tuple(sources),
        obstacles=tuple(obstacles),
        description=description,
        overridden=tuple(sorted(OVERRIDES[k] for k in overrides if k in OVERRIDES)),
        bounds=bounds,
        map=map_name,
        raster=raster,
        encoding=encoding,
        waypoints=waypoints,
        violation=violation,
        extra=dict(extra or {}),
    )


class _Fields:
    """A scenario's overrides and reasons, shared by the readers of its sections."""

    def __init__(self, overrides: dict[str, Any], reasons: Reasons):
        self.overrides = overrides
        self.reasons = reasons

    def label(self, name: str, override: str | None = None) -> str:
        """The field ``name``, and the override that gave its value, if one did."""
        if override in self.overrides:
            return f"{name} (override {override}={show_value(self.overrides[override])})"
        return name

    def pick(self, table: dict, key: str, override: str | None, default):
        """The override's value if given, else ``table[key]``, else ``default``."""
        if override is not None and override in self.overrides:
            return self.overrides[override]
        return table.get(key, default)


def _read_names(data: dict, default_name: str, fields: _Fields) -> tuple[str, str]:
    """``name`` (the file's stem by default) and ``description``."""
    reasons = fields.reasons
    name = data.get("name", default_name)
    if not isinstance(name, str) or not name:
        reasons.add("name", f"must be a non-empty string, got {show_value(name)}")
        name = default_name
    description = data.get("description", "")
    if not isinstance(description, str):
        reasons.add("description", f"must be a string, got {show_value(description)}")
        description = ""
    return name, description


def _read_endpoints(data: dict, fields: _Fields):
    """``start`` and ``target`` (each None after a reason); they must differ."""
    points: dict[str, tuple[float, float] | None] = {}
    for key in ("start", "target"):
        if key not in data and key not in fields.overrides:
            fields.reasons.add(key, "is required")
            points[key] = None
        else:
            value = fields.pick(data, key, key, None)
            points[key] = _point(value, fields.label(key, key), fields.reasons)
    start, target = points["start"], points["target"]
    if start is not None and target is not None and start == target:
        fields.reasons.add(
            fields.label("target", "target"), f"equals start {list(start)}; S and T must differ"
        )
    return start, target


def _read_grid(data: dict, fields: _Fields):
    """``[grid]``: ``lines`` m, ``rows`` n + 1 and ``y_bounds`` (each None after a reason)."""
    reasons, label, pick = fields.reasons, fields.label, fields.pick
    grid = _table(data.get("grid", {}), "grid", reasons) or {}
    reasons.unknown_keys(grid, GRID_KEYS, what="key", where="grid")
    lines = _integer(
        pick(grid, "lines", "lines", DEFAULTS["lines"]),
        label("grid.lines", "lines"),
        reasons,
        1,
        "m >= 1 inner lines",
    )
    rows = _integer(
        pick(grid, "rows", "rows", DEFAULTS["rows"]),
        label("grid.rows", "rows"),
        reasons,
        1,
        "rows = n + 1 with n >= 0",
    )
    y_bounds = _check_bounds(
        pick(grid, "y_bounds", "y_bounds", DEFAULTS["y_bounds"]),
        label("grid.y_bounds", "y_bounds"),
        reasons,
    )
    _check_size(lines, rows, label("grid.lines", "lines"), label("grid.rows", "rows"), reasons)
    return lines, rows, y_bounds


def _read_danger(data: dict, fields: _Fields):
    """``[danger]``: ``beta`` (None after a reason) and the valid ``sources``."""
    reasons, label, pick = fields.reasons, fields.label, fields.pick
    danger = _table(data.get("danger", {}), "danger", reasons) or {}
    reasons.unknown_keys(danger, DANGER_KEYS, what="key", where="danger")
    beta = _number(
        pick(danger, "beta", "beta", DEFAULTS["beta"]), label("danger.beta", "beta"), reasons
    )
    if beta is not None and not beta > 0.0:
        reasons.add(label("danger.beta", "beta"), f"must be > 0, got {beta}")
    sources = []
    for j, table in enumerate(_tables(danger.get("sources", []), "danger.sources", reasons)):
        where = f"danger.sources[{j}]"
        reasons.unknown_keys(table, SOURCE_KEYS, what="key", where=where)
        if "at" not in table:
            reasons.add(f"{where}.at", "is required")
            at = None
        else:
            at = _point(table["at"], f"{where}.at", reasons)
        d_min, d_max = (
            _number(pick(table, key, key, DEFAULTS[key]), label(f"{where}.{key}", key), reasons)
            for key in ("d_min", "d_max")
        )
        if d_min is not None and d_min < 0.0:
            reasons.add(label(f"{where}.d_min", "d_min"), f"must be >= 0 (a distance), got {d_min}")
        if d_min is not None and d_max is not None and not d_min < d_max:
            reasons.add(
                label(f"{where}.d_max", "d_max")
                if "d_max" in fields.overrides
                else label(f"{where}.d_min", "d_min"),
                f"d_min must be < d_max, got d_min={d_min} and d_max={d_max}",
            )
        if at is not None and d_min is not None and d_max is not None:
            sources.append(DangerSource(at, d_min, d_max))
    return beta, sources


def _read_obstacles(data: dict, start, target, fields: _Fields) -> list:
    """``[[obstacles]]``: the valid polygons' vertices; S and T must lie outside each."""
    reasons = fields.reasons
    obstacles: list = []
    tables = _tables(data.get("obstacles", []), "obstacles", reasons)
    vertices_given = sum(
        len(t["vertices"]) for t in tables if isinstance(t.get("vertices"), (list, tuple))
    )
    if len(tables) > MAX_OBSTACLES or vertices_given > MAX_VERTICES:
        reasons.add(
            "obstacles",
            f"{len(tables):,} obstacles with {vertices_given:,} vertices in all, beyond "
            f"pathbench's limits of {MAX_OBSTACLES:,} obstacles and {MAX_VERTICES:,} vertices",
        )
        return obstacles
    for k, table in enumerate(tables):
        where = f"obstacles[{k}]"
        reasons.unknown_keys(table, OBSTACLE_KEYS, what="key", where=where)
        if "vertices" not in table:
            reasons.add(f"{where}.vertices", "is required")
            continue
        vertices = _vertices(table["vertices"], f"{where}.vertices", reasons)
        if vertices is None:
            continue
        obstacles.append(vertices)
        polygon = shapely.Polygon(vertices)
        for key, point in (("start", start), ("target", target)):
            if point is not None and polygon.contains(shapely.Point(point)):
                reasons.add(fields.label(key, key), f"lies inside {where}")
    return obstacles


def default_encoding(on_map: bool) -> str:
    """The encoding of a scenario that names none: ``waypoints`` on a map, else the paper's
    ``lines`` (docs/model.md, "Encodings")."""
    return "waypoints" if on_map else "lines"


def _read_encoding(data: dict, fields: _Fields, on_map: bool):
    """``encoding`` (by default :func:`default_encoding`), ``waypoints`` K (None after a
    reason) and ``violation``."""
    reasons, label, pick = fields.reasons, fields.label, fields.pick
    encoding = _choice(
        pick(data, "encoding", "encoding", default_encoding(on_map)),
        ENCODINGS,
        label("encoding", "encoding"),
        reasons,
    )
    waypoints = _integer(
        pick(data, "waypoints", "waypoints", DEFAULT_WAYPOINTS),
        label("waypoints", "waypoints"),
        reasons,
        1,
        "K >= 1 waypoints",
    )
    violation = _choice(
        pick(data, "violation", "violation", "length"),
        VIOLATIONS,
        label("violation", "violation"),
        reasons,
    )
    if violation != "length" and encoding != "waypoints":
        reasons.add(
            label("violation", "violation"),
            f"{violation!r} applies to the waypoints encoding only (this scenario's is "
            f"{encoding!r}; the lines encoding's constraint is the paper's grid count)",
        )
    return encoding, waypoints, violation


def _choice(value, choices: tuple[str, ...], where: str, reasons: Reasons) -> str:
    """``value`` if it is one of ``choices``; else a reason naming the closest, and the first
    choice (the default) in its place."""
    if value in choices:
        return value
    hint = did_you_mean(str(value), choices, " (did you mean {!r}?)")
    reasons.add(where, f"must be one of {', '.join(choices)}, got {show_value(value)}" + hint)
    return choices[0]


def _rectangle(value, where: str, reasons: Reasons):
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, list | tuple) or len(value) != 4:
        reasons.add(where, f"must be [xmin, ymin, xmax, ymax], got {show_value(value)}")
        return None
    before = len(reasons)
    numbers = [_number(v, f"{where}[{i}]", reasons) for i, v in enumerate(value)]
    if len(reasons) > before:
        return None
    # _number adds a reason for each None, so all four are numbers here.
    xmin, ymin, xmax, ymax = (n for n in numbers if n is not None)
    if not (xmin < xmax and ymin < ymax):
        reasons.add(where, f"must have xmin < xmax and ymin < ymax, got {numbers}")
        return None
    return (xmin, ymin, xmax, ymax)


def _parse_map(data: dict, overrides: dict, base_dir: Path | None, raster, reasons: Reasons):
    """The ``map`` key: (the file name as given, its Raster), or (None, ``raster``)."""
    value = data.get("map")
    unknown = overrides.get("unknown")
    if value is None:
        if unknown is not None and raster is None:
            reasons.add("unknown (override)", "applies to a map, and this scenario has none")
        return None, raster
    if isinstance(value, dict):
        reasons.unknown_keys(value, MAP_KEYS, what="key", where="map")
        file = value.get("file")
        unknown = unknown if unknown is not None else value.get("unknown", "blocked")
        where = "map.file"
    else:
        file = value
        unknown = unknown if unknown is not None else "blocked"
        where = "map"
    if not isinstance(file, str) or not file:
        reasons.add(where, f"must be a map file name, got {show_value(file)}")
        return None, None
    path = (base_dir or Path(".")) / file
    if not path.is_file():
        reasons.add(where, f"{file!r} not found (looked for {path})")
        return file, None
    try:
        return file, read_map(path, unknown=unknown)
    except ValidationError as exc:
        for reason in exc.reasons:
            reasons.add(where, reason)
        return file, None


def read_scenario(path, **overrides) -> Scenario:
    """The validated scenario of a TOML file, with keyword overrides applied."""
    path = Path(path)
    data = read_toml(path)
    return parse_scenario(
        data, origin=path.name, default_name=path.stem, overrides=overrides, base_dir=path.parent
    )
