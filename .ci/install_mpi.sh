#!/usr/bin/env bash
# Install what the MPI field solver needs (docs/mpi.md): an MPI library with its launcher,
# then mpi4py and numba-mpi into the active Python environment. Idempotent: apt runs only
# when no mpirun is found, pip only when a package is missing.
#
#   bash .ci/install_mpi.sh            # uses `python` on PATH (activate the venv first)
#   PYTHON=/path/to/python bash .ci/install_mpi.sh
set -euo pipefail

PYTHON="${PYTHON:-python}"

if ! command -v mpirun >/dev/null 2>&1 && ! command -v mpiexec >/dev/null 2>&1; then
    if ! command -v apt-get >/dev/null 2>&1; then
        echo "install_mpi.sh: no mpirun and no apt-get; install an MPI library (Open MPI or MPICH) yourself" >&2
        exit 1
    fi
    SUDO=""
    if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
    $SUDO apt-get update
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends openmpi-bin libopenmpi-dev
fi

if ! "$PYTHON" -c "import mpi4py, numba_mpi" >/dev/null 2>&1; then
    # mpi4py builds against the MPI found above when no wheel matches; numba-mpi is pure Python
    "$PYTHON" -m pip install mpi4py numba-mpi
fi

mpirun --version 2>/dev/null | head -n 1 || mpiexec --version | head -n 1
"$PYTHON" -c "import mpi4py, numba_mpi; print('mpi4py', mpi4py.__version__, '| numba-mpi', numba_mpi.__version__)"
