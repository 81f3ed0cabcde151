"""Fig. 1: normal restitution coefficient e against the normal impact speed.

The velocity-dependent fit of Eq. (1), e(v) = e0 [1 - A exp(-(v/Va)^2)] with the paper's
steel values e0 = 0.9, A = 0.4, Va^2 = 200 cm^2/s^2 = 0.02 m^2/s^2, over 0 to 1 m/s, and the
constant e = 0.9 usually quoted for steel. The paper's figure also shows the measurements
of Grasselli et al. (2009, microgravity) and Sorace et al. (2009, pendulum); those data are
not available here and are not plotted (the figure says so).

Output: ``fig1_restitution.png``, ``fig1_restitution.csv`` (``v_m_s``,
``e_velocity_dependent``, ``e_constant``), ``params.json``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cases._common import (NO_EXPERIMENT, STEEL_A, STEEL_E0, STEEL_VA2_M2_S2, add_note,
                           cli, new_figure, param, run_case)
from closures import ConstantRestitution, VelocityDependentRestitution

NAME = "fig1_restitution"


@dataclass(frozen=True)
class Params:
    e0: float = param(STEEL_E0, "e0 of Eq. (1), also the constant e (dimensionless)")
    A: float = param(STEEL_A, "A of Eq. (1) (dimensionless)")
    va2: float = param(STEEL_VA2_M2_S2, "Va^2 of Eq. (1) [m^2/s^2] (paper: 200 cm^2/s^2)")
    v_max: float = param(1.0, "largest normal impact speed plotted [m/s]")
    n_points: int = param(401, "number of impact speeds")


def produce(p: Params, out) -> dict:
    v = np.linspace(0.0, p.v_max, p.n_points)
    e_v = VelocityDependentRestitution(e0=p.e0, A=p.A, Va=p.va2 ** 0.5).e(v)
    e_c = ConstantRestitution(p.e0).e(v)
    out.csv(f"{NAME}.csv", {"v_m_s": v, "e_velocity_dependent": e_v, "e_constant": e_c},
            ["v: normal impact speed |c12.k|; e(v) from Eq. (1)"])

    fig, ax = new_figure(width=5.0, height=3.6)
    ax = ax[0, 0]
    ax.plot(v, e_v, color="tab:blue",
            label=rf"Eq. (1): $e_0={p.e0:g}$, $A={p.A:g}$, $V_a^2={p.va2:g}$ m$^2$/s$^2$")
    ax.plot(v, e_c, color="0.3", ls="--", label=rf"constant $e={p.e0:g}$")
    ax.set_xlabel(r"normal impact speed $c_{12}\cdot k$ [m/s]")
    ax.set_ylabel(r"restitution coefficient $e$")
    ax.set_xlim(0.0, p.v_max)
    ax.set_ylim(0.0, 1.0)
    ax.legend(loc="center right")
    add_note(ax, NO_EXPERIMENT.format(src="Grasselli et al. (2009)\nand Sorace et al. (2009)"))
    ax.set_title("Fig. 1: velocity-dependent restitution of steel")
    out.figure(fig, f"{NAME}.png")
    return {"e_at_v0": float(e_v[0]), "e_at_v_max": float(e_v[-1])}


def main(argv=None):
    return run_case(NAME, __doc__, Params(), produce, argv)


if __name__ == "__main__":
    cli(main)
