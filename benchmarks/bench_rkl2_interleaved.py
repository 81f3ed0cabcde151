"""rkl2 (plain and extrapolated) against fused and py-pde's adaptive RK on the hot spot cooled 100-fold,
interleaved repeats, the shortest of 7 (same-run ratios on a shared machine).

    OMP_WAIT_POLICY=passive python benchmarks/bench_rkl2_interleaved.py [CELLS]

Uses the problem, reference (DOP853 rtol 1e-10) and driver of bench_work_precision_field.
"""
import sys, time, numpy as np
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parent)); sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
import bench_work_precision_field as B
cells = int(sys.argv[1]) if len(sys.argv) > 1 else 64
grid, eq, state = B.build(cells)
ref, _ = B.reference(eq, state, B.T_100)
runs = {"rkl2 acc0.1": B.prepare(eq, state, "rkl2", {"accuracy": 0.1}),
        "rkl2 extrapolated acc0.1": B.prepare(eq, state, "rkl2", {"accuracy": 0.1, "estimator": "extrapolated"}),
        "rkl2 extrapolated acc1e-5": B.prepare(eq, state, "rkl2", {"accuracy": 1e-5, "estimator": "extrapolated"}),
        "fused cfl0.9 acc0.1": B.prepare(eq, state, "fused", {"cfl": 0.9, "accuracy": 0.1}),
        "rk adaptive tol1e-8": B.prepare(eq, state, "runge-kutta", {"adaptive": True, "rtol": 1e-8})}
best = {}
for rep in range(7):
    for k, run in runs.items():
        out = run(B.T_100)
        em, el = B.errors(out["data"], ref["data"])
        if k not in best or out["wall_s"] < best[k][0]:
            best[k] = (out["wall_s"], out["steps"], em, el)
for k, v in best.items():
    print(f"{k:28s} wall {v[0]:8.4f} steps {v[1]:6d} mean {v[2]:.2e} L2 {v[3]:.2e}")
