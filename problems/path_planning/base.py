"""What both encodings of a path problem share: the scenario, the world, the abilities.

:class:`PathProblem` is the base of the paper's ``lines`` encoding
(:mod:`.model`) and of free ``waypoints`` (:mod:`.waypoints`). Each subclass
names its ``encoding``; :func:`make_problem` builds the problem of a
scenario in the scenario's encoding, and :meth:`PathProblem.with_encoding`
the same scenario in another. Every path problem is
:class:`~pathbench.abilities.Planar`, :class:`~pathbench.abilities.Seedable`,
:class:`~pathbench.abilities.Drawable`, :class:`~pathbench.abilities.Reencodable`
and :class:`~pathbench.abilities.ExactCheckable`.
"""

from __future__ import annotations

from dataclasses import replace
from types import MappingProxyType
from typing import ClassVar

import numpy as np

from pathbench.errors import ValidationError, check_known_keys
from pathbench.problem import Problem

from .geometry import Frame
from .scenario import ENCODINGS, VIOLATIONS, Scenario
from .world import DangerSources, World

__all__ = [
    "PathProblem",
    "default_generations_for",
    "endpoint_reasons",
    "make_problem",
    "reencode",
    "world_of",
]


class PathProblem(Problem):
    """Minimise path length and danger degree from S to T among obstacles and danger sources.

    A subclass sets ``encoding`` (a name of :data:`.scenario.ENCODINGS`) and,
    in its constructor, the world (``self.world``) and the decision box; it
    defines ``to_world`` and ``encode``.
    """

    n_obj = 2
    n_constr = 1
    objective_labels = ("path length (map units)", "danger degree")
    encoding: ClassVar[str]
    world: World
    #: The problem class of each encoding, by name (filled as the subclasses are defined).
    _classes: ClassVar[dict[str, type[PathProblem]]] = {}

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        # The first class to name an encoding builds it; a subclass of it (which
        # inherits the name) builds nothing new.
        if "encoding" in vars(cls):
            PathProblem._classes.setdefault(cls.encoding, cls)

    def __init__(self, scenario: Scenario):
        self.scenario = scenario
        self.name = scenario.name
        self.description = scenario.description
        self.parameters = MappingProxyType(scenario.as_parameters())

    def to_world(self, X) -> np.ndarray:
        """The polylines ``(N, vertices, 2)`` of a batch in world coordinates, S and T included."""
        raise NotImplementedError

    def encode(self, polylines) -> tuple[np.ndarray, np.ndarray]:
        """Decision vectors of world polylines from S to T: ``(X, ok (N,) bool)``."""
        raise NotImplementedError

    def notes(self) -> list[str]:
        """What a reader of this problem's results should know, one sentence each (``pathbench
        validate``, ``run`` and the report print them): no danger sources, and in the
        waypoints encoding a K below the turns of the world's shortest path."""
        cached = self.__dict__.get("_notes_found")
        if cached is None:
            cached = self.__dict__["_notes_found"] = tuple(self._notes())
        return list(cached)

    def _notes(self):
        if not self.scenario.sources:
            yield (
                "no danger sources: every path has danger degree 0, so the front is a single "
                "point (the shortest feasible path, at danger 0)"
            )

    def objective_floor(self) -> tuple[float, float]:
        """No path is shorter than the straight segment from S to T, and no danger degree is
        below 0 (the :class:`~pathbench.abilities.Floored` ability)."""
        start, target = self.scenario.start, self.scenario.target
        return (float(np.hypot(*(np.asarray(target, float) - np.asarray(start, float)))), 0.0)

    def seed_paths(self, n: int, rng) -> np.ndarray:
        """``n`` decision vectors drawn around grid routes of the world (see ``seeding``)."""
        from .seeding import seed_paths  # scipy's graph search, loaded when first seeded

        return seed_paths(self, n, rng)

    def with_encoding(self, encoding: str, **options) -> PathProblem:
        """The same scenario in another encoding (``"lines"`` or ``"waypoints"``; options
        ``waypoints=K`` and ``violation`` for the latter)."""
        return reencode(self.scenario, encoding, **options)

    def exact_check(self, X) -> np.ndarray:
        """True for each path whose polyline enters no obstacle's interior.

        Exact geometry, in the world frame (:meth:`World.exact_feasible`).
        """
        return self.world.exact_feasible(self.to_world(X))

    def draw(self, ax, X=None, *, grid: bool = False, path_kwargs=None):
        """Draw the world (and paths ``X``, if given) on a matplotlib Axes; returns ``ax``."""
        from .drawing import draw_problem  # matplotlib, loaded when first drawn

        return draw_problem(self, ax, X, grid=grid, path_kwargs=path_kwargs)


def make_problem(scenario: Scenario) -> PathProblem:
    """The problem of a scenario in its encoding."""
    return PathProblem._classes[scenario.encoding](scenario)


def reencode(scenario: Scenario, encoding: str, **options) -> PathProblem:
    """The problem of ``scenario`` in ``encoding``; ``options`` may hold ``waypoints=K`` and
    ``violation`` (``"length"`` or ``"detour"``, the waypoint encoding's)."""
    reasons = check_known_keys(
        options, ("waypoints", "violation"), what="encoding option", where=scenario.origin
    )
    if encoding not in ENCODINGS:
        reasons += check_known_keys([encoding], ENCODINGS, what="encoding", where=scenario.origin)
    waypoints = options.get("waypoints", scenario.waypoints)
    if isinstance(waypoints, bool) or not isinstance(waypoints, int) or waypoints < 1:
        reasons.append(f"{scenario.origin}: waypoints: must be an integer >= 1, got {waypoints!r}")
    asked = scenario.violation if "violation" in scenario.overridden else "length"
    violation = options.get("violation", scenario.violation if encoding == "waypoints" else asked)
    if violation not in VIOLATIONS:
        reasons += check_known_keys(
            [str(violation)], VIOLATIONS, what="violation", where=scenario.origin
        )
    elif violation != "length" and encoding != "waypoints":
        reasons.append(
            f"{scenario.origin}: violation: {violation!r} applies to the waypoints encoding only"
        )
    if reasons:
        raise ValidationError(reasons)
    overridden = tuple(sorted(set(scenario.overridden) | {"encoding"} | set(options)))
    return make_problem(
        replace(
            scenario,
            encoding=encoding,
            waypoints=waypoints,
            violation=violation,
            overridden=overridden,
        )
    )


#: The paper's budget: 300 generations (15,000 evaluations at population 50) at m = 9.
PAPER_GENERATIONS, PAPER_LINES = 300, 9


def default_generations_for(n_var: int) -> int:
    """The default generation budget of a path problem with ``n_var`` decision variables.

    An assumption, not the paper's rule: ``ceil(300 * n_var / 9)``, linear in
    the number of decision variables (the lines m) like the common budgets of
    a fixed number of evaluations per dimension, and the paper's 300
    generations at its m = 9. It depends on the problem's size only, never on
    how many polygons its obstacles are cut into.
    """
    return max(1, -(-PAPER_GENERATIONS * int(n_var) // PAPER_LINES))


def world_of(scenario: Scenario, band_bounds=None) -> World:
    """The World of a scenario: its obstacles, map raster, sources and bounds.

    The bounds are the scenario's ``bounds``, else the map's extent, else
    ``band_bounds`` (the rectangle around the grid's band in the S-T frame).
    """
    positions = np.array([s.at for s in scenario.sources], dtype=float).reshape(-1, 2)
    sources = DangerSources(
        positions,
        np.array([s.d_min for s in scenario.sources], dtype=float),
        np.array([s.d_max for s in scenario.sources], dtype=float),
    )
    raster = scenario.raster
    if scenario.bounds is not None:
        bounds = scenario.bounds
    elif raster is not None:
        bounds = raster.extent
    else:
        bounds = band_bounds if band_bounds is not None else _band_rectangle(scenario)
    return World(
        scenario.start,
        scenario.target,
        bounds,
        polygons=[np.array(v, dtype=float) for v in scenario.obstacles],
        raster=raster,
        sources=sources,
        beta=scenario.beta,
    )


def _band_rectangle(scenario: Scenario):
    frame = Frame(np.array(scenario.start, float), np.array(scenario.target, float))
    low, up = scenario.y_bounds
    corners = frame.to_world(
        np.array([[0.0, low], [0.0, up], [frame.length, low], [frame.length, up]])
    )
    (xmin, ymin), (xmax, ymax) = corners.min(axis=0), corners.max(axis=0)
    return (float(xmin), float(ymin), float(xmax), float(ymax))


def endpoint_reasons(scenario: Scenario, world: World) -> list[str]:
    """Why S or T is not a valid end of a path in the world (outside the bounds, or blocked)."""
    reasons = []
    xmin, ymin, xmax, ymax = world.bounds
    for key, point in (("start", world.start), ("target", world.target)):
        label = f"{scenario.origin}: {scenario.field_label(key)}"
        x, y = point
        if not (xmin <= x <= xmax and ymin <= y <= ymax):
            reasons.append(
                f"{label}: {point.tolist()} lies outside the bounds {list(world.bounds)}"
            )
        elif world.raster is not None and not world.points_free(point[None])[0]:
            where = scenario.map or "the map"
            reasons.append(f"{label}: {point.tolist()} lies in a blocked cell of {where}")
    return reasons
