"""Hand-written numba kernels of the hydrodynamic step for 1D and 3D periodic grids (benchmark references).

    OMP_WAIT_POLICY=passive taskset -c 1 python benchmarks/bench_hydro_hand.py [--quick]

The companions of benchmarks/bench_hydro.py's 2D ``hand_steps``: the SAME scheme as the package's
continuum.discretisation.hydro_kernels.advance, written independently (none of hydro_kernels'
functions inside), on plain arrays with the dimension literal in the code:
    sink(dt/2) -> SSP-RK2 (Heun) of the transport operator L -> sink(dt/2)
* L: the primitives (m, u, Theta_T) and the closures' p_hat, c^2/Theta MC-reconstructed per axis,
  HLL with Davis speeds u_n -+ c, the centred viscous stress
      tau_ab = eta (d_a u_b + d_b u_a) + (zeta - (2/N) eta) div u delta_ab
  (N the particles' translational dof: a 1D grid of spheres has N = 3, ncomp = N/2 = 1.5; the
  derivatives normal to the face a difference of the two cells, the tangential ones the average
  of the two cells' central differences, 0.25 (4-cell difference)/h_b), its work, the heat flux
  kappa_hat grad psi (closures.conductivity.flux_potential) and the density-gradient heat flux
  -mu_phi grad phi; the closures per cell (closures.transport.transport_hats / transport_density_heat).
* the sink: Haff's exact step (closures.kernels.haff_step) with b = (b/coef) coef(phi), a model
  with constant X and no Theta_R (SinkArgs.constant_x);
* the state checks m > 0, Theta_T > 0 after each stage, fused into the updates.
The MC limiter: textbook branches in 1D, branch-free in 3D (as the package; both forms give the
same values). One step equals the package's to round-off (tests/test_bench_hydro_hand.py).

:func:`main` times, for 1D 8192 cells (:func:`periodic_1d_problem`, hot_slab) and 3D 32^3 (clustering_3d), the
package's advance with a fixed dt against the hand kernel, on the start state (evolving from call
to call) and on a 5 % cell-to-cell perturbation ("rough", restored per call, at most 16 steps),
with bench_hydro.time_steps. Nothing about time is asserted anywhere.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO))

import numba as nb  # noqa: E402
import numpy as np  # noqa: E402
import pde  # noqa: E402

from benchmarks.bench_hydro import JIT, _b_per_coef, _first_dt, _hll, _mc, perturbed_state, time_steps  # noqa: E402
from closures.conductivity import flux_potential  # noqa: E402
from closures.kernels import collision_coefficient_kernel, haff_step  # noqa: E402
from closures.transport import transport_density_heat, transport_hats  # noqa: E402
from continuum.discretisation import hydro_kernels as hk  # noqa: E402
from continuum.equations.hydro import HydroPDE, build_hydro_problem  # noqa: E402

COMMAND = "OMP_WAIT_POLICY=passive taskset -c 1 python benchmarks/bench_hydro_hand.py"


# ---------------------------------------------------------------------------------------------
# 1D periodic: U (3, nx) = (m, m u, E); P (10, nx + 4) = m, u, Theta, p_hat, c^2/Theta, eta, zeta,
# kappa_hat, psi, mu_phi with two periodic ghost cells each side
# ---------------------------------------------------------------------------------------------
@nb.njit(inline="always", **JIT)
def _mc_branch(a, b):
    # the textbook monotonized-central slope: in a 1D profile the branches predict
    s = 0.0
    if not a * b <= 0.0:  # (a NaN passes, to be rejected by the state checks)
        s = 0.5 * (a + b)
        lim = 2.0 * min(abs(a), abs(b))
        if abs(s) > lim:
            s = lim if s > 0.0 else -lim
    return s


@nb.njit(inline="always", **JIT)
def _lr1(P, v, i):
    """MC-limited values left and right of the face between padded cells i-1 and i."""
    wll = P[v, i - 2]
    wl = P[v, i - 1]
    wr = P[v, i]
    wrr = P[v, i + 1]
    dc = wr - wl
    return wl + 0.5 * _mc_branch(wl - wll, dc), wr - 0.5 * _mc_branch(dc, wrr - wr)


@nb.njit(inline="always", **JIT)
def _face1(P, i, hx, ncomp, two_n, rho):
    """(mass, momentum, energy) flux through the face between padded cells i-1 and i [per m^2 s]."""
    ml, mr = _lr1(P, 0, i)
    ul, ur = _lr1(P, 1, i)
    thl, thr = _lr1(P, 2, i)
    phl, phr = _lr1(P, 3, i)
    c2l, c2r = _lr1(P, 4, i)
    pl, pr = phl * thl, phr * thr
    cl = math.sqrt(max(c2l * thl, 0.0))
    cr = math.sqrt(max(c2r * thr, 0.0))
    s_l = min(ul - cl, ur - cr)
    s_r = max(ul + cl, ur + cr)
    el = 0.5 * ml * (ul * ul) + ncomp * ml * thl
    er = 0.5 * mr * (ur * ur) + ncomp * mr * thr
    f0 = _hll(ml * ul, mr * ur, ml, mr, s_l, s_r)
    f1 = _hll(ml * ul * ul + pl, mr * ur * ur + pr, ml * ul, mr * ur, s_l, s_r)
    fe = _hll(ul * (el + pl), ur * (er + pr), el, er, s_l, s_r)
    il = i - 1
    eta = 0.5 * (P[5, il] + P[5, i])
    zeta = 0.5 * (P[6, il] + P[6, i])
    kap = 0.5 * (P[7, il] + P[7, i])
    du = (P[1, i] - P[1, il]) / hx
    tau = eta * (du + du) + (zeta - two_n * eta) * du
    fe = fe - tau * 0.5 * (P[1, il] + P[1, i]) - kap * (P[8, i] - P[8, il]) / hx
    fe -= 0.5 * (P[9, il] + P[9, i]) * (P[0, i] - P[0, il]) / hx / rho
    return f0, f1 - tau, fe


@nb.njit(**JIT)
def hand_stage_1d(U, P, dU, hx, ncomp, two_n, rho, targs):
    """dU = L(U) on an nx periodic grid (U, dU: (3, nx); P: (10, nx + 4)). Returns (max wave rate
    (|u| + c)/h, max diffusion rate 2 D/h^2) [1/s] of U as the package's cell_coefficients."""
    nx = U.shape[1]
    amax = 0.0
    dmax = 0.0
    inv2 = 1.0 / (hx * hx)
    for i in range(nx):
        m = U[0, i]
        u = U[1, i] / m
        th = (U[2, i] - 0.5 * (u * U[1, i])) / (ncomp * m)
        ph, c2, eta_h, zeta_h, kap_h = transport_hats(m / rho, targs)
        sq = math.sqrt(abs(th))
        a = i + 2
        P[0, a] = m
        P[1, a] = u
        P[2, a] = th
        P[3, a] = ph
        P[4, a] = c2
        P[5, a] = eta_h * sq
        P[6, a] = zeta_h * sq
        P[7, a] = kap_h
        P[8, a] = flux_potential(th)
        P[9, a] = transport_density_heat(m / rho, targs)[1] * th * sq
        c = math.sqrt(c2 * abs(th))
        amax = max(amax, (abs(u) + c) / hx)
        dmax = max(dmax, 2.0 * max((2.0 * eta_h + zeta_h) * sq / m, kap_h * sq / (ncomp * m)) * inv2)
    for v in range(10):
        for g in range(2):
            P[v, g] = P[v, nx + g]
            P[v, nx + 2 + g] = P[v, 2 + g]
    inv = 1.0 / hx
    f0, f1, fe = _face1(P, 2, hx, ncomp, two_n, rho)  # the face left of cell 0
    for i in range(nx):
        g0, g1, ge = _face1(P, i + 3, hx, ncomp, two_n, rho)
        dU[0, i] = f0 * inv - g0 * inv
        dU[1, i] = f1 * inv - g1 * inv
        dU[2, i] = fe * inv - ge * inv
        f0, f1, fe = g0, g1, ge
    return amax, dmax


@nb.njit(**JIT)
def hand_sink_1d(U, dt, ncomp, rho, b_per_coef, coef_args):
    """Haff's exact step of dt in every cell at frozen m and u; returns the min Theta_T [m^2/s^2]."""
    tmin = math.inf
    for i in range(U.shape[1]):
        m = U[0, i]
        ke = 0.5 * (U[1, i] * U[1, i]) / m
        th = (U[2, i] - ke) / (ncomp * m)
        b = b_per_coef * collision_coefficient_kernel(m / rho, coef_args)
        thn = haff_step(th, math.sqrt(th), b, dt)
        U[2, i] = ke + ncomp * m * thn
        tmin = min(tmin, thn)
    return tmin


@nb.njit(**JIT)
def hand_steps_1d(U, dt, nsteps, hx, ncomp, two_n, rho, targs, b_per_coef, coef_args):
    """nsteps of sink(dt/2), SSP-RK2 of L, sink(dt/2) on U (3, nx) in place, with the package's
    checks (m > 0, Theta > 0 after each stage, fused into the updates). Returns the number of
    steps done (fewer if a state check failed; U is then the state before the failed step)."""
    nx = U.shape[1]
    P = np.zeros((10, nx + 4))
    dU = np.empty_like(U)
    U0 = np.empty_like(U)
    U1 = np.empty_like(U)
    for s in range(nsteps):
        U0[...] = U
        hand_sink_1d(U, 0.5 * dt, ncomp, rho, b_per_coef, coef_args)
        hand_stage_1d(U, P, dU, hx, ncomp, two_n, rho, targs)
        ok = True
        for i in range(nx):
            for v in range(3):
                U1[v, i] = U[v, i] + dt * dU[v, i]
            m = U1[0, i]
            ok &= m > 0.0 and U1[2, i] - 0.5 * (U1[1, i] * U1[1, i]) / m > 0.0
        if not ok:
            U[...] = U0
            return s
        hand_stage_1d(U1, P, dU, hx, ncomp, two_n, rho, targs)
        for i in range(nx):
            for v in range(3):
                U[v, i] = 0.5 * (U[v, i] + U1[v, i] + dt * dU[v, i])
            m = U[0, i]
            ok &= m > 0.0 and U[2, i] - 0.5 * (U[1, i] * U[1, i]) / m > 0.0
        if not ok or not hand_sink_1d(U, 0.5 * dt, ncomp, rho, b_per_coef, coef_args) > 0.0:
            U[...] = U0
            return s
    return nsteps


# ---------------------------------------------------------------------------------------------
# 3D periodic: U (5, nx, ny, nz) = (m, m u_x, m u_y, m u_z, E); P (12, nx + 4, ny + 4, nz + 4) =
# m, u_x, u_y, u_z, Theta, p_hat, c^2/Theta, eta, zeta, kappa_hat, psi, mu_phi
# ---------------------------------------------------------------------------------------------
@nb.njit(inline="always", **JIT)
def _lr3(P, v, i, j, k, di, dj, dk):
    """MC-limited (branch-free) values left and right of the face between cells (i-di, j-dj, k-dk) and (i, j, k)."""
    wll = P[v, i - 2 * di, j - 2 * dj, k - 2 * dk]
    wl = P[v, i - di, j - dj, k - dk]
    wr = P[v, i, j, k]
    wrr = P[v, i + di, j + dj, k + dk]
    dc = wr - wl
    return wl + 0.5 * _mc(wl - wll, dc), wr - 0.5 * _mc(dc, wrr - wr)


@nb.njit(inline="always", **JIT)
def _grad3(P, v, i, j, k, di, dj, dk, bi, bj, bk, h_b):
    """d P[v] / d x_b at the face normal (di, dj, dk) between (i-di, j-dj, k-dk) and (i, j, k),
    b the unit offset (bi, bj, bk) of spacing h_b: the two cells' difference along the normal, the
    average of the two cells' central differences along a tangent."""
    il, jl, kl = i - di, j - dj, k - dk
    if bi == di and bj == dj and bk == dk:
        return (P[v, i, j, k] - P[v, il, jl, kl]) / h_b
    return 0.25 * (P[v, i + bi, j + bj, k + bk] - P[v, i - bi, j - bj, k - bk]
                   + P[v, il + bi, jl + bj, kl + bk] - P[v, il - bi, jl - bj, kl - bk]) / h_b


@nb.njit(inline="always", **JIT)
def _face3(P, i, j, k, di, dj, dk, hx, hy, hz, ncomp, two_n, rho):
    """(mass, momentum x, y, z, energy) flux through the face normal (di, dj, dk) between padded
    cells (i-di, j-dj, k-dk) and (i, j, k) [per m^2 s]: HLL of the MC-reconstructed primitives, minus
    the centred viscous stress, its work and the heat fluxes."""
    ml, mr = _lr3(P, 0, i, j, k, di, dj, dk)
    uxl, uxr = _lr3(P, 1, i, j, k, di, dj, dk)
    uyl, uyr = _lr3(P, 2, i, j, k, di, dj, dk)
    uzl, uzr = _lr3(P, 3, i, j, k, di, dj, dk)
    thl, thr = _lr3(P, 4, i, j, k, di, dj, dk)
    phl, phr = _lr3(P, 5, i, j, k, di, dj, dk)
    c2l, c2r = _lr3(P, 6, i, j, k, di, dj, dk)
    pl, pr = phl * thl, phr * thr
    if di == 1:
        unl, unr, n_v, h_n = uxl, uxr, 1, hx
    elif dj == 1:
        unl, unr, n_v, h_n = uyl, uyr, 2, hy
    else:
        unl, unr, n_v, h_n = uzl, uzr, 3, hz
    cl = math.sqrt(max(c2l * thl, 0.0))
    cr = math.sqrt(max(c2r * thr, 0.0))
    s_l = min(unl - cl, unr - cr)
    s_r = max(unl + cl, unr + cr)
    el = 0.5 * ml * (uxl * uxl + uyl * uyl + uzl * uzl) + ncomp * ml * thl
    er = 0.5 * mr * (uxr * uxr + uyr * uyr + uzr * uzr) + ncomp * mr * thr
    jl, jr = ml * unl, mr * unr  # normal mass fluxes
    f0 = _hll(jl, jr, ml, mr, s_l, s_r)
    fx = _hll(jl * uxl + (pl if di == 1 else 0.0), jr * uxr + (pr if di == 1 else 0.0), ml * uxl, mr * uxr, s_l, s_r)
    fy = _hll(jl * uyl + (pl if dj == 1 else 0.0), jr * uyr + (pr if dj == 1 else 0.0), ml * uyl, mr * uyr, s_l, s_r)
    fz = _hll(jl * uzl + (pl if dk == 1 else 0.0), jr * uzr + (pr if dk == 1 else 0.0), ml * uzl, mr * uzr, s_l, s_r)
    fe = _hll(unl * (el + pl), unr * (er + pr), el, er, s_l, s_r)
    # centred viscous stress: G_cb = d u_c / d x_b at the face
    il, jl_, kl = i - di, j - dj, k - dk
    eta = 0.5 * (P[7, il, jl_, kl] + P[7, i, j, k])
    zeta = 0.5 * (P[8, il, jl_, kl] + P[8, i, j, k])
    kap = 0.5 * (P[9, il, jl_, kl] + P[9, i, j, k])
    gxx = _grad3(P, 1, i, j, k, di, dj, dk, 1, 0, 0, hx)
    gyy = _grad3(P, 2, i, j, k, di, dj, dk, 0, 1, 0, hy)
    gzz = _grad3(P, 3, i, j, k, di, dj, dk, 0, 0, 1, hz)
    div = gxx + gyy + gzz
    # d u_c / d n and d u_n / d x_c for c = x, y, z
    gxn = _grad3(P, 1, i, j, k, di, dj, dk, di, dj, dk, h_n)
    gyn = _grad3(P, 2, i, j, k, di, dj, dk, di, dj, dk, h_n)
    gzn = _grad3(P, 3, i, j, k, di, dj, dk, di, dj, dk, h_n)
    gnx = _grad3(P, n_v, i, j, k, di, dj, dk, 1, 0, 0, hx)
    gny = _grad3(P, n_v, i, j, k, di, dj, dk, 0, 1, 0, hy)
    gnz = _grad3(P, n_v, i, j, k, di, dj, dk, 0, 0, 1, hz)
    lam = zeta - two_n * eta
    tx = eta * (gxn + gnx) + (lam * div if di == 1 else 0.0)
    ty = eta * (gyn + gny) + (lam * div if dj == 1 else 0.0)
    tz = eta * (gzn + gnz) + (lam * div if dk == 1 else 0.0)
    work = (tx * 0.5 * (P[1, il, jl_, kl] + P[1, i, j, k]) + ty * 0.5 * (P[2, il, jl_, kl] + P[2, i, j, k])
            + tz * 0.5 * (P[3, il, jl_, kl] + P[3, i, j, k]))
    fe = fe - work - kap * (P[10, i, j, k] - P[10, il, jl_, kl]) / h_n
    fe -= 0.5 * (P[11, il, jl_, kl] + P[11, i, j, k]) * (P[0, i, j, k] - P[0, il, jl_, kl]) / h_n / rho
    return f0, fx - tx, fy - ty, fz - tz, fe


@nb.njit(**JIT)
def hand_stage_3d(U, P, dU, hx, hy, hz, ncomp, two_n, rho, targs):
    """dU = L(U) on an nx x ny x nz periodic grid (U, dU: (5, nx, ny, nz); P: (12, nx+4, ny+4, nz+4)).
    Returns (max wave rate, max diffusion rate) [1/s] of U as the package's cell_coefficients."""
    nx, ny, nz = U.shape[1], U.shape[2], U.shape[3]
    amax = 0.0
    dmax = 0.0
    inv2 = 1.0 / (hx * hx) + 1.0 / (hy * hy) + 1.0 / (hz * hz)
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                m = U[0, i, j, k]
                ux = U[1, i, j, k] / m
                uy = U[2, i, j, k] / m
                uz = U[3, i, j, k] / m
                th = (U[4, i, j, k] - 0.5 * (ux * U[1, i, j, k] + uy * U[2, i, j, k] + uz * U[3, i, j, k])) / (ncomp * m)
                ph, c2, eta_h, zeta_h, kap_h = transport_hats(m / rho, targs)
                sq = math.sqrt(abs(th))
                a, b, c_ = i + 2, j + 2, k + 2
                P[0, a, b, c_] = m
                P[1, a, b, c_] = ux
                P[2, a, b, c_] = uy
                P[3, a, b, c_] = uz
                P[4, a, b, c_] = th
                P[5, a, b, c_] = ph
                P[6, a, b, c_] = c2
                P[7, a, b, c_] = eta_h * sq
                P[8, a, b, c_] = zeta_h * sq
                P[9, a, b, c_] = kap_h
                P[10, a, b, c_] = flux_potential(th)
                P[11, a, b, c_] = transport_density_heat(m / rho, targs)[1] * th * sq
                c = math.sqrt(c2 * abs(th))
                amax = max(amax, (abs(ux) + c) / hx + (abs(uy) + c) / hy + (abs(uz) + c) / hz)
                dmax = max(dmax, 2.0 * max((2.0 * eta_h + zeta_h) * sq / m, kap_h * sq / (ncomp * m)) * inv2)
    # periodic ghosts: x slabs over the interior (y, z), y slabs over all x and interior z, z slabs
    # over all (x, y): edges and corners too (the tangential differences of the faces reach them)
    for v in range(12):
        for g in range(2):
            for j in range(2, ny + 2):
                for k in range(2, nz + 2):
                    P[v, g, j, k] = P[v, nx + g, j, k]
                    P[v, nx + 2 + g, j, k] = P[v, 2 + g, j, k]
        for i in range(nx + 4):
            for g in range(2):
                for k in range(2, nz + 2):
                    P[v, i, g, k] = P[v, i, ny + g, k]
                    P[v, i, ny + 2 + g, k] = P[v, i, 2 + g, k]
        for i in range(nx + 4):
            for j in range(ny + 4):
                for g in range(2):
                    P[v, i, j, g] = P[v, i, j, nz + g]
                    P[v, i, j, nz + 2 + g] = P[v, i, j, 2 + g]
    for v in range(5):
        for i in range(nx):
            for j in range(ny):
                for k in range(nz):
                    dU[v, i, j, k] = 0.0
    ix, iy, iz = 1.0 / hx, 1.0 / hy, 1.0 / hz
    for i in range(nx + 1):  # x faces between i-1 and i
        for j in range(ny):
            for k in range(nz):
                f = _face3(P, i + 2, j + 2, k + 2, 1, 0, 0, hx, hy, hz, ncomp, two_n, rho)
                for v in range(5):
                    if i < nx:
                        dU[v, i, j, k] += f[v] * ix
                    if i > 0:
                        dU[v, i - 1, j, k] -= f[v] * ix
    for i in range(nx):  # y faces
        for j in range(ny + 1):
            for k in range(nz):
                f = _face3(P, i + 2, j + 2, k + 2, 0, 1, 0, hx, hy, hz, ncomp, two_n, rho)
                for v in range(5):
                    if j < ny:
                        dU[v, i, j, k] += f[v] * iy
                    if j > 0:
                        dU[v, i, j - 1, k] -= f[v] * iy
    for i in range(nx):  # z faces
        for j in range(ny):
            for k in range(nz + 1):
                f = _face3(P, i + 2, j + 2, k + 2, 0, 0, 1, hx, hy, hz, ncomp, two_n, rho)
                for v in range(5):
                    if k < nz:
                        dU[v, i, j, k] += f[v] * iz
                    if k > 0:
                        dU[v, i, j, k - 1] -= f[v] * iz
    return amax, dmax


@nb.njit(**JIT)
def hand_sink_3d(U, dt, ncomp, rho, b_per_coef, coef_args):
    """Haff's exact step of dt in every cell at frozen m and u; returns the min Theta_T [m^2/s^2]."""
    tmin = math.inf
    for i in range(U.shape[1]):
        for j in range(U.shape[2]):
            for k in range(U.shape[3]):
                m = U[0, i, j, k]
                ke = 0.5 * (U[1, i, j, k] * U[1, i, j, k] + U[2, i, j, k] * U[2, i, j, k]
                            + U[3, i, j, k] * U[3, i, j, k]) / m
                th = (U[4, i, j, k] - ke) / (ncomp * m)
                b = b_per_coef * collision_coefficient_kernel(m / rho, coef_args)
                thn = haff_step(th, math.sqrt(th), b, dt)
                U[4, i, j, k] = ke + ncomp * m * thn
                tmin = min(tmin, thn)
    return tmin


@nb.njit(inline="always", **JIT)
def _ok3(X, i, j, k):
    m = X[0, i, j, k]
    return m > 0.0 and X[4, i, j, k] - 0.5 * (X[1, i, j, k] ** 2 + X[2, i, j, k] ** 2 + X[3, i, j, k] ** 2) / m > 0.0


@nb.njit(**JIT)
def hand_steps_3d(U, dt, nsteps, hx, hy, hz, ncomp, two_n, rho, targs, b_per_coef, coef_args):
    """nsteps of sink(dt/2), SSP-RK2 of L, sink(dt/2) on U (5, nx, ny, nz) in place, with the
    package's checks fused into the updates. Returns the number of steps done (fewer if a state
    check failed; U is then the state before the failed step)."""
    nx, ny, nz = U.shape[1], U.shape[2], U.shape[3]
    P = np.zeros((12, nx + 4, ny + 4, nz + 4))
    dU = np.empty_like(U)
    U0 = np.empty_like(U)
    U1 = np.empty_like(U)
    for s in range(nsteps):
        U0[...] = U
        hand_sink_3d(U, 0.5 * dt, ncomp, rho, b_per_coef, coef_args)
        hand_stage_3d(U, P, dU, hx, hy, hz, ncomp, two_n, rho, targs)
        ok = True
        for i in range(nx):
            for j in range(ny):
                for k in range(nz):
                    for v in range(5):
                        U1[v, i, j, k] = U[v, i, j, k] + dt * dU[v, i, j, k]
                    ok &= _ok3(U1, i, j, k)
        if not ok:
            U[...] = U0
            return s
        hand_stage_3d(U1, P, dU, hx, hy, hz, ncomp, two_n, rho, targs)
        for i in range(nx):
            for j in range(ny):
                for k in range(nz):
                    for v in range(5):
                        U[v, i, j, k] = 0.5 * (U[v, i, j, k] + U1[v, i, j, k] + dt * dU[v, i, j, k])
                    ok &= _ok3(U, i, j, k)
        if not ok or not hand_sink_3d(U, 0.5 * dt, ncomp, rho, b_per_coef, coef_args) > 0.0:
            U[...] = U0
            return s
    return nsteps


# ---------------------------------------------------------------------------------------------
# arguments, problems, candidates
# ---------------------------------------------------------------------------------------------
def _refuse(problem, nd):
    pr = problem
    if pr.nd != nd or not all(pr.periodic[:nd]) or pr.rotating or not pr.sink.constant_x:
        raise ValueError(f"the hand kernel is written for {nd}D periodic grids, no Theta_R, constant X")


def _sink_args(pr):
    return float(_b_per_coef(pr.sink)), hk._CoefArgs(pr.sink.radial, pr.sink.diameter)


def hand_arguments_1d(problem):
    """(hx, ncomp, 2/N, rho, transport record, b/coef, collision-coefficient record) of
    :func:`hand_steps_1d` for a 1D periodic HydroProblem without Theta_R and with constant X."""
    _refuse(problem, 1)
    pr = problem
    return (float(pr.h[0]), float(pr.ncomp), 2.0 / pr.n_dof, float(pr.rho), pr.transport_args) + _sink_args(pr)


def hand_arguments_3d(problem):
    """(hx, hy, hz, ncomp, 2/N, rho, transport record, b/coef, collision-coefficient record) of
    :func:`hand_steps_3d` for a 3D periodic HydroProblem without Theta_R and with constant X."""
    _refuse(problem, 3)
    pr = problem
    return ((float(pr.h[0]), float(pr.h[1]), float(pr.h[2]), float(pr.ncomp), 2.0 / pr.n_dof, float(pr.rho),
             pr.transport_args) + _sink_args(pr))


def hand_kernel(problem):
    """(hand_steps of the problem's dimension, its arguments): bench_hydro.hand_steps in 2D."""
    if problem.nd == 1:
        return hand_steps_1d, hand_arguments_1d(problem)
    if problem.nd == 3:
        return hand_steps_3d, hand_arguments_3d(problem)
    from benchmarks.bench_hydro import hand_arguments, hand_steps
    return hand_steps, hand_arguments(problem)


def periodic_1d_problem(cells, seed=1):
    """A 1D periodic HydroProblem of ``cells`` cells: clustering_3d's gas (steel spheres, Model I,
    constant e, phi 0.1, its Theta_T0, its cell size) on a line, N = 3 translational dof, from
    clustering_3d's kind of smooth random velocity (rms 0.05 sqrt(Theta_T0)), as
    tests/test_hydro_linear.py builds its 1D periodic problems (build_hydro_problem)."""
    from cases.scenes import _random_velocity, clustering_3d

    scene = clustering_3d(cells=48, level="hydrodynamic", seed=seed)
    h = scene.box[0][1] / 48  # the 3D scene's default cell (two mean free paths)
    length = cells * h
    grid = pde.CartesianGrid([[0.0, length]], [cells], periodic=True)
    th = float(scene.theta_t0)
    u = _random_velocity((0,), length, 0.05 * math.sqrt(th), seed)(grid.cell_coords[..., 0])
    return build_hydro_problem(scene.model, grid, "periodic", scene.phi, th, velocity0=u,
                               transport=scene.transport_closures(th))


def scene_problem(scene_key, n):
    """(HydroPDE, initial state data (nvar, *shape)) of ``scene_key`` at n cells per axis:
    "periodic_1d" (:func:`periodic_1d_problem`) or a scene of cases.scenes at its hydrodynamic level
    ("hot_slab", 1D periodic; "clustering_2d"; "clustering_3d")."""
    if scene_key == "periodic_1d":
        pr = periodic_1d_problem(n)
        eq = HydroPDE(pr)
        return eq, np.asarray(pr.initial_state().data, float)
    from cases import scenes
    kw = {} if scene_key == "hot_slab" else {"level": "hydrodynamic"}  # (hot_slab's field level is hydrodynamic)
    eq, state = getattr(scenes, scene_key)(cells=n, **kw).field_pde()
    return eq, np.asarray(state.data, float)


def hand_run(problem, data, dt, rough):
    """run(m): m hand steps of fixed dt [s] from ``data`` (nvar, *shape): evolving from call to call
    (``rough`` False) or restored to ``data`` before every call (``rough`` True)."""
    steps, args = hand_kernel(problem)
    U = np.ascontiguousarray(np.array(data, float))
    U_start = U.copy()

    def run(m):
        if rough:
            U[...] = U_start
        assert steps(U, dt, m, *args) == m
    return run


def package_run(problem, data, dt, rough, module=hk):
    """run(m): m package steps (hydro_kernels.advance, fixed dt [s]) from ``data``, as hand_run."""
    pr = problem
    U = pr.padded(np.asarray(data, float))
    U_start = U.copy()

    def run(m):
        if rough:
            U[...] = U_start
        res = module.advance(U, 0.0, m * dt, dt, 0.4, 0.8, 0.05, 0.0, 10 ** 9, pr.nd, pr.ncomp, pr.rot,
                             float(pr.n_dof), pr.rho, pr.packing, pr.h, pr.g, pr.n, pr.periodic, True,
                             pr.transport_args, pr.sink, pr.wall_args)
        assert res[4] == hk.OK and res[1] == m, res
    return run


def candidates_hand(scene_key, n, rough, dt=None):
    """({"package": run, "hand": run}, cells, nd, dt) for ``scene_key`` at n cells per axis
    (scene_problem), on its start (``rough`` False) or its 5 % perturbation (bench_hydro.perturbed_state
    amp 0.05, restored per call); dt [s] default: 0.3 of the start's first adaptive step."""
    eq, data = scene_problem(scene_key, n)
    pr = eq.problem
    if dt is None:
        dt = 0.3 * _first_dt(eq, pr.initial_state())
    if rough:
        data = np.asarray(perturbed_state(pr, amp=0.05), float)
    return ({"package": package_run(pr, data, dt, rough), "hand": hand_run(pr, data, dt, rough)},
            int(np.prod(pr.n)), pr.nd, dt)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small grids, few repeats")
    args = ap.parse_args(argv)
    grids = ([("periodic_1d", 512), ("hot_slab", 512), ("clustering_3d", 12)] if args.quick else
             [("periodic_1d", 8192), ("hot_slab", 8192), ("clustering_3d", 32)])
    repeats, target = (2, 0.05) if args.quick else (5, 0.4)
    print(f"command: {COMMAND}" + (" --quick" if args.quick else ""))
    for key, n in grids:
        for rough in (False, True):
            cands, cells, nd, dt = candidates_hand(key, n, rough)
            ns = time_steps(cands, cells, repeats, target, max_steps=16 if rough else 10 ** 9)
            grid = "x".join([str(n)] * nd)
            print(f"{key} {grid} {'rough' if rough else 'start'}: "
                  + ", ".join(f"{c} {v:.1f} ns/cell/step" for c, v in ns.items())
                  + f"; package/hand {ns['package'] / ns['hand']:.2f}", flush=True)


if __name__ == "__main__":
    main()
