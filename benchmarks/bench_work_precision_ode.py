"""Work-precision chart of the homogeneous cooling ODE: error against wall time per scipy method.

    python benchmarks/bench_work_precision_ode.py [--quick] [--repeat 15] [--output output/benchmarks]

Scenes (the paper's steel monolayer, cases.scenes.make_model: e0 = 0.9, mu = 0.6,
beta0 = 0.1, phi = 0.2, Theta_T0 = 2.5e-3 m^2/s^2):
  (a) Model I, constant e   -- level 0 exists: Haff's closed form is the exact solution;
  (b) Model I, e(v)         -- level 1 (one ODE);
  (c) Model II, e(v)        -- level 1 (two ODEs, Theta_T and lam).
Each is integrated by ``continuum.homogeneous.cool(..., force_ode=True, method=M,
rtol=r, atol=ATOL_PER_RTOL * r)`` for M in RK45, DOP853, Radau, BDF, LSODA and
r = 1e-3, 1e-4, ..., 1e-12. The ODE's unknowns are u/u0 = (Theta_T0/Theta_T)^{1/2}
(>= 1) and lam (0.1-1), both of order one, so atol = 1e-3 rtol keeps the error control
relative.

Error (precise definition). Let t_100 = 18 / (B0 sqrt(Theta_T0)) be the time at which
Haff's law with the model's e0 coefficient B0 (the early-time rate, -dTheta_T/dt =
B0 Theta_T^{3/2}) has cooled the gas 100-fold, and t_end = 3 t_100 (the gas has then
cooled 784-fold at constant e, about 3000-fold with e(v)). The curve is evaluated at
t_k = 0 and 200 log-spaced times from 1e-4 t_end to t_end (``t_eval``), which covers the
curve up to and beyond the 100-fold cooling. The error of a run is

    E = max_k |Theta_T(t_k) - Theta_ref(t_k)| / Theta_ref(t_k),

the largest relative error of Theta_T anywhere on that curve. References: (a) Haff's
law Theta_0 / (1 + B sqrt(Theta_0) t / 2)^2 with the same float B, evaluated in 40-digit
decimal arithmetic, so the closed form's own ~1e-16 error is measured too; (b), (c)
DOP853 at rtol = 1e-13, atol = 1e-16, whose convergence is shown by its difference from
DOP853 at rtol = 1e-12 and from LSODA at rtol = 1e-13 (printed and in the CSV comments).
Errors below the reference's own accuracy are not meaningful.

Time: the wall time of the whole ``cool`` call (what a user pays), median of the
repeats, interleaved over all candidates of a scene (benchmarks/_bench.py), after one
untimed warm-up call each; nfev is the number of right-hand-side evaluations.

Writes work_precision_ode.csv (every point), work_precision_ode_summary.csv (fastest
method at E <= 1e-6 and <= 1e-9 per scene) and work_precision_ode.png under --output.
--quick: three tolerances and three repeats (well under 30 s).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

_HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(_HERE.parent))
sys.path.insert(0, str(_HERE))

from _bench import measure  # noqa: E402
from cases.scenes import make_model, monolayer  # noqa: E402
from continuum.homogeneous import cool  # noqa: E402
from continuum.io.files import save_figure, write_csv  # noqa: E402

PHI, THETA0 = 0.2, 2.5e-3
METHODS = ("RK45", "DOP853", "Radau", "BDF", "LSODA")
RTOLS_FULL = tuple(10.0 ** -k for k in range(3, 13))
RTOLS_QUICK = (1e-3, 1e-6, 1e-9)
ATOL_PER_RTOL = 1e-3
REF_RTOL = 1e-13
N_EVAL = 200
TARGETS = (1e-6, 1e-9)
ERROR_FLOOR = 1e-17  # plotted in place of an error of exactly zero
SCENES = (("a", "Model I, constant e", "model-i", "constant"),
          ("b", "Model I, e(v)", "model-i", "velocity"),
          ("c", "Model II, e(v)", "model-ii", "velocity"))


def e0_rate(model):
    """B0 of -dTheta_T/dt = B0 Theta_T^{3/2} with e = e0 (the early-time rate of e(v))."""
    ref = make_model(model.particles, _model_key(model), "constant")
    return -ref.rates(PHI, 1.0, ref.equilibrium_theta_r(1.0))[0]


def _model_key(model):
    return "model-ii" if model.carries_rotation else "model-i"


def curve(model):
    """(t_end, t_eval) of the error definition: t_end = 3 t_100, t_0 = 0 + 200 log-spaced times."""
    t100 = 18.0 / (e0_rate(model) * math.sqrt(THETA0))
    t_end = 3.0 * t100
    return t_end, t100, np.concatenate(([0.0], np.geomspace(1e-4 * t_end, t_end, N_EVAL)))


def haff_exact(b, t):
    """Haff's law in 40-digit decimal arithmetic with the float B (reference of scene a)."""
    from decimal import Decimal, localcontext

    with localcontext() as ctx:
        ctx.prec = 40
        th0, bb = Decimal(THETA0), Decimal(b)  # exact conversions of the floats
        c = bb * th0.sqrt() / 2
        return np.array([float(th0 / (1 + c * Decimal(float(tk))) ** 2) for tk in t])


def rel_error(theta, ref):
    return float(np.max(np.abs(theta - ref) / ref))


def run_scene(key, title, model_name, restitution, rtols, repeats):
    model = make_model(monolayer(), model_name, restitution)
    t_end, t100, t = curve(model)
    b = model.haff_coefficient(PHI)
    notes = []
    if b is not None:
        ref = haff_exact(b, t)
        ref_note = "Haff's law in 40-digit decimal arithmetic with the model's float B"
    else:
        ref = cool(model, PHI, THETA0, t_end, t_eval=t, force_ode=True, method="DOP853",
                   rtol=REF_RTOL, atol=ATOL_PER_RTOL * REF_RTOL).theta_t
        d12 = rel_error(cool(model, PHI, THETA0, t_end, t_eval=t, force_ode=True, method="DOP853",
                             rtol=1e-12, atol=ATOL_PER_RTOL * 1e-12).theta_t, ref)
        dls = rel_error(cool(model, PHI, THETA0, t_end, t_eval=t, force_ode=True, method="LSODA",
                             rtol=REF_RTOL, atol=ATOL_PER_RTOL * REF_RTOL).theta_t, ref)
        ref_note = f"DOP853 at rtol {REF_RTOL:g}, atol {ATOL_PER_RTOL * REF_RTOL:g}"
        notes.append(f"({key}) reference converged: max rel. difference to DOP853 at rtol 1e-12 = {d12:.2e}, "
                     f"to LSODA at rtol 1e-13 = {dls:.2e}")
    cooled = THETA0 / ref[-1]
    notes.insert(0, f"({key}) {title}: t_100 = {t100:.4g} s, t_end = {t_end:.4g} s, cooled {cooled:.0f}-fold "
                    f"at t_end; reference: {ref_note}")

    def candidate(method, rtol, force_ode=True):
        return lambda: cool(model, PHI, THETA0, t_end, t_eval=t, force_ode=force_ode, method=method,
                            rtol=rtol, atol=ATOL_PER_RTOL * rtol)

    funcs = {(m, r): candidate(m, r) for m in METHODS for r in rtols}
    if b is not None:
        funcs[("closed form", 0.0)] = candidate("DOP853", 1e-11, force_ode=False)
    timings = measure(funcs, repeats=repeats, warmup=1)
    rows = []
    for (m, r), tm in timings.items():
        res = tm.result
        rows.append({"scene": key, "method": m, "rtol": r, "atol": ATOL_PER_RTOL * r,
                     "error": rel_error(res.theta_t, ref), "median_s": tm.median, "min_s": tm.min,
                     "solver_s": res.info["wall_time_s"], "nfev": int(res.info.get("nfev", 0)),
                     "level": res.level, "repeats": len(tm.times)})
    return rows, notes


def fastest(rows, target):
    ok = [r for r in rows if r["error"] <= target]
    return min(ok, key=lambda r: r["median_s"]) if ok else None


COLORS = {"RK45": "tab:blue", "DOP853": "tab:orange", "Radau": "tab:green", "BDF": "tab:red",
          "LSODA": "tab:purple", "closed form": "black"}
MARKERS = {"RK45": "o", "DOP853": "s", "Radau": "^", "BDF": "v", "LSODA": "D", "closed form": "*"}


def plot(all_rows, path, repeats):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    fig, axes = plt.subplots(2, 3, figsize=(15, 9.5), sharey="row")
    for j, (key, title, _, _) in enumerate(SCENES):
        rows = [r for r in all_rows if r["scene"] == key]
        for row, xname, xlabel, scale in ((0, "median_s", "wall time of cool() [ms]", 1e3),
                                          (1, "nfev", "right-hand-side evaluations (nfev)", 1)):
            ax = axes[row, j]
            for m in METHODS + ("closed form",):
                pts = sorted((r for r in rows if r["method"] == m), key=lambda r: -r["rtol"])
                if not pts or (m == "closed form" and xname == "nfev"):
                    continue
                x = [max(r[xname], 1) * scale if xname == "nfev" else r[xname] * scale for r in pts]
                y = [max(r["error"], ERROR_FLOOR) for r in pts]
                ax.loglog(x, y, marker=MARKERS[m], color=COLORS[m], ms=11 if m == "closed form" else 5,
                          lw=1.2, ls="none" if m == "closed form" else "-",
                          label="Haff closed form (level 0)" if m == "closed form" else m)
                if m == "DOP853" and row == 0 and key != "a":
                    for r, xx, yy in zip(pts, x, y):
                        if math.log10(r["rtol"]) % 3 == 0:
                            ax.annotate(f"{r['rtol']:.0e}", (xx, yy), textcoords="offset points",
                                        xytext=(4, 4), fontsize=7, color=COLORS[m])
            for tgt in TARGETS:
                ax.axhline(tgt, color="grey", ls=":", lw=0.8)
            ax.grid(True, which="major", alpha=0.3)
            ax.set_xlabel(xlabel)
            if j == 0:
                ax.set_ylabel("max relative error of $\\Theta_T$")
            if row == 0:
                sub = ("\nu is linear in t: every method is exact to round-off" if key == "a" else "")
                ax.set_title(f"({key}) {title}{sub}", fontsize=11)
        for ax in axes[:, j]:  # at least two decades, labelled at the decades only
            lo, hi = ax.get_xlim()
            ax.set_xlim(min(lo, 10 ** math.floor(math.log10(lo))), max(hi, 10 ** math.ceil(math.log10(hi))))
            ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        axes[0, j].set_ylim(ERROR_FLOOR / 3, 1e-1)
        axes[1, j].set_ylim(ERROR_FLOOR / 3, 1e-1)
    axes[0, 0].legend(fontsize=8, loc="upper right")
    fig.suptitle("Homogeneous cooling ODE: work-precision (error over the curve to 3 t_100, beyond 100-fold "
                 f"cooling; median of {repeats} interleaved repeats; dotted: 1e-6, 1e-9; DOP853 labelled with rtol)",
                 fontsize=11)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="three tolerances, three repeats (< 30 s)")
    ap.add_argument("--repeat", type=int, default=None, help="timed repeats per point (default 15, quick 3)")
    ap.add_argument("--output", default="output/benchmarks")
    args = ap.parse_args(argv)
    repeats = args.repeat or (3 if args.quick else 15)
    rtols = RTOLS_QUICK if args.quick else RTOLS_FULL
    all_rows, notes = [], []
    for key, title, model_name, restitution in SCENES:
        rows, n = run_scene(key, title, model_name, restitution, rtols, repeats)
        all_rows += rows
        notes += n
    for line in notes:
        print(line)
    print(f"{'scene':5s} {'method':12s} {'rtol':>7s} {'error':>9s} {'median ms':>10s} {'nfev':>6s}")
    for r in all_rows:
        print(f"{r['scene']:5s} {r['method']:12s} {r['rtol']:7.0e} {r['error']:9.2e} "
              f"{1e3 * r['median_s']:10.3f} {r['nfev']:6d}")
    summary = {"scene": [], "target_error": [], "method": [], "rtol": [], "error": [], "median_s": [], "nfev": []}
    print("fastest at a given error:")
    for key, title, _, _ in SCENES:
        for tgt in TARGETS:
            best = fastest([r for r in all_rows if r["scene"] == key], tgt)
            if best is None:
                print(f"  ({key}) {title}: nothing reached {tgt:g}")
                continue
            for k in summary:
                summary[k].append(tgt if k == "target_error" else best[k])
            print(f"  ({key}) {title:20s} E <= {tgt:g}: {best['method']:11s} rtol {best['rtol']:.0e} "
                  f"E = {best['error']:.2e} {1e3 * best['median_s']:.3f} ms nfev {best['nfev']}")
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    cmd = "python benchmarks/bench_work_precision_ode.py" + (" --quick" if args.quick else "")
    comments = [cmd, "error = max_k |Theta_T(t_k) - Theta_ref(t_k)| / Theta_ref(t_k) over t_k = 0 and 200 "
                "log-spaced times in [1e-4, 1] t_end; t_end = 3 t_100 (see the script's docstring)",
                f"median_s: wall time of the cool() call, median of {repeats} interleaved repeats; "
                "solver_s: the solver part reported by cool (info wall_time_s); rtol 0 = closed form"] + notes
    cols = {k: [r[k] for r in all_rows] for k in ("scene", "method", "level", "rtol", "atol", "error", "median_s",
                                                    "min_s", "solver_s", "nfev", "repeats")}
    cols["method"] = [m.replace(" ", "_") for m in cols["method"]]
    write_csv(out / "work_precision_ode.csv", cols, comments=comments)
    summary["method"] = [m.replace(" ", "_") for m in summary["method"]]
    write_csv(out / "work_precision_ode_summary.csv", summary, comments=comments[:3])
    plot(all_rows, out / "work_precision_ode.png", repeats)
    for f in ("work_precision_ode.csv", "work_precision_ode_summary.csv", "work_precision_ode.png"):
        print(f"wrote {out / f}")
    return {"rows": all_rows, "notes": notes, "summary": summary}


if __name__ == "__main__":
    main()
