"""Stability maps of the fixed-step field steppers: the largest dt that still gives the right answer.

    OMP_WAIT_POLICY=passive python benchmarks/bench_stability.py [--quick] [--output output/benchmarks] [--no-verify]

Scenes (2D periodic steel monolayer, Model I, constant e), both with 1e-6 relative noise seeded in
the initial field (a smooth symmetric start hides the instability: probe section 7, P15):

* ``hot_spot``: ``cases.scenes.hot_spot`` on 32^2;
* ``four_decades``: the same box with Theta0 = Theta_max 10^(-4 (1 - sin^2(pi x/L) sin^2(pi y/L))),
  a temperature spanning four decades in space.

Steppers: fused (adaptive=False), py-pde euler, runge-kutta (RK4) and adams-bashforth (AB2) with
fixed dt, implicit (Picard iteration of backward Euler) and crank-nicolson (Picard). For each,
the multiple of dt is bisected (geometrically, 7 halvings between 0.125 and 64 times
dt_diff) for the largest dt at which the run to t_end = 2 s stays finite and positive at every
step AND agrees with the reference (DOP853 at rtol 1e-9, dense output) to 10 % in the relative
L2 norm of the field at every one of 20 frames. Each dt is snapped so that the frames fall on steps.

dt is reported as a multiple of
  dt_diff = dx^2 / (2 D_max), D_max = max inv_cap kappa_hat sqrt(Theta_max(0)),
  (in 2D forward Euler's conduction limit 2/lambda_cond = dx^2/(4 D_max) = 0.5 dt_diff, and
  2/explicit_rate_bound(Theta_max) with the sink is a little smaller, printed per scene), and of
  the cooling time t_cool = 1 / (b sqrt(Theta_max(0))), dTheta/dt = -b Theta^1.5.

Bisection runs: py-pde compiles a new stepper for each fixed dt (the step is a compiled constant,
~2-10 s each), so the bisection steps with the same update rules written here on py-pde's
compiled rate of the same PDE (``eq.make_pde_rhs``): Euler, classic RK4, py-pde's AB2 (first
step from the backward-Euler estimate of the previous state, as py-pde does) and py-pde's Picard
loops for implicit / crank-nicolson (maxiter 100, RMS increment < maxerror = 1e-4 m^2/s^2, the
defaults, raising ConvergenceError). The fused stepper runs itself (numba-cached, dt is an
argument). Then every py-pde stepper is run for real through ``FieldRun`` (refusal bypassed with
``run.driver.check = lambda *a: None``) at the first failing multiple and just below the
found limit, and HOW it ends is recorded: SolverFailure (PositivityGuard at frames / fused),
ConvergenceError, or a wrong answer without any error.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402
import pde  # noqa: E402
from pde.solvers.base import ConvergenceError  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from cases.scenes import hot_spot  # noqa: E402
from continuum.errors import SolverFailure  # noqa: E402
from continuum.run.loop import FieldRun  # noqa: E402
from continuum.steppers.fused import FusedSolver  # noqa: E402
from continuum.io.files import save_figure, write_csv  # noqa: E402

STEPPERS = ["fused", "euler", "runge-kutta", "adams-bashforth", "implicit", "crank-nicolson"]
T_END = 2.0
N_FRAMES = 20
TOL = 0.10
NOISE = 1e-6
MAXITER, MAXERROR = 100, 1e-4  # py-pde's Picard defaults (FieldRun passes none)


def scene(name, cells):
    # small grids (quick mode): a half-size box, so that the spot keeps two cells per width
    L = 0.1 if cells >= 20 else 0.05
    sc = (hot_spot(cells=cells, level="conduction") if cells >= 20
          else hot_spot(cells=cells, length=L, width=0.007, level="conduction"))
    if name == "four_decades":
        tmax = 2.5e-3
        sc.theta_t0 = lambda x, y: tmax * 10.0 ** (-4.0 * (1.0 - (np.sin(np.pi * x / L) * np.sin(np.pi * y / L)) ** 2))
        sc.name = "four_decades"
    eq, state = sc.field_pde()
    grid = eq.grid
    rng = np.random.default_rng(12345)
    state.data[...] *= 1.0 + NOISE * rng.standard_normal(state.data.shape)
    return eq, state


def scales(eq, state):
    tmax = float(state.data.max())
    dx = min(eq.grid.discretization)
    d_max = float(np.max(eq.problem.inv_cap * eq.problem.kappa_hat)) * math.sqrt(tmax)
    b = float(-eq.model.rates(float(eq.phi.flat[0]), 1.0)[0])
    return {"dt_diff": dx * dx / (2 * d_max), "euler_lim": 2.0 / eq.explicit_rate_bound(tmax),
            "cond_lim": 2.0 / eq.explicit_rate_bound(tmax, sink=False), "t_cool": 1.0 / (b * math.sqrt(tmax)),
            "theta_min": float(state.data.min()), "theta_max": tmax}


def same_pde(a, b):
    """Do two GranularEnergyPDEs have the same grid, model, boundary conditions and frozen fields?"""
    return (a.grid == b.grid and repr(a.model) == repr(b.model) and repr(a.bc) == repr(b.bc)
            and all(np.array_equal(getattr(a.problem, k), getattr(b.problem, k)) for k in ("phi", "kappa_hat", "inv_cap", "coef")))


class Reference:
    """DOP853 at rtol 1e-9 with dense output on py-pde's compiled rate.

    ``compiled``: a list of (eq, rhs) to reuse a rate compiled for the same PDE (quick mode: the
    two scenes differ in their initial field only), appended to after a compilation."""

    def __init__(self, eq, state, compiled=None):
        rhs = next((r for e, r in (compiled or []) if same_pde(e, eq)), None)
        if rhs is None:
            rhs = eq.make_pde_rhs(state, backend="numba")
            if compiled is not None:
                compiled.append((eq, rhs))
        shape = state.data.shape
        self.rhs = rhs
        y0 = state.data.ravel().copy()
        t0 = time.perf_counter()
        self.sol = solve_ivp(lambda t, y: rhs(y.reshape(shape), t).ravel(), (0.0, T_END), y0, method="DOP853",
                             rtol=1e-9, atol=1e-15 * y0.max(), dense_output=True)
        self.wall = time.perf_counter() - t0
        self.shape = shape

    def __call__(self, t):
        return self.sol.sol(t).reshape(self.shape)


class WrongAnswer(RuntimeError):
    """Finite and positive throughout, but more than 10 % away from the reference."""


def frames_for(dt):
    """(steps per frame, number of frames): frames on steps, about N_FRAMES of them to ~T_END."""
    per = max(1, round(T_END / N_FRAMES / dt))
    return per, max(1, round(T_END / (per * dt)))


def _check(y, t):
    if not np.all(np.isfinite(y)):
        raise SolverFailure(f"non-finite at t = {t:.4g} s")
    if np.any(y < 0):
        raise SolverFailure(f"negative at t = {t:.4g} s")


def replica_run(kind, rhs, y0, dt, ref):
    """Max relative L2 error over the frames; raises SolverFailure / ConvergenceError."""
    per, nfr = frames_for(dt)
    y = y0.copy()
    prev = y0 - dt * rhs(y0, 0.0) if kind == "adams-bashforth" else None
    t, worst = 0.0, 0.0
    for k in range(nfr):
        for _ in range(per):
            if kind == "euler":
                y = y + dt * rhs(y, t)
            elif kind == "runge-kutta":
                k1 = rhs(y, t)
                k2 = rhs(y + 0.5 * dt * k1, t + 0.5 * dt)
                k3 = rhs(y + 0.5 * dt * k2, t + 0.5 * dt)
                k4 = rhs(y + dt * k3, t + dt)
                y = y + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
            elif kind == "adams-bashforth":
                f_prev = rhs(prev, t - dt)
                f = rhs(y, t)
                prev = y
                y = y + dt * (1.5 * f - 0.5 * f_prev)
            elif kind in ("implicit", "crank-nicolson"):
                y_t = y
                if kind == "implicit":
                    y = y_t + dt * rhs(y_t, t)
                else:
                    r_t = rhs(y_t, t)
                    y = y_t + 0.5 * dt * (rhs(y_t, t + dt) + r_t)
                for _it in range(MAXITER):
                    y_prev = y
                    y = y_t + dt * rhs(y, t + dt) if kind == "implicit" else y_t + 0.5 * dt * (rhs(y, t + dt) + r_t)
                    if np.mean((y - y_prev) ** 2) < MAXERROR ** 2:
                        break
                else:
                    raise ConvergenceError(f"{kind} step did not converge")
            t += dt
            if not np.all(np.isfinite(y)) or np.any(y < 0):
                _check(y, t)
        r = ref(t)
        worst = max(worst, float(np.linalg.norm(y - r) / np.linalg.norm(r)))
    return worst


def fused_run(eq, state, dt, ref):
    per, nfr = frames_for(dt)
    solver = FusedSolver(eq, adaptive=False)
    s = state.copy()
    stepper = solver.make_stepper(s, dt)
    t, worst = 0.0, 0.0
    for k in range(nfr):
        t_next = (k + 1) * per * dt
        t = stepper(s, t, t_next)
        r = ref(t)
        worst = max(worst, float(np.linalg.norm(s.data - r) / np.linalg.norm(r)))
    return worst


def outcome(fn):
    """(ok, mode, error): ok means finite/positive and within 10 % at every frame."""
    try:
        with np.errstate(over="ignore", invalid="ignore"):
            err = fn()
    except SolverFailure as exc:
        return False, "SolverFailure", f"{exc}"[:80]
    except ConvergenceError as exc:
        return False, "ConvergenceError", f"{exc}"[:80]
    except (RuntimeError, FloatingPointError, ValueError) as exc:
        return False, type(exc).__name__, f"{exc}"[:80]
    if not np.isfinite(err):
        return False, "NaN", "nan"
    if err > TOL:
        return False, "wrong answer (no error)", f"max frame L2 error {err:.2g}"
    return True, "ok", f"{err:.2g}"


def bisect(test, lo=0.125, hi=64.0, halvings=7):
    """Largest passing multiple (geometric bisection); (lo, hi, mode at hi, mode at lo, n_evals)."""
    ok_lo = test(lo)
    if not ok_lo[0]:
        return 0.0, lo, ok_lo, ok_lo, 1
    res_hi = test(hi)
    if res_hi[0]:
        return hi, float("inf"), res_hi, res_hi, 2
    res_lo, n = ok_lo, 2
    for _ in range(halvings):
        mid = math.sqrt(lo * hi)
        r = test(mid)
        n += 1
        if r[0]:
            lo, res_lo = mid, r
        else:
            hi, res_hi = mid, r
    return lo, hi, res_hi, res_lo, n


def real_run(eq, state, name, dt, ref):
    """The py-pde stepper itself through FieldRun (refusal bypassed); frames as in the bisection."""
    per, nfr = frames_for(dt)
    ft = np.arange(nfr + 1) * per * dt
    opts = {"dt": dt}
    if name == "fused":
        opts["adaptive"] = False
    run = FieldRun(eq, state, ft, solver=name, solver_options=opts)
    run.driver.check = lambda *a: None

    def go():
        res = run.run()
        worst = 0.0
        for t, snap in res.snapshots.items():
            r = ref(t)
            worst = max(worst, float(np.linalg.norm(snap - r) / np.linalg.norm(r)))
        return worst

    return outcome(go)


def stability_map(scene_name, cells, verify, halvings, log=print, compiled=None):
    eq, state = scene(scene_name, cells)
    sc = scales(eq, state)
    ref = Reference(eq, state, compiled)
    rhs = ref.rhs
    y0 = state.data.copy()
    log(f"\n== {scene_name} {cells}^2: Theta {sc['theta_min']:.2e}..{sc['theta_max']:.2e}; dt_diff {sc['dt_diff']:.3g} s, "
        f"2/bound {sc['euler_lim']:.3g} s = {sc['euler_lim'] / sc['dt_diff']:.3f} dt_diff (conduction only "
        f"{sc['cond_lim'] / sc['dt_diff']:.3f}), t_cool {sc['t_cool']:.3g} s; reference {ref.wall:.1f} s")
    rows = []
    for name in STEPPERS:
        t0 = time.perf_counter()

        def test(m, name=name):
            dt = m * sc["dt_diff"]
            if name == "fused":
                return outcome(lambda: fused_run(eq, state, dt, ref))
            return outcome(lambda: replica_run(name, rhs, y0, dt, ref))

        lo, hi, res_hi, res_lo, n = bisect(test, halvings=halvings)
        row = {"scene": scene_name, "cells": cells * cells, "stepper": name, "max_ok_dt_over_dt_diff": lo,
               "first_fail_dt_over_dt_diff": hi, "max_ok_dt_over_2_bound": lo * sc["dt_diff"] / sc["euler_lim"],
               "max_ok_dt_over_t_cool": lo * sc["dt_diff"] / sc["t_cool"], "max_ok_dt_s": lo * sc["dt_diff"],
               "error_at_max_ok": res_lo[2], "failure_mode": res_hi[1], "failure_detail": res_hi[2].replace(",", ";"),
               "pypde_at_fail": "", "pypde_below": "", "evaluations": n,
               "euler_lim_over_dt_diff": sc["euler_lim"] / sc["dt_diff"], "t_cool_over_dt_diff": sc["t_cool"] / sc["dt_diff"]}
        if verify and np.isfinite(hi):
            ok, mode, detail = real_run(eq, state, name, hi * sc["dt_diff"], ref)
            row["pypde_at_fail"] = f"{mode}: {detail}".replace(",", ";")
            if lo > 0:
                ok2, mode2, detail2 = real_run(eq, state, name, 0.97 * lo * sc["dt_diff"], ref)
                row["pypde_below"] = f"{mode2}: {detail2}".replace(",", ";")
        rows.append(row)
        log(f"  {name:16s} ok up to {lo:7.3f} dt_diff = {row['max_ok_dt_over_2_bound']:6.2f} x 2/bound = "
            f"{row['max_ok_dt_over_t_cool']:6.3f} t_cool; first fail {hi:7.3f}: {res_hi[1]} ({res_hi[2][:50]})"
            + (f"; real py-pde at fail: {row['pypde_at_fail'][:60]}; below: {row['pypde_below'][:40]}" if verify else "")
            + f"  [{time.perf_counter() - t0:.0f} s]")
    return rows


FAILURE_SHORT = {"SolverFailure": "SF", "ConvergenceError": "CE", "wrong answer (no error)": "WRONG", "ok": ""}


def plot(path, rows):
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    fig = Figure(figsize=(11, 5.6), layout="constrained")
    axes = fig.subplots(1, 2)
    width = 0.8 / len(scenes)
    x = np.arange(len(STEPPERS))
    for ax, key, label in ((axes[0], "max_ok_dt_over_dt_diff", "largest good dt / (dx^2 / 2 D_max)"),
                           (axes[1], "max_ok_dt_over_t_cool", "largest good dt / t_cool")):
        for i, s in enumerate(scenes):
            sel = {r["stepper"]: r for r in rows if r["scene"] == s}
            vals = [sel[n][key] if n in sel else np.nan for n in STEPPERS]
            bars = ax.bar(x + (i - (len(scenes) - 1) / 2) * width, vals, width, color=f"C{i}")
            for b, n in zip(bars, STEPPERS):
                if n in sel and b.get_height() > 0:
                    mode = sel[n]["failure_mode"]
                    ax.text(b.get_x() + b.get_width() / 2, b.get_height() * 1.08, FAILURE_SHORT.get(mode, mode[:6]),
                            ha="center", va="bottom", fontsize=7, rotation=90)
        if key == "max_ok_dt_over_dt_diff":
            for s_i, s in enumerate(scenes):
                r0 = next(r for r in rows if r["scene"] == s)
                ax.axhline(r0["euler_lim_over_dt_diff"], color=f"C{s_i}", ls=":", lw=1)
        ax.set_yscale("log")
        vals = [r[key] for r in rows if r[key] > 0]
        if vals:  # room above the tallest bar for its rotated failure label
            ax.set_ylim(min(vals) / 4, max(vals) * 4)
        ax.set_xticks(x, STEPPERS, rotation=20, fontsize=8)
        ax.set_ylabel(label)
        ax.grid(True, axis="y", which="both", alpha=0.25)
    handles = [Patch(color=f"C{i}", label=s) for i, s in enumerate(scenes)]
    handles.append(Line2D([], [], color="0.3", ls=":", lw=1, label="2/bound: Euler's limit (left)"))
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=8, frameon=False)
    cells = rows[0]["cells"]
    fig.suptitle(f"Largest fixed dt that stays finite, positive and within 10 % of DOP853 at {N_FRAMES} frames\n"
                 f"({int(round(math.sqrt(cells)))}^2 cells, 1e-6 noise; above the bars: how the next larger dt "
                 "fails: SF SolverFailure, CE ConvergenceError, WRONG a silently wrong answer)", fontsize=9)
    save_figure(fig, path, bbox_inches="tight", pad_inches=0.15)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="16^2, 4 halvings, no py-pde verification, one compiled rate for both scenes (~10 s)")
    ap.add_argument("--output", default="output/benchmarks")
    ap.add_argument("--cells", type=int, default=None, help="cells per axis (default 32, quick 16)")
    ap.add_argument("--no-verify", action="store_true", help="skip the real py-pde runs at the found limits")
    args = ap.parse_args(argv)
    pde.config["backend.numba.multithreading"] = "never"
    cells = args.cells or (16 if args.quick else 32)
    verify = not (args.quick or args.no_verify)
    halvings = 4 if args.quick else 7
    print(f"bench_stability: {os.cpu_count()} CPUs, load {os.getloadavg()[0]:.2f}")
    rows = []
    compiled = [] if args.quick else None  # quick: one compiled rate serves both scenes
    for s in ("hot_spot", "four_decades"):
        rows += stability_map(s, cells, verify, halvings, compiled=compiled)
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    cmd = "OMP_WAIT_POLICY=passive python benchmarks/bench_stability.py " + " ".join(argv or sys.argv[1:])
    write_csv(out / "stability.csv", {c: [r[c] for r in rows] for c in rows[0]},
              comments=[cmd, f"t_end {T_END} s, {N_FRAMES} frames, 10 % L2 agreement with DOP853 rtol 1e-9, "
                        f"noise {NOISE:g}; dt_diff = dx^2/(2 D_max)"])
    plot(out / "stability.png", rows)
    print(f"wrote {out / 'stability.csv'} and stability.png")
    return rows


if __name__ == "__main__":
    main()
