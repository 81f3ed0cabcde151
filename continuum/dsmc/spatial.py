"""Direct simulation Monte Carlo of an inhomogeneous granular gas in a box of 1, 2 or 3 axes.

Particles carry positions x_i (along the box's active axes), velocities c_i and spins w_i of the
particles' own dimension (3D spheres, or 2D disks, in a box of fewer axes: the missing axes are
homogeneous, as at the field levels, docs/design.md section 3). One time step dt is

    free streaming (walls per axis side) -> sort into cells -> collisions per cell,

the collisions being the binary map of :mod:`closures.kinetic.collision` (the same compiled rule,
restitution law, friction and ``closure`` as the homogeneous :mod:`continuum.dsmc.simulation`).

Collisions: Enskog simulation Monte Carlo (Montanero & Santos 1996/1997, Frezzotti 1997)
------------------------------------------------------------------------------------------------
Particle i at x_i collides with a partner at x_i + sigma k' (k' the unit vector from i to its
partner, sigma = d) at the rate, per partner of the cell of that point and per dk',

    K0 g0(phi(x_i + sigma k'/2)) (c_ij . k')_+,   K0 = n0 sigma^{N-1} / N_bar   [1/m],

n0 the mean number density, N_bar the mean number of simulated particles per cell (each
represents n0 V_cell / N_bar grains), phi(.) the solid fraction of the cell containing the point
(phi0 N_cell / N_bar) and g0 the radial distribution closure. Summed over a homogeneous cell this is
the pair rate r_ij = nu |c_ij| / N_p of the homogeneous DSMC (closures.kinetic.dsmc_formulas), so
one cell is that DSMC. Momentum and energy move between the two cells of a collision: the
collisional transfer of the Enskog theory. ``enskog=False`` takes the partner from i's own cell
and g0 of that cell (the Boltzmann DSMC with the local Enskog rate, no collisional transfer).

Exact thinning per cell (no rounding of collision numbers). Speeds s_i = |c_i - u_c| relative to
the cell mean u_c (frozen over the step) bound the rate: with u_bar = (u_c + u_c')/2 (c' the
partner's cell), a_i = ((c_i - u_bar).k')_+, a_j = ((u_bar - c_j).k')_+, the collision
(i, j, k') is initiated by i with weight a_i/(a_i + a_j) (and by j, with -k', with the rest: the
two weights sum to 1, so each collision is counted once), and since (c_ij.k')_+ <= a_i + a_j and
a_i <= ((c_i - u_c).k')_+ + Delta_c, Delta_c = max over the cell's neighbourhood of
|u_c - u_c'|/2, candidates (i, k', j) are drawn at the rate

    K0 chi_max M_max [((c_i - u_c).k')_+ + Delta_c]

(chi_max, M_max the largest g0 and number of partners within sigma of the cell): i with
probability s_i/S_c and k' from the cosine law about c_i - u_c (the term S s_i, S = pi in 3D, 2 in
2D), or i uniform and k' uniform (the term A Delta_c, A = 4 pi, 2 pi); the partner's cell from
x_i + sigma k' (no partner beyond a wall), j uniform among M_max slots of which the cell's
partners are the first (i excluded); accepted with probability

    (g0_mid / chi_max) (c_ij.k')_+ a_i / ((a_i + a_j) (((c_i - u_c).k')_+ + Delta_c)).

The candidates of a cell arrive as a Poisson process over [0, dt] whose rate is recomputed after
every collision (S_c changes): exact for the jump process of the cell with the rest frozen. With
the partner in the own cell (Delta = 0, u_bar = u_c) the acceptance is (c_ij.k')_+/(a_i + a_j),
1/sqrt(2) on average for a Maxwellian, as the homogeneous majorant.

Walls per axis side (closures.walls objects): ``PeriodicBoundary`` (both sides), ``SpecularWall``
/ ``AdiabaticWall()`` (specular reflection: the normal velocity reversed, spin kept) and
``ThermalWall(theta_w)`` (diffuse at rest: the normal speed from the flux-weighted law
sqrt(-2 theta_w ln U), the tangential velocity and every spin component Maxwellian at theta_w,
i.e. spins with variance theta_w m/I; the wall thermalises both temperatures). Streaming follows
each particle from wall to wall within its step.

Time step (default): dt = dt_factor min(1/omega_E, h_min/sqrt(2 Theta_T)) at the initial mean
state, omega_E the Enskog collision frequency, h_min the smallest cell size; dt_factor = 0.5.

Sampled per cell and record: phi (time-averaged count), u, Theta_T = <|c|^2>/N - |u|^2/N and
Theta_R = I<|w|^2>/(m N_r) from the sums over the steps of the record's window (the last
``window`` seconds before it), and the number of particle samples; an ensemble over seeds gives
their mean and standard error (:func:`ensemble`). Global per record: total momentum and energy per
unit grain mass (sum_i c_i, sum_i (|c_i|^2 + (I/m)|w_i|^2)/2), the energy the walls gave to the
gas and the cumulative collision and candidate counts.
SI units: m, s, m/s, rad/s, m^2/s^2. Random numbers: xoshiro256+ (continuum.dsmc.rng).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from closures._compile import kernel
from closures.friction import CoulombFriction
from closures.kinetic.dsmc_formulas import enskog_collision_frequency, rate_coefficient
from closures.kinetic.exact import CLOSURES, DEFAULT_CLOSURE, cap_restitution
from closures.particles import Particles
from closures.radial_distribution import as_radial, radial_g0
from closures.restitution import RestitutionLaw, restitution_e
from closures.walls import AdiabaticWall, PeriodicBoundary, ThermalWall

from continuum.dsmc.rng import seed_state, uniform
from continuum.dsmc.simulation import collision_increments
from continuum.errors import ParameterError

__all__ = ["SpatialResult", "Ensemble", "simulate", "initial_state", "ensemble", "PERIODIC",
           "SPECULAR", "THERMAL"]

#: Wall kinds of the compiled loop.
PERIODIC, SPECULAR, THERMAL = 0, 1, 2
#: Columns of a particle row: position 0-2, velocity 3-5, spin 6-8.
_X, _C, _W = 0, 3, 6


@kernel(inline="always")
def _normal(rng):
    """A standard normal deviate (Box-Muller from two uniforms of ``rng``)."""
    return math.sqrt(-2.0 * math.log(1.0 - uniform(rng))) * math.cos(2.0 * math.pi * uniform(rng))


@kernel(inline="always")
def _index(p, lo, h, n):
    """Index along one axis of the cell containing coordinate ``p`` (clamped to [0, n-1])."""
    return min(max(int((p - lo) / h), 0), n - 1)


@kernel(inline="always")
def _fold(p, lo, length, periodic):
    """Coordinate ``p`` folded into [lo, lo + length) on a periodic axis, NaN beyond a wall.

    Scalars only: a helper that takes arrays pays numba's reference counting on every call, more
    than its arithmetic (docs/performance/README.md)."""
    if periodic:
        # one fold suffices unless a particle crossed more than a box length in a step
        if p < lo:
            p += length
        elif p >= lo + length:
            p -= length
        if p < lo or p >= lo + length:
            y = p - lo
            y -= length * math.floor(y / length)
            p = lo + min(max(y, 0.0), length * (1.0 - 1e-16))
        return p
    if p < lo or p > lo + length:
        return math.nan
    return p


@kernel(inline="always")
def _stream_walls(A, r, dt, nax, dim, lo, length, kind, theta_w, inertia, rng):
    """Move row ``r`` of ``A``, which reaches a wall within ``dt``, through the walls; returns the energy (per grain mass,
    m^2/s^2) the thermal walls gave it."""
    gain = 0.0
    t_rem = dt
    n_rot = 3 if dim == 3 else 1
    for _ in range(1000000):
        t_hit = math.inf
        ax = -1
        side = 0
        for a in range(nax):
            if kind[a, 0] == PERIODIC:
                continue
            v = A[r, _C + a]
            if v > 0.0:
                t = (lo[a] + length[a] - A[r, a]) / v
                s = 1
            elif v < 0.0:
                t = (lo[a] - A[r, a]) / v
                s = 0
            else:
                continue
            if t < t_hit:
                t_hit = t
                ax = a
                side = s
        if t_hit >= t_rem:
            for a in range(nax):
                A[r, a] += A[r, _C + a] * t_rem
            break
        t_hit = max(t_hit, 0.0)
        for a in range(nax):
            A[r, a] += A[r, _C + a] * t_hit
        A[r, ax] = lo[ax] + (length[ax] if side == 1 else 0.0)
        t_rem -= t_hit
        if kind[ax, side] == SPECULAR:
            A[r, _C + ax] = -A[r, _C + ax]
        else:
            tw = theta_w[ax, side]
            e_old = 0.0
            for k in range(3):
                e_old += A[r, _C + k] ** 2 + inertia * A[r, _W + k] ** 2
            sw = math.sqrt(tw)
            for k in range(dim):
                A[r, _C + k] = sw * _normal(rng)
            vn = math.sqrt(-2.0 * tw * math.log(1.0 - uniform(rng)))
            A[r, _C + ax] = -vn if side == 1 else vn
            ssp = math.sqrt(tw / inertia)
            if n_rot == 3:
                for k in range(3):
                    A[r, _W + k] = ssp * _normal(rng)
            else:
                A[r, _W + 2] = ssp * _normal(rng)
            e_new = 0.0
            for k in range(3):
                e_new += A[r, _C + k] ** 2 + inertia * A[r, _W + k] ** 2
            gain += 0.5 * (e_new - e_old)
    for a in range(nax):
        A[r, a] = _fold(A[r, a], lo[a], length[a], kind[a, 0] == PERIODIC)
    return gain


@kernel
def _advance(P, Q, speed, cell_id, start, cursor, um, ssum, smax, chi, chimax, mmax, delta,
             lo, length, h, ncell, nax, kind, theta_w, reach, enskog, dim, d, q, k0,
             phi_per_count, phi_cap, rest, e_cap, fric, radial, dt, n_steps, sample, acc,
             rng, counts, energy):
    """``n_steps`` steps of the module's scheme on the particle rows of ``P`` (sorted by cell on
    return); ``Q`` is a work buffer of P's shape, the other arrays per particle or per cell.
    ``sample``: add every step's cell sums (count, sum c, sum |c|^2, sum |w|^2) to ``acc``.
    ``counts`` (collisions, candidates, cells over the packing, sampled steps) and ``energy``
    (wall gain) accumulate."""
    n = P.shape[0]
    ncells = start.shape[0] - 1
    inertia = 0.25 * q * d * d
    s_dir = math.pi if dim == 3 else 2.0  # int (e.k')_+ dk'
    a_dir = 4.0 * math.pi if dim == 3 else 2.0 * math.pi  # int dk'
    lo0, lo1, lo2 = lo[0], lo[1], lo[2]
    l0, l1, l2 = length[0], length[1], length[2]
    h0, h1, h2 = h[0], h[1], h[2]
    n0, n1, n2 = ncell[0], ncell[1], ncell[2]
    per0, per1, per2 = kind[0, 0] == PERIODIC, kind[1, 0] == PERIODIC, kind[2, 0] == PERIODIC
    A = P
    B = Q
    swapped = False
    for _step in range(n_steps):
        # free streaming
        for r in range(n):
            out = False
            for a in range(nax):
                y = A[r, a] + A[r, _C + a] * dt
                if kind[a, 0] != PERIODIC and (y < lo[a] or y > lo[a] + length[a]):
                    out = True
            if out:
                energy[0] += _stream_walls(A, r, dt, nax, dim, lo, length, kind, theta_w, inertia, rng)
            else:
                for a in range(nax):
                    A[r, a] = _fold(A[r, a] + A[r, _C + a] * dt, lo[a], length[a], kind[a, 0] == PERIODIC)
        # counting sort A -> B
        for c in range(ncells + 1):
            start[c] = 0
        for r in range(n):
            c = (_index(A[r, 0], lo0, h0, n0) * n1 + _index(A[r, 1], lo1, h1, n1)) * n2 \
                + _index(A[r, 2], lo2, h2, n2)
            cell_id[r] = c
            start[c + 1] += 1
        for c in range(ncells):
            start[c + 1] += start[c]
            cursor[c] = start[c]
        for r in range(n):
            c = cell_id[r]
            t = cursor[c]
            cursor[c] = t + 1
            for k in range(9):
                B[t, k] = A[r, k]
        A, B = B, A
        swapped = not swapped
        # cell means, speeds relative to them, g0 of the cell density
        for c in range(ncells):
            s0, s1 = start[c], start[c + 1]
            m = s1 - s0
            ux = uy = uz = 0.0
            for r in range(s0, s1):
                ux += A[r, 3]
                uy += A[r, 4]
                uz += A[r, 5]
            if m > 0:
                ux /= m
                uy /= m
                uz /= m
            um[c, 0], um[c, 1], um[c, 2] = ux, uy, uz
            tot = 0.0
            top = 0.0
            for r in range(s0, s1):
                v = math.sqrt((A[r, 3] - ux) ** 2 + (A[r, 4] - uy) ** 2 + (A[r, 5] - uz) ** 2)
                speed[r] = v
                tot += v
                top = max(top, v)
            ssum[c] = tot
            smax[c] = top
            ph = phi_per_count * m
            if ph > phi_cap:
                counts[2] += 1
                ph = phi_cap
            chi[c] = radial_g0(ph, radial)
        # bounds over the cells a contact can reach
        for c in range(ncells):
            m = start[c + 1] - start[c]
            if not enskog:
                chimax[c] = chi[c]
                mmax[c] = max(m - 1, 0)
                delta[c] = 0.0
                continue
            i2 = c % ncell[2]
            i1 = (c // ncell[2]) % ncell[1]
            i0 = c // (ncell[2] * ncell[1])
            cm = chi[c]
            mm = max(m - 1, 0)
            dl = 0.0
            for o0 in range(-reach[0], reach[0] + 1):
                j0 = i0 + o0
                if kind[0, 0] == PERIODIC:
                    j0 %= ncell[0]
                elif j0 < 0 or j0 >= ncell[0]:
                    continue
                for o1 in range(-reach[1], reach[1] + 1):
                    j1 = i1 + o1
                    if kind[1, 0] == PERIODIC:
                        j1 %= ncell[1]
                    elif j1 < 0 or j1 >= ncell[1]:
                        continue
                    for o2 in range(-reach[2], reach[2] + 1):
                        j2 = i2 + o2
                        if kind[2, 0] == PERIODIC:
                            j2 %= ncell[2]
                        elif j2 < 0 or j2 >= ncell[2]:
                            continue
                        cc = (j0 * ncell[1] + j1) * ncell[2] + j2
                        if cc == c:
                            continue
                        cm = max(cm, chi[cc])
                        mc = start[cc + 1] - start[cc]
                        if mc > 0:
                            mm = max(mm, mc)
                            du = math.sqrt((um[c, 0] - um[cc, 0]) ** 2 + (um[c, 1] - um[cc, 1]) ** 2
                                           + (um[c, 2] - um[cc, 2]) ** 2)
                            dl = max(dl, 0.5 * du)
            chimax[c] = cm
            mmax[c] = mm
            delta[c] = dl
        # collisions, cell by cell
        for c in range(ncells):
            s0 = start[c]
            m = start[c + 1] - s0
            if m == 0 or mmax[c] == 0:
                continue
            ucx, ucy, ucz = um[c, 0], um[c, 1], um[c, 2]
            base = k0 * chimax[c] * mmax[c]
            t = 0.0
            while True:
                w_speed = s_dir * ssum[c]
                w_flow = a_dir * m * delta[c]
                lam = base * (w_speed + w_flow)
                if lam <= 0.0:
                    break
                t -= math.log(1.0 - uniform(rng)) / lam
                if t > dt:
                    break
                counts[1] += 1
                # (i, k'): i by speed with the cosine law about c_i - u_c, or both uniform
                if uniform(rng) * (w_speed + w_flow) < w_speed:
                    while True:
                        i = s0 + int(uniform(rng) * m)
                        if uniform(rng) * smax[c] < speed[i]:
                            break
                    si = speed[i]
                    ex = (A[i, 3] - ucx) / si
                    ey = (A[i, 4] - ucy) / si
                    ez = (A[i, 5] - ucz) / si
                    if dim == 3:
                        z = 2.0 * uniform(rng) - 1.0
                        ph = 2.0 * math.pi * uniform(rng)
                        rr = math.sqrt(max(1.0 - z * z, 0.0))
                        kx = ex + rr * math.cos(ph)
                        ky = ey + rr * math.sin(ph)
                        kz = ez + z
                        kk = math.sqrt(kx * kx + ky * ky + kz * kz)
                        if kk == 0.0:
                            kx, ky, kz, kk = ex, ey, ez, 1.0
                        kx, ky, kz = kx / kk, ky / kk, kz / kk
                    else:
                        sn = 2.0 * uniform(rng) - 1.0
                        co = math.sqrt(max(1.0 - sn * sn, 0.0))
                        kx = co * ex - sn * ey
                        ky = co * ey + sn * ex
                        kz = 0.0
                else:
                    i = s0 + int(uniform(rng) * m)
                    if dim == 3:
                        kz = 2.0 * uniform(rng) - 1.0
                        ph = 2.0 * math.pi * uniform(rng)
                        rr = math.sqrt(max(1.0 - kz * kz, 0.0))
                        kx = rr * math.cos(ph)
                        ky = rr * math.sin(ph)
                    else:
                        ph = 2.0 * math.pi * uniform(rng)
                        kx = math.cos(ph)
                        ky = math.sin(ph)
                        kz = 0.0
                # the partner's cell and the contact midpoint's g0
                if enskog:
                    px = A[i, 0] + d * kx
                    py = A[i, 1] + d * ky
                    pz = A[i, 2] + d * kz
                    mx = A[i, 0] + 0.5 * d * kx
                    my = A[i, 1] + 0.5 * d * ky
                    mz = A[i, 2] + 0.5 * d * kz
                    px = _fold(px, lo0, l0, per0)
                    py = _fold(py, lo1, l1, per1)
                    pz = _fold(pz, lo2, l2, per2)
                    if px != px or py != py or pz != pz:
                        continue  # beyond a wall: no partner
                    mx = _fold(mx, lo0, l0, per0)
                    my = _fold(my, lo1, l1, per1)
                    mz = _fold(mz, lo2, l2, per2)
                    cp = (_index(px, lo0, h0, n0) * n1 + _index(py, lo1, h1, n1)) * n2 \
                        + _index(pz, lo2, h2, n2)
                    g_mid = chi[(_index(mx, lo0, h0, n0) * n1 + _index(my, lo1, h1, n1)) * n2
                                + _index(mz, lo2, h2, n2)]
                else:
                    cp = c
                    g_mid = chi[c]
                slots = start[cp + 1] - start[cp] - (1 if cp == c else 0)
                rj = uniform(rng) * mmax[c]
                if rj >= slots:
                    continue
                j = start[cp] + int(rj)
                if cp == c and j >= i:
                    j += 1
                gx = A[i, 3] - A[j, 3]
                gy = A[i, 4] - A[j, 4]
                gz = A[i, 5] - A[j, 5]
                gk = gx * kx + gy * ky + gz * kz
                if gk <= 0.0:
                    continue
                bx = 0.5 * (ucx + um[cp, 0])
                by = 0.5 * (ucy + um[cp, 1])
                bz = 0.5 * (ucz + um[cp, 2])
                a_i = (A[i, 3] - bx) * kx + (A[i, 4] - by) * ky + (A[i, 5] - bz) * kz
                if a_i <= 0.0:
                    continue
                a_j = max((bx - A[j, 3]) * kx + (by - A[j, 4]) * ky + (bz - A[j, 5]) * kz, 0.0)
                den = max((A[i, 3] - ucx) * kx + (A[i, 4] - ucy) * ky + (A[i, 5] - ucz) * kz,
                          0.0) + delta[c]
                if uniform(rng) * chimax[c] * (a_i + a_j) * den >= g_mid * gk * a_i:
                    continue
                # collide: the package's normal points from j to i, k = -k'
                nx, ny, nz = -kx, -ky, -kz
                gn = -gk
                e_n = restitution_e(gk, rest)
                e_t = e_n if e_cap < 0.0 else e_cap
                dcx, dcy, dcz, dwx, dwy, dwz = collision_increments(
                    gx, gy, gz, A[i, 6] + A[j, 6], A[i, 7] + A[j, 7], A[i, 8] + A[j, 8], nx, ny, nz, gn, e_n,
                    e_t, d, q, fric, dim)
                A[i, 3] += dcx
                A[i, 4] += dcy
                A[i, 5] += dcz
                A[j, 3] -= dcx
                A[j, 4] -= dcy
                A[j, 5] -= dcz
                A[i, 6] += dwx
                A[i, 7] += dwy
                A[i, 8] += dwz
                A[j, 6] += dwx
                A[j, 7] += dwy
                A[j, 8] += dwz
                counts[0] += 1
                # keep S exact and the speed maxima bounds
                vi = math.sqrt((A[i, 3] - ucx) ** 2 + (A[i, 4] - ucy) ** 2 + (A[i, 5] - ucz) ** 2)
                vj = math.sqrt((A[j, 3] - um[cp, 0]) ** 2 + (A[j, 4] - um[cp, 1]) ** 2
                               + (A[j, 5] - um[cp, 2]) ** 2)
                ssum[c] += vi - speed[i]
                ssum[cp] += vj - speed[j]
                speed[i] = vi
                speed[j] = vj
                smax[c] = max(smax[c], vi)
                smax[cp] = max(smax[cp], vj)
        if sample:
            counts[3] += 1
            for c in range(ncells):
                for r in range(start[c], start[c + 1]):
                    acc[c, 0] += 1.0
                    acc[c, 1] += A[r, 3]
                    acc[c, 2] += A[r, 4]
                    acc[c, 3] += A[r, 5]
                    acc[c, 4] += A[r, 3] ** 2 + A[r, 4] ** 2 + A[r, 5] ** 2
                    acc[c, 5] += A[r, 6] ** 2 + A[r, 7] ** 2 + A[r, 8] ** 2
    if swapped:
        for r in range(n):
            for k in range(9):
                B[r, k] = A[r, k]


@dataclass
class SpatialResult:
    """A spatial DSMC run recorded at ``t`` [s] on ``cells`` (shape of the grid, C order).

    Fields per record, arrays of shape ``(len(t),) + cells``: ``phi``, ``theta_t``, ``theta_r``
    [m^2/s^2] and ``samples`` (particle samples in the cell over the record's window), ``u`` with
    a last axis of 3 [m/s]; NaN where a cell had no sample. Global per record: ``momentum``
    (sum_i c_i, m/s, shape (len(t), 3)), ``energy`` (sum_i (|c_i|^2 + (I/m)|w_i|^2)/2, m^2/s^2),
    ``wall_energy`` (energy per grain mass the thermal walls gave, cumulative), ``collisions``
    and ``candidates`` (cumulative). ``centres``: the cell centres along each active axis [m].
    ``state``: the final particle rows (position, velocity, spin; sorted by cell).
    """

    t: np.ndarray
    phi: np.ndarray
    u: np.ndarray
    theta_t: np.ndarray
    theta_r: np.ndarray
    samples: np.ndarray
    momentum: np.ndarray
    energy: np.ndarray
    wall_energy: np.ndarray
    collisions: np.ndarray
    candidates: np.ndarray
    centres: tuple
    n_particles: int
    info: dict = field(default_factory=dict)
    state: np.ndarray | None = None


@dataclass
class Ensemble:
    """Mean and standard error over independent runs of the fields of :class:`SpatialResult`
    (``mean[name]``, ``sem[name]``; sem = std/sqrt(runs), NaN for one run) and the runs."""

    t: np.ndarray
    mean: dict
    sem: dict
    runs: list


def _err(name, message):
    return ParameterError(name, message)


def _as_int(name, value, lo, hi=None):
    rng = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
    try:
        v = int(value)
    except (TypeError, ValueError, OverflowError):
        raise _err(name, f"{{{name}}} must be an integer {rng}, got {value!r}") from None
    if v != value or v < lo or (hi is not None and v > hi):
        raise _err(name, f"{{{name}}} must be an integer {rng}, got {value!r}")
    return v


def _as_positive(name, value, unit):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise _err(name, f"{{{name}}} must be a real number ({unit}), got {value!r}") from None
    if not math.isfinite(v) or v <= 0.0:
        raise _err(name, f"{{{name}}} must lie in (0, inf) {unit}, got {value!r}")
    return v


def _box(particles, box):
    """(lo[3], length[3], nax) of ``box``: lengths (m) or (lo, hi) pairs per active axis."""
    try:
        axes = list(box)
    except TypeError:
        axes = [box]
    if not 1 <= len(axes) <= particles.dim:
        raise _err("box", f"{{box}} must give 1 to {particles.dim} axes (the particles' dimension), "
                          f"got {box!r}")
    lo = np.zeros(3)
    length = np.ones(3)
    for a, ax in enumerate(axes):
        try:
            pair = [float(v) for v in ax]
        except TypeError:
            pair = [0.0, float(ax)]
        if len(pair) != 2 or not all(math.isfinite(v) for v in pair) or pair[1] <= pair[0]:
            raise _err("box", f"{{box}} axis {a} must be a length > 0 or a (lo, hi) pair with "
                              f"hi > lo (m), got {ax!r}")
        lo[a], length[a] = pair[0], pair[1] - pair[0]
    return lo, length, len(axes)


_KIND = {PeriodicBoundary: PERIODIC, AdiabaticWall: SPECULAR, ThermalWall: THERMAL}


def _walls(walls, nax):
    """(kind[3, 2], theta_w[3, 2]) from one wall per axis or a (low, high) pair per axis."""
    kind = np.zeros((3, 2), dtype=np.int64)
    theta_w = np.ones((3, 2))
    if walls is None:
        walls = [PeriodicBoundary()] * nax
    try:
        walls = list(walls)
    except TypeError:
        walls = [walls] * nax
    if len(walls) != nax:
        raise _err("walls", f"{{walls}} must give one wall (or a (low, high) pair) per axis of the "
                            f"box ({nax}), got {len(walls)}")
    for a, w in enumerate(walls):
        pair = tuple(w) if isinstance(w, (tuple, list)) else (w, w)
        for s, ws in enumerate(pair):
            k = next((v for cls, v in _KIND.items() if type(ws) is cls
                      or (cls is AdiabaticWall and isinstance(ws, AdiabaticWall))), None)
            if k is None or len(pair) != 2 or (k == SPECULAR and ws.momentum != "specular"):
                raise _err("walls", f"{{walls}} axis {a}: each side must be PeriodicBoundary(), "
                                    f"SpecularWall() or ThermalWall(theta_w), got {ws!r}")
            kind[a, s] = k
            if k == THERMAL:
                theta_w[a, s] = ws.theta_w
        if (kind[a, 0] == PERIODIC) != (kind[a, 1] == PERIODIC):
            raise _err("walls", f"{{walls}} axis {a}: a periodic side needs a periodic other side")
    for a in range(nax, 3):
        kind[a] = PERIODIC
    return kind, theta_w


def initial_state(particles: Particles, box, n_particles: int, theta_t0: float, theta_r0: float = 0.0,
                  seed: int = 0, *, density=None, velocity=None, temperature=None) -> np.ndarray:
    """Particle rows (n, 9): positions (box axes; the others 0), velocities, spins [SI].

    Uniform positions and a Maxwellian at Theta_T0, Theta_R0 [m^2/s^2] with zero total momentum
    and exactly those temperatures, unless profiles are given (then no rescaling): ``density(x)``
    the relative number density in [0, 1] at positions x of shape (m, nax) (positions by
    rejection), ``velocity(x)`` the mean velocity (m, 3) [m/s], ``temperature(x)`` Theta_T (m,)
    [m^2/s^2]; each is called once on numpy arrays.
    """
    lo, length, nax = _box(particles, box)
    n = _as_int("n_particles", n_particles, 2)
    theta_t0 = _as_positive("theta_t0", theta_t0, "m^2/s^2")
    if not (math.isfinite(float(theta_r0)) and float(theta_r0) >= 0):
        raise _err("theta_r0", f"{{theta_r0}} must lie in [0, inf) m^2/s^2, got {theta_r0!r}")
    rng = np.random.default_rng(_as_int("seed", seed, 0, 2**63 - 1))
    dim = particles.dim
    rows = np.zeros((n, 9))
    if density is None:
        x = lo[:nax] + length[:nax] * rng.random((n, nax))
    else:
        kept = []
        have = 0
        for _ in range(10000):
            cand = lo[:nax] + length[:nax] * rng.random((2 * n, nax))
            rel = np.asarray(density(cand), dtype=float)
            if rel.shape != (2 * n,) or not np.all(np.isfinite(rel)) or rel.min() < 0 or rel.max() > 1:
                raise _err("density", "{density} must return a relative density in [0, 1] of shape (m,)")
            keep = cand[rng.random(2 * n) < rel]
            kept.append(keep)
            have += len(keep)
            if have >= n:
                break
        else:
            raise _err("density", "{density} accepts almost no positions (its maximum should be near 1)")
        x = np.concatenate(kept)[:n]
    rows[:, :nax] = x
    c = np.zeros((n, 3))
    c[:, :dim] = rng.standard_normal((n, dim))
    if velocity is None and temperature is None:
        c[:, :dim] -= c[:, :dim].mean(axis=0)
        c *= math.sqrt(theta_t0 * n * dim / np.sum(c * c))
    else:
        th = theta_t0 if temperature is None else np.asarray(temperature(x), dtype=float)
        if np.any(~np.isfinite(th)) or np.any(th < 0):
            raise _err("temperature", "{temperature} must return finite Theta_T >= 0 (m^2/s^2)")
        c *= np.sqrt(th).reshape(-1, 1) if np.ndim(th) else math.sqrt(th)
        if velocity is not None:
            u = np.asarray(velocity(x), dtype=float)
            if u.shape != (n, 3) or not np.all(np.isfinite(u)):
                raise _err("velocity", "{velocity} must return finite velocities of shape (m, 3) (m/s)")
            c += u
        if dim == 2:
            c[:, 2] = 0.0
    w = np.zeros((n, 3))
    if theta_r0 > 0:
        if dim == 3:
            w[:] = rng.standard_normal((n, 3))
        else:
            w[:, 2] = rng.standard_normal(n)
        inertia = 0.25 * particles.q * particles.diameter ** 2
        w *= math.sqrt(theta_r0 * n * particles.n_rot / (inertia * np.sum(w * w)))
    rows[:, 3:6] = c
    rows[:, 6:9] = w
    return rows


def simulate(particles: Particles, restitution, friction: CoulombFriction | None = None, *,
             phi, box, cells, t_eval, walls=None, n_particles=20_000, theta_t0=None, theta_r0=0.0,
             state=None, window=0.0, dt=None, dt_factor=0.5, seed=0, enskog=True,
             closure=DEFAULT_CLOSURE, radial=None) -> SpatialResult:
    """Run the spatial DSMC of the module docstring and record its cell fields at ``t_eval`` [s].

    Parameters
    ----------
    particles, restitution, friction, closure, radial : as :func:`continuum.dsmc.simulate`.
    phi : mean solid (area) fraction in (0, packing): sets the number density n0 and, per cell,
        phi = phi0 N_cell/N_bar in g0.
    box : per active axis a length [m] (from 0) or a (lo, hi) pair; 1 to ``particles.dim`` axes
        (x, y, z in order; py-pde's ``grid.axes_bounds``).
    cells : cells per axis (ints >= 1; py-pde's ``grid.shape``).
    walls : one wall per axis or a (low, high) pair per axis (PeriodicBoundary, SpecularWall,
        ThermalWall; module docstring); default periodic.
    t_eval : sorted record times in [0, inf) [s]; each is rounded to whole steps.
    window : the records average the last ``window`` seconds of steps (>= 0; 0: the one step at
        the record time).
    n_particles, theta_t0, theta_r0 : the uniform Maxwellian start of :func:`initial_state`, or
        ``state`` (rows of :func:`initial_state`, or a result's ``state``) instead.
    dt : time step [s], or None for dt_factor times min(mean free time, cell crossing time).
    seed : integer in [0, 2^63 - 1] (the start and the collision sequence).
    enskog : True: partners at contact distance (collisional transfer); False: in the own cell.
    """
    if not isinstance(particles, Particles):
        raise TypeError("particles must be a closures.Particles")
    if not isinstance(restitution, RestitutionLaw):
        raise TypeError("restitution must be a closures restitution law")
    if friction is None:
        friction = CoulombFriction(0.0, -1.0)
    if not isinstance(friction, CoulombFriction):
        raise TypeError("friction must be a closures.CoulombFriction or None")
    if closure not in CLOSURES:
        raise _err("closure", f"{{closure}} must be one of {CLOSURES}, got {closure!r}")
    radial = as_radial(radial, particles.dim)
    try:
        nu = rate_coefficient(particles, phi, radial)
    except ValueError as exc:
        raise _err("phi", str(exc)) from None
    phi = float(phi)
    lo, length, nax = _box(particles, box)
    try:
        cells = tuple(int(v) if int(v) == v else None for v in np.atleast_1d(cells))
    except (TypeError, ValueError):
        cells = (None,)
    if len(cells) != nax or any(v is None or v < 1 for v in cells):
        raise _err("cells", f"{{cells}} must be {nax} integer(s) >= 1 (one per box axis), got {cells!r}")
    kind, theta_w = _walls(walls, nax)
    seed = _as_int("seed", seed, 0, 2**63 - 1)
    if state is None:
        if theta_t0 is None:
            raise _err("theta_t0", "{theta_t0} (m^2/s^2) or {state} is required")
        P = initial_state(particles, box, n_particles, theta_t0, theta_r0, seed)
    else:
        P = np.array(state, dtype=float)
        if P.ndim != 2 or P.shape[1] != 9 or P.shape[0] < 2 or not np.all(np.isfinite(P)):
            raise _err("state", "{state} must be finite particle rows of shape (n >= 2, 9)")
        x = P[:, :nax]
        if np.any(x < lo[:nax]) or np.any(x > lo[:nax] + length[:nax]):
            raise _err("state", "{state} has positions outside the box")
    n = P.shape[0]
    t_rec = np.asarray(t_eval, dtype=float).ravel()
    if t_rec.size == 0 or not np.all(np.isfinite(t_rec)) or t_rec.min() < 0:
        raise _err("t_eval", "{t_eval} must hold finite times >= 0 (s)")
    if np.any(np.diff(t_rec) < 0):
        raise _err("t_eval", "{t_eval} must be sorted in increasing order")
    if not (math.isfinite(float(window)) and float(window) >= 0):
        raise _err("window", f"{{window}} must lie in [0, inf) s, got {window!r}")
    ncell = np.ones(3, dtype=np.int64)
    ncell[:nax] = cells
    h = length / ncell
    n_cells = int(np.prod(ncell))
    theta_mean = float(np.sum(P[:, 3:6] ** 2) / (n * particles.dim))
    if dt is None:
        dt_factor = _as_positive("dt_factor", dt_factor, "(dimensionless)")
        if theta_mean <= 0:
            raise _err("dt", "{dt} is needed for a gas at rest")
        om = enskog_collision_frequency(particles, phi, theta_mean, radial)
        dt = dt_factor * min(1.0 / om, h[:nax].min() / math.sqrt(2.0 * theta_mean))
    dt = _as_positive("dt", dt, "s")
    steps = np.rint(t_rec / dt).astype(np.int64)
    wsteps = max(int(round(float(window) / dt)), 1)

    g0_mean = float(radial.g0(phi))
    n_sigma = nu / (g0_mean * (math.pi if particles.dim == 3 else 2.0))  # n0 d^(N-1) [1/m]
    k0 = n_sigma * n_cells / n
    reach = np.zeros(3, dtype=np.int64)
    reach[:nax] = np.ceil(particles.diameter / h[:nax]).astype(np.int64)
    reach = np.minimum(reach, np.where(kind[:, 0] == PERIODIC, ncell // 2, ncell))
    phi_per_count = phi * n_cells / n
    phi_cap = radial.packing * (1.0 - 1e-3)

    fric = (CoulombFriction.smooth() if friction.is_smooth else friction).kernel_args()
    work = dict(Q=np.empty_like(P), speed=np.empty(n), cell_id=np.empty(n, dtype=np.int64),
                start=np.zeros(n_cells + 1, dtype=np.int64), cursor=np.empty(n_cells, dtype=np.int64),
                um=np.zeros((n_cells, 3)), ssum=np.zeros(n_cells), smax=np.zeros(n_cells),
                chi=np.ones(n_cells), chimax=np.ones(n_cells), mmax=np.zeros(n_cells, dtype=np.int64),
                delta=np.zeros(n_cells))
    rng = seed_state(seed)
    counts = np.zeros(4, dtype=np.int64)
    wall_gain = np.zeros(1)
    args = (lo, length, h, ncell, nax, kind, theta_w, reach, bool(enskog), particles.dim,
            particles.diameter, particles.q, k0, phi_per_count, phi_cap, restitution.kernel_args(),
            cap_restitution(restitution, closure), fric, radial.kernel_args(), dt)
    inertia = 0.25 * particles.q * particles.diameter ** 2

    def run(nsteps, acc, sample):
        _advance(P, work["Q"], work["speed"], work["cell_id"], work["start"], work["cursor"],
                 work["um"], work["ssum"], work["smax"], work["chi"], work["chimax"], work["mmax"],
                 work["delta"], *args, nsteps, sample, acc, rng, counts, wall_gain)

    nrec = t_rec.size
    sums = np.zeros((nrec, n_cells, 6))
    mom = np.zeros((nrec, 3))
    ene = np.zeros(nrec)
    wall = np.zeros(nrec)
    coll = np.zeros(nrec, dtype=np.int64)
    cand = np.zeros(nrec, dtype=np.int64)
    nsamp = np.zeros(nrec)
    done = 0  # the index of the current state (0: the initial one)
    scratch = np.zeros((n_cells, 6))
    t0 = time.perf_counter()
    for k in range(nrec):
        first = max(int(steps[k]) - wsteps + 1, done)
        if first > done:
            run(first - done, scratch, False)
            done = first
        _sample_now(P, lo, h, ncell, sums[k])
        if steps[k] > done:
            run(int(steps[k]) - done, sums[k], True)
        nsamp[k] = 1 + int(steps[k]) - done
        done = int(steps[k])
        mom[k] = P[:, 3:6].sum(axis=0)
        ene[k] = 0.5 * np.sum(P[:, 3:6] ** 2) + 0.5 * inertia * np.sum(P[:, 6:9] ** 2)
        wall[k] = wall_gain[0]
        coll[k], cand[k] = counts[0], counts[1]
    wall_time = time.perf_counter() - t0
    fields = _fields(sums, nsamp, particles, phi_per_count, inertia, cells)
    centres = tuple(lo[a] + h[a] * (np.arange(ncell[a]) + 0.5) for a in range(nax))
    info = {"n_particles": n, "seed": seed, "closure": closure, "phi": phi, "radial": repr(radial),
            "enskog": bool(enskog), "dt": dt, "steps": int(done), "cells": cells,
            "box": tuple(zip(lo[:nax].tolist(), (lo + length)[:nax].tolist())),
            "walls": [list(map(int, kind[a])) for a in range(nax)],
            "collisions": int(counts[0]), "candidates": int(counts[1]),
            "acceptance": counts[0] / counts[1] if counts[1] else float("nan"),
            "cells_over_packing": int(counts[2]), "wall_time_s": wall_time,
            "collisions_per_s": counts[0] / wall_time if wall_time > 0 else float("nan"),
            "restitution": repr(restitution), "friction": repr(friction),
            "particles_per_cell": n / n_cells}
    return SpatialResult(t=steps * dt, momentum=mom, energy=ene, wall_energy=wall, collisions=coll,
                         candidates=cand, centres=centres, n_particles=n, info=info, state=P,
                         **fields)


def _sample_now(P, lo, h, ncell, acc):
    """Add the cell sums of the rows ``P`` (unsorted allowed) to ``acc`` (numpy, no Python loop)."""
    idx = np.zeros(P.shape[0], dtype=np.int64)
    for a in range(3):
        i = np.clip(((P[:, a] - lo[a]) / h[a]).astype(np.int64), 0, ncell[a] - 1)
        idx = idx * ncell[a] + i
    m = acc.shape[0]
    acc[:, 0] += np.bincount(idx, minlength=m)
    for k in range(3):
        acc[:, 1 + k] += np.bincount(idx, P[:, 3 + k], minlength=m)
    acc[:, 4] += np.bincount(idx, np.sum(P[:, 3:6] ** 2, axis=1), minlength=m)
    acc[:, 5] += np.bincount(idx, np.sum(P[:, 6:9] ** 2, axis=1), minlength=m)


def _fields(sums, nsamp, particles, phi_per_count, inertia, cells):
    """The cell fields of the module docstring from the per-record sums (records, cells, 6) over
    ``nsamp`` sampled states per record."""
    cnt = sums[..., 0]
    with np.errstate(invalid="ignore", divide="ignore"):
        u = sums[..., 1:4] / cnt[..., None]
        c2 = sums[..., 4] / cnt
        theta_t = (c2 - np.sum(u * u, axis=-1)) / particles.dim
        theta_r = inertia * sums[..., 5] / (cnt * particles.n_rot)
    shape = (sums.shape[0],) + tuple(cells)
    phi = (phi_per_count * cnt / nsamp[:, None]).reshape(shape)
    return {"phi": phi, "u": u.reshape(shape + (3,)), "theta_t": theta_t.reshape(shape),
            "theta_r": theta_r.reshape(shape), "samples": cnt.reshape(shape)}


def ensemble(seeds, **kwargs) -> Ensemble:
    """Run :func:`simulate` once per seed (``kwargs`` its other arguments) and return the mean and
    standard error of its fields and global records over the runs."""
    seeds = list(seeds)
    if not seeds:
        raise _err("seeds", "{seeds} must name at least one seed")
    runs = [simulate(seed=s, **kwargs) for s in seeds]
    names = ("phi", "u", "theta_t", "theta_r", "samples", "momentum", "energy", "wall_energy")
    mean, sem = {}, {}
    for name in names:
        stack = np.stack([getattr(r, name) for r in runs])
        mean[name] = stack.mean(axis=0)
        sem[name] = (stack.std(axis=0, ddof=1) / math.sqrt(len(runs)) if len(runs) > 1
                     else np.full(stack.shape[1:], np.nan))
    return Ensemble(t=runs[0].t, mean=mean, sem=sem, runs=runs)
