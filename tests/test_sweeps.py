"""The sweep engine: grids, store, resume after interrupts, failures, executors, progress.

Every sweep here computes real flat-bed linear theory (growth rate, frequency,
velocities) and is checked against direct calls of saltation.linear.
"""

from __future__ import annotations

import contextlib
import io
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from hypothesis import given
from hypothesis import strategies as st

from saltation import SaltationError, get_model, linear, unstable_bands
from saltation._status import Outcome
from saltation.sweeps import TASKS, SerialExecutor, SweepGrid, SweepStore, Task, run_sweep
from saltation.sweeps._progress import SweepProgress
from saltation.sweeps._store import DONE, FAILED, PENDING
from saltation.sweeps._tasks import linear_task

HERE = Path(__file__).resolve().parent
FRACTIONS = (0.2, 0.5, 0.8)
GRID = SweepGrid(models=("no", "symmetric"), J=(4.62, 4.75), band_fractions=FRACTIONS)
EPS = float(np.finfo(float).eps)


def identical(a: xr.Dataset, b: xr.Dataset) -> None:
    """Datasets equal in every value and attribute but the wall times and the time stamp."""
    a, b = a.drop_vars("elapsed"), b.drop_vars("elapsed")
    a.attrs.pop("history"), b.attrs.pop("history")
    xr.testing.assert_identical(a, b)


# ------------------------------------------------------------ helper tasks
# Module level, so that worker processes can import them by name.
CALLS: list[tuple[int, ...]] = []


def counting_linear(point):
    CALLS.append(tuple(point["index"]))
    return linear_task(point)


def failing_linear(point):
    if point["index"][2] == 1 and point["model"] == "symmetric":
        raise SaltationError(f"deliberate failure at k = {point['k']:.6f}")
    return linear_task(point)


def interrupting_linear(point):
    if len(CALLS) >= 4:
        raise KeyboardInterrupt
    return counting_linear(point)


def slow_linear(point):
    time.sleep(0.15)
    return linear_task(point)


def worker_killing_linear(point):
    if point["index"] == (1, 1, 2):
        os._exit(3)  # a worker dying mid-point (out of memory, segfault, kill -9)
    time.sleep(0.05)
    return linear_task(point)


def probe(function) -> Task:
    """A task called "probe": every variant shares its store layout and grid id."""
    return Task("probe", function, TASKS["linear"].keys, {"ky": 0.0})


# ------------------------------------------------------------------ values
def test_linear_sweep_matches_linear_theory(tmp_path):
    res = run_sweep(GRID, tmp_path, workers=1, progress=False)
    ds = res.dataset
    assert ds.sizes == {"model": 2, "J": 2, "band_fraction": 3}
    assert (ds.status == DONE).all() and (ds.error == "").all()
    assert res.counts.done == 12 and res.counts.skipped == 0 and res.status == Outcome.COMPLETE
    for name in GRID.models:
        for J in GRID.J:
            model = get_model(name, J)
            band = max(unstable_bands(model), key=lambda b: b.sigma_max)
            k = band.k_low + np.array(FRACTIONS) * (band.k_high - band.k_low)
            pt = ds.sel(model=name, J=J)
            np.testing.assert_array_equal(pt.wavenumber, k)  # the same arithmetic on the same band: exact
            # the same functions on other arrays (SIMD paths may differ): 100 ulp of the terms k^2 and J k
            tol = 100 * EPS * (k**2 + J * k)
            assert np.all(np.abs(pt.linear_sigma.values - linear.growth_rate(model, k)) <= tol)
            assert np.all(np.abs(pt.linear_phase_velocity.values - linear.phase_velocity(model, k)) <= tol / k)
            np.testing.assert_allclose(pt.linear_group_velocity, linear.group_velocity(model, k), rtol=1e-12)
            # inside the band every point grows; the band middle fastest of the three
            assert (pt.linear_sigma > 0).all() and int(np.argmax(pt.linear_sigma.values)) == 1
    assert ds.attrs["saltation_version"] and ds.attrs["tasks"] == "linear"
    assert ds.attrs["k_mode"] == "band_fraction" and ds.attrs["grid_id"] == GRID.grid_id


def test_swept_option_becomes_a_dimension(tmp_path):
    # sigma(k, ky) = sigma(k, 0) - ky^2: transverse creep only [KBH eq. 20]
    grid = SweepGrid(models=("no",), J=(4.7,), band_fractions=(0.3, 0.6), options={"ky": (0.0, 0.25, 0.5)})
    ds = run_sweep(grid, tmp_path, workers=1, progress=False).dataset
    assert ds.linear_sigma.dims == ("model", "J", "band_fraction", "ky")
    base = ds.linear_sigma.sel(ky=0.0)
    k = float(ds.wavenumber.max())
    tol = 100 * EPS * (k**2 + 4.7 * k + 0.5**2)  # 100 ulp of sigma's terms
    for ky in (0.25, 0.5):
        np.testing.assert_allclose(ds.linear_sigma.sel(ky=ky), base - ky**2, rtol=0, atol=tol)


def test_netcdf_file_is_the_dataset(tmp_path):
    res = run_sweep(GRID, tmp_path, workers=1, progress=False)
    with xr.open_dataset(res.netcdf, engine="h5netcdf") as nc:
        xr.testing.assert_identical(nc.load(), res.dataset)
    # the live Zarr store is readable by xarray while points arrive
    live = xr.open_zarr(res.store, consolidated=False)
    assert live["values"].shape == (2, 2, 3, len(GRID.variables) + 1)


# --------------------------------------------------------------- executors
def test_process_pool_and_dask_cluster_give_the_serial_dataset(tmp_path):
    from distributed import Client, LocalCluster

    serial = run_sweep(GRID, tmp_path / "serial", workers=1, progress=False)
    pool = run_sweep(GRID, tmp_path / "pool", workers=2, progress=False)
    with (
        LocalCluster(n_workers=2, processes=False, threads_per_worker=1, dashboard_address=":0") as cluster,
        Client(cluster) as client,
    ):
        dask = run_sweep(GRID, tmp_path / "dask", scheduler=client, progress=False)
        assert "Dask cluster" in dask.executor
        # by address, as `saltation reproduce --scheduler ADDRESS` does
        by_address = run_sweep(GRID, tmp_path / "address", scheduler=cluster.scheduler_address, progress=False)
    identical(serial.dataset, by_address.dataset)
    assert "process pool" in pool.executor
    identical(serial.dataset, pool.dataset)
    identical(serial.dataset, dask.dataset)


# ---------------------------------------------------------------- failures
def test_failing_point_is_recorded_and_the_sweep_goes_on(tmp_path):
    grid = SweepGrid(
        models=("no", "symmetric"), J=(4.62, 4.75), band_fractions=FRACTIONS, tasks=(probe(failing_linear),)
    )
    res = run_sweep(grid, tmp_path, workers=2, progress=False)
    ds = res.dataset
    bad = ds.sel(model="symmetric").isel(band_fraction=1)
    assert (bad.status == FAILED).all()
    for J in grid.J:
        msg = str(bad.error.sel(J=J).item())
        assert msg.startswith("probe: SaltationError: deliberate failure at k = ")
        assert f"{float(bad.wavenumber.sel(J=J)):.6f}" in msg
    assert np.isnan(bad.probe_sigma).all()
    good = ds.status == DONE
    assert int(good.sum()) == 10 and res.counts.failed == 2 and res.counts.done == 10
    assert (ds.error.where(good, "") == "").all()
    reference = run_sweep(GRID, tmp_path / "ref", workers=1, progress=False).dataset
    np.testing.assert_array_equal(ds.probe_sigma.where(good), reference.linear_sigma.where(good))
    assert res.status == Outcome.PARTIAL
    # A re-run keeps the failure (no recompute) unless asked to retry it.
    CALLS.clear()
    again = run_sweep(
        grid.__class__(**{**_fields(grid), "tasks": (probe(counting_linear),)}), tmp_path, workers=1, progress=False
    )
    assert CALLS == [] and again.counts.skipped == 12
    retried = run_sweep(
        grid.__class__(**{**_fields(grid), "tasks": (probe(counting_linear),)}),
        tmp_path,
        workers=1,
        progress=False,
        retry_failed=True,
    )
    assert sorted(CALLS) == [(1, 0, 1), (1, 1, 1)] and (retried.dataset.status == DONE).all()


def _fields(grid: SweepGrid) -> dict:
    return {"models": grid.models, "J": grid.J, "band_fractions": grid.band_fractions, "options": grid.options}


# ------------------------------------------------------------------ resume
def test_interrupted_sweep_resumes_without_recomputing(tmp_path):
    fields = _fields(GRID)
    CALLS.clear()
    with pytest.raises(KeyboardInterrupt):
        run_sweep(
            SweepGrid(**fields, tasks=(probe(interrupting_linear),)),
            tmp_path,
            executor=SerialExecutor(),
            progress=False,
        )
    first = list(CALLS)
    assert len(first) == 4
    store = SweepStore(tmp_path / "sweep.zarr", SweepGrid(**fields, tasks=(probe(counting_linear),)))
    st_ = store.status()
    assert int((st_ == DONE).sum()) == 4 and int((st_ == PENDING).sum()) == 8
    # the NetCDF file written at the interrupt holds the four finished points
    with xr.open_dataset(tmp_path / "sweep.nc", engine="h5netcdf") as nc:
        assert int((nc.status == DONE).sum()) == 4
    CALLS.clear()
    res = run_sweep(SweepGrid(**fields, tasks=(probe(counting_linear),)), tmp_path, workers=1, progress=False)
    second = list(CALLS)
    assert res.counts.skipped == 4 and res.counts.done == 8
    assert not set(first) & set(second) and len(set(second)) == len(second)
    assert sorted(first + second) == [tuple(int(i) for i in ix) for ix in np.ndindex(GRID.shape)]
    reference = run_sweep(GRID, tmp_path / "ref", workers=1, progress=False).dataset
    np.testing.assert_array_equal(res.dataset.probe_sigma, reference.linear_sigma)


def _done_read_only(path: Path) -> int:
    """Finished points of a store that another process is writing, read without touching it.

    (Opening a SweepStore here would race the writer: a store caught mid-creation is
    recreated by the constructor.)
    """
    import zarr

    try:
        group = zarr.open_group(str(path), mode="r")
        if "grid_id" not in group.attrs:
            return 0  # still being created
        return int((np.asarray(group["status"][...]) == DONE).sum())
    except Exception:  # a half-written store: any read error means "nothing finished yet"
        return 0


def test_killed_sweep_process_loses_no_finished_point(tmp_path):
    """SIGKILL the whole process group of a pool sweep part-way, then re-run."""
    script = textwrap.dedent(
        f"""
        import sys
        sys.path.insert(0, {str(HERE)!r})
        from test_sweeps import GRID, _fields, probe, slow_linear
        from saltation.sweeps import SweepGrid, run_sweep
        run_sweep(SweepGrid(**_fields(GRID), tasks=(probe(slow_linear),)), {str(tmp_path)!r}, workers=2,
                  progress=False)
        """
    )
    env = {**os.environ, "PYTHONPATH": str(HERE)}
    proc = subprocess.Popen([sys.executable, "-c", script], env=env, start_new_session=True)
    grid = SweepGrid(**_fields(GRID), tasks=(probe(counting_linear),))
    store_path = tmp_path / "sweep.zarr"
    deadline = time.monotonic() + 60
    done = 0
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            if store_path.exists():
                done = _done_read_only(store_path)
                if done >= 3:
                    break
            time.sleep(0.05)
    finally:
        with contextlib.suppress(ProcessLookupError):  # already gone: the assertion below says why
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert 3 <= done < 12, f"sweep finished {done} points before the kill"
    kept = SweepStore(store_path, grid).status()
    n_kept = int((kept == DONE).sum())
    assert n_kept >= done
    CALLS.clear()
    res = run_sweep(grid, tmp_path, workers=1, progress=False)
    assert res.counts.skipped == n_kept and res.counts.done == 12 - n_kept == len(set(CALLS)) == len(CALLS)
    assert all(kept[ix] == PENDING for ix in CALLS)
    reference = run_sweep(GRID, tmp_path / "ref", workers=1, progress=False).dataset
    np.testing.assert_array_equal(res.dataset.probe_sigma, reference.linear_sigma)


def test_dead_worker_stops_the_sweep_keeping_finished_points(tmp_path):
    fields = _fields(GRID)
    with pytest.raises(SaltationError, match=r"worker process of the sweep died.*re-run"):
        run_sweep(SweepGrid(**fields, tasks=(probe(worker_killing_linear),)), tmp_path, workers=2, progress=False)
    grid = SweepGrid(**fields, tasks=(probe(counting_linear),))
    before = SweepStore(tmp_path / "sweep.zarr", grid).status()
    assert before[1, 1, 2] == PENDING and not (before == FAILED).any()
    CALLS.clear()
    res = run_sweep(grid, tmp_path, workers=1, progress=False)
    assert res.counts.skipped == int((before == DONE).sum()) and len(CALLS) == int((before == PENDING).sum())
    assert (res.dataset.status == DONE).all()


# -------------------------------------------------------------- bad grids
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"models": (), "J": (4.7,), "band_fractions": (0.5,)}, "models must not be empty"),
        ({"models": ("no",), "J": (), "band_fractions": (0.5,)}, "J must not be empty"),
        ({"models": ("no",), "J": (4.7,), "k": ()}, "k must not be empty"),
        ({"models": ("no",), "J": (4.7,), "band_fractions": ()}, "band_fractions must not be empty"),
        ({"models": ("no",), "J": (4.7,)}, "exactly one of k"),
        ({"models": ("no",), "J": (4.7,), "k": (4.5,), "band_fractions": (0.5,)}, "exactly one of k"),
        ({"models": ("nope",), "J": (4.7,), "k": (4.5,)}, "models must be one of 'no', 'symmetric'"),
        ({"models": ("no",), "J": (4.7, 4.7), "k": (4.5,)}, "J must not repeat"),
        ({"models": ("no",), "J": (-1.0,), "k": (4.5,)}, "J must be finite and > 0"),
        ({"models": ("no",), "J": (4.7,), "k": (3.0,)}, r"outside every unstable band.*k = 3.0.*'no' at J = 4.7"),
        ({"models": ("no", "symmetric"), "J": (4.62, 4.8), "k": (4.5, 4.6)}, r"^2 grid point.*'symmetric' at J = 4.62"),
        ({"models": ("no",), "J": (4.5,), "k": (4.5,)}, "below the critical flux"),
        ({"models": ("no",), "J": (4.7,), "band_fractions": (0.0, 0.5)}, "strictly between 0 and 1"),
        ({"models": ("no",), "J": (4.7,), "k": (4.5,), "tasks": ("nope",)}, "tasks must be names in 'linear'"),
        ({"models": ("no",), "J": (4.7,), "k": (4.5,), "options": {"n_mode": 32}}, "unknown option 'n_mode'.*ky"),
        ({"models": ("no",), "J": (4.7,), "k": (4.5,), "options": {"ky": ()}}, "option ky must not be empty"),
    ],
)
def test_bad_grids_are_rejected(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SweepGrid(**kwargs)


def test_bad_option_type_and_foreign_store_are_rejected(tmp_path):
    with pytest.raises(TypeError, match="option 'ky' of task 'linear' must be float, got 'x'"):
        SweepGrid(models=("no",), J=(4.7,), k=(4.5,), options={"ky": "x"})
    run_sweep(GRID, tmp_path, workers=1, progress=False)
    other = SweepGrid(models=("no",), J=(4.7,), k=(4.5,))
    with pytest.raises(ValueError, match="holds results of another grid"):
        run_sweep(other, tmp_path, workers=1, progress=False)
    assert run_sweep(other, tmp_path, workers=1, progress=False, overwrite=True).counts.done == 1


@given(st.floats(allow_nan=False, allow_infinity=False).filter(lambda s: not 0 < s < 1))
def test_band_fractions_outside_the_band_are_rejected(s):
    with pytest.raises(ValueError, match="band_fractions must lie strictly between 0 and 1"):
        SweepGrid(models=("symmetric",), J=(4.8,), band_fractions=(0.5, s))


# ---------------------------------------------------------------- progress
def test_progress_bar_and_summary():
    buf = io.StringIO()
    bar = SweepProgress(5, 2, enabled=True, file=buf)
    bar.update(failed=False)
    bar.update(failed=True)
    counts = bar.close(interrupted=True)
    text = buf.getvalue()
    assert "4/5" in text and "pt/s" in text and "failed=1" in text and "<" in text  # count, rate, ETA
    assert (counts.done, counts.failed, counts.skipped, counts.remaining) == (1, 1, 2, 1)
    line = counts.summary()
    assert line.startswith("sweep: 5 points: 1 done, 1 failed, 2 skipped (already stored), wall time ")
    assert line.endswith("interrupted with 1 pending (re-run to resume)")


def test_run_sweep_prints_the_summary(tmp_path, capsys):
    run_sweep(SweepGrid(models=("no",), J=(4.7,), k=(4.5,)), tmp_path, workers=1, progress=True)
    err = capsys.readouterr().err
    assert "sweep: 1 points: 1 done, 0 failed, 0 skipped (already stored), wall time" in err


def test_store_whose_creation_was_interrupted_is_recreated(tmp_path):
    # a Zarr group without the grid id: killed while the store was being laid out
    import zarr

    zarr.open_group(str(tmp_path / "sweep.zarr"), mode="w").create_array("values", shape=(1,), dtype="f8")
    res = run_sweep(GRID, tmp_path, workers=1, progress=False)
    assert res.counts.done == GRID.size and res.counts.skipped == 0


def test_malformed_scheduler_address_names_the_argument(tmp_path):
    import dask

    before = dask.config.get("scheduler", None)
    with pytest.raises(ValueError, match=r"scheduler must be a Dask scheduler address .* got 'nonsense'"):
        run_sweep(GRID, tmp_path, scheduler="nonsense", progress=False)
    # the failed client leaves dask's default scheduler as it was (it had made itself the default:
    # later dask work of this process asked for a client that did not exist)
    assert dask.config.get("scheduler", None) == before


def test_pool_workers_run_one_thread_blas_unless_told_otherwise(tmp_path):
    """Workers start with one BLAS thread (one process per core already), but a user's setting wins."""
    (tmp_path / "blas_probe.py").write_text(
        textwrap.dedent(
            """
            import os
            import sys

            from saltation.sweeps import SweepGrid, Task, run_sweep


            def threads(point):
                return {"threads": float(os.environ.get("OPENBLAS_NUM_THREADS", "-1"))}


            if __name__ == "__main__":
                grid = SweepGrid(models=("no",), J=(4.7,), k=(4.4, 4.5), tasks=(Task("env", threads, ("threads",)),))
                ds = run_sweep(grid, sys.argv[1], workers=2, progress=False).dataset
                print(sorted(set(ds.env_threads.values.ravel().tolist())))
            """
        )
    )
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")}
    env["PYTHONPATH"] = str(tmp_path) + os.pathsep + env.get("PYTHONPATH", "")
    run = [sys.executable, str(tmp_path / "blas_probe.py")]
    out = subprocess.run([*run, str(tmp_path / "a")], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[1.0]"
    assert "OPENBLAS_NUM_THREADS" not in env
    env["OPENBLAS_NUM_THREADS"] = "2"
    out = subprocess.run([*run, str(tmp_path / "b")], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[2.0]"
