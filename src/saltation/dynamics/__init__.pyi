# The public names of ``saltation.dynamics``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._bed import BedRun, run_bed
from ._demodulation import Demodulation, crest_count, demodulate, envelope, winding_number
from ._eckhaus import EckhausTest, eckhaus_test, exact_band
from ._figures import dynamics_figure, plot_crest_count, plot_field, plot_slips
from ._lattice_case import lattice_selection
from ._measures import LocalMeasures, local_measures, measure_simulation
from ._modulation import ModulationRun, classify_state, mean_height_modulation
from ._selection_plan import selection_table, wavelength_selection
from ._selection_result import SelectionRun, WavelengthSelection, coarsening_exponent
from ._selection_run import select_wavelength
from ._slips import PhaseSlip, find_slips

__all__ = [
    "run_bed",
    "BedRun",
    "eckhaus_test",
    "EckhausTest",
    "select_wavelength",
    "SelectionRun",
    "WavelengthSelection",
    "wavelength_selection",
    "selection_table",
    "lattice_selection",
    "coarsening_exponent",
    "ModulationRun",
    "classify_state",
    "mean_height_modulation",
    "LocalMeasures",
    "local_measures",
    "Demodulation",
    "demodulate",
    "envelope",
    "PhaseSlip",
    "find_slips",
    "crest_count",
    "winding_number",
    "dynamics_figure",
    "plot_crest_count",
    "plot_field",
    "plot_slips",
    "measure_simulation",
    "exact_band",
]
