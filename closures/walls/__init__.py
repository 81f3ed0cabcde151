"""Boundaries (docs/design.md section 4): declarative objects that state their own ghost-cell forms.

:class:`JohnsonJacksonWall` is a dissipative wall; :class:`ThermalWall`, :class:`AdiabaticWall`
and :class:`PeriodicBoundary` are plain ones. See :mod:`closures.walls.base` for the contract.
"""

from .base import MOMENTUM, REGISTRY, Wall, WallCells, wall_slip_factor, wall_theta_ghost
from .johnson_jackson import JohnsonJacksonWall
from .simple import AdiabaticWall, NoSlipWall, PeriodicBoundary, SpecularWall, ThermalWall

__all__ = ["REGISTRY", "MOMENTUM", "Wall", "WallCells", "wall_theta_ghost", "wall_slip_factor", "SpecularWall", "NoSlipWall", "JohnsonJacksonWall", "ThermalWall", "AdiabaticWall", "PeriodicBoundary"]
