"""``saltation reproduce --scheduler`` on a real Dask cluster: a scheduler and workers in processes of their own.

The cluster (``dask scheduler`` and two ``dask worker --nthreads 1``, on loopback, no
dashboards) is started once for the module and ended, process group and all, however
the tests end. Its runs are compared with one local run of the same sections.
"""

from __future__ import annotations

import contextlib
import http.server
import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import xarray as xr

from saltation.cli import main
from saltation.reproduce import reproduce

pytest.importorskip("distributed")

#: The cluster is shared by the module's tests: one xdist worker runs them all.
pytestmark = pytest.mark.xdist_group("cluster")

#: The cheapest section that still runs sweeps, jobs and then the writes after them
#: (two NetCDF datasets, figures, the report).
ARGS = ["reproduce", "--quick", "--sections", "paper", "--no-progress"]
#: Longest wait for a cluster to start, or for a run to end (a loaded 2-core machine
#: takes about a minute for the section; an idle one 15 s).
START_WAIT = 60.0
RUN_WAIT = 300.0
#: Seconds a client waits for a scheduler that went away, in the scheduler-kill test.
LOST_TIMEOUT = 3.0


def _kill_group(proc: subprocess.Popen) -> None:
    """End ``proc`` and every process it started (it leads its own session)."""
    if proc.poll() is None:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, signal.SIGKILL)
    with contextlib.suppress(subprocess.TimeoutExpired):
        proc.wait(timeout=10)


def _start(args: list[str], log: Path) -> subprocess.Popen:
    with open(log, "wb") as fh:
        return subprocess.Popen(
            args, stdout=fh, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True
        )


class Cluster:
    """A loopback scheduler and named workers (``w0``, ``w1``), each a process group of its own."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self.procs: list[subprocess.Popen] = []
        self.workers: dict[str, subprocess.Popen] = {}
        self.scheduler: subprocess.Popen | None = None
        self.address = ""

    def start(self, n_workers: int = 2) -> None:
        info = self.folder / "scheduler.json"
        info.unlink(missing_ok=True)
        py = [sys.executable, "-m"]
        self.scheduler = _start(
            [*py, "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
             "--scheduler-file", str(info)],
            self.folder / "scheduler.log",
        )  # fmt: skip
        self.procs.append(self.scheduler)
        deadline = time.monotonic() + START_WAIT
        while not self.address:
            assert self.scheduler.poll() is None, (self.folder / "scheduler.log").read_text()
            assert time.monotonic() < deadline, "the scheduler did not start"
            time.sleep(0.1)
            with contextlib.suppress(OSError, ValueError, KeyError):  # not there, or not written whole yet
                self.address = json.loads(info.read_text())["address"]
        for i in range(n_workers):
            name = f"w{i}"
            self.workers[name] = _start(
                [*py, "distributed.cli.dask_worker", "--scheduler-file", str(info), "--nthreads", "1",
                 "--no-nanny", "--no-dashboard", "--host", "127.0.0.1", "--name", name],
                self.folder / f"{name}.log",
            )  # fmt: skip
            self.procs.append(self.workers[name])
        with self.client() as client:
            client.wait_for_workers(n_workers, timeout=START_WAIT)

    @contextlib.contextmanager
    def client(self) -> Iterator:
        from distributed import Client

        client = Client(self.address, timeout=10, set_as_default=False)
        try:
            yield client
        finally:
            client.close()

    def stop(self) -> None:
        for proc in self.procs:
            _kill_group(proc)
        self.procs = []
        self.workers = {}
        self.scheduler = None
        self.address = ""


@pytest.fixture(scope="module")
def cluster(tmp_path_factory) -> Iterator[Cluster]:
    c = Cluster(tmp_path_factory.mktemp("cluster"))
    try:
        c.start()
        yield c
    finally:
        c.stop()


@pytest.fixture
def running(cluster) -> Cluster:
    """The module's cluster, started again if a test killed its scheduler (one with a worker killed will do)."""
    if cluster.scheduler is None or cluster.scheduler.poll() is not None or not cluster.workers:
        cluster.stop()
        cluster.start()
    return cluster


@pytest.fixture(scope="module")
def local(tmp_path_factory) -> Path:
    """The same sections run locally, in this process, without figures (drawn in the submitting
    process whatever runs the tasks, they are a third of the cost; the cluster run draws them)."""
    out = tmp_path_factory.mktemp("local") / "out"
    reproduce(out, quick=True, sections="paper", workers=1, figures=False, progress=False)
    return out


def _without_timings(md: str) -> str:
    """The report without what differs between runs (the date, the task counts, the Run table)
    and without its Figures section."""
    head, rest = md.split("## Run", 1)
    rest = rest.split("\n## ", 1)[1]
    lines = [ln for ln in head.splitlines() if not re.match(r"^(saltation \S+, written|\w+: \d+ tasks:)", ln)]
    sections = ("\n".join(lines) + "\n## " + rest).split("\n## ")
    return "\n## ".join(s for s in sections if not s.startswith("Figures\n"))


def _dataset(path: Path) -> xr.Dataset:
    """A written dataset without what differs between runs: wall times and the command line."""
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        ds = ds.load().drop_vars("elapsed", errors="ignore")
    assert ds.attrs.pop("history")
    # a digest of the file's content, wall times included
    ds.attrs.pop("saltation_content_digest", None)
    return ds


def _same_results(out: Path, local: Path) -> None:
    for name in ("reproduction.nc", "eckhaus.nc"):
        xr.testing.assert_identical(_dataset(out / name), _dataset(local / name))
    md = (out / "report.md").read_text(encoding="utf-8")
    assert _without_timings(md) == _without_timings((local / "report.md").read_text(encoding="utf-8"))


def _stored(out: Path) -> int:
    """Tasks stored so far: job files and the sweeps' stored status chunks."""
    sweeps = out / "sweeps"
    jobs = len(list((sweeps / "paper").glob("*.json"))) + len(list((sweeps / "paper").glob("*.nc")))
    points = sum(1 for p in sweeps.glob("*.zarr/status/c/**/*") if p.is_file())
    return jobs + points


def _wait_stored(out: Path, proc: subprocess.Popen, count: int) -> None:
    deadline = time.monotonic() + RUN_WAIT
    while _stored(out) < count:
        assert proc.poll() is None, "the run ended before it was interrupted"
        assert time.monotonic() < deadline, "no task was stored"
        time.sleep(0.1)


def _saltation(args: list[str], log: Path) -> subprocess.Popen:
    return _start([sys.executable, "-m", "saltation", *args], log)


def _finish(proc: subprocess.Popen, log: Path, timeout: float = RUN_WAIT) -> tuple[int, str]:
    try:
        code = proc.wait(timeout=timeout)
    finally:
        _kill_group(proc)
    return code, log.read_text(encoding="utf-8", errors="replace")


def _no_failure_stored(out: Path) -> None:
    """Every point of the sweeps and every job of the store is done; none records an error."""
    from saltation.reproduce import SECTIONS
    from saltation.sweeps import GridJob, TaskStore

    (section,) = [s for s in SECTIONS if s.name == "paper"]
    store = TaskStore(out / "sweeps", "paper", section.tasks(True))
    for task in store.tasks:
        if isinstance(task, GridJob):
            ds = store.grid(task.name)
            assert (ds.status == 1).all() and (ds.error == "").all(), ds.error.values
        else:
            stored = store.get(task.key)
            assert stored is not None and stored.success and stored.error == "", (task.key, stored)


# ------------------------------------------------------------------------ tests
def test_reproduce_on_a_cluster_gives_the_local_report_and_datasets(running, local, tmp_path, capsys):
    out = tmp_path / "cluster"
    assert main([*ARGS, "--scheduler", running.address, "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "Traceback" not in err and re.search(r"^paper: 24 tasks: 24 done, 0 failed, 0 skipped", err, re.M), err
    _same_results(out, local)
    md = (out / "report.md").read_text(encoding="utf-8")
    assert f"Dask cluster at {running.address} (2 threads)" in md
    for stem in ("fig2_amplitude", "stability_jk"):
        assert (out / "figures" / f"{stem}.png").stat().st_size > 1000


def test_a_worker_address_is_refused_as_not_a_scheduler(running, tmp_path, capsys):
    with running.client() as client:
        (worker, *_) = client.scheduler_info()["workers"]
    out = tmp_path / "never"
    assert main([*ARGS, "--scheduler", worker, "--scheduler-timeout", "2", "--out", str(out)]) == 1
    (line,) = capsys.readouterr().err.splitlines()
    assert line == (
        f"saltation: connection error: {worker!r} answers, but not as a Dask scheduler (it is a Dask worker); "
        "give the address of a Dask scheduler, or leave --scheduler out to run on local worker processes"
    )
    assert not out.exists()


def test_a_killed_worker_costs_only_its_tasks(running, local, tmp_path):
    out, log = tmp_path / "worker-killed", tmp_path / "run.log"
    # The study without figures (they are drawn in the submitting process, not on the cluster).
    script = (
        "from saltation.reproduce import reproduce; "
        f"r = reproduce({str(out)!r}, quick=True, sections='paper', scheduler={running.address!r}, figures=False); "
        "print(r.status, r.message)"
    )
    proc = _start([sys.executable, "-c", script], log)
    try:
        _wait_stored(out, proc, 2)
        with running.client() as client:
            busy = {client.scheduler_info()["workers"][w]["name"]: t for w, t in client.processing().items() if t}
        assert busy, "no worker was computing"
        victim = sorted(busy)[0]
        os.killpg(running.workers[victim].pid, signal.SIGKILL)
        running.workers.pop(victim)
        code, text = _finish(proc, log)
    finally:
        _kill_group(proc)
    assert code == 0, text
    assert "complete paper: 24 tasks: 24 done, 0 failed, 0 skipped" in text, text
    _no_failure_stored(out)
    _same_results(out, local)


def test_a_killed_scheduler_is_one_line_and_the_store_resumes(running, local, tmp_path):
    out, log = tmp_path / "scheduler-killed", tmp_path / "run.log"
    args = [*ARGS, "--quiet", "--scheduler", running.address, "--scheduler-timeout", str(LOST_TIMEOUT)]
    proc = _saltation([*args, "--out", str(out)], log)
    address = running.address
    try:
        _wait_stored(out, proc, 2)
        assert running.scheduler is not None
        killed = time.monotonic()
        os.killpg(running.scheduler.pid, signal.SIGKILL)
        # the client tries to reconnect for its timeout, then gives up
        code, text = _finish(proc, log, timeout=LOST_TIMEOUT + 60)
        waited = time.monotonic() - killed
    finally:
        _kill_group(proc)
        running.stop()  # the workers of the dead scheduler: the next test starts a new cluster
    assert code == 1
    (line,) = text.splitlines()
    assert line.startswith(f"saltation: connection error: the Dask scheduler at '{address}' stopped answering"), line
    assert "is kept with" in line and "re-run the same command" in line, line
    assert waited < LOST_TIMEOUT + 30
    # a local run resumes from the store and gives the same report
    again = reproduce(out, quick=True, sections="paper", workers=1, figures=False, progress=False)
    counts = again.counts["paper"]
    assert counts.skipped >= 2 and counts.done > 0 and counts.done + counts.skipped == 24, counts
    _same_results(out, local)


class _QuietHandler(http.server.BaseHTTPRequestHandler):
    """An HTTP server's handler that logs nothing (the command's stderr is under test)."""

    def log_message(self, format: str, *args: object) -> None:
        pass


def test_an_http_server_is_refused_within_the_scheduler_timeout(tmp_path, capsys):
    """A peer that takes the connection and never answers the handshake (it waits for an HTTP request line)."""
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), _QuietHandler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    out = tmp_path / "never"
    address = f"tcp://127.0.0.1:{server.server_address[1]}"
    try:
        start = time.monotonic()
        code = main([*ARGS, "--scheduler", address, "--scheduler-timeout", "2", "--out", str(out)])
        wall = time.monotonic() - start
    finally:
        server.shutdown()
        server.server_close()
    assert code == 1
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith(f"saltation: connection error: no Dask scheduler answers at '{address}' within 2 s"), line
    # the timeout, and the start and end of the probe's event loop (a loaded machine gets slack)
    assert 2.0 <= wall < 2.0 + 3.0, wall
    assert not out.exists()


def test_files_are_written_locally_whatever_client_is_the_default(running, tmp_path):
    """A connected Client is dask's default scheduler: xarray would ask it for a lock named after
    the in-memory file, which the scheduler of another process does not know."""
    import numpy as np
    from distributed import Client

    from saltation._output import write_dataset

    ds = xr.Dataset({"a": ("x", np.arange(4.0))}, attrs={"title": "written under a client"})
    with Client(running.address, timeout=10) as client:
        import dask

        assert dask.base.get_scheduler() == client.get  # the default, as a user's own Client is
        write_dataset(ds, tmp_path / "a.nc")
    with xr.open_dataset(tmp_path / "a.nc", engine="h5netcdf") as back:
        xr.testing.assert_identical(back.load(), ds)
