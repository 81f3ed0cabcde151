"""Periodic, adiabatic and thermal boundaries."""

from __future__ import annotations

from typing import NamedTuple

from .._compile import kernel
from .._validate import positive
from .base import REGISTRY, Wall, check_momentum, wall_slip_factor, wall_theta_ghost


class PeriodicArgs(NamedTuple):
    tsign: float


class AdiabaticArgs(NamedTuple):
    tsign: float


class ThermalArgs(NamedTuple):
    theta_w: float
    tsign: float


@kernel(inline="always")
def _periodic_ghost(theta_i, phi_i, dx, a):
    return theta_i  # never used: periodic ghosts are the other side's cells


@kernel(inline="always")
def adiabatic_ghost(theta_i, phi_i, dx, a):
    """Zero heat flux: the mirror value Theta_g = Theta_i."""
    return theta_i


@kernel(inline="always")
def thermal_ghost(theta_i, phi_i, dx, a):
    """Theta = theta_w at the face: Theta_g = 2 theta_w - Theta_i."""
    return 2.0 * a.theta_w - theta_i


@kernel(inline="always")
def mirror_slip(phi_i, dx, a):
    """The tangential mirror factor of a specular (+1) or no-slip (-1) wall: its sign ``tsign``."""
    return a.tsign


wall_theta_ghost.register(PeriodicArgs, _periodic_ghost)
wall_theta_ghost.register(AdiabaticArgs, adiabatic_ghost)
wall_theta_ghost.register(ThermalArgs, thermal_ghost)
for _args in (PeriodicArgs, AdiabaticArgs, ThermalArgs):
    wall_slip_factor.register(_args, mirror_slip)


@REGISTRY.register("periodic")
class PeriodicBoundary(Wall):
    """Periodic in this direction (both sides of the axis)."""

    periodic = True

    def ghost_form(self, cells):
        raise TypeError("a periodic boundary has no ghost form: its ghost cells are the other side's cells")

    def py_pde_condition(self, cells):
        return "periodic"

    def hydro_args(self, particles, radial, transport):
        return PeriodicArgs(1.0)

    def __repr__(self):
        return "PeriodicBoundary()"


@REGISTRY.register("adiabatic")
class AdiabaticWall(Wall):
    """A wall with zero heat flux (Neumann dTheta/dn = 0): Theta_g = Theta_i.

    ``momentum`` (hydrodynamic level): "specular" (slip, no penetration; default) or "no-slip".
    """

    def __init__(self, momentum: str = "specular"):
        self.momentum = check_momentum(momentum)

    def hydro_args(self, particles, radial, transport):
        return AdiabaticArgs(self.tangential_sign)

    def ghost_form(self, cells):
        return cells.full(1.0), cells.full(0.0)

    def py_pde_condition(self, cells):
        return {"derivative": 0.0}

    def __repr__(self):
        return "AdiabaticWall()" if self.momentum == "specular" else f"AdiabaticWall(momentum={self.momentum!r})"


@REGISTRY.register("thermal")
class ThermalWall(Wall):
    """A wall held at temperature ``theta_w`` [m^2/s^2] (Dirichlet Theta = theta_w), finite and > 0.

    Ghost value mirrored through the face: Theta_g = 2 theta_w - Theta_i. ``momentum`` as for
    :class:`AdiabaticWall`.
    """

    def __init__(self, theta_w: float, momentum: str = "specular"):
        self.theta_w = positive("theta_w (wall temperature)", theta_w, "m^2/s^2")
        self.momentum = check_momentum(momentum)

    def hydro_args(self, particles, radial, transport):
        return ThermalArgs(self.theta_w, self.tangential_sign)

    def ghost_form(self, cells):
        return cells.full(-1.0), cells.full(2.0 * self.theta_w)

    def py_pde_condition(self, cells):
        return {"value": self.theta_w}

    def __repr__(self):
        extra = "" if self.momentum == "specular" else f", momentum={self.momentum!r}"
        return f"ThermalWall(theta_w={self.theta_w!r}{extra})"


@REGISTRY.register("specular")
class SpecularWall(AdiabaticWall):
    """An adiabatic wall with specular reflection (slip, no penetration)."""

    def __init__(self):
        super().__init__("specular")

    def __repr__(self):
        return "SpecularWall()"


@REGISTRY.register("no-slip")
class NoSlipWall(AdiabaticWall):
    """An adiabatic wall at rest with no slip (both velocity components vanish at the face)."""

    def __init__(self):
        super().__init__("no-slip")

    def __repr__(self):
        return "NoSlipWall()"
