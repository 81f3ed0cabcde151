"""Default-settings accuracy and cost of the conduction-level solvers on the package's scenes.

For each scene (run at the conduction level on its default grid): the final field of `fused` and
`rkl2` at their default settings (and rkl2 with step doubling, its estimator before, and at looser
accuracies) against rkl2 at accuracy 1e-8,
which equals scipy DOP853 at rtol 1e-10 to 4.6e-10 on steel_cell and 5.1e-9 on hot_spot (max relative;
checked by --check-reference).
Errors: relative error of the mean and relative L2 of every component (Theta_T, and Theta_R for
Model II); wall time the shortest of two runs after a compile run, all in the same process.

    OMP_WAIT_POLICY=passive python benchmarks/conduction_default_accuracy.py hot_spot steel_cell column box_3d
"""

import argparse
import time

import numpy as np

from cases import scenes


def run(name, solver, **options):
    s = getattr(scenes, name)()
    s.level, s.solver = "conduction", solver
    s.solver_options = dict(s.solver_options or {}, **options)
    best = np.inf
    for _ in range(2):
        t0 = time.perf_counter()
        result, _ = s.run_field(None)
        best = min(best, time.perf_counter() - t0)
    return best, np.asarray(result.final.data, float)


def errors(field, ref):
    """(relative error of the mean, relative L2) of the whole state (all components)."""
    return (abs(field.mean() - ref.mean()) / abs(ref.mean()),
            float(np.sqrt(np.mean((field - ref) ** 2) / np.mean(ref ** 2))))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenes", nargs="+")
    ap.add_argument("--check-reference", action="store_true", help="also compare the reference with scipy DOP853")
    args = ap.parse_args()
    for name in args.scenes:
        run(name, "fused"), run(name, "rkl2")  # compile
        ref = run(name, "rkl2", accuracy=1e-8)[1]
        if args.check_reference:
            other = run(name, "scipy", rtol=1e-10, atol=1e-14)[1]
            print(f"{name}: reference vs DOP853 max relative difference {np.abs(ref - other).max() / np.abs(ref).max():.2e}")
        rows = [("fused", {}), ("rkl2", {}), ("rkl2", {"estimator": "doubling"}), ("rkl2", {"accuracy": 1e-3}),
                ("rkl2", {"accuracy": 1e-2})]
        base = None
        for solver, opt in rows:
            wall, field = run(name, solver, **opt)
            base = wall if base is None else base
            mean, l2 = errors(field, ref)
            label = solver + ("".join(f" {k} {v:g}" if isinstance(v, float) else f" {k} {v}" for k, v in opt.items())
                              if opt else " (default)")
            print(f"{name:10s} {label:22s} {wall:8.3f} s ({wall / base:5.2f} x fused)  mean {mean:.2e}  L2 {l2:.2e}",
                  flush=True)


if __name__ == "__main__":
    main()
