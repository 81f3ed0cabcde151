"""A fused, cached explicit stepper for the granular energy equation (serial).

One pass over the grid per step does conduction and dissipation together:
    Theta* = Theta + dt inv_cap sum_faces +-k_f (psi_b - psi_a)   (forward Euler, stencils.py's flux)
    Theta' = Theta* / (1 + b sqrt(Theta) dt / 2)^2                (closures.kernels.haff_step)
    Theta_R' = (Theta_R + dt k G) / (1 + dt k L / (q Theta_T))    (closures.kernels.rotational_step)
with psi the conductivity's flux potential (closures.conductivity.flux_potential_and_root) and
b = (2/N) c_n X coef frozen at the start of the step (closures.kernels.sink_step). The second
line is the exact step of dTheta/dt = -b sqrt(Theta_0) Theta (docs/design.md section 4): positive for
any dt, and the exact Haff step where conduction vanishes; the third takes the spin loss
implicitly and cannot go negative either (Model II). psi is computed once per cell (rolling row
buffers), and its square root serves the dissipation too: one sqrt and one division per cell.
Every coefficient comes from a :class:`continuum.equations.conduction.FieldProblem`; no formula is written here. With uniform coefficients and constant X (2D) the row loop is branch-free and
vectorises (ERROR_MODEL, bits), so a step costs about one vector sqrt plus one vector division
per cell, the divider's throughput (~1.5 ns per cell at 2.6 GHz).

The time step adapts to the cooling gas: dt = min(cfl * 2 / lambda_max, accuracy / r_max)
with lambda_max = max(inv_cap sum_axes 4 kappa_hat / dx^2) sqrt(max Theta) the conduction
operator's spectral bound and r_max the fastest local relaxation rate (cooling b sqrt(Theta),
and the spin relaxation of Model II), so steps grow like 1/sqrt(Theta) as the gas cools.

Boundary ghost cells are set by this module's own cached kernel from the walls' linear ghost
forms Theta_g = alpha Theta_i + beta (FieldProblem.ghosts, stated by each wall) so that the
whole step loop is compiled once and cached on disk: a second run pays no compile time. The
py-pde path (GranularEnergyPDE.make_evolution_rate) stays the reference and the MPI path.
"""

from __future__ import annotations

import math

import numpy as np

from closures._compile import kernel
from closures.conductivity import flux_potential_and_root
from closures.kernels import haff_step, sink_step

from continuum.discretisation import stencils
from continuum.discretisation.floatbits import ERROR_MODEL, FASTMATH, INF_BITS, bits, from_bits
from continuum.errors import SolverFailure
from continuum.steppers.base import (Stepper, conduction_bound_hat, controller_dt, interruptible, is_uniform,
                                     padded_theta, start_rate)

# -- the fused step ---------------------------------------------------------------------
@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _exact_step(c, s, div, icap, b, dt):
    """New Theta_T of one cell: Theta* = c + dt icap div, then closures.kernels.haff_step with
    the square root s = sqrt(c) frozen at the start of the step (b from
    closures.kernels.sink_step, or b = b_const coef)."""
    return haff_step(c + dt * icap * div, s, b, dt)


#: cells per block of the 1D fast path (psi and sqrt of a block stay in L1 for its row loop)
ROW_BLOCK = 1024


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _fill_row(src, psi_row, sq_row):
    for j in range(src.shape[0]):
        psi_row[j], sq_row[j] = flux_potential_and_root(src[j])


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _step_1d(F, G, R, Rn, kx, icap, coef, p, b_const, dt, uni, rot):
    n = F.shape[0] - 2
    # extrema of the new Theta as bit patterns (bits): a NaN or non-positive value is flagged
    imax, imin, rmax = np.int64(0), np.int64(INF_BITS), 0.0
    qmin, qmax = np.int64(INF_BITS), np.int64(0)  # bit-pattern extrema of the new Theta_R
    k0, ic0, co0 = kx[0], icap[0], coef[0]
    if uni and b_const >= 0.0:
        # uniform coefficients and constant X: psi and sqrt(Theta) in one vector pass, then the
        # branch-free row loop of 2D (its x neighbours set to the row itself: psi + psi - 2 psi = 0)
        # (in blocks that stay in L1: one pass over a long row would stream it twice)
        P, S = np.empty(ROW_BLOCK + 2), np.empty(ROW_BLOCK + 2)
        b0, cy, smax = b_const * co0, dt * ic0 * k0, np.int64(0)
        for lo in range(0, n, ROW_BLOCK):
            hi = min(lo + ROW_BLOCK, n) + 2
            _fill_row(F[lo:hi], P[:hi - lo], S[:hi - lo])
            imax, imin, smax = _row_uniform(F[lo:hi], G[lo:hi], P[:hi - lo], P[:hi - lo], P[:hi - lo], S[:hi - lo],
                                            0.0, cy, b0, dt, imax, imin, smax)
        return from_bits(imax), from_bits(imin), b0 * from_bits(smax), from_bits(qmin), from_bits(qmax)
    p_lo = flux_potential_and_root(F[0])[0]
    p_c, s_c = flux_potential_and_root(F[1])
    for i in range(n):
        p_hi, s_hi = flux_potential_and_root(F[i + 2])
        if uni:
            div = k0 * (p_hi + p_lo - 2.0 * p_c)
        else:
            div = kx[i + 1] * (p_hi - p_c) - kx[i] * (p_c - p_lo)
        c, ic, co = F[i + 1], ic0 if uni else icap[i], co0 if uni else coef[i]
        if b_const >= 0.0:
            b = b_const * co
            rate = b * s_c
        else:
            b, rn, rate = sink_step(c, R[i] if rot else 0.0, co, p, dt)
            if rot:
                Rn[i] = rn
                rb = bits(rn)
                qmin, qmax = min(qmin, rb), max(qmax, rb)
        new = _exact_step(c, s_c, div, ic, b, dt)
        G[i + 1] = new
        bn = bits(new)
        imax, imin, rmax = max(imax, bn), min(imin, bn), max(rmax, rate)
        p_lo, p_c, s_c = p_c, p_hi, s_hi
    return from_bits(imax), from_bits(imin), rmax, from_bits(qmin), from_bits(qmax)


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _row_uniform(Fi, Gi, P0, P1, P2, S1, cx, cy, b, dt, imax, imin, smax):
    """One row of the 2D step with uniform coefficients and constant X, into Gi.

    Theta* = Theta + cx (psi_n + psi_s - 2 psi) + cy (psi_e + psi_w - 2 psi) with cx = dt icap kx,
    cy = dt icap ky, then closures.kernels.haff_step. Updates the bit-pattern extrema of the new
    values (imax, imin) and of sqrt(Theta) (smax), see bits. No branch but a select, no early
    exit, unit stride: one vector loop.
    """
    for j in range(1, Fi.shape[0] - 1):
        pc = P1[j]
        ts = Fi[j] + cx * (P2[j] + P0[j] - 2.0 * pc) + cy * (P1[j + 1] + P1[j - 1] - 2.0 * pc)
        new = haff_step(ts, S1[j], b, dt)
        Gi[j] = new
        bn = bits(new)
        imax, imin, smax = max(imax, bn), min(imin, bn), max(smax, bits(S1[j]))
    return imax, imin, smax


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _row_uniform_3d(Fi, Gi, X0, X2, Y0, Y2, P1, S1, cx, cy, cz, b, dt, imax, imin, smax):
    """One z row of the 3D step with uniform coefficients and constant X, into Gi (as _row_uniform:
    X0, X2 the psi rows of the x neighbours, Y0, Y2 of the y neighbours, P1 the row's own)."""
    for k in range(1, Fi.shape[0] - 1):
        pc = P1[k]
        ts = (Fi[k] + cx * (X2[k] + X0[k] - 2.0 * pc) + cy * (Y2[k] + Y0[k] - 2.0 * pc)
              + cz * (P1[k + 1] + P1[k - 1] - 2.0 * pc))
        new = haff_step(ts, S1[k], b, dt)
        Gi[k] = new
        bn = bits(new)
        imax, imin, smax = max(imax, bn), min(imin, bn), max(smax, bits(S1[k]))
    return imax, imin, smax


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _step_2d(F, G, R, Rn, kx, ky, icap, coef, p, b_const, dt, uni, rot):
    nx, ny = F.shape[0] - 2, F.shape[1] - 2
    # extrema of the new Theta as bit patterns (bits): a NaN or non-positive value is flagged
    imax, imin, smax, rmax = np.int64(0), np.int64(INF_BITS), np.int64(0), 0.0
    qmin, qmax = np.int64(INF_BITS), np.int64(0)  # bit-pattern extrema of the new Theta_R
    kx0, ky0, ic0, co0 = kx[0, 0], ky[0, 0], icap[0, 0], coef[0, 0]
    # psi of full rows i, i+1, i+2 (rolling), and sqrt(Theta) of row i+1: one sqrt per cell
    P0, P1, P2 = np.empty(ny + 2), np.empty(ny + 2), np.empty(ny + 2)
    S1, S2 = np.empty(ny + 2), np.empty(ny + 2)
    _fill_row(F[0], P0, S2)
    _fill_row(F[1], P1, S1)
    fast = uni and b_const >= 0.0
    b0 = b_const * co0
    cx, cy = dt * ic0 * kx0, dt * ic0 * ky0
    for i in range(nx):
        _fill_row(F[i + 2], P2, S2)
        if fast:
            # uniform coefficients and constant X: a branch-free row loop that LLVM vectorises
            # (ymm vdivpd; the psi/sqrt rows are vectorised in _fill_row); the extrema of the new
            # row and of sqrt(Theta) are int64 reductions of bit patterns (bits), and the rate
            # maximum follows from max sqrt(Theta) (b is the same in every cell)
            imax, imin, smax = _row_uniform(F[i + 1], G[i + 1], P0, P1, P2, S1, cx, cy, b0, dt, imax, imin, smax)
            P0, P1, P2 = P1, P2, P0
            S1, S2 = S2, S1
            continue
        for j in range(ny):
            pc = P1[j + 1]
            if uni:
                div = kx0 * (P2[j + 1] + P0[j + 1] - 2.0 * pc) + ky0 * (P1[j + 2] + P1[j] - 2.0 * pc)
            else:
                div = (kx[i + 1, j] * (P2[j + 1] - pc) - kx[i, j] * (pc - P0[j + 1])
                       + ky[i, j + 1] * (P1[j + 2] - pc) - ky[i, j] * (pc - P1[j]))
            c, ic, co = F[i + 1, j + 1], ic0 if uni else icap[i, j], co0 if uni else coef[i, j]
            if b_const >= 0.0:
                b = b_const * co
                rate = b * S1[j + 1]
            else:
                b, rn, rate = sink_step(c, R[i, j] if rot else 0.0, co, p, dt)
                if rot:
                    Rn[i, j] = rn
                    rb = bits(rn)
                    qmin, qmax = min(qmin, rb), max(qmax, rb)
            new = _exact_step(c, S1[j + 1], div, ic, b, dt)
            G[i + 1, j + 1] = new
            bn = bits(new)
            imax, imin, rmax = max(imax, bn), min(imin, bn), max(rmax, rate)
        P0, P1, P2 = P1, P2, P0
        S1, S2 = S2, S1
    if fast:
        rmax = b0 * from_bits(smax)
    return from_bits(imax), from_bits(imin), rmax, from_bits(qmin), from_bits(qmax)


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _step_3d(F, G, R, Rn, kx, ky, kz, icap, coef, p, b_const, dt, uni, rot):
    nx, ny, nz = F.shape[0] - 2, F.shape[1] - 2, F.shape[2] - 2
    # extrema of the new Theta as bit patterns (bits): a NaN or non-positive value is flagged
    imax, imin, rmax = np.int64(0), np.int64(INF_BITS), 0.0
    qmin, qmax = np.int64(INF_BITS), np.int64(0)  # bit-pattern extrema of the new Theta_R
    kx0, ky0, kz0, ic0, co0 = kx[0, 0, 0], ky[0, 0, 0], kz[0, 0, 0], icap[0, 0, 0], coef[0, 0, 0]
    P0, P1, P2 = np.empty((ny + 2, nz + 2)), np.empty((ny + 2, nz + 2)), np.empty((ny + 2, nz + 2))
    S1, S2 = np.empty((ny + 2, nz + 2)), np.empty((ny + 2, nz + 2))
    for j in range(ny + 2):
        _fill_row(F[0, j], P0[j], S2[j])
        _fill_row(F[1, j], P1[j], S1[j])
    fast = uni and b_const >= 0.0
    b0, smax = b_const * co0, np.int64(0)
    cx, cy, cz = dt * ic0 * kx0, dt * ic0 * ky0, dt * ic0 * kz0
    for i in range(nx):
        for j in range(ny + 2):
            _fill_row(F[i + 2, j], P2[j], S2[j])
        if fast:  # uniform coefficients and constant X: vector rows along z, as in 2D
            for j in range(ny):
                imax, imin, smax = _row_uniform_3d(F[i + 1, j + 1], G[i + 1, j + 1], P0[j + 1], P2[j + 1], P1[j],
                                                   P1[j + 2], P1[j + 1], S1[j + 1], cx, cy, cz, b0, dt,
                                                   imax, imin, smax)
            P0, P1, P2 = P1, P2, P0
            S1, S2 = S2, S1
            continue
        for j in range(ny):
            for k in range(nz):
                pc = P1[j + 1, k + 1]
                if uni:
                    div = (kx0 * (P2[j + 1, k + 1] + P0[j + 1, k + 1] - 2.0 * pc)
                           + ky0 * (P1[j + 2, k + 1] + P1[j, k + 1] - 2.0 * pc)
                           + kz0 * (P1[j + 1, k + 2] + P1[j + 1, k] - 2.0 * pc))
                else:
                    div = (kx[i + 1, j, k] * (P2[j + 1, k + 1] - pc) - kx[i, j, k] * (pc - P0[j + 1, k + 1])
                           + ky[i, j + 1, k] * (P1[j + 2, k + 1] - pc) - ky[i, j, k] * (pc - P1[j, k + 1])
                           + kz[i, j, k + 1] * (P1[j + 1, k + 2] - pc) - kz[i, j, k] * (pc - P1[j + 1, k]))
                c, ic, co = F[i + 1, j + 1, k + 1], ic0 if uni else icap[i, j, k], co0 if uni else coef[i, j, k]
                if b_const >= 0.0:
                    b = b_const * co
                    rate = b * S1[j + 1, k + 1]
                else:
                    b, rn, rate = sink_step(c, R[i, j, k] if rot else 0.0, co, p, dt)
                    if rot:
                        Rn[i, j, k] = rn
                        rb = bits(rn)
                        qmin, qmax = min(qmin, rb), max(qmax, rb)
                new = _exact_step(c, S1[j + 1, k + 1], div, ic, b, dt)
                G[i + 1, j + 1, k + 1] = new
                bn = bits(new)
                imax, imin, rmax = max(imax, bn), min(imin, bn), max(rmax, rate)
        P0, P1, P2 = P1, P2, P0
        S1, S2 = S2, S1
    if fast:
        rmax = b0 * from_bits(smax)
    return from_bits(imax), from_bits(imin), rmax, from_bits(qmin), from_bits(qmax)


@kernel
def _next_dt(t, t_end, tmax, rmax, lam_hat, cfl, accuracy, dt_fixed):
    if dt_fixed > 0.0:
        dt = dt_fixed
    else:
        dt = cfl * 2.0 / (lam_hat * math.sqrt(tmax)) if lam_hat > 0.0 else np.inf
        if rmax > 0.0:
            dt = min(dt, accuracy / rmax)
    return min(dt, t_end - t)


@kernel(nogil=True)  # run in a worker thread (steppers.base.interruptible)
def _loop_1d(rmax, F, G, R, Rn, per, gx_a, gx_b, kx, icap, coef, p, b_const, t, t_end, lam_hat, cfl,
             accuracy, dt_fixed, max_steps, uni, rot):
    steps, ok, tmax = 0, True, np.max(F)
    while t < t_end * (1.0 - 1e-14) and steps < max_steps:
        dt = _next_dt(t, t_end, tmax, rmax, lam_hat, cfl, accuracy, dt_fixed)
        stencils.ghost_1d(F, per, gx_a, gx_b)
        tmax, tmin, rmax, qmin, qmax = _step_1d(F, G, R, Rn, kx, icap, coef, p, b_const, dt, uni, rot)
        F, G, R, Rn = G, F, Rn, R
        t += dt
        steps += 1
        if not (tmin > 0.0) or not math.isfinite(tmax) or (rot and not (qmin >= 0.0 and math.isfinite(qmax))):
            ok = False
            break
    return t, steps, ok, F, R


@kernel(nogil=True)  # run in a worker thread (steppers.base.interruptible)
def _loop_2d(rmax, F, G, R, Rn, per, gx_a, gx_b, gy_a, gy_b, kx, ky, icap, coef, p, b_const, t, t_end,
             lam_hat, cfl, accuracy, dt_fixed, max_steps, uni, rot):
    steps, ok, tmax = 0, True, np.max(F)
    while t < t_end * (1.0 - 1e-14) and steps < max_steps:
        dt = _next_dt(t, t_end, tmax, rmax, lam_hat, cfl, accuracy, dt_fixed)
        stencils.ghost_2d(F, per, gx_a, gx_b, gy_a, gy_b)
        tmax, tmin, rmax, qmin, qmax = _step_2d(F, G, R, Rn, kx, ky, icap, coef, p, b_const, dt, uni, rot)
        F, G, R, Rn = G, F, Rn, R
        t += dt
        steps += 1
        if not (tmin > 0.0) or not math.isfinite(tmax) or (rot and not (qmin >= 0.0 and math.isfinite(qmax))):
            ok = False
            break
    return t, steps, ok, F, R


@kernel(nogil=True)  # run in a worker thread (steppers.base.interruptible)
def _loop_3d(rmax, F, G, R, Rn, per, gx_a, gx_b, gy_a, gy_b, gz_a, gz_b, kx, ky, kz, icap, coef, p, b_const,
             t, t_end, lam_hat, cfl, accuracy, dt_fixed, max_steps, uni, rot):
    steps, ok, tmax = 0, True, np.max(F)
    while t < t_end * (1.0 - 1e-14) and steps < max_steps:
        dt = _next_dt(t, t_end, tmax, rmax, lam_hat, cfl, accuracy, dt_fixed)
        stencils.ghost_3d(F, per, gx_a, gx_b, gy_a, gy_b, gz_a, gz_b)
        tmax, tmin, rmax, qmin, qmax = _step_3d(F, G, R, Rn, kx, ky, kz, icap, coef, p, b_const, dt, uni, rot)
        F, G, R, Rn = G, F, Rn, R
        t += dt
        steps += 1
        if not (tmin > 0.0) or not math.isfinite(tmax) or (rot and not (qmin >= 0.0 and math.isfinite(qmax))):
            ok = False
            break
    return t, steps, ok, F, R


class FusedSolver(Stepper):
    """py-pde solver "fused": the fused explicit step of this module with adaptive dt (serial).

    Parameters: ``cfl`` (fraction of forward Euler's conduction limit, default 0.9),
    ``accuracy`` (largest fraction of the local cooling time per step, default 0.05),
    ``adaptive`` (default True; False keeps the ``dt`` given to the controller),
    ``max_steps`` per call. Works with the Controller, trackers and storage like any
    py-pde solver; ``info["steps"]`` counts the steps.
    """

    name = "fused"
    levels = ("conduction",)
    stability = 2.0  # forward Euler's interval on the negative real axis
    exact_sink = True  # the Haff step of the sink is exact, the spin step positive
    options = ("accuracy", "adaptive", "backend", "dt", "cfl", "max_steps")
    accuracy_help = "the largest fraction of the local cooling time per step (default 0.05)"
    summary = "conduction level: explicit, first order"

    def __init__(self, pde, *, backend="numba", cfl=0.9, accuracy=0.05, adaptive=True,
                 max_steps=10 ** 9):
        super().__init__(pde, backend=backend)
        self.check_level()
        self.cfl, self.accuracy = self.check_fraction("cfl", cfl), self.check_fraction("accuracy", accuracy)
        self.adaptive, self.max_steps = adaptive, int(max_steps)

    def first_step(self, state):
        """(dt [s], limit, rate [1/s]) of the first adaptive step from ``state``: the conduction
        limit ("cells") or the accuracy ("accuracy"), and the fastest local relaxation rate."""
        problem = self.pde.problem
        rotating = problem.rotating
        th = state.data[0] if rotating else state.data
        rate = start_rate(problem, th, state.data[1] if rotating else np.zeros_like(th))
        dt = float(_next_dt(0.0, np.inf, float(np.max(th)), rate, conduction_bound_hat(problem, state.grid),
                            self.cfl, self.accuracy, 0.0))  # the loop's own first step
        return dt, "accuracy" if rate > 0 and dt == self.accuracy / rate else "cells", rate

    def make_stepper(self, state, dt=None):
        problem = self.pde.problem
        grid = state.grid
        n = grid.num_axes
        self.info.update({"steps": 0, "dt_adaptive": self.adaptive, "cfl": self.cfl, "accuracy": self.accuracy})
        if not self.adaptive:
            if dt is None:
                raise ValueError("the fused solver with adaptive=False needs dt")
            self.info["dt"] = float(dt)
        dt_fixed = 0.0 if self.adaptive else float(dt)
        faces = [np.ascontiguousarray(k) for k in problem.face_conductances]
        icap, coef = np.ascontiguousarray(problem.inv_cap), np.ascontiguousarray(problem.coef)
        # uniform coefficients: the kernel reads scalars instead of streaming four arrays
        uni = is_uniform(icap, coef, *faces)
        p = problem.sink
        # constant X (constant e, no rotational state): b = b_const * coef, no per-cell closure call
        b_const = problem.b_const
        ghosts = []
        per = np.zeros(n, dtype=np.bool_)
        for ax, form in enumerate(problem.ghosts):
            per[ax] = form.periodic
            ghosts += [form.alpha, form.beta]
        lam_hat = conduction_bound_hat(problem, grid)
        full_shape = grid._shape_full
        valid = tuple(slice(1, -1) for _ in range(n))
        loop = (_loop_1d, _loop_2d, _loop_3d)[n - 1]
        rotating = problem.rotating
        solver = self

        def stepper(state, t_start, t_end):
            F = padded_theta(state, rotating)
            G = np.zeros(full_shape)
            R = np.array(state.data[1], float) if rotating else np.zeros(grid.shape)
            Rn = np.empty_like(R)
            # the fastest local relaxation rate of the start, for the first dt
            rate0 = start_rate(problem, state.data[0] if rotating else state.data, R)
            t, steps, ok, F_out, R_out = interruptible(
                loop, rate0, F, G, R, Rn, per, *ghosts, *faces, icap, coef, p, b_const, float(t_start), float(t_end),
                lam_hat, solver.cfl, solver.accuracy, dt_fixed, solver.max_steps, uni, rotating)
            solver.info["steps"] += int(steps)
            solver.info["dt"] = controller_dt(t_start, t, steps, dt_fixed)  # py-pde's time tolerances
            if not ok:
                raise SolverFailure(f"the fused step produced a non-positive or non-finite temperature at "
                                    f"t = {t:g} s (dt too large for conduction: lower cfl or dt)")
            if rotating:
                state.data[0] = F_out[valid]
                state.data[1] = R_out
            else:
                state.data[...] = F_out[valid]
            return t

        return stepper
