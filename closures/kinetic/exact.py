r"""Exact Maxwellian closures with the per-collision e(v) in theta_c and beta_f.

The paper (Sec. II) evaluates the critical angle theta_c and the sliding restitution beta_f
with e0 even when e depends on the impact speed; this module evaluates the collision
integrals Gamma_T, Gamma_R of a Maxwellian state (Eq. 13 with |c12.k|, Eq. 15) with the
per-collision e(v) of Eq. (1) everywhere, by deterministic quadrature (no sampling).

Derivation (units m = d = Theta_T = 1; docs/design.md section 3 conventions)
-------------------------------------------------------------------------
As in :mod:`closures.kinetic.montecarlo`, weighting pairs by their collision rate,
Gamma/K = C_N E_rate[dE] with C_3 = 12, C_2 = 4 and K of Eq. (21). Under that weight the
normal impact speed u = -c12.k has the Rayleigh density p(u) = (u/2) exp(-u^2/4), and the
tangential parts are independent of u:

    a = c12_t ~ N(0, 2),   b = (1/2) k x w12 ~ N(0, 2 lam)   per tangential component,

(w12 = w1 + w2 has variance 2 Theta_R/I = 8 lam per component, lam = Theta_R/(q Theta_T)),
so g_t = a + b ~ N(0, s2), s2 = 2 (1 + lam), in N - 1 = 2 (3D) or 1 (2D) dimensions.
From the corrected map Dc = -(1+e)/2 (c12.k) k - eta g_t, Dw = (2 eta/q) k x g_t,
with dE_T = m (Dc.c12 + Dc^2), dE_R = I (Dw.w12 + Dw^2) and (k x g_t).w12 = -2 g_t.b:

    dE_T = -(1 - e_n^2) u^2/4 + eta (eta |g_t|^2 - g_t.a),
    dE_R =                      eta (eta |g_t|^2 / q - g_t.b),

eta = min(eta0, kappa/|g_t|), kappa = mu (1 + e_t) u / 2, e_n = e(u) and e_t = e(u)
(closure="exact") or e_ref (closure="paper": e0 for Eq. 1). eta depends on g_t only through G = |g_t|, and for jointly
Gaussian a, b: E[a | g_t] = g_t/(1+lam), E[b | g_t] = lam g_t/(1+lam). Hence

    E[dE_T | u, G] = -(1-e_n^2) u^2/4 + G^2 eta (eta - 1/(1+lam)),
    E[dE_R | u, G] =                     G^2 eta (eta/q - lam/(1+lam)).

A collision sticks (eta = eta0) for G < G_c = kappa/eta0 (i.e. cot theta > cot theta_c)
and slides (eta = kappa/G, G^2 eta(..) = kappa^2 - kappa G (..)) otherwise, so the G
integral is analytic in terms of three moments of the law of G:
M2 = E[G^2; G < G_c], P = P(G > G_c), M1 = E[G; G > G_c], with y = G_c^2/(2 s2):

    3D (G Rayleigh):     P = e^{-y},     M1 = G_c e^{-y} + sqrt(pi s2/2) erfc(sqrt y),
                         M2 = 2 s2 (1 - (1 + y) e^{-y});
    2D (G half-normal):  P = erfc(sqrt y), M1 = sqrt(2 s2/pi) e^{-y},
                         M2 = s2 (erf(sqrt y) - 2 sqrt(y/pi) e^{-y}).

That leaves one smooth integral over u, done by composite Gauss-Legendre quadrature on
panels that resolve the speed scale va = Va/sqrt(Theta_T) of e(v) (closures._quadrature: geometric panels
from 1e-5 to 1, unit panels to u = 16 where exp(-u^2/4) < 1e-27). The brackets of
:mod:`closures.dissipation` are recovered as

    Gamma_T/K = -(c_n F_n + c_t B_T),  Gamma_R/K = -c_t B_R,  B = -(1/4) E_rate[dE_tangential],

(C_N/c_t = 1/4 in both dimensions). With constant e this reproduces Eqs. (19), (20),
(22), (23) to round-off; the normal part is the F_n of Eq. (A5) whatever e_t is. Any registered restitution law works: e(v) comes
from its compiled kernel (closures.restitution.restitution_e).

Tabulation (for the ODE and the field solver)
---------------------------------------------
The brackets depend on Theta_T only through va^2 = Va^2/Theta_T. :class:`ExactClosure`
fits them once on a Chebyshev tensor grid in x = ln(Theta_T/Va^2) in [-16, 16] and
t = sqrt(1 + lam) in [1, sqrt(1 + lam_max)] (sqrt(1 + lam) removes the branch point at
lam = -1 that limits a polynomial in lam), then resamples the series at 2049 uniform x nodes
(the t coefficients per node); an evaluation is a 4-point cubic in x and Clenshaw's sum in t
(error ~2e-11 of the bracket size, fourth order in the x spacing; tested). Outside x's range
e(v) is e0 (hot) or e0 (1 - A) (cold) to within e^{-16} for all relevant speeds, and the closed
forms with that constant e are used; beyond lam_max the quadrature is evaluated directly.
Model I's lam(Theta_T) (the root of the exact Gamma_R = 0) and its B_T are tabulated in x
alone. The evaluation is compiled (:func:`exact_brackets`, :func:`exact_model_i`; the table is an
:class:`ExactTable` record inside the model's kernel arguments), so the numpy interface here, the
homogeneous ODE and the field solver run the same code; so is the quadrature
(:func:`exact_point`), whose array version serves the numpy functions and the table fits. SI units: Theta in m^2/s^2, Va in m/s.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.polynomial import chebyshev as _cheb

from .._compile import kernel
from .._generic import generic
from .._quadrature import U as _U
from .._quadrature import W as _W
from .._roots import positive_root
from .._validate import temperature
from ..dissipation import brackets as _closed_brackets
from ..dissipation import closed_brackets
from ..friction import CoulombArgs, CoulombFriction
from ..particles import Particles
from ..restitution import RestitutionLaw, restitution_e

__all__ = ["gamma_exact", "brackets_exact", "ExactClosure", "ExactTable", "CLOSURES",
           "check_closure", "exact_point", "exact_brackets", "exact_model_i", "table_on_arrays"]

#: The two closures of the friction brackets with a velocity-dependent e (Sec. II): the paper's
#: (e_ref, i.e. e0, in theta_c and beta_f) and the exact one (the per-collision e(v) there too).
CLOSURES = ("paper", "exact")
#: The default everywhere in the package (models, quadratures, Monte Carlo, DSMC).
DEFAULT_CLOSURE = "paper"

TABLE_NONE, TABLE_MODEL_I, TABLE_MODEL_II = 0, 1, 2


def check_closure(closure) -> str:
    if not isinstance(closure, str) or closure not in CLOSURES:
        raise ValueError(f"closure must be one of {CLOSURES}, got {closure!r}")
    return closure


# -- the quadrature at one point (compiled; the numpy functions run it over arrays) --------
@kernel
def exact_point(theta_t, lam, e_cap, dim, q, fric, rest):
    """(F_n, B_T, B_R) of a Maxwellian state at Theta_T [m^2/s^2] and lam (module docstring).

    ``e_cap``: the e of the sliding cap mu (1 + e) cot(theta)/2, or a negative number for the
    per-collision e(v) there (closure "exact"); ``fric`` a CoulombArgs record (mu may be inf),
    ``rest`` the restitution law's record. Dimensionless results.
    """
    eta0 = 0.5 * (1.0 + fric.beta0) * q / (1.0 + q)
    mu = fric.mu
    sq = math.sqrt(theta_t)
    s2 = 2.0 * (1.0 + lam)
    il = 1.0 / (1.0 + lam)
    f_n = 0.0
    b_t = 0.0
    b_r = 0.0
    tangential = eta0 != 0.0 and mu != 0.0
    for k in range(_U.size):
        u = _U[k]
        w = _W[k]
        e = restitution_e(u * sq, rest)
        f_n += w * (1.0 - e * e) * u * u
        if not tangential:
            continue
        if mu == math.inf:
            m2 = (dim - 1.0) * s2
            sl_t = 0.0
            sl_r = 0.0
        else:
            e_t = e if e_cap < 0.0 else e_cap
            kap = 0.5 * mu * (1.0 + e_t) * u
            gc = kap / eta0
            y = gc * gc / (2.0 * s2)
            ey = math.exp(-y)
            ry = math.sqrt(y)
            if dim == 3:
                p = ey
                m1 = gc * ey + math.sqrt(0.5 * math.pi * s2) * math.erfc(ry)
                m2 = 2.0 * s2 * (-math.expm1(-y) - y * ey)
            else:
                p = math.erfc(ry)
                m1 = math.sqrt(2.0 * s2 / math.pi) * ey
                m2 = s2 * (math.erf(ry) - 2.0 * ry * ey / math.sqrt(math.pi))
            sl_t = kap * kap * p - kap * m1 * il
            sl_r = kap * kap * p / q - kap * lam * m1 * il
        b_t -= 0.25 * w * (eta0 * (eta0 - il) * m2 + sl_t)
        b_r -= 0.25 * w * (eta0 * (eta0 / q - lam * il) * m2 + sl_r)
    return 0.25 * f_n, b_t, b_r


@kernel
def _points_on_arrays(theta_t, lam, e_cap, dim, q, fric, rest, out_f, out_t, out_r):
    for i in range(theta_t.size):
        out_f[i], out_t[i], out_r[i] = exact_point(theta_t[i], lam[i], e_cap, dim, q, fric, rest)


def _check_inputs(particles, restitution, friction, lam, theta_t):
    if not isinstance(particles, Particles):
        raise TypeError("particles must be a closures.Particles")
    if not isinstance(restitution, RestitutionLaw):
        raise TypeError("restitution must be a closures restitution law (closures.restitution)")
    if not isinstance(friction, CoulombFriction):
        raise TypeError("friction must be a closures.CoulombFriction")
    lam = np.asarray(lam, dtype=float)
    if not np.all(np.isfinite(lam)) or np.any(lam < 0):
        raise ValueError("lam = Theta_R/(q Theta_T) must be finite and >= 0")
    if restitution.is_constant:
        th = np.ones(()) if theta_t is None else temperature("theta_t", theta_t)
    else:
        th = np.asarray(theta_t, dtype=float) if theta_t is not None else None
        if th is None or not np.all(np.isfinite(th)) or np.any(th <= 0):
            raise ValueError(f"theta_t must be > 0 (m^2/s^2) with a velocity-dependent e, got {theta_t!r}")
    return lam, th


def brackets_exact(particles, restitution, friction, *, lam, theta_t=None, closure=DEFAULT_CLOSURE):
    """(F_n, B_T, B_R) by quadrature: Gamma_T/K = -(c_n F_n + c_t B_T), Gamma_R/K = -c_t B_R.

    ``particles`` (dim and q enter), any restitution law, ``friction`` (mu = inf allowed), at
    lam >= 0 and, for a velocity-dependent e, ``theta_t`` [m^2/s^2] (arrays broadcast).
    ``closure="exact"`` puts the per-collision e(v) in theta_c and beta_f; ``"paper"`` the law's
    e_ref there (e0: the paper's Eqs. 26, 27). Dimensionless results of the broadcast shape.
    """
    check_closure(closure)
    lam, th = _check_inputs(particles, restitution, friction, lam, theta_t)
    th, lam = np.broadcast_arrays(th, lam)
    shape = th.shape
    th_f, lam_f = np.ascontiguousarray(th, float).ravel(), np.ascontiguousarray(lam, float).ravel()
    out = [np.empty(th_f.size) for _ in range(3)]
    _points_on_arrays(th_f, lam_f, cap_restitution(restitution, closure), particles.dim,
                      particles.q, friction.kernel_args(), restitution.kernel_args(), *out)
    out = [o.reshape(shape) for o in out]
    return tuple(float(o) for o in out) if len(shape) == 0 else tuple(out)


def cap_restitution(restitution, closure) -> float:
    """The ``e_cap`` of :func:`exact_point`: the law's e_ref (closure "paper", or any constant e)
    or -1 (closure "exact": the per-collision e(v) in theta_c and beta_f)."""
    return -1.0 if (check_closure(closure) == "exact" and not restitution.is_constant) else float(restitution.e_ref)


def gamma_exact(particles, restitution, friction, *, lam, theta_t=None, closure=DEFAULT_CLOSURE):
    """(Gamma_T/K, Gamma_R/K) of a Maxwellian state by quadrature (Eqs. 13, 15, 21).

    The deterministic counterpart of :func:`closures.kinetic.montecarlo.gamma_mc` (same arguments).
    """
    f_n, b_t, b_r = brackets_exact(particles, restitution, friction, lam=lam, theta_t=theta_t,
                                   closure=closure)
    c_n, c_t = (12.0, 48.0) if particles.dim == 3 else (4.0, 16.0)
    return -(c_n * np.asarray(f_n) + c_t * np.asarray(b_t)), -c_t * np.asarray(b_r)


# -- tables -------------------------------------------------------------------------------
class ExactTable(NamedTuple):
    """The exact closure's tables as kernel arguments (:class:`ExactClosure`).

    ``kind``: TABLE_NONE (no table: the paper's closure), TABLE_MODEL_I or TABLE_MODEL_II.
    x = ln(Theta_T/Va^2) in [x_lo, x_hi] at ``n_x`` uniform nodes; Model II: per node the ``n_t``
    Chebyshev coefficients in t = sqrt(1 + lam) on [1, t_max] of B_T (``coef_t``) and B_R
    (``coef_r``); Model I: B_T(x) (``bt``) and lam(x) (``lam``). Outside [x_lo, x_hi] the closed
    forms with the law's low/high-speed e (cot_cold, cot_hot; Model I: bt_/lam_ cold and hot).
    For lam > lam_max the quadrature :func:`exact_point` with ``e_cap``, ``fric`` and ``rest``.
    """

    kind: int
    x_lo: float
    x_hi: float
    n_x: int
    n_t: int
    t_max: float
    lam_max: float
    ln_va2: float
    dim: int
    q: float
    eta0: float
    cot_hot: float
    cot_cold: float
    bt_hot: float
    bt_cold: float
    lam_hot: float
    lam_cold: float
    e_cap: float
    coef_t: np.ndarray
    coef_r: np.ndarray
    bt: np.ndarray
    lam: np.ndarray
    fric: CoulombArgs
    rest: tuple


class NoTable(NamedTuple):
    """The place of an :class:`ExactTable` in the kernel record of the paper's closure (no arrays:
    a record that holds arrays costs reference counting on every access in a cell loop)."""

    kind: int


def no_table(particles=None, restitution=None, friction=None) -> NoTable:
    """The kernel record's table for the paper's closure (kind TABLE_NONE)."""
    return NoTable(TABLE_NONE)


@kernel(inline="always")
def _cubic(s, n):
    """First node i and Lagrange weights of the 4-point cubic through nodes i..i+3 at
    fractional node index s (clamped so the stencil stays inside 0..n-1)."""
    i = min(max(int(math.floor(s)) - 1, 0), n - 4)
    r = s - i
    return (i, -(r - 1.0) * (r - 2.0) * (r - 3.0) / 6.0, 0.5 * r * (r - 2.0) * (r - 3.0),
            -0.5 * r * (r - 1.0) * (r - 3.0), r * (r - 1.0) * (r - 2.0) / 6.0)


@kernel
def exact_brackets(theta_t, lam, tab):
    """(B_T, B_R) of Model II's exact closure at Theta_T [m^2/s^2] > 0 and lam >= 0.

    Inside the table: cubic interpolation in x between uniform nodes of the Chebyshev series in
    t = sqrt(1 + lam) (Clenshaw); hotter or colder than the table, the closed forms with the
    law's high- or low-speed e; lam > lam_max: the quadrature :func:`exact_point`.
    """
    x = math.log(theta_t) - tab.ln_va2 if theta_t > 0.0 else -math.inf
    if x > tab.x_hi or x < tab.x_lo:
        cot = tab.cot_hot if x > tab.x_hi else tab.cot_cold
        return closed_brackets(tab.dim, tab.eta0, cot, lam, tab.q)
    if lam > tab.lam_max:
        _, b_t, b_r = exact_point(theta_t, lam, tab.e_cap, tab.dim, tab.q, tab.fric, tab.rest)
        return b_t, b_r
    nx, nt = tab.n_x, tab.n_t
    i, w0, w1, w2, w3 = _cubic((x - tab.x_lo) * (nx - 1) / (tab.x_hi - tab.x_lo), nx)
    tm = (2.0 * math.sqrt(1.0 + lam) - (1.0 + tab.t_max)) / (tab.t_max - 1.0)
    ct, cr = tab.coef_t, tab.coef_r
    bt1 = bt2 = br1 = br2 = 0.0
    for k in range(nt - 1, 0, -1):
        ct0 = w0 * ct[i, k] + w1 * ct[i + 1, k] + w2 * ct[i + 2, k] + w3 * ct[i + 3, k]
        cr0 = w0 * cr[i, k] + w1 * cr[i + 1, k] + w2 * cr[i + 2, k] + w3 * cr[i + 3, k]
        bt1, bt2 = ct0 + 2.0 * tm * bt1 - bt2, bt1
        br1, br2 = cr0 + 2.0 * tm * br1 - br2, br1
    c0t = w0 * ct[i, 0] + w1 * ct[i + 1, 0] + w2 * ct[i + 2, 0] + w3 * ct[i + 3, 0]
    c0r = w0 * cr[i, 0] + w1 * cr[i + 1, 0] + w2 * cr[i + 2, 0] + w3 * cr[i + 3, 0]
    return c0t + tm * bt1 - bt2, c0r + tm * br1 - br2


@kernel
def exact_model_i(theta_t, tab, which):
    """Model I's exact-closure B_T (which = 0) or lam (which = 1) at Theta_T [m^2/s^2]: cubic
    interpolation between uniform x nodes; the constant-e limits outside the table."""
    x = math.log(theta_t) - tab.ln_va2 if theta_t > 0.0 else -math.inf
    if x > tab.x_hi:
        return tab.bt_hot if which == 0 else tab.lam_hot
    if x < tab.x_lo:
        return tab.bt_cold if which == 0 else tab.lam_cold
    i, w0, w1, w2, w3 = _cubic((x - tab.x_lo) * (tab.n_x - 1) / (tab.x_hi - tab.x_lo), tab.n_x)
    v = tab.bt if which == 0 else tab.lam
    return w0 * v[i] + w1 * v[i + 1] + w2 * v[i + 2] + w3 * v[i + 3]


@kernel
def _brackets_on_arrays(theta_t, lam, tab, out_t, out_r):
    for i in range(theta_t.size):
        out_t[i], out_r[i] = exact_brackets(theta_t[i], lam[i], tab)


@kernel
def _model_i_on_arrays(theta_t, tab, which, out):
    for i in range(theta_t.size):
        out[i] = exact_model_i(theta_t[i], tab, which)


def table_on_arrays(theta_t, lam, tab):
    """(B_T, B_R) of a Model II :class:`ExactTable` at Theta_T [m^2/s^2] > 0 and lam >= 0
    (broadcast arrays, or floats for scalars): :func:`exact_brackets` elementwise."""
    th, lam = np.broadcast_arrays(np.asarray(theta_t, dtype=float), np.asarray(lam, dtype=float))
    b_t, b_r = np.empty(th.shape), np.empty(th.shape)
    _brackets_on_arrays(np.ascontiguousarray(th).ravel(), np.ascontiguousarray(lam).ravel(),
                        tab, b_t.reshape(-1), b_r.reshape(-1))
    if b_t.ndim == 0:
        return float(b_t), float(b_r)
    return b_t, b_r


def _chebvals(xm, n):
    """T_0..T_{n-1} at points xm in [-1, 1] (rows: points)."""
    return np.cos(np.arange(n) * np.arccos(np.clip(np.asarray(xm, dtype=float), -1.0, 1.0))[..., None])


def _cheb_nodes(n):
    return np.cos(math.pi * (np.arange(n) + 0.5) / n)


class ExactClosure:
    """Tabulated exact brackets B_T(Theta_T, lam), B_R(Theta_T, lam) for one particle model.

    ``particles`` (dim, q), ``restitution`` (any law; for a constant e the exact closure is the
    closed form and no table is built) and ``friction`` (CoulombFriction). Tables are built
    lazily on first use: the 2D table for Model II (:meth:`brackets`, :meth:`kernel_table`), the
    1D Model I table (:meth:`lam_gamma_r_zero`, :meth:`model_i_bracket_t`).
    ``n_x`` x ``n_t`` Chebyshev nodes in x = ln(Theta_T/v_s^2) in ``x_range`` (v_s the law's
    velocity scale) and t = sqrt(1 + lam) in [1, sqrt(1 + lam_max)] fit the quadrature (module
    docstring); the series is then resampled at ``n_grid`` uniform x nodes (Model II: the n_t
    Chebyshev coefficients in t per node; Model I: the values), and evaluated by cubic
    interpolation in x (Clenshaw's recurrence in t) by :func:`exact_brackets` and
    :func:`exact_model_i`, the same code in the numpy interface here and in the solvers. A global
    series in x needs all ~120 terms for 1e-10 (e(v) switches over within a few units of x), so
    the local cubic costs 4 n_t instead of n_x n_t operations per evaluation.
    """

    def __init__(self, particles, restitution, friction, *, lam_max=24.0,
                 x_range=(-16.0, 16.0), n_x=120, n_t=24, n_grid=2049):
        _check_inputs(particles, restitution, friction, 0.0, 1.0)  # the types
        self.particles = particles
        self.dim, self.q = particles.dim, particles.q
        self.friction = friction
        self.mu, self.beta0 = friction.mu, friction.beta0
        self.restitution = restitution
        lam_max = float(lam_max)
        if not (math.isfinite(lam_max) and lam_max > 0):
            raise ValueError(f"lam_max must be finite and > 0, got {lam_max!r}")
        lo, hi = map(float, x_range)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ValueError(f"x_range must be finite (lo, hi) with lo < hi, got {x_range!r}")
        for name, n in (("n_x", n_x), ("n_t", n_t), ("n_grid", n_grid)):
            if int(n) != n or n < 4:
                raise ValueError(f"{name} must be an integer >= 4, got {n!r}")
        self.lam_max, self.x_range, self.n_x, self.n_t = lam_max, (lo, hi), int(n_x), int(n_t)
        self.n_grid = int(n_grid)
        self.t_max = math.sqrt(1.0 + lam_max)
        self.eta0 = 0.0 if friction.is_smooth else friction.eta0(self.q)
        self._table2 = None
        self._table1 = None
        self._e_hot = restitution.e_high
        self._e_cold = restitution.e_low
        if not self.trivial:
            for what, e in (("high-speed", self._e_hot), ("low-speed", self._e_cold)):
                if not (0.0 < e <= 1.0):
                    raise ValueError(f"the exact closure needs the law's {what} limit of e in (0, 1], "
                                     f"got {e!r} for {restitution!r}")
            self._vs = float(restitution.velocity_scale)

    # -- direct quadrature -------------------------------------------------------------
    @property
    def trivial(self) -> bool:
        """True when the exact closure equals the paper's (constant e, or smooth particles)."""
        return self.restitution.is_constant or self.eta0 == 0.0 or self.mu == 0.0

    def brackets_direct(self, theta_t, lam):
        """(B_T, B_R) by quadrature at Theta_T [m^2/s^2] and lam (arrays, broadcast)."""
        th = None if self.restitution.is_constant else theta_t
        _, b_t, b_r = brackets_exact(self.particles, self.restitution, self.friction, lam=lam,
                                     theta_t=th, closure="exact")
        return b_t, b_r

    def _closed(self, e, lam):
        eta0, cot = self.friction.kernel_params(e, self.q)
        return _closed_brackets(self.dim, eta0, cot, lam, self.q)

    def _grid_x(self):
        """Uniform x nodes of the resampled tables, mapped to [-1, 1]."""
        return np.linspace(-1.0, 1.0, self.n_grid)

    def _table(self, kind, coef_t, coef_r, bt, lam, bt_lim=(0.0, 0.0), lam_lim=(0.0, 0.0)):
        r = self.restitution
        return ExactTable(
            kind, self.x_range[0], self.x_range[1], self.n_grid, coef_t.shape[1] if coef_t.ndim == 2 else 0,
            self.t_max, self.lam_max, 2.0 * math.log(self._vs), self.dim, self.q, self.eta0,
            self.friction.kernel_params(self._e_hot, self.q)[1], self.friction.kernel_params(self._e_cold, self.q)[1],
            bt_lim[0], bt_lim[1], lam_lim[0], lam_lim[1], -1.0,
            np.ascontiguousarray(coef_t), np.ascontiguousarray(coef_r), np.ascontiguousarray(bt),
            np.ascontiguousarray(lam), self.friction.kernel_args(), r.kernel_args())

    # -- Model II: 2D table ------------------------------------------------------------
    def _build2(self):
        lo, hi = self.x_range
        xn = 0.5 * (lo + hi) + 0.5 * (hi - lo) * _cheb_nodes(self.n_x)
        tn = 0.5 * (1.0 + self.t_max) + 0.5 * (self.t_max - 1.0) * _cheb_nodes(self.n_t)
        X, T = np.meshgrid(xn, tn, indexing="ij")
        th = self._vs ** 2 * np.exp(X)
        b_t, b_r = self.brackets_direct(th.ravel(), (T * T - 1.0).ravel())
        vx = _cheb.chebvander(_cheb_nodes(self.n_x), self.n_x - 1)
        vt = _cheb.chebvander(_cheb_nodes(self.n_t), self.n_t - 1)
        tx = _chebvals(self._grid_x(), self.n_x)

        def resampled(vals):
            c = np.linalg.solve(vx, vals.reshape(X.shape))  # x coefficients per t node
            c = np.linalg.solve(vt, c.T).T  # 2D coefficients c[x order, t order]
            return tx @ c  # t coefficients at the uniform x nodes
        z1 = np.zeros(0)
        self._table2 = self._table(TABLE_MODEL_II, resampled(b_t), resampled(b_r), z1, z1)

    def kernel_table(self, model_ii: bool) -> ExactTable:
        """The :class:`ExactTable` record of the Model II (2D) or Model I (1D) tables."""
        if self.trivial:
            raise ValueError("the exact closure of a constant e or of smooth particles is the paper's: no table")
        if model_ii:
            if self._table2 is None:
                self._build2()
            return self._table2
        if self._table1 is None:
            self._build1()
        return self._table1

    def brackets(self, theta_t, lam):
        """(B_T, B_R) at Theta_T [m^2/s^2] and lam = Theta_R/(q Theta_T) (broadcast arrays).

        Tabulated inside the table, the closed forms with the law's high/low-speed e outside its
        temperature range, direct quadrature for lam > lam_max (:func:`exact_brackets`).
        """
        lam = np.asarray(lam, dtype=float)
        if self.trivial:
            return self._closed(self.restitution.e_ref, lam)
        return table_on_arrays(theta_t, lam, self.kernel_table(True))

    # -- Model I: 1D table -------------------------------------------------------------
    def _root_direct(self, theta_t):
        def f(lam):
            return float(self.brackets_direct(theta_t, lam)[1])
        return positive_root(f, "the exact Gamma_R(lam) = 0")

    def _root_closed(self, e):
        def f(lam):
            return float(self._closed(e, lam)[1])
        return positive_root(f, "Gamma_R(lam) = 0")

    def lam_gamma_r_zero_direct(self, theta_t) -> float:
        """Model I's lam at one Theta_T [m^2/s^2]: root of the exact B_R(Theta_T, lam) = 0."""
        if self.eta0 == 0.0 or self.mu == 0.0:
            return 0.0
        if self.restitution.is_constant:
            return self._root_closed(self.restitution.e_ref)
        return self._root_direct(float(theta_t))

    def _build1(self):
        lo, hi = self.x_range
        nodes = _cheb_nodes(self.n_x)
        th = self._vs ** 2 * np.exp(0.5 * (lo + hi) + 0.5 * (hi - lo) * nodes)
        lam_n = np.array([self._root_direct(t) for t in th])
        bt_n, _ = self.brackets_direct(th, lam_n)
        vx = _cheb.chebvander(nodes, self.n_x - 1)
        tx = _chebvals(self._grid_x(), self.n_x)
        bt, lam = tx @ np.linalg.solve(vx, bt_n), tx @ np.linalg.solve(vx, lam_n)
        lims = []
        for e in (self._e_hot, self._e_cold):
            lam_e = self._root_closed(e)
            lims.append((float(self._closed(e, lam_e)[0]), lam_e))
        z2 = np.zeros((0, 0))
        self._table1 = self._table(TABLE_MODEL_I, z2, z2, bt, lam, (lims[0][0], lims[1][0]),
                                   (lims[0][1], lims[1][1]))

    def _model_i(self, theta_t, which):
        th = np.asarray(theta_t, dtype=float)
        if self.trivial:
            lam = self.lam_gamma_r_zero_direct(1.0)
            val = lam if which == 1 else (float(self._closed(self.restitution.e_ref, lam)[0]) if self.eta0 else 0.0)
            return np.full(th.shape, val)
        out = np.empty(th.shape)
        _model_i_on_arrays(np.ascontiguousarray(th).ravel(), self.kernel_table(False), which, out.reshape(-1))
        return out

    def lam_gamma_r_zero(self, theta_t):
        """Model I's lam(Theta_T) with the exact closure (tabulated; Theta_T in m^2/s^2)."""
        return self._model_i(theta_t, 1)

    def model_i_bracket_t(self, theta_t):
        """B_T(Theta_T, lam(Theta_T)) of Model I with the exact closure (tabulated)."""
        return self._model_i(theta_t, 0)


# the kernels reach the tables through these generics, so that the paper's closure (NoTable)
# types without arrays; they are called only where the record's table_kind says there is a table
table_brackets = generic("table_brackets", ("theta_t", "lam"),
                         "(B_T, B_R) of an exact-closure table (compiled; the table record last).")
table_model_i = generic("table_model_i", ("theta_t", "which"),
                        "Model I's B_T (which = 0) or lam (1) of an exact-closure table (compiled).")


@kernel(inline="always")
def _table_brackets(theta_t, lam, tab):
    return exact_brackets(theta_t, lam, tab)


@kernel(inline="always")
def _table_model_i(theta_t, which, tab):
    return exact_model_i(theta_t, tab, which)


@kernel(inline="always")
def _no_brackets(theta_t, lam, tab):
    return math.nan, math.nan


@kernel(inline="always")
def _no_model_i(theta_t, which, tab):
    return math.nan


table_brackets.register(ExactTable, _table_brackets)
table_brackets.register(NoTable, _no_brackets)
table_model_i.register(ExactTable, _table_model_i)
table_model_i.register(NoTable, _no_model_i)
