"""The hydrodynamic solver against the linear theory of the homogeneous cooling state.

Perturbations of the HCS ~ exp(i k x) in the scaled time ds = sqrt(Theta_h) dt (closures.stability,
module docstring): a transverse velocity mode changes relative to sqrt(Theta_h) at
zeta_hat/2 - nu_hat k^2 (1/m), growing for k below k_shear and decaying above; the longitudinal
modes follow the eigenvalues of the 3x3 system, built here in the test from the closures' numbers
(pressure, its phi-derivative, the transport coefficients with the default theory's (Garzo-Dufty's)
density-gradient heat flux, the sink) independently of closures.stability. The measured rate is the slope of the log of the mode's Fourier amplitude
against s (trapezoid over the frames), fitted after a short transient.
"""

import math

import numpy as np
import pde
import pytest

from closures import ClassicalKT, ConstantRestitution, Particles
from closures.stability import critical_wavenumbers, shear_mode_rate
from closures.transport import transport_for_model
from continuum.equations.hydro import build_hydro_problem

from field_helpers import haff_time_for, mode_history

PARTICLES = Particles(3, 2e-3, 7800.0)
MODEL = ClassicalKT(PARTICLES, ConstantRestitution(0.9))
TRANSPORT = transport_for_model(MODEL)
PHI, THETA0, EPS = 0.05, 2.5e-3, 1e-4


def _evolve(problem, t_end, n_frames, project):
    return mode_history(problem, t_end, n_frames, project)


def _time_for(s_end):
    return haff_time_for(MODEL, PHI, THETA0, s_end)


def _slope(s, a, skip=0.2):
    keep = s >= skip * s[-1]
    return np.polyfit(s[keep], np.log(np.abs(a[keep])), 1)[0]


@pytest.mark.parametrize("ratio", [0.6, 1.6])
def test_shear_mode_rate(ratio):
    """u_y = eps sqrt(Theta0) sin(k x) in a periodic box of one wavelength, k = ratio k_shear:
    the measured rate equals zeta_hat/2 - nu_hat k^2 to 1 % (it grows below k_shear, decays above)."""
    k_s, _ = critical_wavenumbers(MODEL, TRANSPORT, PHI)
    k = ratio * k_s
    length = 2 * math.pi / k
    n = 64
    grid = pde.CartesianGrid([[0.0, length], [0.0, length / 16]], [n, 4], periodic=True)
    x = grid.cell_coords[..., 0]
    vel = np.stack([np.zeros(grid.shape), EPS * math.sqrt(THETA0) * np.sin(k * x)])
    problem = build_hydro_problem(MODEL, grid, "periodic", PHI, THETA0, velocity0=vel, transport=TRANSPORT)
    theory = shear_mode_rate(MODEL, TRANSPORT, PHI, k)
    t_end = _time_for(2.0 / abs(theory))  # two e-foldings
    s, a = _evolve(problem, t_end, 81,
                   lambda phi, u, th, sq: 2.0 * np.mean(u[1] * np.sin(k * x)) / sq)
    measured = _slope(s, a)
    assert np.sign(measured) == np.sign(theory) == (1 if ratio < 1 else -1)
    assert measured == pytest.approx(theory, rel=0.01)


def _matrix(k):
    """The longitudinal matrix of the linearised level-3 equations (closures.stability's module
    docstring gives the derivation), assembled here from the closures' functions directly: the
    pressure closure's p(phi, Theta), a centred difference for dp/dphi, the transport coefficients,
    and the model's rate for the sink and its phi-derivative."""
    n = PARTICLES.dim
    m0 = PARTICLES.density * PHI
    th = 1.0  # the scaled system does not depend on Theta
    p = TRANSPORT.pressure
    z = p.pressure(PHI, th) / (m0 * th)
    h = 1e-6 * PHI
    a1 = (p.pressure(PHI + h, th) - p.pressure(PHI - h, th)) / (2 * h) / (PARTICLES.density * th)
    eta = TRANSPORT.shear_viscosity.shear_viscosity(PHI, th)
    zb = TRANSPORT.bulk_viscosity.bulk_viscosity(PHI, th)
    kap = TRANSPORT.conductivity.kappa(PHI, th)
    rate = -MODEL.rates(PHI, th)[0]                 # zeta_hat Theta^{3/2}, Theta = 1
    zeta_hat = rate / th ** 1.5
    # d ln(Gamma_T)/d ln m - 1 at fixed Theta: Gamma_T = -(N/2) m rate(phi)
    drate = (-MODEL.rates(PHI + h, th)[0] + MODEL.rates(PHI - h, th)[0]) / (2 * h)
    c_g = PHI * drate / rate
    nu_l = (2 * (n - 1) / n * eta + zb) / m0
    chi = 2 * kap / (n * m0)
    # the density-gradient heat flux (Garzo-Dufty's, the default): div(mu_hat Theta^{3/2} grad phi)
    # at Theta = 1 is -mu_hat phi0 k^2 rho' in (N/2) m0 dTheta'/ds
    mu_hat = TRANSPORT.conductivity.mu_hat(PHI) if TRANSPORT.has_density_heat else 0.0
    chi_mu = 2 * mu_hat * PHI / (n * m0)
    ik = 1j * k
    return np.array([[0.0, -ik, 0.0],
                     [-ik * a1, 0.5 * zeta_hat - nu_l * k * k, -ik * z],
                     [-zeta_hat * c_g - chi_mu * k * k, -(2.0 / n) * z * ik, -0.5 * zeta_hat - chi * k * k]])


@pytest.mark.parametrize("mode,ratio", [("heat", 0.6), ("sound", 3.0)])
def test_longitudinal_modes(mode, ratio):
    """A 1D perturbation along one eigenvector of the longitudinal system (the growing heat mode
    below k_heat; a damped sound mode above): the complex Fourier amplitude of the density
    evolves as exp(lambda s) with lambda the eigenvalue, to 1 % in rate and frequency."""
    _, k_h = critical_wavenumbers(MODEL, TRANSPORT, PHI)
    k = ratio * k_h
    lam, vec = np.linalg.eig(_matrix(k))
    i = int(np.argmax(lam.real)) if mode == "heat" else int(np.argmax(lam.imag))
    lam, v = lam[i], vec[:, i] / vec[0, i]
    if mode == "heat":
        assert abs(lam.imag) < 1e-12 * abs(lam.real) and lam.real > 0
    else:
        assert lam.imag > 0 and lam.real < 0
    length = 2 * math.pi / k
    grid = pde.CartesianGrid([[0.0, length]], [64], periodic=True)
    x = grid.cell_coords[..., 0]
    wave = np.exp(1j * k * x)
    rho1, w1, th1 = (EPS * (v[j] * wave).real for j in range(3))
    problem = build_hydro_problem(MODEL, grid, "periodic", PHI * (1 + rho1), THETA0 * (1 + th1),
                                  velocity0=(math.sqrt(THETA0) * w1)[None], transport=TRANSPORT)
    s_end = 2.0 / lam.real if mode == "heat" else min(2.0 / abs(lam.real), 6 * 2 * math.pi / lam.imag)
    t_end = _time_for(s_end)
    s, a = _evolve(problem, t_end, 161, lambda phi, u, th, sq: np.mean((phi / PHI - 1) * np.conj(wave)))
    keep = s >= 0.1 * s[-1]
    growth = np.polyfit(s[keep], np.log(np.abs(a[keep])), 1)[0]
    assert growth == pytest.approx(lam.real, rel=0.01)
    if mode == "sound":
        phase = np.unwrap(np.angle(a))
        omega = np.polyfit(s[keep], phase[keep], 1)[0]
        assert omega == pytest.approx(lam.imag, rel=0.01)
