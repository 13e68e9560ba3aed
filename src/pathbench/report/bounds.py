"""The report's view of certified bounds: each problem's ``hv_upper``, the HV ratio of its
runs to it, and the check that nothing stored lies above it.

A problem whose reference provider states ``hv_upper`` (a proven upper bound of the
hypervolume any feasible point set can reach at the problem's reference point; see
:func:`~pathbench.report.data.hv_upper_of`) gets, beside the HV ratio to its reference
front, the HV ratio of each run to the bound, ``HV(run) / hv_upper``, and the reference
front's own certified gap ``1 - HV(reference) / hv_upper``. A bound is proven, so a
feasible front above it is an error of the bound or of the front: every successful run
and every reference front whose hypervolume, recomputed from the stored points, exceeds
``hv_upper`` by more than :data:`~pathbench.report.data.BOUND_TOLERANCE` (relative) is
listed at the top of the report, and ``pathbench report`` ends with status 1.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from .. import indicators
from .data import (
    BOUND_LABEL,
    BOUND_RATIO,
    BOUND_TOLERANCE,
    ScenarioData,
    hv_upper_of,
    problem_labels,
)
from .formats import DASH, Table, fmt

__all__ = [
    "NO_BOUND",
    "with_bound_ratios",
    "reference_hv",
    "bounds_table",
    "bound_violations",
    "violations_table",
]

#: What a table says of a problem whose provider states no bound.
NO_BOUND = "no bound"
#: What the violations table names a problem's reference front by, in place of a run.
REFERENCE_ROW = "(reference front)"


def with_bound_ratios(results, tidy: pd.DataFrame) -> pd.DataFrame:
    """``tidy`` with a :data:`BOUND_RATIO` row per successful run of each problem that has a
    bound: its hypervolume (the store's, at the problem's reference point) over ``hv_upper``."""
    bounds = {
        label: bound
        for label in problem_labels(results)
        if (bound := hv_upper_of(results, label)) is not None
    }
    if not bounds or (tidy["indicator"] == BOUND_RATIO).any():
        return tidy
    hv = tidy[(tidy["indicator"] == "hv") & tidy["problem"].isin(list(bounds))]
    if hv.empty:
        return tidy
    rows = hv.assign(
        indicator=BOUND_RATIO,
        value=hv["value"].to_numpy(dtype=float) / hv["problem"].map(bounds).to_numpy(dtype=float),
    )
    return pd.concat([tidy, rows[tidy.columns]], ignore_index=True)


def reference_hv(data: ScenarioData) -> float:
    """The hypervolume of ``data``'s reference front at its reference point (NaN without a
    reference front or a reference point)."""
    if data.reference is None or not data.ref:
        return float("nan")
    return float(indicators.hypervolume(data.reference, data.ref))


def _medians(tidy: pd.DataFrame, indicator: str) -> Mapping[tuple[str, str], float]:
    rows = tidy[(tidy["indicator"] == indicator) & tidy["value"].notna()]
    return rows.groupby(["problem", "algorithm"])["value"].median().to_dict()


def bounds_table(datas: Mapping[str, ScenarioData], tidy: pd.DataFrame) -> Table | None:
    """Per problem and algorithm: the median HV ratio to the reference front and to
    ``hv_upper`` (and the largest to ``hv_upper``), beside the problem's reference
    hypervolume, its bound and the reference's certified gap. None when no problem has a
    reference front or a bound."""
    if not any(d.hv_upper is not None or d.reference is not None for d in datas.values()):
        return None
    to_reference = _medians(tidy, "hv_ratio")
    to_bound = _medians(tidy, BOUND_RATIO)
    largest = (
        tidy[(tidy["indicator"] == BOUND_RATIO) & tidy["value"].notna()]
        .groupby(["problem", "algorithm"])["value"]
        .max()
        .to_dict()
    )
    rows = []
    for label, data in datas.items():
        ref_hv = reference_hv(data)
        bound = data.hv_upper if data.hv_upper is not None else float("nan")
        gap = 1.0 - ref_hv / bound if data.hv_upper is not None else float("nan")
        for a in data.algorithms:
            rows.append(
                {
                    "problem": label,
                    "reference_hv": ref_hv,
                    "hv_upper": bound,
                    "reference_gap": gap,
                    "algorithm": a,
                    "runs_ok": data.n_ok(a),
                    "hv_ratio_median": to_reference.get((label, a), float("nan")),
                    "hv_upper_ratio_median": to_bound.get((label, a), float("nan")),
                    "hv_upper_ratio_max": largest.get((label, a), float("nan")),
                }
            )
    frame = pd.DataFrame(rows)
    bounded = frame["hv_upper"].notna().to_numpy()

    def bound_cells(values, digits: int = 4, percent: bool = False) -> list[str]:
        return [
            (f"{fmt(100 * v, digits)} %" if percent and not np.isnan(v) else fmt(v, digits))
            if has
            else NO_BOUND
            for v, has in zip(values, bounded, strict=True)
        ]

    display = pd.DataFrame(
        {
            "problem": frame["problem"],
            "reference HV": [
                fmt(v) if not np.isnan(v) else "no reference front" for v in frame["reference_hv"]
            ],
            "hv_upper": bound_cells(frame["hv_upper"]),
            "certified gap of the reference": bound_cells(frame["reference_gap"], 3, True),
            "algorithm": frame["algorithm"],
            "runs ok": [str(n) for n in frame["runs_ok"]],
            "HV ratio to the reference (median)": [fmt(v) for v in frame["hv_ratio_median"]],
            f"{BOUND_LABEL} (median)": bound_cells(frame["hv_upper_ratio_median"]),
            f"{BOUND_LABEL} (largest)": bound_cells(frame["hv_upper_ratio_max"]),
        }
    )
    n_bounded = int(frame.loc[bounded, "problem"].nunique())
    return Table(
        name="hv-ratios",
        title="HV ratio to the reference front and to the certified bound hv_upper, per problem",
        data=frame,
        display=display,
        note="Over the successful runs, at each problem's own reference point. HV ratio to "
        "the reference: the run's hypervolume over the reference front's (above 1 where a "
        "run beats the reference). HV ratio to hv_upper: the run's hypervolume over "
        "hv_upper, a proven upper bound of the hypervolume any feasible point set reaches "
        "there, so no run can pass 1; the certified gap of the reference, 1 − HV(reference) "
        "/ hv_upper, bounds how far the reference front is from the best reachable. "
        f"{NO_BOUND}: the problem's reference provider states no bound. "
        f"{n_bounded} of {frame['problem'].nunique()} problems have a bound; a run or a "
        "reference front above its bound is listed at the top of the report.",
    )


def bound_violations(datas: Mapping[str, ScenarioData]) -> pd.DataFrame:
    """Every successful run, and every reference front, whose hypervolume (recomputed from
    its stored points at the problem's reference point) exceeds its problem's ``hv_upper``
    by more than :data:`BOUND_TOLERANCE`, relative: problem, algorithm, run (-1 for a
    reference front), hv, hv_upper and the excess ``hv / hv_upper - 1``."""
    rows = []
    for label, data in datas.items():
        bound = data.hv_upper
        if bound is None or not data.ref:
            continue
        limit = bound * (1.0 + BOUND_TOLERANCE)
        ref_hv = reference_hv(data)
        if not np.isnan(ref_hv) and ref_hv > limit:
            rows.append((label, REFERENCE_ROW, -1, ref_hv, bound))
        for a in data.algorithms:
            for run, F in data.fronts_by_run(a).items():
                hv = float(indicators.hypervolume(F, data.ref)) if len(F) else 0.0
                if hv > limit:
                    rows.append((label, a, int(run), hv, bound))
    frame = pd.DataFrame(rows, columns=["problem", "algorithm", "run", "hv", "hv_upper"])
    frame["excess"] = frame["hv"] / frame["hv_upper"] - 1.0
    return frame


def violations_table(frame: pd.DataFrame) -> Table:
    """The table of :func:`bound_violations`."""
    display = pd.DataFrame(
        {
            "problem": frame["problem"],
            "algorithm": frame["algorithm"],
            "run": [str(r) if r >= 0 else DASH for r in frame["run"]],
            "HV": [fmt(v, 10) for v in frame["hv"]],
            "hv_upper": [fmt(v, 10) for v in frame["hv_upper"]],
            "HV / hv_upper − 1": [f"{v:.3e}" for v in frame["excess"]],
        }
    )
    return Table(
        name="hv-above-bound",
        title="Hypervolumes above the certified bound hv_upper",
        data=frame,
        display=display,
        note=f"HV recomputed from the stored front at the problem's reference point; "
        f"listed when above hv_upper by more than {BOUND_TOLERANCE:g} (relative). "
        f"{REFERENCE_ROW}: the problem's stored reference front (no run).",
    )
