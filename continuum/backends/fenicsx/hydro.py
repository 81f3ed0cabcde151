"""The hydrodynamic level on a FEniCSx (DOLFINx 0.11) Domain: FenicsxHydro, cell-centred finite volumes.

docs/design.md section 4, level 3, every model, SI units (continuum.equations.hydro states the
equations): mass, momentum, energy and, for Model II, the spin energy, on the simplices of a
DOLFINx mesh (the gmsh disk and cylinder, or DOLFINx's box mesh of a box scene), with the transport
and sink closures evaluated per cell by the compiled kernels of continuum.discretisation.mesh_kernels
(the numerics) and hydro_kernels (the per-cell sink and state check, shared with the Cartesian
solver "hydro"). Why finite volumes and not discontinuous Galerkin: the state is conserved cell by
cell by construction, a face value between its neighbours' values keeps the density and the
temperature positive at the faces (Barth-Jespersen), the closures are called on cell values as on
the py-pde grids (no second copy of the physics in UFL), and the step, its splitting and its
rejection are those of the Cartesian solver, so both levels answer the same questions the same way.

One step (Strang splitting, as continuum.discretisation.hydro_kernels.advance_from):
    sink(dt/2) -> SSP-RK2 (Heun) of the transport operator L -> sink(dt/2)
with dt = min(cfl / max acoustic rate, cfl_diff / (max diffusive rate + max acoustic rate),
accuracy / max local cooling rate) (mesh_kernels' rates; hydro_kernels.step_length), or a fixed ``dt``; where the acoustic and accuracy limit exceeds
STS_SWITCH explicit diffusive limits (``diffusion="auto"``, the default; "sts" always, "explicit"
never) the diffusive fluxes are split off and super-time-stepped by RKL2
(continuum.discretisation.rkl2, at most ``sts_max`` stages per half step):
    sink(dt/2) -> D(dt/2) -> SSP-RK2 of the hyperbolic fluxes (dt) -> D(dt/2) -> sink(dt/2),
so that the step is set by the acoustic CFL (second order either way); a step whose result has m <= 0, Theta_T <= 0 or
Theta_R < 0 anywhere is rejected and retried with half the step (never clipped); phi reaching
packing stops the run. Walls are the py-pde side's (closures.walls): the normal velocity mirrored,
the tangential one with the wall's sign (specular or no-slip), Theta_T by the wall's own ghost
form (adiabatic, thermal, Johnson-Jackson), on curved boundaries through each face's own normal.

Under MPI each rank advances its owned cells; the ghost cells (one layer across facets,
GhostMode.shared_facet) receive the state and the limited gradients by DOLFINx's vector scatter
before each use, and the step's rates, checks and statistics are reduced over the ranks, so a run
on several ranks takes the steps of the serial run. Importing this module does not import DOLFINx.
"""

from __future__ import annotations

import math

import numpy as np

from closures.transport import transport_for_model
from closures.errors import ComputationError
from continuum.backends.fenicsx.geometry import fv_geometry
from continuum.backends.fenicsx.runtime import import_dolfinx
from continuum.discretisation import hydro_kernels as hk
from continuum.discretisation import mesh_kernels as mk
from continuum.discretisation.rkl2 import MAX_STAGES, rkl2_coefficients, stages_for
from continuum.homogeneous import rotational_temperature

#: the solver's defaults: the Cartesian solver's (continuum.steppers.hydro.HydroSolver)
CFL, CFL_DIFF, ACCURACY = 0.4, 0.8, 0.05
#: rejected steps allowed beyond 60 + the accepted ones before the run stops (as advance_from)
MAX_REJECTED = 60
#: the diffusion options: explicit in the SSP-RK2 stages, super-time-stepped (RKL2) in an operator
#: split around them, or the split where a step's acoustic limit exceeds STS_SWITCH explicit
#: diffusive limits (the Cartesian solver's rule and value, continuum.steppers.hydro.HydroSolver)
DIFFUSION = ("auto", "explicit", "sts")
STS_SWITCH = 6.0
#: the per-frame statistics columns (continuum.equations.hydro.HYDRO_STATS without the structure
#: factor, which needs a Cartesian grid)
STATS = ["t_s", "theta_t_mean_m2_s2", "theta_t_min_m2_s2", "theta_t_max_m2_s2", "theta_r_mean_m2_s2",
         "energy_J", "kinetic_energy_J", "dissipated_J", "mass_kg", "phi_mean", "phi_variance", "mach_max"]


class FenicsxHydroFailure(ComputationError):
    """The hydrodynamic step could not continue (a state out of the fluid range, packing)."""


def _at(spec, coords, name, shape=()):
    """A number, an array or a function of the coordinates (one array per axis) at ``coords``."""
    n = coords.shape[0]
    arr = np.asarray(spec(*coords.T), float) if callable(spec) else np.asarray(spec, float)
    if arr.ndim == 1 and shape and arr.size == shape[0]:  # a constant vector
        arr = arr[:, None]
    arr = np.broadcast_to(arr, shape + (n,)).astype(float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: the field has non-finite values")
    return np.ascontiguousarray(arr)


class FenicsxHydro:
    """The hydrodynamic level of ``model`` on a Domain (simplices; module docstring).

    ``phi``, ``theta_t0`` [m^2/s^2], ``theta_r0`` (Model II; None: Model I's equilibrium),
    ``velocity0`` [m/s] (a number, a vector or a function of the coordinates giving one array per
    component): numbers or functions of the coordinates, evaluated at the cell centroids.
    ``transport``: a closures.transport set (default transport_for_model(model, conductivity)).
    ``cfl``, ``cfl_diff``, ``accuracy`` in (0, 1]; ``dt`` [s]: fixed steps of at most dt (None:
    adaptive); ``viscous``: the viscous stress and heat flux on (default) or off (Euler);
    ``diffusion``: "auto" (default), "explicit" or "sts", ``sts_max``: RKL2's most stages per half
    step (the module docstring).
    """

    def __init__(self, model, domain, phi, theta_t0, *, theta_r0=None, velocity0=0.0, conductivity=None,
                 transport=None, cfl=CFL, cfl_diff=CFL_DIFF, accuracy=ACCURACY, dt=None, viscous=True,
                 diffusion="auto", sts_max=MAX_STAGES):
        import_dolfinx()
        if diffusion not in DIFFUSION:
            raise ValueError(f"diffusion must be one of {', '.join(map(repr, DIFFUSION))}, got {diffusion!r}")
        if not (isinstance(sts_max, (int, np.integer)) and 2 <= sts_max <= 10 ** 4):
            raise ValueError(f"sts_max (RKL2 stages per half step) must be an integer in [2, 10000], got {sts_max!r}")
        for name, value in (("cfl", cfl), ("cfl_diff", cfl_diff), ("accuracy", accuracy)):
            if not (isinstance(value, (int, float)) and 0.0 < float(value) <= 1.0):
                raise ValueError(f"{name} must be in (0, 1], got {value!r}")
        if dt is not None and not (math.isfinite(float(dt)) and float(dt) > 0):
            raise ValueError(f"dt must be a positive step in s, got {dt!r}")
        self.model, self.domain, self.mesh = model, domain, domain.mesh
        self.comm = self.mesh.comm
        p = model.particles
        geo = fv_geometry(domain)
        if geo.nd > p.dim:
            raise ValueError(f"the mesh has {geo.nd} dimensions but the particles are {p.dim}-dimensional")
        self.geo, self.nd = geo, geo.nd
        self.cfl, self.cfl_diff, self.accuracy = float(cfl), float(cfl_diff), float(accuracy)
        self.dt_fixed = None if dt is None else float(dt)
        self.viscous = bool(viscous)
        self.diffusion, self.sts_max = diffusion, int(sts_max)
        #: the split's most stages (0: never) and its switch ratio
        self._sts = (0 if diffusion == "explicit" or not self.viscous else self.sts_max,
                     0.0 if diffusion == "sts" else STS_SWITCH)
        self.sts_steps = 0
        self.rho, self.n_dof, self.ncomp = float(p.density), int(p.dim), 0.5 * p.dim
        self.rotating = bool(model.carries_rotation)
        self.rot = 0.5 * p.n_rot if self.rotating else 0.0
        self.transport = transport if transport is not None else transport_for_model(model, conductivity=conductivity)
        self.packing = float(min(model.radial.packing, getattr(self.transport, "packing", np.inf)))
        self.sink = model.kernel_args()
        self.transport_args = self.transport.kernel_args()
        self.wall_args = {tag: w.hydro_args(p, model.radial, self.transport) for tag, w in domain.walls.items()}
        self.tsign = np.zeros(geo.ba.size)
        for tag, faces in geo.wall_faces.items():
            self.tsign[faces] = float(self.wall_args[tag].tsign)
        xc = geo.xc
        phi0 = np.asarray(model.check_phi(_at(phi, xc, "phi")), float)
        if np.max(phi0) >= self.packing:
            raise ValueError(f"phi must stay below {self.packing:g}, where the closures' g0 diverges; its maximum is "
                             f"{np.max(phi0):g}")
        th = _at(theta_t0, xc, "theta_t0")
        if np.any(th <= 0):
            raise ValueError(f"theta_t0 must be > 0 everywhere (m^2/s^2); minimum is {th.min():g}")
        tr = (np.asarray(model.equilibrium_theta_r(th), float) * np.ones_like(th) if theta_r0 is None
              else _at(theta_r0, xc, "theta_r0")) if self.rotating else np.zeros_like(th)
        if np.any(tr < 0):
            raise ValueError(f"theta_r0 must be >= 0 everywhere (m^2/s^2); minimum is {tr.min():g}")
        u = _at(velocity0, xc, "velocity0", (self.nd,))
        m = self.rho * phi0
        parts = [m[None], m * u, (0.5 * m * np.sum(u * u, axis=0) + self.ncomp * m * th)[None]]
        if self.rotating:
            parts.append((self.rot * m * tr)[None])
        self.U = np.ascontiguousarray(np.concatenate(parts))
        nv, nc = self.U.shape
        self.nvar = nv
        nx = self.nd + 6
        self.X, self.K = np.zeros((nx, nc)), np.zeros((4, nc))
        self.G, self.PHI = np.zeros((nx, nc, self.nd)), np.ones((nx, nc))
        self._work = (np.zeros((nx, nc, self.nd)), np.zeros((nx, nc)), np.zeros((nx, nc)))
        self.dU, self.U0, self.U1 = np.zeros((nv, nc)), np.zeros((nv, nc)), np.zeros((nv, nc))
        self.theta_g = np.zeros(geo.ba.size)
        self.slip = np.zeros(geo.ba.size)
        self._scatter = _Scatter(self.mesh, nv, nx * (self.nd + 1)) if self.comm.size > 1 else None
        self.t = 0.0
        self.steps = self.rejected = 0
        self.dissipated = 0.0
        self.dt_range = [math.inf, 0.0]
        #: called as ``on_step(t)`` [s] after every accepted step (the run loop's progress)
        self.on_step = None
        self._rates = None  # (acoustic, diffusive, relaxation) rates of the current state [1/s]
        self._shrink = 1.0
        self._exchange_state(self.U)
        status, cell = self.check_state(self.U)
        if status != hk.OK:
            raise ValueError("the initial state is outside the fluid range (m, Theta_T > 0, phi below packing)")

    # -- reductions and exchanges ----------------------------------------------------------------
    def _max(self, x):
        from mpi4py import MPI

        return self.comm.allreduce(float(x), op=MPI.MAX) if self.comm.size > 1 else float(x)

    def _sum(self, x):
        return self.comm.allreduce(float(x)) if self.comm.size > 1 else float(x)

    def _exchange_state(self, U):
        if self._scatter is not None:
            self._scatter.state(U)

    def check_state(self, U):
        """(status, owned cell) of hydro_kernels' check over all ranks (the worst status)."""
        st, cell = mk.check_cells(U, self.geo.n_owned, self.nd, self.rot, self.rho, self.packing)
        return int(self._max(st)), int(cell)

    # -- the transport operator --------------------------------------------------------------------
    def stage(self, U, viscous=None, hyperbolic=True):
        """self.dU = L(U) on the owned cells, its hyperbolic and (``viscous``, default the solver's)
        diffusive parts (U's ghosts are exchanged here); returns the (acoustic, diffusive) rates
        [1/s] of U, reduced over the ranks."""
        g = self.geo
        viscous = self.viscous if viscous is None else viscous
        self._exchange_state(U)
        amax, dmax = mk.cell_values(U, self.X, self.K, g.n_owned, self.nd, self.ncomp, self.rot, self.rho,
                                    self.transport_args, g.s_area, g.s_normal, g.s_diff)
        for tag, faces in g.wall_faces.items():
            if faces.size:
                mk.wall_images(self.X, self.nd, self.rho, g.ba, g.bdist, faces, self.theta_g, self.slip,
                               self.wall_args[tag])
        B, XMAX, XMIN = self._work
        mk.gradients(self.X, self.G, self.PHI, B, XMAX, XMIN, g.n_owned, self.nd, self.nd + 5, g.xc, g.fa, g.fb,
                     g.fx, g.ba, g.bn, g.bx, g.bdist, self.slip, self.theta_g, g.minv)
        if self._scatter is not None:
            self._scatter.gradients(self.G, self.PHI)
        mk.fluxes(self.X, self.K, self.G, self.PHI, self.dU, g.n_owned, self.nd, self.ncomp, self.rot,
                  2.0 / self.n_dof, hyperbolic, viscous, g.xc, g.vol, g.fa, g.fb, g.fn, g.farea, g.fx, g.ba, g.bn,
                  g.barea, g.bx, g.bdist, self.tsign, self.slip, self.theta_g, self.transport.has_density_heat,
                  self.rho)
        return self._max(amax), self._max(dmax) if self.viscous else 0.0

    @property
    def splits_diffusion(self) -> bool:
        """Whether a step may split the diffusion off and super-time-step it (not "explicit")."""
        return self._sts[0] > 0

    def step_rates(self):
        """(acoustic, diffusive, relaxation) rates [1/s] that set the next step (kept between calls)."""
        if self._rates is None:
            self._rates = self.rates()
        return self._rates

    #: the length of :meth:`loop_state`'s array
    LOOP_STATE = 9

    def loop_state(self):
        """The step loop's state beyond U and t, as floats: [steps, rejected steps, the step's shrink
        factor, the energy removed, the acoustic, diffusive and relaxation rates of the state (-1:
        not yet computed), the smallest and largest step so far (0: none)]; with U and t it
        determines the rest of a run (a resumed run takes the uninterrupted one's steps)."""
        rates = self._rates if self._rates is not None else (-1.0, -1.0, -1.0)
        small = self.dt_range[0] if math.isfinite(self.dt_range[0]) else 0.0
        return np.array([self.steps, self.rejected, self._shrink, self.dissipated, *rates, small, self.dt_range[1]],
                        float)

    def set_loop_state(self, U, t, v):
        """Put a state U, its time t [s] and a :meth:`loop_state` array back (ValueError if v is not one)."""
        v = np.asarray(v, float)
        if v.shape != (self.LOOP_STATE,) or np.any(v[:2] < 0) or not 0 < v[2] <= 1:
            raise ValueError(f"not a loop state of this solver: {v!r}")
        self.U[...] = U
        self.t = float(t)
        self.steps, self.rejected, self._shrink, self.dissipated = int(v[0]), int(v[1]), float(v[2]), float(v[3])
        self._rates = None if v[4] < 0 else (float(v[4]), float(v[5]), float(v[6]))
        self.dt_range = [float(v[7]) if v[7] > 0 else math.inf, float(v[8])]

    def rates(self):
        """(acoustic, diffusive, local relaxation) rates [1/s] of the current state."""
        a, d = self.stage(self.U)
        r = self._max(mk.sink_cells(self.U.copy(), 0.0, self.geo.n_owned, self.nd, self.ncomp, self.rot,
                                    self.rho, self.sink, self.geo.vol)[1])
        return a, d, r

    # -- stepping ----------------------------------------------------------------------------------
    def _sink(self, U, dt):
        removed, rate = mk.sink_cells(U, dt, self.geo.n_owned, self.nd, self.ncomp, self.rot, self.rho,
                                      self.sink, self.geo.vol)
        return removed, self._max(rate)

    def _diffuse(self, tau):
        """self.U advanced by ``tau`` [s] under the diffusive fluxes alone by RKL2, the stage count s
        the least with tau rho <= cfl_diff (s^2 + s - 2)/2, rho = 2 x the diffusive rate of U (as
        hydro_kernels.diffusion_sts). Returns (s, the diffusive rate); s > sts_max: U untouched."""
        own = self.geo.n_owned
        d = self.stage(self.U, viscous=True, hyperbolic=False)[1]
        s = int(stages_for(tau * 2.0 * d, self.cfl_diff, self.sts_max))
        if s > self.sts_max:
            return s, d
        L0 = self.dU[:, :own].copy()
        Y0 = self.U[:, :own].copy()
        Ya = self.U.copy()
        Yb = self.U.copy()
        Ya[:, :own] += (4.0 / (s * s + s - 2.0) / 3.0) * tau * L0
        # Ya holds Y_{j-1}, Yb Y_{j-2}; stage j writes Y_j over Y_{j-2} and the two swap
        for st in range(2, s + 1):
            self.stage(Ya, viscous=True, hyperbolic=False)
            mu, nu, mut, gt = rkl2_coefficients(st, s)
            Yb[:, :own] = (mu * Ya[:, :own] + nu * Yb[:, :own] + (1.0 - mu - nu) * Y0
                           + tau * (mut * self.dU[:, :own] + gt * L0))
            Ya, Yb = Yb, Ya
        self.U[:, :own] = Ya[:, :own]
        return s, d

    def _try_step(self, dt, sts):
        """One Strang-split step of dt [s] from self.U into self.U, the diffusion split off and
        super-time-stepped where ``sts``; returns (status, too_long, rates of the last stage,
        relaxation rate, energy removed) and leaves self.U changed (the caller restores U0 on a
        rejection)."""
        n_own = self.geo.n_owned
        rem1, r1 = self._sink(self.U, 0.5 * dt)
        if sts:
            s1, td = self._diffuse(0.5 * dt)
            if s1 > self.sts_max:
                return hk.OK, True, (self._rates[0], td), 0.0, 0.0
            status, _ = self.check_state(self.U)
            if status != hk.OK:
                return status, False, (0.0, 0.0), 0.0, 0.0
        explicit = self.viscous and not sts
        ta, td = self.stage(self.U, viscous=explicit)
        too_long = self.dt_fixed is None and (dt * ta > 1.5 * self.cfl or
                                              (explicit and dt * (td + ta) > 1.5 * self.cfl_diff))
        if too_long:
            return hk.OK, True, (ta, td), 0.0, 0.0
        mk.rk_update(self.U, self.U1, self.dU, dt, n_own, False)
        status, _ = self.check_state(self.U1)
        if status != hk.OK:
            return status, False, (ta, td), 0.0, 0.0
        a2, d2 = self.stage(self.U1, viscous=explicit)
        mk.rk_update(self.U, self.U1, self.dU, dt, n_own, True)
        status, _ = self.check_state(self.U)
        if status != hk.OK:
            return status, False, (a2, d2), 0.0, 0.0
        if sts:
            s2, d2 = self._diffuse(0.5 * dt)
            if s2 > self.sts_max:
                return hk.OK, True, (a2, d2), 0.0, 0.0
            status, _ = self.check_state(self.U)
            if status != hk.OK:
                return status, False, (a2, d2), 0.0, 0.0
        rem2, r2 = self._sink(self.U, 0.5 * dt)
        status, _ = self.check_state(self.U)
        return status, False, (a2, d2), max(r1, r2), rem1 + rem2

    def advance(self, t_end):
        """Advance to ``t_end`` [s], landing on it (adaptive steps, or the solver's fixed ``dt``).
        FenicsxHydroFailure when no step can be taken."""
        t_end = float(t_end)
        amax, dmax, rmax = self.step_rates()
        rejected_here = 0
        sts_max, switch = self._sts
        dt_fixed = 0.0 if self.dt_fixed is None else self.dt_fixed
        while self.t < t_end * (1.0 - 1e-14):
            # the Cartesian loop's rule (hydro_kernels.step_length): acoustic CFL, accuracy, the
            # diffusive limit (explicit or RKL2's), the rejection's shrink
            step, sts = hk.step_length(self.t, t_end, amax, dmax, rmax, self._shrink, dt_fixed, self.cfl,
                                       self.cfl_diff, self.accuracy, self.viscous, sts_max, sts_max, switch)
            self.U0[...] = self.U
            self._rates = (amax, dmax, rmax)
            status, too_long, (a2, d2), r, removed = self._try_step(step, sts)
            if status == hk.PACKING:
                raise FenicsxHydroFailure(f"phi reached random close packing ({self.packing:g}) at t = {self.t:.6g} s: "
                                          "the state has left the fluid range of the closures")
            if status != hk.OK or too_long:
                self.U[...] = self.U0
                self.rejected += 1
                rejected_here += 1
                if self.dt_fixed is not None or rejected_here > MAX_REJECTED + self.steps:
                    raise FenicsxHydroFailure(
                        f"the hydrodynamic step produced a non-positive density or temperature at t = {self.t:.6g} s "
                        f"(step {step:.3g} s), and shorter steps did not help")
                if too_long:
                    amax, dmax = a2, d2
                else:
                    self._shrink *= 0.5
                    if self._shrink < hk.MIN_SHRINK:
                        raise FenicsxHydroFailure(
                            f"the hydrodynamic step collapsed at t = {self.t:.6g} s: even a step {hk.MIN_SHRINK:.0e} of "
                            "its limits drives a cell out of the positive range (an unresolved flow): use a finer mesh")
                continue
            amax, dmax, rmax = a2, d2, r
            self.sts_steps += int(sts)
            self.dissipated += self._sum(removed)
            self.t += step
            self.steps += 1
            self.dt_range = [min(self.dt_range[0], step), max(self.dt_range[1], step)]
            self._shrink = min(1.0, 2.0 * self._shrink)
            if self.on_step is not None:
                self.on_step(self.t)
        self._rates = (amax, dmax, rmax)
        self._exchange_state(self.U)

    # -- fields and statistics ---------------------------------------------------------------------
    def primitives(self, owned=True):
        """(phi, u (nd, cells) [m/s], Theta_T, Theta_R [m^2/s^2]) of the owned (or all local) cells;
        Theta_R is Model II's evolved one or zeros."""
        n = self.geo.n_owned if owned else self.geo.n_local
        U = self.U[:, :n]
        m = U[0]
        u = U[1:1 + self.nd] / m
        th = (U[1 + self.nd] - 0.5 * m * np.sum(u * u, axis=0)) / (self.ncomp * m)
        tr = U[2 + self.nd] / (self.rot * m) if self.rotating else np.zeros_like(m)
        return m / self.rho, u, th, tr

    def statistics(self):
        """STATS after t_s: mass-weighted Theta_T (mean, min, max) and Theta_R (evolved, or Model I's
        implied one), the fluctuation energy [J, or J per metre / m^2 of the missing axes], the kinetic
        energy of the mean flow, the energy the sink removed, the mass [kg, or per metre / m^2],
        volume-weighted phi mean and variance, the largest Mach number; reduced over the ranks."""
        from mpi4py import MPI

        phi, u, th, tr = self.primitives()
        vol = self.geo.vol[:self.geo.n_owned]
        m = self.rho * phi * vol
        mass = self._sum(m.sum())
        volume = self._sum(vol.sum())
        tr = rotational_temperature(self.model, th, tr)
        e = self._sum(np.sum(np.asarray(self.model.particles.energy_density(phi, th, tr)) * vol))
        ke = self._sum(np.sum(0.5 * m * np.sum(u * u, axis=0)))
        phi_mean = self._sum(np.sum(phi * vol)) / volume
        var = self._sum(np.sum((phi - phi_mean) ** 2 * vol)) / volume
        c2 = np.asarray(self.transport.pressure.sound_speed(phi, th), float) ** 2
        mach = self._max(np.sqrt(np.max(np.sum(u * u, axis=0) / c2)))
        red_min = self.comm.allreduce(float(th.min()), op=MPI.MIN) if self.comm.size > 1 else float(th.min())
        return [self._sum(np.sum(m * th)) / mass, red_min, self._max(th.max()), self._sum(np.sum(m * tr)) / mass, e,
                ke, self.dissipated, mass, phi_mean, var, mach]


class _Scatter:
    """Ghost-cell exchange of the state (nv values per cell) and of the gradients with their
    limiter factors (ng values per cell) through DOLFINx vectors on the cell index map."""

    def __init__(self, mesh, nv, ng):
        from dolfinx import la

        cmap = mesh.topology.index_map(mesh.topology.dim)
        self._state = la.vector(cmap, nv)
        self._grad = la.vector(cmap, ng)

    def state(self, U):
        a = self._state.array.reshape(-1, U.shape[0])
        a[:] = U.T
        self._state.scatter_forward()
        U[:] = a.T

    def gradients(self, G, PHI):
        nx, nc, nd = G.shape
        a = self._grad.array.reshape(nc, nx * (nd + 1))
        a[:, : nx * nd] = G.transpose(1, 0, 2).reshape(nc, nx * nd)
        a[:, nx * nd:] = PHI.T
        self._grad.scatter_forward()
        G[:] = a[:, : nx * nd].reshape(nc, nx, nd).transpose(1, 0, 2)
        PHI[:] = a[:, nx * nd:].T
