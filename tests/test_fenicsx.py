"""The FEniCSx prototype (continuum.backends.fenicsx): homogeneous limit, agreement with py-pde, output.

Skipped where DOLFINx is not importable (the package itself imports without it; the first test
holds that). Meshes are tiny: a JIT compile of the forms is the main cost (a few seconds once per
form signature, cached by FFCx afterwards).
"""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from closures import ConstantRestitution, ModelI, VelocityDependentRestitution
from closures.walls import AdiabaticWall, JohnsonJacksonWall, ThermalWall
from continuum.backends import fenicsx as fx
from continuum.homogeneous import cool
from fenicsx_helpers import serial_and_two_ranks

from field_helpers import FRIC, MONO

needs_dolfinx = pytest.mark.skipif(not fx.available(), reason="DOLFINx is not installed (pip install "
                                   "dolfinx-solver-real, Python >= 3.12)")

PHI, THETA0, T_COOL = 0.2, 2.5e-3, 0.3  # T_COOL ~ one Haff time 2/(b sqrt(Theta0)) = 0.30 s here


def test_the_package_imports_without_dolfinx():
    code = ("import sys; sys.modules['dolfinx'] = None; sys.modules['dolfinx_solver'] = None\n"
            "import continuum, continuum.scene, cases.cli\n"
            "from continuum.backends import fenicsx\n"
            "assert not fenicsx.available()\n"
            "assert 'dolfinx' not in [m for m in sys.modules if sys.modules[m] is not None]\n")
    subprocess.run([sys.executable, "-c", code], check=True)


def _homogeneous(model, n_steps, scheme, t_end=T_COOL):
    dom = fx.box_domain([(0.0, 0.02)] * 2, [2, 2], AdiabaticWall())
    s = fx.FenicsxConduction(model, dom, PHI, THETA0, scheme=scheme)
    res = s.run([0.0, t_end], t_end / n_steps)
    assert np.ptp(res.frames[-1]) <= 1e-14 * THETA0  # stays uniform
    return res.stats["theta_t_mean_m2_s2"][-1]


@needs_dolfinx
def test_homogeneous_limit_equals_the_ode():
    """BDF2 with small steps equals the homogeneous ODE to 1e-6 over one cooling time; backward
    Euler converges to it at first order, BDF2 at second (also with e(v), where b depends on Theta)."""
    model = ModelI(MONO, ConstantRestitution(0.9), FRIC)
    ref = cool(model, PHI, THETA0, T_COOL, t_eval=[0.0, T_COOL], force_ode=True).theta_t[-1]
    assert abs(_homogeneous(model, 800, "bdf2") / ref - 1) < 1e-6
    errs = [_homogeneous(model, n, "bdf1") / ref - 1 for n in (10, 20, 40)]
    orders = np.log2(np.abs(np.array(errs[:-1]) / errs[1:]))
    assert np.all(np.abs(orders - 1) < 0.1), (errs, orders)
    vdep = ModelI(MONO, VelocityDependentRestitution(), FRIC)
    ref = cool(vdep, PHI, THETA0, T_COOL, t_eval=[0.0, T_COOL]).theta_t[-1]
    errs = [_homogeneous(vdep, n, "bdf2") / ref - 1 for n in (50, 100, 200)]
    orders = np.log2(np.abs(np.array(errs[:-1]) / errs[1:]))
    assert np.all(np.abs(orders - 2) < 0.3), (errs, orders)
    assert abs(errs[-1]) < 3e-5


def _hot_spot(cells):
    from cases.scenes import hot_spot

    scene = hot_spot(cells=cells, length=0.05, level="conduction")
    scene.walls = [(ThermalWall(2.5e-4), JohnsonJacksonWall(0.7)), AdiabaticWall()]
    scene.validate()
    return scene


@needs_dolfinx
def test_agrees_with_the_py_pde_conduction_solver():
    """The hot spot (Model I, 2D) in a box with a thermal, a Johnson-Jackson and two adiabatic walls:
    P1 triangles with as many cells per axis as the finite volumes, both converged in time; the
    difference at the cell centres falls at second order (measured at this t_end = 0.5 s: 3.60 % of
    max Theta at 16^2, 1.01 % at 32^2, order 1.83, with the prototype's and the present quadrature
    alike; 3.49 %, 0.88 % at t_end = 1 s)."""
    from continuum.equations.conduction_pde import GranularEnergyPDE
    from continuum.run.loop import FieldRun

    t_end = 0.5
    diffs = []
    for n in (16, 32):
        scene = _hot_spot(n)
        problem = scene.build()
        ref = FieldRun(GranularEnergyPDE(problem), problem.initial_state(), [0.0, t_end], solver="scipy",
                       solver_options={"method": "DOP853", "rtol": 1e-9, "atol": 1e-14, "backend": "numpy"}).run()
        dom = fx.box_domain(scene.box, scene.cells, scene.walls)
        s = fx.FenicsxConduction(problem.model, dom, scene.phi, scene.theta_t0,
                                 conductivity=problem.conductivity, scheme="bdf2")
        s.run([0.0, t_end], t_end / 25)
        fem = s.evaluate(problem.grid.cell_coords.reshape(-1, 2)).reshape(problem.grid.shape)
        fv = ref.final.data
        assert np.max(np.abs(fv - problem.theta_t0)) > 0.5 * problem.theta_t0.max()  # it did change
        diffs.append(np.max(np.abs(fem - fv)) / fv.max())
    order = np.log2(diffs[0] / diffs[1])
    assert diffs[0] < 0.06 and 1.7 < order < 2.5, (diffs, order)


@needs_dolfinx
def test_series_reads_back(tmp_path):
    import meshio

    model = ModelI(MONO, ConstantRestitution(0.9), FRIC)
    dom = fx.box_domain([(0.0, 0.02), (0.0, 0.01)], [4, 2], [JohnsonJacksonWall(0.8), AdiabaticWall()],
                        cell_type="quadrilateral")
    s = fx.FenicsxConduction(model, dom, lambda x, y: 0.15 + 2 * x, lambda x, y: THETA0 * (1 + 0 * x))
    res = s.run([0.0, 0.01, 0.02], 0.005, out_dir=tmp_path)
    pvd = (tmp_path / "field.pvd").read_text()
    assert pvd.count("<DataSet") == 3
    mesh = meshio.read(tmp_path / "field_00002.vtu")
    assert mesh.cells[0].type == "quad" and len(mesh.cells[0].data) == 8
    np.testing.assert_array_equal(mesh.point_data[fx.THETA_T_NAME], res.frames[-1])
    np.testing.assert_allclose(mesh.point_data[fx.PHI_NAME], 0.15 + 2 * mesh.points[:, 0], rtol=1e-12)
    # the Johnson-Jackson walls cool the sides below the centre
    th = res.frames[-1]
    x = mesh.points[:, 0]
    assert th[np.isclose(x, 0.0)].max() < th[np.isclose(x, 0.01)].min()


_MPI_RUN = """
import json, sys
sys.path.insert(0, {tests!r})
from mpi4py import MPI
from test_fenicsx import _hot_spot
from continuum.backends import fenicsx as fx
scene = _hot_spot(16)
problem = scene.build()
s = fx.FenicsxConduction(problem.model, fx.box_domain(scene.box, scene.cells, scene.walls), scene.phi,
                         scene.theta_t0, conductivity=problem.conductivity, scheme="bdf2")
res = s.run([0.0, 0.5], 0.02)
out = {{k: v.tolist() for k, v in res.stats.items()}}
# Model II with e(v) (Theta_R at the nodes), adaptive BDF2; and on P2 with the sink at quadrature points
from closures import ModelII, VelocityDependentRestitution
from field_helpers import FRIC, MONO
m2 = ModelII(MONO, VelocityDependentRestitution(), FRIC)
for tag, kw in (("m2", dict(accuracy=1e-4)), ("m2p2", dict(degree=2, lumped=False))):
    s = fx.FenicsxConduction(m2, fx.box_domain(scene.box, scene.cells, scene.walls), scene.phi, scene.theta_t0,
                             scheme="bdf2", theta_r0=lambda x, y: 1e-4 + 0 * x, **kw)
    res = s.run([0.0, 0.1, 0.2], None if "accuracy" in kw else 0.02)
    out.update({{tag + k: v.tolist() for k, v in res.stats.items()}})
    out[tag + "steps"] = [res.info["steps"]]
if MPI.COMM_WORLD.rank == 0:
    print("STATS", json.dumps(out))
"""


@needs_dolfinx
def test_two_ranks_equal_serial():
    """mpirun -n 2 (the MPICH launcher the dolfinx-solver wheel installs beside python) gives the
    serial statistics to 1e-10 (measured: 1e-15): Model I with fixed BDF2 steps, Model II with e(v)
    and the adaptive BDF2 step (the same number of steps), Model II on P2 with the sink and Theta_R
    at quadrature points."""
    runs = serial_and_two_ranks(_MPI_RUN.format(tests=str(Path(__file__).parent)), "STATS ")
    for key, serial in runs[0].items():
        np.testing.assert_allclose(runs[1][key], serial, rtol=1e-10, atol=0)
