"""The quasi-stationary Sonine model (closures.sonine_qs) at the homogeneous and the field levels.

References: the evolved cumulant model ModelIISonine (its HCS, its cooling curve; an independent
integration of more state), its smooth limit (a20 only), Model II beyond the table, the
homogeneous ODE for a uniform field run, and the positivity of the spin step.
"""

import math

import numpy as np
import pytest

from cases import cli
from cases.scenes import uniform_box
from closures import ConstantRestitution, CoulombFriction, ModelII, Particles
from closures.kernels import rotational_step_on_arrays
from closures.kinetic.dsmc_formulas import enskog_collision_frequency
from closures.models import REGISTRY
from closures.sonine_model import ModelIISonine
from closures.sonine_qs import ModelIISonineQS
from continuum.homogeneous import cool
from continuum.io.files import read_csv

SPHERES = Particles(3, 1e-3, 1000.0, 0.4)
REF = (ConstantRestitution(0.9), CoulombFriction(0.6, 0.995))  # docs/sonine.md's reference case
SMALL = dict(n_samples=200_000, n_lam=10)  # a cheap Monte Carlo table
PHI = 0.05


@pytest.fixture(scope="module")
def ref_qs():
    return ModelIISonineQS(SPHERES, *REF, **SMALL)


def test_registered_as_a_maxwellian_model(ref_qs):
    assert REGISTRY.get("model-ii-sonine-qs") is ModelIISonineQS
    assert ref_qs.carries_rotation and not hasattr(ref_qs, "n_cumulants")


def test_hcs_is_the_cumulant_models_hcs(ref_qs):
    """At the HCS lam of ModelIISonine the slaved cumulants are its HCS cumulants, and the
    quasi-stationary model's own HCS (d lam/dt = 0 of its tabulated rates) and cooling rate are
    the evolved model's, to the table's interpolation (Model II's ratio differs by 0.02)."""
    full = ref_qs.cumulant_model
    h = full.hcs()
    q = SPHERES.q
    np.testing.assert_allclose(ref_qs.cumulants(1.0, q * h.lam), [h.a20, h.a02, h.a11, h.a_cw],
                               rtol=1e-8, atol=1e-10)
    ratio = q * ref_qs.hcs_lam()
    assert ratio == pytest.approx(h.ratio, rel=2e-5)
    assert abs(q * ModelII(SPHERES, *REF).asymptotic_lam() - h.ratio) > 0.015
    got = ref_qs.rates(PHI, 1.0, q * h.lam)
    want = full.cumulant_rates(PHI, 1.0, q * h.lam, [h.a20, h.a02, h.a11, h.a_cw])[:2]
    np.testing.assert_allclose(got, want, rtol=2e-5)


def test_cool_follows_the_evolved_cumulants(ref_qs):
    """From Theta_R(0) = Theta_T(0) (Maxwellian) to 80 collisions per particle: the slaved
    cumulants track the evolved ones (measured 0.4 % in Theta_R at most, 1e-3 in Theta_T, the
    end ratio to 1e-4), where Model II is 2 % off in the ratio."""
    full = ref_qs.cumulant_model
    t = np.concatenate(([0.0], np.geomspace(1e-4, 2.7, 80)))
    kw = dict(theta_r0=1.0, t_eval=t, rtol=1e-9, atol=1e-11)
    son, qs = cool(full, PHI, 1.0, t[-1], **kw), cool(ref_qs, PHI, 1.0, t[-1], **kw)
    mii = cool(ModelII(SPHERES, *REF), PHI, 1.0, t[-1], **kw)
    freq = enskog_collision_frequency(SPHERES, PHI, qs.theta_t)
    cpp = np.sum(0.5 * (freq[1:] + freq[:-1]) * np.diff(t))
    assert 70 < cpp < 90  # collisions per particle over the run
    assert np.max(np.abs(qs.theta_t / son.theta_t - 1)) < 2e-3
    assert np.max(np.abs(qs.theta_r / son.theta_r - 1)) < 6e-3
    ratio = lambda r: r.theta_r[-1] / r.theta_t[-1]  # noqa: E731
    assert ratio(qs) == pytest.approx(ratio(son), abs=3e-4)
    assert abs(ratio(mii) - ratio(son)) > 0.015


def test_smooth_grains_are_model_ii_plus_a20():
    """mu = 0: only a20 (the HCS value at every lam), no spin change."""
    rest, smooth = ConstantRestitution(0.5), CoulombFriction(0.0, 0.995)
    qs = ModelIISonineQS(SPHERES, rest, smooth, **SMALL)
    a20 = qs.cumulant_model.hcs().a20
    assert a20 > 0.04  # van Noije & Ernst: 0.0525
    for th_r in (0.0, 0.1, 2.0):
        np.testing.assert_allclose(qs.cumulants(1.0, th_r), [a20, 0.0, 0.0, 0.0], atol=1e-10)
        got = qs.rates(PHI, 1.0, th_r)
        want = qs.cumulant_model.cumulant_rates(PHI, 1.0, max(th_r, 1e-9), [a20, 0, 0, 0])[:2]
        assert got[0] == pytest.approx(want[0], rel=1e-9)
        assert abs(got[1]) < 1e-12 * abs(got[0])
    assert got[0] != pytest.approx(ModelII(SPHERES, rest, smooth).rates(PHI, 1.0, 2.0)[0], rel=1e-3)


def test_edges_positive_spin_and_model_ii_beyond_the_table(ref_qs):
    """lam -> 0: the spin gain -B_R(0) > 0, and the Patankar step from Theta_R = 0 stays >= 0
    for any dt; the window of the slaved cumulants holds the HCS; lam > lam_max: Model II's
    brackets (the quadrature), the correction dropped."""
    tab = ref_qs.qs_table
    lo, hi = tab.window(1.0)
    h = ref_qs.cumulant_model.hcs()
    assert 3 * lo < h.lam < hi / 3  # the clamp leaves the HCS alone
    assert ref_qs.brackets_at(1.0, 0.0)[1] < 0.0
    a = ref_qs.kernel_args()
    coef = float(ref_qs.collision_coefficient(PHI))
    for dt in (1e-6, 1e-2, 1e3):
        out = np.empty(3)
        rotational_step_on_arrays(np.full(3, 1.0), np.array([0.0, 1e-9, 5.0]), np.full(3, coef), a, dt, out)
        assert np.all(out > 0.0) and np.all(np.isfinite(out))
    for lam in (tab.lam_max * 1.01, 60.0):
        np.testing.assert_allclose(ref_qs.brackets_at(1.0, lam), ModelII(SPHERES, *REF).brackets(lam), rtol=1e-9)


def test_full_cumulant_model_refuses_the_field_levels_and_points_here(capsys):
    with pytest.raises(ValueError, match="model-ii-sonine-qs"):
        ModelIISonine(SPHERES, *REF, **SMALL).kernel_args()
    assert cli.main(["run", "uniform_box", "--model", "model-ii-sonine", "--no-progress"]) == 2
    assert "model-ii-sonine-qs" in capsys.readouterr().err


def test_uniform_field_run_is_its_homogeneous_curve(tmp_path):
    """``granular-cooling run uniform_box --model model-ii-sonine-qs --field`` (hydrodynamic level,
    periodic 4 x 4, constant e, accuracy 0.003) equals ``cool`` of the same model to 1e-6, as Model
    II does (tests/test_hydro.py; measured 5e-8 in Theta_R, Model II 1.1e-7)."""
    out = tmp_path / "u"
    args = ["run", "uniform_box", "--model", "model-ii-sonine-qs", "--restitution", "constant", "--field",
            "--cells", "4", "--t-end", "0.5", "--frames", "4", "--accuracy", "0.003", "--output", str(out),
            "--no-progress"]
    assert cli.main(args) == 0
    cols, _ = read_csv(out / "statistics.csv")
    model = uniform_box(model="model-ii-sonine-qs", restitution="constant").model
    assert isinstance(model, ModelIISonineQS)
    t = np.asarray(cols["t_s"])
    hom = cool(model, 0.2, 2.5e-3, t[-1], t_eval=t)
    assert hom.theta_t[-1] < 0.2 * 2.5e-3
    np.testing.assert_allclose(cols["theta_t_mean_m2_s2"], hom.theta_t, rtol=1e-6)
    np.testing.assert_allclose(cols["theta_r_mean_m2_s2"], hom.theta_r, rtol=1e-6)
    assert math.isclose(cols["theta_t_max_m2_s2"][-1], cols["theta_t_min_m2_s2"][-1], rel_tol=1e-12)


def test_velocity_dependent_e_table():
    """e(v) (a coarse table): at the x nodes of the slaved cumulants the stored correction is the
    directly solved one, and hotter than its range it is the high-speed constant e's model."""
    from closures import VelocityDependentRestitution

    tiny = dict(n_samples=20_000, n_lam=6, n_x=5)
    rest = VelocityDependentRestitution(0.9, 0.4, 0.5)
    fric = REF[1]
    qs = ModelIISonineQS(SPHERES, rest, fric, **tiny)
    tab, full = qs.qs_table, qs.cumulant_model
    lo, hi = tab.sonine.x_range
    n = tab.x_factor * tab.sonine.n_x
    x = 0.5 * (lo + hi) + 0.5 * (hi - lo) * math.cos(math.pi * 3.5 / n)  # a node of a(lam)
    th = 0.25 * math.exp(x)
    for lam in (0.8, 2.5):
        direct = np.asarray(tab.correction(th, lam))
        stored = np.asarray(qs.brackets_at(th, lam)) - np.asarray(full.brackets_at(th, lam))
        assert np.max(np.abs(direct)) > 1e-4
        np.testing.assert_allclose(stored, direct, rtol=2e-3, atol=2e-6)
    hot = ModelIISonineQS(SPHERES, ConstantRestitution(0.9), fric, **tiny)
    th_hot = 0.25 * math.exp(hi + 10.0)
    for lam in (0.8, 2.5):
        np.testing.assert_allclose(qs.brackets_at(th_hot, lam), hot.brackets_at(th_hot, lam), rtol=1e-7)
