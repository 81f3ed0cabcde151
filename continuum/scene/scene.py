"""A scene: geometry, fields, walls and model; the level that represents it; running it.

docs/design.md section 2: a scene whose phi and initial temperatures are uniform, at rest, and whose
walls are periodic or adiabatic is homogeneous, and runs the homogeneous solver (closed form or
ODE) unless a field level is forced; any other scene runs the hydrodynamic level (mass, momentum,
energy: a temperature difference is a pressure difference and moves the gas), or the
conduction level (frozen phi, no flow) when asked for with ``level="conduction"``.
"""

from __future__ import annotations

import contextlib
import json
import math
import numbers
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pde

from closures.errors import ComputationError

from continuum.equations import boundaries
from continuum.scene import levels, validation
from continuum.errors import ParameterError
from continuum.equations.conduction_pde import GranularEnergyPDE
from continuum.backends.base import backend_names, default_backend, get_backend
from continuum.run.loop import CHECKPOINT, INCOMPLETE, SNAPSHOTS, FieldRun
from continuum.errors import RunInterrupted
from continuum.steppers import traits
from continuum.homogeneous import cool
from continuum.io.files import output_folder, remove_files
from continuum.equations.conduction import FieldProblem, build_problem

MIN_CELLS = 4
#: The most output frames a run writes (each is a VTK file and a checkpoint).
MAX_FRAMES = 1000
#: the shortest end time [s] of a run (its frames must be told apart by py-pde's controller)
MIN_T_END = 1e-9
#: The files a run writes into its folder (removed from a folder given with force=True, so that
#: nothing of an earlier run stays beside the new one), and the pattern of its VTK frames.
OUTPUT_FILES = ("field.pvd", CHECKPOINT, SNAPSHOTS, "statistics.csv", "cooling.csv", "cooling.png",
                "snapshots.png", "params.json", INCOMPLETE)
OUTPUT_PATTERNS = (r"field_\d{5}\.vtu",)


#: A bad scene parameter: ``parameter`` names it (the command line maps it to its flag).
SceneParameterError = ParameterError

#: The levels of docs/design.md section 2 a scene can run at.
LEVELS = ("homogeneous", "conduction", "hydrodynamic")
#: The field backends by name (continuum.backends: py-pde grids, FEniCSx meshes).
BACKENDS = backend_names()

FieldSpec = float | Callable[..., np.ndarray]


@dataclass
class Scene:
    """Declaration of a cooling scene (SI units).

    ``box``: (lo, hi) per axis [m]; ``cells``: cells per axis; ``walls``: per axis a wall
    or a (lower, upper) pair (closures.walls objects or "periodic"/"adiabatic").
    ``phi``, ``theta_t0`` and ``theta_r0``: numbers or functions of the cell-centre
    coordinates (one array per axis) returning arrays; ``theta_r0`` may be "equilibrium"
    (Gamma_R = 0, i.e. q lam_I Theta_T0). ``min_feature``: the smallest length [m] the
    initial fields vary on, checked against the cell size. ``conductivity``: None (that of
    ``transport``), a name of closures.conductivity.REGISTRY or a conductivity closure. ``level``: None (the lowest level that represents the scene:
    homogeneous, else hydrodynamic), "homogeneous", "conduction" or "hydrodynamic" (LEVELS).
    ``velocity0`` [m/s]: the initial mean velocity at the hydrodynamic level, a number, a vector
    (one component per grid axis) or a function of the cell coordinates returning an array
    (components first). ``solver``: None (the level's default: "rkl2" for conduction, "hydro"
    for the hydrodynamic level) or a py-pde solver name. ``transport``: the hydrodynamic level's
    transport closures: None (closures.transport's default theory, Garzo-Dufty), a theory name of
    closures.transport.THEORIES ("garzo-dufty", "lun") or a closures.transport.Transport;
    ``conductivity``, when given, replaces the theory's conductivity.

    ``backend``: None (py-pde, or fenicsx where ``mesh`` is given), "py-pde" or "fenicsx"
    (BACKENDS; the FEniCSx backend runs the conduction level only, on no periodic axis).
    ``mesh``: a body of continuum.backends.fenicsx.meshes (DiskMesh, CylinderMesh) instead of a box: then
    ``box`` and ``cells`` are None (box becomes the body's bounding box), ``walls`` is one wall or
    {boundary name: wall} (e.g. {"rim": JohnsonJacksonWall(0.9)}), and the fields are functions of
    the mesh's node coordinates (evaluated at sample points inside the body for the level choice).
    """

    model: Any
    box: list
    cells: list
    walls: Any
    phi: FieldSpec
    theta_t0: FieldSpec
    t_end: float
    theta_r0: Any = "equilibrium"
    n_frames: int = 40
    frame_spacing: str = "log"
    min_feature: float | None = None
    solver: str | None = None
    solver_options: dict = field(default_factory=dict)
    conductivity: Any = None
    level: str | None = None
    velocity0: Any = 0.0
    transport: Any = None
    name: str = field(default="scene", kw_only=True)
    description: str = field(default="", kw_only=True)
    #: the arguments of the scene function that made the scene (cases.scenes), for params.json
    parameters: dict = field(default_factory=dict, kw_only=True)
    backend: str | None = field(default=None, kw_only=True)
    mesh: Any = field(default=None, kw_only=True)

    def __post_init__(self):
        self.validate()

    def validate(self):
        """Check every declaration (SceneParameterError naming the parameter, its range and the
        value), the grid's size against the memory available, before anything is allocated.
        Called on construction and again before a run (fields may have been changed since)."""
        if not all(hasattr(self.model, a) for a in ("particles", "radial", "rates", "check_phi")):
            from closures.models import REGISTRY as models

            raise SceneParameterError("model", f"model must be a kinetic-theory model of closures.models (one of "
                                      f"{', '.join(models.names())}), got {self.model!r}")
        if not isinstance(self.name, str) or not self.name.strip():
            raise SceneParameterError("name", f"name must be a non-empty string, got {self.name!r}")
        if not isinstance(self.description, str):
            raise SceneParameterError("description", f"description must be a string, got {self.description!r}")
        if isinstance(self.conductivity, str):
            from closures.conductivity import REGISTRY as conductivities

            names = conductivities.names()
            dim = self.model.particles.dim
            fits = [n for n in names if conductivities.get(n).dim == dim]
            if self.conductivity not in fits:
                raise SceneParameterError("conductivity", f"conductivity must be one of {', '.join(fits)} for "
                                          f"{dim}D particles, got {self.conductivity!r}")
        _one_of("backend", self.backend, BACKENDS, "py-pde, or fenicsx with a mesh")
        if isinstance(self.transport, str):
            from closures.transport import THEORIES

            _one_of("transport", self.transport, tuple(THEORIES), "the default theory")
        elif self.transport is not None and not hasattr(self.transport, "kernel_args"):
            raise SceneParameterError("transport", f"transport must be None (the default theory), a theory name "
                                      f"or a closures.transport.Transport (e.g. transport_for_model(model)), got "
                                      f"{self.transport!r}")
        if self.mesh is not None:
            self._validate_mesh()
        else:
            self._validate_grid()
        if not (_real(self.t_end) and math.isfinite(self.t_end) and self.t_end > 0):
            raise SceneParameterError("t_end", f"t_end must be finite and > 0 (s), got {self.t_end!r}")
        if self.t_end < MIN_T_END:
            raise SceneParameterError("t_end", f"t_end must be at least {MIN_T_END:g} s (py-pde's controller resolves "
                                      f"times to 1e-12 s, and no granular gas changes faster), got {self.t_end!r}")
        if self.frame_spacing not in ("log", "linear"):
            raise SceneParameterError("frame_spacing", f"frame_spacing must be 'log' or 'linear', got "
                                      f"{self.frame_spacing!r}")
        if (isinstance(self.n_frames, bool) or not isinstance(self.n_frames, numbers.Integral)
                or not 2 <= self.n_frames <= MAX_FRAMES):
            raise SceneParameterError("n_frames", f"n_frames (output frames) must be a whole number in "
                                      f"[2, {MAX_FRAMES}], got {self.n_frames!r}")
        _one_of("level", self.level, LEVELS, "the lowest that represents the scene")
        if not isinstance(self.solver_options, dict):
            raise SceneParameterError("solver_options", f"solver_options must be a dict, got {self.solver_options!r}")
        dt = self.solver_options.get("dt")
        if dt is not None and not (_real(dt) and math.isfinite(dt) and dt > 0):
            raise SceneParameterError("dt", f"dt (time step) must be finite and > 0 [s], got {dt!r}")
        backend = self.backend_impl()
        if self.solver is not None and backend.own_stepper is None:
            self._validate_solver()
        self.check_memory()
        validation.validate_scales(self)
        backend.validate(self)
        if backend.own_stepper is None:
            self._validate_options()

    def _validate_options(self):
        """The solver_options must be options of the field solver (its ``options`` trait)."""
        fits = traits(self.field_solver())
        unknown = sorted(set(self.solver_options) - set(fits.options or self.solver_options))
        if unknown:
            raise SceneParameterError("solver_options", f"solver_options {unknown} are not options of the "
                                      f"{fits.name} solver (it takes {', '.join(fits.options)})")

    def _validate_solver(self, field=False):
        validation.validate_solver(self, field=field)

    def check_field_solver(self):
        """Refuse (ParameterError 'solver') a solver that does not integrate the level a field
        run of this scene takes (a homogeneous scene forced onto a field level included)."""
        if self.solver is not None and self.backend_impl().own_stepper is None:
            self._validate_solver(field=True)

    def _validate_grid(self):
        validation.validate_grid(self)

    def _validate_mesh(self):
        validation.validate_mesh(self)

    def backend_impl(self):
        """The backend object this scene runs on (continuum.backends): ``backend`` by name, else
        the default backend of a box scene (py-pde) or of a gmsh body (fenicsx)."""
        if self.backend is not None:
            return get_backend(self.backend)
        return default_backend(self.mesh is not None)

    def backend_name(self):
        """The name of the backend this scene runs on (:meth:`backend_impl`)."""
        return self.backend_impl().name

    # -- size -----------------------------------------------------------------------
    def memory_estimate(self, kept_snapshots=None):
        """Bytes a field run of this scene needs, about (the backend's memory model,
        continuum.backends); ``kept_snapshots`` defaults to the frames snapshots.png shows."""
        kept = len(self.snapshot_frames()) if kept_snapshots is None else int(kept_snapshots)
        return self.backend_impl().memory_estimate(self, kept)

    def check_memory(self, available=None):
        """Refuse (SceneParameterError 'cells') a grid whose run would not fit into the memory
        available (``available`` bytes; default: the system's, unknown: no check)."""
        available = available_memory() if available is None else available
        need = self.memory_estimate()
        if available is None or need <= available:
            return
        if self.mesh is not None:
            raise SceneParameterError("h", f"h = {self.mesh.h:g} m: about {self.mesh.estimated_cells():.3g} cells need about "
                                      f"{_bytes(need)} of memory, more than the {_bytes(available)} available; use a "
                                      "larger h")
        cells = math.prod(int(c) for c in self.cells)
        fit = cells * available / need
        per_axis = int(fit ** (1.0 / len(self.cells)))
        raise SceneParameterError(
            "cells", f"cells = {list(self.cells)}: {cells:.3g} cells need about {_bytes(need)} of memory, more "
            f"than the {_bytes(available)} available (at most about {fit:.2g} cells here, about {per_axis} per axis)")

    def snapshot_frames(self, n=5):
        """The frame indices snapshots.png shows (``n`` spread over the run, first and last included)."""
        return snapshot_frames(int(self.n_frames), n)

    # -- geometry and fields ----------------------------------------------------------
    def grid(self):
        """The py-pde grid of a box scene (a mesh scene has none: TypeError)."""
        if self.mesh is not None:
            raise TypeError(f"{self.name} runs on a {type(self.mesh).__name__}, not on a py-pde grid")
        return pde.CartesianGrid([list(b) for b in self.box], [int(c) for c in self.cells],
                                 periodic=boundaries.periodic_flags(self.walls))

    def _points(self, grid):
        """(coordinate arrays, shape) where the fields are evaluated: the grid's cell centres, or
        (grid None, a mesh scene) the mesh body's sample points."""
        if grid is None and self.mesh is not None:
            coords = list(self.mesh.sample_points())
            return coords, coords[0].shape
        grid = self.grid() if grid is None else grid
        return [grid.cell_coords[..., i] for i in range(grid.num_axes)], grid.shape

    def evaluate(self, spec, grid, name):
        """``spec`` (a number or a function of the cell coordinates, the declaration ``name``) on
        the cell centres of ``grid`` (None: the scene's grid, or a mesh scene's sample points), as
        a finite array of the grid's shape (ParameterError naming ``name`` otherwise)."""
        coords, shape = self._points(grid)
        try:
            arr = np.asarray(spec(*coords), float) if callable(spec) else np.full(shape, float(spec))
        except (TypeError, ValueError):
            raise SceneParameterError(name, f"{name} must be a number or a function of the cell coordinates that "
                                      f"returns numbers, got {spec!r}") from None
        try:
            arr = np.broadcast_to(arr, shape).copy()
        except ValueError:
            raise SceneParameterError(name, f"{name} must be a number or a function of the cell coordinates that "
                                      f"returns one value per cell (shape {shape}), got shape {arr.shape}") from None
        if not np.all(np.isfinite(arr)):
            raise SceneParameterError(name, f"{name}: the initial field has non-finite values")
        return arr

    def fields(self, grid=None):
        """(phi, Theta_T0, Theta_R0) cell arrays, validated (``grid`` None: the scene's grid, or
        a mesh scene's sample points)."""
        phi = self.evaluate(self.phi, grid, "phi")
        try:
            self.model.check_phi(phi)
        except ValueError as err:
            raise SceneParameterError("phi", str(err)) from None
        th = self.evaluate(self.theta_t0, grid, "theta_t0")
        if np.any(th <= 0):
            raise SceneParameterError("theta_t0", f"theta_t0 must be > 0 everywhere (m^2/s^2); minimum is {th.min():g}")
        if isinstance(self.theta_r0, str):
            if self.theta_r0 != "equilibrium":
                raise SceneParameterError("theta_r0", f"theta_r0 must be a temperature [m^2/s^2], a function or "
                                          f"'equilibrium', got {self.theta_r0!r}")
            tr = np.asarray(self.model.equilibrium_theta_r(th)) if self.model.carries_rotation else np.zeros_like(th)
        else:
            tr = self.evaluate(self.theta_r0, grid, "theta_r0")
            if np.any(tr < 0):
                raise SceneParameterError("theta_r0", f"theta_r0 must be >= 0 everywhere (m^2/s^2); minimum is "
                                          f"{tr.min():g}")
        return phi, th, tr

    def frame_times(self):
        """Output times [s]: ``n_frames`` linear or log-spaced (from t_end/1000) up to t_end.

        With a fixed step ``dt`` of a py-pde stepper (which takes whole steps between frames)
        the frames move to the nearest multiple of dt, at least one step apart (so fewer frames
        where log-spaced frames are closer than dt).
        """
        n = int(self.n_frames)
        if self.frame_spacing == "linear":
            times = np.linspace(0.0, self.t_end, n)
        else:
            # (n = 2: geomspace of one point would give t_end/1000, not t_end)
            times = (np.array([0.0, self.t_end]) if n == 2
                     else np.concatenate(([0.0], np.geomspace(self.t_end * 1e-3, self.t_end, n - 1))))
        dt = self.solver_options.get("dt")
        if (dt is None or self.solver_options.get("adaptive", False) or self.backend_impl().own_stepper is not None
                or traits(self.field_solver()).lands_on_frames):
            return times
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
            raise ValueError(f"solver_options['dt'] must be a time step > 0 [s], got {dt!r}")
        steps = np.unique(np.maximum(np.rint(times / dt), np.arange(times.size) > 0))
        return steps * float(dt)

    # -- level ----------------------------------------------------------------------
    def homogeneous_reason(self):
        """Why the scene is homogeneous (a string), or None if it needs a field level."""
        return levels.homogeneous_reason(self)

    def level_choice(self):
        """(level, why): the declared level, or the lowest one that represents the scene."""
        return levels.level_choice(self)

    def scale_report(self):
        """Lines that put the scene's box against its physical scales (printed by the command line)."""
        try:
            from closures.stability import scale_report
        except ImportError:
            return []
        phi, th, _ = self.fields()
        with self._closure_errors(f"the {self.field_level()} level"):
            lines = scale_report(self.model, float(np.mean(phi)), float(np.mean(th)),
                                 [hi - lo for lo, hi in self.box], transport=self.transport_closures(th))
            lines += self.backend_impl().scale_lines(self, float(np.mean(phi)), float(np.mean(th)))
        return lines

    def field_level(self):
        """The level of the field solver: 'conduction' or 'hydrodynamic' (continuum.scene.levels)."""
        return levels.field_level(self)

    def field_solver(self):
        """The field solver's name (continuum.scene.levels.field_solver)."""
        return levels.field_solver(self)

    def discretisation(self):
        """The grid or mesh in words (the command line's first line)."""
        return self.backend_impl().discretisation(self)

    def velocity(self, grid):
        """Initial velocity [m/s], shape (axes, *grid.shape)."""
        nd = grid.num_axes
        v = self.velocity0
        if callable(v):
            coords = [grid.cell_coords[..., i] for i in range(nd)]
            arr = np.asarray(v(*coords), float)
            if arr.ndim != nd + 1 or arr.shape[0] != nd:
                raise SceneParameterError("velocity0", f"velocity0 must return {nd} components (one per axis) of "
                                          f"shape {tuple(grid.shape)}, i.e. an array of shape {(nd,) + tuple(grid.shape)}, "
                                          f"got shape {arr.shape}")
        else:
            try:
                arr = np.asarray(v, float)
            except (TypeError, ValueError):
                raise SceneParameterError("velocity0", f"velocity0 must be a number, {nd} components, an array or a "
                                          f"function of the cell coordinates [m/s], got {v!r}") from None
            if arr.ndim == 1:
                if arr.size != nd:
                    raise SceneParameterError("velocity0", f"velocity0 must have {nd} components (one per axis), "
                                              f"got {arr.size}")
                arr = arr[(slice(None),) + (None,) * nd]
        try:
            arr = np.broadcast_to(arr, (nd,) + grid.shape).astype(float)
        except ValueError:
            raise SceneParameterError("velocity0", f"velocity0 must be a number, {nd} components, or an array of shape "
                                      f"{(nd,) + tuple(grid.shape)}, got shape {arr.shape}") from None
        if not np.all(np.isfinite(arr)):
            raise SceneParameterError("velocity0", "velocity0: the initial velocity has non-finite values")
        return arr

    def fingerprint(self):
        return json.dumps({"name": self.name, "box": self.box, "cells": self.cells, "backend": self.backend_name(),
                           "mesh": repr(self.mesh),
                           "model": repr(self.model), "walls": repr(self.walls), "t_end": self.t_end,
                           "conductivity": repr(self.conductivity), "level": self.field_level(),
                           "n_frames": self.n_frames, "solver": self.field_solver(),
                           "solver_options": repr(sorted(self.solver_options.items()))}, sort_keys=True)

    # -- building the field problem ---------------------------------------------------
    def build(self) -> FieldProblem:
        """The scene's :class:`~continuum.equations.conduction.FieldProblem` (grid, coefficients, walls, sink)."""
        grid = self.grid()
        phi, th, tr = self.fields(grid)
        return build_problem(self.model, grid, self.walls, phi, th, tr, conductivity=self.conductivity_closure(th))

    def conductivity_closure(self, theta_t0=None):
        """The conductivity closure of the conduction level: ``conductivity`` as given, or by name,
        or that of ``transport`` (a Transport's own, a theory's, or the default theory's) at the
        transport temperature of ``theta_t0`` (default: the scene's initial Theta_T)."""
        cond = self.conductivity
        if cond is None and self.transport is not None and not isinstance(self.transport, str):
            return self.transport.conductivity
        if cond is None or isinstance(cond, str):
            from closures.conductivity import conductivity_for_model

            th = self.fields()[1] if theta_t0 is None else theta_t0
            with self._closure_errors("the conduction level"):
                cond = conductivity_for_model(self.model, cond, theta_t=self._transport_temperature(th),
                                              theory=self.transport)
        return cond

    @contextlib.contextmanager
    def _closure_errors(self, where):
        """A closure that refuses the model (e.g. a fit whose e_eff > 1 in the pressure) names the
        model (SceneParameterError 'model')."""
        try:
            yield
        except SceneParameterError:
            raise
        except ValueError as err:
            raise SceneParameterError("model", f"the model {self.model.name} cannot run {where}: {err}") from None

    def _transport_temperature(self, th):
        """None (the transport closures' high-temperature e_eff) for a restitution law with a
        high-speed plateau; else the mean initial Theta_T [m^2/s^2], at which a
        law whose e falls to 0 at high speed gives its e_eff (closures.transport)."""
        e_high = float(getattr(self.model.restitution, "e_high", 1.0))
        return None if 0.0 < e_high <= 1.0 else float(np.mean(th))

    def build_hydro(self):
        """The scene's :class:`~continuum.equations.hydro.HydroProblem` (the hydrodynamic level)."""
        from continuum.equations.hydro import build_hydro_problem

        grid = self.grid()
        phi, th, tr = self.fields(grid)
        return build_hydro_problem(self.model, grid, self.walls, phi, th, tr, self.velocity(grid),
                                   transport=self.transport_closures(th))

    def transport_closures(self, theta_t0=None):
        """The hydrodynamic level's closures.transport.Transport: ``transport`` as given, or that
        theory's (None: the default) with ``conductivity`` in place of its conductivity, at the
        transport temperature of ``theta_t0`` (default: the scene's initial Theta_T)."""
        if self.transport is not None and not isinstance(self.transport, str):
            return self.transport
        from closures.transport import transport_for_model

        th = self.fields()[1] if theta_t0 is None else theta_t0
        with self._closure_errors("the hydrodynamic level"):
            return transport_for_model(self.model, conductivity=self.conductivity,
                                       theta_t=self._transport_temperature(th), theory=self.transport)

    def field_pde(self):
        """(py-pde PDE, initial state) of the scene at its field level (:meth:`field_level`)."""
        if self.field_level() == "hydrodynamic":
            from continuum.equations.hydro import HydroPDE

            problem = self.build_hydro()
            return HydroPDE(problem), problem.initial_state()
        problem = self.build()
        return GranularEnergyPDE(problem), problem.initial_state()

    def run_field(self, out_dir=None, resume=False, progress=False, stop_after=None, force=False,
                  keep_snapshots=None, log=None):
        """Run the field solver; the ParaView series and a checkpoint after every frame into
        ``out_dir`` (optional). Returns (continuum.run.loop.FieldResult, the py-pde PDE).

        ``out_dir`` is never silently overwritten: an existing non-empty folder needs ``force``
        (which first removes the files of an earlier run, OUTPUT_FILES) or ``resume`` (which
        continues from its checkpoint); a folder this call created is removed again if the run
        fails (not if it is interrupted: ``resume`` continues it). ``keep_snapshots``: None (the
        frames snapshots.png shows, saved with the run so that a resumed run has them), True
        (every frame, in memory only) or frame indices. :meth:`run` also writes the statistics,
        the figures and params.json."""
        self.validate()
        self.check_field_solver()
        keep = self.snapshot_frames() if keep_snapshots is None else keep_snapshots
        if out_dir is None:
            return self._field_run(None, resume, progress, stop_after, keep, log)
        with self._output(out_dir, force, resume, log) as out:
            return self._field_run(out, resume, progress, stop_after, keep, log)

    @contextlib.contextmanager
    def _output(self, out_dir, force, resume, log):
        """The checked output folder (continuum.io.files.output_folder): a folder this run created is
        removed if the run fails before its first frame; with ``force`` an earlier run's files
        are removed first (and ``log`` says so)."""
        with output_folder(out_dir, force=force, resume=resume, keep_on=(RunInterrupted,),
                           keep_if=CHECKPOINT) as out:
            if force and not resume:
                removed = remove_files(out, OUTPUT_FILES, OUTPUT_PATTERNS)
                if removed and log:
                    vtu = sum(1 for f in removed if f.endswith(".vtu"))
                    other = [f for f in removed if not f.endswith(".vtu")]
                    what = ([f"{vtu} field_*.vtu"] if vtu else []) + other
                    log(f"--force: removed {len(removed)} files of an earlier run from {out}: {', '.join(what)}")
            try:
                yield out
            except ComputationError as err:
                if isinstance(err, RunInterrupted) or not (out / CHECKPOINT).exists():
                    raise
                raise type(err)(f"{err}; the frames before it are kept in {out}") from None
            (out / INCOMPLETE).unlink(missing_ok=True)  # the field run's marker: every output is written

    def _field_run(self, out, resume, progress, stop_after, keep, log):
        eq, state, driver = self.backend_impl().build(self)
        runner = FieldRun(eq, state, self.frame_times(), driver=driver, out_dir=out,
                          fingerprint=self.fingerprint(), progress=progress, stop_after=stop_after,
                          keep_snapshots=keep, log=log)
        return runner.run(resume=resume), eq

    def run(self, out_dir, *, force=False, resume=False, progress=False, field=False, log=None,
            stop_after=None):
        """Run the scene at its level and write into ``out_dir`` everything the command line
        writes: a field run the ParaView series (field.pvd, field_*.vtu), statistics.csv,
        cooling.png (with the homogeneous cooling of the same mean state for reference),
        snapshots.png, params.json and checkpoint.npz; a homogeneous scene cooling.csv,
        cooling.png and params.json. ``field`` forces a field level on a homogeneous scene;
        ``resume`` continues an interrupted run (a finished one is left as it is); ``force``
        replaces an earlier run in a non-empty folder; ``log`` (e.g. ``print``) receives the
        level chosen and why, the scene's scales and what was written. Returns a :class:`SceneRun`.
        """
        from continuum.scene.outputs import run_scene

        return run_scene(self, out_dir, force=force, resume=resume, progress=progress, field=field,
                         log=log, stop_after=stop_after)

    def run_homogeneous(self):
        phi, th, tr = self.fields()
        theta_r0 = "equilibrium" if isinstance(self.theta_r0, str) else float(tr.flat[0])
        self.model.check_phi(float(phi.flat[0]))  # a bad phi is phi's error, not the model's
        with self._closure_errors("the homogeneous level"):
            return cool(self.model, float(phi.flat[0]), float(th.flat[0]), self.t_end,
                        theta_r0=theta_r0, t_eval=self.frame_times())


def snapshot_frames(n_frames, n=5):
    """``n`` frame indices of ``n_frames`` spread evenly, the first and the last included."""
    return sorted({int(round(v)) for v in np.linspace(0, n_frames - 1, min(n, n_frames))})


def _one_of(name, value, choices, none_means):
    """SceneParameterError unless ``value`` is None or one of ``choices``."""
    if value is not None and value not in choices:
        raise SceneParameterError(name, f"{name} must be one of {', '.join(choices)} or None ({none_means}), got "
                                  f"{value!r}")


def _real(v):
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _bytes(n):
    for unit, size in (("TiB", 2 ** 40), ("GiB", 2 ** 30), ("MiB", 2 ** 20)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n / 2 ** 10:.3g} KiB"


def available_memory():
    """The memory available to a new allocation [bytes] (Linux: MemAvailable), or None if unknown."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


@dataclass
class SceneRun:
    """What :meth:`Scene.run` did: the level and why, the result (a FieldResult or a homogeneous
    CoolingResult), the folder and the files written there."""

    scene: Scene
    out_dir: Path
    level: str
    reason: str
    result: Any
    files: list
    pde: Any = None
