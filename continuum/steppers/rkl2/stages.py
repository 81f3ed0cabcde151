"""The RKL2 conduction step D(dt) of the rkl2 stepper: the compiled passes over the ghost-padded
arrays (ghost cells and psi, the conduction operator, the stage rows) and the s-stage step.

D integrates the conduction alone,
    dTheta/dt = L(Theta) = inv_cap sum_faces +-k_f (psi_b - psi_a),   psi = (2/3) Theta^{3/2}
(continuum.discretisation.stencils' flux; closures.conductivity.flux_potential), by s RKL2 stages
(the recurrence and its coefficients: tableau.py). D(dt) Y_0 = Y_s.

Two forms of the step:
  - :func:`rkl2_rows`, the stepper's: the stages run row by row over a contiguous last axis
    (the rows of :func:`.loop.row_record`). Each stage writes the new
    values and their psi in one pass through a row buffer (one store array per loop, so that LLVM
    vectorises), the ghosts and their psi are filled after; with uniform coefficients (the grid
    record's flag) from the scalar conductances, else from the faces' own (the same operator as
    the flat form's :func:`conduction`).
  - :func:`rkl2`, the flat form over the whole padded array (one loop serves 1D, 2D and 3D: a
    missing axis has stride 0 and contributes psi - psi = 0; a select keeps ghost positions at 0).
    It does not vectorise and is kept as the independent form the row kernels are tested against.
The ghost cells are one gather from the walls' linear forms Theta_g = alpha Theta_i + beta
(FieldProblem.ghosts; the grid record of :func:`.loop.grid_record`).
"""

from __future__ import annotations

import numpy as np

from closures._compile import kernel
from closures.conductivity import flux_potential

from continuum.discretisation.floatbits import ERROR_MODEL, FASTMATH
from continuum.discretisation.rkl2 import rkl2_coefficients

# -- passes over the flat, ghost-padded arrays -----------------------------------------------
@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _ghosts_and_psi(Y, psi, gidx, gsrc, galpha, gbeta):
    """Ghost cells of Y from the walls' linear forms, then psi = flux potential of every cell."""
    for g in range(gidx.size):
        Y[gidx[g]] = galpha[g] * Y[gsrc[g]] + gbeta[g]
    for f in range(Y.size):
        psi[f] = flux_potential(Y[f])


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def conduction(psi, f, K0, K1, K2, s0, s1, s2):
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
            v = icap[f] * conduction(psi, f, K0, K1, K2, s0, s1, s2)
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
            div = conduction(psi, f, K0, K1, K2, s0, s1, s2)
            v = mu * Y1[f] + nu * Y2[f] + c0 * Y0[f] + mut_dt * icap[f] * div + gt_dt * L0[f]
            out[f] = v if valid[f] else 0.0


@kernel
def rkl2(Y0, dt, s, W, G):
    """D(dt) Y0 by s >= 2 RKL2 stages; W = (L0, psi, A, B, C) work arrays, G = the grid record
    (:func:`.loop.grid_record`). Returns the array that holds Y_s (one of A, B, C). The flat form
    of the step, which the row kernels (:func:`rkl2_rows`, the stepper's) are tested against."""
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
def psi_all(Y, psi):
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
    store array per loop, so that LLVM vectorises)."""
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
    """:func:`_stage_rows` with the faces' own conductances and capacities (KR of
    :func:`.loop.row_record`)."""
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
    :func:`.loop.row_record`): the flat form's operator (:func:`conduction`) over contiguous rows."""
    sa, sb, a0, a1, b0, b1, c1 = rows
    Ka, Kb, Kc, icap = KR
    for a in range(a0, a1):
        for b in range(b0, b1):
            base = a * sa + b * sb
            for f in range(base + 1, base + c1):
                v = icap[f] * conduction(pin, f, Ka, Kb, Kc, sa, sb, 1)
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
def rkl2_rows(Y0, dt, s, W, G, rows, k, KR):
    """D(dt) Y0 as :func:`rkl2` over the rows of :func:`.loop.row_record`: one pass per stage (psi
    of the stage's result written with it, the ghosts and their psi filled after); the uniform
    kernels (conductances k) where G's flag says so, else the faces' own (KR)."""
    L0, pa, pb = W[0], W[1], W[5]
    tmp = np.empty(rows[6])
    bufs = (W[2], W[3], W[4])
    gidx, gsrc, galpha, gbeta = G[0], G[1], G[2], G[3]
    ic = G[7][0]
    w1 = 4.0 / (s * s + s - 2.0)
    for g in range(gidx.size):
        Y0[gidx[g]] = galpha[g] * Y0[gsrc[g]] + gbeta[g]
    psi_all(Y0, pa)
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
