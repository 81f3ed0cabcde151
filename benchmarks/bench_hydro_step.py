"""The hydrodynamic step's cost per cell in 1D, 2D and 3D, beside the hand kernel and Athena++ (issue 25, item 1).

    OMP_WAIT_POLICY=passive python benchmarks/bench_hydro_step.py [--quick] [--baseline REV]
        [--athena PATH] [--output docs/performance]

Candidates, each timed in the same run, pinned to one core (``taskset``) by the caller:

* ``package``: continuum.discretisation.hydro_kernels.advance with a fixed dt (the step a run
  takes: the two half sink steps, the two SSP-RK2 stages with every term: MC reconstruction, HLL
  fluxes, viscous stress and heat flux, the transport closures per cell, the state checks), on two
  states of each scene: ``start``, the scene's initial state evolving from call to call as in a run
  (smooth at the grid scale), and ``rough``, phi, velocity and Theta perturbed by 5 % cell to cell
  (bench_hydro.perturbed_state) and restored before every call of at most 16 steps, where the
  signs of the differences vary from cell to cell. Scenes: hot_slab (1D), clustering_2d (2D),
  clustering_3d (3D).
* ``baseline``: the same with continuum/discretisation/hydro_kernels.py of git revision REV
  (default 106703a, the kernels before the per-cell passes of continuum.discretisation.hydro_cells) loaded beside.
* ``hand``: a hand-written numba kernel of the same scheme for periodic grids without Theta_R and
  with constant X, one per dimension (bench_hydro.hand_steps in 2D, bench_hydro_hand.hand_steps_1d
  and hand_steps_3d); one step equals the package's to round-off (tests/test_bench_hydro_kernel.py,
  tests/test_bench_hydro_hand.py).
* ``athena``: Athena++ (benchmarks/athena.py: Sod, PLM + HLLE + VL2, one MeshBlock) in 2D 256^2 and
  3D 64^3, inviscid and with isotropic viscosity and conduction, when a build is found.

Per step = (best time of 2m steps - best time of m steps) / m, interleaved repeats
(bench_hydro.time_steps). Rates are cell updates per second = 1e9 / (ns per cell per step).
Output: hydro_step_cost.csv under --output. Nothing about time is asserted anywhere.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "tests"))

import numpy as np  # noqa: E402

from benchmarks.athena import athena_rates, find_athena  # noqa: E402
from benchmarks.bench_hydro import _first_dt, load_baseline, perturbed_state, time_steps  # noqa: E402
from benchmarks.bench_hydro_hand import hand_run  # noqa: E402
from cases import scenes  # noqa: E402
from continuum.discretisation import hydro_kernels as hk  # noqa: E402
from continuum.io.files import write_csv  # noqa: E402

COMMAND = "OMP_WAIT_POLICY=passive taskset -c 1 python benchmarks/bench_hydro_step.py"
BASELINE = "106703a"
GRIDS = {"full": [("hot_slab", 8192), ("clustering_2d", 64), ("clustering_2d", 128), ("clustering_2d", 256),
                  ("clustering_3d", 32), ("clustering_3d", 64)],
         "quick": [("hot_slab", 512), ("clustering_2d", 32), ("clustering_3d", 12)]}


def candidates(scene_name, n, baseline, rough):
    """{name: run(m)} advancing the scene's state at n cells per axis by m fixed steps: its start,
    evolving from call to call as in a run (``rough`` False), or a 5 % cell-to-cell perturbation of
    it, restored before every call (``rough`` True: the grid-scale roughness decays within tens of
    steps, so those calls are kept short)."""
    kw = {"cells": n}
    if scene_name != "hot_slab":
        kw["level"] = "hydrodynamic"
    eq, state = getattr(scenes, scene_name)(**kw).field_pde()
    pr = eq.problem
    data = np.asarray(perturbed_state(pr, amp=0.05) if rough else state.data, float)
    dt = 0.3 * _first_dt(eq, state)  # a third of the start's adaptive step: stable on both states
    out = {}
    for label, mod in (("package", hk), ("baseline", baseline)):
        if mod is None:
            continue
        U = pr.padded(data)
        U_start = U.copy()

        def run(m, U=U, U_start=U_start, mod=mod):
            if rough:
                U[...] = U_start  # (in the m- and the 2m-step call alike: it cancels in their difference)
            res = mod.advance(U, 0.0, m * dt, dt, 0.4, 0.8, 0.05, 0.0, 10 ** 9, pr.nd, pr.ncomp, pr.rot,
                              float(pr.n_dof), pr.rho, pr.packing, pr.h, pr.g, pr.n, pr.periodic, True,
                              pr.transport_args, pr.sink, pr.wall_args)
            assert res[4] == hk.OK and res[1] == m, res
        out[label] = run
    if not pr.rotating and pr.sink.constant_x and all(pr.periodic[:pr.nd]):
        out["hand"] = hand_run(pr, data, dt, rough)
    return out, int(np.prod(pr.n)), pr.nd


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small grids, few repeats (CI smoke run)")
    ap.add_argument("--baseline", default=BASELINE, help="git revision of the kernels to time beside ('none': skip)")
    ap.add_argument("--athena", default=None, help="Athena++ binary (default $ATHENA_BIN or /work/athena/bin/athena)")
    ap.add_argument("--output", default="output/benchmarks")
    args = ap.parse_args(argv)
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    baseline = None if args.baseline == "none" else load_baseline(args.baseline)
    repeats, target = (2, 0.05) if args.quick else (5, 0.4)
    rows = {k: [] for k in ("code", "dim", "grid", "state", "candidate", "ns_per_cell_step",
                            "M_cell_updates_per_s", "ratio_to_hand")}

    def add(code, dim, grid, state, cand, ns, hand):
        for k, v in zip(rows, (code, dim, grid, state, cand, ns, 1e3 / ns, ns / hand if hand else float("nan"))):
            rows[k].append(v)

    for name, n in GRIDS["quick" if args.quick else "full"]:
        for rough in (False, True):
            state = "rough" if rough else "start"
            cands, cells, nd = candidates(name, n, baseline, rough)
            ns = time_steps(cands, cells, repeats, target, max_steps=16 if rough else 10 ** 9)
            grid = "x".join([str(n)] * nd)
            for c, v in ns.items():
                add("granular-cooling", nd, f"{grid} ({name})", state, c, v, ns.get("hand"))
            print(f"{name} {grid} {state}: " + ", ".join(f"{c} {v:.0f} ns ({1e3 / v:.2f} M/s)" for c, v in ns.items())
                  + (f"; package/hand {ns['package'] / ns['hand']:.2f}" if "hand" in ns else "")
                  + (f"; baseline/package {ns['baseline'] / ns['package']:.2f}" if "baseline" in ns else ""),
                  flush=True)
    binary = find_athena(args.athena)
    if binary is None or args.quick:
        print("Athena++: no build found (benchmarks/athena.py says how to build one)" if binary is None else
              "Athena++: skipped in --quick")
    else:
        for r in athena_rates(binary, repeats=repeats) or []:
            rate = r["zone_cycles_per_cpu_s"]
            if rate:
                grid = "x".join([str(r["n"])] * r["dim"])
                add("Athena++", r["dim"], f"{grid} (Sod)", "shock tube",
                    "viscous+conductive" if r["viscous"] else "inviscid", 1e9 / rate, None)
                print(f"Athena++ {r['dim']}D {grid} {'viscous+conductive' if r['viscous'] else 'inviscid'}: "
                      f"{rate / 1e6:.2f} M/s ({1e9 / rate:.0f} ns)", flush=True)
    write_csv(out / "hydro_step_cost.csv", rows, comments=[
        COMMAND + (" --quick" if args.quick else ""), f"baseline kernels: {args.baseline}",
        "package/baseline/hand: developed state (5 % cell-to-cell perturbation), fixed dt; Athena++: Sod, VL2+PLM+HLLE"])
    print(f"wrote {out / 'hydro_step_cost.csv'}")


if __name__ == "__main__":
    main()
