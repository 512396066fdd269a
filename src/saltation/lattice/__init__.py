"""The Nishimori–Ouchi lattice model, in 1D and 2D, beside the continuum model.

* :func:`advance` — the pure stepping function (saltation then creep; jump rules
  ``floor``, ``round``, ``split``; ``parallel`` or random-``sequential`` updates),
  compiled with numba (see :mod:`saltation.lattice._kernels` for why);
  :func:`reference_advance` is the same rules as a plain per-site Python loop.
* :func:`lattice_symbol` and friends — the exact linear theory of the parallel
  split rule; :func:`continuum_map` — the J, units and diffusivity of the
  continuum model that a lattice corresponds to [KBH eqs. 1–8, 13–14].
* :func:`run_lattice` — a run with its measurements (structure factor,
  wavelength, drift by cross-correlation, rms, crests, 2D orientation and
  defects) as time series, :class:`LatticeResult` with ``to_dataset()``.
* :func:`comparison_statement`, :func:`comparison_table`, :func:`comparison_figure` — lattice
  onset, wavelength and drift beside linear theory and the travelling ripple at the mapped J,
  from the dataset of :func:`saltation.sweeps.compare_with_continuum` (the lattice as a sweep
  task: :data:`saltation.sweeps.LATTICE_TASK`, :func:`saltation.sweeps.lattice_sweep`).

Conventions: ``h`` is indexed ``[y, x]`` in 2D, the wind blows along +x (the
last axis), velocities are positive downwind.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from ._linear import (
    ContinuumMap,
    LatticeCriticalPoint,
    continuum_map,
    creep_diffusivity,
    creep_only_rms,
    lattice_critical_point,
    lattice_dispersion_continuum_units,
    lattice_frequency,
    lattice_growth_rate,
    lattice_neutral_q,
    lattice_phase_velocity,
    lattice_symbol,
)
from ._measure import (
    Topology,
    coarsening_time,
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
from ._result import DIRECTIONS, LatticeResult, LatticeStatus
from ._run import initial_bed, run_lattice

#: Names from modules that load numba or matplotlib, imported on first use,
#: so that ``import saltation.lattice`` (and every ``saltation`` command) stays quick.
_LAZY = {
    "DEFAULT_COMPARISON": "_compare",
    "QUICK_COMPARISON": "_compare",
    "comparison_figure": "_compare",
    "comparison_options": "_compare",
    "comparison_statement": "_compare",
    "comparison_table": "_compare",
    "travelling_convergence": "_compare",
    "animate_lattice": "_figures",
    "lattice_figure": "_figures",
    "plot_lattice_kymograph": "_figures",
    "plot_lattice_series": "_figures",
    "plot_lattice_top_view": "_figures",
    "save_lattice_animation": "_figures",
    "FILE_KIND": "_io",
    "result_to_dataset": "_io",
    "write_result": "_io",
    "set_threads": "_kernels",
}

if TYPE_CHECKING:
    from ._compare import (
        DEFAULT_COMPARISON,
        QUICK_COMPARISON,
        comparison_figure,
        comparison_options,
        comparison_statement,
        comparison_table,
        travelling_convergence,
    )
    from ._figures import (
        animate_lattice,
        lattice_figure,
        plot_lattice_kymograph,
        plot_lattice_series,
        plot_lattice_top_view,
        save_lattice_animation,
    )
    from ._io import FILE_KIND, result_to_dataset, write_result
    from ._kernels import set_threads


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)


__all__ = [
    "DEFAULT_COMPARISON",
    "DIRECTIONS",
    "QUICK_COMPARISON",
    "FILE_KIND",
    "JUMPS",
    "UPDATES",
    "ContinuumMap",
    "LatticeCriticalPoint",
    "LatticeParameters",
    "LatticeResult",
    "LatticeStatus",
    "Topology",
    "advance",
    "comparison_figure",
    "comparison_statement",
    "comparison_table",
    "comparison_options",
    "travelling_convergence",
    "animate_lattice",
    "lattice_figure",
    "plot_lattice_kymograph",
    "plot_lattice_series",
    "plot_lattice_top_view",
    "save_lattice_animation",
    "set_threads",
    "coarsening_time",
    "continuum_map",
    "creep_diffusivity",
    "creep_only_rms",
    "crest_count",
    "crest_orientation",
    "crest_topology",
    "dominant_wavelength",
    "drift_shift",
    "initial_bed",
    "lattice_critical_point",
    "lattice_dispersion_continuum_units",
    "lattice_frequency",
    "lattice_growth_rate",
    "lattice_neutral_q",
    "lattice_phase_velocity",
    "lattice_symbol",
    "reference_advance",
    "result_to_dataset",
    "rms_height",
    "run_lattice",
    "structure_factor",
    "write_result",
]
