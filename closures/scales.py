"""Physical scales of a granular gas (what a scene's box is to be compared with), SI units.

* mean free path (Enskog): l = 1/(sqrt(2) n sigma g0), n sigma = 6 phi/d (3D, sigma = pi d^2) or
  8 phi/(pi d) (2D, sigma = 2 d): l = d/(6 sqrt(2) phi g0) (3D), pi d/(8 sqrt(2) phi g0) (2D);
* Haff time t0 = 2/(b sqrt(Theta)) with dTheta/dt = -b Theta^{3/2} (Theta(t) = Theta0/(1 + t/t0)^2);
* acoustic time L/c, c the sound speed of the pressure closure (closures.transport);
* conduction time L^2/chi, chi = kappa/((N/2) rho phi) the thermal diffusivity;
* Brownian temperature k_B T/m of one grain in a medium at T: below it the medium, not the
  collisions, sets the grains' agitation.
"""

from __future__ import annotations

import math

import numpy as np


#: Boltzmann's constant [J/K] and the ambient temperature [K] of :func:`brownian_temperature`
K_BOLTZMANN = 1.380649e-23
T_AMBIENT_K = 293.15


def brownian_temperature(particles, temperature_k=T_AMBIENT_K) -> float:
    """k_B T/m [m^2/s^2] of one grain (closures.Particles.mass) at ``temperature_k`` [K]."""
    return K_BOLTZMANN * float(temperature_k) / particles.mass


def mean_free_path(model, phi) -> float:
    """Enskog mean free path [m] at solid (area) fraction ``phi`` with the model's g0."""
    p = model.particles
    phi = float(model.check_phi(phi))
    g0 = float(model.radial.g0(phi))
    if p.dim == 3:
        return p.diameter / (6.0 * math.sqrt(2.0) * phi * g0)
    return math.pi * p.diameter / (8.0 * math.sqrt(2.0) * phi * g0)


def haff_time(model, phi, theta_t, theta_r=None) -> float:
    """t0 = 2 Theta / |dTheta/dt| [s] of the homogeneous state at (phi, Theta_T, Theta_R): the Haff
    time of Theta(t) = Theta0/(1 + t/t0)^2 (for e(v) or Model II the instantaneous one)."""
    if model.carries_rotation and theta_r is None:
        theta_r = float(model.equilibrium_theta_r(theta_t))
    rate = float(model.rates(phi, theta_t, theta_r)[0])
    return 2.0 * float(theta_t) / abs(rate) if rate != 0.0 else math.inf
