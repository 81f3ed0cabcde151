"""Where a time stepper fails on the field equation, the run raises a clear error.

Measured traps (notes/py-pde-probe.md section 7, P6, P15, P16): py-pde's fixed steppers do not
check for NaN, a diverging run with no tracker returns an all-NaN field marked successful, and
a smooth symmetric start hides the instability. So:

* FieldRun refuses, up front, a fixed explicit step beyond the stepper's stability limit at the
  initial temperature (ValueError naming the solver; nothing is compiled);
* past that refusal (bypassed here, as bench_stability.py does to map the real limits), an
  unstable run from a noisy start ends in SolverFailure, never in a returned field;
* the Picard iterations of ``implicit`` and ``crank-nicolson`` beyond their convergence range
  raise py-pde's ConvergenceError (or SolverFailure), never return garbage.

Small grids (16^2, a few dozen steps); each py-pde solver compiles once (~1-3 s on an idle core).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

pde = pytest.importorskip("pde")

from pde.solvers.base import ConvergenceError  # noqa: E402

from cases.scenes import hot_spot  # noqa: E402
from continuum.errors import SolverFailure  # noqa: E402
from continuum.run.loop import FieldRun  # noqa: E402
from continuum.steppers import solver_names, traits

EXPLICIT = ["euler", "runge-kutta", "adams-bashforth", "fused"]


@pytest.fixture(scope="module")
def noisy_hot_spot():
    """A 16^2 hot spot with 1e-6 relative noise (the smooth start hides the instability: P15)."""
    eq, state = hot_spot(cells=16, length=0.05, width=0.007, level="conduction").field_pde()
    rng = np.random.default_rng(1)
    state.data[...] *= 1.0 + 1e-6 * rng.standard_normal(state.data.shape)
    return eq, state


def _limit(eq, state, name):
    """The fixed-step limit FieldRun enforces for ``name`` at the initial state [s]."""
    bound = eq.explicit_rate_bound(float(state.data.max()), sink=(name != "fused"))
    return traits(name).stability / bound


def _run(eq, state, name, dt, n_steps=(10, 20, 40), bypass=False):
    opts = {"dt": dt}
    if name == "fused":
        opts["adaptive"] = False
    run = FieldRun(eq, state, np.array((0,) + tuple(n_steps)) * dt, solver=name, solver_options=opts,
                   keep_snapshots=False)
    if bypass:
        run.driver.check = lambda *a: None
    return run.run()


@pytest.mark.parametrize("name", EXPLICIT)
def test_fixed_step_beyond_limit_is_refused(noisy_hot_spot, name):
    eq, state = noisy_hot_spot
    dt = 1.05 * _limit(eq, state, name)
    with pytest.raises(ValueError, match=f"'{name}'") as err:
        _run(eq, state, name, dt)
    assert "limit" in str(err.value)


@pytest.mark.parametrize("name", EXPLICIT)
def test_fixed_step_at_limit_is_accepted(noisy_hot_spot, name):
    """The refusal is not over-eager: 0.9x the limit passes the check (nothing is run here)."""
    eq, state = noisy_hot_spot
    run = FieldRun(eq, state, [0.0, 1.0], solver=name,
                   solver_options={"dt": 0.9 * _limit(eq, state, name), "adaptive": False})
    run.driver.check(run, state)


@pytest.mark.parametrize("name", EXPLICIT)
def test_unstable_fixed_step_raises_solver_failure(noisy_hot_spot, name):
    """10x past the limit, with the refusal bypassed: SolverFailure, not a NaN field."""
    eq, state = noisy_hot_spot
    dt = 10.0 * _limit(eq, state, name)
    with pytest.raises(SolverFailure, match="non-finite|negative|non-positive"):
        _run(eq, state, name, dt, bypass=True)


@pytest.mark.parametrize("name", ["implicit", "crank-nicolson"])
def test_picard_beyond_convergence_raises(noisy_hot_spot, name):
    """py-pde's implicit steppers are fixed-point iterations: at 10x the explicit limit they
    do not converge (probe P4), and the run raises instead of returning a field."""
    eq, state = noisy_hot_spot
    dt = 10.0 * _limit(eq, state, "euler")
    with pytest.raises((ConvergenceError, SolverFailure)):
        _run(eq, state, name, dt)


def test_implicit_steps_converge_to_backward_euler():
    """The implicit solver's fixed-point iteration runs to convergence: on a uniform state one
    step solves Theta_1 = Theta_0 - dt b Theta_1^{3/2} (backward Euler), whose answer differs
    from one explicit iteration by ~(b sqrt(Theta) dt)^2 Theta. py-pde's absolute default
    maxerror (1e-4 m^2/s^2, above Theta itself) stopped after that one iteration."""
    from scipy.optimize import brentq

    from closures import ConstantRestitution, ModelI
    from continuum.run.loop import FieldRun
    from field_helpers import FRIC, MONO, build

    model = ModelI(MONO, ConstantRestitution(0.9), FRIC)
    th0, phi = 2.5e-3, 0.2
    b = model.haff_coefficient(phi)
    dt = 0.3 / (b * math.sqrt(th0))
    eq, st = build(model, [4, 4], 0.02, "periodic", phi, th0)
    res = FieldRun(eq, st, [0.0, dt], solver="implicit", solver_options={"dt": dt}).run()
    expected = brentq(lambda x: x - th0 + dt * b * x ** 1.5, 1e-3 * th0, th0, xtol=1e-16)
    np.testing.assert_allclose(res.final.data, expected, rtol=1e-5)


def test_fixed_steps_record_the_time_the_state_is_at():
    """py-pde's fixed steppers end within dt/2 of a frame time: the statistics carry the state's
    true time, and the state equals the explicit Euler recursion to that time."""
    from closures import ConstantRestitution, ModelI
    from continuum.run.loop import FieldRun
    from field_helpers import FRIC, MONO, build

    model = ModelI(MONO, ConstantRestitution(0.9), FRIC)
    th0, phi = 2.5e-3, 0.2
    b = model.haff_coefficient(phi)
    T = 1.0 / (b * math.sqrt(th0))
    dt = 0.1 * T
    frames = np.array([0.0, 0.37, 0.81, 1.3]) * T
    # (a uniform gas: the box only sets the diffusive limit, 4 cells of 1 cm keep it above dt)
    eq, st = build(model, [4, 4], 0.04, "periodic", phi, th0)
    res = FieldRun(eq, st, frames, solver="euler", solver_options={"dt": dt}).run()
    steps = np.array([0, 4, 8, 13])
    np.testing.assert_allclose(res.stats["t_s"], steps * dt, rtol=1e-12)
    th, ref = th0, [th0]
    for n in range(1, steps[-1] + 1):
        th = th - dt * b * th ** 1.5
        if n in steps:
            ref.append(th)
    np.testing.assert_allclose(res.stats["theta_t_mean_m2_s2"], ref, rtol=1e-12)
    eq, st = build(model, [4, 4], 0.04, "periodic", phi, th0)
    with pytest.raises(ValueError, match="frame interval"):
        FieldRun(eq, st, frames, solver="euler", solver_options={"dt": 0.5 * T}).run()
