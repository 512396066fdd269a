"""The Appendix of KBH as printed: sideband equations (A-3)/(A-4) and the criterion (A-12)/(A-13).

This module evaluates the paper's formulas *literally*, with the program's own
values of the constants that enter them (critical point, Landau constant
:math:`\\lambda`, :math:`\\alpha_0`, :math:`\\beta`), so that every printed number
of the Appendix can be checked. The formulas are not endorsed: the program's own
sideband analysis is :mod:`saltation.weakly_nonlinear._eckhaus`, and
``docs/errata.md`` compares the two.

Identifications (each reproduces the printed value, see docs/errata.md):

* :math:`\\alpha = \\alpha_0 k_c^2 M^2` is the sideband cross-coupling
  :math:`|\\Gamma|\\,|A|^2` on the slow time, so :math:`\\alpha_0 = |\\Gamma|/(4k_c^2)`
  with :math:`\\Gamma` the cubic coefficient; without the second harmonic,
  :math:`\\Gamma` is replaced by the direct cubic interaction alone.
* :math:`\\beta = 1 - 4\\lambda/k_c^4` (printed as :math:`1 - 4\\lambda/k_c^2`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import optimize

from .._errors import SaltationError
from .._results import NetCDFResult, default_message, plain, scalar_dataset, status_fields
from .._status import Outcome
from .._validation import check_positive
from ..linear import critical_point
from ..models import SaltationModel, get_model
from ._amplitude import existence_band, harmonic_coefficients, symbol_curvature

__all__ = [
    "AppendixConstants",
    "EckhausPrinted",
    "appendix_constants",
    "appendix_a4",
    "appendix_a11_sides",
    "appendix_a12_stable",
    "appendix_a13",
    "appendix_applies",
    "eckhaus_printed",
    "A13_Q_MAX",
]

#: Upper end of the search for the maximum of (A-13) over Q = 2 q'^2/(k_c^2 M^2).
A13_Q_MAX = 50.0
#: Points of the uniform scan of (A-13) on [A13_Q_MIN_FRACTION * q_max, q_max]
#: that brackets its maximum, and the tolerance (in Q) of the bounded refinement.
A13_SCAN_POINTS = 20001
A13_Q_MIN_FRACTION = 1e-6
A13_XATOL = 1e-12


@dataclass(frozen=True)
class AppendixConstants:
    """Constants entering the Appendix, computed by the program at the critical point.

    Attributes
    ----------
    model : str
    k_c, J_c, q0 : float
        Critical point; :math:`q_0`, where the leading-order :math:`\\sigma_k` vanishes.
    landau : float
        :math:`\\lambda` at the critical point.
    amplitude_squared_q0 : float
        :math:`M^2` at q = 0, leading order.
    alpha0, alpha0_without_second_harmonic : float
        :math:`\\alpha_0` of (A-4), with and without the second harmonic.
    beta : float
        :math:`1 - 4\\lambda/k_c^4`, the value the printed beta corresponds to.
    beta_as_printed : float
        :math:`1 - 4\\lambda/k_c^2`, the formula as printed.
    """

    model: str
    k_c: float
    J_c: float
    q0: float
    landau: float
    amplitude_squared_q0: float
    alpha0: float
    alpha0_without_second_harmonic: float
    beta: float
    beta_as_printed: float


def appendix_constants(model: str | type[SaltationModel] | SaltationModel) -> AppendixConstants:
    """The program's values of the Appendix constants for a saltation relation."""
    cp = critical_point(model)
    m = model.with_flux(cp.J_c) if isinstance(model, SaltationModel) else get_model(model, J=cp.J_c)
    coef = harmonic_coefficients(m, cp.k_c)
    lam = coef.landau.real
    k2 = cp.k_c**2
    # Leading-order growth rate sigma = eps^2 (dsigma/dJ - D q^2): q0^2 = (dsigma/dJ)/D.
    dsig_dJ = float(np.real(m.saltation_symbol(np.asarray(cp.k_c))))
    curvature = symbol_curvature(m, cp.k_c).real
    q0 = float(np.sqrt(dsig_dJ / (-curvature / 2.0)))
    return AppendixConstants(
        model=m.name,
        k_c=cp.k_c,
        J_c=cp.J_c,
        q0=q0,
        landau=lam,
        amplitude_squared_q0=dsig_dJ / lam,
        alpha0=abs(coef.gamma) / (4.0 * k2),
        alpha0_without_second_harmonic=abs(coef.gamma_direct) / (4.0 * k2),
        beta=1.0 - 4.0 * lam / k2**2,
        beta_as_printed=1.0 - 4.0 * lam / k2,
    )


def appendix_a4(
    c: AppendixConstants, q: float, qprime: np.ndarray | float, amplitude_squared: float
) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
    """:math:`\\Sigma_+, \\Sigma_-, \\alpha, \\Omega` of [KBH eq. A-4], as printed."""
    qp = np.asarray(qprime, dtype=float)
    k2 = c.k_c**2
    base = (k2 / 2.0 - 2.0 * c.landau / k2) * amplitude_squared - qp**2
    sigma_plus = k2 / 2.0 * (base - 2.0 * q * qp)
    sigma_minus = k2 / 2.0 * (base + 2.0 * q * qp)
    alpha = c.alpha0 * k2 * amplitude_squared
    omega = 0.5 * c.k_c**3 * amplitude_squared + 3.0 * c.k_c * qp**2
    return sigma_plus, sigma_minus, alpha, omega


def appendix_a11_sides(
    X: np.ndarray, sigma_plus: float, sigma_minus: float, alpha: float, omega: float
) -> tuple[np.ndarray, np.ndarray]:
    """Left and right sides of [KBH eq. A-11] as functions of X (for Figure 6)."""
    X = np.asarray(X, dtype=float)
    d = sigma_plus - sigma_minus
    lhs = alpha - X * (alpha * X - d)
    with np.errstate(divide="ignore", invalid="ignore"):
        rhs = omega**2 * X * (alpha * X - d) / (2.0 * alpha * X - d) ** 2
    return lhs, rhs


def appendix_a12_stable(sigma_plus, sigma_minus, alpha, omega) -> np.ndarray:
    """The decay condition [KBH eq. A-12] for one sideband wave number, as printed."""
    s = np.asarray(sigma_plus) + np.asarray(sigma_minus)
    return np.asarray(sigma_plus) * np.asarray(sigma_minus) > alpha**2 * s**2 / (s**2 + np.asarray(omega) ** 2)


def appendix_a13(Q: np.ndarray | float, alpha0: float, beta: float, k_c: float, J: float) -> np.ndarray:
    """Right side of the stability condition [KBH eq. A-13], as printed (a threshold on M^2)."""
    Q = np.asarray(Q, dtype=float)
    k2 = k_c**2
    g = k2 * (beta + Q) ** 2 + (1.0 + 3.0 * Q) ** 2
    return 16.0 * Q / J * g / (k2 * ((beta - Q) ** 2 + 4.0 * Q) * g - 16.0 * alpha0**2 * (beta + Q) ** 2)


@dataclass(frozen=True)
class EckhausPrinted(NetCDFResult):
    """The Appendix's Eckhaus boundary, from its formulas with the program's constants.

    Attributes
    ----------
    constants : AppendixConstants
    a13_max, a13_argmax : float
        Maximum of (A-13) over Q > 0 (the threshold on M^2) and where it is.
    stable_fraction : float
        :math:`q_E/q_0` with :math:`M^2(q_E) = ` ``a13_max`` at leading order.
    edge_amplitude_ratio : float
        :math:`M(q_E)/M(0)`.
    status : Outcome
        DEFINED (0) if (A-13) has a single positive maximum, UNDEFINED (1) otherwise (then NaN results).
    message : str
    """

    constants: AppendixConstants
    a13_max: float
    a13_argmax: float
    stable_fraction: float
    edge_amplitude_ratio: float
    status: Outcome
    message: str

    def __post_init__(self) -> None:
        object.__setattr__(self, "status", Outcome(self.status))
        default_message(self)

    def to_dataset(self):
        """The printed Appendix's constants and stable fraction as a CF :class:`xarray.Dataset` of scalars."""
        metadata = {
            "alpha0": ("alpha0 of the Appendix [KBH eq. A-4]", "1"),
            "alpha0_without_second_harmonic": ("alpha0 without the second harmonic", "1"),
            "beta": ("beta of the Appendix [KBH eq. A-4]", "1"),
            "beta_as_printed": ("beta as printed in the paper", "1"),
            "a13_max": ("maximum of (A-13) over Q > 0 [KBH eq. A-13]", "1"),
            "a13_argmax": ("Q at the maximum of (A-13)", "1"),
            "stable_fraction": ("Eckhaus-stable fraction q_E / q_0 of the existence band", "1"),
            "edge_amplitude_ratio": ("amplitude ratio M(q_E) / M(0) at the Eckhaus edge", "1"),
            "band_coefficient": ("c in |k - k_c| < sqrt(c (J/J_c - 1)) [KBH eqs. A-15, A-16]", "1"),
        }
        return scalar_dataset(
            self.to_dict(),
            metadata,
            command="saltation.weakly_nonlinear.eckhaus_printed",
            kind="eckhaus",
            status=self.status,
            message=self.message,
        )

    @property
    def band_coefficient(self) -> float:
        """:math:`c` in :math:`|k - k_c| < \\sqrt{c (J/J_c - 1)}` [KBH eqs. A-15, A-16]."""
        return float(self.stable_fraction**2 * self.constants.q0**2 * self.constants.J_c)

    def existence_band(self, J: float) -> tuple[float, float]:
        """:math:`k_c \\pm \\epsilon q_0` [KBH eq. A-14]."""
        c = self.constants
        return existence_band(c.k_c, c.J_c, c.q0, J)

    def eckhaus_band(self, J: float) -> tuple[float, float]:
        """:math:`k_c \\pm` ``stable_fraction`` :math:`\\epsilon q_0` [KBH eqs. A-15, A-16]."""
        c = self.constants
        return existence_band(c.k_c, c.J_c, c.q0, J, self.stable_fraction)

    def to_dict(self) -> dict[str, Any]:
        c = self.constants
        d = {
            "model": c.model,
            "alpha0": c.alpha0,
            "alpha0_without_second_harmonic": c.alpha0_without_second_harmonic,
            "beta": c.beta,
            "beta_as_printed": c.beta_as_printed,
            "landau": c.landau,
            "a13_max": self.a13_max,
            "a13_argmax": self.a13_argmax,
            "stable_fraction": self.stable_fraction,
            "edge_amplitude_ratio": self.edge_amplitude_ratio,
            "band_coefficient": self.band_coefficient,
            **status_fields(self.status, self.message),
        }
        return plain(d)


def appendix_applies(model: str | type[SaltationModel] | SaltationModel) -> bool:
    """Whether the paper's Appendix [KBH eqs. A-1 to A-16] covers ``model``: its two relations, not a general law."""
    probe = get_model(model, 1.0) if isinstance(model, str) else model
    return bool(probe.printed_appendix)


def eckhaus_printed(model: str | type[SaltationModel] | SaltationModel, *, q_max: float = A13_Q_MAX) -> EckhausPrinted:
    """Stable fraction of [KBH Appendix] from (A-13) with the program's alpha0 and beta.

    (A-13) is evaluated at J = J_c (leading order). Its maximum over Q > 0 is the
    threshold on :math:`M^2`; with :math:`M^2(q) = M^2(0)(1 - q^2/q_0^2)` the
    stable fraction is :math:`\\sqrt{1 - M^2_{\\min}/M^2(0)}`.

    Raises
    ------
    ValueError
        For a general law (:class:`~saltation.models.SaltationLaw`): the Appendix
        is KBH's derivation for their two relations, with a known error in (A-4)
        (docs/errata.md); a new law's boundary is :func:`eckhaus_rederived`'s.
    """
    if not appendix_applies(model):
        probe = get_model(model, 1.0) if isinstance(model, str) else model
        label = probe.label
        raise ValueError(
            f"eckhaus_printed evaluates the paper's Appendix, derived for its two relations (no and "
            f"symmetric), not the {label} law: use eckhaus_rederived"
        )
    q_max = check_positive("q_max", q_max)
    c = appendix_constants(model)
    Q = np.linspace(q_max * A13_Q_MIN_FRACTION, q_max, A13_SCAN_POINTS)
    with np.errstate(divide="ignore", invalid="ignore"):
        v = appendix_a13(Q, c.alpha0, c.beta, c.k_c, c.J_c)
    den_sign = np.sign(v)
    if not np.all(np.isfinite(v)) or np.any(den_sign != den_sign[0]) or den_sign[0] <= 0:
        return EckhausPrinted(
            c, float("nan"), float("nan"), float("nan"), float("nan"), Outcome.UNDEFINED,
            f"(A-13) changes sign or diverges for Q in (0, {q_max}] with alpha0 = {c.alpha0:.6g}, "
            f"beta = {c.beta:.6g}: its maximum is not defined for this model",
        )  # fmt: skip
    i = int(np.argmax(v))
    if i in (0, v.size - 1):
        raise SaltationError(
            f"eckhaus_printed: the maximum of (A-13) lies at the end of the scan Q in (0, {q_max}]; raise q_max"
        )
    res = optimize.minimize_scalar(
        lambda x: -float(appendix_a13(x, c.alpha0, c.beta, c.k_c, c.J_c)),
        bounds=(Q[i - 1], Q[i + 1]),
        method="bounded",
        options={"xatol": A13_XATOL},
    )
    top = -float(res.fun)
    ratio_sq = top / c.amplitude_squared_q0
    return EckhausPrinted(
        constants=c,
        a13_max=top,
        a13_argmax=float(res.x),
        stable_fraction=float(np.sqrt(1.0 - ratio_sq)) if ratio_sq < 1 else 0.0,
        edge_amplitude_ratio=float(np.sqrt(ratio_sq)) if ratio_sq < 1 else float("nan"),
        status=Outcome.DEFINED,
        message="",
    )
