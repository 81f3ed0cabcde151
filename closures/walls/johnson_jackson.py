"""The Johnson-Jackson dissipative wall: the energy sink of particle-wall collisions and, at the
hydrodynamic level, the partial-slip condition with its slip heating."""

from __future__ import annotations

import math

import numpy as np

from .._validate import scalar_in_range, temperature
from ..particles import PACKING, Particles
from ..radial_distribution import as_radial, check_phi
from typing import NamedTuple

from .._compile import kernel
from ..conductivity import conductivity_hat
from ..radial_distribution import radial_g0
from ..viscosity import shear_viscosity_hat
from .base import REGISTRY, Wall, check_momentum, wall_slip_factor, wall_theta_ghost


class JohnsonJacksonArgs(NamedTuple):
    """c_w rho and b_w rho [kg/m^3 3D, kg/m^2 2D] (b_w = 0: no partial slip), the tangential sign,
    the g0, conductivity and shear-viscosity records."""

    cw_rho: float
    tsign: float
    radial: tuple
    conductivity: tuple
    bw_rho: float
    shear: tuple


@kernel(inline="always")
def johnson_jackson_ghost(theta_i, phi_i, dx, a):
    """Robin dTheta/dn = -C Theta at the face, C = c_w rho phi g0(phi) / kappa_hat(phi) [1/m]
    at the wall cell's phi: Theta_g = Theta_i (1 - C dx/2)/(1 + C dx/2) (see ghost_form)."""
    c = a.cw_rho * phi_i * radial_g0(phi_i, a.radial) / conductivity_hat(phi_i, a.conductivity)
    h = 0.5 * c * dx
    return theta_i * (1.0 - h) / (1.0 + h)


@kernel(inline="always")
def johnson_jackson_slip(phi_i, dx, a):
    """Tangential mirror factor of the partial-slip condition eta du_t/dn = -F u_t (outward n),
    F = b_w rho phi g0 sqrt(Theta): with eta = eta_hat sqrt(Theta) the Robin form du_t/dn = -C u_t,
    C = b_w rho phi g0(phi) / eta_hat(phi) [1/m] at the wall cell's phi, and
    u_t,g = u_t,i (1 - C dx/2)/(1 + C dx/2); the wall's ``tsign`` without partial slip."""
    if a.bw_rho == 0.0:
        return a.tsign
    c = a.bw_rho * phi_i * radial_g0(phi_i, a.radial) / shear_viscosity_hat(phi_i, a.shear)
    h = 0.5 * c * dx
    return (1.0 - h) / (1.0 + h)


wall_theta_ghost.register(JohnsonJacksonArgs, johnson_jackson_ghost)
wall_slip_factor.register(JohnsonJacksonArgs, johnson_jackson_slip)


@REGISTRY.register("johnson-jackson")
class JohnsonJacksonWall(Wall):
    """Johnson & Jackson (1987) energy sink of particle-wall collisions, MFIX form.

        gamma_w = (sqrt(3) pi / (4 phi_max)) (1 - e_w^2) rho phi g0 Theta^{3/2}
                = c_w rho phi g0 Theta^{3/2}
    per unit wall area (3D, W/m^2) or per unit wall length (2D, W/m), with phi, g0 and
    Theta taken at the wall. Source: Johnson & Jackson, J. Fluid Mech. 176 (1987) 67-93;
    coefficient as coded in MFIX ``bc_theta.f`` (THETA_HW_CW: Hw = pi sqrt(3)/(4 (1 - ep_star))
    (1 - e_w^2) rho_s eps_s g0 sqrt(Theta), the sink being Hw Theta; 1 - ep_star = phi_max).

    At the hydrodynamic level the velocity condition (``momentum``) is "specular" (no tangential
    stress), "no-slip", or Johnson & Jackson's "partial-slip" with the specularity coefficient
    ``specularity`` = phi' in [0, 1] (0: specular, 1: diffuse reflection):

        eta du_t/dn = -F u_t,    F = b_w rho phi g0 sqrt(Theta),   b_w = sqrt(3) pi phi' / (6 phi_max)
    (n outward, u_t the slip velocity at the face; F in kg/(m^2 s) 3D, kg/(m s) 2D), as coded in
    MFIX ``calc_grbdry.f`` (F_2 = phi' sqrt(3 Theta) pi rho_s eps_s g0 / (6 (1 - ep_star)), the
    condition mu_s du/dn + F_2 u_sl = 0). The friction takes the kinetic energy F |u_t|^2 per
    unit area from the mean flow and the wall, at rest, does no work: that energy stays in the
    gas as heat, which is JJ's slip generation in their energy condition
    kappa dTheta/dn = F |u_t|^2 - gamma_w. The solvers keep it exactly so: their energy flux
    through a wall is the heat flux alone (closures.walls.base).
    Giving ``specularity`` selects "partial-slip" (``momentum`` left None); "specular" or
    "no-slip" with a specularity is refused. At level 2 (no mean flow) only gamma_w acts.

    ``e_w`` is the particle-wall restitution in (0, 1] (1: no dissipation, an adiabatic
    wall). ``phi_max`` defaults to ``closures.particles.PACKING[dim]`` (0.64 in 3D, 0.82 in
    2D). In 2D the 3D coefficients are used as they are with the disk packing (the form
    docs/design.md prescribes); no separate disk derivation is implied.
    """

    def __init__(self, e_w: float, phi_max: float | None = None, momentum: str | None = None,
                 specularity: float | None = None):
        if specularity is not None:
            specularity = scalar_in_range("specularity (Johnson-Jackson specularity coefficient)", specularity,
                                          0.0, 1.0, lo_open=False, hi_open=False)
            if momentum not in (None, "partial-slip"):
                raise ValueError(f"specularity is the partial-slip condition's coefficient: it does not fit "
                                 f"momentum={momentum!r} (leave momentum out, or give 'partial-slip')")
            momentum = "partial-slip"
        elif momentum == "partial-slip":
            raise ValueError("momentum='partial-slip' needs specularity (the specularity coefficient in [0, 1])")
        self.momentum = check_momentum("specular" if momentum is None else momentum, partial_slip=True)
        self.specularity = specularity
        self.e_w = scalar_in_range("e_w (particle-wall restitution)", e_w, 0.0, 1.0,
                                   lo_open=True, hi_open=False)
        self.phi_max = None if phi_max is None else scalar_in_range(
            "phi_max (packing fraction)", phi_max, 0.0, 1.0, lo_open=True, hi_open=True)

    def packing(self, particles: Particles) -> float:
        """phi_max used for ``particles``: the given one or PACKING[dim]."""
        return PACKING[particles.dim] if self.phi_max is None else self.phi_max

    def coefficient(self, particles: Particles) -> float:
        """c_w = sqrt(3) pi (1 - e_w^2) / (4 phi_max), dimensionless."""
        _check_particles(particles)
        return math.sqrt(3.0) * math.pi * (1.0 - self.e_w ** 2) / (4.0 * self.packing(particles))

    def slip_coefficient(self, particles: Particles) -> float:
        """b_w = sqrt(3) pi phi' / (6 phi_max), dimensionless (0 without partial slip)."""
        _check_particles(particles)
        if self.specularity is None:
            return 0.0
        return math.sqrt(3.0) * math.pi * self.specularity / (6.0 * self.packing(particles))

    def friction(self, particles: Particles, phi, theta, radial=None):
        """F = b_w rho phi g0 sqrt(Theta) [kg/(m^2 s) 3D, kg/(m s) 2D] of the partial-slip condition:
        the wall shear stress on the gas is -F u_t and the slip heating F |u_t|^2 (vectorised)."""
        bw = self.slip_coefficient(particles)
        g0 = as_radial(radial, particles.dim)
        phi = check_phi(phi, particles.dim, g0.packing)
        th = temperature("theta", theta)
        out = bw * particles.density * phi * g0.g0_unchecked(phi) * np.sqrt(th)
        return float(out) if np.ndim(out) == 0 else out

    def sink(self, particles: Particles, phi, theta, radial=None):
        """gamma_w = c_w rho phi g0 Theta^{3/2} [W/m^2 in 3D, W/m in 2D], vectorised (broadcast)."""
        cw = self.coefficient(particles)
        g0 = as_radial(radial, particles.dim)
        phi = check_phi(phi, particles.dim, g0.packing)
        th = temperature("theta", theta)
        out = cw * particles.density * phi * g0.g0_unchecked(phi) * th * np.sqrt(th)
        return float(out) if np.ndim(out) == 0 else out

    def robin_coefficient(self, particles: Particles, phi, kappa_hat, radial=None):
        """C [1/m] of the Robin form dTheta/dn = -C Theta, C = c_w rho phi g0 / kappa_hat.

        With kappa = kappa_hat sqrt(Theta) the JJ condition kappa dTheta/dn = -gamma_w is
        exactly linear in Theta: kappa_hat sqrt(Theta) dTheta/dn = -c_w rho phi g0 Theta^{3/2}.
        ``kappa_hat`` [kg/m^2 in 3D, kg/m in 2D] is the conductivity's kappa/sqrt(Theta) at the
        wall (e.g. ``conductivity.kappa_hat(phi)``); n is the outward normal. C = 0 for e_w = 1.
        """
        cw = self.coefficient(particles)
        g0 = as_radial(radial, particles.dim)
        phi = check_phi(phi, particles.dim, g0.packing)
        kh = np.asarray(kappa_hat, dtype=float)
        if not np.all(np.isfinite(kh)) or np.any(kh <= 0):
            raise ValueError(f"kappa_hat must be finite and > 0 (kg/m^2 in 3D, kg/m in 2D), got {kappa_hat!r}")
        out = cw * particles.density * phi * g0.g0_unchecked(phi) / kh
        return float(out) if np.ndim(out) == 0 else out

    def __repr__(self):
        extra = ("" if self.momentum == "specular" else f", specularity={self.specularity!r}"
                 if self.momentum == "partial-slip" else f", momentum={self.momentum!r}")
        return f"JohnsonJacksonWall(e_w={self.e_w:g}, phi_max={self.phi_max!r}{extra})"

    def hydro_args(self, particles, radial, transport):
        return JohnsonJacksonArgs(self.coefficient(particles) * particles.density, self.tangential_sign,
                                  radial.kernel_args(), transport.conductivity.kernel_args(),
                                  self.slip_coefficient(particles) * particles.density,
                                  transport.shear_viscosity.kernel_args())

    def ghost_form(self, cells):
        """Robin dTheta/dn = -C Theta at the face: Theta_g = Theta_i (1 - C dx/2)/(1 + C dx/2)."""
        c = self.robin_coefficient(cells.particles, cells.phi, cells.kappa_hat, cells.radial)
        a = 0.5 * np.asarray(c, float) * cells.dx
        alpha = (1.0 - a) / (1.0 + a)
        return np.broadcast_to(alpha, np.shape(cells.phi)).astype(float), cells.full(0.0)

    def py_pde_condition(self, cells):
        c = np.asarray(self.robin_coefficient(cells.particles, cells.phi, cells.kappa_hat, cells.radial), float)
        value = float(c.flat[0]) if np.allclose(c, c.flat[0], rtol=1e-14, atol=0) else c
        return {"type": "mixed", "value": value, "const": 0.0}


def _check_particles(particles):
    if not isinstance(particles, Particles):
        raise TypeError("particles must be a closures.Particles")
