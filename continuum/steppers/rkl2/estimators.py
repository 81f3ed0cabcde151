"""The error estimates of the rkl2 stepper: rkc (the default), step doubling, history, extrapolated,
and the DP5 step's embedded estimate, as compiled norms over the valid cells.

The accuracy contract, with every estimator: the accuracy is an error per unit time, the time
measured in local cooling times 1/r (r = the fastest local relaxation rate at the step's start,
b sqrt(Theta_T) or the spin relaxation; r = 1/s when nothing relaxes): a step is accepted when
    est <= accuracy r dt,
so that the relative error of the mean and of the field (L2) grows by at most about ``accuracy``
per cooling time, and a 10 times smaller accuracy gives a 10 times smaller error (dt ~
accuracy^{1/2}, global error ~ dt^2). The next step is dt 0.9 (accuracy r dt / est)^{1/2}, within
[0.2, 4] dt. A step whose conduction stage produced a non-positive temperature is rejected and
halved (RKL2 is not positivity-preserving for steep fronts); nothing is clipped. (The loop that
applies this: loop.py.)

Estimator "rkc" (the default, :func:`rkc_estimate`): the step is taken once, and its local error
estimated from the rates at its two ends, the one-evaluation estimate of the Runge-Kutta-Chebyshev
codes (Sommeijer, Shampine & Verwer 1998, J. Comput. Appl. Math. 88, 315, Eq. 2.4),
    e = (12 (y_0 - y_1) + 6 dt (f_0 + f_1))/15,      f = dy/dt of the whole conduction level,
which vanishes for a cubic y(t) and measures dt^3 d^3y/dt^3 (the trapezoidal rule's defect: the
local error scale of any second-order step, conduction, splitting and sink together; f_1 is the
next step's f_0, so one evaluation per step: the rate and the estimate are counted as two stages
in ``info["stages"]``). f is rate.py's :func:`~continuum.steppers.rkl2.rate.full_rate`. It is
taken in U = Theta^{-1/2}, in which the Haff flow of the exact sink step is linear (its third
derivative, on which this solver makes no error, would otherwise dominate e), and mapped back,
dTheta = -2 Theta^{3/2} dU (Theta_R likewise where it is positive at both ends, else in Theta_R
itself):
    est = max(||e||_2/||Theta_1||_2, |sum e|/sum Theta_1, the same for Theta_R).
Because f_1 is the true rate, e sees the splitting error of a quasi-steady balance of sink and
conduction at a thermal wall (Strang's fixed point is not the rate's zero), which the history
estimate below cannot. Unlike doubling it reads a stiff component that RKL2 leaves undamped as an
error (through 6 dt f), so a start out of balance (a jump at a thermal wall) is taken with short
steps. No step is refused for an estimate at its round-off level: a step is accepted once est <=
16 eps (1 + dt rho) (RKC_ROUNDOFF; the rates' round-off is eps rho Theta), so that a tolerance
below the estimate's round-off cannot drive dt to zero.

Estimator "doubling" (an option): every step is taken once with dt and once as two steps of
dt/2; for a second-order method the difference d of the two results (:func:`difference`) is 3/4
of the full step's local error and 3 times that of the two half steps, which are kept:
    est = max(||d||_2/||Theta||_2, |sum d|/sum Theta, the same for Theta_R) / 3.
Step doubling measures the whole split step as well. It costs about 1 + 2/sqrt(2) = 2.4 times the
stages of a single step (the half steps need about 1/sqrt(2) of the stages). With constant X the
sink step is the exact Haff flow, so the two sink steps where the halves meet are taken as one,
S(h/4) S(h/4) = S(h/2) to round-off (5 sink passes per doubled step instead of 6); with a varying
X they are not merged (its second-order sink step is not a flow, and merging would change the
halves' error constant, on which d/3 rests). An embedded RKL1/RKL2 pair would see only the
conduction part and, with stiff modes that RKL damps only to |R| <= 1, a first-order companion's
error is not the method's.

Estimator "history" (an option, :func:`history_estimate`): the step is taken once, and its local
error estimated from the history of the accepted steps: e = c |1/6 - R_3(s)| h^3 g[m0, m1, m2],
the second divided difference of the steps' mean rates g = increment/h at their midpoints
(:func:`rates`: the conduction's increment alone when the sink is exact, constant X; the whole
increment otherwise), |1/6 - R_3(s)| the s-stage RKL2 error constant (1/6 at s = 2, -> 1/18;
tableau.error_constant), and c calibrated on line: every CHECK_EVERY accepted steps one step is
taken by step doubling and c = the larger of the last two ratios doubling/history (HISTORY_FACTOR
the factor before the first calibration). It does not bind by the accuracy's factor as the
default does, and it cannot see the splitting error of a quasi-steady balance of sink and
conduction (a thermal wall: constant conduction increments, zero estimate), which only the
calibration catches.

Estimator "extrapolated" (an option, :func:`extrapolate`): step doubling, but each accepted step
keeps Richardson's local extrapolation (4 F_half - F_full)/3 of the two half steps (unless a value
would be non-positive, then the halves). The step sizes come from the same estimate (of the plain
halves), so the setting becomes a bound, but no longer measures the error: that the error binds by
the setting (tests/test_rkl2.py's accuracy-binds test) is the contract of the default.

Where the sink has a gradient normal to a zero-flux wall (box_3d: phi falls along z), the
splitting's error concentrates in the last cells at the wall: the sink's increment has a normal
slope that the zero-flux wall does not allow, the order reduction of diffusion-reaction splitting
at boundaries (Hundsdorfer & Verwer 2003, ch. IV; Einkemmer & Ostermann, SIAM J. Sci. Comput. 38,
2016: order 1.5 at Neumann walls). It is a real error that weighs little in L2 and does not
accumulate, and no estimate discounts it: on such scenes the same accuracy takes more steps on a
finer grid, although the error of a fixed step does not depend on the grid, and the setting is
conservative on fine grids (measured with step doubling: docs/performance/rkl2.md).

DP5's embedded estimate (:func:`dp_error`, fifth minus fourth order, h sum_m DP_E[m] k_m) is
taken in U and mapped back as the rkc estimate (Theta_R in itself); dp5.py.

Measured errors, costs and step counts of the estimators: docs/performance/rkl2.md.
"""

from __future__ import annotations

import math

import numpy as np

from closures._compile import kernel

from continuum.discretisation.floatbits import ERROR_MODEL, FASTMATH
from continuum.steppers.rkl2.tableau import DP_E, error_constant

#: the history estimate's calibration factor before its first calibration (module docstring)
HISTORY_FACTOR = 1.0
#: the history estimate is calibrated by a step-doubling step after every CHECK_EVERY accepted steps
CHECK_EVERY = 4
#: the error estimators
ESTIMATORS = {"doubling": 0, "history": 1, "extrapolated": 2, "rkc": 3}

#: the rkc estimate's round-off level per unit of dt rho (16 machine epsilons)
RKC_ROUNDOFF = 16 * 2.220446049250313e-16


@kernel
def difference(Fa, Fb, Ra, Rb, vidx, rot):
    """max(||a - b||_2/||b||_2, |sum(a - b)|/sum b) over the valid cells, and the same of Theta_R."""
    d2, y2, d1, y1 = 0.0, 0.0, 0.0, 0.0
    for c in range(vidx.size):
        f = vidx[c]
        d = Fa[f] - Fb[f]
        d2 += d * d
        d1 += d
        y2 += Fb[f] * Fb[f]
        y1 += Fb[f]
    e = max(math.sqrt(d2 / y2), abs(d1) / y1)
    if rot:
        d2, y2, d1, y1 = 0.0, 0.0, 0.0, 0.0
        for c in range(Ra.size):
            d = Ra[c] - Rb[c]
            d2 += d * d
            d1 += d
            y2 += Rb[c] * Rb[c]
            y1 += Rb[c]
        if y2 > 0.0:
            e = max(e, math.sqrt(d2 / y2), abs(d1) / y1)
    return e


@kernel
def rates(g, Fn, Fo, D, h, vidx, total):
    """g = the step's mean rate of change over the valid cells: (Fn - Fo)/h (``total``) or D/h
    (the conduction's increment D alone)."""
    ih = 1.0 / h
    if total:
        for c in range(vidx.size):
            g[c] = (Fn[vidx[c]] - Fo[vidx[c]]) * ih
    else:
        for c in range(vidx.size):
            g[c] = D[c] * ih


@kernel
def _second_difference_norm(g2, g1, g0, m2, m1, m0, scale, Y, vidx, compact):
    """max(||e||_2/||Y||_2, |sum e|/sum Y) of e = scale g[m0, m1, m2] (second divided difference of the
    rates g at the midpoints m0 < m1 < m2) over the valid cells (Y full layout, or compact)."""
    a, b = 1.0 / (m2 - m1), 1.0 / (m1 - m0)
    k = scale / (m2 - m0)
    e2, y2, e1, y1 = 0.0, 0.0, 0.0, 0.0
    for c in range(g2.size):
        e = ((g2[c] - g1[c]) * a - (g1[c] - g0[c]) * b) * k
        y = Y[c] if compact else Y[vidx[c]]
        e2 += e * e
        e1 += e
        y2 += y * y
        y1 += y
    if y2 <= 0.0:
        return 0.0
    return max(math.sqrt(e2 / y2), abs(e1) / y1)


@kernel
def history_estimate(F1, F, R1, R, D, h, mid, mp1, mp2, s, g, gp1, gp2, q, qp1, qp2, vidx, ridx, total, rot):
    """The uncalibrated history estimate of the step F -> F1 of length h (module docstring); writes
    the step's rates into g (and q, Theta_R)."""
    rates(g, F1, F, D, h, vidx, total)
    est = _second_difference_norm(g, gp1, gp2, mid, mp1, mp2, h * h * h, F1, vidx, False)
    if rot:
        rates(q, R1, R, D, h, ridx, True)
        est = max(est, _second_difference_norm(q, qp1, qp2, mid, mp1, mp2, h * h * h, R1, ridx, True))
    return est * error_constant(s)


@kernel
def extrapolate(F3, F1, R3, R1, vidx, rot):
    """F3 <- (4 F3 - F1)/3 over the valid cells (and R3 of Theta_R): Richardson's local
    extrapolation of the two half steps; left unchanged (False) if any value would be non-positive."""
    for c in range(vidx.size):
        if not (4.0 * F3[vidx[c]] - F1[vidx[c]] > 0.0):
            return False
    if rot:
        for c in range(R3.size):
            if not (4.0 * R3[c] - R1[c] >= 0.0):
                return False
    for c in range(vidx.size):
        f = vidx[c]
        F3[f] = (4.0 * F3[f] - F1[f]) / 3.0
    if rot:
        for c in range(R3.size):
            R3[c] = (4.0 * R3[c] - R1[c]) / 3.0
    return True


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _rkc_plain(y0, y1, f0, f1, h):
    """The one-evaluation error estimate of the step y0 -> y1 of length h with the rates f0, f1 at
    its ends (Sommeijer, Shampine & Verwer 1998, J. Comput. Appl. Math. 88, 315, Eq. 2.4)."""
    return (12.0 * (y0 - y1) + 6.0 * h * (f0 + f1)) / 15.0


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _row_rkc(EU, U, U1, V, V1, h):
    """One row of the rkc estimate of U (:func:`_rkc_plain`; row slices)."""
    for j in range(EU.size):
        EU[j] = _rkc_plain(U[j], U1[j], V[j], V1[j], h)


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _row_dp_e(EU, V, K1, K2, K3, K4, V1, q0, q2, q3, q4, q5, q6):
    """One row of DP5's embedded estimate of U, h sum_m DP_E[m] k_m (q = h DP_E; DP_E[1] = 0)."""
    for j in range(EU.size):
        EU[j] = q0 * V[j] + q2 * K1[j] + q3 * K2[j] + q4 * K3[j] + q5 * K4[j] + q6 * V1[j]


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _row_u_sums(Y1, U1, EU):
    """One row's sums (e^2, e, Theta_1^2, Theta_1) of the error EU of U = Theta^{-1/2} mapped back to
    Theta, e = -2 Theta^{3/2} EU (Theta^{3/2} = Theta_1/U_1)."""
    e2, e1, y2, y1 = 0.0, 0.0, 0.0, 0.0
    for j in range(Y1.size):
        y = Y1[j]
        e = -2.0 * EU[j] * y / U1[j]
        e2 += e * e
        e1 += e
        y2 += y * y
        y1 += y
    return e2, e1, y2, y1


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _u_error_norm(F1, U, U1, V, V1, K, h, rows, dp):
    """max(||e||_2/||Theta_1||_2, |sum e|/sum Theta_1) over the valid cells of an error of U =
    Theta^{-1/2} mapped back to Theta (:func:`_row_u_sums`): the rkc estimate of the step (U, V)
    -> (U1, V1), or with ``dp`` DP5's embedded estimate (its rates V, K, V1)."""
    sa, sb, a0, a1, b0, b1, c1 = rows
    w = c1 - 1
    E = np.empty(w)
    q0, q2, q3, q4, q5, q6 = h * DP_E[0], h * DP_E[2], h * DP_E[3], h * DP_E[4], h * DP_E[5], h * DP_E[6]
    e2, y2, e1, y1 = 0.0, 0.0, 0.0, 0.0
    for a in range(a0, a1):
        for b in range(b0, b1):
            f = a * sa + b * sb + 1
            if dp:
                _row_dp_e(E, V[f:f + w], K[1][f:f + w], K[2][f:f + w], K[3][f:f + w], K[4][f:f + w], V1[f:f + w],
                          q0, q2, q3, q4, q5, q6)
            else:
                _row_rkc(E, U[f:f + w], U1[f:f + w], V[f:f + w], V1[f:f + w], h)
            a2, a1_, b2, b1_ = _row_u_sums(F1[f:f + w], U1[f:f + w], E)
            e2 += a2
            e1 += a1_
            y2 += b2
            y1 += b1_
    return max(math.sqrt(e2 / y2), abs(e1) / y1)


@kernel(error_model=ERROR_MODEL)
def _r_error_norm(R, R1, FR, FR1, KR, h, dp):
    """max(||e||_2/||Theta_R1||_2, |sum e|/sum Theta_R1) of an error e of Theta_R (compact; 0 where
    Theta_R vanishes): the rkc estimate of the step (R, FR) -> (R1, FR1), in Theta_R^{-1/2} where
    Theta_R is positive at both ends (it follows Theta_T), else in Theta_R itself; or with ``dp``
    DP5's embedded estimate h sum_m DP_E[m] k_m (rates FR, KR, FR1) in Theta_R itself."""
    e2, y2, e1, y1 = 0.0, 0.0, 0.0, 0.0
    for c in range(R1.size):
        r0, r1 = R[c], R1[c]
        if dp:
            e = h * (DP_E[0] * FR[c] + DP_E[2] * KR[1, c] + DP_E[3] * KR[2, c] + DP_E[4] * KR[3, c]
                     + DP_E[5] * KR[4, c] + DP_E[6] * FR1[c])
        elif r0 > 0.0 and r1 > 0.0:
            u0, u1 = 1.0 / math.sqrt(r0), 1.0 / math.sqrt(r1)
            e = -2.0 * _rkc_plain(u0, u1, -0.5 * u0 * u0 * u0 * FR[c], -0.5 * u1 * u1 * u1 * FR1[c], h) * r1 / u1
        else:
            e = _rkc_plain(r0, r1, FR[c], FR1[c], h)
        e2 += e * e
        e1 += e
        y2 += r1 * r1
        y1 += r1
    return max(math.sqrt(e2 / y2), abs(e1) / y1) if y2 > 0.0 else 0.0


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def rkc_estimate(F1, U, U1, V, V1, R, R1, FR, FR1, h, rows, rot):
    """max(||e||_2/||Theta_1||_2, |sum e|/sum Theta_1) over the valid cells of the rkc estimate e of
    Theta_T: :func:`_rkc_plain` taken in U = Theta^{-1/2}, in which the Haff flow is linear (the exact
    sink step is not counted as an error), mapped back by dTheta = -2 Theta^{3/2} dU; and the same of
    Theta_R, in Theta_R^{-1/2} where Theta_R is positive at both ends of the step (it follows
    Theta_T), else in Theta_R itself."""
    est = _u_error_norm(F1, U, U1, V, V1, np.zeros((5, 0)), h, rows, False)
    if rot:
        est = max(est, _r_error_norm(R, R1, FR, FR1, np.zeros((5, 0)), h, False))
    return est


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def dp_error(F1, U1, V, K, V1, R1, FR, KR, FR1, h, rows, rot):
    """max(||e||_2/||Theta_1||_2, |sum e|/sum Theta_1) of DP5's embedded estimate e = h sum_m DP_E[m] k_m
    (fifth minus fourth order), taken in U = Theta^{-1/2} and mapped back, dTheta = -2 Theta^{3/2} dU
    (the rates k: V, K[0..4], V1 at the end, FSAL); the same of Theta_R (in Theta_R itself)."""
    est = _u_error_norm(F1, V, U1, V, V1, K, h, rows, True)  # (U: not read by DP5's estimate)
    if rot:
        est = max(est, _r_error_norm(R1, R1, FR, FR1, KR, h, True))
    return est
