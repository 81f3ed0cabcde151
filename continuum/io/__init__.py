"""Output: files written atomically, CSV and JSON, the ParaView series, figures, provenance.

Holds: :mod:`~continuum.io.files` (output folders, atomic writes, CSV/JSON),
:mod:`~continuum.io.vtk` (VTK frames and the .pvd index through meshio),
:mod:`~continuum.io.plots` (snapshots and cooling figures), :mod:`~continuum.io.provenance`
(versions and the git commit in params.json).

May import: numpy, meshio, matplotlib. No solver, no physics.
"""
