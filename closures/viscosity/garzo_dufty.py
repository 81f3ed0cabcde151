"""Garzo & Dufty (1999) shear and bulk viscosity of inelastic hard spheres (3D) and disks (2D).

    eta = eta0_hat eta*(phi) sqrt(Theta),   zeta_b = eta0_hat gamma*(phi) sqrt(Theta)
(Pa s in 3D, kg/s in 2D; eta0_hat of closures.viscosity.DILUTE_VISCOSITY), with Garzo-Dufty's
first-Sonine eta* (kinetic part eta_k* = [...]/(nu_eta* - zeta*/2), its collisional transfer and
(D/(D+2)) gamma*) and bulk viscosity gamma* = 2^{2D+1}/(pi (D+2)) phi^2 chi (1+e)(1 - c*/32)
(closures.garzo_dufty states the equations; at D = 3 they are MFIX's ``gt_pde_gd`` without gas:
Mu_s_v = eta0 eta_star, Mu_b_v = eta0 gamma_star, LAMBDA_S_V = Mu_b_v - (2/3) Mu_s_v, so MFIX's
bulk viscosity lambda + (2/3) mu is gamma* eta0). eta* has the package's Enskog product form
(closures.viscosity.enskog), so these laws run its compiled kernels with Garzo-Dufty's numbers.
The "-msa" names are the same laws in Garzo, Santos & Montanero's modified Sonine approximation
(class attribute ``sonine = "modified"``: nu_eta* with 1 + 7 c*/32, closures.garzo_dufty); the
bulk viscosity has no kinetic collision frequency and is the same in both.
"""

from __future__ import annotations

from ..conductivity.garzo_dufty import packing_grid, positive_on_packing
from ..garzo_dufty import viscosity_coefficients
from .base import BULK_REGISTRY, SHEAR_REGISTRY
from .enskog import (DILUTE_VISCOSITY, EnskogBulkViscosity, EnskogBulkViscosityArgs,
                     EnskogShearViscosity, EnskogShearViscosityArgs)


class GarzoDuftyShearViscosity(EnskogShearViscosity):
    """eta = eta0_hat eta*(phi) sqrt(Theta) of Garzo & Dufty (1999) at restitution ``e`` in the
    Sonine approximation ``sonine`` (closures.garzo_dufty.SONINE); a restitution at which eta is
    not positive somewhere below packing is refused."""

    sonine = "standard"

    def __init__(self, particles, e: float, radial=None):
        super().__init__(particles, e, radial)
        self._coef = viscosity_coefficients(self.dim, self.e, self.sonine)
        a, b1, b2, c, _ = self._coef
        self._args = EnskogShearViscosityArgs(self.eta0, a, b1, b2, c, self.radial.kernel_args())
        positive_on_packing(self.shear_viscosity_hat(packing_grid(self.radial)), "eta", self)


class GarzoDuftyBulkViscosity(EnskogBulkViscosity):
    """zeta_b = eta0_hat c_b phi^2 chi sqrt(Theta), c_b = 2^{2D+1}(1+e)(1 - c*/32)/(pi (D+2))."""

    def __init__(self, particles, e: float, radial=None):
        super().__init__(particles, e, radial)
        self.z0 = (DILUTE_VISCOSITY[self.dim] * particles.density * particles.diameter
                   * viscosity_coefficients(self.dim, self.e)[4])
        self._args = EnskogBulkViscosityArgs(self.z0, self.radial.kernel_args())


@SHEAR_REGISTRY.register("garzo-dufty")
class GarzoDuftySpheresShearViscosity(GarzoDuftyShearViscosity):
    """Garzo & Dufty (1999) shear viscosity of inelastic hard spheres (3D), as MFIX ``gt_pde_gd``."""

    dim = 3
    name = "Garzo & Dufty (1999)"


@SHEAR_REGISTRY.register("garzo-dufty-disks")
class GarzoDuftyDisksShearViscosity(GarzoDuftyShearViscosity):
    """Garzo & Dufty (1999) shear viscosity of inelastic hard disks (2D)."""

    dim = 2
    name = "Garzo & Dufty (1999), disks"


@BULK_REGISTRY.register("garzo-dufty")
class GarzoDuftySpheresBulkViscosity(GarzoDuftyBulkViscosity):
    """Garzo & Dufty (1999) bulk viscosity of inelastic hard spheres (3D), as MFIX ``gt_pde_gd``."""

    dim = 3
    name = "Garzo & Dufty (1999)"


@BULK_REGISTRY.register("garzo-dufty-disks")
class GarzoDuftyDisksBulkViscosity(GarzoDuftyBulkViscosity):
    """Garzo & Dufty (1999) bulk viscosity of inelastic hard disks (2D)."""

    dim = 2
    name = "Garzo & Dufty (1999), disks"


@SHEAR_REGISTRY.register("garzo-dufty-msa")
class GarzoDuftyMsaSpheresShearViscosity(GarzoDuftySpheresShearViscosity):
    """Garzo & Dufty's shear viscosity of inelastic hard spheres (3D) in Garzo, Santos & Montanero's
    (2007) modified Sonine approximation."""

    sonine = "modified"
    name = "Garzo & Dufty, modified Sonine (Garzo, Santos & Montanero 2007)"


@SHEAR_REGISTRY.register("garzo-dufty-msa-disks")
class GarzoDuftyMsaDisksShearViscosity(GarzoDuftyDisksShearViscosity):
    """Garzo & Dufty's shear viscosity of inelastic hard disks (2D), modified Sonine approximation."""

    sonine = "modified"
    name = "Garzo & Dufty, modified Sonine (Garzo, Santos & Montanero 2007), disks"


@BULK_REGISTRY.register("garzo-dufty-msa")
class GarzoDuftyMsaSpheresBulkViscosity(GarzoDuftySpheresBulkViscosity):
    """Garzo & Dufty's bulk viscosity (3D) under the modified-Sonine name: the same law (module docstring)."""

    name = "Garzo & Dufty, modified Sonine (Garzo, Santos & Montanero 2007)"


@BULK_REGISTRY.register("garzo-dufty-msa-disks")
class GarzoDuftyMsaDisksBulkViscosity(GarzoDuftyDisksBulkViscosity):
    """Garzo & Dufty's bulk viscosity (2D) under the modified-Sonine name: the same law (module docstring)."""

    name = "Garzo & Dufty, modified Sonine (Garzo, Santos & Montanero 2007), disks"
