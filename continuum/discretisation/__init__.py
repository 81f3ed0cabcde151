"""Compiled spatial discretisation: stencils, hydrodynamic kernels, halo exchanges, float bits.

Holds: :mod:`~continuum.discretisation.stencils` (ghost cells and the conservative conduction
flux), :mod:`~continuum.discretisation.hydro_kernels` (the hydrodynamic level's finite volumes),
:mod:`~continuum.discretisation.hydro_cells` (its per-cell passes, compiled per literal dimension),
:mod:`~continuum.discretisation.mesh_kernels` (the same on unstructured simplex meshes),
:mod:`~continuum.discretisation.hydro_mpi` and :mod:`~continuum.discretisation.halo` (MPI halo
exchanges), :mod:`~continuum.discretisation.floatbits` (bit-pattern reductions and the compile
flags of the vectorised kernels), :mod:`~continuum.discretisation.rkl2` (the RKL2 coefficients of
the super-time-stepped diffusion, shared by both field levels).

May import: closures (kernels and records), numba, numpy. Nothing else of continuum.
"""
