"""The 2D state: Fourier coefficients of a bed h(x, y) periodic in both directions.

The state is the array ``c[q, m]`` of normalised 2D real-FFT coefficients, ``q``
over the y wave numbers in FFT order (:func:`numpy.fft.fftfreq`), ``m = 0..M-1``
over the x wave numbers, so that

.. math:: h(x, y) = \\sum_q \\Big[c_{q0} e^{i\\ell_q y}
   + 2\\,\\mathrm{Re}\\sum_{m\\ge1} c_{qm} e^{i(\\kappa_m x + \\ell_q y)}\\Big],
   \\qquad \\kappa_m = 2\\pi m / L_x,\\ \\ell_q = 2\\pi q / L_y .

The y Nyquist row (``q = N_y/2`` for even ``N_y``) is kept at zero, so the
coefficients of a real bed are exactly Hermitian in the ``m = 0`` column. The
"row coefficients" ``r[j, m] = sum_q c[q, m] e^{i l_q y_j}`` on the ``N_y`` rows
``y_j = j L_y / N_y`` are, row by row, 1D states in the convention of
:mod:`saltation._fourier`: grains hop along x within each row, so the 1D gain
applies to each row as it is. A y-independent bed has ``c[q != 0] = 0`` and its
``q = 0`` row is the 1D state.
"""

from __future__ import annotations

import numpy as np

from .._fourier import from_grid, to_grid

__all__ = [
    "x_wavenumbers",
    "y_wavenumbers",
    "rows_from_coefficients",
    "coefficients_from_rows",
    "grid_from_coefficients",
    "coefficients_from_grid",
    "nyquist_row",
    "mean_square",
]


def x_wavenumbers(n_modes_x: int, length_x: float) -> np.ndarray:
    """:math:`\\kappa_m = 2\\pi m / L_x`, ``m = 0..M-1`` (1/L0)."""
    return 2.0 * np.pi * np.arange(n_modes_x) / length_x


def y_wavenumbers(n_rows: int, length_y: float) -> np.ndarray:
    """:math:`\\ell_q = 2\\pi q / L_y` in FFT order (1/L0); the Nyquist entry is kept (its row is zero)."""
    return 2.0 * np.pi * np.fft.fftfreq(n_rows, d=length_y / n_rows)


def nyquist_row(n_rows: int) -> int | None:
    """Index of the y Nyquist row (held at zero), or None for odd ``n_rows``."""
    return n_rows // 2 if n_rows % 2 == 0 else None


def rows_from_coefficients(c: np.ndarray) -> np.ndarray:
    """Row coefficients ``r[j, m]``: the 1D state of each row ``y_j``."""
    return np.fft.ifft(c, axis=0, norm="forward")


def coefficients_from_rows(rows: np.ndarray) -> np.ndarray:
    """Inverse of :func:`rows_from_coefficients` (Nyquist row set to zero)."""
    c = np.fft.fft(rows, axis=0, norm="forward")
    ny = nyquist_row(c.shape[0])
    if ny is not None:
        c[ny] = 0.0
    return c


def grid_from_coefficients(c: np.ndarray, n_x: int | None = None) -> np.ndarray:
    """Heights ``h[j, i]`` on the rows ``y_j`` and ``n_x`` points ``x_i`` (default ``2 M``)."""
    c = np.asarray(c, dtype=complex)
    n_x = 2 * c.shape[-1] if n_x is None else int(n_x)
    return to_grid(rows_from_coefficients(c), n_x)


def coefficients_from_grid(h: np.ndarray, n_modes_x: int) -> np.ndarray:
    """Coefficients of heights on an ``(N_y, N_x)`` grid, ``N_x >= 2 M - 1``."""
    h = np.asarray(h, dtype=float)
    if h.ndim != 2 or h.shape[1] < 2 * n_modes_x - 1:
        raise ValueError(f"grid must have shape (n_rows, >= {2 * n_modes_x - 1}), got {h.shape}")
    return coefficients_from_rows(from_grid(h, n_modes_x))


def mean_square(c: np.ndarray) -> float:
    """Mean of :math:`(h - \\bar h)^2` over the domain (Parseval)."""
    c = np.asarray(c)
    with np.errstate(under="ignore"):
        p = np.abs(c) ** 2
    return float(2.0 * p[:, 1:].sum() + p[1:, 0].sum())
