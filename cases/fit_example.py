"""A synthetic 'measured' cooling curve for the fitting example (README, "Fitting a measured cooling curve").

The steel-bead monolayer (2D, d = 2 mm, q = 0.4, phi = 0.2) cooled by Model II with the paper's
e(v) (e0 = 0.9, A = 0.4, Va^2 = 0.02 m^2/s^2) and Coulomb friction (mu = 0.6, beta0 = 0.1) from
Theta_T0 = 2.5e-2 m^2/s^2 and Theta_R0 = 1e-2 m^2/s^2 (a gas stirred harder than it spins),
sampled at log-spaced times with a Gaussian error of 3 % of the true value on Theta_T and
Theta_R; the true sigma is written beside each value, as a particle-tracking analysis would.
Then

    granular-cooling fit output/fit_example/measured_cooling.csv --model model-ii \\
        --restitution velocity --free e0,A,Va,mu,beta0,theta_r0 --output output/fit_example/fit

recovers the parameters. Output: ``measured_cooling.csv`` (t_s, theta_t_m2_s2,
sigma_theta_t_m2_s2, theta_r_m2_s2, sigma_theta_r_m2_s2), ``truth.json``, ``params.json``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cases._common import (DEFAULT_PHI, STEEL_A, STEEL_BETA0, STEEL_DENSITY_KG_M3, STEEL_DIAMETER_M, STEEL_E0,
                           STEEL_MU, STEEL_VA2_M2_S2, cli, param, run_case)
from closures import Particles
from continuum.fit import ModelSetup, simulate, write_cooling_csv
from continuum.io.files import write_json

NAME = "fit_example"


@dataclass(frozen=True)
class Params:
    model: str = param("model-ii", "model that generates the curve")
    restitution: str = param("velocity", "constant or velocity")
    e0: float = param(STEEL_E0, "e0 of Eq. (1)")
    A: float = param(STEEL_A, "A of Eq. (1)")
    va2: float = param(STEEL_VA2_M2_S2, "Va^2 of Eq. (1) [m^2/s^2]")
    mu: float = param(STEEL_MU, "friction coefficient")
    beta0: float = param(STEEL_BETA0, "sticking tangential restitution")
    phi: float = param(DEFAULT_PHI, "area fraction")
    theta_t0: float = param(2.5e-2, "Theta_T at t = 0 [m^2/s^2]")
    theta_r0: float = param(1e-2, "Theta_R at t = 0 [m^2/s^2]")
    t_first: float = param(0.02, "first sample time [s]")
    t_end: float = param(30.0, "last sample time [s]")
    n_times: int = param(60, "number of log-spaced sample times")
    noise: float = param(0.03, "relative standard deviation of the measurement error")
    seed: int = param(2024, "random seed")


def truth(p: Params) -> dict:
    return {"e0": p.e0, "A": p.A, "Va": p.va2 ** 0.5, "e": p.e0, "mu": p.mu, "beta0": p.beta0, "phi": p.phi,
            "theta_t0": p.theta_t0, "theta_r0": p.theta_r0}


def produce(p: Params, out) -> dict:
    particles = Particles.monolayer_spheres(STEEL_DIAMETER_M, STEEL_DENSITY_KG_M3)
    setup = ModelSetup(particles, p.model, p.restitution)
    t = np.geomspace(p.t_first, p.t_end, p.n_times)
    series = ("theta_t", "theta_r") if setup.rotating else ("theta_t",)
    data = simulate(setup, truth(p), t, series=series, noise=p.noise, seed=p.seed)
    path = write_cooling_csv(out.directory / "measured_cooling.csv", data,
                             comments=[f"synthetic: {setup.label} e, {p.noise:.0%} Gaussian relative error, "
                                       f"seed {p.seed} (python -m cases.{NAME})", "SI units"])
    out.files.append(path)
    out.files.append(write_json(out.directory / "truth.json", truth(p)))
    return {"n_points": data.n_points(), "theta_t_last": float(data.values["theta_t"][-1])}


def main(argv=None):
    return run_case(NAME, __doc__, Params(), produce, argv)


if __name__ == "__main__":
    cli(main)
