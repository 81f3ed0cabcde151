"""Shared by the FEniCSx tests: run a script serially and under the wheel's mpirun with 2 ranks."""

import json
import subprocess
import sys
from pathlib import Path

import pytest


def serial_and_two_ranks(code, marker):
    """[serial, 2-rank] results: the JSON after ``marker`` on a line of each run's stdout (rank 0
    prints it). Skips where no mpirun is beside the Python executable (the dolfinx-solver wheel's
    MPICH launcher; /usr/bin/mpirun may be another MPI)."""
    launcher = Path(sys.executable).parent / "mpirun"
    if not launcher.exists():
        pytest.skip("no mpirun beside the Python executable (the dolfinx-solver wheel's MPICH)")
    runs = []
    for cmd in ([sys.executable, "-c", code], [str(launcher), "-n", "2", sys.executable, "-c", code]):
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
        assert out.returncode == 0, out.stderr[-3000:]
        line = [ln for ln in out.stdout.splitlines() if ln.startswith(marker)][0]
        runs.append(json.loads(line[len(marker):]))
    return runs
