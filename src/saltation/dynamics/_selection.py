"""Wavelength selection from noise: which wave number a long bed settles on, and whether it coarsens.

A bed of ``N0`` wavelengths of the fastest-growing mode ``k_max`` (length
``N0 2 pi / k_max``) starts from seeded noise and is integrated
(:func:`~saltation.dynamics.run_bed`); its crest count ``N(t)`` (the winding
number of the envelope about the dominant mode of each sample) gives the mean
wavelength ``lambda(t) = length / N(t)``. A run ends at ``t_end`` or once the
crest count has kept its value for ``settle_time`` after the pattern formed
(``FORMATION_E_FOLDS`` e-folds of the fastest mode). A bed whose crest count
kept its value over the run's last ``settle_time`` is *frozen* (the evidence:
since when, and for how long); one whose ``lambda`` still grows over the last
half of the run *coarsens*, with the exponent ``n`` of ``lambda ~ t^n`` fitted
there by least squares in log-log.

:func:`wavelength_selection` runs the seeds of one law on a process pool and
:func:`selection_table` the cases of :func:`selection_plan` (every registered
law at its defaults and at its typical values); a case whose right-hand side
is an earlier case's to round-off takes that case's runs. :func:`lattice_selection`
does the same for the lattice model (split rule) in its own units, mapped to
the continuum's (:func:`saltation.lattice.continuum_map`).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from .._results import NetCDFResult, build_dataset, law_fields, plain, status_fields
from .._status import Status
from .._validation import check_integer, check_positive
from ..models import SaltationModel, get_model
from ._bed import BedStatus, run_bed
from ._demodulation import DEFAULT_BAND, envelope, winding_number
from ._eckhaus import dynamics_options, exact_band

if TYPE_CHECKING:
    import xarray as xr

    from ..simulation import SpectralOptions

__all__ = [
    "DEFAULT_SEEDS",
    "LatticeCase",
    "SAME_DYNAMICS_RTOL",
    "SELECTION_FLUX_RATIO",
    "SelectionCase",
    "SelectionRun",
    "SelectionStatus",
    "TABLE_HEADERS",
    "WavelengthSelection",
    "coarsening_exponent",
    "format_table",
    "lattice_case",
    "lattice_selection",
    "law_spec",
    "select_wavelength",
    "selection_cases",
    "selection_plan",
    "selection_study",
    "selection_table",
    "shared_study",
    "table_rows",
    "wavelength_selection",
]

#: Seeds of a selection study, fastest-mode wavelengths of its beds, noise amplitude (L0/b), last time.
DEFAULT_SEEDS = 10
DEFAULT_SELECTION_WAVELENGTHS = 256
DEFAULT_SELECTION_NOISE = 1e-3
DEFAULT_SELECTION_T_END = 1000.0
DEFAULT_SELECTION_SAMPLE_INTERVAL = 5.0
#: The pattern has formed after this many e-folds of the fastest mode (noise 1e-3 -> ripples ~0.1).
FORMATION_E_FOLDS = 10.0
#: A bed is frozen when its crest count kept its value over this fraction of the run (after formation).
FROZEN_FRACTION = 0.25
#: Coarsening: lambda grew by at least this fraction over the last half of the run.
COARSENING_GROWTH = 0.02


class SelectionStatus(Status):
    """How a selection run or study ended."""

    FROZEN = 0, "the crest count stopped changing (frozen)", True
    COARSENING = 1, "the mean wavelength still grows at t_end (coarsening)", True
    UNSETTLED = 2, "the crest count still changes at t_end without a growing wavelength", True
    INTERRUPTED = 3, "interrupted (Ctrl-C): the samples so far are kept", False


def coarsening_exponent(times: np.ndarray, wavelength: np.ndarray) -> float:
    """Exponent ``n`` of ``lambda ~ t^n`` over the last half of the samples (least squares in log-log)."""
    t = np.asarray(times, dtype=float)
    lam = np.asarray(wavelength, dtype=float)
    keep = (t >= 0.5 * t[-1]) & np.isfinite(lam) & (lam > 0) & (t > 0)
    if np.count_nonzero(keep) < 4:
        return math.nan
    return float(np.polyfit(np.log(t[keep]), np.log(lam[keep]), 1)[0])


def _classify(times: np.ndarray, crests: np.ndarray, length: float, t_formed: float) -> dict[str, Any]:
    """Frozen / coarsening / unsettled from the crest count after formation, with the evidence."""
    t = np.asarray(times, dtype=float)
    n = np.asarray(crests, dtype=float)
    after = t >= t_formed
    tt, nn = t[after], n[after]
    if tt.size < 2:
        return {"status": SelectionStatus.UNSETTLED, "t_last_change": math.nan, "exponent": math.nan}
    changes = np.flatnonzero(np.diff(nn) != 0)
    t_last = float(tt[changes[-1] + 1]) if changes.size else float(tt[0])
    span = float(tt[-1] - tt[0])
    lam = np.where(nn > 0, length / np.maximum(nn, 1), np.nan)
    exponent = coarsening_exponent(tt, lam)
    half = tt >= 0.5 * (tt[0] + tt[-1])
    growth = lam[half][-1] / lam[half][0] - 1.0 if np.count_nonzero(half) > 1 else 0.0
    if tt[-1] - t_last >= FROZEN_FRACTION * span:
        status = SelectionStatus.FROZEN
    elif growth >= COARSENING_GROWTH:
        status = SelectionStatus.COARSENING
    else:
        status = SelectionStatus.UNSETTLED
    return {"status": status, "t_last_change": t_last, "exponent": exponent}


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
    status : SelectionStatus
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
    status: SelectionStatus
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
            status=SelectionStatus[str(values["status"])],
            steps=int(values.get("steps", 0)),
            evaluations=int(values.get("evaluations", 0)),
            wall_time=float(values.get("wall_time", 0.0)),
        )


def _crests_of(c: np.ndarray) -> int:
    """Crests of one sample, about its own dominant mode (a coarsening bed moves away from the first)."""
    m = 1 + int(np.argmax(np.abs(c[1:])))
    return int(winding_number(envelope(c, m0=m, band=DEFAULT_BAND)))


def select_wavelength(
    model: SaltationModel,
    *,
    seed: int,
    wavelengths: int = DEFAULT_SELECTION_WAVELENGTHS,
    t_end: float = DEFAULT_SELECTION_T_END,
    noise: float = DEFAULT_SELECTION_NOISE,
    modes_per_wavelength: int = 8,
    sample_interval: float = DEFAULT_SELECTION_SAMPLE_INTERVAL,
    settle_time: float | None = None,
    options: SpectralOptions | None = None,
) -> SelectionRun:
    """One bed from noise: its crest count over time and the wave number it ends on.

    Parameters
    ----------
    model : SaltationModel
    seed : int
        Seed of the noise.
    wavelengths : int
        Wavelengths ``N0`` of the fastest-growing mode in the domain.
    t_end : float
        Last time (L0^2/D).
    noise : float
        Amplitude of the initial noise (L0/b), see :func:`saltation.simulation.initial_coefficients`.
    modes_per_wavelength : int
        Fourier coefficients per fastest-mode wavelength.
    sample_interval : float
        Time between crest counts.
    settle_time : float, optional
        End the run once the crest count kept its value this long after formation
        (default ``FROZEN_FRACTION * t_end``).
    options : SpectralOptions, optional
        Default :func:`dynamics_options`.
    """
    from .. import linear as lin
    from ..simulation import initial_coefficients

    seed = check_integer("seed", seed, minimum=0)
    wavelengths = check_integer("wavelengths", wavelengths, minimum=4)
    t_end = check_positive("t_end", t_end)
    per = check_integer("modes_per_wavelength", modes_per_wavelength, minimum=4)
    settle = FROZEN_FRACTION * t_end if settle_time is None else check_positive("settle_time", settle_time)
    bands = lin.unstable_bands(model)
    if not bands:
        raise ValueError(f"J = {model.J:g} must exceed J_c = {lin.critical_point(model).J_c:.6g}: no ripples exist")
    fastest = bands[0]
    length = wavelengths * 2.0 * math.pi / fastest.k_max
    n_modes = per * wavelengths
    t_formed = min(FORMATION_E_FOLDS / fastest.sigma_max, 0.5 * t_end)
    c0 = initial_coefficients("noise", n_modes, wavelengths, check_positive("noise", noise), seed)
    state = {"count": -1, "changed": 0.0}

    def stop(t: float, c: np.ndarray) -> bool:
        count = _crests_of(c)
        if count != state["count"] or t < t_formed:
            state["count"], state["changed"] = count, t
        return t - state["changed"] >= settle

    run = run_bed(
        model,
        length,
        c0,
        t_end=t_end,
        sample_interval=sample_interval,
        fundamental=wavelengths,
        options=options if options is not None else dynamics_options(),
        stop=stop,
    )
    crests = np.array([_crests_of(c) for c in run.coefficients])
    verdict = _classify(run.times, crests, length, t_formed)
    status = SelectionStatus.INTERRUPTED if run.status == BedStatus.INTERRUPTED else verdict["status"]
    return SelectionRun(
        seed=seed,
        times=run.times,
        crests=crests,
        length=length,
        k_final=2.0 * math.pi * int(crests[-1]) / length,
        t_formed=t_formed,
        t_last_change=verdict["t_last_change"],
        exponent=verdict["exponent"],
        status=status,
        steps=run.steps,
        evaluations=run.evaluations,
        wall_time=run.wall_time,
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
    status : SelectionStatus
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
    status: SelectionStatus = SelectionStatus.FROZEN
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
        if self.status != SelectionStatus.COARSENING:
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
        frozen = [r for r in self.runs if r.status == SelectionStatus.FROZEN]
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


def _verdict(runs: Sequence[SelectionRun]) -> SelectionStatus:
    if any(r.status == SelectionStatus.INTERRUPTED for r in runs):
        return SelectionStatus.INTERRUPTED
    if all(r.status == SelectionStatus.FROZEN for r in runs):
        return SelectionStatus.FROZEN
    if sum(r.status == SelectionStatus.COARSENING for r in runs) * 2 >= len(runs):
        return SelectionStatus.COARSENING
    return SelectionStatus.UNSETTLED


def _one(args: tuple[SaltationModel, int, dict[str, Any]]) -> SelectionRun:
    model, seed, kwargs = args
    return select_wavelength(model, seed=seed, **kwargs)


def _cpu_count() -> int:
    # The cores this process may use, as the sweep engine counts them (the engine sits above this package).
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _pool_map(function: Any, items: list[Any], workers: int | None) -> list[Any]:
    """``function`` over ``items`` on a local process pool (fork server, one-thread BLAS), in order."""
    n = min(_cpu_count() if workers is None else check_integer("workers", workers), len(items))
    if n <= 1:
        return [function(item) for item in items]
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    ctx = multiprocessing.get_context("forkserver")
    added = [v for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS") if v not in os.environ]
    os.environ.update(dict.fromkeys(added, "1"))
    try:
        with ProcessPoolExecutor(max_workers=n, mp_context=ctx) as pool:
            return list(pool.map(function, items))
    finally:
        for v in added:
            os.environ.pop(v, None)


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
        + (f", exponent {row['exponent']:.3g}" if result.status == SelectionStatus.COARSENING else "")
        + (f" ({row['evidence']})" if row["evidence"] else "")
    )
    return replace(result, message=message)


def _label(model: SaltationModel) -> str:
    values = model.parameter_values
    return model.name + "".join(f" {k}={v:g}" for k, v in values.items())


def wavelength_selection(
    model: str | SaltationModel,
    *,
    J: float | None = None,
    seeds: int | Sequence[int] = DEFAULT_SEEDS,
    workers: int | None = None,
    label: str | None = None,
    band: tuple[float, float] | None = None,
    **kwargs: Any,
) -> WavelengthSelection:
    """:func:`select_wavelength` for many seeds of one law (on a process pool), with the band and the verdict.

    Parameters
    ----------
    model : SaltationModel or law name
    J : float, optional
        Flux (replaces the model's; required with a name).
    seeds : int or sequence of int
        Number of seeds (0, 1, ...) or the seeds themselves.
    workers : int, optional
        Processes (default: the cores available; 1 runs in this process).
    label : str, optional
        The law's name in the table (default: its name with its parameters).
    band : (float, float), optional
        The exact Eckhaus band if known (default :func:`~saltation.dynamics.exact_band`).
    **kwargs
        Passed to :func:`select_wavelength` (``wavelengths``, ``t_end``, ``noise``, ...).
    """
    from .. import linear as lin

    if isinstance(model, SaltationModel):
        model = model if J is None else model.with_flux(check_positive("J", J))
    else:
        if J is None:
            raise TypeError("J is required when model is given by name")
        model = get_model(model, J)
    seed_list = _seeds(seeds)
    bands = lin.unstable_bands(model)
    if not bands:
        raise ValueError(f"J = {model.J:g} must exceed J_c = {lin.critical_point(model).J_c:.6g}: no ripples exist")
    band = exact_band(model) if band is None else (float(band[0]), float(band[1]))
    runs = _pool_map(_one, [(model, s, kwargs) for s in seed_list], workers)
    return selection_study(
        label or _label(model),
        model,
        runs,
        J=model.J,
        k_fastest=float(bands[0].k_max),
        band=band,
        parameters=kwargs,
        note=f", J = {model.J:.6g}",
    )


def _seeds(seeds: int | Sequence[int]) -> list[int]:
    seed_list = list(range(check_integer("seeds", seeds))) if isinstance(seeds, int) else [int(s) for s in seeds]
    if not seed_list:
        raise ValueError("seeds must not be empty")
    return seed_list


#: The lattice of the selection table: flight length, height gain and creep of the lattice
#: comparison's default (saltation.lattice.DEFAULT_COMPARISON, L0 = n + 1/2 where the split rule
#: converges at second order) and its saltation at FLUX_RATIO times onset.
LATTICE_L0, LATTICE_B, LATTICE_D = 10.5, 2.0, 0.8
LATTICE_FLUX_RATIO = 1.02


@dataclass(frozen=True)
class LatticeCase:
    """The lattice bed of a selection study, in its own units and mapped to the continuum's.

    Attributes
    ----------
    label : str
    parameters : dict
        The lattice's :class:`saltation.lattice.LatticeParameters` as plain values.
    size, steps : int
        Cells of the bed (``wavelengths`` of its fastest mode) and lattice steps (``t_end`` continuum units).
    t_formed_steps : float
        Steps after which the pattern counts as formed.
    J : float
        The continuum flux the lattice maps to (:func:`saltation.lattice.continuum_map`).
    k_fastest : float
        The lattice's fastest-growing wave number in the continuum's units (1/L0).
    amplitude : float
        Initial noise of the lattice (cells).
    """

    label: str
    parameters: dict[str, Any]
    size: int
    steps: int
    t_formed_steps: float
    J: float
    k_fastest: float
    amplitude: float

    def run(self, seed: int) -> SelectionRun:
        """One seed; its crest counts in the continuum's units (length unit = the mean flight length)."""
        from ..lattice import LatticeParameters, continuum_map, run_lattice

        seed = check_integer("seed", seed, minimum=0)
        result = run_lattice(
            self.size,
            **self.parameters,
            steps=self.steps,
            seed=seed,
            amplitude=self.amplitude,
            samples=max(self.steps // 500, 50),
        )
        cmap = continuum_map(LatticeParameters(**self.parameters))
        times = np.asarray(result.times, dtype=float) / cmap.time_unit
        crests = np.nan_to_num(np.asarray(result.crest_count, dtype=float), nan=0.0).astype(int)
        length = self.size / cmap.length_unit
        t_formed = self.t_formed_steps / cmap.time_unit
        verdict = _classify(times, crests, length, t_formed)
        return SelectionRun(
            seed=seed,
            times=times,
            crests=crests,
            length=length,
            k_final=2.0 * math.pi * int(crests[-1]) / length,
            t_formed=t_formed,
            t_last_change=verdict["t_last_change"],
            exponent=verdict["exponent"],
            status=verdict["status"],
            steps=int(result.steps),
            wall_time=float(result.wall_time),
        )

    def band(self) -> tuple[float, float]:
        """The exact Eckhaus band of the continuum NO model at the mapped flux."""
        from ..models import NishimoriOuchi

        return exact_band(NishimoriOuchi(self.J))


def lattice_case(
    *,
    wavelengths: int = DEFAULT_SELECTION_WAVELENGTHS,
    t_end: float = DEFAULT_SELECTION_T_END,
    L0: float = LATTICE_L0,
    b: float = LATTICE_B,
    D: float = LATTICE_D,
    flux_ratio: float = LATTICE_FLUX_RATIO,
    amplitude: float = 0.1,
) -> LatticeCase:
    """The lattice bed of :func:`lattice_selection` (split rule, parallel updates): its size, steps and mapping."""
    from ..lattice import LatticeParameters, continuum_map, lattice_critical_point, lattice_growth_rate

    critical = lattice_critical_point(L0=L0, b=b, D=D)
    q = check_positive("flux_ratio", flux_ratio) * critical.q_c
    p = LatticeParameters(L0=L0, b=b, q=q, D=D, jump="split", update="parallel")
    cmap = continuum_map(p)
    k_cells = np.linspace(1e-3, np.pi, 20001)
    growth = lattice_growth_rate(p, k_cells)
    k_fast_cells = float(k_cells[int(np.argmax(growth))])
    sigma = float(growth.max())
    size = round(check_integer("wavelengths", wavelengths, minimum=4) * 2.0 * math.pi / k_fast_cells)
    steps = math.ceil(check_positive("t_end", t_end) * cmap.time_unit)
    return LatticeCase(
        label=f"lattice split L0={L0:g} b={b:g} D={D:g}",
        parameters=p.to_dict(),
        size=size,
        steps=steps,
        t_formed_steps=min(FORMATION_E_FOLDS / sigma, 0.5 * steps),
        J=float(cmap.J),
        k_fastest=k_fast_cells * cmap.length_unit,
        amplitude=check_positive("amplitude", amplitude),
    )


def _lattice_one(args: tuple[LatticeCase, int]) -> SelectionRun:
    case, seed = args
    return case.run(seed)


def lattice_selection(
    *,
    seeds: int | Sequence[int] = DEFAULT_SEEDS,
    wavelengths: int = DEFAULT_SELECTION_WAVELENGTHS,
    t_end: float = DEFAULT_SELECTION_T_END,
    L0: float = LATTICE_L0,
    b: float = LATTICE_B,
    D: float = LATTICE_D,
    flux_ratio: float = LATTICE_FLUX_RATIO,
    amplitude: float = 0.1,
    workers: int | None = None,
    band: tuple[float, float] | None = None,
) -> WavelengthSelection:
    """The selection study for the lattice model (split rule, parallel updates) in the continuum's units.

    The lattice runs at ``flux_ratio`` times its own onset (:func:`saltation.lattice.lattice_critical_point`);
    its bed holds ``wavelengths`` wavelengths of its fastest-growing mode (exact linear theory of the
    split rule), it runs ``t_end`` continuum time units (``L^2 / D_c`` steps each), and its crest count
    is the lattice's own (upward mean crossings of the smoothed bed). The band is the exact Eckhaus
    band of the continuum NO model at the lattice's mapped flux (:func:`saltation.lattice.continuum_map`).
    """
    case = lattice_case(
        wavelengths=wavelengths, t_end=t_end, L0=L0, b=b, D=D, flux_ratio=flux_ratio, amplitude=amplitude
    )
    runs = _pool_map(_lattice_one, [(case, s) for s in _seeds(seeds)], workers)
    return selection_study(
        case.label,
        None,
        runs,
        J=case.J,
        k_fastest=case.k_fastest,
        band=case.band() if band is None else band,
        parameters={**case.parameters, "size": case.size, "steps": case.steps},
        note=f" at {flux_ratio:g} x onset (mapped J = {case.J:.5g}), {case.size} cells",
    )


#: Flux of the selection table, as a multiple of each law's onset: NO's J = 4.70 (the Eckhaus test's flux).
SELECTION_FLUX_RATIO = 1.021
#: A case whose right-hand side on a probe bed equals an earlier case's to this relative difference takes
#: that case's runs: a general law at zero strength is the NO relation to round-off (tests/test_laws.py),
#: and its seeds would repeat NO's digit for digit. Different laws differ there at O(probe amplitude).
SAME_DYNAMICS_RTOL = 1e-9


def law_spec(model: SaltationModel) -> str:
    """``"name"`` or ``"name:key=value,..."`` with the parameters away from their defaults (exact, by repr):
    :func:`saltation.models.get_model` reads it back."""
    from ..models import law_parameters

    values = model.parameter_values
    specs = law_parameters(model.name) if values else {}
    changed = {k: v for k, v in values.items() if v != specs[k].default}
    return model.name + (":" + ",".join(f"{k}={v!r}" for k, v in changed.items()) if changed else "")


def _probe_rhs(model: SaltationModel) -> np.ndarray:
    """The right-hand side on a fixed smooth bed: 4 periods of k = 4.5 with two sidebands and a harmonic,
    64 modes, slopes below 0.5 (every law's landing and creep are defined there)."""
    c = np.zeros(64, dtype=complex)
    c[3], c[4], c[5], c[8] = 0.01, 0.04, 0.01j, 0.01 - 0.005j
    return np.asarray(model.rhs(c, 4 * 2.0 * math.pi / 4.5))


@dataclass(frozen=True)
class SelectionCase:
    """One row of the selection table: a law at its defaults or at a typical value, at its flux.

    Attributes
    ----------
    label : str
        What the table calls it.
    model : SaltationModel
        The law at ``J = flux_ratio J_c``.
    runs_of : str or None
        The label of an earlier case with the same right-hand side (to :data:`SAME_DYNAMICS_RTOL`),
        whose runs this row takes; None if the case is run itself.
    """

    label: str
    model: SaltationModel
    runs_of: str | None = None

    @property
    def spec(self) -> str:
        """The law with its parameters as one string (:func:`law_spec`)."""
        return law_spec(self.model)


def selection_cases(laws: Sequence[str] | None = None) -> list[tuple[str, SaltationModel]]:
    """``(label, law at J = 1)`` for every registered law (or those named) at its defaults, and at each
    parameter's physically typical value where it declares one."""
    from ..models import LAWS, get_law, law_parameters

    names = list(LAWS) if laws is None else list(laws)
    cases: list[tuple[str, SaltationModel]] = []
    for name in names:
        if name not in LAWS:
            raise ValueError(f"laws must be registered law names ({', '.join(LAWS)}); got {name!r}")
        cases.append((f"{name} (defaults)", get_law(name, 1.0)))
        for key, parameter in law_parameters(name).items():
            if parameter.typical is not None:
                cases.append((f"{name} {key}={parameter.typical:g}", get_law(name, 1.0, **{key: parameter.typical})))
    return cases


def selection_plan(laws: Sequence[str] | None = None, flux_ratio: float = SELECTION_FLUX_RATIO) -> list[SelectionCase]:
    """The cases of :func:`selection_cases` at ``flux_ratio`` times their onsets, each marked with the
    earlier case whose runs it shares, if any (the same right-hand side to round-off)."""
    from .. import linear as lin

    flux_ratio = check_positive("flux_ratio", flux_ratio)
    plan: list[SelectionCase] = []
    probes: list[tuple[SelectionCase, np.ndarray]] = []
    for label, law in selection_cases(laws):
        model = law.with_flux(flux_ratio * lin.critical_point(law).J_c)
        probe = _probe_rhs(law)
        runs_of = None
        for earlier, other in probes:
            if earlier.runs_of is None and np.max(np.abs(probe - other)) <= SAME_DYNAMICS_RTOL * np.max(np.abs(other)):
                runs_of = earlier.label
                break
        case = SelectionCase(label, model, runs_of)
        plan.append(case)
        probes.append((case, probe))
    return plan


def shared_study(case: SelectionCase, study: WavelengthSelection) -> WavelengthSelection:
    """``study`` (of ``case.runs_of``) as the row of ``case``, whose right-hand side is the same to round-off."""
    shared = selection_study(
        case.label,
        case.model,
        study.runs,
        J=study.J,
        k_fastest=study.k_fastest,
        band=study.band,
        parameters=study.parameters,
        note=f" (the runs of {study.label}: the same right-hand side to round-off)",
    )
    return replace(shared, runs_of=study.label)


def selection_table(
    laws: Sequence[str] | None = None,
    *,
    lattice: bool = True,
    flux_ratio: float = SELECTION_FLUX_RATIO,
    seeds: int | Sequence[int] = DEFAULT_SEEDS,
    workers: int | None = None,
    progress: Callable[[WavelengthSelection], None] | None = None,
    **kwargs: Any,
) -> list[WavelengthSelection]:
    """:func:`wavelength_selection` of every case of :func:`selection_plan` and the lattice
    (:func:`lattice_selection`); ``progress(study)`` is called after each.

    A case with the same right-hand side as an earlier one (a general law at zero strength and NO) takes
    that case's runs instead of repeating them, and says so in its message.
    """
    studies: dict[str, WavelengthSelection] = {}
    for case in selection_plan(laws, flux_ratio):
        if case.runs_of is not None:
            study = shared_study(case, studies[case.runs_of])
        else:
            study = wavelength_selection(case.model, seeds=seeds, workers=workers, label=case.label, **kwargs)
        studies[case.label] = study
        if progress is not None:
            progress(study)
    out = list(studies.values())
    if lattice:
        keep = {k: kwargs[k] for k in ("wavelengths", "t_end") if k in kwargs}
        study = lattice_selection(seeds=seeds, workers=workers, **keep)
        out.append(study)
        if progress is not None:
            progress(study)
    return out


TABLE_HEADERS = ("law", "J", "fastest k", "exact band", "final k (mean ± s.d.)", "in band", "verdict")


def table_rows(studies: Sequence[WavelengthSelection]) -> list[list[str]]:
    """The selection table's rows (see :data:`TABLE_HEADERS`): law, J, fastest k, band, final k, verdict."""
    rows = []
    for s in studies:
        row = s.row()
        lo, hi = row["band"]
        band = "none" if not (math.isfinite(lo) and math.isfinite(hi)) else f"[{lo:.4f}, {hi:.4f}]"
        if row["verdict"] == "coarsening":
            verdict = f"coarsening, n = {row['exponent']:.3f}"
        elif row["verdict"] == "frozen":
            verdict = f"frozen ({row['evidence']})"
        else:
            verdict = f"{row['verdict']} at t = {row['t_end']:.0f}"
        rows.append(
            [
                str(row["law"]) + (f" (the runs of {s.runs_of})" if s.runs_of else ""),
                f"{row['J']:.4f}",
                f"{row['k_fastest']:.4f}",
                band,
                f"{row['k_final_mean']:.4f} ± {row['k_final_spread']:.4f}",
                f"{100 * row['in_band']:.0f}%",
                verdict,
            ]
        )
    return rows


def format_table(studies: Sequence[WavelengthSelection]) -> str:
    """The selection table as Markdown (:func:`table_rows`)."""
    lines = ["| " + " | ".join(TABLE_HEADERS) + " |", "|" + "---|" * len(TABLE_HEADERS)]
    lines += ["| " + " | ".join(row) + " |" for row in table_rows(studies)]
    return "\n".join(lines)
