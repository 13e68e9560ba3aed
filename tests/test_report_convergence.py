"""The convergence curves: a finished run keeps its final value in the quantiles."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from pathbench.report.figures import column_quantiles, step_quantiles


@st.composite
def monotone_curves(draw):
    """1 to 8 step curves, each with increasing x and non-decreasing y, of various lengths."""
    curves = []
    for _ in range(draw(st.integers(1, 8))):
        n = draw(st.integers(1, 12))
        dx = draw(st.lists(st.integers(1, 50), min_size=n, max_size=n))
        dy = draw(st.lists(st.floats(0.0, 10.0), min_size=n, max_size=n))
        start = draw(st.integers(0, 100))
        curves.append((start + np.cumsum(dx).astype(float), np.cumsum(dy)))
    return curves


@given(monotone_curves())
def test_quantiles_of_monotone_curves_are_monotone(curves):
    """When every run's curve is non-decreasing (and at its lowest, 0, before its first
    point), so is every quantile curve over the runs."""
    grid, quantiles = step_quantiles(curves, before=0.0)
    assert grid.size and np.all(np.diff(grid) > 0)
    for q in quantiles:
        defined = q[~np.isnan(q)]
        assert np.all(np.diff(defined) >= -1e-9 * max(1.0, np.abs(defined).max()))


def test_a_finished_run_keeps_its_final_value():
    """A short run that ended high still counts at the tail of a longer run."""
    short = (np.array([10.0, 20.0]), np.array([5.0, 100.0]))
    long = (np.array([10.0, 20.0, 40.0]), np.array([1.0, 2.0, 3.0]))
    grid, (median,) = step_quantiles([short, long], quantiles=(0.5,))
    assert grid.tolist() == [10.0, 20.0, 40.0]
    np.testing.assert_allclose(median, [3.0, 51.0, 51.5])


def test_before_its_first_point_a_run_counts_as_before():
    late = (np.array([30.0]), np.array([7.0]))
    early = (np.array([10.0]), np.array([1.0]))
    grid, (median,) = step_quantiles([late, early], quantiles=(0.5,))
    np.testing.assert_allclose(median, [1.0, 4.0])  # undefined: left out
    grid, (median,) = step_quantiles([late, early], quantiles=(0.5,), before=0.0)
    np.testing.assert_allclose(median, [0.5, 4.0])


@given(
    st.integers(min_value=1, max_value=9).flatmap(
        lambda rows: st.lists(
            st.lists(
                st.one_of(
                    st.just(float("nan")),
                    st.floats(-1e6, 1e6, allow_nan=False),
                    st.sampled_from([0.0, 1.0, 2.5]),
                ),
                min_size=rows,
                max_size=rows,
            ),
            min_size=1,
            max_size=6,
        )
    ),
    st.lists(st.floats(0.0, 1.0), min_size=1, max_size=4),
)
def test_column_quantiles_are_numpys(columns, quantiles):
    """All columns at once give the values of NumPy's nanquantile, one column at a time
    (a zero's sign may differ where 0.0 and -0.0 tie)."""
    values = np.array(columns, dtype=float).T
    values[0, np.isnan(values).all(axis=0)] = 1.0  # every column holds a number
    q = [*quantiles, 0.0, 0.25, 0.5, 0.75, 1.0]
    np.testing.assert_array_equal(
        column_quantiles(values, q), np.nanquantile(values, q, axis=0), strict=True
    )
