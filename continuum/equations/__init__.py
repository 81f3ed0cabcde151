"""The equations of the field levels (docs/design.md section 4), as problems and py-pde PDEs.

Holds: :mod:`~continuum.equations.boundaries` (a scene's walls per axis),
:mod:`~continuum.equations.conduction` (the conduction level's FieldProblem: coefficients, wall
ghost forms and py-pde conditions, from the closures), :mod:`~continuum.equations.conduction_pde`
(its py-pde PDE, numpy and compiled rates), :mod:`~continuum.equations.hydro` (the hydrodynamic
problem and PDE), :mod:`~continuum.equations.units` (the statistics' columns and units).

May import: closures, continuum.errors, continuum.homogeneous, continuum.discretisation, py-pde.
Not the steppers, run loop, scenes or backends.
"""
