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

from .. import _lazy

# The names load on first use (scientific-Python SPEC 1), listed in __init__.pyi.
__getattr__, __dir__, __all__ = _lazy.attach(__name__, __file__)
