"""The compiled cache cannot go stale (issue 9, item 4; closures/_compile.py).

Numba keys a cached function on its own source file only, while every solver kernel inlines
closures from other files. The package therefore keys its cache folder on a hash of every source
of closures/ and continuum/ (and of a law kept in a user's module). These tests edit formulas in a
copy of the package (a few files per run, none seen by another's probe: BATCHES) and run, in a
fresh process each time, compiled results that inline the edited file, from another file: the
result must change exactly as the edit implies.

Each edit is a change of one constant that is equivalent to a change of a parameter (Va -> Va/2,
e -> e/2, mu -> mu/2 or 2 mu, g0 -> g0/2, c -> 2c, rates x 2, ...), so the expected value is the
unedited code's result at that parameter (or a closed form written here): "changed" and "changed
as implied" are both checked. The two defects of the issue are test_velocity_edit (compiled rate =
numpy rate = Eq. A5 after an edit of restitution/velocity.py) and test_collision_edit (the DSMC
result after an edit of kinetic/collision.py); test_old_keying_serves_stale_code shows that the
same edits, with a cache folder that is not keyed on the sources, return the old numbers.
"""

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent

PROBE = r"""
import json, sys
import numpy as np
import closures
from closures import _compile
from closures import (ClassicalKT, ConstantRestitution, CoulombFriction, ModelI, ModelII, Particles,
                      VelocityDependentRestitution)
from closures.conductivity import EnskogDiskConductivity, LunConductivity
from closures.kernels import rates_on_arrays, rotational_step_on_arrays
from closures.kinetic.collision import collide
from closures.radial_distribution import CarnahanStarling, Henderson, Torquato

P3 = Particles(3, 0.003, 7800.0)
P2 = Particles.monolayer_spheres(0.003, 7800.0)
PHI = 0.2
TH = np.array([1e-4, 1e-3, 1e-2])
VA = 0.02 ** 0.5
PHI3 = np.array([0.05, 0.2, 0.4, 0.55])
PHI2 = np.array([0.05, 0.2, 0.4, 0.75])


def compiled(model, th_t, th_r=None):
    # (dTheta_T/dt, dTheta_R/dt) by closures.kernels (inlining the closures' kernels)
    th_t = np.asarray(th_t, float)
    th_r = np.zeros_like(th_t) if th_r is None else np.asarray(th_r, float)
    coef = np.full(th_t.size, float(model.collision_coefficient(PHI)))
    out_t, out_r = np.empty(th_t.size), np.empty(th_t.size)
    rates_on_arrays(th_t, th_r, coef, model.kernel_args(), out_t, out_r)
    return [out_t.tolist(), out_r.tolist()]


def head_on(law, friction=None, c12=(2.0, 0.0, 0.0)):
    # one pair, k from 2 to 1 along -x: c1' and eta by closures.kinetic.collision
    c1, c2, _, _, eta = collide(np.array(c12), np.zeros(3), np.zeros(3), np.zeros(3), [-1.0, 0.0, 0.0],
                                particles=P3, restitution=law, friction=friction, return_eta=True)
    return c1.tolist() + [float(eta)]


def velocity():
    out = {}
    for key, va in (("nominal", VA), ("equivalent", 0.5 * VA)):
        law = VelocityDependentRestitution(0.9, 0.4, va)
        m = ClassicalKT(P3, law)
        out[key] = {"compiled": compiled(m, TH)[0], "numpy": m.rates(PHI, TH)[0].tolist(),
                    "e": law.e([0.05, 0.14, 0.3]).tolist(),
                    "cool": cool(m, PHI, 2.5e-3, 5.0, t_eval=[0.0, 1.0, 5.0]).theta_t.tolist()}
    return out


def constant():
    out = {}
    for key, e in (("nominal", 0.9), ("equivalent", 0.45)):
        law = ConstantRestitution(e)
        m = ClassicalKT(P3, law)
        out[key] = {"factor": law.dissipation_factor(TH).tolist(), "numpy": m.rates(PHI, TH)[0].tolist(),
                    "e": law.e([0.1]).tolist(), "collide": head_on(law)}
    return out


def dissipation():
    out = {}
    for key, mu in (("nominal", 0.4), ("equivalent", 0.2)):
        m = ModelII(P3, ConstantRestitution(0.9), CoulombFriction(mu, 0.1))
        coef = np.full(TH.size, float(m.collision_coefficient(PHI)))
        step = np.empty(TH.size)
        rotational_step_on_arrays(TH, 0.5 * TH, coef, m.kernel_args(), 0.3, step)
        out[key] = {"step": step.tolist(), "numpy": [r.tolist() for r in m.rates(PHI, TH, 0.5 * TH)]}
    return out


def radial():
    m3, m2 = ClassicalKT(P3, ConstantRestitution(0.9)), ClassicalKT(P2, ConstantRestitution(0.9))
    lun, disks = LunConductivity(P3, 0.9), EnskogDiskConductivity(P2, 0.9)
    t3, t2 = Torquato(3), Torquato(2)
    return {"cs": CarnahanStarling().g0(PHI3).tolist(), "henderson": Henderson().g0(PHI2).tolist(),
            "torquato3": t3.g0(PHI3).tolist(), "torquato2": t2.g0(PHI2).tolist(),
            "torquato_phi": [t3.phi_f, t3.phi_c, t2.phi_f, t2.phi_c],
            "lun": lun.kappa_hat(PHI3).tolist(), "disks": disks.kappa_hat(PHI2).tolist(),
            "lun_coef": lun.coefficients(), "disks_coef": disks.coefficients(),
            "coef3": m3.collision_coefficient(PHI3).tolist(), "coef2": m2.collision_coefficient(PHI2).tolist()}


def collision():
    from continuum.dsmc import simulate
    out = {}
    for key, e in (("nominal", 0.9), ("equivalent", 0.5 * 0.9)):
        r = simulate(P3, ConstantRestitution(e), None, phi=0.1, theta_t0=1e-3, t_eval=[0.0, 0.2, 0.5],
                     n_particles=400, seed=3)
        out[key] = {"dsmc": r.theta_t.tolist(), "collisions": r.collisions.tolist(),
                    "collide": head_on(ConstantRestitution(e))}
    return out


def exact():
    m = ModelI(P3, VelocityDependentRestitution(0.9, 0.4, VA), CoulombFriction(0.6, 0.1), closure="exact")
    th = np.array([1e-3, 1e6])  # inside the table; hotter than it (x = ln(Theta/Va^2) > 16)
    return {"compiled": compiled(m, th)[0], "numpy": m.dissipation_coefficient(th).tolist(),
            "bt_hot": m.kernel_args().table.bt_hot, "coef": float(m.collision_coefficient(PHI))}


def kernels():
    from continuum.discretisation import stencils
    m = ClassicalKT(P3, ConstantRestitution(0.9))
    n, th0 = 4, 1e-3
    coef = np.full(n, float(m.collision_coefficient(PHI)))
    out_t, out_r = np.empty(n), np.empty(n)
    stencils.rate_1d(np.full(n + 2, th0), np.zeros(n), np.ones(n + 1), np.ones(n), coef, m.kernel_args(),
                     out_t, out_r)
    return {"stencil": out_t.tolist(), "b": m.haff_coefficient(PHI),
            "cool": cool(m, PHI, 2.5e-3, 5.0, t_eval=[0.0, 1.0, 5.0], force_ode=True).theta_t.tolist()}


def coulomb():
    out = {}
    for key, mu in (("nominal", 0.1), ("equivalent", 0.2)):
        out[key] = head_on(ConstantRestitution(0.9), CoulombFriction(mu, 0.1), c12=(0.1, 1.0, 0.0))
    return out


def user():
    import named_law, plain_law
    out = {}
    for mod in (named_law, plain_law):
        m = ClassicalKT(P3, mod.Law(0.9))
        out[mod.__name__] = {"numpy": m.rates(PHI, TH)[0].tolist(), "factor": m.restitution.dissipation_factor(TH).tolist()}
    return out


from continuum.homogeneous import cool

if __name__ == "__main__":
    out = {"closures_file": closures.__file__}
    for group in sys.argv[1].split(","):
        out[group] = globals()[group]()
    out["cache_dir"] = _compile.CACHE_DIR
    out["extra"] = [str(p) for p in _compile._EXTRA]
    stats = [d.stats for d in _compile._DISPATCHERS]
    out["hits"] = sum(sum(s.cache_hits.values()) for s in stats)
    out["misses"] = sum(sum(s.cache_misses.values()) for s in stats)
    print("@@" + json.dumps(out))
"""

#: name: [(file, old text, new text), ...]; the probe group of the same name sees the edit.
EDITS = {
    "velocity": [("closures/restitution/velocity.py", "x = v / a.Va", "x = 2.0 * v / a.Va"),  # Va -> Va/2
                 ("closures/restitution/velocity.py", "va2 = a.Va * a.Va", "va2 = 0.25 * a.Va * a.Va")],
    "constant": [("closures/restitution/constant.py", "return a.e\n", "return 0.5 * a.e\n"),  # e -> e/2
                 ("closures/restitution/constant.py", "return 1.0 - a.e * a.e", "return 1.0 - 0.25 * a.e * a.e")],
    "dissipation": [("closures/dissipation.py",  # cot theta_c -> 2 cot theta_c in 3D, i.e. mu -> mu/2
                     "s = np.sqrt(lam + 1.0) * cot_c", "s = np.sqrt(lam + 1.0) * (2.0 * cot_c)")],
    # four files in one run: CS and Henderson are seen alone, Torquato sees them and its own edit;
    # kappa sees its g0 and c
    "radial": [("closures/radial_distribution/carnahan_starling.py",  # g0 -> g0/2
                "(2.0 * (1.0 - phi) ** 3)", "(4.0 * (1.0 - phi) ** 3)"),
               ("closures/radial_distribution/henderson.py", "(1.0 - 7.0 * phi / 16.0)", "(1.0 - 7.0 * phi / 8.0)"),
               ("closures/radial_distribution/torquato.py",  # the branch above phi_f doubled
                "return g * (a.phi_c - a.phi_f)", "return 2.0 * g * (a.phi_c - a.phi_f)"),
               ("closures/conductivity/enskog.py", "args.c * phi * pg", "2.0 * args.c * phi * pg")],  # c -> 2c
    "collision": [("closures/kinetic/collision.py",  # the 3D map only: e -> e/2 in the normal impulse
                   "an = -0.5 * (1.0 + e) * gn", "an = -0.5 * (1.0 + 0.5 * e) * gn")],
    "exact": [("closures/kinetic/exact.py",  # Model I's B_T hotter than the table doubled
               "return tab.bt_hot if which == 0", "return 2.0 * tab.bt_hot if which == 0")],
    "kernels": [("closures/kernels.py",  # the sink doubled
                 "return (2.0 / a.dim) * a.c_n * x * coef\n", "return (4.0 / a.dim) * a.c_n * x * coef\n")],
    "coulomb": [("closures/friction/coulomb.py",  # mu -> 2 mu in the sliding cap
                 "cap = a.mu * (1.0 + e) * abs(gn)", "cap = 2.0 * a.mu * (1.0 + e) * abs(gn)")],
}

#: the edits in as few fresh-cache runs as can be (each run compiles its groups from nothing):
#: the edits of one run are never seen by each other's groups (velocity's group is a classical
#: gas without friction; collision's the DSMC and the collision map of constant e; dissipation's
#: Model II's brackets; exact's an e(v) law; constant's has no exact table; radial's g0 is no
#: input of the collision map; coulomb's map has no g0). An edit seen by another run's group would
#: show there as a wrong value, not pass unseen.
BATCHES = (("velocity", "collision", "dissipation"), ("exact", "constant"), ("radial", "coulomb"), ("kernels",))
assert sorted(n for b in BATCHES for n in b) == sorted(EDITS)

#: the probe's functions and constants in this process (the package's own, unedited sources)
_PROBE = {"__name__": "probe"}
exec(compile(PROBE, "probe", "exec"), _PROBE)
PHI, TH, PHI3, PHI2 = (_PROBE[k] for k in ("PHI", "TH", "PHI3", "PHI2"))
DIAMETER = _PROBE["P3"].diameter


def copy_package(dest):
    for pkg in ("closures", "continuum"):
        shutil.copytree(ROOT / pkg, dest / pkg, ignore=shutil.ignore_patterns("__pycache__"))


def probe(copy, groups, cache, pythonpath=None):
    env = dict(os.environ, GRANULAR_COOLING_CACHE=str(cache), OMP_WAIT_POLICY="passive",
               PYTHONPATH=os.pathsep.join(str(p) for p in (pythonpath or [copy])))
    proc = subprocess.run([sys.executable, "-c", PROBE, ",".join(groups)], cwd=copy, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-6000:]
    out = json.loads([ln for ln in proc.stdout.splitlines() if ln.startswith("@@")][-1][2:])
    if pythonpath is None:
        assert Path(out["closures_file"]).is_relative_to(copy)
    return out


def edit(copy, name):
    """Apply EDITS[name] to the copy; return the original bytes of the files it changed."""
    originals = {}
    for rel, old, new in EDITS[name]:
        path = copy / rel
        originals.setdefault(path, path.read_bytes())
        text = path.read_text()
        assert old in text, f"{rel}: {old!r} not found (the edit is out of date)"
        path.write_text(text.replace(old, new, 1))
    return originals


def cache_files(cache):
    return sorted(str(p.relative_to(cache)) for p in Path(cache).rglob("*") if p.is_file())


def unedited(groups):
    """The probe's groups in this process: the package's own sources, i.e. the unedited copy's."""
    return json.loads(json.dumps({g: _PROBE[g]() for g in groups}))


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The unedited copy twice (two cheap groups: is the cache reused?), then the edits by
    BATCHES, each batch reverted after its run; the unedited values of every group from this
    process."""
    tmp = tmp_path_factory.mktemp("cache")
    copy, cache = tmp / "pkg", tmp / "numba-cache"
    copy_package(copy)
    out = {"first": probe(copy, ["radial", "coulomb"], cache)}
    files = cache_files(cache)
    out["again"] = probe(copy, ["radial", "coulomb"], cache)
    out["new_files"] = sorted(set(cache_files(cache)) - set(files))
    out["base"] = unedited(list(EDITS))
    for batch in BATCHES:
        originals = {}
        for name in batch:
            for path, data in edit(copy, name).items():
                originals.setdefault(path, data)
        try:
            res = probe(copy, list(batch), cache)
        finally:
            for path, data in originals.items():
                path.write_bytes(data)
        out.update({name: res for name in batch})
    return out


def test_unchanged_tree_reuses_its_cache(runs):
    first, again = runs["first"], runs["again"]
    assert first["misses"] > 0 and first["hits"] == 0  # a fresh cache folder: everything compiled
    assert again["cache_dir"] == first["cache_dir"]
    assert again["misses"] == 0 and again["hits"] > 0  # (a callee inlined into a cached caller is not loaded itself)
    assert runs["new_files"] == []
    for g in ("radial", "coulomb"):
        assert again[g] == first[g] == runs["base"][g]


def test_every_edit_gets_its_own_cache_folder(runs):
    folders = [runs[batch[0]]["cache_dir"] for batch in BATCHES]
    assert len(set(folders)) == len(BATCHES) and runs["first"]["cache_dir"] not in folders
    assert all(Path(f).parent == Path(runs["first"]["cache_dir"]).parent for f in folders)


def _same(got, expected, rtol=1e-13):
    np.testing.assert_allclose(np.asarray(got, float), np.asarray(expected, float), rtol=rtol, atol=0)


def _differs(got, old, by=1e-3):
    g, o = np.asarray(got, float), np.asarray(old, float)
    assert np.max(np.abs(g - o) / np.abs(o)) > by


def coef(g0):
    """phi g0 / (d sqrt(pi)) [1/m] of the 3D spheres at PHI (Eq. 21 over Theta^{3/2})."""
    return PHI * g0 / (DIAMETER * math.sqrt(math.pi))


def test_velocity_edit(runs):
    """Defect 1: after an edit of restitution/velocity.py the compiled rate (kernels.py), the numpy
    rate (Model.rates), e(v) and cool() all follow the edit: Va -> Va/2, and Eq. (A5) at Va/2."""
    base, new = runs["base"]["velocity"], runs["velocity"]["velocity"]["nominal"]
    for key in ("compiled", "numpy", "e", "cool"):
        _same(new[key], base["equivalent"][key])
        _differs(new[key], base["nominal"][key])
    e0, a, va2 = 0.9, 0.4, 0.25 * 0.02
    x = 1 - e0 ** 2 + a * e0 ** 2 * va2 ** 2 * (2 / (4 * TH + va2) ** 2 - a / (8 * TH + va2) ** 2)
    g0 = (2 - PHI) / (2 * (1 - PHI) ** 3)
    _same(new["compiled"], -(2 / 3) * 12 * x * coef(g0) * TH ** 1.5)
    _same(new["numpy"], new["compiled"])


def test_constant_edit(runs):
    """e -> e/2: e(v) and [1 - e^2]_M (restitution/base.py's loops), the rates and the collision
    map (kinetic/collision.py; head-on: c1' = 1 - e/2)."""
    base, new = runs["base"]["constant"], runs["constant"]["constant"]["nominal"]
    for key in ("factor", "numpy", "e", "collide"):
        _same(new[key], base["equivalent"][key])
    g0 = (2 - PHI) / (2 * (1 - PHI) ** 3)
    _same(new["factor"], np.full(TH.size, 1 - 0.45 ** 2))
    _same(new["numpy"], -(2 / 3) * 12 * (1 - 0.45 ** 2) * coef(g0) * TH ** 1.5)
    assert new["collide"][0] == pytest.approx(1 - 0.45, rel=1e-14)  # c1 - c2 = 2: c1' = 1 - e


def test_dissipation_edit(runs):
    """cot theta_c doubled in the 3D brackets = mu halved: Model II's positive Theta_R step
    (kernels.py) and rates (dissipation.brackets)."""
    base, new = runs["base"]["dissipation"], runs["dissipation"]["dissipation"]["nominal"]
    for key in ("step", "numpy"):
        _same(new[key], base["equivalent"][key])
    _differs(new["step"], base["nominal"]["step"])
    _differs(new["numpy"][1], base["nominal"]["numpy"][1])


def test_radial_distribution_and_conductivity_edits(runs):
    """g0 of each radial-distribution file (radial_distribution/base.py's loop) and the collision
    coefficient follow their file; Lun's and the disks' kappa_hat (conductivity/base.py's loop,
    inlining enskog.py and g0) follow g0 and c -> 2c."""
    base, new = runs["base"]["radial"], runs["radial"]["radial"]
    g0_cs = (2 - PHI3) / (4 * (1 - PHI3) ** 3)
    g0_h = (1 - 7 * PHI2 / 8) / (1 - PHI2) ** 2
    _same(new["cs"], g0_cs)
    _same(new["cs"], 0.5 * np.array(base["cs"]))
    _same(new["coef3"], 0.5 * np.array(base["coef3"]))
    _same(new["henderson"], g0_h)
    _same(new["coef2"], np.array(base["coef2"]) * g0_h / np.array(base["henderson"]))
    # Torquato's fluid branch is the Carnahan-Starling / Henderson kernel at min(phi, phi_f): it
    # follows those files too, and its own edit doubles the branch above phi_f
    f3, _, f2, _ = base["torquato_phi"]
    fluid = {3: lambda x: (2 - x) / (2 * (1 - x) ** 3), 2: lambda x: (1 - 7 * x / 16) / (1 - x) ** 2}
    edited = {3: lambda x: (2 - x) / (4 * (1 - x) ** 3), 2: lambda x: (1 - 7 * x / 8) / (1 - x) ** 2}
    for key, phi, pf, dim in (("torquato3", PHI3, f3, 3), ("torquato2", PHI2, f2, 2)):
        assert np.any(phi > pf) and np.any(phi < pf)
        x = np.minimum(phi, pf)
        _same(new[key], np.where(phi > pf, 2.0, 1.0) * np.array(base[key]) * edited[dim](x) / fluid[dim](x))
    for key, phi, g0 in (("lun", PHI3, g0_cs), ("disks", PHI2, g0_h)):
        k0, a, b1, b2, c = base[key + "_coef"]
        _same(new[key], k0 * ((a / g0) * (1 + b1 * phi * g0) * (1 + b2 * phi * g0) + 2 * c * phi ** 2 * g0))
        _differs(new[key], base[key])


def test_collision_edit(runs):
    """Defect 2: after an edit of kinetic/collision.py (normal impulse with e/2, 3D) DSMC
    (continuum/dsmc.py) returns the unedited DSMC with e/2, collision for collision."""
    base, new = runs["base"]["collision"], runs["collision"]["collision"]["nominal"]
    np.testing.assert_array_equal(new["dsmc"], base["equivalent"]["dsmc"])
    np.testing.assert_array_equal(new["collisions"], base["equivalent"]["collisions"])
    _differs(new["dsmc"], base["nominal"]["dsmc"], by=0.1)
    assert new["collide"][0] == pytest.approx(1 - 0.45, rel=1e-14)  # c1 - c2 = 2: c1' = 1 - e


def test_exact_closure_edit(runs):
    """Model I's exact-closure B_T above the table doubled (kinetic/exact.py): the compiled sink
    (kernels.py) gains (c_t/c_n) B_T there and is unchanged inside the table."""
    base, new = runs["base"]["exact"], runs["exact"]["exact"]
    th = np.array([1e-3, 1e6])
    x = np.array(base["numpy"]) + np.array([0.0, (48 / 12) * base["bt_hot"]])
    _same(new["numpy"], x)
    _same(new["compiled"], -(2 / 3) * 12 * x * base["coef"] * th ** 1.5)
    assert base["bt_hot"] > 1e-3


def test_kernels_edit(runs):
    """The sink doubled in closures/kernels.py: continuum/discretisation/stencils.py's rate (a uniform field:
    the sink alone) and cool(), now Haff's law with 2b."""
    base, new = runs["base"]["kernels"], runs["kernels"]["kernels"]
    _same(new["stencil"], 2 * np.array(base["stencil"]))
    b = base["b"]  # Model.rates (numpy path, not edited)
    t = np.array([0.0, 1.0, 5.0])
    _same(new["cool"], 2.5e-3 / (1 + b * math.sqrt(2.5e-3) * t) ** 2, rtol=1e-9)
    _same(base["cool"], 2.5e-3 / (1 + 0.5 * b * math.sqrt(2.5e-3) * t) ** 2, rtol=1e-9)


def test_friction_edit(runs):
    """mu -> 2 mu in the sliding cap (friction/coulomb.py): the collision map of a sliding pair,
    eta = 2 mu (1 + e) |c12.k| / (2 |g_t|)."""
    base, new = runs["base"]["coulomb"], runs["coulomb"]["coulomb"]["nominal"]
    _same(new, base["equivalent"])
    assert new[3] == pytest.approx(2 * 0.1 * 1.9 * 0.1 / 2, rel=1e-14)
    assert base["nominal"][3] == pytest.approx(0.1 * 1.9 * 0.1 / 2, rel=1e-14)


USER_LAW = '''
from typing import NamedTuple
from closures._compile import kernel
from closures.restitution import REGISTRY, RestitutionLaw, register_kernels

class RECORD(NamedTuple):
    e: float

@kernel(inline="always")
def law_e(v, a):
    return a.e

register_kernels(RECORD, law_e)

class Law(RestitutionLaw):
    def __init__(self, e):
        self._args = RECORD(e)
    def kernel_args(self):
        return self._args
    e_ref = e_high = e_low = property(lambda self: self._args.e)
'''


def test_user_module_law_edit_takes_effect(tmp_path):
    """A law kept in the user's own module, registered only through register_kernels
    (plain_law.py) or also by name (named_law.py): an edit of its kernel (e -> e/2) reaches the
    package's compiled quadrature (restitution/base.py), which the rates use. The files are
    edited one at a time, so that neither edit can ride on the other's new cache key."""
    user, cache = tmp_path / "user", tmp_path / "numba-cache"
    user.mkdir()
    named = USER_LAW.replace("RECORD", "NamedLawArgs") + 'Law = REGISTRY.register("named-test-law")(Law)\n'
    (user / "named_law.py").write_text(named)
    (user / "plain_law.py").write_text(USER_LAW.replace("RECORD", "PlainLawArgs"))
    runs = [probe(user, ["user"], cache, pythonpath=[user, ROOT])]
    for name in ("plain_law.py", "named_law.py"):
        path = user / name
        path.write_text(path.read_text().replace("    return a.e\n", "    return 0.5 * a.e\n", 1))
        runs.append(probe(user, ["user"], cache, pythonpath=[user, ROOT]))
    g0 = (2 - PHI) / (2 * (1 - PHI) ** 3)
    for run, e_plain, e_named in zip(runs, (0.9, 0.45, 0.45), (0.9, 0.9, 0.45)):
        for mod, e in (("plain_law", e_plain), ("named_law", e_named)):
            _same(run["user"][mod]["factor"], np.full(TH.size, 1 - e ** 2))
            _same(run["user"][mod]["numpy"], -(2 / 3) * 12 * (1 - e ** 2) * coef(g0) * TH ** 1.5)
    assert sorted(Path(p).name for p in runs[-1]["extra"]) == ["named_law.py", "plain_law.py"]
    assert len({run["cache_dir"] for run in runs}) == 3


def test_old_keying_serves_stale_code(tmp_path):
    """Why the tests above can fail: with one cache folder that is not keyed on the sources (numba's
    own-file keying, the design before this one), the same two edits return the old numbers."""
    copy, cache = tmp_path / "pkg", tmp_path / "numba-cache"
    copy_package(copy)
    compile_py = copy / "closures" / "_compile.py"
    text = compile_py.read_text()
    assert "CACHE_DIR = _choose_dir()\n" in text
    compile_py.write_text(text.replace("CACHE_DIR = _choose_dir()\n",
                                       "CACHE_DIR = str(_cache_root() / 'fixed')\nos.makedirs(CACHE_DIR, exist_ok=True)\n"))
    before = probe(copy, ["velocity", "collision"], cache)
    edit(copy, "velocity"), edit(copy, "collision")
    after = probe(copy, ["velocity", "collision"], cache)
    assert after["cache_dir"] == before["cache_dir"]
    assert after["velocity"]["nominal"] == before["velocity"]["nominal"]  # stale
    assert after["collision"]["nominal"]["dsmc"] == before["collision"]["nominal"]["dsmc"]  # stale
    _differs(before["velocity"]["equivalent"]["compiled"], before["velocity"]["nominal"]["compiled"])
