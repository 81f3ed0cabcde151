"""Benchmark: the shear-wave decay of a freely cooling gas by the spatial DSMC against each transport family.

Run from the repository root:
    python benchmarks/transport_families.py [--dim 3] [--phi 0.05 0.1 0.2] [--e 0.6 0.8 0.9 0.95 1]
        [--seeds 16] [--n-particles 100000] [--box 20] [--csv docs/transport_families.csv]
    python benchmarks/transport_families.py --plot-only        # the chart from the CSV
    python benchmarks/transport_families.py --table            # the CSV as a markdown table

A periodic 1D box of ``box`` mean free paths l (closures.scales.mean_free_path) of smooth spheres
(disks with --dim 2) of constant restitution e at solid fraction phi starts from a Maxwellian with
u_y = U sin(k x), U = 0.2 sqrt(Theta_0), k = 2 pi/L, and cools freely (homogeneous cooling state,
HCS). The Enskog DSMC (continuum.dsmc.spatial, partners at contact distance) runs in segments of
scaled time ds = sqrt(Theta) dt; after each one every velocity is multiplied by
sqrt(Theta_0/Theta) (the hard-sphere dynamics at constant e has no velocity scale, so this is the
HCS scaling: s and w = u/sqrt(Theta) do not change, and the step stays dt = 0.2 mean free times).
Per segment Theta falls as in Haff's law, so its s-length is sqrt(Theta_0) dt ln(r)/(r - 1),
r = sqrt(Theta_0/Theta_end). Recorded: the relative amplitude w(s) (the sin(kx) part of the
count-weighted cell u_y over sqrt(Theta_T)) and Theta_T(s) (the count-weighted cell Theta_T, i.e.
without the wave's kinetic energy). After ``skip`` collisions per particle (start-up of the
Chapman-Enskog stress), over the s in which the linear theory of the default family has the
momentum fall by 1.5 e-folds, the fit w = w0 exp(lambda s) (least squares on w, whose noise
sqrt(2/N) is constant) gives the HCS relative rate lambda [1/m], and ln Theta_T = c - zeta s the
DSMC's cooling rate zeta_hat [1/m]; the viscous rate is nu_hat k^2 = zeta_hat/2 - lambda
(the momentum's decay per unit s).

The predictions are closures.stability: lambda = shear_mode_rate (zeta_hat/2 - nu_hat k^2 with the
model's sink X = 1 - e^2) and nu_hat k^2 = eta_hat k^2 / (rho phi), for each transport family
(closures.transport.THEORIES: "lun" = Lun et al. 1984 in 3D / Enskog disks in 2D, the default;
"garzo-dufty" = Garzo & Dufty 1999). Their viscosities differ by 2 % (e = 0.95) to 15-18 %
(e = 0.6); e = 1 (both Enskog) measures the finite-k l and DSMC biases of the box itself.
Standard errors: seeds' spread / sqrt(seeds); the two halves of the seeds are also given.
Rows are merged into the CSV (a rerun of a (dim, phi, e, box, N) replaces its row).
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from closures import ClassicalKT, ConstantRestitution, Particles  # noqa: E402
from closures.kinetic.dsmc_formulas import enskog_collision_frequency  # noqa: E402
from closures.scales import mean_free_path  # noqa: E402
from closures.stability import hcs_coefficients  # noqa: E402
from closures.transport import THEORIES, transport_for_model  # noqa: E402
from continuum.dsmc.spatial import initial_state, simulate  # noqa: E402

THETA0 = 1e-2  # m^2/s^2 (the velocity scale drops out; the HCS scaling keeps Theta near it)
DIAMETER = 1e-3  # m
DENSITY = 2500.0  # kg/m^3
U0 = 0.2  # initial amplitude over sqrt(Theta_0), at most
W_MAX = 0.3  # the largest relative amplitude the linear theory lets the wave reach (above the shear critical size it grows)
FAMILIES = tuple(THEORIES)  # ("lun", "garzo-dufty", "garzo-dufty-msa")


def particles(dim):
    return Particles(dim=dim, diameter=DIAMETER, density=DENSITY)


def theory(dim, e, phi, box_mfp):
    """Per family: (nu_hat k^2, lambda = zeta_hat/2 - nu_hat k^2, zeta_hat) [1/m], and k, l [1/m, m]."""
    p = particles(dim)
    model = ClassicalKT(p, ConstantRestitution(e))
    lam = mean_free_path(model, phi)
    k = 2.0 * math.pi / (box_mfp * lam)
    out = {}
    for fam in FAMILIES:
        c = hcs_coefficients(model, transport_for_model(model, theory=fam), phi)
        visc = c.nu_hat * k * k
        out[fam] = (visc, 0.5 * c.zeta_hat - visc, c.zeta_hat)
    return out, k, lam


def amplitude(pred, s_total):
    """U/sqrt(Theta_0): U0, or less where the families' lambda > 0 would take w above W_MAX by s_total."""
    grow = max(max(v[1] for v in pred.values()), 0.0) * s_total
    return min(U0, W_MAX * math.exp(-grow))


def hcs_run(dim, e, phi, state, length, s_total, observe, *, seed=0, cells_per_mfp=4.0, box_mfp=20.0,
            dt_mft=0.2, n_rec=60, restitution=None, theta0=THETA0):
    """Run ``state`` (rows of continuum.dsmc.spatial.initial_state at Theta_0 = ``theta0``) over a
    scaled time ``s_total`` [m] in about ``n_rec`` segments, rescaling the velocities to Theta_0
    after each (module docstring). Returns (s [m], Theta_T/Theta_0, collisions per particle,
    observations, collisions): per segment end, ``observe(result, theta)`` (its last record, Theta_T
    the count-weighted cell mean) before the rescaling. ``restitution``: the law (default constant
    e); with a velocity-dependent e the rescaling is a thermostat that keeps the gas near Theta_0,
    i.e. near e_eff(Theta_0) (benchmarks/transport_ev_shear.py)."""
    p = particles(dim)
    om_hat = enskog_collision_frequency(p, phi, 1.0)  # collisions per particle per unit s [1/m]
    dt = dt_mft / (om_hat * math.sqrt(theta0))
    nsteps = int(math.ceil(s_total / (dt * math.sqrt(theta0))))
    per_seg = max(3, int(round(nsteps / n_rec)))
    n_seg = max(2, int(round(nsteps / per_seg)))
    dt_seg = per_seg * dt
    cells = max(1, int(round(box_mfp * cells_per_mfp)))
    rest = ConstantRestitution(e) if restitution is None else restitution
    n = len(state)
    s, th, coll, obs = [0.0], [1.0], [0.0], []
    log_theta, collisions = 0.0, 0
    for j in range(n_seg):
        r = simulate(p, rest, None, phi=phi, box=[length], cells=[cells], t_eval=[dt_seg],
                     state=state, dt=dt, seed=seed * 100_003 + j + 1, enskog=True)
        cnt = r.samples[-1]
        theta = float(np.sum(cnt * r.theta_t[-1]) / cnt.sum())
        obs.append(observe(r, theta))
        ratio = math.sqrt(theta0 / theta)
        ds = math.sqrt(theta0) * dt_seg * (math.log(ratio) / (ratio - 1.0) if abs(ratio - 1.0) > 1e-9 else 1.0)
        log_theta += math.log(theta / theta0)
        collisions += r.info["collisions"]
        s.append(s[-1] + ds)
        th.append(math.exp(log_theta))
        coll.append(2.0 * collisions / n)
        state = r.state
        state[:, 3:9] *= ratio  # back to Theta_0 (module docstring: the HCS scaling)
    return np.array(s), np.array(th), np.array(coll), obs, collisions


def run_shear(dim, e, phi, *, box_mfp=20.0, n_particles=100_000, seed=0, cells_per_mfp=4.0,
              dt_mft=0.2, skip_collisions=8.0, efolds=1.5, n_rec=60, restitution=None, theta0=THETA0):
    """One run: (s [m], w, Theta_T/Theta_0, collisions per particle, collisions) per record
    (module docstring); ``restitution``, ``theta0``: as :func:`hcs_run` (the span and the amplitude
    from the theory at constant ``e``)."""
    p = particles(dim)
    pred, k, lam = theory(dim, e, phi, box_mfp)
    length = box_mfp * lam
    s_total = skip_collisions / enskog_collision_frequency(p, phi, 1.0) + efolds / pred["lun"][0]
    u0 = amplitude(pred, s_total)

    def velocity(x):
        u = np.zeros((len(x), 3))
        u[:, 1] = u0 * math.sqrt(theta0) * np.sin(k * x[:, 0])
        return u

    def observe(r, theta):
        cnt = r.samples[-1]
        return 2.0 * float(np.sum(cnt * r.u[-1, :, 1] * np.sin(k * r.centres[0])) / cnt.sum()) / math.sqrt(theta)

    state = initial_state(p, [length], n_particles, theta0, seed=seed, velocity=velocity)
    state[:, 3:6] -= state[:, 3:6].mean(axis=0)
    s, th, coll, w, collisions = hcs_run(dim, e, phi, state, length, s_total, observe, seed=seed,
                                         cells_per_mfp=cells_per_mfp, box_mfp=box_mfp, dt_mft=dt_mft,
                                         n_rec=n_rec, restitution=restitution, theta0=theta0)
    return s, np.array([u0] + w), th, coll, collisions


def fit(s, w, th, coll, skip_collisions):
    """(lambda, zeta_hat) [1/m] from the records after ``skip_collisions`` per particle."""
    from scipy.optimize import curve_fit

    keep = coll >= skip_collisions
    x = s[keep] - s[keep][0]
    y = w[keep]
    lin = np.polyfit(x, np.log(np.maximum(np.abs(y), 1e-12)), 1)
    (_, lam), _ = curve_fit(lambda x, a, r: a * np.exp(r * x), x, y, p0=[np.exp(lin[1]), lin[0]])
    zeta = -np.polyfit(x, np.log(th[keep]), 1)[0]
    return lam, zeta


def _mean_se(v):
    v = np.asarray(v, dtype=float)
    return float(v.mean()), float(v.std(ddof=1) / math.sqrt(len(v))) if len(v) > 1 else float("nan")


def measure(dim, e, phi, seeds, *, box_mfp=20.0, n_particles=100_000, skip_collisions=8.0,
            cells_per_mfp=4.0, dt_mft=0.2):
    """DSMC rates over the seeds against each family: a dict (one CSV row)."""
    pred, k, lam_mfp = theory(dim, e, phi, box_mfp)
    lams, zetas, coll, wall = [], [], 0, 0.0
    for sd in seeds:
        t0 = time.perf_counter()
        s, w, th, cpp, c = run_shear(dim, e, phi, box_mfp=box_mfp, n_particles=n_particles, seed=sd,
                                     skip_collisions=skip_collisions, cells_per_mfp=cells_per_mfp,
                                     dt_mft=dt_mft)
        wall += time.perf_counter() - t0
        coll += c
        lam, zeta = fit(s, w, th, cpp, skip_collisions)
        lams.append(lam)
        zetas.append(zeta)
        u0 = w[0]
    lams, zetas = np.array(lams), np.array(zetas)
    visc = 0.5 * zetas - lams
    row = {"dim": dim, "phi": phi, "e": e, "box_mfp": box_mfp, "k_mfp": k * lam_mfp,
           "n_particles": n_particles, "cells_per_mfp": cells_per_mfp, "dt_mft": dt_mft,
           "seeds": len(lams), "first_seed": min(seeds),
           "collisions_per_particle": 2.0 * coll / (n_particles * len(lams)), "u0": u0}
    row["zeta_dsmc"], row["zeta_dsmc_se"] = _mean_se(zetas)
    row["lambda_dsmc"], row["lambda_dsmc_se"] = _mean_se(lams)
    row["visc_dsmc"], row["visc_dsmc_se"] = _mean_se(visc)
    half = len(visc) // 2
    for name, part in (("a", visc[:half]), ("b", visc[half:])):
        row[f"visc_half_{name}"], row[f"visc_half_{name}_se"] = _mean_se(part)
    for fam in FAMILIES:
        v, l_, z = pred[fam]
        key = fam.replace("-", "_")
        row[f"visc_{key}"] = v
        row[f"lambda_{key}"] = l_
        row[f"ratio_{key}"] = row["visc_dsmc"] / v
        row[f"ratio_{key}_se"] = row["visc_dsmc_se"] / v
        row[f"sigma_{key}"] = (row["visc_dsmc"] - v) / row["visc_dsmc_se"]
    row["zeta_model"] = pred["lun"][2]
    row["wall_s"] = wall
    row["collisions_per_s"] = coll / wall
    row["visc_per_seed"] = ";".join(f"{v:.6g}" for v in visc)
    return row


KEY = ("dim", "phi", "e", "box_mfp", "n_particles", "cells_per_mfp", "dt_mft")
DEFAULTS = {"cells_per_mfp": 4.0, "dt_mft": 0.2}  # the chart's discretisation


def _key(r):
    return tuple(float(r.get(k) or DEFAULTS[k]) for k in KEY)


def merge_rows(path, row, key, defaults=None):
    """Merge ``row`` (a dict) into the CSV at ``path``: a row with the same ``key`` fields (compared
    as floats; a missing or empty field takes its value from ``defaults``) is replaced, the rows are
    sorted by the key and written with the file's columns and line ending (a new file: ``row``'s
    columns), so that the kept rows stay byte for byte (a column the file lacks is dropped)."""
    defaults = defaults or {}

    def key_of(r):
        return tuple(float(r.get(k) or defaults[k]) for k in key)

    rows, fields = [], list(row)
    if path.exists():
        with path.open() as fh:
            rd = csv.DictReader(fh)
            rows, fields = list(rd), list(rd.fieldnames or fields)
    rows = [r for r in rows if key_of(r) != key_of(row)] + [{k: str(v) for k, v in row.items()}]
    for r in rows:
        r.update({k: r.get(k) or str(v) for k, v in defaults.items()})
    rows.sort(key=key_of)
    eol = line_end(path)
    with path.open("w", newline="") as fh:
        wr = csv.DictWriter(fh, fieldnames=fields, extrasaction="ignore", lineterminator=eol)
        wr.writeheader()
        wr.writerows(rows)


def line_end(path):
    """The line ending of the CSV at ``path`` ("\\r\\n", the csv module's, if it has none yet), so that
    a merge leaves the kept rows byte for byte."""
    if path.exists():
        with path.open("rb") as fh:
            first = fh.readline()
        if first.endswith(b"\n") and not first.endswith(b"\r\n"):
            return "\n"
    return "\r\n"


def merge_csv(path, row):
    merge_rows(path, row, KEY, DEFAULTS)


def plot(csv_path, png_path):
    """DSMC nu_hat k^2 over the elastic Enskog value at the same box, against e, one panel per
    (dim, phi), with each family's curve: the campaign's rows (N = 100000, L = 20 l, the default
    cells and step of :data:`DEFAULTS`; the CSV's other rows are the convergence checks)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with Path(csv_path).open() as fh:
        rows = [r for r in csv.DictReader(fh)
                if all(float(r.get(k) or v) == v for k, v in DEFAULTS.items())
                and int(r["n_particles"]) == 100_000 and float(r["box_mfp"]) == 20.0]
    panels = sorted({(int(r["dim"]), float(r["phi"]), float(r["box_mfp"])) for r in rows}, reverse=True)
    dims = sorted({d for d, _, _ in panels}, reverse=True)
    ncol = max(sum(1 for p in panels if p[0] == d) for d in dims)
    fig, axes = plt.subplots(len(dims), ncol, figsize=(4.0 * ncol, 3.4 * len(dims)), squeeze=False)
    egrid = np.linspace(0.55, 1.0, 46)
    styles = {"lun": ("C0", "Lun et al. (3D) / Enskog disks (2D): default"), "garzo-dufty": ("C3", "Garzo & Dufty (1999)")}
    for i, d in enumerate(dims):
        mine = sorted((p for p in panels if p[0] == d), key=lambda p: p[1])
        for j, (_, phi, box) in enumerate(mine):
            ax = axes[i, j]
            ref = theory(d, 1.0, phi, box)[0]["lun"][0]
            for fam, (col, lab) in styles.items():
                ax.plot(egrid, [theory(d, e, phi, box)[0][fam][0] / ref for e in egrid], color=col, label=lab)
            pts = [r for r in rows if int(r["dim"]) == d and float(r["phi"]) == phi and float(r["box_mfp"]) == box]
            ax.errorbar([float(r["e"]) for r in pts], [float(r["visc_dsmc"]) / ref for r in pts],
                        yerr=[2.0 * float(r["visc_dsmc_se"]) / ref for r in pts], fmt="ko", ms=4,
                        capsize=3, label="spatial Enskog DSMC (2 s.e.)")
            ax.set_title(f"{d}D, phi = {phi:g}, L = {box:g} l")
            ax.set_xlabel("restitution e")
            if j == 0:
                ax.set_ylabel("nu k^2 / (elastic Enskog nu k^2)")
            ax.grid(alpha=0.3)
        for j in range(len(mine), ncol):
            axes[i, j].axis("off")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8)
    fig.suptitle("Shear-wave decay of a freely cooling gas (per unit scaled time s = int sqrt(Theta) dt)", fontsize=10)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    fig.savefig(png_path, dpi=110)
    print(f"wrote {png_path}")


def table(csv_path):
    """The CSV as the markdown table of docs/transport_families.md."""
    with Path(csv_path).open() as fh:
        rows = list(csv.DictReader(fh))
    print("| D | phi | e | L/l | h, dt | seeds | coll./particle | nu k^2 DSMC [1/m] | halves | DSMC/Lun | sigma | "
          "DSMC/GD | sigma | lambda DSMC | lambda Lun | lambda GD |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        f = {k: float(v) for k, v in r.items() if k != "visc_per_seed" and v != ""}
        print(f"| {int(f['dim'])} | {f['phi']:g} | {f['e']:g} | {f['box_mfp']:g} | l/{f.get('cells_per_mfp', 4):g}, "
              f"{f.get('dt_mft', 0.2):g} | {int(f['seeds'])} | {f['collisions_per_particle']:.0f} | "
              f"{f['visc_dsmc']:.4g} +- {f['visc_dsmc_se']:.2g} | {f['visc_half_a']:.4g}, {f['visc_half_b']:.4g} | "
              f"{f['ratio_lun']:.3f} +- {f['ratio_lun_se']:.3f} | {f['sigma_lun']:+.1f} | "
              f"{f['ratio_garzo_dufty']:.3f} +- {f['ratio_garzo_dufty_se']:.3f} | {f['sigma_garzo_dufty']:+.1f} | "
              f"{f['lambda_dsmc']:.4g} +- {f['lambda_dsmc_se']:.2g} | {f['lambda_lun']:.4g} | {f['lambda_garzo_dufty']:.4g} |")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dim", type=int, default=3)
    ap.add_argument("--phi", type=float, nargs="+", default=[0.05, 0.1, 0.2])
    ap.add_argument("--e", type=float, nargs="+", default=[0.6, 0.8, 0.9, 0.95, 1.0])
    ap.add_argument("--box", type=float, default=20.0, help="box length in mean free paths")
    ap.add_argument("--n-particles", type=int, default=100_000)
    ap.add_argument("--seeds", type=int, default=16)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--skip", type=float, default=8.0, help="start-up, collisions per particle")
    ap.add_argument("--cells-per-mfp", type=float, default=DEFAULTS["cells_per_mfp"])
    ap.add_argument("--dt", type=float, default=DEFAULTS["dt_mft"], help="time step in mean free times")
    ap.add_argument("--csv", default="docs/transport_families.csv")
    ap.add_argument("--png", default="docs/transport_families.png")
    ap.add_argument("--plot-only", action="store_true")
    ap.add_argument("--table", action="store_true", help="print the CSV as a markdown table and stop")
    a = ap.parse_args(argv)
    csv_path = Path(a.csv)
    if a.table:
        return table(csv_path)
    if not a.plot_only:
        for phi in a.phi:
            for e in a.e:
                t0 = time.perf_counter()
                row = measure(a.dim, e, phi, range(a.first_seed, a.first_seed + a.seeds), box_mfp=a.box,
                              n_particles=a.n_particles, skip_collisions=a.skip,
                              cells_per_mfp=a.cells_per_mfp, dt_mft=a.dt)
                print(f"{a.dim}D phi={phi:g} e={e:g} L={a.box:g} l: nu k^2 DSMC {row['visc_dsmc']:.5g} +- "
                      f"{row['visc_dsmc_se']:.2g} 1/m (halves {row['visc_half_a']:.5g}, {row['visc_half_b']:.5g}); "
                      f"/Lun {row['ratio_lun']:.4f} +- {row['ratio_lun_se']:.4f}, /GD {row['ratio_garzo_dufty']:.4f}"
                      f" +- {row['ratio_garzo_dufty_se']:.4f}; zeta DSMC {row['zeta_dsmc']:.5g} model {row['zeta_model']:.5g} 1/m"
                      f"; {row['collisions_per_particle']:.0f} coll/particle, {time.perf_counter() - t0:.0f} s",
                      flush=True)
                merge_csv(csv_path, row)
    if Path(a.csv).exists():
        plot(csv_path, a.png)


if __name__ == "__main__":
    main()
