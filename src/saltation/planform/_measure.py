"""Measurements of a 2D ripple field: wavelength, orientation, defects, straightness, coarsening.

All act on the 2D coefficients ``c[q, m]`` (:mod:`saltation.planform._layout`):

* the **structure factor** :math:`S(\\kappa_m, \\ell_q) = |c_{qm}|^2`; its peak
  gives the dominant wave vector, hence the dominant wavelength
  :math:`2\\pi/|\\mathbf k|` and the orientation of the crest normal against the
  wind, :math:`\\theta = \\arctan(\\ell/\\kappa)` (0: crests across the wind); its
  mean :math:`\\langle|\\mathbf k|\\rangle_S` gives the mean wavelength used for coarsening;
* **defects** from the crest skeleton (scikit-image): the crest regions
  ``h > mean`` (after a light smoothing) are thinned to lines, short spurs are
  pruned, and crest ends (skeleton points with one neighbour) and junctions
  (clusters of points with three or more, Y-junctions) are counted, all on the
  periodic domain;
* **straightness**: the coherence of the structure tensor of :math:`\\nabla h`,
  averaged over windows of about one wavelength: 1 for straight crests, lower
  where they bend (a standard local orientational order parameter).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._fourier import to_grid
from ._layout import rows_from_coefficients, x_wavenumbers, y_wavenumbers

__all__ = [
    "StructurePeak",
    "structure_peak",
    "fine_grid",
    "crest_skeleton",
    "count_defects",
    "straightness",
    "coarsening_rate",
]

#: Pixels of the skeleton grid per dominant wavelength (at least).
PIXELS_PER_WAVELENGTH = 12
#: Most pixels per side of the skeleton grid.
MAX_PIXELS = 1024
#: Spurs of the skeleton shorter than this fraction of a wavelength are pruned.
SPUR_FRACTION = 0.25
#: Smoothing of h before thresholding, as a fraction of the dominant wavelength.
SMOOTH_FRACTION = 0.08


@dataclass(frozen=True)
class StructurePeak:
    """The dominant and mean wave vectors of a bed."""

    kx: float
    ky: float
    wavelength: float
    orientation: float
    mean_wavelength: float

    @property
    def k(self) -> float:
        return math.hypot(self.kx, self.ky)


def structure_peak(c: np.ndarray, length_x: float, length_y: float) -> StructurePeak:
    """Peak and mean of the structure factor :math:`|c_{qm}|^2` (mean mode excluded).

    ``orientation`` is :math:`\\arctan(\\ell/\\kappa)` of the peak in degrees,
    in (-90, 90]; NaN for a flat bed.
    """
    c = np.asarray(c)
    ny, m = c.shape
    kx = x_wavenumbers(m, length_x)[None, :]
    ky = y_wavenumbers(ny, length_y)[:, None]
    with np.errstate(under="ignore"):  # squares of modes that decayed to nothing
        S = np.abs(c) ** 2
    S[0, 0] = 0.0
    # m = 0 column: q and -q are the same pair of modes; keep q > 0 only.
    S[ky[:, 0] <= 0, 0] = 0.0
    total = float(S.sum())
    if total == 0.0:
        nan = math.nan
        return StructurePeak(nan, nan, nan, nan, nan)
    q, i = np.unravel_index(int(np.argmax(S)), S.shape)
    kxp, kyp = float(kx[0, i]), float(ky[q, 0])
    if kxp == 0.0:
        kyp = abs(kyp)
    kmag = np.hypot(kx, ky)
    with np.errstate(under="ignore"):
        mean_k = float((S * kmag).sum() / total)
    return StructurePeak(
        kx=kxp,
        ky=kyp,
        wavelength=2.0 * math.pi / math.hypot(kxp, kyp),
        orientation=math.degrees(math.atan2(kyp, kxp)) if kxp > 0 else 90.0,
        mean_wavelength=2.0 * math.pi / mean_k,
    )


def fine_grid(c: np.ndarray, length_x: float, length_y: float, spacing: float) -> np.ndarray:
    """Heights on a grid with spacing at most ``spacing`` in both directions (spectral interpolation)."""
    c = np.asarray(c)
    ny, m = c.shape
    nx = int(min(MAX_PIXELS, max(2 * m, math.ceil(length_x / spacing))))
    nyf = int(min(MAX_PIXELS, max(ny, math.ceil(length_y / spacing))))
    if nyf > ny:
        pad = np.zeros((nyf, m), dtype=complex)
        half = (ny + 1) // 2
        pad[:half] = c[:half]
        pad[nyf - (ny - half) :] = c[half:]
        c = pad
    if nx < 2 * m - 1:
        nx = 2 * m - 1
    return to_grid(rows_from_coefficients(c), nx)


def _neighbours(skel: np.ndarray) -> np.ndarray:
    from scipy import ndimage

    kernel = np.ones((3, 3), dtype=int)
    kernel[1, 1] = 0
    return ndimage.convolve(skel.astype(int), kernel, mode="wrap") * skel


def crest_skeleton(h: np.ndarray, wavelength_px: float) -> np.ndarray:
    """Boolean crest lines of a periodic height grid ``h[y, x]`` (pixels)."""
    from scipy import ndimage
    from skimage.morphology import skeletonize

    sigma = max(0.5, SMOOTH_FRACTION * wavelength_px)
    g = ndimage.gaussian_filter(h, sigma, mode="wrap")
    mask = g > g.mean()
    # skeletonize knows no periodicity: thin a wrapped copy and keep its centre.
    p = math.ceil(wavelength_px) + 2
    padded = np.pad(mask, p, mode="wrap")
    skel = skeletonize(padded)[p:-p, p:-p]
    # Prune spurs: peel end points a few times (real crest ends shorten, spurs vanish).
    for _ in range(max(1, int(SPUR_FRACTION * wavelength_px))):
        n = _neighbours(skel)
        ends = skel & (n <= 1)
        if not ends.any():
            break
        skel = skel & ~ends
    return skel


def count_defects(h: np.ndarray, wavelength_px: float) -> tuple[int, int]:
    """(crest ends, junctions) of the crest skeleton of ``h[y, x]`` on the periodic domain."""
    from scipy import ndimage

    if not math.isfinite(wavelength_px) or np.ptp(h) == 0.0:
        return 0, 0
    skel = crest_skeleton(h, wavelength_px)
    n = _neighbours(skel)
    ends = int(np.count_nonzero(skel & (n == 1)))
    junction_px = skel & (n >= 3)
    _, n_junctions = ndimage.label(junction_px, structure=np.ones((3, 3)))
    return ends, int(n_junctions)


def straightness(c: np.ndarray, length_x: float, length_y: float, window: float) -> float:
    """Coherence of the gradient structure tensor over windows of size ``window`` (L0), in [0, 1]."""

    c = np.asarray(c)
    ny, m = c.shape
    if not math.isfinite(window):
        return math.nan
    kx = x_wavenumbers(m, length_x)[None, :]
    ky = y_wavenumbers(ny, length_y)[:, None]
    nx = 2 * m
    with np.errstate(under="ignore"):
        return _coherence(c, kx, ky, nx, length_x, length_y, ny, window)


def _coherence(c, kx, ky, nx, length_x, length_y, ny, window) -> float:
    from scipy import ndimage

    hx = to_grid(rows_from_coefficients(1j * kx * c), nx)
    hy = to_grid(rows_from_coefficients(1j * ky * c), nx)
    w = (hx + 1j * hy) ** 2
    e = hx**2 + hy**2
    sig = (window / (length_y / ny), window / (length_x / nx))
    ws = ndimage.gaussian_filter(w.real, sig, mode="wrap") + 1j * ndimage.gaussian_filter(w.imag, sig, mode="wrap")
    es = ndimage.gaussian_filter(e, sig, mode="wrap")
    total = float(es.mean())
    if total == 0.0:
        return math.nan
    return float(np.abs(ws).mean() / total)


def coarsening_rate(times: np.ndarray, mean_wavelength: np.ndarray, fraction: float = 1.0 / 3.0) -> float:
    """Least-squares :math:`d\\ln\\bar\\lambda/dt` over the last ``fraction`` of the run (units of D/L0^2)."""
    t = np.asarray(times, dtype=float)
    lam = np.asarray(mean_wavelength, dtype=float)
    ok = np.isfinite(lam) & (lam > 0)
    t, lam = t[ok], lam[ok]
    if t.size < 3:
        return math.nan
    start = t[-1] - fraction * (t[-1] - t[0])
    sel = t >= start
    if np.count_nonzero(sel) < 3:
        sel = np.arange(t.size) >= t.size - 3
    tt, yy = t[sel], np.log(lam[sel])
    if np.ptp(tt) == 0.0:
        return math.nan
    return float(np.polyfit(tt, yy, 1)[0])
