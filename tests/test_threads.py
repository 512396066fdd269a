"""One BLAS thread inside the solvers: limited inside, restored after, a user's setting left alone.

The BLAS libraries are set to two threads around each check (threadpoolctl can raise them
above the one thread the suite starts with), so that a limit to one is visible.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from threadpoolctl import ThreadpoolController, threadpool_limits

from saltation._threads import USER_VARIABLES, one_blas_thread

CONTROLLER = ThreadpoolController()


def _blas_threads() -> list[int]:
    """The thread count of every loaded BLAS library, read from the libraries themselves."""
    threads = [info["num_threads"] for info in CONTROLLER.select(user_api="blas").info()]
    assert threads, "no BLAS library found: nothing to check"
    return threads


@pytest.fixture
def unset(monkeypatch):
    """A user's shell that sets none of the BLAS thread variables."""
    for name in USER_VARIABLES:
        monkeypatch.delenv(name, raising=False)


@pytest.fixture
def two_threads():
    with threadpool_limits(limits=2, user_api="blas"):
        assert set(_blas_threads()) == {2}
        yield


def test_one_thread_inside_nested_and_decorated_the_previous_setting_after(unset, two_threads):
    with one_blas_thread:
        assert set(_blas_threads()) == {1}
        with one_blas_thread:
            assert set(_blas_threads()) == {1}
        assert set(_blas_threads()) == {1}, "an inner exit must not restore while the outer block runs"
    assert set(_blas_threads()) == {2}

    @one_blas_thread
    def inside() -> list[int]:
        return _blas_threads()

    assert set(inside()) == {1}
    assert set(_blas_threads()) == {2}
    with pytest.raises(ZeroDivisionError), one_blas_thread:
        1 / 0  # noqa: B018
    assert set(_blas_threads()) == {2}, "an exception inside must restore the setting too"


@pytest.mark.parametrize("name", USER_VARIABLES)
def test_a_users_setting_is_left_as_it_is(unset, two_threads, monkeypatch, name):
    monkeypatch.setenv(name, "2")
    with one_blas_thread:
        assert set(_blas_threads()) == {2}
    assert set(_blas_threads()) == {2}


def test_every_landing_sum_of_a_simulation_runs_on_one_thread_and_gives_the_one_thread_answer(unset, monkeypatch):
    """The landing sums (``PeriodicProfile.__call__``) are the product that threaded BLAS slows down."""
    from saltation import _fourier
    from saltation.models import get_model
    from saltation.simulation import simulate

    seen: list[tuple[int, ...]] = []
    product = _fourier.PeriodicProfile.__call__

    def recorded(self, x, derivative=0):
        seen.append(tuple(_blas_threads()))
        return product(self, x, derivative)

    monkeypatch.setattr(_fourier.PeriodicProfile, "__call__", recorded)
    model = get_model("symmetric", 4.7)
    with threadpool_limits(limits=2, user_api="blas"):
        run = simulate(model, 4.5, t_end=4.0)
        assert set(_blas_threads()) == {2}
    assert seen, "the simulation evaluated no landing sum"
    assert set(seen) == {(1,) * len(seen[0])}, sorted(set(seen))
    # The answer is the one of a process started with one thread (the helper then does nothing).
    seen.clear()
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "1")
    with threadpool_limits(limits=1, user_api="blas"):
        alone = simulate(model, 4.5, t_end=4.0)
    assert run.steps == alone.steps
    assert np.array_equal(run.final_coefficients, alone.final_coefficients)


def test_the_newton_solve_runs_on_one_thread(unset, two_threads, monkeypatch):
    from saltation._ripple import _comoving
    from saltation.models import get_model
    from saltation.travelling import travelling_ripple

    seen: list[tuple[int, ...]] = []
    jacobian = _comoving.ComovingProblem.jacobian

    def recorded(self, s, v, J):
        seen.append(tuple(_blas_threads()))
        return jacobian(self, s, v, J)

    monkeypatch.setattr(_comoving.ComovingProblem, "jacobian", recorded)
    ripple = travelling_ripple(get_model("no", 4.8), 4.5, n_modes=16)
    assert ripple.converged
    assert seen, "Newton evaluated no Jacobian"
    assert set(seen) == {(1,) * len(seen[0])}
    assert set(_blas_threads()) == {2}


def test_importing_the_solvers_does_not_load_threadpoolctl():
    code = (
        "import json, sys; import saltation.integrate as i, saltation.simulation as s; i.ETDIntegrator; s.simulate; "
        "print(json.dumps('threadpoolctl' in sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60)
    assert json.loads(done.stdout.strip().splitlines()[-1]) is False
