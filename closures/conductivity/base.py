"""The conductivity family's contract: kappa = kappa_hat(phi) sqrt(Theta) [kg/(m s) 3D, kg/s 2D]."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .._compile import kernel
from .._generic import unary_generic
from .._validate import temperature
from ..particles import Particles
from ..radial_distribution import as_radial, check_phi
from ..registry import family

#: The conductivity closures, by name.
REGISTRY = family("conductivity")

conductivity_hat = unary_generic(
    "conductivity_hat", "kappa_hat(phi, args) = kappa/sqrt(Theta) [kg/m^2 3D, kg/m 2D] (compiled).")

#: The heat flux of a volume-fraction gradient, q = -kappa grad Theta - mu_hat Theta^{3/2} grad phi:
#: mu_hat(phi, args) [kg/m^2 3D, kg/m 2D] of a conductivity's ``density_heat_args()`` record
#: (Garzo-Dufty's mu; zero for the families without it).
density_heat_hat = unary_generic(
    "density_heat_hat", "mu_hat(phi, args) = mu_phi/Theta^{3/2} [kg/m^2 3D, kg/m 2D] (compiled).")
#: Whether a ``density_heat_args()`` record carries a mu (a compile-time constant of its type, so
#: that the solvers' kernels skip the term for the families without it).
density_heat_present = unary_generic(
    "density_heat_present", "True where the record's mu_hat is not identically zero (compiled).")


class NoDensityHeatArgs(NamedTuple):
    """The record of a conductivity without a density-gradient heat flux (mu = 0)."""

    zero: float


@kernel(inline="always")
def _no_density_heat(phi, args):
    return 0.0


@kernel(inline="always")
def _absent(phi, args):
    return False


@kernel(inline="always")
def _present(phi, args):
    return True


density_heat_hat.register(NoDensityHeatArgs, _no_density_heat)
density_heat_present.register(NoDensityHeatArgs, _absent)


def register_density_heat(record_class, mu_hat_kernel):
    """Register a family's mu_hat kernel for its record class (density_heat_hat, density_heat_present)."""
    density_heat_hat.register(record_class, mu_hat_kernel)
    density_heat_present.register(record_class, _present)


@kernel(inline="always", error_model="numpy")
def flux_potential_and_root(theta):
    """(psi, sqrt|Theta|) with psi = (2/3) Theta |Theta|^{1/2} [m^3/s^3] the flux potential:
    kappa_hat grad psi = kappa grad Theta for kappa = kappa_hat sqrt(Theta). The odd extension
    keeps a negative trial value finite; the square root is returned because it also serves the
    sink's Theta^{3/2} (one square root per cell). Scalars (kernels) or arrays (numpy path)."""
    r = np.sqrt(np.abs(theta))
    return (2.0 / 3.0) * theta * r, r


@kernel(inline="always", error_model="numpy")
def flux_potential(theta):
    """psi of :func:`flux_potential_and_root`."""
    return flux_potential_and_root(theta)[0]


@kernel
def _hat_on_array(phi, args, out):
    for i in range(phi.size):
        out[i] = conductivity_hat(phi[i], args)


class Conductivity:
    """Base of the conductivity closures of ``dim`` dimensions (set by the subclass).

    ``particles`` (closures.Particles) and a radial distribution ``radial`` (None: the
    package default of the dimension, a registry name, or a closure object).
    """

    registry_name = "conductivity"
    dim = 0
    name = "conductivity"
    #: kappa is proportional to Theta**theta_power (the field solvers support 1/2).
    theta_power = 0.5

    def __init__(self, particles: Particles, radial=None):
        if not isinstance(particles, Particles):
            raise TypeError("particles must be a closures.Particles")
        if particles.dim != self.dim:
            raise ValueError(f"{type(self).__name__} is for dim={self.dim}, "
                             f"got particles with dim={particles.dim}")
        self.particles = particles
        self.radial = as_radial(radial, particles.dim)

    def kernel_args(self):
        raise NotImplementedError

    def density_heat_args(self):
        """The record of density_heat_hat: mu = 0 here (a family with a density-gradient heat flux
        returns its own, registered with register_density_heat)."""
        return NoDensityHeatArgs(0.0)

    def kappa_hat_unchecked(self, phi):
        arr = np.asarray(phi, dtype=float)
        flat = np.ascontiguousarray(arr).ravel()
        out = np.empty_like(flat)
        _hat_on_array(flat, self.kernel_args(), out)
        return float(out[0]) if arr.ndim == 0 else out.reshape(arr.shape)

    def kappa_hat(self, phi):
        """kappa / sqrt(Theta) [kg/m^2 in 3D, kg/m in 2D] at solid (area) fraction ``phi`` (vectorised)."""
        return self.kappa_hat_unchecked(check_phi(phi, self.dim, self.radial.packing))

    def kappa(self, phi, theta):
        """kappa [kg/(m s) in 3D, kg/s in 2D] at ``phi`` and temperature ``theta`` [m^2/s^2] (broadcast)."""
        th = temperature("theta", theta)
        out = np.asarray(self.kappa_hat(phi)) * np.sqrt(th)
        return float(out) if np.ndim(out) == 0 else out
