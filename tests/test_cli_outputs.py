"""Outputs a user can trust: a catalogue of bad inputs and hostile paths, exit codes, --overwrite, --quiet.

Every entry of the catalogue must end in one line on stderr, exit status 2, and
leave the folder exactly as it was (no file created, none changed).
"""

from __future__ import annotations

import hashlib
import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from saltation import get_model
from saltation._output import check_output_path, provenance_attributes, write_dataset
from saltation.cli import app, main
from saltation.simulation import Output, Resolution, SpectralETDRK4, open_simulation, simulate
from saltation.sweeps import SCHEDULER_TIMEOUT

LONG_NAME = "x" * 300


def _small_dataset(kind: str) -> xr.Dataset:
    ds = xr.Dataset({"v": ("n", np.arange(3.0), {"long_name": "v", "units": "1"})})
    ds.attrs.update(provenance_attributes("test", {}, kind=kind))
    return ds


@pytest.fixture(scope="module")
def hostile(tmp_path_factory) -> Path:
    """A folder of traps: files of other kinds, devices, links, a pipe, a directory named like a file."""
    root = tmp_path_factory.mktemp("hostile")
    (root / "png_as.nc").write_bytes(b"\x89PNG\r\n\x1a\n" + b"0" * 64)
    (root / "text.png").write_text("not an image\n")
    write_dataset(_small_dataset("simulate"), root / "sim.nc")
    write_dataset(_small_dataset("branch"), root / "branch.nc")
    (root / "adir.nc").mkdir()
    (root / "afile").write_text("a plain file\n")
    (root / "null.nc").symlink_to("/dev/null")
    (root / "broken.nc").symlink_to(root / "does-not-exist.nc")
    os.mkfifo(root / "fifo.nc")
    out = root / "repro_bad"
    out.mkdir()
    (out / "reproduction.nc").write_bytes(b"\x89PNG\r\n\x1a\n")
    # folders of the user's files, and one whose lock is a link to a file of theirs
    for name, file, text in [
        ("mine", "report.md", "my notes\n"),
        ("mine_figure", "figures/mine.png", "\x89PNG\r\n"),
        ("mine_backup", ".data.backup01.tmp", "keep\n"),
    ]:
        (root / name / file).parent.mkdir(parents=True)
        (root / name / file).write_text(text)
    (root / "victim.txt").write_text("precious\n")
    (root / "lk").mkdir()
    (root / "lk" / ".saltation.lock").symlink_to("../victim.txt")
    return root


def _tree(root: Path) -> dict[str, tuple]:
    """Every entry under ``root`` with its type, size, mtime and content hash."""
    state: dict[str, tuple] = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            st = os.lstat(p)
            digest = ""
            if p.is_file() and not p.is_symlink():
                digest = hashlib.sha256(p.read_bytes()).hexdigest()
            state[str(p.relative_to(root))] = (st.st_mode, st.st_size, st.st_mtime_ns, digest)
    return state


S = ["simulate", "--J", "4.7", "--modes", "8", "--t-end", "0.1"]
B = ["branch", "--J", "4.8", "--n-points", "3"]
R = ["reproduce", "--quick", "--workers", "1"]

#: (arguments, fragment of the one-line message); "{d}" is the hostile folder.
CATALOGUE: list[tuple[list[str], str]] = [
    # simulate: output paths
    ([*S, "--out", ""], "--out must name a file, got an empty path"),
    ([*S, "--out", "/dev/null"], "--out must end in one of .nc"),
    ([*S, "--out", "{d}/x.png"], "--out must end in one of .nc"),
    ([*S, "--out", "{d}/"], "--out must"),
    ([*S, "--out", "{d}/adir.nc"], "is a directory, not a file"),
    ([*S, "--out", "{d}/missing/x.nc"], "does not exist; create it first"),
    ([*S, "--out", "/proc/self/x.nc"], "is not writable"),
    ([*S, "--out", "{d}/png_as.nc"], "exists and is not a .nc file written by saltation"),
    ([*S, "--out", "{d}/branch.nc"], "is a 'branch' file, not a 'simulate' file"),
    ([*S, "--out", "{d}/null.nc"], "is not a regular file"),
    ([*S, "--out", "{d}/broken.nc"], "is a broken symbolic link"),
    ([*S, "--out", "{d}/afile/x.nc"], "--out"),
    ([*S, "--out", "{d}/fifo.nc"], "is not a regular file"),
    ([*S, "--out", f"{{d}}/{LONG_NAME}.nc"], "file name is longer than 255 bytes"),
    ([*S, "--plot", "{d}/x.jpg"], "--plot must end in one of .png, .pdf, .svg"),
    ([*S, "--plot", ""], "--plot must name a file"),
    ([*S, "--plot", "{d}/text.png"], "exists and is not a .png file written by saltation"),
    ([*S, "--plot", "/dev/null"], "--plot must end in one of"),
    ([*S, "--animate", "{d}/x.avi"], "--animate must end in one of .gif, .mp4"),
    ([*S, "--animate", "{d}/afile/x.gif"], "--animate"),
    # simulate: options
    (["simulate", "--J", "-1"], "'--J': must lie in (0, 10000]"),
    (["simulate", "--J", "nan"], "'--J': must be finite"),
    (["simulate", "--J", "abc"], "'abc' is not a valid float"),
    (["simulate", "--J", "4.7", "--k", "0"], "'--k': must lie in (0, 1e+06]"),
    (["simulate", "--J", "4.7", "--k", "-inf"], "'--k': must be finite"),
    (["simulate", "--J", "4.7", "--wavelengths", "0"], "'--wavelengths': must be an integer in [1, inf]"),
    (["simulate", "--J", "4.7", "--modes", "2"], "'--modes': 2 is not in the range"),
    (["simulate", "--J", "4.7", "--method", "euler"], "'euler' is not one of"),
    (["simulate", "--J", "4.7", "--init", "square"], "'square' is not one of"),
    (["simulate", "--J", "4.7", "--amplitude", "0"], "'--amplitude': must lie in [1e-12, 10]"),
    (["simulate", "--J", "4.7", "--seed", "-1"], "seed must be an integer >= 0"),
    (["simulate", "--J", "4.7", "--t-end", "0"], "'--t-end': must lie in (0, 1e+09]"),
    (["simulate", "--J", "4.7", "--steady-tol", "-1"], "'--steady-tol': must lie in (0, 1)"),
    (["simulate", "--J", "4.7", "--snapshots", "1"], "--snapshots"),
    (["simulate", "--J", "4.7", "--model", "dune"], "'dune' is not one of"),
    (["simulate", "--J", "4.7", "--no-such-option"], "No such option"),
    (["simulate"], "J"),
    # branch
    ([*B, "--out", "{d}/x.png"], "--out must end in one of .nc"),
    ([*B, "--out", "{d}/sim.nc"], "is a 'simulate' file, not a 'branch' file"),
    ([*B, "--plot", "/dev/null"], "--plot must end in one of"),
    ([*B, "--plot", "{d}/afile/x.png"], "--plot"),
    (["branch", "--J", "-2"], "'--J': must lie in"),
    (["branch", "--J", "4.8", "--n-points", "1"], "'--n-points': must be an integer in [2, 100000]"),
    # reproduce
    ([*R, "--out", "{d}/afile"], "exists and is not a folder"),
    ([*R, "--out", "{d}/missing/deeper"], "does not exist; create it first"),
    ([*R, "--out", "/proc/self/r"], "is not writable"),
    ([*R, "--out", "{d}/repro_bad"], "exists and is not a .nc file written by saltation"),
    ([*R, "--out", "{d}/r", "--workers", "0"], "--workers"),
    ([*R, "--out", "{d}/r", "--paper", "{d}/none.tex"], "--paper must name the paper's TeX file"),
    ([*R, "--out", "{d}/r", "--scheduler", ""], "--scheduler must be a Dask scheduler address"),
    ([*R, "--out", ""], "must name a folder"),
    # linear
    (["linear", "--plot", "{d}/x.gif"], "--plot must end in one of .png, .pdf, .svg"),
    (["linear", "--plot", "{d}/text.png"], "exists and is not a .png file"),
    (["linear", "--J", "0"], "'--J': must lie in (0, 10000]"),
    # output folders that are the user's: refused before any work, nothing touched
    ([*R, "--out", "{d}/mine"], "holds 'report.md', which saltation did not write there"),
    ([*R, "--out", "{d}/mine_figure"], "holds 'figures/mine.png', which saltation did not write there"),
    ([*R, "--out", "{d}/mine_backup"], "holds '.data.backup01.tmp', which saltation did not write there"),
    ([*R, "--out", "{d}/lk"], "holds '.saltation.lock', which saltation did not write there"),
    ([*R, "--out", "{d}/lk", "--overwrite"], "its lock file '.saltation.lock' is a symbolic link"),
]


def test_the_catalogue_is_large():
    assert len(CATALOGUE) >= 40


@pytest.mark.parametrize(("args", "fragment"), CATALOGUE, ids=[" ".join(a)[:60] for a, _ in CATALOGUE])
def test_bad_input_is_one_line_exit_2_and_writes_nothing(hostile, capsys, args, fragment):
    before = _tree(hostile)
    argv = [a.replace("{d}", str(hostile)) for a in args]
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2, err
    assert fragment in err
    assert len(err.strip().splitlines()) == 1 and err.startswith("saltation: error: ")
    assert "Traceback" not in err and out == ""
    assert _tree(hostile) == before


def test_dev_null_through_the_console_script(tmp_path):
    # once a segfault (exit 139) after the whole computation
    proc = subprocess.run(
        [sys.executable, "-m", "saltation.cli", "simulate", "--J", "4.7", "--out", "/dev/null"],
        capture_output=True,
        text=True,
        check=False,
        cwd=tmp_path,
    )
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------ overwrite
def test_overwrite_replaces_a_file_of_another_kind(tmp_path, capsys):
    target = tmp_path / "run.nc"
    write_dataset(_small_dataset("branch"), target)
    assert main([*S, "--out", str(target)]) == 2
    assert main([*S, "--out", str(target), "--overwrite", "--quiet"]) == 0
    assert open_simulation(target).attrs["saltation_file_kind"] == "simulate"
    # a file of the same kind is replaced without asking
    assert main([*S, "--out", str(target), "--quiet"]) == 0
    capsys.readouterr()


def test_check_output_path_api_names_the_option(tmp_path):
    with pytest.raises(ValueError, match=r"^path must end in one of \.nc"):
        check_output_path(tmp_path / "x.txt", option="path")
    with pytest.raises(TypeError, match="--out must be a path"):
        check_output_path(3, option="--out")  # type: ignore[arg-type]
    assert check_output_path(tmp_path / "new.nc") == tmp_path / "new.nc"


# ------------------------------------------------------------------ quiet, progress
def test_quiet_prints_results_only_and_no_progress_bar_off_a_terminal(tmp_path, capsys):
    out = tmp_path / "r.nc"
    assert main([*S, "--out", str(out), "--quiet"]) == 0
    stdout, err = capsys.readouterr()
    assert "a1 =" in stdout and "wrote" not in stdout and err == ""
    # stderr is not a terminal under pytest: no bar even without --quiet
    assert main([*S, "--out", str(out)]) == 0
    stdout, err = capsys.readouterr()
    assert f"wrote {out}" in stdout and "it/s" not in err and "%|" not in err


# ------------------------------------------------------------------ Ctrl-C
def _interrupt_after(monkeypatch, n: int) -> None:
    calls = {"n": 0}
    advance = SpectralETDRK4.advance

    def interrupted(self, t_limit):
        calls["n"] += 1
        if calls["n"] == n:
            raise KeyboardInterrupt
        return advance(self, t_limit)

    monkeypatch.setattr(SpectralETDRK4, "advance", interrupted)


@pytest.mark.parametrize("mode", ["--json", "text"])
def test_ctrl_c_exits_130_in_every_mode_and_keeps_the_file(monkeypatch, tmp_path, capsys, mode):
    _interrupt_after(monkeypatch, 4)
    out = tmp_path / "partial.nc"
    args = ["simulate", "--J", "4.7", "--modes", "8", "--out", str(out)] + ([mode] if mode == "--json" else [])
    assert main(args) == 130
    stdout = capsys.readouterr().out
    if mode == "--json":
        assert json.loads(stdout)["status"] == "INTERRUPTED"
    ds = open_simulation(out)
    assert ds.attrs["status"] == "interrupted" and ds.time.size >= 1


# ------------------------------------------------------------------ scheduler
def test_unreachable_scheduler_is_a_one_line_connection_error_before_any_file(tmp_path, capsys):
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    out = tmp_path / "repro"
    start = time.perf_counter()
    address = f"tcp://127.0.0.1:{port}"
    code = main(["reproduce", "--quick", "--out", str(out), "--scheduler", address, "--scheduler-timeout", "0.5"])
    elapsed = time.perf_counter() - start
    err = capsys.readouterr().err
    assert code == 1
    assert err.startswith("saltation: connection error: no Dask scheduler answers at") and err.count("\n") == 1
    assert "within 0.5 s" in err and elapsed < 15
    assert not out.exists()
    # the default wait is SCHEDULER_TIMEOUT; a wait outside (0, 3600] s is refused before any connection
    (option,) = [p for p in app.commands["reproduce"].params if p.name == "scheduler_timeout"]
    assert option.default == SCHEDULER_TIMEOUT
    assert main(["reproduce", "--quick", "--out", str(out), "--scheduler", address, "--scheduler-timeout", "-1"]) == 2
    assert "--scheduler-timeout" in capsys.readouterr().err and not out.exists()


# ------------------------------------------------------------------ the plot of a big run
def test_plot_of_a_run_with_many_modes(tmp_path, capsys):
    # once "n_points must be >= 511 for 256 modes" after the run
    plot = tmp_path / "big.png"
    assert main(["simulate", "--J", "4.7", "--modes", "256", "--t-end", "0.02", "--plot", str(plot), "-q"]) == 0
    assert plot.read_bytes().startswith(b"\x89PNG")
    capsys.readouterr()


def test_snapshots_are_evenly_spaced_and_the_run_unchanged():
    model = get_model("no", 4.7)
    plain = simulate(model, 4.4934, t_end=5.0, resolution=Resolution(n_modes=16))
    even = simulate(
        model,
        4.4934,
        t_end=5.0,
        resolution=Resolution(n_modes=16),
        output=Output(snapshot_interval=0.1, max_snapshots=20),
    )
    t = even.snapshot_times
    spacing = np.diff(t[:-1])
    assert t[0] == 0.0 and np.allclose(spacing, spacing[0], rtol=1e-9, atol=1e-12) and t.size <= 22
    assert spacing[0] == pytest.approx(0.4)  # 0.1 doubled twice to keep at most 20
    # the steps land on the snapshot times; the solution agrees within the step control's error
    assert even.diagnostics["a1"] == pytest.approx(plain.diagnostics["a1"], rel=1e-4)
    with pytest.raises(ValueError, match="snapshot_interval must be finite and > 0"):
        simulate(model, 4.4934, output=Output(snapshot_interval=0.0))


def test_animation_is_written(tmp_path, capsys):
    gif = tmp_path / "bed.gif"
    assert main([*S, "--animate", str(gif), "--snapshots", "6", "-q"]) == 0
    assert gif.read_bytes().startswith(b"GIF8")
    capsys.readouterr()


def test_a_netcdf_file_without_a_kind_is_replaced_only_with_overwrite(tmp_path, capsys):
    # a saltation_version but no saltation_file_kind: not a file of this command, whoever wrote it
    old = xr.Dataset({"v": ("n", np.arange(2.0))}, attrs={"saltation_version": "0.1.0"})
    target = tmp_path / "old.nc"
    old.to_netcdf(target, engine="h5netcdf")
    assert main([*S, "--out", str(target), "-q"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--overwrite" in err and "not written by this version" in err
    with xr.open_dataset(target, engine="h5netcdf") as held:
        assert "saltation_file_kind" not in held.attrs  # left alone
    assert main([*S, "--out", str(target), "--overwrite", "-q"]) == 0
    assert open_simulation(target).attrs["saltation_file_kind"] == "simulate"
    capsys.readouterr()
