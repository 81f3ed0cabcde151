"""The pressure family's contract: p = p_hat(phi) Theta and the isentropic sound speed.

A law derives from :class:`Pressure`, registers by name in :data:`REGISTRY`, returns its record
from ``kernel_args()`` and registers two compiled scalar kernels for that record:

* ``pressure_hat(phi, args)`` = p / Theta [kg/m^3 in 3D, kg/m^2 in 2D], so that
  p = p_hat Theta is in Pa (3D) or N/m (2D) for Theta [m^2/s^2];
* ``sound_factor(phi, args)`` = c^2 / Theta (dimensionless), c the isentropic sound speed of
  the level-3 equations (docs/design.md section 4) with internal energy (N/2) Theta per unit mass:
  writing p = rho phi Theta Z(phi) (m = rho phi the mass density),
      c^2 = (dp/dm)_s = (dp/dm)_Theta + (dp/dTheta)_m (dTheta/dm)_s,
      (dTheta/dm)_s = (2/N) p / m^2  (from (N/2) m DTheta/Dt = -p div u and Dm/Dt = -m div u),
      c^2 = Theta [Z + phi Z'(phi) + (2/N) Z^2];
  dilute (Z = 1): gamma Theta with gamma = 1 + 2/N = 5/3 (3D), 2 (2D).

Solvers call the generics; the numpy methods run the same compiled kernels over arrays.
"""

from __future__ import annotations

import numpy as np

from .._compile import kernel
from .._generic import unary_generic
from ..registry import family
from .common import ParticleClosure, on_array, times_theta

#: The pressure closures, by name.
REGISTRY = family("pressure")

pressure_hat = unary_generic(
    "pressure_hat", "p_hat(phi, args) = p/Theta [kg/m^3 3D, kg/m^2 2D] (compiled).")
sound_factor = unary_generic(
    "sound_factor", "c^2/Theta = Z + phi Z' + (2/N) Z^2, dimensionless (compiled).")


@kernel
def _pressure_hat_on_array(phi, args, out):
    for i in range(phi.size):
        out[i] = pressure_hat(phi[i], args)


@kernel
def _sound_factor_on_array(phi, args, out):
    for i in range(phi.size):
        out[i] = sound_factor(phi[i], args)


class Pressure(ParticleClosure):
    """Base of the pressure closures (p = p_hat(phi) Theta). Vectorised numpy methods, checked
    inputs: phi in (0, packing), Theta >= 0 [m^2/s^2]."""

    registry_name = "pressure"
    family = "pressure"

    def pressure_hat(self, phi):
        """p / Theta [kg/m^3 in 3D, kg/m^2 in 2D] at solid (area) fraction ``phi``."""
        return self._checked(_pressure_hat_on_array, phi)

    def pressure_hat_unchecked(self, phi):
        """:meth:`pressure_hat` without the range check."""
        return on_array(_pressure_hat_on_array, phi, self.kernel_args())

    def pressure(self, phi, theta):
        """p = p_hat(phi) Theta [Pa in 3D, N/m in 2D] at ``phi`` and Theta [m^2/s^2] (broadcast)."""
        return times_theta(self.pressure_hat(phi), theta, 1.0)

    def compressibility(self, phi):
        """Z = p / (rho phi Theta), dimensionless (1 for the ideal gas)."""
        phi = self.check_phi(phi)
        return self.pressure_hat_unchecked(phi) / (self.particles.density * phi)

    def sound_factor(self, phi):
        """c^2 / Theta = Z + phi Z' + (2/N) Z^2 (module docstring), dimensionless."""
        return self._checked(_sound_factor_on_array, phi)

    def sound_speed(self, phi, theta):
        """Isentropic sound speed c = sqrt(sound_factor(phi) Theta) [m/s], Theta [m^2/s^2] (broadcast)."""
        return times_theta(np.sqrt(self.sound_factor(phi)), theta)
