"""ns per cell per step of the fused solver's fast path (uniform coefficients, constant e) in 1D, 2D, 3D,
against hand-fused kernels of the same scheme in 1D and 3D (bench_kernels.py has the 2D one).

    OMP_WAIT_POLICY=passive python benchmarks/bench_fused_dims.py

A periodic box with a cosine temperature wave, fixed steps at a quarter of the explicit limit; time
per step = (time of 40 steps - time of 20 steps) / 20, median of interleaved repeats, over the cells.
The hand kernels (written here, numba, error_model="numpy", the fused solver's fastmath flags) take
the fused step Theta' = (Theta + dt icap k lap psi) / (1 + (b dt/2) sqrt Theta)^2, psi = (2/3)
Theta^1.5 (one sqrt per cell), with the periodic wrap by padding: 1D in L1-sized blocks (psi of a
block and its two neighbours, then the stencil), 3D as psi of the whole padded box then one
contiguous z-row loop per (x, y). Before timing, each hand kernel's 20 steps are checked against
the fused solver's to 1e-12 (the same scheme). Measured (2026-12-16, quiet 2-core box, same
session): before the 1D/3D rows were vectorised 3.53 / 1.66 / 4.38 ns (1D 262144 cells / 2D 512^2 /
3D 64^3), after 1.53 / 1.72 / 2.17 ns; bench_kernels.py's 2D hand-fused kernel ran at 1.46 ns.
2026-12-20, shared box at load 3.5, two runs: fused/hand 1.05, 0.95 (1D) and 0.99, 1.00 (3D).
2026-12-21, a core alone (taskset -c 0, the other idle): 1D 0.52 vs hand 0.47 ns (1.12), 2D 0.55, 3D
0.97 vs hand 0.89 (1.09).
"""
import math
import sys
import time
from pathlib import Path

import numba as nb
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from closures import ConstantRestitution, CoulombFriction, ModelI, Particles  # noqa: E402
from closures.walls import PeriodicBoundary  # noqa: E402
from continuum.steppers.fused import FusedSolver  # noqa: E402
from continuum.steppers.base import conduction_bound_hat
from continuum.scene import Scene  # noqa: E402

FASTMATH = {"reassoc", "contract", "arcp"}  # as continuum.steppers.fused
BLOCK = 1024


@nb.njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def _psi_sqrt(src, P, S):
    for j in range(src.size):
        q = math.sqrt(abs(src[j]))
        S[j] = q
        P[j] = (2.0 / 3.0) * src[j] * q


@nb.njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def _row(Ti, Tni, Pc, Pa, Pb, Pd, Pe, S, c, h):
    """Tni = the fused step of one contiguous row: Pc its psi with one cell either side, Pa..Pe the
    psi rows of the other neighbours (1D: the row itself twice, lap terms 0), S its sqrt."""
    for j in range(Ti.size):
        p = Pc[j + 1]
        ts = Ti[j] + c * (Pc[j + 2] + Pc[j] - 2.0 * p + Pa[j] + Pb[j] - 2.0 * p + Pd[j] + Pe[j] - 2.0 * p)
        d = 1.0 + h * S[j]
        Tni[j] = ts / (d * d)


@nb.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def hand_1d(T, Tn, c, h, nsteps):
    """nsteps of the fused step on a periodic 1D grid, by hand: per block of BLOCK cells, psi and
    sqrt of the block with one cell either side (L1-resident), then the stencil row."""
    n = T.size
    P, S = np.empty(BLOCK + 2), np.empty(BLOCK + 2)
    for _ in range(nsteps):
        for lo in range(0, n, BLOCK):
            hi = min(lo + BLOCK, n)
            m = hi - lo
            _psi_sqrt(T[lo:hi], P[1:m + 1], S[1:m + 1])
            left, right = T[lo - 1] if lo > 0 else T[n - 1], T[hi] if hi < n else T[0]
            P[0] = (2.0 / 3.0) * left * math.sqrt(abs(left))
            P[m + 1] = (2.0 / 3.0) * right * math.sqrt(abs(right))
            own = P[1:m + 1]  # the missing axes' neighbours: the row itself (psi + psi - 2 psi = 0)
            _row(T[lo:hi], Tn[lo:hi], P[:m + 2], own, own, own, own, S[1:m + 1], c, h)
        T, Tn = Tn, T
    return T


@nb.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def hand_3d(T, Tn, c, h, nsteps):
    """nsteps of the fused step on a periodic n0 x n1 x n2 box, by hand: psi (padded, periodic) and
    sqrt of the whole box, then one contiguous z-row loop per (x, y)."""
    n0, n1, n2 = T.shape
    P = np.empty((n0 + 2, n1 + 2, n2 + 2))
    S = np.empty((n0, n1, n2))
    for _ in range(nsteps):
        for i in range(n0):
            for j in range(n1):
                _psi_sqrt(T[i, j], P[i + 1, j + 1, 1:n2 + 1], S[i, j])
        for i in range(1, n0 + 1):  # periodic padding: z ends, then y faces, then x faces
            for j in range(1, n1 + 1):
                P[i, j, 0], P[i, j, n2 + 1] = P[i, j, n2], P[i, j, 1]
        for i in range(1, n0 + 1):
            P[i, 0], P[i, n1 + 1] = P[i, n1], P[i, 1]
        P[0], P[n0 + 1] = P[n0], P[1]
        for i in range(n0):
            for j in range(n1):
                _row(T[i, j], Tn[i, j], P[i + 1, j + 1], P[i, j + 1, 1:n2 + 1], P[i + 2, j + 1, 1:n2 + 1],
                     P[i + 1, j, 1:n2 + 1], P[i + 1, j + 2, 1:n2 + 1], S[i, j], c, h)
        T, Tn = Tn, T
    return T


def main():
    beads = Particles(3, 2e-3, 7800.0)
    m = ModelI(beads, ConstantRestitution(0.9), CoulombFriction(0.6, 0.1))
    mono = Particles.monolayer_spheres(2e-3, 7800.0)
    m2 = ModelI(mono, ConstantRestitution(0.9), CoulombFriction(0.6, 0.1))
    for dim, n in ((1, 262144), (2, 512), (3, 64)):
        model = m2 if dim == 2 else m
        th = lambda *x: 1e-3 * (1 + 0.5 * np.cos(2 * np.pi * x[0] / 0.1))  # noqa: E731
        s = Scene(model=model, box=[(0.0, 0.1)] * dim, cells=[n] * dim, walls=PeriodicBoundary(), phi=0.1,
                  theta_t0=th, t_end=1.0, level="conduction")
        eq, state = s.field_pde()
        dt = 0.5 / (conduction_bound_hat(eq.problem, state.grid) * np.sqrt(1.5e-3))
        k = float(eq.problem.face_conductances[0].flat[0])
        icap = float(eq.problem.inv_cap.flat[0])
        b = float(eq.problem.b_const * np.asarray(eq.problem.coef).flat[0])  # dTheta/dt = -b Theta^1.5
        c, h = dt * icap * k, 0.5 * b * dt
        hand = {1: hand_1d, 3: hand_3d}.get(dim)

        def fused_run(steps):
            stepper = FusedSolver(eq, adaptive=False).make_stepper(state, dt=dt)
            st = state.copy()
            t0 = time.perf_counter()
            stepper(st, 0.0, steps * dt)
            return time.perf_counter() - t0, st.data

        def hand_run(steps):
            T, Tn = state.data.copy(), np.empty_like(state.data)
            t0 = time.perf_counter()
            out = hand(T, Tn, c, h, steps)
            return time.perf_counter() - t0, out

        if hand is not None:
            ref, mine = fused_run(20)[1], hand_run(20)[1]
            diff = np.max(np.abs(mine - ref)) / np.max(ref)
            assert diff < 1e-12, f"{dim}D hand kernel differs from fused by {diff:.2e}"
        times = {"fused": {20: [], 40: []}, "hand": {20: [], 40: []}}
        for _ in range(5):  # interleaved
            for steps in (20, 40):
                times["fused"][steps].append(fused_run(steps)[0])
                if hand is not None:
                    times["hand"][steps].append(hand_run(steps)[0])
        cells = n ** dim
        ns = {k: (np.median(v[40][1:]) - np.median(v[20][1:])) / 20 / cells * 1e9 for k, v in times.items() if v[20]}
        line = f"{dim}D {n}^{dim}: fused {ns['fused']:.2f} ns/cell/step"
        if "hand" in ns:
            line += f", hand {ns['hand']:.2f}, fused/hand = {ns['fused'] / ns['hand']:.2f} (20 steps agree to {diff:.1e})"
        print(line, flush=True)


if __name__ == "__main__":
    main()
