"""The py-pde solver "rkl2" (:class:`RKL2Solver`): the rkl2 stepper's options, its checks, and the
call of the compiled loop (loop.py) on a state of the conduction level. Defining the class
registers the solver with py-pde (continuum.steppers.base.Stepper subclasses py-pde's SolverBase).
"""

from __future__ import annotations

import math

import numpy as np

from continuum.discretisation.rkl2 import MAX_STAGES, stability_bound
from continuum.errors import SolverFailure
from continuum.steppers.base import Stepper, controller_dt, interruptible, padded_theta, start_rate
from continuum.steppers.rkl2.estimators import ESTIMATORS, HISTORY_FACTOR
from continuum.steppers.rkl2.loop import loop, loop_record

class RKL2Solver(Stepper):
    """py-pde solver "rkl2": Strang-split RKL2 super-time-stepping with the local sink step,
    second order in time, error control by the rkc estimate, and DP5 steps where they are
    cheaper (serial; the method: continuum.steppers.rkl2 and its modules' docstrings).

    Parameters: ``accuracy`` (relative error per local cooling time, default 1e-4), ``cfl``
    (fraction of the RKL2 stability interval used, default 0.9), ``adaptive`` (default True;
    False takes the controller's ``dt`` as fixed Strang steps), ``max_stages`` per RKL2 step
    (default 500), ``max_steps`` per call, ``estimator`` ("rkc", the default; "doubling",
    "extrapolated", "history": estimators.py), ``high_order`` (default True: with the rkc
    estimate each step is the cheaper of the RKL2 step and a DP5 step; dp5.py),
    ``haff_conduction`` (default True: with constant X the conduction step runs over dt
    closures.kernels.haff_conduction_time, the conductivity's mean over the cooling step; False:
    plain Strang; sink.py).
    ``info``: steps, rejected, stages (RKL2 stages of all attempts, plus 2 per rkc estimate, plus
    int(DP5_COST) per DP5 attempt: the work measure), dp5_steps (accepted DP5 steps).

    The conduction level's default solver (continuum.scene.scene.DEFAULT_SOLVER). Its errors at
    the default accuracy on the scenes: docs/performance/rkl2.md.
    """

    name = "rkl2"
    levels = ("conduction",)
    default_for = ("conduction",)
    #: the interval of its most stages (MAX_STAGES) at its default cfl 0.9
    stability = 0.9 * stability_bound(MAX_STAGES)
    exact_sink = True
    options = ("accuracy", "adaptive", "backend", "dt", "cfl", "max_stages", "max_steps", "estimator", "history_factor",
               "high_order", "haff_conduction")
    accuracy_help = "the relative error per local cooling time (default 1e-4)"
    work_bytes_per_variable = 128.0
    summary = "conduction level: second order, long steps"

    def __init__(self, pde, *, backend="numba", cfl=0.9, accuracy=1e-4, adaptive=True, max_stages=MAX_STAGES,
                 max_steps=10 ** 9, estimator="rkc", history_factor=HISTORY_FACTOR, high_order=True,
                 haff_conduction=True):
        super().__init__(pde, backend=backend)
        self.cfl, self.accuracy = self.check_fraction("cfl", cfl), self.check_fraction("accuracy", accuracy)
        self.adaptive, self.max_steps = adaptive, int(max_steps)
        if estimator not in ESTIMATORS:
            raise ValueError(f"estimator must be one of {sorted(ESTIMATORS)}, got {estimator!r}")
        self.estimator = estimator
        self.high_order = bool(high_order)
        self.haff_conduction = bool(haff_conduction)
        self.history_factor = float(history_factor)
        if int(max_stages) < 2:
            raise ValueError(f"max_stages must be >= 2, got {max_stages!r}")
        self.max_stages = int(max_stages)

    def make_stepper(self, state, dt=None):
        self.check_level()
        problem = self.pde.problem
        grid = state.grid
        n = grid.num_axes
        self.info.update({"steps": 0, "rejected": 0, "stages": 0, "dp5_steps": 0, "dt_adaptive": self.adaptive,
                          "cfl": self.cfl, "accuracy": self.accuracy, "max_stages": self.max_stages})
        if not self.adaptive:
            if dt is None:
                raise ValueError("the rkl2 solver with adaptive=False needs dt")
            self.info["dt"] = float(dt)
        dt_fixed = 0.0 if self.adaptive else float(dt)
        G, vidx, S = loop_record(problem, grid, self.cfl, self.max_stages, self.haff_conduction)
        full_shape = tuple(m + 2 for m in grid.shape)
        valid = tuple(slice(1, -1) for _ in range(n))
        rotating = problem.rotating
        solver = self

        def stepper(state, t_start, t_end):
            F = padded_theta(state, rotating)
            R = np.array(state.data[1], float).ravel() if rotating else np.zeros(vidx.size)
            # the first step from the state alone (a resumed run takes the same steps): the local
            # error of a step ~ (r dt)^3 against the tolerance accuracy r dt gives dt ~ sqrt(accuracy)/r
            r0 = start_rate(problem, state.data[0] if rotating else state.data, R)
            dt0 = 0.5 * math.sqrt(solver.accuracy) / r0 if r0 > 0 else float(t_end - t_start)
            t, steps, rejected, stages, status, F_out, R_out, dp5 = interruptible(
                loop, F.ravel(), R, float(t_start), float(t_end), dt0, dt_fixed, solver.accuracy, solver.max_steps,
                ESTIMATORS[solver.estimator], solver.history_factor, solver.high_order, G, S)
            solver.info["steps"] += int(steps)
            solver.info["dp5_steps"] += int(dp5)
            solver.info["rejected"] += int(rejected)
            solver.info["stages"] += int(stages)
            solver.info["dt"] = controller_dt(t_start, t, steps, dt_fixed)
            if status == 1:
                raise SolverFailure(f"the rkl2 step produced a non-positive or non-finite temperature at t = {t:g} s "
                                    + ("(the fixed dt is too long for this front: lower dt)" if dt_fixed
                                       else "(the state given was not positive)"))
            if status == 2:
                raise SolverFailure(f"the fixed dt = {dt_fixed:g} s needs more than max_stages = {solver.max_stages} "
                                    f"RKL2 stages at t = {t:g} s: lower dt or raise max_stages")
            if status == 3:
                raise SolverFailure(f"the rkl2 step fell below 1e-14 t at t = {t:g} s: the error control cannot "
                                    "meet the accuracy")
            out = F_out.reshape(full_shape)[valid]
            if rotating:
                state.data[0] = out
                state.data[1] = R_out.reshape(grid.shape)
            else:
                state.data[...] = out
            return t

        return stepper
