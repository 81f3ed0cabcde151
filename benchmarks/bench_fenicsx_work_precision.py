"""Work-precision at the stiff end: the FEniCSx implicit steppers against the explicit field solvers.

    OMP_WAIT_POLICY=passive python benchmarks/bench_fenicsx_work_precision.py [--sizes 32,64]
        [--t-ends 1] [--output docs/performance] [--quick] [--light] [--ranks] [--rank-cells 64] [--iterative]

Problem: the hot spot of benchmarks/bench_work_precision_field.py (``cases.scenes.hot_spot``, Model I,
constant e, 2D steel monolayer, box 0.1 m) with ADIABATIC walls instead of periodic ones (FEniCSx
has no periodic walls), on n^2 cells (finite volumes) or n^2 squares cut into P1 triangles
((n+1)^2 nodes), from t = 0 to each of ``--t-ends`` [s] (6.78 s: the mean has cooled about 100x;
the cooling of each run is printed).

Each family is measured against a tight reference OF ITS OWN spatial discretisation, so the errors
are the time integration's (the columns ``space_diff_*`` give the FEM-FV difference of the two
references at the cell centres, the spatial discretisation's scale):
* finite volumes (``fused``, ``rkl2``: continuum.steppers.fused, continuum.steppers.rkl2, through the shared driver
  bench_work_precision_field.prepare/timed/errors; reference: its ``reference``, DOP853 rtol 1e-10);
* FEniCSx (continuum.backends.fenicsx: backward Euler and BDF2 with fixed steps, BDF2 adaptive at
  accuracies 1e-2..1e-4, Newton + MUMPS LU, or GMRES + GAMG with ``--iterative``); reference: BDF2
  adaptive at accuracy 1e-6 (``--ref-accuracy``).
Errors (as bench_work_precision_field.errors): err_mean = |<Theta> - <Theta>_ref| / <Theta>_ref,
err_l2 = ||Theta - Theta_ref||_2 / ||Theta_ref||_2 over the cells (FV) or nodes (FEM).
Wall time excludes compilation: the FV solvers are warmed up by the shared driver; the FEniCSx
forms are JIT-compiled when the solver is built, before the timed ``advance`` (FFCx caches them).

``--light`` (large meshes): fused acc 0.01, rkl2 acc 1e-3/1e-4, FEniCSx BDF2 adaptive 1e-3 and 40
fixed steps, against a FEniCSx reference of ``--ref-steps`` (640) fixed BDF2 steps (checked against
half as many); written to fenicsx_work_precision_light.csv.

``--ranks``: the same FEniCSx BDF2 run (accuracy 1e-4, ``--rank-cells``) serially and under the
wheel's ``mpirun -n 2`` (the venv's MPICH), wall time of ``advance`` on rank 0, in the same run of
this script (the machine's load is in the comment line of the CSV).

Writes fenicsx_work_precision.csv (and fenicsx_ranks.csv) under ``--output``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

import numpy as np  # noqa: E402

from bench_work_precision_field import T_100, build, errors, prepare, reference, timed  # noqa: E402


def scene(cells):
    """The shared hot spot on cells^2 with adiabatic walls (the work-precision problem, non-periodic)."""
    from cases.scenes import hot_spot
    from closures.walls import AdiabaticWall

    sc = hot_spot(cells=cells, level="conduction")
    sc.walls = AdiabaticWall()
    sc.validate()
    return sc


def fenicsx_solver(sc, problem, scheme="bdf2", accuracy=None, iterative=False):
    from continuum.backends import fenicsx as fx

    opts = ({"ksp_type": "gmres", "pc_type": "gamg", "ksp_rtol": 1e-10, "ksp_atol": 0.0} if iterative else None)
    return fx.FenicsxConduction(problem.model, fx.box_domain(sc.box, sc.cells, sc.walls), sc.phi, sc.theta_t0,
                                conductivity=problem.conductivity, scheme=scheme, accuracy=accuracy,
                                petsc_options=opts)


def fenicsx_run(sc, problem, t_end, scheme, accuracy=None, dt=None, iterative=False):
    """(Theta at the nodes, mean Theta (the statistics' mass-weighted mean), wall time of advance, info)."""
    s = fenicsx_solver(sc, problem, scheme, accuracy, iterative)
    t0 = time.perf_counter()
    s.advance(t_end, dt)
    wall = time.perf_counter() - t0
    return s.theta.copy(), s.statistics()[0], wall, {"steps": s.steps, "rejected": s.rejected + s.rejected_error,
                                                     "newton": s.newton_iterations, "solver": s}


def fem_errors(theta, mean, ref_theta, ref_mean):
    return abs(mean - ref_mean) / ref_mean, float(np.linalg.norm(theta - ref_theta) / np.linalg.norm(ref_theta))


def run_size(n, t_end, args, log=print):
    sc = scene(n)
    problem = sc.build()
    rows = []
    base = {"cells": n * n, "t_end_s": t_end}
    # -- finite volumes ----------------------------------------------------------------------------
    grid, eq, state = build(n, scene=sc)
    t0 = time.perf_counter()
    ref, (ref_em, ref_el) = reference(eq, state, t_end)
    log(f"== {n}^2, t_end {t_end:g} s: FV reference DOP853 rtol 1e-10 in {time.perf_counter() - t0:.0f} s "
        f"(rtol 1e-9 differs by {ref_em:.1e} mean, {ref_el:.1e} L2); mean cooled "
        f"{state.data.mean() / ref['data'].mean():.1f}-fold")
    fv = [("fused", f"fused cfl0.9 acc{a:g}", {"cfl": 0.9, "accuracy": a}) for a in args.fused_acc]
    fv += [("rkl2", f"rkl2 acc{a:g}", {"accuracy": a}) for a in args.rkl2_acc]
    for name, label, opts in fv:
        out = timed(prepare(eq, state, name, opts), t_end, args.repeat)
        em, el = errors(out["data"], ref["data"])
        rows.append({**base, "family": name, "label": label, "wall_s": out["wall_s"], "steps": out["steps"],
                     "err_mean": em, "err_l2": el, "ref_err_mean": ref_em, "ref_err_l2": ref_el})
        log(f"  {label:34s} {out['wall_s']:9.3f} s  steps {out['steps']:7d}  mean {em:.1e}  L2 {el:.1e}")
    # -- FEniCSx -------------------------------------------------------------------------------------
    t0 = time.perf_counter()
    if args.ref_steps:  # --light: fixed-step BDF2 references (its error falls 4x per halving)
        fref, fref_mean, _, info = fenicsx_run(sc, problem, t_end, "bdf2", dt=t_end / args.ref_steps)
        chk, chk_mean, _, _ = fenicsx_run(sc, problem, t_end, "bdf2", dt=2 * t_end / args.ref_steps)
    else:
        fref, fref_mean, _, info = fenicsx_run(sc, problem, t_end, "bdf2", accuracy=args.ref_accuracy)
        chk, chk_mean, _, _ = fenicsx_run(sc, problem, t_end, "bdf2", accuracy=10 * args.ref_accuracy)
    c_em, c_el = fem_errors(chk, chk_mean, fref, fref_mean)
    # spatial scale: the FEM reference at the cell centres against the FV reference
    centres = problem.grid.cell_coords.reshape(-1, 2)
    at_centres = info["solver"].evaluate(centres).reshape(problem.grid.shape)
    s_em, s_el = errors(at_centres, ref["data"])
    log(f"  FEniCSx reference BDF2 " + (f"{args.ref_steps} fixed steps" if args.ref_steps else
                                        f"accuracy {args.ref_accuracy:g}") + f": {info['steps']} steps, "
        f"{time.perf_counter() - t0:.0f} s (with the looser check: half the steps or 10x the accuracy), which differs "
        f"by {c_em:.1e} mean, {c_el:.1e} L2; FEM - FV at the cell centres: {s_em:.1e} mean, {s_el:.1e} L2")
    configs = [("fenicsx bdf2 adaptive", f"fenicsx bdf2 acc{a:g}", "bdf2", a, None, False) for a in args.fx_acc]
    if args.iterative:
        configs += [("fenicsx bdf2 adaptive gamg", f"fenicsx bdf2 acc{a:g} gmres+gamg", "bdf2", a, None, True)
                    for a in args.fx_acc[:2]]
    configs += [("fenicsx bdf2 fixed", f"fenicsx bdf2 {k} steps", "bdf2", None, t_end / k, False) for k in args.fx_steps]
    configs += [("fenicsx be fixed", f"fenicsx be {k} steps", "bdf1", None, t_end / k, False) for k in args.fx_steps]
    for family, label, scheme, acc, dt, it in configs:
        th, mean, wall, inf = fenicsx_run(sc, problem, t_end, scheme, acc, dt, it)
        em, el = fem_errors(th, mean, fref, fref_mean)
        rows.append({**base, "family": family, "label": label, "wall_s": wall, "steps": inf["steps"],
                     "err_mean": em, "err_l2": el, "ref_err_mean": c_em, "ref_err_l2": c_el})
        log(f"  {label:34s} {wall:9.3f} s  steps {inf['steps']:7d}  mean {em:.1e}  L2 {el:.1e}  "
            f"(Newton {inf['newton']}, rejected {inf['rejected']})")
    for r in rows:
        r["space_diff_mean"], r["space_diff_l2"] = s_em, s_el
    return rows


def crossover(rows, log=print):
    """For each size and tolerance: the fastest explicit and implicit configuration with both errors <= tol."""
    out = []
    for n2, t_end in sorted({(r["cells"], r["t_end_s"]) for r in rows}):
        for tol in (1e-2, 1e-3, 1e-4):
            sel = [r for r in rows if r["cells"] == n2 and r["t_end_s"] == t_end and max(r["err_mean"], r["err_l2"]) <= tol]
            ex = min((r for r in sel if not r["family"].startswith("fenicsx")), key=lambda r: r["wall_s"], default=None)
            im = min((r for r in sel if r["family"].startswith("fenicsx")), key=lambda r: r["wall_s"], default=None)
            ratio = im["wall_s"] / ex["wall_s"] if ex and im else float("nan")
            log(f"  {int(round(n2 ** 0.5)):4d}^2 t {t_end:g} s tol {tol:g}: explicit "
                + (f"{ex['label']} {ex['wall_s']:.3g} s" if ex else "none") + "; implicit "
                + (f"{im['label']} {im['wall_s']:.3g} s" if im else "none") + f"; implicit/explicit {ratio:.3g}")
            out.append((n2, t_end, tol, ratio))
    return out


_RANK_RUN = """
import json, sys, time
sys.path.insert(0, {root!r}); sys.path.insert(0, {bench!r})
from mpi4py import MPI
from bench_fenicsx_work_precision import scene, fenicsx_solver
sc = scene({cells}); problem = sc.build()
s = fenicsx_solver(sc, problem, "bdf2", accuracy=1e-4)
s.advance(0.01)  # warm-up (first-call costs) before the timed interval
MPI.COMM_WORLD.Barrier(); t0 = time.perf_counter()
s.advance({t_end})
MPI.COMM_WORLD.Barrier(); wall = time.perf_counter() - t0
st = s.statistics()
if MPI.COMM_WORLD.rank == 0:
    print("RANKS", json.dumps({{"wall_s": wall, "steps": s.steps, "mean": st[0], "energy": st[4]}}))
"""


def ranks(cells, t_end, log=print):
    code = _RANK_RUN.format(root=str(ROOT), bench=str(ROOT / "benchmarks"), cells=cells, t_end=t_end)
    launcher = Path(sys.executable).parent / "mpirun"
    out = {}
    for n, cmd in ((1, [sys.executable, "-c", code]), (2, [str(launcher), "-n", "2", sys.executable, "-c", code])):
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=3600, env={**os.environ, "OMP_NUM_THREADS": "1"})
        if res.returncode != 0:
            raise RuntimeError(res.stderr[-2000:])
        line = [ln for ln in res.stdout.splitlines() if ln.startswith("RANKS ")][0]
        out[n] = json.loads(line[6:])
        log(f"  {cells}^2 BDF2 acc 1e-4 to t = {t_end:g} s on {n} rank(s): {out[n]['wall_s']:.2f} s, {out[n]['steps']} steps, "
            f"mean {out[n]['mean']:.12e}")
    log(f"  speed-up 2 ranks / 1 rank: {out[1]['wall_s'] / out[2]['wall_s']:.2f}x; mean differs by "
        f"{abs(out[2]['mean'] / out[1]['mean'] - 1):.1e}")
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", default="32,64")
    ap.add_argument("--t-ends", default="1")
    ap.add_argument("--output", default="docs/performance")
    ap.add_argument("--quick", action="store_true", help="32^2, t = 1 s, a few configurations")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--ref-accuracy", type=float, default=1e-6)
    ap.add_argument("--iterative", action="store_true", help="also GMRES + GAMG instead of MUMPS LU")
    ap.add_argument("--ranks", action="store_true", help="2-rank PETSc scaling of one FEniCSx run")
    ap.add_argument("--light", action="store_true", help="fewer configurations and a fixed-step BDF2 reference "
                    "(--ref-steps, default 640) for large meshes")
    ap.add_argument("--ref-steps", type=int, default=0)
    ap.add_argument("--rank-cells", type=int, default=64)
    args = ap.parse_args(argv)
    import pde

    from continuum.io.files import write_csv

    pde.config["backend.numba.multithreading"] = "never"
    sizes = [32] if args.quick else [int(s) for s in args.sizes.split(",")]
    t_ends = [1.0] if args.quick else [float(t) for t in args.t_ends.split(",")]
    args.fused_acc = [0.01] if args.quick else [0.01, 0.001]
    args.rkl2_acc = [1e-3] if args.quick else [1e-3, 1e-4, 1e-5]
    args.fx_acc = [1e-3] if args.quick else [1e-2, 1e-3, 1e-4]
    args.fx_steps = [10] if args.quick else [10, 40]
    if args.light:
        args.ref_steps = args.ref_steps or 640
        args.fused_acc, args.rkl2_acc, args.fx_acc, args.fx_steps = [0.01], [1e-3, 1e-4], [1e-3], [40]
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    cmd = "OMP_WAIT_POLICY=passive python benchmarks/bench_fenicsx_work_precision.py " + " ".join(argv or sys.argv[1:])
    print(f"bench_fenicsx_work_precision: {os.cpu_count()} CPUs, load {os.getloadavg()[0]:.2f}")
    rows = []
    for t_end in t_ends:
        for n in sizes:
            rows += run_size(n, t_end, args)
    cols = ["cells", "t_end_s", "family", "label", "wall_s", "steps", "err_mean", "err_l2", "ref_err_mean",
            "ref_err_l2", "space_diff_mean", "space_diff_l2"]
    write_csv(out / ("fenicsx_work_precision" + ("_light" if args.light else "") + ".csv"), {c: [r[c] for r in rows] for c in cols},
              comments=[cmd, f"load average at the start {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs",
                        "errors against each family's own tight reference (FV: DOP853 rtol 1e-10; FEniCSx: BDF2 "
                        + (f"{args.ref_steps} fixed steps" if args.ref_steps else f"accuracy {args.ref_accuracy:g}")
                        + "); ref_err_*: that reference's distance to a looser one; "
                        "space_diff_*: FEM reference at the cell centres vs FV reference; wall time excludes compilation"])
    print("\nfastest with both errors <= tol (implicit/explicit wall-time ratio):")
    crossover(rows)
    if args.ranks:
        print("\n2-rank scaling:")
        r = ranks(args.rank_cells, 1.0)
        write_csv(out / "fenicsx_ranks.csv", {"ranks": [1, 2], "cells": [args.rank_cells ** 2] * 2,
                                               "wall_s": [r[1]["wall_s"], r[2]["wall_s"]],
                                               "steps": [r[1]["steps"], r[2]["steps"]],
                                               "mean_m2_s2": [r[1]["mean"], r[2]["mean"]]},
                  comments=[cmd, f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs; BDF2 accuracy "
                            "1e-4 from t = 0.01 to 1 s, wall time of advance on rank 0"])
    print(f"wrote results under {out}")
    return rows


if __name__ == "__main__":
    main()
