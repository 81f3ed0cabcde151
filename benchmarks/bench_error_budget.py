"""Where rkl2's final error comes from on the hot spot cooled 1000-fold (the one work-precision
point where it is not 2x ahead: 64^2, L2 1e-4, against fused at its stability limit).

    OMP_WAIT_POLICY=passive taskset -c 1 python benchmarks/bench_error_budget.py [--cells 64] [--accuracy 0.003]

The run at ``--accuracy`` to T_1000 = 23.2 s is split at T_100 = 6.78 s: (a) the whole run, (b) the same
run to T_100, then continued at accuracy 1e-6 (its error at T_1000 is the error made before T_100,
carried by the true flow), (c) continued at the same accuracy (a restart: the first step from the
state alone), (d) to 0.2 s at 10x the accuracy, then at the accuracy (the steep start made cheap).
Errors against DOP853 at rtol 1e-10 (bench_work_precision_field.reference), the difference (a) - (b)
(what the steps after T_100 added) split into shells of the wavenumber |k| (in grid units 2 pi/L).
Printed: wall time (shortest of 5), steps, errors, the shells' shares of the difference's energy.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402
import pde  # noqa: E402

import bench_work_precision_field as B  # noqa: E402

SHELLS = (0, 1, 2, 4, 8, 16, 1e9)


def shells(d):
    """Shares of the energy of the 2D field d in the |k| shells of SHELLS."""
    e = np.abs(np.fft.fft2(d)) ** 2
    k = [np.fft.fftfreq(n) * n for n in d.shape]
    kk = np.sqrt(k[0][:, None] ** 2 + k[1][None, :] ** 2)
    out = np.array([e[(kk >= lo) & (kk < hi)].sum() for lo, hi in zip(SHELLS[:-1], SHELLS[1:])])
    return out / out.sum()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=64)
    ap.add_argument("--accuracy", type=float, default=0.003)
    args = ap.parse_args(argv)
    grid, eq, state = B.build(args.cells)
    acc, t_mid, t_end = args.accuracy, B.T_100, B.T_1000
    ref = B.prepare(eq, state, "scipy", {"method": "DOP853", "rtol": 1e-10})(t_end)["data"]
    cls = pde.solvers.registered_solvers()["rkl2"]
    steppers = {}

    def stepper(a):
        if a not in steppers:
            solver = cls(eq, backend="numba", accuracy=a)
            work = state.copy()
            st = solver.make_stepper(work, 1e-3)
            st(work, 0.0, 1e-6)  # compile
            steppers[a] = (solver, st)
        return steppers[a]

    def run(plan):
        s, t, steps = state.copy(), 0.0, 0
        t0 = time.perf_counter()
        for a, t1 in plan:
            solver, st = stepper(a)
            solver.info["steps"] = 0
            st(s, t, t1)
            t, steps = t1, steps + solver.info["steps"]
        return time.perf_counter() - t0, steps, s.data.copy()

    plans = {"(a) whole run": [(acc, t_end)],
             "(b) to T_100, then 1e-6": [(acc, t_mid), (1e-6, t_end)],
             "(c) to T_100, restarted": [(acc, t_mid), (acc, t_end)],
             "(d) to 0.2 s at 10x": [(10 * acc, 0.2), (acc, t_end)]}
    fields = {}
    for name, plan in plans.items():
        runs = [run(plan) for _ in range(5)]
        wall = min(r[0] for r in runs)
        steps, data = runs[0][1], runs[0][2]
        fields[name] = data
        em, el = B.errors(data, ref)
        print(f"{args.cells}^2 accuracy {acc:g} {name:26s} {wall * 1e3:8.3f} ms  steps {steps:4d}  "
              f"mean {em:.2e}  L2 {el:.2e}")
    d = fields["(a) whole run"] - fields["(b) to T_100, then 1e-6"]
    share = shells(d)
    print(f"(a) - (b): L2 {np.linalg.norm(d) / np.linalg.norm(ref):.2e}; energy by |k| shell "
          + ", ".join(f"[{lo:g}, {hi:g}) {s:.3f}" for lo, hi, s in zip(SHELLS[:-1], SHELLS[1:], share)))


if __name__ == "__main__":
    main()
