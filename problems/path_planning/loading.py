"""Problems from files: scenario TOML, Moving AI ``.map`` / ``.scen``, ROS map_server ``.yaml``.

``make_problem`` builds the problem of a validated scenario in its encoding
(the paper's ``lines`` by default, or ``waypoints``). ``read_problem_file``
reads any of the supported files:

* a scenario ``.toml`` (which may reference a map with ``map = ...``);
* a ``.scen`` file with ``pair=K`` (0-based): the K-th start and goal on the
  map beside it, no danger sources;
* a bare ``.map`` or ``.yaml`` map: it has no start and target, so they must
  be given (``start=``, ``target=`` in world coordinates); otherwise
  :class:`MapWithoutEndpoints` (a ValidationError that says the map itself
  is valid, so ``pathbench validate`` accepts the file) is raised.

One rule gives the encoding of a problem that names none: on a map (a
``.scen`` pair, a bare map, a scenario TOML with ``map =``) it is ``waypoints``,
else the paper's ``lines`` (:func:`.scenario.default_encoding`): on room and
maze maps most start/target pairs have no path the paper's encoding can
express, and its S-T grid is coarse against the map's cells.

Keyword overrides are those of :data:`.scenario.OVERRIDES` (``pair`` for
``.scen`` files only).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from pathbench.errors import ValidationError

from .base import make_problem, reencode
from .mapfiles import map_image_file, read_map, read_scen_pair, scen_map_files
from .scenario import Scenario, is_scenario_data, parse_scenario, read_toml

__all__ = [
    "FILE_SUFFIXES",
    "MapWithoutEndpoints",
    "make_problem",
    "read_problem_file",
    "reencode",
    "scenario_files",
]


class MapWithoutEndpoints(ValidationError):
    """A valid map that is not a problem by itself: it has no start and target."""

    def __init__(self, reasons, summary: str):
        super().__init__(reasons)
        self.valid_summary = summary


FILE_SUFFIXES = (".toml", ".scen", ".map", ".yaml", ".yml")


def read_problem_file(path, **overrides):
    """The problem a file describes, or None when the file is none of the supported kinds."""
    path = Path(path)
    suffix = path.suffix.lower()
    overrides = {k: v for k, v in overrides.items() if v is not None}
    pair = overrides.pop("pair", None)
    if suffix != ".scen" and pair is not None:
        raise ValidationError(f"{path.name}: pair= applies to .scen files only")
    if suffix == ".toml":
        data = read_toml(path)
        if not is_scenario_data(data):
            return None
        scenario = parse_scenario(
            data,
            origin=path.name,
            default_name=path.stem,
            overrides=overrides,
            base_dir=path.parent,
        )
        return make_problem(scenario)
    if suffix == ".scen":
        if pair is None:
            raise ValidationError(
                f"{path.name}: a .scen file holds many start/goal pairs: "
                "choose one with pair=K (--pair K on the command line)"
            )
        chosen = read_scen_pair(path, pair)
        data = {
            "start": list(chosen.start),
            "target": list(chosen.goal),
            "map": chosen.map_path.name,
        }
        scenario = parse_scenario(
            data,
            origin=f"{path.name} pair {pair}",
            default_name=f"{path.stem}-{pair}",
            overrides=overrides,
            base_dir=path.parent,
            extra={"scen": path.name, "pair": pair, "octile_optimal": chosen.optimal_length},
        )
        return make_problem(scenario)
    if suffix in (".map", ".yaml", ".yml"):
        raster = read_map(path, unknown=overrides.pop("unknown", "blocked"))
        if "start" not in overrides or "target" not in overrides:
            rows, cols = raster.shape
            summary = (
                f"valid map ({cols} x {rows} cells of side {raster.resolution:g}, "
                f"{int(raster.occupied.sum())} blocked); a problem on it needs a start "
                "and a target (a .scen file with a pair, or a scenario TOML with map =)"
            )
            raise MapWithoutEndpoints(
                f"{path.name}: the map is valid ({cols} x {rows} cells, "
                f"{int(raster.occupied.sum())} blocked), but a map alone has no start and "
                "target: give start= and target= (world coordinates), use a .scen file with "
                'pair=, or a scenario TOML with map = "' + path.name + '" and start/target',
                summary,
            )
        scenario = parse_scenario(
            {}, origin=path.name, default_name=path.stem, overrides=overrides, raster=raster
        )
        scenario = _with_map_name(scenario, path.name)
        return make_problem(scenario)
    return None


def _with_map_name(scenario: Scenario, name: str) -> Scenario:
    return replace(scenario, map=name)


def scenario_files(path) -> list[Path]:
    """The other files read for the problem of ``path``: a scenario TOML's ``map`` (and a
    map_server map's image), a ``.scen`` file's maps, a map_server YAML's image.

    Lists what the file names, without validating it (reading the problem
    does that); an unreadable file or a name that is not a string lists nothing.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    try:
        if suffix == ".toml":
            data = read_toml(path)
            if not is_scenario_data(data):
                return []
            value = data.get("map")
            file = value.get("file") if isinstance(value, dict) else value
            if not isinstance(file, str) or not file:
                return []
            maps = [path.parent / file]
        elif suffix == ".scen":
            maps = scen_map_files(path)
        elif suffix in (".yaml", ".yml"):
            return [p for p in (map_image_file(path),) if p is not None]
        else:
            return []
    except ValidationError:
        return []
    out: list[Path] = []
    for map_path in maps:
        out.append(map_path)
        if map_path.suffix.lower() in (".yaml", ".yml") and map_path.is_file():
            try:
                image = map_image_file(map_path)
            except ValidationError:
                image = None
            if image is not None:
                out.append(image)
    return out
