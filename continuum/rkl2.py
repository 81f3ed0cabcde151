"""A second-order, long-step solver for the conduction level: RKL2 super-time-stepping, Strang split.

One step of length dt is the Strang splitting
    S(dt/2) D(dt) S(dt/2)
of the local sink S (no transport: closures.kernels.local_sink_step, second order and positive for
any step: the exact Haff step with the sink coefficient at the midpoint for Theta_T, the exact
exponential step of dTheta_R/dt = P - D Theta_R with P, D >= 0 for Theta_R; with constant X the
Haff step closures.kernels.haff_step, exact) and the conduction D,
    dTheta/dt = inv_cap sum_faces +-k_f (psi_b - psi_a)       (stencils.py's flux, psi = (2/3) Theta^{3/2}),
integrated by the Runge-Kutta-Legendre method of second order (RKL2; Meyer, Balsara & Aslam 2014,
J. Comput. Phys. 257, 594, Eqs. 16-18): with w1 = 4/(s^2 + s - 2), b_0 = b_1 = b_2 = 1/3,
b_j = (j^2 + j - 2)/(2 j (j + 1)), a_j = 1 - b_j,
    Y_1 = Y_0 + mu~_1 dt L(Y_0),                                       mu~_1 = b_1 w1,
    Y_j = mu_j Y_{j-1} + nu_j Y_{j-2} + (1 - mu_j - nu_j) Y_0 + mu~_j dt L(Y_{j-1}) + gamma~_j dt L(Y_0),
    mu_j = (2j - 1)/j b_j/b_{j-1},  nu_j = -(j - 1)/j b_j/b_{j-2},  mu~_j = mu_j w1,  gamma~_j = -a_{j-1} mu~_j,
and D(dt) Y_0 = Y_s. Its stability polynomial a_s + b_s P_s(1 + w1 z) (P_s Legendre) is bounded by
1 on [-(s^2 + s - 2)/2, 0]: s stages are stable for dt <= dt_expl (s^2 + s - 2)/4 with dt_expl =
2/rho forward Euler's limit. rho = lam_hat sqrt(Theta_max) is the conduction operator's spectral
bound of continuum.fused (lam_hat = max inv_cap kappa_hat sum_axes 4/dx^2; Theta_max the largest
temperature of the step's start or of a thermal wall), and s is the least number of stages with
dt rho <= cfl (s^2 + s - 2)/2, chosen anew every step (so s grows like sqrt(dt) and, as the gas
cools, shrinks like Theta^{1/4}).

The conduction's time (``haff_conduction=True``, the default; constant X only): D runs over
    dt_c = dt haff_conduction_time(y),   y = c_m dt,   c_m = b_const max(coef) sqrt(Theta_max)/2,
with Theta_max the largest temperature of D's start (the state after the first half sink:
the step's midpoint in cooling) and closures.kernels.haff_conduction_time(y) = 2 artanh(y/2)/y
= 1 + y^2/12 + ... the mean of sqrt(Theta) over a Haff interval in units of its midpoint value.
Plain Strang freezes the conductivity kappa_hat sqrt(Theta) at its midpoint value while the gas
cools through the step; a mode on a uniform background then decays by the exact sink factor
(the two half sinks) but by exp(-lambda sqrt(Theta_m) dt) instead of exp(-lambda int sqrt(Theta)
dt); with dt_c the splitting error of the linearised step vanishes (sink and conduction are
then multiples of sqrt(Theta(t)) and commute). dt_c - dt = O(dt^3): the step stays second order,
conservative (one factor for every face) and positive (the stages are chosen for dt_c). Measured
on the 64^2 hot spot (benchmarks/bench_error_budget.py): the steps after the mean fell 100-fold,
a few cooling times each, made 65 % of the final L2 error with plain Strang, 85 % of it this
splitting error and 99 % in the |k| = 1 mode; with dt_c the L2 error falls 1.5-4.5x at every
accuracy for the same steps (cooled 1000-fold, accuracy 0.01: 7.5e-5 against 2.1e-4). With a varying X (Model II, e(v)) the
sink is not Haff's flow and dt_c = dt.

Error control (``adaptive=True``, the default), estimator "rkc" (the default): the step is taken
once, and its local error estimated from the rates at its two ends, the one-evaluation estimate of
the Runge-Kutta-Chebyshev codes (Sommeijer, Shampine & Verwer 1998, J. Comput. Appl. Math. 88,
315, Eq. 2.4),
    e = (12 (y_0 - y_1) + 6 dt (f_0 + f_1))/15,      f = dy/dt of the whole conduction level,
which vanishes for a cubic y(t) and measures dt^3 d^3y/dt^3 (the trapezoidal rule's defect: the
local error scale of any second-order step, conduction, splitting and sink together; f_1 is the
next step's f_0, so one evaluation per step: with the estimate about two stages' work, counted
so in ``info["stages"]``). It is taken in U = Theta^{-1/2}, in which the Haff flow of the exact
sink step is linear (its third derivative, on which this solver makes no error, would otherwise
dominate e: measured, 100-300x over-estimates on the cooling hot spot), and mapped back, dTheta
= -2 Theta^{3/2} dU (Theta_R likewise where it is positive at both ends, else in Theta_R itself):
    est = max(||e||_2/||Theta_1||_2, |sum e|/sum Theta_1, the same for Theta_R).
Because f_1 is the true rate, e sees the splitting error of a quasi-steady balance of sink and
conduction at a thermal wall (Strang's fixed point is not the rate's zero), which the history
estimate below cannot. On the trajectory of the 64^2 hot spot (accuracy 1e-3) it over-estimates
the single step's true local error (against 16 substeps) by 1.5-4x, the more as the spot smooths
out. Measured against step doubling (same settings, same run; stages = the work): 64^2 hot spot
cooled 100-fold, accuracy 0.1 / 1e-3 / 1e-4 / 1e-6: rkc 115 / 275 / 539 / 3403 stages for L2
errors 1.1e-3 / 9.9e-5 / 1.8e-5 / 2.8e-7, doubling 226 / 340 / 528 / 2202 for 4.5e-4 / 1.4e-4 /
3.0e-5 / 7.8e-7 (at equal error rkc is the cheaper at every accuracy). On the scenes at the
default 1e-4 (whole runs, shortest of 3; RKL2 steps only, before the DP5 steps below) it took
0.81 / 1.15 / 0.92 / 0.60x the time of doubling on hot_spot / steel_cell / column / box_3d for
errors 3.8 / 0.67 / 1.2 / 0.86x doubling's (steel_cell, Model II: its rate runs cell by cell
through the closures' local rates, and the Theta_R estimate is not vectorised). Its errors bind
by 5.9-9.4x per decade on the 16^2 hot spot (doubling 4.2-9.6x); with 5 % noise on the 64^2 hot
spot it rejects 3 steps and its errors are those without noise. Unlike doubling it reads a
stiff component that RKL2 leaves undamped as an error (through 6 dt f), so a start out of
balance (column's jump at its thermal wall) is taken with short steps; there, at accuracy 1e-8,
the tolerance fell below the estimate's round-off and dt went to zero, so a step is accepted
once est <= 16 eps (1 + dt rho) (RKC_ROUNDOFF; the rates' round-off is eps rho Theta).

Short steps (``high_order=True``, the default, with the rkc estimate): a second-order step pays
for a tight setting with many short steps, where super-stepping gains nothing (64^2 hot spot at
accuracy 1e-8: 8055 RKL2 steps, 14x forward Euler's count, 5x slower than py-pde's adaptive RK).
So each step is the cheaper per unit time of
  - the RKL2 step at the rkc controller's dt: cost s(dt) + RKL2_STEP_COST stages, and
  - a Dormand-Prince 5(4) step (Dormand & Prince 1980; DP_A, DP_E, FSAL) of the whole level
    unsplit (_full_rate: conduction plus the local sink) at DP5's own controller step, capped at
    its stability limit cfl DP5_STABILITY/(rho + r): cost DP5_COST stages
(the costs per cell measured by benchmarks/bench_step_costs.py). DP5 integrates U = Theta^{-1/2}
(in which the constant-X Haff flow is linear: DP5 is exact on it, as the exact sink step is) and
Theta_R; Theta = U^{-2} is positive whenever U is, and a stage whose U is not positive and finite
(or whose Theta_R is negative) rejects the step (halved; nothing is clipped). Its embedded
estimate (fifth minus fourth order, mapped to Theta as the rkc estimate) is accepted when est <=
accuracy r dt; its next step is dt 0.9 (tol/est)^{1/4} within [0.2, 4] dt. After a DP5 step the
rkc estimate over the same step (both ends and their rates are there) gives the RKL2 step the
trajectory allows (within [0.2, 10] h), so both proposals are known; while RKL2 steps, DP5's last
proposal grows by 1.2 per step (its stability limit when none is known). On long-step scenes
(fine grids, loose settings) DP5 never wins; where it does it is at its stability limit, and its
error lies far below the setting: the setting stays a bound but no longer binds by its factor
(16^2 hot spot to t = 2 s, L2 errors at accuracy 1e-4 / 1e-5 / 1e-6: 1.7e-5 / 7.7e-7 / 2.5e-10
with DP5 steps allowed, 1.9e-5 / 2.6e-6 / 3.1e-7 for RKL2 alone, which the accuracy-binds test
measures with high_order=False). Measured on the hot spot cooled 100-fold (the work-precision
CSVs of docs/performance, a core alone): 64^2 at accuracy 1e-8, 317 steps, all DP5, L2 2.6e-11 in
15 ms (py-pde's adaptive RK 0.111 s for 5.6e-9; with another benchmark on the other core: 82 ms,
and RKL2 alone 8055 steps, 3.3e-9 in 1.34 s); 128^2 at 1e-8, 1261 steps, 8.6e-10 in 0.21 s (loaded,
plain Strang: 1.16 s, RKL2 alone 5.84 s for 3.1e-9). On 256^2 DP5 enters below accuracy
1e-6, on 512^2 hardly at all. Not in the choice: estimator "extrapolated", which on 128^2-256^2
between 1e-6 and 1e-8 is 1.0-1.9x faster at equal error (1.6-2.9x before haff_conduction).

Estimator "doubling" (an option; the default before): every step is taken once with dt and once
as two steps of dt/2; for a second-order method the difference d of the two results is 3/4 of the
full step's local error and 3 times that of the two half steps, which are kept:
    est = max(||d||_2/||Theta||_2, |sum d|/sum Theta, the same for Theta_R) / 3.
Step doubling measures the whole split step as well (along the hot spot's trajectory d/3 equals
the kept halves' true local error to 10 %). It costs about 1 + 2/sqrt(2) = 2.4 times the stages
of a single step (the half steps need about 1/sqrt(2) of the stages). With constant X the sink
step is the exact Haff flow, so the two sink steps where the halves meet are taken as one,
S(h/4) S(h/4) = S(h/2) to round-off (5 sink passes per doubled step instead of 6); with a varying
X they are not merged (its second-order sink step is not a flow, and merging would change the
halves' error constant, on which d/3 rests). An embedded RKL1/RKL2 pair would see only the
conduction part and, with stiff modes that RKL damps only to |R| <= 1, a first-order companion's
error is not the method's.

With every estimator the accuracy is an error per unit time, the time measured in local cooling
times 1/r (r = the fastest local relaxation rate at the step's start, b sqrt(Theta_T) or the spin
relaxation; r = 1/s when nothing relaxes): a step is accepted when
    est <= accuracy r dt,
so that the relative error of the mean and of the field (L2) grows by at most about ``accuracy``
per cooling time, and a 10 times smaller accuracy gives a 10 times smaller error (dt ~
accuracy^{1/2}, global error ~ dt^2). The next step is dt 0.9 (accuracy r dt / est)^{1/2}, within
[0.2, 4] dt. A step whose conduction stage produced a non-positive temperature is rejected and
halved (RKL2 is not positivity-preserving for steep fronts); nothing is clipped. Each stepper
call starts from a step computed from the state alone, so a resumed run takes the same steps.

Where the sink has a gradient normal to a zero-flux wall (box_3d: phi falls along z), the same
accuracy takes more steps on a finer grid, although the error of a fixed step does not depend on
the grid. Measured on box_3d to t = 1 s (Model II, conduction level; against rkl2 extrapolated at
1e-7 on the same grid): fixed dt = 0.04 / 0.02 / 0.01 / 0.005 s gives the mean error 3.9e-3 /
1.0e-3 / 2.6e-4 / 6.7e-5 on 16^3 and on 32^3 alike (second order), while accuracy 1e-4 takes 55 /
89 / 162 steps on 16^3 / 32^3 / 64^3 for errors 1.7e-4 / 5.1e-5 / 1.7e-5 (64^3: against rkl2 at
1e-5). The doubling difference d is there concentrated in the last two or three cells at the dilute
wall (sign-alternating, 100 times its interior value): the sink's increment has a normal slope that
the zero-flux wall does not allow, the order reduction of diffusion-reaction splitting at
boundaries (Hundsdorfer & Verwer 2003, ch. IV; Einkemmer & Ostermann, SIAM J. Sci. Comput. 38,
2016: order 1.5 at Neumann walls). It is a real error (the final field's error in the wall cell is
5 times its neighbours') that weighs little in L2 and does not accumulate. Discounting it (two
passes of a local average over d before its norm) took 18 % fewer steps on 32^3 for a 1.6 times
larger error, no gain in error per cost, so the estimate counts it: on such scenes the setting is
conservative on fine grids (measured with step doubling).

``estimator="history"`` (an option, not the default): the step is taken once, and its local
error estimated from the history of the accepted steps: e = c |1/6 - R_3(s)| h^3 g[m0, m1, m2],
the second divided difference of the steps' mean rates g = increment/h at their midpoints (the
conduction's increment alone when the sink is exact, constant X; the whole increment otherwise),
|1/6 - R_3(s)| the s-stage RKL2 error constant (1/6 at s = 2, -> 1/18; error_constant), and c
calibrated on line: every CHECK_EVERY = 4 accepted steps one step is taken by step doubling and
c = the larger of the last two ratios doubling/history. Measured: 64^2 hot spot cooled 100-fold,
1.3-1.9x faster than step doubling at the same accuracy setting (errors 1.3-3x larger); but it
does NOT bind by the expected factor (error ratios 3.7-6.7 per decade of accuracy on the 16^2
hot spot, against 5-20 for doubling), and it cannot see the splitting error of a quasi-steady
balance of sink and conduction (a thermal wall: constant conduction increments, zero estimate),
which only the calibration catches (1D/3D wall scene at accuracy 1e-5: L2 error 2.3-3.0e-6
against 6.9e-7 with doubling, for 8 % more stages).

``estimator="extrapolated"`` (an option): step doubling as the default, but each accepted step
keeps Richardson's local extrapolation (4 F_half - F_full)/3 of the two half steps (unless a value
would be non-positive, then the halves). The step sizes come from the same estimate (of the plain
halves), so the setting becomes a bound: measured on the 64^2 hot spot cooled 100-fold, L2 errors
1.8e-5 / 1.2e-6 / 1.0e-7 / 2.7e-8 at accuracy 1e-3 / 1e-4 / 1e-5 / 1e-6 against 1.4e-4 / 3.0e-5 /
5.7e-6 / 7.8e-7 for the plain halves, for the same steps and cost (so 1e-6 costs about as much as
1e-4 did). It is not the default because the setting then no longer measures the error (the
accuracy-binds test's 5-20x per decade is the contract of the default).

The stages run row by row over a contiguous last axis (_rkl2_rows): each stage writes the new
values and their psi in one pass through a row buffer (one store array per loop, so that LLVM
vectorises), the ghosts and their psi are filled after; with uniform coefficients (G's flag) from
the scalar conductances, else from the faces' own (the same operator as the flat loop's
_conduction). The flat loop (_rkl2) is 2.5-4x slower per stage (it does not vectorise) and is kept
as the independent form the row kernels are tested against. With uniform coefficients and
constant X the sink runs over the same rows (_sink_rows: branch-free, bit-pattern extrema as in
continuum.fused; 4.3 against 14-20 ns per cell for the indexed _sink).

With ``adaptive=False`` the given dt is taken as one Strang step each (no doubling, no error
estimate), with the stages chosen from the stiffness as above; a step that would need more than
``max_stages`` stages, or one that produced a non-positive temperature, raises SolverFailure.

The arrays are kept in the full (ghost-padded) layout, flattened: one compiled loop serves 1D, 2D
and 3D (a missing axis has stride 0 and contributes psi - psi = 0), the stage loop is branch-free
over contiguous memory (a select keeps ghost positions at 0) and vectorises; the ghost cells are
one gather from the walls' linear forms Theta_g = alpha Theta_i + beta (FieldProblem.ghosts).
The sink runs over the valid cells only (index list), where it also checks positivity.
"""

from __future__ import annotations

import math

import numpy as np

from closures._compile import kernel
from closures.conductivity import flux_potential
from closures.kernels import haff_conduction_time, haff_rate, haff_step, homogeneous_rates, local_sink_step

from .field import SolverFailure, controller_dt
from .fused import (ERROR_MODEL, FASTMATH, INF_BITS, FusedSolver, _bits, _from_bits, _is_uniform,
                    conduction_bound_hat, start_rate)

#: the history estimate's calibration factor (module docstring)
HISTORY_FACTOR = 1.0
#: the history estimate is calibrated by a step-doubling step after every CHECK_EVERY accepted steps
CHECK_EVERY = 4
#: the error estimators
ESTIMATORS = {"doubling": 0, "history": 1, "extrapolated": 2, "rkc": 3}

#: the rkc estimate's round-off level per unit of dt rho (16 machine epsilons)
RKC_ROUNDOFF = 16 * 2.220446049250313e-16

#: default most stages of one RKL2 step (dt rho <= cfl (s^2 + s - 2)/2 ~ 1.25e5 cfl at 500 stages)
MAX_STAGES = 500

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
#: estimate): middles of 6 measurements of benchmarks/bench_step_costs.py (64^2-256^2 hot spot)
#: (11-17 and 5-9 stages: the crossover is not sharp)
DP5_COST = 14.5
RKL2_STEP_COST = 8.0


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
    """(mu_j, nu_j, mu~_j, gamma~_j) of stage j >= 2 of an s-stage RKL2 step (module docstring)."""
    w1 = 4.0 / (s * s + s - 2.0)
    bj, b1, b2 = _b(j), _b(j - 1), _b(j - 2)
    mu = (2.0 * j - 1.0) / j * bj / b1
    nu = -(j - 1.0) / j * bj / b2
    mut = mu * w1
    return mu, nu, mut, -(1.0 - b1) * mut


@kernel(inline="always")
def error_constant(s):
    """|1/6 - R_3(s)|: the local error of the s-stage RKL2 step on y' = z y is (R_3 - 1/6) z^3 + O(z^4),
    with 6 R_3 = b_s P_s\'\'\'(1) w1^3 = (2/3)(s - 2)(s + 3)/((s - 1)(s + 2)) (1/6 at s = 2, -> 1/18)."""
    return (1.0 - (2.0 / 3.0) * (s - 2.0) * (s + 3.0) / ((s - 1.0) * (s + 2.0))) / 6.0


# -- passes over the flat, ghost-padded arrays -----------------------------------------------
@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _ghosts_and_psi(Y, psi, gidx, gsrc, galpha, gbeta):
    """Ghost cells of Y from the walls' linear forms, then psi = flux potential of every cell."""
    for g in range(gidx.size):
        Y[gidx[g]] = galpha[g] * Y[gsrc[g]] + gbeta[g]
    for f in range(Y.size):
        psi[f] = flux_potential(Y[f])


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _conduction(psi, f, K0, K1, K2, s0, s1, s2):
    p = psi[f]
    return (K0[f + s0] * (psi[f + s0] - p) - K0[f] * (p - psi[f - s0])
            + K1[f + s1] * (psi[f + s1] - p) - K1[f] * (p - psi[f - s1])
            + K2[f + s2] * (psi[f + s2] - p) - K2[f] * (p - psi[f - s2]))


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _conduction_uniform(psi, f, k0, k1, k2, s0, s1, s2):
    p = psi[f]
    return (k0 * (psi[f + s0] + psi[f - s0] - 2.0 * p) + k1 * (psi[f + s1] + psi[f - s1] - 2.0 * p)
            + k2 * (psi[f + s2] + psi[f - s2] - 2.0 * p))


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _first_stage(psi, Y0, L0, out, K0, K1, K2, icap, valid, st, uni, mut_dt):
    """L0 = L(Y0) and Y_1 = Y0 + mu~_1 dt L0 (0 at ghost positions)."""
    s0, s1, s2 = st[0], st[1], st[2]
    lo, hi = s0, Y0.size - s0
    if uni:
        k0, k1, k2, ic = K0[0], K1[0], K2[0], icap[0]
        for f in range(lo, hi):
            v = ic * _conduction_uniform(psi, f, k0, k1, k2, s0, s1, s2)
            L0[f] = v
            out[f] = Y0[f] + mut_dt * v if valid[f] else 0.0
    else:
        for f in range(lo, hi):
            v = icap[f] * _conduction(psi, f, K0, K1, K2, s0, s1, s2)
            L0[f] = v
            out[f] = Y0[f] + mut_dt * v if valid[f] else 0.0


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _stage(psi, Y1, Y2, Y0, L0, out, K0, K1, K2, icap, valid, st, uni, mu, nu, mut_dt, gt_dt):
    """Y_j = mu Y_{j-1} + nu Y_{j-2} + (1 - mu - nu) Y0 + mu~ dt L(Y_{j-1}) + gamma~ dt L0."""
    s0, s1, s2 = st[0], st[1], st[2]
    lo, hi = s0, Y0.size - s0
    c0 = 1.0 - mu - nu
    if uni:
        k0, k1, k2, ic = K0[0], K1[0], K2[0], icap[0]
        for f in range(lo, hi):
            div = _conduction_uniform(psi, f, k0, k1, k2, s0, s1, s2)
            v = mu * Y1[f] + nu * Y2[f] + c0 * Y0[f] + mut_dt * ic * div + gt_dt * L0[f]
            out[f] = v if valid[f] else 0.0
    else:
        for f in range(lo, hi):
            div = _conduction(psi, f, K0, K1, K2, s0, s1, s2)
            v = mu * Y1[f] + nu * Y2[f] + c0 * Y0[f] + mut_dt * icap[f] * div + gt_dt * L0[f]
            out[f] = v if valid[f] else 0.0


@kernel
def _rkl2(Y0, dt, s, W, G):
    """D(dt) Y0 by s >= 2 RKL2 stages; W = (L0, psi, A, B, C) work arrays, G = the grid record
    (:func:`grid_record`). Returns the array that holds Y_s (one of A, B, C). The flat form of the
    step, which the row kernels (:func:`_rkl2_rows`, the solver's) are tested against."""
    L0, psi = W[0], W[1]
    bufs = (W[2], W[3], W[4])
    gidx, gsrc, galpha, gbeta, K0, K1, K2, icap, valid, st, uni = G
    w1 = 4.0 / (s * s + s - 2.0)
    _ghosts_and_psi(Y0, psi, gidx, gsrc, galpha, gbeta)
    _first_stage(psi, Y0, L0, bufs[0], K0, K1, K2, icap, valid, st, uni, w1 / 3.0 * dt)
    # Y_j lives in bufs[(j - 1) % 3]: Y_{j-1} and Y_{j-2} in the other two (Y_0 apart, read by every stage)
    for j in range(2, s + 1):
        mu, nu, mut, gt = rkl2_coefficients(j, s)
        y1 = bufs[(j - 2) % 3]
        y2 = Y0 if j == 2 else bufs[(j - 3) % 3]
        _ghosts_and_psi(y1, psi, gidx, gsrc, galpha, gbeta)
        _stage(psi, y1, y2, Y0, L0, bufs[(j - 1) % 3], K0, K1, K2, icap, valid, st, uni, mu, nu, mut * dt, gt * dt)
    return bufs[(s - 1) % 3]


# -- the solver's path: rows with a contiguous inner loop, psi computed in the stage --------
@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _ghosts_psi_only(Y, psi, gidx, gsrc, galpha, gbeta):
    """Ghost cells of Y from the walls' linear forms and their psi (the valid cells' psi is written
    by the stage that wrote Y)."""
    for g in range(gidx.size):
        v = galpha[g] * Y[gsrc[g]] + gbeta[g]
        Y[gidx[g]] = v
        psi[gidx[g]] = flux_potential(v)


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _psi_all(Y, psi):
    for f in range(Y.size):
        psi[f] = flux_potential(Y[f])


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _row_laplace(L, Pc, Pan, Pap, Pbn, Pbp, ka, kb, kc):
    """One row of the uniform conduction L (row slices as in :func:`_row_combine`; one store array)."""
    for j in range(L.size):
        p2 = 2.0 * Pc[j + 1]
        L[j] = ka * (Pan[j] + Pap[j] - p2) + kb * (Pbn[j] + Pbp[j] - p2) + kc * (Pc[j + 2] + Pc[j] - p2)


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _row_axpy(tmp, Y0, L, c):
    for j in range(tmp.size):
        tmp[j] = Y0[j] + c * L[j]


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _first_stage_rows(pin, pout, Y0, L0, out, k, ic, rows, mut_dt, tmp):
    """L0 = L(Y0) and Y_1 = Y0 + mu~_1 dt L0 over the valid cells, pout = psi(Y_1) (row by row, one
    store array per loop, so that LLVM vectorises: the three stores in one loop did not)."""
    sa, sb, a0, a1, b0, b1, c1 = rows
    ka, kb, kc = k[0] * ic, k[1] * ic, k[2] * ic
    w = c1 - 1
    t = tmp[:w]
    for a in range(a0, a1):
        for b in range(b0, b1):
            f = a * sa + b * sb + 1
            _row_laplace(L0[f:f + w], pin[f - 1:f + w + 1], pin[f + sa:f + sa + w], pin[f - sa:f - sa + w],
                         pin[f + sb:f + sb + w], pin[f - sb:f - sb + w], ka, kb, kc)
            _row_axpy(t, Y0[f:f + w], L0[f:f + w], mut_dt)
            _row_store(t, out[f:f + w], pout[f:f + w])


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _row_combine(tmp, Pc, Pan, Pap, Pbn, Pbp, Y1, Y2, Y0, L0, ka, kb, kc, mu, nu, c0, gt_dt):
    """tmp[j] = the stage value of the row's cell j (Pc the row's psi with its two ends, the others
    the psi rows of the neighbours along a and b): one store array, so that LLVM vectorises."""
    for j in range(tmp.size):
        p2 = 2.0 * Pc[j + 1]
        tmp[j] = (mu * Y1[j] + nu * Y2[j] + c0 * Y0[j] + gt_dt * L0[j]
                  + ka * (Pan[j] + Pap[j] - p2) + kb * (Pbn[j] + Pbp[j] - p2) + kc * (Pc[j + 2] + Pc[j] - p2))


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _row_store(tmp, out, pout):
    for j in range(tmp.size):
        y = tmp[j]
        out[j] = y
        pout[j] = flux_potential(y)


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _stage_rows(pin, pout, Y1, Y2, Y0, L0, out, k, ic, rows, mu, nu, mut_dt, gt_dt, tmp):
    """Y_j = mu Y_{j-1} + nu Y_{j-2} + (1 - mu - nu) Y0 + mu~ dt L(Y_{j-1}) + gamma~ dt L0, pout = psi(Y_j)
    (row by row through a row buffer ``tmp``)."""
    sa, sb, a0, a1, b0, b1, c1 = rows
    ka, kb, kc = k[0] * mut_dt * ic, k[1] * mut_dt * ic, k[2] * mut_dt * ic
    c0 = 1.0 - mu - nu
    w = c1 - 1
    t = tmp[:w]
    for a in range(a0, a1):
        for b in range(b0, b1):
            f = a * sa + b * sb + 1
            _row_combine(t, pin[f - 1:f + w + 1], pin[f + sa:f + sa + w], pin[f - sa:f - sa + w],
                         pin[f + sb:f + sb + w], pin[f - sb:f - sb + w], Y1[f:f + w], Y2[f:f + w], Y0[f:f + w],
                         L0[f:f + w], ka, kb, kc, mu, nu, c0, gt_dt)
            _row_store(t, out[f:f + w], pout[f:f + w])


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _stage_rows_nu(pin, pout, Y1, Y2, Y0, L0, out, KR, rows, mu, nu, mut_dt, gt_dt, tmp):
    """:func:`_stage_rows` with the faces' own conductances and capacities (KR of :func:`row_record`)."""
    sa, sb, a0, a1, b0, b1, c1 = rows
    Ka, Kb, Kc, icap = KR
    w, nb = c1 - 1, b1 - b0
    t = tmp[:w]
    for r in range((a1 - a0) * nb):  # row r = (a0 + r // nb, b0 + r % nb)
        f = (a0 + r // nb) * sa + (b0 + r % nb) * sb + 1
        _row_combine_nu(t, pin[f - 1:f + w + 1], pin[f - sa:f - sa + w], pin[f + sa:f + sa + w],
                        pin[f - sb:f - sb + w], pin[f + sb:f + sb + w], Y1[f:f + w], Y2[f:f + w],
                        Y0[f:f + w], L0[f:f + w], Ka[f:f + w], Ka[f + sa:f + sa + w], Kb[f:f + w],
                        Kb[f + sb:f + sb + w], Kc[f:f + w + 1], icap[f:f + w], mu, nu, 1.0 - mu - nu, mut_dt, gt_dt)
        _row_store(t, out[f:f + w], pout[f:f + w])


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _first_stage_rows_nu(pin, pout, Y0, L0, out, KR, rows, mut_dt):
    """:func:`_first_stage_rows` with the faces' own conductances and capacities (KR of
    :func:`row_record`): the flat loop's operator (:func:`_conduction`) over contiguous rows."""
    sa, sb, a0, a1, b0, b1, c1 = rows
    Ka, Kb, Kc, icap = KR
    for a in range(a0, a1):
        for b in range(b0, b1):
            base = a * sa + b * sb
            for f in range(base + 1, base + c1):
                v = icap[f] * _conduction(pin, f, Ka, Kb, Kc, sa, sb, 1)
                L0[f] = v
                y = Y0[f] + mut_dt * v
                out[f] = y
                pout[f] = flux_potential(y)


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _row_combine_nu(tmp, Pc, Pan, Pap, Pbn, Pbp, Y1, Y2, Y0, L0, Kan, Kap, Kbn, Kbp, Kc, ic, mu, nu, c0, mut_dt,
                    gt_dt):
    """:func:`_row_combine` with the faces' conductances (Kan/Kap the lower/upper faces along a, Kbn/Kbp
    along b, Kc the row's faces, one more than cells) and the cells' inverse capacities ``ic``."""
    for j in range(tmp.size):
        p = Pc[j + 1]
        div = (Kap[j] * (Pap[j] - p) - Kan[j] * (p - Pan[j]) + Kbp[j] * (Pbp[j] - p) - Kbn[j] * (p - Pbn[j])
               + Kc[j + 1] * (Pc[j + 2] - p) - Kc[j] * (p - Pc[j]))
        tmp[j] = mu * Y1[j] + nu * Y2[j] + c0 * Y0[j] + gt_dt * L0[j] + mut_dt * ic[j] * div


@kernel
def _rkl2_rows(Y0, dt, s, W, G, rows, k, KR):
    """D(dt) Y0 as :func:`_rkl2` over the rows of :func:`row_record`: one pass per stage (psi of the
    stage's result written with it, the ghosts and their psi filled after); the uniform kernels
    (conductances k) where G's flag says so, else the faces' own (KR)."""
    L0, pa, pb = W[0], W[1], W[5]
    tmp = np.empty(rows[6])
    bufs = (W[2], W[3], W[4])
    gidx, gsrc, galpha, gbeta = G[0], G[1], G[2], G[3]
    ic = G[7][0]
    w1 = 4.0 / (s * s + s - 2.0)
    for g in range(gidx.size):
        Y0[gidx[g]] = galpha[g] * Y0[gsrc[g]] + gbeta[g]
    _psi_all(Y0, pa)
    uni = G[10]
    if uni:
        _first_stage_rows(pa, pb, Y0, L0, bufs[0], k, ic, rows, w1 / 3.0 * dt, tmp)
    else:
        _first_stage_rows_nu(pa, pb, Y0, L0, bufs[0], KR, rows, w1 / 3.0 * dt)
    for j in range(2, s + 1):
        mu, nu, mut, gt = rkl2_coefficients(j, s)
        y1 = bufs[(j - 2) % 3]
        y2 = Y0 if j == 2 else bufs[(j - 3) % 3]
        pin, pout = (pb, pa) if j % 2 == 0 else (pa, pb)
        _ghosts_psi_only(y1, pin, gidx, gsrc, galpha, gbeta)
        if uni:
            _stage_rows(pin, pout, y1, y2, Y0, L0, bufs[(j - 1) % 3], k, ic, rows, mu, nu, mut * dt, gt * dt, tmp)
        else:
            _stage_rows_nu(pin, pout, y1, y2, Y0, L0, bufs[(j - 1) % 3], KR, rows, mu, nu, mut * dt, gt * dt, tmp)
    return bufs[(s - 1) % 3]


@kernel(error_model=ERROR_MODEL)
def _sink(Fin, Rin, Fout, Rout, vidx, coef, p, b_const, rot, h):
    """Local sink step of length h over the valid cells: Fin -> Fout (flat, full layout), Rin ->
    Rout (compact). Returns (ok, max Theta_T', fastest relaxation rate at the start [1/s]). A
    non-positive or non-finite Theta_T (or a negative Theta_R) on entry or exit makes ok False
    (the sink is never evaluated at such a value: the closures' tables index by it)."""
    ok, tmax, rmax = True, 0.0, 0.0
    for c in range(vidx.size):
        f = vidx[c]
        th = Fin[f]
        tr = Rin[c] if rot else 0.0
        if not (th > 0.0 and th < np.inf and tr >= 0.0 and tr < np.inf):
            ok = False
            Fout[f] = np.nan
            continue
        if b_const >= 0.0:
            b = b_const * coef[c]
            sq = math.sqrt(th)
            new, rate = haff_step(th, sq, b, h), b * sq
            if rot:
                Rout[c] = tr
        else:
            new, nr, rate = local_sink_step(th, tr, coef[c], p, h)
            if rot:
                Rout[c] = nr
                if not (nr >= 0.0 and nr < np.inf):
                    ok = False
        if not (new > 0.0 and new < np.inf):
            ok = False
        Fout[f] = new
        tmax, rmax = max(tmax, new), max(rmax, rate)
    return ok, tmax, rmax


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _row_haff(src, dst, cf, b_const, h, lo, hi, tmx, smx):
    """One contiguous row of the constant-X sink step (closures.kernels.haff_step, exact) and the
    bit-pattern extrema (fused._bits) of the old and new values (lo, hi), of the new ones (tmx)
    and of the relaxation rates b sqrt(Theta) (smx): branch-free but haff_step's select, one vector loop."""
    for j in range(src.size):
        th = src[j]
        sq = math.sqrt(abs(th))
        b = b_const * cf[j]
        new = haff_step(th, sq, b, h)
        dst[j] = new
        bo, bn = _bits(th), _bits(new)
        lo, hi = min(lo, min(bo, bn)), max(hi, max(bo, bn))
        tmx, smx = max(tmx, bn), max(smx, _bits(b * sq))
    return lo, hi, tmx, smx


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _sink_rows(Fin, Fout, coef, b_const, h, rows):
    """:func:`_sink` for constant X (b_const >= 0) over the rows of :func:`row_record` (the valid
    cells of a row are contiguous in the full layout and in the compact ``coef``): the same values
    (haff_step) and the same (ok, max Theta_T', fastest rate) without the index gather and the
    branches, so that it vectorises (3-4x less per cell than :func:`_sink`). A value that is not
    positive and finite, on entry or exit, makes ok False (the minimum/maximum bit patterns)."""
    sa, sb, a0, a1, b0, b1, c1 = rows
    w = c1 - 1
    lo, hi, tmx, smx = np.int64(INF_BITS), np.int64(0), np.int64(0), np.int64(0)
    c = 0
    for a in range(a0, a1):
        for b in range(b0, b1):
            f = a * sa + b * sb + 1
            lo, hi, tmx, smx = _row_haff(Fin[f:f + w], Fout[f:f + w], coef[c:c + w], b_const, h, lo, hi, tmx, smx)
            c += w
    ok = lo > 0 and hi < INF_BITS
    return ok, _from_bits(tmx), _from_bits(smx)


@kernel
def _sink_any(Fin, Rin, Fout, Rout, vidx, coef, p, b_const, rot, h, fast, rows):
    """:func:`_sink_rows` where it applies (uniform coefficients, constant X: ``fast``), else :func:`_sink`."""
    if fast:
        if rot:
            Rout[:] = Rin
        return _sink_rows(Fin, Fout, coef, b_const, h, rows)
    return _sink(Fin, Rin, Fout, Rout, vidx, coef, p, b_const, rot, h)


@kernel
def _strang(Fin, Rin, Fout, Rout, dt, pre, post, tmax_in, Y0, Rh, W, G, S, D):
    """One step S(post) D(dt) S(pre) from (Fin, Rin) to (Fout, Rout); pre = post = dt/2 is the
    Strang step. pre = 0 starts the conduction from Fin itself (the sink before it was merged into
    the previous step's ``post``: S(a) S(b) = S(a + b), exact for the constant-X Haff step, second
    order otherwise) with ``tmax_in`` its largest Theta_T (the previous call's returned value).

    S = (vidx, coef, p, b_const, rot, lam_hat, theta_wall, cfl, max_stages, rows, k, KR, cmax)
    (cmax: :func:`loop_record`'s Haff-conduction coefficient, <= 0 for none).
    D (size 0: not wanted) receives the conduction's increment (the history estimate).
    Returns (status, stages, rate at the start, max Theta' ): status 0 ok, 1 a non-positive or
    non-finite temperature, 2 more stages needed than max_stages."""
    vidx, coef, p, b_const, rot, lam_hat, theta_wall, cfl, max_stages, rows, k, KR, cmax = S
    fast = G[10] and b_const >= 0.0
    rate = 0.0
    if pre > 0.0:
        ok, tmax, rate = _sink_any(Fin, Rin, Y0, Rh, vidx, coef, p, b_const, rot, pre, fast, rows)
        if not ok:
            return 1, 0, rate, tmax
        Yin, Rmid = Y0, Rh
    else:
        tmax, Yin, Rmid = tmax_in, Fin, Rin
    # the conduction over dt at the midpoint state, for a gas whose conductivity falls by Haff's law
    # meanwhile: dt times the mean of sqrt(Theta) over the step / its midpoint value (module docstring)
    dtc = dt * haff_conduction_time(cmax * math.sqrt(tmax) * dt) if cmax > 0.0 else dt
    rho = lam_hat * math.sqrt(max(tmax, theta_wall))
    s = stages_for(dtc * rho, cfl, max_stages)
    if s > max_stages:
        return 2, s, rate, tmax
    Ys = _rkl2_rows(Yin, dtc, s, W, G, rows, k, KR)
    if D.size > 0:
        for c in range(vidx.size):
            D[c] = Ys[vidx[c]] - Yin[vidx[c]]
    ok, tmax, _ = _sink_any(Ys, Rmid, Fout, Rout, vidx, coef, p, b_const, rot, post, fast, rows)
    return (0 if ok else 1), s, rate, tmax


@kernel
def _difference(Fa, Fb, Ra, Rb, vidx, rot):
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
def _rates(g, Fn, Fo, D, h, vidx, total):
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
def _history_estimate(F1, F, R1, R, D, h, mid, mp1, mp2, s, g, gp1, gp2, q, qp1, qp2, vidx, ridx, total, rot):
    """The uncalibrated history estimate of the step F -> F1 of length h (module docstring); writes
    the step's rates into g (and q, Theta_R)."""
    _rates(g, F1, F, D, h, vidx, total)
    est = _second_difference_norm(g, gp1, gp2, mid, mp1, mp2, h * h * h, F1, vidx, False)
    if rot:
        _rates(q, R1, R, D, h, ridx, True)
        est = max(est, _second_difference_norm(q, qp1, qp2, mid, mp1, mp2, h * h * h, R1, ridx, True))
    return est * error_constant(s)


@kernel
def _extrapolate(F3, F1, R3, R1, vidx, rot):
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
def _u_rate(th, lt, U, V, f):
    """U = Theta^{-1/2} and V = dU/dt = -U^3 (dTheta/dt)/2 of cell f (dTheta/dt = lt); U of size 0:
    V only."""
    u = 1.0 / math.sqrt(th)
    if U.size:
        U[f] = u
    V[f] = -0.5 * u * u * u * lt


@kernel
def _local_rates(theta_t, theta_r, coef, p):
    """closures.kernels.homogeneous_rates at one point, compiled as a function of its own (inlined
    into the loop, the closures' sink code more than doubled the solver's compile time)."""
    return homogeneous_rates(theta_t, theta_r, coef, p)


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _row_rate_u(V, U, Pc, Pan, Pap, Pbn, Pbp, Y, cf, ka, kb, kc, b_const):
    """One row of :func:`_full_rate` with uniform conductances and constant X (row slices as in
    :func:`_row_combine`; one store array per loop, so that LLVM vectorises)."""
    for j in range(V.size):
        p2 = 2.0 * Pc[j + 1]
        th = Y[j]
        sq = math.sqrt(th)
        u = 1.0 / sq
        V[j] = -0.5 * u * u * u * (ka * (Pan[j] + Pap[j] - p2) + kb * (Pbn[j] + Pbp[j] - p2)
                                   + kc * (Pc[j + 2] + Pc[j] - p2) + haff_rate(th, sq, b_const * cf[j]))
    for j in range(U.size):
        U[j] = 1.0 / math.sqrt(Y[j])


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _full_rate(F, R, U, V, FR, W, G, S):
    """The whole conduction level's rate at (F, R) in the variables of the rkc estimate: U =
    Theta_T^{-1/2}, V = dU/dt (full layout, valid cells) and FR = dTheta_R/dt (compact), with
    dTheta_T/dt = the conduction L(F) (the stages' operator: stencils.py's flux of psi) plus the
    local sink rate (closures.kernels.homogeneous_rates; -b Theta^{3/2} with constant X). Writes
    F's ghost cells; W[1] is scratch (psi). One pass over the rows of :func:`row_record`. U of size
    0: V and FR only (DP5's stages, which hold their U)."""
    coef, p, b_const, rot = S[1], S[2], S[3], S[4]
    sa, sb, a0, a1, b0, b1, c1 = S[9]
    k, KR = S[10], S[11]
    psi = W[1]
    for g in range(G[0].size):
        F[G[0][g]] = G[2][g] * F[G[1][g]] + G[3][g]
    _psi_all(F, psi)
    uni = G[10]
    ka, kb, kc, ic = k[0], k[1], k[2], G[7][0]
    Ka, Kb, Kc, icap = KR
    w = c1 - 1
    c = 0
    for a in range(a0, a1):
        for b in range(b0, b1):
            f0 = a * sa + b * sb + 1
            if uni and b_const >= 0.0:
                _row_rate_u(V[f0:f0 + w], U[f0:f0 + w], psi[f0 - 1:f0 + w + 1], psi[f0 + sa:f0 + sa + w],
                            psi[f0 - sa:f0 - sa + w], psi[f0 + sb:f0 + sb + w], psi[f0 - sb:f0 - sb + w],
                            F[f0:f0 + w], coef[c:c + w], ka * ic, kb * ic, kc * ic, b_const)
            else:
                for j in range(w):
                    f = f0 + j
                    if uni:
                        p2 = 2.0 * psi[f]
                        lt = ic * (ka * (psi[f + sa] + psi[f - sa] - p2) + kb * (psi[f + sb] + psi[f - sb] - p2)
                                   + kc * (psi[f + 1] + psi[f - 1] - p2))
                    else:
                        lt = icap[f] * _conduction(psi, f, Ka, Kb, Kc, sa, sb, 1)
                    th = F[f]
                    if b_const >= 0.0:
                        lt += haff_rate(th, math.sqrt(th), b_const * coef[c + j])
                    else:
                        dtt, dr = _local_rates(th, R[c + j] if rot else 0.0, coef[c + j], p)
                        lt += dtt
                        if rot:
                            FR[c + j] = dr
                    _u_rate(th, lt, U, V, f)
            c += w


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
def _rkc_estimate(F1, U, U1, V, V1, R, R1, FR, FR1, h, rows, rot):
    """max(||e||_2/||Theta_1||_2, |sum e|/sum Theta_1) over the valid cells of the rkc estimate e of
    Theta_T: :func:`_rkc_plain` taken in U = Theta^{-1/2}, in which the Haff flow is linear (the exact
    sink step is not counted as an error), mapped back by dTheta = -2 Theta^{3/2} dU; and the same of
    Theta_R, in Theta_R^{-1/2} where Theta_R is positive at both ends of the step (it follows
    Theta_T), else in Theta_R itself."""
    est = _u_error_norm(F1, U, U1, V, V1, np.zeros((5, 0)), h, rows, False)
    if rot:
        est = max(est, _r_error_norm(R, R1, FR, FR1, np.zeros((5, 0)), h, False))
    return est


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _row_dp_sum(Us, U0, V, K0, K1, K2, K3, K4, q0, q1, q2, q3, q4, q5):
    """One row of :func:`_dp_stage`'s sum (row slices; one store array, so that LLVM vectorises)."""
    for j in range(Us.size):
        Us[j] = U0[j] + q0 * V[j] + q1 * K0[j] + q2 * K1[j] + q3 * K2[j] + q4 * K3[j] + q5 * K4[j]


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _row_theta(Fs, Us, lo, hi):
    """One row of Theta = U^{-2} and the bit-pattern extrema (fused._bits) of U."""
    for j in range(Us.size):
        u = Us[j]
        Fs[j] = 1.0 / (u * u)
        bu = _bits(u)
        lo, hi = min(lo, bu), max(hi, bu)
    return lo, hi


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _dp_stage(Fst, Ust, U0, V, K, i, h, rows):
    """Theta = U^{-2} of DP5 stage i's argument U = U0 + h sum_m DP_A[i, m] k_m over the valid cells
    (rows of :func:`row_record`; k_0 = V, k_m = K[m - 1]) into Fst (Ust: the U). Returns whether
    every U is positive and finite (bit-pattern extrema: branch-free). All six terms in one loop
    (the unused ones have weight 0), over row slices: 3.5 ns per cell at 64^2, 6-8 indexed."""
    sa, sb, a0, a1, b0, b1, c1 = rows
    w = c1 - 1
    lo, hi = np.int64(INF_BITS), np.int64(0)
    q0, q1, q2 = h * DP_A[i, 0], h * DP_A[i, 1], h * DP_A[i, 2]
    q3, q4, q5 = h * DP_A[i, 3], h * DP_A[i, 4], h * DP_A[i, 5]
    K0, K1, K2, K3, K4 = K[0], K[1], K[2], K[3], K[4]
    for a in range(a0, a1):
        for b in range(b0, b1):
            f = a * sa + b * sb + 1
            _row_dp_sum(Ust[f:f + w], U0[f:f + w], V[f:f + w], K0[f:f + w], K1[f:f + w], K2[f:f + w], K3[f:f + w],
                        K4[f:f + w], q0, q1, q2, q3, q4, q5)
            lo, hi = _row_theta(Fst[f:f + w], Ust[f:f + w], lo, hi)
    return lo > 0 and hi < INF_BITS


@kernel(error_model=ERROR_MODEL)
def _dp_stage_r(Rst, R0, FR, KR, i, h):
    """Theta_R of DP5 stage i's argument (Theta_R itself, compact: R0 + h sum_m DP_A[i, m] k_m with
    k_0 = FR, k_m = KR[m - 1]). Returns whether every value is non-negative and finite."""
    ok = True
    for c in range(R0.size):
        r = R0[c] + h * DP_A[i, 0] * FR[c]
        for m in range(1, i):
            r += h * DP_A[i, m] * KR[m - 1, c]
        Rst[c] = r
        if not (r >= 0.0 and r < np.inf):
            ok = False
    return ok


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _dp_error(F1, U1, V, K, V1, R1, FR, KR, FR1, h, rows, rot):
    """max(||e||_2/||Theta_1||_2, |sum e|/sum Theta_1) of DP5's embedded estimate e = h sum_m DP_E[m] k_m
    (fifth minus fourth order), taken in U = Theta^{-1/2} and mapped back, dTheta = -2 Theta^{3/2} dU
    (the rates k: V, K[0..4], V1 at the end, FSAL); the same of Theta_R (in Theta_R itself)."""
    est = _u_error_norm(F1, V, U1, V, V1, K, h, rows, True)  # (U: not read by DP5's estimate)
    if rot:
        est = max(est, _r_error_norm(R1, R1, FR, FR1, KR, h, True))
    return est


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _row_max(Y, cf, tmax, smax):
    """One row of :func:`_row_extrema` (bit-pattern maxima of positive values: fused._bits)."""
    for j in range(Y.size):
        th = Y[j]
        tmax = max(tmax, _bits(th))
        smax = max(smax, _bits(cf[j] * math.sqrt(th)))
    return tmax, smax


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _row_extrema(F, coef, rows):
    """(max Theta, max coef sqrt(Theta)) over the valid cells (rows of :func:`row_record`; F positive)."""
    sa, sb, a0, a1, b0, b1, c1 = rows
    w = c1 - 1
    tmax, smax = np.int64(0), np.int64(0)
    c = 0
    for a in range(a0, a1):
        for b in range(b0, b1):
            f = a * sa + b * sb + 1
            tmax, smax = _row_max(F[f:f + w], coef[c:c + w], tmax, smax)
            c += w
    return _from_bits(tmax), _from_bits(smax)


@kernel
def _state_rates(F, R, vidx, coef, p, b_const, rot, rows):
    """(largest Theta_T, fastest local relaxation rate [1/s]) of the valid cells: what :func:`_sink`
    reports, for a step that does not start with a sink step (DP5)."""
    if b_const >= 0.0:
        tmax, smax = _row_extrema(F, coef, rows)
        return tmax, b_const * smax
    tmax, rmax = 0.0, 0.0
    for c in range(vidx.size):
        th = F[vidx[c]]
        rate = local_sink_step(th, R[c] if rot else 0.0, coef[c], p, 0.0)[2]
        tmax, rmax = max(tmax, th), max(rmax, rate)
    return tmax, rmax


@kernel
def _dp5(F, R, U, V, FR, F1, R1, U1, V1, FR1, K, KR, Fst, Rst, Ust, h, W, G, S):
    """One Dormand-Prince 5(4) step of length h of the whole conduction level (conduction and the
    local sink unsplit: :func:`_full_rate`) in U = Theta_T^{-1/2} (in which the constant-X Haff flow is
    linear, integrated exactly) and Theta_R, from (F, R) with its rates (U, V, FR) to (F1, R1) with
    theirs (U1, V1, FR1; the last stage, FSAL). Returns (ok, embedded estimate of :func:`_dp_error`);
    ok False: a stage's U was not positive and finite or its Theta_R negative (the step is rejected)."""
    rows, rot = S[9], S[4]
    for i in range(1, 7):
        last = i == 6
        Ft = F1 if last else Fst
        Rt = R1 if last else Rst
        if not _dp_stage(Ft, Ust, U, V, K, i, h, rows):
            return False, 0.0
        if rot and not _dp_stage_r(Rt, R, FR, KR, i, h):
            return False, 0.0
        if last:
            _full_rate(F1, R1, U1, V1, FR1, W, G, S)
        else:
            _full_rate(Fst, Rst, Ust[:0], K[i - 1], KR[i - 1], W, G, S)
    return True, _dp_error(F1, U1, V, K, V1, R1, FR, KR, FR1, h, rows, rot)


@kernel
def _loop(F, R, t, t_end, dt_start, dt_fixed, accuracy, max_steps, estimator, factor, high_order, G, S):
    """Steps from t to t_end. Returns (t, steps, rejected, stages, status, F, R, dp5_steps) with F, R
    the arrays that hold the final state; status 0 ok, 1 non-positive temperature, 2 too many
    stages, 3 the step fell below 1e-14 t (a stuck adaptive run). ``estimator``: 0 step
    doubling, 1 the history estimate (step doubling until two earlier rates are known), 2 step
    doubling with local extrapolation, 3 the rkc estimate (module docstring). ``high_order``
    (with the rkc estimate): each step is the cheaper per unit time of the RKL2 step and a DP5
    step (module docstring)."""
    n, m = F.size, S[0].size
    vidx, total, rot = S[0], S[3] < 0.0, S[4]
    Y0, F1, F2, F3 = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
    W = (np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n))
    Rh, R1, R2, R3 = np.empty_like(R), np.empty_like(R), np.empty_like(R), np.empty_like(R)
    md = m if estimator == 1 else 0  # the conduction increments feed the history estimate only
    D, Da, Db = np.zeros(md), np.zeros(md), np.zeros(md)
    g, gp1, gp2 = np.zeros(m), np.zeros(m), np.zeros(m)  # rates of this and the two accepted steps before
    q, qp1, qp2 = np.zeros(R.size), np.zeros(R.size), np.zeros(R.size)  # the same of Theta_R (sink only)
    ridx = np.arange(R.size)
    mp1, mp2, nhist = t, t, 0  # midpoints of the two accepted steps before (nhist known)
    since_check = 0  # accepted history steps since the last step-doubling check
    last_ratio = 0.0  # the calibration before the last
    mr = m if estimator == 3 else 0  # the rates at the ends of the step (the rkc estimate)
    U, U1 = np.zeros(n if mr else 0), np.zeros(n if mr else 0)
    V, V1 = np.zeros(n if mr else 0), np.zeros(n if mr else 0)
    FR, FR1 = np.zeros(R.size if mr else 0), np.zeros(R.size if mr else 0)
    have_rate = False
    ho = high_order and estimator == 3 and dt_fixed <= 0.0
    nk, nr = (n, R.size) if ho else (0, 0)
    K, KD = np.zeros((5, nk)), np.zeros((5, nr))  # DP5's stage rates 2-6 (U; Theta_R)
    Fst, Ust, Rst = np.zeros(nk), np.zeros(nk), np.zeros(nr)
    coef, p, b_const = S[1], S[2], S[3]
    lam_hat, theta_wall, cfl, max_stages = S[5], S[6], S[7], S[8]
    tcur, rcur = _state_rates(F, R, vidx, coef, p, b_const, rot, S[9]) if ho else (0.0, 0.0)
    dt5 = np.inf  # DP5's step proposal (none yet: its stability limit)
    steps, rejected, stages, status, hsteps = 0, 0, 0, 0, 0
    dt = dt_start
    while t < t_end * (1.0 - 1e-14) and steps < max_steps:
        if dt_fixed > 0.0:
            h = min(dt_fixed, t_end - t)
            status, s, rate, _ = _strang(F, R, F1, R1, h, 0.5 * h, 0.5 * h, 0.0, Y0, Rh, W, G, S, D)
            stages += s
            if status != 0:
                break
            F, F1, R, R1 = F1, F, R1, R
            t += h
            steps += 1
            continue
        h = min(dt, t_end - t)
        if h < 1e-14 * max(abs(t), 1e-300):
            status = 3
            break
        if ho:
            # the cheaper step per unit time: RKL2 (its stages + 2 for the estimate) at its proposal
            # dt, or DP5 at its own (at most its stability limit; none known yet: that limit)
            if not have_rate:
                _full_rate(F, R, U, V, FR, W, G, S)
                have_rate = True
            rho = lam_hat * math.sqrt(max(tcur, theta_wall))
            stab5 = cfl * DP5_STABILITY / (rho + rcur) if rho + rcur > 0.0 else np.inf
            h5 = min(dt5, stab5)
            if DP5_COST * dt < (stages_for(dt * rho, cfl, max_stages) + RKL2_STEP_COST) * h5:
                h = min(h5, t_end - t)
                if h < 1e-14 * max(abs(t), 1e-300):
                    status = 3
                    break
                tcur, rcur = _state_rates(F, R, vidx, coef, p, b_const, rot, S[9])
                ok, est5 = _dp5(F, R, U, V, FR, F1, R1, U1, V1, FR1, K, KD, Fst, Rst, Ust, h, W, G, S)
                stages += int(DP5_COST)
                if not ok:
                    dt5 = 0.5 * h  # a stage left the positive range: reject, never clip
                    rejected += 1
                    continue
                r = rcur if rcur > 0.0 else 1.0
                tol = max(accuracy * r * h, RKC_ROUNDOFF * (1.0 + h * rho))
                if est5 <= tol:
                    # the RKL2 step this trajectory would allow (its rkc estimate over the same step)
                    est2 = _rkc_estimate(F1, U, U1, V, V1, R, R1, FR, FR1, h, S[9], rot)
                    dt = h * (10.0 if est2 <= 0.0 else min(10.0, max(0.2, 0.9 * math.sqrt(tol / est2))))
                    F, F1, R, R1 = F1, F, R1, R
                    U, U1, V, V1, FR, FR1 = U1, U, V1, V, FR1, FR
                    t += h
                    steps += 1
                    hsteps += 1
                else:
                    rejected += 1
                # local error ~ h^5 against a tolerance ~ h: the exponent 1/4
                dt5 = h * (4.0 if est5 <= 0.0 else min(4.0, max(0.2, 0.9 * (tol / est5) ** 0.25)))
                continue
        if estimator == 3 or (estimator == 1 and nhist >= 2 and since_check < CHECK_EVERY):
            # the step once, its error from the rates at its ends (rkc) or the accepted steps' history
            st1, s1, rate, tm1 = _strang(F, R, F1, R1, h, 0.5 * h, 0.5 * h, 0.0, Y0, Rh, W, G, S, D)
            stages += s1
            if st1 != 0:
                dt = 0.5 * h  # beyond max_stages, or a non-positive value: reject, never clip
                rejected += 1
                continue
            r = rate if rate > 0.0 else 1.0
            tol = accuracy * r * h
            mid = t + 0.5 * h
            if estimator == 3:
                if not have_rate:
                    _full_rate(F, R, U, V, FR, W, G, S)
                    have_rate = True
                _full_rate(F1, R1, U1, V1, FR1, W, G, S)
                stages += 2  # the rate and the estimate: measured about 2 stages' work
                est = _rkc_estimate(F1, U, U1, V, V1, R, R1, FR, FR1, h, S[9], rot)
                # no step is refused for an estimate at its round-off level (the rates' round-off,
                # eps rho Theta, enters as 6 dt f: an initial jump at a thermal wall at accuracy
                # 1e-8 otherwise drives dt to zero)
                tol = max(tol, RKC_ROUNDOFF * (1.0 + 0.5 * (s1 * s1 + s1 - 2.0)))
            else:
                est = factor * _history_estimate(F1, F, R1, R, D, h, mid, mp1, mp2, s1, g, gp1, gp2, q, qp1, qp2,
                                                 vidx, ridx, total, rot)
            fac = 4.0 if est <= 0.0 else min(4.0, max(0.2, 0.9 * math.sqrt(tol / est)))
            if est <= tol:
                F, F1, R, R1 = F1, F, R1, R
                if estimator == 3:
                    U, U1, V, V1, FR, FR1 = U1, U, V1, V, FR1, FR
                    tcur, rcur = tm1, rate
                    dt5 *= 1.2  # DP5's last proposal, let grow again while RKL2 steps
                else:
                    since_check += 1
                    g, gp1, gp2 = gp2, g, gp1
                    q, qp1, qp2 = qp2, q, qp1
                    mp2, mp1 = mp1, mid
                t += h
                steps += 1
            else:
                rejected += 1
            dt = h * fac
            continue
        # the step once (F1) and as two halves (F2, then F3): the halves are kept. Where the sink
        # step is exact (constant X: the Haff flow, S(h/4) S(h/4) = S(h/2) to round-off) and the
        # history estimate does not need the state at the midpoint, the sinks where the halves meet
        # are one step (F2 then holds S(h/2) D(h/2) S(h/4) F). The second-order sink step of a
        # varying X is not a flow: merging would change the halves' error constant from 1/4 of the
        # full step's, on which the estimate (d/3) and the extrapolation rest.
        st1, s1, rate, _ = _strang(F, R, F1, R1, h, 0.5 * h, 0.5 * h, 0.0, Y0, Rh, W, G, S, D)
        merge = estimator != 1 and not total
        st2, s2, _, tm2 = _strang(F, R, F2, R2, 0.5 * h, 0.25 * h, 0.5 * h if merge else 0.25 * h, 0.0,
                                  Y0, Rh, W, G, S, Da)
        st3, s3 = 1, 0
        if st2 == 0:
            st3, s3, _, _ = _strang(F2, R2, F3, R3, 0.5 * h, 0.0 if merge else 0.25 * h, 0.25 * h, tm2,
                                    Y0, Rh, W, G, S, Db)
        stages += s1 + s2 + s3
        if st1 == 2 or st2 == 2 or st3 == 2:
            dt = 0.5 * h  # beyond max_stages: a shorter step needs fewer
            rejected += 1
            continue
        if st1 != 0 or st3 != 0:
            dt = 0.5 * h  # a non-positive stage value: reject, never clip
            rejected += 1
            continue
        est = _difference(F1, F3, R1, R3, vidx, rot) / 3.0
        if estimator == 1 and nhist >= 2:
            # calibrate the history estimate of this step (F1, one step h) on the doubling's
            mid = t + 0.5 * h
            raw = _history_estimate(F1, F, R1, R, D, h, mid, mp1, mp2, s1, g, gp1, gp2, q, qp1, qp2,
                                    vidx, ridx, total, rot)
            if raw > 0.0 and est > 0.0:
                # the larger of the last two calibrations (the ratio drifts as the solution changes)
                factor, last_ratio = max(est / raw, last_ratio), est / raw
        r = rate if rate > 0.0 else 1.0
        tol = accuracy * r * h
        fac = 4.0 if est <= 0.0 else min(4.0, max(0.2, 0.9 * math.sqrt(tol / est)))
        if est <= tol:
            if estimator == 1:
                # the two halves' rates are the history of the next step
                _rates(gp2, F2, F, Da, 0.5 * h, vidx, total)
                _rates(gp1, F3, F2, Db, 0.5 * h, vidx, total)
                if rot:
                    _rates(qp2, R2, R, Da, 0.5 * h, ridx, True)
                    _rates(qp1, R3, R2, Db, 0.5 * h, ridx, True)
            mp2, mp1, nhist = t + 0.25 * h, t + 0.75 * h, 2
            since_check = 0
            if estimator == 2:
                _extrapolate(F3, F1, R3, R1, vidx, rot)
            F, F3, R, R3 = F3, F, R3, R
            t += h
            steps += 1
        else:
            rejected += 1
        dt = h * fac
    return t, steps, rejected, stages, status, F, R, hsteps


def grid_record(problem, grid):
    """(gidx, gsrc, galpha, gbeta, K0, K1, K2, icap, valid, strides, uniform): the flat,
    ghost-padded description of the conduction operator that the stage loops read."""
    n = grid.num_axes
    full = tuple(m + 2 for m in grid.shape)
    size = int(np.prod(full))
    idx = np.arange(size).reshape(full)
    strides = [int(np.prod(full[a + 1:])) for a in range(n)]
    valid_sl = tuple(slice(1, -1) for _ in range(n))
    valid = np.zeros(full, dtype=np.bool_)
    valid[valid_sl] = True
    # ghosts: per axis and side, the ghost layer (cells of the other axes valid) from its neighbour
    gidx, gsrc, ga, gb = [], [], [], []
    for ax, form in enumerate(problem.ghosts):
        m = grid.shape[ax]
        for side, (g, src_per, src_wall) in enumerate(((0, m, 1), (m + 1, 1, m))):
            sl_g, sl_s = list(valid_sl), list(valid_sl)
            sl_g[ax] = g
            sl_s[ax] = src_per if form.periodic else src_wall
            gidx.append(idx[tuple(sl_g)].ravel())
            gsrc.append(idx[tuple(sl_s)].ravel())
            ga.append(np.broadcast_to(form.alpha[side], grid.shape[:ax] + grid.shape[ax + 1:]).ravel())
            gb.append(np.broadcast_to(form.beta[side], grid.shape[:ax] + grid.shape[ax + 1:]).ravel())
    faces = [np.asarray(k) for k in problem.face_conductances]
    icap = np.asarray(problem.inv_cap, float)
    uni = bool(_is_uniform(icap, *faces))
    K = []
    for ax, k in enumerate(faces):
        # K[f]: the conductance of the lower face (along ax) of cell f of the full layout
        a = np.zeros(full)
        sl = list(valid_sl)
        sl[ax] = slice(1, None)
        a[tuple(sl)] = k
        K.append(a.ravel())
    icap_full = np.zeros(full)
    icap_full[valid_sl] = icap
    st = np.zeros(3, dtype=np.int64)
    st[:n] = strides
    if uni:
        Ks = [np.array([float(faces[a].flat[0]) if a < n else 0.0]) for a in range(3)]
        icap_arr = np.array([float(icap.flat[0])])
    else:
        Ks = K + [K[0]] * (3 - n)  # a missing axis: stride 0, psi - psi = 0
        icap_arr = icap_full.ravel()
    st[n:] = 0
    return (np.concatenate(gidx).astype(np.int64), np.concatenate(gsrc).astype(np.int64),
            np.ascontiguousarray(np.concatenate(ga), float), np.ascontiguousarray(np.concatenate(gb), float),
            *Ks, icap_arr, valid.ravel(), st, uni), idx[valid_sl].ravel().astype(np.int64)


def row_record(grid, G):
    """((sa, sb, a0, a1, b0, b1, c1), k, KR): the full layout as rows (a, b) of a contiguous last
    axis for the row kernels (1D and 2D as 3D with leading axes of one row, no neighbours), the
    uniform conductances (k_a, k_b, k_c) of those axes (0 for a missing one), and KR = (K_a, K_b,
    K_c, icap) the faces' conductances of those axes and the inverse capacities in the full layout
    (G's arrays; a missing axis reads K_c at stride 0, where psi - psi = 0)."""
    full = [m + 2 for m in grid.shape]
    n = len(full)
    kax = [float(G[4 + a][0]) if G[10] else 0.0 for a in range(n)]
    full3 = [1] * (3 - n) + full
    k3 = np.array([0.0] * (3 - n) + kax)
    sa = full3[1] * full3[2] if n == 3 else 0
    sb = full3[2] if n >= 2 else 0
    a0, a1 = (1, full3[0] - 1) if n == 3 else (0, 1)
    b0, b1 = (1, full3[1] - 1) if n >= 2 else (0, 1)
    Kc = G[4 + n - 1]
    KR = (G[4] if n == 3 else Kc, G[4 + n - 2] if n >= 2 else Kc, Kc, G[7])
    return (np.int64(sa), np.int64(sb), np.int64(a0), np.int64(a1), np.int64(b0), np.int64(b1),
            np.int64(full3[2] - 1)), k3, KR


def loop_record(problem, grid, cfl=0.9, max_stages=MAX_STAGES, haff_conduction=True):
    """(G, vidx, S): the grid record (:func:`grid_record`), the valid cells and the sink/stage record
    S = (vidx, coef, p, b_const, rot, lam_hat, theta_wall, cfl, max_stages, rows, k, KR, cmax) that
    :func:`_loop` and :func:`_strang` read. cmax = b_const max(coef)/2 [m^{-1}], the Haff cooling
    rate per sqrt(Theta) of the fastest-cooling cell, with ``haff_conduction`` and constant X
    (else -1: the conduction step takes dt itself; module docstring)."""
    G, vidx = grid_record(problem, grid)
    coef = np.ascontiguousarray(problem.coef, float).ravel()
    b_const = float(problem.b_const)
    cmax = 0.5 * b_const * float(coef.max()) if haff_conduction and b_const >= 0.0 and coef.size else -1.0
    S = (vidx, coef, problem.sink, b_const, bool(problem.rotating),
         conduction_bound_hat(problem, grid), float(problem.hottest_wall()), float(cfl), int(max_stages),
         *row_record(grid, G), cmax)
    return G, vidx, S


class RKL2Solver(FusedSolver):
    """py-pde solver "rkl2": Strang-split RKL2 super-time-stepping with the local sink step,
    second order in time, error control by the rkc estimate, and DP5 steps where they are
    cheaper (module docstring; serial).

    Parameters: ``accuracy`` (relative error per local cooling time, default 1e-4), ``cfl``
    (fraction of the RKL2 stability interval used, default 0.9), ``adaptive`` (default True;
    False takes the controller's ``dt`` as fixed Strang steps), ``max_stages`` per RKL2 step
    (default 500), ``max_steps`` per call, ``estimator`` ("rkc", the default; "doubling",
    "extrapolated", "history": module docstring), ``high_order`` (default True: with the rkc
    estimate each step is the cheaper of the RKL2 step and a DP5 step; module docstring),
    ``haff_conduction`` (default True: with constant X the conduction step runs over dt
    closures.kernels.haff_conduction_time, the conductivity's mean over the cooling step; False:
    plain Strang; module docstring).
    ``info``: steps, rejected, stages (RKL2 stages of all attempts, plus 2 per rkc estimate, plus
    int(DP5_COST) per DP5 attempt: the work measure), dp5_steps (accepted DP5 steps).

    The conduction level's default solver (continuum.scene.DEFAULT_SOLVER). Error at the default
    accuracy 1e-4, against a tight reference: 64^2 hot spot cooled 100-fold mean 6.6e-6, L2 8.1e-6
    (plain Strang, haff_conduction=False: 6.8e-6 / 1.8e-5); the scenes at their defaults, --level
    conduction (final field vs rkl2 at 1e-8, which equals scipy DOP853 at rtol 1e-10 to 4.6e-10 on
    steel_cell and 5.1e-9 on hot_spot, max relative): hot_spot 2.6e-6 / 2.8e-6 (plain Strang 3.1e-6
    / 5.0e-6), steel_cell (Model II) 6.0e-7 / 9.1e-7, column 2.3e-11 / 1.7e-11, box_3d 1.1e-5 /
    9.8e-6 (mean / L2), in 0.80 / 0.84 / 0.084 / 0.61x the time of the estimator "doubling", the
    default before (its errors 7.5e-7 / 8.3e-7, 3.8e-5 / 6.8e-5, 6.2e-8 / 3.3e-7, 8.8e-5 / 9.8e-5;
    benchmarks/conduction_default_accuracy.py; steel_cell and box_3d are Model II, which
    haff_conduction does not touch). On these small grids DP5 takes many of the steps: the errors
    lie below the setting.
    """

    name = "rkl2"

    def __init__(self, pde, *, backend="numba", cfl=0.9, accuracy=1e-4, adaptive=True, max_stages=MAX_STAGES,
                 max_steps=10 ** 9, estimator="rkc", history_factor=HISTORY_FACTOR, high_order=True,
                 haff_conduction=True):
        super().__init__(pde, backend=backend, cfl=cfl, accuracy=accuracy, adaptive=adaptive, max_steps=max_steps)
        if estimator not in ESTIMATORS:
            raise ValueError(f"estimator must be one of {sorted(ESTIMATORS)}, got {estimator!r}")
        self.estimator = estimator
        self.high_order = bool(high_order)
        self.haff_conduction = bool(haff_conduction)
        self.history_factor = float(history_factor)
        if int(max_stages) < 2:
            raise ValueError(f"max_stages must be >= 2, got {max_stages!r}")
        self.max_stages = int(max_stages)

    def make_stepper(self, state, dt=None):
        if getattr(self.pde, "level", "") != "conduction":
            raise ValueError(f"the rkl2 solver integrates the conduction level only, not the "
                             f"{getattr(self.pde, 'level', type(self.pde).__name__)} one: use --level conduction "
                             "(or the hydro solver)")
        problem = self.pde.problem
        grid = state.grid
        n = grid.num_axes
        self.info.update({"steps": 0, "rejected": 0, "stages": 0, "dp5_steps": 0, "dt_adaptive": self.adaptive,
                          "cfl": self.cfl, "accuracy": self.accuracy, "max_stages": self.max_stages})
        if not self.adaptive:
            if dt is None:
                raise ValueError("the rkl2 solver with adaptive=False needs dt")
            self.info["dt"] = float(dt)
        dt_fixed = 0.0 if self.adaptive else float(dt)
        G, vidx, S = loop_record(problem, grid, self.cfl, self.max_stages, self.haff_conduction)
        full_shape = tuple(m + 2 for m in grid.shape)
        valid = tuple(slice(1, -1) for _ in range(n))
        rotating = problem.rotating
        solver = self

        def stepper(state, t_start, t_end):
            F = solver._padded_theta(state, rotating)
            R = np.array(state.data[1], float).ravel() if rotating else np.zeros(vidx.size)
            # the first step from the state alone (a resumed run takes the same steps): the local
            # error of a step ~ (r dt)^3 against the tolerance accuracy r dt gives dt ~ sqrt(accuracy)/r
            r0 = start_rate(problem, state.data[0] if rotating else state.data, R)
            dt0 = 0.5 * math.sqrt(solver.accuracy) / r0 if r0 > 0 else float(t_end - t_start)
            t, steps, rejected, stages, status, F_out, R_out, dp5 = _loop(
                F.ravel(), R, float(t_start), float(t_end), dt0, dt_fixed, solver.accuracy, solver.max_steps,
                ESTIMATORS[solver.estimator], solver.history_factor, solver.high_order, G, S)
            solver.info["steps"] += int(steps)
            solver.info["dp5_steps"] += int(dp5)
            solver.info["rejected"] += int(rejected)
            solver.info["stages"] += int(stages)
            solver.info["dt"] = controller_dt(t_start, t, steps, dt_fixed)
            if status == 1:
                raise SolverFailure(f"the rkl2 step produced a non-positive or non-finite temperature at t = {t:g} s "
                                    + ("(the fixed dt is too long for this front: lower dt)" if dt_fixed
                                       else "(the state given was not positive)"))
            if status == 2:
                raise SolverFailure(f"the fixed dt = {dt_fixed:g} s needs more than max_stages = {solver.max_stages} "
                                    f"RKL2 stages at t = {t:g} s: lower dt or raise max_stages")
            if status == 3:
                raise SolverFailure(f"the rkl2 step fell below 1e-14 t at t = {t:g} s: the error control cannot "
                                    "meet the accuracy")
            out = F_out.reshape(full_shape)[valid]
            if rotating:
                state.data[0] = out
                state.data[1] = R_out.reshape(grid.shape)
            else:
                state.data[...] = out
            return t

        return stepper
