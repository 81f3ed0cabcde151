"""A scene on the FEniCSx backend: frames, output and checkpoints through continuum.fieldrun.

``Scene(..., backend="fenicsx")`` (or a scene with a ``mesh``, continuum.fenicsx_meshes) runs the
conduction level (DESIGN.md section 4, level 2) with :class:`continuum.fenicsx.FenicsxConduction`
on the scene's mesh (the gmsh body, or DOLFINx's box mesh of the scene's box and cells with its
walls) and writes what a py-pde run writes, with the same machinery (:class:`FenicsxFieldRun` is a
:class:`continuum.fieldrun.FieldRun` whose frames come from the FEniCSx solver instead of a py-pde
Controller):

- ``field.pvd`` + ``field_<k>.vtu``: the P1 mesh with point data ``Theta_T_m2_s2`` and ``phi``
  (continuum.fenicsx.VTKFrames), written atomically after each frame;
- ``checkpoint.npz`` after each frame: the nodal arrays Theta_T^n and Theta_T^{n-1} (BDF2's
  history; Theta_R where the solver has one), the time, the frame, the statistics so far and
  ``fenicsx_scalars`` = [previous step (0: none), steps, rejected steps, Newton iterations];
  read without pickle, refused if damaged or of another scene (FieldRun's checks). A resumed run
  continues with exactly the arrays and step history of the uninterrupted one, so it reproduces it
  bit for bit (serial; tests/test_fenicsx_scene.py);
- ``snapshots.npz`` (the nodal Theta_T of the frames snapshots.png shows), and at the end, through
  continuum.scene_output, ``statistics.csv`` (the py-pde side's columns), ``cooling.png``,
  ``snapshots.png`` (continuum.field_plots.mesh_snapshots_png: tripcolor on the triangles, a
  mid-plane slice in 3D) and ``params.json``.

Time step: at most ``solver_options["dt"]`` [s] if given; by default DT_HAFF_FRACTION of the Haff
time (closures.scales.haff_time) at the hottest node, taken again every STEPS_PER_CHUNK steps, so
that the step grows with the Haff time as the gas cools (about 40 steps per e-fold of time late in
the run, t0 ~ t) and a long t_end costs steps logarithmically. Frames are landed on; the solver
halves a step whose Newton iteration fails or goes negative. The schedule restarts at every frame
from the state there, so a resumed run takes the same steps. ``solver_options["scheme"]``:
"bdf2" (default) or "bdf1"; ``solver_options["accuracy"]`` is passed on where the solver takes one.
Serial only (the VTK writer is).
"""

from __future__ import annotations

import inspect
import time
from types import SimpleNamespace

import numpy as np

from .errors import ParameterError
from .field import SolverFailure, per_extent
from .fieldrun import STATS_COLUMNS, FieldResult, FieldRun, RunInterrupted, _ProgressLine

#: the default largest step, as a fraction of the Haff time of the initial state at its hottest node
DT_HAFF_FRACTION = 0.025
#: steps between two evaluations of the default step
STEPS_PER_CHUNK = 10
DEFAULT_SCHEME = "bdf2"


def acoustic_report(scene, phi, theta_t0):
    """A line saying how far sound travels by t_end along the homogeneous cooling of the mean
    state (phi, theta_t0 [m^2/s^2]),
        s = int_0^t_end c(phi, Theta_hom(t)) dt   [m]   (trapezoid rule on 401 times),
    with c the pressure closure's sound speed (closures.pressure, through closures.transport) and
    Theta_hom the homogeneous solution (continuum.homogeneous.cool), against L = half the body's
    largest extent: the frozen-phi conduction level holds while s/L is well below 1 (DESIGN.md
    section 2)."""
    from closures.transport import transport_for_model

    from .homogeneous import cool

    length = 0.5 * max(hi - lo for lo, hi in scene.box)
    times = np.linspace(0.0, scene.t_end, 401)
    transport = scene.transport if scene.transport is not None else transport_for_model(scene.model)
    theta = cool(scene.model, phi, theta_t0, scene.t_end, t_eval=times).theta_t
    c = np.asarray(transport.pressure.sound_speed(phi, theta), float)
    travelled = float(np.sum(0.5 * (c[1:] + c[:-1]) * np.diff(times)))
    return (f"conduction level (phi frozen): by t_end = {scene.t_end:g} s sound travels {travelled:.3g} m "
            f"(homogeneous cooling of the mean state) = {travelled / length:.2g} x {length:.3g} m (half the "
            "largest extent); the frozen phi holds while this is well below 1")


class _NodalState:
    """The solver's state as FieldRun sees it: ``data`` (arrays, nodes) of the nodal arrays."""

    def __init__(self, data):
        self.data = data

    def copy(self):
        return _NodalState(np.array(self.data, copy=True))


class _PointSeries:
    """VTKFrames with the interface FieldRun's frames use (write_frame, entries, stem)."""

    def __init__(self, frames):
        self.frames = frames
        self.stem = frames.series.stem

    @property
    def entries(self):
        return self.frames.series.entries

    @entries.setter
    def entries(self, value):
        self.frames.series.entries = value

    def write_frame(self, index, t, _data):
        self.frames.write(index, t)


class FenicsxEquation:
    """The FieldRun side of a :class:`continuum.fenicsx.FenicsxConduction`: statistics columns,
    frame checks, snapshots and the mesh of the figures. No physics."""

    level = "conduction"
    grid = None

    def __init__(self, solver, model):
        from dolfinx import plot

        from .fenicsx import _meshio_cells
        from .field_plots import MeshGeometry

        self.solver = solver
        self.model = model
        self.rotating = bool(model.carries_rotation) and hasattr(solver, "theta_r")
        tdim = solver.mesh.topology.dim
        self.stats_columns = STATS_COLUMNS[:-1] + ["energy_J" + per_extent(model.particles,
                                                                          SimpleNamespace(num_axes=tdim))]
        topology, cell_types, x = plot.vtk_mesh(solver.V)
        self.mesh_plot = MeshGeometry(np.asarray(x, float), _meshio_cells(topology, cell_types)[0][1], tdim)

    def _history(self):
        s = self.solver
        arrays = [s.u_n.x.array, s.u_nm1.x.array]
        if self.rotating:  # Theta_R^n and Theta_R^{n-1}: BDF2's Theta_R extrapolation needs both
            arrays += [np.asarray(s._r[0]), np.asarray(s._r[1])]
        return arrays

    def state(self):
        """The nodal arrays: Theta_T^n, Theta_T^{n-1} (and Theta_R^n, Theta_R^{n-1}: Model II,
        lumped P1, whose sink points are the nodes) [m^2/s^2]."""
        return _NodalState(np.array(self._history(), float))

    def load(self, state, t, scalars):
        """Put a checkpoint's arrays and step history back into the solver."""
        s = self.solver
        s.u_n.x.array[:] = state.data[0]
        s.u.x.array[:] = state.data[0]
        s.u_nm1.x.array[:] = state.data[1]
        if self.rotating:
            s.theta_r[:] = state.data[2]
            s._r = [np.array(state.data[2], float), np.array(state.data[3], float)]
        dt_prev, steps, rejected, newton = (float(v) for v in scalars)
        s._dt_prev = dt_prev if dt_prev > 0 else None
        s.steps, s.rejected, s.newton_iterations = int(steps), int(rejected), int(newton)
        s.t = float(t)

    def scalars(self):
        s = self.solver
        return np.array([s._dt_prev or 0.0, s.steps, s.rejected, s.newton_iterations], float)

    def frame_statistics(self, state):
        return self.solver.statistics()

    def snapshot(self, state):
        """Theta_T (and Theta_R) at the nodes [m^2/s^2]."""
        return np.array([state.data[0]] + ([state.data[2]] if self.rotating else []), float)

    def snapshot_fields(self, snap):
        snap = np.asarray(snap)
        return {"theta_t": snap[0], **({"theta_r": snap[1]} if self.rotating and len(snap) > 1 else {})}

    def check_frame(self, state, t):
        th = state.data[0]
        if not np.all(np.isfinite(th)) or np.any(th <= 0):
            raise SolverFailure(f"the FEniCSx solution is not positive and finite at t = {t:g} s")

    def restore(self, row):
        """Nothing to restore from a checkpoint's statistics at this level."""


class FenicsxFieldRun(FieldRun):
    """FieldRun's frames, checkpoints, snapshots and resume on a FEniCSx solver (see the module)."""

    CHECKPOINT_EXTRA = ("fenicsx_scalars",)

    def __init__(self, eq, frame_times, *, dt, step_of_state, **kw):
        super().__init__(eq, eq.state(), frame_times, solver="fenicsx", **kw)
        self.dt = None if dt is None else float(dt)
        if self.dt is not None and self.frame_times[-1] / self.dt > self.MAX_FIXED_STEPS:
            raise ParameterError("dt", f"dt = {self.dt:g} s needs {self.frame_times[-1] / self.dt:.3g} steps to reach "
                                 f"t_end = {self.frame_times[-1]:g} s (at most {self.MAX_FIXED_STEPS:.0e}); use a larger "
                                 "dt or the default step")
        self.step_of_state = step_of_state
        self._scalars = None
        self.dt_range = [np.inf, 0.0]

    def _advance(self, t_frame):
        """Steps up to ``t_frame`` [s]: the fixed largest step, or the default one taken again every
        STEPS_PER_CHUNK steps from the state (see the module)."""
        solver = self.eq.solver
        while solver.t < t_frame:
            dt = self.dt if self.dt is not None else self.step_of_state(solver)
            self.dt_range = [min(self.dt_range[0], dt), max(self.dt_range[1], dt)]
            solver.advance(min(t_frame, solver.t + STEPS_PER_CHUNK * dt), dt)

    def _field_data(self, state):
        return None  # the VTK frame takes the solver's point data (continuum.fenicsx.VTKFrames)

    def _checkpoint_extra(self):
        return {"fenicsx_scalars": self.eq.scalars()}

    def _restore_extra(self, extra):
        scalars = extra["fenicsx_scalars"]
        if scalars.shape != (4,) or scalars[0] < 0 or np.any(scalars[1:] < 0):
            raise ValueError(f"--resume: the checkpoint in {self.out_dir} is damaged (fenicsx_scalars "
                             f"{scalars!r}); run the scene again with --force")
        self._scalars = scalars

    def run(self, resume=False):
        from .fenicsx import FenicsxFailure, VTKFrames

        if self.out_dir is not None:
            self.vtk = _PointSeries(VTKFrames(self.out_dir, self.eq.solver))
        if resume:
            state, t0 = self._load_checkpoint()
            self.eq.load(state, t0, self._scalars)
        t_end = float(self.frame_times[-1])
        start = time.perf_counter()
        info = {"solver": "fenicsx"}
        if self.next_frame >= self.frame_times.size:
            info["note"] = "already complete"
        else:
            remaining = self.frame_times[self.next_frame:]
            progress = _ProgressLine(remaining) if self.progress else None
            solver = self.eq.solver
            try:
                for t in remaining:
                    self._advance(float(t))
                    self._on_frame(self.eq.state(), float(t))
                    if progress is not None:
                        progress.handle(None, float(t))
            except KeyboardInterrupt:
                where = f"; resume from {self.out_dir} with --resume" if self.out_dir else ""
                raise RunInterrupted(f"run interrupted at frame {self.next_frame - 1}{where}") from None
            except FenicsxFailure as err:
                raise SolverFailure(str(err)) from None
            finally:
                if progress is not None:
                    progress.finalize()
            s = self.eq.solver
            info.update({"scheme": s.scheme, "dt_fixed_s": self.dt, "dt_largest_s": self.dt_range[1],
                         "dt_smallest_s": self.dt_range[0], "steps": s.steps, "rejected": s.rejected,
                         "newton_iterations": s.newton_iterations, "dofs": s.V.dofmap.index_map.size_global,
                         "cells": s.mesh.topology.index_map(s.mesh.topology.dim).size_global, "t_final": t_end})
        info["wall_time_s"] = time.perf_counter() - start
        rows = np.array(self.rows)
        stats = {name: rows[:, i] for i, name in enumerate(self.eq.stats_columns)}
        return FieldResult(t=stats["t_s"], stats=stats, final=self.eq.state(), info=info, snapshots=self.snapshots)


def build_solver(scene):
    """(FenicsxConduction, the domain) of a scene: its gmsh body or DOLFINx's box mesh of its box
    and cells; ParameterError for what the solver refuses (e.g. a model it cannot run)."""
    from . import fenicsx

    opts = scene.solver_options
    if scene.mesh is not None:
        domain = scene.mesh.domain(scene.walls)
    else:
        domain = fenicsx.box_domain(scene.box, scene.cells, scene.walls, cell_type=opts.get("cell_type", "triangle"))
    phi, th, _ = scene.fields()
    kw = {"conductivity": scene.conductivity_closure(th), "scheme": opts.get("scheme", DEFAULT_SCHEME)}
    accepted = inspect.signature(fenicsx.FenicsxConduction).parameters
    if opts.get("accuracy") is not None:
        if "accuracy" not in accepted:
            raise ParameterError("accuracy", "--accuracy: this FEniCSx solver takes fixed steps (give --dt S, the "
                                 "largest step)")
        kw["accuracy"] = opts["accuracy"]
    if "theta_r0" in accepted:  # Model II: the initial Theta_R
        kw["theta_r0"] = scene.theta_r0
    try:
        solver = fenicsx.FenicsxConduction(scene.model, domain, scene.phi, scene.theta_t0, **kw)
    except NotImplementedError as err:
        raise ParameterError("model", f"the FEniCSx backend cannot run {scene.model.name}: {err}") from None
    return solver, domain


def default_dt(scene, solver):
    """The default step of the solver's state [s]: DT_HAFF_FRACTION of the Haff time at its hottest
    node (closures.scales.haff_time at the mean phi)."""
    from closures.scales import haff_time

    phi = float(np.mean(solver.phi_nodes))
    return DT_HAFF_FRACTION * float(haff_time(scene.model, phi, float(np.max(solver.theta))))


def run_fenicsx(scene, out, *, resume=False, progress=False, stop_after=None, keep=None, log=None):
    """Run ``scene`` on the FEniCSx backend (frames into ``out`` if given); returns
    (continuum.fieldrun.FieldResult, FenicsxEquation), as Scene._field_run does for py-pde."""
    solver, _ = build_solver(scene)
    if solver.comm.size > 1 and out is not None:
        raise ParameterError("backend", "--backend fenicsx writes its output from serial runs only (no mpirun)")
    eq = FenicsxEquation(solver, scene.model)
    runner = FenicsxFieldRun(eq, scene.frame_times(), dt=scene.solver_options.get("dt"),
                             step_of_state=lambda s: default_dt(scene, s), out_dir=out,
                             fingerprint=scene.fingerprint(), progress=progress, stop_after=stop_after,
                             keep_snapshots=scene.snapshot_frames() if keep is None else keep, log=log)
    return runner.run(resume=resume), eq
