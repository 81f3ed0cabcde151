"""The compiled adaptive loop of the rkl2 stepper and the records it reads.

:func:`loop` takes the steps from t to t_end: with ``adaptive`` (dt_fixed <= 0) under the error
control of the chosen estimator (estimators.py: the accuracy contract, the step-size rule, the
rejections), with the rkc estimate and ``high_order`` each step the cheaper of an RKL2 step and a
DP5 step (dp5.py); every RKL2 step is sink.strang, S(dt/2) D(dt) S(dt/2). With ``adaptive=False``
the given dt is taken as one Strang step each (no doubling, no error estimate), with the stages
chosen from the stiffness (sink.py); a step that would need more than ``max_stages`` stages, or
one that produced a non-positive temperature, ends the loop with its status (the solver raises
SolverFailure).

The arrays are kept in the full (ghost-padded) layout, flattened (stages.py): one compiled loop
serves 1D, 2D and 3D. :func:`grid_record` describes the conduction operator over that layout
(ghost gathers, face conductances, inverse capacities, strides, the uniform flag),
:func:`row_record` the same layout as rows of a contiguous last axis for the row kernels, and
:func:`loop_record` bundles them with the sink's and the stage choice's parameters.
"""

from __future__ import annotations

import math

import numpy as np

from closures._compile import kernel

from continuum.discretisation.rkl2 import MAX_STAGES, stages_for
from continuum.steppers.base import conduction_bound_hat, is_uniform
from continuum.steppers.rkl2.dp5 import dp5
from continuum.steppers.rkl2.estimators import (CHECK_EVERY, RKC_ROUNDOFF, difference, extrapolate, history_estimate,
                                                rates, rkc_estimate)
from continuum.steppers.rkl2.rate import full_rate, state_rates
from continuum.steppers.rkl2.sink import strang
from continuum.steppers.rkl2.tableau import DP5_COST, DP5_STABILITY, RKL2_STEP_COST

@kernel(nogil=True)  # run in a worker thread (steppers.base.interruptible)
def loop(F, R, t, t_end, dt_start, dt_fixed, accuracy, max_steps, estimator, factor, high_order, G, S):
    """Steps from t to t_end. Returns (t, steps, rejected, stages, status, F, R, dp5_steps) with F, R
    the arrays that hold the final state; status 0 ok, 1 non-positive temperature, 2 too many
    stages, 3 the step fell below 1e-14 t (a stuck adaptive run). ``estimator``: 0 step
    doubling, 1 the history estimate (step doubling until two earlier rates are known), 2 step
    doubling with local extrapolation, 3 the rkc estimate (estimators.py). ``high_order``
    (with the rkc estimate): each step is the cheaper per unit time of the RKL2 step and a DP5
    step (dp5.py)."""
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
    tcur, rcur = state_rates(F, R, vidx, coef, p, b_const, rot, S[9]) if ho else (0.0, 0.0)
    dt5 = np.inf  # DP5's step proposal (none yet: its stability limit)
    steps, rejected, stages, status, hsteps = 0, 0, 0, 0, 0
    dt = dt_start
    while t < t_end * (1.0 - 1e-14) and steps < max_steps:
        if dt_fixed > 0.0:
            h = min(dt_fixed, t_end - t)
            status, s, rate, _ = strang(F, R, F1, R1, h, 0.5 * h, 0.5 * h, 0.0, Y0, Rh, W, G, S, D)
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
                full_rate(F, R, U, V, FR, W, G, S)
                have_rate = True
            rho = lam_hat * math.sqrt(max(tcur, theta_wall))
            stab5 = cfl * DP5_STABILITY / (rho + rcur) if rho + rcur > 0.0 else np.inf
            h5 = min(dt5, stab5)
            if DP5_COST * dt < (stages_for(dt * rho, cfl, max_stages) + RKL2_STEP_COST) * h5:
                h = min(h5, t_end - t)
                if h < 1e-14 * max(abs(t), 1e-300):
                    status = 3
                    break
                tcur, rcur = state_rates(F, R, vidx, coef, p, b_const, rot, S[9])
                ok, est5 = dp5(F, R, U, V, FR, F1, R1, U1, V1, FR1, K, KD, Fst, Rst, Ust, h, W, G, S)
                stages += int(DP5_COST)
                if not ok:
                    dt5 = 0.5 * h  # a stage left the positive range: reject, never clip
                    rejected += 1
                    continue
                r = rcur if rcur > 0.0 else 1.0
                tol = max(accuracy * r * h, RKC_ROUNDOFF * (1.0 + h * rho))
                if est5 <= tol:
                    # the RKL2 step this trajectory would allow (its rkc estimate over the same step)
                    est2 = rkc_estimate(F1, U, U1, V, V1, R, R1, FR, FR1, h, S[9], rot)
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
            st1, s1, rate, tm1 = strang(F, R, F1, R1, h, 0.5 * h, 0.5 * h, 0.0, Y0, Rh, W, G, S, D)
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
                    full_rate(F, R, U, V, FR, W, G, S)
                    have_rate = True
                full_rate(F1, R1, U1, V1, FR1, W, G, S)
                stages += 2  # the rate and the estimate: measured about 2 stages' work
                est = rkc_estimate(F1, U, U1, V, V1, R, R1, FR, FR1, h, S[9], rot)
                # no step is refused for an estimate at its round-off level (the rates' round-off,
                # eps rho Theta, enters as 6 dt f: an initial jump at a thermal wall at accuracy
                # 1e-8 otherwise drives dt to zero)
                tol = max(tol, RKC_ROUNDOFF * (1.0 + 0.5 * (s1 * s1 + s1 - 2.0)))
            else:
                est = factor * history_estimate(F1, F, R1, R, D, h, mid, mp1, mp2, s1, g, gp1, gp2, q, qp1, qp2,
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
        st1, s1, rate, _ = strang(F, R, F1, R1, h, 0.5 * h, 0.5 * h, 0.0, Y0, Rh, W, G, S, D)
        merge = estimator != 1 and not total
        st2, s2, _, tm2 = strang(F, R, F2, R2, 0.5 * h, 0.25 * h, 0.5 * h if merge else 0.25 * h, 0.0,
                                  Y0, Rh, W, G, S, Da)
        st3, s3 = 1, 0
        if st2 == 0:
            st3, s3, _, _ = strang(F2, R2, F3, R3, 0.5 * h, 0.0 if merge else 0.25 * h, 0.25 * h, tm2,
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
        est = difference(F1, F3, R1, R3, vidx, rot) / 3.0
        if estimator == 1 and nhist >= 2:
            # calibrate the history estimate of this step (F1, one step h) on the doubling's
            mid = t + 0.5 * h
            raw = history_estimate(F1, F, R1, R, D, h, mid, mp1, mp2, s1, g, gp1, gp2, q, qp1, qp2,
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
                rates(gp2, F2, F, Da, 0.5 * h, vidx, total)
                rates(gp1, F3, F2, Db, 0.5 * h, vidx, total)
                if rot:
                    rates(qp2, R2, R, Da, 0.5 * h, ridx, True)
                    rates(qp1, R3, R2, Db, 0.5 * h, ridx, True)
            mp2, mp1, nhist = t + 0.25 * h, t + 0.75 * h, 2
            since_check = 0
            if estimator == 2:
                extrapolate(F3, F1, R3, R1, vidx, rot)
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
    uni = bool(is_uniform(icap, *faces))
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
    :func:`loop` and :func:`.sink.strang` read. cmax = b_const max(coef)/2 [m^{-1}], the Haff cooling
    rate per sqrt(Theta) of the fastest-cooling cell, with ``haff_conduction`` and constant X
    (else -1: the conduction step takes dt itself; sink.py)."""
    G, vidx = grid_record(problem, grid)
    coef = np.ascontiguousarray(problem.coef, float).ravel()
    b_const = float(problem.b_const)
    cmax = 0.5 * b_const * float(coef.max()) if haff_conduction and b_const >= 0.0 and coef.size else -1.0
    S = (vidx, coef, problem.sink, b_const, bool(problem.rotating),
         conduction_bound_hat(problem, grid), float(problem.hottest_wall()), float(cfl), int(max_stages),
         *row_record(grid, G), cmax)
    return G, vidx, S
