"""The selection table's plan: the cases of every registered law, and the studies that run them.

:func:`wavelength_selection` runs the seeds of one law on a process pool and
:func:`selection_table` the cases of :func:`selection_plan` (every registered
law at its defaults and at its typical values); a case whose right-hand side
is an earlier case's to round-off takes that case's runs (:func:`shared_study`).
The lattice's row is :func:`~saltation.dynamics.lattice_selection`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from .._validation import check_positive
from ..models import SaltationModel, get_model
from ._eckhaus import exact_band
from ._lattice_case import lattice_selection
from ._selection_pool import check_seeds, pool_map
from ._selection_result import SelectionRun, WavelengthSelection, selection_study
from ._selection_run import DEFAULT_SEEDS, select_wavelength

__all__ = [
    "SAME_DYNAMICS_RTOL",
    "SELECTION_FLUX_RATIO",
    "SelectionCase",
    "law_spec",
    "selection_cases",
    "selection_plan",
    "selection_table",
    "shared_study",
    "wavelength_selection",
]


def _one(args: tuple[SaltationModel, int, dict[str, Any]]) -> SelectionRun:
    model, seed, kwargs = args
    return select_wavelength(model, seed=seed, **kwargs)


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
    seed_list = check_seeds(seeds)
    bands = lin.unstable_bands(model)
    if not bands:
        raise ValueError(f"J = {model.J:g} must exceed J_c = {lin.critical_point(model).J_c:.6g}: no ripples exist")
    band = exact_band(model) if band is None else (float(band[0]), float(band[1]))
    runs = pool_map(_one, [(model, s, kwargs) for s in seed_list], workers)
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
