"""The py-pde backend: Cartesian grids, every field level, the registry's steppers.

:class:`PyPDEBackend` builds a scene's problem and py-pde PDE (continuum.equations) on its grid;
:class:`PyPDEDriver` advances it between frames with py-pde's Controller, the stepper chosen by
name from continuum.steppers and a tracker that hands every frame to the run loop.
"""

from __future__ import annotations

import contextlib
import inspect
import logging
import math

import numpy as np
import pde
from pde.trackers.base import TrackerBase
from pde.trackers.interrupts import FixedInterrupts

from continuum.backends.base import Backend, Driver, register
from continuum.errors import ParameterError, RunInterrupted, SolverFailure
from continuum.io.vtk import VTKSeries
from continuum.run.loop import MAX_FIXED_STEPS, plain
from continuum.run.mpi import mpi_comm
from continuum.run.progress import ProgressLine
from continuum.steppers import solver_class, traits
from continuum.steppers.base import SigintFlag, Stepper, controller_dt

#: Default tolerance of py-pde's adaptive steppers, relative to the initial maximum of Theta_T.
ADAPTIVE_RTOL = 1e-6


class _FrameTracker(TrackerBase):
    """At each frame time: hand the state to the run loop (statistics, VTK frame, checkpoint)."""

    def __init__(self, runner, times):
        super().__init__(interrupts=FixedInterrupts(times))
        self.runner = runner

    def handle(self, state, t):
        self.runner.on_frame(state, t)


#: cell updates per call of py-pde's own compiled steppers between two looks at Ctrl-C (_cut_calls)
CUT_CELL_STEPS = 2e5
#: the fewest steps per call under MPI (each call scatters and gathers the field)
MPI_CUT_STEPS = 8


def _cut_calls(solver, step, cells, sigint, comm=None):
    """``step`` (a py-pde stepper: state, t_start, t_end -> t), its calls cut into calls of about
    CUT_CELL_STEPS cell updates (``cells`` per rank; at least MPI_CUT_STEPS steps under MPI),
    with Ctrl-C looked at between them: py-pde's compiled loops see SIGINT only when a call
    returns. A fixed step is cut at whole multiples of dt from the call's start (py-pde's fixed
    stepper takes round((t_end - t_start)/dt) steps), so the states are bit for bit those of an
    uncut call and the clock, summed per call, may differ in its last digits (measured 8e-15 at
    t = 0.5 s); an adaptive stepper carries its step size across the cuts (py-pde's
    ``info["dt"]``) and is cut every K of its current steps, the same cuts on every run.
    ``sigint`` (a :class:`SigintFlag`, active over the whole controller run) records the signal;
    under MPI (``comm``) the ranks agree on it after each cut, so that none stops alone: rank 0
    raises KeyboardInterrupt, the others return early and meet py-pde's stop broadcast."""
    k = max(1, int(CUT_CELL_STEPS // max(cells, 1)))
    if comm is not None:
        k = max(k, MPI_CUT_STEPS)
    # py-pde's adaptive steppers count their steps in a numba jitclass that its controller turns
    # into a dict when it stops, a 4 s compile (measured) that would hold up an interrupt: it is
    # kept out of the controller's sight between the calls, its summary published as a dict.
    stats = solver.info.pop("dt_statistics", None)

    def call(state, t0, t1):
        if stats is not None:
            solver.info["dt_statistics"] = stats
        try:
            return step(state, t0, t1)
        finally:
            if stats is not None:
                solver.info.pop("dt_statistics", None)
                solver.info["dt_summary"] = {"min": stats.min, "max": stats.max, "mean": stats.mean,
                                             "count": stats.count}

    def cut(state, t_start, t_end):
        t = t_start
        while True:
            dt = float(solver.info["dt"])
            if solver.info.get("dt_adaptive"):
                last = t + 1.5 * k * dt >= t_end
            else:
                last = round((t_end - t) / dt) <= k
            t = call(state, t, t_end if last else t + k * dt)
            stop = sigint.raised
            if comm is not None:
                stop = comm.allreduce(int(stop)) > 0
            if stop:
                sigint.raised = False
                if comm is not None and comm.rank != 0:
                    return t
                raise KeyboardInterrupt
            if last:
                return t

    return cut


class _QuietTrackerTime(logging.Filter):
    """py-pde warns "Spent more time on handling trackers ... than on the actual simulation" when
    the frames (VTK, checkpoint) take longer than the steps, i.e. on every short run: not a problem."""

    def filter(self, record):
        return "Spent more time on handling trackers" not in record.getMessage()


logging.getLogger("pde.solvers.controller").addFilter(_QuietTrackerTime())


class PyPDEDriver(Driver):
    """Advances a py-pde PDE between frames with a registered stepper (``solver``: a name or a
    py-pde solver class) and its ``solver_options`` (``dt``: a fixed step, or the first step)."""

    checkpoint_names = ()

    def __init__(self, solver="scipy", solver_options=None):
        self.solver = solver
        self.solver_options = dict(solver_options or {})
        self.solver_cls = solver_class(solver)
        self.traits = traits(self.solver_cls)

    def comm(self):
        return mpi_comm() if self.traits.mpi else None

    def series(self, out_dir, eq):
        return VTKSeries(out_dir, eq.grid)

    def dt_fixed(self):
        dt = self.solver_options.get("dt")
        return float(dt) if isinstance(dt, (int, float)) else 0.0

    def checkpoint_extra(self, run):
        return {}

    def restore(self, run, state, t0, extra):
        """Nothing beyond the state to restore (py-pde's steppers start afresh at a frame)."""

    def check(self, run, state):
        """Refuse a fixed explicit step that is unstable from the start (a clear error, not NaNs),
        and one longer than a frame interval (py-pde's fixed steppers take at least one step per
        frame, so the frames would drift off their times)."""
        opts = dict(self.solver_options)
        dt = opts.pop("dt", None)
        t = self.traits
        name = t.name
        adaptive = opts.get("adaptive", t.adaptive_default)
        eq, times = run.eq, run.frame_times
        if dt is None or adaptive:
            self._check_adaptive(run, state)
            return
        steps = float(times[-1]) / dt
        if steps > MAX_FIXED_STEPS:
            raise ParameterError("dt", f"dt = {dt:g} s needs {steps:.3g} fixed steps to reach t_end = "
                                 f"{times[-1]:g} s (at most {MAX_FIXED_STEPS:.0e}); use a larger "
                                 "dt or the adaptive default")
        dt_max = None
        if issubclass(self.solver_cls, Stepper):
            dt_max = self.solver_cls(eq, **self._options(run)[0]).fixed_step_limit(state)
        if dt_max is None and hasattr(eq, "explicit_step_limit"):
            dt_max = eq.explicit_step_limit(state)
        if dt_max is not None:
            if dt > dt_max:
                raise ParameterError("dt", f"dt = {dt:g} s cannot be stable for the fixed-step '{name}' solver: the "
                                     f"stability limit of the initial state is {dt_max:.3g} s; use a "
                                     "smaller dt or the adaptive default")
        if not t.lands_on_frames:
            gap = float(np.min(np.diff(times)))
            if dt > gap:
                raise ParameterError("dt", f"dt = {dt:g} s is longer than the shortest frame interval {gap:.3g} s: "
                                     f"the fixed-step '{name}' solver cannot land on the frames; use a smaller "
                                     "dt, fewer or linearly spaced frames, or adaptive=True")
        if t.stability is None or not hasattr(eq, "explicit_rate_bound"):
            return
        th = state[0].data if eq.rotating else state.data
        # a thermal wall hotter than the gas heats it: its temperature bounds the conduction too
        walls = [float(np.max(side["value"])) for side in (eq.bc.values() if isinstance(eq.bc, dict) else [])
                 if isinstance(side, dict) and "value" in side and side.get("type", "value") == "value"]
        theta_max = max([float(th.max())] + walls)
        # a stepper whose sink step is exact or positive is limited by the conduction alone
        bound = eq.explicit_rate_bound(theta_max, sink=not t.exact_sink)
        dt_max = t.stability / bound
        if dt > dt_max:
            raise ParameterError("dt", f"dt = {dt:g} s cannot be stable for the fixed-step '{name}' solver: "
                                 f"its limit at the initial temperature is {dt_max:.3g} s (diffusion and "
                                 "cooling); use a smaller dt, adaptive steps or the scipy solver")

    def _check_adaptive(self, run, state):
        """Refuse an adaptive run whose steps cannot reach t_end: from the first step dt0 and the
        fastest relaxation rate r (Haff time tau = 2/r), a cooling gas whose steps lengthen as
        (1 + t/tau) needs at least (tau/dt0) ln(1 + t_end/tau) steps (t_end/dt0 without cooling)."""
        opts, _ = self._options(run)
        solver = self.solver_cls(run.eq, **opts)
        first = solver.first_step(state) if isinstance(solver, Stepper) else None
        if first is None:
            return
        dt0, limit, rate = first
        t_end = float(run.frame_times[-1]) - float(getattr(state, "t", 0.0) or 0.0)
        if not (dt0 > 0 and math.isfinite(dt0)):
            return
        tau = 2.0 / rate if rate > 0 else math.inf
        steps = t_end / dt0 if not math.isfinite(tau) else tau / dt0 * math.log1p(t_end / tau)
        if steps > MAX_FIXED_STEPS:
            why = {"accuracy": f"{{accuracy={solver.accuracy:g}}} limits the first step to {dt0:.3g} s",
                   "cells": f"the grid's acoustic and diffusive limits (the explicit step of cells "
                            f"{min(run.eq.grid.discretization):.3g} m wide) hold the first step to {dt0:.3g} s"}.get(limit, "")
            raise ParameterError(limit, f"the {self.traits.name} solver needs at least {steps:.2g} steps to reach t_end = "
                                 f"{float(run.frame_times[-1]):.4g} s (at most {MAX_FIXED_STEPS:.0e}): {why}"
                                 + ("; use a larger accuracy" if limit == "accuracy" else "; use fewer cells"))

    def _options(self, run):
        """The stepper's options: py-pde's tolerances made relative to the initial maximum of
        Theta_T (their defaults are absolute and exceed cooled temperatures)."""
        opts = dict(self.solver_options)
        dt = opts.pop("dt", None)
        solver_cls, eq, state0 = self.solver_cls, run.eq, run.state0
        # the scale of py-pde's absolute tolerances: the level's own (the hydrodynamic level's energy
        # density), else the largest temperature (the conduction level's state is Theta)
        th0 = state0[0].data if eq.rotating else state0.data
        scale = float(eq.error_scale(state0)) if hasattr(eq, "error_scale") else float(np.max(th0))
        # scipy by name or a subclass of py-pde's (benchmarks/bench_levels.py passes one)
        scipy = self.solver == "scipy" or issubclass(solver_cls, pde.solvers.ScipySolver)
        if scipy and "atol" not in opts:
            # scipy's default atol = 1e-6 m^2/s^2 exceeds cooled temperatures; this one keeps
            # the relative error control meaningful over six decades of cooling.
            # From the initial state, not the resume point: the same run must see the same atol.
            opts["atol"] = 1e-6 * opts.setdefault("rtol", 1e-6) * scale
        # ``rtol`` is scipy's own option; for the other py-pde solvers it sets tolerance or maxerror
        rtol = opts.pop("rtol", ADAPTIVE_RTOL) if not scipy else ADAPTIVE_RTOL
        signature = inspect.signature(solver_cls).parameters
        if (opts.get("adaptive") and "tolerance" not in opts
                and ("tolerance" in signature or "kwargs" in signature)):
            # py-pde's adaptive tolerance is an absolute error per step in m^2/s^2; its
            # default (1e-4) exceeds the temperatures themselves. Relative to the initial state.
            opts["tolerance"] = rtol * scale
        if "maxerror" not in opts and "maxerror" in signature:
            # implicit / crank-nicolson: py-pde stops the fixed-point iteration when the rms
            # change is below maxerror = 1e-4 m^2/s^2, above the temperatures themselves, so
            # the "implicit" step would stop after one explicit iteration. Relative instead.
            opts["maxerror"] = rtol * scale
        # py-pde's own steppers run the hydrodynamic PDE through its rate on arrays (numpy
        # backend; the rate itself is compiled), the package's "hydro" solver natively
        default = ("numba_mpi" if self.traits.mpi and not self.traits.native
                   else "numpy" if getattr(eq, "level", "") == "hydrodynamic" else "numba")
        opts.setdefault("backend", default)
        return opts, dt

    def integrate(self, run, state, t0, remaining):
        """Step ``state`` from ``t0`` through the frame times ``remaining`` (each handed to
        ``run.on_frame``); returns (final state, its time, info)."""
        t_end = float(run.frame_times[-1])
        trackers = [_FrameTracker(run, remaining)]
        if run.progress:
            run.progress_line = ProgressLine(remaining)
            trackers.append(run.progress_line)
        opts, dt = self._options(run)
        solver = self.solver_cls(run.eq, **opts)
        comm = self.comm()
        cells = None  # the package's steppers and scipy's (Python callbacks) see Ctrl-C themselves
        if isinstance(solver, Stepper):  # the package's steppers report between frames too
            solver.partial = run.partial
        elif not isinstance(solver, pde.solvers.ScipySolver):
            cells = math.prod(run.eq.grid.shape) // (comm.size if comm is not None else 1)
        controller = pde.Controller(solver, t_range=(t0, t_end), tracker=trackers)
        # a cut stepper looks at Ctrl-C between its calls; the flag is up over the whole run (the
        # frames included), so that no MPI rank is interrupted alone, e.g. waiting for rank 0
        with SigintFlag() if cells is not None else contextlib.nullcontext() as sigint:
            _publish_dt(solver, cells, sigint, comm)
            final = controller.run(state, dt=dt)
            if comm is not None and sigint is not None:
                sigint.raised = False  # after the ranks' last agreement: not acted on alone
        if comm is not None and comm.rank != 0:
            return None, t_end, {}
        info = {"solver": str(self.solver), **plain(controller.info), "solver_info": plain(solver.info)}
        if "interrupted" in str(controller.info.get("stop_reason", "")):
            # a cut stepper's ranks, or those of an MPI stepper of the package, stopped together
            # (the others returned from their calls)
            raise RunInterrupted(run._interrupted(), every_rank=cells is not None or comm is not None)
        if final is None or not controller.info.get("successful", True):
            raise SolverFailure(f"the field solver stopped early: {controller.info.get('stop_reason')}")
        return final, float(controller.info.get("t_final", t_end)), info


def _publish_dt(solver, cells=None, sigint=None, comm=None):
    """Make ``solver``'s steppers publish a time step in ``info["dt"]`` when the solver itself does
    not (py-pde's scipy solver without a first step): py-pde's Controller takes its time
    tolerances from it, else they are absolute and fall below one ulp of late frame times
    (continuum.steppers.base.controller_dt). The package's solvers and py-pde's explicit ones
    publish it. With ``cells`` (per rank) the calls are also cut for Ctrl-C (:func:`_cut_calls`)."""
    make = solver.make_stepper

    def make_stepper(state, dt=None):
        step = make(state, dt)
        if cells is not None:
            step = _cut_calls(solver, step, cells, sigint, comm)

        def stepper(state, t_start, t_end):
            t = step(state, t_start, t_end)
            if not solver.info.get("dt"):
                solver.info["dt"] = controller_dt(t_start, t, 1)
            return t

        return stepper

    solver.make_stepper = make_stepper


class PyPDEBackend(Backend):
    """py-pde's Cartesian grids: every field level, periodic axes, the registry's steppers."""

    name = "py-pde"
    levels = ("conduction", "hydrodynamic")
    periodic = True
    takes_meshes = False
    own_stepper = None

    def memory_estimate(self, scene, kept_snapshots):
        """Bytes per run, about (measured per cell: the hydrodynamic level about 125 per conserved
        variable, the conduction level about 300, plus the stepper's work arrays and the kept
        snapshots)."""
        cells = math.prod(int(c) for c in scene.cells)
        nd = len(scene.cells)
        rotating = bool(getattr(scene.model, "carries_rotation", False))
        if scene.field_level() == "hydrodynamic":
            nvar = nd + 2 + rotating
            per_cell = 125.0 * nvar
            per_snapshot = 8.0 * (nd + 2 + rotating)
        else:
            nvar = 1 + rotating
            per_cell = 300.0 + 100.0 * rotating
            per_snapshot = 8.0 * nvar
        per_cell += traits(scene.field_solver()).work_bytes_per_variable * nvar
        return 1.3 * cells * (per_cell + kept_snapshots * per_snapshot)

    def discretisation(self, scene):
        return f"grid {list(scene.cells)}"

    def build(self, scene):
        """(py-pde PDE, initial state, PyPDEDriver) of the scene at its field level."""
        eq, state = scene.field_pde()
        return eq, state, PyPDEDriver(scene.field_solver(), scene.solver_options)


register(PyPDEBackend())
