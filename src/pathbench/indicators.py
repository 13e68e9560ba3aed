"""Quality indicators of fronts: hypervolume, set coverage, spacing, IGD+.

All objectives are minimised. A front is an array of shape ``(n, k)`` (``k = 2``
for the path problem) of objective vectors; it may be empty, and an empty
list or an array of shape ``(0,)`` is read as the empty front. Every function
validates its input: a wrong shape or a value that is not finite raises a
``ValueError`` that names the argument and the offending index.

Edge cases, as docs/metrics.md defines them:

==============  ==========================================================
indicator       empty front / one point / duplicates / beyond reference
==============  ==========================================================
hypervolume     0.0 / its rectangle / counted once / contributes nothing
coverage        C(∅, B) = 0, C(A, ∅) = NaN / — / each point of B counts
spacing         NaN for fewer than two points; duplicates have d_i = 0
igd_plus        NaN (no nearest member exists) / — / each z of Z counts
==============  ==========================================================
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import moocore
import numpy as np
from scipy.spatial import KDTree

from .errors import UnknownNameError

__all__ = [
    "hypervolume",
    "coverage",
    "spacing",
    "igd_plus",
    "front_size",
    "hv_ratio",
    "Indicator",
    "IndicatorInfo",
    "IndicatorContext",
    "INDICATORS",
    "MINIMISE",
    "MAXIMISE",
    "canonical_name",
    "ALIASES",
    "indicator_info",
    "higher_is_better",
]


# -- validation ----------------------------------------------------------------


def _to_array(x, name: str) -> np.ndarray:
    try:
        return np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: cannot be read as an array of numbers ({exc})") from None


def _as_front(F, name: str, n_obj: int | None = None) -> np.ndarray:
    """``F`` as a float array of shape ``(n, k)``, or a ValueError naming ``name``.

    An empty 1-D input is the empty front with ``n_obj`` (default 2) columns.
    """
    A = _to_array(F, name)
    if A.size == 0 and A.ndim <= 1:
        A = A.reshape(0, n_obj if n_obj is not None else 2)
    if A.ndim != 2:
        raise ValueError(f"{name}: must have shape (n, k), got shape {A.shape}")
    if A.shape[1] == 0:
        raise ValueError(f"{name}: must have at least one objective, got shape {A.shape}")
    if n_obj is not None and A.shape[1] != n_obj:
        raise ValueError(f"{name}: has {A.shape[1]} objectives where {n_obj} are expected")
    _check_finite(A, name)
    return A


def _as_fronts(**named) -> list[np.ndarray]:
    """Several fronts with one common number of objectives, taken from the first 2-D one."""
    arrays = {name: _to_array(x, name) for name, x in named.items()}
    n_obj = next((a.shape[1] for a in arrays.values() if a.ndim == 2), None)
    return [_as_front(a, name, n_obj) for name, a in arrays.items()]


def _as_point(p, name: str, n_obj: int) -> np.ndarray:
    v = _to_array(p, name)
    if v.shape != (n_obj,):
        raise ValueError(f"{name}: must have shape ({n_obj},), got shape {v.shape}")
    _check_finite(v, name)
    return v


def _check_finite(A: np.ndarray, name: str) -> None:
    bad = ~np.isfinite(A)
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ValueError(
            f"{name}[{', '.join(map(str, index))}] is {A[index]}; values must be finite"
            f" ({int(bad.sum())} non-finite value(s) in all)"
        )


_BLOCK_ELEMENTS = 1 << 22

# -- indicators ----------------------------------------------------------------


def hypervolume(F, ref) -> float:
    """Area (volume) weakly dominated by the front ``F`` and bounded by ``ref``.

    Points that do not strictly dominate ``ref`` (some ``f_k >= r_k``)
    contribute nothing and are dropped before the exact computation by
    moocore; an empty front, or one with no such point, has 0.0. Order and
    duplicates do not change the value.
    """
    r, F = _to_array(ref, "ref"), _to_array(F, "F")
    F = _as_front(F, "F", r.shape[0] if r.ndim == 1 and F.ndim < 2 else None)
    r = _as_point(r, "ref", F.shape[1])
    inside = F[np.all(F < r, axis=1)]
    if inside.shape[0] == 0:
        return 0.0
    return float(moocore.hypervolume(np.ascontiguousarray(inside), ref=r))


def _weakly_dominated_by(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Mask over the rows of ``B``: True where some row of ``A`` is ``<=`` in every objective."""
    if A.shape[0] == 0 or B.shape[0] == 0:
        return np.zeros(B.shape[0], dtype=bool)
    if A.shape[1] == 2:
        # Sweep: among the points of A whose first objective is <= b's, the
        # smallest second objective decides.
        order = np.argsort(A[:, 0], kind="stable")
        first = A[order, 0]
        best_second = np.minimum.accumulate(A[order, 1])
        count = np.searchsorted(first, B[:, 0], side="right")
        covered = count > 0
        covered[covered] = best_second[count[covered] - 1] <= B[covered, 1]
        return covered
    return np.all(A[:, None, :] <= B[None, :, :], axis=2).any(axis=0)


def coverage(A, B) -> float:
    """Zitzler's set coverage ``C(A, B)``: share of ``B`` weakly dominated by ``A``.

    A point ``b`` is covered when some ``a`` has ``a_k <= b_k`` for every k
    (so equal points cover each other). In ``[0, 1]``; ``C(A, A) = 1`` for a
    non-empty ``A``; not symmetric. NaN when ``B`` is empty, 0.0 when only
    ``A`` is. Duplicated points of ``B`` each count.
    """
    A, B = _as_fronts(A=A, B=B)
    if B.shape[0] == 0:
        return float("nan")
    return float(_weakly_dominated_by(A, B).mean())


def _normalised(F: np.ndarray, normalise) -> np.ndarray:
    try:
        lower, upper = normalise
    except (TypeError, ValueError):
        raise ValueError(
            "normalise: must be None or a pair (lower, upper) of bound arrays"
        ) from None
    k = F.shape[1]
    lower = _as_point(lower, "normalise.lower", k)
    upper = _as_point(upper, "normalise.upper", k)
    span = upper - lower
    if np.any(span <= 0):
        j = int(np.argmax(span <= 0))
        raise ValueError(
            f"normalise: upper[{j}] = {upper[j]} must be greater than lower[{j}] = {lower[j]}"
        )
    return (F - lower) / span


def spacing(F, normalise=None) -> float:
    """Schott's spacing: spread of the L1 distances to the nearest neighbour.

    ``d_i = min_{j != i} sum_k |f_k(i) - f_k(j)|`` and
    ``SP = sqrt(sum_i (mean(d) - d_i)^2 / (n - 1))``. 0 for evenly spaced
    fronts; NaN for fewer than two points. A duplicated point has ``d_i = 0``.
    With ``normalise = (lower, upper)`` each objective is first mapped by
    ``(f - lower) / (upper - lower)`` (points outside the bounds are not clipped).
    """
    F = _as_front(F, "F")
    if normalise is not None:
        F = _normalised(F, normalise)
    n = F.shape[0]
    if n < 2:
        return float("nan")
    # The nearest neighbour of a point other than itself is the second hit;
    # for a duplicate both hits are at distance 0, whichever comes first.
    distances, _ = KDTree(F).query(F, k=2, p=1)
    d = np.asarray(distances)[:, 1]
    return float(np.sqrt(np.sum((d - d.mean()) ** 2) / (n - 1)))


def igd_plus(F, reference) -> float:
    """Inverted generational distance plus of ``F`` against a reference front.

    The mean over the points ``z`` of ``reference`` of
    ``min_{f in F} sqrt(sum_k max(f_k - z_k, 0)^2)``. Nonnegative; 0 when
    every reference point is weakly dominated by a point of ``F``. NaN when
    ``F`` is empty (no nearest member exists); the reference front must not
    be empty. Duplicated reference points each count.
    """
    F, Z = _as_fronts(F=F, reference=reference)
    if Z.shape[0] == 0:
        raise ValueError("reference: the reference front is empty; IGD+ needs at least one point")
    if F.shape[0] == 0:
        return float("nan")
    nearest = np.empty(Z.shape[0])
    # Reference points in blocks, so that memory stays bounded for large fronts.
    block = max(1, _BLOCK_ELEMENTS // (F.shape[0] * F.shape[1]))
    for start in range(0, Z.shape[0], block):
        excess = np.maximum(F[None, :, :] - Z[start : start + block, None, :], 0.0)
        distance = np.sqrt(np.einsum("zfk,zfk->zf", excess, excess))
        nearest[start : start + block] = distance.min(axis=1)
    return float(nearest.mean())


def front_size(F) -> int:
    """Number of points of the front (0 for the empty front)."""
    return int(_as_front(F, "F").shape[0])


def hv_ratio(F, ref, reference) -> float:
    """Hypervolume of ``F`` divided by that of a reference front, both bounded by ``ref``."""
    whole = hypervolume(reference, ref)
    if whole <= 0:
        raise ValueError("reference: has no point strictly dominating ref, so its hypervolume is 0")
    return hypervolume(F, ref) / whole


# -- metadata ------------------------------------------------------------------

MINIMISE = "minimise"
MAXIMISE = "maximise"
#: What a per-run indicator may need beside the run's front.
NEEDS = ("ref", "reference_front")


@dataclass(frozen=True)
class IndicatorContext:
    """What a per-run indicator may read beside the front: the study's reference point
    (``ref``), and the problem's reference front with its hypervolume at ``ref`` (None
    while it is not known, or when the study has none)."""

    ref: np.ndarray | None = None
    reference_front: np.ndarray | None = None
    reference_hv: float | None = None


@dataclass(frozen=True)
class Indicator:
    """One quality indicator: what a study records per run and a report shows.

    ``name`` is the one name of the quantity (in study files, stores, tidy
    frames and reports); ``label`` is how a table heads it; ``direction``
    is ``"minimise"`` or ``"maximise"``, or None for a binary indicator such
    as coverage, whose direction depends on the order of its two arguments.
    ``compute(F, context)`` is the per-run value of a final front ``F`` (None
    for an indicator that is not per run); ``needs`` names what it reads from
    the :class:`IndicatorContext` (``"ref"``, ``"reference_front"``): an
    indicator that needs the reference front is recorded only in studies
    that have one, once that front is known. ``function`` is the plain
    function of :mod:`pathbench.indicators` it computes.
    """

    name: str
    function: Callable[..., float]
    direction: str | None
    description: str
    label: str = ""
    compute: Callable[[np.ndarray, IndicatorContext], float] | None = None
    needs: tuple[str, ...] = ()
    aliases: tuple[str, ...] = ()

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ValueError("an indicator needs a non-empty name")
        if self.direction not in (MINIMISE, MAXIMISE, None):
            raise ValueError(
                f"indicator {self.name!r}: direction must be {MINIMISE!r} or {MAXIMISE!r},"
                f" got {self.direction!r}"
            )
        unknown = [n for n in self.needs if n not in NEEDS]
        if unknown:
            raise ValueError(
                f"indicator {self.name!r}: needs {unknown[0]!r}, which is not one of"
                f" {', '.join(NEEDS)}"
            )
        if not self.label:
            object.__setattr__(self, "label", self.name)

    @property
    def higher_is_better(self) -> bool | None:
        return None if self.direction is None else self.direction == MAXIMISE

    @property
    def needs_reference_front(self) -> bool:
        return "reference_front" in self.needs


#: Kept for code written against the earlier name.
IndicatorInfo = Indicator


def _per_run_hv(F, context: IndicatorContext) -> float:
    return hypervolume(F, context.ref)


def _per_run_spacing(F, context: IndicatorContext) -> float:
    return spacing(F) if np.asarray(F).shape[0] >= 2 else float("nan")


def _per_run_front_size(F, context: IndicatorContext) -> float:
    return float(front_size(F))


def _per_run_igd_plus(F, context: IndicatorContext) -> float:
    Z = context.reference_front
    F = np.asarray(F, dtype=np.float64).reshape(-1, 2)
    return igd_plus(F, Z) if Z is not None and Z.shape[0] else float("nan")


def _per_run_hv_ratio(F, context: IndicatorContext) -> float:
    whole = context.reference_hv
    if whole is None or not whole > 0:
        return float("nan")
    return hypervolume(F, context.ref) / whole


#: The built-in indicators, in the order reports show them. Every registry starts
#: with these (see :meth:`pathbench.registry.Registry.add_indicator` for more).
INDICATORS: dict[str, Indicator] = {
    info.name: info
    for info in [
        Indicator(
            "hv",
            hypervolume,
            MAXIMISE,
            "hypervolume: area dominated by the front and bounded by a reference point",
            label="hypervolume",
            compute=_per_run_hv,
            needs=("ref",),
            aliases=("hypervolume",),
        ),
        Indicator(
            "hv_ratio",
            hv_ratio,
            MAXIMISE,
            "hypervolume relative to that of a reference front",
            label="HV ratio",
            compute=_per_run_hv_ratio,
            needs=("ref", "reference_front"),
        ),
        Indicator(
            "igd_plus",
            igd_plus,
            MINIMISE,
            "mean dominance-aware distance from a reference front to the front",
            label="IGD+",
            compute=_per_run_igd_plus,
            needs=("reference_front",),
            aliases=("igd+",),
        ),
        Indicator(
            "spacing",
            spacing,
            MINIMISE,
            "spread of nearest-neighbour L1 distances along the front (Schott)",
            label="spacing SP",
            compute=_per_run_spacing,
            aliases=("sp",),
        ),
        Indicator(
            "front_size",
            front_size,
            MAXIMISE,
            "number of points of the front",
            label="front size",
            compute=_per_run_front_size,
        ),
        Indicator(
            "coverage",
            coverage,
            None,
            "share of one front weakly dominated by another (Zitzler's C)",
            label="C",
            aliases=("c",),
        ),
    ]
}

#: Other spellings accepted wherever an indicator name is looked up
#: (``hypervolume`` is the earlier name of ``hv``).
ALIASES: dict[str, str] = {
    alias: info.name for info in INDICATORS.values() for alias in info.aliases
}


def canonical_name(name: str, table: Mapping[str, Indicator] | None = None) -> str:
    """The indicator name that ``name`` (any case, or an alias) stands for; unchanged if none."""
    table = INDICATORS if table is None else table
    if not isinstance(name, str):
        return name
    if name in table:
        return name
    lowered = name.lower()
    if lowered in table:
        return lowered
    for info in table.values():
        if lowered in info.aliases:
            return info.name
    return name


def indicator_info(name: str, table: Mapping[str, Indicator] | None = None) -> Indicator:
    """The indicator of a name or alias; UnknownNameError otherwise.

    ``table`` is a registry's indicators (default: the built-ins).
    """
    table = INDICATORS if table is None else table
    key = canonical_name(name, table)
    try:
        return table[key]
    except (KeyError, TypeError):
        aliases = [a for info in table.values() for a in info.aliases]
        raise UnknownNameError("indicator", str(name), [*table, *aliases]) from None


def higher_is_better(name: str, table: Mapping[str, Indicator] | None = None) -> bool:
    """Whether a larger value of the indicator ``name`` is better.

    Raises UnknownNameError (with the closest name) for an unknown
    indicator, and ValueError for a binary indicator (coverage), whose
    direction depends on which front comes first.
    """
    info = indicator_info(name, table)
    if info.higher_is_better is None:
        raise ValueError(
            f"indicator {info.name!r} compares two fronts; C(A, B) is better for A when"
            " larger, so it has no single direction"
        )
    return info.higher_is_better
