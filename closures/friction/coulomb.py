"""Coulomb friction with a sticking tangential restitution beta0 (paper Eqs. 8-12)."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .._compile import kernel
from .._validate import Domain
from ..registry import family

#: The friction laws, by name.
REGISTRY = family("friction")


class CoulombArgs(NamedTuple):
    """Kernel arguments of :class:`CoulombFriction` (mu may be inf: perfectly rough)."""

    mu: float
    beta0: float


@kernel(inline="always")
def coulomb_eta(gn, gt, e, q, a):
    """Tangential impulse factor eta of one collision (corrected Eq. 9, docs/design.md section 3).

    gn = c12.k < 0 [m/s], gt = |g_t| [m/s] the tangential contact speed, e the normal
    restitution of this collision, q = 4I/(m d^2). Sticking: eta0 = (1 + beta0) q/(2 (1 + q));
    sliding when mu (1 + e) |gn| < 2 eta0 gt (theta > theta_c): eta = mu (1 + e) |gn| / (2 gt).
    (mu = inf gives inf * 0 = NaN in the comparison only when gn = 0, and falls to sticking.)
    """
    eta0 = 0.5 * (1.0 + a.beta0) * q / (1.0 + q)
    cap = a.mu * (1.0 + e) * abs(gn)
    if cap < 2.0 * eta0 * gt:
        return cap / (2.0 * gt)
    return eta0


@REGISTRY.register("coulomb")
class CoulombFriction:
    """Friction coefficient ``mu`` in [0, inf] and sticking tangential restitution ``beta0`` in [-1, 1].

    A collision sticks (beta = beta0) when the impact angle theta between the contact
    velocity g and the normal is below theta_c, and slides otherwise with
    beta_f = -1 + mu (1 + q)/q (1 + e) cot(theta) (Eq. 11). ``mu = 0`` or ``beta0 = -1``
    is the smooth (frictionless) limit; :meth:`perfectly_rough` (mu = inf) always sticks.
    """

    DOMAINS = {"mu": Domain("mu (friction coefficient)", 0.0, math.inf, lo_open=False, hi_open=True),
               "beta0": Domain("beta0 (sticking tangential restitution)", -1.0, 1.0, lo_open=False,
                               hi_open=False)}

    def __init__(self, mu: float, beta0: float):
        self._args = CoulombArgs(self.DOMAINS["mu"].check(mu), self.DOMAINS["beta0"].check(beta0))

    @classmethod
    def perfectly_rough(cls, beta0: float = 1.0) -> "CoulombFriction":
        """The limit mu -> inf: every collision sticks (a finite mu is what the constructor takes)."""
        f = cls(0.0, beta0)
        f._args = CoulombArgs(math.inf, f.beta0)
        return f

    @classmethod
    def smooth(cls) -> "CoulombFriction":
        """No tangential impulse (mu = 0, beta0 = -1)."""
        return cls(0.0, -1.0)

    mu = property(lambda self: self._args.mu, doc="friction coefficient mu")
    beta0 = property(lambda self: self._args.beta0, doc="sticking tangential restitution beta0")

    def kernel_args(self) -> CoulombArgs:
        return self._args

    @property
    def is_smooth(self) -> bool:
        """True when no tangential impulse acts (mu = 0 or beta0 = -1)."""
        return self.mu == 0.0 or self.beta0 == -1.0

    def eta0(self, q: float) -> float:
        """eta0 = (1 + beta0) q / (2 (1 + q)) (after Eq. 21), dimensionless."""
        return (1.0 + self.beta0) * q / (2.0 * (1.0 + q))

    def tan_theta_c(self, e: float, q: float) -> float:
        """tan(theta_c) = mu (1 + e)/(1 + beta0) (1 + q)/q (Eq. 12); inf when beta0 = -1 or mu = inf."""
        if self.beta0 == -1.0 or self.mu == math.inf:
            return math.inf
        return self.mu * (1.0 + e) * (1.0 + q) / ((1.0 + self.beta0) * q)

    def theta_c(self, e, q: float):
        """Critical impact angle theta_c [rad] (Eq. 12); ``e`` may be an array (e.g. e(v))."""
        e = np.asarray(e, dtype=float)
        if self.beta0 == -1.0 or self.mu == math.inf:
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
        """(eta0, cot theta_c) for the dissipation brackets; (0, 1) in the smooth limit.

        In the smooth limit every tangential term carries a factor eta0 (or mu) that is
        zero, but cot theta_c is 0 or inf there; a finite placeholder keeps 0 * finite = 0.
        """
        if self.is_smooth:
            return 0.0, 1.0
        return self.eta0(q), 1.0 / self.tan_theta_c(e, q)

    def __eq__(self, other):
        return isinstance(other, CoulombFriction) and self._args == other._args

    def __hash__(self):
        return hash(self._args)

    def __repr__(self):
        return f"CoulombFriction(mu={self.mu:g}, beta0={self.beta0:g})"
