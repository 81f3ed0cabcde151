"""Scenes at the hydrodynamic level: the conduction level as its short-time limit, the new scenes
from the command line, the ParaView series with velocities, checkpoints and resume."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from cases import cli
from cases.scenes import clustering_2d, hot_slab, make_model, steel_spheres
from closures.transport import transport_for_model
from closures.walls import PeriodicBoundary
from continuum.io.files import read_csv
from continuum.scene import Scene

LENGTH, PHI, THETA0 = 0.2, 0.1, 2.5e-3


def _slab(level, t_end, cells=128):
    model = make_model(steel_spheres(), "classical", "constant")
    opts = (dict(solver="scipy", solver_options={"method": "DOP853", "rtol": 1e-11})
            if level == "conduction" else dict(solver="hydro", solver_options={"cfl": 0.2}))
    return Scene(name="slab", description="cosine temperature at uniform density", model=model,
                 box=[(0.0, LENGTH)], cells=[cells], walls=PeriodicBoundary(), phi=PHI,
                 theta_t0=lambda x: THETA0 * (1 + 0.5 * np.cos(2 * np.pi * x / LENGTH)), t_end=t_end,
                 n_frames=2, level=level, **opts)


def _theta(level, t_end):
    res, _ = _slab(level, t_end).run_field()
    snap = res.snapshots[max(res.snapshots)]
    return snap["theta_t"] if isinstance(snap, dict) else snap


def test_conduction_level_is_the_short_time_limit_of_the_hydrodynamic_one():
    """A temperature wave at uniform density is a pressure wave: the gas starts from rest, so the
    frozen-phi conduction level agrees with the hydrodynamic one for t << L/c, their difference
    growing as t^2 (measured 3.5-3.6 per doubling at 128 cells, tending to 4), and is far off
    after one acoustic time (docs/design.md section 2)."""
    model = make_model(steel_spheres(), "classical", "constant")
    tau = LENGTH / float(transport_for_model(model).pressure.sound_speed(PHI, THETA0))
    diffs = []
    for frac in (0.01, 0.02, 0.04, 1.0):
        a, b = _theta("conduction", frac * tau), _theta("hydrodynamic", frac * tau)
        diffs.append(float(np.max(np.abs(a / b - 1))))
    assert diffs[0] < 1e-3
    assert 3.0 < diffs[1] / diffs[0] < 5.0 and 3.0 < diffs[2] / diffs[1] < 5.0, diffs
    assert diffs[3] > 0.2, diffs


@pytest.mark.parametrize("name,extra", [("hot_slab", ["--cells", "32"]),
                                        ("clustering_2d", ["--cells", "16"]),
                                        ("clustering_3d", ["--cells", "6"])])
def test_new_scenes_run_from_the_command_line(name, extra, tmp_path, capsys):
    out = tmp_path / name
    assert cli.main(["run", name, "--output", str(out), "--t-end", "0.05", "--frames", "3", "--no-progress"]
                    + extra) == 0
    text = capsys.readouterr().out
    assert "level hydrodynamic" in text and "critical box size" in text and "mean free paths" in text
    cols, _ = read_csv(out / "statistics.csv")
    per = "_per_m2" if name == "hot_slab" else ""  # a 1D slab of spheres: per m^2 of cross-section
    for c in ("kinetic_energy_J" + per, "phi_variance", "structure_factor_peak", "mach_max", "dissipated_J" + per):
        assert c in cols
    assert cols["theta_t_min_m2_s2"].min() > 0
    assert abs(cols["mass_kg" + per][-1] / cols["mass_kg" + per][0] - 1) < 1e-13
    for f in ("field.pvd", "snapshots.png", "cooling.png", "params.json", "checkpoint.npz"):
        assert (out / f).exists(), f


def test_paraview_series_has_velocity_density_and_temperature(tmp_path):
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    scene = clustering_2d(cells=16, t_end=0.05)
    scene.n_frames = 3
    res, eq = scene.run_field(out_dir=tmp_path)
    entries = ET.parse(tmp_path / "field.pvd").getroot().find("Collection").findall("DataSet")
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(tmp_path / entries[-1].get("file")))
    reader.Update()
    cd = reader.GetOutput().GetCellData()
    names = {cd.GetArrayName(i) for i in range(cd.GetNumberOfArrays())}
    assert {"phi", "velocity_m_s", "Theta_T_m2_s2"} <= names
    vel = vtk_to_numpy(cd.GetArray("velocity_m_s"))
    assert vel.shape == (16 * 16, 3)
    phi, u, th, _ = eq.problem.primitive(res.final.data)
    np.testing.assert_array_equal(vel[:, 0], u[0].reshape(-1))
    np.testing.assert_array_equal(vel[:, 1], u[1].reshape(-1))
    assert np.all(vel[:, 2] == 0.0)
    np.testing.assert_array_equal(vtk_to_numpy(cd.GetArray("phi")), phi.reshape(-1))


def test_hydrodynamic_resume_is_bit_identical(tmp_path):
    kw = dict(cells=32, t_end=0.3)
    full, _ = hot_slab(**kw).run_field(out_dir=tmp_path / "a")
    from continuum.errors import RunInterrupted
    with pytest.raises((KeyboardInterrupt, RunInterrupted)):
        hot_slab(**kw).run_field(out_dir=tmp_path / "b", stop_after=17)
    resumed, _ = hot_slab(**kw).run_field(out_dir=tmp_path / "b", resume=True)
    np.testing.assert_array_equal(resumed.final.data, full.final.data)
    for k in full.stats:
        np.testing.assert_array_equal(resumed.stats[k], full.stats[k])


@pytest.mark.parametrize("name,cells", [("clustering_2d", 32), ("clustering_3d", 16)])
def test_default_clustering_run_ends_clustered(name, cells):
    """At its default end time (CLUSTER_HAFF_TIMES Haff times) a clustering scene, on a coarse grid,
    ends clustered: the variance of phi at least 100 times its smallest value after the first
    acoustic peak (the transient), max/min phi above 5."""
    from cases.scenes import SCENES

    res, eq = SCENES[name](cells=cells).run_field()
    var = np.asarray(res.stats["phi_variance"])
    after = var[int(np.argmax(var[: max(2, len(var) // 3)])):]  # from the transient's peak on
    phi = eq.problem.primitive(res.final.data)[0]
    assert var[-1] > 100 * np.min(after), var
    assert phi.max() / phi.min() > 5.0
