"""The one run loop of every field backend: frames, statistics, VTK frames, checkpoints, resume.

:class:`FieldRun` takes an equation (its statistics columns, frame checks, snapshots and VTK
fields), an initial state and a DRIVER that advances the state between frames (a backend's:
continuum.backends.pypde.PyPDEDriver runs py-pde's Controller with the registry's steppers,
continuum.backends.fenicsx.bridge.FenicsxDriver the FEniCSx solver). The driver calls
:meth:`FieldRun.on_frame` at every frame time; the loop records the statistics, writes the VTK
frame and the checkpoint (atomically) and keeps the snapshots.

The run is cut at the frame times only, so a run resumed from its last checkpoint meets exactly
the same sequence of stepper calls as an uninterrupted one: with the package's steppers, the
``scipy`` solver (a fresh ``solve_ivp`` per segment), fixed-step solvers and the FEniCSx solver
the resumed result is bit-for-bit identical; py-pde's adaptive steppers restart their step size
at a resume, so they agree to their tolerance. Checkpoints are npz archives of plain arrays,
read without pickle and refused when damaged or of another scene.
"""

from __future__ import annotations

import hashlib
import io
import time
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from continuum.errors import RunInterrupted, SolverFailure
from continuum.io.files import atomic_write, remove_orphan_temporaries, write_csv
from continuum.run.mpi import on_main

CHECKPOINT = "checkpoint.npz"
#: the marker of a folder whose field run has not finished: written before the first step, removed
#: by the caller once every output is written (an interrupted, killed or failed run leaves it)
INCOMPLETE = "INCOMPLETE.txt"
#: the snapshots kept for snapshots.png, saved when one is taken so that a resumed run has them
SNAPSHOTS = "snapshots.npz"
#: the most fixed steps a run may need (a longer run is refused before it starts)
MAX_FIXED_STEPS = 1e9
#: Relative tolerance of times (frame times against the state's time, the end of a run).
TIME_RTOL = 1e-9
#: a run expected (from its speed after ESTIMATE_AFTER_S of stepping) to take longer than
#: LONG_RUN_S says so once, with the expected wall time
ESTIMATE_AFTER_S = 3.0
LONG_RUN_S = 60.0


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


class FieldRun:
    """One field run of ``eq`` from ``state0`` to ``t_end`` with frames at ``frame_times``.

    ``driver`` (a continuum.backends.base.Driver) advances the state between frames; without
    one, ``solver`` and ``solver_options`` choose a stepper of the registry for py-pde's
    Controller (the py-pde backend's driver). ``out_dir`` (optional) receives ``field.pvd`` +
    ``field_*.vtu``, ``checkpoint.npz`` and, at the end, the caller writes CSV/PNG.
    ``fingerprint`` identifies the scene so that a checkpoint of another scene is never resumed.
    """

    def __init__(self, eq, state0, frame_times, *, driver=None, solver="scipy", solver_options=None,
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
        if driver is None:  # py-pde's Controller with a registered stepper, the py-pde backend's driver
            from continuum.backends.pypde import PyPDEDriver

            driver = PyPDEDriver(solver, solver_options)
        self.driver = driver
        self.out_dir = None if out_dir is None else Path(out_dir)
        self.fingerprint = hashlib.sha256(fingerprint.encode()).hexdigest()[:16]
        self.progress = progress
        self.keep_snapshots = bool(self.keep)
        self.stop_after = stop_after  # testing aid: stop (as if interrupted) after this many frames
        self.rows: list[list[float]] = []
        self.snapshots: dict[float, np.ndarray] = {}
        self.next_frame = 0
        self.vtk = None
        #: the driver's progress line (a tracker with ``handle(state, t)``), shown between frames too
        self.progress_line = None
        self._stepping = None  # (wall clock, simulated time) when the stepping started
        self._announced = False

    # -- frames ---------------------------------------------------------------------

    def partial(self, t):
        """The state reached time ``t`` [s] between two frames (a stepper's call of its compiled
        loop returned): the progress line, and once the expected wall time of a long run."""
        if self.progress_line is not None:
            self.progress_line.handle(None, t)
        self._estimate(t)

    def _estimate(self, t):
        """Once, ESTIMATE_AFTER_S after the first report of the stepping (past the compilation of
        the first call): the wall time to t_end at the speed since, an upper estimate for a cooling
        gas whose steps lengthen; logged when above LONG_RUN_S."""
        if self._announced or self._stepping is None:
            return
        if self._stepping[1] is None:  # the first report past the start: the speed is measured
            if t > self._stepping[0]:  # from here on, past the first call's compilation
                self._stepping = (time.perf_counter(), float(t))
            return
        wall0, t0 = self._stepping
        elapsed = time.perf_counter() - wall0
        t_end = float(self.frame_times[-1])
        if elapsed < ESTIMATE_AFTER_S or not t > t0:
            return
        self._announced = True
        expected = elapsed * (t_end - t) / (t - t0)  # the rest of the run
        if expected > LONG_RUN_S:
            self.log(f"  a long run: about {_duration(expected)} more to t_end = {t_end:.4g} s at its speed from t = "
                     f"{t0:.4g} s to {t:.4g} s (less where the steps lengthen as the gas cools); Ctrl-C "
                     "keeps the last frame's checkpoint (--resume continues)")

    def on_frame(self, state, t):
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
            self.vtk.write_frame(k, t, self.eq.frame_fields(state))
            self._write_checkpoint(state, k, t)
        self.next_frame = k + 1
        self._estimate(t)
        if self.stop_after is not None and self.next_frame >= self.stop_after:
            raise KeyboardInterrupt(f"stopped after {self.next_frame} frames (stop_after)")

    def _write_checkpoint(self, state, k, t):
        buf = io.BytesIO()
        np.savez(buf, data=state.data, t=t, frame=k, rows=np.array(self.rows),
                 fingerprint=self.fingerprint, frame_times=self.frame_times, **self.driver.checkpoint_extra(self))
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
                           *self.driver.checkpoint_names} - set(ck.files)
                if missing:
                    raise damaged(f"no {', '.join(sorted(missing))}")
                extra = {name: np.array(ck[name]) for name in self.driver.checkpoint_names}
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
        if abs(t0 - self.frame_times[frame]) > TIME_RTOL * self.frame_times[-1] + 0.5 * self.driver.dt_fixed():
            raise damaged(f"its time {t0!r} s is not frame {frame}'s {self.frame_times[frame]!r} s")
        for name, value in extra.items():
            if value.dtype.kind != "f" or not np.all(np.isfinite(value)):
                raise damaged(f"its {name} is not a finite float array")
        state = self.state0.copy()
        state.data[...] = data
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
        return state, t0, extra

    # -- running --------------------------------------------------------------------
    def run(self, resume=False):
        """Integrate to the last frame; return a :class:`FieldResult`. Raises SolverFailure on
        garbage, RunInterrupted on Ctrl-C (the checkpoint of the last frame is kept)."""
        driver = self.driver
        # MPI (py-pde's explicit_mpi): the main rank runs the frames, reads and writes all files
        # and returns the gathered final field; the other ranks only step their subgrid.
        comm = driver.comm()
        main = comm is None or comm.rank == 0

        def prepare():
            if self.out_dir is not None:
                self.vtk = driver.series(self.out_dir, self.eq)
            if not resume:
                return self.state0.copy(), 0.0
            state, t0, extra = self._load_checkpoint()
            driver.restore(self, state, t0, extra)
            return state, t0

        def mark():
            if self.out_dir is not None:
                atomic_write(self.out_dir / INCOMPLETE, lambda fh: fh.write(
                    "The field run writing this folder has not finished (it runs, or it was interrupted, killed or "
                    "failed): its frames so far are kept, and --resume (resume=True) continues it from "
                    f"{CHECKPOINT}. This file is removed when the run and its outputs are complete.\n"))

        prepared = on_main(comm, prepare)
        on_main(comm, mark)
        state, t0 = prepared if main else (self.state0.copy(), None)
        if comm is not None:
            t0 = comm.bcast(t0, root=0)  # a resumed run starts every rank at the checkpoint time
        t_end = float(self.frame_times[-1])
        start = time.perf_counter()
        info = {}
        if t0 < t_end:
            on_main(comm, lambda: driver.check(self, state))
            self._stepping = (float(t0), None)  # (the start time; the wall clock is set later)
            try:
                state, t_final, info = driver.integrate(self, state, t0, self.frame_times[self.next_frame:])
            except KeyboardInterrupt:
                raise RunInterrupted(self._interrupted()) from None
            if not main:  # an MPI client rank: the main rank holds the frames and the final field
                return FieldResult(t=np.array([]), stats={name: np.array([]) for name in self.eq.stats_columns},
                                   final=None, info={"mpi_rank": comm.rank, "mpi_size": comm.size})
            if self.next_frame == self.frame_times.size - 1 and \
                    abs(t_final - t_end) <= TIME_RTOL * t_end + 0.5 * driver.dt_fixed():
                self.on_frame(state, t_final)  # the end, missed by the Controller's absolute tolerance
            if self.next_frame < self.frame_times.size:
                raise SolverFailure(f"the field solver ended at t = {t_final:.6g} s with {self.next_frame} of "
                                    f"{self.frame_times.size} frames (t_end = {t_end:g} s)")
        else:
            info["note"] = "already complete"
        info["wall_time_s"] = time.perf_counter() - start
        rows = np.array(self.rows)
        stats = {name: rows[:, i] for i, name in enumerate(self.eq.stats_columns)}
        return FieldResult(t=stats["t_s"], stats=stats, final=state, info=info,
                           snapshots=self.snapshots)

    def _interrupted(self):
        """The message of an interrupted run (its checkpoint allows ``--resume``)."""
        where = f"; resume from {self.out_dir} with --resume" if self.out_dir else ""
        return f"run interrupted at frame {self.next_frame - 1}{where}"


def _duration(seconds):
    """``seconds`` as a readable duration (s, min, h or days)."""
    for unit, size in (("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= 2 * size:
            return f"{seconds / size:.3g} {unit}"
    return f"{seconds:.3g} s"


def plain(d):
    """``d`` with JSON-safe values (numbers, strings, nested dicts; inf and NaN as strings)."""
    out = {}
    for k, v in dict(d).items():
        if isinstance(v, np.generic):
            v = v.item()
        if isinstance(v, float) and not np.isfinite(v):
            out[k] = str(v)  # e.g. the dt statistics of explicit_mpi's fixed steps (min = inf); JSON has no inf
        elif isinstance(v, (int, float, str, bool)) or v is None:
            out[k] = v
        elif isinstance(v, dict):
            out[k] = plain(v)
        else:
            out[k] = str(v)
    return out


def write_statistics(path, result, comments=()):
    """CSV of the per-frame mean, min and max temperatures and the total energy."""
    write_csv(path, result.stats, comments=comments)
