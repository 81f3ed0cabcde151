"""The fused stepper: exact dissipation step, one step against an independent formula, order."""

import math

import numpy as np
import pytest

from closures import ConstantRestitution, ModelI, ModelII
from closures.walls import AdiabaticWall, JohnsonJacksonWall, PeriodicBoundary, ThermalWall
from continuum.errors import SolverFailure
from continuum.run.loop import FieldRun
from continuum.homogeneous import haff

from field_helpers import FRIC, MONO, SPHERES, build, restitution


def test_uniform_state_is_exact_haff_for_any_step():
    """Constant X: the exact local step is Haff's law itself, so huge fixed steps stay exact."""
    model = ModelI(MONO, ConstantRestitution(0.9), FRIC)
    eq, st = build(model, [6, 6], 0.02, PeriodicBoundary(), 0.2, 2.5e-3)
    b = model.haff_coefficient(0.2)
    t_end = 1000 * 2 / (b * math.sqrt(2.5e-3))  # ~ six decades
    times = np.linspace(0, t_end, 6)
    run = FieldRun(eq, st, times, solver="fused", solver_options={"adaptive": False, "dt": t_end / 50})
    run.driver.check = lambda *a: None  # far beyond the conduction limit on purpose: no gradients here
    res = run.run()
    np.testing.assert_allclose(res.stats["theta_t_mean_m2_s2"], haff(2.5e-3, b, times), rtol=1e-12)


@pytest.mark.parametrize("model_cls,dims,closure", [(ModelI, 1, "paper"), (ModelII, 2, "paper"), (ModelI, 3, "paper"),
                                                    (ModelII, 3, "exact"), (ModelI, 2, "exact")])
def test_one_fused_step_equals_the_formula(model_cls, dims, closure):
    """Theta' = Theta*/(1 + b sqrt(Theta) dt/2)^2, Theta* = Theta + dt x conduction (numpy path)."""
    particles = MONO if dims == 2 else SPHERES
    model = model_cls(particles, restitution("vdep"), FRIC, closure=closure)
    rng = np.random.default_rng(3)
    walls = [(ThermalWall(2e-3), JohnsonJacksonWall(0.7)), PeriodicBoundary(), (AdiabaticWall(), AdiabaticWall())][:dims]
    eq, st = build(model, [7, 6, 5][:dims], 0.02, walls, lambda *x: 0.15 + 0.1 * np.sin(40 * x[0]),
                   lambda *x: 1e-3 * (1 + 0.5 * rng.random(x[0].shape)))
    dt = 0.2 / eq.explicit_rate_bound(1.5e-3, sink=False)
    th = (st[0] if model.carries_rotation else st).data
    tr = st[1].data if model.carries_rotation else np.zeros_like(th)
    sink_t, sink_r = model.rates(eq.phi, th, tr)
    conduction = (eq.evolution_rate(st)[0] if model.carries_rotation else eq.evolution_rate(st)).data - sink_t
    b = -sink_t / th ** 1.5
    star = th + dt * conduction
    expected = star / (1 + 0.5 * b * np.sqrt(th) * dt) ** 2
    res = FieldRun(eq, st, [0.0, dt], solver="fused", solver_options={"adaptive": False, "dt": dt}).run()
    got = res.final[0].data if model.carries_rotation else res.final.data
    np.testing.assert_allclose(got, expected, rtol=1e-12)
    if model.carries_rotation:
        np.testing.assert_allclose(res.final[1].data, tr + dt * sink_r, rtol=1e-12)


@pytest.mark.parametrize("dims,cells", [(1, [2500]), (2, [7, 6]), (3, [7, 6, 5])])
def test_fast_path_step_equals_the_formula(dims, cells):
    """Uniform coefficients and constant e: the vectorised rows (1D in blocks of ROW_BLOCK cells, 2D,
    3D along z) give Theta' = Theta*/(1 + b sqrt(Theta) dt/2)^2, Theta* = Theta + dt x conduction."""
    from continuum.steppers.fused import ROW_BLOCK
    from continuum.steppers.base import is_uniform

    assert dims > 1 or cells[0] > 2 * ROW_BLOCK  # several blocks and a partial last one
    particles = MONO if dims == 2 else SPHERES
    model = ModelI(particles, ConstantRestitution(0.9), FRIC)
    rng = np.random.default_rng(5)
    walls = [(ThermalWall(2e-3), AdiabaticWall()), PeriodicBoundary(), PeriodicBoundary()][:dims]
    eq, st = build(model, cells, 0.02, walls, 0.2, lambda *x: 1e-3 * (1 + 0.5 * rng.random(x[0].shape)))
    assert eq.problem.b_const >= 0.0
    assert is_uniform(eq.problem.inv_cap, eq.problem.coef, *eq.problem.face_conductances)  # the fast path runs
    dt = 0.2 / eq.explicit_rate_bound(1.5e-3, sink=False)
    th = st.data
    sink_t, _ = model.rates(eq.phi, th, np.zeros_like(th))
    conduction = eq.evolution_rate(st).data - sink_t
    b = -sink_t / th ** 1.5
    expected = (th + dt * conduction) / (1 + 0.5 * b * np.sqrt(th) * dt) ** 2
    res = FieldRun(eq, st, [0.0, dt], solver="fused", solver_options={"adaptive": False, "dt": dt}).run()
    np.testing.assert_allclose(res.final.data, expected, rtol=1e-12)
    assert np.max(np.abs(expected / th - 1)) > 1e-3  # the step did something


def test_adaptive_fused_converges_at_first_order_to_the_scipy_reference():
    model = ModelI(MONO, ConstantRestitution(0.9), FRIC)
    make = lambda: build(model, [16, 16], 0.05, PeriodicBoundary(), 0.2,  # noqa: E731
                         lambda x, y: 1e-3 * (1 + 5 * np.exp(-((x - 0.025) ** 2 + (y - 0.025) ** 2) / 1e-4)))
    times = [0.0, 1.0]
    eq, st = make()
    ref = FieldRun(eq, st, times, solver="scipy",
                   solver_options={"method": "DOP853", "rtol": 1e-11, "backend": "numpy"}).run().final.data
    errs = []
    for cfl in (0.4, 0.2, 0.1):
        eq, st = make()
        out = FieldRun(eq, st, times, solver="fused", solver_options={"cfl": cfl, "accuracy": cfl / 8}).run()
        errs.append(np.max(np.abs(out.final.data / ref - 1)))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(orders - 1) < 0.2), (errs, orders)


def test_fused_refuses_an_unstable_step_and_stops_on_garbage():
    model = ModelI(MONO, ConstantRestitution(0.9), FRIC)
    rng = np.random.default_rng(0)
    eq, st = build(model, [16, 16], 0.01, PeriodicBoundary(), 0.2, lambda x, y: 1e-2 * (1 + 1e-3 * rng.random(x.shape)))
    lim = 2.0 / eq.explicit_rate_bound(1e-2, sink=False)
    with pytest.raises(ValueError, match="cannot be stable for the fixed-step 'fused' solver"):
        FieldRun(eq, st, [0.0, 1.0], solver="fused", solver_options={"adaptive": False, "dt": 3 * lim}).run()
    run = FieldRun(eq, st, [0.0, 500 * lim], solver="fused", solver_options={"adaptive": False, "dt": 3 * lim})
    run.driver.check = lambda *a: None
    with pytest.raises(SolverFailure, match="non-positive or non-finite"):
        run.run()
    with pytest.raises(ValueError, match="cfl must lie in"):
        FieldRun(eq, st, [0.0, 1.0], solver="fused", solver_options={"cfl": 1.5}).run()


@pytest.mark.parametrize("dims,uniform", [(1, True), (2, True), (2, False), (3, True)])
def test_fused_stops_on_a_nan_cell(dims, uniform, monkeypatch):
    """One NaN cell (as a poisoned state would bring) stops the step with SolverFailure. A float
    max()/min() skips NaN, so the check once missed it and took one infinite step to t_end."""
    from continuum.steppers.fused import FusedSolver

    particles = MONO if dims == 2 else SPHERES
    model = ModelI(particles, ConstantRestitution(0.9), FRIC)
    phi = 0.2 if uniform else (lambda *x: 0.15 + 0.1 * np.sin(40 * x[0]))
    eq, st = build(model, [6] * dims, 0.02, PeriodicBoundary(), phi, 1e-3)
    stepper = FusedSolver(eq).make_stepper(st)
    st.data[(2,) * dims] = np.nan
    # a NaN state on entry is refused by the model's input check (ValueError naming theta_t) ...
    with pytest.raises(ValueError, match="theta_t must be finite"):
        stepper(st, 0.0, 1.0)
    # ... and one the kernel meets (bypass that check) stops the step
    monkeypatch.setattr("continuum.steppers.base.check_state", lambda state: None)
    with pytest.raises(SolverFailure, match="non-positive or non-finite"):
        stepper(st, 0.0, 1.0)


def test_rotational_temperature_stays_positive_for_any_fixed_step():
    """Issue 9, defect 2: the fixed-dt guard covers conduction only, and Theta_R was stepped by
    forward Euler (and clipped at 0 in the kernel); on a 4x4 Model II scene dt = 0.2 s (accepted by
    the guard) drove Theta_R negative. Theta_R now takes the positive Patankar step
    (closures.kernels.rotational_step): every frame has Theta_R > 0, and the run converges to the
    small-step answer at first order."""
    model = ModelII(MONO, restitution("vdep"), FRIC)
    frames = [0.0, 0.4, 0.8, 1.6]

    def run(dt):
        # a coarse box (cells 0.25 m wide): the conduction limit of the step is ~40 s
        eq, st = build(model, [4, 4], 1.0, PeriodicBoundary(), 0.2,
                       lambda x, y: 2.5e-3 * (1 + 0.5 * np.cos(2 * np.pi * x / 1.0)), theta_r=1e-4)
        res = FieldRun(eq, st, frames, solver="fused", solver_options={"dt": dt, "adaptive": False},
                       keep_snapshots=False).run()
        return res.stats["theta_r_mean_m2_s2"], res.final[1].data

    coarse_mean, coarse = run(0.2)
    assert np.all(coarse > 0) and np.all(coarse_mean > 0)
    mean_1, _ = run(0.01)
    mean_2, _ = run(0.005)
    err_c = np.abs(coarse_mean[1:] / mean_2[1:] - 1)
    err_1 = np.abs(mean_1[1:] / mean_2[1:] - 1)
    assert np.all(err_1 < err_c)  # the long step is less accurate, but positive and convergent
    # first order: halving dt halves the change (measured 2.02-2.07 at dt = 0.02, 0.01, 0.005)
    mean_h, _ = run(0.02)
    ratio = (mean_h[1:] - mean_1[1:]) / (mean_1[1:] - mean_2[1:])
    assert np.all((ratio > 1.8) & (ratio < 2.3)), ratio
