"""Benchmark: DSMC collisions per second on one core (continuum.dsmc.simulate).

Run from the repository root:  python benchmarks/bench_dsmc.py [--n-particles N] [--collisions-per-particle C]
                                                             [--repeat R] [--output output/benchmarks]

Times the steel scenes (rough particles, mu = 0.6, beta0 = 0.1, constant e = 0.9 and e(v) of
Eq. 1) in 2D and 3D, N = 100000 particles, C = 40 collisions per particle (the run stops at
C N / 2 accepted collisions), after a warm-up call that triggers (cached) numba compilation; best of
R = 3 repeats (different seeds). The wall time is that of the whole simulate() call (initial
state, set-up, the collision loop).

What is counted (printed and written to dsmc.csv under --output):
  * ``collisions``: ACCEPTED collisions (binary collisions that changed two particles);
    ``best_collisions_per_s`` is accepted collisions per second of wall time, the figure of merit
    (target >= 1e6/s on one core).
  * ``candidates``: candidate pairs, the events of the majorant Poisson process, each accepted
    or rejected once; ``acceptance`` = collisions / candidates (1/sqrt(2) = 0.71 for a Maxwellian
    with the per-pair majorant |c_i| + |c_j|; the former majorant 2 max|c| gave 0.15-0.21).
  * ``draws_per_candidate``: draws of the first particle (rejection with probability |c_i|/max|c|)
    per candidate, about max|c|/<|c|>.
Measured on the shared 2-core machine: 4.5-6.3 million accepted collisions/s (6.3-9.0 million
candidates/s), 3.0-4.4 million while another job shares the cores; the former scheme (majorant
2 max|c|, numba's np.random) ran 1.2-2.3 million accepted collisions/s (acceptance 0.14-0.21),
2.3-3.2x slower in the same run (old and new kernel interleaved, best of 3-6). No assertion: timing
depends on the machine.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from closures import (ConstantRestitution, CoulombFriction, Particles,  # noqa: E402
                      VelocityDependentRestitution)
from closures.kinetic.dsmc_formulas import enskog_collision_frequency  # noqa: E402
from continuum.dsmc import simulate  # noqa: E402
from continuum.io.files import write_csv  # noqa: E402

COLUMNS = ("dim", "restitution", "n_particles", "collisions_per_particle", "collisions", "candidates",
           "acceptance", "draws_per_candidate", "best_wall_s", "best_collisions_per_s",
           "best_candidates_per_s")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-particles", type=int, default=100_000)
    ap.add_argument("--collisions-per-particle", type=float, default=40.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--output", default="output/benchmarks")
    a = ap.parse_args(argv)
    rows = {k: [] for k in COLUMNS}
    fric = CoulombFriction(0.6, 0.1)
    theta0 = 2.5e-3
    for dim in (2, 3):
        p = Particles(dim=dim, diameter=2e-3, density=7800.0, q=0.4)
        for rest in (ConstantRestitution(0.9), VelocityDependentRestitution()):
            om = enskog_collision_frequency(p, 0.2, theta0)
            kw = dict(phi=0.2, theta_t0=theta0, theta_r0=1e-3, n_particles=a.n_particles)
            simulate(p, rest, fric, t_eval=[0.0, 1e-3 / om], **kw)  # warm-up / compile
            # exactly C collisions per particle: a horizon the gas cannot reach first, and the cap
            t_far = 1e3 * a.collisions_per_particle / om
            cap = max(1, int(0.5 * a.collisions_per_particle * a.n_particles))
            best = None
            for r in range(a.repeat):
                t0 = time.perf_counter()
                res = simulate(p, rest, fric, t_eval=[0.0, t_far], seed=r, max_collisions=cap, **kw)
                wall = time.perf_counter() - t0
                if best is None or res.info["collisions"] / wall > best[1].info["collisions"] / best[0]:
                    best = (wall, res)
            wall, res = best
            i = res.info
            row = (dim, repr(rest).replace(",", ";"), a.n_particles,
                   2.0 * i["collisions"] / a.n_particles, i["collisions"], i["candidates"],
                   i["acceptance"], i["selection_draws"] / i["candidates"], wall,
                   i["collisions"] / wall, i["candidates"] / wall)
            for k, v in zip(COLUMNS, row):
                rows[k].append(v)
            print(f"{dim}D {rest!r:60s} N={a.n_particles}: {i['collisions']:.3g} accepted collisions "
                  f"({row[3]:.1f} per particle) of {i['candidates']:.3g} candidate pairs "
                  f"(acceptance {i['acceptance']:.3f}, {row[7]:.2f} draws per candidate); best of "
                  f"{a.repeat}: {row[9] / 1e6:.2f} million accepted collisions/s, "
                  f"{row[10] / 1e6:.2f} million candidates/s", flush=True)
    out = Path(a.output)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "dsmc.csv", rows, comments=[
        f"python benchmarks/bench_dsmc.py --n-particles {a.n_particles} --collisions-per-particle "
        f"{a.collisions_per_particle:g} --repeat {a.repeat}",
        "best of the repeats (highest accepted collisions per second), one core; collisions = accepted "
        "collisions, candidates = candidate pairs of the majorant process (each accepted or rejected once), "
        "acceptance = collisions/candidates, draws_per_candidate = first-particle draws per candidate"])
    print(f"wrote {out / 'dsmc.csv'}")


if __name__ == "__main__":
    main()
