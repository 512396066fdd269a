# The public names of ``saltation.dynamics``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._bed import BedRun, run_bed
from ._bed import spread_ripple as spread_ripple

# Not public (out of __all__); still importable from here while code beside the package moves on.
from ._demodulation import DEFAULT_BAND as DEFAULT_BAND
from ._demodulation import Demodulation, crest_count, demodulate, envelope, winding_number
from ._demodulation import dominant_index as dominant_index
from ._eckhaus import DEFAULT_NOISE as DEFAULT_NOISE
from ._eckhaus import DEFAULT_T_END as DEFAULT_T_END
from ._eckhaus import DEFAULT_WAVELENGTHS as DEFAULT_WAVELENGTHS
from ._eckhaus import DYNAMICS_CHANGE_TOL as DYNAMICS_CHANGE_TOL
from ._eckhaus import EckhausTest, eckhaus_test, exact_band
from ._eckhaus import domain_bloch_growth as domain_bloch_growth
from ._eckhaus import dynamics_options as dynamics_options
from ._eckhaus import eckhaus_memory as eckhaus_memory
from ._eckhaus import modes_per_wavelength_needed as modes_per_wavelength_needed
from ._eckhaus import sideband_norms as sideband_norms
from ._figures import KYMOGRAPH_FIELDS as KYMOGRAPH_FIELDS
from ._figures import dynamics_figure, plot_crest_count, plot_field, plot_slips
from ._lattice_case import LatticeCase as LatticeCase
from ._lattice_case import lattice_case as lattice_case
from ._lattice_case import lattice_selection
from ._measures import LocalMeasures, local_measures, measure_simulation
from ._modulation import ModulationRun, classify_state, mean_height_modulation
from ._selection_plan import SAME_DYNAMICS_RTOL as SAME_DYNAMICS_RTOL
from ._selection_plan import SELECTION_FLUX_RATIO as SELECTION_FLUX_RATIO
from ._selection_plan import SelectionCase as SelectionCase
from ._selection_plan import law_spec as law_spec
from ._selection_plan import selection_cases as selection_cases
from ._selection_plan import selection_plan as selection_plan
from ._selection_plan import selection_table, wavelength_selection
from ._selection_plan import shared_study as shared_study
from ._selection_result import SelectionRun, WavelengthSelection, coarsening_exponent
from ._selection_result import selection_study as selection_study
from ._selection_run import DEFAULT_SEEDS as DEFAULT_SEEDS
from ._selection_run import select_wavelength
from ._selection_table import TABLE_HEADERS as TABLE_HEADERS
from ._selection_table import format_table as format_table
from ._selection_table import table_rows as table_rows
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
