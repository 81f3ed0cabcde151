"""Benchmark: Garzo-Dufty's first-order cooling rate zeta_U div u against the recorded DSMC sound and heat modes.

Run from the repository root (no DSMC; seconds):
    python benchmarks/transport_zeta_u.py [--sound docs/transport_families_sound.csv]
        [--heat docs/transport_families_heat.csv] [--critical docs/transport_families_critical.csv]

Four variants of the Garzo-Dufty linear theory (closures.stability): with and without its
density-gradient heat flux mu (``mu``), with and without zeta_U (``zeta_u``,
closures.garzo_dufty_cooling). The recorded Garzo-Dufty (mu, no zeta_U) numbers of each CSV are
checked to be reproduced first.

DSMC numbers, none rerun:
- sound (3D): the damping gamma and frequency omega of the family-free fit and of the projection on
  GD's sound eigenvector, each over the elastic control of the same box, start-up and span
  (as benchmarks/transport_sound_mode.py --control-table). The free fit uses no eigenvector; the
  projection's eigenvector is GD's (with mu, without zeta_U) for every variant.
- heat: the DSMC's rate of the projection on GD's heat-mode eigenvector (with mu) for the mu
  variants and on GD-without-mu's for the others. The series x(s) are not stored, so the
  zeta_U variants' own projections cannot be formed; the column "shift" is the distance of the
  zeta_U variant's (unit) left eigenvector from GD's, over the distance of Lun's from GD's (the
  recorded Lun and GD projections differ by 0-8 %, the size of the effect of a shift of 1). The
  last column estimates the zeta_U variants' own projections: an affine least-squares fit of the
  four recorded projections' rates (Lun, GD, GD without mu, MSA) against their eigenvectors,
  evaluated at the zeta_U variant's eigenvector (sigma against its theory in brackets, and the
  fit's residual rms; three projections only, an exact fit, in the critical-size rows).
- heat critical size (3D, phi = 0.1, e = 0.7): the DSMC's crossing against each variant's exact
  L_heat; zeta_U cannot move it (det M does not contain the w entry of the theta' row).
sigma = (DSMC - theory)/(DSMC standard error); chi^2 over the rows named in each summary.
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
from closures.stability import critical_lengths, longitudinal_real_matrix  # noqa: E402
from closures.transport import transport_for_model  # noqa: E402
from transport_families import particles  # noqa: E402

#: (label, mu, zeta_u)
VARIANTS = (("GD", True, False), ("GD+zU", True, True), ("GD no mu", False, False), ("GD no mu+zU", False, True))


def theory(dim, e, phi, box_mfp, theory_name="garzo-dufty"):
    """Per variant: (sound eigenvalue -gamma + i omega, heat eigenvalue, heat left eigenvector
    (unit, sign fixed by its theta' component)) [1/m]; and the zeta_U used."""
    model = ClassicalKT(particles(dim), ConstantRestitution(e))
    tr = transport_for_model(model, theory=theory_name)
    k = 2.0 * math.pi / (box_mfp * mean_free_path(model, phi))
    out = {}
    for label, mu, zu in VARIANTS:
        if zu and theory_name != "garzo-dufty":
            continue
        vals = np.linalg.eigvals(longitudinal_real_matrix(model, tr, phi, k, mu, zu))
        out[label] = (complex(vals[int(np.argmax(vals.imag))]), *_heat_mode(model, tr, phi, k, mu, zu))
    return out, (float(tr.conductivity.zeta_u(phi)) if theory_name == "garzo-dufty" else 0.0)


#: the recorded heat projections (benchmarks/transport_heat_mode.py): CSV name -> (theory, mu)
RECORDED = {"lun": ("lun", True), "garzo_dufty": ("garzo-dufty", True),
            "garzo_dufty_no_mu": ("garzo-dufty", False), "garzo_dufty_msa": ("garzo-dufty-msa", True)}


def _heat_mode(model, tr, phi, k, mu, zu):
    """(lambda_h [1/m], its left eigenvector of R: unit, theta' component > 0)."""
    r = longitudinal_real_matrix(model, tr, phi, k, mu, zu)
    vals, left = np.linalg.eig(r.T)
    real = np.flatnonzero(np.abs(vals.imag) < 1e-9 * np.abs(vals).max())
    i = real[np.argmax(vals.real[real])]
    vec = left[:, i].real / np.linalg.norm(left[:, i].real)
    return float(vals[i].real), vec * np.sign(vec[2])


def _heat_vector(model, tr, phi, k, mu, zu):
    return _heat_mode(model, tr, phi, k, mu, zu)[1]


def own_projection_estimate(row):
    """The DSMC rate of the projection on each zeta_U variant's own heat eigenvector, estimated from
    the four recorded projections (RECORDED) by a least-squares affine fit of rate against the unit
    eigenvector in the tangent plane at GD's: {label: estimate} and the fit's residual rms per
    degree of freedom [1/m] (nan where only three projections were recorded: an exact fit)."""
    dim, e, phi = int(row["dim"]), row["e"], row["phi"]
    model = ClassicalKT(particles(dim), ConstantRestitution(e))
    k = 2.0 * math.pi / (row["box_mfp"] * mean_free_path(model, phi))
    trs = {t: transport_for_model(model, theory=t) for t in ("lun", "garzo-dufty", "garzo-dufty-msa")}
    ref = _heat_vector(model, trs["garzo-dufty"], phi, k, True, False)
    basis = np.linalg.svd(np.eye(3) - np.outer(ref, ref))[0][:, :2]  # the plane normal to ref
    pts, rates = [], []
    for name, (t, mu) in RECORDED.items():
        if f"lambda_dsmc_proj_{name}" not in row:
            continue
        pts.append(basis.T @ (_heat_vector(model, trs[t], phi, k, mu, False) - ref))
        rates.append(row[f"lambda_dsmc_proj_{name}"])
    a = np.column_stack([np.ones(len(pts)), np.array(pts)])
    coef, *_ = np.linalg.lstsq(a, np.array(rates), rcond=None)
    rms = float(np.sqrt(np.sum((a @ coef - rates) ** 2) / (len(rates) - 3))) if len(rates) > 3 else float("nan")
    out = {}
    for label, mu, zu in VARIANTS:
        if zu:
            u = basis.T @ (_heat_vector(model, trs["garzo-dufty"], phi, k, mu, True) - ref)
            out[label] = float(coef[0] + coef[1:] @ u)
    return out, rms


def _rows(path, skip_keys=("per_seed",)):
    with Path(path).open() as fh:
        return [{k: float(v) for k, v in r.items() if not k.endswith(skip_keys) and v != ""}
                for r in csv.DictReader(fh)]


def sound(path):
    rows = _rows(path)
    same = ("dim", "phi", "box_mfp", "n_particles", "skip", "efolds")
    labels = [v[0] for v in VARIANTS]
    print("Sound mode (3D): DSMC over the elastic control; theory per variant and sigma of the GD projection")
    print("| D | phi | e | L/l | skip | zeta_U | gamma free fit | gamma GD proj. | "
          + " | ".join(f"gamma {n} (sigma)" for n in labels) + " | omega free fit | omega GD proj. | "
          + " | ".join(f"omega {n} (sigma)" for n in labels) + " |")
    print("|" + "---|" * (8 + 2 * len(labels) + 2))
    chi2 = {}
    for r in rows:
        ctl = [c for c in rows if c["e"] == 1.0 and all(c[k] == r[k] for k in same)]
        if r["e"] == 1.0 or not ctl:
            continue
        c = ctl[0]
        th, zu = theory(int(r["dim"]), r["e"], r["phi"], r["box_mfp"])
        gd = th["GD"][0]
        if not (math.isclose(-gd.real, r["gamma_garzo_dufty"], rel_tol=1e-9)
                and math.isclose(gd.imag, r["omega_garzo_dufty"], rel_tol=1e-9)):
            raise SystemExit(f"GD sound at phi={r['phi']} e={r['e']}: {gd} is not the recorded "
                             f"{r['gamma_garzo_dufty']}, {r['omega_garzo_dufty']}")
        cells = []
        for q, sign in (("gamma", -1.0), ("omega", 1.0)):
            got = {}
            for fit in ("free", "proj_garzo_dufty"):
                name = f"{q}_{fit}"
                ctrl = c[name] / c[f"{q}_lun"]
                v = r[name] / ctrl
                se = v * math.hypot(r[f"{name}_se"] / r[name], c[f"{name}_se"] / c[name])
                got[fit] = (v, se)
                cells.append(f"{v:.4g} +- {se:.2g}")
            for n in labels:
                t = sign * (th[n][0].real if q == "gamma" else th[n][0].imag)
                for fit, (v, se) in got.items():
                    sig = (v - t) / se
                    acc = chi2.setdefault((q, fit, n), [0.0, 0])
                    acc[0] += sig * sig
                    acc[1] += 1
                cells.append(f"{t:.4g} ({sig:+.1f})")
        print(f"| {int(r['dim'])} | {r['phi']:g} | {r['e']:g} | {r['box_mfp']:g} | {r['skip']:g} | {zu:.4f} | "
              + " | ".join(cells[:2]) + " | " + " | ".join(cells[2:6]) + " | " + " | ".join(cells[6:8])
              + " | " + " | ".join(cells[8:]) + " |")
    print()
    for (q, fit, n), (x2, m) in chi2.items():
        print(f"sound {q}, {'GD projection' if fit != 'free' else 'free fit'} over control, {n}: "
              f"chi^2 = {x2:.1f} over {m} rows")
    return chi2


def heat(path):
    rows = _rows(path)
    labels = [v[0] for v in VARIANTS]
    control = {(int(r["dim"]), r["phi"], r["skip"], r["efolds"], r["box_mfp"]): r for r in rows if r["e"] == 1.0}
    print("Heat mode: DSMC projection (GD's eigenvector for the mu variants, GD-without-mu's for the others)")
    print("| D | phi | e | L/l | skip | zeta_U | DSMC (GD proj.) | DSMC (no-mu proj.) | "
          + " | ".join(f"{n}: theory (sigma) [over control]" for n in labels)
          + " | shift | own-projection estimate GD+zU, no mu+zU (rms of the fit) |")
    print("|" + "---|" * (8 + len(labels) + 2))
    chi2 = {}
    for r in rows:
        dim = int(r["dim"])
        th, zu = theory(dim, r["e"], r["phi"], r["box_mfp"])
        lun, _ = theory(dim, r["e"], r["phi"], r["box_mfp"], "lun")
        if not math.isclose(th["GD"][1], r["lambda_h_garzo_dufty"], rel_tol=1e-9):
            raise SystemExit(f"GD heat at {dim}D phi={r['phi']} e={r['e']}: {th['GD'][1]} is not the "
                             f"recorded {r['lambda_h_garzo_dufty']}")
        ctl = control.get((dim, r["phi"], r["skip"], r["efolds"], r["box_mfp"]))
        cells = []
        for n, mu, _ in VARIANTS:
            key = "garzo_dufty" if mu else "garzo_dufty_no_mu"
            dsmc, se = r[f"lambda_dsmc_proj_{key}"], r[f"lambda_dsmc_proj_{key}_se"]
            t = th[n][1]
            sig = (dsmc - t) / se
            over = (dsmc / t) / (ctl[f"lambda_dsmc_proj_{key}"] / ctl[f"lambda_h_{key}"]) if ctl else float("nan")
            cells.append(f"{t:.4g} ({sig:+.1f}) [{over:.2f}]")
            if r["e"] < 1.0 and r["skip"] == 8.0 and r["box_mfp"] == 20.0:
                acc = chi2.setdefault((dim, n), [0.0, 0])
                acc[0] += sig * sig
                acc[1] += 1
        shift = (np.linalg.norm(th["GD+zU"][2] - th["GD"][2])
                 / max(np.linalg.norm(lun["GD"][2] - th["GD"][2]), 1e-300)) if r["e"] < 1.0 else float("nan")
        if r["e"] < 1.0:
            own, rms = own_projection_estimate(r)
            if r["skip"] == 8.0 and r["box_mfp"] == 20.0:
                for n, key in (("GD+zU", "garzo_dufty"), ("GD no mu+zU", "garzo_dufty_no_mu")):
                    acc = chi2.setdefault((dim, n + " (own-projection estimate)"), [0.0, 0])
                    acc[0] += ((own[n] - th[n][1]) / r[f"lambda_dsmc_proj_{key}_se"]) ** 2
                    acc[1] += 1
            est = (f"{own['GD+zU']:.4g} ({(own['GD+zU'] - th['GD+zU'][1]) / r['lambda_dsmc_proj_garzo_dufty_se']:+.1f}), "
                   f"{own['GD no mu+zU']:.4g} (rms {rms:.2g})")
        else:
            est = ""
        print(f"| {dim} | {r['phi']:g} | {r['e']:g} | {r['box_mfp']:g} | {r['skip']:g} | {zu:.4f} | "
              f"{r['lambda_dsmc_proj_garzo_dufty']:.4g} +- {r['lambda_dsmc_proj_garzo_dufty_se']:.2g} | "
              f"{r['lambda_dsmc_proj_garzo_dufty_no_mu']:.4g} +- {r['lambda_dsmc_proj_garzo_dufty_no_mu_se']:.2g} | "
              + " | ".join(cells) + f" | {shift:.2f} | {est} |")
    print()
    for (dim, n), (x2, m) in sorted(chi2.items()):
        print(f"heat {dim}D {n}: chi^2 = {x2:.1f} over {m} inelastic rows (L = 20 l, start-up 8, 1.5 e-folds)")
    return chi2


def critical(path):
    with Path(path).open() as fh:
        raw = list(csv.DictReader(fh))
    print("Heat critical size [mean free paths]")
    for r in raw:
        if r["mode"] != "heat":
            continue
        dim, phi, e = int(r["dim"]), float(r["phi"]), float(r["e"])
        model = ClassicalKT(particles(dim), ConstantRestitution(e))
        tr = transport_for_model(model, theory="garzo-dufty")
        lmfp = mean_free_path(model, phi)
        exact = {n: critical_lengths(model, tr, phi, mu)[1] / lmfp for n, mu, _ in VARIANTS}
        # the zeta_U variants by the heat eigenvalue's sign change, independently of critical_lengths
        for n, mu, zu in VARIANTS:
            if zu:
                exact[n] = _heat_crossing(model, tr, phi, mu, lmfp)
        print(f"{dim}D phi={phi:g} e={e:g}, DSMC ({r['projection']} projection) "
              f"{float(r['lc_dsmc']):.2f} +- {float(r['lc_dsmc_se']):.2f}: " + ", ".join(
                  f"{n} {v:.2f} ({(float(r['lc_dsmc']) - v) / float(r['lc_dsmc_se']):+.0f} sigma)"
                  for n, v in exact.items()))


def _heat_crossing(model, tr, phi, mu, lmfp):
    """L [mean free paths] where the zeta_U variant's heat eigenvalue crosses 0 (bisection in L)."""
    from scipy.optimize import brentq

    def lam(box):
        r = longitudinal_real_matrix(model, tr, phi, 2.0 * math.pi / (box * lmfp), mu, True)
        vals = np.linalg.eigvals(r)
        return float(vals[np.abs(vals.imag) < 1e-9 * np.abs(vals).max()].real.max())

    return brentq(lam, 5.0, 200.0, xtol=1e-10)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sound", default="docs/transport_families_sound.csv")
    ap.add_argument("--heat", default="docs/transport_families_heat.csv")
    ap.add_argument("--critical", default="docs/transport_families_critical.csv")
    a = ap.parse_args(argv)
    sound(a.sound)
    print()
    heat(a.heat)
    print()
    critical(a.critical)


if __name__ == "__main__":
    main()
