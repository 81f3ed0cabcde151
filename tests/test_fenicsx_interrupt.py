"""Ctrl-C to a FEniCSx run is an interruption, not a failed Newton step (issue 29).

SIGINT arriving inside a PETSc solve used to raise KeyboardInterrupt inside dolfinx's residual
callback, which petsc4py turned into PETSc.Error; the solver took it for a failed step, and as the
error left the SNES's solution vector locked, every retry failed too: "no step could be taken ...
Newton failed", exit 1. continuum.backends.fenicsx.interrupt defers SIGINT around the solve, ends
the solve at the next Newton (or Krylov) iteration and raises KeyboardInterrupt after it.

In-process: a SIGINT raised inside the Newton iteration (from a SNES monitor, deterministically)
comes out of the solver as KeyboardInterrupt, leaves the solver usable (the next steps equal an
untouched solver's bit for bit) and the SIGINT handler as it was; a handler that does not raise is
chained to and the step is taken. Subprocess: the command line interrupted while computing exits
130 within seconds with one stderr line, keeps the checkpoint, and --resume then writes the files
of an uninterrupted run bit for bit.
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from continuum.backends import fenicsx as fx

ROOT = Path(__file__).resolve().parent.parent
needs_dolfinx = pytest.mark.skipif(not fx.available(), reason="DOLFINx is not installed (pip install "
                                   "\".[fenicsx]\", Python >= 3.12)")

# a round cell whose run computes for a few seconds after its first frames (serial, about 5 s; at the
# default accuracy 1e-4 it takes 3x the steps, most of them in the rim's initial cooling layer)
CELL = ["--h", "0.001", "--t-end", "2", "--frames", "6", "--accuracy", "1e-3", "--level", "conduction"]


def _solver():
    from cases.scenes import round_cell
    from continuum.backends.fenicsx import bridge

    scene = round_cell(h=0.004, t_end=0.2, level="conduction")
    solver, _ = bridge.build_solver(scene)
    return solver, bridge.default_dt(scene, solver)


def _signal_in_newton_iteration(snes, at=1):
    """A SNES monitor that raises SIGINT at Newton iteration ``at`` of the next solve (once)."""
    state = {"armed": True, "solves": 0}

    def monitor(_snes, its, _fnorm):
        if its == 0:
            state["solves"] += 1
        if state["armed"] and its == at:
            state["armed"] = False
            signal.raise_signal(signal.SIGINT)  # runs the Python handler here, inside SNESSolve

    snes.setMonitor(monitor)
    return state


@needs_dolfinx
def test_sigint_inside_newton_is_a_keyboard_interrupt_and_the_solver_stays_usable():
    solver, dt = _solver()
    twin, _ = _solver()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    solver.advance(2 * dt, dt)
    twin.advance(2 * dt, dt)
    state = _signal_in_newton_iteration(solver.problem.solver)
    steps, rejected, t = solver.steps, solver.rejected, solver.t
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        solver.advance(10 * dt, dt)
    assert time.perf_counter() - t0 < 1.0
    assert state["solves"] == 1  # no retry
    assert (solver.steps, solver.rejected, solver.t) == (steps, rejected, t)  # nothing committed, no failed step
    np.testing.assert_array_equal(solver.u.x.array, solver.u_n.x.array)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    # the SNES is not poisoned: the same steps as the untouched twin, bit for bit
    solver.advance(10 * dt, dt)
    twin.advance(10 * dt, dt)
    np.testing.assert_array_equal(solver.theta, twin.theta)
    assert (solver.steps, solver.rejected) == (twin.steps, twin.rejected)


@needs_dolfinx
def test_a_sigint_handler_that_does_not_raise_is_chained_and_the_step_is_taken():
    solver, dt = _solver()
    twin, _ = _solver()
    seen = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: seen.append(signum))
    try:
        _signal_in_newton_iteration(solver.problem.solver)
        solver.advance(4 * dt, dt)
        assert seen == [signal.SIGINT]
        assert signal.getsignal(signal.SIGINT) is not signal.default_int_handler  # the caller's, restored
    finally:
        signal.signal(signal.SIGINT, previous)
    twin.advance(4 * dt, dt)
    np.testing.assert_array_equal(solver.theta, twin.theta)
    assert (solver.steps, solver.rejected) == (twin.steps, twin.rejected)


def _cli(out, *extra):
    return [sys.executable, "-m", "cases.cli", "run", "round_cell", "--output", str(out), "--no-progress",
            *CELL, *extra]


def _outputs(folder):
    """The files of a run but params.json (it holds the wall time), as bytes."""
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.name != "params.json"}


@needs_dolfinx
def test_ctrl_c_while_computing_exits_130_and_resume_is_bit_identical(tmp_path):
    whole, cut = tmp_path / "whole", tmp_path / "cut"
    proc = subprocess.Popen(_cli(cut), cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while not (cut / "field_00001.vtu").exists():  # computing: past the first frames
            assert proc.poll() is None and time.monotonic() < deadline, proc.stderr.read() if proc.poll() else ""
            time.sleep(0.05)
        time.sleep(0.3)
        proc.send_signal(signal.SIGINT)
        sent = time.monotonic()
        _, err = proc.communicate(timeout=30)
        took = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "interrupted" in lines[0] and "--resume" in lines[0], err
    assert "Newton" not in err and "Traceback" not in err, err
    assert proc.returncode == 130, err
    assert took < 3.0, took
    assert (cut / "checkpoint.npz").exists() and not (cut / "field_00005.vtu").exists()
    with np.load(cut / "checkpoint.npz", allow_pickle=False) as ck:
        assert 1 <= int(ck["frame"]) < 5

    resumed = subprocess.run(_cli(cut, "--resume"), cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert resumed.returncode == 0, resumed.stderr
    full = subprocess.run(_cli(whole), cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert full.returncode == 0, full.stderr
    a, b = _outputs(whole), _outputs(cut)
    assert sorted(a) == sorted(b)
    assert [name for name in a if a[name] != b[name]] == []
