import os

import pytest
from hypothesis import HealthCheck, settings

# No deadline: a per-example time limit is a wall-clock assertion, and it fails on a
# loaded machine (speed is measured in benchmarks/, as ratios).
settings.register_profile(
    "default", deadline=None, max_examples=100, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("ci", parent=settings.get_profile("default"), derandomize=True)
settings.load_profile(
    os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "default")
)


@pytest.fixture(scope="session", autouse=True)
def compiled_kernels():
    """The path problem's compiled kernels, compiled (or loaded) once before any test.

    A fresh install has no compiled cache yet; without this, the first command
    line test that times its own start-up (Ctrl-C within seconds) would pay
    numba's first compilation in its subprocess. Nothing when numba is absent.
    """
    from pathbench_plugins.problems.path_planning import kernels

    kernels.warm_up()
