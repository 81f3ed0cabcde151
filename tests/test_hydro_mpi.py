"""The "hydro" solver on 2 MPI ranks equals its serial run (continuum.discretisation.hydro_ranks).

One ``mpirun -n 2`` of this file's worker (``python tests/test_hydro_mpi.py OUT.npz``, the
launcher of tests/test_mpi.py) runs each case with the adaptive "hydro" solver, the grid cut in
two blocks; the test process runs the same cases serially. The steps, the rejections and the
energy dissipated must agree, and the states to 1e-10: a periodic clustering box (Model I,
cut along y), the Model II Johnson-Jackson cell cut across its walls (each rank holds one wall
and one halo side) with the diffusion super-time-stepped by RKL2, and a Model II clustering box
cut along x.
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
#: case -> (frames as fractions of t_end, decomposition)
CASES = {"clustering_i": [1, 2], "steel_cell_sts": [2, 1], "clustering_ii": [2, 1]}


def _run(case, mpi):
    """FieldRun of ``case`` with the hydro solver (``mpi``: with its decomposition)."""
    from cases.scenes import SCENES
    from continuum.run.loop import FieldRun

    opts = {}
    if case == "steel_cell_sts":
        scene, t_end = SCENES["steel_cell"](cells=24, level="hydrodynamic"), 0.06
        opts["diffusion"] = "sts"
    else:
        model = "model-i" if case == "clustering_i" else "model-ii"
        scene = SCENES["clustering_2d"](cells=16, model=model, level="hydrodynamic", noise=0.3)
        t_end = 0.2 if case == "clustering_i" else 0.06
    if mpi:
        opts["decomposition"] = CASES[case]
    eq, state = scene.field_pde()
    run = FieldRun(eq, state, t_end * np.array([0.0, 0.3, 1.0]), solver="hydro", solver_options=opts)
    res = run.run()
    return eq, state, res


def _worker(path):
    from mpi4py import MPI

    data = {}
    for case in CASES:
        eq, _, res = _run(case, True)
        if MPI.COMM_WORLD.rank == 0:
            data[f"{case}/final"] = res.final.data
            data[f"{case}/info"] = np.array(json.dumps(res.info))
            data[f"{case}/dissipated"] = eq.dissipated_J
            data.update({f"{case}/stat_{k}": v for k, v in res.stats.items()})
        else:
            assert res.final is None
    if MPI.COMM_WORLD.rank == 0:
        np.savez(path, **data)


if __name__ == "__main__":  # a rank of the mpirun started by the test
    sys.path.insert(0, str(REPO))
    _worker(sys.argv[1])
    sys.exit(0)


def _launcher():
    spec = importlib.util.spec_from_file_location("_mpi_launch", Path(__file__).with_name("test_mpi.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_hydro_two_ranks_equal_serial(tmp_path):
    """2 ranks == serial: the same steps and rejections, the states and statistics to 1e-10."""
    launch = _launcher()
    out = tmp_path / "hydro_mpi.npz"
    proc = subprocess.Popen(launch._mpi_command(2) + [sys.executable, str(Path(__file__).resolve()), str(out)],
                            cwd=REPO, env=launch._env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    launch._check(proc)
    with np.load(out) as mpi:
        for case, decomposition in CASES.items():
            eq, state0, ref = _run(case, False)
            info = json.loads(str(mpi[f"{case}/info"]))["solver_info"]
            serial = ref.info["solver_info"]
            assert info["grid_decomposition"] == str(tuple(decomposition))
            assert (info["steps"], info["rejected"]) == (serial["steps"], serial["rejected"]), case
            assert serial["steps"] > 10
            final = mpi[f"{case}/final"]
            assert final.shape == ref.final.data.shape
            # the run moved the state well beyond round-off, and the ranks' result is the serial one
            assert np.max(np.abs(ref.final.data - state0.data)) > 1e-4 * np.max(np.abs(state0.data))
            # per variable (the Johnson-Jackson cell's y-momentum is 0: its difference too)
            scale = np.maximum(np.max(np.abs(ref.final.data), axis=tuple(range(1, final.ndim)), keepdims=True), 1e-300)
            assert np.max(np.abs(final - ref.final.data) / scale) < 1e-10, case
            np.testing.assert_allclose(float(mpi[f"{case}/dissipated"]), eq.dissipated_J, rtol=1e-10)
            for k, v in ref.stats.items():
                np.testing.assert_allclose(mpi[f"{case}/stat_{k}"], v, rtol=1e-10, atol=1e-300)
