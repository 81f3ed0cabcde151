"""Weighted least squares of a :class:`~continuum.fit.problem.CoolingProblem` and its uncertainty.

Estimate: z* minimises chi^2(z) = sum_i r_i(z)^2, r_i = (y_i - m_i(z))/sigma_i, by
``scipy.optimize.least_squares`` (trust-region reflective, bounds = the closures' domains in fit
coordinates z, finite-difference Jacobian). A series without given sigma has sigma_i = s_k |y_i|
(constant relative error); s_k^2 = RSS_k / (n_k - p n_k/n) is estimated from its residuals and the
fit repeated with these weights (two passes when several series are weighted against each other).

Uncertainty, with J the weighted Jacobian dr/dz at z* (central differences) and its singular
value decomposition J = U S V^T:

* covariance C_z = V S^-2 V^T (Gauss-Newton); in SI, C = D C_z D with D = diag(dp/dz);
* Wald interval z*_j -+ q sqrt(C_z,jj), q = 1.96 (sigma given) or Student's t_{0.975, n-p}
  (a noise scale estimated), mapped to SI through p(z) (asymmetric for a log coordinate);
* profile likelihood: chi^2_prof(z_j) = min over the other free z of chi^2; the interval is where
  chi^2_prof - chi^2_min <= q^2 (the likelihood-ratio test, chi^2_1 or F_{1,n-p}), found by
  stepping out from z*_j in the signed root sqrt(chi^2_prof - chi^2_min), which is linear in
  z_j for a linear model, and interpolating at q;
* the combinations the data cannot separate: the right singular vectors v_k of J; the standard
  deviation of v_k . z is 1/s_k. A combination with 1/s_k > :data:`UNDETERMINED_STD` (an
  uncertainty of order one in ln p or in a dimensionless parameter) is undetermined, one with
  1/s_k > :data:`POOR_STD` poorly determined.

A parameter's status: ``determined`` when both ends of its interval are set by the data;
``upper limit only`` / ``lower limit only`` when one end is a physical bound or lies beyond the
profile's search range (|z - z*| > :data:`PROFILE_SPAN`, or a search end of
continuum.fit.problem); ``undetermined`` when neither end is set by the data, or (Wald only) when
its standard deviation exceeds UNDETERMINED_STD; ``model inadequate`` or ``not converged`` (below)
whatever the intervals.

Goodness of fit (every fitted series with given sigma): chi^2 against the chi^2 distribution
with n - p degrees of freedom. Its upper tail P(X >= chi^2) < :data:`GOF_P` = 1e-3 means the model
(with its fixed parameters) cannot describe the data within their sigma: a correct model is
flagged in one fit in a thousand, and at n = 40, p = 4 a misfit of chi^2/dof > 1.9 (a Birge ratio
above 1.37) is. Such a fit is reported "model inadequate": the covariance is scaled by the Birge
factor R^2 = chi^2/(n - p) (the noise scale estimated from the residuals, as for a series without
sigma, with Student's t_{0.975, n-p}; the profile threshold scales alike; ``profile="auto"``
does not profile it), no parameter or combination is called "determined", and a warning says so. The lower tail P(X <= chi^2) < GOF_P
means the sigma overstate the noise (intervals too wide; warned, not changed). With a noise scale
estimated chi^2 is n - p by construction and not tested.

A model with Sonine cumulants (model-ii-sonine) and a free collision parameter: its Monte Carlo
table depends on e, mu, beta0 and costs about a second to sample. The optimizer holds it fixed
(CoolingProblem.freeze_table) and it is re-sampled at each optimum until the collision parameters
move by at most TABLE_TOL (a fixed-point iteration, usually two or three tables); the fixed
point misses the table's own derivative, so the Jacobian of the uncertainty samples a table per
trial, and a Gauss-Newton step with it is taken when larger than TABLE_STEP_SD standard deviations
(``optimizer["table_step_sd"]`` reports it).

Bounds on the work: the optimizer runs within FIT_SOLVES_PER_PARAMETER (p + 1) model evaluations
and FIT_SECONDS, each profile within PROFILE_SOLVES_PER_PARAMETER (p + 1) and PROFILE_SECONDS
(half per direction). The optimizer stopped by its bound keeps the best point it evaluated and
says so (warning; statuses "not converged"); a profile stopped by its bound leaves that end open
("evaluation limit").

Information criteria (n points, k the number of determined combinations plus the estimated noise
scales, -2 ln L the Gaussian log-likelihood at z* with the MLE noise scales):
AIC = -2 ln L + 2k, AICc = AIC + 2k(k+1)/(n-k-1) (undefined, None, when n - k - 1 <= 0),
BIC = -2 ln L + k ln n. :meth:`FitResult.summary` writes every undefined or non-finite number as
None (JSON null).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy import stats
from scipy.optimize import least_squares

from closures.errors import ComputationError

from .problem import CoolingProblem, EvaluationLimit

#: a combination (or parameter) with a standard deviation above this in fit coordinates is poorly determined
POOR_STD = 0.05
#: ... and above this undetermined (an uncertainty of order one in ln p or a dimensionless parameter)
UNDETERMINED_STD = 1.0
#: the profile likelihood searches up to this far from the optimum in fit coordinates
PROFILE_SPAN = 7.0
#: relative finite-difference step of the optimizer's Jacobian (the ODE runs at rtol 1e-10)
DIFF_STEP = 1e-6
#: step of the central-difference Jacobian at the optimum, relative to max(1, |z|)
CENTRAL_STEP = 1e-5
PROFILE_MODES = ("auto", "all", "none")
#: a cumulant model's Sonine table is held fixed during an optimisation and re-sampled at its
#: optimum until the collision parameters move by at most TABLE_TOL in fit coordinates, at most
#: MAX_TABLES times (a fixed-point iteration: the table carries about a tenth of the curve's
#: sensitivity to e, 6e-4 of 6.5e-3 per 1e-3 in e on the reference case, so each re-sampling
#: shrinks the error about tenfold)
TABLE_TOL = 2e-4
MAX_TABLES = 6
#: ... then a Gauss-Newton step with the full Jacobian (each trial its own table) is taken when
#: it is larger than this many standard deviations
TABLE_STEP_SD = 0.05
#: tolerance (ftol, xtol, gtol) of the inner fits of a profile
PROFILE_TOL = 1e-4
#: a fit whose chi^2 has a tail probability below this is "model inadequate" (or has sigma too large)
GOF_P = 1e-3
#: model evaluations of the optimizer per free parameter (+ 1), and its wall-time bound [s]
FIT_SOLVES_PER_PARAMETER = 300
FIT_SECONDS = 120.0
#: model evaluations of one profile per free parameter (+ 1), and its wall-time bound [s]
PROFILE_SOLVES_PER_PARAMETER = 200
PROFILE_SECONDS = 30.0
#: the status the optimizer's info carries when it stopped at its evaluation bound
LIMIT_STATUS = -10
INADEQUATE = "model inadequate"
NOT_CONVERGED = "not converged"


@dataclass
class ParameterEstimate:
    """A fitted parameter in SI: value, standard deviation (delta method), intervals, status."""

    name: str
    unit: str
    value: float
    std: float
    ci95: tuple
    ci95_wald: tuple
    ci95_profile: tuple | None
    method: str
    status: str
    coordinate: str
    bounds: tuple
    at_bound: bool = False

    @property
    def determined(self) -> bool:
        return self.status == "determined"

    def covers(self, truth: float) -> bool:
        """True when ``truth`` lies inside :attr:`ci95` (a None end is unbounded)."""
        lo, hi = self.ci95
        return (lo is None or truth >= lo) and (hi is None or truth <= hi)

    def as_dict(self) -> dict:
        return {"value": self.value, "ci95": list(self.ci95), "unit": self.unit, "std": self.std,
                "status": self.status, "determined": self.determined, "interval_method": self.method,
                "ci95_wald": list(self.ci95_wald),
                "ci95_profile": None if self.ci95_profile is None else list(self.ci95_profile),
                "fit_coordinate": self.coordinate, "bounds": list(self.bounds), "at_bound": self.at_bound}


@dataclass
class Combination:
    """A direction v of the fit coordinates and the standard deviation 1/s of v . z."""

    std: float
    vector: dict
    status: str

    @property
    def text(self) -> str:
        terms = sorted(((c, n) for n, c in self.vector.items() if abs(c) >= 0.1), key=lambda t: -abs(t[0]))
        if terms and terms[0][0] < 0:
            terms = [(-c, n) for c, n in terms]
        return " ".join(f"{'+' if c >= 0 else '-'} {abs(c):.2f} {n}" for c, n in terms).lstrip("+ ")

    def as_dict(self) -> dict:
        return {"combination": self.text, "std": self.std, "status": self.status, "vector": self.vector}


@dataclass
class Profile:
    """chi^2_prof(z_j) - chi^2_min along parameter ``name`` (``values`` in SI)."""

    name: str
    values: np.ndarray
    delta_chi2: np.ndarray
    threshold: float
    ends: tuple  # (kind, kind) for the lower and upper end: "data", "bound", "search limit"
    interval: tuple

    def as_dict(self) -> dict:
        return {"values": self.values, "delta_chi2": self.delta_chi2, "threshold": self.threshold,
                "ends": list(self.ends), "ci95": list(self.interval)}


@dataclass
class FitResult:
    """The outcome of :func:`fit_problem` (all SI; ``z``, ``cov_z`` in fit coordinates)."""

    problem: CoolingProblem
    z: np.ndarray
    values: dict
    parameters: dict
    cov_z: np.ndarray
    cov: np.ndarray
    singular_values: np.ndarray
    combinations: list
    chi2: float
    n: int
    k: int
    k_effective: int
    minus2_loglike: float
    aic: float
    aicc: float
    bic: float
    quantile: float
    noise: dict
    residuals: np.ndarray
    optimizer: dict
    profiles: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)
    #: the chi^2 test of the module docstring (verdict "adequate", "model inadequate", ...)
    goodness: dict = field(default_factory=dict)
    #: the factor applied to the covariance: R^2 = chi^2/(n - p) when "model inadequate", else 1
    inflation: float = 1.0
    #: False when the optimizer stopped at a bound before converging
    converged: bool = True
    #: the weighted Jacobian dr/dz at z (central differences; n x p)
    jacobian: np.ndarray | None = None

    @property
    def free(self):
        return self.problem.free

    @property
    def correlation(self) -> np.ndarray:
        d = np.sqrt(np.diag(self.cov_z))
        with np.errstate(invalid="ignore", divide="ignore"):
            return self.cov_z / np.outer(d, d)

    def wald_ci(self, name, level=0.95):
        """The Wald interval of ``name`` at confidence ``level`` (SI, clipped to its domain)."""
        j = self.free.index(name)
        q = _quantile(level, self.problem, self.n, self.inflation > 1.0)
        return wald_interval(self.problem, j, self.z[j], math.sqrt(self.cov_z[j, j]), q)[0]

    def set_covariance(self, cov_z):
        """Replace the covariance of the fitted z by ``cov_z`` (e.g. with a forward model's noise
        added), with what reads it: the values' covariance and the factorisation
        C_z = inflation V S^-2 V^T of the bands and the Mahalanobis distance."""
        self.cov_z = cov_z
        w, v = np.linalg.eigh(cov_z / self.inflation)
        self.singular_values, self._vt = 1.0 / np.sqrt(np.maximum(w, 1e-300)), v.T
        d = np.array([self.problem.params[n].dvalue_dz(zj) for n, zj in zip(self.free, self.z)])
        self.cov = cov_z * np.outer(d, d)

    def mahalanobis(self, truth: dict) -> float:
        """(z* - z_true)^T C_z^-1 (z* - z_true): chi^2 with p degrees of freedom if the fit is right."""
        zt = np.array([self.problem.params[n].to_z(truth[n]) for n in self.free])
        d = self.z - zt
        v = self._vt @ d
        return float(np.sum((self.singular_values * v) ** 2)) / self.inflation

    def band(self, t, level=0.95) -> dict:
        """Fitted curves at ``t`` [s] with a pointwise confidence band (delta method in ln m):
        ``{series: (m, lo, hi)}``; m exp(-+ q sd) with sd^2 = g^T C_z g, g = d ln m / dz (NaN
        where a neighbouring curve cannot be evaluated)."""
        prob = self.problem
        t = np.asarray(t, float)
        q = _quantile(level, prob, self.n, self.inflation > 1.0)
        base = prob.curves(self.values, t)
        grads = {s: [] for s in prob.series}
        for j in range(len(self.z)):
            (zp, zm, span) = _central_points(prob, self.z, j)
            try:
                cp, cm = prob.curves(prob.values_at(zp), t), prob.curves(prob.values_at(zm), t)
            except EvaluationLimit:
                raise
            except (ValueError, ComputationError):
                cp = cm = {s: np.full(t.shape, np.nan) for s in prob.series}
            for s in prob.series:
                with np.errstate(divide="ignore", invalid="ignore"):
                    grads[s].append((np.log(cp[s]) - np.log(cm[s])) / span)
        out = {}
        for s in prob.series:
            g = np.array(grads[s]).T  # (len(t), p)
            with np.errstate(over="ignore", invalid="ignore"):  # an undetermined direction: an infinite band
                sd = np.sqrt(self.inflation * np.sum((g @ self._vt.T / self.singular_values) ** 2, axis=1))
                out[s] = (base[s], base[s] * np.exp(-q * sd), base[s] * np.exp(q * sd))
        return out

    def summary(self) -> dict:
        """The JSON-ready report (cases.fit adds the comparison and provenance); every undefined
        or non-finite number is None."""
        prob = self.problem
        names = list(self.free)
        fixed = {k: v for k, v in prob.values.items() if k not in self.free}
        return jsonable({
            "model": prob.setup.model, "restitution": prob.setup.restitution, "level": prob.level,
            "series": list(prob.series),
            "parameters": {n: self.parameters[n].as_dict() for n in names},
            "fixed": fixed,
            "covariance": {"names": names, "units": [prob.params[n].unit for n in names],
                           "matrix_si": self.cov, "correlation": self.correlation,
                           "fit_coordinates": [prob.params[n].coordinate for n in names],
                           "matrix_fit_coordinates": self.cov_z},
            "identifiability": {"singular_values": self.singular_values,
                                "combinations": [c.as_dict() for c in self.combinations],
                                "poor_std": POOR_STD, "undetermined_std": UNDETERMINED_STD},
            "criterion": {"chi2": self.chi2, "n_points": self.n, "n_free": len(names), "k": self.k,
                          "k_effective": self.k_effective, "minus2_loglike": self.minus2_loglike,
                          "aic": self.aic, "aicc": self.aicc, "bic": self.bic},
            "noise": self.noise,
            "quantile": self.quantile,
            "goodness_of_fit": self.goodness,
            "covariance_inflation": self.inflation,
            "converged": self.converged,
            "profiles": {n: p.as_dict() for n, p in self.profiles.items()},
            "optimizer": self.optimizer,
            "warnings": self.warnings,
        })


def jsonable(obj):
    """``obj`` with numpy arrays and scalars as lists and floats, tuples as lists, and every
    non-finite float (an undefined AICc, an infinite interval end) as None."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def _quantile(level, problem, n, inflated=False):
    p = len(problem.free)
    a = 0.5 + 0.5 * level
    if inflated or any(s is not None for s in problem.noise_scale.values()):
        return float(stats.t.ppf(a, n - p))
    return float(stats.norm.ppf(a))


def _central_points(prob, z, j):
    h = CENTRAL_STEP * max(1.0, abs(z[j]))
    lo, hi = prob.z_lower[j], prob.z_upper[j]
    zp, zm = z.copy(), z.copy()
    up = z[j] + h
    down = z[j] - h
    par = prob.params[prob.free[j]]
    if par.inside(up, lo, hi) < up:  # at the upper end: one-sided backwards
        up, down = z[j], z[j] - h
    elif par.inside(down, lo, hi) > down:
        up, down = z[j] + h, z[j]
    zp[j], zm[j] = up, down
    return zp, zm, up - down


def _jacobian(prob, z):
    """Central-difference weighted Jacobian dr/dz at z (one-sided at a bound); a column whose
    neighbouring points cannot be evaluated is 0 (that direction counts as undetermined)."""
    cols = []
    for j in range(len(z)):
        zp, zm, span = _central_points(prob, z, j)
        try:
            col = (prob.residuals(zp) - prob.residuals(zm)) / span
        except EvaluationLimit:
            raise
        except (ValueError, ComputationError):
            col = np.zeros(prob.n_points)
        cols.append(col if np.all(np.isfinite(col)) else np.zeros(prob.n_points))
    return np.array(cols).T


def _optimize(prob, z0, fixed=None, tol=1e-10, max_nfev=None, keep_best=True):
    """least_squares over the free coordinates (``fixed``: {index: z} held constant).

    At the bound of an enclosing :meth:`CoolingProblem.limit` block: with ``keep_best`` the best
    point evaluated so far is returned with status LIMIT_STATUS, else EvaluationLimit propagates."""
    fixed = fixed or {}
    idx = [j for j in range(len(z0)) if j not in fixed]
    full = np.array(z0, float)
    for j, v in fixed.items():
        full[j] = v
    best = {"chi2": math.inf, "z": None, "r": None, "calls": 0}

    def fun(x):
        zz = full.copy()
        zz[idx] = x
        best["calls"] += 1
        r = prob.safe_residuals(zz)
        c = float(r @ r)
        if c < best["chi2"]:
            best.update(chi2=c, z=zz, r=r)
        return r

    if not idx:
        r = fun(np.array([]))
        return full, r, {"nfev": 1, "njev": 0, "status": 1, "message": "no free coordinate"}
    lo, hi = prob.z_lower[idx], prob.z_upper[idx]
    x0 = np.array([prob.params[prob.free[j]].inside(full[j], prob.z_lower[j], prob.z_upper[j]) for j in idx])
    try:
        sol = least_squares(fun, x0, bounds=(lo, hi), method="trf", x_scale="jac", diff_step=DIFF_STEP,
                            ftol=tol, xtol=tol, gtol=tol, max_nfev=max_nfev or 100 * (len(idx) + 1))
    except EvaluationLimit as stop:
        if not keep_best or best["z"] is None:
            raise
        return best["z"].copy(), best["r"], {"nfev": best["calls"], "njev": 0, "status": LIMIT_STATUS,
                                             "message": str(stop)}
    full[idx] = sol.x
    return full, sol.fun, {"nfev": int(sol.nfev), "njev": int(sol.njev or 0), "status": int(sol.status),
                           "message": str(sol.message)}


def _estimate_noise(prob, r):
    """Set the noise scale of every series without given sigma from its residuals (dof-corrected)."""
    n, p = prob.n_points, len(prob.free)
    changed = False
    for name, sl in prob.series_slices().items():
        s_old = prob.noise_scale[name]
        if s_old is None:
            continue
        nk = sl.stop - sl.start
        rss = float(np.sum(r[sl] ** 2)) * s_old ** 2  # in relative units
        dof = nk - p * nk / n
        prob.noise_scale[name] = math.sqrt(rss / dof) if rss > 0 else s_old
        changed = changed or abs(prob.noise_scale[name] / s_old - 1.0) > 1e-3
    return changed


def fit_problem(prob: CoolingProblem, *, profile="auto", z0=None, progress=None, max_solves=None,
                max_seconds=None) -> FitResult:
    """Fit ``prob`` (module docstring) and estimate the uncertainty of every free parameter.

    ``profile``: ``"auto"`` profiles the poorly determined parameters (Wald standard deviation
    above POOR_STD in fit coordinates, a Wald interval that reaches a bound or search end, or a
    share in an undetermined combination) unless the model is inadequate (the likelihood whose
    shape a profile refines is then not the data's: Birge-widened Wald intervals only), ``"all"``
    every free parameter, ``"none"`` none (Wald only).
    ``progress``: a callable that receives a line of text after each profile (e.g. ``print``).
    ``max_solves``, ``max_seconds``: the optimizer's bound (default FIT_SOLVES_PER_PARAMETER
    (p + 1) model evaluations, FIT_SECONDS). Raises ValueError if the model cannot be evaluated
    at the initial values (bad input), ComputationError if no evaluable parameter set is found.
    """
    if profile not in PROFILE_MODES:
        raise ValueError(f"profile must be one of {PROFILE_MODES}, got {profile!r}")
    start = time.perf_counter()
    solves0 = prob.n_solves
    p = len(prob.free)
    z = prob.z0 if z0 is None else np.asarray(z0, float)
    try:
        prob.residuals(z)
    except ValueError as err:
        raise ValueError(f"the model cannot be evaluated at the initial values: {err}") from None
    except ComputationError as err:
        raise ComputationError(f"{prob.setup.label}: the model cannot be evaluated at the initial values: "
                               f"{err}") from None
    nfev = njev = 0
    passes = 0
    warnings = []
    budget = int(max_solves or FIT_SOLVES_PER_PARAMETER * (p + 1))
    seconds = float(max_seconds or FIT_SECONDS)
    follow = prob.table_follows_parameters
    collision = [j for j, name in enumerate(prob.free) if name not in ("theta_t0", "theta_r0", "phi")]
    tables = 0
    with prob.limit(budget, seconds, "the fit"):
        for _ in range(MAX_TABLES if follow else 1):
            if follow:
                prob.freeze_table(prob.values_at(z))
                tables += 1
            z_table = np.array(z, float)
            for passes in range(1, 4):
                z, r, info = _optimize(prob, z)
                nfev += info["nfev"]
                njev += info["njev"]
                if info["status"] == LIMIT_STATUS:
                    break
                n_weighted = sum(s is not None for s in prob.noise_scale.values())
                changed = _estimate_noise(prob, r) if n_weighted else False
                if not changed or (n_weighted == 1 and len(prob.series) == 1):
                    break
            moved = float(np.max(np.abs(z[collision] - z_table[collision]))) if follow else 0.0
            if info["status"] == LIMIT_STATUS or moved <= TABLE_TOL:
                break
        if follow:
            if moved > TABLE_TOL:
                warnings.append(f"the Sonine table was re-sampled {tables} times and the collision parameters "
                                f"still moved by {moved:.2g} (> {TABLE_TOL:g}) at the last: the fit is not yet "
                                "consistent with its own table")
            prob.table = None  # from here every trial samples its own table (the Jacobian sees it)
    try:
        prob.residuals(z)
    except (ValueError, ComputationError):
        raise ComputationError(f"{prob.setup.label}: no parameter set near the initial values can be "
                               f"evaluated ({prob.last_failure})") from None
    converged = info["status"] > 0
    if info["status"] == LIMIT_STATUS:
        warnings.append(f"the optimizer {info['message']} before converging: the values are the best point "
                        "found, not an optimum, and their intervals are not trustworthy")
    elif info["status"] <= 0:
        warnings.append(f"the optimizer stopped without converging ({info['message']}): the values are the "
                        "best point found, not an optimum, and their intervals are not trustworthy")
    fit_time = time.perf_counter() - start
    fit_solves = prob.n_solves - solves0
    result = _uncertainty(prob, z, profile, warnings, progress, converged=converged)
    table_step = None
    if follow:
        # the fixed point of the frozen-table fits misses the table's own derivative: one
        # Gauss-Newton step with the full Jacobian, taken when it exceeds TABLE_STEP_SD
        step = -np.linalg.pinv(result.jacobian) @ result.residuals
        sd = np.sqrt(np.diag(result.cov_z))
        table_step = float(np.max(np.abs(step) / sd))
        if table_step > TABLE_STEP_SD:
            z2 = np.clip(z + step, prob.z_lower, prob.z_upper)
            r2 = prob.safe_residuals(z2)
            if float(r2 @ r2) < result.chi2:
                result = _uncertainty(prob, z2, profile, warnings, progress, converged=converged)
    result.optimizer = {"method": "scipy.optimize.least_squares (trf)", "nfev": nfev, "njev": njev,
                        "passes": passes, "status": info["status"], "message": info["message"],
                        "converged": converged, "max_solves": budget, "max_seconds": seconds,
                        "ode_solves": fit_solves, "wall_time_s": fit_time,
                        "solve_time_s": prob.solve_time, "failed_evaluations": prob.n_failures,
                        "last_failure": prob.last_failure or None,
                        "level": prob.level, "total_solves": prob.n_solves, "sonine_tables": tables,
                        "table_step_sd": table_step,
                        "total_wall_time_s": time.perf_counter() - start}
    return result


def _goodness(prob, chi2, n, p):
    """The chi^2 test of the module docstring: {"verdict", "chi2", "dof", "p_upper", "p_lower",
    "birge_ratio", "threshold", "tested"}."""
    dof = n - p
    out = {"tested": False, "chi2": chi2, "dof": dof, "p_upper": None, "p_lower": None,
           "birge_ratio": math.sqrt(chi2 / dof) if dof > 0 else None, "threshold": GOF_P}
    if any(s is not None for s in prob.noise_scale.values()):
        out["verdict"] = "not tested (noise level estimated from the residuals)"
        return out
    out.update(tested=True, p_upper=float(stats.chi2.sf(chi2, dof)), p_lower=float(stats.chi2.cdf(chi2, dof)))
    out["verdict"] = (INADEQUATE if out["p_upper"] < GOF_P else
                      "sigma overestimated" if out["p_lower"] < GOF_P else "adequate")
    return out


def _dof(k):
    return f"{k} degree{'' if k == 1 else 's'} of freedom"


def _p_text(v):
    return "< 1e-300" if v == 0 else f"= {v:.2g}"


def _uncertainty(prob, z, profile, warnings, progress=None, restarts=2, converged=True):
    r = prob.residuals(z)
    jac = _jacobian(prob, z)
    u, s, vt = np.linalg.svd(jac, full_matrices=False)
    s = np.maximum(s, s[0] * 1e-14 if s.size and s[0] > 0 else 1e-300)
    n, p = prob.n_points, len(z)
    chi2 = float(r @ r)
    goodness = _goodness(prob, chi2, n, p)
    inadequate = goodness["verdict"] == INADEQUATE
    inflation = chi2 / (n - p) if inadequate else 1.0
    warnings = [w for w in warnings if not w.startswith(("model inadequate", "chi2 ="))]
    if inadequate:
        warnings.append(f"model inadequate: chi2 = {chi2:.6g} for {_dof(n - p)} (p "
                        f"{_p_text(goodness['p_upper'])} < {GOF_P:g}): {prob.setup.label} with these fixed "
                        f"parameters cannot describe the data within their sigma (or the optimizer stopped in a local "
                        f"minimum: try other initial values); the intervals are widened by the Birge ratio "
                        f"sqrt(chi2/dof) = {math.sqrt(inflation):.3g} and are not trustworthy")
    elif goodness["verdict"] == "sigma overestimated":
        warnings.append(f"chi2 = {chi2:.6g} is far below its {_dof(n - p)} (P(chi2 <= observed) "
                        f"{_p_text(goodness['p_lower'])} < {GOF_P:g}): the sigma columns overstate the noise, "
                        "so the intervals are too wide")
    cov_z = inflation * (vt.T / s ** 2) @ vt
    q = _quantile(0.95, prob, n, inadequate)
    names = list(prob.free)
    combos = []
    for k in range(len(s) - 1, -1, -1):
        std = math.sqrt(inflation) / s[k]
        status = ("undetermined" if std > UNDETERMINED_STD else "poorly determined" if std > POOR_STD
                  else INADEQUATE if inadequate else "determined")
        vec = {prob.params[nm].coordinate: float(c) for nm, c in zip(names, vt[k])}
        combos.append(Combination(float(std), vec, status))
    undetermined = [k for k in range(len(s)) if 1.0 / s[k] > UNDETERMINED_STD]
    k_eff = p - len(undetermined)
    estimates, to_profile = {}, []
    for j, name in enumerate(names):
        se = math.sqrt(cov_z[j, j])
        ci, ends = wald_interval(prob, j, z[j], se, q)
        loaded = any(abs(vt[k, j]) > 0.2 for k in range(len(s)) if 1.0 / s[k] > POOR_STD)
        poor = se > POOR_STD or any(e != "data" for e in ends) or loaded
        if profile == "all" or (profile == "auto" and poor and not inadequate):
            to_profile.append(j)
        status = _override("undetermined" if se > UNDETERMINED_STD else _status(ends), inadequate, converged)
        par = prob.params[name]
        value = par.from_z(z[j])
        lo, hi = prob.z_lower[j], prob.z_upper[j]
        at_bound = bool(abs(z[j] - lo) < 1e-6 * max(1, abs(z[j])) or abs(z[j] - hi) < 1e-6 * max(1, abs(z[j])))
        estimates[name] = ParameterEstimate(
            name, par.unit, value, se * par.dvalue_dz(z[j]), ci, ci, None, "wald", status, par.coordinate,
            (_finite(par.from_z(lo)), _finite(par.from_z(hi))), at_bound)
    d = np.array([prob.params[nm].dvalue_dz(zj) for nm, zj in zip(names, z)])
    noise = {name: ({"sigma": "given"} if sc is None else
                    {"sigma": "estimated", "relative_error": sc})
             for name, sc in prob.noise_scale.items()}
    m2ll = _minus2_loglike(prob, r)
    n_scales = sum(sc is not None for sc in prob.noise_scale.values())
    k = k_eff + n_scales
    aic = m2ll + 2 * k
    result = FitResult(prob, z, prob.values_at(z), estimates, cov_z, cov_z * np.outer(d, d), s, combos, chi2,
                       n, k, k_eff, m2ll, aic, aic + (2 * k * (k + 1) / (n - k - 1) if n - k - 1 > 0 else math.inf),
                       m2ll + k * math.log(n), q, noise, r, {}, {}, warnings, goodness, inflation, converged)
    result._vt = vt
    result.jacobian = jac
    better = None
    frozen = bool(to_profile) and prob.table_follows_parameters and prob.table is None
    if frozen:
        prob.freeze_table(result.values)
    try:
        for j in to_profile:
            better = _profile_one(prob, result, j, names, q, inflation, estimates, warnings, progress, inadequate,
                                  converged, better)
    finally:
        if frozen:
            prob.table = None
    for name, est in estimates.items():
        if est.at_bound and converged:
            j = names.index(name)
            kind = prob.end_kinds[j][0 if abs(z[j] - prob.z_lower[j]) <= abs(z[j] - prob.z_upper[j]) else 1]
            where = "its search limit" if kind == "search limit" else "a bound of its domain"
            lo, hi = ("..." if v is None else f"{v:.6g}" for v in est.bounds)
            warnings.append(f"{name} = {est.value:.6g} lies at {where} [{lo}, {hi}]: the data push it there")
    if better is not None and restarts > 0:
        warnings.append(f"a profile found a lower chi2 ({chi2:.6g} -> {better[0]:.6g}): refitted from there")
        p_all = len(prob.free)
        with prob.limit(FIT_SOLVES_PER_PARAMETER * (p_all + 1), FIT_SECONDS, "the refit"):
            z_new, _, info = _optimize(prob, better[1])
        warnings = [w for w in warnings if not (w.startswith("the profile of") or " lies at " in w)]
        return _uncertainty(prob, z_new, profile, warnings, progress, restarts - 1,
                            converged and info["status"] > 0)
    return result


def _profile_one(prob, result, j, names, q, inflation, estimates, warnings, progress, inadequate, converged,
                 better):
    """The profile of parameter j into ``result`` and its estimate; returns the lowest chi^2
    point (chi2, z) found by any profile so far, or None. A cumulant model's profiles hold the
    Sonine table of the fitted parameters fixed (a table per trial costs a Monte Carlo sampling each): their
    intervals neglect the table's share of the curve's sensitivity (about a tenth, TABLE_TOL)."""
    solves, t0 = prob.n_solves, time.perf_counter()
    prof, best = _profile(prob, result, j, q * q * inflation)
    if progress is not None:
        progress(f"profile of {names[j]}: {len(prof.values)} points, {prob.n_solves - solves} solves, "
                 f"{time.perf_counter() - t0:.1f} s")
    result.profiles[names[j]] = prof
    est = estimates[names[j]]
    est.ci95_profile = prof.interval
    est.ci95 = prof.interval
    est.method = "profile"
    est.status = _override(_status(prof.ends), inadequate, converged)
    if "evaluation limit" in prof.ends:
        warnings.append(f"the profile of {names[j]} stopped at its bound of model evaluations or time: "
                        "its interval is open on that side")
    if best is not None and (better is None or best[0] < better[0]):
        better = best
    return better


def _override(status, inadequate, converged):
    """A status from the intervals, unless the fit did not converge or the model is inadequate."""
    if not converged:
        return NOT_CONVERGED
    if inadequate:
        return INADEQUATE
    return status


def _finite(v):
    return float(v) if math.isfinite(v) else None


def _status(ends):
    lo, hi = ends
    if lo == "data" and hi == "data":
        return "determined"
    if lo == "data":
        return "lower limit only"
    if hi == "data":
        return "upper limit only"
    return "undetermined"


def wald_interval(prob, j, zj, se, q):
    """The Wald interval in SI, clipped to the bounds, and what sets each end ("data", "bound",
    or "search limit": then that end is None, open)."""
    par = prob.params[prob.free[j]]
    lo, hi = zj - q * se, zj + q * se
    ends = ["data", "data"]
    kinds = prob.end_kinds[j]
    if lo <= prob.z_lower[j]:
        lo, ends[0] = prob.z_lower[j], kinds[0]
    if hi >= prob.z_upper[j]:
        hi, ends[1] = prob.z_upper[j], kinds[1]
    out = tuple(None if e == "search limit" else _finite(par.from_z(v)) for e, v in zip(ends, (lo, hi)))
    return out, tuple(ends)


def _crossing(point, za, ra, zb, rb, zstart, root, tol_r=0.05, max_iter=30):
    """z where the profile's signed root crosses ``root`` between (za, ra < root) and (zb, rb >= root):
    regula falsi where it falls in the middle 80 % of the bracket, else bisection (a flat profile
    that meets a wall, e.g. a partner parameter reaching its bound), to |r - root| < tol_r; at the
    evaluation bound, the interpolation in the bracket reached so far, or None (an open end) when
    that bracket's outer root is above 3 root (a failed trial's penalty, or a profile far from
    linear: the interpolation would put the end next to the inside point)."""
    best = None
    for _ in range(max_iter):
        frac = (root - ra) / (rb - ra) if rb > ra else 0.5
        zc = za + (frac if 0.1 <= frac <= 0.9 else 0.5) * (zb - za)
        if abs(zb - za) < 1e-7 * max(1.0, abs(zc)):
            break
        try:
            rc, zc_full, best = point(zc, zstart, best)
        except EvaluationLimit:
            if rb > 3.0 * root:
                return None
            break
        if abs(rc - root) < tol_r:
            return zc
        if rc < root:  # the inside end: later inner fits start from its optimum
            za, ra, zstart = zc, rc, zc_full
        else:
            zb, rb = zc, rc
    frac = (root - ra) / (rb - ra) if rb > ra else 0.5
    return za + frac * (zb - za)


def _minus2_loglike(prob, r):
    """-2 ln L of the Gaussian noise model at residuals ``r``, with the MLE noise scale of each
    series without given sigma (sigma_i = s |y_i|, s^2 = RSS/n_k)."""
    total = 0.0
    w = prob.weights()
    for (name, sl), wk in zip(prob.series_slices().items(), w):
        rk = r[sl]
        sigma = 1.0 / wk
        if prob.noise_scale[name] is None:
            total += float(rk @ rk) + float(np.sum(np.log(2 * math.pi * sigma ** 2)))
        else:
            nk = rk.size
            rel_scale = sigma / prob.noise_scale[name]  # |y_i|
            s2 = float(np.sum((rk * prob.noise_scale[name]) ** 2)) / nk
            total += nk * (math.log(2 * math.pi * s2) + 1.0) + float(np.sum(np.log(rel_scale ** 2)))
    return total


def _profile(prob, result, j, crit):
    """Step out from z*_j both ways (module docstring), each way within half of the profile's
    bound (PROFILE_SOLVES_PER_PARAMETER (p + 1) evaluations, PROFILE_SECONDS); returns
    (Profile, lower minimum found or None). An end is "data" (the threshold crossed), "bound" (a
    physical or given bound reached below it), "search limit" (PROFILE_SPAN or a search end) or
    "evaluation limit"; only "data" and "bound" ends give a value."""
    z_star = result.z
    chi2_min = result.chi2
    se = math.sqrt(result.cov_z[j, j])
    name = prob.free[j]
    par = prob.params[name]
    lo_b, hi_b = prob.z_lower[j], prob.z_upper[j]
    root = math.sqrt(crit)
    pts = [(z_star[j], 0.0)]
    ends, limits = [], []
    found = {"best": None}
    per_direction = PROFILE_SOLVES_PER_PARAMETER * (len(z_star) + 1) // 2

    def point(zj, zstart, best=None, confirm=False):
        """sqrt(chi2_prof(zj) - chi2_min), the inner optimum, the lowest chi2 seen below chi2_min.

        The inner fit starts from ``zstart`` (the neighbouring profile point); where that lands
        above the threshold it is repeated from the global optimum z*, and the lower kept (a
        warm start on a bound, where a partner's derivative may vanish, can stall)."""
        zfull, rr, _ = _optimize(prob, zstart, fixed={j: zj}, tol=PROFILE_TOL, keep_best=False)
        delta = float(rr @ rr) - chi2_min
        if confirm and delta >= crit and len(z_star) > 1:
            z2, r2, _ = _optimize(prob, z_star, fixed={j: zj}, tol=PROFILE_TOL, keep_best=False)
            if float(r2 @ r2) - chi2_min < delta:
                zfull, delta = z2, float(r2 @ r2) - chi2_min
        low = found["best"]
        if delta < -1e-6 * max(1.0, chi2_min) and (low is None or chi2_min + delta < low[0]):
            found["best"] = (chi2_min + delta, zfull.copy())
        pts.append((zj, max(delta, 0.0)))
        return math.sqrt(max(delta, 0.0)), zfull, found["best"]

    for side, direction in enumerate((-1.0, 1.0)):
        bound = lo_b if direction < 0 else hi_b
        bound_kind = prob.end_kinds[j][side]
        limit = z_star[j] + direction * PROFILE_SPAN
        step = min(max(se if math.isfinite(se) else 1.0, 1e-3 * max(1.0, abs(z_star[j]))), PROFILE_SPAN / 4)
        step = min(step, 0.5 * root * se) if math.isfinite(se) and se > 0 else step
        zprev, rprev, zfull = z_star[j], 0.0, z_star.copy()
        zback = None  # the inner optimum one point further in: a secant predictor of the next start
        kind, end = "search limit", None
        try:
            with prob.limit(per_direction, PROFILE_SECONDS / 2, f"the profile of {name}"):
                for _ in range(40):
                    znext = zprev + direction * step
                    hit = None
                    if (znext - bound) * direction >= 0:
                        znext, hit = bound, bound_kind
                    if (znext - limit) * direction >= 0:
                        znext, hit = limit, "search limit"
                    znext = par.inside(znext, lo_b, hi_b)
                    start = zfull
                    if zback is not None and zfull[j] != zback[j]:
                        start = zfull + (zfull - zback) * (znext - zfull[j]) / (zfull[j] - zback[j])
                        start = np.clip(start, prob.z_lower, prob.z_upper)
                    rnext, znext_full, _ = point(znext, start, confirm=True)
                    if rnext >= root:
                        end = _crossing(point, zprev, rprev, znext, rnext, zfull, root)
                        kind = "data" if end is not None else "evaluation limit"
                        break
                    zback, zfull = zfull, znext_full
                    if hit is not None:
                        end, kind = znext, hit
                        break
                    slope = (rnext - rprev) / abs(znext - zprev)
                    new = 0.5 / slope if slope > 0 else 2 * step
                    step = min(max(new, 0.5 * step), 3 * step, PROFILE_SPAN / 2)
                    zprev, rprev = znext, rnext
        except EvaluationLimit:
            kind, end = "evaluation limit", None
        ends.append(kind)
        limits.append(end)
    pts.sort()
    zs = np.array([p[0] for p in pts])
    interval = tuple(None if (k not in ("data", "bound") or e is None or not math.isfinite(e)) else
                     (par.lo if i == 0 else par.hi) if k == "bound" and b == par.to_z(par.lo if i == 0 else par.hi)
                     else _finite(par.from_z(e)) for i, (k, e, b) in enumerate(zip(ends, limits, (lo_b, hi_b))))
    prof = Profile(name, np.array([par.from_z(v) for v in zs]), np.array([p[1] for p in pts]),
                   crit, tuple(ends), interval)
    return prof, found["best"]
