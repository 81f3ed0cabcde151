"""Where the explicit hydrodynamic step is stable, and that its limits keep inside (docs/design.md 4.7).

The amplification of one fixed step about the uniform cooling gas (the spectral radius of its
finite-difference Jacobian, benchmarks/hydro_amplification.py) against the physical
amplification (the same radius at dt/8, to the eighth power):

* a diffusive limit without amax, min(cfl/amax, cfl_diff/dmax) at cfl 0.4 and cfl_diff 0.8, is
  not enough: at its corner, dt amax = 0.4 and dt dmax = 0.8 (dt (amax + dmax) = 1.2), a grid
  mode grows by more than 20 % per step;
* on the package's limits (the adaptive step's corner, dt amax = 0.4 and dt (amax + dmax) = 0.8;
  the fixed step's refusal, dt (amax + dmax) = 0.9) no mode grows beyond the physical ones;
* the super-time-stepped split is stable at dt dmax = 2 (the diffusion's own limit far exceeded).

And the fixed step: the explicit one is refused above 0.9/(amax + dmax), including a step below
0.9/max(amax, dmax); with diffusion "auto" that step is split off (it equals the "sts" run bit
for bit).
"""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))

from hydro_amplification import REFERENCE, UNSTABLE, problem, radius  # noqa: E402

from continuum.errors import ParameterError  # noqa: E402
from continuum.run.loop import FieldRun  # noqa: E402
from continuum.steppers.hydro import HydroSolver  # noqa: E402


def _at(x, y, diffusion="explicit"):
    """(radius, physical amplification) of one step at dt amax = x, dt dmax = y."""
    _, _, a0, d0 = problem(1e-3)
    eq, state, amax, dmax = problem(1e-3 * (d0 / a0) * x / y)
    dt = x / amax
    assert dt * dmax == pytest.approx(y, rel=1e-9)
    return radius(eq, state, dt, diffusion), radius(eq, state, dt / REFERENCE, diffusion) ** REFERENCE


def test_a_limit_without_amax_is_unstable_at_its_corner():
    r, phys = _at(0.4, 0.8)
    assert phys < 1.0 + 1e-6 and r > 1.2, (r, phys)


@pytest.mark.parametrize("x,y", [(0.4, 0.4), (0.1, 0.7), (0.45, 0.45), (0.8, 0.1)],
                         ids=["adaptive corner", "adaptive, diffusion-bound", "fixed limit", "fixed, acoustic"])
def test_the_package_s_limits_are_stable(x, y):
    r, phys = _at(x, y)
    assert r <= max(1.0, phys) * UNSTABLE, (r, phys)


def test_the_split_step_is_stable_beyond_the_diffusive_limit():
    r, phys = _at(0.6, 2.0, diffusion="sts")
    assert r <= max(1.0, phys) * UNSTABLE, (r, phys)


def test_a_fixed_step_beyond_the_combined_limit_is_refused_explicit_and_split_auto():
    _, _, a0, d0 = problem(1e-3)
    eq, state, amax, dmax = problem(1e-3 * d0 / a0)  # the grid where dmax = amax
    assert dmax == pytest.approx(amax, rel=1e-9)
    limit = HydroSolver(eq, diffusion="explicit").fixed_step_limit(state)
    assert limit == pytest.approx(0.9 / (amax + dmax), rel=1e-12)
    dt = 0.5 * (limit + 0.9 / max(amax, dmax))  # below each limit alone, above their sum's
    times = np.array([0.0, 3 * dt])  # (the gas cools too little in 3 steps to drop below the switch)
    with pytest.raises(ParameterError, match="dt = .* cannot be stable"):
        FieldRun(eq, state.copy(), times, solver="hydro",
                 solver_options={"dt": dt, "adaptive": False, "diffusion": "explicit"}).run()
    runs = {d: FieldRun(eq, state.copy(), times, solver="hydro",
                        solver_options={"dt": dt, "adaptive": False, "diffusion": d}).run() for d in ("auto", "sts")}
    assert np.all(np.isfinite(runs["auto"].final.data))
    assert np.array_equal(runs["auto"].final.data, runs["sts"].final.data)
