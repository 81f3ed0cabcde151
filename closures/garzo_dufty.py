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
closures.conductivity; the c* terms of nu_eta* and nu_kappa* are verified at D = 2 by quadrature
in tests/test_garzo_dufty_msa.py, those of the kappa_k* and mu_k* sources are not). Limits (tested): e = 1 gives the elastic Enskog values of the package's
Lun/Enskog closures; phi -> 0 the dilute Brey-Dufty-Kim-Santos (1998) values
eta* = 1/(nu_eta* - zeta*/2), kappa* = ((D-1)/D)(1 + c*)/(nu_kappa* - 2 zeta*),
mu* = 2 zeta* (kappa* + (D-1) c*/(2 D zeta*))/(2 nu_kappa* - 3 zeta*) (chi = 1).

Modified Sonine approximation (``sonine="modified"``; Garzo, Santos & Montanero, Physica A 376,
94 (2007), arXiv:cond-mat/0604079): the trial functions of the Chapman-Enskog solution are the
HCS distribution f_M (1 + a2 S2) times the Sonine polynomials instead of the Maxwellian f_M times
them (the heat-flux polynomial taken orthogonal to V under that weight, as the solubility
condition requires). The structure above is unchanged; only the c* terms of the two kinetic
collision frequencies change, to first order in c*:

    nu_eta*   = (3/(4D)) chi (1 - e + 2D/3)(1+e)(1 + 7 c*/32)
    nu_kappa* = ((1+e)/D) chi [(D-1)/2 + (3/16)(D+8)(1-e) + (296 + 217 D - 3 (160 + 11 D) e) c*/512]

(zeta*, c*, the sources and the collisional-transfer parts are the first-Sonine ones; mu* keeps
nu_kappa* as its collision frequency). These two lines are derived here, since only the paper's
abstract could be read: tests/test_garzo_dufty_msa.py evaluates the projected collision integrals
of inelastic hard spheres/disks with both weights by quadrature from the collision rule, and
recovers the standard lines' c* terms (of nu_eta* and nu_kappa*) at D = 2 and 3 too. The dense
(Enskog) form keeps every other part of Garzo-Dufty (sources, collisional transfer): the paper's
abstract announces an Enskog extension, and that it changes only these two frequencies is this
module's assumption (the kinetic collision operator of the Enskog equation is chi times the
Boltzmann one; the sources do not depend on the trial weight).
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


#: The Sonine approximations of :func:`numbers`: the Maxwellian weight (Garzo & Dufty 1999) or
#: the HCS weight (Garzo, Santos & Montanero 2007), module docstring.
SONINE = ("standard", "modified")


def numbers(dim: int, e: float, sonine: str = "standard") -> GarzoDuftyNumbers:
    """:class:`GarzoDuftyNumbers` at ``dim`` (2 or 3), restitution ``e`` in (0, 1] and ``sonine``
    (:data:`SONINE`: the first Sonine or the modified Sonine approximation, module docstring)."""
    if sonine not in SONINE:
        raise ValueError(f"sonine must be one of {', '.join(SONINE)}, got {sonine!r}")
    d = float(dim)
    cs = hcs_sonine_coefficient(dim, e)
    z = (d + 2.0) / (4.0 * d) * (1.0 - e * e) * (1.0 + 3.0 * cs / 32.0)
    if sonine == "standard":
        eta_cs = -cs / 64.0
        kappa_cs = (4.0 + 5.0 * d - 3.0 * (4.0 - d) * e) * cs / 1024.0
    else:
        eta_cs = 7.0 * cs / 32.0
        kappa_cs = (296.0 + 217.0 * d - 3.0 * (160.0 + 11.0 * d) * e) * cs / 512.0
    n_eta = 3.0 / (4.0 * d) * (1.0 - e + 2.0 * d / 3.0) * (1.0 + e) * (1.0 + eta_cs)
    n_kappa = (1.0 + e) / d * ((d - 1.0) / 2.0 + 3.0 * (d + 8.0) * (1.0 - e) / 16.0 + kappa_cs)
    return GarzoDuftyNumbers(cs, z, n_eta, n_kappa)


def viscosity_coefficients(dim: int, e: float, sonine: str = "standard") -> tuple[float, float, float, float, float]:
    """(A, b1, b2, c, c_b) with eta* = (A/chi)(1 + b1 phi chi)(1 + b2 phi chi) + c phi^2 chi and
    gamma* = c_b phi^2 chi (the package's Enskog product form, closures.viscosity.enskog), in the
    Sonine approximation ``sonine`` (:data:`SONINE`)."""
    d = float(dim)
    g = numbers(dim, e, sonine)
    a = 1.0 / (g.n_eta - 0.5 * g.z)
    b1 = 2.0 ** (d - 1.0) * (1.0 + e) / (d + 2.0)
    b2 = -(2.0 ** (d - 2.0)) * (1.0 + e) * (1.0 - 3.0 * e) / (d + 2.0)
    c_b = 2.0 ** (2.0 * d + 1.0) * (1.0 + e) / (math.pi * (d + 2.0)) * (1.0 - g.c_star / 32.0)
    return a, b1, b2, d * c_b / (d + 2.0), c_b


def conductivity_coefficients(dim: int, e: float, sonine: str = "standard") -> tuple[float, float, float, float]:
    """(A, b1, b2, c) with kappa* = (A/chi)(1 + b1 phi chi)(1 + b2 phi chi) + c phi^2 chi
    (closures.conductivity.enskog's product form): kappa_k* = (A/chi)(1 + b2 phi chi) with
    A = ((D-1)/D)(1 + c*)/(n_kappa - 2 z) (module docstring), dimensionless, in the Sonine
    approximation ``sonine`` (:data:`SONINE`)."""
    d = float(dim)
    g = numbers(dim, e, sonine)
    cs = g.c_star
    a = (d - 1.0) / d * (1.0 + cs) / (g.n_kappa - 2.0 * g.z)
    u1 = (2.0 ** (d - 3.0) * (1.0 + e) * cs
          + 3.0 * 2.0 ** (d - 3.0) / (d + 2.0) * (1.0 + e) ** 2
          * (2.0 * e - 1.0 + (0.5 * (1.0 + e) - 5.0 / (3.0 * (1.0 + e))) * cs))
    b1 = 3.0 * 2.0 ** (d - 2.0) * (1.0 + e) / (d + 2.0)
    c = (2.0 ** (2.0 * d + 1.0) * (d - 1.0) / ((d + 2.0) ** 2 * math.pi) * (1.0 + e)
         * (1.0 + 7.0 * cs / 32.0))
    return a, b1, u1 / (1.0 + cs), c


def mu_coefficients(dim: int, e: float, sonine: str = "standard") -> tuple[float, ...]:
    """(m, za, b2, s, ap, t, b1): mu* = m [za (1 + phi chi'/chi)(1 + b2 phi chi)
    + s (1 + ap (2 phi chi + phi^2 chi')) - t phi chi (1 + phi chi'/(2 chi))] (1 + b1 phi chi)/chi,
    the module's mu* with kappa_k* = (A/chi)(1 + b2 phi chi) of :func:`conductivity_coefficients`,
    in the Sonine approximation ``sonine`` (:data:`SONINE`)."""
    d = float(dim)
    g = numbers(dim, e, sonine)
    a, b1, b2, _ = conductivity_coefficients(dim, e, sonine)
    m = 2.0 / (2.0 * g.n_kappa - 3.0 * g.z)
    s = (d - 1.0) / (2.0 * d) * g.c_star
    ap = 2.0 ** (d - 2.0) * (1.0 + e)
    t = ((d - 1.0) / d * 3.0 * 2.0 ** (d - 2.0) / (d + 2.0) * (1.0 + e)
         * (e * (1.0 - e) + (4.0 / 3.0 + e * (1.0 - e)) * g.c_star / 4.0))
    return m, g.z * a, b2, s, ap, t, b1
