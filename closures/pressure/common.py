"""Machinery shared by the pressure and viscosity families (closures.pressure, closures.viscosity).

* :class:`ParticleClosure`: a closure of particles of one dimension with a radial distribution
  g0 (validation of the particles, of phi against the radial distribution's packing, numpy
  evaluation of a compiled per-point kernel over arrays).
* :class:`RestitutionClosure`: an Enskog-type closure at a normal restitution ``e`` in (0, 1],
  with :meth:`~RestitutionClosure.from_model` (the model's high-temperature e_eff and its g0)
  and :meth:`~RestitutionClosure.with_restitution`.

Rough and frictional grains enter every coefficient only through Model I's effective
restitution e_eff (1 - e_eff^2 = [1 - e^2]_M + (c_t/c_n) B_T(lam), closures.models), used in
place of e: a documented approximation (docs/design.md section 4). The literature alternative is the
Chapman-Enskog transport coefficients of inelastic rough hard spheres, functions of the normal
and tangential restitution and of the moment of inertia (Kremer, Santos & Garzo, Phys. Rev. E 90,
022205 (2014), arXiv:1405.6320; dilute gas), which this package does not implement.
"""

from __future__ import annotations

import numpy as np

from .._validate import scalar_in_range, temperature
from ..particles import Particles
from ..radial_distribution import as_radial, check_phi
from ..restitution.base import _apply

#: "High temperature" [m^2/s^2] at which a model's e_eff is taken when no Theta_T is given:
#: e(v) -> e0 for impact speeds far above Va, so the velocity-dependent part drops out.
HIGH_THETA = 1e100


#: ``on_array(array_kernel, phi, args)``: run a compiled loop ``array_kernel(flat_phi, args, out)``
#: over a generic on ``phi``; float for a scalar, an array of phi's shape otherwise. No checks.
on_array = _apply


def times_theta(hat, theta, power: float = 0.5):
    """``hat`` times theta**power (sqrt(theta) by default), theta [m^2/s^2] validated >= 0
    (broadcast; float for scalars): a coefficient from its Theta-free part."""
    th = temperature("theta", theta)
    out = np.asarray(hat) * (np.sqrt(th) if power == 0.5 else th ** power)
    return float(out) if np.ndim(out) == 0 else out


def model_restitution(model, theta_t=None) -> float:
    """The restitution that a model's transport coefficients use: its e_eff (dimensionless).

    ``theta_t`` [m^2/s^2] given: e_eff(theta_t); omitted: the high-temperature e_eff (for a
    constant e the only value). Classical KT: e; a fit (Jenkins-Zhang, ...): its e_eff;
    Model I: its e_eff (rotation absorbed, Gamma_R(lam) = 0); Model II: Model I's e_eff with
    the same particles, restitution, friction and g0, since these closures are not functions of
    Theta_R (the same choice as closures.conductivity.conductivity_for_model).
    """
    from ..models import ModelI, ModelII

    if isinstance(model, ModelII):
        model = ModelI(model.particles, model.restitution, model.friction, radial=model.radial)
    if theta_t is None:
        from ..conductivity.enskog import _require_plateau
        _require_plateau(model)
    th = HIGH_THETA if theta_t is None else float(temperature("theta_t", theta_t))
    return float(model.effective_restitution(th))


class ParticleClosure:
    """Base of a closure of particles (closures.Particles) of dimension ``dim`` (set by the
    subclass) with a radial distribution ``radial`` (None: the package default of the
    dimension, a registry name, or a closure object)."""

    registry_name = "closure"
    family = "closure"  #: the family's name in error messages (set by the family's base class)
    dim = 0
    name = "closure"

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

    def check_phi(self, phi) -> np.ndarray:
        """``phi`` validated: finite, in (0, packing of the radial distribution)."""
        return check_phi(phi, self.dim, self.radial.packing)

    def _checked(self, array_kernel, phi):
        return on_array(array_kernel, self.check_phi(phi), self.kernel_args())

    def __eq__(self, other):
        return type(self) is type(other) and self.kernel_args() == other.kernel_args()

    def __hash__(self):
        return hash((type(self), self.kernel_args()))


class RestitutionClosure(ParticleClosure):
    """A closure at normal restitution ``e`` in (0, 1] (Model I's e_eff for rough grains).

    A bad ``e`` is a ValueError naming the family, e.g. "e (restitution in the pressure) must
    lie in (0, 1]". Listed first among the bases of a law (before the family's base class).
    """

    def __init__(self, particles: Particles, e: float, radial=None):
        super().__init__(particles, radial)
        self.e = scalar_in_range(f"e (restitution in the {self.family})", e, 0.0, 1.0,
                                 lo_open=True, hi_open=False)

    def options(self) -> dict:
        """Constructor keywords besides (particles, e, radial) (kept by :meth:`with_restitution`)."""
        return {}

    @classmethod
    def from_model(cls, model, theta_t=None, **options):
        """The closure with a model's e_eff (:func:`model_restitution`) and the model's g0.

        ``theta_t`` [m^2/s^2] given: e_eff(theta_t); omitted: the high-temperature e_eff.
        Rough/frictional grains: Model I's e_eff inside the coefficients (module docstring).
        """
        return cls(model.particles, model_restitution(model, theta_t), model.radial, **options)

    def with_restitution(self, e: float):
        """The same closure with another e (e.g. a per-cell e_eff(Theta))."""
        return type(self)(self.particles, e, self.radial, **self.options())

    def __repr__(self):
        extra = "".join(f", {k}={v!r}" for k, v in self.options().items())
        return f"{type(self).__name__}({self.particles!r}, e={self.e:g}{extra})"
