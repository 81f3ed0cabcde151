"""Where numba's compile time goes: every compile in every process of a command, from an empty cache.

    python benchmarks/compile_profile.py [--output DIR] [--top N] [-- COMMAND ...]
    (default command: python -m pytest -q -p no:cacheprovider; e.g. -- python -m cases.cli run hot_spot)

The command runs with a ``sitecustomize.py`` first on PYTHONPATH that registers a listener for
numba's "numba:compile" event in every Python process it starts (pytest's xdist workers, CLI
subprocesses, MPI ranks: PYTHONPATH is inherited), and with a fresh, empty XDG_CACHE_HOME
(DIR/cache: the package's numba cache lives there), so that what a fresh machine compiles is compiled.
Each compile is logged to DIR/records/c_<pid>.jsonl: the function, its signature (the kernel
records' class names first), the duration, the self time (minus the compiles nested in it, i.e.
the functions it calls that were not compiled yet), the nesting depth and the pytest test that
ran (PYTEST_CURRENT_TEST). Printed: the command's wall time; the compile time per process
(top-level compiles); self time and specialisation count per function; compile time per test
file. A function compiled for many record types (SinkArgs nests the restitution law, g0, the
exact table; the hydro kernels also the walls) shows as a high count: each type is a full
compile of every loop that takes the record.

Measured with it (2026-12-20, quiet 2-core box, the whole suite): 15:18 wall, 28 min CPU, of which
915 s in the two pytest workers' compiles, 182 s in the MPI ranks; nothing compiled twice but the
two ranks' kernels; see the notes of issue 12/14.
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

SITECUSTOMIZE = r'''
import importlib.abc, importlib.util, json, os, re, sys, time

_stack, _out = [], [None]
_OUT = os.environ["GC_COMPILE_PROFILE_DIR"]


def _register(ev):
    class Recorder(ev.Listener):
        def on_start(self, event):
            disp = event.data["dispatcher"]
            f = getattr(disp, "py_func", None)
            name = f"{f.__module__}.{f.__qualname__}" if f is not None else str(disp)
            args = str(event.data["args"])
            records = " ".join(dict.fromkeys(re.findall(r"([A-Z][A-Za-z0-9]+(?:Args|Table))", args)))
            _stack.append([name, time.perf_counter(), 0.0, records, args[:300]])

        def on_end(self, event):
            name, t0, child, records, args = _stack.pop()
            dur = time.perf_counter() - t0
            if _stack:
                _stack[-1][2] += dur
            if _out[0] is None:
                _out[0] = open(os.path.join(_OUT, f"c_{os.getpid()}.jsonl"), "a")
            _out[0].write(json.dumps({"f": name, "dur": dur, "self": dur - child, "depth": len(_stack),
                                      "test": os.environ.get("PYTEST_CURRENT_TEST"),
                                      "argv": " ".join(sys.argv)[:200], "records": records,
                                      "args": args}) + "\n")
            _out[0].flush()
    ev.register("numba:compile", Recorder())


class _Hook(importlib.abc.MetaPathFinder):
    """Registers the recorder when numba.core.event is first imported (not before: most
    processes of a test run never import numba)."""

    def find_spec(self, name, path, target=None):
        if name != "numba.core.event":
            return None
        sys.meta_path.remove(self)
        spec = importlib.util.find_spec(name)
        run = spec.loader.exec_module

        def exec_module(module):
            run(module)
            _register(module)
        spec.loader.exec_module = exec_module
        return spec


sys.meta_path.insert(0, _Hook())
'''


def read(records_dir):
    recs = []
    for f in sorted(Path(records_dir).glob("c_*.jsonl")):
        for line in f.read_text().splitlines():
            r = json.loads(line)
            r["process"] = f.stem
            recs.append(r)
    return recs


def report(recs, top):
    first = [r for r in recs if r["depth"] == 0]
    print(f"compiles: {len(recs)} ({len(first)} top-level), top-level compile time {sum(r['dur'] for r in first):.1f} s")
    print("\nper process (top-level compile s, count, command):")
    for proc in sorted({r["process"] for r in recs}):
        mine = [r for r in first if r["process"] == proc]
        if mine:
            print(f"  {sum(r['dur'] for r in mine):7.1f} {len(mine):4d}  {mine[0]['argv'][:90]}")
    self_s, count = collections.Counter(), collections.Counter()
    for r in recs:
        self_s[r["f"]] += r["self"]
        count[r["f"]] += 1
    print(f"\nself time by function (s, specialisations), top {top}:")
    for f, v in self_s.most_common(top):
        print(f"  {v:7.1f} {count[f]:4d}  {f}")
    by_file = collections.Counter()
    for r in first:
        where = (r["test"] or r["argv"]).split("::")[0]
        by_file[where] += r["dur"]
    print(f"\ncompile time by test file (or command), top {top}:")
    for k, v in by_file.most_common(top):
        print(f"  {v:7.1f}  {k[:100]}")


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    command = None
    if "--" in argv:
        i = argv.index("--")
        argv, command = argv[:i], argv[i + 1:]
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--output", default=str(ROOT / "output" / "compile_profile"),
                    help="folder for the records (must not exist: nothing is overwritten)")
    ap.add_argument("--top", type=int, default=30, help="rows of each table")
    ap.add_argument("--records", help="only print the tables of an earlier run's records folder")
    args = ap.parse_args(argv)
    if args.records:
        report(read(args.records), args.top)
        return 0
    out = Path(args.output)
    if out.exists():
        ap.error(f"--output {out} exists already; give a new folder (or --records {out / 'records'} to print it)")
    records = out / "records"
    records.mkdir(parents=True)
    site = out / "site"
    site.mkdir()
    (site / "sitecustomize.py").write_text(SITECUSTOMIZE)
    cache = out / "cache"  # empty: a fresh machine's numba (and pip) cache
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(site), str(ROOT)] + ([os.environ["PYTHONPATH"]]
                                                                                 if os.environ.get("PYTHONPATH") else [])),
               XDG_CACHE_HOME=str(cache), GC_COMPILE_PROFILE_DIR=str(records), OMP_WAIT_POLICY="passive")
    env.pop("GRANULAR_COOLING_CACHE", None)
    env.pop("NUMBA_CACHE_DIR", None)
    command = command or [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider"]
    start = time.perf_counter()
    code = subprocess.call(command, cwd=ROOT, env=env)
    wall = time.perf_counter() - start
    print(f"\n{' '.join(command)}: exit {code}, {wall:.1f} s wall (empty numba cache {cache})")
    report(read(records), args.top)
    return code


if __name__ == "__main__":
    sys.exit(main())
