"""The FEniCSx (DOLFINx 0.11) backend: both field levels on unstructured meshes.

Its modules:
    runtime     importing DOLFINx after MPI (import_dolfinx), available(), PETSc and MPI reductions
    domain      Domain (a mesh with tagged walls), box_domain, and wall_condition (a wall's condition
                as a weak-form term)
    conduction  FenicsxConduction (forms, Newton, BDF1/BDF2, adaptive steps), FenicsxResult,
                FenicsxFailure, SCHEMES, DEFAULT_ACCURACY
    output      the array names (THETA_T_NAME, THETA_R_NAME, PHI_NAME), VTKFrames and meshio_cells
    meshes      gmsh meshes: the round cell (disk) and the cylinder
    interrupt   Ctrl-C during a PETSc solve: deferred, the solve ended cleanly, KeyboardInterrupt after it
    geometry    FVGeometry: a simplex mesh's cells, faces and walls as flat arrays (fv_geometry)
    hydro       FenicsxHydro: the hydrodynamic level's cell-centred finite volumes on a Domain
    hydro_run   the hydrodynamic level's equation view and driver for the run loop
    bridge      the glue between a Scene, the solvers and the run loop (continuum.run)
This package exports the names its users need (listed in ``__all__``).

It may import closures, continuum.errors, continuum.equations, continuum.discretisation,
continuum.homogeneous, continuum.io and continuum.run; DOLFINx, PETSc and gmsh only lazily, inside functions. Importing
it does not import DOLFINx: :func:`available` says whether it can be imported, and everything
else imports it on first use.
"""

from continuum.backends.fenicsx.conduction import (DEFAULT_ACCURACY, SCHEMES, FenicsxConduction, FenicsxFailure,
                                                   FenicsxResult)
from continuum.backends.fenicsx.domain import Domain, box_domain, wall_condition
from continuum.backends.fenicsx.output import PHI_NAME, THETA_R_NAME, THETA_T_NAME, VTKFrames, meshio_cells
from continuum.backends.fenicsx.runtime import available, import_dolfinx

__all__ = ["available", "import_dolfinx", "Domain", "box_domain", "wall_condition", "FenicsxConduction",
           "FenicsxFailure", "FenicsxResult", "VTKFrames", "meshio_cells", "THETA_T_NAME", "THETA_R_NAME",
           "PHI_NAME", "SCHEMES", "DEFAULT_ACCURACY"]
