"""Backends: where a scene is discretised and advanced (py-pde grids, FEniCSx meshes).

Holds: :mod:`~continuum.backends.base` (the Backend protocol and the registry by name),
:mod:`~continuum.backends.pypde` (py-pde grids: every level, the package's and py-pde's
steppers), :mod:`~continuum.backends.fenicsx` (DOLFINx meshes: the conduction and hydrodynamic levels).

May import: closures, continuum.errors, continuum.equations, continuum.discretisation, continuum.steppers, continuum.run,
continuum.io, continuum.homogeneous. Not continuum.scene (a backend gets the scene as an argument).
"""
