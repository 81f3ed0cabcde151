"""Run every benchmark in benchmarks/, writing PNG + CSV (and each script's log) under one folder.

    python benchmarks/run_all.py [--quick] [--output output/benchmarks] [--only NAME,NAME] [--skip NAME,NAME]

Each script runs as a subprocess with this interpreter and OMP_WAIT_POLICY=passive (probe P9),
from the repository root. Its command line is built from what the script accepts, read from its
source before calling it: ``--output`` if it has one (else it runs in its default place and only
its log is kept here), ``--quick`` if it has one, else the quick substitute listed in QUICK_ARGS
(smaller sizes / fewer repeats). bench_mpi runs only when ``mpirun`` is on PATH; otherwise it is
reported as skipped. Nothing about time is asserted; the summary lists the wall time and exit
status of every script, and the exit status is non-zero if any script failed.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent

ORDER = ["bench_homogeneous", "bench_work_precision_ode", "bench_levels", "bench_kernels", "bench_dsmc",
         "bench_work_precision_field", "bench_stability", "bench_scaling", "bench_mpi"]
#: quick-mode arguments for scripts without --quick
QUICK_ARGS = {"bench_homogeneous": ["--repeat", "3"],
              "bench_dsmc": ["--n-particles", "20000", "--collisions-per-particle", "10", "--repeat", "1"]}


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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="every script in its quick mode")
    ap.add_argument("--output", default=str(REPO / "output" / "benchmarks"))
    ap.add_argument("--only", default="", help="comma-separated script names (without .py)")
    ap.add_argument("--skip", default="", help="comma-separated script names to leave out")
    args = ap.parse_args(argv)
    out = Path(args.output).resolve()
    logs = out / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    only = {s for s in args.only.split(",") if s}
    skip = {s for s in args.skip.split(",") if s}
    env = dict(os.environ, OMP_WAIT_POLICY="passive", PYTHONUNBUFFERED="1")
    env["PYTHONPATH"] = os.pathsep.join([str(REPO)] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    summary = []
    t_all = time.perf_counter()
    for name, path in discover():
        if (only and name not in only) or name in skip:
            continue
        if name == "bench_mpi" and shutil.which("mpirun") is None:
            print(f"--- {name}: SKIPPED (mpirun not found on PATH)", flush=True)
            summary.append((name, "skipped: no mpirun", 0.0))
            continue
        cmd = command(name, path, args.quick, out)
        if not accepts(path, "--output"):
            print(f"    ({name} has no --output: it writes to its own default place; its log goes to {logs})")
        print(f"--- {name}: {' '.join(cmd[1:])}", flush=True)
        t0 = time.perf_counter()
        with open(logs / f"{name}.log", "w") as log:
            proc = subprocess.Popen(cmd, cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            for line in proc.stdout:
                sys.stdout.write("    " + line)
                log.write(line)
            rc = proc.wait()
        wall = time.perf_counter() - t0
        summary.append((name, "ok" if rc == 0 else f"FAILED (exit {rc})", wall))
        print(f"--- {name}: {'ok' if rc == 0 else f'FAILED exit {rc}'} in {wall:.1f} s", flush=True)
    print(f"\nsummary ({'quick' if args.quick else 'full'} run, {time.perf_counter() - t_all:.1f} s, output {out}):")
    for name, status, wall in summary:
        print(f"  {name:28s} {status:24s} {wall:7.1f} s")
    return 1 if any(s.startswith("FAILED") for _, s, _ in summary) else 0


if __name__ == "__main__":
    sys.exit(main())
