"""The Sonine-corrected Model II at mu = inf against the closed-form first-Sonine HCS.

Run from the repository root:  python benchmarks/rough_sonine_limit.py [--n-samples N]
                                                                       [--replicas R]

For 3D spheres (q = 0.4) and 2D disks (q = 0.5), e in {0.7, 0.9}, beta in {-0.5, 0, 0.5, 0.9}:
the Maxwellian theta (Huthmann & Zippelius), the closed-form linear first-Sonine HCS of
closures.kinetic.rough_sonine (theta, a20, a02, a11; and with the orientation term a_cw in 3D),
and ``ModelIISonine.hcs(linear=True)`` of the package's sampled table (N pairs x 6 Chebyshev
nodes in sqrt(1 + lam), lam <= 8, seed 0), with its standard error: R independent tables of N/20
pairs (seeds 1000...), their deviations from the closed form at the HCS lam scaled by
sqrt(1/20) and carried through the closed-form HCS (closures.kinetic.rough_sonine.hcs_of_deviations).
Prints a markdown table (docs/sonine.md).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from closures import ConstantRestitution, CoulombFriction, Particles  # noqa: E402
from closures.errors import ComputationError  # noqa: E402
from closures.kinetic.rough_sonine import (hcs_first_sonine, hcs_of_deviations,  # noqa: E402
                                           maxwellian_theta, production_table)
from closures.kinetic.sonine import SonineTable  # noqa: E402
from closures.sonine_model import ModelIISonine  # noqa: E402

TABLE = dict(n_lam=6, lam_max=8.0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-samples", type=int, default=400_000)
    ap.add_argument("--replicas", type=int, default=16)
    args = ap.parse_args(argv)
    n, nb = args.n_samples, args.n_samples // 20
    print("| dim | e | beta | theta Maxwell | closed form theta, a20, a02, a11 (a_cw) | package (s.e.) "
          "theta, a20, a02, a11 (a_cw) | largest |z| |")
    print("|---|---|---|---|---|---|---|")
    for dim, q in ((3, 0.4), (2, 0.5)):
        p = Particles(dim, 1e-3, 1000.0, q)
        for e in (0.7, 0.9):
            for b in (-0.5, 0.0, 0.5, 0.9):
                rest, fric = ConstantRestitution(e), CoulombFriction.perfectly_rough(b)
                lam = hcs_first_sonine(dim, e, b, q).theta / q
                exact = production_table(dim, e, b, q, lam)
                dev = []
                for s in range(args.replicas):
                    d = SonineTable(p, rest, fric, n_samples=nb, seed=1000 + s, **TABLE).coefficients(1.0, lam)
                    d = (d - exact) * math.sqrt(nb / n)
                    d[0], d[1, 0], d[2, 0] = 0.0, 0.0, 0.0  # Model II's own parts are not sampled
                    dev.append(d)
                m = ModelIISonine(p, rest, fric, n_samples=n, seed=0, **TABLE)
                for o in ((False, True) if dim == 3 else (False,)):
                    ref = np.array(hcs_first_sonine(dim, e, b, q, orientation=o)[:5])
                    k = 5 if o else 4
                    spread = hcs_of_deviations(dim, e, b, q, dev, orientation=o)
                    lost = int(np.isnan(spread[:, 0]).sum())
                    se = np.nanstd(spread, axis=0, ddof=1)
                    try:
                        h = m.hcs(linear=True, orientation=o)
                        got = np.array([h.ratio, h.a20, h.a02, h.a11, h.a_cw])
                        z = np.abs(got - ref)[:k] / se[:k]
                        pkg = ", ".join(f"{g:.4f} ({s_:.4f})" for g, s_ in zip(got[:k], se[:k]))
                        zs = f"{z.max():.2f}" + (f" ({lost}/{len(dev)} replicas without an HCS)" if lost else "")
                    except ComputationError:
                        pkg, zs = "not found (ComputationError)", "-"
                    cf = ", ".join(f"{v:.4f}" for v in ref[:k])
                    label = f"{b:g}" + (" + a_cw" if o else "")
                    print(f"| {dim} | {e:g} | {label} | {maxwellian_theta(dim, e, b, q):.4f} | {cf} | {pkg} | {zs} |",
                          flush=True)


if __name__ == "__main__":
    main()
