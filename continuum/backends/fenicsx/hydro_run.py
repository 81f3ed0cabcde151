"""The FEniCSx backend's hydrodynamic level in the one run loop: its equation view and driver.

:func:`build_hydro` gives continuum.run.loop.FieldRun a :class:`FenicsxHydroEquation` (statistics,
frame checks, snapshots, VTK arrays of a :class:`continuum.backends.fenicsx.hydro.FenicsxHydro`) and
a :class:`FenicsxHydroDriver` (advances it between frames), so that a run writes what the py-pde
hydrodynamic level writes:

- ``field.pvd`` + ``field_<k>.vtu``: the mesh with cell data ``phi``, ``velocity_m_s`` (three
  components), ``Theta_T_m2_s2`` (and ``Theta_R_m2_s2`` for Model II), written atomically;
- ``checkpoint.npz`` after each frame: the conserved state of every cell, and ``fenicsx_hydro`` =
  [steps, rejected steps, the step's shrink factor, the energy removed, the acoustic, diffusive
  and relaxation rates of the state (the next step's limits; -1: not yet computed), the smallest
  and largest step so far (0: none)]; a resumed run takes exactly the steps of the uninterrupted
  one, so it reproduces it bit for bit;
- ``statistics.csv`` (continuum.backends.fenicsx.hydro.STATS), ``cooling.png``, ``snapshots.png``
  (the cell values averaged to the nodes) and ``params.json``.

Solver options (``solver_options``): ``dt`` [s] (fixed steps of at most dt; without it the adaptive
step), ``cfl``, ``cfl_diff``, ``accuracy`` (the largest fraction of the local cooling per step) in
(0, 1], ``viscous`` (True/False), ``diffusion`` ("auto", "explicit", "sts") and ``sts_max``
(continuum.backends.fenicsx.hydro), ``cell_type`` (a box scene's mesh: "triangle"). Serial output
(the VTK writer is); the solver itself runs under MPI.
"""

from __future__ import annotations

import math
import time
from types import SimpleNamespace

import numpy as np

from continuum.backends.base import Driver
from continuum.backends.fenicsx.output import PHI_NAME, THETA_R_NAME, THETA_T_NAME, FrameSeries, RunState
from continuum.equations.units import per_extent
from continuum.errors import ParameterError, SolverFailure
from continuum.run.progress import ProgressLine

OPTIONS = ("dt", "cfl", "cfl_diff", "accuracy", "viscous", "diffusion", "sts_max", "cell_type")
#: the most steps a run may need, about (refused before it starts)
MAX_STEPS = 1e8
#: a fixed step above this multiple of the initial state's explicit limit is refused (as the
#: py-pde level's continuum.equations.hydro.HydroPDE.FIXED_STEP_FACTOR)
FIXED_STEP_FACTOR = 0.9
PROGRESS_EVERY_S = 0.25
_MESHIO = {1: "line", 2: "triangle", 3: "tetra"}


class FenicsxHydroEquation:
    """The FieldRun side of a FenicsxHydro: statistics columns, frame checks, snapshots, VTK arrays
    and the mesh of the figures. No physics."""

    level = "hydrodynamic"
    grid = None

    def __init__(self, solver):
        from continuum.backends.fenicsx.hydro import STATS
        from continuum.io.plots import MeshGeometry

        self.solver = solver
        self.model = solver.model
        self.rotating = solver.rotating
        suffix = per_extent(self.model.particles, SimpleNamespace(num_axes=solver.nd))
        extensive = ("energy_J", "kinetic_energy_J", "dissipated_J", "mass_kg")
        self.stats_columns = [c + suffix if c in extensive else c for c in STATS]
        g = solver.geo
        self.points = np.asarray(solver.mesh.geometry.x, float)
        self.cells = np.asarray(g.cell_vertices[: g.n_owned], np.int64)
        self.mesh_plot = MeshGeometry(self.points, self.cells, solver.nd)
        # the node average of the cell values (snapshots.png draws nodal fields)
        counts = np.bincount(self.cells.ravel(), minlength=self.points.shape[0]).astype(float)
        self._node_weight = 1.0 / np.maximum(counts, 1.0)

    def state(self):
        return RunState(np.array(self.solver.U, float))

    def _of(self, state, method):
        """The solver's ``method`` (primitives, statistics) evaluated on ``state`` instead of its own."""
        s = self.solver
        saved = s.U
        try:
            s.U = state.data
            return getattr(s, method)()
        finally:
            s.U = saved

    def _primitives(self, state):
        return self._of(state, "primitives")

    def frame_statistics(self, state):
        return self._of(state, "statistics")

    def _nodal(self, values):
        k = self.cells.shape[1]
        return np.bincount(self.cells.ravel(), weights=np.repeat(values, k), minlength=self.points.shape[0]) \
            * self._node_weight

    def snapshot(self, state):
        """phi, Theta_T (and Theta_R) of a frame averaged to the mesh nodes (snapshots.png)."""
        phi, _, th, tr = self._primitives(state)
        out = {"phi": self._nodal(phi), "theta_t": self._nodal(th)}
        if self.rotating:
            out["theta_r"] = self._nodal(tr)
        return out

    def snapshot_fields(self, snap):
        return snap

    def check_frame(self, state, t):
        from continuum.discretisation import hydro_kernels as hk

        if self.solver.check_state(state.data)[0] != hk.OK:
            raise SolverFailure(f"the FEniCSx hydrodynamic state is outside the fluid range at t = {t:g} s")

    def restore(self, row):
        """Nothing: the removed energy comes back with the driver's checkpoint arrays."""

    def frame_fields(self, state):
        """The VTK cell data of a frame (the py-pde hydrodynamic level's array names)."""
        phi, u, th, tr = self._primitives(state)
        vel = np.zeros((3, phi.size))
        vel[: u.shape[0]] = u
        out = {PHI_NAME: phi, "velocity_m_s": vel, THETA_T_NAME: th}
        if self.rotating:
            out[THETA_R_NAME] = tr
        return out


class FenicsxHydroDriver(Driver):
    """Advances a :class:`FenicsxHydroEquation`'s solver between frames (the module docstring)."""

    checkpoint_names = ("fenicsx_hydro",)

    def __init__(self, eq):
        self.eq = eq

    def series(self, out_dir, eq):
        """The VTKSeries of the mesh's owned cells."""
        from pathlib import Path

        from continuum.io.vtk import VTKSeries

        Path(out_dir).mkdir(parents=True, exist_ok=True)
        series = VTKSeries.from_mesh(out_dir, eq.points, [(_MESHIO[eq.solver.nd], eq.cells)])
        return FrameSeries(series, series.write_frame)

    def checkpoint_extra(self, run):
        return {"fenicsx_hydro": self.eq.solver.loop_state()}

    def restore(self, run, state, t0, extra):
        try:
            self.eq.solver.set_loop_state(state.data, t0, extra["fenicsx_hydro"])
        except ValueError:
            raise ValueError(f"--resume: the checkpoint in {run.out_dir} is damaged (fenicsx_hydro "
                             f"{extra['fenicsx_hydro']!r}); run the scene again with --force") from None

    def check(self, run, state):
        """Refuse, before the first step: output from several ranks; a fixed step above
        FIXED_STEP_FACTOR of the initial state's acoustic and diffusive limits (it cannot be
        stable) or needing more than MAX_STEPS steps; an adaptive run whose steps cannot reach
        t_end (from the first step dt0 and the Haff time tau = 2/r of the fastest relaxation rate r,
        at least (tau/dt0) ln(1 + t_end/tau) steps, as the py-pde backend estimates)."""
        s = self.eq.solver
        if s.comm.size > 1 and run.out_dir is not None:
            raise ParameterError("backend", "{backend=fenicsx} writes its output from serial runs only (no mpirun)")
        t_end = float(run.frame_times[-1]) - float(s.t)
        amax, dmax, rmax = s.step_rates()
        if s.dt_fixed is not None:
            if t_end / s.dt_fixed > MAX_STEPS:
                raise ParameterError("dt", f"dt = {s.dt_fixed:g} s needs {t_end / s.dt_fixed:.3g} steps to reach t_end "
                                     f"(at most {MAX_STEPS:.0e}); use a larger dt or the adaptive step")
            # the diffusion of a fixed step is split off and super-time-stepped where it would
            # limit it (FenicsxHydro.advance), so only the acoustic rate bounds it then
            explicit = s.viscous and not s.splits_diffusion
            rate = amax + (dmax if explicit else 0.0)  # the loop's explicit limit (hydro_kernels.step_length)
            if rate > 0 and s.dt_fixed > FIXED_STEP_FACTOR / rate:
                which = "acoustic and diffusive" if explicit else "acoustic"
                raise ParameterError("dt", f"dt = {s.dt_fixed:g} s cannot be stable: the {which} limit of the initial "
                                     f"state on this mesh is {FIXED_STEP_FACTOR / rate:.3g} s; use a smaller dt or the "
                                     "adaptive default")
            return
        stages = s.sts_max if s.splits_diffusion else 0
        diffusive = s.cfl_diff * (0.5 * (stages * stages + stages - 2.0) if stages else 1.0)
        limits = {"h": min(s.cfl / amax if amax > 0 else math.inf,
                           diffusive / dmax if s.viscous and dmax > 0 else math.inf),
                  "accuracy": s.accuracy / rmax if rmax > 0 else math.inf}
        limit = min(limits, key=limits.get)
        dt0 = limits[limit]
        if not (dt0 > 0 and math.isfinite(dt0)):
            return
        tau = 2.0 / rmax if rmax > 0 else math.inf
        steps = t_end / dt0 if not math.isfinite(tau) else tau / dt0 * math.log1p(t_end / tau)
        if steps > MAX_STEPS:
            why = ("{accuracy} limits the first step" if limit == "accuracy"
                   else "the mesh's acoustic and diffusive limits hold the first step")
            raise ParameterError(limit, f"the FEniCSx hydrodynamic level needs at least {steps:.2g} steps to reach "
                                 f"t_end (at most {MAX_STEPS:.0e}): {why} to {dt0:.3g} s; "
                                 + ("use a larger accuracy" if limit == "accuracy" else "use a larger h"))

    def integrate(self, run, state, t0, remaining):
        from continuum.backends.fenicsx.hydro import FenicsxHydroFailure

        s = self.eq.solver
        progress = ProgressLine(remaining) if run.progress else None
        run.progress_line = progress
        last = [time.perf_counter()]

        def on_step(t):
            now = time.perf_counter()
            if now - last[0] >= PROGRESS_EVERY_S:
                last[0] = now
                run.partial(t)

        s.on_step = on_step
        try:
            for t in remaining:
                s.advance(float(t))
                run.on_frame(self.eq.state(), float(t))
                if progress is not None:
                    progress.handle(None, float(t))
        except FenicsxHydroFailure as err:
            raise SolverFailure(str(err)) from None
        finally:
            if progress is not None:
                progress.finalize()
        info = {"solver": "fenicsx-hydro", "scheme": "finite volumes, HLL, Barth-Jespersen, SSP-RK2",
                "cfl": s.cfl, "cfl_diff": s.cfl_diff, "accuracy": s.accuracy, "dt_fixed_s": s.dt_fixed,
                "dt_largest_s": s.dt_range[1], "dt_smallest_s": s.dt_range[0], "steps": s.steps,
                "rejected": s.rejected, "diffusion": s.diffusion, "sts_steps": s.sts_steps,
                "cells": int(s.comm.allreduce(s.geo.n_owned)), "t_final": s.t}
        return self.eq.state(), float(run.frame_times[-1]), info


def validate_hydro(scene):
    """Refuse solver options the hydrodynamic level on a mesh does not take, or out of range."""
    opts = scene.solver_options or {}
    unknown = sorted(set(opts) - set(OPTIONS))
    if unknown:
        raise ParameterError("solver_options", f"solver_options {unknown} are not options of the FEniCSx hydrodynamic "
                             f"level (it takes {', '.join(OPTIONS)})")
    for name in ("cfl", "cfl_diff", "accuracy"):
        value = opts.get(name)
        if value is not None and not (isinstance(value, (int, float)) and 0 < float(value) <= 1):
            raise ParameterError(name, f"{{{name}}} must be in (0, 1], got {value!r}")
    from continuum.backends.fenicsx.hydro import DIFFUSION

    if opts.get("diffusion", "auto") not in DIFFUSION:
        raise ParameterError("diffusion", f"{{diffusion}} must be one of {', '.join(DIFFUSION)}, got "
                             f"{opts.get('diffusion')!r}")
    sts_max = opts.get("sts_max", 2)
    if not (isinstance(sts_max, int) and not isinstance(sts_max, bool) and 2 <= sts_max <= 10 ** 4):
        raise ParameterError("sts_max", f"{{sts_max}} (RKL2 stages per half step) must be a whole number in [2, 10000], "
                             f"got {sts_max!r}")
    if opts.get("cell_type", "triangle") not in ("triangle", "tetrahedron"):
        raise ParameterError("cell_type", "the hydrodynamic level on a mesh takes simplices: cell_type 'triangle' "
                             f"(tetrahedra in 3D), got {opts.get('cell_type')!r}")


def build_solver(scene):
    """The FenicsxHydro of a scene (its gmsh body, or DOLFINx's simplex mesh of its box)."""
    from continuum.backends import fenicsx
    from continuum.backends.fenicsx.hydro import FenicsxHydro

    opts = dict(scene.solver_options or {})
    if scene.mesh is not None:
        domain = scene.mesh.domain(scene.walls)
    else:
        domain = fenicsx.box_domain(scene.box, scene.cells, scene.walls, cell_type="triangle")
    kw = {k: opts[k] for k in ("dt", "cfl", "cfl_diff", "accuracy", "viscous", "diffusion", "sts_max") if k in opts}
    phi, th, _ = scene.fields()
    theta_r0 = scene.theta_r0 if scene.model.carries_rotation else None
    if isinstance(theta_r0, str):
        theta_r0 = None
    return FenicsxHydro(scene.model, domain, scene.phi, scene.theta_t0, theta_r0=theta_r0,
                        velocity0=scene.velocity0, transport=scene.transport_closures(th), **kw)


def build_hydro(scene):
    """(FenicsxHydroEquation, its state, FenicsxHydroDriver) of a scene."""
    solver = build_solver(scene)
    eq = FenicsxHydroEquation(solver)
    return eq, eq.state(), FenicsxHydroDriver(eq)
