"""Carnahan-Starling g0 of hard spheres (3D): (2 - phi) / (2 (1 - phi)^3).

The law's kernel record is Torquato's with the freezing point at 1 (closures.radial_distribution.
torquato.fluid_branch_args): Torquato's g0 below freezing IS this formula (the same expression), so
the solvers' compiled loops are shared with the scenes' Torquato g0 instead of being compiled once
more for this law. Torquato's fluid branch calls the two kernels below, so they stay the one
place of the formula.
"""

from __future__ import annotations

from .._compile import kernel
from .base import REGISTRY, RadialDistribution


@kernel(inline="always")
def carnahan_starling_g0(phi, a):
    """(2 - phi) / (2 (1 - phi)^3), dimensionless (paper, after Eq. 14)."""
    return (2.0 - phi) / (2.0 * (1.0 - phi) ** 3)


@kernel(inline="always")
def carnahan_starling_dg0(phi, a):
    """dg0/dphi = (5 - 2 phi) / (2 (1 - phi)^4), dimensionless (derivative of the g0 above)."""
    return (5.0 - 2.0 * phi) / (2.0 * (1.0 - phi) ** 4)


@REGISTRY.register("carnahan-starling")
class CarnahanStarling(RadialDistribution):
    """Carnahan & Starling (1969) contact value for spheres; finite at packing (it describes the
    fluid branch). The package's default in 3D."""

    dims = (3,)

    def __init__(self, dim: int = 3):
        super().__init__(dim)

    def kernel_args(self):
        from .torquato import fluid_branch_args  # (torquato.py imports this module's kernels)
        return fluid_branch_args(3)
