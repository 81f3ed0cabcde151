"""The per-cell passes compiled per literal dimension (continuum.discretisation.hydro_cells) give
the values of hydro_kernels' generic per-cell functions bit for bit, and their fused state check
gives check_state's verdict, in 1D, 2D and 3D, with and without Theta_R, with and without the
density-gradient heat flux (Garzo-Dufty's mu, absent from Lun's family)."""

import math
import sys
from pathlib import Path

import numba as nb
import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))

from bench_hydro import perturbed_state  # noqa: E402

from cases import scenes  # noqa: E402
from continuum.discretisation import hydro_cells as hc  # noqa: E402
from continuum.discretisation import hydro_kernels as hk  # noqa: E402

PROBLEMS = {  # (scene, options): every dimension, Theta_R or not, mu or not, walls or periodic
    "1d_walls": ("hot_slab", dict(cells=24)),
    "1d_rotating": ("hot_slab", dict(cells=16, model="model-ii")),
    "2d": ("clustering_2d", dict(cells=12, level="hydrodynamic")),
    "2d_rotating_lun": ("clustering_2d", dict(cells=10, model="model-ii", level="hydrodynamic", transport="lun")),
    "3d": ("clustering_3d", dict(cells=6, level="hydrodynamic")),
}


@pytest.fixture(scope="module", params=sorted(PROBLEMS))
def problem(request):
    name, kw = PROBLEMS[request.param]
    return getattr(scenes, name)(**kw).field_pde()[0].problem


def _state(pr, seed=3):
    return pr.padded(np.asarray(perturbed_state(pr, seed=seed, amp=0.1), float))


def test_primitives_coefficients_equal_the_generic_passes(problem):
    pr = problem
    U = _state(pr)
    shape = U.shape[1:]
    W1, C1 = np.zeros((pr.nd + 3,) + shape), np.zeros((hk.NCOEF,) + shape)
    W2, C2 = W1.copy(), C1.copy()
    rates = hc.primitives_coefficients(U, W1, C1, pr.nd, pr.ncomp, pr.rot, pr.rho, pr.transport_args, pr.h, pr.g, pr.n)
    hk.primitives(U, W2, pr.nd, pr.ncomp, pr.rot, pr.g, pr.n)
    # cell_coefficients also fills the ghost cells' C (from W2's ghosts, zeros here): compare the interior
    ref = hk.cell_coefficients(W2, C2, pr.nd, pr.ncomp, pr.rho, pr.transport_args, pr.h, pr.g, pr.n)
    inner = (slice(None),) + pr.interior()[1:]
    assert np.array_equal(W1, W2)
    assert np.array_equal(C1[inner], C2[inner])
    assert rates == ref and rates[0] > 0.0 and rates[1] > 0.0
    assert np.any(C1[(6,) + inner[1:]] != 0.0) == pr.transport.has_density_heat


@nb.njit
def _generic_haff(U, dt, nd, ncomp, rot, rho, sink, g, n):
    """sink_half's generic per-cell path (hk.sink_cell with the fast flag), cell by cell."""
    light, fast, bpc = hk.sink_setup(rot, sink)
    Uf, vs, s1, s2 = hk._layout(U)
    removed, rmax = 0.0, 0.0
    for i in range(g[0], g[0] + n[0]):
        for j in range(g[1], g[1] + n[1]):
            for k in range(g[2], g[2] + n[2]):
                d, r = hk.sink_cell(Uf, i * s1 + j * s2 + k, vs, dt, nd, ncomp, rot, rho, sink, light, fast, bpc)
                removed += d
                rmax = max(rmax, r)
    return removed, rmax


def test_haff_sink_equals_the_generic_cell_step(problem):
    pr = problem
    if not pr.sink.constant_x or pr.rotating:
        pytest.skip("Haff's step applies to a constant X without Theta_R")
    U1, U2 = _state(pr), _state(pr)
    dt = 1e-3
    got = hk.sink_half(U1, dt, pr.nd, pr.ncomp, pr.rot, pr.rho, pr.sink, pr.g, pr.n)
    ref = _generic_haff(U2, dt, pr.nd, pr.ncomp, pr.rot, pr.rho, pr.sink, pr.g, pr.n)
    assert np.array_equal(U1, U2) and got == ref and got[0] > 0.0


def test_rk_updates_are_heuns_stages_and_check_their_result(problem):
    pr = problem
    U, U1 = _state(pr, 1), _state(pr, 2)
    dU = _state(pr, 4) * 0.3
    inner = pr.interior()
    a, b = U.copy(), U1.copy()
    ok = hc.rk_update(U, U1, dU, 0.1, False, pr.nd, pr.rot, pr.rho, pr.packing, pr.g, pr.n)
    b[inner] = a[inner] + 0.1 * dU[inner]  # (numpy's operations, one rounding each, as the kernel's)
    assert np.array_equal(U1, b) and np.array_equal(U, a)
    assert ok == (hk.check_state(b, pr.nd, pr.ncomp, pr.rot, pr.rho, pr.packing, pr.g, pr.n)[0] == hk.OK)
    ok = hc.rk_update(U, U1, dU, 0.1, True, pr.nd, pr.rot, pr.rho, pr.packing, pr.g, pr.n)
    a[inner] = 0.5 * (a[inner] + b[inner] + 0.1 * dU[inner])
    assert np.array_equal(U, a) and ok


def _spoil(pr, U, cell, how):
    """U with one interior cell (ghost-free indices) made to fail the state check in a given way."""
    idx = tuple(int(g + c) for g, c in zip(pr.g, cell))
    m = U[(0,) + idx]
    if how == "m<=0":
        U[(0,) + idx] = -m
    elif how == "m=nan":
        U[(0,) + idx] = math.nan
    elif how == "E=inf":
        U[(pr.nd + 1,) + idx] = math.inf
    elif how == "eint<=0":  # kinetic energy above the total
        U[(1,) + idx] = 10.0 * math.sqrt(2.0 * m * U[(pr.nd + 1,) + idx])
    elif how == "p=nan":
        U[(1,) + idx] = math.nan
    elif how == "R<0":
        U[(pr.nd + 2,) + idx] = -1.0
    elif how == "packing":
        U[(0,) + idx] = pr.rho * pr.packing * 1.0001
        U[(pr.nd + 1,) + idx] *= 1e6  # (internal energy kept positive)
    return U


@pytest.mark.parametrize("how", ["m<=0", "m=nan", "E=inf", "eint<=0", "p=nan", "R<0", "packing"])
def test_the_fused_check_finds_each_bad_state_and_its_cell(problem, how):
    pr = problem
    if how == "R<0" and not pr.rotating:
        pytest.skip("no Theta_R")
    U = _state(pr)
    assert hc.state_ok(U, pr.nd, pr.rot, pr.rho, pr.packing, pr.g, pr.n)
    assert hk.check_state(U, pr.nd, pr.ncomp, pr.rot, pr.rho, pr.packing, pr.g, pr.n) == (hk.OK, -1, -1, -1)
    cell = tuple(int(x) // 2 if x > 1 else 0 for x in pr.n)
    _spoil(pr, U, cell, how)
    assert not hc.state_ok(U, pr.nd, pr.rot, pr.rho, pr.packing, pr.g, pr.n)
    status = hk.PACKING if how == "packing" else hk.BAD_STATE
    assert hk.check_state(U, pr.nd, pr.ncomp, pr.rot, pr.rho, pr.packing, pr.g, pr.n) == (status,) + cell
    # the fused verdicts of the updates and of Haff's step see it too
    dU = np.zeros_like(U)
    U1 = np.zeros_like(U)
    assert not hc.rk_update(U, U1, dU, 0.0, False, pr.nd, pr.rot, pr.rho, pr.packing, pr.g, pr.n)
    if pr.sink.constant_x and not pr.rotating:
        light, fast, bpc = hk.sink_setup(pr.rot, pr.sink)
        assert not hc.haff_sink(U, 0.0, pr.nd, pr.ncomp, pr.rho, light, bpc, pr.packing, pr.g, pr.n)[2]


def test_the_fused_average_and_sink_equal_the_two_passes(problem):
    pr = problem
    if not pr.sink.constant_x or pr.rotating:
        pytest.skip("Haff's step applies to a constant X without Theta_R")
    U, U1 = _state(pr, 1), _state(pr, 2)
    dU = _state(pr, 4) * 0.3
    a = U.copy()
    light, _, bpc = hk.sink_setup(pr.rot, pr.sink)
    got = hc.average_haff_sink(U, U1, dU, 0.1, 1e-3, pr.nd, pr.ncomp, pr.rho, light, bpc, pr.packing, pr.g, pr.n)
    assert hc.rk_update(a, U1, dU, 0.1, True, pr.nd, pr.rot, pr.rho, pr.packing, pr.g, pr.n)
    ref = hc.haff_sink(a, 1e-3, pr.nd, pr.ncomp, pr.rho, light, bpc, pr.packing, pr.g, pr.n)
    assert np.array_equal(U, a) and got == ref and got[2]


def test_the_periodic_ghost_copy_equals_fill_ghosts(problem):
    """hydro_kernels' ghost layers of a stage (periodic axes copied in slabs) are those of
    fill_ghosts and of cell_coefficients evaluated on them, bit for bit."""
    pr = problem
    U = _state(pr)
    shape = U.shape[1:]
    W1, C1 = np.zeros((pr.nd + 3,) + shape), np.zeros((hk.NCOEF,) + shape)
    hc.primitives_coefficients(U, W1, C1, pr.nd, pr.ncomp, pr.rot, pr.rho, pr.transport_args, pr.h, pr.g, pr.n)
    W2, C2 = W1.copy(), C1.copy()
    hk._ghosts_coefficients(W1, C1, pr.nd, pr.rho, pr.transport_args, pr.g, pr.n, pr.periodic, pr.h, pr.wall_args)
    hk.fill_ghosts(W2, pr.nd, pr.g, pr.n, pr.periodic, pr.h, pr.rho, pr.wall_args)
    hk.cell_coefficients(W2, C2, pr.nd, pr.ncomp, pr.rho, pr.transport_args, pr.h, pr.g, pr.n)
    assert np.array_equal(W1, W2)  # (the corners of two axes' ghost layers included)
    assert np.array_equal(C1, C2)


@nb.njit
def _generic_rhs(W, C, dU, nd, ncomp, rot, two_n, h, g, n, rho):
    """rhs through the sweeps with run-time flags (_sweep_<d>_<a>), whatever the flags allow."""
    if nd == 1:
        hk._sweep_1_0(W, C, dU, ncomp, rot, two_n, h, g, n, True, True, 0, True, rho)
    elif nd == 2:
        hk._sweep_2_0(W, C, dU, ncomp, rot, two_n, h, g, n, True, True, 0, True, rho)
        hk._sweep_2_1(W, C, dU, ncomp, rot, two_n, h, g, n, True, True, 0, True, rho)
    else:
        hk._sweep_3_0(W, C, dU, ncomp, rot, two_n, h, g, n, True, True, 0, True, rho)
        hk._sweep_3_1(W, C, dU, ncomp, rot, two_n, h, g, n, True, True, 0, True, rho)
        hk._sweep_3_2(W, C, dU, ncomp, rot, two_n, h, g, n, True, True, 0, True, rho)


def test_the_sweeps_with_literal_flags_equal_the_run_time_ones(problem):
    pr = problem
    if pr.rotating or not pr.transport.has_density_heat or not all(pr.periodic[:pr.nd]):
        pytest.skip("the literal sweeps serve periodic grids without Theta_R, with mu")
    U = _state(pr)
    shape = U.shape[1:]
    W, C = np.zeros((pr.nd + 3,) + shape), np.zeros((hk.NCOEF,) + shape)
    hc.primitives_coefficients(U, W, C, pr.nd, pr.ncomp, pr.rot, pr.rho, pr.transport_args, pr.h, pr.g, pr.n)
    hk._ghosts_coefficients(W, C, pr.nd, pr.rho, pr.transport_args, pr.g, pr.n, pr.periodic, pr.h, pr.wall_args)
    d1, d2 = np.zeros(U.shape), np.zeros(U.shape)
    hk.rhs(W, C, d1, pr.nd, pr.ncomp, pr.rot, float(pr.n_dof), pr.h, pr.g, pr.n, hk.BOTH, 0, True, pr.rho,
           pr.h, pr.h, pr.h, pr.h, pr.h)
    _generic_rhs(W, C, d2, pr.nd, pr.ncomp, pr.rot, 2.0 / pr.n_dof, pr.h, pr.g, pr.n, pr.rho)
    assert np.array_equal(d1, d2) and np.abs(d1).max() > 0.0
