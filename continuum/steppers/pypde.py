"""Traits of py-pde's own solvers, so that the registry states every stepper the same way.

py-pde's solvers (pde.solvers) are peers of the package's steppers in the registry: the run loop
drives them through py-pde's Controller like the others. Their classes do not carry the
package's trait attributes, so this table states them. Stochastic solvers (milstein) are left
out: the cooling equations have no noise term; so is py-pde's "explicit", deprecated there in
favour of "euler" and "runge-kutta" (RETIRED says so when it is asked for).
"""

from __future__ import annotations

from dataclasses import dataclass

#: the field levels a py-pde solver serves: the conduction PDE, and the hydrodynamic PDE through
#: its compiled rate on arrays (continuum.equations.hydro.HydroPDE.evolution_rate)
BOTH_LEVELS = ("conduction", "hydrodynamic")


@dataclass(frozen=True)
class PyPDETraits:
    """What the registry knows of one of py-pde's solvers (the fields of
    :class:`continuum.steppers.base.Stepper`'s traits)."""

    stability: float | None = None
    adaptive_default: bool = False
    adaptive_flag: bool = False
    lands_on_frames: bool = False
    fixed_accuracy: bool = False
    summary: str = ""
    levels: tuple = BOTH_LEVELS


#: Largest dt * (spectral radius) on the negative real axis of the fixed-step explicit ones.
PYPDE_SOLVERS = {
    "euler": PyPDETraits(stability=2.0, adaptive_flag=True, summary="forward Euler"),
    "explicit_mpi": PyPDETraits(stability=2.0, adaptive_flag=True, summary="py-pde's explicit solver under MPI"),
    "runge-kutta": PyPDETraits(stability=2.785, adaptive_flag=True, summary="RK4"),
    "adams-bashforth": PyPDETraits(stability=1.0, summary="Adams-Bashforth 2"),
    "implicit": PyPDETraits(fixed_accuracy=True, summary="backward Euler (fixed-point iteration)"),
    "crank-nicolson": PyPDETraits(fixed_accuracy=True, summary="Crank-Nicolson (fixed-point iteration)"),
    "scipy": PyPDETraits(adaptive_default=True, lands_on_frames=True, summary="scipy's solve_ivp"),
}

#: py-pde solvers not offered, and what to use instead
RETIRED = {"explicit": "py-pde deprecates it: use euler or runge-kutta",
           "milstein": "a stochastic solver: the cooling equations have no noise term"}
