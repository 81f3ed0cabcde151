"""Calibration that knows its model error (issue 28, item 3; docs/sonine.md).

Synthetic particle data: the package's DSMC (its particle truth) of the issue's reference free
cooling, 3D spheres q = 0.4, phi = 0.05, e = 0.9, mu = 0.6, beta0 = 0.995, Theta_R(0) = Theta_T(0)
= 1 m^2/s^2, to about 75 collisions per particle, 1e5 particles, with 2 % Gaussian errors of known
sigma on Theta_T and Theta_R (41 times each). e and beta0 are fitted (theta_t0 fixed at its exact
DSMC start). What must hold:

* Model II is biased on these data (its e interval excludes 0.9: the issue's 0.9057 [0.9043,
  0.9071]), and its model-error report sees it: the shift of e and beta0 against the DSMC at the
  fitted parameters is several standard deviations, the status "model error dominates", and the
  widened intervals cover the truth;
* the Sonine-corrected model (model-ii-sonine, cumulants integrated as in cool) and the DSMC
  forward refinement recover e and beta0 within their intervals (the refinement for two noise
  realisations, through the API and the command line), and the corrected model's own model error
  is small;
* the DSMC forward model is deterministic (common random numbers) and its noise rule holds:
  the ensemble is enlarged until its standard error is below a third of sigma, and data too
  precise for the particle cap are refused.
"""

import json
import math

import numpy as np
import pytest

from cases import cli
from closures import ConstantRestitution, CoulombFriction, Particles
from closures.errors import ComputationError
from continuum.dsmc import simulate as dsmc
from continuum.fit import CoolingData, ModelSetup, fit, write_cooling_csv
from continuum.fit import dsmc_forward
from continuum.fit.dsmc_forward import DSMCForward, model_error, refine

SPHERES = Particles(3, 1e-3, 1000.0, 0.4)
TRUTH = {"e": 0.9, "beta0": 0.995}
FIXED = {"phi": 0.05, "mu": 0.6, "theta_t0": 1.0, "theta_r0": 1.0}
GUESS = {"e": 0.9, "beta0": 0.99}
SIGMA = 0.02
T = np.linspace(0.0, 2.0, 41)


@pytest.fixture(scope="module")
def truth_curve():
    r = dsmc(SPHERES, ConstantRestitution(TRUTH["e"]), CoulombFriction(FIXED["mu"], TRUTH["beta0"]),
             phi=FIXED["phi"], theta_t0=1.0, theta_r0=1.0, t_eval=T, n_particles=100_000, seed=101)
    return r.theta_t, r.theta_r


def _data(truth_curve, seed):
    rng = np.random.default_rng(seed)
    tt, tr = truth_curve
    vals = {"theta_t": tt * (1 + SIGMA * rng.standard_normal(T.size)),
            "theta_r": tr * (1 + SIGMA * rng.standard_normal(T.size))}
    return CoolingData(T, vals, {"theta_t": SIGMA * tt, "theta_r": SIGMA * tr}, source=f"dsmc seed {seed}")


def _fit(data, model, **options):
    setup = ModelSetup(SPHERES, model, "constant", **options)
    return fit(data, setup, ("e", "beta0"), FIXED | GUESS, profile="none")


@pytest.fixture(scope="module")
def model_ii(truth_curve):
    res = _fit(_data(truth_curve, 1), "model-ii")
    report = model_error(res, DSMCForward(n_particles=20_000, runs=8))
    return res, report


def test_model_ii_is_biased_and_its_model_error_report_says_so(model_ii):
    res, report = model_ii
    e = report["parameters"]["e"]
    lo, hi = e["ci95_analytic"]
    assert not lo <= TRUTH["e"] <= hi  # the symptom: an interval honest about noise only
    assert res.parameters["e"].value > TRUTH["e"]
    for name in TRUTH:
        p = report["parameters"][name]
        assert p["shift_in_sd"] > 2.0 and not p["small"]
        assert res.parameters[name].status == dsmc_forward.DOMINATES
        assert res.parameters[name].covers(TRUTH[name]), (name, res.parameters[name].ci95)
    # the shift points at the truth: the corrected value is closer than the fitted one
    assert abs(e["corrected_value"] - TRUTH["e"]) < 0.3 * abs(res.parameters["e"].value - TRUTH["e"])
    # Model II's Theta_R lies more than a sigma from the DSMC's on average, its Theta_T does not
    assert report["series_chi"]["theta_r"] > 1.0 > report["series_chi"]["theta_t"]
    assert max(report["noise_ratio"].values()) <= dsmc_forward.NOISE_RATIO
    assert any("model error dominates" in w for w in res.warnings)


def test_the_dsmc_forward_refinement_recovers_the_collision_parameters(model_ii):
    # (the second noise realisation is the command line's, below)
    ref = refine(model_ii[0], DSMCForward(n_particles=20_000, runs=8))
    fw = ref.dsmc_forward
    assert fw["converged"]
    for name, v in TRUTH.items():
        assert ref.parameters[name].covers(v), (name, ref.parameters[name].value, ref.parameters[name].ci95)
    assert max(fw["noise_ratio"].values()) <= dsmc_forward.NOISE_RATIO
    # the data against the DSMC at the refined values: a chi^2 of 80 degrees of freedom
    # (the 99.9 % point is 124), where Model II's own fit has its parameters off by 5 sd
    assert fw["chi2_dsmc"] < 124.0
    # the forward noise widens the analytic intervals a little, not a lot
    assert all(s < 0.5 * ref.parameters[n].std / ref.problem.params[n].dvalue_dz(ref.z[j])
               for j, (n, s) in enumerate(zip(ref.free, fw["forward_noise_sd"])))


def test_the_sonine_corrected_model_recovers_them_and_its_model_error_is_small(truth_curve):
    # a 1e5-pair table (half the fit's default) keeps the test cheap; its noise in the HCS ratio
    # (2.5e-3) is 0.12 of a 2 % sigma
    res = _fit(_data(truth_curve, 1), "model-ii-sonine",
               model_options=(("n_samples", 100_000), ("n_lam", 8), ("seed", 0)))
    assert res.problem.level == "ode" and res.optimizer["sonine_tables"] >= 2
    for name, v in TRUTH.items():
        assert res.parameters[name].covers(v), (name, res.parameters[name].value, res.parameters[name].ci95)
    report = model_error(res, DSMCForward(n_particles=20_000, runs=8))
    assert report["parameters"]["e"]["shift_in_sd"] < dsmc_forward.DOMINANT_SHIFT
    assert report["series_chi"]["theta_r"] < 0.6
    assert res.parameters["e"].status != dsmc_forward.DOMINATES


def test_the_forward_model_is_deterministic_and_enlarged_until_quiet(truth_curve):
    t = T[:11]  # to about 20 collisions per particle
    data = CoolingData(t, {"theta_t": truth_curve[0][:11], "theta_r": truth_curve[1][:11]},
                       {"theta_t": SIGMA * truth_curve[0][:11], "theta_r": SIGMA * truth_curve[1][:11]})
    from continuum.fit import CoolingProblem
    prob = CoolingProblem(data, ModelSetup(SPHERES, "model-ii", "constant"), ("e",), FIXED | TRUTH)
    values = prob.values_at(prob.z0)
    small = DSMCForward(n_particles=1000, runs=4, seed=7)
    a = dsmc_forward.ensemble(prob.setup, values, t, small)
    b = dsmc_forward.ensemble(prob.setup, values, t, small)
    assert all(np.array_equal(a.members[k], b.members[k]) for k in a.members)  # common random numbers
    assert max(dsmc_forward.noise_ratio(prob, a).values()) > dsmc_forward.NOISE_RATIO
    quiet = dsmc_forward.quiet_ensemble(prob, values, small)
    assert quiet.forward.n_particles > small.n_particles
    assert max(dsmc_forward.noise_ratio(prob, quiet).values()) <= dsmc_forward.NOISE_RATIO
    precise = CoolingData(t, data.values, {k: 1e-3 * s for k, s in data.sigma.items()})
    prob2 = CoolingProblem(precise, prob.setup, ("e",), FIXED | TRUTH)
    with pytest.raises(ComputationError, match="particles to bring its noise"):
        dsmc_forward.quiet_ensemble(prob2, values, small)


def test_the_command_line_refines_with_the_dsmc_and_writes_the_model_error(truth_curve, tmp_path, capsys):
    csv = tmp_path / "dsmc.csv"
    write_cooling_csv(csv, _data(truth_curve, 2))
    out = tmp_path / "fit"
    code = cli.main(["fit", str(csv), "--dim", "3", "--diameter", "1e-3", "--density", "1000", "--phi", "0.05",
                     "--restitution", "constant", "--free", "e,beta0", "--mu", "0.6", "--e", "0.9", "--beta0",
                     "0.99", "--theta-t0", "1", "--theta-r0", "1", "--compare", "none", "--profile", "none",
                     "--forward", "dsmc", "--dsmc-runs", "6", "--output", str(out)])
    text = capsys.readouterr().out
    assert code == 0, text
    assert "model error against the DSMC" in text and "DSMC forward model" in text
    doc = json.loads((out / "fit.json").read_text())
    fw = doc["dsmc_forward"]
    assert fw["dsmc"]["runs"] == 6 and fw["converged"]
    assert doc["parameters"]["e"]["interval_method"] == "wald+dsmc noise"
    lo, hi = doc["parameters"]["e"]["ci95"]
    assert lo <= TRUTH["e"] <= hi
    analytic = fw["analytic_model_error"]["parameters"]["e"]
    assert analytic["status"] == dsmc_forward.DOMINATES and math.isfinite(analytic["shift"])
