"""The walls' contract (docs/design.md section 4): each wall states its own boundary condition.

Sign convention: n is the OUTWARD unit normal of the domain at the wall, and the heat flux
is q = -kappa grad Theta. Energy leaving through the wall is n.q = gamma_w >= 0, i.e.
    kappa dTheta/dn = -gamma_w            (dTheta/dn = n . grad Theta)
as in MFIX ``bc_theta`` (there written k grad T . n = G - D, with no slip generation G here).

A wall gives, for the cells next to it (a :class:`WallCells`: arrays along the wall):

* :meth:`Wall.ghost_form`: (alpha, beta) of the linear ghost value Theta_g = alpha Theta_i + beta
  of a cell-centred grid with spacing dx normal to the wall (second order at the face);
* :meth:`Wall.py_pde_condition`: the same condition in py-pde's vocabulary.

A periodic "wall" joins the two sides of an axis (:attr:`Wall.periodic`).

At the hydrodynamic level (docs/design.md section 4, level 3) phi changes in time, so a wall also gives
its condition as a compiled kernel: :meth:`Wall.hydro_args` returns its record and the generic
``wall_theta_ghost(theta_i, phi_i, dx, args)`` the ghost temperature of the mirror cell i (the
same linear form as :meth:`Wall.ghost_form`, with phi_i of the current state) and the generic
``wall_slip_factor(phi_i, dx, args)`` the factor s of the tangential velocity's mirror image,
u_t,g = s u_t,i: +1 for a specular (slip) wall, -1 for a no-slip wall, the Robin factor of the
Johnson-Jackson partial-slip condition in between (closures.walls.johnson_jackson). Every wall
record has ``tsign``: the tangential sign of the reflective state of the hyperbolic (Riemann)
flux at the wall face, -1 for a no-slip wall and +1 otherwise (a partial-slip wall's friction
acts through the viscous stress alone). The normal velocity is always mirrored with -1 (no
penetration) and phi, Theta_R with +1.

A wall is at rest, so it does no work on the gas: the energy that crosses it is the heat flux
alone (the solvers leave the viscous work out at wall faces). Where a wall's friction takes
kinetic energy from the slipping gas, that energy stays in the gas as heat (Johnson & Jackson's
slip-generation term, exactly, in the discrete budget).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..registry import family
from .._generic import generic

#: The boundary kinds, by name.
REGISTRY = family("wall")


wall_theta_ghost = generic(
    "wall_theta_ghost", ("theta_i", "phi_i", "dx"),
    "Ghost Theta_T [m^2/s^2] of the mirror image of a cell with Theta_i, phi_i at distance dx/2 "
    "from the wall face (compiled; the record last).")

wall_slip_factor = generic(
    "wall_slip_factor", ("phi_i", "dx"),
    "Factor s of the tangential velocity's mirror image u_t,g = s u_t,i of a cell with phi_i at "
    "distance dx/2 from the wall face, in [-1, 1] (compiled; the record last).")

#: Velocity conditions of a wall at the hydrodynamic level, and the tangential sign of the
#: reflective state of the hyperbolic flux ("partial-slip": Johnson-Jackson walls only)
MOMENTUM = {"specular": 1.0, "no-slip": -1.0, "partial-slip": 1.0}


def check_momentum(momentum, partial_slip: bool = False) -> str:
    """``momentum`` checked: "specular" or "no-slip" (and "partial-slip" where ``partial_slip``)."""
    allowed = sorted(k for k in MOMENTUM if partial_slip or k != "partial-slip")
    if momentum not in allowed:
        raise ValueError(f"momentum (the wall's velocity condition) must be one of {allowed}, "
                         f"got {momentum!r}")
    return momentum


class Wall:
    """Base of every boundary kind."""

    registry_name = "wall"
    periodic = False
    momentum = "specular"

    @property
    def tangential_sign(self) -> float:
        return MOMENTUM[self.momentum]

    def hydro_args(self, particles, radial, transport):
        """The compiled record of this wall for the hydrodynamic solver (see module docstring);
        ``transport``: the solver's closures.transport.Transport (its conductivity and shear
        viscosity enter the Johnson-Jackson Robin forms)."""
        raise NotImplementedError

    def ghost_form(self, cells: "WallCells"):
        """(alpha, beta), arrays of the wall's cell shape, with Theta_g = alpha Theta_i + beta."""
        raise NotImplementedError

    def py_pde_condition(self, cells: "WallCells"):
        """The condition for py-pde (a dict, or the string "periodic")."""
        raise NotImplementedError

    def __eq__(self, other):
        return type(self) is type(other) and vars(self) == vars(other)

    def __hash__(self):
        return hash((type(self), tuple(sorted(vars(self).items()))))


@dataclass(frozen=True)
class WallCells:
    """What a wall sees of the cells next to it: the particles and their radial distribution,
    phi and kappa_hat (conductivity over sqrt(Theta)) of those cells (arrays along the wall)
    and the cell spacing dx [m] normal to the wall."""

    particles: object
    radial: object
    phi: np.ndarray
    kappa_hat: np.ndarray
    dx: float

    def full(self, value):
        return np.full(np.shape(self.phi), float(value))
