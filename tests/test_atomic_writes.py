"""A kill never leaves a broken file, and workers die with their parent.

A child process rewrites one file over and over (two versions, A and B) with
each of saltation's writers; it is killed with SIGKILL at seeded random
moments. Afterwards the file must open and be exactly A or B.
"""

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
from matplotlib.image import imread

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
from saltation.sweeps import write_netcdf as sweep_write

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
