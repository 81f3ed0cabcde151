"""Small builders shared by the field-solver tests (tiny grids keep compile and run times low)."""

import math

import numpy as np
import pde

from closures import (ClassicalKT, ConstantRestitution, CoulombFriction, ModelI, ModelII,
                      Particles, VelocityDependentRestitution)
from continuum.equations import boundaries
from continuum.equations.conduction_pde import GranularEnergyPDE
from continuum.equations.conduction import build_problem

D, RHO = 2e-3, 7800.0
MONO = Particles.monolayer_spheres(D, RHO)
SPHERES = Particles(3, D, RHO)
FRIC = CoulombFriction(0.6, 0.1)
MODELS = {"classical": ClassicalKT, "model-i": ModelI, "model-ii": ModelII}


def restitution(kind):
    return ConstantRestitution(0.9) if kind == "const" else VelocityDependentRestitution()


def build(model, cells, length, walls, phi, theta_t, theta_r=None, forcing=None):
    """(pde, state) on a box [0, length]^n, through continuum.equations.conduction.build_problem (as scenes)."""
    n = len(cells)
    walls = boundaries.normalise(walls, n)
    grid = pde.CartesianGrid([[0.0, length]] * n, cells, periodic=boundaries.periodic_flags(walls))
    coords = [grid.cell_coords[..., i] for i in range(n)]
    phi_a = phi(*coords) if callable(phi) else phi
    th = theta_t(*coords) if callable(theta_t) else theta_t
    problem = build_problem(model, grid, walls, phi_a, th, theta_r)
    return GranularEnergyPDE(problem, forcing=forcing), problem.initial_state()


def shear_wave_between_walls(n, aspect, theta0=2.5e-3):
    """An elastic dilute gas (spheres, phi = 0.1) at rest between no-slip walls at x = 0 and
    L = 0.04 m with u_y = U sin(pi x/L), n cells across and periodic along y over L/aspect:
    (problem, x, U, viscous decay rate nu (pi/L)^2 [1/s])."""
    import math

    from closures.walls import NoSlipWall
    from continuum.equations.hydro import build_hydro_problem

    particles = Particles(3, 2e-3, 7800.0)
    model = ClassicalKT(particles, ConstantRestitution(1.0))
    length, phi = 0.04, 0.1
    ny = max(4, n // aspect)
    grid = pde.CartesianGrid([[0.0, length], [0.0, length / aspect]], [n, ny], periodic=[False, True])
    x = grid.cell_coords[..., 0]
    u0 = 1e-3 * math.sqrt(theta0)
    vel = np.stack([np.zeros(grid.shape), u0 * np.sin(np.pi * x / length)])
    problem = build_hydro_problem(model, grid, [NoSlipWall(), "periodic"], phi, theta0, velocity0=vel)
    nu = float(problem.transport.shear_viscosity.shear_viscosity(phi, theta0)) / (particles.density * phi)
    return problem, x, u0, nu * (np.pi / length) ** 2


def mode_history(problem, t_end, n_frames, project):
    """(s, amplitudes) of a hydrodynamic run of ``problem`` (continuum.equations.hydro) to t_end:
    project(phi, u, Theta_T, sqrt<Theta_T>) at n_frames times, s the scaled time int sqrt(<Theta>) dt
    [m] (trapezoid over the frames)."""
    from continuum.equations.hydro import HydroPDE
    from continuum.steppers.hydro import HydroSolver

    eq = HydroPDE(problem)
    state = problem.initial_state()
    stepper = HydroSolver(eq, cfl=0.3).make_stepper(state)
    times = np.linspace(0.0, t_end, n_frames)
    sq, amp = [], []
    for i, t in enumerate(times):
        if i:
            stepper(state, times[i - 1], t)
        phi, u, th, _ = problem.primitive(state.data)
        sq.append(math.sqrt(np.mean(th)))
        amp.append(project(phi, u, th, sq[-1]))
    s = np.concatenate(([0.0], np.cumsum(0.5 * (np.array(sq[1:]) + np.array(sq[:-1])) * np.diff(times))))
    return s, np.array(amp)


def haff_time_for(model, phi, theta0, s_end):
    """The time [s] at which the scaled time int sqrt(Theta_h) dt reaches s_end [m] on Haff's law
    Theta_h = Theta0/(1 + t/t0)^2, t0 = 2/(zeta_hat sqrt(Theta0)), zeta_hat from the model's rate."""
    zeta_hat = -model.rates(phi, 1.0)[0]
    t0 = 2.0 / (zeta_hat * math.sqrt(theta0))
    return t0 * math.expm1(s_end / (math.sqrt(theta0) * t0))


def sod_tube(dim):
    """Sod's problem for an elastic dilute gas of tiny particles (the mean free path far below any
    cell): (model, gamma = 1 + 2/N, the left and right states (phi, u, phi Theta) as
    riemann_exact.sample takes them (phi in place of the density), t_end [s])."""
    particles = Particles(dim, 1e-11, 1.0)
    model = ClassicalKT(particles, ConstantRestitution(1.0))
    return model, 1.0 + 2.0 / dim, (1e-5, 0.0, 1e-5 * 1e4), (1.25e-6, 0.0, 1.25e-6 * 8e3), 2e-3
