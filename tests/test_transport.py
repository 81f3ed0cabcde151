"""Transport closures of the level-3 equations: pressure, shear and bulk viscosity, sound speed,
the transport bundle, and the radial distribution's derivative. Limits, MFIX, kernels, bad input."""

import math

import numba
import numpy as np
import pytest

from closures import (ClassicalKT, ConstantRestitution, CoulombFriction, JenkinsZhang, ModelI,
                      ModelII, Particles, VelocityDependentRestitution)
from closures import pressure as P
from closures import viscosity as V
from closures.conductivity import EnskogDiskConductivity, LunConductivity, conductivity_hat
from closures.radial_distribution import REGISTRY as RADIAL
from closures.radial_distribution import g0_formula, radial_dg0, radial_g0
from closures.transport import Transport, TransportArgs, transport_for_model, transport_hats

D, RHO = 2e-3, 7800.0
P3 = Particles(3, D, RHO)
P2 = Particles.monolayer_spheres(D, RHO)           # rho = 2 rho_s d/3 [kg/m^2]
PHI3 = np.array([0.01, 0.1, 0.3, 0.5, 0.63])
PHI2 = np.array([0.01, 0.1, 0.4, 0.7, 0.81])
THETA = 0.37  # m^2/s^2
E_VALUES = (1.0, 0.9, 0.6, 0.2)


def _closures(dim, e, **kw):
    p = P3 if dim == 3 else P2
    if dim == 3:
        return (P.LunPressure(p, e), V.LunShearViscosity(p, e), V.LunBulkViscosity(p, e))
    return (P.EnskogDiskPressure(p, e), V.EnskogDiskShearViscosity(p, e), V.EnskogDiskBulkViscosity(p, e))


# -- radial distribution derivative ------------------------------------------------------------
@pytest.mark.parametrize("law, dim, phis", [
    ("carnahan-starling", 3, [1e-3, 0.1, 0.3, 0.5, 0.63]),
    ("henderson", 2, [1e-3, 0.2, 0.5, 0.8]),
    ("torquato", 3, [0.1, 0.45, 0.52, 0.62]),      # both sides of phi_f = 0.49
    ("torquato", 2, [0.1, 0.6, 0.72, 0.8]),        # phi_f = 0.69
])
def test_dg0_equals_finite_difference(law, dim, phis):
    r = RADIAL.create(law, dim)
    for phi in phis:
        h = 1e-6 * phi
        fd = (r.g0(phi + h) - r.g0(phi - h)) / (2 * h)
        assert r.dg0(phi) == pytest.approx(fd, rel=1e-7)
    np.testing.assert_allclose(r.dg0(np.array(phis)), [r.dg0(x) for x in phis], rtol=0)

    @numba.njit
    def both(phi, args):
        return radial_g0(phi, args), radial_dg0(phi, args)

    assert both(phis[1], r.kernel_args()) == pytest.approx((r.g0(phis[1]), r.dg0(phis[1])), rel=1e-15)


def test_dg0_closed_forms_and_bad_phi():
    assert RADIAL.create("carnahan-starling").dg0(0.2) == pytest.approx(4.6 / (2 * 0.8 ** 4), rel=1e-15)
    assert RADIAL.create("henderson").dg0(0.2) == pytest.approx((25 - 1.4) / (16 * 0.8 ** 3), rel=1e-15)
    with pytest.raises(ValueError, match=r"phi \(volume fraction\)"):
        RADIAL.create("carnahan-starling").dg0(0.64)


# -- pressure ------------------------------------------------------------------------------------
@pytest.mark.parametrize("dim", [2, 3])
def test_pressure_ideal_gas_limit(dim):
    p = _closures(dim, 0.7)[0]
    rho = p.particles.density
    assert p.pressure(1e-9, THETA) == pytest.approx(rho * 1e-9 * THETA, rel=1e-8)
    assert p.compressibility(1e-9) == pytest.approx(1.0, rel=1e-8)


def test_pressure_dense_elastic_equations_of_state():
    # Carnahan-Starling: Z = (1 + phi + phi^2 - phi^3)/(1 - phi)^3; Henderson: (1 + phi^2/8)/(1 - phi)^2
    z3 = (1 + PHI3 + PHI3 ** 2 - PHI3 ** 3) / (1 - PHI3) ** 3
    np.testing.assert_allclose(P.LunPressure(P3, 1.0).compressibility(PHI3), z3, rtol=1e-13)
    np.testing.assert_allclose(P.LunPressure(P3, 1.0).pressure(PHI3, THETA), RHO * PHI3 * THETA * z3, rtol=1e-13)
    z2 = (1 + PHI2 ** 2 / 8) / (1 - PHI2) ** 2
    np.testing.assert_allclose(P.EnskogDiskPressure(P2, 1.0).compressibility(PHI2), z2, rtol=1e-13)


@pytest.mark.parametrize("e", E_VALUES)
def test_pressure_inelastic_and_mfix(e):
    # MFIX gt_pde_lun: P_s = ROP_s (1 + 4 Eta SUM_EpsGo) Theta_m, Eta = (1+e)/2, SUM_EpsGo = phi g0
    eta = 0.5 * (1 + e)
    g = g0_formula(PHI3, 3)
    mfix = RHO * PHI3 * (1 + 4 * eta * PHI3 * g) * THETA
    np.testing.assert_allclose(P.LunPressure(P3, e).pressure(PHI3, THETA), mfix, rtol=1e-13)
    g2 = g0_formula(PHI2, 2)
    p2 = P.EnskogDiskPressure(P2, e)
    np.testing.assert_allclose(p2.pressure(PHI2, THETA), P2.density * PHI2 * THETA * (1 + (1 + e) * PHI2 * g2),
                               rtol=1e-13)
    kin, coll = p2.kinetic_and_collisional(PHI2, THETA)
    np.testing.assert_allclose(kin, P2.density * PHI2 * THETA, rtol=1e-15)
    np.testing.assert_allclose(coll, P2.density * (1 + e) * PHI2 ** 2 * g2 * THETA, rtol=1e-12)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("e", [1.0, 0.8])
def test_sound_speed_is_the_isentropic_derivative(dim, e):
    """c^2 = (dp/dm)_Theta + (dp/dTheta)_m (2/N) p/m^2 by finite differences of p(phi, Theta)."""
    p = _closures(dim, e)[0]
    rho = p.particles.density
    for phi in (PHI3 if dim == 3 else PHI2)[:-1]:
        h = 1e-6 * phi
        dp_dm = (p.pressure(phi + h, THETA) - p.pressure(phi - h, THETA)) / (2 * h * rho)
        dp_dth = (p.pressure(phi, THETA * (1 + 1e-6)) - p.pressure(phi, THETA * (1 - 1e-6))) / (2e-6 * THETA)
        c2 = dp_dm + dp_dth * (2 / dim) * p.pressure(phi, THETA) / (rho * phi) ** 2
        assert p.sound_speed(phi, THETA) ** 2 == pytest.approx(c2, rel=1e-7)
        assert p.sound_factor(phi) * THETA == pytest.approx(c2, rel=1e-7)


def test_sound_speed_dilute_is_ideal_gas():
    assert P.LunPressure(P3, 0.9).sound_factor(1e-10) == pytest.approx(5 / 3, rel=1e-8)
    assert P.EnskogDiskPressure(P2, 0.9).sound_factor(1e-10) == pytest.approx(2.0, rel=1e-8)
    assert P.LunPressure(P3, 0.9).sound_speed(1e-10, 4.0) == pytest.approx(2 * math.sqrt(5 / 3), rel=1e-8)


# -- shear viscosity -----------------------------------------------------------------------------
def test_dilute_elastic_shear_viscosity_3d():
    ref = (5 / 96) * RHO * D * math.sqrt(math.pi * THETA)
    assert V.LunShearViscosity(P3, 1.0).shear_viscosity(1e-10, THETA) == pytest.approx(ref, rel=1e-8)
    # Chapman-Enskog (5/16) sqrt(m k T/pi)/d^2 with k T = m Theta, m = rho pi d^3/6
    m = RHO * math.pi * D ** 3 / 6
    assert (5 / 16) * m * math.sqrt(THETA / math.pi) / D ** 2 == pytest.approx(ref, rel=1e-14)
    # MFIX's alpha = 1.6: 1.2 times that
    assert V.LunMfixShearViscosity(P3, 1.0).shear_viscosity(1e-10, THETA) == pytest.approx(1.2 * ref, rel=1e-8)


def test_dilute_elastic_shear_viscosity_2d():
    # first-Sonine hard disks eta0 = (1/(2d)) sqrt(m k T/pi), k T = m Theta, m = rho pi d^2/4
    m = P2.density * math.pi * D ** 2 / 4
    ref = m * math.sqrt(THETA / math.pi) / (2 * D)
    assert ref == pytest.approx(math.sqrt(math.pi) / 8 * P2.density * D * math.sqrt(THETA), rel=1e-14)
    assert V.EnskogDiskShearViscosity(P2, 1.0).shear_viscosity(1e-10, THETA) == pytest.approx(ref, rel=1e-8)


def test_dense_elastic_shear_viscosity_is_enskog():
    eta0 = (5 / 96) * math.sqrt(math.pi) * RHO * D
    g = g0_formula(PHI3, 3)
    enskog = eta0 * (1 / g + 3.2 * PHI3 + (64 / 25) * (1 + 12 / math.pi) * PHI3 ** 2 * g)
    np.testing.assert_allclose(V.LunShearViscosity(P3, 1.0).shear_viscosity_hat(PHI3), enskog, rtol=1e-13)
    eta0 = math.sqrt(math.pi) / 8 * P2.density * D
    g = g0_formula(PHI2, 2)
    gass = eta0 * (1 / g + 2 * PHI2 + (1 + 8 / math.pi) * PHI2 ** 2 * g)
    np.testing.assert_allclose(V.EnskogDiskShearViscosity(P2, 1.0).shear_viscosity_hat(PHI2), gass, rtol=1e-13)


def _mfix_lun(e, alpha, phi=PHI3, theta=THETA):
    """MFIX calc_mu_s.f gt_pde_lun, no gas (Mu_star = Mu_s_v), one solids phase, written out."""
    eta = 0.5 * (1 + e)
    g0 = g0_formula(phi, 3)
    sum_epsgo = phi * g0
    mu = 5 * math.sqrt(math.pi * theta) * D * RHO / 96
    mu_b = 256 * mu * phi * sum_epsgo / (5 * math.pi)
    mu_s = ((2 + alpha) / 3) * ((mu / (eta * (2 - eta) * g0)) * (1 + 1.6 * eta * sum_epsgo)
                                * (1 + 1.6 * eta * (3 * eta - 2) * sum_epsgo) + 0.6 * mu_b * eta)
    lambda_s = eta * mu_b - 2 * mu_s / 3
    return mu_s, lambda_s


@pytest.mark.parametrize("e", E_VALUES)
def test_lun_equals_the_literal_mfix_formulas(e):
    for alpha, shear in ((1.0, V.LunShearViscosity(P3, e)), (1.6, V.LunMfixShearViscosity(P3, e)),
                         (0.5, V.LunShearViscosity(P3, e, alpha=0.5))):
        mu_s, lambda_s = _mfix_lun(e, alpha)
        np.testing.assert_allclose(shear.shear_viscosity(PHI3, THETA), mu_s, rtol=1e-13)
        # DESIGN's tau = 2 eta D + (zeta_b - 2 eta/3) tr(D) I = MFIX's 2 mu_s D + lambda_s tr(D) I
        np.testing.assert_allclose(V.LunBulkViscosity(P3, e).bulk_viscosity(PHI3, THETA) - 2 * mu_s / 3,
                                   lambda_s, rtol=1e-12)


@pytest.mark.parametrize("e", E_VALUES)
def test_shear_viscosity_e_dependence_and_parts(e):
    phi = 1e-9
    r3 = V.LunShearViscosity(P3, e).shear_viscosity_hat(phi) / V.LunShearViscosity(P3, 1.0).shear_viscosity_hat(phi)
    eta = 0.5 * (1 + e)
    assert r3 == pytest.approx(1 / (eta * (2 - eta)), rel=1e-7)
    r2 = (V.EnskogDiskShearViscosity(P2, e).shear_viscosity_hat(phi)
          / V.EnskogDiskShearViscosity(P2, 1.0).shear_viscosity_hat(phi))
    assert r2 == pytest.approx(8 / ((1 + e) * (7 - 3 * e)), rel=1e-7)
    for visc, ph in ((V.LunShearViscosity(P3, e), PHI3), (V.EnskogDiskShearViscosity(P2, e), PHI2)):
        kin, coll = visc.kinetic_and_collisional(ph, THETA)
        np.testing.assert_allclose(kin + coll, visc.shear_viscosity(ph, THETA), rtol=1e-14)
        eta0 = visc.coefficients()[0]
        c = visc.coefficients()[4]
        np.testing.assert_allclose(coll, eta0 * c * ph ** 2 * visc.radial.g0(ph) * math.sqrt(THETA), rtol=1e-13)
        assert np.all(visc.shear_viscosity_hat(np.linspace(1e-4, visc.radial.packing - 1e-4, 300)) > 0)
    nu = V.LunShearViscosity(P3, e).kinematic_viscosity(0.3, THETA)
    assert nu == pytest.approx(V.LunShearViscosity(P3, e).shear_viscosity(0.3, THETA) / (RHO * 0.3), rel=1e-15)


# -- bulk viscosity -----------------------------------------------------------------------------
def test_bulk_viscosity_vanishes_as_phi_to_zero():
    for bulk in (V.LunBulkViscosity(P3, 0.8), V.EnskogDiskBulkViscosity(P2, 0.8)):
        phis = np.array([1e-2, 1e-4, 1e-6])
        z = bulk.bulk_viscosity(phis, THETA)
        assert np.all(np.diff(z) < 0) and z[-1] < 1e-9 * bulk.bulk_viscosity(0.3, THETA)
        # like phi^2: zeta_b / phi^2 -> z0 sqrt(Theta)
        np.testing.assert_allclose(z[1:] / phis[1:] ** 2, bulk.z0 * math.sqrt(THETA), rtol=1e-3)


def test_bulk_viscosity_elastic_enskog():
    # 3D Enskog: (4/9) n^2 d^4 g0 sqrt(pi m k T); 2D (Gass): (1/2) n^2 d^3 g0 sqrt(pi m k T); k T = m Theta
    m3 = RHO * math.pi * D ** 3 / 6
    n3 = 6 * PHI3 / (math.pi * D ** 3)
    ref3 = (4 / 9) * n3 ** 2 * D ** 4 * g0_formula(PHI3, 3) * math.sqrt(math.pi) * m3 * math.sqrt(THETA)
    np.testing.assert_allclose(V.LunBulkViscosity(P3, 1.0).bulk_viscosity(PHI3, THETA), ref3, rtol=1e-13)
    m2 = P2.density * math.pi * D ** 2 / 4
    n2 = 4 * PHI2 / (math.pi * D ** 2)
    ref2 = 0.5 * n2 ** 2 * D ** 3 * g0_formula(PHI2, 2) * math.sqrt(math.pi) * m2 * math.sqrt(THETA)
    np.testing.assert_allclose(V.EnskogDiskBulkViscosity(P2, 1.0).bulk_viscosity(PHI2, THETA), ref2, rtol=1e-13)
    # inelastic: the collisional transfer scales with (1+e)/2
    for e in (0.9, 0.4):
        np.testing.assert_allclose(V.EnskogDiskBulkViscosity(P2, e).bulk_viscosity(PHI2, THETA),
                                   0.5 * (1 + e) * ref2, rtol=1e-13)


# -- compiled kernels equal the numpy methods --------------------------------------------------
@numba.njit
def _generic_values(phi, pa, sa, ba):
    return (P.pressure_hat(phi, pa), P.sound_factor(phi, pa), V.shear_viscosity_hat(phi, sa),
            V.bulk_viscosity_hat(phi, ba))


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("e", [1.0, 0.75])
def test_kernels_equal_numpy(dim, e):
    p, s, b = _closures(dim, e)
    for phi in (PHI3 if dim == 3 else PHI2):
        got = _generic_values(float(phi), p.kernel_args(), s.kernel_args(), b.kernel_args())
        ref = (p.pressure_hat(phi), p.sound_factor(phi), s.shear_viscosity_hat(phi), b.bulk_viscosity_hat(phi))
        assert got == pytest.approx(ref, rel=1e-14)
        assert P.enskog_pressure_hat(float(phi), p.kernel_args()) == pytest.approx(ref[0], rel=1e-14)
        assert V.enskog_shear_viscosity_hat(float(phi), s.kernel_args()) == pytest.approx(ref[2], rel=1e-14)


@numba.njit
def _hats_in_kernel(phis, args):
    out = np.empty((phis.size, 5))
    for i in range(phis.size):
        out[i, 0], out[i, 1], out[i, 2], out[i, 3], out[i, 4] = transport_hats(phis[i], args)
    return out


@pytest.mark.parametrize("dim", [2, 3])
def test_transport_hats_equal_the_closures(dim):
    model = ModelI(P3 if dim == 3 else P2, ConstantRestitution(0.85), CoulombFriction(0.3, 0.2))
    tr = transport_for_model(model)
    phis = PHI3 if dim == 3 else PHI2
    got = _hats_in_kernel(phis, tr.kernel_args())
    ref = np.array([tr.pressure.pressure_hat(phis), tr.pressure.sound_factor(phis),
                    tr.shear_viscosity.shear_viscosity_hat(phis), tr.bulk_viscosity.bulk_viscosity_hat(phis),
                    tr.conductivity.kappa_hat(phis)]).T
    np.testing.assert_allclose(got, ref, rtol=1e-14)
    np.testing.assert_allclose(np.array(tr.hats(phis)).T, ref, rtol=1e-14)
    assert tr.hats(float(phis[1])) == pytest.approx(tuple(ref[1]), rel=1e-14)
    assert isinstance(tr.kernel_args(), TransportArgs)


# -- models, defaults, selection ----------------------------------------------------------------
def test_from_model_uses_model_i_e_eff():
    fr = CoulombFriction(0.6, 0.1)
    for particles in (P3, P2):
        m1 = ModelI(particles, ConstantRestitution(0.9), fr)
        e_eff = float(m1.effective_restitution(1.0))
        assert e_eff < 0.9   # friction adds dissipation
        m2 = ModelII(particles, ConstantRestitution(0.9), fr)
        for model in (m1, m2):
            tr = transport_for_model(model)
            for c in tr:
                assert c.e == pytest.approx(e_eff, rel=1e-12)
    # velocity-dependent e: the high-temperature e_eff (e -> e0); at a given Theta the closure's from_model
    mv = ModelI(P2, VelocityDependentRestitution(0.9, 0.4, 0.02), fr)
    assert transport_for_model(mv).pressure.e == pytest.approx(float(ModelI(P2, ConstantRestitution(0.9), fr)
                                                                     .effective_restitution(1.0)), rel=1e-9)
    low = V.EnskogDiskShearViscosity.from_model(mv, theta_t=1e-4)
    assert low.e == pytest.approx(float(mv.effective_restitution(1e-4)), rel=1e-12) and low.e < 0.9
    # classical KT: e itself; a fit: its e_eff; the model's radial distribution is used
    assert transport_for_model(ClassicalKT(P3, ConstantRestitution(0.8))).shear_viscosity.e == pytest.approx(0.8, rel=1e-14)
    jz = JenkinsZhang(P3, ConstantRestitution(0.9), CoulombFriction(0.1, 0.0))
    assert transport_for_model(jz).bulk_viscosity.e == pytest.approx(jz.e_eff, rel=1e-12)
    tq = ClassicalKT(P3, ConstantRestitution(0.8), radial="torquato")
    tr = transport_for_model(tq)
    assert all(c.radial == tq.radial for c in tr)
    g_f = (2 - 0.49) / (2 * 0.51 ** 3)
    g = g_f * (0.64 - 0.49) / (0.64 - 0.6)   # Torquato's pole at random close packing
    assert tr.pressure.pressure_hat(0.6) == pytest.approx(RHO * 0.6 * (1 + 3.6 * 0.6 * g), rel=1e-13)


def test_transport_defaults_names_and_objects():
    m3 = ClassicalKT(P3, ConstantRestitution(0.9))
    m2 = ClassicalKT(P2, ConstantRestitution(0.9))
    t3, t2 = transport_for_model(m3, theory="lun"), transport_for_model(m2, theory="lun")
    assert isinstance(t3, Transport) and t3.dim == 3 and t3.particles is P3
    assert [type(c) for c in t3] == [P.LunPressure, V.LunShearViscosity, V.LunBulkViscosity, LunConductivity]
    assert [type(c) for c in t2] == [P.EnskogDiskPressure, V.EnskogDiskShearViscosity,
                                     V.EnskogDiskBulkViscosity, EnskogDiskConductivity]
    custom = V.LunShearViscosity(P3, 0.5, alpha=1.3)
    t = transport_for_model(m3, shear=custom, pressure="lun", bulk="lun", conductivity="lun", theory="garzo-dufty")
    assert t.shear_viscosity is custom and t.pressure == t3.pressure
    assert type(transport_for_model(m3, shear="lun-mfix").shear_viscosity) is V.LunMfixShearViscosity
    with pytest.raises(ValueError, match="valid names: enskog-disks, garzo-dufty, garzo-dufty-disks, garzo-dufty-msa, garzo-dufty-msa-disks, lun, lun-mfix"):
        transport_for_model(m3, shear="enskog")
    with pytest.raises(ValueError, match="valid names: enskog-disks, garzo-dufty, garzo-dufty-disks, garzo-dufty-msa, garzo-dufty-msa-disks, lun"):
        transport_for_model(m3, pressure="carnahan")
    with pytest.raises(ValueError, match="valid names: enskog-disks, garzo-dufty, garzo-dufty-disks, garzo-dufty-msa, garzo-dufty-msa-disks, lun"):
        transport_for_model(m3, bulk="x")
    with pytest.raises(ValueError, match="valid names: enskog-disks, garzo-dufty, garzo-dufty-disks, garzo-dufty-msa, garzo-dufty-msa-disks, lun"):
        transport_for_model(m3, conductivity="x")
    with pytest.raises(ValueError, match="dim=2"):
        transport_for_model(m3, pressure="enskog-disks")
    with pytest.raises(ValueError, match="dim=2"):
        transport_for_model(m3, bulk=V.EnskogDiskBulkViscosity(P2, 0.9))
    with pytest.raises(TypeError, match="shear"):
        transport_for_model(m3, shear=3.0)
    with pytest.raises(ValueError, match="valid names"):
        V.SHEAR_REGISTRY.get("nope")


def test_closure_equality_and_with_restitution():
    s = V.LunShearViscosity(P3, 0.9, alpha=1.6)
    assert s.with_restitution(0.7).alpha == 1.6 and s.with_restitution(0.7).e == 0.7
    assert s != V.LunMfixShearViscosity(P3, 0.9)  # same numbers, another law
    assert s != V.LunShearViscosity(P3, 0.9)
    assert P.LunPressure(P3, 0.9) == P.LunPressure(P3, 0.9)
    assert hash(P.LunPressure(P3, 0.9)) == hash(P.LunPressure(P3, 0.9))
    assert "e=0.9" in repr(V.EnskogDiskBulkViscosity(P2, 0.9))


# -- bad input ------------------------------------------------------------------------------------
def test_bad_phi_theta_e():
    p3, s3, b3 = _closures(3, 0.9)
    p2, s2, b2 = _closures(2, 0.9)
    for call in (lambda: p3.pressure(0.64, 0.1), lambda: s3.shear_viscosity(0.7, 0.1),
                 lambda: b3.bulk_viscosity_hat(0.0), lambda: p3.sound_speed(-0.1, 0.1),
                 lambda: p2.sound_factor(0.82), lambda: s2.shear_viscosity_hat(np.array([0.1, 0.9])),
                 lambda: b2.bulk_viscosity(math.nan, 0.1), lambda: s3.kinematic_viscosity(0.64, 1.0),
                 lambda: transport_for_model(ClassicalKT(P3, ConstantRestitution(0.9))).hats(0.64)):
        with pytest.raises(ValueError, match=r"phi \((volume|area) fraction\) must lie in \(0, 0.(64|82)\)"):
            call()
    for call in (lambda: p3.pressure(0.3, -1e-9), lambda: s2.shear_viscosity(0.3, np.array([0.1, -0.1])),
                 lambda: b3.bulk_viscosity(0.3, -1.0), lambda: p2.sound_speed(0.3, -2.0),
                 lambda: p3.kinetic_and_collisional(0.3, -1.0), lambda: s3.kinetic_and_collisional(0.3, -1.0)):
        with pytest.raises(ValueError, match=r"theta must be >= 0 \(m\^2/s\^2\)"):
            call()
    for e in (0.0, -0.1, 1.0001, math.nan, "x"):
        for cls, fam, part in ((P.LunPressure, "pressure", P3), (V.LunShearViscosity, "shear viscosity", P3),
                               (V.EnskogDiskBulkViscosity, "bulk viscosity", P2)):
            what = "must be a real number" if e == "x" else r"must lie in \(0, 1\]"
            with pytest.raises(ValueError, match=rf"e \(restitution in the {fam}\) {what}"):
                cls(part, e)
    with pytest.raises(ValueError, match=r"alpha"):
        V.LunShearViscosity(P3, 0.9, alpha=-3.0)
    with pytest.raises(ValueError, match="dim=3"):
        P.LunPressure(P2, 0.9)
    with pytest.raises(TypeError, match="Particles"):
        V.LunBulkViscosity("spheres", 0.9)
    # a fit outside its range has e_eff > 1: refused by name
    with pytest.raises(ValueError, match=r"e \(restitution in the pressure\)"):
        P.LunPressure.from_model(JenkinsZhang(P3, ConstantRestitution(1.0), CoulombFriction(0.6, 0.0)))
