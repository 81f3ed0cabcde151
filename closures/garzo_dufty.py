"""Dimensionless coefficients of Garzo & Dufty (1999): Enskog transport of inelastic hard spheres/disks.

V. Garzo and J. W. Dufty, Phys. Rev. E 59, 5895 (1999), first Sonine approximation around the
homogeneous cooling state (HCS), D = 2, 3 dimensions, constant restitution e (their alpha), contact
value chi = g0(phi), phi the solid (area) fraction. Reduced by eta0 = eta0_hat sqrt(Theta) (the
dilute elastic viscosity, closures.viscosity.DILUTE_VISCOSITY) and
kappa0 = D (D+2)/(2 (D-1)) eta0 (closures.conductivity.DILUTE_PREFACTOR):

    c*    = 32 (1-e)(1-2e^2) / (9 + 24 D - e (41 - 8 D) + 30 (1-e) e^2)   (HCS: c* = 2 a2, van Noije & Ernst)
    zeta* = ((D+2)/(4D)) chi (1 - e^2)(1 + 3 c*/32)                      (HCS cooling rate / nu0)
    p*    = 1 + 2^{D-2} (1+e) phi chi
    nu_eta*   = (3/(4D)) chi (1 - e + 2D/3)(1+e)(1 - c*/64)
    eta_k*    = [1 - 2^{D-2}/(D+2) (1+e)(1-3e) phi chi] / (nu_eta* - zeta*/2)
    gamma*    = 2^{2D+1}/(pi (D+2)) phi^2 chi (1+e)(1 - c*/32)            (bulk viscosity / eta0)
    eta*      = eta_k* [1 + 2^{D-1}/(D+2) phi chi (1+e)] + (D/(D+2)) gamma*
    nu_kappa* = ((1+e)/D) chi [(D-1)/2 + (3/16)(D+8)(1-e) + (4 + 5D - 3 (4-D) e) c*/1024]
    kappa_k*  = ((D-1)/D) [1 + (1/2)(1 + p*) c* + 3 2^{D-3}/(D+2) phi chi (1+e)^2
                 (2e - 1 + ((1+e)/2 - 5/(3 (1+e))) c*)] / (nu_kappa* - 2 zeta*)
    kappa*    = kappa_k* [1 + 3 2^{D-2}/(D+2) phi chi (1+e)] + 2^{2D+1} (D-1)/((D+2)^2 pi) phi^2 chi (1+e)(1 + 7 c*/32)
    mu_k*     = 2 [(1 + phi dln(chi)/dphi) zeta* kappa_k* + ((D-1)/D) { (c*/2) d(phi p*)/dphi
                 - 3 2^{D-2}/(D+2) phi chi (1 + (phi/2) dln(chi)/dphi)(1+e)(e (1-e) + (4/3 + e (1-e)) c*/4) }]
                 / (2 nu_kappa* - 3 zeta*)
    mu*       = mu_k* [1 + 3 2^{D-2}/(D+2) phi chi (1+e)]

with the heat flux q = -kappa grad Theta - mu grad n, kappa = kappa0 kappa*, mu = (Theta kappa0/n) mu*
(n the number density; Theta = T/m). At D = 3 every line is MFIX's ``gt_pde_gd`` (model/calc_mu_s.f,
KT_TYPE = GD_99) except the density derivatives of mu_k*, where MFIX has 1 + phi dchi/dphi and
1 + (phi/2) dchi/dphi (without dividing by chi): the logarithmic derivative is the n-derivative of
n chi in the Chapman-Enskog equation of the density-gradient mode (zeta ~ n chi, and the
collisional transfer ~ n^2 chi), and it is what MFIX's later ``gt_pde_gtsh`` (Garzo, Tenneti,
Subramaniam & Hrenya 2012) uses. tests/test_garzo_dufty.py holds the 3D numbers to MFIX's
formulas transcribed there. The D-dimensional c* terms of kappa_k* and mu_k* are the D = 3 ones
written with the D-dependent prefactors of the c*-free terms (the D = 2 text was not available
here; at c* = 0 the D = 2 coefficients are the ones the package verifies by quadrature,
closures.conductivity). Limits (tested): e = 1 gives the elastic Enskog values of the package's
Lun/Enskog closures; phi -> 0 the dilute Brey-Dufty-Kim-Santos (1998) values
eta* = 1/(nu_eta* - zeta*/2), kappa* = ((D-1)/D)(1 + c*)/(nu_kappa* - 2 zeta*),
mu* = 2 zeta* (kappa* + (D-1) c*/(2 D zeta*))/(2 nu_kappa* - 3 zeta*) (chi = 1).
"""

from __future__ import annotations

import math
from typing import NamedTuple


class GarzoDuftyNumbers(NamedTuple):
    """The phi-free numbers of the module formulas at (D, e), with chi factored out:
    nu_eta* = chi n_eta, zeta* = chi z, nu_kappa* = chi n_kappa (all dimensionless)."""

    c_star: float
    z: float
    n_eta: float
    n_kappa: float


def hcs_sonine_coefficient(dim: int, e: float) -> float:
    """c* = 2 a2 of the homogeneous cooling state (module docstring), dimensionless."""
    d = float(dim)
    return 32.0 * (1.0 - e) * (1.0 - 2.0 * e * e) / (9.0 + 24.0 * d - e * (41.0 - 8.0 * d)
                                                     + 30.0 * (1.0 - e) * e * e)


def numbers(dim: int, e: float) -> GarzoDuftyNumbers:
    """:class:`GarzoDuftyNumbers` at ``dim`` (2 or 3) and restitution ``e`` in (0, 1]."""
    d = float(dim)
    cs = hcs_sonine_coefficient(dim, e)
    z = (d + 2.0) / (4.0 * d) * (1.0 - e * e) * (1.0 + 3.0 * cs / 32.0)
    n_eta = 3.0 / (4.0 * d) * (1.0 - e + 2.0 * d / 3.0) * (1.0 + e) * (1.0 - cs / 64.0)
    n_kappa = (1.0 + e) / d * ((d - 1.0) / 2.0 + 3.0 * (d + 8.0) * (1.0 - e) / 16.0
                               + (4.0 + 5.0 * d - 3.0 * (4.0 - d) * e) * cs / 1024.0)
    return GarzoDuftyNumbers(cs, z, n_eta, n_kappa)


def viscosity_coefficients(dim: int, e: float) -> tuple[float, float, float, float, float]:
    """(A, b1, b2, c, c_b) with eta* = (A/chi)(1 + b1 phi chi)(1 + b2 phi chi) + c phi^2 chi and
    gamma* = c_b phi^2 chi (the package's Enskog product form, closures.viscosity.enskog)."""
    d = float(dim)
    g = numbers(dim, e)
    a = 1.0 / (g.n_eta - 0.5 * g.z)
    b1 = 2.0 ** (d - 1.0) * (1.0 + e) / (d + 2.0)
    b2 = -(2.0 ** (d - 2.0)) * (1.0 + e) * (1.0 - 3.0 * e) / (d + 2.0)
    c_b = 2.0 ** (2.0 * d + 1.0) * (1.0 + e) / (math.pi * (d + 2.0)) * (1.0 - g.c_star / 32.0)
    return a, b1, b2, d * c_b / (d + 2.0), c_b


def conductivity_coefficients(dim: int, e: float) -> tuple[float, float, float, float]:
    """(A, b1, b2, c) with kappa* = (A/chi)(1 + b1 phi chi)(1 + b2 phi chi) + c phi^2 chi
    (closures.conductivity.enskog's product form): kappa_k* = (A/chi)(1 + b2 phi chi) with
    A = ((D-1)/D)(1 + c*)/(n_kappa - 2 z) (module docstring), dimensionless."""
    d = float(dim)
    g = numbers(dim, e)
    cs = g.c_star
    a = (d - 1.0) / d * (1.0 + cs) / (g.n_kappa - 2.0 * g.z)
    u1 = (2.0 ** (d - 3.0) * (1.0 + e) * cs
          + 3.0 * 2.0 ** (d - 3.0) / (d + 2.0) * (1.0 + e) ** 2
          * (2.0 * e - 1.0 + (0.5 * (1.0 + e) - 5.0 / (3.0 * (1.0 + e))) * cs))
    b1 = 3.0 * 2.0 ** (d - 2.0) * (1.0 + e) / (d + 2.0)
    c = (2.0 ** (2.0 * d + 1.0) * (d - 1.0) / ((d + 2.0) ** 2 * math.pi) * (1.0 + e)
         * (1.0 + 7.0 * cs / 32.0))
    return a, b1, u1 / (1.0 + cs), c


def mu_coefficients(dim: int, e: float) -> tuple[float, ...]:
    """(m, za, b2, s, ap, t, b1): mu* = m [za (1 + phi chi'/chi)(1 + b2 phi chi)
    + s (1 + ap (2 phi chi + phi^2 chi')) - t phi chi (1 + phi chi'/(2 chi))] (1 + b1 phi chi)/chi,
    the module's mu* with kappa_k* = (A/chi)(1 + b2 phi chi) of :func:`conductivity_coefficients`."""
    d = float(dim)
    g = numbers(dim, e)
    a, b1, b2, _ = conductivity_coefficients(dim, e)
    m = 2.0 / (2.0 * g.n_kappa - 3.0 * g.z)
    s = (d - 1.0) / (2.0 * d) * g.c_star
    ap = 2.0 ** (d - 2.0) * (1.0 + e)
    t = ((d - 1.0) / d * 3.0 * 2.0 ** (d - 2.0) / (d + 2.0) * (1.0 + e)
         * (e * (1.0 - e) + (4.0 / 3.0 + e * (1.0 - e)) * g.c_star / 4.0))
    return m, g.z * a, b2, s, ap, t, b1
