"""Amplitude equation of the fundamental and the slaved harmonics [KBH Sec. IV].

With two-sided amplitudes :math:`h = A e^{ikx} + B e^{2ikx} + C e^{3ikx} + \\mathrm{c.c.}`
(mean height zero: the mean is exactly conserved, so :math:`M_0 = 0`), the
evolution equation gives, to cubic order,

.. math::
   \\dot A = L_k A + Q_{2,-1} B\\bar A + C_{1,1,-1} A^2\\bar A,\\qquad
   \\dot B = L_{2k} B + Q_{1,1} A^2,\\qquad
   \\dot C = L_{3k} C + Q_{1,2} AB + C_{1,1,1} A^3,

with :math:`L_{nk}` the linear symbol and the coefficients of
:func:`~saltation.weakly_nonlinear.ripple_interactions`. The harmonics relax on
times O(1) while :math:`A` varies on times :math:`O(\\epsilon^{-2})`, so they are
slaved to it, rotating with the linear frequency [KBH eqs. 34–35]:
:math:`B = Q_{1,1}A^2/(-2i\\omega_k - L_{2k})`, and likewise for C. (Using
:math:`2L_k` instead of :math:`-2i\\omega_k` changes the results at
:math:`O(\\epsilon^2)`, beyond the order of the theory.) Substituting gives the
Stuart–Landau equation :math:`\\dot A = L_k A + \\Gamma |A|^2 A`. In the paper's
real form, :math:`a_1 = 2|A| = \\epsilon M`,

.. math:: \\dot a_1 = \\sigma_k a_1 - \\lambda a_1^3,\\qquad
   \\dot\\varphi = \\omega_k + \\mu a_1^2,\\qquad \\lambda + i\\mu = -\\Gamma/4

[KBH eqs. 32–33, 36], so the steady amplitude is :math:`a_1^2 = \\sigma_k/\\lambda`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._results import NetCDFResult, plain, scalar_dataset, status_fields
from .._status import Outcome
from .._validation import check_positive
from ..diagnostics import wrap_phase
from ..limits import EXPANSION_EPS_MAX, expansion_epsilon
from ..linear import critical_point
from ..linear import group_velocity as linear_group_velocity
from ..models import SaltationModel
from ..models._lookup import model_at
from ._interactions import RippleInteractions, ripple_interactions

__all__ = [
    "HarmonicCoefficients",
    "WeaklyNonlinearPrediction",
    "harmonic_coefficients",
    "landau_coefficient",
    "landau_constant",
    "ripple_prediction",
    "GROUP_VELOCITY_STEP",
]

#: Relative step in k of the five-point difference for the k-derivative of the
#: nonlinear frequency shift (the coefficients are accurate to ~1e-12, so the
#: derivative is accurate to ~1e-8).
GROUP_VELOCITY_STEP = 1e-3
#: Step (relative to k) of the five-point stencil for the k-curvature of the
#: linear symbol, the diffusion coefficient of the amplitude equation.
CURVATURE_STEP = 1e-2


@dataclass(frozen=True)
class HarmonicCoefficients:
    """Cubic-order coefficients of a ripple of wave number k at flux J.

    Attributes
    ----------
    k, J : float
        Wave number (1/L0) and flux.
    linear : complex
        :math:`L_k = \\sigma_k - i\\omega_k`.
    gamma : complex
        Cubic coefficient :math:`\\Gamma` of :math:`\\dot A = L_k A + \\Gamma|A|^2A`.
    gamma_direct : complex
        Its part from the cubic interaction alone (no second harmonic).
    second : complex
        :math:`B/A^2` of the slaved second harmonic.
    third : complex
        :math:`C/A^3` of the slaved third harmonic.
    """

    k: float
    J: float
    linear: complex
    gamma: complex
    gamma_direct: complex
    second: complex
    third: complex

    @property
    def landau(self) -> complex:
        """:math:`\\lambda + i\\mu = -\\Gamma/4`: real part damps a1, imaginary part shifts the frequency."""
        return -self.gamma / 4.0

    @property
    def r2(self) -> float:
        """:math:`a_2/a_1^2 = |B/A^2|/2` [KBH eq. 41]."""
        return float(abs(self.second) / 2.0)

    @property
    def theta2(self) -> float:
        """:math:`\\theta_2 = \\arg(B/A^2)` in the convention of :mod:`saltation.diagnostics`."""
        return float(wrap_phase(np.angle(self.second)))

    @property
    def r3(self) -> float:
        """:math:`a_3/a_1^3 = |C/A^3|/4` [KBH eq. 42]."""
        return float(abs(self.third) / 4.0)

    @property
    def theta3(self) -> float:
        """:math:`\\theta_3 = \\arg(C/A^3)`."""
        return float(wrap_phase(np.angle(self.third)))


def _coefficients_from(inter: RippleInteractions, J: float) -> HarmonicCoefficients:
    L1, L2, L3 = inter.linear
    omega = -L1.imag
    second = inter.q11 / (-2j * omega - L2)
    gamma = inter.q2m1 * second + inter.c11m1
    third = (inter.q12 * second + inter.c111) / (-3j * omega - L3)
    return HarmonicCoefficients(
        k=inter.k,
        J=J,
        linear=complex(L1),
        gamma=complex(gamma),
        gamma_direct=complex(inter.c11m1),
        second=complex(second),
        third=complex(third),
    )


def harmonic_coefficients(model: SaltationModel, k: float) -> HarmonicCoefficients:
    """Cubic coefficient and slaved harmonics of the ripple of wave number ``k`` [KBH eqs. 32–36].

    Parameters
    ----------
    model : SaltationModel
        The model at the flux of interest.
    k : float
        Fundamental wave number (1/L0), > 0.
    """
    return _coefficients_from(ripple_interactions(model, k), model.J)


def landau_coefficient(model: SaltationModel, k: float) -> complex:
    """:math:`\\lambda + i\\mu`: Landau constant plus i times the frequency-shift coefficient.

    In :math:`\\dot a_1 = \\sigma_k a_1 - \\lambda a_1^3`, :math:`\\dot\\varphi = \\omega_k + \\mu a_1^2`
    [KBH eqs. 33, 36] with :math:`a_1 = \\epsilon M`.
    """
    return harmonic_coefficients(model, k).landau


def landau_constant(model: SaltationModel, k: float) -> float:
    """The real Landau constant :math:`\\lambda` of [KBH eq. 36].

    :math:`\\dot M = \\sigma M - \\epsilon^2\\lambda M^3`, i.e. :math:`\\dot a_1 = \\sigma a_1 - \\lambda a_1^3`.
    """
    return float(landau_coefficient(model, k).real)


def symbol_curvature(model: SaltationModel, k: float, step: float = CURVATURE_STEP) -> complex:
    """:math:`\\partial_k^2 L(k)` of the linear symbol [KBH eq. 12] by a five-point stencil.

    ``-Re`` of it over 2 is the diffusion coefficient D of the amplitude equation
    (:math:`\\sigma_k \\approx \\epsilon^2 \\partial_J\\sigma - D q^2` [KBH eq. 37]).
    """
    h = step * k
    v = [complex(model.linear_symbol(np.asarray(k + j * h))) for j in (-2, -1, 0, 1, 2)]
    return (-v[0] + 16.0 * v[1] - 30.0 * v[2] + 16.0 * v[3] - v[4]) / (12.0 * h**2)


def existence_band(k_c: float, J_c: float, q0: float, J: float, fraction: float = 1.0) -> tuple[float, float]:
    """:math:`k_c \\pm` ``fraction`` :math:`\\epsilon q_0`, :math:`\\epsilon^2 = J - J_c` [KBH eqs. A-14–A-16].

    ``fraction = 1`` is the band of existing ripples; the stable fraction gives the Eckhaus band.
    """
    J = check_positive("J", J)
    check_expansion(J, J_c)
    if not 0.0 <= fraction <= 1.0:
        if np.isnan(fraction):  # no band where the theory gives no stable fraction
            return float("nan"), float("nan")
        raise ValueError(f"fraction must lie in [0, 1], got {fraction!r}")
    half = np.sqrt(max(J - J_c, 0.0)) * q0 * fraction
    if not k_c - half > 0.0:
        raise ValueError(
            f"J = {J!r}: the leading-order band k_c -+ {half:.6g} reaches k <= 0; the expansion does not hold there"
        )
    return float(k_c - half), float(k_c + half)


def check_expansion(J: float, J_c: float, label: str = "J") -> float:
    """:func:`saltation.limits.expansion_epsilon`, or a ValueError naming ``label`` where it exceeds the range."""
    eps = expansion_epsilon(J, J_c)
    if eps > EXPANSION_EPS_MAX:
        raise ValueError(
            f"{label} {J:g} is outside the range of the weakly nonlinear expansion: eps = sqrt((J - J_c)/J_c) = "
            f"{eps:.3g} exceeds {EXPANSION_EPS_MAX:g}; give J <= {J_c * (1.0 + EXPANSION_EPS_MAX**2):.6g}"
        )
    return eps


def _frequency_shift_slope(model: SaltationModel, k: float, step: float = GROUP_VELOCITY_STEP) -> float:
    # Five-point central difference of mu(k); mu is smooth and accurate to ~1e-12.
    h = step * k
    mu = [landau_coefficient(model, k + j * h).imag for j in (-2, -1, 1, 2)]
    return float((mu[0] - 8.0 * mu[1] + 8.0 * mu[2] - mu[3]) / (12.0 * h))


#: CF metadata of the prediction's scalars not in :data:`saltation._metadata.QUANTITIES`.
PREDICTION_METADATA: dict[str, tuple[str, str]] = {
    "frequency_shift": ("nonlinear frequency shift mu of the amplitude equation (units of D/L0^2 (b/L0)^2)", "1"),
    "epsilon": ("expansion parameter eps = sqrt((J - J_c)/J_c), 0 below onset", "1"),
}


@dataclass(frozen=True)
class WeaklyNonlinearPrediction(NetCDFResult):
    """Weakly nonlinear ripple of wave number k at flux J [KBH eqs. 36–42].

    Attributes
    ----------
    model : str
        Name of the saltation relation.
    J, k : float
        Flux and wave number (1/L0).
    sigma, omega : float
        Linear growth rate and frequency of the fundamental.
    landau : float
        :math:`\\lambda` (units of D/L0^2 per (L0/b)^2).
    frequency_shift : float
        :math:`\\mu`: :math:`\\dot\\varphi = \\omega_k + \\mu a_1^2`.
    exists : bool
        True if :math:`\\sigma_k/\\lambda > 0` (a supercritical ripple exists).
    epsilon : float
        :math:`\\epsilon = \\sqrt{(J - J_c)/J_c}`; above
        :data:`saltation.limits.EXPANSION_EPS_MAX` the status is ``OUTSIDE_EXPANSION``.
    a1 : float
        :math:`\\epsilon M = \\sqrt{\\sigma_k/\\lambda}` (NaN unless ``exists``), units L0/b.
    r2, theta2, r3, theta3 : float
        Harmonic ratios and phases, convention of :mod:`saltation.diagnostics`.
    phase_velocity : float
        :math:`(\\omega_k + \\mu a_1^2)/k`, D/L0 (the linear value if no ripple exists).
    group_velocity : float
        :math:`\\partial_k(\\omega_k + \\mu(k) a_1^2)` at fixed amplitude, D/L0
        (the convention of KBH eq. 40; see docs/errata.md).
    """

    model: str
    J: float
    k: float
    sigma: float
    omega: float
    landau: float
    frequency_shift: float
    exists: bool
    a1: float
    r2: float
    theta2: float
    r3: float
    theta3: float
    phase_velocity: float
    group_velocity: float
    law_parameters: dict[str, float] = field(default_factory=dict)
    epsilon: float = float("nan")

    @property
    def status(self) -> Outcome:
        if self.epsilon > EXPANSION_EPS_MAX:
            return Outcome.OUTSIDE_EXPANSION
        return Outcome.EXISTS if self.exists else Outcome.NO_RIPPLE

    @property
    def message(self) -> str:
        if self.status == Outcome.OUTSIDE_EXPANSION:
            return (
                f"J = {self.J:g} is outside the range of the weakly nonlinear expansion: eps = sqrt((J - J_c)/J_c) = "
                f"{self.epsilon:.3g} exceeds {EXPANSION_EPS_MAX:g}; the leading-order values are no prediction "
                "(move --J closer to onset)"
            )
        if self.exists:
            return f"weakly nonlinear ripple at J = {self.J:g}, k = {self.k:.6g}: a1 = {self.a1:.6g}"
        return f"no weakly nonlinear ripple at J = {self.J:g}, k = {self.k:.6g}: {self.status.message}"

    def to_dataset(self):
        """The prediction as a CF :class:`xarray.Dataset` of scalars."""
        return scalar_dataset(
            self.to_dict(),
            PREDICTION_METADATA,
            command="saltation.weakly_nonlinear.ripple_prediction",
            kind="theory",
            status=self.status,
            message=self.message,
        )

    def to_dict(self) -> dict[str, Any]:
        """Keys shared with the simulator (``a1, r2, theta2, r3, theta3, phase_velocity``) and more."""
        return plain({
            "model": self.model,
            "law_parameters": dict(self.law_parameters),
            **status_fields(self.status, self.message),
            "J": self.J,
            "k": self.k,
            "a1": self.a1,
            "r2": self.r2,
            "theta2": self.theta2,
            "r3": self.r3,
            "theta3": self.theta3,
            "phase_velocity": self.phase_velocity,
            "group_velocity": self.group_velocity,
            "landau": self.landau,
            "frequency_shift": self.frequency_shift,
            "sigma": self.sigma,
            "omega": self.omega,
            "mean_height": 0.0,
            "exists": self.exists,
            "epsilon": self.epsilon,
        })  # fmt: skip


def ripple_prediction(
    model: str | type[SaltationModel] | SaltationModel, k: float, *, J: float | None = None
) -> WeaklyNonlinearPrediction:
    """Weakly nonlinear prediction for the ripple of wave number ``k`` at the model's J.

    Parameters
    ----------
    model : SaltationModel, law name or class
        The model at the flux of interest (a name or class at ``J``).
    k : float
        Wave number (1/L0), > 0; the theory is asymptotic for k near k_c and J near J_c.
    J : float, optional
        Flux: required with a law's name or class, replaces an instance's J.

    Returns
    -------
    WeaklyNonlinearPrediction
        Status ``OUTSIDE_EXPANSION`` (no success) where :math:`\\epsilon > 0.5`.
    """
    model = model_at(model, J)
    k = check_positive("k", k)
    coef = harmonic_coefficients(model, k)
    sigma, omega = coef.linear.real, -coef.linear.imag
    lam, mu = coef.landau.real, coef.landau.imag
    a1_sq = sigma / lam
    exists = bool(a1_sq > 0)
    a1 = float(np.sqrt(a1_sq)) if exists else float("nan")
    shift = mu * a1_sq if exists else 0.0
    slope = float(np.ravel(linear_group_velocity(model, k))[0])
    vg = slope + (_frequency_shift_slope(model, k) * a1_sq if exists else 0.0)
    return WeaklyNonlinearPrediction(
        law_parameters=dict(model.parameter_values),
        model=model.name,
        J=model.J,
        k=k,
        sigma=float(sigma),
        omega=float(omega),
        landau=float(lam),
        frequency_shift=float(mu),
        exists=exists,
        a1=a1,
        r2=coef.r2,
        theta2=coef.theta2,
        r3=coef.r3,
        theta3=coef.theta3,
        phase_velocity=float((omega + shift) / k),
        group_velocity=float(vg),
        epsilon=expansion_epsilon(model.J, critical_point(model).J_c),
    )
