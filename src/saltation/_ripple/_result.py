"""The travelling ripple, the result of a Newton solve of the comoving problem: data + ``status`` + ``message``."""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._results import NetCDFResult, build_dataset, default_message, law_fields, plain, status_fields
from .._status import Outcome
from ..diagnostics import RippleShape, ripple_shape
from ..models import SaltationModel

__all__ = ["TravellingRipple", "html_table", "set_error_estimator"]

#: ``saltation_file_kind`` of the file of one travelling ripple (``saltation travelling --out``).
RIPPLE_FILE_KIND = "travelling"
#: Fewest grid points of the profile ``h(x)`` in a ripple's dataset (more for many modes: 4 per mode).
PROFILE_POINTS = 64
#: ``estimate(ripple)``: the error estimate of a ripple from the same ripple at twice the modes. It
#: solves again, and the solver builds ripples, so it sits above this module and hands the function
#: in when it loads (``_resolution.py``, which the package's ``__init__`` imports).
_ERROR_ESTIMATOR: list[Callable[[TravellingRipple], float]] = []


def set_error_estimator(estimate: Callable[[TravellingRipple], float]) -> None:
    """Make ``estimate`` the error estimate of the ripples solved at a forced size."""
    _ERROR_ESTIMATOR[:] = [estimate]


@dataclass(frozen=True)
class TravellingRipple(NetCDFResult):
    """A ripple :math:`h(x, t) = H(x - vt)` of the full model [KBH eq. 8].

    Attributes
    ----------
    model : SaltationModel
        Model (with its flux J) the ripple solves.
    k : float
        Wave number of the ripple (1/L0); the period is ``length = 2 pi / k``.
    coefficients : complex array, shape (n_modes,)
        Normalised rfft coefficients of H (see :mod:`saltation._fourier`); ``Im c_1 = 0``.
    phase_velocity : float
        v in units of D/L0 (positive downwind).
    residual : float
        Max-norm of ``rhs(C) + i kappa v C`` at the solution.
    iterations : int
        Newton iterations used by the final solve.
    status : Outcome
    message : str
    residual_history : tuple of float
        Residual before each Newton step and at the end.
    min_landing_slope : float
        Minimum of dT/dxi at the solution; < 0 means the landing map folds.
    n_quad : int
        Quadrature points in xi.
    estimate : float or None
        Error estimate set by the adaptive resolution (see :attr:`error_estimate`).
    tol : float
        Requested relative accuracy (NaN for a forced resolution).
    """

    model: SaltationModel
    k: float
    coefficients: np.ndarray
    phase_velocity: float
    residual: float
    iterations: int
    status: Outcome
    message: str
    residual_history: tuple[float, ...] = ()
    min_landing_slope: float = float("nan")
    n_quad: int = 0
    estimate: float | None = field(default=None, repr=False)
    tol: float = float("nan")

    def __post_init__(self) -> None:
        default_message(self)

    @property
    def J(self) -> float:
        return float(self.model.J)

    @functools.cached_property
    def error_estimate(self) -> float:
        """Estimated relative error of a1 and v (:func:`saltation.travelling.resolution_error`).

        Set by the adaptive resolution; for a ripple solved at a forced size it is
        computed on first access, from the same ripple at twice the modes.
        """
        if self.estimate is not None:
            return float(self.estimate)
        (estimate,) = _ERROR_ESTIMATOR  # set when the package loads, before any ripple exists
        return estimate(self)

    @property
    def resolved(self) -> bool:
        """Whether the error estimate meets the requested ``tol`` (True when no tol was set)."""
        return not (self.tol < self.error_estimate)

    @property
    def length(self) -> float:
        return float(2.0 * np.pi / self.k)

    @property
    def n_modes(self) -> int:
        return int(self.coefficients.shape[-1])

    @property
    def converged(self) -> bool:
        """Whether Newton converged (also when the adaptive resolution missed ``tol``: status UNRESOLVED)."""
        return self.status in (Outcome.CONVERGED, Outcome.UNRESOLVED)

    @property
    def mean_height(self) -> float:
        return float(self.coefficients[0].real)

    @functools.cached_property
    def shape(self) -> RippleShape:
        """Harmonic amplitudes and phases [KBH eq. 31] via :func:`saltation.diagnostics.ripple_shape`.

        Computed once (a continuation asks for a1 at every point); the ripple is frozen.
        """
        return ripple_shape(self.coefficients)

    @property
    def a1(self) -> float:
        return self.shape.a1

    @property
    def diagnostics(self) -> dict[str, float]:
        """The shared diagnostic keys plus ``residual``, ``iterations``, ``n_modes`` and ``error_estimate``."""
        d: dict[str, float] = dict(self.shape.to_dict())
        d.update(
            phase_velocity=float(self.phase_velocity),
            residual=float(self.residual),
            iterations=int(self.iterations),
            n_modes=self.n_modes,
            error_estimate=self.error_estimate,
        )
        return d

    def profile(self, x: np.ndarray) -> np.ndarray:
        """H at the points ``x`` (comoving coordinate, units of L0)."""
        from .._fourier import PeriodicProfile

        return PeriodicProfile(np.asarray(self.coefficients, dtype=complex), self.length)(np.asarray(x))

    def to_dict(self) -> dict[str, Any]:
        """Law and its parameters, J, k, status, message and the diagnostics, as plain values."""
        d: dict[str, Any] = law_fields(self.model)
        d.update(J=self.J, k=float(self.k))
        d.update(self.diagnostics)
        d.update(status_fields(self.status, self.message))
        d.update(min_landing_slope=float(self.min_landing_slope), mean_height=self.mean_height)
        return plain(d)

    def to_dataset(self):
        """The ripple as a CF-style :class:`xarray.Dataset`.

        The profile ``h(x)`` over one wavelength (``x`` comoving, x − vt), the
        Fourier coefficients over ``mode``, the diagnostics as attributes.
        """
        n = max(PROFILE_POINTS, 4 * self.n_modes)
        x = np.arange(n) * (self.length / n)
        x_attrs = {"long_name": "comoving position x - v t along the wind", "units": "1", "scale": "L0"}
        return build_dataset(
            {
                "h": ("x", self.profile(x), {"long_name": "bed height h of the travelling ripple"}),
                "coefficients_real": ("mode", self.coefficients.real),
                "coefficients_imag": ("mode", self.coefficients.imag),
            },
            {"x": ("x", x, x_attrs), "mode": np.arange(self.n_modes)},
            command="saltation.travelling.travelling_ripple",
            kind=RIPPLE_FILE_KIND,
            status=self.status,
            message=self.message,
            parameters=self.to_dict(),
        )

    def __repr__(self) -> str:
        return (
            f"TravellingRipple({self.model.name!r}, J={self.J:g}, k={self.k:.6g}: a1={self.a1:.6g}, "
            f"v={self.phase_velocity:.6g}, {self.status.name}, {self.n_modes} modes)"
        )

    def _repr_html_(self) -> str:
        return html_table(f"Travelling ripple ({self.status.name})", self.to_dict())


def html_table(title: str, values: dict) -> str:
    """A small HTML table of scalars for Jupyter's rich display."""
    import html

    rows = "".join(
        f"<tr><th style='text-align:left'>{html.escape(str(k))}</th><td>{html.escape(_short(v))}</td></tr>"
        for k, v in values.items()
    )
    return f"<table><caption>{html.escape(title)}</caption>{rows}</table>"


def _short(value: object) -> str:
    if isinstance(value, float | np.floating):
        return f"{float(value):.6g}"
    return str(value)
