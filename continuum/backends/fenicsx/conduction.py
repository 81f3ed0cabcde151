"""The conduction level on a FEniCSx (DOLFINx 0.11) Domain: FenicsxConduction, its forms and its steps.

docs/design.md section 4, level 2 (phi frozen, no mean flow), every model, SI units:
    (N/2) rho phi dTheta_T/dt = div(kappa grad Theta_T) + Gamma_T,   kappa = kappa_hat(phi) |Theta_T|^p,
    Gamma_T = -(N/2) rho phi b Theta_T^{3/2}
    (N_r/2) rho phi dTheta_R/dt = Gamma_R = (N_r/2) rho phi (P - D Theta_R)        (Model II, kappa_R = 0)
with p = the conductivity closure's ``theta_power`` (1/2 for every closure here), so that
kappa grad Theta = kappa_hat grad psi with the flux potential psi = Theta |Theta|^p / (p + 1)
(closures.conductivity.flux_potential for p = 1/2; here written in UFL from the closure's p), and
P, D >= 0 the spin gain and loss at frozen Theta_T (closures.kernels.spin_coefficients_on_arrays).

Weak form on Lagrange P1 or P2 with test function v, multiplied through by the heat capacity
cap = (N/2) rho phi (cap = 1/inv_cap of continuum.equations.conduction; from Particles.energy_density):
    int cap D_t(Theta) v + int kappa_hat grad psi(Theta) . grad v + int cap b Theta|Theta|^{1/2} v
      - sum_walls int kappa dTheta/dn v ds [- int cap f v - sum int g v ds] = 0
(f, g: an optional forcing dTheta_T/dt and wall heat flux, for manufactured solutions).
The sink lives at the SINK POINTS: with ``lumped=True`` (default, P1 only) the mesh's nodes, where
the mass and sink terms are integrated by the vertex rule (mass lumping, as the finite volumes of
the py-pde side); with ``lumped=False`` the points of a quadrature element of degree 2 degree + 1
(basix), where the mass is consistent and the sink, the heat capacity and phi are quadrature
functions. At these points the compiled closure kernels (closures.kernels.sink_b_on_arrays, the
kernel the py-pde and fused solvers call) give b from Theta_T there (for quadrature points,
interpolated by a dolfinx.fem.Expression) and Model II's Theta_R, which has no conduction
(kappa_R = 0), is an array over the sink points: no second copy of the physics in UFL. kappa_hat
and phi at the dofs come from the closures too (phi from the scene's function of the coordinates).

b is lagged: taken at the start of the step (BE) or at the linear extrapolation (Theta_T*,
Theta_R*) of the last two states (BDF2, limited below by half the last state), so Newton solves a
problem whose sink coefficient is frozen. The lag is O(dt) (BE) or O(dt^2) (BDF2) in the
coefficient, so each scheme keeps its order (tests/test_fenicsx_verification.py measures 1 and 2
with e(v) and Model II, where b depends on the state); it is exact for a constant X (constant e,
Model I's paper closure). Model II's Theta_R is implicit: at each sink point the BDF equation
    a0 Theta_R' + a1 Theta_R^n + a2 Theta_R^{n-1} = dt (P - D Theta_R'),   P, D at (Theta_T', Theta_R')   (S1)
is solved by the fixed-point iteration Theta_R' = (dt P - a1 Theta_R^n - a2 Theta_R^{n-1}) / (a0 + dt D)
from Theta_R*, after the Newton solve of Theta_T' (:meth:`FenicsxConduction._spin_update`):
backward Euler's iterates are positive for any dt (closures.kernels.rotational_step's form),
BDF2's result is checked like Theta_T. (P, D lagged at Theta_R* instead would add an O(dt^3) error
to Theta_R' that is not BDF2's C y^(3) and that the error estimate below does not see: on the
uniform box it made Theta_R's global error 1.6x the accuracy.)

Walls state their own condition (closures.walls): each wall's ``py_pde_condition`` becomes a
Dirichlet condition or a weak term -int kappa dTheta/dn v ds as
continuum.backends.fenicsx.domain.wall_condition reads it (its docstring lists the conditions);
periodic walls are refused.

Time stepping: backward Euler or variable-step BDF2 (default; first step backward Euler), one Newton
solve per step through PETSc SNES (newtonls, LU by MUMPS; converged at snes_rtol 1e-10 or an update
below 1e-12 of the state). Fixed steps (``dt`` without ``accuracy``) or adaptive (the default, at
DEFAULT_ACCURACY): the error a step adds to the global error, by Milne's device (the step against
the extrapolation of the last k + 1 states, times a0), per unit of relative change, held below
ERROR_PER_CHANGE x ``accuracy`` (:meth:`FenicsxConduction.error_estimate`), so that the global
relative error in time stays below ``accuracy``. A step whose Newton iteration fails, whose Theta_R
iteration does not converge, or whose result is negative or non-finite anywhere is rejected and
retried with half the step (no clipping); one over the error bound is retried with a smaller one.
Ctrl-C during a solve is not a failed step: it ends the solve at the next Newton or Krylov
iteration and comes out as KeyboardInterrupt (continuum.backends.fenicsx.interrupt).

Runs under MPI: the statistics and the error estimate reduce over the ranks, and a run on several
ranks equals the serial one (tests/test_fenicsx.py asserts it); the VTK series
(continuum.backends.fenicsx.output.VTKFrames) is written from serial runs only. Importing this
module does not import DOLFINx (continuum.backends.fenicsx.runtime imports it on first use).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from closures.kernels import sink_b_on_arrays
from closures.walls import WallCells

from closures.errors import ComputationError
from continuum.backends.fenicsx import interrupt
from continuum.backends.fenicsx.domain import Domain, wall_condition
from continuum.backends.fenicsx.output import PHI_NAME, THETA_R_NAME, THETA_T_NAME, VTKFrames
from continuum.backends.fenicsx.runtime import import_dolfinx, mpi_lor, mpi_max, mpi_min, petsc
from continuum.homogeneous import rotational_temperature

SCHEMES = ("bdf1", "bdf2")
#: Model II's implicit Theta_R update: per-point relative tolerance and most fixed-point iterations
SPIN_RTOL, SPIN_ITERATIONS = 1e-13, 60
_PREFIX = itertools.count()


class FenicsxFailure(ComputationError):
    """A step could not be taken even after halving it many times."""


# -- the problem -----------------------------------------------------------------------------------
@dataclass
class FenicsxResult:
    """Frames of a run: times [s], per-frame statistics (the py-pde side's column names), the nodal
    Theta_T of every frame (``frames``, copies of the dof arrays), Theta_R at the sink points of
    every frame for Model II (``frames_r``, else empty) and run information."""

    t: np.ndarray
    stats: dict
    frames: list
    info: dict = field(default_factory=dict)
    frames_r: list = field(default_factory=list)


#: the accuracy of the adaptive stepper when neither ``accuracy`` nor a fixed ``dt`` is given: the
#: relative error in time it holds (a uniform adiabatic box within 0.8e-4 of the homogeneous ODE,
#: tests/test_fenicsx_default_accuracy.py; docs/fenicsx.md)
DEFAULT_ACCURACY = 1e-4
#: the tightest accuracy the error control meets (the Newton solves converge to snes_rtol 1e-10; at
#: 1e-8 round_cell's first steps collapse to 1e-17 s)
MIN_ACCURACY = 1e-7
#: the share of the accuracy one step may add per unit of relative change (error_estimate, (E3)):
#: 1/2, since the error of a gas cooling by Haff's law sums to at most 2 units (r(t) t <= 2)
ERROR_PER_CHANGE = 0.5
_SAFETY, _GROW, _SHRINK = 0.9, 2.0, 0.2  # step controller; growth 2 < 1 + sqrt(2) keeps BDF2 zero-stable


class FenicsxConduction:
    """The conduction level of ``model`` on a :class:`Domain` (Lagrange P1/P2, backward Euler or
    BDF2, Newton/SNES), with Theta_R for Model II (kappa_R = 0, docs/design.md section 4).

    ``phi`` and ``theta_t0`` [m^2/s^2]: numbers or functions of the coordinates (one array per
    axis, as continuum.scene.Scene's fields); ``theta_r0`` (Model II only) [m^2/s^2]: a number, a
    function of the coordinates or ``"equilibrium"`` (Gamma_R = 0 at theta_t0, as
    continuum.homogeneous.cool). ``conductivity``: None (the model's default), a registry name or a
    closure (continuum.equations.conduction.as_conductivity). ``scheme``: "bdf2" (default, variable-step
    BDF2) or "bdf1" (backward Euler). ``degree``: 1 or 2 (Lagrange). ``lumped``:
    vertex-rule mass and sink terms (P1 only); else consistent mass and the sink at the points of
    a degree-``quadrature_degree`` rule (default 2 degree + 1), see the module docstring.
    ``accuracy``: the global relative error in time the adaptive stepper holds (error per unit of
    relative change, :meth:`error_estimate`; default :data:`DEFAULT_ACCURACY` where no fixed ``dt`` is
    given to :meth:`run` or :meth:`advance`).
    ``forcing(x, t)``: an added dTheta_T/dt [m^2/s^3] as a UFL expression of the coordinates x
    (ufl.SpatialCoordinate) and the time t (a UFL constant [s]), e.g. a manufactured solution's
    source; ``wall_flux``: {tag: f(x, t)} an added heat flux INTO the gas through that wall [W/m^2
    in 3D, W/m in 2D]. ``petsc_options`` are added to the SNES defaults.
    """

    def __init__(self, model, domain: Domain, phi, theta_t0, *, conductivity=None, scheme="bdf2",
                 lumped=True, petsc_options=None, theta_r0="equilibrium", degree=1, quadrature_degree=None,
                 accuracy=None, forcing=None, wall_flux=None):
        dolfinx = import_dolfinx()  # noqa: F841
        import ufl
        from dolfinx import fem
        from dolfinx.fem.petsc import NonlinearProblem

        from continuum.equations.conduction import as_conductivity

        if scheme not in SCHEMES:
            raise ValueError(f"scheme must be one of {', '.join(SCHEMES)}, got {scheme!r}")
        if degree not in (1, 2):
            raise ValueError(f"degree must be 1 or 2 (Lagrange), got {degree!r}")
        if lumped and degree != 1:
            raise ValueError("lumped=True needs degree=1 (the vertex rule of P2 is singular); use lumped=False")
        qdeg = 2 * degree + 1 if quadrature_degree is None else int(quadrature_degree)
        if not lumped and not 1 <= qdeg <= 20:
            raise ValueError(f"quadrature_degree must be in 1..20, got {quadrature_degree!r}")
        self.accuracy = None if accuracy is None else check_accuracy(accuracy)
        #: called as ``on_step(t)`` [s] after every accepted adaptive step (the run loop's progress)
        self.on_step = None
        p = model.particles
        mesh = domain.mesh
        tdim = mesh.topology.dim
        if tdim != p.dim and tdim != 1:
            raise ValueError(f"mesh dimension {tdim} does not match particles.dim = {p.dim} (a 1D mesh is "
                             "allowed for either)")
        self.model, self.domain, self.mesh, self.scheme = model, domain, mesh, scheme
        self.degree, self.lumped, self.rotating = degree, bool(lumped), bool(model.carries_rotation)
        self.conductivity = as_conductivity(conductivity, model)
        if self.conductivity.theta_power != 0.5:
            raise NotImplementedError("the sink and wall terms assume kappa proportional to sqrt(Theta)")
        self.comm = mesh.comm
        V = fem.functionspace(mesh, ("Lagrange", degree))
        self.V = V
        coords = V.tabulate_dof_coordinates()[:, :tdim]
        self._coords = coords
        # the sink points: the P1 nodes (lumped) or the points of a quadrature element
        self.S = V if self.lumped else fem.functionspace(
            mesh, _basix_ufl().quadrature_element(mesh.basix_cell(), value_shape=(), degree=qdeg))
        self._probe = None if self.lumped else fem.Function(V)
        self._to_points = None if self.lumped else fem.Expression(self._probe, self.S.element.interpolation_points)
        pcoords = coords if self.lumped else self._point_coordinates(tdim)

        phi_n = np.asarray(model.check_phi(_field_values(phi, coords, "phi")), float)
        th0 = _field_values(theta_t0, coords, "theta_t0")
        if np.any(th0 <= 0):
            raise ValueError(f"theta_t0 must be > 0 everywhere (m^2/s^2); minimum is {th0.min():g}")
        kh_n = np.asarray(self.conductivity.kappa_hat(phi_n), float)
        self.phi_nodes = phi_n
        phi_s = phi_n if self.lumped else np.asarray(model.check_phi(_field_values(phi, pcoords, "phi")), float)
        self.phi_points = phi_s
        self.coef_nodes = np.ascontiguousarray(np.asarray(model.collision_coefficient(phi_s), float))
        self.sink_args = model.kernel_args()

        def function(space, values, name):
            f = fem.Function(space, name=name)
            f.x.array[:] = values
            return f

        self.phi = function(V, phi_n, PHI_NAME)
        self.kappa_hat = function(V, kh_n, "kappa_hat")
        # heat capacities (N/2) rho phi and (N_r/2) rho phi [J/(m^3 K-equivalent)] from the particles
        self.cap = function(self.S, np.asarray(p.energy_density(phi_s, 1.0, 0.0), float), "cap")
        self._cap_r = np.asarray(p.energy_density(phi_s, 0.0, 1.0), float)
        self.b = fem.Function(self.S, name="b")
        self.u = function(V, th0, THETA_T_NAME)
        self.u_n = function(V, th0, "Theta_T_n")
        self.u_nm1 = function(V, th0, "Theta_T_nm1")
        self.dt = fem.Constant(mesh, 1.0)
        self.t_new = fem.Constant(mesh, 0.0)  # the time the implicit step lands on [s] (forcing)
        # BDF weights: D_t u = (a0 u + a1 u_n + a2 u_nm1) / dt (BE: 1, -1, 0)
        self.a = [fem.Constant(mesh, c) for c in (1.0, -1.0, 0.0)]

        u, v = self.u, ufl.TestFunction(V)
        power = self.conductivity.theta_power
        root = ufl.sqrt(abs(u))  # |Theta|^p, p = 1/2 (odd extension: finite for a negative trial value)
        psi = u * root / (1.0 + power)
        # conduction and wall terms by a fixed rule: degree 2 for P1 (its integrand kappa_hat |Theta|^{1/2}
        # grad Theta . grad v is about quadratic), 2 degree + 1 otherwise. UFL's estimate for the
        # Jacobian of sqrt(|Theta|) was degree 12 (33 points per triangle), 3-4x the cost of a step.
        kdeg = 2 if self.lumped else qdeg
        dx = ufl.Measure("dx", domain=mesh, metadata={"quadrature_degree": kdeg})
        if self.lumped:
            dxm = ufl.Measure("dx", domain=mesh, metadata={"quadrature_rule": "vertex", "quadrature_degree": 1})
        else:
            dxm = dx
        self._dxm = dxm
        ds = ufl.Measure("ds", domain=mesh, subdomain_data=domain.facet_tags, metadata={"quadrature_degree": kdeg})
        rate = (self.a[0] * u + self.a[1] * self.u_n + self.a[2] * self.u_nm1) / self.dt
        F = (self.cap * rate * v * dxm + self.kappa_hat * ufl.inner(ufl.grad(psi), ufl.grad(v)) * dx
             + self.cap * self.b * u * root * v * dxm)
        x = ufl.SpatialCoordinate(mesh)
        if forcing is not None:
            F = F - self.cap * forcing(x, self.t_new) * v * dxm
        for tag, flux in (wall_flux or {}).items():
            if tag not in domain.walls:
                raise ValueError(f"wall_flux: tag {tag!r} is not a wall of the domain (tags {sorted(domain.walls)})")
            F = F - flux(x, self.t_new) * v * ds(tag)
        self.bcs = []
        self._wall_functions = []
        fdim = tdim - 1
        mesh.topology.create_connectivity(fdim, tdim)
        for tag, wall in domain.walls.items():
            facets = domain.facet_tags.find(tag)
            dofs = fem.locate_dofs_topological(V, fdim, facets)
            # a rank without nodes on this wall states its condition at one of its nodes (used nowhere),
            # so that every rank builds the same form
            at = dofs if dofs.size else np.arange(min(1, phi_n.size), dtype=np.int32)
            cond = wall.py_pde_condition(WallCells(p, model.radial, phi_n[at], kh_n[at], math.nan))
            kind, args = wall_condition(cond, wall)
            kappa = self.kappa_hat * root
            if kind == "dirichlet":
                self.bcs.append(fem.dirichletbc(fem.Constant(mesh, float(args[0])), dofs, V))
            elif kind == "flux":
                g_value, c_value = args  # dTheta/dn = g - c Theta
                g = self._boundary_function(g_value, dofs, f"g_{tag}")
                c = self._boundary_function(c_value, dofs, f"c_{tag}")
                if g is None and c is None:
                    continue  # adiabatic: the natural condition
                dn = (g if g is not None else 0.0) - (c * u if c is not None else 0.0)
                F = F - kappa * dn * v * ds(tag)
        self.F = F
        opts = {"snes_type": "newtonls", "snes_linesearch_type": "none", "snes_rtol": 1e-10, "snes_atol": 1e-30,
                "snes_stol": 1e-12, "snes_max_it": 25, "ksp_type": "preonly", "pc_type": "lu",
                "pc_factor_mat_solver_type": "mumps"}
        opts.update(petsc_options or {})
        if opts.get("pc_type") not in ("lu", "cholesky"):
            opts.pop("pc_factor_mat_solver_type", None)  # else PETSc warns of an unused option
        self.problem = NonlinearProblem(F, self.u, bcs=self.bcs, petsc_options_prefix=f"gc_fenicsx_{next(_PREFIX)}_",
                                        petsc_options=opts)
        # Ctrl-C inside a solve ends it cleanly at the next Newton or Krylov iteration (interrupt:
        # SIGINT is deferred around the solve and raised after it as KeyboardInterrupt)
        self.problem.solver.setMonitor(interrupt.stop_snes)
        self.problem.solver.getKSP().setMonitor(interrupt.stop_ksp)
        self._weights = self._point_weights()
        # Theta_T at the sink points (history of accepted states) and Model II's Theta_R there
        tp = self._at_points(self.u)
        self.theta_r_function = fem.Function(self.S, name=THETA_R_NAME)
        if self.rotating:
            r0 = self._initial_theta_r(theta_r0, tp, pcoords)
            self.theta_r_function.x.array[:] = r0
            self._r = [r0.copy(), r0.copy()]
        self._hist = [(0.0, th0.copy(), self._r[0].copy() if self.rotating else None)]
        self.t = 0.0
        self._dt_prev = None
        self._h = None
        self.newton_iterations = 0
        self.steps = 0
        self.rejected = 0
        self.rejected_error = 0
        self.dt_range = [math.inf, 0.0]  # smallest and largest accepted step [s]

    # -- helpers ---------------------------------------------------------------------------------
    def _initial_theta_r(self, theta_r0, tp, pcoords):
        if isinstance(theta_r0, str):
            if theta_r0 != "equilibrium":
                raise ValueError(f"theta_r0 must be a temperature (m^2/s^2), a function of the coordinates or "
                                 f"'equilibrium', got {theta_r0!r}")
            return np.asarray(self.model.equilibrium_theta_r(tp), float) * np.ones_like(tp)
        r0 = _field_values(theta_r0, pcoords, "theta_r0")
        if np.any(r0 < 0):
            raise ValueError(f"theta_r0 must be >= 0 everywhere (m^2/s^2); minimum is {r0.min():g}")
        return r0

    def _point_coordinates(self, tdim):
        """Physical coordinates of the quadrature points (one row per dof of the sink space)."""
        import ufl
        from dolfinx import fem

        mesh = self.mesh
        cmap = mesh.topology.index_map(tdim)
        cells = np.arange(cmap.size_local + cmap.num_ghosts, dtype=np.int32)
        xq = fem.Expression(ufl.SpatialCoordinate(mesh), self.S.element.interpolation_points).eval(mesh, cells)
        dofs = self.S.dofmap.list[cells]
        out = np.empty((self.S.dofmap.index_map.size_local + self.S.dofmap.index_map.num_ghosts, xq.shape[-1]))
        out[dofs.ravel()] = xq.reshape(-1, xq.shape[-1])
        return out[:, :tdim]

    def _at_points(self, f):
        """The values of the P1/P2 function ``f`` at the sink points (a new array)."""
        if self.lumped:
            return f.x.array.copy()
        self._probe.x.array[:] = f.x.array
        g = self.b.copy()
        g.interpolate(self._to_points)
        g.x.scatter_forward()  # the points of ghost cells too (unused by the assembly, but checked)
        return g.x.array.copy()

    def _boundary_function(self, value, dofs, name):
        """A P1 function equal to ``value`` (number or array over ``dofs``) on ``dofs``, or None for 0."""
        from dolfinx import fem

        val = np.asarray(value, float)
        val = np.broadcast_to(val if val.ndim == 0 or dofs.size else val.flat[0], dofs.shape)
        if not self.comm.allreduce(bool(np.any(val)), op=mpi_lor()):
            return None
        f = fem.Function(self.V, name=name)
        f.x.array[dofs] = val
        self._wall_functions.append(f)
        return f

    def _point_weights(self):
        """The weight of each sink point, owned points: int v_i dx by the mass rule (the lumped mass
        of each node, or the quadrature weight times |det J|) [m^N]."""
        import ufl
        from dolfinx import fem
        from dolfinx.fem.petsc import assemble_vector

        v = ufl.TestFunction(self.S)
        vec = assemble_vector(fem.form(v * self._dxm))
        vec.ghostUpdate(addv=petsc().InsertMode.ADD, mode=petsc().ScatterMode.REVERSE)
        w = vec.array.copy()
        vec.destroy()
        return w

    def _owned(self, arr):
        return arr[: self.V.dofmap.index_map.size_local]

    def _owned_points(self, arr):
        return arr[: self.S.dofmap.index_map.size_local]

    @property
    def theta(self):
        """The nodal Theta_T [m^2/s^2] (a view of the dof array)."""
        return self.u.x.array

    @property
    def theta_r(self):
        """Theta_R [m^2/s^2] at the sink points (the P1 nodes when lumped): the evolved one (Model II,
        a view) or the one the model implies (Model I: q lam Theta_T; zero without rotation)."""
        if self.rotating:
            return self.theta_r_function.x.array
        return np.asarray(rotational_temperature(self.model, self.theta_points), float)

    @property
    def theta_points(self):
        """Theta_T [m^2/s^2] at the sink points (a new array, from the current dofs)."""
        return self._at_points(self.u)

    def set_state(self, theta_t, theta_r=None, t=None):
        """Replace the state (e.g. from a checkpoint): ``theta_t`` at the dofs [m^2/s^2] (> 0),
        ``theta_r`` at the sink points (Model II, >= 0) and the time ``t`` [s]. The scheme restarts
        (BDF2 with a backward Euler step, the adaptive step from its start value)."""
        th = np.asarray(theta_t, float)
        if th.shape != self.u.x.array.shape or not np.all(np.isfinite(th)) or np.any(th <= 0):
            raise ValueError(f"theta_t must be {self.u.x.array.shape[0]} finite values > 0 (m^2/s^2, the dofs)")
        for f in (self.u, self.u_n, self.u_nm1):
            f.x.array[:] = th
        tp = self._at_points(self.u)
        if self.rotating:
            r = np.asarray(theta_r, float) if theta_r is not None else None
            if r is None or r.shape != tp.shape or not np.all(np.isfinite(r)) or np.any(r < 0):
                raise ValueError(f"theta_r must be {tp.shape[0]} finite values >= 0 (m^2/s^2, the sink points)")
            self._r = [r.copy(), r.copy()]
            self.theta_r_function.x.array[:] = r
        if t is not None:
            self.t = float(t)
        self._hist = [(self.t, th.copy(), self._r[0].copy() if self.rotating else None)]
        self._dt_prev = None
        self._h = None

    # -- stepping --------------------------------------------------------------------------------
    def _solve(self, dt):
        """The candidate state after a step dt [s] from the last accepted one: (ok, Theta_T at the
        dofs, Theta_T and Theta_R at the sink points). Nothing is committed.

        Theta_T: one Newton solve of the BDF form with b from the compiled kernel at the start
        state (BE) or at the linear extrapolation (BDF2, limited below by half the last state).
        Theta_R (Model II): the same BDF formula for (N_r/2) rho phi dTheta_R/dt = Gamma_R written
        as dTheta_R/dt = P - D Theta_R (closures.kernels.spin_coefficients_on_arrays, P, D >= 0),
        implicit, (S1) of the module: :meth:`_spin_update`. For BE (a = 1, -1, 0) it is positive for
        any dt; BDF2's a2 > 0 can make it negative, and then the step is rejected like a negative
        Theta_T."""
        self._sync()
        bdf2 = self.scheme == "bdf2" and self._dt_prev is not None
        tp_n, tp_nm1 = self._at_points(self.u_n), self._at_points(self.u_nm1)
        if bdf2:
            w = dt / self._dt_prev
            a = ((1 + 2 * w) / (1 + w), -(1 + w), w * w / (1 + w))
            th_star = np.maximum(tp_n + w * (tp_n - tp_nm1), 0.5 * tp_n)
            r_star = (np.maximum(self._r[0] + w * (self._r[0] - self._r[1]), 0.5 * self._r[0])
                      if self.rotating else np.zeros_like(tp_n))
        else:
            a = (1.0, -1.0, 0.0)
            th_star = tp_n
            r_star = self._r[0] if self.rotating else np.zeros_like(tp_n)
        th_star = np.ascontiguousarray(np.abs(th_star))
        r_star = np.ascontiguousarray(r_star)
        out = np.empty_like(th_star)
        sink_b_on_arrays(th_star, r_star, self.coef_nodes, self.sink_args, out)
        self.b.x.array[:] = out
        for c, value in zip(self.a, a):
            c.value = value
        self.dt.value = dt
        self.t_new.value = self.t + dt
        snes = self.problem.solver
        while True:
            # Ctrl-C: recorded during the solve, which the monitors then end, and raised as
            # KeyboardInterrupt when the block ends (continuum.backends.fenicsx.interrupt), never a
            # failed step; the block also puts u back, so the solver's state is the last accepted one
            with interrupt.deferred_sigint() as deferral:
                self.u.x.array[:] = self.u_n.x.array
                try:
                    self.problem.solve()
                    ok = snes.getConvergedReason() > 0
                except petsc().Error as err:  # e.g. MUMPS on a Jacobian with a NaN (a trial Theta at 0): a failed step
                    interrupt.reraise_interrupt(err)  # unless a KeyboardInterrupt in a callback caused it
                    ok = False
                th = self.u.x.array.copy()
                self._last_iterations = snes.getIterationNumber()
                self.u.x.array[:] = self.u_n.x.array
            if not deferral.stopped:
                break
            # stopped for a SIGINT whose handler did not raise (or another rank's): solve again
        ok = ok and bool(np.all(np.isfinite(th))) and bool(np.all(th > 0))
        tp = r = None
        if ok:
            self.u.x.array[:] = th
            tp = self._at_points(self.u)
            self.u.x.array[:] = self.u_n.x.array
            if self.rotating:
                r = self._spin_update(dt, a, tp, r_star)
                ok = r is not None and bool(np.all(np.isfinite(r))) and bool(np.all(r >= 0))
        ok = bool(self.comm.allreduce(ok, op=mpi_min()))
        return ok, th, tp, r

    def _spin_update(self, dt, a, tp, r_star):
        """Model II's Theta_R at the sink points after the step (a: the BDF weights, tp: Theta_T' at
        the sink points, r_star: the start value Theta_R*): the implicit BDF equation (S1) of the
        module, solved point by point by the fixed-point iteration
            Theta_R <- (dt P - a1 Theta_R^n - a2 Theta_R^{n-1}) / (a0 + dt D),   P, D at (Theta_T', max(Theta_R, 0)),
        each point until its update is below SPIN_RTOL of its value (a point's iterates depend on
        that point alone: the same on every rank). None if a point has not converged in
        SPIN_ITERATIONS (the step is then refused like a failed Newton solve)."""
        from closures.kernels import spin_coefficients_on_arrays

        tt = np.ascontiguousarray(np.abs(tp))
        rhs = -a[1] * self._r[0] - a[2] * self._r[1]
        r = np.array(r_star, float, copy=True)
        active = np.arange(r.size)
        for _ in range(SPIN_ITERATIONS):
            if not active.size:
                return r
            pg, dg = np.empty(active.size), np.empty(active.size)
            spin_coefficients_on_arrays(tt[active], np.maximum(r[active], 0.0), self.coef_nodes[active],
                                        self.sink_args, pg, dg)
            new = (dt * pg + rhs[active]) / (a[0] + dt * dg)
            done = np.abs(new - r[active]) <= SPIN_RTOL * np.abs(new)
            r[active] = new
            active = active[~done & np.isfinite(new)]
        return r if not active.size else None

    def _commit(self, dt, th, tp, r):
        self.newton_iterations += self._last_iterations
        self.steps += 1
        self.u_nm1.x.array[:] = self.u_n.x.array
        self.u_n.x.array[:] = th
        self.u.x.array[:] = th
        if self.rotating:
            self._r = [r, self._r[0]]
            self.theta_r_function.x.array[:] = r
        self._dt_prev = dt
        self.dt_range = [min(self.dt_range[0], dt), max(self.dt_range[1], dt)]
        self.t += dt
        self._hist = [(self.t, th.copy(), None if r is None else r.copy())] + self._hist[:2]

    def _sync(self):
        """Follow a state written from outside (u_n, u_nm1, theta_r, t and _dt_prev): Theta_T's
        history is read from u_n and u_nm1 at every step; Theta_R's previous value and the error
        estimate's history restart when the arrays are not the ones this solver left (BDF2's
        Theta_R extrapolation is then constant for one step; the estimate's history is the states
        at t and, with _dt_prev, t - _dt_prev, and BDF2's estimate waits one step for a third).
        continuum.backends.fenicsx.bridge puts a checkpoint's whole history back instead, so that a
        resumed run takes the uninterrupted run's steps."""
        if self.rotating and not np.array_equal(self._r[0], self.theta_r_function.x.array):
            r = self.theta_r_function.x.array.copy()
            self._r = [r, r.copy()]
        h = self._hist[0]
        if h[0] != self.t or not np.array_equal(h[1], self.u_n.x.array):
            self._hist = [(self.t, self.u_n.x.array.copy(), self._r[0].copy() if self.rotating else None)]
            if self._dt_prev is not None:
                self._hist.append((self.t - self._dt_prev, self.u_nm1.x.array.copy(),
                                   self._r[1].copy() if self.rotating else None))

    def step(self, dt):
        """One step of length dt [s]; returns False (state unchanged) if Newton failed or the new
        state is negative or non-finite somewhere (P2 with a steep profile can undershoot below zero
        at any dt: its consistent mass is not an M-matrix; lumped P1 is the positive default)."""
        ok, th, tp, r = self._solve(dt)
        if not ok:
            self.rejected += 1
            return False
        self._commit(dt, th, tp, r)
        return True

    def error_estimate(self, dt, th, r):
        """The error a candidate step (``th`` at the dofs, ``r`` Theta_R at the sink points) adds to
        the global error, by Milne's device, per unit of relative change, scaled by the accuracy; or
        None without enough history.

        The scheme of order k (BE: 1, BDF2: 2) and the extrapolation p of degree k through the last
        k + 1 accepted states both err by a multiple of the (k+1)-th derivative y^(k+1):
            y_scheme - y = C_s y^(k+1),   C_s = -dt r / a0, r = sum_i a_i s(t_i)/dt for s = (t - t')^(k+1)/(k+1)!
            p - y        = C_p y^(k+1),   C_p = -prod_j (t' - t_j) / (k+1)!                       (E1)
        (t' = t + dt; constant steps: BE C_s = dt^2/2, C_p = -dt^2; BDF2 C_s = 2 dt^3/9, C_p = -dt^3).
        Theta_R is implicit ((S1) of the module), so its one-step error is C_s y^(k+1); Theta_T's
        also carries the lag of b, an error of the same order but not of this form (BDF2, uniform box
        with e(v): the true one-step error is 0.8-1.3 times the estimate, Theta_R's 0.5-1.0). What a
        step adds to the global error is a0 times its one-step error: a constant defect d per step,
        sum_i a_i e_i = d, makes the global error e grow by d per step (sum_i a_i = 0,
        sum_i a_i t_i = dt), while the one-step error is d/a0; so
            est = a0 C_s/(C_s - C_p) (y_scheme - p)                                               (E2)
        (BDF2, constant steps: a0 = 3/2, est = (3/11) (y_scheme - p); BE: a0 = 1). It is measured
        relative to Theta (|y'| + atol, atol = 1e-9 max Theta_T) and per unit of change: against
        u = max(dt r_c, max |y' - y|/|y'|), the relative change the step makes, at least dt times the
        fastest local cooling rate r_c = b sqrt(Theta_T) at the start (which a state near a steady
        one still has). Returned:
            err = max_points |est| / |y'| / (ERROR_PER_CHANGE accuracy u),                        (E3)
        the max over the dofs (Theta_T) and the sink points (Model II's Theta_R). A step is accepted
        when err <= 1: it adds a relative error of at most ERROR_PER_CHANGE x accuracy per unit of
        relative change. The slowest error mode of a cooling gas is the shift along its own
        trajectory, whose relative size decays like the relative cooling rate r(t) = |dln Theta/dt|;
        the error at t is then at most ERROR_PER_CHANGE accuracy r(t) t, and r(t) t <= 2 under Haff's
        law (Theta ~ t^-2; less where e(v) slows the cooling): the global relative error stays below
        accuracy however long the run, proportional to it, and the number of steps grows like
        accuracy^(-1/k) (tests/test_fenicsx_default_accuracy.py)."""
        k = 2 if (self.scheme == "bdf2" and self._dt_prev is not None) else 1
        if self.scheme == "bdf2" and k == 1:
            return None  # the BE start of BDF2: no estimate of its own order (see advance)
        if len(self._hist) < k + 1:
            return None
        t1 = self.t + dt
        ts = np.array([h[0] for h in self._hist[: k + 1]])
        if k == 2:
            w = dt / self._dt_prev
            a = ((1 + 2 * w) / (1 + w), -(1 + w), w * w / (1 + w))
        else:
            a = (1.0, -1.0)
        fact = math.factorial(k + 1)
        res = sum(ai * (ti - t1) ** (k + 1) / fact for ai, ti in zip(a[1:], ts[:k])) / dt
        c_s = -dt * res / a[0]
        c_p = -np.prod(t1 - ts) / fact
        ratio = a[0] * c_s / (c_s - c_p)
        lag = [np.prod([(t1 - ts[m]) / (ts[j] - ts[m]) for m in range(k + 1) if m != j]) for j in range(k + 1)]
        th_own = self._owned(th)
        red_max = lambda x: self.comm.allreduce(float(x), op=mpi_max())  # noqa: E731
        atol = 1e-9 * red_max(np.max(th_own) if th_own.size else 0.0)

        def scaled(new, olds, own):
            """(max relative error, max relative change) of one field."""
            pred = sum(lj * o for lj, o in zip(lag, olds))
            scale = np.abs(own(new)) + atol
            if not scale.size:
                return 0.0, 0.0
            return (float(np.max(np.abs(own(ratio * (new - pred))) / scale)),
                    float(np.max(np.abs(own(new - olds[0])) / scale)))

        err, change = scaled(th, [h[1] for h in self._hist[: k + 1]], self._owned)
        if self.rotating:
            e_r, c_r = scaled(r, [h[2] for h in self._hist[: k + 1]], self._owned_points)
            err, change = max(err, e_r), max(change, c_r)
        unit = max(dt * self._cooling_rate(), red_max(change))
        return red_max(err) / (ERROR_PER_CHANGE * self.accuracy * unit) if unit > 0 else 0.0

    def _cooling_rate(self):
        """The fastest local cooling rate b sqrt(Theta_T) at the last accepted state [1/s]
        (closures.kernels.sink_b_on_arrays at the sink points), max over ranks."""
        tp = np.ascontiguousarray(np.abs(self._at_points(self.u_n)))
        rr = np.ascontiguousarray(self.theta_r_function.x.array if self.rotating else np.zeros_like(tp))
        out = np.empty_like(tp)
        sink_b_on_arrays(tp, rr, self.coef_nodes, self.sink_args, out)
        return self.comm.allreduce(float(np.max(out * np.sqrt(tp))) if out.size else 0.0, op=mpi_max())

    def _relaxation_rate(self):
        """The fastest local relaxation rate at the last accepted state [1/s] (closures.kernels
        relaxation_on_arrays: cooling b sqrt(Theta_T), Model II's spin relaxation), max over ranks."""
        from closures.kernels import relaxation_on_arrays

        tp = np.ascontiguousarray(self._at_points(self.u_n))
        rr = np.ascontiguousarray(self.theta_r_function.x.array if self.rotating else np.zeros_like(tp))
        out = np.empty_like(tp)
        relaxation_on_arrays(np.abs(tp), rr, self.coef_nodes, self.sink_args, out)
        return self.comm.allreduce(float(np.max(out)) if out.size else 0.0, op=mpi_max())

    def _initial_step(self, dt_max):
        """First step of the adaptive stepper: accuracy / r_max [s] (then the first backward Euler
        step's relative error (dt r)^2/2 is below accuracy dt r), at most dt_max."""
        rate = self._relaxation_rate()
        return min(self.accuracy / rate if rate > 0 else math.inf, dt_max)

    def advance(self, t_end, dt=None, max_halvings=30):
        """Steps up to ``t_end`` [s] (the last one lands on it).

        Fixed steps (``dt`` given and no ``accuracy``): steps of at most ``dt``; a rejected step
        (Newton failed, Theta negative or non-finite) is retried with half the step, and the step
        grows back by 2x after a success. Adaptive (``accuracy`` set, or neither given: then
        :data:`DEFAULT_ACCURACY`; ``dt`` is then the largest step): every step's error
        (:meth:`error_estimate`, err of (E3)) is held below 1; a step above it is rejected and
        retried with dt 0.9 err^(-1/k) (at least 0.2 dt), an accepted one sets the next step to
        dt 0.9 err^(-1/k) (at most 2 dt, inside variable-step BDF2's zero-stability, ratio
        < 1 + sqrt(2)); k the scheme's order, the exponent of an error per unit step ~ dt^k. Where
        the proposed step would overshoot t_end it lands on it, and where it covers more than half of
        what is left the rest is taken in two equal steps (no sliver of a last step, whose ratio to the
        next would cost steps). A failed Newton solve or a negative state halves the step (no
        clipping). The first step (BDF2: the first two) has no estimate and is accuracy / r_max
        (:meth:`_initial_step`); the proposed step is kept for the next call (and checkpointed by
        continuum.backends.fenicsx.bridge)."""
        if self.accuracy is None and dt is not None:
            return self._advance_fixed(t_end, dt, max_halvings)
        if self.accuracy is None:
            self.accuracy = DEFAULT_ACCURACY
        dt_max = math.inf if dt is None else float(dt)
        k = 2 if self.scheme == "bdf2" else 1
        h = self._h if self._h is not None else self._initial_step(dt_max)
        halvings = 0
        while self.t < t_end * (1 - 1e-12):
            left = t_end - self.t
            step = min(h, dt_max)
            if step >= left * (1 - 1e-12):
                step = left
            elif step > 0.5 * left:
                step = 0.5 * left
            ok, th, tp, r = self._solve(step)
            if not ok:
                self.rejected += 1
                halvings += 1
                if halvings > max_halvings or step < 1e-12 * t_end:
                    raise FenicsxFailure(f"no step could be taken at t = {self.t:g} s after {max_halvings} "
                                         f"halvings (last dt {step:g} s): Newton failed or Theta became negative")
                h = 0.5 * step
                continue
            err = self.error_estimate(step, th, r)
            if err is not None and err > 1.0:
                self.rejected_error += 1
                h = step * max(_SHRINK, _SAFETY * err ** (-1.0 / k))
                if h < 1e-12 * max(t_end, self.t):
                    raise FenicsxFailure(f"the error control cannot meet accuracy {self.accuracy:g} at t = {self.t:g} s: "
                                         f"the step fell to {h:.3g} s (a larger accuracy)")
                continue
            halvings = 0
            self._commit(step, th, tp, r)
            if self.on_step is not None:
                self.on_step(self.t)
            if err is not None:
                h = step * min(_GROW, _SAFETY * err ** (-1.0 / k)) if err > 0 else _GROW * step
        self._h = h
        self._land(t_end)

    def _land(self, t_end):
        """Put the clock on t_end exactly (the steps' sum differs by round-off) and the history with it."""
        self.t = float(t_end)
        self._hist[0] = (self.t,) + tuple(self._hist[0][1:])

    def _advance_fixed(self, t_end, dt, max_halvings):
        h = float(dt)
        halvings = 0
        while self.t < t_end * (1 - 1e-12):
            step = min(h, t_end - self.t)
            if self.step(step):
                h = min(float(dt), 2 * h)
                halvings = 0
                continue
            halvings += 1
            if halvings > max_halvings or step < 1e-12 * t_end:
                raise FenicsxFailure(f"no step could be taken at t = {self.t:g} s after {max_halvings} halvings "
                                     f"(last dt {step:g} s): Newton failed or Theta_T became negative")
            h = 0.5 * step
            self._dt_prev = None if self.scheme == "bdf2" else self._dt_prev  # restart BDF2 with BE
        self._land(t_end)

    def run(self, times, dt=None, out_dir=None):
        """Frames at ``times`` [s] (the first is the current state) with steps of at most ``dt`` (fixed
        steps without ``accuracy``, else the adaptive stepper, see :meth:`advance`); with
        ``out_dir`` the ParaView series field.pvd + field_*.vtu (continuum.io.vtk)."""
        times = [float(t) for t in times]
        series = VTKFrames(out_dir, self) if out_dir is not None else None
        rows, frames, frames_r = [], [], []
        for k, t in enumerate(times):
            if t > self.t:
                self.advance(t, dt)
            rows.append([self.t] + self.statistics())
            frames.append(self.theta.copy())
            if self.rotating:
                frames_r.append(self.theta_r.copy())
            if series is not None:
                series.write(k, self.t)
        cols = ["t_s", "theta_t_mean_m2_s2", "theta_t_min_m2_s2", "theta_t_max_m2_s2", "theta_r_mean_m2_s2",
                "energy_J"]
        stats = {c: np.array([r[i] for r in rows]) for i, c in enumerate(cols)}
        info = {"steps": self.steps, "rejected": self.rejected, "rejected_error": self.rejected_error,
                "newton_iterations": self.newton_iterations, "scheme": self.scheme, "degree": self.degree,
                "lumped": self.lumped, "accuracy": self.accuracy, "dofs": self.V.dofmap.index_map.size_global}
        return FenicsxResult(np.array([r[0] for r in rows]), stats, frames, info, frames_r)

    # -- statistics and evaluation ---------------------------------------------------------------
    def statistics(self):
        """Mass-weighted mean, min and max Theta_T, mean Theta_R (Model II: evolved; Model I: implied
        q lam Theta_T) [m^2/s^2] and the fluctuation energy [J, or J/m^(3-N) as continuum.equations.conduction_pde],
        integrated over the sink points with their weights (the lumped P1 nodes, or the quadrature
        points; min and max over the dofs). The same columns as continuum.equations.conduction_pde.GranularEnergyPDE."""
        from mpi4py import MPI

        p = self.model.particles
        w = self._owned_points(self._weights)
        th = self._owned_points(self.theta_points)
        phi = self._owned_points(self.phi_points)
        th_r = self._owned_points(self.theta_r)
        mass = p.density * phi * w
        red = lambda x: self.comm.allreduce(float(x))  # noqa: E731
        m = red(np.sum(mass))
        energy = red(np.sum(np.asarray(p.energy_density(phi, th, th_r)) * w))
        dofs = self._owned(self.theta)
        return [red(np.sum(mass * th)) / m, self.comm.allreduce(float(dofs.min()), op=MPI.MIN),
                self.comm.allreduce(float(dofs.max()), op=MPI.MAX), red(np.sum(mass * th_r)) / m, energy]

    def evaluate(self, points):
        """Theta_T [m^2/s^2] of the finite-element solution at ``points`` (shape (n, dim)), serial."""
        from dolfinx import geometry

        pts = np.zeros((len(points), 3))
        pts[:, : np.shape(points)[1]] = points
        tree = geometry.bb_tree(self.mesh, self.mesh.topology.dim)
        cand = geometry.compute_collisions_points(tree, pts)
        hit = geometry.compute_colliding_cells(self.mesh, cand, pts)
        cells = np.array([hit.links(i)[0] for i in range(len(pts))], dtype=np.int32)
        return self.u.eval(pts, cells).ravel()


def _field_values(spec, coords, name):
    """A number or a function of the coordinates (one array per axis) at ``coords`` (a new array)."""
    arr = (np.asarray(spec(*coords.T), float) if callable(spec) else np.full(coords.shape[0], float(spec)))
    arr = np.broadcast_to(arr, (coords.shape[0],)).copy()
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: the field has non-finite values")
    return arr


def check_accuracy(accuracy):
    """``accuracy`` as a float in [MIN_ACCURACY, 1) (ValueError naming it otherwise)."""
    a = float(accuracy)
    if not (math.isfinite(a) and MIN_ACCURACY <= a < 1):
        raise ValueError(f"accuracy must be a relative error in [{MIN_ACCURACY:g}, 1), got {accuracy!r} (the Newton "
                         "solves converge to 1e-10: a tighter error cannot be met)")
    return a


def _basix_ufl():
    import basix.ufl

    return basix.ufl
