"""The frozen suites of the family (``cmop-v1``), read from their data files.

A suite is a folder ``suites/<name>/``: ``suite.toml`` (its name, rules and
one ``[[problems]]`` table per member: ``name``, ``class``, ``note``, the
problem file, the hypervolume reference point ``hv_ref`` and the front
file), ``problems/<name>.toml`` (each member as a problem file, see
:func:`read_problem_file`) and ``fronts/<name>.json`` (each reference front
with its provenance, ``F`` and ``X``). A released suite never changes;
``tools/cmop/`` holds the generator that wrote it.
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pathbench.errors import UnknownNameError, ValidationError

from .problems import CMOP, PROBLEMS

__all__ = [
    "ENCODING",
    "SUITES_DIR",
    "Member",
    "Suite",
    "available_suites",
    "load_suite",
    "read_problem_file",
]

SUITES_DIR = Path(__file__).resolve().parent / "suites"
#: The one encoding of every member: the decision vector as the problem defines it.
ENCODING = "real"


@dataclass(frozen=True)
class Member:
    """One problem of a suite: its name, class, note, problem file and reference."""

    suite: str
    name: str
    cls: str
    note: str
    scenario: Path
    hv_ref: tuple[float, float]
    front: Path
    provider: str

    @property
    def id(self) -> str:
        return f"{self.suite}/{self.name}"

    def reference(self) -> dict[str, Any]:
        """The stored reference front: the JSON data, ``F`` and ``X`` as arrays."""
        data = json.loads(self.front.read_text(encoding="utf-8"))
        data["F"] = np.asarray(data["F"], dtype=np.float64).reshape(-1, 2)
        data["X"] = np.asarray(data["X"], dtype=np.float64).reshape(data["F"].shape[0], -1)
        return data


@dataclass(frozen=True)
class Suite:
    name: str
    description: str
    rules: dict[str, str]
    problems: tuple[Member, ...]

    @property
    def classes(self) -> list[str]:
        return sorted({m.cls for m in self.problems})

    def members(self, classes=None, encodings=None, *, where: str = "") -> list[dict[str, Any]]:
        """One mapping per chosen member: what a study needs to run and judge it."""
        prefix = f"{where}: " if where else ""
        reasons = [
            f"{prefix}{UnknownNameError(f'suite {what}', item, known)}"
            for value, known, what in (
                (classes, self.classes, "class"),
                (encodings, [ENCODING], "encoding"),
            )
            for item in value or ()
            if item not in known
        ]
        if reasons:
            raise ValidationError(reasons)
        return [
            {
                "label": m.name,
                "id": m.id,
                "class": m.cls,
                "note": m.note,
                "encoding": ENCODING,
                "scenario": m.scenario,
                "overrides": {},
                "hv_ref": list(m.hv_ref),
                "front": m.front,
                "provider": m.provider,
            }
            for m in self.problems
            if not classes or m.cls in classes
        ]

    def excluded(self) -> list[str]:
        return []


def available_suites() -> list[str]:
    return sorted(p.name for p in SUITES_DIR.glob("*") if (p / "suite.toml").is_file())


def load_suite(name: str) -> Suite:
    """The suite called ``name`` (``"cmop-v1"``), read from its data files."""
    known = available_suites()
    if name not in known:
        raise UnknownNameError("suite", name, known)
    folder = SUITES_DIR / name
    data = tomllib.loads((folder / "suite.toml").read_text(encoding="utf-8"))
    members = tuple(
        Member(
            suite=name,
            name=item["name"],
            cls=item["class"],
            note=item["note"],
            scenario=folder / item["problem"],
            hv_ref=(float(item["hv_ref"][0]), float(item["hv_ref"][1])),
            front=folder / item["front"],
            provider=item["provider"],
        )
        for item in data["problems"]
    )
    return Suite(name, data.get("description", ""), dict(data.get("rules", {})), members)


def read_problem_file(path, **overrides) -> CMOP | None:
    """The problem of a TOML file with a ``[cmop]`` table (``problem = "bnh"``), or None for
    any other file. The problems have a fixed size: overrides are refused."""
    path = Path(path)
    if path.suffix.lower() != ".toml":
        return None
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError, RecursionError):
        return None  # not this reader's to explain: the other readers say what is wrong
    table = data.get("cmop")
    if not isinstance(table, dict):
        return None
    name = table.get("problem")
    if name not in PROBLEMS:
        raise ValidationError(
            str(UnknownNameError("cmop problem", str(name), sorted(PROBLEMS), where=path.name))
        )
    extra = sorted(set(table) - {"problem"}) + sorted(overrides)
    if extra:
        raise ValidationError(
            f"{path.name}: a cmop problem has a fixed size and takes no options "
            f"({', '.join(extra)})"
        )
    return PROBLEMS[name]()
