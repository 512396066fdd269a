"""One BLAS thread inside the solvers' loops, whatever the environment, unless the user chose otherwise.

The solvers' dense products are small: the landing sums ``weights @ powers`` (tens to
a few hundred modes by as many points), the Newton Jacobians and the Bloch matrices
(a few hundred rows). A multithreaded BLAS gains nothing on them, and on busy cores
(another program, the user's own process pool) its threads spin for cores they do not
get: measured on 2 cores beside two busy processes, ``simulate(Symmetric(4.7), 4.5)``
took 9.2 s of compute with OpenBLAS's default threads against 0.39 s with one
(``benchmarks/bench_blas.py``). :data:`one_blas_thread`, a context manager and
decorator at the solvers' entry points (a time step, a landing, a Newton solve, a
Bloch spectrum), sets every loaded BLAS library to one thread for the duration and
restores the previous setting after (threadpoolctl). The number of threads changes
no result here beyond what ``OPENBLAS_NUM_THREADS=1`` gives: the runs are then the
same as the Makefile's and CI's.

A user's explicit choice wins: when one of :data:`USER_VARIABLES` is set (to
anything, ``1`` included), nothing is changed, as for the sweep engine's worker
processes. That keeps threaded BLAS within reach of whoever measures it, and leaves a
setting made for the rest of the user's program alone.

Entering is cheap (a few tens of microseconds; nested entries share one limit, kept
until the outermost one leaves), so it may wrap a single time step. The thread count is
a setting of the whole process, made from the thread that enters: the OpenBLAS of the
NumPy wheels ignores it when made from another thread than the main one, so a solver
run in a thread of the user's keeps that library's setting.
threadpoolctl is imported on first entry, never at ``import saltation``.
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
import warnings
from typing import Any

__all__ = ["USER_VARIABLES", "blas_limited", "one_blas_thread"]

#: The variables by which a user sets BLAS threads (OpenBLAS reads the first two, MKL the last
#: two): when any is set, :data:`one_blas_thread` leaves the threads as they are.
USER_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")

_lock = threading.Lock()
_depth = 0
# Per thread, whether each open entry took part in the limit (False: the user's setting was in force).
_entries = threading.local()
_limiter: Any = None
# The libraries found by the last scan and the number of imported modules then. A scan
# (threadpoolctl.ThreadpoolController()) walks every loaded shared object, about 1-2 ms:
# too slow for each time step. A BLAS library arrives with the import of an extension
# module (numpy, scipy.linalg), so a scan is redone only when modules were imported since.
_controller: Any = None
_scanned_modules = -1


def _user_chose() -> bool:
    return any(os.environ.get(name) for name in USER_VARIABLES)


def _blas_controller() -> Any:
    global _controller, _scanned_modules
    if _controller is None or len(sys.modules) != _scanned_modules:
        from threadpoolctl import ThreadpoolController

        with warnings.catch_warnings():
            # threadpoolctl warns about some combinations of OpenMP runtimes it finds; that is
            # the user's installation, not something a solver's time step should repeat.
            warnings.simplefilter("ignore", RuntimeWarning)
            _controller = ThreadpoolController().select(user_api="blas")
        _scanned_modules = len(sys.modules)
    return _controller


def blas_limited() -> bool:
    """Whether the BLAS libraries are limited to one thread by :data:`one_blas_thread` now."""
    return _limiter is not None


class _OneBlasThread(contextlib.ContextDecorator):
    """One thread for every loaded BLAS library inside the block (see the module docstring).

    Re-entrant and thread-safe: BLAS threads are a setting of the whole process, so the
    first entry limits them and the last exit restores what was there before.
    """

    def __enter__(self) -> None:
        global _depth, _limiter
        stack = _entries.__dict__.setdefault("stack", [])
        if _user_chose():
            stack.append(False)
            return
        with _lock:
            if _depth == 0:
                _limiter = _blas_controller().limit(limits=1)
            _depth += 1
        stack.append(True)

    def __exit__(self, *exc: object) -> None:
        global _depth, _limiter
        if not _entries.stack.pop():
            return
        with _lock:
            _depth -= 1
            if _depth == 0:
                limiter, _limiter = _limiter, None
                limiter.restore_original_limits()


#: Context manager and decorator: one BLAS thread inside, the previous setting restored after.
one_blas_thread = _OneBlasThread()
