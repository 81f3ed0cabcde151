"""The speed-against-accuracy benchmarks run (quick mode) and measure sensible errors.

Nothing here asserts a time: the machine is shared and timings are what the benchmarks
report, not what they guarantee. Each benchmark runs in its own process, as a user runs it.
"""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from continuum.io.files import read_csv

BENCH = Path(__file__).resolve().parent.parent / "benchmarks"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def run_quick(script, out):
    proc = subprocess.run([sys.executable, str(BENCH / script), "--quick", "--output", str(out)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return proc.stdout


def assert_png(path):
    assert path.is_file() and path.stat().st_size > 10_000
    assert path.read_bytes()[:8] == PNG_MAGIC


@pytest.fixture(scope="module")
def work_precision(tmp_path_factory):
    out = tmp_path_factory.mktemp("wp")
    stdout = run_quick("bench_work_precision_ode.py", out)
    return out, stdout


@pytest.fixture(scope="module")
def levels(tmp_path_factory):
    out = tmp_path_factory.mktemp("levels")
    stdout = run_quick("bench_levels.py", out)
    return out, stdout


def test_work_precision_files_and_errors(work_precision):
    out, stdout = work_precision
    assert_png(out / "work_precision_ode.png")
    cols, comments = read_csv(out / "work_precision_ode.csv")
    assert any("reference converged" in c for c in comments)
    scene, method, rtol, err, nfev = (cols[k] for k in ("scene", "method", "rtol", "error", "nfev"))
    assert set(scene) == {"a", "b", "c"}
    assert set(method) == {"RK45", "DOP853", "Radau", "BDF", "LSODA", "closed_form"}
    assert np.all(np.isfinite(err)) and np.all(err >= 0) and np.all(np.isfinite(cols["median_s"]))
    ode = method != "closed_form"
    assert np.all(nfev[ode] > 0)
    # (a) the closed form is at round-off against the 40-digit Haff law, and so is every ODE
    # method (u = Theta^-1/2 is linear in t there)
    closed = method == "closed_form"
    assert closed.sum() == 1 and scene[closed][0] == "a" and err[closed][0] < 1e-12
    assert np.all(err[(scene == "a") & ode] < 1e-11)
    # (b), (c): DOP853's error falls as the tolerance tightens, and tracks it
    for s in ("b", "c"):
        sel = (scene == s) & (method == "DOP853")
        order = np.argsort(-rtol[sel])
        e = err[sel][order]
        assert len(e) >= 3 and np.all(np.diff(e) < 0), e
        assert e[-1] < 1e-8 and e[0] < 1e-2
        # every method gets better from its loosest to its tightest tolerance
        for m in ("RK45", "Radau", "BDF", "LSODA"):
            sm = (scene == s) & (method == m)
            assert err[sm][np.argmin(rtol[sm])] < err[sm][np.argmax(rtol[sm])]
    summary, _ = read_csv(out / "work_precision_ode_summary.csv")
    assert np.all(summary["error"] <= summary["target_error"])
    assert "fastest at a given error" in stdout


def test_levels_files_and_errors(levels):
    out, stdout = levels
    assert_png(out / "levels.png")
    cols, comments = read_csv(out / "levels.csv")
    lev, err = cols["level"], cols["error"]
    assert set(lev) == {0, 1, 2}
    assert np.all(np.isfinite(err)) and np.all(err <= 1e-6)  # every level at the stated accuracy
    assert np.all(err[lev == 0] < 1e-12)
    field = lev == 2
    solver = cols["solver"]
    assert set(solver[field]) == {"scipy", "fused"}  # py-pde's scipy and the scenes' default solver
    fused = field & (solver == "fused")
    assert len(set(cols["cells"][fused])) >= 2
    # a uniform field is a stack of identical ODEs: the grid size does not change the error. The
    # fused step is Haff's exact step there: round-off at its default accuracy on every grid
    assert np.all(err[fused] < 1e-12)
    assert np.all(cols["accuracy"][fused] == 0.05)
    # scipy (RK45) reaches the target at a finite rtol, with an error of the order of that rtol
    sp = field & (solver == "scipy")
    assert sp.sum() >= 1 and np.all((err[sp] > 1e-9) & (err[sp] <= 1e-6))
    assert np.all(cols["nfev"][field] > 0)
    for k in ("median_s", "integrate_s", "first_s"):
        assert np.all(np.isfinite(cols[k][field]))
    # the report says which path compiles per run (timings themselves are not asserted here)
    assert "compile per run_field" in stdout and "setup (no compile) per run_field" in stdout


@pytest.fixture(scope="module")
def hydro(tmp_path_factory):
    out = tmp_path_factory.mktemp("hydro")
    stdout = run_quick("bench_hydro.py", out)
    return out, stdout


def test_hydro_benchmark_files_and_physics(hydro):
    out, stdout = hydro
    assert_png(out / "hydro.png")
    cols, comments = read_csv(out / "hydro_step.csv")
    assert set(cols["candidate"]) == {"hydro", "fused", "hand"}
    assert np.all(np.isfinite(cols["ns_per_cell_step"]))
    # the hand kernel computes the package's step (to round-off), so the ratio compares like with like
    diff = [float(c.split()[-1]) for c in comments if c.startswith("hand vs package one step max rel diff")]
    assert len(diff) == 1 and diff[0] < 1e-13
    assert "bench_hydro.py --quick" in stdout
    prof, _ = read_csv(out / "hydro_profile.csv")
    assert {"primitives", "ghosts", "cell_coefficients", "rhs", "sink", "checks", "copies_updates"} <= set(prof["part"])
    # shock tube: the L1 error falls with N at the order of tests/test_hydro.py, for both gammas
    st, _ = read_csv(out / "hydro_shock_tube.csv")
    for gamma in (5.0 / 3.0, 2.0):
        sel = np.isclose(st["gamma"], gamma)
        err = st["l1_error"][sel][np.argsort(st["cells"][sel])]
        assert len(err) >= 3 and np.all(np.diff(err) < 0), err
        orders = np.log2(err[:-1] / err[1:])
        assert np.all((orders > 0.6) & (orders < 1.2)), orders
    # shear mode: the mode grows, and the rate converges to the linear theory as the grid refines
    sm, _ = read_csv(out / "hydro_shear_mode.csv")
    assert np.all(sm["measured"] > 0) and np.all(sm["theory"] > 0)
    err = sm["rel_error"][np.argsort(sm["cells_x"])]
    assert err[-1] < err[0] and err[-1] < 0.02, err
    # clustering: after the acoustic transient the variance of phi grows tenfold, and denser spots form
    cl, _ = read_csv(out / "hydro_clustering.csv")
    assert len(cl["cells"]) == 1
    assert cl["t10_t0"][0] > cl["t_ref_t0"][0] > 0 and cl["var_ref"][0] > 0
    assert cl["contrast10"][0] > 1.05


@pytest.fixture(scope="module")
def fitting(tmp_path_factory):
    out = tmp_path_factory.mktemp("fit")
    stdout = run_quick("bench_fit.py", out)
    return out, stdout


def test_fit_benchmark_files_and_recovery(fitting):
    """Model II e(v), four parameters: the fit runs the ODE level, counts its solves, and recovers
    the truth (inside the 99 % joint region; each true value inside its 95 % interval is not
    asserted: one in twenty would miss)."""
    out, stdout = fitting
    assert_png(out / "fit_model_ii.png")
    cols, comments = read_csv(out / "fit_model_ii.csv")
    assert cols["n_free"][0] == 4 and cols["n_points"][0] == cols["n_times"][0] == 50
    assert cols["mahalanobis"][0] < 13.28  # chi^2, 4 degrees of freedom, 99 %
    # every optimizer evaluation and every column of its 2-point Jacobian is one solve of the curve
    assert cols["optimizer_solves"][0] >= cols["nfev"][0] + 4 * cols["njev"][0]
    assert cols["ode_solves"][0] >= cols["optimizer_solves"][0] + 8  # + the central differences at the optimum
    assert np.isfinite(cols["solves_per_s"][0]) and cols["solves_per_s"][0] > 0
    assert 0 < cols["solve_fraction"][0] <= 1
    for name in ("e0", "A", "mu", "beta0"):
        assert cols[f"{name}_lo95"][0] < cols[f"{name}_fit"][0] < cols[f"{name}_hi95"][0]
    assert "level ode" in stdout
