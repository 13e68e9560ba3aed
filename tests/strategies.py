"""Hypothesis strategies shared by the property tests (one section per subject)."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

# -- objective vectors and fronts -------------------------------------------

finite = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False, allow_infinity=False)
small_ints = st.integers(min_value=0, max_value=5).map(float)


def objective_arrays(min_rows: int = 0, max_rows: int = 30, n_obj: int = 2, elements=None):
    """Arrays of shape (n, n_obj); coarse integer values by default so ties and duplicates occur."""
    elements = elements if elements is not None else st.one_of(small_ints, finite)
    return st.integers(min_rows, max_rows).flatmap(
        lambda n: hnp.arrays(np.float64, (n, n_obj), elements=elements)
    )


def vectors(n_obj: int = 2):
    return hnp.arrays(np.float64, (n_obj,), elements=st.one_of(small_ints, finite))


# -- indicators and statistics ----------------------------------------------

integral = st.integers(min_value=-20, max_value=20).map(float)


@st.composite
def fronts_with_reference(draw, min_rows: int = 0, max_rows: int = 30, n_obj: int = 2):
    """A front and a reference point near its upper corner, so that some points may lie beyond it."""
    F = draw(objective_arrays(min_rows, max_rows, n_obj))
    top = F.max(axis=0) if F.shape[0] else np.zeros(n_obj)
    shift = draw(hnp.arrays(np.float64, (n_obj,), elements=st.floats(-3.0, 10.0)))
    return F, top + shift


def samples(min_size: int = 0, max_size: int = 25):
    """Samples of indicator values; coarse values mixed with wide ones so that ties occur."""
    values = st.one_of(st.integers(0, 4).map(float), st.floats(-1e3, 1e3, allow_nan=False))
    return st.lists(values, min_size=min_size, max_size=max_size).map(np.array)


def pvalue_arrays(max_size: int = 20):
    """Arrays of p-values in [0, 1], with repeated values and the bounds themselves."""
    p = st.one_of(st.sampled_from([0.0, 0.01, 0.05, 0.5, 1.0]), st.floats(0.0, 1.0))
    return st.lists(p, min_size=0, max_size=max_size).map(np.array)
