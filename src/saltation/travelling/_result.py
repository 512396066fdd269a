"""Result objects of the travelling-ripple solver beyond the ripple itself: its Bloch spectrum and its file."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._results import NetCDFResult, build_dataset, default_message, status_fields
from .._ripple import TravellingRipple, html_table
from .._status import Outcome

__all__ = ["BlochStability", "ripple_dataset"]

#: ``saltation_file_kind`` of the files of branches (and of Bloch spectra).
FILE_KIND = "branch"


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
    def status(self) -> Outcome:
        return Outcome.STABLE if self.stable else Outcome.UNSTABLE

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
        return html_table(f"Floquet–Bloch stability: {self.status.name.lower()}", {
            k: v for k, v in self.to_dict().items() if k not in ("mu", "growth")
        })  # fmt: skip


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
