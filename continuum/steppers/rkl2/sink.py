"""The local sink step of the rkl2 stepper and its Strang composition with the conduction step.

One step of length dt is the Strang splitting
    S(dt/2) D(dt) S(dt/2)
(:func:`strang`) of the local sink S and the conduction D (stages.py). S has no transport
(:func:`sink`: closures.kernels.local_sink_step, second order and positive for any step: the
exact Haff step with the sink coefficient at the midpoint for Theta_T, the exact exponential step
of dTheta_R/dt = P - D Theta_R with P, D >= 0 for Theta_R; with constant X the Haff step
closures.kernels.haff_step, exact). It runs over the valid cells only (index list), where it also
checks positivity. With uniform coefficients and constant X it runs over the rows of
:func:`.loop.row_record` instead (:func:`sink_rows`: branch-free, bit-pattern extrema as in
continuum.steppers.fused, so that it vectorises; the same values).

D's stage count s is the least with dt rho <= cfl (s^2 + s - 2)/2 (tableau.stages_for), chosen
anew every step: rho = lam_hat sqrt(Theta_max) is the conduction operator's spectral bound of
continuum.steppers.fused (lam_hat = max inv_cap kappa_hat sum_axes 4/dx^2; Theta_max the largest
temperature of D's start or of a thermal wall).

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
conservative (one factor for every face) and positive (the stages are chosen for dt_c). With a
varying X (Model II, e(v)) the sink is not Haff's flow and dt_c = dt. (What this factor changes
in measured errors: docs/performance/rkl2.md.)

Sink steps may be merged: S(a) S(b) = S(a + b), exact for the constant-X Haff step (a flow),
second order otherwise (:func:`strang` with pre = 0; the step doubling's halves, estimators.py).
"""

from __future__ import annotations

import math

import numpy as np

from closures._compile import kernel
from closures.kernels import haff_conduction_time, haff_step, local_sink_step

from continuum.discretisation.floatbits import ERROR_MODEL, FASTMATH, INF_BITS, bits, from_bits
from continuum.discretisation.rkl2 import stages_for
from continuum.steppers.rkl2.stages import rkl2_rows

@kernel(error_model=ERROR_MODEL)
def sink(Fin, Rin, Fout, Rout, vidx, coef, p, b_const, rot, h):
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
    bit-pattern extrema (floatbits.bits) of the old and new values (lo, hi), of the new ones (tmx)
    and of the relaxation rates b sqrt(Theta) (smx): branch-free but haff_step's select, one vector loop."""
    for j in range(src.size):
        th = src[j]
        sq = math.sqrt(abs(th))
        b = b_const * cf[j]
        new = haff_step(th, sq, b, h)
        dst[j] = new
        bo, bn = bits(th), bits(new)
        lo, hi = min(lo, min(bo, bn)), max(hi, max(bo, bn))
        tmx, smx = max(tmx, bn), max(smx, bits(b * sq))
    return lo, hi, tmx, smx


@kernel(fastmath=FASTMATH, error_model=ERROR_MODEL)
def sink_rows(Fin, Fout, coef, b_const, h, rows):
    """:func:`sink` for constant X (b_const >= 0) over the rows of :func:`.loop.row_record` (the valid
    cells of a row are contiguous in the full layout and in the compact ``coef``): the same values
    (haff_step) and the same (ok, max Theta_T', fastest rate) without the index gather and the
    branches, so that it vectorises. A value that is not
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
    return ok, from_bits(tmx), from_bits(smx)


@kernel
def _sink_any(Fin, Rin, Fout, Rout, vidx, coef, p, b_const, rot, h, fast, rows):
    """:func:`sink_rows` where it applies (uniform coefficients, constant X: ``fast``), else :func:`sink`."""
    if fast:
        if rot:
            Rout[:] = Rin
        return sink_rows(Fin, Fout, coef, b_const, h, rows)
    return sink(Fin, Rin, Fout, Rout, vidx, coef, p, b_const, rot, h)


@kernel
def strang(Fin, Rin, Fout, Rout, dt, pre, post, tmax_in, Y0, Rh, W, G, S, D):
    """One step S(post) D(dt) S(pre) from (Fin, Rin) to (Fout, Rout); pre = post = dt/2 is the
    Strang step. pre = 0 starts the conduction from Fin itself (the sink before it was merged into
    the previous step's ``post``: S(a) S(b) = S(a + b), exact for the constant-X Haff step, second
    order otherwise) with ``tmax_in`` its largest Theta_T (the previous call's returned value).

    S = (vidx, coef, p, b_const, rot, lam_hat, theta_wall, cfl, max_stages, rows, k, KR, cmax)
    (cmax: :func:`.loop.loop_record`'s Haff-conduction coefficient, <= 0 for none).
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
    Ys = rkl2_rows(Yin, dtc, s, W, G, rows, k, KR)
    if D.size > 0:
        for c in range(vidx.size):
            D[c] = Ys[vidx[c]] - Yin[vidx[c]]
    ok, tmax, _ = _sink_any(Ys, Rmid, Fout, Rout, vidx, coef, p, b_const, rot, post, fast, rows)
    return (0 if ok else 1), s, rate, tmax
