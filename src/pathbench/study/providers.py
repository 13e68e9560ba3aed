"""Providers of reference fronts: the table that ``reference_front`` in a study names.

A provider is one :class:`ReferenceProvider`: its name, its parameters with
their defaults, a check of the values a study gives them, and a
``compute(registry, entry, config)`` that returns ``(X, F)``, the reference
front of one problem entry (rows of ``F`` sorted by the first objective).
A provider ``after_runs`` depends on the runs themselves and is computed
after them (``union``, see :mod:`pathbench.study.references`).

Study validation (:mod:`pathbench.study.spec`) and the runner
(:mod:`pathbench.study.references`) read :data:`PROVIDERS`; more are added
with :func:`add_reference_provider`. The built-ins: ``lattice`` (the
``lattice`` algorithm's exact front on a lattice of ordinates), ``sweep``
(the ``danger-sweep`` algorithm's front of free paths), ``union`` and
``suite`` (a frozen suite member's stored front, configured by the suite's
members, never by a study's ``reference_front``); all but ``union`` get
their ``compute`` from :mod:`pathbench.study.references` when it is
imported (:func:`set_compute`), which the runner does before any job.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

__all__ = ["ReferenceProvider", "PROVIDERS", "add_reference_provider", "set_compute"]


def _no_check(config: Mapping[str, Any], registry) -> list[tuple[str, str]]:
    return []


@dataclass(frozen=True)
class ReferenceProvider:
    """A source of reference fronts.

    ``check(config, registry)`` returns ``(field, reason)`` pairs for a
    configuration (its defaults filled in) that cannot work; ``registry`` may
    be None, when only the values are checked. ``description`` is the
    report's one-line account of the front.
    """

    name: str
    defaults: dict[str, Any] = field(default_factory=dict)
    compute: Callable[..., tuple[Any, Any]] | None = None
    check: Callable[[Mapping[str, Any], Any], list[tuple[str, str]]] = _no_check
    description: str = ""
    after_runs: bool = False


def _needs_algorithm(provider: str, algorithm: str, registry) -> list[tuple[str, str]]:
    if registry is not None and algorithm not in registry.names("algorithm"):
        return [
            (
                "",
                f"provider {provider!r} needs the algorithm {algorithm!r}, "
                "which is not registered in this workspace",
            )
        ]
    return []


def _check_lattice(config, registry) -> list[tuple[str, str]]:
    levels = config["levels"]
    reasons = []
    if isinstance(levels, bool) or not isinstance(levels, int) or levels < 2:
        reasons.append(("levels", f"must be an integer of at least 2, got {levels!r}"))
    return reasons + _needs_algorithm("lattice", "lattice", registry)


def _check_suite(config, registry) -> list[tuple[str, str]]:
    # The suite's members carry this provider in their own configuration (with the
    # suite, member, encoding and front file's SHA-256); a study does not name it.
    return [
        (
            "",
            'provider "suite" comes with [problems] suite = "pathbench-v1", not from '
            "reference_front; name lattice, sweep or union for the other problems",
        )
    ]


#: The providers by name, in the order error messages list them.
PROVIDERS: dict[str, ReferenceProvider] = {}


def add_reference_provider(provider: ReferenceProvider) -> None:
    """Add ``provider`` to :data:`PROVIDERS`; a name taken by another provider is an error."""
    existing = PROVIDERS.get(provider.name)
    if existing is not None and existing != provider:
        raise ValueError(f"two reference-front providers named {provider.name!r}")
    PROVIDERS[provider.name] = provider


def set_compute(name: str, compute: Callable[..., tuple[Any, Any]]) -> None:
    """Give the provider ``name`` of :data:`PROVIDERS` its ``compute``."""
    PROVIDERS[name] = dataclasses.replace(PROVIDERS[name], compute=compute)


for _provider in (
    ReferenceProvider(
        "lattice",
        {"levels": 201},
        None,
        _check_lattice,
        "the exact (length, danger) front of each problem on a lattice of ordinates",
    ),
    ReferenceProvider(
        "union",
        {},
        None,
        _no_check,
        "the non-dominated union of every run's final front, per problem",
        after_runs=True,
    ),
    ReferenceProvider(
        "sweep",
        {"levels": 64, "sides": 64},
        None,
        _no_check,  # parameters of danger-sweep
        "the best-known front of free paths, from shortest paths under a sweep of danger caps",
    ),
    ReferenceProvider(
        "suite",
        {},
        None,
        _check_suite,
        "the reference front stored with each member of a frozen suite",
    ),
):
    add_reference_provider(_provider)
