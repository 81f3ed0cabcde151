"""The hydrodynamic rate on one MPI rank's part of the grid (py-pde's ``explicit_mpi`` solver).

py-pde cuts the grid into subgrids and asks the PDE for a compiled rate on each
(``make_evolution_rate``). The rate of continuum.discretisation.hydro_kernels needs two ghost layers of the
primitive variables: on a side that another rank owns they come from that rank (a halo exchange
of both layers, MPI_Sendrecv, which cannot deadlock); on the domain's own sides from the walls or
the periodic wrap, exactly as in the serial rate. Axes are filled in order, each over the full
extent of the axes before it, so corner ghosts (used by the viscous stress's cross derivatives)
come out as in the serial fill and the ranks' results equal the serial ones.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from closures._compile import kernel

from continuum.discretisation import hydro_kernels as hk

_TAG = 32100  # + 2 axis + direction (py-pde's own tags and the conduction halo use others)


@kernel
def pack_layers(W, axis, first, buf):
    """buf = W's two layers first, first+1 along ``axis`` (all variables, full other extents)."""
    s = W.shape
    idx = 0
    for v in range(s[0]):
        for layer in range(2):
            for i in range(s[1] if axis != 0 else 1):
                for j in range(s[2] if axis != 1 else 1):
                    for k in range(s[3] if axis != 2 else 1):
                        if axis == 0:
                            buf[idx] = W[v, first + layer, j, k]
                        elif axis == 1:
                            buf[idx] = W[v, i, first + layer, k]
                        else:
                            buf[idx] = W[v, i, j, first + layer]
                        idx += 1


@kernel
def unpack_layers(W, axis, first, buf):
    s = W.shape
    idx = 0
    for v in range(s[0]):
        for layer in range(2):
            for i in range(s[1] if axis != 0 else 1):
                for j in range(s[2] if axis != 1 else 1):
                    for k in range(s[3] if axis != 2 else 1):
                        if axis == 0:
                            W[v, first + layer, j, k] = buf[idx]
                        elif axis == 1:
                            W[v, i, first + layer, k] = buf[idx]
                        else:
                            W[v, i, j, first + layer] = buf[idx]
                        idx += 1


def _make_exchange(axis, g, n, lower, upper, size):
    """Compiled exchange of both ghost layers of ``axis`` with the neighbouring ranks (None: no
    neighbour on that side): the first interior layers go down, the last go up."""
    import numba_mpi

    g_a, n_a = int(g[axis]), int(n[axis])
    send_up, recv_lo = g_a + n_a - 2, 0
    send_lo, recv_up = g_a, g_a + n_a
    up = -1 if upper is None else int(upper)
    lo = -1 if lower is None else int(lower)
    tag_up, tag_down = _TAG + 2 * axis, _TAG + 2 * axis + 1

    @nb.njit
    def exchange(W):
        out = np.empty(size)
        inp = np.empty(size)
        # upwards: send my last interior layers to `up`, receive my lower ghosts from `lo`
        if up >= 0:
            pack_layers(W, axis, send_up, out)
        if up >= 0 and lo >= 0:
            assert numba_mpi.sendrecv(out, up, inp, lo, tag_up, tag_up) == 0
        elif up >= 0:
            assert numba_mpi.send(out, up, tag_up) == 0
        elif lo >= 0:
            assert numba_mpi.recv(inp, lo, tag_up) == 0
        if lo >= 0:
            unpack_layers(W, axis, recv_lo, inp)
        # downwards: send my first interior layers to `lo`, receive my upper ghosts from `up`
        if lo >= 0:
            pack_layers(W, axis, send_lo, out)
        if up >= 0 and lo >= 0:
            assert numba_mpi.sendrecv(out, lo, inp, up, tag_down, tag_down) == 0
        elif lo >= 0:
            assert numba_mpi.send(out, lo, tag_down) == 0
        elif up >= 0:
            assert numba_mpi.recv(inp, up, tag_down) == 0
        if up >= 0:
            unpack_layers(W, axis, recv_up, inp)
    return exchange


@nb.njit
def _no_exchange(W):
    pass


def subgrid_halo(problem, grid):
    """(n, flags, exchanges) of ``grid`` (the whole grid, or one MPI rank's subgrid, its ``_mesh``) of
    ``problem`` (continuum.equations.hydro.HydroProblem): its cells per axis (3, int64), per axis
    (periodic wrap, fill the lower side, fill the upper side) for fill_axis (the domain's own
    sides), and per axis the compiled exchange of the ghost layers of W with the neighbouring
    ranks (a no-op where the axis is not cut)."""
    pr = problem
    nd = pr.nd
    mesh = getattr(grid, "_mesh", None)
    n = np.array(list(grid.shape) + [1] * (3 - nd), dtype=np.int64)
    shape_pad = (pr.nvar,) + tuple(int(a + 2 * b) for a, b in zip(n, pr.g))
    nw = nd + 3
    exchanges = []
    flags = []
    for axis in range(3):
        if axis >= nd:
            flags.append((False, False, False))
            exchanges.append(_no_exchange)
            continue
        lower = upper = None
        if mesh is not None and len(mesh) > 1:
            lower, upper = mesh.get_neighbor(axis, upper=False), mesh.get_neighbor(axis, upper=True)
        cut = lower is not None or upper is not None
        periodic = bool(pr.periodic[axis]) and not cut
        flags.append((periodic, lower is None, upper is None))
        size = nw * 2 * int(np.prod([shape_pad[1 + b] for b in range(3) if b != axis]))
        exchanges.append(_make_exchange(axis, pr.g, n, lower, upper, size) if cut else _no_exchange)
    return n, tuple(flags), tuple(exchanges)


def wall_faces(problem, flags) -> int:
    """hydro_kernels.wall_mask of a (sub)grid with subgrid_halo's ``flags``: its sides filled from
    the walls are its wall faces (not a periodic wrap, not another rank's cells)."""
    periodic = np.array([f[0] for f in flags], dtype=np.bool_)
    lo = np.array([f[1] for f in flags], dtype=np.bool_)
    hi = np.array([f[2] for f in flags], dtype=np.bool_)
    return int(hk.wall_mask(problem.g, periodic, lo, hi, problem.wall_args))


def make_rate(problem, state):
    """A numba function (state_data, t) -> rate of ``problem`` (continuum.equations.hydro.HydroProblem) on
    ``state``'s grid: the whole grid, or one MPI rank's subgrid (its ``_mesh``)."""
    pr = problem
    grid = state.grid
    nd = pr.nd
    n, flags, exchanges = subgrid_halo(pr, grid)
    faces = wall_faces(pr, flags)
    density_heat = pr.transport.has_density_heat
    g = pr.g.copy()
    h = pr.h.copy()
    shape_pad = (pr.nvar,) + tuple(int(a + 2 * b) for a, b in zip(n, g))
    nw = nd + 3
    (p0, lo0, hi0), (p1, lo1, hi1), (p2, lo2, hi2) = flags
    ex0, ex1, ex2 = exchanges
    ncomp, rot, n_dof, rho = pr.ncomp, pr.rot, float(pr.n_dof), pr.rho
    transport, sink, walls = pr.transport_args, pr.sink, pr.wall_args
    n0_, n1_, n2_ = int(n[0]), int(n[1]), int(n[2])
    nv = pr.nvar
    out_shape = tuple(grid.shape)

    def rate(state_data, t=0.0):  # compiled by py-pde's backend (its freevars become constants)
        data = np.ascontiguousarray(state_data).reshape((nv, n0_, n1_, n2_))
        U = np.zeros(shape_pad)
        hk.pad_into(data, U, g, n)
        W = np.zeros((nw,) + shape_pad[1:])
        C = np.zeros((hk.NCOEF,) + shape_pad[1:])
        dU = np.zeros(shape_pad)
        hk.primitives(U, W, nd, ncomp, rot, g, n)
        if nd > 0:
            hk.fill_axis(W, 0, nd, g, n, p0, h, rho, walls, lo0, hi0)
            ex0(W)
        if nd > 1:
            hk.fill_axis(W, 1, nd, g, n, p1, h, rho, walls, lo1, hi1)
            ex1(W)
        if nd > 2:
            hk.fill_axis(W, 2, nd, g, n, p2, h, rho, walls, lo2, hi2)
            ex2(W)
        hk.cell_coefficients(W, C, nd, ncomp, rho, transport, h, g, n)
        hk.rhs(W, C, dU, nd, ncomp, rot, n_dof, h, g, n, hk.BOTH, faces, density_heat, rho, np.empty(nw), np.empty(nw), np.empty(nv),
               np.empty(nv), np.empty(nv))
        hk.add_sink_rates(U, dU, nd, ncomp, rot, rho, sink, g, n)
        out = np.empty((nv, n0_, n1_, n2_))
        hk.unpad(dU, out, g, n)
        return out.reshape((nv,) + out_shape)

    return rate
