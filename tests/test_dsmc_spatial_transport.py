"""The spatial DSMC's elastic dilute viscosity and conductivity against the package's closures
(first-Sonine Chapman-Enskog as phi -> 0), from decaying shear and entropy modes
(benchmarks/dsmc_transport.py, which also gives the full-size numbers of docs/dsmc_spatial.md).

Small runs: 50000 spheres (shear; 120000 for the noisier entropy mode), 10 seeds, a box of 20
mean free paths, the fit started after 8 collision times. The seed-to-seed spread of the
fitted rate is about 3 sigma_A/U per run (sigma_A the mode's thermal noise), so the ratio's
standard error is 3-6 %: the test holds the DSMC to the closures within 3 of them (it would see a
missing factor of g0, of 1/2 in the pair rate or of the cross-section), and the benchmark holds it
to 1-2 %.
"""

import math
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))

import dsmc_transport  # noqa: E402


@pytest.mark.parametrize("mode,n", [("shear", 50_000), ("heat", 120_000)])
def test_dilute_elastic_transport_is_chapman_enskog(mode, n):
    r = dsmc_transport.measure(3, mode, range(10), box_mfp=20.0, n_particles=n, skip_mft=8.0)
    assert r["ratio_se"] < 0.07
    assert abs(r["ratio"] - 1.0) < 3 * r["ratio_se"], r
