"""The FEniCSx conduction level at its default settings against the homogeneous cooling ODE.

A uniform state in an adiabatic box stays uniform, so the finite-element solution is the ODE's
(continuum.homogeneous.cool) up to the time integrator alone: the scene uniform_box (Model II with
the paper's e(v), about three decades of cooling over 5 s, 40 log-spaced frames) with adiabatic
walls, run as a user runs it on the FEniCSx backend (no solver options: adaptive BDF2 at
DEFAULT_ACCURACY = 1e-4), must be within 1e-4 of the ODE in the mean Theta_T and Theta_R at every
frame, and the error must follow the accuracy option (the estimate binds: about 10x per decade).
Measured (benchmarks/fenicsx_default_accuracy.py uniform_box): accuracy 1e-3 / 1e-4 / 1e-5 give
Theta_T 7.4e-4 / 7.9e-5 / 8.0e-6, Theta_R 4.4e-4 / 4.7e-5 / 4.8e-6 (largest over the frames) in
346 / 1020 / 3153 steps.

Skipped where DOLFINx is not importable. Four cells per axis (the scene's least): the state is
uniform, the mesh does not enter; the steps (1000-3000 Newton solves) are most of the cost.
"""

import numpy as np
import pytest

from cases.scenes import uniform_box
from closures.walls import AdiabaticWall
from continuum.backends import fenicsx as fx
from continuum.homogeneous import cool

needs_dolfinx = pytest.mark.skipif(not fx.available(), reason="DOLFINx is not installed (pip install "
                                   "\".[fenicsx]\", Python >= 3.12)")


def _box_scene(**solver_options):
    s = uniform_box(level="conduction", cells=4)
    s.walls = AdiabaticWall()
    s.backend = "fenicsx"
    s.solver_options = dict(s.solver_options or {}, **solver_options)
    return s


def _errors(**solver_options):
    """(largest relative error of the mean Theta_T, of the mean Theta_R over the frames, run info)."""
    s = _box_scene(**solver_options)
    res, _ = s.run_field()
    t = np.asarray(res.stats["t_s"])
    ref = cool(s.model, s.phi, s.theta_t0, s.t_end, theta_r0=s.theta_r0, t_eval=t)
    assert ref.theta_t[-1] < 1e-3 * ref.theta_t[0]  # three decades of cooling: a long run
    err_t = np.max(np.abs(res.stats["theta_t_mean_m2_s2"] / ref.theta_t - 1))
    err_r = np.max(np.abs(res.stats["theta_r_mean_m2_s2"] / ref.theta_r - 1))
    return err_t, err_r, res.info


@needs_dolfinx
def test_default_settings_equal_the_homogeneous_ode_to_the_default_accuracy():
    """No solver options: BDF2, adaptive at DEFAULT_ACCURACY; Theta_T and Theta_R within 1e-4 of the
    ODE at every frame (measured 7.9e-5, 4.7e-5), and not far below it (the estimate is not a
    loose bound: more than 2e-5 in Theta_T)."""
    err_t, err_r, info = _errors()
    assert info["scheme"] == "bdf2" and info["accuracy"] == fx.DEFAULT_ACCURACY == 1e-4, info
    assert err_t < 1e-4 and err_r < 1e-4, (err_t, err_r, info)
    assert err_t > 2e-5, (err_t, err_r)
    assert info["rejected"] == 0, info


@needs_dolfinx
def test_the_error_follows_the_accuracy_option():
    """accuracy 1e-3 and 1e-5 around the default: the largest error over the frames (Theta_T and
    Theta_R) stays below the accuracy and falls about 10x per decade of accuracy (measured 9.4x and
    9.8x in Theta_T and in Theta_R), while the steps grow like accuracy^(-1/2) (BDF2: sqrt(10) =
    3.2x per decade; measured 2.9x, 3.1x)."""
    runs = [_errors(accuracy=a) for a in (1e-3, 1e-4, 1e-5)]
    acc = np.array([1e-3, 1e-4, 1e-5])
    for k in (0, 1):
        errs = np.array([r[k] for r in runs])
        assert np.all(errs < acc) and np.all(errs > 0.2 * acc), (k, errs)
        per_decade = errs[:-1] / errs[1:]
        assert np.all((per_decade > 7) & (per_decade < 13)), (k, errs, per_decade)
    steps = np.array([r[2]["steps"] for r in runs], float)
    growth = steps[1:] / steps[:-1]
    assert np.all((growth > 2.4) & (growth < 4.0)), (steps, growth)


@needs_dolfinx
def test_the_solvers_own_defaults_are_the_scenes():
    """FenicsxConduction without scheme, accuracy or dt (the Python API) takes the same steps as the
    scene on the FEniCSx backend: BDF2, adaptive at DEFAULT_ACCURACY, the same frames to round-off."""
    s = _box_scene()
    res, _ = s.run_field()
    dom = fx.box_domain(s.box, s.cells, s.walls)
    solver = fx.FenicsxConduction(s.model, dom, s.phi, s.theta_t0, theta_r0=s.theta_r0)
    own = solver.run(res.stats["t_s"])
    assert own.info["scheme"] == "bdf2" and own.info["accuracy"] == fx.DEFAULT_ACCURACY
    assert own.info["steps"] == res.info["steps"], (own.info, res.info)
    for col in ("theta_t_mean_m2_s2", "theta_r_mean_m2_s2"):
        np.testing.assert_allclose(own.stats[col], res.stats[col], rtol=1e-12)
