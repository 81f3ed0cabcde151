"""Model II with first-Sonine cumulants (closures.kinetic.sonine, closures.sonine_model).

Independent references: Model II's closed forms (19), (20); the smooth-sphere Sonine results
(the cooling rate's factor 1 + 3 a2/16 and the collision frequency's 1 - a2/16, van Noije &
Ernst's a2 of the HCS); the elastic, perfectly rough gas (equilibrium at Theta_R = Theta_T, a
symmetric, non-positive linearised collision operator); and the package's DSMC.
"""

import math

import numpy as np
import pytest

from closures import ConstantRestitution, CoulombFriction, ModelII, Particles
from closures.errors import ComputationError
from closures.kinetic.dsmc_formulas import enskog_collision_frequency, sonine_a2_van_noije_ernst
from closures.kinetic.sonine import sonine_mc
from closures.sonine_model import REGISTRY, ModelIISonine
from continuum.dsmc import simulate
from continuum.homogeneous import cool

Z = 4.0
SPHERES = Particles(3, 1e-3, 1000.0, 0.4)
HCS_FRICTION = CoulombFriction(0.6, 0.995)  # the reference free cooling of the issue (3D, q = 0.4)
SMALL = dict(n_samples=200_000, n_lam=10)  # a cheap table


def test_zero_cumulants_are_model_ii_exactly():
    m = ModelIISonine(SPHERES, ConstantRestitution(0.9), HCS_FRICTION, **SMALL)
    ref = ModelII(SPHERES, ConstantRestitution(0.9), HCS_FRICTION)
    for th_t, th_r in ((1.0, 0.9), (2e-3, 5e-4), (0.3, 3.0)):
        assert m.rates(0.05, th_t, th_r) == ref.rates(0.05, th_t, th_r)
        r = m.cumulant_rates(0.05, th_t, th_r, (0.0, 0.0, 0.0, 0.0))
        np.testing.assert_allclose(r[:2], ref.rates(0.05, th_t, th_r), rtol=1e-13)
    # a cumulant changes them
    assert m.rates(0.05, 1.0, 0.9, (0.0, 0.1, 0.0, 0.0)) != ref.rates(0.05, 1.0, 0.9)


@pytest.mark.parametrize("dim", [2, 3])
def test_sampled_maxwellian_rates_are_the_closed_forms(dim):
    """The Sonine sampler's own Maxwellian energy rates are Eqs. (19), (20) / (22), (23)."""
    p = Particles(dim, 1e-3, 1000.0, 0.4)
    rest, fric, lam = ConstantRestitution(0.8), CoulombFriction(0.3, 0.5), 1.3
    r = sonine_mc(p, rest, fric, lam=lam, n_samples=400_000, seed=3)
    b_t, b_r = ModelII(p, rest, fric).brackets(lam)
    c_n, c_t = (12.0, 48.0) if dim == 3 else (4.0, 16.0)
    # E[d(c^2)] = 2 Gamma_T/(K c_n), E[d(I w^2/m)] = 2 Gamma_R/(K c_n)
    ref_t = -2.0 * ((1 - 0.64) + (c_t / c_n) * b_t)
    ref_r = -2.0 * (c_t / c_n) * b_r
    assert abs(r.mean[1, 0] - ref_t) < Z * r.se[1, 0]
    assert abs(r.mean[2, 0] - ref_r) < Z * r.se[2, 0]
    assert r.mean[0, 0] == 2.0


@pytest.mark.parametrize("dim", [2, 3])
def test_smooth_limit_is_van_noije_ernst(dim):
    """Smooth spheres/disks: the cooling rate grows by 3 a2/16 and the collision frequency falls
    by a2/16 (Brilliantov & Poeschel), and the linear HCS a2 is van Noije & Ernst's (1998)."""
    p = Particles(dim, 1e-3, 1000.0, 0.4)
    e = 0.5
    r = sonine_mc(p, ConstantRestitution(e), None, lam=1.0, n_samples=2_000_000, seed=5)
    assert r.mean[1, 0] == pytest.approx(-2.0 * (1 - e * e), rel=Z * r.se[1, 0] / 1.5)
    ratio, se = r.mean[1, 1] / r.mean[1, 0], r.se[1, 1] / abs(r.mean[1, 0])
    assert abs(ratio - 3.0 / 16.0) < Z * se
    assert abs(r.mean[0, 1] / 2.0 + 1.0 / 16.0) < Z * r.se[0, 1] / 2.0
    m = ModelIISonine(p, ConstantRestitution(e), None, n_samples=2_000_000, n_lam=4, seed=5)
    a2 = m.hcs(linear=True).a20
    assert a2 == pytest.approx(float(sonine_a2_van_noije_ernst(e, dim)), rel=0.03)


def _sonine_operator(r, dim, ql):
    """M_ij = E_rate[d phi_i (phi_j(1) + phi_j(2))] for phi = S2(x), S2(y), S1(x)S1(y), (3/20) P
    from the moment rows of :func:`sonine_mc` (closures.kinetic.sonine), and a bound on its
    standard errors."""
    nd, nr = float(dim), 3.0 if dim == 3 else 1.0
    rows = np.array([
        [0, -(nd + 2) / 4, 0, 1 / 8, 0, 0, 0],
        [0, 0, -(nr + 2) / (4 * ql), 0, 1 / (8 * ql * ql), 0, 0],
        [0, -nr / 4, -nd / (4 * ql), 0, 0, 1 / (4 * ql), 0],
        [0, 0, 0, 0, 0, -0.05 / ql, 0.15 / ql],
    ])
    return rows @ r.mean[:, 1:], np.abs(rows) @ r.se[:, 1:]


def test_elastic_perfectly_rough_gas_is_in_equilibrium_and_reversible():
    """e = 1, beta = 1: energy is conserved in every collision, the Maxwellian at Theta_R =
    Theta_T is stationary (every fourth moment's rate vanishes) and the linearised operator is
    symmetric and non-positive (detailed balance of a reversible collision)."""
    q = SPHERES.q
    r = sonine_mc(SPHERES, ConstantRestitution(1.0), CoulombFriction.perfectly_rough(1.0),
                  lam=1.0 / q, n_samples=1_500_000, seed=7)
    np.testing.assert_allclose(r.mean[1] + r.mean[2], 0.0, atol=1e-11)
    for k in range(1, 7):
        assert abs(r.mean[k, 0]) < Z * r.se[k, 0] + 1e-12
    m, se = _sonine_operator(r, 3, 1.0)
    assert np.all(np.abs(m - m.T) < Z * (se + se.T) / 2 + 1e-12)
    eig = np.linalg.eigvalsh(0.5 * (m + m.T))
    assert np.all(eig < Z * se.max()) and eig.min() < -0.5


def test_hcs_ratio_against_dsmc():
    """The issue's reference free cooling (3D, phi = 0.05, e = 0.9, mu = 0.6, beta0 = 0.995):
    the Sonine HCS ratio and cumulants against DSMC, closer than Model II's 0.955."""
    rest = ConstantRestitution(0.9)
    m = ModelIISonine(SPHERES, rest, HCS_FRICTION, **SMALL)
    hcs = m.hcs()
    mii = ModelII(SPHERES, rest, HCS_FRICTION).asymptotic_lam() * SPHERES.q
    om = enskog_collision_frequency(SPHERES, 0.05, 1.0)
    t = np.concatenate(([0.0], np.geomspace(1.0 / om, 1e5 / om, 120)))
    n = 30_000
    d = simulate(SPHERES, rest, HCS_FRICTION, phi=0.05, theta_t0=1.0, theta_r0=0.94, t_eval=t,
                 n_particles=n, seed=11, max_collisions=35 * n)
    late = np.isfinite(d.theta_t) & (d.collisions_per_particle > 15)
    assert late.sum() > 20
    ratio = np.mean(d.theta_r[late] / d.theta_t[late])
    assert abs(hcs.ratio - ratio) < 0.006 < abs(mii - ratio) - 0.01  # DSMC ~0.936, Model II 0.955
    assert hcs.a02 == pytest.approx(np.mean(d.a2_r[late]), abs=0.015)
    assert hcs.a11 == pytest.approx(np.mean(d.a11[late]), abs=0.012)
    assert hcs.a_cw == pytest.approx(np.mean(d.a_cw[late]), abs=0.012)
    assert abs(hcs.a20) < 0.01 and abs(np.mean(d.a2[late])) < 0.01
    # the evolved ODE ends at the same HCS
    res = cool(m, 0.05, 1.0, t[-1], theta_r0=1.0, rtol=1e-9, atol=1e-11)
    assert res.theta_r[-1] / res.theta_t[-1] == pytest.approx(hcs.ratio, abs=1e-5)
    np.testing.assert_allclose(res.cumulants[:, -1], hcs[2:], atol=1e-5)


def test_registry_and_bad_input():
    assert REGISTRY.get("model-ii-sonine") is ModelIISonine
    m = ModelIISonine(SPHERES, ConstantRestitution(0.9), HCS_FRICTION, **SMALL)
    with pytest.raises(ValueError, match="cumulants"):
        m.rates(0.05, 1.0, 1.0, (0.1, 0.0))
    with pytest.raises(ValueError, match="cumulants"):
        m.cumulant_rates(0.05, 1.0, 1.0, (0.0, -1.5, 0.0, 0.0))
    with pytest.raises(ValueError, match="theta_r"):
        cool(m, 0.05, 1.0, 1.0, theta_r0=0.0)
    with pytest.raises(ValueError, match="cumulants0"):
        cool(ModelII(SPHERES, ConstantRestitution(0.9), HCS_FRICTION), 0.05, 1.0, 1.0, cumulants0=(0, 0, 0, 0))
    with pytest.raises(ValueError, match="homogeneous level"):
        m.kernel_args()
    with pytest.raises(ComputationError, match="lam"):
        m.cumulant_rates(0.05, 1.0, 40.0, (0.0, 0.0, 0.0, 0.0))  # lam = 100 > lam_max
    for kw, name in ((dict(n_samples=1), "n_samples"), (dict(n_lam=2), "n_lam"), (dict(lam_max=-1.0), "lam_max"),
                     (dict(x_range=(1.0, 0.0)), "x_range"), (dict(closure="maxwell"), "closure"),
                     (dict(seed=-1), "seed")):
        with pytest.raises(ValueError, match=name):
            ModelIISonine(SPHERES, ConstantRestitution(0.9), HCS_FRICTION, **kw)
    with pytest.raises(ValueError, match="lam"):
        sonine_mc(SPHERES, ConstantRestitution(0.9), HCS_FRICTION, lam=-1.0)
    with pytest.raises(ValueError, match="seed"):
        sonine_mc(SPHERES, ConstantRestitution(0.9), HCS_FRICTION, lam=1.0, seed=2 ** 40)
    with pytest.raises(ValueError, match="phi"):
        m.cumulant_rates(0.9, 1.0, 1.0, (0.0, 0.0, 0.0, 0.0))
    assert math.isfinite(m.cumulant_rates(0.05, 1.0, 1.0, (0.0, 0.0, 0.0, 0.0))[2])
