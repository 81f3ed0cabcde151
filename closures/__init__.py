"""Closures: the physics of inelastic, frictional collisions (no solver code).

Restitution (Eq. 1), Coulomb friction (Eqs. 11-12), radial distribution, dissipation
rates (Eqs. 17-27) and the models of Duan & Feng (classical KT, Model I, Model II) with
the literature effective-restitution fits. SI units throughout.
"""

from .dissipation import PREFACTORS, brackets
from .friction import CoulombFriction
from .models import (ChialvoSundaresan, ClassicalKT, JenkinsZhang, ModelI, ModelII,
                     YoonJenkins)
from .particles import PACKING, Particles
from .radial_distribution import radial_distribution
from .restitution import ConstantRestitution, VelocityDependentRestitution

__all__ = [
    "ConstantRestitution", "VelocityDependentRestitution", "CoulombFriction", "Particles",
    "PACKING", "radial_distribution", "brackets", "PREFACTORS",
    "ClassicalKT", "ModelI", "ModelII", "JenkinsZhang", "YoonJenkins", "ChialvoSundaresan",
]
