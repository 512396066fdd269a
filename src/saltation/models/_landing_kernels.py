"""Compiled kernel of the symmetric relation's landing points on many rows at once (numba).

Why numba and not the vectorised solver of :meth:`Symmetric.landing_points`: a
2D bed has one profile per row, so the array solver runs once per row and right-
hand side (48 to 96 rows of 100 to 400 points). Its cost there is Python
overhead and the phase table :math:`e^{i\\kappa_m x}` of every iterate (modes
times points, rebuilt per Newton iteration), not arithmetic. Per point, h and h'
are one sum over the modes with the phase advanced by one complex product per
mode, which stays in registers. Measured on the project's 2-core machine
(symmetric relation, J = 5.0, 48 rows of 48 modes): 2D landing points
(see :meth:`Symmetric.landing_points_rows`) 3-4x faster than the row loop.
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["monotone_landing_rows"]


@njit(cache=True)
def monotone_landing_rows(xi, target, coefficients, length, start, lo, hi, constant, tol, max_iterations, out):
    """Safeguarded Newton for :math:`x + h_j(x) = \\mathrm{target}_{j,i}` on every row ``j`` (1 + h' > 0 proven).

    ``coefficients[j]`` are row j's normalised real-FFT coefficients (period ``length``);
    ``start``, ``lo``, ``hi`` (row by point) are Newton's start and a bracket of the root;
    ``constant[j]`` bounds Newton's error ``e_{n+1} <= C e_n^2`` and ``tol[j]`` is the row's
    tolerance on the update. Writes the roots into ``out``; returns -1, or the flat index
    of a point that did not converge in ``max_iterations`` (its last step in ``out``).
    """
    n_rows, n_points = target.shape
    n_modes = coefficients.shape[1]
    k1 = 2.0 * math.pi / length
    for j in range(n_rows):
        c0 = coefficients[j, 0].real
        for i in range(n_points):
            a, b = lo[j, i], hi[j, i]
            x = min(max(start[j, i], a), b)
            done = False
            step = 0.0
            for _ in range(max_iterations):
                # h(x) = c_0 + 2 Re sum_m c_m e^{i m k1 x};  h'(x) = -2 sum_m m k1 Im(c_m e^{i m k1 x})
                z = complex(math.cos(k1 * x), math.sin(k1 * x))
                p = z
                h = c0
                dh = 0.0
                for m in range(1, n_modes):
                    t = coefficients[j, m] * p
                    h += 2.0 * t.real
                    dh -= 2.0 * m * k1 * t.imag
                    p *= z
                g = x + h - target[j, i]
                slope = 1.0 + dh
                if g < 0.0:
                    a = x
                else:
                    b = x
                newton = x - g / slope
                inside = a <= newton <= b
                new = newton if inside else 0.5 * (a + b)
                step = new - x
                x = new
                size = abs(step)
                if size < tol[j] or (inside and constant[j] * size * size < tol[j]):
                    done = True
                    break
            out[j, i] = x
            if not done:
                out[j, i] = step
                return j * n_points + i
    return -1
