"""The conserved mean height in the sideband problem of a near-onset ripple.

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

from dataclasses import dataclass
from typing import Any

import numpy as np

from .._results import NetCDFResult, plain, scalar_dataset, status_fields
from .._status import Outcome
from .._validation import check_integer, check_positive
from ..limits import check_count
from ..models import SaltationModel
from ._amplitude import harmonic_coefficients
from ._interactions import interaction_coefficient

__all__ = [
    "mean_mode_coupling",
    "mean_mode_feedback",
    "mean_mode_sidebands",
    "MeanModeFeedback",
    "MeanModeSidebands",
]

#: Sideband mode indices used to measure the scaling of the mean-mode coupling.
MEAN_MODE_WAVELENGTHS = (16, 32, 64)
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
#: Step of the central difference for the group-velocity term Im L'(k_c) (1/L0).
GROUP_VELOCITY_STEP = 1e-5
#: Quadrature points per wavelength for the long-domain interaction coefficients.
LONG_DOMAIN_QUADRATURE = 8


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
