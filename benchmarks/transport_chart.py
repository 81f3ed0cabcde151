"""Chart: the spatial Enskog DSMC against each transport family (issue 27 item 5), from the CSVs.

Run from the repository root (no DSMC; the CSVs are written by the drivers named below):
    python benchmarks/transport_chart.py [--png docs/transport_families_chart.png]

Three rows of panels, each family (closures.transport.THEORIES: Lun et al. 1984 / Enskog disks,
Garzo & Dufty 1999 = the default, its modified Sonine approximation) in its own colour:
- shear wave (benchmarks/transport_families.py, docs/transport_families.csv): the DSMC viscous
  rate nu k^2 over each family's, with the DSMC's 2 standard errors, against e at phi = 0.1 and
  against phi at e = 0.8, in 3D and 2D; grey crosses: the elastic control (DSMC over Enskog at
  e = 1 in the same box), the box's own bias;
- heat mode (benchmarks/transport_heat_mode.py, docs/transport_families_heat.csv): the DSMC rate
  of each family's heat-mode projection (open points) and the family's lambda_h (lines; against
  phi dashes at each point's own box), both over the elastic Enskog rate |lambda_h(e = 1)| in the
  same box, against e and phi as above;
- critical sizes of the homogeneous cooling state (3D; benchmarks/transport_critical_sizes.py,
  docs/transport_families_critical.csv): the DSMC crossings (shear filled, heat open: the GD
  projection) and each family's closures.stability.critical_lengths (shear solid, heat dashed; GD
  without its mu term dotted), in mean free paths and over Garzo-Dufty's own L_c, against e at
  phi = 0.1 and against phi at e = 0.7.

Rows used: N = 100000, the default cells and step (transport_families.DEFAULTS), the default
start-up (heat: 8 collisions per particle, 1.5 e-folds), and the campaign box CAMPAIGN_BOX (20 l;
at phi = 0.3 the larger box that keeps k sigma <= 0.66, docs/transport_families.md).
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from closures import ClassicalKT, ConstantRestitution  # noqa: E402
from closures.scales import mean_free_path  # noqa: E402
from closures.stability import critical_lengths  # noqa: E402
from closures.transport import transport_for_model  # noqa: E402
from transport_families import DEFAULTS, particles, theory  # noqa: E402
from transport_heat_mode import heat_theory  # noqa: E402

#: (dim, phi) -> the campaign's box in mean free paths (default 20)
CAMPAIGN_BOX = {(3, 0.3): 60.0, (2, 0.3): 40.0}
#: family -> (CSV key, colour, marker, label)
STYLE = {"lun": ("lun", "C0", "s", "Lun et al. (3D) / Enskog disks (2D)"),
         "garzo-dufty": ("garzo_dufty", "C3", "o", "Garzo & Dufty 1999 (default)"),
         "garzo-dufty-msa": ("garzo_dufty_msa", "C2", "^", "Garzo-Dufty, modified Sonine")}
OFFSET = {"lun": -1, "garzo-dufty": 0, "garzo-dufty-msa": 1}  # the families' points side by side


def box_of(dim, phi):
    return CAMPAIGN_BOX.get((dim, round(phi, 6)), 20.0)


def _read(path):
    with Path(path).open() as fh:
        return list(csv.DictReader(fh))


def _num(r, k):
    v = r.get(k, "")
    return float(v) if v not in ("", None) else float("nan")


def campaign_rows(path, heat=False):
    """{(dim, phi, e): row} of the campaign rows (module docstring)."""
    out = {}
    for r in _read(path):
        d, phi, e, box = int(r["dim"]), float(r["phi"]), float(r["e"]), float(r["box_mfp"])
        if int(r["n_particles"]) != 100_000 or box != box_of(d, phi):
            continue
        if heat:
            if float(r.get("skip") or 8) != 8.0 or float(r.get("efolds") or 1.5) != 1.5:
                continue
        elif not all(float(r.get(k) or v) == v for k, v in DEFAULTS.items()):
            continue
        out[(d, phi, e)] = r
    return out


def shear_panel(ax, rows, dim, *, vary, fixed):
    """DSMC/family of nu k^2 against ``vary`` ("e" at phi = ``fixed`` or "phi" at e = ``fixed``)."""
    pts = sorted((k, r) for k, r in rows.items() if k[0] == dim and
                 (k[1] == fixed if vary == "e" else k[2] == fixed))
    xs = [k[2] if vary == "e" else k[1] for k, _ in pts]
    step = 0.006 if vary == "e" else 0.04  # side-by-side offsets (log axis for phi)
    # each family's nu k^2 from closures (the CSV's rows before the MSA family have no MSA column)
    pred = [theory(k[0], k[2], k[1], float(r["box_mfp"]))[0] for k, r in pts]
    for fam, (key, col, mk, lab) in STYLE.items():
        x = [v + OFFSET[fam] * step if vary == "e" else v * math.exp(OFFSET[fam] * step) for v in xs]
        y = [_num(r, "visc_dsmc") / p[fam][0] for (_, r), p in zip(pts, pred)]
        err = [2 * _num(r, "visc_dsmc_se") / p[fam][0] for (_, r), p in zip(pts, pred)]
        keep = [i for i, (k, _) in enumerate(pts) if k[2] < 1.0]
        ax.errorbar([x[i] for i in keep], [y[i] for i in keep], yerr=[err[i] for i in keep], fmt=mk, color=col,
                    ms=4, capsize=2, lw=1, label=lab)
    if vary == "phi":  # the elastic control at each phi
        ctrl = {k[1]: r for k, r in rows.items() if k[0] == dim and k[2] == 1.0}
        cx = sorted(ctrl)
        ax.errorbar(cx, [_num(ctrl[p], "ratio_lun") for p in cx], yerr=[2 * _num(ctrl[p], "ratio_lun_se") for p in cx],
                    fmt="x", color="0.4", ms=5, capsize=2, lw=1, label="elastic control (e = 1)")
    else:
        el = [(k, r) for k, r in pts if k[2] == 1.0]
        ax.errorbar([k[2] for k, _ in el], [_num(r, "ratio_lun") for _, r in el],
                    yerr=[2 * _num(r, "ratio_lun_se") for _, r in el], fmt="x", color="0.4", ms=5, capsize=2, lw=1,
                    label="elastic control (e = 1)")
    ax.axhline(1.0, color="k", lw=0.6)
    _axes(ax, dim, vary, fixed, "shear: nu k^2 DSMC / family")


def heat_curve(dim, phi, box, egrid):
    """{family: lambda_h(e)/|lambda_h(e = 1)|} on ``egrid`` at (dim, phi, box) (with mu)."""
    ref = abs(heat_theory(dim, 1.0, phi, box)[0]["lun"][0])
    th = [heat_theory(dim, e, phi, box)[0] for e in egrid]
    return {fam: np.array([t[STYLE[fam][0]][0] for t in th]) / ref for fam in STYLE}


def heat_panel(ax, rows, dim, *, vary, fixed):
    """The heat-mode rates over the elastic Enskog rate: DSMC projections (points), families (lines)."""
    pts = sorted((k, r) for k, r in rows.items() if k[0] == dim and
                 (k[1] == fixed if vary == "e" else k[2] == fixed))
    xs = [k[2] if vary == "e" else k[1] for k, _ in pts]
    refs = [abs(heat_theory(dim, 1.0, k[1], box_of(dim, k[1]))[0]["lun"][0]) for k, _ in pts]
    if vary == "e":
        egrid = np.linspace(0.5, 1.0, 26)
        curves = heat_curve(dim, fixed, box_of(dim, fixed), egrid)
        for fam, (key, col, mk, lab) in STYLE.items():
            ax.plot(egrid, curves[fam], color=col, lw=1.2)
    else:  # each phi at its own box: the families' values at the measured points (dashes), joined where L = 20 l
        for fam, (key, col, mk, lab) in STYLE.items():
            y = [_num(r, f"lambda_h_{key}") / ref for (_, r), ref in zip(pts, refs)]
            ax.plot(xs, y, "_", color=col, ms=14, mew=2)
            same = [i for i, (k, _) in enumerate(pts) if box_of(dim, k[1]) == 20.0]
            ax.plot([xs[i] for i in same], [y[i] for i in same], color=col, lw=0.8, alpha=0.6)
    step = 0.006 if vary == "e" else 0.04
    for fam, (key, col, mk, lab) in STYLE.items():
        x = [v + OFFSET[fam] * step if vary == "e" else v * math.exp(OFFSET[fam] * step) for v in xs]
        y = [_num(r, f"lambda_dsmc_proj_{key}") / ref for (_, r), ref in zip(pts, refs)]
        err = [2 * _num(r, f"lambda_dsmc_proj_{key}_se") / ref for (_, r), ref in zip(pts, refs)]
        ax.errorbar(x, y, yerr=err, fmt=mk, color=col, mfc="none", ms=4, capsize=2, lw=1)
    ax.axhline(0.0, color="k", lw=0.6)
    _axes(ax, dim, vary, fixed, "heat: lambda_h / |elastic lambda_h|")


def _axes(ax, dim, vary, fixed, ylabel):
    if vary == "e":
        ax.set_xlabel("restitution e")
        ax.set_title(f"{dim}D, phi = {fixed:g}, L = {box_of(dim, fixed):g} l", fontsize=9)
    else:
        ax.set_xscale("log")
        ax.set_xlabel("solid fraction phi (L = 20 l; 60 l (3D), 40 l (2D) at 0.3)")
        ax.set_title(f"{dim}D, e = {fixed:g}", fontsize=9)
        ax.set_xticks([0.01, 0.02, 0.05, 0.1, 0.2, 0.3])
        ax.set_xticklabels(["0.01", "0.02", "0.05", "0.1", "0.2", "0.3"])
    ax.set_ylabel(ylabel, fontsize=8)
    ax.tick_params(labelsize=8)
    ax.grid(alpha=0.3)


def theory_lengths(dim, phi, e):
    """{family: (shear, heat) L_c [l]} and GD without mu's heat L_c [l]."""
    model = ClassicalKT(particles(dim), ConstantRestitution(e))
    lam = mean_free_path(model, phi)
    out = {fam: [v / lam for v in critical_lengths(model, transport_for_model(model, theory=fam), phi)]
           for fam in STYLE}
    nomu = critical_lengths(model, transport_for_model(model, theory="garzo-dufty"), phi, mu=False)[1] / lam
    return out, nomu


def critical_panel(ax, crit, *, vary, fixed, dim=3, relative=False):
    """L_c [l] against e (at phi = ``fixed``) or phi (at e = ``fixed``): DSMC crossings and each
    family's curves; ``relative``: everything over Garzo-Dufty's own L_c (shear over shear, heat over
    heat), where the families' differences show."""
    grid = np.linspace(0.5, 0.95, 19) if vary == "e" else np.geomspace(0.01, 0.3, 16)
    th = [theory_lengths(dim, fixed, g) if vary == "e" else theory_lengths(dim, g, fixed) for g in grid]
    ref = [(t[0]["garzo-dufty"] if relative else (1.0, 1.0)) for t in th]
    for fam, (key, col, mk, lab) in STYLE.items():
        ax.plot(grid, [t[0][fam][0] / r[0] for t, r in zip(th, ref)], color=col, lw=1.3)
        ax.plot(grid, [t[0][fam][1] / r[1] for t, r in zip(th, ref)], color=col, lw=1.3, ls="--")
    ax.plot(grid, [t[1] / r[1] for t, r in zip(th, ref)], color="C3", lw=1.0, ls=":", label="GD without mu (heat)")
    sel = [r for r in crit if int(r["dim"]) == dim and
           (float(r["phi"]) == fixed if vary == "e" else float(r["e"]) == fixed)]
    x = lambda r: float(r["e"] if vary == "e" else r["phi"])  # noqa: E731
    for mode, proj, mfc, lab in (("shear", "", "k", "DSMC shear crossing"),
                                 ("heat", "garzo_dufty", "none", "DSMC heat crossing (GD projection)")):
        pts = [r for r in sel if r["mode"] == mode and r["projection"] == proj]
        i = 0 if mode == "shear" else 1
        den = [(_gd_length(dim, r)[i] if relative else 1.0) for r in pts]
        ax.errorbar([x(r) for r in pts], [float(r["lc_dsmc"]) / d for r, d in zip(pts, den)],
                    yerr=[2 * float(r["lc_dsmc_se"]) / d for r, d in zip(pts, den)],
                    fmt="o", color="k", mfc=mfc, ms=5, capsize=2, label=lab)
    where = f"phi = {fixed:g}" if vary == "e" else f"e = {fixed:g}"
    if relative:
        ax.axhline(1.0, color="k", lw=0.6)
        ax.set_ylabel("L_c / L_c of Garzo-Dufty (solid shear, dashed heat)", fontsize=8)
        ax.set_title(f"{dim}D critical sizes over Garzo-Dufty's, {where}", fontsize=9)
    else:
        from matplotlib.ticker import NullFormatter, ScalarFormatter

        ax.set_yscale("log")
        ax.set_yticks([15, 20, 30, 40, 60, 80])
        ax.yaxis.set_major_formatter(ScalarFormatter())
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.set_ylabel("critical size L_c / l (solid shear, dashed heat)", fontsize=8)
        ax.set_title(f"{dim}D critical sizes of the HCS, {where}", fontsize=9)
        ax.legend(fontsize=7, loc="upper left")
    if vary == "e":
        ax.set_xlabel("restitution e")
    else:
        ax.set_xscale("log")
        ax.set_xlabel("solid fraction phi")
        ax.set_xticks([0.01, 0.02, 0.05, 0.1, 0.2, 0.3])
        ax.set_xticklabels(["0.01", "0.02", "0.05", "0.1", "0.2", "0.3"])
    ax.tick_params(labelsize=8)
    ax.grid(alpha=0.3, which="both")


def _gd_length(dim, r):
    """Garzo-Dufty's (shear, heat) L_c [l] at a critical-size row's (phi, e)."""
    return theory_lengths(dim, float(r["phi"]), float(r["e"]))[0]["garzo-dufty"]


def chart(shear_csv, heat_csv, crit_csv, png):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shear, heat, crit = campaign_rows(shear_csv), campaign_rows(heat_csv, heat=True), _read(crit_csv)
    fig = plt.figure(figsize=(17, 12))
    gs = fig.add_gridspec(3, 4, hspace=0.38, wspace=0.3, top=0.93)
    for j, (dim, vary, fixed) in enumerate(((3, "e", 0.1), (3, "phi", 0.8), (2, "e", 0.1), (2, "phi", 0.8))):
        shear_panel(fig.add_subplot(gs[0, j]), shear, dim, vary=vary, fixed=fixed)
        heat_panel(fig.add_subplot(gs[1, j]), heat, dim, vary=vary, fixed=fixed)
    critical_panel(fig.add_subplot(gs[2, 0]), crit, vary="e", fixed=0.1)
    critical_panel(fig.add_subplot(gs[2, 1]), crit, vary="e", fixed=0.1, relative=True)
    critical_panel(fig.add_subplot(gs[2, 2]), crit, vary="phi", fixed=0.7)
    critical_panel(fig.add_subplot(gs[2, 3]), crit, vary="phi", fixed=0.7, relative=True)
    handles, labels = fig.axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", ncol=4, fontsize=9, bbox_to_anchor=(0.5, 0.985))
    fig.text(0.5, 0.995, "Spatial Enskog DSMC of a freely cooling gas against each transport family "
             "(error bars: 2 DSMC standard errors; heat: open points DSMC projections, lines theory)",
             ha="center", fontsize=10)
    fig.savefig(png, dpi=90, bbox_inches="tight")
    print(f"wrote {png}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shear-csv", default="docs/transport_families.csv")
    ap.add_argument("--heat-csv", default="docs/transport_families_heat.csv")
    ap.add_argument("--critical-csv", default="docs/transport_families_critical.csv")
    ap.add_argument("--png", default="docs/transport_families_chart.png")
    a = ap.parse_args(argv)
    chart(a.shear_csv, a.heat_csv, a.critical_csv, a.png)


if __name__ == "__main__":
    main()
