"""The compiled kernels equal the numpy rates of every model."""


import numpy as np
import pytest

from closures import (ChialvoSundaresan, ClassicalKT, ConstantRestitution, CoulombFriction,
                      JenkinsZhang, ModelI, ModelII, Particles, VelocityDependentRestitution,
                      radial_distribution)
from closures.kernels import rates_on_arrays

PARTICLES = [Particles(3, 2e-3, 7800.0), Particles(2, 1e-3, 2.0), Particles.monolayer_spheres(2e-3, 7800.0)]
MODELS = [ClassicalKT, ModelI, ModelII, JenkinsZhang, ChialvoSundaresan]


COMBOS = [(M, r) for M in MODELS for r in (ConstantRestitution(0.85), VelocityDependentRestitution())
          if r.is_constant or M not in (JenkinsZhang, ChialvoSundaresan)]  # fits take a constant e


@pytest.mark.parametrize("p", PARTICLES, ids=["3D", "2D", "mono"])
@pytest.mark.parametrize("M,r", COMBOS, ids=lambda v: getattr(v, "__name__", repr(v)))
@pytest.mark.parametrize("f", [CoulombFriction(0.4, 0.2), CoulombFriction(0.0, 0.2), CoulombFriction(50.0, 0.9)],
                         ids=["mu0.4", "smooth", "sticky"])
def test_kernel_equals_numpy(p, M, r, f):
    m = M(p, r, f)
    rng = np.random.default_rng(1)
    n = 64
    phi = rng.uniform(0.05, 0.5, n)
    tt = 10 ** rng.uniform(-7, 0, n)
    tt[0] = 0.0
    tr = tt * rng.uniform(0, 3, n)
    ref_t, ref_r = m.rates(phi, tt, tr)
    coef = m.collision_coefficient(phi)
    np.testing.assert_allclose(coef, phi * radial_distribution(phi, p.dim) / (p.diameter * np.sqrt(np.pi)),
                               rtol=1e-14)
    out_t, out_r = np.empty(n), np.empty(n)
    rates_on_arrays(tt, tr, coef, m.kernel_args(), out_t, out_r)
    np.testing.assert_allclose(out_t, ref_t, rtol=1e-12, atol=0)
    np.testing.assert_allclose(out_r, ref_r, rtol=1e-12, atol=1e-300)


@pytest.mark.parametrize("p", PARTICLES, ids=["3D", "2D", "mono"])
@pytest.mark.parametrize("M", [ClassicalKT, ModelI, ChialvoSundaresan, ModelII])
def test_constant_sink_coefficient_matches_the_per_cell_kernel(p, M):
    from closures.kernels import constant_sink_coefficient, sink_coefficients

    m = M(p, ConstantRestitution(0.85), CoulombFriction(0.4, 0.2))
    params = m.kernel_args()
    b = constant_sink_coefficient(params)
    if M is ModelII:  # X depends on lam: no constant form
        assert b == -1.0
        return
    for theta in (1e-7, 1e-3, 1.0):
        assert b * 0.7 == pytest.approx(sink_coefficients(theta, 0.0, 0.7, params)[0], rel=1e-14)
    r = VelocityDependentRestitution()
    assert constant_sink_coefficient(ModelI(p, r, CoulombFriction(0.4, 0.2)).kernel_args()) == -1.0


@pytest.mark.parametrize("p", PARTICLES, ids=["3D", "2D", "mono"])
@pytest.mark.parametrize("closure", ["paper", "exact"])
def test_shared_bracket_evaluation_equals_the_separate_kernels(p, closure):
    """closures.kernels._sink_and_spin (the local sink step's b, P, D from one bracket evaluation)
    equals sink_coefficients' b and _spin_coefficients' (P, D) bit for bit, Model II with the
    paper's closed forms and with the exact tables, over lam on both sides of the spin balance's
    fixed point, at Theta_R = 0 and at the edge cases (Theta_T <= 0, Theta_R < 0) where it defers
    to the two kernels."""
    from closures.kernels import sink_and_spin_on_arrays, sink_b_on_arrays, spin_coefficients_on_arrays
    m = ModelII(p, VelocityDependentRestitution(), CoulombFriction(0.4, 0.2), closure=closure)
    rng = np.random.default_rng(2)
    n = 40
    phi = rng.uniform(0.05, 0.5, n)
    tt = 10 ** rng.uniform(-6, -1, n)
    tr = p.q * tt * np.concatenate([[0.0], 10 ** rng.uniform(-2, 1, n - 1)])
    tt[-2], tr[-1] = 0.0, -1e-4
    coef = np.ascontiguousarray(m.collision_coefficient(phi))
    a = m.kernel_args()
    ob, op, od, rb, rp, rd = (np.empty(n) for _ in range(6))
    sink_and_spin_on_arrays(tt, tr, coef, a, ob, op, od)
    sink_b_on_arrays(tt, tr, coef, a, rb)
    spin_coefficients_on_arrays(tt, tr, coef, a, rp, rd)
    assert np.array_equal(ob, rb) and np.array_equal(op, rp) and np.array_equal(od, rd)
    assert np.all(op[:-2] > 0) and np.all(od[1:-2] > 0)  # the spin balance was evaluated
