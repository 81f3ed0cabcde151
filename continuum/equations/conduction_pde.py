"""The level-2 field solver: granular temperature with conduction on py-pde grids.

docs/design.md section 4, with phi(x) frozen and no mean flow:
    (N/2) rho phi dTheta_T/dt = div(kappa grad Theta_T) + Gamma_T(phi, Theta_T, Theta_R)
    (N_r/2) rho phi dTheta_R/dt = Gamma_R(phi, Theta_T, Theta_R)        (Model II, kappa_R = 0)
The coefficients come from a :class:`continuum.equations.conduction.FieldProblem` (built from the closures);
this module only discretises (finite volumes; ghost cells from the walls' ghost forms by the
compiled stencils.ghost_*d, py-pde's boundary conditions on the numpy path; see :mod:`continuum.discretisation.stencils`).
"""

from __future__ import annotations

import numpy as np
import pde
from pde.trackers.base import TrackerBase

from continuum.discretisation import stencils
from continuum.discretisation.halo import make_halo_exchange
from continuum.equations.units import per_extent
from continuum.errors import SolverFailure
from continuum.homogeneous import rotational_temperature
from continuum.equations.conduction import FieldProblem, face_conductances


def _valid(grid):
    return tuple(slice(1, -1) for _ in range(grid.num_axes))


class GranularEnergyPDE(pde.PDEBase):
    """py-pde PDE for Theta_T (a ScalarField) or [Theta_T, Theta_R] (a FieldCollection, Model II)
    of a :class:`~continuum.equations.conduction.FieldProblem` (``problem``).

    ``forcing(coords, t)`` adds a dTheta_T/dt (manufactured solutions; numpy path only).
    """

    explicit_time_dependence = False

    def __init__(self, problem: FieldProblem, forcing=None):
        super().__init__()
        if not isinstance(problem, FieldProblem):
            raise TypeError("GranularEnergyPDE takes a continuum.equations.conduction.FieldProblem (build_problem)")
        self.problem = problem
        self.forcing = forcing
        self.model = problem.model
        self.grid = problem.grid
        self.phi = problem.phi
        self.bc = problem.bc
        self.rotating = problem.rotating

    level = "conduction"

    @property
    def stats_columns(self):
        """The per-frame statistics (statistics.csv columns); the energy is J, or J per m^2 (per m)
        of the missing axes where the grid has fewer axes than the particles (per_extent)."""
        return ["t_s", "theta_t_mean_m2_s2", "theta_t_min_m2_s2", "theta_t_max_m2_s2",
                "theta_r_mean_m2_s2", "energy_J" + per_extent(self.model.particles, self.grid)]

    def explicit_rate_bound(self, theta_max, sink=True):
        """See :meth:`continuum.equations.conduction.FieldProblem.explicit_rate_bound`."""
        return self.problem.explicit_rate_bound(theta_max, sink=sink)

    # -- frames ---------------------------------------------------------------------
    def _temperatures(self, state):
        th_t = state[0].data if self.rotating else state.data
        return th_t, (state[1].data if self.rotating else np.zeros_like(th_t))

    def frame_statistics(self, state):
        """Mass-weighted mean, min and max of Theta_T (and mean Theta_R) [m^2/s^2]; total fluctuation
        energy, translational and rotational (closures.Particles.energy_density over the cells): J
        (2D disks: per monolayer), J/m^2 for a 1D grid of spheres (per m^2 of cross-section), J/m
        for a 2D grid of spheres or a 1D grid of disks. Theta_R is the evolved one (Model II) or
        the one the model implies (Model I: q lam Theta_T; continuum.homogeneous.implied_theta_r)."""
        p = self.model.particles
        vol = state.grid.cell_volumes
        mass = p.density * self.phi * vol
        th_t, th_r = self._temperatures(state)
        th_r = rotational_temperature(self.model, th_t, th_r)
        m = mass.sum()
        energy = float(np.sum(p.energy_density(self.phi, th_t, th_r) * vol))
        return [float(np.sum(mass * th_t) / m), float(th_t.min()), float(th_t.max()),
                float(np.sum(mass * th_r) / m), energy]

    def frame_fields(self, state):
        """Cell data of a VTK frame (names with units)."""
        th_t, th_r = self._temperatures(state)
        out = {"Theta_T_m2_s2": th_t}
        if self.rotating:
            out["Theta_R_m2_s2"] = th_r
        out["phi"] = self.phi
        return out

    def snapshot(self, state):
        """A copy of the state's data: Theta_T, or [Theta_T, Theta_R] for Model II [m^2/s^2]."""
        return np.array(state.data, copy=True)

    def snapshot_fields(self, snap):
        """The named fields of a :meth:`snapshot` (what snapshots.png shows)."""
        if self.rotating:
            return {"theta_t": snap[0], "theta_r": snap[1]}
        return {"theta_t": snap}

    def check_frame(self, state, t):
        PositivityGuard().handle(state, t)

    def restore(self, row):
        """Nothing to restore from a checkpoint's statistics at this level."""

    # -- shared preparation ------------------------------------------------------------
    def _local(self, state):
        """Frozen arrays restricted to ``state.grid`` (the subgrid of this MPI rank, if any)."""
        g = state.grid
        pr = self.problem
        mesh = getattr(g, "_mesh", None)
        if mesh is None or len(mesh) == 1:
            return pr.kappa_full, pr.inv_cap, pr.coef
        return (mesh.extract_field_data(pr.kappa_full, with_ghost_cells=True),
                mesh.extract_field_data(pr.inv_cap), mesh.extract_field_data(pr.coef))

    def _boundary_conditions(self, grid):
        """py-pde boundary conditions of Theta_T on ``grid``, the full grid or an MPI subgrid
        (numpy path).

        On a subgrid, faces shared with another rank get py-pde's halo exchange (``_MPIBC``);
        walls are cut to the subgrid. py-pde 0.59 cannot cut a wall whose value
        varies along it (``to_subgrid`` raises NotImplementedError), e.g. a Johnson-Jackson
        wall next to a non-uniform phi: such a wall gets the subgrid's slice of its arrays here.
        """
        mesh = getattr(grid, "_mesh", None)
        if mesh is None:
            return grid.get_boundary_conditions(self.bc)
        from pde.grids.boundaries.axes import BoundariesBase, BoundariesList
        from pde.grids.boundaries.axis import BoundaryPair
        from pde.grids.boundaries.local import _MPIBC

        base = BoundariesBase.from_data(self.bc, grid=mesh.basegrid)
        if not isinstance(base, BoundariesList):
            raise TypeError("MPI runs need boundary conditions given per axis")
        node = mesh._id2idx(mesh.current_node)
        cells = mesh._get_data_indices_1d(False)  # per axis, each subgrid's slice of cells
        pairs = []
        for axis in range(grid.num_axes):
            sides = []
            for upper in (False, True):
                bc = base[axis][upper]
                if mesh.get_neighbor(axis, upper=upper) is not None:
                    bc = _MPIBC(mesh, axis, upper, rank=bc.rank)
                elif (hasattr(bc, "value") and not getattr(bc, "value_is_linked", False)
                      and (not bc.homogeneous or np.ndim(getattr(bc, "const", 0.0)) > 0)):
                    along = tuple(cells[a][node[a]] for a in range(grid.num_axes) if a != axis)
                    kw = {"value": np.array(bc.value[(..., *along)])}
                    if hasattr(bc, "const"):
                        c = np.asarray(bc.const)
                        kw["const"] = np.array(c[(..., *along)]) if c.ndim else c
                    bc = bc.__class__(grid=grid, axis=axis, upper=upper, rank=bc.rank, **kw)
                else:
                    bc = bc.to_subgrid(grid)
                sides.append(bc)
            pairs.append(BoundaryPair(*sides))
        return BoundariesList(pairs)

    def _local_ghosts(self, grid):
        """(per, (alpha_x, beta_x, alpha_y, ...)) of the walls' ghost forms (problem.ghosts) on
        ``grid``, the full grid or an MPI subgrid: cut to the subgrid's cells along each wall; a
        face shared with another rank is no wall (its ghosts come from the halo exchange, which
        runs after them), and a periodic axis split between ranks has only such faces."""
        forms = self.problem.ghosts
        n = grid.num_axes
        mesh = getattr(grid, "_mesh", None)
        per = np.array([f.periodic for f in forms], dtype=np.bool_)
        if mesh is None or len(mesh) == 1:
            return per, tuple(a for f in forms for a in (f.alpha, f.beta))
        node = mesh._id2idx(mesh.current_node)
        cells = mesh._get_data_indices_1d(False)
        out = []
        for axis, f in enumerate(forms):
            along = tuple(cells[a][node[a]] for a in range(n) if a != axis)
            alpha = np.array(f.alpha[(slice(None), *along)])
            beta = np.array(f.beta[(slice(None), *along)])
            for side, upper in enumerate((False, True)):
                if mesh.get_neighbor(axis, upper=upper) is not None:
                    per[axis] = False
                    alpha[side], beta[side] = 1.0, 0.0  # overwritten by the halo exchange
            out += [np.ascontiguousarray(alpha), np.ascontiguousarray(beta)]
        return per, tuple(out)

    def _split(self, data):
        return (data[0], data[1]) if self.rotating else (data, None)

    # -- numpy path --------------------------------------------------------------------
    def evolution_rate(self, state, t=0.0):
        """Rate by numpy (reference path; the compiled one is tested equal to it)."""
        grid = state.grid
        th_t = state[0] if self.rotating else state
        bcs = self._boundary_conditions(grid)
        full = np.empty(grid._shape_full)
        full[_valid(grid)] = th_t.data
        bcs.set_ghost_cells(full, args={"t": t})
        kappa_full, inv_cap, coef = self._local(state)
        div = np.zeros(grid.shape)
        n = grid.num_axes
        for ax, k in enumerate(face_conductances(grid, kappa_full)):
            lo = [slice(1, -1)] * n
            hi = [slice(1, -1)] * n
            lo[ax] = slice(0, -1)
            hi[ax] = slice(1, None)
            a, b = full[tuple(lo)], full[tuple(hi)]
            # the conductivity's flux potential: -kappa grad Theta = -kappa_hat grad psi
            psi = self.problem.flux_potential
            flux = k * (psi(np.ascontiguousarray(b)) - psi(np.ascontiguousarray(a)))
            first = [slice(None)] * n
            last = [slice(None)] * n
            first[ax] = slice(1, None)
            last[ax] = slice(0, -1)
            div += flux[tuple(first)] - flux[tuple(last)]
        th_r = state[1].data if self.rotating else np.zeros(grid.shape)
        phi = self.phi if self._local(state)[1] is self.problem.inv_cap else None
        if phi is None:
            phi = grid._mesh.extract_field_data(self.phi)
        # The odd extension of closures.kernels.homogeneous_rates for negative trial states
        # (rejected stages of adaptive schemes); identical to Model.rates for Theta >= 0.
        sign = np.sign(th_t.data)
        st, sr = self.model.rates(phi, np.abs(th_t.data), np.maximum(th_r, 0.0))
        st, sr = sign * st, sign * sr
        rate_t = inv_cap * div + st
        if self.forcing is not None:
            rate_t = rate_t + self.forcing([grid.cell_coords[..., i] for i in range(grid.num_axes)], t)
        if self.rotating:
            out = state.copy()
            out[0].data[...] = rate_t
            out[1].data[...] = sr
            return out
        return pde.ScalarField(grid, rate_t)

    # -- compiled path -----------------------------------------------------------------
    def make_evolution_rate(self, state, backend):
        """Compiled rate for py-pde's numba backend (ghost cells and stencil by the cached stencils)."""
        if getattr(backend, "name", "") == "numpy":
            raise NotImplementedError  # py-pde then falls back to evolution_rate
        if self.forcing is not None:
            raise NotImplementedError("forcing is supported by the numpy backend only")
        grid = state.grid
        field_t = state[0] if self.rotating else state
        per, gh = self._local_ghosts(grid)
        halo = make_halo_exchange(grid)
        kappa_full, inv_cap, coef = self._local(state)
        faces = face_conductances(grid, kappa_full)
        shape, shape_full = grid.shape, grid._shape_full
        p = self.problem.sink
        n = grid.num_axes
        rotating = self.rotating
        kx = faces[0]
        ky = faces[1] if n > 1 else faces[0]
        kz = faces[2] if n > 2 else faces[0]
        zeros_r = np.zeros(shape)
        del field_t

        # the walls' ghost forms through the package's cached kernel (stencils.ghost_*d), not
        # py-pde's boundary setter: py-pde 0.60 compiles that anew for every PDE (7 s a scene);
        # the numpy path (evolution_rate) keeps py-pde's conditions, the independent reference.
        # Everything but this closure is compiled once into the cache (stencils.*_any).
        gxa, gxb, gya, gyb, gza, gzb = gh + (gh[0],) * (6 - len(gh))
        fill, rate = stencils.fill_any, stencils.rate_any

        if rotating:
            def pde_rhs(state_data, t=0.0):
                full = np.empty(shape_full)
                fill(full, state_data[0], per, gxa, gxb, gya, gyb, gza, gzb)
                halo(full)
                out = np.empty_like(state_data)
                rate(full, state_data[1], kx, ky, kz, inv_cap, coef, p, out[0], out[1])
                return out
        else:
            def pde_rhs(state_data, t=0.0):
                full = np.empty(shape_full)
                fill(full, state_data, per, gxa, gxb, gya, gyb, gza, gzb)
                halo(full)
                out = np.empty(shape)
                scratch = np.empty(shape)
                rate(full, zeros_r, kx, ky, kz, inv_cap, coef, p, out, scratch)
                return out
        return pde_rhs


class PositivityGuard(TrackerBase):
    """Raises :class:`SolverFailure` when a temperature is non-finite or negative.

    py-pde's own ``consistency`` tracker only logs a warning and returns the garbage; this
    one stops the run with an error that says when and where.
    """

    def __init__(self, interrupts=None):
        super().__init__(interrupts=interrupts if interrupts is not None else 0.0)

    def handle(self, field, t):
        data = field.data
        if not np.all(np.isfinite(data)):
            raise SolverFailure(f"temperature field became non-finite at t = {t:g} s: the time "
                                "step is unstable (reduce dt or use an adaptive/implicit solver)")
        if np.any(data < 0):
            raise SolverFailure(f"temperature became negative (min {data.min():.3e} m^2/s^2) at "
                                f"t = {t:g} s: the time step is unstable, or an adaptive solver's absolute "
                                "tolerance exceeds the temperature (use a smaller dt or --accuracy, or the "
                                "default solver)")
