"""Compile cost of a scene run: first run (empty numba cache) against a second run (warm cache).

    python benchmarks/bench_compile_cache.py [--scene hot_spot] [--cells 64] [--quick]

Each run is a fresh process (`python -m cases.cli run ...`) with NUMBA_CACHE_DIR pointing at a
new, empty folder for the first run and at the same folder for the second, so the second run
finds every `cache=True` kernel on disk. Wall times of whole processes (import, build, compile,
solve, output); the default fused solver is numba-cached end to end, py-pde's own solvers
compile their generated closures in every process. CSV under output/benchmarks/.
--quick: the fused solver only (each scipy process compiles for ~15 s), on 24^2 cells to
t_end 0.5 s: the first and the second run of the cached solver, a smoke run (~10 s).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from continuum.io.files import write_csv  # noqa: E402


def run_once(scene, cells, solver, cache_dir, out_dir, t_end):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir), OMP_WAIT_POLICY="passive",
               PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    cmd = [sys.executable, "-m", "cases.cli", "run", scene, "--level", "conduction", "--cells", str(cells), "--solver", solver,
           "--output", str(out_dir), "--no-progress", "--frames", "5"] + (["--t-end", str(t_end)] if t_end else [])
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, env=env, capture_output=True, text=True)
    return time.perf_counter() - t0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", default="hot_spot")
    ap.add_argument("--cells", type=int, default=None, help="cells per axis (default 64, quick 24)")
    ap.add_argument("--quick", action="store_true", help="fused only, 24^2 cells, t_end 0.5 s")
    ap.add_argument("--output", default="output/benchmarks")
    args = ap.parse_args(argv)
    t_end = 0.5 if args.quick else None
    cells = args.cells or (24 if args.quick else 64)
    solvers = ("fused",) if args.quick else ("fused", "scipy")
    rows = {"solver": [], "first_run_s": [], "second_run_s": [], "saved_s": []}
    with tempfile.TemporaryDirectory() as tmp:
        for solver in solvers:
            cache = Path(tmp) / f"cache_{solver}"
            cache.mkdir()
            first = run_once(args.scene, cells, solver, cache, Path(tmp) / f"{solver}_1", t_end)
            second = run_once(args.scene, cells, solver, cache, Path(tmp) / f"{solver}_2", t_end)
            rows["solver"].append(solver)
            rows["first_run_s"].append(first)
            rows["second_run_s"].append(second)
            rows["saved_s"].append(first - second)
            print(f"{solver:6s} first run {first:6.2f} s, second run {second:6.2f} s (cache saves {first - second:.2f} s)")
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    cmd = "python benchmarks/bench_compile_cache.py" + (" --quick" if args.quick else "")
    write_csv(out / "compile_cache.csv", rows,
              comments=[f"{args.scene} {cells} cells per axis" + (f", t_end {t_end:g} s" if t_end else ""), cmd])
    print(f"wrote {out / 'compile_cache.csv'}")


if __name__ == "__main__":
    main()
