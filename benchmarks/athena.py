"""Reference cell-update rate of Athena++ for compressible (Navier-Stokes-Fourier) hydro.

Build (once, outside this repository; g++, default flags ``-O3 -std=c++11``)::

    # fetch/clone github:PrincetonUniversity/athena into /work/athena, then
    cd /work/athena
    python configure.py --prob=shock_tube --flux=hlle   # PLM, VL2, no MPI/HDF5/STS
    make clean && make -j2                               # -> bin/athena

Measured: the Sod shock tube (gamma = 5/3, shock_dir = 1, outflow in x1, periodic in
x2/x3) in 2D 256^2 and 3D 64^3 with ONE MeshBlock covering the mesh, cfl 0.4, VL2 +
PLM + HLLE, no output files, a fixed number of cycles; (a) inviscid, (b) with isotropic
viscosity and conduction ``<problem> nu_iso = kappa_iso = 0.001`` (explicit, in every
VL2 stage; no super-time-stepping unless configured with ``-sts``). The rate is the
"zone-cycles/cpu_second" line Athena++ prints (one cycle = one full 2-stage VL2 step,
CPU time by clock()); the run is pinned to one core with ``taskset`` when available.
Repeats are interleaved over the cases; ``best`` is the highest rate.

    python benchmarks/athena.py [--athena PATH] [--repeats 3] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import tempfile

DEFAULT_BIN = "/work/athena/bin/athena"
NU = KAPPA = 0.001
# (dim, n per direction, cycles, viscous+conductive); ~5-10 s each on one core
CASES = ((2, 256, 400, False), (2, 256, 400, True), (3, 64, 60, False), (3, 64, 60, True))

TEMPLATE = """<job>
problem_id = Bench
<time>
cfl_number = 0.4
nlim       = {cycles}
tlim       = 1.0e10
integrator = vl2
xorder     = 2
ncycle_out = 1000000
<mesh>
nx1 = {n1}
x1min = -0.5
x1max = 0.5
ix1_bc = outflow
ox1_bc = outflow
nx2 = {n2}
x2min = -0.5
x2max = 0.5
ix2_bc = periodic
ox2_bc = periodic
nx3 = {n3}
x3min = -0.5
x3max = 0.5
ix3_bc = periodic
ox3_bc = periodic
num_threads = 1
<meshblock>
nx1 = {n1}
nx2 = {n2}
nx3 = {n3}
<hydro>
gamma = 1.6666666666666667
<problem>
shock_dir = 1
xshock = 0.0
compute_error = 0
nu_iso = {nu}
kappa_iso = {kappa}
dl = 1.0
pl = 1.0
ul = 0.0
vl = 0.0
wl = 0.0
dr = 0.125
pr = 0.1
ur = 0.0
vr = 0.0
wr = 0.0
"""


def find_athena(path: str | None = None) -> str | None:
    """Executable Athena++ binary: ``path``, else $ATHENA_BIN, else the default; or None."""
    cand = path or os.environ.get("ATHENA_BIN") or DEFAULT_BIN
    if os.path.isfile(cand) and os.access(cand, os.X_OK):
        return os.path.abspath(cand)
    return None


def _run(binary, dim, n, cycles, viscous, workdir, core):
    """One Athena++ run; returns (zone-cycles/cpu s, final time) or raises RuntimeError."""
    nn = [n if d < dim else 1 for d in range(3)]
    text = TEMPLATE.format(cycles=cycles, n1=nn[0], n2=nn[1], n3=nn[2],
                           nu=NU if viscous else 0.0, kappa=KAPPA if viscous else 0.0)
    inp = os.path.join(workdir, "athinput.bench")
    with open(inp, "w") as fh:
        fh.write(text)
    cmd = [binary, "-i", inp, "-d", workdir]
    if core is not None and shutil.which("taskset"):
        cmd = ["taskset", "-c", str(core)] + cmd
    env = dict(os.environ, OMP_WAIT_POLICY="passive", OMP_NUM_THREADS="1")
    proc = subprocess.run(cmd, cwd=workdir, env=env, capture_output=True, text=True)
    rate = re.search(r"zone-cycles/cpu_second\s*=\s*(\S+)", proc.stdout)
    tend = re.search(r"^time=(\S+) cycle=(\d+)", proc.stdout, re.M)
    if proc.returncode != 0 or not rate or not tend or int(tend.group(2)) != cycles:
        tail = "\n".join((proc.stdout + proc.stderr).splitlines()[-8:])
        raise RuntimeError(f"Athena++ run failed ({' '.join(cmd)}):\n{tail}")
    return float(rate.group(1)), float(tend.group(1))


def athena_rates(binary: str | None = None, cases=CASES, repeats: int = 3,
                 core: int | None = 0) -> list[dict] | None:
    """Zone-cycles per CPU second of Athena++ for each (dim, n, cycles, viscous) case.

    Returns None (and prints a one-line notice) when no Athena++ binary is found. A case
    whose run fails gets ``zone_cycles_per_cpu_s = None`` and an ``error`` string.
    """
    binary = find_athena(binary)
    if binary is None:
        print("athena: no Athena++ binary found (set --athena or ATHENA_BIN); skipped")
        return None
    out = [dict(dim=d, cells=n ** d, n=n, viscous=bool(v), cycles=c,
                nu_iso=NU if v else 0.0, kappa_iso=KAPPA if v else 0.0,
                zone_cycles_per_cpu_s=None, zone_cycles_per_cpu_s_all=[], t_final=None)
           for d, n, c, v in cases]
    with tempfile.TemporaryDirectory(prefix="athena_bench_") as tmp:
        for _ in range(repeats):  # interleaved rounds: load changes hit all cases alike
            for (d, n, c, v), row in zip(cases, out):
                if "error" in row:
                    continue
                try:
                    rate, tend = _run(binary, d, n, c, v, tmp, core)
                except (RuntimeError, OSError) as exc:
                    row["error"] = str(exc)
                    continue
                row["zone_cycles_per_cpu_s_all"].append(rate)
                row["t_final"] = tend
    for row in out:
        if row["zone_cycles_per_cpu_s_all"]:
            row["zone_cycles_per_cpu_s"] = max(row["zone_cycles_per_cpu_s_all"])
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--athena", default=None, help="Athena++ binary "
                    f"(default $ATHENA_BIN, else {DEFAULT_BIN})")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--core", type=int, default=0, help="core for taskset (-1: no pinning)")
    ap.add_argument("--json", action="store_true", help="print the rows as JSON")
    args = ap.parse_args(argv)
    rows = athena_rates(args.athena, repeats=args.repeats,
                        core=None if args.core < 0 else args.core)
    if rows is None:
        return 0
    if args.json:
        print(json.dumps(rows, indent=1))
        return 0
    print(f"Athena++ {find_athena(args.athena)}  (zone-cycles per cpu second)")
    for r in rows:
        case = f"{r['dim']}D {r['n']}^{r['dim']} {'visc+cond' if r['viscous'] else 'inviscid'}"
        if r["zone_cycles_per_cpu_s"] is None:
            print(f"  {case:24s} FAILED: {r.get('error', '').splitlines()[0]}")
            continue
        allr = " ".join(f"{x:.3e}" for x in r["zone_cycles_per_cpu_s_all"])
        print(f"  {case:24s} {r['cycles']:4d} cycles  best {r['zone_cycles_per_cpu_s']:.3e}"
              f"  all [{allr}]  t_end {r['t_final']:.5f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
