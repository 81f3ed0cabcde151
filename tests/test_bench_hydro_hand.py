"""The hand-written 1D and 3D kernels of benchmarks/bench_hydro_hand.py are the package's hydrodynamic step.

The benchmark's ratio "package / hand kernel" means something only if both compute the same
step: one step (two half sink steps, two SSP-RK2 stages of the MUSCL-MC/HLL transport with the
centred viscous and heat fluxes) from a state perturbed at the cell scale must agree with
hydro_kernels.advance to round-off, ten steps too, and the state must move by far more than the
difference; the kernels must refuse what they do not implement.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks.bench_hydro import _first_dt, _mc, package_one_step, perturbed_state  # noqa: E402
from benchmarks.bench_hydro_hand import (_mc_branch, hand_arguments_1d, hand_arguments_3d, hand_kernel,  # noqa: E402
                                         hand_steps_1d, periodic_1d_problem, scene_problem)
from cases.scenes import clustering_2d, clustering_3d  # noqa: E402
from continuum.equations.hydro import HydroPDE  # noqa: E402


@pytest.fixture(scope="module", params=["1d", "3d"])
def problem(request):
    if request.param == "1d":
        return periodic_1d_problem(64)
    return clustering_3d(cells=8, level="hydrodynamic").build_hydro()


def _dt(pr):
    return 0.5 * _first_dt(HydroPDE(pr), pr.initial_state())


def _rel(a, ref):
    """max |a - ref| / max |ref| per conserved variable."""
    n = ref.shape[0]
    return np.abs(a - ref).reshape(n, -1).max(axis=1) / np.abs(ref).reshape(n, -1).max(axis=1)


def test_the_problems_are_the_intended_ones(problem):
    # spheres on either grid: N = 3 translational dof whatever the grid's dimension
    assert problem.n_dof == 3 and problem.ncomp == 1.5 and problem.nd in (1, 3)
    assert all(problem.periodic) and not problem.rotating and problem.sink.constant_x


@pytest.mark.parametrize("seed", [1, 2])
def test_one_hand_step_equals_the_package_step(problem, seed):
    data = perturbed_state(problem, seed=seed)
    dt = _dt(problem)
    ref = package_one_step(problem, data, dt)
    steps, args = hand_kernel(problem)
    U = np.ascontiguousarray(np.array(data, float))
    assert steps(U, dt, 1, *args) == 1
    diff = _rel(U, ref)
    assert np.all(diff < 1e-13), diff
    moved = _rel(data, ref)  # the step did something: far more than the difference
    assert np.all(moved > 1e-4), moved


def test_ten_hand_steps_track_the_package(problem):
    data = perturbed_state(problem, seed=3)
    dt = _dt(problem)
    ref = np.array(data, float)
    for _ in range(10):
        ref = package_one_step(problem, ref, dt)
    steps, args = hand_kernel(problem)
    U = np.ascontiguousarray(np.array(data, float))
    assert steps(U, dt, 10, *args) == 10
    assert np.all(_rel(U, ref) < 1e-12), _rel(U, ref)
    assert np.all(_rel(data, ref) > 1e-3)


def test_hand_1d_on_the_hot_slab():
    """hot_slab (1D periodic, classical model): the 1D kernel's step is the package's on its start."""
    eq, data = scene_problem("hot_slab", 64)
    pr = eq.problem
    dt = _dt(pr)
    ref = package_one_step(pr, data, dt)
    U = np.ascontiguousarray(np.array(data, float))
    assert hand_steps_1d(U, dt, 1, *hand_arguments_1d(pr)) == 1
    assert np.all(_rel(U, ref) < 1e-13), _rel(U, ref)
    assert _rel(data, ref)[2] > 1e-6


def test_branching_and_branch_free_limiters_agree():
    """The 1D kernel's textbook MC limiter and the branch-free one give the same slopes, zeros,
    ties and sign changes included."""
    rng = np.random.default_rng(5)
    vals = np.concatenate([rng.standard_normal(2000), [0.0, -0.0, 1.0, -1.0, 2.0, 0.5, -0.5, 3.0]])
    a = rng.choice(vals, 4000)
    b = rng.choice(vals, 4000)
    for x, y in zip(a, b):
        assert _mc_branch(x, y) == _mc(x, y), (x, y)


def test_hand_kernels_refuse_what_they_do_not_implement():
    from closures.walls import NoSlipWall
    from continuum.equations.hydro import build_hydro_problem
    import pde

    two = clustering_2d(cells=8, level="hydrodynamic").build_hydro()
    with pytest.raises(ValueError, match="1D periodic"):
        hand_arguments_1d(two)
    with pytest.raises(ValueError, match="3D periodic"):
        hand_arguments_3d(two)
    p1 = periodic_1d_problem(16)
    walled = build_hydro_problem(p1.model, pde.CartesianGrid([[0.0, 0.1]], [16]), NoSlipWall(), 0.1, 1e-3)
    with pytest.raises(ValueError, match="1D periodic"):
        hand_arguments_1d(walled)
    rough = clustering_3d(cells=4, model="model-ii", level="hydrodynamic").build_hydro()
    assert rough.rotating
    with pytest.raises(ValueError, match="no Theta_R"):
        hand_arguments_3d(rough)
    with pytest.raises(ValueError, match="3D periodic"):
        hand_arguments_3d(p1)
