"""``saltation reproduce --scheduler`` on a real Dask cluster: a scheduler and workers in processes of their own.

The cluster (``dask scheduler`` and two ``dask worker --nthreads 1 --no-nanny``, on
loopback, no dashboards) is started once for the module and ended, process group and
all, however the tests end; a test that kills one of its processes has only that one
started again, by the next test that needs it. One run of a small study of the
report's real sections (tests/_small_study.py) is compared with a local run of it,
computed while the cluster starts. The worker and scheduler kills run synthetic tasks that nap on the workers
(tests/_cluster_tasks.py), so a kill lands in the middle of a task whatever the load,
and what each task returns is known without running it.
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
from collections import Counter
from collections.abc import Iterator
from pathlib import Path

import pytest
import xarray as xr

from _cluster_tasks import COUNT_ENV, HOLD_ENV, LOG_ENV, NAP_ENV, expected, naps_section, points_section, read_log
from _small_study import SMALL
from saltation.cli import main
from saltation.reproduce import reproduce
from saltation.sweeps._jobstore import TaskStore

pytest.importorskip("distributed")

#: The cluster is shared by the module's tests: one xdist worker runs them all.
pytestmark = pytest.mark.xdist_group("cluster")

#: The end-to-end study: the paper's quick grid with its theory tasks, and the real field
#: section with fewer, smaller tasks (tests/_small_study.py): a grid and jobs, one of which
#: takes others' values, then the writes after them (datasets, figures, the report).
STUDY = (points_section(), SMALL["field"])
DATASETS = ("points.nc", "field_speeds.nc")
#: What the workers import as they start (while the local run computes), not at their first task.
PRELOAD = "_small_study"
#: The command-line arguments of the address checks (refused before any work; a section
#: without tasks at --quick, so that the refusal is all they time).
ARGS = ["reproduce", "--quick", "--sections", "lattice", "--no-progress"]
#: Longest wait for a cluster to start, or for a run to end (generous: a loaded 2-core machine).
START_WAIT = 60.0
RUN_WAIT = 300.0
#: Seconds each synthetic task naps on a worker: long enough to see a worker busy, short enough to be cheap.
NAP = 0.2
#: Synthetic tasks per run (about a second of naps on two workers).
NAPS = 8
#: Seconds a client waits for a scheduler that went away, in the scheduler-kill test.
LOST_TIMEOUT = 1.0
TESTS = Path(__file__).parent


def _kill_group(proc: subprocess.Popen) -> None:
    """End ``proc`` and every process it started (it leads its own session)."""
    if proc.poll() is None:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, signal.SIGKILL)
    with contextlib.suppress(subprocess.TimeoutExpired):
        proc.wait(timeout=10)


def _start(args: list[str], log: Path, env: dict[str, str] | None = None) -> subprocess.Popen:
    with open(log, "wb") as fh:
        return subprocess.Popen(
            args, stdout=fh, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True, env=env
        )


def _environment(**extra: str) -> dict[str, str]:
    """This process's environment, with the tests' folder importable (the synthetic tasks) and ``extra``."""
    env = dict(os.environ, **extra)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(TESTS), os.environ.get("PYTHONPATH", "")) if p)
    return env


class Cluster:
    """A loopback scheduler and named workers (``w0``, ``w1``), each a process group of its own.

    Every process starts at once: the workers wait for the scheduler's file, so their
    imports overlap the scheduler's.
    """

    NAMES = ("w0", "w1")

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self.info = folder / "scheduler.json"
        self.workers: dict[str, subprocess.Popen] = {}
        self.scheduler: subprocess.Popen | None = None
        self._address = ""

    def launch(self) -> None:
        """Start the scheduler if it is not running, and every worker that is not (without waiting for them)."""
        if self.scheduler is None or self.scheduler.poll() is not None:
            self.stop()  # a new scheduler: the workers of the old one are gone or going
            self.info.unlink(missing_ok=True)
            self.scheduler = _start(
                [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
                 "--no-dashboard", "--scheduler-file", str(self.info)],
                self.folder / "scheduler.log", _environment(),
            )  # fmt: skip
        for name in self.NAMES:
            if name not in self.workers or self.workers[name].poll() is not None:
                self.workers[name] = _start(
                    [sys.executable, "-m", "distributed.cli.dask_worker", "--scheduler-file", str(self.info),
                     "--nthreads", "1", "--no-nanny", "--no-dashboard", "--host", "127.0.0.1", "--name", name,
                     "--preload", PRELOAD],
                    self.folder / f"{name}.log", _environment(**{NAP_ENV: str(NAP)}),
                )  # fmt: skip

    @property
    def address(self) -> str:
        """The scheduler's address, once it has written it."""
        deadline = time.monotonic() + START_WAIT
        while not self._address:
            assert self.scheduler is not None and self.scheduler.poll() is None, self.log("scheduler")
            assert time.monotonic() < deadline, "the scheduler did not start"
            with contextlib.suppress(OSError, ValueError, KeyError):  # not there, or not written whole yet
                self._address = json.loads(self.info.read_text())["address"]
                break
            time.sleep(0.05)
        return self._address

    def ready(self, workers: int = len(NAMES)) -> Cluster:
        """Wait until the scheduler sees ``workers`` workers (default: every one)."""
        with self.client() as client:
            client.wait_for_workers(workers, timeout=START_WAIT)
        return self

    def log(self, name: str) -> str:
        return (self.folder / f"{name}.log").read_text(errors="replace")

    @contextlib.contextmanager
    def client(self) -> Iterator:
        from distributed import Client

        client = Client(self.address, timeout=10, set_as_default=False)
        try:
            yield client
        finally:
            client.close()

    def kill(self, name: str) -> None:
        """SIGKILL the worker ``name`` (or the ``scheduler``)."""
        proc = self.scheduler if name == "scheduler" else self.workers.pop(name)
        assert proc is not None
        _kill_group(proc)
        if name == "scheduler":
            self.scheduler, self._address = None, ""

    def stop(self) -> None:
        for proc in (self.scheduler, *self.workers.values()):
            if proc is not None:
                _kill_group(proc)
        self.workers, self.scheduler, self._address = {}, None, ""


@pytest.fixture(scope="module")
def cluster(tmp_path_factory) -> Iterator[Cluster]:
    c = Cluster(tmp_path_factory.mktemp("cluster"))
    try:
        c.launch()
        yield c
    finally:
        c.stop()


@pytest.fixture
def running(cluster) -> Cluster:
    """The module's cluster with its scheduler and every worker: those a test killed started again."""
    cluster.launch()
    return cluster.ready()


@pytest.fixture
def serving(cluster) -> Cluster:
    """The module's cluster with its scheduler and the workers it has (at least one)."""
    if cluster.scheduler is None or cluster.scheduler.poll() is not None or not cluster.workers:
        cluster.launch()
    return cluster.ready(len(cluster.workers))


@pytest.fixture(scope="module")
def local(cluster, tmp_path_factory) -> Path:
    """The study run locally, in this process, while the cluster's processes start."""
    out = tmp_path_factory.mktemp("local") / "out"
    result = reproduce(out, sections=STUDY, workers=1, progress=False)
    assert result.success, result.message
    return out


def _without_timings(md: str) -> str:
    """The report without what differs between runs: the date, the task counts and where they ran, the Run table."""
    head, rest = md.split("## Run", 1)
    rest = rest.split("\n## ", 1)[1]
    lines = [ln for ln in head.splitlines() if not re.match(r"^(saltation \S+, written|\w+: \d+ tasks:)", ln)]
    return "\n".join(lines) + "\n## " + rest


def _dataset(path: Path) -> xr.Dataset:
    """A written dataset without what differs between runs: wall times and the command line."""
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        ds = ds.load().drop_vars("elapsed", errors="ignore")
    assert ds.attrs.pop("history")
    # a digest of the file's content, wall times included
    ds.attrs.pop("saltation_content_digest", None)
    return ds


def _finish(proc: subprocess.Popen, log: Path, timeout: float = RUN_WAIT) -> tuple[int, str]:
    try:
        code = proc.wait(timeout=timeout)
    finally:
        _kill_group(proc)
    return code, log.read_text(encoding="utf-8", errors="replace")


def _wait_for(condition, what: str, proc: subprocess.Popen | None = None, timeout: float = RUN_WAIT) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert proc is None or proc.poll() is None, f"the run ended before {what}"
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.02)


def _log_entries(log: Path) -> list[tuple[str, int, str]]:
    return read_log(log) if log.exists() else []


def _stored_naps(out: Path) -> int:
    return len(list((out / "sweeps" / "naps").glob("nap-*.json")))


def _check_naps(out: Path, section) -> None:
    """Every nap is stored as done with its own value, and the report and dataset show them all."""
    store = TaskStore(out / "sweeps", "naps", section.tasks(False))
    for i, key in enumerate(store.keys):
        stored = store.get(key)
        assert stored is not None and stored.success and stored.error == "", (key, stored)
        assert stored.value == expected(i), (key, stored.value)
    with xr.open_dataset(out / "naps.nc", engine="h5netcdf") as ds:
        assert ds.index.values.tolist() == list(range(NAPS))
        assert ds.square.values.tolist() == [expected(i)["square"] for i in range(NAPS)]
    md = (out / "report.md").read_text(encoding="utf-8")
    for i in range(NAPS):
        assert f"| {i} | {i * i} | {expected(i)['root']:.6f} |" in md, md


# ------------------------------------------------------------------------ tests
def test_reproduce_on_a_cluster_gives_the_local_report_and_datasets(local, running, tmp_path):
    """The tasks run on the workers; the stores and every write after them (datasets, figures,
    report) here: the files are those of the local run, timings aside."""
    out = tmp_path / "cluster"
    result = reproduce(out, sections=STUDY, scheduler=running.address, progress=False)
    assert result.success, result.message
    for section in STUDY:
        counts = result.counts[section.name]
        assert counts.done == counts.total > 0 and (counts.failed, counts.skipped) == (0, 0), counts
    for name in DATASETS:
        xr.testing.assert_identical(_dataset(out / name), _dataset(local / name))
    md = (out / "report.md").read_text(encoding="utf-8")
    assert f"Dask cluster at {running.address} (2 threads)" in md
    assert _without_timings(md) == _without_timings((local / "report.md").read_text(encoding="utf-8"))
    figures = sorted(p.name for p in (local / "figures").glob("*.png"))
    assert figures == sorted(p.name for p in (out / "figures").glob("*.png")) and figures, figures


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


def test_files_are_written_locally_whatever_client_is_the_default(running, tmp_path):
    """A connected Client is dask's default scheduler: xarray would ask it for a lock named after
    the in-memory file, which the scheduler of another process does not know."""
    import dask
    import numpy as np
    from distributed import Client

    from saltation._output import write_dataset

    ds = xr.Dataset({"a": ("x", np.arange(4.0))}, attrs={"title": "written under a client"})
    with Client(running.address, timeout=10) as client:
        assert dask.base.get_scheduler() == client.get  # the default, as a user's own Client is
        write_dataset(ds, tmp_path / "a.nc")
    with xr.open_dataset(tmp_path / "a.nc", engine="h5netcdf") as back:
        xr.testing.assert_identical(back.load(), ds)


def test_a_killed_worker_costs_only_its_tasks(running, tmp_path):
    """Worker w0 finishes a task, then holds the next one until it is killed: that task, and only
    that one, is run again, on w1; the run completes with every value."""
    out, log = tmp_path / "worker-killed", tmp_path / "naps.log"
    section = naps_section(NAPS, str(log), hold="w0")
    held: list[int] = []

    def kill_when_held() -> None:
        with contextlib.suppress(Exception):  # no hold: the assertions below say so
            _wait_for(lambda: any(e == "hold" for e, _, _ in _log_entries(log)), "w0 to hold a task", timeout=60)
            (index,) = [i for e, i, _ in _log_entries(log) if e == "hold"]
            held.append(index)
            running.kill("w0")

    killer = threading.Thread(target=kill_when_held, daemon=True)
    killer.start()
    try:
        result = reproduce(out, sections=[section], scheduler=running.address, progress=False)
    finally:
        killer.join(timeout=60)
    assert held, "w0 held no task"
    (index,) = held
    assert result.success, result.message
    counts = result.counts["naps"]
    assert (counts.total, counts.done, counts.failed, counts.skipped) == (NAPS, NAPS, 0, 0), counts
    entries = _log_entries(log)
    # The held task started on w0, which died in it, and again on w1, which finished it.
    assert [(e, w) for e, i, w in entries if i == index] == [("start", "w0"), ("hold", "w0"), ("start", "w1"),
                                                             ("end", "w1")], entries  # fmt: skip
    # Every other task ran once: those w0 finished before it died were not run again.
    starts = Counter(i for e, i, _ in entries if e == "start")
    assert starts == {i: 2 if i == index else 1 for i in range(NAPS)}, entries
    assert any(e == "end" and w == "w0" for e, _, w in entries), entries
    _check_naps(out, section)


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
        code = main([*ARGS, "--scheduler", address, "--scheduler-timeout", "1", "--out", str(out)])
        wall = time.monotonic() - start
    finally:
        server.shutdown()
        server.server_close()
    assert code == 1
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith(f"saltation: connection error: no Dask scheduler answers at '{address}' within 1 s"), line
    # the timeout, and the start and end of the probe's event loop (a loaded machine gets slack)
    assert 1.0 <= wall < 1.0 + 3.0, wall
    assert not out.exists()


def test_a_killed_scheduler_is_one_line_and_the_store_resumes(serving, tmp_path):
    """``saltation reproduce`` with the synthetic section (tests/_cluster_tasks.py run as the command):
    the scheduler is killed once a task is stored and while a worker holds another."""
    out, log, naps = tmp_path / "scheduler-killed", tmp_path / "run.log", tmp_path / "naps.log"
    address, hold = serving.address, min(serving.workers)
    env = _environment(**{COUNT_ENV: str(NAPS), LOG_ENV: str(naps), HOLD_ENV: hold})
    args = ["reproduce", "--sections", "naps", "--quiet", "--scheduler", address,
            "--scheduler-timeout", str(LOST_TIMEOUT), "--out", str(out)]  # fmt: skip
    proc = _start([sys.executable, str(TESTS / "_cluster_tasks.py"), *args], log, env)
    try:
        _wait_for(lambda: any(e == "hold" for e, _, _ in _log_entries(naps)), f"{hold} to hold a task", proc)
        _wait_for(lambda: _stored_naps(out) >= 1, "a stored task", proc)
        killed = time.monotonic()
        serving.kill("scheduler")
        # the client tries to reconnect for its timeout, then gives up
        code, text = _finish(proc, log, timeout=LOST_TIMEOUT + 60)
        waited = time.monotonic() - killed
    finally:
        _kill_group(proc)
        serving.stop()  # the workers of the dead scheduler (one still holds its task)
    assert code == 1, text
    (line,) = text.splitlines()
    assert line.startswith(f"saltation: connection error: the Dask scheduler at '{address}' stopped answering"), line
    stored = _stored_naps(out)
    assert 1 <= stored < NAPS
    assert f"is kept with {stored} finished tasks: re-run the same command" in line, line
    assert waited < LOST_TIMEOUT + 30
    # A local run resumes from the store: it computes only what is missing, and the report shows every task.
    section = naps_section(NAPS, str(naps), hold=hold)
    again = reproduce(out, sections=[section], workers=1, progress=False)
    counts = again.counts["naps"]
    assert (counts.skipped, counts.done, counts.failed) == (stored, NAPS - stored, 0), counts
    recomputed = [i for e, i, w in _log_entries(naps) if e == "start" and w == "local"]
    assert len(recomputed) == NAPS - stored, recomputed
    _check_naps(out, section)


def test_a_result_cut_off_by_the_lost_scheduler_is_the_scheduler_lost():
    """A result's transfer that breaks as the scheduler dies fails a moment before the client sees
    its own connection closed (the race of a kill mid-run): that is the scheduler lost, not an I/O
    error; a connection error while the client stays connected is the caller's to raise."""
    from distributed.comm.core import CommClosedError

    from saltation.sweeps import DaskExecutor
    from saltation.sweeps._executors import SchedulerLostError

    class Client:
        status = "running"

    executor = object.__new__(DaskExecutor)  # its state alone: no cluster
    executor._client, executor.timeout, executor.address = Client(), 5.0, "tcp://127.0.0.1:8786"
    cut = CommClosedError("in <TCP (closed) ConnectionPool.gather>: Stream is closed")
    noticed = threading.Timer(0.2, setattr, (executor._client, "status", "connecting"))
    noticed.start()
    start = time.monotonic()
    with pytest.raises(SchedulerLostError, match=r"^the Dask scheduler at 'tcp://127.0.0.1:8786' stopped answering"):
        executor._raise_lost(cut)
    assert time.monotonic() - start < executor.timeout
    executor._client.status, executor.timeout = "running", 0.2
    assert executor._raise_lost(cut) is None
