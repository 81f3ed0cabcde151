"""The forward problem of a fit: a model's named parameters, their fit coordinates, its curve.

Parameters (SI), by the names ``free`` and ``values`` take:

* the restitution law's, from its ``DOMAINS`` (closures.restitution): ``e`` (constant) or
  ``e0``, ``A``, ``Va`` [m/s] (Eq. 1, e(v) = e0 [1 - A exp(-(v/Va)^2)]);
* the friction parameters the model's rates depend on (``model.friction_parameters``, domains of
  closures.CoulombFriction): ``mu``, ``beta0`` for Model I and II, ``mu`` for the
  effective-restitution fits, none for classical KT;
* ``phi``: the solid (area) fraction, in (0, packing of the model's g0 closure);
* ``theta_t0``: Theta_T at t = 0 of the data's time axis [m^2/s^2]; a given value in the physical
  range of :func:`temperature_range`;
* ``theta_r0`` (Model II only): Theta_R at t = 0 [m^2/s^2], in [0, THETA_MAX]; a fixed value may
  be ``"equilibrium"`` (Gamma_R = 0, Model I's lam).

The bounds are the closures' own domains (the constructor validates through the same
:class:`closures._validate.Domain` records); every trial value builds the closures through their
constructors. The optimizer works in fit coordinates z: z = ln p for the strictly positive scale
parameters (``Va``, ``theta_t0``) and for ``phi``; z = p / scale otherwise (scale 1 for the
dimensionless e, e0, A, mu, beta0; the reference temperature ``theta_ref``, the first measured
Theta_T, for ``theta_r0``). A unit step in z is a factor e for a log coordinate.

Scale. The fit does not depend on the units or magnitude of the curve: the coordinates are
ln p or p/theta_ref, the residuals are relative to sigma, the ODE of continuum.homogeneous runs in
u/u0 (u = Theta_T^-1/2) and lam, and the search ranges below are relative to the data. The model
is invariant under Theta -> s^2 Theta, t -> t/s, Va -> s Va (dTheta/dt = -b(Theta/Va^2, lam)
Theta^{3/2} of docs/design.md section 3), so such a transformed curve fits to the same e0, A, mu,
beta0, phi. Theta/Va^2 itself is physical (e(v) of Eq. 1): a temperature column is therefore
checked against the physical range of a granular temperature of the given particles
(:func:`temperature_range`: above the grains' Brownian k_B T/m, below (c/10)^2) instead of being
rescaled away, which refuses a column in the wrong units (1e300 m^2/s^2) with one line.

Search ranges. A domain end at 0 or infinity is replaced, for the optimizer and the profiles, by
a finite search end where the data can no longer tell the difference: theta_t0 and theta_r0 up to
SEARCH_FACTOR times the largest measured temperature (at most THETA_MAX), theta_t0 down to
1/SEARCH_FACTOR of the smallest, Va^2 within SEARCH_FACTOR of the measured temperatures (beyond, e(v) is e0 or e0(1-A)
over the whole curve), mu up to MU_SEARCH_MAX (tan(theta_c) > 1e3 by Eq. 12: every collision
sticks), phi down to PHI_SEARCH_MIN of packing. An interval that reaches a search end is open on
that side ("search limit"), unlike one that reaches a physical bound.

The curve is :func:`continuum.homogeneous.cool`, which picks the fastest homogeneous level:
Haff's closed form when the dissipation coefficient is constant (classical KT, Model I and the
fits with a constant e), else the ODE in u = Theta_T^-1/2 (and lam) through solve_ivp with
:class:`BoundedDOP853` (at most MAX_RHS_EVALUATIONS right-hand sides per solve). Each evaluation
is counted against the bound a :meth:`CoolingProblem.limit` block sets (:class:`EvaluationLimit`).
"""

from __future__ import annotations

import contextlib
import inspect
import math
import time
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np
from scipy.integrate import DOP853

from closures import CoulombFriction, Particles
from closures._validate import positive, scalar_in_range
from closures.errors import ComputationError
from closures.models import REGISTRY as MODELS
from closures.sonine_model import REGISTRY as CUMULANT_MODELS
from closures.radial_distribution import as_radial
from closures.restitution import REGISTRY as RESTITUTIONS
from closures.scales import brownian_temperature
from continuum.homogeneous import cool

from .data import SERIES, CoolingData

EQUILIBRIUM = "equilibrium"

#: speed of light [m/s]
SPEED_OF_LIGHT = 299_792_458.0
#: the largest temperature a fit accepts [m^2/s^2]: a thermal speed sqrt(Theta) below c/10, where
#: the Newtonian kinetic theory holds (gamma - 1 < 0.5 %); 8.99e14 m^2/s^2
THETA_MAX = (0.1 * SPEED_OF_LIGHT) ** 2
#: a temperature's search range: SEARCH_FACTOR beyond the measured temperatures either way
SEARCH_FACTOR = 1e6
#: mu's search range [0, MU_SEARCH_MAX]
MU_SEARCH_MAX = 1e3
#: phi's search range down to PHI_SEARCH_MIN times packing
PHI_SEARCH_MIN = 1e-8
#: the smallest sigma a fit accepts, relative to the value and in units of the ODE's rtol: the
#: curve is computed to about rtol, so a smaller sigma would fit the integrator's error
SIGMA_MIN_RTOLS = 100.0
#: the latest time a fit accepts [s]: the age of the universe (13.8 Gyr)
T_MAX_S = 4.35e17
#: right-hand-side evaluations of one ODE solve (a normal curve takes 100-3000)
MAX_RHS_EVALUATIONS = 20_000
#: the Monte Carlo table of model-ii-sonine in a fit (closures.kinetic.sonine.SonineTable): held
#: fixed by the optimiser and re-sampled at its optima (continuum.fit.estimate, TABLE_TOL), one per
#: trial (e, mu, beta0) of the Jacobian; sampled with the same seed every time (common random
#: numbers: the curve is a continuous function of the parameters), 8 Chebyshev nodes in lam (as accurate as
#: the default 14 on the reference case: Theta_R/Theta_T at 80 collisions per particle 0.93642
#: against 0.93641) and 2e5 pairs per node (its noise in that ratio about 1e-3: 0.93736 and 0.93620
#: with seeds 0 and 1, 0.05 of a 2 % sigma; the default 4e5 x 14 nodes costs 3.5 times as much)
SONINE_FIT_TABLE = (("n_samples", 200_000), ("n_lam", 8), ("seed", 0))


def model_names() -> list:
    """The models a fit accepts by name: closures.models.REGISTRY's and the cumulant models'."""
    # a model that samples a table per collision model without the fit's table handling
    # (continuum.fit.problem, model-ii-sonine only) would sample one per trial
    return [n for n in MODELS.names() if not getattr(MODELS.get(n), "samples_a_table", False)] + \
        CUMULANT_MODELS.names()


def model_class(name: str):
    """The class of model ``name`` (either registry); ValueError naming the valid names."""
    if name in CUMULANT_MODELS.names():
        return CUMULANT_MODELS.get(name)
    if name in model_names():
        return MODELS.get(name)
    raise ValueError(f"unknown model {name!r} for a fit; valid names: {', '.join(model_names())}")


class EvaluationLimit(ComputationError):
    """The bound on model evaluations (or time) of a :meth:`CoolingProblem.limit` block was
    reached: not a failure of the model, so :meth:`CoolingProblem.safe_residuals` passes it on."""


class FitInputError(ValueError):
    """A bad input of a fit; ``parameter`` names what is wrong (a parameter name, or ``"free"``,
    ``"bounds"``, ``"series"``, ``"restitution"``, ``"model"``, ``"data"``) so that the command
    line can name its flag."""

    def __init__(self, parameter, message):
        super().__init__(message)
        self.parameter = parameter


class BoundedDOP853(DOP853):
    """scipy's DOP853 (the ODE level's default method) with a bound: a solve that has needed more
    than MAX_RHS_EVALUATIONS right-hand sides, whose rate or state is not finite, whose step size is
    not finite, or whose step control fails raises ComputationError (a trial the optimizer treats
    as outside the model's range) instead of running on. (A non-finite initial rate gives a NaN
    step size, which never falls below scipy's minimum step: its step loop would spin for ever; a
    finite one shrinks to the minimum step within a bounded number of rejections.) The checks run
    once per step, not per right-hand side."""

    def __init__(self, fun, t0, y0, t_bound, **options):
        super().__init__(fun, t0, y0, t_bound, **options)
        if not (np.all(np.isfinite(self.f)) and math.isfinite(self.h_abs)):
            raise ComputationError(f"the cooling ODE's initial rate is not finite ({self.f!r})")

    def _step_impl(self):
        if self.nfev > MAX_RHS_EVALUATIONS:
            raise ComputationError(f"the cooling ODE needed more than {MAX_RHS_EVALUATIONS} evaluations "
                                   f"(t = {self.t:.3g} s of {self.t_bound:.3g} s)")
        if not math.isfinite(self.h_abs):
            raise ComputationError(f"the cooling ODE's step size is not finite at t = {self.t:.3g} s")
        ok, message = super()._step_impl()
        if not ok:
            raise ComputationError(f"the cooling ODE failed at t = {self.t:.3g} s: {message}")
        if not (np.all(np.isfinite(self.y)) and np.all(np.isfinite(self.f))):
            raise ComputationError(f"the cooling ODE reached a non-finite state at t = {self.t:.3g} s")
        return ok, message


def temperature_range(particles: Particles) -> tuple[float, float]:
    """(lo, hi) [m^2/s^2]: the granular temperatures a fit accepts for ``particles``.

    lo = k_B T/m at T = 293 K (closures.scales.brownian_temperature), the Brownian temperature of
    one grain: below it the grains are agitated by the surrounding medium more than by their
    collisions, and the cooling this package models (Theta_T -> 0) does not happen. hi = THETA_MAX = (c/10)^2.
    """
    return brownian_temperature(particles), THETA_MAX


@dataclass(frozen=True)
class ModelSetup:
    """What a fit holds fixed beside the parameters: the model and law names and the particles.

    ``model``: a name of closures.models.REGISTRY or of the cumulant models
    (closures.sonine_model.REGISTRY: ``"model-ii-sonine"``, its Monte Carlo table set by
    ``model_options``, default :data:`SONINE_FIT_TABLE`); ``restitution``: a name of
    closures.restitution.REGISTRY whose law declares ``DOMAINS``; ``closure``: ``"paper"``
    (``"exact"`` rebuilds the quadrature tables for every trial and is refused when any collision
    parameter is free); ``radial``: the g0 closure (None: the package default);
    ``model_options``: extra keyword arguments of the model's constructor, as (name, value) pairs.
    """

    particles: Particles
    model: str = "model-ii"
    restitution: str = "velocity"
    closure: str = "paper"
    radial: object = None
    model_options: tuple = ()

    def __post_init__(self):
        cls = model_class(self.model)
        if getattr(cls, "n_cumulants", 0) and not self.model_options:
            object.__setattr__(self, "model_options", SONINE_FIT_TABLE)
        law = RESTITUTIONS.get(self.restitution)
        if not law.DOMAINS:
            raise ValueError(f"restitution {self.restitution!r} declares no parameter domains "
                             "(DOMAINS), so its parameters cannot be fitted")
        if not isinstance(self.particles, Particles):
            raise TypeError("particles must be a closures.Particles")

    @property
    def label(self) -> str:
        return f"{self.model}/{self.restitution}"

    @property
    def model_class(self):
        return model_class(self.model)

    @property
    def has_cumulants(self) -> bool:
        """True for a model that evolves Sonine cumulants (its table is sampled per trial)."""
        return bool(getattr(self.model_class, "n_cumulants", 0))

    @property
    def law_class(self):
        return RESTITUTIONS.get(self.restitution)

    @property
    def rotating(self) -> bool:
        """True when the model predicts Theta_R (Model II evolves it, Model I implies q lam Theta_T);
        exactly the models whose rates depend on q (the friction brackets, Eqs. 19-23)."""
        cls = self.model_class
        return bool(cls.carries_rotation or hasattr(cls, "lam_at"))

    def make(self, values: dict, table=None):
        """The model for ``values`` (a dict of the parameters by name), built by the constructors;
        ``table``: the Sonine table a cumulant model uses instead of its own (CoolingProblem.table)."""
        law = self.law_class(**{k: values[k] for k in self.law_class.DOMAINS})
        cls = self.model_class
        friction = None
        if cls.friction_parameters:
            friction = CoulombFriction(**{k: values.get(k, _UNUSED_FRICTION[k]) for k in CoulombFriction.DOMAINS})
        kw = {"radial": self.radial, **dict(self.model_options)}
        if table is not None:
            kw["table"] = table
        if self.closure != "paper":
            kw["closure"] = self.closure
        return cls(self.particles, law, friction, **kw)


# beta0 of a model that does not use it (the fits): any value of its domain
_UNUSED_FRICTION = {"mu": 0.0, "beta0": 0.0}


@dataclass(frozen=True)
class Parameter:
    """One named parameter: SI unit and domain [lo, hi] (open ends flagged), its fit coordinate
    (``log``: z = ln p, else z = p / scale), ``check`` (the closure's own validation) and the
    search range [search_lo, search_hi] inside the domain (module docstring)."""

    name: str
    unit: str
    lo: float
    hi: float
    lo_open: bool
    hi_open: bool
    log: bool
    check: Callable
    scale: float = 1.0
    description: str = ""
    search_lo: float | None = None
    search_hi: float | None = None

    def to_z(self, value: float) -> float:
        if self.log:
            return math.log(value) if value > 0 else -math.inf
        return value / self.scale

    def from_z(self, z: float) -> float:
        if self.log:
            return math.exp(z) if z < 709.0 else math.inf  # an interval end of an undetermined scale
        return z * self.scale

    def dvalue_dz(self, z: float) -> float:
        """dp/dz at z (p for a log coordinate, the scale otherwise)."""
        return self.from_z(z) if self.log else self.scale

    @property
    def coordinate(self) -> str:
        """The fit coordinate's name, e.g. ``ln(Va)`` or ``theta_r0/2.5e-03``."""
        if self.log:
            return f"ln({self.name})"
        return self.name if self.scale == 1.0 else f"{self.name}/{self.scale:.3g}"

    def z_limits(self, lo=None, hi=None) -> tuple[float, float]:
        """Bounds in z (of the domain, or of the SI values ``lo``/``hi`` inside it)."""
        lo = self.lo if lo is None else lo
        hi = self.hi if hi is None else hi
        return self.to_z(lo), (math.inf if hi == math.inf else self.to_z(hi))

    def search_limits(self, lo=None, hi=None) -> tuple[tuple[float, float], tuple[str, str]]:
        """((z_lo, z_hi), (kind_lo, kind_hi)) of the optimizer: a given SI end ``lo``/``hi`` (a
        narrowed bound), else the search end where there is one, else the domain's end; kind
        "bound" (a physical or given bound) or "search limit"."""
        ends, kinds = [], []
        for given, search, domain in ((lo, self.search_lo, self.lo), (hi, self.search_hi, self.hi)):
            if given is not None:
                ends.append(float(given))
                kinds.append("bound")
            elif search is not None:
                ends.append(float(search))
                kinds.append("search limit")
            else:
                ends.append(domain)
                kinds.append("bound")
        return self.z_limits(ends[0], ends[1]), tuple(kinds)

    def inside(self, z: float, z_lo: float, z_hi: float) -> float:
        """z moved just inside [z_lo, z_hi] where that end is an open end of the domain."""
        eps = 1e-9 * max(1.0, abs(z))
        if self.lo_open and self.to_z(self.lo) == z_lo and z <= z_lo + eps:
            z = z_lo + eps
        if self.hi_open and self.hi != math.inf and self.to_z(self.hi) == z_hi and z >= z_hi - eps:
            z = z_hi - eps
        return min(max(z, z_lo), z_hi)


def _from_domain(name, domain, description):
    log = domain.lo == 0.0 and domain.lo_open and domain.hi == math.inf
    return Parameter(name, domain.unit, domain.lo, domain.hi, domain.lo_open, domain.hi_open, log,
                     domain.check, description=description)


def _temperature_check(label, lo, hi, lo_open):
    def check(v):
        return scalar_in_range(label, v, lo, hi, lo_open=lo_open, hi_open=False, unit="m^2/s^2")
    return check


def parameters_of(setup: ModelSetup, theta_ref: float = 1.0, data_range=None) -> dict[str, Parameter]:
    """Every parameter of ``setup`` by name (module docstring), with its domain and coordinate;
    ``data_range`` = (smallest, largest) measured temperature [m^2/s^2] sets the search ranges
    (None: no search range for the temperatures and Va)."""
    t_lo, t_hi = temperature_range(setup.particles)
    out = {k: _from_domain(k, d, d.label) for k, d in setup.law_class.DOMAINS.items()}
    for k in setup.model_class.friction_parameters:
        d = CoulombFriction.DOMAINS[k]
        out[k] = _from_domain(k, d, d.label)
    radial = as_radial(setup.radial, setup.particles.dim)
    what = "volume fraction" if setup.particles.dim == 3 else "area fraction"
    out["phi"] = Parameter("phi", "", 0.0, radial.packing, True, True, True,
                           lambda v, r=radial, dim=setup.particles.dim: float(_check_phi(v, dim, r.packing)),
                           description=f"phi ({what})", search_lo=PHI_SEARCH_MIN * radial.packing)
    label = ("theta_t0 (initial Theta_T, from the grains' Brownian k_B T/m at 293 K to (c/10)^2)")
    # the domain the optimizer sees is (0, THETA_MAX] (its search range is relative to the data, so
    # that a curve and its similarity transform fit alike); a given value or bound is checked
    # against the physical range [k_B T/m, THETA_MAX]
    out["theta_t0"] = Parameter("theta_t0", "m^2/s^2", 0.0, t_hi, True, False, True,
                                _temperature_check(label, t_lo, t_hi, False), description="initial Theta_T")
    if setup.model_class.carries_rotation:
        out["theta_r0"] = Parameter("theta_r0", "m^2/s^2", 0.0, t_hi, False, False, False,
                                    _temperature_check("theta_r0 (initial Theta_R, up to (c/10)^2)", 0.0, t_hi,
                                                       False),
                                    scale=theta_ref, description="initial Theta_R")
    if "mu" in out:
        out["mu"] = replace(out["mu"], search_hi=MU_SEARCH_MAX)
    if data_range is not None:
        lo, hi = data_range
        top = min(t_hi, hi * SEARCH_FACTOR)
        out["theta_t0"] = replace(out["theta_t0"], search_lo=lo / SEARCH_FACTOR, search_hi=top)
        if "theta_r0" in out:
            out["theta_r0"] = replace(out["theta_r0"], search_hi=top)
        if "Va" in out:
            out["Va"] = replace(out["Va"], search_lo=math.sqrt(lo / SEARCH_FACTOR),
                                search_hi=math.sqrt(hi * SEARCH_FACTOR))
    return out


def _check_phi(v, dim, packing):
    from closures.radial_distribution import check_phi
    return check_phi(v, dim, packing)


def law_defaults(setup: ModelSetup) -> dict:
    """Default values of the law's constructor keywords (e.g. the paper's steel e0, A, Va)."""
    sig = inspect.signature(setup.law_class.__init__)
    return {k: p.default for k, p in sig.parameters.items()
            if k in setup.law_class.DOMAINS and p.default is not inspect.Parameter.empty}


def model_curves(setup: ModelSetup, values: dict, t, rtol=1e-10, atol=1e-12, table=None):
    """``({series: curve at t}, level)`` of ``setup`` with parameter ``values`` (SI), t [s] sorted;
    ``table``: the Sonine table of a cumulant model (None: its own).

    theta_t and, for a model with rotation, theta_r and ratio = Theta_R/Theta_T, from
    :func:`continuum.homogeneous.cool` (closed form, or the ODE by :class:`BoundedDOP853`).
    ComputationError if a curve is not finite and positive (Theta_T) at every time.
    """
    t = np.asarray(t, float)
    model = setup.make(values, table)
    with np.errstate(over="ignore", under="ignore", invalid="ignore", divide="ignore"):
        res = cool(model, values["phi"], values["theta_t0"], float(t[-1]),
                   theta_r0=values.get("theta_r0", EQUILIBRIUM), t_eval=t, rtol=rtol, atol=atol,
                   method=BoundedDOP853)
        out = {"theta_t": res.theta_t}
        if setup.rotating:
            out["theta_r"] = res.theta_r
            out["ratio"] = res.theta_r / res.theta_t
    if not np.all(res.theta_t > 0) or not all(np.all(np.isfinite(c)) for c in out.values()):
        raise ComputationError(f"{setup.label}: the curve is not finite and positive at every time "
                               f"(Theta_T from {float(res.theta_t[0]):.3g} to {float(res.theta_t[-1]):.3g} m^2/s^2)")
    return out, res.level


def simulate(setup: ModelSetup, values: dict, t, *, series=("theta_t",), noise=0.03, seed=0,
             sigma_given=True) -> CoolingData:
    """Synthetic measurement: the model's curves at ``t`` [s] times (1 + noise N(0, 1)), i.e. a
    Gaussian error of standard deviation ``noise`` relative to the true value, seeded.

    ``sigma_given``: write the true sigma_i = noise m(t_i) as the sigma columns (else none: the
    fit then estimates the relative error). ``values``: every parameter of ``setup`` (SI).
    """
    curves, _ = model_curves(setup, values, t)
    rng = np.random.default_rng(seed)
    vals, sig = {}, {}
    for name in series:
        if name not in curves:
            raise ValueError(f"{setup.label} does not predict the series {name!r}")
        m = curves[name]
        vals[name] = m * (1.0 + noise * rng.standard_normal(m.shape))
        sig[name] = noise * m if sigma_given else None
    return CoolingData(np.asarray(t, float), vals, sig, source=f"simulated {setup.label}")


class CoolingProblem:
    """Weighted least squares of a homogeneous cooling model against measured series.

    ``free``: the names of the fitted parameters; ``values``: the value of every other
    parameter and the initial guess of the free ones (SI; missing guesses: the law's defaults,
    theta_t0 from the first Theta_T, theta_r0 from the data or the equilibrium value; a guess
    outside the search range is moved to its end); ``bounds``: ``{name: (lo, hi)}`` narrowing a
    free parameter's domain (None keeps an end; a given end replaces the search end); ``series``:
    which measured series to fit (default: all in ``data``).

    Residuals r_i = (y_i - m(t_i)) / sigma_i, with sigma_i the file's sigma, or s_k |y_i| for a
    series without one (s_k set by :mod:`continuum.fit.estimate`). The curve m comes from
    :func:`continuum.homogeneous.cool` at rtol/atol (the ODE levels only). Bad input raises
    :class:`FitInputError` (a ValueError naming the parameter): a model and law that do not go
    together, a measured temperature outside :func:`temperature_range`, a time beyond T_MAX_S,
    a sigma below SIGMA_MIN_RTOLS rtol of its value, a value outside
    its domain, an unknown or repeated name, an impossible bound, fewer points than parameters.
    """

    def __init__(self, data: CoolingData, setup: ModelSetup, free, values=None, *, bounds=None,
                 series=None, rtol=1e-10, atol=1e-12):
        if not isinstance(data, CoolingData):
            raise TypeError("data must be a continuum.fit.CoolingData (read_cooling_csv)")
        self.data, self.setup = data, setup
        self.rtol, self.atol = float(rtol), float(atol)
        self._check_setup()
        self.series = self._select_series(series)
        self._check_data()
        values = dict(values or {})
        guess_t0 = self._guess_theta_t0(values)
        self.theta_ref = guess_t0
        self.data_range = self._data_range(guess_t0)
        self.params = parameters_of(setup, guess_t0, self.data_range)
        free = [free] if isinstance(free, str) else list(free)
        self.free = self._check_free(free)
        self.values = self._complete_values(values, guess_t0)
        if self.setup.closure != "paper" and set(self.free) - {"theta_t0", "theta_r0", "phi"}:
            raise FitInputError("closure", "closure='exact' tabulates the collision integrals for one set of "
                                "collision parameters: fit them with closure='paper' (or fix them)")
        if (self.setup.has_cumulants and not self.setup.law_class.is_constant
                and set(self.free) - {"theta_t0", "theta_r0", "phi"}):
            raise FitInputError("restitution", f"{self.setup.model} re-samples its Monte Carlo table as the "
                                "collision parameters move (at each optimum and each trial of the Jacobian), and "
                                "with e(v) that table has 16 times the nodes (about 30 s each): fit it with a "
                                "constant e (--restitution constant), or fix the collision parameters")
        self.bounds = dict(bounds or {})
        self.z_lower, self.z_upper, self.end_kinds = self._z_bounds(self.bounds)
        try:
            self.model0 = self.setup.make(self.values)  # validates every value by the constructors
        except ValueError as err:
            which = "restitution" if "restitution" in str(err) else "model"
            raise FitInputError(which, f"{self.setup.label}: {err}") from None
        self.t = data.t
        if not data.t.size or data.t[-1] <= 0:
            raise FitInputError("data", f"{data.source}: the data need a time t > 0 s")
        self._build_residual_layout()
        n, p = self.n_points, len(self.free)
        if n <= p:
            raise FitInputError("free", f"{n} data points cannot determine {p} free parameters "
                                f"({', '.join(self.free)})")
        self.n_solves = 0
        self.level = None
        self.solve_time = 0.0
        self.n_failures = 0
        self.last_failure = ""
        self._limit = None
        self._penalty = None
        #: None, or (t, {series: curve}) added to the model's curves (interpolated in t): the
        #: defect D - m of a forward model D that the analytic m stands in for
        #: (continuum.fit.dsmc_forward.refine)
        self.offset = None
        #: the Sonine table a cumulant model uses at every trial (:meth:`freeze_table`), or None
        self.table = None

    # -- set-up ----------------------------------------------------------------------------
    def _check_setup(self):
        """The model and law go together (e.g. the effective-restitution fits need a constant e)."""
        probe = {k: 0.5 for k in self.setup.law_class.DOMAINS} | law_defaults(self.setup) | {"mu": 0.1, "beta0": 0.0}
        try:
            self.setup.make(probe)
        except ValueError as err:
            which = "restitution" if "restitution" in str(err) else "model"
            raise FitInputError(which, f"{self.setup.label}: {err}") from None

    def _select_series(self, series):
        measured = self.data.series
        if series is None:
            series = measured
        series = [series] if isinstance(series, str) else list(series)
        for s in series:
            if s not in SERIES:
                raise FitInputError("series", f"unknown series {s!r}; valid names: {', '.join(SERIES)}")
            if s not in measured:
                raise FitInputError("series", f"series {s!r} ({SERIES[s].column}) is not in the data "
                                    f"({self.data.source})")
        if not series:
            raise FitInputError("series", "no series to fit")
        if len(set(series)) != len(series):
            raise FitInputError("series", f"a series is listed twice: {', '.join(series)}")
        if not self.setup.rotating:
            rot = [s for s in series if s != "theta_t"]
            if rot:
                raise FitInputError("series", f"model {self.setup.model!r} has no rotational temperature, so it "
                                    f"cannot fit {', '.join(SERIES[s].column for s in rot)}; fit the series "
                                    "theta_t only (--series theta_t) or choose model-i or model-ii")
        return tuple(s for s in SERIES if s in series)

    def _check_data(self):
        """The fitted temperatures inside :func:`temperature_range`; every sigma at least
        SIGMA_MIN_RTOLS rtol of its value (or of the series' largest value, where the value is 0)."""
        lo, hi = temperature_range(self.setup.particles)
        rel_min = SIGMA_MIN_RTOLS * self.rtol
        d = self.data
        if d.t.size and d.t[-1] > T_MAX_S:
            i = int(np.flatnonzero(d.t > T_MAX_S)[0])
            raise FitInputError("data", f"{d.source}: column t_s: {float(d.t[i])!r} s (data row {i + 1}) is later than "
                                f"the age of the universe, {T_MAX_S:.3g} s; valid times [0, {T_MAX_S:.3g}] s (is "
                                "the column in seconds?)")
        for name in self.series:
            kind = SERIES[name]
            y = d.values[name]
            m = d.measured(name)
            if kind.unit == "m^2/s^2":
                bad = m & ((y > hi) | ((y < lo) & (y != 0)))
                if bad.any():
                    i = int(np.flatnonzero(bad)[0])
                    raise FitInputError("data", (
                        f"{d.source}: column {kind.column}: {float(y[i])!r} m^2/s^2 at t = {float(d.t[i]):g} s "
                        f"(data row {i + 1}) is not a granular temperature of these grains; valid range "
                        f"[{lo:.3g}, {hi:.3g}] m^2/s^2, from their Brownian k_B T/m at 293 K (m = "
                        f"{self.setup.particles.mass:.3g} kg) to (c/10)^2 (is the column in m^2/s^2?)"))
            s = d.sigma.get(name)
            if s is None:
                continue
            scale = np.where(y != 0, np.abs(y), np.nanmax(np.abs(np.where(m, y, np.nan))))
            small = m & (s < rel_min * scale)
            if small.any():
                i = int(np.flatnonzero(small)[0])
                raise FitInputError("data", (
                    f"{d.source}: column {kind.sigma_column}: {float(s[i])!r} at t = {float(d.t[i]):g} s "
                    f"(data row {i + 1}) is below {rel_min:.0e} of the value {float(y[i]):.3g}: the curve is "
                    f"computed to a relative accuracy of about {self.rtol:.0e}, so the sigma must be >= "
                    f"{rel_min:.0e} |{kind.column}|"))

    def _data_range(self, guess_t0):
        """(smallest, largest) positive measured temperature of the fitted series (and theta_t0)."""
        vals = [guess_t0]
        for name in self.series:
            if SERIES[name].unit == "m^2/s^2":
                y = self.data.values[name][self.data.measured(name)]
                vals.extend(y[y > 0].tolist())
        return min(vals), max(vals)

    def _guess_theta_t0(self, values):
        if "theta_t0" in values:
            try:
                return positive("theta_t0 (initial Theta_T)", values["theta_t0"], "m^2/s^2")
            except ValueError as err:
                raise FitInputError("theta_t0", str(err)) from None
        if "theta_t" in self.data.values and self.data.measured("theta_t").any():
            return float(self.data.values["theta_t"][self.data.measured("theta_t")][0])
        raise FitInputError("theta_t0", "theta_t0: give its value or initial guess (the data have no Theta_T series)")

    def _check_free(self, free):
        names = list(self.params)
        if not free:
            raise FitInputError("free", f"no free parameter; the parameters of {self.setup.label} are "
                                f"{', '.join(names)}")
        for name in free:
            if name not in self.params:
                raise FitInputError("free", f"{name!r} is not a parameter of {self.setup.label}; its parameters "
                                    f"are {', '.join(names)}")
        if len(set(free)) != len(free):
            raise FitInputError("free", f"a free parameter is listed twice: {', '.join(free)}")
        return tuple(free)

    def _complete_values(self, values, guess_t0):
        unknown = set(values) - set(self.params)
        if unknown:
            first = sorted(unknown)[0]
            raise FitInputError(first, f"{', '.join(sorted(unknown))}: not a parameter of {self.setup.label} "
                                f"(its parameters: {', '.join(self.params)})")
        out = {k: v for k, v in values.items() if k in self.params}
        for k, v in law_defaults(self.setup).items():
            out.setdefault(k, v)
        out.setdefault("theta_t0", guess_t0)
        if "theta_r0" in self.params:
            if "theta_r0" in self.free and out.get("theta_r0", EQUILIBRIUM) == EQUILIBRIUM:
                out["theta_r0"] = self._guess_theta_r0(out)
            out.setdefault("theta_r0", EQUILIBRIUM)
        missing = [k for k in self.params if k not in out]
        if missing:
            raise FitInputError(missing[0], f"{', '.join(missing)}: give a value (fixed, or the initial guess of "
                                f"a free parameter) for {self.setup.label}")
        for k in self.params:
            v = out[k]
            if not (k == "theta_r0" and v == EQUILIBRIUM):
                try:
                    out[k] = self.params[k].check(v)
                except ValueError as err:
                    raise FitInputError(k, str(err)) from None
        return out

    def _guess_theta_r0(self, values):
        d = self.data
        if "theta_r" in d.values and d.measured("theta_r").any():
            return float(d.values["theta_r"][d.measured("theta_r")][0])
        if "ratio" in d.values and d.measured("ratio").any():
            return float(d.values["ratio"][d.measured("ratio")][0]) * values["theta_t0"]
        trial = dict(values, theta_r0=0.0)
        return float(self.setup.make(trial).equilibrium_theta_r(values["theta_t0"]))

    def _z_bounds(self, bounds):
        lower, upper, kinds = [], [], []
        for name in bounds:
            if name not in self.free:
                raise FitInputError("bounds", f"bounds given for {name!r}, which is not a free parameter "
                                    f"(free: {', '.join(self.free)})")
        for name in self.free:
            par = self.params[name]
            lo, hi = bounds.get(name, (None, None))
            for end, v in (("lower", lo), ("upper", hi)):
                if v is not None:
                    try:
                        par.check(v)
                    except ValueError as err:
                        raise FitInputError("bounds", f"the {end} bound of {name} is impossible: {err}") from None
            if lo is not None and hi is not None and not float(lo) < float(hi):
                raise FitInputError("bounds", f"the bounds of {name} are impossible: lower {lo!r} >= upper {hi!r}")
            (z_lo, z_hi), ends = par.search_limits(lo, hi)
            if not z_lo < z_hi:  # a given end beyond the other end's search range: that search end gives way
                (z_lo, z_hi), ends = par.search_limits(lo if lo is not None else par.lo,
                                                       hi if hi is not None else par.hi)
            z0 = par.to_z(self.values[name])
            given = bounds.get(name, (None, None))
            outside = (z0 < z_lo and (given[0] is not None)) or (z0 > z_hi and (given[1] is not None))
            if outside:
                raise FitInputError(name, f"the initial value of {name} ({self.values[name]:g}) lies outside its "
                                    f"bounds [{par.from_z(z_lo):g}, {par.from_z(z_hi):g}]; give --{name} inside them")
            if not z_lo <= z0 <= z_hi:  # a guess beyond a search end starts at that end
                self.values[name] = par.from_z(min(max(z0, z_lo), z_hi))
            lower.append(z_lo)
            upper.append(z_hi)
            kinds.append(ends)
        return np.array(lower), np.array(upper), kinds

    def _build_residual_layout(self):
        rows, ys, sig = [], [], []
        for name in self.series:
            m = self.data.measured(name)
            idx = np.flatnonzero(m)
            y = self.data.values[name][idx]
            s = self.data.sigma.get(name)
            if s is None and np.any(y == 0):
                raise FitInputError("data", f"series {name}: a value 0 needs a given sigma (relative noise is "
                                    "assumed without one)")
            rows.append(idx)
            ys.append(y)
            sig.append(None if s is None else s[idx])
        self._rows = rows
        self._y = ys
        self._given_sigma = sig
        self.n_points = int(sum(r.size for r in rows))
        #: per series: the noise scale s_k of a series without given sigma (1 until estimated)
        self.noise_scale = {name: (None if s is not None else 1.0) for name, s in zip(self.series, sig)}

    # -- the Sonine table of a cumulant model ------------------------------------------------
    @property
    def table_follows_parameters(self) -> bool:
        """True for a cumulant model with a free collision parameter: its Monte Carlo table
        depends on the trial, and the fit holds it fixed between re-samplings (:meth:`freeze_table`)."""
        return self.setup.has_cumulants and bool(set(self.free) - {"theta_t0", "theta_r0", "phi"})

    def freeze_table(self, values: dict):
        """Hold the Sonine table sampled at ``values`` (SI) for every trial that follows
        (continuum.fit.estimate: re-sampled at each optimum until the collision parameters move
        by less than TABLE_TOL)."""
        self.table = None
        self.table = self.setup.make(values).table

    # -- coordinates -----------------------------------------------------------------------
    @property
    def z0(self) -> np.ndarray:
        z = np.array([self.params[n].to_z(self.values[n]) for n in self.free])
        return np.array([self.params[n].inside(zi, lo, hi) for n, zi, lo, hi
                         in zip(self.free, z, self.z_lower, self.z_upper)])

    def values_at(self, z) -> dict:
        """Every parameter's value (SI) at fit coordinates ``z`` of the free ones."""
        out = dict(self.values)
        for name, zi in zip(self.free, z):
            par = self.params[name]
            lo, hi = par.z_limits()
            out[name] = par.from_z(par.inside(float(zi), lo, hi))  # never exactly on an open end
        return out

    # -- the evaluation bound --------------------------------------------------------------
    @contextlib.contextmanager
    def limit(self, solves: int, seconds: float, what: str):
        """Within the block, at most ``solves`` model evaluations and ``seconds`` of wall time
        (nested blocks take the tighter bound); beyond, :meth:`curves` raises EvaluationLimit."""
        outer = self._limit
        end_n, end_t = self.n_solves + int(solves), time.monotonic() + float(seconds)
        text = f"{what}: its bound of {int(solves)} model evaluations or {seconds:g} s"
        if outer is not None:
            if outer[0] <= end_n:
                end_n, text = outer[0], outer[2]
            if outer[1] <= end_t:
                end_t, text = outer[1], outer[2]
        self._limit = (end_n, end_t, text)
        try:
            yield
        finally:
            self._limit = outer

    # -- the forward model -----------------------------------------------------------------
    def curves(self, values: dict, t=None) -> dict:
        """The model's series at times ``t`` [s] (default: the data's) for ``values``."""
        if self._limit is not None and (self.n_solves >= self._limit[0] or time.monotonic() >= self._limit[1]):
            raise EvaluationLimit(f"stopped at {self._limit[2]}")
        t = self.t if t is None else np.asarray(t, float)
        start = time.perf_counter()
        self.n_solves += 1
        try:
            out, self.level = model_curves(self.setup, values, t, self.rtol, self.atol, self.table)
        finally:
            self.solve_time += time.perf_counter() - start
        if self.offset is not None:
            t_off, add = self.offset
            out = {k: v + np.interp(t, t_off, add[k]) if k in add else v for k, v in out.items()}
            self.level += " + DSMC defect"
        return out

    def weights(self) -> list:
        """1/sigma_i per series (the current noise scales for series without given sigma)."""
        out = []
        for name, y, s in zip(self.series, self._y, self._given_sigma):
            out.append(1.0 / s if s is not None else 1.0 / (self.noise_scale[name] * np.abs(y)))
        return out

    def residuals_of(self, curves: dict) -> np.ndarray:
        """Weighted residuals (y - m)/sigma of all fitted series, concatenated in series order;
        ComputationError if they are not finite or their squares overflow."""
        w = self.weights()
        with np.errstate(over="ignore", invalid="ignore"):
            r = np.concatenate([(y - curves[name][rows]) * wk
                                for name, rows, y, wk in zip(self.series, self._rows, self._y, w)])
            total = float(r @ r)
        if not math.isfinite(total):
            raise ComputationError(f"{self.setup.label}: the residuals are not finite")
        return r

    def residuals(self, z) -> np.ndarray:
        """Weighted residuals at fit coordinates ``z`` (raises if the model cannot be evaluated)."""
        r = self.residuals_of(self.curves(self.values_at(z)))
        if self._penalty is None:
            self._penalty = max(_PENALTY, 1e3 * math.sqrt(float(r @ r) / r.size))
        return r

    def safe_residuals(self, z) -> np.ndarray:
        """:meth:`residuals`, or a constant vector far above every residual seen (the optimizer's
        trial outside the region the model covers, e.g. a fit that heats instead of cooling).
        EvaluationLimit passes through."""
        try:
            return self.residuals(z)
        except EvaluationLimit:
            raise
        except (ValueError, ComputationError, ZeroDivisionError, FloatingPointError, OverflowError) as err:
            self.n_failures += 1
            self.last_failure = str(err)
            return np.full(self.n_points, self._penalty or _PENALTY)

    def measured_rows(self) -> dict:
        """Indices into the data's times of each fitted series' measured points (residual order)."""
        return dict(zip(self.series, self._rows))

    def series_slices(self) -> dict:
        """Slice of each series in the residual vector."""
        out, start = {}, 0
        for name, rows in zip(self.series, self._rows):
            out[name] = slice(start, start + rows.size)
            start += rows.size
        return out

    def restricted(self, mask, values=None) -> "CoolingProblem":
        """The same problem on the data rows selected by ``mask`` (a held-out split)."""
        sub = self.data.rows(mask)
        vals = dict(self.values if values is None else values)
        out = CoolingProblem(sub, self.setup, self.free, vals, bounds=self.bounds, series=self.series,
                             rtol=self.rtol, atol=self.atol)
        out.table = self.table
        return out


#: the smallest residual of a trial the model cannot evaluate (raised to 1e3 times the rms of the
#: first evaluated residuals, so that a failing trial is never better than an evaluated one)
_PENALTY = 1e6
