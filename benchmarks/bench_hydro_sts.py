"""Super-time-stepped diffusion of the hydrodynamic level against explicit diffusion: steps, wall
time and error at the hydro solver's defaults and at shorter steps.

Cases: hot_slab at 256, 1024 and 4096 cells over 5 % of its t_end (1D, the explicit diffusion
limit 5-80x below the acoustic one), clustering_2d at 512^2 over T2D = 0.02 s (about 6x). Each
case runs the hydro solver with ``diffusion`` = "explicit" (the diffusive fluxes inside the
SSP-RK2 stages, the step within their explicit limit), "auto" (the default: RKL2 in a Strang split
where the acoustic limit exceeds HydroSolver.STS_SWITCH explicit limits) and "auto" at half and a
quarter of the default cfl and accuracy. The error is the largest |Theta_T - reference| over the
grid, relative to the reference's largest Theta_T, against a super-time-stepped run at an eighth
of the default cfl and accuracy (the split step's second order is checked against explicit
diffusion in tests/test_hydro_sts.py). Runs are interleaved and timed after a warm-up
(benchmarks/_bench.py); ratios are of one run. Written: docs/performance/hydro_sts.csv.

    python benchmarks/bench_hydro_sts.py [--quick] [--repeats N]
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _bench import measure  # noqa: E402

from cases.scenes import clustering_2d, hot_slab  # noqa: E402
from continuum.steppers.hydro import HydroSolver  # noqa: E402

OUT = Path(__file__).resolve().parent.parent / "docs" / "performance" / "hydro_sts.csv"
T2D = 0.02
CFL, ACCURACY = 0.4, 0.05  # the hydro solver's defaults


def _case(scene, t_end):
    eq, state = scene.field_pde()

    def go(**opts):
        def run():
            solver = HydroSolver(eq, **opts)
            s = state.copy()
            solver.make_stepper(s)(s, 0.0, t_end)
            return s.data, dict(solver.info)
        return run

    return eq, go


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="hot_slab at 256 and 1024 cells only")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    cases = [("hot_slab", 256), ("hot_slab", 1024)] + ([] if args.quick else [("hot_slab", 4096),
                                                                              ("clustering_2d", 512)])
    rows = []
    for name, cells in cases:
        if name == "hot_slab":
            sc = hot_slab(cells=cells)
            t_end = 0.05 * sc.t_end
        else:
            sc, t_end = clustering_2d(cells=cells), T2D
        eq, go = _case(sc, t_end)
        ref, _ = go(diffusion="sts", cfl=CFL / 8, accuracy=ACCURACY / 8)()
        th_ref = eq.problem.primitive(ref)[2]
        runs = {"explicit": go(diffusion="explicit"), "auto": go(diffusion="auto"),
                "auto cfl/2": go(diffusion="auto", cfl=CFL / 2, accuracy=ACCURACY / 2),
                "auto cfl/4": go(diffusion="auto", cfl=CFL / 4, accuracy=ACCURACY / 4)}
        timing = measure(runs, repeats=args.repeats, warmup=1)
        base = timing["explicit"].median
        for label, tm in timing.items():
            data, info = tm.result
            err = float(np.max(np.abs(eq.problem.primitive(data)[2] - th_ref)) / np.max(th_ref))
            row = {"case": name, "cells": "x".join(str(c) for c in sc.cells), "t_end_s": t_end, "diffusion": label,
                   "steps": info["steps"], "rejected": info["rejected"], "wall_s": tm.median,
                   "spread": tm.spread, "speedup_vs_explicit": base / tm.median, "theta_t_error": err}
            rows.append(row)
            print(f"{name:14s} {row['cells']:>9s} {label:11s} steps {row['steps']:7d} rejected {row['rejected']:3d} "
                  f"wall {tm.median:8.3f} s (spread {tm.spread:.2f}) x{base / tm.median:5.2f}  error {err:.2e}",
                  flush=True)
    if not args.quick:
        OUT.parent.mkdir(parents=True, exist_ok=True)
        tmp = OUT.with_suffix(".tmp")
        with tmp.open("w", newline="") as fh:
            fh.write("# python benchmarks/bench_hydro_sts.py (error: max |Theta_T - ref| / max ref, ref: sts at cfl/8)\n")
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        tmp.replace(OUT)
        print(f"written {OUT}")


if __name__ == "__main__":
    main()
