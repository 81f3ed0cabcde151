"""The quasi-stationary Sonine model against the evolved one, Model II and the DSMC.

Run from the repository root:  python benchmarks/sonine_qs_compare.py [--cases a,b] [--n-particles N]
                                                                     [--seeds S]

Cases of benchmarks/sonine_map.py (homogeneous free cooling from Maxwellian velocities and spins,
phi = 0.05, Theta_T0 = 1 m^2/s^2, d = 1 mm), cooled by ``continuum.homogeneous.cool`` with
Model II, ``model-ii-sonine`` (cumulants evolved from 0) and ``model-ii-sonine-qs`` (cumulants
slaved to lam; closures/sonine_qs.py), both Sonine models with the same Monte Carlo table
settings, and by the package's DSMC (S seeds of N particles; N = 0: no DSMC). Printed per case:
the largest relative difference of Theta_T and Theta_R between the quasi-stationary and the
evolved model in the transient (the first 5 collisions per particle), after it and at the end, the ratio
Theta_R/Theta_T at the end for each, and the largest relative errors of each against the DSMC
mean. docs/sonine.md (the quasi-stationary model) quotes the numbers.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from closures import ModelII  # noqa: E402
from closures.kinetic.dsmc_formulas import enskog_collision_frequency  # noqa: E402
from closures.sonine_model import ModelIISonine  # noqa: E402
from closures.sonine_qs import ModelIISonineQS  # noqa: E402
from continuum.homogeneous import cool  # noqa: E402
from sonine_map import CASES, PHI, TH0, case_models, dsmc_mean  # noqa: E402

TRANSIENT_CPP = 5.0


def _max_rel(a, b, mask):
    return float(np.max(np.abs(a[mask] / b[mask] - 1.0))) if mask.any() else float("nan")


def run_case(name, n_particles, seeds, table):
    p, rest, fric, r0, cpp_end = case_models(name)
    om = enskog_collision_frequency(p, PHI, TH0)
    t = np.concatenate(([0.0], np.geomspace(0.05 / om, 1e6 / om, 160)))
    kw = dict(theta_r0=r0 * TH0, rtol=1e-8, atol=1e-10)
    dsmc = None
    if n_particles:
        t, dsmc = dsmc_mean(name, n_particles, seeds)
    mii = cool(ModelII(p, rest, fric), PHI, TH0, t[-1], t_eval=t, **kw)
    if dsmc is not None:
        cpp = dsmc["collisions_per_particle"]
    else:  # Enskog's frequency along Model II's Theta_T (trapezoid)
        f = om * np.sqrt(mii.theta_t / TH0)
        cpp = np.concatenate(([0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(t))))
        keep = cpp <= cpp_end
        t, cpp = t[keep], cpp[keep]
        mii = cool(ModelII(p, rest, fric), PHI, TH0, t[-1], t_eval=t, **kw)
    son = cool(ModelIISonine(p, rest, fric, **table), PHI, TH0, t[-1], t_eval=t, **kw)
    qs = cool(ModelIISonineQS(p, rest, fric, **table), PHI, TH0, t[-1], t_eval=t, **kw)
    early, late = cpp <= TRANSIENT_CPP, cpp > TRANSIENT_CPP
    out = dict(name=name, cpp_end=float(cpp[-1]),
               qs_vs_son_transient=(_max_rel(qs.theta_t, son.theta_t, early), _max_rel(qs.theta_r, son.theta_r, early)),
               qs_vs_son_after=(_max_rel(qs.theta_t, son.theta_t, late), _max_rel(qs.theta_r, son.theta_r, late)),
               qs_vs_son_end=(float(qs.theta_t[-1] / son.theta_t[-1] - 1), float(qs.theta_r[-1] / son.theta_r[-1] - 1)),
               ratio_end={k: float(r.theta_r[-1] / r.theta_t[-1]) for k, r in (("mii", mii), ("son", son), ("qs", qs))})
    if dsmc is not None:
        every = np.ones(t.size, bool)
        out["ratio_end"]["dsmc"] = float(dsmc["theta_r"][-1] / dsmc["theta_t"][-1])
        out["vs_dsmc"] = {k: (_max_rel(r.theta_t, dsmc["theta_t"], every), _max_rel(r.theta_r, dsmc["theta_r"], every))
                          for k, r in (("mii", mii), ("son", son), ("qs", qs))}
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="reference,reference_cold_spin,mu0.1_failure,steel_beta0.1,disks_mu0.3_beta0.5")
    ap.add_argument("--n-particles", type=int, default=50_000)
    ap.add_argument("--seeds", type=int, default=2)
    args = ap.parse_args(argv)
    table = dict(lam_max=30.0)
    for name in args.cases.split(","):
        if name not in CASES:
            ap.error(f"--cases: unknown case {name!r}; valid: {', '.join(CASES)}")
        r = run_case(name, args.n_particles, args.seeds, table)
        print(f"{name}: to {r['cpp_end']:.0f} collisions per particle")
        print("  qs vs evolved Sonine, max |rel diff| Theta_T, Theta_R: transient (<= 5 cpp) "
              f"{r['qs_vs_son_transient'][0]:.2e}, {r['qs_vs_son_transient'][1]:.2e}; after "
              f"{r['qs_vs_son_after'][0]:.2e}, {r['qs_vs_son_after'][1]:.2e}; at the end "
              f"{r['qs_vs_son_end'][0]:+.2e}, {r['qs_vs_son_end'][1]:+.2e}")
        print("  Theta_R/Theta_T at the end: " + ", ".join(f"{k} {v:.4f}" for k, v in r["ratio_end"].items()))
        if "vs_dsmc" in r:
            print("  max |rel err| against DSMC, Theta_T / Theta_R: " +
                  ", ".join(f"{k} {a:.4f} / {b:.4f}" for k, (a, b) in r["vs_dsmc"].items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
