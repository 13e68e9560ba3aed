"""Reference fronts of a study, and the indicators of each run against them.

A study with ``reference_front`` gets one reference front per problem label,
stored in its results (tables ``reference_problems`` and
``reference_fronts``), and per successful run ``igd_plus`` (IGD+ of the
run's final front against the reference; NaN for an empty front) and
``hv_ratio`` (hypervolume of the run's front over that of the reference,
both at the study's reference point; NaN when the reference has none).

Providers (:mod:`pathbench.study.providers`; plugins add more, such as an
exact front on a lattice of a path problem's ordinates, computed in the
runner's own process before any job is sent out, once per label: a resumed
study reuses it, and each run's indicators are written in the same
transaction as the run itself):

``suite``
    A member of a frozen suite (``[problems] suite = "pathbench-v1"``)
    brings its own reference front, stored with the suite: it is read from
    the suite's front file (whose SHA-256 the study pins), never recomputed,
    and judged at the member's own hypervolume reference point. Other
    problems of the same study use the study's ``reference_front``. A
    member whose suite states ``hv_upper`` (a proven upper bound of the
    hypervolume any feasible point set can reach at the member's reference
    point) carries it in its configuration, which the store keeps with the
    reference (``reference_problems.config``); the report checks every run
    against it. The bound is outside the configuration hash, as the rest of
    the provider configuration is; a store written without it has no bound.
``union``
    The non-dominated points (each distinct point once) of the union of the
    final fronts of every successful run of the problem, all algorithms and
    runs together. It depends on every run, so it is recomputed, with every
    run's indicators, at the end of each invocation of the runner (finished
    or interrupted): extending or resuming a study refreshes it.

The provider configuration is outside the configuration hash: when it
changes, the stored references and indicators are recomputed and no run is
repeated. A problem a provider cannot compute a front for is refused before any job
starts.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .. import indicators as _indicators
from ..dominance import non_dominated
from ..errors import ValidationError
from .providers import PROVIDERS, ReferenceProvider, set_compute
from .spec import ProblemEntry, StudySpec
from .store import Store

__all__ = [
    "stored_front",
    "union_front",
    "run_indicators",
    "reference_values",
    "prepare_references",
    "finish_references",
]


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


def stored_front(registry, config: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """``(X, F)`` of a suite member's stored reference front, checked against its pinned digest."""
    from ..registry import file_digest

    suite = registry.suite(config["suite"])
    for member in suite.members():
        if member["label"] == config["member"]:
            path = member["front"]
            break
    else:
        raise ValidationError(f"suite {config['suite']}: no member {config['member']}")
    digest = file_digest(path)
    if digest != config["sha256"]:
        raise ValidationError(
            f"{path}: the stored reference front of {config['member']} has "
            f"changed since the study was read (sha256 {digest[:12]}, expected "
            f"{config['sha256'][:12]}); a released suite is never edited: reinstall it"
        )
    data = json.loads(Path(path).read_text(encoding="utf-8"))
    F = np.asarray(data["F"], dtype=np.float64).reshape(-1, 2)
    X = np.asarray(data["X"], dtype=np.float64).reshape(F.shape[0], -1)
    return X, F


def _suite_provider(registry, entry: ProblemEntry, config) -> tuple[np.ndarray, np.ndarray]:
    return stored_front(registry, config)  # the member's own configuration names its front


set_compute("suite", _suite_provider)


def _provider(registry, name: str) -> ReferenceProvider | None:
    """The provider ``name`` of ``registry`` (pathbench's own without one), or None."""
    table = registry.reference_providers() if registry is not None else PROVIDERS
    return table.get(name)


def union_front(X: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The non-dominated points of ``F`` (each distinct point once, first ``X`` kept), sorted."""
    F = np.asarray(F, dtype=np.float64).reshape(-1, 2)
    if F.shape[0] == 0:
        return np.empty((0, 0)), F
    keep = np.flatnonzero(non_dominated(F))
    _, first = np.unique(F[keep], axis=0, return_index=True)  # sorted by f1, then f2
    chosen = keep[np.sort(first)]
    chosen = chosen[np.lexsort((F[chosen, 1], F[chosen, 0]))]
    return np.asarray(X)[chosen], F[chosen]


def reference_values(
    F: np.ndarray, Z: np.ndarray, hv_Z: float, ref, indicators=None
) -> dict[str, float]:
    """The values of the indicators (name -> Indicator; default the built-ins) that need a
    reference front, for the front ``F`` against reference ``Z`` of hypervolume ``hv_Z``."""
    table = _indicators.INDICATORS if indicators is None else indicators
    context = _indicators.IndicatorContext(
        ref=np.asarray(ref, dtype=float), reference_front=Z, reference_hv=float(hv_Z)
    )
    F = np.asarray(F, dtype=np.float64).reshape(-1, 2)
    return {
        name: float(indicator.compute(F, context))
        for name, indicator in table.items()
        if indicator.compute is not None and indicator.needs_reference_front
    }


def run_indicators(F: np.ndarray, Z: np.ndarray, hv_Z: float, ref) -> tuple[float, float]:
    """``(igd_plus, hv_ratio)`` of the front ``F`` against reference ``Z`` of hypervolume ``hv_Z``.

    IGD+ is NaN for an empty ``F`` or an empty reference; the ratio is NaN
    when the reference dominates nothing inside ``ref``.
    """
    F = np.asarray(F, dtype=np.float64).reshape(-1, 2)
    igd = _indicators.igd_plus(F, Z) if Z.shape[0] else math.nan
    ratio = _indicators.hypervolume(F, ref) / hv_Z if hv_Z > 0 else math.nan
    return float(igd), float(ratio)


class _Reference:
    __slots__ = ("F", "hv", "indicators")

    def __init__(self, F: np.ndarray, hv: float, indicators=None):
        self.F, self.hv, self.indicators = F, hv, indicators


def _refresh_indicators(
    store: Store, spec: StudySpec, problem: str, *, missing_only: bool, indicators=None
) -> None:
    stored = store.reference(problem)
    if stored is None:
        return
    Z, hv_Z = stored
    fronts = store.ok_fronts(problem, missing_indicators=missing_only)
    rows = [
        (problem, a, r, reference_values(F, Z, hv_Z, spec.hv_ref_of(problem), indicators))
        for (a, r), F in fronts.items()
    ]
    if rows:
        store.set_indicators(rows)


def prepare_references(
    spec: StudySpec, store: Store, registry, *, source: str = ""
) -> dict[str, _Reference]:
    """Bring the stored references in line with the study before its jobs run.

    Drops references computed with another configuration (or all, when the
    study has none), computes each missing front, fills in the
    indicators of stored runs that lack them, and returns the references
    computed before the runs by label, for :func:`indicators_of` as runs arrive.
    Raises ValidationError naming every problem a provider refuses.
    """
    stored = store.reference_configs()
    labels = [p.label for p in spec.problems]
    stale = [
        label
        for label, cfg in stored.items()
        if label not in labels or cfg != spec.reference_of(label)
    ]
    if stale:
        store.delete_references(stale)
    stored = store.reference_configs()
    reasons = []
    computed = []
    for entry in spec.problems:
        config = spec.reference_of(entry.label)
        if config is None:
            continue
        provider = _provider(registry, config["provider"])
        if provider is None:
            where = f"{source}: " if source else ""
            reasons.append(
                f"{where}reference_front: no provider {config['provider']!r} in this workspace"
            )
            continue
        if provider.after_runs:  # computed from the runs, after them
            continue
        computed.append(entry.label)
        if entry.label in stored:
            continue
        if provider.compute is None:
            where = f"{source}: " if source else ""
            reasons.append(
                f"{where}reference_front: provider {provider.name!r} has no compute function"
            )
            continue
        try:
            X, F = provider.compute(registry, entry, config)
        except ValidationError as exc:
            where = f"{source}: " if source else ""
            reasons.extend(
                f"{where}reference_front: {config['provider']} on problems.{entry.label}: {reason}"
                for reason in exc.reasons
            )
            continue
        store.set_reference(
            entry.label,
            config,
            X,
            F,
            _indicators.hypervolume(F, spec.hv_ref_of(entry.label)),
            _now(),
        )
    if reasons:
        raise ValidationError(reasons)
    references = {}
    table = registry.indicators() if registry is not None else None
    for label in computed:
        _refresh_indicators(store, spec, label, missing_only=True, indicators=table)
        reference = store.reference(label)
        assert reference is not None, f"the reference of {label} was stored above"
        F, hv = reference
        references[label] = _Reference(F, hv, table)
    return references


def indicators_of(
    references: Mapping[str, _Reference], spec: StudySpec, problem: str, outcome: Any
) -> dict[str, float] | None:
    """The reference-front indicators of a successful outcome when its problem's reference
    is known (name -> value), else None."""
    reference = references.get(problem)
    if reference is None or outcome.status != "ok":
        return None
    return reference_values(
        outcome.F, reference.F, reference.hv, spec.hv_ref_of(problem), reference.indicators
    )


def finish_references(
    spec: StudySpec, store: Store, problems: Iterable[str] | None = None, registry=None
) -> None:
    """After the jobs: recompute the union references and their indicators; fill in any missing."""
    table = registry.indicators() if registry is not None else None
    labels = list(problems) if problems is not None else [p.label for p in spec.problems]
    for label in labels:
        config = spec.reference_of(label)
        if config is None:
            continue
        provider = _provider(registry, config["provider"])
        if provider is not None and provider.after_runs:  # the union of the runs' fronts
            X, F = union_front(*store.union_points(label))
            store.set_reference(
                label,
                config,
                X if X.size else None,
                F,
                _indicators.hypervolume(F, spec.hv_ref_of(label)),
                _now(),
            )
            _refresh_indicators(store, spec, label, missing_only=False, indicators=table)
        else:
            _refresh_indicators(store, spec, label, missing_only=True, indicators=table)
