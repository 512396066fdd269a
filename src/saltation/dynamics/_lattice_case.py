"""The lattice bed of a selection study: the lattice model (split rule) in its own units, mapped to the
continuum's (:func:`saltation.lattice.continuum_map`), over many seeds (:func:`lattice_selection`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._validation import check_integer, check_positive
from ._eckhaus import exact_band
from ._selection_pool import check_seeds, pool_map
from ._selection_result import SelectionRun, WavelengthSelection, selection_study
from ._selection_run import (
    DEFAULT_SEEDS,
    DEFAULT_SELECTION_T_END,
    DEFAULT_SELECTION_WAVELENGTHS,
    FORMATION_E_FOLDS,
    classify,
)

__all__ = ["LATTICE_FLUX_RATIO", "LatticeCase", "lattice_case", "lattice_selection"]

#: The lattice of the selection table: flight length, height gain and creep of the lattice
#: comparison's default (DEFAULT_COMPARISON, L0 = n + 1/2 where the split rule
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
        verdict = classify(times, crests, length, t_formed)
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
    runs = pool_map(_lattice_one, [(case, s) for s in check_seeds(seeds)], workers)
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
