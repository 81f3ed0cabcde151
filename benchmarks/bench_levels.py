"""The automatic level choice measured: closed form, ODE and field solver on a uniform scene.

    python benchmarks/bench_levels.py [--quick] [--repeat 3] [--output output/benchmarks]

Scenes: ``cases.scenes.uniform_box`` (periodic steel monolayer, phi = 0.2, Theta_T0 =
2.5e-3 m^2/s^2, t_end = 5 s, 40 log-spaced frames from 5 ms), which the scene itself
would run at the lowest level:
  A  Model I, constant e (cools about 300-fold): levels 0, 1 and 2; reference: Haff's
     closed form (exact to round-off);
  B  Model II, e(v) (cools about 1100-fold; full mode only): levels 1 and 2 (no closed
     form exists); reference: the ODE with DOP853 at rtol 1e-13.
Accuracy: E = max over the 40 frames of |<Theta_T> - Theta_ref| / Theta_ref, with
<Theta_T> the mass-weighted mean of the field (it stays uniform). Every level is run at
the loosest tolerance of a ladder for which E <= TARGET = 1e-6 (the closed form has no
tolerance; it is at round-off):
  level 0  ``cool(model, phi, Theta_T0, t_end, t_eval=frames)`` (what the scene picks);
  level 1  the same with ``force_ode=True``, DOP853 (cool's default method), rtol from
           1e-3 ... 1e-12, atol = 1e-3 rtol; also at cool's default rtol = 1e-11;
  level 2  ``scene.run_field()`` (py-pde, solver "scipy" = solve_ivp RK45 per frame
           interval, atol = 1e-6 rtol max Theta_T0 as the field runner sets it) on 4^2,
           16^2 and 64^2 cells, rtol from 1e-5 ... 1e-10;
  level 2  ``scene.run_field()`` with the scenes' default field solver "fused"
           (continuum/steppers/fused.py), accuracy from 0.05 (its default) ... 1e-6 (cfl 0.9). On
           scene A its step is Haff's exact step (round-off at the default accuracy); on
           scene B the e(v) sink is frozen over a step (first order: E ~ 0.36 accuracy), so
           the target needs accuracy 2e-6 (~3.5 million steps): there it runs on 4^2 only
           (FUSED_MAX_CELLS_B; ~3 s per run; 16^2 would take ~30 s per run, 64^2 ~7 min:
           the per-cell e(v) sink costs ~0.1 us per cell and step).
Field solver compile time: ``run_field`` builds a new PDE each call and, with "scipy",
numba compiles its right-hand side inside the run, so every call pays a compilation (the
fused solver's kernels are numba-cached on disk: no compile per run). Three times are
reported per grid: the first ``run_field`` of that grid in the process (cold: py-pde's
operators and numba's type caches are compiled too), the median of later ``run_field``
calls (what a user pays per run in a warm process), and the median of runs that reuse
one compiled right-hand side (the integration alone; a ScipySolver subclass that compiles
once per equation object; for "fused", a FieldRun on a prebuilt equation). compile =
run_field median - integration (for "fused": building the scene's PDE, no compile); cold
extra = first - run_field median.
Times are medians of interleaved repeats (benchmarks/_bench.py) of the whole call (ten times
as many repeats for field runs under 0.1 s, the fused ones).

Writes levels.csv and levels.png under --output. --quick: scene A, "scipy" on 4^2 cells
and "fused" on 4^2 and 16^2, a shorter rtol ladder (from 1e-6, where scene A meets the
target), one repeat (a smoke run, ~15 s).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

_HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(_HERE.parent))
sys.path.insert(0, str(_HERE))

import pde  # noqa: E402

from _bench import measure, time_call  # noqa: E402
from cases.scenes import uniform_box  # noqa: E402
from continuum.run.loop import FieldRun  # noqa: E402
from continuum.homogeneous import cool  # noqa: E402
from continuum.io.files import save_figure, write_csv  # noqa: E402

TARGET = 1e-6
ODE_RTOLS = tuple(10.0 ** -k for k in range(3, 13))
FIELD_RTOLS = tuple(10.0 ** -k for k in range(5, 11))
FIELD_RTOLS_QUICK = (1e-6, 1e-7)
FUSED_ACCURACIES = (0.05, 0.01, 1e-3, 1e-4, 1e-5, 2e-6, 1e-6)
#: scene B (e(v)): the fused solver needs accuracy ~2e-6 there; larger grids take minutes per run
FUSED_MAX_CELLS_B = 4
ATOL_PER_RTOL = 1e-3
REF_RTOL = 1e-13
SCENES = (("A", "Model I, constant e", "model-i", "constant"),
          ("B", "Model II, e(v)", "model-ii", "velocity"))


class _CompiledOnceScipy(pde.solvers.ScipySolver):
    """py-pde's scipy solver, but compiling the right-hand side once per equation object,
    so that repeated runs measure the integration alone (benchmark device only)."""

    name = "bench_scipy_compiled_once"
    _compiled: dict = {}

    def make_stepper(self, state, dt=None):
        self._select_backend(state)
        backend = self.backend
        key = (id(self.pde), state.data.shape)
        if key not in self._compiled:
            self._compiled[key] = (self.pde, backend.make_pde_rhs(self.pde, state))
        rhs = self._compiled[key][1]
        backend.make_pde_rhs = lambda eq, st: rhs  # instance attribute: this call only
        try:
            return super().make_stepper(state, dt)
        finally:
            del backend.make_pde_rhs


def rel_error(theta, ref):
    return float(np.max(np.abs(np.asarray(theta) - ref) / ref))


def scene_setup(model_name, restitution, cells=4):
    s = uniform_box(model=model_name, restitution=restitution, cells=cells, level="conduction")
    frames = s.frame_times()
    phi, th0 = float(s.phi), float(s.theta_t0)
    return s, frames, phi, th0


def homogeneous_levels(key, s, frames, phi, th0, repeats):
    """Rows of levels 0 and 1 and the reference curve."""
    m = s.model
    b = m.haff_coefficient(phi)
    if b is not None:
        ref = cool(m, phi, th0, s.t_end, t_eval=frames).theta_t
        ref_note = "Haff's closed form"
    else:
        ref = cool(m, phi, th0, s.t_end, t_eval=frames, force_ode=True, rtol=REF_RTOL,
                   atol=ATOL_PER_RTOL * REF_RTOL).theta_t
        d12 = rel_error(cool(m, phi, th0, s.t_end, t_eval=frames, force_ode=True, rtol=1e-12,
                             atol=ATOL_PER_RTOL * 1e-12).theta_t, ref)
        ref_note = f"ODE DOP853 at rtol {REF_RTOL:g} (differs from rtol 1e-12 by {d12:.1e})"

    def ode(rtol):
        return lambda: cool(m, phi, th0, s.t_end, t_eval=frames, force_ode=True, rtol=rtol,
                            atol=ATOL_PER_RTOL * rtol)

    rtol_eq = next(r for r in ODE_RTOLS if rel_error(ode(r)().theta_t, ref) <= TARGET)
    funcs = {"ode_equal": ode(rtol_eq), "ode_default": lambda: cool(m, phi, th0, s.t_end, t_eval=frames,
                                                                   force_ode=True),
             "auto_scene": s.run_homogeneous}
    if b is not None:
        funcs["closed"] = lambda: cool(m, phi, th0, s.t_end, t_eval=frames)
    tm = measure(funcs, repeats=repeats * 10, warmup=2)
    rows = []
    if b is not None:
        rows.append(row(key, 0, "closed form (level 0)", "", 0.0, rel_error(tm["closed"].result.theta_t, ref),
                        tm["closed"].median, nfev=0, solver="closed form"))
    r = tm["ode_equal"]
    rows.append(row(key, 1, f"ODE DOP853 rtol {rtol_eq:.0e} (level 1)", "", rtol_eq,
                    rel_error(r.result.theta_t, ref), r.median, nfev=r.result.info["nfev"], solver="DOP853"))
    r = tm["ode_default"]
    rows.append(row(key, 1, "ODE at cool() defaults rtol 1e-11", "", 1e-11, rel_error(r.result.theta_t, ref),
                    r.median, nfev=r.result.info["nfev"], solver="DOP853"))
    r = tm["auto_scene"]
    rows.append(row(key, 0 if b is not None else 1, f"scene.run_homogeneous() -> {r.result.level}", "",
                    0.0 if b is not None else 1e-11, rel_error(r.result.theta_t, ref), r.median,
                    nfev=r.result.info.get("nfev", 0), solver=str(r.result.level)))
    return rows, ref, ref_note


def row(scene, level, label, cells, rtol, error, median_s, *, nfev=0, first_s=float("nan"),
        integrate_s=float("nan"), repeats=0, solver="", accuracy=float("nan")):
    return {"scene": scene, "level": level, "label": label, "cells": cells, "rtol": rtol, "error": error,
            "median_s": median_s, "first_s": first_s, "integrate_s": integrate_s, "nfev": nfev,
            "repeats": repeats, "first_rtol": float("nan"), "cold_extra_s": float("nan"), "solver": solver,
            "accuracy": accuracy}


def field_level(key, model_name, restitution, cells, ref, repeats, solver="scipy", ladder=FIELD_RTOLS):
    """Level-2 row of ``solver`` ("scipy": rtol ladder; "fused": accuracy ladder) on cells^2."""
    s, frames, _, th0 = scene_setup(model_name, restitution, cells)
    fused = solver == "fused"

    def options(tol):
        return {"accuracy": tol} if fused else {"rtol": tol}

    def run_field(tol):
        def f():
            s.solver, s.solver_options = solver, options(tol)
            return s.run_field()[0]
        return f

    eq, state = s.field_pde()
    grid = eq.grid

    def integrate(tol):
        if fused:  # numba-cached: nothing to compile; the run without building the scene's PDE
            return lambda: FieldRun(eq, state, frames, solver="fused", solver_options=options(tol)).run()
        opts = {"rtol": tol, "atol": 1e-6 * tol * th0}  # what FieldRun sets for "scipy"
        return lambda: FieldRun(eq, state, frames, solver=_CompiledOnceScipy, solver_options=opts).run()

    # cold run first (before anything else compiles this grid), at the ladder's loosest tolerance
    first_rtol = ladder[0]
    first_s, _ = time_call(run_field(first_rtol))
    rtol_eq, err = None, None
    for r in ladder:  # loosest tolerance at the target, found with the compiled-once solver
        t_int, res_int = time_call(integrate(r))
        err = rel_error(res_int.stats["theta_t_mean_m2_s2"], ref)
        if err <= TARGET:
            rtol_eq = r
            break
    if rtol_eq is None:
        raise RuntimeError(f"field solver {solver} did not reach {TARGET:g} on {cells}^2 cells (error {err:.2e})")
    funcs = {"run_field": run_field(rtol_eq), "integrate": integrate(rtol_eq)}
    if rtol_eq != first_rtol:  # the warm time at the cold run's tolerance, for the cold extra
        funcs["run_field_first_rtol"] = run_field(first_rtol)
    if max(first_s, t_int) < 0.1:  # runs of milliseconds (fused): more repeats for a stable median
        repeats *= 10
    tm = measure(funcs, repeats=repeats, warmup=0)
    res = tm["run_field"].result
    error = rel_error(res.stats["theta_t_mean_m2_s2"], ref)
    err_int = rel_error(tm["integrate"].result.stats["theta_t_mean_m2_s2"], ref)
    if not np.isclose(error, err_int, rtol=1e-6, atol=1e-15):
        raise RuntimeError(f"compiled-once solver differs from run_field: {err_int:.3e} vs {error:.3e}")
    warm_first = tm.get("run_field_first_rtol", tm["run_field"]).median
    what = f"accuracy {rtol_eq:g}" if fused else f"rtol {rtol_eq:.0e}"
    out = row(key, 2, f"field {solver} {cells}x{cells} {what} (level 2)", cells,
              float("nan") if fused else rtol_eq, error, tm["run_field"].median, first_s=first_s,
              integrate_s=tm["integrate"].median, nfev=int(res.info.get("solver_info", {}).get("steps", 0)),
              repeats=repeats, solver=solver, accuracy=rtol_eq if fused else float("nan"))
    out["first_rtol"] = first_rtol
    out["cold_extra_s"] = first_s - warm_first
    return out


def plot(rows, path, notes):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch
    from matplotlib.lines import Line2D

    scenes = [k for k, *_ in SCENES if any(r["scene"] == k for r in rows)]
    heights = [sum(r["scene"] == k for r in rows) for k in scenes]
    fig, axes = plt.subplots(len(scenes), 1, figsize=(13, 1.6 + 0.55 * sum(heights) + 1.0 * len(scenes)),
                             squeeze=False, gridspec_kw={"height_ratios": heights})
    colors = {0: "tab:green", 1: "tab:blue", 2: "tab:red", "fused": "tab:orange"}

    def color(r):
        return colors["fused"] if r["solver"] == "fused" else colors[r["level"]]
    lo = min(r["median_s"] for r in rows) / 3
    hi = max(max(r["median_s"], r["first_s"] if np.isfinite(r["first_s"]) else 0) for r in rows) * 3e3
    for ax, key in zip(axes[:, 0], scenes):
        rs = [r for r in rows if r["scene"] == key]
        base = rs[0]["median_s"]
        y = np.arange(len(rs))[::-1]
        ax.barh(y, [r["median_s"] for r in rs], color=[color(r) for r in rs], height=0.7)
        for yy, r in zip(y, rs):
            right = r["median_s"]
            text = f"{fmt_time(r['median_s'])}   x{r['median_s'] / base:,.0f}   E = {r['error']:.1e}"
            fused = r["solver"] == "fused"
            if np.isfinite(r["integrate_s"]):
                ax.barh(yy, r["integrate_s"], height=0.3, color="black", alpha=0.6)
                extra = r["median_s"] - r["integrate_s"]
                # a negative difference: the two medians differ by less than their noise
                text += (f"\n= {'setup (cached, no compile)' if fused else 'compile'} "
                         f"{fmt_time(extra) if extra > 0 else '~0'} + integration {fmt_time(r['integrate_s'])}")
            if np.isfinite(r["first_s"]):
                ax.plot(r["first_s"], yy, "kx", ms=9, mew=2)
                right = max(right, r["first_s"])
                text += f"; first run {fmt_time(r['first_s'])}"
                tol = r["accuracy"] if fused else r["rtol"]
                if np.isfinite(r["first_rtol"]) and r["first_rtol"] != tol:
                    text += f" (at {'accuracy' if fused else 'rtol'} {r['first_rtol']:g})"
            ax.text(right * 1.4, yy, text, va="center", fontsize=8.5)
        ax.set_xscale("log")
        ax.set_xlim(lo, hi)
        ax.set_ylim(-0.6, len(rs) - 0.4)
        ax.set_yticks(y)
        ax.set_yticklabels([r["label"] for r in rs], fontsize=9)
        ax.set_xlabel("wall time per call [s] (log scale), median of interleaved repeats")
        title = next(t for k, t, *_ in SCENES if k == key)
        ax.set_title(f"scene {key}: uniform_box, {title}: every level at max relative error E <= {TARGET:g} of "
                     f"the mean Theta_T over 40 frames\nreference: {notes[key]};  xN = time / time of the "
                     "first row", fontsize=9.5)
        ax.grid(True, axis="x", which="major", alpha=0.3)
    handles = [Patch(color=colors[0], label="level 0: closed form"), Patch(color=colors[1], label="level 1: ODE"),
               Patch(color=colors[2], label="level 2: field solver 'scipy', run_field (per run)"),
               Patch(color=colors["fused"], label="level 2: field solver 'fused' (default), run_field (per run)"),
               Patch(color="black", alpha=0.6,
                     label="level 2: integration alone (compiled rhs reused; fused: prebuilt PDE)"),
               Line2D([], [], color="k", marker="x", ls="none", ms=9, mew=2,
                      label="level 2: first run_field of the grid in the process")]
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=8.5, frameon=False)
    fig.tight_layout(rect=(0, 0.06 if len(scenes) > 1 else 0.1, 1, 1))
    save_figure(fig, path, bbox_inches="tight", pad_inches=0.15)
    plt.close(fig)


def fmt_time(s):
    return f"{s * 1e6:.0f} us" if s < 1e-3 else f"{s * 1e3:.1f} ms" if s < 1 else f"{s:.2f} s"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="scene A, scipy on 4^2, fused on 4^2 and 16^2, one repeat")
    ap.add_argument("--repeat", type=int, default=None, help="timed field repeats (default 3, quick 1)")
    ap.add_argument("--output", default="output/benchmarks")
    args = ap.parse_args(argv)
    repeats = args.repeat or (1 if args.quick else 3)
    grids = (4, 16) if args.quick else (4, 16, 64)
    scipy_grids = (4,) if args.quick else grids
    ladder = FIELD_RTOLS_QUICK if args.quick else FIELD_RTOLS
    scenes = SCENES[:1] if args.quick else SCENES
    rows, notes = [], {}
    for key, title, model_name, restitution in scenes:
        s, frames, phi, th0 = scene_setup(model_name, restitution)
        hrows, ref, notes[key] = homogeneous_levels(key, s, frames, phi, th0, repeats)
        print(f"scene {key} ({title}): reference {notes[key]}; cooled {th0 / ref[-1]:.0f}-fold at t_end = "
              f"{s.t_end:g} s")
        rows += hrows
        runs = [("scipy", n, ladder) for n in scipy_grids]
        runs += [("fused", n, FUSED_ACCURACIES) for n in grids if key == "A" or n <= FUSED_MAX_CELLS_B]
        for solver, n, tols in runs:
            r = field_level(key, model_name, restitution, n, ref, repeats, solver=solver, ladder=tols)
            rows.append(r)
            print(f"  {r['label']:44s} E = {r['error']:.2e}  run_field {r['median_s']:.3f} s  "
                  f"integration {r['integrate_s']:.4f} s  first {r['first_s']:.3f} s  nfev {r['nfev']}", flush=True)
    print(f"{'scene':5s} {'level':5s} {'what':44s} {'error':>9s} {'median':>10s} {'x first row':>12s}")
    for key in notes:
        rs = [r for r in rows if r["scene"] == key]
        for r in rs:
            print(f"{key:5s} {r['level']:<5d} {r['label']:44s} {r['error']:9.2e} {fmt_time(r['median_s']):>10s} "
                  f"{r['median_s'] / rs[0]['median_s']:12,.1f}")
        for r in rs:
            if r["level"] == 2:
                what, tol = ("setup (no compile)", "accuracy") if r["solver"] == "fused" else ("compile", "rtol")
                print(f"      {r['label']}: {what} per run_field {r['median_s'] - r['integrate_s']:.3f} s, "
                      f"integration {r['integrate_s']:.4f} s, cold first run {r['first_s']:.3f} s "
                      f"({tol} {r['first_rtol']:g}; {r['cold_extra_s']:+.3f} s over a warm run at that {tol})")
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    cmd = "python benchmarks/bench_levels.py" + (" --quick" if args.quick else "")
    comments = [cmd, f"every level at max relative error <= {TARGET:g} of the mean Theta_T over the 40 frames",
                "median_s: median wall time of the call; first_s: first run_field of the grid in the process "
                "(cold; at rtol first_rtol); cold_extra_s: first_s - warm run_field at first_rtol; integrate_s: "
                "field run with the compiled right-hand side reused (integration alone); compile per run = "
                "median_s - integrate_s",
                "solver 'fused' (the scenes' default field solver): accuracy instead of rtol (first_rtol holds "
                "the first accuracy); numba-cached, so median_s - integrate_s is building the scene's PDE"]
    comments += [f"scene {k}: reference {v}" for k, v in notes.items()]
    cols = {k: [r[k] for r in rows] for k in ("scene", "level", "cells", "rtol", "accuracy", "error", "median_s",
                                              "first_s", "integrate_s", "first_rtol", "cold_extra_s", "nfev",
                                              "repeats", "solver", "label")}
    cols["cells"] = [str(c) for c in cols["cells"]]
    cols["ratio_to_first_row"] = [r["median_s"] / next(q for q in rows if q["scene"] == r["scene"])["median_s"]
                                  for r in rows]
    write_csv(out / "levels.csv", cols, comments=comments)
    plot(rows, out / "levels.png", notes)
    for f in ("levels.csv", "levels.png"):
        print(f"wrote {out / f}")
    return {"rows": rows, "notes": notes}


if __name__ == "__main__":
    main()
