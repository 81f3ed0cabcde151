"""Homogeneous cooling solver: closed form against ODE, limits, conservation."""

import math

import numpy as np
import pytest

from closures import (ChialvoSundaresan, ClassicalKT, ConstantRestitution, CoulombFriction,
                      ModelI, ModelII, Particles, VelocityDependentRestitution)
from continuum.homogeneous import cool, haff

D, RHO, PHI = 2e-3, 7800.0, 0.2
MONO = Particles.monolayer_spheres(D, RHO)
FRIC = CoulombFriction(0.6, 0.1)


def decades_time(model, theta0, decades):
    """Time for Haff's law with the model's B to cool by ``decades`` decades."""
    b = model.haff_coefficient(PHI)
    return 2 * (10 ** (decades / 2) - 1) / (b * math.sqrt(theta0))


@pytest.mark.parametrize("p", [Particles(3, D, RHO), Particles(2, D, RHO), MONO], ids=["3D", "2D", "mono"])
@pytest.mark.parametrize("M", [ClassicalKT, ModelI, ChialvoSundaresan])
def test_haff_closed_form_against_ode(p, M):
    m = M(p, ConstantRestitution(0.9), FRIC)
    theta0 = 2.5e-3
    t_end = decades_time(m, theta0, 6)
    closed = cool(m, PHI, theta0, t_end)
    ode = cool(m, PHI, theta0, t_end, force_ode=True)
    assert closed.level == "closed-form" and ode.level == "ode"
    assert closed.theta_t[-1] / theta0 == pytest.approx(1e-6, rel=1e-9)
    np.testing.assert_allclose(ode.theta_t, closed.theta_t, rtol=1e-8, atol=0)


def test_model_II_from_its_own_fixed_point_is_haff():
    """Model II started at its asymptotic lam stays there, so Theta_T follows Haff with that lam."""
    m = ModelII(MONO, ConstantRestitution(0.9), FRIC)
    lam = m.asymptotic_lam()
    theta0 = 2.5e-3
    res = cool(m, PHI, theta0, 1e3, theta_r0=MONO.q * lam * theta0)
    np.testing.assert_allclose(res.lam, lam, rtol=1e-8)
    b = -m.rates(PHI, 1.0, MONO.q * lam)[0]
    np.testing.assert_allclose(res.theta_t, haff(theta0, b, res.t), rtol=1e-8)
    assert res.theta_t[-1] < 1e-6 * theta0


@pytest.mark.parametrize("dim", [2, 3])
def test_perfectly_rough_elastic_conserves_total_energy(dim):
    p = Particles(dim, D, RHO)
    m = ModelII(p, ConstantRestitution(1.0), CoulombFriction(1e8, 1.0))
    res = cool(m, PHI, 2.5e-3, 50.0, theta_r0=0.0)
    energy = (dim / 2) * res.theta_t + (p.n_rot / 2) * res.theta_r
    np.testing.assert_allclose(energy, energy[0], rtol=1e-9)
    # ... and relaxes to equipartition per degree of freedom
    assert res.theta_r[-1] == pytest.approx(res.theta_t[-1], rel=1e-6)


@pytest.mark.parametrize("M", [ClassicalKT, ModelI])
def test_velocity_dependent_cooling_is_haff_with_e0_early_and_e0_1_minus_A_late(M):
    r = VelocityDependentRestitution(0.9, 0.4, 0.02 ** 0.5)
    early = M(MONO, ConstantRestitution(0.9), FRIC).haff_coefficient(PHI)
    m = M(MONO, r, FRIC)
    theta0 = 1e4 * r.Va ** 2
    t = np.geomspace(1e-9, 1e5, 400)
    res = cool(m, PHI, theta0, t[-1], t_eval=t)
    u = res.theta_t ** -0.5
    slope = np.gradient(u, res.t)  # d(Theta^{-1/2})/dt = B(Theta)/2
    # early: B with e0, to the size of the e(v) correction at 1e4 Va^2 (~ 2A Va^4/(4 theta)^2 ~ 5e-10)
    assert 2 * slope[5] == pytest.approx(early, rel=1e-5)
    # late: Theta << Va^2, e -> e0 (1 - A) in the normal term
    assert res.theta_t[-1] < 1e-4 * r.Va ** 2
    # The friction part keeps theta_c(e0) (paper's approximation), so only the normal
    # term changes: X_late = X_early + (1 - (e0 (1-A))^2) - (1 - e0^2).
    x_early = M(MONO, ConstantRestitution(0.9), FRIC).dissipation_coefficient(1.0)
    x_late = x_early + (1 - 0.54 ** 2) - (1 - 0.81)
    assert 2 * slope[-5] == pytest.approx(early * x_late / x_early, rel=1e-3)


def test_model_II_equilibrium_start_matches_model_I_initially():
    r = ConstantRestitution(0.9)
    m1, m2 = ModelI(MONO, r, FRIC), ModelII(MONO, r, FRIC)
    res = cool(m2, PHI, 2.5e-3, 10.0, theta_r0="equilibrium")
    assert res.lam[0] == pytest.approx(m1.lam, rel=1e-12)
    assert res.e_eff[0] == pytest.approx(m1.effective_restitution(2.5e-3), rel=1e-12)
    # lam rises towards Model II's fixed point, above Model I's (Fig. 7)
    assert m1.lam < res.lam[-1] <= m2.asymptotic_lam() * (1 + 1e-6)


def test_model_II_rotation_from_zero_rises_then_falls():
    """Fig. 6(a): with Theta_R0 = 0 the rotational temperature first grows, then decays."""
    res = cool(ModelII(MONO, ConstantRestitution(0.9), FRIC), PHI, 2.5e-3, 100.0, theta_r0=0.0)
    i = int(np.argmax(res.theta_r))
    assert 0 < i < res.t.size - 1 and res.theta_r[-1] < res.theta_r[i]


def test_exact_model_I_reports_its_temperature_dependent_lam():
    """With the exact closure and e(v), Model I's lam follows Theta_T; the result must carry it."""
    m = ModelI(MONO, VelocityDependentRestitution(), FRIC, closure="exact")
    res = cool(m, PHI, 2.5e-3, 20.0)
    assert np.all(np.isfinite(res.lam)) and np.all(np.isfinite(res.theta_r))
    np.testing.assert_allclose(res.lam, m.lam_at(res.theta_t), rtol=1e-12)
    assert np.ptp(res.lam) > 1e-3 * res.lam.mean()  # it does change as e(v) changes
