"""Wall time per step of the field solver, serial against ``mpirun -n 2`` (py-pde's explicit_mpi).

    python benchmarks/bench_mpi.py [--cells 512] [--short 200] [--long 1000] [--repeat 3]
                                   [--rounds 2] [--ranks 2] [--modes a,b] [--output output/benchmarks] [--quick]

Scene: ``cases.scenes.hot_spot`` (periodic 2D, Model I) on cells^2, forward Euler with a
fixed dt = 0.4 of its stability limit (the same dt in every mode). Modes, each a fresh
process (``--worker MODE``):
  euler        serial py-pde EulerSolver (the reference path, GranularEnergyPDE's compiled rate)
  euler_never  the same with pde.config["backend.numba.multithreading"] = "never"
  mpi1         mpirun -n 1, explicit_mpi (the MPI solver's own overhead)
  mpiN         mpirun -n RANKS, explicit_mpi, py-pde's default threading policy
  mpiN_never   the same with multithreading "never"
  fused        serial 'fused' stepper (continuum/steppers/fused.py) at the same fixed dt, for reference
               (a different, cheaper step; not an MPI path)
Timing (rank 0, time.perf_counter): after a warm-up segment (compilation: explicit_mpi
compiles lazily inside its first step), a tracker stamps the wall clock at the end of
alternating segments of SHORT and LONG steps; per step = (T_long - T_short) / (LONG -
SHORT), which removes the per-segment cost (py-pde scatters and gathers the full field
at every stepper call under MPI, and runs the trackers), median over REPEAT pairs. Every
process runs with OMP_WAIT_POLICY=passive (docs/design.md section 5, probe P9). The load
average (os.getloadavg) is recorded before and after each mode: on a shared machine a
second rank without a free core cannot speed anything up. The list of modes is run
ROUNDS times, one round after the other, so that a change of the machine's load hits all
modes alike; the summary is the median over rounds.

Writes mpi.csv under --output and prints the speed-up of mpiN over euler.
--quick: a smoke run (~20 s): 64^2, 20/100 steps, 2 repeats, one round of two modes only,
mpiN_never (the MPI path: mpirun, explicit_mpi, the halo exchange, rank 0's report) and fused
(the serial worker path); each py-pde mode spends 10-25 s compiling, whatever the grid.
"""

from __future__ import annotations

import argparse
import importlib
import json
import logging
import os
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

_HERE = Path(__file__).resolve().parent
_REPO = _HERE.parent
sys.path.insert(0, str(_REPO))

WARMUP_STEPS = 10
MARK = "BENCH_RESULT "


# -- worker: one mode in one process (all ranks of an mpirun) ---------------------------------
def worker(mode, cells, short, long, repeat):
    import numpy as np
    import pde
    from pde.trackers.base import TrackerBase
    from pde.trackers.interrupts import FixedInterrupts

    if mode.endswith("_never"):
        pde.config["backend.numba.multithreading"] = "never"  # before any grid is built (P10)
    parallel_compiles = []

    class _Catch(logging.Handler):
        def emit(self, record):
            # py-pde 0.59 logs these the wrong way round: "Compile `f`" when it compiles f
            # with parallel=True, "Compile `f` with parallel=True" when it does not
            msg = record.getMessage()
            if msg.startswith("Compile `") and not msg.endswith("with parallel=True"):
                parallel_compiles.append(msg)

    log = logging.getLogger("pde.backends.numba.utils")
    log.setLevel(logging.INFO)
    log.addHandler(_Catch())

    from cases.scenes import hot_spot
    importlib.import_module("continuum.steppers.fused")  # registers the 'fused' solver with py-pde

    eq, state = hot_spot(cells=cells, level="conduction").field_pde()
    dt = 0.8 / eq.explicit_rate_bound(float(state.data.max()))
    steps = [WARMUP_STEPS]
    for _ in range(repeat):
        steps += [short, long]
    marks = dt * np.cumsum(steps)

    class Clock(TrackerBase):
        def __init__(self):
            super().__init__(interrupts=FixedInterrupts(marks))
            self.stamps = []

        def handle(self, field, t):
            self.stamps.append(time.perf_counter())

    clock = Clock()
    if mode == "fused":
        solver = pde.solvers.registered_solvers()["fused"](eq, adaptive=False)
    elif mode.startswith("mpi"):
        solver = pde.ExplicitMPISolver(eq, backend="numba_mpi")
    else:
        solver = pde.EulerSolver(eq, backend="numba")
    controller = pde.Controller(solver, t_range=(0.0, float(marks[-1])), tracker=[clock])
    t0 = time.perf_counter()
    final = controller.run(state, dt=dt)
    if final is None:  # an MPI client rank: rank 0 reports
        return
    stamps = np.array(clock.stamps)
    seg = np.diff(stamps)  # seg[0] = first SHORT after the warm-up, then LONG, SHORT, ...
    pairs = [(seg[2 * k + 1] - seg[2 * k]) / (long - short) for k in range(repeat)]
    result = {
        "mode": mode, "cells": cells, "dt_s": dt, "steps": int(sum(steps)),
        "ranks": int(controller.info.get("mpi_count", 1)),
        "decomposition": "x".join(str(k) for k in solver.info.get("grid_decomposition", ())),
        "multithreading": pde.config["backend.numba.multithreading"],
        "parallel_compiles": len(parallel_compiles),
        "us_per_step": 1e6 * statistics.median(pairs),
        "us_per_step_min": 1e6 * min(pairs), "us_per_step_max": 1e6 * max(pairs),
        "us_per_step_long_only": 1e6 * statistics.median(seg[1::2] / long),
        "setup_and_warmup_s": float(stamps[0] - t0),
        "finite": bool(np.all(np.isfinite(final.data))),
    }
    print(MARK + json.dumps(result), flush=True)


# -- driver -----------------------------------------------------------------------------------
def _launcher(n):
    exe = shutil.which("mpirun") or shutil.which("mpiexec")
    if exe is None:
        return None
    version = subprocess.run([exe, "--version"], capture_output=True, text=True).stdout
    cmd = [exe, "-n", str(n)]
    if "Open MPI" in version or "OpenRTE" in version:
        cmd += ["--oversubscribe"] + (["--allow-run-as-root"] if os.geteuid() == 0 else [])
    return cmd


def run_mode(mode, ranks, args):
    worker_args = [sys.executable, str(Path(__file__).resolve()), "--worker", mode, "--cells", str(args.cells),
                   "--short", str(args.short), "--long", str(args.long), "--repeat", str(args.repeat)]
    if mode.startswith("mpi"):
        launch = _launcher(ranks)
        if launch is None:
            return {"mode": mode, "error": "no mpirun/mpiexec"}
        cmd = launch + worker_args
    else:
        cmd = worker_args
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    load0 = os.getloadavg()
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=_REPO)
    wall = time.perf_counter() - t0
    load1 = os.getloadavg()
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith(MARK)]
    if proc.returncode != 0 or not lines:
        return {"mode": mode, "error": f"exit {proc.returncode}: {proc.stderr.strip()[-500:]}"}
    res = json.loads(lines[-1][len(MARK):])
    res.update({"process_wall_s": wall, "load1_before": load0[0], "load1_after": load1[0],
                "load5_after": load1[1]})
    return res


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    ap.add_argument("--cells", type=int, default=512)
    ap.add_argument("--short", type=int, default=200)
    ap.add_argument("--long", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--modes", help="comma-separated subset of the modes")
    ap.add_argument("--output", default=str(_REPO / "output" / "benchmarks"))
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    if args.worker:
        worker(args.worker, args.cells, args.short, args.long, args.repeat)
        return 0
    if args.quick:
        args.cells, args.short, args.long, args.repeat, args.rounds = 64, 20, 100, 2, 1
    n = args.ranks
    modes = ["euler", "euler_never", "mpi1", f"mpi{n}", f"mpi{n}_never", "fused"]
    if args.quick:
        modes = [f"mpi{n}_never", "fused"]
    if args.modes:
        modes = [m for m in args.modes.split(",")]
    print(f"bench_mpi: hot_spot {args.cells}^2, {os.cpu_count()} CPUs, load {os.getloadavg()}", flush=True)
    rows = []
    for rnd in range(args.rounds):
        for mode in modes:
            ranks = int(mode[3:].split("_")[0]) if mode.startswith("mpi") else 1
            res = run_mode(mode, ranks, args)
            res["round"] = rnd
            rows.append(res)
            if "error" in res:
                print(f"  {mode:12s} FAILED: {res['error']}", flush=True)
            else:
                print(f"  [{rnd}] {mode:12s} {res['us_per_step']:9.1f} us/step (range {res['us_per_step_min']:.1f}-"
                      f"{res['us_per_step_max']:.1f}; decomposition {res['decomposition'] or '-'}; "
                      f"parallel compiles {res['parallel_compiles']}; setup+warm-up {res['setup_and_warmup_s']:.1f} s; "
                      f"load {res['load1_before']:.2f} -> {res['load1_after']:.2f})", flush=True)
    med = {}
    for mode in modes:
        vals = [r["us_per_step"] for r in rows if r.get("mode") == mode and "error" not in r]
        if vals:
            med[mode] = statistics.median(vals)
            print(f"  median {mode:12s} {med[mode]:9.1f} us/step over {len(vals)} rounds")
    for base, par in (("euler", f"mpi{n}"), ("euler_never", f"mpi{n}_never"), ("euler", f"mpi{n}_never")):
        if base in med and par in med:
            print(f"speed-up {par} over {base}: {med[base] / med[par]:.2f}x")
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    from continuum.io.files import write_csv

    cols = ["round", "mode", "cells", "ranks", "decomposition", "multithreading", "us_per_step", "us_per_step_min",
            "us_per_step_max", "us_per_step_long_only", "setup_and_warmup_s", "parallel_compiles", "dt_s",
            "steps", "process_wall_s", "load1_before", "load1_after", "load5_after", "finite"]
    good = [r for r in rows if "error" not in r]
    write_csv(out / "mpi.csv", {c: [r[c] for r in good] for c in cols},
              comments=[f"bench_mpi: hot_spot {args.cells}^2, fixed-dt forward Euler, per step = "
                        f"(T_{args.long} - T_{args.short})/({args.long}-{args.short}) steps, median of "
                        f"{args.repeat}; {args.rounds} rounds; {os.cpu_count()} CPUs; OMP_WAIT_POLICY=passive"])
    print(f"wrote {out / 'mpi.csv'}")
    failed = sorted({r["mode"] for r in rows if "error" in r})
    if failed:
        print(f"bench_mpi: modes failed: {', '.join(failed)} (see above)", flush=True)
        return 1  # run_all reports the script as failed instead of ok
    return 0


if __name__ == "__main__":
    sys.exit(main())
