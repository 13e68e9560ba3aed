"""The machine a study ran on, for the report's overview.

A run whose budget is in CPU seconds depends on the machine: what it reaches in a second
depends on the processor and the load beside it. The store records the machine (its CPU
model, cores, the load average at the start and the end of the study, the library
versions), as OMPL's benchmark logs do; the report prints it, and says, when a seconds
budget was used, that the evaluations view is the reproducible one.
"""

from __future__ import annotations

from collections.abc import Mapping

__all__ = ["machine_lines", "machine_text", "uses_seconds"]

#: The key a merged report adds to a machine record: the store it comes from.
STORE_KEY = "store"

#: The fields of a machine record the report shows, in order, with their names.
FIELDS = {
    "cpu": "CPU",
    "cores": "cores",
    "usable_cores": "usable cores",
    "memory_bytes": "memory",
    "host": "host",
    "system": "system",
    "python": "Python",
    "load_start": "load average (1, 5, 15 min) at the start",
    "load_end": "at the end",
    "started_at": "from",
    "ended_at": "to",
    "runs": "runs",
}


def uses_seconds(results) -> bool:
    """Whether some run of ``results`` (or some entry of its study) had a budget in CPU
    seconds."""
    runs = results.runs
    if "budget_kind" in runs.columns and (runs["budget_kind"] == "seconds").any():
        return True
    budgets = [getattr(e, "budget", None) for e in results.study.algorithms]
    budgets.append(getattr(results.study, "budget", None))
    return any(getattr(b, "kind", None) == "seconds" for b in budgets)


def _text(key: str, value) -> str:
    if key == "memory_bytes" and isinstance(value, (int, float)):
        return f"{value / 2**30:.1f} GiB"
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (list, tuple)):
        return ", ".join(_text("", v) for v in value)
    if isinstance(value, Mapping):
        return ", ".join(f"{k} {_text(k, v)}" for k, v in value.items())
    return str(value)


def machine_text(record: Mapping) -> str:
    """One machine record as a line of text: its known fields, then the library versions
    (the list of every installed package stays in the store)."""
    parts = [
        f"{name} {_text(key, record[key])}"
        for key, name in FIELDS.items()
        if record.get(key) is not None
    ]
    versions = record.get("versions")
    if versions:
        parts.append(f"versions: {_text('versions', versions)}")
    return "; ".join(parts)


def _records(results) -> list[Mapping]:
    machines = getattr(results, "machines", None) or []
    return [m for m in machines if isinstance(m, Mapping)]


def machine_lines(results) -> list[str]:
    """Bullet lines for the report's overview: the machine (or that the store records
    none), and, when a seconds budget was used, which view is the reproducible one."""
    records = _records(results)
    if not records:
        lines = ["- Machine: not recorded in the store (written before the machine was)"]
    else:
        lines = [
            f"- Machine{f' ({i + 1} of {len(records)})' if len(records) > 1 else ''}"
            f"{f', store {r[STORE_KEY]}' if STORE_KEY in r else ''}: {machine_text(r)}"
            for i, r in enumerate(records)
        ]
    if uses_seconds(results):
        lines.append(
            "- Some budgets are in CPU seconds: how far such a run gets depends on the "
            "machine above and its load, so its results hold for this machine. The "
            "evaluations view is the reproducible one: a budget in evaluations or generations "
            "gives the same fronts from the same seeds on any machine, and the views in "
            "evaluations (ERT and ECDFs in evaluations, HV at the common evaluations) are "
            "the ones to reproduce."
        )
    return lines
