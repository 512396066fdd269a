"""Where the points run: in process, on a local process pool, or on a Dask cluster.

Every executor runs the same module-level function :func:`evaluate_point` on the
same plain-data point specifications, so the results do not depend on which one
ran them. Errors of a point are caught inside the worker and returned as data;
only interrupts and dead workers reach the engine as exceptions.
"""

from __future__ import annotations

import contextlib
import functools
import multiprocessing
import os
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterable, Iterator, Sized
from concurrent.futures import FIRST_COMPLETED, CancelledError, Future, ProcessPoolExecutor, wait
from typing import Any, ClassVar

from .._validation import check_integer
from ..limits import check_domain
from ._tasks import Task

__all__ = [
    "EXECUTORS",
    "SCHEDULER_TIMEOUT",
    "DaskExecutor",
    "ProcessExecutor",
    "SerialExecutor",
    "evaluate_point",
    "make_executor",
]

#: Longest error message kept per point (the store keeps fixed-width strings).
ERROR_LENGTH = 400
#: Seconds to wait for a Dask scheduler to answer before giving up with a ConnectionError.
SCHEDULER_TIMEOUT = 5.0
#: Seconds between a pool worker's checks that the process that started it is alive.
PARENT_CHECK_INTERVAL = 0.5
#: prctl option of Linux: signal to receive when the parent process dies.
_PR_SET_PDEATHSIG = 1


def _die_with_parent(main_pid: int) -> None:
    """Pool worker initializer: end this worker as soon as the sweep's process is gone.

    A worker blocked on the pool's queue never sees its parent die (it holds both
    ends of the queue's pipe itself), so a ``kill -9`` of ``saltation reproduce``
    would leave it running. The worker's parent is the fork server, which exits
    when the main process dies: on Linux the kernel then kills the worker
    (``PR_SET_PDEATHSIG``); everywhere a daemon thread checks twice a second that
    the parent and the main process still exist.
    """
    parent = os.getppid()
    with contextlib.suppress(Exception):  # not Linux, or no libc to call: the thread below still watches
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(PARENT_CHECK_INTERVAL)
            if os.getppid() != parent or not _alive(main_pid):
                os._exit(1)

    threading.Thread(target=watch, name="saltation-parent-watch", daemon=True).start()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else
        return True
    return True


def evaluate_point(tasks: tuple[Task, ...], point: dict[str, Any]) -> dict[str, Any]:
    """Run every task at ``point``; return ``{"index", "values", "error", "elapsed"}``.

    A task that raises (any :class:`Exception`) leaves its values NaN and adds
    ``"<task>: <ExceptionType>: <message>"`` to ``error``; the other tasks still run.
    """
    start = time.perf_counter()
    values: dict[str, float] = {}
    errors = []
    for task in tasks:
        try:
            out = task.run(point)
        except Exception as exc:
            message = " ".join(str(exc).split()) or traceback.format_exception_only(exc)[-1].strip()
            errors.append(f"{task.name}: {type(exc).__name__}: {message}")
            out = {}
        values.update({f"{task.name}_{key}": out.get(key, float("nan")) for key in task.keys})
    error = "; ".join(errors)
    if len(error) > ERROR_LENGTH:
        error = error[: ERROR_LENGTH - 3] + "..."
    return {"index": point["index"], "values": values, "error": error, "elapsed": time.perf_counter() - start}


def default_workers() -> int:
    """CPU cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


class SerialExecutor:
    """Run the points one after the other in this process."""

    name: ClassVar[str] = "serial"
    workers = 1

    def run(self, tasks: tuple[Task, ...], points: Iterable[dict]) -> Iterator[dict]:
        for point in points:
            yield evaluate_point(tasks, point)

    def map(self, function: Callable[[Any], dict], items: Iterable[Any], *, failed: Any = None) -> Iterator[dict]:
        """``function(item)`` for every item, in order (see :meth:`ProcessExecutor.map`)."""
        for item in items:
            if item is not None:  # None: "nothing ready yet"; here every earlier result is already back
                yield function(item)

    def submit(self, function: Callable[..., Any], *args: Any) -> Future:
        """``function(*args)`` now, as a finished future (see :meth:`ProcessExecutor.submit`)."""
        fut: Future = Future()
        try:
            fut.set_result(function(*args))
        except Exception as exc:
            fut.set_exception(exc)
        return fut

    def describe(self) -> str:
        return "serial (this process)"

    def close(self) -> None:
        pass


#: Modules the fork server imports once, before it forks the workers of every pool.
FORKSERVER_PRELOAD = ("saltation.sweeps._executors",)


def _late_start_is_quiet(exc_type: type[BaseException], exc: BaseException, tb: Any) -> None:
    """The fork server's hook for a worker that fails before it runs anything.

    A run stopped while its pool starts (Ctrl-C, SIGTERM) releases the pool's semaphores and
    pipes; a worker the server forks a moment later cannot open them (FileNotFoundError,
    EOFError, a broken pipe) and has nothing to do. That is no error of the user's run: it
    ends without a traceback. Anything else is printed as Python would.
    """
    if issubclass(exc_type, FileNotFoundError | EOFError | BrokenPipeError | ConnectionResetError):
        return
    sys.__excepthook__(exc_type, exc, tb)


def _in_fork_server() -> bool:
    """Whether this module is being imported by multiprocessing's fork server (its preload)."""
    frame = sys._getframe()
    while frame is not None:
        if frame.f_code.co_name == "main" and frame.f_code.co_filename.endswith("forkserver.py"):
            return True
        frame = frame.f_back  # type: ignore[assignment]
    return False


if _in_fork_server():
    sys.excepthook = _late_start_is_quiet
#: ... and, in a process that runs the study (it has imported saltation.reproduce), the
#: study's sections and the figures, which its tasks import: a worker forked from the
#: server starts with them loaded instead of importing them itself (measured, a pool of
#: two after the first: 0.87 -> 0.06 CPU seconds to start and import, 0.45 -> 0.05 s
#: wall). A small sweep script does not pay for them. A module that cannot be imported
#: is left out.
STUDY_PRELOAD = ("saltation.reproduce", "saltation.figures")


def _preload() -> list[str]:
    """The modules a fork server started now imports first."""
    study = STUDY_PRELOAD if STUDY_PRELOAD[0] in sys.modules else ()
    return [*FORKSERVER_PRELOAD, *study]


#: Environment the local pool's workers start with, unless the user set these already.
#: The solvers do many small dense products; with threaded BLAS on top of one process per
#: core, each is many times slower (measured: `saltation reproduce` 46 s -> 22 s on 2 cores).
WORKER_ENVIRONMENT = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


@contextlib.contextmanager
def _environment_defaults(values: dict[str, str]) -> Iterator[None]:
    """Set the variables of ``values`` that are unset, for the duration of the block."""
    added = [name for name in values if name not in os.environ]
    os.environ.update({name: values[name] for name in added})
    try:
        yield
    finally:
        for name in added:
            os.environ.pop(name, None)


class ProcessExecutor:
    """A local pool of worker processes (``concurrent.futures``).

    Workers start from a fork server, not by forking this process, so threads
    of this process (the Zarr store's I/O loop, Dask) are never copied mid-lock.

    Parameters
    ----------
    workers : int, optional
        Pool size; by default the cores this process may use.
    persistent : bool
        Keep the workers between calls of :meth:`map` and :meth:`submit` until
        :meth:`close` (a study that computes and then renders on the same workers);
        by default each :meth:`map` shuts its pool down when it ends.
    """

    name: ClassVar[str] = "process"

    def __init__(self, workers: int | None = None, *, persistent: bool = False) -> None:
        self.workers = default_workers() if workers is None else check_integer("workers", workers)
        self.persistent = bool(persistent)
        self._pool: ProcessPoolExecutor | None = None

    def _start(self, size: int | None = None) -> ProcessPoolExecutor:
        if self._pool is None:
            ctx = multiprocessing.get_context("forkserver")
            ctx.set_forkserver_preload(_preload())
            self._pool = ProcessPoolExecutor(
                max_workers=self.workers if size is None or self.persistent else min(self.workers, size),
                mp_context=ctx,
                initializer=_die_with_parent,
                initargs=(os.getpid(),),
            )
        return self._pool

    def submit(self, function: Callable[..., Any], *args: Any) -> Future:
        """``function(*args)`` on the pool (started if need be): a future of its result."""
        with _environment_defaults(WORKER_ENVIRONMENT):
            return self._start().submit(function, *args)

    def run(self, tasks: tuple[Task, ...], points: Iterable[dict]) -> Iterator[dict]:
        yield from self.map(functools.partial(evaluate_point, tasks), points)

    def map(self, function: Callable[[Any], dict], items: Iterable[Any], *, failed: Any = None) -> Iterator[dict]:
        """``function(item)`` for every item on the pool, yielded as each finishes.

        ``function`` must be picklable (a module-level function, or a partial of one).
        Items are taken in order, a bounded window at a time, and only when a
        worker is about to be free: an iterator of items may depend on the results
        already yielded, and may give None for "nothing ready until the next result".
        ``failed`` is unused here (a dead worker breaks the whole pool: BrokenProcessPool).
        """
        size = len(items) if isinstance(items, Sized) else None
        if size == 0:
            return
        todo = iter(items)
        # Submit a bounded window so that Ctrl-C leaves little queued work to cancel.
        window = 2 * self.workers
        running: set[Future] = set()
        exhausted = False

        def fill() -> None:
            nonlocal exhausted
            while not exhausted and len(running) < window:
                try:
                    item = next(todo)
                except StopIteration:
                    exhausted = True
                    return
                if item is None:
                    return
                running.add(self._start(size).submit(function, item))

        def fill_with_environment() -> None:
            # The fork server (and so every worker) starts at the first submit: it inherits
            # one-thread BLAS from this window.
            with _environment_defaults(WORKER_ENVIRONMENT):
                fill()

        try:
            fill_with_environment()
            while running:
                done, running = wait(running, return_when=FIRST_COMPLETED)
                # Finished items first: a dead worker must not hide results already back.
                for fut in sorted(done, key=lambda f: f.exception() is not None):
                    yield fut.result()
                    fill_with_environment()
                if not running and not exhausted:
                    fill_with_environment()  # the last result may have made the rest ready
        finally:
            if not self.persistent:
                self.close()

    def describe(self) -> str:
        return f"local process pool ({self.workers} workers)"

    def close(self) -> None:
        """Shut the pool down after the running points finish."""
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def abort(self) -> None:
        """Stop now: cancel queued points and end the workers (their points stay pending)."""
        pool, self._pool = self._pool, None
        if pool is None:
            return
        # The pool has no public way to stop running work; its processes are
        # ended directly so that Ctrl-C returns at once.
        processes = list(getattr(pool, "_processes", {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for proc in processes:
            if proc.is_alive():
                proc.terminate()
        for proc in processes:
            proc.join(timeout=5)


class SchedulerLostError(ConnectionError):
    """The Dask scheduler stopped answering while points ran (every finished point is stored)."""


class _NotAScheduler(OSError):
    """A peer at the address took the connection but did not answer as a Dask scheduler."""


def _probe_scheduler(address: str, timeout: float) -> None:
    """Return once a Dask scheduler at ``address`` answers its identity within ``timeout`` seconds.

    Raises ValueError for an address distributed cannot parse, TimeoutError or another
    OSError when nothing answers, :class:`_NotAScheduler` when something else does.
    The handshake runs on its own event loop in a thread, so a caller that runs a loop
    of its own (a notebook) can use it too.
    """
    import asyncio

    from distributed.comm import connect
    from distributed.security import Security

    connected = threading.Event()
    # As the Client connects: TLS settings from dask's configuration (tls:// addresses).
    arguments = Security().get_connection_args("client")

    async def identity() -> Any:
        comm = await connect(address, timeout=timeout, **arguments)
        connected.set()
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    outcome: dict[str, Any] = {}

    def probe() -> None:
        try:
            outcome["reply"] = asyncio.run(asyncio.wait_for(identity(), timeout))
        except BaseException as exc:  # handed to the caller's thread below
            outcome["error"] = exc

    thread = threading.Thread(target=probe, name="saltation-scheduler-probe", daemon=True)
    thread.start()
    # The loop's own wait_for ends the probe; the join's slack only covers the loop's start and stop.
    thread.join(timeout + 5.0)
    error = outcome.get("error")
    if thread.is_alive() or isinstance(error, asyncio.TimeoutError | TimeoutError):
        if connected.is_set():
            raise _NotAScheduler("it took the connection and gave no handshake")
        raise TimeoutError(f"no answer from {address} within {timeout:g} s")
    if isinstance(error, ValueError | OSError):
        if connected.is_set() and not isinstance(error, ValueError):
            raise _NotAScheduler(f"it closed the connection: {' '.join(str(error).split())}") from error
        raise error
    if error is not None:  # the handshake could not be decoded: not a scheduler's
        raise _NotAScheduler(f"{type(error).__name__}: {' '.join(str(error).split())}") from error
    reply = outcome.get("reply")
    if isinstance(reply, dict) and reply.get("type") != "Scheduler":
        raise _NotAScheduler(f"it is a Dask {str(reply.get('type', 'peer')).lower()}")
    if not isinstance(reply, dict):
        raise _NotAScheduler(f"it answered {str(reply)[:60]!r}")


class DaskExecutor:
    """Submit the points to a Dask distributed cluster.

    Parameters
    ----------
    scheduler : str or distributed.Client
        Scheduler address (``tcp://host:8786``; e.g. a cluster started with
        dask-jobqueue on SLURM/PBS) or a connected client.
    timeout : float
        Seconds to wait for the scheduler (default :data:`SCHEDULER_TIMEOUT`).

    Raises
    ------
    ConnectionError
        If no scheduler answers at the address within ``timeout``.
    ImportError
        If Dask distributed is not installed (``pip install saltation[cluster]``).
    """

    name: ClassVar[str] = "dask"

    def __init__(self, scheduler: Any, *, timeout: float = SCHEDULER_TIMEOUT) -> None:
        timeout = check_domain("timeout", timeout, domain="scheduler_timeout")
        try:
            from distributed import Client
        except ImportError as exc:  # the optional extra
            raise ImportError(
                "running on a Dask cluster needs dask distributed: pip install 'saltation[cluster]'"
            ) from exc

        if isinstance(scheduler, Client):
            self._client, self._owned = scheduler, False
        elif isinstance(scheduler, str) and scheduler:
            try:
                # The client's own connect does not bound the scheduler's handshake: a peer that
                # accepts the connection but never answers (an HTTP server) would hang it forever.
                _probe_scheduler(scheduler, timeout)
                # Not dask's default scheduler: the rest of this process (NetCDF writes, any
                # dask computation) keeps running locally; the points go by client.submit.
                self._client, self._owned = Client(scheduler, timeout=timeout, set_as_default=False), True
            except ValueError as exc:
                raise ValueError(
                    f"scheduler must be a Dask scheduler address such as 'tcp://host:8786', got {scheduler!r} ({exc})"
                ) from exc
            except _NotAScheduler as exc:
                raise ConnectionError(
                    f"{scheduler!r} answers, but not as a Dask scheduler ({exc}); give the address of a "
                    "Dask scheduler, or leave `scheduler` out to run on local worker processes"
                ) from exc
            except OSError as exc:  # TimeoutError and refused connections
                raise ConnectionError(
                    f"no Dask scheduler answers at {scheduler!r} within {timeout:g} s; start one there "
                    "(dask scheduler) or leave `scheduler` out to run on local worker processes"
                ) from exc
        else:
            raise TypeError(f"scheduler must be an address string or a distributed.Client, got {scheduler!r}")
        self.timeout = timeout
        self.address = self._client.scheduler.address
        self._futures: set = set()
        self.workers = max(1, sum(w.get("nthreads", 1) for w in self._client.scheduler_info()["workers"].values()))

    def run(self, tasks: tuple[Task, ...], points: Iterable[dict]) -> Iterator[dict]:
        def killed(point: dict, exc: BaseException) -> dict:
            # The point killed its workers repeatedly: record it and go on.
            return {
                "index": point["index"],
                "values": {},
                "error": f"KilledWorker: {' '.join(str(exc).split())}"[:ERROR_LENGTH],
                "elapsed": float("nan"),
            }

        yield from self.map(functools.partial(evaluate_point, tasks), points, failed=killed)

    def map(self, function: Callable[[Any], dict], items: Iterable[Any], *, failed: Any = None) -> Iterator[dict]:
        """``function(item)`` for every item on the cluster, yielded as each finishes.

        Items are taken as :meth:`ProcessExecutor.map` takes them (None: nothing ready
        until the next result), all that are ready at once. An item whose workers died
        repeatedly (``KilledWorker``) gives ``failed(item, exc)`` if ``failed`` is
        given (else the exception is raised).
        """
        from distributed import as_completed
        from distributed.scheduler import KilledWorker

        todo = iter(items)
        by_key: dict[Any, Any] = {}
        self._futures = set()
        running = as_completed(loop=self._client.loop)  # not the default client: this one
        exhausted = False

        def fill() -> None:
            nonlocal exhausted
            while not exhausted:
                try:
                    item = next(todo)
                except StopIteration:
                    exhausted = True
                    return
                if item is None:
                    return
                fut = self._client.submit(function, item, pure=False)
                by_key[fut.key] = item
                self._futures.add(fut)
                running.add(fut)

        try:
            fill()
            while not running.is_empty():
                try:
                    fut = next(running)
                    result = fut.result()
                except KilledWorker as exc:
                    # A point that killed a worker more than distributed.scheduler.allowed-failures
                    # times; a worker that died once (killed, out of memory) only has its points
                    # run again elsewhere, by the scheduler.
                    if failed is None:
                        raise
                    result = failed(by_key[fut.key], exc)
                except (CancelledError, OSError) as exc:
                    self._raise_lost(exc)
                    raise
                # A finished point's result is released on the cluster once it is here.
                self._futures.discard(fut)
                yield result
                try:
                    fill()
                except (CancelledError, OSError) as exc:
                    self._raise_lost(exc)
                    raise
        finally:
            self._cancel()

    def _raise_lost(self, exc: BaseException) -> None:
        """Raise ConnectionError if ``exc`` means the scheduler is gone (else return).

        Only :meth:`map` and :meth:`abort` cancel points, and never while waiting for one:
        a cancelled point (distributed's FutureCancelledError is a concurrent.futures
        CancelledError), or a connection error once the client no longer runs, is the
        scheduler lost (the client cancels every point when its
        reconnection times out).
        """
        if isinstance(exc, OSError) and self._client.status == "running":
            # A result's transfer that broke as the scheduler went away comes a moment before
            # the client sees its own connection closed: give it the timeout to see it.
            deadline = time.monotonic() + self.timeout
            while self._client.status == "running" and time.monotonic() < deadline:
                time.sleep(0.05)
            if self._client.status == "running":
                return
        # distributed's cancellations carry a short reason ("scheduler-connection-lost")
        reason = getattr(exc, "reason", None) or " ".join(str(exc).split()) or type(exc).__name__
        raise SchedulerLostError(
            f"the Dask scheduler at {self.address!r} stopped answering mid-run ({reason})"
        ) from exc

    def _cancel(self) -> None:
        """Cancel the points not yet finished; nothing to do (and nothing said) if the scheduler is gone."""
        futures, self._futures = list(self._futures), set()
        if futures and self._client.status == "running":
            with contextlib.suppress(Exception):
                self._client.cancel(futures)

    def submit(self, function: Callable[..., Any], *args: Any) -> Any:
        """``function(*args)`` on the cluster: a future of its result."""
        return self._client.submit(function, *args, pure=False)

    def abort(self) -> None:
        """Cancel the points not yet finished, then close an owned client."""
        self._cancel()
        self.close()

    def describe(self) -> str:
        return f"Dask cluster at {self.address} ({self.workers} threads)"

    def close(self) -> None:
        """Close an owned client; within the timeout, and quietly if the scheduler is already gone."""
        if self._owned:
            with contextlib.suppress(Exception):
                self._client.close(timeout=self.timeout)


#: Registry of executors by name.
EXECUTORS: dict[str, type] = {
    SerialExecutor.name: SerialExecutor,
    ProcessExecutor.name: ProcessExecutor,
    DaskExecutor.name: DaskExecutor,
}


def make_executor(workers: int | None = None, scheduler: Any = None, *, persistent: bool = False):
    """The executor for ``workers`` / ``scheduler``: Dask if a scheduler is given,
    serial for one worker, else a process pool (``persistent``: see :class:`ProcessExecutor`)."""
    if scheduler is not None:
        return DaskExecutor(scheduler)
    if workers is not None and check_integer("workers", workers) == 1:
        return SerialExecutor()
    return ProcessExecutor(workers, persistent=persistent)
