"""cases.dsmc_comparison runs in quick mode, writes its files and reports the errors."""

import json

import numpy as np
import pytest

from continuum.io.files import read_csv

SCENES = ("2d_constant_e", "2d_e_of_v", "3d_constant_e", "3d_e_of_v")


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    """One run of the case at its test settings (``--quick``: 5000 particles, 3 seeds, one decade),
    with its printed output; both tests read it (the run is about 25 s)."""
    import contextlib
    import io

    from cases import dsmc_comparison

    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        run = dsmc_comparison.main(["--output", str(tmp_path_factory.mktemp("dsmc") / "out"), "--quick"])
    return run, printed.getvalue()


def test_dsmc_comparison_quick(quick_run):
    run, printed = quick_run
    names = {p.name for p in run.files}
    assert {"dsmc_comparison.png", "params.json"} | {f"{s}.csv" for s in SCENES} <= names
    meta = json.loads((run.output_dir / "params.json").read_text())
    assert meta["parameters"]["quick"] is True
    scenes = meta["results"]["scenes"]
    for s in SCENES:
        cols, comments = read_csv(run.output_dir / f"{s}.csv")
        assert comments[0].startswith("granular-cooling")
        assert cols["t_s"][0] == 0.0 and np.all(np.diff(cols["t_s"]) > 0)
        # starts Maxwellian at theta0 exactly, a2 starts near 0, one decade of cooling
        assert abs(cols["theta_t_dsmc_m2_s2"][0] / meta["parameters"]["theta0"] - 1) < 1e-12
        assert 0.8 < scenes[s]["dsmc"]["decades_fallen"] < 1.2
        models = scenes[s]["models"]
        expected = {"model_i_paper", "model_ii_paper"} | (
            {"model_i_exact", "model_ii_exact"} if "e_of_v" in s else set())
        assert set(models) == expected
        for key, m in models.items():
            for q in ("theta_t", "theta_r"):
                err = cols[f"rel_err_{q}_{key}"]
                assert abs(m[q]["rel_error"]) == np.max(np.abs(err))
                assert np.all(np.isfinite(err))
        # Model II tracks DSMC over a decade within a few per cent even with 5000 particles
        assert abs(models["model_ii_paper"]["theta_t"]["rel_error"]) < 0.05
        if "e_of_v" in s:
            assert "e0_approximation" in models["model_ii_paper"]
    assert "largest relative errors" in printed


def test_dsmc_comparison_seeds_lambda_and_failure_scene(quick_run):
    """Errors carry a standard error over seeds; Model I's lam analysis and the scene where Model
    II fails are reported (numbers of the 3D steel beads: 0.243 against 0.608, -26.5 %)."""
    from cases import dsmc_comparison

    run, printed = quick_run
    meta = json.loads((run.output_dir / "params.json").read_text())
    res = meta["results"]
    scenes = res["scenes"]
    assert set(scenes) == set(SCENES) | {dsmc_comparison.FAIL}
    assert len(res["headline"]) == len(scenes) and all("Theta_R" in h for h in res["headline"])
    for s, summ in scenes.items():
        assert len(summ["dsmc"]["seeds"]) == 3  # --quick: min(n_seeds, 3) of the default 5
        cols, _ = read_csv(run.output_dir / f"{s}.csv")
        for key in summ["models"]:
            for q in ("theta_t", "theta_r"):
                se = cols[f"rel_err_{q}_{key}_se"][1:]
                assert np.all(np.isfinite(se)) and np.all(se >= 0) and np.median(se) > 0
                assert summ["models"][key][q]["se"] >= 0
        assert np.all(cols["theta_t_dsmc_se_m2_s2"][1:] > 0)
    lam = scenes["3d_constant_e"]["model_i_lambda"]
    assert lam["ratio_model_i"] == pytest.approx(0.2429, abs=5e-4)
    assert lam["ratio_cooling_state"] == pytest.approx(0.6081, abs=5e-4)
    assert lam["saturated_theta_t_error"] == pytest.approx(-0.2645, abs=5e-4)
    assert "model_i_lambda" not in scenes["3d_e_of_v"]
    fail = scenes[dsmc_comparison.FAIL]
    assert fail["theta_r0_m2_s2"] == meta["parameters"]["theta0"]
    assert fail["failure"]["end"]["ratio_dsmc"] > fail["failure"]["end"]["ratio_model_ii"]
    assert "lam assumption" in printed and "Model II fails" in printed
