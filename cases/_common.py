"""Shared machinery of the figure cases: parameters -> command line, output, provenance, plot style.

A case module declares

* ``NAME`` (its default output folder is ``output/<NAME>``),
* a frozen dataclass of parameters whose fields are declared with :func:`param`
  (each field becomes a command-line flag: ``t_end`` -> ``--t-end``; tuples take
  several values),
* ``produce(params, out)`` that computes, plots and writes through ``out``
  (a :class:`CaseOutput`), returning a dict of extra provenance (e.g. which
  solver level ran),
* ``main(argv=None)`` = ``run_case(NAME, __doc__, Params(), produce, argv)``.

:func:`run_case` parses ``--output DIR`` and ``--force`` plus the parameter flags,
refuses a non-empty output folder without ``--force``, times the run, writes
``params.json`` (parameters, versions, files, timing) and prints every path it wrote.

This module holds no physics: material constants of the paper's experiment are
just numbers, and every formula lives in :mod:`closures`, every solver in
:mod:`continuum`.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import datetime as _dt
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from continuum.io.files import output_folder, save_figure, write_csv, write_json
from continuum.io.provenance import PACKAGE, REPO_ROOT, package_version, versions  # noqa: F401

# ---------------------------------------------------------------------------------------
# The paper's experiment (Grasselli, Bossis & Goutallier 2009, as used by Duan & Feng):
# a monolayer of steel beads, treated as a 2D gas of disks with the sphere's q = 0.4.
# ---------------------------------------------------------------------------------------
STEEL_DIAMETER_M = 2.0e-3  #: bead diameter d [m] (paper Sec. II: 2 mm beads)
STEEL_DENSITY_KG_M3 = 7800.0  #: steel material density [kg/m^3]
STEEL_E0 = 0.9  #: restitution of steel at high impact speed (paper Sec. IV)
STEEL_A = 0.4  #: low-speed reduction of e, Eq. (1)
STEEL_VA2_M2_S2 = 0.02  #: Va^2 of Eq. (1): 200 cm^2/s^2 = 0.02 m^2/s^2
STEEL_MU = 0.6  #: Coulomb friction coefficient (paper Sec. IV, from [31])
STEEL_BETA0 = 0.1  #: sticking tangential restitution (paper Sec. IV, from [31])

# Scene of the cooling runs (Figs. 6-9). The paper gives none of these; see the docstring
# of cases.steel_monolayer for the reasoning behind the defaults.
DEFAULT_PHI = 0.2  #: area fraction of the monolayer (dimensionless)
DEFAULT_THETA_T0 = 2.5e-3  #: initial translational temperature [m^2/s^2] (25 cm^2/s^2)
DEFAULT_T_END_S = 5.0  #: time span of Figs. 8-9 [s]

#: Temperature [m^2/s^2] at which a temperature-independent e_eff (constant e) is evaluated.
THETA_REF = 2.5e-3


def steel_particles(dim: int, q: float):
    """Steel-sized particles of dimension ``dim`` with a given q (e_eff ignores size and density).

    3D: material density 7800 kg/m^3; 2D: mass per particle area, density times diameter.
    For the monolayer of the experiment use ``Particles.monolayer_spheres`` instead.
    """
    from closures import Particles

    density = STEEL_DENSITY_KG_M3 if dim == 3 else STEEL_DENSITY_KG_M3 * STEEL_DIAMETER_M
    return Particles(dim=dim, diameter=STEEL_DIAMETER_M, density=density, q=q)


def param(default, help: str):
    """A case parameter: a dataclass field with a default and a help text (shown by ``--help``)."""
    return field(default=default, metadata={"help": help})


@dataclass(frozen=True)
class SteelMonolayerParams:
    """Parameters shared by the constant-e homogeneous cases of the steel monolayer (Figs. 6, 7)."""

    phi: float = param(DEFAULT_PHI, "area fraction (not given by the paper)")
    theta0: float = param(DEFAULT_THETA_T0, "initial Theta_T0 [m^2/s^2] (not given by the paper)")
    t_end: float = param(2.0, "time span [s]")
    n_times: int = param(401, "number of output times")
    diameter: float = param(STEEL_DIAMETER_M, "bead diameter d [m]")
    density: float = param(STEEL_DENSITY_KG_M3, "material density of steel [kg/m^3]")
    e: float = param(STEEL_E0, "constant normal restitution")
    mu: float = param(STEEL_MU, "Coulomb friction coefficient")
    beta0: float = param(STEEL_BETA0, "sticking tangential restitution")


# ---------------------------------------------------------------------------------------
# Command line
# ---------------------------------------------------------------------------------------
def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


class _HelpFormatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """Keep the case docstring's layout and show every default."""


def build_parser(name: str, description: str | None, defaults) -> argparse.ArgumentParser:
    """``--output``, ``--force`` and one flag per field of the parameter dataclass ``defaults``."""
    parser = argparse.ArgumentParser(
        prog=f"python -m cases.{name}",
        description=(description or "").strip(),
        formatter_class=_HelpFormatter,
    )
    parser.add_argument(
        "--output", type=Path, default=Path("output") / name, help="output directory"
    )
    parser.add_argument(
        "--force", action="store_true", help="write into an existing non-empty output directory"
    )
    for f in dataclasses.fields(defaults):
        value = getattr(defaults, f.name)
        help_text = f.metadata.get("help", "")
        if isinstance(value, bool):
            parser.add_argument(_flag(f.name), dest=f.name, action=argparse.BooleanOptionalAction,
                                default=value, help=help_text)
        elif isinstance(value, tuple):
            elem = type(value[0]) if value else float
            parser.add_argument(_flag(f.name), dest=f.name, type=elem, nargs="+",
                                default=value, help=help_text)
        else:
            parser.add_argument(_flag(f.name), dest=f.name, type=type(value),
                                default=value, help=help_text)
    return parser


def params_from_args(defaults, args: argparse.Namespace):
    """A copy of ``defaults`` with the values given on the command line (tuples stay tuples)."""
    changes = {}
    for f in dataclasses.fields(defaults):
        v = getattr(args, f.name)
        changes[f.name] = tuple(v) if isinstance(getattr(defaults, f.name), tuple) else v
    return dataclasses.replace(defaults, **changes)


# ---------------------------------------------------------------------------------------
# Provenance
# ---------------------------------------------------------------------------------------
# ---------------------------------------------------------------------------------------
# Output of one case run
# ---------------------------------------------------------------------------------------
@dataclass
class CaseOutput:
    """Writes a case's files into ``directory`` and remembers them."""

    name: str
    directory: Path
    params: Any
    files: list[Path] = field(default_factory=list)

    def _comments(self) -> list[str]:
        p = ", ".join(f"{k}={v}" for k, v in dataclasses.asdict(self.params).items())
        return [
            f"{PACKAGE} {package_version()}: case {self.name}",
            f"parameters: {p}",
            "SI units; full parameters and versions in params.json",
        ]

    def csv(self, filename: str, columns: dict, comments: list[str] = ()) -> Path:
        path = write_csv(self.directory / filename, columns, self._comments() + list(comments))
        self.files.append(path)
        return path

    def figure(self, fig, filename: str, dpi: int = 150) -> Path:
        path = save_figure(fig, self.directory / filename, dpi=dpi)
        self.files.append(path)
        return path


@dataclass
class CaseRun:
    """What :func:`run_case` returns: where the files went and how long it took."""

    name: str
    output_dir: Path
    files: list[Path]
    elapsed_s: float
    info: dict


def run_case(
    name: str,
    description: str | None,
    defaults,
    produce: Callable[[Any, CaseOutput], dict | None],
    argv: list[str] | None = None,
) -> CaseRun:
    """Parse ``argv``, prepare the output folder, run ``produce`` and write ``params.json``."""
    args = build_parser(name, description, defaults).parse_args(argv)
    params = params_from_args(defaults, args)
    # the folder is checked (creatable, writable) before the computation, and removed again if
    # this run created it and fails
    with output_folder(args.output, force=args.force) as outdir:
        return _run_in(name, outdir, params, produce, argv)


def _run_in(name, outdir, params, produce, argv):
    out = CaseOutput(name, outdir, params)
    t0 = time.perf_counter()
    with plot_style():
        info = produce(params, out) or {}
    elapsed = time.perf_counter() - t0
    meta = {
        "case": name,
        "module": f"cases.{name}",
        "command": ["python", "-m", f"cases.{name}"]
        + (list(argv) if argv is not None else sys.argv[1:]),
        "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "elapsed_s": round(elapsed, 3),
        "parameters": dataclasses.asdict(params),
        "parameter_help": {f.name: f.metadata.get("help", "") for f in dataclasses.fields(params)},
        "results": info,
        "files": [p.name for p in out.files] + ["params.json"],
        "versions": versions(),
    }
    out.files.append(write_json(outdir / "params.json", meta))
    for p in out.files:
        print(f"wrote {p}")
    print(f"{name}: {len(out.files)} files in {outdir} ({elapsed:.2f} s)")
    return CaseRun(name, outdir, list(out.files), elapsed, info)


# ---------------------------------------------------------------------------------------
# Plotting
# ---------------------------------------------------------------------------------------
STYLE = {
    "figure.dpi": 100,
    "font.size": 10,
    "axes.titlesize": 10,
    "axes.labelsize": 10,
    "legend.fontsize": 8,
    "legend.framealpha": 0.85,
    "xtick.labelsize": 9,
    "ytick.labelsize": 9,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "lines.linewidth": 1.6,
    "savefig.bbox": "tight",
    "savefig.pad_inches": 0.05,
}

#: One look per model, shared by all figures.
MODEL_STYLE = {
    "classical_2d": dict(color="0.45", ls="--", label="classical KT, 2D"),
    "classical_3d": dict(color="0.1", ls="--", label="classical KT, 3D"),
    "jenkins_zhang": dict(color="tab:orange", ls="-.", label="Jenkins & Zhang"),
    "yoon_jenkins": dict(color="tab:purple", ls=":", label="Yoon & Jenkins"),
    "chialvo_sundaresan": dict(color="tab:green", ls="-", label="Chialvo & Sundaresan"),
    "model_i": dict(color="tab:blue", ls="-", label="Model I"),
    "model_ii": dict(color="tab:red", ls="-", label="Model II"),
}


@contextlib.contextmanager
def plot_style():
    """rcParams of all case figures (matplotlib's object API is used: no pyplot state)."""
    import matplotlib

    with matplotlib.rc_context(STYLE):
        yield


def new_figure(nrows: int = 1, ncols: int = 1, width: float = 5.5, height: float = 4.0, **kw):
    """A Figure (Agg canvas, no pyplot) with a grid of axes and constrained layout."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False, **kw)
    return fig, axes


def add_note(ax, text: str, loc: str = "lower left", fontsize: float = 7.5):
    """A boxed note inside the axes (e.g. 'experimental data not available here')."""
    x, ha = (0.02, "left") if "left" in loc else (0.98, "right")
    y, va = (0.03, "bottom") if "lower" in loc else (0.97, "top")
    ax.text(
        x, y, text, transform=ax.transAxes, ha=ha, va=va, fontsize=fontsize, style="italic",
        bbox=dict(boxstyle="round,pad=0.3", fc="white", ec="0.6", alpha=0.9), zorder=10,
    )


NO_EXPERIMENT = "experimental data of {src} not available here: not shown"


def time_grid(t_end: float, n_times: int) -> np.ndarray:
    """Common output times 0 .. t_end [s] for the cooling curves."""
    if not t_end > 0:
        raise ValueError(f"t_end must be > 0 s, got {t_end!r}")
    if n_times < 2:
        raise ValueError(f"n_times must be >= 2, got {n_times!r}")
    return np.linspace(0.0, t_end, n_times)



def cli(main: Callable[[list[str] | None], Any]) -> None:
    """Run ``main`` as a command: a refused output folder or a bad parameter is one line on
    stderr and exit status 2, a computation that fails (closures.errors.ComputationError: no
    root, an ODE that fails) or a file that cannot be written one line and exit status 1,
    Ctrl-C one line and exit status 130, never a traceback."""
    from closures.errors import ComputationError

    try:
        main(None)
    except (FileExistsError, FileNotFoundError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    except (ComputationError, OSError) as exc:  # OSError: e.g. the disk filled up while writing
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(1)
    except KeyboardInterrupt:
        print("interrupted (Ctrl-C)", file=sys.stderr)
        sys.exit(130)
