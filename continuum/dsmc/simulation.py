"""Direct simulation Monte Carlo (DSMC) of a homogeneous cooling granular gas.

N_p particles carry velocities c_i and spins w_i (no positions: the gas is homogeneous).
Collisions are the binary map of :mod:`closures.kinetic.collision` (corrected Eqs. 2-12, docs/design.md
section 3), with the per-collision e(v) of any restitution law, v = |c12.k|. This module is the
solver only: the pair rate r_ij = nu |c_i - c_j| / N_p (nu = 6 phi g0/d in 3D, 8 phi g0/(pi d) in
2D, g0 from the radial distribution closure), the Enskog frequency and the Sonine a2 are in
:mod:`closures.kinetic.dsmc_formulas`, the paper's rule in
:func:`closures.kinetic.collision.paper_rule_normal_correction`. The total rate of a Maxwellian,
sum_{i<j} r_ij, is (1/2) N_p omega_E and the energy it removes is exactly the Gamma of Eqs.
(19)-(27), so DSMC time is the kinetic theory's time.

Scheme (exact for the homogeneous Boltzmann-Enskog master equation)
-------------------------------------------------------------------
Uniformisation / thinning of the Markov jump process with the per-pair majorant
|c_i - c_j| <= s_i + s_j, s_i = |c_i| (the triangle inequality; the total momentum is zero, so
s_i is the speed relative to the centre of mass at the start and stays a valid bound whatever the
frame). Candidate pairs arrive as a Poisson process of rate

    R = sum_{i<j} nu (s_i + s_j) / N_p = nu (N_p - 1) S / N_p,    S = sum_i s_i,

and a candidate is drawn as an ordered pair: i with probability s_i/S (rejection against a bound
M >= max_i s_i: i uniform, kept if U M < s_i), j uniform among the others. The unordered pair
{i, j} then has probability (s_i + s_j)/((N_p - 1) S) and is accepted with probability
|c_i - c_j|/(s_i + s_j), so accepted collisions of {i, j} occur at exactly the rate
r_ij = nu |c_i - c_j| / N_p: no time-step error. S and M are updated after every collision (M only
grows then, so it stays a bound when spin energy feeds translation) and recomputed exactly every
N_p collisions (M shrinks as the gas cools; S loses its round-off). The acceptance is
<|c12|>/(2 <|c|>) = 1/sqrt(2) for a Maxwellian in 2D and 3D (0.71; the former majorant
2 max|c| accepted 0.15-0.21). The time step adapts itself to the collision rate, so cooling over
any number of decades costs a fixed number of collisions per decade. State is piecewise constant
between events, so recorded values at the requested times are exact samples, not interpolations.
Random numbers: xoshiro256+ (:mod:`continuum.dsmc.rng`), seeded from ``seed``.

``closure="exact"`` uses the per-collision e(v) everywhere, including the sliding cap
mu (1+e) cot(theta)/2. ``closure="paper"`` (the default, as everywhere in the package) uses e0 in
the cap (theta_c and beta_f, the paper's approximation of Sec. II) and e(v) in the normal impulse:
the collision rule whose Maxwellian averages are exactly the paper's closures.

Recorded: Theta_T = <|c - <c>|^2>/N, Theta_R = I<|w|^2>/(m N_r) (per degree of freedom,
docs/design.md section 3), the Sonine coefficient a2 = (N/(N+2)) <c^4>/<c^2>^2 - 1 of the
translational velocities (c - <c>) and its rotational counterpart
a2_R = (N_r/(N_r+2)) <w^4>/<w^2>^2 - 1 of the spins (both zero for a Maxwellian; a2_R measures
how far the spins are from the Maxwellian the closures assume), the coupling
a11 = <c^2 w^2>/(<c^2><w^2>) - 1 and, in 3D, the orientation correlation
a_cw = 3 <(c.w)^2>/<c^2 w^2> - 1 (both zero when c and w are independent and isotropic; the
cumulants of closures.kinetic.sonine), the cumulative number of accepted collisions and of
candidate pairs.
SI units: velocities m/s, spins rad/s, temperatures m^2/s^2, times s.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from closures._compile import kernel
from closures.friction import CoulombFriction
from closures.kinetic.collision import (collision_delta_2d, collision_delta_3d,
                                        paper_rule_normal_correction)
from closures.kinetic.dsmc_formulas import (enskog_collision_frequency, rate_coefficient,
                                            sonine_a2_van_noije_ernst)
from closures.kinetic.exact import CLOSURES, DEFAULT_CLOSURE, cap_restitution
from closures.particles import Particles
from closures.radial_distribution import as_radial
from closures.restitution import RestitutionLaw, restitution_e

from continuum.dsmc.rng import seed_state, uniform

__all__ = ["DSMCResult", "simulate", "initial_state", "rate_coefficient",
           "enskog_collision_frequency", "sonine_a2_van_noije_ernst", "CLOSURES"]


@dataclass
class DSMCResult:
    """A DSMC cooling curve at the requested times, SI units.

    ``collisions`` is the cumulative number of accepted collisions at each time; each
    involves two particles, so the mean number per particle is ``2 collisions / n_particles``.
    ``candidates`` is the cumulative number of candidate pairs (events of the majorant process,
    each accepted or rejected once). ``a2`` and ``a2_r`` are the Sonine coefficients of the
    translational velocities and of the spins (zero for a Maxwellian; module docstring), ``a11``
    and ``a_cw`` their coupling and the c.w orientation correlation. ``info`` holds the run's
    parameters, totals and timing
    (``collisions_per_s``: accepted collisions per second of wall time).
    """

    t: np.ndarray
    theta_t: np.ndarray
    theta_r: np.ndarray
    a2: np.ndarray
    collisions: np.ndarray
    n_particles: int
    info: dict = field(default_factory=dict)
    candidates: np.ndarray | None = None
    a2_r: np.ndarray | None = None
    a11: np.ndarray | None = None
    a_cw: np.ndarray | None = None

    @property
    def collisions_per_particle(self) -> np.ndarray:
        return 2.0 * self.collisions / self.n_particles



@kernel(inline="always")
def collision_increments(gx, gy, gz, wx, wy, wz, nx, ny, nz, gn, e_n, e_t, d, q, fric, dim):
    """(dc_x, dc_y, dc_z, dw_x, dw_y, dw_z) [m/s, 1/s] of one binary collision: the map of
    closures.kinetic.collision (relative velocity g = c_i - c_j, spin sum w = w_i + w_j, unit
    normal n from j to i, g.n = gn, Coulomb friction ``fric``, tangential rule at e_t) with the
    paper's normal correction for e_n (paper_rule_normal_correction); particle i gains dc and
    dw, j loses dc and gains dw. ``dim`` 2: the plane map (z components 0). Shared by the
    homogeneous and the spatial DSMC (continuum.dsmc.spatial)."""
    if dim == 3:
        dcx, dcy, dcz, dwx, dwy, dwz, _ = collision_delta_3d(gx, gy, gz, wx, wy, wz, nx, ny, nz, d, q, e_t, fric)
    else:
        dcx, dcy, dwz, _ = collision_delta_2d(gx, gy, wz, nx, ny, d, q, e_t, fric)
        dcz = 0.0
        dwx = 0.0
        dwy = 0.0
    fix = paper_rule_normal_correction(gn, e_n, e_t)
    return dcx + fix * nx, dcy + fix * ny, dcz + fix * nz, dwx, dwy, dwz

@kernel
def _moments(c, w, dim, n_rot):
    """(<|c-<c>|^2>/N, <|w|^2>/N_r, a2, a2_R, a11, a_cw) of the particle arrays (module docstring)."""
    n = c.shape[0]
    mx = my = mz = 0.0
    for i in range(n):
        mx += c[i, 0]
        my += c[i, 1]
        mz += c[i, 2]
    mx /= n
    my /= n
    mz /= n
    s2 = s4 = sw = sw4 = scw = sdot = 0.0
    for i in range(n):
        x, y, z = c[i, 0] - mx, c[i, 1] - my, c[i, 2] - mz
        v2 = x * x + y * y + z * z
        s2 += v2
        s4 += v2 * v2
        w2 = w[i, 0] * w[i, 0] + w[i, 1] * w[i, 1] + w[i, 2] * w[i, 2]
        sw += w2
        sw4 += w2 * w2
        scw += v2 * w2
        dot = x * w[i, 0] + y * w[i, 1] + z * w[i, 2]
        sdot += dot * dot
    c2 = s2 / n
    c4 = s4 / n
    a2 = dim / (dim + 2.0) * c4 / (c2 * c2) - 1.0 if c2 > 0.0 else 0.0
    w2m = sw / n
    a2_r = n_rot / (n_rot + 2.0) * (sw4 / n) / (w2m * w2m) - 1.0 if w2m > 0.0 else 0.0
    a11 = (scw / n) / (c2 * w2m) - 1.0 if c2 * w2m > 0.0 else 0.0
    a_cw = 3.0 * sdot / scw - 1.0 if (dim == 3 and scw > 0.0) else 0.0
    return c2 / dim, w2m / n_rot, a2, a2_r, a11, a_cw


@kernel
def _speeds(c, s):
    """s_i = |c_i| into ``s``; returns (sum_i s_i, max_i s_i)."""
    tot = 0.0
    top = 0.0
    for i in range(c.shape[0]):
        v = math.sqrt(c[i, 0] * c[i, 0] + c[i, 1] * c[i, 1] + c[i, 2] * c[i, 2])
        s[i] = v
        tot += v
        if v > top:
            top = v
    return tot, top


@kernel
def _dsmc_kernel(c, w, dim, d, q, nu, rest, e_cap, fric, t_rec,
                 out_tt, out_tr, out_a2, out_a2r, out_a11, out_acw, out_coll, out_cand, seed, max_coll):
    """Advance (c, w) in place through the times ``t_rec`` (sorted, s); see module docstring.

    ``rest``: the restitution law's record (e of the normal impact speed); ``e_cap`` < 0: the
    same e in the sliding cap, else that e (the paper's rule); ``fric``: the friction record.
    Returns (number of records written, final time, collisions, candidates, selection draws).
    """
    rng = seed_state(seed)
    n = c.shape[0]
    n_rot = 3 if dim == 3 else 1
    inertia = 0.25 * q * d * d  # I/m [m^2]
    nrec = t_rec.shape[0]
    irec = 0
    t = 0.0
    ncoll = 0
    ncand = 0
    ndraw = 0
    speed = np.empty(n)
    s_tot, s_max = _speeds(c, speed)
    since_refresh = 0
    rate_per_speed = nu * (n - 1) / n  # R = rate_per_speed * S [1/s]
    while irec < nrec:
        if s_tot <= 0.0:
            # all particles at rest: nothing ever collides again
            t_next = math.inf
        else:
            t_next = t - math.log(1.0 - uniform(rng)) / (rate_per_speed * s_tot)
        while irec < nrec and t_rec[irec] < t_next:
            tt, ww, a2, a2r, a11, acw = _moments(c, w, dim, n_rot)
            out_tt[irec] = tt
            out_tr[irec] = inertia * ww
            out_a2[irec] = a2
            out_a2r[irec] = a2r
            out_a11[irec] = a11
            out_acw[irec] = acw
            out_coll[irec] = ncoll
            out_cand[irec] = ncand
            irec += 1
        if irec >= nrec or ncoll >= max_coll:
            break
        t = t_next
        ncand += 1
        # i with probability s_i / S (rejection against s_max), j uniform among the others
        while True:
            ndraw += 1
            i = int(uniform(rng) * n)
            if uniform(rng) * s_max < speed[i]:
                break
        j = int(uniform(rng) * (n - 1))
        if j >= i:
            j += 1
        gx = c[i, 0] - c[j, 0]
        gy = c[i, 1] - c[j, 1]
        gz = c[i, 2] - c[j, 2]
        g2 = gx * gx + gy * gy + gz * gz
        u = uniform(rng) * (speed[i] + speed[j])
        if u * u >= g2:
            continue  # rejected: probability 1 - |c12| / (s_i + s_j)
        g = math.sqrt(g2)
        # normal with density |c12.k| on the approaching half (k points from j to i)
        if dim == 3:
            # Lambert trick: normalise(unit g + uniform unit vector) is cosine-distributed
            z = 2.0 * uniform(rng) - 1.0
            a = 2.0 * math.pi * uniform(rng)
            r = math.sqrt(max(1.0 - z * z, 0.0))
            kx = gx / g + r * math.cos(a)
            ky = gy / g + r * math.sin(a)
            kz = gz / g + z
            kk = math.sqrt(kx * kx + ky * ky + kz * kz)
            if kk == 0.0:
                kx, ky, kz, kk = gx / g, gy / g, gz / g, 1.0
            kx, ky, kz = -kx / kk, -ky / kk, -kz / kk
        else:
            sn = 2.0 * uniform(rng) - 1.0  # sin of the angle to -g: density cos
            co = math.sqrt(max(1.0 - sn * sn, 0.0))
            ux, uy = gx / g, gy / g
            kx = -(co * ux - sn * uy)
            ky = -(co * uy + sn * ux)
            kz = 0.0
        gn = gx * kx + gy * ky + gz * kz
        e_n = restitution_e(-gn, rest)
        e_t = e_n if e_cap < 0.0 else e_cap
        dcx, dcy, dcz, dwx, dwy, dwz = collision_increments(
            gx, gy, gz, w[i, 0] + w[j, 0], w[i, 1] + w[j, 1], w[i, 2] + w[j, 2], kx, ky, kz, gn, e_n, e_t,
            d, q, fric, dim)
        c[i, 0] += dcx
        c[i, 1] += dcy
        c[i, 2] += dcz
        c[j, 0] -= dcx
        c[j, 1] -= dcy
        c[j, 2] -= dcz
        w[i, 0] += dwx
        w[i, 1] += dwy
        w[i, 2] += dwz
        w[j, 0] += dwx
        w[j, 1] += dwy
        w[j, 2] += dwz
        ncoll += 1
        # keep S exact and M a bound: spin energy can speed a particle up
        vi = math.sqrt(c[i, 0] * c[i, 0] + c[i, 1] * c[i, 1] + c[i, 2] * c[i, 2])
        vj = math.sqrt(c[j, 0] * c[j, 0] + c[j, 1] * c[j, 1] + c[j, 2] * c[j, 2])
        s_tot += (vi - speed[i]) + (vj - speed[j])
        speed[i] = vi
        speed[j] = vj
        s_max = max(s_max, vi, vj)
        since_refresh += 1
        if since_refresh >= n:
            # shrink M as the gas cools (fewer wasted draws) and drop S's round-off
            s_tot, s_max = _speeds(c, speed)
            since_refresh = 0
    return irec, t, ncoll, ncand, ndraw


def _check_int(name, value, lo, hi=None):
    rng = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
    try:
        v = int(value)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{name} must be an integer {rng}, got {value!r}") from None
    if v != value or v < lo or (hi is not None and v > hi):
        raise ValueError(f"{name} must be an integer {rng}, got {value!r}")
    return v


def _check_temperature(name, value, allow_zero):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number (m^2/s^2), got {value!r}") from None
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        rng = "[0, inf)" if allow_zero else "(0, inf)"
        raise ValueError(f"{name} must lie in {rng} m^2/s^2, got {value!r}")
    return v


def initial_state(particles: Particles, n_particles: int, theta_t0: float, theta_r0: float,
                  seed: int):
    """Maxwellian velocities and spins rescaled to exactly Theta_T0, Theta_R0 [m^2/s^2].

    Zero total momentum; arrays of shape (n, 3) (2D: z components zero, spin along z only).
    Rescaling removes the O(N^-1/2) start-up noise of the temperatures, not of the shape.
    """
    rng = np.random.default_rng(seed)
    n, dim = n_particles, particles.dim
    c = np.zeros((n, 3))
    w = np.zeros((n, 3))
    c[:, :dim] = rng.standard_normal((n, dim))
    c[:, :dim] -= c[:, :dim].mean(axis=0)
    c *= math.sqrt(theta_t0 * n * dim / np.sum(c * c))
    if theta_r0 > 0:
        if dim == 3:
            w[:] = rng.standard_normal((n, 3))
        else:
            w[:, 2] = rng.standard_normal(n)
        inertia = 0.25 * particles.q * particles.diameter ** 2
        w *= math.sqrt(theta_r0 * n * particles.n_rot / (inertia * np.sum(w * w)))
    return c, w


def simulate(particles: Particles, restitution, friction: CoulombFriction | None = None, *,
             phi, theta_t0, theta_r0=0.0, t_eval, n_particles=50_000, seed=0,
             closure=DEFAULT_CLOSURE, max_collisions=10**10, radial=None) -> DSMCResult:
    """Run a homogeneous DSMC from a Maxwellian state and record it at ``t_eval`` [s].

    Parameters
    ----------
    particles : :class:`closures.Particles` (dimension, diameter d [m], q).
    restitution : any restitution law of :mod:`closures.restitution` (e.g. constant e, or e(v)
        of Eq. 1 with Va in m/s).
    friction : CoulombFriction (mu, beta0) or None (smooth particles).
    phi : solid (area) fraction, in (0, packing of ``radial``); enters through g0 and n.
    theta_t0, theta_r0 : initial temperatures per degree of freedom [m^2/s^2].
    t_eval : sorted times in [0, inf) [s] at which the state is recorded.
    n_particles : number of simulated particles (>= 2).
    seed : integer in [0, 2^63 - 1]; seeds both the initial state and the collision sequence
        (reproducible bit for bit).
    closure : ``"paper"`` (default everywhere in the package: e_ref, i.e. e0, in the sliding cap)
        or ``"exact"`` (the per-collision e(v) there too).
    max_collisions : safety limit; if reached, the remaining records are NaN and
        ``info["complete"]`` is False.
    radial : the radial distribution g0 (a closure of :mod:`closures.radial_distribution`, its
        registry name, or None for the package default: Carnahan-Starling 3D, Henderson 2D;
        pass ``model.radial`` to simulate the same gas as a model).

    ``info`` reports ``collisions`` (accepted), ``candidates`` (candidate pairs tested),
    ``acceptance`` (their ratio), ``selection_draws`` (draws of the first particle, about
    max|c|/<|c|> per candidate), ``collisions_per_s`` and ``candidates_per_s`` (wall time).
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
        raise ValueError(f"closure must be one of {CLOSURES}, got {closure!r}")
    radial = as_radial(radial, particles.dim)
    nu = rate_coefficient(particles, phi, radial)
    theta_t0 = _check_temperature("theta_t0", theta_t0, allow_zero=False)
    theta_r0 = _check_temperature("theta_r0", theta_r0, allow_zero=True)
    n = _check_int("n_particles", n_particles, 2)
    seed = _check_int("seed", seed, 0, 2**63 - 1)
    max_coll = _check_int("max_collisions", max_collisions, 1)
    t_rec = np.asarray(t_eval, dtype=float).ravel()
    if t_rec.size == 0 or not np.all(np.isfinite(t_rec)) or t_rec.min() < 0:
        raise ValueError("t_eval must hold finite times >= 0 (s)")
    if np.any(np.diff(t_rec) < 0):
        raise ValueError("t_eval must be sorted in increasing order")

    fric = (CoulombFriction.smooth() if friction.is_smooth else friction).kernel_args()
    c, w = initial_state(particles, n, theta_t0, theta_r0, seed)
    nrec = t_rec.size
    out = [np.full(nrec, np.nan) for _ in range(6)]
    coll = np.zeros(nrec, dtype=np.int64)
    cand = np.zeros(nrec, dtype=np.int64)
    start = time.perf_counter()
    written, t_final, ncoll, ncand, ndraw = _dsmc_kernel(
        c, w, particles.dim, particles.diameter, particles.q, nu, restitution.kernel_args(),
        cap_restitution(restitution, closure), fric, t_rec, *out, coll, cand,
        seed, max_coll)
    wall = time.perf_counter() - start
    coll[written:] = -1
    cand[written:] = -1
    per_s = (lambda k: k / wall) if wall > 0 else (lambda k: float("nan"))
    info = {"n_particles": n, "seed": seed, "closure": closure, "phi": float(phi),
            "radial": repr(radial), "rate_coefficient_per_m": nu,
            "collisions": int(ncoll), "candidates": int(ncand), "selection_draws": int(ndraw),
            "acceptance": ncoll / ncand if ncand else float("nan"),
            "wall_time_s": wall, "collisions_per_s": per_s(ncoll), "candidates_per_s": per_s(ncand),
            "complete": bool(written == nrec), "restitution": repr(restitution),
            "friction": repr(friction)}
    return DSMCResult(t=t_rec, theta_t=out[0], theta_r=out[1], a2=out[2], collisions=coll,
                      n_particles=n, info=info, candidates=cand, a2_r=out[3], a11=out[4], a_cw=out[5])
