"""Numerics of granular-cooling: the solvers and their infrastructure, one room per concept.

Rooms (docs/design.md section 5 has the import rules as a diagram):

- :mod:`continuum.homogeneous`: the homogeneous levels (Haff's closed form, the cooling ODE);
- :mod:`continuum.equations`: what is integrated at each field level (the conduction and the
  hydrodynamic problems and their py-pde PDEs, the walls per axis);
- :mod:`continuum.discretisation`: compiled spatial kernels (stencils, hydrodynamic fluxes, halo
  exchanges, float bit tricks);
- :mod:`continuum.steppers`: the time steppers, peers in one registry with declared traits;
- :mod:`continuum.backends`: where a scene is discretised (py-pde grids, FEniCSx meshes), behind
  one protocol;
- :mod:`continuum.run`: the one run loop (frames, checkpoints, resume, progress, MPI);
- :mod:`continuum.scene`: the Scene declaration, its validation, the level policy, running it;
- :mod:`continuum.io`: files written atomically, VTK, plots, provenance;
- :mod:`continuum.dsmc`: the particle simulation (the package's own particle truth);
- :mod:`continuum.fit`: calibration of collision parameters from a measured cooling curve;
- :mod:`continuum.errors`: the errors every room raises.

No physics formula lives here: rates, coefficients and sink steps come from :mod:`closures`.
Compiled kernels are cached through :func:`closures._compile.kernel` (a cache keyed by every
source of the package).
"""
