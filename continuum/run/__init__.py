"""The one run loop of every field backend: frames, checkpoints, resume, progress and MPI.

Holds: :mod:`~continuum.run.loop` (FieldRun: frame times, statistics, VTK frames, checkpoints
and resume, driven by a backend's driver), :mod:`~continuum.run.progress` (the progress line),
:mod:`~continuum.run.mpi` (the MPI communicator of a launched run).

May import: continuum.errors, continuum.steppers (traits), continuum.io, py-pde. Not the scenes.
"""
