"""The per-cell passes of the hydrodynamic step loop (continuum.discretisation.hydro_kernels),
compiled per literal dimension: no formula here.

A pass reads a cell's conserved variables U = (m, m u_1 .. m u_d, E, R) (hydro_kernels' layout:
C-contiguous (var, i, j, k), active axes first, two ghost layers on each), computes, and stores;
each is one function per literal dimension d = 1, 2, 3 (``_<pass>_<d>``) behind a dispatcher
that takes d at run time. What makes them fast (benchmarks/bench_hydro_step.py,
docs/performance/README.md, "Hydrodynamic level: step cost"):
* the literal d: the loops over the missing axes have the constant bounds (0, 1), so that the
  innermost loop runs along the last active axis, contiguous in memory (with a run-time d the
  innermost loop of a 2D grid has one iteration per cell), and the component loops unroll;
* a cell's values are all loaded before anything is stored (the output arrays may alias the
  input for all the compiler knows, so a store between two loads forces a reload and blocks
  vectorising);
* the state check is a branch-free reduction (min, max, and a sum that is NaN if any value is
  not finite) fused into the pass that makes the state; only a failed check looks for the first
  offending cell (hydro_kernels.check_state's loop), so the verdict and the cell are those of
  check_state, bit for bit.
Every value equals that of hydro_kernels' generic per-cell functions bit for bit (the same
operations in the same order; tests/test_hydro_cells.py).
"""

from __future__ import annotations

import math

from closures._compile import kernel
from closures.conductivity import flux_potential
from closures.kernels import collision_coefficient_kernel, haff_step
from closures.transport import transport_density_heat, transport_hats

#: numba's "numpy" error model (hydro_kernels.ERROR_MODEL): a division by zero gives inf or NaN,
#: which the state checks reject
ERROR_MODEL = "numpy"


@kernel(inline="always", error_model=ERROR_MODEL)
def layout(X):
    """(X flattened, the flat size of one variable, the flat strides of axes 0 and 1) of a
    C-contiguous (var, i, j, k) array: a cell's variable v is X[v * vs + (i s1 + j s2 + k)]."""
    s2 = X.shape[3]
    s1 = X.shape[2] * s2
    return X.reshape(X.size), X.shape[1] * s1, s1, s2


@kernel(inline="always", error_model=ERROR_MODEL)
def box(nd, g, n):
    """Loop bounds (i_lo, i_hi, j_lo, j_hi, q_lo, q_hi) of the interior cells for a literal
    dimension nd: a cell is q = i s1 + j s2 + q' with q' in [q_lo, q_hi), the innermost range
    along the last active axis (contiguous: a missing axis has extent 1, so a 2D grid's s2 is 1
    and a 1D grid's s1 is 1); the loops over missing axes have the bounds (0, 1)."""
    if nd == 1:
        return 0, 1, 0, 1, g[0], g[0] + n[0]
    if nd == 2:
        return g[0], g[0] + n[0], 0, 1, g[1], g[1] + n[1]
    return g[0], g[0] + n[0], g[1], g[1] + n[1], g[2], g[2] + n[2]


@kernel(inline="always", error_model=ERROR_MODEL)
def _momenta(Uf, q, vs, nd):
    """The momentum components (m u_1, m u_2, m u_3) of cell q, 0 beyond nd."""
    p1 = Uf[vs + q]
    p2 = Uf[2 * vs + q] if nd > 1 else 0.0
    p3 = Uf[3 * vs + q] if nd > 2 else 0.0
    return p1, p2, p3


@kernel(inline="always", error_model=ERROR_MODEL)
def _square_sum(p1, p2, p3, nd):
    """p_1^2 + .. + p_nd^2 summed in axis order from 0.0 (as hydro_kernels' component loops)."""
    s = 0.0 + p1 * p1
    if nd > 1:
        s += p2 * p2
    if nd > 2:
        s += p3 * p3
    return s


# ------------------------------------------------------------------------------------------
# primitives and coefficients (hydro_kernels.primitives_coefficients)
# ------------------------------------------------------------------------------------------
@kernel(inline="always", error_model=ERROR_MODEL)
def _prim_coef_body(U, W, C, nd, ncomp, rot, rho, transport, h, g, n):
    Uf, vs, s1, s2 = layout(U)
    Wf = W.reshape(W.size)
    Cf = C.reshape(C.size)
    h0 = h[0]
    h1 = h[1]
    h2 = h[2]
    inv2 = 0.0 + 1.0 / (h0 * h0)
    if nd > 1:
        inv2 += 1.0 / (h1 * h1)
    if nd > 2:
        inv2 += 1.0 / (h2 * h2)
    amax = 0.0
    dmax = 0.0
    i0, i1, j0, j1, k0, k1 = box(nd, g, n)
    for i in range(i0, i1):
        for j in range(j0, j1):
            base = i * s1 + j * s2
            for q in range(base + k0, base + k1):
                m = Uf[q]
                p1, p2, p3 = _momenta(Uf, q, vs, nd)
                e = Uf[(nd + 1) * vs + q]
                r_e = Uf[(nd + 2) * vs + q] if rot > 0.0 else 0.0
                u1 = p1 / m
                ke = 0.0 + u1 * p1
                u2 = 0.0
                u3 = 0.0
                if nd > 1:
                    u2 = p2 / m
                    ke += u2 * p2
                if nd > 2:
                    u3 = p3 / m
                    ke += u3 * p3
                th = (e - 0.5 * ke) / (ncomp * m)
                tr = r_e / (rot * m) if rot > 0.0 else 0.0
                phi = m / rho
                ph, c2, eta_h, zeta_h, kap_h = transport_hats(phi, transport)
                present, mu_h = transport_density_heat(phi, transport)
                sq = math.sqrt(abs(th))
                psi = flux_potential(th)
                c = math.sqrt(c2 * abs(th))
                r = 0.0 + (abs(u1) + c) / h0
                if nd > 1:
                    r += (abs(u2) + c) / h1
                if nd > 2:
                    r += (abs(u3) + c) / h2
                dv = (2.0 * eta_h + zeta_h) * sq / m
                dh = kap_h * sq / (ncomp * m)
                d = 2.0 * max(dv, dh) * inv2
                Wf[q] = m
                Wf[vs + q] = u1
                if nd > 1:
                    Wf[2 * vs + q] = u2
                if nd > 2:
                    Wf[3 * vs + q] = u3
                Wf[(nd + 1) * vs + q] = th
                Wf[(nd + 2) * vs + q] = tr
                Cf[q] = ph
                Cf[vs + q] = c2
                Cf[2 * vs + q] = eta_h * sq
                Cf[3 * vs + q] = zeta_h * sq
                Cf[4 * vs + q] = kap_h
                Cf[5 * vs + q] = psi
                if present:  # (a constant of the record's type)
                    Cf[6 * vs + q] = mu_h * th * sq
                amax = max(amax, r)
                dmax = max(dmax, d)
    return amax, dmax


@kernel(error_model=ERROR_MODEL)
def _prim_coef_1(U, W, C, ncomp, rot, rho, transport, h, g, n):
    return _prim_coef_body(U, W, C, 1, ncomp, rot, rho, transport, h, g, n)


@kernel(error_model=ERROR_MODEL)
def _prim_coef_2(U, W, C, ncomp, rot, rho, transport, h, g, n):
    return _prim_coef_body(U, W, C, 2, ncomp, rot, rho, transport, h, g, n)


@kernel(error_model=ERROR_MODEL)
def _prim_coef_3(U, W, C, ncomp, rot, rho, transport, h, g, n):
    return _prim_coef_body(U, W, C, 3, ncomp, rot, rho, transport, h, g, n)


@kernel(error_model=ERROR_MODEL)
def primitives_coefficients(U, W, C, nd, ncomp, rot, rho, transport, h, g, n):
    """W = (m, u_1..u_d, Theta_T, Theta_R) and C = (p_hat, c^2/Theta, eta, zeta_b, kappa_hat, psi,
    mu_phi) of the interior cells from U (hydro_kernels.primitives and cell_coefficients in one
    pass: the transport closures closures.transport.transport_hats, the conductivity's flux
    potential; eta, zeta_b in Pa s 3D, hat times sqrt(Theta)). Returns (max wave rate
    sum_a (|u_a| + c)/h_a, max diffusion rate 2 D sum_a 1/h_a^2) [1/s] over them, D the larger of
    the longitudinal viscous diffusivity (2 eta + zeta_b)/m and the thermal kappa/((N/2) m)."""
    if nd == 1:
        return _prim_coef_1(U, W, C, ncomp, rot, rho, transport, h, g, n)
    if nd == 2:
        return _prim_coef_2(U, W, C, ncomp, rot, rho, transport, h, g, n)
    return _prim_coef_3(U, W, C, ncomp, rot, rho, transport, h, g, n)


# ------------------------------------------------------------------------------------------
# the state check (hydro_kernels.check_state's verdict, fused into the passes below)
# ------------------------------------------------------------------------------------------
@kernel(inline="always", error_model=ERROR_MODEL)
def _verdict(mmin, mmax, emin, rmin, bad, rho, packing):
    """Whether every cell of a reduction is in the fluid range: m > 0, internal energy > 0,
    R >= 0, phi < packing and every value finite (``bad``: a sum of x - x, NaN for any inf or NaN)."""
    return mmin > 0.0 and emin > 0.0 and rmin >= 0.0 and bad == 0.0 and mmax / rho < packing


@kernel(inline="always", error_model=ERROR_MODEL)
def _cell_reduce(Uf, q, vs, nd, rot, mmin, mmax, emin, rmin, bad):
    """The state check's reduction (_verdict) updated with cell q of Uf."""
    m = Uf[q]
    p1, p2, p3 = _momenta(Uf, q, vs, nd)
    e = Uf[(nd + 1) * vs + q]
    eint = e - 0.5 * _square_sum(p1, p2, p3, nd) / m
    bad += (m - m) + (e - e) + (eint - eint)
    if rot > 0.0:
        r_e = Uf[(nd + 2) * vs + q]
        rmin = min(rmin, r_e)
        bad += r_e - r_e
    return min(mmin, m), max(mmax, m), min(emin, eint), rmin, bad


@kernel(inline="always", error_model=ERROR_MODEL)
def _state_ok_body(U, nd, rot, rho, packing, g, n):
    Uf, vs, s1, s2 = layout(U)
    mmin, mmax, emin, rmin, bad = math.inf, 0.0, math.inf, math.inf, 0.0
    i0, i1, j0, j1, k0, k1 = box(nd, g, n)
    for i in range(i0, i1):
        for j in range(j0, j1):
            base = i * s1 + j * s2
            for q in range(base + k0, base + k1):
                mmin, mmax, emin, rmin, bad = _cell_reduce(Uf, q, vs, nd, rot, mmin, mmax, emin, rmin, bad)
    return _verdict(mmin, mmax, emin, rmin, bad, rho, packing)


@kernel(error_model=ERROR_MODEL)
def _state_ok_1(U, rot, rho, packing, g, n):
    return _state_ok_body(U, 1, rot, rho, packing, g, n)


@kernel(error_model=ERROR_MODEL)
def _state_ok_2(U, rot, rho, packing, g, n):
    return _state_ok_body(U, 2, rot, rho, packing, g, n)


@kernel(error_model=ERROR_MODEL)
def _state_ok_3(U, rot, rho, packing, g, n):
    return _state_ok_body(U, 3, rot, rho, packing, g, n)


@kernel(error_model=ERROR_MODEL)
def state_ok(U, nd, rot, rho, packing, g, n):
    """Whether every interior cell of U is in the fluid range (hydro_kernels.check_state returns OK):
    m > 0, Theta_T > 0, Theta_R >= 0 (rot > 0), phi = m/rho < packing, all finite."""
    if nd == 1:
        return _state_ok_1(U, rot, rho, packing, g, n)
    if nd == 2:
        return _state_ok_2(U, rot, rho, packing, g, n)
    return _state_ok_3(U, rot, rho, packing, g, n)


# ------------------------------------------------------------------------------------------
# the SSP-RK2 updates with the state check of their result
# ------------------------------------------------------------------------------------------
@kernel(inline="always", error_model=ERROR_MODEL)
def _heun(Uf, U1f, dUf, p, dt, average):
    """One value of Heun's stages: U1 = U + dt dU (``average`` False) or U = (U + U1 + dt dU)/2."""
    if average:
        Uf[p] = 0.5 * (Uf[p] + U1f[p] + dt * dUf[p])
    else:
        U1f[p] = Uf[p] + dt * dUf[p]


@kernel(inline="always", error_model=ERROR_MODEL)
def _rk_body(U, U1, dU, dt, average, nd, rot, rho, packing, g, n):
    """average False: U1 = U + dt dU; True: U = (U + U1 + dt dU)/2; over the interior cells, and
    the state check of the result."""
    Uf, vs, s1, s2 = layout(U)
    U1f = U1.reshape(U1.size)
    dUf = dU.reshape(dU.size)
    nv = U.shape[0]  # nd + 2, or nd + 3 with Theta_R
    mmin, mmax, emin, rmin, bad = math.inf, 0.0, math.inf, math.inf, 0.0
    i0, i1, j0, j1, k0, k1 = box(nd, g, n)
    out = U if average else U1
    Of = out.reshape(out.size)
    for i in range(i0, i1):
        for j in range(j0, j1):
            base = i * s1 + j * s2
            for q in range(base + k0, base + k1):
                for v in range(nd + 2):  # (a literal bound: unrolled)
                    _heun(Uf, U1f, dUf, v * vs + q, dt, average)
                if nv > nd + 2:
                    _heun(Uf, U1f, dUf, (nd + 2) * vs + q, dt, average)
                mmin, mmax, emin, rmin, bad = _cell_reduce(Of, q, vs, nd, rot, mmin, mmax, emin, rmin, bad)
    return _verdict(mmin, mmax, emin, rmin, bad, rho, packing)


@kernel(error_model=ERROR_MODEL)
def _rk_1(U, U1, dU, dt, average, rot, rho, packing, g, n):
    return _rk_body(U, U1, dU, dt, average, 1, rot, rho, packing, g, n)


@kernel(error_model=ERROR_MODEL)
def _rk_2(U, U1, dU, dt, average, rot, rho, packing, g, n):
    return _rk_body(U, U1, dU, dt, average, 2, rot, rho, packing, g, n)


@kernel(error_model=ERROR_MODEL)
def _rk_3(U, U1, dU, dt, average, rot, rho, packing, g, n):
    return _rk_body(U, U1, dU, dt, average, 3, rot, rho, packing, g, n)


@kernel(error_model=ERROR_MODEL)
def rk_update(U, U1, dU, dt, average, nd, rot, rho, packing, g, n):
    """SSP-RK2's two stages (Heun) over the interior cells: ``average``
    False: U1 = U + dt dU; True: U = (U + U1 + dt dU)/2. Returns state_ok of the result."""
    if nd == 1:
        return _rk_1(U, U1, dU, dt, average, rot, rho, packing, g, n)
    if nd == 2:
        return _rk_2(U, U1, dU, dt, average, rot, rho, packing, g, n)
    return _rk_3(U, U1, dU, dt, average, rot, rho, packing, g, n)


# ------------------------------------------------------------------------------------------
# Haff's exact sink step (hydro_kernels.sink_half's path for a constant X without Theta_R)
# ------------------------------------------------------------------------------------------
@kernel(inline="always", error_model=ERROR_MODEL)
def _haff_body(U, U1, dU, dt_rk, average, dt, nd, ncomp, rho, light, b_per_coef, packing, g, n):
    """Haff's step of dt in every interior cell, after Heun's second stage U = (U + U1 + dt_rk dU)/2
    in the same pass when ``average`` (a literal) is true."""
    Uf, vs, s1, s2 = layout(U)
    U1f = U1.reshape(U1.size)
    dUf = dU.reshape(dU.size)
    removed = 0.0
    rmax = 0.0
    mmin, mmax, emin, rmin, bad = math.inf, 0.0, math.inf, math.inf, 0.0
    i0, i1, j0, j1, k0, k1 = box(nd, g, n)
    for i in range(i0, i1):
        for j in range(j0, j1):
            base = i * s1 + j * s2
            for q in range(base + k0, base + k1):
                if average:
                    for v in range(nd + 2):
                        _heun(Uf, U1f, dUf, v * vs + q, dt_rk, True)
                m = Uf[q]
                p1, p2, p3 = _momenta(Uf, q, vs, nd)
                e = Uf[(nd + 1) * vs + q]
                ke = 0.5 * _square_sum(p1, p2, p3, nd) / m
                th = (e - ke) / (ncomp * m)
                coef = collision_coefficient_kernel(m / rho, light)
                s0 = math.sqrt(th)
                b = b_per_coef * coef
                rate = max(abs(b) * s0, 0.0)
                thn = haff_step(th, s0, b, dt)
                e_new = e
                if thn != th:  # (an elastic gas keeps its energy bit for bit)
                    e_new = ke + ncomp * m * thn
                    removed += e - e_new
                    Uf[(nd + 1) * vs + q] = e_new
                rmax = max(rmax, rate)
                # the state check of the result (_cell_reduce with its values at hand)
                eint = e_new - 0.5 * _square_sum(p1, p2, p3, nd) / m
                bad += (m - m) + (e_new - e_new) + (eint - eint)
                mmin = min(mmin, m)
                mmax = max(mmax, m)
                emin = min(emin, eint)
    return removed, rmax, _verdict(mmin, mmax, emin, rmin, bad, rho, packing)


@kernel(error_model=ERROR_MODEL)
def _haff_1(U, U1, dU, dt_rk, dt, ncomp, rho, light, b_per_coef, packing, g, n):
    return _haff_body(U, U1, dU, dt_rk, False, dt, 1, ncomp, rho, light, b_per_coef, packing, g, n)


@kernel(error_model=ERROR_MODEL)
def _haff_2(U, U1, dU, dt_rk, dt, ncomp, rho, light, b_per_coef, packing, g, n):
    return _haff_body(U, U1, dU, dt_rk, False, dt, 2, ncomp, rho, light, b_per_coef, packing, g, n)


@kernel(error_model=ERROR_MODEL)
def _haff_3(U, U1, dU, dt_rk, dt, ncomp, rho, light, b_per_coef, packing, g, n):
    return _haff_body(U, U1, dU, dt_rk, False, dt, 3, ncomp, rho, light, b_per_coef, packing, g, n)


@kernel(error_model=ERROR_MODEL)
def _average_haff_1(U, U1, dU, dt_rk, dt, ncomp, rho, light, b_per_coef, packing, g, n):
    return _haff_body(U, U1, dU, dt_rk, True, dt, 1, ncomp, rho, light, b_per_coef, packing, g, n)


@kernel(error_model=ERROR_MODEL)
def _average_haff_2(U, U1, dU, dt_rk, dt, ncomp, rho, light, b_per_coef, packing, g, n):
    return _haff_body(U, U1, dU, dt_rk, True, dt, 2, ncomp, rho, light, b_per_coef, packing, g, n)


@kernel(error_model=ERROR_MODEL)
def _average_haff_3(U, U1, dU, dt_rk, dt, ncomp, rho, light, b_per_coef, packing, g, n):
    return _haff_body(U, U1, dU, dt_rk, True, dt, 3, ncomp, rho, light, b_per_coef, packing, g, n)


@kernel(error_model=ERROR_MODEL)
def haff_sink(U, dt, nd, ncomp, rho, light, b_per_coef, packing, g, n):
    """Haff's exact local step of dt [s] (closures.kernels.haff_step, sqrt(Theta) frozen at the
    start, b = b_per_coef coef(phi)) for every interior cell at frozen m and u: hydro_kernels.sink_half
    where the model's X is constant and no Theta_R is carried. Returns (energy removed per unit
    cell volume summed over cells [J/m^3 3D], largest local relaxation rate [1/s], state_ok of
    the result)."""
    if nd == 1:
        return _haff_1(U, U, U, 0.0, dt, ncomp, rho, light, b_per_coef, packing, g, n)
    if nd == 2:
        return _haff_2(U, U, U, 0.0, dt, ncomp, rho, light, b_per_coef, packing, g, n)
    return _haff_3(U, U, U, 0.0, dt, ncomp, rho, light, b_per_coef, packing, g, n)


@kernel(error_model=ERROR_MODEL)
def average_haff_sink(U, U1, dU, dt_rk, dt, nd, ncomp, rho, light, b_per_coef, packing, g, n):
    """Heun's second stage U = (U + U1 + dt_rk dU)/2 and haff_sink's step of dt [s] on its result,
    in one pass; returns haff_sink's values. The cells whose averaged state fails the state check
    fail it after the step too (Haff's step keeps a positive temperature positive and m, u
    unchanged), so that check_state of the result finds the averaged state's first offending cell
    and its status."""
    if nd == 1:
        return _average_haff_1(U, U1, dU, dt_rk, dt, ncomp, rho, light, b_per_coef, packing, g, n)
    if nd == 2:
        return _average_haff_2(U, U1, dU, dt_rk, dt, ncomp, rho, light, b_per_coef, packing, g, n)
    return _average_haff_3(U, U1, dU, dt_rk, dt, ncomp, rho, light, b_per_coef, packing, g, n)
