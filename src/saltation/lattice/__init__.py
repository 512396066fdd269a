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
* :func:`compare_with_continuum` — lattice onset, wavelength and drift beside
  linear theory and the travelling ripple at the mapped J.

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

#: Names from modules that load numba, matplotlib or the sweep engine, imported on first use,
#: so that ``import saltation.lattice`` (and every ``saltation`` command) stays quick.
_LAZY = {
    "DEFAULT_COMPARISON": "_compare",
    "QUICK_COMPARISON": "_compare",
    "compare_with_continuum": "_compare",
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
    "LATTICE_SECTION": "_report",
    "lattice_report_data": "_report",
    "lattice_tasks": "_report",
    "render_lattice": "_report",
    "write_lattice_section": "_report",
    "lattice_dataset": "_sweep",
    "lattice_grid": "_sweep",
    "LATTICE_KEYS": "_sweep",
    "LATTICE_TASK": "_sweep",
    "lattice_sweep": "_sweep",
    "lattice_task": "_sweep",
}

if TYPE_CHECKING:
    from ._compare import (
        DEFAULT_COMPARISON,
        QUICK_COMPARISON,
        compare_with_continuum,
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
    from ._report import LATTICE_SECTION, lattice_report_data, lattice_tasks, render_lattice, write_lattice_section
    from ._sweep import LATTICE_KEYS, LATTICE_TASK, lattice_dataset, lattice_grid, lattice_sweep, lattice_task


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
    "LATTICE_KEYS",
    "LATTICE_TASK",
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
    "compare_with_continuum",
    "comparison_figure",
    "comparison_statement",
    "comparison_table",
    "LATTICE_SECTION",
    "comparison_options",
    "lattice_dataset",
    "lattice_grid",
    "lattice_report_data",
    "lattice_sweep",
    "lattice_tasks",
    "render_lattice",
    "write_lattice_section",
    "travelling_convergence",
    "lattice_task",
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
