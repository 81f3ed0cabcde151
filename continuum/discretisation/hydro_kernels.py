"""Compiled numerics of the hydrodynamic level (docs/design.md section 4, level 3): no formula here.

Conservative finite volumes on a Cartesian grid for
    U = (m, m u_1 .. m u_d, E, R),   m = rho phi,   E = m |u|^2/2 + (N/2) m Theta_T,   R = (N_r/2) m Theta_R
(d active axes of the grid, N translational degrees of freedom of the particles, R only for a
rotating model). Arrays are 3D for every grid: a 1D or 2D grid has extent 1 and no ghost layers
along the missing axes; active axes carry two ghost layers.

One step (Strang splitting):
    sink(dt/2) -> SSP-RK2 (Heun) of the transport operator L -> sink(dt/2)
* sink: per cell the second-order positive local step of Theta_T and Theta_R at frozen m and u
  (closures.kernels.local_sink_step: Haff's exact step with the midpoint sink coefficient, the
  exact linear spin relaxation); the energy removed is accumulated (the budget of the evolved
  energies closes to round-off; Model I's implied rotational energy q lam Theta_T, which the
  statistics' energy includes, follows Theta_T and is outside this budget).
* L(U) = -div F_hyperbolic + div F_viscous: primitive variables (m, u, Theta_T, Theta_R) and the
  closures' p_hat, c^2/Theta reconstructed per axis with the MC limiter (face values stay between
  the neighbouring cell values, so m and Theta at faces are positive), HLL flux with Davis wave
  speeds u_n -+ c; viscous stress and heat flux centred (face gradients; tangential derivatives
  averaged over the two cells), kappa grad Theta as kappa_hat grad psi with the conductivity's
  flux potential psi (as the conduction level). At a wall face (wall_mask) the HLL flux is that of
  the interior face state and its reflection (no mass, energy or spin crosses), and the viscous
  stress does no work (closures.walls.base); the ghost cells carry the walls' temperature and
  tangential-velocity images for the diffusive fluxes.
The step adapts: dt = min(cfl / amax, cfl_diff / (dmax + amax), accuracy / max local cooling rate),
amax = max sum_a (|u_a| + c)/h_a, dmax = max 2 D sum_a 1/h_a^2 (step_length); a step whose result has m <= 0, Theta_T <= 0 or Theta_R < 0 is
rejected and retried with half the step (never clipped); phi reaching packing stops the run.

Passes over memory (the step loop's; the public kernels primitives, fill_ghosts, cell_coefficients,
rhs, sink_half, check_state compute the same values one by one): a stage is one pass for the
primitives with the closures' coefficients, the ghost layers (a periodic axis copies the
coefficients too), and one sweep per axis whose face fluxes stay in registers and whose first
sweep assigns dU; the first RK update is one pass with the state check of its result, and the
second update, the second half sink and its check are one pass where the sink is Haff's step and
the diffusion is not split off (otherwise the update and the sink are a pass each, each with its
check; continuum.discretisation.hydro_cells). How it is fast
(benchmarks/bench_hydro_step.py, docs/performance/README.md):
* the per-cell passes (primitives with coefficients, Haff's sink step, the RK updates, the state
  check) are compiled per literal dimension (hydro_cells): the innermost loop runs along the last
  active axis, a cell's values are loaded before anything is stored, and the state check is a
  branch-free reduction (the loop that finds the offending cell runs only when it fails);
* the sweeps and the per-cell kernels index the arrays flat (_layout: one offset per neighbour
  and variable): numba's four-index access costs a wraparound check per index and the stride
  arithmetic;
* numba's "numpy" error model (ERROR_MODEL) everywhere: no ZeroDivisionError branch per division
  (a division by zero gives inf or NaN, which the state checks reject);
* the MC limiter is branch-free in 2D and 3D (_lr): the signs of the differences change from cell
  to cell there, and mispredicted branches cost more than the arithmetic; 1D profiles keep the
  textbook branches, which predict;
* a sweep is compiled per literal dimension and axis (_sweep_<d>_<a>), its loops over missing
  axes with constant bounds: LLVM folds the axis' offsets and the dimension's components; and once
  more with every flag literal for the default scenes' case (_sweep_plain_<d>_<a>: all fluxes, no
  Theta_R, no wall faces, a density-gradient heat flux). The twelve are compiled once per cache
  (their signatures do not depend on the closures), which adds to the first compile of the
  hydrodynamic level.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from closures._compile import kernel
from closures.conductivity import flux_potential
from closures.kernels import (collision_coefficient_kernel, haff_step, homogeneous_rates, local_sink_step,
                              sink_coefficients)
from closures.transport import transport_density_heat, transport_hats
from closures.walls import wall_slip_factor, wall_theta_ghost
from continuum.discretisation.hydro_cells import (average_haff_sink, haff_sink, primitives_coefficients, rk_update,
                                                  state_ok)
from continuum.discretisation.hydro_cells import layout as _layout
from continuum.discretisation.rkl2 import rkl2_coefficients, stages_for

#: rows of the per-cell coefficients C (cell_coefficients)
NCOEF = 7
# status codes of the step loop
OK, BAD_STATE, PACKING, MAX_STEPS, COLLAPSE = 0, 1, 2, 3, 4
#: the parts of the transport operator rhs evaluates: the hyperbolic (HLL) fluxes, the diffusive
#: (viscous stress, its work and the heat flux) fluxes, or both
HYPERBOLIC, DIFFUSIVE, BOTH = 1, 2, 3
#: the loop state advance_from carries between calls (continue flag, amax, dmax, rmax, shrink,
#: steps and rejections so far, the energy removed so far)
CARRY = 8
#: a step shorter than this fraction of its stability and accuracy limits (2^-40, about 1e-12)
#: that still leaves the fluid range is a collapse, not a stiffness: the state loses positivity
#: at a finite rate however short the step (an unresolved flow), so halving again cannot help
MIN_SHRINK = 2.0 ** -40

#: numba's "numpy" error model of every kernel here: no ZeroDivisionError branch on a division (the
#: divisors are positive densities, temperatures and wave-speed differences; a bad state is caught
#: by the state checks, which reject a non-finite value)
ERROR_MODEL = "numpy"


class _CoefArgs(NamedTuple):
    """The two fields of a model's SinkArgs that collision_coefficient_kernel reads. A record that
    holds arrays (SinkArgs nests the exact-closure tables) costs an atomic incref/decref of each
    array per inlined call, ~40 ns per cell (measured, benchmarks/bench_hydro.py); this light
    record, built once per loop, gives the same coefficient bit for bit at ~2 ns."""

    radial: tuple
    diameter: float


@kernel(error_model=ERROR_MODEL)
def primitives(U, W, nd, ncomp, rot, g, n):
    """W = (m, u_1..u_d, Theta_T, Theta_R) of the interior cells from U; ncomp = N/2, rot: R present."""
    for i in range(g[0], g[0] + n[0]):
        for j in range(g[1], g[1] + n[1]):
            for k in range(g[2], g[2] + n[2]):
                m = U[0, i, j, k]
                ke = 0.0
                for c in range(nd):
                    u = U[1 + c, i, j, k] / m
                    W[1 + c, i, j, k] = u
                    ke += u * U[1 + c, i, j, k]
                W[0, i, j, k] = m
                W[nd + 1, i, j, k] = (U[nd + 1, i, j, k] - 0.5 * ke) / (ncomp * m)
                W[nd + 2, i, j, k] = U[nd + 2, i, j, k] / (rot * m) if rot > 0.0 else 0.0


@kernel(inline="always", error_model=ERROR_MODEL)
def _ghost_cell(W, nd, axis, src, dst, dist, wall, rho):
    """Fill ghost cell dst (index tuple) as the mirror image of interior cell src across a wall:
    normal velocity odd, tangential velocity by the wall's factor (closures.walls.wall_slip_factor),
    Theta_T by its energy condition (wall_theta_ghost), phi and Theta_R even."""
    i, j, k = src
    p, q, r = dst
    m = W[0, i, j, k]
    W[0, p, q, r] = m
    st = wall_slip_factor(m / rho, dist, wall)
    for c in range(nd):
        s = -1.0 if c == axis else st
        W[1 + c, p, q, r] = s * W[1 + c, i, j, k]
    W[nd + 1, p, q, r] = wall_theta_ghost(W[nd + 1, i, j, k], m / rho, dist, wall)
    W[nd + 2, p, q, r] = W[nd + 2, i, j, k]


@kernel(inline="always", error_model=ERROR_MODEL)
def _axis_region(W, axis, g, n):
    """(lo, hi) index bounds of the ghost region of ``axis``: the full extent of the axes before it
    and the interior of the others (the caller sets the entries of ``axis`` itself)."""
    lo = [0, 0, 0]
    hi = [0, 0, 0]
    for b in range(3):
        if b < axis:
            lo[b], hi[b] = 0, W.shape[1 + b]
        else:
            lo[b], hi[b] = g[b], g[b] + n[b]
    return lo, hi


@kernel(error_model=ERROR_MODEL)
def fill_axis(W, axis, nd, g, n, periodic, h, rho, walls, do_lo, do_hi):
    """The ghost layers of ``axis`` on the sides flagged do_lo / do_hi: the periodic wrap
    (``periodic``) or the walls' mirror images (closures.walls: normal velocity odd, tangential
    velocity with the wall's sign, Theta_T by the wall's energy condition, phi and Theta_R even);
    over the full extent of the axes before ``axis`` and the interior of those after it, so that
    corners come out the same whichever rank fills them (continuum.discretisation.hydro_mpi)."""
    lo, hi = _axis_region(W, axis, g, n)
    lo[axis], hi[axis] = 0, 1
    for layer in range(2):
        gl = g[axis] - 1 - layer          # lower ghost, mirror of interior g + layer
        gu = g[axis] + n[axis] + layer    # upper ghost, mirror of interior g + n - 1 - layer
        il = g[axis] + layer
        iu = g[axis] + n[axis] - 1 - layer
        pl = g[axis] + n[axis] - 1 - layer  # periodic sources
        pu = g[axis] + layer
        dist = (2 * layer + 1) * h[axis]
        for a_ in range(lo[0], hi[0]):
            for b_ in range(lo[1], hi[1]):
                for c_ in range(lo[2], hi[2]):
                    if axis == 0:
                        dl, du_, sl, su, ql, qu = (gl, b_, c_), (gu, b_, c_), (il, b_, c_), (iu, b_, c_), (pl, b_, c_), (pu, b_, c_)
                    elif axis == 1:
                        dl, du_, sl, su, ql, qu = (a_, gl, c_), (a_, gu, c_), (a_, il, c_), (a_, iu, c_), (a_, pl, c_), (a_, pu, c_)
                    else:
                        dl, du_, sl, su, ql, qu = (a_, b_, gl), (a_, b_, gu), (a_, b_, il), (a_, b_, iu), (a_, b_, pl), (a_, b_, pu)
                    if periodic:
                        for v in range(W.shape[0]):
                            if do_lo:
                                W[v, dl[0], dl[1], dl[2]] = W[v, ql[0], ql[1], ql[2]]
                            if do_hi:
                                W[v, du_[0], du_[1], du_[2]] = W[v, qu[0], qu[1], qu[2]]
                    elif axis == 0:  # literal indices: the walls tuple may hold records of different types
                        if do_lo:
                            _ghost_cell(W, nd, 0, sl, dl, dist, walls[0], rho)
                        if do_hi:
                            _ghost_cell(W, nd, 0, su, du_, dist, walls[1], rho)
                    elif axis == 1:
                        if do_lo:
                            _ghost_cell(W, nd, 1, sl, dl, dist, walls[2], rho)
                        if do_hi:
                            _ghost_cell(W, nd, 1, su, du_, dist, walls[3], rho)
                    else:
                        if do_lo:
                            _ghost_cell(W, nd, 2, sl, dl, dist, walls[4], rho)
                        if do_hi:
                            _ghost_cell(W, nd, 2, su, du_, dist, walls[5], rho)


@kernel(error_model=ERROR_MODEL)
def fill_ghosts(W, nd, g, n, periodic, h, rho, walls):
    """Ghost layers of W, axis by axis (fill_axis on both sides of every axis that has them)."""
    for axis in range(3):
        if g[axis] > 0:
            fill_axis(W, axis, nd, g, n, periodic[axis], h, rho, walls, True, True)


@kernel(error_model=ERROR_MODEL)
def cell_coefficients(W, C, nd, ncomp, rho, transport, h, g, n):
    """Per cell (ghosts included): C = (p_hat, c^2/Theta, eta, zeta_b, kappa_hat, psi, mu_phi) from the
    transport closures (closures.transport.transport_hats) and the conductivity's flux potential;
    eta and zeta_b in Pa s (hat times sqrt(Theta)). Returns (max wave rate sum_a (|u_a|+c)/h_a,
    max diffusion rate 2 D sum_a 1/h_a^2) over the interior, D the largest diffusivity."""
    amax = 0.0
    dmax = 0.0
    inv2 = 0.0
    for a in range(nd):
        inv2 += 1.0 / (h[a] * h[a])
    Wf, vs, s1, s2 = _layout(W)
    Cf = C.reshape(C.size)
    for i in range(W.shape[1]):
        for j in range(W.shape[2]):
            for k in range(W.shape[3]):
                q = i * s1 + j * s2 + k
                eta_h, zeta_h, kap_h, c2, sq = _coefficients_of(Wf, Cf, q, vs, nd, rho, transport)
                inside = (g[0] <= i < g[0] + n[0]) and (g[1] <= j < g[1] + n[1]) and (g[2] <= k < g[2] + n[2])
                if inside:
                    r, d = _cell_rates(Wf, q, vs, nd, ncomp, h, inv2, eta_h, zeta_h, kap_h, c2, sq)
                    amax = max(amax, r)
                    dmax = max(dmax, d)
    return amax, dmax


@kernel(error_model=ERROR_MODEL)
def _lr(X, p, off, branch_free):
    """MC-limited values left and right of the face between flat indices p - off and p of the
    flattened array X (off: the stride of the face's normal axis): each side's cell value plus or
    minus half its limited slope. ``branch_free``: the limiter as arithmetic (the same values),
    cheaper where the signs of the differences change from cell to cell (2D and 3D flows), the
    textbook branches cheaper where they predict (1D profiles); benchmarks/bench_hydro_step.py."""
    wL = X[p - off]
    wR = X[p]
    dc = wR - wL
    a = wL - X[p - 2 * off]
    b = X[p + off] - wR
    if branch_free:
        ad = abs(dc)
        sl = 0.5 * (math.copysign(1.0, a) + math.copysign(1.0, dc)) * min(0.5 * abs(a + dc), 2.0 * min(abs(a), ad))
        sr = 0.5 * (math.copysign(1.0, dc) + math.copysign(1.0, b)) * min(0.5 * abs(dc + b), 2.0 * min(ad, abs(b)))
        return wL + 0.5 * sl, wR - 0.5 * sr
    # the monotonized-central slopes of (wL - wLL, dc) and (dc, wRR - wR)
    sl = 0.0
    if not a * dc <= 0.0:  # (a NaN passes, to be rejected by the state checks)
        sl = 0.5 * (a + dc)
        m = 2.0 * min(abs(a), abs(dc))
        if abs(sl) > m:
            sl = m if sl > 0.0 else -m
    sr = 0.0
    if not dc * b <= 0.0:
        sr = 0.5 * (dc + b)
        m = 2.0 * min(abs(dc), abs(b))
        if abs(sr) > m:
            sr = m if sr > 0.0 else -m
    return wL + 0.5 * sl, wR - 0.5 * sr


@kernel(inline="always", error_model=ERROR_MODEL)
def _reflect(u1, u2, u3, a, ts):
    """The velocity (u1, u2, u3) reflected at a wall normal to axis ``a``: the normal component
    negated, the tangential ones times ``ts`` (+1 specular, -1 no-slip)."""
    r1 = -u1 if a == 0 else ts * u1
    r2 = -u2 if a == 1 else ts * u2
    r3 = -u3 if a == 2 else ts * u3
    return r1, r2, r3


@kernel(inline="always")
def wall_mask(g, periodic, lo, hi, walls):
    """The wall faces of a grid for rhs (``wall_faces``): per axis a, bit 4a set where the lower
    side is a wall (``lo[a]``: filled from the walls, not periodic and not another rank's), bit
    4a + 1 where that wall's reflective state is no-slip (tsign < 0), bits 4a + 2, 4a + 3 the
    same for the upper side."""
    mask = 0
    if g[0] > 0 and not periodic[0]:
        if lo[0]:
            mask |= 1 | (2 if walls[0].tsign < 0.0 else 0)
        if hi[0]:
            mask |= 4 | (8 if walls[1].tsign < 0.0 else 0)
    if g[1] > 0 and not periodic[1]:
        if lo[1]:
            mask |= 16 | (32 if walls[2].tsign < 0.0 else 0)
        if hi[1]:
            mask |= 64 | (128 if walls[3].tsign < 0.0 else 0)
    if g[2] > 0 and not periodic[2]:
        if lo[2]:
            mask |= 256 | (512 if walls[4].tsign < 0.0 else 0)
        if hi[2]:
            mask |= 1024 | (2048 if walls[5].tsign < 0.0 else 0)
    return mask


@kernel(inline="always", error_model=ERROR_MODEL)
def _sweep(W, C, dU, a, nd, ncomp, rot, two_n, h, g, n, hyperbolic, viscous, first, wall_faces, density_heat, rho_p):
    """dU (interior cells) += the divergence of the fluxes through the faces normal to axis ``a``:
    the HLL flux of the MC-limited primitives and of p_hat, c^2/Theta (``hyperbolic``) minus the
    centred viscous stress, its work and the heat flux (``viscous``; with ``density_heat`` the
    heat flux of the phi gradient, -mu_phi grad phi, mu_phi in C's last row); two_n = 2/N. ``first``: dU
    is assigned instead (no zeroing pass), the faces of a cell being summed left before right.
    At the wall faces of ``wall_faces`` (wall_mask) the HLL flux is that of the interior face state
    and its reflection at the same temperature, with no mass, energy or spin flux (a thermal
    wall's ghost temperature enters the heat flux only), and the viscous stress does no work (the
    wall is at rest; closures.walls.base)."""
    o0 = 1 if a == 0 else 0
    o1 = 1 if a == 1 else 0
    o2 = 1 if a == 2 else 0
    wlo = (wall_faces >> (4 * a)) & 1
    tlo = -1.0 if (wall_faces >> (4 * a + 1)) & 1 else 1.0
    whi = (wall_faces >> (4 * a + 2)) & 1
    thi = -1.0 if (wall_faces >> (4 * a + 3)) & 1 else 1.0
    inv_h = 1.0 / h[a]
    has_r = dU.shape[0] > nd + 2
    bf = nd > 1  # the limiter's form (_lr)
    # flat indices (W, C and dU share the cell layout): a constant offset per neighbour instead of
    # four-index arithmetic with the runtime axis offsets
    s2 = W.shape[3]
    s1 = W.shape[2] * s2
    vs = W.shape[1] * s1
    strides = (s1, s2, 1)
    off = o0 * s1 + o1 * s2 + o2
    Wf = W.reshape(W.size)
    Cf = C.reshape(C.size)
    Df = dU.reshape(dU.size)
    # the loops over missing axes have the constant bounds (0, 1) (nd is literal in _sweep_<d>_<a>),
    # so that the innermost loop runs along the last active axis (hydro_cells.box)
    j_lo, j_hi = (g[1], g[1] + n[1] + o1) if nd > 1 else (0, 1)
    k_lo, k_hi = (g[2], g[2] + n[2] + o2) if nd > 2 else (0, 1)
    for i in range(g[0], g[0] + n[0] + o0):
        for j in range(j_lo, j_hi):
            for k in range(k_lo, k_hi):
                q = i * s1 + j * s2 + k  # the right cell; q - off the left one
                qL = q - off
                # 0: an interior face; 1: a wall below it (q interior), 2: a wall above it (qL interior)
                face = i if a == 0 else (j if a == 1 else k)
                at_wall = 0
                if wlo != 0 and face == g[a]:
                    at_wall = 1
                elif whi != 0 and face == g[a] + n[a]:
                    at_wall = 2
                # the face's flux (m, m u_1, m u_2, m u_3, E, R) in registers; components beyond nd stay 0
                f0 = 0.0
                f1 = 0.0
                f2 = 0.0
                f3 = 0.0
                fe = 0.0
                fr = 0.0
                if hyperbolic:
                    ml, mr = _lr(Wf, q, off, bf)
                    thl, thr = _lr(Wf, (nd + 1) * vs + q, off, bf)
                    phl, phr = _lr(Cf, q, off, bf)
                    c2l, c2r = _lr(Cf, vs + q, off, bf)
                    u1l, u1r = _lr(Wf, vs + q, off, bf)
                    u2l, u2r = 0.0, 0.0
                    u3l, u3r = 0.0, 0.0
                    if nd > 1:
                        u2l, u2r = _lr(Wf, 2 * vs + q, off, bf)
                    if nd > 2:
                        u3l, u3r = _lr(Wf, 3 * vs + q, off, bf)
                    trl, trr = 0.0, 0.0
                    if rot > 0.0:
                        trl, trr = _lr(Wf, (nd + 2) * vs + q, off, bf)
                    if at_wall == 1:  # the reflection of the interior (right) face state
                        ml, thl, phl, c2l, trl = mr, thr, phr, c2r, trr
                        u1l, u2l, u3l = _reflect(u1r, u2r, u3r, a, tlo)
                    elif at_wall == 2:
                        mr, thr, phr, c2r, trr = ml, thl, phl, c2l, trl
                        u1r, u2r, u3r = _reflect(u1l, u2l, u3l, a, thi)
                    pl, pr = phl * thl, phr * thr
                    if a == 0:
                        unl, unr = u1l, u1r
                    elif a == 1:
                        unl, unr = u2l, u2r
                    else:
                        unl, unr = u3l, u3r
                    cl = math.sqrt(max(c2l * thl, 0.0))
                    cr = math.sqrt(max(c2r * thr, 0.0))
                    s_l = min(unl - cl, unr - cr)
                    s_r = max(unl + cl, unr + cr)
                    # |u|^2 summed over the active components in axis order (as the conserved E)
                    kel = u1l * u1l
                    ker = u1r * u1r
                    if nd > 1:
                        kel += u2l * u2l
                        ker += u2r * u2r
                    if nd > 2:
                        kel += u3l * u3l
                        ker += u3r * u3r
                    el = 0.5 * ml * kel + ncomp * ml * thl
                    er = 0.5 * mr * ker + ncomp * mr * thr
                    mul, mur = ml * unl, mr * unr
                    # physical fluxes (left g.l, right g.r) of the momenta: m u_n u_c + p delta_nc
                    g1l, g1r = mul * u1l, mur * u1r
                    g2l, g2r = mul * u2l, mur * u2r
                    g3l, g3r = mul * u3l, mur * u3r
                    if a == 0:
                        g1l += pl
                        g1r += pr
                    elif a == 1:
                        g2l += pl
                        g2r += pr
                    else:
                        g3l += pl
                        g3r += pr
                    gel, ger = unl * (el + pl), unr * (er + pr)
                    grl, grr = unl * rot * ml * trl, unr * rot * mr * trr
                    if s_l >= 0.0:
                        f0, f1, f2, f3, fe, fr = mul, g1l, g2l, g3l, gel, grl
                    elif s_r <= 0.0:
                        f0, f1, f2, f3, fe, fr = mur, g1r, g2r, g3r, ger, grr
                    else:
                        # HLL: (s_r F_l - s_l F_r + s_l s_r (U_r - U_l)) / (s_r - s_l)
                        ss, ds = s_l * s_r, s_r - s_l
                        f0 = (s_r * mul - s_l * mur + ss * (mr - ml)) / ds
                        f1 = (s_r * g1l - s_l * g1r + ss * (mr * u1r - ml * u1l)) / ds
                        if nd > 1:
                            f2 = (s_r * g2l - s_l * g2r + ss * (mr * u2r - ml * u2l)) / ds
                        if nd > 2:
                            f3 = (s_r * g3l - s_l * g3r + ss * (mr * u3r - ml * u3l)) / ds
                        fe = (s_r * gel - s_l * ger + ss * (er - el)) / ds
                        if rot > 0.0:
                            fr = (s_r * grl - s_l * grr + ss * (rot * mr * trr - rot * ml * trl)) / ds
                    if at_wall != 0:  # (HLL gives 0 up to rounding: exactly 0 here)
                        f0 = 0.0
                        fe = 0.0
                        fr = 0.0
                if viscous:
                    eta = 0.5 * (Cf[2 * vs + qL] + Cf[2 * vs + q])
                    zeta = 0.5 * (Cf[3 * vs + qL] + Cf[3 * vs + q])
                    kap = 0.5 * (Cf[4 * vs + qL] + Cf[4 * vs + q])
                    div = 0.0
                    for b in range(nd):
                        div += _grad(Wf, (1 + b) * vs + qL, (1 + b) * vs + q, b, a, strides[b], h)
                    lam = zeta - two_n * eta
                    work = 0.0
                    for c in range(nd):
                        tau = eta * (_grad(Wf, (1 + c) * vs + qL, (1 + c) * vs + q, a, a, off, h)
                                     + _grad(Wf, (1 + a) * vs + qL, (1 + a) * vs + q, c, a, strides[c], h))
                        if c == a:
                            tau += lam * div
                        work += tau * 0.5 * (Wf[(1 + c) * vs + qL] + Wf[(1 + c) * vs + q])
                        if c == 0:
                            f1 -= tau
                        elif c == 1:
                            f2 -= tau
                        else:
                            f3 -= tau
                    if at_wall == 0:
                        fe -= work
                    fe -= kap * (Cf[5 * vs + q] - Cf[5 * vs + qL]) * inv_h
                    if density_heat:
                        fe -= 0.5 * (Cf[6 * vs + qL] + Cf[6 * vs + q]) * (Wf[q] - Wf[qL]) * inv_h / rho_p
                f0 *= inv_h
                f1 *= inv_h
                f2 *= inv_h
                f3 *= inv_h
                fe *= inv_h
                fr *= inv_h
                if face < g[a] + n[a]:  # the right cell is interior (along the other axes all are)
                    if first:
                        Df[q] = f0
                        Df[vs + q] = f1
                        if nd > 1:
                            Df[2 * vs + q] = f2
                        if nd > 2:
                            Df[3 * vs + q] = f3
                        Df[(nd + 1) * vs + q] = fe
                        if has_r:
                            Df[(nd + 2) * vs + q] = fr
                    else:
                        Df[q] += f0
                        Df[vs + q] += f1
                        if nd > 1:
                            Df[2 * vs + q] += f2
                        if nd > 2:
                            Df[3 * vs + q] += f3
                        Df[(nd + 1) * vs + q] += fe
                        if has_r:
                            Df[(nd + 2) * vs + q] += fr
                if face > g[a]:  # the left cell is interior
                    Df[qL] -= f0
                    Df[vs + qL] -= f1
                    if nd > 1:
                        Df[2 * vs + qL] -= f2
                    if nd > 2:
                        Df[3 * vs + qL] -= f3
                    Df[(nd + 1) * vs + qL] -= fe
                    if has_r:
                        Df[(nd + 2) * vs + qL] -= fr


@kernel(error_model=ERROR_MODEL)
def rhs(W, C, dU, nd, ncomp, rot, n_dof, h, g, n, parts, wall_faces, density_heat, rho, wl, wr, fl, fr, flux):
    """dU/dt of the transport operator for the interior cells, its ``parts`` (HYPERBOLIC: the HLL
    fluxes, DIFFUSIVE: the centred viscous and heat fluxes, BOTH); W, C with filled ghosts;
    ``wall_faces``: the grid's wall faces (wall_mask); ``density_heat``: the conductivity has a
    density-gradient heat flux (closures.transport.transport_density_heat), rho the material density.
    n_dof = N (translational dof for the (2/N) of tau). W, C, dU C-contiguous (of one cell
    layout); wl, wr, fl, fr, flux: not used (the faces' values are held in registers; kept for
    the callers)."""
    hyperbolic = (parts & HYPERBOLIC) != 0
    viscous = (parts & DIFFUSIVE) != 0
    two_n = 2.0 / n_dof
    if parts == BOTH and not rot > 0.0 and wall_faces == 0 and density_heat and dU.shape[0] == nd + 2:
        # the default scenes' case with every flag literal (_sweep_plain_<d>_<a>)
        if nd == 1:
            _sweep_plain_1_0(W, C, dU, ncomp, two_n, h, g, n, rho)
        elif nd == 2:
            _sweep_plain_2_0(W, C, dU, ncomp, two_n, h, g, n, rho)
            _sweep_plain_2_1(W, C, dU, ncomp, two_n, h, g, n, rho)
        else:
            _sweep_plain_3_0(W, C, dU, ncomp, two_n, h, g, n, rho)
            _sweep_plain_3_1(W, C, dU, ncomp, two_n, h, g, n, rho)
            _sweep_plain_3_2(W, C, dU, ncomp, two_n, h, g, n, rho)
    elif nd == 1:
        _sweep_1_0(W, C, dU, ncomp, rot, two_n, h, g, n, hyperbolic, viscous, wall_faces, density_heat, rho)
    elif nd == 2:
        _sweep_2_0(W, C, dU, ncomp, rot, two_n, h, g, n, hyperbolic, viscous, wall_faces, density_heat, rho)
        _sweep_2_1(W, C, dU, ncomp, rot, two_n, h, g, n, hyperbolic, viscous, wall_faces, density_heat, rho)
    else:
        _sweep_3_0(W, C, dU, ncomp, rot, two_n, h, g, n, hyperbolic, viscous, wall_faces, density_heat, rho)
        _sweep_3_1(W, C, dU, ncomp, rot, two_n, h, g, n, hyperbolic, viscous, wall_faces, density_heat, rho)
        _sweep_3_2(W, C, dU, ncomp, rot, two_n, h, g, n, hyperbolic, viscous, wall_faces, density_heat, rho)


# _sweep with every flag literal for the case of the default scenes (all fluxes, no Theta_R, no
# wall faces, the density-gradient heat flux of the default Garzo-Dufty transport): the flags'
# branches, as run-time values, cost a fifth of a sweep (docs/performance/README.md, step cost)
@kernel(error_model=ERROR_MODEL)
def _sweep_plain_1_0(W, C, dU, ncomp, two_n, h, g, n, rho):
    _sweep(W, C, dU, 0, 1, ncomp, 0.0, two_n, h, g, n, True, True, True, 0, True, rho)


@kernel(error_model=ERROR_MODEL)
def _sweep_plain_2_0(W, C, dU, ncomp, two_n, h, g, n, rho):
    _sweep(W, C, dU, 0, 2, ncomp, 0.0, two_n, h, g, n, True, True, True, 0, True, rho)


@kernel(error_model=ERROR_MODEL)
def _sweep_plain_2_1(W, C, dU, ncomp, two_n, h, g, n, rho):
    _sweep(W, C, dU, 1, 2, ncomp, 0.0, two_n, h, g, n, True, True, False, 0, True, rho)


@kernel(error_model=ERROR_MODEL)
def _sweep_plain_3_0(W, C, dU, ncomp, two_n, h, g, n, rho):
    _sweep(W, C, dU, 0, 3, ncomp, 0.0, two_n, h, g, n, True, True, True, 0, True, rho)


@kernel(error_model=ERROR_MODEL)
def _sweep_plain_3_1(W, C, dU, ncomp, two_n, h, g, n, rho):
    _sweep(W, C, dU, 1, 3, ncomp, 0.0, two_n, h, g, n, True, True, False, 0, True, rho)


@kernel(error_model=ERROR_MODEL)
def _sweep_plain_3_2(W, C, dU, ncomp, two_n, h, g, n, rho):
    _sweep(W, C, dU, 2, 3, ncomp, 0.0, two_n, h, g, n, True, True, False, 0, True, rho)


# _sweep with its dimension and axis literal (numba inlines the body and LLVM folds the constants;
# the speed and the compile time it adds: docs/performance/README.md): one compiled function per
# (dimension, axis), each with a signature that does not depend on the closures, so each is
# compiled once per cache
@kernel(error_model=ERROR_MODEL)
def _sweep_1_0(W, C, dU, ncomp, rot, two_n, h, g, n, hyperbolic, viscous, wall_faces, density_heat, rho):
    _sweep(W, C, dU, 0, 1, ncomp, rot, two_n, h, g, n, hyperbolic, viscous, True, wall_faces, density_heat, rho)


@kernel(error_model=ERROR_MODEL)
def _sweep_2_0(W, C, dU, ncomp, rot, two_n, h, g, n, hyperbolic, viscous, wall_faces, density_heat, rho):
    _sweep(W, C, dU, 0, 2, ncomp, rot, two_n, h, g, n, hyperbolic, viscous, True, wall_faces, density_heat, rho)


@kernel(error_model=ERROR_MODEL)
def _sweep_2_1(W, C, dU, ncomp, rot, two_n, h, g, n, hyperbolic, viscous, wall_faces, density_heat, rho):
    _sweep(W, C, dU, 1, 2, ncomp, rot, two_n, h, g, n, hyperbolic, viscous, False, wall_faces, density_heat, rho)


@kernel(error_model=ERROR_MODEL)
def _sweep_3_0(W, C, dU, ncomp, rot, two_n, h, g, n, hyperbolic, viscous, wall_faces, density_heat, rho):
    _sweep(W, C, dU, 0, 3, ncomp, rot, two_n, h, g, n, hyperbolic, viscous, True, wall_faces, density_heat, rho)


@kernel(error_model=ERROR_MODEL)
def _sweep_3_1(W, C, dU, ncomp, rot, two_n, h, g, n, hyperbolic, viscous, wall_faces, density_heat, rho):
    _sweep(W, C, dU, 1, 3, ncomp, rot, two_n, h, g, n, hyperbolic, viscous, False, wall_faces, density_heat, rho)


@kernel(error_model=ERROR_MODEL)
def _sweep_3_2(W, C, dU, ncomp, rot, two_n, h, g, n, hyperbolic, viscous, wall_faces, density_heat, rho):
    _sweep(W, C, dU, 2, 3, ncomp, rot, two_n, h, g, n, hyperbolic, viscous, False, wall_faces, density_heat, rho)


@kernel(error_model=ERROR_MODEL)
def _grad(X, pL, pR, b, a, stride, h):
    """d X / dx_b at the face between flat indices pL and pR (one variable of a flattened array)
    normal to axis a; stride: the flat stride of axis b."""
    if b == a:
        return (X[pR] - X[pL]) / h[a]
    return 0.25 * (X[pR + stride] - X[pR - stride] + X[pL + stride] - X[pL - stride]) / h[b]


@kernel(error_model=ERROR_MODEL)
def sink_half(U, dt, nd, ncomp, rot, rho, sink, g, n):
    """The local dissipation step of dt for every interior cell at frozen m and u (second order,
    positive: closures.kernels.local_sink_step). Returns (energy removed per unit cell volume summed
    over cells [J/m^3 3D], largest local relaxation rate [1/s]).

    When the model's X is constant and no Theta_R is carried (SinkArgs.constant_x, as
    continuum.steppers.fused uses it), local_sink_step reduces to Haff's exact step with b = (b/coef) coef
    (its midpoint coefficient equals the start's): that step is taken here directly, bit for bit
    the same, with b/coef evaluated once instead of two sink_coefficients calls per cell."""
    light, fast, b_per_coef = sink_setup(rot, sink)
    if fast:  # (compiled per literal dimension: continuum.discretisation.hydro_cells)
        removed, rmax, _ = haff_sink(U, dt, nd, ncomp, rho, light, b_per_coef, math.inf, g, n)
        return removed, rmax
    removed = 0.0
    rmax = 0.0
    Uf, vs, s1, s2 = _layout(U)
    for i in range(g[0], g[0] + n[0]):
        for j in range(g[1], g[1] + n[1]):
            for k in range(g[2], g[2] + n[2]):
                d, rate = sink_cell(Uf, i * s1 + j * s2 + k, vs, dt, nd, ncomp, rot, rho, sink, light, fast,
                                     b_per_coef)
                removed += d
                rmax = max(rmax, rate)
    return removed, rmax


@kernel(inline="always", error_model=ERROR_MODEL)
def sink_setup(rot, sink):
    """(the light coefficient record, whether Haff's exact step applies, b/coef) of sink_half."""
    fast = sink.constant_x and not sink.rotating and not rot > 0.0
    b_per_coef = sink_coefficients(1.0, 0.0, 1.0, sink)[0] if fast else 0.0
    return _CoefArgs(sink.radial, sink.diameter), fast, b_per_coef


@kernel(inline="always", error_model=ERROR_MODEL)
def sink_cell(Uf, q, vs, dt, nd, ncomp, rot, rho, sink, light, fast, b_per_coef):
    """sink_half's step of the cell at flat index q (_layout); returns (energy removed [J/m^3], relaxation rate [1/s])."""
    removed = 0.0
    m = Uf[q]
    ke = 0.0
    for c in range(nd):
        ke += Uf[(1 + c) * vs + q] * Uf[(1 + c) * vs + q]
    ke = 0.5 * ke / m
    th = (Uf[(nd + 1) * vs + q] - ke) / (ncomp * m)
    tr = Uf[(nd + 2) * vs + q] / (rot * m) if rot > 0.0 else 0.0
    coef = collision_coefficient_kernel(m / rho, light)
    if fast:
        s0 = math.sqrt(th)
        b = b_per_coef * coef
        rate = max(abs(b) * s0, 0.0)
        thn = haff_step(th, s0, b, dt)
        trn = tr
    else:
        thn, trn, rate = local_sink_step(th, tr, coef, sink, dt)
    if thn != th:  # (an elastic gas keeps its energy bit for bit)
        e_new = ke + ncomp * m * thn
        removed += Uf[(nd + 1) * vs + q] - e_new
        Uf[(nd + 1) * vs + q] = e_new
    if rot > 0.0 and trn != tr:
        r_new = rot * m * trn
        removed += Uf[(nd + 2) * vs + q] - r_new
        Uf[(nd + 2) * vs + q] = r_new
    return removed, rate


@kernel(inline="always", error_model=ERROR_MODEL)
def _cell_rates(Wf, q, vs, nd, ncomp, h, inv2, eta_h, zeta_h, kap_h, c2, sq):
    """(wave rate sum_a (|u_a| + c)/h_a, diffusion rate 2 D sum_a 1/h_a^2) [1/s] of the cell at flat index q
    from its primitives W and _coefficients_of's hats (inv2 = sum_a 1/h_a^2)."""
    m = Wf[q]
    c = math.sqrt(c2 * abs(Wf[(nd + 1) * vs + q]))
    r = 0.0
    for a in range(nd):
        r += (abs(Wf[(1 + a) * vs + q]) + c) / h[a]
    # longitudinal viscous diffusivity (2 eta (1 - 1/N) + zeta)/m <= (2 eta + zeta)/m and thermal
    # diffusivity kappa/(N/2 m), kappa = kappa_hat sqrt(Theta), N the particles' dimension
    # (ncomp = N/2; a 1D grid of spheres has N = 3, not 1)
    dv = (2.0 * eta_h + zeta_h) * sq / m
    dh = kap_h * sq / (ncomp * m)
    return r, 2.0 * max(dv, dh) * inv2


@kernel(inline="always", error_model=ERROR_MODEL)
def _coefficients_of(Wf, Cf, q, vs, nd, rho, transport):
    """C from W at the cell of flat index q (cell_coefficients' per-cell part); returns the hats
    (eta_hat, zeta_hat, kappa_hat), c^2/Theta and sqrt|Theta| for the rates."""
    th = Wf[(nd + 1) * vs + q]
    ph, c2, eta_h, zeta_h, kap_h = transport_hats(Wf[q] / rho, transport)
    sq = math.sqrt(abs(th))
    Cf[q] = ph
    Cf[(1) * vs + q] = c2
    Cf[(2) * vs + q] = eta_h * sq
    Cf[(3) * vs + q] = zeta_h * sq
    Cf[(4) * vs + q] = kap_h
    Cf[(5) * vs + q] = flux_potential(th)
    present, mu_h = transport_density_heat(Wf[q] / rho, transport)
    if present:  # (a constant of the record's type: no code for the families without mu)
        Cf[(6) * vs + q] = mu_h * th * sq
    return eta_h, zeta_h, kap_h, c2, sq


@kernel(error_model=ERROR_MODEL)
def _ghosts_coefficients(W, C, nd, rho, transport, g, n, periodic, h, walls):
    """The ghost layers of W (fill_ghosts) and of C: a periodic axis copies C as it copies W (the
    same values as evaluating the closures on the copies), a wall axis evaluates C on its ghosts."""
    for axis in range(3):
        if g[axis] > 0:
            if periodic[axis]:
                periodic_axis(W, axis, g, n)
                periodic_axis(C, axis, g, n)
            else:
                fill_axis(W, axis, nd, g, n, periodic[axis], h, rho, walls, True, True)
                ghost_coefficients(W, C, axis, nd, rho, transport, g, n)


@kernel(error_model=ERROR_MODEL)
def periodic_axis(X, axis, g, n):
    """The periodic ghost layers of ``axis`` of every variable of X, over the full extent of the
    other axes (fill_axis' periodic values where fill_axis writes; the ghost layers of the other
    axes it also writes are overwritten by their own fills after it, which copy from cells interior
    along them, so that the filled array is fill_ghosts' bit for bit). A ghost layer of axis 0 or 1
    is a run of contiguous memory per variable (per row of axis 0 for axis 1), copied as one."""
    Xf, vs, s1, s2 = _layout(X)
    if axis == 0:
        outer, outer_stride, run, stride = 1, 0, s1, s1
    elif axis == 1:
        outer, outer_stride, run, stride = X.shape[1], s1, s2, s2
    else:
        outer, outer_stride, run, stride = X.shape[1] * X.shape[2], s2, 1, 1
    lo = g[axis]
    hi = g[axis] + n[axis]
    for v in range(X.shape[0]):
        for o in range(outer):
            base = v * vs + o * outer_stride
            for layer in range(g[axis]):
                dl = base + (lo - 1 - layer) * stride  # lower ghost <- the upper interior's image
                sl = base + (hi - 1 - layer) * stride
                du = base + (hi + layer) * stride  # upper ghost <- the lower interior's image
                su = base + (lo + layer) * stride
                for r in range(run):
                    Xf[dl + r] = Xf[sl + r]
                for r in range(run):
                    Xf[du + r] = Xf[su + r]


@kernel(inline="always", error_model=ERROR_MODEL)
def ghost_coefficients(W, C, axis, nd, rho, transport, g, n):
    """C from W (cell_coefficients' values) on both ghost regions of ``axis`` (fill_axis' regions:
    the full extent of the axes before it, the interior of those after it)."""
    Wf, vs, s1, s2 = _layout(W)
    Cf = C.reshape(C.size)
    lo, hi = _axis_region(W, axis, g, n)
    for side in range(2):
        if side == 0:
            lo[axis], hi[axis] = 0, g[axis]
        else:
            lo[axis], hi[axis] = g[axis] + n[axis], W.shape[1 + axis]
        for i in range(lo[0], hi[0]):
            for j in range(lo[1], hi[1]):
                for k in range(lo[2], hi[2]):
                    _coefficients_of(Wf, Cf, i * s1 + j * s2 + k, vs, nd, rho, transport)


@kernel(inline="always", error_model=ERROR_MODEL)
def cell_status(Xf, q, vs, nd, rot, rho, packing):
    """check_state's verdict on the cell of flat index q of X (_layout): OK, BAD_STATE or PACKING."""
    m = Xf[q]
    if not (m > 0.0) or not math.isfinite(m):
        return BAD_STATE
    ke = 0.0
    for c in range(nd):
        ke += Xf[(1 + c) * vs + q] * Xf[(1 + c) * vs + q]
    eint = Xf[(nd + 1) * vs + q] - 0.5 * ke / m
    if not (eint > 0.0) or not math.isfinite(Xf[(nd + 1) * vs + q]):
        return BAD_STATE
    if rot > 0.0 and not (Xf[(nd + 2) * vs + q] >= 0.0 and math.isfinite(Xf[(nd + 2) * vs + q])):
        return BAD_STATE
    if m / rho >= packing:
        return PACKING
    return OK


@kernel(error_model=ERROR_MODEL)
def check_state(U, nd, ncomp, rot, rho, packing, g, n):
    """(status, i, j, k): OK, BAD_STATE (m <= 0, Theta_T <= 0, Theta_R < 0 or non-finite) or
    PACKING (phi >= packing) with the first offending interior cell (ghost-free indices)."""
    if state_ok(U, nd, rot, rho, packing, g, n):  # (the reduction; the loop finds the cell)
        return OK, -1, -1, -1
    Uf, vs, s1, s2 = _layout(U)
    for i in range(g[0], g[0] + n[0]):
        for j in range(g[1], g[1] + n[1]):
            for k in range(g[2], g[2] + n[2]):
                st = cell_status(Uf, i * s1 + j * s2 + k, vs, nd, rot, rho, packing)
                if st != OK:
                    return st, i - g[0], j - g[1], k - g[2]
    return OK, -1, -1, -1


@kernel(inline="always", error_model=ERROR_MODEL)
def _status(ok, X, nd, ncomp, rot, rho, packing, g, n):
    """check_state of X given a pass's fused verdict ``ok`` (continuum.discretisation.hydro_cells):
    the first offending cell is looked for only when the verdict failed."""
    if ok:
        return OK, -1, -1, -1
    return check_state(X, nd, ncomp, rot, rho, packing, g, n)


@kernel(error_model=ERROR_MODEL)
def sink_checked(U, dt, nd, ncomp, rot, rho, packing, sink, g, n):
    """sink_half and the verdict of check_state on its result (OK or not: state_ok), the check
    fused into Haff's step where that applies (hydro_cells.haff_sink)."""
    light, fast, b_per_coef = sink_setup(rot, sink)
    if fast:
        return haff_sink(U, dt, nd, ncomp, rho, light, b_per_coef, packing, g, n)
    removed, rmax = sink_half(U, dt, nd, ncomp, rot, rho, sink, g, n)
    return removed, rmax, state_ok(U, nd, rot, rho, packing, g, n)


@kernel(error_model=ERROR_MODEL)
def stage(U, W, C, dU, nd, ncomp, rot, n_dof, rho, h, g, n, periodic, parts, transport, walls,
           wl, wr, fl, fr, flux):
    """dU = the ``parts`` of the transport operator at U (primitives, fill_ghosts, cell_coefficients
    and rhs, the first three fused); returns cell_coefficients' two rates."""
    rates = primitives_coefficients(U, W, C, nd, ncomp, rot, rho, transport, h, g, n)
    _ghosts_coefficients(W, C, nd, rho, transport, g, n, periodic, h, walls)
    every = (True, True, True)
    rhs(W, C, dU, nd, ncomp, rot, n_dof, h, g, n, parts, wall_mask(g, periodic, every, every, walls),
        transport_density_heat(0.1, transport)[0], rho, wl, wr, fl, fr, flux)
    return rates


@kernel(error_model=ERROR_MODEL)
def diffusion_sts(U, tau, cfl_diff, sts_max, Y0, Ya, Yb, L0, Lj, W, C, nd, ncomp, rot, n_dof, rho, h, g, n,
                  periodic, transport, walls, wl, wr, fl, fr, flux):
    """U <- U advanced by ``tau`` [s] under the diffusive fluxes alone (viscous stress, its work, the
    heat flux) by RKL2 super-time-stepping (continuum.discretisation.rkl2), the stage count s the
    least with tau rho <= cfl_diff (s^2 + s - 2)/2 for the spectral bound rho = 2 dmax of U (its
    diffusive rate, cell_coefficients). Returns (s, dmax); s > sts_max: U untouched (too long)."""
    d = stage(U, W, C, L0, nd, ncomp, rot, n_dof, rho, h, g, n, periodic, DIFFUSIVE, transport, walls,
               wl, wr, fl, fr, flux)[1]
    s = stages_for(tau * 2.0 * d, cfl_diff, sts_max)
    if s > sts_max:
        return s, d
    rkl2_first(U, L0, tau, s, Y0, Ya, Yb, g, n)
    # Ya holds Y_{j-1}, Yb Y_{j-2}; stage j writes Y_j over Y_{j-2} and the two swap
    for st in range(2, s + 1):
        stage(Ya, W, C, Lj, nd, ncomp, rot, n_dof, rho, h, g, n, periodic, DIFFUSIVE, transport, walls,
               wl, wr, fl, fr, flux)
        rkl2_update(Ya, Yb, Y0, Lj, L0, tau, st, s, g, n)
        Ya, Yb = Yb, Ya
    copy_interior(Ya, U, g, n)
    return s, d


@kernel(inline="always", error_model=ERROR_MODEL)
def rkl2_first(U, L0, tau, s, Y0, Ya, Yb, g, n):
    """RKL2's start (continuum.discretisation.rkl2) over the interior cells: Y_0 = Y_{-1} = U,
    Y_1 = U + w1/3 tau L(U) (L0), w1 = 4/(s^2 + s - 2)."""
    w1 = 4.0 / (s * s + s - 2.0)
    for v in range(U.shape[0]):
        for i in range(g[0], g[0] + n[0]):
            for j in range(g[1], g[1] + n[1]):
                for k in range(g[2], g[2] + n[2]):
                    y0 = U[v, i, j, k]
                    Y0[v, i, j, k] = y0
                    Yb[v, i, j, k] = y0
                    Ya[v, i, j, k] = y0 + (w1 / 3.0) * tau * L0[v, i, j, k]


@kernel(inline="always", error_model=ERROR_MODEL)
def rkl2_update(Ya, Yb, Y0, Lj, L0, tau, st, s, g, n):
    """RKL2's stage ``st`` of ``s`` over the interior cells: Yb (Y_{j-2} in, Y_j out) = mu Y_{j-1} +
    nu Y_{j-2} + (1 - mu - nu) Y_0 + tau (mu~ L(Y_{j-1}) + gamma~ L(Y_0)), Ya = Y_{j-1}."""
    mu, nu, mut, gt = rkl2_coefficients(st, s)
    for v in range(Ya.shape[0]):
        for i in range(g[0], g[0] + n[0]):
            for j in range(g[1], g[1] + n[1]):
                for k in range(g[2], g[2] + n[2]):
                    Yb[v, i, j, k] = (mu * Ya[v, i, j, k] + nu * Yb[v, i, j, k]
                                      + (1.0 - mu - nu) * Y0[v, i, j, k]
                                      + tau * (mut * Lj[v, i, j, k] + gt * L0[v, i, j, k]))


@kernel(inline="always", error_model=ERROR_MODEL)
def copy_interior(src, dst, g, n):
    """dst = src on the interior cells."""
    for v in range(src.shape[0]):
        for i in range(g[0], g[0] + n[0]):
            for j in range(g[1], g[1] + n[1]):
                for k in range(g[2], g[2] + n[2]):
                    dst[v, i, j, k] = src[v, i, j, k]


@kernel(error_model=ERROR_MODEL)
def advance(U, t, t_end, dt_fixed, cfl, cfl_diff, accuracy, rate0, max_steps, nd, ncomp, rot, n_dof,
            rho, packing, h, g, n, periodic, viscous, transport, sink, walls, sts_max=0, sts_switch=math.inf):
    """Advance U from t to t_end (module docstring). Returns (t, steps, rejected, removed, status,
    cell i, j, k, dt_min, dt_max); status OK or the reason the loop stopped."""
    return advance_from(U, t, t_end, dt_fixed, cfl, cfl_diff, accuracy, rate0, max_steps, nd, ncomp, rot,
                        n_dof, rho, packing, h, g, n, periodic, viscous, transport, sink, walls,
                        np.zeros(CARRY), sts_max, sts_switch)


@kernel(inline="always", error_model=ERROR_MODEL)
def step_length(t, t_end, amax, dmax, rmax, shrink, dt_fixed, cfl, cfl_diff, accuracy, viscous, ns, sts_max,
                sts_switch):
    """(dt [s], sts) of the next step of a hydrodynamic step loop at time t [s], and whether its
    diffusion is split off and super-time-stepped (``ns`` > 0 allows it). Adaptive: the acoustic
    CFL cfl/amax and the accuracy/rmax limit; split where that step exceeds ``sts_switch``
    explicit diffusive limits cfl_diff/dmax; then the diffusive limit (RKL2's sts_max stages per
    half step, or the explicit one, cfl_diff/(dmax + amax): at the grid scale the upwind part of
    the HLL flux adds to the centred diffusion's damping, and SSP-RK2 amplifies the grid modes once
    dt (amax + dmax) exceeds about 1, docs/design.md 4.7) and the rejection's ``shrink``. Fixed
    (dt_fixed > 0): that step, split where it exceeds the explicit limit. Landing on t_end. The one
    rule of advance_from, the MPI loop (continuum.discretisation.hydro_ranks) and the mesh solver
    (continuum.backends.fenicsx.hydro)."""
    if dt_fixed > 0.0:  # split off where the fixed step exceeds the explicit limit ("sts": always)
        sts = ns > 0 and viscous and dt_fixed * (dmax + amax) > min(sts_switch, 1.0) * cfl_diff
        return min(dt_fixed, t_end - t), sts
    dt = cfl / amax if amax > 0.0 else math.inf
    if rmax > 0.0:
        dt = min(dt, accuracy / rmax)
    # split off where the acoustic and accuracy step holds more than sts_switch explicit steps
    sts = ns > 0 and viscous and dt * dmax > sts_switch * cfl_diff
    if viscous and dmax > 0.0:
        if sts:  # at most sts_max stages in each half step
            dt = min(dt, cfl_diff * 0.5 * (sts_max * sts_max + sts_max - 2.0) / dmax)
        else:  # the HLL flux's upwind dissipation adds to the diffusion's (docs/design.md 4.7)
            dt = min(dt, cfl_diff / (dmax + amax))
    dt *= shrink
    return min(dt, t_end - t), sts


@kernel(error_model=ERROR_MODEL)
def advance_from(U, t, t_end, dt_fixed, cfl, cfl_diff, accuracy, rate0, max_steps, nd, ncomp, rot, n_dof,
                 rho, packing, h, g, n, periodic, viscous, transport, sink, walls, carry, sts_max=0,
                 sts_switch=math.inf):
    """:func:`advance` that continues the step loop of an earlier call: ``carry`` (CARRY floats,
    zeros at the start of a segment) holds the loop's state (the rates of the last stage, the
    relaxation rate, the step's shrink factor, the step and rejection counts, the energy removed)
    and is updated, so that a segment advanced in calls of ``max_steps`` takes exactly the steps of
    one call (the caller returns to Python between calls, where Ctrl-C is honoured); the removed
    energy returned is the segment's so far, summed in the order of one call. A step ``shrink`` below
    MIN_SHRINK of its stability and accuracy limits that still leaves the fluid range is a
    collapse: status COLLAPSE with the cell of the last rejected step.

    Diffusion: a step whose hyperbolic limit is more than ``sts_switch`` times the explicit
    diffusion limit (and ``sts_max`` > 0) is the split step
        sink(dt/2) -> D(dt/2) -> SSP-RK2 of the hyperbolic fluxes (dt) -> D(dt/2) -> sink(dt/2)
    with D the diffusive fluxes super-time-stepped by RKL2 (:func:`diffusion_sts`, at most sts_max
    stages), so that dt is set by the acoustic CFL and the accuracy; the other steps treat the
    diffusive fluxes explicitly inside the SSP-RK2 stages. Both are second order; a step whose
    result leaves the fluid range is rejected either way."""
    nv = U.shape[0]
    nw = nd + 3
    W = np.zeros((nw,) + U.shape[1:])
    C = np.zeros((NCOEF,) + U.shape[1:])
    dU = np.zeros(U.shape)
    U0 = np.empty(U.shape)
    U1 = np.empty(U.shape)
    # RKL2's work arrays (Y_0, Y_{j-1}, Y_{j-2}, L(Y_0), L(Y_{j-1})), allocated only when used
    ns = 1 if sts_max > 0 and viscous else 0
    sts_shape = (nv * ns, U.shape[1] * ns, U.shape[2] * ns, U.shape[3] * ns)
    Y0, Ya, Yb = np.empty(sts_shape), np.empty(sts_shape), np.empty(sts_shape)
    L0, Lj = np.zeros(sts_shape), np.zeros(sts_shape)
    wl, wr = np.empty(nw), np.empty(nw)
    fl, fr, flux = np.empty(nv), np.empty(nv), np.empty(nv)
    full = BOTH if viscous else HYPERBOLIC
    light, haff, b_per_coef = sink_setup(rot, sink)  # (haff: Haff's step is the sink: hydro_cells)
    steps = 0
    rejected = 0
    removed = 0.0
    dt_min, dt_max = math.inf, 0.0
    fi, fj, fk = -1, -1, -1  # the cell of the last rejected step
    if carry[0] > 0.0:  # continue the loop of the call before
        amax, dmax, rmax, shrink = carry[1], carry[2], carry[3], carry[4]
        done, undone, removed = carry[5], carry[6], carry[7]
    else:
        rmax = rate0
        amax, dmax = 0.0, 0.0
        if dt_fixed <= 0.0 or ns > 0:  # (a fixed explicit step needs neither)
            if rmax <= 0.0:  # the local relaxation rate of the start (a step of length 0 changes nothing)
                rmax = sink_half(U, 0.0, nd, ncomp, rot, rho, sink, g, n)[1]
            # the rates of the state for the first step; later the rates of the second RK stage
            amax, dmax = stage(U, W, C, dU, nd, ncomp, rot, n_dof, rho, h, g, n, periodic, full,
                                transport, walls, wl, wr, fl, fr, flux)
        shrink = 1.0
        done, undone = 0.0, 0.0  # steps and rejections of the segment before this call
    while t < t_end * (1.0 - 1e-14) and steps < max_steps:
        dt, sts = step_length(t, t_end, amax, dmax, rmax, shrink, dt_fixed, cfl, cfl_diff, accuracy, viscous, ns,
                              sts_max, sts_switch)
        U0[...] = U
        rem1, r1 = sink_half(U, 0.5 * dt, nd, ncomp, rot, rho, sink, g, n)
        status = OK
        too_long = False
        ta, td = amax, dmax  # the rates that show a step too long (its retry's limits)
        part = full
        if sts:
            part = HYPERBOLIC
            s1, td = diffusion_sts(U, 0.5 * dt, cfl_diff, sts_max, Y0, Ya, Yb, L0, Lj, W, C, nd, ncomp, rot,
                                   n_dof, rho, h, g, n, periodic, transport, walls, wl, wr, fl, fr, flux)
            too_long = s1 > sts_max
            if not too_long:
                status, ci, cj, ck = check_state(U, nd, ncomp, rot, rho, packing, g, n)
        if status == OK and not too_long:
            # SSP-RK2 (Heun): U1 = U + dt L(U); U = (U + U1 + dt L(U1)) / 2
            ta, td = stage(U, W, C, dU, nd, ncomp, rot, n_dof, rho, h, g, n, periodic, part,
                            transport, walls, wl, wr, fl, fr, flux)
            too_long = dt_fixed <= 0.0 and (dt * ta > 1.5 * cfl or
                                            (viscous and not sts and dt * (td + ta) > 1.5 * cfl_diff))
        rem2 = 0.0
        r2 = 0.0
        a2, d2 = amax, dmax
        if status == OK and not too_long:
            ok = rk_update(U, U1, dU, dt, False, nd, rot, rho, packing, g, n)  # U1 = U + dt dU
            status, ci, cj, ck = _status(ok, U1, nd, ncomp, rot, rho, packing, g, n)
        if status == OK and not too_long:
            a2, d2 = stage(U1, W, C, dU, nd, ncomp, rot, n_dof, rho, h, g, n, periodic, part,
                            transport, walls, wl, wr, fl, fr, flux)
            if haff and not sts:  # U = (U + U1 + dt dU)/2, the half sink and the check in one pass
                rem2, r2, ok = average_haff_sink(U, U1, dU, dt, 0.5 * dt, nd, ncomp, rho, light, b_per_coef,
                                                 packing, g, n)
                status, ci, cj, ck = _status(ok, U, nd, ncomp, rot, rho, packing, g, n)
            else:
                ok = rk_update(U, U1, dU, dt, True, nd, rot, rho, packing, g, n)  # U = (U + U1 + dt dU)/2
                status, ci, cj, ck = _status(ok, U, nd, ncomp, rot, rho, packing, g, n)
                if status == OK and sts:
                    s2, d2 = diffusion_sts(U, 0.5 * dt, cfl_diff, sts_max, Y0, Ya, Yb, L0, Lj, W, C, nd, ncomp,
                                           rot, n_dof, rho, h, g, n, periodic, transport, walls, wl, wr, fl, fr,
                                           flux)
                    if s2 > sts_max:
                        too_long = True
                        ta, td = a2, d2
                    else:
                        status, ci, cj, ck = check_state(U, nd, ncomp, rot, rho, packing, g, n)
                if status == OK and not too_long:
                    rem2, r2, ok = sink_checked(U, 0.5 * dt, nd, ncomp, rot, rho, packing, sink, g, n)
                    status, ci, cj, ck = _status(ok, U, nd, ncomp, rot, rho, packing, g, n)
        if status == PACKING:
            return t, steps, rejected, removed, PACKING, ci, cj, ck, dt_min, dt_max
        if status != OK or too_long:
            # reject: restore and retry with a shorter step (never clip)
            U[...] = U0
            rejected += 1
            if status != OK:
                fi, fj, fk = ci, cj, ck
            if dt_fixed > 0.0 or rejected + undone > 60 + steps + done:
                return t, steps, rejected, removed, BAD_STATE, ci, cj, ck, dt_min, dt_max
            if too_long:
                amax, dmax = ta, td
            else:
                shrink *= 0.5
                if shrink < MIN_SHRINK:
                    return t, steps, rejected, removed, COLLAPSE, fi, fj, fk, dt_min, dt_max
            continue
        amax, dmax = a2, d2
        removed += rem1 + rem2
        rmax = max(r1, r2)
        t += dt
        steps += 1
        dt_min, dt_max = min(dt_min, dt), max(dt_max, dt)
        shrink = min(1.0, 2.0 * shrink)
    carry[0], carry[1], carry[2], carry[3], carry[4] = 1.0, amax, dmax, rmax, shrink
    carry[5], carry[6], carry[7] = done + steps, undone + rejected, removed
    status = OK if t >= t_end * (1.0 - 1e-14) else MAX_STEPS
    return t, steps, rejected, removed, status, -1, -1, -1, dt_min, dt_max


@kernel(error_model=ERROR_MODEL)
def add_sink_rates(U, dU, nd, ncomp, rot, rho, sink, g, n):
    """dU += the sink as a source (dE/dt = (N/2) m dTheta_T/dt, dR/dt = rot m dTheta_R/dt), for
    py-pde's own steppers (the "hydro" solver splits the sink off and steps it exactly)."""
    light = _CoefArgs(sink.radial, sink.diameter)
    for i in range(g[0], g[0] + n[0]):
        for j in range(g[1], g[1] + n[1]):
            for k in range(g[2], g[2] + n[2]):
                m = U[0, i, j, k]
                ke = 0.0
                for c in range(nd):
                    ke += U[1 + c, i, j, k] * U[1 + c, i, j, k]
                th = (U[nd + 1, i, j, k] - 0.5 * ke / m) / (ncomp * m)
                tr = U[nd + 2, i, j, k] / (rot * m) if rot > 0.0 else 0.0
                coef = collision_coefficient_kernel(m / rho, light)
                r_t, r_r = homogeneous_rates(th, tr, coef, sink)
                dU[nd + 1, i, j, k] += ncomp * m * r_t
                if rot > 0.0:
                    dU[nd + 2, i, j, k] += rot * m * r_r


@kernel(error_model=ERROR_MODEL)
def mach_max(U, nd, ncomp, rho, transport, g, n):
    """The largest Mach number |u|/c over the interior cells (c the closures' sound speed)."""
    out = 0.0
    for i in range(g[0], g[0] + n[0]):
        for j in range(g[1], g[1] + n[1]):
            for k in range(g[2], g[2] + n[2]):
                m = U[0, i, j, k]
                ke = 0.0
                for c in range(nd):
                    ke += U[1 + c, i, j, k] * U[1 + c, i, j, k]
                u2 = ke / (m * m)
                th = (U[nd + 1, i, j, k] - 0.5 * ke / m) / (ncomp * m)
                c2 = transport_hats(m / rho, transport)[1] * th
                out = max(out, math.sqrt(u2 / c2))
    return out


@kernel(error_model=ERROR_MODEL)
def pad_into(data, U, g, n):
    """U's valid cells = data (nvar, n0, n1, n2), the ghost layers g[axis] deep left as they are.
    A loop, not a slice assignment: numba compiles the broadcast's error path for seconds in
    every process that meets one (py-pde compiles the rate that calls this per PDE)."""
    for v in range(data.shape[0]):
        for i in range(n[0]):
            for j in range(n[1]):
                for k in range(n[2]):
                    U[v, g[0] + i, g[1] + j, g[2] + k] = data[v, i, j, k]


@kernel(error_model=ERROR_MODEL)
def unpad(dU, out, g, n):
    """out (nvar, n0, n1, n2) = the valid cells of dU (see pad_into)."""
    for v in range(out.shape[0]):
        for i in range(n[0]):
            for j in range(n[1]):
                for k in range(n[2]):
                    out[v, i, j, k] = dU[v, g[0] + i, g[1] + j, g[2] + k]
