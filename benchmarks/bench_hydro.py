"""The hydrodynamic level (issue 10, item 6): step cost, work-precision, and the cost of clustering.

    OMP_WAIT_POLICY=passive python benchmarks/bench_hydro.py [--quick] [--output output/benchmarks] [--baseline REV]

1. **Step cost** (ns per cell per step, 2D, the scene ``cases.scenes.clustering_2d``, default model:
   Model I, constant e, Enskog disks) of
   * ``hydro``: the package's solver "hydro" (continuum.discretisation.hydro_kernels.advance with a fixed dt: the
     two half sink steps, two SSP-RK2 transport stages, the state checks and copies), as a run calls it;
   * ``hydro_<REV>`` (``--baseline REV``, full mode default: d6acfc8, the kernels before this
     benchmark's optimisation): the same stepper with continuum/discretisation/hydro_kernels.py of that commit,
     loaded from git, in the same run;
   * ``fused``: the conduction level's solver "fused" on the same grid (the same scene at
     level="conduction", at rest);
   * ``hand``: :func:`hand_steps`, a hand-fused numba kernel of the SAME scheme written here for a
     2D periodic grid (MC-limited primitives, the limiter branch-free as in the package's 2D sweeps,
     HLL with Davis speeds, centred viscous stress and heat flux, Strang-split Haff sink, positivity
     checks fused into the updates). It evaluates the transport closures per cell inline
     (closures.transport.transport_hats) exactly as the package does (phi varies in a clustering
     gas; no uniform-phi shortcut), and it assumes what the scene has and the package handles
     generally: 2D, periodic, no Theta_R, a sink with constant X (SinkArgs.constant_x). One step
     equals the package's step to round-off (checked here on a perturbed state, printed, and in
     tests/test_bench_hydro_kernel.py).
   Per step = (time of 2n steps - time of n steps) / n, best of interleaved repeats. A profile
   splits the package's step into its passes (each timed in a compiled loop, ns per cell per
   call times calls per step; rhs with all its parts, viscous included).
   Measured step costs: docs/performance/README.md, "Hydrodynamic level: step cost".
2. **Work-precision**: (a) the shock tube of tests/test_hydro.py (Sod, elastic dilute gas, 1D),
   L1 density error against tests/riemann_exact.py against wall time for several N and gamma =
   5/3 (3D particles) and 2 (2D), with the measured order; (b) the shear mode of
   tests/test_hydro_linear.py (k = 0.6 k_shear, growing), the relative error of the measured
   rate against closures.stability.shear_mode_rate against wall time for several N and cfl.
3. **Clustering**: clustering_2d (level="hydrodynamic") at 128^2 and 256^2 (quick: 32^2) up to the
   time when the variance of phi has grown tenfold from its reference value after the initial
   transient. Reference: the minimum of var(phi) after its first maximum. The gas starts at uniform
   phi with random velocities; their compressive part makes an acoustic transient (var(phi) rises
   from 0, peaks at about 0.5 t0 and falls back as the sound waves damp), and only after that
   minimum does the instability of the homogeneous cooling state make var(phi) grow steadily.
   Reported: the time (in Haff times t0), steps, wall time, and the contrast max/min phi then.

Output: hydro_step.csv, hydro_profile.csv, hydro_shock_tube.csv, hydro_shear_mode.csv,
hydro_clustering.csv and hydro.png under --output. Nothing about time is asserted anywhere.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import inspect
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "tests"))

import numba as nb  # noqa: E402
import numpy as np  # noqa: E402
import pde  # noqa: E402

from benchmarks._bench import measure  # noqa: E402
from cases.scenes import CLUSTER_HAFF_TIMES, clustering_2d  # noqa: E402
from closures.conductivity import flux_potential  # noqa: E402
from closures.kernels import collision_coefficient_kernel, haff_step, sink_coefficients  # noqa: E402
from closures.transport import transport_density_heat, transport_hats  # noqa: E402
from continuum.discretisation import hydro_kernels as hk  # noqa: E402
from continuum.steppers.fused import FusedSolver  # noqa: E402
from continuum.equations.hydro import HydroPDE  # noqa: E402
from continuum.steppers.hydro import HydroSolver
from continuum.io.files import save_figure, write_csv  # noqa: E402

COMMAND = "OMP_WAIT_POLICY=passive python benchmarks/bench_hydro.py"
BASELINE = "d6acfc8"

# ---------------------------------------------------------------------------------------------
# the hand-fused kernel (2D periodic, no Theta_R, constant-X sink)
# ---------------------------------------------------------------------------------------------
JIT = dict(cache=True, error_model="numpy")


@nb.njit(inline="always", **JIT)
def _mc(a, b):
    # branch-free (the signs of the differences are a coin toss cell to cell: mispredicted
    # branches cost more than the arithmetic); the values of the textbook branches
    return 0.5 * (math.copysign(1.0, a) + math.copysign(1.0, b)) * min(0.5 * abs(a + b), 2.0 * min(abs(a), abs(b)))


@nb.njit(inline="always", **JIT)
def _lr(P, v, i, j, di, dj):
    """MC-limited values left and right of the face between cells (i-di, j-dj) and (i, j)."""
    wll = P[v, i - 2 * di, j - 2 * dj]
    wl = P[v, i - di, j - dj]
    wr = P[v, i, j]
    wrr = P[v, i + di, j + dj]
    dc = wr - wl
    return wl + 0.5 * _mc(wl - wll, dc), wr - 0.5 * _mc(dc, wrr - wr)


@nb.njit(inline="always", **JIT)
def _hll(fl, fr, ul, ur, s_l, s_r):
    if s_l >= 0.0:
        return fl
    if s_r <= 0.0:
        return fr
    return (s_r * fl - s_l * fr + s_l * s_r * (ur - ul)) / (s_r - s_l)


@nb.njit(inline="always", **JIT)
def _face(P, i, j, di, dj, h_n, h_t, ncomp, two_over_n, rho):
    """(mass, momentum x, momentum y, energy) flux through the face between padded cells
    (i-di, j-dj) and (i, j), normal x (di = 1) or y (dj = 1): HLL of the MC-reconstructed
    primitives, then the centred viscous stress and heat flux (with the density-gradient heat flux
    -mu_phi grad phi, zero for a conductivity without mu). P: m, ux, uy, Theta, p_hat, c^2/Theta,
    eta, zeta, kappa_hat, psi, mu_phi."""
    ml, mr = _lr(P, 0, i, j, di, dj)
    uxl, uxr = _lr(P, 1, i, j, di, dj)
    uyl, uyr = _lr(P, 2, i, j, di, dj)
    thl, thr = _lr(P, 3, i, j, di, dj)
    phl, phr = _lr(P, 4, i, j, di, dj)
    c2l, c2r = _lr(P, 5, i, j, di, dj)
    pl, pr = phl * thl, phr * thr
    if di == 1:
        unl, unr, utl, utr = uxl, uxr, uyl, uyr
    else:
        unl, unr, utl, utr = uyl, uyr, uxl, uxr
    cl = math.sqrt(max(c2l * thl, 0.0))
    cr = math.sqrt(max(c2r * thr, 0.0))
    s_l = min(unl - cl, unr - cr)
    s_r = max(unl + cl, unr + cr)
    el = 0.5 * ml * (uxl * uxl + uyl * uyl) + ncomp * ml * thl
    er = 0.5 * mr * (uxr * uxr + uyr * uyr) + ncomp * mr * thr
    f0 = _hll(ml * unl, mr * unr, ml, mr, s_l, s_r)
    fn = _hll(ml * unl * unl + pl, mr * unr * unr + pr, ml * unl, mr * unr, s_l, s_r)
    ft = _hll(ml * unl * utl, mr * unr * utr, ml * utl, mr * utr, s_l, s_r)
    fe = _hll(unl * (el + pl), unr * (er + pr), el, er, s_l, s_r)
    # centred viscous stress and heat flux (face gradients; tangential: 4-cell average)
    il, jl = i - di, j - dj
    ti, tj = dj, di  # tangential offset
    eta = 0.5 * (P[6, il, jl] + P[6, i, j])
    zeta = 0.5 * (P[7, il, jl] + P[7, i, j])
    kap = 0.5 * (P[8, il, jl] + P[8, i, j])
    n_v = 1 if di == 1 else 2  # P index of the normal velocity
    t_v = 3 - n_v
    dn_n = (P[n_v, i, j] - P[n_v, il, jl]) / h_n  # d u_n / d n
    dt_n = (P[t_v, i, j] - P[t_v, il, jl]) / h_n  # d u_t / d n
    dn_t = 0.25 * (P[n_v, i + ti, j + tj] - P[n_v, i - ti, j - tj]
                   + P[n_v, il + ti, jl + tj] - P[n_v, il - ti, jl - tj]) / h_t  # d u_n / d t
    dt_t = 0.25 * (P[t_v, i + ti, j + tj] - P[t_v, i - ti, j - tj]
                   + P[t_v, il + ti, jl + tj] - P[t_v, il - ti, jl - tj]) / h_t  # d u_t / d t
    div = dn_n + dt_t
    tau_n = eta * (dn_n + dn_n) + (zeta - two_over_n * eta) * div
    tau_t = eta * (dt_n + dn_t)
    work = tau_n * 0.5 * (P[n_v, il, jl] + P[n_v, i, j]) + tau_t * 0.5 * (P[t_v, il, jl] + P[t_v, i, j])
    fe = fe - work - kap * (P[9, i, j] - P[9, il, jl]) / h_n
    fe -= 0.5 * (P[10, il, jl] + P[10, i, j]) * (P[0, i, j] - P[0, il, jl]) / h_n / rho
    fn = fn - tau_n
    ft = ft - tau_t
    if di == 1:
        return f0, fn, ft, fe
    return f0, ft, fn, fe


@nb.njit(**JIT)
def hand_stage(U, P, dU, hx, hy, ncomp, two_over_n, rho, targs):
    """dU = L(U) on an nx x ny periodic grid (U, dU: (4, nx, ny); P: (11, nx+4, ny+4)).
    Returns (max wave rate, max diffusion rate) of U as the package's cell_coefficients."""
    nx, ny = U.shape[1], U.shape[2]
    amax = 0.0
    dmax = 0.0
    inv2 = 1.0 / (hx * hx) + 1.0 / (hy * hy)
    for i in range(nx):
        for j in range(ny):
            m = U[0, i, j]
            ux = U[1, i, j] / m
            uy = U[2, i, j] / m
            th = (U[3, i, j] - 0.5 * (ux * U[1, i, j] + uy * U[2, i, j])) / (ncomp * m)
            ph, c2, eta_h, zeta_h, kap_h = transport_hats(m / rho, targs)
            sq = math.sqrt(abs(th))
            a, b = i + 2, j + 2
            P[0, a, b] = m
            P[1, a, b] = ux
            P[2, a, b] = uy
            P[3, a, b] = th
            P[4, a, b] = ph
            P[5, a, b] = c2
            P[6, a, b] = eta_h * sq
            P[7, a, b] = zeta_h * sq
            P[8, a, b] = kap_h
            P[9, a, b] = flux_potential(th)
            P[10, a, b] = transport_density_heat(m / rho, targs)[1] * th * sq
            c = math.sqrt(c2 * abs(th))
            amax = max(amax, (abs(ux) + c) / hx + (abs(uy) + c) / hy)
            dmax = max(dmax, 2.0 * max((2.0 * eta_h + zeta_h) * sq / m, kap_h * sq / (ncomp * m)) * inv2)
    for v in range(11):  # periodic ghosts: rows over the interior columns, then columns over all rows
        for g in range(2):
            for j in range(2, ny + 2):
                P[v, g, j] = P[v, nx + g, j]
                P[v, nx + 2 + g, j] = P[v, 2 + g, j]
        for i in range(nx + 4):
            for g in range(2):
                P[v, i, g] = P[v, i, ny + g]
                P[v, i, ny + 2 + g] = P[v, i, 2 + g]
    for i in range(nx):
        for j in range(ny):
            for v in range(4):
                dU[v, i, j] = 0.0
    for i in range(nx + 1):  # x faces between rows i-1 and i
        for j in range(ny):
            f = _face(P, i + 2, j + 2, 1, 0, hx, hy, ncomp, two_over_n, rho)
            for v in range(4):
                if i < nx:
                    dU[v, i, j] += f[v] / hx
                if i > 0:
                    dU[v, i - 1, j] -= f[v] / hx
    for i in range(nx):  # y faces between columns j-1 and j
        for j in range(ny + 1):
            f = _face(P, i + 2, j + 2, 0, 1, hy, hx, ncomp, two_over_n, rho)
            for v in range(4):
                if j < ny:
                    dU[v, i, j] += f[v] / hy
                if j > 0:
                    dU[v, i, j - 1] -= f[v] / hy
    return amax, dmax


@nb.njit(**JIT)
def hand_sink(U, dt, ncomp, rho, b_per_coef, coef_args):
    """Haff's exact step of dt in every cell at frozen m and u; returns the min internal energy."""
    emin = math.inf
    for i in range(U.shape[1]):
        for j in range(U.shape[2]):
            m = U[0, i, j]
            ke = 0.5 * (U[1, i, j] * U[1, i, j] + U[2, i, j] * U[2, i, j]) / m
            th = (U[3, i, j] - ke) / (ncomp * m)
            b = b_per_coef * collision_coefficient_kernel(m / rho, coef_args)
            thn = haff_step(th, math.sqrt(th), b, dt)
            U[3, i, j] = ke + ncomp * m * thn
            emin = min(emin, thn)
    return emin


@nb.njit(**JIT)
def hand_steps(U, dt, nsteps, hx, hy, ncomp, two_over_n, rho, targs, b_per_coef, coef_args):
    """nsteps of sink(dt/2), SSP-RK2 of L, sink(dt/2) on U (4, nx, ny) in place, with the
    package's checks (m > 0, Theta > 0 after each stage, fused into the updates). Returns the
    number of steps done (fewer if a state check failed)."""
    nx, ny = U.shape[1], U.shape[2]
    P = np.zeros((11, nx + 4, ny + 4))
    dU = np.empty_like(U)
    U0 = np.empty_like(U)
    U1 = np.empty_like(U)
    for s in range(nsteps):
        U0[...] = U
        hand_sink(U, 0.5 * dt, ncomp, rho, b_per_coef, coef_args)
        hand_stage(U, P, dU, hx, hy, ncomp, two_over_n, rho, targs)
        ok = True
        for i in range(nx):
            for j in range(ny):
                for v in range(4):
                    U1[v, i, j] = U[v, i, j] + dt * dU[v, i, j]
                m = U1[0, i, j]
                ok &= m > 0.0 and U1[3, i, j] - 0.5 * (U1[1, i, j] ** 2 + U1[2, i, j] ** 2) / m > 0.0
        if not ok:
            U[...] = U0
            return s
        hand_stage(U1, P, dU, hx, hy, ncomp, two_over_n, rho, targs)
        for i in range(nx):
            for j in range(ny):
                for v in range(4):
                    U[v, i, j] = 0.5 * (U[v, i, j] + U1[v, i, j] + dt * dU[v, i, j])
                m = U[0, i, j]
                ok &= m > 0.0 and U[3, i, j] - 0.5 * (U[1, i, j] ** 2 + U[2, i, j] ** 2) / m > 0.0
        if not ok or not hand_sink(U, 0.5 * dt, ncomp, rho, b_per_coef, coef_args) > 0.0:
            U[...] = U0
            return s
    return nsteps


def hand_arguments(problem):
    """(hx, hy, ncomp, 2/N, rho, transport record, b/coef, collision-coefficient record) of
    :func:`hand_steps` for a 2D periodic HydroProblem without Theta_R and with constant X."""
    pr = problem
    if pr.nd != 2 or not all(pr.periodic[:2]) or pr.rotating or not pr.sink.constant_x:
        raise ValueError("the hand kernel is written for 2D periodic grids, no Theta_R, constant X")
    return (float(pr.h[0]), float(pr.h[1]), float(pr.ncomp), 2.0 / pr.n_dof, float(pr.rho), pr.transport_args,
            float(_b_per_coef(pr.sink)), hk._CoefArgs(pr.sink.radial, pr.sink.diameter))


@nb.njit(cache=True)
def _b_per_coef(sink):
    return sink_coefficients(1.0, 0.0, 1.0, sink)[0]


def perturbed_state(problem, seed=7, amp=0.2):
    """A state of the problem's grid with phi, velocity and Theta perturbed at the cell scale
    (every limiter branch and the HLL's subsonic branch are exercised)."""
    rng = np.random.default_rng(seed)
    shape = problem.grid.shape
    m = problem.m0 * (1 + amp * rng.uniform(-1, 1, shape))
    th = problem.theta_t0 * (1 + amp * rng.uniform(-1, 1, shape))
    u = 0.3 * np.sqrt(problem.theta_t0) * rng.standard_normal((problem.nd,) + shape)
    return problem.conserved(m, u, th, problem.theta_r0)


def package_one_step(problem, data, dt, module=hk):
    """The package's step of fixed dt from state array ``data`` (a copy), through ``advance``."""
    pr = problem
    U = pr.padded(np.asarray(data, float))
    out = module.advance(U, 0.0, dt, dt, 0.4, 0.8, 0.05, 0.0, 1, pr.nd, pr.ncomp, pr.rot, float(pr.n_dof),
                         pr.rho, pr.packing, pr.h, pr.g, pr.n, pr.periodic, True, pr.transport_args, pr.sink,
                         pr.wall_args)
    assert out[4] == hk.OK and out[1] == 1, out
    return pr.unpadded(U)


def hand_vs_package(problem, data, dt):
    """max |hand - package| / max |package| per conserved variable after one step."""
    ref = package_one_step(problem, data, dt)
    U = np.ascontiguousarray(np.array(data, float))
    assert hand_steps(U, dt, 1, *hand_arguments(problem)) == 1
    scale = np.abs(ref).reshape(ref.shape[0], -1).max(axis=1)
    return np.abs(U - ref).reshape(ref.shape[0], -1).max(axis=1) / scale


# ---------------------------------------------------------------------------------------------
# 1. step cost
# ---------------------------------------------------------------------------------------------
def load_baseline(rev):
    """continuum/discretisation/hydro_kernels.py at git revision ``rev`` as a module (None if git cannot give it)."""
    try:
        src = subprocess.run(["git", "-C", str(REPO), "show", f"{rev}:continuum/discretisation/hydro_kernels.py"],
                             capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError) as exc:
        print(f"baseline {rev}: not available ({exc})")
        return None
    d = Path(tempfile.mkdtemp(prefix="hydro_baseline_"))
    path = d / f"hydro_kernels_{rev}.py"
    path.write_text(src)
    name = f"_hydro_kernels_{rev}"
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod  # numba's cache rebuilds a kernel's environment by module name
    spec.loader.exec_module(mod)
    return mod


def step_candidates(n, baseline=None, label=BASELINE):
    scene = clustering_2d(cells=n, level="hydrodynamic")
    eq, state = scene.field_pde()
    pr = eq.problem
    dt = 0.5 * _first_dt(eq, state)  # a fixed dt: half of the adaptive step of the start
    out = {}

    def hydro_with(module):
        data = np.array(state.data, float)
        pad = pr.padded(data)

        def run(m):
            U = pad  # keeps evolving: like a run, state after state
            res = module.advance(U, 0.0, m * dt, dt, 0.4, 0.8, 0.05, 0.0, 10 ** 9, pr.nd, pr.ncomp, pr.rot,
                                 float(pr.n_dof), pr.rho, pr.packing, pr.h, pr.g, pr.n, pr.periodic, True,
                                 pr.transport_args, pr.sink, pr.wall_args)
            assert res[4] == hk.OK, res
        return run

    # the package's stepper exactly as a run calls it (pads the state per call, as hydro.py does)
    sol = HydroSolver(eq, adaptive=False)
    st_h = state.copy()
    stepper = sol.make_stepper(st_h, dt)
    out["hydro"] = lambda m: stepper(st_h, 0.0, m * dt * (1 + 1e-12))
    if baseline is not None:
        out[f"hydro_{label}"] = hydro_with(baseline)
    # the conduction level on the same grid and scene (at rest: the conduction level has no flow)
    cscene = dataclasses.replace(scene, velocity0=0.0, level="conduction")
    ceq, cstate = cscene.field_pde()
    dtc = 0.5 * 2.0 / ceq.explicit_rate_bound(float(cstate.data.max()), sink=False)
    fs = FusedSolver(ceq, adaptive=False)
    st_f = cstate.copy()
    stepper_f = fs.make_stepper(st_f, dtc)
    out["fused"] = lambda m: stepper_f(st_f, 0.0, m * dtc * (1 + 1e-12))
    # the hand kernel
    U = np.ascontiguousarray(np.array(state.data, float))
    args = hand_arguments(pr)

    def hand(m):
        assert hand_steps(U, dt, m, *args) == m
    out["hand"] = hand
    return out, pr, dt


def _first_dt(eq, state):
    """The first adaptive step [s] of the package's solver from ``state``."""
    pr = eq.problem
    U = pr.padded(np.asarray(state.data, float))
    res = hk.advance(U, 0.0, 1e3, 0.0, 0.4, 0.8, 0.05, 0.0, 1, pr.nd, pr.ncomp, pr.rot, float(pr.n_dof),
                     pr.rho, pr.packing, pr.h, pr.g, pr.n, pr.periodic, True, pr.transport_args, pr.sink,
                     pr.wall_args)
    return float(res[9])


def time_steps(cands, cells, repeats, target, max_steps=10 ** 9):
    """ns per cell per step of each candidate: (best 2n-step time - best n-step time) / n, n of
    about ``target`` seconds and at most max_steps."""
    steps = {}
    for name, run in cands.items():
        run(2)
        t0 = time.perf_counter()
        run(2)
        t1 = time.perf_counter()
        run(6)
        t2 = time.perf_counter()
        per = max(((t2 - t1) - (t1 - t0)) / 4, (t2 - t1) / 24)
        steps[name] = min(max_steps, max(4, int(target / per)))
    funcs = {}
    for name, run in cands.items():
        funcs[name + "_n"] = (lambda r, k: (lambda: r(k)))(run, steps[name])
        funcs[name + "_2n"] = (lambda r, k: (lambda: r(k)))(run, 2 * steps[name])
    t = measure(funcs, repeats=repeats, warmup=0)
    return {name: 1e9 * (t[name + "_2n"].min - t[name + "_n"].min) / steps[name] / cells for name in cands}


def profile(pr, module, reps=3):
    """{part: ns per cell per step} of module's step on the problem's start state."""
    U = pr.padded(np.asarray(pr.initial_state().data, float))
    nw, nv = pr.nd + 3, U.shape[0]
    W = np.zeros((nw,) + U.shape[1:])
    C = np.zeros((getattr(module, 'NCOEF', 6),) + U.shape[1:])
    dU = np.zeros(U.shape)
    U0 = np.empty(U.shape)
    wl, wr = np.empty(nw), np.empty(nw)
    fl, fr, fx = np.empty(nv), np.empty(nv), np.empty(nv)
    a = pr
    drv = _profile_drivers(module)
    # all of the operator (a baseline before rhs took ``parts`` took the flag ``viscous``)
    parts = getattr(module, "BOTH", True)
    cells = int(np.prod(pr.n))
    K = max(2, int(2e5 / cells))
    calls = {  # part: (call, calls per step)
        "primitives": (lambda: drv[0](U, W, a.nd, a.ncomp, a.rot, a.g, a.n, K), 2),
        "ghosts": (lambda: drv[1](W, a.nd, a.g, a.n, a.periodic, a.h, a.rho, a.wall_args, K), 2),
        "cell_coefficients": (lambda: drv[2](W, C, a.nd, a.ncomp, a.rho, a.transport_args, a.h, a.g, a.n, K), 2),
        "rhs": (lambda: drv[3](W, C, dU, a.nd, a.ncomp, a.rot, float(a.n_dof), a.h, a.g, a.n, parts, wl, wr, fl,
                               fr, fx, K, a.transport.has_density_heat, a.rho), 2),
        "sink": (lambda: drv[4](U, 1e-9, a.nd, a.ncomp, a.rot, a.rho, a.sink, a.g, a.n, K), 2),
        "checks": (lambda: drv[5](U, a.nd, a.ncomp, a.rot, a.rho, a.packing, a.g, a.n, K), 3),
        "copies_updates": (lambda: drv[6](U, U0, dU, a.g, a.n, K), 1),
    }
    for f, _ in calls.values():
        f()
    best = {k: math.inf for k in calls}
    for _ in range(reps):
        for k, (f, _) in calls.items():
            t0 = time.perf_counter()
            f()
            best[k] = min(best[k], (time.perf_counter() - t0) / K)
    return {k: 1e9 * best[k] / cells * calls[k][1] for k in calls}


_DRIVERS = {}


def _profile_drivers(mod):
    if mod.__name__ in _DRIVERS:
        return _DRIVERS[mod.__name__]
    prim, ghosts, coef, rhs_, sink, check = (mod.primitives, mod.fill_ghosts, mod.cell_coefficients, mod.rhs,
                                             mod.sink_half, mod.check_state)

    @nb.njit
    def d_prim(U, W, nd, ncomp, rot, g, n, K):
        for _ in range(K):
            prim(U, W, nd, ncomp, rot, g, n)

    @nb.njit
    def d_ghosts(W, nd, g, n, periodic, h, rho, walls, K):
        for _ in range(K):
            ghosts(W, nd, g, n, periodic, h, rho, walls)

    if "ncomp" in inspect.signature(getattr(coef, "py_func", coef)).parameters:
        @nb.njit
        def d_coef(W, C, nd, ncomp, rho, transport, h, g, n, K):
            s = 0.0
            for _ in range(K):
                s += coef(W, C, nd, ncomp, rho, transport, h, g, n)[0]
            return s
    else:  # a baseline before cell_coefficients took the particles' N/2
        @nb.njit
        def d_coef(W, C, nd, ncomp, rho, transport, h, g, n, K):
            s = 0.0
            for _ in range(K):
                s += coef(W, C, nd, rho, transport, h, g, n)[0]
            return s

    params = inspect.signature(getattr(rhs_, "py_func", rhs_)).parameters
    if "density_heat" in params:
        @nb.njit
        def d_rhs(W, C, dU, nd, ncomp, rot, n_dof, h, g, n, viscous, wl, wr, fl, fr, flux, K, density_heat, rho):
            for _ in range(K):  # (the benchmark's box is periodic: no wall faces)
                rhs_(W, C, dU, nd, ncomp, rot, n_dof, h, g, n, viscous, 0, density_heat, rho, wl, wr, fl, fr, flux)
    elif "wall_faces" in params:
        @nb.njit
        def d_rhs(W, C, dU, nd, ncomp, rot, n_dof, h, g, n, viscous, wl, wr, fl, fr, flux, K, density_heat=False, rho=1.0):
            for _ in range(K):
                rhs_(W, C, dU, nd, ncomp, rot, n_dof, h, g, n, viscous, 0, wl, wr, fl, fr, flux)
    else:  # a baseline before rhs took the wall faces
        @nb.njit
        def d_rhs(W, C, dU, nd, ncomp, rot, n_dof, h, g, n, viscous, wl, wr, fl, fr, flux, K, density_heat=False, rho=1.0):
            for _ in range(K):
                rhs_(W, C, dU, nd, ncomp, rot, n_dof, h, g, n, viscous, wl, wr, fl, fr, flux)

    @nb.njit
    def d_sink(U, dt, nd, ncomp, rot, rho, s_args, g, n, K):
        s = 0.0
        for _ in range(K):
            s += sink(U, dt, nd, ncomp, rot, rho, s_args, g, n)[0]
        return s

    @nb.njit
    def d_check(U, nd, ncomp, rot, rho, packing, g, n, K):
        s = 0
        for _ in range(K):
            s += check(U, nd, ncomp, rot, rho, packing, g, n)[0]
        return s

    @nb.njit
    def d_copy(U, U0, dU, g, n, K):  # U0 = U, then the two RK updates (U1 = U + dt dU; U = ...)
        nv = U.shape[0]
        for _ in range(K):
            U0[...] = U
            for _r in range(2):
                for v in range(nv):
                    for i in range(g[0], g[0] + n[0]):
                        for j in range(g[1], g[1] + n[1]):
                            for k in range(g[2], g[2] + n[2]):
                                U0[v, i, j, k] = 0.5 * (U[v, i, j, k] + U0[v, i, j, k] + 1e-9 * dU[v, i, j, k])

    _DRIVERS[mod.__name__] = (d_prim, d_ghosts, d_coef, d_rhs, d_sink, d_check, d_copy)
    return _DRIVERS[mod.__name__]


# ---------------------------------------------------------------------------------------------
# 2. work-precision
# ---------------------------------------------------------------------------------------------
def shock_tube(dim, n):
    """(L1 density error / rho_L, wall s, steps) of the shock tube of tests/test_hydro.py."""
    from closures import ClassicalKT, ConstantRestitution, Particles
    from closures.walls import SpecularWall
    from continuum.equations.hydro import build_hydro_problem
    from riemann_exact import sample

    model = ClassicalKT(Particles(dim, 1e-11, 1.0), ConstantRestitution(1.0))
    gamma = 1.0 + 2.0 / dim
    left, right = (1e-5, 0.0, 1e-5 * 1e4), (1.25e-6, 0.0, 1.25e-6 * 8e3)
    t_end = 2e-3
    grid = pde.CartesianGrid([[0.0, 1.0]], [n])
    x = grid.cell_coords[..., 0]
    problem = build_hydro_problem(model, grid, [(SpecularWall(), SpecularWall())],
                                  np.where(x < 0.5, 1e-5, 1.25e-6), np.where(x < 0.5, 1e4, 8e3))
    eq = HydroPDE(problem)
    state = problem.initial_state()
    solver = HydroSolver(eq)
    stepper = solver.make_stepper(state)
    t0 = time.perf_counter()
    stepper(state, 0.0, t_end)
    wall = time.perf_counter() - t0
    phi = problem.primitive(state.data)[0]
    exact = sample(left, right, gamma, (x - 0.5) / t_end)
    return float(np.mean(np.abs(phi - exact[0])) / left[0]), wall, solver.info["steps"]


def shear_mode(n, cfl, ratio=0.6):
    """(relative rate error, wall s, steps) of the shear mode of tests/test_hydro_linear.py on an
    n x 4 grid with acoustic Courant number cfl."""
    import test_hydro_linear as tl
    from closures.stability import critical_wavenumbers, shear_mode_rate
    from continuum.equations.hydro import build_hydro_problem

    k_s, _ = critical_wavenumbers(tl.MODEL, tl.TRANSPORT, tl.PHI)
    k = ratio * k_s
    length = 2 * math.pi / k
    grid = pde.CartesianGrid([[0.0, length], [0.0, length / 16]], [n, 4], periodic=True)
    x = grid.cell_coords[..., 0]
    vel = np.stack([np.zeros(grid.shape), tl.EPS * math.sqrt(tl.THETA0) * np.sin(k * x)])
    problem = build_hydro_problem(tl.MODEL, grid, "periodic", tl.PHI, tl.THETA0, velocity0=vel,
                                  transport=tl.TRANSPORT)
    theory = shear_mode_rate(tl.MODEL, tl.TRANSPORT, tl.PHI, k)
    t_end = tl._time_for(2.0 / abs(theory))
    eq = HydroPDE(problem)
    state = problem.initial_state()
    solver = HydroSolver(eq, cfl=cfl)
    stepper = solver.make_stepper(state)
    times = np.linspace(0.0, t_end, 81)
    sq, amp = [], []
    wall = 0.0
    for i, t in enumerate(times):
        if i:
            t0 = time.perf_counter()
            stepper(state, times[i - 1], t)
            wall += time.perf_counter() - t0
        phi, u, th, _ = problem.primitive(state.data)
        sq.append(math.sqrt(np.mean(th)))
        amp.append(2.0 * np.mean(u[1] * np.sin(k * x)) / sq[-1])
    s = np.concatenate(([0.0], np.cumsum(0.5 * (np.array(sq[1:]) + np.array(sq[:-1])) * np.diff(times))))
    measured = tl._slope(s, np.array(amp))
    return abs(measured / theory - 1.0), wall, solver.info["steps"], measured, theory


# ---------------------------------------------------------------------------------------------
# 3. clustering
# ---------------------------------------------------------------------------------------------
def clustering(n, t_stop_t0, frames=160):
    """Run clustering_2d at n^2 to t_stop_t0 Haff times; frames log-spaced. Returns a dict."""
    scene = clustering_2d(cells=n, level="hydrodynamic")
    t0h = scene.t_end / CLUSTER_HAFF_TIMES  # the scene's t_end in Haff times
    eq, state = scene.field_pde()
    pr = eq.problem
    solver = HydroSolver(eq)
    stepper = solver.make_stepper(state)
    times = np.concatenate(([0.0], np.geomspace(1e-3 * t0h, t_stop_t0 * t0h, frames - 1)))
    var, contrast, walls, steps = [0.0], [1.0], [0.0], [0]
    phi = pr.primitive(state.data)[0]
    var[0] = float(np.var(phi))
    wall = 0.0
    for a, b in zip(times[:-1], times[1:]):
        t0 = time.perf_counter()
        stepper(state, a, b)
        wall += time.perf_counter() - t0
        phi = pr.primitive(state.data)[0]
        var.append(float(np.var(phi)))
        contrast.append(float(phi.max() / phi.min()))
        walls.append(wall)
        steps.append(solver.info["steps"])
    var, contrast, walls, steps = map(np.array, (var, contrast, walls, steps))
    tt = times / t0h
    out = {"cells": n * n, "t_t0": tt, "var": var, "contrast": contrast, "wall": walls, "steps": steps}
    # reference: the minimum of var(phi) after its first maximum (the end of the acoustic transient)
    i_peak = next((i for i in range(1, len(var) - 1) if var[i] >= var[i - 1] and var[i] > var[i + 1]), None)
    if i_peak is None:
        return out | {"ref_index": None}
    i_ref = i_peak + int(np.argmin(var[i_peak:]))
    if i_ref == len(var) - 1:
        return out | {"ref_index": None, "peak_index": i_peak}
    target = 10.0 * var[i_ref]
    hit = np.nonzero(var[i_ref:] >= target)[0]
    out |= {"ref_index": i_ref, "peak_index": i_peak, "var_ref": var[i_ref], "t_ref_t0": tt[i_ref]}
    if hit.size == 0:
        return out | {"hit_index": None}
    j = i_ref + int(hit[0])
    # log-linear interpolation between frames j-1 and j for the time, the cost at frame j
    f = (math.log(target) - math.log(var[j - 1])) / (math.log(var[j]) - math.log(var[j - 1]))
    out |= {"hit_index": j, "t10_t0": float(tt[j - 1] + f * (tt[j] - tt[j - 1])), "wall10": float(walls[j]),
            "steps10": int(steps[j]), "contrast10": float(contrast[j]), "phi_ratio_note": "max/min phi at the frame"}
    return out


# ---------------------------------------------------------------------------------------------
def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="32^2 only, few sizes and repeats (CI smoke run)")
    ap.add_argument("--output", default="output/benchmarks")
    ap.add_argument("--baseline", default=None,
                    help=f"git revision of continuum/discretisation/hydro_kernels.py to time beside (full default {BASELINE}; "
                         "'none' to skip)")
    args = ap.parse_args(argv)
    pde.config["backend.numba.multithreading"] = "never"  # serial everywhere: P9 of the probe
    quick = args.quick
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    rev = args.baseline or (None if quick else BASELINE)
    baseline = load_baseline(rev) if rev and rev != "none" else None
    command = COMMAND + (" --quick" if quick else "") + (f" --baseline {rev}" if args.baseline else "")
    print(f"command: {command}")

    # -- hand kernel against the package: one step on a perturbed state
    check_scene = clustering_2d(cells=16, level="hydrodynamic")
    cpr = check_scene.build_hydro()
    data = perturbed_state(cpr)
    dt_check = 0.5 * _first_dt(HydroPDE(cpr), cpr.initial_state())
    diff = hand_vs_package(cpr, data, dt_check)
    print(f"hand kernel vs package, one step on a perturbed 16^2 state: max rel diff per variable {diff}")

    # -- 1. step cost
    sizes = [32] if quick else [64, 128, 256]
    repeats = 3 if quick else 5
    target = 0.03 if quick else 0.25
    rows = {k: [] for k in ("cells", "candidate", "ns_per_cell_step", "ratio_to_hand", "ratio_to_fused")}
    prof_rows = {k: [] for k in ("cells", "kernels", "part", "ns_per_cell_step")}
    for n in sizes:
        cands, pr, dt = step_candidates(n, baseline, rev)
        ns = time_steps(cands, n * n, repeats, target)
        for name, v in ns.items():
            rows["cells"].append(n * n)
            rows["candidate"].append(name)
            rows["ns_per_cell_step"].append(v)
            rows["ratio_to_hand"].append(v / ns["hand"])
            rows["ratio_to_fused"].append(v / ns["fused"])
        print(f"{n:4d}^2  " + "  ".join(f"{c} {v:7.1f} ns ({v / ns['hand']:.2f}x hand)" for c, v in ns.items()))
        mods = [("current", hk)] + ([(rev, baseline)] if baseline is not None else [])
        for label, mod in mods:
            parts = profile(pr, mod, reps=2 if quick else 3)
            for part, v in parts.items():
                prof_rows["cells"].append(n * n)
                prof_rows["kernels"].append(label)
                prof_rows["part"].append(part)
                prof_rows["ns_per_cell_step"].append(v)
            tot = sum(parts.values())
            print(f"       profile ({label}): " + ", ".join(f"{p} {v:.1f}" for p, v in parts.items())
                  + f"; sum {tot:.1f} ns/cell/step")
    write_csv(out / "hydro_step.csv", rows, comments=[
        command, f"hand vs package one step max rel diff {float(diff.max()):.3e}",
        "scene clustering_2d (model-i, constant e), fixed dt = half the start's adaptive step"])
    write_csv(out / "hydro_profile.csv", prof_rows, comments=[command])

    # -- 2a. shock tube
    st_rows = {k: [] for k in ("gamma", "cells", "l1_error", "wall_s", "steps", "order")}
    ns_st = [50, 100, 200] if quick else [50, 100, 200, 400, 800, 1600]
    for dim in (3, 2):
        shock_tube(dim, 20)  # compile
        errs = []
        for n in ns_st:
            e, w, st = shock_tube(dim, n)
            if not quick:
                w = min(w, shock_tube(dim, n)[1])
            order = math.log2(errs[-1] / e) if errs else float("nan")
            errs.append(e)
            for k, v in zip(st_rows, (1 + 2 / dim, n, e, w, st, order)):
                st_rows[k].append(v)
        print(f"shock tube gamma {1 + 2 / dim:.4g}: " + ", ".join(
            f"N {n}: L1 {e:.3e} ({w:.3f} s)" for n, e, w in zip(ns_st, errs, st_rows["wall_s"][-len(ns_st):]))
            + "; orders " + ", ".join(f"{o:.2f}" for o in st_rows["order"][-len(ns_st) + 1:]))
    write_csv(out / "hydro_shock_tube.csv", st_rows, comments=[command])

    # -- 2b. shear mode
    sm_rows = {k: [] for k in ("cells_x", "cfl", "rel_error", "wall_s", "steps", "measured", "theory")}
    grid_ns = [16, 32] if quick else [16, 32, 64, 128]
    cfls = [0.3] if quick else [0.15, 0.3, 0.6, 0.9]
    for n in grid_ns:
        for cfl in cfls:
            err, w, st, meas, th = shear_mode(n, cfl)
            for k, v in zip(sm_rows, (n, cfl, err, w, st, meas, th)):
                sm_rows[k].append(v)
            print(f"shear mode N {n:4d} cfl {cfl:.2f}: rel error {err:.2e}, {w:.3f} s, {st} steps")
    write_csv(out / "hydro_shear_mode.csv", sm_rows, comments=[command, "k = 0.6 k_shear (growing mode)"])

    # -- 3. clustering
    cl_sizes = [32] if quick else [128, 256]
    t_stop = 40.0
    cl_rows = {k: [] for k in ("cells", "t_ref_t0", "var_ref", "t10_t0", "steps10", "wall10_s",
                               "ns_per_cell_step", "contrast10")}
    runs = []
    for n in cl_sizes:
        r = clustering(n, t_stop, frames=80 if quick else 160)
        runs.append(r)
        if r.get("hit_index") is None:
            print(f"clustering {n}^2: variance did not grow tenfold after its reference by {t_stop} t0")
            continue
        nsc = 1e9 * r["wall10"] / r["steps10"] / (n * n)
        for k, v in zip(cl_rows, (n * n, r["t_ref_t0"], r["var_ref"], r["t10_t0"], r["steps10"], r["wall10"], nsc,
                                  r["contrast10"])):
            cl_rows[k].append(v)
        print(f"clustering {n}^2: reference var(phi) {r['var_ref']:.3e} at {r['t_ref_t0']:.2f} t0; tenfold at "
              f"{r['t10_t0']:.2f} t0 after {r['steps10']} steps, {r['wall10']:.1f} s wall ({nsc:.0f} ns/cell/step "
              f"with frames); max/min phi = {r['contrast10']:.3f}")
    write_csv(out / "hydro_clustering.csv", cl_rows, comments=[
        command, "reference: min of var(phi) after its first maximum (end of the acoustic transient)"])
    _plot(out / "hydro.png", rows, prof_rows, st_rows, sm_rows, runs)
    print(f"wrote {out}/hydro_*.csv and hydro.png")


def _plot(path, rows, prof, st, sm, runs):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(15, 8), layout="constrained")
    axs = fig.subplots(2, 3).ravel()
    cells = np.array(rows["cells"])
    cand = np.array(rows["candidate"])
    for name in dict.fromkeys(rows["candidate"]):
        sel = cand == name
        axs[0].loglog(cells[sel], np.array(rows["ns_per_cell_step"])[sel], "o-", label=name)
    axs[0].set(xlabel="cells", ylabel="ns per cell per step", title="step cost (clustering_2d)")
    pc = np.array(prof["cells"])
    big = pc.max()
    labels = [f"{p}\n({k})" for p, k, c in zip(prof["part"], prof["kernels"], pc) if c == big]
    vals = [v for v, c in zip(prof["ns_per_cell_step"], pc) if c == big]
    axs[1].barh(range(len(vals)), vals)
    axs[1].set_yticks(range(len(vals)), labels, fontsize=6)
    axs[1].set(xlabel="ns per cell per step", title=f"profile of the package's step ({int(big)} cells)")
    g = np.array(st["gamma"])
    for gam in dict.fromkeys(st["gamma"]):
        sel = g == gam
        axs[2].loglog(np.array(st["wall_s"])[sel], np.array(st["l1_error"])[sel], "o-", label=f"gamma {gam:.3g}")
    axs[2].set(xlabel="wall s", ylabel="L1 density error / rho_L", title="shock tube")
    c = np.array(sm["cfl"])
    for cf in dict.fromkeys(sm["cfl"]):
        sel = c == cf
        axs[3].loglog(np.array(sm["wall_s"])[sel], np.array(sm["rel_error"])[sel], "o-", label=f"cfl {cf}")
    axs[3].set(xlabel="wall s", ylabel="|rate / theory - 1|", title="shear mode (k = 0.6 k_shear)")
    for r in runs:
        axs[4].loglog(r["t_t0"][1:], r["var"][1:], label=f"{r['cells']} cells")
        if r.get("hit_index") is not None:
            axs[4].axhline(10 * r["var_ref"], ls=":", lw=0.8)
            axs[4].plot([r["t_ref_t0"]], [r["var_ref"]], "kv")
        axs[5].semilogx(r["t_t0"][1:], r["contrast"][1:], label=f"{r['cells']} cells")
    axs[4].set(xlabel="t / t0", ylabel="var(phi)", title="clustering_2d: variance of phi")
    axs[5].set(xlabel="t / t0", ylabel="max phi / min phi", title="clustering_2d: density contrast")
    for ax in axs:
        ax.grid(True, which="both", alpha=0.3)
        if ax is not axs[1]:
            ax.legend(fontsize=7)
    save_figure(fig, path)


if __name__ == "__main__":
    main()
