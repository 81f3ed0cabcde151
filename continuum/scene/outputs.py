"""``Scene.run``: run a scene at its level and write everything the command line writes.

A field run: the ParaView series and the checkpoint (continuum.run.loop), ``statistics.csv``,
``cooling.png`` (mean, minimum and maximum Theta_T, the mean Theta_R where the model has one,
and the homogeneous cooling of the same mean initial state for reference), ``snapshots.png`` and
``params.json`` (the scene's parameters, the level and why, the solver and its statistics, the
versions). A homogeneous scene: ``cooling.csv``, ``cooling.png`` and ``params.json``.
No physics here: the numbers come from the solvers, the figures from continuum.io.plots.
"""

from __future__ import annotations

import numpy as np

from closures.errors import ComputationError

from continuum.io import plots as field_plots
from continuum.homogeneous import cool
from continuum.io.files import write_csv, write_json
from continuum.io.provenance import versions


def run_scene(scene, out_dir, *, force=False, resume=False, progress=False, field=False, log=None,
              stop_after=None):
    """See :meth:`continuum.scene.Scene.run`."""
    from continuum.scene import SceneParameterError
    from continuum.scene.scene import SceneRun

    say = log or (lambda line: None)
    scene.validate()
    level, why = scene.level_choice()
    homogeneous = level == "homogeneous" and not field
    if homogeneous and resume:
        raise SceneParameterError("resume", f"{scene.name} is homogeneous and runs in one go: there is nothing "
                                  "to resume (field=True, --field, runs it on a field level)")
    if level == "homogeneous" and not homogeneous:
        level, why = scene.field_level(), "a field level forced (--field) on a homogeneous scene"
    if not homogeneous:
        scene.check_field_solver()
    with scene._output(out_dir, force, resume, log) as out:
        if homogeneous:
            return _run_homogeneous(scene, out, why, say, SceneRun)
        say(f"{scene.name}: level {level} ({why}); solver {scene.field_solver()}, {scene.discretisation()}, "
            f"model {scene.model.name}")
        for line in scene.scale_report():
            say("  " + line)
        result, eq = scene._field_run(out, resume, progress, stop_after, scene.snapshot_frames(), log)
        if result.info.get("note") == "already complete" and (out / "params.json").exists():
            say(f"{scene.name}: the run in {out} is already complete; its files are kept as they are")
            return SceneRun(scene, out, level, why, result, sorted(p.name for p in out.iterdir()), eq)
        files = write_field_outputs(scene, out, result, eq, level, why, resumed=resume)
        say(f"wrote {out}/field.pvd (+{len(result.t)} frames), " + ", ".join(f for f in files if f != "field.pvd")
            + f"; wall time {result.info.get('wall_time_s', 0):.2f} s")
        return SceneRun(scene, out, level, why, result, files, eq)


def scene_parameters(scene):
    """The scene's declaration for params.json (SI units)."""
    return {"scene": scene.name, "description": scene.description, "parameters": dict(scene.parameters),
            "model": repr(scene.model), "box_m": [list(b) for b in scene.box],
            "cells": None if scene.cells is None else list(scene.cells), "backend": scene.backend_name(),
            "mesh": None if scene.mesh is None else repr(scene.mesh),
            "walls": repr(scene.walls), "t_end_s": scene.t_end, "n_frames": scene.n_frames,
            "frame_spacing": scene.frame_spacing}


def _run_homogeneous(scene, out, why, say, SceneRun):
    say(f"{scene.name}: level homogeneous ({why}); running the homogeneous solver "
        "(use --field to force the field solver)")
    res = scene.run_homogeneous()
    say(f"  level used: {res.level}")
    write_csv(out / "cooling.csv", {"t_s": res.t, "theta_t_m2_s2": res.theta_t,
                                    "theta_r_m2_s2": res.theta_r, "e_eff": res.e_eff},
              comments=[scene.description, f"level: {res.level}",
                        "theta_r: evolved (Model II), implied q lam Theta_T (Model I) or 0"])
    field_plots.cooling_png(out / "cooling.png", res.t, res.theta_t, None, None,
                            title=f"{scene.name}: homogeneous ({res.level}), {scene.model.name}",
                            theta_r=res.theta_r if np.any(res.theta_r > 0) else None,
                            log_time=scene.frame_spacing == "log")
    write_json(out / "params.json", scene_parameters(scene) | {
        "level": res.level, "reason": why, "info": res.info,
        "files": ["cooling.csv", "cooling.png", "params.json"], "versions": versions()})
    say(f"wrote {out}/cooling.csv, cooling.png, params.json")
    return SceneRun(scene, out, "homogeneous", why, res, ["cooling.csv", "cooling.png", "params.json"])


def homogeneous_reference(scene, result):
    """The homogeneous cooling of the run's mean initial state (mean phi, mass-weighted Theta_T
    and Theta_R of frame 0) at the frame times, or None where the model cannot cool it."""
    stats = result.stats
    phi_mean = float(np.mean(scene.fields()[0]))
    theta_t0 = float(stats["theta_t_mean_m2_s2"][0])
    theta_r0 = float(stats["theta_r_mean_m2_s2"][0]) if scene.model.carries_rotation else "equilibrium"
    times = np.clip(np.asarray(result.t, float), 0.0, None)
    try:
        return cool(scene.model, phi_mean, theta_t0, float(times[-1]), theta_r0=theta_r0, t_eval=times)
    except (ValueError, ComputationError):
        return None


def write_field_outputs(scene, out, result, eq, level, why, resumed=False):
    """statistics.csv, cooling.png, snapshots.png and params.json of a field run in ``out``;
    returns the names of every file of the run."""
    extent = [c for c in result.stats if c.startswith("energy_J")][0][len("energy_J"):]
    unit_note = {"": "energies in J (2D disks: per monolayer), mass in kg",
                 "_per_m": "energies and mass per metre of the axis the grid lacks (J/m, kg/m)",
                 "_per_m2": "energies and mass per m^2 of the cross-section the grid lacks (J/m^2, kg/m^2)"}[extent]
    write_csv(out / "statistics.csv", result.stats,
              comments=[scene.description, unit_note,
                        "theta_r: evolved (Model II), implied q lam Theta_T (Model I) or 0; "
                        "energy_J includes the rotational energy"])
    hom = homogeneous_reference(scene, result)
    theta_r = result.stats["theta_r_mean_m2_s2"]
    field_plots.cooling_png(
        out / "cooling.png", result.t, result.stats["theta_t_mean_m2_s2"], result.stats["theta_t_min_m2_s2"],
        result.stats["theta_t_max_m2_s2"], title=f"{scene.name}: {scene.model.name}, {level} level",
        homogeneous=None if hom is None else (hom.t, hom.theta_t, "homogeneous, same mean initial state"),
        theta_r=theta_r if np.any(theta_r > 0) else None, log_time=scene.frame_spacing == "log")
    files = ["field.pvd", "checkpoint.npz", "statistics.csv", "cooling.png"]
    if result.snapshots:
        snaps = {t: eq.snapshot_fields(s) for t, s in result.snapshots.items()}
        title = f"{scene.name}: {scene.model.name}, {level} level"
        if getattr(eq, "mesh_plot", None) is not None:  # the FEniCSx backend: its mesh
            field_plots.mesh_snapshots_png(out / "snapshots.png", eq.mesh_plot, snaps, title=title)
        else:
            field_plots.snapshots_png(out / "snapshots.png", eq.grid, snaps, title=title)
        files.append("snapshots.png")
    info = {k: v for k, v in result.info.items() if isinstance(v, (int, float, str, dict, type(None)))}
    if resumed:
        info["resumed"] = True
    files.append("params.json")
    write_json(out / "params.json", scene_parameters(scene) | {
        "level": level, "level_reason": why, "solver": scene.field_solver(),
        "solver_options": {k: v for k, v in scene.solver_options.items() if isinstance(v, (int, float, str, bool, list))},
        "statistics_units": unit_note, "run": info, "files": files, "versions": versions()})
    return files
