"""Work-precision of the field solver (level 2) on the hot-spot scene, and the time-to-solution target.

    OMP_WAIT_POLICY=passive python benchmarks/bench_work_precision_field.py [--quick] [--output output/benchmarks]
        [--sizes 32,64,128] [--target-cells 256] [--skip-target] [--families rkl2,fused,"scipy DOP853"]

Scene: ``cases.scenes.hot_spot`` (2D periodic steel monolayer, Model I, constant e, uniform phi,
a Gaussian hot spot 10x the background). Every stepper py-pde offers that can run it, plus the
package's ``fused`` solver, integrates from t = 0 to T_100 = 6.78 s, when the mean temperature
has fallen 100-fold (printed and checked on every grid). ``rkl2`` (continuum.steppers.rkl2, second order,
super-time-stepping with the rkc error estimate, its default) runs at accuracies 1e-2 to 1e-8,
and as ``rkl2 doubling`` / ``rkl2 extrapolated`` / ``rkl2 history`` with its other estimators. Errors, against a converged reference on
the same grid (scipy DOP853 at rtol 1e-10; its distance to rtol 1e-9 is printed and written as
the reference's own error):

* ``err_mean``: |<Theta> - <Theta>_ref| / <Theta>_ref,
* ``err_l2``: ||Theta - Theta_ref||_2 / ||Theta_ref||_2 (the whole field, not only its norm).

Wall time EXCLUDES compilation by warm-up: each configured solver builds its stepper once
(``make_stepper``, where py-pde compiles), takes one short warm-up call (where scipy's lazy numba
compile lands), and only then is the stepper timed on the full interval from a fresh copy of the
initial state (the shortest of ``--repeat`` calls for runs under 1 s). The fused solver is numba-cached
on disk; the same warm-up applies. The driver (:func:`prepare`) calls the steppers the way
``continuum.run.loop.FieldRun`` does (same solver options, same scipy atol rule), without frames.
Fixed steps are chosen to divide T exactly (py-pde rounds the step count, P5 of the probe).

Failed runs (py-pde ConvergenceError of the Picard iterations, NaN, SolverFailure) are kept in
the CSV with their error message and drawn as crosses at the bottom of the chart.

Time-to-solution target (issue 4): hot spot on 256^2 cooled 1000-fold in the mean (t = 23.2 s) to
1e-3 relative accuracy in the L2 field error and in the mean, against fixed-step py-pde Euler at
its INITIAL stability limit, dt = 0.9 * 2 / explicit_rate_bound(Theta_max(0)). The reference is
DOP853 at rtol 1e-9, checked against rtol 1e-8 (the distance is printed). Candidates are tuned
(fused cfl/accuracy, BDF + sparse Jacobian rtol, DOP853 rtol); the fastest one that meets 1e-3 in
both errors is reported with its speed-up over the Euler baseline (target >= 10x).
"""

from __future__ import annotations

import argparse
import importlib
import math
import os
import sys
import time
import traceback
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402
import pde  # noqa: E402
import scipy.sparse as sp  # noqa: E402

from cases.scenes import hot_spot  # noqa: E402
from continuum.errors import SolverFailure  # noqa: E402
from continuum.backends.pypde import ADAPTIVE_RTOL  # noqa: E402
from continuum.run.loop import FieldRun  # noqa: E402
from continuum.steppers import solver_names, traits
from continuum.io.files import read_csv, save_figure, write_csv  # noqa: E402

importlib.import_module("continuum.steppers.fused")  # registers the "fused" solver with py-pde
importlib.import_module("continuum.steppers.rkl2")  # registers the "rkl2" solver with py-pde

#: time [s] at which the mean temperature of the hot spot has fallen 100-fold / 1000-fold
T_100 = 6.78
T_1000 = 23.2
#: largest dt * spectral radius on the negative real axis: the steppers' stability traits
STABILITY = {name: traits(name).stability for name in solver_names() if traits(name).stability}


# -- shared driver (also used by bench_stability and bench_scaling) ----------------------
def build(cells, noise=0.0, seed=0, scene=None):
    """(grid, eq, state) of the hot spot on cells^2 (or of ``scene``), with optional relative noise."""
    sc = scene if scene is not None else hot_spot(cells=cells, level="conduction")
    eq, state = sc.field_pde()
    grid = eq.grid
    if noise:
        rng = np.random.default_rng(seed)
        state.data[...] *= 1.0 + noise * rng.standard_normal(state.data.shape)
    return grid, eq, state


def euler_limit(eq, state, sink=True):
    """Forward Euler's stability limit 2 / bound at the initial maximum temperature [s]."""
    return 2.0 / eq.explicit_rate_bound(float(state.data.max()), sink=sink)


def step_limit(name, eq, state):
    """The fixed-step stability limit of stepper ``name`` at the initial state [s] (as FieldRun)."""
    return STABILITY[name] / eq.explicit_rate_bound(float(state.data.max()), sink=(name != "fused"))


def exact_dt(dt, t_end):
    """The largest step <= dt that divides t_end exactly (py-pde rounds the number of steps)."""
    return t_end / math.ceil(t_end / dt * (1 - 1e-12))


def periodic_pattern(shape):
    """Sparsity of the 5-point (2D) / 3-point (1D) / 7-point (3D) stencil with periodic wrap, C order."""
    mats = []
    for n in shape:
        c = sp.diags([1.0, 1.0, 1.0], [-1, 0, 1], shape=(n, n), format="lil", dtype=float)
        c[0, n - 1] = c[n - 1, 0] = 1
        mats.append(sp.csr_matrix(c))
    total = None
    for ax in range(len(shape)):
        term = None
        for k, n in enumerate(shape):
            m = mats[k] if k == ax else sp.identity(n, format="csr")
            term = m if term is None else sp.kron(term, m, format="csr")
        total = term if total is None else total + term
    total.data[:] = 1.0
    return total.tocsc()


def solver_options(name, opts, state):
    """The options FieldRun would pass (scipy atol, py-pde adaptive tolerance relative to Theta_max(0))."""
    opts = dict(opts)
    th0 = float(np.max(state.data))
    if name == "scipy" and "atol" not in opts:
        opts["atol"] = 1e-6 * opts.setdefault("rtol", 1e-6) * th0
    if opts.get("adaptive") and name in ("euler", "runge-kutta"):
        opts["tolerance"] = opts.pop("rtol", ADAPTIVE_RTOL) * th0
    if opts.pop("sparse_jac", False):
        opts["jac_sparsity"] = periodic_pattern(state.grid.shape)
    return opts


_SCIPY: dict = {}
#: the rtol ladder of the "scipy DOP853" family (--dop853-rtols: on 512^2 each run takes about 20 min)
DOP853_RTOLS = [1e-5, 1e-7, 1e-9]


def prepare(eq, state, name, opts=None, dt=None):
    """Compile stepper ``name`` and warm it up; return run(t_end) -> dict(data, wall_s, steps, t).

    ``run`` starts from a fresh copy of ``state`` each call and raises SolverFailure on a
    non-finite or negative result (py-pde's fixed steppers do not check: P6 of the probe).
    """
    cls = pde.solvers.registered_solvers()[name]
    o = solver_options(name, opts or {}, state)
    adaptive = name == "scipy" or (name in ("fused", "rkl2") and o.get("adaptive", True)) or o.get("adaptive", False)
    dt0 = dt if dt is not None else (None if name == "scipy" else 0.25 * euler_limit(eq, state))
    key = (id(eq), id(state))
    if name == "scipy" and key in _SCIPY:
        # ScipySolver passes solver_params to solve_ivp at every call: one compiled rhs serves
        # every method and tolerance on this problem (no recompilation between configurations)
        solver, stepper, _keep = _SCIPY[key]
        solver.solver_params = dict(o)
    else:
        solver = cls(eq, backend="numba", **o)
        work = state.copy()
        stepper = solver.make_stepper(work, dt0)
        stepper(work, 0.0, dt0 if dt0 is not None else 1e-6)  # warm-up: lazy compiles land here
        if name == "scipy":
            _SCIPY[key] = (solver, stepper, (eq, state))

    def run(t_end):
        solver.info["steps"] = 0
        if dt0 is not None:
            solver.info["dt"] = dt0  # adaptive steppers start from the same dt each call
        s = state.copy()
        t0 = time.perf_counter()
        t = stepper(s, 0.0, t_end)
        wall = time.perf_counter() - t0
        data = s.data
        if not np.all(np.isfinite(data)):
            raise SolverFailure(f"non-finite field at the end (t = {t:g} s)")
        if np.any(data < 0):
            raise SolverFailure(f"negative temperature at the end (min {data.min():.3g})")
        return {"data": data.copy(), "wall_s": wall, "steps": int(solver.info.get("steps", 0)), "t": float(t),
                "adaptive": adaptive}

    return run


def timed(run, t_end, repeat):
    """Run once; if it took < 1 s, run ``repeat`` times and keep the shortest wall time (the
    machine is shared: the minimum is the least disturbed run)."""
    out = run(t_end)
    walls = [out["wall_s"]]
    if out["wall_s"] < 1.0:
        for _ in range(repeat - 1):
            walls.append(run(t_end)["wall_s"])
    out["wall_s"] = float(np.min(walls))
    return out


def errors(data, ref):
    """(relative error of the mean, relative L2 error of the field)."""
    em = abs(data.mean() - ref.mean()) / ref.mean()
    el = float(np.linalg.norm(data - ref) / np.linalg.norm(ref))
    return float(em), el


def reference(eq, state, t_end, rtol=1e-10, check_rtol=1e-9, rkl2=None):
    """DOP853 at ``rtol`` and its distance to ``check_rtol`` (errors of the looser one); with
    ``rkl2`` = an accuracy, rkl2 at that accuracy and its distance to 10x it instead (for grids
    where DOP853 takes hours: its cost grows ~16x per doubling of the cells per side)."""
    if rkl2:
        ref = prepare(eq, state, "rkl2", {"accuracy": rkl2})(t_end)
        chk = prepare(eq, state, "rkl2", {"accuracy": 10 * rkl2})(t_end)
    else:
        ref = prepare(eq, state, "scipy", {"method": "DOP853", "rtol": rtol})(t_end)
        chk = prepare(eq, state, "scipy", {"method": "DOP853", "rtol": check_rtol})(t_end)
    return ref, errors(chk["data"], ref["data"])


def short_error(exc):
    msg = f"{type(exc).__name__}: {exc}".replace("\n", " ").replace(",", ";")
    return msg[:160]


# -- the method list -------------------------------------------------------------------
def methods(eq, state, quick=False, t_end=T_100):
    """(family, label, solver name, options, fixed dt or None) of every configuration."""
    lim = {n: step_limit(n, eq, state) for n in ("fused", "euler", "runge-kutta", "adams-bashforth")}
    e_lim = lim["euler"]
    out = []
    if quick:
        # a smoke run: every py-pde stepper compiles for seconds (whatever the grid), so only the
        # numba-cached fused solver and scipy (one compiled rhs serves every method) run here; the
        # failure path by a fused fixed dt beyond its stability limit; py-pde's Euler runs in the
        # time-to-solution target (its baseline)
        return [("rkl2", "rkl2 acc1e-05", "rkl2", {"accuracy": 1e-5}, None),
                ("fused", "fused cfl0.9 acc0.05", "fused", {"cfl": 0.9, "accuracy": 0.05}, None),
                ("fused", "fused cfl0.9 acc0.005", "fused", {"cfl": 0.9, "accuracy": 0.005}, None),
                ("fused fixed", "fused fixed 0.9x lim", "fused", {"adaptive": False},
                 exact_dt(0.9 * lim["fused"], t_end)),
                ("fused fixed", "fused fixed 5x lim", "fused", {"adaptive": False}, exact_dt(5 * lim["fused"], t_end)),
                ("scipy RK45", "RK45 rtol1e-06", "scipy", {"method": "RK45", "rtol": 1e-6}, None),
                ("scipy DOP853", "DOP853 rtol1e-07", "scipy", {"method": "DOP853", "rtol": 1e-7}, None),
                ("scipy BDF + sparse J", "BDF rtol0.0001", "scipy",
                 {"method": "BDF", "rtol": 1e-4, "sparse_jac": True}, None)]
    # the default solver's ladder has half decades (a user sets any accuracy; the other rkl2
    # families keep decades, as a comparison of their estimators)
    for a in [1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8]:
        out.append(("rkl2", f"rkl2 acc{a:g}", "rkl2", {"accuracy": a}, None))
    for a in [1e-1, 3e-2, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7]:
        out.append(("rkl2 doubling", f"rkl2 doubling acc{a:g}", "rkl2", {"accuracy": a, "estimator": "doubling"}, None))
    for a in [1e-1, 3e-2, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7]:
        out.append(("rkl2 history", f"rkl2 history acc{a:g}", "rkl2", {"accuracy": a, "estimator": "history"}, None))
    for a in [1e-1, 3e-2, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7]:
        out.append(("rkl2 extrapolated", f"rkl2 extrapolated acc{a:g}", "rkl2",
                    {"accuracy": a, "estimator": "extrapolated"}, None))
    acc = [0.1, 0.02, 0.005] if quick else [0.1, 0.03, 0.01, 0.003, 0.001]
    for a in acc:
        out.append(("fused", f"fused cfl0.9 acc{a:g}", "fused", {"cfl": 0.9, "accuracy": a}, None))
    if not quick:
        for c, a in [(0.5, 0.003), (0.5, 0.001), (0.25, 0.0003)]:
            out.append(("fused", f"fused cfl{c:g} acc{a:g}", "fused", {"cfl": c, "accuracy": a}, None))
    for f in ([0.9, 0.3] if quick else [0.9, 0.5, 0.25]):
        out.append(("euler fixed", f"euler {f:g}x lim", "euler", {}, exact_dt(f * e_lim, t_end)))
    for r in ([1e-6] if quick else [1e-5, 1e-6, 1e-7]):
        out.append(("euler adaptive", f"euler adaptive tol{r:g}", "euler", {"adaptive": True, "rtol": r}, None))
    for f in ([0.9] if quick else [0.9, 0.5]):
        out.append(("rk4 fixed", f"rk4 {f:g}x lim", "runge-kutta", {}, exact_dt(f * lim["runge-kutta"], t_end)))
    for r in ([1e-7] if quick else [1e-6, 1e-8, 1e-10]):
        out.append(("rk45 adaptive (py-pde)", f"rk adaptive tol{r:g}", "runge-kutta", {"adaptive": True, "rtol": r}, None))
    for f in ([0.9] if quick else [0.9, 0.5]):
        out.append(("adams-bashforth fixed", f"ab2 {f:g}x lim", "adams-bashforth", {},
                    exact_dt(f * lim["adams-bashforth"], t_end)))
    for f in ([0.5, 1.5] if quick else [0.5, 0.9, 1.5, 3.0]):
        out.append(("implicit (Picard)", f"implicit {f:g}x euler lim", "implicit", {}, exact_dt(f * e_lim, t_end)))
        out.append(("crank-nicolson (Picard)", f"cn {f:g}x euler lim", "crank-nicolson", {},
                    exact_dt(f * e_lim, t_end)))
    for r in ([1e-6] if quick else [1e-4, 1e-6, 1e-8]):
        out.append(("scipy RK45", f"RK45 rtol{r:g}", "scipy", {"method": "RK45", "rtol": r}, None))
    for r in ([1e-7] if quick else DOP853_RTOLS):
        out.append(("scipy DOP853", f"DOP853 rtol{r:g}", "scipy", {"method": "DOP853", "rtol": r}, None))
    for r in ([1e-4, 1e-6] if quick else [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8]):
        out.append(("scipy BDF + sparse J", f"BDF rtol{r:g}", "scipy",
                    {"method": "BDF", "rtol": r, "sparse_jac": True}, None))
    # LSODA takes no sparsity pattern; lband = uband = n gives it a banded FD Jacobian (the
    # periodic wrap of the outer axis lies outside the band: an approximate Newton matrix)
    n = state.grid.shape[1]
    for r in ([1e-4] if quick else [1e-4, 1e-6]):
        out.append(("scipy LSODA banded J", f"LSODA rtol{r:g}", "scipy",
                    {"method": "LSODA", "rtol": r, "lband": n, "uband": n}, None))
    return out


FAMILY_STYLE = {
    "rkl2": ("k", "o"), "rkl2 doubling": ("0.3", "s"), "rkl2 history": ("0.45", "d"), "rkl2 extrapolated": ("C6", "o"), "fused": ("C3", "o"), "fused fixed": ("C3", "s"), "euler fixed": ("C0", "s"),
    "euler adaptive": ("C0", "D"),
    "rk4 fixed": ("C1", "s"), "rk45 adaptive (py-pde)": ("C1", "D"), "adams-bashforth fixed": ("C5", "s"),
    "implicit (Picard)": ("C7", "v"), "crank-nicolson (Picard)": ("C8", "^"), "scipy RK45": ("C2", "P"),
    "scipy DOP853": ("C4", "X"), "scipy BDF + sparse J": ("C9", "*"), "scipy LSODA banded J": ("C6", "h"),
}


#: end times by cooling factor of the mean
T_COOLED = {100: T_100, 1000: T_1000}


def work_precision(cells, repeat, quick, log=print, problem=None, families=None, cooling=100, budget=None,
                   rkl2_reference=None):
    """Rows of every configuration on cells^2 cooled ``cooling``-fold. ``budget`` [s]: once a run of
    a family took longer, that family's later (tighter) configurations are skipped and kept as
    rows with status 'skipped: over the budget'. ``rkl2_reference``: the reference is rkl2 at
    this accuracy (:func:`reference`), not DOP853."""
    t_end = T_COOLED[cooling]
    grid, eq, state = problem or build(cells)
    lim_e = euler_limit(eq, state)
    log(f"\n== {cells}^2: Euler limit at t=0 {lim_e:.3g} s, conduction-only limit {euler_limit(eq, state, False):.3g} s")
    t0 = time.perf_counter()
    ref, (ref_em, ref_el) = reference(eq, state, t_end, rkl2=rkl2_reference)
    m0 = state.data.mean()
    what = (f"rkl2 accuracy {rkl2_reference:g}: {ref['steps']} steps" if rkl2_reference
            else f"DOP853 rtol 1e-10: {ref['steps']} rhs evaluations")
    log(f"reference {what}, {ref['wall_s']:.1f} s; mean fell {m0 / ref['data'].mean():.1f}-fold; "
        f"{'10x the accuracy' if rkl2_reference else 'rtol 1e-9'} differs by {ref_em:.2e} (mean), {ref_el:.2e} (L2) "
        f"[{time.perf_counter() - t0:.0f} s incl. compile]")
    rows, over = [], set()
    for family, label, name, opts, dt in methods(eq, state, quick, t_end):
        if families and family not in families:
            continue
        if rkl2_reference and name == "rkl2" and opts.get("accuracy") == rkl2_reference and "estimator" not in opts:
            continue  # the reference itself (its error would read 0)
        row = {"cells": cells * cells, "cooling": cooling, "t_end_s": t_end, "family": family, "label": label, "solver": name,
               "dt_over_euler_limit": (dt / lim_e) if dt else float("nan"), "wall_s": float("nan"),
               "steps": 0, "err_mean": float("nan"), "err_l2": float("nan"), "status": "ok",
               "ref_err_mean": ref_em, "ref_err_l2": ref_el}
        if family in over:
            row["status"] = f"skipped: over the budget of {budget:g} s per run"
            rows.append(row)
            continue
        try:
            out = timed(prepare(eq, state, name, opts, dt), t_end, repeat)
            row["wall_s"], row["steps"] = out["wall_s"], out["steps"]
            if budget is not None and out["wall_s"] > budget:
                over.add(family)
            if abs(out["t"] - t_end) > 1e-9 * t_end:
                raise RuntimeError(f"ended at t = {out['t']} instead of {t_end}")
            row["err_mean"], row["err_l2"] = errors(out["data"], ref["data"])
        except Exception as exc:  # noqa: BLE001  failures are results here
            row["status"] = short_error(exc)
            if not isinstance(exc, (SolverFailure, RuntimeError, ValueError, FloatingPointError)):
                traceback.print_exc()
        rows.append(row)
        log(f"  {label:28s} {row['wall_s']:9.3f} s  steps {row['steps']:8d}  mean {row['err_mean']:.2e}  "
            f"L2 {row['err_l2']:.2e}  {'' if row['status'] == 'ok' else row['status'][:90]}")
    return rows


def fastest_at(rows, cells, tol, cooling=None):
    ok = [r for r in rows if r["cells"] == cells * cells and r["status"] == "ok"
          and (cooling is None or r.get("cooling", 100) == cooling)
          and r["err_mean"] <= tol and r["err_l2"] <= tol]
    return min(ok, key=lambda r: r["wall_s"]) if ok else None


# -- time-to-solution ------------------------------------------------------------------
def target(cells, t_end, repeat, quick, log=print, problem=None):
    """Fastest method to 1e-3 against fixed-step py-pde Euler at 0.9x its initial limit.

    ``problem``: a (grid, eq, state) of build(cells) to reuse (quick mode: the scipy right-hand
    side compiled for the work-precision runs of the same grid serves the reference here too)."""
    grid, eq, state = problem or build(cells)
    m0 = state.data.mean()
    rtol_ref, rtol_chk = (1e-9, 1e-8)
    t0 = time.perf_counter()
    ref, (em, el) = reference(eq, state, t_end, rtol=rtol_ref, check_rtol=rtol_chk)
    log(f"\n== target {cells}^2 to t = {t_end} s: reference DOP853 rtol {rtol_ref:g} ({ref['wall_s']:.0f} s, "
        f"{ref['steps']} rhs evaluations), mean fell {m0 / ref['data'].mean():.0f}-fold; rtol {rtol_chk:g} "
        f"differs by {em:.1e} (mean) {el:.1e} (L2) [{time.perf_counter() - t0:.0f} s]")
    dt_e = exact_dt(0.9 * euler_limit(eq, state), t_end)
    cands = [("euler fixed 0.9x initial limit (baseline)", "euler", {}, dt_e),
             ("fused fixed dt = same dt (adaptive=False)", "fused", {"adaptive": False}, dt_e)]
    for c in ((0.9,) if quick else (1.0, 0.9, 0.7)):
        for a in ([0.05, 0.01] if quick else [0.1, 0.05, 0.02, 0.01]):
            cands.append((f"fused cfl {c:g} accuracy {a:g}", "fused", {"cfl": c, "accuracy": a}, None))
    for r in ([1e-4] if quick else [1e-3, 1e-4, 1e-5]):
        cands.append((f"scipy BDF sparse J rtol {r:g}", "scipy", {"method": "BDF", "rtol": r, "sparse_jac": True}, None))
    for r in ([1e-5] if quick else [1e-4, 1e-5]):
        cands.append((f"scipy DOP853 rtol {r:g}", "scipy", {"method": "DOP853", "rtol": r}, None))
    rows = []
    for label, name, opts, dt in cands:
        row = {"label": label, "solver": name, "wall_s": float("nan"), "steps": 0, "err_mean": float("nan"),
               "err_l2": float("nan"), "status": "ok", "cells": cells * cells, "t_end_s": t_end}
        try:
            out = timed(prepare(eq, state, name, opts, dt), t_end, repeat)
            row["wall_s"], row["steps"] = out["wall_s"], out["steps"]
            row["err_mean"], row["err_l2"] = errors(out["data"], ref["data"])
        except Exception as exc:  # noqa: BLE001
            row["status"] = short_error(exc)
        rows.append(row)
        log(f"  {label:44s} {row['wall_s']:8.2f} s  steps {row['steps']:7d}  mean {row['err_mean']:.1e}  "
            f"L2 {row['err_l2']:.1e}  {'' if row['status'] == 'ok' else row['status'][:80]}")
    base = rows[0]["wall_s"]
    for r in rows:
        r["speedup_vs_euler"] = base / r["wall_s"] if r["wall_s"] > 0 else float("nan")
        r["meets_1e-3"] = bool(r["status"] == "ok" and r["err_mean"] <= 1e-3 and r["err_l2"] <= 1e-3)
    good = [r for r in rows[1:] if r["meets_1e-3"]]
    best = min(good, key=lambda r: r["wall_s"]) if good else None
    if best:
        log(f"TIME-TO-SOLUTION {cells}^2, cooled {m0 / ref['data'].mean():.0f}-fold, 1e-3: fastest is "
            f"'{best['label']}' {best['wall_s']:.2f} s vs Euler baseline {base:.2f} s: "
            f"{best['speedup_vs_euler']:.1f}x shorter (target >= 10x: {'met' if best['speedup_vs_euler'] >= 10 else 'NOT met'})")
    else:
        log("TIME-TO-SOLUTION: no candidate met 1e-3")
    return rows, {"ref_err_mean": em, "ref_err_l2": el, "ref_wall_s": ref["wall_s"],
                  "cooled": m0 / ref["data"].mean(), "best": best}


# -- time to 1e-3 on a large grid: the default solver against today's fused ------------------
def time_to(which, out, cmd, tag="", tol=1e-3, log=print, ref_accuracy=1e-7, families=None, fused_accuracies=None,
            reference_file=None):
    """Wall time to ``tol`` (mean and L2) of rkl2 and of fused on the hot spot at ``which``^2 cells
    to T_100, or on box_3d at 128^3 (``which`` = '128x3') to t = 1 s. The reference is rkl2 at
    ``ref_accuracy`` (DOP853 at these sizes takes hours); its distance to 10 x ref_accuracy is
    printed and written. Each solver runs its settings from loose to tight and stops at the first that meets tol.

    ``families`` (default both) and ``fused_accuracies`` (default 0.05 ... 0.001) restrict the plan;
    with ``reference_file`` (.npz) the reference is loaded from it, or computed and saved there by the
    run that includes rkl2, while a fused-only run waits for it: the two families can then run as two
    processes on the two cores (128^3: fused alone takes about 2 h)."""
    if which.endswith("x3"):
        from cases.scenes import box_3d
        n = int(which[:-2])
        grid, eq, state = build(n, scene=box_3d(cells=n, level="conduction"))
        t_end, name = 1.0, f"box_3d {n}^3"
    else:
        n = int(which)
        grid, eq, state = build(n)
        t_end, name = T_100, f"hot spot {n}^2"
    log(f"== time to {tol:g}: {name}, t = {t_end} s")
    plans = {"rkl2": [("rkl2", {"accuracy": a}) for a in (1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4)],
             "fused": [("fused", {"cfl": 0.9, "accuracy": a})
                       for a in (fused_accuracies or (0.05, 0.03, 0.01, 0.003, 0.001))]}
    plans = {f: p for f, p in plans.items() if families is None or f in families}
    refd = {}

    def the_reference():
        if refd:
            return refd
        path = Path(reference_file) if reference_file else None
        if path is not None and not path.exists() and "rkl2" not in plans:
            log(f"waiting for the reference {path} (written by the rkl2 run)")
            while not path.exists():
                time.sleep(30)
        if path is not None and path.exists():
            z = np.load(path)
            if str(z["case"]) != name or float(z["accuracy"]) != ref_accuracy:
                raise SystemExit(f"{path} holds the reference of {z['case']} at rkl2 accuracy {float(z['accuracy']):g}, "
                                 f"not of {name} at {ref_accuracy:g}: give another --time-to-reference-file")
            refd.update(data=z["data"], wall_s=float(z["wall_s"]), err=(float(z["err_mean"]), float(z["err_l2"])))
        else:
            ref, err = reference(eq, state, t_end, rkl2=ref_accuracy)
            refd.update(data=ref["data"], wall_s=ref["wall_s"], err=err)
            if path is not None:
                tmp = path.with_name(path.name + ".part.npz")
                np.savez(tmp, data=refd["data"], wall_s=refd["wall_s"], err_mean=refd["err"][0], err_l2=refd["err"][1],
                         case=name, accuracy=ref_accuracy)
                os.replace(tmp, path)  # atomic: a waiting run never reads half a file
        log(f"reference rkl2 accuracy {ref_accuracy:g}: {refd['wall_s']:.1f} s; accuracy {10 * ref_accuracy:g} differs by "
            f"{refd['err'][0]:.2e} (mean), {refd['err'][1]:.2e} (L2)")
        return refd

    if "rkl2" in plans or (reference_file and Path(reference_file).exists()):
        the_reference()  # a file of another case or accuracy is refused before any run
    rows = []
    for fam, plan in plans.items():
        for solver, opts in plan:
            row = {"case": name, "family": fam, "options": " ".join(f"{k}={v}" for k, v in opts.items()),
                   "t_end_s": t_end, "wall_s": float("nan"), "steps": 0, "err_mean": float("nan"),
                   "err_l2": float("nan"), "meets": False, "status": "ok"}
            try:
                o = prepare(eq, state, solver, opts)(t_end)
                row["wall_s"], row["steps"] = o["wall_s"], o["steps"]
                row["err_mean"], row["err_l2"] = errors(o["data"], the_reference()["data"])
                row["meets"] = row["err_mean"] <= tol and row["err_l2"] <= tol
            except Exception as exc:  # noqa: BLE001  failures are results here
                row["status"] = short_error(exc)
            rows.append(row)
            log(f"  {fam:6s} {row['options']:24s} {row['wall_s']:9.2f} s  steps {row['steps']:7d}  "
                f"mean {row['err_mean']:.2e}  L2 {row['err_l2']:.2e}  {'meets' if row['meets'] else ''}")
            if row["meets"]:
                break
    best = {f: min((r["wall_s"] for r in rows if r["family"] == f and r["meets"]), default=float("nan"))
            for f in plans}
    best = {f: best.get(f, float("nan")) for f in ("rkl2", "fused")}
    log(f"time to {tol:g}: rkl2 {best['rkl2']:.2f} s, fused {best['fused']:.2f} s, fused/rkl2 = "
        f"{best['fused'] / best['rkl2']:.3g}")
    cols = list(rows[0])
    refd = the_reference()
    write_csv(out / f"time_to_1e-3{tag}.csv", {c: [r[c] for r in rows] for c in cols},
              comments=[cmd, f"reference rkl2 accuracy {ref_accuracy:g} ({refd['wall_s']:.0f} s); {10 * ref_accuracy:g} differs by "
                        f"{refd['err'][0]:.2e} (mean) {refd['err'][1]:.2e} (L2)",
                        f"time to {tol:g}: rkl2 {best['rkl2']:.3g} s, fused {best['fused']:.3g} s"])
    return rows


# -- chart -----------------------------------------------------------------------------
def plot(path, rows, sizes):
    """One column per grid and cooling (L2 error above, error of the mean below)."""
    from matplotlib.figure import Figure

    panels = sorted({(r["cells"], r.get("cooling", 100)) for r in rows})
    fig = Figure(figsize=(max(8.0, 4.6 * len(panels)), 9), layout="constrained")
    axes = fig.subplots(2, len(panels), squeeze=False)
    for col, (nn, cooling) in enumerate(panels):
        n = int(round(math.sqrt(nn)))
        sel = [r for r in rows if r["cells"] == nn and r.get("cooling", 100) == cooling]
        for row_i, key in enumerate(("err_l2", "err_mean")):
            ax = axes[row_i, col]
            okvals = [r[key] for r in sel if r["status"] == "ok" and r[key] > 0]
            floor = min(okvals) / 10 if okvals else 1e-12
            for fam, (color, marker) in FAMILY_STYLE.items():
                good = [r for r in sel if r["family"] == fam and r["status"] == "ok"]
                bad = [r for r in sel if r["family"] == fam and r["status"] != "ok"]
                if good:
                    good.sort(key=lambda r: r["wall_s"])
                    ax.loglog([r["wall_s"] for r in good], [max(r[key], 1e-16) for r in good], marker=marker,
                              color=color, ls="-", lw=1, ms=6, label=fam)
                if bad:
                    w = [r["wall_s"] if np.isfinite(r["wall_s"]) else 1e-3 for r in bad]
                    ax.scatter(w, [floor] * len(bad), marker="x", color=color, s=50,
                               label=None if good else f"{fam} (failed)")
            ax.axhline(1e-3, color="k", ls=":", lw=0.8)
            ax.axhline(1e-6, color="k", ls=":", lw=0.8)
            ax.axhline(sel[0]["ref_err_l2" if key == "err_l2" else "ref_err_mean"], color="0.5", ls="--", lw=0.8)
            ax.set_xlabel("wall time [s] (compilation excluded)")
            ax.set_ylabel("relative L2 error of the field" if key == "err_l2" else "relative error of the mean")
            ax.set_title(f"hot spot {n}x{n}, t = {T_COOLED[cooling]} s (mean cooled {int(cooling)}x)", fontsize=10)
            ax.grid(True, which="both", alpha=0.25)
    handles = {}
    for ax in axes.flat:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    fig.legend(list(handles.values()), list(handles), loc="outside lower center", ncol=min(6, len(handles)), fontsize=8)
    capped = sorted({r["family"] for r in rows if str(r["status"]).startswith("skipped")})
    fig.suptitle("Work-precision of the field solvers on the hot spot\n(x at the bottom: run failed; dotted: 1e-3 "
                 "and 1e-6; dashed: the reference's own error, DOP853 rtol 1e-10 vs 1e-9, or at 512^2 and up rkl2 "
                 "accuracy 1e-8 vs 1e-7 (--rkl2-reference)"
                 + (f"; capped by a time budget per run, tighter settings not run: {', '.join(capped)}" if capped else "")
                 + ")", fontsize=10)
    save_figure(fig, path)


def _number_runs(nums):
    """'3-6, 9' for [3, 4, 5, 6, 9]."""
    out, start, prev = [], None, None
    for n in sorted(nums) + [None]:
        if start is None:
            start = prev = n
        elif n is not None and n == prev + 1:
            prev = n
        else:
            out.append(f"{start}" if start == prev else f"{start}-{prev}")
            start = prev = n
    return ", ".join(out)


def _clusters(points, tol=0.07):
    """Group (number, x, y) points closer than ``tol`` decades in both x and y (greedy, single link)."""
    groups = []
    for p in sorted(points, key=lambda q: q[1]):
        for g in groups:
            if any(abs(math.log10(p[1] / q[1])) < tol and abs(math.log10(p[2] / q[2])) < tol for q in g):
                g.append(p)
                break
        else:
            groups.append([p])
    return groups


def _target_style(r):
    """(colour, marker) of a time-to-solution candidate, by solver family."""
    label = r["label"]
    if r["solver"] == "euler":
        return "C0", "s"
    if r["solver"] == "fused":
        return ("C3", "s") if "adaptive=False" in label else ("C3", "o")
    return ("C9", "*") if "BDF" in label else ("C4", "X")


def plot_target(path, rows, info):
    """Error against wall time of the time-to-solution candidates.

    Points are numbered; the key beside the axes gives each number's configuration, wall time,
    error and speed-up (many fused configurations land on the same spot: one label per cluster
    of points instead of overlapping texts)."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    fig = Figure(figsize=(12.5, 6.4), layout="constrained")
    ax = fig.subplots()
    base = rows[0]["wall_s"]
    key = [Line2D([], [], color="k", ls=":", lw=1, label="1e-3: the accuracy target (both errors)"),
           Line2D([], [], color="C0", ls="--", lw=1, label=f"Euler baseline ({_fmt_s(base)})"),
           Line2D([], [], color="C2", ls="--", lw=1, label="10x shorter than the baseline")]
    points = []
    for i, r in enumerate(rows, 1):
        color, marker = _target_style(r)
        name = r["label"].replace("scipy ", "")
        if r["status"] == "ok" and np.isfinite(r["wall_s"]):
            err = max(r["err_mean"], r["err_l2"])
            ax.loglog(r["wall_s"], err, marker, color=color, ms=8 if marker == "*" else 7, alpha=0.8, ls="none")
            points.append((i, r["wall_s"], err))
            text = f"{i:2d}  {name}: {_fmt_s(r['wall_s'])}, error {err:.1e}, {r['speedup_vs_euler']:.1f}x"
            key.append(Line2D([], [], color=color, marker=marker, ls="none", ms=6, label=text))
        else:
            key.append(Line2D([], [], color=color, marker="x", ls="none", ms=6,
                              label=f"{i:2d}  {name}: failed ({r['status'][:40]})"))
    for g in _clusters(points):
        right = max(g, key=lambda q: q[1])
        top = max(q[2] for q in g)
        ax.annotate(_number_runs([q[0] for q in g]), (right[1], top), xytext=(7, 5), textcoords="offset points",
                    fontsize=8, fontweight="bold", color="0.15")
    ax.axhline(1e-3, color="k", ls=":", lw=1)
    ax.axvline(base, color="C0", ls="--", lw=1)
    ax.axvline(base / 10, color="C2", ls="--", lw=1)
    walls = [q[1] for q in points] + [base / 10]
    errs = [q[2] for q in points] + [1e-3]
    ax.set_xlim(min(walls) / 2, max(walls) * 4)  # room on the right for the cluster numbers
    ax.set_ylim(min(errs) / 3, max(errs) * 3)
    ax.set_xlabel("wall time [s] (compilation excluded)")
    ax.set_ylabel("max(relative L2 error, relative error of the mean)")
    b = info["best"]
    n = int(math.sqrt(rows[0]["cells"]))
    ax.set_title(f"Time to solution: hot spot {n}x{n}, mean cooled {info['cooled']:.0f}-fold, to 1e-3\n"
                 + (f"fastest: {b['label']}, {b['speedup_vs_euler']:.1f}x shorter than fixed-step Euler" if b
                    else "no candidate met 1e-3"), fontsize=10)
    ax.grid(True, which="both", alpha=0.25)
    fig.legend(handles=key, loc="outside right upper", fontsize=7.5, frameon=False, handletextpad=0.4,
               title="number: configuration: wall time, error, speed-up vs Euler", title_fontsize=8,
               alignment="left")
    save_figure(fig, path)


def _fmt_s(s):
    return f"{s * 1e3:.2g} ms" if s < 0.1 else f"{s:.3g} s"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="32^2 only, fused and scipy configurations; target on the same 32^2 problem (~15 s)")
    ap.add_argument("--output", default="output/benchmarks")
    ap.add_argument("--sizes", default=None, help="comma-separated grid sizes (default 32,64,128)")
    ap.add_argument("--target-cells", type=int, default=None, help="grid of the time-to-solution target (256)")
    ap.add_argument("--skip-target", action="store_true")
    ap.add_argument("--target-only", action="store_true", help="only the time-to-solution target")
    ap.add_argument("--repeat", type=int, default=3, help="timed repeats of runs under 1 s (the shortest)")
    ap.add_argument("--cooling", default="100", help="comma-separated cooling factors of the mean (100, 1000)")
    ap.add_argument("--budget", type=float, default=None,
                    help="seconds per run: a family's tighter settings are skipped after a longer run")
    ap.add_argument("--tag", default="", help="suffix of the CSV/PNG names")
    ap.add_argument("--time-to", default=None, metavar="GRID",
                    help="time to 1e-3 only: '1024' (hot spot 1024^2) or '128x3' (box_3d 128^3), rkl2 vs fused")
    ap.add_argument("--time-to-reference", type=float, default=1e-7, help="rkl2 accuracy of --time-to's reference")
    ap.add_argument("--time-to-reference-file", default=None, metavar="NPZ",
                    help="--time-to's reference: loaded from this file, or computed and saved there (by a run with rkl2)")
    ap.add_argument("--fused-accuracies", default=None,
                    help="--time-to: comma-separated fused accuracy settings (default 0.05,0.03,0.01,0.003,0.001)")
    ap.add_argument("--rkl2-reference", type=float, default=None, metavar="ACCURACY",
                    help="work-precision reference: rkl2 at this accuracy instead of DOP853 rtol 1e-10 (512^2 and up)")
    ap.add_argument("--replot", default=None, metavar="CSV[,CSV...]",
                    help="only draw OUTPUT/work_precision_field.png from these CSVs (each panel from one run)")
    ap.add_argument("--dop853-rtols", default=None, help="comma-separated rtols of the DOP853 family (1e-5,1e-7,1e-9)")
    ap.add_argument("--families", default=None,
                    help="comma-separated method families to run (e.g. 'rkl2,fused,scipy DOP853'; default all)")
    args = ap.parse_args(argv)
    pde.config["backend.numba.multithreading"] = "never"  # serial: P9 of the probe
    if args.dop853_rtols:
        DOP853_RTOLS[:] = [float(r) for r in args.dop853_rtols.split(",")]
    sizes = [int(s) for s in args.sizes.split(",")] if args.sizes else ([32] if args.quick else [32, 64, 128])
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    cmd = "OMP_WAIT_POLICY=passive python benchmarks/bench_work_precision_field.py " + " ".join(argv or sys.argv[1:])
    print(f"bench_work_precision_field: {os.cpu_count()} CPUs, load {os.getloadavg()[0]:.2f}")
    rows = []
    # quick: one problem per grid, shared by the work-precision runs and the target (one compile)
    problems = {} if not args.quick else {n: build(n) for n in set(sizes) | {args.target_cells or 32}}
    if args.replot:
        rows, seen = [], set()
        for f in args.replot.split(","):  # a panel (grid, cooling) from the first CSV that has it
            cols, _ = read_csv(f)
            keys = list(cols)
            mine = set()
            for i in range(len(cols[keys[0]])):
                r = {k: (cols[k][i].item() if hasattr(cols[k][i], "item") else cols[k][i]) for k in keys}
                r["status"] = str(r["status"])
                panel = (r["cells"], r.get("cooling", 100))
                if panel not in seen:
                    rows.append(r)
                    mine.add(panel)
            seen |= mine
        plot(out / "work_precision_field.png", rows, sizes)
        return rows
    if args.time_to:
        time_to(args.time_to, out, cmd, args.tag, ref_accuracy=args.time_to_reference,
                families=args.families.split(",") if args.families else None,
                fused_accuracies=[float(a) for a in args.fused_accuracies.split(",")] if args.fused_accuracies else None,
                reference_file=args.time_to_reference_file)
        return []
    for cooling in (int(c) for c in args.cooling.split(",")):
        for n in ([] if args.target_only else sizes):
            rows += work_precision(n, args.repeat, args.quick, problem=problems.get(n),
                                   families=args.families.split(",") if args.families else None,
                                   cooling=cooling, budget=args.budget, rkl2_reference=args.rkl2_reference)
    if rows:
        _write_work_precision(out, rows, sizes, cmd, args.tag, args.rkl2_reference)
    if not args.skip_target:
        tc = args.target_cells or (32 if args.quick else 256)
        trows, info = target(tc, T_1000, args.repeat, args.quick, problem=problems.get(tc))
        cols = ["label", "solver", "cells", "t_end_s", "wall_s", "steps", "err_mean", "err_l2", "speedup_vs_euler",
                "meets_1e-3", "status"]
        write_csv(out / "time_to_solution_field.csv", {c: [r[c] for r in trows] for c in cols},
                  comments=[cmd, f"reference DOP853 rtol 1e-9 ({info['ref_wall_s']:.0f} s); rtol 1e-8 differs by "
                            f"{info['ref_err_mean']:.2e} (mean) {info['ref_err_l2']:.2e} (L2)",
                            "speedup_vs_euler: wall time of fixed-step py-pde Euler at 0.9 x 2/bound(t=0) over this one"])
        plot_target(out / "time_to_solution_field.png", trows, info)
    print(f"wrote results under {out}")
    return rows


def _write_work_precision(out, rows, sizes, cmd, tag="", rkl2_reference=None):
    cols = list(rows[0])
    against = (f"rkl2 at accuracy {rkl2_reference:g} (ref_err_*: {10 * rkl2_reference:g} vs {rkl2_reference:g})"
               if rkl2_reference else "DOP853 rtol 1e-10 (ref_err_*: rtol 1e-9 vs 1e-10)")
    write_csv(out / f"work_precision_field{tag}.csv", {c: [r[c] for r in rows] for c in cols},
              comments=[cmd, f"hot spot, errors at t_end_s against {against}; wall time excludes compilation (warm-up)"])
    plot(out / f"work_precision_field{tag}.png", rows, sizes)
    print("\nfastest per grid (both errors <= tol):")
    for n in sizes:
        for tol in (1e-3, 1e-6):
            b = fastest_at(rows, n, tol)
            print(f"  {n:4d}^2  {tol:g}: " + (f"{b['label']} {b['wall_s']:.3f} s" if b else "none reached it"))
    print("\nrkl2 (and its history estimate) against the fastest OTHER family at the same accuracy "
          "(both errors <= tol; time ratio < 1: rkl2 faster):")
    for nn, cooling in sorted({(r["cells"], r.get("cooling", 100)) for r in rows}):
        n = int(round(math.sqrt(nn)))
        for tol in (1e-2, 1e-3, 1e-4, 1e-6, 1e-8):
            for mine in ("rkl2", "rkl2 history", "rkl2 extrapolated"):
                r = fastest_at([x for x in rows if x["family"] == mine], n, tol, cooling)
                others = [x for x in rows if not x["family"].startswith("rkl2")]
                o = fastest_at(others, n, tol, cooling)
                ratio = f"{r['wall_s'] / o['wall_s']:.3g}" if r and o else "n/a"
                print(f"  {n:4d}^2 x{cooling} {tol:g}: {mine}/{o['label'] if o else 'nobody'} = {ratio}  "
                      f"({mine} {r['wall_s'] if r else float('nan'):.3g} s, next {o['wall_s'] if o else float('nan'):.3g} s)")


if __name__ == "__main__":
    main()
