"""Benchmark: the scene hot_slab at the hydrodynamic level with each transport family against the spatial DSMC.

Run from the repository root:
    python benchmarks/transport_hot_slab.py [--seeds 8] [--n-particles 200000] [--bins 140]
        [--csv docs/transport_families_slab.csv]
    python benchmarks/transport_hot_slab.py --table      # the CSV as a markdown table

The scene cases.scenes.hot_slab at its defaults (3D steel spheres, smooth, constant e = 0.9,
phi = 0.05, a periodic box of 70 Enskog mean free paths, the middle quarter 4 times hotter at
uniform density, at rest, t_end = 1.5 Haff times of the cold gas), with ``bins`` cells, run at the
hydrodynamic level once per transport family (closures.transport.THEORIES, the scene's
``transport``: "lun" = Lun et al. 1984, "garzo-dufty" = Garzo & Dufty 1999 with mu). The Enskog
DSMC (continuum.dsmc.spatial, partners at contact distance, the scene's g0 closure) starts from
the same fields (uniform positions, a local Maxwellian at the scene's Theta_T0(x)) with 2 ``bins``
cells, each pair averaged onto one hydro cell (the hydro at ``hydro_refine`` times the cells is
averaged onto the same bins); its records average the last ``window`` t_end before each record
time (default 0: the record's step), with t_end/STEPS steps. At each record time t/t_end in RECORDS: the relative L1 errors
    E_Theta = sum |Theta_hydro - Theta_DSMC| / sum Theta_DSMC,  E_phi = sum |phi_hydro - phi_DSMC| / sum phi_DSMC
(cell sums) per family, and the DSMC's own noise floor, the same sums of sqrt(2/pi) times the
per-cell standard error over seeds (the expected L1 of pure noise). Also the DSMC's and each
family's largest phi and mean Theta_T [m^2/s^2].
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

from cases.scenes import hot_slab  # noqa: E402
from closures.transport import THEORIES, transport_for_model  # noqa: E402
from continuum.dsmc.spatial import initial_state, simulate  # noqa: E402

RECORDS = (0.1, 0.3, 0.6, 1.0)  # record times over t_end
WINDOW = 0.0  # the DSMC's averaging window over t_end (a window w biases Theta_T up by about w t_end/(t0 + t), t0 the Haff time)
STEPS = 1000  # DSMC steps to t_end: the records fall on steps; at most 0.1 collisions per particle per step
FAMILIES = tuple(THEORIES)


def hydro_profiles(bins, theory, refine=1):
    """(phi, Theta_T) at the record times, shape (records, bins), of the scene with ``theory``'s
    transport, run at ``refine`` times ``bins`` cells and averaged over each group of ``refine``."""
    sc = hot_slab(cells=bins * refine, level="hydrodynamic")
    sc.transport = transport_for_model(sc.model, theory=theory)
    sc.n_frames = 11  # frames at t_end/10 steps: RECORDS fall on frames
    res, eq = sc.run_field(keep_snapshots=True)
    times = np.array(sorted(res.snapshots))
    out_phi, out_th = [], []
    for f in RECORDS:
        t = times[np.argmin(np.abs(times - f * sc.t_end))]
        if abs(t - f * sc.t_end) > 1e-6 * sc.t_end:
            raise RuntimeError(f"no frame at t = {f} t_end (frames {times / sc.t_end})")
        snap = res.snapshots[t]
        phi, th = np.asarray(snap["phi"]).ravel(), np.asarray(snap["theta_t"]).ravel()
        out_phi.append(phi.reshape(bins, refine).mean(axis=1))
        out_th.append((phi * th).reshape(bins, refine).sum(axis=1) / phi.reshape(bins, refine).sum(axis=1))
    return np.array(out_phi), np.array(out_th), sc


def dsmc_profiles(sc, bins, seed, n_particles, window=WINDOW):
    """(phi, Theta_T) at the record times, shape (records, bins), of one DSMC run of the scene."""
    m = sc.model
    (lo, hi), = sc.box
    state = initial_state(m.particles, [(lo, hi)], n_particles, 1.0, seed=seed,
                          temperature=lambda x: sc.theta_t0(x[:, 0]))
    r = simulate(m.particles, m.restitution, None, phi=sc.phi, box=[(lo, hi)], cells=[2 * bins],
                 t_eval=[f * sc.t_end for f in RECORDS], window=window * sc.t_end, state=state,
                 dt=sc.t_end / STEPS, seed=seed, enskog=True, radial=m.radial)
    cnt = r.samples
    phi = r.phi.reshape(len(RECORDS), bins, 2).mean(axis=2)
    th = (cnt * r.theta_t).reshape(len(RECORDS), bins, 2).sum(axis=2) / cnt.reshape(len(RECORDS), bins, 2).sum(axis=2)
    return phi, th, r.info["collisions"]


def l1(a, b):
    return float(np.sum(np.abs(a - b)) / np.sum(b))


def measure(seeds, bins, n_particles, window=WINDOW, refine=1):
    hydro = {}
    sc = None
    for fam in FAMILIES:
        t0 = time.perf_counter()
        p_, t_, sc = hydro_profiles(bins, fam, refine)
        hydro[fam] = (p_, t_)
        print(f"hydro {fam}: {time.perf_counter() - t0:.0f} s", flush=True)
    phis, ths, coll = [], [], 0
    t0 = time.perf_counter()
    for sd in seeds:
        p_, t_, c = dsmc_profiles(sc, bins, sd, n_particles, window)
        phis.append(p_)
        ths.append(t_)
        coll += c
    wall = time.perf_counter() - t0
    phis, ths = np.array(phis), np.array(ths)
    n = len(seeds)
    mp, mt = phis.mean(axis=0), ths.mean(axis=0)
    sp, st = phis.std(axis=0, ddof=1) / math.sqrt(n), ths.std(axis=0, ddof=1) / math.sqrt(n)
    c = math.sqrt(2.0 / math.pi)
    rows = []
    for i, f in enumerate(RECORDS):
        row = {"t_over_t_end": f, "t_s": f * sc.t_end, "bins": bins, "hydro_refine": refine, "window": window,
               "n_particles": n_particles, "seeds": n,
               "collisions_per_particle": 2.0 * coll / (n_particles * n),
               "noise_theta": c * float(np.sum(st[i]) / np.sum(mt[i])),
               "noise_phi": c * float(np.sum(sp[i]) / np.sum(mp[i])),
               "phi_max_dsmc": float(mp[i].max()), "theta_mean_dsmc": float(mt[i].mean())}
        for fam in FAMILIES:
            key = fam.replace("-", "_")
            hp, ht = hydro[fam]
            row[f"l1_theta_{key}"] = l1(ht[i], mt[i])
            row[f"l1_phi_{key}"] = l1(hp[i], mp[i])
            row[f"phi_max_{key}"] = float(hp[i].max())
            row[f"theta_mean_{key}"] = float(ht[i].mean())
        row["dsmc_wall_s"] = wall
        rows.append(row)
    return rows, (mp, mt, sp, st, hydro)


def table(path):
    with Path(path).open() as fh:
        rows = list(csv.DictReader(fh))
    print("| hydro cells | DSMC window/t_end | t/t_end | seeds | L1 Theta: Lun | GD | DSMC noise | L1 phi: Lun | GD | DSMC noise | phi_max DSMC | Lun | GD | "
          "mean Theta DSMC [m^2/s^2] | Lun | GD |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        f = {k: float(v) for k, v in r.items()}
        print(f"| {int(f['bins'] * f['hydro_refine'])} | {f['window']:g} | {f['t_over_t_end']:g} | {int(f['seeds'])} | {f['l1_theta_lun']:.4f} | {f['l1_theta_garzo_dufty']:.4f} | "
              f"{f['noise_theta']:.4f} | {f['l1_phi_lun']:.4f} | {f['l1_phi_garzo_dufty']:.4f} | {f['noise_phi']:.4f} | "
              f"{f['phi_max_dsmc']:.4f} | {f['phi_max_lun']:.4f} | {f['phi_max_garzo_dufty']:.4f} | "
              f"{f['theta_mean_dsmc']:.4g} | {f['theta_mean_lun']:.4g} | {f['theta_mean_garzo_dufty']:.4g} |")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--n-particles", type=int, default=200_000)
    ap.add_argument("--bins", type=int, default=140, help="hydro cells (the DSMC has twice as many)")
    ap.add_argument("--window", type=float, default=WINDOW, help="the DSMC's averaging window over t_end")
    ap.add_argument("--hydro-refine", type=int, default=1, help="hydro cells per bin (averaged onto the bins)")
    ap.add_argument("--csv", default="docs/transport_families_slab.csv")
    ap.add_argument("--profiles", default=None, help="also save the mean profiles (npz)")
    ap.add_argument("--table", action="store_true")
    a = ap.parse_args(argv)
    if a.table:
        return table(a.csv)
    rows, prof = measure(range(a.first_seed, a.first_seed + a.seeds), a.bins, a.n_particles, a.window,
                         a.hydro_refine)
    for r in rows:
        print(f"t = {r['t_over_t_end']:g} t_end: L1 Theta Lun {r['l1_theta_lun']:.4f} GD {r['l1_theta_garzo_dufty']:.4f} "
              f"(noise {r['noise_theta']:.4f}); L1 phi Lun {r['l1_phi_lun']:.4f} GD {r['l1_phi_garzo_dufty']:.4f} "
              f"(noise {r['noise_phi']:.4f})", flush=True)
    path = Path(a.csv)
    old = []
    if path.exists():
        with path.open() as fh:
            old = [r for r in csv.DictReader(fh) if "window" in r and (float(r["window"]), int(r["hydro_refine"]),
                   int(r["bins"]), int(r["n_particles"])) != (a.window, a.hydro_refine, a.bins, a.n_particles)]
    with path.open("w", newline="") as fh:
        wr = csv.DictWriter(fh, fieldnames=list(rows[0]))
        wr.writeheader()
        wr.writerows(old + [{k: str(v) for k, v in r.items()} for r in rows])
    if a.profiles:
        mp, mt, sp, st, hydro = prof
        np.savez(a.profiles, phi=mp, theta=mt, phi_se=sp, theta_se=st,
                 **{f"{k}_{f.replace('-', '_')}": v for f, (p_, t_) in hydro.items() for k, v in (("phi", p_), ("theta", t_))})


if __name__ == "__main__":
    main()
