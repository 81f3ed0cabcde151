"""The coefficients of the rkl2 stepper beyond RKL2's own: its error constant, the Dormand-Prince
5(4) tableau, and the work constants of the step choice. RKL2's coefficients, stability interval
and stage count are continuum.discretisation.rkl2 (shared with the hydrodynamic level):

RKL2, the Runge-Kutta-Legendre method of second order (Meyer, Balsara & Aslam 2014, J. Comput.
Phys. 257, 594, Eqs. 16-18), for dY/dt = L(Y): with w1 = 4/(s^2 + s - 2), b_0 = b_1 = b_2 = 1/3,
b_j = (j^2 + j - 2)/(2 j (j + 1)), a_j = 1 - b_j,
    Y_1 = Y_0 + mu~_1 dt L(Y_0),                                       mu~_1 = b_1 w1,
    Y_j = mu_j Y_{j-1} + nu_j Y_{j-2} + (1 - mu_j - nu_j) Y_0 + mu~_j dt L(Y_{j-1}) + gamma~_j dt L(Y_0),
    mu_j = (2j - 1)/j b_j/b_{j-1},  nu_j = -(j - 1)/j b_j/b_{j-2},  mu~_j = mu_j w1,  gamma~_j = -a_{j-1} mu~_j,
and the step is Y_s (``rkl2_coefficients``; the passes that take it: stages.py). Its stability
polynomial a_s + b_s P_s(1 + w1 z) (P_s Legendre) is bounded by 1 on [-(s^2 + s - 2)/2, 0]
(``stability_bound``): s stages are stable for dt <= dt_expl (s^2 + s - 2)/4 with dt_expl =
2/rho forward Euler's limit, rho the operator's spectral bound. ``stages_for`` gives the least
s with dt rho <= cfl (s^2 + s - 2)/2; the stepper chooses it anew every step (sink.py's
:func:`~continuum.steppers.rkl2.sink.strang`), so s grows like sqrt(dt) and, as the gas cools,
shrinks like Theta^{1/4}. :func:`error_constant` is the s-stage step's local error constant
|1/6 - R_3(s)| (the history estimate's, estimators.py).

DP_A, DP_E: Dormand-Prince 5(4) (Dormand & Prince 1980, J. Comput. Appl. Math. 6, 19; dp5.py).
DP5_COST and RKL2_STEP_COST are the work of a DP5 step and of an RKL2 step beyond its stages, in
RKL2 stages, with which the loop chooses the cheaper step per unit time (dp5.py); they are
measured by benchmarks/bench_step_costs.py (docs/performance/rkl2.md).
"""

from __future__ import annotations

import numpy as np

from closures._compile import kernel


#: Dormand-Prince 5(4) (Dormand & Prince 1980, J. Comput. Appl. Math. 6, 19): the stages' matrix (row
#: 6 holds the fifth-order weights b, FSAL) and the weights of the error estimate b - b_hat
DP_A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1 / 5, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3 / 40, 9 / 40, 0.0, 0.0, 0.0, 0.0],
    [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0, 0.0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0, 0.0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0.0],
    [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84]])
DP_E = np.array([71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40])
#: DP5's stability interval on the negative real axis, [-DP5_STABILITY, 0] (its polynomial, computed)
DP5_STABILITY = 3.3065
#: the work of one DP5 step in RKL2 stages (six rates of the whole level and the stages' sums), and
#: that of an RKL2 step beyond its stages (its two sink steps, the rate at its end and the rkc
#: estimate), measured by benchmarks/bench_step_costs.py (docs/performance/rkl2.md)
DP5_COST = 14.5
RKL2_STEP_COST = 8.0


@kernel(inline="always")
def error_constant(s):
    """|1/6 - R_3(s)|: the local error of the s-stage RKL2 step on y' = z y is (R_3 - 1/6) z^3 + O(z^4),
    with 6 R_3 = b_s P_s\'\'\'(1) w1^3 = (2/3)(s - 2)(s + 3)/((s - 1)(s + 2)) (1/6 at s = 2, -> 1/18)."""
    return (1.0 - (2.0 / 3.0) * (s - 2.0) * (s + 3.0) / ((s - 1.0) * (s + 2.0))) / 6.0
