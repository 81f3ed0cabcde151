"""Homogeneous cooling: Haff's closed form (level 0) or an ODE through scipy (level 1).

docs/design.md section 2: a model whose dissipation is dTheta/dt = -B Theta^{3/2} with a fixed B
(classical KT, Model I or a fit, constant e) is evaluated in closed form,
    Theta(t) = Theta_0 / (1 + B sqrt(Theta_0) t / 2)^2                        (Haff's law);
anything else (e(v), Model II) is integrated by ``scipy.integrate.solve_ivp``; a model with
Sonine cumulants (``model.n_cumulants`` > 0, closures.sonine_model) adds them to the ODE's state.

The ODE is written in u = Theta_T^{-1/2} (and lam = Theta_R/(q Theta_T) for Model II).
Under Haff's law u grows linearly in t and lam tends to a constant, so an adaptive
integrator takes steps that grow with t and covers many decades of cooling in a few
dozen steps; the temperatures u^{-2} and q lam u^{-2} stay positive by construction.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from closures.errors import ComputationError

LEVEL_CLOSED_FORM = "closed-form"
LEVEL_ODE = "ode"


@dataclass
class CoolingResult:
    """A homogeneous cooling curve, SI units.

    ``theta_r`` is the evolved rotational temperature for Model II, the implied
    q lam Theta_T for Model I (not evolved: lam is fixed), and zero for models without
    rotation. ``e_eff`` is the effective restitution along the curve, ``lam`` =
    Theta_R/(q Theta_T). ``level`` is ``"closed-form"`` (Haff) or ``"ode"``. ``cumulants``:
    for a model with Sonine cumulants, their values along the curve (one row each:
    a20, a02, a11, a_cw), else None.
    """

    t: np.ndarray
    theta_t: np.ndarray
    theta_r: np.ndarray
    e_eff: np.ndarray
    lam: np.ndarray
    level: str
    model_name: str
    info: dict = field(default_factory=dict)
    cumulants: np.ndarray | None = None


def _check_time(name, value):
    v = float(value)
    if not math.isfinite(v) or v <= 0:
        raise ValueError(f"{name} must be finite and > 0 (s), got {value!r}")
    return v


def _time_grid(t_end, t_eval):
    if t_eval is None:
        return np.concatenate(([0.0], np.geomspace(1e-6 * t_end, t_end, 300)))
    t = np.asarray(t_eval, dtype=float).ravel()
    if t.size == 0 or not np.all(np.isfinite(t)) or t.min() < 0 or t.max() > t_end * (1 + 1e-12):
        raise ValueError(f"t_eval must hold finite times in [0, t_end={t_end:g}] s")
    if np.any(np.diff(t) < 0):
        raise ValueError("t_eval must be sorted in increasing order")
    return t


def haff(theta0, b, t):
    """Exact solution of dTheta/dt = -b Theta^{3/2}: Theta_0 / (1 + b sqrt(Theta_0) t/2)^2."""
    return theta0 / (1.0 + 0.5 * b * math.sqrt(theta0) * np.asarray(t, float)) ** 2


def implied_theta_r(model, theta_t):
    """The rotational temperature [m^2/s^2] a model without an evolved Theta_R implies at
    ``theta_t``: Model I's q lam Theta_T (lam constant, or a function of Theta_T with the exact
    closure and e(v)); zero for models without rotation (classical KT, the e_eff fits)."""
    th = np.asarray(theta_t, float)
    if not hasattr(model, "lam_at"):
        return np.zeros_like(th)
    return model.particles.q * np.asarray(model.lam_at(th), float) * th


def rotational_temperature(model, theta_t, theta_r=None):
    """Theta_R [m^2/s^2] of a state: the evolved ``theta_r`` (Model II), else
    :func:`implied_theta_r` (Model I's q lam Theta_T, zero without rotation)."""
    if model.carries_rotation:
        return np.asarray(theta_r, float)
    return implied_theta_r(model, theta_t)


def _initial_theta_r(model, theta_t0, theta_r0):
    if isinstance(theta_r0, str):
        if theta_r0 != "equilibrium":
            raise ValueError(f"theta_r0 must be a temperature (m^2/s^2) or 'equilibrium', got {theta_r0!r}")
        return float(model.equilibrium_theta_r(theta_t0))
    v = float(theta_r0)
    if not math.isfinite(v) or v < 0:
        raise ValueError(f"theta_r0 must be finite and >= 0 (m^2/s^2), got {theta_r0!r}")
    return v


def cool(model, phi, theta_t0, t_end, theta_r0="equilibrium", t_eval=None, *,
         force_ode=False, method="DOP853", rtol=1e-11, atol=1e-13, cumulants0=None):
    """Cool a homogeneous gas from ``theta_t0`` [m^2/s^2] for ``t_end`` [s].

    Parameters
    ----------
    model : a closures model (ClassicalKT, ModelI, ModelII, JenkinsZhang, ...).
    phi : solid (area in 2D) fraction in (0, packing).
    theta_r0 : initial rotational temperature [m^2/s^2] or ``"equilibrium"`` (Gamma_R = 0,
        the lam of Model I). Used by Model II only.
    t_eval : times [s] in [0, t_end] to report; default 0 and 300 log-spaced times.
    force_ode : integrate the ODE even where Haff's closed form is exact (for checks).
    method, rtol, atol : passed to ``solve_ivp`` (rtol/atol apply to u/u0 and lam).
    cumulants0 : initial Sonine cumulants (a20, a02, a11, a_cw) of a model that carries them
        (default 0: a Maxwellian start); refused for other models.

    Returns a :class:`CoolingResult` whose ``level`` says which level was used.
    """
    theta_t0 = float(theta_t0)
    if not math.isfinite(theta_t0) or theta_t0 <= 0:
        raise ValueError(f"theta_t0 must be finite and > 0 (m^2/s^2), got {theta_t0!r}")
    t_end = _check_time("t_end", t_end)
    t = _time_grid(t_end, t_eval)
    q = model.particles.q
    model.rates(phi, theta_t0, theta_t0)  # validates phi before any work
    th_r0 = _initial_theta_r(model, theta_t0, theta_r0) if model.carries_rotation else 0.0
    n_cum = getattr(model, "n_cumulants", 0)
    if cumulants0 is not None and not n_cum:
        raise ValueError(f"cumulants0 is only for a model with Sonine cumulants, not {model.name}")
    if n_cum:
        a0 = np.zeros(n_cum) if cumulants0 is None else np.asarray(cumulants0, float)
        model.cumulant_rates(phi, theta_t0, th_r0, a0)  # validates theta_r0 and the cumulants

    start = time.perf_counter()
    b = None if (force_ode or n_cum) else model.haff_coefficient(phi)
    info = {}
    cum = None
    if n_cum:
        theta_t, lam_ode, cum, info = _integrate_cumulants(model, phi, theta_t0, th_r0, a0, t,
                                                           method, rtol, atol)
        level = LEVEL_ODE
    elif b is not None:
        _check_heating(model, b)
        theta_t = haff(theta_t0, b, t)
        level = LEVEL_CLOSED_FORM
        info["haff_b"] = b
    else:
        theta_t, lam_ode, info = _integrate(model, phi, theta_t0, th_r0, t, method, rtol, atol)
        level = LEVEL_ODE
    info["wall_time_s"] = time.perf_counter() - start

    if model.carries_rotation:
        lam = lam_ode
        theta_r = q * lam * theta_t
    else:
        # Model I's lam (constant, or a function of Theta_T with the exact closure and e(v));
        # zero for models without rotation (implied_theta_r)
        lam = (np.asarray(model.lam_at(theta_t), float) if hasattr(model, "lam_at")
               else np.zeros_like(theta_t))
        theta_r = q * lam * theta_t
    if n_cum:
        e_eff = model.cumulant_effective_restitution(phi, theta_t, theta_r, cum)
    else:
        e_eff = np.asarray(model.effective_restitution(theta_t, theta_r), dtype=float) * np.ones_like(theta_t)
    return CoolingResult(t=t, theta_t=theta_t, theta_r=theta_r, e_eff=e_eff, lam=lam,
                         level=level, model_name=model.name, info=info, cumulants=cum)


def _integrate_cumulants(model, phi, theta_t0, theta_r0, a0, t, method, rtol, atol):
    """The ODE of a model with Sonine cumulants in (u/u0, lam, cumulants) (closures.sonine_model)."""
    q = model.particles.q
    u0 = theta_t0 ** -0.5
    phi = float(model.check_phi(phi))
    rates = model.cumulant_rate_function(phi)
    n = a0.size

    def rhs(_t, y):
        u = y[0] * u0
        th_t = 1.0 / (u * u)
        lam = max(y[1], 1e-300)
        r = rates(th_t, q * lam * th_t, y[2:])
        return [-0.5 * u ** 3 * r[0] / u0, (r[1] / q - lam * r[0]) / th_t, *r[2:2 + n]]

    y0 = [1.0, theta_r0 / (q * theta_t0), *a0]
    sol = solve_ivp(rhs, (0.0, float(t[-1])), y0, method=method, t_eval=t, rtol=rtol, atol=atol)
    if not sol.success:
        raise ComputationError(f"homogeneous cooling ODE failed ({method}, rtol {rtol:g}): {sol.message}")
    theta_t = 1.0 / (sol.y[0] * u0) ** 2
    info = {"method": method, "nfev": int(sol.nfev), "rtol": rtol, "atol": atol, "steps": int(sol.t.size)}
    return theta_t, sol.y[1], sol.y[2:], info


def _check_heating(model, b):
    if b <= 0:
        e_eff = model.effective_restitution(1.0)
        raise ValueError(f"{model.name}: e_eff = {float(e_eff):.4f} >= 1 at mu = {model.friction.mu:g}, "
                         "so the model heats instead of cooling; the fit is outside its range of mu")


def _fast_rates(model, phi):
    """The model's compiled scalar kernel at fixed phi (a few times faster per call than the
    numpy path in the ODE's inner loop)."""
    from closures.kernels import homogeneous_rates

    args = model.kernel_args()
    coef = float(model.collision_coefficient(float(phi)))
    return lambda theta_t, theta_r=0.0: homogeneous_rates(theta_t, theta_r, coef, args)


def _integrate(model, phi, theta_t0, theta_r0, t, method, rtol, atol):
    q = model.particles.q
    u0 = theta_t0 ** -0.5
    rot = model.carries_rotation
    rates = _fast_rates(model, phi)

    def rhs(_t, y):
        u = y[0] * u0
        th_t = 1.0 / (u * u)
        if rot:
            lam = max(y[1], 0.0)  # an overshoot below 0 by round-off must not reach sqrt
            dth_t, dth_r = rates(th_t, q * lam * th_t)
            return [-0.5 * u ** 3 * dth_t / u0, (dth_r / q - lam * dth_t) / th_t]
        dth_t, _ = rates(th_t)
        return [-0.5 * u ** 3 * dth_t / u0]

    y0 = [1.0, theta_r0 / (q * theta_t0)] if rot else [1.0]
    sol = solve_ivp(rhs, (0.0, float(t[-1])), y0, method=method, t_eval=t, rtol=rtol, atol=atol)
    if not sol.success:
        raise ComputationError(f"homogeneous cooling ODE failed ({method}, rtol {rtol:g}): {sol.message}")
    theta_t = 1.0 / (sol.y[0] * u0) ** 2
    lam = sol.y[1] if rot else None
    info = {"method": method, "nfev": int(sol.nfev), "rtol": rtol, "atol": atol,
            "steps": int(sol.t.size)}
    return theta_t, lam, info
