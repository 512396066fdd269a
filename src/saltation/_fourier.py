"""Periodic profiles as truncated Fourier series.

The state of every solver in saltation is the array of normalised real-FFT
coefficients ``c_m`` (``m = 0..M``) of a real, ``length``-periodic profile

.. math:: h(x) = c_0 + 2\\,\\mathrm{Re}\\sum_{m=1}^{M} c_m e^{i\\kappa_m x},
   \\qquad \\kappa_m = 2\\pi m/\\ell .

There is no Nyquist term: grids always have more than ``2M`` points, so the
truncation is exact and the grid <-> coefficient maps are inverse to round-off.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PeriodicProfile", "to_grid", "from_grid", "wavenumbers", "min_grid_size"]


def min_grid_size(n_modes: int) -> int:
    """Smallest even grid that represents ``n_modes`` coefficients without a Nyquist term."""
    return 2 * n_modes


def wavenumbers(n_modes: int, length: float) -> np.ndarray:
    """Wave numbers ``kappa_m = 2 pi m / length`` for ``m = 0..n_modes-1``."""
    return 2.0 * np.pi * np.arange(n_modes) / length


def to_grid(coefficients: np.ndarray, n_points: int) -> np.ndarray:
    """Values of the profile on ``n_points`` equispaced points of one period."""
    c = np.asarray(coefficients)
    n_modes = c.shape[-1]
    if n_points < 2 * n_modes - 1:
        raise ValueError(f"n_points must be >= {2 * n_modes - 1} for {n_modes} modes, got {n_points}")
    padded = np.zeros((*c.shape[:-1], n_points // 2 + 1), dtype=complex)
    padded[..., :n_modes] = c
    return np.fft.irfft(padded * n_points, n_points)


def from_grid(values: np.ndarray, n_modes: int) -> np.ndarray:
    """Normalised real-FFT coefficients ``c_0..c_{n_modes-1}`` of grid values."""
    v = np.asarray(values, dtype=float)
    n_points = v.shape[-1]
    return np.fft.rfft(v)[..., :n_modes] / n_points


@dataclass(frozen=True)
class PeriodicProfile:
    """A real periodic profile given by its Fourier coefficients.

    Parameters
    ----------
    coefficients : complex array, shape (M+1,)
        Normalised real-FFT coefficients (see module docstring).
    length : float
        Period of the profile, in units of the saltation length ``L0``.
    """

    coefficients: np.ndarray
    length: float

    @property
    def n_modes(self) -> int:
        return self.coefficients.shape[-1]

    def __call__(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        """The ``derivative``-th x-derivative of ``h`` at arbitrary points ``x``.

        A direct sum over the modes: exact for points off the grid, which the
        symmetric relation's landing points are.
        """
        x = np.asarray(x, dtype=float)
        kappa = wavenumbers(self.n_modes, self.length)
        weights = (1j * kappa) ** derivative * self.coefficients
        weights[1:] *= 2.0
        if derivative == 0:
            weights[0] = self.coefficients[0]
        phase = np.exp(1j * np.multiply.outer(x, kappa))
        return (phase @ weights).real

    def on_grid(self, n_points: int, derivative: int = 0) -> np.ndarray:
        """Values (or derivatives) on ``n_points`` equispaced points, by FFT."""
        kappa = wavenumbers(self.n_modes, self.length)
        return to_grid((1j * kappa) ** derivative * self.coefficients, n_points)
