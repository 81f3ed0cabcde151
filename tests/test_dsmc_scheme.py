"""The DSMC scheme's parts: its random numbers (xoshiro256+ seeded by SplitMix64) and its
majorant (acceptance 1/sqrt(2) for a Maxwellian, counts recorded per output time)."""

import math

import numba
import numpy as np
import pytest

from closures import ConstantRestitution, CoulombFriction, Particles, VelocityDependentRestitution
from closures.kinetic.dsmc_formulas import enskog_collision_frequency
from continuum.dsmc.rng import seed_state, uniform
from continuum.dsmc import simulate

MASK = (1 << 64) - 1


def _splitmix_reference(seed):
    """SplitMix64 (Steele, Lea & Flood 2014) in Python integers: the first four outputs."""
    x, out = seed, []
    for _ in range(4):
        x = (x + 0x9E3779B97F4A7C15) & MASK
        z = x
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
        out.append(z ^ (z >> 31))
    return out


def _xoshiro_reference(s, n):
    """xoshiro256+ (Blackman & Vigna) in Python integers, top 53 bits as a double."""
    s, out = list(s), []
    for _ in range(n):
        r = (s[0] + s[3]) & MASK
        t = (s[1] << 17) & MASK
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = ((s[3] << 45) | (s[3] >> 19)) & MASK
        out.append((r >> 11) * 2.0 ** -53)
    return out


@numba.njit
def _draw(state, n):
    out = np.empty(n)
    for i in range(n):
        out[i] = uniform(state)
    return out


def test_seeding_is_splitmix64():
    # the published first output of SplitMix64 from state 0
    assert int(seed_state(0)[0]) == 0xE220A8397B1DCDAF
    for seed in (1, 12345, 2 ** 63 - 1):
        assert [int(x) for x in seed_state(seed)] == _splitmix_reference(seed)


def test_uniform_matches_the_reference_generator():
    state = seed_state(7)
    ref = _xoshiro_reference([int(x) for x in state], 1000)
    np.testing.assert_array_equal(_draw(state, 1000), np.array(ref))


def test_uniform_moments():
    x = _draw(seed_state(3), 2_000_000)
    assert x.min() >= 0.0 and x.max() < 1.0
    n = x.size
    assert abs(x.mean() - 0.5) < 4 * math.sqrt(1 / 12 / n)
    assert abs(np.mean(x * x) - 1 / 3) < 4 * math.sqrt(4 / 45 / n)
    assert abs(np.corrcoef(x[:-1], x[1:])[0, 1]) < 4 / math.sqrt(n)
    counts = np.bincount((x * 64).astype(int), minlength=64)
    chi2 = np.sum((counts - n / 64) ** 2 / (n / 64))
    assert chi2 < 63 + 6 * math.sqrt(2 * 63)


@pytest.mark.parametrize("dim", [2, 3])
def test_acceptance_of_a_maxwellian_is_one_over_root_two(dim):
    """Majorant |c_i| + |c_j|: acceptance <|c12|>/(2 <|c|>) = 1/sqrt(2) in 2D and 3D."""
    p = Particles(dim=dim, diameter=2e-3, density=7800.0)
    om = enskog_collision_frequency(p, 0.2, 2.5e-3)
    r = simulate(p, ConstantRestitution(1.0), None, phi=0.2, theta_t0=2.5e-3,
                 t_eval=[0.0, 2.0 / om], n_particles=20_000, seed=11)
    acc = r.info["acceptance"]
    se = math.sqrt(acc * (1 - acc) / r.info["candidates"])
    assert abs(acc - 2 ** -0.5) < 4 * se + 2e-3, acc
    assert r.info["candidates"] == r.candidates[-1] and r.info["collisions"] == r.collisions[-1]


def test_counts_per_record():
    p = Particles(dim=3, diameter=2e-3, density=7800.0)
    om = enskog_collision_frequency(p, 0.2, 2.5e-3)
    t = np.linspace(0.0, 3.0 / om, 7)
    r = simulate(p, VelocityDependentRestitution(), CoulombFriction(0.6, 0.1), phi=0.2,
                 theta_t0=2.5e-3, theta_r0=1e-3, t_eval=t, n_particles=5000, seed=4)
    assert r.collisions[0] == 0 and r.candidates[0] == 0
    assert np.all(np.diff(r.collisions) > 0) and np.all(np.diff(r.candidates) > 0)
    assert np.all(r.candidates >= r.collisions)
    assert r.info["selection_draws"] >= r.info["candidates"]


def test_seed_range():
    p = Particles(dim=2, diameter=2e-3, density=7800.0)
    kw = dict(phi=0.2, theta_t0=2.5e-3, t_eval=[0.0, 1e-3], n_particles=100)
    simulate(p, ConstantRestitution(0.9), None, seed=2 ** 63 - 1, **kw)
    with pytest.raises(ValueError, match="seed"):
        simulate(p, ConstantRestitution(0.9), None, seed=2 ** 63, **kw)


def test_spins_leave_the_maxwellian_where_model_ii_fails():
    """3D, mu = 0.1, beta0 = 0.995, Theta_R0 = Theta_T0: by ~50 collisions per particle DSMC's
    Theta_R/Theta_T is about 2 (2.0-2.3 over seeds) and its spin Sonine a2_R about 7-10, while
    Model II (Maxwellian spins) stays near 1.07; the start is Maxwellian (a2_R ~ 0)."""
    from closures import ModelII
    from continuum.homogeneous import cool

    p = Particles(dim=3, diameter=2e-3, density=7800.0, q=0.4)
    rest, fric, th0 = ConstantRestitution(0.9), CoulombFriction(0.1, 0.995), 2.5e-3
    om = enskog_collision_frequency(p, 0.2, th0)
    t = np.concatenate(([0.0], np.geomspace(0.01 / om, 400 / om, 40)))
    r = simulate(p, rest, fric, phi=0.2, theta_t0=th0, theta_r0=th0, t_eval=t, n_particles=5000, seed=3)
    m = cool(ModelII(p, rest, fric), 0.2, th0, t[-1], theta_r0=th0, t_eval=t)
    k = int(np.searchsorted(r.collisions_per_particle, 50.0))
    assert 50 <= r.collisions_per_particle[k] < 60
    assert abs(r.a2_r[0]) < 0.1
    assert r.theta_r[k] / r.theta_t[k] > 1.8
    assert m.theta_r[k] / m.theta_t[k] < 1.15
    assert r.a2_r[k] > 4.0
    assert abs(m.theta_t[k] / r.theta_t[k] - 1) < 0.05  # Theta_T is still right
