"""Run every benchmark in benchmarks/, writing PNG + CSV (and each script's log) under one folder.

    python benchmarks/run_all.py [--quick] [--jobs N] [--output output/benchmarks] [--only NAME,NAME] [--skip NAME,NAME]

Each script runs as a subprocess with this interpreter and OMP_WAIT_POLICY=passive (probe P9),
from the repository root. Its command line is built from what the script accepts, read from its
source before calling it: ``--output`` if it has one (else it runs in its default place and only
its log is kept here), ``--quick`` if it has one, else the quick substitute listed in QUICK_ARGS
(smaller sizes / fewer repeats). bench_mpi runs only when ``mpirun`` is on PATH and mpi4py and
numba-mpi are installed; otherwise it is reported as skipped. Nothing about time is asserted; the summary lists the wall time and exit
status of every script, and the exit status is non-zero if any script failed.

``--jobs N`` runs up to N scripts at a time (their output is printed when each one ends; the
log files are written as they run). The full run defaults to one at a time: the scripts are
measurements and must not share the cores. The quick run (a smoke run of every code path whose
times mean nothing) defaults to two at a time, longest first (QUICK_LONG_FIRST): most of its
time is numba compiling py-pde's generated code, single-threaded in every script.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent

ORDER = ["bench_homogeneous", "bench_fit", "bench_work_precision_ode", "bench_levels", "bench_kernels", "bench_hydro",
         "bench_dsmc", "bench_dsmc_spatial",
         "bench_work_precision_field", "bench_stability", "bench_scaling", "bench_mpi"]
#: quick-mode arguments for scripts without --quick
QUICK_ARGS = {"bench_homogeneous": ["--repeat", "3"],
              "bench_dsmc": ["--n-particles", "20000", "--collisions-per-particle", "10", "--repeat", "1"]}
#: start order of a parallel quick run: the longest scripts first, so that the short ones fill in
QUICK_LONG_FIRST = ["bench_kernels", "bench_hydro", "bench_mpi", "bench_work_precision_field", "bench_levels", "bench_stability",
                    "bench_compile_cache", "bench_scaling"]


def discover():
    """Every bench_*.py, in ORDER first, then any new ones alphabetically."""
    found = {p.stem: p for p in sorted(HERE.glob("bench_*.py"))}
    return [(n, found[n]) for n in ORDER if n in found] + [(n, p) for n, p in found.items() if n not in ORDER]


def accepts(path, option):
    """Does the script's argparse define ``option``? (read from its source, not by running it)"""
    return re.search(r"add_argument\(\s*['\"]" + re.escape(option) + r"['\"]", path.read_text()) is not None


def command(name, path, quick, out):
    args = [sys.executable, str(path)]
    if accepts(path, "--output"):
        args += ["--output", str(out)]
    if quick:
        if accepts(path, "--quick"):
            args.append("--quick")
        else:
            args += QUICK_ARGS.get(name, [])
    return args


def _indent(text):
    return "".join("    " + line for line in text.splitlines(keepends=True))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="every script in its quick mode")
    ap.add_argument("--jobs", type=int, default=None,
                    help="scripts run at a time (default: 1; with --quick, 2 on a machine with >= 2 CPUs)")
    ap.add_argument("--output", default=str(REPO / "output" / "benchmarks"))
    ap.add_argument("--only", default="", help="comma-separated script names (without .py)")
    ap.add_argument("--skip", default="", help="comma-separated script names to leave out")
    args = ap.parse_args(argv)
    jobs = args.jobs or (min(2, os.cpu_count() or 1) if args.quick else 1)
    if jobs < 1:
        ap.error("--jobs must be >= 1")
    out = Path(args.output).resolve()
    logs = out / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    only = {s for s in args.only.split(",") if s}
    skip = {s for s in args.skip.split(",") if s}
    env = dict(os.environ, OMP_WAIT_POLICY="passive", PYTHONUNBUFFERED="1")
    env["PYTHONPATH"] = os.pathsep.join([str(REPO)] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    results = {}
    t_all = time.perf_counter()
    todo, order = [], []
    for name, path in discover():
        if (only and name not in only) or name in skip:
            continue
        order.append(name)
        if name == "bench_mpi":
            missing = [m for m in ("mpi4py", "numba_mpi") if importlib.util.find_spec(m) is None]
            why = ("mpirun not found on PATH" if shutil.which("mpirun") is None else
                   f"Python packages {missing} not installed (pip install mpi4py numba-mpi)" if missing else None)
            if why:
                print(f"--- {name}: SKIPPED ({why})", flush=True)
                results[name] = (f"skipped: {why}", 0.0)
                continue
        todo.append((name, path))
    if jobs > 1:
        print(f"running {jobs} scripts at a time (--jobs 1: one after the other); each one's output "
              "follows when it ends", flush=True)
        todo.sort(key=lambda np_: QUICK_LONG_FIRST.index(np_[0]) if np_[0] in QUICK_LONG_FIRST
                  else len(QUICK_LONG_FIRST))
    running = {}

    def start(name, path):
        cmd = command(name, path, args.quick, out)
        if not accepts(path, "--output"):
            print(f"    ({name} has no --output: it writes to its own default place; its log goes to {logs})")
        print(f"--- {name}: {' '.join(cmd[1:])}", flush=True)
        log = open(logs / f"{name}.log", "w")
        if jobs == 1:
            proc = subprocess.Popen(cmd, cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        else:
            proc = subprocess.Popen(cmd, cwd=REPO, env=env, stdout=log, stderr=subprocess.STDOUT)
        return proc, log, time.perf_counter()

    def finish(name, proc, log, t0):
        if jobs == 1:
            for line in proc.stdout:
                sys.stdout.write("    " + line)
                log.write(line)
        rc = proc.wait()
        wall = time.perf_counter() - t0
        log.close()
        if jobs > 1:
            sys.stdout.write(_indent((logs / f"{name}.log").read_text()))
        results[name] = ("ok" if rc == 0 else f"FAILED (exit {rc})", wall)
        print(f"--- {name}: {'ok' if rc == 0 else f'FAILED exit {rc}'} in {wall:.1f} s", flush=True)

    while todo or running:
        while todo and len(running) < jobs:
            name, path = todo.pop(0)
            running[name] = start(name, path)
        if jobs == 1:
            name = next(iter(running))
            finish(name, *running.pop(name))
            continue
        done = [n for n, (proc, _, _) in running.items() if proc.poll() is not None]
        for name in done:
            finish(name, *running.pop(name))
        if not done:
            time.sleep(0.1)
    print(f"\nsummary ({'quick' if args.quick else 'full'} run, {jobs} at a time, {time.perf_counter() - t_all:.1f} s, "
          f"output {out}):")
    for name in order:
        status, wall = results[name]
        print(f"  {name:28s} {status:24s} {wall:7.1f} s")
    return 1 if any(s.startswith("FAILED") for s, _ in results.values()) else 0


if __name__ == "__main__":
    sys.exit(main())
