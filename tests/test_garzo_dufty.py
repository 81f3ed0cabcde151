"""Garzo & Dufty (1999) transport (closures.garzo_dufty and its family files).

* 3D numbers against MFIX's ``gt_pde_gd`` (model/calc_mu_s.f, KT_TYPE = GD_99, no gas), its
  Fortran transcribed here independently of the package (Carnahan-Starling chi and its derivative
  written out too); MFIX's mu with the logarithmic density derivative (closures.garzo_dufty says why);
* e = 1: the package's elastic Enskog closures (Lun in 3D, Enskog disks in 2D), mu = 0;
* phi -> 0: the dilute Brey-Dufty-Kim-Santos (1998) values in D = 2 and 3;
* selection by name, the default unchanged, and the linear theory's shear critical size
  L = 2 pi sqrt(2 nu_hat/zeta_hat) with Garzo-Dufty and with Lun at e = 0.9, phi = 0.1.
"""

import math

import numpy as np
import pytest

from closures import ClassicalKT, ConstantRestitution, Particles
from closures.conductivity import REGISTRY as CONDUCTIVITY
from closures.conductivity import conductivity_for_model
from closures.errors import TheoryRangeError
from closures.pressure import REGISTRY as PRESSURE
from closures.stability import critical_lengths, dissipation_coefficient
from closures.transport import transport_for_model
from closures.viscosity import BULK_REGISTRY, SHEAR_REGISTRY

SPHERES = Particles(3, 0.003, 7800.0)
DISKS = Particles.monolayer_spheres(0.003, 7800.0)
THETA = 2.5e-3  # m^2/s^2


def cs_chi(phi):
    return (2 - phi) / (2 * (1 - phi) ** 3)


def cs_dchi(phi):  # d/dphi of (2 - phi)/(2 (1 - phi)^3)
    return (-(1 - phi) + 3 * (2 - phi)) / (2 * (1 - phi) ** 4)


def mfix_gd(phi, C_E, theta, d_p, ro_s, log_derivative=True):
    """(Mu_s_v, Mu_b_v, Kth_s, Kphi_s) of MFIX gt_pde_gd with SWITCH = 0 (transcribed)."""
    PI = math.pi
    M_PM = PI / 6 * d_p ** 3 * ro_s
    NU_PM = ro_s * phi / M_PM
    Chi, dC = cs_chi(phi), cs_dchi(phi)
    dlog = dC / Chi if log_derivative else dC  # MFIX writes EP_SM*dChiOdphi
    press_star = 1 + 2 * (1 + C_E) * phi * Chi
    c_star = 32 * (1 - C_E) * (1 - 2 * C_E ** 2) / (81 - 17 * C_E + 30 * C_E ** 2 * (1 - C_E))
    zeta0_star = 5 / 12 * Chi * (1 - C_E ** 2) * (1 + 3 / 32 * c_star)
    nu_eta_star = Chi * (1 - 0.25 * (1 - C_E) ** 2) * (1 - c_star / 64)
    gamma_star = 4 / 5 * 32 / PI * phi ** 2 * Chi * (1 + C_E) * (1 - c_star / 32)
    eta_k_star = (1 - 2 / 5 * (1 + C_E) * (1 - 3 * C_E) * phi * Chi) / (nu_eta_star - 0.5 * zeta0_star)
    eta_star = eta_k_star * (1 + 4 / 5 * phi * Chi * (1 + C_E)) + 3 / 5 * gamma_star
    eta0 = 5 * M_PM * math.sqrt(theta / PI) / (16 * d_p ** 2)
    kappa0 = 15 / 4 * eta0
    nu_kappa_star = Chi / 3 * (1 + C_E) * (1 + 33 / 16 * (1 - C_E) + (19 - 3 * C_E) / 1024 * c_star)
    kappa_k_star = 2 / 3 * (1 + 0.5 * (1 + press_star) * c_star + 3 / 5 * phi * Chi * (1 + C_E) ** 2
                            * (2 * C_E - 1 + (0.5 * (1 + C_E) - 5 / (3 * (1 + C_E))) * c_star)) / (nu_kappa_star - 2 * zeta0_star)
    kappa_star = (kappa_k_star * (1 + 6 / 5 * phi * Chi * (1 + C_E))
                  + 256 / 25 * phi ** 2 / PI * Chi * (1 + C_E) * (1 + 7 / 32 * c_star))
    qmu_k_star = 2 * ((1 + phi * dlog) * zeta0_star * kappa_k_star
                      + (press_star / 3 + 2 / 3 * phi * (1 + C_E) * (Chi + phi * dC)) * c_star
                      - 4 / 5 * phi * Chi * (1 + phi / 2 * dlog) * (1 + C_E)
                      * (C_E * (1 - C_E) + 0.25 * (4 / 3 + C_E * (1 - C_E)) * c_star)) / (2 * nu_kappa_star - 3 * zeta0_star)
    qmu_star = qmu_k_star * (1 + 6 / 5 * phi * Chi * (1 + C_E))
    return eta0 * eta_star, eta0 * gamma_star, kappa0 * kappa_star, theta * kappa0 / NU_PM * qmu_star


@pytest.mark.parametrize("e", [0.95, 0.8, 0.6])
def test_3d_is_mfix_gt_pde_gd(e):
    phi = np.array([1e-3, 0.05, 0.2, 0.4, 0.55])
    eta = SHEAR_REGISTRY.create("garzo-dufty", SPHERES, e).shear_viscosity(phi, THETA)
    zeta = BULK_REGISTRY.create("garzo-dufty", SPHERES, e).bulk_viscosity(phi, THETA)
    cond = CONDUCTIVITY.create("garzo-dufty", SPHERES, e)
    want = np.array([mfix_gd(f, e, THETA, SPHERES.diameter, SPHERES.density) for f in phi]).T
    np.testing.assert_allclose(eta, want[0], rtol=1e-12)
    np.testing.assert_allclose(zeta, want[1], rtol=1e-12)
    np.testing.assert_allclose(cond.kappa(phi, THETA), want[2], rtol=1e-12)
    np.testing.assert_allclose(cond.mu_number_density(phi, THETA), want[3], rtol=1e-12)
    p = PRESSURE.create("garzo-dufty", SPHERES, e).pressure(phi, THETA)
    np.testing.assert_allclose(p, SPHERES.density * phi * THETA * (1 + 2 * (1 + e) * phi * cs_chi(phi)), rtol=1e-13)


def test_mfix_literal_density_derivative_differs():
    """MFIX's 1 + phi dchi/dphi (not divided by chi) is a different mu when dense: 3D, e = 0.8."""
    lit = mfix_gd(0.4, 0.8, THETA, SPHERES.diameter, SPHERES.density, log_derivative=False)[3]
    mu = CONDUCTIVITY.create("garzo-dufty", SPHERES, 0.8).mu_number_density(0.4, THETA)
    assert abs(lit / mu - 1) > 0.05


@pytest.mark.parametrize("dim, particles, old", [(3, SPHERES, "lun"), (2, DISKS, "enskog-disks")])
def test_elastic_limit_is_enskog(dim, particles, old):
    """Both Sonine approximations (the "-msa" names: tests/test_garzo_dufty_msa.py) at e = 1."""
    phi = np.array([1e-4, 0.1, 0.3, 0.5])
    for gd in ("garzo-dufty", "garzo-dufty-msa"):
        gd = gd if dim == 3 else gd + "-disks"
        for reg, method in ((SHEAR_REGISTRY, "shear_viscosity_hat"), (BULK_REGISTRY, "bulk_viscosity_hat"),
                            (CONDUCTIVITY, "kappa_hat"), (PRESSURE, "pressure_hat")):
            np.testing.assert_allclose(getattr(reg.create(gd, particles, 1.0), method)(phi),
                                       getattr(reg.create(old, particles, 1.0), method)(phi), rtol=1e-13)
        assert np.all(CONDUCTIVITY.create(gd, particles, 1.0).mu_hat(phi) == 0.0)


def bdks(d, a, nu_eta_a2=-1 / 32, nu_kappa_a2=None):
    """Dilute (chi = 1) eta*, kappa*, mu* of Brey, Dufty, Kim & Santos (1998) with a2 = c*/2; the
    a2 terms of nu_eta* (a factor 1 + nu_eta_a2 a2) and nu_kappa* (its bracket's nu_kappa_a2(d, a) a2)
    are the first Sonine ones unless given (the modified Sonine ones: tests/test_garzo_dufty_msa.py)."""
    a2 = 16 * (1 - a) * (1 - 2 * a * a) / (9 + 24 * d - a * (41 - 8 * d) + 30 * (1 - a) * a * a)
    zeta = (d + 2) / (4 * d) * (1 - a * a) * (1 + 3 * a2 / 16)
    nu_eta = 3 / (4 * d) * (1 - a + 2 * d / 3) * (1 + a) * (1 + nu_eta_a2 * a2)
    k_a2 = (4 + 5 * d - 3 * (4 - d) * a) / 512 if nu_kappa_a2 is None else nu_kappa_a2(d, a)
    nu_kappa = (1 + a) / d * ((d - 1) / 2 + 3 * (d + 8) * (1 - a) / 16 + k_a2 * a2)
    kappa = (d - 1) / d * (1 + 2 * a2) / (nu_kappa - 2 * zeta)
    mu = 2 * zeta * (kappa + (d - 1) * a2 / (d * zeta)) / (2 * nu_kappa - 3 * zeta)
    return 1 / (nu_eta - zeta / 2), kappa, mu


def dilute_values(name, particles, e, phi=1e-9):
    """(eta*, kappa*, mu*) of the registered closures ``name`` at a dilute ``phi`` (reduced by
    eta0, kappa0 and Theta kappa0/n)."""
    dim = particles.dim
    eta0 = {3: 5 * math.sqrt(math.pi) / 96, 2: math.sqrt(math.pi) / 8}[dim] * particles.density * particles.diameter
    k0 = dim * (dim + 2) / (2 * (dim - 1)) * eta0
    cond = CONDUCTIVITY.create(name, particles, e)
    return (SHEAR_REGISTRY.create(name, particles, e).shear_viscosity_hat(phi) / eta0,
            cond.kappa_hat(phi) / k0, cond.mu_hat(phi) * phi / k0)


@pytest.mark.parametrize("dim, particles", [(3, SPHERES), (2, DISKS)])
@pytest.mark.parametrize("e", [0.9, 0.7])
def test_dilute_limit_is_bdks(dim, particles, e):
    gd = "garzo-dufty" if dim == 3 else "garzo-dufty-disks"
    want = bdks(dim, e)
    assert dilute_values(gd, particles, e) == pytest.approx(want, rel=1e-7)
    assert want[2] > 0


def test_selection_by_name_the_default_and_its_fallback():
    """Garzo-Dufty is the default theory (the DSMC's verdict, docs/transport_families.md); below its
    first Sonine's range (3D e_eff < 0.387, 2D < 0.368: a coefficient <= 0 below packing) the default
    falls back to Lun / Enskog disks with a warning, and the theory named explicitly refuses."""
    model = ClassicalKT(SPHERES, ConstantRestitution(0.9))
    assert [type(c).__name__ for c in transport_for_model(model)] == [
        "GarzoDuftySpheresPressure", "GarzoDuftySpheresShearViscosity", "GarzoDuftySpheresBulkViscosity",
        "GarzoDuftySpheresConductivity"]
    assert [type(c).__name__ for c in transport_for_model(model, theory="lun")] == [
        "LunPressure", "LunShearViscosity", "LunBulkViscosity", "LunConductivity"]
    assert type(conductivity_for_model(model)).__name__ == "GarzoDuftySpheresConductivity"
    for particles, e_ok, e_bad, fallback in ((SPHERES, 0.39, 0.38, "lun"), (DISKS, 0.37, 0.36, "enskog-disks")):
        assert transport_for_model(ClassicalKT(particles, ConstantRestitution(e_ok))).conductivity.registry_name \
            != fallback
        bad = ClassicalKT(particles, ConstantRestitution(e_bad))
        with pytest.warns(UserWarning, match="garzo-dufty refuses this model .* using lun"):
            tr = transport_for_model(bad)
        assert all(c.registry_name == fallback for c in tr)
        with pytest.warns(UserWarning, match="conductivity: garzo-dufty refuses"):
            assert conductivity_for_model(bad).registry_name == fallback
        with pytest.raises(TheoryRangeError, match="first-Sonine Garzo-Dufty coefficients fail"):
            transport_for_model(bad, theory="garzo-dufty")
    gd = transport_for_model(model, theory="garzo-dufty")
    assert all(c.registry_name == "garzo-dufty" for c in gd)
    disks = transport_for_model(ClassicalKT(DISKS, ConstantRestitution(0.9)), theory="garzo-dufty")
    assert all(c.registry_name == "garzo-dufty-disks" for c in disks)
    assert transport_for_model(model, "lun", theory="garzo-dufty").conductivity.registry_name == "lun"
    with pytest.raises(ValueError, match="theory must be one of"):
        transport_for_model(model, theory="gd")


def test_shear_critical_size_garzo_dufty_vs_lun():
    """L_shear = 2 pi sqrt(2 nu_hat/zeta_hat), nu_hat = eta_hat/(rho phi), zeta_hat = (2/N) c_n X coef;
    eta_hat written out here (Lun: the Enskog form; GD: MFIX's formula above)."""
    e, phi = 0.9, 0.1
    model = ClassicalKT(SPHERES, ConstantRestitution(e))
    chi = cs_chi(phi)
    zeta_hat = (2 / 3) * 12 * (1 - e * e) * phi * chi / (SPHERES.diameter * math.sqrt(math.pi))
    assert dissipation_coefficient(model) == pytest.approx(1 - e * e, rel=1e-12)
    eta0 = 5 * math.sqrt(math.pi) / 96 * SPHERES.density * SPHERES.diameter
    eta_e = (1 + e) / 2
    pg = phi * chi
    lun = eta0 * ((1 + 1.6 * eta_e * pg) * (1 + 1.6 * eta_e * (3 * eta_e - 2) * pg) / (eta_e * (2 - eta_e) * chi)
                  + 0.6 * eta_e * 256 / (5 * math.pi) * phi * pg)
    gd = mfix_gd(phi, e, 1.0, SPHERES.diameter, SPHERES.density)[0]
    for name, eta_hat in (("lun", lun), ("garzo-dufty", gd)):
        want = 2 * math.pi * math.sqrt(2 * eta_hat / (SPHERES.density * phi) / zeta_hat)
        got = critical_lengths(model, transport_for_model(model, theory=name), phi)[0]
        assert got == pytest.approx(want, rel=1e-12)
    l_gd = critical_lengths(model, transport_for_model(model, theory="garzo-dufty"), phi)[0]
    l_lun = critical_lengths(model, transport_for_model(model, theory="lun"), phi)[0]
    assert l_gd / l_lun == pytest.approx(math.sqrt(gd / lun), rel=1e-12)
    assert l_gd > l_lun  # the cooling term raises the kinetic viscosity


def test_strong_inelasticity_refused_or_positive():
    """Every accepted (e, dim) has kappa, eta, mu > 0 up to packing; refusals name the coefficient."""
    for reg in (SHEAR_REGISTRY, CONDUCTIVITY):
        for particles, name in ((SPHERES, "garzo-dufty"), (DISKS, "garzo-dufty-disks")):
            for e in (0.05, 0.2, 0.5):
                try:
                    law = reg.create(name, particles, e)
                except ValueError as err:
                    assert "<= 0 below packing" in str(err)
                    continue
                phi = np.linspace(1e-6, law.radial.packing * (1 - 1e-9), 500)
                vals = law.shear_viscosity_hat(phi) if reg is SHEAR_REGISTRY else law.kappa_hat(phi)
                assert np.all(vals > 0)


@pytest.mark.parametrize("dim", [3, 2])
def test_density_gradient_heat_flux_in_the_hydrodynamic_rate(dim):
    """A gas at rest at uniform Theta with phi = phi0 (1 + 0.2 cos(2 pi x/L)), Garzo-Dufty transport
    (e = 0.7): the hydrodynamic level's diffusive energy rate is d/dx(mu_hat(phi) Theta^{3/2} dphi/dx)
    (q = -mu_phi grad phi: kappa grad Theta and the viscous stress vanish here), computed here from
    the closure's own mu_hat by exact differentiation of phi(x); the kernel's rate converges to it at
    second order (error ratio > 3.5 per halving; the centred flux's truncation error, measured 4.6e-3
    and 1.16e-3 of the largest rate at 32 and 64 cells in 3D) and is within 1.5e-3 at 64; with Lun's /
    Enskog-disk transport (no mu) the same rate is zero to round-off."""
    import pde

    from continuum.discretisation import hydro_kernels as hk
    from continuum.equations.hydro import build_hydro_problem

    particles = Particles(dim, 2e-3, 7800.0 if dim == 3 else 7800.0 * 2e-3)
    model = ClassicalKT(particles, ConstantRestitution(0.7))
    theory = "garzo-dufty"  # (the family of the particles' dimension)
    length, phi0, theta = 0.05, 0.2, 2.5e-3
    k = 2 * math.pi / length
    errs = []
    for n in (32, 64):
        grid = pde.CartesianGrid([[0.0, length]], [n], periodic=True)
        x = grid.cell_coords[..., 0]
        phi = phi0 * (1 + 0.2 * np.cos(k * x))
        rates = []
        for tr in (transport_for_model(model, theory=theory), transport_for_model(model, theory="lun")):
            pr = build_hydro_problem(model, grid, "periodic", phi, theta, transport=tr)
            U = pr.padded(pr.initial_state().data)
            nw, nv = pr.nd + 3, U.shape[0]
            dU = np.zeros_like(U)
            hk.stage(U, np.zeros((nw,) + U.shape[1:]), np.zeros((hk.NCOEF,) + U.shape[1:]), dU, pr.nd, pr.ncomp,
                      pr.rot, pr.n_dof, pr.rho, pr.h, pr.g, pr.n, pr.periodic, hk.DIFFUSIVE, pr.transport_args,
                      pr.wall_args, np.empty(nw), np.empty(nw), np.empty(nv), np.empty(nv), np.empty(nv))
            rates.append(pr.unpadded(dU)[1 + pr.nd])
        cond = transport_for_model(model, theory=theory).conductivity
        h = 1e-6
        dmu = (cond.mu_hat(phi + h) - cond.mu_hat(phi - h)) / (2 * h)
        dphi = -0.2 * phi0 * k * np.sin(k * x)
        d2phi = -0.2 * phi0 * k * k * np.cos(k * x)
        exact = theta ** 1.5 * (dmu * dphi ** 2 + cond.mu_hat(phi) * d2phi)
        errs.append(np.max(np.abs(rates[0] - exact)) / np.max(np.abs(exact)))
        assert np.max(np.abs(rates[1])) < 1e-12 * np.max(np.abs(exact))
    assert errs[1] < 1.5e-3 and errs[0] > 3.5 * errs[1], errs


def test_hydrodynamic_heat_mode_follows_the_linear_theory_with_mu():
    """The growing heat mode of the HCS (k = 0.6 k_heat, 3D, phi = 0.05, e = 0.8) run by the
    hydrodynamic level with Garzo-Dufty transport grows at the longitudinal eigenvalue of
    closures.stability WITH the density-gradient heat flux (measured 9.813 against 9.827 1/m per
    unit s = int sqrt(Theta) dt, 1.4e-3; asserted 1 %), and well away from the theory without it
    (8.666, 12 % lower): the solvers' mu term and the linear theory's entry agree in sign and size."""
    import pde

    from closures.stability import critical_wavenumbers, longitudinal_matrix
    from continuum.equations.hydro import build_hydro_problem
    from field_helpers import haff_time_for, mode_history

    PHI, THETA0, EPS = 0.05, 2.5e-3, 1e-4

    model = ClassicalKT(Particles(3, 2e-3, 7800.0), ConstantRestitution(0.8))
    tr = transport_for_model(model, theory="garzo-dufty")
    k = 0.6 * critical_wavenumbers(model, tr, PHI)[1]
    lam, vec = np.linalg.eig(longitudinal_matrix(model, tr, PHI, k))
    i = int(np.argmax(lam.real))
    lam, v = lam[i].real, vec[:, i] / vec[0, i]
    without = float(np.max(np.linalg.eigvals(longitudinal_matrix(model, tr, PHI, k, mu=False)).real))
    grid = pde.CartesianGrid([[0.0, 2 * math.pi / k]], [64], periodic=True)
    wave = np.exp(1j * k * grid.cell_coords[..., 0])
    rho1, w1, th1 = (EPS * (v[j] * wave).real for j in range(3))
    problem = build_hydro_problem(model, grid, "periodic", PHI * (1 + rho1), THETA0 * (1 + th1),
                                  velocity0=(math.sqrt(THETA0) * w1)[None], transport=tr)
    t_end = haff_time_for(model, PHI, THETA0, 2.0 / lam)  # two e-foldings
    s, a = mode_history(problem, t_end, 161, lambda phi, u, th, sq: np.mean((phi / PHI - 1) * np.conj(wave)))
    keep = s >= 0.1 * s[-1]
    growth = np.polyfit(s[keep], np.log(np.abs(a[keep])), 1)[0]
    assert growth == pytest.approx(lam, rel=0.01)
    assert abs(without / lam - 1) > 0.08
