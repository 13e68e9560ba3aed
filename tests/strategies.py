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
