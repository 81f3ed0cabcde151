"""Monte Carlo of the collision integrals Gamma_T, Gamma_R for a homogeneous Maxwellian state.

Evaluates Eq. (13) (with |c12.k|, docs/design.md section 3) for Phi = translational and
rotational energy, with f1, f2 the Maxwellians of Eq. (15) at Theta_T (per translational
degree of freedom) and Theta_R = I <w^2>/(m N_r) per ROTATIONAL degree of freedom
(N_r = 3 in 3D, 1 in 2D):

    Gamma = (d^{N-1}/2) g0 n^2 S_N  E_{c,w,k}[ DeltaE |c12.k| ; c12.k < 0 ],

S_N = 4 pi (3D) or 2 pi (2D) the measure of k. With n = 6 phi/(pi d^3), m = rho pi d^3/6 in 3D
and n = 4 phi/(pi d^2), m = rho pi d^2/4 in 2D (rho per area), and energies in units of
m Theta_T, velocities in sqrt(Theta_T):

    Gamma / K = C_N sqrt(pi) E[ dE |u| ; approaching ],   C_3 = 12, C_2 = 4,
    K = rho phi^2 g0 Theta_T^{3/2} / (d sqrt(pi))                               (Eq. 21)

(frictionless check: dE = -(1-e^2) u^2/4 and E[|u|^3; u < 0] = 4/sqrt(pi) for u ~ N(0, 2) give
-12 (1-e^2) and -4 (1-e^2)). Only c12 ~ N(0, 2 Theta_T) and w12 = w1 + w2 ~ N(0, 2 m Theta_R/I)
per component enter the map, so only they are sampled.

Two unbiased estimators of the same integral:
- ``"rate"`` (default): draw the pair from the collision-rate-weighted distribution
  (|u| Gaussian(u) is a Rayleigh law with scale sqrt(2)), so Gamma/K = C_N E_rate[dE];
  less variance.
- ``"weighted"``: c12 Gaussian, k uniform, flipped onto the approaching half (the k
  distribution is symmetric, so E[F; approaching] = E[F(k flipped)]/2), weight |c12.k|.

Restitution: any law of closures.restitution, e(v) with v = |c12.k| in m/s (Theta_T in
m^2/s^2 sets the speed scale). For e(v), ``closure="exact"`` uses e(v) everywhere, including
the sliding cap mu (1+e) cot(theta)/2; ``closure="paper"`` is the paper's approximation (Sec. III):
e(v) in the normal term, e_ref (e0) in theta_c and beta_f. The two split exactly because
DeltaE_T = -(m/4)(1-e^2)(c12.k)^2 + (a tangential part that depends on e only through eta).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .._compile import kernel
from ..restitution import restitution_e
from .collision import check_collision_model, collision_delta_2d, collision_delta_3d
from .exact import DEFAULT_CLOSURE, cap_restitution

__all__ = ["GammaMC", "gamma_mc"]


class GammaMC(NamedTuple):
    """Dimensionless collision integrals Gamma_T/K, Gamma_R/K and their standard errors."""

    gamma_T: float
    gamma_R: float
    se_T: float
    se_R: float
    n_samples: int


@kernel(inline="always")
def normal_and_gaussian(dim):
    """(k, t): a unit normal uniform on the sphere (3D) or circle (2D) and a N(0, 2) vector per
    component (c12 of a Maxwellian pair in units Theta_T = 1; z components 0 in 2D)."""
    if dim == 3:
        kx, ky, kz = np.random.normal(), np.random.normal(), np.random.normal()
        kk = math.sqrt(kx * kx + ky * ky + kz * kz)
        kx, ky, kz = kx / kk, ky / kk, kz / kk
    else:
        a = 2.0 * math.pi * np.random.random()
        kx, ky, kz = math.cos(a), math.sin(a), 0.0
    sq2 = math.sqrt(2.0)
    tx, ty = sq2 * np.random.normal(), sq2 * np.random.normal()
    tz = sq2 * np.random.normal() if dim == 3 else 0.0
    return kx, ky, kz, tx, ty, tz


@kernel(inline="always")
def rate_weighted_c12(kx, ky, kz, tx, ty, tz):
    """(c12, u): the tangential part of t plus a Rayleigh normal part -u k (density
    (u/2) exp(-u^2/4)), i.e. c12 of an approaching pair drawn with the collision-rate weight."""
    tn = tx * kx + ty * ky + tz * kz
    u = math.sqrt(-4.0 * math.log(1.0 - np.random.random()))
    return tx - (tn + u) * kx, ty - (tn + u) * ky, tz - (tn + u) * kz, u


@kernel
def _mc_kernel(dim, q, rest, sq_theta, e_cap, fric, lam, rate, n, seed):
    """Sum and sum of squares of the per-sample estimates of Gamma_T/K and Gamma_R/K.

    Units: m = d = Theta_T = 1, so I = q/4 and w12 has variance 2 Theta_R/I = 8 lam per
    component; a normal speed u is u sqrt(Theta_T) [m/s] for the restitution law ``rest``.
    ``e_cap`` < 0: the per-collision e in the sliding cap, else that e (closures.kinetic.exact).
    """
    np.random.seed(seed)
    cn = 12.0 if dim == 3 else 4.0
    sw = math.sqrt(8.0 * lam)
    inertia = 0.25 * q
    st = sr = stt = srr = 0.0
    for _ in range(n):
        kx, ky, kz, tx, ty, tz = normal_and_gaussian(dim)
        if rate:
            cx, cy, cz, u = rate_weighted_c12(kx, ky, kz, tx, ty, tz)
            weight = cn
        else:
            cx, cy, cz = tx, ty, tz
            gn = cx * kx + cy * ky + cz * kz
            if gn > 0.0:
                kx, ky, kz = -kx, -ky, -kz
            u = abs(gn)
            weight = 0.5 * cn * math.sqrt(math.pi) * u
        if dim == 3:
            wx, wy, wz = sw * np.random.normal(), sw * np.random.normal(), sw * np.random.normal()
        else:
            wx, wy, wz = 0.0, 0.0, sw * np.random.normal()
        e_n = restitution_e(u * sq_theta, rest)
        e_t = e_n if e_cap < 0.0 else e_cap
        if dim == 3:
            dcx, dcy, dcz, dwx, dwy, dwz, _ = collision_delta_3d(
                cx, cy, cz, wx, wy, wz, kx, ky, kz, 1.0, q, e_t, fric)
        else:
            dcx, dcy, dwz, _ = collision_delta_2d(cx, cy, wz, kx, ky, 1.0, q, e_t, fric)
            dcz = dwx = dwy = 0.0
        # (m/2)(c1'^2 + c2'^2 - c1^2 - c2^2) = m (Dc.c12 + Dc^2), likewise for the spins
        det = dcx * (cx + dcx) + dcy * (cy + dcy) + dcz * (cz + dcz)
        # normal part was computed with e_t; swap in e_n (no-op unless the paper's e(v) split)
        det += 0.25 * (e_n * e_n - e_t * e_t) * u * u
        der = inertia * (dwx * (wx + dwx) + dwy * (wy + dwy) + dwz * (wz + dwz))
        xt, xr = weight * det, weight * der
        st += xt
        sr += xr
        stt += xt * xt
        srr += xr * xr
    return st, sr, stt, srr


def gamma_mc(particles, restitution, friction=None, *, lam, theta_t=None, closure=DEFAULT_CLOSURE,
             n_samples=2_000_000, seed=0, sampling="rate"):
    """Monte Carlo Gamma_T/K and Gamma_R/K of a homogeneous Maxwellian state (Eqs. 13, 15, 21).

    ``particles`` (dim and q enter), any restitution law, ``friction`` (CoulombFriction, mu = inf
    allowed; None: smooth); ``lam`` = Theta_R/(q Theta_T) >= 0 with Theta_R per rotational degree
    of freedom; ``theta_t`` [m^2/s^2] the translational temperature (required for a
    velocity-dependent e); ``closure`` "paper" or "exact" (module docstring). Reproducible for a
    given ``seed``. Returns :class:`GammaMC` (dimensionless ratios and standard errors).
    """
    friction = check_collision_model(particles, restitution, friction)
    lam = float(lam)
    if not (math.isfinite(lam) and lam >= 0.0):
        raise ValueError(f"lam = Theta_R/(q Theta_T) must be finite and >= 0, got {lam!r}")
    if sampling not in ("rate", "weighted"):
        raise ValueError(f"sampling must be 'rate' or 'weighted', got {sampling!r}")
    n = int(n_samples)
    if n < 2:
        raise ValueError(f"n_samples must be >= 2, got {n_samples!r}")
    if restitution.is_constant:
        if theta_t is not None:
            raise ValueError("theta_t is only used with a velocity-dependent e")
        sq = 1.0
    else:
        if theta_t is None or not (math.isfinite(float(theta_t)) and float(theta_t) > 0.0):
            raise ValueError(f"theta_t must be > 0 (m^2/s^2) with a velocity-dependent e, got {theta_t!r}")
        sq = math.sqrt(float(theta_t))
    st, sr, stt, srr = _mc_kernel(int(particles.dim), float(particles.q), restitution.kernel_args(), sq,
                                  cap_restitution(restitution, closure), friction.kernel_args(), lam,
                                  sampling == "rate", n, int(seed))
    mt, mr = st / n, sr / n
    se_t = math.sqrt(max(stt / n - mt * mt, 0.0) / (n - 1))
    se_r = math.sqrt(max(srr / n - mr * mr, 0.0) / (n - 1))
    return GammaMC(mt, mr, se_t, se_r, n)
