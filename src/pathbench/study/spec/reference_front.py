"""``reference_front``: where each problem's reference front comes from (a provider)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from ...errors import check_known_keys, did_you_mean
from ..providers import PROVIDERS, ReferenceProvider
from ._base import Reasons, type_name
from .model import ProblemEntry

if TYPE_CHECKING:
    from ...registry import Registry

__all__ = ["REFERENCE_PROVIDERS", "parse_reference_front", "study_reference"]

#: pathbench's own providers of reference fronts by name (see :mod:`pathbench.study.providers`);
#: a registry adds its plugins' (:meth:`~pathbench.registry.Registry.reference_providers`).
REFERENCE_PROVIDERS = PROVIDERS


def providers_of(registry: Registry | None) -> dict[str, ReferenceProvider]:
    """The providers a study can name: ``registry``'s, else those of the workspace's registry."""
    if registry is None:
        from ...registry import get_registry

        registry = get_registry()
    return registry.reference_providers()


WHERE = "reference_front"


def _as_table(value: Any, known: Sequence[str], reasons: Reasons) -> dict[str, Any] | None:
    """A provider name or a table, as a table holding ``provider``; None after a reason."""
    if isinstance(value, str):
        return {"provider": value}
    if not isinstance(value, dict):
        reasons.add(
            WHERE,
            "must be a provider's name or a table with provider and its parameters "
            f"(known providers: {', '.join(known)}), got {type_name(value)}",
        )
        return None
    if "provider" not in value:
        reasons.add(
            f"{WHERE}.provider",
            "is missing: name one of " + ", ".join(repr(p) for p in known),
        )
        return None
    return dict(value)


def parse_reference_front(
    value: Any, registry: Registry | None, reasons: Reasons
) -> dict[str, Any] | None:
    """A provider's name (``"union"``) or a table with ``provider`` and its parameters, made
    explicit."""
    if value is None:
        return None
    providers = providers_of(registry)
    table = _as_table(value, list(providers), reasons)
    if table is None:
        return None
    provider = table.pop("provider")
    if provider not in providers:
        hint = did_you_mean(provider, providers)  # "" for a provider that is no string
        reasons.add(
            f"{WHERE}.provider" if isinstance(value, dict) else WHERE,
            f"unknown reference-front provider {provider!r}{hint} (known: {', '.join(providers)})",
        )
        return None
    defaults = providers[provider].defaults
    reasons.extend_sourced(
        check_known_keys(table, defaults, what=f"parameter of provider {provider!r}", where=WHERE)
    )
    out: dict[str, Any] = {"provider": provider}
    for key, default in defaults.items():
        out[key] = table.get(key, default)
    for key, reason in providers[provider].check(out, registry):
        reasons.add(f"{WHERE}.{key}" if key else WHERE, reason)
    return out


def study_reference(
    value: Any, problems: Sequence[ProblemEntry], registry: Registry | None, reasons: Reasons
) -> dict[str, Any] | None:
    """The study's ``reference_front``; without one, the marker of the suites whose members
    bring their own references."""
    reference = parse_reference_front(value, registry, reasons)
    suite_names = sorted({p.reference["suite"] for p in problems if p.reference is not None})
    if reference is None and suite_names:
        # The members bring their own references; the study says where they come from.
        reference = {"provider": "suite", "suite": ", ".join(suite_names)}
    return reference
