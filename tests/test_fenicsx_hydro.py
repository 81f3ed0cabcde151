"""The hydrodynamic level on DOLFINx meshes (continuum.backends.fenicsx.hydro): the homogeneous limit,
conservation and the energy budget, the shock tube, agreement with the py-pde level, walls, MPI,
output and resume.

Skipped without DOLFINx. Meshes are coarse; the compiled kernels (continuum.discretisation.mesh_kernels)
compile once per model type (a few seconds, then cached).
"""

import json
import math
from pathlib import Path

import meshio
import numpy as np
import pde
import pytest

from cases.scenes import round_cell
from closures import ClassicalKT, ConstantRestitution, ModelI, ModelII, VelocityDependentRestitution
from closures.walls import AdiabaticWall, JohnsonJacksonWall, SpecularWall, ThermalWall
from continuum.backends import fenicsx as fx
from continuum.errors import RunInterrupted
from continuum.homogeneous import cool
from continuum.io.files import read_csv

from field_helpers import FRIC, MONO, SPHERES, sod_tube
from fenicsx_helpers import serial_and_two_ranks
from riemann_exact import sample

needs_dolfinx = pytest.mark.skipif(not fx.available(), reason="DOLFINx is not installed (pip install "
                                   "\".[fenicsx]\", Python >= 3.12)")
THETA0 = 2.5e-3


def _hydro(*args, **kw):
    from continuum.backends.fenicsx.hydro import FenicsxHydro

    return FenicsxHydro(*args, **kw)


def _disk(h, wall):
    from continuum.backends.fenicsx.meshes import disk_domain

    return disk_domain(0.02, h, wall)


@needs_dolfinx
@pytest.mark.parametrize("dims,particles,make", [
    (2, MONO, lambda p: ModelII(p, VelocityDependentRestitution(), FRIC)),
    (3, SPHERES, lambda p: ModelI(p, VelocityDependentRestitution(), FRIC)),
    (1, SPHERES, lambda p: ModelII(p, ConstantRestitution(0.9), FRIC)),
])
def test_uniform_gas_at_rest_stays_at_rest_and_cools_as_the_ode(dims, particles, make):
    """A uniform gas at rest behind adiabatic walls (a disk of triangles, a box of tetrahedra, an
    interval): the velocity stays at round-off (Mach < 1e-12: the pressure forces on a cell's faces
    cancel) and Theta_T, Theta_R equal the ODE to 1e-6 over three decades of cooling (accuracy
    0.003, as the py-pde level's test)."""
    model = make(particles)
    phi = 0.25
    ref = cool(model, phi, THETA0, 1e3, t_eval=np.geomspace(1e-3, 1e3, 300))
    t_end = float(ref.t[np.argmax(ref.theta_t < 1e-3 * THETA0)])
    if dims == 2:
        domain = _disk(0.005, AdiabaticWall())
    else:
        domain = fx.box_domain([(0.0, 0.02)] * dims, [3] * dims, AdiabaticWall())
    s = _hydro(model, domain, phi, THETA0, accuracy=0.003)
    s.advance(t_end)
    hom = cool(model, phi, THETA0, t_end, t_eval=[0.0, t_end])
    _, u, th, tr = s.primitives()
    np.testing.assert_allclose(th, hom.theta_t[-1], rtol=1e-6)
    if model.carries_rotation:
        np.testing.assert_allclose(tr, hom.theta_r[-1], rtol=1e-6)
    assert s.statistics()[-1] < 1e-12


def _perturbed(model, walls, n=10, length=0.04):
    """A box of triangles with phi, Theta_T and the velocity varying (Theta_T on the cell scale)."""
    domain = fx.box_domain([(0.0, length)] * 2, [n, n], walls)
    return _hydro(model, domain,
                  lambda x, y: 0.2 * (1 + 0.2 * np.sin(2 * np.pi * x / length) * np.cos(np.pi * y / length)),
                  lambda x, y: THETA0 * (1.25 + 0.25 * np.sin(37 * x / length) * np.sin(53 * y / length)),
                  velocity0=lambda x, y: 0.2 * math.sqrt(THETA0) * np.stack([np.sin(np.pi * y / length) ** 2,
                                                                               np.sin(2 * np.pi * x / length)]))


@needs_dolfinx
@pytest.mark.parametrize("momentum", ["specular", "no-slip", "partial-slip"])
def test_mass_conserved_and_energy_closed_by_the_sink_with_adiabatic_walls(momentum):
    """Model II with e(v), density, temperature and velocity perturbed in a box of triangles with
    adiabatic walls (specular, no-slip, or Johnson-Jackson partial slip without wall dissipation,
    e_w = 1): the mass is conserved to round-off, and the kinetic plus fluctuation energy plus the
    energy the sink removed stays at its start to round-off (no mass or energy crosses an adiabatic
    wall: the walls' images reflect the hyperbolic fluxes and do no viscous work; a partial-slip
    wall's friction turns kinetic energy into heat); a good part of the energy is dissipated."""
    model = ModelII(MONO, VelocityDependentRestitution(), FRIC)
    wall = (JohnsonJacksonWall(1.0, specularity=0.5) if momentum == "partial-slip"
            else AdiabaticWall(momentum=momentum))
    s = _perturbed(model, wall)
    before = s.statistics()
    s.advance(0.2)
    after = s.statistics()
    assert s.steps > 50 and s.rejected == 0
    assert abs(after[7] / before[7] - 1) < 1e-13  # mass
    e0 = before[4] + before[5]
    assert abs(after[4] + after[5] + after[6] - e0) < 1e-12 * e0
    assert after[6] > 0.2 * e0


@needs_dolfinx
def test_partial_slip_rim_decays_a_rotating_flow_at_the_robin_mode_rate():
    """Elastic gas in a disk of radius R with a Johnson-Jackson partial-slip rim (e_w = 1) and the
    azimuthal velocity u = U J1(k r), the mode of the rim condition eta r d(u/r)/dr = -F u:
    k J2(k R) = C J1(k R), C = F/eta from the wall's friction (k R = 1.675, between the no-slip
    3.832 and rigid rotation's 0). It decays at nu k^2 on the curved rim: 3.5e-2 off at h = R/4,
    9.2e-3 at R/8, 3.3e-3 at R/16 (measured); asserted below 1.5e-2 at R/8 with the error falling
    by more than 2.5x per halving of h, and the total energy conserved to round-off."""
    from scipy.optimize import brentq
    from scipy.special import jv

    from closures.transport import transport_for_model

    model = ClassicalKT(SPHERES, ConstantRestitution(1.0))
    radius, phi = 0.02, 0.1  # (_disk's radius)
    wall = JohnsonJacksonWall(1.0, specularity=0.05)
    eta = float(transport_for_model(model).shear_viscosity.shear_viscosity(phi, THETA0))
    c = float(wall.friction(SPHERES, phi, THETA0, model.radial)) / eta
    k = brentq(lambda k: k * jv(2, k * radius) - c * jv(1, k * radius), 1e-6 / radius, 3.8317 / radius)
    rate = eta / (SPHERES.density * phi) * k * k
    u0 = 1e-3 * math.sqrt(THETA0)

    def velocity(x, y):
        a = u0 * jv(1, k * np.hypot(x, y)) / np.maximum(np.hypot(x, y), 1e-300)
        return np.stack([-a * y, a * x])

    errs = []
    for h in (radius / 4, radius / 8):
        s = _hydro(model, _disk(h, wall), phi, THETA0, velocity0=velocity)
        e0 = sum(s.statistics()[4:6])
        t_end = 0.5 / rate
        s.advance(t_end)
        _, u, _, _ = s.primitives()
        xc, vol = s.geo.xc, s.geo.vol[:s.geo.n_owned]
        r = np.hypot(xc[:, 0], xc[:, 1])
        mode = jv(1, k * r)
        amp = np.sum((u[1] * xc[:, 0] - u[0] * xc[:, 1]) / r * mode * vol) / np.sum(mode * mode * vol)
        errs.append(math.log(u0 / amp) / t_end / rate - 1)
        assert abs(sum(s.statistics()[4:6]) / e0 - 1) < 1e-12
    assert abs(errs[1]) < 1.5e-2 and abs(errs[0]) > 2.5 * abs(errs[1]), errs


@needs_dolfinx
def test_interior_faces_conserve_mass_momentum_and_energy():
    """The transport operator without its wall faces on a perturbed state of triangles: the volume
    sum of dU of every conserved variable (mass, both momenta, energy, spin energy) is zero to
    round-off (each face's flux leaves one cell and enters the other), so the walls alone change the
    momentum (their pressure) and exchange energy (by conduction)."""
    from continuum.discretisation import mesh_kernels as mk

    model = ModelII(MONO, VelocityDependentRestitution(), FRIC)
    s = _perturbed(model, AdiabaticWall())
    s.stage(s.U)
    g = s.geo
    none = np.zeros(0, np.int64)
    mk.fluxes(s.X, s.K, s.G, s.PHI, s.dU, g.n_owned, s.nd, s.ncomp, s.rot, 2.0 / s.n_dof, True, True, g.xc, g.vol,
              g.fa, g.fb, g.fn, g.farea, g.fx, none, np.zeros((0, 2)), np.zeros(0), np.zeros((0, 2)), np.zeros(0),
              np.zeros(0), np.zeros(0), np.zeros(0), False, s.rho)
    total = s.dU @ g.vol
    scale = np.abs(s.dU) @ g.vol
    assert np.all(np.abs(total) < 1e-13 * scale), (total, scale)
    assert np.all(scale > 0)


@needs_dolfinx
@pytest.mark.parametrize("dim,shape", [(3, "interval"), (2, "interval"), (2, "strip")])
def test_shock_tube_converges_to_the_ideal_gas_riemann_solution(dim, shape):
    """Elastic dilute gas of tiny particles (the mean free path far below the cells): Sod's problem
    on an interval mesh and on a strip of triangles converges to the exact ideal-gas Riemann solution
    with gamma = 1 + 2/N; the L1 error of phi falls at order ~0.85 (0.6-1.2: second order with a
    contact discontinuity; measured 0.78-0.89) and is below 2.5e-3 at 400 cells along x (measured
    1.4e-3 to 2.2e-3, as the py-pde level's test asks)."""
    model, gamma, left, right, t_end = sod_tube(dim)
    errs = []
    for n in (100, 200, 400):
        if shape == "interval":
            domain = fx.box_domain([(0.0, 1.0)], [n], SpecularWall())
        else:
            domain = fx.box_domain([(0.0, 1.0), (0.0, 4.0 / n)], [n, 4], SpecularWall())
        s = _hydro(model, domain, lambda x, *_: np.where(x < 0.5, 1e-5, 1.25e-6),
                   lambda x, *_: np.where(x < 0.5, 1e4, 8e3))
        s.advance(t_end)
        phi, u, _, _ = s.primitives()
        exact = sample(left, right, gamma, (s.geo.xc[:, 0] - 0.5) / t_end)
        w = s.geo.vol / s.geo.vol.sum()
        errs.append(float(np.sum(w * np.abs(phi - exact[0]))) / left[0])
        assert np.sum(w * np.abs(u[0] - exact[1])) < 0.02 * 129.0  # velocity within 2 % of c_L
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert errs[-1] < 2.5e-3, errs
    assert np.all((orders > 0.6) & (orders < 1.2)), (errs, orders)


@needs_dolfinx
def test_agrees_with_the_py_pde_level_and_converges_to_it():
    """The same scene on both backends: a square box (adiabatic walls and one thermal wall at twice
    the start temperature), Model II with e(v), phi and Theta_T varying: the FEniCSx level on n x n
    squares split into triangles converges to the py-pde level's 64^2 solution, the L1 difference of
    Theta_T falling more than 2.5x per halving of the cells (measured 3.8x and 5.6x from 8 to 32; the
    reference's own error, py-pde 64^2 against 128^2, is 4e-4 in the mean), 1e-3 at 32^2; the py-pde
    run keeps its mass to round-off."""
    from continuum.equations.hydro import HydroPDE, build_hydro_problem
    from continuum.steppers.hydro import HydroSolver

    model = ModelII(MONO, VelocityDependentRestitution(), FRIC)
    length, t_end = 0.04, 0.1
    walls = [(AdiabaticWall(), ThermalWall(2.0 * THETA0)), (AdiabaticWall(), AdiabaticWall())]

    def theta(x, y):
        return THETA0 * (1 + 3 * np.exp(-((x - 0.3 * length) ** 2 + (y - 0.6 * length) ** 2) / (2 * (0.15 * length) ** 2)))

    def phi(x, y):
        return 0.2 * (1 + 0.2 * np.cos(np.pi * y / length))

    grid = pde.CartesianGrid([[0.0, length]] * 2, [64, 64])
    x, y = grid.cell_coords[..., 0], grid.cell_coords[..., 1]
    problem = build_hydro_problem(model, grid, walls, phi(x, y), theta(x, y))
    state = problem.initial_state()
    HydroSolver(HydroPDE(problem)).make_stepper(state)(state, 0.0, t_end)
    # no mass crosses the thermal wall, though the gas moves against it (the wall face's Riemann
    # flux is the reflective one at the cell's own temperature: docs/design.md section 4.3)
    assert abs(state.data[0].sum() / problem.m0.sum() - 1) < 1e-13
    reference = pde.ScalarField(grid, problem.primitive(state.data)[2])
    errs = []
    for n in (8, 16, 32):
        s = _hydro(model, fx.box_domain([(0.0, length)] * 2, [n, n], walls), phi, theta)
        s.advance(t_end)
        th = s.primitives()[2]
        ref = reference.interpolate(s.geo.xc)
        errs.append(float(np.sum(s.geo.vol * np.abs(th - ref)) / np.sum(s.geo.vol * ref)))
    assert errs[-1] < 1e-3, errs
    assert errs[0] / errs[1] > 2.5 and errs[1] / errs[2] > 2.5, errs


@needs_dolfinx
def test_super_time_stepped_diffusion_takes_acoustic_steps_at_the_explicit_answer():
    """RKL2 super-time-stepping of the diffusive fluxes (diffusion="sts") on a box of triangles with
    a thermal wall: the steps grow at most 2x per halving of the cells (the acoustic CFL; explicit
    diffusion: 4x), and the answer stays within 4e-4 (L1 of Theta_T) of the explicit stepper's, a
    fifth of the mesh's own error (2e-3 at 16^2, test_agrees_with_the_py_pde_level_and_converges_to_it);
    "auto" below its switch is the explicit stepper bit for bit. The difference is the split's:
    measured 1.5e-4, 3.4e-4, 1.4e-4 at 16^2, 32^2, 64^2 with Garzo-Dufty transport (the default; its
    mu flux, in the frozen-phi diffusive part, depends on the phi the hyperbolic part moves) and
    1.6e-4, 1.6e-4, 6.8e-5 with Lun's."""
    model = ModelII(MONO, VelocityDependentRestitution(), FRIC)
    length = 0.04
    walls = [(AdiabaticWall(), ThermalWall(2.0 * THETA0)), (AdiabaticWall(), AdiabaticWall())]
    steps = {}
    for n in (16, 32):
        runs = {}
        for diffusion in ("explicit", "sts"):
            s = _hydro(model, fx.box_domain([(0.0, length)] * 2, [n, n], walls),
                       lambda x, y: 0.2 * (1 + 0.2 * np.cos(np.pi * y / length)),
                       lambda x, y: THETA0 * (1 + 3 * np.exp(-((x - 0.3 * length) ** 2 + (y - 0.6 * length) ** 2)
                                                              / (2 * (0.15 * length) ** 2))), diffusion=diffusion)
            s.advance(0.05)
            runs[diffusion] = s.primitives()[2]
            steps[n, diffusion] = s.steps
            assert s.rejected == 0
        w = s.geo.vol / s.geo.vol.sum()
        diff = float(np.sum(w * np.abs(runs["sts"] - runs["explicit"])) / np.sum(w * runs["explicit"]))
        assert diff < 4e-4, (n, diff)
    # (measured 37 -> 55 with sts, where the accuracy also limits the coarse steps; 67 -> 276 explicit)
    assert steps[32, "sts"] / steps[16, "sts"] < 2.2 and steps[32, "sts"] < 0.3 * steps[32, "explicit"], steps
    assert steps[32, "explicit"] / steps[16, "explicit"] > 3.5, steps
    scene = round_cell(h=0.005, t_end=0.02, level="hydrodynamic")
    stats = []
    for diffusion in ("auto", "explicit"):
        s = _hydro(scene.model, scene.mesh.domain(scene.walls), scene.phi, scene.theta_t0, diffusion=diffusion)
        s.advance(0.02)
        assert s.sts_steps == 0
        stats.append(s.statistics())
    assert stats[0] == stats[1]


@needs_dolfinx
def test_johnson_jackson_rim_cools_the_gas_next_to_it_and_the_gas_flows_there():
    """round_cell's physics at the hydrodynamic level: the dissipative rim cools the gas next to it
    below the centre, the colder gas densifies there (phi larger at the rim than at the centre) and
    the mean Theta_T is below the homogeneous cooling's; the mass stays the start's to round-off."""
    scene = round_cell(h=0.004, t_end=0.1, level="hydrodynamic")
    s = _hydro(scene.model, scene.mesh.domain(scene.walls), scene.phi, scene.theta_t0)
    m0 = s.statistics()[7]
    s.advance(0.1)
    phi, u, th, _ = s.primitives()
    r = np.linalg.norm(s.geo.xc, axis=1)
    rim, centre = r > 0.016, r < 0.006
    assert th[rim].mean() < 0.95 * th[centre].mean()
    assert phi[rim].mean() > 1.02 * phi[centre].mean()
    hom = cool(scene.model, 0.2, THETA0, 0.1, t_eval=[0.1]).theta_t[-1]
    stats = s.statistics()
    assert stats[0] < hom and abs(stats[7] / m0 - 1) < 1e-13 and stats[-1] > 1e-3


_MPI_RUN = """
import json, sys
sys.path.insert(0, {tests!r})
from mpi4py import MPI
from cases.scenes import round_cell
from continuum.backends.fenicsx.hydro import FenicsxHydro
out = {{}}
for model in ("model-i", "model-ii"):
    scene = round_cell(h=0.004, t_end=0.05, level="hydrodynamic", model=model)
    s = FenicsxHydro(scene.model, scene.mesh.domain(scene.walls), scene.phi, scene.theta_t0)
    rows = []
    for t in (0.01, 0.03, 0.05):
        s.advance(t)
        rows.append(s.statistics())
    out[model] = rows
    out[model + "_steps"] = [s.steps, s.rejected]
if MPI.COMM_WORLD.rank == 0:
    print("STATS", json.dumps(out))
"""


@needs_dolfinx
def test_two_ranks_equal_serial():
    """mpirun -n 2: the ghost cells' exchange gives the serial run's statistics to 1e-10 and its
    steps (Model I and Model II in round_cell at the hydrodynamic level)."""
    runs = serial_and_two_ranks(_MPI_RUN.format(tests=str(Path(__file__).parent)), "STATS ")
    for key, serial in runs[0].items():
        np.testing.assert_allclose(np.array(runs[1][key], float), np.array(serial, float), rtol=1e-10, atol=1e-300)


def _scene(**kw):
    s = round_cell(h=0.005, t_end=0.04, level="hydrodynamic", **kw)
    s.n_frames = 4
    return s


@needs_dolfinx
def test_scene_output_has_velocity_and_resumes_bit_for_bit(tmp_path):
    """A round_cell run at the hydrodynamic level writes the py-pde level's VTK cell arrays (phi,
    velocity_m_s with three components, Theta_T) on the triangles; interrupted after 2 frames and
    resumed it equals the whole run bit for bit (statistics and fields)."""
    whole = _scene().run(tmp_path / "whole")
    with pytest.raises(RunInterrupted):
        _scene().run(tmp_path / "cut", stop_after=2)
    cut = tmp_path / "cut"
    _scene().run(cut, resume=True)
    a, b = read_csv(tmp_path / "whole" / "statistics.csv")[0], read_csv(cut / "statistics.csv")[0]
    assert "mach_max" in a and "kinetic_energy_J" in a
    for col in a:
        np.testing.assert_array_equal(a[col], b[col])
    for k in range(4):
        x = meshio.read(tmp_path / "whole" / f"field_{k:05d}.vtu")
        y = meshio.read(cut / f"field_{k:05d}.vtu")
        assert [c.type for c in x.cells] == ["triangle"]
        assert set(x.cell_data) >= {"phi", "velocity_m_s", "Theta_T_m2_s2"}
        assert x.cell_data["velocity_m_s"][0].shape[1] == 3
        for name in x.cell_data:
            np.testing.assert_array_equal(x.cell_data[name][0], y.cell_data[name][0])
    params = json.loads((tmp_path / "whole" / "params.json").read_text())
    assert params["level"] == "hydrodynamic"
    assert whole.result.stats["mach_max"][-1] > 0


@needs_dolfinx
def test_bad_hydro_input_is_refused():
    """Out-of-range steps and options name their argument; quadrilateral cells are refused."""
    from continuum.errors import ParameterError

    model = ModelI(MONO, ConstantRestitution(0.9), FRIC)
    domain = fx.box_domain([(0.0, 0.02)] * 2, [3, 3], AdiabaticWall())
    for kw, name in (({"cfl": 0.0}, "cfl"), ({"cfl_diff": 2.0}, "cfl_diff"), ({"accuracy": -1}, "accuracy"),
                     ({"dt": -1.0}, "dt")):
        with pytest.raises(ValueError, match=name):
            _hydro(model, domain, 0.2, THETA0, **kw)
    with pytest.raises(ValueError, match="theta_t0"):
        _hydro(model, domain, 0.2, lambda x, y: -1.0 + 0 * x)
    with pytest.raises(ValueError, match="theta_t0"):
        _hydro(model, domain, 0.2, lambda x, y: np.nan + 0 * x)
    with pytest.raises(ValueError, match="phi"):
        _hydro(model, domain, 0.9, THETA0)  # above random close packing of disks (0.82)
    with pytest.raises(ValueError, match="theta_r0"):
        _hydro(ModelII(MONO, ConstantRestitution(0.9), FRIC), domain, 0.2, THETA0, theta_r0=-1e-4)
    quads = fx.box_domain([(0.0, 0.02)] * 2, [3, 3], AdiabaticWall(), cell_type="quadrilateral")
    with pytest.raises(ValueError, match="triangle"):
        _hydro(model, quads, 0.2, THETA0)
    with pytest.raises(ParameterError) as err:
        s = _scene()
        s.solver_options = {"cfl": 1.5}
        s.validate()
    assert err.value.parameter == "cfl"
    with pytest.raises(ParameterError) as err:
        s = _scene()
        s.solver_options = {"scheme": "bdf2"}
        s.validate()
    assert err.value.parameter == "solver_options"


@needs_dolfinx
def test_density_gradient_heat_flux_on_triangles():
    """Garzo-Dufty transport (e = 0.7) on a strip of triangles, the gas at rest at uniform Theta,
    phi = phi0 (1 + 0.2 cos(2 pi x/L)) (adiabatic walls: the image's phi makes dphi/dn = 0 there,
    as the profile has): the diffusive energy rate is d/dx(mu_hat Theta^{3/2} dphi/dx) (the closure's
    mu_hat, exact derivatives of phi). On triangles the finite-volume rate converges at first order
    pointwise (the solutions at second order; the heat flux kappa grad psi has the same faces):
    mean relative error 7.1e-2, 3.8e-2, 2.0e-2 at 16, 32, 64 cells along x (measured, 2D and 3D
    particles alike); asserted below 5e-2 at 32 and falling by more than 1.5x from 16. Lun's
    transport (no mu) gives a zero rate."""
    from closures.transport import transport_for_model

    model = ClassicalKT(MONO, ConstantRestitution(0.7))
    length, phi0 = 0.05, 0.2
    k = 2 * math.pi / length
    cond = transport_for_model(model, theory="garzo-dufty").conductivity
    errs = []
    for n in (16, 32):
        for theory in ("garzo-dufty", "lun"):
            domain = fx.box_domain([(0.0, length), (0.0, length / 8)], [n, max(2, n // 8)], AdiabaticWall())
            s = _hydro(model, domain, lambda x, y: phi0 * (1 + 0.2 * np.cos(k * x)), THETA0,
                       transport=transport_for_model(model, theory=theory))
            s.stage(s.U, viscous=True, hyperbolic=False)
            x = s.geo.xc[:s.geo.n_owned, 0]
            phi = phi0 * (1 + 0.2 * np.cos(k * x))
            dmu = (cond.mu_hat(phi + 1e-6) - cond.mu_hat(phi - 1e-6)) / 2e-6
            exact = THETA0 ** 1.5 * (dmu * (0.2 * phi0 * k * np.sin(k * x)) ** 2
                                     - cond.mu_hat(phi) * 0.2 * phi0 * k * k * np.cos(k * x))
            rate = s.dU[1 + s.nd]
            if theory == "lun":
                assert np.max(np.abs(rate)) < 1e-12 * np.max(np.abs(exact))
            else:
                errs.append(np.mean(np.abs(rate - exact)) / np.mean(np.abs(exact)))
    assert errs[1] < 5e-2 and errs[0] > 1.5 * errs[1], errs
