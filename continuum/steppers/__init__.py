"""The steppers: time integrators of the field levels, peers in one registry.

Holds: :mod:`~continuum.steppers.base` (the :class:`~continuum.steppers.base.Stepper` base with
its traits, and the helpers every stepper shares), one module or package per stepper (``fused``,
``rkl2``, ``hydro``), :mod:`~continuum.steppers.pypde` (the traits of py-pde's own solvers), and
here the registry: :func:`solver_names`, :func:`solver_class`, :func:`traits`,
:func:`default_solver`. A new stepper is one file that subclasses Stepper plus its line in
STEPPER_MODULES (docs/adding_a_solver.md).

May import: closures, continuum.errors, continuum.discretisation, continuum.equations (the
problems and PDEs it integrates), py-pde, continuum.run.mpi (whether this process is one of
several MPI ranks). Not the run loop, scenes, backends or io. No stepper
inherits another or imports a sibling's private names.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

import pde

from continuum.steppers.base import Stepper
from continuum.steppers.pypde import PYPDE_SOLVERS, RETIRED

#: the package's stepper modules, imported here so that py-pde registers their classes by name
STEPPER_MODULES = ("continuum.steppers.fused", "continuum.steppers.rkl2", "continuum.steppers.hydro")
for _module in STEPPER_MODULES:
    importlib.import_module(_module)


@dataclass(frozen=True)
class Traits:
    """A stepper's traits (see :class:`continuum.steppers.base.Stepper`); ``native``: one of the
    package's steppers (``--dt`` fixes its step, ``--accuracy`` sets its ``accuracy``);
    ``adaptive_flag``: ``--adaptive`` (``adaptive=True``) switches adaptive steps on;
    ``fixed_accuracy``: a fixed-step solver whose ``--accuracy`` sets its iteration tolerance;
    ``options``: the ``solver_options`` it takes (None: py-pde's, not checked here)."""

    name: str
    levels: tuple
    default_for: tuple
    adaptive_default: bool
    adaptive_flag: bool
    stability: float | None
    exact_sink: bool
    lands_on_frames: bool
    accuracy_option: str | None
    accuracy_help: str
    fixed_accuracy: bool
    work_bytes_per_variable: float
    native: bool
    mpi: bool
    summary: str
    options: tuple | None = None


def solver_names():
    """The names of the field solvers: the package's steppers and py-pde's deterministic ones."""
    registered = pde.solvers.registered_solvers()
    return sorted(k for k, cls in registered.items() if getattr(cls, "name", None) == k
                  and (issubclass(cls, Stepper) or k in PYPDE_SOLVERS))


def solver_class(solver):
    """The py-pde solver class of a name (ValueError listing the valid names) or a class."""
    if not isinstance(solver, str):
        return solver
    if solver not in solver_names():
        why = f" ({RETIRED[solver]})" if solver in RETIRED else ""
        raise ValueError(f"solver must be one of {', '.join(solver_names())}, got {solver!r}{why}")
    return pde.solvers.registered_solvers()[solver]


def traits(solver):
    """The :class:`Traits` of a solver name or class."""
    cls = solver_class(solver)
    if issubclass(cls, Stepper):
        return Traits(name=cls.name, levels=tuple(cls.levels), default_for=tuple(cls.default_for),
                      adaptive_default=bool(cls.adaptive_default), adaptive_flag=False,
                      stability=cls.stability, exact_sink=bool(cls.exact_sink),
                      lands_on_frames=bool(cls.lands_on_frames), accuracy_option=cls.accuracy_option,
                      accuracy_help=cls.accuracy_help, fixed_accuracy=False,
                      work_bytes_per_variable=float(cls.work_bytes_per_variable), native=True,
                      mpi=bool(getattr(cls, "mpi_run", False)), summary=cls.summary,
                      options=tuple(cls.options))
    name = getattr(cls, "name", cls.__name__)
    t = PYPDE_SOLVERS.get(name)
    if t is None:  # a py-pde solver class handed in directly (benchmarks): serve as py-pde's explicit ones
        t = PYPDE_SOLVERS["euler"]
    return Traits(name=name, levels=t.levels, default_for=(), adaptive_default=t.adaptive_default,
                  adaptive_flag=t.adaptive_flag, stability=t.stability, exact_sink=False,
                  lands_on_frames=t.lands_on_frames, accuracy_option="rtol",
                  accuracy_help="its tolerance relative to the initial maximum of Theta_T (default 1e-6)",
                  fixed_accuracy=t.fixed_accuracy, work_bytes_per_variable=128.0, native=False,
                  mpi=bool(getattr(cls, "mpi_run", False)), summary=t.summary)


def default_solver(level):
    """The name of the default stepper of a field level (the stepper whose ``default_for`` has it)."""
    for name in solver_names():
        if level in traits(name).default_for:
            return name
    raise ValueError(f"no stepper is the default of the {level!r} level")


def for_level(level):
    """The names of the solvers that integrate ``level``."""
    return [n for n in solver_names() if level in traits(n).levels]
