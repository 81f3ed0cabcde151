"""Model II and its first-Sonine correction against DSMC over a map of collision models.

Run from the repository root:  python benchmarks/sonine_map.py [--n-particles N] [--seeds S]
                                                              [--output docs]

Each case is a homogeneous free cooling (3D spheres q = 0.4 or 2D disks q = 0.5, phi = 0.05,
Theta_T0 = 1 m^2/s^2, d = 1 mm) from Maxwellian velocities and spins at the case's
Theta_R0/Theta_T0, run with the package's DSMC (``continuum.dsmc``, S seeds of N particles, the
paper's collision rule) to the case's number of collisions per particle, and with
``continuum.homogeneous.cool`` for Model II (``closures.ModelII``) and Model II + Sonine
(``closures.sonine_model.ModelIISonine``, cumulants evolved from 0) on the DSMC's time grid.
Written: ``sonine_map.csv`` (one row per case: the ratio Theta_R/Theta_T at the end, the largest
relative errors of Theta_T and Theta_R against the DSMC mean over the run, the end cumulants) and
``sonine_map.png`` (the ratio against collisions per particle, and the relative errors of Theta_T
and Theta_R, per case). docs/sonine.md discusses the numbers.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from closures import (ConstantRestitution, CoulombFriction, ModelII, Particles,  # noqa: E402
                      VelocityDependentRestitution)
from closures.kinetic.dsmc_formulas import enskog_collision_frequency  # noqa: E402
from closures.sonine_model import ModelIISonine  # noqa: E402
from continuum.dsmc import simulate  # noqa: E402
from continuum.homogeneous import cool  # noqa: E402

PHI, TH0 = 0.05, 1.0
INF = math.inf

#: name: (dim, restitution, mu, beta0, Theta_R0/Theta_T0, collisions per particle at the end)
CASES = {
    "reference": (3, ("e", 0.9), 0.6, 0.995, 1.0, 80),
    "reference_cold_spin": (3, ("e", 0.9), 0.6, 0.995, 0.1, 80),
    "mu0.1_failure": (3, ("e", 0.9), 0.1, 0.995, 1.0, 62),
    "steel_beta0.1": (3, ("e", 0.9), 0.6, 0.1, 0.25, 80),
    "rough_beta0.5_e0.7": (3, ("e", 0.7), INF, 0.5, 1.0, 60),
    "rough_beta-0.5_e0.9": (3, ("e", 0.9), INF, -0.5, 1.0, 80),
    "disks_mu0.3_beta0.5": (2, ("e", 0.9), 0.3, 0.5, 1.0, 80),
    "e(v)_reference": (3, ("ev", 0.9), 0.6, 0.995, 1.0, 60),
}


def case_models(name):
    dim, (kind, e0), mu, beta0, r0, cpp = CASES[name]
    p = Particles(dim, 1e-3, 1000.0, 0.4 if dim == 3 else 0.5)
    # e(v): Va^2 = TH0/4, so e(v) moves from e0 towards e0 (1 - A) over the first decades
    rest = ConstantRestitution(e0) if kind == "e" else VelocityDependentRestitution(e0, 0.4, math.sqrt(TH0 / 4))
    fric = CoulombFriction.perfectly_rough(beta0) if mu == INF else CoulombFriction(mu, beta0)
    return p, rest, fric, r0, cpp


def dsmc_mean(name, n_particles, seeds):
    """(times [s], the DSMC means over ``seeds`` runs of case ``name`` up to its collisions per particle)."""
    p, rest, fric, r0, cpp = case_models(name)
    om = enskog_collision_frequency(p, PHI, TH0)
    t = np.concatenate(([0.0], np.geomspace(0.05 / om, 1e6 / om, 160)))
    runs = [simulate(p, rest, fric, phi=PHI, theta_t0=TH0, theta_r0=r0 * TH0, t_eval=t,
                     n_particles=n_particles, seed=s, max_collisions=int(cpp * n_particles / 2))
            for s in range(1, seeds + 1)]
    k = min(int(np.isfinite(r.theta_t).sum()) for r in runs)
    return t[:k], {f: np.mean([getattr(r, f)[:k] for r in runs], axis=0)
                   for f in ("theta_t", "theta_r", "a2", "a2_r", "a11", "a_cw", "collisions_per_particle")}


def run_case(name, n_particles, seeds):
    p, rest, fric, r0, cpp = case_models(name)
    t, mean = dsmc_mean(name, n_particles, seeds)
    kw = dict(theta_r0=r0 * TH0, t_eval=t, rtol=1e-8, atol=1e-10)
    mii = cool(ModelII(p, rest, fric), PHI, TH0, t[-1], **kw)
    son_model = ModelIISonine(p, rest, fric, lam_max=2000.0, n_lam=24,
                              n_samples=400_000 if rest.is_constant else 150_000)
    try:
        son = cool(son_model, PHI, TH0, t[-1], **kw)
        son_err = ""
    except Exception as ex:  # recorded, not hidden: the row says where the model stopped
        son, son_err = None, f"{type(ex).__name__}: {ex}"
    return dict(name=name, t=t, dsmc=mean, mii=mii, son=son, son_err=son_err, params=CASES[name])


def _row(res):
    d, mii, son = res["dsmc"], res["mii"], res["son"]
    dim, (kind, e0), mu, beta0, r0, cpp = res["params"]
    ratio = d["theta_r"] / d["theta_t"]

    def err(m, f):
        return float(np.max(np.abs(getattr(m, f) / d[f] - 1.0))) if m is not None else math.nan
    row = dict(case=res["name"], dim=dim, restitution=("constant" if kind == "e" else "e(v)"), e0=e0,
               mu=mu, beta0=beta0, ratio0=r0, cpp_end=float(d["collisions_per_particle"][-1]),
               dsmc_ratio_end=float(ratio[-1]), model_ii_ratio_end=float(mii.theta_r[-1] / mii.theta_t[-1]),
               sonine_ratio_end=(float(son.theta_r[-1] / son.theta_t[-1]) if son is not None else math.nan),
               model_ii_max_err_theta_t=err(mii, "theta_t"), sonine_max_err_theta_t=err(son, "theta_t"),
               model_ii_max_err_theta_r=err(mii, "theta_r"), sonine_max_err_theta_r=err(son, "theta_r"),
               dsmc_a20_end=float(d["a2"][-1]), dsmc_a02_end=float(d["a2_r"][-1]),
               dsmc_a11_end=float(d["a11"][-1]), dsmc_acw_end=float(d["a_cw"][-1]))
    for i, key in enumerate(("a20", "a02", "a11", "acw")):
        row[f"sonine_{key}_end"] = float(son.cumulants[i, -1]) if son is not None else math.nan
    row["sonine_error"] = res["son_err"]
    return row


def _plot(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(results)
    cols = 4
    fig, axes = plt.subplots(2 * ((n + cols - 1) // cols), cols, figsize=(16, 7.5 * ((n + cols - 1) // cols)),
                             squeeze=False)
    for i, res in enumerate(results):
        ax, ax2 = axes[2 * (i // cols), i % cols], axes[2 * (i // cols) + 1, i % cols]
        d = res["dsmc"]
        cpp = d["collisions_per_particle"]
        ax.plot(cpp, d["theta_r"] / d["theta_t"], "k-", lw=2, label="DSMC")
        ax.plot(cpp, res["mii"].theta_r / res["mii"].theta_t, "r--", label="Model II")
        if res["son"] is not None:
            ax.plot(cpp, res["son"].theta_r / res["son"].theta_t, "b-", label="Model II + Sonine")
            ax2.plot(cpp, res["son"].theta_t / d["theta_t"] - 1, "b-", label="Theta_T, Sonine")
            ax2.plot(cpp, res["son"].theta_r / d["theta_r"] - 1, "b:", label="Theta_R, Sonine")
        ax2.plot(cpp, res["mii"].theta_t / d["theta_t"] - 1, "r-", label="Theta_T, Model II")
        ax2.plot(cpp, res["mii"].theta_r / d["theta_r"] - 1, "r:", label="Theta_R, Model II")
        ax2.axhline(0, color="k", lw=0.5)
        dim, (kind, e0), mu, beta0, r0, _ = res["params"]
        ax.set_title(f"{res['name']}: {dim}D, {'e' if kind == 'e' else 'e0'}={e0}, mu={mu}, "
                     f"beta0={beta0}, R0={r0}", fontsize=9)
        ax.set_ylabel("Theta_R / Theta_T")
        ax2.set_ylabel("relative error vs DSMC")
        ax2.set_xlabel("collisions per particle")
        if i == 0:
            ax.legend(fontsize=8)
            ax2.legend(fontsize=7)
    for j in range(n, axes.shape[1] * axes.shape[0] // 2):
        axes[2 * (j // cols), j % cols].axis("off")
        axes[2 * (j // cols) + 1, j % cols].axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-particles", type=int, default=50_000)
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--output", default="docs")
    ap.add_argument("--cases", default=",".join(CASES))
    a = ap.parse_args(argv)
    out = Path(a.output)
    out.mkdir(parents=True, exist_ok=True)
    results = []
    for name in a.cases.split(","):
        start = time.perf_counter()
        results.append(run_case(name, a.n_particles, a.seeds))
        r = _row(results[-1])
        print(f"{name:24s} {time.perf_counter() - start:6.1f} s  ratio end: DSMC {r['dsmc_ratio_end']:.4f} "
              f"Model II {r['model_ii_ratio_end']:.4f} Sonine {r['sonine_ratio_end']:.4f}  max|err Theta_R| "
              f"{r['model_ii_max_err_theta_r']:.3f} / {r['sonine_max_err_theta_r']:.3f}  {r['sonine_error']}",
              flush=True)
    rows = [_row(r) for r in results]
    keys = list(rows[0])
    lines = [f"# granular-cooling benchmarks/sonine_map.py: {a.seeds} DSMC seeds x {a.n_particles} particles, "
             f"phi {PHI}, Theta_T0 {TH0} m^2/s^2", ",".join(keys)]
    lines += [",".join(repr(r[k]) if not isinstance(r[k], str) else '"' + r[k].replace('"', "'") + '"'
                       for k in keys) for r in rows]
    (out / "sonine_map.csv").write_text("\n".join(lines) + "\n")
    _plot(results, out / "sonine_map.png")


if __name__ == "__main__":
    main()
