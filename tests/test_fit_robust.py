"""``granular-cooling fit`` never hangs, never ends in a traceback, never writes a wrong or partial
result, and says when its answer cannot be trusted (issue 29).

The table BAD runs the command line in-process over bad inputs: each is refused with exit status 2
and one stderr line naming the flag or the column, before any curve is computed, and leaves the
working folder as it was (no new empty folder, no changed file). The other tests are the inputs of
the issue that now give an answer, each checked for its content (a scaled curve fits to the same
parameters, an inadequate model says so and widens its intervals, undefined numbers are null), the
bounds on the work (the optimizer's and the profiles' evaluation bounds, honoured and reported),
the output folder as a set (nothing left after a failure or an interruption, --force replaces an
earlier fit's files), and Ctrl-C and SIGTERM in a separate process. Every test runs under a hang
guard (HANG_S): a bound against hangs, not a performance claim.
"""

import ast
import json
import math
import os
import re
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from folder_helpers import tree as _tree

from cases import cli
from closures import Particles
from closures.errors import ComputationError
from continuum.fit import CoolingData, CoolingProblem, ModelSetup, fit_problem, simulate, write_cooling_csv
from continuum.fit import estimate, problem

ROOT = Path(__file__).resolve().parent.parent
MONOLAYER = Particles.monolayer_spheres(2e-3, 7800.0)
#: the hang guard of every test [s]
HANG_S = 60
VA = 0.02 ** 0.5


class Hang(BaseException):
    """Raised by the hang guard (a BaseException, so that no handler of the code under test takes it)."""


@pytest.fixture(autouse=True)
def hang_guard():
    def alarm(signum, frame):
        raise Hang(f"no answer within {HANG_S} s")

    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, HANG_S)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def _csv(path, text):
    path.write_text(text)


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    """The measured curves of the rows, by name (absolute paths)."""
    d = tmp_path_factory.mktemp("data")
    vel = ModelSetup(MONOLAYER, "classical", "velocity")
    curve = simulate(vel, {"e0": 0.9, "A": 0.4, "Va": VA, "phi": 0.2, "theta_t0": 2.5e-2},
                     np.geomspace(0.02, 30, 24), noise=0.03, seed=4)
    write_cooling_csv(d / "vel.csv", curve)
    th, sg = curve.values["theta_t"], curve.sigma["theta_t"]
    for name, f, ft in (("similar", 1e6, 1e-3), ("vel_1e6", 1e6, 1.0), ("vel_1e300", 1e300, 1.0),
                        ("vel_1e-300", 1e-300, 1.0), ("vel_1e30", 1e30, 1.0)):
        write_cooling_csv(d / f"{name}.csv", CoolingData(curve.t * ft, {"theta_t": th * f}, {"theta_t": sg * f}))
    const = ModelSetup(MONOLAYER, "classical", "constant")
    write_cooling_csv(d / "good.csv", simulate(const, {"e": 0.85, "phi": 0.2, "theta_t0": 2.5e-3},
                                               np.linspace(0, 5, 12), noise=0.03, seed=11))
    t40 = np.linspace(0, 5, 40)
    write_cooling_csv(d / "constant.csv", CoolingData(t40, {"theta_t": np.full(40, 0.01)}, {"theta_t": np.full(40, 3e-4)}))
    heat = 1e-3 * (1 + 0.05 * np.geomspace(0.02, 30, 40))
    write_cooling_csv(d / "heating.csv", CoolingData(np.geomspace(0.02, 30, 40), {"theta_t": heat},
                                                     {"theta_t": 0.03 * heat}))
    _csv(d / "two.csv", "t_s,theta_t_m2_s2,sigma_theta_t_m2_s2\n0,1e-2,3e-4\n1,5e-3,2e-4\n")
    _csv(d / "gaps.csv", "t_s,theta_t_m2_s2\n0,1e-2\n0.5,nan\n1,8e-3\n1.5,\n2,6.4e-3\n")
    _csv(d / "rot.csv", "t_s,theta_t_m2_s2,theta_r_m2_s2\n0,1e-2,3e-3\n1,8e-3,2.5e-3\n2,6e-3,2e-3\n")
    _csv(d / "ratio_only.csv", "t_s,theta_r_over_theta_t\n0,0.3\n1,0.31\n2,0.32\n")
    _csv(d / "nan_time.csv", "t_s,theta_t_m2_s2\n0,1e-2\nnan,8e-3\n2,6e-3\n")
    _csv(d / "negsigma.csv", "t_s,theta_t_m2_s2,sigma_theta_t_m2_s2\n0,1e-2,-1e-3\n1,8e-3,1e-3\n")
    _csv(d / "decreasing.csv", "t_s,theta_t_m2_s2\n0,1e-2\n2,8e-3\n1,6e-3\n")
    _csv(d / "single.csv", "t_s,theta_t_m2_s2\n0.5,1e-2\n")
    _csv(d / "single_t0.csv", "t_s,theta_t_m2_s2\n0,1e-2\n")
    _csv(d / "allnan.csv", "t_s,theta_t_m2_s2\n0,nan\n1,\n")
    _csv(d / "tinysigma.csv", "t_s,theta_t_m2_s2,sigma_theta_t_m2_s2\n0,1e-2,1e-300\n1,8e-3,1e-300\n2,6e-3,1e-300\n")
    _csv(d / "late.csv", "t_s,theta_t_m2_s2\n0,1e-2\n1,8e-3\n1e300,6e-3\n")
    _csv(d / "infinite.csv", "t_s,theta_t_m2_s2\n0,1e-2\n1,inf\n")
    _csv(d / "text.csv", "t_s,theta_t_m2_s2\n0,1e-2\n1,warm\n")
    _csv(d / "zero_no_sigma.csv", "t_s,theta_t_m2_s2,theta_r_m2_s2\n0,1e-2,0\n1,8e-3,1e-3\n2,6e-3,1e-3\n")
    _csv(d / "negative.csv", "t_s,theta_t_m2_s2\n0,1e-2\n1,-8e-3\n")
    return d


@pytest.fixture()
def workdir(tmp_path, monkeypatch):
    """A working folder with a file, an earlier fit's folder and an empty folder."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("not a folder")
    (tmp_path / "earlier").mkdir()
    (tmp_path / "earlier" / "fit.json").write_text("{}")
    return tmp_path


def _argv(args, data):
    return ["fit"] + [str(data / a[5:]) if a.startswith("DATA:") else a for a in args]


# (arguments after "fit"; DATA:name is a file of the data fixture), text the one stderr line must hold
BAD = [
    # temperatures outside the physical range: one line naming the column and the range (item 1)
    (["DATA:vel_1e300.csv", "--free", "e0,mu,beta0"], "column theta_t_m2_s2"),
    (["DATA:vel_1e-300.csv", "--free", "e0,mu,beta0"], "column theta_t_m2_s2"),
    (["DATA:vel_1e30.csv", "--free", "e0,mu,beta0"], "column theta_t_m2_s2"),
    (["DATA:late.csv", "--free", "e0"], "column t_s"),
    (["DATA:tinysigma.csv", "--free", "e0"], "column sigma_theta_t_m2_s2"),
    # flags that would not act (item 6)
    (["DATA:good.csv", "--model", "model-i", "--free", "e0", "--theta-r0", "0.01"], "--theta-r0"),
    (["DATA:good.csv", "--model", "model-i", "--free", "e0", "--theta-r0", "equilibrium"], "--theta-r0"),
    (["DATA:good.csv", "--model", "classical", "--free", "e0", "--theta-r0", "0.01", "--compare", "none"],
     "--theta-r0"),
    (["DATA:good.csv", "--restitution", "constant", "--free", "e", "--e0", "0.9"], "--e0"),
    (["DATA:good.csv", "--restitution", "constant", "--free", "e", "--A", "0.3"], "--A"),
    (["DATA:good.csv", "--restitution", "constant", "--free", "e", "--Va", "0.2"], "--Va"),
    (["DATA:good.csv", "--free", "e0", "--e", "0.8"], "--e"),
    (["DATA:good.csv", "--free", "e0", "--e", "0.8", "--compare", "classical/constant"], "--e"),  # takes e0
    (["DATA:good.csv", "--model", "classical", "--free", "e0", "--mu", "0.3"], "--mu"),
    (["DATA:good.csv", "--model", "classical", "--free", "e0", "--beta0", "0.3", "--compare", "none"], "--beta0"),
    (["DATA:good.csv", "--model", "jenkins-zhang", "--restitution", "constant", "--free", "e", "--beta0", "0.3"],
     "--beta0"),
    (["DATA:good.csv", "--model", "classical", "--free", "e0", "--q", "0.5"], "--q"),
    (["DATA:good.csv", "--model", "classical", "--free", "e0", "--compare", "none", "--holdout", "0.3"], "--holdout"),
    (["DATA:rot.csv", "--model", "classical", "--free", "e0", "--series", "theta_r"], "--series"),
    # bad values and names
    (["DATA:good.csv", "--free", "e0", "--holdout", "1.5"], "--holdout"),
    (["DATA:good.csv", "--free", "e0", "--holdout", "nan"], "--holdout"),
    (["DATA:good.csv", "--free", "e0", "--series", "theta_r"], "--series"),  # not in the file
    (["DATA:good.csv", "--free", "e0", "--series", "bogus"], "--series"),
    (["DATA:good.csv", "--free", "e0", "--series", "theta_t,theta_t"], "--series"),
    (["DATA:good.csv", "--free", "e0,e0"], "--free"),
    (["DATA:good.csv", "--free", "e0,bogus"], "--free"),
    (["DATA:good.csv", "--free", ","], "--free"),
    (["DATA:good.csv", "--model", "model-i", "--free", "theta_r0"], "--free"),
    (["DATA:good.csv", "--free", "e0", "--bounds", "e0=0:2"], "--bounds"),  # outside the physical range
    (["DATA:good.csv", "--free", "e0", "--bounds", "theta_t0=1e-3:1e20"], "--bounds"),  # beyond (c/10)^2
    (["DATA:good.csv", "--free", "e0", "--bounds", "mu=0:2"], "--bounds"),  # not free
    (["DATA:good.csv", "--free", "e0", "--bounds", "e0=0.5"], "--bounds"),
    (["DATA:good.csv", "--free", "e0", "--bounds", "e0=0.5:1,e0=0.6:1"], "--bounds"),
    (["DATA:good.csv", "--free", "e0", "--bounds", "e0=0.5:nan"], "--bounds"),
    (["DATA:good.csv", "--free", "e0", "--bounds", "e0=0.95:1"], "--e0"),  # the default guess lies outside
    (["DATA:good.csv", "--free", "e0", "--mu", "nan"], "--mu"),
    (["DATA:good.csv", "--free", "e0", "--mu", "-1"], "--mu"),
    (["DATA:good.csv", "--free", "e0", "--phi", "0.9"], "--phi"),
    (["DATA:good.csv", "--free", "e0", "--theta-t0", "-1"], "--theta-t0"),
    (["DATA:good.csv", "--free", "e0", "--theta-t0", "1e300"], "--theta-t0"),
    (["DATA:good.csv", "--free", "e0", "--theta-t0", "warm"], "--theta-t0"),
    (["DATA:good.csv", "--free", "e0", "--theta-r0", "warm"], "--theta-r0"),
    (["DATA:good.csv", "--free", "e0", "--dim", "3", "--q", "0.9"], "--q"),
    (["DATA:good.csv", "--free", "e0", "--diameter", "0"], "--diameter"),
    (["DATA:good.csv", "--free", "e0", "--density", "-1"], "--density"),
    (["DATA:good.csv", "--free", "e", "--model", "jenkins-zhang"], "--restitution"),  # a fit in a constant e
    (["DATA:good.csv", "--free", "e0", "--model", "bogus"], "--model"),
    (["DATA:good.csv", "--free", "e0", "--profile", "some"], "--profile"),
    (["DATA:good.csv", "--free", "e0", "--compare", "model-x/constant"], "--compare"),
    (["DATA:good.csv", "--free", "e0", "--compare", "classical/velocity,classical/velocity"], "--compare"),
    (["DATA:ratio_only.csv", "--free", "mu"], "--theta-t0"),
    # the DSMC forward model and the corrected model (issue 28)
    (["DATA:good.csv", "--free", "e0", "--model", "classical", "--forward", "dsmc"], "--forward"),
    (["DATA:good.csv", "--free", "e0", "--model", "model-i", "--model-error"], "--model-error"),
    (["DATA:good.csv", "--free", "e0", "--dsmc-runs", "4"], "--dsmc-runs"),  # no DSMC asked for
    (["DATA:good.csv", "--free", "e0", "--forward", "dsmc", "--dsmc-runs", "1"], "--dsmc-runs"),
    (["DATA:good.csv", "--free", "e0", "--forward", "dsmc", "--dsmc-particles", "10"], "--dsmc-particles"),
    (["DATA:good.csv", "--free", "e0", "--model-error", "--dsmc-particles", "1000000"], "--dsmc-particles"),
    (["DATA:good.csv", "--free", "e0", "--forward", "dsmc", "--dsmc-seed", "-1"], "--dsmc-seed"),
    (["DATA:good.csv", "--free", "e0", "--forward", "particles"], "--forward"),
    (["DATA:good.csv", "--free", "e0,A", "--model", "model-ii-sonine"], "--restitution"),  # e(v) tables per trial
    (["DATA:single.csv", "--free", "e0"], "--free"),  # 1 point cannot determine 2 parameters
    # the output folder
    (["DATA:good.csv", "--free", "e0", "--output", ""], "--output"),
    (["DATA:good.csv", "--free", "e0", "--output", "afile"], "--output"),
    (["DATA:good.csv", "--free", "e0", "--output", "afile/below"], "--output"),
    (["DATA:good.csv", "--free", "e0", "--output", "earlier"], "--force"),
    (["DATA:good.csv", "--free", "e0", "--output", "/sys/kernel", "--force"], "--output"),
    (["DATA:good.csv", "--free", "e0", "--output", "/sys/granular-cooling-test"], "--output"),
    # malformed files: the line and the column
    (["DATA:missing.csv", "--free", "e0"], "does not exist"),
    (["DATA:nan_time.csv", "--free", "e0"], "column 1 (t_s): the time is missing"),
    (["DATA:negsigma.csv", "--free", "e0"], "column 3 (sigma_theta_t_m2_s2)"),
    (["DATA:decreasing.csv", "--free", "e0"], "column 1 (t_s): times must increase"),
    (["DATA:single_t0.csv", "--free", "e0"], "t > 0"),
    (["DATA:allnan.csv", "--free", "e0"], "no value in the whole column"),
    (["DATA:infinite.csv", "--free", "e0"], "column 2 (theta_t_m2_s2): 'inf' is not finite"),
    (["DATA:text.csv", "--free", "e0"], "column 2 (theta_t_m2_s2): 'warm' is not a number"),
    (["DATA:negative.csv", "--free", "e0"], "column 2 (theta_t_m2_s2)"),
    (["DATA:zero_no_sigma.csv", "--model", "model-ii", "--free", "e0", "--series", "theta_t,theta_r"],
     "column 3 (theta_r_m2_s2): 0.0 m^2/s^2: must be >= 0 (with a sigma column)"),
    ([], "the following arguments are required"),
]


def test_bad_input_table_is_large_enough():
    assert len(BAD) >= 50
    assert len({tuple(a) for a, _ in BAD}) == len(BAD)


@pytest.mark.parametrize("args,named", BAD, ids=[" ".join(a) or "(nothing)" for a, _ in BAD])
def test_bad_input_is_one_line_exit_2_nothing_computed_or_written(args, named, data, workdir, capsys, monkeypatch):
    def no_curve(*a, **k):
        raise AssertionError("a cooling curve was computed for a bad input")

    monkeypatch.setattr(problem, "cool", no_curve)
    before = _tree(workdir)
    start = time.monotonic()
    code = cli.main(_argv(args, data))
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1, err
    assert "Traceback" not in err and named in lines[0], lines[0]
    assert lines[0].startswith("granular-cooling")
    assert _tree(workdir) == before  # no new (empty) folder, no changed file
    assert time.monotonic() - start < HANG_S


def test_a_temperature_outside_the_physical_range_names_the_range(data, workdir, capsys):
    assert cli.main(_argv(["DATA:vel_1e300.csv", "--free", "e0"], data)) == 2
    line = capsys.readouterr().err.strip()
    lo, hi = problem.temperature_range(MONOLAYER)
    assert f"valid range [{lo:.3g}, {hi:.3g}] m^2/s^2" in line and "Brownian" in line
    assert hi == pytest.approx((0.1 * 299792458.0) ** 2) and 1e-17 < lo < 1e-15  # k_B 293 K / 3.3e-5 kg


# -- inputs of the issue that now give an answer ------------------------------------------------------
def _fit(args, data, tmp_path, capsys, name="out"):
    """Run ``fit`` in-process into tmp_path/name; (exit status, stdout, fit.json or None)."""
    out = tmp_path / name
    code = cli.main(_argv(args, data) + ["--output", str(out)])
    text = capsys.readouterr()
    assert "Traceback" not in text.err
    doc = json.loads((out / "fit.json").read_text()) if (out / "fit.json").exists() else None
    return code, text.out, doc


def _table(stdout):
    """The parameter lines of the printed table."""
    lines = stdout.splitlines()
    head = next(i for i, s in enumerate(lines) if s.strip().startswith("parameter"))
    end = next(i for i, s in enumerate(lines) if s.strip().startswith("chi2"))
    return lines[head + 1:end]


def test_a_scaled_curve_fits_to_the_same_parameters(data, tmp_path, capsys):
    """Theta x 1e6, t x 1e-3 and Va x 1e3 is the same physics (the similarity of continuum.fit.problem):
    e0 and A come out equal to the unscaled fit's, theta_t0 scaled by 1e6 (was a hang in solve_ivp)."""
    base = ["--model", "classical", "--free", "e0,A", "--profile", "none", "--compare", "none"]
    code0, _, doc0 = _fit(["DATA:vel.csv"] + base, data, tmp_path, capsys, "unscaled")
    code1, _, doc1 = _fit(["DATA:similar.csv", "--Va", repr(VA * 1e3)] + base, data, tmp_path, capsys, "scaled")
    assert code0 == code1 == 0
    p0, p1 = doc0["parameters"], doc1["parameters"]
    for name in ("e0", "A"):
        assert p1[name]["value"] == pytest.approx(p0[name]["value"], rel=1e-6)
        assert p1[name]["ci95"] == pytest.approx(p0[name]["ci95"], rel=1e-5)
        assert p0[name]["status"] == "determined"
    assert p1["theta_t0"]["value"] == pytest.approx(1e6 * p0["theta_t0"]["value"], rel=1e-6)
    assert doc1["criterion"]["chi2"] == pytest.approx(doc0["criterion"]["chi2"], rel=1e-6)
    assert abs(p0["e0"]["value"] - 0.9) < 0.02 and doc0["goodness_of_fit"]["verdict"] == "adequate"


def test_a_curve_a_million_times_hotter_is_fitted_and_called_inadequate(data, tmp_path, capsys):
    """Theta x 1e6 alone is another curve: at 130 m/s impacts e = e0, and no e0 <= 1 cools that slowly.
    The fit ends (it hung) at e0 near 1 and says the model is inadequate."""
    code, out, doc = _fit(["DATA:vel_1e6.csv", "--model", "classical", "--free", "e0", "--compare", "none"],
                          data, tmp_path, capsys)
    assert code == 0
    assert doc["goodness_of_fit"]["verdict"] == "model inadequate" and doc["goodness_of_fit"]["p_upper"] < 1e-3
    assert doc["parameters"]["e0"]["value"] > 0.999
    assert "warning: model inadequate" in out


def test_an_inadequate_model_says_so_and_widens_its_intervals(data, tmp_path, capsys):
    """The issue's constant Theta_T = 0.01 (40 points, sigma 3e-4): Model II with e(v) (A = 0.4 fixed) cannot
    stay constant. It was reported "determined" with theta_t0 in an interval excluding 0.01 and chi2 = 25841.
    Now: the chi^2 test fails, the covariance is scaled by chi2/dof (Birge), no status "determined"."""
    code, out, doc = _fit(["DATA:constant.csv", "--free", "e0,mu,beta0", "--compare", "none"], data, tmp_path, capsys)
    assert code == 0
    g = doc["goodness_of_fit"]
    assert g["verdict"] == "model inadequate" and g["tested"] and g["dof"] == 36 and g["p_upper"] < 1e-3
    assert doc["covariance_inflation"] == pytest.approx(doc["criterion"]["chi2"] / 36, rel=1e-12)
    assert g["birge_ratio"] == pytest.approx(math.sqrt(doc["covariance_inflation"]), rel=1e-12)
    for name, p in doc["parameters"].items():
        assert p["status"] == "model inadequate" and not p["determined"], name
    lo, hi = doc["parameters"]["theta_t0"]["ci95"]
    assert lo < 0.01 < hi
    assert any(w.startswith("model inadequate") for w in doc["warnings"])
    assert "warning: model inadequate" in out
    assert not any(re.search(r"\bdetermined\b", line) for line in _table(out)), _table(out)
    combos = [c["status"] for c in doc["identifiability"]["combinations"]]
    assert "determined" not in combos


def test_an_adequate_fit_is_not_flagged(data, tmp_path, capsys):
    code, out, doc = _fit(["DATA:good.csv", "--model", "classical", "--restitution", "constant", "--free", "e",
                           "--compare", "none"], data, tmp_path, capsys)
    assert code == 0 and doc["goodness_of_fit"]["verdict"] == "adequate" and doc["covariance_inflation"] == 1.0
    assert doc["parameters"]["e"]["status"] == "determined" and doc["warnings"] == []


@pytest.mark.parametrize("args", [
    ["DATA:heating.csv", "--free", "e0,mu,beta0", "--compare", "none"],  # --profile auto took forever
    ["DATA:constant.csv", "--model", "classical", "--free", "e0,A,Va", "--profile", "all", "--compare", "none"],
], ids=["heating-profile-auto", "constant-profile-all"])
def test_curves_no_cooling_model_follows_end_with_an_answer(args, data, tmp_path, capsys):
    start = time.monotonic()
    code, out, doc = _fit(args, data, tmp_path, capsys)
    assert code == 0 and time.monotonic() - start < HANG_S
    assert doc["goodness_of_fit"]["verdict"] in ("model inadequate", "sigma overestimated")
    assert doc["warnings"] and all(("warning: " + w.split(":")[0]) in out for w in doc["warnings"])
    if "heating" in args[0]:  # Theta_T rises: e0 pushed to its bound 1, and said so
        assert doc["parameters"]["e0"]["value"] == pytest.approx(1.0, abs=1e-12)
        assert any(w.startswith("e0 = 1 lies at a bound") for w in doc["warnings"])
    else:  # e0 = 1, A = 0 keeps Theta_T constant: chi2 = 0, far below its 36 degrees of freedom
        assert doc["criterion"]["chi2"] < 1e-6 and set(doc["profiles"]) == {"e0", "A", "Va", "theta_t0"}


@pytest.mark.parametrize("csv,args,n", [
    ("two.csv", ["--model", "classical", "--restitution", "constant", "--free", "e", "--theta-t0", "0.01"], 2),
    ("gaps.csv", ["--model", "classical", "--restitution", "constant", "--free", "e"], 3),
])
def test_undefined_criteria_are_null_in_json_and_undefined_on_stdout(csv, args, n, data, tmp_path, capsys):
    """A two-point fit (and three points for e and theta_t0, empty cells not measured) has
    n - k - 1 <= 0: AICc is undefined (it failed writing fit.json on inf)."""
    code, out, doc = _fit([f"DATA:{csv}"] + args + ["--compare", "none"], data, tmp_path, capsys)
    assert code == 0
    assert doc["criterion"]["n_points"] == n and doc["criterion"]["aicc"] is None
    assert "AICc undefined" in out
    text = (tmp_path / "out" / "fit.json").read_text()
    assert "NaN" not in text and "Infinity" not in text


def test_json_writes_every_non_finite_number_as_null():
    doc = estimate.jsonable({"a": math.nan, "b": [1.0, math.inf, (np.float64(-math.inf), 2)], "c": np.array([np.nan, 1.0]),
                             "d": "equilibrium", "e": None, "f": np.int64(3)})
    assert doc == {"a": None, "b": [1.0, None, [None, 2]], "c": [None, 1.0], "d": "equilibrium", "e": None, "f": 3}


def test_a_comparison_with_undefined_aicc_lists_the_candidate_as_not_ranked(data, tmp_path, capsys):
    code, out, doc = _fit(["DATA:two.csv", "--model", "classical", "--restitution", "constant", "--free", "e",
                           "--theta-t0", "0.01", "--compare", "classical/constant", "--holdout", "0"],
                          data, tmp_path, capsys)
    assert code == 0 and doc["ranking"]["ranking"] == []
    assert "AICc undefined" in doc["ranking"]["not_ranked"][0]["status"]


def test_a_flag_a_named_candidate_uses_is_accepted(data, tmp_path, capsys):
    """--mu with classical KT acts on the named Jenkins-Zhang candidate; --theta-r0 with Model I on Model II."""
    code, _, doc = _fit(["DATA:good.csv", "--model", "classical", "--restitution", "constant", "--free", "e",
                         "--mu", "0.1", "--compare", "jenkins-zhang/constant", "--profile", "none"],
                        data, tmp_path, capsys, "mu")
    assert code == 0
    jz = [r for r in doc["ranking"]["ranking"] if r["label"] == "jenkins-zhang/constant"][0]
    assert jz["chi2"] is not None and doc["arguments"]["mu"] == 0.1
    assert doc["arguments"]["A"] is None  # a flag not typed: None in the record, its default applies


# -- the bounds on the work -----------------------------------------------------------------------------
@pytest.fixture()
def velocity_problem(data):
    from continuum.fit import read_cooling_csv
    setup = ModelSetup(MONOLAYER, "classical", "velocity")
    return CoolingProblem(read_cooling_csv(data / "vel.csv"), setup, ["e0", "A", "theta_t0"],
                          {"e0": 0.7, "A": 0.2, "phi": 0.2, "Va": VA})


def test_the_optimizer_stops_at_its_evaluation_bound_and_says_so(velocity_problem):
    res = fit_problem(velocity_problem, profile="none", max_solves=6)
    assert not res.converged and res.optimizer["status"] == estimate.LIMIT_STATUS
    assert res.optimizer["ode_solves"] == 1 + 6 + 1  # the start, the bound, the check of the best point
    assert any("bound of 6 model evaluations" in w and "not an optimum" in w for w in res.warnings)
    assert all(p.status == "not converged" for p in res.parameters.values())
    assert res.summary()["converged"] is False
    assert res.chi2 <= float(np.sum(velocity_problem.residuals(velocity_problem.z0) ** 2))  # the best point seen


def test_a_profile_stops_at_its_evaluation_bound_and_leaves_that_end_open(velocity_problem, monkeypatch):
    monkeypatch.setattr(estimate, "PROFILE_SOLVES_PER_PARAMETER", 1)
    res = fit_problem(velocity_problem, profile="all")
    assert res.converged
    for name, prof in res.profiles.items():
        assert prof.ends == ("evaluation limit", "evaluation limit") and prof.interval == (None, None), name
        assert res.parameters[name].status == "undetermined"
    assert sum("stopped at its bound" in w for w in res.warnings) == 3


def test_an_ode_solve_is_bounded(monkeypatch):
    """BoundedDOP853 raises instead of stepping on (theta_t0 = 1e252 m^2/s^2 spun forever in solve_ivp)."""
    from continuum.homogeneous import cool
    setup = ModelSetup(MONOLAYER, "model-ii", "velocity")
    model = setup.make({"e0": 0.9, "A": 0.4, "Va": VA, "mu": 0.6, "beta0": 0.1})
    with pytest.raises(ComputationError, match="cooling ODE"):
        with np.errstate(all="ignore"):
            cool(model, 0.2, 1e252, 30.0, t_eval=np.geomspace(0.02, 30, 40), rtol=1e-10, atol=1e-12,
                 method=problem.BoundedDOP853)
    monkeypatch.setattr(problem, "MAX_RHS_EVALUATIONS", 50)
    with pytest.raises(ComputationError, match="more than 50 evaluations"):
        cool(model, 0.2, 2.5e-2, 30.0, t_eval=np.geomspace(0.02, 30, 40), method=problem.BoundedDOP853)


def test_the_search_range_keeps_the_optimizer_in_computable_values(velocity_problem):
    prob = velocity_problem
    j = prob.free.index("theta_t0")
    lo, hi = prob.data_range
    assert math.exp(prob.z_upper[j]) == pytest.approx(hi * problem.SEARCH_FACTOR)
    assert math.exp(prob.z_lower[j]) == pytest.approx(lo / problem.SEARCH_FACTOR)
    assert prob.end_kinds[j] == ("search limit", "search limit")
    assert prob.end_kinds[prob.free.index("e0")] == ("bound", "bound")


# -- the output folder as a set -------------------------------------------------------------------------
QUICK = ["--model", "classical", "--restitution", "constant", "--free", "e", "--profile", "none", "--compare", "none"]


def test_a_failed_fit_leaves_no_folder(data, workdir, capsys, monkeypatch):
    import cases.fit

    def fails(*a, **k):
        raise ComputationError("the cooling ODE failed (test)")

    monkeypatch.setattr(cases.fit, "fit_problem", fails)
    before = _tree(workdir)
    assert cli.main(_argv(["DATA:good.csv", "--output", "new/fit"] + QUICK, data)) == 1
    assert capsys.readouterr().err.strip().splitlines() == ["granular-cooling: error: the cooling ODE failed (test)"]
    assert _tree(workdir) == before


@pytest.mark.parametrize("output", ["new/nested/fit", "empty"])
@pytest.mark.parametrize("stop", [KeyboardInterrupt, ComputationError])
def test_an_interruption_while_writing_leaves_nothing(output, stop, data, workdir, capsys, monkeypatch):
    """Ctrl-C (or a failure) while the figures are drawn: the staging folder goes, nothing else changes."""
    (workdir / "empty").mkdir()
    before = _tree(workdir)

    def interrupted(path, result):
        assert path.parent != workdir / output  # drawn into a staging folder
        raise stop("drawing interrupted (test)")

    monkeypatch.setattr("continuum.fit.plots.corner_png", interrupted)
    code = cli.main(_argv(["DATA:good.csv", "--output", output] + QUICK, data))
    err = capsys.readouterr().err.strip().splitlines()
    assert (code, len(err)) == ((130, 1) if stop is KeyboardInterrupt else (1, 1)), err
    after = _tree(workdir)
    if output == "empty":  # the folder itself held the staging subfolder for a moment
        after["empty"], before["empty"] = after["empty"][:2], before["empty"][:2]
    assert after == before


def test_a_library_that_turns_ctrl_c_into_another_error_still_exits_130(data, workdir, capsys, monkeypatch):
    """numba interrupted while compiling raises a RuntimeError while it unwinds the KeyboardInterrupt."""
    import cases.fit

    def compile_interrupted(*a, **k):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt:
            raise RuntimeError("no compiled object yet (test)")

    monkeypatch.setattr(cases.fit, "fit_problem", compile_interrupted)
    before = _tree(workdir)
    assert cli.main(_argv(["DATA:good.csv", "--output", "new"] + QUICK, data)) == 130
    assert capsys.readouterr().err.strip().splitlines() == ["granular-cooling: interrupted (Ctrl-C)"]
    assert _tree(workdir) == before


def test_force_replaces_an_earlier_fits_files_and_keeps_the_users(data, workdir, capsys):
    out = workdir / "earlier"
    (out / "profile.png").write_bytes(b"an earlier fit's profile")
    (out / "notes.txt").write_text("the user's")
    assert cli.main(_argv(["DATA:good.csv", "--output", "earlier", "--force"] + QUICK, data)) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted(["corner.png", "fit.json", "fit.png", "fit_curve.csv", "notes.txt", "params.json"])
    assert json.loads((out / "fit.json").read_text())["parameters"]["e"]["status"] == "determined"
    assert json.loads((out / "params.json").read_text())["files"] == ["fit.json", "fit.png", "corner.png",
                                                                      "fit_curve.csv", "params.json"]
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no staging folder left


def test_a_new_nested_folder_appears_complete_with_the_usual_permissions(data, workdir, capsys):
    old = os.umask(0o022)
    try:
        assert cli.main(_argv(["DATA:good.csv", "--output", "a/b/fit"] + QUICK, data)) == 0
    finally:
        os.umask(old)
    assert sorted(p.name for p in (workdir / "a" / "b" / "fit").iterdir()) == sorted(
        ["corner.png", "fit.json", "fit.png", "fit_curve.csv", "params.json"])
    for d in ("a", "a/b", "a/b/fit"):
        assert stat.S_IMODE((workdir / d).stat().st_mode) == 0o755, d
    assert not [p for p in workdir.iterdir() if p.name.startswith(".")]


# -- Ctrl-C and SIGTERM in a separate process ---------------------------------------------------------------
@pytest.mark.parametrize("sig,code,line", [
    (signal.SIGINT, 130, "granular-cooling: interrupted (Ctrl-C)"),
    (signal.SIGTERM, 143, "granular-cooling: terminated (SIGTERM)"),
], ids=["SIGINT", "SIGTERM"])
def test_an_interrupted_fit_exits_at_once_and_leaves_no_folder(sig, code, line, data, tmp_path):
    """The signal 0.5 s after the fit started computing (its first line): the exit status within 2 s, one line
    on stderr, no output folder and no staging folder."""
    out = tmp_path / "new" / "fit"
    argv = _argv(["DATA:vel.csv", "--model", "model-ii", "--free", "e0,A,Va,mu,beta0", "--profile", "all",
                  "--output", str(out)], data)
    # the kernels compiled into numba's cache first (a signal while numba compiles waits for it)
    problem.model_curves(ModelSetup(MONOLAYER, "model-ii", "velocity"),
                         {"e0": 0.9, "A": 0.4, "Va": VA, "mu": 0.6, "beta0": 0.1, "phi": 0.2, "theta_t0": 2.5e-2},
                         np.geomspace(0.02, 30, 5))
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    proc = subprocess.Popen([sys.executable, "-m", "cases.cli"] + argv, cwd=ROOT, env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        first = proc.stdout.readline()
        assert first.startswith("fit: "), first + proc.stderr.read()
        time.sleep(0.5)
        assert proc.poll() is None, "the fit ended before the signal"
        proc.send_signal(sig)
        sent = time.monotonic()
        _, err = proc.communicate(timeout=HANG_S)
        latency = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == code, err
    assert err.strip().splitlines() == [line]
    assert latency < 2.0, latency
    assert list(tmp_path.iterdir()) == []


def test_a_signal_while_numba_compiles_is_sent_again_when_it_returns():
    """Raised inside numba's compiler, KeyboardInterrupt lands in an llvmlite ctypes callback, is dropped and
    leaves numba half built (a RuntimeError traceback later): cases.fit defers it until the compiler returns.
    A stand-in compiler (code in a file under .../numba/) signals itself and runs on for 0.3 s."""
    import cases.fit as fit_command

    src = ("def compiling(seconds):\n    import os, signal, time\n    os.kill(os.getpid(), signal.SIGINT)\n"
           "    end = time.monotonic() + seconds\n    while time.monotonic() < end:\n        pass\n"
           "    return 'compiled'\n")
    space = {}
    exec(compile(src, os.path.join(os.sep, "site-packages", "numba", "core", "stand_in.py"), "exec"), space)
    before = signal.getsignal(signal.SIGINT)
    with fit_command._interrupts():
        assert space["compiling"](0.3) == "compiled"  # not interrupted inside the compiler
        start = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            while time.monotonic() - start < 10:
                time.sleep(0.01)
        assert time.monotonic() - start < 1.0  # ... but right after it
    assert signal.getsignal(signal.SIGINT) is before  # the handler is the caller's again


# -- no handler swallows Ctrl-C ---------------------------------------------------------------------------
def test_no_handler_in_fit_swallows_keyboard_interrupt():
    """A bare ``except:`` or ``except BaseException``/``KeyboardInterrupt`` in the fit's code must re-raise."""
    files = sorted((ROOT / "continuum" / "fit").glob("*.py")) + [ROOT / "cases" / "fit.py"]
    for path in files:
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.ExceptHandler):
                continue
            names = {n.id for n in ast.walk(node.type) if isinstance(n, ast.Name)} if node.type else {"(bare)"}
            if names & {"(bare)", "BaseException", "KeyboardInterrupt"}:
                assert any(isinstance(n, ast.Raise) for n in ast.walk(node)), f"{path.name}:{node.lineno}"


def test_the_fit_is_pure_python_around_the_compiled_rates():
    """The ODE's right-hand side is Python calling a compiled scalar kernel (Ctrl-C is seen between calls):
    the fit compiles nothing of its own."""
    for path in (ROOT / "continuum" / "fit").glob("*.py"):
        text = path.read_text()
        assert "njit" not in text and "@kernel" not in text, path.name
