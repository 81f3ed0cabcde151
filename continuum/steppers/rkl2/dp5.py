"""The Dormand-Prince 5(4) step of the rkl2 stepper (``high_order=True``, the default, with the rkc
estimate), for the short steps of a tight setting.

A second-order step pays for a tight setting with many short steps, where super-stepping gains
nothing. So each step is the cheaper per unit time of
  - the RKL2 step at the rkc controller's dt: cost s(dt) + RKL2_STEP_COST stages, and
  - a Dormand-Prince 5(4) step (Dormand & Prince 1980; tableau.DP_A, DP_E, FSAL; :func:`dp5`) of
    the whole level unsplit (rate.full_rate: conduction plus the local sink) at DP5's own
    controller step, capped at its stability limit cfl DP5_STABILITY/(rho + r): cost DP5_COST
    stages
(the costs per cell measured by benchmarks/bench_step_costs.py). DP5 integrates U = Theta^{-1/2}
(in which the constant-X Haff flow is linear: DP5 is exact on it, as the exact sink step is) and
Theta_R; Theta = U^{-2} is positive whenever U is, and a stage whose U is not positive and finite
(or whose Theta_R is negative) rejects the step (halved; nothing is clipped). Its embedded
estimate (fifth minus fourth order, mapped to Theta as the rkc estimate: estimators.dp_error) is
accepted when est <= accuracy r dt; its next step is dt 0.9 (tol/est)^{1/4} within [0.2, 4] dt.
After a DP5 step the rkc estimate over the same step (both ends and their rates are there) gives
the RKL2 step the trajectory allows (within [0.2, 10] h), so both proposals are known; while RKL2
steps, DP5's last proposal grows by 1.2 per step (its stability limit when none is known). Where
DP5 steps, its error lies below the setting: the setting stays a bound but no longer binds by its
factor (which the accuracy-binds test of tests/test_rkl2.py measures with high_order=False). The
estimators other than rkc, and fixed steps, take RKL2 steps only. (The choice is made in loop.py;
where DP5 wins and by how much: docs/performance/rkl2.md.)
"""

from __future__ import annotations

import numpy as np

from closures._compile import kernel

from continuum.discretisation.floatbits import ERROR_MODEL, FASTMATH, INF_BITS, bits
from continuum.steppers.rkl2.estimators import dp_error
from continuum.steppers.rkl2.rate import full_rate
from continuum.steppers.rkl2.tableau import DP_A

@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _row_dp_sum(Us, U0, V, K0, K1, K2, K3, K4, q0, q1, q2, q3, q4, q5):
    """One row of :func:`_dp_stage`'s sum (row slices; one store array, so that LLVM vectorises)."""
    for j in range(Us.size):
        Us[j] = U0[j] + q0 * V[j] + q1 * K0[j] + q2 * K1[j] + q3 * K2[j] + q4 * K3[j] + q5 * K4[j]


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _row_theta(Fs, Us, lo, hi):
    """One row of Theta = U^{-2} and the bit-pattern extrema (floatbits.bits) of U."""
    for j in range(Us.size):
        u = Us[j]
        Fs[j] = 1.0 / (u * u)
        bu = bits(u)
        lo, hi = min(lo, bu), max(hi, bu)
    return lo, hi


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _dp_stage(Fst, Ust, U0, V, K, i, h, rows):
    """Theta = U^{-2} of DP5 stage i's argument U = U0 + h sum_m DP_A[i, m] k_m over the valid cells
    (rows of :func:`.loop.row_record`; k_0 = V, k_m = K[m - 1]) into Fst (Ust: the U). Returns whether
    every U is positive and finite (bit-pattern extrema: branch-free). All six terms in one loop
    (the unused ones have weight 0), over row slices."""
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


@kernel
def dp5(F, R, U, V, FR, F1, R1, U1, V1, FR1, K, KR, Fst, Rst, Ust, h, W, G, S):
    """One Dormand-Prince 5(4) step of length h of the whole conduction level (conduction and the
    local sink unsplit: :func:`.rate.full_rate`) in U = Theta_T^{-1/2} (in which the constant-X Haff flow is
    linear, integrated exactly) and Theta_R, from (F, R) with its rates (U, V, FR) to (F1, R1) with
    theirs (U1, V1, FR1; the last stage, FSAL). Returns (ok, embedded estimate of :func:`.estimators.dp_error`);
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
            full_rate(F1, R1, U1, V1, FR1, W, G, S)
        else:
            full_rate(Fst, Rst, Ust[:0], K[i - 1], KR[i - 1], W, G, S)
    return True, dp_error(F1, U1, V, K, V1, R1, FR, KR, FR1, h, rows, rot)
