"""Linear theory of the homogeneous cooling state (closures.stability), against independent constructions.

* the transverse rate against the model's homogeneous rates and the viscosity closure directly, and
  against a real-time ODE of the shear mode on Haff's law;
* the longitudinal matrix and eigenvalues against a sympy linearisation of the level-3 PDEs
  written out below (1D, with their own g0 formulas and arbitrary density dependence of the
  transport coefficients, which must drop out);
* limits: k -> 0 (the homogeneous perturbations, from finite differences of Model.rates),
  elastic grains (sound modes +-i c k, ideal-gas c when dilute);
* the critical sizes of docs/design.md section 4 (58 d, 92 d in 3D; 128 d, 256 d in 2D), which are the
  dilute limit, and why the theory at phi = 0.05 gives other numbers;
* Garzo-Dufty transport: the density-gradient heat flux -mu_phi grad phi in the sympy linearisation
  and the sign changes, and the dilute heat/shear size ratio from the reduced coefficients.
"""

import itertools
import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from closures import (ClassicalKT, ConstantRestitution, CoulombFriction, ModelI, ModelII, Particles)
from closures.stability import (critical_lengths, critical_wavenumbers, dissipation_coefficient,
                                hcs_coefficients, longitudinal_matrix, longitudinal_modes,
                                shear_mode_rate)
from closures.transport import transport_for_model

D, RHO = 2e-3, 7800.0
P3 = Particles(3, D, RHO)
P2 = Particles.monolayer_spheres(D, RHO)
STEEL = dict(restitution=ConstantRestitution(0.9), friction=CoulombFriction(0.6, 0.1))
THETA0 = 2.5e-3  # m^2/s^2


def _zeta_hat_direct(model, phi, theta=THETA0):
    """zeta/sqrt(Theta) [1/m] from the model's homogeneous rate dTheta/dt = -zeta Theta."""
    rate = float(model.rates(phi, theta, model.particles.q * model.asymptotic_lam() * theta)[0]
                 if isinstance(model, ModelII) else model.rates(phi, theta)[0])
    return -rate / theta ** 1.5


CASES = [
    ("3D classical e=0.9", ClassicalKT(P3, ConstantRestitution(0.9)), 0.05),
    ("3D classical e=0.7 dense", ClassicalKT(P3, ConstantRestitution(0.7)), 0.35),
    ("3D torquato above phi_f", ClassicalKT(P3, ConstantRestitution(0.8), radial="torquato"), 0.55),
    ("2D steel Model I", ModelI(P2, **STEEL), 0.2),
    ("2D classical dense", ClassicalKT(P2, ConstantRestitution(0.6)), 0.6),
]


# -- transverse mode --------------------------------------------------------------------------
@pytest.mark.parametrize("name, model, phi", CASES, ids=[c[0] for c in CASES])
def test_shear_rate_direct(name, model, phi):
    tr = transport_for_model(model)
    nu = tr.shear_viscosity.shear_viscosity(phi, THETA0) / (model.particles.density * phi)   # m^2/s
    zeta = _zeta_hat_direct(model, phi) * math.sqrt(THETA0)                                  # 1/s
    k = np.array([0.0, 1.0, 30.0, 200.0]) / D
    direct = (0.5 * zeta - nu * k ** 2) / math.sqrt(THETA0)
    np.testing.assert_allclose(shear_mode_rate(model, tr, phi, k), direct, rtol=1e-12, atol=1e-12 * zeta)
    k_s = critical_wavenumbers(model, tr, phi)[0]
    assert k_s == pytest.approx(math.sqrt(0.5 * zeta / nu), rel=1e-12)


def test_shear_mode_on_haffs_law_in_real_time():
    """du/dt = -(eta(Theta)/m0) k^2 u with Theta(t) from Model.rates: ln(u/sqrt(Theta)) grows by
    (zeta_hat/2 - nu_hat k^2) times the scaled time s = int sqrt(Theta) dt, below and above k_s."""
    model = ModelI(P2, **STEEL)
    phi = 0.2
    tr = transport_for_model(model)
    m0 = model.particles.density * phi
    k_s = critical_wavenumbers(model, tr, phi)[0]
    for k in (0.5 * k_s, 2.0 * k_s):
        def rhs(t, y):
            u, theta, s = y
            return [-tr.shear_viscosity.shear_viscosity(phi, theta) / m0 * k * k * u,
                    float(model.rates(phi, theta)[0]), math.sqrt(theta)]
        sol = solve_ivp(rhs, (0.0, 20.0), [1e-3, THETA0, 0.0], method="LSODA", rtol=1e-11, atol=1e-16)
        u, theta, s = sol.y[:, -1]
        assert theta < 0.01 * THETA0   # several Haff times
        growth = math.log(u / math.sqrt(theta) / (1e-3 / math.sqrt(THETA0))) / s
        assert growth == pytest.approx(shear_mode_rate(model, tr, phi, k), rel=1e-7)


# -- longitudinal modes: sympy linearisation of the PDEs --------------------------------------
def _g0_sympy(model, phi):
    name = type(model.radial).__name__
    dim = model.particles.dim
    cs = (2 - phi) / (2 * (1 - phi) ** 3)
    he = (1 - sp.Rational(7, 16) * phi) / (1 - phi) ** 2
    if name == "Torquato":
        f, c = model.radial.phi_f, model.radial.phi_c
        g_f = (cs if dim == 3 else he).subs(phi, f)
        return g_f * (c - f) / (c - phi)          # the branch above phi_f (the cases use phi > phi_f)
    return cs if dim == 3 else he


def _sympy_system(model, tr, phi0):
    """A function (k, Theta_h) -> (M_longitudinal, transverse rate) per unit sqrt(Theta_h), from the
    PDEs of docs/design.md section 4 linearised once with k and Theta_h as symbols:
        m_t = -(m u)_x,   u_t = -u u_x + (-p_x + (eta_l u_x)_x)/m,   v_t = -u v_x + (eta v_x)_x/m,
        Theta_t = -u Theta_x + (2/(N m)) (-p u_x + eta_l u_x^2 + eta v_x^2 + (kappa Theta_x)_x
                                      + (mu_phi phi_x)_x + Gamma),
    eta_l = 2(N-1)/N eta + zeta_b, p = m Theta (1 + 2^{N-2}(1+e) phi g0), Gamma = -c_n X rho phi^2 g0
    Theta^{3/2}/(d sqrt(pi)), each transport coefficient c(m) sqrt(Theta) (mu_phi = mu_hat(m) Theta^{3/2},
    0 unless the conductivity has a mu_hat) with an arbitrary slope in m.
    """
    n = model.particles.dim
    rho, d = model.particles.density, model.particles.diameter
    e = tr.pressure.e
    x_diss = float(model.dissipation_coefficient(1.0))
    x, eps = sp.symbols("x epsilon", real=True)
    R, W, Wp, T1, slope, th_h, k = sp.symbols("R W Wp T1 slope Th k", real=True)
    m0 = rho * phi0
    E = sp.exp(sp.I * k * x)
    m = m0 * (1 + eps * R * E)
    th = th_h * (1 + eps * T1 * E)
    u = eps * sp.sqrt(th_h) * W * E
    v = eps * sp.sqrt(th_h) * Wp * E
    ph = m / rho
    s = sp.Symbol("phi")
    g0 = _g0_sympy(model, s).subs(s, ph)
    p = m * th * (1 + 2 ** (n - 2) * (1 + e) * ph * g0)
    gamma = -model.c_n * x_diss * rho * ph ** 2 * g0 * th ** sp.Rational(3, 2) / (d * sp.sqrt(sp.pi))
    _, _, eta_hat, zb_hat, kappa_hat = tr.hats(phi0)
    vary = 1 + slope * (m / m0 - 1)          # the slope must drop out of the linear theory
    eta = eta_hat * vary * sp.sqrt(th)
    eta_l = (2 * (n - 1) * eta_hat / n + zb_hat) * vary * sp.sqrt(th)
    kappa = kappa_hat * vary * sp.sqrt(th)
    mu_of = getattr(tr.conductivity, "mu_hat", None)
    mu_phi = (0.0 if mu_of is None else float(mu_of(phi0))) * vary * th ** sp.Rational(3, 2)
    rhs_m = -sp.diff(m * u, x)
    rhs_u = -u * sp.diff(u, x) + (-sp.diff(p, x) + sp.diff(eta_l * sp.diff(u, x), x)) / m
    rhs_v = -u * sp.diff(v, x) + sp.diff(eta * sp.diff(v, x), x) / m
    rhs_t = -u * sp.diff(th, x) + 2 / (n * m) * (-p * sp.diff(u, x) + eta_l * sp.diff(u, x) ** 2
                                                + eta * sp.diff(v, x) ** 2
                                                + sp.diff(kappa * sp.diff(th, x), x)
                                                + sp.diff(mu_phi * sp.diff(ph, x), x) + gamma)

    def first(expr):
        return (sp.diff(expr, eps).subs(eps, 0) / E).subs(x, 0)

    dth_h = rhs_t.subs(eps, 0)                       # dTheta_h/dt from the zeroth order
    dsq = dth_h / (2 * sp.sqrt(th_h))                # d sqrt(Theta_h)/dt
    # d/dt of the amplitudes, then d/ds = (1/sqrt(Theta_h)) d/dt
    dR = first(rhs_m) / m0
    dW = (first(rhs_u) - W * dsq) / sp.sqrt(th_h)
    dWp = (first(rhs_v) - Wp * dsq) / sp.sqrt(th_h)
    dT = (first(rhs_t) - dth_h * T1) / th_h
    rows = [sp.expand(r / sp.sqrt(th_h)) for r in (dR, dW, dT)]
    mat = sp.Matrix([[sp.diff(r, a) for a in (R, W, T1)] for r in rows])
    shear = sp.diff(sp.expand(dWp / sp.sqrt(th_h)), Wp)
    assert slope not in mat.free_symbols and slope not in shear.free_symbols
    mat, shear = mat.subs({R: 0, W: 0, T1: 0, Wp: 0}), shear.subs({R: 0, W: 0, T1: 0, Wp: 0})

    def evaluate(k_val, theta_h=0.37):
        sub = {k: sp.Float(k_val), th_h: theta_h}
        return np.array(mat.subs(sub).evalf(), dtype=complex), complex(shear.subs(sub).evalf())
    return evaluate


def _assert_same_spectrum(got, ref, atol):
    """The eigenvalues agree as sets (the best of the 3! pairings)."""
    err = min(np.max(np.abs(got - ref[list(p)])) for p in itertools.permutations(range(3)))
    assert err < atol, (got, ref)


GD_CASES = [
    ("3D Garzo-Dufty e=0.7", ClassicalKT(P3, ConstantRestitution(0.7)), 0.2),
    ("2D Garzo-Dufty e=0.6 dilute", ClassicalKT(P2, ConstantRestitution(0.6)), 0.05),
]


@pytest.mark.parametrize("name, model, phi", CASES, ids=[c[0] for c in CASES])
def test_longitudinal_matrix_equals_sympy_linearisation(name, model, phi):
    _check_against_sympy(model, transport_for_model(model), phi)


@pytest.mark.parametrize("name, model, phi", GD_CASES, ids=[c[0] for c in GD_CASES])
def test_mu_heat_flux_equals_sympy_linearisation(name, model, phi):
    tr = transport_for_model(model, theory="garzo-dufty")
    assert hcs_coefficients(model, tr, phi).chi_mu_hat > 0
    _check_against_sympy(model, tr, phi)
    # the mu term is the only difference from the same transport without it
    k = critical_wavenumbers(model, tr, phi)[1]
    diff = longitudinal_matrix(model, tr, phi, k) - longitudinal_matrix(model, tr, phi, k, mu=False)
    assert diff[2, 0] == pytest.approx(-hcs_coefficients(model, tr, phi).chi_mu_hat * k * k, rel=1e-14)
    diff[2, 0] = 0.0
    assert np.all(diff == 0)


def _check_against_sympy(model, tr, phi):
    k_s, k_h = critical_wavenumbers(model, tr, phi)
    linearised = _sympy_system(model, tr, phi)
    for k in (0.3 * k_h, 1.7 * k_s):
        ref, shear = linearised(k)
        scale = np.max(np.abs(ref))
        np.testing.assert_allclose(longitudinal_matrix(model, tr, phi, k), ref, rtol=1e-10, atol=1e-12 * scale)
        _assert_same_spectrum(longitudinal_modes(model, tr, phi, k), np.linalg.eigvals(ref), 1e-10 * scale)
        assert shear.real == pytest.approx(shear_mode_rate(model, tr, phi, k), rel=1e-10, abs=1e-12 * scale)
    # independent of the HCS temperature: the scaled system has constant coefficients
    ref_cold, _ = linearised(k_h, theta_h=1e-5)
    ref_hot, _ = linearised(k_h, theta_h=3.0)
    np.testing.assert_allclose(ref_cold, ref_hot, rtol=1e-10, atol=1e-12 * np.max(np.abs(ref_hot)))


# -- limits ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("name, model, phi", CASES, ids=[c[0] for c in CASES])
def test_k_to_zero_gives_the_homogeneous_perturbations(name, model, phi):
    """At k = 0: +zeta_hat/2 (uniform velocity), 0 (density), -zeta_hat/2 (temperature); the density
    row of the temperature equation is the finite-difference derivative of Model.rates in phi."""
    tr = transport_for_model(model)
    z = _zeta_hat_direct(model, phi)
    np.testing.assert_allclose(longitudinal_modes(model, tr, phi, 0.0), [0.5 * z, 0.0, -0.5 * z],
                               atol=1e-12 * z)
    np.testing.assert_allclose(longitudinal_modes(model, tr, phi, 1e-9 / D), [0.5 * z, 0.0, -0.5 * z],
                               atol=1e-6 * z)
    m = longitudinal_matrix(model, tr, phi, 0.0)
    # theta' = dTheta/Theta_h: d theta'/ds = [r(phi0 (1 + rho'), Theta_h) - r(phi0, Theta_h)] / Theta_h^{3/2}
    h = 1e-6
    r = [float(model.rates(phi * (1 + s * h), THETA0)[0]) for s in (1, -1)]
    d_rho = (r[0] - r[1]) / (2 * h) / THETA0 ** 1.5
    assert m[2, 0].real == pytest.approx(d_rho, rel=1e-7)
    r_t = [float(model.rates(phi, THETA0 * (1 + s * h))[0]) for s in (1, -1)]
    d_theta = ((r_t[0] - r_t[1]) / (2 * h) - float(model.rates(phi, THETA0)[0])) / THETA0 ** 1.5
    assert m[2, 2].real == pytest.approx(d_theta, rel=1e-7)


@pytest.mark.parametrize("particles, gamma", [(P3, 5.0 / 3.0), (P2, 2.0)])
def test_elastic_limit_sound_modes(particles, gamma):
    """e = 1: no cooling, no critical size; at small k the sound modes +-i c k (c^2 = sound_factor
    Theta, gamma Theta when dilute) and the heat mode, all damped at O(k^2)."""
    model = ClassicalKT(particles, ConstantRestitution(1.0))
    for phi in (1e-6, 0.3):
        tr = transport_for_model(model)
        c = hcs_coefficients(model, tr, phi)
        assert c.zeta_hat == 0.0
        assert critical_lengths(model, tr, phi) == (math.inf, math.inf)
        k = 1e-5 / max(c.nu_long_hat, c.chi_hat)
        lam = longitudinal_modes(model, tr, phi, k)
        sound = sorted(lam, key=lambda z: z.imag)
        c2 = tr.pressure.sound_factor(phi)
        assert abs(sound[2].imag) / k == pytest.approx(math.sqrt(c2), rel=1e-8)
        assert sound[0].imag / k == pytest.approx(-math.sqrt(c2), rel=1e-8)
        # heat (entropy) mode: constant pressure, -chi k^2 (dp/dm)_Theta/c^2 (ideal gas: -chi k^2/gamma)
        assert sound[1].imag == 0.0
        assert sound[1].real == pytest.approx(-c.chi_hat * k * k * c.a1 / c2, rel=1e-6)
        assert all(z.real < 0 for z in lam)   # damped at O(k^2)
        if phi < 1e-3:
            assert c2 == pytest.approx(gamma, rel=10 * phi * 4)   # ideal gas up to O(phi g0)


# -- critical sizes -------------------------------------------------------------------------------
@pytest.mark.parametrize("particles, design", [(P3, (58, 92)), (P2, (128, 256))])
def test_design_critical_sizes_are_the_dilute_limit(particles, design):
    """docs/design.md's numbers are the dilute limit at phi = 0.05, e = 0.9: g0 -> 1, the dilute ELASTIC
    eta0 and kappa0, and 1 - e^2 = 0.19 only in the cooling rate zeta_hat = (2/N) c_n 0.19 phi/(d sqrt(pi)).
    Then L_shear = 2 pi sqrt(2 eta0_hat/(rho phi zeta_hat)) and L_heat = L_shear sqrt((N+2)/(N-1)):
    3D 58.31 d and 92.19 d, 2D 127.75 d and 255.49 d (DESIGN rounds 2 x 128 = 256)."""
    n = particles.dim
    phi = 0.05
    sink = ClassicalKT(particles, ConstantRestitution(0.9))
    elastic = transport_for_model(ClassicalKT(particles, ConstantRestitution(1.0)))
    tiny = 1e-7   # L ~ 1/phi when dilute: evaluate at tiny phi and scale to 0.05
    ls, lh = (x * tiny / phi / D for x in critical_lengths(sink, elastic, tiny))
    eta0_hat = (5 / 96 if n == 3 else 1 / 8) * math.sqrt(math.pi)          # over rho d
    zeta_hat = (2 / n) * sink.c_n * 0.19 * phi / math.sqrt(math.pi)        # times d
    ls_closed = 2 * math.pi * math.sqrt(2 * eta0_hat / (phi * zeta_hat))
    assert ls == pytest.approx(ls_closed, rel=1e-5)
    assert lh == pytest.approx(ls_closed * math.sqrt((n + 2) / (n - 1)), rel=1e-5)
    assert round(ls) == design[0]
    assert abs(lh - design[1]) < 1.0


@pytest.mark.parametrize("particles, expected", [(P3, (56.15, 90.49)), (P2, (122.59, 224.46))])
def test_critical_sizes_of_the_full_theory_and_why_they_differ(particles, expected):
    """phi = 0.05, e = 0.9, default g0 (Carnahan-Starling 1.137 in 3D, Henderson 1.097 in 2D), the
    inelastic Lun / Enskog-disk eta, kappa and the dense Z, c_g, A1: the sizes are
    L_shear = L_dilute sqrt((eta_hat/eta0_hat)/g0) and
    L_heat  = L_dilute sqrt((kappa_hat/kappa0_hat) / (g0 2 (Z c_g/A1 - 1/2))).
    3D: g0 shortens both by 6 %, the inelastic, dense eta lengthens L_shear by 2.7 %, kappa
    (0.873 kappa0 at e = 0.9: Lun's 8/(eta(41-33 eta))) shortens L_heat by 3.5 % (net with Z, c_g).
    2D: the disk kappa is 0.766 kappa0 at e = 0.9 (8/((1+e)(19-15e))), hence 224 d instead of 256 d."""
    n = particles.dim
    phi = 0.05
    model = ClassicalKT(particles, ConstantRestitution(0.9))
    tr = transport_for_model(model, theory="lun")
    ls, lh = (x / D for x in critical_lengths(model, tr, phi))
    assert (ls, lh) == pytest.approx(expected, abs=0.01)
    # the decomposition, from the closures' numpy methods
    el = transport_for_model(ClassicalKT(particles, ConstantRestitution(1.0)))
    g0 = model.radial.g0(phi)
    eta_ratio = tr.shear_viscosity.shear_viscosity_hat(phi) / el.shear_viscosity.shear_viscosity_hat(1e-12)
    kappa_ratio = tr.conductivity.kappa_hat(phi) / el.conductivity.kappa_hat(1e-12)
    z = tr.pressure.compressibility(phi)
    c_g = 1 + phi * model.radial.dg0(phi) / g0
    a1 = tr.pressure.sound_factor(phi) - (2 / n) * z * z
    tiny = 1e-7
    ls0, lh0 = (x * tiny / phi / D for x in critical_lengths(model, el, tiny))
    assert ls == pytest.approx(ls0 * math.sqrt(eta_ratio / g0), rel=1e-6)
    assert lh == pytest.approx(lh0 * math.sqrt(kappa_ratio / (g0 * 2 * (z * c_g / a1 - 0.5))), rel=1e-6)


@pytest.mark.parametrize("name, model, phi", CASES, ids=[c[0] for c in CASES])
def test_modes_change_sign_at_the_critical_wavenumbers(name, model, phi):
    _check_sign_changes(model, transport_for_model(model), phi)


@pytest.mark.parametrize("name, model, phi", GD_CASES, ids=[c[0] for c in GD_CASES])
def test_modes_change_sign_at_the_critical_wavenumbers_with_mu(name, model, phi):
    tr = transport_for_model(model, theory="garzo-dufty")
    _check_sign_changes(model, tr, phi)
    # mu drives heat out of dense regions: the heat mode's critical size is shorter with it
    assert critical_lengths(model, tr, phi)[1] < 0.95 * critical_lengths(model, tr, phi, mu=False)[1]


@pytest.mark.parametrize("particles, e", [(P3, 0.7), (P2, 0.8)])
def test_dilute_heat_to_shear_size_ratio_with_mu(particles, e):
    """Dilute (phi -> 0): L_heat/L_shear = sqrt((N+2)/(N-1) (kappa* - mu*)/eta*) with Garzo & Dufty's
    reduced dilute coefficients (Brey, Dufty, Kim & Santos 1998), written out here from
    closures.garzo_dufty.numbers: eta* = 1/(nu_eta - zeta/2), kappa* = ((N-1)/N)(1+c*)/(nu_kappa - 2 zeta),
    mu* = 2 zeta (kappa* + (N-1) c*/(2 N zeta))/(2 nu_kappa - 3 zeta). The sink's zeta cancels in the ratio."""
    from closures.garzo_dufty import numbers

    n = particles.dim
    g = numbers(n, e)
    eta = 1 / (g.n_eta - g.z / 2)
    kap = (n - 1) / n * (1 + g.c_star) / (g.n_kappa - 2 * g.z)
    mu = 2 * g.z * (kap + (n - 1) * g.c_star / (2 * n * g.z)) / (2 * g.n_kappa - 3 * g.z)
    model = ClassicalKT(particles, ConstantRestitution(e))
    ls, lh = critical_lengths(model, transport_for_model(model, theory="garzo-dufty"), 1e-7)
    assert lh / ls == pytest.approx(math.sqrt((n + 2) / (n - 1) * (kap - mu) / eta), rel=1e-5)
    assert mu > 0.05 * kap   # the mu term matters at this e


def _check_sign_changes(model, tr, phi):
    k_s, k_h = critical_wavenumbers(model, tr, phi)
    assert shear_mode_rate(model, tr, phi, k_s * (1 - 1e-6)) > 0 > shear_mode_rate(model, tr, phi, k_s * (1 + 1e-6))
    below, at, above = (longitudinal_modes(model, tr, phi, k_h * f) for f in (1 - 1e-4, 1.0, 1 + 1e-4))
    z = hcs_coefficients(model, tr, phi).zeta_hat
    # one real eigenvalue crosses zero; the other two stay in the left half plane
    assert below[0].imag == 0 and below[0].real > 0 and abs(at[0]) < 1e-12 * z
    assert np.all(above.real < 0) and np.all(below[1:].real < 0)
    # the crossing mode is the continuation of +zeta_hat/2 at k -> 0 (the heat mode), real all the way
    ks = np.linspace(0, k_h, 400)
    top = longitudinal_modes(model, tr, phi, ks)[:, 0]
    assert top[0].real == pytest.approx(0.5 * z, rel=1e-12)
    assert np.all(top.imag == 0) and np.all(np.diff(top.real) < 0)
    assert critical_lengths(model, tr, phi) == pytest.approx((2 * math.pi / k_s, 2 * math.pi / k_h), rel=1e-15)


def test_steel_monolayer_critical_sizes():
    """cases/_common.py: 2 mm steel beads as a monolayer (rho = 2 rho_s d/3), e = 0.9, mu = 0.6,
    beta0 = 0.1, phi = 0.2, Model I e_eff = 0.766, Enskog-disk transport: L_shear = 19.1 d = 3.8 cm,
    L_heat = 32.9 d = 6.6 cm (Garzo-Dufty's, the default: 20.0 d and 37.1 d)."""
    model = ModelI(P2, **STEEL)
    tr = transport_for_model(model, theory="lun")
    assert tr.pressure.e == pytest.approx(float(model.effective_restitution(1.0)), rel=1e-12)
    ls, lh = critical_lengths(model, tr, 0.2)
    assert (ls / D, lh / D) == pytest.approx((19.12, 32.93), abs=0.01)


def test_model_ii_hcs_is_the_asymptotic_state():
    """Model II's X(lam*) is the long-time cooling rate of the homogeneous ODE (Model.rates)."""
    model = ModelII(P2, **STEEL)
    phi = 0.2
    q = model.particles.q

    def rhs(t, y):
        return list(model.rates(phi, y[0], y[1]))
    sol = solve_ivp(rhs, (0.0, 200.0), [THETA0, 0.0], method="LSODA", rtol=1e-10, atol=1e-20)
    th_t, th_r = sol.y[:, -1]
    assert th_r / (q * th_t) == pytest.approx(model.asymptotic_lam(), rel=1e-5)
    zeta_hat = -float(model.rates(phi, th_t, th_r)[0]) / th_t ** 1.5
    tr = transport_for_model(model)
    assert hcs_coefficients(model, tr, phi).zeta_hat == pytest.approx(zeta_hat, rel=1e-5)
    x1 = dissipation_coefficient(ModelI(P2, **STEEL))
    assert dissipation_coefficient(model) != pytest.approx(x1, rel=1e-2)   # not Model I's state


def test_bad_input():
    model = ClassicalKT(P3, ConstantRestitution(0.9))
    tr = transport_for_model(model)
    for k in (-1.0, math.nan, np.array([1.0, -2.0])):
        with pytest.raises(ValueError, match=r"k \(wavenumber\) must be finite and >= 0"):
            shear_mode_rate(model, tr, 0.1, k)
        with pytest.raises(ValueError, match=r"k \(wavenumber\)"):
            longitudinal_modes(model, tr, 0.1, k)
    for phi in (0.0, 0.64, 0.7):
        with pytest.raises(ValueError, match=r"phi \(volume fraction\) must lie in \(0, 0.64\)"):
            critical_lengths(model, tr, phi)
    with pytest.raises(ValueError, match="dim=2"):
        hcs_coefficients(model, transport_for_model(ClassicalKT(P2, ConstantRestitution(0.9))), 0.1)
    assert longitudinal_modes(model, tr, 0.1, np.array([[1.0, 2.0]])).shape == (1, 2, 3)
