"""The field solver under MPI (py-pde's ``explicit_mpi``) equals the serial run (docs/mpi.md).

Each test starts ``mpirun -n 2`` in a subprocess. This file is also the worker those
processes run (``python tests/test_mpi.py OUT.npz RUN_DIR``): every rank builds the same scenes,
py-pde splits the grid, rank 0 runs the trackers and saves the gathered result. The
serial reference is computed in the test process with py-pde's fixed-step ``euler``,
the same dt and the same number of steps; explicit_mpi is forward Euler too, so the two
must agree to round-off.

Skipped (with the reason) where mpirun, mpi4py or numba-mpi is missing; the ``mpi`` extra
(``pip install ".[mpi]"``, part of ``.[test]``) installs all three from wheels (MPICH).
"""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
CASES = ("hot_spot", "steel_cell", "steel_cell_across")
#: the hydrodynamic level (continuum.discretisation.hydro_mpi): a 1D periodic slab cut in two, and the
#: Johnson-Jackson cell cut across its walls (each rank holds one wall and one halo side)
HYDRO_CASES = ("hot_slab", "steel_cell_hydro")
HYDRO_STEPS = (0, 20, 60)
STEPS = (0, 7, 40, 100)  # frame times as multiples of dt: every segment is a whole number of steps


def _scene(case):
    """(scene, decomposition) of a small test case; built identically on every rank."""
    from cases.scenes import SCENES

    if case == "hot_spot":  # periodic, Model I, py-pde's automatic decomposition
        return SCENES["hot_spot"](cells=32, level="conduction"), "auto"
    if case in ("steel_cell", "steel_cell_across"):
        # Model II (a FieldCollection), Johnson-Jackson walls at x = 0 and lx, periodic in y;
        # phi varies along the walls, so each wall has a Robin coefficient per cell, and the
        # grid is cut along y, so each wall is split between the two ranks.
        lx, ly = 0.1, 0.025
        phi = lambda x, y: 0.3 + 0.1 * np.sin(2 * np.pi * y / ly) + 0.05 * np.cos(2 * np.pi * x / lx)  # noqa: E731
        # "across": cut along x instead, so each rank holds one wall and one halo face of that axis
        return SCENES["steel_cell"](cells=32, phi=phi, level="conduction"), ([1, 2] if case == "steel_cell" else [2, 1])
    raise ValueError(case)


def _run(case, solver):
    """Run ``case`` with ``solver`` through FieldRun (trackers, frames, gathered final field)."""
    from continuum.run.loop import FieldRun

    scene, decomposition = _scene(case)
    eq, state = scene.field_pde()
    th = state[0].data if eq.rotating else state.data
    dt = 0.8 / eq.explicit_rate_bound(float(th.max()))  # 0.4 of forward Euler's limit
    opts = {"dt": dt}
    if solver == "explicit_mpi":
        opts["decomposition"] = decomposition
    run = FieldRun(eq, state, dt * np.array(STEPS, float), solver=solver, solver_options=opts)
    return eq, state, run.run()


def _hydro_run(case, solver):
    """A hydrodynamic case with fixed-step forward Euler (serial "euler" or "explicit_mpi")."""
    from cases.scenes import SCENES
    from continuum.run.loop import FieldRun

    if case == "hot_slab":
        scene, decomposition, dt = SCENES["hot_slab"](cells=32), "auto", 2e-3
    else:
        scene, decomposition, dt = SCENES["steel_cell"](cells=24, level="hydrodynamic"), [2, 1], 2e-3
    eq, state = scene.field_pde()
    opts = {"dt": dt, "backend": "numba" if solver == "euler" else "numba_mpi"}
    if solver == "explicit_mpi":
        opts["decomposition"] = decomposition
    run = FieldRun(eq, state, dt * np.array(HYDRO_STEPS, float), solver=solver, solver_options=opts)
    return eq, state, run.run()


def _pack(res):
    out = {"final": None if res.final is None else res.final.data,
           "info": np.array(json.dumps(res.info))}
    out.update({f"stat_{k}": v for k, v in res.stats.items()})
    out.update({f"snap_{i}": v for i, v in enumerate(res.snapshots.values())})
    return out


#: the command line under mpirun (test_cli_under_mpirun), run by the same ranks after the cases
CLI_ARGS = ["run", "hot_spot", "--level", "conduction", "--solver", "explicit_mpi", "--dt", "5e-6", "--cells", "32",
            "--t-end", "0.002", "--frames", "4", "--no-progress"]


def _worker(path, cli_out):
    from mpi4py import MPI

    from cases import cli

    data = {}
    for case in CASES + HYDRO_CASES:
        _, _, res = (_run if case in CASES else _hydro_run)(case, "explicit_mpi")
        if MPI.COMM_WORLD.rank == 0:
            data.update({f"{case}/{k}": v for k, v in _pack(res).items()})
        else:
            assert res.final is None  # only rank 0 holds the gathered field
    if MPI.COMM_WORLD.rank == 0:
        np.savez(path, **data)
    # one mpirun for both tests: the ranks' start-up and compilation are paid once
    assert cli.main(CLI_ARGS + ["--output", cli_out]) == 0


if __name__ == "__main__":  # a rank of the mpirun started by the tests
    sys.path.insert(0, str(REPO))
    _worker(sys.argv[1], sys.argv[2])
    sys.exit(0)


import pytest  # noqa: E402  (not needed by the worker)


def _mpi_command(n):
    """The launcher command for ``n`` local processes, or skip with the reason."""
    missing = [m for m in ("mpi4py", "numba_mpi") if importlib.util.find_spec(m) is None]
    # the launcher of the MPI that mpi4py loads: the mpich wheel puts it beside the interpreter,
    # and a system Open MPI launcher on PATH would start ranks that cannot talk to each other
    beside = Path(sys.executable).parent / "mpirun"
    launcher = str(beside) if beside.exists() else (shutil.which("mpirun") or shutil.which("mpiexec"))
    if launcher is None:
        pytest.skip('MPI is not installed (no mpirun/mpiexec): pip install ".[mpi]"')
    if missing:
        pytest.skip(f'MPI runs need the Python packages {missing}: pip install ".[mpi]"')
    version = subprocess.run([launcher, "--version"], capture_output=True, text=True).stdout
    cmd = [launcher, "-n", str(n)]
    if "Open MPI" in version or "OpenRTE" in version:
        cmd += ["--oversubscribe"] + (["--allow-run-as-root"] if os.geteuid() == 0 else [])
    return cmd


def _env():
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""),
               OMP_WAIT_POLICY="passive")
    return env


def _check(proc, timeout=600):
    out, err = proc.communicate(timeout=timeout)
    assert proc.returncode == 0, f"mpirun failed ({proc.returncode}):\n{out}\n{err[-4000:]}"
    return out, err


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(a)))


@pytest.fixture(scope="module")
def two_ranks(tmp_path_factory):
    """(stdout, results .npz, CLI output folder) of one ``mpirun -n 2`` of this file's worker."""
    tmp = tmp_path_factory.mktemp("mpi")
    out, cli_out = tmp / "mpi.npz", tmp / "run"
    proc = subprocess.Popen(_mpi_command(2) + [sys.executable, str(Path(__file__).resolve()), str(out), str(cli_out)],
                            cwd=REPO, env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    stdout, _ = _check(proc)  # (serial runs alongside were slower on 2 cores: 3 processes compiling at once)
    return stdout, out, cli_out


def test_two_ranks_equal_serial(two_ranks):
    """explicit_mpi on 2 ranks == serial euler to round-off (periodic; split Robin walls)."""
    _, out, _ = two_ranks
    serial = {case: _run(case, "euler") for case in CASES}
    with np.load(out) as mpi:
        for case, (eq, state0, ref) in serial.items():
            info = json.loads(str(mpi[f"{case}/info"]))
            assert info["mpi_count"] == 2 and info["solver_info"]["steps"] == STEPS[-1]
            if case.startswith("steel_cell"):
                assert info["solver_info"]["grid_decomposition"] == ("(1, 2)" if case == "steel_cell" else "(2, 1)")
                robin = np.asarray(eq.bc["x-"]["value"])
                assert robin.shape == (eq.grid.shape[1],) and np.ptp(robin) > 0.05 * robin.mean()
            final = mpi[f"{case}/final"]
            assert final.shape == ref.final.data.shape  # the gathered full field
            # the runs did something: the field moved well beyond round-off
            assert _rel(state0.data, ref.final.data) > 1e-3
            assert _rel(ref.final.data, final) < 1e-12, case
            for i, snap in enumerate(ref.snapshots.values()):
                assert _rel(snap, mpi[f"{case}/snap_{i}"]) < 1e-12
            for k, v in ref.stats.items():
                np.testing.assert_allclose(mpi[f"{case}/stat_{k}"], v, rtol=1e-12, atol=0)
        for case in HYDRO_CASES:  # the hydrodynamic level: the halo exchange of two ghost layers
            eq, state0, ref = _hydro_run(case, "euler")
            info = json.loads(str(mpi[f"{case}/info"]))
            assert info["mpi_count"] == 2 and info["solver_info"]["steps"] == HYDRO_STEPS[-1]
            final = mpi[f"{case}/final"]
            assert final.shape == ref.final.data.shape
            moved = np.max(np.abs(ref.final.data[1:1 + eq.problem.nd]))  # momentum from rest
            assert moved > 1e-3 * np.max(ref.final.data[0]) * 1e-2
            assert _rel(ref.final.data, final) < 1e-12, case
            for k, v in ref.stats.items():
                np.testing.assert_allclose(mpi[f"{case}/stat_{k}"], v, rtol=1e-12, atol=1e-300)


def test_cli_under_mpirun(two_ranks):
    """`mpirun -n 2 granular-cooling run ... --solver explicit_mpi` writes its files once, from rank 0
    (cases.cli.main in the ranks of the fixture's mpirun, after the cases)."""
    stdout, _, out = two_ranks
    assert stdout.count("wrote ") == 1 and stdout.count("level conduction") == 1  # rank 0 only
    assert "2 MPI processes" in stdout
    files = sorted(p.name for p in out.iterdir())
    assert files == sorted(["checkpoint.npz", "cooling.png", "field.pvd", "params.json", "snapshots.npz",
                            "snapshots.png", "statistics.csv"] + [f"field_{i:05d}.vtu" for i in range(4)])
    assert (out / "field.pvd").read_text().count("<DataSet") == 4
    rows = [r for r in (out / "statistics.csv").read_text().splitlines() if r and not r.startswith("#")]
    assert len(rows) == 1 + 4  # header + one row per frame, not one per rank
    run = json.loads((out / "params.json").read_text())["run"]
    assert run["mpi_count"] == 2 and run["successful"] and run["solver_info"]["steps"] == 400
    with np.load(out / "checkpoint.npz") as ck:
        assert ck["data"].shape == (32, 32) and int(ck["frame"]) == 3  # the gathered full field
