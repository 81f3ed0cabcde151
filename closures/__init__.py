"""Closures: the physics of inelastic, frictional collisions (no solver code).

One folder per closure family, each law in its own file and selected by name
(:mod:`closures.registry`): restitution (Eq. 1), friction (Eqs. 11-12), radial distribution,
conductivity, walls; the dissipation brackets (Eqs. 17-27) and the models of Duan & Feng
(classical KT, Model I, Model II) with the literature effective-restitution fits; the kinetic
theory of single collisions in :mod:`closures.kinetic`. SI units throughout. Every compiled kernel
is cached in a folder keyed by the package's sources (:mod:`closures._compile`).
"""

from . import conductivity, walls
from . import pressure, viscosity  # transport closures of the level-3 equations (closures.transport)
from . import sonine_qs  # registers "model-ii-sonine-qs" in closures.models.REGISTRY
from .dissipation import PREFACTORS, brackets
from .friction import CoulombFriction
from .models import (ChialvoSundaresan, ClassicalKT, JenkinsZhang, ModelI, ModelII,
                     YoonJenkins)
from .particles import PACKING, Particles
from .radial_distribution import radial_distribution
from .registry import FAMILIES
from .restitution import ConstantRestitution, VelocityDependentRestitution

__all__ = [
    "ConstantRestitution", "VelocityDependentRestitution", "CoulombFriction", "Particles",
    "PACKING", "radial_distribution", "brackets", "PREFACTORS", "FAMILIES",
    "ClassicalKT", "ModelI", "ModelII", "JenkinsZhang", "YoonJenkins", "ChialvoSundaresan",
]
