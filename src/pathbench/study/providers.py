"""Providers of reference fronts: the table that ``reference_front`` in a study names.

A provider is one :class:`ReferenceProvider`: its name, its parameters with
their defaults, a check of the values a study gives them, and a
``compute(registry, entry, config)`` that returns ``(X, F)``, the reference
front of one problem entry (rows of ``F`` sorted by the first objective).
A provider ``after_runs`` depends on the runs themselves and is computed
after them (``union``, see :mod:`pathbench.study.references`).

pathbench's own, in :data:`PROVIDERS`: ``union`` (the non-dominated union of
every run's final front) and ``suite`` (a frozen suite member's stored
front, configured by the suite's members, never by a study's
``reference_front``; its ``compute`` comes from
:mod:`pathbench.study.references`, :func:`set_compute`). Plugins add theirs
with :meth:`Registry.add_reference_provider
<pathbench.registry.Registry.add_reference_provider>` (a path plugin's exact
lattice front, say); study validation and the runner read
:meth:`Registry.reference_providers
<pathbench.registry.Registry.reference_providers>`. :func:`algorithm_front`
is the front of one seeded run of a registered algorithm, the usual
``compute`` of a provider that an algorithm plugin adds.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "ReferenceProvider",
    "PROVIDERS",
    "add_reference_provider",
    "algorithm_front",
    "needs_algorithm",
    "set_compute",
]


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


def needs_algorithm(provider: str, algorithm: str, registry) -> list[tuple[str, str]]:
    """The reason a provider that runs ``algorithm`` cannot work in ``registry``, if any."""
    if registry is not None and algorithm not in registry.names("algorithm"):
        return [
            (
                "",
                f"provider {provider!r} needs the algorithm {algorithm!r}, "
                "which is not registered in this workspace",
            )
        ]
    return []


def algorithm_front(registry, entry, algorithm: str, **params) -> tuple[Any, Any]:
    """``(X, F)`` of one run (seed 0) of ``algorithm`` with ``params`` on ``entry``'s problem,
    sorted by the first objective, then the second."""
    problem = registry.load_problem(entry.name, **entry.overrides)
    result = registry.load_algorithm(algorithm, **params).run(problem, seed=0)
    F = np.asarray(result.F, dtype=np.float64).reshape(-1, 2)
    X = np.asarray(result.X, dtype=np.float64)
    X = X.reshape(F.shape[0], -1) if F.shape[0] else np.empty((0, problem.n_var))
    order = np.lexsort((F[:, 1], F[:, 0]))
    return X[order], F[order]


def _check_suite(config, registry) -> list[tuple[str, str]]:
    # The suite's members carry this provider in their own configuration (with the
    # suite, member and front file's SHA-256); a study does not name it.
    others = sorted(set(registry.reference_providers() if registry else PROVIDERS) - {"suite"})
    return [
        (
            "",
            'provider "suite" comes with [problems] suite = "<name>", not from '
            f"reference_front; name one of {', '.join(others)} for the other problems",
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
        "union",
        {},
        None,
        _no_check,
        "the non-dominated union of every run's final front, per problem",
        after_runs=True,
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
