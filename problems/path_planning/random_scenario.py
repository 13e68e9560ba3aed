"""A family of random path-planning scenarios, deterministic by seed.

S is at (0, 0) and T at (100, 0); the band is the default one. Each obstacle
is a star-shaped polygon around a random centre: 4 to 8 vertices at jittered,
evenly spread angles (so no gap between neighbours reaches pi and the
polygon is simple and holds its centre), each at a random fraction
(0.55 to 1) of the obstacle's radius, the radius drawn uniformly from
``size``. Obstacles lie inside the band and between the lines of S and T,
never touch the grid cells of S and T, and may overlap one another.
Danger sources are uniform over the band, outside every obstacle.

The generated scenario is the same data a TOML file holds and goes through
the same validation, so a generated scenario cannot be invalid.
"""

from __future__ import annotations

import numbers

import numpy as np
import shapely

from pathbench.errors import ValidationError

from .model import PathPlanningProblem
from .scenario import DEFAULTS, MAX_OBSTACLES, parse_scenario

__all__ = ["random_scenario_data", "random_problem"]

START = (0.0, 0.0)
TARGET = (100.0, 0.0)
MAX_VERTICES = 8
MIN_VERTICES = 4
MAX_ROUNDS = 200


def _count(value, name: str, reasons: list[str], minimum: int = 0) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
        reasons.append(f"random: parameter {name} must be an integer >= {minimum}, got {value!r}")
        return minimum
    return int(value)


def _radius_range(size, reasons: list[str], limit: float) -> tuple[float, float]:
    if isinstance(size, numbers.Real) and not isinstance(size, bool):
        low = high = float(size)
    elif (
        isinstance(size, list | tuple)
        and len(size) == 2
        and all(isinstance(v, numbers.Real) and not isinstance(v, bool) for v in size)
    ):
        low, high = float(size[0]), float(size[1])
    else:
        reasons.append(f"random: parameter size must be a radius or [min, max] radii, got {size!r}")
        return 1.0, 1.0
    if not (np.isfinite(low) and np.isfinite(high) and 0.0 < low <= high < limit):
        reasons.append(
            f"random: parameter size must satisfy 0 < min <= max < {limit:g} (half the band), "
            f"got {list(size) if not isinstance(size, numbers.Real) else size!r}"
        )
        return 1.0, 1.0
    return low, high


def _endpoint_cells(lines: int, rows: int, y_bounds) -> list:
    """The grid cells of S and T (the cells of y = 0 in the first and last columns), as boxes."""
    low, up = y_bounds
    width = (TARGET[0] - START[0]) / (lines + 1)
    row = int(np.clip(np.floor((0.0 - low) / (up - low) * rows), 0, rows - 1))
    height = (up - low) / rows
    y0, y1 = low + row * height, low + (row + 1) * height
    margin = 1e-6 * (TARGET[0] - START[0])
    return [
        shapely.box(START[0] - margin, y0 - margin, START[0] + width + margin, y1 + margin),
        shapely.box(TARGET[0] - width - margin, y0 - margin, TARGET[0] + margin, y1 + margin),
    ]


def _star_polygons(rng, n: int, radii, y_bounds):
    """``n`` random star-shaped polygons: their vertex arrays and shapely polygons."""
    low, up = y_bounds
    r_min, r_max = radii
    radius = rng.uniform(r_min, r_max, n) if r_max > r_min else np.full(n, r_min)
    cx = rng.uniform(START[0] + radius, TARGET[0] - radius)
    cy = rng.uniform(low + radius, up - radius)
    k = rng.integers(MIN_VERTICES, MAX_VERTICES + 1, n)
    slot = np.arange(MAX_VERTICES)
    angle = (
        rng.uniform(0.0, 2 * np.pi, n)[:, None]
        + 2 * np.pi * (slot[None, :] + 0.5 * rng.random((n, MAX_VERTICES))) / k[:, None]
    )
    reach = radius[:, None] * (0.55 + 0.45 * rng.random((n, MAX_VERTICES)))
    xs = cx[:, None] + reach * np.cos(angle)
    ys = cy[:, None] + reach * np.sin(angle)
    used = slot[None, :] < k[:, None]
    coords = np.column_stack([xs[used], ys[used]])
    owner = np.repeat(np.arange(n), k)
    polygons = shapely.polygons(shapely.linearrings(coords, indices=owner))
    vertices = np.split(coords, np.cumsum(k)[:-1])
    return vertices, polygons


def random_scenario_data(
    *,
    obstacles: int = 6,
    sources: int = 2,
    size=(4.0, 12.0),
    seed: int = 0,
    lines: int = DEFAULTS["lines"],
    rows: int = DEFAULTS["rows"],
) -> dict:
    """The scenario data (the TOML structure) of one member of the family."""
    reasons: list[str] = []
    n_obstacles = _count(obstacles, "obstacles", reasons)
    if n_obstacles > MAX_OBSTACLES:
        reasons.append(
            f"random: parameter obstacles must be at most {MAX_OBSTACLES:,} (pathbench's "
            f"limit), got {n_obstacles:,}"
        )
        n_obstacles = 0
    n_sources = _count(sources, "sources", reasons)
    seed = _count(seed, "seed", reasons)
    lines = _count(lines, "lines", reasons, minimum=1)
    rows = _count(rows, "rows", reasons, minimum=1)
    y_bounds = tuple(DEFAULTS["y_bounds"])
    limit = min(TARGET[0] - START[0], y_bounds[1] - y_bounds[0]) / 2
    radii = _radius_range(size, reasons, limit)
    if reasons:
        raise ValidationError(reasons)

    rng = np.random.default_rng(seed)
    keep_out = _endpoint_cells(lines, rows, y_bounds)
    placed_vertices: list[np.ndarray] = []
    placed_polygons: list[shapely.Polygon] = []
    for _ in range(MAX_ROUNDS):
        need = n_obstacles - len(placed_vertices)
        if need == 0:
            break
        vertices, polygons = _star_polygons(rng, need, radii, y_bounds)
        clear = ~(
            shapely.intersects(polygons, keep_out[0]) | shapely.intersects(polygons, keep_out[1])
        )
        placed_vertices.extend(v for v, ok in zip(vertices, clear, strict=True) if ok)
        placed_polygons.extend(polygons[clear])
    if len(placed_vertices) < n_obstacles:
        raise ValidationError(
            f"random: could not place {n_obstacles} obstacles of radius {radii} clear of the grid "
            f"cells of S and T in {MAX_ROUNDS} rounds (seed {seed}); use a smaller size"
        )

    tree = shapely.STRtree(placed_polygons)
    points = np.empty((0, 2))
    for _ in range(MAX_ROUNDS):
        need = n_sources - len(points)
        if need == 0:
            break
        candidates = np.column_stack(
            [rng.uniform(START[0], TARGET[0], need), rng.uniform(y_bounds[0], y_bounds[1], need)]
        )
        hit, _ = tree.query(shapely.points(candidates), predicate="intersects")
        points = np.vstack([points, np.delete(candidates, np.unique(hit), axis=0)])
    if len(points) < n_sources:
        raise ValidationError(
            f"random: could not place {n_sources} danger sources outside the obstacles "
            f"(seed {seed})"
        )

    return {
        "name": "random",
        "description": (
            f"random scenario: seed {seed}, {n_obstacles} obstacles of radius {radii[0]:g} to "
            f"{radii[1]:g}, {n_sources} danger sources"
        ),
        "start": list(START),
        "target": list(TARGET),
        "grid": {"lines": lines, "rows": rows, "y_bounds": list(y_bounds)},
        "danger": {
            "beta": DEFAULTS["beta"],
            "sources": [
                {"at": [float(x), float(y)], "d_min": DEFAULTS["d_min"], "d_max": DEFAULTS["d_max"]}
                for x, y in points
            ],
        },
        "obstacles": [{"vertices": v.tolist()} for v in placed_vertices],
    }


def random_problem(
    *,
    obstacles: int = 6,
    sources: int = 2,
    size=(4.0, 12.0),
    seed: int = 0,
    lines: int = DEFAULTS["lines"],
    rows: int = DEFAULTS["rows"],
) -> PathPlanningProblem:
    """A random scenario: star-shaped obstacles and danger sources, deterministic by seed.

    ``size`` is the obstacles' radius, a number or ``[min, max]``; ``lines``
    is m and ``rows`` is n + 1, as in scenario files.
    """
    data = random_scenario_data(
        obstacles=obstacles, sources=sources, size=size, seed=seed, lines=lines, rows=rows
    )
    origin = f"random(seed={seed}, obstacles={obstacles})"
    return PathPlanningProblem(parse_scenario(data, origin=origin, default_name="random"))
