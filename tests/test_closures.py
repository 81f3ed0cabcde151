"""Closures against closed forms, limits and the paper's own statements."""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import minimize_scalar

from closures import (ChialvoSundaresan, ClassicalKT, ConstantRestitution, CoulombFriction,
                      JenkinsZhang, ModelI, ModelII, Particles, VelocityDependentRestitution,
                      YoonJenkins, radial_distribution)

D, RHO = 2e-3, 7800.0
PARTICLES = [Particles(3, D, RHO), Particles(2, D, RHO), Particles.monolayer_spheres(D, RHO)]
RESTITUTIONS = [ConstantRestitution(0.8), VelocityDependentRestitution()]
THETAS = np.array([1e-5, 1e-3, 2.5e-3, 0.1])


def classical_rate(p, e2factor, phi, theta):
    """dTheta/dt of smooth particles written out independently: -(2 c/N)(1-e^2) phi g0 Theta^1.5/(d sqrt(pi))."""
    c = 12.0 if p.dim == 3 else 4.0
    g0 = (2 - phi) / (2 * (1 - phi) ** 3) if p.dim == 3 else (1 - 7 * phi / 16) / (1 - phi) ** 2
    return -(2 * c / p.dim) * e2factor * phi * g0 * theta ** 1.5 / (p.diameter * math.sqrt(math.pi))


@pytest.mark.parametrize("p", PARTICLES, ids=["3D", "2D-disk", "2D-monolayer"])
@pytest.mark.parametrize("r", RESTITUTIONS, ids=["const", "e(v)"])
@pytest.mark.parametrize("friction", [CoulombFriction(0.0, 0.3), CoulombFriction(0.5, -1.0), None],
                         ids=["mu=0", "beta0=-1", "none"])
def test_frictionless_limit_gives_classical(p, r, friction):
    phi = 0.3
    ref = classical_rate(p, r.dissipation_factor(THETAS), phi, THETAS)
    np.testing.assert_allclose(ClassicalKT(p, r).rates(phi, THETAS)[0], ref, rtol=1e-13)
    for M in (ModelI, ModelII):
        dt, dr = M(p, r, friction).rates(phi, THETAS, 0.7 * THETAS)
        np.testing.assert_allclose(dt, ref, rtol=1e-13)
        np.testing.assert_array_equal(dr, 0.0)


def test_classical_constant_e_factor():
    assert ConstantRestitution(0.7).dissipation_factor(0.3) == pytest.approx(1 - 0.49, rel=1e-15)


@pytest.mark.parametrize("theta", [1e-4, 2e-3, 5e-3, 0.02, 1.0])
@pytest.mark.parametrize("e0,A,va2", [(0.9, 0.4, 0.02), (0.7, 0.9, 0.005)])
def test_velocity_dependent_factor_against_quadrature(theta, e0, A, va2):
    """[1-e^2]_M is the average of 1-e(v)^2 with weight v^3 exp(-v^2/(4 Theta)) (normal relative speed)."""
    r = VelocityDependentRestitution(e0, A, va2 ** 0.5)
    s = math.sqrt(2 * theta)  # std of the normal relative velocity
    w = lambda v: v ** 3 * math.exp(-v * v / (4 * theta))
    num = quad(lambda v: (1 - r.e(v) ** 2) * w(v), 0, 40 * s, epsabs=0, epsrel=1e-13, limit=200)[0]
    den = quad(w, 0, 40 * s, epsabs=0, epsrel=1e-13, limit=200)[0]
    assert r.dissipation_factor(theta) == pytest.approx(num / den, rel=1e-10)


def test_velocity_dependent_restitution_limits():
    r = VelocityDependentRestitution(0.9, 0.4, 0.02 ** 0.5)
    assert r.e(0.0) == pytest.approx(0.9 * 0.6, rel=1e-15)
    assert r.e(1.0) == pytest.approx(0.9, rel=1e-10)
    assert r.dissipation_factor(1e6) == pytest.approx(1 - 0.81, rel=1e-6)
    assert r.dissipation_factor(0.0) == pytest.approx(1 - 0.54 ** 2, rel=1e-15)


@pytest.mark.parametrize("p", PARTICLES, ids=["3D", "2D-disk", "2D-monolayer"])
@pytest.mark.parametrize("mu,beta0", [(0.05, 0.1), (0.6, 0.1), (0.6, 0.9), (3.0, -0.5)])
def test_model_I_lambda_zeroes_gamma_r(p, mu, beta0):
    m = ModelI(p, ConstantRestitution(0.9), CoulombFriction(mu, beta0))
    assert m.lam > 0
    th = 3e-3
    dt, dr = ModelII(p, ConstantRestitution(0.9), CoulombFriction(mu, beta0)).rates(0.2, th, p.q * m.lam * th)
    assert abs(dr) < 1e-12 * abs(dt)
    # Gamma_R changes sign there: rotation gains below lam, loses above.
    m2 = ModelII(p, ConstantRestitution(0.9), CoulombFriction(mu, beta0))
    assert m2.rates(0.2, th, 0.9 * p.q * m.lam * th)[1] > 0 > m2.rates(0.2, th, 1.1 * p.q * m.lam * th)[1]


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("e,b,q", [(0.9, 0.1, 0.4), (0.5, 0.7, 0.5), (0.99, -0.4, 0.25), (1.0, 1.0, 0.4)])
def test_all_sticking_limit_constant_beta(dim, e, b, q):
    """Large mu: 1 - e_eff^2 = 1 - e^2 + 2q(1-b^2)/(1+2q-b) in 3D, half the added term in 2D."""
    p = Particles(dim, D, RHO, q)
    m = ModelI(p, ConstantRestitution(e), CoulombFriction(1e7, b))
    added = 2 * q * (1 - b * b) / (1 + 2 * q - b) * (1.0 if dim == 3 else 0.5)
    assert m.dissipation_coefficient(1e-3) == pytest.approx(1 - e * e + added, rel=1e-6, abs=1e-12)


def test_model_II_asymptotic_ratio_matches_huthmann_zippelius():
    """All-sticking 3D: Theta_R/Theta_T -> r with B r^2 + (C - A) r - B = 0 (Huthmann-Zippelius constant beta)."""
    e, b, q = 0.9, 0.1, 0.4
    eta = (1 + b) * q / (2 * (1 + q))
    A, B, C = (1 - e * e) / 4 + eta * (1 - eta), eta * eta / q, eta / q * (1 - eta / q)
    r = (-(C - A) + math.sqrt((C - A) ** 2 + 4 * B * B)) / (2 * B)
    m = ModelII(Particles(3, D, RHO, q), ConstantRestitution(e), CoulombFriction(1e8, b))
    assert q * m.asymptotic_lam() == pytest.approx(r, rel=1e-6)


@pytest.mark.parametrize("p", PARTICLES, ids=["3D", "2D-disk", "2D-monolayer"])
def test_rates_vectorised_equal_scalar(p):
    m = ModelII(p, VelocityDependentRestitution(), CoulombFriction(0.4, 0.2))
    tt, tr = np.meshgrid(THETAS, [0.0, 1e-4, 2e-3])
    vt, vr = m.rates(0.25, tt, tr)
    for i in np.ndindex(tt.shape):
        st, sr = m.rates(0.25, float(tt[i]), float(tr[i]))
        assert vt[i] == pytest.approx(st, rel=1e-14) and vr[i] == pytest.approx(sr, rel=1e-14, abs=0)


def test_perfectly_rough_elastic_brackets_conserve_energy():
    for dim in (2, 3):
        p = Particles(dim, D, RHO)
        m = ModelII(p, ConstantRestitution(1.0), CoulombFriction(1e8, 1.0))
        for ratio in (0.0, 0.3, 1.0, 4.0):
            th = 2e-3
            dt, dr = m.rates(0.2, th, ratio * th)
            scale = abs(m.rates(0.2, th, 0.0)[0])  # the exchange rate's magnitude
            assert scale > 0
            assert abs((dim / 2) * dt + (p.n_rot / 2) * dr) < 1e-12 * scale


# -- the paper's own statements -------------------------------------------------------
def fit_e_eff(M, mu, e=0.9):
    return M(Particles(3, D, RHO), ConstantRestitution(e), CoulombFriction(mu, 0.1)).e_eff


def test_jz_and_yj_exceed_one_above_mu_04():
    for M in (JenkinsZhang, YoonJenkins):
        assert fit_e_eff(M, 0.3) < 1.0
        assert all(fit_e_eff(M, mu) > 1.0 for mu in (0.45, 0.6, 0.8, 1.0))


def test_chialvo_sundaresan_minimum_at_one_third():
    res = minimize_scalar(lambda mu: fit_e_eff(ChialvoSundaresan, mu), bounds=(0.01, 1.0),
                          method="bounded", options={"xatol": 1e-8})
    assert res.x == pytest.approx(1 / 3, abs=1e-5)


def test_model_I_2d_disk_close_to_cs_at_mu_06():
    p = Particles(2, D, RHO)  # disk, q = 0.5
    f = CoulombFriction(0.6, 0.1)
    e1 = ModelI(p, ConstantRestitution(0.9), f).effective_restitution(1e-3)
    ecs = ChialvoSundaresan(p, ConstantRestitution(0.9), f).e_eff
    assert abs(e1 - ecs) < 0.01


def test_equilibrium_rotational_temperature_is_quarter_for_monolayer():
    """Sec. III B: Theta_R0/Theta_T0 = 0.25 gives Gamma_R = 0 (2D, e = 0.9, mu = 0.6, beta0 = 0.1, q = 0.4)."""
    m = ModelI(Particles.monolayer_spheres(D, RHO), ConstantRestitution(0.9), CoulombFriction(0.6, 0.1))
    assert m.equilibrium_theta_r(1.0) == pytest.approx(0.25, abs=0.005)


def test_friction_increases_dissipation_more_in_3d_than_2d():
    """Sec. III A: the frictional extra dissipation is less significant in 2D than in 3D."""
    f, r = CoulombFriction(0.6, 0.1), ConstantRestitution(0.9)
    extra = [ModelI(Particles(dim, D, RHO, 0.4), r, f).dissipation_coefficient(1.0) - 0.19 for dim in (2, 3)]
    assert 0 < extra[0] < extra[1]


def test_critical_angle_and_sliding_beta():
    f = CoulombFriction(0.6, 0.1)
    q, e = 0.4, 0.9
    tc = f.theta_c(e, q)
    assert math.tan(tc) == pytest.approx(0.6 * 1.9 * 1.4 / (1.1 * 0.4), rel=1e-14)
    # beta is continuous at theta_c (Eq. 12 is defined that way)
    assert f.beta_f(tc, e, q) == pytest.approx(0.1, rel=1e-12)
    assert f.beta(tc * 0.99, e, q) == 0.1 and f.beta(tc * 1.01, e, q) < 0.1
    assert f.beta_f(np.pi / 2, e, q) == pytest.approx(-1.0, abs=1e-12)


def test_radial_distribution_values():
    assert radial_distribution(0.3, 3) == pytest.approx(1.7 / (2 * 0.7 ** 3))
    assert radial_distribution(0.3, 2) == pytest.approx((1 - 2.1 / 16) / 0.49)
    assert radial_distribution(1e-9, 3) == pytest.approx(1.0, rel=1e-8)


def test_fluid_branch_laws_share_torquatos_kernel_record():
    """Carnahan-Starling and Henderson run in compiled code as Torquato's fluid branch (one record
    type, so the solvers' loops compiled for one g0 law serve all three) and keep their own
    closed forms, which Torquato's equals below freezing; a user's law keeps its own record."""
    import numba

    from closures.radial_distribution import CarnahanStarling, Henderson, Torquato

    cs, hd = CarnahanStarling(), Henderson()
    for law, dim in ((cs, 3), (hd, 2)):
        assert numba.typeof(law.kernel_args()) == numba.typeof(Torquato(dim).kernel_args())
        assert law != Torquato(dim) and law.packing < 1.0  # still its own law (equality, packing)
    phi3, phi2 = np.linspace(0.01, 0.63, 40), np.linspace(0.01, 0.81, 40)
    # the closed forms to round-off (numba's and numpy's powers differ in the last bit)
    np.testing.assert_allclose(cs.g0(phi3), (2 - phi3) / (2 * (1 - phi3) ** 3), rtol=1e-15, atol=0)
    np.testing.assert_allclose(hd.g0(phi2), (1 - 7 * phi2 / 16) / (1 - phi2) ** 2, rtol=1e-15, atol=0)
    np.testing.assert_allclose(cs.dg0(phi3), (5 - 2 * phi3) / (2 * (1 - phi3) ** 4), rtol=1e-14)
    np.testing.assert_allclose(hd.dg0(phi2), (25 - 7 * phi2) / (16 * (1 - phi2) ** 3), rtol=1e-14)
    for dim, law, phi in ((3, cs, phi3), (2, hd, phi2)):
        t = Torquato(dim)
        below = phi <= t.phi_f
        assert below.any() and (~below).any()
        np.testing.assert_array_equal(t.g0(phi[below]), law.g0(phi[below]))  # the same kernel: bit for bit
        assert np.all(t.g0(phi[~below]) > law.g0(phi[~below]))  # Torquato's pole at phi_c


def test_energy_density_counts_particles():
    """E = n m (N/2 Theta_T + N_r/2 Theta_R) with n the number density and m a sphere's mass."""
    from closures import Particles

    d, rho_s, phi, tt, tr = 2e-3, 7800.0, 0.3, 1e-3, 4e-4
    m = rho_s * math.pi * d ** 3 / 6
    n3 = phi / (math.pi * d ** 3 / 6)  # per m^3
    assert Particles(3, d, rho_s).energy_density(phi, tt, tr) == pytest.approx(n3 * m * (1.5 * tt + 1.5 * tr), rel=1e-14)
    n2 = phi / (math.pi * d ** 2 / 4)  # per m^2, a monolayer
    mono = Particles.monolayer_spheres(d, rho_s)
    assert mono.energy_density(phi, tt, tr) == pytest.approx(n2 * m * (tt + 0.5 * tr), rel=1e-14)
