"""What the ``problems`` and ``algorithms`` sections share: their entries, the names and
parameters checked against the registry, grids expanded, combinations built to validate them."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from typing import TYPE_CHECKING, Any

from ...errors import UnknownNameError, ValidationError, did_you_mean
from ._base import MAX_GRID, Reasons, type_name
from .grids import expand, format_value, grid_axes, grid_hints, signature_defaults

if TYPE_CHECKING:
    from ...registry import PluginEntry, Registry

__all__ = ["Combination", "entry_tables", "known_entry", "check_build", "Expander"]


def entry_tables(value: Any, kind: str, reasons: Reasons) -> list[tuple[str, dict[str, Any]]]:
    """(label, table) pairs from a table of tables or an array of names."""
    plural = f"{kind}s"
    if isinstance(value, dict):
        pairs = []
        for label, table in value.items():
            if not isinstance(table, dict):
                reasons.add(f"{plural}.{label}", f"must be a table, got {type_name(table)}")
                continue
            pairs.append((label, table))
        return pairs
    if isinstance(value, list):
        pairs, seen = [], set()
        for i, item in enumerate(value):
            if not isinstance(item, str):
                reasons.add(f"{plural}[{i}]", f"must be a {kind} name, got {type_name(item)}")
            elif item in seen:
                reasons.add(f"{plural}[{i}]", f"label {item!r} appears twice")
            else:
                seen.add(item)
                pairs.append((item, {}))
        return pairs
    reasons.add(plural, f"must be a table of {plural} or an array of names, got {type_name(value)}")
    return []


def known_entry(
    registry: Registry | None,
    kind: str,
    name: str,
    params: dict[str, Any],
    where: str,
    reasons: Reasons,
) -> PluginEntry | None:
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
            hint = did_you_mean(key, known)
            listed = ", ".join(known) or "none"
            reasons.add(
                f"{where}.{key}", f"unknown parameter of {kind} {name!r}{hint} (known: {listed})"
            )
        if unknown:
            return None
    return entry


def check_build(
    entry: PluginEntry,
    kind: str,
    name: str,
    params: dict[str, Any],
    where: str,
    reasons: Reasons,
    on_built: Callable[[Any], None] | None = None,
) -> list[str]:
    """Whatever the plugin's own checks refuse in ``params``, as reasons at ``where``
    (also returned); ``on_built`` is handed what was built, when it was."""
    refusals: list[str] = []
    try:
        built = entry.build(**params)
        if on_built is not None:
            on_built(built)
    except ValidationError as exc:
        refusals = list(exc.reasons)
    except Exception as exc:  # a plugin's own refusal, reported as a reason
        refusals = [f"{kind} {name!r} cannot be built: {type(exc).__name__}: {exc}"]
    for refusal in refusals:
        reasons.add(where, refusal)
    return refusals


@dataclass(frozen=True)
class Combination:
    """One entry after expansion: its label, its grid values and all its parameters."""

    label: str
    grid: dict[str, Any]
    params: dict[str, Any]


@dataclass
class Expander:
    """Expands the entries of one section, keeping their labels apart.

    Every combination is validated by building it (the plugin's own checks)
    while the section's builds stay within ``max_builds``; an entry whose
    combinations would go beyond is validated once per distinct value of each
    grid instead (its first combination with that one value changed), the
    others being built only by their runs; an entry whose distinct values alone
    would go beyond is refused, before anything is built.
    """

    kind: str
    reasons: Reasons
    #: The most plugin builds validating the section may take (see the class's docstring).
    max_builds: int = MAX_GRID
    #: label -> what it is the label of (for the message on a repeated label)
    seen: dict[str, str] = field(default_factory=dict)
    #: the builds taken so far
    builds: int = 0
    #: called with each combination's label and what it built, when it was built
    on_built: Callable[[str, Any], None] | None = None

    def expand(
        self,
        label: str,
        name: str,
        params: dict[str, Any],
        plugin: PluginEntry | None,
        *,
        relabel: Any = None,
        build_field: str = "",
    ) -> list[Combination]:
        """Every combination of the grids of entry ``label`` whose label is new, validated
        by ``plugin`` (None: no registry) with its refusals reported.

        ``relabel(label, grid, params)`` may give a combination another label;
        ``build_field`` names the field a refusal is reported at (after the label).
        """
        plural = f"{self.kind}s"
        where = f"{plural}.{label}"
        defaults = signature_defaults(plugin) if plugin is not None else {}
        axes = grid_axes(params, defaults, where, self.reasons)
        if axes is None:
            return []
        built = self._chosen_builds(axes, where, plugin)
        out, hinted = [], False
        for index, (expanded, grid, combination) in enumerate(
            expand(label, params, axes, where, self.reasons)
        ):
            if relabel is not None:
                expanded = relabel(label, grid, combination) or expanded
            at = f"{plural}.{expanded}"
            if expanded in self.seen:
                self.reasons.add(
                    at, f"label {expanded!r} is also the label of {self.seen[expanded]}"
                )
                continue
            self.seen[expanded] = at if not grid else f"a combination of {where}"
            if plugin is not None and (built is None or index in built):
                self.builds += 1
                build_at = f"{at}.{build_field}" if build_field else at
                handed = None if self.on_built is None else partial(self.on_built, expanded)
                refusals = check_build(
                    plugin, self.kind, name, combination, build_at, self.reasons, handed
                )
                if refusals and not hinted:
                    grid_hints(params, axes, refusals, where, self.reasons)
                    hinted = True
            out.append(Combination(expanded, grid, combination))
        return out

    def _chosen_builds(
        self, axes: dict[str, list[Any]], where: str, plugin: PluginEntry | None
    ) -> set[int] | None:
        """Which combinations (by index in :func:`expand`'s order) to build: None for all,
        else the first and those of one value changed from it (none after a reason)."""
        combinations = math.prod(len(v) for v in axes.values())
        if (
            plugin is None
            or not axes
            or combinations > MAX_GRID
            or self.builds + combinations <= self.max_builds
        ):
            return None  # expand refuses more than MAX_GRID combinations
        # Index of a combination in itertools.product order: the last axis varies fastest.
        strides = [
            math.prod(len(v) for v in list(axes.values())[i + 1 :]) for i in range(len(axes))
        ]
        chosen = {0}
        for stride, values in zip(strides, axes.values(), strict=True):
            seen = {format_value(values[0])}
            for k, value in enumerate(values):
                text = format_value(value)
                if text not in seen:
                    seen.add(text)
                    chosen.add(k * stride)
        if self.builds + len(chosen) > self.max_builds:
            before = f" ({self.builds:,} built for the entries before it)" if self.builds else ""
            self.reasons.add(
                where,
                f"its grids make {combinations:,} combinations, and validating them builds "
                f"a {self.kind} once per distinct value of a grid: {len(chosen):,} builds, "
                f"beyond pathbench's limit of {self.max_builds:,} {self.kind}s built to "
                f"validate a study{before}; give fewer values or split the study",
            )
            return set()
        return chosen
