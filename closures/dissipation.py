"""Collisional dissipation rates Gamma_T and Gamma_R of a homogeneous Maxwellian state.

Convention (docs/design.md section 3): Theta_T per translational degree of freedom, Theta_R
per rotational degree of freedom, lam = Theta_R / (q Theta_T), and
    K(Theta_T) = rho phi^2 g0 Theta_T^{3/2} / (d sqrt(pi))                     (Eq. 21)
    Gamma_T = -[c_n F_n(Theta_T) + c_t B_T(lam)] K,   Gamma_R = -c_t B_R(lam) K
with c_n = 12, c_t = 48 in 3D (Eqs. 19, 20, 26) and c_n = 4, c_t = 16 in 2D (Eqs. 22, 23, 27);
F_n is the (Maxwell-averaged) 1 - e^2 of :mod:`closures.restitution`. Gamma are energy
rates per unit volume (3D, W/m^3) or area (2D, W/m^2): dE_T/dt = Gamma_T with
E_T = (N/2) rho phi Theta_T and dE_R/dt = Gamma_R with E_R = (N_r/2) rho phi Theta_R.

Both brackets follow from two non-negative parts (:func:`rotational_split`), the spin loss
L lam and the spin gain G:
    B_R = L lam - G,   B_T = L - q G,
    3D (Eqs. 19, 20): L = eta0 a(s), G = eta0^2 (lam + 1)/(q (1 + s^2)),
                      a(s) = (1/2)(arctan s / s + 1/(1 + s^2)), s = sqrt(lam + 1) cot theta_c;
    2D (Eqs. 22, 23): L = eta0/(2 r), G = (eta0^2/q) [(1 + lam)/(2 r^3) + tan^2 theta_c (1 - (1 + 3 s^2/2)/r^3)],
                      r = sqrt(1 + s^2)
(as printed: expand the right-hand sides). Every function here is compiled once (numba) and
serves scalars in the solvers' kernels and 1-D arrays in the numpy interface.
"""

from __future__ import annotations

import math

import numpy as np

from ._compile import kernel

#: Prefactors (c_n, c_t) of the normal and tangential brackets.
PREFACTORS = {3: (12.0, 48.0), 2: (4.0, 16.0)}


@kernel(inline="always")
def _a_3d(s):
    """(1/2)(arctan s / s + 1/(1 + s^2)); s + 1e-300 gives the limit 1 at s = 0 (mu = inf)
    exactly, since arctan(x) = x in floating point for tiny x, and changes nothing else."""
    s = s + 1e-300
    return 0.5 * (np.arctan(s) / s + 1.0 / (1.0 + s * s))


@kernel(inline="always")
def sticking_term_2d(cot_c, lam):
    """(tan^2(theta_c) (1 - (1 + 3 s^2/2)/(1+s^2)^{3/2}), r) of Eqs. (22, 23), without cancellation.

    With r = sqrt(1 + s^2) and tan^2 theta_c = (lam+1)/s^2 the term equals
    (lam+1) s^2 (r + 1/2) / ((r+1)^2 r^3), which stays accurate as s -> 0 (large mu),
    where the printed form loses all digits to cancellation.
    """
    s2 = (lam + 1.0) * cot_c * cot_c
    r = np.sqrt(1.0 + s2)
    return (lam + 1.0) * s2 * (r + 0.5) / ((r + 1.0) ** 2 * r ** 3), r


@kernel
def rotational_split(dim, eta0, cot_c, lam, q):
    """(L, G) >= 0 with B_R = L lam - G and B_T = L - q G (module docstring), dimensionless.

    With dTheta_R/dt = -(2/N_r) c_t B_R K/(rho phi) a solver can treat the loss implicitly and
    keep Theta_R > 0 for any step (closures.kernels.rotational_step).
    """
    if dim == 3:
        s = np.sqrt(lam + 1.0) * cot_c
        return eta0 * _a_3d(s), eta0 * eta0 * (lam + 1.0) / (q * (1.0 + s * s))
    stick, r = sticking_term_2d(cot_c, lam)
    return 0.5 * eta0 / r, eta0 * eta0 * ((1.0 + lam) / (2.0 * r ** 3) + stick) / q


@kernel
def closed_brackets(dim, eta0, cot_c, lam, q):
    """(B_T, B_R) of the closed forms, Eqs. (19, 20) in 3D and (22, 23) in 2D."""
    loss, gain = rotational_split(dim, eta0, cot_c, lam, q)
    return loss - q * gain, loss * lam - gain


def brackets(dim, eta0, cot_c, lam, q):
    """(B_T, B_R) in ``dim`` = 2 or 3 dimensions; ``lam`` a scalar or an array (any shape)."""
    lam_a = np.asarray(lam, dtype=float)
    if lam_a.ndim == 0:
        b_t, b_r = closed_brackets(int(dim), float(eta0), float(cot_c), float(lam_a), float(q))
        return np.float64(b_t), np.float64(b_r)
    b_t, b_r = closed_brackets(int(dim), float(eta0), float(cot_c),
                               np.ascontiguousarray(lam_a).ravel(), float(q))
    return b_t.reshape(lam_a.shape), b_r.reshape(lam_a.shape)


def bracket_t_3d(eta0, cot_c, lam):
    """B_T of Eq. (19): eta0 [(1/2)(arctan s/s + 1/(1+s^2)) - (lam+1) eta0/(1+s^2)]."""
    return brackets(3, eta0, cot_c, lam, 1.0)[0]


def bracket_t_2d(eta0, cot_c, lam):
    """B_T of Eq. (22): eta0/(2r) - eta0^2 (1+lam)/(2 r^3) - eta0^2 tan^2 theta_c (1 - (1+1.5 s^2)/r^3)."""
    return brackets(2, eta0, cot_c, lam, 1.0)[0]


def bracket_r_3d(eta0, cot_c, lam, q):
    """B_R of Eq. (20): eta0 [(1/2)(arctan s/s + 1/(1+s^2)) lam - (lam+1) eta0/(q (1+s^2))]."""
    return brackets(3, eta0, cot_c, lam, q)[1]


def bracket_r_2d(eta0, cot_c, lam, q):
    """B_R of Eq. (23): lam eta0/(2r) - eta0^2 (1+lam)/(2 q r^3) - (eta0^2/q) tan^2 theta_c (1 - (1+1.5 s^2)/r^3)."""
    return brackets(2, eta0, cot_c, lam, q)[1]


def collision_scale(phi, g0, d, theta_t):
    """K / rho = phi^2 g0 Theta_T^{3/2} / (d sqrt(pi)) [m^2/s^3 per unit phi... i.e. K in units of rho]."""
    return phi * phi * g0 * theta_t ** 1.5 / (d * math.sqrt(math.pi))
