"""Importing DOLFINx, PETSc and MPI for the FEniCSx backend, on first use.

Importing this module imports none of them. :func:`import_dolfinx` imports DOLFINx after MPI (the
order the dolfinx-solver wheels need, docs/fenicsx.md), :func:`available` says whether that works
here, and :func:`petsc`, :func:`mpi_min`, :func:`mpi_max` and :func:`mpi_lor` return petsc4py's
PETSc module and mpi4py's reduction operations for the callers' ``allreduce``.
"""

from __future__ import annotations


def import_dolfinx():
    """Import dolfinx after MPI: the dolfinx-solver wheels load MPICH's libmpi through mpi4py
    (or dolfinx_solver); importing dolfinx first fails with 'libmpi.so.12: cannot open'."""
    try:
        import dolfinx_solver  # noqa: F401  (the PyPI wheels' loader; absent in conda/spack builds)
    except ImportError:
        pass
    from mpi4py import MPI  # noqa: F401
    import dolfinx  # noqa: F401
    import dolfinx.fem.petsc  # noqa: F401
    return dolfinx


def available() -> bool:
    """True when DOLFINx (with petsc4py and mpi4py) can be imported here."""
    try:
        import_dolfinx()
    except (ImportError, OSError):
        return False
    return True


def petsc():
    """petsc4py's PETSc module."""
    from petsc4py import PETSc

    return PETSc


def mpi_min():
    """mpi4py's MPI.MIN."""
    from mpi4py import MPI

    return MPI.MIN


def mpi_max():
    """mpi4py's MPI.MAX."""
    from mpi4py import MPI

    return MPI.MAX


def mpi_lor():
    """mpi4py's MPI.LOR."""
    from mpi4py import MPI

    return MPI.LOR
