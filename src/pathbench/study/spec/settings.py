"""The top-level settings of a study: name, runs, seed, budget, timeout, baseline, limits."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ...algorithm import Budget
from ...errors import UnknownNameError, check_known_keys
from ._base import MAX_JOBS, MAX_RUNS, Reasons, is_int, is_number, type_name
from .model import AlgorithmEntry

__all__ = [
    "TOP_LEVEL_KEYS",
    "SETTINGS_KEYS",
    "BUDGET_KEYS",
    "Settings",
    "merge_study_table",
    "parse_settings",
    "parse_budget",
    "check_timeout",
    "parse_baseline",
    "check_job_count",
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
#: The keys a ``[study]`` table may hold instead of the top level.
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
BUDGET_KEYS = ("generations", "evaluations", "seconds")


@dataclass(frozen=True)
class Settings:
    """The scalar settings as given (each already checked; a bad one leaves a reason)."""

    name: Any
    description: Any
    runs: Any
    seed: Any
    timeout: Any
    budget: Budget | None


def merge_study_table(data: Mapping[str, Any], reasons: Reasons) -> dict[str, Any]:
    """The top level with the ``[study]`` table's settings moved into it; unknown keys reported."""
    merged = dict(data)
    if "study" in merged:
        settings = merged.pop("study")
        if not isinstance(settings, dict):
            reasons.add("study", f"must be a table, got {type_name(settings)}")
        else:
            reasons.extend_sourced(
                check_known_keys(settings, SETTINGS_KEYS, what="key", where="study")
            )
            for key, value in settings.items():
                if key in merged:
                    reasons.add(f"study.{key}", "is also given at the top level")
                elif key in SETTINGS_KEYS:
                    merged[key] = value
    reasons.extend_sourced(check_known_keys(merged, TOP_LEVEL_KEYS, what="key", where="top level"))
    return merged


def _check_name(name: Any, reasons: Reasons) -> None:
    if name is None:
        reasons.add("name", "is missing")
    elif not isinstance(name, str) or not name.strip():
        reasons.add("name", f"must be a non-empty string, got {name!r}")
    elif any(c in name for c in "/\\") or name in (".", ".."):
        reasons.add("name", f"must not contain a path separator, got {name!r}")


def _check_runs(runs: Any, reasons: Reasons) -> None:
    if runs is None:
        reasons.add("runs", "is missing")
    elif not is_int(runs):
        reasons.add("runs", f"must be an integer, got {type_name(runs)} {runs!r}")
    elif runs < 1:
        reasons.add("runs", f"must be at least 1, got {runs}")
    elif runs > MAX_RUNS:
        reasons.add("runs", f"must be at most {MAX_RUNS:,} (pathbench's limit), got {runs:,}")


def _check_seed(seed: Any, reasons: Reasons) -> None:
    if not is_int(seed):
        reasons.add("seed", f"must be an integer, got {type_name(seed)} {seed!r}")
    elif seed < 0:
        reasons.add("seed", f"must be non-negative, got {seed}")


def parse_settings(data: Mapping[str, Any], reasons: Reasons) -> Settings:
    """``name``, ``description``, ``runs``, ``seed`` (default 0), ``timeout`` and ``budget``."""
    _check_name(data.get("name"), reasons)
    description = data.get("description", "")
    if not isinstance(description, str):
        reasons.add("description", f"must be a string, got {type_name(description)}")
    runs = data.get("runs")
    _check_runs(runs, reasons)
    seed = data.get("seed", 0)
    _check_seed(seed, reasons)
    timeout = data.get("timeout")
    check_timeout(timeout, "timeout", reasons)
    budget = parse_budget(data["budget"], "budget", reasons) if "budget" in data else None
    return Settings(data.get("name"), description, runs, seed, timeout, budget)


def check_timeout(value: Any, where: str, reasons: Reasons) -> None:
    """A reason unless ``value`` is None or a positive finite number of seconds."""
    if value is not None and (not is_number(value) or not value > 0 or math.isinf(value)):
        reasons.add(where, f"must be a positive number of seconds, got {value!r}")


def parse_budget(value: Any, where: str, reasons: Reasons) -> Budget | None:
    """``{ generations = N }``, ``{ evaluations = N }`` or ``{ seconds = S }`` (CPU seconds of
    a run) as a :class:`~pathbench.Budget`."""
    if not isinstance(value, dict):
        reasons.add(
            where, f"must be a table such as {{ generations = 300 }}, got {type_name(value)}"
        )
        return None
    reasons.extend_sourced(check_known_keys(value, BUDGET_KEYS, what="budget key", where=where))
    given = [k for k in BUDGET_KEYS if k in value]
    if len(given) != 1:
        reasons.add(where, "needs exactly one of generations, evaluations or seconds")
        return None
    (kind,) = given
    count = value[kind]
    if kind == "seconds":
        if not is_number(count) or not count > 0 or math.isinf(count):
            reasons.add(f"{where}.seconds", f"must be a positive number of seconds, got {count!r}")
            return None
        return Budget(seconds=float(count))
    if not is_int(count) or count < 1:
        reasons.add(f"{where}.{kind}", f"must be a positive integer, got {count!r}")
        return None
    return Budget(**{kind: count})


def parse_baseline(
    value: Any, algorithms: Sequence[AlgorithmEntry], reasons: Reasons
) -> str | None:
    """``baseline``: the label of one (expanded) algorithm entry, or None."""
    if value is None:
        return None
    labels = [a.label for a in algorithms]
    if not isinstance(value, str):
        reasons.add("baseline", f"must be an algorithm label, got {type_name(value)}")
        return None
    if algorithms and value not in labels:
        unknown = UnknownNameError("algorithm label", value, labels, where="baseline")
        reasons.append(f"{reasons.source}: {unknown}")
    return value


def check_job_count(runs: Any, n_problems: int, n_algorithms: int, reasons: Reasons) -> None:
    """A reason when problems x algorithms x runs exceeds :data:`MAX_JOBS`."""
    n_jobs = (runs if is_int(runs) else 1) * n_problems * n_algorithms
    if n_jobs > MAX_JOBS:
        reasons.add(
            "runs",
            f"{n_problems} problem(s) x {n_algorithms} algorithm(s) x {runs} runs make "
            f"{n_jobs:,} runs, beyond pathbench's limit of {MAX_JOBS:,} per study; "
            "split the study",
        )
