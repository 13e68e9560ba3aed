"""A map of a path-planning scenario on a matplotlib Axes (world coordinates).

Everything comes from the problem's :class:`~.world.World` (obstacle
polygons, a map's occupancy raster, danger sources, S, T, bounds), so both
encodings draw the same way; the paper's grid is drawn for the lines
encoding only. Only the Axes passed in is touched; no pyplot state is used.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.patches import Circle
from matplotlib.patches import Polygon as PolygonPatch

__all__ = ["draw_problem"]


def draw_problem(problem, ax, X=None, *, grid: bool = False, path_kwargs=None):
    """Obstacles, danger sources with their d_min and d_max rings, S, T, optional grid and paths.

    The rings and the sources carry the labels ``d_min radius``, ``d_max radius`` and
    ``danger source`` (S, T, obstacles and paths theirs), for a key of the figure."""
    world = problem.world
    raster = world.raster
    if raster is not None:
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
    for k, vertices in enumerate(world.polygons):
        ax.add_patch(
            PolygonPatch(
                vertices,
                closed=True,
                facecolor="0.6",
                edgecolor="0.2",
                linewidth=0.8,
                label="obstacle" if k == 0 else None,
                zorder=1,
            )
        )
    positions, d_min, d_max = world.sources
    for j in range(len(positions)):
        # Radii differ per source, so each pair of rings is its own patch.
        ax.add_patch(
            Circle(
                positions[j],
                d_min[j],
                facecolor="tab:red",
                alpha=0.25,
                edgecolor="tab:red",
                label="d_min radius" if j == 0 else None,
                zorder=2,
            )
        )
        ax.add_patch(
            Circle(
                positions[j],
                d_max[j],
                fill=False,
                edgecolor="tab:red",
                linestyle="--",
                linewidth=0.8,
                label="d_max radius" if j == 0 else None,
                zorder=2,
            )
        )
    if len(positions):
        ax.plot(
            positions[:, 0], positions[:, 1], "x", color="tab:red", label="danger source", zorder=3
        )

    if grid and hasattr(problem, "x_lines"):
        ax.add_collection(
            LineCollection(list(_grid_segments(problem)), colors="0.8", linewidths=0.4, zorder=0)
        )

    if X is not None:
        paths = problem.to_world(np.atleast_2d(np.asarray(X, dtype=float)))
        style: dict[str, Any] = {"color": "tab:blue", "linewidth": 1.2, "alpha": 0.8, "zorder": 4}
        style.update(path_kwargs or {})
        ax.add_collection(LineCollection(list(paths), label="path", **style))

    ax.plot(*world.start, "o", color="tab:green", markersize=7, label="S", zorder=5)
    ax.plot(*world.target, "*", color="tab:purple", markersize=10, label="T", zorder=5)

    # Frame the band of the grid (lines encoding) or the bounds, and everything drawn.
    if hasattr(problem, "frame"):
        low, up = problem.y_bounds
        corners = problem.frame.to_world(
            np.array([[0.0, low], [0.0, up], [problem.length, low], [problem.length, up]])
        )
    else:
        xmin, ymin, xmax, ymax = world.bounds
        corners = np.array([[xmin, ymin], [xmax, ymax]])
    if raster is not None:
        corners = np.array(world.bounds).reshape(2, 2)
    extents = [corners] + list(world.polygons)
    if len(positions):
        extents.append(positions - d_max[:, None])
        extents.append(positions + d_max[:, None])
    allpts = np.vstack(extents)
    pad = 0.03 * float(np.ptp(allpts, axis=0).max())
    ax.set_xlim(allpts[:, 0].min() - pad, allpts[:, 0].max() + pad)
    ax.set_ylim(allpts[:, 1].min() - pad, allpts[:, 1].max() + pad)
    ax.set_aspect("equal")
    # The letters S and T beside their markers, on the side of the map's centre, so that
    # they stay inside the axes however close to an edge the points are.
    centre = allpts.min(axis=0) + np.ptp(allpts, axis=0) / 2
    for name, point in (("S", world.start), ("T", world.target)):
        dx = 6 if point[0] <= centre[0] else -6
        dy = 6 if point[1] <= centre[1] else -6
        ax.annotate(
            name,
            point,
            textcoords="offset points",
            xytext=(dx, dy),
            ha="left" if dx > 0 else "right",
            va="bottom" if dy > 0 else "top",
            fontsize=8,
            zorder=6,
        )
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title(problem.name)
    return ax


def _grid_segments(problem) -> np.ndarray:
    """The column lines and row lines of the grid, as world segments ``(k, 2, 2)``."""
    low, up = problem.y_bounds
    verticals = [[[x, low], [x, up]] for x in problem.x_lines]
    horizontals = [[[0.0, y], [problem.length, y]] for y in problem.y_edges]
    return problem.frame.to_world(np.array(verticals + horizontals, dtype=float))
