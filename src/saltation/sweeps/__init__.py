"""Parameter sweeps: grids of independent runs on a local pool or a Dask cluster.

A :class:`SweepGrid` (models x J x k x options, validated before any work) is
turned into independent tasks (:data:`TASKS`), run by an executor
(:data:`EXECUTORS`: in process, a local process pool, or Dask distributed) and
stored point by point in a resumable Zarr store; the result is one xarray
Dataset with dims ``(model, J, k)``, also written as NetCDF. Work that is not a
grid (:class:`Job`: one call, one stored file per key) runs beside grids
(:class:`GridJob`) on the same executor with :func:`run_tasks`. Beside the 1D tasks, the 2D model
(:data:`PLANFORM_TASK`) and the lattice (:data:`LATTICE_TASK`, :func:`lattice_sweep`,
:func:`compare_with_continuum`) run as tasks of the same engine.

Example
-------
>>> grid = SweepGrid(models=("no", "symmetric"), J=(4.62, 4.7), band_fractions=(0.25, 0.5, 0.75))
>>> result = run_sweep(grid, "out")          # doctest: +SKIP
>>> result.dataset.linear_phase_velocity     # doctest: +SKIP
"""

from .. import _lazy

# The names load on first use (scientific-Python SPEC 1), listed in __init__.pyi.
__getattr__, __dir__, __all__ = _lazy.attach(__name__, __file__)
