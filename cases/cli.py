"""``granular-cooling``: run the scenes of :mod:`cases.scenes` from the command line.

    granular-cooling list
    granular-cooling run SCENE [--output DIR] [--frames N] [--backend {py-pde,fenicsx}] [--solver NAME]
                               [--dt S] [--adaptive] [--accuracy A] [--field] [--force | --resume] [--no-progress]
                               [scene parameters: --model M --cells N --t-end S --level L ...]
    granular-cooling run SCENE --help          (the scene's parameters with their units and ranges)
    granular-cooling fit DATA.csv --model M --free e0,mu,beta0 --output DIR ...   (cases/fit.py)
    mpirun -n N granular-cooling run SCENE --solver explicit_mpi --dt S ...   (docs/mpi.md)

A homogeneous scene (uniform, periodic/adiabatic walls) runs the homogeneous solver and
says so; ``--field`` forces the field solver. Field runs write a ParaView series
(``field.pvd`` + ``field_*.vtu``), ``statistics.csv``, PNG snapshots and cooling curve,
``params.json`` and a ``checkpoint.npz`` after every frame, from which ``--resume``
continues an interrupted run (continuum.scene.Scene.run writes the same from Python). Under
``mpirun`` (py-pde's ``explicit_mpi`` solver) rank 0 runs the frames and writes every file;
the other ranks only step their part of the grid.

Every bad input is one line on stderr naming the flag, its valid range and the value, with
exit status 2, before anything is computed or written; a run that fails is one line with exit
status 1 (a folder the run created is removed again; an interrupted run keeps its checkpoint).
"""

from __future__ import annotations

import argparse
import inspect
import re
import sys
from pathlib import Path

# Only light imports here: the package (numba, py-pde) is imported inside main(), so that a Ctrl-C
# while it loads is one line, not a traceback.

#: the argparse dest prefix of the scene-function parameters
_SCENE_PARAM = "scene_param__"
#: flags of the Scene fields and options that are not scene-function parameters
#: the smallest relative tolerance of py-pde's and scipy's solvers (scipy raises a smaller one to
#: 100 eps with a warning)
MIN_RTOL = 1e-12
_FLAGS = {"n_frames": "--frames", "dt": "--dt", "solver": "--solver", "accuracy": "--accuracy", "backend": "--backend",
          "adaptive": "--adaptive", "decomposition": "--decomposition", "field": "--field",
          "resume": "--resume", "force": "--force", "output": "--output"}


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error (no usage block): 'PROG: error: MESSAGE (see PROG --help)'."""

    def error(self, message):
        scene = re.match(r"argument SCENE: invalid choice: (.*) \(choose from (.*)\)$", message)
        if scene:
            message = f"no such scene {scene[1]}; choose from {scene[2]}"
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


class _HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Keep the scene docstring's layout."""


class UsageError(ValueError):
    """A command-line option that does not apply (``flag`` names it)."""

    def __init__(self, flag, message):
        super().__init__(message)
        self.flag = flag


def build_parser():
    from cases.scenes import SCENES

    ap = _Parser(prog="granular-cooling", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="list the scenes")
    run = sub.add_parser("run", help="run a scene", formatter_class=_HelpFormatter,
                         description="Run a scene of cases/scenes.py; 'granular-cooling run SCENE --help' lists "
                                     "its parameters with their units, ranges and defaults.")
    scenes = run.add_subparsers(dest="scene", required=True, metavar="SCENE",
                                help="one of: " + ", ".join(SCENES))
    for name, factory in SCENES.items():
        doc = inspect.getdoc(factory) or ""
        p = scenes.add_parser(name, help=" ".join(doc.split("\n\n")[0].split()), description=doc,
                              formatter_class=_HelpFormatter)
        _add_run_options(p)
        _add_scene_parameters(p, factory)
    from cases import fit as fit_command

    fit_command.add_parser(sub)
    return ap


def _add_run_options(p):
    from cases._scene_params import Quantity
    from continuum.scene import BACKENDS, MAX_FRAMES
    from continuum.steppers import solver_names, traits

    frames = Quantity("output frames", lo=2, hi=MAX_FRAMES, kind=int)
    dt = Quantity("time step", unit="s", lo=0.0, lo_open=True)
    accuracy = Quantity("accuracy", lo=0.0, hi=1.0, lo_open=True)
    g = p.add_argument_group("run options")
    g.add_argument("--output", type=_output_path, help="output folder (default output/SCENE)")
    g.add_argument("--frames", type=frames.parse, metavar="N",
                   help=f"number of output frames, whole, in {frames.interval()} (default: the scene's, 40)")
    g.add_argument("--backend", choices=BACKENDS,
                   help="py-pde (grids, every level; the default of the box scenes) or fenicsx (DOLFINx: the conduction "
                        "level on unstructured meshes, the default of round_cell and cylinder_3d; a box scene without "
                        "periodic axes runs on it with --level conduction; pip install \".[fenicsx]\", Python >= 3.12)")
    native = [n for n in solver_names() if traits(n).native]
    g.add_argument("--solver", choices=solver_names(), metavar="NAME",
                   help="field solver: " + "; ".join(
                       f"{n} ({traits(n).summary}" + (", the default" if traits(n).default_for else "") + ")"
                       for n in native) + "; or a py-pde solver ("
                        + ", ".join(n for n in solver_names() if n not in native) + ")")
    g.add_argument("--dt", type=dt.parse, metavar="S",
                   help=f"fixed time step [s] ({', '.join(native)} and py-pde's explicit solvers; with --adaptive the "
                        "first step of py-pde's adaptive explicit solvers); refused if it cannot be stable")
    g.add_argument("--adaptive", action="store_true",
                   help="adaptive steps for py-pde's explicit solvers ("
                        + ", ".join(n for n in solver_names() if traits(n).adaptive_default) + " always adapt)")
    g.add_argument("--accuracy", type=accuracy.parse, metavar="A",
                   help="solver accuracy in (0, 1]: " + "; ".join(f"{n}: {traits(n).accuracy_help}" for n in native)
                        + "; scipy: rtol (default 1e-6); py-pde's adaptive steppers and implicit solvers: their "
                        "tolerance relative to the initial maximum of Theta_T (default 1e-6)")
    g.add_argument("--decomposition", help="explicit_mpi, hydro: MPI processes per axis, e.g. 2,4 (default: py-pde's choice)")
    g.add_argument("--field", action="store_true", help="force a field solver on a homogeneous scene")
    g.add_argument("--force", action="store_true",
                   help="replace an earlier run in a non-empty output folder (its frames are removed first)")
    g.add_argument("--resume", action="store_true", help="continue from the output folder's checkpoint")
    g.add_argument("--no-progress", action="store_true", help="no progress line (shown on a terminal only)")


def _add_scene_parameters(p, factory):
    from cases._scene_params import Quantity

    g = p.add_argument_group(f"parameters of {factory.__name__} (SI units)")
    for name, param in inspect.signature(factory).parameters.items():
        q: Quantity = factory.quantities[name]
        flag = "--" + name.replace("_", "-")
        kw = {"choices": q.choices} if q.kind is str else {"type": q.parse, "metavar": name.upper()}
        g.add_argument(flag, dest=_SCENE_PARAM + name, default=argparse.SUPPRESS,
                       help=q.help_text(param.default), **kw)


def _output_path(text):
    if not text.strip():
        raise argparse.ArgumentTypeError("must be a folder path, got an empty string")
    return text


def make_scene(args):
    """The Scene of ``args``: the scene function called with the scene parameters given, then the
    run options; UsageError for options that do not apply."""
    from cases.scenes import SCENES
    from continuum.steppers import solver_names, traits

    factory = SCENES[args.scene]
    kw = {k[len(_SCENE_PARAM):]: v for k, v in vars(args).items() if k.startswith(_SCENE_PARAM)}
    scene = factory(**kw)
    if args.force and args.resume:
        raise UsageError("--resume", "--force and --resume exclude each other (--force replaces an earlier run, "
                                     "--resume continues it)")
    if args.field and scene.level == "homogeneous":
        raise UsageError("--field", "--field forces a field level, --level homogeneous the homogeneous one: "
                                    "give one of them")
    if args.frames is not None:
        scene.n_frames = args.frames
    if args.backend is not None:
        scene.backend = args.backend
    if scene.backend_impl().own_stepper is not None:
        _own_stepper_options(scene, args)
        scene.validate()
        return scene
    if args.solver is not None:
        scene.solver = args.solver
        if args.solver != "scipy":
            scene.solver_options = {}
    solver = scene.field_solver()
    fits = traits(solver)
    ours = fits.native
    can_adapt = fits.adaptive_flag
    if args.adaptive and not can_adapt and not ours:
        raise UsageError("--adaptive", "--adaptive applies to py-pde's explicit solvers ("
                                       + ", ".join(n for n in solver_names() if traits(n).adaptive_flag)
                                       + f"); the {solver} solver "
                                       + ("always adapts its steps" if fits.adaptive_default else "takes fixed steps"))
    if args.adaptive and ours:
        raise UsageError("--adaptive", f"the {solver} solver adapts its steps by default: drop --adaptive")
    if args.dt is not None:
        scene.solver_options["dt"] = args.dt
        if ours:
            scene.solver_options["adaptive"] = False  # --dt means a fixed step
    if args.adaptive:
        scene.solver_options["adaptive"] = True
    fixed = not fits.adaptive_default and not args.adaptive
    if fixed and args.dt is None:
        raise UsageError("--dt", f"--solver {solver} takes fixed steps: give --dt S"
                                 + (" or --adaptive" if can_adapt else ""))
    if args.accuracy is not None:
        if ours and args.dt is not None:
            raise UsageError("--accuracy", f"--accuracy sets the adaptive step of the {solver} solver; with a fixed "
                                           "--dt it has no effect: give one of them")
        if fixed and not fits.fixed_accuracy:
            raise UsageError("--accuracy", f"the fixed-step {solver} solver has no accuracy control: give "
                                           "--adaptive, or choose the step with --dt")
        if fits.accuracy_option == "rtol" and args.accuracy < MIN_RTOL:
            raise UsageError("--accuracy", f"--accuracy {args.accuracy:g} is the relative tolerance of the {solver} "
                                           f"solver: at least {MIN_RTOL:g} (double precision holds no more)")
        scene.solver_options[fits.accuracy_option] = args.accuracy
    if args.decomposition is not None:
        if not fits.mpi:
            raise UsageError("--decomposition", "--decomposition applies to the MPI solvers only (--solver "
                                                + ", ".join(n for n in solver_names() if traits(n).mpi) + ")")
        try:
            parts = [int(v) for v in args.decomposition.split(",")]
        except ValueError:
            parts = []
        if len(parts) != len(scene.cells) or any(v < 1 and v != -1 for v in parts):
            raise UsageError("--decomposition",
                             f"--decomposition needs one count >= 1 per axis ({len(scene.cells)}), e.g. "
                             f"{','.join(['2'] + ['1'] * (len(scene.cells) - 1))}; got {args.decomposition!r}")
        scene.solver_options["decomposition"] = parts
    scene.validate()
    return scene


def _own_stepper_options(scene, args):
    """The run options of a backend with its own stepper (fenicsx): --dt is its largest step,
    --accuracy where its stepper takes one; the registry's solver options do not apply."""
    backend = scene.backend_impl()
    for flag, given in (("--solver", args.solver is not None), ("--adaptive", args.adaptive),
                        ("--decomposition", args.decomposition is not None)):
        if given:
            raise UsageError(flag, f"{flag} applies to the py-pde backend; --backend {backend.name} has its own solver "
                                   f"({backend.own_stepper_summary}; --dt sets its largest step)")
    if args.dt is not None:
        scene.solver_options["dt"] = args.dt
        scene.solver_options.pop("accuracy", None)  # --dt alone: fixed steps (not the scene's accuracy)
    if args.accuracy is not None:
        if not backend.own_stepper_accuracy:
            raise UsageError("--accuracy", f"--accuracy: the {backend.name} solver takes fixed steps here; choose its "
                                           "largest step with --dt S")
        if args.dt is not None:
            raise UsageError("--accuracy", f"--accuracy sets the {backend.name} solver's adaptive step, --dt a fixed "
                                           "largest step: give one of them")
        scene.solver_options["accuracy"] = args.accuracy


def run(args, comm=None):
    """Run one scene; under MPI (``comm``) only rank 0 prints and reads or writes files."""
    main = comm is None or comm.rank == 0
    scene = make_scene(args)
    level, why = scene.level_choice()
    homogeneous = level == "homogeneous" and not args.field
    if not homogeneous:
        _check_mpi_solver(scene, comm)
    if not main:  # an MPI client rank: steps its subgrid; rank 0 alone runs a homogeneous scene
        if not homogeneous:
            scene.run_field(out_dir=None, resume=args.resume, progress=False)
        return 0
    out = Path(args.output) if args.output is not None else Path("output") / scene.name
    if comm is not None:
        print(f"{scene.name}: {comm.size} MPI processes")
    progress = not args.no_progress and sys.stderr.isatty()
    scene.run(out, force=args.force, resume=args.resume, progress=progress, field=args.field, log=print)
    return 0


def _check_mpi_solver(scene, comm):
    from continuum.steppers import solver_names, traits

    if comm is None:
        return
    solver = scene.field_solver()  # (the level's default when no --solver is given)
    if solver not in solver_names() or not traits(solver).mpi:
        mpi = " or ".join(f"--solver {n}" for n in solver_names() if traits(n).mpi)
        raise UsageError("--solver", f"started as {comm.size} MPI processes, but only {mpi} runs "
                                     f"in parallel (got {solver!r}); see docs/mpi.md")


def _fail(comm, message, code):
    """Report an error on one line; under MPI abort every rank (a rank left waiting would hang)."""
    where = f"[rank {comm.rank}] " if comm is not None and comm.rank else ""
    line = " ".join(str(message).split())
    print(f"{where}granular-cooling: {line}", file=sys.stderr, flush=True)
    if comm is not None:
        sys.stdout.flush()
        comm.Abort(code)
    return code


def _flag_of_name(name, args):
    """The command-line flag of a Python parameter name (``--name-with-dashes`` if none is known)."""
    return _FLAGS.get(name) or "--" + name.replace("_", "-")


def _flag_of(err, args):
    """The command-line flag of a bad scene parameter or option, or None."""
    flag = getattr(err, "flag", None)
    if flag:
        return flag
    name = getattr(err, "parameter", None)
    if name is None:
        return None
    if name in _FLAGS:
        return _FLAGS[name]
    from cases.scenes import SCENES

    factory = SCENES.get(getattr(args, "scene", None))
    if name == "box" and getattr(factory, "box_parameters", ()):  # the flags that set the box
        return "/".join("--" + p.replace("_", "-") for p in factory.box_parameters)
    if factory is not None and name in factory.quantities:
        return "--" + name.replace("_", "-")
    return None


def main(argv=None):
    try:
        return _main(argv)
    except KeyboardInterrupt:
        return _fail(None, "interrupted (Ctrl-C)", 130)


def _main(argv):
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as stop:  # --help (0) or a usage error, already printed (2)
        return stop.code
    if args.command == "list":
        from cases.scenes import SCENES

        for name, f in SCENES.items():
            doc = " ".join(inspect.getdoc(f).split("\n\n")[0].split())
            print(f"{name:14s} {doc}")
        return 0
    from closures.errors import ComputationError
    from continuum.errors import SolverFailure
    from continuum.errors import RunInterrupted
    from continuum.run.mpi import mpi_comm

    try:
        comm = mpi_comm()
    except RuntimeError as err:
        return _fail(None, f"error: {err}", 2)
    try:
        if args.command == "fit":
            from cases import fit as fit_command

            return fit_command.run(args)
        return run(args, comm)
    except ValueError as err:  # bad input: a scene parameter, an option, the output folder, a checkpoint
        flag = _flag_of(err, args)
        text = err.for_flags(lambda name: _flag_of_name(name, args)) if hasattr(err, "for_flags") else str(err)
        return _fail(comm, f"error: argument {flag}: {text}" if flag else f"error: {text}", 2)
    except (FileExistsError, FileNotFoundError) as err:
        return _fail(comm, f"error: {err}", 2)
    except RunInterrupted as err:  # Ctrl-C: the last frame's checkpoint is kept for --resume
        return _fail(None if err.every_rank else comm, str(err), 130)
    except SolverFailure as err:
        return _fail(comm, str(err), 1)
    except ComputationError as err:
        return _fail(comm, f"error: {err}", 1)
    except MemoryError:
        return _fail(comm, "error: out of memory (use fewer --cells or --frames)", 1)
    except OSError as err:  # e.g. the disk filled up while writing a frame
        return _fail(comm, f"error: {err}", 1)


if __name__ == "__main__":
    sys.exit(main())
