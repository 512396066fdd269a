"""Test configuration: strict floating point, headless matplotlib, seeded randomness."""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")
# The solvers do many small dense products; threaded BLAS on a shared 2-core machine makes
# each one ~40x slower (measured: 3 ms instead of 70 us per Jacobian), so tests use one thread.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import matplotlib

matplotlib.use("Agg", force=True)

import numpy as np
import pytest
from hypothesis import settings

settings.register_profile("saltation", deadline=None, max_examples=40, derandomize=True)
settings.load_profile("saltation")


@pytest.fixture(autouse=True)
def _strict_floating_point():
    """Every test runs with numpy raising on overflow, division by zero and invalid values."""
    old = np.seterr(all="raise")
    try:
        yield
    finally:
        np.seterr(**old)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


@pytest.fixture
def rng() -> np.random.Generator:
    """A seeded random generator."""
    return np.random.default_rng(20261214)
