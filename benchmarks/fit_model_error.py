"""The fit of a particle-simulation-like curve with Model II, the Sonine-corrected model and the DSMC
forward model, each with its model-error report (issue 28; docs/sonine.md).

Run from the repository root:  python benchmarks/fit_model_error.py [--output DIR]

The curve: the package's DSMC of the issue's reference free cooling (3D spheres, d = 1 mm,
q = 0.4, phi = 0.05, e = 0.9, mu = 0.6, beta0 = 0.995, Theta_T(0) = Theta_R(0) = 1 m^2/s^2; 2e5
particles, seed 11), recorded at 41 times over 2 s (about 75 collisions per particle), with 2 %
Gaussian errors of known sigma on Theta_T and Theta_R (seed 3), written to DIR/dsmc_reference.csv.
The three fits are the command line's (e, beta0 and theta_t0 free, mu and theta_r0 given):

    granular-cooling fit DIR/dsmc_reference.csv --dim 3 --diameter 1e-3 --density 1000 --phi 0.05
        --restitution constant --free e,beta0 --mu 0.6 --e 0.9 --beta0 0.99 --theta-r0 1
        --compare none --model MODEL (--model-error | --forward dsmc) --output DIR/NAME

with MODEL/flag model-ii --model-error, model-ii-sonine --model-error, model-ii --forward dsmc.
Printed: each fit's values, 95 % intervals and status, the model-error numbers and the wall time.

``--coverage K``: instead, K noise realisations (seeds 1000..1000+K-1) of the same DSMC curve,
each fitted through the API (e, beta0, theta_t0 free) by Model II, Model II with its model-error
widening, the DSMC refinement from Model II and (every realisation up to ``--sonine-max``)
model-ii-sonine; printed: how often each 95 % interval of e and of beta0 holds the truth.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from cases import cli  # noqa: E402
from closures import ConstantRestitution, CoulombFriction, Particles  # noqa: E402
from continuum.dsmc import simulate  # noqa: E402
from continuum.fit import CoolingData, write_cooling_csv  # noqa: E402

FITS = {"model_ii": ("model-ii", "--model-error"), "sonine": ("model-ii-sonine", "--model-error"),
        "dsmc_forward": ("model-ii", "--forward", "dsmc")}
COMMON = ["--dim", "3", "--diameter", "1e-3", "--density", "1000", "--phi", "0.05", "--restitution", "constant",
          "--free", "e,beta0", "--mu", "0.6", "--e", "0.9", "--beta0", "0.99", "--theta-r0", "1",
          "--compare", "none", "--force"]


def reference_curve(path: Path) -> Path:
    t = np.linspace(0.0, 2.0, 41)
    r = simulate(Particles(3, 1e-3, 1000.0, 0.4), ConstantRestitution(0.9), CoulombFriction(0.6, 0.995),
                 phi=0.05, theta_t0=1.0, theta_r0=1.0, t_eval=t, n_particles=200_000, seed=11)
    rng = np.random.default_rng(3)
    vals = {"theta_t": r.theta_t * (1 + 0.02 * rng.standard_normal(t.size)),
            "theta_r": r.theta_r * (1 + 0.02 * rng.standard_normal(t.size))}
    write_cooling_csv(path, CoolingData(t, vals, {"theta_t": 0.02 * r.theta_t, "theta_r": 0.02 * r.theta_r},
                                        source="DSMC of the issue-28 reference case"))
    return path


def coverage(k: int, sonine_max: int) -> None:
    """The coverage of the 95 % intervals over ``k`` noise realisations (module docstring)."""
    from continuum.fit import DSMCForward, ModelSetup, fit, model_error, refine
    particles = Particles(3, 1e-3, 1000.0, 0.4)
    t = np.linspace(0.0, 2.0, 41)
    r = simulate(particles, ConstantRestitution(0.9), CoulombFriction(0.6, 0.995), phi=0.05, theta_t0=1.0,
                 theta_r0=1.0, t_eval=t, n_particles=200_000, seed=11)
    truth = {"e": 0.9, "beta0": 0.995}
    values = {"phi": 0.05, "mu": 0.6, "e": 0.9, "beta0": 0.99, "theta_r0": 1.0}
    hits = {name: {p: 0 for p in truth} for name in ("model-ii", "model-ii + model error", "dsmc forward",
                                                       "model-ii-sonine")}
    counts = dict.fromkeys(hits, 0)
    start = time.perf_counter()
    for i in range(k):
        rng = np.random.default_rng(1000 + i)
        vals = {"theta_t": r.theta_t * (1 + 0.02 * rng.standard_normal(t.size)),
                "theta_r": r.theta_r * (1 + 0.02 * rng.standard_normal(t.size))}
        data = CoolingData(t, vals, {"theta_t": 0.02 * r.theta_t, "theta_r": 0.02 * r.theta_r})
        res = fit(data, ModelSetup(particles, "model-ii", "constant"), ("e", "beta0", "theta_t0"), values,
                  profile="none")
        fits = {"model-ii": {p: res.parameters[p].covers(v) for p, v in truth.items()}}
        model_error(res, DSMCForward())
        fits["model-ii + model error"] = {p: res.parameters[p].covers(v) for p, v in truth.items()}
        refined = refine(res, DSMCForward())
        fits["dsmc forward"] = {p: refined.parameters[p].covers(v) for p, v in truth.items()}
        if i < sonine_max:
            son = fit(data, ModelSetup(particles, "model-ii-sonine", "constant"), ("e", "beta0", "theta_t0"),
                      values, profile="none")
            fits["model-ii-sonine"] = {p: son.parameters[p].covers(v) for p, v in truth.items()}
        for name, cov in fits.items():
            counts[name] += 1
            for p, ok in cov.items():
                hits[name][p] += bool(ok)
        print(f"realisation {i + 1}/{k} ({time.perf_counter() - start:.0f} s): "
              + "; ".join(f"{n}: " + ",".join(p for p, ok in c.items() if ok) for n, c in fits.items()), flush=True)
    print("\ncoverage of the 95 % intervals (Wald; model-ii-sonine with its per-trial-table Jacobian):")
    for name, h in hits.items():
        if counts[name]:
            print(f"  {name:24s} " + ", ".join(f"{p} {h[p]}/{counts[name]}" for p in truth))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--output", default="output/fit_model_error")
    ap.add_argument("--coverage", type=int, default=0, help="noise realisations of the coverage count (0: the fits)")
    ap.add_argument("--sonine-max", type=int, default=10, help="realisations fitted with model-ii-sonine too")
    args = ap.parse_args(argv)
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    if args.coverage:
        coverage(args.coverage, args.sonine_max)
        return 0
    csv = reference_curve(out / "dsmc_reference.csv")
    rows = []
    for name, flags in FITS.items():
        start = time.perf_counter()
        code = cli.main(["fit", str(csv), "--model", flags[0], *flags[1:], *COMMON, "--output", str(out / name)])
        if code:
            return code
        rows.append((name, json.loads((out / name / "fit.json").read_text()), time.perf_counter() - start))
    print("\nfit            parameter  value     95 % interval        status                 model error")
    for name, doc, wall in rows:
        me = doc["model_error"] or (doc["dsmc_forward"] or {}).get("analytic_model_error")
        for p, e in doc["parameters"].items():
            lo, hi = (f"{v:.4f}" if v is not None else "..." for v in e["ci95"])
            extra = ""
            if doc["model_error"] is not None:
                m = doc["model_error"]["parameters"][p]
                extra = f"shift {m['shift']:+.4f} ({m['shift_in_sd']:.2f} sd)"
            print(f"{name:14s} {p:10s} {e['value']:.4f}   [{lo}, {hi}]   {e['status']:22s} {extra}")
        if doc["model_error"] is not None:
            chi = doc["model_error"]["series_chi"]
            print(f"{'':14s} rms (analytic - DSMC)/sigma: " + ", ".join(f"{k} {v:.2f}" for k, v in chi.items()))
        if doc["dsmc_forward"] is not None:
            fw = doc["dsmc_forward"]
            print(f"{'':14s} DSMC forward: chi2 {fw['chi2_dsmc']:.1f} for {fw['n_points']} points, "
                  f"{len(fw['iterations'])} refinements, noise {max(fw['noise_ratio'].values()):.2f} sigma; "
                  f"analytic start: e {fw['analytic']['e']['value']:.4f}, shift "
                  f"{me['parameters']['e']['shift']:+.4f} ({me['parameters']['e']['shift_in_sd']:.2f} sd)")
        print(f"{'':14s} wall time {wall:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
