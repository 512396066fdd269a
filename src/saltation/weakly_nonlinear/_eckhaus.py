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

Where :math:`FB = O(\\kappa)` (the shadowing law between its two exact limits:
a ripple changes the mean hop length at second order in its amplitude, so a
modulated ripple train drives sand along its envelope, and the hop length, hence
the growth rate, depends on the mean height) the quasi-static mean mode adds the
constant matrix :math:`m\\,C`, :math:`C_{ij} = -\\lim_{\\kappa\\to0} G_i F_j / D(\\kappa)`, to the
sideband matrix, with :math:`D(\\kappa) = L(\\kappa) - i\\kappa\\,\\mathrm{Im}\\,L'(k_c)` the mean
mode's symbol seen from the sidebands (:func:`mean_mode_feedback`). This is the
conserved large-scale mode of Matthews & Cox [Nonlinearity 13, 1293 (2000)]: a
term that does not vanish as :math:`p \\to 0` destabilises every ripple near
onset. :func:`mean_mode_sidebands` keeps the mean mode dynamic (a 3x3 matrix in
the unscaled variables, valid also for :math:`\\kappa \\lesssim \\epsilon^2`), which the full
Floquet–Bloch spectrum (:func:`saltation.travelling.bloch_stability`) approaches
with an :math:`O(\\epsilon)` relative error (tests/test_law_stability.py).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import optimize

from .._results import NetCDFResult, law_fields, plain, scalar_dataset, status_fields
from .._status import Outcome, Status
from .._validation import check_integer, check_positive
from ..limits import check_count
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
    "mean_mode_feedback",
    "mean_mode_sidebands",
    "MeanModeFeedback",
    "MeanModeSidebands",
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
#: The mean mode enters at leading order when its extrapolated feedback |C| exceeds this many
#: times its error estimate ...
MEAN_MODE_SIGNIFICANCE = 3.0
#: ... and this fraction of |Gamma|.
MEAN_MODE_RTOL = 1e-3
#: Domains (wavelengths N, kappa = k/N) whose feedback matrices are extrapolated to kappa -> 0.
#: The entries converge like kappa, the trace like kappa^2 (shadowing law at 70 deg: mean-branch growth
#: 22.64, 25.07, 25.67, 25.83 at N = 32..256), so the quadratic through the finest three is extrapolated
#: and the coarsest three estimate its error.
MEAN_MODE_FEEDBACK_WAVELENGTHS = (16, 32, 64, 128)
#: The extrapolated feedback matrix counts as determined when its error estimate is below this
#: fraction of its largest entry.
MEAN_MODE_FEEDBACK_RTOL = 0.05
#: Step of the central difference for the group-velocity term Im L'(k_c) (1/L0).
GROUP_VELOCITY_STEP = 1e-5
#: Quadrature points per wavelength for the long-domain interaction coefficients.
LONG_DOMAIN_QUADRATURE = 8


@dataclass(frozen=True)
class GinzburgLandau(NetCDFResult):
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

    @property
    def status(self) -> Outcome:
        return Outcome.COMPUTED

    @property
    def message(self) -> str:
        return f"amplitude equation at k_c = {self.k_c:.6g}, J_c = {self.J_c:.6g}: b = {self.b:.6g}, c = {self.c:.6g}"

    def to_dict(self) -> dict[str, Any]:
        """Coefficients (complex as [re, im]), q0 and the normalised CGLE parameters b, c."""
        d = {
            "k_c": self.k_c,
            "J_c": self.J_c,
            "growth": self.growth,
            "diffusion": self.diffusion,
            "cubic": self.cubic,
            "q0": self.q0,
            "cgle_b": self.b,
            "cgle_c": self.c,
        }
        return plain({**d, **status_fields(self.status, self.message)})

    def to_dataset(self, command: str = "ginzburg_landau"):
        record: dict[str, Any] = {"k_c": self.k_c, "J_c": self.J_c, "q0": self.q0, "cgle_b": self.b, "cgle_c": self.c}
        metadata = {
            "q0": ("q0: half-width of the existence band per sqrt(J - J_c), units of 1/L0", "1"),
            "cgle_b": ("linear dispersion parameter of the normalised CGLE, Im D / Re D", "1"),
            "cgle_c": ("nonlinear dispersion parameter of the normalised CGLE", "1"),
        }
        for name, label in (("growth", "dL/dJ at the critical point"), ("diffusion", "D = -L''(k_c)/2"),
                            ("cubic", "cubic coefficient Gamma")):  # fmt: skip
            value = complex(getattr(self, name))
            for part, x in (("real", value.real), ("imag", value.imag)):
                record[f"{name}_{part}"] = x
                metadata[f"{name}_{part}"] = (f"{part} part of {label} (the model's units)", "1")
        return scalar_dataset(
            record, metadata, command=command, kind="ginzburg_landau", status=self.status, message=self.message
        )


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


def sideband_growth(gl: GinzburgLandau, q: float, p: np.ndarray, feedback: np.ndarray | None = None) -> np.ndarray:
    """Largest real part of the 2x2 sideband growth matrix at ripple q for sidebands p.

    Parameters
    ----------
    gl : GinzburgLandau
    q : float
        Scaled wave-number offset of the ripple.
    p : array
        Scaled sideband wave numbers.
    feedback : (2, 2) complex array, optional
        The quasi-static mean mode's matrix C (:attr:`MeanModeFeedback.matrix`);
        ``m C`` is added to the sideband matrix. Omitted: no mean mode.

    Returns NaN where no ripple exists (Re ell(q) <= 0).
    """
    p = np.asarray(p, dtype=float)
    lq = gl.ell(q)
    m = -lq.real / gl.cubic.real
    if m <= 0:
        return np.full(p.shape, np.nan)
    c = np.zeros((2, 2), complex) if feedback is None else m * np.asarray(feedback, dtype=complex)
    g = gl.cubic * m
    a = gl.ell(q + p) - lq + g + c[0, 0]
    d = np.conj(gl.ell(q - p) - lq) + np.conj(g) + c[1, 1]
    b, e = g + c[0, 1], np.conj(g) + c[1, 0]
    # Eigenvalues of [[a, b], [e, d]].
    tr, det = a + d, a * d - b * e
    root = np.sqrt(tr**2 / 4 - det + 0j)
    return np.maximum((tr / 2 + root).real, (tr / 2 - root).real)


def _unstable(gl: GinzburgLandau, q: float, p: np.ndarray, feedback: np.ndarray | None = None) -> bool:
    scale = gl.diffusion.real * gl.q0**2
    return bool(np.nanmax(sideband_growth(gl, q, p, feedback)) > STABILITY_TOL * scale)


def _sideband_interactions(model: SaltationModel, k: float, n: int) -> tuple[complex, complex, complex, complex]:
    """Quadratic couplings of a sideband pair with the mean mode on a domain of ``n`` wavelengths.

    With :math:`\\kappa = k/n` and two-sided amplitudes (fundamental z at k, sidebands
    at :math:`k + \\kappa` and :math:`-k + \\kappa`, mean mode at :math:`\\kappa`):
    ``F1``: :math:`z_{k+\\kappa} z_{-k} \\to \\kappa`, ``F2``: :math:`z_{-k+\\kappa} z_k \\to \\kappa`,
    ``G1``: :math:`z_\\kappa z_k \\to k+\\kappa`, ``G2``: :math:`z_\\kappa z_{-k} \\to -k+\\kappa`.
    """
    length = 2 * np.pi * n / k
    nq = LONG_DOMAIN_QUADRATURE * (n + 1)

    def coefficient(modes: tuple[int, int], out: int) -> complex:
        return interaction_coefficient(model, length, modes, (1, 1), out, n_quad=nq)

    return (
        coefficient((n + 1, -n), 1),
        coefficient((-n + 1, n), 1),
        coefficient((1, n), n + 1),
        coefficient((1, -n), -n + 1),
    )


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
    kappa, prod = [], []
    for n in wavelengths:
        n = check_count("wavelengths", n, domain="sideband_wavelengths")
        f, _, b, _ = _sideband_interactions(model, k, n)
        kappa.append(k / n)
        prod.append(abs(f * b))
    kappa_a, prod_a = np.array(kappa), np.array(prod)
    return _scaling_order(kappa_a, prod_a), kappa_a, prod_a


def _scaling_order(kappa: np.ndarray, product: np.ndarray) -> float:
    """p in ``product ~ kappa^p``, by least squares in log-log."""
    return float(np.polyfit(np.log(kappa), np.log(product), 1)[0])


def _group_velocity_term(model: SaltationModel, k: float) -> float:
    """:math:`\\mathrm{Im}\\,L'(k)` by a central difference (the sidebands' frequency per unit kappa).

    It is minus :func:`saltation.linear.group_velocity`, which refuses k = 0, where the
    mean mode needs it (Im L is odd in k, so the central difference at 0 is exact to O(h^2)).
    """
    h = GROUP_VELOCITY_STEP
    up = complex(model.linear_symbol(np.asarray(k + h)))
    down = complex(model.linear_symbol(np.asarray(k - h)))
    return float(((up - down) / (2 * h)).imag)


@dataclass(frozen=True)
class MeanModeFeedback(NetCDFResult):
    """The mean mode's leading-order terms in the scaled sideband problem.

    Attributes
    ----------
    coupling : (2, 2) complex array
        :math:`g_{ij} = \\lim_{\\kappa \\to 0} G_i F_j / \\kappa` (the couplings of the sideband pair
        through the mean mode; rank one).
    drift : float
        :math:`\\Delta = \\mathrm{Im}\\,L'(0) - \\mathrm{Im}\\,L'(k)`: the mean mode's frequency per
        unit :math:`\\kappa` seen from the sidebands (units D/L0).
    error : float
        Estimated error of the extrapolation of ``coupling`` to :math:`\\kappa = 0` (max-norm).
    order : float
        Exponent of :math:`|FB| \\propto \\kappa^p` (:func:`mean_mode_coupling`), a diagnostic.
    cubic : complex
        :math:`\\Gamma` of the ripple, the scale against which C is judged.
    """

    coupling: np.ndarray
    drift: float
    error: float
    order: float
    cubic: complex

    @property
    def enters(self) -> bool:
        """Whether the mean mode enters the sideband problem at leading order.

        True when the extrapolated :math:`|C|` exceeds both ``MEAN_MODE_SIGNIFICANCE`` times its
        error estimate and ``MEAN_MODE_RTOL`` times :math:`|\\Gamma|`.
        """
        size = float(np.abs(self.coupling).max()) / abs(self.drift)
        return size > max(MEAN_MODE_SIGNIFICANCE * self.error / abs(self.drift), MEAN_MODE_RTOL * abs(self.cubic))

    @property
    def matrix(self) -> np.ndarray:
        """:math:`C = -g/(i\\Delta)`: the quasi-static mean mode's term in the scaled sideband matrix
        (``m C`` is added; valid for sidebands :math:`\\kappa \\gg \\epsilon^2`); zero where it does not enter."""
        return -self.coupling / (1j * self.drift) if self.enters else np.zeros((2, 2), complex)

    @property
    def mean_branch_growth(self) -> float:
        """:math:`-\\mathrm{Re}\\,\\mathrm{tr}\\,C`: growth of the mean-height branch per unit m (scaled units).

        The mean mode at :math:`\\kappa = \\epsilon p` turns at :math:`\\kappa\\Delta`, fast against
        the sidebands, so the sidebands answer it off-resonantly, :math:`a_i \\approx
        G_i\\sqrt m\\, b/(i\\kappa\\Delta)`, and return :math:`F_i \\sqrt m\\, a_i`: its eigenvalue
        gains :math:`m\\,\\mathrm{tr}(g)/(i\\Delta) = -m\\,\\mathrm{tr}\\,C`, against its diffusion
        :math:`-D_0 p^2`. Positive: long-wave bed modulations grow on every ripple near onset.
        """
        return float(-np.trace(self.matrix).real)

    @property
    def status(self) -> Outcome:
        return Outcome.COMPUTED

    @property
    def message(self) -> str:
        if not self.enters:
            return f"the mean mode does not enter at leading order (|FB| ~ kappa^{self.order:.2f})"
        return (
            f"the mean mode enters at leading order (|FB| ~ kappa^{self.order:.2f}): its branch grows at "
            f"{self.mean_branch_growth:.4g} m (J - J_c), extrapolation error {self.error:.2g}"
        )

    def to_dict(self) -> dict[str, Any]:
        return plain(
            {
                "coupling": self.coupling.tolist(),
                "matrix": self.matrix.tolist(),
                "drift": self.drift,
                "error": self.error,
                "order": self.order,
                "cubic": self.cubic,
                "enters": self.enters,
                "mean_branch_growth": self.mean_branch_growth,
                **status_fields(self.status, self.message),
            }
        )

    def to_dataset(self, command: str = "mean_mode_feedback"):
        record: dict[str, Any] = {
            "drift": self.drift,
            "error": self.error,
            "order": self.order,
            "mean_branch_growth": self.mean_branch_growth,
            "enters": int(self.enters),
        }
        metadata = {
            "drift": ("Im L'(0) - Im L'(k): the mean mode's frequency per unit kappa seen from the sidebands", "1"),
            "error": ("error estimate of the extrapolated couplings", "1"),
            "order": ("exponent p of |FB| ~ kappa^p", "1"),
            "mean_branch_growth": ("growth of the mean-height branch per unit m (J - J_c), units of D/L0^2", "1"),
            "enters": ("1 if the mean mode enters the sideband problem at leading order", "1"),
        }
        for i in range(2):
            for j in range(2):
                for part, x in (("real", self.coupling[i, j].real), ("imag", self.coupling[i, j].imag)):
                    record[f"coupling_{i + 1}{j + 1}_{part}"] = float(x)
                    metadata[f"coupling_{i + 1}{j + 1}_{part}"] = (
                        f"{part} part of g_{i + 1}{j + 1} = lim G F / kappa",
                        "1",
                    )
        return scalar_dataset(
            record, metadata, command=command, kind="mean_mode_feedback", status=self.status, message=self.message
        )


def _extrapolate_to_zero(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The interpolating polynomial of the samples ``y`` (first axis) at ``x``, evaluated at 0 (Lagrange)."""
    weights = np.array([np.prod([x[j] / (x[j] - x[i]) for j in range(x.size) if j != i]) for i in range(x.size)])
    return np.tensordot(weights, y, axes=1)


def mean_mode_feedback(
    model: SaltationModel,
    k: float,
    wavelengths: tuple[int, ...] = MEAN_MODE_FEEDBACK_WAVELENGTHS,
    *,
    cubic: complex | None = None,
) -> MeanModeFeedback:
    """The mean mode's leading-order couplings in the sideband problem of the ripple at ``k``.

    On a domain of N wavelengths the sidebands drive the mean mode at
    :math:`\\kappa = k/N` with :math:`F_j` and feel it with :math:`G_i`
    (:func:`_sideband_interactions`); the limit :math:`g = \\lim G_i F_j/\\kappa` is found by
    polynomial (Richardson) extrapolation in :math:`\\kappa` through the ``wavelengths``
    (the samples converge like :math:`\\kappa`, their trace like :math:`\\kappa^2`). Where
    :math:`FB = O(\\kappa^2)` (both relations of the paper, and every law whose mean
    hop length is that of a flat bed) the limit is 0 to the extrapolation error.
    """
    k = check_positive("k", k)
    wavelengths = tuple(check_integer("wavelengths", n, minimum=2) for n in wavelengths)
    drift = _group_velocity_term(model, 0.0) - _group_velocity_term(model, k)
    # One set of long-domain couplings serves the extrapolation and the scaling exponent.
    samples = {n: _sideband_interactions(model, k, n) for n in sorted(set(wavelengths) | set(MEAN_MODE_WAVELENGTHS))}
    order = _scaling_order(
        np.array([k / n for n in MEAN_MODE_WAVELENGTHS]),
        np.array([abs(samples[n][0] * samples[n][2]) for n in MEAN_MODE_WAVELENGTHS]),
    )
    kappas, mats = [], []
    for n in wavelengths:
        f1, f2, g1, g2 = samples[n]
        kappa = k / n
        mats.append(np.array([[g1 * f1, g1 * f2], [g2 * f1, g2 * f2]]) / kappa)
        kappas.append(kappa)
    kap, stack = np.array(kappas), np.array(mats)
    # The quadratic through the finest three samples at kappa = 0 (Richardson); the same through
    # the coarsest three estimates its error.
    limit = _extrapolate_to_zero(kap[-3:], stack[-3:])
    coarse = _extrapolate_to_zero(kap[:3], stack[:3])
    if cubic is None:  # eckhaus_rederived passes the Gamma it already has
        cubic = harmonic_coefficients(model, k).gamma
    return MeanModeFeedback(limit, drift, float(np.abs(limit - coarse).max()), order, cubic)


@dataclass(frozen=True)
class MeanModeSidebands(NetCDFResult):
    """Sideband spectrum of a near-onset ripple with the conserved mean mode (3x3).

    Attributes
    ----------
    k, J, mu : float
        Ripple wave number, flux and Bloch wave number :math:`\\kappa = k/N` (1/L0).
    a1 : float
        The ripple's amplitude :math:`2\\sqrt{m}` at this order (units L0/b).
    eigenvalues : complex array (3,)
        Of the matrix in (sideband :math:`k+\\kappa`, sideband :math:`-k+\\kappa`, mean mode
        :math:`\\kappa`), in the frame turning with the fundamental's phase: the real
        parts are the growth rates (units D/L0^2), frame independent.
    without_mean : complex array (2,)
        The same without the mean mode (the plain amplitude-equation sidebands).
    """

    k: float
    J: float
    mu: float
    a1: float
    eigenvalues: np.ndarray
    without_mean: np.ndarray

    @property
    def growth(self) -> float:
        """Largest growth rate with the mean mode."""
        return float(self.eigenvalues.real.max())

    @property
    def growth_without_mean(self) -> float:
        return float(self.without_mean.real.max())

    @property
    def status(self) -> Outcome:
        return Outcome.COMPUTED

    @property
    def message(self) -> str:
        return (
            f"sidebands at mu = {self.mu:.4g} of the ripple k = {self.k:.6g} at J = {self.J:.6g}: growth "
            f"{self.growth:.4g} with the mean mode, {self.growth_without_mean:.4g} without"
        )

    def to_dict(self) -> dict[str, Any]:
        return plain(
            {
                "k": self.k,
                "J": self.J,
                "mu": self.mu,
                "a1": self.a1,
                "eigenvalues": [complex(x) for x in self.eigenvalues],
                "without_mean": [complex(x) for x in self.without_mean],
                "growth": self.growth,
                "growth_without_mean": self.growth_without_mean,
                **status_fields(self.status, self.message),
            }
        )

    def to_dataset(self, command: str = "mean_mode_sidebands"):
        record = {k: v for k, v in self.to_dict().items() if not isinstance(v, list | dict)}
        metadata = {
            "mu": ("Bloch (sideband) wave number k/N, units of 1/L0", "1"),
            "growth": ("largest growth rate with the mean mode, units of D/L0^2", "1"),
            "growth_without_mean": ("largest growth rate without the mean mode, units of D/L0^2", "1"),
        }
        return scalar_dataset(
            record, metadata, command=command, kind="mean_mode_sidebands", status=self.status, message=self.message
        )


def mean_mode_sidebands(model: SaltationModel, k: float, wavelengths: int) -> MeanModeSidebands:
    """Sidebands of the ripple A e^{ikx} + c.c. at Bloch wave number k/N, with the mean mode.

    The amplitude equation :math:`\\dot A = L(k) A + \\Gamma |A|^2 A` gives the ripple
    :math:`|A|^2 = m = -\\mathrm{Re}\\,L/\\mathrm{Re}\\,\\Gamma` turning at
    :math:`\\omega = \\mathrm{Im}(L + \\Gamma m)`. Sidebands :math:`a\\,e^{i(k+\\kappa)x}`,
    :math:`w\\,e^{i(-k+\\kappa)x}` and the mean mode :math:`b\\,e^{i\\kappa x}` obey, in the frame
    of the fundamental's phase,

    .. math:: \\begin{pmatrix} L(k+\\kappa) + 2\\Gamma m - i\\omega & \\Gamma m & G_1\\sqrt m \\
       \\bar\\Gamma m & \\bar L(k-\\kappa) + 2\\bar\\Gamma m + i\\omega & G_2\\sqrt m \\
       F_1\\sqrt m & F_2\\sqrt m & L(\\kappa) \\end{pmatrix}

    with the exact quadratic couplings of the model (:func:`_sideband_interactions`).
    Unlike the scaled sideband matrix it keeps the mean mode dynamic, so it holds
    for :math:`\\kappa` down to 0.

    Parameters
    ----------
    model : SaltationModel
        At the flux of interest (just above onset).
    k : float
        Ripple wave number (1/L0) inside the existence band.
    wavelengths : int
        N: the sideband wave number is k/N.
    """
    k = check_positive("k", k)
    n = check_count("wavelengths", wavelengths, domain="sideband_wavelengths")
    hc = harmonic_coefficients(model, k)
    gamma = hc.gamma
    if not (hc.linear.real > 0 and gamma.real < 0):
        raise ValueError(
            f"k = {k!r} has no small-amplitude ripple at J = {model.J!r}: it needs growth Re L(k) > 0 "
            f"(got {hc.linear.real:.3g}) and a supercritical Re Gamma < 0 (got {gamma.real:.3g})"
        )
    m = -hc.linear.real / gamma.real
    omega = (hc.linear + gamma * m).imag
    kappa = k / n
    f1, f2, g1, g2 = _sideband_interactions(model, k, n)

    def symbol(x: float) -> complex:
        return complex(model.linear_symbol(np.asarray(x)))

    r = np.sqrt(m)
    matrix = np.array(
        [
            [symbol(k + kappa) + 2 * gamma * m - 1j * omega, gamma * m, g1 * r],
            [np.conj(gamma) * m, np.conj(symbol(k - kappa)) + 2 * np.conj(gamma) * m + 1j * omega, g2 * r],
            [f1 * r, f2 * r, symbol(kappa)],
        ]
    )
    return MeanModeSidebands(
        k=float(k),
        J=float(model.J),
        mu=float(kappa),
        a1=float(2 * r),
        eigenvalues=np.linalg.eigvals(matrix),
        without_mean=np.linalg.eigvals(matrix[:2, :2]),
    )


class SidebandStatus(Status):
    """Outcome of :func:`eckhaus_rederived` (the integer values are those it always had)."""

    BAND = 0, "a band of sideband-stable ripples near onset", True
    UNCERTAIN = (
        1,
        (
            "the mean mode enters at this order but its feedback could not be extrapolated to the tolerance: "
            "the fraction is uncertain"
        ),
        True,
    )
    UNSTABLE_AT_ONSET = 2, "no stable ripple near onset: even the ripple at k_c is sideband-unstable", True
    SUBCRITICAL = 3, "the bifurcation is subcritical (Re Gamma >= 0): no small-amplitude ripples", True


@dataclass(frozen=True)
class EckhausRederived(NetCDFResult):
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
    status : SidebandStatus
        0 ok; 1 if the mean mode enters at this order but its feedback matrix could not be
        extrapolated to ``MEAN_MODE_FEEDBACK_RTOL`` (result uncertain); 2 if even q = 0 is
        unstable (Benjamin–Feir, or the mean-mode instability); 3 if the bifurcation is subcritical.
    message : str
    mean_mode_feedback : MeanModeFeedback, optional
        The mean mode's term in the sideband matrix (zero where it does not enter).
    stable_fraction_without_mean : float
        The fraction of the CGLE alone (equal to ``stable_fraction`` where the mean mode does not enter).
    law_parameters : dict
        The law's parameter values (empty for the paper's relations).
    """

    model: str
    ginzburg_landau: GinzburgLandau
    stable_fraction: float
    edge_amplitude_ratio: float
    mean_mode_order: float
    status: SidebandStatus
    message: str
    mean_mode_feedback: MeanModeFeedback | None = None
    stable_fraction_without_mean: float = float("nan")
    law_parameters: dict[str, float] = field(default_factory=dict)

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
        law = {"model": self.model, "law_parameters": dict(self.law_parameters)}
        return plain({**law, **self._record(), **status_fields(self.status, self.message)})

    def to_dataset(self, command: str = "eckhaus_rederived"):
        metadata = {
            "stable_fraction": ("stable fraction q_E/q0 of the existence band at leading order", "1"),
            "edge_amplitude_ratio": ("amplitude ratio M(q_E)/M(0) at the stable band's edge", "1"),
            "band_coefficient": ("c in |k - k_c| < sqrt(c (J/J_c - 1)), units of 1/L0^2", "1"),
            "q0": ("q0: half-width of the existence band per sqrt(J - J_c), units of 1/L0", "1"),
            "cgle_b": ("linear dispersion parameter of the normalised CGLE", "1"),
            "cgle_c": ("nonlinear dispersion parameter of the normalised CGLE", "1"),
            "mean_mode_order": ("exponent p of |FB| ~ kappa^p (mean-mode feedback)", "1"),
            "mean_branch_growth": ("growth of the mean-height branch per unit m (J - J_c), units of D/L0^2", "1"),
            "stable_fraction_without_mean": ("stable fraction of the amplitude equation without the mean mode", "1"),
        }
        record = {"model": self.model, **self._record()}
        record["mean_mode_enters"] = int(record["mean_mode_enters"])
        metadata["mean_mode_enters"] = ("1 if the conserved mean height enters at leading order", "1")
        return scalar_dataset(
            plain(record), metadata, command=command, kind="eckhaus_rederived", status=self.status, message=self.message
        )

    def _record(self) -> dict:
        gl = self.ginzburg_landau
        return {
            "stable_fraction": self.stable_fraction,
            "edge_amplitude_ratio": self.edge_amplitude_ratio,
            "band_coefficient": self.band_coefficient,
            "q0": self.q0,
            "cgle_b": gl.b,
            "cgle_c": gl.c,
            "mean_mode_order": self.mean_mode_order,
            "mean_mode_enters": bool(self.mean_mode_feedback is not None and self.mean_mode_feedback.enters),
            "mean_branch_growth": (
                self.mean_mode_feedback.mean_branch_growth if self.mean_mode_feedback is not None else float("nan")
            ),
            "stable_fraction_without_mean": self.stable_fraction_without_mean,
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
    n_points = check_count("n_points", n_points, domain="sideband_points")
    p_max = check_positive("p_max", p_max)
    xtol = check_positive("xtol", xtol)
    gl = ginzburg_landau(model)
    cp_model = model.with_flux(gl.J_c) if isinstance(model, SaltationModel) else get_model(model, J=gl.J_c)
    q0 = gl.q0
    p = q0 * np.geomspace(SIDEBAND_P_MIN, p_max, n_points)
    feedback = mean_mode_feedback(cp_model, gl.k_c, cubic=gl.cubic)
    order = feedback.order
    status, message = SidebandStatus.BAND, "ok"
    if gl.cubic.real >= 0:
        message = SidebandStatus.SUBCRITICAL.message
        return EckhausRederived(
            cp_model.name, gl, float("nan"), float("nan"), order, SidebandStatus.SUBCRITICAL, message, feedback,
            law_parameters=law_fields(cp_model)["law_parameters"],
        )  # fmt: skip
    if feedback.enters and feedback.error > MEAN_MODE_FEEDBACK_RTOL * float(np.abs(feedback.coupling).max()):
        status, message = (
            SidebandStatus.UNCERTAIN,
            f"the mean-mode feedback (|FB| ~ kappa^{order:.2f}) enters at this order, but its limit kappa -> 0 "
            f"is uncertain by {feedback.error:.2g}; the fraction is uncertain",
        )
    C = feedback.matrix if feedback.enters else None
    plain = _stable_fraction(gl, p, None, xtol)
    if feedback.mean_branch_growth > STABILITY_TOL * abs(gl.cubic.real):
        message = (
            f"the conserved mean height destabilises every ripple near onset: long-wave bed modulations "
            f"grow at {feedback.mean_branch_growth:.4g} m (J - J_c) through the ripple field "
            f"(|FB| ~ kappa^{order:.2f}; cf. Matthews & Cox 2000); the sidebands alone would give "
            f"the stable fraction {plain:.4f}"
        )
        return EckhausRederived(
            cp_model.name, gl, 0.0, float("nan"), order, SidebandStatus.UNSTABLE_AT_ONSET, message, feedback, plain,
            law_parameters=law_fields(cp_model)["law_parameters"],
        )  # fmt: skip
    if _unstable(gl, 0.0, p, C):
        if C is not None and plain > 0:
            message = (
                f"the conserved mean height destabilises every ripple near onset: its feedback "
                f"(|FB| ~ kappa^{order:.2f}) adds a term to the sideband matrix that does not vanish as p -> 0 "
                f"(Matthews & Cox 2000); without it the stable fraction would be {plain:.4f}"
            )
        else:
            message = "the q = 0 ripple is sideband-unstable (Benjamin–Feir–Newell)"
        return EckhausRederived(
            cp_model.name, gl, 0.0, float("nan"), order, SidebandStatus.UNSTABLE_AT_ONSET, message, feedback, plain,
            law_parameters=law_fields(cp_model)["law_parameters"],
        )  # fmt: skip
    frac = plain if C is None else _stable_fraction(gl, p, C, xtol)
    return EckhausRederived(
        model=cp_model.name,
        law_parameters=law_fields(cp_model)["law_parameters"],
        ginzburg_landau=gl,
        stable_fraction=float(frac),
        edge_amplitude_ratio=float(np.sqrt(1.0 - frac**2)),
        mean_mode_order=order,
        status=status,
        message=message,
        mean_mode_feedback=feedback,
        stable_fraction_without_mean=float(plain),
    )


def _stable_fraction(gl: GinzburgLandau, p: np.ndarray, feedback: np.ndarray | None, xtol: float) -> float:
    """q_E/q0 by bisection on the sign of the largest sideband growth (stable below, unstable above); 0 if q = 0 is."""
    q0 = gl.q0
    if _unstable(gl, 0.0, p, feedback):
        return 0.0
    edge = 1.0 - EDGE_MARGIN
    if not _unstable(gl, edge * q0, p, feedback):
        return 1.0
    return float(optimize.brentq(lambda x: 1.0 if _unstable(gl, x * q0, p, feedback) else -1.0, 0.0, edge, xtol=xtol))
