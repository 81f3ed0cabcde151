"""Model II with first-Sonine cumulants: Theta_T, Theta_R and (a20, a02, a11) evolve together.

docs/sonine.md. The distribution is the Maxwellian of Model II times
1 + a20 S2(x) + a02 S2(y) + a11 S1(x) S1(y) (closures.kinetic.sonine). With
nu = C_N coef sqrt(Theta_T) [1/s] (C_N = 12 in 3D, 4 in 2D; coef = phi g0/(d sqrt(pi))) and
r_k = sum_j a_j E_k,j (a_0 = 1; E_k,j = E_rate[dPsi_k W_j] from :class:`SonineTable`):

    dTheta_T/dt = (Model II) + nu Theta_T (1/N)   sum_{j>0} a_j E_1,j,
    dTheta_R/dt = (Model II) + nu Theta_T (1/N_r) sum_{j>0} a_j E_2,j,
    da20/dt = nu r_3 / (N (N+2))               - 2 (1 + a20) dln(Theta_T)/dt,
    da02/dt = nu r_4 / (N_r (N_r+2) (q lam)^2) - 2 (1 + a02) dln(Theta_R)/dt,
    da11/dt = nu r_5 / (N N_r q lam)           - (1 + a11) (dln(Theta_T)/dt + dln(Theta_R)/dt),

the balances of <c^2>, <I w^2/m>, <c^4>, <(I w^2/m)^2> and <c^2 I w^2/m> written for the
cumulants (lam = Theta_R/(q Theta_T)). The Maxwellian parts of the two temperature rates are
Model II's own (closed forms, or the exact closure's tables), so that at a20 = a02 = a11 = 0 the
rates are Model II's bit for bit; the corrections and the fourth moments' rates are the
Monte Carlo coefficients of the package's collision map (the Coulomb rule and e(v)).

Selected by name from :data:`REGISTRY` ("model-ii-sonine"), a family of its own: the field
levels and the fit enumerate the Maxwellian models of closures.models.REGISTRY, whose state is
(Theta_T, Theta_R); this model carries three more variables and samples its table once per
collision model, so it runs at the homogeneous level (continuum.homogeneous.cool) only; its
quasi-stationary variant closures.sonine_qs ("model-ii-sonine-qs", a Maxwellian-state model of
closures.models.REGISTRY) runs at every level.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ._validate import temperature
from .errors import ComputationError
from .kinetic.exact import DEFAULT_CLOSURE
from .kinetic.sonine import SonineTable
from .models import ModelII
from .registry import family

#: Models with evolved Sonine cumulants, by name.
REGISTRY = family("cumulant-model")

_TABLES: dict = {}


class HCS(NamedTuple):
    """The homogeneous cooling state of a model: Theta_R/Theta_T, lam and the cumulants."""

    ratio: float
    lam: float
    a20: float
    a02: float
    a11: float
    a_cw: float


def _cumulants(a):
    a = np.asarray(a, dtype=float).ravel()
    if a.size != 4 or not np.all(np.isfinite(a)) or np.any(a <= -1.0):
        raise ValueError(f"cumulants (a20, a02, a11, a_cw) must be four finite numbers > -1, got {a!r}")
    return a


@REGISTRY.register("model-ii-sonine")
class ModelIISonine(ModelII):
    """Model II with the cumulants a20, a02, a11, a_cw as state (module docstring; a_cw stays 0 in 2D).

    ``closure``: the collision rule's cap e as for :class:`closures.ModelII` ("paper" or "exact").
    ``n_samples``, ``seed``, ``lam_max``, ``n_lam``, ``x_range``, ``n_x``: the Monte Carlo table
    (:class:`closures.kinetic.sonine.SonineTable`), built on first use and shared by every model
    of the same collision model and table settings. ``table``: a table to use instead (sampled
    for a nearby collision model of the same particles and kind of restitution law, e.g. the
    table a fit holds fixed while it varies the collision parameters, continuum.fit.problem);
    the Maxwellian parts of the rates stay this model's own.
    """

    name = "Model II + Sonine"
    n_cumulants = 4

    def __init__(self, particles, restitution, friction=None, *, closure=DEFAULT_CLOSURE, radial=None,
                 n_samples=400_000, seed=0, lam_max=30.0, n_lam=14, x_range=(-10.0, 5.0), n_x=14,
                 table=None):
        super().__init__(particles, restitution, friction, closure=closure, radial=radial)
        self._table_args = dict(closure=closure, n_samples=n_samples, seed=seed, lam_max=lam_max,
                                n_lam=n_lam, x_range=tuple(x_range), n_x=n_x)
        SonineTable.check_settings(**self._table_args)
        self._nd, self._nr = float(particles.dim), float(particles.n_rot)
        if table is not None:
            if not isinstance(table, SonineTable):
                raise TypeError("table must be a closures.kinetic.sonine.SonineTable")
            tp = table.particles
            if (tp.dim, tp.q) != (particles.dim, particles.q) or \
                    table.restitution.is_constant != restitution.is_constant:
                raise ValueError(f"table: sampled for dim {tp.dim}, q {tp.q:g} and a "
                                 f"{'constant' if table.restitution.is_constant else 'velocity-dependent'} e, "
                                 f"not this model's dim {particles.dim}, q {particles.q:g} and its law")
        self._given_table = table

    @property
    def table(self) -> SonineTable:
        if self._given_table is not None:
            return self._given_table
        key = (self.particles.dim, self.particles.q, self.restitution, self.friction,
               tuple(sorted(self._table_args.items())))
        if key not in _TABLES:
            _TABLES[key] = SonineTable(self.particles, self.restitution, self.friction, **self._table_args)
        return _TABLES[key]

    def kernel_args(self):
        raise ValueError("model-ii-sonine runs at the homogeneous level only (its cumulants are extra state "
                         "the field levels do not carry); use model-ii-sonine-qs there (the cumulants "
                         "slaved to lam, docs/sonine.md) or model-ii")

    def _theta_r_or_default(self, th_t, theta_r):
        th = super()._theta_r_or_default(th_t, theta_r)
        if np.any(np.asarray(th) <= 0.0) and not self.friction.is_smooth:
            raise ValueError("theta_r must be > 0 (m^2/s^2) for model-ii-sonine: the spin cumulant "
                             "a02 is undefined without rotation")
        return th

    # -- the rates ---------------------------------------------------------------------
    def _nu(self, phi, theta_t):
        return self.c_n * float(self.collision_coefficient(phi)) * math.sqrt(theta_t)

    def scaled_rates(self, theta_t, theta_r, a, linear=False):
        """(dln Theta_T/dt, dln Theta_R/dt, da20/dt, da02/dt, da11/dt, da_cw/dt, dTheta_R/dt/Theta_T),
        all divided by nu, at Theta_T, Theta_R [m^2/s^2] > 0 and the cumulants ``a`` = (a20, a02,
        a11, a_cw) (not checked: the caller's). The Maxwellian parts from Model II.
        ``linear``: the cumulant equations with the products of cumulants and corrections
        dropped (the literature's first-Sonine solution; only its fixed point is used)."""
        q = self.particles.q
        lam = theta_r / (q * theta_t)
        e = self.table.coefficients(theta_t, lam)
        b_t, b_r = self.brackets_at(theta_t, lam)
        nd, nr = self._nd, self._nr
        a20, a02, a11, acw = a
        cw = acw if linear else acw * (1.0 + a11)  # b P with b = (3/20) a_cw (1 + a11)
        w = np.array([a20, a02, a11, cw])
        # Model II: dTheta_T/dt / (nu Theta_T) = -(2/N) X, X = [1 - e^2]_M + (c_t/c_n) B_T
        x = float(self._normal(np.asarray(theta_t))) + (self.c_t / self.c_n) * float(b_t)
        lt0 = -(2.0 / nd) * x
        lt = lt0 + (e[1, 1:] @ w) / nd
        r_rot0 = -(2.0 / nr) * (self.c_t / self.c_n) * float(b_r)
        r_rot = r_rot0 + (e[2, 1:] @ w) / nr  # dTheta_R/dt / (nu Theta_T)
        full = np.concatenate(([1.0], w))
        r3, r4, r5, r6 = e[3] @ full, e[4] @ full, e[5] @ full, e[6] @ full
        # (1 + a) dln(Theta)/dt, or its part linear in the cumulants
        def grow(ai, rate, rate0):
            return rate + ai * rate0 if linear else (1.0 + ai) * rate
        da20 = r3 / (nd * (nd + 2.0)) - 2.0 * grow(a20, lt, lt0)
        if self.friction.is_smooth:
            return lt, 0.0, da20, 0.0, 0.0, 0.0, r_rot
        ql = q * lam
        lr, lr0 = r_rot / ql, r_rot0 / ql
        da02 = r4 / (nr * (nr + 2.0) * ql * ql) - 2.0 * grow(a02, lr, lr0)
        da11 = r5 / (nd * nr * ql) - grow(a11, lt + lr, lt0 + lr0)
        if self.particles.dim == 3:
            # a_cw = 3 M6/M5 - 1, M5 = N N_r q lam (1 + a11) Theta_T^2
            if linear:
                dacw = (3.0 * r6 - r5 - acw * (e[5, 0])) / (nd * nr * ql)
            else:
                dacw = (3.0 * r6 - (1.0 + acw) * r5) / (nd * nr * ql * (1.0 + a11))
        else:
            dacw = 0.0
        return lt, lr, da20, da02, da11, dacw, r_rot

    def cumulant_rates(self, phi, theta_t, theta_r, cumulants):
        """(dTheta_T/dt [m^2/s^3], dTheta_R/dt [m^2/s^3], da20/dt, da02/dt, da11/dt, da_cw/dt
        [1/s]) at ``phi``, Theta_T, Theta_R [m^2/s^2] > 0 and ``cumulants`` = (a20, a02, a11, a_cw)."""
        th_t = float(temperature("theta_t", theta_t))
        th_r = float(self._theta_r_or_default(th_t, theta_r))
        phi = float(self.check_phi(phi))
        return self._cumulant_rates_unchecked(phi, th_t, th_r, _cumulants(cumulants))

    def _cumulant_rates_unchecked(self, phi, th_t, th_r, a):
        nu = self._nu(phi, th_t)
        lt, _, da20, da02, da11, dacw, r_rot = self.scaled_rates(th_t, th_r, a)
        return nu * lt * th_t, nu * r_rot * th_t, nu * da20, nu * da02, nu * da11, nu * dacw

    def rates(self, phi, theta_t, theta_r=None, cumulants=(0.0, 0.0, 0.0, 0.0)):
        """(dTheta_T/dt, dTheta_R/dt) [m^2/s^3] with the given cumulants (scalars; default 0:
        Model II's rates exactly)."""
        a = _cumulants(cumulants)
        if not np.any(a):
            return super().rates(phi, theta_t, theta_r)
        return self.cumulant_rates(phi, theta_t, theta_r, a)[:2]

    def rate_function(self, phi):
        raise ValueError("model-ii-sonine has cumulant state: use cumulant_rate_function")

    def cumulant_rate_function(self, phi):
        """:meth:`cumulant_rates` at a fixed, validated ``phi`` as a fast function
        (theta_t, theta_r, cumulants array) -> rates, for the ODE's inner loop (no input checks)."""
        phi = float(self.check_phi(phi))
        return lambda theta_t, theta_r, a: self._cumulant_rates_unchecked(phi, theta_t, theta_r, a)

    def cumulant_effective_restitution(self, phi, theta_t, theta_r, cumulants):
        """e_eff = sqrt(1 - X) along a curve, X = -dTheta_T/dt / ((2/N) c_n coef(phi) Theta_T^{3/2})
        from :meth:`cumulant_rates` (the restitution of the Haff law with the same instantaneous
        cooling rate); ``theta_t``, ``theta_r`` [m^2/s^2] arrays, ``cumulants`` (4, n). NaN where
        X > 1 (the corrected rate exceeds the totally inelastic one)."""
        coef = float(self.collision_coefficient(float(phi)))
        x = np.array([-self.cumulant_rates(phi, tt, tr, a)[0]
                      for tt, tr, a in zip(theta_t, theta_r, np.asarray(cumulants).T)])
        x /= (2.0 / self.particles.dim) * self.c_n * coef * np.asarray(theta_t) ** 1.5
        with np.errstate(invalid="ignore"):
            return np.sqrt(1.0 - x)

    # -- the homogeneous cooling state ---------------------------------------------------
    def hcs(self, theta_t=1.0, *, linear=False, orientation=True) -> HCS:
        """The homogeneous cooling state: lam and (a20, a02, a11, a_cw) with d lam/dt = 0 and
        d a/dt = 0 (constant e: any Theta_T; e(v): at ``theta_t`` [m^2/s^2], frozen).

        ``linear``: the first-Sonine solution of the literature (products of cumulants with the
        corrections dropped, as van Noije & Ernst and Santos et al. solve it); otherwise the
        fixed point of the evolved equations. ``orientation`` False: a_cw held at 0 (the
        literature's three cumulants a20, a02, a11; closures.kinetic.rough_sonine). Smooth
        grains: lam = 0 and only a20 (the rest nan); 2D: a_cw = 0.
        """
        from scipy.optimize import root

        th = float(temperature("theta_t", theta_t))
        q = self.particles.q
        if self.friction.is_smooth:
            def f1(v):
                return [self.hcs_residual(th, 1.0, np.array([v[0], 0.0, 0.0, 0.0]), linear)[1]]
            sol = root(f1, [0.0], method="hybr", tol=1e-13)
            return HCS(0.0, 0.0, float(sol.x[0]), math.nan, math.nan, math.nan)
        n = 5 if (self.particles.dim == 3 and orientation) else 4

        def f(v):
            a = np.zeros(4)
            a[:n - 1] = v[1:]
            return self.hcs_residual(th, v[0], a, linear)[:n]
        sol = root(f, [self.asymptotic_lam()] + [0.0] * (n - 1), method="hybr", tol=1e-13)
        if not sol.success:
            raise ComputationError(f"the Sonine HCS was not found: {sol.message}")
        v = list(map(float, sol.x)) + [0.0] * (5 - n)
        return HCS(q * v[0], *v)

    def hcs_residual(self, th, lam, a, linear):
        """(d lam/dt, da/dt) / nu at Theta_T = th [m^2/s^2], lam and the cumulants ``a`` (not checked):
        the HCS conditions, zero at the homogeneous cooling state (closures.sonine_qs slaves the
        cumulants to lam by the da/dt part)."""
        q = self.particles.q
        lt, lr, da20, da02, da11, dacw, _ = self.scaled_rates(th, q * max(float(lam), 1e-12) * th, a, linear)
        return [lr - lt, da20, da02, da11, dacw]
