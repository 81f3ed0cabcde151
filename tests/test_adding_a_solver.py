"""docs/adding_a_solver.md, run as written: a new stepper in one file plus its registration.

The page's Python blocks are labelled on their first line (``# file: PATH``, ``# edit: PATH``,
``# example: NAME``). The test copies closures/, continuum/ and cases/ to a folder named by their
hash (kept between runs with its own numba cache, tests/kept_tree.py), writes the ``file`` block,
replaces the registry line of the ``edit`` block, and runs a driver in a subprocess with that copy
first on PYTHONPATH, from a fresh temporary folder. It asserts what
could be false:

* the registry lists the new stepper with its traits, and the command line offers it;
* the page's example runs and equals the same Heun integration written out here in numpy on the
  uniform gas, where the conduction vanishes and the rate is Haff's -b Theta^{3/2};
* second order in dt: on the hot spot, the error against rkl2 at accuracy 1e-9 falls about 4x
  for each halving of dt;
* the stepper is refused on the hydrodynamic level (Python and CLI, one line naming the
  parameter each way), and a dt beyond its stability trait is refused before the run.
"""

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from kept_tree import kept_tree

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "adding_a_solver.md"

DRIVER = r"""
import json, runpy, sys
import numpy as np
import continuum
from continuum.steppers import solver_names, traits
from continuum.errors import ParameterError
from cases.scenes import hot_spot, uniform_box

out = {"continuum_file": continuum.__file__, "names": solver_names()}
t = traits("heun")
out["traits"] = {"levels": list(t.levels), "adaptive_default": t.adaptive_default, "stability": t.stability,
                 "exact_sink": t.exact_sink, "accuracy_option": t.accuracy_option}

r = runpy.run_path("example_heun.py")
out["example_steps"] = int(r["result"].info["solver_info"]["steps"])

# the uniform gas: Heun on Haff's law, compared with the driver's own numpy Heun
scene = uniform_box(model="model-i", restitution="constant", cells=8, t_end=1.0, level="conduction")
scene.n_frames, scene.frame_spacing = 2, "linear"
scene.solver, scene.solver_options = "heun", {"dt": 0.0125}
res, eq = scene.run_field()
out["uniform"] = {"theta0": float(scene.fields()[1].flat[0]), "theta_end": res.stats["theta_t_mean_m2_s2"][-1].item(),
                  "b": float(eq.problem.b_const * eq.problem.coef.flat[0])}

# order in dt on the hot spot, against rkl2 at a tight accuracy
def final(solver, opts):
    s = hot_spot(cells=24, t_end=0.02, level="conduction")
    s.n_frames, s.frame_spacing, s.solver, s.solver_options = 2, "linear", solver, opts
    res, _ = s.run_field()
    return np.array(res.final.data, float)

ref = final("rkl2", {"accuracy": 1e-9})
out["errors"] = [float(np.max(np.abs(final("heun", {"dt": dt}) - ref)) / float(np.max(ref)))
                 for dt in (4e-4, 2e-4, 1e-4)]

try:
    s = hot_spot(cells=24, t_end=0.02)
    s.solver = "heun"
    s.validate()
    out["hydro_refusal"] = None
except ParameterError as err:
    out["hydro_refusal"] = [err.parameter, str(err)]
print("RESULT" + json.dumps(out))
"""


def _blocks(text):
    """The labelled Python blocks of the page: (kind, target, code)."""
    out = []
    for code in re.findall(r"```python\n(.*?)```", text, flags=re.S):
        first = code.splitlines()[0]
        m = re.match(r"# (file|edit|example): (\S+)", first)
        assert m, f"unlabelled block in {DOC.name}: {first!r}"
        out.append((m[1], m[2], code))
    return out


def _build(tmp):
    """A copy of the package with the page applied (its examples are written beside the run)."""
    for pkg in ("closures", "continuum", "cases"):
        shutil.copytree(ROOT / pkg, tmp / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tmp / "pyproject.toml")
    for kind, target, code in _blocks(DOC.read_text()):
        if kind == "file":
            assert not (tmp / target).exists(), f"{target} exists already: the page must add a new file"
            (tmp / target).write_text(code)
        elif kind == "edit":
            path = tmp / target
            new = "\n".join(line for line in code.splitlines()[1:] if line.strip())
            key = new.split("=")[0].strip()
            src, n = re.subn(rf"^{re.escape(key)} = .*$", new, path.read_text(), count=1, flags=re.M)
            assert n == 1, f"{target} has no line '{key} = ...' to edit"
            path.write_text(src)


@pytest.fixture(scope="module")
def copy():
    """The package with the page applied, kept between runs for its numba cache (tests/kept_tree.py)."""
    return kept_tree("adding_a_solver", [ROOT / p for p in ("closures", "continuum", "cases", "pyproject.toml")]
                     + [DOC, Path(__file__)], _build)


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    """The folder the page's examples and the driver run in (the copy is not written to)."""
    cwd = tmp_path_factory.mktemp("adding_a_solver")
    for kind, target, code in _blocks(DOC.read_text()):
        if kind == "example":
            (cwd / f"example_{target}.py").write_text(code)
    return cwd


def _env(copy):
    env = dict(os.environ)
    env["PYTHONPATH"] = str(copy) + os.pathsep + env.get("PYTHONPATH", "")
    env["GRANULAR_COOLING_CACHE"] = str(copy / "numba_cache")
    env["OMP_WAIT_POLICY"] = "passive"
    return env


@pytest.fixture(scope="module")
def result(copy, work):
    (work / "driver.py").write_text(DRIVER)
    proc = subprocess.run([sys.executable, "driver.py"], cwd=work, env=_env(copy), capture_output=True, text=True,
                          timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    line = [x for x in proc.stdout.splitlines() if x.startswith("RESULT")][-1]
    return json.loads(line[len("RESULT"):])


def test_the_copy_runs_and_registers_the_stepper(result, copy):
    assert Path(result["continuum_file"]).resolve().is_relative_to(copy.resolve())
    assert "heun" in result["names"]
    assert result["traits"] == {"levels": ["conduction"], "adaptive_default": False, "stability": 2.0,
                                "exact_sink": False, "accuracy_option": None}
    assert result["example_steps"] == 100  # t_end 0.02 s in steps of 2e-4 s


def test_uniform_gas_is_heun_on_haff(result):
    """Where conduction vanishes the rate is -b Theta^{3/2}: Heun's method written out here."""
    u = result["uniform"]
    b, y, dt = u["b"], u["theta0"], 0.0125  # (80 steps below the diffusive limit, 0.0147 s at 8 cells)
    f = lambda th: -b * th ** 1.5  # noqa: E731
    for _ in range(80):
        ys = y + dt * f(y)
        y = 0.5 * (y + ys + dt * f(ys))
    assert u["theta_end"] == pytest.approx(y, rel=1e-12)
    haff = u["theta0"] / (1 + 0.5 * b * np.sqrt(u["theta0"]) * 1.0) ** 2
    assert abs(u["theta_end"] / haff - 1) < 1e-2  # and it is near Haff's closed form


def test_second_order_in_dt(result):
    e = result["errors"]
    orders = [np.log2(e[i] / e[i + 1]) for i in range(2)]
    assert all(1.8 < p < 2.3 for p in orders), (e, orders)


def test_refused_on_the_hydrodynamic_level(result):
    parameter, message = result["hydro_refusal"]
    assert parameter == "solver"
    assert "solver='heun'" in message and "hydrodynamic" in message and "level='conduction'" in message


def test_cli_offers_it_and_refuses_what_does_not_fit(copy, work):
    def cli(*args):
        return subprocess.run([sys.executable, "-m", "cases.cli", "run", *args], cwd=work, env=_env(copy),
                              capture_output=True, text=True, timeout=600)

    help_text = cli("hot_spot", "--help").stdout
    assert "heun (conduction level: Heun's method" in " ".join(help_text.split())
    for args, needle in ((["hot_spot", "--solver", "heun", "--dt", "1e-4"], "--level conduction"),
                         (["hot_spot", "--level", "conduction", "--solver", "heun"], "--dt"),
                         (["hot_spot", "--level", "conduction", "--solver", "heun", "--dt", "1"], "cannot be stable")):
        proc = cli(*args, "--output", str(work / "out_refused"), "--no-progress")
        lines = proc.stderr.strip().splitlines()
        assert proc.returncode == 2 and len(lines) == 1 and "--solver" in lines[0] or "--dt" in lines[0], proc.stderr
        assert needle in lines[0], lines
        assert "solver=" not in lines[0] and "Traceback" not in proc.stderr
        assert not (work / "out_refused").exists()
