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

Released: ``pathbench-v1`` (22 instances in six classes; the lattice's fronts in
``lines``, danger-sweep's in ``waypoints``), ``pathbench-v2`` (v1's instances and lines
fronts, best-known waypoints fronts) and ``pathbench-v3`` (v1's instances, v2's waypoints
fronts, best-known lines fronts). A released suite never changes (``tests/test_suite.py``
recomputes fronts and checks them); a better solver, a fixed model or new instances make
a new version. The generators, front builders, manifests, thumbnails and the rule of the
reference points (``hv_reference``) are release tooling, in ``tools/path_suites/`` (one
recipe per release), never imported at run time.

``pathbench-v4`` keeps v3's instances and reference points, unites each v3 front with
today's danger-sweep where that adds hypervolume, and certifies every front: its file and
its ``[[instances]]`` entry carry ``hv``, ``hv_upper`` (an upper bound of the hypervolume
any set of feasible paths reaches at ``hv_ref``, docs/certificate.md) and the certified
``gap = 1 - hv / hv_upper``; :meth:`Suite.members` passes ``hv_upper`` and ``gap`` on, and
the member's note ends with the instance's gaps (the suite listing prints it).

Every file a release reads is checked against the SHA-256 its release records
(``suites/digests.json``, see :mod:`.suite_files`) each time it is read.
"""

from __future__ import annotations

import json
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pathbench.errors import UnknownNameError, ValidationError

from .loading import read_problem_file
from .suite_files import DIGESTS_FILE, SuiteFileError, _checked_bytes, _recorded, read_digests

__all__ = [
    "SUITES_DIR",
    "ENCODINGS",
    "CLASSES",
    "DIGESTS_FILE",
    "Instance",
    "Suite",
    "SuiteFileError",
    "available_suites",
    "load_suite",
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
    #: encoding -> the certified upper bound of the hypervolume at ``hv_ref`` (v4 on).
    hv_upper: dict[str, float] = field(default_factory=dict)
    #: encoding -> the certified gap ``1 - hv / hv_upper`` of the stored front (v4 on).
    gaps: dict[str, float] = field(default_factory=dict)
    #: The release's record of its files' digests, and the suites folder it is relative to.
    digests: Mapping[str, str] = field(default_factory=dict, repr=False, compare=False)
    root: Path = SUITES_DIR

    def _read(self, path: Path) -> bytes:
        return _checked_bytes(path, self.digests, self.root, self.suite)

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

    def gap_note(self) -> str:
        """The certified gaps of the instance's fronts as a phrase, or "" without any."""
        gaps = [f"{e} {100 * self.gaps[e]:.3f} %" for e in self.encodings if e in self.gaps]
        return "certified gap " + ", ".join(gaps) if gaps else ""

    def load_problem(self, encoding: str):
        """The instance's problem in ``encoding``, its scenario and map checked first."""
        data = self._read(self.scenario)
        table = tomllib.loads(data.decode("utf-8"))
        if isinstance(table.get("map"), str):
            self._read(self.scenario.parent / table["map"])
        return read_problem_file(self.scenario, **self.problem_overrides(encoding))

    def reference(self, encoding: str) -> dict[str, Any]:
        """The stored reference front of ``encoding``: the JSON data, ``F`` and ``X`` as arrays."""
        path = self.fronts.get(encoding)
        if path is None:
            raise ValidationError(
                f"{self.id}: no reference front for encoding {encoding!r}"
                + (f" ({self.excluded[encoding]})" if encoding in self.excluded else "")
            )
        data = json.loads(self._read(path).decode("utf-8"))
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
        reference is the stored front (``front``), never recomputed. A certified
        suite's members also carry ``hv_upper`` and ``gap``, and their note ends
        with the instance's gaps.
        """
        out = []
        for instance, encoding in self.select(classes, encodings, where=where):
            member = {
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
            if encoding in instance.hv_upper:
                member["note"] = f"{instance.note}; {instance.gap_note()}"
                member["hv_upper"] = instance.hv_upper[encoding]
                member["gap"] = instance.gaps[encoding]
            out.append(member)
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


def available_suites(root: Path = SUITES_DIR) -> list[str]:
    return sorted(p.name for p in Path(root).glob("*") if (p / "suite.toml").is_file())


def load_suite(name: str, root: Path = SUITES_DIR) -> Suite:
    """The suite called ``name`` (e.g. ``"pathbench-v1"``), read from its data files in the
    suites folder ``root``, each checked against the digests its release records."""
    root = Path(root)
    known = available_suites(root)
    if name not in known:
        raise UnknownNameError("suite", name, known)
    folder = root / name
    digests = read_digests(root).get(name)
    if not isinstance(digests, dict):
        raise SuiteFileError(
            f"{folder}: suite {name} has no digests recorded in {root / DIGESTS_FILE}"
        )
    manifest = _checked_bytes(folder / "suite.toml", digests, root, name)
    for key in digests:  # every file of the release: scenarios, maps, fronts
        _checked_bytes(root / key, digests, root, name)
    data = tomllib.loads(manifest.decode("utf-8"))
    instances = []
    for item in data["instances"]:
        fronts, excluded = {}, {}
        hv_upper, gaps = {}, {}
        for encoding in ENCODINGS:
            table = item.get(encoding, {})
            if "front" in table:
                fronts[encoding] = folder / table["front"]
                _recorded(fronts[encoding], digests, root, name)  # checked above
                if "hv_upper" in table:
                    hv_upper[encoding] = float(table["hv_upper"])
                    gaps[encoding] = float(table["gap"])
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
                hv_upper=hv_upper,
                gaps=gaps,
                digests=digests,
                root=root,
            )
        )
        _recorded(instances[-1].scenario, digests, root, name)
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
