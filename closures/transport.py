"""The transport closures of the level-3 (hydrodynamic) equations, chosen per model (docs/design.md section 4).

    p = p_hat(phi) Theta,  eta = eta_hat(phi) sqrt(Theta),  zeta_b = zeta_hat(phi) sqrt(Theta),
    kappa = kappa_hat(phi) sqrt(Theta),  c^2 = sound_factor(phi) Theta,
    q = -kappa grad Theta - mu_hat(phi) Theta^{3/2} grad phi
(Pa, Pa s, Pa s, kg/(m s), m^2/s^2 in 3D; N/m, kg/s, kg/s, kg/s in 2D; Theta [m^2/s^2]; mu_hat,
the conductivity's density-gradient heat flux, is Garzo-Dufty's mu and zero for the other
families: :func:`transport_density_heat`).
:func:`transport_for_model` returns the four closures of a model as a :class:`Transport`;
``transport.kernel_args()`` is the compiled record :class:`TransportArgs` and
:func:`transport_hats` evaluates all five Theta-free factors at one phi in compiled code (one
call per cell per stage of a solver). Defaults by dimension: Lun et al. (1984) in 3D (as in
MFIX's Lun option without gas), Enskog disks in 2D (closures.pressure, closures.viscosity,
closures.conductivity).

Restitution: every coefficient is evaluated at the model's high-temperature e_eff: e for the
classical theory, a fit's e_eff, Model I's e_eff for rough/frictional grains (rotation absorbed
with Gamma_R(lam) = 0), and Model I's e_eff for Model II. Rough and frictional particles thus
enter the transport coefficients only through Model I's e_eff: a documented approximation.
The literature alternative is the Chapman-Enskog theory of inelastic rough hard spheres, whose
coefficients depend on the tangential restitution and the moment of inertia themselves (Kremer,
Santos & Garzo, Phys. Rev. E 90, 022205 (2014), arXiv:1405.6320; dilute gas); it is not
implemented here.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import conductivity as _conductivity
from . import pressure as _pressure
from . import viscosity as _viscosity
from ._compile import kernel
from .conductivity import NoDensityHeatArgs, conductivity_hat, density_heat_hat, density_heat_present
from .pressure import pressure_hat, sound_factor
from .radial_distribution import check_phi
from .viscosity import bulk_viscosity_hat, shear_viscosity_hat


class TransportArgs(NamedTuple):
    """Compiled record of a :class:`Transport`: the four closures' own records and the
    conductivity's density-gradient heat flux record."""

    pressure: tuple
    shear: tuple
    bulk: tuple
    conductivity: tuple
    density_heat: tuple


@kernel(inline="always")
def transport_density_heat(phi, args):
    """(present, mu_hat): whether the conductivity has a density-gradient heat flux (a compile-time
    constant of the record's type) and its mu_hat [kg/m^2 3D, kg/m 2D] at ``phi``, so that
    q = -kappa grad Theta - mu_hat Theta^{3/2} grad phi. No input checks."""
    return density_heat_present(phi, args.density_heat), density_heat_hat(phi, args.density_heat)


@kernel(inline="always")
def transport_hats(phi, args):
    """(p_hat, c2_factor, eta_hat, zeta_hat, kappa_hat) at solid (area) fraction ``phi``.

    p = p_hat Theta, c^2 = c2_factor Theta, eta = eta_hat sqrt(Theta), zeta_b = zeta_hat
    sqrt(Theta), kappa = kappa_hat sqrt(Theta) (module docstring for the units). ``args``:
    :meth:`Transport.kernel_args`. No input checks (phi in (0, packing) is the caller's).
    """
    return (pressure_hat(phi, args.pressure), sound_factor(phi, args.pressure),
            shear_viscosity_hat(phi, args.shear), bulk_viscosity_hat(phi, args.bulk),
            conductivity_hat(phi, args.conductivity))


@kernel
def _hats_on_array(phi, args, out):
    for i in range(phi.size):
        out[0, i], out[1, i], out[2, i], out[3, i], out[4, i] = transport_hats(phi[i], args)


class Transport(NamedTuple):
    """The transport closures of one model: pressure (closures.pressure), shear and bulk
    viscosity (closures.viscosity), conductivity (closures.conductivity)."""

    pressure: object
    shear_viscosity: object
    bulk_viscosity: object
    conductivity: object

    @property
    def particles(self):
        return self.pressure.particles

    @property
    def dim(self) -> int:
        return self.pressure.dim

    @property
    def packing(self) -> float:
        """The smallest packing fraction of the four closures' radial distributions (phi < packing)."""
        return min(c.radial.packing for c in self)

    def kernel_args(self) -> TransportArgs:
        """The compiled record of :func:`transport_hats`."""
        return TransportArgs(self.pressure.kernel_args(), self.shear_viscosity.kernel_args(),
                             self.bulk_viscosity.kernel_args(), self.conductivity.kernel_args(),
                             self.conductivity.density_heat_args())

    @property
    def has_density_heat(self) -> bool:
        """Whether the conductivity has a density-gradient heat flux (Garzo-Dufty's mu)."""
        return not isinstance(self.conductivity.density_heat_args(), NoDensityHeatArgs)

    def hats(self, phi):
        """(p_hat, c2_factor, eta_hat, zeta_hat, kappa_hat) at ``phi`` (checked), each of phi's shape,
        from the compiled :func:`transport_hats` (units: module docstring)."""
        arr = check_phi(phi, self.dim, self.packing)
        flat = np.ascontiguousarray(arr).ravel()
        out = np.empty((5, flat.size))
        _hats_on_array(flat, self.kernel_args(), out)
        return tuple(float(r[0]) if arr.ndim == 0 else r.reshape(arr.shape) for r in out)


_FAMILIES = {  # argument -> (registry, default names by dim)
    "pressure": (_pressure.REGISTRY, _pressure.DEFAULT),
    "shear": (_viscosity.SHEAR_REGISTRY, _viscosity.DEFAULT),
    "bulk": (_viscosity.BULK_REGISTRY, _viscosity.DEFAULT),
}


def _closure(argument, choice, model, theta_t=None):
    """A closure from None (the default of the dimension), a registry name or a closure object."""
    dim = model.particles.dim
    if argument == "conductivity":
        registry = _conductivity.REGISTRY
        if choice is None or isinstance(choice, str):
            return _conductivity.conductivity_for_model(model, choice, theta_t=theta_t)
    else:
        registry, default = _FAMILIES[argument]
        if choice is None or isinstance(choice, str):
            cls = registry.get(default[dim] if choice is None else choice)
            if cls.dim != dim:
                raise ValueError(f"{registry.family} closure {choice!r} is for dim={cls.dim}, the "
                                 f"model's particles have dim={dim}")
            return cls.from_model(model, theta_t)
    if not hasattr(choice, "kernel_args") or getattr(choice, "dim", None) is None:
        raise TypeError(f"{argument} must be a name ({', '.join(registry.names())}), None or a "
                        f"{registry.family} closure object, got {choice!r}")
    if choice.dim != dim:
        raise ValueError(f"{argument} closure {choice!r} is for dim={choice.dim}, the model's "
                         f"particles have dim={dim}")
    return choice


#: Transport sets selectable by one name: theory -> the four families' names by dimension.
THEORIES = {
    "lun": {3: "lun", 2: "enskog-disks"},  # the default: Lun et al. (1984), its D = 2 form for disks
    "garzo-dufty": {3: "garzo-dufty", 2: "garzo-dufty-disks"},  # Garzo & Dufty (1999), closures.garzo_dufty
    "garzo-dufty-msa": {3: "garzo-dufty-msa", 2: "garzo-dufty-msa-disks"},  # its modified Sonine approximation (Garzo, Santos & Montanero 2007)
}


def transport_for_model(model, conductivity=None, pressure=None, shear=None, bulk=None, *,
                        theta_t=None, theory=None) -> Transport:
    """The transport closures of ``model`` (a closures.models model) as a :class:`Transport`.

    Each argument is None (the default of the dimension: ``lun`` in 3D, ``enskog-disks`` in 2D),
    a registry name of its family (pressure: closures.pressure.REGISTRY; shear/bulk:
    closures.viscosity.SHEAR_REGISTRY/BULK_REGISTRY; conductivity: closures.conductivity.REGISTRY),
    or a closure object of the model's dimension. Named closures take the model's high-temperature
    e_eff and radial distribution (Model I's e_eff for rough/frictional grains and for Model II:
    module docstring). An unknown name is a ValueError listing the valid names. ``theta_t``
    [m^2/s^2]: take the named closures' e_eff at that temperature instead (required for a
    restitution law without a high-speed plateau, such as e(v) -> 0 at high speed).
    ``theory`` (a key of :data:`THEORIES`, e.g. "garzo-dufty"): the defaults of the four
    arguments left None are that theory's closures of the model's dimension instead.
    """
    if theory is not None:
        if theory not in THEORIES:
            raise ValueError(f"theory must be one of {', '.join(sorted(THEORIES))}, got {theory!r}")
        name = THEORIES[theory][model.particles.dim]
        conductivity, pressure, shear, bulk = (name if c is None else c
                                               for c in (conductivity, pressure, shear, bulk))
    return Transport(_closure("pressure", pressure, model, theta_t), _closure("shear", shear, model, theta_t),
                     _closure("bulk", bulk, model, theta_t), _closure("conductivity", conductivity, model, theta_t))
