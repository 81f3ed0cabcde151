"""The hand-fused kernel of benchmarks/bench_hydro.py is the package's hydrodynamic step.

The benchmark's ratio "package / hand kernel" means something only if both compute the same
step: one step (two half sink steps, two SSP-RK2 stages of the MUSCL-MC/HLL transport with the
centred viscous and heat fluxes) from a state perturbed at the cell scale must agree to round-off,
and several steps too; the hand kernel must also refuse what it does not implement.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks.bench_hydro import (_first_dt, hand_arguments, hand_steps, hand_vs_package,  # noqa: E402
                                    package_one_step, perturbed_state)
from cases.scenes import clustering_2d, hot_slab  # noqa: E402
from continuum.equations.hydro import HydroPDE  # noqa: E402


@pytest.fixture(scope="module")
def problem():
    return clustering_2d(cells=12, level="hydrodynamic").build_hydro()


@pytest.mark.parametrize("seed", [7, 11])
def test_one_hand_step_equals_the_package_step(problem, seed):
    data = perturbed_state(problem, seed=seed)
    dt = 0.5 * _first_dt(HydroPDE(problem), problem.initial_state())
    diff = hand_vs_package(problem, data, dt)
    assert np.all(diff < 1e-13), diff
    # and the step did something: the state moved by far more than the difference
    moved = np.abs(package_one_step(problem, data, dt) - data).max(axis=(1, 2)) / np.abs(data).max(axis=(1, 2))
    assert np.all(moved[[0, 3]] > 1e-6), moved


def test_ten_hand_steps_track_the_package(problem):
    data = perturbed_state(problem, seed=3)
    dt = 0.5 * _first_dt(HydroPDE(problem), problem.initial_state())
    ref = np.array(data, float)
    for _ in range(10):
        ref = package_one_step(problem, ref, dt)
    U = np.ascontiguousarray(np.array(data, float))
    assert hand_steps(U, dt, 10, *hand_arguments(problem)) == 10
    scale = np.abs(ref).max(axis=(1, 2))
    assert np.all(np.abs(U - ref).max(axis=(1, 2)) < 1e-12 * scale)


def test_hand_kernel_refuses_what_it_does_not_implement():
    with pytest.raises(ValueError, match="2D periodic"):
        hand_arguments(hot_slab(cells=16, level="hydrodynamic").build_hydro())
