"""The run command and the Python API on the surfaces of issue 29: no hang, no traceback, Ctrl-C.

What could be false and is checked:

* every input of the table ends in one stderr line naming its flag, exit status 2, the folder
  as it was, within a bound (a box below a grain or a mean free path, a cell below a hundredth of
  a grain, a feature between two cell centres, an accuracy whose steps cannot reach t_end, an
  elastic gas whose default end time is infinite);
* the Python API names its argument for shapes and types the grid cannot take;
* a flow the grid cannot resolve (16^2 cells at Mach 5, Mach 100) stops with one line that says
  where and why (a collapsing step), not a hang;
* the hydrodynamic loop cut into calls of any length takes exactly the steps of one call (its
  state carried), so the wall-time budget of a call never changes a result;
* a compiled loop run through ``interruptible`` yields to Ctrl-C within a fraction of a second;
* SIGINT to a run exits 130 with one line, the last frame's checkpoint and the INCOMPLETE.txt
  marker; ``--resume`` then reproduces the uninterrupted run bit for bit and removes the marker;
* a long run says so once, with its expected wall time;
* the random initial velocity of the clustering scenes is the same at every evaluation.
"""

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from folder_helpers import tree as _tree

from cases import cli
from cases.scenes import SCENES, clustering_2d, hot_slab
from closures.walls import PeriodicBoundary
from continuum.scene import Scene, SceneParameterError

ROOT = Path(__file__).resolve().parent.parent

# (command line after "run", the text the one stderr line must hold)
REFUSED = [
    (["clustering_2d", "--length", "1e-9"], "--length"),  # a box smaller than a grain
    (["hot_slab", "--mean-free-paths", "1e-3"], "--mean-free-paths"),  # and below a mean free path
    (["hot_slab", "--phi", "0.001", "--mean-free-paths", "0.5"], "--mean-free-paths"),  # Knudsen number 2
    (["column", "--cells", "20000"], "--cells"),  # cells of 1/800 of a grain
    (["hot_slab", "--cells", "4"], "--cells"),  # the slab would fall between the cell centres
    (["hot_slab", "--cells", "7"], "--cells"),
    (["hot_slab", "--accuracy", "1e-9"], "--accuracy"),  # 3e9 steps
    (["hot_slab", "--e", "1"], "--e"),  # elastic: the default t_end is infinite
    (["clustering_2d", "--length", "0.001"], "--length"),  # half a grain
    (["hot_slab", "--t-end", "1e-12"], "--t-end"),  # below the controller's time resolution (ended after 1 frame)
    (["hot_slab", "--theta-cold", "1e300"], "--theta-cold"),  # blamed --t-end (a Haff time of 0)
    (["hot_slab", "--theta-cold", "1e-300"], "--theta-cold"),  # blamed --e (a Haff time of inf)
    (["hot_spot", "--level", "conduction", "--solver", "scipy", "--accuracy", "1e-14"], "--accuracy"),  # scipy warned
    (["round_cell", "--dt", "1e-9"], "--dt"),  # 2e8 Newton solves (ran for days)
    (["round_cell", "--accuracy", "1e-12"], "--accuracy"),  # the error control cannot meet it (hung)
]


@pytest.mark.parametrize("args,named", REFUSED, ids=[" ".join(a) for a, _ in REFUSED])
def test_refused_up_front_one_line_exit_2(args, named, tmp_path, monkeypatch, capsys):
    if args[0] in ("round_cell", "cylinder_3d"):
        from continuum.backends import fenicsx

        if not fenicsx.available():
            pytest.skip("DOLFINx is not installed")
    monkeypatch.chdir(tmp_path)
    before = _tree(tmp_path)
    start = time.perf_counter()
    code = cli.main(["run"] + args + ["--no-progress"])
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and "Traceback" not in err, err
    assert f"argument {named}" in lines[0], lines[0]
    assert _tree(tmp_path) == before  # no output folder left
    assert time.perf_counter() - start < 120  # a bound, not a speed claim


def _box(**kw):
    base = dict(model=SCENES["uniform_box"]().model, box=[(0.0, 0.1), (0.0, 0.1)], cells=[16, 16],
                walls=PeriodicBoundary(), phi=0.1, theta_t0=1e-3, t_end=1.0)
    base.update(kw)
    return Scene(**base)


@pytest.mark.parametrize("kw,name", [
    (dict(model=None), "model"),
    (dict(model="model-ii"), "model"),
    (dict(velocity0=lambda x, y: np.zeros((1,) + x.shape), level="hydrodynamic"), "velocity0"),
    (dict(velocity0=lambda x, y: np.zeros(x.shape), level="hydrodynamic"), "velocity0"),
    (dict(velocity0=np.zeros((2, 3, 3)), level="hydrodynamic"), "velocity0"),
    (dict(velocity0=[1.0, 2.0, 3.0], level="hydrodynamic"), "velocity0"),
    (dict(theta_t0=lambda x, y: np.ones(5)), "theta_t0"),
    (dict(phi=lambda x, y: np.full((3, 3), 0.1)), "phi"),
    (dict(box=[(0.0, 1e-9), (0.0, 1e-9)]), "box"),
    (dict(cells=[8, 8], theta_t0=lambda x, y: 1e-3 * np.where(np.abs(x - 0.05) < 0.004, 4.0, 1.0)), "cells"),
    (dict(phi=0.9), "phi"),
    (dict(phi=lambda x, y: -x), "phi"),
    (dict(phi=lambda x, y: x * np.nan), "phi"),
    (dict(theta_t0=float("nan")), "theta_t0"),
    (dict(theta_t0="hot"), "theta_t0"),
    (dict(theta_r0=-1.0), "theta_r0"),
    (dict(theta_r0="cold"), "theta_r0"),
    (dict(velocity0=float("nan"), level="hydrodynamic"), "velocity0"),
    (dict(velocity0="fast", level="hydrodynamic"), "velocity0"),
    (dict(velocity0=lambda x, y: np.full((2,) + x.shape, np.inf), level="hydrodynamic"), "velocity0"),
    (dict(transport="bogus", level="hydrodynamic"), "transport"),
])
def test_python_api_names_the_argument(kw, name):
    with pytest.raises(SceneParameterError) as info:
        sc = _box(**kw)
        sc.build_hydro() if sc.level == "hydrodynamic" else sc.build()
    assert info.value.parameter == name, str(info.value)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("args", [["clustering_2d", "--cells", "16", "--noise", "5"],
                                  ["clustering_2d", "--cells", "32", "--noise", "100"]],
                         ids=["16 cells at Mach 5", "Mach 100"])
def test_an_unresolved_flow_stops_with_its_reason(args, tmp_path, capsys):
    """A step that leaves the fluid range however short it is (MIN_SHRINK of its limits) ends the
    run with the cell, its phi and Theta_T and the remedy: one line, exit 1, the frames kept."""
    out = tmp_path / "run"
    start = time.perf_counter()
    code = cli.main(["run"] + args + ["--output", str(out), "--no-progress"])
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert code == 1, err
    assert len(lines) == 1 and "Traceback" not in err
    assert "collapsed" in lines[0] and "cell (" in lines[0] and "use more cells" in lines[0], lines[0]
    assert (out / "checkpoint.npz").exists()  # the frames before it are kept
    assert time.perf_counter() - start < 240  # a bound: before, this ran on for hours


def test_hydro_loop_in_calls_takes_the_steps_of_one_call():
    """advance_from cut into calls of 1, 2, 3, ... steps, its state carried, equals one call bit
    for bit (state, time, step and rejection counts, dissipated energy)."""
    from continuum.discretisation import hydro_kernels as hk

    sc = clustering_2d(cells=16, noise=2.0, t_end=0.5)
    pr = sc.build_hydro()
    args = (0.0, 0.4, 0.8, 0.05, 0.0)

    def call(U, t, t_end, budget, carry):
        return hk.advance_from(U, t, t_end, *args, budget, pr.nd, pr.ncomp, pr.rot, float(pr.n_dof), pr.rho,
                               pr.packing, pr.h, pr.g, pr.n, pr.periodic, True, pr.transport_args, pr.sink,
                               pr.wall_args, carry)

    data = pr.conserved(*[np.asarray(a) for a in _primitive0(sc, pr)])
    U1 = pr.padded(data)
    one = call(U1, 0.0, 0.3, 10 ** 9, np.zeros(hk.CARRY))
    assert one[4] == hk.OK and one[1] > 30
    U2 = pr.padded(data)
    carry = np.zeros(hk.CARRY)
    t, steps, rejected, k = 0.0, 0, 0, 0
    while True:
        k = k % 5 + 1
        out = call(U2, t, 0.3, k, carry)
        t, steps, rejected = out[0], steps + out[1], rejected + out[2]
        if out[4] != hk.MAX_STEPS:
            break
    assert out[4] == hk.OK
    assert t == one[0] and steps == one[1] and rejected == one[2]
    assert np.array_equal(U1, U2)
    assert out[3] == one[3]  # the segment's removed energy, summed in the same order


def _primitive0(sc, pr):
    grid = sc.grid()
    phi, th, _ = sc.fields(grid)
    return pr.rho * phi, sc.velocity(grid), th, pr.theta_r0


def test_clustering_velocity_is_the_same_at_every_evaluation():
    sc = clustering_2d(cells=16, noise=1.0)
    g = sc.grid()
    assert np.array_equal(sc.velocity(g), sc.velocity(g))


def test_interruptible_loop_yields_to_ctrl_c():
    """A compiled loop that releases the GIL, run through interruptible, is left within 0.5 s of
    SIGINT (the signal raises KeyboardInterrupt in the waiting main thread)."""
    import numba

    from continuum.steppers.base import interruptible

    @numba.njit(nogil=True)
    def spin(n):
        s = 0.0
        for i in range(n):
            s += np.sin(i * 1e-9)
        return s

    spin(10)
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        interruptible(spin, 10 ** 11)  # minutes of work
    assert time.perf_counter() - start < 0.3 + 0.5
    timer.cancel()


def test_a_long_run_says_so(monkeypatch, tmp_path):
    import continuum.run.loop as loop

    monkeypatch.setattr(loop, "ESTIMATE_AFTER_S", 0.0)
    monkeypatch.setattr(loop, "LONG_RUN_S", 0.0)
    lines = []
    hot_slab(cells=64, t_end=0.05).run(tmp_path / "run", log=lines.append)
    said = [line for line in lines if "a long run" in line]
    assert len(said) == 1 and "more to t_end = 0.05 s" in said[0], lines


def _sigint_after_first_frame(cmd, out, cwd):
    """Start ``cmd``, send SIGINT once frame 1 is written; (exit status, stderr, seconds from the
    signal to the stderr line that reports it, seconds to the exit)."""
    p = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 240
    while not (out / "field_00001.vtu").exists():
        assert p.poll() is None and time.time() < deadline, p.communicate()
        time.sleep(0.05)
    time.sleep(0.5)
    sent = time.perf_counter()
    p.send_signal(signal.SIGINT)
    first = p.stderr.readline()
    reported = time.perf_counter() - sent
    rest = p.communicate(timeout=60)[1]
    return p.returncode, first + rest, reported, time.perf_counter() - sent


@pytest.mark.parametrize("scene,extra", [
    ("hot_slab", ["--cells", "512", "--frames", "4"]),  # the hydrodynamic level (chunked loop)
    ("hot_spot", ["--level", "conduction", "--cells", "192", "--frames", "4", "--solver", "fused"]),  # worker thread
    ("hot_spot", ["--level", "conduction", "--cells", "256", "--frames", "4"]),  # rkl2, the conduction default
    ("hot_spot", ["--level", "conduction", "--cells", "128", "--solver", "runge-kutta", "--dt", "2e-4",
                  "--t-end", "0.25", "--frames", "4"]),  # py-pde's compiled fixed stepper, its calls cut at whole steps
], ids=["hydro", "fused", "rkl2", "py-pde"])
def test_sigint_exits_130_and_resume_is_bit_identical(scene, extra, tmp_path):
    run = [sys.executable, "-m", "cases.cli", "run", scene, *extra, "--no-progress", "--output"]
    code, err, reported, ended = _sigint_after_first_frame(run + [str(tmp_path / "a")], tmp_path / "a", ROOT)
    lines = err.strip().splitlines()
    assert code == 130, err
    assert len(lines) == 1 and "interrupted" in lines[0] and "Traceback" not in err, err
    assert reported < 1.0, reported  # honoured within a second (the compiled loops return or yield)
    assert ended < 10.0, ended  # then the interpreter's shutdown (about 0.5 s on an idle machine)
    assert (tmp_path / "a" / "checkpoint.npz").exists()
    assert (tmp_path / "a" / "INCOMPLETE.txt").exists()  # the marker of an unfinished run
    done = subprocess.run(run + [str(tmp_path / "a"), "--resume"], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert not (tmp_path / "a" / "INCOMPLETE.txt").exists()
    whole = subprocess.run(run + [str(tmp_path / "b")], cwd=ROOT, capture_output=True, text=True)
    assert whole.returncode == 0, whole.stderr
    assert (tmp_path / "a" / "statistics.csv").read_bytes() == (tmp_path / "b" / "statistics.csv").read_bytes()
    last = sorted((tmp_path / "b").glob("field_*.vtu"))[-1].name
    assert (tmp_path / "a" / last).read_bytes() == (tmp_path / "b" / last).read_bytes()


@pytest.mark.parametrize("mpi", [False, True], ids=["adaptive", "explicit_mpi"])
def test_sigint_in_pypde_adaptive_and_mpi_runs(mpi, tmp_path):
    """py-pde's adaptive stepper and its MPI stepper (two ranks) honour Ctrl-C within a second:
    their calls are cut and the ranks agree on the interrupt (one line, exit 130, the checkpoint
    and the marker kept, no rank stopping alone); the resumed run completes. (An adaptive
    stepper restarts its step size on a resume, so it agrees to its tolerance, not bit for bit.)"""
    extra = ["--level", "conduction", "--cells", "128", "--t-end", "1", "--frames", "4"]
    if mpi:
        from test_mpi import _mpi_command

        launch = _mpi_command(2)
        extra = ["--level", "conduction", "--cells", "256", "--solver", "explicit_mpi", "--dt", "8e-6",
                 "--t-end", "0.012", "--frames", "4"]
    else:
        launch = []
        extra += ["--solver", "runge-kutta", "--adaptive"]
    run = [*launch, sys.executable, "-m", "cases.cli", "run", "hot_spot", *extra, "--no-progress", "--output",
           str(tmp_path / "a")]
    code, err, reported, ended = _sigint_after_first_frame(run, tmp_path / "a", ROOT)
    assert code == 130, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "interrupted at frame" in lines[0] and "rank" not in err, err
    assert reported < 1.0, reported
    assert (tmp_path / "a" / "checkpoint.npz").exists() and (tmp_path / "a" / "INCOMPLETE.txt").exists()
    done = subprocess.run(run + ["--resume"], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert not (tmp_path / "a" / "INCOMPLETE.txt").exists()


def test_cut_calls_take_the_steps_of_one_call():
    """py-pde's fixed stepper cut for Ctrl-C (continuum.backends.pypde._cut_calls) gives the state
    of one uncut call bit for bit; its adaptive stepper cut the same way twice gives the same
    state twice, within its tolerance of the uncut call."""
    import pde

    from continuum.backends.pypde import _cut_calls
    from continuum.steppers.base import SigintFlag

    eq, state0 = SCENES["hot_spot"](cells=32, level="conduction").field_pde()
    th = float(state0.data.max())
    dt = 0.5 / eq.explicit_rate_bound(th)

    def advance(cut, **opts):
        solver = pde.solvers.RungeKuttaSolver(eq, backend="numpy", **opts)  # no compile per solver
        state = state0.copy()
        step = solver.make_stepper(state, dt)
        if cut:
            step = _cut_calls(solver, step, 32 * 32 * 50, SigintFlag())  # 4 steps per call
        t = step(state, 0.0, 203 * dt)
        return state.data, t, solver.info["steps"]

    whole, t_whole, n_whole = advance(False)
    cut, t_cut, n_cut = advance(True)
    assert n_whole == n_cut == 203 and np.array_equal(whole, cut)
    assert abs(t_cut - t_whole) <= 1e-12 * t_whole
    tol = 1e-6 * th
    a = advance(False, adaptive=True, tolerance=tol)[0]
    b, c = advance(True, adaptive=True, tolerance=tol)[0], advance(True, adaptive=True, tolerance=tol)[0]
    assert np.array_equal(b, c)
    assert 0 < np.max(np.abs(b - a)) < 100 * tol
