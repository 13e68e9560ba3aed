"""Study files: TOML in, a validated :class:`StudySpec` out.

A study file names the problems (each under a label, with overrides), the
algorithms (each under a label, with parameters and an optional budget), the
number of runs, the base seed, the budget and the indicators::

    name = "paper"
    runs = 30
    seed = 2011
    budget = { generations = 300 }   # optional; per algorithm below wins
    timeout = 600                    # optional, seconds per run

    [problems.paper-exp1]            # a bare label is its own registry name
    [problems.exp1-fine]
    name = "paper-exp1"              # the registry name when the label differs
    lines = 19                       # every other key is an override

    [algorithms.nsga2]
    budget = { evaluations = 15000 }
    pop_size = 50                    # every key but name and budget is a parameter

    [indicators.hv]
    ref = [200.0, 2.0]

    reference_front = "lattice"      # optional: "lattice" or "union", or a table
                                     # { provider = "lattice", levels = 201 }

``reference_front`` names where the reference front of each problem comes
from (see :mod:`pathbench.study.references`): the exact front of the
problem's lattice (the ``lattice`` algorithm, ``levels`` ordinates per line)
or the non-dominated union of every successful run's final front. It does
not change what a run holds, so it is outside the configuration hash: a
changed reference is recomputed without running anything again.

Parameter grids: a problem or algorithm entry may give a list of values for
a parameter; the entry then stands for the Cartesian product of its lists,
one entry per combination, labelled ``<label>[k=v,k2=v2]`` with the varied
keys in file order (``mpso[vmax=0.05]``, ``exp1[lines=19,rows=200]``)::

    [algorithms.mpso]
    vmax = [0.02, 0.05, 0.1]         # three entries: mpso[vmax=0.02], ...

A list is a grid when it is one level deeper than the parameter's own
values. A parameter's own depth is that of its default (the default in the
plugin's signature, else, for a problem, its value in the default
problem's ``parameters``); without either it is a scalar. So
``y_bounds = [-50, 50]`` is one value (the path problem's ``y_bounds`` is a
list) while ``y_bounds = [[-50, 50], [-60, 60]]`` is a grid of two, and
``lines = [4, 9]`` is a grid. Every combination is validated, each reason
naming its expanded label. Each expanded entry keeps its ``group`` (the
label before expansion) and its ``grid`` (the varied values); seeds follow
the expanded labels.

An algorithm entry with ``init = "seeded"`` (a warm start, see
:mod:`pathbench.warmstart`) always shows it in its label, grid or not:
``[algorithms.fast]`` with ``init = "seeded"`` is ``fast[init=seeded]``.

Scenario files: a problem entry may name a file instead of a registered
problem, relative to the study file, with overrides as for a registered
scenario::

    [problems.world]
    file = "maps/world.toml"
    lines = 11

The configuration hash covers the file's content (its SHA-256 digest), not
its absolute path: an edited scenario is a changed study, refused on resume
with the diff, and every worker rebuilds the problem only from that content
(the entry's name is the file's absolute path with ``@sha256:<digest>``, see
:meth:`pathbench.registry.Registry.scenario_file_entry`).

``problems`` and ``algorithms`` may also be arrays of names. The top-level
settings may instead sit in a ``[study]`` table. Every problem found is
reported at once in one :class:`~pathbench.errors.ValidationError`, each
reason naming the file and the field.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..algorithm import Budget
from ..errors import UnknownNameError, ValidationError, check_known_keys, closest
from ..warmstart import WARM, is_warm
from .providers import PROVIDERS

__all__ = [
    "ProblemEntry",
    "AlgorithmEntry",
    "StudySpec",
    "load_study",
    "parse_study",
    "is_study_file",
    "spec_diff",
]

TOP_LEVEL_KEYS = (
    "name",
    "description",
    "runs",
    "seed",
    "budget",
    "timeout",
    "problems",
    "algorithms",
    "indicators",
    "reference_front",
    "baseline",
    "claims",
)
SETTINGS_KEYS = (
    "name",
    "description",
    "runs",
    "seed",
    "budget",
    "timeout",
    "reference_front",
    "baseline",
    "claims",
)
BUDGET_KEYS = ("generations", "evaluations")
#: Indicators a study may configure, with their parameters. Spacing and the
#: front size are always recorded; the hypervolume needs its reference point.
INDICATORS = {"hv": ("ref",), "spacing": ()}
#: Providers of reference fronts by name (see :mod:`pathbench.study.providers`).
REFERENCE_PROVIDERS = PROVIDERS
#: Fields that do not change what a finished run holds: a study may grow its
#: runs, change its timeout, its reference front or its report's baseline,
#: and still resume.
UNHASHED = ("runs", "timeout", "description", "reference_front", "baseline", "claims")
#: Limits on what a small file may ask for, far beyond any study we know of,
#: refused before anything is allocated: runs per entry, combinations of one
#: grid, runs of the whole study (problems x algorithms x runs). Integers
#: must fit 64 bits (the store's integers).
MAX_RUNS = 10_000
MAX_GRID = 10_000
MAX_JOBS = 200_000
INT64 = (-(2**63), 2**63 - 1)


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
    #: with the front file's path and SHA-256 (None: the study's reference_front).
    reference: dict[str, Any] | None = None
    #: A suite member's class (``traps``), which the report groups by ("": none).
    problem_class: str = ""

    def __post_init__(self):
        if not self.group:
            object.__setattr__(self, "group", self.label)


def _file_fields(entry: ProblemEntry) -> dict[str, Any]:
    out = {"file": entry.file, "sha256": entry.sha256} if entry.file else {}
    if entry.hv_ref is not None:
        out["hv_ref"] = list(entry.hv_ref)
    if entry.reference is not None:
        out["reference"] = entry.reference
    if entry.problem_class:
        out["problem_class"] = entry.problem_class
    return out


@dataclass(frozen=True)
class AlgorithmEntry:
    """An algorithm of a study: label, registry name, parameters and budget (None: its default).

    ``group`` and ``grid`` as for :class:`ProblemEntry`.
    """

    label: str
    name: str
    params: dict[str, Any] = field(default_factory=dict)
    budget: Budget | None = None
    group: str = ""
    grid: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        if not self.group:
            object.__setattr__(self, "group", self.label)


def _grid_fields(entry) -> dict[str, Any]:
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
                }
                for a in self.algorithms
            },
            "indicators": self.indicators,
            "reference_front": self.reference_front,
            "baseline": self.baseline,
            "claims": [list(pair) for pair in self.claims],
        }

    def config_hash(self) -> str:
        """A hash of everything that decides what a finished run holds."""
        data = {k: v for k, v in self.normalised().items() if k not in UNHASHED}
        for problem in data["problems"].values():
            if problem.get("file"):  # the content decides, not where the file lies
                del problem["name"]
            problem.pop("problem_class", None)  # a label for the report, not what a run holds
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
                    Budget(**a["budget"]) if a["budget"] else None,
                    a.get("group", ""),
                    dict(a.get("grid", {})),
                )
                for label, a in data["algorithms"].items()
            ],
            indicators=copy.deepcopy(dict(data["indicators"])),
            reference_front=copy.deepcopy(data.get("reference_front")),
            baseline=data.get("baseline"),
            claims=tuple(tuple(pair) for pair in data.get("claims", [])),
            source=source,
        )


# -- reading ----------------------------------------------------------------


def _read_toml(path: Path) -> dict:
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ValidationError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise ValidationError(f"{path}: is a folder, not a study file") from None
    except OSError as exc:
        raise ValidationError(f"{path}: cannot be read: {exc.strerror or exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValidationError(f"{path}: not valid TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise ValidationError(
            f"{path}: not a text file in UTF-8 (byte {exc.start} cannot be decoded); "
            "a study file is TOML text"
        ) from None
    except RecursionError:
        raise ValidationError(f"{path}: arrays or tables are nested too deeply to read") from None


def is_study_file(path: str | Path) -> bool:
    """True when ``path`` is a TOML file with a top-level ``algorithms`` or ``[study]``."""
    try:
        data = _read_toml(Path(path))
    except (ValidationError, OSError):
        return False
    return isinstance(data.get("algorithms"), (dict, list)) or isinstance(data.get("study"), dict)


def load_study(
    path: str | Path, registry=None, *, workspace: str | Path | None = None
) -> StudySpec:
    """Read and validate a study file.

    Names and parameters are checked against ``registry``; when it is None,
    the registry of ``workspace`` (or of the workspace found from the current
    folder, then from the study file's folder) is used.
    """
    path = Path(path)
    data = _read_toml(path)
    if registry is None:
        registry = default_registry(path, workspace)
    return parse_study(data, source=str(path), registry=registry)


def default_registry(study_path: Path | None = None, workspace: str | Path | None = None):
    """The registry of the explicit workspace, else of the one found from the cwd or the file."""
    from ..registry import get_registry

    return get_registry(resolve_workspace(study_path, workspace))


def resolve_workspace(study_path: Path | None, workspace: str | Path | None) -> Path | None:
    """The workspace root.

    Explicit, else ``$PATHBENCH_WORKSPACE`` or the cwd upward, else upward from the file.
    """
    from ..registry import find_workspace

    if workspace is not None:
        return Path(workspace).resolve()
    root = find_workspace()
    if root is None and study_path is not None:
        root = find_workspace(Path(study_path).resolve().parent)
    return root


def _is_int(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _type_name(value) -> str:
    return {dict: "table", list: "array", str: "string", bool: "boolean"}.get(
        type(value), type(value).__name__
    )


class _Reasons(list):
    def __init__(self, source: str):
        super().__init__()
        self.source = source

    def add(self, where: str, message: str) -> None:
        self.append(f"{self.source}: {where}: {message}" if where else f"{self.source}: {message}")


def _parse_budget(value, where: str, reasons: _Reasons) -> Budget | None:
    if not isinstance(value, dict):
        reasons.add(
            where, f"must be a table such as {{ generations = 300 }}, got {_type_name(value)}"
        )
        return None
    for message in check_known_keys(value, BUDGET_KEYS, what="budget key", where=where):
        reasons.append(f"{reasons.source}: {message}")
    given = [k for k in BUDGET_KEYS if k in value]
    if len(given) != 1:
        reasons.add(where, "needs exactly one of generations or evaluations")
        return None
    (kind,) = given
    count = value[kind]
    if not _is_int(count) or count < 1:
        reasons.add(f"{where}.{kind}", f"must be a positive integer, got {count!r}")
        return None
    return Budget(**{kind: count})


def _entries(value, kind: str, reasons: _Reasons) -> list[tuple[str, dict]]:
    """(label, table) pairs from a table of tables or an array of names."""
    plural = f"{kind}s"
    if isinstance(value, dict):
        pairs = []
        for label, table in value.items():
            if not isinstance(table, dict):
                reasons.add(f"{plural}.{label}", f"must be a table, got {_type_name(table)}")
                continue
            pairs.append((label, table))
        return pairs
    if isinstance(value, list):
        pairs, seen = [], set()
        for i, item in enumerate(value):
            if not isinstance(item, str):
                reasons.add(f"{plural}[{i}]", f"must be a {kind} name, got {_type_name(item)}")
            elif item in seen:
                reasons.add(f"{plural}[{i}]", f"label {item!r} appears twice")
            else:
                seen.add(item)
                pairs.append((item, {}))
        return pairs
    reasons.add(
        plural, f"must be a table of {plural} or an array of names, got {_type_name(value)}"
    )
    return []


def _known_entry(registry, kind: str, name: str, params: dict, where: str, reasons: _Reasons):
    """The registry entry of ``name`` when it and every parameter name are known, else None."""
    if registry is None:
        return None
    try:
        entry = registry.entry(kind, name)
    except UnknownNameError as exc:
        reasons.add(f"{where}.name", str(exc))
        return None
    known = entry.parameter_names()
    if known is not None:
        unknown = [k for k in params if k not in known]
        for key in unknown:
            hint = closest(key, known)
            hint = f"; did you mean {hint!r}?" if hint else ""
            listed = ", ".join(known) or "none"
            reasons.add(
                f"{where}.{key}", f"unknown parameter of {kind} {name!r}{hint} (known: {listed})"
            )
        if unknown:
            return None
    return entry


def _scenario_file(table: dict, registry, where: str, reasons: _Reasons):
    """``(given, path, name, entry)`` of a problem entry's ``file``, or None after a reason.

    ``name`` pins the file's content (``<absolute path>@sha256:<digest>``);
    ``entry`` is None without a registry. The path is relative to the study file.
    """
    from ..registry import DIGEST_MARK, file_digest

    given = table["file"]
    if "name" in table:
        reasons.add(f"{where}.name", "give either name (a registered problem) or file, not both")
        return None
    if not isinstance(given, str) or not given:
        reasons.add(
            f"{where}.file",
            f"must be the path of a scenario file (relative to the study file), "
            f"got {_type_name(given)} {given!r}",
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
            return given, path, entry.name, entry
        return given, path, f"{path}{DIGEST_MARK}{file_digest(path)}", None
    except ValidationError as exc:
        for reason in exc.reasons:
            reasons.add(f"{where}.file", reason)
        return None


def _check_build(entry, kind: str, name: str, params: dict, where: str, reasons: _Reasons) -> None:
    """Whatever the plugin's own checks refuse in ``params``, as reasons at ``where``."""
    try:
        entry.build(**params)
    except ValidationError as exc:
        for reason in exc.reasons:
            reasons.add(where, reason)
    except Exception as exc:  # a plugin's own refusal, reported as a reason
        reasons.add(where, f"{kind} {name!r} cannot be built: {type(exc).__name__}: {exc}")


# -- grids --------------------------------------------------------------------


def _depth(value) -> int:
    """Nesting depth of lists: 0 for a scalar, 1 for ``[1, 2]``, 2 for ``[[1, 2]]``."""
    if isinstance(value, (list, tuple)):
        return 1 + max((_depth(v) for v in value), default=0)
    return 0


class _Depths:
    """The own depth of each parameter of a plugin, from its defaults (see the module doc)."""

    def __init__(self):
        self._defaults: dict[tuple[str, str], dict[str, Any]] = {}

    def of(self, entry, key: str) -> int:
        if entry is None:
            return 0
        cache_key = (entry.kind, entry.name)
        if cache_key not in self._defaults:
            self._defaults[cache_key] = self._read_defaults(entry)
        return _depth(self._defaults[cache_key].get(key))

    @staticmethod
    def _read_defaults(entry) -> dict[str, Any]:
        import inspect

        defaults: dict[str, Any] = {}
        try:
            signature = inspect.signature(entry.factory)
        except (TypeError, ValueError):
            signature = None
        if signature is not None:
            for name, param in signature.parameters.items():
                if param.default is not param.empty and param.default is not None:
                    defaults[name] = param.default
        if entry.kind == "problem":
            try:
                built = entry.build()
            except Exception:  # a problem without a default instance: signature only
                built = None
            parameters = getattr(built, "parameters", None)
            if isinstance(parameters, Mapping):
                for name, value in parameters.items():
                    defaults.setdefault(name, value)
        return defaults


def format_value(value) -> str:
    """A parameter value as it appears in an expanded label (TOML-like, no spaces)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(format_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ",".join(f"{k}={format_value(v)}" for k, v in value.items()) + "}"
    return str(value)


def grid_label(label: str, grid: Mapping[str, Any]) -> str:
    """``label[k=v,k2=v2]``, or ``label`` for an empty grid."""
    if not grid:
        return label
    return f"{label}[" + ",".join(f"{k}={format_value(v)}" for k, v in grid.items()) + "]"


def _expand(
    label: str, params: dict, entry, depths: _Depths, where: str, reasons: _Reasons
) -> list[tuple[str, dict, dict]]:
    """``(label, grid, params)`` per combination of the grids among ``params`` (file order)."""
    import itertools

    axes = {}
    for key, value in params.items():
        if isinstance(value, list) and _depth(value) > depths.of(entry, key):
            if not value:
                reasons.add(f"{where}.{key}", "is an empty grid: give at least one value")
                return []
            axes[key] = value
    if not axes:
        return [(label, {}, dict(params))]
    combinations = math.prod(len(v) for v in axes.values())
    if combinations > MAX_GRID:
        reasons.add(
            where,
            f"its grids make {combinations:,} combinations, beyond pathbench's limit of "
            f"{MAX_GRID:,} per entry",
        )
        return []
    out = []
    for values in itertools.product(*axes.values()):
        grid = dict(zip(axes, values, strict=True))
        out.append((grid_label(label, grid), grid, {**params, **grid}))
    return out


def _expanded_entries(value, kind: str, registry, reasons: _Reasons, make) -> list:
    """Every entry of ``problems`` or ``algorithms``, grids expanded and each combination checked.

    ``make(label, name, params, group, grid, table, where)`` builds the entry
    (or returns None after reporting a reason).
    """
    plural = f"{kind}s"
    excluded = ("name", "file") if kind == "problem" else ("name", "budget")
    depths = _Depths()
    entries, seen = [], {}
    for label, table in _entries(value, kind, reasons):
        where = f"{plural}.{label}"
        scenario_file = None
        if kind == "problem" and "file" in table:
            scenario_file = _scenario_file(table, registry, where, reasons)
            if scenario_file is None:
                continue
            name, entry = scenario_file[2], scenario_file[3]
        else:
            name = table.get("name", label)
        if not isinstance(name, str):
            reasons.add(f"{where}.name", f"must be a string, got {_type_name(name)}")
            continue
        params = {k: v for k, v in table.items() if k not in excluded}
        if scenario_file is None:
            entry = _known_entry(registry, kind, name, params, where, reasons)
        if registry is not None and entry is None:
            continue
        for expanded, grid, combination in _expand(label, params, entry, depths, where, reasons):
            if kind == "algorithm" and is_warm(combination) and WARM[0] not in grid:
                # A warm start is another track: its label says so, grid or not.
                expanded = grid_label(label, {**grid, WARM[0]: WARM[1]})
            at = f"{plural}.{expanded}"
            if expanded in seen:
                reasons.add(at, f"label {expanded!r} is also the label of {seen[expanded]}")
                continue
            seen[expanded] = at if not grid else f"a combination of {plural}.{label}"
            if entry is not None:
                build_at = f"{at}.file" if scenario_file is not None else at
                _check_build(entry, kind, name, combination, build_at, reasons)
            made = make(expanded, name, combination, label, grid, table, at)
            if made is not None:
                entries.append(made)
    return entries


def parse_study(data: Mapping[str, Any], *, source: str = "<study>", registry=None) -> StudySpec:
    """Validate the parsed TOML of a study; every reason is collected before raising."""
    reasons = _Reasons(source)
    _check_integers(data, "", reasons)
    if reasons:  # later checks would trip over such numbers
        raise ValidationError(list(reasons))
    data = dict(data)
    if "study" in data:
        settings = data.pop("study")
        if not isinstance(settings, dict):
            reasons.add("study", f"must be a table, got {_type_name(settings)}")
        else:
            for key in check_known_keys(settings, SETTINGS_KEYS, what="key", where="study"):
                reasons.append(f"{source}: {key}")
            for key, value in settings.items():
                if key in data:
                    reasons.add(f"study.{key}", "is also given at the top level")
                elif key in SETTINGS_KEYS:
                    data[key] = value
    for message in check_known_keys(data, TOP_LEVEL_KEYS, what="key", where="top level"):
        reasons.append(f"{source}: {message}")

    name = data.get("name")
    if name is None:
        reasons.add("name", "is missing")
    elif not isinstance(name, str) or not name.strip():
        reasons.add("name", f"must be a non-empty string, got {name!r}")
    elif any(c in name for c in "/\\") or name in (".", ".."):
        reasons.add("name", f"must not contain a path separator, got {name!r}")
    description = data.get("description", "")
    if not isinstance(description, str):
        reasons.add("description", f"must be a string, got {_type_name(description)}")

    runs = data.get("runs")
    if runs is None:
        reasons.add("runs", "is missing")
    elif not _is_int(runs):
        reasons.add("runs", f"must be an integer, got {_type_name(runs)} {runs!r}")
    elif runs < 1:
        reasons.add("runs", f"must be at least 1, got {runs}")
    elif runs > MAX_RUNS:
        reasons.add("runs", f"must be at most {MAX_RUNS:,} (pathbench's limit), got {runs:,}")

    seed = data.get("seed", 0)
    if not _is_int(seed):
        reasons.add("seed", f"must be an integer, got {_type_name(seed)} {seed!r}")
    elif seed < 0:
        reasons.add("seed", f"must be non-negative, got {seed}")

    timeout = data.get("timeout")
    if timeout is not None and (not _is_number(timeout) or not timeout > 0 or math.isinf(timeout)):
        reasons.add("timeout", f"must be a positive number of seconds, got {timeout!r}")

    study_budget = _parse_budget(data["budget"], "budget", reasons) if "budget" in data else None

    problems = []
    if "problems" not in data:
        reasons.add("problems", "is missing: a study needs at least one problem")
    else:

        def make_problem(label, pname, overrides, group, grid, table, where):
            if "file" in table:
                sha256 = pname.rpartition("@sha256:")[2]
                return ProblemEntry(
                    label, pname, overrides, group, grid, file=table["file"], sha256=sha256
                )
            return ProblemEntry(label, pname, overrides, group, grid)

        suite_problems, rest = _suite_entries(data["problems"], registry, reasons)
        problems = suite_problems
        if not suite_problems or rest:
            problems = suite_problems + _expanded_entries(
                rest, "problem", registry, reasons, make_problem
            )
        if not problems and isinstance(rest, (dict, list)) and not rest and not suite_problems:
            if not (isinstance(data["problems"], dict) and "suite" in data["problems"]):
                reasons.add("problems", "is empty: a study needs at least one problem")
        labels = [p.label for p in suite_problems]
        for entry in problems[len(suite_problems):]:
            if entry.label in labels:
                reasons.add(
                    f"problems.{entry.label}",
                    f"label {entry.label!r} is also the label of a member of the suite",
                )

    algorithms = []
    if "algorithms" not in data:
        reasons.add("algorithms", "is missing: a study needs at least one algorithm")
    else:
        budgets: dict[str, Budget | None] = {}

        def make_algorithm(label, aname, params, group, grid, table, where):
            if group not in budgets:  # parsed (and reported) once per entry of the file
                budgets[group] = (
                    _parse_budget(table["budget"], f"algorithms.{group}.budget", reasons)
                    if "budget" in table
                    else study_budget
                )
            return AlgorithmEntry(label, aname, params, budgets[group], group, grid)

        algorithms = _expanded_entries(
            data["algorithms"], "algorithm", registry, reasons, make_algorithm
        )
        if (
            not algorithms
            and isinstance(data["algorithms"], (dict, list))
            and not data["algorithms"]
        ):
            reasons.add("algorithms", "is empty: a study needs at least one algorithm")

    own_refs = bool(problems) and all(p.hv_ref is not None for p in problems)
    indicators = _parse_indicators(data.get("indicators"), reasons, required=not own_refs)
    reference = _parse_reference_front(data.get("reference_front"), registry, reasons)
    suite_names = sorted({p.reference["suite"] for p in problems if p.reference is not None})
    if reference is None and suite_names:
        # The members bring their own references; the study says where they come from.
        reference = {"provider": "suite", "suite": ", ".join(suite_names)}

    baseline = data.get("baseline")
    if baseline is not None:
        labels = [a.label for a in algorithms]
        if not isinstance(baseline, str):
            reasons.add("baseline", f"must be an algorithm label, got {_type_name(baseline)}")
        elif algorithms and baseline not in labels:
            unknown = UnknownNameError("algorithm label", baseline, labels, where="baseline")
            reasons.append(f"{source}: {unknown}")

    claims = _parse_claims(data.get("claims"), algorithms, source, reasons)

    n_jobs = (runs if _is_int(runs) else 1) * len(problems) * len(algorithms)
    if n_jobs > MAX_JOBS:
        reasons.add(
            "runs",
            f"{len(problems)} problem(s) x {len(algorithms)} algorithm(s) x {runs} runs make "
            f"{n_jobs:,} runs, beyond pathbench's limit of {MAX_JOBS:,} per study; "
            "split the study",
        )
    if reasons:
        raise ValidationError(list(reasons))
    return StudySpec(
        name=name,
        description=description,
        problems=problems,
        algorithms=algorithms,
        runs=runs,
        seed=seed,
        timeout=float(timeout) if timeout is not None else None,
        indicators=indicators,
        reference_front=reference,
        baseline=baseline,
        claims=claims,
        source=source,
    )


SUITE_KEYS = ("suite", "classes", "encodings")


def _suite_entries(value, registry, reasons: _Reasons) -> tuple[list[ProblemEntry], Any]:
    """The members of ``problems.suite`` (a suite's name) as entries, and the other problems.

    ``classes`` and ``encodings`` (arrays of names) select members. Each
    member is its scenario file pinned by content (like ``file =``), with its
    own hypervolume reference point and its stored reference front.
    """
    if not isinstance(value, dict) or not isinstance(value.get("suite"), str):
        if isinstance(value, dict) and "suite" in value and not isinstance(value["suite"], dict):
            reasons.add("problems.suite", f"must be a suite's name such as \"pathbench-v1\", "
                        f"got {_type_name(value['suite'])}")
            return [], {k: v for k, v in value.items() if k not in SUITE_KEYS}
        return [], value
    from ..registry import DIGEST_MARK, file_digest, get_registry

    rest = {k: v for k, v in value.items() if k not in SUITE_KEYS}
    name = value["suite"]
    chosen = {}
    for key in ("classes", "encodings"):
        given = value.get(key)
        if given is None:
            continue
        if not isinstance(given, list) or not given or not all(isinstance(v, str) for v in given):
            reasons.add(f"problems.{key}", f"must be a non-empty array of names, got {given!r}")
            return [], rest
        chosen[key] = given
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
    entries = []
    for member in members:
        scenario = Path(member["scenario"])
        digest = file_digest(scenario)
        front = Path(member["front"])
        reference = {
            "provider": "suite",
            "suite": name,
            "id": member["id"],
            "encoding": member["encoding"],
            "algorithm": member["provider"],
            "front": f"{front.parent.name}/{front.name}",
            "sha256": file_digest(front),
        }
        entries.append(
            ProblemEntry(
                member["label"],
                f"{scenario}{DIGEST_MARK}{digest}",
                dict(member["overrides"]),
                file=f"{name}:{scenario.parent.name}/{scenario.name}",
                sha256=digest,
                hv_ref=tuple(float(v) for v in member["hv_ref"]),
                reference=reference,
                problem_class=str(member.get("class", "")),
            )
        )
    return entries, rest

def _parse_claims(value, algorithms, source: str, reasons: _Reasons) -> tuple:
    """``[["mpso", "wmpso"], ...]``: pairs (subject, rival) of algorithm groups."""
    if value is None:
        return ()
    groups = list(dict.fromkeys(a.group for a in algorithms))
    shape = 'must be a list of [subject, rival] algorithm groups such as [["mpso", "wmpso"]]'
    if not isinstance(value, list):
        reasons.add("claims", f"{shape}, got {_type_name(value)}")
        return ()
    out = []
    for i, pair in enumerate(value):
        if not (isinstance(pair, list) and len(pair) == 2
                and all(isinstance(g, str) for g in pair)):
            reasons.add(f"claims[{i}]", f"{shape}, got {pair!r}")
            continue
        if pair[0] == pair[1]:
            reasons.add(f"claims[{i}]", f"compares {pair[0]!r} with itself")
            continue
        bad = False
        for j, group in enumerate(pair):
            if algorithms and group not in groups:
                unknown = UnknownNameError(
                    "algorithm group", group, groups, where=f"claims[{i}][{j}]"
                )
                reasons.append(f"{source}: {unknown}")
                bad = True
        if not bad:
            out.append((pair[0], pair[1]))
    return tuple(out)


def _check_integers(value, where: str, reasons: _Reasons) -> None:
    """A reason for every integer in ``value`` (nested) that does not fit 64 bits."""
    if isinstance(value, dict):
        for key, item in value.items():
            _check_integers(item, f"{where}.{key}" if where else str(key), reasons)
    elif isinstance(value, list):
        for i, item in enumerate(value):
            _check_integers(item, f"{where}[{i}]", reasons)
    elif _is_int(value) and not INT64[0] <= value <= INT64[1]:
        reasons.add(where, f"is an integer beyond 64 bits ({value.bit_length()} bits)")


def _parse_reference_front(value, registry, reasons: _Reasons) -> dict[str, Any] | None:
    """``"lattice"``, ``"union"`` or a table with ``provider`` and its parameters, made explicit."""
    if value is None:
        return None
    where = "reference_front"
    if isinstance(value, str):
        table = {"provider": value}
    elif isinstance(value, dict):
        table = dict(value)
        if "provider" not in table:
            reasons.add(
                f"{where}.provider",
                "is missing: name one of " + ", ".join(repr(p) for p in REFERENCE_PROVIDERS),
            )
            return None
    else:
        reasons.add(
            where,
            'must be a provider name such as "lattice" or a table '
            f'{{ provider = "lattice", levels = 201 }}, got {_type_name(value)}',
        )
        return None
    provider = table.pop("provider")
    if provider not in REFERENCE_PROVIDERS:
        hint = closest(str(provider), REFERENCE_PROVIDERS) if isinstance(provider, str) else None
        hint = f"; did you mean {hint!r}?" if hint else ""
        reasons.add(
            f"{where}.provider" if isinstance(value, dict) else where,
            f"unknown reference-front provider {provider!r}{hint} "
            f"(known: {', '.join(REFERENCE_PROVIDERS)})",
        )
        return None
    defaults = REFERENCE_PROVIDERS[provider].defaults
    for message in check_known_keys(
        table, defaults, what=f"parameter of provider {provider!r}", where=where
    ):
        reasons.append(f"{reasons.source}: {message}")
    out: dict[str, Any] = {"provider": provider}
    for key, default in defaults.items():
        out[key] = table.get(key, default)
    for key, reason in REFERENCE_PROVIDERS[provider].check(out, registry):
        reasons.add(f"{where}.{key}" if key else where, reason)
    return out


def _parse_indicators(
    value, reasons: _Reasons, *, required: bool = True
) -> dict[str, dict[str, Any]]:
    """The ``[indicators]`` tables; ``hv.ref`` may be left out when ``required`` is false
    (every problem is a suite member with its own reference point)."""
    if value is None:
        if required:
            reasons.add("indicators.hv.ref", "is missing: the hypervolume needs a reference point")
        return {}
    if not isinstance(value, dict):
        reasons.add("indicators", f"must be a table, got {_type_name(value)}")
        return {}
    for key in value:
        if key not in INDICATORS:  # an earlier spelling of a configurable indicator?
            from ..indicators import canonical_name

            if canonical_name(key) in INDICATORS:
                reasons.add(
                    f"indicators.{key}",
                    f"{key!r} is another name of {canonical_name(key)!r}; "
                    f"write [indicators.{canonical_name(key)}]",
                )
                continue
        for message in check_known_keys(
            [key], INDICATORS, what="indicator", where="indicators"
        ):
            reasons.append(f"{reasons.source}: {message}")
    out: dict[str, dict[str, Any]] = {}
    for key, table in value.items():
        if key not in INDICATORS:
            continue
        where = f"indicators.{key}"
        if not isinstance(table, dict):
            reasons.add(where, f"must be a table, got {_type_name(table)}")
            continue
        for message in check_known_keys(
            table, INDICATORS[key], what=f"parameter of {key}", where=where
        ):
            reasons.append(f"{reasons.source}: {message}")
        out[key] = dict(table)
    if "hv" in value and "hv" not in out:
        return out  # its table was of the wrong type, already reported
    ref = out.get("hv", {}).get("ref")
    if ref is None and not required:
        out.pop("hv", None)
    elif ref is None:
        reasons.add("indicators.hv.ref", "is missing: the hypervolume needs a reference point")
    elif (
        not isinstance(ref, list)
        or len(ref) != 2
        or not all(_is_number(v) and math.isfinite(v) for v in ref)
    ):
        reasons.add("indicators.hv.ref", f"must be an array of 2 finite numbers, got {ref!r}")
    elif not math.isfinite(4.0 * abs(float(ref[0])) * abs(float(ref[1]))):
        # The hypervolume multiplies spans up to the reference point: keep its area finite.
        reasons.add(
            "indicators.hv.ref", f"spans an area that overflows double precision, got {ref!r}"
        )
    else:
        out["hv"]["ref"] = [float(v) for v in ref]
    return out


# -- comparing --------------------------------------------------------------


def _flatten(value, prefix: str = "") -> dict[str, Any]:
    if isinstance(value, dict) and value:
        flat = {}
        for key, item in value.items():
            flat.update(_flatten(item, f"{prefix}.{key}" if prefix else str(key)))
        return flat
    return {prefix: value}


def spec_diff(old: Mapping[str, Any], new: Mapping[str, Any], *, ignore=UNHASHED) -> list[str]:
    """One line per field that differs between two normalised specs."""
    a = {k: v for k, v in _flatten(dict(old)).items() if k.split(".")[0] not in ignore}
    b = {k: v for k, v in _flatten(dict(new)).items() if k.split(".")[0] not in ignore}
    lines = []
    for key in sorted(a.keys() | b.keys()):
        if key not in b:
            lines.append(f"{key}: removed (was {a[key]!r})")
        elif key not in a:
            lines.append(f"{key}: added ({b[key]!r})")
        elif a[key] != b[key]:
            lines.append(f"{key}: {a[key]!r} -> {b[key]!r}")
    return lines
