"""Fig. 3: effect of a velocity-dependent e on the critical angle theta_c and on beta_f.

theta_c (Eq. 12) and the sliding tangential restitution beta_f (after Eq. 12) against the
normal impact speed, for mu = 0.1 and 0.6, beta0 = 0.1, q = 0.4, with the constant e = 0.9
and with e(v) of Eq. (1) (e0 = 0.9, A = 0.4, Va^2 = 0.02 m^2/s^2).

beta_f also depends on the impact angle theta between the contact velocity g and the normal
k, which the paper does not state for its figure. It is the case parameter ``impact_angle_deg``
(default 80 degrees): above theta_c for both friction coefficients at every impact speed
(theta_c is about 31 degrees for mu = 0.1 and at most 75 degrees for mu = 0.6), so every
plotted beta_f belongs to a sliding collision. The angle is written on the figure.

Output: ``fig3_critical_angle.png``, ``fig3_critical_angle.csv`` (``v_m_s`` and, per mu and
restitution, ``theta_c_deg_...`` and ``beta_f_...``), ``params.json``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cases._common import (STEEL_A, STEEL_BETA0, STEEL_E0, STEEL_VA2_M2_S2, add_note,
                           cli, new_figure, param, run_case)
from closures import ConstantRestitution, CoulombFriction, VelocityDependentRestitution

NAME = "fig3_critical_angle"


@dataclass(frozen=True)
class Params:
    mus: tuple = param((0.1, 0.6), "friction coefficients mu")
    beta0: float = param(STEEL_BETA0, "sticking tangential restitution beta0")
    q: float = param(0.4, "q = 4I/(m d^2) (0.4: solid sphere)")
    e0: float = param(STEEL_E0, "constant e, and e0 of Eq. (1)")
    A: float = param(STEEL_A, "A of Eq. (1)")
    va2: float = param(STEEL_VA2_M2_S2, "Va^2 of Eq. (1) [m^2/s^2]")
    impact_angle_deg: float = param(
        80.0, "impact angle theta between g and k at which beta_f is evaluated [deg]; "
              "above theta_c for the default mu values, i.e. a sliding collision")
    v_max: float = param(1.0, "largest normal impact speed [m/s]")
    n_points: int = param(401, "number of impact speeds")


def _key(mu: float) -> str:
    return f"mu{mu:g}".replace(".", "p")


def produce(p: Params, out) -> dict:
    v = np.linspace(0.0, p.v_max, p.n_points)
    restitutions = {
        "const_e": (ConstantRestitution(p.e0), rf"constant $e={p.e0:g}$", "--"),
        "e_of_v": (VelocityDependentRestitution(e0=p.e0, A=p.A, Va=p.va2 ** 0.5),
                   r"$e(v)$, Eq. (1)", "-"),
    }
    theta = np.deg2rad(p.impact_angle_deg)
    cols = {"v_m_s": v}
    fig, axes = new_figure(1, 2, width=9.0, height=3.8)
    ax_c, ax_b = axes[0]
    colors = ["tab:blue", "tab:red", "tab:green", "tab:purple"]
    sliding = True
    for i, mu in enumerate(p.mus):
        fr = CoulombFriction(mu, p.beta0)
        for key, (rest, label, ls) in restitutions.items():
            e = rest.e(v)
            th_c = np.rad2deg(fr.theta_c(e, p.q))
            b_f = fr.beta_f(theta, e, p.q)
            sliding &= bool(np.all(p.impact_angle_deg >= th_c))
            cols[f"theta_c_deg_{_key(mu)}_{key}"] = th_c
            cols[f"beta_f_{_key(mu)}_{key}"] = b_f
            lab = rf"$\mu={mu:g}$, {label}"
            ax_c.plot(v, th_c, color=colors[i % 4], ls=ls, label=lab)
            ax_b.plot(v, b_f, color=colors[i % 4], ls=ls, label=lab)
    out.csv(f"{NAME}.csv", cols,
            [f"beta0={p.beta0:g}, q={p.q:g}; beta_f at impact angle {p.impact_angle_deg:g} deg",
             "theta_c from Eq. (12) with e = e(v) or constant e"])

    ax_c.set_xlabel("normal impact speed [m/s]")
    ax_c.set_ylabel(r"critical angle $\theta_c$ [deg]")
    ax_c.set_ylim(0.0, 90.0)
    ax_c.set_xlim(0.0, p.v_max)
    ax_b.set_xlim(0.0, p.v_max)
    ax_c.set_title(rf"(a) critical angle, $\beta_0={p.beta0:g}$, $q={p.q:g}$")
    ax_c.legend(loc="center right")
    ax_b.set_xlabel("normal impact speed [m/s]")
    ax_b.set_ylabel(r"sliding tangential restitution $\beta_f$")
    ax_b.set_ylim(-1.0, 0.0)
    ax_b.set_title(r"(b) $\beta_f$ of a sliding collision")
    ax_b.legend(loc="center right")
    add_note(ax_b, rf"impact angle $\theta={p.impact_angle_deg:g}^\circ$ (case parameter)"
             + ("" if sliding else r"; not sliding everywhere ($\theta<\theta_c$)"),
             loc="lower right")
    out.figure(fig, f"{NAME}.png")
    return {"all_sliding_at_impact_angle": sliding}


def main(argv=None):
    return run_case(NAME, __doc__, Params(), produce, argv)


if __name__ == "__main__":
    cli(main)
