"""Small builders shared by the field-solver tests (tiny grids keep compile and run times low)."""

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
