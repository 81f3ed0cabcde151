"""Nothing changes for a user: the scenes' default runs reproduce the recorded final statistics.

tests/data/default_outputs.json holds the last row of statistics.csv (cooling.csv for the
homogeneous uniform_box) of every scene whose default command-line run takes a few seconds,
recorded before continuum/ was split into rooms (benchmarks/compare_outputs.py, which compares
every scene and figure CSV bit for bit). The same command must give the same numbers to round-off.
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from continuum.io.files import read_csv

ROOT = Path(__file__).resolve().parent.parent
RECORD = json.loads((ROOT / "tests" / "data" / "default_outputs.json").read_text())["scenes"]


@pytest.mark.parametrize("scene", sorted(RECORD))
def test_default_run_reproduces_the_record(scene, tmp_path):
    rec = RECORD[scene]
    if scene in ("round_cell", "cylinder_3d"):
        from continuum.backends import fenicsx

        if not fenicsx.available():
            pytest.skip("DOLFINx is not installed")
    out = tmp_path / "run"
    argv = [str(out) if a == "OUTPUT_DIR" else a for a in rec["argv"]]
    proc = subprocess.run([sys.executable, *argv], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    cols, _ = read_csv(out / rec["file"])
    assert len(next(iter(cols.values()))) == rec["n_rows"]
    for name, value in rec["final_row"].items():
        got = float(cols[name][-1])
        assert got == pytest.approx(value, rel=1e-12, abs=1e-300), (name, got, value)
    assert np.all([np.isfinite(v).all() for v in cols.values()])
