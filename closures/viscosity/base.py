"""The shear- and bulk-viscosity families' contract: eta = eta_hat(phi) sqrt(Theta), zeta_b = zeta_hat(phi) sqrt(Theta).

The viscous stress of the level-3 equations (docs/design.md section 4) is
    tau = eta (grad u + grad u^T - (2/N) div u I) + zeta_b div u I,
eta and zeta_b in Pa s (3D) or kg/s (2D) for Theta [m^2/s^2]; eta_hat, zeta_hat are in kg/m^2
(3D) or kg/m (2D). A law derives from :class:`ShearViscosity` or :class:`BulkViscosity`,
registers by name in :data:`SHEAR_REGISTRY` or :data:`BULK_REGISTRY`, returns its record from
``kernel_args()`` and registers the compiled ``shear_viscosity_hat(phi, args)`` or
``bulk_viscosity_hat(phi, args)``; solvers call these generics.
"""

from __future__ import annotations

from .._compile import kernel
from .._generic import unary_generic
from ..pressure.common import ParticleClosure, times_theta
from ..registry import family

#: The shear-viscosity closures, by name.
SHEAR_REGISTRY = family("shear viscosity")
#: The bulk-viscosity closures, by name.
BULK_REGISTRY = family("bulk viscosity")

shear_viscosity_hat = unary_generic(
    "shear_viscosity_hat", "eta_hat(phi, args) = eta/sqrt(Theta) [kg/m^2 3D, kg/m 2D] (compiled).")
bulk_viscosity_hat = unary_generic(
    "bulk_viscosity_hat", "zeta_hat(phi, args) = zeta_b/sqrt(Theta) [kg/m^2 3D, kg/m 2D] (compiled).")


@kernel
def _shear_on_array(phi, args, out):
    for i in range(phi.size):
        out[i] = shear_viscosity_hat(phi[i], args)


@kernel
def _bulk_on_array(phi, args, out):
    for i in range(phi.size):
        out[i] = bulk_viscosity_hat(phi[i], args)


class ShearViscosity(ParticleClosure):
    """Base of the shear viscosities eta = eta_hat(phi) sqrt(Theta) (vectorised, checked inputs)."""

    registry_name = "shear viscosity"
    family = "shear viscosity"

    def shear_viscosity_hat(self, phi):
        """eta / sqrt(Theta) [kg/m^2 in 3D, kg/m in 2D] at solid (area) fraction ``phi``."""
        return self._checked(_shear_on_array, phi)

    def shear_viscosity(self, phi, theta):
        """eta [Pa s in 3D, kg/s in 2D] at ``phi`` and Theta [m^2/s^2] (broadcast)."""
        return times_theta(self.shear_viscosity_hat(phi), theta)

    def kinematic_viscosity(self, phi, theta):
        """nu = eta / (rho phi) [m^2/s] (rho the material density 3D, mass per area 2D)."""
        phi = self.check_phi(phi)
        return times_theta(self.shear_viscosity_hat(phi) / (self.particles.density * phi), theta)


class BulkViscosity(ParticleClosure):
    """Base of the bulk viscosities zeta_b = zeta_hat(phi) sqrt(Theta) (vectorised, checked inputs)."""

    registry_name = "bulk viscosity"
    family = "bulk viscosity"

    def bulk_viscosity_hat(self, phi):
        """zeta_b / sqrt(Theta) [kg/m^2 in 3D, kg/m in 2D] at solid (area) fraction ``phi``."""
        return self._checked(_bulk_on_array, phi)

    def bulk_viscosity(self, phi, theta):
        """zeta_b [Pa s in 3D, kg/s in 2D] at ``phi`` and Theta [m^2/s^2] (broadcast)."""
        return times_theta(self.bulk_viscosity_hat(phi), theta)
