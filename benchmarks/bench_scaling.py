"""Scaling of the field solver: wall time against cells (1D/2D/3D) and against decades of cooling.

    OMP_WAIT_POLICY=passive python benchmarks/bench_scaling.py [--quick] [--output output/benchmarks]

1. Cells: the fused solver with a fixed dt (0.5 x its conduction limit) on uniform-coefficient
   periodic grids with a smooth temperature bump: 1D (steel spheres, 2^10..2^20 cells), 2D (the
   hot spot, 32^2..1024^2), 3D (steel spheres, 16^3..128^3). Time per step = (T(2N) - T(N)) / N,
   fastest of interleaved repeats (benchmarks/_bench.measure), per cell and step; fitted
   cost = A cells^a on each dimension (cells >= 16384, where the grid no longer fits in L1/L2).
2. Decades: the hot spot on 64^2 run until the mean temperature has fallen 10^d-fold,
   d = 1..6 (Haff's law fits the measured 100- and 1000-fold times with t0 = 0.755 s:
   t_d = t0 (10^(d/2) - 1); the decades reached are measured, not assumed). Fused adaptive
   (default cfl 0.9, accuracy 0.05), fused with a fixed dt (0.9 x its initial limit), scipy
   DOP853 (rtol 1e-6) and BDF with the sparse Jacobian pattern (rtol 1e-4). Fitted:
   cost = c0 + c1 d (adaptive steps grow like 1/sqrt(Theta) ~ t, so steps ~ log t ~ d)
   and cost ~ 10^(s d) (a fixed step: steps ~ t ~ 10^(d/2), s = 1/2); both printed with R^2.
Wall times exclude compilation (a warm-up call first; the fused kernel is cached on disk).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402
import pde  # noqa: E402

from benchmarks._bench import measure  # noqa: E402
from benchmarks.bench_work_precision_field import build, euler_limit, prepare  # noqa: E402
from cases._common import DEFAULT_PHI  # noqa: E402
from cases.scenes import hot_spot, make_model, steel_spheres  # noqa: E402
from closures.walls import PeriodicBoundary  # noqa: E402
from continuum.steppers.fused import FusedSolver  # noqa: E402
from continuum.io.files import save_figure, write_csv  # noqa: E402
from continuum.scene import Scene  # noqa: E402

T0_HAFF = 0.755  # s, from the 100-fold (6.78 s) and 1000-fold (23.2 s) times of the hot spot


def grid_scene(dim, n):
    if dim == 2:
        return hot_spot(cells=n, level="conduction")
    L = 0.1

    def bump(*x):
        r2 = sum((xi - L / 2) ** 2 for xi in x)
        return 2.5e-4 * (1 + 9 * np.exp(-r2 / (2 * 0.01 ** 2)))

    return Scene(name=f"bump_{dim}d", description="scaling bump", model=make_model(steel_spheres()),
                 box=[(0.0, L)] * dim, cells=[n] * dim, walls=PeriodicBoundary(), phi=DEFAULT_PHI,
                 theta_t0=bump, t_end=1.0, level="conduction")


def per_step(dim, n, repeats, target_s):
    eq, state = grid_scene(dim, n).field_pde()
    grid = eq.grid
    dt = 0.5 * euler_limit(eq, state, sink=False)
    solver = FusedSolver(eq, adaptive=False)
    s = state.copy()
    stepper = solver.make_stepper(s, dt)
    stepper(s, 0.0, 2 * dt * (1 + 1e-9))  # warm-up (cached compile)

    def make(m):
        def f():
            w = state.copy()
            return stepper(w, 0.0, m * dt * (1 + 1e-9))
        return f

    import time
    t0 = time.perf_counter()
    make(4)()
    one = (time.perf_counter() - t0) / 4
    m = max(4, int(target_s / max(one, 1e-7)))
    t = measure({"n": make(m), "2n": make(2 * m)}, repeats=repeats)
    # min, not median: on a shared machine the fastest repeat is the least disturbed one
    return max((t["2n"].min - t["n"].min) / m, 1e-12), m


def fit_power(x, y):
    a, logA = np.polyfit(np.log(x), np.log(y), 1)
    return a, math.exp(logA)


def r2(y, yhat):
    y, yhat = np.asarray(y), np.asarray(yhat)
    return 1 - np.sum((y - yhat) ** 2) / np.sum((y - y.mean()) ** 2)


def decades_runs(cells, max_dec, repeat, with_scipy=True):
    """``with_scipy=False`` (quick): the fused solver only (scipy compiles py-pde's rate for seconds)."""
    grid, eq, state = build(cells)
    m0 = state.data.mean()
    dt_fix = 0.9 * euler_limit(eq, state, sink=False)
    cands = {"fused adaptive": ("fused", {}, None), "fused fixed dt": ("fused", {"adaptive": False}, dt_fix)}
    if with_scipy:
        cands.update({"scipy DOP853 rtol1e-6": ("scipy", {"method": "DOP853", "rtol": 1e-6}, None),
                      "scipy BDF sparse J rtol1e-4": ("scipy", {"method": "BDF", "rtol": 1e-4, "sparse_jac": True},
                                                      None)})
    rows = []
    for label, (name, opts, dt) in cands.items():
        run = prepare(eq, state, name, opts, dt)
        for d in range(1, max_dec + 1):
            if label.startswith("scipy BDF") and d > max_dec - 1:
                continue
            t_end = T0_HAFF * (10 ** (d / 2) - 1)
            walls = []
            for _ in range(repeat):
                out = run(t_end)
                walls.append(out["wall_s"])
            reached = math.log10(m0 / out["data"].mean())
            rows.append({"method": label, "decades_target": d, "decades": reached, "t_end_s": t_end,
                         "wall_s": float(np.median(walls)), "steps": out["steps"]})
            print(f"  {label:28s} {reached:4.2f} decades (t {t_end:7.1f} s): {rows[-1]['wall_s']:8.3f} s, "
                  f"steps/nfev {out['steps']}", flush=True)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="small grids, 2 repeats of ~20 ms runs; 3 decades on 32^2 by the fused solver only, "
                         "1 repeat (~5 s)")
    ap.add_argument("--output", default="output/benchmarks")
    args = ap.parse_args(argv)
    pde.config["backend.numba.multithreading"] = "never"
    quick = args.quick
    repeats = 2 if quick else 5
    sizes = {1: [2 ** k for k in ((10, 14, 17) if quick else (10, 12, 14, 16, 18, 20))],
             2: [32, 128] if quick else [32, 64, 128, 256, 512, 1024],
             3: [16, 32] if quick else [16, 24, 32, 48, 64, 96, 128]}
    print(f"bench_scaling: {os.cpu_count()} CPUs, load {os.getloadavg()[0]:.2f}")
    rows = {"dim": [], "cells": [], "s_per_step": [], "ns_per_cell_step": [], "steps_timed": []}
    for dim, ns in sizes.items():
        for n in ns:
            t, m = per_step(dim, n, repeats, 0.02 if quick else 0.15)
            cells = n ** dim
            for k, v in zip(rows, (dim, cells, t, 1e9 * t / cells, m)):
                rows[k].append(v)
            print(f"  {dim}D {cells:9d} cells: {1e6 * t:10.2f} us/step, {1e9 * t / cells:6.2f} ns/cell/step", flush=True)
    fits = {}
    for dim in sizes:
        sel = [(c, t) for d, c, t in zip(rows["dim"], rows["cells"], rows["s_per_step"]) if d == dim]
        big = [(c, t) for c, t in sel if c >= 16384] or sel
        if len(big) < 2:
            big = sel
        a, A = fit_power([c for c, _ in big], [t for _, t in big])
        fits[dim] = (a, A)
        print(f"fit {dim}D: time per step = {A:.3g} s x cells^{a:.3f}")
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    cmd = "OMP_WAIT_POLICY=passive python benchmarks/bench_scaling.py " + " ".join(argv or sys.argv[1:])
    write_csv(out / "scaling_cells.csv", rows,
              comments=[cmd] + [f"fit {d}D: s_per_step = {A:.4g} * cells^{a:.4f}" for d, (a, A) in fits.items()])
    print("decades of cooling (hot spot 64^2):" if not quick else "decades of cooling (hot spot 32^2):")
    drows = decades_runs(32 if quick else 64, 3 if quick else 6, 1 if quick else 3, with_scipy=not quick)
    dfits = {}
    for method in dict.fromkeys(r["method"] for r in drows):
        sel = [r for r in drows if r["method"] == method]
        d = np.array([r["decades"] for r in sel])
        w = np.array([r["wall_s"] for r in sel])
        c1, c0 = np.polyfit(d, w, 1)
        s, logk = np.polyfit(d, np.log10(w), 1)
        dfits[method] = {"c0": c0, "c1": c1, "r2_lin": r2(w, c0 + c1 * d), "s": s, "k": 10 ** logk,
                         "r2_exp": r2(np.log10(w), logk + s * d)}
        f = dfits[method]
        print(f"fit {method:28s}: cost = {c0:.3g} + {c1:.3g} d (R^2 {f['r2_lin']:.3f});  cost ~ 10^({s:.3f} d) "
              f"(R^2 of log {f['r2_exp']:.3f})")
    write_csv(out / "scaling_decades.csv", {k: [r[k] for r in drows] for k in drows[0]},
              comments=[cmd] + [f"fit {m}: wall = {f['c0']:.4g} + {f['c1']:.4g} d (R2 {f['r2_lin']:.3f}); "
                                f"wall = {f['k']:.4g} * 10^({f['s']:.4f} d) (R2 log {f['r2_exp']:.3f})"
                                for m, f in dfits.items()])
    _plot(out / "scaling.png", rows, fits, drows, dfits)
    print(f"wrote {out}/scaling_cells.csv, scaling_decades.csv and scaling.png")


def _plot(path, rows, fits, drows, dfits):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 4.8), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    dims = np.array(rows["dim"])
    cells = np.array(rows["cells"], float)
    t = np.array(rows["s_per_step"])
    for dim, (a, A) in fits.items():
        sel = dims == dim
        ax1.loglog(cells[sel], t[sel], "o", color=f"C{dim}", label=f"{dim}D fused: {A:.2g} cells^{a:.2f} s/step")
        xs = np.geomspace(cells[sel].min(), cells[sel].max(), 20)
        ax1.loglog(xs, A * xs ** a, "-", color=f"C{dim}", lw=1)
    ax1.set_xlabel("cells")
    ax1.set_ylabel("wall time per step [s]")
    ax1.set_title("fused solver, fixed dt: time per step", fontsize=10)
    ax1.legend(fontsize=8)
    ax1.grid(True, which="both", alpha=0.25)
    for i, (method, f) in enumerate(dfits.items()):
        sel = [r for r in drows if r["method"] == method]
        d = np.array([r["decades"] for r in sel])
        w = np.array([r["wall_s"] for r in sel])
        use_exp = f["r2_exp"] > f["r2_lin"] and f["s"] > 0.25
        lab = (f"{method}: ~10^({f['s']:.2f} d)" if use_exp else f"{method}: {f['c0']:.2g} + {f['c1']:.2g} d")
        ax2.semilogy(d, w, "o", color=f"C{i}", label=lab)
        xs = np.linspace(d.min(), d.max(), 30)
        ax2.semilogy(xs, f["k"] * 10 ** (f["s"] * xs) if use_exp else np.maximum(f["c0"] + f["c1"] * xs, 1e-6),
                     "-", color=f"C{i}", lw=1)
    ax2.set_xlabel("decades of cooling of the mean temperature")
    ax2.set_ylabel("wall time [s] (compilation excluded)")
    ax2.set_title("hot spot: cost against decades simulated", fontsize=10)
    ax2.legend(fontsize=8)
    ax2.grid(True, which="both", alpha=0.25)
    save_figure(fig, path)


if __name__ == "__main__":
    main()
