"""The hydrodynamic level's stepper "hydro": the compiled, cached Strang-split SSP-RK2
finite-volume step of continuum.discretisation.hydro_kernels, serial or on several MPI ranks.

Per step: half an exact local sink step, SSP-RK2 of the transport operator (MC-limited
reconstruction, HLL fluxes, centred viscous and heat fluxes), the other half of the sink; the
step obeys the acoustic CFL, the diffusion limit and the accuracy (fraction of the local cooling
time); a step that leaves the fluid range is rejected and halved, never clipped. The diffusive
fluxes are explicit inside the SSP-RK2 stages, or split off and super-time-stepped by RKL2 around
the hyperbolic stages (``diffusion``), so that the step is set by the acoustic CFL alone.

Started as several MPI ranks (mpirun), each rank steps one block of the grid (py-pde's GridMesh,
``decomposition``) with the same loop stage by stage, the blocks' halos exchanged and the loop's
choices made from the whole grid's rates (continuum.discretisation.hydro_ranks): the steps and
rejections of the serial run, its state to round-off.
"""

from __future__ import annotations

import math
import time

import numpy as np

from continuum.discretisation import hydro_kernels as hk
from continuum.discretisation.rkl2 import MAX_STAGES
from continuum.equations.hydro import HydroPDE, status_message
from continuum.errors import ParameterError, SolverFailure
from continuum.steppers.base import CALL_WALL_S, SigintFlag, StepBudget, Stepper, controller_dt


class HydroSolver(Stepper):
    """py-pde solver "hydro": the compiled, cached Strang-split SSP-RK2 finite-volume stepper of
    continuum.discretisation.hydro_kernels; under mpirun on one block of the grid per rank.

    ``cfl`` (acoustic Courant number, default 0.4), ``cfl_diff`` (fraction of the explicit
    diffusion limit, 0.8; of RKL2's stability interval when super-time-stepped), ``accuracy``
    (largest fraction of the local cooling time per step, 0.05), ``adaptive`` (False: the
    controller's fixed ``dt``, never rejected), ``viscous`` (False: Euler equations with the sink,
    for checks against inviscid solutions), ``diffusion`` ("explicit": the diffusive fluxes inside
    the stages, the step within the explicit diffusion limit; "sts": RKL2 super-time-stepping of
    them in a Strang split around the hyperbolic stages, at most ``sts_max`` stages per half step;
    "auto", the default: super-time-stepped in the steps whose acoustic limit exceeds STS_SWITCH
    times the explicit diffusion limit, where it is the cheaper), ``max_steps``, ``decomposition``
    (under mpirun: the blocks per axis, "auto" py-pde's choice; their product is the rank count).
    ``info`` counts the steps, the rejected steps and the dissipated energy.
    """

    name = "hydro"
    levels = ("hydrodynamic",)
    default_for = ("hydrodynamic",)
    exact_sink = True
    options = ("accuracy", "adaptive", "backend", "dt", "cfl", "cfl_diff", "viscous", "diffusion", "sts_max",
               "max_steps", "decomposition")
    #: runs under MPI (the trait; an instance is an MPI run only when started as several ranks)
    mpi_run = True
    #: "auto" super-time-steps a step whose acoustic limit is more than this multiple of the explicit
    #: diffusion limit: the ratio above which it is the faster at equal accuracy (docs/design.md 4.7,
    #: benchmarks/bench_hydro_sts.py)
    STS_SWITCH = 6.0
    DIFFUSION = ("auto", "explicit", "sts")
    accuracy_help = "the largest fraction of the local cooling time per step (default 0.05)"
    summary = "hydrodynamic level: finite volumes, MC-limited HLL fluxes, SSP-RK2, split exact sink"

    def __init__(self, pde, *, backend="numba", cfl=0.4, cfl_diff=0.8, accuracy=0.05, adaptive=True,
                 viscous=True, diffusion="auto", sts_max=MAX_STAGES, max_steps=10 ** 9, decomposition="auto"):
        super().__init__(pde, backend=backend)
        from continuum.run.mpi import mpi_comm  # (imports mpi4py only when started by an MPI launcher)

        self.comm = mpi_comm()
        self.mpi_run = self.comm is not None
        self.decomposition = _decomposition(decomposition, pde.grid, 1 if self.comm is None else self.comm.size)
        if not isinstance(pde, HydroPDE):
            raise TypeError("the hydro solver integrates a continuum.equations.hydro.HydroPDE")
        self.cfl = self.check_fraction("cfl", cfl)
        self.cfl_diff = self.check_fraction("cfl_diff", cfl_diff)
        self.accuracy = self.check_fraction("accuracy", accuracy)
        self.adaptive, self.viscous, self.max_steps = bool(adaptive), bool(viscous), int(max_steps)
        if diffusion not in self.DIFFUSION:
            raise ValueError(f"diffusion must be one of {', '.join(map(repr, self.DIFFUSION))}, got {diffusion!r}")
        if not (isinstance(sts_max, (int, np.integer)) and 2 <= sts_max <= 10 ** 4):
            raise ValueError(f"sts_max (RKL2 stages per half step) must be an integer in [2, 10000], got {sts_max!r}")
        self.diffusion, self.sts_max = diffusion, int(sts_max)
        # the loop's arguments: most stages (0: explicit diffusion) and the switch ratio
        self._sts = (0 if diffusion == "explicit" else self.sts_max,
                     0.0 if diffusion == "sts" else self.STS_SWITCH if diffusion == "auto" else np.inf)

    def fixed_step_limit(self, state):
        """The largest fixed step [s] accepted from ``state``: the hydrodynamic PDE's acoustic and
        diffusive limit (HydroPDE.explicit_step_limit), the acoustic one alone when the diffusion
        may be super-time-stepped or is off."""
        if self._sts[0] == 0 and self.viscous:
            return self.pde.explicit_step_limit(state)
        amax, _, _ = self.pde.step_rates(state, False)
        return self.pde.FIXED_STEP_FACTOR / amax if amax > 0 else float("inf")

    def first_step(self, state):
        """(dt [s], limit, rate [1/s]) of the first adaptive step from ``state``: the acoustic CFL or the
        explicit diffusion limit ("cells": set by the grid) or the accuracy ("accuracy")."""
        amax, dmax, rate = self.pde.step_rates(state, self.viscous)
        acoustic = self.cfl / amax if amax > 0 else np.inf
        accuracy = self.accuracy / rate if rate > 0 else np.inf
        sts_max, switch = self._sts
        diffusive = self.cfl_diff / dmax if self.viscous and dmax > 0 else np.inf
        if sts_max > 0 and min(acoustic, accuracy) > switch * diffusive:  # (the loop's choice)
            diffusive *= 0.5 * (sts_max * sts_max + sts_max - 2.0)
        elif self.viscous and dmax > 0:  # the explicit limit carries amax (hydro_kernels.step_length)
            diffusive = self.cfl_diff / (dmax + amax)
        limits = {"cells": min(acoustic, diffusive), "accuracy": accuracy}
        name = min(limits, key=limits.get)
        return float(limits[name]), name, rate

    def make_stepper(self, state, dt=None):
        if self.mpi_run:
            return self._make_mpi_stepper(state, dt)
        eq = self.pde
        pr = eq.problem
        dt_fixed = self._fixed_dt(dt)
        solver = self
        vol = float(np.prod(pr.h[:pr.nd]))

        def stepper(state, t_start, t_end):
            U = pr.padded(np.asarray(state.data, float))
            status, *_ = hk.check_state(U, pr.nd, pr.ncomp, pr.rot, pr.rho, pr.packing, pr.g, pr.n)
            if status != hk.OK:
                raise SolverFailure(status_message(pr, status, (-1, -1, -1), t_start))
            # the loop in calls of bounded wall time, its state carried: the same steps as one call
            carry = np.zeros(hk.CARRY)
            budget = StepBudget(U[0].size, solver.max_steps)
            t, steps = float(t_start), 0
            with SigintFlag() as sigint:  # Ctrl-C raised between the calls, never lost in a callback
                while True:
                    out = hk.advance_from(U, t, float(t_end), dt_fixed, solver.cfl, solver.cfl_diff,
                                          solver.accuracy, 0.0, budget.next(), pr.nd, pr.ncomp, pr.rot,
                                          float(pr.n_dof), pr.rho, pr.packing, pr.h, pr.g, pr.n, pr.periodic,
                                          solver.viscous, pr.transport_args, pr.sink, pr.wall_args, carry,
                                          *solver._sts)
                    t, n_steps, rejected, removed, status, ci, cj, ck, dmin, dmax = out
                    budget.spent(n_steps)
                    steps += int(n_steps)
                    solver.info["steps"] += int(n_steps)
                    solver.info["rejected"] += int(rejected)
                    solver.info["dt_min"] = min(solver.info["dt_min"], float(dmin))
                    solver.info["dt_max"] = max(solver.info["dt_max"], float(dmax))
                    if status != hk.MAX_STEPS or budget.left <= 0:
                        break
                    sigint.check()
                    if solver.partial is not None:
                        solver.partial(t)
            eq.dissipated_J += float(removed) * vol  # the segment's, summed as by one call
            solver.info["dt"] = controller_dt(t_start, t, steps, dt_fixed)  # py-pde's time tolerances
            if status != hk.OK:
                why = status_message(pr, status, (ci, cj, ck), t, pr.unpadded(U), steps)
                if dt_fixed > 0:
                    why = why.replace("and shorter steps did not help", f"with the fixed step dt = {dt_fixed:g} s "
                                      "(use a smaller dt or the adaptive default)")
                raise SolverFailure(why)
            state.data[...] = pr.unpadded(U)
            return t

        return stepper

    def _fixed_dt(self, dt):
        """The fixed step [s] of the run (0: adaptive), with the info it publishes."""
        self.info.update({"steps": 0, "rejected": 0, "cfl": self.cfl, "accuracy": self.accuracy,
                          "dt_adaptive": self.adaptive, "dt_min": float("inf"), "dt_max": 0.0})
        if self.adaptive:
            return 0.0
        if dt is None or not dt > 0:
            raise ValueError("the hydro solver with adaptive=False needs dt > 0")
        self.info["dt"] = float(dt)
        return float(dt)

    def _make_mpi_stepper(self, state, dt=None):
        """The stepper of one MPI rank: py-pde's Controller calls it on every rank (the trackers on
        rank 0, which holds the whole state); each call scatters the state to the ranks' blocks,
        steps them together (continuum.discretisation.hydro_ranks) and gathers them on rank 0."""
        from pde.grids._mesh import GridMesh

        from continuum.discretisation.hydro_ranks import RankLoop

        eq = self.pde
        pr = eq.problem
        comm = self.comm
        dt_fixed = self._fixed_dt(dt)
        mesh = GridMesh.from_grid(state.grid, self.decomposition)
        sub = mesh.current_grid
        self.info["grid_decomposition"] = str(tuple(mesh.shape))
        n_cut = [sub.shape[a] for a in range(pr.nd) if mesh.shape[a] > 1]
        small = comm.allreduce(min(n_cut, default=2))
        if small < 2:
            raise ParameterError("decomposition", f"decomposition {list(mesh.shape)} leaves blocks of {small} cell "
                                 f"along a cut axis of the {'x'.join(map(str, state.grid.shape))} grid; the hydro "
                                 "solver's two ghost layers need at least 2 cells per block: use fewer blocks")
        offset = [int(round((sub.axes_bounds[a][0] - state.grid.axes_bounds[a][0]) / state.grid.discretization[a]))
                  for a in range(pr.nd)]
        loop = RankLoop(pr, sub, offset, comm, cfl=self.cfl, cfl_diff=self.cfl_diff, accuracy=self.accuracy,
                        viscous=self.viscous, sts_max=self._sts[0], sts_switch=self._sts[1])
        solver = self
        vol = float(np.prod(pr.h[:pr.nd]))
        nv = pr.nvar
        n_local = tuple(int(c) for c in loop.n)

        def block():  # this rank's cells of loop.U, shaped as its block of the state
            out = np.empty((nv,) + n_local)
            hk.unpad(loop.U, out, pr.g, loop.n)
            return out.reshape((nv,) + tuple(sub.shape))

        def stepper(state, t_start, t_end):
            t_end = mesh.broadcast(t_end)
            data = mesh.split_field_data_mpi(state.data)
            hk.pad_into(np.ascontiguousarray(data, float).reshape((nv,) + n_local), loop.U, pr.g, loop.n)
            status, *cell = loop.check(loop.U)
            if status != hk.OK:
                raise SolverFailure(status_message(pr, status, cell, t_start))
            wall = [time.perf_counter()]

            def between(t):  # Ctrl-C on any rank stops all; the progress on rank 0
                if comm.rank == 0 and solver.partial is not None and time.perf_counter() - wall[0] > CALL_WALL_S:
                    wall[0] = time.perf_counter()
                    solver.partial(t)
                return comm.allreduce(int(sigint.raised)) > 0

            with SigintFlag() as sigint:
                out = loop.advance(float(t_start), float(t_end), dt_fixed, solver.max_steps, between)
            t, steps, rejected, removed, status, ci, cj, ck, dmin, dmax = out
            solver.info["steps"] += int(steps)
            solver.info["rejected"] += int(rejected)
            solver.info["dt_min"] = min(solver.info["dt_min"], float(dmin))
            solver.info["dt_max"] = max(solver.info["dt_max"], float(dmax))
            eq.dissipated_J += float(removed) * vol
            solver.info["dt"] = controller_dt(t_start, t, steps, dt_fixed)
            if status != hk.OK:
                whole = np.empty_like(state.data) if comm.rank == 0 else None
                mesh.combine_field_data_mpi(block(), out=whole)
                if status == hk.MAX_STEPS and steps < solver.max_steps:  # interrupted (between)
                    if comm.rank == 0:
                        state.data[...] = whole
                        raise KeyboardInterrupt
                    return t
                why = status_message(pr, status, (ci, cj, ck), t, whole, steps)
                if dt_fixed > 0:
                    why = why.replace("and shorter steps did not help", f"with the fixed step dt = {dt_fixed:g} s "
                                      "(use a smaller dt or the adaptive default)")
                raise SolverFailure(why)
            mesh.combine_field_data_mpi(block(), out=state.data if comm.rank == 0 else None)
            return t

        return stepper


def _decomposition(value, grid, ranks):
    """``decomposition`` checked against ``grid`` and the number of MPI ``ranks`` ("auto", or one
    count >= 1 per axis whose product is ``ranks``; ParameterError otherwise)."""
    if isinstance(value, str) and value == "auto":
        return value
    try:
        parts = [int(v) for v in value]
    except (TypeError, ValueError):
        parts = []
    if len(parts) != grid.num_axes or any(v < 1 for v in parts) or math.prod(parts) != ranks:
        raise ParameterError("decomposition", f"decomposition must be 'auto' or one count >= 1 per axis "
                             f"({grid.num_axes}) whose product is the number of MPI processes ({ranks}); got {value!r}")
    return parts
