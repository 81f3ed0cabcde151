"""Ctrl-C during a PETSc solve of the FEniCSx backend: honoured as KeyboardInterrupt, never as a failed step.

PETSc calls back into Python inside SNESSolve (dolfinx's residual and Jacobian assembly). Python
runs its SIGINT handler at the next bytecode, which is usually inside such a callback; the
KeyboardInterrupt raised there is turned by petsc4py into ``PETSc.Error(101)`` out of the solve,
and the solve's vectors are left locked (SNESComputeFunction's VecLockReadPush is never popped),
so that every later solve on that SNES fails too ("Object is in wrong state", error 73): a step
retried after Ctrl-C can never succeed (issue 29: reported as "no step could be taken ... Newton
failed").

So, around a solve (:func:`deferred_sigint`), SIGINT only records that it arrived; the monitors
:func:`stop_snes` (every Newton iteration) and :func:`stop_ksp` (every Krylov iteration), which
the solver installs on its SNES and KSP, then end the solve cleanly by setting a diverged reason
(the SNES stays usable), and at the end of the ``with`` block the recorded signal is handed to the
handler that was in place before (Python's default raises KeyboardInterrupt). A SIGINT is thus
honoured within one Newton (or Krylov) iteration. Under MPI the monitors agree over the ranks
(a logical or) so that every rank stops at the same iteration.

The guard does nothing off the main thread (signal handlers are the main thread's) or where SIGINT
is ignored or left to the operating system (SIG_IGN, SIG_DFL): nothing is deferred then.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

#: diverged reasons the monitors set: SNES_DIVERGED_USER (-12; petsc4py 3.25 has no name for it)
#: and KSP_DIVERGED_MAX_IT, which SNES reports as a failed linear solve
SNES_STOPPED = -12
KSP_STOPPED = -3

#: the active deferrals of the main thread, innermost last
_ACTIVE: list[_Deferral] = []


class _Deferral:
    """What one :func:`deferred_sigint` block saw: the SIGINTs that arrived (signum, frame) and
    whether a monitor stopped a solve for them."""

    def __init__(self):
        self.pending = []
        self.stopped = False

    def handler(self, signum, frame):
        self.pending.append((signum, frame))


@contextmanager
def deferred_sigint():
    """While the block runs, SIGINT is recorded instead of handled (the monitors stop the solve);
    at its end the previous handler is restored and, if a SIGINT arrived, called with it (Python's
    default raises KeyboardInterrupt). Yields the :class:`_Deferral`; its ``stopped`` says that a
    monitor ended a solve early for a signal the previous handler then did not raise on."""
    deferral = _Deferral()
    previous = signal.getsignal(signal.SIGINT) if threading.current_thread() is threading.main_thread() else None
    if not callable(previous):  # off the main thread, SIG_IGN, SIG_DFL or not set from Python: leave it
        yield deferral
        return
    signal.signal(signal.SIGINT, deferral.handler)
    _ACTIVE.append(deferral)
    try:
        yield deferral
    finally:
        _ACTIVE.remove(deferral)
        signal.signal(signal.SIGINT, previous)
        if deferral.pending:  # after the restore: a signal arriving now goes to `previous` directly
            previous(*deferral.pending[0])


def _stop_requested(obj):
    """True when a SIGINT awaits the innermost active deferral (on any rank of ``obj``'s communicator)."""
    here = threading.current_thread() is threading.main_thread() and bool(_ACTIVE) and bool(_ACTIVE[-1].pending)
    comm = obj.getComm()
    if comm.getSize() > 1:
        from mpi4py import MPI

        here = bool(comm.tompi4py().allreduce(here, op=MPI.LOR))
    if here and _ACTIVE:
        _ACTIVE[-1].stopped = True
    return here


def stop_snes(snes, its, fnorm):
    """SNES monitor: end the Newton iteration (SNES_DIVERGED_USER) once a SIGINT was deferred."""
    if _stop_requested(snes):
        snes.setConvergedReason(SNES_STOPPED)


def stop_ksp(ksp, its, rnorm):
    """KSP monitor: end the Krylov iteration (KSP_DIVERGED_MAX_IT) once a SIGINT was deferred."""
    if _stop_requested(ksp):
        ksp.setConvergedReason(KSP_STOPPED)


def reraise_interrupt(err):
    """Raise the KeyboardInterrupt a PETSc error was caused by (petsc4py chains the exception of a
    Python callback as the error's cause), if any; else return."""
    seen, cause = set(), err
    while cause is not None and id(cause) not in seen:
        if isinstance(cause, KeyboardInterrupt):
            raise cause.with_traceback(None) from None
        seen.add(id(cause))
        cause = cause.__cause__ or cause.__context__
