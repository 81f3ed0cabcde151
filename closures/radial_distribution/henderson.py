"""Henderson g0 of hard disks (2D): (1 - 7 phi/16) / (1 - phi)^2.

Its kernel record is Torquato's with the freezing point at 1 (see carnahan_starling.py: the same
expression, evaluated by the kernels below, so the solvers' compiled loops are shared with the
Torquato g0 of the scenes).
"""

from __future__ import annotations

from .._compile import kernel
from .base import REGISTRY, RadialDistribution


@kernel(inline="always")
def henderson_g0(phi, a):
    """(1 - 7 phi/16) / (1 - phi)^2, dimensionless (paper, after Eq. 14)."""
    return (1.0 - 7.0 * phi / 16.0) / (1.0 - phi) ** 2


@kernel(inline="always")
def henderson_dg0(phi, a):
    """dg0/dphi = (25 - 7 phi) / (16 (1 - phi)^3), dimensionless (derivative of the g0 above)."""
    return (25.0 - 7.0 * phi) / (16.0 * (1.0 - phi) ** 3)


@REGISTRY.register("henderson")
class Henderson(RadialDistribution):
    """Henderson (1975) contact value for disks; the package's default in 2D."""

    dims = (2,)

    def __init__(self, dim: int = 2):
        super().__init__(dim)

    def kernel_args(self):
        from .torquato import fluid_branch_args  # (torquato.py imports this module's kernels)
        return fluid_branch_args(2)
