"""Accuracy of the clustering scenes at their default settings, against a finer grid.

    OMP_WAIT_POLICY=passive python benchmarks/clustering_default_accuracy.py [SCENE [CELLS REF_CELLS]]

SCENE clustering_2d (default: 128^2 against 256^2) or clustering_3d (48^3 against 64^3). Both
runs are the scene as a user runs it (``Scene.run_field``: the hydro solver at its defaults,
diffusion "auto", accuracy 0.05), with the same initial field: the scene's random velocity is a
sum of Fourier modes up to a fixed wavenumber, the same function of position on any grid. A
clustering gas is unstable, so the fields of two grids part at the cluster scale; what a user
reads are the statistics, and those are compared frame by frame: the relative difference of each
statistics column at t_end and its largest over the frames, and the time to the clustered state
(var(phi) tenfold its minimum after the acoustic transient, interpolated log-linearly between
frames, as benchmarks/bench_hydro.py's clustering runs define it). Printed; nothing is asserted.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from cases.scenes import SCENES  # noqa: E402

GRIDS = {"clustering_2d": (128, 256), "clustering_3d": (48, 64)}


def run(name, cells):
    scene = SCENES[name](cells=cells, level="hydrodynamic")
    t0 = time.perf_counter()
    res, _ = scene.run_field(keep_snapshots=[])
    return res, time.perf_counter() - t0


def tenfold_time(t, var):
    """The time [s] at which var(phi) first reaches ten times its minimum after its first maximum
    (the end of the acoustic transient), or nan."""
    i_peak = next((i for i in range(1, len(var) - 1) if var[i] >= var[i - 1] and var[i] > var[i + 1]), None)
    if i_peak is None:
        return math.nan
    i_ref = i_peak + int(np.argmin(var[i_peak:]))
    target = 10.0 * var[i_ref]
    hit = np.nonzero(var[i_ref:] >= target)[0]
    if hit.size == 0:
        return math.nan
    j = i_ref + int(hit[0])
    f = (math.log(target) - math.log(var[j - 1])) / (math.log(var[j]) - math.log(var[j - 1]))
    return float(t[j - 1] + f * (t[j] - t[j - 1]))


def main(argv):
    name = argv[0] if argv else "clustering_2d"
    cells, ref_cells = (int(argv[1]), int(argv[2])) if len(argv) > 2 else GRIDS[name]
    (a, wa), (b, wb) = run(name, cells), run(name, ref_cells)
    print(f"{name}: {cells} ({wa:.0f} s, {a.info.get('steps')} steps) against {ref_cells} "
          f"({wb:.0f} s, {b.info.get('steps')} steps), {len(a.t)} frames to t_end = {a.t[-1]:.4g} s")
    assert np.allclose(a.t, b.t), "the two runs' frames differ"
    for col in a.stats:
        if col == "t_s" or col not in b.stats:
            continue
        x, y = np.asarray(a.stats[col], float), np.asarray(b.stats[col], float)
        scale = np.maximum(np.abs(y), 1e-300)
        rel = np.abs(x - y) / scale
        print(f"  {col:28s} at t_end {x[-1]:.6g} vs {y[-1]:.6g}: rel. diff {rel[-1]:.2e} (largest over the frames "
              f"{np.nanmax(rel[1:]):.2e})")
    var_col = next((c for c in a.stats if "var" in c and "phi" in c), None)
    if var_col:
        ta, tb = tenfold_time(a.t, np.asarray(a.stats[var_col])), tenfold_time(b.t, np.asarray(b.stats[var_col]))
        print(f"  tenfold var(phi) at {ta:.4g} s vs {tb:.4g} s: rel. diff {abs(ta - tb) / tb:.2e}")


if __name__ == "__main__":
    main(sys.argv[1:])
