"""Accuracy of a FEniCSx scene (round_cell, cylinder_3d) at its default settings.

The scene runs as a user runs it (its mesh size h, the default step: DT_HAFF_FRACTION of the Haff
time) and again with h / FACTOR and the step / DT_FACTOR (the reference). Printed: the relative error of the mean, minimum
(the rim) and maximum Theta_T at t_end and the largest over the frames, and the largest pointwise
relative error of Theta_T at t_end over the default mesh's nodes inside the reference mesh (the
rim nodes of the coarse polygon lie on the circle, outside the finer polygon).

    python benchmarks/fenicsx_default_accuracy.py [SCENE] [FACTOR] [DT_FACTOR]   (round_cell 4 8)
"""

import sys
import time

import numpy as np

from cases.scenes import SCENES
from continuum.backends.fenicsx import bridge as fenicsx_scene

DEFAULT_FRACTION = fenicsx_scene.DT_HAFF_FRACTION


def run(name, h_factor=1, dt_factor=1):
    s = SCENES[name]()
    if h_factor != 1 or dt_factor != 1:
        s = SCENES[name](h=s.mesh.h / h_factor)
        fenicsx_scene.DT_HAFF_FRACTION /= dt_factor
    try:
        start = time.perf_counter()
        res, eq = s.run_field()
    finally:
        fenicsx_scene.DT_HAFF_FRACTION = DEFAULT_FRACTION
    return s, res, eq, time.perf_counter() - start


def main(argv):
    name = argv[0] if argv else "round_cell"
    fac = int(argv[1]) if len(argv) > 1 else 4
    dt_fac = int(argv[2]) if len(argv) > 2 else 8
    s0, r0, e0, w0 = run(name)
    s1, r1, e1, w1 = run(name, fac, dt_fac)
    print(f"{name}: default h = {s0.mesh.h:g} m ({r0.info['cells']} cells, {r0.info['steps']} steps) in {w0:.2f} s; "
          f"reference h = {s1.mesh.h:g} m ({r1.info['cells']} cells, {r1.info['steps']} steps) in {w1:.2f} s")
    for col in ("theta_t_mean_m2_s2", "theta_t_min_m2_s2", "theta_t_max_m2_s2"):
        a, b = np.asarray(r0.stats[col]), np.asarray(r1.stats[col])
        print(f"{col}: relative error {abs(a[-1] / b[-1] - 1):.3g} at t_end, {np.max(np.abs(a / b - 1)):.3g} at most")
    pts = e0.solver._coords
    r = np.linalg.norm(pts[:, :2], axis=1)
    inside = r < s0.mesh.radius - s1.mesh.h
    if s0.mesh.dim == 3:
        inside &= (pts[:, 2] > s1.mesh.h) & (pts[:, 2] < s0.mesh.height - s1.mesh.h)
    ref = e1.solver.evaluate(pts[inside])
    own = e0.solver.theta[inside]
    print(f"Theta_T at t_end, {inside.sum()} interior nodes: largest pointwise relative error "
          f"{np.max(np.abs(own / ref - 1)):.3g}, L1 {np.mean(np.abs(own - ref)) / np.mean(ref):.3g}")


if __name__ == "__main__":
    main(sys.argv[1:])
