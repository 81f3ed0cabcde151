"""Pressure p = p_hat(phi) Theta of the level-3 (hydrodynamic) equations (docs/design.md section 4).

Laws (selected by name in :data:`REGISTRY`): ``lun`` (3D, Lun et al. 1984 as in MFIX's Lun
option without gas), ``enskog-disks`` (2D) and Garzo & Dufty's ``garzo-dufty`` (3D) and
``garzo-dufty-disks`` (2D; the default of closures.transport), all
    p = rho phi Theta (1 + 2^{D-2} (1+e) phi g0(phi))
in Pa (3D; rho the material density, kg/m^3) or N/m (2D; rho the mass per particle area, kg/m^2),
Theta [m^2/s^2] the translational temperature. The family also gives the isentropic sound
speed c = sqrt(sound_factor(phi) Theta) of the level-3 equations (:mod:`closures.pressure.base`).

Rough and frictional grains enter only through Model I's effective restitution e_eff used in
place of e (``from_model``; Model II uses Model I's): a documented approximation. The literature
alternative is the Chapman-Enskog theory of inelastic rough hard spheres (Kremer, Santos & Garzo,
Phys. Rev. E 90, 022205 (2014), arXiv:1405.6320), not implemented here.

Compiled code calls the generics :func:`pressure_hat` and :func:`sound_factor` with the
closure's ``kernel_args()``.
"""

from .base import REGISTRY, Pressure, pressure_hat, sound_factor
from .common import HIGH_THETA, ParticleClosure, RestitutionClosure, model_restitution
from .enskog import (EnskogPressure, EnskogPressureArgs, enskog_pressure_hat, enskog_sound_factor,
                     pressure_coefficient)
from .enskog_disks import EnskogDiskPressure
from .lun import LunPressure
from .garzo_dufty import GarzoDuftyDisksPressure, GarzoDuftySpheresPressure

__all__ = ["REGISTRY", "Pressure", "EnskogPressure", "LunPressure", "EnskogDiskPressure",
           "EnskogPressureArgs", "pressure_hat", "sound_factor", "enskog_pressure_hat",
           "enskog_sound_factor", "pressure_coefficient", "model_restitution", "HIGH_THETA",
           "ParticleClosure", "RestitutionClosure", "GarzoDuftySpheresPressure",
           "GarzoDuftyDisksPressure"]
