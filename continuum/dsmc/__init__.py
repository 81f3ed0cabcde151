"""Direct simulation Monte Carlo of granular gases: the package's own particle truth.

Holds: :mod:`~continuum.dsmc.simulation` (the exact-thinning DSMC of the homogeneous
Boltzmann-Enskog jump process), :mod:`~continuum.dsmc.spatial` (the DSMC of inhomogeneous flow in
1D/2D/3D boxes: Enskog simulation Monte Carlo with walls and cell sampling) and
:mod:`~continuum.dsmc.rng` (the seedable xoshiro256+ generator of their compiled loops).

May import: closures (collision map, DSMC formulas, g0), numpy, numba. Nothing else of continuum.
"""

from continuum.dsmc.simulation import DSMCResult, initial_state, simulate  # noqa: F401
