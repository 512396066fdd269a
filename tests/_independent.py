"""Independent checks shared by the tests: no code of saltation.travelling is used."""

from __future__ import annotations

import numpy as np
from scipy import optimize

from saltation.weakly_nonlinear import ripple_prediction


def steady_ripple_by_scipy(model, k: float, n: int = 10) -> tuple[np.ndarray, float, float]:
    """Solve rhs(c) + i kappa v c = 0 with scipy's hybrid root finder, from the weakly nonlinear guess.

    Unknowns: Re c_1 (phase fixed by Im c_1 = 0), c_2..c_n and v. Returns ``(c, v, max |residual|)``.
    """
    p = ripple_prediction(model, k)
    kap = k * np.arange(n + 1)

    def unpack(x):
        c = np.zeros(n + 1, complex)
        c[1], c[2:] = x[0], x[1:n] + 1j * x[n : 2 * n - 1]
        return c, x[-1]

    def residual(x):
        c, v = unpack(x)
        r = model.rhs(c, 2 * np.pi / k) + 1j * kap * v * c
        return np.concatenate([[r[1].real, r[1].imag], r[2:].real, r[2:].imag])

    x0 = np.zeros(2 * n)
    x0[0], x0[-1] = p.a1 / 2, p.phase_velocity
    x = optimize.root(residual, x0, method="hybr", tol=1e-13).x
    c, v = unpack(x)
    return c, float(v), float(np.max(np.abs(residual(x))))
