"""Accuracy of the FEniCSx backend at its default settings: a scene against a refined run, or the
uniform box against the homogeneous cooling ODE.

SCENE (round_cell, cylinder_3d): the scene runs as a user runs it (its mesh size h, the default
adaptive step at DEFAULT_ACCURACY) and again with h / FACTOR and steps about DT_FACTOR times
smaller (accuracy / DT_FACTOR^2: BDF2's steps grow like accuracy^(-1/2)), the reference. Printed:
the relative error of the mean, minimum (the rim) and maximum Theta_T at t_end and the largest over
the frames, and the largest pointwise relative error of Theta_T at t_end over the default mesh's
nodes inside the reference mesh (the rim nodes of the coarse polygon lie on the circle, outside
the finer polygon).

uniform_box: the scene of cases.scenes (Model II, e(v), 5 s, about three decades of cooling) with
adiabatic walls on the FEniCSx backend, CELLS per axis: uniform, so the error against
continuum.homogeneous.cool is the time integrator's alone. Printed for the default settings and
accuracy 1e-3, 1e-5 (and fixed steps of bridge.default_dt's size, taken again every 10 steps, for
comparison): the relative error of the mean Theta_T and Theta_R at t_end and the largest over the
frames, steps and the run's wall time (after a first run that compiles the forms).

    python benchmarks/fenicsx_default_accuracy.py [SCENE] [FACTOR] [DT_FACTOR]   (round_cell 4 8)
    python benchmarks/fenicsx_default_accuracy.py uniform_box [CELLS]             (4)
"""

import sys
import time

import numpy as np

from cases.scenes import SCENES
from continuum.backends.fenicsx import DEFAULT_ACCURACY


def run(name, h_factor=1, dt_factor=1):
    s = SCENES[name]()
    if h_factor != 1:
        s = SCENES[name](h=s.mesh.h / h_factor)
    if dt_factor != 1:
        s.solver_options = dict(s.solver_options or {}, accuracy=DEFAULT_ACCURACY / dt_factor ** 2)
    start = time.perf_counter()
    res, eq = s.run_field()
    return s, res, eq, time.perf_counter() - start


def uniform_box(cells=4):
    from closures.walls import AdiabaticWall
    from continuum.backends.fenicsx import bridge
    from continuum.homogeneous import cool

    def scene(**options):
        s = SCENES["uniform_box"](level="conduction", cells=cells)
        s.walls, s.backend = AdiabaticWall(), "fenicsx"
        s.solver_options = dict(s.solver_options or {}, **options)
        s.validate()
        return s

    def fixed_haff_steps(s):
        """Fixed steps of bridge.default_dt, taken again every 10 steps from the state."""
        solver, _ = bridge.build_solver(s)
        times = s.frame_times()
        rows = [[solver.t] + solver.statistics()]
        for t in times[1:]:
            while solver.t < t * (1 - 1e-12):
                dt = bridge.default_dt(s, solver)
                solver.advance(min(t, solver.t + 10 * dt), dt)
            rows.append([solver.t] + solver.statistics())
        rows = np.array(rows)
        return {"t_s": rows[:, 0], "theta_t_mean_m2_s2": rows[:, 1], "theta_r_mean_m2_s2": rows[:, 4]}, solver.steps

    scene().run_field()  # compile the forms
    rows = [("default", {}), ("accuracy 1e-3", {"accuracy": 1e-3}), ("accuracy 1e-5", {"accuracy": 1e-5}),
            ("fixed 0.025 Haff times", None)]
    for label, options in rows:
        s = scene(**(options or {}))
        start = time.perf_counter()
        if options is None:
            stats, steps = fixed_haff_steps(s)
        else:
            res, _ = s.run_field()
            stats, steps = res.stats, res.info["steps"]
        wall = time.perf_counter() - start
        t = np.asarray(stats["t_s"])
        ref = cool(s.model, s.phi, s.theta_t0, s.t_end, theta_r0=s.theta_r0, t_eval=t)
        et = np.asarray(stats["theta_t_mean_m2_s2"]) / ref.theta_t - 1
        er = np.asarray(stats["theta_r_mean_m2_s2"]) / ref.theta_r - 1
        print(f"uniform_box {cells}^2, {label:24s} {steps:5d} steps {wall:6.2f} s   Theta_T {abs(et[-1]):.2e} at t_end "
              f"({np.max(np.abs(et)):.2e} at most)   Theta_R {abs(er[-1]):.2e} ({np.max(np.abs(er)):.2e})   "
              f"cooled {ref.theta_t[0] / ref.theta_t[-1]:.0f}x", flush=True)


def main(argv):
    name = argv[0] if argv else "round_cell"
    if name == "uniform_box":
        return uniform_box(int(argv[1]) if len(argv) > 1 else 4)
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
