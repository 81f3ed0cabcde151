"""The amplification factor of one step of the hydrodynamic level about the homogeneous cooling
state: where its explicit step is stable, in the plane of its two Courant numbers (issue 25, item 3).

    OMP_WAIT_POLICY=passive python benchmarks/hydro_amplification.py [--quick] [--output docs/performance]

One fixed step of the solver "hydro" (SSP-RK2 with MC-limited HLL fluxes and the diffusive
fluxes inside the stages: ``diffusion="explicit"``, or the RKL2 split ``"sts"``) maps the state
U to S(U). About the uniform state at rest (3D spheres, phi = 0.05, e = 0.9, Garzo-Dufty
transport, Theta = 2.5e-3 m^2/s^2: tests/test_hydro_linear.py's gas) on a periodic 1D grid of
``CELLS`` cells, its Jacobian J = dS/dU is taken by forward differences, one column per
component and cell (each column scaled by the component's magnitude), and its spectral radius
max |lambda(J)| is the amplification of the fastest growing mode per step. The physical modes of
the cooling state grow too (the box's long waves are unstable: the clustering instability), by
exp(r dt); so the same radius is taken for a step of dt/8, whose Courant numbers are all below
0.15, and its eighth power, the physical amplification over dt, is the reference: a step whose
radius exceeds it by more than :data:`UNSTABLE` - 1 amplifies a numerical mode step after step.

The plane: x = dt amax (acoustic Courant number, amax = max sum_a (|u_a| + c)/h_a) and
y = dt dmax (diffusive Courant number, dmax = max 2 D_max sum_a 1/h_a^2), the two rates of
``HydroPDE.step_rates``. Both are set by the cell size h and dt (amax ~ 1/h, dmax ~ 1/h^2): each
point of the plane is the grid with h chosen for the ratio y/x and the dt that gives x.

Drawn over it: the line dt (amax + dmax) = 1, the package's explicit limits (the adaptive step's
cfl = 0.4 and cfl_diff/(amax + dmax) with cfl_diff = 0.8, continuum.discretisation.hydro_kernels.
step_length; the fixed step's refusal FIXED_STEP_FACTOR/(amax + dmax), HydroPDE.
explicit_step_limit), and the rules the package had before, min(cfl/amax, cfl_diff/dmax) and
FIXED_STEP_FACTOR/max(amax, dmax), whose corners lie outside the stable region.

Written atomically: <output>/hydro_amplification.csv (x, y, h, dt, radius per stepper) and
hydro_amplification.png. ``--plot-only``: the PNG again from the CSV. ``--quick``: a 3 x 3 plane of the explicit stepper to output/benchmarks/.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
for _p in (HERE, ROOT):
    if str(_p) not in sys.path:
        sys.path.insert(0, str(_p))

import pde  # noqa: E402

from closures import ClassicalKT, ConstantRestitution, Particles  # noqa: E402
from closures.transport import transport_for_model  # noqa: E402
from continuum.equations.hydro import HydroPDE, build_hydro_problem  # noqa: E402
from continuum.io.files import save_figure, write_csv  # noqa: E402
from continuum.steppers.hydro import HydroSolver  # noqa: E402

MODEL = ClassicalKT(Particles(3, 2e-3, 7800.0), ConstantRestitution(0.9))
PHI, THETA0 = 0.05, 2.5e-3
CELLS = 8
#: a radius this much above the physical amplification (module docstring) is a numerical instability
UNSTABLE = 1.001
#: the reference step's fraction of dt
REFERENCE = 8
X = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)
Y = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2)
#: the split stepper's coarser plane
X_STS, Y_STS = (0.2, 0.4, 0.6, 0.8, 1.0), (0.4, 0.8, 1.2, 2.0)


def problem(h):
    """The uniform gas at rest on CELLS periodic cells of size h [m], and its (amax, dmax) [1/s]."""
    grid = pde.CartesianGrid([[0.0, CELLS * h]], [CELLS], periodic=True)
    pr = build_hydro_problem(MODEL, grid, "periodic", PHI, THETA0, transport=transport_for_model(MODEL))
    eq = HydroPDE(pr)
    state = pr.initial_state()
    amax, dmax, _ = eq.step_rates(state, True)
    return eq, state, amax, dmax


def radius(eq, state, dt, diffusion):
    """max |lambda| of the Jacobian of one fixed step of length dt [s] about ``state``."""
    stepper = HydroSolver(eq, adaptive=False, diffusion=diffusion).make_stepper(state.copy(), dt=dt)
    base = np.array(state.data, float)
    scale = np.abs(base).reshape(base.shape[0], -1).max(axis=1)
    scale[scale == 0] = scale[0] * math.sqrt(THETA0)  # the momenta: m sqrt(Theta)

    def step(data):
        st = state.copy()
        st.data[...] = data
        stepper(st, 0.0, dt)
        return np.array(st.data, float)

    f0 = step(base)
    norm = np.repeat(scale, CELLS)
    cols = []
    for c in range(base.shape[0]):
        for i in range(CELLS):
            d = base.copy()
            d[c, i] += 1e-7 * scale[c]
            cols.append((step(d) - f0).ravel() / (1e-7 * norm))
    return float(np.max(np.abs(np.linalg.eigvals(np.array(cols).T))))


def plane(xs, ys, steppers):
    """One row per (x, y): h, dt, and per stepper the radius and the physical amplification."""
    _, _, a0, d0 = problem(1e-3)
    rows = []
    for y in ys:
        for x in xs:
            h = 1e-3 * (d0 / a0) * x / y  # dmax/amax = (d0/a0) (h0/h) = y/x
            eq, state, amax, dmax = problem(h)
            dt = x / amax
            row = {"dt_amax": x, "dt_dmax": dt * dmax, "h_m": h, "dt_s": dt}
            for s in steppers:
                row[f"radius_{s}"] = radius(eq, state, dt, s)
                row[f"physical_{s}"] = radius(eq, state, dt / REFERENCE, s) ** REFERENCE
            rows.append(row)
            print(" ".join(f"{k}={v:.6g}" for k, v in row.items()), flush=True)
    return rows


def chart(rows, steppers, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(steppers), figsize=(5.6 * len(steppers), 5.6), squeeze=False)
    for ax, s in zip(axes[0], steppers):
        rows_s = [r for r in rows if f"radius_{s}" in r]
        xs = np.array([r["dt_amax"] for r in rows_s])
        ys = np.array([r["dt_dmax"] for r in rows_s])
        rad = np.array([r[f"radius_{s}"] / max(1.0, r[f"physical_{s}"]) for r in rows_s])
        bad = rad > UNSTABLE
        sc = ax.scatter(xs, ys, c=np.log10(np.maximum(rad - 1.0, 1e-6)), cmap="viridis", vmin=-6, vmax=0.5,
                        marker="s", s=110)
        ax.scatter(xs[bad], ys[bad], facecolors="none", edgecolors="r", marker="s", s=150, lw=1.5,
                   label=f"unstable (radius > {UNSTABLE})")
        t = np.linspace(0, 1.05, 50)
        if s == "explicit":
            ax.plot(t, 1.0 - t, "k--", lw=1, label="dt (amax + dmax) = 1")
            ax.plot(t[t <= 0.4], 0.8 - t[t <= 0.4], "b-", lw=2, label="adaptive: cfl 0.4, 0.8/(amax + dmax)")
            ax.plot(t, 0.9 - t, "c-", lw=1.5, label="fixed dt refused above 0.9/(amax + dmax)")
            ax.plot([0.0, 0.4, 0.4], [0.8, 0.8, 0.0], "m:", lw=2, label="former adaptive min(0.4/amax, 0.8/dmax)")
            ax.plot([0.0, 0.9, 0.9], [0.9, 0.9, 0.0], color="0.5", ls=":", lw=1.5,
                    label="former fixed-dt refusal 0.9/max(amax, dmax)")
        ax.set_xlim(0, 1.05)
        ax.set_ylim(0, 1.25 if s == "explicit" else 2.1)
        ax.set_xlabel("dt amax (acoustic Courant number)")
        ax.set_ylabel("dt dmax (diffusive Courant number)")
        ax.set_title(f'diffusion="{s}": log10(radius/physical - 1)', fontsize=10)
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2)
        fig.colorbar(sc, ax=ax)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--output", type=Path, default=None)
    ap.add_argument("--plot-only", action="store_true", help="redraw the PNG from the CSV")
    a = ap.parse_args(argv)
    out = a.output or (ROOT / "output" / "benchmarks" if a.quick else ROOT / "docs" / "performance")
    out.mkdir(parents=True, exist_ok=True)
    steppers = ("explicit",) if a.quick else ("explicit", "sts")
    if a.plot_only:
        table = np.genfromtxt(out / "hydro_amplification.csv", delimiter=",", names=True, skip_header=2)
        rows = [{k: float(r[k]) for k in table.dtype.names if np.isfinite(r[k])} for r in table]
        chart(rows, steppers, out / "hydro_amplification.png")
        return rows
    if a.quick:
        rows = plane((0.1, 0.5, 0.9), (0.2, 0.6, 1.0), steppers)
    else:
        rows = plane(X, Y, ("explicit",)) + plane(X_STS, Y_STS, ("sts",))
    keys = list(dict.fromkeys(k for r in rows for k in r))
    write_csv(out / "hydro_amplification.csv", {k: [r.get(k, math.nan) for r in rows] for k in keys},
              comments=[f"python benchmarks/hydro_amplification.py{' --quick' if a.quick else ''}",
                        f"{CELLS} periodic cells, 3D spheres phi {PHI}, e 0.9, Garzo-Dufty, Theta {THETA0} m^2/s^2"])
    chart(rows, steppers, out / "hydro_amplification.png")
    print(f"wrote {out / 'hydro_amplification.csv'} and .png")
    return rows


if __name__ == "__main__":
    main()
