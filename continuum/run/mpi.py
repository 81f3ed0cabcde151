"""MPI for the run loop: whether this process is one of several ranks, and doing a thing on the
main rank only (an exception there is raised on every rank, so that none waits forever)."""

from __future__ import annotations

import os


# Set by mpirun/mpiexec/srun (Open MPI, MPICH/Intel MPI, PMIx): only then is MPI initialised.
_MPI_LAUNCH_ENV = ("OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMI_RANK", "PMIX_RANK", "MPI_LOCALNRANKS")


def mpi_comm():
    """``MPI.COMM_WORLD`` if this process is one of several started by an MPI launcher, else None.

    A serial run never imports mpi4py. A launch with several processes but no working
    mpi4py raises, instead of letting every process run (and write) the whole problem.
    """
    if not any(v in os.environ for v in _MPI_LAUNCH_ENV):
        return None
    from pde.tools import mpi

    launched = int(os.environ.get("OMPI_COMM_WORLD_SIZE") or os.environ.get("PMI_SIZE") or 0)
    if mpi.size == 1 and launched > 1:
        raise RuntimeError(f"started by an MPI launcher with {launched} processes, but mpi4py is not "
                           "installed or not built for this MPI: pip install mpi4py numba-mpi")
    if mpi.size == 1:
        return None
    from mpi4py import MPI

    return MPI.COMM_WORLD


def on_main(comm, fn):
    """``fn()`` on the main rank only; an exception there is raised on every rank (none waits forever).

    Returns fn's value on the main rank, None on the others.
    """
    if comm is None:
        return fn()
    value, err = None, None
    if comm.rank == 0:
        try:
            value = fn()
        except Exception as exc:  # noqa: BLE001  re-raised below on every rank
            err = exc
    err = comm.bcast(err, root=0)
    if err is not None:
        raise err
    return value
