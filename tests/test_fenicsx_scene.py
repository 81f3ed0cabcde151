"""Scenes on the FEniCSx backend (continuum.backends.fenicsx.bridge): output read back, resume, refusals.

Skipped without DOLFINx (except the test of the one-line error without it). Coarse meshes and few
frames: the forms' JIT compile (cached by FFCx) and gmsh are most of the cost.
"""

import json
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np
import pytest

from cases import cli
from cases.scenes import column, cylinder_3d, make_model, monolayer, round_cell, steel_spheres
from closures.walls import AdiabaticWall, JohnsonJacksonWall
from continuum.backends import fenicsx as fx
from continuum.equations.units import STATS_COLUMNS
from continuum.errors import RunInterrupted
from continuum.io.files import read_csv
from continuum.scene import Scene, SceneParameterError

ROOT = Path(__file__).resolve().parent.parent
needs_dolfinx = pytest.mark.skipif(not fx.available(), reason="DOLFINx is not installed (pip install "
                                   "\".[fenicsx]\", Python >= 3.12)")

# a coarse round cell: R = 2 cm, h = 5 mm (about 140 triangles), 4 frames over 0.04 s
SMALL = dict(h=0.005, t_end=0.04)


def _small_cell(**kw):
    s = round_cell(**(SMALL | {"level": "conduction"} | kw))
    s.n_frames = 4
    return s


def _pvd_files(folder):
    root = ET.parse(folder / "field.pvd").getroot()
    return [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]


@needs_dolfinx
def test_round_cell_output_reads_back(tmp_path):
    """Every frame is a .vtu meshio reads, listed by field.pvd with its time, with the py-pde
    side's array names as point data; statistics.csv has the py-pde side's columns; VTK's own XML
    reader (what ParaView uses) opens the frames; the rim is colder than the centre and the mean
    below the homogeneous cooling (the rim dissipates)."""
    scene = _small_cell()
    run = scene.run(tmp_path / "rc")
    out = run.out_dir
    assert run.level == "conduction"
    for name in ("field.pvd", "checkpoint.npz", "statistics.csv", "cooling.png", "snapshots.png", "params.json"):
        assert (out / name).is_file(), name
    entries = _pvd_files(out)
    assert [f for _, f in entries] == [f"field_{k:05d}.vtu" for k in range(4)]
    assert sorted(p.name for p in out.glob("field_*.vtu")) == [f for _, f in entries]
    np.testing.assert_allclose([t for t, _ in entries], scene.frame_times(), rtol=1e-12)
    cells = None
    for _, f in entries:
        m = meshio.read(out / f)
        assert set(m.point_data) == {"Theta_T_m2_s2", "phi"}
        assert [c.type for c in m.cells] == ["triangle"]
        assert np.all(m.point_data["Theta_T_m2_s2"] > 0)
        np.testing.assert_allclose(m.point_data["phi"], 0.2)
        cells = len(m.cells[0].data)
        # the nodes lie in the disk, the rim ones on the circle
        r = np.hypot(m.points[:, 0], m.points[:, 1])
        assert r.max() == pytest.approx(0.02, rel=1e-12) and np.all(r <= 0.02 * (1 + 1e-12))
    assert cells == run.result.info["cells"]
    stats = read_csv(out / "statistics.csv")[0]
    assert list(stats) == STATS_COLUMNS
    np.testing.assert_allclose(stats["t_s"], scene.frame_times(), rtol=1e-12)
    last = meshio.read(out / entries[-1][1]).point_data["Theta_T_m2_s2"]
    assert stats["theta_t_min_m2_s2"][-1] == pytest.approx(last.min(), rel=1e-12)
    assert stats["theta_t_max_m2_s2"][-1] == pytest.approx(last.max(), rel=1e-12)
    params = json.loads((out / "params.json").read_text())
    assert params["backend"] == "fenicsx" and params["mesh"].startswith("DiskMesh(") and params["cells"] is None
    assert params["run"]["steps"] > 0 and params["run"]["rejected"] == 0
    # physics: cooler at the rim; the rim's sink makes the mean cool faster than the homogeneous gas
    from continuum.scene.outputs import homogeneous_reference

    hom = homogeneous_reference(scene, run.result)
    assert stats["theta_t_min_m2_s2"][-1] < 0.98 * stats["theta_t_max_m2_s2"][-1]
    assert stats["theta_t_mean_m2_s2"][-1] < hom.theta_t[-1] * (1 - 1e-3)
    vtk = pytest.importorskip("vtk")
    for _, f in entries:
        reader = vtk.vtkXMLUnstructuredGridReader()
        reader.SetFileName(str(out / f))
        reader.Update()
        grid = reader.GetOutput()
        assert grid.GetNumberOfCells() == cells and grid.GetNumberOfPoints() == len(last)
        pd = grid.GetPointData()
        assert {pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())} == {"Theta_T_m2_s2", "phi"}


@needs_dolfinx
def test_statistics_columns_equal_the_py_pde_sides(tmp_path):
    """The same box scene (column, conduction level) on both backends: the same statistics.csv
    columns (energy per m^2 of cross-section for a 1D column of spheres), and mean Theta_T and
    energy that approach each other as the grid is refined (P1 nodes against finite volumes next
    to the hot thermal wall; measured 0.94 % at 40 cells, 0.36 % at 80)."""
    diff = []
    for cells in (40, 80):
        runs = {}
        for backend in ("py-pde", "fenicsx"):
            s = column(level="conduction", t_end=0.05, cells=cells)
            s.backend, s.n_frames = backend, 3
            runs[backend] = read_csv(s.run(tmp_path / f"{backend}_{cells}").out_dir / "statistics.csv")[0]
        assert list(runs["fenicsx"]) == list(runs["py-pde"])
        assert list(runs["fenicsx"])[-1] == "energy_J_per_m2"
        diff.append(max(np.max(np.abs(runs["fenicsx"][c] / runs["py-pde"][c] - 1))
                        for c in ("theta_t_mean_m2_s2", "energy_J_per_m2")))
    assert diff[1] < 0.6 * diff[0] and diff[1] < 5e-3, diff


@needs_dolfinx
def test_resume_is_bit_identical(tmp_path):
    """Interrupted after 2 frames and resumed: the statistics and the last frame equal the
    uninterrupted run bit for bit (BDF2's history is in the checkpoint)."""
    whole = _small_cell().run(tmp_path / "whole")
    with pytest.raises(RunInterrupted):
        _small_cell().run(tmp_path / "cut", stop_after=2)
    cut = tmp_path / "cut"
    assert (cut / "checkpoint.npz").exists() and not (cut / "field_00003.vtu").exists()
    with np.load(cut / "checkpoint.npz", allow_pickle=False) as ck:
        assert int(ck["frame"]) == 1 and ck["data"].shape[0] == 2 and ck["fenicsx_scalars"].shape == (4,)
    resumed = _small_cell().run(cut, resume=True)
    a, b = read_csv(tmp_path / "whole" / "statistics.csv")[0], read_csv(cut / "statistics.csv")[0]
    for col in a:
        np.testing.assert_array_equal(a[col], b[col])
    for k in range(4):
        x = meshio.read(tmp_path / "whole" / f"field_{k:05d}.vtu").point_data["Theta_T_m2_s2"]
        y = meshio.read(cut / f"field_{k:05d}.vtu").point_data["Theta_T_m2_s2"]
        np.testing.assert_array_equal(x, y)
    assert _pvd_files(cut) == _pvd_files(tmp_path / "whole")
    assert resumed.result.info["steps"] == whole.result.info["steps"]
    # a finished run resumed again is left as it is
    again = _small_cell().run(cut, resume=True)
    assert again.result.info.get("note") == "already complete"


@needs_dolfinx
def test_model_ii_resume_is_bit_identical(tmp_path):
    """Model II (Theta_R evolved at the nodes): interrupted and resumed equals the whole run bit for
    bit, Theta_R frames included (the checkpoint holds Theta_R^n and Theta_R^{n-1}; with only
    Theta_R^n, BDF2's Theta_R extrapolation restarts and the runs differ in the last digits)."""
    whole = _small_cell(model="model-ii").run(tmp_path / "whole")
    with pytest.raises(RunInterrupted):
        _small_cell(model="model-ii").run(tmp_path / "cut", stop_after=2)
    with np.load(tmp_path / "cut" / "checkpoint.npz", allow_pickle=False) as ck:
        assert ck["data"].shape[0] == 4
    _small_cell(model="model-ii").run(tmp_path / "cut", resume=True)
    a, b = read_csv(tmp_path / "whole" / "statistics.csv")[0], read_csv(tmp_path / "cut" / "statistics.csv")[0]
    assert np.all(a["theta_r_mean_m2_s2"] > 0) and a["theta_r_mean_m2_s2"][-1] < a["theta_r_mean_m2_s2"][0]
    for col in a:
        np.testing.assert_array_equal(a[col], b[col])
    for k in range(4):
        x = meshio.read(tmp_path / "whole" / f"field_{k:05d}.vtu").point_data
        y = meshio.read(tmp_path / "cut" / f"field_{k:05d}.vtu").point_data
        assert set(x) == set(y) and len(x) >= 3, sorted(x)  # Theta_T, phi and Theta_R
        for name in x:
            np.testing.assert_array_equal(x[name], y[name])
    assert whole.result.info["steps"] > 0


@needs_dolfinx
@pytest.mark.parametrize("damage", ["truncated", "no_scalars", "bad_scalars", "other_scene"])
def test_a_damaged_checkpoint_is_refused(tmp_path, damage):
    with pytest.raises(RunInterrupted):
        _small_cell().run(tmp_path / "cut", stop_after=2)
    ck = tmp_path / "cut" / "checkpoint.npz"
    if damage == "truncated":
        data = ck.read_bytes()
        ck.write_bytes(data[: len(data) // 2])
        scene = _small_cell()
    else:
        with np.load(ck, allow_pickle=False) as f:
            arrays = {k: np.array(f[k]) for k in f.files}
        if damage == "no_scalars":
            del arrays["fenicsx_scalars"]
        elif damage == "bad_scalars":
            arrays["fenicsx_scalars"] = np.array([np.nan, 1.0, 0.0, 1.0])
        np.savez(ck, **arrays)
        scene = _small_cell(e_w=0.8) if damage == "other_scene" else _small_cell()
    with pytest.raises(ValueError, match="another scene" if damage == "other_scene" else "damaged"):
        scene.run(tmp_path / "cut", resume=True)


@needs_dolfinx
def test_a_long_run_takes_logarithmically_many_steps():
    """The default (adaptive) step grows as the gas cools: 1000 s (5000 initial Haff times, Theta
    falls by more than 1e6) with two frames 500 s apart takes a few thousand steps (measured 2695:
    each step changes Theta by about the same fraction, some 0.5 %, at the backend's default accuracy), not the
    1e8 of the first step."""
    from continuum.backends.fenicsx import DEFAULT_ACCURACY

    s = round_cell(h=0.005, t_end=1000.0, level="conduction")
    s.n_frames = 3
    s.solver_options = {"accuracy": DEFAULT_ACCURACY}  # the backend's default (the scene sets 1e-3)
    res, _ = s.run_field()
    assert 1000 < res.info["steps"] < 5000, res.info
    assert res.info["dt_largest_s"] > 1e3 * res.info["dt_smallest_s"]
    th = res.stats["theta_t_mean_m2_s2"]
    assert np.all(np.diff(th) < 0) and th[-1] < 1e-6 * th[0]
    assert np.all(res.stats["theta_t_min_m2_s2"] > 0)


@needs_dolfinx
def test_output_folder_hygiene(tmp_path):
    """A non-empty folder is refused without force; force removes the earlier run's frames first."""
    folder = tmp_path / "rc"
    folder.mkdir()
    (folder / "field_00009.vtu").write_text("an earlier run")
    with pytest.raises(FileExistsError, match="--force"):
        _small_cell().run(folder)
    assert sorted(p.name for p in folder.iterdir()) == ["field_00009.vtu"]
    _small_cell().run(folder, force=True)
    assert not (folder / "field_00009.vtu").exists() and (folder / "field_00003.vtu").exists()


@needs_dolfinx
def test_cylinder_3d_runs_and_the_bottom_heats(tmp_path):
    """The cylinder: tetrahedra in the frames, the thermal bottom keeps its layer at theta_bottom
    while the bulk cools (max Theta_T = theta_bottom, mean below it)."""
    s = cylinder_3d(h=0.01, t_end=0.04, level="conduction")
    s.n_frames = 3
    run = s.run(tmp_path / "cy")
    m = meshio.read(run.out_dir / "field_00002.vtu")
    assert [c.type for c in m.cells] == ["tetra"]
    th = m.point_data["Theta_T_m2_s2"]
    bottom = np.abs(m.points[:, 2]) < 1e-12
    np.testing.assert_allclose(th[bottom], 2.5e-3, rtol=1e-12)
    assert th[~bottom].max() < 2.5e-3 and run.result.stats["theta_t_mean_m2_s2"][-1] < 0.9 * 2.5e-3
    assert (run.out_dir / "snapshots.png").stat().st_size > 0


@needs_dolfinx
def test_the_command_line_runs_round_cell(tmp_path, capsys):
    code = cli.main(["run", "round_cell", "--h", "0.005", "--t-end", "0.02", "--frames", "3", "--level", "conduction",
                     "--output", str(tmp_path / "cli"), "--no-progress"])
    out = capsys.readouterr().out
    assert code == 0
    assert "level conduction" in out and "solver fenicsx" in out and "sound travels" in out
    code = cli.main(["run", "round_cell", "--h", "0.005", "--t-end", "0.02", "--frames", "3",
                     "--output", str(tmp_path / "hydro"), "--no-progress"])
    out = capsys.readouterr().out
    assert code == 0
    assert "level hydrodynamic (the scene is inhomogeneous" in out and "finite volumes" in out
    assert "sound travels" not in out
    assert sorted(p.name for p in (tmp_path / "cli").glob("field_*.vtu")) == [f"field_{k:05d}.vtu" for k in range(3)]


@needs_dolfinx
def test_mesh_scene_declarations_are_checked():
    from continuum.backends.fenicsx.meshes import DiskMesh

    base = dict(model=make_model(monolayer()), box=None, cells=None, walls=JohnsonJacksonWall(0.9), phi=0.2,
                theta_t0=1e-3, t_end=0.1, level="conduction", mesh=DiskMesh(0.02, 0.005))
    assert list(Scene(**base).walls) == ["rim"]
    for kw, parameter in (({"walls": {"side": AdiabaticWall()}}, "walls"),
                          ({"backend": "py-pde"}, "backend"),
                          ({"cells": [8, 8]}, "cells"),
                          ({"mesh": "disk"}, "mesh"),
                          ({"model": make_model(steel_spheres())}, "mesh"),
                          ({"min_feature": 0.004}, "h")):
        with pytest.raises(SceneParameterError) as err:
            Scene(**(base | kw))
        assert err.value.parameter == parameter, (kw, err.value)
    # uniform with an adiabatic rim: homogeneous (nothing flows), with the ODE
    s = Scene(**(base | {"walls": AdiabaticWall(), "level": None}))
    assert s.level_choice()[0] == "homogeneous"


def test_without_dolfinx_the_error_is_one_line_saying_how_to_install(tmp_path):
    code = ("import sys; sys.modules['dolfinx'] = None; sys.modules['dolfinx_solver'] = None\n"
            "from cases.cli import main\n"
            f"sys.exit(main(['run', 'round_cell', '--output', {str(tmp_path / 'x')!r}]))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "--backend" in lines[0] and 'pip install ".[fenicsx]"' in lines[0], out.stderr
    assert "Python >= 3.12" in lines[0]
    assert not (tmp_path / "x").exists()
