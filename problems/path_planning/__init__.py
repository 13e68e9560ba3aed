"""Robot path planning among obstacles and danger sources (Gong, Zhang & Zhang 2011).

Registers one problem per ``scenarios/*.toml`` file (named by the file's
stem, e.g. ``paper-exp1``) and a reader of path-planning scenario files.
"""

from __future__ import annotations

from pathlib import Path

from pathbench.algorithm import Budget

from .base import PAPER_GENERATIONS, PathProblem, make_problem
from .loading import FILE_SUFFIXES, read_problem_file, scenario_files
from .model import DangerSources, PathPlanningProblem
from .random_scenario import random_problem, random_scenario_data
from .scenario import DEFAULTS, DangerSource, Scenario, parse_scenario
from .scenario import read_scenario as _read_scenario_file
from .suite import available_suites, load_suite
from .waypoints import WaypointProblem
from .world import Raster, World, polyline_length_danger

__all__ = [
    "DEFAULTS",
    "DangerSource",
    "DangerSources",
    "PathPlanningProblem",
    "PathProblem",
    "Raster",
    "WaypointProblem",
    "World",
    "make_problem",
    "polyline_length_danger",
    "Scenario",
    "SCENARIO_DIR",
    "build_problem",
    "load_scenario",
    "random_problem",
    "random_scenario_data",
    "read_scenario_file",
    "register",
]

SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"


def load_scenario(
    path,
    *,
    lines=None,
    rows=None,
    y_bounds=None,
    beta=None,
    d_min=None,
    d_max=None,
    start=None,
    target=None,
    encoding=None,
    waypoints=None,
    violation=None,
):
    """The problem of a scenario TOML file, with optional overrides (None keeps the file's value).

    ``lines`` is m, ``rows`` is n + 1, ``d_min`` and ``d_max`` apply to every
    danger source; ``encoding`` is ``"lines"`` (the paper's) or
    ``"waypoints"`` with ``waypoints`` = K free waypoints and ``violation``, its
    constraint measure (``"length"`` or ``"detour"``). Raises
    :class:`pathbench.ValidationError` with every reason the file or the
    overrides are invalid.
    """
    overrides = dict(
        lines=lines,
        rows=rows,
        y_bounds=y_bounds,
        beta=beta,
        d_min=d_min,
        d_max=d_max,
        start=start,
        target=target,
        encoding=encoding,
        waypoints=waypoints,
        violation=violation,
    )
    return make_problem(_read_scenario_file(path, **overrides))


def build_problem(data: dict, *, origin: str = "<scenario>", **overrides):
    """The problem of scenario data given as a dict (the TOML structure), validated."""
    scenario = parse_scenario(data, origin=origin, default_name=origin, overrides=overrides)
    return make_problem(scenario)


def read_scenario_file(path, **overrides):
    """Scenario reader: the problem of a scenario TOML, a Moving AI .scen (``pair=K``) or a map
    (.map, map_server .yaml; with ``start=``/``target=``), or None for other files."""
    return read_problem_file(Path(path), **overrides)


def _sketch_scenario_file(path, ax, reasons) -> bool:
    """Sketcher of invalid scenario files (matplotlib is imported only when one is drawn)."""
    from .sketch import sketch_scenario_file

    return sketch_scenario_file(path, ax, reasons)


def _first_comment(path: Path) -> str:
    try:
        for line in path.read_text(encoding="utf-8").splitlines():
            if line.startswith("#"):
                return line.lstrip("# ").strip()
            if line.strip():
                break
    except OSError:
        pass
    return f"path planning scenario {path.stem}"


def _factory_for(path: Path):
    def factory(
        *,
        lines=None,
        rows=None,
        y_bounds=None,
        beta=None,
        d_min=None,
        d_max=None,
        start=None,
        target=None,
        encoding=None,
        waypoints=None,
        violation=None,
    ) -> PathProblem:
        if encoding is None and violation not in (None, "length"):
            # A graded violation is an option of the waypoints encoding only: asked for
            # without an encoding (as ``load_problem(name, encoding=...)`` passes it,
            # re-encoding afterwards), it selects that encoding.
            encoding = "waypoints"
        return load_scenario(
            path,
            lines=lines,
            rows=rows,
            y_bounds=y_bounds,
            beta=beta,
            d_min=d_min,
            d_max=d_max,
            start=start,
            target=target,
            encoding=encoding,
            waypoints=waypoints,
            violation=violation,
        )

    factory.__doc__ = f"The path-planning problem of {path.name}, with optional overrides."
    return factory


def paper_budget(problem: PathProblem) -> Budget:
    """The paper's default run: a population of 50 over the problem's default generations
    (300 at the paper's m = 9, so 15,000 evaluations; see ``default_generations_for``)."""
    return Budget(evaluations=50 * int(problem.default_generations or PAPER_GENERATIONS))


def register(registry) -> None:
    """Offer every bundled scenario and the random family as problems, read scenario files
    (TOML, Moving AI .map and .scen, map_server .yaml) and give path problems the paper's
    default budget."""
    for path in sorted(SCENARIO_DIR.glob("*.toml")):
        registry.add_problem(path.stem, _factory_for(path), description=_first_comment(path))
    registry.add_problem("random", random_problem)
    for suite in available_suites():
        registry.add_suite(suite, lambda suite=suite: load_suite(suite))
    registry.add_scenario_reader(read_scenario_file, suffixes=FILE_SUFFIXES, files=scenario_files)
    registry.add_default_budget(PathProblem, paper_budget)
    registry.add_scenario_sketcher(_sketch_scenario_file)
