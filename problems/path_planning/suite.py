"""Versioned, frozen suites of path-planning instances: the loader of their data files.

A suite is a folder ``suites/<name>/`` of data files:

* ``suite.toml``: the suite's name, its rules, its reference-front providers per encoding
  (``[providers.<encoding>]``; pathbench-v1's are :data:`REFERENCE_PROVIDERS`), and one
  ``[[instances]]`` table per instance (``id``, ``class``, ``note``, ``scenario``, the
  hypervolume reference point ``hv_ref`` and, per encoding, the stored reference front
  or the statement that the encoding has no feasible path);
* ``instances/<id>.toml``: each instance as a scenario file (maps referenced by
  ``map =``, relative to the file); a later release may point at an earlier one's;
* ``fronts/<id>.<encoding>.json``: each reference front, with its provider, its
  parameters (and, for a best-known front, each point's source), the versions it was
  computed with, the reference point, its hypervolume, ``F`` and ``X``.

Released: ``pathbench-v1`` (22 instances in six classes; the lattice's fronts in the
paper's ``lines`` encoding, danger-sweep's in ``waypoints``), ``pathbench-v2`` (v1's
instances and lines fronts, best-known waypoints fronts) and ``pathbench-v3`` (v1's
instances, v2's waypoints fronts, best-known lines fronts). A released suite never
changes: the data files are what a study measures against, and ``tests/test_suite.py``
recomputes fronts and checks them. A better solver, a fixed model or new instances make
a new version beside it. The generators, best-known front builders, manifests and
thumbnails that wrote them are release tooling, in the repository's
``tools/path_suites/`` (one recipe per release), never imported at run time.
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pathbench.errors import UnknownNameError, ValidationError

from .loading import read_problem_file

__all__ = [
    "SUITES_DIR",
    "ENCODINGS",
    "CLASSES",
    "Instance",
    "Suite",
    "available_suites",
    "load_suite",
    "hv_reference",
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
#: A clause of the released map instances' notes, and what it says where the paper's
#: encoding has a stored front.
_CANNOT_EXPRESS = "walls force turning back; the paper's encoding cannot express the path"
_EXPRESSES_SOME = (
    "the paper's encoding (paths that never turn back) is feasible, its shortest path "
    "longer than the waypoints'"
)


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
        """The instance's problem in ``encoding``."""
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

    def listed_note(self, member: dict[str, Any]) -> str:
        """A member's note as ``pathbench list --suite`` shows it.

        The released notes of the map instances say the paper's encoding cannot express
        the path, also where that encoding has a stored front; the data files never
        change (nor do the members, which studies hash), so the listing corrects it.
        """
        note = str(member.get("note", ""))
        instance = next((i for i in self.instances if i.id == member.get("id")), None)
        if instance is None or instance.fronts.get("lines") is None:
            return note
        return note.replace(_CANNOT_EXPRESS, _EXPRESSES_SOME)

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
