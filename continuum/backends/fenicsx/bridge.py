"""The FEniCSx backend's glue: a Scene, the FEniCSx solver and the one run loop.

:class:`FenicsxBackend` (registered as "fenicsx") states what the backend runs and builds, for
``Scene(..., backend="fenicsx")`` or a scene with a ``mesh`` (continuum.backends.fenicsx.meshes),
the conduction level (docs/design.md section 4, level 2) with
:class:`continuum.backends.fenicsx.FenicsxConduction` on the scene's mesh (the gmsh body, or
DOLFINx's box mesh of the scene's box and cells with its walls). :class:`FenicsxEquation` is the
run loop's view of the solver (statistics, frame checks, snapshots) and :class:`FenicsxDriver`
advances it between frames, so continuum.run.loop.FieldRun writes what a py-pde run writes:

- ``field.pvd`` + ``field_<k>.vtu``: the P1 mesh with point data ``Theta_T_m2_s2`` and ``phi``
  (continuum.backends.fenicsx.VTKFrames), written atomically after each frame;
- ``checkpoint.npz`` after each frame: the nodal arrays Theta_T^n and Theta_T^{n-1} (BDF2's
  history; Theta_R where the solver has one), the time, the frame, the statistics so far,
  ``fenicsx_scalars`` = [previous step (0: none), steps, rejected steps, Newton iterations] and the
  adaptive stepper's state: ``fenicsx_control`` = [proposed next step (0: none), steps rejected by
  the error estimate, accepted states in the estimate's history (1-3), their times t_{n-1} and
  t_{n-2}, smallest and largest step so far (0: none)] and ``fenicsx_history`` = the state at
  t_{n-2} (Theta_T, and Theta_R where the solver has one); read without pickle, refused if damaged
  or of another scene (FieldRun's checks). A resumed run continues with exactly the arrays, step
  history and step proposal of the uninterrupted one, so it reproduces it bit for bit (serial;
  tests/test_fenicsx_scene.py);
- ``snapshots.npz`` (the nodal Theta_T of the frames snapshots.png shows), and at the end, through
  continuum.scene.outputs, ``statistics.csv`` (the py-pde side's columns), ``cooling.png``,
  ``snapshots.png`` (continuum.io.plots.mesh_snapshots_png: tripcolor on the triangles, a
  mid-plane slice in 3D) and ``params.json``.

Time step: by default the solver's adaptive step at its default accuracy
(continuum.backends.fenicsx.conduction.DEFAULT_ACCURACY = 1e-4: the global relative error in time
stays below it, FenicsxConduction.error_estimate); ``solver_options["accuracy"]`` sets it, and
``solver_options["dt"]`` [s] with it is the largest step. ``solver_options["dt"]`` alone gives fixed
steps of at most dt. Frames are landed on; the solver halves a step whose Newton iteration fails or
goes negative. ``solver_options["scheme"]``: "bdf2" (default) or "bdf1". Serial only (the VTK
writer is).
"""

from __future__ import annotations

import inspect
import math
import time
from types import SimpleNamespace

import numpy as np

from continuum.backends.base import Backend, Driver, register
from continuum.backends.fenicsx.output import FrameSeries, RunState
from continuum.equations.units import STATS_COLUMNS, per_extent
from continuum.errors import ParameterError, SolverFailure
from continuum.run.progress import ProgressLine

#: the step of :func:`default_dt`, as a fraction of the Haff time at the hottest node
DT_HAFF_FRACTION = 0.025
DEFAULT_SCHEME = "bdf2"
#: Bytes per cell of a FEniCSx run, about (P1 mesh, forms, the LU factors of MUMPS).
BYTES_PER_CELL = 4000.0


def acoustic_report(scene, phi, theta_t0):
    """A line saying how far sound travels by t_end along the homogeneous cooling of the mean
    state (phi, theta_t0 [m^2/s^2]),
        s = int_0^t_end c(phi, Theta_hom(t)) dt   [m]   (trapezoid rule on 401 times),
    with c the pressure closure's sound speed (closures.pressure, through closures.transport) and
    Theta_hom the homogeneous solution (continuum.homogeneous.cool), against L = half the body's
    largest extent: the frozen-phi conduction level holds while s/L is well below 1 (docs/design.md
    section 2)."""
    from continuum.homogeneous import cool

    length = 0.5 * max(hi - lo for lo, hi in scene.box)
    times = np.linspace(0.0, scene.t_end, 401)
    transport = scene.transport_closures()
    theta = cool(scene.model, phi, theta_t0, scene.t_end, t_eval=times).theta_t
    c = np.asarray(transport.pressure.sound_speed(phi, theta), float)
    travelled = float(np.sum(0.5 * (c[1:] + c[:-1]) * np.diff(times)))
    return (f"conduction level (phi frozen): by t_end = {scene.t_end:g} s sound travels {travelled:.3g} m "
            f"(homogeneous cooling of the mean state) = {travelled / length:.2g} x {length:.3g} m (half the "
            "largest extent); the frozen phi holds while this is well below 1")


class FenicsxEquation:
    """The FieldRun side of a :class:`continuum.backends.fenicsx.FenicsxConduction`: statistics columns,
    frame checks, snapshots and the mesh of the figures. No physics."""

    level = "conduction"
    grid = None

    def __init__(self, solver, model):
        from dolfinx import plot

        from continuum.backends.fenicsx import meshio_cells
        from continuum.io.plots import MeshGeometry

        self.solver = solver
        self.model = model
        self.rotating = bool(model.carries_rotation) and hasattr(solver, "theta_r")
        tdim = solver.mesh.topology.dim
        self.stats_columns = STATS_COLUMNS[:-1] + ["energy_J" + per_extent(model.particles,
                                                                          SimpleNamespace(num_axes=tdim))]
        topology, cell_types, x = plot.vtk_mesh(solver.V)
        self.mesh_plot = MeshGeometry(np.asarray(x, float), meshio_cells(topology, cell_types)[0][1], tdim)

    def _history(self):
        s = self.solver
        arrays = [s.u_n.x.array, s.u_nm1.x.array]
        if self.rotating:  # Theta_R^n and Theta_R^{n-1}: BDF2's Theta_R extrapolation needs both
            arrays += [np.asarray(s._r[0]), np.asarray(s._r[1])]
        return arrays

    def state(self):
        """The nodal arrays: Theta_T^n, Theta_T^{n-1} (and Theta_R^n, Theta_R^{n-1}: Model II,
        lumped P1, whose sink points are the nodes) [m^2/s^2]."""
        return RunState(np.array(self._history(), float))

    def load(self, state, t, scalars, control=None, history=None):
        """Put a checkpoint's arrays, step history and step control back into the solver
        (``control``, ``history``: :meth:`control` and :meth:`history`'s arrays)."""
        s = self.solver
        s.u_n.x.array[:] = state.data[0]
        s.u.x.array[:] = state.data[0]
        s.u_nm1.x.array[:] = state.data[1]
        rot = self.rotating
        if rot:
            s.theta_r[:] = state.data[2]
            s._r = [np.array(state.data[2], float), np.array(state.data[3], float)]
        dt_prev, steps, rejected, newton = (float(v) for v in scalars)
        s._dt_prev = dt_prev if dt_prev > 0 else None
        s.steps, s.rejected, s.newton_iterations = int(steps), int(rejected), int(newton)
        s.t = float(t)
        if control is None:
            return
        h, rejected_error, n_hist, t1, t2, dt_small, dt_large = (float(v) for v in control)
        s._h = h if h > 0 else None
        s.rejected_error = int(rejected_error)
        s.dt_range = [dt_small if dt_small > 0 else math.inf, dt_large]
        hist = [(s.t, np.array(state.data[0], float), s._r[0].copy() if rot else None),
                (t1, np.array(state.data[1], float), s._r[1].copy() if rot else None),
                (t2, np.array(history[0], float), np.array(history[1], float) if rot else None)]
        s._hist = hist[: int(n_hist)]

    def scalars(self):
        s = self.solver
        return np.array([s._dt_prev or 0.0, s.steps, s.rejected, s.newton_iterations], float)

    def control(self):
        """The adaptive stepper's state (the module's ``fenicsx_control``)."""
        s = self.solver
        times = [h[0] for h in s._hist[1:3]] + [0.0] * (3 - len(s._hist))
        small, large = s.dt_range
        return np.array([s._h or 0.0, s.rejected_error, len(s._hist), *times,
                         small if math.isfinite(small) else 0.0, large], float)

    def history(self):
        """The state at t_{n-2} (Theta_T, and Theta_R where the solver has one; the module's
        ``fenicsx_history``), the state at t_n while the history is shorter."""
        s = self.solver
        old = s._hist[2] if len(s._hist) > 2 else s._hist[0]
        return np.array([old[1]] + ([old[2]] if self.rotating else []), float)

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

    def frame_fields(self, state):
        """None: a VTK frame takes the solver's point data (VTKFrames)."""
        return None


#: the most fixed steps a FEniCSx run may need (each is a Newton solve on the mesh, milliseconds to
#: seconds: a longer run is refused before it starts)
MAX_STEPS = 1e7
#: how often [s] the run loop hears of the steps between frames (its progress line and estimate)
PROGRESS_EVERY_S = 0.25


class FenicsxDriver(Driver):
    """Advances a :class:`FenicsxEquation`'s solver between frames for the one run loop
    (continuum.run.loop.FieldRun), with the largest step ``dt`` [s] (None: none): adaptive steps
    where the solver has an accuracy or no ``dt`` is given, else fixed steps of at most ``dt``
    (FenicsxConduction.advance); its checkpoint adds ``fenicsx_scalars``, ``fenicsx_control`` and
    ``fenicsx_history`` (the module)."""

    checkpoint_names = ("fenicsx_scalars", "fenicsx_control", "fenicsx_history")

    def __init__(self, eq, dt):
        self.eq = eq
        self.dt = None if dt is None else float(dt)

    def comm(self):
        return None  # serial: the VTK writer is (check refuses mpirun with an output folder)

    def series(self, out_dir, eq):
        from continuum.backends.fenicsx import VTKFrames

        frames = VTKFrames(out_dir, eq.solver)
        return FrameSeries(frames.series, lambda index, t, _data: frames.write(index, t))

    def dt_fixed(self):
        return 0.0  # frames are landed on exactly

    def checkpoint_extra(self, run):
        return {"fenicsx_scalars": self.eq.scalars(), "fenicsx_control": self.eq.control(),
                "fenicsx_history": self.eq.history()}

    def restore(self, run, state, t0, extra):
        scalars, control, history = (extra[n] for n in self.checkpoint_names)
        rows = 2 if self.eq.rotating else 1
        if (scalars.shape != (4,) or scalars[0] < 0 or np.any(scalars[1:] < 0) or control.shape != (7,)
                or np.any(control < 0) or control[2] not in (1.0, 2.0, 3.0)
                or history.shape != (rows,) + state.data.shape[1:]):
            raise ValueError(f"--resume: the checkpoint in {run.out_dir} is damaged (fenicsx_scalars "
                             f"{scalars!r}, fenicsx_control {control!r}, fenicsx_history of shape "
                             f"{history.shape}); run the scene again with --force")
        self.eq.load(state, t0, scalars, control, history)

    def check(self, run, state):
        if self.eq.solver.comm.size > 1 and run.out_dir is not None:
            raise ParameterError("backend", "{backend=fenicsx} writes its output from serial runs only (no mpirun)")
        fixed = self.dt is not None and self.eq.solver.accuracy is None
        if fixed and run.frame_times[-1] / self.dt > MAX_STEPS:
            raise ParameterError("dt", f"dt = {self.dt:g} s needs {run.frame_times[-1] / self.dt:.3g} steps to reach "
                                 f"t_end = {run.frame_times[-1]:g} s (at most {MAX_STEPS:.0e}: each is a Newton solve "
                                 "on the mesh); use a larger dt or the default adaptive step")

    def integrate(self, run, state, t0, remaining):
        from continuum.backends.fenicsx import FenicsxFailure

        progress = ProgressLine(remaining) if run.progress else None
        run.progress_line = progress
        last = [time.perf_counter()]

        def on_step(t):  # the progress and the long-run estimate between frames, every ~0.25 s
            now = time.perf_counter()
            if now - last[0] >= PROGRESS_EVERY_S:
                last[0] = now
                run.partial(t)

        self.eq.solver.on_step = on_step
        try:
            for t in remaining:
                self.eq.solver.advance(float(t), self.dt)
                run.on_frame(self.eq.state(), float(t))
                if progress is not None:
                    progress.handle(None, float(t))
        except FenicsxFailure as err:
            raise SolverFailure(str(err)) from None
        finally:
            if progress is not None:
                progress.finalize()
        s = self.eq.solver
        t_end = float(run.frame_times[-1])
        info = {"solver": "fenicsx", "scheme": s.scheme, "accuracy": s.accuracy,
                "dt_fixed_s": self.dt if s.accuracy is None else None, "dt_largest_s": s.dt_range[1],
                "dt_smallest_s": s.dt_range[0], "steps": s.steps, "rejected": s.rejected,
                "rejected_error": s.rejected_error, "newton_iterations": s.newton_iterations,
                "dofs": s.V.dofmap.index_map.size_global,
                "cells": s.mesh.topology.index_map(s.mesh.topology.dim).size_global, "t_final": t_end}
        return self.eq.state(), t_end, info


def build_solver(scene):
    """(FenicsxConduction, the domain) of a scene: its gmsh body or DOLFINx's box mesh of its box
    and cells; ParameterError for what the solver refuses (e.g. a model it cannot run)."""
    from continuum.backends import fenicsx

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
            raise ParameterError("accuracy", "{accuracy}: this FEniCSx solver takes fixed steps (give {dt}, the "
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
    """A step on the scale of the state's cooling [s]: DT_HAFF_FRACTION of the Haff time at the
    solver's hottest node (closures.scales.haff_time at the mean phi). A starting point for a fixed
    ``dt``: taken again every 10 steps on uniform_box with adiabatic walls, it ends 2.6e-3 off the
    homogeneous ODE, where the default adaptive step (FenicsxConduction.advance) ends 7.9e-5 off in
    5.5 times the steps (docs/fenicsx.md)."""
    from closures.scales import haff_time

    phi = float(np.mean(solver.phi_nodes))
    return DT_HAFF_FRACTION * float(haff_time(scene.model, phi, float(np.max(solver.theta))))


def build(scene):
    """(equation, its state, driver) of a scene on the FEniCSx backend at its field level: the
    conduction level's FenicsxEquation and FenicsxDriver, or the hydrodynamic level's
    (continuum.backends.fenicsx.hydro_run)."""
    if scene.field_level() == "hydrodynamic":
        from continuum.backends.fenicsx.hydro_run import build_hydro

        return build_hydro(scene)
    solver, _ = build_solver(scene)
    eq = FenicsxEquation(solver, scene.model)
    driver = FenicsxDriver(eq, scene.solver_options.get("dt"))
    return eq, eq.state(), driver


class FenicsxBackend(Backend):
    """DOLFINx meshes: the conduction level (P1, BDF2, Newton) and the hydrodynamic level (cell-centred
    finite volumes, SSP-RK2) on gmsh bodies or DOLFINx's box mesh of a box scene without periodic
    axes; its own steppers."""

    name = "fenicsx"
    levels = ("conduction", "hydrodynamic")
    periodic = False
    takes_meshes = True
    own_stepper = "fenicsx"
    own_stepper_summary = "P1, BDF2, Newton; hydrodynamic level: finite volumes, SSP-RK2"
    install_hint = 'pip install ".[fenicsx]" (Python >= 3.12)'

    @property
    def own_stepper_accuracy(self):
        from continuum.backends import fenicsx

        return "accuracy" in inspect.signature(fenicsx.FenicsxConduction).parameters

    def available(self):
        from continuum.backends import fenicsx

        return fenicsx.available()

    def validate(self, scene):
        """What the FEniCSx backend cannot run: periodic axes, the hydrodynamic level, a mean flow,
        a stepper of the registry; and DOLFINx must be importable (one line saying how to install it)."""
        if scene.mesh is None and any(lo.periodic for lo, _ in scene.walls):
            raise ParameterError("backend", f"{{backend=fenicsx}}: {scene.name} has a periodic axis, which the FEniCSx "
                                 "backend does not support (it needs dolfinx_mpc, which is not on PyPI, and the "
                                 "package installs from PyPI alone); run it with {backend=py-pde}")
        hydro = scene.field_level() == "hydrodynamic"
        if not hydro and (callable(scene.velocity0) or np.any(np.asarray(scene.velocity0, float) != 0)):
            raise ParameterError("level", "{level=conduction} has no mean flow, but velocity0 is not 0: use the "
                                 "hydrodynamic level")
        if scene.solver is not None:
            raise ParameterError("solver", "{solver} applies to the py-pde backend; {backend=fenicsx} has its own "
                                 "solver (P1, BDF2, Newton; {dt} sets its largest step)")
        if not self.available():
            raise ParameterError("backend", "{backend=fenicsx} needs DOLFINx, which is not installed here: "
                                 + self.install_hint)
        accuracy = (scene.solver_options or {}).get("accuracy")
        if hydro:
            from continuum.backends.fenicsx.hydro_run import validate_hydro

            validate_hydro(scene)
        elif accuracy is not None:
            from continuum.backends.fenicsx.conduction import check_accuracy

            try:
                check_accuracy(accuracy)
            except ValueError as err:
                raise ParameterError("accuracy", str(err)) from None

    def memory_estimate(self, scene, kept_snapshots):
        """BYTES_PER_CELL per cell (a box's cells count as the simplices they make)."""
        return BYTES_PER_CELL * mesh_cells(scene)

    def discretisation(self, scene):
        how = "cell-centred finite volumes" if scene.field_level() == "hydrodynamic" else "P1"
        if scene.mesh is not None:
            return f"mesh {scene.mesh.describe()}, {how}"
        return f"grid {list(scene.cells)}, {how} on DOLFINx's box mesh"

    def scale_lines(self, scene, phi, theta_t):
        """The conduction level's acoustic report (how far sound travels against the body)."""
        return [acoustic_report(scene, phi, theta_t)] if scene.field_level() == "conduction" else []

    def build(self, scene):
        return build(scene)


def mesh_cells(scene):
    """Cells of the FEniCSx mesh, about: the body's estimate, or a box's simplices (2 per square,
    6 per cube)."""
    if scene.mesh is not None:
        return float(scene.mesh.estimated_cells())
    return float(math.prod(int(c) for c in scene.cells)) * {1: 1, 2: 2, 3: 6}[len(scene.cells)]


register(FenicsxBackend())
