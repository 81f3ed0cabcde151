"""Collisional dissipation rates Gamma_T and Gamma_R of a homogeneous Maxwellian state.

Convention (DESIGN.md section 3): Theta_T per translational degree of freedom, Theta_R
per rotational degree of freedom, lam = Theta_R / (q Theta_T), and
    K(Theta_T) = rho phi^2 g0 Theta_T^{3/2} / (d sqrt(pi))                     (Eq. 21)
    Gamma_T = -[c_n F_n(Theta_T) + c_t B_T(lam)] K,   Gamma_R = -c_t B_R(lam) K
with c_n = 12, c_t = 48 in 3D (Eqs. 19, 20, 26) and c_n = 4, c_t = 16 in 2D (Eqs. 22, 23, 27);
F_n is the (Maxwell-averaged) 1 - e^2 of :mod:`closures.restitution`. Gamma are energy
rates per unit volume (3D, W/m^3) or area (2D, W/m^2): dE_T/dt = Gamma_T with
E_T = (N/2) rho phi Theta_T and dE_R/dt = Gamma_R with E_R = (N_r/2) rho phi Theta_R.

The bracket functions are pure arithmetic (plus sqrt/arctan), so one source serves numpy
arrays and, compiled by numba, scalar kernels.
"""

from __future__ import annotations

import math

import numpy as np

#: Prefactors (c_n, c_t) of the normal and tangential brackets.
PREFACTORS = {3: (12.0, 48.0), 2: (4.0, 16.0)}


def bracket_t_3d(eta0, cot_c, lam):
    """B_T of Eq. (19): eta0 [(1/2)(arctan s/s + 1/(1+s^2)) - (lam+1) eta0/(1+s^2)], s = sqrt(lam+1) cot theta_c."""
    s = np.sqrt(lam + 1.0) * cot_c
    a = 0.5 * (np.arctan(s) / s + 1.0 / (1.0 + s * s))
    return eta0 * (a - (lam + 1.0) * eta0 / (1.0 + s * s))


def bracket_r_3d(eta0, cot_c, lam, q):
    """B_R of Eq. (20): eta0 [(1/2)(arctan s/s + 1/(1+s^2)) lam - (lam+1) eta0/(q (1+s^2))]."""
    s = np.sqrt(lam + 1.0) * cot_c
    a = 0.5 * (np.arctan(s) / s + 1.0 / (1.0 + s * s))
    return eta0 * (a * lam - (lam + 1.0) * eta0 / (q * (1.0 + s * s)))


def _sticking_term_2d(cot_c, lam):
    """tan^2(theta_c) (1 - (1 + 3 s^2/2)/(1+s^2)^{3/2}) of Eqs. (22, 23), without cancellation.

    With r = sqrt(1 + s^2) and tan^2 theta_c = (lam+1)/s^2 the term equals
    (lam+1) s^2 (r + 1/2) / ((r+1)^2 r^3), which stays accurate as s -> 0 (large mu),
    where the printed form loses all digits to cancellation.
    """
    s2 = (lam + 1.0) * cot_c * cot_c
    r = np.sqrt(1.0 + s2)
    return (lam + 1.0) * s2 * (r + 0.5) / ((r + 1.0) ** 2 * r ** 3), r


def bracket_t_2d(eta0, cot_c, lam):
    """B_T of Eq. (22): eta0/(2r) - eta0^2 (1+lam)/(2 r^3) - eta0^2 tan^2 theta_c (1 - (1+1.5 s^2)/r^3), r = sqrt(1+s^2)."""
    stick, r = _sticking_term_2d(cot_c, lam)
    return 0.5 * eta0 / r - 0.5 * eta0 * eta0 * (1.0 + lam) / r ** 3 - eta0 * eta0 * stick


def bracket_r_2d(eta0, cot_c, lam, q):
    """B_R of Eq. (23): lam eta0/(2r) - eta0^2 (1+lam)/(2 q r^3) - (eta0^2/q) tan^2 theta_c (1 - (1+1.5 s^2)/r^3)."""
    stick, r = _sticking_term_2d(cot_c, lam)
    return 0.5 * lam * eta0 / r - eta0 * eta0 * ((1.0 + lam) / (2.0 * r ** 3) + stick) / q


def brackets(dim, eta0, cot_c, lam, q):
    """(B_T, B_R) in ``dim`` = 2 or 3 dimensions."""
    if dim == 3:
        return bracket_t_3d(eta0, cot_c, lam), bracket_r_3d(eta0, cot_c, lam, q)
    return bracket_t_2d(eta0, cot_c, lam), bracket_r_2d(eta0, cot_c, lam, q)


def collision_scale(phi, g0, d, theta_t):
    """K / rho = phi^2 g0 Theta_T^{3/2} / (d sqrt(pi)) [m^2/s^3 per unit phi... i.e. K in units of rho]."""
    return phi * phi * g0 * theta_t ** 1.5 / (d * math.sqrt(math.pi))
