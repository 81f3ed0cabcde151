"""Work-precision of the hydrodynamic level (issue 25, item 3): error against wall time for the
hydro solver's three diffusion treatments and py-pde's adaptive Runge-Kutta stepper, on five
problems with independent or converged references.

    OMP_WAIT_POLICY=passive python benchmarks/bench_hydro_work_precision.py [--quick] [--repeats N]
        [--problems shock_tube,shear,sound,hot_slab,clustering_2d] [--output docs/performance]
    OMP_WAIT_POLICY=passive python benchmarks/bench_hydro_work_precision.py --replot docs/performance/hydro_work_precision.csv

Problems (grid = cells along the first axis) and their error:

* ``shock_tube``: Sod's problem of tests/test_hydro.py (an elastic, dilute gas of particles so
  small that the mean free path is far below the cell: the Euler equations, gamma = 5/3), x in
  [0, 1] m between specular walls, to t = 2 ms; error: the L1 norm of phi - phi_exact over the
  cells, relative to the left state's phi, phi_exact the exact Riemann solution
  (tests/riemann_exact.py, Toro ch. 4) at the cell centres. Grids 100-800 cells.
* ``shear`` and ``sound``: the shear mode (k = 1.6 k_shear, decaying; 2D, n x 4 square cells,
  one wavelength) and the damped sound mode (k = 3 k_heat, the eigenvector of the longitudinal
  system; 1D, one wavelength) of the homogeneous cooling state of tests/test_hydro_linear.py
  (3D steel spheres d = 2 mm, classical KT, e = 0.9, phi = 0.05, Theta0 = 2.5e-3 m^2/s^2), at a
  relative amplitude EPS = 1e-6 (so that the nonlinear terms, O(EPS) relative, stay below the
  errors measured), over two e-foldings of the mode (the sound mode: 0.95 of a period);
  error: the relative L2 norm (over the cells, at t_end) of the field minus the linear solution
  of closures.stability sampled at the cell centres, u_y = EPS sqrt(Theta_h(t))
  exp(lambda s) sin(k x) for the shear mode and rho' = Re(EPS exp(i k x + lambda s)) for the
  sound mode, with Haff's Theta_h(t) and the scaled time s = int sqrt(Theta_h) dt in closed
  form. This is a field error, not a fitted rate: it holds the error of the rate (about
  |d lambda| s_end) and that of the mode's shape. Grids 16-64 (shear) and 16-128 (sound) cells
  per wavelength.
* ``hot_slab`` (cases.scenes, 1D, 70 mean free paths, the slab 4x hotter) to 0.15 Haff times of
  the cold gas (10 % of its default t_end, 0.246 s), grids 128-512; ``clustering_2d``
  (cases.scenes, Model I, 2D periodic, from its seeded initial noise) over two Haff times
  (0.601 s), grids 32^2-128^2. Error against a reference on a finer grid (hot_slab 2048 cells,
  4x the finest measured; clustering_2d 256^2, 2x) with explicit diffusion at a quarter of the
  default cfl and accuracy (0.1, 0.0125), its conserved state averaged back onto the measured
  grid by block means (as benchmarks/hydro_default_accuracy.py): hot_slab the L1 norm of
  Theta_T - Theta_T,ref relative to that of Theta_T,ref; clustering_2d the relative L2 norm of
  the velocity field u - u_ref (the flow that develops from the initial noise; the temperature
  follows the homogeneous cooling, which the exact sink step gets nearly right on any grid).
  The reference's step is checked on the grid half as fine (printed, and in the CSV as
  ref_step_check): its settings against half of them (cfl, accuracy and cfl_diff halved), in the
  same error measure; its grid error is that of the measured grids' convergence (the README).

Steppers: the hydro solver with ``diffusion`` = "explicit", "sts" and "auto" (the default), each
at the step factors f = 1, 1/2, 1/4, 1/8 (clustering_2d: 1, 1/2, 1/4) of its defaults, cfl =
0.4 f and accuracy = 0.05 f together, cfl_diff at its default 0.8 (where the explicit diffusion
limit sets the step, "explicit" takes the same steps at several f); py-pde's "runge-kutta"
(Runge-Kutta-Fehlberg 4(5), adaptive, on HydroPDE's full rate: the transport operator plus the
sink as a source, through py-pde's numpy backend as the package's py-pde driver runs it) at an
absolute tolerance per step of rtol * max(E0), E0 the initial energy density, rtol = 1e-5, 1e-7,
1e-9 (shock_tube and clustering_2d: 1e-5, 1e-7), on the grids where it takes seconds (each
problem's rk_grids; elsewhere it is skipped: there it would take minutes, e.g. clustering_2d at
32^2 and rtol 1e-9 17 s for one run, at 64^2 several times that).

Timing (benchmarks/_bench.py ``measure``): per problem and grid, every run is a function that
builds the solver and its stepper and integrates a fresh copy of the initial state; the runs are
interleaved (each round in a rotated order) and the median wall time reported. Warm-up: one
untimed call of every run at each problem's first grid (numba compiles or loads its cache there;
the larger grids reuse the same compiled kernels); then a first timed round, and as many further
rounds as fit in ROUND_BUDGET_S = 4 s at the first round's duration (up to ``--repeats`` = 5 in
all; the CSV's ``repeats``). One CSV row per run
(problem, grid, stepper, cfl, accuracy, rtol, steps, rejected, wall_s, spread, error); written
with the chart, both atomically (continuum.io.files: a temporary file, then os.replace):
docs/performance/hydro_work_precision.csv and .png (one panel
per problem, log-log error against wall time, one line per stepper and grid, the marker the
grid). ``--quick``: the smallest grid of each problem, short references, f = 1 and 1/4, one
round, written to output/benchmarks/ (a smoke run of seconds once numba's cache is warm).
``--replot CSV``: the chart and the time-to table again from an earlier run's CSV.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
for _p in (HERE, ROOT, ROOT / "tests"):
    if str(_p) not in sys.path:
        sys.path.insert(0, str(_p))

import pde  # noqa: E402
from pde.solvers.runge_kutta import RungeKuttaSolver  # noqa: E402

from _bench import measure  # noqa: E402
from riemann_exact import sample  # noqa: E402  (tests/riemann_exact.py)

from cases._common import DEFAULT_THETA_T0  # noqa: E402
from cases.scenes import clustering_2d, hot_slab  # noqa: E402
from closures import ClassicalKT, ConstantRestitution, Particles  # noqa: E402
from closures.scales import haff_time  # noqa: E402
from closures.stability import critical_wavenumbers, longitudinal_matrix, shear_mode_rate  # noqa: E402
from closures.transport import transport_for_model  # noqa: E402
from closures.walls import SpecularWall  # noqa: E402
from continuum.equations.hydro import HydroPDE, build_hydro_problem  # noqa: E402
from continuum.io.files import read_csv, save_figure, write_csv  # noqa: E402
from continuum.steppers.hydro import HydroSolver  # noqa: E402

OUT = ROOT / "docs" / "performance"
CFL0, ACCURACY0 = 0.4, 0.05          # the hydro solver's defaults
FACTORS = (1.0, 0.5, 0.25, 0.125)    # step factors: cfl = CFL0 f, accuracy = ACCURACY0 f
DIFFUSION = ("explicit", "sts", "auto")
RK_RTOLS = (1e-5, 1e-7, 1e-9)
ROUND_BUDGET_S = 4.0                 # the wall time [s] the further timed rounds of a grid may take
SIZES = {"explicit": 7, "sts": 5, "auto": 3.5, "runge-kutta": 4}  # explicit under auto where they coincide
STEPPER_LABELS = {"explicit": "hydro explicit", "sts": "hydro sts", "auto": "hydro auto (default)",
                  "runge-kutta": "py-pde runge-kutta"}

# -- the shock tube (tests/test_hydro.py) -------------------------------------------------------
SOD_LEFT, SOD_RIGHT = (1e-5, 0.0, 1e-5 * 1e4), (1.25e-6, 0.0, 1.25e-6 * 8e3)  # (phi, u, phi Theta)
SOD_T = 2e-3
SOD_GAMMA = 1.0 + 2.0 / 3.0


def shock_tube(n):
    """(eq, state, t_end) of Sod's problem on n cells (tests/test_hydro.py, 3D particles)."""
    model = ClassicalKT(Particles(3, 1e-11, 1.0), ConstantRestitution(1.0))
    grid = pde.CartesianGrid([[0.0, 1.0]], [n])
    x = grid.cell_coords[..., 0]
    problem = build_hydro_problem(model, grid, [(SpecularWall(), SpecularWall())],
                                  np.where(x < 0.5, SOD_LEFT[0], SOD_RIGHT[0]), np.where(x < 0.5, 1e4, 8e3))
    return HydroPDE(problem), problem.initial_state(), SOD_T


def shock_tube_error(eq, data, t):
    """L1 error of phi against the exact Riemann solution, relative to the left phi."""
    x = eq.grid.cell_coords[..., 0]
    phi = eq.problem.primitive(data)[0]
    exact = sample(SOD_LEFT, SOD_RIGHT, SOD_GAMMA, (x - 0.5) / t)[0]
    return float(np.mean(np.abs(phi - exact)) / SOD_LEFT[0])


# -- the linear modes of the homogeneous cooling state (tests/test_hydro_linear.py) ---------------
LIN_MODEL = ClassicalKT(Particles(3, 2e-3, 7800.0), ConstantRestitution(0.9))
LIN_TRANSPORT = transport_for_model(LIN_MODEL)
PHI, THETA0, EPS = 0.05, 2.5e-3, 1e-6
_B = -float(LIN_MODEL.rates(PHI, 1.0)[0])          # dTheta/dt = -b Theta^1.5 of the uniform gas
HAFF_T0 = 2.0 / (_B * math.sqrt(THETA0))           # Theta_h = Theta0 / (1 + t/t0)^2


def haff_theta(t):
    return THETA0 / (1.0 + t / HAFF_T0) ** 2


def scaled_time(t):
    """s = int_0^t sqrt(Theta_h) dt' [m] on Haff's law."""
    return math.sqrt(THETA0) * HAFF_T0 * math.log1p(t / HAFF_T0)


def time_for(s):
    return HAFF_T0 * math.expm1(s / (math.sqrt(THETA0) * HAFF_T0))


def _shear_setup():
    k_s, _ = critical_wavenumbers(LIN_MODEL, LIN_TRANSPORT, PHI)
    k = 1.6 * k_s
    lam = shear_mode_rate(LIN_MODEL, LIN_TRANSPORT, PHI, k)
    return k, lam, time_for(2.0 / abs(lam))


def _sound_setup():
    _, k_h = critical_wavenumbers(LIN_MODEL, LIN_TRANSPORT, PHI)
    k = 3.0 * k_h
    lam, vec = np.linalg.eig(longitudinal_matrix(LIN_MODEL, LIN_TRANSPORT, PHI, k))
    i = int(np.argmax(lam.imag))
    lam, v = complex(lam[i]), vec[:, i] / vec[0, i]
    s_end = min(2.0 / abs(lam.real), 6 * 2 * math.pi / lam.imag)
    return k, lam, v, time_for(s_end)


def shear(n):
    k, _, t_end = _shear_setup()
    length = 2 * math.pi / k
    grid = pde.CartesianGrid([[0.0, length], [0.0, 4 * length / n]], [n, 4], periodic=True)
    x = grid.cell_coords[..., 0]
    vel = np.stack([np.zeros(grid.shape), EPS * math.sqrt(THETA0) * np.sin(k * x)])
    problem = build_hydro_problem(LIN_MODEL, grid, "periodic", PHI, THETA0, velocity0=vel, transport=LIN_TRANSPORT)
    return HydroPDE(problem), problem.initial_state(), t_end


def shear_error(eq, data, t):
    """Relative L2 error of u_y against the linear shear mode."""
    k, lam, _ = _shear_setup()
    x = eq.grid.cell_coords[..., 0]
    u = eq.problem.primitive(data)[1][1]
    lin = EPS * math.sqrt(haff_theta(t)) * math.exp(lam * scaled_time(t)) * np.sin(k * x)
    return float(np.linalg.norm(u - lin) / np.linalg.norm(lin))


def sound(n):
    k, _, v, t_end = _sound_setup()
    grid = pde.CartesianGrid([[0.0, 2 * math.pi / k]], [n], periodic=True)
    x = grid.cell_coords[..., 0]
    wave = np.exp(1j * k * x)
    rho1, w1, th1 = (EPS * (v[j] * wave).real for j in range(3))
    problem = build_hydro_problem(LIN_MODEL, grid, "periodic", PHI * (1 + rho1), THETA0 * (1 + th1),
                                  velocity0=(math.sqrt(THETA0) * w1)[None], transport=LIN_TRANSPORT)
    return HydroPDE(problem), problem.initial_state(), t_end


def sound_error(eq, data, t):
    """Relative L2 error of rho' = phi/phi0 - 1 against the linear sound mode."""
    k, lam, _, _ = _sound_setup()
    x = eq.grid.cell_coords[..., 0]
    rho1 = eq.problem.primitive(data)[0] / PHI - 1.0
    lin = (EPS * np.exp(1j * k * x + lam * scaled_time(t))).real
    return float(np.linalg.norm(rho1 - lin) / np.linalg.norm(lin))


# -- the scenes, against a finer reference ---------------------------------------------------
_SLAB, _CLUSTER = hot_slab(), clustering_2d()
SLAB_T = 0.15 * haff_time(_SLAB.model, _SLAB.phi, DEFAULT_THETA_T0)        # 10 % of its default t_end
CLUSTER_T = 2.0 * haff_time(_CLUSTER.model, _CLUSTER.phi, _CLUSTER.theta_t0)  # two Haff times


def slab(n):
    eq, state = hot_slab(cells=n).field_pde()
    return eq, state, SLAB_T


def cluster(n):
    eq, state = clustering_2d(cells=n).field_pde()
    return eq, state, CLUSTER_T


def coarsen(data, shape):
    """Block means of data (nvar, *fine) onto ``shape`` (each fine axis a multiple of it)."""
    fine = data.shape[1:]
    fac = [f // c for f, c in zip(fine, shape)]
    split = sum(([c, f] for c, f in zip(shape, fac)), [])
    return data.reshape([data.shape[0]] + split).mean(axis=tuple(range(2, 2 * len(shape) + 1, 2)))


def slab_error(eq, data, ref):
    """L1 error of Theta_T against the block-averaged reference, relative to its L1 norm."""
    th = eq.problem.primitive(data)[2]
    th_ref = eq.problem.primitive(coarsen(ref, th.shape))[2]
    return float(np.sum(np.abs(th - th_ref)) / np.sum(np.abs(th_ref)))


def cluster_error(eq, data, ref):
    """Relative L2 error of the velocity field against the block-averaged reference."""
    u = eq.problem.primitive(data)[1]
    u_ref = eq.problem.primitive(coarsen(ref, u.shape[1:]))[1]
    return float(np.linalg.norm(u - u_ref) / np.linalg.norm(u_ref))


@dataclass
class Problem:
    name: str
    build: Callable                      # n -> (eq, state, t_end)
    error: Callable                      # (eq, data, t_end or reference) -> float
    grids: tuple
    quick_grids: tuple
    rk_grids: tuple = ()                 # grids where py-pde's runge-kutta runs (seconds, not minutes)
    rk_rtols: tuple = RK_RTOLS
    factors: tuple = FACTORS
    ref_grid: int | None = None          # reference grid (None: an exact or linear solution)
    quick_ref_grid: int | None = None
    what: str = ""


PROBLEMS = {
    "shock_tube": Problem("shock_tube", shock_tube, shock_tube_error, (100, 200, 400, 800), (100,),
                          rk_grids=(100,), rk_rtols=(1e-5, 1e-7), what="L1(phi - exact Riemann) / phi_L"),
    "shear": Problem("shear", shear, shear_error, (16, 32, 64), (16,), rk_grids=(16, 32),
                     what="L2(u_y - linear mode) / L2(linear mode)"),
    "sound": Problem("sound", sound, sound_error, (16, 32, 64, 128), (16,), rk_grids=(16, 32, 64),
                     what="L2(rho' - linear mode) / L2(linear mode)"),
    "hot_slab": Problem("hot_slab", slab, slab_error, (128, 256, 512), (64,), rk_grids=(128,),
                        ref_grid=2048, quick_ref_grid=256, what="L1(Theta_T - ref) / L1(ref), ref 4x finer"),
    "clustering_2d": Problem("clustering_2d", cluster, cluster_error, (32, 64, 128), (16,), rk_grids=(32,),
                             rk_rtols=(1e-5, 1e-7), factors=(1.0, 0.5, 0.25), ref_grid=256, quick_ref_grid=32,
                             what="L2(u - ref) / L2(ref), ref 2x finer"),
}


def hydro_run(eq, state, t_end, **opts):
    def run():
        solver = HydroSolver(eq, **opts)
        s = state.copy()
        solver.make_stepper(s)(s, 0.0, t_end)
        return s.data.copy(), int(solver.info["steps"]), int(solver.info["rejected"])
    return run


def rk_run(eq, state, t_end, rtol):
    """py-pde's adaptive Runge-Kutta-Fehlberg on HydroPDE's full rate (numpy backend: the rate
    itself is the package's compiled kernel), absolute tolerance rtol * max(E0) per step; the
    first step the hydro solver's acoustic limit at cfl 0.4."""
    amax = eq.step_rates(state)[0]
    tol = rtol * float(np.max(state.data[eq.problem.nd + 1]))

    def run():
        solver = RungeKuttaSolver(eq, backend="numpy", adaptive=True, tolerance=tol)
        s = state.copy()
        with np.errstate(all="ignore"):
            solver.make_stepper(s, dt=CFL0 / amax)(s, 0.0, t_end)
        return s.data.copy(), int(solver.info.get("steps", -1)), -1
    return run


def reference(prob, n_ref, log):
    """The finer-grid reference (explicit diffusion at a quarter of the default cfl and accuracy)
    and the check of its step: on the grid half as fine, the same settings against half of them
    (cfl, accuracy and cfl_diff halved), in the problem's error measure."""
    ref_opts = {"diffusion": "explicit", "cfl": CFL0 / 4, "accuracy": ACCURACY0 / 4}
    eq, state, t_end = prob.build(n_ref)
    t0 = time.perf_counter()
    data, steps, _ = hydro_run(eq, state, t_end, **ref_opts)()
    wall = time.perf_counter() - t0
    eq2, state2, _ = prob.build(n_ref // 2)
    a, _, _ = hydro_run(eq2, state2, t_end, **ref_opts)()
    b, bsteps, _ = hydro_run(eq2, state2, t_end, diffusion="explicit", cfl=CFL0 / 8, accuracy=ACCURACY0 / 8,
                             cfl_diff=0.4)()
    check = prob.error(eq2, a, b)
    log(f"  reference {prob.name} at {n_ref} cells: {steps} steps in {wall:.1f} s; its settings at {n_ref // 2} "
        f"cells differ from half of them ({bsteps} steps) by {check:.2e} (the error measure)")
    return data, {"ref_cells": n_ref, "ref_steps": steps, "ref_wall_s": wall, "ref_step_check": check}


def timed(runs, warmup, repeats):
    """measure() in rounds: one (after ``warmup`` untimed calls), then as many as fit in ROUND_BUDGET_S."""
    timing = measure(runs, repeats=1, warmup=warmup)
    round_s = sum(tm.times[0] for tm in timing.values())
    more = min(repeats - 1, int(ROUND_BUDGET_S // max(round_s, 1e-9)))
    if more > 0:
        extra = measure(runs, repeats=more, warmup=0)
        for k, tm in timing.items():
            tm.times += extra[k].times
            tm.result = extra[k].result
    return timing


def run_problem(prob, quick, repeats, log):
    grids = prob.quick_grids if quick else prob.grids
    factors = (1.0, 0.25) if quick else prob.factors
    ref, ref_info = None, {}
    if prob.ref_grid is not None:
        ref, ref_info = reference(prob, prob.quick_ref_grid if quick else prob.ref_grid, log)
    rows = []
    for gi, n in enumerate(grids):
        eq, state, t_end = prob.build(n)
        amax, dmax, relax = eq.step_rates(state)
        log(f"  {prob.name} {n}: t_end {t_end:.4g} s, acoustic limit {1 / amax:.3g} s, explicit diffusion limit "
            f"{1 / dmax:.3g} s (ratio {dmax / amax:.2f}), cooling time {1 / relax if relax > 0 else math.inf:.3g} s")
        runs, meta = {}, {}
        for d in DIFFUSION:
            for f in factors:
                key = f"{d} f={f:g}"
                runs[key] = hydro_run(eq, state, t_end, diffusion=d, cfl=CFL0 * f, accuracy=ACCURACY0 * f)
                meta[key] = {"stepper": d, "cfl": CFL0 * f, "accuracy": ACCURACY0 * f, "rtol": math.nan}
        if n in prob.rk_grids and not quick:
            for rtol in prob.rk_rtols:
                key = f"runge-kutta rtol={rtol:g}"
                runs[key] = rk_run(eq, state, t_end, rtol)
                meta[key] = {"stepper": "runge-kutta", "cfl": math.nan, "accuracy": math.nan, "rtol": rtol}
        timing = timed(runs, 1 if gi == 0 else 0, 1 if quick else repeats)
        for key, tm in timing.items():
            data, steps, rejected = tm.result
            if np.all(np.isfinite(data)):
                err = prob.error(eq, data, t_end if ref is None else ref)
            else:
                err = math.nan
            row = {"problem": prob.name, "grid": n, **meta[key], "steps": steps, "rejected": rejected,
                   "wall_s": tm.median, "spread": tm.spread, "repeats": len(tm.times), "error": err}
            rows.append(row)
            log(f"    {key:24s} steps {steps:7d} rejected {rejected:3d} wall {tm.median:8.4f} s "
                f"(x{len(tm.times)}, spread {tm.spread:.2f})  error {err:.3e}")
    for r in rows:
        r.update({k: ref_info.get(k, math.nan) for k in ("ref_cells", "ref_steps", "ref_step_check")})
    return rows


def provenance():
    """The commit and the state of the working tree the run measured (read-only git commands)."""
    import hashlib
    import subprocess

    def git(*a):
        try:
            return subprocess.run(["git", "-C", str(ROOT), *a], capture_output=True, text=True, timeout=30).stdout
        except (OSError, subprocess.SubprocessError):
            return "?"

    dirty = [line[3:] for line in git("status", "--porcelain", "--untracked-files=no").splitlines()]
    hashes = ", ".join(f"{f.name} {hashlib.sha256(f.read_bytes()).hexdigest()[:12]}" for f in (
        ROOT / "continuum" / "discretisation" / "hydro_kernels.py", ROOT / "continuum" / "steppers" / "hydro.py"))
    return (f"build: commit {git('rev-parse', '--short', 'HEAD').strip()}"
            + (f" with uncommitted changes to {', '.join(dirty)}" if dirty else "")
            + f"; sha256 {hashes}; HydroSolver.STS_SWITCH = {HydroSolver.STS_SWITCH:g}")


SLACK = 1.2  # the target of time_to: within 20 % of the smallest hydro error on a grid


def time_to(rows, problem, stepper, target):
    """The fastest run of ``stepper`` on ``problem`` (any grid, any step) with error <= target, or None."""
    ok = [r for r in rows if r["problem"] == problem and r["stepper"] == stepper and r["error"] <= target]
    return min(ok, key=lambda r: r["wall_s"]) if ok else None


def print_time_to(rows, names):
    print(f"\ntime to each grid's accuracy (target: {SLACK:g} x the smallest error of the hydro runs on that grid; "
          "the fastest run of each stepper, on any grid, at or below it: wall s (grid, cfl or rtol)):")
    for name in names:
        sel = [r for r in rows if r["problem"] == name]
        for g in sorted({r["grid"] for r in sel}):
            target = SLACK * float(np.nanmin([r["error"] for r in sel if r["grid"] == g and r["stepper"] != "runge-kutta"]))
            cells = []
            for s in list(DIFFUSION) + ["runge-kutta"]:
                r = time_to(rows, name, s, target)
                setting = "-" if r is None else f"{r['rtol'] if s == 'runge-kutta' else r['cfl']:g}"
                cells.append(f"{s} " + ("-" if r is None else f"{r['wall_s']:.3g} ({int(r['grid'])}, {setting})"))
            print(f"  {name:14s} grid {int(g):5d} target {target:.2e}: " + "  ".join(cells))


def plot(path, rows, title):
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    problems = list(dict.fromkeys(r["problem"] for r in rows))
    fig = Figure(figsize=(13, 8), layout="constrained")
    axes = fig.subplots(2, 3).ravel()
    colors = {"explicit": "C0", "sts": "C1", "auto": "C2", "runge-kutta": "C3"}
    markers = "osD^vP*X"
    for ax, p in zip(axes, problems):
        sel = [r for r in rows if r["problem"] == p]
        grids = sorted({r["grid"] for r in sel})
        for st in colors:
            for gi, g in enumerate(grids):
                # in the order of the sweep (the step factor, the tolerance), from the longest steps
                pts = [(r["wall_s"], r["error"]) for r in sorted(
                    (r for r in sel if r["stepper"] == st and r["grid"] == g and np.isfinite(r["error"])),
                    key=lambda r: -(r["rtol"] if st == "runge-kutta" else r["cfl"]))]
                if pts:
                    ax.loglog(*zip(*pts), color=colors[st], marker=markers[gi % len(markers)], ms=SIZES[st], lw=1,
                              alpha=0.8, ls="--" if st == "runge-kutta" else "-")
        ax.set_title(f"{p}: {PROBLEMS[p].what}", fontsize=8)
        ax.set_xlabel("wall time [s]", fontsize=8)
        ax.set_ylabel("error", fontsize=8)
        ax.grid(True, which="both", alpha=0.25)
        ax.tick_params(labelsize=7)
        ax.text(0.02, 0.02, "grids: " + ", ".join(f"{markers[i % len(markers)]} {g}" for i, g in enumerate(grids)),
                transform=ax.transAxes, fontsize=7, va="bottom")
    for ax in axes[len(problems):]:
        ax.axis("off")
    handles = [Line2D([], [], color=c, ls="--" if s == "runge-kutta" else "-", label=STEPPER_LABELS[s])
               for s, c in colors.items()]
    handles += [Line2D([], [], color="0.3", marker=m, ls="", label=f"grid {i + 1} (coarsest first)")
                for i, m in enumerate(markers[:4])]
    fig.legend(handles=handles, loc="outside lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=9)
    save_figure(fig, path)


def replot(csv_path):
    """The chart and the time-to table of an earlier run, from its CSV (the PNG next to it)."""
    cols, comments = read_csv(csv_path)
    rows = [dict(zip(cols, v)) for v in zip(*cols.values())]
    for r in rows:
        r.update(problem=str(r["problem"]), stepper=str(r["stepper"]), grid=int(r["grid"]))
    names = list(dict.fromkeys(r["problem"] for r in rows))
    print_time_to(rows, names)
    load = next((c.split("load ")[1].split(" ")[0] for c in comments if "load " in c), "?")
    plot(csv_path.with_suffix(".png"), rows, f"Hydrodynamic level: error against wall time ({comments[0].split('python ')[-1]}; "
         f"load {load})")
    print(f"wrote {csv_path.with_suffix('.png')}")
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="smallest grids, two step factors, one round (seconds)")
    ap.add_argument("--repeats", type=int, default=5, help="timed rounds at most (default 5)")
    ap.add_argument("--problems", default=",".join(PROBLEMS))
    ap.add_argument("--output", default=None, help="folder of the CSV and PNG (default docs/performance, "
                    "quick: output/benchmarks)")
    ap.add_argument("--replot", metavar="CSV", help="redraw the chart (and print the table) of an earlier run's CSV")
    args = ap.parse_args(argv)
    if args.replot:
        return replot(Path(args.replot))
    pde.config["backend.numba.multithreading"] = "never"
    names = [p.strip() for p in args.problems.split(",") if p.strip()]
    unknown = [p for p in names if p not in PROBLEMS]
    if unknown:
        ap.error(f"unknown problems {unknown}; choose from {', '.join(PROBLEMS)}")
    out = Path(args.output) if args.output else (ROOT / "output" / "benchmarks" if args.quick else OUT)
    start = time.perf_counter()
    load = os.getloadavg()[0]
    code_state = provenance()  # at the start: the code this process imports
    print(f"bench_hydro_work_precision: {os.cpu_count()} CPUs, load {load:.2f}", flush=True)
    rows = []
    for name in names:
        t0 = time.perf_counter()
        print(f"== {name}", flush=True)
        rows += run_problem(PROBLEMS[name], args.quick, args.repeats, lambda s: print(s, flush=True))
        print(f"   [{time.perf_counter() - t0:.0f} s]", flush=True)
    print_time_to(rows, names)
    cmd = ("OMP_WAIT_POLICY=passive python benchmarks/bench_hydro_work_precision.py " + " ".join(
        sys.argv[1:] if argv is None else argv)).strip()
    comments = [cmd.strip(), f"{os.cpu_count()} CPUs, load {load:.2f} at the start, {os.getloadavg()[0]:.2f} "
                f"at the end; total {time.perf_counter() - start:.0f} s",
                "steppers: hydro diffusion explicit/sts/auto at cfl = 0.4 f, accuracy = 0.05 f; py-pde runge-kutta "
                "adaptive at tolerance rtol * max(E0); rejected -1: not counted by py-pde",
                "errors: " + "; ".join(f"{n}: {PROBLEMS[n].what}" for n in names),
                "wall_s: median of the interleaved timed rounds (repeats), warm-up excluded; ref_step_check: on the "
                "grid half as fine as the reference, its settings against half of them (cfl, accuracy, cfl_diff)"]
    out.mkdir(parents=True, exist_ok=True)
    cols = ["problem", "grid", "stepper", "cfl", "accuracy", "rtol", "steps", "rejected", "wall_s", "spread",
            "repeats", "error", "ref_cells", "ref_steps", "ref_step_check"]
    comments.append(code_state)
    write_csv(out / "hydro_work_precision.csv", {c: [r[c] for r in rows] for c in cols}, comments=comments)
    plot(out / "hydro_work_precision.png", rows,
         f"Hydrodynamic level: error against wall time ({cmd.split('python ')[-1]}; load {load:.1f})")
    print(f"wrote {out / 'hydro_work_precision.csv'} and hydro_work_precision.png "
          f"[{time.perf_counter() - start:.0f} s]")
    return rows


if __name__ == "__main__":
    main()
