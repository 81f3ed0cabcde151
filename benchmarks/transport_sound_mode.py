"""Benchmark: the sound mode of a freely cooling gas by the spatial DSMC against each transport family.

Run from the repository root:
    python benchmarks/transport_sound_mode.py [--dim 3] [--phi 0.1] [--e 0.8 0.9] [--seeds 16]
        [--n-particles 100000] [--box 20] [--csv docs/transport_families_sound.csv]
    python benchmarks/transport_sound_mode.py --table      # the CSV as a markdown table
    python benchmarks/transport_sound_mode.py --control-table   # inelastic rows over the elastic control

The set-up, the HCS scaling and the record x = (rho'_c, w_s, theta'_c) of
benchmarks/transport_heat_mode.py (itself on benchmarks/transport_families.py), started from a
velocity wave u_x = U sin(k x), U = 0.2 sqrt(Theta_0), at uniform phi and Theta: it excites the
two sound modes (a standing wave) and, at order k l, the heat mode. The linear theory
(closures.stability.longitudinal_real_matrix, with Garzo-Dufty's mu) has the damped sound pair
lambda_s = -gamma +- i omega [1/m per unit scaled time s = int sqrt(Theta) dt] per family.

Two fits of the records after ``skip`` collisions per particle, over the s in which the slower-damped
family's sound amplitude falls by ``efolds`` e-folds:
- family-free: x(s) = exp(-gamma s) (A cos(omega s) + B sin(omega s)) + C exp(r s) with free
  3-vectors A, B, C and free (gamma, omega, r): the sound pair and the heat mode with no family's
  eigenvectors, giving (gamma, omega) (on the linear theory's own x(s) it returns its eigenvalue
  exactly; a fit of w_s alone with a constant for the heat mode is 17 % off in gamma at e = 0.8);
- per family: the projection z = l . x on the family's complex left eigenvector l of lambda_s (free
  of the heat mode and of the other sound mode if the family's equations hold), fitted to
  z = A exp(lambda s) with complex A and lambda.
Standard errors: the seeds' spread over sqrt(seeds); the two halves of the seeds are also given for
the family-free fit. A rerun of the same (D, phi, e, L, N, skip, efolds) replaces its row.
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
from closures.scales import mean_free_path  # noqa: E402
from closures.stability import longitudinal_modes, longitudinal_real_matrix  # noqa: E402
from closures.transport import THEORIES, transport_for_model  # noqa: E402
from transport_families import _mean_se, merge_rows, particles  # noqa: E402
from transport_heat_mode import heat_theory, run_heat  # noqa: E402

U_SOUND = 0.2  # initial u_x amplitude over sqrt(Theta_0) (Mach about 0.1)
FAMILIES = tuple(THEORIES)  # ("lun", "garzo-dufty", "garzo-dufty-msa")


def sound_theory(dim, e, phi, box_mfp):
    """Per family: (lambda_s = -gamma + i omega [1/m], its complex left eigenvector of R); k [1/m]."""
    model = ClassicalKT(particles(dim), ConstantRestitution(e))
    k = 2.0 * math.pi / (box_mfp * mean_free_path(model, phi))
    out = {}
    for fam in FAMILIES:
        r = longitudinal_real_matrix(model, transport_for_model(model, theory=fam), phi, k)
        vals, left = np.linalg.eig(r.T)
        i = int(np.argmax(vals.imag))
        out[fam] = (complex(vals[i]), left[:, i])
    return out, k


def fit_free(s, x, lam0, r0):
    """(gamma, omega, r) [1/m] of x(s) = exp(-gamma s)(A cos(omega s) + B sin(omega s)) + C exp(r s),
    x (records, 3) and A, B, C free 3-vectors: one damped oscillation and one real mode, with no
    family's eigenvectors (least squares, the amplitudes solved linearly for each (gamma, omega, r))."""
    from scipy.optimize import least_squares

    t = s - s[0]

    def resid(p):
        g, om, r = p
        basis = np.stack([np.exp(-g * t) * np.cos(om * t), np.exp(-g * t) * np.sin(om * t), np.exp(r * t)], axis=1)
        amp, *_ = np.linalg.lstsq(basis, x, rcond=None)
        return (basis @ amp - x).ravel()

    sc = [abs(lam0.real), abs(lam0.imag), abs(lam0.real)]
    return tuple(least_squares(resid, [-lam0.real, lam0.imag, r0], x_scale=sc).x)


def fit_complex(s, z, lam0):
    """lambda (complex) [1/m] of z = A exp(lambda s), A complex (least squares on Re and Im)."""
    from scipy.optimize import least_squares

    x = s - s[0]

    def resid(p):
        d = (p[0] + 1j * p[1]) * np.exp((p[2] + 1j * p[3]) * x) - z
        return np.concatenate([d.real, d.imag])

    a0 = z[0]
    r = least_squares(resid, [a0.real, a0.imag, lam0.real, lam0.imag],
                      x_scale=[abs(a0) + 1e-3, abs(a0) + 1e-3, abs(lam0.real), abs(lam0.imag)])
    return complex(r.x[2], r.x[3])


def measure(dim, e, phi, seeds, *, box_mfp=20.0, n_particles=100_000, skip_collisions=6.0, efolds=3.0):
    pred, k = sound_theory(dim, e, phi, box_mfp)
    lam_mfp = mean_free_path(ClassicalKT(particles(dim), ConstantRestitution(e)), phi)
    s_span = efolds / min(-v[0].real for v in pred.values())
    heat_rate = heat_theory(dim, e, phi, box_mfp)[0]["garzo_dufty"][0]  # the start of the real mode's fit
    free, proj = [], {f: [] for f in FAMILIES}
    coll, wall = 0, 0.0
    for sd in seeds:
        t0 = time.perf_counter()
        s, x, cpp, c = run_heat(dim, e, phi, box_mfp=box_mfp, n_particles=n_particles, seed=sd,
                                skip_collisions=skip_collisions, sound=U_SOUND, s_span=s_span)
        wall += time.perf_counter() - t0
        coll += c
        keep = cpp >= skip_collisions
        free.append(fit_free(s[keep], x[keep], pred["garzo-dufty"][0], heat_rate)[:2])
        for f in FAMILIES:
            proj[f].append(fit_complex(s[keep], x[keep] @ pred[f][1], pred[f][0]))
    free = np.array(free)
    row = {"dim": dim, "phi": phi, "e": e, "box_mfp": box_mfp, "k_mfp": k * lam_mfp,
           "n_particles": n_particles, "skip": skip_collisions, "efolds": efolds,
           "seeds": len(free), "first_seed": min(seeds), "u0": U_SOUND,
           "collisions_per_particle": 2.0 * coll / (n_particles * len(free))}
    row["gamma_free"], row["gamma_free_se"] = _mean_se(free[:, 0])
    row["omega_free"], row["omega_free_se"] = _mean_se(free[:, 1])
    half = len(free) // 2
    for name, part in (("a", free[:half]), ("b", free[half:])):
        row[f"gamma_free_half_{name}"] = _mean_se(part[:, 0])[0]
        row[f"omega_free_half_{name}"] = _mean_se(part[:, 1])[0]
    for f in FAMILIES:
        key = f.replace("-", "_")
        v = np.array(proj[f])
        row[f"gamma_{key}"], row[f"omega_{key}"] = -pred[f][0].real, pred[f][0].imag
        row[f"gamma_proj_{key}"], row[f"gamma_proj_{key}_se"] = _mean_se(-v.real)
        row[f"omega_proj_{key}"], row[f"omega_proj_{key}_se"] = _mean_se(v.imag)
    row["wall_s"] = wall
    row["gamma_free_per_seed"] = ";".join(f"{g:.5g}" for g in free[:, 0])
    row["omega_free_per_seed"] = ";".join(f"{o:.5g}" for o in free[:, 1])
    return row


def table(path):
    """The CSV as the markdown table of docs/transport_families.md."""
    with Path(path).open() as fh:
        rows = list(csv.DictReader(fh))
    print("| D | phi | e | L/l | skip, e-folds | seeds | coll./particle | gamma DSMC (free fit) | halves | "
          "gamma Lun | gamma GD | gamma DSMC (Lun proj., GD proj.) | omega DSMC (free fit) | halves | omega Lun | "
          "omega GD | omega DSMC (Lun proj., GD proj.) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        f = {k: float(v) for k, v in r.items() if not k.endswith("per_seed") and v != ""}
        print(f"| {int(f['dim'])} | {f['phi']:g} | {f['e']:g} | {f['box_mfp']:g} | {f['skip']:g}, {f['efolds']:g} | "
              f"{int(f['seeds'])} | {f['collisions_per_particle']:.0f} | "
              f"{f['gamma_free']:.4g} +- {f['gamma_free_se']:.2g} | {f['gamma_free_half_a']:.4g}, {f['gamma_free_half_b']:.4g} | "
              f"{f['gamma_lun']:.4g} | {f['gamma_garzo_dufty']:.4g} | "
              f"{f['gamma_proj_lun']:.4g} +- {f['gamma_proj_lun_se']:.2g}, "
              f"{f['gamma_proj_garzo_dufty']:.4g} +- {f['gamma_proj_garzo_dufty_se']:.2g} | "
              f"{f['omega_free']:.4g} +- {f['omega_free_se']:.2g} | {f['omega_free_half_a']:.4g}, {f['omega_free_half_b']:.4g} | "
              f"{f['omega_lun']:.4g} | {f['omega_garzo_dufty']:.4g} | "
              f"{f['omega_proj_lun']:.4g} +- {f['omega_proj_lun_se']:.2g}, "
              f"{f['omega_proj_garzo_dufty']:.4g} +- {f['omega_proj_garzo_dufty_se']:.2g} |")


def no_mu(dim, e, phi, box_mfp):
    """Garzo-Dufty's sound eigenvalue without its mu term (closures.stability, mu=False) [1/m]."""
    model = ClassicalKT(particles(dim), ConstantRestitution(e))
    k = 2.0 * math.pi / (box_mfp * mean_free_path(model, phi))
    ev = longitudinal_modes(model, transport_for_model(model, theory="garzo-dufty"), phi, k, mu=False)
    return complex(ev[np.argmax(ev.imag)])


def control_table(path):
    """Each inelastic row's gamma and omega (the free fit, and the projection on GD's eigenvector)
    divided by the elastic row's DSMC/theory ratio of the same fit at the same (D, phi, L, N, skip,
    e-folds), against Lun, GD and GD without mu: the markdown table of docs/transport_families.md."""
    with Path(path).open() as fh:
        rows = [{k: float(v) for k, v in r.items() if not k.endswith("per_seed") and v != ""}  # "": a family added later
                for r in csv.DictReader(fh)]
    same = ("dim", "phi", "box_mfp", "n_particles", "skip", "efolds")

    def over(r, c, name, se, theory):
        ctrl = c[name] / c[theory]
        v = r[name] / ctrl
        return f"{v:.4g} +- {v * math.hypot(r[se] / r[name], c[se] / c[name]):.2g} ({ctrl:.3f})"

    print("| D | phi | e | L/l | skip | seeds | gamma: free fit (control) | GD projection (control) | Lun | GD | GD no mu | "
          "omega: free fit (control) | GD projection (control) | Lun | GD | GD no mu |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        el = [c for c in rows if c["e"] == 1.0 and all(c[k] == r[k] for k in same)]
        if r["e"] == 1.0 or not el:
            continue
        c = el[0]
        nm = no_mu(int(r["dim"]), r["e"], r["phi"], r["box_mfp"])
        print(f"| {int(r['dim'])} | {r['phi']:g} | {r['e']:g} | {r['box_mfp']:g} | {r['skip']:g} | {int(r['seeds'])} | "
              f"{over(r, c, 'gamma_free', 'gamma_free_se', 'gamma_lun')} | "
              f"{over(r, c, 'gamma_proj_garzo_dufty', 'gamma_proj_garzo_dufty_se', 'gamma_lun')} | "
              f"{r['gamma_lun']:.4g} | {r['gamma_garzo_dufty']:.4g} | {-nm.real:.4g} | "
              f"{over(r, c, 'omega_free', 'omega_free_se', 'omega_lun')} | "
              f"{over(r, c, 'omega_proj_garzo_dufty', 'omega_proj_garzo_dufty_se', 'omega_lun')} | "
              f"{r['omega_lun']:.4g} | {r['omega_garzo_dufty']:.4g} | {nm.imag:.4g} |")


KEY = ("dim", "phi", "e", "box_mfp", "n_particles", "skip", "efolds")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dim", type=int, default=3)
    ap.add_argument("--phi", type=float, nargs="+", default=[0.1])
    ap.add_argument("--e", type=float, nargs="+", default=[0.8, 0.9])
    ap.add_argument("--box", type=float, default=20.0)
    ap.add_argument("--n-particles", type=int, default=100_000)
    ap.add_argument("--seeds", type=int, default=16)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--skip", type=float, default=6.0, help="start-up, collisions per particle")
    ap.add_argument("--efolds", type=float, default=3.0, help="span: e-folds of the slower-damped family's sound")
    ap.add_argument("--csv", default="docs/transport_families_sound.csv")
    ap.add_argument("--table", action="store_true", help="print the CSV as a markdown table and stop")
    ap.add_argument("--control-table", action="store_true",
                    help="print the inelastic rows over the elastic control as a markdown table and stop")
    a = ap.parse_args(argv)
    path = Path(a.csv)
    if a.table:
        return table(path)
    if a.control_table:
        return control_table(path)
    for phi in a.phi:
        for e in a.e:
            t0 = time.perf_counter()
            row = measure(a.dim, e, phi, range(a.first_seed, a.first_seed + a.seeds), box_mfp=a.box,
                          n_particles=a.n_particles, skip_collisions=a.skip, efolds=a.efolds)
            print(f"{a.dim}D sound phi={phi:g} e={e:g} L={a.box:g} l: gamma DSMC {row['gamma_free']:.4g} +- "
                  f"{row['gamma_free_se']:.2g} (Lun {row['gamma_lun']:.4g}, GD {row['gamma_garzo_dufty']:.4g}); "
                  f"omega DSMC {row['omega_free']:.4g} +- {row['omega_free_se']:.2g} (Lun {row['omega_lun']:.4g}, "
                  f"GD {row['omega_garzo_dufty']:.4g}) 1/m; {row['collisions_per_particle']:.0f} coll/particle, "
                  f"{time.perf_counter() - t0:.0f} s", flush=True)
            merge_rows(path, row, KEY)


if __name__ == "__main__":
    main()
