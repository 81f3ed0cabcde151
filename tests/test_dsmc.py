"""DSMC of homogeneous cooling against exact invariants, Haff's law with its Sonine
correction, and the kinetic theory's initial rates (closed forms and exact closures)."""

import math

import numpy as np
import pytest

from closures import (ClassicalKT, ConstantRestitution, CoulombFriction, ModelII, Particles,
                      VelocityDependentRestitution)
from closures.kinetic.dsmc_formulas import enskog_collision_frequency, sonine_a2_van_noije_ernst
from continuum.dsmc import simulate

TH0 = 2.5e-3
PHI = 0.2


def particles(dim, q=None):
    return Particles(dim=dim, diameter=2e-3, density=7800.0, q=q)


@pytest.mark.parametrize("dim", [2, 3])
def test_elastic_smooth_conserves_energy(dim):
    p = particles(dim)
    om = enskog_collision_frequency(p, PHI, TH0)
    r = simulate(p, ConstantRestitution(1.0), None, phi=PHI, theta_t0=TH0,
                 t_eval=np.linspace(0, 50 / om, 6), n_particles=4000, seed=3)
    assert r.info["collisions"] > 90_000
    np.testing.assert_allclose(r.theta_t, TH0, rtol=1e-12, atol=0)
    assert np.all(r.theta_r == 0.0)


@pytest.mark.parametrize("dim", [2, 3])
def test_collision_rate_is_enskog(dim):
    """Collisions per particle over a short time = Enskog frequency (KT time = DSMC time)."""
    p = particles(dim)
    om = enskog_collision_frequency(p, PHI, TH0)
    tau = 0.2 / om
    n = 100_000
    r = simulate(p, ConstantRestitution(1.0), None, phi=PHI, theta_t0=TH0, t_eval=[0, tau],
                 n_particles=n, seed=5)
    expected = 0.5 * n * om * tau  # collisions (two particles each)
    assert abs(r.collisions[-1] - expected) < 4 * math.sqrt(expected)


@pytest.mark.parametrize("dim,e", [(3, 0.5), (2, 0.5)])
def test_haff_law_with_sonine_correction(dim, e):
    """After the transient, 1/sqrt(Theta_T) grows linearly at rate B/2 with
    B = B_Maxwell (1 + 3 a2/16), a2 of van Noije & Ernst (1998)."""
    p = particles(dim)
    rest = ConstantRestitution(e)
    b_max = ClassicalKT(p, rest).haff_coefficient(PHI)
    t_end = 2 * 30.0 / math.sqrt(TH0) / b_max  # three decades of Haff cooling
    t = np.linspace(0, t_end, 200)
    r = simulate(p, rest, None, phi=PHI, theta_t0=TH0, t_eval=t, n_particles=200_000, seed=1)
    late = r.collisions_per_particle > 10
    b = 2 * np.polyfit(t[late], r.theta_t[late] ** -0.5, 1)[0]
    a2 = float(sonine_a2_van_noije_ernst(e, dim))
    assert b / b_max - 1 > 0.5 * 3 * a2 / 16  # the correction is seen ...
    # ... and is the right one (seed-to-seed spread of b/b_max: about 2e-3)
    assert b / b_max == pytest.approx(1 + 3 * a2 / 16, abs=4e-3)
    # DSMC's a2 sits 5-15 % below the first Sonine approximation at e = 0.5
    assert r.a2[late].mean() == pytest.approx(a2, rel=0.2)


def test_sonine_a2_formula():
    """van Noije-Ernst a2: zero at e = 1 and e = 1/sqrt(2), negative in between."""
    for d in (2, 3):
        assert sonine_a2_van_noije_ernst(1.0, d) == 0.0
        assert abs(sonine_a2_van_noije_ernst(2 ** -0.5, d)) < 1e-15
        assert sonine_a2_van_noije_ernst(0.9, d) < 0 < sonine_a2_van_noije_ernst(0.5, d)
    assert sonine_a2_van_noije_ernst(0.9, 3) == pytest.approx(
        16 * 0.1 * (1 - 1.62) / (9 + 72 - 0.9 * 17 + 30 * 0.1 * 0.81))


def _initial_slopes(p, rest, fric, theta_t0, theta_r0, closure, n_rep=24, n=20_000):
    om = enskog_collision_frequency(p, PHI, theta_t0)
    tau = 0.05 / om
    st, sr = [], []
    for s in range(n_rep):
        r = simulate(p, rest, fric, phi=PHI, theta_t0=theta_t0, theta_r0=theta_r0,
                     t_eval=[0, tau], n_particles=n, seed=100 + s, closure=closure)
        st.append((r.theta_t[1] - theta_t0) / tau)
        sr.append((r.theta_r[1] - theta_r0) / tau)
    st, sr = np.array(st), np.array(sr)
    return st.mean(), st.std(ddof=1) / math.sqrt(n_rep), sr.mean(), sr.std(ddof=1) / math.sqrt(n_rep)


SLOPE_CASES = [
    (2, 0.4, "const", "paper"), (3, 0.4, "const", "paper"),
    (2, 0.4, "e(v)", "exact"), (3, 0.4, "e(v)", "exact"), (3, 0.4, "e(v)", "paper"),
]


@pytest.mark.parametrize("dim,q,rest,closure", SLOPE_CASES)
def test_initial_slopes_match_kinetic_theory(dim, q, rest, closure):
    """From a Maxwellian start dTheta/dt equals the Maxwellian closures: the paper's closed
    forms for the paper's collision rule, the exact closure for the per-collision e(v)."""
    p = particles(dim, q)
    fric = CoulombFriction(0.6, 0.1)
    th_r0 = 0.4e-3
    theta = 2e-3  # e(v) matters here: Theta ~ Va^2/10
    r = ConstantRestitution(0.9) if rest == "const" else VelocityDependentRestitution()
    model = ModelII(p, r, fric, closure=closure)
    mt, st, mr, sr = _initial_slopes(p, r, fric, theta, th_r0, closure)
    dt, dr = model.rates(PHI, theta, th_r0)
    # 4 s.e. plus 1 %: the distribution departs from the Maxwellian within the short window
    assert abs(mt - dt) < 4 * st + 0.01 * abs(dt), (mt, st, dt)
    assert abs(mr - dr) < 4 * sr + 0.01 * abs(dr), (mr, sr, dr)


def test_exact_and_paper_rules_differ_where_the_closures_do():
    p = particles(3)
    fric = CoulombFriction(0.1, 0.1)
    rest = VelocityDependentRestitution()
    th = 1e-4
    ex = ModelII(p, rest, fric, closure="exact").rates(PHI, th, 0.0)[1]
    pa = ModelII(p, rest, fric, closure="paper").rates(PHI, th, 0.0)[1]
    assert abs(ex / pa - 1) > 0.2  # Gamma_R differs by > 20 % at low temperature


def test_seeded_reproducible():
    p = particles(2, 0.4)
    kw = dict(phi=PHI, theta_t0=TH0, theta_r0=1e-3, t_eval=[0, 0.01, 0.02],
              n_particles=3000)
    args = (p, VelocityDependentRestitution(), CoulombFriction(0.6, 0.1))
    a, b = simulate(*args, seed=7, **kw), simulate(*args, seed=7, **kw)
    c = simulate(*args, seed=8, **kw)
    for f in ("theta_t", "theta_r", "a2", "collisions"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f))
    assert not np.array_equal(a.theta_t, c.theta_t)


def test_max_collisions_stops_early():
    p = particles(3)
    r = simulate(p, ConstantRestitution(0.9), None, phi=PHI, theta_t0=TH0, t_eval=[0, 1.0, 2.0],
                 n_particles=1000, max_collisions=500)
    assert not r.info["complete"] and np.isnan(r.theta_t[-1]) and r.collisions[-1] == -1


@pytest.mark.parametrize("kw,name", [
    (dict(phi=0.9), "phi"), (dict(theta_t0=-1.0), "theta_t0"), (dict(theta_r0=-1.0), "theta_r0"),
    (dict(n_particles=1), "n_particles"), (dict(n_particles=2.5), "n_particles"),
    (dict(seed=-1), "seed"), (dict(closure="approx"), "closure"),
    (dict(t_eval=[1.0, 0.5]), "t_eval"), (dict(t_eval=[-1.0]), "t_eval"),
    (dict(max_collisions=0), "max_collisions"),
])
def test_bad_input(kw, name):
    args = dict(phi=PHI, theta_t0=TH0, theta_r0=0.0, t_eval=[0.0, 0.1], n_particles=100)
    args.update(kw)
    with pytest.raises(ValueError, match=name):
        simulate(particles(3), ConstantRestitution(0.9), None, **args)
