"""The coefficients of RKL2, the Runge-Kutta-Legendre method of second order (Meyer, Balsara &
Aslam 2014, J. Comput. Phys. 257, 594, Eqs. 16-18), shared by the conduction level's rkl2 stepper
(continuum.steppers.rkl2) and the hydrodynamic level's super-time-stepped diffusion
(continuum.discretisation.hydro_kernels). For dY/dt = L(Y), with w1 = 4/(s^2 + s - 2),
b_0 = b_1 = b_2 = 1/3, b_j = (j^2 + j - 2)/(2 j (j + 1)), a_j = 1 - b_j:
    Y_1 = Y_0 + mu~_1 dt L(Y_0),                                       mu~_1 = b_1 w1,
    Y_j = mu_j Y_{j-1} + nu_j Y_{j-2} + (1 - mu_j - nu_j) Y_0 + mu~_j dt L(Y_{j-1}) + gamma~_j dt L(Y_0),
    mu_j = (2j - 1)/j b_j/b_{j-1},  nu_j = -(j - 1)/j b_j/b_{j-2},  mu~_j = mu_j w1,  gamma~_j = -a_{j-1} mu~_j;
the step is Y_s, stable for dt rho <= (s^2 + s - 2)/2 (rho the operator's spectral bound).
"""

from __future__ import annotations

import math

from closures._compile import kernel

#: default most stages of one RKL2 step (dt rho <= cfl (s^2 + s - 2)/2 ~ 1.25e5 cfl at 500 stages)
MAX_STAGES = 500


def stability_bound(stages):
    """Largest dt * rho on the negative real axis for ``stages`` RKL2 stages: (s^2 + s - 2)/2."""
    return 0.5 * (stages * stages + stages - 2.0)


# -- RKL2 coefficients ----------------------------------------------------------------------
@kernel(inline="always")
def _b(j):
    return 1.0 / 3.0 if j < 2 else (j * j + j - 2.0) / (2.0 * j * (j + 1.0))


@kernel(inline="always")
def stages_for(dt_rho, cfl, max_stages):
    """The least s >= 2 with dt rho <= cfl (s^2 + s - 2)/2, or max_stages + 1 if more are needed."""
    x = dt_rho / cfl
    s = max(2, int(math.ceil(0.5 * (-1.0 + math.sqrt(9.0 + 8.0 * x)))))
    while 0.5 * (s * s + s - 2.0) < x:  # rounding of the square root
        s += 1
    return min(s, max_stages + 1)


@kernel(inline="always")
def rkl2_coefficients(j, s):
    """(mu_j, nu_j, mu~_j, gamma~_j) of stage j >= 2 of an s-stage RKL2 step (this module's docstring)."""
    w1 = 4.0 / (s * s + s - 2.0)
    bj, b1, b2 = _b(j), _b(j - 1), _b(j - 2)
    mu = (2.0 * j - 1.0) / j * bj / b1
    nu = -(j - 1.0) / j * bj / b2
    mut = mu * w1
    return mu, nu, mut, -(1.0 - b1) * mut
