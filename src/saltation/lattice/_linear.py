"""Exact linear theory of the lattice model and its map onto the continuum model.

About a flat bed at height :math:`h_0`, with mean flight length
:math:`\\bar L = L_0 + b h_0 = n + f` (``n`` an integer, ``0 <= f < 1``), the
parallel ``split`` rule is *exactly* linear as long as no flight length crosses
an integer: a site's grains land ``q(1 - f - b\\,\\delta h)`` at ``x + n`` and
``q(f + b\\,\\delta h)`` at ``x + n + 1``. A mode :math:`e^{i(kx + k_y y)}`
(``k`` in radians per cell) is therefore multiplied each step by

.. math::
    G(k, k_y) = C(k, k_y)\\,S(k), \\qquad
    S(k) = 1 + q b\\, e^{-ikn} (e^{-ik} - 1),

with creep :math:`C = 1 + D(\\cos k - 1)` in 1D and
:math:`C = 1 + D[(\\cos k + \\cos k_y + \\cos k \\cos k_y)/3 - 1]` in 2D. Its growth
rate per step is :math:`\\ln|G|` and its frequency :math:`-\\arg G`, so the mode
moves downwind at :math:`-\\arg G / k` cells per step (the sign convention of
:mod:`saltation.linear`).

The ``floor`` and ``round`` rules do not respond to an infinitesimal
perturbation at all (a flight length changes its landing cell only when it
crosses an integer or half-integer), so their flat bed is linearly stable for
every parameter, :math:`G = C`; ripples need a finite perturbation.

**Map to the continuum** [KBH eqs. 1–8]: creep is diffusion with
:math:`D_c = D/2` (1D) or :math:`D/3` (2D) cells²/step (the second moments of
the stencils), the saltation flux is :math:`A N = q` per step and the flight
length is :math:`\\bar L` cells, so

.. math:: J = \\frac{q\\, b\\, \\bar L}{D_c},

with units :math:`\\bar L` cells (length), :math:`\\bar L / b` (height),
:math:`\\bar L^2/D_c` steps (time) and :math:`D_c/\\bar L` cells/step (velocity).
With ``J`` and the continuum wave number :math:`K = k \\bar L` fixed, the
lattice's :math:`\\ln|G|` and :math:`-\\arg G`, times the time unit, tend to
KBH's :math:`\\sigma(K) = -K^2 - JK\\sin K` and :math:`\\omega(K) = JK\\cos K`
[KBH eqs. 13–14] as :math:`\\bar L \\to \\infty`: at first order in :math:`1/\\bar L`
in general, because the split rule's discrete slope sits at :math:`n + 1/2`
instead of :math:`\\bar L`, and at second order when :math:`f = 1/2`
(tests/test_lattice_linear.py checks both orders). Measured in the *effective*
flight length :math:`n + 1/2` (``continuum_map(..., effective=True)``) the
convergence is second order for every ``f``: to linear order the split rule
behaves as a continuum whose grains fly :math:`\\lfloor \\bar L \\rfloor + 1/2` cells.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from scipy import optimize

from .._results import NetCDFResult, plain, scalar_dataset, status_fields
from .._status import Outcome
from .._validation import check_finite, check_integer, check_positive
from ..models import NishimoriOuchi
from ._model import LatticeParameters

__all__ = [
    "ContinuumMap",
    "LatticeCriticalPoint",
    "continuum_map",
    "creep_diffusivity",
    "lattice_symbol",
    "lattice_growth_rate",
    "lattice_frequency",
    "lattice_phase_velocity",
    "lattice_neutral_q",
    "lattice_critical_point",
    "lattice_dispersion_continuum_units",
    "creep_only_rms",
]

#: Creep diffusivity per unit D of the 1D and 2D stencils (cells²/step).
CREEP_DIFFUSIVITY = {1: 0.5, 2: 1.0 / 3.0}
#: Points of the wave-number scan for the lattice critical point.
SCAN_POINTS = 4096


def _ndim(ndim: int) -> int:
    ndim = check_integer("ndim", ndim)
    if ndim not in (1, 2):
        raise ValueError(f"ndim must be 1 or 2, got {ndim}")
    return ndim


def creep_diffusivity(D: float, ndim: int = 1) -> float:
    """Diffusivity :math:`D_c` of the creep stencil, cells²/step: ``D/2`` (1D), ``D/3`` (2D)."""
    return CREEP_DIFFUSIVITY[_ndim(ndim)] * check_positive("D", D, allow_zero=True)


def _mean_length(p: LatticeParameters, h0: float) -> float:
    h0 = check_finite("h0", h0)
    L = p.L0 + p.b * h0
    if L <= 0:
        raise ValueError(f"h0 must give a positive mean flight length L0 + b h0, got {L!r} (h0 = {h0!r})")
    return L


@dataclass(frozen=True)
class ContinuumMap:
    """The continuum Nishimori–Ouchi model that a lattice corresponds to [KBH eqs. 1–8].

    Attributes
    ----------
    J : float
        Dimensionless flux :math:`q b \\bar L / D_c`.
    length_unit : float
        :math:`\\bar L = L_0 + b h_0`, cells.
    height_unit : float
        :math:`\\bar L / b`, lattice height units.
    time_unit : float
        :math:`\\bar L^2 / D_c`, steps.
    velocity_unit : float
        :math:`D_c / \\bar L`, cells per step.
    diffusivity : float
        :math:`D_c`, cells² per step.
    ndim : int
        1 or 2.
    """

    J: float
    length_unit: float
    height_unit: float
    time_unit: float
    velocity_unit: float
    diffusivity: float
    ndim: int

    @property
    def rate_unit(self) -> float:
        """Unit of growth rates and frequencies, :math:`D_c / \\bar L^2` per step."""
        return 1.0 / self.time_unit

    def model(self) -> NishimoriOuchi:
        """The continuum model at the mapped flux."""
        return NishimoriOuchi(J=self.J)

    def to_dict(self) -> dict:
        return asdict(self)


def continuum_map(p: LatticeParameters, *, ndim: int = 1, h0: float = 0.0, effective: bool = False) -> ContinuumMap:
    """The continuum model of the lattice ``p`` about a flat bed at ``h0`` (see the module docstring).

    ``effective=True`` takes the length unit :math:`\\lfloor \\bar L \\rfloor + 1/2`
    (where the split rule's linearised landing slope sits) instead of the mean
    flight length :math:`\\bar L`.
    """
    if not isinstance(p, LatticeParameters):
        raise TypeError(f"p must be LatticeParameters, got {type(p).__name__}")
    ndim = _ndim(ndim)
    if p.b == 0 or p.D == 0:
        raise ValueError(f"the continuum map needs b > 0 and D > 0, got b = {p.b!r}, D = {p.D!r}")
    L = _mean_length(p, h0)
    if effective:
        L = math.floor(L) + 0.5
    Dc = creep_diffusivity(p.D, ndim)
    return ContinuumMap(
        J=p.q * p.b * L / Dc,
        length_unit=L,
        height_unit=L / p.b,
        time_unit=L**2 / Dc,
        velocity_unit=Dc / L,
        diffusivity=Dc,
        ndim=ndim,
    )


def _creep_symbol(D: float, k: np.ndarray, ky: np.ndarray, ndim: int) -> np.ndarray:
    if ndim == 1:
        return 1.0 + D * (np.cos(k) - 1.0)
    ck, cy = np.cos(k), np.cos(ky)
    return 1.0 + D * ((ck + cy + ck * cy) / 3.0 - 1.0)


def _split_offset(p: LatticeParameters, h0: float) -> tuple[int, float]:
    L = _mean_length(p, h0)
    n = math.floor(L)
    return n, L - n


def lattice_symbol(
    p: LatticeParameters, k: np.ndarray | float, ky: np.ndarray | float = 0.0, *, ndim: int = 1, h0: float = 0.0
) -> np.ndarray:
    """Exact per-step multiplier :math:`G(k, k_y)` of a small mode about the flat bed ``h0``.

    Parameters
    ----------
    p : LatticeParameters
        Parallel updates only (random-sequential updates are not a linear map).
    k, ky : float or array
        Wave numbers along and across the wind, radians per cell.
    ndim : int
        1 or 2 (the creep stencil).
    h0 : float
        Height of the flat bed.

    Raises
    ------
    ValueError
        For sequential updates, or an integer rule whose flat-bed flight
        length sits exactly on a jump of the rule (no linearisation there).
    """
    ndim = _ndim(ndim)
    if p.update != "parallel":
        raise ValueError(f"lattice_symbol is exact for update='parallel' only, got update={p.update!r}")
    k = np.asarray(k, dtype=float)
    ky = np.asarray(ky, dtype=float)
    C = _creep_symbol(p.D, k, ky, ndim)
    n, f = _split_offset(p, h0)
    if p.jump == "split":
        S = 1.0 + p.q * p.b * np.exp(-1j * k * n) * (np.exp(-1j * k) - 1.0)
        return C * S
    edge = 0.0 if p.jump == "floor" else 0.5
    if f == edge:
        raise ValueError(
            f"jump={p.jump!r}: the flat-bed flight length {n + f!r} sits on a jump of the rule; "
            "the linearisation is undefined there (shift L0 or h0)"
        )
    # Integer rules: an infinitesimal perturbation never changes a landing cell.
    return C + 0j


def lattice_growth_rate(p, k, ky=0.0, *, ndim: int = 1, h0: float = 0.0) -> np.ndarray:
    """Growth rate per step, :math:`\\ln|G|` (see :func:`lattice_symbol`)."""
    return np.log(np.abs(lattice_symbol(p, k, ky, ndim=ndim, h0=h0)))


def lattice_frequency(p, k, ky=0.0, *, ndim: int = 1, h0: float = 0.0) -> np.ndarray:
    """Frequency per step, :math:`-\\arg G`; a mode moves downwind at frequency / k."""
    return -np.angle(lattice_symbol(p, k, ky, ndim=ndim, h0=h0))


def lattice_phase_velocity(p, k, ky=0.0, *, ndim: int = 1, h0: float = 0.0) -> np.ndarray:
    """Phase velocity along the wind, cells per step, positive downwind."""
    k = np.asarray(k, dtype=float)
    return lattice_frequency(p, k, ky, ndim=ndim, h0=h0) / k


def lattice_neutral_q(
    k: np.ndarray | float, *, L0: float, b: float, D: float, ndim: int = 1, ky: float = 0.0
) -> np.ndarray:
    """Saltation ``q`` at which the mode ``k`` of the parallel split rule is neutral, :math:`|G| = 1`.

    :math:`|C|^2 |S|^2 = 1` is a quadratic in :math:`u = qb` with
    :math:`z = e^{-ikn}(e^{-ik} - 1)`: :math:`|z|^2 u^2 + 2\\,\\mathrm{Re}\\,z\\, u + 1 - |C|^{-2} = 0`.
    Since :math:`|C| \\le 1` it has exactly one root :math:`u \\ge 0`.
    """
    ndim = _ndim(ndim)
    L0, b = check_positive("L0", L0), check_positive("b", b)
    D = check_positive("D", D)
    k = np.asarray(k, dtype=float)
    n = math.floor(L0)
    z = np.exp(-1j * k * n) * (np.exp(-1j * k) - 1.0)
    C = _creep_symbol(D, k, np.asarray(ky, dtype=float), ndim)
    a, r = np.abs(z) ** 2, z.real
    c = 1.0 - 1.0 / C**2
    u = (-r + np.sqrt(r**2 - a * c)) / a
    return u / b


@dataclass(frozen=True)
class LatticeCriticalPoint(NetCDFResult):
    """Onset of the lattice instability (parallel split rule), from the exact dispersion relation.

    Attributes
    ----------
    q_c : float
        Smallest ``q`` at which some mode grows.
    J_c : float
        The mapped flux there, :math:`q_c b L_0 / D_c` (KBH's continuum value is
        :func:`saltation.critical_point` ``("no").J_c``).
    k_c : float
        Critical wave number, radians per cell; ``K_c = k_c L0`` in continuum units.
    wavelength_c : float
        :math:`2\\pi/k_c`, cells.
    phase_velocity_c : float
        Phase velocity of the critical mode, cells/step (positive downwind).
    phase_velocity_c_continuum : float
        The same in units of :math:`D_c/L_0`.
    """

    q_c: float
    J_c: float
    k_c: float
    K_c: float
    wavelength_c: float
    phase_velocity_c: float
    phase_velocity_c_continuum: float

    @property
    def status(self) -> Outcome:
        return Outcome.COMPUTED

    @property
    def message(self) -> str:
        return f"lattice onset at q_c = {self.q_c:.8g} (J_c = {self.J_c:.8g}), k_c = {self.k_c:.6g} rad/cell"

    def to_dict(self) -> dict[str, Any]:
        return plain({**asdict(self), **status_fields(self.status, self.message)})

    def to_dataset(self):
        """The lattice critical point as a CF :class:`xarray.Dataset` of scalars."""
        metadata = {
            "q_c": ("critical saltation rate q_c per cell and step", "1"),
            "J_c": ("mapped critical flux q_c b L0 / D", "1"),
            "k_c": ("critical wave number", "radian"),
            "K_c": ("critical wave number k_c L0 in continuum units (units of 1/L0)", "1"),
            "wavelength_c": ("critical wavelength (units of cells)", "1"),
            "phase_velocity_c": ("phase velocity of the critical mode (units of cells per step)", "1"),
            "phase_velocity_c_continuum": ("phase velocity of the critical mode (units of D_c/L0)", "1"),
        }
        return scalar_dataset(
            self.to_dict(),
            metadata,
            command="saltation.lattice.lattice_critical_point",
            kind="lattice-linear",
            status=self.status,
            message=self.message,
        )


def lattice_critical_point(*, L0: float, b: float, D: float, ndim: int = 1) -> LatticeCriticalPoint:
    """Minimum over k of :func:`lattice_neutral_q` (scan, then bounded refinement)."""
    ndim = _ndim(ndim)
    k = np.linspace(np.pi / SCAN_POINTS, np.pi, SCAN_POINTS)
    qn = lattice_neutral_q(k, L0=L0, b=b, D=D, ndim=ndim)
    i = int(np.argmin(qn))
    lo, hi = k[max(i - 1, 0)], k[min(i + 1, k.size - 1)]
    res = optimize.minimize_scalar(
        lambda kk: float(lattice_neutral_q(kk, L0=L0, b=b, D=D, ndim=ndim)),
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-13},
    )
    k_c = float(res.x)
    q_c = float(lattice_neutral_q(k_c, L0=L0, b=b, D=D, ndim=ndim))
    p = LatticeParameters(L0=L0, b=b, q=q_c, D=D)
    cmap = continuum_map(p, ndim=ndim)
    v = float(lattice_phase_velocity(p, k_c, ndim=ndim))
    return LatticeCriticalPoint(
        q_c=q_c,
        J_c=cmap.J,
        k_c=k_c,
        K_c=k_c * L0,
        wavelength_c=2 * np.pi / k_c,
        phase_velocity_c=v,
        phase_velocity_c_continuum=v / cmap.velocity_unit,
    )


def lattice_dispersion_continuum_units(
    p: LatticeParameters,
    K: np.ndarray | float,
    Ky: np.ndarray | float = 0.0,
    *,
    ndim: int = 1,
    h0: float = 0.0,
    effective: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """The lattice's growth rate and frequency at continuum wave numbers ``K`` (units 1/L̄), in units D_c/L̄².

    These tend to :func:`saltation.growth_rate` and :func:`saltation.frequency`
    of :meth:`ContinuumMap.model` as :math:`\\bar L` grows (module docstring).
    """
    cmap = continuum_map(p, ndim=ndim, h0=h0, effective=effective)
    K = np.asarray(K, dtype=float)
    L = cmap.length_unit
    G = lattice_symbol(p, K / L, np.asarray(Ky, dtype=float) / L, ndim=ndim, h0=h0)
    return np.log(np.abs(G)) * cmap.time_unit, -np.angle(G) * cmap.time_unit


def creep_only_rms(h: np.ndarray, D: float, steps: int) -> float:
    """R.m.s. height (about the mean) that creep alone would leave of the bed ``h`` after ``steps`` steps.

    Exact for the creep stencils (each Fourier mode is multiplied by its creep
    symbol C per step): the yardstick for whether saltation did anything.
    """
    h = np.asarray(h, dtype=float)
    steps = check_integer("steps", steps, minimum=0)
    F = np.fft.fftn(h - h.mean())
    if h.ndim == 1:
        C = _creep_symbol(D, 2 * np.pi * np.fft.fftfreq(h.size), np.zeros(1), 1)
    else:
        ky = 2 * np.pi * np.fft.fftfreq(h.shape[0])[:, None]
        kx = 2 * np.pi * np.fft.fftfreq(h.shape[1])[None, :]
        C = _creep_symbol(D, kx, ky, 2)
    # |C|^(2 steps) through its logarithm; modes that creep has damped below the smallest double
    # contribute exactly nothing, so underflow to zero is the right answer here.
    log_decay = 2.0 * steps * np.log(np.maximum(np.abs(C), 1e-300))
    with np.errstate(under="ignore"):
        decay = np.exp(np.maximum(log_decay, -745.0))
        total = np.sum(np.abs(F) ** 2 * decay)
    return float(np.sqrt(total) / h.size)
