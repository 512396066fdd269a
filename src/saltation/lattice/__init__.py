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

from .. import _lazy

# The names load on first use (scientific-Python SPEC 1), listed in __init__.pyi.
__getattr__, __dir__, __all__ = _lazy.attach(__name__, __file__)
