"""Ripple diagnostics shared by the simulator, the travelling-wave solver and the theory.

A ripple of wave number k is written as [KBH eqs. 31, 54]

.. math:: h(x) = h_0 + \\sum_{n\\ge 1} a_n \\cos\\big(n(kx - \\varphi) + \\theta_n\\big),
   \\qquad \\theta_1 = 0,

so :math:`a_1` is the fundamental amplitude (:math:`\\epsilon M` in the paper),
:math:`r_n = a_n/a_1^n` the harmonic ratios (:math:`M_n/M^n`) and :math:`\\theta_n`
the harmonic phases, wrapped to :math:`(-\\pi, \\pi]`. The phase velocity is
:math:`v = \\dot\\varphi/k`, positive downwind.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validation import check_integer

__all__ = [
    "RippleShape",
    "ripple_shape",
]

#: Default requested accuracy of a1 and v in the metric of :func:`relative_difference`: the
#: adaptive resolution of the travelling-ripple solver and the verified steady state of the simulator.
DEFAULT_ACCURACY = 1e-8

#: Harmonic ratio r_n = a_n / a_1^n is reported only while a_1^(n-1) is above
#: this: below it a_n is at the round-off level of a_1 (relative 1e-16) and the
#: ratio would be noise divided by a vanishing power (NaN instead).
SHAPE_RATIO_FLOOR = 1e-10

#: Keys shared by the JSON output of simulate, travelling and theory.
DIAGNOSTIC_KEYS = ("a1", "r2", "theta2", "r3", "theta3", "phase_velocity", "mean_height")


def wrap_phase(theta: np.ndarray | float) -> np.ndarray:
    """Phase wrapped to (-pi, pi]."""
    t = np.asarray(theta, dtype=float)
    return np.pi - np.mod(np.pi - t, 2.0 * np.pi)


@dataclass(frozen=True)
class RippleShape:
    """Amplitudes and phases of a ripple's harmonics.

    Attributes
    ----------
    amplitudes : array
        :math:`a_1, a_2, \\dots` (units of L0/b).
    phases : array
        :math:`\\theta_1 = 0, \\theta_2, \\dots` in (-pi, pi].
    phi : float
        Phase :math:`\\varphi` of the fundamental (radians).
    mean_height : float
        :math:`h_0`, the mean of the profile.
    """

    amplitudes: np.ndarray
    phases: np.ndarray
    phi: float
    mean_height: float

    @property
    def a1(self) -> float:
        return float(self.amplitudes[0])

    def ratio(self, n: int) -> float:
        """:math:`r_n = a_n / a_1^n`; NaN where :math:`a_1^{n-1}` < :data:`SHAPE_RATIO_FLOOR` (unmeasurable)."""
        a1 = float(self.amplitudes[0])
        if not a1 ** (n - 1) >= SHAPE_RATIO_FLOOR or a1 == 0.0:
            return float("nan")
        return float(self.amplitudes[n - 1] / a1**n)

    def to_dict(self) -> dict[str, float]:
        """The shared diagnostic keys (all but the phase velocity)."""
        d = {"a1": self.a1, "mean_height": self.mean_height}
        for n in (2, 3):
            if self.amplitudes.size >= n:
                r = self.ratio(n)
                d[f"r{n}"] = r
                d[f"theta{n}"] = float(self.phases[n - 1]) if np.isfinite(r) else float("nan")
        return d


def ripple_shape(coefficients: np.ndarray, *, wavelengths: int = 1, n_harmonics: int = 3) -> RippleShape:
    """Harmonic amplitudes and phases of a profile with ``wavelengths`` ripples per period.

    Parameters
    ----------
    coefficients : complex array
        Normalised real-FFT coefficients of the profile (see :mod:`saltation._fourier`).
    wavelengths : int
        Ripples per period: harmonic n is coefficient ``n * wavelengths``.
    n_harmonics : int
        Harmonics to report.
    """
    c = np.asarray(coefficients, dtype=complex)
    wavelengths = check_integer("wavelengths", wavelengths)
    n_harmonics = check_integer("n_harmonics", n_harmonics)
    n_avail = (c.shape[-1] - 1) // wavelengths
    n_harmonics = min(n_harmonics, n_avail)
    if n_harmonics < 1:
        raise ValueError(f"coefficients hold no fundamental for wavelengths = {wavelengths}")
    cn = c[wavelengths * np.arange(1, n_harmonics + 1)]
    phi = -float(np.angle(cn[0]))
    n = np.arange(1, n_harmonics + 1)
    phases = wrap_phase(np.angle(cn) + n * phi)
    phases[0] = 0.0
    return RippleShape(amplitudes=2.0 * np.abs(cn), phases=phases, phi=phi, mean_height=float(c[0].real))


def relative_difference(a1: float, v: float, a1_ref: float, v_ref: float) -> float:
    """``max(|a1 - a1_ref| / a1_ref, |v - v_ref| / max(|v_ref|, 1))``: the metric of every error estimate.

    Relative in the amplitude, and in the phase velocity too unless ``|v| < 1``
    (units of D/L0), where it is absolute, so that a velocity near its reversal
    does not make the metric blow up.
    """
    da = abs(a1 - a1_ref) / max(abs(a1_ref), np.finfo(float).tiny)
    dv = abs(v - v_ref) / max(abs(v_ref), 1.0)
    return float(max(da, dv))
