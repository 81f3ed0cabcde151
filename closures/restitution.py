"""Normal restitution: constant, or velocity-dependent e(v) (paper Eq. 1) with its Maxwell average.

The normal part of the translational dissipation, Gamma_T1 (Eqs. 17, 25, A5), is
-c [1 - e^2]_M K(Theta_T) with c = 12 (3D) or 4 (2D). For a velocity-dependent e the
bracket is the average of 1 - e(v)^2 over approaching pairs weighted by v^3 and the
Maxwellian of the normal relative velocity v (variance 2 Theta_T), the same in 2D and 3D:
    [1 - e^2]_M = 1 - e0^2 + A e0^2 Va^4 (2/(4 Theta + Va^2)^2 - A/(8 Theta + Va^2)^2).
"""

from __future__ import annotations

import numpy as np

from ._validate import positive, scalar_in_range, temperature


def normal_factor(theta, e0, A, Va):
    """Maxwell-averaged 1 - e^2 of Eq. (A5) at temperature ``theta`` [m^2/s^2].

    Pure arithmetic so the same source serves numpy arrays and numba scalars;
    ``A = 0`` gives the constant-e value 1 - e0^2.
    """
    va2 = Va * Va
    return 1.0 - e0 * e0 + A * e0 * e0 * va2 * va2 * (
        2.0 / (4.0 * theta + va2) ** 2 - A / (8.0 * theta + va2) ** 2)


class ConstantRestitution:
    """A constant normal restitution coefficient e in (0, 1]."""

    is_constant = True

    def __init__(self, e: float):
        self.e0 = scalar_in_range("e (normal restitution)", e, 0.0, 1.0, lo_open=True, hi_open=False)
        self.A = 0.0
        self.Va = 1.0  # unused when A = 0; finite so the shared kernel stays finite

    @property
    def e_ref(self) -> float:
        """The e entering theta_c and beta_f (Eq. 12): e itself."""
        return self.e0

    def e(self, v):
        """e at normal impact speed ``v`` [m/s]: the constant, broadcast to ``v``'s shape."""
        return np.full_like(np.asarray(v, dtype=float), self.e0)

    def dissipation_factor(self, theta_t):
        """1 - e^2, broadcast to ``theta_t``'s shape (Eq. 17)."""
        th = temperature("theta_t", theta_t)
        return normal_factor(th, self.e0, 0.0, 1.0)

    def params(self) -> tuple[float, float, float]:
        """(e0, A, Va) for :func:`normal_factor` kernels."""
        return (self.e0, 0.0, 1.0)

    def __repr__(self):
        return f"ConstantRestitution(e={self.e0:g})"


class VelocityDependentRestitution:
    """e(v) = e0 [1 - A exp(-(v/Va)^2)], paper Eq. (1), v the normal impact speed |c12.k|.

    SI: ``Va`` in m/s. The paper's steel fit e0 = 0.9, A = 0.4, Va^2 = 200 cm^2/s^2
    = 0.02 m^2/s^2 are the defaults. e(v) runs from e0 (1 - A) at rest to e0 at high speed.
    """

    is_constant = False

    def __init__(self, e0: float = 0.9, A: float = 0.4, Va: float = 0.02 ** 0.5):
        self.e0 = scalar_in_range("e0 (high-speed restitution)", e0, 0.0, 1.0, lo_open=True, hi_open=False)
        self.A = scalar_in_range("A (low-speed reduction of e)", A, 0.0, 1.0, lo_open=False, hi_open=True)
        self.Va = positive("Va (velocity scale)", Va, "m/s")

    @property
    def e_ref(self) -> float:
        """The e entering theta_c and beta_f in the paper's approximation: e0 (Sec. III)."""
        return self.e0

    def e(self, v):
        """e at normal impact speed ``v`` [m/s] (Eq. 1); ``|v|`` is used."""
        v = np.asarray(v, dtype=float)
        return self.e0 * (1.0 - self.A * np.exp(-(v / self.Va) ** 2))

    def dissipation_factor(self, theta_t):
        """Maxwell-averaged 1 - e^2 at translational temperature ``theta_t`` [m^2/s^2] (Eq. A5)."""
        th = temperature("theta_t", theta_t)
        return normal_factor(th, self.e0, self.A, self.Va)

    def params(self) -> tuple[float, float, float]:
        return (self.e0, self.A, self.Va)

    def __repr__(self):
        return f"VelocityDependentRestitution(e0={self.e0:g}, A={self.A:g}, Va={self.Va:g})"
