"""A sketch of an invalid scenario file: what can be drawn of it, with its faults marked.

``pathbench show`` draws a valid scenario with :mod:`.drawing`. When a file is
invalid it calls :func:`sketch_scenario_file` with the reasons the file was
refused: every part whose values can be read is drawn as usual; each part a
reason names (``obstacles[2]``, ``danger.sources[0]``, ``start``, ``target``)
is outlined in red and tagged with the number of its reason in the list, and
so is a grid cell a reason names (``column 0, row 50``); the grid's band is
dotted.
Nothing here validates: the reasons come from the scenario reader.

A bare map file (``.map``, map_server ``.yaml``) is valid but no problem by
itself (it has no start and target); :func:`sketch_scenario_file` draws its
occupancy raster alone, so ``pathbench show`` can show a map before a
start and target are chosen on it.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
from matplotlib.patches import Circle
from matplotlib.patches import Polygon as PolygonPatch

from pathbench.errors import ValidationError

from .geometry import Frame
from .scenario import DEFAULTS, is_scenario_data, read_toml

__all__ = ["faulty_parts", "sketch_map_file", "sketch_scenario_file"]

FAULT = "tab:red"
_PART = re.compile(r"(start|target|obstacles\[\d+\]|danger\.sources\[\d+\])")
_CELL = re.compile(r"column (\d+), row (\d+)")


def faulty_parts(reasons: list[str]) -> dict[str, list[int]]:
    """For each drawable part a reason names, the (1-based) numbers of those reasons."""
    parts: dict[str, list[int]] = {}
    for number, reason in enumerate(reasons, start=1):
        for part in dict.fromkeys(_PART.findall(reason)):
            parts.setdefault(part, []).append(number)
    return parts


def _point(value) -> np.ndarray | None:
    """A finite ``[x, y]`` as an array, or None when the value is not one."""
    if not isinstance(value, list | tuple) or len(value) != 2:
        return None
    if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value):
        return None
    if not all(math.isfinite(v) for v in value):
        return None
    return np.array(value, dtype=float)


def _number(value, default) -> float | None:
    value = default if value is None else value
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        return None
    return float(value)


def _tag(ax, at, numbers: list[int]) -> None:
    ax.annotate(
        ",".join(str(n) for n in numbers),
        at,
        textcoords="offset points",
        xytext=(4, 4),
        color=FAULT,
        fontsize=8,
        fontweight="bold",
        zorder=7,
    )


def _grid_band_and_cells(ax, data: dict, reasons: list[str]) -> list[np.ndarray]:
    """The grid's band, and each grid cell a reason names ("column c, row r") in red.

    Only when S, T and the grid's values can be read; returns the corners drawn.
    """
    start, target = _point(data.get("start")), _point(data.get("target"))
    grid = data.get("grid", {}) if isinstance(data.get("grid", {}), dict) else {}
    lines = grid.get("lines", DEFAULTS["lines"])
    rows = grid.get("rows", DEFAULTS["rows"])
    bounds = _point(grid.get("y_bounds", list(DEFAULTS["y_bounds"])))
    if start is None or target is None or np.array_equal(start, target) or bounds is None:
        return []
    if not all(isinstance(v, int) and not isinstance(v, bool) and v >= 1 for v in (lines, rows)):
        return []
    low, up = bounds
    if not low < 0.0 < up:
        return []
    frame = Frame(start, target)
    x_lines = np.linspace(0.0, frame.length, lines + 2)
    y_edges = np.linspace(low, up, rows + 1)

    def box(x0, x1, y0, y1):
        return frame.to_world(np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]))

    band = box(0.0, frame.length, low, up)
    ax.add_patch(
        PolygonPatch(
            band, closed=True, fill=False, edgecolor="0.7", linestyle=":", linewidth=0.8, zorder=0
        )
    )
    for number, reason in enumerate(reasons, start=1):
        for column, row in _CELL.findall(reason):
            c, r = int(column), int(row)
            if 0 <= c <= lines and 0 <= r < rows:
                cell = box(x_lines[c], x_lines[c + 1], y_edges[r], y_edges[r + 1])
                ax.add_patch(
                    PolygonPatch(
                        cell,
                        closed=True,
                        facecolor=FAULT,
                        alpha=0.35,
                        edgecolor=FAULT,
                        linewidth=1.5,
                        zorder=4,
                    )
                )
                _tag(ax, cell.max(axis=0), [number])
    return [band]


def sketch_map_file(path, ax) -> bool:
    """Draw the occupancy raster of a map file alone; False when it cannot be read as one."""
    from .mapfiles import MAP_SUFFIXES, read_map

    path = Path(path)
    if path.suffix.lower() not in MAP_SUFFIXES:
        return False
    try:
        raster = read_map(path)
    except ValidationError:
        return False
    xmin, ymin, xmax, ymax = raster.extent
    # Row 0 of the raster is the bottom: origin="lower" keeps it there.
    ax.imshow(
        raster.occupied,
        cmap="Greys",
        vmin=0,
        vmax=1.6,
        origin="lower",
        extent=(xmin, xmax, ymin, ymax),
        interpolation="nearest",
        zorder=0.5,
    )
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    rows, cols = raster.shape
    ax.set_title(
        f"{path.name}: {cols} x {rows} cells of side {raster.resolution:g}, "
        f"{int(raster.occupied.sum())} blocked (no start or target)",
        fontsize=8,
    )
    return True


def sketch_scenario_file(path, ax, reasons: list[str]) -> bool:
    """Draw what can be read of the scenario file ``path`` on ``ax``, marking ``reasons``' parts.

    A map file is drawn by :func:`sketch_map_file`. Returns False (and draws
    nothing) when the file is not a readable path-planning scenario, such as a
    TOML syntax error.
    """
    if Path(path).suffix.lower() != ".toml":
        return sketch_map_file(path, ax)
    try:
        data = read_toml(Path(path))
    except ValidationError:
        return False
    if not is_scenario_data(data):
        return False
    faults = faulty_parts(reasons)
    drawn: list[np.ndarray] = []

    obstacles = data.get("obstacles", [])
    for k, table in enumerate(obstacles if isinstance(obstacles, list) else []):
        part = f"obstacles[{k}]"
        raw = table.get("vertices") if isinstance(table, dict) else None
        points = [_point(v) for v in raw] if isinstance(raw, list) else []
        points = [p for p in points if p is not None]
        if not points:
            continue
        vertices = np.array(points)
        drawn.append(vertices)
        bad = part in faults
        ax.add_patch(
            PolygonPatch(
                vertices,
                closed=True,
                facecolor="0.6",
                alpha=0.7 if bad else 1.0,
                edgecolor=FAULT if bad else "0.2",
                linewidth=2.0 if bad else 0.8,
                hatch="//" if bad else None,
                zorder=1,
            )
        )
        if bad:
            ax.plot(vertices[:, 0], vertices[:, 1], "x", color=FAULT, markersize=5, zorder=6)
            _tag(ax, vertices.mean(axis=0), faults[part])

    danger = data.get("danger", {})
    sources = danger.get("sources", []) if isinstance(danger, dict) else []
    for j, table in enumerate(sources if isinstance(sources, list) else []):
        part = f"danger.sources[{j}]"
        at = _point(table.get("at")) if isinstance(table, dict) else None
        if at is None:
            continue
        bad = part in faults
        color = FAULT if bad else "tab:red"
        d_min = _number(table.get("d_min"), DEFAULTS["d_min"])
        d_max = _number(table.get("d_max"), DEFAULTS["d_max"])
        centre = (float(at[0]), float(at[1]))
        if d_min is not None and d_min > 0:
            ax.add_patch(
                Circle(centre, d_min, facecolor="tab:red", alpha=0.25, edgecolor=color, zorder=2)
            )
        if d_max is not None and d_max > 0:
            ax.add_patch(
                Circle(
                    centre,
                    d_max,
                    fill=False,
                    edgecolor=color,
                    linestyle="--",
                    linewidth=2.0 if bad else 0.8,
                    zorder=2,
                )
            )
        radius = max(r for r in (d_min, d_max, 0.0) if r is not None)
        drawn.append(np.array([at - radius, at + radius]))
        drawn.append(at[None, :])
        ax.plot(*at, "X" if bad else "x", color=color, markersize=9 if bad else 6, zorder=3)
        if bad:
            _tag(ax, at, faults[part])

    for key, marker, color in (("start", "o", "tab:green"), ("target", "*", "tab:purple")):
        point = _point(data.get(key))
        if point is None:
            continue
        drawn.append(point[None, :])
        ax.plot(*point, marker, color=color, markersize=8, zorder=5)
        ax.annotate(key[0].upper(), point, textcoords="offset points", xytext=(-10, -12))
        if key in faults:
            ax.plot(
                *point,
                "o",
                markersize=16,
                markerfacecolor="none",
                markeredgecolor=FAULT,
                markeredgewidth=2.0,
                zorder=6,
            )
            _tag(ax, point, faults[key])

    drawn.extend(_grid_band_and_cells(ax, data, reasons))

    if drawn:
        allpts = np.vstack(drawn)
        span = float(np.ptp(allpts, axis=0).max()) or 1.0
        pad = 0.05 * span
        ax.set_xlim(allpts[:, 0].min() - pad, allpts[:, 0].max() + pad)
        ax.set_ylim(allpts[:, 1].min() - pad, allpts[:, 1].max() + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    name = data.get("name") if isinstance(data.get("name"), str) else Path(path).stem
    count = len(reasons)
    ax.set_title(
        f"{name}: invalid, {count} reason{'s' if count != 1 else ''} (numbers in red)", color=FAULT
    )
    return True
