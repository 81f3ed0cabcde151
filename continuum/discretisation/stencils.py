"""Compiled finite-volume stencils for the granular energy equation (no physics inside).

With kappa = kappa_hat sqrt(Theta) the heat flux is exactly a gradient of psi = (2/3) Theta^{3/2}:
    -kappa grad Theta = -kappa_hat grad psi.
On a cell-centred grid whose data carry one ghost layer (set before the call by ghost_*d below,
or by py-pde's boundary conditions), the conservative discretisation is
    dTheta_i/dt = inv_cap_i * sum_faces +-k_f (psi_b - psi_a)  +  sink_i,
with ``k_f`` the face conductance (kappa_hat at the face over dx^2, from the caller) and
``sink`` the homogeneous rate of :func:`closures.kernels.homogeneous_rates`; psi is the
conductivity closure's flux potential (closures.conductivity.flux_potential). It costs one square
root per cell (psi), shared with the sink's Theta^{3/2}, and it conserves energy to round-off
(each face flux enters its two cells with opposite signs). Second order in space, also at walls:
with a mirrored (Dirichlet) ghost Theta_g = 2 Theta_w - Theta_i the face difference
psi(Theta_g) - psi(Theta_i) equals psi'(Theta_w)(Theta_g - Theta_i) up to O(dx^3).
``psi`` uses the odd extension Theta |Theta|^{1/2}, so a negative trial value (a rejected stage
of an adaptive integrator, or a mirrored ghost) stays finite instead of becoming NaN.
"""

from __future__ import annotations

from closures._compile import kernel
from closures.conductivity import flux_potential as psi
from closures.kernels import homogeneous_rates


@kernel
def rate_1d(full_t, theta_r, kx, inv_cap, coef, p, out_t, out_r):
    nx = out_t.shape[0]
    for i in range(nx):
        div = kx[i + 1] * (psi(full_t[i + 2]) - psi(full_t[i + 1])) - kx[i] * (psi(full_t[i + 1]) - psi(full_t[i]))
        st, sr = homogeneous_rates(full_t[i + 1], theta_r[i], coef[i], p)
        out_t[i] = inv_cap[i] * div + st
        out_r[i] = sr


@kernel
def rate_2d(full_t, theta_r, kx, ky, inv_cap, coef, p, out_t, out_r):
    nx, ny = out_t.shape
    for i in range(nx):
        for j in range(ny):
            c = psi(full_t[i + 1, j + 1])
            div = (kx[i + 1, j] * (psi(full_t[i + 2, j + 1]) - c) - kx[i, j] * (c - psi(full_t[i, j + 1]))
                   + ky[i, j + 1] * (psi(full_t[i + 1, j + 2]) - c) - ky[i, j] * (c - psi(full_t[i + 1, j])))
            st, sr = homogeneous_rates(full_t[i + 1, j + 1], theta_r[i, j], coef[i, j], p)
            out_t[i, j] = inv_cap[i, j] * div + st
            out_r[i, j] = sr


@kernel
def rate_3d(full_t, theta_r, kx, ky, kz, inv_cap, coef, p, out_t, out_r):
    nx, ny, nz = out_t.shape
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                c = psi(full_t[i + 1, j + 1, k + 1])
                div = (kx[i + 1, j, k] * (psi(full_t[i + 2, j + 1, k + 1]) - c)
                       - kx[i, j, k] * (c - psi(full_t[i, j + 1, k + 1]))
                       + ky[i, j + 1, k] * (psi(full_t[i + 1, j + 2, k + 1]) - c)
                       - ky[i, j, k] * (c - psi(full_t[i + 1, j, k + 1]))
                       + kz[i, j, k + 1] * (psi(full_t[i + 1, j + 1, k + 2]) - c)
                       - kz[i, j, k] * (c - psi(full_t[i + 1, j + 1, k])))
                st, sr = homogeneous_rates(full_t[i + 1, j + 1, k + 1], theta_r[i, j, k], coef[i, j, k], p)
                out_t[i, j, k] = inv_cap[i, j, k] * div + st
                out_r[i, j, k] = sr


# -- ghost cells -------------------------------------------------------------------------
# One ghost layer per axis from the walls' linear forms Theta_g = alpha Theta_i + beta
# (continuum.equations.conduction.GhostForm: ``a[0]``/``b[0]`` the lower side, over the cells along the wall),
# or the other side's cells where ``per[axis]``. Compiled once into the on-disk cache: py-pde
# 0.60's ghost-cell setter is compiled anew for every boundary-condition object (about 7 s each).
@kernel
def ghost_1d(F, per, ax_a, ax_b):
    n = F.shape[0] - 2
    if per[0]:
        F[0], F[n + 1] = F[n], F[1]
    else:
        F[0] = ax_a[0] * F[1] + ax_b[0]
        F[n + 1] = ax_a[1] * F[n] + ax_b[1]


@kernel
def ghost_2d(F, per, ax_a, ax_b, ay_a, ay_b):
    nx, ny = F.shape[0] - 2, F.shape[1] - 2
    for j in range(1, ny + 1):
        if per[0]:
            F[0, j], F[nx + 1, j] = F[nx, j], F[1, j]
        else:
            F[0, j] = ax_a[0, j - 1] * F[1, j] + ax_b[0, j - 1]
            F[nx + 1, j] = ax_a[1, j - 1] * F[nx, j] + ax_b[1, j - 1]
    for i in range(1, nx + 1):
        if per[1]:
            F[i, 0], F[i, ny + 1] = F[i, ny], F[i, 1]
        else:
            F[i, 0] = ay_a[0, i - 1] * F[i, 1] + ay_b[0, i - 1]
            F[i, ny + 1] = ay_a[1, i - 1] * F[i, ny] + ay_b[1, i - 1]


@kernel
def ghost_3d(F, per, ax_a, ax_b, ay_a, ay_b, az_a, az_b):
    nx, ny, nz = F.shape[0] - 2, F.shape[1] - 2, F.shape[2] - 2
    for j in range(1, ny + 1):
        for k in range(1, nz + 1):
            if per[0]:
                F[0, j, k], F[nx + 1, j, k] = F[nx, j, k], F[1, j, k]
            else:
                F[0, j, k] = ax_a[0, j - 1, k - 1] * F[1, j, k] + ax_b[0, j - 1, k - 1]
                F[nx + 1, j, k] = ax_a[1, j - 1, k - 1] * F[nx, j, k] + ax_b[1, j - 1, k - 1]
    for i in range(1, nx + 1):
        for k in range(1, nz + 1):
            if per[1]:
                F[i, 0, k], F[i, ny + 1, k] = F[i, ny, k], F[i, 1, k]
            else:
                F[i, 0, k] = ay_a[0, i - 1, k - 1] * F[i, 1, k] + ay_b[0, i - 1, k - 1]
                F[i, ny + 1, k] = ay_a[1, i - 1, k - 1] * F[i, ny, k] + ay_b[1, i - 1, k - 1]
    for i in range(1, nx + 1):
        for j in range(1, ny + 1):
            if per[2]:
                F[i, j, 0], F[i, j, nz + 1] = F[i, j, nz], F[i, j, 1]
            else:
                F[i, j, 0] = az_a[0, i - 1, j - 1] * F[i, j, 1] + az_b[0, i - 1, j - 1]
                F[i, j, nz + 1] = az_a[1, i - 1, j - 1] * F[i, j, nz] + az_b[1, i - 1, j - 1]


@kernel
def fill_1d(F, data, per, ax_a, ax_b):
    """F's valid cells = data, then its ghost cells (ghost_1d); a loop, not a slice assignment,
    whose broadcast error path costs numba seconds to compile in every process."""
    for i in range(data.shape[0]):
        F[i + 1] = data[i]
    ghost_1d(F, per, ax_a, ax_b)


@kernel
def fill_2d(F, data, per, ax_a, ax_b, ay_a, ay_b):
    """See fill_1d."""
    for i in range(data.shape[0]):
        for j in range(data.shape[1]):
            F[i + 1, j + 1] = data[i, j]
    ghost_2d(F, per, ax_a, ax_b, ay_a, ay_b)


@kernel
def fill_3d(F, data, per, ax_a, ax_b, ay_a, ay_b, az_a, az_b):
    """See fill_1d."""
    for i in range(data.shape[0]):
        for j in range(data.shape[1]):
            for k in range(data.shape[2]):
                F[i + 1, j + 1, k + 1] = data[i, j, k]
    ghost_3d(F, per, ax_a, ax_b, ay_a, ay_b, az_a, az_b)


# -- one argument list for every dimension ---------------------------------------------------
# The field rate that py-pde compiles per PDE calls these (cached) with the 3D argument list, so
# that its own code is the same for 1, 2 and 3 axes (each of its lines costs compile time in
# every run); the arguments of axes the grid does not have are ignored.
@kernel
def fill_any(F, data, per, ax_a, ax_b, ay_a, ay_b, az_a, az_b):
    """fill_1d/2d/3d by F's number of axes."""
    if F.ndim == 1:
        fill_1d(F, data, per, ax_a, ax_b)
    elif F.ndim == 2:
        fill_2d(F, data, per, ax_a, ax_b, ay_a, ay_b)
    else:
        fill_3d(F, data, per, ax_a, ax_b, ay_a, ay_b, az_a, az_b)


@kernel
def rate_any(full_t, theta_r, kx, ky, kz, inv_cap, coef, p, out_t, out_r):
    """rate_1d/2d/3d by the field's number of axes."""
    if full_t.ndim == 1:
        rate_1d(full_t, theta_r, kx, inv_cap, coef, p, out_t, out_r)
    elif full_t.ndim == 2:
        rate_2d(full_t, theta_r, kx, ky, inv_cap, coef, p, out_t, out_r)
    else:
        rate_3d(full_t, theta_r, kx, ky, kz, inv_cap, coef, p, out_t, out_r)
