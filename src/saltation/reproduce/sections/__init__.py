"""The sections of the reproduction report, one module per section.

Each module holds its section's tasks (jobs and grids of :mod:`saltation.sweeps`) and its
renderer (a :class:`saltation.report.Section`): :mod:`.paper` (the paper's numerical study,
with its tasks, analysis and tables in helper modules beside it), :mod:`.planform` (the 2D model),
:mod:`.field` (drift in physical units), :mod:`.lattice` (the lattice model beside the
continuum) and :mod:`.dynamics` (long beds: slips, selection, the mean-height mode).
The science packages they call export functions and results only.
"""
