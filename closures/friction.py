"""Coulomb friction with a sticking tangential restitution beta0 (paper Eqs. 8-12)."""

from __future__ import annotations

import math

import numpy as np

from ._validate import scalar_in_range


class CoulombFriction:
    """Friction coefficient ``mu`` >= 0 and sticking tangential restitution ``beta0`` in [-1, 1].

    A collision sticks (beta = beta0) when the impact angle theta between the contact
    velocity g and the normal is below theta_c, and slides otherwise with
    beta_f = -1 + mu (1 + q)/q (1 + e) cot(theta) (Eq. 11). ``mu = 0`` or ``beta0 = -1``
    is the smooth (frictionless) limit.
    """

    def __init__(self, mu: float, beta0: float):
        self.mu = scalar_in_range("mu (friction coefficient)", mu, 0.0, math.inf, lo_open=False, hi_open=True)
        self.beta0 = scalar_in_range("beta0 (sticking tangential restitution)", beta0, -1.0, 1.0,
                                     lo_open=False, hi_open=False)

    @property
    def is_smooth(self) -> bool:
        """True when no tangential impulse acts (mu = 0 or beta0 = -1)."""
        return self.mu == 0.0 or self.beta0 == -1.0

    def eta0(self, q: float) -> float:
        """eta0 = (1 + beta0) q / (2 (1 + q)) (after Eq. 21), dimensionless."""
        return (1.0 + self.beta0) * q / (2.0 * (1.0 + q))

    def tan_theta_c(self, e: float, q: float) -> float:
        """tan(theta_c) = mu (1 + e)/(1 + beta0) (1 + q)/q (Eq. 12); inf when beta0 = -1."""
        if self.beta0 == -1.0:
            return math.inf
        return self.mu * (1.0 + e) * (1.0 + q) / ((1.0 + self.beta0) * q)

    def theta_c(self, e, q: float):
        """Critical impact angle theta_c [rad] (Eq. 12); ``e`` may be an array (e.g. e(v))."""
        e = np.asarray(e, dtype=float)
        if self.beta0 == -1.0:
            return np.full_like(e, np.pi / 2)
        return np.arctan(self.mu * (1.0 + e) * (1.0 + q) / ((1.0 + self.beta0) * q))

    def beta_f(self, theta, e, q: float):
        """Sliding tangential restitution beta_f = -1 + mu (1+q)/q (1+e) cot(theta) (after Eq. 12).

        ``theta`` [rad] is the impact angle between g and the normal, in (0, pi/2].
        """
        theta = np.asarray(theta, dtype=float)
        if np.any((theta <= 0) | (theta > np.pi / 2)):
            raise ValueError("theta (impact angle) must lie in (0, pi/2] rad")
        return -1.0 + self.mu * (1.0 + q) / q * (1.0 + np.asarray(e, dtype=float)) / np.tan(theta)

    def beta(self, theta, e, q: float):
        """Tangential restitution of Eq. (11): beta0 if theta < theta_c, else beta_f."""
        bf = self.beta_f(theta, e, q)
        return np.where(np.asarray(theta) < self.theta_c(e, q), self.beta0, bf)

    def kernel_params(self, e: float, q: float) -> tuple[float, float]:
        """(eta0, cot theta_c) for the dissipation kernels; (0, 1) in the smooth limit.

        In the smooth limit every tangential term carries a factor eta0 (or mu) that is
        zero, but cot theta_c is 0 or inf there; a finite placeholder keeps 0 * finite = 0.
        """
        if self.is_smooth:
            return 0.0, 1.0
        return self.eta0(q), 1.0 / self.tan_theta_c(e, q)

    def __repr__(self):
        return f"CoulombFriction(mu={self.mu:g}, beta0={self.beta0:g})"
