"""Garzo & Dufty's first-order cooling rate zeta_U (closures.garzo_dufty_cooling) and its place in
the linear theory (closures.stability, ``zeta_u=True``).

* D = 3: MFIX's GD_99 ``zeta1`` (model/kintheory_mod.f, CALC_GD_99_ENERGY_DISSIPATION_SS), its
  Fortran transcribed here with the Carnahan-Starling chi written out;
* zeta_10: MFIX's polydisperse GHD ``zeta10`` (model/GhdTheory/cooling_rate_tc.f) for one species,
  and a Monte Carlo evaluation of the Enskog cooling integral with the partner's Maxwellian at the
  flow u(r + sigma k) in D = 2 and 3 (the derivation of the module docstring, done numerically);
* e = 1 and phi -> 0: zeta_U = 0; zeta_11/|zeta_10| within the module's stated bounds;
* the linear theory: only the theta' row's w entry changes, by -i k zeta_U; the heat critical size
  (det M = 0) is unchanged; a transport without zeta_U is refused.
"""

import math

import numpy as np
import pytest

from closures import ClassicalKT, ConstantRestitution, Particles
from closures.garzo_dufty_cooling import zeta_u, zeta_u_parts
from closures.stability import critical_wavenumbers, hcs_coefficients, longitudinal_matrix, longitudinal_modes
from closures.transport import transport_for_model

SPHERES = Particles(3, 0.003, 7800.0)
DISKS = Particles.monolayer_spheres(0.003, 7800.0)


def cs_chi(phi):
    return (2 - phi) / (2 * (1 - phi) ** 3)


def mfix_gd99_zeta1(EP_SM, C_E):
    """MFIX CALC_GD_99_ENERGY_DISSIPATION_SS's zeta1 (transcribed; Chi = Carnahan-Starling)."""
    Chi = cs_chi(EP_SM)
    press_star = 1 + 2 * (1 + C_E) * EP_SM * Chi
    c_star = 32 * (1 - C_E) * (1 - 2 * C_E * C_E) / (81 - 17 * C_E + 30 * C_E * C_E * (1 - C_E))
    zeta0_star = 5 / 12 * Chi * (1 - C_E * C_E) * (1 + 3 / 32 * c_star)
    nu_gamma_star = ((1 + C_E) / 48) * Chi * (128 - 96 * C_E + 15 * C_E * C_E - 15 * C_E ** 3
                                              + (c_star / 64) * (15 * C_E ** 3 - 15 * C_E * C_E + 498 * C_E - 434))
    lambda_num = 3 / 8 * ((1 - C_E) * (5 * C_E * C_E + 4 * C_E - 1)
                          + (c_star / 12) * (159 * C_E + 3 * C_E * C_E - 19 * C_E - 15 * C_E ** 3)) * (1 + C_E)
    cd_num = ((4 / 15) * lambda_num * EP_SM * Chi + (press_star - 1) * (2 / 3 - C_E) * c_star) / (
        0.5 * zeta0_star + nu_gamma_star + (5 * c_star / 64) * (1 + 3 * c_star / 64) * Chi * (1 - C_E * C_E))
    return -(1 - C_E) * (press_star - 1) + 5 / 32 * (1 - C_E * C_E) * (1 + 3 * c_star / 64) * Chi * cd_num


@pytest.mark.parametrize("e", [0.5, 0.7, 0.8, 0.9, 0.97])
def test_3d_is_mfix_gd_99(e):
    phi = np.array([1e-3, 0.05, 0.1, 0.25, 0.4, 0.55])
    want = np.array([mfix_gd99_zeta1(f, e) for f in phi])
    cond = transport_for_model(ClassicalKT(SPHERES, ConstantRestitution(e)), theory="garzo-dufty").conductivity
    assert np.allclose(cond.zeta_u(phi), want, rtol=1e-12, atol=0)
    assert np.allclose(zeta_u(3, e, phi, cs_chi(phi)), want, rtol=1e-12, atol=0)


def test_zeta10_is_mfix_ghd_one_species():
    """cooling_rate_tc.f's zeta10 with s = 1 (mu_ij = 1/2, T_i = T): -(2 pi/3) n sigma^3 mu chi (1 - alpha^2)."""
    for e in (0.6, 0.8, 0.95):
        for phi in (0.05, 0.3):
            n = 6 * phi / math.pi  # sigma = 1
            ghd = -2 * math.pi / (3 * n) * n * n * 0.5 * cs_chi(phi) * (1 - e * e)
            assert zeta_u_parts(3, e, phi, cs_chi(phi))[0] == pytest.approx(ghd, rel=1e-13)


def _unit_vectors(rng, n, dim):
    v = rng.standard_normal((n, dim))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


@pytest.mark.parametrize("dim", [2, 3])
def test_zeta10_by_monte_carlo_of_the_enskog_cooling_integral(dim):
    """zeta = (1-e^2) sigma^{D-1} chi/(4 D n T/m) int dv1 dv2 dk Theta(k.g)(k.g)^3 f(v1) f(r + sigma k, v2)
    with f Maxwellian about u(r) and u(r + sigma k) = u + sigma k.grad u, div u = 1 (pure
    compression along x): zeta^(0) and zeta_10 from the same samples (m = T = sigma = 1, chi = 1)."""
    rng = np.random.default_rng(7)
    n_s = 2_000_000
    v1 = rng.standard_normal((n_s, dim))
    v2 = rng.standard_normal((n_s, dim))
    k = _unit_vectors(rng, n_s, dim)
    kg = np.einsum("ij,ij->i", k, v1 - v2)
    w = np.where(kg > 0, kg ** 3, 0.0)
    # f(r + sigma k, v2) = f_M(v2) [1 + sigma k_x (dux/dx) v2_x] (m/T = 1): the first-order weight
    first = w * k[:, 0] * v2[:, 0]
    area = 2 * math.pi ** (dim / 2) / math.gamma(dim / 2)  # the unit sphere's surface (dk integral)
    e, phi = 0.8, 0.1
    n = phi * 2 ** (dim - 1) * dim * math.gamma(dim / 2) / math.pi ** (dim / 2)  # n sigma^D
    pref = (1 - e * e) * n * n * area / (4 * dim * n)
    z0, z0_se = pref * w.mean(), pref * w.std() / math.sqrt(n_s)
    z10, z10_se = pref * first.mean(), pref * first.std() / math.sqrt(n_s)
    assert abs(z0 - 2 ** dim / math.sqrt(math.pi) * phi * (1 - e * e)) < 5 * z0_se
    assert abs(z10 - zeta_u_parts(dim, e, phi, 1.0)[0]) < 5 * z10_se
    assert z10_se < 0.01 * abs(z10)  # the check resolves zeta_10 to 1 %


@pytest.mark.parametrize("dim, bound", [(3, 0.0100), (2, 0.0171)])
def test_limits_and_the_kinetic_part_bound(dim, bound):
    phi = np.array([1e-9, 1e-3, 0.1, 0.3])
    chi = np.ones_like(phi)
    assert np.all(zeta_u(dim, 1.0, phi, chi) == 0.0)
    for e in np.linspace(0.387, 0.999, 60):
        z10, z11 = zeta_u_parts(dim, e, phi, 1.0 + phi)
        assert np.all(z10 < 0) and np.all(z11 > 0)
        ratio = z11 / -z10
        assert np.allclose(ratio, ratio[0], rtol=1e-12)  # independent of phi
        assert ratio[0] < bound
        zu = z10 + z11
        assert abs(zu[0]) < 1e-8 and np.allclose(zu[:2] / phi[:2], zu[0] / phi[0], rtol=1e-2)  # linear in phi


@pytest.mark.parametrize("particles", [SPHERES, DISKS])
def test_linear_theory_entry_and_unchanged_heat_critical_size(particles):
    e, phi = 0.7, 0.1
    model = ClassicalKT(particles, ConstantRestitution(e))
    tr = transport_for_model(model, theory="garzo-dufty")
    zu = float(tr.conductivity.zeta_u(phi))
    assert hcs_coefficients(model, tr, phi, zeta_u=True).zeta_u == zu < 0
    k = np.array([50.0, 400.0])
    diff = longitudinal_matrix(model, tr, phi, k, zeta_u=True) - longitudinal_matrix(model, tr, phi, k)
    want = np.zeros_like(diff)
    want[:, 2, 1] = -1j * k * zu
    assert np.allclose(diff, want, rtol=1e-14, atol=0)
    _, k_h = critical_wavenumbers(model, tr, phi)
    lam = longitudinal_modes(model, tr, phi, k_h, zeta_u=True)
    assert np.min(np.abs(lam)) < 1e-9 * np.max(np.abs(lam))  # det M = 0 at the same k_h
    assert not np.allclose(lam, longitudinal_modes(model, tr, phi, k_h))


def test_refused_without_garzo_dufty():
    model = ClassicalKT(SPHERES, ConstantRestitution(0.8))
    with pytest.raises(ValueError, match="zeta_u"):
        hcs_coefficients(model, transport_for_model(model, theory="lun"), 0.1, zeta_u=True)
    with pytest.raises(ValueError, match="first Sonine"):
        hcs_coefficients(model, transport_for_model(model, theory="garzo-dufty-msa"), 0.1, zeta_u=True)
