"""The hydrodynamic level (docs/design.md section 4, level 3): mass, momentum and energy on py-pde grids.

    d(rho phi)/dt + div(rho phi u) = 0
    d(rho phi u)/dt + div(rho phi u u) = -grad p + div tau
    (N/2) rho phi (dTheta_T/dt + u . grad Theta_T) = -p div u + tau : grad u - div q + Gamma_T
    (N_r/2) rho phi (dTheta_R/dt + u . grad Theta_R) = Gamma_R                       (Model II)
with p, the shear and bulk viscosities in tau and the conductivity in q = -kappa grad Theta_T from
the transport closures (closures.transport, Model I's e_eff for rough grains) and Gamma_T, Gamma_R
the model's sink (closures.kernels). :func:`build_hydro_problem` evaluates the closures' records
once; :class:`HydroPDE` is the py-pde PDE of the conserved state (its stepper "hydro" is
continuum.steppers.hydro.HydroSolver).

State: a py-pde FieldCollection [rho phi (kg/m^3, 3D; kg/m^2, 2D), momentum rho phi u (a vector
field of the grid's dimension), E = rho phi (|u|^2/2 + (N/2) Theta_T), and for Model II
R = (N_r/2) rho phi Theta_R]. N is the particles' dimension; the grid may have fewer axes (a 1D
slab of 3D spheres: the flow varies along x only, Theta_T still counts N = 3 degrees of freedom).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pde

from closures._validate import temperature
from closures.transport import transport_for_model
from closures.walls import PeriodicBoundary

from continuum.equations import boundaries
from continuum.discretisation import hydro_kernels as hk
from continuum.equations.units import per_extent
from continuum.errors import SolverFailure
from continuum.homogeneous import rotational_temperature

#: Per-frame statistics of a hydrodynamic run (columns of statistics.csv) on a grid with as many
#: axes as the particles have dimensions; with fewer, the extensive ones (energies, mass) are per
#: metre or per m^2 of the missing axes (continuum.equations.units.per_extent: "energy_J_per_m2", ...).
HYDRO_STATS = ["t_s", "theta_t_mean_m2_s2", "theta_t_min_m2_s2", "theta_t_max_m2_s2",
               "theta_r_mean_m2_s2", "energy_J", "kinetic_energy_J", "dissipated_J", "mass_kg",
               "phi_mean", "phi_variance", "structure_factor_peak", "mach_max"]
_EXTENSIVE = ("energy_J", "kinetic_energy_J", "dissipated_J", "mass_kg")


@dataclass
class HydroProblem:
    """The discretised hydrodynamic problem (SI units); see the module docstring."""

    grid: pde.CartesianGrid
    model: object
    transport: object
    walls: list
    m0: np.ndarray
    u0: np.ndarray
    theta_t0: np.ndarray
    theta_r0: np.ndarray
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        p = self.model.particles
        self.rho = float(p.density)
        self.n_dof = int(p.dim)
        self.ncomp = 0.5 * p.dim
        self.rot = 0.5 * p.n_rot if self.model.carries_rotation else 0.0
        # the state must stay below where any of its closures diverges: the model's g0 and the
        # transport closures' (a Lun pressure with Torquato's g0 passes packing before CS's does)
        self.packing = float(min(self.model.radial.packing, getattr(self.transport, "packing", np.inf)))
        self.nd = self.grid.num_axes
        n = list(self.grid.shape) + [1] * (3 - self.nd)
        self.n = np.array(n, dtype=np.int64)
        self.g = np.array([2] * self.nd + [0] * (3 - self.nd), dtype=np.int64)
        self.h = np.array(list(self.grid.discretization) + [1.0] * (3 - self.nd), float)
        self.periodic = np.array(list(self.grid.periodic) + [True] * (3 - self.nd), dtype=np.bool_)
        walls = []
        for ax in range(3):
            pair = self.walls[ax] if ax < self.nd else (PeriodicBoundary(), PeriodicBoundary())
            walls += [w.hydro_args(p, self.model.radial, self.transport) for w in pair]
        self.wall_args = tuple(walls)
        self.sink = self.model.kernel_args()
        self.transport_args = self.transport.kernel_args()

    @property
    def rotating(self) -> bool:
        return bool(self.model.carries_rotation)

    @property
    def nvar(self) -> int:
        return self.nd + 2 + (1 if self.rotating else 0)

    def conserved(self, m, u, theta_t, theta_r):
        """The state array (nvar, *grid.shape) from primitives (u: (nd, *shape))."""
        ke = 0.5 * m * np.sum(u * u, axis=0)
        parts = [m[None], m[None] * u, (ke + self.ncomp * m * theta_t)[None]]
        if self.rotating:
            parts.append((self.rot * m * theta_r)[None])
        return np.concatenate(parts)

    def primitive(self, data):
        """(phi, u (nd, ...), Theta_T, Theta_R) of a state array."""
        m = data[0]
        u = data[1:1 + self.nd] / m
        th = (data[1 + self.nd] - 0.5 * m * np.sum(u * u, axis=0)) / (self.ncomp * m)
        tr = data[2 + self.nd] / (self.rot * m) if self.rotating else np.zeros_like(m)
        return m / self.rho, u, th, tr

    def initial_state(self):
        g = self.grid
        fields = [pde.ScalarField(g, self.m0.copy(), label="rho_phi"),
                  pde.VectorField(g, self.m0 * self.u0, label="momentum"),
                  pde.ScalarField(g, self.conserved(self.m0, self.u0, self.theta_t0, self.theta_r0)[1 + self.nd],
                                  label="energy")]
        if self.rotating:
            fields.append(pde.ScalarField(g, self.rot * self.m0 * self.theta_r0, label="spin_energy"))
        return pde.FieldCollection(fields)

    def padded(self, data):
        """The state with ghost layers, as the 3D array of continuum.discretisation.hydro_kernels."""
        shape = (data.shape[0],) + tuple(int(x + 2 * y) for x, y in zip(self.n, self.g))
        U = np.zeros(shape)
        U[self.interior()] = data.reshape((data.shape[0],) + tuple(int(x) for x in self.n))
        return U

    def interior(self):
        return (slice(None),) + tuple(slice(int(a), int(a + b)) for a, b in zip(self.g, self.n))

    def unpadded(self, U):
        return U[self.interior()].reshape((U.shape[0],) + tuple(self.grid.shape))


def build_hydro_problem(model, grid, walls, phi, theta_t0, theta_r0=None, velocity0=0.0, *,
                        conductivity=None, transport=None) -> HydroProblem:
    """The :class:`HydroProblem` of ``model`` on a py-pde Cartesian ``grid`` (1 to N axes) with
    walls per axis (one wall or a (lower, upper) pair; closures.walls, with their momentum
    condition), cell arrays or numbers ``phi``, ``theta_t0`` [m^2/s^2], ``theta_r0`` (Model II;
    None: Model I's equilibrium), ``velocity0`` [m/s] (a number, a vector of the grid's dimension
    or an array (nd, *shape)). ``transport``: a closures.transport set (default:
    transport_for_model(model, conductivity))."""
    p = model.particles
    nd = grid.num_axes
    if nd > p.dim:
        raise ValueError(f"the grid has {nd} axes but the particles are {p.dim}-dimensional")
    walls = boundaries.normalise(walls, nd)
    if [bool(lo.periodic) for lo, _ in walls] != list(grid.periodic):
        raise ValueError("the grid's periodic axes differ from the periodic walls")
    phi = np.broadcast_to(np.asarray(model.check_phi(phi), float), grid.shape).copy()
    th = np.broadcast_to(temperature("theta_t0", theta_t0), grid.shape).astype(float)
    if np.any(th <= 0):
        raise ValueError(f"theta_t0 must be > 0 everywhere (m^2/s^2); minimum is {th.min():g}")
    if model.carries_rotation:
        tr = (np.asarray(model.equilibrium_theta_r(th), float) if theta_r0 is None
              else np.broadcast_to(temperature("theta_r0", theta_r0), grid.shape).astype(float))
    else:
        tr = np.zeros(grid.shape)
    u = np.asarray(velocity0, float)
    if u.ndim == 0:
        u = np.full((nd,) + grid.shape, float(u))
    elif u.ndim == 1:
        if u.size != nd:
            raise ValueError(f"velocity0 must have {nd} components (one per grid axis), got {u.size}")
        u = np.broadcast_to(u[(slice(None),) + (None,) * nd], (nd,) + grid.shape).copy()
    else:
        u = np.broadcast_to(u, (nd,) + grid.shape).copy()
    if not np.all(np.isfinite(u)):
        raise ValueError("velocity0 must be finite (m/s)")
    if transport is None:
        transport = transport_for_model(model, conductivity=conductivity)
    limit = getattr(transport, "packing", np.inf)
    if np.max(phi) >= limit:
        raise ValueError(f"phi must stay below {limit:g}, where the transport closures' g0 diverges; its "
                         f"maximum is {np.max(phi):g}")
    return HydroProblem(grid=grid, model=model, transport=transport, walls=walls, m0=p.density * phi,
                        u0=u, theta_t0=th, theta_r0=tr)


class HydroPDE(pde.PDEBase):
    """py-pde PDE of the conserved hydrodynamic state of a :class:`HydroProblem`.

    The rate (for py-pde's own steppers) is the transport operator plus the sink as a source; the
    package's "hydro" solver integrates the sink exactly by splitting instead.
    """

    explicit_time_dependence = False
    level = "hydrodynamic"

    def __init__(self, problem: HydroProblem):
        super().__init__()
        self.problem = problem
        self.model = problem.model
        self.grid = problem.grid
        self.rotating = problem.rotating
        self.dissipated_J = 0.0
        suffix = per_extent(self.model.particles, self.grid)
        self.stats_columns = [c + suffix if c in _EXTENSIVE else c for c in HYDRO_STATS]

    # -- the rate for py-pde's steppers -------------------------------------------------
    def make_evolution_rate(self, state, backend):
        """The compiled rate for py-pde's numba backends, on the whole grid or one MPI rank's
        subgrid (continuum.discretisation.hydro_mpi: halo exchange of two ghost layers)."""
        if getattr(backend, "name", "") == "numpy":
            raise NotImplementedError  # py-pde then falls back to evolution_rate
        from continuum.discretisation.hydro_mpi import make_rate

        return make_rate(self.problem, state)

    def evolution_rate(self, state, t=0.0):
        pr = self.problem
        U = pr.padded(np.asarray(state.data, float))
        dU = np.zeros_like(U)
        _stage_rate(pr, U, dU)
        out = state.copy()
        out.data[...] = pr.unpadded(dU)
        return out

    #: a fixed step above this multiple of the acoustic and diffusive limits of the initial state is
    #: refused (measured: the hot spot runs at 1.3; a 1D acoustic pulse of the elastic dilute gas
    #: runs at 0.9 and fails at 1.2; the adaptive step rejects above 1.5 cfl = 0.6)
    FIXED_STEP_FACTOR = 0.9

    def step_rates(self, state, viscous=True):
        """(acoustic, diffusive) rates [1/s] of ``state``: max sum_a (|u_a| + c)/h_a and
        max 2 D sum_a 1/h_a^2 of continuum.discretisation.hydro_kernels (their inverses are the
        explicit step's limits), and the fastest local relaxation rate of the sink [1/s]."""
        pr = self.problem
        U = pr.padded(np.asarray(state.data, float))
        nw, nv = pr.nd + 3, U.shape[0]
        amax, dmax = hk.stage(U, np.zeros((nw,) + U.shape[1:]), np.zeros((hk.NCOEF,) + U.shape[1:]), np.zeros_like(U),
                               pr.nd, pr.ncomp, pr.rot, pr.n_dof, pr.rho, pr.h, pr.g, pr.n, pr.periodic,
                               hk.BOTH if viscous else hk.HYPERBOLIC,
                               pr.transport_args, pr.wall_args, np.empty(nw), np.empty(nw), np.empty(nv),
                               np.empty(nv), np.empty(nv))
        relax = float(hk.sink_half(U, 0.0, pr.nd, pr.ncomp, pr.rot, pr.rho, pr.sink, pr.g, pr.n)[1])
        return float(amax), float(dmax), relax

    def error_scale(self, state):
        """The scale of py-pde's absolute step tolerances on this state [J/m^3 in 3D]: the smallest
        largest magnitude of the energies (E, and R when carried) over the grid, so that a relative
        tolerance on it bounds the temperatures' errors (the mass density, hundreds of kg/m^3,
        would leave them unchecked)."""
        pr = self.problem
        data = np.asarray(state.data, float)
        rows = [pr.nd + 1] + ([pr.nd + 2] if pr.rotating else [])
        scales = [float(np.max(np.abs(data[r]))) for r in rows]
        return min(x for x in scales if x > 0) if any(x > 0 for x in scales) else scales[0]

    def explicit_step_limit(self, state):
        """The largest fixed step [s] accepted for ``state`` with explicit diffusion:
        FIXED_STEP_FACTOR / (amax + dmax), the acoustic and diffusive rates of :meth:`step_rates`
        added, as in the adaptive step's explicit limit (continuum.discretisation.hydro_kernels.
        step_length; docs/design.md 4.7: a step with dt (amax + dmax) above about 1 amplifies the
        grid-scale modes)."""
        amax, dmax, _ = self.step_rates(state)
        rate = amax + dmax
        return self.FIXED_STEP_FACTOR / rate if rate > 0 else float("inf")

    # -- frames ---------------------------------------------------------------------
    def frame_fields(self, state):
        phi, u, th, tr = self.problem.primitive(state.data)
        vel = np.zeros((3,) + phi.shape)
        vel[:u.shape[0]] = u
        out = {"phi": phi, "velocity_m_s": vel, "Theta_T_m2_s2": th}
        if self.rotating:
            out["Theta_R_m2_s2"] = tr
        return out

    def snapshot(self, state):
        """phi, u [m/s], Theta_T (and Theta_R for Model II) [m^2/s^2] of a frame."""
        phi, u, th, tr = self.problem.primitive(state.data)
        out = {"phi": phi.copy(), "u": u.copy(), "theta_t": th.copy()}
        if self.rotating:
            out["theta_r"] = tr.copy()
        return out

    def snapshot_fields(self, snap):
        """The named fields of a :meth:`snapshot` (what snapshots.png shows)."""
        return snap

    def check_frame(self, state, t):
        pr = self.problem
        U = pr.padded(np.asarray(state.data, float))
        status, i, j, k = hk.check_state(U, pr.nd, pr.ncomp, pr.rot, pr.rho, pr.packing, pr.g, pr.n)
        if status != hk.OK:
            raise SolverFailure(status_message(pr, status, (i, j, k), t))

    def frame_statistics(self, state):
        """The HYDRO_STATS of a frame after t_s: mass-weighted Theta_T (mean, min, max) and Theta_R
        (evolved, Model II, or implied, Model I), the fluctuation energy (translational and
        rotational), the kinetic energy of the mean flow, the energy the sink removed, the mass
        (per metre or m^2 of missing axes, per_extent), phi's mean and variance, the peak of its
        structure factor and the largest Mach number."""
        pr = self.problem
        phi, u, th, tr = pr.primitive(state.data)
        vol = self.grid.cell_volumes
        m = pr.rho * phi * vol
        mass = float(m.sum())
        ke = 0.5 * m * np.sum(u * u, axis=0)
        # Theta_R evolved (Model II) or implied (Model I: q lam Theta_T), in the energy either way
        tr = rotational_temperature(self.model, th, tr)
        e_fluct = self.model.particles.energy_density(phi, th, tr) * vol
        mach = float(hk.mach_max(pr.padded(np.asarray(state.data, float)), pr.nd, pr.ncomp, pr.rho,
                                 pr.transport_args, pr.g, pr.n))
        dphi = phi - phi.mean()
        spec = np.abs(np.fft.rfftn(dphi)) ** 2 / phi.size
        spec.flat[0] = 0.0
        return [float(np.sum(m * th) / mass), float(th.min()), float(th.max()),
                float(np.sum(m * tr) / mass), float(e_fluct.sum()), float(ke.sum()), float(self.dissipated_J),
                mass, float(phi.mean()), float(np.mean(dphi * dphi)), float(spec.max()), mach]

    def restore(self, row):
        """Continue the dissipated-energy account of a resumed run from its last statistics row
        (the row without its time column)."""
        self.dissipated_J = float(row[HYDRO_STATS.index("dissipated_J") - 1])  # same position at any suffix


def _stage_rate(pr, U, dU):
    """dU/dt of the full right-hand side (transport operator + sink source), for py-pde's steppers."""
    nw = pr.nd + 3
    W = np.zeros((nw,) + U.shape[1:])
    C = np.zeros((hk.NCOEF,) + U.shape[1:])
    nv = U.shape[0]
    hk.stage(U, W, C, dU, pr.nd, pr.ncomp, pr.rot, pr.n_dof, pr.rho, pr.h, pr.g, pr.n, pr.periodic,
              hk.BOTH, pr.transport_args, pr.wall_args, np.empty(nw), np.empty(nw), np.empty(nv),
              np.empty(nv), np.empty(nv))
    hk.add_sink_rates(U, dU, pr.nd, pr.ncomp, pr.rot, pr.rho, pr.sink, pr.g, pr.n)


def status_message(pr, status, cell, t, data=None, steps=None):
    """The one-line reason a hydrodynamic step loop stopped (hydro_kernels' status codes) at
    ``cell`` and time ``t`` [s]; ``data`` (the state there) adds the cell's phi and Theta_T,
    ``steps`` the steps of the stopped call (MAX_STEPS)."""
    idx = tuple(int(c) for c in cell[:pr.nd])
    x = tuple(float(pr.grid.cell_coords[idx][a]) for a in range(pr.nd)) if all(c >= 0 for c in idx) else ()
    where = f"cell {idx} at x = {tuple(round(v, 6) for v in x)} m" if x else "a cell"
    if status == hk.PACKING:
        return (f"phi reached random close packing ({pr.packing:g}) in {where} at t = {t:.6g} s: the "
                "hydrodynamic state has left the fluid range of the closures (g0 diverges there)")
    if status == hk.BAD_STATE:
        return (f"the hydrodynamic step produced a non-positive density or temperature in {where} at "
                f"t = {t:.6g} s, and shorter steps did not help")
    if status == hk.COLLAPSE:
        local = ""
        if data is not None and x:
            phi, _, th, _ = pr.primitive(np.asarray(data, float))
            local = (f" (phi = {phi[idx]:.3g}, Theta_T = {th[idx]:.3g} m^2/s^2 against a mean of "
                     f"{float(np.mean(th)):.3g})")
        cells = "x".join(str(c) for c in pr.grid.shape)
        return (f"the hydrodynamic step collapsed at t = {t:.6g} s: even a step {hk.MIN_SHRINK:.0e} of its "
                f"acoustic, diffusive and accuracy limits drives the temperature or density of {where}{local} "
                f"out of the positive range (an unresolved compression or cooling of the flow at {cells} "
                "cells): use more cells or gentler initial velocities")
    if status == hk.MAX_STEPS:
        return (f"the hydrodynamic solver stopped after its max_steps = {steps} steps at t = {t:.6g} s "
                "(raise max_steps, or fewer steps are needed: fewer cells or a shorter t_end)")
    return f"the hydrodynamic solver stopped (status {status}) at t = {t:.6g} s"
