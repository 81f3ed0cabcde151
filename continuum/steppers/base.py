"""The base of the package's steppers: declared traits, parameter checks and the helpers every
stepper shares (no physics: coefficients and sink steps come from the equations' problems and
closures.kernels).

A stepper is a py-pde solver (``pde.solvers.base.SolverBase``: py-pde's Controller, trackers and
storage drive it) whose class states its traits as attributes (:class:`Stepper`); the registry
(:mod:`continuum.steppers`) reads them for the run loop, the command line's choices and help and
the Scene's validation, so that no table of solver names lives anywhere else.
"""

from __future__ import annotations

import signal
import threading
import time

import numpy as np
from pde.solvers.base import SolverBase

from closures._validate import temperature
from closures.kernels import relaxation_on_arrays

#: Relative floor of the step a solver publishes in ``info["dt"]`` (see :func:`controller_dt`).
DT_FLOOR_RTOL = 1e-8
#: the wall time [s] a call of a compiled step loop aims at before it returns to Python, where
#: Ctrl-C is honoured and the progress is shown (:class:`StepBudget`)
CALL_WALL_S = 0.25


class Stepper(SolverBase):
    """A stepper of the package: a py-pde solver with its traits as class attributes.

    Traits (read by :func:`continuum.steppers.traits`; a subclass overrides what differs):

    - ``name``: the registry name (py-pde registers every SolverBase subclass under it);
    - ``levels``: the field levels it integrates ("conduction", "hydrodynamic");
    - ``default_for``: the levels whose default stepper it is;
    - ``adaptive_default``: adapts its steps unless ``adaptive=False`` (``--dt`` fixes the step);
    - ``stability``: the largest dt times the spectral radius of a fixed step (None: no bound is
      checked before the run);
    - ``exact_sink``: its sink step is exact or positive for any step, so only the transport
      limits a fixed step;
    - ``lands_on_frames``: it ends each stepper call exactly at the frame time;
    - ``options``: the keyword options it takes (``solver_options``);
    - ``accuracy_option``: the option that ``--accuracy`` (``solver_options["accuracy"]``) sets;
    - ``accuracy_help``: what its accuracy means, for the command line's help;
    - ``work_bytes_per_variable``: bytes per cell and state variable beyond the state (memory model);
    - ``summary``: one line for the command line's help.
    """

    name = ""  # the base registers under no name
    levels: tuple = ()
    default_for: tuple = ()
    adaptive_default = True
    stability: float | None = None
    exact_sink = False
    lands_on_frames = True
    options: tuple = ("accuracy", "adaptive", "backend", "dt", "cfl", "max_steps")
    accuracy_option = "accuracy"
    accuracy_help = ""
    work_bytes_per_variable = 0.0
    summary = ""
    #: a stepper of the package (its --dt is a fixed step, its --accuracy its own option)
    native = True
    #: py-pde's flag: runs under MPI (explicit_mpi, hydro); the package's other steppers are serial
    mpi_run = False
    #: called as ``partial(t)`` [s] between the calls of the compiled step loop within a frame
    #: interval (the run loop's progress and time estimate, continuum.run.loop.FieldRun.partial)
    partial = None

    @staticmethod
    def check_fraction(name, value, hi=1.0):
        """``value`` as a float in (0, hi] (ValueError naming ``name`` otherwise)."""
        if not (0 < value <= hi):
            raise ValueError(f"{name} must lie in (0, {hi:g}], got {value!r}")
        return float(value)

    def first_step(self, state):
        """(dt [s], limit, rate [1/s]) of the first adaptive step from ``state``: its length, the
        parameter whose limit sets it ("accuracy", "cells", ...) and the fastest local relaxation
        rate of Theta_T; None when not estimated. The py-pde driver refuses a run whose steps
        cannot reach t_end (continuum.backends.pypde.PyPDEDriver.check)."""
        return None

    def fixed_step_limit(self, state):
        """The largest fixed step [s] this stepper accepts from ``state``, or None: the equation's
        own limit (``explicit_step_limit``) applies."""
        return None

    def check_level(self):
        """Refuse (ValueError) a PDE of a level this stepper does not integrate."""
        level = getattr(self.pde, "level", None)
        if level not in self.levels:
            raise ValueError(f"the {self.name} solver integrates the {' and '.join(self.levels)} level only, not "
                             f"the {level or type(self.pde).__name__} one")


class StepBudget:
    """The step budgets of successive calls of a compiled step loop over one stepper call.

    A loop that continues exactly where its last call stopped (its state carried between the
    calls) takes the same steps however it is cut; the budgets only bound each call's wall time
    to about CALL_WALL_S, so that Ctrl-C is honoured and the progress shown within a second.
    ``cells`` sets the first budget (2e5 cell updates), ``max_steps`` the total of the calls."""

    def __init__(self, cells, max_steps):
        self.size = max(1, int(2e5 // max(int(cells), 1)))
        self.left = int(max_steps)
        self.started = None

    def next(self):
        """The budget of the next call (0 when max_steps is spent)."""
        self.started = time.perf_counter()
        return min(self.size, self.left)

    def spent(self, steps):
        """Account the ``steps`` of the call just made; rescale the budget to its wall time."""
        wall = time.perf_counter() - self.started
        self.left -= int(steps)
        if steps > 0:
            factor = CALL_WALL_S / wall if wall > 0 else 10.0
            self.size = int(min(max(self.size * min(max(factor, 0.1), 10.0), 1), 1e9))


class SigintFlag:
    """Context manager: while it is active, SIGINT sets :attr:`raised` instead of raising
    KeyboardInterrupt wherever the main thread happens to be (inside a weakref or GC callback
    the interrupt would be printed as "Exception ignored" and lost); :meth:`check` raises it at
    a point of the caller's choosing. Only Python's default handler is replaced, on the main
    thread; under any other handler (or off the main thread) it does nothing."""

    def __init__(self):
        self.raised = False
        self._previous = None

    def __enter__(self):
        if (threading.current_thread() is threading.main_thread()
                and signal.getsignal(signal.SIGINT) is signal.default_int_handler):
            self._previous = signal.signal(signal.SIGINT, self._record)
        return self

    def _record(self, signum, frame):
        self.raised = True

    def check(self):
        """Raise KeyboardInterrupt if SIGINT arrived."""
        if self.raised:
            self.raised = False
            raise KeyboardInterrupt

    def __exit__(self, *exc):
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)
            self._previous = None
        if exc[0] is None:
            self.check()  # a SIGINT in the last moment is raised, not dropped
        return False


def interruptible(loop, *args):
    """``loop(*args)``, a compiled step loop that releases the GIL (``nogil=True``), run in a
    worker thread while this thread waits in slices of 0.1 s, so that Ctrl-C raises
    KeyboardInterrupt here within that slice (the worker ends its call; its result is dropped).
    The numerics are untouched. Off the main thread (no signals there) the loop runs directly."""
    if threading.current_thread() is not threading.main_thread():
        return loop(*args)
    box = {}

    def work():
        try:
            box["out"] = loop(*args)
        except Exception as err:  # handed to the caller's thread
            box["err"] = err

    worker = threading.Thread(target=work, name="step-loop", daemon=True)
    with SigintFlag() as sigint:
        worker.start()
        while worker.is_alive():
            worker.join(0.1)
            sigint.check()
    if "err" in box:
        raise box["err"]
    return box["out"]


def controller_dt(t_start, t, steps, dt_fixed=0.0):
    """The step to publish in a solver's ``info["dt"]`` after a stepper call from ``t_start`` to
    ``t`` [s] in ``steps`` steps: the fixed step, else the mean step of the call, and at least
    DT_FLOOR_RTOL |t|.

    py-pde's Controller takes its time tolerances from ``info["dt"]`` (0.5 dt to fire a tracker,
    1e-6 dt to end the run); without it they are absolute (1e-8 s, 1e-12 s), below one ulp of
    the frame times once t exceeds about 1e4 s: the last frame is then dropped, and past 1e8 s
    a tracker never fires and the stepper is called with t_start == t_end forever. With this
    value both tolerances are relative to the time (at least 1e-14 t, about 45 ulp)."""
    dt = float(dt_fixed) if dt_fixed > 0 else ((t - t_start) / steps if steps > 0 else 0.0)
    return max(dt, DT_FLOOR_RTOL * abs(float(t)))


def is_uniform(*arrays):
    """True when every array holds one value throughout (the kernels then read scalars)."""
    return all(np.all(a == a.flat[0]) for a in arrays)


def conduction_bound_hat(problem, grid):
    """lam_hat = max(inv_cap kappa_hat) sum_axes 4/dx^2 [1/(s (m/s))]: the conduction operator's
    spectral bound is lam_hat sqrt(Theta_max) (the checkerboard mode)."""
    return float(np.max(problem.inv_cap * problem.kappa_hat) * sum(4.0 / h ** 2 for h in grid.discretization))


def start_rate(problem, theta_t, theta_r):
    """The fastest local relaxation rate [1/s] of the cells (theta_t, theta_r) (closures.kernels
    relaxation_on_arrays): the first step's time scale."""
    th = np.ascontiguousarray(theta_t, float).ravel()
    rate = np.empty(th.size)
    relaxation_on_arrays(th, np.ascontiguousarray(theta_r, float).ravel(),
                         np.ascontiguousarray(problem.coef, float).ravel(), problem.sink, rate)
    return float(rate.max())


def check_state(state):
    """A state handed to a stepper must be finite with Theta >= 0 (ValueError naming it)."""
    if hasattr(state, "fields"):  # a FieldCollection [Theta_T, Theta_R]
        temperature("theta_t", state.data[0])
        temperature("theta_r", state.data[1])
    else:
        temperature("theta_t", state.data)


def padded_theta(state, rotating):
    """The checked state's Theta_T [m^2/s^2] with one ghost layer per axis (zeros, not empty: a
    first max(F) must not see uninitialised ghost cells)."""
    check_state(state)
    th = state.data[0] if rotating else state.data
    F = np.zeros(tuple(m + 2 for m in th.shape))
    F[tuple(slice(1, -1) for _ in range(th.ndim))] = th
    return F
