"""Where rkl2's final error comes from on the hot spot cooled 1000-fold (the one work-precision
point where it is not 2x ahead: 64^2, L2 1e-4, against fused at its stability limit).

    OMP_WAIT_POLICY=passive taskset -c 1 python benchmarks/bench_error_budget.py [--cells 64] [--accuracy 0.003]
        [--plain]

The run at ``--accuracy`` to T_1000 = 23.2 s is split at T_100 = 6.78 s: (a) the whole run, (b) the same
run to T_100, then continued at accuracy 1e-6 (its error at T_1000 is the error made before T_100,
carried by the true flow), (c) continued at the same accuracy (a restart: the first step from the
state alone), (d) to 0.2 s at 10x the accuracy, then at the accuracy (the steep start made cheap).
Errors against DOP853 at rtol 1e-10 (bench_work_precision_field.reference), the difference (a) - (b)
(what the steps after T_100 added) split into shells of the wavenumber |k| (in grid units 2 pi/L).
(e) The steps after T_100 alone, fixed: from rkl2's state at T_100 at accuracy 1e-8, n = 1, 2, 4, 8
Strang steps to T_1000 against DOP853 (rtol 1e-11) from that state, with the conduction step as one
RKL2 step (plain), as 64 RKL2 steps (plain: what remains is the splitting error), and over the
time dt_c (haff_conduction, the solver's default).
Printed: wall time (shortest of 5), steps, errors, the shells' shares of the difference's energy.
``--plain``: rkl2 with haff_conduction=False (plain Strang: the conduction step at the midpoint state's
conductivity), the solver before that factor; its late steps' error was 85 % splitting
error in the |k| = 1 mode, which the factor removes (continuum/steppers/rkl2/sink.py's docstring).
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
from closures.kernels import haff_conduction_time  # noqa: E402
from continuum.steppers import rkl2 as K  # noqa: E402
from continuum.steppers.rkl2 import sink as K_sink, stages as K_stages  # noqa: E402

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
    ap.add_argument("--plain", action="store_true", help="haff_conduction=False (plain Strang)")
    args = ap.parse_args(argv)
    grid, eq, state = B.build(args.cells)
    acc, t_mid, t_end = args.accuracy, B.T_100, B.T_1000
    ref = B.prepare(eq, state, "scipy", {"method": "DOP853", "rtol": 1e-10})(t_end)["data"]
    cls = pde.solvers.registered_solvers()["rkl2"]
    steppers = {}

    def stepper(a):
        if a not in steppers:
            solver = cls(eq, backend="numba", accuracy=a, haff_conduction=not args.plain)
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
        tag = " plain" if args.plain else ""
        print(f"{args.cells}^2 accuracy {acc:g}{tag} {name:26s} {wall * 1e3:8.3f} ms  steps {steps:4d}  "
              f"mean {em:.2e}  L2 {el:.2e}")
    d = fields["(a) whole run"] - fields["(b) to T_100, then 1e-6"]
    share = shells(d)
    print(f"(a) - (b): L2 {np.linalg.norm(d) / np.linalg.norm(ref):.2e}; energy by |k| shell "
          + ", ".join(f"[{lo:g}, {hi:g}) {s:.3f}" for lo, hi, s in zip(SHELLS[:-1], SHELLS[1:], share)))
    late_steps(eq, state, grid, t_mid, t_end)


def late_steps(eq, state, grid, t_mid, t_end):
    """(e) of the module docstring: the fixed Strang steps over [t_mid, t_end], three ways."""
    s0 = state.copy()
    solver = pde.solvers.registered_solvers()["rkl2"](eq, backend="numba", accuracy=1e-8)
    solver.make_stepper(s0, 1e-3)(s0, 0.0, t_mid)
    ref = B.prepare(eq, s0, "scipy", {"method": "DOP853", "rtol": 1e-11})(t_end - t_mid)["data"]  # autonomous
    G, vidx, S = K.loop_record(eq.problem, grid)
    n, rows, coef, b, k, KR = vidx.size, S[9], S[1], S[3], S[10], S[11]
    size = int(np.prod([m + 2 for m in grid.shape]))

    def step(F, h, sub, haff):
        W = tuple(np.zeros(size) for _ in range(6))
        Y, out = np.zeros(size), np.zeros(size)
        assert K_sink.sink_rows(F, Y, coef, b, 0.5 * h, rows)[0]
        y = 0.5 * b * coef.max() * np.sqrt(Y[vidx].max()) * h
        hc = h * haff_conduction_time(y) if haff else h
        for _ in range(sub):
            stages = K.stages_for(hc / sub * S[5] * np.sqrt(Y[vidx].max()), S[7], 10 ** 6)
            Y = K_stages.rkl2_rows(Y, hc / sub, stages, W, G, rows, k, KR).copy()
        assert K_sink.sink_rows(Y, out, coef, b, 0.5 * h, rows)[0]
        return out

    for steps in (1, 2, 4, 8):
        errs = []
        for sub, haff in ((1, False), (64, False), (1, True)):
            F = np.zeros(size)
            F[vidx] = s0.data.ravel()
            for _ in range(steps):
                F = step(F, (t_end - t_mid) / steps, sub, haff)
            d = F[vidx].reshape(ref.shape)
            errs.append(np.linalg.norm(d - ref) / np.linalg.norm(ref))
        print(f"(e) {steps} fixed steps after T_100 ({n} cells): L2 plain {errs[0]:.2e}, plain with 64 RKL2 steps "
              f"per conduction step {errs[1]:.2e}, haff_conduction {errs[2]:.2e}")


if __name__ == "__main__":
    main()
