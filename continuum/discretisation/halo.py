"""The MPI halo exchange of the conduction level's ghost-padded arrays (compiled, numba-mpi).

No physics: it copies the outermost valid layers of a ghost-padded array to the neighbouring
ranks' ghost layers, axis by axis.
"""

from __future__ import annotations

import numba as nb

# -- MPI halo exchange ---------------------------------------------------------------------
# py-pde 0.59's own exchange (numba_mpi backend) makes every rank first send both faces with a
# blocking MPI_Send and only then receive: that relies on MPI buffering the message, and hangs
# (busy-waiting, no error) once a face exceeds the MPI library's eager limit, e.g. Open MPI's
# shared-memory 4096 bytes: a 2-rank run of a 512^2 grid never finished a step. This one pairs
# each send with its receive (MPI_Sendrecv, a shift along each axis), which cannot deadlock.
_HALO_TAG = 32000  # + 2 axis + direction; below MPI's guaranteed tag bound (32767), apart from py-pde's


@nb.njit
def _no_halo(full):
    pass


def _face_view(ndim, axis):
    """Compiled ``(full, i) -> the cells of layer i along axis`` (ghost layers of other axes excluded)."""
    if ndim == 1:
        return nb.njit(lambda f, i: f[i:i + 1])
    if ndim == 2:
        return nb.njit(lambda f, i: f[i, 1:-1]) if axis == 0 else nb.njit(lambda f, i: f[1:-1, i])
    return (nb.njit(lambda f, i: f[i, 1:-1, 1:-1]), nb.njit(lambda f, i: f[1:-1, i, 1:-1]),
            nb.njit(lambda f, i: f[1:-1, 1:-1, i]))[axis]


def _make_shift(face, send_i, recv_i, dest, source, tag):
    """Send layer send_i to rank dest and receive layer recv_i from rank source (None: no partner)."""
    import numba_mpi

    if dest is not None and source is not None:
        def shift(full):
            status = numba_mpi.sendrecv(face(full, send_i), dest, face(full, recv_i), source, tag, tag)
            assert status == 0
    elif dest is not None:
        def shift(full):
            status = numba_mpi.send(face(full, send_i), dest, tag)
            assert status == 0
    elif source is not None:
        def shift(full):
            status = numba_mpi.recv(face(full, recv_i), source, tag)
            assert status == 0
    else:
        return None
    return nb.njit(shift)


def make_halo_exchange(grid):
    """Compiled ``halo(full)``: ghost cells on faces shared with other MPI ranks; a no-op without MPI.

    Along each axis in turn, every rank sends its last valid layer up and fills its lower
    ghost layer from below, then the reverse; walls are left to the boundary conditions.
    """
    mesh = getattr(grid, "_mesh", None)
    if mesh is None or len(mesh) == 1:
        return _no_halo
    n = grid.num_axes
    shifts = []
    for axis in range(n):
        lo, hi = mesh.get_neighbor(axis, upper=False), mesh.get_neighbor(axis, upper=True)
        m = grid._shape_full[axis]
        face = _face_view(n, axis)
        shifts.append(_make_shift(face, m - 2, 0, hi, lo, _HALO_TAG + 2 * axis))  # upwards
        shifts.append(_make_shift(face, 1, m - 1, lo, hi, _HALO_TAG + 2 * axis + 1))  # downwards
    halo = _no_halo
    for shift in shifts:
        if shift is not None:
            halo = _chain(halo, shift)
    return halo


def _chain(first, then):
    @nb.njit
    def both(full):
        first(full)
        then(full)
    return both
