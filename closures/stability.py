"""Linear theory of the homogeneous cooling state (HCS) of the level-3 equations (docs/design.md section 4).

Equations (m = rho phi the mass density, rho the material density 3D or mass per particle area 2D,
N = 2 or 3, Theta = Theta_T [m^2/s^2]):
    dm/dt + div(m u) = 0
    m (du/dt + u.grad u) = -grad p + div tau,   tau = eta (grad u + grad u^T - (2/N) div u I) + zeta_b div u I
    (N/2) m (dTheta/dt + u.grad Theta) = -p div u + tau:grad u - div q + Gamma_T - (N/2) m Theta zeta_U div u,
    q = -kappa grad Theta - mu_phi grad phi
with p = p_hat(phi) Theta, eta = eta_hat sqrt(Theta), zeta_b = zeta_hat sqrt(Theta),
kappa = kappa_hat sqrt(Theta) (closures.transport), mu_phi = mu_hat Theta^{3/2} the density-gradient
heat flux coefficient of a conductivity closure that has one (``mu_hat``: Garzo-Dufty,
closures.conductivity.garzo_dufty; 0 for the others) and the model's sink
    Gamma_T = -c_n X rho phi^2 g0(phi) Theta^{3/2} / (d sqrt(pi))     (closures.models, Eq. 21)
with a state-independent X = 1 - e_eff^2 (below). zeta_U(phi) is Garzo-Dufty's first-order cooling
rate (closures.garzo_dufty_cooling: zeta = zeta^(0) + zeta_U div u); the level-3 solvers do not
carry it, so it is 0 unless ``zeta_u=True`` (:func:`hcs_coefficients`; Garzo-Dufty transport only).

HCS: uniform m0 = rho phi0, u = 0, Theta_h(t) with dTheta_h/dt = -zeta Theta_h,
    zeta = zeta_hat sqrt(Theta_h),   zeta_hat = (2/N) c_n X phi0 g0(phi0) / (d sqrt(pi))   [1/m].
Perturbations ~ exp(i k.x): rho' = dm/m0, w = du/sqrt(Theta_h), theta' = dTheta/Theta_h. Since every
coefficient is proportional to sqrt(Theta), they obey a constant-coefficient linear system in the
scaled time ds = sqrt(Theta_h) dt [m]; its rates are "per unit sqrt(Theta)", in 1/m (a rate in
1/s is the rate times sqrt(Theta_h)). Linearising (du/dt = sqrt(Theta_h)(dw/dt - (zeta/2) w);
m dTheta/dt contributes dTheta_h/dt (rho' + theta'); the HCS balance cancels the zeroth order;
tau:grad u is quadratic):
    transverse (w perpendicular to k):  dw/ds = (zeta_hat/2 - nu_hat k^2) w,   nu_hat = eta_hat/m0
    longitudinal (w = w.k/|k|), d/ds (rho', w, theta') = M (rho', w, theta') with
        M = [[ 0,                 -i k,                       0                      ],
             [ -i k A1,           zeta_hat/2 - nu_l k^2,      -i k Z                 ],
             [ -zeta_hat c_g - chi_mu k^2, -((2/N) Z + zeta_U) i k, -zeta_hat/2 - chi k^2 ]]
    Z = p_hat/(m0) (= p/(m Theta)), A1 = (dp/dm)_Theta / Theta = Z + phi Z'(phi),
    nu_l = (2 (N-1)/N eta_hat + zeta_hat_b)/m0,  chi = 2 kappa_hat/(N m0),
    chi_mu = 2 mu_hat phi0/(N m0)   [m]   (div(mu_phi grad phi) = -mu_hat Theta_h^{3/2} phi0 k^2 rho'),
    c_g = d ln Gamma_T/d ln m - 1 = 1 + phi g0'(phi)/g0(phi)   (Gamma_T ~ phi^2 g0 at fixed Theta).
The derivatives of p and Gamma_T with respect to m and Theta enter; those of eta, zeta_b, kappa
and mu_phi do not (they multiply gradients of the uniform state); zeta_U div u is first order
(theta' row, w column; it leaves det M and so the heat critical size unchanged: the marginal heat
mode has w = 0). The level-3 solvers of
continuum/ carry the mu_phi term of a conductivity that has one (docs/design.md section 4.2), so
this is their linear theory; ``mu=False`` (:func:`hcs_coefficients`) drops it (chi_mu = 0).

Limits: k -> 0 gives the homogeneous perturbations, eigenvalues 0 (density: the denser gas
cools faster, at theta' = -2 c_g rho'), +zeta_hat/2 (a uniform velocity, constant in t, grows
relative to sqrt(Theta_h)) and -zeta_hat/2 (a temperature offset decays relative to Haff's law);
elastic (zeta_hat = 0): the sound modes +-i c k (c^2 = Theta (A1 + (2/N) Z^2) = the pressure
family's sound factor) and the heat (entropy) mode, damped at O(k^2).

Critical sizes (L = 2 pi/k_c): the shear mode changes sign at k_s^2 = zeta_hat/(2 nu_hat); the heat
mode (the real longitudinal eigenvalue that is zeta_hat/2 > 0 at k -> 0) at det M = 0, i.e.
    det M = -k^2 [A1 (zeta_hat/2 + chi k^2) - Z (zeta_hat c_g + chi_mu k^2)] = 0,
    k_h^2 = zeta_hat (Z c_g - A1/2) / (A1 chi - Z chi_mu)
(if A1 chi <= Z chi_mu the heat mode grows at every k where Z c_g > A1/2: k_h = inf).
Modes with k below k_c (boxes longer than L) grow: clustering (heat mode) and vortices (shear).
Dilute (phi g0 -> 0, Z = A1 = c_g = 1): k_h^2/k_s^2 = nu_hat/(chi - chi_mu) = N eta/(2 (kappa - k0 mu*))
(mu_phi = k0 mu* Theta^{3/2}/phi with Garzo-Dufty's reduced mu*, kappa0 = k0 sqrt(Theta)); with the
elastic dilute eta0 and kappa0 = (N(N+2)/(2(N-1))) eta0: L_heat/L_shear = sqrt((N+2)/(N-1)),
sqrt(5/2) in 3D, 2 in 2D; in Garzo-Dufty's reduced coefficients
L_heat/L_shear = sqrt((N+2)/(N-1) (kappa* - mu*)/eta*).

Which X: the model's high-temperature dissipation coefficient (the e_eff of the transport
closures): classical KT 1 - e^2 (e0 for e(v)), a fit's 1 - e_eff^2, Model I's X (rotation slaved
at Gamma_R(lam) = 0, Theta_R frozen at that ratio). With a velocity-dependent e the HCS is not
Haff-like and the constant-coefficient system holds only where e(v) ~ e0 (the high-temperature
limit used here). Model II: the HCS is its asymptotic state lam* (ModelII.asymptotic_lam, constant
e), X = X(lam*) with Theta_R/Theta_T frozen at lam* in the perturbations, i.e. the rotational
temperature is assumed to follow the translational one (the fast spin-relaxation mode is left out);
its transport closures use Model I's e_eff (closures.transport).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .pressure.common import HIGH_THETA


class HCSCoefficients(NamedTuple):
    """Coefficients of the scaled linear system (module docstring) at phi; lengths in m, rates per
    unit sqrt(Theta) in 1/m, the rest dimensionless."""

    dim: int
    phi: float
    zeta_hat: float
    nu_hat: float
    nu_long_hat: float
    chi_hat: float
    z: float
    a1: float
    c_g: float
    chi_mu_hat: float = 0.0
    zeta_u: float = 0.0


def dissipation_coefficient(model) -> float:
    """X = 1 - e_eff^2 of the HCS (module docstring: high temperature; Model II at lam*), dimensionless."""
    from .models import ModelII

    if isinstance(model, ModelII):
        lam = model.asymptotic_lam()
        return float(model.dissipation_coefficient(HIGH_THETA, model.particles.q * lam * HIGH_THETA))
    return float(model.dissipation_coefficient(HIGH_THETA))


def hcs_coefficients(model, transport, phi, mu=True, zeta_u=False) -> HCSCoefficients:
    """The :class:`HCSCoefficients` of ``model`` (sink) and ``transport`` (closures.transport.Transport)
    at solid (area) fraction ``phi`` (a scalar in (0, packing)); chi_mu from the conductivity's
    ``mu_hat`` if it has one and ``mu`` is true, else 0 (the equations of the continuum solvers);
    zeta_U from the conductivity's ``zeta_u`` (Garzo-Dufty, first Sonine) if ``zeta_u`` is true,
    else 0 (the continuum solvers do not carry it); ValueError if asked of a transport without it."""
    if transport.dim != model.particles.dim:
        raise ValueError(f"transport is for dim={transport.dim}, the model's particles have "
                         f"dim={model.particles.dim}")
    phi = float(model.check_phi(float(phi)))
    p_hat, c2, eta_hat, zb_hat, kappa_hat = transport.hats(phi)   # checks phi against its g0 too
    n = model.particles.dim
    m0 = model.particles.density * phi
    zeta_hat = (2.0 / n) * model.c_n * dissipation_coefficient(model) * float(model.collision_coefficient(phi))
    z = p_hat / m0
    a1 = c2 - (2.0 / n) * z * z
    g0 = model.radial.g0_unchecked(phi)
    c_g = 1.0 + phi * model.radial.dg0_unchecked(phi) / g0
    mu_hat = getattr(transport.conductivity, "mu_hat", None) if mu else None
    chi_mu = 0.0 if mu_hat is None else 2.0 * float(mu_hat(phi)) * phi / (n * m0)
    zu = 0.0
    if zeta_u:
        zu_of = getattr(transport.conductivity, "zeta_u", None)
        if zu_of is None:
            raise ValueError(f"zeta_u=True needs Garzo-Dufty transport (its conductivity has zeta_u); "
                             f"{type(transport.conductivity).__name__} has none")
        zu = float(zu_of(phi))
    return HCSCoefficients(n, phi, zeta_hat, eta_hat / m0,
                           (2.0 * (n - 1.0) / n * eta_hat + zb_hat) / m0,
                           2.0 * kappa_hat / (n * m0), z, a1, c_g, chi_mu, zu)


def _wavenumber(k) -> np.ndarray:
    arr = np.asarray(k, dtype=float)
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ValueError(f"k (wavenumber) must be finite and >= 0 (1/m), got {k!r}")
    return arr


def shear_mode_rate(model, transport, phi, k):
    """zeta_hat/2 - nu_hat k^2 [1/m]: the growth rate of a transverse velocity mode relative to
    sqrt(Theta_h), per unit sqrt(Theta_h) (scaled time ds = sqrt(Theta_h) dt), k [1/m] (array ok).
    In real time: (zeta/2 - nu k^2) with zeta = zeta_hat sqrt(Theta_h), nu = eta/(rho phi)."""
    c = hcs_coefficients(model, transport, phi)
    k = _wavenumber(k)
    out = 0.5 * c.zeta_hat - c.nu_hat * k * k
    return float(out) if out.ndim == 0 else out


def longitudinal_matrix(model, transport, phi, k, mu=True, zeta_u=False) -> np.ndarray:
    """M of the module docstring [1/m], shape k.shape + (3, 3), acting on (rho', w, theta');
    ``mu``, ``zeta_u``: as :func:`hcs_coefficients`."""
    c = hcs_coefficients(model, transport, phi, mu, zeta_u)
    k = _wavenumber(k)
    ik = 1j * k
    m = np.zeros(k.shape + (3, 3), dtype=complex)
    m[..., 0, 1] = -ik
    m[..., 1, 0] = -ik * c.a1
    m[..., 1, 1] = 0.5 * c.zeta_hat - c.nu_long_hat * k * k
    m[..., 1, 2] = -ik * c.z
    m[..., 2, 0] = -c.zeta_hat * c.c_g - c.chi_mu_hat * k * k
    m[..., 2, 1] = -((2.0 / c.dim) * c.z + c.zeta_u) * ik
    m[..., 2, 2] = -0.5 * c.zeta_hat - c.chi_hat * k * k
    return m


def longitudinal_real_matrix(model, transport, phi, k, mu=True, zeta_u=False) -> np.ndarray:
    """S^-1 M S [1/m], S = diag(1, -i, 1), shape k.shape + (3, 3): the real system of the amplitudes
    (rho'_c, w_s, theta'_c) of rho' = rho'_c cos(k x), w = w_s sin(k x), theta' = theta'_c cos(k x)
    (w = -i w_hat); the same eigenvalues as M. ``mu``, ``zeta_u``: as :func:`hcs_coefficients`."""
    m = longitudinal_matrix(model, transport, phi, k, mu, zeta_u)
    real = m.real.copy()
    real[..., 0, 1] = (m[..., 0, 1] * -1j).real
    real[..., 2, 1] = (m[..., 2, 1] * -1j).real
    real[..., 1, 0] = (m[..., 1, 0] * 1j).real
    real[..., 1, 2] = (m[..., 1, 2] * 1j).real
    return real


def longitudinal_modes(model, transport, phi, k, mu=True, zeta_u=False) -> np.ndarray:
    """The three eigenvalues [1/m, per unit sqrt(Theta_h)] of the longitudinal system at k [1/m],
    shape k.shape + (3,), complex, sorted by decreasing real part (then decreasing imaginary part).

    Computed from the real matrix S^-1 M S (:func:`longitudinal_real_matrix`), which has the same
    eigenvalues: real modes come out exactly real and oscillating ones as exact conjugate pairs.
    ``mu``, ``zeta_u``: as :func:`hcs_coefficients`.
    """
    real = longitudinal_real_matrix(model, transport, phi, k, mu, zeta_u)
    lam = np.linalg.eigvals(real).astype(complex)
    order = np.lexsort((-lam.imag, -lam.real), axis=-1)
    return np.take_along_axis(lam, order, axis=-1)


def critical_wavenumbers(model, transport, phi, mu=True) -> tuple[float, float]:
    """(k_shear, k_heat) [1/m] where the shear and the heat mode change sign (module docstring);
    0 where the mode is stable at every k > 0 (e.g. elastic grains), inf where it grows at every k;
    ``mu``: as :func:`hcs_coefficients`."""
    c = hcs_coefficients(model, transport, phi, mu)
    k_s2 = 0.5 * c.zeta_hat / c.nu_hat
    num = c.zeta_hat * (c.z * c.c_g - 0.5 * c.a1)
    den = c.a1 * c.chi_hat - c.z * c.chi_mu_hat
    k_h2 = num / den if den > 0.0 else (math.inf if num > 0.0 else 0.0)
    return math.sqrt(max(k_s2, 0.0)), math.sqrt(max(k_h2, 0.0))


def critical_lengths(model, transport, phi, mu=True) -> tuple[float, float]:
    """(L_shear, L_heat) = 2 pi / k_c [m]: the box sizes above which the shear and the heat mode of
    the HCS grow (module docstring); inf where the mode never grows, 0 where it grows at every size;
    ``mu``: as :func:`hcs_coefficients`."""
    return tuple(2.0 * math.pi / k if k > 0.0 else math.inf
                 for k in critical_wavenumbers(model, transport, phi, mu))


def scale_report(model, phi, theta_t, box, transport=None) -> list[str]:
    """Lines putting a box (its edge lengths [m]) against the gas's scales at (phi, Theta_T): the
    mean free path, the Haff time, the acoustic and conduction times of the longest edge, and the
    critical lengths of the shear and heat modes with whether the box exceeds them."""
    from .scales import haff_time, mean_free_path
    from .transport import transport_for_model

    transport = transport_for_model(model) if transport is None else transport
    length = max(box)
    l_mfp = mean_free_path(model, phi)
    c = float(transport.pressure.sound_speed(phi, theta_t))
    kap = float(transport.conductivity.kappa(phi, theta_t))
    chi = 2.0 * kap / (model.particles.dim * model.particles.density * phi)
    l_s, l_h = critical_lengths(model, transport, phi)
    above = [name for name, lc in (("shear", l_s), ("heat", l_h)) if length > lc]
    d = model.particles.diameter
    return [f"mean free path {l_mfp:.3g} m ({l_mfp / d:.3g} d); box {length:.3g} m = {length / l_mfp:.3g} "
            f"mean free paths",
            f"Haff time {haff_time(model, phi, theta_t):.3g} s; acoustic time L/c {length / c:.3g} s; "
            f"conduction time L^2/chi {length ** 2 / chi:.3g} s",
            f"critical box size (homogeneous cooling state unstable above it): shear mode {l_s:.3g} m "
            f"({l_s / d:.3g} d), heat mode {l_h:.3g} m ({l_h / d:.3g} d); this box is "
            + (f"above the {' and '.join(above)} critical size" if above else "below both: the cooling state is stable")]
