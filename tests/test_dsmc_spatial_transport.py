"""The spatial DSMC's elastic dilute viscosity against the package's closures (first-Sonine
Chapman-Enskog as phi -> 0), from a decaying shear wave (benchmarks/dsmc_transport.py, which also
gives the full-size numbers of docs/dsmc_spatial.md, the conductivity's among them).

A small run: 50000 spheres, 10 seeds, a box of 20 mean free paths, the fit started after 8
collision times. The seed-to-seed spread of the fitted rate is about 3 sigma_A/U per run
(sigma_A the mode's thermal noise), so the ratio's standard error is 2.5 %: the test holds the
DSMC to the closures within 3 of them (it would see a missing factor of g0, of 1/2 in the pair
rate or of the cross-section). The entropy (heat) mode is not tested here: in boxes this small
its ratio moved between 0.92 and 1.00 with the particle number and the fit (docs/dsmc_spatial.md),
more than its standard errors, which themselves varied twofold between runs of 10 seeds.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))

import dsmc_transport  # noqa: E402


def test_dilute_elastic_viscosity_is_chapman_enskog():
    r = dsmc_transport.measure(3, "shear", range(10), box_mfp=20.0, n_particles=50_000, skip_mft=8.0)
    assert r["ratio_se"] < 0.05
    assert abs(r["ratio"] - 1.0) < 3 * r["ratio_se"], r
