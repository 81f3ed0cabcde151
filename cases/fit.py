"""``granular-cooling fit``: calibrate collision parameters from a measured cooling curve.

    granular-cooling fit DATA.csv --model model-ii --restitution velocity --free e0,mu,beta0 --output DIR

DATA.csv has named columns with SI units in the header (continuum.fit.data): ``t_s``,
``theta_t_m2_s2`` and/or ``theta_r_m2_s2`` and/or ``theta_r_over_theta_t``, each optionally with
``sigma_<column>``. The particles and every parameter that is not free are flags (SI; defaults: the
paper's steel-bead monolayer, 2D, d = 2 mm, q = 0.4, phi = 0.2, e0 = 0.9, A = 0.4, Va^2 = 0.02
m^2/s^2, mu = 0.6, beta0 = 0.1); a flag's value is the initial guess of a free parameter. The
initial Theta_T (theta_t0) is fitted unless ``--theta-t0`` fixes it; Model II's theta_r0 is the
equilibrium value unless given or free. A value flag the model does not have (``--e`` with e(v),
``--e0``/``--A``/``--Va`` with a constant e, ``--mu``/``--beta0``/``--q`` without friction,
``--theta-r0`` without an evolved Theta_R) is refused, unless a candidate named with ``--compare``
uses it; ``--holdout`` needs a comparison. ``--model model-ii-sonine`` fits the Sonine-corrected
Model II (docs/sonine.md). ``--model-error`` runs the DSMC at the fitted parameters and states the
analytic model's error (fit.json ``model_error``; intervals widened or "model error dominates");
``--forward dsmc`` then refines the fit with the DSMC as forward model (fit.json ``dsmc_forward``);
both need model-ii or model-ii-sonine, and ``--dsmc-particles``/``--dsmc-runs``/``--dsmc-seed``
apply only with one of them.

Writes fit.json (parameters with value, ci95, status; covariance; identifiability; criterion;
goodness of fit; the ranking of the models on the same data; undefined numbers as null),
fit.png (data, fitted curve with its 95 % band, residuals), corner.png (pairwise 95 % regions,
each parameter's chi^2 curve), profile.png (profile likelihood of each profiled parameter: the
poorly determined ones, or all with ``--profile all``), ranking.png, fit_curve.csv and
params.json. Everything is computed first and then written as a set: into a staging folder that
is renamed into place (a new output folder), or whose files replace those of an existing folder
one by one (``--force``; outputs of an earlier fit that this one does not write are removed). A
refusal, a failure, Ctrl-C (exit status 130) or SIGTERM (143) leaves no output folder and no
changed file behind. Bad input (a malformed file, a temperature outside the physical range, a
flag that does not apply, an impossible bound) is one line on stderr naming the flag or the
column, exit status 2, before anything is computed; a failed computation one line, exit status 1.
"""

from __future__ import annotations

import contextlib
import math
import os
import shutil
import signal
import sys
import tempfile
import threading
import time
from pathlib import Path


from cases._common import (DEFAULT_PHI, STEEL_A, STEEL_BETA0, STEEL_DENSITY_KG_M3, STEEL_DIAMETER_M, STEEL_E0,
                           STEEL_MU, STEEL_VA2_M2_S2, versions)
from cases.cli import UsageError
from closures import Particles
from closures.errors import ComputationError
from continuum.fit import CoolingProblem, ModelSetup, parameters_of, read_cooling_csv
from continuum.fit import dsmc_forward, plots
from continuum.fit.compare import candidate_setups, compare, given_parameters_used
from continuum.fit.data import TIME_COLUMN, SERIES
from continuum.fit.estimate import PROFILE_MODES, fit_problem, jsonable
from continuum.fit.problem import FitInputError, model_names
from continuum.io.files import remove_files, write_csv, write_json

#: the value flags: parameter name -> (flag, default); the parser's default is None (not typed)
VALUE_FLAGS = {"e": ("--e", STEEL_E0), "e0": ("--e0", STEEL_E0), "A": ("--A", STEEL_A),
               "Va": ("--Va", STEEL_VA2_M2_S2 ** 0.5), "mu": ("--mu", STEEL_MU), "beta0": ("--beta0", STEEL_BETA0),
               "phi": ("--phi", DEFAULT_PHI), "theta_t0": ("--theta-t0", None), "theta_r0": ("--theta-r0", None)}
#: --q when not typed: solid spheres (the monolayer of the paper)
DEFAULT_Q = 0.4
DEFAULT_HOLDOUT = 0.25
#: the files a fit writes (an earlier fit's that this one does not write are removed by --force)
FIT_OUTPUTS = ("fit.json", "fit.png", "corner.png", "profile.png", "ranking.png", "fit_curve.csv", "params.json")
#: flags of the problem's parameters and of its other inputs (continuum.fit.problem.FitInputError)
_INPUT_FLAGS = {"free": "--free", "bounds": "--bounds", "series": "--series", "restitution": "--restitution",
                "model": "--model"}
#: what a parameter needs, for the refusal of a flag the model does not have
_NEEDS = {"e": "a constant e (--restitution constant; with e(v) the high-speed value is --e0)",
          "e0": "e(v) of Eq. (1) (--restitution velocity; a constant e is --e)",
          "A": "e(v) of Eq. (1) (--restitution velocity)", "Va": "e(v) of Eq. (1) (--restitution velocity)",
          "mu": "Coulomb friction (model-i, model-ii or an effective-restitution fit)",
          "beta0": "the tangential restitution of Model I or II (model-i, model-ii)",
          "theta_r0": "an evolved Theta_R (model-ii)"}


def add_parser(sub):
    """The ``fit`` subcommand on the subparsers ``sub`` of granular-cooling."""
    p = sub.add_parser("fit", help="fit collision parameters to a measured cooling curve (CSV)",
                       description=__doc__.split("\n\n")[0])
    p.add_argument("data", help="CSV with t_s, theta_t_m2_s2 [, theta_r_m2_s2, theta_r_over_theta_t, sigma_...]")
    p.add_argument("--model", default="model-ii", choices=model_names(),
                   help="kinetic-theory model (default model-ii; model-ii-sonine: Model II with evolved Sonine "
                   "cumulants, docs/sonine.md, constant e when collision parameters are free)")
    p.add_argument("--restitution", default="velocity", choices=("constant", "velocity"),
                   help="constant e, or e(v) = e0 [1 - A exp(-(v/Va)^2)] (default velocity)")
    p.add_argument("--free", required=True, help="comma-separated parameters to fit, e.g. e0,mu,beta0 "
                   "(names: e | e0,A,Va; mu, beta0; phi; theta_t0; theta_r0 for Model II)")
    p.add_argument("--series", help="comma-separated series to fit: theta_t,theta_r,ratio (default: all in the file)")
    p.add_argument("--output", default="output/fit", help="output folder (default output/fit)")
    p.add_argument("--force", action="store_true", help="write into an existing, non-empty output folder")
    g = p.add_argument_group("particles (SI)")
    g.add_argument("--dim", type=int, default=2, choices=(2, 3), help="2 (disks or a monolayer) or 3 (spheres); default 2")
    g.add_argument("--diameter", type=float, default=STEEL_DIAMETER_M, help="d [m] (default 2e-3)")
    g.add_argument("--density", type=float, help="kg/m^3 in 3D, mass per particle area kg/m^2 in 2D "
                   "(default steel; it does not enter homogeneous cooling, only the grains' Brownian "
                   "temperature k_B T/m, the lowest temperature a fit accepts)")
    g.add_argument("--q", type=float, default=None,
                   help=f"q = 4I/(m d^2) (default {DEFAULT_Q:g}: solid spheres; Model I and II only)")
    v = p.add_argument_group("parameter values: fixed, or the initial guess of a free one (SI)")
    for name, (flag, default) in VALUE_FLAGS.items():
        if name == "theta_r0":
            v.add_argument(flag, dest=name, default=None,
                           help="Theta_R at t = 0 [m^2/s^2] or 'equilibrium' (Model II; default equilibrium)")
        elif name == "theta_t0":
            v.add_argument(flag, dest=name, type=float, default=None,
                           help="Theta_T at t = 0 [m^2/s^2]: fixes it (default: fitted, from the first point)")
        else:
            v.add_argument(flag, dest=name, type=float, default=None, help=f"default {default:g}")
    p.add_argument("--bounds", help="narrower bounds of free parameters, e.g. e0=0.5:1,mu=0:2 (an end may be empty)")
    p.add_argument("--profile", default="auto", choices=PROFILE_MODES,
                   help="profile likelihood of the poorly determined parameters (auto, default), of every "
                   "free parameter (all), or of none (Wald intervals only)")
    p.add_argument("--compare", default="all", help="rank models on the same data: all (default), none, or "
                   "a comma-separated list of MODEL/RESTITUTION, e.g. classical/constant,model-ii/velocity")
    p.add_argument("--holdout", type=float, default=None,
                   help=f"fraction of the latest times held out for the comparison (0: none; default "
                   f"{DEFAULT_HOLDOUT:g})")
    d = p.add_argument_group("the DSMC as forward model (model-ii, model-ii-sonine; docs/sonine.md)")
    d.add_argument("--forward", default="analytic", choices=("analytic", "dsmc"),
                   help="analytic: the model's curves (default); dsmc: refine the analytic fit with the DSMC "
                   "of the same collision rule as forward model (implies --model-error)")
    d.add_argument("--model-error", action="store_true",
                   help="report the analytic model's error against a DSMC run at the fitted parameters, and "
                   "widen or flag the intervals where it is not small")
    d.add_argument("--dsmc-particles", type=int, default=None,
                   help=f"particles per DSMC run (default {dsmc_forward.DSMCForward.n_particles}; raised "
                   f"until the ensemble's noise is below {dsmc_forward.NOISE_RATIO:.2g} of the data's sigma)")
    d.add_argument("--dsmc-runs", type=int, default=None,
                   help=f"DSMC runs in the ensemble (default {dsmc_forward.DSMCForward.runs}, >= 2)")
    d.add_argument("--dsmc-seed", type=int, default=None,
                   help="seed of the first DSMC run (the others: seed + 1, ...; default 0)")
    return p


#: the DSMC flags: (flag, DSMCForward field)
_DSMC_FLAGS = (("--dsmc-particles", "dsmc_particles", "n_particles"), ("--dsmc-runs", "dsmc_runs", "runs"),
               ("--dsmc-seed", "dsmc_seed", "seed"))


def dsmc_from(args, setup):
    """The DSMC ensemble of --forward dsmc / --model-error (None without either); UsageError naming
    the flag for a model without the DSMC's collision rule, a bad value, or a DSMC flag unused."""
    wanted = args.forward == "dsmc" or args.model_error
    typed = {field: getattr(args, dest) for _, dest, field in _DSMC_FLAGS if getattr(args, dest) is not None}
    if not wanted:
        for flag, dest, _ in _DSMC_FLAGS:
            if getattr(args, dest) is not None:
                raise UsageError(flag, f"{flag} does not apply: it sets the DSMC of --forward dsmc or --model-error")
        return None
    why = dsmc_forward.unsupported(setup)
    if why is not None:
        flag = "--forward" if args.forward == "dsmc" else "--model-error"
        raise UsageError(flag, f"{flag} needs --model model-ii or model-ii-sonine: {why}")
    try:
        return dsmc_forward.DSMCForward(**typed)
    except ValueError as err:
        text = str(err)
        flag = next((f for f, _, field in _DSMC_FLAGS if text.startswith(field)), "--dsmc-particles")
        raise UsageError(flag, f"{flag}: {text}") from None


def _names(text, flag):
    items = [s.strip() for s in (text or "").split(",") if s.strip()]
    if not items:
        raise UsageError(flag, f"{flag}: give at least one name")
    return items


def parse_bounds(text):
    """``"e0=0.5:1,mu=:2"`` -> {"e0": (0.5, 1.0), "mu": (None, 2.0)}; UsageError naming --bounds."""
    out = {}
    for item in (text or "").split(","):
        item = item.strip()
        if not item:
            continue
        name, sep, rng = item.partition("=")
        lo, sep2, hi = rng.partition(":")
        if not sep or not sep2 or not name.strip():
            raise UsageError("--bounds", f"--bounds: {item!r} is not NAME=LO:HI")
        if name.strip() in out:
            raise UsageError("--bounds", f"--bounds: {name.strip()!r} is given twice")
        try:
            out[name.strip()] = tuple(None if s.strip() == "" else float(s) for s in (lo, hi))
        except ValueError:
            raise UsageError("--bounds", f"--bounds: {item!r}: the ends must be numbers") from None
        if any(v is not None and not math.isfinite(v) for v in out[name.strip()]):
            raise UsageError("--bounds", f"--bounds: {item!r}: the ends must be finite")
    return out


def particles_from(args):
    density = args.density
    if density is None:
        density = STEEL_DENSITY_KG_M3 if args.dim == 3 else 2.0 * STEEL_DENSITY_KG_M3 * args.diameter / 3.0
    try:
        return Particles(dim=args.dim, diameter=args.diameter, density=density,
                         q=DEFAULT_Q if args.q is None else args.q)
    except ValueError as err:
        text = str(err)
        flag = "--q" if text.startswith("q ") else "--density" if text.startswith("density") else "--diameter"
        raise UsageError(flag, text) from None


def _typed_values(args) -> dict:
    """The value flags the user typed (parameter name -> value)."""
    vals = {}
    for name, (flag, _) in VALUE_FLAGS.items():
        v = getattr(args, name)
        if v is None:
            continue
        if name == "theta_r0" and v != "equilibrium":
            try:
                v = float(v)
            except ValueError:
                raise UsageError(flag, f"{flag} must be a temperature [m^2/s^2] or 'equilibrium', got {v!r}") from None
        vals[name] = v
    return vals


def _values(typed) -> dict:
    """Every value flag's value: the typed ones, else the defaults."""
    return {name: d for name, (_, d) in VALUE_FLAGS.items() if d is not None} | typed


def _candidates(text, particles):
    """None (no comparison), "all", or the list of ModelSetup named in ``text``."""
    if text in ("none", "all"):
        return None if text == "none" else "all"
    setups, _ = candidate_setups(particles)
    by_label = {s.label: s for s in setups}
    out = []
    for label in _names(text, "--compare"):
        if label not in by_label:
            raise UsageError("--compare", f"--compare: no candidate {label!r}; valid: all, none, "
                             f"{', '.join(sorted(by_label))}")
        if by_label[label] in out:
            raise UsageError("--compare", f"--compare: {label!r} is listed twice")
        out.append(by_label[label])
    return out


def check_flags_act(args, typed, setup, candidates):
    """Refuse (UsageError naming the flag) a typed value flag, --q or --holdout that acts neither on
    the fitted model nor on a candidate named with --compare (module docstring)."""
    own = set(parameters_of(setup))
    named = [] if candidates in (None, "all") else [c for c in candidates if c != setup]
    hint = ("" if candidates is None else
            "; to set it for the ranking, name a candidate that has it with --compare MODEL/RESTITUTION")
    for name in typed:
        if name in own or any(name in given_parameters_used(setup, c) for c in named):
            continue
        flag = VALUE_FLAGS[name][0]
        raise UsageError(flag, f"{flag} does not apply: {setup.label} has no parameter {name}, which needs "
                               f"{_NEEDS.get(name, 'another model')}{hint}")
    if args.q is not None and not setup.rotating and not any(c.rotating for c in named):
        raise UsageError("--q", f"--q does not apply: the rates of {setup.label} do not depend on q = 4I/(m d^2) "
                                f"(only Model I and II have rotation){hint}")
    if args.holdout is not None:
        if candidates is None:
            raise UsageError("--holdout", "--holdout sets the held-out part of the model comparison, and "
                                          "--compare none makes none: drop --holdout or compare")
        if not 0 <= args.holdout < 1:
            raise UsageError("--holdout", f"--holdout must lie in [0, 1), got {args.holdout!r}")


def check_output(path, force) -> Path:
    """The absolute output folder, checked before anything is computed and without creating it:
    an existing path must be a folder, empty unless ``force``, writable; a missing one needs a
    writable folder as its nearest existing ancestor."""
    if not str(path).strip():
        raise UsageError("--output", "the output folder must be a path, got an empty string (--output '')")
    p = Path(path).expanduser().absolute()
    if p.exists() or p.is_symlink():
        if not p.is_dir():
            raise UsageError("--output", f"output path {str(p)!r} exists and is not a folder; choose another --output")
        if not force and any(p.iterdir()):
            raise FileExistsError(f"output directory {str(p)!r} already exists and is not empty; "
                                  "pass --force to overwrite its files or choose another --output")
        if not _writable(p):
            raise UsageError("--output", f"output folder {str(p)!r} is not writable; choose another --output")
        return p
    parent = p.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise UsageError("--output", f"cannot create output folder {str(p)!r}: {str(parent)!r} is not a folder; "
                                     "choose another --output")
    if not _writable(parent):
        raise UsageError("--output", f"cannot create output folder {str(p)!r}: {str(parent)!r} is not writable; "
                                     "choose another --output")
    return p


def _writable(folder: Path) -> bool:
    """A probe file can be made and removed in ``folder`` (os.access is no proof: root, read-only
    file systems); the folder's modification time is restored."""
    try:
        before = folder.stat()
        fd, probe = tempfile.mkstemp(prefix=".write-probe.", suffix=".tmp", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError:
        return False
    with contextlib.suppress(OSError):
        os.utime(folder, ns=(before.st_atime_ns, before.st_mtime_ns))
    return True


def _folder_mode():
    mask = os.umask(0)
    os.umask(mask)
    return 0o777 & ~mask


@contextlib.contextmanager
def staged_output(out: Path):
    """A staging folder for the outputs of ``out`` (module docstring): a missing ``out`` is built
    in a hidden sibling of its top-most missing ancestor, renamed into place when the block ends;
    an existing one gets a hidden staging subfolder whose files replace its own (os.replace,
    each atomic), then the outputs of an earlier fit not written now are removed. The staging
    folder is removed if the block raises, Ctrl-C included."""
    if out.is_dir():
        tmp = Path(tempfile.mkdtemp(prefix=".fit-staging.", suffix=".tmp", dir=out))
        try:
            yield tmp
            written = sorted(f.name for f in tmp.iterdir())
            for name in written:
                os.replace(tmp / name, out / name)
            remove_files(out, names=[n for n in FIT_OUTPUTS if n not in written])
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        return
    top = out
    while not top.parent.exists():
        top = top.parent
    tmp = Path(tempfile.mkdtemp(prefix=f".{top.name}.", suffix=".tmp", dir=top.parent))
    try:
        os.chmod(tmp, _folder_mode())
        leaf = tmp / out.relative_to(top)
        leaf.mkdir(parents=True, exist_ok=True)
        yield leaf
        os.rename(tmp, top)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


class _Terminated(BaseException):
    """SIGTERM, raised where the fit is, so that its staging folder is removed."""


#: the Python layers of the compiler: a signal that arrives while they run is deferred
_COMPILER_PATHS = (f"{os.sep}numba{os.sep}", f"{os.sep}llvmlite{os.sep}")


def _in_compiler(frame) -> bool:
    """True when ``frame`` or a caller runs numba's or llvmlite's Python code (compiling a kernel
    or loading it from the cache; a compiled kernel that runs has no Python frame)."""
    while frame is not None:
        if any(part in frame.f_code.co_filename for part in _COMPILER_PATHS):
            return True
        frame = frame.f_back
    return False


def _resend_when_compiled(signum, main_id):
    while True:
        frame = sys._current_frames().get(main_id)
        if frame is None or not _in_compiler(frame):
            break
        time.sleep(0.02)
    os.kill(os.getpid(), signum)


@contextlib.contextmanager
def _interrupts():
    """Within the block SIGINT raises KeyboardInterrupt and SIGTERM :class:`_Terminated` where the
    fit is, except while numba compiles: an exception raised there lands in a ctypes callback of
    llvmlite, is printed and dropped, and leaves numba's library half built (a RuntimeError later,
    a traceback); the signal is then sent again as soon as the compiler has returned."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    main_id = threading.get_ident()

    def handler(signum, frame):
        if _in_compiler(frame):
            threading.Thread(target=_resend_when_compiled, args=(signum, main_id), daemon=True).start()
            return
        raise KeyboardInterrupt if signum == signal.SIGINT else _Terminated()

    old = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, h in old.items():
            signal.signal(sig, h)


def _problem(data, setup, free, values, args, series):
    own = parameters_of(setup)
    try:
        return CoolingProblem(data, setup, free, {k: v for k, v in values.items() if k in own},
                              bounds=parse_bounds(args.bounds), series=series)
    except FitInputError as err:
        flag = VALUE_FLAGS[err.parameter][0] if err.parameter in VALUE_FLAGS else _INPUT_FLAGS.get(err.parameter)
        if flag is None:
            raise ValueError(str(err)) from None
        raise UsageError(flag, str(err)) from None


def run(args) -> int:
    """Run the fit of ``args`` (the parsed ``fit`` subcommand); returns the exit status."""
    start = time.perf_counter()
    data = read_cooling_csv(args.data)
    particles = particles_from(args)
    setup = ModelSetup(particles, args.model, args.restitution)
    free = _names(args.free, "--free")
    series = None if args.series is None else _names(args.series, "--series")
    candidates = _candidates(args.compare, particles)
    typed = _typed_values(args)
    check_flags_act(args, typed, setup, candidates)
    holdout = DEFAULT_HOLDOUT if args.holdout is None else args.holdout
    values = _values(typed)
    if "theta_t0" not in values and "theta_t0" not in free:
        free.append("theta_t0")
    forward = dsmc_from(args, setup)
    prob = _problem(data, setup, free, values, args, series)
    out = check_output(args.output, args.force)
    with _interrupts():
        try:
            return _compute_and_write(prob, setup, particles, data, values, candidates, holdout, out, args, start,
                                      forward)
        except BaseException as err:
            stop = _interruption(err)
            if isinstance(stop, _Terminated):
                print("granular-cooling: terminated (SIGTERM)", file=sys.stderr, flush=True)
                return 143
            if stop is not None and stop is not err:
                raise KeyboardInterrupt from None  # one line, exit status 130 (cases.cli.main)
            raise


def _interruption(err):
    """The KeyboardInterrupt or SIGTERM behind ``err``: ``err`` itself, or one that a library
    turned into another exception while it unwound (e.g. numba interrupted while it compiles)."""
    seen = set()
    while err is not None and id(err) not in seen:
        if isinstance(err, (KeyboardInterrupt, _Terminated)):
            return err
        seen.add(id(err))
        err = err.__cause__ or err.__context__
    return None


def _compute_and_write(prob, setup, particles, data, values, candidates, holdout, out, args, start, forward=None):
    print(f"fit: {setup.label} e, {particles.dim}D, {data.n_points(prob.series)} points of "
          f"{', '.join(prob.series)} from {data.source}; free: {', '.join(prob.free)}", flush=True)
    result = fit_problem(prob, profile=args.profile, progress=lambda line: print("  " + line, flush=True))
    print(f"  level {prob.level}; {result.optimizer['nfev']} evaluations + {result.optimizer['njev']} "
          f"Jacobians, {result.optimizer['ode_solves']} solves in {result.optimizer['wall_time_s']:.2f} s")
    if forward is not None:
        print(f"model error of {setup.model} against the DSMC at the fitted parameters ...", flush=True)
        dsmc_forward.model_error(result, forward)
    for line in report_lines(result):
        print("  " + line)
    comparison = None
    if candidates is not None:
        if candidates != "all" and setup not in candidates:
            candidates = [setup] + candidates
        print(f"comparing the models on the same data (held-out: the last {holdout:.0%} of the times) ...",
              flush=True)
        comparison = compare(prob, result, values=values, candidates=None if candidates == "all" else candidates,
                             holdout=holdout)
        for line in comparison.table():
            print("  " + line)
    if args.forward == "dsmc":
        print("refining with the DSMC as forward model ...", flush=True)
        analytic, result = result, dsmc_forward.refine(result, forward,
                                                       progress=lambda line: print("  " + line, flush=True))
        result.dsmc_forward["analytic_model_error"] = analytic.model_error
        for line in report_lines(result):
            print("  " + line)
    files = write_outputs(out, result, comparison, args, time.perf_counter() - start)
    print(f"wrote {', '.join(str(out / f) for f in files)}")
    return 0


def _num(v, spec=".2f"):
    """``v`` formatted, or "undefined" (None or not finite)."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "undefined"
    return f"{v:{spec}}"


def report_lines(result) -> list[str]:
    """The parameter table, the goodness of fit and the identifiability report as text lines."""
    width = max([8] + [len(result.parameters[n].method) for n in result.free])
    lines = [f"{'parameter':10s} {'value':>12s}  {'95 % interval':31s} {'method':{width}s} status"]
    for name in result.free:
        e = result.parameters[name]
        lo, hi = e.ci95
        ci = f"[{'...' if lo is None else f'{lo:.5g}'}, {'...' if hi is None else f'{hi:.5g}'}]"
        unit = f" {e.unit}" if e.unit else ""
        lines.append(f"{name:10s} {_num(e.value, '12.5g')}  {ci:31s} {e.method:{width}s} {e.status}"
                     f"{unit and ' (' + e.unit + ')'}")
    lines.append(f"chi2 {_num(result.chi2)} for {result.n} points, {len(result.free)} free "
                 f"(k = {result.k}); AIC {_num(result.aic)}, AICc {_num(result.aicc)}, BIC {_num(result.bic)}")
    g = result.goodness
    if g.get("tested"):
        lines.append(f"goodness of fit: chi2/dof = {_num(result.chi2 / g['dof'], '.3g')} for {g['dof']} degrees of "
                     f"freedom, P(chi2 >= observed) = {_num(g['p_upper'], '.3g')}: {g['verdict']}")
    elif g:
        lines.append(f"goodness of fit: {g['verdict']}")
    for name, nz in result.noise.items():
        if nz["sigma"] == "estimated":
            lines.append(f"{name}: no sigma column, relative error estimated {nz['relative_error']:.3g}")
    lines.append("combinations of the fit coordinates, worst determined first (std = 1/singular value"
                 + (", times the Birge ratio" if result.inflation > 1 else "") + "):")
    for c in result.combinations:
        lines.append(f"  std {_num(c.std, '10.3g')}  {c.status:18s} {c.text}")
    lines.extend(_dsmc_lines(result))
    for w in result.warnings:
        lines.append(f"warning: {w}")
    return lines


def _dsmc_lines(result) -> list[str]:
    """The model-error report and the DSMC refinement's summary (when the fit has them)."""
    lines = []
    me = getattr(result, "model_error", None)
    if me is not None:
        d = me["dsmc"]
        lines.append(f"model error against the DSMC ({d['runs']} x {d['n_particles']} particles, "
                     f"{d['collisions_per_particle']:.0f} collisions per particle, {d['wall_time_s']:.1f} s; its noise "
                     + ", ".join(f"{k} {v:.2f}" for k, v in me["noise_ratio"].items()) + " sigma at most):")
        lines.append("  rms (analytic - DSMC)/sigma per series: "
                     + ", ".join(f"{k} {v:.2f}" for k, v in me["series_chi"].items()))
        for name, e in me["parameters"].items():
            lines.append(f"  {name:10s} shift {e['shift']:+.4g} = {e['shift_in_sd']:.2f} sd -> "
                         f"{'small' if e['small'] else e['status']}")
    fw = getattr(result, "dsmc_forward", None)
    if fw is not None:
        d = fw["dsmc"]
        lines.append(f"DSMC forward model: {len(fw['iterations'])} refinement(s), "
                     f"{'settled' if fw['converged'] else 'NOT settled'}; chi2 of the data against the DSMC at "
                     f"the refined values {fw['chi2_dsmc']:.2f} for {fw['n_points']} points; ensemble {d['runs']} x "
                     f"{d['n_particles']} (noise " + ", ".join(f"{k} {v:.2f}" for k, v in fw["noise_ratio"].items())
                     + f" sigma at most); DSMC time {fw['dsmc_wall_time_s']:.1f} s of {fw['wall_time_s']:.1f} s")
    return lines


def fit_json(result, comparison, args, elapsed) -> dict:
    """The content of fit.json: the fit's summary, the ranking, the data and provenance (every
    undefined or non-finite number as null)."""
    s = result.summary()
    prob = result.problem
    doc = {"parameters": s["parameters"], "covariance": s["covariance"], "criterion": s["criterion"],
           "goodness_of_fit": s["goodness_of_fit"], "covariance_inflation": s["covariance_inflation"],
           "converged": s["converged"],
           "ranking": None if comparison is None else comparison.as_dict(),
           "model": s["model"], "restitution": s["restitution"], "level": s["level"],
           "particles": {"dim": prob.setup.particles.dim, "diameter_m": prob.setup.particles.diameter,
                         "density": prob.setup.particles.density, "q": prob.setup.particles.q},
           "fixed": s["fixed"], "identifiability": s["identifiability"], "noise": s["noise"],
           "quantile_95": s["quantile"], "profiles": s["profiles"], "optimizer": s["optimizer"],
           "warnings": s["warnings"],
           "model_error": getattr(result, "model_error", None),
           "dsmc_forward": getattr(result, "dsmc_forward", None),
           "data": {"file": str(Path(prob.data.source).resolve()), "series": list(prob.series),
                    "n_points": result.n, "t_range_s": [float(prob.data.t[0]), float(prob.data.t[-1])]},
           "arguments": _arguments(args), "elapsed_s": round(elapsed, 3), "versions": versions()}
    if comparison is not None:
        for row in doc["ranking"]["ranking"] + doc["ranking"]["not_ranked"]:
            row["values"] = {k: _round(v) for k, v in row["values"].items()}
    return jsonable(doc)


def _round(v, digits=6):
    return float(f"{v:.{digits}g}") if isinstance(v, float) and math.isfinite(v) else v


def _arguments(args) -> dict:
    """The command's arguments as parsed (None: a flag not typed, its default applies)."""
    return {k: v for k, v in vars(args).items() if k != "command"}


def _curve_columns(result) -> dict:
    prob = result.problem
    t_pos = prob.data.t[prob.data.t > 0]
    band = result.band(t_pos) if t_pos.size else {}
    cols = {TIME_COLUMN: t_pos}
    for name, (m, lo, hi) in band.items():
        col = SERIES[name].column
        cols[f"fit_{col}"] = m
        cols[f"lo95_{col}"] = lo
        cols[f"hi95_{col}"] = hi
    return cols


def write_outputs(out, result, comparison, args, elapsed) -> list[str]:
    """Compute fit.json and fit_curve.csv, then write every output as a set (:func:`staged_output`)."""
    prob = result.problem
    doc = fit_json(result, comparison, args, elapsed)
    cols = _curve_columns(result)
    files = []
    with staged_output(out) as folder:
        write_json(folder / "fit.json", doc)
        files.append("fit.json")
        figures = [("fit.png", plots.fit_png, result), ("corner.png", plots.corner_png, result),
                   ("profile.png", plots.profile_png, result)]
        if comparison is not None:
            figures.append(("ranking.png", plots.ranking_png, comparison))
        for name, draw, what in figures:
            try:
                if draw(folder / name, what) is not None:
                    files.append(name)
            except (ValueError, ArithmeticError) as err:  # matplotlib on numbers it cannot lay out
                raise ComputationError(f"drawing {name} failed ({type(err).__name__}: {err}); nothing was "
                                       "written") from None
        write_csv(folder / "fit_curve.csv", cols, comments=[f"fitted {prob.setup.label} e with its 95 % pointwise "
                                                            "band (delta method); SI units"])
        files.append("fit_curve.csv")
        write_json(folder / "params.json", jsonable({"command": "granular-cooling fit", "arguments": _arguments(args),
                                                     "versions": versions(), "files": files + ["params.json"]}))
        files.append("params.json")
    return files
