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
