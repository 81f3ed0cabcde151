"""Every bad input gets a ValueError that names the parameter and its valid range."""

import math

import pytest

from closures import (ChialvoSundaresan, ClassicalKT, ConstantRestitution, CoulombFriction,
                      JenkinsZhang, ModelI, ModelII, Particles, VelocityDependentRestitution,
                      radial_distribution)
from continuum.homogeneous import cool

P3 = Particles(3, 2e-3, 7800.0)
P2 = Particles(2, 2e-3, 7800.0)
GOOD = ModelII(P2, ConstantRestitution(0.9), CoulombFriction(0.6, 0.1))


@pytest.mark.parametrize("e", [0.0, -0.1, 1.0000001, math.nan, math.inf, "x"])
def test_restitution_out_of_range(e):
    with pytest.raises(ValueError, match=r"e \(normal restitution\).*\(0, 1\]|e \(normal restitution\) must be a real"):
        ConstantRestitution(e)


@pytest.mark.parametrize("kw,match", [
    ({"e0": 0.0}, r"e0.*\(0, 1\]"), ({"e0": 1.2}, r"e0.*\(0, 1\]"),
    ({"A": -0.1}, r"A .*\[0, 1\)"), ({"A": 1.0}, r"A .*\[0, 1\)"),
    ({"Va": 0.0}, r"Va.*\(0, inf\) m/s"), ({"Va": math.nan}, r"Va"),
])
def test_velocity_dependent_out_of_range(kw, match):
    with pytest.raises(ValueError, match=match):
        VelocityDependentRestitution(**kw)


@pytest.mark.parametrize("mu", [-1e-9, -1.0, math.nan, math.inf])
def test_mu_out_of_range(mu):
    with pytest.raises(ValueError, match=r"mu \(friction coefficient\) must lie in \[0, inf\)"):
        CoulombFriction(mu, 0.1)


@pytest.mark.parametrize("beta0", [-1.0001, 1.0001, math.nan])
def test_beta0_out_of_range(beta0):
    with pytest.raises(ValueError, match=r"beta0 .* must lie in \[-1, 1\]"):
        CoulombFriction(0.5, beta0)


@pytest.mark.parametrize("dim,q,match", [
    (3, 0.0, r"q for spheres \(3D\) must lie in \(0, 0.666667\]"), (3, 0.7, r"q for spheres"),
    (2, 0.0, r"q for disks \(2D\) must lie in \(0, 1\]"), (2, 1.01, r"q for disks"),
])
def test_q_out_of_range(dim, q, match):
    with pytest.raises(ValueError, match=match):
        Particles(dim, 2e-3, 7800.0, q)


@pytest.mark.parametrize("kw,match", [({"dim": 4}, "dim must be 2 or 3"), ({"diameter": 0.0}, "diameter"),
                                      ({"diameter": -1.0}, "diameter"), ({"density": 0.0}, "density")])
def test_particles_bad(kw, match):
    args = {"dim": 3, "diameter": 2e-3, "density": 7800.0} | kw
    with pytest.raises(ValueError, match=match):
        Particles(**args)


@pytest.mark.parametrize("dim,phi", [(3, 0.0), (3, -0.1), (3, 0.64), (3, 0.9), (2, 0.82), (2, 1.0), (2, math.nan)])
def test_phi_out_of_range(dim, phi):
    with pytest.raises(ValueError, match=r"phi \((volume|area) fraction\) must lie in \(0, 0\.(64|82)\)"):
        radial_distribution(phi, dim)
    m = ModelI(Particles(dim, 2e-3, 7800.0), ConstantRestitution(0.9))
    with pytest.raises(ValueError, match=r"phi"):
        m.rates(phi, 1e-3)
    with pytest.raises(ValueError, match=r"phi"):
        cool(m, phi, 1e-3, 1.0)


@pytest.mark.parametrize("bad", [-1e-6, math.nan, math.inf])
def test_bad_temperatures_in_rates(bad):
    with pytest.raises(ValueError, match=r"theta_t must be"):
        GOOD.rates(0.2, bad, 1e-3)
    with pytest.raises(ValueError, match=r"theta_r must be"):
        GOOD.rates(0.2, 1e-3, bad)
    with pytest.raises(ValueError, match=r"theta_t must be"):
        GOOD.rates(0.2, [1e-3, bad], 1e-3)


def test_model_II_needs_theta_r():
    with pytest.raises(ValueError, match="theta_r is required"):
        GOOD.rates(0.2, 1e-3)


@pytest.mark.parametrize("kw,match", [
    ({"theta_t0": 0.0}, r"theta_t0 must be finite and > 0"), ({"theta_t0": -1.0}, r"theta_t0"),
    ({"theta_t0": math.nan}, r"theta_t0"), ({"t_end": 0.0}, r"t_end must be finite and > 0 \(s\)"),
    ({"t_end": -1.0}, r"t_end"), ({"t_end": math.inf}, r"t_end"),
    ({"theta_r0": -1e-3}, r"theta_r0 must be finite and >= 0"), ({"theta_r0": "hot"}, r"theta_r0 must be"),
    ({"t_eval": [0.0, 2.0]}, r"t_eval must hold finite times in \[0, t_end"),
    ({"t_eval": [0.5, 0.1]}, r"t_eval must be sorted"), ({"t_eval": [-1.0]}, r"t_eval"),
])
def test_bad_cooling_arguments(kw, match):
    args = {"theta_t0": 1e-3, "t_end": 1.0} | kw
    with pytest.raises(ValueError, match=match):
        cool(GOOD, 0.2, **args)


def test_fit_needs_constant_e():
    with pytest.raises(ValueError, match="restitution must be ConstantRestitution"):
        ChialvoSundaresan(P3, VelocityDependentRestitution(), CoulombFriction(0.3, 0.1))


def test_fit_outside_its_range_refuses_to_cool():
    m = JenkinsZhang(P3, ConstantRestitution(0.9), CoulombFriction(0.6, 0.1))
    assert m.e_eff > 1
    with pytest.raises(ValueError, match=r"Jenkins-Zhang: e_eff = 1\.\d+ >= 1 at mu = 0.6"):
        cool(m, 0.2, 1e-3, 1.0)


def test_wrong_types():
    with pytest.raises(TypeError, match="particles"):
        ClassicalKT("steel", ConstantRestitution(0.9))
    with pytest.raises(TypeError, match="restitution"):
        ClassicalKT(P3, 0.9)
