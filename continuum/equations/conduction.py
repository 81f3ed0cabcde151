"""One field problem: everything the conduction-level solvers need, built once.

docs/design.md section 4, level 2 (phi frozen, no mean flow):
    (N/2) rho phi dTheta_T/dt = div(kappa grad Theta_T) + Gamma_T,   kappa = kappa_hat(phi) sqrt(Theta_T)
    (N_r/2) rho phi dTheta_R/dt = Gamma_R                              (Model II)
:func:`build_problem` evaluates the closures once on the grid and returns a public
:class:`FieldProblem`: the per-cell coefficients, the face conductances, the walls' ghost-cell
forms (each wall states its own, closures.walls), the model's sink kernel arguments and the
conductivity's flux potential. The py-pde PDE (continuum.equations.conduction_pde) and the fused stepper
(continuum.steppers.fused) both consume it, and neither reads the other's attributes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import pde

from closures.conductivity import Conductivity, conductivity_for_model, flux_potential
from closures.kernels import constant_sink_coefficient, stiffness_on_arrays
from closures.walls import ThermalWall, WallCells

from continuum.equations import boundaries


class GhostForm(NamedTuple):
    """Ghost cells of one axis: periodic, or Theta_g = alpha Theta_i + beta on each side
    (``alpha[0]``, ``beta[0]``: the lower side; arrays over the cells along the wall)."""

    periodic: bool
    alpha: np.ndarray
    beta: np.ndarray


@dataclass
class FieldProblem:
    """The discretised conduction problem on a py-pde Cartesian grid (SI units).

    ``phi``, ``kappa_hat`` [kg/m^2 3D, kg/m 2D], ``inv_cap`` = 2/(N rho phi) and ``coef`` =
    phi g0/(d sqrt(pi)) [1/m] are cell arrays; ``kappa_full`` is kappa_hat with one ghost layer
    (wrapped on periodic axes, mirrored at walls); ``face_conductances[ax]`` = mean kappa_hat of
    the two cells of a face / dx^2; ``ghosts[ax]`` the walls' :class:`GhostForm`; ``sink`` the
    model's kernel record; ``flux_potential`` the compiled psi with kappa_hat grad psi =
    kappa grad Theta; ``bc`` the same walls as py-pde boundary conditions.
    """

    grid: pde.CartesianGrid
    model: object
    conductivity: Conductivity | None
    walls: list
    phi: np.ndarray
    kappa_hat: np.ndarray
    inv_cap: np.ndarray
    coef: np.ndarray
    kappa_full: np.ndarray
    face_conductances: list
    ghosts: list
    sink: object
    bc: dict
    theta_t0: np.ndarray
    theta_r0: np.ndarray
    flux_potential: object = flux_potential
    info: dict = field(default_factory=dict)

    @property
    def rotating(self) -> bool:
        return bool(self.model.carries_rotation)

    @property
    def particles(self):
        return self.model.particles

    @property
    def b_const(self) -> float:
        """b / coef when the sink's X is constant, else -1 (closures.kernels.constant_sink_coefficient)."""
        return constant_sink_coefficient(self.sink)

    def initial_state(self):
        """Theta_T0 (a py-pde ScalarField) or [Theta_T0, Theta_R0] (a FieldCollection, Model II)."""
        t_field = pde.ScalarField(self.grid, self.theta_t0.copy(), label="Theta_T")
        if not self.rotating:
            return t_field
        return pde.FieldCollection([t_field, pde.ScalarField(self.grid, self.theta_r0.copy(), label="Theta_R")])

    def hottest_wall(self) -> float:
        """The largest thermal-wall temperature [m^2/s^2] (0 without thermal walls)."""
        return max([w.theta_w for pair in self.walls for w in pair if isinstance(w, ThermalWall)], default=0.0)

    def explicit_rate_bound(self, theta_max, sink=True, theta_r=None):
        """Upper bound [1/s] of the rate Jacobian's spectral radius at temperatures <= theta_max.

        Conduction: inv_cap sum_axes 4 kappa_hat sqrt(theta)/dx^2 (the checkerboard mode), plus
        the local sink's stiffness (closures.kernels.stiffness_on_arrays: (3/2) b sqrt(Theta)
        for Theta_T and the spin relaxation rate for Theta_R, largest at Theta_R = 0).
        Forward Euler is stable for dt * bound <= 2.
        """
        g = self.grid
        cond = self.inv_cap * self.kappa_hat * np.sqrt(theta_max) * sum(4.0 / dx ** 2 for dx in g.discretization)
        if not sink:
            return float(np.max(cond))
        th = np.full(self.coef.size, float(theta_max))
        tr = np.zeros_like(th) if theta_r is None else np.broadcast_to(theta_r, self.grid.shape).ravel().astype(float)
        out = np.empty_like(th)
        stiffness_on_arrays(th, tr, np.ascontiguousarray(self.coef).ravel(), self.sink, out)
        return float(np.max(cond.ravel() + out))


def _padded(a, periodic):
    """``a`` with one ghost layer per axis: wrapped on periodic axes, repeated at walls."""
    out = a
    for ax, per in enumerate(periodic):
        pad = [(0, 0)] * a.ndim
        pad[ax] = (1, 1)
        out = np.pad(out, pad, mode="wrap" if per else "edge")
    return out


def face_conductances(grid, kappa_full):
    """k_f = mean kappa_hat of the two cells / dx^2 on every face, one array per axis
    (axis ``ax``: shape[ax] + 1 faces along it, the cells' shape along the others)."""
    n = grid.num_axes
    out = []
    for ax in range(n):
        lo = [slice(1, -1)] * n
        hi = [slice(1, -1)] * n
        lo[ax] = slice(0, -1)
        hi[ax] = slice(1, None)
        k = 0.5 * (kappa_full[tuple(lo)] + kappa_full[tuple(hi)])
        out.append(np.ascontiguousarray(k / grid.discretization[ax] ** 2))
    return out


def _wall_cells(model, phi, kappa_hat, ax, index, dx):
    return WallCells(model.particles, model.radial, np.take(phi, index, axis=ax),
                     np.take(kappa_hat, index, axis=ax), dx)


def ghost_forms(grid, model, walls, phi, kappa_hat):
    """Per axis the :class:`GhostForm` that the walls of ``walls`` (per axis a (lower, upper)
    pair, continuum.equations.boundaries.normalise) state for the cells next to them."""
    out = []
    for ax, (lo, hi) in enumerate(walls):
        other = tuple(n for i, n in enumerate(grid.shape) if i != ax)
        alpha, beta = np.ones((2,) + other), np.zeros((2,) + other)
        if not lo.periodic:
            dx = grid.discretization[ax]
            for side, (wall, index) in enumerate(((lo, 0), (hi, -1))):
                a, b = wall.ghost_form(_wall_cells(model, phi, kappa_hat, ax, index, dx))
                alpha[side], beta[side] = a, b
        out.append(GhostForm(bool(lo.periodic), np.ascontiguousarray(alpha), np.ascontiguousarray(beta)))
    return out


def py_pde_conditions(grid, model, walls, phi, kappa_hat):
    """The walls as py-pde boundary conditions of Theta_T ("periodic" per axis, else per side)."""
    bcs = {}
    for ax, (lo, hi) in enumerate(walls):
        name = boundaries.AXES[ax]
        if lo.periodic:
            bcs[name] = "periodic"
            continue
        dx = grid.discretization[ax]
        bcs[name + "-"] = lo.py_pde_condition(_wall_cells(model, phi, kappa_hat, ax, 0, dx))
        bcs[name + "+"] = hi.py_pde_condition(_wall_cells(model, phi, kappa_hat, ax, -1, dx))
    return bcs


def as_conductivity(conductivity, model):
    """A conductivity closure from None (the model's default), a registry name, or a closure."""
    if conductivity is None or isinstance(conductivity, str):
        return conductivity_for_model(model, conductivity)
    if not isinstance(conductivity, Conductivity):
        raise TypeError(f"conductivity must be a name or a closures.conductivity closure, got {conductivity!r}")
    if conductivity.dim != model.particles.dim:
        raise ValueError(f"conductivity {conductivity!r} is for dim={conductivity.dim}, the model's "
                         f"particles have dim={model.particles.dim}")
    return conductivity


def build_problem(model, grid, walls, phi, theta_t0, theta_r0=None, *, conductivity=None,
                  kappa_hat=None) -> FieldProblem:
    """The :class:`FieldProblem` of ``model`` on ``grid`` (a py-pde Cartesian grid, 1D allowed
    for either dimension of the particles) with walls (per axis one wall or a (lower, upper)
    pair), cell arrays (or numbers) ``phi`` and ``theta_t0`` [m^2/s^2], ``theta_r0`` (Model II;
    None: Model I's equilibrium q lam Theta_T0), a conductivity (None: the model's default, a
    registry name, or a closure). ``kappa_hat`` overrides the closure's values (manufactured
    solutions in tests).
    """
    p = model.particles
    if grid.dim != p.dim and grid.dim != 1:
        raise ValueError(f"grid dimension {grid.dim} does not match particles.dim = {p.dim} "
                         "(a 1D grid is allowed for either)")
    walls = boundaries.normalise(walls, grid.num_axes)
    if [bool(lo.periodic) for lo, _ in walls] != list(grid.periodic):
        raise ValueError("the grid's periodic axes differ from the periodic walls")
    phi = np.broadcast_to(np.asarray(model.check_phi(phi), float), grid.shape).copy()
    cond = None
    if kappa_hat is None:
        cond = as_conductivity(conductivity, model)
        kh = np.asarray(cond.kappa_hat(phi), float).reshape(grid.shape)
    else:
        kh = np.broadcast_to(np.asarray(kappa_hat, float), grid.shape).copy()
        if not np.all(np.isfinite(kh)) or np.any(kh < 0):
            raise ValueError("kappa_hat must be finite and >= 0")
    th = np.broadcast_to(np.asarray(theta_t0, float), grid.shape).copy()
    if model.carries_rotation:
        tr = (np.asarray(model.equilibrium_theta_r(th), float) if theta_r0 is None
              else np.broadcast_to(np.asarray(theta_r0, float), grid.shape).copy())
    else:
        tr = np.zeros(grid.shape)
    kappa_full = _padded(kh, grid.periodic)
    return FieldProblem(
        grid=grid, model=model, conductivity=cond, walls=walls, phi=phi, kappa_hat=kh,
        inv_cap=2.0 / (p.dim * p.density * phi), coef=np.asarray(model.collision_coefficient(phi), float),
        kappa_full=kappa_full, face_conductances=face_conductances(grid, kappa_full),
        ghosts=ghost_forms(grid, model, walls, phi, kh), sink=model.kernel_args(),
        bc=py_pde_conditions(grid, model, walls, phi, kh), theta_t0=th, theta_r0=tr)
