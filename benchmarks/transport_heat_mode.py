"""Benchmark: the heat mode of a freely cooling gas by the spatial DSMC against each transport family.

Run from the repository root:
    python benchmarks/transport_heat_mode.py [--dim 3] [--phi 0.1] [--e 0.6 0.8 0.9 1] [--seeds 8]
        [--n-particles 100000] [--box 20] [--csv docs/transport_families_heat.csv]
    python benchmarks/transport_heat_mode.py --table      # the CSV as a markdown table

The set-up, the HCS scaling (velocities rescaled to Theta_0 after each segment of scaled time
s = int sqrt(Theta) dt) and the start-up of benchmarks/transport_families.py, with an isobaric
temperature wave instead of the shear wave: theta' = eps cos(k x), rho' = -(Z/A1) eps cos(k x)
(uniform p = p_hat(phi) Theta at first order; eps = 0.1; Z, A1 of closures.stability). Recorded per
segment: x = (rho'_c, w_s, theta'_c), the cos(kx) part of the relative density (counts) and of
the cell Theta_T over the mean Theta_T, and the sin(kx) part of u_x over sqrt(Theta_T). The
linear theory (closures.stability, the real form R of the longitudinal matrix acting on x, with
the Garzo-Dufty density-gradient heat flux mu) has one real eigenvalue lambda_h per family (the
heat mode; the other two are the damped sound pair). Per family, the DSMC's x(s) is projected on
that family's left eigenvector of lambda_h and the projection fitted to A exp(lambda s) after the
start-up, over the s in which the elastic gas's heat mode would fall by 1.5 e-folds. If the
family's equations hold, the projection carries no sound and lambda = lambda_h. A third variant is
Garzo-Dufty without mu (closures.stability with mu=False), a fourth its modified Sonine
approximation ("garzo-dufty-msa", with mu).
The two families share the pressure (Enskog) and the sink; their conductivities differ by a
factor 1.1 (e = 0.95) to 2.3 (e = 0.6) and Garzo-Dufty adds mu.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from closures import ClassicalKT, ConstantRestitution  # noqa: E402
from closures.kinetic.dsmc_formulas import enskog_collision_frequency  # noqa: E402
from closures.scales import mean_free_path  # noqa: E402
from closures.stability import hcs_coefficients, longitudinal_real_matrix  # noqa: E402
from closures.transport import transport_for_model  # noqa: E402
from continuum.dsmc.spatial import initial_state  # noqa: E402
from transport_families import THETA0, hcs_run, merge_rows, particles  # noqa: E402

EPS = 0.1
#: (name, theory, with mu): the two families, Garzo-Dufty without its mu term, and Garzo-Dufty in the
#: modified Sonine approximation (Garzo, Santos & Montanero 2007) with its mu
VARIANTS = (("lun", "lun", True), ("garzo_dufty", "garzo-dufty", True), ("garzo_dufty_no_mu", "garzo-dufty", False),
            ("garzo_dufty_msa", "garzo-dufty-msa", True))


def heat_theory(dim, e, phi, box_mfp):
    """Per variant (lambda_h [1/m], left eigenvector of R at it); and k [1/m], l [m], Z/A1."""
    model = ClassicalKT(particles(dim), ConstantRestitution(e))
    lam = mean_free_path(model, phi)
    k = 2.0 * math.pi / (box_mfp * lam)
    out = {}
    for name, fam, mu in VARIANTS:
        tr = transport_for_model(model, theory=fam)
        r = longitudinal_real_matrix(model, tr, phi, k, mu)
        vals, left = np.linalg.eig(r.T)
        real = np.flatnonzero(np.abs(vals.imag) < 1e-9 * np.abs(vals).max())
        i = real[np.argmax(vals.real[real])]
        out[name] = (float(vals[i].real), left[:, i].real)
    c = hcs_coefficients(model, transport_for_model(model), phi)
    return out, k, lam, c.z / c.a1


def run_heat(dim, e, phi, *, box_mfp=20.0, n_particles=100_000, seed=0, skip_collisions=8.0,
             efolds=1.5, sound=None, s_span=None, **kw):
    """One run: (s [m], x (records, 3), collisions per particle, collisions) (module docstring).
    ``sound``: instead of the temperature wave, u_x = sound sqrt(Theta_0) sin(k x) at uniform phi and
    Theta (benchmarks/transport_sound_mode.py); ``s_span`` [m]: the fitted span instead of
    ``efolds`` of the elastic heat mode."""
    p = particles(dim)
    pred, k, lam, z_a1 = heat_theory(dim, e, phi, box_mfp)
    length = box_mfp * lam
    if s_span is None:
        s_span = efolds / abs(heat_theory(dim, 1.0, phi, box_mfp)[0]["lun"][0])
    s_total = skip_collisions / enskog_collision_frequency(p, phi, 1.0) + s_span
    if sound is None:
        a = z_a1 * EPS
        state = initial_state(p, [length], n_particles, THETA0, seed=seed,
                              density=lambda x: (1.0 - a * np.cos(k * x[:, 0])) / (1.0 + a),
                              temperature=lambda x: THETA0 * (1.0 + EPS * np.cos(k * x[:, 0])))
    else:
        def velocity(x):
            u = np.zeros((len(x), 3))
            u[:, 0] = sound * math.sqrt(THETA0) * np.sin(k * x[:, 0])
            return u

        state = initial_state(p, [length], n_particles, THETA0, seed=seed, velocity=velocity)
    state[:, 3:6] -= state[:, 3:6].mean(axis=0)

    def observe(r, theta):
        cnt, x = r.samples[-1], r.centres[0]
        rho = 2.0 * float(np.sum(cnt * np.cos(k * x)) / cnt.sum())
        w = 2.0 * float(np.sum(cnt * r.u[-1, :, 0] * np.sin(k * x)) / cnt.sum()) / math.sqrt(theta)
        th = 2.0 * float(np.mean(r.theta_t[-1] * np.cos(k * x))) / theta
        return rho, w, th

    s, _, coll, x, collisions = hcs_run(dim, e, phi, state, length, s_total, observe, seed=seed,
                                        box_mfp=box_mfp, **kw)
    return s[1:], np.array(x), coll[1:], collisions


def fit_projection(s, y):
    """lambda [1/m] of y = A exp(lambda s) (least squares on y)."""
    from scipy.optimize import curve_fit

    x = s - s[0]
    lin = np.polyfit(x, np.log(np.maximum(np.abs(y), 1e-12)), 1)
    (_, lam), _ = curve_fit(lambda x, a, r: a * np.exp(r * x), x, y, p0=[np.sign(y[0]) * np.exp(lin[1]), lin[0]])
    return lam


def measure(dim, e, phi, seeds, *, box_mfp=20.0, n_particles=100_000, skip_collisions=8.0, efolds=1.5):
    pred, k, lam_mfp, _ = heat_theory(dim, e, phi, box_mfp)
    rates = {v[0]: [] for v in VARIANTS}
    coll, wall = 0, 0.0
    for sd in seeds:
        t0 = time.perf_counter()
        s, x, cpp, c = run_heat(dim, e, phi, box_mfp=box_mfp, n_particles=n_particles, seed=sd,
                                skip_collisions=skip_collisions, efolds=efolds)
        wall += time.perf_counter() - t0
        coll += c
        keep = cpp >= skip_collisions
        for f in rates:
            rates[f].append(fit_projection(s[keep], x[keep] @ pred[f][1]))
    row = {"dim": dim, "phi": phi, "e": e, "box_mfp": box_mfp, "k_mfp": k * lam_mfp,
           "n_particles": n_particles, "skip": skip_collisions, "efolds": efolds,
           "seeds": len(seeds), "first_seed": min(seeds),
           "collisions_per_particle": 2.0 * coll / (n_particles * len(seeds))}
    for key in rates:
        f = key
        v = np.array(rates[f])
        row[f"lambda_h_{key}"] = pred[f][0]
        row[f"lambda_dsmc_proj_{key}"] = v.mean()
        row[f"lambda_dsmc_proj_{key}_se"] = v.std(ddof=1) / math.sqrt(len(v))
        row[f"sigma_{key}"] = (v.mean() - pred[f][0]) / row[f"lambda_dsmc_proj_{key}_se"]
    row["wall_s"] = wall
    return row


def table(path):
    """The CSV as the markdown table of docs/transport_families.md."""
    with Path(path).open() as fh:
        rows = list(csv.DictReader(fh))
    names = [v[0] for v in VARIANTS]
    print("| D | phi | e | L/l | skip, e-folds | seeds | coll./particle | " + " | ".join(
        f"{n}: DSMC | theory | sigma" for n in names) + " |")
    print("|---|---|---|---|---|---|---|" + "---|---|---|" * len(names))
    for r in rows:
        f = {k: float(v) for k, v in r.items() if v != ""}  # "": a variant added after the row was measured
        print(f"| {int(f['dim'])} | {f['phi']:g} | {f['e']:g} | {f['box_mfp']:g} | {f.get('skip', 8):g}, "
              f"{f.get('efolds', 1.5):g} | {int(f['seeds'])} | "
              f"{f['collisions_per_particle']:.0f} | " + " | ".join(
                  f"{f[f'lambda_dsmc_proj_{n}']:.4g} +- {f[f'lambda_dsmc_proj_{n}_se']:.2g} | "
                  f"{f[f'lambda_h_{n}']:.4g} | {f[f'sigma_{n}']:+.1f}" if f"lambda_dsmc_proj_{n}" in f else "- | - | -"
                  for n in names) + " |")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dim", type=int, default=3)
    ap.add_argument("--phi", type=float, nargs="+", default=[0.1])
    ap.add_argument("--e", type=float, nargs="+", default=[0.6, 0.8, 0.9, 1.0])
    ap.add_argument("--box", type=float, default=20.0)
    ap.add_argument("--n-particles", type=int, default=100_000)
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--csv", default="docs/transport_families_heat.csv")
    ap.add_argument("--skip", type=float, default=8.0, help="start-up, collisions per particle")
    ap.add_argument("--efolds", type=float, default=1.5, help="span: e-folds of the elastic heat mode")
    ap.add_argument("--table", action="store_true", help="print the CSV as a markdown table and stop")
    a = ap.parse_args(argv)
    path = Path(a.csv)
    if a.table:
        return table(path)
    for phi in a.phi:
        for e in a.e:
            t0 = time.perf_counter()
            row = measure(a.dim, e, phi, range(a.first_seed, a.first_seed + a.seeds), box_mfp=a.box,
                          n_particles=a.n_particles, skip_collisions=a.skip, efolds=a.efolds)
            print(f"{a.dim}D heat phi={phi:g} e={e:g} L={a.box:g} l: " + "; ".join(
                f"{f}: DSMC {row[f'lambda_dsmc_proj_{f}']:.4g} +- {row[f'lambda_dsmc_proj_{f}_se']:.2g}, "
                f"theory {row[f'lambda_h_{f}']:.4g} 1/m" for f, _, _ in VARIANTS)
                + f"; {row['collisions_per_particle']:.0f} coll/particle, {time.perf_counter() - t0:.0f} s", flush=True)
            merge_rows(path, row, ("dim", "phi", "e", "box_mfp", "n_particles", "skip", "efolds"),
                       {"skip": 8.0, "efolds": 1.5})  # rows written before the skip/efolds columns had these


if __name__ == "__main__":
    main()
