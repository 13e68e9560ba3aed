"""``parse_study``: the parsed TOML of a study, section by section, into a :class:`StudySpec`."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from ...errors import ValidationError
from ._base import Reasons, check_integers
from .algorithms import parse_algorithms
from .claims import parse_claims
from .indicators import check_reachable_references, parse_indicators
from .model import StudySpec
from .problems import parse_problems
from .reference_front import study_reference
from .settings import check_job_count, merge_study_table, parse_baseline, parse_settings

if TYPE_CHECKING:
    from ...registry import Registry

__all__ = ["parse_study"]


def parse_study(
    data: Mapping[str, Any], *, source: str = "<study>", registry: Registry | None = None
) -> StudySpec:
    """Validate the parsed TOML of a study; every reason is collected before raising."""
    reasons = Reasons(source)
    check_integers(data, "", reasons)
    if reasons:  # later checks would trip over such numbers
        raise ValidationError(list(reasons))
    data = merge_study_table(data, reasons)
    settings = parse_settings(data, reasons)
    floors: dict[str, tuple[float, float]] = {}
    problems = parse_problems(data, registry, reasons, floors)
    algorithms = parse_algorithms(data, settings.budget, registry, reasons)
    # Suite members bring their own reference points: the study's may then be left out.
    own_refs = bool(problems) and all(p.hv_ref is not None for p in problems)
    indicators = parse_indicators(data.get("indicators"), reasons, required=not own_refs)
    if not reasons:
        check_reachable_references(problems, indicators, floors, reasons)
    reference = study_reference(data.get("reference_front"), problems, registry, reasons)
    baseline = parse_baseline(data.get("baseline"), algorithms, reasons)
    claims = parse_claims(data.get("claims"), algorithms, reasons)
    check_job_count(settings.runs, len(problems), len(algorithms), reasons)
    if reasons:
        raise ValidationError(list(reasons))
    return StudySpec(
        name=settings.name,
        description=settings.description,
        problems=problems,
        algorithms=algorithms,
        runs=settings.runs,
        seed=settings.seed,
        timeout=float(settings.timeout) if settings.timeout is not None else None,
        indicators=indicators,
        reference_front=reference,
        baseline=baseline,
        claims=claims,
        source=source,
    )
