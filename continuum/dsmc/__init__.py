"""Direct simulation Monte Carlo of homogeneous cooling: the package's own particle truth.

Holds: :mod:`~continuum.dsmc.simulation` (the exact-thinning DSMC of the Boltzmann-Enskog jump
process) and :mod:`~continuum.dsmc.rng` (the seedable xoshiro256+ generator of its compiled loop).

May import: closures (collision map, DSMC formulas, g0), numpy, numba. Nothing else of continuum.
"""

from continuum.dsmc.simulation import DSMCResult, initial_state, simulate  # noqa: F401
