# The public names of ``saltation.lattice``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._compare import comparison_figure, comparison_statement, comparison_table
from ._figures import animate_lattice, lattice_figure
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
from ._result import LatticeResult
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
