"""The program's own sideband (Eckhaus) stability of the derived amplitude equation.

A ripple of the amplitude equation (:mod:`._ginzburg_landau`) is perturbed by a
sideband pair, whose growth matrix :func:`sideband_growth` evaluates; the
conserved mean height may add the quasi-static term of :mod:`._mean_mode`.

The ripple is stable if no eigenvalue has a positive real part for any p; the
boundary is found by scanning p and bisecting in q. No closed-form criterion is
used (the test suite checks the scan against the known Newell–Stuart–DiPrima result).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import optimize

from .._results import NetCDFResult, law_fields, plain, scalar_dataset, status_fields
from .._status import Outcome
from .._validation import check_integer, check_positive
from ..limits import check_count
from ..models import SaltationModel, get_model
from ._amplitude import existence_band
from ._ginzburg_landau import GinzburgLandau, ginzburg_landau, sideband_growth
from ._mean_mode import MeanModeFeedback, mean_mode_feedback

__all__ = [
    "EckhausRederived",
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
#: The sideband scan starts at p = SIDEBAND_P_MIN * q0 (to resolve the long-wave Eckhaus limit).
SIDEBAND_P_MIN = 1e-4
#: The bisection for q_E/q0 stops this short of the existence edge q = q0, where the ripple vanishes.
EDGE_MARGIN = 1e-9
#: The extrapolated feedback matrix counts as determined when its error estimate is below this
#: fraction of its largest entry.
MEAN_MODE_FEEDBACK_RTOL = 0.05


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
    status : Outcome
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
    status: Outcome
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
    status, message = Outcome.BAND, "ok"
    if gl.cubic.real >= 0:
        message = Outcome.SUBCRITICAL.message
        return EckhausRederived(
            cp_model.name, gl, float("nan"), float("nan"), order, Outcome.SUBCRITICAL, message, feedback,
            law_parameters=law_fields(cp_model)["law_parameters"],
        )  # fmt: skip
    if feedback.enters and feedback.error > MEAN_MODE_FEEDBACK_RTOL * float(np.abs(feedback.coupling).max()):
        status, message = (
            Outcome.UNCERTAIN,
            f"the mean-mode feedback (|FB| ~ kappa^{order:.2f}) enters at this order, but its limit kappa -> 0 "
            f"is uncertain by {feedback.error:.2g}; the fraction is uncertain",
        )
    C = feedback.matrix if feedback.enters else None
    plain = _stable_fraction(gl, p, None, xtol)
    why = _onset_instability(gl, p, feedback, C, plain)
    if why is not None:
        return EckhausRederived(
            cp_model.name, gl, 0.0, float("nan"), order, Outcome.UNSTABLE_AT_ONSET, why, feedback, plain,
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


def _onset_instability(
    gl: GinzburgLandau, p: np.ndarray, feedback: MeanModeFeedback, C: np.ndarray | None, without_mean: float
) -> str | None:
    """Why even the ripple at k_c is sideband-unstable, or None where it is stable.

    ``C`` is the mean mode's matrix where it enters (else None) and ``without_mean`` the
    stable fraction of the sidebands alone, which the message quotes.
    """
    order = feedback.order
    if feedback.mean_branch_growth > STABILITY_TOL * abs(gl.cubic.real):
        return (
            f"the conserved mean height destabilises every ripple near onset: long-wave bed modulations "
            f"grow at {feedback.mean_branch_growth:.4g} m (J - J_c) through the ripple field "
            f"(|FB| ~ kappa^{order:.2f}; cf. Matthews & Cox 2000); the sidebands alone would give "
            f"the stable fraction {without_mean:.4f}"
        )
    if _unstable(gl, 0.0, p, C):
        if C is not None and without_mean > 0:
            return (
                f"the conserved mean height destabilises every ripple near onset: its feedback "
                f"(|FB| ~ kappa^{order:.2f}) adds a term to the sideband matrix that does not vanish as p -> 0 "
                f"(Matthews & Cox 2000); without it the stable fraction would be {without_mean:.4f}"
            )
        return "the q = 0 ripple is sideband-unstable (Benjamin–Feir–Newell)"
    return None


def _stable_fraction(gl: GinzburgLandau, p: np.ndarray, feedback: np.ndarray | None, xtol: float) -> float:
    """q_E/q0 by bisection on the sign of the largest sideband growth (stable below, unstable above); 0 if q = 0 is."""
    q0 = gl.q0
    if _unstable(gl, 0.0, p, feedback):
        return 0.0
    edge = 1.0 - EDGE_MARGIN
    if not _unstable(gl, edge * q0, p, feedback):
        return 1.0
    return float(optimize.brentq(lambda x: 1.0 if _unstable(gl, x * q0, p, feedback) else -1.0, 0.0, edge, xtol=xtol))


def _unstable(gl: GinzburgLandau, q: float, p: np.ndarray, feedback: np.ndarray | None = None) -> bool:
    """Whether a sideband of the ripple at ``q`` grows faster than ``STABILITY_TOL`` D q0^2."""
    scale = gl.diffusion.real * gl.q0**2
    return bool(np.nanmax(sideband_growth(gl, q, p, feedback)) > STABILITY_TOL * scale)
