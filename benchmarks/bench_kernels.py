"""Kernel efficiency: time per step per cell of the explicit step, against a hand-fused kernel.

    OMP_WAIT_POLICY=passive python benchmarks/bench_kernels.py [--quick] [--output output/benchmarks]

Scene: the hot spot of ``cases.scenes.hot_spot`` (2D periodic monolayer, uniform phi, Model I,
constant e) on n x n grids. Candidates, all advancing the same PDE with a fixed dt:

* ``hand``: a hand-fused numba kernel written here, the near-hardware reference: one pass,
  periodic wrap by index arithmetic (rows) and padded psi rows (columns), scalar coefficients,
  the same discretisation and the same dissipation step as the package's fused solver
  (psi = (2/3) Theta^1.5 once per cell: one sqrt, one division). Like the fused solver it compiles
  with error_model="numpy", so the stencil loop vectorises (ymm vsqrtpd/vdivpd): ~3.7 cycles per
  cell, the throughput of one vector sqrt plus one vector division on the shared divider.
* ``fused``: the package's solver "fused" (continuum.steppers.fused), stepping inside numba with its own
  ghost cells, as a run uses it.
* ``pypde``: py-pde's EulerSolver on the package's compiled rate (make_evolution_rate).
* ``string``: the same PDE as a py-pde expression string,
  dT/dt = a laplace(T**1.5) - b T**1.5 with a = (2/3) inv_cap kappa_hat (= div(kappa_hat sqrt(T) grad T)).
* ``numpy``: the same step written with np.roll.

Time per step = (time of 2n steps - time of n steps) / n (removes call and setup costs), median
of interleaved repeats. Effective bandwidth: 16 bytes per cell per step (read Theta, write the new
Theta) over the measured time, against a measured stream copy (numpy copyto of 128 MiB).
Ratios are the point: they are measured in the same run on the same (shared) machine.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numba as nb  # noqa: E402
import numpy as np  # noqa: E402
import pde  # noqa: E402

from benchmarks._bench import measure  # noqa: E402
from cases.scenes import hot_spot  # noqa: E402
from continuum.steppers.fused import FusedSolver  # noqa: E402
from continuum.io.files import save_figure, write_csv  # noqa: E402


FASTMATH = {"reassoc", "contract", "arcp"}  # as continuum.steppers.fused: the fastest legal code


@nb.njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def _fill(src, P, S):
    """psi = (2/3) Theta^1.5 and sqrt(Theta) of one periodic row into P[1:-1], S[1:-1], with the
    periodic wrap of psi in P[0], P[-1] (so the stencil loop reads at unit stride, no wrap)."""
    ny = src.shape[0]
    for j in range(ny):
        q = math.sqrt(abs(src[j]))
        S[j + 1] = q
        P[j + 1] = (2.0 / 3.0) * src[j] * q
    P[0], P[ny + 1] = P[ny], P[1]


# error_model="numpy" as continuum.steppers.fused: the default ("python") puts a ZeroDivisionError branch
# on the division, which alone keeps LLVM from vectorising the stencil loop
@nb.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def hand_steps(T, Tn, k, icap, b, dt, nsteps):
    """nsteps of the fused step on a periodic n x n grid, written by hand (one pass per step,
    periodic wrap of the rows by index arithmetic, of the columns in the padded psi rows, psi rows
    rolling, one sqrt per cell; the stencil loop is one branch-free vector loop)."""
    nx, ny = T.shape
    P0, P1, P2 = np.empty(ny + 2), np.empty(ny + 2), np.empty(ny + 2)
    S1, S2 = np.empty(ny + 2), np.empty(ny + 2)
    c, h = dt * icap * k, 0.5 * b * dt
    for _ in range(nsteps):
        _fill(T[nx - 1], P0, S2)
        _fill(T[0], P1, S1)
        for i in range(nx):
            _fill(T[i + 1] if i < nx - 1 else T[0], P2, S2)
            Ti, Tni = T[i], Tn[i]
            for j in range(ny):
                pc = P1[j + 1]
                ts = Ti[j] + c * (P2[j + 1] + P0[j + 1] + P1[j + 2] + P1[j] - 4.0 * pc)
                d = 1.0 + h * S1[j + 1]
                Tni[j] = ts / (d * d)
            P0, P1, P2 = P1, P2, P0
            S1, S2 = S2, S1
        T, Tn = Tn, T
    return T


def numpy_steps(T, k, icap, b, dt, nsteps):
    """The same step with numpy (np.roll for the periodic neighbours)."""
    for _ in range(nsteps):
        s = np.sqrt(np.abs(T))
        p = (2.0 / 3.0) * T * s
        lap = np.roll(p, 1, 0) + np.roll(p, -1, 0) + np.roll(p, 1, 1) + np.roll(p, -1, 1) - 4.0 * p
        T = (T + dt * icap * k * lap) / (1.0 + 0.5 * b * s * dt) ** 2
    return T


def stream_bandwidth(n_bytes=128 * 2 ** 20, repeats=7):
    a = np.random.rand(n_bytes // 8)
    b = np.empty_like(a)
    t = measure({"copy": lambda: np.copyto(b, a)}, repeats=repeats)["copy"].median
    return 2 * a.nbytes / t  # read + write


def candidates(n, with_pypde=True):
    scene = hot_spot(cells=n, level="conduction")
    eq, state = scene.field_pde()
    grid = eq.grid
    k = float(eq.problem.face_conductances[0].flat[0])  # uniform: one conductance
    icap = float(eq.problem.inv_cap.flat[0])
    b = float(-eq.model.rates(float(eq.phi.flat[0]), 1.0)[0])  # dTheta/dt = -b Theta^1.5
    dt = 0.5 * 2.0 / eq.explicit_rate_bound(float(state.data.max()), sink=False)
    T0 = state.data.copy()
    out = {}

    def per_step(run):
        def timed(nsteps):
            return lambda: run(nsteps)
        return timed

    # hand
    A, B = T0.copy(), np.empty_like(T0)
    out["hand"] = per_step(lambda m: hand_steps(A, B, k, icap, b, dt, m))
    # fused (the package's stepper, fixed dt, as a run calls it)
    fs = FusedSolver(eq, adaptive=False)
    st_f = state.copy()
    stepper_f = fs.make_stepper(st_f, dt)
    out["fused"] = per_step(lambda m: stepper_f(st_f, 0.0, m * dt * (1 + 1e-12)))
    if with_pypde:  # py-pde Euler on the compiled rate (~10 s of uncached numba compile)
        es = pde.solvers.EulerSolver(eq, backend="numba")
        st_p = state.copy()
        stepper_p = es.make_stepper(st_p, dt)
        out["pypde"] = per_step(lambda m: stepper_p(st_p, 0.0, m * dt))
    # the expression string
    a_str = (2.0 / 3.0) * icap * k * grid.discretization[0] ** 2
    eq_s = pde.PDE({"T": f"{float(a_str)!r} * laplace(T**1.5) - {float(b)!r} * T**1.5"}, bc={"x": "periodic", "y": "periodic"})
    ss = pde.solvers.EulerSolver(eq_s, backend="numba")
    st_s = state.copy()
    stepper_s = ss.make_stepper(st_s, dt)
    out["string"] = per_step(lambda m: stepper_s(st_s, 0.0, m * dt))
    out["numpy"] = per_step(lambda m: numpy_steps(T0, k, icap, b, dt, m))
    return out, dt


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="64^2 only, few repeats, without the pypde "
                    "candidate (its compile dominates; bench_work_precision_field runs that path) (CI smoke run)")
    ap.add_argument("--output", default="output/benchmarks")
    args = ap.parse_args(argv)
    sizes = [64] if args.quick else [64, 128, 256, 512, 1024]
    repeats = 3 if args.quick else 7
    pde.config["backend.numba.multithreading"] = "never"  # serial everywhere: P9 of the probe
    bw = stream_bandwidth(repeats=repeats)
    print(f"stream copy bandwidth: {bw / 1e9:.2f} GB/s")
    rows = {k: [] for k in ("cells", "candidate", "ns_per_cell_step", "ratio_to_hand", "GB_s", "fraction_of_stream")}
    for n in sizes:
        cands, dt = candidates(n, with_pypde=not args.quick)
        cells = n * n
        target = 0.15 if not args.quick else 0.05  # seconds per timed call of the short run
        steps = {}
        for name, make in cands.items():
            # per-step cost from a 4-step and a 12-step call: the difference removes per-call
            # costs (the fused stepper's setup is O(cells) per call), then n steps ~ target s
            make(4)()
            t0 = time.perf_counter()
            make(4)()
            t1 = time.perf_counter()
            make(12)()
            t2 = time.perf_counter()
            # floor: a quarter of the 12-step call's average, in case noise makes the difference <= 0
            per_step = max(((t2 - t1) - (t1 - t0)) / 8, (t2 - t1) / 48)
            steps[name] = max(10, int(target / per_step))
            if name == "numpy":
                steps[name] = max(10, min(steps[name], 50))
        funcs = {}
        for name, make in cands.items():
            funcs[name + "_n"] = make(steps[name])
            funcs[name + "_2n"] = make(2 * steps[name])
        t = measure(funcs, repeats=repeats, warmup=1)
        per = {name: (t[name + "_2n"].median - t[name + "_n"].median) / steps[name] for name in cands}
        for name in cands:
            ns = 1e9 * per[name] / cells
            gbs = 16 * cells / per[name] / 1e9
            rows["cells"].append(cells)
            rows["candidate"].append(name)
            rows["ns_per_cell_step"].append(ns)
            rows["ratio_to_hand"].append(per[name] / per["hand"])
            rows["GB_s"].append(gbs)
            rows["fraction_of_stream"].append(gbs * 1e9 / bw)
        print(f"{n:5d}^2  " + "  ".join(f"{c} {1e9 * per[c] / cells:6.2f} ns ({per[c] / per['hand']:.2f}x)"
                                       for c in cands))
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "kernels.csv", rows, comments=[f"stream copy {bw / 1e9:.3f} GB/s",
                                                    "OMP_WAIT_POLICY=passive python benchmarks/bench_kernels.py"])
    _plot(out / "kernels.png", rows, bw)
    print(f"wrote {out / 'kernels.csv'} and kernels.png")
    return rows


def _plot(path, rows, bw):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 4), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    cells = np.array(rows["cells"])
    names = list(dict.fromkeys(rows["candidate"]))
    for name in names:
        sel = np.array(rows["candidate"]) == name
        ax1.loglog(cells[sel], np.array(rows["ns_per_cell_step"])[sel], "o-", label=name)
        ax2.semilogx(cells[sel], np.array(rows["ratio_to_hand"])[sel], "o-", label=name)
    ax1.set_xlabel("cells")
    ax1.set_ylabel("ns per cell per step")
    ax1.set_title(f"explicit step cost (stream copy {bw / 1e9:.1f} GB/s)", fontsize=9)
    ax2.axhline(1.3, color="k", ls=":", lw=1, label="target 1.3x")
    ax2.set_yscale("log")
    ax2.set_xlabel("cells")
    ax2.set_ylabel("time / hand-fused kernel")
    for ax in (ax1, ax2):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    save_figure(fig, path)


if __name__ == "__main__":
    main()
