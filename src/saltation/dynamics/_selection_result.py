"""The results of wavelength selection: one bed's run, a study of many seeds, and how they ended.

:class:`SelectionRun` is one bed (its crest count over time and the wave number it ends on);
:class:`WavelengthSelection` gathers the runs of one case (a law, or the lattice) against the fastest
mode and the exact band, with the verdict over the seeds (:func:`selection_study`);
:class:`Outcome` says how either ended. :func:`coarsening_exponent` fits the exponent ``n``
of ``lambda ~ t^n`` that both report.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from .._results import NetCDFResult, build_dataset, law_fields, plain, status_fields
from .._status import Outcome
from ..models import SaltationModel

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["SelectionRun", "WavelengthSelection", "coarsening_exponent", "selection_study"]


def coarsening_exponent(times: np.ndarray, wavelength: np.ndarray) -> float:
    """Exponent ``n`` of ``lambda ~ t^n`` over the last half of the samples (least squares in log-log)."""
    t = np.asarray(times, dtype=float)
    lam = np.asarray(wavelength, dtype=float)
    keep = (t >= 0.5 * t[-1]) & np.isfinite(lam) & (lam > 0) & (t > 0)
    if np.count_nonzero(keep) < 4:
        return math.nan
    return float(np.polyfit(np.log(t[keep]), np.log(lam[keep]), 1)[0])


@dataclass(frozen=True)
class SelectionRun:
    """One bed of a selection study.

    Attributes
    ----------
    seed : int
    times, crests : arrays
        Samples and crest count ``N(t)``.
    length : float
        Period (L0).
    k_final : float
        ``2 pi N(t_end) / length`` (1/L0).
    t_formed : float
        When the pattern counts as formed (L0^2/D).
    t_last_change : float
        Last change of the crest count.
    exponent : float
        ``n`` of ``lambda ~ t^n`` over the last half (NaN if too few samples).
    status : Outcome
    steps, evaluations : int
    wall_time : float
    """

    seed: int
    times: np.ndarray
    crests: np.ndarray
    length: float
    k_final: float
    t_formed: float
    t_last_change: float
    exponent: float
    status: Outcome
    steps: int = 0
    evaluations: int = 0
    wall_time: float = 0.0

    @property
    def wavelength(self) -> np.ndarray:
        """``lambda(t) = length / N(t)`` (L0; NaN without crests)."""
        with np.errstate(divide="ignore"):
            return np.where(self.crests > 0, self.length / np.maximum(self.crests, 1), np.nan)

    def to_dict(self) -> dict[str, Any]:
        """Plain values (numbers, lists, the status's name), for a store; :meth:`from_dict` reads them back."""
        return plain({name: getattr(self, name) for name in self.__dataclass_fields__} | {"status": self.status.name})

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> SelectionRun:
        """The run from :meth:`to_dict`'s values."""
        return cls(
            seed=int(values["seed"]),
            times=np.asarray(values["times"], dtype=float),
            crests=np.asarray(values["crests"], dtype=int),
            length=float(values["length"]),
            k_final=float(values["k_final"]),
            t_formed=float(values["t_formed"]),
            t_last_change=float(values["t_last_change"]),
            exponent=float(values["exponent"]),
            status=Outcome[str(values["status"])],
            steps=int(values.get("steps", 0)),
            evaluations=int(values.get("evaluations", 0)),
            wall_time=float(values.get("wall_time", 0.0)),
        )


@dataclass(frozen=True)
class WavelengthSelection(NetCDFResult):
    """The final wave numbers of many seeds of one law, against its fastest mode and its exact band.

    Attributes
    ----------
    model : SaltationModel or None
        The law (None for the lattice).
    label : str
        What the table calls it (the law with its parameters, or the lattice rule).
    J : float
    k_fastest : float
        Fastest-growing wave number of the flat bed (1/L0).
    band : (float, float)
        Exact band of Bloch-stable ripples (NaN, NaN where none).
    runs : list of SelectionRun
    status : Outcome
        FROZEN if every run froze, COARSENING if the mean wavelength still grows, else UNSETTLED.
    message : str
    parameters : dict
    runs_of : str or None
        The label of the case whose runs these are (the same right-hand side to round-off), if not its own.
    """

    model: SaltationModel | None
    label: str
    J: float
    k_fastest: float
    band: tuple[float, float]
    runs: list[SelectionRun]
    status: Outcome = Outcome.FROZEN
    message: str = ""
    parameters: dict[str, Any] = field(default_factory=dict)
    runs_of: str | None = None

    def __post_init__(self) -> None:
        if not self.message:
            object.__setattr__(self, "message", self.status.message)

    @property
    def success(self) -> bool:
        return self.status.success

    @property
    def k_final(self) -> np.ndarray:
        return np.array([r.k_final for r in self.runs])

    @property
    def k_mean(self) -> float:
        return float(np.mean(self.k_final))

    @property
    def k_spread(self) -> float:
        """Standard deviation of the final wave numbers over the seeds (1/L0)."""
        return float(np.std(self.k_final, ddof=1)) if len(self.runs) > 1 else 0.0

    @property
    def in_band(self) -> float:
        """Fraction of the seeds whose final k lies inside the exact band."""
        lo, hi = self.band
        return float(np.mean((self.k_final >= lo) & (self.k_final <= hi))) if self.runs else math.nan

    @property
    def exponent(self) -> float:
        """Coarsening exponent of the seed-averaged wavelength (NaN unless COARSENING)."""
        if self.status != Outcome.COARSENING:
            return math.nan
        t, lam = self.mean_wavelength()
        return coarsening_exponent(t, lam)

    def mean_wavelength(self) -> tuple[np.ndarray, np.ndarray]:
        """``(t, lambda(t))`` averaged over the seeds on the common samples (a run that stopped keeps its last)."""
        longest = max(self.runs, key=lambda r: r.times.size)
        t = longest.times
        lam = np.array([np.interp(t, r.times, r.wavelength, right=r.wavelength[-1]) for r in self.runs])
        return t, np.nanmean(lam, axis=0)

    def row(self) -> dict[str, Any]:
        """The table's row: law, J, fastest k, band, mean and spread of the final k, exponent or frozen."""
        frozen = [r for r in self.runs if r.status == Outcome.FROZEN]
        evidence = ""
        if frozen:
            quiet = min(r.times[-1] - r.t_last_change for r in frozen)
            last = max(r.t_last_change for r in frozen)
            evidence = (
                f"{len(frozen)}/{len(self.runs)} frozen: no crest created or lost after t = {last:.0f}, "
                f"each then unchanged for >= {quiet:.0f}"
            )
        return plain(
            {
                "law": self.label,
                "J": self.J,
                "k_fastest": self.k_fastest,
                "band": list(self.band),
                "k_final_mean": self.k_mean,
                "k_final_spread": self.k_spread,
                "in_band": self.in_band,
                "verdict": self.status.name.lower(),
                "exponent": self.exponent,
                "evidence": evidence,
                "t_end": max(float(r.times[-1]) for r in self.runs),
                "seeds": len(self.runs),
                "runs_of": self.runs_of or "",
            }
        )

    def to_dict(self) -> dict[str, Any]:
        return plain(
            {
                **self.row(),
                **(law_fields(self.model) if self.model is not None else {"model": "lattice"}),
                "k_final": self.k_final,
                "runs": [
                    {
                        "seed": r.seed,
                        "k_final": r.k_final,
                        "crests_final": int(r.crests[-1]),
                        "status": r.status.name,
                        "t_last_change": r.t_last_change,
                        "exponent": r.exponent,
                        "t_end": float(r.times[-1]),
                    }
                    for r in self.runs
                ],
                "parameters": self.parameters,
                **status_fields(self.status, self.message),
            }
        )

    def to_dataset(self, command: str = "wavelength_selection") -> xr.Dataset:
        """Final k per seed, and the crest count and mean wavelength on the common samples."""
        t, lam = self.mean_wavelength()
        crests = np.array([np.interp(t, r.times, r.crests.astype(float), right=float(r.crests[-1])) for r in self.runs])
        k_scale = {"units": "1", "scale": "1/L0"}
        data = {
            "k_final": (("seed",), self.k_final, {"long_name": "final wave number 2 pi N / length", **k_scale}),
            "crest_count": (("seed", "time"), crests, {"long_name": "number of crests N", "units": "1"}),
            "mean_wavelength": (
                ("time",),
                lam,
                {"long_name": "seed-averaged mean wavelength length / N", "units": "1", "scale": "L0"},
            ),
            "k_fastest": ((), self.k_fastest, {"long_name": "fastest-growing wave number", **k_scale}),
            "k_low": ((), self.band[0]),
            "k_high": ((), self.band[1]),
        }
        coords = {
            "seed": ("seed", np.array([r.seed for r in self.runs]), {"long_name": "seed of the noise", "units": "1"}),
            "time": ("time", t),
        }
        row = self.row()
        params = {**self.parameters, "law": self.label, "J": self.J, "verdict": row["verdict"]}
        if self.model is not None:
            params.update(law_fields(self.model))
        return build_dataset(
            data,
            coords,
            command=command,
            kind="wavelength_selection",
            status=self.status,
            message=self.message,
            parameters=params,
            title="wavelength selection from noise: final wave numbers and mean wavelength against time",
        )


def _verdict(runs: Sequence[SelectionRun]) -> Outcome:
    if any(r.status == Outcome.INTERRUPTED for r in runs):
        return Outcome.INTERRUPTED
    if all(r.status == Outcome.FROZEN for r in runs):
        return Outcome.FROZEN
    if sum(r.status == Outcome.COARSENING for r in runs) * 2 >= len(runs):
        return Outcome.COARSENING
    return Outcome.UNSETTLED


def selection_study(
    label: str,
    model: SaltationModel | None,
    runs: Sequence[SelectionRun],
    *,
    J: float,
    k_fastest: float,
    band: tuple[float, float],
    parameters: Mapping[str, Any] | None = None,
    note: str = "",
) -> WavelengthSelection:
    """The study of one case from its runs: the verdict over the seeds and a one-line message.

    Parameters
    ----------
    label : str
        The case's name in the table.
    model : SaltationModel or None
        The law (None for the lattice).
    runs : sequence of SelectionRun
    J, k_fastest : float
        Flux and fastest-growing wave number of the flat bed (1/L0).
    band : (float, float)
        The exact band of Bloch-stable ripples.
    parameters : mapping, optional
        Plain settings of the runs, kept with the result.
    note : str
        Said after the case in the message (the lattice's mapping, whose runs a case shares).
    """
    runs = list(runs)
    if not runs:
        raise ValueError(f"runs must not be empty for the case {label!r}")
    band = (float(band[0]), float(band[1]))
    result = WavelengthSelection(
        model=model,
        label=label,
        J=float(J),
        k_fastest=float(k_fastest),
        band=band,
        runs=runs,
        status=_verdict(runs),
        parameters={key: v for key, v in (parameters or {}).items() if isinstance(v, int | float | str)},
    )
    row = result.row()
    message = (
        f"{label}{note}: final k = {row['k_final_mean']:.5g} +- {row['k_final_spread']:.2g} over "
        f"{len(runs)} seeds (fastest {row['k_fastest']:.5g}, band [{band[0]:.5g}, {band[1]:.5g}], "
        f"{100 * row['in_band']:.0f}% inside); {result.status.name.lower()}"
        + (f", exponent {row['exponent']:.3g}" if result.status == Outcome.COARSENING else "")
        + (f" ({row['evidence']})" if row["evidence"] else "")
    )
    return replace(result, message=message)
