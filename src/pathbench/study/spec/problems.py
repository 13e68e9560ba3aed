"""The ``problems`` section: registered problems, scenario files (``file =``) and the members
of a suite (``suite =``), each with its overrides and grids."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ...errors import UnknownNameError, ValidationError
from ._base import MAX_PROBLEM_BUILDS, Reasons, is_number, type_name
from .entries import Expander, entry_tables, known_entry
from .grids import toml_value
from .indicators import reference_point_problem
from .model import ProblemEntry

if TYPE_CHECKING:
    from ...registry import PluginEntry, Registry

__all__ = ["SUITE_KEYS", "member_bound_problem", "parse_problems", "suite_entries"]

SUITE_KEYS = ("suite", "classes", "encodings")


@dataclass(frozen=True)
class _ScenarioFile:
    given: str  # the path as the study gives it
    name: str  # ``<absolute path>@sha256:<digest>[@files:<digest>]``
    plugin: PluginEntry | None  # None without a registry

    @property
    def sha256(self) -> str:
        """The scenario file's own digest (the files it reads are pinned by the name)."""
        from ...registry import split_file_reference

        return split_file_reference(self.name)[1] or ""


def _scenario_file(
    table: dict[str, Any], registry: Registry | None, where: str, reasons: Reasons
) -> _ScenarioFile | None:
    """The scenario file a problem entry names with ``file``, or None after a reason.

    The path is relative to the study file; the name pins the file's content.
    """
    from ...registry import DIGEST_MARK, file_digest

    given = table["file"]
    if "name" in table:
        reasons.add(f"{where}.name", "give either name (a registered problem) or file, not both")
        return None
    if not isinstance(given, str) or not given:
        reasons.add(
            f"{where}.file",
            f"must be the path of a scenario file (relative to the study file), "
            f"got {type_name(given)} {given!r}",
        )
        return None
    source = Path(reasons.source)
    base = source.parent if source.is_file() else Path.cwd()
    path = (base / given).resolve()
    if not path.is_file():
        reasons.add(f"{where}.file", f"{given}: no such file (looked for {path})")
        return None
    try:
        if registry is not None:
            entry = registry.scenario_file_entry(path)
            return _ScenarioFile(given, entry.name, entry)
        return _ScenarioFile(given, f"{path}{DIGEST_MARK}{file_digest(path)}", None)
    except ValidationError as exc:
        for reason in exc.reasons:
            reasons.add(f"{where}.file", reason)
        return None


def _table_entries(
    label: str,
    table: dict[str, Any],
    registry: Registry | None,
    expander: Expander,
) -> list[ProblemEntry]:
    """The entries of one problem table: a registered problem or a scenario file, expanded."""
    reasons = expander.reasons
    where = f"problems.{label}"
    params = {k: v for k, v in table.items() if k not in ("name", "file", "hv_ref")}
    hv_ref = _own_reference_point(table, where, reasons)
    if "file" in table:
        scenario = _scenario_file(table, registry, where, reasons)
        if scenario is None:
            return []
        combinations = expander.expand(
            label, scenario.name, params, scenario.plugin, build_field="file"
        )
        return [
            ProblemEntry(
                c.label,
                scenario.name,
                c.params,
                label,
                c.grid,
                file=scenario.given,
                sha256=scenario.sha256,
                hv_ref=hv_ref,
            )
            for c in combinations
        ]
    name = table.get("name", label)
    if not isinstance(name, str):
        reasons.add(f"{where}.name", f"must be a string, got {type_name(name)}")
        return []
    if registry is not None and _looks_like_a_file(name, registry, reasons):
        reasons.add(
            f"{where}.name",
            f"{name!r} is not a registered problem; a scenario file is given with "
            f"file = {toml_value(name)}",
        )
        return []
    plugin = known_entry(registry, "problem", name, params, where, reasons)
    if registry is not None and plugin is None:
        return []
    combinations = expander.expand(label, name, params, plugin)
    return [
        ProblemEntry(c.label, name, c.params, label, c.grid, hv_ref=hv_ref) for c in combinations
    ]


def _looks_like_a_file(name: str, registry: Registry, reasons: Reasons) -> bool:
    """Whether ``name``, not a registered problem, is the path of a scenario file (the
    earlier spelling ``name = "<path>"``): a folder in it, a scenario file's suffix, or a
    file of that name next to the study."""
    if name in registry.names("problem"):
        return False
    path = Path(name)
    if "/" in name or "\\" in name or path.suffix.lower() in registry.scenario_suffixes():
        return True
    source = Path(reasons.source)
    return source.is_file() and (source.parent / path).is_file()


def _own_reference_point(
    table: dict[str, Any], where: str, reasons: Reasons
) -> tuple[float, ...] | None:
    """A problem table's own hypervolume reference point (``hv_ref = [L, D]``), or None.

    It replaces ``[indicators.hv] ref`` for that problem's runs, as a suite member's
    stored point does: on maps of different sizes one point for all would judge
    small maps on a scale set by the largest.
    """
    if "hv_ref" not in table:
        return None
    problem = reference_point_problem(table["hv_ref"])
    if problem is not None:
        reasons.add(f"{where}.hv_ref", problem)
        return None
    return tuple(float(v) for v in table["hv_ref"])


def _suite_selection(value: dict[str, Any], reasons: Reasons) -> dict[str, list[str]] | None:
    """``classes`` and ``encodings`` of a suite entry, or None after a reason."""
    chosen = {}
    for key in ("classes", "encodings"):
        given = value.get(key)
        if given is None:
            continue
        if not isinstance(given, list) or not given or not all(isinstance(v, str) for v in given):
            reasons.add(f"problems.{key}", f"must be a non-empty array of names, got {given!r}")
            return None
        chosen[key] = given
    return chosen


def member_bound_problem(member: dict[str, Any]) -> str:
    """Why a suite member's ``hv_upper`` cannot be a bound of the hypervolume ("" when it
    can, or when the member states none): it must be a finite number above 0."""
    value = member.get("hv_upper")
    if value is None:
        return ""
    if not is_number(value):
        return f"hv_upper must be a number, got {type_name(value)} {value!r}"
    if not math.isfinite(value) or value <= 0:
        return f"hv_upper must be a finite number above 0, got {value!r}"
    return ""


def _member_entry(name: str, member: dict[str, Any]) -> ProblemEntry:
    """A suite member as an entry: its scenario file pinned by content, its own reference
    point and its stored reference front. A member whose suite states ``hv_upper``, a proven
    upper bound of the hypervolume any feasible point set reaches at the member's ``hv_ref``,
    carries it in the reference configuration (the report checks every run against it)."""
    from ...registry import DIGEST_MARK, file_digest

    scenario = Path(member["scenario"])
    digest = file_digest(scenario)
    front = Path(member["front"])
    reference = {
        "provider": "suite",
        "suite": name,
        "id": member["id"],
        "member": member["label"],
        "front": f"{front.parent.name}/{front.name}",
        "sha256": file_digest(front),
    }
    if "provider" in member:  # who computed the stored front, when the suite says
        reference["algorithm"] = member["provider"]
    if member.get("hv_upper") is not None:  # checked by member_bound_problem
        reference["hv_upper"] = float(member["hv_upper"])
    return ProblemEntry(
        member["label"],
        f"{scenario}{DIGEST_MARK}{digest}",
        dict(member["overrides"]),
        file=f"{name}:{scenario.parent.name}/{scenario.name}",
        sha256=digest,
        hv_ref=tuple(float(v) for v in member["hv_ref"]),
        reference=reference,
        problem_class=str(member.get("class", "")),
    )


def suite_entries(
    value: Any, registry: Registry | None, reasons: Reasons
) -> tuple[list[ProblemEntry], Any]:
    """The members of ``problems.suite`` (a suite's name) as entries, and the other problems.

    ``classes`` and ``encodings`` (arrays of names) select members. Each
    member is its scenario file pinned by content (like ``file =``), with its
    own hypervolume reference point and its stored reference front.
    """
    if not isinstance(value, dict) or not isinstance(value.get("suite"), str):
        if isinstance(value, dict) and "suite" in value and not isinstance(value["suite"], dict):
            reasons.add(
                "problems.suite",
                f"must be the name of a suite (pathbench list names them), "
                f"got {type_name(value['suite'])}",
            )
            return [], {k: v for k, v in value.items() if k not in SUITE_KEYS}
        return [], value
    from ...registry import get_registry

    rest = {k: v for k, v in value.items() if k not in SUITE_KEYS}
    name = value["suite"]
    chosen = _suite_selection(value, reasons)
    if chosen is None:
        return [], rest
    registry = registry if registry is not None else get_registry()
    try:
        members = registry.suite(name).members(
            chosen.get("classes"), chosen.get("encodings"), where=f"{reasons.source}: problems"
        )
    except UnknownNameError as exc:
        reasons.add("problems.suite", str(exc))
        return [], rest
    except ValidationError as exc:
        reasons.extend(exc.reasons)
        return [], rest
    if not members:
        reasons.add("problems", f"the selection from suite {name!r} holds no problem")
    bad = [(m.get("label", "?"), member_bound_problem(m)) for m in members]
    for label, problem in bad:
        if problem:
            reasons.add("problems.suite", f"suite {name!r}, member {label}: {problem}")
    if any(problem for _, problem in bad):
        return [], rest
    return [_member_entry(name, member) for member in members], rest


def objective_floor(problem: Any) -> tuple[float, float] | None:
    """What no feasible point of ``problem`` is below in both objectives, when the problem
    says (:class:`~pathbench.abilities.Floored`); None otherwise, or when what it says is
    not two finite numbers."""
    from ...abilities import Floored

    if not isinstance(problem, Floored):
        return None
    try:
        floor = tuple(float(v) for v in problem.objective_floor())
    except (TypeError, ValueError):
        return None
    return (floor[0], floor[1]) if len(floor) == 2 and all(map(math.isfinite, floor)) else None


def parse_problems(
    data: dict[str, Any],
    registry: Registry | None,
    reasons: Reasons,
    floors: dict[str, tuple[float, float]] | None = None,
) -> list[ProblemEntry]:
    """Every problem entry of the study: a suite's members, then the tables, grids expanded.

    ``floors``, when given, receives the :func:`objective_floor` of each problem built."""
    if "problems" not in data:
        reasons.add("problems", "is missing: a study needs at least one problem")
        return []
    value = data["problems"]
    members, rest = suite_entries(value, registry, reasons)
    problems = list(members)
    if not members or rest:
        expander = Expander("problem", reasons, max_builds=MAX_PROBLEM_BUILDS)
        if floors is not None:

            def record(label: str, problem: Any) -> None:
                floor = objective_floor(problem)
                if floor is not None:
                    floors[label] = floor

            expander.on_built = record
        for label, table in entry_tables(rest, "problem", reasons):
            problems.extend(_table_entries(label, table, registry, expander))
    if not problems and isinstance(rest, (dict, list)) and not rest and not members:
        if not (isinstance(value, dict) and "suite" in value):
            reasons.add("problems", "is empty: a study needs at least one problem")
    labels = [p.label for p in members]
    for entry in problems[len(members) :]:
        if entry.label in labels:
            reasons.add(
                f"problems.{entry.label}",
                f"label {entry.label!r} is also the label of a member of the suite",
            )
    return problems
