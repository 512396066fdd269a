"""Output folders that heal: damaged sweep points are computed again, stale temporary
files go, and a second run into a folder in use is refused at once."""

from __future__ import annotations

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

from saltation._output import (
    LOCK_NAME,
    OutputInUseError,
    atomic_path,
    output_lock,
    remove_stale_temporaries,
    write_text_atomic,
)
from saltation.sweeps import SweepGrid, SweepStore, run_sweep
from saltation.sweeps._store import DONE, PENDING

GRID = SweepGrid(models=("no", "symmetric"), J=(4.62, 4.75), band_fractions=(0.2, 0.5, 0.8), tasks=("linear",))


def identical(a: xr.Dataset, b: xr.Dataset) -> None:
    """Equal in every value and attribute but the wall times and the time stamp."""
    a, b = a.drop_vars("elapsed"), b.drop_vars("elapsed")
    a.attrs.pop("history"), b.attrs.pop("history")
    xr.testing.assert_identical(a, b)


def _chunk(store: Path, array: str, index: tuple[int, ...]) -> Path:
    """The chunk file of one point (one chunk per point; ``values`` and ``error`` have a last axis)."""
    parts = [*map(str, index)] + (["0"] if array != "status" else [])
    return store.joinpath(array, "c", *parts)


# ------------------------------------------------------------------ damaged chunks
@pytest.mark.parametrize(
    ("array", "damage"),
    [("values", "truncate"), ("values", "garble"), ("status", "garble"), ("error", "garble")],
)
def test_point_whose_chunk_cannot_be_read_is_computed_again(tmp_path, capsys, array, damage):
    first = run_sweep(GRID, tmp_path, workers=1, progress=False)
    store = tmp_path / "sweep.zarr"
    index = (1, 0, 2)
    chunk = _chunk(store, array, index)
    if array == "error":  # an empty message is the fill value, so not stored: store one
        chunk.parent.mkdir(parents=True, exist_ok=True)
        other = _chunk(store, "values", (0, 0, 0))
        chunk.write_bytes(other.read_bytes())
    data = bytearray(chunk.read_bytes())
    if damage == "truncate":
        del data[len(data) // 2 :]
    else:
        data[len(data) // 2] ^= 0x5A  # one byte in the middle: the chunk's checksum catches it
    chunk.write_bytes(bytes(data))
    again = run_sweep(GRID, tmp_path, workers=1, progress=True)
    err = capsys.readouterr().err.splitlines()
    notes = [line for line in err if "could not be read" in line]
    assert notes == [
        f"sweep store {str(store)!r}: 1 stored point could not be read (a damaged chunk file: "
        f"symmetric J=4.62 k={GRID.point(index)['k']:.6g}); computing it again"
    ]
    assert (again.counts.done, again.counts.skipped) == (1, GRID.size - 1)
    assert (again.dataset.status == DONE).all()
    identical(again.dataset, first.dataset)
    # healed for good: the next run computes nothing and says nothing
    third = run_sweep(GRID, tmp_path, workers=1, progress=True)
    assert third.counts.done == 0 and "could not be read" not in capsys.readouterr().err


@pytest.mark.parametrize("damage", ["removed", "swapped"])
def test_point_whose_chunk_went_missing_or_was_swapped_fails_its_checksum(tmp_path, capsys, damage):
    first = run_sweep(GRID, tmp_path, workers=1, progress=False)
    store = tmp_path / "sweep.zarr"
    index, other = (0, 1, 2), (1, 1, 0)
    chunk = _chunk(store, "values", index)
    if damage == "removed":  # it reads as the fill value (NaN): a done point with no numbers
        chunk.unlink()
    else:  # a valid chunk of another point: it reads, with that point's numbers
        chunk.write_bytes(_chunk(store, "values", other).read_bytes())
    again = run_sweep(GRID, tmp_path, workers=1, progress=True)
    notes = [line for line in capsys.readouterr().err.splitlines() if "checksum" in line]
    assert notes == [
        f"sweep store {str(store)!r}: 1 stored point failed the checksum (a chunk file changed or went missing: "
        f"no J=4.75 k={GRID.point(index)['k']:.6g}); computing it again"
    ]
    assert (again.counts.done, again.counts.skipped) == (1, GRID.size - 1)
    identical(again.dataset, first.dataset)


def test_store_of_an_earlier_version_without_checksums_is_adopted(tmp_path, capsys):
    import shutil

    first = run_sweep(GRID, tmp_path, workers=1, progress=False)
    shutil.rmtree(tmp_path / "sweep.zarr" / "digest")  # the array the store of an earlier version lacks
    again = run_sweep(GRID, tmp_path, workers=1, progress=True)
    assert again.counts.skipped == GRID.size and "checksum" not in capsys.readouterr().err
    assert (tmp_path / "sweep.zarr" / "digest").is_dir()
    identical(again.dataset, first.dataset)


def test_store_whose_metadata_cannot_be_read_is_started_afresh(tmp_path, capsys):
    first = run_sweep(GRID, tmp_path, workers=1, progress=False)
    (tmp_path / "sweep.zarr" / "values" / "zarr.json").write_text("{ not json")
    again = run_sweep(GRID, tmp_path, workers=1, progress=True)
    err = capsys.readouterr().err
    assert f"sweep store {str(tmp_path / 'sweep.zarr')!r} could not be read" in err and "starting it afresh" in err
    assert again.counts.done == GRID.size
    identical(again.dataset, first.dataset)


def test_pending_point_with_a_damaged_chunk_is_reset_without_a_note(tmp_path):
    store = SweepStore(tmp_path / "s.zarr", GRID)
    chunk = _chunk(tmp_path / "s.zarr", "values", (0, 1, 1))
    chunk.parent.mkdir(parents=True, exist_ok=True)
    chunk.write_bytes(b"\x00" * 7)  # a chunk of a point that never finished (its status is pending)
    reopened = SweepStore(tmp_path / "s.zarr", GRID)
    assert reopened.notes == [] and reopened.repaired == []
    assert (reopened.status() == PENDING).all() and not chunk.exists()
    assert store.path == reopened.path


# ------------------------------------------------------------------ stale temporary files
def _dead_pid() -> int:
    proc = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, check=True)
    return int(proc.stdout)


def _host() -> str:
    import re
    import socket

    return re.sub(r"[^A-Za-z0-9]", "_", socket.gethostname())[:16] or "host"


def test_stale_temporaries_are_removed_and_nothing_else(tmp_path):
    dead, host = _dead_pid(), _host()
    names = {
        "dead": f".saltation-report.md.{host}-{dead}-abcd1234.tmp",
        "dead_gif": f".saltation-movie.gif.{host}-{dead}-abcd1234.tmp.gif",
        "alive": f".saltation-report.md.{host}-{os.getpid()}-abcd1234.tmp",  # a write in progress
        "other_host": f".saltation-report.md.elsewhere-{dead}-abcd1234.tmp",
        # the user's files, whatever they look like: an earlier pattern's names, no prefix, no pid
        "legacy": ".fig4b_r3.png.k2j4h5g6.tmp",
        "backup": ".data.backup01.tmp",
        "unprefixed": f".report.md.{host}-{dead}-abcd1234.tmp",
        "not_ours": ".report.md.tmp",
        "visible": "notes.k2j4h5g6.tmp",
    }
    for name in names.values():
        (tmp_path / name).touch()
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / names["legacy"]).touch()  # below the folder: not touched

    def present() -> set[str]:
        return {key for key, name in names.items() if (tmp_path / name).exists()}

    # Without the folder's lock only temporaries of dead processes on this host go.
    removed = remove_stale_temporaries(tmp_path, name="report.md")
    assert removed == [tmp_path / names["dead"]]
    assert present() == set(names) - {"dead"}
    remove_stale_temporaries(tmp_path)
    assert present() == set(names) - {"dead", "dead_gif"}
    # With it (no other run writes there) also those of other hosts; never the user's files.
    remove_stale_temporaries(tmp_path, locked=True)
    assert present() == {"alive", "legacy", "backup", "unprefixed", "not_ours", "visible"}
    assert (tmp_path / "sub" / names["legacy"]).exists()


def test_atomic_writer_removes_the_stale_temporaries_of_its_own_file(tmp_path):
    dead, host = _dead_pid(), _host()
    mine = tmp_path / f".saltation-report.md.{host}-{dead}-abcd1234.tmp"
    other = tmp_path / f".saltation-other.md.{host}-{dead}-abcd1234.tmp"
    mine.touch(), other.touch()
    write_text_atomic("hello\n", tmp_path / "report.md")
    assert not mine.exists() and other.exists()
    # and its own temporary file follows the pattern it cleans
    with atomic_path(tmp_path / "x.nc") as tmp:
        assert tmp.name.startswith(f".saltation-x.nc.{host}-{os.getpid()}-") and tmp.name.endswith(".tmp")


def test_reproduce_removes_stale_temporaries_in_its_folders_under_its_lock(tmp_path, monkeypatch):
    from saltation.reproduce import _study

    out = tmp_path / "repro"
    (out / "figures").mkdir(parents=True)
    run_sweep(GRID, out / "sweeps", name="points", workers=1, progress=False)
    dead, host = _dead_pid(), _host()
    stale = [
        out / "figures" / f".saltation-fig4b_r3.png.{host}-{dead}-0a1b2c3d.tmp",  # killed while a figure was written
        out / f".saltation-report.html.elsewhere-{dead}-0a1b2c3d.tmp",  # another host's, under the lock
        out / "sweeps" / f".saltation-points.nc.{host}-{dead}-a1b2c3d4.tmp",
        # zarr's own temporary chunk file
        _chunk(out / "sweeps" / "points.zarr", "values", (0, 0, 0)).with_suffix(f".{'0123456789abcdef' * 2}.partial"),
    ]
    kept = [out / "figures" / "fig4b_r3.png", out / "figures" / ".mine.abcdefgh.tmp", out / ".data.backup01.tmp"]
    for path in [*stale, *kept]:
        path.touch()
    seen: dict[str, object] = {}

    def fake(out_, *args):  # the study itself is not what is tested here
        seen["left"] = [p for p in stale[:2] if p.exists()]
        with pytest.raises(OutputInUseError):  # the folder is held while the study runs
            with output_lock(out_):
                pass
        # the sweeps clean their own folder, under the sweep's lock
        assert run_sweep(GRID, out_ / "sweeps", name="points", workers=1, progress=False).counts.skipped == GRID.size
        raise KeyboardInterrupt

    monkeypatch.setattr(_study, "_reproduce", fake)
    with pytest.raises(KeyboardInterrupt):
        _study.reproduce(out, quick=True, overwrite=True)  # the store there is of a small grid
    assert seen["left"] == [] and not any(p.exists() for p in stale) and all(p.exists() for p in kept)
    with output_lock(out):  # released
        pass


# ------------------------------------------------------------------ one run per folder
def test_second_run_into_a_locked_folder_is_refused_at_once(tmp_path):
    out = tmp_path / "repro"
    with output_lock(out) as lock:
        assert lock == out / LOCK_NAME
        assert lock.read_text().splitlines()[0] == str(os.getpid())
        start = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-m", "saltation.cli", "reproduce", "--quick", "--workers", "1", "--out", str(out)],
            capture_output=True,
            text=True,
            timeout=120,
            env={**os.environ, "MPLBACKEND": "Agg"},
            check=False,
        )
        elapsed = time.perf_counter() - start
    assert proc.returncode == 2, proc.stderr
    (line,) = proc.stderr.splitlines()
    assert line.startswith(f"saltation: error: output folder {str(out)!r} is in use by another saltation run ")
    assert f"(pid {os.getpid()}: " in line and line.endswith("wait for it to finish, or choose another folder")
    assert elapsed < 30  # refused before any work (the quick study takes minutes on two cores)
    assert sorted(p.name for p in out.iterdir()) == [LOCK_NAME]  # nothing written


def test_second_sweep_into_a_store_in_use_is_refused_before_any_file(tmp_path):
    with output_lock(tmp_path, name=".sweep.lock"):
        with pytest.raises(OutputInUseError, match=r"^sweep store .* is in use by another saltation run \(pid "):
            run_sweep(GRID, tmp_path, workers=1, progress=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == [".sweep.lock"]
    # another store in the same folder is not held
    run_sweep(GRID, tmp_path, name="other", workers=1, progress=False)
    # and once released the store can be run
    assert run_sweep(GRID, tmp_path, workers=1, progress=False).counts.done == GRID.size


def test_lock_of_a_killed_run_is_released(tmp_path):
    holder = textwrap.dedent(
        f"""
        import sys, time
        from saltation._output import output_lock
        with output_lock({str(tmp_path)!r}):
            print("held", flush=True)
            time.sleep(60)
        """
    )
    proc = subprocess.Popen([sys.executable, "-c", holder], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None and proc.stdout.readline().strip() == "held"
        with pytest.raises(OutputInUseError, match=rf"\(pid {proc.pid}: "):
            with output_lock(tmp_path):
                pass
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    with output_lock(tmp_path):  # the kernel dropped the dead process's lock
        pass
    np.testing.assert_equal(proc.returncode, -signal.SIGKILL)
