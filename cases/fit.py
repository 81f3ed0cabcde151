"""``granular-cooling fit``: calibrate collision parameters from a measured cooling curve.

    granular-cooling fit DATA.csv --model model-ii --restitution velocity --free e0,mu,beta0 --output DIR

DATA.csv has named columns with SI units in the header (continuum.fit.data): ``t_s``,
``theta_t_m2_s2`` and/or ``theta_r_m2_s2`` and/or ``theta_r_over_theta_t``, each optionally with
``sigma_<column>``. The particles and every parameter that is not free are flags (SI; defaults: the
paper's steel-bead monolayer, 2D, d = 2 mm, q = 0.4, phi = 0.2, e0 = 0.9, A = 0.4, Va^2 = 0.02
m^2/s^2, mu = 0.6, beta0 = 0.1); a flag's value is the initial guess of a free parameter. The
initial Theta_T (theta_t0) is fitted unless ``--theta-t0`` fixes it; Model II's theta_r0 is the
equilibrium value unless given or free.

Writes fit.json (parameters with value, ci95, status; covariance; identifiability; criterion;
the ranking of the models on the same data), fit.png (data, fitted curve with its 95 % band,
residuals), corner.png (pairwise 95 % regions, each parameter's chi^2 curve), profile.png
(profile likelihood of each profiled parameter: the poorly determined ones, or all with
``--profile all``), ranking.png,
fit_curve.csv and params.json. A failed computation is one line on stderr and exit status 1, bad
input (a malformed file, an impossible bound) one line and exit status 2.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from cases._common import (DEFAULT_PHI, STEEL_A, STEEL_BETA0, STEEL_DENSITY_KG_M3, STEEL_DIAMETER_M, STEEL_E0,
                           STEEL_MU, STEEL_VA2_M2_S2, versions)
from closures import Particles
from closures.models import REGISTRY as MODELS
from continuum.fit import CoolingProblem, ModelSetup, parameters_of, read_cooling_csv
from continuum.fit import plots
from continuum.fit.compare import candidate_setups, compare
from continuum.fit.data import TIME_COLUMN, SERIES
from continuum.fit.estimate import PROFILE_MODES, fit_problem
from continuum.io.files import prepare_output_dir, write_csv, write_json

#: the value flags: parameter name -> (flag, default)
VALUE_FLAGS = {"e": ("--e", STEEL_E0), "e0": ("--e0", STEEL_E0), "A": ("--A", STEEL_A),
               "Va": ("--Va", STEEL_VA2_M2_S2 ** 0.5), "mu": ("--mu", STEEL_MU), "beta0": ("--beta0", STEEL_BETA0),
               "phi": ("--phi", DEFAULT_PHI), "theta_t0": ("--theta-t0", None), "theta_r0": ("--theta-r0", None)}


def add_parser(sub):
    """The ``fit`` subcommand on the subparsers ``sub`` of granular-cooling."""
    p = sub.add_parser("fit", help="fit collision parameters to a measured cooling curve (CSV)",
                       description=__doc__.split("\n\n")[0])
    p.add_argument("data", help="CSV with t_s, theta_t_m2_s2 [, theta_r_m2_s2, theta_r_over_theta_t, sigma_...]")
    p.add_argument("--model", default="model-ii", choices=MODELS.names(), help="kinetic-theory model (default model-ii)")
    p.add_argument("--restitution", default="velocity", choices=("constant", "velocity"),
                   help="constant e, or e(v) = e0 [1 - A exp(-(v/Va)^2)] (default velocity)")
    p.add_argument("--free", required=True, help="comma-separated parameters to fit, e.g. e0,mu,beta0 "
                   "(names: e | e0,A,Va; mu, beta0; phi; theta_t0; theta_r0 for Model II)")
    p.add_argument("--series", help="comma-separated series to fit: theta_t,theta_r,ratio (default: all in the file)")
    p.add_argument("--output", default="output/fit", help="output folder (default output/fit)")
    p.add_argument("--force", action="store_true", help="write into an existing, non-empty output folder")
    g = p.add_argument_group("particles (SI)")
    g.add_argument("--dim", type=int, default=2, choices=(2, 3), help="2 (disks or a monolayer) or 3 (spheres); default 2")
    g.add_argument("--diameter", type=float, default=STEEL_DIAMETER_M, help="d [m] (default 2e-3)")
    g.add_argument("--density", type=float, help="kg/m^3 in 3D, mass per particle area kg/m^2 in 2D "
                   "(default steel; it does not enter homogeneous cooling)")
    g.add_argument("--q", type=float, default=0.4, help="q = 4I/(m d^2) (default 0.4: solid spheres)")
    v = p.add_argument_group("parameter values: fixed, or the initial guess of a free one (SI)")
    for name, (flag, default) in VALUE_FLAGS.items():
        if name == "theta_r0":
            v.add_argument(flag, dest=name, default=None,
                           help="Theta_R at t = 0 [m^2/s^2] or 'equilibrium' (Model II; default equilibrium)")
        elif name == "theta_t0":
            v.add_argument(flag, dest=name, type=float, default=None,
                           help="Theta_T at t = 0 [m^2/s^2]: fixes it (default: fitted, from the first point)")
        else:
            v.add_argument(flag, dest=name, type=float, default=default, help=f"default {default:g}")
    p.add_argument("--bounds", help="narrower bounds of free parameters, e.g. e0=0.5:1,mu=0:2 (an end may be empty)")
    p.add_argument("--profile", default="auto", choices=PROFILE_MODES,
                   help="profile likelihood of the poorly determined parameters (auto, default), of every "
                   "free parameter (all), or of none (Wald intervals only)")
    p.add_argument("--compare", default="all", help="rank models on the same data: all (default), none, or "
                   "a comma-separated list of MODEL/RESTITUTION, e.g. classical/constant,model-ii/velocity")
    p.add_argument("--holdout", type=float, default=0.25,
                   help="fraction of the latest times held out for the comparison (0: none; default 0.25)")
    return p


def _names(text, what):
    items = [s.strip() for s in (text or "").split(",") if s.strip()]
    if not items:
        raise ValueError(f"{what}: give at least one name")
    return items


def parse_bounds(text):
    """``"e0=0.5:1,mu=:2"`` -> {"e0": (0.5, 1.0), "mu": (None, 2.0)}; ValueError naming the item."""
    out = {}
    for item in (text or "").split(","):
        item = item.strip()
        if not item:
            continue
        name, sep, rng = item.partition("=")
        lo, sep2, hi = rng.partition(":")
        if not sep or not sep2 or not name.strip():
            raise ValueError(f"--bounds: {item!r} is not NAME=LO:HI")
        try:
            out[name.strip()] = tuple(None if s.strip() == "" else float(s) for s in (lo, hi))
        except ValueError:
            raise ValueError(f"--bounds: {item!r}: the ends must be numbers") from None
        if any(v is not None and not math.isfinite(v) for v in out[name.strip()]):
            raise ValueError(f"--bounds: {item!r}: the ends must be finite")
    return out


def particles_from(args):
    density = args.density
    if density is None:
        density = STEEL_DENSITY_KG_M3 if args.dim == 3 else 2.0 * STEEL_DENSITY_KG_M3 * args.diameter / 3.0
    return Particles(dim=args.dim, diameter=args.diameter, density=density, q=args.q)


def _values(args):
    vals = {}
    for name in VALUE_FLAGS:
        v = getattr(args, name)
        if v is None:
            continue
        if name == "theta_r0" and v != "equilibrium":
            try:
                v = float(v)
            except ValueError:
                raise ValueError(f"--theta-r0 must be a temperature [m^2/s^2] or 'equilibrium', got {v!r}") from None
        vals[name] = v
    return vals


def _candidates(text, particles):
    """None (no comparison), "all", or the list of ModelSetup named in ``text``."""
    if text in ("none", "all"):
        return None if text == "none" else "all"
    setups, _ = candidate_setups(particles)
    by_label = {s.label: s for s in setups}
    out = []
    for label in _names(text, "--compare"):
        if label not in by_label:
            raise ValueError(f"--compare: no candidate {label!r}; valid: all, none, {', '.join(sorted(by_label))}")
        out.append(by_label[label])
    return out


def _round(v, digits=6):
    return float(f"{v:.{digits}g}") if isinstance(v, float) and math.isfinite(v) else v


def run(args) -> int:
    """Run the fit of ``args`` (the parsed ``fit`` subcommand); returns the exit status."""
    start = time.perf_counter()
    data = read_cooling_csv(args.data)
    particles = particles_from(args)
    setup = ModelSetup(particles, args.model, args.restitution)
    free = _names(args.free, "--free")
    values = _values(args)
    if "theta_t0" not in values and "theta_t0" not in free:
        free.append("theta_t0")
    series = None if args.series is None else _names(args.series, "--series")
    if not 0 <= args.holdout < 1:
        raise ValueError(f"--holdout must lie in [0, 1), got {args.holdout!r}")
    candidates = _candidates(args.compare, particles)
    own = parameters_of(setup)
    prob = CoolingProblem(data, setup, free, {k: v for k, v in values.items() if k in own},
                          bounds=parse_bounds(args.bounds), series=series)
    out = prepare_output_dir(Path(args.output), force=args.force)
    print(f"fit: {setup.label} e, {particles.dim}D, {data.n_points(prob.series)} points of "
          f"{', '.join(prob.series)} from {data.source}; free: {', '.join(prob.free)}")
    result = fit_problem(prob, profile=args.profile, progress=lambda line: print("  " + line, flush=True))
    print(f"  level {prob.level}; {result.optimizer['nfev']} evaluations + {result.optimizer['njev']} "
          f"Jacobians, {result.optimizer['ode_solves']} solves in {result.optimizer['wall_time_s']:.2f} s")
    for line in report_lines(result):
        print("  " + line)
    comparison = None
    if candidates is not None:
        if candidates != "all" and setup not in candidates:
            candidates = [setup] + candidates
        print(f"comparing the models on the same data (held-out: the last {args.holdout:.0%} of the times) ...")
        comparison = compare(prob, result, values=values, candidates=None if candidates == "all" else candidates,
                             holdout=args.holdout)
        for line in comparison.table():
            print("  " + line)
    files = write_outputs(out, result, comparison, args, time.perf_counter() - start)
    print(f"wrote {', '.join(str(out / f) for f in files)}")
    return 0


def report_lines(result) -> list[str]:
    """The parameter table and the identifiability report as text lines."""
    lines = [f"{'parameter':10s} {'value':>12s}  {'95 % interval':31s} {'method':8s} status"]
    for name in result.free:
        e = result.parameters[name]
        lo, hi = e.ci95
        ci = f"[{'...' if lo is None else f'{lo:.5g}'}, {'...' if hi is None else f'{hi:.5g}'}]"
        unit = f" {e.unit}" if e.unit else ""
        lines.append(f"{name:10s} {e.value:12.5g}  {ci:31s} {e.method:8s} {e.status}{unit and ' (' + e.unit + ')'}")
    lines.append(f"chi2 {result.chi2:.2f} for {result.n} points, {len(result.free)} free "
                 f"(k = {result.k}); AIC {result.aic:.2f}, AICc {result.aicc:.2f}, BIC {result.bic:.2f}")
    for name, nz in result.noise.items():
        if nz["sigma"] == "estimated":
            lines.append(f"{name}: no sigma column, relative error estimated {nz['relative_error']:.3g}")
    lines.append("combinations of the fit coordinates, worst determined first (std = 1/singular value):")
    for c in result.combinations:
        lines.append(f"  std {c.std:10.3g}  {c.status:18s} {c.text}")
    for w in result.warnings:
        lines.append(f"warning: {w}")
    return lines


def fit_json(result, comparison, args, elapsed) -> dict:
    """The content of fit.json: the fit's summary, the ranking, the data and provenance."""
    s = result.summary()
    prob = result.problem
    doc = {"parameters": s["parameters"], "covariance": s["covariance"], "criterion": s["criterion"],
           "ranking": None if comparison is None else comparison.as_dict(),
           "model": s["model"], "restitution": s["restitution"], "level": s["level"],
           "particles": {"dim": prob.setup.particles.dim, "diameter_m": prob.setup.particles.diameter,
                         "density": prob.setup.particles.density, "q": prob.setup.particles.q},
           "fixed": s["fixed"], "identifiability": s["identifiability"], "noise": s["noise"],
           "quantile_95": s["quantile"], "profiles": s["profiles"], "optimizer": s["optimizer"],
           "warnings": s["warnings"],
           "data": {"file": str(Path(prob.data.source).resolve()), "series": list(prob.series),
                    "n_points": result.n, "t_range_s": [float(prob.data.t[0]), float(prob.data.t[-1])]},
           "arguments": _arguments(args), "elapsed_s": round(elapsed, 3), "versions": versions()}
    if comparison is not None:
        for row in doc["ranking"]["ranking"] + doc["ranking"]["not_ranked"]:
            row["values"] = {k: _round(v) for k, v in row["values"].items()}
    return doc


def _arguments(args) -> dict:
    return {k: v for k, v in vars(args).items() if k != "command"}


def write_outputs(out, result, comparison, args, elapsed) -> list[str]:
    prob = result.problem
    files = []
    write_json(out / "fit.json", fit_json(result, comparison, args, elapsed))
    files.append("fit.json")
    plots.fit_png(out / "fit.png", result)
    files.append("fit.png")
    plots.corner_png(out / "corner.png", result)
    files.append("corner.png")
    if plots.profile_png(out / "profile.png", result) is not None:
        files.append("profile.png")
    if comparison is not None and plots.ranking_png(out / "ranking.png", comparison) is not None:
        files.append("ranking.png")
    band = result.band(prob.data.t[prob.data.t > 0]) if np.any(prob.data.t > 0) else {}
    t_pos = prob.data.t[prob.data.t > 0]
    cols = {TIME_COLUMN: t_pos}
    for name, (m, lo, hi) in band.items():
        col = SERIES[name].column
        cols[f"fit_{col}"] = m
        cols[f"lo95_{col}"] = lo
        cols[f"hi95_{col}"] = hi
    write_csv(out / "fit_curve.csv", cols, comments=[f"fitted {prob.setup.label} e with its 95 % pointwise band "
                                                     "(delta method); SI units"])
    files.append("fit_curve.csv")
    write_json(out / "params.json", {"command": "granular-cooling fit", "arguments": _arguments(args),
                                     "versions": versions(), "files": files + ["params.json"]})
    files.append("params.json")
    return files
