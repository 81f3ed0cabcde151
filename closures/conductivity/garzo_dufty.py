"""Garzo & Dufty (1999) conductivity kappa and density-gradient coefficient mu (D = 2, 3).

    q = -kappa grad Theta - mu_phi grad phi,   kappa = kappa_hat(phi) sqrt(Theta),
    mu_phi = mu_hat(phi) Theta^{3/2}
(kappa [kg/(m s) 3D, kg/s 2D]; mu_phi [kg m/s^3 3D, kg/s^3 2D], Theta [m^2/s^2]). With
kappa0 = k0 sqrt(Theta) the dilute elastic conductivity (closures.conductivity.DILUTE_PREFACTOR):
kappa_hat = k0 kappa*(phi) and, from Garzo-Dufty's mu grad n = (Theta kappa0/n) mu* grad n with
n proportional to phi, mu_hat = k0 mu*(phi)/phi. kappa* and mu* are the first-Sonine results with
the cooling terms 2 zeta* and 3 zeta* and the HCS Sonine coefficient c* (closures.garzo_dufty,
which states the equations). kappa_hat has the family's Enskog product form, so it runs the
family's compiled kernel with Garzo-Dufty's numbers; mu_hat has its own record and kernel
(:func:`garzo_dufty_mu_hat`). mu vanishes at e = 1 and is positive for e < 1: a density
gradient drives heat down the gradient even at uniform Theta. The "-msa" names are the same laws
in Garzo, Santos & Montanero's modified Sonine approximation (class attribute
``sonine = "modified"``: nu_kappa* with the HCS-weight c* term, closures.garzo_dufty).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._compile import kernel
from ..errors import TheoryRangeError
from ..garzo_dufty import conductivity_coefficients, mu_coefficients
from ..radial_distribution import radial_dg0, radial_g0
from .base import REGISTRY, register_density_heat
from .enskog import EnskogConductivity, EnskogConductivityArgs


class GarzoDuftyMuArgs(NamedTuple):
    """Kernel record of mu_hat: k0 [kg/m^2 3D, kg/m 2D], the dimensionless (m, za, b2, s, ap, t, b1)
    of closures.garzo_dufty.mu_coefficients and g0's record."""

    k0: float
    m: float
    za: float
    b2: float
    s: float
    ap: float
    t: float
    b1: float
    radial: tuple


@kernel(inline="always")
def garzo_dufty_mu_hat(phi, args):
    """mu_hat = k0 mu*(phi)/phi [kg/m^2 3D, kg/m 2D] (closures.garzo_dufty.mu_coefficients); no checks."""
    g = radial_g0(phi, args.radial)
    dg = radial_dg0(phi, args.radial)
    pg = phi * g
    bracket = (args.za * (1.0 + phi * dg / g) * (1.0 + args.b2 * pg)
               + args.s * (1.0 + args.ap * (2.0 * pg + phi * phi * dg))
               - args.t * pg * (1.0 + 0.5 * phi * dg / g))
    return args.k0 * args.m * bracket * (1.0 + args.b1 * pg) / (g * phi)


register_density_heat(GarzoDuftyMuArgs, garzo_dufty_mu_hat)


@kernel
def _mu_on_array(phi, args, out):
    for i in range(phi.size):
        out[i] = garzo_dufty_mu_hat(phi[i], args)


_SONINE_LABEL = {"standard": "first-Sonine", "modified": "modified-Sonine"}


def positive_on_packing(values, what, closure):
    """Refuse a restitution at which a (first- or modified-Sonine, ``closure.sonine``) coefficient
    turns <= 0 below packing."""
    if np.any(~(values > 0.0)):
        raise TheoryRangeError(f"{type(closure).__name__}: {what} <= 0 below packing at e = {closure.e:g} "
                         f"(the {_SONINE_LABEL[closure.sonine]} Garzo-Dufty coefficients fail for "
                         "this inelasticity)")


def packing_grid(radial):
    """phi in (0, packing), denser towards packing, for the constructors' sign checks."""
    return radial.packing * np.concatenate((np.linspace(0.0, 1.0, 200)[1:-1],
                                            1.0 - np.geomspace(1e-12, 1e-2, 200)))


class GarzoDuftyConductivity(EnskogConductivity):
    """kappa = kappa_hat(phi) sqrt(Theta) and mu_phi = mu_hat(phi) Theta^{3/2} of Garzo & Dufty
    (1999) at restitution ``e`` in the Sonine approximation ``sonine`` (closures.garzo_dufty.SONINE;
    module docstring). A restitution at which kappa or mu is not positive somewhere below packing
    (very inelastic grains) is refused."""

    sonine = "standard"

    def __init__(self, particles, e: float, radial=None):
        super().__init__(particles, e, radial)  # validates e; k0, the radial distribution
        self._coef = conductivity_coefficients(self.dim, self.e, self.sonine)
        self._args = EnskogConductivityArgs(self.k0, *self._coef, self.radial.kernel_args())
        self._mu_args = GarzoDuftyMuArgs(self.k0, *mu_coefficients(self.dim, self.e, self.sonine),
                                         self.radial.kernel_args())
        grid = packing_grid(self.radial)
        positive_on_packing(self.kappa_hat_unchecked(grid), "kappa", self)
        if self.e < 1.0:
            positive_on_packing(self._mu_unchecked(grid), "mu", self)

    def mu_kernel_args(self) -> GarzoDuftyMuArgs:
        """The record of :func:`garzo_dufty_mu_hat`."""
        return self._mu_args

    def density_heat_args(self) -> GarzoDuftyMuArgs:
        """The record of closures.conductivity.density_heat_hat: this family's mu_hat."""
        return self._mu_args

    def _mu_unchecked(self, phi):
        arr = np.asarray(phi, dtype=float)
        flat = np.ascontiguousarray(arr).ravel()
        out = np.empty_like(flat)
        _mu_on_array(flat, self._mu_args, out)
        return float(out[0]) if arr.ndim == 0 else out.reshape(arr.shape)

    def mu_hat(self, phi):
        """mu_phi / Theta^{3/2} [kg/m^2 3D, kg/m 2D] at ``phi`` (checked, vectorised): the heat
        flux of a volume-fraction gradient is -mu_hat Theta^{3/2} grad phi."""
        from ..radial_distribution import check_phi
        return self._mu_unchecked(check_phi(phi, self.dim, self.radial.packing))

    def mu(self, phi, theta):
        """mu_phi [kg m/s^3 3D, kg/s^3 2D] at ``phi`` and Theta [m^2/s^2] (broadcast)."""
        from .._validate import temperature
        out = np.asarray(self.mu_hat(phi)) * np.asarray(temperature("theta", theta)) ** 1.5
        return float(out) if np.ndim(out) == 0 else out

    def zeta_u(self, phi):
        """Garzo-Dufty's first-order cooling rate coefficient zeta_U (dimensionless; the cooling rate
        is zeta^(0) + zeta_U div u) at ``phi`` (checked, vectorised), with this closure's e, dimension
        and g0 (closures.garzo_dufty_cooling). First Sonine only: the modified Sonine variant refuses."""
        from ..garzo_dufty_cooling import zeta_u
        from ..radial_distribution import check_phi
        if self.sonine != "standard":
            raise ValueError(f"{type(self).__name__}: zeta_U is implemented for the first Sonine "
                             f"approximation only (sonine='standard'), not sonine={self.sonine!r}")
        phi = check_phi(phi, self.dim, self.radial.packing)
        return zeta_u(self.dim, self.e, phi, self.radial.g0_unchecked(phi))

    def mu_number_density(self, phi, theta):
        """Garzo-Dufty's mu of q = -kappa grad Theta - mu grad n [kg m^2/s^3 3D, kg m/s^3 2D]:
        mu_phi times the particle volume (area) v_p, since n = phi/v_p."""
        p = self.particles
        v_p = np.pi * p.diameter ** 3 / 6.0 if self.dim == 3 else np.pi * p.diameter ** 2 / 4.0
        return self.mu(phi, theta) * v_p


@REGISTRY.register("garzo-dufty")
class GarzoDuftySpheresConductivity(GarzoDuftyConductivity):
    """Garzo & Dufty (1999) conductivity of inelastic hard spheres (3D): MFIX ``gt_pde_gd`` without gas
    (its mu with the logarithmic density derivatives, closures.garzo_dufty)."""

    dim = 3
    name = "Garzo & Dufty (1999)"


@REGISTRY.register("garzo-dufty-disks")
class GarzoDuftyDisksConductivity(GarzoDuftyConductivity):
    """Garzo & Dufty (1999) conductivity of inelastic hard disks (2D): the D = 2 form (closures.garzo_dufty)."""

    dim = 2
    name = "Garzo & Dufty (1999), disks"


@REGISTRY.register("garzo-dufty-msa")
class GarzoDuftyMsaSpheresConductivity(GarzoDuftySpheresConductivity):
    """Garzo & Dufty's kappa and mu of inelastic hard spheres (3D) in Garzo, Santos & Montanero's
    (2007) modified Sonine approximation."""

    sonine = "modified"
    name = "Garzo & Dufty, modified Sonine (Garzo, Santos & Montanero 2007)"


@REGISTRY.register("garzo-dufty-msa-disks")
class GarzoDuftyMsaDisksConductivity(GarzoDuftyDisksConductivity):
    """Garzo & Dufty's kappa and mu of inelastic hard disks (2D), modified Sonine approximation."""

    sonine = "modified"
    name = "Garzo & Dufty, modified Sonine (Garzo, Santos & Montanero 2007), disks"
