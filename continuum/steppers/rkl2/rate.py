"""The whole conduction level's rate for the rkl2 stepper: conduction plus the local sink, unsplit,
in the variables of the rkc estimate and the DP5 step; and the state's extreme rates.

:func:`full_rate` gives, at (Theta_T, Theta_R),
    dTheta_T/dt = L(Theta_T) + the local sink rate,   dTheta_R/dt = the local sink rate,
with L the conduction operator of the RKL2 stages (stages.py) and the sink rate
closures.kernels.homogeneous_rates (-b Theta^{3/2} with constant X, closures.kernels.haff_rate),
in U = Theta_T^{-1/2}: V = dU/dt = -U^3 (dTheta_T/dt)/2. In U the constant-X Haff flow is linear,
so that neither the rkc estimate (estimators.py) counts the exact sink step as an error nor DP5
(dp5.py) makes one on it. :func:`state_rates` gives the largest Theta_T and the fastest local
relaxation rate [1/s] of a state, for a step that does not start with a sink step (DP5).
"""

from __future__ import annotations

import math

import numpy as np

from closures._compile import kernel
from closures.kernels import haff_rate, homogeneous_rates, local_sink_step

from continuum.discretisation.floatbits import ERROR_MODEL, FASTMATH, bits, from_bits
from continuum.steppers.rkl2.stages import conduction, psi_all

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
    """closures.kernels.homogeneous_rates at one point, compiled as a function of its own (not
    inlined into the loop, which keeps the solver's compile time down: docs/performance/rkl2.md)."""
    return homogeneous_rates(theta_t, theta_r, coef, p)


@kernel(inline="always", fastmath=FASTMATH, error_model=ERROR_MODEL)
def _row_rate_u(V, U, Pc, Pan, Pap, Pbn, Pbp, Y, cf, ka, kb, kc, b_const):
    """One row of :func:`full_rate` with uniform conductances and constant X (row slices as in
    :func:`.stages._row_combine`; one store array per loop, so that LLVM vectorises)."""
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
def full_rate(F, R, U, V, FR, W, G, S):
    """The whole conduction level's rate at (F, R) in the variables of the rkc estimate: U =
    Theta_T^{-1/2}, V = dU/dt (full layout, valid cells) and FR = dTheta_R/dt (compact), with
    dTheta_T/dt = the conduction L(F) (the stages' operator: stencils' flux of psi) plus the
    local sink rate (closures.kernels.homogeneous_rates; -b Theta^{3/2} with constant X). Writes
    F's ghost cells; W[1] is scratch (psi). One pass over the rows of :func:`.loop.row_record`. U of size
    0: V and FR only (DP5's stages, which hold their U)."""
    coef, p, b_const, rot = S[1], S[2], S[3], S[4]
    sa, sb, a0, a1, b0, b1, c1 = S[9]
    k, KR = S[10], S[11]
    psi = W[1]
    for g in range(G[0].size):
        F[G[0][g]] = G[2][g] * F[G[1][g]] + G[3][g]
    psi_all(F, psi)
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
                        lt = icap[f] * conduction(psi, f, Ka, Kb, Kc, sa, sb, 1)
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
def _row_max(Y, cf, tmax, smax):
    """One row of :func:`_row_extrema` (bit-pattern maxima of positive values: floatbits.bits)."""
    for j in range(Y.size):
        th = Y[j]
        tmax = max(tmax, bits(th))
        smax = max(smax, bits(cf[j] * math.sqrt(th)))
    return tmax, smax


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def _row_extrema(F, coef, rows):
    """(max Theta, max coef sqrt(Theta)) over the valid cells (rows of :func:`.loop.row_record`; F positive)."""
    sa, sb, a0, a1, b0, b1, c1 = rows
    w = c1 - 1
    tmax, smax = np.int64(0), np.int64(0)
    c = 0
    for a in range(a0, a1):
        for b in range(b0, b1):
            f = a * sa + b * sb + 1
            tmax, smax = _row_max(F[f:f + w], coef[c:c + w], tmax, smax)
            c += w
    return from_bits(tmax), from_bits(smax)


@kernel
def state_rates(F, R, vidx, coef, p, b_const, rot, rows):
    """(largest Theta_T, fastest local relaxation rate [1/s]) of the valid cells: what :func:`.sink.sink`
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
