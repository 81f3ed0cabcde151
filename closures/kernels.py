"""Numba-compiled scalar kernels of the homogeneous rates, for the field solver's inner loop.

One generic kernel serves every model: the model supplies a parameter vector
(:meth:`closures.models._Model.kernel_params`), the field solver supplies, per cell, the
frozen collision coefficient ``coef = phi g0(phi) / (d sqrt(pi))`` [1/m]. Then
    dTheta_T/dt = -(2/N) c_n X coef Theta_T^{3/2},  dTheta_R/dt = -(2/N_r) c_t B_R coef Theta_T^{3/2}
with X = F_n(Theta_T; e0, A, Va) + x_add + dynamic (c_t/c_n) B_T(lam), the same formulas as
:mod:`closures.dissipation` and :mod:`closures.restitution` (compiled from the same source).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from . import dissipation as _d
from . import restitution as _r

normal_factor = nb.njit(cache=True)(_r.normal_factor)
bracket_t_3d = nb.njit(cache=True)(_d.bracket_t_3d)
bracket_r_3d = nb.njit(cache=True)(_d.bracket_r_3d)
_sticking_term_2d = nb.njit(cache=True)(_d._sticking_term_2d)

# Parameter vector layout (float64 array) shared with closures.models.
P_DIM, P_E0, P_A, P_VA, P_XADD, P_DYNAMIC, P_ETA0, P_COT, P_Q, P_CN, P_CT, P_NROT = range(12)
N_PARAMS = 12


@nb.njit(cache=True)
def _brackets_2d(eta0, cot_c, lam, q):
    stick, r = _sticking_term_2d(cot_c, lam)
    b_t = 0.5 * eta0 / r - 0.5 * eta0 * eta0 * (1.0 + lam) / r ** 3 - eta0 * eta0 * stick
    b_r = 0.5 * lam * eta0 / r - eta0 * eta0 * ((1.0 + lam) / (2.0 * r ** 3) + stick) / q
    return b_t, b_r


@nb.njit(cache=True)
def sink_coefficients(theta_t, theta_r, coef, p):
    """(b, dTheta_R/dt) with dTheta_T/dt = -b Theta_T^{3/2} [b in 1/m, rate in m^2/s^3].

    b = (2/N) c_n X coef, X = F_n + x_add (+ (c_t/c_n) B_T(lam) for Model II); the same
    equations as ``Model.rates`` (Eqs. 19-27, DESIGN.md section 3). For physical states
    (theta >= 0) the rates equal ``Model.rates``; a negative trial value (a rejected stage
    of an adaptive integrator) is evaluated at |theta| and max(theta_r, 0), so the caller
    can extend the rates oddly, finite and pushing back towards 0, instead of meeting a NaN.
    """
    a_t = abs(theta_t)
    x = normal_factor(a_t, p[P_E0], p[P_A], p[P_VA]) + p[P_XADD]
    dr = 0.0
    if p[P_DYNAMIC] != 0.0:
        lam = max(theta_r, 0.0) / (p[P_Q] * a_t) if a_t > 0.0 else 0.0
        if p[P_DIM] == 3.0:
            b_t = bracket_t_3d(p[P_ETA0], p[P_COT], lam)
            b_r = bracket_r_3d(p[P_ETA0], p[P_COT], lam, p[P_Q])
        else:
            b_t, b_r = _brackets_2d(p[P_ETA0], p[P_COT], lam, p[P_Q])
        x += (p[P_CT] / p[P_CN]) * b_t
        dr = -(2.0 / p[P_NROT]) * p[P_CT] * b_r * coef * theta_t * math.sqrt(a_t)
    return (2.0 / p[P_DIM]) * p[P_CN] * x * coef, dr


@nb.njit(cache=True)
def homogeneous_rates(theta_t, theta_r, coef, p):
    """(dTheta_T/dt, dTheta_R/dt) [m^2/s^3] at one point; ``p`` from ``kernel_params()``.

    Same equations as ``Model.rates``; no input checks (see :func:`sink_coefficients`
    for negative trial values: the odd extension sign(theta) x rates(|theta|)).
    """
    b, dr = sink_coefficients(theta_t, theta_r, coef, p)
    return -b * theta_t * math.sqrt(abs(theta_t)), dr


@nb.njit(cache=True)
def rates_on_arrays(theta_t, theta_r, coef, p, out_t, out_r):
    """Apply :func:`homogeneous_rates` elementwise over flat arrays (a test and the numpy-free path)."""
    for i in range(theta_t.size):
        out_t[i], out_r[i] = homogeneous_rates(theta_t[i], theta_r[i], coef[i], p)


def constant_sink_coefficient(p):
    """b / coef when X is constant (constant e, no rotational state), else -1.

    Then dTheta_T/dt = -(b/coef) coef Theta^{3/2} with b/coef = (2/N) c_n X, and a solver can
    skip :func:`sink_coefficients` per cell. Same X as :func:`sink_coefficients`.
    """
    if p[P_A] != 0.0 or p[P_DYNAMIC] != 0.0:
        return -1.0
    return (2.0 / p[P_DIM]) * p[P_CN] * (normal_factor(1.0, p[P_E0], 0.0, 1.0) + p[P_XADD])


def collision_coefficient(phi, g0, d):
    """coef = phi g0 / (d sqrt(pi)) [1/m], so that K/(rho phi) = coef Theta^{3/2} (Eq. 21)."""
    return phi * g0 / (d * math.sqrt(math.pi))


def empty_params():
    return np.zeros(N_PARAMS)
