"""The shear-wave decay of a freely cooling gas (spatial Enskog DSMC) picks the transport family
(benchmarks/transport_families.py, whose full campaign is docs/transport_families.md).

3D, phi = 0.1, e = 0.6, a periodic box of 20 mean free paths: the viscous rate nu k^2 of Garzo &
Dufty (1999) is 15 % above that of Lun et al. (1984), the package's 3D default. A small run
(25000 spheres, 10 seeds, about 30 collisions per particle) has a standard error of about 2 %:
the DSMC must agree with Garzo-Dufty within 3 standard errors and exceed Lun's rate by more than
3. This run gives 0.974 +- 0.015 of Garzo-Dufty and 1.118 +- 0.017 of Lun (the full campaign,
100000 particles and 16 seeds: 0.981 +- 0.008 and 1.126 +- 0.009).
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))

import transport_families  # noqa: E402


def test_cooling_shear_wave_decays_at_the_garzo_dufty_viscosity():
    r = transport_families.measure(3, 0.6, 0.1, range(10), n_particles=25_000)
    assert r["ratio_garzo_dufty_se"] < 0.03, r
    assert abs(r["ratio_garzo_dufty"] - 1.0) < 3 * r["ratio_garzo_dufty_se"], r
    assert r["ratio_lun"] - 1.0 > 3 * r["ratio_lun_se"], r
    # the DSMC cools at the model's rate (1 - e^2; Garzo-Dufty's zeta* adds 3 c*/32 = 0.45 %)
    assert abs(r["zeta_dsmc"] / r["zeta_model"] - 1.0) < 0.02, r
