# The public names of ``saltation.lattice``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

# Not public (out of __all__); still importable from here while code beside the package moves on.
from ._compare import DEFAULT_COMPARISON as DEFAULT_COMPARISON
from ._compare import QUICK_COMPARISON as QUICK_COMPARISON
from ._compare import comparison_figure, comparison_statement, comparison_table
from ._compare import comparison_options as comparison_options
from ._compare import travelling_convergence as travelling_convergence
from ._figures import animate_lattice, lattice_figure
from ._figures import plot_lattice_kymograph as plot_lattice_kymograph
from ._figures import plot_lattice_series as plot_lattice_series
from ._figures import plot_lattice_top_view as plot_lattice_top_view
from ._figures import save_lattice_animation as save_lattice_animation
from ._io import FILE_KIND as FILE_KIND
from ._io import result_to_dataset as result_to_dataset
from ._io import write_result
from ._kernels import set_threads
from ._linear import (
    ContinuumMap,
    LatticeCriticalPoint,
    continuum_map,
    lattice_critical_point,
    lattice_frequency,
    lattice_growth_rate,
    lattice_phase_velocity,
    lattice_symbol,
)
from ._linear import creep_diffusivity as creep_diffusivity
from ._linear import creep_only_rms as creep_only_rms
from ._linear import lattice_dispersion_continuum_units as lattice_dispersion_continuum_units
from ._linear import lattice_neutral_q as lattice_neutral_q
from ._measure import Topology as Topology
from ._measure import coarsening_time as coarsening_time
from ._measure import (
    crest_count,
    crest_orientation,
    crest_topology,
    dominant_wavelength,
    drift_shift,
    rms_height,
    structure_factor,
)
from ._model import JUMPS, UPDATES, LatticeParameters, advance
from ._reference import reference_advance
from ._result import DIRECTIONS as DIRECTIONS
from ._result import LatticeResult
from ._run import initial_bed as initial_bed
from ._run import run_lattice

__all__ = [
    "advance",
    "reference_advance",
    "run_lattice",
    "LatticeParameters",
    "LatticeResult",
    "JUMPS",
    "UPDATES",
    "lattice_symbol",
    "lattice_growth_rate",
    "lattice_frequency",
    "lattice_phase_velocity",
    "lattice_critical_point",
    "LatticeCriticalPoint",
    "continuum_map",
    "ContinuumMap",
    "structure_factor",
    "dominant_wavelength",
    "drift_shift",
    "rms_height",
    "crest_count",
    "crest_topology",
    "crest_orientation",
    "lattice_figure",
    "animate_lattice",
    "comparison_statement",
    "comparison_table",
    "comparison_figure",
    "write_result",
    "set_threads",
]
