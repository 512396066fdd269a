"""Demodulation of a long bed: the analytic signal about its dominant wave number.

A bed of many ripples is written as

.. math:: h(x) = \\bar h(x) + \\mathrm{Re}\\,\\psi(x), \\qquad \\psi = A\\,e^{i\\phi},

with :math:`\\bar h` the slowly varying mean height and :math:`\\psi` the complex
envelope of the ripples. Both come from the Fourier coefficients by a band-pass
about the dominant mode :math:`m_0`: :math:`\\psi` keeps twice the coefficients
of the modes :math:`(1 - w) m_0 < m < (1 + w) m_0` (only positive wave numbers:
the analytic signal of the ripple band, a band-limited form of
``scipy.signal.hilbert``), :math:`\\bar h` keeps the modes :math:`m \\le (1 - w)
m_0`. Then the local amplitude is :math:`A = |\\psi|`, the local wave number
:math:`k = \\partial_x\\phi = \\mathrm{Im}(\\bar\\psi\\,\\psi_x)/|\\psi|^2` (with the
spectral derivative :math:`\\psi_x`: no phase unwrapping), and the crest count
is the winding number of :math:`\\psi` around the periodic domain, an integer
that changes only where :math:`A` passes through zero: a phase slip.

For a modulated train whose envelope's spectrum and whose carrier's spectrum
do not overlap (Bedrosian's theorem) the band-pass gives :math:`A` and
:math:`k` exactly, to round-off.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validation import check_integer, check_positive

__all__ = [
    "DEFAULT_BAND",
    "Demodulation",
    "crest_count",
    "demodulate",
    "dominant_index",
    "envelope",
    "winding_number",
]

#: Half width of the ripple band, as a fraction of the dominant mode index: modes
#: (1 - w) m0 < m < (1 + w) m0 form the envelope. One half keeps every wave number
#: a coarsening or a sideband instability reaches from m0 while leaving the mean
#: height's modes (m <= m0 / 2) and the second harmonic (2 m0) outside.
DEFAULT_BAND = 0.5
#: Fewest grid points per period of the highest mode of the band: the phase may
#: turn by at most pi / 2 between neighbours, so the winding number is exact.
POINTS_PER_BAND_PERIOD = 4


def dominant_index(coefficients: np.ndarray) -> int:
    """Index ``m >= 1`` of the largest mean power over the leading axes of ``coefficients``."""
    c = np.asarray(coefficients)
    if c.shape[-1] < 2:
        raise ValueError(f"coefficients must hold at least 2 modes, got shape {c.shape}")
    power = np.mean(np.abs(c.reshape(-1, c.shape[-1])) ** 2, axis=0)
    return 1 + int(np.argmax(power[1:]))


def winding_number(psi: np.ndarray) -> np.ndarray:
    """Winding number of the complex field ``psi`` around the periodic last axis (integers).

    The sum of the phase increments between neighbours (each in ``(-pi, pi]``),
    over ``2 pi``. Exact when neighbours differ by less than ``pi`` in phase.
    """
    psi = np.asarray(psi)
    turns = np.angle(np.roll(psi, -1, axis=-1) * np.conj(psi)).sum(axis=-1) / (2.0 * np.pi)
    return np.rint(turns).astype(np.int64)


def envelope(
    coefficients: np.ndarray, *, m0: int | None = None, band: float = DEFAULT_BAND, n_points: int | None = None
) -> np.ndarray:
    """The complex envelope :math:`\\psi` alone (last axis the modes in, grid points out).

    The cheap part of :func:`demodulate`, for the crest count and the
    amplitude of many samples; ``n_points`` defaults to 4 per period of the
    band's highest mode (a power of two).
    """
    c = np.asarray(coefficients)
    m0 = dominant_index(c) if m0 is None else check_integer("m0", m0)
    _lo, hi = _band(m0, band, c.shape[-1])
    n = _grid_size(hi) if n_points is None else check_integer("n_points", n_points, minimum=POINTS_PER_BAND_PERIOD * hi)
    return _envelope(c, m0, band, n)


def crest_count(coefficients: np.ndarray, *, m0: int | None = None, band: float = DEFAULT_BAND) -> np.ndarray:
    """Crests of each bed in ``coefficients`` (last axis the modes): the envelope's winding number."""
    return winding_number(envelope(coefficients, m0=m0, band=band))


@dataclass(frozen=True)
class Demodulation:
    """Local measures of beds on an equispaced grid (last axis ``x``).

    Attributes
    ----------
    x : array
        Grid ``x_j = j * length / n`` (L0).
    length : float
        Period of the domain (L0).
    m0 : int
        Dominant mode index; the carrier's wave number is ``2 pi m0 / length``.
    band : float
        Relative half width of the ripple band.
    height : array
        The bed ``h`` on the grid (L0/b).
    envelope : complex array
        :math:`\\psi = A e^{i\\phi}`.
    amplitude : array
        :math:`A = |\\psi|` (L0/b).
    wavenumber : array
        Local wave number :math:`k = \\partial_x \\phi` (1/L0); NaN where ``A = 0``.
    mean_height : array
        Slowly varying mean height :math:`\\bar h` (L0/b).
    crests : int array
        Crest count of each bed (winding number of :math:`\\psi`).
    """

    x: np.ndarray
    length: float
    m0: int
    band: float
    height: np.ndarray
    envelope: np.ndarray
    amplitude: np.ndarray
    wavenumber: np.ndarray
    mean_height: np.ndarray
    crests: np.ndarray

    @property
    def phase(self) -> np.ndarray:
        """Wrapped phase :math:`\\phi` of the envelope (radian)."""
        return np.angle(self.envelope)

    @property
    def carrier_wavenumber(self) -> float:
        """``2 pi m0 / length`` (1/L0)."""
        return 2.0 * np.pi * self.m0 / self.length

    @property
    def mean_wavenumber(self) -> np.ndarray:
        """Wave number of the crest count, ``2 pi N / length`` (1/L0), per bed."""
        return 2.0 * np.pi * self.crests / self.length


def _band(m0: int, band: float, n_modes: int) -> tuple[int, int]:
    """The ripple band as mode indices ``lo <= m <= hi``."""
    lo = int(np.floor((1.0 - band) * m0)) + 1
    hi = min(int(np.ceil((1.0 + band) * m0)) - 1, n_modes - 1)
    return max(lo, 1), max(hi, m0)


def _grid_size(hi: int, n_points: int | None = None) -> int:
    need = POINTS_PER_BAND_PERIOD * hi
    if n_points is None:
        return int(2 ** np.ceil(np.log2(max(need, 8))))
    return max(int(n_points), need)


def _envelope(c: np.ndarray, m0: int, band: float, n: int, *, derivative: bool = False, length: float = 1.0):
    lo, hi = _band(m0, band, c.shape[-1])
    spec = np.zeros((*c.shape[:-1], n), dtype=complex)
    spec[..., lo : hi + 1] = 2.0 * c[..., lo : hi + 1] * n
    psi = np.fft.ifft(spec, axis=-1)
    if not derivative:
        return psi
    kappa = 2.0 * np.pi * np.arange(n) / length
    spec[..., lo : hi + 1] *= 1j * kappa[lo : hi + 1]
    return psi, np.fft.ifft(spec, axis=-1)


def demodulate(
    coefficients: np.ndarray,
    length: float,
    *,
    m0: int | None = None,
    band: float = DEFAULT_BAND,
    n_points: int | None = None,
) -> Demodulation:
    """Local amplitude, wave number and mean height of beds given by their Fourier coefficients.

    Parameters
    ----------
    coefficients : complex array, shape (..., M)
        Normalised real-FFT coefficients ``c_0..c_{M-1}`` of each bed (see
        :mod:`saltation._fourier`), e.g. the snapshots of a simulation.
    length : float
        Period of the domain (L0).
    m0 : int, optional
        Carrier mode index; default the mode of largest mean power (over all beds given).
    band : float
        Relative half width ``w`` of the ripple band, in (0, 1).
    n_points : int, optional
        Grid points (default: a power of two with at least 4 per period of the
        band's highest mode and enough for every coefficient). At least 4 per
        period of the band's highest mode; on a grid with fewer than ``2 M - 1``
        points the height keeps only the modes below the grid's Nyquist mode
        (the local measures are exact on any admissible grid).

    Returns
    -------
    Demodulation
    """
    c = np.asarray(coefficients)
    if not np.iscomplexobj(c):
        raise TypeError("coefficients must be a complex array (use saltation._fourier.from_grid for heights)")
    if c.ndim < 1 or c.shape[-1] < 4:
        raise ValueError(f"coefficients must hold at least 4 modes along the last axis, got shape {c.shape}")
    if not np.all(np.isfinite(c)):
        raise ValueError("coefficients must be finite")
    length = check_positive("length", length)
    band = check_positive("band", band)
    if not band < 1.0:
        raise ValueError(f"band must be in (0, 1), got {band!r}")
    m0 = dominant_index(c) if m0 is None else check_integer("m0", m0)
    if m0 >= c.shape[-1]:
        raise ValueError(f"m0 must be < the number of modes {c.shape[-1]}, got {m0}")
    lo, hi = _band(m0, band, c.shape[-1])
    if n_points is None:
        n = _grid_size(max(hi, (c.shape[-1] + 1) // 2))
    else:
        n = check_integer("n_points", n_points, minimum=POINTS_PER_BAND_PERIOD * hi)
    psi, dpsi = _envelope(c, m0, band, n, derivative=True, length=length)
    amplitude = np.abs(psi)
    power = amplitude**2
    wavenumber = np.full(power.shape, np.nan)
    np.divide(np.imag(np.conj(psi) * dpsi), power, out=wavenumber, where=power > 0)
    low = np.zeros((*c.shape[:-1], n // 2 + 1), dtype=complex)
    low[..., :lo] = c[..., :lo] * n
    mean = np.fft.irfft(low, n, axis=-1)
    full = np.zeros((*c.shape[:-1], n // 2 + 1), dtype=complex)
    # On a grid coarser than the coefficients the height keeps the modes below its Nyquist mode.
    kept = min(c.shape[-1], (n + 1) // 2)
    full[..., :kept] = c[..., :kept] * n
    height = np.fft.irfft(full, n, axis=-1)
    return Demodulation(
        x=np.arange(n) * (length / n),
        length=length,
        m0=m0,
        band=band,
        height=height,
        envelope=psi,
        amplitude=amplitude,
        wavenumber=wavenumber,
        mean_height=mean,
        crests=winding_number(psi),
    )
