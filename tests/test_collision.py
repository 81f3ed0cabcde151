"""Properties of the corrected collision map (docs/design.md section 3; paper Eqs. 2-12).

Every check runs on ~1000 seeded random approaching pairs, with tolerances at round-off.
Units: m = 1 kg (it cancels), d in m, velocities m/s, spins rad/s.
"""

import math

import numba
import numpy as np
import pytest

from closures import (ConstantRestitution, CoulombFriction, Particles,
                      VelocityDependentRestitution)
from closures.kinetic.collision import collide as _collide
from closures.kinetic.collision import collision_delta_2d, collision_delta_3d

N_PAIRS = 1000
D = 2.0e-3
TOL = 1e-12


def closures_of(dim=3, d=D, q=0.4, mu=0.3, beta0=0.1, e=0.9, e0=None, A=None, Va=None):
    """The closure objects of a parameter set (the constructors validate them)."""
    rest = ConstantRestitution(e) if e is not None else VelocityDependentRestitution(e0, A, Va)
    fric = CoulombFriction.perfectly_rough(beta0) if mu == math.inf else CoulombFriction(mu, beta0)
    return dict(particles=Particles(dim, d, 1.0, q), restitution=rest, friction=fric)


def collide(c1, c2, w1, w2, k, return_eta=False, **params):
    dim = np.shape(c1)[-1]
    return _collide(c1, c2, w1, w2, k, return_eta=return_eta, **closures_of(dim, **params))


def cross(a, b):
    """Cross product; 2D vectors are embedded with z = 0 and 2D spins are z scalars."""
    return np.cross(a, b)


def embed(c, w, dim):
    """3D velocities and spins from their 2D form (z velocity 0, spin along z)."""
    if dim == 3:
        return c, w
    c3 = np.zeros((c.shape[0], 3))
    c3[:, :2] = c
    w3 = np.zeros((c.shape[0], 3))
    w3[:, 2] = w
    return c3, w3


def pairs(dim, seed, spin=1.0, n=N_PAIRS):
    """Random approaching pairs: Gaussian c (m/s), spins with (d/2)|w| ~ spin * |c|."""
    rng = np.random.default_rng(seed)
    c1 = rng.normal(size=(n, dim))
    c2 = rng.normal(size=(n, dim))
    wshape = (n, 3) if dim == 3 else (n,)
    w1 = rng.normal(scale=2.0 * spin / D, size=wshape)
    w2 = rng.normal(scale=2.0 * spin / D, size=wshape)
    k = rng.normal(size=(n, dim))
    k /= np.linalg.norm(k, axis=1, keepdims=True)
    # k points from 2 to 1 and the pair must approach: c12.k < 0
    k *= -np.sign(np.einsum("ij,ij->i", c1 - c2, k))[:, None]
    return c1, c2, w1, w2, k


def contact_velocity(c1, c2, w1, w2, k, dim):
    """g = c12 + (d/2) k x (w1 + w2) (Eq. 6), in 3D form."""
    c1, w1 = embed(c1, w1, dim)
    c2, w2 = embed(c2, w2, dim)
    k3, _ = embed(k, np.zeros(len(k)), dim)
    return c1 - c2 + 0.5 * D * cross(k3, w1 + w2), k3


def energy(c1, c2, w1, w2, q):
    """Kinetic + rotational energy per unit mass, I = q m d^2 / 4."""
    inertia = q * D * D / 4.0
    w1 = np.atleast_2d(w1.T).T if w1.ndim == 1 else w1
    w2 = np.atleast_2d(w2.T).T if w2.ndim == 1 else w2
    return 0.5 * (np.sum(c1 ** 2, 1) + np.sum(c2 ** 2, 1)) + 0.5 * inertia * (
        np.sum(w1 ** 2, 1) + np.sum(w2 ** 2, 1))


CASES = [  # (dim, q, e, mu, beta0): a mix of sliding- and sticking-dominated collisions
    (3, 0.4, 0.9, 0.1, 0.1),
    (3, 0.4, 0.5, 0.6, 0.9),
    (3, 2.0 / 3.0, 0.7, 0.3, -0.5),
    (2, 0.5, 0.9, 0.1, 0.1),
    (2, 0.4, 0.6, 0.6, 0.9),
    (2, 1.0, 0.8, 0.3, -0.5),
]


def run(case, seed=1, spin=1.0, **kw):
    dim, q, e, mu, beta0 = case
    c1, c2, w1, w2, k = pairs(dim, seed, spin)
    params = dict(d=D, q=q, mu=mu, beta0=beta0, e=e)
    params.update(kw)
    new = collide(c1, c2, w1, w2, k, return_eta=True, **params)
    return (c1, c2, w1, w2, k), new


@pytest.mark.parametrize("case", CASES)
def test_linear_momentum(case):
    (c1, c2, *_), (n1, n2, *_) = run(case)
    assert np.max(np.abs((n1 + n2) - (c1 + c2))) <= TOL * np.max(np.abs(c1))


@pytest.mark.parametrize("case", CASES)
def test_angular_momentum_about_contact(case):
    """I w + m (r - r_contact) x c is conserved for EACH particle (impulse acts at contact)."""
    dim, q = case[0], case[1]
    (c1, c2, w1, w2, k), (n1, n2, v1, v2, _) = run(case)
    inertia = q * D * D / 4.0
    k3, _ = embed(k, np.zeros(len(k)), dim)

    def lam(c, w, sign):
        c, w = embed(c, w, dim)
        return inertia * w + cross(sign * 0.5 * D * k3, c)

    scale = D * np.max(np.abs(c1))
    for c, w, n, v, sign in ((c1, w1, n1, v1, 1.0), (c2, w2, n2, v2, -1.0)):
        assert np.max(np.abs(lam(n, v, sign) - lam(c, w, sign))) <= TOL * scale
    total = lam(n1, v1, 1.0) + lam(n2, v2, -1.0) - lam(c1, w1, 1.0) - lam(c2, w2, -1.0)
    assert np.max(np.abs(total)) <= TOL * scale


@pytest.mark.parametrize("case", CASES)
def test_normal_restitution(case):
    dim, e = case[0], case[2]
    (c1, c2, w1, w2, k), (n1, n2, v1, v2, _) = run(case)
    g, k3 = contact_velocity(c1, c2, w1, w2, k, dim)
    gp, _ = contact_velocity(n1, n2, v1, v2, k, dim)
    gn, gpn = np.sum(g * k3, 1), np.sum(gp * k3, 1)
    assert np.max(np.abs(gpn + e * gn)) <= TOL * np.max(np.abs(g))


def expected_beta(g, k3, q, e, mu, beta0):
    """beta = beta0 (sticking) or beta_f = -1 + mu (1+q)/q (1+e) cot(theta) (sliding), Eq. 11."""
    gn = np.sum(g * k3, 1)
    gt = np.linalg.norm(g - gn[:, None] * k3, axis=1)
    beta_f = -1.0 + mu * (1.0 + q) / q * (1.0 + e) * np.abs(gn) / gt
    sliding = beta_f < beta0  # theta > theta_c  <=>  beta_f < beta0 (continuity, Eq. 12)
    return np.where(sliding, beta_f, beta0), sliding


@pytest.mark.parametrize("case", CASES)
def test_tangential_restitution(case):
    dim, q, e, mu, beta0 = case
    (c1, c2, w1, w2, k), (n1, n2, v1, v2, _) = run(case)
    g, k3 = contact_velocity(c1, c2, w1, w2, k, dim)
    gp, _ = contact_velocity(n1, n2, v1, v2, k, dim)
    gt = g - np.sum(g * k3, 1)[:, None] * k3
    gpt = gp - np.sum(gp * k3, 1)[:, None] * k3
    beta, sliding = expected_beta(g, k3, q, e, mu, beta0)
    assert 0.05 < sliding.mean() < 0.95, "case must exercise both sticking and sliding"
    assert np.max(np.abs(gpt + beta[:, None] * gt)) <= TOL * np.max(np.abs(g))


@pytest.mark.parametrize("case", CASES)
def test_coulomb_bound(case):
    """|J_t| <= mu |J_n|, with equality exactly for sliding collisions."""
    dim, q, e, mu, beta0 = case
    (c1, c2, w1, w2, k), (n1, *_rest) = run(case)
    g, k3 = contact_velocity(c1, c2, w1, w2, k, dim)
    j, _ = embed(n1 - c1, np.zeros(len(k)), dim)  # impulse on particle 1 per unit mass
    jn = np.abs(np.sum(j * k3, 1))
    jt = np.linalg.norm(j - np.sum(j * k3, 1)[:, None] * k3, axis=1)
    _, sliding = expected_beta(g, k3, q, e, mu, beta0)
    assert np.all(jt <= mu * jn * (1.0 + TOL))
    assert np.max(np.abs(jt[sliding] - mu * jn[sliding]) / jn[sliding]) <= TOL
    assert np.all(jt[~sliding] < mu * jn[~sliding])


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("spin", [0.1, 1.0, 5.0])
def test_energy_never_increases(case, spin):
    dim, q = case[0], case[1]
    (c1, c2, w1, w2, _), (n1, n2, v1, v2, _) = run(case, spin=spin)
    e_old, e_new = energy(c1, c2, w1, w2, q), energy(n1, n2, v1, v2, q)
    assert np.all(e_new - e_old <= TOL * e_old)
    assert np.mean(e_new < e_old) > 0.99  # and it does dissipate for e < 1


@pytest.mark.parametrize("dim,q", [(3, 0.4), (3, 2.0 / 3.0), (2, 0.5), (2, 1.0)])
@pytest.mark.parametrize("mu", [math.inf, 1e9])
def test_perfectly_rough_elastic_conserves_energy(dim, q, mu):
    (c1, c2, w1, w2, k), (n1, n2, v1, v2, eta) = run((dim, q, 1.0, mu, 1.0))
    e_old, e_new = energy(c1, c2, w1, w2, q), energy(n1, n2, v1, v2, q)
    assert np.max(np.abs(e_new - e_old) / e_old) <= TOL
    assert np.allclose(eta, q / (1.0 + q), rtol=0.0, atol=0.0)  # all sticking, beta = 1
    assert np.max(np.abs(v1 - w1)) > 1.0  # spins did change


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("mu,beta0", [(0.0, 0.5), (0.7, -1.0)])
def test_frictionless_leaves_spins_unchanged(case, mu, beta0):
    dim, q, e = case[:3]
    (c1, c2, w1, w2, k), (n1, n2, v1, v2, eta) = run((dim, q, e, mu, beta0))
    assert np.array_equal(v1, w1) and np.array_equal(v2, w2)
    assert np.all(eta == 0.0)
    # and only the normal velocity changes: Dc = -(1+e)/2 (c12.k) k
    dc = -(1.0 + e) / 2.0 * np.einsum("ij,ij->i", c1 - c2, k)[:, None] * k
    assert np.max(np.abs(n1 - c1 - dc)) <= TOL * np.max(np.abs(c1))


@pytest.mark.parametrize("dim", [2, 3])
def test_velocity_dependent_e(dim):
    """e(v) = e0 [1 - A exp(-(v/Va)^2)] per pair from v = |c12.k| (Eq. 1), SI units."""
    e0, A, Va = 0.9, 0.4, math.sqrt(0.02)
    case = (dim, 0.4, None, 0.3, 0.1)
    (c1, c2, w1, w2, k), (n1, n2, v1, v2, _) = run(case, e=None, e0=e0, A=A, Va=Va)
    g, k3 = contact_velocity(c1, c2, w1, w2, k, dim)
    gp, _ = contact_velocity(n1, n2, v1, v2, k, dim)
    gn, gpn = np.sum(g * k3, 1), np.sum(gp * k3, 1)
    e = e0 * (1.0 - A * np.exp(-(gn / Va) ** 2))
    assert np.ptp(e) > 0.1  # the pairs span the speed range where e varies
    assert np.max(np.abs(gpn + e * gn)) <= TOL * np.max(np.abs(g))
    gt = g - gn[:, None] * k3
    gpt = gp - gpn[:, None] * k3
    beta, _ = expected_beta(g, k3, 0.4, e, 0.3, 0.1)
    assert np.max(np.abs(gpt + beta[:, None] * gt)) <= TOL * np.max(np.abs(g))


@pytest.mark.parametrize("case", [c for c in CASES if c[0] == 2 and c[1] <= 2.0 / 3.0])
def test_2d_is_the_embedded_3d_map(case):
    dim, q, e, mu, beta0 = case
    c1, c2, w1, w2, k = pairs(2, 7)
    p = dict(d=D, q=q, mu=mu, beta0=beta0, e=e)
    n1, n2, v1, v2 = collide(c1, c2, w1, w2, k, **p)
    C1, W1 = embed(c1, w1, 2)
    C2, W2 = embed(c2, w2, 2)
    K, _ = embed(k, np.zeros(len(k)), 2)
    N1, N2, V1, V2 = collide(C1, C2, W1, W2, K, **p)
    assert np.max(np.abs(N1[:, :2] - n1)) <= TOL and np.all(N1[:, 2] == 0.0)
    assert np.max(np.abs(V1[:, 2] - v1)) <= TOL * np.max(np.abs(w1))
    assert np.all(V1[:, :2] == 0.0) and np.all(V2[:, :2] == 0.0)


def test_receding_pairs_are_unchanged():
    c1, c2, w1, w2, k = pairs(3, 3)
    n1, n2, v1, v2 = collide(c1, c2, w1, w2, -k, d=D, q=0.4, mu=0.5, beta0=0.3, e=0.8)
    assert np.array_equal(n1, c1) and np.array_equal(v2, w2)


def test_single_pair_and_njit_callers():
    """The scalar kernels are callable from other compiled code (as a DSMC would)."""
    c1, c2, w1, w2, k = pairs(3, 5, n=1)
    n1, n2, v1, v2 = collide(c1[0], c2[0], w1[0], w2[0], k[0], d=D, q=0.4, mu=0.3,
                             beta0=0.2, e=0.85)
    fric = CoulombFriction(0.3, 0.2).kernel_args()

    @numba.njit
    def caller(c12, w12, kk):
        r = collision_delta_3d(c12[0], c12[1], c12[2], w12[0], w12[1], w12[2],
                               kk[0], kk[1], kk[2], D, 0.4, 0.85, fric)
        return r[0], r[1], r[2], r[3], r[4], r[5]

    r = caller(c1[0] - c2[0], w1[0] + w2[0], k[0])
    assert np.allclose(n1 - c1[0], r[:3], rtol=0, atol=1e-15)
    assert np.allclose(v1 - w1[0], r[3:], rtol=0, atol=1e-12)

    @numba.njit
    def caller2d(x, y, wz, kx, ky):
        return collision_delta_2d(x, y, wz, kx, ky, D, 0.5, 0.85, fric)

    assert len(caller2d(-1.0, 0.2, 30.0, 1.0, 0.0)) == 4


@pytest.mark.parametrize("kw,name", [
    (dict(e=0.0), "e (normal"), (dict(e=1.2), "e (normal"), (dict(mu=-0.1), "mu"),
    (dict(beta0=1.5), "beta0"), (dict(beta0=-1.01), "beta0"), (dict(q=0.7), "q"),
    (dict(q=0.0), "q"), (dict(d=0.0), "diameter"), (dict(e=None, e0=0.9, A=1.0, Va=0.1), "A"),
    (dict(e=None, e0=0.9, A=0.4, Va=0.0), "Va"), (dict(e=None, e0=1.5, A=0.4, Va=0.1), "e0"),
])
def test_invalid_parameters_raise(kw, name):
    c1, c2, w1, w2, k = pairs(3, 1, n=3)
    p = dict(d=D, q=0.4, mu=0.3, beta0=0.1, e=0.9)
    p.update(kw)
    with pytest.raises(ValueError, match=name.replace("(", r"\(")):
        collide(c1, c2, w1, w2, k, **p)


def test_q_range_depends_on_dimension():
    c1, c2, w1, w2, k = pairs(2, 1, n=3)
    collide(c1, c2, w1, w2, k, d=D, q=1.0, mu=0.3, beta0=0.1, e=0.9)  # a ring: allowed in 2D
    with pytest.raises(ValueError, match="q"):
        collide(c1, c2, w1, w2, k, d=D, q=1.01, mu=0.3, beta0=0.1, e=0.9)


def test_missing_restitution_is_refused():
    c1, c2, w1, w2, k = pairs(3, 1, n=3)
    with pytest.raises(TypeError, match="restitution"):
        _collide(c1, c2, w1, w2, k, particles=Particles(3, D, 1.0), restitution=None)


def test_non_unit_normal_raises():
    c1, c2, w1, w2, k = pairs(3, 1, n=3)
    with pytest.raises(ValueError, match="unit"):
        collide(c1, c2, w1, w2, 2.0 * k, d=D, q=0.4, mu=0.3, beta0=0.1, e=0.9)
