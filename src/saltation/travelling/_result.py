"""Result objects of the travelling-ripple solver: data + ``status`` + ``message``."""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._results import NetCDFResult, build_dataset, default_message, law_fields, plain, status_fields
from .._status import StabilityStatus, Status
from ..diagnostics import RippleShape, ripple_shape
from ..models import SaltationModel

__all__ = ["BlochStability", "NewtonStatus", "TravellingRipple", "ripple_dataset"]

#: ``saltation_file_kind`` of the files of branches (and of Bloch spectra).
FILE_KIND = "branch"
#: ``saltation_file_kind`` of the file of one travelling ripple (``saltation travelling --out``).
RIPPLE_FILE_KIND = "travelling"
#: Fewest grid points of the profile ``h(x)`` in a ripple's dataset (more for many modes: 4 per mode).
PROFILE_POINTS = 64


class NewtonStatus(Status):
    """Outcome of a Newton solve (``str()`` gives the name)."""

    CONVERGED = 0, "Newton converged", True
    MAX_ITERATIONS = (
        1,
        "Newton reached its iteration cap before the residual tolerance: move --J closer to onset or raise --modes",
        False,
    )
    DIVERGED = (
        2,
        "Newton diverged (the landing map failed or the residual grew): move --J closer to onset or raise --modes",
        False,
    )
    UNRESOLVED = (
        3,
        "Newton converged, but the error estimate misses the requested tolerance: raise --max-modes or loosen --tol",
        False,
    )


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
    status : NewtonStatus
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
    status: NewtonStatus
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
        from ._newton import refine, resolution_error

        return resolution_error(self, refine(self))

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
        return self.status in (NewtonStatus.CONVERGED, NewtonStatus.UNRESOLVED)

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
        return _html_table(f"Travelling ripple ({self.status.name})", self.to_dict())


@dataclass(frozen=True)
class BlochStability(NetCDFResult):
    """Floquet–Bloch spectrum of a travelling ripple in the comoving frame.

    Perturbations :math:`e^{\\lambda t} e^{i\\mu x} p(x)` with p of the ripple's
    period; ``mu`` covers the half Brillouin zone [0, k/2] (the spectrum at -mu is
    the complex conjugate of that at mu).

    Attributes
    ----------
    mu : array
        Bloch wave numbers (1/L0), sorted.
    growth : array
        Largest Re(lambda) at each mu, excluding at mu = 0 the two neutral modes
        (translation and mean height).
    spectrum : complex array, shape (len(mu), N)
        All eigenvalues at each mu (neutral ones included), by decreasing real part.
    max_growth : float
        Largest growth rate over mu (units of D/L0^2).
    mu_max : float
        Bloch wave number where it is attained.
    stable : bool
        ``max_growth <= growth_tol``.
    growth_tol : float
        Growth rates below this count as zero (round-off and discretisation error).
    n_bloch_modes : int
        Fourier modes per sign kept in the Bloch problem (N = 2 n_bloch_modes + 1).
    neutral_defect : float
        Distance from 0 of the two neutral eigenvalues at mu = 0: the numerical error.
    max_scaled_growth : float
        Largest growth(mu) / mu^2 over mu > 0. It stays finite as mu -> 0 (the phase
        and mean branches grow like -D mu^2), so its sign changes at the Eckhaus
        boundary whether the instability sets in at long waves or at finite mu.
    mu_scaled : float
        Where the scaled growth is largest.
    """

    mu: np.ndarray
    growth: np.ndarray
    spectrum: np.ndarray
    max_growth: float
    mu_max: float
    stable: bool
    growth_tol: float
    n_bloch_modes: int
    neutral_defect: float = 0.0
    max_scaled_growth: float = float("nan")
    mu_scaled: float = float("nan")
    message: str = field(default="")

    def __post_init__(self) -> None:
        default_message(self)

    @property
    def status(self) -> StabilityStatus:
        return StabilityStatus.STABLE if self.stable else StabilityStatus.UNSTABLE

    def to_dict(self) -> dict[str, Any]:
        """Scalars and the growth curve, as plain values."""
        return {
            "stable": bool(self.stable),
            **status_fields(self.status, self.message),
            "max_growth": float(self.max_growth),
            "mu_max": float(self.mu_max),
            "growth_tol": float(self.growth_tol),
            "n_bloch_modes": int(self.n_bloch_modes),
            "neutral_defect": float(self.neutral_defect),
            "max_scaled_growth": float(self.max_scaled_growth),
            "mu_scaled": float(self.mu_scaled),
            "mu": np.asarray(self.mu, dtype=float).tolist(),
            "growth": np.asarray(self.growth, dtype=float).tolist(),
        }

    def to_dataset(self):
        """The spectrum as a CF-style :class:`xarray.Dataset` (dims ``mu``, ``eigenvalue``)."""
        spectrum = np.asarray(self.spectrum)
        scalars = {k: v for k, v in self.to_dict().items() if k not in ("mu", "growth")}
        return build_dataset(
            {
                "growth": ("mu", np.asarray(self.growth, dtype=float)),
                "spectrum_real": (("mu", "eigenvalue"), spectrum.real),
                "spectrum_imag": (("mu", "eigenvalue"), spectrum.imag),
            },
            {"mu": np.asarray(self.mu, dtype=float), "eigenvalue": np.arange(spectrum.shape[-1])},
            command="saltation.travelling.bloch_stability",
            kind=FILE_KIND,
            status=self.status,
            message=self.message,
            parameters=scalars,
        )

    def __repr__(self) -> str:
        return (
            f"BlochStability({self.status.name.lower()}: max growth {self.max_growth:.3g} at mu = {self.mu_max:.4g}, "
            f"{len(self.mu)} Bloch wave numbers, {self.n_bloch_modes} modes)"
        )

    def _repr_html_(self) -> str:
        return _html_table(f"Floquet–Bloch stability: {self.status.name.lower()}", {
            k: v for k, v in self.to_dict().items() if k not in ("mu", "growth")
        })  # fmt: skip


def _html_table(title: str, values: dict) -> str:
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


def ripple_dataset(ripple: TravellingRipple, stability: BlochStability | None = None) -> object:
    """A ripple's dataset (:meth:`TravellingRipple.to_dataset`) with its Bloch growth rates over ``mu``.

    What ``saltation travelling --out`` writes: with ``stability``, also the
    largest growth rate at each Bloch wave number and, as attributes,
    ``stable``, ``max_growth`` and ``mu_max``.
    """
    ds = ripple.to_dataset()
    if stability is not None:
        from .._metadata import annotate

        ds = ds.assign_coords(mu=("mu", np.asarray(stability.mu, dtype=float)))
        ds["growth"] = ("mu", np.asarray(stability.growth, dtype=float))
        ds.attrs.update(
            stable=int(stability.stable),
            max_growth=float(stability.max_growth),
            mu_max=float(stability.mu_max),
            stability_message=stability.message,
        )
        annotate(ds)
    return ds
