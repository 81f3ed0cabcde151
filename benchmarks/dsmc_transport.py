"""Benchmark: the spatial DSMC's viscosity and conductivity from decaying modes (elastic gas).

Run from the repository root:
    python benchmarks/dsmc_transport.py [--dim 3] [--mode shear|heat] [--phi 1e-4] [--box 40]
        [--n-particles 200000] [--seeds 10] [--first-seed 0] [--cells-per-mfp 8] [--dt 0.2]
        [--boltzmann] [--output output/benchmarks]

A periodic 1D box of ``box`` mean free paths l (closures.scales.mean_free_path) of elastic smooth
spheres (disks with --dim 2) starts from a local Maxwellian with
  shear: u_y = U sin(k x), U = 0.2 sqrt(Theta_0);
  heat:  Theta_T = Theta_0 (1 + eps cos(k x)), n proportional to 1/(1 + eps cos(k x)) (uniform
         pressure), eps = 0.1;
k = 2 pi / L. The mode's amplitude (the momentum density's sin(kx) component; the cos(kx)
component of the entropy (N/2) theta' - rho', theta' = dTheta_T/Theta_0, rho' = dn/n, free of
sound at leading order) decays as exp(-r t). Per seed, amplitude = A exp(-r s) (plus, for the
entropy mode, the damped sound oscillation of the linear theory's frequency and damping, which
it keeps at order k l) is fitted against s = int sqrt(Theta_T(t)/Theta_0) dt (viscous heating
raises Theta_T and the coefficients grow as sqrt(Theta_T)) after a start-up of 15 collision
times, over 1.5 e-folds (least squares on the amplitude). The prediction is the package's linear
theory of the level-3 equations with the model's transport closures (closures.stability:
shear_mode_rate, and the real root of longitudinal_modes), i.e. the closures' eta and kappa at this phi and e = 1 (first-Sonine
Chapman-Enskog when dilute: eta0 = (5/16) sqrt(m Theta/pi)/d^2 in 3D, kappa0 = (15/4) eta0 per
unit mass; Enskog's dense values at larger phi). The ratio rate/prediction is eta_DSMC/eta_closure
(shear) and, to leading order in k, kappa_DSMC/kappa_closure (heat). Its standard error is the
seeds' spread over sqrt(seeds).

Known: the exact (many-Sonine) Boltzmann values exceed the first Sonine ones by 1.6 % (eta) and
2.5 % (kappa) for hard spheres; the DSMC's cell size h and step dt add about
(16/(45 pi))(h/l)^2 and a few tenths of a per cent at the defaults (h = l/8, dt = 0.2 mean free
times); k l = 2 pi/40 adds Burnett terms of order (k l)^2 = 2.5e-2 times a coefficient.
Prints one line per case and appends it to dsmc_transport.csv under --output.
"""

from __future__ import annotations

import argparse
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
from closures.stability import longitudinal_modes, shear_mode_rate  # noqa: E402
from closures.transport import transport_for_model  # noqa: E402
from continuum.dsmc.spatial import initial_state, simulate  # noqa: E402

THETA0 = 1e-2  # m^2/s^2
DIAMETER = 1e-3  # m
U_SHEAR = 0.2  # amplitude over sqrt(Theta_0)
EPS_HEAT = 0.1


def _modes(particles, phi, k):
    model = ClassicalKT(particles, ConstantRestitution(1.0))
    return model, transport_for_model(model)


def predicted_rate(particles, phi, k, mode):
    """The decay rate [1/s] of the mode at Theta_0 from the closures' linear theory (elastic)."""
    model, transport = _modes(particles, phi, k)
    if mode == "shear":
        return -shear_mode_rate(model, transport, phi, k) * math.sqrt(THETA0)
    lam = longitudinal_modes(model, transport, phi, k)
    real = lam[np.abs(lam.imag) < 1e-12 * np.abs(lam).max()]
    return -float(real.real.min()) * math.sqrt(THETA0)


def sound_mode(particles, phi, k):
    """(damping [1/s], angular frequency [1/s]) of the sound pair of the linear theory at Theta_0."""
    model, transport = _modes(particles, phi, k)
    lam = longitudinal_modes(model, transport, phi, k)
    pair = lam[np.argmax(lam.imag)]
    return -pair.real * math.sqrt(THETA0), pair.imag * math.sqrt(THETA0)


def run_mode(particles, mode, *, phi=1e-4, box_mfp=40.0, n_particles=200_000, seed=0,
             cells_per_mfp=8, dt_mft=0.2, enskog=True, efolds=1.5, n_rec=60, skip_mft=15.0):
    """One run: (s [s], amplitude, t [s]) of the mode (module docstring)."""
    lam = mean_free_path(ClassicalKT(particles, ConstantRestitution(1.0)), phi)
    length = box_mfp * lam
    k = 2.0 * math.pi / length
    om = enskog_collision_frequency(particles, phi, THETA0)
    rate = predicted_rate(particles, phi, k, mode)
    t_skip = skip_mft / om
    t = np.linspace(0.0, t_skip + efolds / rate, n_rec)
    if mode == "shear":
        def velocity(x):
            u = np.zeros((len(x), 3))
            u[:, 1] = U_SHEAR * math.sqrt(THETA0) * np.sin(k * x[:, 0])
            return u
        rows = initial_state(particles, [length], n_particles, THETA0, seed=seed, velocity=velocity)
        rows[:, 3:6] -= rows[:, 3:6].mean(axis=0)
    else:
        rows = initial_state(particles, [length], n_particles, THETA0, seed=seed,
                             density=lambda x: (1 - EPS_HEAT) / (1 + EPS_HEAT * np.cos(k * x[:, 0])),
                             temperature=lambda x: THETA0 * (1 + EPS_HEAT * np.cos(k * x[:, 0])))
        rows[:, 3:6] -= rows[:, 3:6].mean(axis=0)
    cells = max(1, int(round(box_mfp * cells_per_mfp)))
    r = simulate(particles, ConstantRestitution(1.0), None, phi=phi, box=[length], cells=[cells],
                 t_eval=t, state=rows, dt=dt_mft / om, seed=seed, enskog=enskog)
    x = r.centres[0]
    cnt = r.samples
    if mode == "shear":
        amp = 2.0 * np.sum(cnt * r.u[..., 1] * np.sin(k * x), axis=1) / cnt.sum(axis=1)
    else:
        # the entropy mode (N/2) theta' - rho': sound is isentropic, so this combination carries no
        # sound at leading order (the temperature alone carries the sound the start-up excites)
        theta_k = 2.0 * np.mean(r.theta_t * np.cos(k * x), axis=1) / THETA0
        rho_k = 2.0 * np.sum(cnt * np.cos(k * x), axis=1) / cnt.sum(axis=1)
        amp = 0.5 * particles.dim * theta_k - rho_k
    theta = np.sum(cnt * r.theta_t, axis=1) / cnt.sum(axis=1)
    sq = np.sqrt(theta / THETA0)
    s = np.concatenate(([0.0], np.cumsum(0.5 * (sq[1:] + sq[:-1]) * np.diff(r.t))))
    keep = r.t >= t_skip
    return s[keep], amp[keep], r


def fit_rate(s, amp, sound=None):
    """r of amp = A exp(-r s) (+ exp(-G s)(B cos(w s) + C sin(w s)) with the sound's (G, w) given:
    the entropy mode keeps a sound admixture of order k l, the same in every seed, which a pure
    exponential would turn into a bias of the rate), least squares on the amplitude itself (its
    noise is additive and of constant variance; a fit of ln amp is biased where it nears the noise)."""
    from scipy.optimize import curve_fit

    x = s - s[0]
    lin = np.polyfit(x, np.log(np.maximum(np.abs(amp), 1e-300)), 1)
    p0 = [np.exp(lin[1]), max(-lin[0], 1e-12)]
    if sound is None:
        (_, r), _ = curve_fit(lambda x, a, r: a * np.exp(-r * x), x, amp, p0=p0)
        return r
    g, w = sound
    (_, r, _, _), _ = curve_fit(
        lambda x, a, r, b, c: a * np.exp(-r * x) + np.exp(-g * x) * (b * np.cos(w * x) + c * np.sin(w * x)),
        x, amp, p0=p0 + [0.0, 0.0])
    return r


def measure(dim, mode, seeds, fit_sound=True, **kw):
    """Rates over the seeds against the prediction: dict of the numbers the docs quote.
    ``fit_sound``: fit the entropy mode with the linear theory's sound oscillation (heat mode)."""
    p = Particles(dim=dim, diameter=DIAMETER, density=2500.0)
    phi = kw.get("phi", 1e-4)
    lam = mean_free_path(ClassicalKT(p, ConstantRestitution(1.0)), phi)
    k = 2.0 * math.pi / (kw.get("box_mfp", 40.0) * lam)
    pred = predicted_rate(p, phi, k, mode)
    sound = sound_mode(p, phi, k) if mode == "heat" and fit_sound else None
    rates, coll, wall = [], 0, 0.0
    for s in seeds:
        ss, amp, r = run_mode(p, mode, seed=s, **kw)
        rates.append(fit_rate(ss, amp, sound))
        coll += r.info["collisions"]
        wall += r.info["wall_time_s"]
    rates = np.array(rates)
    se = rates.std(ddof=1) / math.sqrt(len(rates)) if len(rates) > 1 else float("nan")
    return {"dim": dim, "mode": mode, "phi": phi, "box_mfp": kw.get("box_mfp", 40.0),
            "k_mfp": k * lam, "seeds": len(rates), "rate_per_s": rates.mean(), "rate_se_per_s": se,
            "predicted_per_s": pred, "ratio": rates.mean() / pred, "ratio_se": se / pred,
            "collisions": coll, "wall_s": wall, "collisions_per_s": coll / wall,
            "rates_per_s": ";".join(f"{v:.6g}" for v in rates)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dim", type=int, default=3)
    ap.add_argument("--mode", choices=("shear", "heat"), default="shear")
    ap.add_argument("--phi", type=float, default=1e-4)
    ap.add_argument("--box", type=float, default=40.0, help="box length in mean free paths")
    ap.add_argument("--n-particles", type=int, default=200_000)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--cells-per-mfp", type=float, default=8.0)
    ap.add_argument("--dt", type=float, default=0.2, help="time step in mean free times")
    ap.add_argument("--boltzmann", action="store_true", help="partners in the own cell (no transfer)")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--output", default="output/benchmarks")
    a = ap.parse_args(argv)
    if a.quick:
        a.n_particles, a.seeds, a.box = 20_000, 2, 20.0
    t0 = time.perf_counter()
    res = measure(a.dim, a.mode, range(a.first_seed, a.first_seed + a.seeds), phi=a.phi, box_mfp=a.box, n_particles=a.n_particles,
                  cells_per_mfp=a.cells_per_mfp, dt_mft=a.dt, enskog=not a.boltzmann)
    res.update(first_seed=a.first_seed, n_particles=a.n_particles, cells_per_mfp=a.cells_per_mfp, dt_mft=a.dt,
               enskog=not a.boltzmann)
    print(f"{a.dim}D {a.mode} phi={a.phi:g} L={a.box:g} l (k l = {res['k_mfp']:.4f}), "
          f"N={a.n_particles}, {a.seeds} seeds, h = l/{a.cells_per_mfp:g}, dt = {a.dt:g} mean free "
          f"times, {'Enskog' if not a.boltzmann else 'Boltzmann'}: rate {res['rate_per_s']:.6g} +- "
          f"{res['rate_se_per_s']:.2g} 1/s, closures {res['predicted_per_s']:.6g} 1/s, ratio "
          f"{res['ratio']:.4f} +- {res['ratio_se']:.4f}; {res['collisions_per_s'] / 1e6:.2f} million "
          f"collisions/s; {time.perf_counter() - t0:.0f} s", flush=True)
    out = Path(a.output)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "dsmc_transport.csv"
    new = not path.exists()
    with path.open("a") as fh:
        if new:
            fh.write(",".join(res) + "\n")
        fh.write(",".join(str(v) for v in res.values()) + "\n")
    print(f"appended to {path}")


if __name__ == "__main__":
    main()
