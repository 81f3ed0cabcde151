"""Stability map of the hydrodynamic level (issue 25, item 3): how a run of the hydro solver ends,
per diffusion treatment, step and grid, and whether any completes with a wrong answer.

    OMP_WAIT_POLICY=passive python benchmarks/bench_hydro_stability.py [--quick] [--threshold 0.05]
        [--output docs/performance]

Cases (x of the map): ``hot_slab`` (cases.scenes, 1D) at 64-2048 cells to
t_end = max(5 % of its default t_end, 40 acoustic limits of its initial state) (0.123 s at 1024
and 2048 cells; 0.145-1.16 s on the coarser grids, so that every grid takes at least 40 steps at
cfl 1); Sod's ``shock_tube`` (benchmarks/bench_hydro_work_precision.py, the elastic dilute gas of
tests/test_hydro.py) at 100-800 cells to 2 ms (26-207 acoustic limits of its initial state; its
later state's acoustic rate is 1.8 times the initial one, measured: the star states move at u* with
their own sound speed).

Steppers: the hydro solver with ``diffusion`` = "explicit", "sts", "auto". Runs (y of the map):

* fixed steps dt = cfl / amax, amax the acoustic rate of the initial state (HydroPDE.step_rates),
  cfl = 0.1-2.0 (FIXED_CFLS), ``solver_options={"adaptive": False, "dt": dt, "diffusion": ...}``;
* adaptive steps at cfl = 0.1-1.5 (ADAPTIVE_CFLS; accuracy and cfl_diff at their defaults),
  ``solver_options={"cfl": cfl, "diffusion": ...}``.

Every run goes through continuum.run.loop.FieldRun(eq, state, [0, t_end], solver="hydro",
solver_options=...).run(), so that the py-pde driver's checks apply: a fixed step above 0.9 times
the initial state's acoustic limit (and, with explicit diffusion, its diffusive limit) is
refused before the run, and so is an option out of range (cfl > 1: the solver's own ValueError).
Outcomes:

* "ok": completed, error at most ``--threshold`` (default 5 %; the map marks "i" the ok runs
  above 1 %: stable, but the step's error is larger than the grid's own there);
* "refused": continuum.errors.ParameterError (or the solver's ValueError) before the run;
* "rejected": continuum.errors.SolverFailure, a step that left the fluid range (non-positive
  density or temperature) and could not be shortened (a fixed step is never shortened);
* "stopped": any other SolverFailure (the adaptive step's collapse, packing);
* "WRONG": completed, but the error above the threshold (or non-finite): a silent wrong answer.

The threshold lies above the errors of the stable steps (measured: at most 1.0e-2, the shock
tube at 100 cells and adaptive cfl 1) and far below the O(1) error of an instability that would
complete (every unstable step measured here left the fluid range instead). The CSV also holds
tv_ratio, the total variation of phi over that of the reference: above 1 the run has spurious
oscillations, whatever its L1 error.

The error is the larger of the relative L1 norms of phi - phi_ref and Theta_T - Theta_T,ref at
t_end, the reference the same grid with explicit diffusion at cfl 0.05 and accuracy 0.00625 (an
eighth of the defaults), run directly with HydroSolver. The L1 norm, not the largest pointwise
difference: a shock that is a cell apart at two stable steps differs by O(1) in that cell.

Each refused fixed-step run is also run with the driver's check bypassed (``run.driver.check =
lambda *a: None``, as benchmarks/bench_stability.py does): its "bypassed" outcome (CSV column,
and the letter in the map's refused cells: o ok, r rejected, s stopped, W WRONG) says whether
the refusal kept a failure or a wrong answer from happening, or refused a step that works.

Written, atomically: docs/performance/hydro_stability.csv (one row per run: case, cells, stepper,
mode, cfl, dt_s, outcome, error, steps, rejected, wall_s, bypassed outcome and error, the
message) and hydro_stability.png (per stepper and mode a map of cfl against the grid, the
outcomes coloured). ``--quick``: hot_slab at 64 and 128 cells, the shock tube at 100, a few cfl,
written to output/benchmarks/.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
for _p in (HERE, ROOT, ROOT / "tests"):
    if str(_p) not in sys.path:
        sys.path.insert(0, str(_p))

import pde  # noqa: E402

from bench_hydro_work_precision import provenance, shock_tube  # noqa: E402
from cases.scenes import hot_slab  # noqa: E402
from continuum.errors import ParameterError, SolverFailure  # noqa: E402
from continuum.io.files import save_figure, write_csv  # noqa: E402
from continuum.run.loop import FieldRun  # noqa: E402
from continuum.steppers.hydro import HydroSolver  # noqa: E402

OUT = ROOT / "docs" / "performance"
DIFFUSION = ("explicit", "sts", "auto")
FIXED_CFLS = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2, 1.5, 2.0)
ADAPTIVE_CFLS = (0.1, 0.2, 0.4, 0.6, 0.8, 1.0, 1.25, 1.5)
SLAB_CELLS = (64, 128, 256, 512, 1024, 2048)
SOD_CELLS = (100, 200, 400, 800)
OUTCOMES = ("ok", "refused", "rejected", "stopped", "WRONG")
COLOURS = {"ok": "#4daf4a", "refused": "#bdbdbd", "rejected": "#ff7f00", "stopped": "#a65628", "WRONG": "#e41a1c",
           "crashed": "#000000"}
INACCURATE = 0.01  # "i" on an ok run above this error
LETTER = {"ok": "o", "rejected": "r", "stopped": "s", "WRONG": "W", "crashed": "X"}


def slab_case(n):
    sc = hot_slab(cells=n)
    eq, state = sc.field_pde()
    amax = eq.step_rates(state)[0]
    return eq, state, max(0.05 * sc.t_end, 40.0 / amax)


def sod_case(n):
    return shock_tube(n)


def error(eq, data, ref):
    """max over phi and Theta_T of sum |f - f_ref| / sum |f_ref| (nan if not finite)."""
    if not np.all(np.isfinite(data)):
        return math.nan
    a, b = eq.problem.primitive(data), eq.problem.primitive(ref)
    return float(max(np.sum(np.abs(a[i] - b[i])) / np.sum(np.abs(b[i])) for i in (0, 2)))


def field_run(eq, state, t_end, options, bypass=False):
    run = FieldRun(eq, state, [0.0, t_end], solver="hydro", solver_options=options, keep_snapshots=False)
    if bypass:
        run.driver.check = lambda *a: None
    res = run.run()
    info = res.info.get("solver_info", {})
    return res.final.data.copy(), int(info.get("steps", -1)), int(info.get("rejected", -1))


def total_variation(eq, data):
    return float(np.sum(np.abs(np.diff(eq.problem.primitive(data)[0], axis=0))))


def classify(go, eq, ref, threshold):
    """(outcome, error, steps, rejected, wall_s, message, tv_ratio) of one run ``go()``."""
    t0 = time.perf_counter()
    try:
        with np.errstate(all="ignore"):
            data, steps, rejected = go()
    except ParameterError as exc:
        return "refused", math.nan, 0, 0, time.perf_counter() - t0, f"ParameterError: {exc}", math.nan
    except SolverFailure as exc:
        kind = "rejected" if "non-positive" in str(exc) else "stopped"
        return kind, math.nan, -1, -1, time.perf_counter() - t0, f"SolverFailure: {exc}", math.nan
    except ValueError as exc:  # the solver's option check (cfl > 1), raised by the driver's check
        return "refused", math.nan, 0, 0, time.perf_counter() - t0, f"ValueError: {exc}", math.nan
    except Exception as exc:  # noqa: BLE001 (recorded, not hidden: must not happen)
        return "crashed", math.nan, -1, -1, time.perf_counter() - t0, f"{type(exc).__name__}: {exc}", math.nan
    wall = time.perf_counter() - t0
    err = error(eq, data, ref)
    outcome = "ok" if np.isfinite(err) and err <= threshold else "WRONG"
    tv = total_variation(eq, data) / total_variation(eq, ref) if np.isfinite(err) else math.nan
    return outcome, err, steps, rejected, wall, "", tv


def stability_case(name, n, build, threshold, fixed_cfls, adaptive_cfls, log):
    eq, state, t_end = build(n)
    amax, dmax, _ = eq.step_rates(state)
    t0 = time.perf_counter()
    ref_solver = HydroSolver(eq, diffusion="explicit", cfl=0.05, accuracy=0.05 / 8)
    ref = state.copy()
    ref_solver.make_stepper(ref)(ref, 0.0, t_end)
    log(f"== {name} {n}: t_end {t_end:.4g} s = {t_end * amax:.0f} acoustic limits; explicit diffusion limit / acoustic "
        f"{amax / dmax:.3g}; reference {ref_solver.info['steps']} steps in {time.perf_counter() - t0:.1f} s")
    rows = []
    for d in DIFFUSION:
        for mode, cfls in (("fixed", fixed_cfls), ("adaptive", adaptive_cfls)):
            for cfl in cfls:
                if mode == "fixed":
                    dt = cfl / amax
                    opts = {"adaptive": False, "dt": dt, "diffusion": d}
                else:
                    dt = math.nan
                    opts = {"cfl": cfl, "diffusion": d}
                out, err, steps, rej, wall, msg, tv = classify(lambda: field_run(eq, state, t_end, opts), eq, ref.data,
                                                           threshold)
                b_out, b_err, b_msg = "", math.nan, ""
                if out == "refused" and mode == "fixed":
                    b_out, b_err, _, _, _, b_msg, _ = classify(lambda: field_run(eq, state, t_end, opts, bypass=True),
                                                            eq, ref.data, threshold)
                row = {"case": name, "cells": n, "stepper": d, "mode": mode, "cfl": cfl, "dt_s": dt, "outcome": out,
                       "error": err, "tv_ratio": tv, "steps": steps, "rejected": rej, "wall_s": wall, "bypassed": b_out,
                       "bypassed_error": b_err, "t_end_s": t_end, "acoustic_over_diffusive_limit": amax / dmax,
                       "message": (msg or b_msg).replace(",", ";").replace("\n", " ")[:200]}
                rows.append(row)
                extra = f" (bypassed: {b_out} {b_err:.2e})" if b_out else ""
                log(f"  {d:8s} {mode:8s} cfl {cfl:4.2f}: {out:8s} error {err:9.2e} tv {tv:6.4f} steps {steps:6d} rejected "
                    f"{rej:4d} {wall:7.2f} s{extra}  {(msg or b_msg)[:90]}")
    return rows


def plot(path, rows, title):
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    cases = list(dict.fromkeys((r["case"], r["cells"]) for r in rows))
    labels = [f"{'slab' if c == 'hot_slab' else 'sod'} {n}" for c, n in cases]
    fig = Figure(figsize=(15, 8.5), layout="constrained")
    axes = fig.subplots(2, len(DIFFUSION), squeeze=False)
    for j, d in enumerate(DIFFUSION):
        for i, mode in enumerate(("fixed", "adaptive")):
            ax = axes[i][j]
            sel = [r for r in rows if r["stepper"] == d and r["mode"] == mode]
            cfls = sorted({r["cfl"] for r in sel})
            for r in sel:
                x, y = cases.index((r["case"], r["cells"])), cfls.index(r["cfl"])
                ax.add_patch(_rect(x, y, COLOURS.get(r["outcome"], "k")))
                if r["bypassed"]:
                    ax.text(x, y, LETTER.get(r["bypassed"], "?"), ha="center", va="center", fontsize=7,
                            color="#e41a1c" if r["bypassed"] == "WRONG" else "0.15")
                elif r["outcome"] == "WRONG":
                    ax.text(x, y, "W", ha="center", va="center", fontsize=8, color="w", fontweight="bold")
                elif r["outcome"] == "ok" and r["error"] > INACCURATE:
                    ax.text(x, y, "i", ha="center", va="center", fontsize=7, color="0.15")
            ax.set_xlim(-0.5, len(cases) - 0.5)
            ax.set_ylim(-0.5, len(cfls) - 0.5)
            ax.set_xticks(range(len(cases)), labels, rotation=45, ha="right", fontsize=7)
            ax.set_yticks(range(len(cfls)), [f"{c:g}" for c in cfls], fontsize=7)
            ax.set_ylabel("fixed dt x amax(initial state)" if mode == "fixed" else "cfl (adaptive)", fontsize=8)
            ax.set_title(f"diffusion={d!r}, {mode} steps", fontsize=9)
    handles = [Patch(color=COLOURS[o], label=o) for o in OUTCOMES]
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=8, frameon=False,
               title="letters in refused cells: the outcome with the driver's check bypassed (o ok, r rejected, "
                     "s stopped, W WRONG); i: ok, error above 1 %", title_fontsize=8)
    fig.suptitle(title, fontsize=9)
    save_figure(fig, path)


def _rect(x, y, colour):
    from matplotlib.patches import Rectangle

    return Rectangle((x - 0.45, y - 0.45), 0.9, 0.9, color=colour, lw=0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="hot_slab 64 and 128, the shock tube at 100, a few cfl")
    ap.add_argument("--threshold", type=float, default=0.05, help="largest error of an 'ok' run (default 0.05)")
    ap.add_argument("--output", default=None, help="folder of the CSV and PNG (default docs/performance, "
                    "quick: output/benchmarks)")
    args = ap.parse_args(argv)
    pde.config["backend.numba.multithreading"] = "never"
    out = Path(args.output) if args.output else (ROOT / "output" / "benchmarks" if args.quick else OUT)
    slab_cells, sod_cells = ((64, 128), (100,)) if args.quick else (SLAB_CELLS, SOD_CELLS)
    fixed = (0.4, 0.9, 1.0, 2.0) if args.quick else FIXED_CFLS
    adaptive = (0.4, 1.0, 1.5) if args.quick else ADAPTIVE_CFLS
    start = time.perf_counter()
    load = os.getloadavg()[0]
    code_state = provenance()  # at the start: the code this process imports
    print(f"bench_hydro_stability: {os.cpu_count()} CPUs, load {load:.2f}; threshold {args.threshold:g}", flush=True)
    rows = []
    for name, cells, build in (("hot_slab", slab_cells, slab_case), ("shock_tube", sod_cells, sod_case)):
        for n in cells:
            rows += stability_case(name, n, build, args.threshold, fixed, adaptive, lambda s: print(s, flush=True))
    print("\nlargest cfl with every grid ok (fixed: dt x amax of the initial state):")
    for name in ("hot_slab", "shock_tube"):
        for d in DIFFUSION:
            for mode in ("fixed", "adaptive"):
                sel = [r for r in rows if r["case"] == name and r["stepper"] == d and r["mode"] == mode]
                per = {}
                for r in sel:
                    per.setdefault(r["cells"], []).append(r)
                best = {n: max([r["cfl"] for r in rs if r["outcome"] == "ok"], default=0.0) for n, rs in per.items()}
                print(f"  {name:10s} {d:8s} {mode:8s} " + "  ".join(f"{n}: {b:g}" for n, b in best.items()))
    wrong = [r for r in rows if r["outcome"] == "WRONG"]
    print(f"\nWRONG (completed above the threshold): {len(wrong)}")
    for r in wrong:
        print(f"  {r['case']} {r['cells']} {r['stepper']} {r['mode']} cfl {r['cfl']:g}: error {r['error']:.3g}")
    cmd = "OMP_WAIT_POLICY=passive python benchmarks/bench_hydro_stability.py " + " ".join(
        sys.argv[1:] if argv is None else argv)
    comments = [cmd.strip(), f"{os.cpu_count()} CPUs, load {load:.2f} at the start, {os.getloadavg()[0]:.2f} at the "
                f"end; total {time.perf_counter() - start:.0f} s",
                f"error: max over phi and Theta_T of L1(f - f_ref)/L1(f_ref) at t_end, ref: the same grid, explicit "
                f"diffusion, cfl 0.05, accuracy 0.00625; ok: error <= {args.threshold:g}",
                "fixed: dt = cfl / amax(initial state); bypassed: the outcome of a refused fixed step with the "
                "driver's check bypassed", code_state]
    out.mkdir(parents=True, exist_ok=True)
    cols = list(rows[0])
    write_csv(out / "hydro_stability.csv", {c: [r[c] for r in rows] for c in cols}, comments=comments)
    plot(out / "hydro_stability.png", rows, f"Hydrodynamic level: how a run ends ({cmd.split('python ')[-1].strip()}; "
         f"ok: L1 error <= {args.threshold:g} against cfl 0.05 on the same grid; load {load:.1f})")
    print(f"wrote {out / 'hydro_stability.csv'} and hydro_stability.png [{time.perf_counter() - start:.0f} s]")
    return rows


if __name__ == "__main__":
    main()
