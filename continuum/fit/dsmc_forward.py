"""The DSMC as the forward model of a fit: the model error of an analytic fit, and the refinement.

docs/sonine.md, section "Calibration that knows its model error". The homogeneous DSMC
(:func:`continuum.dsmc.simulate`, the package's particle truth of the collision rule that Model II
and its Sonine correction close) is run as an ensemble of ``runs`` independent runs of
``n_particles`` particles with the fixed seeds seed, seed + 1, ... (common random numbers: the
same parameters always give the same curves, bit for bit). D_i is the ensemble mean at the data's
times t_i, se_i its standard error (the spread of the runs / sqrt(runs)).

Noise rule. The DSMC stands in for the truth only where its own noise is small against the data's:
se_i <= NOISE_RATIO sigma_i at every fitted point (NOISE_RATIO = 1/3, so that it adds at most
sqrt(1 + 1/9) - 1 = 5.4 % to the noise in quadrature). When the ensemble misses it, the particle
number is raised by the factor (max se/sigma / NOISE_RATIO)^2 (the noise falls as N^-1/2) and the
ensemble rerun, up to MAX_PARTICLES in all; beyond, ComputationError.

Model error of an analytic fit (m, fitted at z*, weighted Jacobian J = dr/dz, r = (y - m)/sigma):
the defect w_i = (D_i - m_i)/sigma_i at z*; per series chi_k = sqrt(mean_k w_i^2) (how many sigma
the analytic curve lies from the particle truth, rms); and the shift of the fit that the defect
causes, dz = J^+ w (the linearised fit of D instead of m: D(z) ~ m(z) + (D - m)(z*) near z*), in
units of each parameter's standard deviation, b_j = |dz_j| / sd_j. Its forward-noise part: the
same projection of each run's deviation from the mean, C_fwd = cov_runs(J^+ (D_run - D)/sigma) /
runs. Rule: the model error of a parameter is small when b_j <= SMALL_SHIFT (0.5: a 95 % interval
then covers at >= 92.6 %) or |dz_j| <= FWD_SIGNIFICANCE sd_fwd,j (not resolved beyond the DSMC's
own noise); otherwise its interval is widened to the union of the interval and the interval
shifted by dz (so that it also covers the linearised DSMC fit), and with b_j > DOMINANT_SHIFT (1:
the bias exceeds the noise's standard deviation) its status becomes "model error dominates".

Refinement (``--forward dsmc``): defect correction. From the analytic fit z0, repeat: run the
DSMC at z_k, set the problem's offset to D(z_k) - m(z_k) (CoolingProblem.offset), refit the
analytic model plus that offset from z_k: z_k+1. The optimiser's steps use the analytic model's
derivatives (finite differences of a DSMC are useless: a change of any parameter, even 1e-6 in e,
changes one accept/reject decision and with it the rest of the event sequence, so nearby runs are
as different as independent ones); its residuals at the fixed point are the DSMC's,
y - D(z*). Stops when every |z_k+1 - z_k| <= max(STEP_TOL sd_j, 3 sd_fwd,j), after at most
MAX_ITERATIONS. The refined covariance is the analytic fit's plus C_fwd (the forward noise).
SI units; times s, temperatures m^2/s^2.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from closures.errors import ComputationError
from closures.models import ModelII
from continuum.dsmc import simulate

from .estimate import fit_problem, wald_interval

#: the DSMC ensemble's standard error at most this fraction of the data's sigma (module docstring)
NOISE_RATIO = 1.0 / 3.0
#: the largest ensemble (particles over all runs) the noise rule may ask for
MAX_PARTICLES = 4_000_000
#: a shift of a parameter by the model error below this many standard deviations is small
SMALL_SHIFT = 0.5
#: ... above this many the model error dominates the interval
DOMINANT_SHIFT = 1.0
#: a shift within this many forward-noise standard deviations is not resolved
FWD_SIGNIFICANCE = 2.0
#: the refinement stops when each step is below this many standard deviations (or 3 sd_fwd)
STEP_TOL = 0.25
MAX_ITERATIONS = 5
DOMINATES = "model error dominates"


@dataclass(frozen=True)
class DSMCForward:
    """The DSMC ensemble of a forward model: ``runs`` runs of ``n_particles`` with seeds
    ``seed`` .. ``seed + runs - 1``."""

    n_particles: int = 20_000
    runs: int = 8
    seed: int = 0

    def __post_init__(self):
        for name, v, lo in (("n_particles", self.n_particles, 100), ("runs", self.runs, 2), ("seed", self.seed, 0)):
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < lo:
                raise ValueError(f"{name} must be an integer >= {lo}, got {v!r}")
        if self.n_particles * self.runs > MAX_PARTICLES:
            raise ValueError(f"n_particles x runs = {self.n_particles * self.runs} exceeds {MAX_PARTICLES} particles")


@dataclass
class EnsembleRun:
    """Ensemble mean ``mean``, its standard error ``se`` and the runs ``members`` ((runs, n_t)
    each) of every series at times ``t``; the ensemble actually run; cost."""

    t: np.ndarray
    mean: dict
    se: dict
    members: dict
    forward: DSMCForward
    collisions_per_particle: float
    wall_s: float


def unsupported(setup) -> str | None:
    """Why ``setup`` cannot have a DSMC forward model, or None: the DSMC simulates the collision
    rule of Model II (velocities and spins, Coulomb friction, e(v)), whose state Model II and
    model-ii-sonine share; Model I, classical KT and the effective-restitution fits are closures
    of other states."""
    if not issubclass(setup.model_class, ModelII):
        return (f"the DSMC simulates the collision rule of model-ii (its Theta_T, Theta_R and parameters "
                f"e, mu, beta0), not {setup.model}")
    return None


def ensemble(setup, values, t, forward: DSMCForward) -> EnsembleRun:
    """The DSMC ensemble of ``setup`` at parameter ``values`` (SI), recorded at ``t`` [s]."""
    model = setup.make(values)
    th_t0 = float(values["theta_t0"])
    th_r0 = values.get("theta_r0", "equilibrium")
    th_r0 = float(model.equilibrium_theta_r(th_t0)) if th_r0 == "equilibrium" else float(th_r0)
    t = np.asarray(t, float)
    start = time.perf_counter()
    tt, tr, cpp = [], [], []
    for k in range(forward.runs):
        r = simulate(setup.particles, model.restitution, model.friction, phi=float(values["phi"]),
                     theta_t0=th_t0, theta_r0=th_r0, t_eval=t, n_particles=forward.n_particles,
                     seed=forward.seed + k, closure=setup.closure, radial=model.radial)
        if not r.info["complete"]:
            raise ComputationError("the DSMC forward run stopped at its collision limit")
        tt.append(r.theta_t)
        tr.append(r.theta_r)
        cpp.append(r.collisions_per_particle[-1])
    tt, tr = np.array(tt), np.array(tr)
    members = {"theta_t": tt, "theta_r": tr, "ratio": tr / tt}
    mean = {"theta_t": tt.mean(0), "theta_r": tr.mean(0)}
    mean["ratio"] = mean["theta_r"] / mean["theta_t"]
    se = {k: v.std(0, ddof=1) / math.sqrt(forward.runs) for k, v in members.items()}
    return EnsembleRun(t, mean, se, members, forward, float(np.mean(cpp)), time.perf_counter() - start)


def _sigmas(prob) -> dict:
    """sigma_i of every fitted series at its measured rows (given, or the estimated relative one)."""
    return {name: 1.0 / w for name, w in zip(prob.series, prob.weights())}


def noise_ratio(prob, run: EnsembleRun) -> dict:
    """max_i se_i / sigma_i per fitted series (the noise rule's number)."""
    sig = _sigmas(prob)
    return {name: float(np.max(run.se[name][rows] / sig[name]))
            for name, rows in prob.measured_rows().items()}


def quiet_ensemble(prob, values, forward: DSMCForward) -> EnsembleRun:
    """The ensemble at ``values`` on the data's times, its particle number raised until the noise
    rule holds (module docstring)."""
    for _ in range(4):
        run = ensemble(prob.setup, values, prob.t, forward)
        worst = max(noise_ratio(prob, run).values())
        if worst <= NOISE_RATIO:
            return run
        factor = (worst / NOISE_RATIO) ** 2 * 1.2
        n = int(math.ceil(forward.n_particles * factor / 1000.0) * 1000)
        if n * forward.runs > MAX_PARTICLES:
            raise ComputationError(f"the DSMC forward model needs more than {MAX_PARTICLES} particles to bring its "
                                   f"noise below {NOISE_RATIO:.2g} of the data's sigma (it is {worst:.3g} sigma with "
                                   f"{forward.runs} x {forward.n_particles}): the data are too precise for it")
        forward = DSMCForward(n, forward.runs, forward.seed)
    raise ComputationError("the DSMC forward model's noise did not fall below the rule")


def _weighted(prob, curves) -> np.ndarray:
    sig = _sigmas(prob)
    return np.concatenate([curves[name][rows] / sig[name] for name, rows in prob.measured_rows().items()])


def _shift(prob, jac, run: EnsembleRun, analytic: dict):
    """(dz = J^+ w, C_fwd, w) of the module docstring."""
    w = _weighted(prob, run.mean) - _weighted(prob, analytic)
    pinv = np.linalg.pinv(jac)
    dz = pinv @ w
    dev = np.array([pinv @ (_weighted(prob, {k: v[i] for k, v in run.members.items()}) - _weighted(prob, run.mean))
                    for i in range(run.forward.runs)])
    c_fwd = np.atleast_2d(np.cov(dev.T, ddof=1)) / run.forward.runs
    return dz, c_fwd, w


def model_error(result, forward: DSMCForward = DSMCForward(), run: EnsembleRun | None = None) -> dict:
    """The model error of the analytic fit ``result`` against the DSMC (module docstring), and its
    intervals widened or flagged by the rule: ``result``'s parameters, status and warnings are
    updated in place. Returns the report (JSON-ready)."""
    prob = result.problem
    if result.jacobian is None:
        raise ValueError("the fit result has no Jacobian (fit_problem computes it)")
    saved, prob.offset = prob.offset, None
    try:
        analytic = prob.curves(result.values)
    finally:
        prob.offset = saved
    if run is None:
        run = quiet_ensemble(prob, result.values, forward)
    dz, c_fwd, w = _shift(prob, result.jacobian, run, analytic)
    chi = {}
    for name, sl in prob.series_slices().items():
        chi[name] = float(np.sqrt(np.mean(w[sl] ** 2)))
    params = {}
    for j, name in enumerate(prob.free):
        par = prob.params[name]
        est = result.parameters[name]
        sd = math.sqrt(result.cov_z[j, j])
        sd_fwd = math.sqrt(max(c_fwd[j, j], 0.0))
        b = abs(dz[j]) / sd if sd > 0 else math.inf
        small = b <= SMALL_SHIFT or abs(dz[j]) <= FWD_SIGNIFICANCE * sd_fwd
        shifted = par.from_z(result.z[j] + dz[j])
        entry = {"shift": shifted - est.value, "shift_in_sd": b,
                 "forward_noise_sd_in_sd": sd_fwd / sd if sd > 0 else None,
                 "corrected_value": shifted, "small": bool(small), "ci95_analytic": list(est.ci95)}
        if not small:
            lo, hi = est.ci95
            d_si = shifted - est.value
            lo2 = None if lo is None else min(lo, lo + d_si)
            hi2 = None if hi is None else max(hi, hi + d_si)
            est.ci95 = (lo2, hi2)
            est.method += "+model error"
            if b > DOMINANT_SHIFT and est.status == "determined":
                est.status = DOMINATES
            result.warnings.append(
                f"{name}: the model error of {prob.setup.model} shifts it by {d_si:+.3g} ({b:.2g} standard "
                f"deviations) against the DSMC at the fitted parameters; interval widened to cover the shifted one"
                + (f" ({DOMINATES})" if est.status == DOMINATES else ""))
        entry["ci95"] = list(est.ci95)
        entry["status"] = est.status
        params[name] = entry
    report = {"series_chi": chi, "parameters": params, "noise_ratio": noise_ratio(prob, run),
              "rule": {"noise_ratio_max": NOISE_RATIO, "small_shift_sd": SMALL_SHIFT,
                       "dominant_shift_sd": DOMINANT_SHIFT, "forward_significance": FWD_SIGNIFICANCE},
              "dsmc": _run_info(run)}
    result.model_error = report
    return report


def _run_info(run: EnsembleRun) -> dict:
    return {"n_particles": run.forward.n_particles, "runs": run.forward.runs, "seeds": [run.forward.seed,
            run.forward.seed + run.forward.runs - 1], "collisions_per_particle": run.collisions_per_particle,
            "wall_time_s": run.wall_s}


def refine(result, forward: DSMCForward = DSMCForward(), progress=None):
    """The DSMC-forward refinement of the analytic fit ``result`` (module docstring): a new
    FitResult on a copy of its problem whose offset is the last defect, with the forward noise
    added to its covariance and intervals, and ``result.dsmc_forward`` (the report)."""
    base = result.problem
    prob = base.restricted(np.ones(base.t.size, bool), values=result.values)
    prob.noise_scale = dict(base.noise_scale)
    start = time.perf_counter()
    z = np.array(result.z, float)
    cur, history, runs_wall, converged = result, [], 0.0, False
    for it in range(1, MAX_ITERATIONS + 1):
        values = prob.values_at(z)
        run = quiet_ensemble(prob, values, forward)
        forward = run.forward
        runs_wall += run.wall_s
        prob.offset = None
        analytic = prob.curves(values)
        prob.offset = (prob.t, {k: run.mean[k] - analytic[k] for k in prob.series})
        new = fit_problem(prob, z0=z, profile="none")
        _, c_fwd, _ = _shift(prob, new.jacobian, run, analytic)
        step = new.z - z
        sd = np.sqrt(np.diag(new.cov_z))
        sd_fwd = np.sqrt(np.maximum(np.diag(c_fwd), 0.0))
        tol = np.maximum(STEP_TOL * sd, 3.0 * sd_fwd)
        history.append({"iteration": it, "values": {n: new.values[n] for n in prob.free},
                        "step_in_sd": (np.abs(step) / sd).tolist(), "chi2": new.chi2})
        if progress is not None:
            progress(f"DSMC refinement {it}: " + ", ".join(f"{n} = {new.values[n]:.6g}" for n in prob.free)
                     + f", chi2 {new.chi2:.4g}")
        z, cur = new.z, new
        if np.all(np.abs(step) <= tol):
            converged = True
            break
    # the DSMC's own residuals y - D(z*) at the refined values (one more ensemble)
    final = quiet_ensemble(prob, cur.values, forward)
    runs_wall += final.wall_s
    r_dsmc = prob.residuals_of(final.mean)
    _, c_fwd, _ = _shift(prob, cur.jacobian, final, final.mean)
    sd_fwd = np.sqrt(np.maximum(np.diag(c_fwd), 0.0))
    cov = cur.cov_z + c_fwd
    q = cur.quantile
    for j, name in enumerate(prob.free):
        est = cur.parameters[name]
        par = prob.params[name]
        sdz = math.sqrt(cov[j, j])
        est.ci95, _ = wald_interval(prob, j, cur.z[j], sdz, q)
        est.ci95_wald = est.ci95
        est.std = sdz * par.dvalue_dz(cur.z[j])
        est.method = "wald+dsmc noise"
    cur.set_covariance(cov)
    if not converged:
        cur.warnings.append(f"the DSMC refinement did not settle within {MAX_ITERATIONS} iterations (steps above "
                            f"{STEP_TOL:g} standard deviations): its values are the last iterate")
    cur.dsmc_forward = {"iterations": history, "converged": converged, "chi2_dsmc": float(r_dsmc @ r_dsmc),
                        "n_points": int(r_dsmc.size), "noise_ratio": noise_ratio(prob, final),
                        "forward_noise_sd": sd_fwd.tolist(),
                        "dsmc": _run_info(final), "dsmc_wall_time_s": runs_wall,
                        "wall_time_s": time.perf_counter() - start,
                        "analytic": {n: {"value": result.parameters[n].value, "ci95": list(result.parameters[n].ci95)}
                                     for n in prob.free}}
    return cur
