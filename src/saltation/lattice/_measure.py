"""Measurements of a lattice bed: structure factor, wavelength, drift, rms, crests, defects.

Every function takes a bed ``h`` (1-D, or 2-D indexed ``[y, x]`` with the wind
along +x) on the periodic lattice and returns numbers in lattice units (cells,
steps, lattice height units). Wave numbers are radians per cell.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy import ndimage

__all__ = [
    "structure_factor",
    "dominant_wavelength",
    "drift_shift",
    "rms_height",
    "crest_count",
    "Topology",
    "crest_topology",
    "crest_orientation",
    "coarsening_time",
    "measure_bed",
]

#: Newton iterations polishing the cross-correlation peak (it converges in 3–4).
PEAK_NEWTON_ITERATIONS = 12


def _rows(h: np.ndarray) -> np.ndarray:
    h = np.asarray(h, dtype=float)
    return h.reshape(1, -1) if h.ndim == 1 else h


def structure_factor(h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Structure factor along the wind, :math:`S(k) = \\langle |\\hat h_k|^2 \\rangle_y / n_x`.

    ``\\hat h_k`` is the FFT of ``h - mean`` along x; in 2D it is averaged over the
    rows (equivalently summed over :math:`k_y`, by Parseval). :math:`\\sum_k S` over
    the full spectrum is the variance of h. Returns ``(k, S)`` for
    :math:`k = 2\\pi m / n_x`, ``m = 0 .. n_x // 2``.
    """
    rows = _rows(h)
    return _structure_from_spectrum(_spectrum(rows), rows.shape[1])


def _structure_from_spectrum(F: np.ndarray, nx: int) -> tuple[np.ndarray, np.ndarray]:
    S = (np.abs(F) ** 2).mean(axis=0) / nx**2
    S[1 : (nx + 1) // 2] *= 2.0  # both signs of k
    k = 2.0 * np.pi * np.arange(S.size) / nx
    return k, S


def dominant_wavelength(k: np.ndarray, S: np.ndarray) -> tuple[float, float]:
    """Wavelength of the pattern from its structure factor: ``(first-moment, peak)``, in cells.

    The first moment :math:`2\\pi/\\langle k \\rangle` is taken over
    :math:`k_{peak}/2 \\le k \\le 3k_{peak}/2`, which holds the ripples' band but
    neither the lattice noise at high k nor the second harmonic at :math:`2k_{peak}`
    (a nonlinear ripple's harmonics would pull the mean towards short waves);
    the peak wavelength is :math:`2\\pi / k_{peak}`. NaN for a flat bed.
    """
    if S.size < 2 or not np.any(S[1:] > 0):
        return math.nan, math.nan
    m = 1 + int(np.argmax(S[1:]))
    lo, hi = max(1, math.ceil(m / 2)), min(S.size - 1, math.floor(1.5 * m))
    kk, ss = k[lo : hi + 1], S[lo : hi + 1]
    mean_k = float(np.sum(kk * ss) / np.sum(ss))
    return 2.0 * np.pi / mean_k, 2.0 * np.pi / float(k[m])


def drift_shift(before: np.ndarray, after: np.ndarray, max_shift: float | None = None) -> float:
    """Displacement (cells, positive downwind) of the pattern between two beds, by cross-correlation.

    The cross-correlation :math:`c(s) = \\sum h_{\\rm before}(x)\\, h_{\\rm after}(x + s)`
    is evaluated on the lattice by FFT; its maximum within ``|s| <= max_shift``
    (default: half the dominant wavelength, so a periodic pattern is not
    aliased by one wavelength) is then polished by Newton's method on the trigonometric
    interpolant of ``c``, which gives the sub-cell shift without fitting a
    parabola. NaN if either bed is flat.
    """
    a, b = _rows(before), _rows(after)
    if max_shift is None:
        k, S = structure_factor(after)
        max_shift = 0.5 * dominant_wavelength(k, S)[1]
    return _shift_from_spectra(_spectrum(a), _spectrum(b), a.shape[1], max_shift)


def _spectrum(rows: np.ndarray) -> np.ndarray:
    return np.fft.rfft(rows - rows.mean(), axis=1)


def _shift_from_spectra(Fa: np.ndarray, Fb: np.ndarray, nx: int, max_shift: float) -> float:
    cross = (np.conj(Fa) * Fb).sum(axis=0)
    if not np.any(np.abs(cross[1:]) > 0) or not math.isfinite(max_shift):
        return math.nan
    c = np.fft.irfft(cross, nx)
    s = np.arange(nx)
    s = np.where(s > nx // 2, s - nx, s)
    allowed = np.abs(s) <= max(float(max_shift), 1.0)
    i = int(np.argmax(np.where(allowed, c, -np.inf)))
    x = float(s[i])
    # c(s) = Re sum_m w_m cross_m e^{i k_m s} (w = 1 for m = 0 and Nyquist, else 2): polish the maximum.
    m = np.arange(cross.size)
    km = 2.0 * np.pi * m / nx
    w = np.full(cross.size, 2.0)
    w[0] = 1.0
    if nx % 2 == 0:
        w[-1] = 1.0
    for _ in range(PEAK_NEWTON_ITERATIONS):
        e = w * cross * np.exp(1j * km * x)
        d1 = float(np.real(np.sum(1j * km * e)))
        d2 = float(np.real(np.sum(-(km**2) * e)))
        if d2 >= 0:
            break
        step = -d1 / d2
        x += max(-0.5, min(0.5, step))
        if abs(step) < 1e-12:
            break
    return x


def rms_height(h: np.ndarray) -> float:
    """Root-mean-square height about the mean."""
    h = np.asarray(h, dtype=float)
    return float(np.sqrt(np.mean((h - h.mean()) ** 2)))


def _smoothing_width(wavelength: float) -> float:
    # Gaussian smoothing over an eighth of a wavelength removes the cell-scale noise
    # that would split one crest into several, and keeps the ripples.
    return max(wavelength / 8.0, 0.5) if math.isfinite(wavelength) else 1.0


def _smoothed_from_spectrum(F: np.ndarray, ny: int, nx: int, wavelength: float) -> tuple[np.ndarray, np.ndarray | None]:
    # Smoothed bed (mean removed) by a Gaussian in Fourier space; also the 2D spectrum (None in 1D).
    sigma = _smoothing_width(wavelength)
    kx = 2.0 * np.pi * np.arange(F.shape[1]) / nx
    # The exponent is capped where the Gaussian is zero to working precision anyway (no underflow).
    if ny == 1:
        return np.fft.irfft(F * np.exp(-np.minimum(0.5 * (sigma * kx) ** 2, 600.0)), nx, axis=1), None
    G = np.fft.fft(F, axis=0)
    ky = 2.0 * np.pi * np.fft.fftfreq(ny)
    gauss = np.exp(-np.minimum(0.5 * sigma**2 * (ky[:, None] ** 2 + kx[None, :] ** 2), 600.0))
    return np.fft.irfft(np.fft.ifft(G * gauss, axis=0), nx, axis=1), G


def _smoothed(h: np.ndarray, wavelength: float) -> np.ndarray:
    rows = _rows(h)
    return _smoothed_from_spectrum(_spectrum(rows), rows.shape[0], rows.shape[1], wavelength)[0]


def crest_count(h: np.ndarray, wavelength: float) -> float:
    """Number of crests: in 1D the upward mean crossings of the smoothed profile, in 2D the
    periodic connected regions above the mean (each a crest line). NaN for a flat bed."""
    return _crest_count_smoothed(_smoothed(h, wavelength))


def _crest_count_smoothed(g: np.ndarray) -> float:
    if not np.any(np.abs(g) > 1e-300):
        return math.nan
    if g.shape[0] == 1:
        up = g[0] > 0
        return float(np.count_nonzero(up & ~np.roll(up, 1)))
    return float(_periodic_components(g > 0))


def _periodic_components(mask: np.ndarray) -> int:
    # scipy/skimage label without periodic boundaries; join the labels that touch across
    # the wrapped edges by union–find (no library labels a torus).
    labels, n = ndimage.label(mask, structure=np.ones((3, 3), dtype=bool))
    if n == 0:
        return 0
    parent = list(range(n + 1))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    pairs = []
    for shift in (-1, 0, 1):
        pairs.append((labels[0], np.roll(labels[-1], shift)))
        pairs.append((labels[:, 0], np.roll(labels[:, -1], shift)))
    for a, b in pairs:
        both = (a > 0) & (b > 0)
        for i, j in set(zip(a[both].tolist(), b[both].tolist(), strict=True)):
            ri, rj = find(i), find(j)
            if ri != rj:
                parent[ri] = rj
    return len({find(i) for i in range(1, n + 1)})


@dataclass(frozen=True)
class Topology:
    """Crest-line topology of a 2D bed: Y-junctions and crest ends of the crest skeleton."""

    y_junctions: int
    crest_ends: int

    @property
    def defects(self) -> int:
        """Y-junctions plus crest ends (each is a dislocation of the ripple pattern)."""
        return self.y_junctions + self.crest_ends

    def to_dict(self) -> dict:
        return {**asdict(self), "defects": self.defects}


def crest_topology(h: np.ndarray, wavelength: float) -> Topology:
    """Y-junctions (skeleton branch points) and crest ends (skeleton end points) of a 2D bed.

    The crests (smoothed bed above its mean) are thinned to one-cell lines by
    :func:`skimage.morphology.skeletonize` on the bed padded periodically by
    two wavelengths, so that lines crossing the periodic edges stay whole;
    points are counted in the original bed. Adjacent branch pixels are one junction.
    """
    g = _smoothed(h, wavelength)
    if g.shape[0] == 1:
        raise ValueError("crest_topology needs a 2-D bed")
    return _topology_smoothed(g, wavelength)


def _topology_smoothed(g: np.ndarray, wavelength: float) -> Topology:
    from skimage.morphology import skeletonize

    ny, nx = g.shape
    pad = int(min(max(8, 2 * wavelength if math.isfinite(wavelength) else 8), min(ny, nx)))
    skel = skeletonize(np.pad(g > 0, pad, mode="wrap"))
    neighbours = ndimage.convolve(skel.astype(np.int16), np.ones((3, 3), dtype=np.int16), mode="constant") - 1
    centre = (slice(pad, pad + ny), slice(pad, pad + nx))
    sk = skel[centre]
    nb = neighbours[centre]
    ends = int(np.count_nonzero(sk & (nb == 1)))
    branch = sk & (nb >= 3)
    _, junctions = ndimage.label(branch, structure=np.ones((3, 3), dtype=bool))
    return Topology(y_junctions=int(junctions), crest_ends=ends)


def crest_orientation(h: np.ndarray, wavelength: float) -> tuple[float, float]:
    """Mean crest orientation (radians) and its order parameter from the 2D power spectrum.

    The angle is that of the wave vector from the wind direction,
    :math:`\\theta = \\tfrac12 \\arg \\sum P(\\mathbf k)\\, e^{2i\\phi_{\\mathbf k}}` over
    :math:`0 < |\\mathbf k| \\le 4\\pi/\\lambda`; 0 means crests straight across the wind,
    positive means crests turned anticlockwise (seen from above, x right, y up).
    The order parameter :math:`|\\sum P e^{2i\\phi}|/\\sum P` is 1 for straight
    parallel crests and 0 for an isotropic bed.
    """
    rows = _rows(h)
    ny, nx = rows.shape
    if ny == 1:
        raise ValueError("crest_orientation needs a 2-D bed")
    return _orientation_from_spectrum(np.fft.fft(_spectrum(rows), axis=0), ny, nx, wavelength)


def _orientation_from_spectrum(G: np.ndarray, ny: int, nx: int, wavelength: float) -> tuple[float, float]:
    P = np.abs(G) ** 2
    kx = 2.0 * np.pi * np.arange(P.shape[1]) / nx
    ky = 2.0 * np.pi * np.fft.fftfreq(ny)
    KX, KY = np.meshgrid(kx, ky)
    kk = np.hypot(KX, KY)
    kmax = 4.0 * np.pi / wavelength if math.isfinite(wavelength) and wavelength > 0 else np.pi
    sel = (kk > 0) & (kk <= kmax)
    # Modes with kx = 0 (and the Nyquist column) appear once in the half spectrum, the others
    # stand for +k and -k alike: weight them accordingly.
    weight = np.where((KX == 0) | ((nx % 2 == 0) & (KX == np.pi)), 1.0, 2.0)
    W = (P * weight)[sel]
    total = float(W.sum())
    if total == 0:
        return math.nan, math.nan
    z = complex(np.sum(W * np.exp(2j * np.arctan2(KY[sel], KX[sel]))))
    return 0.5 * math.atan2(z.imag, z.real), abs(z) / total


def measure_bed(h: np.ndarray, before: np.ndarray | None = None, lag: int = 1) -> dict[str, float]:
    """Every measurement of one bed, sharing its FFTs (what :func:`saltation.lattice.run_lattice` records).

    Keys: ``wavelength``, ``wavelength_peak``, ``rms``, ``mass``, ``crest_count``,
    ``drift_velocity`` (from ``before``, ``lag`` steps earlier; NaN without it),
    and in 2D ``orientation``, ``orientation_order``, ``y_junctions``, ``crest_ends``;
    ``S`` is the structure factor.
    """
    rows = _rows(h)
    ny, nx = rows.shape
    F = _spectrum(rows)
    _k, S = _structure_from_spectrum(F, nx)
    lam, lam_peak = dominant_wavelength(_k, S)
    out: dict = {"wavelength": lam, "wavelength_peak": lam_peak, "S": S}
    out["rms"] = rms_height(rows)
    out["mass"] = float(np.sum(rows))
    out["drift_velocity"] = (
        math.nan if before is None else _shift_from_spectra(_spectrum(_rows(before)), F, nx, 0.5 * lam_peak) / lag
    )
    g, G = _smoothed_from_spectrum(F, ny, nx, lam)
    out["crest_count"] = _crest_count_smoothed(g)
    if ny > 1 and G is not None:
        out["orientation"], out["orientation_order"] = _orientation_from_spectrum(G, ny, nx, lam)
        topo = _topology_smoothed(g, lam)
        out["y_junctions"], out["crest_ends"] = float(topo.y_junctions), float(topo.crest_ends)
    else:
        out.update(orientation=math.nan, orientation_order=math.nan, y_junctions=math.nan, crest_ends=math.nan)
    return out


def coarsening_time(times: np.ndarray, wavelength: np.ndarray, rtol: float = 0.05) -> tuple[float, bool]:
    """When the wavelength stops changing: ``(t, stopped)``.

    ``t`` is the earliest sample time from which on the wavelength stays within
    ``rtol`` of its final value. ``stopped`` is False when that holds for less
    than the last quarter of the run (the pattern is still coarsening, or
    the run is too short to tell); ``t`` is then NaN.
    """
    times = np.asarray(times, dtype=float)
    lam = np.asarray(wavelength, dtype=float)
    ok = np.isfinite(lam)
    if ok.sum() < 4:
        return math.nan, False
    times, lam = times[ok], lam[ok]
    final = lam[-1]
    inside = np.abs(lam - final) <= rtol * final
    outside = np.flatnonzero(~inside)
    start = 0 if outside.size == 0 else int(outside[-1]) + 1
    t = float(times[start])
    stopped = times[-1] - t >= 0.25 * (times[-1] - times[0])
    return (t, True) if stopped else (math.nan, False)
