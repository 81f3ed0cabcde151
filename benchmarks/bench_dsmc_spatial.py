"""Benchmark: accepted collisions per second of the spatial DSMC beside the homogeneous one (one run).

Run from the repository root:  python benchmarks/bench_dsmc_spatial.py [--n-particles N]
                               [--collisions-per-particle C] [--repeat R] [--output output/benchmarks]

The steel scene of benchmarks/bench_dsmc.py (rough spheres/disks, mu = 0.6, beta0 = 0.1, e = 0.9,
phi = 0.2, N = 100000) run for C = 20 collisions per particle by
  * the homogeneous DSMC (continuum.dsmc.simulate, exact thinning, no time step);
  * the spatial DSMC (continuum.dsmc.spatial.simulate) in one periodic cell (Boltzmann mode);
  * the spatial DSMC in a periodic 1D box of 20 mean free paths l with cells of l/2 and in a 3D box
    of 5 l per side with cells of l/2 (Enskog partners at contact distance, which at phi = 0.2 is
    about 3 l, so most candidates look into other cells), dt = 0.2 and 0.5 mean free times;
best of R = 3 repeats after a warm-up (compilation). Figure of merit: ACCEPTED collisions per
second of the whole call (streaming, sorting and sampling included; the time step fixes how many
particle moves each collision carries: 2/(omega dt), 10 at dt = 0.2). No assertion.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from closures import ClassicalKT, ConstantRestitution, CoulombFriction, Particles  # noqa: E402
from closures.kinetic.dsmc_formulas import enskog_collision_frequency  # noqa: E402
from closures.scales import mean_free_path  # noqa: E402
from continuum.dsmc import simulate  # noqa: E402
from continuum.dsmc.spatial import simulate as simulate_spatial  # noqa: E402
from continuum.io.files import write_csv  # noqa: E402

COLUMNS = ("dim", "solver", "cells", "dt_mft", "collisions", "acceptance", "best_wall_s",
           "best_collisions_per_s", "ratio_to_homogeneous")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-particles", type=int, default=100_000)
    ap.add_argument("--collisions-per-particle", type=float, default=20.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--output", default="output/benchmarks")
    a = ap.parse_args(argv)
    if a.quick:
        a.n_particles, a.collisions_per_particle, a.repeat = 10_000, 4.0, 1
    rows = {k: [] for k in COLUMNS}
    fric, rest, theta0, phi = CoulombFriction(0.6, 0.1), ConstantRestitution(0.9), 2.5e-3, 0.2
    for dim in (2, 3):
        p = Particles(dim=dim, diameter=2e-3, density=7800.0, q=0.4)
        om = enskog_collision_frequency(p, phi, theta0)
        lam = mean_free_path(ClassicalKT(p, rest), phi)
        t_end = a.collisions_per_particle / om
        kw = dict(phi=phi, theta_t0=theta0, theta_r0=1e-3, n_particles=a.n_particles)
        cases = [("homogeneous", None, None, lambda s, t: simulate(p, rest, fric, t_eval=[0, t], seed=s, **kw))]
        for label, box, cells, dtf in (("spatial", [0.01], [1], 0.5),
                                       ("spatial", [20 * lam], [40], 0.2),
                                       ("spatial", [20 * lam], [40], 0.5),
                                       ("spatial", [5 * lam] * dim, [10] * dim, 0.5)):
            cases.append((label, cells, dtf, lambda s, t, box=box, cells=cells, dtf=dtf: simulate_spatial(
                p, rest, fric, box=box, cells=cells, t_eval=[0, t], dt=dtf / om, seed=s,
                enskog=cells != [1], **kw)))
        ref = None
        for solver, cells, dtf, run in cases:
            run(0, 1.0 / om)  # warm-up / compile
            best = None
            for r in range(a.repeat):
                t0 = time.perf_counter()
                res = run(r, t_end)
                wall = time.perf_counter() - t0
                rate = res.info["collisions"] / wall
                if best is None or rate > best[0]:
                    best = (rate, wall, res)
            rate, wall, res = best
            ref = rate if ref is None else ref
            row = (dim, solver + ("" if cells is None else (" Boltzmann" if cells == [1] else " Enskog")),
                   "x".join(map(str, cells)) if cells else "-", dtf if dtf else "-",
                   res.info["collisions"], res.info["acceptance"], wall, rate, rate / ref)
            for k, v in zip(COLUMNS, row):
                rows[k].append(v)
            print(f"{dim}D {row[1]:22s} cells {row[2]:9s} dt {row[3]!s:4s} mean free times: "
                  f"{row[4]:.3g} accepted collisions (acceptance {row[5]:.3f}), best of {a.repeat}: "
                  f"{rate / 1e6:.2f} million/s, {rate / ref:.2f} of the homogeneous DSMC", flush=True)
    out = Path(a.output)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "dsmc_spatial.csv", rows, comments=[
        f"python benchmarks/bench_dsmc_spatial.py --n-particles {a.n_particles} --collisions-per-particle "
        f"{a.collisions_per_particle:g} --repeat {a.repeat}",
        "best of the repeats, one core, the homogeneous and spatial DSMC in the same run; collisions = "
        "accepted collisions; phi = 0.2, rough steel (mu 0.6, beta0 0.1, e 0.9)"])
    print(f"wrote {out / 'dsmc_spatial.csv'}")


if __name__ == "__main__":
    main()
