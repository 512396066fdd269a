"""Dynamics of long beds: local measures, phase slips, the Eckhaus test by simulation, wavelength selection.

* :func:`demodulate`, :func:`local_measures`: the local wave number ``k(x, t)``,
  the amplitude envelope ``A(x, t)`` and the slowly varying mean height of a bed,
  by the analytic signal about its dominant mode; the crest count ``N(t)`` and
  the phase slips (:class:`PhaseSlip`), where a crest is created or annihilated.
* Kymographs: :func:`plot_field`, :func:`plot_crest_count`, :func:`dynamics_figure`.
* :func:`eckhaus_test`: a uniform train at ``k`` plus noise on a long domain:
  whether and when it slips, its sideband growth against Floquet–Bloch
  (:func:`domain_bloch_growth`), its final wave number against the exact band;
  :func:`run_bed` integrates any long bed and samples it.
* :func:`wavelength_selection`, :func:`lattice_selection`: beds from noise over
  many seeds: the final wave numbers against the fastest mode and the exact
  band, the mean wavelength against time, frozen or coarsening (with the exponent).
* :func:`mean_height_modulation`: the mean-height
  modulation of a long train, its early growth against Bloch and the weakly nonlinear rates.
"""

from __future__ import annotations

from ._bed import BedRun, BedStatus, run_bed, spread_ripple
from ._demodulation import (
    DEFAULT_BAND,
    Demodulation,
    crest_count,
    demodulate,
    dominant_index,
    envelope,
    winding_number,
)
from ._eckhaus import (
    DEFAULT_NOISE,
    DEFAULT_T_END,
    DEFAULT_WAVELENGTHS,
    DYNAMICS_CHANGE_TOL,
    EckhausTest,
    EckhausTestStatus,
    domain_bloch_growth,
    dynamics_options,
    eckhaus_memory,
    eckhaus_test,
    exact_band,
    modes_per_wavelength_needed,
    sideband_norms,
)
from ._figures import KYMOGRAPH_FIELDS, dynamics_figure, plot_crest_count, plot_field, plot_slips
from ._lattice_case import LatticeCase, lattice_case, lattice_selection
from ._measures import LocalMeasures, MeasureStatus, local_measures, measure_simulation
from ._modulation import ModulationRun, ModulationState, classify_state, mean_height_modulation
from ._selection_plan import (
    SAME_DYNAMICS_RTOL,
    SELECTION_FLUX_RATIO,
    SelectionCase,
    law_spec,
    selection_cases,
    selection_plan,
    selection_table,
    shared_study,
    wavelength_selection,
)
from ._selection_result import (
    SelectionRun,
    SelectionStatus,
    WavelengthSelection,
    coarsening_exponent,
    selection_study,
)
from ._selection_run import DEFAULT_SEEDS, select_wavelength
from ._selection_table import TABLE_HEADERS, format_table, table_rows
from ._slips import PhaseSlip, find_slips

__all__ = [
    "ModulationRun",
    "ModulationState",
    "classify_state",
    "mean_height_modulation",
    "DEFAULT_SEEDS",
    "SelectionRun",
    "SelectionStatus",
    "WavelengthSelection",
    "SELECTION_FLUX_RATIO",
    "coarsening_exponent",
    "format_table",
    "lattice_selection",
    "select_wavelength",
    "selection_cases",
    "selection_table",
    "wavelength_selection",
    "LatticeCase",
    "SAME_DYNAMICS_RTOL",
    "SelectionCase",
    "TABLE_HEADERS",
    "lattice_case",
    "law_spec",
    "selection_plan",
    "selection_study",
    "shared_study",
    "table_rows",
    "DEFAULT_BAND",
    "DEFAULT_NOISE",
    "DEFAULT_T_END",
    "DEFAULT_WAVELENGTHS",
    "DYNAMICS_CHANGE_TOL",
    "BedRun",
    "BedStatus",
    "EckhausTest",
    "EckhausTestStatus",
    "domain_bloch_growth",
    "dynamics_options",
    "eckhaus_memory",
    "eckhaus_test",
    "envelope",
    "exact_band",
    "modes_per_wavelength_needed",
    "run_bed",
    "sideband_norms",
    "spread_ripple",
    "KYMOGRAPH_FIELDS",
    "Demodulation",
    "LocalMeasures",
    "MeasureStatus",
    "PhaseSlip",
    "crest_count",
    "demodulate",
    "dominant_index",
    "dynamics_figure",
    "find_slips",
    "local_measures",
    "measure_simulation",
    "plot_crest_count",
    "plot_field",
    "plot_slips",
    "winding_number",
]
