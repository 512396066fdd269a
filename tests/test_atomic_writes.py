"""A kill never leaves a broken file, and workers die with their parent.

A child process rewrites one file over and over (two versions, A and B) with
each of saltation's writers; it is killed with SIGKILL at seeded random
moments. Afterwards the file must open and be exactly A or B.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import xarray as xr
from matplotlib.image import imread

from saltation._output import OwnedFolder

#: Writer kinds: the loop body of the child, and how to read the result (version 0 or 1).
WRITERS = {
    "netcdf": ("target.nc", "write_dataset(dataset(v), target)"),
    "sweep-netcdf": ("target.nc", "sweep_write(dataset(v), target)"),
    "png": ("target.png", "save_figure(figure(v), target)"),
    "pdf": ("target.pdf", "save_figure(figure(v), target)"),
    "text": ("target.md", "write_text_atomic(text(v), target)"),
    "gif": ("target.gif", "save_animation_atomic(animation(v), target)"),
}

CHILD = """
import sys
import numpy as np
import xarray as xr
from matplotlib.figure import Figure
from saltation._output import write_dataset, write_text_atomic, provenance_attributes, save_animation_atomic
from saltation.figures import save_figure
from saltation.sweeps._store import write_netcdf as sweep_write

target = sys.argv[1]

def dataset(v):
    ds = xr.Dataset({{"v": ("n", np.full(20000, float(v)), {{"long_name": "version", "units": "1"}})}})
    ds.attrs.update(provenance_attributes("test", {{"version": v}}, kind="test"))
    return ds

def figure(v):
    fig = Figure(figsize=(3 + v, 2))
    fig.subplots().plot(np.arange(2000.0) * (v + 1))
    return fig

def animation(v):
    from matplotlib.animation import FuncAnimation
    fig = Figure(figsize=(2 + v, 2))
    (line,) = fig.subplots().plot([0, 1], [0, 1])
    return FuncAnimation(fig, lambda i: (line.set_ydata([0, i]),), frames=4)

def text(v):
    return ("AB"[v] * 1000 + "\\n") * 200

v = 0
{body}
print("ready", flush=True)
while True:
    v = 1 - v
    {body}
"""


def _read_version(kind: str, path: Path) -> int:
    if kind.endswith("netcdf"):
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            values = np.unique(ds.v.values)
        assert values.size == 1 and ds.v.size == 20000
        return int(values[0])
    if kind == "png":
        width = imread(path).shape[1]
        assert width in (450, 600)  # 150 dpi
        return 0 if width == 450 else 1
    if kind == "pdf":
        data = path.read_bytes()
        assert data.startswith(b"%PDF") and data.rstrip().endswith(b"%%EOF")
        return 0
    if kind == "gif":
        from PIL import Image

        with Image.open(path) as im:
            assert im.n_frames == 4 and im.size[0] in (200, 300)  # 100 dpi
            return 0 if im.size[0] == 200 else 1
    text = path.read_text()
    assert text in (("A" * 1000 + "\n") * 200, ("B" * 1000 + "\n") * 200)
    return 0 if text[0] == "A" else 1


@pytest.mark.parametrize("kind", list(WRITERS))
def test_sigkill_during_writes_leaves_the_old_or_the_new_file(tmp_path, kind):
    name, body = WRITERS[kind]
    target = tmp_path / name
    script = tmp_path / "writer.py"
    script.write_text(textwrap.dedent(CHILD.format(body=body)))
    rng = np.random.default_rng(20261215 + sum(map(ord, kind)))  # a different moment for each kind
    env = {**os.environ, "MPLBACKEND": "Agg", "OPENBLAS_NUM_THREADS": "1"}
    for _ in range(1):
        proc = subprocess.Popen(
            [sys.executable, str(script), str(target)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env
        )
        try:
            assert proc.stdout is not None
            line = proc.stdout.readline()
            assert line.strip() == b"ready", proc.stderr.read() if proc.stderr else b""
            time.sleep(float(rng.uniform(0.01, 0.4)))
            proc.send_signal(signal.SIGKILL)
        finally:
            proc.wait(timeout=30)
        assert proc.returncode == -signal.SIGKILL
        # the target is one whole version; only hidden temporary files may be left beside it
        _read_version(kind, target)
        assert {p.name for p in tmp_path.iterdir() if not p.name.startswith(".")} == {name, "writer.py"}


# ------------------------------------------------------------------ workers die with the parent
def _children() -> dict[int, int]:
    """pid -> parent pid of every live (non-zombie) process."""
    out = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2 :].split()
        if fields[0] != "Z":
            out[int(entry)] = int(fields[1])
    return out


def _descendants(root: int) -> set[int]:
    parents = _children()
    found, frontier = set(), {root}
    while frontier:
        frontier = {pid for pid, ppid in parents.items() if ppid in frontier} - found
        found |= frontier
    return found


@pytest.mark.slow
def test_sigkill_of_reproduce_ends_the_fork_server_and_the_workers(tmp_path):
    proc = subprocess.Popen(
        [sys.executable, "-m", "saltation.cli", "reproduce", "--quick", "--workers", "2", "--out", str(tmp_path)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    helpers: set[int] = set()
    try:
        deadline = time.monotonic() + 60
        # forkserver + 2 workers (+ the resource tracker) once the pool is up
        while time.monotonic() < deadline and len(helpers) < 3:
            time.sleep(0.2)
            helpers = _descendants(proc.pid)
        assert len(helpers) >= 3, f"the pool did not start: {helpers}"
        os.kill(proc.pid, signal.SIGKILL)  # the main process only, not its group
        proc.wait(timeout=10)
        deadline = time.monotonic() + 15
        alive = helpers
        while time.monotonic() < deadline and alive:
            time.sleep(0.2)
            alive = helpers & set(_children())
        assert not alive, f"processes outlived their parent: {sorted(alive)}"
    finally:
        for pid in helpers & set(_children()):
            os.kill(pid, signal.SIGKILL)
        if proc.poll() is None:
            proc.kill()


# ------------------------------------------------------------------ a write that fails
# Past a file-size limit (``ulimit -f``; RLIMIT_FSIZE) a write fails with EFBIG: the kernel
# first sends SIGXFSZ, which the shell would die of but Python ignores from its start, so
# the CLI sees an OSError. It must print one line, exit 1, keep the old file and leave no
# temporary file. These cases once segfaulted (exit 139) at interpreter exit: HDF5 could
# not close the failed file, and h5py's finaliser touched it again.
EFBIG_MESSAGE = "[Errno 27] File too large"


def _small_netcdf(path: Path, kind: str) -> bytes:
    from saltation._output import provenance_attributes, write_dataset

    ds = xr.Dataset({"v": ("n", np.arange(3.0), {"long_name": "old", "units": "1"})})
    ds.attrs.update(provenance_attributes("test", kind=kind))
    write_dataset(ds, path)
    return path.read_bytes()


def _leftovers(folder: Path) -> list[str]:
    """Temporary files of saltation's writers or of zarr anywhere below ``folder``."""
    return sorted(str(p) for p in folder.rglob("*") if p.name.endswith((".tmp", ".tmp.gif", ".partial")))


def _cli_under_limit(
    args: list[str], limit: int, cwd: Path, stdout: Any = subprocess.PIPE, *, unbuffered: bool = False
) -> subprocess.CompletedProcess:
    import resource

    env = {**os.environ, "MPLBACKEND": "Agg", "OPENBLAS_NUM_THREADS": "1"}
    env.pop("PYTHONUNBUFFERED", None)  # a user's stdout is buffered, unless asked
    if unbuffered:
        env["PYTHONUNBUFFERED"] = "1"
    return subprocess.run(
        [sys.executable, "-m", "saltation.cli", *args],
        cwd=cwd,
        env=env,
        stdout=stdout,
        stderr=subprocess.PIPE,
        text=True,
        timeout=120,
        preexec_fn=lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit)),
        check=False,
    )


def _assert_one_line_exit_1(proc: subprocess.CompletedProcess, path: str) -> None:
    assert proc.returncode == 1, proc.stderr  # not 139 (segfault) nor 120 (a failed flush at exit)
    assert proc.stderr == f"saltation: error writing output: {EFBIG_MESSAGE}: {path!r}\n"


SMALL_RUN = ["--J", "4.7", "--modes", "16"]
NETCDF_COMMANDS = {
    "simulate": ["simulate", *SMALL_RUN, "--t-end", "1"],
    "branch": ["branch", *SMALL_RUN, "--n-points", "3", "--no-stability"],
}


@pytest.mark.parametrize("command", list(NETCDF_COMMANDS))
def test_netcdf_past_a_file_size_limit_is_one_line_exit_1(tmp_path, command):
    old = _small_netcdf(tmp_path / "run.nc", command)
    proc = _cli_under_limit([*NETCDF_COMMANDS[command], "--out", "run.nc"], 16384, tmp_path)  # the file: > 20 kB
    _assert_one_line_exit_1(proc, "run.nc")
    assert (tmp_path / "run.nc").read_bytes() == old
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize("buffered", [True, False], ids=["buffered", "PYTHONUNBUFFERED"])
def test_json_on_a_stdout_past_a_file_size_limit_is_one_line_exit_1(tmp_path, buffered):
    # Buffered: once exit 120 after a second error from the interpreter's last flush.
    # Unbuffered: once exit 0 with the JSON cut at the limit (the text layer drops short writes).
    with open(tmp_path / "out.json", "w") as stdout:
        proc = _cli_under_limit(
            [*NETCDF_COMMANDS["simulate"], "--json"], 512, tmp_path, stdout=stdout, unbuffered=not buffered
        )
    assert proc.returncode == 1, proc.stderr  # not 139 (segfault) nor 120 (a failed flush at exit)
    assert proc.stderr == "saltation: error: cannot write standard output: File too large\n"


def test_sweep_store_past_a_file_size_limit_is_one_line_exit_1(tmp_path):
    out = tmp_path / "repro"
    out.mkdir()
    old = _small_netcdf(out / "reproduction.nc", "reproduction")
    OwnedFolder(out).claim("reproduction.nc")  # a file of an earlier run into this folder
    # The store's array metadata (~700 bytes) is the first file past the limit.
    proc = _cli_under_limit(["reproduce", "--quick", "--workers", "1", "--out", "repro"], 400, tmp_path)
    _assert_one_line_exit_1(proc, str(Path("repro", "sweeps", "points.zarr")))
    assert (out / "reproduction.nc").read_bytes() == old
    assert _leftovers(tmp_path) == []


@contextlib.contextmanager
def _file_size_limit(limit: int):
    """RLIMIT_FSIZE of this process lowered for the block (writes past it fail with EFBIG)."""
    import resource

    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    if hard != resource.RLIM_INFINITY and hard < limit:
        pytest.skip(f"the hard file-size limit {hard} is below {limit}")
    resource.setrlimit(resource.RLIMIT_FSIZE, (limit, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))


def _version_writer(kind: str):
    from matplotlib.figure import Figure

    from saltation._output import provenance_attributes, save_animation_atomic, write_dataset, write_text_atomic
    from saltation.figures import save_figure

    def write(v: int, target: Path) -> None:
        if kind == "netcdf":
            ds = xr.Dataset({"v": ("n", np.full(20000, float(v)), {"long_name": "version", "units": "1"})})
            ds.attrs.update(provenance_attributes("test", kind="test"))
            write_dataset(ds, target)
        elif kind in ("png", "pdf", "svg"):
            fig = Figure(figsize=(3 + v, 2))
            fig.subplots().plot(np.arange(2000.0) * (v + 1))
            save_figure(fig, target)
        elif kind == "gif":
            from matplotlib.animation import FuncAnimation

            fig = Figure(figsize=(2 + v, 2))
            (line,) = fig.subplots().plot([0, 1], [0, 1])
            save_animation_atomic(FuncAnimation(fig, lambda i: (line.set_ydata([0, i]),), frames=4), target)
        else:
            write_text_atomic(("AB"[v] * 1000 + "\n") * 200, target)

    return write


@pytest.mark.parametrize("kind", ["netcdf", "png", "pdf", "svg", "gif", "text"])
def test_every_writer_past_a_file_size_limit_raises_one_oserror_and_keeps_the_old_file(tmp_path, kind):
    # In this process: once, the PDF backend turned the EFBIG into a zlib.error while closing.
    suffix = {"netcdf": "nc", "text": "md"}.get(kind, kind)
    target = tmp_path / f"target.{suffix}"
    write = _version_writer(kind)
    write(0, target)
    old = target.read_bytes()
    with _file_size_limit(1024), pytest.raises(OSError) as info:
        write(1, target)
    assert str(info.value) == f"{EFBIG_MESSAGE}: {str(target)!r}"
    assert target.read_bytes() == old
    assert _leftovers(tmp_path) == []


def test_store_write_past_a_file_size_limit_keeps_the_point_pending(tmp_path):
    from saltation.sweeps import SweepGrid, SweepStore
    from saltation.sweeps._executors import evaluate_point
    from saltation.sweeps._store import PENDING

    grid = SweepGrid(models=("no",), J=(4.7,), band_fractions=(0.3, 0.6), tasks=("linear",))
    store = SweepStore(tmp_path / "s.zarr", grid)
    result = evaluate_point(grid.task_objects, grid.point((0, 0, 0)))
    with _file_size_limit(16), pytest.raises(OSError) as info:  # a chunk is ~50 bytes
        store.write(result)
    assert str(info.value) == f"{EFBIG_MESSAGE}: {str(tmp_path / 's.zarr')!r}"
    reopened = SweepStore(tmp_path / "s.zarr", grid)
    assert reopened.notes == [] and reopened.pending() == [(0, 0, 0), (0, 0, 1)]
    assert (reopened.status() == PENDING).all()
    assert _leftovers(tmp_path) == []


def test_longest_file_name_is_written(tmp_path):
    # The temporary name adds host, pid and a random part: it must still fit NAME_MAX.
    from saltation._output import NAME_MAX, check_output_path, write_text_atomic

    name = "é" * ((NAME_MAX - 3) // 2) + ".md"  # 255 bytes in UTF-8
    assert len(name.encode()) == NAME_MAX
    target = check_output_path(tmp_path / name, suffixes=(".md",))
    write_text_atomic("first\n", target)
    write_text_atomic("second\n", target)
    assert target.read_text() == "second\n" and _leftovers(tmp_path) == []
