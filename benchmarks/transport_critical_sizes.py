"""Benchmark: the shear and heat critical sizes of the homogeneous cooling state from the spatial DSMC.

Run from the repository root (the DSMC rows first, one process at a time, then the analysis):
    for L in 16 18 20 22; do python benchmarks/transport_families.py --dim 3 --phi 0.1 --e 0.7 --box $L --seeds 16; done
    for L in 24 28 32 36; do python benchmarks/transport_heat_mode.py --dim 3 --phi 0.1 --e 0.7 --box $L --seeds 16; done
    python benchmarks/transport_critical_sizes.py [--dim 3 --phi 0.1 --e 0.7]
        [--shear-boxes 16 18 20 22] [--heat-boxes ...] [--csv docs/transport_families_critical.csv]
    python benchmarks/transport_critical_sizes.py --table      # the CSV as a markdown table

The rows of one (dim, phi, e) replace that point's rows in the CSV; the other points' rows are kept
as they are.

The shear rows (docs/transport_families.csv) give the HCS relative rate lambda of a transverse
wave, the heat rows (docs/transport_families_heat.csv) the rate of each family's heat-mode
projection, at several box lengths L (k = 2 pi/L). The critical size is where lambda = 0. Both
rates are close to linear in k^2 near it (shear exactly: lambda = zeta_hat/2 - nu_hat k^2), so a
least-squares line lambda = a + b k^2 through the rows, weighted by their standard errors, gives
k_c^2 = -a/b and L_c = 2 pi/k_c; its standard error by propagating the fit's covariance, and the
line's chi^2 (len(boxes) - 2 degrees of freedom). The same
line through each family's own lambda at the same boxes gives an interpolated L_c next to the
exact closures.stability.critical_lengths: their difference is the interpolation's bias.
Lengths are in mean free paths l (closures.scales.mean_free_path).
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
from transport_families import DEFAULTS, line_end, particles  # noqa: E402
from transport_heat_mode import VARIANTS  # noqa: E402


def crossing(box, lam, se):
    """(L_c, its standard error [same unit as box], chi^2 of the line) of the weighted line
    lambda = a + b k^2, k = 2 pi/box."""
    k2 = (2.0 * math.pi / np.asarray(box, float)) ** 2
    w = 1.0 / np.asarray(se, float) ** 2
    a_mat = np.stack([np.ones_like(k2), k2], axis=1)
    cov = np.linalg.inv(a_mat.T @ (a_mat * w[:, None]))
    a, b = cov @ (a_mat.T @ (w * np.asarray(lam, float)))
    kc2 = -a / b
    grad = np.array([-1.0 / b, a / b ** 2])  # d kc2 / d (a, b)
    kc2_se = math.sqrt(grad @ cov @ grad)
    lc = 2.0 * math.pi / math.sqrt(kc2)
    chi2 = float(np.sum(w * (np.asarray(lam, float) - a - b * k2) ** 2))
    return lc, 0.5 * lc * kc2_se / kc2, chi2


def _rows(path, dim, phi, e, extra=lambda r: True):
    with Path(path).open() as fh:
        return sorted((r for r in csv.DictReader(fh) if int(r["dim"]) == dim and float(r["phi"]) == phi
                       and float(r["e"]) == e and extra(r)), key=lambda r: float(r["box_mfp"]))


def analyse(dim, phi, e, shear_csv, heat_csv, shear_boxes=None, heat_boxes=None):
    """The rows of (dim, phi, e): the line through the rows at every measured box, or only at
    ``shear_boxes`` / ``heat_boxes`` [l] where given."""
    model = ClassicalKT(particles(dim), ConstantRestitution(e))
    lmfp = mean_free_path(model, phi)
    exact = {fam: [v / lmfp for v in critical_lengths(model, transport_for_model(model, theory=fam), phi)]
             for fam in ("lun", "garzo-dufty", "garzo-dufty-msa")}
    exact["garzo-dufty-no-mu"] = [v / lmfp for v in critical_lengths(
        model, transport_for_model(model, theory="garzo-dufty"), phi, mu=False)]
    out = []
    sh = _rows(shear_csv, dim, phi, e, lambda r: all(float(r.get(k) or v) == v for k, v in DEFAULTS.items())
               and int(r["n_particles"]) == 100_000 and (shear_boxes is None or float(r["box_mfp"]) in shear_boxes))
    if len(sh) >= 2:
        box = [float(r["box_mfp"]) for r in sh]
        se = [float(r["lambda_dsmc_se"]) for r in sh]
        lc, lc_se, chi2 = crossing(box, [float(r["lambda_dsmc"]) for r in sh], se)
        row = {"mode": "shear", "dim": dim, "phi": phi, "e": e, "boxes": " ".join(f"{b:g}" for b in box),
               "projection": "", "lc_dsmc": lc, "lc_dsmc_se": lc_se, "chi2": chi2}
        for fam in ("lun", "garzo-dufty"):
            key = fam.replace("-", "_")
            row[f"lc_{key}"] = exact[fam][0]
            row[f"lc_{key}_interp"] = crossing(box, [float(r[f"lambda_{key}"]) for r in sh], se)[0]
        out.append(row)
    he = _rows(heat_csv, dim, phi, e, lambda r: float(r.get("skip") or 8) == 8.0 and float(r.get("efolds") or 1.5) == 1.5
               and int(r["n_particles"]) == 100_000 and (heat_boxes is None or float(r["box_mfp"]) in heat_boxes))
    if len(he) >= 2:
        box = [float(r["box_mfp"]) for r in he]
        for name, fam, mu in VARIANTS:
            if any(not r.get(f"lambda_dsmc_proj_{name}") for r in he):
                continue  # rows measured before this variant was added
            se = [float(r[f"lambda_dsmc_proj_{name}_se"]) for r in he]
            lc, lc_se, chi2 = crossing(box, [float(r[f"lambda_dsmc_proj_{name}"]) for r in he], se)
            lc_int = crossing(box, [float(r[f"lambda_h_{name}"]) for r in he], se)[0]
            ex = exact[fam if mu else "garzo-dufty-no-mu"][1]
            row = {"mode": "heat", "dim": dim, "phi": phi, "e": e, "boxes": " ".join(f"{b:g}" for b in box),
                   "projection": name, "lc_dsmc": lc, "lc_dsmc_se": lc_se, "chi2": chi2}
            for f2 in ("lun", "garzo-dufty"):
                key = f2.replace("-", "_")
                row[f"lc_{key}"] = exact[f2][1]
                row[f"lc_{key}_interp"] = lc_int if (f2 == fam and mu) else float("nan")
            row["lc_own"] = ex
            row["lc_own_interp"] = lc_int
            out.append(row)
    return out


def table(path):
    """The CSV as the markdown table of docs/transport_families.md: per point and mode the DSMC
    crossing (heat: on Garzo-Dufty's projection; the other projections cross within 0.1 l) against
    each family's exact L_c (closures.stability.critical_lengths; the MSA's and GD-without-mu's
    from closures where the CSV has no column for them)."""
    with Path(path).open() as fh:
        rows = [r for r in csv.DictReader(fh) if r["mode"] == "shear" or r["projection"] == "garzo_dufty"]
    print("| mode | D | phi | e | boxes [l] | DSMC L_c [l] | chi^2 (dof) | Lun | GD | MSA | GD without mu | "
          "DSMC/Lun | DSMC/GD | DSMC/MSA |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        dim, phi, e = int(r["dim"]), float(r["phi"]), float(r["e"])
        model = ClassicalKT(particles(dim), ConstantRestitution(e))
        lmfp = mean_free_path(model, phi)
        i = 0 if r["mode"] == "shear" else 1
        msa = critical_lengths(model, transport_for_model(model, theory="garzo-dufty-msa"), phi)[i] / lmfp
        nomu = critical_lengths(model, transport_for_model(model, theory="garzo-dufty"), phi, mu=False)[i] / lmfp
        lc, lun, gd = float(r["lc_dsmc"]), float(r["lc_lun"]), float(r["lc_garzo_dufty"])
        nomu_cell = f"{nomu:.2f}" if i else "-"  # mu acts on the heat mode only
        print(f"| {r['mode']} | {dim} | {phi:g} | {e:g} | {r['boxes']} | {lc:.2f} +- {float(r['lc_dsmc_se']):.2f} | "
              f"{float(r['chi2']):.1f} ({len(r['boxes'].split()) - 2}) | {lun:.2f} | {gd:.2f} | {msa:.2f} | "
              f"{nomu_cell} | {lc / lun:.3f} | {lc / gd:.3f} | {lc / msa:.3f} |")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dim", type=int, default=3)
    ap.add_argument("--phi", type=float, default=0.1)
    ap.add_argument("--e", type=float, default=0.7)
    ap.add_argument("--shear-csv", default="docs/transport_families.csv")
    ap.add_argument("--heat-csv", default="docs/transport_families_heat.csv")
    ap.add_argument("--csv", default="docs/transport_families_critical.csv")
    ap.add_argument("--shear-boxes", type=float, nargs="+", help="only these boxes [l] (default: every measured one)")
    ap.add_argument("--heat-boxes", type=float, nargs="+", help="only these boxes [l] (default: every measured one)")
    ap.add_argument("--table", action="store_true", help="print the CSV as a markdown table and stop")
    a = ap.parse_args(argv)
    if a.table:
        return table(Path(a.csv))
    rows = analyse(a.dim, a.phi, a.e, a.shear_csv, a.heat_csv, a.shear_boxes, a.heat_boxes)
    for r in rows:
        print(f"{r['mode']} {r['projection']}: L_c DSMC {r['lc_dsmc']:.3f} +- {r['lc_dsmc_se']:.3f} l (boxes {r['boxes']}, "
              f"chi^2 {r['chi2']:.2f}); "
              f"Lun {r['lc_lun']:.3f} (line {r['lc_lun_interp']:.3f}), GD {r['lc_garzo_dufty']:.3f} "
              f"(line {r['lc_garzo_dufty_interp']:.3f})" + (f"; own {r['lc_own']:.3f}" if "lc_own" in r else ""))
    merge_points(Path(a.csv), rows, (a.dim, a.phi, a.e))


def merge_points(path, rows, point):
    """Write ``rows`` (the analysis of ``point`` = (dim, phi, e)) into the CSV at ``path``: its rows of
    that point are replaced, the others kept as read; sorted by (dim, phi, e), shear before heat."""
    old, fields = [], []
    if path.exists():
        with path.open() as fh:
            rd = csv.DictReader(fh)
            old, fields = list(rd), list(rd.fieldnames or [])
    for r in rows:
        fields += [k for k in r if k not in fields]

    def at(r):
        return (int(r["dim"]), float(r["phi"]), float(r["e"]))

    kept = [r for r in old if at(r) != (int(point[0]), float(point[1]), float(point[2]))]
    merged = sorted(kept + rows, key=lambda r: at(r) + (r["mode"] != "shear",))  # stable: projections keep their order
    eol = line_end(path)
    with path.open("w", newline="") as fh:
        wr = csv.DictWriter(fh, fieldnames=fields, lineterminator=eol)
        wr.writeheader()
        wr.writerows(merged)


if __name__ == "__main__":
    main()
