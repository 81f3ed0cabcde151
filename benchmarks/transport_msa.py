"""Benchmark: the modified Sonine approximation ("garzo-dufty-msa") against the recorded DSMC, beside Lun and GD.

Run from the repository root (no DSMC; seconds):
    python benchmarks/transport_msa.py [--shear docs/transport_families.csv]
        [--heat docs/transport_families_heat.csv]

Shear wave: the DSMC's viscous rate nu_hat k^2 of each row of the shear CSV
(benchmarks/transport_families.py) over each family's linear-theory value, recomputed here with
that script's ``theory`` for every key of closures.transport.THEORIES (the recorded Lun and GD
columns are checked to be reproduced). The DSMC rate does not depend on the family, so no rerun
is needed. Heat mode: the DSMC projection's rate is per family (the projection is on that
family's eigenvector), so the heat CSV must have been written by benchmarks/transport_heat_mode.py
with its "garzo_dufty_msa" variant; the ratios DSMC/theory are also given over the elastic
control's (the same D, phi, start-up and span at e = 1). chi^2 = sum of sigma^2 over the
inelastic rows of the campaign (L = 20 l, N = 100000, cells l/4, dt 0.2; heat: start-up 8, 1.5
e-folds).
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from transport_families import DEFAULTS, FAMILIES, theory  # noqa: E402

SHEAR_FAMILIES = ("lun", "garzo-dufty", "garzo-dufty-msa")
HEAT_VARIANTS = ("lun", "garzo_dufty", "garzo_dufty_msa")
LABEL = {"lun": "Lun", "garzo-dufty": "GD", "garzo-dufty-msa": "MSA",
         "garzo_dufty": "GD", "garzo_dufty_msa": "MSA"}


def _campaign(f):
    return (f["box_mfp"] == 20.0 and f["n_particles"] == 100_000
            and all(f.get(k, v) == v for k, v in DEFAULTS.items()))


def _header(fixed, per_family, families):
    """The markdown header: the ``fixed`` columns, then ``per_family`` (a function of the label) for each family."""
    print("| " + " | ".join(fixed) + " | " + " | ".join(per_family(LABEL[f]) for f in families) + " |")
    print("|" + "---|" * len(fixed) + ("---|" * per_family("").count("|") + "---|") * len(families))


def shear(path):
    with Path(path).open() as fh:
        rows = [{k: float(v) for k, v in r.items() if k != "visc_per_seed" and v != ""}
                for r in csv.DictReader(fh)]
    assert set(SHEAR_FAMILIES) <= set(FAMILIES)
    _header(("D", "phi", "e", "L/l", "h, dt", "nu k^2 DSMC [1/m]"), lambda n: f"DSMC/{n} | sigma", SHEAR_FAMILIES)
    chi2 = {}
    for f in rows:
        dim = int(f["dim"])
        pred = theory(dim, f["e"], f["phi"], f["box_mfp"])[0]
        for fam, col in (("lun", "visc_lun"), ("garzo-dufty", "visc_garzo_dufty")):
            if not math.isclose(pred[fam][0], f[col], rel_tol=1e-9):
                raise SystemExit(f"{fam} at {dim}D phi={f['phi']} e={f['e']}: theory {pred[fam][0]} "
                                 f"is not the recorded {f[col]} (the closures changed since the run)")
        cells = []
        for fam in SHEAR_FAMILIES:
            v = pred[fam][0]
            sig = (f["visc_dsmc"] - v) / f["visc_dsmc_se"]
            cells.append(f"{f['visc_dsmc'] / v:.3f} +- {f['visc_dsmc_se'] / v:.3f} | {sig:+.1f}")
            if _campaign(f) and f["e"] < 1.0:
                c = chi2.setdefault((dim, fam), [0.0, 0, 0.0, 0.0])
                c[0] += sig * sig
                c[1] += 1
                r, se = f["visc_dsmc"] / v, f["visc_dsmc_se"] / v
                c[2] += r / se ** 2
                c[3] += 1 / se ** 2
        print(f"| {dim} | {f['phi']:g} | {f['e']:g} | {f['box_mfp']:g} | l/{f.get('cells_per_mfp', 4):g}, "
              f"{f.get('dt_mft', 0.2):g} | {f['visc_dsmc']:.4g} +- {f['visc_dsmc_se']:.2g} | " + " | ".join(cells) + " |")
    print()
    for (dim, fam), (x2, n, sw, w) in sorted(chi2.items()):
        print(f"shear {dim}D {LABEL[fam]}: chi^2 = {x2:.1f} over {n} inelastic points; "
              f"weighted mean DSMC/theory {sw / w:.3f} +- {1 / math.sqrt(w):.3f}")


def heat(path):
    with Path(path).open() as fh:
        rows = [{k: float(v) for k, v in r.items() if v != ""} for r in csv.DictReader(fh)]
    missing = [r for r in rows if "lambda_h_garzo_dufty_msa" not in r]
    if missing:
        raise SystemExit(f"{len(missing)} heat rows lack the garzo_dufty_msa variant: rerun "
                         "benchmarks/transport_heat_mode.py for them")
    control = {(int(r["dim"]), r["phi"], r["skip"], r["efolds"]): r for r in rows if r["e"] == 1.0}
    _header(("D", "phi", "e", "skip, e-folds"), lambda n: f"{n}: DSMC | theory | DSMC/theory | over control | sigma",
            HEAT_VARIANTS)
    chi2 = {}
    for r in rows:
        dim = int(r["dim"])
        ctl = control.get((dim, r["phi"], r["skip"], r["efolds"]))
        cells = []
        for v in HEAT_VARIANTS:
            dsmc, se, th = r[f"lambda_dsmc_proj_{v}"], r[f"lambda_dsmc_proj_{v}_se"], r[f"lambda_h_{v}"]
            ratio = dsmc / th
            over = ratio / (ctl[f"lambda_dsmc_proj_{v}"] / ctl[f"lambda_h_{v}"]) if ctl else float("nan")
            cells.append(f"{dsmc:.4g} +- {se:.2g} | {th:.4g} | {ratio:.2f} | {over:.2f} | {r[f'sigma_{v}']:+.1f}")
            if r["e"] < 1.0 and r["skip"] == 8.0 and r["box_mfp"] == 20.0:
                c = chi2.setdefault((dim, v), [0.0, 0])
                c[0] += r[f"sigma_{v}"] ** 2
                c[1] += 1
        print(f"| {dim} | {r['phi']:g} | {r['e']:g} | {r['skip']:g}, {r['efolds']:g} | " + " | ".join(cells) + " |")
    print()
    for (dim, v), (x2, n) in sorted(chi2.items()):
        print(f"heat {dim}D {LABEL[v]}: chi^2 = {x2:.1f} over {n} inelastic points (start-up 8, 1.5 e-folds)")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shear", default="docs/transport_families.csv")
    ap.add_argument("--heat", default="docs/transport_families_heat.csv")
    a = ap.parse_args(argv)
    shear(a.shear)
    print()
    heat(a.heat)


if __name__ == "__main__":
    main()
