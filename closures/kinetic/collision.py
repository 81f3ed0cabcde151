"""Binary collision of identical rough, Coulomb-frictional, inelastic particles.

Implements the post-collision map of Duan & Feng, Eqs. (2)-(12), in the corrected form of
docs/design.md section 3 (the printed Eq. (10) has d where d/2 belongs):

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

Units: SI throughout (velocities m/s, spins rad/s, d in m). The restitution e of each collision
comes from the restitution law (closures.restitution: its compiled e(v) of the normal impact
speed), eta from the friction law (closures.friction.coulomb_eta).
"""

from __future__ import annotations

import numpy as np

from .._compile import kernel
from ..friction import CoulombFriction, coulomb_eta
from ..particles import Particles
from ..restitution import RestitutionLaw, restitution_e

__all__ = ["collision_delta_3d", "collision_delta_2d", "paper_rule_normal_correction", "collide",
           "check_collision_model"]


@kernel(inline="always")
def collision_delta_3d(c12x, c12y, c12z, wx, wy, wz, kx, ky, kz, d, q, e, fric):
    """Velocity and spin changes of a 3D collision (corrected Eqs. 9, 10).

    Arguments are scalars: c12 = c1 - c2 [m/s], w12 = w1 + w2 [rad/s], the unit normal k
    (from particle 2 to particle 1), d [m], q = 4I/(m d^2), the normal restitution e of this
    collision and the friction record ``fric`` (CoulombFriction.kernel_args()). Returns
    ``(dcx, dcy, dcz, dwx, dwy, dwz, eta)``: c1' = c1 + dc, c2' = c2 - dc, w1' = w1 + dw,
    w2' = w2 + dw. A receding or grazing pair (c12.k >= 0) does not collide: all changes are zero.
    """
    gn = c12x * kx + c12y * ky + c12z * kz
    if gn >= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    h = 0.5 * d
    gtx = c12x - gn * kx + h * (ky * wz - kz * wy)
    gty = c12y - gn * ky + h * (kz * wx - kx * wz)
    gtz = c12z - gn * kz + h * (kx * wy - ky * wx)
    gt = np.sqrt(gtx * gtx + gty * gty + gtz * gtz)
    eta = coulomb_eta(gn, gt, e, q, fric)
    an = -0.5 * (1.0 + e) * gn
    s = 2.0 * eta / (q * d)
    return (an * kx - eta * gtx, an * ky - eta * gty, an * kz - eta * gtz,
            s * (ky * gtz - kz * gty), s * (kz * gtx - kx * gtz), s * (kx * gty - ky * gtx),
            eta)


@kernel(inline="always")
def collision_delta_2d(c12x, c12y, wz, kx, ky, d, q, e, fric):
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
    gt = np.sqrt(gtx * gtx + gty * gty)
    eta = coulomb_eta(gn, gt, e, q, fric)
    an = -0.5 * (1.0 + e) * gn
    s = 2.0 * eta / (q * d)
    return an * kx - eta * gtx, an * ky - eta * gty, s * (kx * gty - ky * gtx), eta


@kernel(inline="always")
def paper_rule_normal_correction(gn, e_n, e_t):
    """Normal velocity change [m/s] to add along k to dc of :func:`collision_delta_3d` /
    :func:`collision_delta_2d` when those were evaluated with the cap's e_t but the normal
    impulse takes e_n (the paper's rule, Sec. II: e_t = e_ref = e0 in theta_c and beta_f,
    e_n = e(|c12.k|) of Eq. 1 in the normal impulse):

        Dc_n(e_n) - Dc_n(e_t) = -(1 + e_n)/2 gn + (1 + e_t)/2 gn = -(e_n - e_t) gn / 2,

    gn = c12.k < 0 [m/s]. c1 gains (this) k and c2 loses it; eta, the tangential impulse and the
    spins are those of e_t (the cap's e). Zero when e_n == e_t (closure "exact").
    """
    return -0.5 * (e_n - e_t) * gn


@kernel
def _collide_many_3d(c1, c2, w1, w2, k, d, q, rest, fric, out_eta):
    for i in range(c1.shape[0]):
        c12x, c12y, c12z = c1[i, 0] - c2[i, 0], c1[i, 1] - c2[i, 1], c1[i, 2] - c2[i, 2]
        e = restitution_e(abs(c12x * k[i, 0] + c12y * k[i, 1] + c12z * k[i, 2]), rest)
        r = collision_delta_3d(c12x, c12y, c12z, w1[i, 0] + w2[i, 0], w1[i, 1] + w2[i, 1],
                               w1[i, 2] + w2[i, 2], k[i, 0], k[i, 1], k[i, 2], d, q, e, fric)
        for j in range(3):
            c1[i, j] += r[j]
            c2[i, j] -= r[j]
            w1[i, j] += r[3 + j]
            w2[i, j] += r[3 + j]
        out_eta[i] = r[6]


@kernel
def _collide_many_2d(c1, c2, w1, w2, k, d, q, rest, fric, out_eta):
    for i in range(c1.shape[0]):
        c12x, c12y = c1[i, 0] - c2[i, 0], c1[i, 1] - c2[i, 1]
        e = restitution_e(abs(c12x * k[i, 0] + c12y * k[i, 1]), rest)
        dcx, dcy, dwz, eta = collision_delta_2d(c12x, c12y, w1[i] + w2[i], k[i, 0], k[i, 1],
                                                d, q, e, fric)
        c1[i, 0] += dcx
        c1[i, 1] += dcy
        c2[i, 0] -= dcx
        c2[i, 1] -= dcy
        w1[i] += dwz
        w2[i] += dwz
        out_eta[i] = eta


def check_collision_model(particles, restitution, friction):
    """The friction law of a collision model (smooth for None), after checking the three types
    (a TypeError naming the argument)."""
    if not isinstance(particles, Particles):
        raise TypeError("particles must be a closures.Particles")
    if not isinstance(restitution, RestitutionLaw):
        raise TypeError("restitution must be a closures restitution law")
    friction = CoulombFriction.smooth() if friction is None else friction
    if not isinstance(friction, CoulombFriction):
        raise TypeError("friction must be a closures.CoulombFriction or None")
    return friction


def collide(c1, c2, w1, w2, k, *, particles: Particles, restitution: RestitutionLaw,
            friction: CoulombFriction | None = None, return_eta=False):
    """Post-collision velocities and spins for arrays of pairs (corrected Eqs. 2-12).

    ``particles`` gives d, q and the dimension; shapes: 3D ``c1, c2, w1, w2, k`` are ``(n, 3)``
    (or ``(3,)`` for one pair); 2D ``c`` and ``k`` are ``(n, 2)`` and the spins ``w1, w2`` are
    ``(n,)`` (the z component). ``k`` is the unit normal from particle 2 to particle 1. Pairs
    with c12.k >= 0 are returned unchanged (they do not collide). The normal restitution of each
    pair is the law's e(|c12.k|) (the same e enters the sliding cap); ``friction`` None is smooth.
    Returns new arrays ``(c1', c2', w1', w2')`` and, with ``return_eta``, eta.
    """
    friction = check_collision_model(particles, restitution, friction)
    c1 = np.array(c1, dtype=float)
    c2 = np.array(c2, dtype=float)
    w1 = np.array(w1, dtype=float)
    w2 = np.array(w2, dtype=float)
    k = np.array(k, dtype=float)
    dim = c1.shape[-1]
    if dim != particles.dim:
        raise ValueError(f"velocities have {dim} components, the particles have dim={particles.dim}")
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
    eta = np.empty(c1.shape[0])
    (_collide_many_3d if dim == 3 else _collide_many_2d)(
        c1, c2, w1, w2, k, particles.diameter, particles.q, restitution.kernel_args(),
        friction.kernel_args(), eta)
    out = (c1, c2, w1, w2)
    if single:
        out = tuple(a[0] for a in out)
        eta = eta[0]
    return out + (eta,) if return_eta else out
