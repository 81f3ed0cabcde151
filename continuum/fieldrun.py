"""Run the field solver: py-pde controller, trackers, frames, checkpoints and resume.

The run is cut at the frame times only (every tracker uses the same fixed interrupts),
so a run resumed from its last checkpoint meets exactly the same sequence of stepper
calls as an uninterrupted one. With the ``scipy`` solver (a fresh ``solve_ivp`` per
segment) and fixed-step solvers the resumed result is bit-for-bit identical; py-pde's
adaptive steppers restart their step size at a resume, so they agree to their tolerance.
"""

from __future__ import annotations

import hashlib
import inspect
import io
import logging
import os
import sys
import time
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pde
from pde.trackers.base import TrackerBase
from pde.trackers.interrupts import FixedInterrupts

from closures.errors import ComputationError

from . import fused  # noqa: F401  (registers the 'fused' solver with py-pde)
from . import hydro  # noqa: F401  (registers the 'hydro' solver with py-pde)
from . import rkl2  # noqa: F401  (registers the 'rkl2' solver with py-pde)
from .errors import ParameterError
from .field import SolverFailure, controller_dt
from .output import atomic_write, remove_orphan_temporaries, write_csv
from .vtk_output import VTKSeries

CHECKPOINT = "checkpoint.npz"
#: the snapshots kept for snapshots.png, saved when one is taken so that a resumed run has them
SNAPSHOTS = "snapshots.npz"
#: Relative tolerance of times (frame times against the state's time, the end of a run).
TIME_RTOL = 1e-9
STATS_COLUMNS = ["t_s", "theta_t_mean_m2_s2", "theta_t_min_m2_s2", "theta_t_max_m2_s2",
                 "theta_r_mean_m2_s2", "energy_J"]


@dataclass
class FieldResult:
    """Frames of a field run: times [s], per-frame statistics and the final state."""

    t: np.ndarray
    stats: dict
    final: object
    info: dict = field(default_factory=dict)
    snapshots: dict = field(default_factory=dict)  # frame time -> eq.snapshot(state) (kept in memory)


def frame_statistics(eq, state):
    """The per-frame statistics of ``eq`` (its ``stats_columns`` after t_s)."""
    return eq.frame_statistics(state)


class RunInterrupted(ComputationError):
    """The run stopped before its end (Ctrl-C); the last checkpoint allows ``--resume``."""


class _FrameTracker(TrackerBase):
    """At each frame time: check positivity, record statistics, write VTK frame and checkpoint."""

    def __init__(self, runner, times):
        super().__init__(interrupts=FixedInterrupts(times))
        self.runner = runner

    def handle(self, state, t):
        self.runner._on_frame(state, t)


class _ProgressLine(TrackerBase):
    """One progress line on stderr, rewritten at each frame (``\\r``) and ended once."""

    def __init__(self, times, stream=None):
        super().__init__(interrupts=FixedInterrupts(times))
        self.t_end = float(times[-1]) if len(times) else 0.0
        self.n = len(times)
        self.stream = stream or sys.stderr
        self.start = time.perf_counter()
        self.count = 0
        self.width = 0
        self.shown = False

    def handle(self, state, t):
        self.count += 1
        done = 100.0 * t / self.t_end if self.t_end > 0 else 100.0
        line = f"  t = {t:.4g} s of {self.t_end:.4g} s ({done:5.1f} %), {time.perf_counter() - self.start:.1f} s"
        self.stream.write("\r" + line.ljust(self.width))  # blanks over a longer line before
        self.width = len(line)
        self.stream.flush()
        self.shown = True

    def finalize(self, info=None):
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()
            self.shown = False


class _QuietTrackerTime(logging.Filter):
    """py-pde warns "Spent more time on handling trackers ... than on the actual simulation" when
    the frames (VTK, checkpoint) take longer than the steps, i.e. on every short run: not a problem."""

    def filter(self, record):
        return "Spent more time on handling trackers" not in record.getMessage()


logging.getLogger("pde.solvers.controller").addFilter(_QuietTrackerTime())


class FieldRun:
    """One field run of ``eq`` from ``state0`` to ``t_end`` with frames at ``frame_times``.

    ``out_dir`` (optional) receives ``field.pvd`` + ``field_*.vtu``, ``checkpoint.npz`` and,
    at the end, the caller writes CSV/PNG. ``fingerprint`` identifies the scene so that a
    checkpoint of another scene is never resumed.
    """

    def __init__(self, eq, state0, frame_times, *, solver="scipy", solver_options=None,
                 out_dir=None, fingerprint="", progress=False, keep_snapshots=True, stop_after=None,
                 log=None):
        self.eq = eq
        self.state0 = state0
        self.frame_times = np.asarray(frame_times, float)
        if (self.frame_times.ndim != 1 or self.frame_times.size < 2 or self.frame_times[0] != 0.0
                or not np.all(np.isfinite(self.frame_times)) or np.any(np.diff(self.frame_times) <= 0)):
            raise ValueError(f"frame_times must hold at least 2 finite times [s] that start at 0 and increase, "
                             f"got {self.frame_times.size} values")
        #: keep_snapshots: True (every frame), False (none) or the frame indices to keep (these are
        #: also saved to snapshots.npz, so that a resumed run has them)
        if isinstance(keep_snapshots, bool):
            self.keep = set(range(self.frame_times.size)) if keep_snapshots else set()
            self.persist_snapshots = False
        else:
            self.keep = {int(k) % self.frame_times.size for k in keep_snapshots}
            self.persist_snapshots = True
        self.log = log or (lambda line: None)
        self.solver = solver
        self.solver_options = dict(solver_options or {})
        self.out_dir = None if out_dir is None else Path(out_dir)
        self.fingerprint = hashlib.sha256(fingerprint.encode()).hexdigest()[:16]
        self.progress = progress
        self.keep_snapshots = bool(self.keep)
        self.stop_after = stop_after  # testing aid: stop (as if interrupted) after this many frames
        self.rows: list[list[float]] = []
        self.snapshots: dict[float, np.ndarray] = {}
        self.next_frame = 0
        self.vtk = None

    # -- frames ---------------------------------------------------------------------
    def _field_data(self, state):
        return self.eq.frame_fields(state)

    def _on_frame(self, state, t):
        k = int(np.argmin(np.abs(self.frame_times - t)))
        if k < self.next_frame:  # already recorded (the resume point itself)
            return
        self.eq.check_frame(state, t)
        # the state's own time: py-pde's fixed steppers end within dt/2 of the frame time, and
        # statistics, VTK frames and the checkpoint must say when the state really is
        t = float(t)
        self.rows.append([t] + frame_statistics(self.eq, state))
        if k in self.keep:
            self.snapshots[float(self.frame_times[k])] = self.eq.snapshot(state)
            if self.persist_snapshots and self.out_dir is not None:
                self._write_snapshots()
        if self.vtk is not None:
            self.vtk.write_frame(k, t, self._field_data(state))
            self._write_checkpoint(state, k, t)
        self.next_frame = k + 1
        if self.stop_after is not None and self.next_frame >= self.stop_after:
            raise KeyboardInterrupt(f"stopped after {self.next_frame} frames (stop_after)")

    #: solvers with their own step control, which land on every frame time
    LANDS_ON_FRAMES = ("fused", "rkl2", "scipy", "hydro")
    #: the package's solvers, adaptive unless ``adaptive=False``
    ADAPTIVE_BY_DEFAULT = ("fused", "rkl2", "hydro")
    #: the most fixed steps a run may need (a longer run is refused before it starts)
    MAX_FIXED_STEPS = 1e9

    #: Largest dt * (spectral radius) on the negative real axis for the fixed-step steppers.
    #: (rkl2: the interval of its most stages, continuum.rkl2.MAX_STAGES, at its default cfl 0.9)
    STABILITY = {"fused": 2.0, "rkl2": 0.9 * rkl2.stability_bound(rkl2.MAX_STAGES), "euler": 2.0, "explicit": 2.0,
                 "explicit_mpi": 2.0, "runge-kutta": 2.785, "adams-bashforth": 1.0}

    def _check_fixed_step(self, state, dt, opts):
        """Refuse a fixed explicit step that is unstable from the start (a clear error, not NaNs),
        and one longer than a frame interval (py-pde's fixed steppers take at least one step per
        frame, so the frames would drift off their times)."""
        name = self.solver if isinstance(self.solver, str) else getattr(self.solver, "name", "")
        # the package's solvers are adaptive unless told otherwise; py-pde's take fixed steps
        adaptive = opts.get("adaptive", name in self.ADAPTIVE_BY_DEFAULT)
        opts = dict(opts, adaptive=adaptive)
        if dt is not None and not adaptive:
            steps = float(self.frame_times[-1]) / dt
            if steps > self.MAX_FIXED_STEPS:
                raise ParameterError("dt", f"dt = {dt:g} s needs {steps:.3g} fixed steps to reach t_end = "
                                 f"{self.frame_times[-1]:g} s (at most {self.MAX_FIXED_STEPS:.0e}); use a larger "
                                 "dt or the adaptive default")
        if dt is not None and not adaptive and hasattr(self.eq, "explicit_step_limit"):
            dt_max = self.eq.explicit_step_limit(state)
            if dt > dt_max:
                raise ParameterError("dt", f"dt = {dt:g} s cannot be stable for the fixed-step '{name}' solver: the "
                                 f"acoustic and diffusive limit of the initial state is {dt_max:.3g} s; use a "
                                 "smaller dt or the adaptive default")
        if dt is not None and not opts.get("adaptive", False) and name not in self.LANDS_ON_FRAMES:
            gap = float(np.min(np.diff(self.frame_times)))
            if dt > gap:
                raise ParameterError("dt", f"dt = {dt:g} s is longer than the shortest frame interval {gap:.3g} s: "
                                 f"the fixed-step '{name}' solver cannot land on the frames; use a smaller "
                                 "dt, fewer or linearly spaced frames, or adaptive=True")
        if (name not in self.STABILITY or opts.get("adaptive", False) or dt is None
                or not hasattr(self.eq, "explicit_rate_bound")):
            return
        th = state[0].data if self.eq.rotating else state.data
        # a thermal wall hotter than the gas heats it: its temperature bounds the conduction too
        walls = [float(np.max(side["value"])) for side in (self.eq.bc.values() if isinstance(self.eq.bc, dict) else [])
                 if isinstance(side, dict) and "value" in side and side.get("type", "value") == "value"]
        theta_max = max([float(th.max())] + walls)
        # the fused and rkl2 steps integrate the sink exactly or positively: only conduction limits them
        bound = self.eq.explicit_rate_bound(theta_max, sink=(name not in ("fused", "rkl2")))
        dt_max = self.STABILITY[name] / bound
        if dt > dt_max:
            raise ParameterError("dt", f"dt = {dt:g} s cannot be stable for the fixed-step '{name}' solver: "
                                 f"its limit at the initial temperature is {dt_max:.3g} s (diffusion and "
                                 "cooling); use a smaller dt, adaptive steps or the scipy solver")

    #: the arrays a subclass adds to the checkpoint (:meth:`_checkpoint_extra`; float arrays, checked
    #: finite on resume and handed to :meth:`_restore_extra`)
    CHECKPOINT_EXTRA = ()

    def _checkpoint_extra(self):
        """{name: float array} of CHECKPOINT_EXTRA saved with the state (a subclass's solver state)."""
        return {}

    def _restore_extra(self, extra):
        """Take the CHECKPOINT_EXTRA arrays of a resumed checkpoint back."""

    def _write_checkpoint(self, state, k, t):
        buf = io.BytesIO()
        np.savez(buf, data=state.data, t=t, frame=k, rows=np.array(self.rows),
                 fingerprint=self.fingerprint, frame_times=self.frame_times, **self._checkpoint_extra())
        atomic_write(self.out_dir / CHECKPOINT, lambda fh: fh.write(buf.getvalue()), binary=True)

    def _write_snapshots(self):
        """The kept snapshots so far, as snap_<k> (arrays) or snap_<k>__<name> (dicts of arrays)."""
        arrays = {"fingerprint": np.array(self.fingerprint)}
        for t, snap in self.snapshots.items():
            k = int(np.argmin(np.abs(self.frame_times - t)))
            if isinstance(snap, dict):
                arrays.update({f"snap_{k}__{name}": np.asarray(v) for name, v in snap.items()})
            else:
                arrays[f"snap_{k}"] = np.asarray(snap)
        buf = io.BytesIO()
        np.savez(buf, **arrays)
        atomic_write(self.out_dir / SNAPSHOTS, lambda fh: fh.write(buf.getvalue()), binary=True)

    def _load_snapshots(self):
        """The kept snapshots of the frames before the resume point (snapshots.npz; missing or
        damaged: none, the figure then starts at the resume point)."""
        path = self.out_dir / SNAPSHOTS
        if not path.exists():
            return
        try:
            with np.load(path, allow_pickle=False) as f:
                if str(f["fingerprint"]) != self.fingerprint:
                    return
                snaps = {}
                for key in f.files:
                    if not key.startswith("snap_"):
                        continue
                    head, _, name = key[5:].partition("__")
                    k = int(head)
                    if k >= self.next_frame or k not in self.keep:
                        continue
                    t = float(self.frame_times[k])
                    if name:
                        snaps.setdefault(t, {})[name] = np.array(f[key])
                    else:
                        snaps[t] = np.array(f[key])
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
            self.log(f"  {SNAPSHOTS} in {self.out_dir} is damaged: snapshots.png starts at the resume point")
            return
        self.snapshots.update(dict(sorted(snaps.items())))

    def _load_checkpoint(self):
        path = self.out_dir / CHECKPOINT
        if not path.exists():
            raise FileNotFoundError(f"--resume: no checkpoint in {self.out_dir} (nothing to resume)")

        def damaged(why):
            return ValueError(f"--resume: {path} is damaged ({why}); it cannot be resumed: run the scene "
                              "again with --force (or another --output)")

        if not zipfile.is_zipfile(path):
            raise damaged("not an npz archive: truncated, or not written by this package")
        try:  # never with pickle: a checkpoint holds plain arrays only
            with np.load(path, allow_pickle=False) as ck:
                missing = {"data", "t", "frame", "rows", "fingerprint", "frame_times",
                           *self.CHECKPOINT_EXTRA} - set(ck.files)
                if missing:
                    raise damaged(f"no {', '.join(sorted(missing))}")
                extra = {name: np.array(ck[name]) for name in self.CHECKPOINT_EXTRA}
                fingerprint, frame_times = str(ck["fingerprint"]), np.array(ck["frame_times"])
                data, rows = np.array(ck["data"]), np.array(ck["rows"])
                frame, t0 = int(ck["frame"]), float(ck["t"])
        except (zipfile.BadZipFile, EOFError, OSError, KeyError, TypeError) as err:
            raise damaged(f"{type(err).__name__}: {err}") from None
        except ValueError as err:
            if "damaged" in str(err):
                raise
            raise damaged(str(err).split(". ")[0]) from None  # e.g. object arrays (pickle): refused
        if fingerprint != self.fingerprint or not np.array_equal(frame_times, self.frame_times):
            raise ValueError(f"--resume: the checkpoint in {self.out_dir} belongs to another scene or "
                             "other parameters; refusing to mix runs")
        ncols = len(self.eq.stats_columns)
        if data.shape != self.state0.data.shape or data.dtype.kind != "f" or not np.all(np.isfinite(data)):
            raise damaged(f"its state has shape {data.shape}, the scene's is {self.state0.data.shape}")
        if not (0 <= frame < self.frame_times.size) or rows.shape != (frame + 1, ncols) \
                or not np.all(np.isfinite(rows)):
            raise damaged(f"frame {frame} with statistics of shape {rows.shape}")
        if abs(t0 - self.frame_times[frame]) > TIME_RTOL * self.frame_times[-1] + 0.5 * self._dt_fixed():
            raise damaged(f"its time {t0!r} s is not frame {frame}'s {self.frame_times[frame]!r} s")
        for name, value in extra.items():
            if value.dtype.kind != "f" or not np.all(np.isfinite(value)):
                raise damaged(f"its {name} is not a finite float array")
        state = self.state0.copy()
        state.data[...] = data
        self._restore_extra(extra)
        self.rows = [list(r) for r in rows]
        self.next_frame = frame + 1
        self.eq.restore(self.rows[-1][1:])
        self.vtk.entries = [(float(self.rows[i][0]), f"{self.vtk.stem}_{i:05d}.vtu")
                            for i in range(self.next_frame)]
        if self.persist_snapshots:
            self._load_snapshots()
        orphans = remove_orphan_temporaries(self.out_dir)
        if orphans:
            self.log(f"  --resume: removed {len(orphans)} orphan temporary file(s) of the interrupted run: "
                     + ", ".join(orphans[:3]) + (", ..." if len(orphans) > 3 else ""))
        return state, t0

    def _dt_fixed(self):
        dt = self.solver_options.get("dt")
        return float(dt) if isinstance(dt, (int, float)) else 0.0

    # -- running --------------------------------------------------------------------
    def run(self, resume=False):
        """Integrate to the last frame; return a :class:`FieldResult`. Raises SolverFailure on garbage."""
        solver_cls = solver_class(self.solver)
        # MPI (py-pde's explicit_mpi): the main rank runs the trackers, reads and writes all
        # files and returns the gathered final field; the other ranks only step their subgrid.
        comm = mpi_comm() if getattr(solver_cls, "mpi_run", False) else None
        main = comm is None or comm.rank == 0

        def prepare():
            if self.out_dir is not None:
                self.vtk = VTKSeries(self.out_dir, self.eq.grid)
            return self._load_checkpoint() if resume else (self.state0.copy(), 0.0)

        prepared = _on_main(comm, prepare)
        state, t0 = prepared if main else (self.state0.copy(), None)
        if comm is not None:
            t0 = comm.bcast(t0, root=0)  # a resumed run starts every rank at the checkpoint time
        t_end = float(self.frame_times[-1])
        start = time.perf_counter()
        info = {}
        if t0 < t_end:
            remaining = self.frame_times[self.next_frame:]
            trackers = [_FrameTracker(self, remaining)]
            if self.progress:
                trackers.append(_ProgressLine(remaining))
            opts = dict(self.solver_options)
            dt = opts.pop("dt", None)
            _on_main(comm, lambda: self._check_fixed_step(state, dt, opts))
            # scipy by name or a subclass of py-pde's (benchmarks/bench_levels.py passes one)
            scipy = self.solver == "scipy" or issubclass(solver_cls, pde.solvers.ScipySolver)
            if scipy and "atol" not in opts:
                # scipy's default atol = 1e-6 m^2/s^2 exceeds cooled temperatures; this one keeps
                # the relative error control meaningful over six decades of cooling.
                # From the initial state, not the resume point: the same run must see the same atol.
                th0 = self.state0[0].data if self.eq.rotating else self.state0.data
                opts["atol"] = 1e-6 * opts.setdefault("rtol", 1e-6) * float(np.max(th0))
            # py-pde's tolerances relative to the initial maximum of Theta_T: ``rtol`` (scipy's
            # own option; for the other py-pde solvers it sets tolerance or maxerror)
            rtol = opts.pop("rtol", ADAPTIVE_RTOL) if not scipy else ADAPTIVE_RTOL
            signature = inspect.signature(solver_cls).parameters
            if (opts.get("adaptive") and "tolerance" not in opts
                    and ("tolerance" in signature or "kwargs" in signature)):
                # py-pde's adaptive tolerance is an absolute error per step in m^2/s^2; its
                # default (1e-4) exceeds the temperatures themselves. Relative to the initial state.
                th0 = self.state0[0].data if self.eq.rotating else self.state0.data
                opts["tolerance"] = rtol * float(np.max(th0))
            if "maxerror" not in opts and "maxerror" in signature:
                # implicit / crank-nicolson: py-pde stops the fixed-point iteration when the rms
                # change is below maxerror = 1e-4 m^2/s^2, above the temperatures themselves, so
                # the "implicit" step would stop after one explicit iteration. Relative instead.
                th0 = self.state0[0].data if self.eq.rotating else self.state0.data
                opts["maxerror"] = rtol * float(np.max(th0))
            # py-pde's own steppers run the hydrodynamic PDE through its rate on arrays (numpy
            # backend; the rate itself is compiled), the package's "hydro" solver natively
            default = ("numba_mpi" if getattr(solver_cls, "mpi_run", False)
                       else "numpy" if getattr(self.eq, "level", "") == "hydrodynamic" else "numba")
            backend = opts.pop("backend", default)
            solver = solver_cls(self.eq, backend=backend, **opts)
            _publish_dt(solver)
            controller = pde.Controller(solver, t_range=(t0, t_end), tracker=trackers)
            final = controller.run(state, dt=dt)
            if not main:  # an MPI client rank: the main rank holds the frames and the final field
                return FieldResult(t=np.array([]), stats={name: np.array([]) for name in self.eq.stats_columns},
                                   final=None, info={"mpi_rank": comm.rank, "mpi_size": comm.size})
            info = {"solver": str(self.solver), **_plain(controller.info),
                    "solver_info": _plain(solver.info)}
            if "interrupted" in str(controller.info.get("stop_reason", "")):
                where = f"; resume from {self.out_dir} with --resume" if self.out_dir else ""
                raise RunInterrupted(f"run interrupted at frame {self.next_frame - 1}{where}")
            if final is None or not controller.info.get("successful", True):
                raise SolverFailure(f"the field solver stopped early: {controller.info.get('stop_reason')}")
            state = final
            t_final = float(controller.info.get("t_final", t_end))
            if self.next_frame == self.frame_times.size - 1 and \
                    abs(t_final - t_end) <= TIME_RTOL * t_end + 0.5 * (dt or 0.0):
                self._on_frame(state, t_final)  # the end, missed by the Controller's absolute tolerance
            if self.next_frame < self.frame_times.size:
                raise SolverFailure(f"the field solver ended at t = {t_final:.6g} s with {self.next_frame} of "
                                    f"{self.frame_times.size} frames (t_end = {t_end:g} s)")
        else:
            info["note"] = "already complete"
        info["wall_time_s"] = time.perf_counter() - start
        rows = np.array(self.rows)
        stats = {name: rows[:, i] for i, name in enumerate(self.eq.stats_columns)}
        return FieldResult(t=stats["t_s"], stats=stats, final=state, info=info, snapshots=self.snapshots)


def solver_names():
    """The names of the field solvers: the package's ("fused", "hydro") and py-pde's registered ones."""
    return sorted(k for k, cls in pde.solvers.registered_solvers().items() if getattr(cls, "name", None) == k)


def solver_class(solver):
    """The py-pde solver class of a name (ValueError listing the valid names) or a class."""
    if not isinstance(solver, str):
        return solver
    solvers = pde.solvers.registered_solvers()
    if solver not in solver_names():
        raise ValueError(f"solver must be one of {', '.join(solver_names())}, got {solver!r}")
    return solvers[solver]


def _publish_dt(solver):
    """Make ``solver``'s steppers publish a time step in ``info["dt"]`` when the solver itself does
    not (py-pde's scipy solver without a first step): py-pde's Controller takes its time
    tolerances from it, else they are absolute and fall below one ulp of late frame times
    (continuum.field.controller_dt). The package's solvers and py-pde's explicit ones publish it."""
    make = solver.make_stepper

    def make_stepper(state, dt=None):
        step = make(state, dt)

        def stepper(state, t_start, t_end):
            t = step(state, t_start, t_end)
            if not solver.info.get("dt"):
                solver.info["dt"] = controller_dt(t_start, t, 1)
            return t

        return stepper

    solver.make_stepper = make_stepper


#: Default tolerance of py-pde's adaptive steppers, relative to the initial maximum of Theta_T.
ADAPTIVE_RTOL = 1e-6

# Set by mpirun/mpiexec/srun (Open MPI, MPICH/Intel MPI, PMIx): only then is MPI initialised.
_MPI_LAUNCH_ENV = ("OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMI_RANK", "PMIX_RANK", "MPI_LOCALNRANKS")


def mpi_comm():
    """``MPI.COMM_WORLD`` if this process is one of several started by an MPI launcher, else None.

    A serial run never imports mpi4py. A launch with several processes but no working
    mpi4py raises, instead of letting every process run (and write) the whole problem.
    """
    if not any(v in os.environ for v in _MPI_LAUNCH_ENV):
        return None
    from pde.tools import mpi

    launched = int(os.environ.get("OMPI_COMM_WORLD_SIZE") or os.environ.get("PMI_SIZE") or 0)
    if mpi.size == 1 and launched > 1:
        raise RuntimeError(f"started by an MPI launcher with {launched} processes, but mpi4py is not "
                           "installed or not built for this MPI: pip install mpi4py numba-mpi")
    if mpi.size == 1:
        return None
    from mpi4py import MPI

    return MPI.COMM_WORLD


def _on_main(comm, fn):
    """``fn()`` on the main rank only; an exception there is raised on every rank (none waits forever).

    Returns fn's value on the main rank, None on the others.
    """
    if comm is None:
        return fn()
    value, err = None, None
    if comm.rank == 0:
        try:
            value = fn()
        except Exception as exc:  # noqa: BLE001  re-raised below on every rank
            err = exc
    err = comm.bcast(err, root=0)
    if err is not None:
        raise err
    return value


def _plain(d):
    out = {}
    for k, v in dict(d).items():
        if isinstance(v, np.generic):
            v = v.item()
        if isinstance(v, float) and not np.isfinite(v):
            out[k] = str(v)  # e.g. the dt statistics of explicit_mpi's fixed steps (min = inf); JSON has no inf
        elif isinstance(v, (int, float, str, bool)) or v is None:
            out[k] = v
        elif isinstance(v, dict):
            out[k] = _plain(v)
        else:
            out[k] = str(v)
    return out


def write_statistics(path, result, comments=()):
    """CSV of the per-frame mean, min and max temperatures and the total energy."""
    write_csv(path, result.stats, comments=comments)
