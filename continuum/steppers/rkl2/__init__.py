"""The rkl2 stepper: a second-order, long-step solver for the conduction level, RKL2
super-time-stepping Strang-split with the local sink step (the py-pde solver "rkl2").

One step of length dt is the Strang splitting S(dt/2) D(dt) S(dt/2) of the local sink S (exact
or second order and positive for any step) and the conduction D, integrated by the
Runge-Kutta-Legendre method of second order (RKL2; Meyer, Balsara & Aslam 2014, J. Comput. Phys.
257, 594, Eqs. 16-18) with s stages chosen anew every step from the conduction's stiffness. Error
control (``adaptive=True``, the default) by the one-evaluation rkc estimate (the default; or step
doubling, its local extrapolation, the history estimate), the accuracy an error per local cooling
time; with ``high_order`` (the default) each step is the cheaper per unit time of the RKL2 step and
a Dormand-Prince 5(4) step of the whole level unsplit. Serial; one compiled loop over the flattened
ghost-padded layout serves 1D, 2D and 3D.

Modules (each docstring states its part of the method):
  - tableau: the RKL2 coefficients (rkl2_coefficients), stability_bound, stages_for,
    error_constant, MAX_STAGES; the DP5 tableau DP_A, DP_E, DP5_STABILITY; the work constants
    DP5_COST, RKL2_STEP_COST.
  - stages: the compiled passes over the ghost-padded arrays (ghosts and psi, the conduction
    operator, the stage rows) and the RKL2 step D (rkl2_rows; the flat form rkl2).
  - sink: the local sink step (sink, sink_rows) and the Strang step (strang), with the
    conduction's Haff time (haff_conduction) and the stage choice.
  - rate: the whole level's rate, conduction plus sink, in U = Theta^{-1/2} (full_rate), and
    the state's extreme rates (state_rates).
  - estimators: the accuracy contract and the error estimates: rkc (rkc_estimate), doubling
    (difference), history (rates, history_estimate), extrapolated (extrapolate), DP5's embedded
    estimate (dp_error); ESTIMATORS, HISTORY_FACTOR, CHECK_EVERY, RKC_ROUNDOFF.
  - dp5: the DP5 step (dp5) and the choice between it and the RKL2 step.
  - loop: the compiled adaptive loop (loop) and the records it reads (grid_record, row_record,
    loop_record).
  - solver: the py-pde solver class RKL2Solver; importing it registers "rkl2" with py-pde.

Imports: the package may import closures, continuum.errors, continuum.discretisation and
continuum.steppers.base, and nothing else of continuum; its modules import only each other's
public names. Measurements (timings, errors, step counts): docs/performance/rkl2.md.
"""

from continuum.discretisation.rkl2 import MAX_STAGES, rkl2_coefficients, stability_bound, stages_for
from continuum.steppers.rkl2.estimators import ESTIMATORS, HISTORY_FACTOR
from continuum.steppers.rkl2.loop import grid_record, loop_record, row_record
from continuum.steppers.rkl2.solver import RKL2Solver
from continuum.steppers.rkl2.tableau import (DP5_COST, DP5_STABILITY, DP_A, DP_E, RKL2_STEP_COST,
                                             error_constant)

__all__ = ["RKL2Solver", "MAX_STAGES", "ESTIMATORS", "HISTORY_FACTOR", "stability_bound", "stages_for",
           "rkl2_coefficients", "error_constant", "DP_A", "DP_E", "DP5_STABILITY", "DP5_COST", "RKL2_STEP_COST",
           "grid_record", "row_record", "loop_record"]
