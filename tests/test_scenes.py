"""Scenes, the command line, VTK output read back with vtk, checkpoints and resume."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from cases import cli
from cases.scenes import SCENES, hot_spot, make_model, monolayer, steel_cell
from closures.walls import PeriodicBoundary
from continuum.errors import RunInterrupted
from continuum.io.files import read_csv
from continuum.scene import Scene

QUICK = ["--cells", "8", "--t-end", "0.2", "--frames", "5", "--no-progress"]


@pytest.mark.parametrize("name", ["hot_spot", "steel_cell", "column", "box_3d"])
def test_scenes_run_from_the_command_line(name, tmp_path, capsys):
    cells = ["--cells", "6"] if name == "box_3d" else []
    args = ["run", name, "--output", str(tmp_path / name)] + QUICK + cells
    if name == "hot_spot":
        args = [a for a in args if a != "8"]
        args[args.index("--cells") + 1:args.index("--cells") + 1] = ["12"]
    if name in ("hot_spot", "steel_cell"):
        args[args.index("--cells") + 1] = "24"  # resolve the 1 cm features
    assert cli.main(args) == 0
    out = tmp_path / name
    for f in ("field.pvd", "statistics.csv", "cooling.png", "snapshots.png", "params.json", "checkpoint.npz"):
        assert (out / f).exists(), f
    cols, _ = read_csv(out / "statistics.csv")
    assert cols["theta_t_min_m2_s2"].min() > 0
    assert "level hydrodynamic" in capsys.readouterr().out


def test_uniform_scene_runs_homogeneous_and_says_so(tmp_path, capsys):
    assert cli.main(["run", "uniform_box", "--output", str(tmp_path / "u"), "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "level homogeneous" in text and "level used: ode" in text
    assert (tmp_path / "u" / "cooling.csv").exists() and not (tmp_path / "u" / "field.pvd").exists()
    assert cli.main(["run", "uniform_box", "--output", str(tmp_path / "f"), "--field", "--cells", "4",
                     "--t-end", "0.5", "--frames", "4", "--no-progress"]) == 0
    assert (tmp_path / "f" / "field.pvd").exists()


def test_refuses_to_overwrite_and_lists(tmp_path, capsys):
    args = ["run", "column", "--output", str(tmp_path / "c")] + QUICK
    assert cli.main(args) == 0
    assert cli.main(args) == 2
    assert "--force" in capsys.readouterr().err
    assert cli.main(args + ["--force"]) == 0
    capsys.readouterr()
    assert cli.main(["list"]) == 0
    listing = capsys.readouterr().out
    assert all(name in listing for name in SCENES)


def test_vtk_series_reads_back_with_vtk(tmp_path):
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    scene = steel_cell(cells=24, t_end=0.3, level="conduction")
    scene.n_frames = 4
    res, eq = scene.run_field(out_dir=tmp_path)
    root = ET.parse(tmp_path / "field.pvd").getroot()
    entries = root.find("Collection").findall("DataSet")
    times = [float(e.get("timestep")) for e in entries]
    np.testing.assert_allclose(times, scene.frame_times())
    last = entries[-1].get("file")
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(tmp_path / last))
    reader.Update()
    ug = reader.GetOutput()
    assert ug.GetNumberOfCells() == 24 * 6
    names = {ug.GetCellData().GetArrayName(i) for i in range(ug.GetCellData().GetNumberOfArrays())}
    assert {"Theta_T_m2_s2", "Theta_R_m2_s2", "phi"} <= names
    th = vtk_to_numpy(ug.GetCellData().GetArray("Theta_T_m2_s2"))
    np.testing.assert_array_equal(th, res.final[0].data.reshape(-1))
    bounds = ug.GetBounds()
    np.testing.assert_allclose(bounds[:4], [0, 0.1, 0, 0.025])


def test_resume_gives_the_uninterrupted_result(tmp_path):
    full, _ = hot_spot(cells=16, t_end=0.5, width=0.02).run_field(out_dir=tmp_path / "a")
    with pytest.raises(RunInterrupted, match="resume"):
        hot_spot(cells=16, t_end=0.5, width=0.02).run_field(out_dir=tmp_path / "b", stop_after=17)
    resumed, _ = hot_spot(cells=16, t_end=0.5, width=0.02).run_field(out_dir=tmp_path / "b", resume=True)
    np.testing.assert_array_equal(resumed.final.data, full.final.data)
    for k in full.stats:
        np.testing.assert_array_equal(resumed.stats[k], full.stats[k])
    # another scene's checkpoint is never resumed
    with pytest.raises(ValueError, match="another scene"):
        hot_spot(cells=16, t_end=0.6, width=0.02).run_field(out_dir=tmp_path / "b", resume=True)


def _scene(**kw):
    base = dict(name="s", description="", model=make_model(monolayer()), box=[(0, 0.05)] * 2, cells=[8, 8],
                walls=PeriodicBoundary(), phi=0.2, theta_t0=1e-3, t_end=1.0)
    return Scene(**(base | kw))


@pytest.mark.parametrize("kw,match", [
    ({"walls": "sticky"}, r"no such boundary 'sticky'"),
    ({"walls": [PeriodicBoundary(), ("adiabatic", "periodic")]}, "periodic must be set on both sides"),
    ({"cells": [3, 8]}, r"at least 4 cells"),
    ({"min_feature": 0.005}, r"grid too coarse"),
    ({"t_end": -1.0}, r"t_end must be finite and > 0"),
])
def test_bad_scene_declarations(kw, match):
    with pytest.raises(ValueError, match=match):
        _scene(**kw)


@pytest.mark.parametrize("kw,match", [
    ({"phi": 0.82}, r"phi \(area fraction\) must lie in \(0, 0.82\)"),
    ({"phi": lambda x, y: 0.3 + 20 * x}, r"phi \(area fraction\)"),
    ({"theta_t0": lambda x, y: 1e-3 * np.cos(60 * x)}, r"theta_t0 must be > 0 everywhere"),
    ({"theta_t0": lambda x, y: np.nan * x}, r"theta_t0: the initial field has non-finite values"),
    ({"theta_r0": -1e-3}, r"theta_r0 must be >= 0"),
])
def test_bad_scene_fields(kw, match):
    with pytest.raises(ValueError, match=match):
        _scene(**kw).build()


def test_cli_bad_input_is_a_clear_error(tmp_path, capsys):
    assert cli.main(["run", "nowhere", "--output", str(tmp_path / "x")]) == 2
    assert "no such scene 'nowhere'" in capsys.readouterr().err
    assert cli.main(["run", "hot_spot", "--cells", "8", "--output", str(tmp_path / "y")]) == 2
    assert "grid too coarse" in capsys.readouterr().err
    assert cli.main(["run", "column", "--resume", "--output", str(tmp_path / "none")]) == 2


def test_fixed_step_frames_sit_on_the_step_grid():
    """A py-pde fixed step longer than the first log-spaced frame intervals: the frames move to
    whole multiples of dt, at least one step apart, still ending at t_end (within dt/2)."""
    scene = hot_spot(cells=16, t_end=0.5, width=0.02)
    log = scene.frame_times()
    scene.solver, scene.solver_options = "euler", {"dt": 0.004}
    t = scene.frame_times()
    steps = t / 0.004
    np.testing.assert_allclose(steps, np.rint(steps), atol=1e-9)
    assert t[0] == 0.0 and np.all(np.diff(steps) >= 1 - 1e-9) and t.size < log.size
    assert abs(t[-1] - 0.5) <= 0.002
    scene.solver = "fused"
    np.testing.assert_array_equal(scene.frame_times(), log)
    scene.solver, scene.solver_options = "euler", {"dt": -1.0}
    with pytest.raises(ValueError, match="dt"):
        scene.frame_times()
