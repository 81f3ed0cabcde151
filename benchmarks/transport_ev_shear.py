"""Benchmark: the shear wave of a gas with the paper's e(v) by the spatial DSMC: transport at e0 or at e_eff(Theta)?

Run from the repository root:
    python benchmarks/transport_ev_shear.py [--phi 0.1] [--theta 2e-3] [--seeds 16] [--box 20]
        [--csv docs/transport_families_ev.csv]
    python benchmarks/transport_ev_shear.py --table

The shear wave of benchmarks/transport_families.py (3D smooth spheres, a periodic 1D box of
``box`` mean free paths, u_y = U sin(kx)) with the paper's steel restitution law
e(v) = e0 [1 - A exp(-(v/Va)^2)] (closures.restitution.VelocityDependentRestitution, e0 = 0.9,
A = 0.4, Va^2 = 0.02 m^2/s^2: cases._common STEEL_*) instead of a constant e. The velocities are
rescaled to Theta_0 = ``theta`` after each segment (transport_families.hcs_run): with e(v) that is
a thermostat holding the gas near Theta_0, where the classical model's effective restitution
e_eff(Theta_0) = sqrt(1 - X(Theta_0)) (closures.models) lies well below e0 (0.72 at 2e-3 m^2/s^2).
The fits of transport_families.fit give the DSMC's viscous rate nu_hat k^2 = zeta_hat/2 - lambda
and cooling rate zeta_hat [1/m per unit s = int sqrt(Theta) dt]. Against them: nu_hat k^2 =
eta_hat k^2/(rho phi) of each family (closures.transport.THEORIES) with its e_eff taken at high
temperature (e0) or at Theta_0 (``transport_for_model(model, theta_t=Theta_0)``), and the model's
zeta_hat at e0 and at e_eff(Theta_0). Standard errors: the seeds' spread over sqrt(seeds).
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

from cases._common import STEEL_A, STEEL_E0, STEEL_VA2_M2_S2  # noqa: E402
from closures import ClassicalKT, ConstantRestitution  # noqa: E402
from closures.restitution import VelocityDependentRestitution  # noqa: E402
from closures.scales import mean_free_path  # noqa: E402
from closures.stability import hcs_coefficients  # noqa: E402
from closures.transport import THEORIES, transport_for_model  # noqa: E402
from transport_families import _mean_se, fit, merge_rows, particles, run_shear  # noqa: E402

DIM = 3


def law():
    return VelocityDependentRestitution(STEEL_E0, STEEL_A, math.sqrt(STEEL_VA2_M2_S2))


def predictions(phi, theta, box_mfp):
    """e_eff(theta); per (family, "e0" | "eff"): nu_hat k^2 [1/m]; zeta_hat at e0 and at e_eff [1/m]."""
    model = ClassicalKT(particles(DIM), law())
    e_eff = float(model.effective_restitution(theta))
    k = 2.0 * math.pi / (box_mfp * mean_free_path(model, phi))
    out = {}
    for fam in THEORIES:
        for tag, th in (("e0", None), ("eff", theta)):
            c = hcs_coefficients(model, transport_for_model(model, theory=fam, theta_t=th), phi)
            out[(fam, tag)] = c.nu_hat * k * k
    zeta = {tag: hcs_coefficients(m, transport_for_model(m), phi).zeta_hat
            for tag, m in (("e0", ClassicalKT(particles(DIM), ConstantRestitution(STEEL_E0))),
                           ("eff", ClassicalKT(particles(DIM), ConstantRestitution(e_eff))))}
    return e_eff, out, zeta, k


def measure(phi, theta, seeds, *, box_mfp=20.0, n_particles=100_000, skip_collisions=8.0):
    e_eff, pred, zeta, k = predictions(phi, theta, box_mfp)
    lams, zetas, coll, wall = [], [], 0, 0.0
    for sd in seeds:
        t0 = time.perf_counter()
        s, w, th, cpp, c = run_shear(DIM, e_eff, phi, box_mfp=box_mfp, n_particles=n_particles, seed=sd,
                                     skip_collisions=skip_collisions, restitution=law(), theta0=theta)
        wall += time.perf_counter() - t0
        coll += c
        lam, z = fit(s, w, th, cpp, skip_collisions)
        lams.append(lam)
        zetas.append(z)
    lams, zetas = np.array(lams), np.array(zetas)
    visc = 0.5 * zetas - lams
    row = {"dim": DIM, "phi": phi, "theta0": theta, "e_eff": e_eff, "box_mfp": box_mfp,
           "n_particles": n_particles, "seeds": len(lams), "first_seed": min(seeds),
           "collisions_per_particle": 2.0 * coll / (n_particles * len(lams))}
    row["zeta_dsmc"], row["zeta_dsmc_se"] = _mean_se(zetas)
    row["zeta_model_e0"], row["zeta_model_eff"] = zeta["e0"], zeta["eff"]
    row["visc_dsmc"], row["visc_dsmc_se"] = _mean_se(visc)
    for (fam, tag), v in pred.items():
        key = f"{fam.replace('-', '_')}_{tag}"
        row[f"visc_{key}"] = v
        row[f"ratio_{key}"] = row["visc_dsmc"] / v
        row[f"ratio_{key}_se"] = row["visc_dsmc_se"] / v
    row["wall_s"] = wall
    row["visc_per_seed"] = ";".join(f"{v:.6g}" for v in visc)
    return row


def table(path):
    with Path(path).open() as fh:
        rows = list(csv.DictReader(fh))
    print("| phi | Theta_0 [m^2/s^2] | e_eff | seeds | coll./particle | zeta DSMC | zeta at e0 | zeta at e_eff | "
          "nu k^2 DSMC [1/m] | DSMC/Lun(e0) | DSMC/Lun(e_eff) | DSMC/GD(e0) | DSMC/GD(e_eff) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        f = {k: float(v) for k, v in r.items() if k != "visc_per_seed"}
        rat = " | ".join(f"{f[f'ratio_{k}']:.3f} +- {f[f'ratio_{k}_se']:.3f}"
                         for k in ("lun_e0", "lun_eff", "garzo_dufty_e0", "garzo_dufty_eff"))
        print(f"| {f['phi']:g} | {f['theta0']:g} | {f['e_eff']:.3f} | {int(f['seeds'])} | {f['collisions_per_particle']:.0f} | "
              f"{f['zeta_dsmc']:.4g} +- {f['zeta_dsmc_se']:.2g} | {f['zeta_model_e0']:.4g} | {f['zeta_model_eff']:.4g} | "
              f"{f['visc_dsmc']:.4g} +- {f['visc_dsmc_se']:.2g} | {rat} |")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--phi", type=float, default=0.1)
    ap.add_argument("--theta", type=float, nargs="+", default=[2e-3], help="Theta_0 [m^2/s^2]")
    ap.add_argument("--box", type=float, default=20.0)
    ap.add_argument("--n-particles", type=int, default=100_000)
    ap.add_argument("--seeds", type=int, default=16)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--csv", default="docs/transport_families_ev.csv")
    ap.add_argument("--table", action="store_true")
    a = ap.parse_args(argv)
    path = Path(a.csv)
    if a.table:
        return table(path)
    for theta in a.theta:
        t0 = time.perf_counter()
        row = measure(a.phi, theta, range(a.first_seed, a.first_seed + a.seeds), box_mfp=a.box,
                      n_particles=a.n_particles)
        print(f"e(v) phi={a.phi:g} Theta0={theta:g} (e_eff {row['e_eff']:.3f}): nu k^2 DSMC {row['visc_dsmc']:.4g} +- "
              f"{row['visc_dsmc_se']:.2g}; /Lun(e0) {row['ratio_lun_e0']:.3f}, /Lun(e_eff) {row['ratio_lun_eff']:.3f}, "
              f"/GD(e0) {row['ratio_garzo_dufty_e0']:.3f}, /GD(e_eff) {row['ratio_garzo_dufty_eff']:.3f}; zeta DSMC "
              f"{row['zeta_dsmc']:.4g} +- {row['zeta_dsmc_se']:.2g} (e0 {row['zeta_model_e0']:.4g}, e_eff "
              f"{row['zeta_model_eff']:.4g}); {time.perf_counter() - t0:.0f} s", flush=True)
        merge_rows(path, row, ("phi", "theta0", "box_mfp", "n_particles"))


if __name__ == "__main__":
    main()
