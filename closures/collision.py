"""Binary collision of identical rough, Coulomb-frictional, inelastic particles.

Implements the post-collision map of Duan & Feng, Eqs. (2)-(12), in the corrected form of
DESIGN.md section 3 (the printed Eq. (10) has d where d/2 belongs):

    c12 = c1 - c2,   w12 = w1 + w2,   k = unit vector from the centre of 2 to that of 1,
    g   = c12 + (d/2) k x w12                      relative velocity of the contact points (6)
    g_t = g - (g.k) k = k x (c12 x k + (d/2) w12)  its tangential part
    Dc  = -(1+e)/2 (c12.k) k - eta g_t             c1' = c1 + Dc, c2' = c2 - Dc     (2), (3), (9)
    Dw  = (2 eta / (q d)) k x g_t                  added to BOTH spins              (4), (5), (10)
    eta = min(eta0, mu (1+e) cot(theta) / 2),      eta0 = (1+beta0) q / (2 (1+q)),
    cot(theta) = |g.k| / |g_t|                                                       (11), (12)

so that g'.k = -e g.k and g'_t = -beta g_t with beta = beta0 (sticking) or
beta_f = -1 + mu (1+q)/q (1+e) cot(theta) (sliding: the tangential impulse m eta |g_t| equals
mu times the normal impulse m (1+e)|c12.k|/2). q = 4 I/(m d^2). Only relative quantities enter,
so the kernels take c12 and w12 and return the changes.

2D (disks, or a monolayer of spheres): velocities in the plane, one spin w_z about the normal;
it is the 3D map with z velocity components and in-plane spin components zero.

Units: SI throughout (velocities m/s, spins rad/s, d in m); Va in m/s.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = [
    "eta0_from_beta0",
    "restitution_of_speed",
    "collision_delta_3d",
    "collision_delta_2d",
    "collide",
    "validate_collision_params",
]


@numba.njit(cache=True)
def eta0_from_beta0(beta0, q):
    """eta0 = (1 + beta0) q / (2 (1 + q)) (paper, after Eq. 10), dimensionless."""
    return (1.0 + beta0) * q / (2.0 * (1.0 + q))


@numba.njit(cache=True)
def restitution_of_speed(vn, e0, A, Va):
    """Eq. (1): e(v) = e0 [1 - A exp(-(v/Va)^2)], v = |c12.k| [m/s], Va [m/s]."""
    x = vn / Va
    return e0 * (1.0 - A * math.exp(-x * x))


@numba.njit(cache=True)
def _eta(gn, gt, e, mu, eta0):
    """Tangential impulse factor eta = min(eta0, mu (1+e) |gn| / (2 |gt|)) (Eqs. 11, 12).

    Written as a comparison of products so that |g_t| = 0 and mu = inf need no division:
    the Coulomb cap mu (1+e)|gn| / 2 is compared with eta0 |g_t|. A NaN from inf * 0 falls
    to the sticking branch, which is the right limit.
    """
    cap = mu * (1.0 + e) * abs(gn)
    if cap < 2.0 * eta0 * gt:
        return cap / (2.0 * gt)
    return eta0


@numba.njit(cache=True)
def collision_delta_3d(c12x, c12y, c12z, wx, wy, wz, kx, ky, kz, d, q, e, mu, eta0):
    """Velocity and spin changes of a 3D collision (corrected Eqs. 9, 10).

    Arguments are scalars: c12 = c1 - c2 [m/s], w12 = w1 + w2 [rad/s], the unit normal k
    (from particle 2 to particle 1), d [m], q = 4I/(m d^2), e, mu, eta0 (see
    :func:`eta0_from_beta0`). Returns ``(dcx, dcy, dcz, dwx, dwy, dwz, eta)``:
    c1' = c1 + dc, c2' = c2 - dc, w1' = w1 + dw, w2' = w2 + dw.
    A receding or grazing pair (c12.k >= 0) does not collide: all changes are zero, eta = 0.
    """
    gn = c12x * kx + c12y * ky + c12z * kz
    if gn >= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    h = 0.5 * d
    gtx = c12x - gn * kx + h * (ky * wz - kz * wy)
    gty = c12y - gn * ky + h * (kz * wx - kx * wz)
    gtz = c12z - gn * kz + h * (kx * wy - ky * wx)
    gt = math.sqrt(gtx * gtx + gty * gty + gtz * gtz)
    eta = _eta(gn, gt, e, mu, eta0)
    an = -0.5 * (1.0 + e) * gn
    s = 2.0 * eta / (q * d)
    return (an * kx - eta * gtx, an * ky - eta * gty, an * kz - eta * gtz,
            s * (ky * gtz - kz * gty), s * (kz * gtx - kx * gtz), s * (kx * gty - ky * gtx),
            eta)


@numba.njit(cache=True)
def collision_delta_2d(c12x, c12y, wz, kx, ky, d, q, e, mu, eta0):
    """2D version of :func:`collision_delta_3d`: in-plane c12, k and the summed spin w12_z.

    Returns ``(dcx, dcy, dwz, eta)``; zero changes for a non-approaching pair.
    """
    gn = c12x * kx + c12y * ky
    if gn >= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    h = 0.5 * d
    # k x (0, 0, wz) = (ky wz, -kx wz, 0)
    gtx = c12x - gn * kx + h * ky * wz
    gty = c12y - gn * ky - h * kx * wz
    gt = math.sqrt(gtx * gtx + gty * gty)
    eta = _eta(gn, gt, e, mu, eta0)
    an = -0.5 * (1.0 + e) * gn
    s = 2.0 * eta / (q * d)
    return an * kx - eta * gtx, an * ky - eta * gty, s * (kx * gty - ky * gtx), eta


@numba.njit(cache=True)
def _collide_many_3d(c1, c2, w1, w2, k, d, q, e, mu, eta0, out_eta):
    for i in range(c1.shape[0]):
        r = collision_delta_3d(c1[i, 0] - c2[i, 0], c1[i, 1] - c2[i, 1], c1[i, 2] - c2[i, 2],
                               w1[i, 0] + w2[i, 0], w1[i, 1] + w2[i, 1], w1[i, 2] + w2[i, 2],
                               k[i, 0], k[i, 1], k[i, 2], d, q, e[i], mu, eta0)
        for j in range(3):
            c1[i, j] += r[j]
            c2[i, j] -= r[j]
            w1[i, j] += r[3 + j]
            w2[i, j] += r[3 + j]
        out_eta[i] = r[6]


@numba.njit(cache=True)
def _collide_many_2d(c1, c2, w1, w2, k, d, q, e, mu, eta0, out_eta):
    for i in range(c1.shape[0]):
        dcx, dcy, dwz, eta = collision_delta_2d(c1[i, 0] - c2[i, 0], c1[i, 1] - c2[i, 1],
                                                w1[i] + w2[i], k[i, 0], k[i, 1],
                                                d, q, e[i], mu, eta0)
        c1[i, 0] += dcx
        c1[i, 1] += dcy
        c2[i, 0] -= dcx
        c2[i, 1] -= dcy
        w1[i] += dwz
        w2[i] += dwz
        out_eta[i] = eta


def _check(name, value, lo, hi, lo_open, hi_open, allow_inf=False):
    v = float(value)
    if allow_inf and v == math.inf:
        return v
    bad = (not math.isfinite(v) or (v <= lo if lo_open else v < lo)
           or (v >= hi if hi_open else v > hi))
    if bad:
        interval = ("(" if lo_open else "[") + f"{lo:g}, {hi:g}" + (")" if hi_open else "]")
        raise ValueError(f"{name} must lie in {interval}, got {value!r}")
    return v


def validate_collision_params(dim, d, q, mu, beta0, e=None, e0=None, A=None, Va=None):
    """Check collision parameters; raise ValueError naming the parameter and its range.

    Exactly one of ``e`` (constant, (0, 1]) or the e(v) triple ``e0`` in (0, 1], ``A`` in
    [0, 1), ``Va`` > 0 [m/s] must be given. ``mu`` may be ``inf`` (perfectly rough).
    Returns the floats ``(d, q, mu, beta0, e, e0, A, Va)`` (unused ones None).
    """
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    d = _check("d (diameter, m)", d, 0.0, math.inf, True, True)
    q = _check("q = 4I/(m d^2)", q, 0.0, 2.0 / 3.0 if dim == 3 else 1.0, True, False)
    mu = _check("mu (friction coefficient)", mu, 0.0, math.inf, False, True, allow_inf=True)
    beta0 = _check("beta0 (sticking tangential restitution)", beta0, -1.0, 1.0, False, False)
    ev = (e0, A, Va)
    if e is not None and any(x is not None for x in ev):
        raise ValueError("give either e (constant) or (e0, A, Va) for e(v), not both")
    if e is not None:
        e = _check("e (normal restitution)", e, 0.0, 1.0, True, False)
    elif all(x is not None for x in ev):
        e0 = _check("e0 (restitution at high speed)", e0, 0.0, 1.0, True, False)
        A = _check("A (low-speed reduction of e)", A, 0.0, 1.0, False, True)
        Va = _check("Va (velocity scale, m/s)", Va, 0.0, math.inf, True, True)
    else:
        raise ValueError("give e (constant restitution) or all of e0, A, Va (e(v), Eq. 1)")
    return d, q, mu, beta0, e, e0, A, Va


def collide(c1, c2, w1, w2, k, *, d, q, mu, beta0, e=None, e0=None, A=None, Va=None,
            return_eta=False):
    """Post-collision velocities and spins for arrays of pairs (corrected Eqs. 2-12).

    Shapes: 3D ``c1, c2, w1, w2, k`` are ``(n, 3)`` (or ``(3,)`` for one pair); 2D ``c``
    and ``k`` are ``(n, 2)`` and the spins ``w1, w2`` are ``(n,)`` (the z component).
    ``k`` is the unit normal from particle 2 to particle 1. Pairs with c12.k >= 0 are
    returned unchanged (they do not collide). The normal restitution is ``e`` or, per pair,
    e(|c12.k|) of Eq. (1) from ``e0, A, Va`` (SI, Va in m/s); the same e enters the
    sliding cap. Returns new arrays ``(c1', c2', w1', w2')`` and, with ``return_eta``, eta.
    """
    c1 = np.array(c1, dtype=float)
    c2 = np.array(c2, dtype=float)
    w1 = np.array(w1, dtype=float)
    w2 = np.array(w2, dtype=float)
    k = np.array(k, dtype=float)
    dim = c1.shape[-1]
    d, q, mu, beta0, e, e0, A, Va = validate_collision_params(dim, d, q, mu, beta0, e, e0, A, Va)
    single = c1.ndim == 1
    c1, c2, k = (np.atleast_2d(a) for a in (c1, c2, k))
    if dim == 3:
        w1, w2 = np.atleast_2d(w1), np.atleast_2d(w2)
        wshape = c1.shape
    else:
        w1, w2 = np.atleast_1d(w1), np.atleast_1d(w2)
        wshape = c1.shape[:1]
    for name, a, shp in (("c2", c2, c1.shape), ("k", k, c1.shape), ("w1", w1, wshape),
                         ("w2", w2, wshape)):
        if a.shape != shp:
            raise ValueError(f"{name} has shape {a.shape}, expected {shp} (from c1)")
    if not np.allclose(np.linalg.norm(k, axis=1), 1.0, rtol=0.0, atol=1e-9):
        raise ValueError("k must be a unit vector (|k| = 1 within 1e-9)")
    if e is not None:
        e_arr = np.full(c1.shape[0], e)
    else:
        vn = np.abs(np.einsum("ij,ij->i", c1 - c2, k))
        e_arr = e0 * (1.0 - A * np.exp(-(vn / Va) ** 2))
    eta0 = eta0_from_beta0(beta0, q)
    eta = np.empty(c1.shape[0])
    (_collide_many_3d if dim == 3 else _collide_many_2d)(c1, c2, w1, w2, k, d, q, e_arr, mu,
                                                           eta0, eta)
    out = (c1, c2, w1, w2)
    if single:
        out = tuple(a[0] for a in out)
        eta = eta[0]
    return out + (eta,) if return_eta else out
