"""The validated study: its entries, its normalised form and its configuration hash."""

from __future__ import annotations

import copy
import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from ...algorithm import Budget

__all__ = ["ProblemEntry", "AlgorithmEntry", "StudySpec", "UNHASHED"]

#: Fields that do not change what a finished run holds: a study may grow its
#: runs, change its timeout, its reference front or its report's baseline,
#: and still resume.
UNHASHED = ("runs", "timeout", "description", "reference_front", "baseline", "claims")


@dataclass(frozen=True)
class ProblemEntry:
    """A problem of a study: its label, its registry name and its overrides.

    An entry expanded from a grid has ``group`` (the label in the file) and
    ``grid`` (the values of its varied overrides, in file order); otherwise
    ``group`` is the label and ``grid`` is empty.
    """

    label: str
    name: str
    overrides: dict[str, Any] = field(default_factory=dict)
    group: str = ""
    grid: dict[str, Any] = field(default_factory=dict)
    #: A scenario file's path as the study gives it, and its content's SHA-256
    #: digest ("" for a registered problem); ``name`` then pins the file's content.
    file: str = ""
    sha256: str = ""
    #: A suite member's own hypervolume reference point (None: the study's).
    hv_ref: tuple[float, ...] | None = None
    #: A suite member's stored reference front: the provider configuration,
    #: with the front file's path and SHA-256 (None: the study's reference_front),
    #: and ``hv_upper``, a proven upper bound of the hypervolume any feasible point
    #: set can reach at ``hv_ref``, when the problem's provider states one.
    reference: dict[str, Any] | None = None
    #: A suite member's class (``traps``), which the report groups by ("": none).
    problem_class: str = ""

    def __post_init__(self) -> None:
        if not self.group:
            object.__setattr__(self, "group", self.label)


@dataclass(frozen=True)
class AlgorithmEntry:
    """An algorithm of a study: label, registry name, parameters and budget (None: its default).

    ``group`` and ``grid`` as for :class:`ProblemEntry`; ``timeout`` is the entry's own
    limit in seconds per run (None: the study's).
    """

    label: str
    name: str
    params: dict[str, Any] = field(default_factory=dict)
    budget: Budget | None = None
    group: str = ""
    grid: dict[str, Any] = field(default_factory=dict)
    timeout: float | None = None

    def __post_init__(self) -> None:
        if not self.group:
            object.__setattr__(self, "group", self.label)


def _file_fields(entry: ProblemEntry) -> dict[str, Any]:
    out: dict[str, Any] = {"file": entry.file, "sha256": entry.sha256} if entry.file else {}
    if entry.file:
        from ...registry import split_file_reference

        files = split_file_reference(entry.name)[2]
        if files is not None:  # the files the scenario reads (a map): in the hash too
            out["files_sha256"] = files
    if entry.hv_ref is not None:
        out["hv_ref"] = list(entry.hv_ref)
    if entry.reference is not None:
        out["reference"] = entry.reference
    if entry.problem_class:
        out["problem_class"] = entry.problem_class
    return out


def _grid_fields(entry: ProblemEntry | AlgorithmEntry) -> dict[str, Any]:
    # Left out of entries without a grid, so that the hash of a plain study stays as it was.
    return {"group": entry.group, "grid": entry.grid} if entry.grid else {}


@dataclass(frozen=True)
class StudySpec:
    """A validated study."""

    name: str
    problems: list[ProblemEntry]
    algorithms: list[AlgorithmEntry]
    runs: int
    seed: int
    indicators: dict[str, dict[str, Any]]
    timeout: float | None = None
    description: str = ""
    #: None, or ``{"provider": "lattice", "levels": 201}`` / ``{"provider": "union"}``.
    reference_front: dict[str, Any] | None = None
    #: The algorithm label the report tests the others against (None: the first).
    baseline: str | None = None
    #: The claims the report's sensitivity view tests: (subject, rival) algorithm groups,
    #: each read as "subject beats rival" (none by default).
    claims: tuple[tuple[str, str], ...] = ()
    source: str = ""

    @property
    def hv_ref(self) -> tuple[float, ...]:
        """The study's hypervolume reference point (``[indicators.hv] ref``)."""
        return tuple(float(v) for v in self.indicators["hv"]["ref"])

    def timeout_of(self, label: str) -> float | None:
        """The timeout of algorithm ``label``: the entry's own, else the study's."""
        for entry in self.algorithms:
            if entry.label == label and entry.timeout is not None:
                return entry.timeout
        return self.timeout

    def hv_ref_of(self, label: str) -> tuple[float, ...]:
        """The reference point of problem ``label``: a suite member's own, else the study's."""
        for entry in self.problems:
            if entry.label == label and entry.hv_ref is not None:
                return tuple(float(v) for v in entry.hv_ref)
        return self.hv_ref

    def reference_of(self, label: str) -> dict[str, Any] | None:
        """The reference-front configuration of problem ``label``: a suite member's stored
        front, else the study's ``reference_front``."""
        for entry in self.problems:
            if entry.label == label and entry.reference is not None:
                return entry.reference
        if self.reference_front is not None and self.reference_front["provider"] == "suite":
            return None  # the suite's marker: only its members have a reference
        return self.reference_front

    def normalised(self) -> dict[str, Any]:
        """Plain data with every default made explicit (JSON-serialisable)."""
        return {
            "name": self.name,
            "description": self.description,
            "runs": self.runs,
            "seed": self.seed,
            "timeout": self.timeout,
            "problems": {
                p.label: {
                    "name": p.name,
                    "overrides": p.overrides,
                    **_grid_fields(p),
                    **_file_fields(p),
                }
                for p in self.problems
            },
            "algorithms": {
                a.label: {
                    "name": a.name,
                    "params": a.params,
                    "budget": a.budget.as_dict() if a.budget is not None else None,
                    **_grid_fields(a),
                    # Left out when not given, as the grid fields are.
                    **({"timeout": a.timeout} if a.timeout is not None else {}),
                }
                for a in self.algorithms
            },
            "indicators": self.indicators,
            "reference_front": self.reference_front,
            "baseline": self.baseline,
            "claims": [list(pair) for pair in self.claims],
        }

    def config_hash(self) -> str:
        """A hash of everything that decides what a finished run holds.

        It is computed from :meth:`normalised` (values, not the file's text), so
        two spellings of the same study have the same hash.
        """
        data = {k: v for k, v in self.normalised().items() if k not in UNHASHED}
        for problem in data["problems"].values():
            if problem.get("file"):  # the content decides, not where the file lies
                del problem["name"]
            problem.pop("problem_class", None)  # a label for the report, not what a run holds
            if "hv_upper" in problem.get("reference", {}):  # a bound the report checks runs
                # against, not what a run holds (and a store written before it resumes)
                problem["reference"] = {
                    k: v for k, v in problem["reference"].items() if k != "hv_upper"
                }
        for algorithm in data["algorithms"].values():
            algorithm.pop("timeout", None)  # as the study's: a limit, not what a run holds
        text = json.dumps(data, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    @classmethod
    def from_normalised(cls, data: Mapping[str, Any], *, source: str = "") -> StudySpec:
        """The spec that :meth:`normalised` wrote (no registry check: it was validated then)."""
        return cls(
            name=data["name"],
            description=data.get("description", ""),
            runs=int(data["runs"]),
            seed=int(data["seed"]),
            timeout=data.get("timeout"),
            problems=[
                ProblemEntry(
                    label,
                    p["name"],
                    dict(p["overrides"]),
                    p.get("group", ""),
                    dict(p.get("grid", {})),
                    p.get("file", ""),
                    p.get("sha256", ""),
                    tuple(p["hv_ref"]) if p.get("hv_ref") is not None else None,
                    copy.deepcopy(p.get("reference")),
                    p.get("problem_class", ""),
                )
                for label, p in data["problems"].items()
            ],
            algorithms=[
                AlgorithmEntry(
                    label,
                    a["name"],
                    dict(a["params"]),
                    Budget.from_dict(a["budget"]) if a["budget"] else None,
                    a.get("group", ""),
                    dict(a.get("grid", {})),
                    a.get("timeout"),
                )
                for label, a in data["algorithms"].items()
            ],
            indicators=copy.deepcopy(dict(data["indicators"])),
            reference_front=copy.deepcopy(data.get("reference_front")),
            baseline=data.get("baseline"),
            claims=tuple((str(pair[0]), str(pair[1])) for pair in data.get("claims", [])),
            source=source,
        )
