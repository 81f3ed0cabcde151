"""Shear viscosity eta and bulk viscosity zeta_b of the level-3 equations (docs/design.md section 4).

    tau = eta (grad u + grad u^T - (2/N) div u I) + zeta_b div u I,
    eta = eta_hat(phi) sqrt(Theta),   zeta_b = zeta_hat(phi) sqrt(Theta)
in Pa s (3D) or kg/s (2D), Theta [m^2/s^2]. Two families, each selected by name:
:data:`SHEAR_REGISTRY` ("shear viscosity": ``garzo-dufty``, ``garzo-dufty-disks``, ``lun``,
``lun-mfix``, ``enskog-disks``) and :data:`BULK_REGISTRY` ("bulk viscosity": the same without
``lun-mfix``). Garzo & Dufty (1999) in 3D and 2D (closures.viscosity.garzo_dufty; the default of
closures.transport); Lun et al. (1984) as in MFIX's Lun option without gas (``lun`` with the
original theory's alpha = 1, ``lun-mfix`` with MFIX's compiled-in alpha = 1.6) and its 2D form,
Enskog disks. Formulas and their verification: :mod:`closures.viscosity.enskog`.

Rough and frictional grains enter only through Model I's effective restitution e_eff used in
place of e (``from_model``; Model II uses Model I's): a documented approximation. The literature
alternative is the Chapman-Enskog theory of inelastic rough hard spheres (Kremer, Santos & Garzo,
Phys. Rev. E 90, 022205 (2014), arXiv:1405.6320), not implemented here.
"""

from .base import (BULK_REGISTRY, SHEAR_REGISTRY, BulkViscosity, ShearViscosity,
                   bulk_viscosity_hat, shear_viscosity_hat)
from .enskog import (DILUTE_VISCOSITY, EnskogBulkViscosity, EnskogBulkViscosityArgs,
                     EnskogShearViscosity, EnskogShearViscosityArgs, enskog_bulk_viscosity_hat,
                     enskog_shear_viscosity_hat, viscosity_coefficients)
from .enskog_disks import EnskogDiskBulkViscosity, EnskogDiskShearViscosity
from .lun import MFIX_ALPHA, LunBulkViscosity, LunMfixShearViscosity, LunShearViscosity
from .garzo_dufty import (GarzoDuftyDisksBulkViscosity, GarzoDuftyDisksShearViscosity,
                          GarzoDuftySpheresBulkViscosity, GarzoDuftySpheresShearViscosity)

__all__ = ["SHEAR_REGISTRY", "BULK_REGISTRY", "ShearViscosity", "BulkViscosity",
           "shear_viscosity_hat", "bulk_viscosity_hat", "DILUTE_VISCOSITY", "viscosity_coefficients",
           "EnskogShearViscosity", "EnskogBulkViscosity", "EnskogShearViscosityArgs",
           "EnskogBulkViscosityArgs", "enskog_shear_viscosity_hat", "enskog_bulk_viscosity_hat",
           "LunShearViscosity", "LunMfixShearViscosity", "LunBulkViscosity", "MFIX_ALPHA",
           "EnskogDiskShearViscosity", "EnskogDiskBulkViscosity", "GarzoDuftySpheresShearViscosity",
           "GarzoDuftyDisksShearViscosity", "GarzoDuftySpheresBulkViscosity", "GarzoDuftyDisksBulkViscosity"]
