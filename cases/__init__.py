"""Runnable cases: one module per figure of Duan & Feng, plus the main steel-monolayer case.

Each module runs as ``python -m cases.<name> [--output DIR] [--force] [parameter flags]``
and writes a PNG, a CSV and ``params.json`` atomically (see :mod:`cases._common`).

=============================  =====================================================
module                         figure
=============================  =====================================================
``fig1_restitution``           Fig. 1: e against normal impact speed (Eq. 1)
``fig3_critical_angle``        Fig. 3: theta_c and beta_f against impact speed
``fig4_effective_restitution`` Fig. 4: e_eff against mu, Model I and literature fits
``fig5_beta0``                 Fig. 5: effect of beta0 on Model I's e_eff and lam q
``fig6_model_comparison``      Fig. 6: Model I vs Model II for three Theta_R0
``fig7_effective_restitution_time``  Fig. 7: e_eff(t), Model I vs Model II
``steel_monolayer``            Figs. 8 and 9: cooling of the steel-bead monolayer
``all_figures``                all of the above into ``output/figures/<name>``
=============================  =====================================================
"""

#: Case modules in paper order (used by ``cases.all_figures``).
CASES = (
    "fig1_restitution",
    "fig3_critical_angle",
    "fig4_effective_restitution",
    "fig5_beta0",
    "fig6_model_comparison",
    "fig7_effective_restitution_time",
    "steel_monolayer",
)
