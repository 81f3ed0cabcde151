"""The exact closures compiled for the ODE and the field solver (closures.kernels, exact block).

The numpy interface of closures.kinetic.exact and the field solver's kernel are the same compiled code;
these tests hold them equal, check the compiled quadrature against the numpy one, the table's
interpolation order, and the field solver's homogeneous limit against the ODE with the exact
closures (Model I and Model II, 2D and 3D).
"""

import math

import numpy as np
import pytest

from closures import CoulombFriction, ModelI, ModelII, VelocityDependentRestitution
from closures import Particles
from closures import kernels as k
from closures.kinetic import exact as kx
from closures.kinetic.exact import ExactClosure
from closures.kernels import collision_coefficient, rates_on_arrays
from kinetic_helpers import brackets_exact
from closures.radial_distribution import g0_formula
from closures.walls import AdiabaticWall, PeriodicBoundary
from continuum.run.loop import FieldRun
from continuum.homogeneous import cool

from field_helpers import FRIC, MONO, SPHERES, build

E0, A, VA = 0.9, 0.4, math.sqrt(0.02)
EV = VelocityDependentRestitution(E0, A, VA)


def _p(dim):
    return Particles(dim, 2e-3, 7800.0, 0.4)


@pytest.mark.parametrize("particles", [MONO, SPHERES], ids=["2d", "3d"])
@pytest.mark.parametrize("cls", [ModelI, ModelII])
def test_kernel_equals_the_model_rates(cls, particles):
    """Inside and outside the table's temperatures, and beyond lam_max (direct quadrature)."""
    m = cls(particles, EV, FRIC, closure="exact")
    p = m.kernel_args()
    assert p.table.kind == (kx.TABLE_MODEL_II if cls is ModelII else kx.TABLE_MODEL_I)
    rng = np.random.default_rng(7)
    th = VA ** 2 * np.exp(rng.uniform(-20.0, 20.0, 300))
    lam = np.where(rng.random(300) < 0.2, rng.uniform(24.0, 60.0, 300), rng.uniform(0.0, 24.0, 300))
    th_r = particles.q * lam * th
    phi = 0.3
    coef = np.full(th.size, collision_coefficient(phi, g0_formula(phi, particles.dim), particles.diameter))
    got_t, got_r = np.empty_like(th), np.empty_like(th)
    rates_on_arrays(th, th_r, coef, p, got_t, got_r)
    ref_t, ref_r = m.rates(phi, th, th_r)
    np.testing.assert_allclose(got_t, ref_t, rtol=1e-13)
    np.testing.assert_allclose(got_r, ref_r, rtol=1e-13, atol=1e-14 * np.abs(ref_r).max())
    if cls is ModelII:
        # and the rates are those of the exact brackets, by the numpy quadrature
        f_n, b_t, b_r = brackets_exact(particles.dim, particles.q, mu=0.6, beta0=0.1, lam=lam,
                                       e0=E0, A=A, Va=VA, theta_T=th)
        c_n, c_t = (4.0, 16.0) if particles.dim == 2 else (12.0, 48.0)
        scale = coef * th ** 1.5
        x_ref = -(2.0 / particles.dim) * (c_n * f_n + c_t * b_t) * scale
        np.testing.assert_allclose(got_t, x_ref, rtol=1e-6, atol=1e-9 * np.abs(x_ref).max())


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("mu", [0.3, 5.0])
def test_compiled_quadrature_equals_numpy(dim, mu):
    ex = ExactClosure(_p(dim), EV, CoulombFriction(mu, 0.1))
    tab = ex.kernel_table(True)
    for th in (1e-5, 0.02, 3.0):
        for lam in (0.0, 0.7, 30.0, 400.0):
            _, b_t, b_r = brackets_exact(dim, 0.4, mu=mu, beta0=0.1, lam=lam, e0=E0, A=A, Va=VA,
                                         theta_T=th)
            got = kx.exact_point(th, lam, tab.e_cap, tab.dim, tab.q, tab.fric, tab.rest)[1:]
            assert got == pytest.approx((float(b_t), float(b_r)), rel=1e-12, abs=1e-15)
            if lam > tab.lam_max:  # the table's evaluator falls back to that quadrature
                assert kx.exact_brackets(th, lam, tab) == got


@pytest.mark.parametrize("dim", [2, 3])
def test_table_interpolation_is_fourth_order(dim):
    """Cubic interpolation in x between uniform nodes: the error (relative to the bracket size,
    B_T and B_R cross zero) falls 16-fold per halving of the node spacing until it meets the
    Chebyshev fit's ~1e-11, and the default table is at that floor."""
    rng = np.random.default_rng(3)
    th = VA ** 2 * np.exp(rng.uniform(-15.0, 15.0, 300))
    lam = rng.uniform(0.0, 20.0, 300)
    fric = CoulombFriction(0.6, 0.1)
    ref_t, ref_r = ExactClosure(_p(dim), EV, fric).brackets_direct(th, lam)
    scale = np.maximum(np.abs(ref_t), np.abs(ref_r))
    errs = []
    for n in (129, 257, 513, 1025):
        b_t, b_r = ExactClosure(_p(dim), EV, fric, n_grid=n).brackets(th, lam)
        errs.append(max(np.max(np.abs(b_t - ref_t) / scale), np.max(np.abs(b_r - ref_r) / scale)))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((orders > 3.5) & (orders < 4.5)), (errs, orders)
    b_t, b_r = ExactClosure(_p(dim), EV, fric).brackets(th, lam)
    assert max(np.max(np.abs(b_t - ref_t) / scale), np.max(np.abs(b_r - ref_r) / scale)) < 1e-10


def test_model_i_exact_kernel_limits():
    """Hotter than the table Model I's B_T is that of e0, colder that of e0 (1 - A)."""
    m = ModelI(MONO, EV, FRIC, closure="exact")
    p = m.kernel_args()
    hot, cold = VA ** 2 * math.exp(40.0), VA ** 2 * math.exp(-40.0)
    for th, e in ((hot, E0), (cold, E0 * (1 - A))):
        ex = ExactClosure(MONO, EV, FRIC)
        lam = ex._root_closed(e)
        assert kx.exact_model_i(th, p.table, 1) == pytest.approx(lam, rel=1e-14)
        assert kx.exact_model_i(th, p.table, 0) == pytest.approx(float(ex._closed(e, lam)[0]), rel=1e-14)
    # a zero or negative trial temperature is evaluated as |Theta| and stays finite
    b, _ = k.sink_coefficients(0.0, 0.0, 1.0, p)
    assert math.isfinite(b) and b > 0


@pytest.mark.parametrize("cls,dims", [(ModelI, 2), (ModelII, 2), (ModelI, 3), (ModelII, 3)])
def test_field_homogeneous_limit_with_exact_closure(cls, dims):
    """Uniform start: the field (compiled rate, scipy DOP853) equals the ODE with the exact
    closure to 1e-6 over three decades, and differs from the paper closure's answer."""
    particles = MONO if dims == 2 else SPHERES
    model = cls(particles, EV, FRIC, closure="exact")
    phi, theta0 = 0.25, 2.5e-3
    ref = cool(model, phi, theta0, 1e3, t_eval=np.geomspace(1e-3, 1e3, 200))
    t_end = float(ref.t[np.argmax(ref.theta_t < 1e-3 * theta0)])
    walls = PeriodicBoundary() if dims == 2 else AdiabaticWall()
    eq, state = build(model, [4] * dims, 0.02, walls, phi, theta0)
    times = np.concatenate(([0.0], np.geomspace(1e-3 * t_end, t_end, 10)))
    res = FieldRun(eq, state, times, solver="scipy", keep_snapshots=True,
                   solver_options={"method": "DOP853", "rtol": 1e-11, "atol": 1e-20,
                                   "backend": "numba"}).run()
    hom = cool(model, phi, theta0, t_end, t_eval=times)
    assert hom.theta_t[-1] < 1.01e-3 * theta0
    np.testing.assert_allclose(res.stats["theta_t_mean_m2_s2"], hom.theta_t, rtol=1e-6)
    if model.carries_rotation:
        np.testing.assert_allclose(res.stats["theta_r_mean_m2_s2"], hom.theta_r, rtol=1e-6)
    paper = cool(cls(particles, EV, FRIC), phi, theta0, t_end, t_eval=times)
    assert np.max(np.abs(paper.theta_t[1:] / hom.theta_t[1:] - 1)) > 1e-3


def test_scene_cli_runs_the_exact_closure(tmp_path):
    """``granular-cooling run steel_cell --closure exact``: the field run uses the exact closure
    (params.json says so) and cools faster or slower than the paper's, not identically."""
    import json

    from cases.cli import main
    from cases.scenes import make_model, monolayer

    outs = {}
    for closure in ("paper", "exact"):
        out = tmp_path / closure
        assert main(["run", "steel_cell", "--closure", closure, "--cells", "24", "--t-end", "0.5",
                     "--frames", "3", "--output", str(out), "--no-progress"]) == 0
        outs[closure] = out
    params = json.loads((outs["exact"] / "params.json").read_text())
    assert "closure='exact'" in params["model"]
    from continuum.io.files import read_csv
    a = read_csv(outs["paper"] / "statistics.csv")[0]["theta_t_mean_m2_s2"]
    b = read_csv(outs["exact"] / "statistics.csv")[0]["theta_t_mean_m2_s2"]
    assert a[0] == b[0] and abs(b[-1] / a[-1] - 1) > 1e-4
    with pytest.raises(ValueError, match="closure"):
        make_model(monolayer(), "classical", "velocity", "exact")
