"""Conductivity closures (Lun 3D, Enskog disks 2D) and wall boundaries: limits and checks."""

import math

import numpy as np
import pytest

from closures import ConstantRestitution, CoulombFriction, ModelI, Particles
from closures.conductivity import (EnskogDiskConductivity, LunConductivity, conductivity_for,
                                   enskog_coefficients, kappa_hat_kernel, kappa_kernel)
from closures.radial_distribution import g0_formula
from closures.walls import AdiabaticWall, JohnsonJacksonWall, PeriodicBoundary, ThermalWall

D, RHO = 2e-3, 7800.0
P3 = Particles(3, D, RHO)
P2 = Particles(2, D, RHO)
PHI3 = np.array([0.01, 0.1, 0.3, 0.5, 0.63])
PHI2 = np.array([0.01, 0.1, 0.4, 0.7, 0.81])
THETA = 0.37  # m^2/s^2


def test_dilute_elastic_3d_is_chapman_enskog():
    m = RHO * math.pi * D ** 3 / 6.0
    ce = (75.0 / 64.0) * (m / D ** 2) * math.sqrt(THETA / math.pi)
    assert ce == pytest.approx((75.0 / 384.0) * math.sqrt(math.pi) * RHO * D * math.sqrt(THETA), rel=1e-14)
    assert LunConductivity(P3, 1.0).kappa(1e-10, THETA) == pytest.approx(ce, rel=1e-8)


def test_dilute_elastic_2d_is_chapman_enskog():
    # lambda0 = (2/d) k_B sqrt(k_B T/(pi m)); with k_B T -> m Theta, kappa = (m/k_B) lambda0.
    m = RHO * math.pi * D ** 2 / 4.0
    ce = (2.0 / D) * m * math.sqrt(THETA / math.pi)
    assert ce == pytest.approx(0.5 * math.sqrt(math.pi) * RHO * D * math.sqrt(THETA), rel=1e-14)
    assert EnskogDiskConductivity(P2, 1.0).kappa(1e-10, THETA) == pytest.approx(ce, rel=1e-8)


def test_dense_elastic_3d_is_enskog():
    k0 = (75.0 / 384.0) * math.sqrt(math.pi) * RHO * D
    g = g0_formula(PHI3, 3)
    enskog = k0 * (1 / g + 4.8 * PHI3 + (9 / 25) * (1 + 32 / (9 * math.pi)) * 16 * PHI3 ** 2 * g)
    lun = LunConductivity(P3, 1.0)
    np.testing.assert_allclose(lun.kappa_hat(PHI3), enskog, rtol=1e-13)
    _, coll = lun.kinetic_and_collisional(PHI3, THETA)
    np.testing.assert_allclose(coll, 4 / math.sqrt(math.pi) * RHO * D * PHI3 ** 2 * g * math.sqrt(THETA),
                               rtol=1e-13)


def test_dense_elastic_2d_is_enskog_disks():
    k0 = 0.5 * math.sqrt(math.pi) * RHO * D
    g = g0_formula(PHI2, 2)
    y = 2 * PHI2 * g
    enskog = k0 / g * (1 + 1.5 * y + (9 / 16) * (1 + 16 / (9 * math.pi)) * y ** 2)
    jr = 2 / math.sqrt(math.pi) * RHO * D * PHI2 ** 2 * g * (1 + 9 * math.pi / 16 * (1 + 2 / (3 * PHI2 * g)) ** 2)
    kh = EnskogDiskConductivity(P2, 1.0).kappa_hat(PHI2)
    np.testing.assert_allclose(kh, enskog, rtol=1e-13)
    np.testing.assert_allclose(kh, jr, rtol=1e-13)


@pytest.mark.parametrize("e", [1.0, 0.9, 0.6, 0.3, 0.05])
def test_generic_d3_coefficients_are_lun(e):
    eta = (1 + e) / 2
    a, b1, b2, c = enskog_coefficients(3, e)
    assert (a, b1, b2, c) == pytest.approx((8 / (eta * (41 - 33 * eta)), 2.4 * eta,
                                            2.4 * eta ** 2 * (4 * eta - 3), 512 / (25 * math.pi) * eta), rel=1e-14)


def test_e_dependence():
    phi = 1e-10
    k3 = [LunConductivity(P3, e).kappa_hat(phi) for e in (1.0, 0.8)]
    assert k3[1] / k3[0] == pytest.approx(32 / (1.8 * (49 - 33 * 0.8)), rel=1e-8)  # Lun: 1/(eta(41-33eta))
    assert k3[1] < k3[0]
    k2 = [EnskogDiskConductivity(P2, e).kappa_hat(phi) for e in (1.0, 0.8)]
    assert k2[1] / k2[0] == pytest.approx(8 / (1.8 * (19 - 15 * 0.8)), rel=1e-8)
    assert k2[1] < k2[0]
    # collisional parts scale with (1 + e)/2 in both dimensions
    for cls, p, ph in ((LunConductivity, P3, PHI3), (EnskogDiskConductivity, P2, PHI2)):
        c1 = cls(p, 1.0).kinetic_and_collisional(ph, THETA)[1]
        c8 = cls(p, 0.8).kinetic_and_collisional(ph, THETA)[1]
        np.testing.assert_allclose(c8 / c1, 0.9, rtol=1e-13)
    # positive over the whole (e, phi) range
    for cls, p in ((LunConductivity, P3), (EnskogDiskConductivity, P2)):
        phi = np.linspace(1e-4, p.packing - 1e-4, 400)
        for e in (1e-3, 0.2, 0.5, 0.8, 1.0):
            assert np.all(cls(p, e).kappa_hat(phi) > 0)


def test_kappa_proportional_to_sqrt_theta():
    for cond, phi in ((LunConductivity(P3, 0.7), 0.35), (EnskogDiskConductivity(P2, 0.7), 0.5)):
        th = np.array([0.0, 1e-6, 0.02, 4.0])
        np.testing.assert_allclose(cond.kappa(phi, th), cond.kappa_hat(phi) * np.sqrt(th), rtol=1e-15)
        assert cond.kappa(phi, 4.0) == pytest.approx(2 * cond.kappa(phi, 1.0), rel=1e-15)


@pytest.mark.parametrize("e", [1.0, 0.85, 0.4])
def test_numba_kernel_equals_numpy(e):
    for cond, phis in ((LunConductivity(P3, e), PHI3), (EnskogDiskConductivity(P2, e), PHI2)):
        ref = cond.kappa_hat(phis)
        args = cond.kernel_args()
        got = np.array([kappa_hat_kernel(float(x), args) for x in phis])
        np.testing.assert_allclose(got, ref, rtol=1e-13)
        kern = cond.make_kernel()
        np.testing.assert_allclose([kern(float(x)) for x in phis], ref, rtol=1e-13)
        assert kappa_kernel(float(phis[2]), THETA, args) == pytest.approx(
            cond.kappa(phis[2], THETA), rel=1e-13)


@pytest.mark.parametrize("e", [1.0, 0.85, 0.4])
def test_lun_equals_the_literal_mfix_form(e):
    """Lun et al. (1984) as written in MFIX gt_pde_lun (no gas), against the package's kernel."""
    eta = 0.5 * (1.0 + e)
    g = g0_formula(PHI3, 3)
    k_dil = 75.0 * RHO * D * math.sqrt(math.pi) / (48.0 * eta * (41.0 - 33.0 * eta))
    epg = eta * PHI3 * g
    lit = (k_dil / g) * ((1.0 + 2.4 * epg) * (1.0 + 2.4 * eta * (4.0 * eta - 3.0) * epg)
                         + (64.0 / (25.0 * math.pi)) * (41.0 - 33.0 * eta) * epg * epg)
    np.testing.assert_allclose(LunConductivity(P3, e).kappa_hat(PHI3), lit, rtol=1e-13)


def test_factory_and_model_i():
    """The factory gives the default theory's conductivity (Garzo-Dufty; closures.theories), and
    Lun's / the disks' below Garzo-Dufty's range (e = 0.3) with a warning."""
    assert type(conductivity_for(P3, 0.9)).__name__ == "GarzoDuftySpheresConductivity"
    assert type(conductivity_for(P2, 0.9)).__name__ == "GarzoDuftyDisksConductivity"
    with pytest.warns(UserWarning, match="using lun"):
        assert isinstance(conductivity_for(P3, 0.3), LunConductivity)
    with pytest.warns(UserWarning, match="using lun"):
        assert isinstance(conductivity_for(P2, 0.3), EnskogDiskConductivity)
    with pytest.raises(ValueError, match="dim=3"):
        LunConductivity(P2, 0.9)
    model = ModelI(P2, ConstantRestitution(0.9), CoulombFriction(0.3, 0.1))
    e_eff = float(model.effective_restitution(1.0))
    c = EnskogDiskConductivity.from_model(model)
    assert c.e == pytest.approx(e_eff, rel=1e-12)
    assert EnskogDiskConductivity.from_model(model, 0.01).e == pytest.approx(e_eff, rel=1e-12)
    assert c.with_restitution(0.5).e == 0.5


def test_jj_sink_hand_value():
    wall = JohnsonJacksonWall(0.8)
    phi, th = 0.3, 0.05
    g = (2 - phi) / (2 * (1 - phi) ** 3)
    hand = math.sqrt(3) * math.pi / (4 * 0.64) * (1 - 0.64) * RHO * phi * g * th ** 1.5
    assert wall.sink(P3, phi, th) == pytest.approx(hand, rel=1e-14)
    assert wall.coefficient(P2) == pytest.approx(math.sqrt(3) * math.pi * 0.36 / (4 * 0.82), rel=1e-14)
    assert JohnsonJacksonWall(0.8, phi_max=0.6).coefficient(P3) == pytest.approx(
        math.sqrt(3) * math.pi * 0.36 / 2.4, rel=1e-14)
    assert JohnsonJacksonWall(1.0).sink(P3, phi, th) == 0.0
    assert np.all(JohnsonJacksonWall(1.0).sink(P2, PHI2, 0.1) == 0.0)
    # Robin form: kappa * (-C Theta) = -gamma_w
    cond = LunConductivity(P3, 0.9)
    c = wall.robin_coefficient(P3, phi, cond.kappa_hat(phi))
    assert cond.kappa(phi, th) * c * th == pytest.approx(wall.sink(P3, phi, th), rel=1e-13)


def test_jj_partial_slip_hand_value_and_refusals():
    """F = sqrt(3) pi phi' rho phi g0 sqrt(Theta) / (6 phi_max) (MFIX calc_grbdry's F_2), 0 for a
    specular JJ wall; "partial-slip" needs a specularity in [0, 1] and refuses the other momenta."""
    phi, th = 0.3, 0.05
    g = (2 - phi) / (2 * (1 - phi) ** 3)
    wall = JohnsonJacksonWall(0.8, specularity=0.25)
    assert wall.momentum == "partial-slip" and wall.tangential_sign == 1.0
    hand = math.sqrt(3) * math.pi * 0.25 / (6 * 0.64) * RHO * phi * g * math.sqrt(th)
    assert wall.friction(P3, phi, th) == pytest.approx(hand, rel=1e-14)
    assert JohnsonJacksonWall(0.8).friction(P3, phi, th) == 0.0
    assert JohnsonJacksonWall(0.8, specularity=0.0).slip_coefficient(P2) == 0.0
    assert JohnsonJacksonWall(0.8, specularity=1.0).slip_coefficient(P2) == pytest.approx(
        math.sqrt(3) * math.pi / (6 * 0.82), rel=1e-14)
    for sp in (-0.1, 1.01, math.nan):
        with pytest.raises(ValueError, match=r"specularity \(Johnson-Jackson specularity coefficient\)"):
            JohnsonJacksonWall(0.9, specularity=sp)
    with pytest.raises(ValueError, match="does not fit momentum='no-slip'"):
        JohnsonJacksonWall(0.9, momentum="no-slip", specularity=0.5)
    with pytest.raises(ValueError, match="needs specularity"):
        JohnsonJacksonWall(0.9, momentum="partial-slip")
    with pytest.raises(ValueError, match=r"momentum \(the wall's velocity condition\) must be one of \['no-slip', "
                                         r"'specular'\]"):
        AdiabaticWall(momentum="partial-slip")


@pytest.mark.parametrize("e_w", [0.0, -0.2, 1.0001, math.nan, "x"])
def test_bad_e_w(e_w):
    with pytest.raises(ValueError, match=r"e_w \(particle-wall restitution\)"):
        JohnsonJacksonWall(e_w)


def test_bad_inputs():
    wall = JohnsonJacksonWall(0.9)
    lun = LunConductivity(P3, 0.9)
    disk = EnskogDiskConductivity(P2, 0.9)
    for call in (lambda: wall.sink(P3, 0.64, 0.1), lambda: wall.sink(P2, 0.82, 0.1),
                 lambda: lun.kappa_hat(0.64), lambda: disk.kappa(0.82, 0.1), lambda: lun.kappa_hat(0.0)):
        with pytest.raises(ValueError, match=r"phi \((volume|area) fraction\)"):
            call()
    for call in (lambda: wall.sink(P3, 0.3, -1e-9), lambda: lun.kappa(0.3, -1.0),
                 lambda: disk.kappa(0.3, np.array([0.1, -0.1]))):
        with pytest.raises(ValueError, match=r"theta must be >= 0"):
            call()
    for e in (0.0, 1.01, math.nan):
        with pytest.raises(ValueError, match=r"e \(restitution in the conductivity\)"):
            conductivity_for(P3, e)
    with pytest.raises(ValueError, match="phi_max"):
        JohnsonJacksonWall(0.9, phi_max=1.0)
    with pytest.raises(ValueError, match="kappa_hat"):
        wall.robin_coefficient(P3, 0.3, 0.0)
    for t in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(ValueError, match=r"theta_w \(wall temperature\)"):
            ThermalWall(t)
    assert ThermalWall(0.2).theta_w == 0.2
    assert AdiabaticWall() == AdiabaticWall() and PeriodicBoundary() == PeriodicBoundary()
