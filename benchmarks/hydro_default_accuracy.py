"""Accuracy of the hydrodynamic level at a scene's default settings.

The scene runs as a user runs it (its grid, the hydro solver's default accuracy 0.05 and diffusion
"auto") and again with FACTOR times the cells per axis, accuracy 0.005 and explicit diffusion
(independent of the super-time-stepping); the reference is averaged back onto the default grid
(block means). DIFFUSION (optional) replaces the default run's diffusion option. Printed: the relative error of the mean Theta_T (at t_end and the
largest over the frames), and the L1 and largest pointwise relative errors of phi and Theta_T at
t_end. Measured (2026-12-16): hot_slab, factor 4: mean Theta_T 5.0e-5 at t_end (9.2e-5 at most),
phi L1 3.5e-4 (max 1.4e-3), Theta_T L1 2.2e-4 (max 8.8e-4); hot_spot, factor 2: mean Theta_T 1.3e-4
(2.5e-4), phi L1 5.8e-4 (max 3.2e-3), Theta_T L1 4.9e-4 (max 3.7e-3).

    python benchmarks/hydro_default_accuracy.py SCENE [FACTOR [DIFFUSION]]     (default FACTOR 4)
"""

import sys
import time

import numpy as np

from cases.scenes import SCENES


def run(name, cells=None, accuracy=None, diffusion=None):
    kw = {} if cells is None else {"cells": cells}
    s = SCENES[name](level="hydrodynamic", **kw)
    if accuracy is not None:
        s.solver_options = dict(s.solver_options, accuracy=accuracy)
    if diffusion is not None:
        s.solver_options = dict(s.solver_options, diffusion=diffusion)
    start = time.perf_counter()
    res, eq = s.run_field(keep_snapshots=True)
    return s, res, eq, time.perf_counter() - start


def coarsen(y, shape, fac):
    d = len(shape)
    return y.reshape(sum(([n, fac] for n in shape), [])).mean(axis=tuple(range(1, 2 * d, 2)))


def main(argv):
    name = argv[0]
    fac = int(argv[1]) if len(argv) > 1 else 4
    s0, r0, e0, w0 = run(name, diffusion=argv[2] if len(argv) > 2 else None)
    s1, r1, e1, w1 = run(name, s0.cells[0] * fac, 0.005, "explicit")
    th0, th1 = np.asarray(r0.stats["theta_t_mean_m2_s2"]), np.asarray(r1.stats["theta_t_mean_m2_s2"])
    print(f"{name}: default {s0.cells} in {w0:.2f} s, reference {s1.cells} (accuracy 0.005) in {w1:.2f} s")
    print(f"mean Theta_T relative error: {abs(th0[-1] / th1[-1] - 1):.3g} at t_end, "
          f"{np.max(np.abs(th0 / th1 - 1)):.3g} at most")
    t = max(r0.snapshots)
    a, b = e0.snapshot_fields(r0.snapshots[t]), e1.snapshot_fields(r1.snapshots[t])
    for k in ("phi", "theta_t"):
        x, y = np.asarray(a[k]), coarsen(np.asarray(b[k]), np.asarray(a[k]).shape, fac)
        print(f"{k} at t_end: L1 relative error {np.mean(np.abs(x - y)) / np.mean(np.abs(y)):.3g}, "
              f"largest pointwise {np.max(np.abs(x / y - 1)):.3g}")


if __name__ == "__main__":
    main(sys.argv[1:] or ["hot_slab"])
