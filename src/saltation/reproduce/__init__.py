"""The paper's numerical study in one call: tasks, a resumable store, figures and report [KBH Sec. V].

:func:`reproduce` computes the tasks of every section of :data:`SECTIONS` into a
resumable store (``out/sweeps``) on a local pool or a Dask cluster, then renders
the report from the store: both saltation relations at the paper's fluxes with
wave numbers spanning each unstable band (time integration to steady state from
a sinusoid, cross-checked against the travelling-ripple solver), the weakly
nonlinear expansions, Figures 2–6 and the J–k stability diagram, the 2D model,
the laws' drift in physical units and the lattice model, in a Markdown and an
HTML report that sets the paper's printed values (:func:`printed_values`,
package data) beside the program's. ``saltation reproduce`` is its command line.
The report's building blocks (sections, documents, number formats) are in
:mod:`saltation.report`.
"""

from .. import _lazy

# The names load on first use (scientific-Python SPEC 1), listed in __init__.pyi.
__getattr__, __dir__, __all__ = _lazy.attach(__name__, __file__)
