"""Small builders shared by the field-solver tests (tiny grids keep compile and run times low)."""

import numpy as np
import pde

from closures import (ClassicalKT, ConstantRestitution, CoulombFriction, ModelI, ModelII,
                      Particles, VelocityDependentRestitution)
from closures.conductivity import conductivity_for_model
from continuum import boundaries
from continuum.field import GranularEnergyPDE

D, RHO = 2e-3, 7800.0
MONO = Particles.monolayer_spheres(D, RHO)
SPHERES = Particles(3, D, RHO)
FRIC = CoulombFriction(0.6, 0.1)
MODELS = {"classical": ClassicalKT, "model-i": ModelI, "model-ii": ModelII}


def restitution(kind):
    return ConstantRestitution(0.9) if kind == "const" else VelocityDependentRestitution()


def build(model, cells, length, walls, phi, theta_t, theta_r=None, forcing=None):
    """(pde, state) on a box [0, length]^n with the model's conductivity closure."""
    n = len(cells)
    walls = boundaries.normalise(walls, n)
    grid = pde.CartesianGrid([[0.0, length]] * n, cells, periodic=boundaries.periodic_flags(walls))
    coords = [grid.cell_coords[..., i] for i in range(n)]
    phi_a = np.broadcast_to(phi(*coords) if callable(phi) else phi, grid.shape).astype(float)
    th = np.broadcast_to(theta_t(*coords) if callable(theta_t) else theta_t, grid.shape).astype(float)
    kappa_hat = conductivity_for_model(model).kappa_hat(phi_a)
    bc = boundaries.to_py_pde(walls, model.particles, phi_a, kappa_hat)
    eq = GranularEnergyPDE(model, grid, phi_a, kappa_hat, bc, forcing=forcing)
    t = pde.ScalarField(grid, th)
    if model.carries_rotation:
        tr = model.equilibrium_theta_r(th) if theta_r is None else np.broadcast_to(theta_r, grid.shape)
        return eq, pde.FieldCollection([t, pde.ScalarField(grid, np.array(tr, float))])
    return eq, t
