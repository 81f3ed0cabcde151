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
           16^2 and 64^2 cells, rtol from 1e-5 ... 1e-10.
Field solver compile time: ``run_field`` builds a new PDE each call and numba compiles
its right-hand side inside the run, so every call pays a compilation. Three times are
reported per grid: the first ``run_field`` of that grid in the process (cold: py-pde's
operators and numba's type caches are compiled too), the median of later ``run_field``
calls (what a user pays per run in a warm process), and the median of runs that reuse
one compiled right-hand side (the integration alone; a ScipySolver subclass that compiles
once per equation object). compile = run_field median - integration; cold extra = first
- run_field median.
Times are medians of interleaved repeats (benchmarks/_bench.py) of the whole call.

Writes levels.csv and levels.png under --output. --quick: scene A, 4^2 and 16^2 cells,
fewer repeats (< 60 s).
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
from continuum.fieldrun import FieldRun  # noqa: E402
from continuum.homogeneous import cool  # noqa: E402
from continuum.output import save_figure, write_csv  # noqa: E402

TARGET = 1e-6
ODE_RTOLS = tuple(10.0 ** -k for k in range(3, 13))
FIELD_RTOLS = tuple(10.0 ** -k for k in range(5, 11))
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
    s = uniform_box(model=model_name, restitution=restitution, cells=cells)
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
                        tm["closed"].median, nfev=0))
    r = tm["ode_equal"]
    rows.append(row(key, 1, f"ODE DOP853 rtol {rtol_eq:.0e} (level 1)", "", rtol_eq,
                    rel_error(r.result.theta_t, ref), r.median, nfev=r.result.info["nfev"]))
    r = tm["ode_default"]
    rows.append(row(key, 1, "ODE at cool() defaults rtol 1e-11", "", 1e-11, rel_error(r.result.theta_t, ref),
                    r.median, nfev=r.result.info["nfev"]))
    r = tm["auto_scene"]
    rows.append(row(key, 0 if b is not None else 1, f"scene.run_homogeneous() -> {r.result.level}", "",
                    0.0 if b is not None else 1e-11, rel_error(r.result.theta_t, ref), r.median,
                    nfev=r.result.info.get("nfev", 0)))
    return rows, ref, ref_note


def row(scene, level, label, cells, rtol, error, median_s, *, nfev=0, first_s=float("nan"),
        integrate_s=float("nan"), repeats=0):
    return {"scene": scene, "level": level, "label": label, "cells": cells, "rtol": rtol, "error": error,
            "median_s": median_s, "first_s": first_s, "integrate_s": integrate_s, "nfev": nfev,
            "repeats": repeats, "first_rtol": float("nan"), "cold_extra_s": float("nan")}


def field_level(key, model_name, restitution, cells, ref, repeats):
    s, frames, _, th0 = scene_setup(model_name, restitution, cells)

    def run_field(rtol):
        def f():
            s.solver, s.solver_options = "scipy", {"rtol": rtol}
            return s.run_field()[0]
        return f

    grid, eq, state = s.build()

    def integrate(rtol):
        opts = {"rtol": rtol, "atol": 1e-6 * rtol * th0}  # what FieldRun sets for "scipy"
        return lambda: FieldRun(eq, state, frames, solver=_CompiledOnceScipy, solver_options=opts).run()

    # cold run first (before anything else compiles this grid), at the ladder's loosest tolerance
    first_rtol = FIELD_RTOLS[0]
    first_s, _ = time_call(run_field(first_rtol))
    rtol_eq, err = None, None
    for r in FIELD_RTOLS:  # loosest tolerance at the target, found with the compiled-once solver
        err = rel_error(integrate(r)().stats["theta_t_mean_m2_s2"], ref)
        if err <= TARGET:
            rtol_eq = r
            break
    if rtol_eq is None:
        raise RuntimeError(f"field solver did not reach {TARGET:g} on {cells}^2 cells (error {err:.2e})")
    funcs = {"run_field": run_field(rtol_eq), "integrate": integrate(rtol_eq)}
    if rtol_eq != first_rtol:  # the warm time at the cold run's tolerance, for the cold extra
        funcs["run_field_first_rtol"] = run_field(first_rtol)
    tm = measure(funcs, repeats=repeats, warmup=0)
    res = tm["run_field"].result
    error = rel_error(res.stats["theta_t_mean_m2_s2"], ref)
    err_int = rel_error(tm["integrate"].result.stats["theta_t_mean_m2_s2"], ref)
    if not np.isclose(error, err_int, rtol=1e-6, atol=1e-15):
        raise RuntimeError(f"compiled-once solver differs from run_field: {err_int:.3e} vs {error:.3e}")
    warm_first = tm.get("run_field_first_rtol", tm["run_field"]).median
    out = row(key, 2, f"field {cells}x{cells} rtol {rtol_eq:.0e} (level 2)", cells, rtol_eq, error,
              tm["run_field"].median, first_s=first_s, integrate_s=tm["integrate"].median,
              nfev=int(res.info.get("solver_info", {}).get("steps", 0)), repeats=repeats)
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
    colors = {0: "tab:green", 1: "tab:blue", 2: "tab:red"}
    lo = min(r["median_s"] for r in rows) / 3
    hi = max(max(r["median_s"], r["first_s"] if np.isfinite(r["first_s"]) else 0) for r in rows) * 3e3
    for ax, key in zip(axes[:, 0], scenes):
        rs = [r for r in rows if r["scene"] == key]
        base = rs[0]["median_s"]
        y = np.arange(len(rs))[::-1]
        ax.barh(y, [r["median_s"] for r in rs], color=[colors[r["level"]] for r in rs], height=0.7)
        for yy, r in zip(y, rs):
            right = r["median_s"]
            text = f"{fmt_time(r['median_s'])}   x{r['median_s'] / base:,.0f}   E = {r['error']:.1e}"
            if np.isfinite(r["integrate_s"]):
                ax.barh(yy, r["integrate_s"], height=0.3, color="black", alpha=0.6)
                text += (f"\n= compile {fmt_time(r['median_s'] - r['integrate_s'])} + integration "
                         f"{fmt_time(r['integrate_s'])}")
            if np.isfinite(r["first_s"]):
                ax.plot(r["first_s"], yy, "kx", ms=9, mew=2)
                right = max(right, r["first_s"])
                text += f"; first run {fmt_time(r['first_s'])}"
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
               Patch(color=colors[2], label="level 2: field solver, run_field (per run)"),
               Patch(color="black", alpha=0.6, label="level 2: integration alone (compiled rhs reused)"),
               Line2D([], [], color="k", marker="x", ls="none", ms=9, mew=2,
                      label="level 2: first run_field of the grid in the process")]
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=8.5, frameon=False)
    fig.tight_layout(rect=(0, 0.06 if len(scenes) > 1 else 0.1, 1, 1))
    save_figure(fig, path)
    plt.close(fig)


def fmt_time(s):
    return f"{s * 1e6:.0f} us" if s < 1e-3 else f"{s * 1e3:.1f} ms" if s < 1 else f"{s:.2f} s"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="scene A, 4^2 and 16^2 cells, fewer repeats (< 60 s)")
    ap.add_argument("--repeat", type=int, default=None, help="timed field repeats (default 3, quick 1)")
    ap.add_argument("--output", default="output/benchmarks")
    args = ap.parse_args(argv)
    repeats = args.repeat or (1 if args.quick else 3)
    grids = (4, 16) if args.quick else (4, 16, 64)
    scenes = SCENES[:1] if args.quick else SCENES
    rows, notes = [], {}
    for key, title, model_name, restitution in scenes:
        s, frames, phi, th0 = scene_setup(model_name, restitution)
        hrows, ref, notes[key] = homogeneous_levels(key, s, frames, phi, th0, repeats)
        print(f"scene {key} ({title}): reference {notes[key]}; cooled {th0 / ref[-1]:.0f}-fold at t_end = "
              f"{s.t_end:g} s")
        rows += hrows
        for n in grids:
            r = field_level(key, model_name, restitution, n, ref, repeats)
            rows.append(r)
            print(f"  {r['label']:40s} E = {r['error']:.2e}  run_field {r['median_s']:.3f} s  "
                  f"integration {r['integrate_s']:.4f} s  first {r['first_s']:.3f} s  nfev {r['nfev']}")
    print(f"{'scene':5s} {'level':5s} {'what':44s} {'error':>9s} {'median':>10s} {'x first row':>12s}")
    for key in notes:
        rs = [r for r in rows if r["scene"] == key]
        for r in rs:
            print(f"{key:5s} {r['level']:<5d} {r['label']:44s} {r['error']:9.2e} {fmt_time(r['median_s']):>10s} "
                  f"{r['median_s'] / rs[0]['median_s']:12,.1f}")
        for r in rs:
            if r["level"] == 2:
                print(f"      {r['label']}: compile per run_field {r['median_s'] - r['integrate_s']:.3f} s, "
                      f"integration {r['integrate_s']:.4f} s, cold first run {r['first_s']:.3f} s "
                      f"(rtol {r['first_rtol']:g}; {r['cold_extra_s']:+.3f} s over a warm run at that rtol)")
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    cmd = "python benchmarks/bench_levels.py" + (" --quick" if args.quick else "")
    comments = [cmd, f"every level at max relative error <= {TARGET:g} of the mean Theta_T over the 40 frames",
                "median_s: median wall time of the call; first_s: first run_field of the grid in the process "
                "(cold; at rtol first_rtol); cold_extra_s: first_s - warm run_field at first_rtol; integrate_s: "
                "field run with the compiled right-hand side reused (integration alone); compile per run = "
                "median_s - integrate_s"]
    comments += [f"scene {k}: reference {v}" for k, v in notes.items()]
    cols = {k: [r[k] for r in rows] for k in ("scene", "level", "cells", "rtol", "error", "median_s", "first_s",
                                              "integrate_s", "first_rtol", "cold_extra_s", "nfev", "repeats",
                                              "label")}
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
