"""The report's sections from small stores: content against the stored values, and a killed run resumed.

The studies are the real sections with fewer and smaller tasks (tests/_small_study.py):
seconds each, where the full study's sections take minutes.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import zarr

from _small_study import SMALL
from saltation.report import fmt
from saltation.reproduce import reproduce
from saltation.sweeps._jobstore import TaskStore

# The module's fixtures are shared by its tests: under xdist (--dist loadgroup) they run on one
# worker, so each is computed once, not once per worker.
pytestmark = pytest.mark.xdist_group("report_sections")

HERE = Path(__file__).parent


def _run(out: Path, *names: str):
    return reproduce(out, sections=[SMALL[n] for n in names], workers=2, progress=False)


def _store(out: Path, name: str) -> TaskStore:
    section = SMALL[name]
    return TaskStore(out / "sweeps", section.name, section.tasks(False))


def _table_after(md: str, marker: str) -> list[list[str]]:
    """The first table after the line that contains ``marker``: header and rows."""
    lines, seen = [], False
    for line in md.splitlines():
        if marker in line:
            seen = True
        elif seen and line.startswith("|"):
            lines.append(line)
        elif seen and lines:
            break
    rows = [[c.strip() for c in line.strip("|").split("|")] for line in lines]
    return [rows[0], *rows[2:]]


def _without_timings(md: str) -> str:
    """The report without what differs between runs: the date, the task counts and the Run table."""
    head, rest = md.split("## Run", 1)
    rest = rest.split("\n## ", 1)[1]
    lines = [ln for ln in head.splitlines() if not re.match(r"^(saltation \S+, written|\w+: \d+ tasks:)", ln)]
    return "\n".join(lines) + "\n## " + rest


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """One small study of the three sections that the quick run leaves out or trims."""
    out = tmp_path_factory.mktemp("small")
    result = _run(out, "planform", "field", "lattice")
    assert result.status == "complete", result.message
    return out, (out / "report.md").read_text(encoding="utf-8")


def test_planform_section_is_the_stored_runs(small):
    out, md = small
    store = _store(out, "planform")
    run = store.value("run-no-J4.8")  # the dataset the worker returned, as stored
    assert run is not None and run.attrs["task_status"] == "done"
    table = _table_after(md, "The 2D bed h_t")
    header, (row,) = table[0], table[1:]
    cells = dict(zip(header, row, strict=True))
    assert cells["J"] == fmt(run.attrs["run_J"]) and cells["k"] == fmt(run.attrs["run_k"])
    assert cells["wavelength [L0]"] == fmt(float(run.wavelength[-1]))
    assert cells["v, 1D ripple at k, 32 modes"] == fmt(run.attrs["run_v_1d"])
    assert cells["Eckhaus band"] == f"[{fmt(run.attrs['run_eckhaus_low'])}, {fmt(run.attrs['run_eckhaus_high'])}]"
    assert cells["defects"] == str(int(run.defects[-1]))
    region = store.value("region-no-J4.7")
    d_perp = float(np.asarray(region["d_perp"])[0])
    assert f"D⊥ = {fmt(d_perp)}" in md
    for stem in ("planform_fields", "planform_defects", "planform_wavelength", "planform_stability"):
        assert (out / "figures" / f"{stem}.png").stat().st_size > 1000


def test_lattice_section_is_the_stored_runs(small):
    out, md = small
    store = _store(out, "lattice")
    runs = store.grid("lattice_comparison")  # the store the workers wrote, point by point
    assert (runs.status == 1).all()
    table = _table_after(md, "## Lattice model")
    rows = table[1:]
    assert len(rows) == runs.sizes["L0"] * runs.sizes["jump"]
    for row in rows:
        cells = dict(zip(table[0], row, strict=True))
        p = runs.sel(L0=float(cells["L0"]), jump=cells["jump"]).squeeze()
        assert cells["λ/L0 lattice"] == format(float(p.lattice_wavelength_L0), ".4g")
        v = f"{float(p.lattice_drift_velocity_continuum):+.3f}"
        assert (
            cells["v lattice"].startswith(v)
            and cells["v travelling"] == f"{float(p.lattice_travelling_phase_velocity):+.3f}"
        )
    conv = store.value("convergence-L0=10.5")
    (row,) = _table_after(md, "Single-wave-number check")[1:]
    assert row[0] == "10.5" and row[2] == f"{float(conv.v_lattice[0]):+.4f}"
    assert row[3] == f"{float(conv.v_travelling[0]):+.4f}"
    written = xr.open_dataset(out / "lattice_convergence.nc", engine="h5netcdf").load()
    assert float(written.v_lattice[0]) == float(conv.v_lattice[0])


def test_field_section_is_the_stored_tasks(small):
    out, md = small
    store = _store(out, "field")
    for J in (4.7, 4.8, 5.0):
        v = store.value(f"speed-no-J{J:g}")
        assert f"| `no` | {fmt(J)} | {fmt(v['v'], abs(v['v']) * v['error_estimate'])} |" in md
    rows = _table_after(md, "### Where does each law turn the drift?")[1:]
    for key, row in zip(("sweep-slope-ejection-alpha-J6-to4", "sweep-slope-ejection-alpha-J6-to-4"), rows, strict=True):
        sweep = store.value(key)["sweep"]
        assert row[:4] == [
            "`slope-ejection`",
            "alpha",
            fmt(6.0),
            f"{fmt(sweep['default'])} → {fmt(sweep['points'][-1]['value'])}",
        ]
        assert row[5] == ("—" if sweep["reversal"] is None else sweep["reversal_text"])
        assert row[-1] == sweep["end"]
    assert "continued branch, 16 modes" in md  # the tasks' own resolution


def _done(out: Path, name: str) -> int:
    """Units of the section stored so far (job files and grid points), read without touching the store."""
    folder = out / "sweeps" / name
    jobs = len([p for p in folder.glob("*") if p.suffix in (".nc", ".json")]) if folder.is_dir() else 0
    grid = out / "sweeps" / "lattice_comparison.zarr"
    points = 0
    if name == "lattice" and grid.exists():
        try:
            points = int((np.asarray(zarr.open_group(str(grid), mode="r")["status"][...]) > 0).sum())
        except Exception:  # the store is being created
            points = 0
    return jobs + points


@pytest.mark.parametrize("name", ["lattice", "field"])
def test_a_run_killed_inside_a_section_resumes_and_gives_the_same_report(tmp_path, name, small):
    total = sum(t.grid.size if hasattr(t, "grid") else 1 for t in SMALL[name].tasks(False))
    killed = tmp_path / "killed"
    env = {**os.environ, "MPLBACKEND": "Agg", "OPENBLAS_NUM_THREADS": "1", "PYTHONPATH": str(HERE)}
    proc = subprocess.Popen(
        [sys.executable, str(HERE / "_small_study.py"), str(killed), name],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and _done(killed, name) < 1 and proc.poll() is None:
            time.sleep(0.02)
        assert proc.poll() is None, "the study finished before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)  # inside the section: some of its tasks stored, others running
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    stored = _done(killed, name)
    assert 1 <= stored < total
    resumed = _run(killed, name)
    counts = resumed.counts[name]
    assert counts.skipped >= 1 and counts.done >= 1 and counts.done + counts.skipped == total
    # The reference: the module's uninterrupted study, its stored tasks rendered for this section alone.
    shutil.copytree(small[0] / "sweeps", tmp_path / "reference" / "sweeps")
    # with the record that says the store is saltation's (else the folder is refused as another's)
    shutil.copy(small[0] / ".saltation-manifest.json", tmp_path / "reference")
    reference = _run(tmp_path / "reference", name)
    assert reference.counts[name].done == 0 and reference.counts[name].skipped == total
    mine = _without_timings((killed / "report.md").read_text(encoding="utf-8"))
    assert mine == _without_timings((tmp_path / "reference" / "report.md").read_text(encoding="utf-8"))


def test_reproduce_help_names_every_section():
    from saltation.cli import app
    from saltation.reproduce import SECTIONS

    (option,) = [p for p in app.commands["reproduce"].params if p.name == "sections"]
    listed = str(option.help).split("of:")[1].split(";")[0]
    assert [s.strip(" .,") for s in listed.split(",")] == [s.name for s in SECTIONS]
    # the default leaves out exactly the sections computed on request, and says so
    for s in SECTIONS:
        assert (f"all but {s.name}" in str(option.help)) == s.on_request


def test_sections_on_request_only_by_name_or_all():
    from saltation.reproduce import SECTIONS, select_sections

    on_request = [s for s in SECTIONS if s.on_request]
    assert on_request, "the dynamics of long beds is computed on request"
    assert select_sections(None) == tuple(s for s in SECTIONS if not s.on_request)
    assert select_sections("all") == SECTIONS
    assert select_sections(on_request[0].name) == (on_request[0],)
    with pytest.raises(ValueError, match="or all"):
        select_sections("all,paper")


def test_the_2d_domains_come_from_the_laws_declared_cost():
    """A law as cheap as NO's gets 12 critical wavelengths a side; one at least twice as dear half that,
    whatever it is called: the paper relations keep the 12 and 6 of the report."""
    from saltation.models import get_law
    from saltation.reproduce.sections.planform import BASE_WAVELENGTHS, report_wavelengths

    assert report_wavelengths("no") == BASE_WAVELENGTHS == 12
    assert report_wavelengths("symmetric") == 6
    for name in ("slope-ejection", "shadowing"):
        cost = get_law(name, 5.0).relative_cost
        assert report_wavelengths(name) == (12 if cost < 2.0 else 6)
