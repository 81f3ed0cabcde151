"""The figure cases run, write their files, and show the physics each figure is about.

Each case runs once (module-scoped cache) into a temporary folder; the checks below read
the CSV it wrote, so they test what a user gets. Formulas here are independent checks
(written from the paper), not imports from the package.
"""

import importlib
import json
import math

import numpy as np
import pytest

from continuum.io.files import read_csv

CASE_FILES = {
    "fig1_restitution": ["fig1_restitution.png", "fig1_restitution.csv"],
    "fig3_critical_angle": ["fig3_critical_angle.png", "fig3_critical_angle.csv"],
    "fig4_effective_restitution": ["fig4_effective_restitution.png",
                                   "fig4_effective_restitution.csv"],
    "fig5_beta0": ["fig5_beta0.png", "fig5_beta0.csv"],
    "fig6_model_comparison": ["fig6_model_comparison.png", "fig6_model_comparison.csv"],
    "fig7_effective_restitution_time": ["fig7_effective_restitution_time.png",
                                        "fig7_effective_restitution_time.csv"],
    "steel_monolayer": ["fig8_constant_e.png", "fig8_constant_e.csv",
                        "fig9_velocity_dependent.png", "fig9_velocity_dependent.csv"],
}


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """run(name) -> (CaseRun, folder), each case executed once with its defaults."""
    done = {}
    base = tmp_path_factory.mktemp("cases")

    def _run(name):
        if name not in done:
            module = importlib.import_module(f"cases.{name}")
            done[name] = module.main(["--output", str(base / name)])
        return done[name]

    return _run


def csv(run, name, filename):
    cols, comments = read_csv(run(name).output_dir / filename)
    assert comments and comments[0].startswith("granular-cooling")
    for k, v in cols.items():
        assert v.dtype.kind == "f" and np.all(np.isfinite(v)), k
    return cols


@pytest.mark.parametrize("name", list(CASE_FILES))
def test_case_writes_files_and_params(run, name, capsys):
    r = run(name)
    for f in CASE_FILES[name] + ["params.json"]:
        path = r.output_dir / f
        assert path.is_file() and path.stat().st_size > 0, f
    for f in CASE_FILES[name]:
        if f.endswith(".png"):
            assert (r.output_dir / f).read_bytes()[:4] == b"\x89PNG"
    assert not [p for p in r.output_dir.iterdir() if p.name.endswith(".tmp")]
    meta = json.loads((r.output_dir / "params.json").read_text())
    assert meta["case"] == name and meta["parameters"]
    for pkg in ("numpy", "scipy", "granular-cooling"):
        assert meta["versions"][pkg]
    assert sorted(meta["files"]) == sorted(CASE_FILES[name] + ["params.json"])


def test_refuses_existing_folder_without_force(run):
    mod = importlib.import_module("cases.fig1_restitution")
    out = run("fig1_restitution").output_dir
    with pytest.raises(FileExistsError, match="--force"):
        mod.main(["--output", str(out)])
    again = mod.main(["--output", str(out), "--force", "--n-points", "11"])
    assert len(read_csv(again.output_dir / "fig1_restitution.csv")[0]["v_m_s"]) == 11


def test_cli_reports_refusal_without_traceback(run, capsys):
    from cases._common import cli

    mod = importlib.import_module("cases.fig3_critical_angle")
    out = run("fig3_critical_angle").output_dir
    with pytest.raises(SystemExit) as info:
        cli(lambda _argv: mod.main(["--output", str(out)]))
    assert info.value.code == 2
    assert "--force" in capsys.readouterr().err


# ---- Fig. 1 -----------------------------------------------------------------------
def test_fig1_limits_of_eq1(run):
    c = csv(run, "fig1_restitution", "fig1_restitution.csv")
    assert list(c) == ["v_m_s", "e_velocity_dependent", "e_constant"]
    v, e = c["v_m_s"], c["e_velocity_dependent"]
    assert v[0] == 0.0 and v[-1] == pytest.approx(1.0)
    assert e[0] == pytest.approx(0.9 * (1 - 0.4), rel=1e-14)  # e0 (1 - A) at rest
    assert e[-1] == pytest.approx(0.9, abs=1e-12)  # exp(-50): e0 at 1 m/s
    assert np.all(np.diff(e) >= 0)
    # Va^2 = 0.02 m^2/s^2: at v = Va the reduction is A/e
    i = np.argmin(abs(v - math.sqrt(0.02)))
    assert e[i] == pytest.approx(0.9 * (1 - 0.4 * math.exp(-v[i] ** 2 / 0.02)), rel=1e-12)
    assert np.all(c["e_constant"] == 0.9)


# ---- Fig. 3 -----------------------------------------------------------------------
def test_fig3_critical_angle_and_beta_f(run):
    c = csv(run, "fig3_critical_angle", "fig3_critical_angle.csv")
    q, b0 = 0.4, 0.1
    for mu, key in ((0.1, "mu0p1"), (0.6, "mu0p6")):
        th_const = c[f"theta_c_deg_{key}_const_e"]
        th_v = c[f"theta_c_deg_{key}_e_of_v"]
        tan_c = mu * (1 + 0.9) / (1 + b0) * (1 + q) / q  # Eq. (12)
        assert np.allclose(th_const, math.degrees(math.atan(tan_c)), rtol=1e-12)
        # at rest e = 0.54: tan theta_c scales with 1 + e
        assert math.tan(math.radians(th_v[0])) == pytest.approx(tan_c * 1.54 / 1.9, rel=1e-10)
        assert th_v[0] < th_const[0] and th_v[-1] == pytest.approx(th_const[-1], rel=1e-9)
        bf_const, bf_v = c[f"beta_f_{key}_const_e"], c[f"beta_f_{key}_e_of_v"]
        cot = 1 / math.tan(math.radians(80.0))
        assert np.allclose(bf_const, -1 + mu * (1 + q) / q * 1.9 * cot, rtol=1e-12)
        assert bf_v[0] < bf_const[0]  # slower impacts: e smaller, beta_f smaller
        assert np.all((bf_v >= -1) & (bf_v <= b0))
    meta = json.loads((run("fig3_critical_angle").output_dir / "params.json").read_text())
    assert meta["results"]["all_sliding_at_impact_angle"] is True


# ---- Fig. 4 -----------------------------------------------------------------------
def test_fig4_effective_restitution(run):
    c = csv(run, "fig4_effective_restitution", "fig4_effective_restitution.csv")
    mu = c["mu"]
    cs = c["e_eff_chialvo_sundaresan"]
    assert mu[np.argmin(cs)] == pytest.approx(1 / 3, abs=1e-12)  # d/dmu mu exp(-3mu) = 0
    assert np.allclose(cs, 0.9 - 1.5 * mu * np.exp(-3 * mu), rtol=1e-13)
    for fit in ("jenkins_zhang", "yoon_jenkins"):  # unphysical heating at large mu
        assert c[f"e_eff_{fit}"][-1] > 1 and c[f"e_eff_{fit}"][mu <= 0.1].max() <= 0.9
    for dim in ("2d", "3d"):
        m1 = c[f"e_eff_model_i_{dim}"]
        assert m1[0] == pytest.approx(0.9, rel=1e-12)  # smooth limit
        assert np.all(m1[1:] < 0.9) and np.all(m1 < 1)  # friction only dissipates
    # friction costs less translational energy in 2D than in 3D (paper, Sec. III A)
    assert np.all(c["e_eff_model_i_2d"][1:] > c["e_eff_model_i_3d"][1:])
    # the figure marks where the fits pass e_eff = 1 (it no longer draws them to 1.6)
    meta = json.loads((run("fig4_effective_restitution").output_dir / "params.json").read_text())
    crossing = meta["results"]["mu_where_e_eff_exceeds_1"]
    for fit in ("jenkins_zhang", "yoon_jenkins"):
        i = int(np.argmax(c[f"e_eff_{fit}"] > 1))
        assert crossing[fit] == mu[i] and c[f"e_eff_{fit}"][i - 1] <= 1 < c[f"e_eff_{fit}"][i]
    assert "chialvo_sundaresan" not in crossing


# ---- Fig. 5 -----------------------------------------------------------------------
def test_fig5_beta0_matters_only_at_large_mu(run):
    c = csv(run, "fig5_beta0", "fig5_beta0.csv")
    mu = c["mu"]
    i = int(np.argmin(abs(mu - 0.05)))
    for dim in ("2d", "3d"):
        e = np.array([v for k, v in c.items() if k.startswith(f"e_eff_{dim}_")])
        lam = np.array([v for k, v in c.items() if k.startswith(f"lam_q_{dim}_")])
        assert e.shape[0] == 4 and lam.shape[0] == 4
        spread = e.max(axis=0) - e.min(axis=0)
        assert spread[i] < 0.1 * spread[-1]
        assert np.all(lam[:, 0] == 0) and np.all(lam[:, 1:] > 0)
    # the beta0 = 0.1 curve of Fig. 5 is Fig. 4's Model I curve
    c4 = csv(run, "fig4_effective_restitution", "fig4_effective_restitution.csv")
    common = [(i4, i5) for i5, m in enumerate(mu) for i4 in np.flatnonzero(np.isclose(c4["mu"], m))]
    assert len(common) >= 20
    i4, i5 = np.array(common).T
    assert np.allclose(c4["e_eff_model_i_3d"][i4], c["e_eff_3d_beta0_0p1"][i5], rtol=1e-10)


# ---- Fig. 6 -----------------------------------------------------------------------
def test_fig6_model_comparison(run):
    c = csv(run, "fig6_model_comparison", "fig6_model_comparison.csv")
    t = c["t_s"]
    th0 = c["theta_t_model_i_m2_s2"][0]
    t1 = c["theta_t_model_i_m2_s2"]
    assert np.all(t1 > 0) and np.all(np.diff(t1) < 0)
    r0 = c["theta_r_model_ii_ratio_0_m2_s2"]
    k = int(np.argmax(r0))
    assert r0[0] == 0 and 0 < k < len(t) - 1  # rotation is first fed by translation
    eq = c["theta_r_model_ii_equilibrium_m2_s2"][0] / th0
    assert eq == pytest.approx(0.25, abs=0.01)  # the paper's 0.25
    assert c["theta_r_model_ii_ratio_1_m2_s2"][0] == pytest.approx(th0)
    ends = [c[f"theta_t_model_ii_{s}_m2_s2"][-1] for s in ("ratio_0", "equilibrium", "ratio_1")]
    assert ends[0] < ends[1] < ends[2]  # more initial spin, slower translational decay
    assert np.all(c["theta_t_model_ii_ratio_1_m2_s2"][1:] > t1[1:])


# ---- Fig. 7 -----------------------------------------------------------------------
def test_fig7_model_ii_e_eff_rises_above_model_i(run):
    c = csv(run, "fig7_effective_restitution_time", "fig7_effective_restitution_time.csv")
    e1, e2 = c["e_eff_model_i"], c["e_eff_model_ii"]
    assert np.ptp(e1) < 1e-12
    assert e2[0] == pytest.approx(e1[0], rel=1e-9)  # same equilibrium start
    assert np.all(np.diff(e2) >= -1e-12) and e2[-1] > e1[-1] + 1e-3
    r1, r2 = c["theta_r_over_theta_t_model_i"], c["theta_r_over_theta_t_model_ii"]
    assert r2[0] == pytest.approx(r1[0], rel=1e-9) and r2[-1] > 1.5 * r1[-1]


# ---- Figs. 8 and 9 (main case) -----------------------------------------------------
FIG8 = ["classical_2d", "classical_3d", "chialvo_sundaresan", "model_i", "model_ii"]
FIG9 = ["model_i_e_of_v", "model_ii_e_of_v", "model_i_const_e"]


def _temperatures(c, keys):
    out = {}
    for k in keys:
        th = c[f"theta_t_{k}_m2_s2"]
        assert np.all(th > 0) and np.all(np.diff(th) < 0), k
        out[k] = th
    return out


def test_fig8_friction_cools_faster_than_classical(run):
    c = csv(run, "steel_monolayer", "fig8_constant_e.csv")
    assert list(c)[0] == "t_s"
    th = _temperatures(c, FIG8)
    assert "theta_r_model_ii_m2_s2" in c
    for k in ("model_i", "chialvo_sundaresan", "model_ii", "classical_3d"):
        assert th[k][-1] < 0.5 * th["classical_2d"][-1], k
    # Haff's law written from the paper: dTheta/dt = -4 (1-e^2) phi g0 Theta^1.5/(d sqrt(pi))
    phi, d, e, theta0 = 0.2, 2e-3, 0.9, 2.5e-3
    g0 = (1 - 7 * phi / 16) / (1 - phi) ** 2
    b = 4 * (1 - e * e) * phi * g0 / (d * math.sqrt(math.pi))
    haff = theta0 / (1 + 0.5 * b * math.sqrt(theta0) * c["t_s"]) ** 2
    assert np.allclose(th["classical_2d"], haff, rtol=1e-12)
    # the defaults show 2-3 decades of cooling
    decades = {k: math.log10(v[0] / v[-1]) for k, v in th.items()}
    assert 1.5 < decades["classical_2d"] < decades["model_i"] < 3.5


def test_fig9_velocity_dependent_e_cools_faster(run):
    c = csv(run, "steel_monolayer", "fig9_velocity_dependent.csv")
    th = _temperatures(c, FIG9)
    late = c["t_s"] > 0.5 * c["t_s"][-1]
    for k in ("model_i_e_of_v", "model_ii_e_of_v"):
        assert np.all(th[k][late] < 0.5 * th["model_i_const_e"][late]), k
    c8 = csv(run, "steel_monolayer", "fig8_constant_e.csv")
    assert np.allclose(th["model_i_const_e"], c8["theta_t_model_i_m2_s2"], rtol=1e-12)
    meta = json.loads((run("steel_monolayer").output_dir / "params.json").read_text())
    assert meta["results"]["fig9"]["model_ii_e_of_v"]["level"] == "ode"
    assert meta["results"]["fig8"]["model_i"]["level"] == "closed-form"
    assert meta["parameters"]["phi"] == 0.2 and meta["parameters"]["theta0"] == 2.5e-3


def test_steel_monolayer_scene_flags(tmp_path):
    mod = importlib.import_module("cases.steel_monolayer")
    r = mod.main(["--output", str(tmp_path), "--phi", "0.3", "--theta0", "1e-3",
                  "--t-end", "2", "--n-times", "21"])
    c = read_csv(r.output_dir / "fig8_constant_e.csv")[0]
    assert len(c["t_s"]) == 21 and c["t_s"][-1] == 2.0
    assert c["theta_t_model_i_m2_s2"][0] == 1e-3
    meta = json.loads((r.output_dir / "params.json").read_text())
    assert meta["parameters"]["phi"] == 0.3 and meta["parameters"]["t_end"] == 2.0


def test_all_figures_runner(tmp_path):
    from cases.all_figures import main

    runs = main(["--output", str(tmp_path / "figs"), "--only", "fig1_restitution"])
    assert (tmp_path / "figs" / "fig1_restitution" / "fig1_restitution.png").is_file()
    summary = json.loads((tmp_path / "figs" / "summary.json").read_text())
    assert list(summary["cases"]) == ["fig1_restitution"] and list(runs) == ["fig1_restitution"]
    with pytest.raises(FileExistsError):
        main(["--output", str(tmp_path / "figs"), "--only", "fig1_restitution"])
