"""The hydrodynamic level's super-time-stepped diffusion (continuum.discretisation.hydro_kernels,
``diffusion="sts"``/``"auto"`` of the hydro solver; docs/design.md section 4, level 3).

What could be false and is checked:

* the split step (sink, RKL2 of the diffusive fluxes, SSP-RK2 of the hyperbolic ones) is second
  order in dt: its error against an independent explicit run at a far smaller step falls 4x per
  halving of a fixed step;
* it conserves mass and momentum to round-off, and energy with the dissipated energy it accounts;
* at the conduction-level limit it decays a shear wave between no-slip walls at the viscous rate;
* the step of a 4x finer grid is set by the acoustic CFL: the steps grow at most 6x (the explicit
  diffusion's grow about 16x), and "auto" equals "explicit" bit for bit where the diffusion is not
  the step's limit;
* a fixed step beyond the acoustic limit is refused with one line naming dt, and bad options name
  themselves.
"""

import math

import numpy as np
import pde
import pytest

from cases.scenes import hot_slab, uniform_box
from closures import ModelII, VelocityDependentRestitution
from continuum.equations.hydro import HydroPDE, build_hydro_problem
from continuum.errors import ParameterError
from continuum.run.loop import FieldRun
from continuum.steppers.hydro import HydroSolver

from field_helpers import FRIC, MONO, shear_wave_between_walls

THETA0 = 2.5e-3


def _advance(eq, state, t_end, dt=None, **kw):
    solver = HydroSolver(eq, **kw)
    state = state.copy()
    solver.make_stepper(state, dt)(state, 0.0, t_end)
    return state.data, solver.info


def test_split_step_is_second_order_against_an_explicit_reference():
    """hot_slab at 128 cells over 2 % of its t_end with fixed steps dt0/2^k, k = 0..3 (dt0 the
    acoustic limit's 0.8, 11 steps): the error of the super-time-stepped step against explicit
    diffusion at dt0/64 falls at second order: the least-squares order over the three halvings is
    within [1.7, 2.3] and no single halving gains less than 2.8x (first order: 2x). Measured: with
    Garzo-Dufty transport (the default) errors 2.77e-4, 8.14e-5, 2.66e-5, 5.74e-6 (ratios 3.40,
    3.06, 4.64; order 1.84), with Lun's 3.42, 3.81, 3.11 (order 1.80); the reference at dt0/256
    changes them by < 1e-9. The single ratios scatter because 11-88 steps are not yet asymptotic;
    the mu flux of Garzo-Dufty couples the frozen-phi diffusion to the hyperbolic part's phi."""
    sc = hot_slab(cells=128)
    eq, state = sc.field_pde()
    amax, dmax, _ = eq.step_rates(state)
    assert amax / dmax < 0.3  # the explicit diffusion limit is the tighter: the split matters
    t_end = 0.02 * sc.t_end
    n0 = int(math.ceil(t_end * amax / 0.32))
    ref, _ = _advance(eq, state, t_end, adaptive=False, dt=t_end / (64 * n0 * math.ceil(dmax / amax)),
                      diffusion="explicit")
    errs = []
    for k in range(4):
        got, info = _advance(eq, state, t_end, adaptive=False, dt=t_end / (n0 * 2 ** k), diffusion="sts")
        assert info["steps"] == n0 * 2 ** k and info["rejected"] == 0
        errs.append(float(np.max(np.abs(got[2] - ref[2])) / np.max(ref[2])))  # the energy density
    ratios = [errs[i] / errs[i + 1] for i in range(3)]
    order = -np.polyfit(np.arange(4), np.log2(errs), 1)[0]
    assert 1.7 < order < 2.3 and all(r > 2.8 for r in ratios), (errs, ratios, order)


def test_split_step_conserves_mass_momentum_and_energy():
    """Periodic box, Model II with e(v), perturbed density, temperature and velocity, every step
    super-time-stepped: mass and momentum to round-off, kinetic + fluctuation energy + the
    dissipated energy the solver accounts for at the initial energy to round-off."""
    model = ModelII(MONO, VelocityDependentRestitution(), FRIC)
    length, n = 0.08, 16
    grid = pde.CartesianGrid([[0.0, length]] * 2, [n, n], periodic=True)
    x, y = grid.cell_coords[..., 0], grid.cell_coords[..., 1]
    rng = np.random.default_rng(3)
    phi = 0.2 * (1 + 0.2 * np.sin(2 * np.pi * x / length) * np.cos(4 * np.pi * y / length))
    th = THETA0 * (1 + 0.5 * rng.random(grid.shape))
    u = 0.2 * math.sqrt(THETA0) * np.stack([np.cos(2 * np.pi * y / length), np.sin(2 * np.pi * x / length)])
    problem = build_hydro_problem(model, grid, "periodic", phi, th, velocity0=u)
    eq = HydroPDE(problem)
    state = problem.initial_state()
    vol = float(np.prod(problem.grid.discretization))
    mass0, mom0 = state.data[0].sum(), state.data[1:3].sum(axis=(1, 2))
    e0 = (state.data[3].sum() + state.data[4].sum()) * vol
    data, info = _advance(eq, state, 0.4, diffusion="sts")
    assert info["steps"] > 10
    scale = np.abs(data[1:3]).sum()
    assert abs(data[0].sum() / mass0 - 1) < 1e-13
    assert np.all(np.abs(data[1:3].sum(axis=(1, 2)) - mom0) < 1e-13 * scale)
    e1 = (data[3].sum() + data[4].sum()) * vol
    assert abs(e1 + eq.dissipated_J - e0) < 1e-12 * e0
    assert eq.dissipated_J > 0.3 * e0


def test_super_time_stepped_shear_wave_decays_at_the_viscous_rate():
    """Elastic gas between no-slip walls, u_y = U sin(pi x/L), 128 cells so that the explicit
    diffusion limit is far below the acoustic one: the super-time-stepped run decays it at
    nu (pi/L)^2 to 1 % in a small fraction of the explicit steps."""
    problem, x, u0, rate = shear_wave_between_walls(128, 32, THETA0)
    length = 0.04
    t_end = 0.5 / rate
    eq = HydroPDE(problem)
    state = problem.initial_state()
    data, info = _advance(eq, state, t_end, diffusion="sts")
    explicit_steps = t_end * eq.step_rates(state)[1] / 0.8
    assert info["steps"] < 0.2 * explicit_steps
    _, u, _, _ = problem.primitive(data)
    amp = np.sum(u[1] * np.sin(np.pi * x / length)) / np.sum(np.sin(np.pi * x / length) ** 2)
    assert math.log(u0 / amp) / t_end == pytest.approx(rate, rel=0.01)


def test_steps_of_a_finer_grid_follow_the_acoustic_limit():
    """hot_slab over 5 % of its t_end: from 256 to 1024 cells the split step's steps grow at most
    6x (the acoustic CFL's 4x), where explicit diffusion's grow more than 12x (its dx^2 limit); at
    1024 cells (the acoustic limit 20x the diffusive one) the default takes the split step."""
    steps = {}
    for cells in (256, 1024):
        sc = hot_slab(cells=cells)
        eq, state = sc.field_pde()
        for mode in ("sts", "explicit") + (("auto",) if cells == 1024 else ()):
            steps[cells, mode] = _advance(eq, state, 0.05 * sc.t_end, diffusion=mode)[1]["steps"]
    assert steps[1024, "sts"] <= 6 * steps[256, "sts"], steps
    assert steps[1024, "explicit"] > 12 * steps[256, "explicit"], steps
    assert steps[1024, "auto"] == steps[1024, "sts"], steps


def test_auto_equals_explicit_where_diffusion_is_not_the_limit():
    """uniform_box forced to the hydrodynamic level (its acoustic limit is the step's): "auto" takes
    the explicit step, bit for bit."""
    sc = uniform_box(level="hydrodynamic")
    eq, state = sc.field_pde()
    amax, dmax, _ = eq.step_rates(state)
    assert amax > dmax / HydroSolver.STS_SWITCH
    a, _ = _advance(eq, state, 0.2, diffusion="auto")
    b, _ = _advance(eq, state, 0.2, diffusion="explicit")
    assert np.array_equal(a, b)


def test_fixed_step_limits_and_bad_options(tmp_path):
    """A fixed step is refused above the acoustic limit when the diffusion is super-time-stepped
    and above the (tighter) diffusive one when it is explicit; bad diffusion options name
    themselves."""
    sc = hot_slab(cells=256)
    eq, state = sc.field_pde()
    acoustic = HydroSolver(eq, diffusion="auto").fixed_step_limit(state)
    explicit = HydroSolver(eq, diffusion="explicit").fixed_step_limit(state)
    assert explicit < 0.2 * acoustic
    times = np.array([0.0, 0.01 * sc.t_end])
    done = FieldRun(eq, state.copy(), times, solver="hydro",
                    solver_options={"dt": 0.5 * acoustic, "adaptive": False}).run()  # 5x the explicit limit
    assert np.all(np.isfinite(done.final.data)) and done.info["solver_info"]["rejected"] == 0
    for opts in ({"dt": 1.2 * acoustic, "adaptive": False},
                 {"dt": 0.5 * acoustic, "adaptive": False, "diffusion": "explicit"}):
        with pytest.raises(ParameterError, match="dt = .* cannot be stable"):
            FieldRun(eq, state.copy(), times, solver="hydro", solver_options=opts).run()
    with pytest.raises(ValueError, match="diffusion must be one of"):
        HydroSolver(eq, diffusion="implicit")
    with pytest.raises(ValueError, match="sts_max"):
        HydroSolver(eq, sts_max=1)


def test_pypde_tolerances_on_the_hydrodynamic_level_follow_the_energy():
    """py-pde's adaptive steppers on the hydrodynamic state get an absolute tolerance relative to
    the energy density (HydroPDE.error_scale), not to the state's largest entry, the mass density
    (hundreds of kg/m^3, a tolerance that left a linear mode 400 % off unnoticed)."""
    from continuum.backends.pypde import ADAPTIVE_RTOL, PyPDEDriver

    sc = hot_slab(cells=32)
    eq, state = sc.field_pde()
    run = FieldRun(eq, state, np.array([0.0, 0.01]), solver="runge-kutta", solver_options={"adaptive": True})
    opts, _ = PyPDEDriver("runge-kutta", {"adaptive": True})._options(run)
    energy = state.data[eq.problem.nd + 1]
    assert opts["tolerance"] == pytest.approx(ADAPTIVE_RTOL * np.max(energy), rel=1e-12)
    assert opts["tolerance"] < 0.05 * ADAPTIVE_RTOL * np.max(state.data[0])
