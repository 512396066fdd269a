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


class Reproduction:
    """The suite's one ``saltation reproduce --quick`` run: its folder, CLI output and wall time, datasets."""

    def __init__(self, out, stdout: str, stderr: str, wall: float) -> None:
        import xarray as xr

        self.out, self.stdout, self.stderr, self.wall = out, stdout, stderr, wall
        with xr.open_dataset(out / "reproduction.nc", engine="h5netcdf") as ds:
            self.ds = ds.load()
        with xr.open_dataset(out / "eckhaus.nc", engine="h5netcdf") as ds:
            self.eckhaus = ds.load()

    def store(self, section: str):
        """The task store of one section (what its renderer reads)."""
        from saltation.reproduce import SECTIONS
        from saltation.sweeps._jobstore import TaskStore

        (s,) = [s for s in SECTIONS if s.name == section]
        return TaskStore(self.out / "sweeps", s.name, s.tasks(True))


@pytest.fixture(scope="session")
def reproduction(tmp_path_factory) -> Reproduction:
    """ONE ``saltation reproduce --quick`` for the whole suite.

    Every test that uses it is marked ``@pytest.mark.xdist_group("reproduce")``, and
    pytest runs with ``--dist loadgroup`` (pyproject.toml), so under xdist the tests
    of the group share one worker and the study runs once.
    """
    import contextlib
    import io
    import time

    from saltation.cli import main

    out = tmp_path_factory.mktemp("reproduction")
    stdout, stderr = io.StringIO(), io.StringIO()
    start = time.perf_counter()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        status = main(["reproduce", "--quick", "--out", str(out), "--workers", "2", "--no-progress"])
    wall = time.perf_counter() - start
    assert status == 0, stderr.getvalue()
    return Reproduction(out, stdout.getvalue(), stderr.getvalue(), wall)
