"""Torquato's g0, diverging at random close packing (S. Torquato, Phys. Rev. E 51, 3170 (1995)).

Below the freezing fraction phi_f the fluid branch (Carnahan-Starling in 3D, Henderson in 2D);
above it the contact value of the metastable branch, which diverges at random close packing phi_c:
    g0 = g_f (phi_c - phi_f) / (phi_c - phi),   g_f = g0_fluid(phi_f),
continuous at phi_f. 3D: phi_f = 0.49, phi_c = 0.64; 2D disks: phi_f = 0.69, phi_c = 0.82.
A hydrodynamic state whose clusters approach packing meets a diverging pressure and collision
rate instead of passing packing unnoticed.
"""

from __future__ import annotations

from typing import NamedTuple

from .._compile import kernel
from .._validate import scalar_in_range
from ..particles import PACKING
from .base import REGISTRY, RadialDistribution, radial_dg0, radial_g0
from .carnahan_starling import carnahan_starling_dg0, carnahan_starling_g0
from .henderson import henderson_dg0, henderson_g0

#: Freezing fraction of the fluid branch.
FREEZING = {3: 0.49, 2: 0.69}


class TorquatoArgs(NamedTuple):
    dim: int
    phi_f: float
    phi_c: float


@kernel(inline="always")
def torquato_g0(phi, a):
    """g0 of the module docstring, dimensionless."""
    x = min(phi, a.phi_f)
    g = carnahan_starling_g0(x, a) if a.dim == 3 else henderson_g0(x, a)
    if phi <= a.phi_f:
        return g
    return g * (a.phi_c - a.phi_f) / (a.phi_c - phi)


@kernel(inline="always")
def torquato_dg0(phi, a):
    """dg0/dphi of :func:`torquato_g0`: the fluid branch's derivative below phi_f,
    g_f (phi_c - phi_f) / (phi_c - phi)^2 above (dimensionless; it jumps at phi_f, where g0 has a kink)."""
    if phi <= a.phi_f:
        if a.dim == 3:
            return carnahan_starling_dg0(phi, a)
        return henderson_dg0(phi, a)
    return torquato_g0(a.phi_f, a) * (a.phi_c - a.phi_f) / (a.phi_c - phi) ** 2


radial_g0.register(TorquatoArgs, torquato_g0)
radial_dg0.register(TorquatoArgs, torquato_dg0)


def fluid_branch_args(dim: int) -> TorquatoArgs:
    """The kernel record of the fluid branch alone (Carnahan-Starling in 3D, Henderson in 2D):
    Torquato's with the freezing point and the pole at phi = 1, beyond every admissible phi, so
    that g0 and dg0 are the fluid branch's own expressions for all phi < 1. The two laws use it so
    that a solver loop compiled for one of the three g0 laws serves the others (numba specialises
    every loop on the record's type)."""
    return TorquatoArgs(dim, 1.0, 1.0)


@REGISTRY.register("torquato")
class Torquato(RadialDistribution):
    """g0 of Torquato (1995): fluid branch below ``phi_f``, pole at ``phi_c`` (module docstring)."""

    dims = (2, 3)

    def __init__(self, dim: int, phi_f: float | None = None, phi_c: float | None = None):
        super().__init__(dim)
        self.phi_c = scalar_in_range("phi_c (random close packing)", PACKING[dim] if phi_c is None else phi_c,
                                     0.0, 1.0, lo_open=True, hi_open=True)
        self.phi_f = scalar_in_range("phi_f (freezing fraction)", FREEZING[dim] if phi_f is None else phi_f,
                                     0.0, self.phi_c, lo_open=True, hi_open=True)

    @property
    def packing(self) -> float:
        return self.phi_c

    def kernel_args(self):
        return TorquatoArgs(self.dim, self.phi_f, self.phi_c)

    def __repr__(self):
        return f"Torquato(dim={self.dim}, phi_f={self.phi_f:g}, phi_c={self.phi_c:g})"
