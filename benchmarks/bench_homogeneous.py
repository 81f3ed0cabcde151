"""Time of a full homogeneous cooling curve (six decades of Theta_T) per model and level.

    python benchmarks/bench_homogeneous.py [--repeat 20]

Prints the median wall time of ``cool`` (closed form or ODE) and right-hand-side
evaluations, and writes ``output/benchmarks/homogeneous.csv``. Ratios are measured in
the same run; absolute times depend on the (shared) machine.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from closures import (ClassicalKT, ConstantRestitution, CoulombFriction, ModelI, ModelII,  # noqa: E402
                      Particles, VelocityDependentRestitution)
from continuum.homogeneous import cool  # noqa: E402
from continuum.io.files import write_csv  # noqa: E402

PHI, THETA0 = 0.2, 2.5e-3


def six_decade_time(model):
    """t_end at which Haff's law with the model's early (e0) coefficient has cooled 1e6-fold."""
    ref = type(model)(model.particles, ConstantRestitution(model.restitution.e0), model.friction)
    b = -ref.rates(PHI, 1.0, ref.equilibrium_theta_r(1.0))[0]
    return 2 * (1e3 - 1) / (b * math.sqrt(THETA0))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=20)
    ap.add_argument("--output", default="output/benchmarks")
    args = ap.parse_args(argv)
    beads = Particles.monolayer_spheres(2e-3, 7800.0)
    fric = CoulombFriction(0.6, 0.1)
    rows = {"case": [], "level": [], "median_ms": [], "nfev": [], "decades": []}
    for M in (ClassicalKT, ModelI, ModelII):
        for r in (ConstantRestitution(0.9), VelocityDependentRestitution()):
            m = M(beads, r, fric)
            t_end = six_decade_time(m)
            res = cool(m, PHI, THETA0, t_end)  # warm-up
            times = []
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                res = cool(m, PHI, THETA0, t_end)
                times.append(time.perf_counter() - t0)
            name = f"{m.name} / {'e(v)' if not r.is_constant else 'constant e'}"
            rows["case"].append(name)
            rows["level"].append(res.level)
            rows["median_ms"].append(1e3 * statistics.median(times))
            rows["nfev"].append(res.info.get("nfev", 0))
            rows["decades"].append(math.log10(res.theta_t[0] / res.theta_t[-1]))
            print(f"{name:28s} {res.level:12s} {rows['median_ms'][-1]:8.2f} ms  nfev {rows['nfev'][-1]:5d}  "
                  f"cooled {rows['decades'][-1]:.1f} decades")
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "homogeneous.csv", {k: v for k, v in rows.items() if k != "case"} | {"case": rows["case"]}, comments=["python benchmarks/bench_homogeneous.py"])
    print(f"wrote {out / 'homogeneous.csv'}")


if __name__ == "__main__":
    main()
