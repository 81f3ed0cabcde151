"""The step loop of the "hydro" solver (continuum.steppers.hydro) on one MPI rank's subgrid.

The loop of continuum.discretisation.hydro_kernels.advance_from, stage by stage, with the ranks
made one grid: before every evaluation of the transport operator the ghost layers of the
primitives W come from the walls or the periodic wrap on the domain's own sides and from the
neighbouring ranks elsewhere (continuum.discretisation.hydro_mpi.subgrid_halo, axis by axis so
that the corners equal the serial fill), the closures' coefficients C are then evaluated on every
ghost cell (the values the serial fill copies or evaluates); the acoustic, diffusive and
relaxation rates are maxima over all ranks, a state check fails on every rank when it fails on
one (with the serial loop's first offending cell in the whole grid's order), and the energy
removed is summed over the ranks once per segment. Every choice of the loop (the step, its
rejection, the RKL2 stage count) is thus made from the same numbers as in the serial loop, and
the ranks take its steps: their union is the serial state to round-off (the sum of the energy
removed alone is added in another order). The loop runs in Python between the compiled
kernels (a few calls per stage); nothing here loops over cells.
"""

from __future__ import annotations

import math

import numpy as np

from continuum.discretisation import hydro_cells as hc
from continuum.discretisation import hydro_kernels as hk
from continuum.discretisation.hydro_mpi import subgrid_halo, wall_faces
from continuum.discretisation.rkl2 import stages_for

#: the key of an OK state check in the ranks' minimum (no offending cell)
_NO_CELL = np.iinfo(np.int64).max


class RankLoop:
    """The step loop on this rank's ``subgrid`` of ``problem`` (HydroProblem) under ``comm``
    (mpi4py's communicator of the ranks of ``subgrid``'s mesh); ``offset``: the subgrid's first
    cell in the whole grid (per axis). Options as hydro_kernels.advance_from."""

    def __init__(self, problem, subgrid, offset, comm, *, cfl, cfl_diff, accuracy, viscous, sts_max, sts_switch):
        from mpi4py import MPI

        pr = self.pr = problem
        self.comm, self.MPI = comm, MPI
        self.n, self.flags, self.exchanges = subgrid_halo(pr, subgrid)
        self.wall_faces = wall_faces(pr, self.flags)
        self.offset = np.array(list(offset) + [0] * (3 - pr.nd), dtype=np.int64)
        self.cfl, self.cfl_diff, self.accuracy, self.viscous = cfl, cfl_diff, accuracy, bool(viscous)
        self.sts_max, self.sts_switch = int(sts_max), float(sts_switch)
        nv, nw = pr.nvar, pr.nd + 3
        shape = tuple(int(a + 2 * b) for a, b in zip(self.n, pr.g))
        self.U = np.zeros((nv,) + shape)
        self.W = np.zeros((nw,) + shape)
        self.C = np.zeros((hk.NCOEF,) + shape)
        self.dU = np.zeros((nv,) + shape)
        self.U0, self.U1 = np.empty_like(self.U), np.empty_like(self.U)
        self.ns = 1 if self.sts_max > 0 and self.viscous else 0
        sts = (nv,) + shape if self.ns else (0, 0, 0, 0)
        self.Y0, self.Ya, self.Yb = np.empty(sts), np.empty(sts), np.empty(sts)
        self.L0, self.Lj = np.zeros(sts), np.zeros(sts)
        self.work = (np.empty(nw), np.empty(nw), np.empty(nv), np.empty(nv), np.empty(nv))
        self._red = np.zeros(2)
        self._key = np.zeros(1, dtype=np.int64)

    # -- the ranks as one grid ------------------------------------------------------------------
    def allmax(self, *values):
        """The maxima over the ranks of ``values`` (one or two floats)."""
        a = np.array(values, float)
        out = np.empty_like(a)
        self.comm.Allreduce(a, out, op=self.MPI.MAX)
        return tuple(float(v) for v in out) if len(values) > 1 else float(out[0])

    def check(self, X):
        """hydro_kernels.check_state of the whole grid: (status, i, j, k) of its first offending
        cell in the serial loop's order (whole-grid indices), OK when no rank has one."""
        pr = self.pr
        st, ci, cj, ck = hk.check_state(X, pr.nd, pr.ncomp, pr.rot, pr.rho, pr.packing, pr.g, self.n)
        key = _NO_CELL
        if st != hk.OK:
            i, j, k = np.array([ci, cj, ck]) + self.offset
            key = ((int(i) * int(pr.n[1]) + int(j)) * int(pr.n[2]) + int(k)) * 8 + int(st)
        self._key[0] = key
        out = np.empty(1, dtype=np.int64)
        self.comm.Allreduce(self._key, out, op=self.MPI.MIN)
        key = int(out[0])
        if key == _NO_CELL:
            return hk.OK, -1, -1, -1
        flat, st = divmod(key, 8)
        i, rest = divmod(flat, int(pr.n[1]) * int(pr.n[2]))
        j, k = divmod(rest, int(pr.n[2]))
        return st, i, j, k

    def stage(self, X, out, parts):
        """out = the ``parts`` of the transport operator at X (hydro_kernels.stage with the halo);
        returns the two rates (maxima over the ranks)."""
        pr, g, n, W, C = self.pr, self.pr.g, self.n, self.W, self.C
        rates = hk.primitives_coefficients(X, W, C, pr.nd, pr.ncomp, pr.rot, pr.rho, pr.transport_args, pr.h, g, n)
        for axis in range(pr.nd):
            periodic, lo, hi = self.flags[axis]
            hk.fill_axis(W, axis, pr.nd, g, n, periodic, pr.h, pr.rho, pr.wall_args, lo, hi)
            self.exchanges[axis](W)
        for axis in range(pr.nd):
            hk.ghost_coefficients(W, C, axis, pr.nd, pr.rho, pr.transport_args, g, n)
        hk.rhs(W, C, out, pr.nd, pr.ncomp, pr.rot, float(pr.n_dof), pr.h, g, n, parts, self.wall_faces,
               pr.transport.has_density_heat, pr.rho, *self.work)
        return self.allmax(*rates)

    def sink(self, X, dt):
        """hydro_kernels.sink_half on this rank: (energy removed here, relaxation rate here)."""
        pr = self.pr
        return hk.sink_half(X, dt, pr.nd, pr.ncomp, pr.rot, pr.rho, pr.sink, pr.g, self.n)

    def diffusion(self, X, tau):
        """hydro_kernels.diffusion_sts of the whole grid: (s, dmax); s > sts_max: X untouched."""
        g, n = self.pr.g, self.n
        d = self.stage(X, self.L0, hk.DIFFUSIVE)[1]
        s = int(stages_for(tau * 2.0 * d, self.cfl_diff, self.sts_max))
        if s > self.sts_max:
            return s, d
        Y0, Ya, Yb = self.Y0, self.Ya, self.Yb
        hk.rkl2_first(X, self.L0, tau, s, Y0, Ya, Yb, g, n)
        for st in range(2, s + 1):
            self.stage(Ya, self.Lj, hk.DIFFUSIVE)
            hk.rkl2_update(Ya, Yb, Y0, self.Lj, self.L0, tau, st, s, g, n)
            Ya, Yb = Yb, Ya
        hk.copy_interior(Ya, X, g, n)
        return s, d

    # -- the step loop --------------------------------------------------------------------------
    def advance(self, t, t_end, dt_fixed, max_steps, between=None):
        """hydro_kernels.advance from t to t_end on self.U (this rank's padded state): returns
        (t, steps, rejected, removed over all ranks, status, cell i, j, k, dt_min, dt_max).
        ``between()`` (if given) is called after every step; a true value stops the loop there
        (status MAX_STEPS)."""
        pr, U, U0, U1, dU = self.pr, self.U, self.U0, self.U1, self.dU
        cfl, cfl_diff, accuracy, viscous = self.cfl, self.cfl_diff, self.accuracy, self.viscous
        sts_max, sts_switch, ns = self.sts_max, self.sts_switch, self.ns
        full = hk.BOTH if viscous else hk.HYPERBOLIC
        steps = rejected = 0
        removed = 0.0
        dt_min, dt_max = math.inf, 0.0
        fi = fj = fk = -1
        rmax, amax, dmax = 0.0, 0.0, 0.0
        if dt_fixed <= 0.0 or ns > 0:
            rmax = self.allmax(self.sink(U, 0.0)[1])
            amax, dmax = self.stage(U, dU, full)
        shrink = 1.0

        def done(status, ci=-1, cj=-1, ck=-1):
            return (t, steps, rejected, self.allsum(removed), status, ci, cj, ck, dt_min, dt_max)

        while t < t_end * (1.0 - 1e-14) and steps < max_steps:
            dt, sts = hk.step_length(t, t_end, amax, dmax, rmax, shrink, dt_fixed, cfl, cfl_diff, accuracy, viscous,
                                     ns, sts_max, sts_switch)
            U0[...] = U
            rem1, r1 = self.sink(U, 0.5 * dt)
            status = hk.OK
            ci = cj = ck = -1
            too_long = False
            ta, td = amax, dmax
            part = full
            if sts:
                part = hk.HYPERBOLIC
                s1, td = self.diffusion(U, 0.5 * dt)
                too_long = s1 > sts_max
                if not too_long:
                    status, ci, cj, ck = self.check(U)
            if status == hk.OK and not too_long:
                ta, td = self.stage(U, dU, part)
                too_long = dt_fixed <= 0.0 and (dt * ta > 1.5 * cfl or
                                                (viscous and not sts and dt * (td + ta) > 1.5 * cfl_diff))
            rem2 = r2 = 0.0
            a2, d2 = amax, dmax
            if status == hk.OK and not too_long:
                hc.rk_update(U, U1, dU, dt, False, pr.nd, pr.rot, pr.rho, pr.packing, pr.g, self.n)  # U1 = U + dt dU
                status, ci, cj, ck = self.check(U1)
            if status == hk.OK and not too_long:
                a2, d2 = self.stage(U1, dU, part)
                hc.rk_update(U, U1, dU, dt, True, pr.nd, pr.rot, pr.rho, pr.packing, pr.g, self.n)  # U = (U + U1 + dt dU)/2
                status, ci, cj, ck = self.check(U)
                if status == hk.OK and sts:
                    s2, d2 = self.diffusion(U, 0.5 * dt)
                    if s2 > sts_max:
                        too_long = True
                        ta, td = a2, d2
                    else:
                        status, ci, cj, ck = self.check(U)
                if status == hk.OK and not too_long:
                    rem2, r2 = self.sink(U, 0.5 * dt)
                    status, ci, cj, ck = self.check(U)
            if status == hk.PACKING:
                return done(hk.PACKING, ci, cj, ck)
            if status != hk.OK or too_long:
                U[...] = U0
                rejected += 1
                if status != hk.OK:
                    fi, fj, fk = ci, cj, ck
                if dt_fixed > 0.0 or rejected > 60 + steps:
                    return done(hk.BAD_STATE, ci, cj, ck)
                if too_long:
                    amax, dmax = ta, td
                else:
                    shrink *= 0.5
                    if shrink < hk.MIN_SHRINK:
                        return done(hk.COLLAPSE, fi, fj, fk)
                continue
            amax, dmax = a2, d2
            removed += rem1 + rem2
            rmax = self.allmax(max(r1, r2))
            t += dt
            steps += 1
            dt_min, dt_max = min(dt_min, dt), max(dt_max, dt)
            shrink = min(1.0, 2.0 * shrink)
            if between is not None and between(t) and t < t_end * (1.0 - 1e-14):
                return done(hk.MAX_STEPS)
        return done(hk.OK if t >= t_end * (1.0 - 1e-14) else hk.MAX_STEPS)

    def allsum(self, value):
        """The sum over the ranks of ``value``."""
        out = np.empty(1)
        self.comm.Allreduce(np.array([value], float), out, op=self.MPI.SUM)
        return float(out[0])
