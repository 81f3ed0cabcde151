"""Compiled numerics of the hydrodynamic level on unstructured simplex meshes: no formula here.

Cell-centred finite volumes (docs/design.md section 4, level 3; the FEniCSx backend's
continuum.backends.fenicsx.hydro) for the conserved state of continuum.discretisation.hydro_kernels,
    U = (m, m u_1 .. m u_d, E, R),   m = rho phi,   E = m |u|^2/2 + (N/2) m Theta_T,   R = (N_r/2) m Theta_R,
stored as (variable, cell) arrays over a rank's local cells (owned first, then the ghost cells of
its neighbours). The per-cell physics is hydro_kernels' (the sink step sink_cell, the state check
cell_status) and the closures' (transport_hats, flux_potential, the walls' wall_theta_ghost), so
both discretisations evaluate the same compiled closures.

Geometry (continuum.backends.fenicsx.geometry.FVGeometry): cell centroids xc and volumes vol;
interior faces (cells fa -> fb, unit normal fn from fa to fb, area farea, centroid fx); boundary
faces (cell ba, outward unit normal bn, area barea, centroid bx, distance bdist of the cell centroid
from the face's plane); per cell the inverse least-squares matrix Minv of its neighbours' offsets.

One evaluation of the transport operator L(U) (a stage):
* cell_values: per cell X = (m, u_1..u_d, Theta_T, Theta_R, p_hat, c^2/Theta, psi) and the hats
  K = (eta_hat, zeta_hat, kappa_hat, mu_phi) of closures.transport (mu_phi = mu_hat Theta^{3/2}, the
  density-gradient heat flux coefficient, where the conductivity has one); the acoustic and
  diffusive rates of the owned cells;
* wall_images (per wall, its record): the ghost Theta_T of each boundary face and the factor of the
  tangential velocity's image (closures.walls.wall_slip_factor: specular, no-slip or the
  Johnson-Jackson partial slip), the mirror image of its cell at twice its distance from the face
  (the wall's own linear forms, as the Cartesian ghosts);
* gradients: least-squares gradients of every X row (face neighbours and the walls' mirror images,
  weights 1/|d|^2) and the Barth-Jespersen limiter factor of the rows the fluxes reconstruct, so that
  face values stay between the largest and smallest neighbouring values (m and Theta_T positive);
* fluxes: at interior faces the HLL flux (Davis speeds u_n -+ c) of the limited linear
  reconstructions of m, u, Theta_T, Theta_R, p_hat and c^2/Theta, minus the viscous traction, its
  work and the heat flux -(kappa_hat grad psi + mu_phi grad phi) . n from face gradients (the mean
  of the two cells' gradients, corrected along the line of centres by the difference quotient); at walls the
  reflective HLL flux of the cell's face state and its mirror image with the same temperature (no
  mass or energy crosses a wall; the normal momentum flux is the wall pressure), and the diffusive
  fluxes against the mirror image with the wall's ghost temperature and tangential factor, without
  the viscous work (the wall is at rest: thermal and Johnson-Jackson walls exchange energy only by
  conduction, and a partial-slip wall's friction heats the gas; closures.walls.base).
Rates for the step: acoustic a = (c S_A + sum_j |u_j| S_j) / 2, diffusive D S_D, with S_A =
sum_f A_f / V, S_j = sum_f |n_j| A_f / V, S_D = sum_f A_f / (|d_f| V) (|d_f| the distance of the
centroids, twice the wall distance at a wall), D the largest diffusivity; on a Cartesian cell these
are hydro_kernels' sum_a (|u_a| + c)/h_a and 2 D sum_a 1/h_a^2.
"""

from __future__ import annotations

import math

import numpy as np

from closures._compile import kernel
from closures.conductivity import flux_potential
from closures.transport import transport_density_heat, transport_hats
from closures.walls import wall_slip_factor, wall_theta_ghost
from continuum.discretisation.hydro_kernels import ERROR_MODEL, OK, cell_status, sink_cell, sink_setup


@kernel(error_model=ERROR_MODEL)
def cell_values(U, X, K, n_owned, nd, ncomp, rot, rho, transport, sA, sN, sD):
    """X and K of every local cell from U (module docstring); returns (largest acoustic rate,
    largest diffusive rate) [1/s] over the owned cells (the first ``n_owned``)."""
    nc = U.shape[1]
    amax = 0.0
    dmax = 0.0
    for q in range(nc):
        m = U[0, q]
        ke = 0.0
        for c in range(nd):
            u = U[1 + c, q] / m
            X[1 + c, q] = u
            ke += u * U[1 + c, q]
        th = (U[nd + 1, q] - 0.5 * ke) / (ncomp * m)
        X[0, q] = m
        X[nd + 1, q] = th
        X[nd + 2, q] = U[nd + 2, q] / (rot * m) if rot > 0.0 else 0.0
        ph, c2, eta_h, zeta_h, kap_h = transport_hats(m / rho, transport)
        X[nd + 3, q] = ph
        X[nd + 4, q] = c2
        X[nd + 5, q] = flux_potential(th)
        K[0, q] = eta_h
        K[1, q] = zeta_h
        K[2, q] = kap_h
        present, mu_h = transport_density_heat(m / rho, transport)
        if present:  # (a constant of the record's type)
            K[3, q] = mu_h * th * math.sqrt(abs(th))
        if q < n_owned:
            sq = math.sqrt(abs(th))
            a = math.sqrt(c2 * abs(th)) * sA[q]
            for c in range(nd):
                a += abs(X[1 + c, q]) * sN[q, c]
            amax = max(amax, 0.5 * a)
            # longitudinal viscous diffusivity <= (2 eta + zeta)/m, thermal kappa/((N/2) m)
            dv = (2.0 * eta_h + zeta_h) * sq / m
            dh = kap_h * sq / (ncomp * m)
            dmax = max(dmax, max(dv, dh) * sD[q])
    return amax, dmax


@kernel(error_model=ERROR_MODEL)
def wall_images(X, nd, rho, ba, bdist, faces, theta_g, slip, wall):
    """theta_g[f], slip[f] = the ghost Theta_T and the tangential velocity's image factor of boundary
    face f (for f in ``faces``, one wall's faces): closures.walls.wall_theta_ghost and
    wall_slip_factor of its cell's Theta_T and phi at the mirror distance 2 bdist."""
    for i in range(faces.size):
        f = faces[i]
        q = ba[f]
        theta_g[f] = wall_theta_ghost(X[nd + 1, q], X[0, q] / rho, 2.0 * bdist[f], wall)
        slip[f] = wall_slip_factor(X[0, q] / rho, 2.0 * bdist[f], wall)


@kernel(inline="always", error_model=ERROR_MODEL)
def _ghost_value(X, v, q, nd, n, tsign, thg):
    """Row v of X at the mirror image of cell q across a wall of outward normal n (tsign: the factor
    of the tangential velocity's image, thg: the wall's ghost Theta_T)."""
    if 1 <= v <= nd:
        un = 0.0
        for c in range(nd):
            un += X[1 + c, q] * n[c]
        c = v - 1
        return tsign * (X[v, q] - un * n[c]) - un * n[c]
    if v == nd + 1:
        return thg
    if v == nd + 5:
        return flux_potential(thg)
    return X[v, q]


@kernel(error_model=ERROR_MODEL)
def gradients(X, G, PHI, B, XMAX, XMIN, n_owned, nd, n_limited, xc, fa, fb, fx, ba, bn, bx, bdist,
              slip, theta_g, Minv):
    """G[v, q] = the least-squares gradient of row v of X at owned cell q (face neighbours and the
    walls' mirror images with wall_images' slip factors and ghost temperatures, weights 1/|d|^2);
    PHI[v, q] = its Barth-Jespersen factor in [0, 1] for the first ``n_limited`` rows (1 for the
    others). B, XMAX, XMIN: work arrays of G's, X's shapes."""
    nv = X.shape[0]
    nc = X.shape[1]
    for v in range(nv):
        for q in range(nc):
            XMAX[v, q] = X[v, q]
            XMIN[v, q] = X[v, q]
            PHI[v, q] = 1.0
            for j in range(nd):
                B[v, q, j] = 0.0
    d = np.zeros(3)
    for f in range(fa.size):
        a = fa[f]
        b = fb[f]
        r2 = 0.0
        for j in range(nd):
            d[j] = xc[b, j] - xc[a, j]
            r2 += d[j] * d[j]
        w = 1.0 / r2
        for v in range(nv):
            dv = w * (X[v, b] - X[v, a])
            for j in range(nd):
                B[v, a, j] += dv * d[j]
                B[v, b, j] += dv * d[j]
            XMAX[v, a] = max(XMAX[v, a], X[v, b])
            XMIN[v, a] = min(XMIN[v, a], X[v, b])
            XMAX[v, b] = max(XMAX[v, b], X[v, a])
            XMIN[v, b] = min(XMIN[v, b], X[v, a])
    for f in range(ba.size):
        a = ba[f]
        r = 2.0 * bdist[f]
        w = 1.0 / (r * r)
        for v in range(nv):
            xg = _ghost_value(X, v, a, nd, bn[f], slip[f], theta_g[f])
            dv = w * (xg - X[v, a]) * r
            for j in range(nd):
                B[v, a, j] += dv * bn[f, j]
            XMAX[v, a] = max(XMAX[v, a], xg)
            XMIN[v, a] = min(XMIN[v, a], xg)
    for q in range(n_owned):
        for v in range(nv):
            for j in range(nd):
                s = 0.0
                for k in range(nd):
                    s += Minv[q, j, k] * B[v, q, k]
                G[v, q, j] = s
    # Barth-Jespersen: the largest factor that keeps every face value of the cell within the
    # range of its neighbours' values (the face values of the fluxes)
    for f in range(fa.size):
        for side in range(2):
            q = fa[f] if side == 0 else fb[f]
            if q >= n_owned:
                continue
            for v in range(n_limited):
                delta = 0.0
                for j in range(nd):
                    delta += G[v, q, j] * (fx[f, j] - xc[q, j])
                PHI[v, q] = min(PHI[v, q], _bj(delta, XMAX[v, q] - X[v, q], XMIN[v, q] - X[v, q]))
    for f in range(ba.size):
        q = ba[f]
        for v in range(n_limited):
            delta = 0.0
            for j in range(nd):
                delta += G[v, q, j] * (bx[f, j] - xc[q, j])
            PHI[v, q] = min(PHI[v, q], _bj(delta, XMAX[v, q] - X[v, q], XMIN[v, q] - X[v, q]))


@kernel(inline="always", error_model=ERROR_MODEL)
def _bj(delta, up, down):
    """Barth-Jespersen's factor of one face: min(1, allowed excursion / the gradient's excursion)."""
    if delta > 0.0:
        return min(1.0, up / delta)
    if delta < 0.0:
        return min(1.0, down / delta)
    return 1.0


@kernel(inline="always", error_model=ERROR_MODEL)
def _hll(ml, mr, ul, ur, thl, thr, trl, trr, phl, phr, c2l, c2r, n, nd, ncomp, rot, F):
    """F = the HLL flux (m, m u_1..u_d, E, R) through a face of unit normal n between the states
    (m, u (arrays), Theta_T, Theta_R, p_hat, c^2/Theta) left and right; Davis wave speeds."""
    unl = 0.0
    unr = 0.0
    kel = 0.0
    ker = 0.0
    for c in range(nd):
        unl += ul[c] * n[c]
        unr += ur[c] * n[c]
        kel += ul[c] * ul[c]
        ker += ur[c] * ur[c]
    pl = phl * thl
    pr = phr * thr
    cl = math.sqrt(max(c2l * thl, 0.0))
    cr = math.sqrt(max(c2r * thr, 0.0))
    s_l = min(unl - cl, unr - cr)
    s_r = max(unl + cl, unr + cr)
    el = 0.5 * ml * kel + ncomp * ml * thl
    er = 0.5 * mr * ker + ncomp * mr * thr
    if s_l >= 0.0:
        wl, wr, wd = 1.0, 0.0, 0.0
    elif s_r <= 0.0:
        wl, wr, wd = 0.0, 1.0, 0.0
    else:
        ds = s_r - s_l
        wl, wr, wd = s_r / ds, -s_l / ds, s_l * s_r / ds
    F[0] = wl * ml * unl + wr * mr * unr + wd * (mr - ml)
    for c in range(nd):
        F[1 + c] = (wl * (ml * unl * ul[c] + pl * n[c]) + wr * (mr * unr * ur[c] + pr * n[c])
                    + wd * (mr * ur[c] - ml * ul[c]))
    F[nd + 1] = wl * unl * (el + pl) + wr * unr * (er + pr) + wd * (er - el)
    if rot > 0.0:
        F[nd + 2] = rot * (wl * unl * ml * trl + wr * unr * mr * trr + wd * (mr * trr - ml * trl))


@kernel(inline="always", error_model=ERROR_MODEL)
def _diffusive(gu, gpsi, uf, eta, zeta, kap, n, nd, two_n, with_work, F):
    """F -= the viscous traction tau.n, its work (tau.n).u_f (``with_work``: not at a wall, which is
    at rest) and the heat flux -kap grad psi . n at a face (gu[c, j] = d u_c / d x_j, gpsi = grad
    psi there; eta, zeta in Pa s)."""
    div = 0.0
    for c in range(nd):
        div += gu[c, c]
    lam = zeta - two_n * eta
    work = 0.0
    for c in range(nd):
        t = lam * div * n[c]
        for j in range(nd):
            t += eta * (gu[c, j] + gu[j, c]) * n[j]
        F[1 + c] -= t
        work += t * uf[c]
    q = 0.0
    for j in range(nd):
        q += gpsi[j] * n[j]
    if not with_work:
        work = 0.0
    F[nd + 1] -= work + kap * q


@kernel(inline="always", error_model=ERROR_MODEL)
def _face_value(X, G, PHI, v, q, point, xc, nd):
    """Row v of cell q's limited linear reconstruction at ``point`` (a face centroid)."""
    s = 0.0
    for j in range(nd):
        s += G[v, q, j] * (point[j] - xc[q, j])
    return X[v, q] + PHI[v, q] * s


@kernel(error_model=ERROR_MODEL)
def fluxes(X, K, G, PHI, dU, n_owned, nd, ncomp, rot, two_n, hyperbolic, viscous, xc, vol, fa, fb, fn, farea,
           fx, ba, bn, barea, bx, bdist, tsign, slip, theta_g, density_heat, rho):
    """dU (owned cells) = L(U): the divergence of the face fluxes (module docstring); ``hyperbolic``,
    ``viscous``: the parts evaluated (``density_heat``: with the heat flux -mu_phi grad phi, rho
    the material density); per boundary face ``tsign`` the tangential sign of the
    reflective state of the HLL flux (closures.walls.base), ``slip`` and ``theta_g`` wall_images'.
    Needs X, K of every local cell and G, PHI of every cell next to an owned one."""
    nv = dU.shape[0]
    for v in range(nv):
        for q in range(n_owned):
            dU[v, q] = 0.0
    F = np.zeros(nv)
    ul = np.zeros(3)
    ur = np.zeros(3)
    uf = np.zeros(3)
    gu = np.zeros((3, 3))
    gpsi = np.zeros(3)
    rl = np.zeros(nd + 5)
    rr = np.zeros(nd + 5)
    e = np.zeros(3)
    ipsi = nd + 5
    for f in range(fa.size):
        a = fa[f]
        b = fb[f]
        n = fn[f]
        for v in range(nv):
            F[v] = 0.0
        if hyperbolic:
            for v in range(nd + 5):
                rl[v] = _face_value(X, G, PHI, v, a, fx[f], xc, nd)
                rr[v] = _face_value(X, G, PHI, v, b, fx[f], xc, nd)
            for c in range(nd):
                ul[c] = rl[1 + c]
                ur[c] = rr[1 + c]
            _hll(rl[0], rr[0], ul, ur, rl[nd + 1], rr[nd + 1], rl[nd + 2], rr[nd + 2], rl[nd + 3], rr[nd + 3],
                 rl[nd + 4], rr[nd + 4], n, nd, ncomp, rot, F)
        if viscous:
            r2 = 0.0
            for j in range(nd):
                e[j] = xc[b, j] - xc[a, j]
                r2 += e[j] * e[j]
            r = math.sqrt(r2)
            for j in range(nd):
                e[j] /= r
            for c in range(nd):
                v = 1 + c
                _face_gradient(G, X, v, a, b, X[v, b], e, r, nd, gu[c])
                uf[c] = 0.5 * (X[v, a] + X[v, b])
            _face_gradient(G, X, ipsi, a, b, X[ipsi, b], e, r, nd, gpsi)
            sa = math.sqrt(abs(X[nd + 1, a]))
            sb = math.sqrt(abs(X[nd + 1, b]))
            eta = 0.5 * (K[0, a] * sa + K[0, b] * sb)
            zeta = 0.5 * (K[1, a] * sa + K[1, b] * sb)
            kap = 0.5 * (K[2, a] + K[2, b])
            _diffusive(gu, gpsi, uf, eta, zeta, kap, n, nd, two_n, True, F)
            if density_heat:
                _face_gradient(G, X, 0, a, b, X[0, b], e, r, nd, gpsi)
                q = 0.0
                for j in range(nd):
                    q += gpsi[j] * n[j]
                F[nd + 1] -= 0.5 * (K[3, a] + K[3, b]) * q / rho
        wa = farea[f] / vol[a]
        wb = farea[f] / vol[b]
        if a < n_owned:
            for v in range(nv):
                dU[v, a] -= F[v] * wa
        if b < n_owned:
            for v in range(nv):
                dU[v, b] += F[v] * wb
    for f in range(ba.size):
        a = ba[f]
        n = bn[f]
        for v in range(nv):
            F[v] = 0.0
        if hyperbolic:
            for v in range(nd + 5):
                rl[v] = _face_value(X, G, PHI, v, a, bx[f], xc, nd)
            un = 0.0
            for c in range(nd):
                un += rl[1 + c] * n[c]
            for c in range(nd):
                ul[c] = rl[1 + c]
                ur[c] = tsign[f] * (rl[1 + c] - un * n[c]) - un * n[c]
            _hll(rl[0], rl[0], ul, ur, rl[nd + 1], rl[nd + 1], rl[nd + 2], rl[nd + 2], rl[nd + 3], rl[nd + 3],
                 rl[nd + 4], rl[nd + 4], n, nd, ncomp, rot, F)
            # the image is the cell's reflection: no mass, energy or spin crosses the wall (HLL
            # gives 0 up to rounding; exactly 0 here)
            F[0] = 0.0
            F[nd + 1] = 0.0
            if rot > 0.0:
                F[nd + 2] = 0.0
        if viscous:
            r = 2.0 * bdist[f]
            thg = theta_g[f]
            _wall_velocity_gradient(G, X, a, nd, n, slip[f], r, gu, uf)
            # (only the normal component of the face's grad psi enters the heat flux)
            _face_gradient(G, X, ipsi, a, a, flux_potential(thg), n, r, nd, gpsi)
            sa = math.sqrt(abs(X[nd + 1, a]))
            sg = math.sqrt(abs(thg))
            eta = 0.5 * K[0, a] * (sa + sg)
            zeta = 0.5 * K[1, a] * (sa + sg)
            _diffusive(gu, gpsi, uf, eta, zeta, K[2, a], n, nd, two_n, False, F)
        if a < n_owned:
            wa = barea[f] / vol[a]
            for v in range(nv):
                dU[v, a] -= F[v] * wa


@kernel(inline="always", error_model=ERROR_MODEL)
def _wall_velocity_gradient(G, X, a, nd, n, s, r, gu, uf):
    """gu[c, j] = d u_c / d x_j at the wall face of cell a (outward normal n, image at distance r)
    and uf = the face velocity: the mean of the cell's gradient and its image's, S G R with
    R = I - 2 n n^T the reflection and S = s I - (1 + s) n n^T the image of the velocity (the
    tangential part times s, the normal part negated: S = R for a specular wall, s = 1, -I for a
    no-slip wall, s = -1), its normal derivative replaced by the difference quotient to the image
    (as _face_gradient). The image's tangential derivatives cancel those of the normal velocity at
    a specular wall (and all of them at a no-slip wall)."""
    for c in range(nd):
        gn = 0.0  # (G n)_c
        for j in range(nd):
            gn += G[1 + c, a, j] * n[j]
        for j in range(nd):
            gu[c, j] = G[1 + c, a, j] - 2.0 * gn * n[j]  # (G R)_cj
    for j in range(nd):
        ng = 0.0  # (n^T G R)_j
        for c in range(nd):
            ng += n[c] * gu[c, j]
        for c in range(nd):
            gu[c, j] = s * gu[c, j] - (1.0 + s) * n[c] * ng
    for c in range(nd):
        along = 0.0
        for j in range(nd):
            gu[c, j] = 0.5 * (G[1 + c, a, j] + gu[c, j])
            along += gu[c, j] * n[j]
        xg = _ghost_value(X, 1 + c, a, nd, n, s, 0.0)
        corr = (xg - X[1 + c, a]) / r - along
        for j in range(nd):
            gu[c, j] += corr * n[j]
        uf[c] = 0.5 * (X[1 + c, a] + xg)


@kernel(inline="always", error_model=ERROR_MODEL)
def _face_gradient(G, X, v, a, b, xb, e, r, nd, out):
    """out = the gradient of row v at a face: the mean of cells a's and b's gradients with its
    component along the unit line of centres e replaced by (xb - X[v, a]) / r (xb: row v at the
    far side, b's value or a wall image; b = a at a wall)."""
    along = 0.0
    for j in range(nd):
        out[j] = 0.5 * (G[v, a, j] + G[v, b, j])
        along += out[j] * e[j]
    corr = (xb - X[v, a]) / r - along
    for j in range(nd):
        out[j] += corr * e[j]


@kernel(error_model=ERROR_MODEL)
def sink_cells(U, dt, n_owned, nd, ncomp, rot, rho, sink, vol):
    """The local dissipation step of dt [s] of every owned cell at frozen m and u
    (hydro_kernels.sink_cell: closures.kernels.local_sink_step). Returns (energy removed [J, or J
    per metre/m^2 of missing axes], largest local relaxation rate [1/s])."""
    light, fast, b_per_coef = sink_setup(rot, sink)
    Uf = U.reshape(U.size)
    vs = U.shape[1]
    removed = 0.0
    rmax = 0.0
    for q in range(n_owned):
        d, rate = sink_cell(Uf, q, vs, dt, nd, ncomp, rot, rho, sink, light, fast, b_per_coef)
        removed += d * vol[q]
        rmax = max(rmax, rate)
    return removed, rmax


@kernel(error_model=ERROR_MODEL)
def check_cells(U, n_owned, nd, rot, rho, packing):
    """(status, cell): hydro_kernels' verdict (OK, BAD_STATE, PACKING) on the owned cells, with the
    first offending one (-1: none)."""
    Uf = U.reshape(U.size)
    vs = U.shape[1]
    for q in range(n_owned):
        st = cell_status(Uf, q, vs, nd, rot, rho, packing)
        if st != OK:
            return st, q
    return OK, -1


@kernel(error_model=ERROR_MODEL)
def rk_update(U, U1, dU, dt, n_owned, half):
    """U1 = U + dt dU (``half`` False) or U = (U + U1 + dt dU)/2 (``half`` True) on the owned cells:
    SSP-RK2 (Heun)'s two updates."""
    for v in range(U.shape[0]):
        for q in range(n_owned):
            if half:
                U[v, q] = 0.5 * (U[v, q] + U1[v, q] + dt * dU[v, q])
            else:
                U1[v, q] = U[v, q] + dt * dU[v, q]
