"""Which conductivity a model's temperature is conducted with (by name, or the default theory's)."""

from __future__ import annotations

from ..particles import Particles
from ..theories import DEFAULT_THEORY, THEORIES, of_theory
from .base import REGISTRY


def default_conductivity_name(dim: int) -> str:
    """The default theory's conductivity (closures.theories) for ``dim``-dimensional particles."""
    return THEORIES[DEFAULT_THEORY][dim]


def conductivity_for(particles: Particles, e: float, radial=None):
    """The default theory's conductivity (Garzo-Dufty, or Lun / Enskog disks where its first Sonine
    fails: closures.theories) of ``particles`` at restitution ``e``."""
    if not isinstance(particles, Particles):
        raise TypeError("particles must be a closures.Particles")
    return of_theory(lambda th: REGISTRY.create(THEORIES[th][particles.dim], particles, e, radial),
                     what="conductivity")


def conductivity_for_model(model, name: str | None = None, theta_t=None, theory=None):
    """The conductivity closure a model's translational temperature is conducted with.

    ``name`` (a registry name; default: that of ``theory``, None for the default theory with its
    fallback, closures.theories) with the model's high-temperature e_eff (at ``theta_t`` [m^2/s^2]
    if given) and radial distribution: e for the classical theory, the fit's e_eff for a fit,
    Model I's e_eff for Model I, and for Model II the e_eff at Model I's lam (Gamma_R = 0), since
    its conductivity is not a function of Theta_R in this closure.
    """
    from ..models import ModelI, ModelII

    if isinstance(model, ModelII):
        model = ModelI(model.particles, model.restitution, model.friction, radial=model.radial)
    if name is None:
        return of_theory(lambda th: conductivity_for_model(model, THEORIES[th][model.particles.dim], theta_t),
                         theory, what="conductivity")
    cls = REGISTRY.get(name)
    if cls.dim != model.particles.dim:
        raise ValueError(f"conductivity {name!r} is for dim={cls.dim}, the model's particles have "
                         f"dim={model.particles.dim}")
    return cls.from_model(model, theta_t)
