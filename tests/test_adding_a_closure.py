"""docs/adding_a_closure.md, run as written, and the physics of its two new laws.

Every Python block of the page is labelled on its first line (``# file: PATH``, ``# add to: PATH``,
``# example: NAME``). The test copies closures/ and continuum/ to a folder named by their hash
(kept between runs with its own numba cache, so the user's cache is left alone: tests/kept_tree.py),
writes the ``file`` blocks there, appends the ``add to`` lines and runs the examples in a subprocess
with that copy first on PYTHONPATH, from a fresh temporary folder. The law
kept in a user's own module runs against the unmodified package. The results are held to values
computed here, independently of the package:

* Thornton & Ning's e(v), written out again below, and its continuity and (v_y/v)^(1/4) tail;
* [1 - e^2]_M = E_rate[1 - e(v)^2] by scipy.integrate.quad over the collision-rate weighted
  normal impact speed (density proportional to v^3 exp(-v^2/(4 Theta)));
* cool() against solve_ivp of dTheta/dt = -(2/N) c_n [1 - e^2]_M phi g0 Theta^{3/2}/(d sqrt(pi));
* the uniform periodic field scene against cool();
* Garzo & Dufty's kappa against its closed form (own g0 and coefficients), its e = 1 limit
  (Lun, Enskog disks) and its dilute inelastic factor.
"""

import json
import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from kept_tree import kept_tree
from scipy.integrate import quad, solve_ivp

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "adding_a_closure.md"

V_Y = 0.05  # m/s, the doc's yield speed
V_GRID = [0.0, 0.01, 0.05, 0.05 * (1 + 1e-12), 0.0500001, 0.051, 0.07, 0.1, 0.3, 1.0, 10.0, 1e4]
THETA_SMOOTH = [0.1, 1.0, 100.0]  # m^2/s^2: v_y << thermal speed, e(v) smooth where it matters
THETA_KINK = [1e-4, 3e-4, 1e-3, 2.5e-3, 1e-2]  # the kink at v_y lies among the thermal speeds
E_LIST = [1.0, 0.9, 0.7, 0.5]
PHI = [1e-9, 0.05, 0.2, 0.4, 0.6]

DRIVER = """
import json, runpy, sys
import numpy as np
import closures
from closures import CoulombFriction, ModelI, Particles
from closures import _compile
from closures.conductivity import REGISTRY as CONDUCTIVITY

V_GRID, THETA, E_LIST, PHI = json.loads(sys.argv[1])
out = {"closures_file": closures.__file__}

r = runpy.run_path("example_restitution.py")
law, res, field, hom = r["law"], r["res"], r["field"], r["hom"]
out["e"] = law.e(V_GRID).tolist()
out["factor"] = law.dissipation_factor(THETA).tolist()
out["cool"] = {"t": res.t.tolist(), "theta_t": res.theta_t.tolist(), "level": res.level}
out["field"] = {"t": field.t.tolist(), **{k: field.stats[f"theta_t_{k}_m2_s2"].tolist() for k in ("mean", "min", "max")}}
out["hom"] = {"t": hom.t.tolist(), "theta_t": hom.theta_t.tolist()}
out["reason"] = r["scene"].homogeneous_reason()
p = r["spheres"]
out["spheres"] = [p.dim, p.diameter, p.density]
try:
    ModelI(p, law, CoulombFriction(0.5, 0.1), closure="exact")
    out["exact"] = None
except ValueError as err:
    out["exact"] = str(err)

c = runpy.run_path("example_conductivity.py")
out["peak"] = c["peak"]
out["ratio_printed"] = float(c["gd"].kappa_hat(1e-6) / c["lun"].kappa_hat(1e-6))
disks = c["disks"]
out["disks"] = [disks.dim, disks.diameter, disks.density]
problem = c["hot_spot"]("garzo-dufty-c0-disks").build()
out["scene_conductivity"] = [type(problem.conductivity).__name__, problem.conductivity.e,
                             float(c["model"].effective_restitution(1e100))]
kappa = {}
for dim, particles, new, old in ((2, disks, "garzo-dufty-c0-disks", "enskog-disks"), (3, p, "garzo-dufty-c0", "lun")):
    for e in E_LIST:
        kappa[f"{dim} {e}"] = [CONDUCTIVITY.create(new, particles, e).kappa_hat(PHI).tolist(),
                               CONDUCTIVITY.create(old, particles, e).kappa_hat(PHI).tolist()]
out["kappa"] = kappa
refused = {}
for radial, e in (("henderson", 0.0405), ("henderson", 0.042), ("torquato", 0.1005), ("torquato", 0.103)):
    try:
        CONDUCTIVITY.create("garzo-dufty-c0-disks", disks, e, radial)
        refused[f"{radial} {e}"] = None
    except ValueError as err:
        refused[f"{radial} {e}"] = str(err)
out["refused"] = refused
out["cache_extra"] = [str(x) for x in _compile._EXTRA]
print("@@" + json.dumps(out))
"""

USER_DRIVER = """
import json, runpy, sys
import closures
from closures import _compile
V_GRID, THETA = json.loads(sys.argv[1])
r = runpy.run_path("example_user.py")
out = {"closures_file": closures.__file__, "e": r["law"].e(V_GRID).tolist(),
       "factor": r["law"].dissipation_factor(THETA).tolist(), "theta_t": r["res"].theta_t.tolist(),
       "cache_extra": [str(x) for x in _compile._EXTRA]}
print("@@" + json.dumps(out))
"""


def doc_blocks():
    """{label: code} of the page's Python blocks (label: the first line without '# ')."""
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)
    out = {}
    for code in blocks:
        label = code.split("\n", 1)[0]
        assert label.startswith("# "), f"unlabelled Python block in {DOC.name}: {label!r}"
        assert label[2:] not in out, f"two Python blocks labelled {label!r} in {DOC.name}"
        out[label[2:]] = code
    return out


def _run(script, args, cwd, pythonpath, cache):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(str(p) for p in pythonpath),
               GRANULAR_COOLING_CACHE=str(cache), OMP_WAIT_POLICY="passive")
    proc = subprocess.run([sys.executable, "-c", script, json.dumps(args)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-6000:]
    line = [ln for ln in proc.stdout.splitlines() if ln.startswith("@@")][-1]
    return json.loads(line[2:])


def _build_package(tmp):
    """closures/ and continuum/ with the doc's files written and its registrations appended."""
    for pkg in ("closures", "continuum"):
        shutil.copytree(ROOT / pkg, tmp / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    for label, code in doc_blocks().items():
        if label.startswith("file: "):
            path = tmp / label[len("file: "):]
            assert not path.exists(), f"{path} exists already: the doc must add a new file"
            path.write_text(code.split("\n", 1)[1])
        elif label.startswith("add to: "):
            with open(tmp / label[len("add to: "):], "a") as fh:
                fh.write("\n" + code.split("\n", 1)[1])


@pytest.fixture(scope="module")
def package_run(tmp_path_factory):
    """The doc's files and registrations in a copy of the package (kept between runs for its
    numba cache, tests/kept_tree.py); both examples run from a fresh folder beside it."""
    tree = kept_tree("doc_package", [ROOT / "closures", ROOT / "continuum", DOC, Path(__file__)], _build_package)
    cwd = tmp_path_factory.mktemp("doc_package")
    blocks = doc_blocks()
    (cwd / "example_restitution.py").write_text(blocks["example: restitution"])
    (cwd / "example_conductivity.py").write_text(blocks["example: conductivity"])
    out = _run(DRIVER, [V_GRID, THETA_SMOOTH + THETA_KINK, E_LIST, PHI], cwd, [tree], tree / "numba-cache")
    assert Path(out["closures_file"]).is_relative_to(tree)
    return out


def _build_user(tmp):
    (tmp / "thornton_ning.py").write_text(doc_blocks()["file: closures/restitution/thornton_ning.py"].split("\n", 1)[1])


@pytest.fixture(scope="module")
def user_run(tmp_path_factory):
    """The law's file as a module of the user's own project, with the unmodified package."""
    tree = kept_tree("doc_user", [ROOT / "closures", ROOT / "continuum", DOC, Path(__file__)], _build_user)
    cwd = tmp_path_factory.mktemp("doc_user")
    (cwd / "example_user.py").write_text(doc_blocks()["example: user module"])
    out = _run(USER_DRIVER, [V_GRID, THETA_SMOOTH + THETA_KINK], cwd, [tree, ROOT], tree / "numba-cache")
    assert Path(out["closures_file"]).is_relative_to(ROOT)
    out["module"] = str(tree / "thornton_ning.py")
    return out


def test_every_block_is_run():
    labels = set(doc_blocks())
    assert labels == {"file: closures/restitution/thornton_ning.py", "add to: closures/restitution/__init__.py",
                      "example: restitution", "example: user module",
                      "file: closures/conductivity/garzo_dufty_c0.py", "add to: closures/conductivity/__init__.py",
                      "example: conductivity"}


# -- Thornton & Ning, written out independently of the doc's kernel ---------------------------
def tn_e(v, v_y=V_Y):
    v = np.asarray(v, float)
    r = v_y / np.maximum(v, v_y)
    e = (6 * 3 ** 0.5 / 5) ** 0.5 * np.sqrt(1 - r ** 2 / 6) * (r / (r + 2 * np.sqrt(6 / 5 - r ** 2 / 5))) ** 0.25
    return np.where(v <= v_y, 1.0, e)


def maxwell_factor(theta, v_y=V_Y):
    """E_rate[1 - e^2] with density v^3 exp(-v^2/(4 theta)) / (8 theta^2); zero below v_y."""
    s = math.sqrt(theta)

    def f(u):  # u = v/sqrt(theta): density u^3 exp(-u^2/4)/8
        return (1 - tn_e(u * s, v_y) ** 2) * u ** 3 * math.exp(-u * u / 4) / 8
    return quad(f, v_y / s, np.inf, epsabs=0, epsrel=1e-12, limit=200)[0]


def test_formula_properties():
    """The stated formula itself: continuous at v_y (e = 1), tail 1.185 (v_y/v)^(1/4)."""
    assert tn_e(V_Y * (1 + 1e-12)) == pytest.approx(1.0, abs=1e-11)
    tail = (6 * 3 ** 0.5 / 5) ** 0.5 * (1 / (2 * (6 / 5) ** 0.5)) ** 0.25
    assert tail == pytest.approx(1.185, abs=5e-4)
    assert tn_e(1e6 * V_Y) * 1e6 ** 0.25 == pytest.approx(tail, rel=1e-6)


def test_law_e_is_the_formula(package_run):
    np.testing.assert_allclose(package_run["e"], tn_e(V_GRID), rtol=1e-14, atol=0)


def test_maxwell_factor_equals_quadrature(package_run):
    """The package's fixed quadrature against scipy's adaptive one: relative 1e-10 where e(v) is
    smooth on the thermal speeds; where its kink at v_y lies among them the fixed panels do not
    split at the kink, and closures/restitution/base.py states ~1e-6 (2e-6 absolute is the
    largest error of this law over Theta = 2e-5 ... 1 m^2/s^2, measured)."""
    got = np.array(package_run["factor"])
    ref = np.array([maxwell_factor(t) for t in THETA_SMOOTH + THETA_KINK])
    n = len(THETA_SMOOTH)
    np.testing.assert_allclose(got[:n], ref[:n], rtol=1e-10)
    np.testing.assert_allclose(got[n:], ref[n:], rtol=0, atol=2e-6)
    assert np.all(np.diff(ref[n:]) > 0) and 0 < ref[n] < 1e-2 < ref[-1]  # hotter: more plastic impacts


def test_cool_equals_independent_ode(package_run):
    """cool() with the law = solve_ivp of dTheta/dt = -(2/N) c_n X phi g0 Theta^{3/2}/(d sqrt(pi)),
    X by scipy's quadrature: 1e-5, set by the package's quadrature near the kink (above)."""
    dim, d, _ = package_run["spheres"]
    phi, c_n = 0.1, 12.0  # the doc's phi; c_n of 3D (Eq. 17)
    g0 = (2 - phi) / (2 * (1 - phi) ** 3)  # Carnahan-Starling
    t = np.array(package_run["cool"]["t"])
    ref = solve_ivp(lambda _t, y: [-(2 / dim) * c_n * maxwell_factor(y[0]) * phi * g0 * y[0] ** 1.5 / (d * math.sqrt(math.pi))],
                    (0.0, t[-1]), [2.5e-3], method="DOP853", rtol=1e-10, atol=1e-16, t_eval=t)
    assert package_run["cool"]["level"] == "ode"
    np.testing.assert_allclose(package_run["cool"]["theta_t"], ref.y[0], rtol=1e-5)
    assert ref.y[0][-1] < 0.3 * 2.5e-3  # it did cool


def test_uniform_field_scene_reproduces_cool(package_run):
    """A uniform periodic scene is homogeneous; the field solver forced on it (scipy DOP853,
    rtol 1e-10) stays uniform and equals cool() to the solvers' accuracy: 1e-7, because cool()
    at its default rtol is itself 3e-8 off DOP853 at rtol 1e-13 on the same rates here (the
    quadrature's X(Theta) is only piecewise smooth while the kink moves through its panels)."""
    f, h = package_run["field"], package_run["hom"]
    assert package_run["reason"] is not None
    np.testing.assert_array_equal(f["t"], h["t"])
    np.testing.assert_allclose(f["mean"], h["theta_t"], rtol=1e-7)
    np.testing.assert_allclose(f["min"], f["max"], rtol=1e-12)


def test_exact_closure_refuses_a_law_without_plateau(package_run):
    assert "high-speed limit of e" in package_run["exact"]


def test_law_from_a_user_module(package_run, user_run):
    """The same file in the user's project: the same numbers, and its file is in the cache key."""
    np.testing.assert_array_equal(user_run["e"], package_run["e"])
    np.testing.assert_array_equal(user_run["factor"], package_run["factor"])
    np.testing.assert_allclose(user_run["theta_t"][-1], package_run["cool"]["theta_t"][-1], rtol=1e-14)
    assert user_run["cache_extra"] == [user_run["module"]]
    assert package_run["cache_extra"] == []  # inside the package: already in the key


# -- Garzo & Dufty (1999) -------------------------------------------------------------------
def kappa_closed_form(dim, e, phi, rho, d, garzo_dufty):
    """k0 [(A/g0)(1 + b1 phi g0)(1 + b2 phi g0) + c phi^2 g0], coefficients written out per dimension."""
    phi = np.asarray(phi, float)
    if dim == 2:
        g0 = (1 - 7 * phi / 16) / (1 - phi) ** 2  # Henderson
        k0 = 0.5 * math.sqrt(math.pi) * rho * d
        a = 8 / ((1 + e) * (3 + e)) if garzo_dufty else 8 / ((1 + e) * (19 - 15 * e))
        b1, b2, c = 0.75 * (1 + e), 0.375 * (1 + e) ** 2 * (2 * e - 1), 2 * (1 + e) / math.pi
    else:
        g0 = (2 - phi) / (2 * (1 - phi) ** 3)  # Carnahan-Starling
        k0 = 75 * math.sqrt(math.pi) / 384 * rho * d
        eta = (1 + e) / 2  # Lun et al. (1984) as MFIX gt_pde_lun
        a = 32 / ((1 + e) * (9 + 7 * e)) if garzo_dufty else 8 / (eta * (41 - 33 * eta))
        b1, b2, c = 12 / 5 * eta, 12 / 5 * eta ** 2 * (4 * eta - 3), 512 * eta / (25 * math.pi)
    pg = phi * g0
    return k0 * ((a / g0) * (1 + b1 * pg) * (1 + b2 * pg) + c * phi * pg)


@pytest.mark.parametrize("dim", [2, 3])
def test_garzo_dufty_closed_form_and_limits(package_run, dim):
    _, d, rho = package_run["disks" if dim == 2 else "spheres"]
    for e in E_LIST:
        gd, old = (np.array(x) for x in package_run["kappa"][f"{dim} {e}"])
        np.testing.assert_allclose(gd, kappa_closed_form(dim, e, PHI, rho, d, True), rtol=1e-13)
        np.testing.assert_allclose(old, kappa_closed_form(dim, e, PHI, rho, d, False), rtol=1e-13)
        if e == 1.0:
            np.testing.assert_allclose(gd, old, rtol=1e-15)  # elastic: Enskog, both
        else:
            dilute = (19 - 15 * e) / (3 + e) if dim == 2 else (49 - 33 * e) / (9 + 7 * e)
            assert gd[0] / old[0] == pytest.approx(dilute, rel=1e-8)  # phi = 1e-9
            assert np.all(gd > old)


def test_garzo_dufty_refuses_a_negative_conductivity(package_run):
    """Disks, e < 1/2: the closed form itself is negative near packing below e = 0.041
    (Henderson) and 0.102 (Torquato, g0 diverging at packing); the constructor says so there, and
    only there."""
    refused = package_run["refused"]
    assert "kappa <= 0" in refused["henderson 0.0405"] and refused["henderson 0.042"] is None
    assert "kappa <= 0" in refused["torquato 0.1005"] and refused["torquato 0.103"] is None
    _, d, rho = package_run["disks"]
    phi = 0.82 * (1 - 1e-9)
    assert kappa_closed_form(2, 0.0405, phi, rho, d, True) < 0 < kappa_closed_form(2, 0.042, phi, rho, d, True)


def test_scene_selects_the_conductivity_by_name(package_run):
    """Scene(conductivity="garzo-dufty-c0-disks") builds that closure at the model's high-temperature
    e_eff, and the larger conductivity flattens the hot spot faster than Enskog disks."""
    name, e, e_eff = package_run["scene_conductivity"]
    assert name == "GarzoDuftyC0Disks" and e == pytest.approx(e_eff, rel=1e-12) and e < 0.9
    assert package_run["ratio_printed"] == pytest.approx((19 - 15 * 0.9) / (3 + 0.9), rel=1e-5)
    peak = package_run["peak"]  # Theta_T max at t = 0.03 s; at t = 0: 2.29e-3, mean 3.91e-4
    assert 3.8e-4 < peak["garzo-dufty-c0-disks"] < 0.9 * peak["enskog-disks"] < 0.9 * 2.29e-3


# -- the record's name ------------------------------------------------------------------------
def test_numba_tells_records_apart_by_name_and_fields_only():
    """Why a record name must be unique: two NamedTuple classes with the same name and fields
    run the kernel compiled for the first (numba's dispatcher fingerprints name and fields)."""
    from typing import NamedTuple

    import numba
    from numba.extending import overload

    def record():
        class Args(NamedTuple):
            e: float
        return Args

    first, second = record(), record()

    def which(a):
        raise NotImplementedError

    @overload(which)
    def _which(a):
        return (lambda a: 1.0) if a.instance_class is first else (lambda a: 2.0)

    @numba.njit
    def call(a):
        return which(a)

    assert call(first(0.5)) == 1.0
    assert call(second(0.5)) == 1.0  # the first class's kernel: the reason for the rule
    assert len(call.signatures) == 1


def test_a_taken_record_name_is_refused():
    from typing import NamedTuple

    from closures._compile import kernel
    from closures.restitution import REGISTRY, register_kernels

    class ConstantArgs(NamedTuple):  # the name of the package's constant-e record
        e: float

    @kernel(inline="always")
    def half_e(v, a):
        return 0.5 * a.e

    with pytest.raises(ValueError, match="'ConstantArgs' is registered already"):
        register_kernels(ConstantArgs, half_e)
    assert REGISTRY.create("constant", 0.9).e(1.0) == 0.9
