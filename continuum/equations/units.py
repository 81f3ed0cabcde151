"""Units of the per-frame statistics: which extent an extensive quantity of a grid is per.

No physics, no numerics: a grid may have fewer axes than the particles have dimensions (a 1D
column of 3D spheres), and then an energy summed over its cells is per m^2 of cross-section.
"""

from __future__ import annotations

#: The per-frame statistics of the conduction level (statistics.csv columns; the energy's unit
#: suffix follows :func:`per_extent`).
STATS_COLUMNS = ["t_s", "theta_t_mean_m2_s2", "theta_t_min_m2_s2", "theta_t_max_m2_s2",
                 "theta_r_mean_m2_s2", "energy_J"]


def per_extent(particles, grid):
    """The unit suffix of an extensive quantity summed over a grid with fewer axes than the
    particles have dimensions: "" (the full box), "_per_m" (one axis missing: per metre of it) or
    "_per_m2" (two missing: per m^2 of cross-section)."""
    missing = int(particles.dim) - int(grid.num_axes)
    return {0: "", 1: "_per_m", 2: "_per_m2"}[missing]
