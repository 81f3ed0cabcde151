r"""Model II with quasi-stationary Sonine cumulants: a Maxwellian-state model for every level.

docs/sonine.md (section "The quasi-stationary model"). The cumulants a = (a20, a02, a11, a_cw)
of :class:`closures.sonine_model.ModelIISonine` relax in a few collisions; here they are slaved
to the state (Theta_T, Theta_R): at each lam = Theta_R/(q Theta_T) (and Theta_T/Va^2 for e(v),
frozen) a(lam) solves the cumulant equations' stationarity

    da20/dt = da02/dt = da11/dt = da_cw/dt = 0   at fixed lam (and Theta_T),

the same equations and Monte Carlo coefficients as ModelIISonine (closures.sonine_model; at the
HCS lam, where also dlam/dt = 0, a(lam) is ModelIISonine.hcs()'s cumulants). The state is
(Theta_T, Theta_R) only, with Model II's equations and corrected friction brackets

    B_T^qs = B_T - (c_n/c_t) (1/2) sum_{j>0} a_j(lam) E_1,j,
    B_R^qs = B_R - (c_n/c_t) (1/2) sum_{j>0} a_j(lam) E_2,j,

so that dTheta_T/dt = -(2/N) c_n ([1 - e^2]_M + (c_t/c_n) B_T^qs) coef Theta_T^{3/2} and
dTheta_R/dt = -(2/N_r) c_t B_R^qs coef Theta_T^{3/2} are Model II's rates plus the first-Sonine
correction of ModelIISonine at a(lam) (E_k,j: closures.kinetic.sonine.SonineTable; the a_cw
weight carries 1 + a11 as there). The corrected brackets are stored as the exact closure's
:class:`closures.kinetic.exact.ExactTable` (Chebyshev series in t = sqrt(1 + lam) at uniform
nodes in x = ln(Theta_T/Va^2)), so the compiled sink (closures.kernels), the homogeneous ODE and
this module's numpy interface evaluate the same code, and the Patankar spin step takes
G = -B_R^qs(lam = 0), L = (B_R^qs + G)/lam as for that table.

Tabulation: a(lam) is solved at ``n_qs`` Chebyshev nodes in t on [1, sqrt(1 + lam_max)] (for
e(v) at twice as many Chebyshev nodes in x as the SonineTable's, plus its hot and cold constant-e
tables), each by relaxing the cumulant equations from a = 0 (the Maxwellian: the attracting root that a gas reaches from it)
and polishing the root; the corrections are interpolated in t (and x). Model II's brackets are
fitted with ``n_t`` terms in t. Constant e: one x node set covering every finite Theta_T; e(v):
X_GRID in x (beyond it, and for lam > lam_max, the brackets are Model II's, the correction
dropped). Smooth grains: only a20 (lam plays no part). Units: temperatures m^2/s^2.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.polynomial import chebyshev as _cheb

from ._roots import positive_root
from ._validate import temperature
from .errors import ComputationError
from .kinetic.exact import (DEFAULT_CLOSURE, TABLE_MODEL_II, ExactTable, cap_restitution,
                            table_on_arrays)
from .models import REGISTRY, ModelII
from .sonine_model import ModelIISonine

#: x = ln(Theta_T/Va^2) range and node count of an e(v) table (beyond: Model II's brackets)
X_GRID = (-50.0, 50.0, 4097)
#: x range of a constant e's table: every positive finite Theta_T (ln in [-745, 710])
_X_ALL = (-800.0, 800.0)

_QS_TABLES: dict = {}
#: the exponent of the smooth clamp of lam to the first-Sonine window (QuasiStationaryTable.effective_lam)
_P = 16.0


def _nodes(n):
    return np.cos(math.pi * (np.arange(n) + 0.5) / n)


class QuasiStationaryTable:
    """The corrected brackets B^qs(Theta_T, lam) of one collision model (module docstring).

    ``cumulant_model``: the :class:`ModelIISonine` whose equations and table are slaved;
    ``n_qs`` nodes in t for a(lam), ``n_t`` Chebyshev terms in t of the stored brackets.
    Built on construction (the Monte Carlo table, if not yet sampled, and the root solves).
    """

    def __init__(self, cumulant_model: ModelIISonine, *, n_qs=48, n_t=48, x_factor=2):
        for name, v, low in (("n_qs", n_qs, 4), ("n_t", n_t, 4), ("x_factor", x_factor, 1)):
            if not isinstance(v, (int, np.integer)) or v < low:
                raise ValueError(f"{name} must be an integer >= {low}, got {v!r}")
        if n_t < n_qs:
            raise ValueError(f"n_t ({n_t}) must be >= n_qs ({n_qs}): the correction's series is stored in n_t terms")
        m = self.model = cumulant_model
        p, r = m.particles, m.restitution
        self.sonine = m.table
        self.lam_max = self.sonine.lam_max
        self.t_max = math.sqrt(1.0 + self.lam_max)
        self._n_unknown = 1 if m.friction.is_smooth else (4 if p.dim == 3 else 3)
        self._t_qs = 0.5 * (1.0 + self.t_max) + 0.5 * (self.t_max - 1.0) * _nodes(n_qs)
        self._t_mii = 0.5 * (1.0 + self.t_max) + 0.5 * (self.t_max - 1.0) * _nodes(n_t)
        self.n_qs, self.n_t, self.x_factor = int(n_qs), int(n_t), int(x_factor)
        self._windows = {}
        if r.is_constant:
            lo, hi = _X_ALL
            x_grid = np.linspace(lo, hi, 4)
            ln_va2 = 0.0
            corr = np.repeat(self._correction_series(1.0)[None], 4, axis=0)
        else:
            lo, hi, n = X_GRID
            x_grid = np.linspace(lo, hi, n)
            ln_va2 = 2.0 * math.log(float(r.velocity_scale))
            corr = self._correction_on_grid(x_grid, ln_va2)
        th = np.exp(x_grid + ln_va2) if not r.is_constant else np.ones(x_grid.size)
        lam_mii = self._t_mii ** 2 - 1.0
        b_t, b_r = m.brackets_at(np.repeat(th, n_t), np.tile(lam_mii, th.size))
        vt = np.linalg.inv(_cheb.chebvander(_nodes(n_t), n_t - 1))
        coef_t = np.reshape(b_t, (th.size, n_t)) @ vt.T + corr[..., 0]
        coef_r = np.reshape(b_r, (th.size, n_t)) @ vt.T + corr[..., 1]
        hot = m.friction.kernel_params(r.e_ref if m.closure == "paper" else r.e_high, p.q)
        cold = m.friction.kernel_params(r.e_ref if m.closure == "paper" else r.e_low, p.q)
        z = np.zeros(0)
        self.kernel_record = ExactTable(
            TABLE_MODEL_II, float(lo), float(hi), int(x_grid.size), int(n_t), self.t_max, self.lam_max,
            ln_va2, p.dim, p.q, hot[0], hot[1], cold[1], 0.0, 0.0, 0.0, 0.0,
            cap_restitution(r, m.closure), np.ascontiguousarray(coef_t), np.ascontiguousarray(coef_r),
            z, z, m.friction.kernel_args(), r.kernel_args())

    # -- the slaved cumulants ----------------------------------------------------------
    def _f(self, theta_t, lam, v):
        """da/dt / nu of ModelIISonine at fixed (Theta_T, lam) for the unknowns v."""
        a = np.zeros(4)
        a[:v.size] = v
        r = self.model.hcs_residual(theta_t, lam, a, False)
        return np.asarray(r[1:1 + v.size])

    def _solve(self, theta_t, lam, guess=None):
        """The unknowns of da/dt = 0 at fixed (Theta_T, lam): from ``guess`` (continuation), or
        relaxed from a = 0 (the Maxwellian) when there is none or it fails, then polished."""
        from scipy.integrate import solve_ivp
        from scipy.optimize import root

        def f(v):
            return self._f(theta_t, lam, v)
        if guess is not None:
            r = root(f, guess, method="hybr", tol=1e-13)
            if r.success and np.max(np.abs(f(r.x))) < 1e-10:
                return r.x
        # relax: the slowest cumulant rate is ~ 0.5 nu; tau = 200 / nu is ample
        sol = solve_ivp(lambda _t, v: f(v), (0.0, 200.0), np.zeros(self._n_unknown), method="BDF",
                        rtol=1e-8, atol=1e-10)
        start = sol.y[:, -1] if sol.success else np.zeros(self._n_unknown)
        for method in ("hybr", "lm"):
            r = root(f, start, method=method, tol=1e-13)
            if np.max(np.abs(f(r.x))) < 1e-10:
                return r.x
        raise ComputationError(f"the quasi-stationary Sonine cumulants at lam = {lam:.4g}, "
                               f"Theta_T = {theta_t:.4g} m^2/s^2 were not found: {r.message}")

    def window(self, theta_t) -> tuple:
        """(lam_lo, lam_hi): the lam range around lam = 1 in which the slaved |a02| <= 4/(N_r + 2)
        (beyond it 1 + a02 S2_Nr(y) turns negative at y = (N_r + 2)/2: the first-Sonine spin
        distribution is no distribution; a02 grows like 1/lam as lam -> 0, and at large lam the
        roots may leave the branch that starts from the Maxwellian). Found by continuation in
        steps of 10 % in lam and Brent's method; lam_hi = inf when the bound is not met below
        lam_max; (0, inf) for smooth grains. Cached per Theta_T [m^2/s^2]."""
        th = float(theta_t)
        if self._n_unknown == 1:
            return 0.0, math.inf
        if th in self._windows:
            return self._windows[th]
        from scipy.optimize import brentq

        cap = 4.0 / (self.model.particles.n_rot + 2.0)
        v1 = self._solve(th, 1.0)
        if abs(v1[1]) > cap:
            raise ComputationError(f"the quasi-stationary a02 = {v1[1]:.3g} at lam = 1, Theta_T = {th:.4g} "
                                   f"m^2/s^2 is beyond the first-Sonine range |a02| <= {cap:.3g}")
        bounds = []
        for step in (1.0 / 1.1, 1.1):
            lam, v = 1.0, v1
            while True:
                lam_n = lam * step
                if lam_n > self.lam_max:
                    bounds.append(math.inf)
                    break
                v_n = self._solve(th, lam_n, v)
                if abs(v_n[1]) > cap:
                    guess = v
                    bounds.append(brentq(lambda x: abs(self._solve(th, x, guess)[1]) - cap,
                                         min(lam, lam_n), max(lam, lam_n), xtol=1e-12, rtol=1e-12))
                    break
                lam, v = lam_n, v_n
        self._windows[th] = tuple(bounds)
        return self._windows[th]

    def effective_lam(self, theta_t, lam):
        """The lam at which the cumulants are slaved: lam clamped smoothly to :meth:`window`,
        ((lam^p + lam_lo^p)^(-1) + lam_hi^-p)^(-1/p) with p = 16 (lam itself to 1e-8 relative
        where lam_lo < lam/3 and lam < lam_hi/3)."""
        lo, hi = self.window(theta_t)
        x = (np.asarray(lam, float) ** _P + lo ** _P) ** (1.0 / _P)
        return x if hi == math.inf else (x ** -_P + hi ** -_P) ** (-1.0 / _P)

    def cumulants(self, theta_t, lam) -> np.ndarray:
        """a(lam) = (a20, a02, a11, a_cw) with da/dt = 0 at fixed Theta_T [m^2/s^2] and
        :meth:`effective_lam` (solved directly, not interpolated). Smooth grains: (a20, 0, 0, 0);
        2D: a_cw = 0. ComputationError when no root is found."""
        th = float(theta_t)
        out = np.zeros(4)
        out[:self._n_unknown] = self._solve(th, float(self.effective_lam(th, float(lam))))
        return out

    def _corrections(self, theta_t, lam, a):
        """(dB_T, dB_R) = B^qs - B at (Theta_T, lam) with cumulants ``a``."""
        m = self.model
        tr = m.particles.q * max(lam, 1e-12) * theta_t  # the rates are continuous at lam = 0
        s1 = m.scaled_rates(theta_t, tr, a)
        s0 = m.scaled_rates(theta_t, tr, np.zeros(4))
        k = m.c_n / m.c_t
        return (-k * 0.5 * m.particles.dim * (s1[0] - s0[0]),
                -k * 0.5 * m.particles.n_rot * (s1[6] - s0[6]))

    def correction(self, theta_t, lam):
        """(dB_T, dB_R) at one (Theta_T [m^2/s^2], lam), solved directly (the table interpolates it)."""
        return self._corrections(float(theta_t), float(lam), self.cumulants(theta_t, lam))

    def _correction_series(self, theta_t):
        """The corrections' Chebyshev coefficients in t (n_t, 2), zero beyond order n_qs."""
        lams = self._t_qs ** 2 - 1.0
        lam_eff = self.effective_lam(theta_t, lams)
        vals = np.empty((lams.size, 2))
        v = None
        for i in np.argsort(-lams):  # from large lam down: continuation
            v = self._solve(theta_t, lam_eff[i], v)
            a = np.zeros(4)
            a[:v.size] = v
            vals[i] = self._corrections(theta_t, lams[i], a)
        out = np.zeros((self.n_t, 2))
        out[:self.n_qs] = np.linalg.solve(_cheb.chebvander(_nodes(self.n_qs), self.n_qs - 1), vals)
        return out

    def _correction_on_grid(self, x_grid, ln_va2):
        """(n_grid, n_t, 2) correction coefficients in t at the uniform x nodes: inside the
        SonineTable's x range the Chebyshev interpolant through ``x_factor`` times its number of x
        nodes (a(lam) depends nonlinearly on its coefficients), its hot or cold table's constant e
        outside."""
        tab = self.sonine
        lo, hi = tab.x_range
        n = self.x_factor * tab.n_x
        xn = 0.5 * (lo + hi) + 0.5 * (hi - lo) * _nodes(n)
        node_series = np.stack([self._correction_series(math.exp(x + ln_va2)) for x in xn])
        coef_x = np.einsum("ax,x...->a...", np.linalg.inv(_cheb.chebvander(_nodes(n), n - 1)), node_series)
        # the SonineTable's hot and cold constant-e tables: far outside its x range
        hot = self._correction_series(math.exp(hi + 30.0 + ln_va2))
        cold = self._correction_series(math.exp(lo - 30.0 + ln_va2))
        out = np.empty((x_grid.size, self.n_t, 2))
        inside = (x_grid >= lo) & (x_grid <= hi)
        xm = (2.0 * x_grid[inside] - (lo + hi)) / (hi - lo)
        out[inside] = np.einsum("pa,a...->p...", _cheb.chebvander(xm, n - 1), coef_x)
        out[x_grid > hi] = hot
        out[x_grid < lo] = cold
        return out

    # -- evaluation ---------------------------------------------------------------------
    def brackets(self, theta_t, lam):
        """(B_T^qs, B_R^qs) at Theta_T [m^2/s^2] and lam (broadcast arrays; the compiled table)."""
        return table_on_arrays(theta_t, lam, self.kernel_record)

    def kernel_table(self, model_ii: bool) -> ExactTable:
        if not model_ii:
            raise ValueError("the quasi-stationary Sonine table is Model II's (lam is a state)")
        return self.kernel_record

    def lam_gamma_r_zero(self, theta_t):
        """lam with B_R^qs(Theta_T, lam) = 0 (Gamma_R = 0 of the corrected rates) per Theta_T."""
        th = np.asarray(theta_t, dtype=float)

        def one(t):
            if self.model.friction.is_smooth:
                return 0.0
            return positive_root(lambda lam: float(self.brackets(t, lam)[1]), "Gamma_R^qs(lam) = 0",
                                 limit=self.lam_max)
        out = np.vectorize(one, otypes=[float])(th)
        return float(out) if out.ndim == 0 else out


@REGISTRY.register("model-ii-sonine-qs")
class ModelIISonineQS(ModelII):
    """Model II with the Sonine cumulants slaved to lam (quasi-stationary; module docstring).

    The state is Model II's (Theta_T, Theta_R): it runs at every level that runs Model II. The
    arguments are :class:`closures.sonine_model.ModelIISonine`'s (``closure``, the Monte Carlo
    table's ``n_samples``, ``seed``, ``lam_max``, ``n_lam``, ``x_range``, ``n_x``, ``table``)
    and ``n_qs`` (nodes in t of the slaved cumulants). The tables are built on first use (a few
    seconds; e(v) about 16 times as many nodes) and shared by every model of the same collision
    model and settings. ``cumulant_model`` is the ModelIISonine whose cumulants are slaved.
    """

    name = "Model II + quasi-stationary Sonine"
    #: its tables are sampled per collision model (the fit does not enumerate it: continuum.fit)
    samples_a_table = True

    def __init__(self, particles, restitution, friction=None, *, closure=DEFAULT_CLOSURE, radial=None,
                 n_qs=48, **table_settings):
        self.cumulant_model = ModelIISonine(particles, restitution, friction, closure=closure, radial=radial,
                                            **table_settings)
        super().__init__(particles, restitution, friction, closure=closure, radial=radial)
        if not isinstance(n_qs, (int, np.integer)) or not 4 <= n_qs <= 64:
            raise ValueError(f"n_qs must be an integer in [4, 64], got {n_qs!r}")
        self._n_qs = int(n_qs)

    # ModelII's methods read the brackets through self._exact: here the quasi-stationary table
    @property
    def _exact(self):
        m = self.cumulant_model
        key = (self.particles.dim, self.particles.q, self.restitution, self.friction, self.closure,
               tuple(sorted(m._table_args.items())), id(m._given_table), self._n_qs)
        if key not in _QS_TABLES:
            _QS_TABLES[key] = QuasiStationaryTable(m, n_qs=self._n_qs, n_t=max(24, self._n_qs))
        return _QS_TABLES[key]

    @_exact.setter
    def _exact(self, value):  # ModelII's own closure (set by its constructor) is the cumulant model's
        pass

    @property
    def qs_table(self) -> QuasiStationaryTable:
        """The :class:`QuasiStationaryTable` of this collision model (built on first use)."""
        return self._exact

    def lam_gamma_r_zero(self, theta_t=None):
        """lam with the corrected Gamma_R = 0 at Theta_T [m^2/s^2] (default: 1, for a constant e)."""
        if theta_t is None:
            if not self.restitution.is_constant:
                raise ValueError("theta_t (m^2/s^2, > 0) is required: with e(v) lam depends on Theta_T")
            theta_t = 1.0
        return self._exact.lam_gamma_r_zero(temperature("theta_t", theta_t))

    def asymptotic_lam(self) -> float:
        """The lam of this model's homogeneous cooling state (d lam/dt = 0 with the corrected
        rates; e(v): in the hot limit, as ModelII.asymptotic_lam)."""
        th = 1.0 if self.restitution.is_constant else float(self.restitution.velocity_scale) ** 2 * math.exp(40.0)
        return self.hcs_lam(th)

    def hcs_lam(self, theta_t=1.0) -> float:
        """lam with d lam/dt = 0 at Theta_T [m^2/s^2] (frozen for e(v)); 0 for smooth grains."""
        if self.friction.is_smooth:
            return 0.0
        th = float(temperature("theta_t", theta_t))
        p = self.particles

        def f(lam):
            b_t, b_r = self._exact.brackets(th, lam)
            fn = float(self._normal(np.asarray(th)))
            return float((2.0 / p.n_rot) * self.c_t * b_r - p.q * lam * (2.0 / p.dim) * (self.c_n * fn + self.c_t * b_t))
        return positive_root(f, "d lam/dt = 0 of the quasi-stationary model", limit=self._exact.lam_max)

    def cumulants(self, theta_t, theta_r) -> np.ndarray:
        """The slaved (a20, a02, a11, a_cw) at one state [m^2/s^2] (solved directly)."""
        th = float(temperature("theta_t", theta_t))
        tr = float(temperature("theta_r", theta_r))
        return self._exact.cumulants(th, tr / (self.particles.q * th))
