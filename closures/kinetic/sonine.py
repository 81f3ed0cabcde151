r"""First-Sonine collision integrals of the package's collision map (docs/sonine.md).

The one-particle distribution of a homogeneous gas, in the reduced velocities
c = v / sqrt(Theta_T) and s = w sqrt(I / (m Theta_R)) (per-degree temperatures, docs/design.md
section 3; N = dim translational, N_r rotational degrees of freedom), is taken as

    f = f_M(c) f_M(s) [1 + a20 S2_N(x) + a02 S2_Nr(y) + a11 S1_N(x) S1_Nr(y) + b P(c, s)],
    x = c^2/2,  y = s^2/2,  S1_D(x) = D/2 - x,  S2_D(x) = x^2/2 - (D + 2) x/2 + D (D + 2)/8,
    P = (c.s)^2 - c^2 s^2/3  (3D only: in 2D c.w = 0),  b = (3/20) a_cw (1 + a11),

so that the cumulants are the fourth-moment ratios the DSMC records,
    a20 = (N/(N+2)) <c^4>/<c^2>^2 - 1,   a02 = (N_r/(N_r+2)) <s^4>/<s^2>^2 - 1,
    a11 = <c^2 s^2>/(<c^2><s^2>) - 1,   a_cw = 3 <(c.s)^2>/<c^2 s^2> - 1
(<P^2> = 20 under the Maxwellian gives the factor 3/20; a_cw is the correlation of the spin
with the direction of motion that Brilliantov et al. 2007 measured in rough gases).
With f1 f2 expanded to first order in the cumulants, the collisional rate of change of a
one-particle moment <Psi> is, per particle (units m = d = Theta_T = 1 inside the sampling),

    d<Psi>/dt = C_N coef sqrt(Theta_T) Theta_T^p  sum_j a_j E_rate[dPsi W_j],   a_0 = 1,

C_N = 12 (3D) or 4 (2D), coef = phi g0/(d sqrt(pi)) [1/m] (closures.kernels), p = deg(Psi)/2,
dPsi = Psi(1') + Psi(2') - Psi(1) - Psi(2) over one collision of the package's map
(closures.kinetic.collision, the Coulomb rule and e(v), with the paper's or the exact cap e as in
:mod:`closures.kinetic.montecarlo`), E_rate the expectation over Maxwellian pairs weighted by
their collision rate (c12 with a Rayleigh normal part as in the Monte Carlo of Gamma; the
centre-of-mass velocity N(0, 1/2) per component; spins N(0, 4 lam) per component), and the
weights W_0 = 1, W_20 = S2_N(x1) + S2_N(x2), W_02 = S2_Nr(y1) + S2_Nr(y2),
W_11 = S1_N(x1) S1_Nr(y1) + S1_N(x2) S1_Nr(y2), W_cw = (3/20) (P(c1, s1) + P(c2, s2)) (so that its
coefficient is a_cw (1 + a11)). The moments Psi (dimensionless, per particle):
    Psi_0 = 1 (dPsi_0 := 2: the collision count), Psi_1 = c^2, Psi_2 = I w^2 / m,
    Psi_3 = c^4, Psi_4 = (I w^2 / m)^2, Psi_5 = c^2 I w^2 / m, Psi_6 = I (c.w)^2 / m.
Every entry E_rate[dPsi_k W_j] depends on lam = Theta_R/(q Theta_T) and, for e(v), on
Theta_T / Va^2; with a constant e on lam alone. :class:`SonineTable` samples them once per
collision model at Chebyshev nodes in t = sqrt(1 + lam) (and x = ln(Theta_T/Va^2) for e(v)) with
the same random numbers at every node (common random numbers: the interpolant is smooth), and
interpolates. SI units outside the sampling: temperatures m^2/s^2.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.polynomial import chebyshev as _cheb

from .._compile import kernel
from ..errors import ComputationError
from ..restitution import restitution_e
from .collision import (check_collision_model, collision_delta_2d, collision_delta_3d,
                        paper_rule_normal_correction)
from .exact import DEFAULT_CLOSURE, cap_restitution
from .montecarlo import normal_and_gaussian, rate_weighted_c12

__all__ = ["N_MOMENTS", "N_WEIGHTS", "SonineMC", "sonine_mc", "SonineTable"]

#: rows of the coefficient arrays: the collision count and Psi_1..Psi_6 (module docstring)
N_MOMENTS = 7
#: columns: the weights W_0, W_20, W_02, W_11, W_cw
N_WEIGHTS = 5


class SonineMC(NamedTuple):
    """E_rate[dPsi_k W_j] (``mean``, shape (7, 5); rows k, columns j) and standard errors."""

    mean: np.ndarray
    se: np.ndarray
    n_samples: int


@kernel(inline="always")
def _s1(d, x):
    return 0.5 * d - x


@kernel(inline="always")
def _s2(d, x):
    return 0.5 * x * x - 0.5 * (d + 2.0) * x + 0.125 * d * (d + 2.0)


@kernel
def _sonine_kernel(dim, q, rest, sq_theta, e_cap, fric, lam, n, seed, acc, acc2):
    """Sums of dPsi_k W_j and of their squares over ``n`` rate-weighted Maxwellian pairs into
    ``acc`` and ``acc2`` (7 x 5; module docstring). Units m = d = Theta_T = 1: I = q/4, spins
    N(0, 4 lam) per component; ``sq_theta`` = sqrt(Theta_T) [m/s] converts a normal speed for the
    restitution law; ``e_cap`` < 0: the per-collision e in the sliding cap, else that e."""
    np.random.seed(seed)
    nd = float(dim)
    nr = 3.0 if dim == 3 else 1.0
    sqh = math.sqrt(0.5)
    sw = 2.0 * math.sqrt(lam)
    inertia = 0.25 * q
    psi = np.empty(N_MOMENTS)
    wt = np.empty(N_WEIGHTS)
    for _ in range(n):
        kx, ky, kz, tx, ty, tz = normal_and_gaussian(dim)
        gx, gy, gz, u = rate_weighted_c12(kx, ky, kz, tx, ty, tz)
        mx, my = sqh * np.random.normal(), sqh * np.random.normal()
        mz = sqh * np.random.normal() if dim == 3 else 0.0
        c1x, c1y, c1z = mx + 0.5 * gx, my + 0.5 * gy, mz + 0.5 * gz
        c2x, c2y, c2z = mx - 0.5 * gx, my - 0.5 * gy, mz - 0.5 * gz
        if dim == 3:
            s1x, s1y, s1z = np.random.normal(), np.random.normal(), np.random.normal()
            s2x, s2y, s2z = np.random.normal(), np.random.normal(), np.random.normal()
        else:
            s1x = s1y = s2x = s2y = 0.0
            s1z, s2z = np.random.normal(), np.random.normal()
        w1x, w1y, w1z = sw * s1x, sw * s1y, sw * s1z
        w2x, w2y, w2z = sw * s2x, sw * s2y, sw * s2z
        e_n = restitution_e(u * sq_theta, rest)
        e_t = e_n if e_cap < 0.0 else e_cap
        if dim == 3:
            dcx, dcy, dcz, dwx, dwy, dwz, _ = collision_delta_3d(
                gx, gy, gz, w1x + w2x, w1y + w2y, w1z + w2z, kx, ky, kz, 1.0, q, e_t, fric)
        else:
            dcx, dcy, dwz, _ = collision_delta_2d(gx, gy, w1z + w2z, kx, ky, 1.0, q, e_t, fric)
            dcz = dwx = dwy = 0.0
        fix = paper_rule_normal_correction(-u, e_n, e_t)
        dcx += fix * kx
        dcy += fix * ky
        dcz += fix * kz
        cc1 = c1x * c1x + c1y * c1y + c1z * c1z
        cc2 = c2x * c2x + c2y * c2y + c2z * c2z
        rr1 = inertia * (w1x * w1x + w1y * w1y + w1z * w1z)
        rr2 = inertia * (w2x * w2x + w2y * w2y + w2z * w2z)
        p1x, p1y, p1z = c1x + dcx, c1y + dcy, c1z + dcz
        p2x, p2y, p2z = c2x - dcx, c2y - dcy, c2z - dcz
        q1x, q1y, q1z = w1x + dwx, w1y + dwy, w1z + dwz
        q2x, q2y, q2z = w2x + dwx, w2y + dwy, w2z + dwz
        pc1 = p1x * p1x + p1y * p1y + p1z * p1z
        pc2 = p2x * p2x + p2y * p2y + p2z * p2z
        pr1 = inertia * (q1x * q1x + q1y * q1y + q1z * q1z)
        pr2 = inertia * (q2x * q2x + q2y * q2y + q2z * q2z)
        psi[0] = 2.0
        psi[1] = pc1 + pc2 - cc1 - cc2
        psi[2] = pr1 + pr2 - rr1 - rr2
        psi[3] = pc1 * pc1 + pc2 * pc2 - cc1 * cc1 - cc2 * cc2
        psi[4] = pr1 * pr1 + pr2 * pr2 - rr1 * rr1 - rr2 * rr2
        psi[5] = pc1 * pr1 + pc2 * pr2 - cc1 * rr1 - cc2 * rr2
        d1 = c1x * w1x + c1y * w1y + c1z * w1z
        d2 = c2x * w2x + c2y * w2y + c2z * w2z
        e1 = p1x * q1x + p1y * q1y + p1z * q1z
        e2 = p2x * q2x + p2y * q2y + p2z * q2z
        psi[6] = inertia * (e1 * e1 + e2 * e2 - d1 * d1 - d2 * d2)
        x1, x2 = 0.5 * cc1, 0.5 * cc2
        y1 = 0.5 * (s1x * s1x + s1y * s1y + s1z * s1z)
        y2 = 0.5 * (s2x * s2x + s2y * s2y + s2z * s2z)
        wt[0] = 1.0
        wt[1] = _s2(nd, x1) + _s2(nd, x2)
        wt[2] = _s2(nr, y1) + _s2(nr, y2)
        wt[3] = _s1(nd, x1) * _s1(nr, y1) + _s1(nd, x2) * _s1(nr, y2)
        if dim == 3:
            o1 = c1x * s1x + c1y * s1y + c1z * s1z
            o2 = c2x * s2x + c2y * s2y + c2z * s2z
            wt[4] = 0.15 * (o1 * o1 - 4.0 * x1 * y1 / 3.0 + o2 * o2 - 4.0 * x2 * y2 / 3.0)
        else:
            wt[4] = 0.0
        for k in range(N_MOMENTS):
            for j in range(N_WEIGHTS):
                v = psi[k] * wt[j]
                acc[k, j] += v
                acc2[k, j] += v * v


def _n_samples(n_samples):
    n = int(n_samples) if isinstance(n_samples, (int, np.integer)) else -1
    if n < 2:
        raise ValueError(f"n_samples must be an integer >= 2, got {n_samples!r}")
    return n


def sonine_mc(particles, restitution, friction=None, *, lam, theta_t=None, closure=DEFAULT_CLOSURE,
              n_samples=400_000, seed=0) -> SonineMC:
    """E_rate[dPsi_k W_j] of the module docstring by Monte Carlo at lam = Theta_R/(q Theta_T) >= 0
    (and Theta_T [m^2/s^2] for a velocity-dependent e), ``closure`` "paper" or "exact" (the cap's
    e, as in :func:`closures.kinetic.montecarlo.gamma_mc`). Reproducible for a given ``seed``; the
    same seed at every lam and Theta_T uses the same random numbers. Dimensionless results."""
    friction = check_collision_model(particles, restitution, friction)
    lam = float(lam)
    if not (math.isfinite(lam) and lam >= 0.0):
        raise ValueError(f"lam = Theta_R/(q Theta_T) must be finite and >= 0, got {lam!r}")
    n = _n_samples(n_samples)
    seed = _seed(seed)
    if restitution.is_constant:
        sq = 1.0
    else:
        if theta_t is None or not (math.isfinite(float(theta_t)) and float(theta_t) > 0.0):
            raise ValueError(f"theta_t must be > 0 (m^2/s^2) with a velocity-dependent e, got {theta_t!r}")
        sq = math.sqrt(float(theta_t))
    acc = np.zeros((N_MOMENTS, N_WEIGHTS))
    acc2 = np.zeros((N_MOMENTS, N_WEIGHTS))
    _sonine_kernel(int(particles.dim), float(particles.q), restitution.kernel_args(), sq,
                   cap_restitution(restitution, closure), friction.kernel_args(), lam, n, int(seed),
                   acc, acc2)
    mean = acc / n
    se = np.sqrt(np.maximum(acc2 / n - mean * mean, 0.0) / (n - 1))
    return SonineMC(mean, se, n)


def _seed(seed):
    if not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2 ** 32:
        raise ValueError(f"seed must be an integer in [0, 2^32), got {seed!r}")
    return int(seed)


def _nodes(n):
    return np.cos(math.pi * (np.arange(n) + 0.5) / n)


class SonineTable:
    """E_rate[dPsi_k W_j](Theta_T, lam) of one collision model, sampled once and interpolated.

    Constant e: a Chebyshev interpolant in t = sqrt(1 + lam) on [1, sqrt(1 + lam_max)] through
    ``n_lam`` nodes. Velocity-dependent e: a tensor interpolant in x = ln(Theta_T/v_s^2) on
    ``x_range`` (``n_x`` nodes; v_s the law's velocity scale) and t; hotter or colder than the
    range, the tables of the law's high- or low-speed constant e. ``n_samples`` pairs per node,
    the same ``seed`` at every node (common random numbers). lam > lam_max is refused
    (ComputationError naming lam), never extrapolated.
    """

    def __init__(self, particles, restitution, friction=None, *, closure=DEFAULT_CLOSURE,
                 n_samples=400_000, seed=0, lam_max=30.0, n_lam=14, x_range=(-10.0, 5.0), n_x=14):
        friction = check_collision_model(particles, restitution, friction)
        self.particles, self.restitution, self.friction = particles, restitution, friction
        s = self.check_settings(closure=closure, n_samples=n_samples, seed=seed, lam_max=lam_max,
                                n_lam=n_lam, x_range=x_range, n_x=n_x)
        self.closure, self.n_samples, self.seed = s["closure"], s["n_samples"], s["seed"]
        self.lam_max, self.n_lam, self.n_x, self.x_range = s["lam_max"], s["n_lam"], s["n_x"], s["x_range"]
        self.t_max = math.sqrt(1.0 + self.lam_max)
        lo, hi = self.x_range
        tn = 0.5 * (1.0 + self.t_max) + 0.5 * (self.t_max - 1.0) * _nodes(self.n_lam)
        self._lam_nodes = tn * tn - 1.0
        self._vt = np.linalg.inv(_cheb.chebvander(_nodes(self.n_lam), self.n_lam - 1))
        if restitution.is_constant:
            self._const = self._fit_lam(restitution, None)
        else:
            from ..restitution import ConstantRestitution
            self._ln_vs2 = 2.0 * math.log(float(restitution.velocity_scale))
            self._hot = self._fit_lam(ConstantRestitution(restitution.e_high), None)
            self._cold = self._fit_lam(ConstantRestitution(restitution.e_low), None)
            xn = 0.5 * (lo + hi) + 0.5 * (hi - lo) * _nodes(self.n_x)
            vals = np.stack([self._sample(restitution, math.exp(x + self._ln_vs2)) for x in xn])
            # coefficients c[x order, t order, k, j]
            vx = np.linalg.inv(_cheb.chebvander(_nodes(self.n_x), self.n_x - 1))
            self._coef2 = np.einsum("ax,xt...->at...", vx, np.einsum("bt,xt...->xb...", self._vt, vals))

    @staticmethod
    def check_settings(*, closure, n_samples, seed, lam_max, n_lam, x_range, n_x) -> dict:
        """The table settings validated (a ValueError naming the first bad one), as a dict."""
        from .exact import check_closure
        check_closure(closure)
        seed = _seed(seed)
        lam_max = float(lam_max)
        if not (math.isfinite(lam_max) and lam_max > 0.0):
            raise ValueError(f"lam_max must be finite and > 0, got {lam_max!r}")
        for name, v in (("n_lam", n_lam), ("n_x", n_x)):
            if not isinstance(v, (int, np.integer)) or v < 4:
                raise ValueError(f"{name} must be an integer >= 4, got {v!r}")
        try:
            lo, hi = map(float, x_range)
        except (TypeError, ValueError):
            lo = hi = math.nan
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ValueError(f"x_range must be finite (lo, hi) with lo < hi, got {x_range!r}")
        return dict(closure=closure, n_samples=_n_samples(n_samples), seed=int(seed), lam_max=lam_max,
                    n_lam=int(n_lam), x_range=(lo, hi), n_x=int(n_x))

    def _sample(self, rest, theta_t):
        th = None if rest.is_constant else theta_t
        return np.stack([sonine_mc(self.particles, rest, self.friction, lam=lam, theta_t=th,
                                   closure=self.closure, n_samples=self.n_samples, seed=self.seed).mean
                         for lam in self._lam_nodes])

    def _fit_lam(self, rest, theta_t):
        return np.einsum("bt,t...->b...", self._vt, self._sample(rest, theta_t))

    def _tm(self, lam):
        lam = float(lam)
        if not (lam >= 0.0) or lam > self.lam_max:
            raise ComputationError(f"lam = Theta_R/(q Theta_T) = {lam:.4g} is outside the Sonine table's "
                                   f"[0, {self.lam_max:g}] (raise lam_max)")
        return (2.0 * math.sqrt(1.0 + lam) - (1.0 + self.t_max)) / (self.t_max - 1.0)

    def coefficients(self, theta_t, lam) -> np.ndarray:
        """E_rate[dPsi_k W_j] (7 x 5) at Theta_T [m^2/s^2] and lam (interpolated)."""
        tm = self._tm(lam)
        if self.restitution.is_constant:
            return np.tensordot(_cheb.chebvander(np.array([tm]), self.n_lam - 1)[0], self._const, 1)
        x = math.log(float(theta_t)) - self._ln_vs2
        lo, hi = self.x_range
        if x > hi or x < lo:
            c = self._hot if x > hi else self._cold
            return np.tensordot(_cheb.chebvander(np.array([tm]), self.n_lam - 1)[0], c, 1)
        xm = (2.0 * x - (lo + hi)) / (hi - lo)
        tx = _cheb.chebvander(np.array([xm]), self.n_x - 1)[0]
        tt = _cheb.chebvander(np.array([tm]), self.n_lam - 1)[0]
        return np.einsum("a,b,ab...->...", tx, tt, self._coef2)
