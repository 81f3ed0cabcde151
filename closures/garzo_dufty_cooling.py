"""Garzo & Dufty (1999): the first-order cooling rate zeta^(1) = zeta_U div u (D = 2, 3).

V. Garzo and J. W. Dufty, Phys. Rev. E 59, 5895 (1999), the Chapman-Enskog solution of the Enskog
equation of smooth inelastic hard spheres/disks about the homogeneous cooling state (HCS), first
Sonine approximation (the level of closures.garzo_dufty). To first order in the gradients the
cooling rate of the energy equation dTheta/dt + ... = -zeta Theta is

    zeta = zeta^(0) + zeta_U div u,      zeta_U = zeta_10 + zeta_11      (dimensionless),

    zeta_10 = -(3 2^{D-2}/D) (1 - e^2) phi chi                         (collisional transfer)
    zeta_11 = (3 (D+2)/(32 D)) (1 - e^2)(1 + 3 c*/64) chi c_D          (kinetic: the scalar part of f^(1))
    c_D     = [(4/15) lambda phi chi + (p* - 1)(2/3 - e) c*]
              / [zeta*/2 + nu_gamma* + (5 c*/64)(1 + 3 c*/64) chi (1 - e^2)]
    nu_gamma* = ((1+e)/48) chi [128 - 96 e + 15 e^2 - 15 e^3 + (c*/64)(15 e^3 - 15 e^2 + 498 e - 434)]
    lambda  = (3/8) [(1-e)(5 e^2 + 4 e - 1) + (c*/12)(159 e + 3 e^2 - 19 e - 15 e^3)] (1+e)

with c*, zeta* = chi z and p* = 1 + 2^{D-2}(1+e) phi chi of closures.garzo_dufty, chi = g0(phi).
zeta_U < 0 for e < 1: a compression (div u < 0) raises the collision rate and cools faster.
It vanishes at e = 1 and, linearly in phi, in the dilute limit (the Boltzmann gas has no zeta^(1)).

Sources and checks (tests/test_garzo_dufty_cooling.py):
- D = 3: every line is MFIX's GD_99 (model/kintheory_mod.f, CALC_GD_99_ENERGY_DISSIPATION_SS,
  ``zeta1``; the energy source -(3/2) rho_s Theta zeta1 tr(D_s) of model/source_granular_energy.f),
  transcribed in the test. MFIX's c* term of lambda reads 159 e + 3 e^2 - 19 e - 15 e^3 (kept as
  MFIX has it; its size is below 1e-4 of zeta_U at e >= 0.5).
- zeta_10 in D dimensions is derived here: the first term of the gradient expansion of the
  partner's distribution f(r + sigma k, v2) in the Enskog cooling integral, with the Maxwellian
  f^(0) at the local flow u(r), gives
      zeta_10 / zeta^(0) = -(3 sqrt(pi)/(4 D)) sigma sqrt(m/T),
  and zeta^(0) = 2^D pi^{-1/2} phi chi (1 - e^2) sqrt(T/m)/sigma gives the line above (the
  density and temperature gradients drop out by parity). It equals MFIX's -(1 - e)(p* - 1) at
  D = 3 and the one-species limit of MFIX's polydisperse GHD zeta10 (model/GhdTheory/
  cooling_rate_tc.f); the test re-derives it by quadrature of the collision integral at D = 2, 3.
- zeta_11: the prefactor 3 (D+2)/(32 D) = ((D+2)/(4D)) (3/16) 2 is the linear response of the
  first-Sonine cooling rate to a Sonine coefficient 2 c_D (as zeta* has 3 c*/32 for c* = 2 a2);
  at D = 3 it is MFIX's 5/32. c_D is MFIX's D = 3 expression; at D = 2 its D = 3 numbers are used
  (not checked against a D = 2 text). zeta_11/|zeta_10| does not depend on phi (p* - 1 and
  zeta_10 are both proportional to phi chi); it is at most 1.0 % at D = 3 for e >= 0.387 (the
  first Sonine's range, closures.theories) and 1.7 % at D = 2 (tested), so zeta_U is zeta_10 to
  that accuracy in either dimension. At c* = 0
  (e = 1/sqrt 2) MFIX's GHD one-species zeta11 is 10 % below this zeta_11: the two sources'
  c_D numerators agree ((4/15) lambda phi chi), their scalar-mode collision frequencies with the
  cooling term do not; the difference is 0.1 % of zeta_U.
"""

from __future__ import annotations

import numpy as np

from .garzo_dufty import hcs_sonine_coefficient, numbers


def zeta_u_parts(dim: int, e: float, phi, chi):
    """(zeta_10, zeta_11) of the module docstring, dimensionless, at dimension ``dim`` (2 or 3),
    restitution ``e`` in (0, 1], solid (area) fraction ``phi`` and contact value ``chi`` = g0(phi)
    (arrays broadcast). No input checks (closures.conductivity.garzo_dufty's zeta_u checks)."""
    d = float(dim)
    phi = np.asarray(phi, dtype=float)
    chi = np.asarray(chi, dtype=float)
    cs = hcs_sonine_coefficient(dim, e)
    diss = 1.0 - e * e
    pc = 2.0 ** (d - 2.0) * (1.0 + e) * phi * chi            # p* - 1
    z10 = -3.0 * 2.0 ** (d - 2.0) / d * diss * phi * chi
    nu_gamma = (1.0 + e) / 48.0 * chi * (128.0 - 96.0 * e + 15.0 * e ** 2 - 15.0 * e ** 3
                                         + cs / 64.0 * (15.0 * e ** 3 - 15.0 * e ** 2 + 498.0 * e - 434.0))
    lam = 3.0 / 8.0 * ((1.0 - e) * (5.0 * e ** 2 + 4.0 * e - 1.0)
                       + cs / 12.0 * (159.0 * e + 3.0 * e ** 2 - 19.0 * e - 15.0 * e ** 3)) * (1.0 + e)
    zeta_star = numbers(dim, e).z * chi
    c_d = ((4.0 / 15.0 * lam * phi * chi + pc * (2.0 / 3.0 - e) * cs)
           / (0.5 * zeta_star + nu_gamma + 5.0 * cs / 64.0 * (1.0 + 3.0 * cs / 64.0) * chi * diss))
    z11 = 3.0 * (d + 2.0) / (32.0 * d) * diss * (1.0 + 3.0 * cs / 64.0) * chi * c_d
    return z10, z11


def zeta_u(dim: int, e: float, phi, chi):
    """zeta_U = zeta_10 + zeta_11 (module docstring), dimensionless: the first-order cooling rate is
    zeta_U div u [1/s] for div u in 1/s. Arguments as :func:`zeta_u_parts`."""
    z10, z11 = zeta_u_parts(dim, e, phi, chi)
    out = z10 + z11
    return float(out) if np.ndim(out) == 0 else out
