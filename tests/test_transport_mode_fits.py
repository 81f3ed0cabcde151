"""The analysis of the DSMC mode benchmarks returns the linear theory's own numbers on the linear
theory's own trajectories (benchmarks/transport_sound_mode.py, benchmarks/transport_critical_sizes.py;
their DSMC campaign is docs/transport_families.md).

Sound: x(s) = exp(R s) x0 for the real longitudinal matrix R of closures.stability (3D, phi = 0.1,
e = 0.8, L = 20 mean free paths, Lun's transport), x0 the benchmark's velocity wave, sampled over
the benchmark's fit window. The free fit (a damped oscillation plus one real mode, no family's
eigenvectors) and the projection on the sound mode's left eigenvector must both return the
eigenvalue; a fit of w_s alone with a constant for the heat mode is 17 % off in the damping there,
so this could fail. Critical size: the weighted line lambda = a + b k^2 through shear_mode_rate at
four boxes must cross zero at critical_lengths' shear size.
"""

import math
import sys
from pathlib import Path

import numpy as np
from scipy.linalg import expm

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))

import transport_critical_sizes  # noqa: E402
import transport_sound_mode  # noqa: E402
from closures import ClassicalKT, ConstantRestitution  # noqa: E402
from closures.kinetic.dsmc_formulas import enskog_collision_frequency  # noqa: E402
from closures.scales import mean_free_path  # noqa: E402
from closures.stability import critical_lengths, longitudinal_real_matrix, shear_mode_rate  # noqa: E402
from closures.transport import transport_for_model  # noqa: E402
from transport_families import particles  # noqa: E402

PHI, E, BOX = 0.1, 0.8, 20.0


def _model():
    return ClassicalKT(particles(3), ConstantRestitution(E))


def test_sound_fits_return_the_linear_eigenvalue():
    pred, k = transport_sound_mode.sound_theory(3, E, PHI, BOX)
    lam, left = pred["lun"]
    model = _model()
    r = longitudinal_real_matrix(model, transport_for_model(model, theory="lun"), PHI, k)
    s0 = 6.0 / enskog_collision_frequency(particles(3), PHI, 1.0)
    s = np.linspace(s0, s0 + 3.0 / -lam.real, 45)
    x = np.array([expm(r * t) @ np.array([0.0, transport_sound_mode.U_SOUND, 0.0]) for t in s])
    # started from the other family's eigenvalues, as the benchmark does
    # 1e-4: the least-squares stopping tolerance (about 1e-6 here), far below the 17 % of a wrong fit
    gamma, omega, _ = transport_sound_mode.fit_free(s, x, pred["garzo-dufty"][0], -148.8)
    assert abs(gamma / -lam.real - 1.0) < 1e-4 and abs(omega / lam.imag - 1.0) < 1e-4, (gamma, omega, lam)
    z = transport_sound_mode.fit_complex(s, x @ left, pred["garzo-dufty"][0])
    assert abs(z / lam - 1.0) < 1e-4, (z, lam)


def test_critical_size_line_crosses_at_the_shear_critical_length():
    model = _model()
    tr = transport_for_model(model, theory="garzo-dufty")
    lmfp = mean_free_path(model, PHI)
    box = np.array([16.0, 18.0, 20.0, 22.0])
    lam = shear_mode_rate(model, tr, PHI, 2.0 * math.pi / (box * lmfp))
    lc, _, chi2 = transport_critical_sizes.crossing(box, lam, np.ones_like(box))
    assert abs(lc / (critical_lengths(model, tr, PHI)[0] / lmfp) - 1.0) < 1e-10
    assert chi2 < 1e-12  # the shear rate is exactly linear in k^2
