"""The hydrodynamic level's stepper "hydro": the compiled, cached Strang-split SSP-RK2
finite-volume step of continuum.discretisation.hydro_kernels (serial).

Per step: half an exact local sink step, SSP-RK2 of the transport operator (MC-limited
reconstruction, HLL fluxes, centred viscous and heat fluxes), the other half of the sink; the
step obeys the acoustic CFL, the diffusion limit and the accuracy (fraction of the local cooling
time); a step that leaves the fluid range is rejected and halved, never clipped. The diffusive
fluxes are explicit inside the SSP-RK2 stages, or split off and super-time-stepped by RKL2 around
the hyperbolic stages (``diffusion``), so that the step is set by the acoustic CFL alone.
"""

from __future__ import annotations

import numpy as np

from continuum.discretisation import hydro_kernels as hk
from continuum.discretisation.rkl2 import MAX_STAGES
from continuum.equations.hydro import HydroPDE, status_message
from continuum.errors import SolverFailure
from continuum.steppers.base import SigintFlag, StepBudget, Stepper, controller_dt


class HydroSolver(Stepper):
    """py-pde solver "hydro": the compiled, cached Strang-split SSP-RK2 finite-volume stepper of
    continuum.discretisation.hydro_kernels (serial).

    ``cfl`` (acoustic Courant number, default 0.4), ``cfl_diff`` (fraction of the explicit
    diffusion limit, 0.8; of RKL2's stability interval when super-time-stepped), ``accuracy``
    (largest fraction of the local cooling time per step, 0.05), ``adaptive`` (False: the
    controller's fixed ``dt``, never rejected), ``viscous`` (False: Euler equations with the sink,
    for checks against inviscid solutions), ``diffusion`` ("explicit": the diffusive fluxes inside
    the stages, the step within the explicit diffusion limit; "sts": RKL2 super-time-stepping of
    them in a Strang split around the hyperbolic stages, at most ``sts_max`` stages per half step;
    "auto", the default: super-time-stepped in the steps whose acoustic limit exceeds STS_SWITCH
    times the explicit diffusion limit, where it is the cheaper), ``max_steps``.
    ``info`` counts the steps, the rejected steps and the dissipated energy.
    """

    name = "hydro"
    levels = ("hydrodynamic",)
    default_for = ("hydrodynamic",)
    exact_sink = True
    options = ("accuracy", "adaptive", "backend", "dt", "cfl", "cfl_diff", "viscous", "diffusion", "sts_max",
               "max_steps")
    #: "auto" super-time-steps a step whose acoustic limit is more than this multiple of the explicit
    #: diffusion limit: the ratio above which it is the faster at equal accuracy (docs/design.md 4.7,
    #: benchmarks/bench_hydro_sts.py)
    STS_SWITCH = 6.0
    DIFFUSION = ("auto", "explicit", "sts")
    accuracy_help = "the largest fraction of the local cooling time per step (default 0.05)"
    summary = "hydrodynamic level: finite volumes, MC-limited HLL fluxes, SSP-RK2, split exact sink"

    def __init__(self, pde, *, backend="numba", cfl=0.4, cfl_diff=0.8, accuracy=0.05, adaptive=True,
                 viscous=True, diffusion="auto", sts_max=MAX_STAGES, max_steps=10 ** 9):
        super().__init__(pde, backend=backend)
        if not isinstance(pde, HydroPDE):
            raise TypeError("the hydro solver integrates a continuum.equations.hydro.HydroPDE")
        self.cfl = self.check_fraction("cfl", cfl)
        self.cfl_diff = self.check_fraction("cfl_diff", cfl_diff)
        self.accuracy = self.check_fraction("accuracy", accuracy)
        self.adaptive, self.viscous, self.max_steps = bool(adaptive), bool(viscous), int(max_steps)
        if diffusion not in self.DIFFUSION:
            raise ValueError(f"diffusion must be one of {', '.join(map(repr, self.DIFFUSION))}, got {diffusion!r}")
        if not (isinstance(sts_max, (int, np.integer)) and 2 <= sts_max <= 10 ** 4):
            raise ValueError(f"sts_max (RKL2 stages per half step) must be an integer in [2, 10000], got {sts_max!r}")
        self.diffusion, self.sts_max = diffusion, int(sts_max)
        # the loop's arguments: most stages (0: explicit diffusion) and the switch ratio
        self._sts = (0 if diffusion == "explicit" else self.sts_max,
                     0.0 if diffusion == "sts" else self.STS_SWITCH if diffusion == "auto" else np.inf)

    def fixed_step_limit(self, state):
        """The largest fixed step [s] accepted from ``state``: the hydrodynamic PDE's acoustic and
        diffusive limit (HydroPDE.explicit_step_limit), the acoustic one alone when the diffusion
        may be super-time-stepped or is off."""
        if self._sts[0] == 0 and self.viscous:
            return self.pde.explicit_step_limit(state)
        amax, _, _ = self.pde.step_rates(state, False)
        return self.pde.FIXED_STEP_FACTOR / amax if amax > 0 else float("inf")

    def first_step(self, state):
        """(dt [s], limit, rate [1/s]) of the first adaptive step from ``state``: the acoustic CFL or the
        explicit diffusion limit ("cells": set by the grid) or the accuracy ("accuracy")."""
        amax, dmax, rate = self.pde.step_rates(state, self.viscous)
        acoustic = self.cfl / amax if amax > 0 else np.inf
        accuracy = self.accuracy / rate if rate > 0 else np.inf
        sts_max, switch = self._sts
        diffusive = self.cfl_diff / dmax if self.viscous and dmax > 0 else np.inf
        if sts_max > 0 and min(acoustic, accuracy) > switch * diffusive:  # (the loop's choice)
            diffusive *= 0.5 * (sts_max * sts_max + sts_max - 2.0)
        limits = {"cells": min(acoustic, diffusive), "accuracy": accuracy}
        name = min(limits, key=limits.get)
        return float(limits[name]), name, rate

    def make_stepper(self, state, dt=None):
        eq = self.pde
        pr = eq.problem
        self.info.update({"steps": 0, "rejected": 0, "cfl": self.cfl, "accuracy": self.accuracy,
                          "dt_adaptive": self.adaptive, "dt_min": float("inf"), "dt_max": 0.0})
        if not self.adaptive:
            if dt is None or not dt > 0:
                raise ValueError("the hydro solver with adaptive=False needs dt > 0")
            self.info["dt"] = float(dt)
        dt_fixed = 0.0 if self.adaptive else float(dt)
        solver = self
        vol = float(np.prod(pr.h[:pr.nd]))

        def stepper(state, t_start, t_end):
            U = pr.padded(np.asarray(state.data, float))
            status, *_ = hk.check_state(U, pr.nd, pr.ncomp, pr.rot, pr.rho, pr.packing, pr.g, pr.n)
            if status != hk.OK:
                raise SolverFailure(status_message(pr, status, (-1, -1, -1), t_start))
            # the loop in calls of bounded wall time, its state carried: the same steps as one call
            carry = np.zeros(hk.CARRY)
            budget = StepBudget(U[0].size, solver.max_steps)
            t, steps = float(t_start), 0
            with SigintFlag() as sigint:  # Ctrl-C raised between the calls, never lost in a callback
                while True:
                    out = hk.advance_from(U, t, float(t_end), dt_fixed, solver.cfl, solver.cfl_diff,
                                          solver.accuracy, 0.0, budget.next(), pr.nd, pr.ncomp, pr.rot,
                                          float(pr.n_dof), pr.rho, pr.packing, pr.h, pr.g, pr.n, pr.periodic,
                                          solver.viscous, pr.transport_args, pr.sink, pr.wall_args, carry,
                                          *solver._sts)
                    t, n_steps, rejected, removed, status, ci, cj, ck, dmin, dmax = out
                    budget.spent(n_steps)
                    steps += int(n_steps)
                    solver.info["steps"] += int(n_steps)
                    solver.info["rejected"] += int(rejected)
                    solver.info["dt_min"] = min(solver.info["dt_min"], float(dmin))
                    solver.info["dt_max"] = max(solver.info["dt_max"], float(dmax))
                    if status != hk.MAX_STEPS or budget.left <= 0:
                        break
                    sigint.check()
                    if solver.partial is not None:
                        solver.partial(t)
            eq.dissipated_J += float(removed) * vol  # the segment's, summed as by one call
            solver.info["dt"] = controller_dt(t_start, t, steps, dt_fixed)  # py-pde's time tolerances
            if status != hk.OK:
                why = status_message(pr, status, (ci, cj, ck), t, pr.unpadded(U), steps)
                if dt_fixed > 0:
                    why = why.replace("and shorter steps did not help", f"with the fixed step dt = {dt_fixed:g} s "
                                      "(use a smaller dt or the adaptive default)")
                raise SolverFailure(why)
            state.data[...] = pr.unpadded(U)
            return t

        return stepper
