"""Compiled finite-volume stencils for the granular energy equation (no physics inside).

Conservative form on a cell-centred grid whose data carry one ghost layer (set by py-pde's
boundary conditions before the call):
    dTheta_i/dt = inv_cap_i * sum_faces +-F_f / dx  +  sink_i,
    F_f = k_f sqrt((Theta_a + Theta_b)/2) (Theta_b - Theta_a)
with ``k_f`` the face conductance (kappa_hat at the face over dx^2, supplied by the
caller) and ``sink`` the homogeneous rate from :func:`closures.kernels.homogeneous_rates`.
The face value sqrt of the mean keeps a Dirichlet face exactly at the wall temperature
and stays real when a ghost value is negative. Each face flux is computed once and
added to both neighbours, so the discrete conduction conserves energy to round-off.
"""

from __future__ import annotations

import math

import numba as nb

from closures.kernels import homogeneous_rates


@nb.njit(cache=True)
def _flux(k, a, b):
    # |.| extends the flux continuously to negative trial states (an adaptive scheme's
    # rejected stage), so the controller can shrink the step instead of meeting a NaN;
    # accepted states are checked by PositivityGuard.
    return k * math.sqrt(abs(0.5 * (a + b))) * (b - a)


@nb.njit(cache=True)
def rate_1d(full_t, theta_r, kx, inv_cap, coef, p, out_t, out_r):
    nx = out_t.shape[0]
    for i in range(nx):
        out_t[i] = 0.0
    for i in range(nx + 1):
        f = _flux(kx[i], full_t[i], full_t[i + 1])
        if i > 0:
            out_t[i - 1] += f
        if i < nx:
            out_t[i] -= f
    for i in range(nx):
        st, sr = homogeneous_rates(full_t[i + 1], theta_r[i], coef[i], p)
        out_t[i] = inv_cap[i] * out_t[i] + st
        out_r[i] = sr


@nb.njit(cache=True)
def rate_2d(full_t, theta_r, kx, ky, inv_cap, coef, p, out_t, out_r):
    nx, ny = out_t.shape
    for i in range(nx):
        for j in range(ny):
            out_t[i, j] = 0.0
    for i in range(nx + 1):
        for j in range(ny):
            f = _flux(kx[i, j], full_t[i, j + 1], full_t[i + 1, j + 1])
            if i > 0:
                out_t[i - 1, j] += f
            if i < nx:
                out_t[i, j] -= f
    for i in range(nx):
        for j in range(ny + 1):
            f = _flux(ky[i, j], full_t[i + 1, j], full_t[i + 1, j + 1])
            if j > 0:
                out_t[i, j - 1] += f
            if j < ny:
                out_t[i, j] -= f
    for i in range(nx):
        for j in range(ny):
            st, sr = homogeneous_rates(full_t[i + 1, j + 1], theta_r[i, j], coef[i, j], p)
            out_t[i, j] = inv_cap[i, j] * out_t[i, j] + st
            out_r[i, j] = sr


@nb.njit(cache=True)
def rate_3d(full_t, theta_r, kx, ky, kz, inv_cap, coef, p, out_t, out_r):
    nx, ny, nz = out_t.shape
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                out_t[i, j, k] = 0.0
    for i in range(nx + 1):
        for j in range(ny):
            for k in range(nz):
                f = _flux(kx[i, j, k], full_t[i, j + 1, k + 1], full_t[i + 1, j + 1, k + 1])
                if i > 0:
                    out_t[i - 1, j, k] += f
                if i < nx:
                    out_t[i, j, k] -= f
    for i in range(nx):
        for j in range(ny + 1):
            for k in range(nz):
                f = _flux(ky[i, j, k], full_t[i + 1, j, k + 1], full_t[i + 1, j + 1, k + 1])
                if j > 0:
                    out_t[i, j - 1, k] += f
                if j < ny:
                    out_t[i, j, k] -= f
    for i in range(nx):
        for j in range(ny):
            for k in range(nz + 1):
                f = _flux(kz[i, j, k], full_t[i + 1, j + 1, k], full_t[i + 1, j + 1, k + 1])
                if k > 0:
                    out_t[i, j, k - 1] += f
                if k < nz:
                    out_t[i, j, k] -= f
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                st, sr = homogeneous_rates(full_t[i + 1, j + 1, k + 1], theta_r[i, j, k], coef[i, j, k], p)
                out_t[i, j, k] = inv_cap[i, j, k] * out_t[i, j, k] + st
                out_r[i, j, k] = sr
