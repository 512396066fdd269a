"""Expansions of the weakly nonlinear results in epsilon and epsilon*q [KBH eqs. 37–42, 48–53].

With :math:`J = J_c + \\epsilon^2` and :math:`k = k_c + \\epsilon q` [KBH eqs. 18–19]
every smooth function :math:`F(J, k)` of the theory expands as

.. math:: F = \\sum_n \\epsilon^n P_n(q), \\qquad
   P_n(q) = \\sum_{2a + b = n} \\frac{\\partial_J^a\\partial_k^b F}{a!\\,b!}\\,q^b .

The partial derivatives are taken from a tensor Chebyshev interpolant of F on a
small rectangle around :math:`(J_c, k_c)`, which is spectrally accurate for the
analytic functions of the theory (numerical differentiation without the
round-off amplification of finite differences). The steady amplitude
:math:`M^2 = \\sigma_k/(\\epsilon^2\\lambda)` is the series of :math:`\\sigma_k/\\lambda`
shifted by two powers of epsilon.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from math import factorial
from typing import ClassVar

import numpy as np
from numpy.polynomial import chebyshev as cheb

from .._results import NetCDFResult, build_dataset, status_fields
from .._status import Outcome
from .._validation import check_integer, check_positive
from ..limits import check_count
from ..linear import critical_point
from ..models import SaltationModel, get_model
from ._amplitude import GROUP_VELOCITY_STEP, harmonic_coefficients

__all__ = ["Series", "WeaklyNonlinearSeries", "series", "SERIES_HALF_WIDTH", "SERIES_NODES"]

#: Half-widths (in J, in k) of the rectangle of the Chebyshev interpolant.
SERIES_HALF_WIDTH = (0.1, 0.25)
#: Chebyshev nodes (in J, in k).
SERIES_NODES = (7, 17)


@dataclass(frozen=True)
class Series:
    """:math:`F = \\sum_n \\epsilon^n P_n(q)` with ``terms[n]`` the coefficients of :math:`P_n` (ascending in q)."""

    terms: dict[int, np.ndarray]

    def __call__(self, eps: float, q: float) -> float:
        return float(sum(eps**n * np.polynomial.polynomial.polyval(q, c) for n, c in self.terms.items()))

    def coefficient(self, eps_power: int, q_power: int) -> float:
        """Coefficient of :math:`\\epsilon^{n} q^{b}` (0 if absent)."""
        c = self.terms.get(eps_power, np.zeros(1))
        return float(c[q_power]) if q_power < c.size else 0.0

    def to_dict(self) -> dict[str, list[float]]:
        return {f"eps^{n}": [float(x) for x in c] for n, c in sorted(self.terms.items())}


class _Chebyshev2D:
    """Tensor Chebyshev interpolant of F(J, k) on [Jc ± dJ] x [kc ± dk]."""

    def __init__(self, values: np.ndarray, half_width: tuple[float, float]):
        nj, nk = values.shape
        vj = cheb.chebvander(_nodes(nj), nj - 1)
        vk = cheb.chebvander(_nodes(nk), nk - 1)
        self.coef = np.linalg.solve(vj, np.linalg.solve(vk, values.T).T)
        self.half_width = half_width

    def partial(self, a: int, b: int) -> float:
        """:math:`\\partial_J^a \\partial_k^b F` at the centre."""
        c = cheb.chebder(cheb.chebder(self.coef, a, axis=0), b, axis=1) if (a or b) else self.coef
        if c.size == 0:
            return 0.0
        return float(cheb.chebval2d(0.0, 0.0, c).real) / (self.half_width[0] ** a * self.half_width[1] ** b)

    def series(self, max_power: int) -> Series:
        terms = {}
        for n in range(max_power + 1):
            poly = np.zeros(n + 1)
            for b in range(n + 1):
                if (n - b) % 2 == 0:
                    a = (n - b) // 2
                    poly[b] = self.partial(a, b) / (factorial(a) * factorial(b))
            terms[n] = poly
        return Series(terms)


def _nodes(n: int) -> np.ndarray:
    return np.cos(np.pi * (np.arange(n) + 0.5) / n)


@dataclass(frozen=True)
class WeaklyNonlinearSeries(NetCDFResult):
    """The expansions of [KBH eqs. 37–42] (Nishimori–Ouchi) or (48–53) (symmetric).

    Attributes
    ----------
    model : str
        Name of the saltation relation.
    k_c, J_c, q0 : float
        Critical point and :math:`q_0`, where :math:`\\sigma_k` vanishes at leading order.
    landau, amplitude_squared, phase_velocity, group_velocity, r2, theta2_over_pi, r3, theta3_over_pi : Series
        :math:`\\lambda`, :math:`M^2`, :math:`v_{ph}`, :math:`v_{gr}`, :math:`M_2/M^2`,
        :math:`\\theta_2/\\pi`, :math:`M_3/M^3`, :math:`\\theta_3/\\pi`.
    """

    model: str
    k_c: float
    J_c: float
    q0: float
    landau: Series
    amplitude_squared: Series
    phase_velocity: Series
    group_velocity: Series
    r2: Series
    theta2_over_pi: Series
    r3: Series
    theta3_over_pi: Series
    names: ClassVar[tuple[str, ...]] = (
        "landau",
        "amplitude_squared",
        "phase_velocity",
        "group_velocity",
        "r2",
        "theta2_over_pi",
        "r3",
        "theta3_over_pi",
    )

    @property
    def status(self) -> Outcome:
        return Outcome.COMPUTED

    @property
    def message(self) -> str:
        return f"expansions in eps and eps q about k_c = {self.k_c:.6g}, J_c = {self.J_c:.6g} [KBH eqs. 37-42, 48-53]"

    def to_dict(self) -> dict:
        d: dict = {"model": self.model, "k_c": self.k_c, "J_c": self.J_c, "q0": self.q0}
        for name in self.names:
            d[name] = getattr(self, name).to_dict()
        d.update(status_fields(self.status, self.message))
        return d

    def to_dataset(self, command: str = "series"):
        """Each expansion as a (eps_power, q_power) table of coefficients (NaN where a term is absent)."""
        n_eps = 1 + max(max(getattr(self, name).terms) for name in self.names)
        n_q = max(c.size for name in self.names for c in getattr(self, name).terms.values())
        data = {}
        for name in self.names:
            table = np.full((n_eps, n_q), np.nan)
            for n, c in getattr(self, name).terms.items():
                table[n, : c.size] = c
            data[name] = (
                ("eps_power", "q_power"),
                table,
                {"long_name": f"coefficient of eps^n q^m in the expansion of {name} (the model's units)", "units": "1"},
            )
        coords = {
            "eps_power": ("eps_power", np.arange(n_eps), {"long_name": "power n of eps", "units": "1"}),
            "q_power": ("q_power", np.arange(n_q), {"long_name": "power m of q", "units": "1"}),
        }
        ds = build_dataset(data, coords, command=command, kind="series", status=self.status, message=self.message)
        ds.attrs.update(model=self.model, k_c=self.k_c, J_c=self.J_c, q0=self.q0)
        return ds


def series(
    model: str | type[SaltationModel] | SaltationModel,
    *,
    half_width: tuple[float, float] = SERIES_HALF_WIDTH,
    nodes: tuple[int, int] = SERIES_NODES,
) -> WeaklyNonlinearSeries:
    """Expansion coefficients in epsilon and epsilon*q [KBH eqs. 37–42, 48–53].

    Parameters
    ----------
    model : name, class or instance
        The saltation relation (an instance's J is ignored; the expansion is about J_c).
    half_width : (float, float)
        Half-widths in J and k of the interpolation rectangle.
    nodes : (int, int)
        Chebyshev nodes in J and k (at least 4 each, for third derivatives).

    Notes
    -----
    The result depends only on the relation and the two options, so for a name or
    a class it is computed once per process (its coefficient arrays are read-only).
    """
    if isinstance(model, str | type):
        return _series_by_relation(model, tuple(half_width), tuple(nodes))
    return _series(model, half_width, nodes)


@functools.lru_cache(maxsize=32)
def _series_by_relation(
    model: str | type[SaltationModel], half_width: tuple[float, float], nodes: tuple[int, int]
) -> WeaklyNonlinearSeries:
    result = _series(model, half_width, nodes)
    for name in result.names:
        for coefficients in getattr(result, name).terms.values():
            coefficients.flags.writeable = False
    return result


def _series(
    model: str | type[SaltationModel] | SaltationModel, half_width: tuple[float, float], nodes: tuple[int, int]
) -> WeaklyNonlinearSeries:
    dJ, dk = (check_positive("half_width", w) for w in half_width)
    nj, nk = (check_count("nodes", check_integer("nodes", n, minimum=4), domain="series_nodes") for n in nodes)
    cp = critical_point(model)
    base = model if isinstance(model, SaltationModel) else get_model(model, J=cp.J_c)
    Js = cp.J_c + dJ * _nodes(nj)
    ks = cp.k_c + dk * _nodes(nk)
    shape = (nj, nk)
    sigma, omega, lam, mu = (np.zeros(shape) for _ in range(4))
    second = np.zeros(shape, dtype=complex)
    third = np.zeros(shape, dtype=complex)
    for i, J in enumerate(Js):
        m = base.with_flux(float(J))
        for j, k in enumerate(ks):
            c = harmonic_coefficients(m, float(k))
            sigma[i, j], omega[i, j] = c.linear.real, -c.linear.imag
            lam[i, j], mu[i, j] = c.landau.real, c.landau.imag
            second[i, j], third[i, j] = c.second, c.third
    hw = (dJ, dk)
    # Phases relative to the centre value, so that the interpolant never sees a 2 pi jump.
    centre = harmonic_coefficients(base.with_flux(cp.J_c), cp.k_c)
    theta2 = (np.angle(second / centre.second) + np.angle(centre.second)) / np.pi
    theta3 = (np.angle(third / centre.third) + np.angle(centre.third)) / np.pi
    a1_sq = sigma / lam
    # Frequency shift's k-slope at fixed amplitude (group velocity convention of KBH eq. 40).
    mu_fit = _Chebyshev2D(mu, hw)
    xj, xk = np.meshgrid(_nodes(nj), _nodes(nk), indexing="ij")
    dmu = np.asarray(cheb.chebval2d(xj, xk, cheb.chebder(mu_fit.coef, 1, axis=1)))
    domega = np.array([[np.ravel(-np.imag(_dsymbol(base.with_flux(float(J)), float(k))))[0] for k in ks] for J in Js])
    fits = {
        "landau": _Chebyshev2D(lam, hw).series(1),
        "amplitude_squared": _shift(_Chebyshev2D(a1_sq, hw).series(3), 2),
        "phase_velocity": _Chebyshev2D((omega + mu * a1_sq) / ks[None, :], hw).series(3),
        "group_velocity": _Chebyshev2D(domega + dmu.real / dk * a1_sq, hw).series(3),
        "r2": _Chebyshev2D(np.abs(second) / 2.0, hw).series(1),
        "theta2_over_pi": _Chebyshev2D(theta2, hw).series(1),
        "r3": _Chebyshev2D(np.abs(third) / 4.0, hw).series(1),
        "theta3_over_pi": _Chebyshev2D(theta3, hw).series(1),
    }
    q0 = float(np.sqrt(fits["amplitude_squared"].coefficient(0, 0) / -fits["amplitude_squared"].coefficient(0, 2)))
    return WeaklyNonlinearSeries(model=base.name, k_c=cp.k_c, J_c=cp.J_c, q0=q0, **fits)


def _shift(s: Series, n: int) -> Series:
    return Series({p - n: c for p, c in s.terms.items() if p >= n})


def _dsymbol(model: SaltationModel, k: float) -> np.ndarray:
    # The linear symbol is cheap and exact; its k-derivative by a five-point stencil.
    h = GROUP_VELOCITY_STEP * k
    v = [model.linear_symbol(np.asarray(k + j * h)) for j in (-2, -1, 1, 2)]
    return (v[0] - 8.0 * v[1] + 8.0 * v[2] - v[3]) / (12.0 * h)
