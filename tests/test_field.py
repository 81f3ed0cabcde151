"""The field solver: homogeneous limit, compiled = numpy, convergence orders, decay law, energy."""

import math

import numpy as np
import pde
import pytest

from closures import ClassicalKT, ConstantRestitution, ModelI, ModelII
from closures.conductivity import conductivity_for_model
from closures.walls import AdiabaticWall, JohnsonJacksonWall, PeriodicBoundary, ThermalWall
from continuum.equations.conduction_pde import GranularEnergyPDE
from continuum.errors import SolverFailure
from continuum.run.loop import FieldRun
from continuum.homogeneous import cool, haff
from continuum.equations.conduction import build_problem

from field_helpers import FRIC, MODELS, MONO, SPHERES, build, restitution

THETA0 = 2.5e-3
CASES = [(dims, m, r) for dims in (1, 2, 3) for m in MODELS for r in ("const", "vdep")]


@pytest.mark.parametrize("dims,model_name,rkind", CASES)
def test_homogeneous_limit_matches_ode(dims, model_name, rkind):
    """Uniform start, periodic or adiabatic walls: the field equals the homogeneous ODE to 1e-6
    over three decades of cooling (1D with 3D spheres, 2D monolayer, 3D spheres)."""
    particles = MONO if dims == 2 else SPHERES
    model = MODELS[model_name](particles, restitution(rkind), FRIC)
    walls = PeriodicBoundary() if (dims + len(model_name)) % 2 else AdiabaticWall()
    phi = 0.25
    ref = cool(model, phi, THETA0, 1e3, theta_r0="equilibrium", t_eval=np.geomspace(1e-3, 1e3, 200))
    t_end = float(ref.t[np.argmax(ref.theta_t < 1e-3 * THETA0)])
    eq, state = build(model, [4] * dims, 0.02, walls, phi, THETA0)
    times = np.concatenate(([0.0], np.geomspace(1e-3 * t_end, t_end, 12)))
    backend = "numba" if rkind == "const" else "numpy"  # both paths, compile time bounded
    run = FieldRun(eq, state, times, solver="scipy", keep_snapshots=True,
                   solver_options={"method": "DOP853", "rtol": 1e-11, "atol": 1e-20, "backend": backend})
    res = run.run()
    hom = cool(model, phi, THETA0, t_end, theta_r0="equilibrium", t_eval=times)
    assert hom.theta_t[-1] < 1.01e-3 * THETA0
    np.testing.assert_allclose(res.stats["theta_t_mean_m2_s2"], hom.theta_t, rtol=1e-6)
    np.testing.assert_allclose(res.stats["theta_t_max_m2_s2"], hom.theta_t, rtol=1e-6)
    if model.carries_rotation:
        np.testing.assert_allclose(res.stats["theta_r_mean_m2_s2"], hom.theta_r, rtol=1e-6)


@pytest.mark.parametrize("model_cls", [ModelI, ModelII])
@pytest.mark.parametrize("dims", [1, 2, 3])
def test_compiled_rate_equals_numpy(model_cls, dims):
    particles = MONO if dims == 2 else SPHERES
    model = model_cls(particles, restitution("vdep"), FRIC)
    rng = np.random.default_rng(dims)
    walls = [(ThermalWall(2e-3), JohnsonJacksonWall(0.7)), PeriodicBoundary(), (AdiabaticWall(), JohnsonJacksonWall(0.9))][:dims]
    eq, state = build(model, [6, 5, 4][:dims], 0.02, walls, lambda *x: 0.15 + 0.1 * np.sin(40 * x[0]),
                      lambda *x: 1e-3 * (1 + 0.5 * rng.random(x[0].shape)))
    a = eq.evolution_rate(state).data
    b = eq.make_pde_rhs(state, backend="numba")(state.data, 0.0)
    np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12 * np.abs(a).max())


def test_compiled_path_is_the_one_that_runs(monkeypatch):
    model = ModelI(MONO, restitution("const"), FRIC)
    eq, state = build(model, [8, 8], 0.02, PeriodicBoundary(), 0.2, lambda x, y: 1e-3 * (1 + 0.1 * np.cos(300 * x)))

    def boom(*a, **k):
        raise AssertionError("numpy path used")

    monkeypatch.setattr(GranularEnergyPDE, "evolution_rate", boom)
    out = eq.solve(state, t_range=0.01, dt=1e-4, solver="euler", tracker=None, backend="auto")
    assert np.all(np.isfinite(out.data))


def _conduction_only(eq, state):
    """The conduction part of the rate (rate minus the homogeneous sink)."""
    rate = eq.evolution_rate(state).data
    sink = eq.model.rates(eq.phi, state.data)[0]
    return rate - sink


def test_spatial_operator_second_order():
    """Manufactured field on a periodic 2D box with non-uniform kappa_hat: the discrete
    div(kappa_hat sqrt(T) grad T) converges at second order to the exact one (sympy)."""
    import sympy as sp

    L = 0.04
    x, y = sp.symbols("x y")
    T = 1e-3 * (1 + 0.5 * sp.sin(2 * sp.pi * x / L) * sp.cos(2 * sp.pi * y / L))
    kh = 0.01 * (1 + 0.3 * sp.cos(2 * sp.pi * x / L + 0.5))
    exact = sp.diff(kh * sp.sqrt(T) * sp.diff(T, x), x) + sp.diff(kh * sp.sqrt(T) * sp.diff(T, y), y)
    f_T, f_k, f_ex = (sp.lambdify((x, y), e, "numpy") for e in (T, kh, exact))
    model = ClassicalKT(MONO, ConstantRestitution(0.9))
    errs = []
    ns = [16, 32, 64]
    for n in ns:
        grid = pde.CartesianGrid([[0, L], [0, L]], [n, n], periodic=True)
        X, Y = grid.cell_coords[..., 0], grid.cell_coords[..., 1]
        eq = GranularEnergyPDE(build_problem(model, grid, "periodic", 0.2, 1.0, kappa_hat=f_k(X, Y)))
        state = pde.ScalarField(grid, f_T(X, Y))
        num = _conduction_only(eq, state) / eq.problem.inv_cap
        errs.append(np.sqrt(np.mean((num - f_ex(X, Y)) ** 2)))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((orders > 1.9) & (orders < 2.1)), orders


def test_manufactured_solution_second_order_with_walls():
    """1D, thermal wall at x = 0 and adiabatic wall at x = L, forcing chosen so that
    T*(x, t) = T_w + a0/(1 + t) sin^2(pi x / (2L)) is exact: global error O(dx^2)."""
    import sympy as sp

    L, tw, a0, t_end = 0.02, 1e-3, 2e-3, 0.05
    model = ModelI(SPHERES, ConstantRestitution(0.9), FRIC)
    kh0 = conductivity_for_model(model).kappa_hat(0.3)
    x, t = sp.symbols("x t")
    T = tw + a0 / (1 + t) * sp.sin(sp.pi * x / (2 * L)) ** 2
    cond = sp.diff(kh0 * sp.sqrt(T) * sp.diff(T, x), x)
    f_T = sp.lambdify((x, t), T, "numpy")
    f_dTdt = sp.lambdify((x, t), sp.diff(T, t), "numpy")
    f_cond = sp.lambdify((x, t), cond, "numpy")
    inv_cap = 2.0 / (3 * SPHERES.density * 0.3)

    def forcing(coords, tt):
        xs = coords[0]
        return f_dTdt(xs, tt) - inv_cap * f_cond(xs, tt) - model.rates(0.3, f_T(xs, tt))[0]

    errs = []
    for n in (16, 32, 64):
        eq, state = build(model, [n], L, [(ThermalWall(tw), AdiabaticWall())], 0.3, lambda xs: f_T(xs, 0.0),
                          forcing=forcing)
        run = FieldRun(eq, state, [0.0, t_end], solver="scipy",
                       solver_options={"method": "DOP853", "rtol": 1e-12, "atol": 1e-18, "backend": "numpy"})
        out = run.run().final
        errs.append(np.sqrt(np.mean((out.data - f_T(eq.grid.axes_coords[0], t_end)) ** 2)))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((orders > 1.8) & (orders < 2.2)), (errs, orders)


@pytest.mark.parametrize("solver,order", [("euler", 1), ("runge-kutta", 4)])
def test_stepper_order_in_time(solver, order):
    """Uniform state: Haff's law is the exact solution; fixed steps converge at the stepper's order."""
    model = ModelI(MONO, ConstantRestitution(0.9), FRIC)
    eq, state = build(model, [4], 0.02, PeriodicBoundary(), 0.2, THETA0)
    b = model.haff_coefficient(0.2)
    t_end = 4 * 2 / (b * math.sqrt(THETA0))
    exact = haff(THETA0, b, t_end)
    errs = []
    steps = [40, 80, 160] if order == 1 else [10, 20, 40]
    for n in steps:
        out = eq.solve(state, t_range=t_end, dt=t_end / n, solver=solver, tracker=None, backend="numpy")
        errs.append(abs(out.data[0] - exact) / exact)
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(orders - order) < 0.25), (errs, orders)


def test_sinusoidal_perturbation_decay_law():
    """Uniform phi, constant e: with zeta = zeta0 sqrt(Theta/Theta0) and kappa = kappa0 sqrt(Theta/Theta0),
    Theta = Theta_h(t) (1 + eps(t) cos kx), Theta_h = Theta0/(1 + t/t0)^2, t0 = 2/zeta0.
    Linearising (N/2) rho phi dTheta/dt = kappa0 sqrt(Theta_h/Theta0) d2Theta/dx2 - zeta0 (N/2) rho phi
    Theta^{3/2}/sqrt(Theta0) in eps: d eps/dt = -sqrt(Theta_h/Theta0) (2 kappa0 k^2/(N rho phi) + zeta0/2) eps,
    and sqrt(Theta_h/Theta0) = 1/(1 + t/t0) integrates to t0 ln(1 + t/t0), so
    eps = eps0 (1 + t/t0)^{-1 - 4 kappa0 k^2 / (N rho phi zeta0)}   (docs/design.md section 4)."""
    model = ModelI(MONO, ConstantRestitution(0.9), FRIC)
    L, n, eps0, phi = 0.05, 64, 1e-3, 0.2
    k = 2 * math.pi / L
    eq, state = build(model, [n], L, PeriodicBoundary(), phi, lambda x: THETA0 * (1 + eps0 * np.cos(k * x)))
    zeta0 = model.haff_coefficient(phi) * math.sqrt(THETA0)
    t0 = 2 / zeta0
    kappa0 = eq.problem.kappa_hat.flat[0] * math.sqrt(THETA0)
    alpha = 1 + 4 * kappa0 * k ** 2 / (MONO.dim * MONO.density * phi * zeta0)
    times = t0 * np.array([0.0, 1.0, 3.0, 9.0])
    run = FieldRun(eq, state, times, solver="scipy", keep_snapshots=True,
                   solver_options={"method": "DOP853", "rtol": 1e-10, "atol": 1e-20, "backend": "numpy"})
    res = run.run()
    x = eq.grid.axes_coords[0]
    for t in times[1:]:
        th = res.snapshots[float(t)]
        eps = 2 * np.mean(th * np.cos(k * x)) / np.mean(th)
        assert eps / eps0 == pytest.approx((1 + t / t0) ** -alpha, rel=0.01)
    assert alpha > 1.5  # conduction matters in this test, not only the mean cooling


def _energy_rate_and_sink(eq, state):
    p = eq.model.particles
    vol = eq.grid.cell_volumes
    w = p.density * eq.phi * vol
    rate = eq.evolution_rate(state)
    tr = state[1].data if eq.rotating else 0.0
    st, sr = eq.model.rates(eq.phi, (state[0] if eq.rotating else state).data, tr)
    if eq.rotating:
        de = np.sum(w * (0.5 * p.dim * rate[0].data + 0.5 * p.n_rot * rate[1].data))
        sink = np.sum(w * (0.5 * p.dim * st + 0.5 * p.n_rot * sr))
    else:
        de = np.sum(w * 0.5 * p.dim * rate.data)
        sink = np.sum(w * 0.5 * p.dim * st)
    return de, sink


def test_energy_bookkeeping_adiabatic():
    """Adiabatic walls: conduction only moves energy, so dE/dt = integrated sink (instantaneously,
    to round-off), and over a run Delta E = time integral of the sink (Model I: of the sink times
    the rotational share its energy_J includes)."""
    model2 = ModelII(MONO, restitution("vdep"), FRIC)
    eq2, st2 = build(model2, [10, 8], 0.03, AdiabaticWall(), lambda x, y: 0.1 + 5 * x,
                     lambda x, y: 1e-3 * (1 + 3 * np.exp(-((x - 0.01) ** 2 + (y - 0.02) ** 2) / 1e-5)))
    de, sink = _energy_rate_and_sink(eq2, st2)
    assert de == pytest.approx(sink, rel=1e-12)

    model = ModelI(MONO, ConstantRestitution(0.9), FRIC)
    eq, st = build(model, [12, 10], 0.03, AdiabaticWall(), lambda x, y: 0.1 + 5 * x,
                   lambda x, y: 1e-3 * (1 + 3 * np.exp(-((x - 0.01) ** 2 + (y - 0.02) ** 2) / 1e-5)))
    times = np.linspace(0, 0.2, 401)
    res = FieldRun(eq, st, times, solver="scipy", keep_snapshots=True,
                   solver_options={"method": "DOP853", "rtol": 1e-10, "atol": 1e-18, "backend": "numpy"}).run()
    sinks = []
    for t in times:
        s = st.copy()
        s.data[...] = res.snapshots[float(t)]
        sinks.append(_energy_rate_and_sink(eq, s)[1])
    integral = np.trapezoid(sinks, times)
    delta = res.stats["energy_J"][-1] - res.stats["energy_J"][0]
    # Model I's energy holds its rotation too, Theta_R = q lam Theta_T (lam fixed by Gamma_R = 0):
    # E = (N/2 + N_r q lam/2) rho phi Theta_T, while the sink acts on the translational part
    factor = 1 + MONO.n_rot * MONO.q * model.lam / MONO.dim
    assert factor > 1.05  # the rotational energy is not negligible here
    assert delta < 0 and delta == pytest.approx(factor * integral, rel=1e-4)


def test_temperature_stays_positive_over_four_decades():
    """A hot layer next to a dissipative wall cools by four decades; every frame is checked
    positive by the guard, no clipping anywhere."""
    model = ModelI(MONO, restitution("vdep"), FRIC)
    eq, st = build(model, [40], 0.05, [(JohnsonJacksonWall(0.5), AdiabaticWall())], 0.2,
                   lambda x: 1e-2 * (1 + 100 * np.exp(-x / 0.005)))
    times = np.concatenate(([0.0], np.geomspace(1e-4, 200.0, 30)))
    res = FieldRun(eq, st, times, solver="scipy", solver_options={"rtol": 1e-6}).run()
    assert res.stats["theta_t_min_m2_s2"].min() > 0
    assert res.stats["theta_t_max_m2_s2"][-1] < 1e-4 * res.stats["theta_t_max_m2_s2"][0]


def test_unstable_fixed_step_refused_and_nan_raises():
    model = ModelI(MONO, ConstantRestitution(0.9), FRIC)
    rng = np.random.default_rng(0)
    eq, st = build(model, [16, 16], 0.01, PeriodicBoundary(), 0.2,
                   lambda x, y: 1e-2 * (1 + 1e-3 * rng.random(x.shape)))
    dt_lim = 2.0 / eq.explicit_rate_bound(1e-2)
    with pytest.raises(ValueError, match="cannot be stable for the fixed-step 'euler' solver"):
        FieldRun(eq, st, [0.0, 0.1], solver="euler", solver_options={"dt": 1.5 * dt_lim}).run()
    # Past the check (checkerboard grows from noise): the guard raises instead of returning NaNs.
    run = FieldRun(eq, st, np.linspace(0, 200 * dt_lim, 11), solver="euler", solver_options={"dt": 1.5 * dt_lim})
    run.driver.check = lambda *a: None
    with pytest.raises(SolverFailure, match="non-finite|negative"):
        run.run()
