"""The costs of rkl2's two steps per cell: one RKL2 stage, an RKL2 step beyond its stages, a DP5 step.

    OMP_WAIT_POLICY=passive python benchmarks/bench_step_costs.py [--sizes 64,128,256] [--output output/benchmarks]

continuum.steppers.rkl2 takes each step as the cheaper per unit time of an RKL2 step (s stages) and a DP5
step; its constants DP5_COST and RKL2_STEP_COST are these measurements in units of one RKL2
stage. On the hot spot of bench_work_precision_field (2D periodic, uniform, constant X) the
compiled kernels of the loop are timed on the initial state (interleaved repeats, the shortest):
``sink.strang`` with dt for s = 2 and s = 10 stages (stage = the difference / 8; the step's
overhead = the s = 2 time - 2 stages: the two sink steps, the ghosts, the first psi pass),
``rate.full_rate`` plus ``estimators.rkc_estimate`` (the rkc estimate's rate at the step's end and
the estimate), ``dp5.dp5`` plus ``rate.state_rates`` (one DP5 step; the modules of
continuum.steppers.rkl2). Printed: ns per valid cell and the two costs in stages,
    RKL2 step = s + (overhead + rate + estimate)/stage,   DP5 step = (dp5 + rates)/stage.
Ratios are the point (the same run, a shared machine).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402

import bench_work_precision_field as B  # noqa: E402
from continuum.steppers import rkl2 as K  # noqa: E402
from continuum.steppers.rkl2 import dp5 as K_dp5, estimators as K_est, rate as K_rate, sink as K_sink  # noqa: E402
from continuum.io.files import write_csv  # noqa: E402


def kernels(cells):
    """{name: zero-argument call} of the loop's kernels on the cells^2 hot spot, and its valid cell count."""
    grid, eq, state = B.build(cells)
    G, vidx, S = K.loop_record(eq.problem, grid)
    n = int(np.prod([m + 2 for m in grid.shape]))
    F = np.zeros(n)
    F[vidx] = state.data.ravel()
    R, Rh, R1 = np.zeros(vidx.size), np.zeros(vidx.size), np.zeros(vidx.size)
    z = lambda: np.zeros(n)  # noqa: E731
    F1, Y0, U, V, U1, V1, Fst, Ust = (z() for _ in range(8))
    FR, FR1, Rst = np.zeros(vidx.size), np.zeros(vidx.size), np.zeros(vidx.size)
    Kd, KD = np.zeros((5, n)), np.zeros((5, vidx.size))
    W = tuple(z() for _ in range(6))
    D = np.zeros(0)
    rho = S[5] * np.sqrt(max(F[vidx].max(), S[6]))
    K_rate.full_rate(F, R, U, V, FR, W, G, S)

    def strang(s):
        dt = 0.999 * S[7] * (s * s + s - 2) / 2 / rho
        assert K_sink.strang(F, R, F1, R1, dt, 0.5 * dt, 0.5 * dt, 0.0, Y0, Rh, W, G, S, D)[1] == s
        return lambda: K_sink.strang(F, R, F1, R1, dt, 0.5 * dt, 0.5 * dt, 0.0, Y0, Rh, W, G, S, D)

    h = 0.5 * S[7] * K.DP5_STABILITY / rho

    def rate_estimate():
        K_rate.full_rate(F1, R1, U1, V1, FR1, W, G, S)
        return K_est.rkc_estimate(F1, U, U1, V, V1, R, R1, FR, FR1, h, S[9], False)

    def dp5():
        K_rate.state_rates(F, R, vidx, S[1], S[2], S[3], False, S[9])
        return K_dp5.dp5(F, R, U, V, FR, F1, R1, U1, V1, FR1, Kd, KD, Fst, Rst, Ust, h, W, G, S)

    return {"strang s=2": strang(2), "strang s=10": strang(10), "rate+estimate": rate_estimate, "dp5": dp5}, vidx.size


def measure(calls, cells, rounds=7, reps=None):
    """Shortest time per call [s] of each kernel, interleaved rounds of ``reps`` calls."""
    reps = reps or max(5, int(2e6 / cells))
    best = {k: np.inf for k in calls}
    for f in calls.values():
        f()
    for r in range(rounds):
        names = list(calls)
        names = names[r % len(names):] + names[:r % len(names)]
        for k in names:
            t0 = time.perf_counter()
            for _ in range(reps):
                calls[k]()
            best[k] = min(best[k], (time.perf_counter() - t0) / reps)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="64,128,256")
    ap.add_argument("--output", default="output/benchmarks")
    args = ap.parse_args(argv)
    rows = []
    for n in [int(x) for x in args.sizes.split(",")]:
        calls, m = kernels(n)
        t = {k: v / m * 1e9 for k, v in measure(calls, m).items()}  # ns per valid cell
        stage = (t["strang s=10"] - t["strang s=2"]) / 8
        over = t["strang s=2"] - 2 * stage + t["rate+estimate"]
        row = {"cells": m, **{f"{k}_ns": round(v, 2) for k, v in t.items()}, "stage_ns": round(stage, 2),
               "rkl2_step_cost_stages": round(over / stage, 2), "dp5_cost_stages": round(t["dp5"] / stage, 2)}
        rows.append(row)
        print(f"{n}^2: " + ", ".join(f"{k} {v}" for k, v in row.items()), flush=True)
    print(f"in continuum.steppers.rkl2: RKL2_STEP_COST = {K.RKL2_STEP_COST}, DP5_COST = {K.DP5_COST}")
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    cmd = "OMP_WAIT_POLICY=passive python benchmarks/bench_step_costs.py " + " ".join(argv or sys.argv[1:])
    write_csv(out / "step_costs.csv", {c: [r[c] for r in rows] for c in rows[0]}, comments=[cmd.strip()])
    print(f"wrote {out / 'step_costs.csv'}")


if __name__ == "__main__":
    main()
