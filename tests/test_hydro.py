"""The hydrodynamic level (docs/design.md section 4, level 3): homogeneous limit, conservation, the
energy budget, the shock tube of the elastic dilute gas, walls, packing, output and resume.

Grids are tiny and the closure types few: every new combination of model, restitution and
dimension compiles the step loop once (a few seconds, then cached)."""

import math

import numpy as np
import pde
import pytest

from closures import (ChialvoSundaresan, ClassicalKT, ConstantRestitution, ModelI,
                      ModelII, VelocityDependentRestitution)
from closures.walls import SpecularWall
from continuum.errors import SolverFailure
from continuum.homogeneous import cool
from continuum.equations.hydro import HydroPDE, build_hydro_problem
from continuum.steppers.hydro import HydroSolver

from field_helpers import FRIC, MONO, SPHERES, shear_wave_between_walls, sod_tube
from riemann_exact import sample

THETA0 = 2.5e-3


def _run(problem, t_end, **solver_kw):
    eq = HydroPDE(problem)
    state = problem.initial_state()
    solver = HydroSolver(eq, **solver_kw)
    solver.make_stepper(state)(state, 0.0, t_end)
    return eq, state, solver


UNIFORM = [  # (dims of the grid, particles, model): every model, both restitutions, 1D/2D/3D
    (2, MONO, lambda p: ClassicalKT(p, VelocityDependentRestitution())),
    (2, MONO, lambda p: ModelI(p, ConstantRestitution(0.9), FRIC)),
    (2, MONO, lambda p: ModelII(p, VelocityDependentRestitution(), FRIC)),
    (2, MONO, lambda p: ChialvoSundaresan(p, ConstantRestitution(0.9), FRIC)),
    (1, SPHERES, lambda p: ModelII(p, ConstantRestitution(0.9), FRIC)),
    (3, SPHERES, lambda p: ModelI(p, VelocityDependentRestitution(), FRIC)),
]


@pytest.mark.parametrize("dims,particles,make", UNIFORM)
def test_uniform_state_is_the_homogeneous_ode(dims, particles, make):
    """A uniform periodic gas at rest: the hydrodynamic solver equals the ODE to 1e-6 over three
    decades of cooling (accuracy 0.003: the Strang-split local sink step is second order)."""
    model = make(particles)
    phi = 0.25
    ref = cool(model, phi, THETA0, 1e3, t_eval=np.geomspace(1e-3, 1e3, 300))
    t_end = float(ref.t[np.argmax(ref.theta_t < 1e-3 * THETA0)])
    grid = pde.CartesianGrid([[0.0, 0.02]] * dims, [4] * dims, periodic=True)
    problem = build_hydro_problem(model, grid, "periodic", phi, THETA0)
    _, state, solver = _run(problem, t_end, accuracy=0.003)
    _, u, th, tr = problem.primitive(state.data)
    hom = cool(model, phi, THETA0, t_end, t_eval=[0.0, t_end])
    assert hom.theta_t[-1] < 1.01e-3 * THETA0
    np.testing.assert_allclose(th, hom.theta_t[-1], rtol=1e-6)
    assert np.all(u == 0.0)
    if model.carries_rotation:
        np.testing.assert_allclose(tr, hom.theta_r[-1], rtol=1e-6)


def _perturbed_box(model, n=16, length=0.08, seed=3):
    grid = pde.CartesianGrid([[0.0, length]] * 2, [n, n], periodic=True)
    x, y = grid.cell_coords[..., 0], grid.cell_coords[..., 1]
    rng = np.random.default_rng(seed)
    phi = 0.2 * (1 + 0.2 * np.sin(2 * np.pi * x / length) * np.cos(4 * np.pi * y / length))
    th = THETA0 * (1 + 0.5 * rng.random(grid.shape))
    u = 0.2 * math.sqrt(THETA0) * np.stack([np.cos(2 * np.pi * y / length), np.sin(2 * np.pi * x / length)])
    return build_hydro_problem(model, grid, "periodic", phi, th, velocity0=u)


def test_conservation_and_energy_budget():
    """Periodic box, Model II with e(v), density, temperature and velocity perturbed: mass and
    momentum are conserved to round-off, and kinetic + fluctuation energy + the dissipated energy
    the solver accounts for stay at the initial energy to round-off; that account equals the
    time integral of the closures' dissipation rate over the frames to 1e-4."""
    model = ModelII(MONO, VelocityDependentRestitution(), FRIC)
    problem = _perturbed_box(model)
    eq = HydroPDE(problem)
    state = problem.initial_state()
    stepper = HydroSolver(eq).make_stepper(state)
    vol = float(np.prod(problem.grid.discretization))
    mass0, mom0 = state.data[0].sum(), state.data[1:3].sum(axis=(1, 2))
    e0 = (state.data[3].sum() + state.data[4].sum()) * vol
    times = np.linspace(0.0, 0.4, 161)
    power = [_dissipation_power(problem, state.data) * vol]
    for t0, t1 in zip(times[:-1], times[1:]):
        stepper(state, t0, t1)
        power.append(_dissipation_power(problem, state.data) * vol)
    scale = np.abs(state.data[1:3]).sum()
    assert abs(state.data[0].sum() / mass0 - 1) < 1e-13
    assert np.all(np.abs(state.data[1:3].sum(axis=(1, 2)) - mom0) < 1e-13 * scale)
    e1 = (state.data[3].sum() + state.data[4].sum()) * vol
    assert abs(e1 + eq.dissipated_J - e0) < 1e-12 * e0
    assert eq.dissipated_J > 0.3 * e0  # the run dissipates a good part of the energy
    integral = np.trapezoid(power, times)
    assert abs(integral / eq.dissipated_J - 1) < 1e-4


def _dissipation_power(problem, data):
    """-(Gamma_T + Gamma_R) summed over the cells [W/m^3 per cell] from the model's rates."""
    phi, _, th, tr = problem.primitive(data)
    model = problem.model
    r_t, r_r = model.rates(phi, th, tr)
    m = problem.rho * phi
    return float(-np.sum(problem.ncomp * m * r_t + problem.rot * m * r_r))


@pytest.mark.parametrize("dim", [3, 2])
def test_shock_tube_converges_to_the_ideal_gas_riemann_solution(dim):
    """Elastic (e = 1), dilute (phi = 1e-5) gas of particles so small that the mean free path is
    far below the cell size: Sod's problem converges to the exact ideal-gas Riemann solution with
    gamma = 1 + 2/N (5/3 in 3D, 2 in 2D); the L1 error of the density falls at order ~0.8 (a
    second-order scheme's rate with a contact discontinuity)."""
    model, gamma, left, right, t_end = sod_tube(dim)
    errs = []
    for n in (100, 200, 400):
        grid = pde.CartesianGrid([[0.0, 1.0]], [n])
        x = grid.cell_coords[..., 0]
        problem = build_hydro_problem(model, grid, [(SpecularWall(), SpecularWall())],
                                      np.where(x < 0.5, 1e-5, 1.25e-6), np.where(x < 0.5, 1e4, 8e3))
        _, state, _ = _run(problem, t_end)
        phi, u, _, _ = problem.primitive(state.data)
        exact = sample(left, right, gamma, (x - 0.5) / t_end)
        errs.append(np.mean(np.abs(phi - exact[0])) / left[0])
        assert np.mean(np.abs(u[0] - exact[1])) < 0.02 * 129.0  # velocity within 2 % of c_L
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert errs[-1] < 2.5e-3, errs
    assert np.all((orders > 0.6) & (orders < 1.2)), (errs, orders)


def test_no_slip_walls_decay_a_shear_flow_at_the_viscous_rate():
    """Elastic gas at rest between no-slip walls at x = 0, L with u_y = U sin(pi x/L): the wall
    velocity vanishes and the profile decays at nu (pi/L)^2 (nu = eta/(rho phi)), to 1 %."""
    problem, x, u0, rate = shear_wave_between_walls(64, 8, THETA0)
    length = 0.04
    t_end = 0.5 / rate
    eq, state, _ = _run(problem, t_end)
    _, u, _, _ = problem.primitive(state.data)
    amp = np.sum(u[1] * np.sin(np.pi * x / length)) / np.sum(np.sin(np.pi * x / length) ** 2)
    assert math.log(u0 / amp) / t_end == pytest.approx(rate, rel=0.01)
    assert abs(state.data[0].sum() / problem.m0.sum() - 1) < 1e-13  # walls let no mass through


@pytest.mark.parametrize("specularity", [0.05, 0.2])
def test_partial_slip_walls_decay_a_shear_flow_at_the_robin_mode_rate(specularity):
    """Elastic gas at rest between Johnson-Jackson partial-slip walls (e_w = 1: no wall
    dissipation) at x = 0, L with u_y = U cos(k (x - L/2)), the mode of eta du/dn = -F u: k tan(k L/2)
    = C, C = F/eta from the wall's own friction (closures) and the shear viscosity. It decays at
    nu k^2 to 1e-3 (measured 2.8e-4, 2.3e-4 at 32 cells; k L/pi = 0.50 and 0.77, between the
    specular limit 0 and the no-slip 1); no mass crosses the walls, and the total energy is
    conserved to round-off while the mean flow loses 60 % of its kinetic energy: the walls' friction
    turns it into heat and they do no work."""
    from scipy.optimize import brentq

    from closures.walls import JohnsonJacksonWall

    model = ClassicalKT(SPHERES, ConstantRestitution(1.0))
    wall = JohnsonJacksonWall(1.0, specularity=specularity)
    length, phi, n = 0.04, 0.1, 32
    grid = pde.CartesianGrid([[0.0, length], [0.0, length / 8]], [n, 4], periodic=[False, True])
    x = grid.cell_coords[..., 0]
    eta = float(build_hydro_problem(model, grid, [wall, "periodic"], phi, THETA0).transport.shear_viscosity
                .shear_viscosity(phi, THETA0))
    c = float(wall.friction(SPHERES, phi, THETA0, model.radial)) / eta
    k = brentq(lambda k: k * math.tan(0.5 * k * length) - c, 1e-9, (math.pi - 1e-9) / length)
    mode = np.cos(k * (x - 0.5 * length))
    u0 = 1e-3 * math.sqrt(THETA0)
    problem = build_hydro_problem(model, grid, [wall, "periodic"], phi, THETA0,
                                  velocity0=np.stack([np.zeros(grid.shape), u0 * mode]))
    rate = eta / (SPHERES.density * phi) * k * k
    e0 = problem.initial_state().data[3].sum()
    t_end = 0.5 / rate
    eq, state, _ = _run(problem, t_end)
    _, u, _, _ = problem.primitive(state.data)
    amp = np.sum(u[1] * mode) / np.sum(mode ** 2)
    assert math.log(u0 / amp) / t_end == pytest.approx(rate, rel=1e-3)
    assert 0.3 < k * length / math.pi < 0.9
    assert abs(state.data[0].sum() / problem.m0.sum() - 1) < 1e-13
    assert abs(state.data[3].sum() / e0 - 1) < 1e-13
    assert (amp / u0) ** 2 < 0.4


def test_specular_walls_reflect_a_sound_pulse_and_keep_mass_and_energy():
    """A pressure pulse in a closed 1D box of specular adiabatic walls (elastic): mass and energy
    are conserved to round-off while the pulse reflects at the walls."""
    model = ClassicalKT(SPHERES, ConstantRestitution(1.0))
    grid = pde.CartesianGrid([[0.0, 0.1]], [50])
    x = grid.cell_coords[..., 0]
    problem = build_hydro_problem(model, grid, [(SpecularWall(), SpecularWall())], 0.1,
                                  THETA0 * (1 + np.exp(-((x - 0.02) / 0.005) ** 2)))
    vol = grid.discretization[0]
    e0 = problem.initial_state().data[2].sum() * vol
    eq, state, _ = _run(problem, 2.0)
    assert abs(state.data[0].sum() / problem.m0.sum() - 1) < 1e-13
    assert abs(state.data[2].sum() * vol / e0 - 1) < 1e-12
    assert eq.dissipated_J == 0.0


def test_reaching_packing_stops_with_the_cell_and_time():
    """A dense gas driven together by its initial velocity: phi reaches random close packing and
    the run stops with an error naming packing, the cell and the time."""
    model = ClassicalKT(SPHERES, ConstantRestitution(0.9))
    grid = pde.CartesianGrid([[0.0, 0.05]], [32], periodic=True)
    x = grid.cell_coords[..., 0]
    vel = -0.5 * np.sin(2 * np.pi * (x - 0.025) / 0.05)[None]
    problem = build_hydro_problem(model, grid, "periodic", 0.55, THETA0, velocity0=vel)
    with pytest.raises(SolverFailure, match=r"packing \(0.64\) in cell \(\d+,\) at x = .* at t = "):
        _run(problem, 1.0)


def test_bad_hydro_input_is_refused():
    model = ClassicalKT(SPHERES, ConstantRestitution(0.9))
    grid = pde.CartesianGrid([[0.0, 0.05]] * 2, [8, 8], periodic=True)
    with pytest.raises(ValueError, match="velocity0 must have 2 components"):
        build_hydro_problem(model, grid, "periodic", 0.2, THETA0, velocity0=[1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"phi \(volume fraction\)"):
        build_hydro_problem(model, grid, "periodic", 0.7, THETA0)
    with pytest.raises(ValueError, match="theta_t0"):
        build_hydro_problem(model, grid, "periodic", 0.2, -1.0)
    problem = build_hydro_problem(model, grid, "periodic", 0.2, THETA0)
    with pytest.raises(ValueError, match="cfl"):
        HydroSolver(HydroPDE(problem), cfl=2.0)


SINK_MODELS = [  # constant X without Theta_R (the Haff shortcut), and the general path
    (MONO, lambda p: ClassicalKT(p, ConstantRestitution(0.9))),
    (SPHERES, lambda p: ModelI(p, ConstantRestitution(0.8), FRIC)),
    (SPHERES, lambda p: ClassicalKT(p, VelocityDependentRestitution())),
    (SPHERES, lambda p: ModelII(p, ConstantRestitution(0.9), FRIC)),
    (MONO, lambda p: ModelII(p, VelocityDependentRestitution(), FRIC)),
]


@pytest.mark.parametrize("particles,make", SINK_MODELS)
def test_hydro_sink_step_is_the_local_sink_step_cell_by_cell(particles, make):
    """continuum.discretisation.hydro_kernels.sink_half takes, in every interior cell, exactly (bit for bit)
    closures.kernels.local_sink_step of the cell's Theta_T, Theta_R at frozen m, u (its Haff
    shortcut for constant X included), keeps m and momentum, and reports the energy it removed."""
    import continuum.discretisation.hydro_kernels as hk
    from closures.kernels import collision_coefficient_kernel, local_sink_step

    model = make(particles)
    p, a = model.particles, model.kernel_args()
    nd = p.dim if p.dim == 3 else 2
    ncomp = 0.5 * p.dim
    rot = 0.5 * p.n_rot if model.carries_rotation else 0.0
    rng = np.random.default_rng(7)
    shape = (4, 3, 2) if nd == 3 else (5, 4, 1)
    n, g = np.array([s - 2 if s > 2 else s for s in shape]), np.array([1 if s > 2 else 0 for s in shape])
    phi = rng.uniform(0.02, 0.45, shape)
    m = p.density * phi
    u = rng.normal(0.0, 0.05, (nd,) + shape)
    tt = THETA0 * 10 ** rng.uniform(-3, 0, shape)
    tr = tt * rng.uniform(0.0, 2.0, shape) if rot > 0 else np.zeros(shape)
    ke = 0.5 * m * np.sum(u * u, axis=0)
    parts = [m[None], m[None] * u, (ke + ncomp * m * tt)[None]] + ([(rot * m * tr)[None]] if rot > 0 else [])
    U = np.ascontiguousarray(np.concatenate(parts), float)
    U0 = U.copy()
    dt = 0.37 * p.diameter / float(np.sqrt(tt.max()))  # a long step: the sink step is exact in form for any dt
    removed, rmax = hk.sink_half(U, dt, nd, ncomp, rot, p.density, a, g, n)
    inner = tuple(slice(g[i], g[i] + n[i]) for i in range(3))
    rates = []
    for idx in np.ndindex(*[int(k) for k in n]):
        c = tuple(int(g[i]) + idx[i] for i in range(3))
        mc = U0[0][c]
        kc = 0.0
        for v in range(nd):  # the kernel's own arithmetic, so that equality can be exact
            kc += U0[1 + v][c] * U0[1 + v][c]
        kc = 0.5 * kc / mc
        th = (U0[nd + 1][c] - kc) / (ncomp * mc)
        trc = U0[nd + 2][c] / (rot * mc) if rot > 0 else 0.0
        th1, tr1, rate = local_sink_step(th, trc, collision_coefficient_kernel(mc / p.density, a), a, dt)
        rates.append(rate)
        assert th1 < th
        assert U[nd + 1][c] == kc + ncomp * mc * th1  # bit for bit
        if rot > 0:
            assert U[nd + 2][c] == rot * mc * tr1
    np.testing.assert_array_equal(U[: nd + 1], U0[: nd + 1])  # m and momentum untouched
    assert rmax == max(rates)
    total = np.sum(U0[nd + 1:][(slice(None),) + inner]) - np.sum(U[nd + 1:][(slice(None),) + inner])
    assert removed == pytest.approx(total, rel=1e-12) and removed > 0
