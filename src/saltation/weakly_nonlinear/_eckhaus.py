"""The program's own sideband (Eckhaus) stability of the derived amplitude equation.

Near onset the fundamental's amplitude obeys a complex Ginzburg–Landau equation
whose coefficients all come from the model:

.. math:: \\partial_T A = \\ell(\\partial_X) A + \\Gamma |A|^2 A,\\qquad
   \\ell(q) = \\partial_J L(k_c) - D q^2,\\quad D = -\\tfrac12 \\partial_k^2 L(k_c),

in scaled variables (:math:`J = J_c + \\epsilon^2`, :math:`k = k_c + \\epsilon q`,
:math:`T = \\epsilon^2 t`, :math:`X = \\epsilon x`, in the frame moving with the
group velocity, which drops out of the sideband growth rates), with
:math:`\\Gamma` the cubic coefficient of :func:`harmonic_coefficients`. A ripple
:math:`A = \\sqrt{m}\\,e^{iqX - i\\Omega T}` with :math:`m = -\\mathrm{Re}\\,\\ell(q)/
\\mathrm{Re}\\,\\Gamma` is perturbed by sidebands :math:`u e^{i(q+p)X}`,
:math:`\\bar w e^{-i(q-p)X}`; their growth matrix is

.. math:: \\begin{pmatrix} \\ell(q+p) - \\ell(q) + \\Gamma m & \\Gamma m \\\\
   \\bar\\Gamma m & \\bar\\ell(q-p) - \\bar\\ell(q) + \\bar\\Gamma m \\end{pmatrix}.

The ripple is stable if no eigenvalue has a positive real part for any p; the
boundary is found by scanning p and bisecting in q. No closed-form criterion is
used (the test suite checks the scan against the known Newell–Stuart–DiPrima result).

The conserved mean height: a sideband pair also drives the mean mode at wave
number :math:`\\epsilon p`, which feeds back on the fundamental. Its forcing
coefficient F(kappa) and back-coupling B(kappa) are extracted from the model by
:func:`mean_mode_coupling`; the mean mode is advected at an O(1) speed different
from the group velocity, so it responds quasi-statically with a denominator
O(kappa) and contributes :math:`F B/\\kappa` to the sideband matrix, i.e. an
O(1) change at this order if :math:`FB = O(\\kappa)` but a vanishing one if
:math:`FB = O(\\kappa^2)`. For both relations of the paper :math:`FB = O(\\kappa^2)`
(Nishimori–Ouchi: the quadratic term is a second derivative, KBH eq. 29;
symmetric: the shift symmetry makes B = O(kappa)), so the mean height does not
enter at this order; ``mean_mode_order`` records the measured exponent.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy import optimize

from .._validation import check_integer, check_positive
from ..linear import critical_point
from ..models import SaltationModel, get_model
from ._amplitude import existence_band, harmonic_coefficients, symbol_curvature
from ._interactions import interaction_coefficient

__all__ = [
    "GinzburgLandau",
    "EckhausRederived",
    "ginzburg_landau",
    "sideband_growth",
    "mean_mode_coupling",
    "eckhaus_rederived",
    "SIDEBAND_P_MAX",
    "SIDEBAND_POINTS",
    "STABILITY_TOL",
]

#: Sideband wave numbers p are scanned on (0, SIDEBAND_P_MAX * q0].
SIDEBAND_P_MAX = 2.0
#: Points of the p scan (geometric, to resolve the long-wave Eckhaus limit).
SIDEBAND_POINTS = 400
#: Growth rates below this (relative to the scale D q0^2) count as zero.
STABILITY_TOL = 1e-10
#: Sideband mode indices used to measure the scaling of the mean-mode coupling.
MEAN_MODE_WAVELENGTHS = (16, 32, 64)
#: Step in J of the central difference for the growth coefficient dL/dJ.
FLUX_DERIVATIVE_STEP = 1e-3
#: The sideband scan starts at p = SIDEBAND_P_MIN * q0 (to resolve the long-wave Eckhaus limit).
SIDEBAND_P_MIN = 1e-4
#: The bisection for q_E/q0 stops this short of the existence edge q = q0, where the ripple vanishes.
EDGE_MARGIN = 1e-9


@dataclass(frozen=True)
class GinzburgLandau:
    """Coefficients of the scaled amplitude equation at the critical point.

    Attributes
    ----------
    k_c, J_c : float
    growth : complex
        :math:`\\partial_J L` at :math:`(k_c, J_c)` (its real part is the growth per unit J - J_c).
    diffusion : complex
        :math:`D = -\\tfrac12 \\partial_k^2 L`.
    cubic : complex
        :math:`\\Gamma`.
    """

    k_c: float
    J_c: float
    growth: complex
    diffusion: complex
    cubic: complex

    @property
    def q0(self) -> float:
        """:math:`q_0 = \\sqrt{\\mathrm{Re}\\,\\partial_J L/\\mathrm{Re}\\,D}`."""
        return float(np.sqrt(self.growth.real / self.diffusion.real))

    @property
    def b(self) -> float:
        """Linear dispersion parameter of the normalised CGLE, Im D / Re D."""
        return float(self.diffusion.imag / self.diffusion.real)

    @property
    def c(self) -> float:
        """Nonlinear dispersion parameter: :math:`\\Gamma/|\\mathrm{Re}\\,\\Gamma| = -(1 + ic)`."""
        return float(-self.cubic.imag / abs(self.cubic.real))

    def ell(self, q: np.ndarray | float) -> np.ndarray:
        return self.growth - self.diffusion * np.asarray(q, dtype=float) ** 2


def ginzburg_landau(model: str | type[SaltationModel] | SaltationModel) -> GinzburgLandau:
    """The model's amplitude equation at onset, all coefficients derived numerically."""
    cp = critical_point(model)
    m = model.with_flux(cp.J_c) if isinstance(model, SaltationModel) else get_model(model, J=cp.J_c)
    dJ = FLUX_DERIVATIVE_STEP
    kc = np.asarray(cp.k_c)
    growth = (complex(m.with_flux(cp.J_c + dJ).linear_symbol(kc)) -
              complex(m.with_flux(cp.J_c - dJ).linear_symbol(kc))) / (2 * dJ)  # fmt: skip
    second = symbol_curvature(m, cp.k_c)
    cubic = harmonic_coefficients(m, cp.k_c).gamma
    return GinzburgLandau(k_c=cp.k_c, J_c=cp.J_c, growth=growth, diffusion=-0.5 * second, cubic=cubic)


def sideband_growth(gl: GinzburgLandau, q: float, p: np.ndarray) -> np.ndarray:
    """Largest real part of the 2x2 sideband growth matrix at ripple q for sidebands p.

    Returns NaN where no ripple exists (Re ell(q) <= 0).
    """
    p = np.asarray(p, dtype=float)
    lq = gl.ell(q)
    m = -lq.real / gl.cubic.real
    if m <= 0:
        return np.full(p.shape, np.nan)
    g = gl.cubic * m
    a = gl.ell(q + p) - lq + g
    d = np.conj(gl.ell(q - p) - lq) + np.conj(g)
    # Eigenvalues of [[a, g], [conj(g), d]].
    tr, det = a + d, a * d - abs(g) ** 2
    root = np.sqrt(tr**2 / 4 - det + 0j)
    return np.maximum((tr / 2 + root).real, (tr / 2 - root).real)


def _unstable(gl: GinzburgLandau, q: float, p: np.ndarray) -> bool:
    scale = gl.diffusion.real * gl.q0**2
    return bool(np.nanmax(sideband_growth(gl, q, p)) > STABILITY_TOL * scale)


def mean_mode_coupling(
    model: SaltationModel, k: float, wavelengths: tuple[int, ...] = MEAN_MODE_WAVELENGTHS
) -> tuple[float, np.ndarray, np.ndarray]:
    """Scaling exponent of the mean-mode feedback on a sideband pair.

    On a domain of N wavelengths (:math:`\\kappa = k/N`), F is the coefficient of
    :math:`z_{k+\\kappa} z_{-k} \\to \\kappa` (the mean mode driven by fundamental and
    sideband) and B that of :math:`z_\\kappa z_k \\to k+\\kappa` (its feedback).

    Returns
    -------
    order : float
        p in :math:`|FB| \\propto \\kappa^p`, fitted over ``wavelengths``.
    kappa, product : arrays
        The sideband wave numbers and :math:`|FB|`.
    """
    k = check_positive("k", k)
    tol = getattr(model, "landing_tol", None)
    if tol is not None:
        # An absolute landing tolerance near round-off cannot be met on long domains (|x| ~ N/k).
        model = dataclasses.replace(model, landing_tol=max(tol, 1e-13 * max(wavelengths)))  # type: ignore[call-arg]
    kappa, prod = [], []
    for n in wavelengths:
        n = check_integer("wavelengths", n, minimum=2)
        length = 2 * np.pi * n / k
        nq = 8 * (n + 1)
        f = interaction_coefficient(model, length, (n + 1, -n), (1, 1), 1, n_quad=nq)
        b = interaction_coefficient(model, length, (1, n), (1, 1), n + 1, n_quad=nq)
        kappa.append(k / n)
        prod.append(abs(f * b))
    kappa_a, prod_a = np.array(kappa), np.array(prod)
    order = float(np.polyfit(np.log(kappa_a), np.log(prod_a), 1)[0])
    return order, kappa_a, prod_a


@dataclass(frozen=True)
class EckhausRederived:
    """The program's Eckhaus boundary of the derived CGLE.

    Attributes
    ----------
    ginzburg_landau : GinzburgLandau
    stable_fraction : float
        :math:`q_E/q_0`.
    edge_amplitude_ratio : float
        :math:`M(q_E)/M(0) = \\sqrt{1 - (q_E/q_0)^2}`.
    mean_mode_order : float
        Exponent p of :math:`|FB| \\propto \\kappa^p` (>= 2: mean height negligible at this order).
    status : int
        0 ok; 1 if the mean mode would enter at this order (p < 1.5; result incomplete);
        2 if even q = 0 is unstable (Benjamin–Feir); 3 if the bifurcation is subcritical.
    message : str
    """

    model: str
    ginzburg_landau: GinzburgLandau
    stable_fraction: float
    edge_amplitude_ratio: float
    mean_mode_order: float
    status: int
    message: str

    @property
    def q0(self) -> float:
        return self.ginzburg_landau.q0

    @property
    def band_coefficient(self) -> float:
        """:math:`c` in :math:`|k - k_c| < \\sqrt{c(J/J_c - 1)}`."""
        return float(self.stable_fraction**2 * self.q0**2 * self.ginzburg_landau.J_c)

    def existence_band(self, J: float) -> tuple[float, float]:
        """:math:`k_c \\pm \\epsilon q_0` at leading order."""
        gl = self.ginzburg_landau
        return existence_band(gl.k_c, gl.J_c, self.q0, J)

    def eckhaus_band(self, J: float) -> tuple[float, float]:
        """:math:`k_c \\pm` ``stable_fraction`` :math:`\\epsilon q_0` at leading order."""
        gl = self.ginzburg_landau
        return existence_band(gl.k_c, gl.J_c, self.q0, J, self.stable_fraction)

    def to_dict(self) -> dict:
        gl = self.ginzburg_landau
        return {
            "stable_fraction": self.stable_fraction,
            "edge_amplitude_ratio": self.edge_amplitude_ratio,
            "band_coefficient": self.band_coefficient,
            "q0": self.q0,
            "cgle_b": gl.b,
            "cgle_c": gl.c,
            "mean_mode_order": self.mean_mode_order,
            "status": self.status,
            "message": self.message,
        }


def eckhaus_rederived(
    model: str | type[SaltationModel] | SaltationModel,
    *,
    p_max: float = SIDEBAND_P_MAX,
    n_points: int = SIDEBAND_POINTS,
    xtol: float = 1e-10,
) -> EckhausRederived:
    """Eckhaus boundary of the model's CGLE by a numerical sideband scan.

    Parameters
    ----------
    model : name, class or instance
        The saltation relation.
    p_max : float
        Sideband wave numbers up to ``p_max * q0`` are scanned.
    n_points : int
        Points of the (geometric) sideband scan.
    xtol : float
        Tolerance of the bisection for q_E/q0.
    """
    n_points = check_integer("n_points", n_points, minimum=10)
    p_max = check_positive("p_max", p_max)
    xtol = check_positive("xtol", xtol)
    gl = ginzburg_landau(model)
    cp_model = model.with_flux(gl.J_c) if isinstance(model, SaltationModel) else get_model(model, J=gl.J_c)
    q0 = gl.q0
    p = q0 * np.geomspace(SIDEBAND_P_MIN, p_max, n_points)
    order, _, _ = mean_mode_coupling(cp_model, gl.k_c)
    status, message = 0, "ok"
    if order < 1.5:
        status, message = (
            1,
            (
                f"mean-mode feedback scales as kappa^{order:.2f}: it enters the sideband problem at this "
                "order and is not included; the fraction is incomplete"
            ),
        )
    if gl.cubic.real >= 0:
        message = "the bifurcation is subcritical (Re Gamma >= 0): no small-amplitude ripples"
        return EckhausRederived(cp_model.name, gl, float("nan"), float("nan"), order, 3, message)
    if _unstable(gl, 0.0, p):
        message = "the q = 0 ripple is sideband-unstable (Benjamin–Feir–Newell)"
        return EckhausRederived(cp_model.name, gl, 0.0, float("nan"), order, 2, message)
    # Bisection on the sign of the largest sideband growth (stable below q_E, unstable above).
    edge = 1.0 - EDGE_MARGIN
    frac = 1.0
    if _unstable(gl, edge * q0, p):
        frac = optimize.brentq(lambda x: 1.0 if _unstable(gl, x * q0, p) else -1.0, 0.0, edge, xtol=xtol)
    return EckhausRederived(
        model=cp_model.name,
        ginzburg_landau=gl,
        stable_fraction=float(frac),
        edge_amplitude_ratio=float(np.sqrt(1.0 - frac**2)),
        mean_mode_order=order,
        status=status,
        message=message,
    )
