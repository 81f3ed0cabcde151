"""Time of a Model II e(v) fit: four free parameters (e0, A, mu, beta0) to 200 points of Theta_T.

    python benchmarks/bench_fit.py [--quick] [--repeat 3] [--output output/benchmarks]

The curve: the steel monolayer (2D, q = 0.4, phi = 0.2) cooled by Model II with the paper's e(v)
from Theta_T0 = 2.5e-2 m^2/s^2, Theta_R0 = 1e-2 m^2/s^2 (both held at their true values),
sampled at 200 log-spaced times from 0.02 to 30 s with a 3 % Gaussian error (sigma given); the
fit starts from e0 = 0.8, A = 0.25, mu = 0.36, beta0 = 0.3. The fit uses the fastest homogeneous
level, the ODE in u = Theta_T^-1/2 and lam of continuum.homogeneous.cool (DOP853, rtol 1e-10):
Model II with e(v) has no closed form. Reported: the median wall time of the least-squares fit
(continuum.fit.fit_problem with profile="none": the optimizer, the central-difference Jacobian at
the optimum and the covariance), the optimizer's function evaluations and Jacobians, the ODE solves
(each evaluation and each Jacobian column is one solve of the whole curve), solves per second, the
share of the wall time spent inside the solves, and the recovered parameters against the truth.
Writes ``fit_model_ii.csv`` and ``fit_model_ii.png`` (the chi^2 against the solve count, the time per stage).
``--quick``: 50 times, one repeat (a smoke run; its times mean little).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from closures import Particles  # noqa: E402
from continuum.fit import CoolingProblem, ModelSetup, fit_problem, simulate  # noqa: E402
from continuum.fit.problem import model_curves  # noqa: E402
from continuum.io.files import save_figure, write_csv  # noqa: E402

TRUTH = {"e0": 0.9, "A": 0.4, "Va": 0.02 ** 0.5, "mu": 0.6, "beta0": 0.1, "phi": 0.2, "theta_t0": 2.5e-2,
         "theta_r0": 1e-2}
START = {"e0": 0.8, "A": 0.25, "mu": 0.36, "beta0": 0.3}
FREE = ("e0", "A", "mu", "beta0")


class TracedProblem(CoolingProblem):
    """A CoolingProblem that records chi^2 after every solve (for the convergence chart)."""

    def residuals(self, z):
        r = super().residuals(z)
        self.trace.append((self.n_solves, float(r @ r)))
        return r


def one_fit(setup, data):
    prob = TracedProblem(data, setup, FREE, {k: v for k, v in TRUTH.items() if k not in FREE} | START)
    prob.trace = []
    t0 = time.perf_counter()
    res = fit_problem(prob, profile="none")
    return time.perf_counter() - t0, res, prob


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="50 times, one repeat")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--n-times", type=int, default=200)
    ap.add_argument("--output", default="output/benchmarks")
    args = ap.parse_args(argv)
    n_times, repeat = (50, 1) if args.quick else (args.n_times, args.repeat)
    setup = ModelSetup(Particles.monolayer_spheres(2e-3, 7800.0), "model-ii", "velocity")
    t = np.geomspace(0.02, 30.0, n_times)
    data = simulate(setup, TRUTH, t, noise=0.03, seed=42)
    one_fit(setup, data)  # warm-up: numba compiles (or loads) the rate kernel
    solve = []
    for _ in range(5):
        t0 = time.perf_counter()
        model_curves(setup, TRUTH, t)
        solve.append(time.perf_counter() - t0)
    runs = [one_fit(setup, data) for _ in range(repeat)]
    wall = statistics.median(r[0] for r in runs)
    _, res, prob = runs[-1]
    opt = res.optimizer
    solves = opt["total_solves"]  # the optimizer's and the central-difference Jacobian's at the optimum
    rate = solves / opt["total_wall_time_s"]
    maha = res.mahalanobis(TRUTH)
    print(f"Model II e(v), {len(FREE)} free ({', '.join(FREE)}), {res.n} points of Theta_T; level {opt['level']}")
    print(f"  fit {wall:.3f} s (median of {repeat}); optimizer {opt['nfev']} evaluations + {opt['njev']} Jacobians; "
          f"{solves} ODE solves ({opt['ode_solves']} in the optimizer), {rate:.0f} solves/s, "
          f"{1e3 * opt['total_wall_time_s'] / solves:.2f} ms per solve in the fit (a lone solve "
          f"{1e3 * statistics.median(solve):.2f} ms); {100 * prob.solve_time / opt['total_wall_time_s']:.0f} % "
          "of the wall time inside the solves")
    for name in FREE:
        e = res.parameters[name]
        print(f"  {name:6s} true {TRUTH[name]:.4g}  fitted {e.value:.4g}  95 % [{e.ci95[0]:.4g}, {e.ci95[1]:.4g}]  "
              f"{e.status}")
    print(f"  (z - z_true)^T C^-1 (z - z_true) = {maha:.2f} (chi^2 with {len(FREE)} dof: 99 % below 13.28)")
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    cols = {"n_times": [n_times], "n_points": [res.n], "n_free": [len(FREE)], "repeats": [repeat],
            "median_s": [wall], "min_s": [min(r[0] for r in runs)], "nfev": [opt["nfev"]], "njev": [opt["njev"]],
            "ode_solves": [solves], "optimizer_solves": [opt["ode_solves"]], "solves_per_s": [rate],
            "lone_solve_ms": [1e3 * statistics.median(solve)], "solve_fraction": [prob.solve_time / opt["total_wall_time_s"]], "chi2": [res.chi2], "mahalanobis": [maha]}
    for name in FREE:
        e = res.parameters[name]
        cols |= {f"{name}_true": [TRUTH[name]], f"{name}_fit": [e.value], f"{name}_lo95": [e.ci95[0]],
                 f"{name}_hi95": [e.ci95[1]]}
    write_csv(out / "fit_model_ii.csv", cols, comments=["python benchmarks/bench_fit.py" + (" --quick" if args.quick else ""),
                                               "Model II e(v), 4 free parameters, Theta_T with 3 % error; SI"])
    chart(out / "fit_model_ii.png", prob.trace, res, wall, solve)
    print(f"wrote {out / 'fit_model_ii.csv'}, {out / 'fit_model_ii.png'}")


def chart(path, trace, res, wall, solve):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 3.6), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    n, chi2 = np.array(trace).T
    ax1.semilogy(n, chi2 - res.chi2 + 1e-3, ".", ms=3, color="tab:blue")
    ax1.set_xlabel("ODE solves")
    ax1.set_ylabel(r"$\chi^2 - \chi^2_{min}$ (+1e-3)")
    ax1.set_title(f"convergence: {res.optimizer['nfev']} evaluations + {res.optimizer['njev']} Jacobians", fontsize=9)
    opt = res.optimizer
    per = opt["total_wall_time_s"] / opt["total_solves"]
    parts = {"inside the ODE solves": res.problem.solve_time,
             "everything else": opt["total_wall_time_s"] - res.problem.solve_time}
    ax2.barh(list(parts), list(parts.values()), color=["tab:red", "tab:gray"])
    for y, v in enumerate(parts.values()):
        ax2.text(v, y, f" {v:.2f} s", va="center", fontsize=8)
    ax2.set_xlabel("wall time of one fit [s]")
    ax2.set_xlim(0, 1.3 * max(parts.values()))
    ax2.set_title(f"median fit {wall:.2f} s: {opt['total_solves']} solves, {1e3 * per:.1f} ms each\n"
                  f"(a lone solve {1e3 * statistics.median(solve):.1f} ms)", fontsize=9)
    fig.suptitle(f"Model II e(v): fit of 4 parameters to {res.n} points", fontsize=10)
    save_figure(fig, path)


if __name__ == "__main__":
    main()
