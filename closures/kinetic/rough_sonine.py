r"""Closed-form first-Sonine collision integrals of rough spheres and disks with constant
tangential restitution beta (docs/sonine.md, "The constant-tangential-restitution limit").

Constant beta is the mu -> inf limit of the Coulomb rule of :mod:`closures.kinetic.collision`:
every contact sticks, g'.k = -alpha g.k and g'_t = -beta g_t, the impulse factor is
eta = (1 + beta) q / (2 (1 + q)) with q = 4 I/(m d^2) (the kappa of Santos, Kremer & Garzo;
kappa = q), and the post-collision velocities are linear in the pre-collision ones. Every entry of
the 7 x 5 table E_k,j = E_rate[dPsi_k W_j] of :mod:`closures.kinetic.sonine` (same moments Psi_k,
weights W_j, units m = d = Theta_T = 1, lam = Theta_R/(q Theta_T), the temperature ratio
theta = Theta_R/Theta_T = T_rot/T_tr = q lam) is then a polynomial in (alpha, eta, lam) and
1/q, given here in closed form:

    E_rate[F] = E[F] over c_cm ~ N(0, 1/2), the tangential part of c12 ~ N(0, 2), the normal
    part -u k with u Rayleigh (density (u/2) exp(-u^2/4), E[u^n] = 2^n Gamma(1 + n/2)), the
    reduced spins s_1, s_2 ~ N(0, 1) (w = 2 sqrt(lam) s), k fixed by isotropy;

dPsi_k W_j is a polynomial in these Gaussian and Rayleigh variables, and its expectation is a sum
of products of their moments. The polynomials below were derived that way with exact rational
arithmetic (``benchmarks/rough_sonine_derivation.py`` re-derives them and checks this module
against the derivation); they are this package's derivation, not transcribed from a paper.
Literature checks (tests/test_sonine_rough_limit.py): the Maxwellian entries E_1,0, E_2,0 are
the production rates of Huthmann & Zippelius (1997) and Luding, Huthmann, McNamara & Zippelius
(1998), in 3D
    dln(Theta_T)/dt = -(8/3) nu [A - B theta],   dln(Theta_R)/dt = -(8/3) nu [C - B/theta],
    A = (1 - alpha^2)/4 + eta (1 - eta),   B = eta^2/q,   C = (eta/q)(1 - eta/q),
and in 2D -4 nu [A - B theta] and -8 nu [C - B/theta] with A = (1 - alpha^2)/4 + eta (1 - eta)/2,
B = eta^2/(2q), C = (eta/(2q))(1 - eta/q) (nu = C_N phi g0 sqrt(Theta_T)/(d sqrt(pi)) [1/s] as in
closures.sonine_model), whose HCS is theta = h + sqrt(1 + h^2), h = (A - C)/(2B) in 3D; the
smooth rows (eta = 0) give van Noije & Ernst's (1998) a2; elastic, perfectly rough grains
(alpha = beta = 1) are in equilibrium at theta = 1.

The homogeneous cooling state in the first Sonine approximation (:func:`hcs_first_sonine`):
with R_k(a) = E_k,0 + sum_j a_j E_k,j (a = a20, a02, a11 and, with ``orientation``, a_cw; the
rates of closures.sonine_model's ODE), zeta_tr = -R_1/N, zeta_rot = -R_2/(N_r theta), the
conditions zeta_tr = zeta_rot and stationary reduced fourth moments,
    R_3 = -2 zeta_tr N (N+2) (1 + a20),   R_4 = -2 zeta_rot N_r (N_r+2) theta^2 (1 + a02),
    R_5 = -(zeta_tr + zeta_rot) N N_r theta (1 + a11),   3 R_6 = (1 + a_cw) R_5,
linearised in the cumulants (products of two cumulants dropped: the first-Sonine solution of
Santos, Kremer & dos Santos 2011 and Vega Reyes, Santos & Kremer 2014, who keep a20, a02, a11
only, i.e. ``orientation=False``; a_cw is this package's orientation term, 3D only).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .._validate import scalar_in_range
from ..particles import Q_MAX
from .collision import check_collision_model
from .sonine import SonineTable

__all__ = ["impulse_factor", "production_table", "huthmann_zippelius", "maxwellian_theta",
           "RoughSonineHCS", "hcs_from_table", "hcs_first_sonine", "hcs_of_deviations",
           "ClosedFormTable"]


def impulse_factor(beta, q):
    """eta = (1 + beta) q / (2 (1 + q)) of a sticking contact, dimensionless."""
    return (1.0 + beta) * q / (2.0 * (1.0 + q))


def _check(dim, alpha, beta, q):
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    alpha = scalar_in_range("alpha (normal restitution)", alpha, 0.0, 1.0, lo_open=False, hi_open=False)
    beta = scalar_in_range("beta (tangential restitution)", beta, -1.0, 1.0, lo_open=False, hi_open=False)
    q = scalar_in_range(f"q = 4I/(m d^2) (dim {dim})", q, 0.0, Q_MAX[dim], lo_open=True, hi_open=False)
    return alpha, beta, q


def _table_3d(e, eta, q, lam):
    return [
        [2.0, -1 / 8, 0.0, 0.0, 0.0],
        [2*(e**2 + 4*eta**2*lam + 4*eta**2 - 4*eta - 1),
         (3*e**2 - 4*eta**2*lam + 12*eta**2 - 12*eta - 3)/8,
         0.0,
         2*eta**2*lam,
         -2*eta**2*lam/5],
        [-8*eta*(-eta*lam - eta + lam*q)/q,
         eta*(-eta*lam + 3*eta + lam*q)/(2*q),
         0.0,
         -2*eta*lam*(-eta + q)/q,
         2*eta*lam*(-eta + q)/(5*q)],
        [2*(2*e**4 + 8*e**2*eta**2*lam + 8*e**2*eta**2 - 8*e**2*eta + 7*e**2 + 32*eta**4*lam**2
            + 64*eta**4*lam + 32*eta**4 - 64*eta**3*lam - 64*eta**3 + 36*eta**2*lam + 68*eta**2
            - 36*eta - 9),
         (30*e**4 + 24*e**2*eta**2*lam + 120*e**2*eta**2 - 120*e**2*eta + 177*e**2 + 128*e*eta
          - 64*e - 32*eta**4*lam**2 + 192*eta**4*lam + 480*eta**4 - 192*eta**3*lam - 960*eta**3
          + 140*eta**2*lam + 1308*eta**2 - 828*eta - 271)/8,
         32*eta**4*lam**2,
         2*eta**2*lam*(6*e**2 + 16*eta**2*lam + 48*eta**2 - 48*eta + 27),
         -2*eta**2*lam*(6*e**2 + 16*eta**2*lam + 48*eta**2 - 48*eta + 27)/5],
        [-16*eta*(-eta*lam - eta + lam*q)*(4*eta**2*lam + 4*eta**2 - 4*eta*lam*q + 5*lam*q**2)/q**2,
         eta*(-4*eta**3*lam**2 + 24*eta**3*lam + 60*eta**3 + 8*eta**2*lam**2*q - 24*eta**2*lam*q
              - 9*eta*lam**2*q**2 + 15*eta*lam*q**2 + 5*lam**2*q**3)/q**2,
         -8*eta*lam**2*(-4*eta**3 + 8*eta**2*q - 13*eta*q**2 + 10*q**3)/q**2,
         -4*eta*lam*(-8*eta**3*lam - 24*eta**3 + 16*eta**2*lam*q + 24*eta**2*q - 18*eta*lam*q**2
                     - 15*eta*q**2 + 10*lam*q**3)/q**2,
         4*eta*lam*(-8*eta**3*lam - 24*eta**3 + 16*eta**2*lam*q + 24*eta**2*q - 15*eta*lam*q**2
                    - 12*eta*q**2 + 7*lam*q**3)/(5*q**2)],
        [2*(4*e**2*eta**2*lam + 4*e**2*eta**2 - 4*e**2*eta*lam*q + 3*e**2*lam*q**2 + 32*eta**4*lam**2
            + 64*eta**4*lam + 32*eta**4 - 32*eta**3*lam**2*q - 32*eta**3*lam*q - 32*eta**3*lam
            - 32*eta**3 + 16*eta**2*lam**2*q**2 + 12*eta**2*lam*q**2 + 24*eta**2*lam*q
            + 10*eta**2*lam + 14*eta**2 - 12*eta*lam*q**2 - 10*eta*lam*q - 3*lam*q**2)/q,
         (12*e**2*eta**2*lam + 60*e**2*eta**2 - 12*e**2*eta*lam*q + 9*e**2*lam*q**2 - 32*eta**4*lam**2
          + 192*eta**4*lam + 480*eta**4 + 32*eta**3*lam**2*q - 96*eta**3*lam*q - 96*eta**3*lam
          - 480*eta**3 - 16*eta**2*lam**2*q**2 + 36*eta**2*lam*q**2 + 72*eta**2*lam*q
          + 46*eta**2*lam + 258*eta**2 - 36*eta*lam*q**2 - 46*eta*lam*q - 9*lam*q**2)/(8*q),
         4*eta**2*lam**2*(8*eta**2 - 8*eta*q + 5*q**2)/q,
         lam*(12*e**2*eta**2 - 12*e**2*eta*q + 9*e**2*q**2 + 16*e*eta*q - 12*e*q**2 + 64*eta**4*lam
              + 192*eta**4 - 64*eta**3*lam*q - 96*eta**3*q - 96*eta**3 + 32*eta**2*lam*q**2
              + 36*eta**2*q**2 + 120*eta**2*q + 30*eta**2 - 60*eta*q**2 - 46*eta*q - 21*q**2)/(2*q),
         -eta*lam*(6*e**2*eta - 6*e**2*q + 8*e*q + 32*eta**3*lam + 96*eta**3 - 32*eta**2*lam*q
                   - 48*eta**2*q - 48*eta**2 + 10*eta*lam*q**2 + 36*eta*q + 3*eta + q)/(5*q)],
        [2*(e**2*lam*q**2 + 2*eta**2*lam**2*q**2 + 4*eta**2*lam*q**2 + 4*eta**2*lam*q + 4*eta**2*lam
            + 2*eta**2 - 4*eta*lam*q**2 - 4*eta*lam*q - lam*q**2)/q,
         (3*e**2*lam*q**2 - 2*eta**2*lam**2*q**2 + 12*eta**2*lam*q**2 + 12*eta**2*lam*q + 12*eta**2*lam
          + 14*eta**2 - 12*eta*lam*q**2 - 12*eta*lam*q - 3*lam*q**2)/(8*q),
         0.0,
         lam*(3*e**2*q**2 - 4*e*q**2 + 4*eta**2*lam*q**2 + 12*eta**2*q**2 + 20*eta**2*q + 12*eta**2
              - 20*eta*q**2 - 20*eta*q - 7*q**2)/(2*q),
         lam*(3*e**2*q**2 + 12*e*eta*q**2 + 12*e*eta*q - 16*e*q**2 - 2*eta**2*lam*q**2 + 12*eta**2*q**2
              + 26*eta**2*q + 12*eta**2 - 32*eta*q**2 - 32*eta*q - 19*q**2)/(5*q)],
    ]


def _table_2d(e, eta, q, lam):
    return [
        [2.0, -1 / 8, 0.0, 0.0, 0.0],
        [2*(e**2 + 2*eta**2*lam + 2*eta**2 - 2*eta - 1),
         (3*e**2 - 2*eta**2*lam + 6*eta**2 - 6*eta - 3)/8,
         0.0,
         eta**2*lam,
         0.0],
        [-4*eta*(-eta*lam - eta + lam*q)/q,
         eta*(-eta*lam + 3*eta + lam*q)/(4*q),
         0.0,
         -eta*lam*(-eta + q)/q,
         0.0],
        [2*(2*e**4 + 4*e**2*eta**2*lam + 4*e**2*eta**2 - 4*e**2*eta + 5*e**2 + 12*eta**4*lam**2
            + 24*eta**4*lam + 12*eta**4 - 24*eta**3*lam - 24*eta**3 + 14*eta**2*lam + 26*eta**2
            - 14*eta - 7),
         (30*e**4 + 12*e**2*eta**2*lam + 60*e**2*eta**2 - 60*e**2*eta + 147*e**2 + 64*e*eta - 32*e
          - 12*eta**4*lam**2 + 72*eta**4*lam + 180*eta**4 - 72*eta**3*lam - 360*eta**3
          + 58*eta**2*lam + 502*eta**2 - 322*eta - 209)/8,
         12*eta**4*lam**2,
         3*eta**2*lam*(2*e**2 + 4*eta**2*lam + 12*eta**2 - 12*eta + 7),
         0.0],
        [-24*eta*(-eta*lam - eta + lam*q)*(eta**2*lam + eta**2 - eta*lam*q + lam*q**2)/q**2,
         3*eta*(-eta**3*lam**2 + 6*eta**3*lam + 15*eta**3 + 2*eta**2*lam**2*q - 6*eta**2*lam*q
                - 2*eta*lam**2*q**2 + 3*eta*lam*q**2 + lam**2*q**3)/(2*q**2),
         -12*eta*lam**2*(-eta + q)*(eta**2 - eta*q + 2*q**2)/q**2,
         -6*eta*lam*(-2*eta**3*lam - 6*eta**3 + 4*eta**2*lam*q + 6*eta**2*q - 4*eta*lam*q**2
                     - 3*eta*q**2 + 2*lam*q**3)/q**2,
         0.0],
        [2*(2*e**2*eta**2*lam + 2*e**2*eta**2 - 2*e**2*eta*lam*q + e**2*lam*q**2 + 12*eta**4*lam**2
            + 24*eta**4*lam + 12*eta**4 - 12*eta**3*lam**2*q - 12*eta**3*lam*q - 12*eta**3*lam
            - 12*eta**3 + 4*eta**2*lam**2*q**2 + 2*eta**2*lam*q**2 + 8*eta**2*lam*q + 3*eta**2*lam
            + 5*eta**2 - 2*eta*lam*q**2 - 3*eta*lam*q - lam*q**2)/q,
         (6*e**2*eta**2*lam + 30*e**2*eta**2 - 6*e**2*eta*lam*q + 3*e**2*lam*q**2 - 12*eta**4*lam**2
          + 72*eta**4*lam + 180*eta**4 + 12*eta**3*lam**2*q - 36*eta**3*lam*q - 36*eta**3*lam
          - 180*eta**3 - 4*eta**2*lam**2*q**2 + 6*eta**2*lam*q**2 + 24*eta**2*lam*q + 17*eta**2*lam
          + 99*eta**2 - 6*eta*lam*q**2 - 17*eta*lam*q - 3*lam*q**2)/(8*q),
         6*eta**2*lam**2*(2*eta**2 - 2*eta*q + q**2)/q,
         lam*(6*e**2*eta**2 - 6*e**2*eta*q + 3*e**2*q**2 + 8*e*eta*q - 4*e*q**2 + 24*eta**4*lam
              + 72*eta**4 - 24*eta**3*lam*q - 36*eta**3*q - 36*eta**3 + 8*eta**2*lam*q**2
              + 6*eta**2*q**2 + 40*eta**2*q + 9*eta**2 - 10*eta*q**2 - 13*eta*q - 7*q**2)/(2*q),
         0.0],
        [0.0] * 5,
    ]


def production_table(dim, alpha, beta, q, lam) -> np.ndarray:
    """E_k,j = E_rate[dPsi_k W_j] (7 x 5, rows k = 0..6, columns j = W_0, W_20, W_02, W_11, W_cw;
    module docstring and closures.kinetic.sonine) of grains with constant normal restitution
    ``alpha`` in [0, 1] and tangential restitution ``beta`` in [-1, 1], q = 4I/(m d^2), at
    lam = Theta_R/(q Theta_T) >= 0; dimensionless. 2D: row 6 and column 4 are zero."""
    alpha, beta, q = _check(dim, alpha, beta, q)
    lam = float(lam)
    if not (math.isfinite(lam) and lam >= 0.0):
        raise ValueError(f"lam = Theta_R/(q Theta_T) must be finite and >= 0, got {lam!r}")
    f = _table_3d if dim == 3 else _table_2d
    return np.array(f(alpha, impulse_factor(beta, q), q, lam), dtype=float)


class HuthmannZippelius(NamedTuple):
    """The Maxwellian production coefficients A, B, C (module docstring) and the prefactors
    (p_t, p_r) of dln(Theta_T)/dt = -p_t nu (A - B theta), dln(Theta_R)/dt = -p_r nu (C - B/theta)."""

    a: float
    b: float
    c: float
    p_t: float
    p_r: float


def huthmann_zippelius(dim, alpha, beta, q) -> HuthmannZippelius:
    """A, B, C of Huthmann & Zippelius (1997) / Luding et al. (1998) for constant alpha, beta and
    q = 4I/(m d^2) (module docstring), dimensionless."""
    alpha, beta, q = _check(dim, alpha, beta, q)
    eta = impulse_factor(beta, q)
    if dim == 3:
        return HuthmannZippelius(0.25 * (1 - alpha ** 2) + eta * (1 - eta), eta ** 2 / q,
                                 (eta / q) * (1 - eta / q), 8.0 / 3.0, 8.0 / 3.0)
    return HuthmannZippelius(0.25 * (1 - alpha ** 2) + 0.5 * eta * (1 - eta), eta ** 2 / (2 * q),
                             (eta / (2 * q)) * (1 - eta / q), 4.0, 8.0)


def maxwellian_theta(dim, alpha, beta, q) -> float:
    """The HCS temperature ratio theta = Theta_R/Theta_T of the Maxwellian approximation
    (Huthmann & Zippelius): the positive root of p_t (A - B theta) = p_r (C - B/theta); in 3D
    theta = h + sqrt(1 + h^2), h = (A - C)/(2B). Smooth grains (beta = -1): nan."""
    hz = huthmann_zippelius(dim, alpha, beta, q)
    if hz.b == 0.0:
        return math.nan
    # p_t B theta^2 + (p_r C - p_t A) theta - p_r B = 0
    bq = (hz.p_r * hz.c - hz.p_t * hz.a) / (2.0 * hz.p_t * hz.b)
    return -bq + math.sqrt(bq * bq + hz.p_r / hz.p_t)


class RoughSonineHCS(NamedTuple):
    """The first-Sonine HCS: theta = T_rot/T_tr, the cumulants (a_cw = 0 without orientation
    or in 2D), and zeta* = zeta/nu (the cooling rate in units of nu, module docstring)."""

    theta: float
    a20: float
    a02: float
    a11: float
    a_cw: float
    zeta: float


def _cumulants_at(dim, q, table, theta, orientation):
    """(a, zeta_tr - zeta_rot, det of the linear conditions, zeta_tr) at theta: the linear
    fourth-moment conditions solved for a, with the 7 x 5 coefficients ``table(lam)``."""
    nd, nr = float(dim), (3.0 if dim == 3 else 1.0)
    e = np.asarray(table(theta / q), dtype=float)
    n = 4 if (dim == 3 and orientation) else 3
    # zeta_tr = zt0 + zt.a, zeta_rot = zr0 + zr.a
    zt0, zt = -e[1, 0] / nd, -e[1, 1:1 + n] / nd
    zr0, zr = -e[2, 0] / (nr * theta), -e[2, 1:1 + n] / (nr * theta)
    m = np.zeros((n, n))
    rhs = np.zeros(n)
    unit = np.eye(n)
    # each condition: E_k0 + E_k.a = -(moment factor) [z0 + z.a + z0 a_i] (its linear part)
    for row, (k, fac, z0, z, i) in enumerate(((3, 2 * nd * (nd + 2), zt0, zt, 0),
                                              (4, 2 * nr * (nr + 2) * theta ** 2, zr0, zr, 1),
                                              (5, nd * nr * theta, zt0 + zr0, zt + zr, 2))):
        m[row] = e[k, 1:1 + n] + fac * (z + z0 * unit[i])
        rhs[row] = -e[k, 0] - fac * z0
    if n == 4:
        # 3 R_6 = (1 + a_cw) R_5, linear: 3 R_6(a) - R_5(a) - a_cw E_5,0 = 0
        m[3] = 3 * e[6, 1:5] - e[5, 1:5] - e[5, 0] * unit[3]
        rhs[3] = -(3 * e[6, 0] - e[5, 0])
    a = np.linalg.solve(m, rhs)
    return a, (zt0 + zt @ a) - (zr0 + zr @ a), np.linalg.det(m), zt0 + zt @ a


def hcs_from_table(dim, q, table, theta0, *, orientation=False) -> RoughSonineHCS:
    """The linear first-Sonine HCS (module docstring) of any coefficient table ``table(lam)``
    (7 x 5, as :func:`production_table`) for q = 4I/(m d^2): theta from zeta_tr = zeta_rot with
    the cumulants of the fourth-moment conditions, the root nearest (in ln theta) to ``theta0`` > 0
    (e.g. the Maxwellian theta) on a grid over theta0 [1/100, 100]. The cumulants have poles where
    the linear conditions are singular; a sign change across a pole is not a root."""
    from scipy.optimize import brentq

    def g(th):
        return _cumulants_at(dim, q, table, th, orientation)[1:3]
    grid = float(theta0) * np.geomspace(1e-2, 1e2, 401)
    vals = [g(th) for th in grid]
    best = None
    for i in range(len(grid) - 1):
        (g0, d0), (g1, d1) = vals[i], vals[i + 1]
        if g0 * g1 <= 0.0 and d0 * d1 > 0.0:
            dist = abs(math.log(grid[i] / theta0))
            if best is None or dist < best[0]:
                best = (dist, i)
    if best is None:
        raise ValueError(f"no first-Sonine HCS within theta0 [1/100, 100], theta0 = {theta0:.4g}")
    i = best[1]
    th = brentq(lambda t: g(t)[0], grid[i], grid[i + 1], xtol=1e-15, maxiter=200)
    a, _, _, zeta = _cumulants_at(dim, q, table, th, orientation)
    acw = float(a[3]) if a.size == 4 else 0.0
    return RoughSonineHCS(float(th), float(a[0]), float(a[1]), float(a[2]), acw, float(zeta))


def hcs_first_sonine(dim, alpha, beta, q, *, orientation=False) -> RoughSonineHCS:
    """The homogeneous cooling state of the first Sonine approximation, linear in the cumulants
    (module docstring): theta = T_rot/T_tr, a20, a02, a11 (and a_cw with ``orientation``, 3D),
    for constant ``alpha`` in [0, 1], ``beta`` in (-1, 1] and q = 4I/(m d^2); dimensionless.
    theta solves zeta_tr = zeta_rot with the cumulants of the fourth-moment conditions at that
    theta (a scalar root, bracketed around the Maxwellian theta)."""
    alpha, beta, q = _check(dim, alpha, beta, q)
    if beta == -1.0:
        raise ValueError("beta = -1 (smooth grains): theta is undefined; use a smooth model")
    return hcs_from_table(dim, q, lambda lam: production_table(dim, alpha, beta, q, lam),
                          maxwellian_theta(dim, alpha, beta, q), orientation=orientation)


class ClosedFormTable(SonineTable):
    """The closed-form :func:`production_table` in the place of a sampled
    :class:`closures.kinetic.sonine.SonineTable` (``ModelIISonine(..., table=...)``): constant e,
    ``friction`` with mu = inf (CoulombFriction.perfectly_rough(beta)); any lam >= 0, no sampling."""

    def __init__(self, particles, restitution, friction):
        friction = check_collision_model(particles, restitution, friction)
        if not restitution.is_constant:
            raise ValueError("restitution must be a constant e for the closed-form table")
        if friction.mu != math.inf:
            raise ValueError(f"friction must have mu = inf (every contact sticks), got mu = {friction.mu:g}")
        self.particles, self.restitution, self.friction = particles, restitution, friction
        self.lam_max = math.inf
        self._args = (particles.dim, float(restitution.e_ref), friction.beta0, particles.q)

    def coefficients(self, theta_t, lam) -> np.ndarray:
        """E_rate[dPsi_k W_j] (7 x 5) at lam (Theta_T [m^2/s^2] does not enter)."""
        return production_table(*self._args, lam)


def hcs_of_deviations(dim, alpha, beta, q, deviations, *, orientation=False) -> np.ndarray:
    """(theta, a20, a02, a11, a_cw) (rows) of :func:`hcs_from_table` with the closed-form table
    plus each 7 x 5 array of ``deviations`` (held constant in lam), e.g. a sampled table's errors
    at the HCS lam: their spread propagates a table's error to the HCS. A row of nan where the
    perturbed table has no HCS (near-singular conditions, e.g. a02 >> 1). Dimensionless."""
    alpha, beta, q = _check(dim, alpha, beta, q)
    th0 = maxwellian_theta(dim, alpha, beta, q)
    rows = []
    for d in deviations:
        d = np.asarray(d, dtype=float)
        try:
            rows.append(hcs_from_table(dim, q, lambda lam, d=d: production_table(dim, alpha, beta, q, lam) + d,
                                       th0, orientation=orientation)[:5])
        except ValueError:
            rows.append((math.nan,) * 5)
    return np.array(rows)
