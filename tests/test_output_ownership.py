"""The user's folder is the user's: saltation writes only where it wrote before, never through a link,
removes only its own temporaries, trusts a stored result only while its checksum holds, and takes
any file name the system takes."""

from __future__ import annotations

import hashlib
import io
import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from saltation._output import (
    LOCK_NAME,
    MANIFEST_NAME,
    OwnedFolder,
    atomic_path,
    check_owned_folder,
    create_exclusive,
    output_lock,
    remove_stale_temporaries,
    write_text_atomic,
)
from saltation.cli import main
from saltation.report import ReportOutput
from saltation.sweeps import Job, SerialExecutor, run_tasks
from saltation.sweeps._jobstore import JobStore, record_checksum

QUICK = ["reproduce", "--quick", "--sections", "paper", "--workers", "1", "--no-progress"]


def _tree(root: Path) -> dict[str, str]:
    """Every file under ``root`` (links as their target) with the SHA-256 of its bytes."""
    state = {}
    for path in sorted(root.rglob("*")):
        rel = str(path.relative_to(root))
        if path.is_symlink():
            state[rel] = "-> " + os.readlink(path)
        elif path.is_file():
            state[rel] = hashlib.sha256(path.read_bytes()).hexdigest()
    return state


def _dead_pid() -> int:
    proc = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, check=True)
    return int(proc.stdout)


def _host() -> str:
    import re
    import socket

    return re.sub(r"[^A-Za-z0-9]", "_", socket.gethostname())[:16] or "host"


# ------------------------------------------------------------------ whose folder
def test_a_file_of_the_user_is_refused_in_one_line_before_any_work(tmp_path, capsys):
    mine = tmp_path / "mine"
    (mine / "figures").mkdir(parents=True)
    (mine / "report.md").write_text("notes\n")
    (mine / "report.html").write_text("<html>my page</html>\n")
    (mine / ".data.backup01.tmp").write_text("keep\n")
    before = _tree(mine)
    assert main([*QUICK, "--out", str(mine)]) == 2
    out, err = capsys.readouterr()
    (line,) = err.splitlines()
    assert line.startswith(f"saltation: error: --out {str(mine)!r} holds '.data.backup01.tmp', which saltation ")
    assert line.endswith("pass --overwrite") and out == ""
    assert _tree(mine) == before  # nothing written, not even the lock
    # the first foreign file by name; one below a folder is named with its folder
    (mine / ".data.backup01.tmp").unlink()
    (mine / "report.md").unlink()
    (mine / "report.html").unlink()
    (mine / "figures" / "mine.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    with pytest.raises(ValueError, match=r"holds 'figures/mine\.png', which saltation did not write"):
        check_owned_folder(mine)


def test_overwrite_writes_beside_the_users_files_and_remembers_them(tmp_path, monkeypatch):
    from saltation.reproduce import _study

    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("my notes\n")
    seen = {}

    def fake(out_, *args):  # the study itself is not what is tested here
        seen["owned"] = OwnedFolder(out_)
        raise KeyboardInterrupt

    monkeypatch.setattr(_study, "_reproduce", fake)
    with pytest.raises(ValueError, match=r"holds 'notes\.txt'"):
        _study.reproduce(out, quick=True, workers=1, sections="paper")
    assert "owned" not in seen
    with pytest.raises(KeyboardInterrupt):
        _study.reproduce(out, quick=True, workers=1, sections="paper", overwrite=True)
    owned = seen["owned"]
    assert owned.accepted == {"notes.txt"} and "sweeps" in owned.trees
    assert (out / "notes.txt").read_text() == "my notes\n"
    # accepted once: the next run into the folder is not asked about it again, a new file is
    assert _study.check_outputs(out, quick=True, sections=_study.select_sections("paper")) == set()
    (out / "more.txt").write_text("x\n")
    with pytest.raises(ValueError, match=r"holds 'more\.txt'"):
        check_owned_folder(out)


def test_a_run_killed_in_a_write_leaves_a_folder_that_is_still_its_own(tmp_path):
    out = tmp_path / "repro"
    child = textwrap.dedent(
        f"""
        import os, signal
        from pathlib import Path
        from saltation._output import OwnedFolder, atomic_path, output_lock, write_text_atomic
        out = Path({str(out)!r})
        with output_lock(out):
            owned = OwnedFolder(out)
            owned.claim(trees=("sweeps",))
            (out / "sweeps" / "paper").mkdir(parents=True)
            write_text_atomic("{{}}", out / "sweeps" / "paper" / "a.json")
            owned.claim("report.md", "figures/fig.png")
            (out / "figures").mkdir()
            with atomic_path(out / "figures" / "fig.png") as tmp:
                tmp.write_bytes(b"half a figure")
                os.kill(os.getpid(), signal.SIGKILL)
        """
    )
    proc = subprocess.run([sys.executable, "-c", child], check=False, capture_output=True)
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    (left,) = (out / "figures").iterdir()
    assert left.name.startswith(".saltation-fig.png.")
    check_owned_folder(out)  # no --overwrite needed to resume
    with output_lock(out):
        assert remove_stale_temporaries(out / "figures", locked=True) == [left]


# ------------------------------------------------------------------ temporaries
def test_only_saltations_temporaries_of_dead_processes_are_removed(tmp_path):
    dead, host = _dead_pid(), _host()
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        (tmp_path / "figures").mkdir()
        users = [tmp_path / ".data.backup01.tmp", tmp_path / "figures" / ".mine.abcdefgh.tmp"]
        live = tmp_path / f".saltation-report.md.{host}-{sleeper.pid}-0123abcd.tmp"  # another run, writing
        stale = tmp_path / f".saltation-report.md.{host}-{dead}-0123abcd.tmp"
        for path in [*users, live, stale]:
            path.write_text("x\n")
        for folder in (tmp_path, tmp_path / "figures"):
            remove_stale_temporaries(folder)
        assert all(p.exists() for p in [*users, live]) and not stale.exists()
        with output_lock(tmp_path):  # the lock does not make the user's files saltation's
            remove_stale_temporaries(tmp_path / "figures", locked=True)
        assert all(p.exists() for p in users)
    finally:
        sleeper.kill()
        sleeper.wait()


# ------------------------------------------------------------------ never through a link
def test_the_lock_is_never_written_through_a_symbolic_link(tmp_path, capsys):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    lk = tmp_path / "lk"
    lk.mkdir()
    (lk / LOCK_NAME).symlink_to("../victim.txt")
    with pytest.raises(ValueError, match=r"lock file '\.saltation\.lock' is a symbolic link, not saltation's lock"):
        with output_lock(lk):
            pass
    assert main([*QUICK, "--out", str(lk)]) == 2  # refused before any work (the link is not saltation's)
    assert "holds '.saltation.lock'" in capsys.readouterr().err
    assert main([*QUICK, "--out", str(lk), "--overwrite"]) == 2  # and under --overwrite, by the lock itself
    (line,) = capsys.readouterr().err.splitlines()
    assert "is a symbolic link, not saltation's lock" in line
    assert victim.read_text() == "precious\n" and (lk / LOCK_NAME).is_symlink()


def test_new_files_are_never_created_through_a_symbolic_link(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    (tmp_path / "to_victim").symlink_to(victim)
    (tmp_path / "to_nowhere").symlink_to(tmp_path / "created.txt")
    for name in ("to_victim", "to_nowhere"):
        with pytest.raises(FileExistsError):
            create_exclusive(tmp_path / name)
    assert victim.read_text() == "precious\n" and not (tmp_path / "created.txt").exists()
    # a symbolic link at the target itself is replaced by the new file, its target untouched
    (tmp_path / "report.md").symlink_to(victim)
    write_text_atomic("mine\n", tmp_path / "report.md")
    assert not (tmp_path / "report.md").is_symlink() and (tmp_path / "report.md").read_text() == "mine\n"
    assert victim.read_text() == "precious\n"
    with atomic_path(tmp_path / "x.nc") as tmp:  # the temporary carries saltation's prefix, host and pid
        assert tmp.name.startswith(f".saltation-x.nc.{_host()}-{os.getpid()}-")


# ------------------------------------------------------------------ stored tasks carry their checksum
def constants(scale: float) -> dict:
    """A job: a few numbers, as the study's theory jobs give."""
    return {"a1": 0.1234567891234 * scale, "rows": [{"J": 4.65, "band": [4.35312546, 4.63667971]}]}


def _run(tmp_path: Path) -> tuple[dict, str]:
    stream = io.StringIO()
    jobs = {"paper": [Job("theory", constants, {"scale": 2.0})]}
    counts = run_tasks(jobs, tmp_path, executor=SerialExecutor(), stream=stream, bars=False)
    return counts["paper"], stream.getvalue()


def test_a_stored_task_with_one_changed_digit_is_computed_again_with_one_line(tmp_path):
    first, _ = _run(tmp_path)
    assert first.done == 1
    path = tmp_path / "paper" / "theory.json"
    good = path.read_text()
    assert json.loads(good)["sha256"] == record_checksum(json.loads(good))
    path.write_text(good.replace("4.35312546", "4.35312547"))
    again, text = _run(tmp_path)
    (line,) = [t for t in text.splitlines() if "stored task" in t]
    assert line == (
        f"stored task {str(path)!r} fails its checksum (its content changed since it was written); computing it again"
    )
    assert again.done == 1 and again.skipped == 0
    assert json.loads(path.read_text())["value"] == json.loads(good)["value"] == constants(2.0)
    third, text = _run(tmp_path)  # and trusted again
    assert third.skipped == 1 and "stored task" not in text


@pytest.mark.parametrize(("value", "what"), [({}, "an empty mapping"), (None, "NoneType"), ([1.0], "list")])
def test_a_stored_task_without_its_tasks_shape_is_computed_again(tmp_path, value, what):
    _run(tmp_path)
    path = tmp_path / "paper" / "theory.json"
    record = json.loads(path.read_text())
    record["value"] = value
    record["sha256"] = record_checksum(record)  # a file that passes its checksum, yet is no result
    path.write_text(json.dumps(record))
    again, text = _run(tmp_path)
    assert f"holds no value of its task's shape ({what}, not a mapping of results); computing it again" in text
    assert again.done == 1
    assert JobStore(tmp_path / "paper").get("theory").value == constants(2.0)


def test_a_stored_task_without_a_checksum_is_computed_again(tmp_path):
    _run(tmp_path)
    path = tmp_path / "paper" / "theory.json"
    record = json.loads(path.read_text())
    del record["sha256"]
    path.write_text(json.dumps(record))
    again, text = _run(tmp_path)
    assert "carries no checksum" in text and again.done == 1


def test_a_stored_dataset_task_carries_its_checksum(tmp_path):
    import h5py

    rng = np.random.default_rng(7)
    ds = xr.Dataset(
        {"h": (("t", "x"), rng.standard_normal((3, 5))), "flag": ("t", np.array([True, False, True]))},
        coords={"t": [0.0, 0.5, 1.0], "label": ("t", np.array(["a", "bb", "c"]))},
    )
    store = JobStore(tmp_path)
    store.put("run", ds, "", 1.5, "id")
    back = JobStore(tmp_path).get("run")  # read from the file: its checksum holds
    assert back is not None and back.success and not JobStore(tmp_path).notes
    np.testing.assert_array_equal(back.value["h"].values, ds["h"].values)
    with h5py.File(tmp_path / "run.nc", "r+") as f:
        f["h"][1, 2] = f["h"][1, 2] + 1e-12
    reread = JobStore(tmp_path)
    assert reread.get("run") is None
    (note,) = reread.notes
    assert note.endswith("fails its checksum (its content changed since it was written); computing it again")


# ------------------------------------------------------------------ figures carry their checksum
def test_a_figure_whose_bytes_changed_is_drawn_again(tmp_path):
    from matplotlib.figure import Figure

    drawn = []

    def draw():
        drawn.append(1)
        fig = Figure(figsize=(2, 2))
        fig.add_subplot().plot([0, 1], [1, 0])
        return fig

    def render():
        output = ReportOutput(tmp_path)
        output.figure("line", draw, inputs={"y": [1, 0]})
        output.flush()
        return output

    render()
    path = tmp_path / "figures" / "line.png"
    good = path.read_bytes()
    assert "figures/line.png" in OwnedFolder(tmp_path).files  # recorded as saltation's
    assert render().kept == ["line"] and len(drawn) == 1
    damaged = bytearray(good)
    damaged[len(damaged) // 2] ^= 0xFF  # same size, other bytes
    path.write_bytes(bytes(damaged))
    output = render()
    assert len(drawn) == 2 and path.read_bytes() == good
    assert output.notes == [f"figure {str(path)!r} changed since it was written (its checksum); drawing it again"]
    assert render().kept == ["line"] and len(drawn) == 2


# ------------------------------------------------------------------ names
def _simulate(args: list, cwd: Path, **env: str) -> subprocess.CompletedProcess:
    base = [sys.executable, "-m", "saltation.cli", "simulate", "--J", "4.7", "--modes", "8", "--t-end", "0.1"]
    return subprocess.run(
        [*base, *args], capture_output=True, cwd=cwd, check=False, env={**os.environ, "MPLBACKEND": "Agg", **env}
    )


def test_names_that_are_not_utf8_or_not_ascii_are_written_end_to_end(tmp_path):
    import h5netcdf

    proc = _simulate(["--out", "ok.nc", "--plot", b"\xff.png"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert sorted(os.listdir(os.fsencode(tmp_path))) == [b"ok.nc", b"\xff.png"]
    proc = _simulate(["--out", "ü.nc"], tmp_path, LC_ALL="C", LANG="C", PYTHONUTF8="0")
    assert proc.returncode == 0, proc.stderr
    with h5netcdf.File(tmp_path / "ü.nc", "r") as f:
        assert "--out 'ü.nc'" in f.attrs["history"]


def test_a_name_the_file_system_cannot_encode_is_refused_before_any_work(tmp_path):
    code = "from saltation._output import check_output_path as c; c('\\u00fc.nc', option='--out')"
    proc = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        check=False,
        env={**os.environ, "LC_ALL": "C", "LANG": "C", "PYTHONUTF8": "0"},
    )
    assert "ValueError: --out" in proc.stderr and "cannot be named on this file system" in proc.stderr
    assert list(tmp_path.iterdir()) == []


def test_the_record_itself_is_saltations_and_lists_what_it_wrote(tmp_path):
    owned = OwnedFolder(tmp_path / "new")
    assert owned.foreign() == []  # a missing folder holds nothing
    owned.claim("report.md", trees=("sweeps",))
    held = json.loads((tmp_path / "new" / MANIFEST_NAME).read_text())
    assert held["files"] == ["report.md"] and held["trees"] == ["sweeps"]
    (tmp_path / "new" / "sweeps" / "points.zarr").mkdir(parents=True)
    (tmp_path / "new" / "sweeps" / "points.zarr" / "zarr.json").write_text("{}")
    assert OwnedFolder(tmp_path / "new").foreign() == []
    (tmp_path / "new" / MANIFEST_NAME).write_text("not json")  # a damaged record vouches for nothing
    assert OwnedFolder(tmp_path / "new").foreign(first=False) == ["sweeps/points.zarr/zarr.json"]
