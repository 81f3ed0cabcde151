"""Nothing a user types ends in a traceback, a hang or a silently wrong file (issue 11).

The table runs the command line in-process over bad inputs: each is refused with exit status 2
and one stderr line that names the flag, before any solver runs, and leaves the folder as it
was (no new empty folder, no changed file). The other tests run tiny scenes: end times from
1e-3 s to 1e12 s at both field levels, output hygiene, labels and units, Scene.run, the README's
own-scene example.
"""

import json
import math
import os
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from folder_helpers import tree as _tree

from cases import cli
from cases.scenes import SCENES, column, hot_slab, hot_spot, make_model, monolayer, steel_spheres
from closures.walls import PeriodicBoundary, ThermalWall, AdiabaticWall
from continuum.errors import RunInterrupted
from continuum.io.files import read_csv
from continuum.scene import Scene, SceneParameterError
from continuum.steppers import default_solver

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture()
def workdir(tmp_path, monkeypatch):
    """A working folder with an earlier run's folder, a file, and damaged checkpoints."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("not a folder")
    (tmp_path / "earlier").mkdir()
    (tmp_path / "earlier" / "field_00000.vtu").write_text("an earlier run")
    good = {"data": np.zeros((64, 64)), "t": 0.0, "frame": 0, "rows": np.zeros((1, 6)),
            "fingerprint": "0123456789abcdef", "frame_times": np.linspace(0, 1, 40)}
    for name, write in {
        "garbage": lambda p: p.write_bytes(b"garbage, not a checkpoint"),
        "empty": lambda p: p.write_bytes(b""),
        "pickled": lambda p: np.savez(p, data=np.array([object()], dtype=object), t=0.0, frame=0,
                                      rows=np.zeros((1, 6)), fingerprint="x", frame_times=np.zeros(4)),
        "other": lambda p: np.savez(p, **good),
    }.items():
        (tmp_path / name).mkdir()
        write(tmp_path / name / "checkpoint.npz")
    np.savez(tmp_path / "truncated.npz", **good)
    (tmp_path / "truncated").mkdir()
    data = (tmp_path / "truncated.npz").read_bytes()
    (tmp_path / "truncated" / "checkpoint.npz").write_bytes(data[: len(data) // 2])
    (tmp_path / "truncated.npz").unlink()
    return tmp_path


# (command line after "run", text the one stderr line must hold: the flag, or what is wrong)
BAD = [
    (["hot_spot", "--frames", "1"], "--frames"),
    (["hot_spot", "--frames", "0"], "--frames"),
    (["hot_spot", "--frames", "1000000"], "--frames"),
    (["hot_spot", "--frames", "ten"], "--frames"),
    (["hot_spot", "--solver", "nonsense"], "--solver"),
    (["hot_spot", "--cells", "100000"], "--cells"),
    (["hot_spot", "--cells", "50.5"], "--cells"),
    (["hot_spot", "--cells", "3"], "--cells"),
    (["hot_spot", "--cells", "8"], "--cells"),  # too coarse for the 1 cm spot
    (["hot_spot", "--cells"], "--cells"),
    (["hot_spot", "--t-end", "0"], "--t-end"),
    (["hot_spot", "--t-end", "-1"], "--t-end"),
    (["hot_spot", "--t-end", "nan"], "--t-end"),
    (["hot_spot", "--t-end", "inf"], "--t-end"),
    (["hot_spot", "--output", ""], "--output"),
    (["hot_spot", "--output", "/sys/granular-cooling-test"], "--output"),
    (["hot_spot", "--output", "afile"], "--output"),
    (["hot_spot", "--output", "afile/below"], "--output"),
    (["hot_spot", "--output", "/sys/kernel", "--force"], "--output"),  # exists, not writable
    (["hot_spot", "--output", "earlier"], "--force"),  # not empty
    (["hot_spot", "--output", "missing", "--resume"], "--resume"),
    (["hot_spot", "--output", "garbage", "--resume"], "damaged"),
    (["hot_spot", "--output", "empty", "--resume"], "damaged"),
    (["hot_spot", "--output", "truncated", "--resume"], "damaged"),
    (["hot_spot", "--output", "pickled", "--resume"], "damaged"),
    (["hot_spot", "--output", "other", "--resume"], "another scene"),
    (["hot_spot", "--output", "earlier", "--force", "--resume"], "--resume"),
    (["hot_slab", "--e", "1.5"], "--e"),
    (["hot_slab", "--e", "0"], "--e"),
    (["column", "--theta0", "-1"], "--theta0"),
    (["column", "--theta-wall", "0"], "--theta-wall"),
    (["hot_spot", "--radial", "bogus"], "--radial"),
    (["hot_spot", "--conductivity", "lun"], "--conductivity"),
    (["column", "--conductivity", "enskog-disks"], "--conductivity"),
    (["hot_spot", "--amplitude", "-1"], "--amplitude"),
    (["hot_spot", "--width", "0"], "--width"),
    (["hot_spot", "--phi", "0.9"], "--phi"),
    (["box_3d", "--phi-bottom", "0.7"], "--phi-bottom"),
    (["steel_cell", "--e-w", "1.2"], "--e-w"),
    (["clustering_2d", "--seed", "-1"], "--seed"),
    (["clustering_2d", "--noise", "-0.1"], "--noise"),
    (["clustering_2d", "--level", "conduction", "--cells", "16"], "--level"),  # it starts moving
    (["hot_spot", "--model", "nonsense"], "--model"),
    (["hot_spot", "--model", "jenkins-zhang"], "--model"),  # e_eff > 1: heats
    (["hot_spot", "--restitution", "bogus"], "--restitution"),
    (["uniform_box", "--model", "jenkins-zhang"], "--restitution"),  # a constant-e fit with e(v)
    (["hot_spot", "--closure", "bogus"], "--closure"),
    (["hot_spot", "--model", "classical", "--closure", "exact"], "--closure"),
    (["hot_spot", "--level", "bogus"], "--level"),
    (["hot_spot", "--level", "homogeneous"], "--level"),
    (["hot_spot", "--dt", "0"], "--dt"),
    (["hot_spot", "--dt", "1"], "--dt"),  # hydro: above the acoustic limit
    (["hot_spot", "--level", "conduction", "--solver", "fused", "--dt", "1"], "--dt"),  # above fused's limit
    (["hot_spot", "--level", "conduction", "--dt", "1e4"], "--dt"),  # rkl2: above its 104 s at MAX_STAGES
    (["hot_spot", "--dt", "1e-9", "--t-end", "1e5"], "--dt"),  # 1e14 steps
    (["hot_spot", "--solver", "euler"], "--dt"),  # fixed steps need a dt
    (["hot_spot", "--adaptive"], "--adaptive"),  # hydro adapts anyway
    (["hot_spot", "--solver", "scipy", "--adaptive"], "--adaptive"),
    (["hot_spot", "--accuracy", "0"], "--accuracy"),
    (["hot_spot", "--accuracy", "2"], "--accuracy"),
    (["hot_spot", "--accuracy", "0.1", "--dt", "1e-4"], "--accuracy"),
    (["hot_spot", "--solver", "euler", "--dt", "1e-4", "--accuracy", "0.1"], "--accuracy"),
    (["hot_spot", "--decomposition", "2,1"], "--decomposition"),
    (["hot_spot", "--solver", "explicit_mpi", "--dt", "1e-5", "--decomposition", "x"], "--decomposition"),
    (["uniform_box", "--level", "homogeneous", "--field"], "--field"),
    (["uniform_box", "--output", "earlier", "--resume"], "--resume"),  # homogeneous: nothing to resume
    (["hot_spot", "--backend", "nonsense"], "--backend"),
    (["steel_cell", "--backend", "fenicsx"], "--backend"),  # periodic in y
    (["round_cell", "--dt", "0.01"], "--dt"),  # above the hydrodynamic level's acoustic limit: cannot be stable
    (["round_cell", "--dt", "1e-9"], "--dt"),  # 2e8 steps
    (["clustering_2d", "--backend", "fenicsx", "--level", "conduction"], "--backend"),
    (["round_cell", "--backend", "py-pde"], "--backend"),  # a disk: no py-pde grid
    (["round_cell", "--h", "0"], "--h"),
    (["round_cell", "--h", "0.03"], "--h"),  # h > radius
    (["round_cell", "--h", "1e-6"], "--h"),  # too many cells
    (["round_cell", "--radius", "-1"], "--radius"),
    (["round_cell", "--e-w", "0"], "--e-w"),
    (["round_cell", "--theta0", "0"], "--theta0"),
    (["round_cell", "--solver", "euler"], "--solver"),
    (["round_cell", "--adaptive"], "--adaptive"),
    (["round_cell", "--decomposition", "2,2"], "--decomposition"),
    (["round_cell", "--dt", "0"], "--dt"),
    (["round_cell", "--dt", "1e-9", "--t-end", "1e5"], "--dt"),  # 1e14 steps
    (["round_cell", "--accuracy", "0.1", "--dt", "1e-3"], "--accuracy"),
    (["round_cell", "--cells", "8"], "--cells"),  # a mesh scene has h, not cells
    (["cylinder_3d", "--height", "0.001"], "--h"),  # h > height
    (["cylinder_3d", "--theta-bottom", "-1"], "--theta-bottom"),
    (["round_cell", "--output", "earlier"], "--force"),
    (["hot_spot", "--bogus-flag", "1"], "--bogus-flag"),
    (["nowhere"], "no such scene 'nowhere'"),
    ([], "SCENE"),
    # a stepper that does not serve the scene's level (was an AttributeError / TypeError deep inside)
    (["hot_slab", "--level", "hydrodynamic", "--solver", "fused"], "--solver"),
    (["clustering_2d", "--solver", "fused"], "--solver"),
    (["hot_slab", "--level", "conduction", "--solver", "hydro"], "--solver"),
    (["hot_slab", "--solver", "milstein", "--dt", "0.005"], "--solver"),  # stochastic: not offered
    (["hot_slab", "--solver", "explicit", "--dt", "1e-5"], "--solver"),  # deprecated by py-pde: not offered
    (["uniform_box", "--solver", "fused", "--field"], "--solver"),  # forced field run: hydrodynamic level
]


def test_bad_input_table_is_large_enough():
    assert len(BAD) >= 40
    assert len({tuple(a) for a, _ in BAD}) == len(BAD)


@pytest.mark.parametrize("args,named", BAD, ids=[" ".join(a) or "(no scene)" for a, _ in BAD])
def test_bad_input_is_one_line_exit_2_nothing_written(args, named, workdir, capsys, monkeypatch):
    import pde

    def no_solver(*a, **k):
        raise AssertionError("a solver ran for a bad input")

    monkeypatch.setattr(pde.Controller, "run", no_solver)
    monkeypatch.setattr("continuum.scene.scene.cool", no_solver)
    before = _tree(workdir)
    code = cli.main(["run"] + args)
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1, err
    assert "Traceback" not in err and named in lines[0], lines[0]
    assert lines[0].startswith("granular-cooling")
    assert _tree(workdir) == before  # no new (empty) folder, no changed file


def test_a_bad_input_from_the_installed_command_is_one_line(tmp_path):
    """The real entry point (a separate process): one line, exit 2, no traceback."""
    out = subprocess.run([sys.executable, "-m", "cases.cli", "run", "hot_spot", "--cells", "100000",
                          "--output", str(tmp_path / "x")], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "argument --cells" in lines[0] and "memory" in lines[0], out.stderr
    assert not (tmp_path / "x").exists()


def test_ctrl_c_while_the_package_imports_is_one_line(tmp_path):
    """KeyboardInterrupt raised while py-pde is imported (as Ctrl-C would): exit 130, one line."""
    code = (
        "import sys\n"
        "class Interrupt:\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name == 'pde':\n"
        "            raise KeyboardInterrupt\n"
        "sys.meta_path.insert(0, Interrupt())\n"
        "from cases.cli import main\n"
        f"sys.exit(main(['run', 'hot_spot', '--output', {str(tmp_path / 'x')!r}]))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 130, out.stderr
    assert out.stderr.strip().splitlines() == ["granular-cooling: interrupted (Ctrl-C)"]
    assert not (tmp_path / "x").exists()


# -- the Python API ------------------------------------------------------------------------------
def _declared(**kw):
    base = dict(model=make_model(monolayer()), box=[(0.0, 0.05)] * 2, cells=[8, 8], walls=PeriodicBoundary(),
                phi=0.2, theta_t0=1e-3, t_end=1.0)
    return Scene(**(base | kw))


@pytest.mark.parametrize("kw,parameter,value", [
    ({"cells": [50.5, 8]}, "cells", "50.5"), ({"cells": [True, 8]}, "cells", "True"),
    ({"cells": [8]}, "cells", "[8]"), ({"box": [(0, -1.0)] * 2}, "box", "(0, -1.0)"),
    ({"t_end": 0.0}, "t_end", "0.0"), ({"t_end": math.inf}, "t_end", "inf"),
    ({"n_frames": 1}, "n_frames", "1"), ({"n_frames": 10 ** 6}, "n_frames", "1000000"),
    ({"n_frames": 2.5}, "n_frames", "2.5"), ({"solver": "bogus"}, "solver", "'bogus'"),
    ({"solver_options": {"dt": -1.0}}, "dt", "-1.0"), ({"level": "bogus"}, "level", "'bogus'"),
    ({"frame_spacing": "cubic"}, "frame_spacing", "'cubic'"), ({"name": ""}, "name", "''"),
    ({"cells": [100000, 100000]}, "cells", "[100000, 100000]"),
])
def test_bad_scene_declarations_name_parameter_range_and_value(kw, parameter, value):
    with pytest.raises(SceneParameterError) as info:
        _declared(**kw)
    assert info.value.parameter == parameter
    assert value in str(info.value) and parameter in str(info.value)


@pytest.mark.parametrize("kw,parameter,text", [
    ({"width": -1.0}, "width", "width must be a number in (0, inf) m, got -1.0"),
    ({"cells": 3}, "cells", "cells must be a whole number in [4, inf), got 3"),
    ({"phi": 0.9}, "phi", "phi must be a number in (0, 0.82), got 0.9"),
    ({"amplitude": math.nan}, "amplitude", "amplitude must be a number in [0, inf), got nan"),
    ({"level": "x"}, "level", "level must be one of homogeneous, conduction, hydrodynamic, got 'x'"),
    ({"model": "x"}, "model", "model must be one of"),
    ({"t_end": -1}, "t_end", "t_end must be a number in (0, inf) s, got -1"),
])
def test_scene_functions_check_their_declared_parameters(kw, parameter, text):
    with pytest.raises(SceneParameterError, match="^hot_spot: ") as info:
        hot_spot(**kw)
    assert info.value.parameter == parameter and text in str(info.value)


def test_a_changed_scene_is_checked_again_before_it_runs(tmp_path):
    scene = hot_slab(cells=16, t_end=1e-3, level="conduction")
    scene.n_frames = 1
    with pytest.raises(SceneParameterError, match=r"n_frames .* \[2, 1000\], got 1"):
        scene.run_field()
    with pytest.raises(ValueError, match="empty"):
        hot_slab(cells=16).run("")
    assert not list(tmp_path.iterdir())


def test_every_scene_parameter_is_a_flag_with_its_unit_in_help(capsys):
    for name, factory in SCENES.items():
        assert cli.main(["run", name, "--help"]) == 0
        text = " ".join(capsys.readouterr().out.split())
        for param, q in factory.quantities.items():
            assert "--" + param.replace("_", "-") in text, (name, param)
            if q.unit:
                assert f"[{q.unit}]" in text, (name, param)
    assert cli.main(["run", "hot_spot", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "--theta-bg THETA_BG background Theta_T0 [m^2/s^2], in [1e-20, 1e+10] (default: 0.00025)" in text


# -- end times -----------------------------------------------------------------------------------
@pytest.mark.parametrize("level", ["conduction", "hydrodynamic"])
@pytest.mark.parametrize("t_end", [1e-3, 1e5, 1e12])
def test_any_end_time_runs_to_its_last_frame(level, t_end):
    """py-pde's Controller had absolute time tolerances: t_end = 1e5 s dropped the last frame and
    1e12 s spun at frame 0 forever. Every frame is recorded at its time now."""
    scene = hot_slab(cells=16, t_end=t_end, level=level)
    scene.n_frames = 4
    res, _ = scene.run_field()
    assert res.info["solver"] == default_solver(level)
    np.testing.assert_allclose(res.t, scene.frame_times(), rtol=1e-12)
    assert res.t[-1] == pytest.approx(t_end, rel=1e-12) and res.info["t_final"] == pytest.approx(t_end, rel=1e-12)
    assert res.info["solver_info"]["dt"] > 0 and np.all(res.stats["theta_t_min_m2_s2"] > 0)
    assert res.stats["theta_t_mean_m2_s2"][-1] < res.stats["theta_t_mean_m2_s2"][0]


def test_the_command_line_writes_the_last_frame_at_t_end_1e5(tmp_path):
    out = tmp_path / "r"
    assert cli.main(["run", "hot_slab", "--cells", "16", "--t-end", "1e5", "--frames", "5", "--level", "conduction",
                     "--output", str(out), "--no-progress"]) == 0
    cols, _ = read_csv(out / "statistics.csv")
    assert cols["t_s"].size == 5 and cols["t_s"][-1] == 1e5
    assert (out / "field_00004.vtu").exists()


# -- options mean what they say --------------------------------------------------------------------
def test_closures_chosen_by_name_reach_the_model():
    """--radial and --conductivity select registry entries by name (closures.radial_distribution,
    closures.conductivity): the scene's g0 and its conductivity are the named closures."""
    from closures.radial_distribution import REGISTRY as RADIAL

    args = cli.build_parser().parse_args(["run", "column", "--radial", "carnahan-starling",
                                          "--conductivity", "lun"])
    scene = cli.make_scene(args)
    phi = 0.55  # above freezing the closures differ: Torquato's g0 diverges at packing, CS's at phi = 1
    assert scene.model.radial.g0(phi) == pytest.approx(RADIAL.create("carnahan-starling", 3).g0(phi), rel=1e-15)
    assert scene.model.radial.g0(phi) != pytest.approx(RADIAL.create("torquato", 3).g0(phi), rel=1e-3)
    assert scene.conductivity == "lun" and type(scene.build().conductivity).__name__ == "LunConductivity"
    assert type(scene.build_hydro().transport.conductivity).__name__ == "LunConductivity"
    default = cli.make_scene(cli.build_parser().parse_args(["run", "column"]))
    assert default.model.radial.g0(phi) == pytest.approx(RADIAL.create("torquato", 3).g0(phi), rel=1e-15)


def test_dt_and_accuracy_reach_the_solver(tmp_path):
    out = tmp_path / "fixed"
    assert cli.main(["run", "hot_slab", "--cells", "16", "--t-end", "0.02", "--frames", "3", "--dt", "1e-3",
                     "--output", str(out), "--no-progress"]) == 0
    run = json.loads((out / "params.json").read_text())["run"]["solver_info"]
    assert run["dt_adaptive"] is False and run["steps"] == 20  # a fixed step of 1 ms, not the adaptive one
    # to 0.5 s (0.4 Haff times): to 0.02 s every setting takes one DP5 step per frame
    out = tmp_path / "accurate"
    assert cli.main(["run", "hot_slab", "--cells", "16", "--t-end", "0.5", "--frames", "3", "--accuracy", "1e-6",
                     "--level", "conduction", "--output", str(out), "--no-progress"]) == 0
    info = json.loads((out / "params.json").read_text())["run"]["solver_info"]
    assert info["accuracy"] == 1e-6
    # and it changes the stepping: rkl2's default accuracy 1e-4 takes fewer steps than 1e-6 (measured 6 and 15)
    out = tmp_path / "default"
    assert cli.main(["run", "hot_slab", "--cells", "16", "--t-end", "0.5", "--frames", "3",
                     "--level", "conduction", "--output", str(out), "--no-progress"]) == 0
    assert info["steps"] > json.loads((out / "params.json").read_text())["run"]["solver_info"]["steps"]


def test_scene_parameters_from_the_command_line(tmp_path):
    out = tmp_path / "c"
    assert cli.main(["run", "column", "--cells", "8", "--t-end", "0.01", "--frames", "2", "--level", "conduction",
                     "--theta-wall", "5e-3", "--theta0", "2e-3", "--height", "0.02", "--output", str(out),
                     "--no-progress"]) == 0
    meta = json.loads((out / "params.json").read_text())
    assert meta["parameters"]["theta_wall"] == 5e-3 and meta["parameters"]["height"] == 0.02
    assert meta["box_m"] == [[0.0, 0.02]] and "ThermalWall" in meta["walls"] and "0.005" in meta["walls"]
    assert read_csv(out / "statistics.csv")[0]["theta_t_mean_m2_s2"][0] == pytest.approx(2e-3, rel=1e-12)


# -- output hygiene ------------------------------------------------------------------------------------
QUICK = ["--cells", "16", "--t-end", "0.01", "--level", "conduction", "--no-progress"]


def test_a_run_that_fails_before_its_first_frame_leaves_no_folder(tmp_path, capsys, monkeypatch):
    import pde

    from continuum.errors import SolverFailure

    def fails(*a, **k):
        raise SolverFailure("the field solver met garbage (test)")

    monkeypatch.setattr(pde.Controller, "run", fails)
    out = tmp_path / "new" / "run"
    assert cli.main(["run", "hot_slab", "--output", str(out)] + QUICK) == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines == ["granular-cooling: the field solver met garbage (test)"]
    assert not (tmp_path / "new").exists()


def test_a_run_that_fails_later_keeps_its_frames_and_says_so(tmp_path, capsys, monkeypatch):
    from continuum.errors import SolverFailure
    from continuum.run.loop import FieldRun

    frame = FieldRun.on_frame

    def fails_at_frame_2(self, state, t):
        if self.next_frame == 2:
            raise SolverFailure("phi reached random close packing (test)")
        frame(self, state, t)

    monkeypatch.setattr(FieldRun, "on_frame", fails_at_frame_2)
    out = tmp_path / "run"
    assert cli.main(["run", "hot_slab", "--output", str(out), "--frames", "4"] + QUICK) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"the frames before it are kept in {out}" in err[0]
    assert sorted(p.name for p in out.glob("field_*.vtu")) == ["field_00000.vtu", "field_00001.vtu"]


def test_resume_of_a_finished_run_keeps_its_files(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["run", "hot_slab", "--output", str(out), "--frames", "4"] + QUICK
    assert cli.main(args) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert json.loads(before["params.json"])["run"]["solver_info"]["steps"] > 0
    capsys.readouterr()
    assert cli.main(args + ["--resume"]) == 0
    assert "already complete" in capsys.readouterr().out
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_force_removes_the_earlier_runs_frames_and_says_so(tmp_path, capsys):
    out = tmp_path / "run"
    assert cli.main(["run", "hot_slab", "--output", str(out), "--frames", "6"] + QUICK) == 0
    (out / "mine.txt").write_text("a file of the user's")
    capsys.readouterr()
    assert cli.main(["run", "hot_slab", "--output", str(out), "--frames", "3", "--force"] + QUICK) == 0
    text = capsys.readouterr().out
    assert "--force: removed" in text and "6 field_*.vtu" in text
    assert sorted(p.name for p in out.glob("field_*.vtu")) == [f"field_{i:05d}.vtu" for i in range(3)]
    assert (out / "field.pvd").read_text().count("<DataSet") == 3
    assert (out / "mine.txt").exists()


@pytest.fixture()
def umask_022():
    old = os.umask(0o022)
    yield
    os.umask(old)


def test_resume_removes_orphans_restores_snapshots_and_equals_the_full_run(tmp_path, umask_022):
    full = hot_spot(cells=24, t_end=0.05, level="conduction").run(tmp_path / "full")
    with pytest.raises(RunInterrupted):
        hot_spot(cells=24, t_end=0.05, level="conduction").run(tmp_path / "cut", stop_after=25)
    orphan = tmp_path / "cut" / ".field_00025.vtu.k3j2h1g0.tmp"
    orphan.write_bytes(b"half a frame, killed")
    lines = []
    resumed = hot_spot(cells=24, t_end=0.05, level="conduction").run(tmp_path / "cut", resume=True, log=lines.append)
    assert not orphan.exists() and any("orphan" in line for line in lines)
    assert sorted(resumed.result.snapshots) == sorted(full.result.snapshots) and len(full.result.snapshots) == 5
    for t, snap in full.result.snapshots.items():
        np.testing.assert_array_equal(resumed.result.snapshots[t], snap)
    for k, v in full.result.stats.items():
        np.testing.assert_array_equal(resumed.result.stats[k], v)
    assert (tmp_path / "cut" / "snapshots.png").read_bytes() == (tmp_path / "full" / "snapshots.png").read_bytes()
    for p in (tmp_path / "cut").iterdir():
        assert stat.S_IMODE(p.stat().st_mode) == 0o644, p.name  # VTK frames too (mkstemp made them 0600)


def test_a_damaged_checkpoint_is_refused_without_pickle(tmp_path):
    hot_slab(cells=16, t_end=0.01, level="conduction").run(tmp_path / "r")
    ck = tmp_path / "r" / "checkpoint.npz"
    with np.load(ck, allow_pickle=False) as f:
        good = {k: f[k] for k in f.files}
    np.savez(ck, **{k: v for k, v in good.items() if k != "rows"})  # a checkpoint without its statistics
    with pytest.raises(ValueError, match=r"checkpoint.npz is damaged \(no rows\)"):
        hot_slab(cells=16, t_end=0.01, level="conduction").run(tmp_path / "r", resume=True)
    np.savez(ck, **(good | {"data": np.zeros(3)}))  # a state of another shape
    with pytest.raises(ValueError, match=r"damaged \(its state has shape \(3,\)"):
        hot_slab(cells=16, t_end=0.01, level="conduction").run(tmp_path / "r", resume=True)


# -- labels and units -----------------------------------------------------------------------------
@pytest.mark.parametrize("level", ["conduction", "hydrodynamic"])
def test_energy_of_a_1d_column_is_per_m2_and_holds_model_i_rotation(level, tmp_path):
    scene = column(cells=8, t_end=1e-3, phi=0.3, level=level)
    scene.n_frames = 2
    res, _ = scene.run_field()
    assert "energy_J" not in res.stats and "energy_J_per_m2" in res.stats
    m = scene.model
    p = m.particles
    assert p.dim == 3 and m.name == "Model I" and m.lam > 0
    # E = rho phi (N/2 Theta_T + N_r/2 q lam Theta_T) over the column's height, per m^2 of cross-section
    expected = p.density * 0.3 * (1.5 + 1.5 * p.q * m.lam) * 1e-3 * 0.05
    assert res.stats["energy_J_per_m2"][0] == pytest.approx(expected, rel=1e-12)
    assert res.stats["theta_r_mean_m2_s2"][0] == pytest.approx(p.q * m.lam * 1e-3, rel=1e-12)


@pytest.mark.parametrize("level", ["conduction", "hydrodynamic"])
def test_model_i_and_model_ii_energies_both_count_rotation(level):
    """A uniform periodic monolayer forced onto a field level: energy_J is (Theta_T + Theta_R/2) rho phi A
    for Model I (Theta_R = q lam Theta_T, implied) and Model II (Theta_R evolved, from equilibrium)."""
    model1 = make_model(monolayer(), "model-i", "constant")
    for model in (model1, make_model(monolayer(), "model-ii", "constant")):
        scene = Scene(model=model, box=[(0.0, 0.04)] * 2, cells=[4, 4], walls=PeriodicBoundary(), phi=0.2,
                      theta_t0=1e-3, t_end=1e-4, n_frames=2, level=level)
        res, _ = scene.run_field()
        p = model.particles
        theta_r = p.q * model1.lam * 1e-3  # Model II starts from Model I's equilibrium ratio
        assert res.stats["theta_r_mean_m2_s2"][0] == pytest.approx(theta_r, rel=1e-9)
        assert res.stats["energy_J"][0] == pytest.approx(p.density * 0.2 * (1e-3 + 0.5 * theta_r) * 0.04 ** 2,
                                                         rel=1e-9)


def test_progress_line_ends_once():
    import io

    from continuum.run.progress import ProgressLine

    buf = io.StringIO()
    line = ProgressLine(np.array([0.0, 1.0, 2.0]), stream=buf)
    for t in (0.0, 1.0, 2.0):
        line.handle(None, t)
    line.finalize()
    line.finalize()
    text = buf.getvalue()
    assert text.count("\n") == 1 and text.endswith("\n") and text.count("100.0 %") == 1


# -- Scene.run and the README ---------------------------------------------------------------------
def test_scene_run_writes_what_the_command_line_writes(tmp_path, capsys):
    assert cli.main(["run", "column", "--output", str(tmp_path / "cli"), "--frames", "3", "--cells", "8",
                     "--t-end", "0.01", "--phi", "0.3", "--level", "conduction", "--no-progress"]) == 0
    model = make_model(steel_spheres(), "model-i", "constant")
    scene = Scene(model=model, box=[(0.0, 0.05)], cells=[8], walls=[(ThermalWall(1e-2), AdiabaticWall())],
                  phi=0.3, theta_t0=1e-3, t_end=0.01, n_frames=3, level="conduction", frame_spacing="linear")
    run = scene.run(tmp_path / "api")
    assert run.level == "conduction" and scene.name == "scene"
    assert sorted(p.name for p in (tmp_path / "api").iterdir()) == sorted(p.name for p in (tmp_path / "cli").iterdir())
    a = read_csv(tmp_path / "api" / "statistics.csv")[0]
    b = read_csv(tmp_path / "cli" / "statistics.csv")[0]
    for k in b:
        np.testing.assert_array_equal(a[k], b[k])
    hom = Scene(model=model, box=[(0.0, 0.05)], cells=[4], walls=PeriodicBoundary(), phi=0.3, theta_t0=1e-3,
                t_end=0.01).run(tmp_path / "hom")
    assert hom.level == "homogeneous" and sorted(hom.files) == ["cooling.csv", "cooling.png", "params.json"]


def test_readme_own_scene_example_runs(tmp_path, monkeypatch):
    text = (ROOT / "README.md").read_text()
    section = text.split("### Your own scene", 1)[1]
    code = section.split("```python\n", 1)[1].split("```", 1)[0]
    assert len(code.strip().splitlines()) <= 15
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md", "exec"), {"print": lambda *a, **k: None})
    out = tmp_path / "output" / "my_scene"
    for f in ("field.pvd", "statistics.csv", "cooling.png", "snapshots.png", "params.json", "checkpoint.npz"):
        assert (out / f).exists(), f
    assert json.loads((out / "params.json").read_text())["level"] == "hydrodynamic"


# -- the figure cases share the output handling ------------------------------------------------------
def test_a_case_script_refuses_an_unwritable_folder_before_computing(tmp_path, capsys, monkeypatch):
    import cases.fig1_restitution as fig1
    from cases._common import cli as case_cli

    def no_computation(*a, **k):
        raise AssertionError("the case computed before checking its folder")

    monkeypatch.setattr(fig1, "produce", no_computation)
    with pytest.raises(SystemExit) as info:
        case_cli(lambda _argv: fig1.main(["--output", "/sys/kernel", "--force"]))
    err = capsys.readouterr().err.strip().splitlines()
    assert info.value.code == 2 and len(err) == 1 and "not writable" in err[0] and "--output" in err[0]


def test_a_failing_case_script_removes_the_folder_it_created(tmp_path, capsys, monkeypatch):
    import cases.fig1_restitution as fig1
    from cases._common import cli as case_cli
    from closures.errors import ComputationError

    def fails(params, out):
        raise ComputationError("no root of Gamma_R(lam) = 0 (test)")

    monkeypatch.setattr(fig1, "produce", fails)
    with pytest.raises(SystemExit) as info:
        case_cli(lambda _argv: fig1.main(["--output", str(tmp_path / "new" / "fig1")]))
    assert info.value.code == 1
    assert capsys.readouterr().err.strip().splitlines() == ["error: no root of Gamma_R(lam) = 0 (test)"]
    assert not (tmp_path / "new").exists()


def test_python_api_names_arguments_not_flags():
    """The Python API refuses what does not fit with the CLI's one line, naming Python arguments
    (solver='fused', level='conduction', backend='py-pde') where the CLI names flags."""
    from cases.scenes import make_model, monolayer, steel_cell
    from closures.walls import AdiabaticWall, PeriodicBoundary

    model = make_model(monolayer(), "model-ii", "velocity")
    with pytest.raises(SceneParameterError) as err:
        Scene(model=model, box=[(0.0, 0.08), (0.0, 0.04)], cells=[16, 8], walls=[AdiabaticWall(), PeriodicBoundary()],
              phi=lambda x, y: 0.2 + 0.05 * x, theta_t0=1e-3, t_end=0.1, solver="fused")
    msg = str(err.value)
    assert err.value.parameter == "solver" and "solver='fused'" in msg and "level='conduction'" in msg
    assert "--" not in msg and len(msg.splitlines()) == 1
    scene = steel_cell()
    scene.backend = "fenicsx"
    with pytest.raises(SceneParameterError) as err:
        scene.validate()
    msg = str(err.value)
    assert err.value.parameter == "backend" and "backend='fenicsx'" in msg and "periodic" in msg
    assert "backend='py-pde'" in msg and "--" not in msg
