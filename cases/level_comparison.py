"""How far the conduction level (frozen phi, no flow) is from the hydrodynamic level, scene by scene.

Every inhomogeneous scene of cases.scenes runs at both levels with its default settings (grid,
time span, model); the table and the chart give, at the end of the run and over it, the relative
difference of the mass-weighted mean Theta_T and the largest pointwise relative difference of
Theta_T, with the hydrodynamic run's density contrast (max/min phi) and largest Mach number. A
difference of a few per cent or more means the frozen-phi model is not the right level for the
scene (docs/design.md section 2).

    python -m cases.level_comparison [--output output/level_comparison] [--scenes hot_spot column ...]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from cases._common import versions
from cases.scenes import SCENES
from continuum.io.files import prepare_output_dir, save_figure, write_csv, write_json

NAME = "level_comparison"
DEFAULT_SCENES = ("hot_spot", "steel_cell", "column", "box_3d", "hot_slab")


def compare(name):
    """Both levels of scene ``name``: a dict of times, curves and the difference measures."""
    out = {}
    for level in ("conduction", "hydrodynamic"):
        scene = SCENES[name](level=level)
        start = time.perf_counter()
        res, eq = scene.run_field(keep_snapshots=True)
        out[level] = (res, eq, time.perf_counter() - start)
    (rc, ec, wc), (rh, eh, wh) = out["conduction"], out["hydrodynamic"]
    tc, th = rc.stats["theta_t_mean_m2_s2"], rh.stats["theta_t_mean_m2_s2"]
    mean_diff = np.abs(tc / th - 1)
    # pointwise Theta_T at the frames both runs share (the same frame times)
    point = []
    for t in sorted(rc.snapshots):
        a = ec.snapshot_fields(rc.snapshots[t])["theta_t"]
        b = eh.snapshot_fields(rh.snapshots[t])["theta_t"]
        point.append(float(np.max(np.abs(a / b - 1))))
    phi_last = rh.snapshots[max(rh.snapshots)]["phi"]
    return {"t": rc.t, "conduction": tc, "hydrodynamic": th, "mean_diff": mean_diff,
            "point_diff": np.array(point), "phi_contrast": float(phi_last.max() / phi_last.min()),
            "mach_max": float(np.max(rh.stats["mach_max"])), "wall_s": (wc, wh)}


def main(argv=None):
    ap = argparse.ArgumentParser(prog=f"python -m cases.{NAME}", description=__doc__.split("\n\n")[0])
    ap.add_argument("--output", type=Path, default=Path("output") / NAME)
    ap.add_argument("--force", action="store_true")
    ap.add_argument("--scenes", nargs="+", default=list(DEFAULT_SCENES), choices=sorted(SCENES))
    args = ap.parse_args(argv)
    out = prepare_output_dir(args.output, force=args.force)
    rows = {k: [] for k in ("scene", "mean_theta_diff_end", "mean_theta_diff_max", "pointwise_theta_diff_max",
                            "phi_contrast_end", "mach_max", "wall_conduction_s", "wall_hydrodynamic_s")}
    fig = Figure(figsize=(6.5, 4.5), layout="constrained")
    ax = fig.subplots()
    for name in args.scenes:
        r = compare(name)
        for k, v in (("scene", name), ("mean_theta_diff_end", r["mean_diff"][-1]),
                     ("mean_theta_diff_max", r["mean_diff"].max()), ("pointwise_theta_diff_max", r["point_diff"].max()),
                     ("phi_contrast_end", r["phi_contrast"]), ("mach_max", r["mach_max"]),
                     ("wall_conduction_s", r["wall_s"][0]), ("wall_hydrodynamic_s", r["wall_s"][1])):
            rows[k].append(v)
        sel = r["t"] > 0
        ax.semilogy(r["t"][sel] / r["t"][-1], np.maximum(r["mean_diff"][sel], 1e-16), label=name)
        print(f"{name:12s} mean Theta_T off {100 * r['mean_diff'][-1]:.3g} % at t_end (max {100 * r['mean_diff'].max():.3g} %), "
              f"pointwise up to {100 * r['point_diff'].max():.3g} %; phi contrast {r['phi_contrast']:.3g}, "
              f"Mach {r['mach_max']:.2g}")
    ax.set_xlabel("t / t_end")
    ax.set_ylabel(r"|mean $\Theta_T$ (conduction) / (hydrodynamic) - 1|")
    ax.set_title("frozen-phi conduction level against the hydrodynamic level (default settings)", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, out / "level_comparison.png")
    write_csv(out / "level_comparison.csv", {k: np.asarray(v) for k, v in rows.items()},
              comments=["conduction level (frozen phi) against the hydrodynamic level, default scene settings"])
    write_json(out / "params.json", {"scenes": args.scenes, "versions": versions()})
    print(f"wrote {out}/level_comparison.png, level_comparison.csv, params.json")
    return 0


if __name__ == "__main__":
    from cases._common import cli

    cli(main)
