"""Checks of a Scene's declaration: the grid or mesh, the walls, the stepper against the level.

Each check raises one continuum.errors.ParameterError naming the parameter, its valid range and
the value, before anything is allocated (the command line reports it by its flag).
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from continuum.backends.base import backend_names, get_backend
from continuum.equations import boundaries
from continuum.errors import ParameterError as SceneParameterError
from continuum.steppers import for_level, solver_class, traits

MIN_CELLS = 4
#: the continuum levels need a box of at least this many mean free paths (a Knudsen number L/l... of
#: at most 1: below it the gas streams freely between the walls) and grain diameters
MIN_BOX_MEAN_FREE_PATHS = 1.0
MIN_BOX_DIAMETERS = 2.0
#: a cell narrower than this fraction of a grain resolves nothing the kinetic theory describes
MIN_CELL_DIAMETERS = 0.01


def _real(v):
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def validate_solver(scene, field=False):
    """The solver must exist and integrate the scene's field level (one line naming both). A
    scene that runs the homogeneous level by itself uses no field solver unless ``field`` (a
    forced field run): then the solver must fit the level that run takes."""
    try:
        solver_class(scene.solver)
    except ValueError as err:
        raise SceneParameterError("solver", str(err)) from None
    level = scene.field_level()
    fits = traits(scene.solver)
    if level in fits.levels:
        return
    homogeneous = scene.level is None and scene.homogeneous_reason() is not None
    if homogeneous and not field:
        return  # the homogeneous solver runs; the field solver is checked when a field run is forced
    if scene.level == level:
        why = "asked for"
    elif homogeneous:
        why = "a homogeneous scene forced onto a field level runs the hydrodynamic one"
    else:
        why = "the level of an inhomogeneous scene"
    raise SceneParameterError(
        "solver", f"{{solver={scene.solver}}} integrates the {' and '.join(fits.levels)} level, but this "
        f"scene runs the {level} level ({why}): choose one of {', '.join(for_level(level))}, or "
        f"{{level={fits.levels[0]}}}")


def validate_grid(scene):
    box, cells = scene.box, scene.cells
    if (not isinstance(box, (list, tuple)) or not isinstance(cells, (list, tuple))
            or len(box) not in (1, 2, 3) or len(cells) != len(box)):
        raise SceneParameterError("cells", "box and cells need one entry per axis (1, 2 or 3 axes), got "
                                  f"box = {box!r}, cells = {cells!r}")
    n = len(box)
    for ax, (b, c) in enumerate(zip(box, cells)):
        ok = isinstance(b, (list, tuple)) and len(b) == 2 and all(_real(v) for v in b)
        if not ok or not (math.isfinite(b[0]) and math.isfinite(b[1]) and b[1] > b[0]):
            raise SceneParameterError("box", f"box[{ax}] must be (lo, hi) with finite lo < hi [m], got {b!r}")
        if isinstance(c, bool) or not isinstance(c, numbers.Integral) and not (_real(c) and float(c).is_integer()):
            raise SceneParameterError("cells", f"cells[{ax}] must be a whole number of cells >= {MIN_CELLS}, "
                                      f"got {c!r}")
        if int(c) < MIN_CELLS:
            raise SceneParameterError("cells", f"cells[{ax}] must be >= {MIN_CELLS} (a grid needs at least "
                                      f"{MIN_CELLS} cells per axis to resolve anything), got {c!r}")
    if scene.min_feature is not None:
        dx = max((hi - lo) / c for (lo, hi), c in zip(box, cells))
        if scene.min_feature < 2 * dx:
            need = [math.ceil(2 * (hi - lo) / scene.min_feature) for lo, hi in box]
            raise SceneParameterError(
                "cells", f"grid too coarse: cells = {list(cells)}, but the initial field varies on "
                f"{scene.min_feature:g} m, the cells are {dx:g} m wide and a feature needs at least 2 cells "
                f"(cells >= {need if len(set(need)) > 1 else need[0]})")
    if scene.walls is None:
        raise SceneParameterError("walls", "walls must be given (one wall or a (lower, upper) pair per axis)")
    scene.walls = boundaries.normalise(scene.walls, n)


def validate_mesh(scene):
    """A gmsh body (continuum.backends.fenicsx.meshes.MeshSpec): FEniCSx only, walls by boundary name."""
    from continuum.backends.fenicsx.meshes import MeshSpec

    if not isinstance(scene.mesh, MeshSpec):
        raise SceneParameterError("mesh", f"mesh must be a continuum.backends.fenicsx.meshes body (DiskMesh, CylinderMesh), "
                                  f"got {scene.mesh!r}")
    if not scene.backend_impl().takes_meshes:
        takes = [n for n in backend_names() if get_backend(n).takes_meshes]
        raise SceneParameterError("backend", f"{scene.name} is a {type(scene.mesh).__name__} (an unstructured "
                                  f"mesh): it runs on {{backend={takes[0]}}} only, not on {scene.backend}'s grids")
    if scene.cells is not None and scene.cells != []:
        raise SceneParameterError("cells", "a scene with a mesh has no cells (its mesh size is the mesh's h)")
    scene.box = [tuple(b) for b in scene.mesh.bounding_box()]
    if scene.model.particles.dim != scene.mesh.dim:
        raise SceneParameterError("mesh", f"the {type(scene.mesh).__name__} is {scene.mesh.dim}D, the particles "
                                  f"are {scene.model.particles.dim}D")
    if scene.walls is None:
        raise SceneParameterError("walls", f"walls must be given: one wall or {{name: wall}} for "
                                  f"{', '.join(scene.mesh.boundaries)}")
    from closures.walls.base import Wall

    walls = scene.walls if isinstance(scene.walls, dict) else {n: scene.walls for n in scene.mesh.boundaries}
    scene.mesh.walls_by_tag(walls, {n: n for n in scene.mesh.boundaries})  # names checked
    for name, w in walls.items():
        if not isinstance(w, Wall) or w.periodic:
            raise SceneParameterError("walls", f"walls[{name!r}] must be a thermal, adiabatic or Johnson-Jackson "
                                      f"wall (closures.walls) on a curved boundary, got {w!r}")
    scene.walls = dict(walls)
    if scene.min_feature is not None and scene.min_feature < 2 * scene.mesh.h:
        raise SceneParameterError("h", f"mesh too coarse: h = {scene.mesh.h:g} m, but the initial field varies on "
                                  f"{scene.min_feature:g} m and a feature needs at least 2 cells "
                                  f"(h <= {scene.min_feature / 2:g} m)")



def validate_scales(scene):
    """The continuum must hold: the box at least MIN_BOX_MEAN_FREE_PATHS mean free paths (at the
    mean phi) and MIN_BOX_DIAMETERS grains across its narrowest side, a cell (or mesh size) at least
    MIN_CELL_DIAMETERS of a grain (ParameterError 'box', 'cells' or 'h' otherwise)."""
    from closures.scales import mean_free_path

    d = scene.model.particles.diameter
    side = min(hi - lo for lo, hi in scene.box)
    what = "the mesh's bounding box" if scene.mesh is not None else "the box"
    if side < MIN_BOX_DIAMETERS * d:
        raise SceneParameterError("box", f"{what} is {side:.3g} m across its narrowest side, {side / d:.3g} grain "
                                  f"diameters (d = {d:g} m): a continuum needs at least {MIN_BOX_DIAMETERS:g} grains "
                                  "across")
    phi = _mean_phi(scene)
    try:
        mfp = mean_free_path(scene.model, phi)
    except ValueError:
        return  # phi out of range: refused by the fields' own check, with its name
    if side < MIN_BOX_MEAN_FREE_PATHS * mfp:
        raise SceneParameterError("box", f"{what} is {side:.3g} m across its narrowest side, {side / mfp:.3g} mean free "
                                  f"paths (l = {mfp:.3g} m at the mean phi {phi:.3g}): the kinetic-theory continuum "
                                  f"needs a box of at least {MIN_BOX_MEAN_FREE_PATHS:g} mean free path (below it "
                                  "the grains cross the box without colliding)")
    if scene.mesh is None:
        _check_features_between_centres(scene)
    if scene.mesh is not None:
        h, name = float(scene.mesh.h), "h"
    else:
        h, name = min((hi - lo) / c for (lo, hi), c in zip(scene.box, scene.cells)), "cells"
    if h < MIN_CELL_DIAMETERS * d:
        raise SceneParameterError(name, f"the cells are {h:.3g} m wide, {h / d:.3g} of a grain diameter (d = {d:g} "
                                  f"m): a continuum field does not vary below {MIN_CELL_DIAMETERS:g} d; use fewer "
                                  "cells" if name == "cells" else "use a larger h")


def _mean_phi(scene):
    """The mean initial phi: the number, or the function's mean over at most 32 cell centres per
    axis (the full grid may be large) or over the mesh body's sample points."""
    if not callable(scene.phi):
        return float(scene.phi)
    if scene.mesh is not None:
        return float(np.mean(scene.evaluate(scene.phi, None, "phi")))
    import pde

    coarse = pde.CartesianGrid([tuple(b) for b in scene.box], [min(int(c), 32) for c in scene.cells])
    return float(np.mean(scene.evaluate(scene.phi, coarse, "phi")))


#: the refinement per axis of the check for features between the cell centres, and the most
#: points it evaluates (a larger grid is not checked)
FEATURE_REFINE = 4
FEATURE_MAX_POINTS = 4_000_000


def _check_features_between_centres(scene):
    """A field function that is uniform at the cell centres but not on a grid FEATURE_REFINE
    times finer varies on scales the cells cannot hold: refused (ParameterError 'cells'), not
    silently dropped (the scene would run as a uniform gas)."""
    import pde

    specs = [(name, getattr(scene, name)) for name in ("phi", "theta_t0", "theta_r0")]
    specs = [(name, f) for name, f in specs if callable(f)]
    if not specs:
        return
    n = int(np.prod(scene.cells))
    if n * FEATURE_REFINE ** len(scene.cells) > FEATURE_MAX_POINTS:
        return
    box = [tuple(b) for b in scene.box]
    coarse = pde.CartesianGrid(box, [int(c) for c in scene.cells])
    fine = pde.CartesianGrid(box, [int(c) * FEATURE_REFINE for c in scene.cells])
    for name, f in specs:
        at_centres = scene.evaluate(f, coarse, name)
        if np.ptp(at_centres) > 0:
            continue
        between = scene.evaluate(f, fine, name)
        if np.ptp(between) > 1e-12 * max(abs(float(at_centres.flat[0])), 1e-300):
            dx = max((hi - lo) / c for (lo, hi), c in zip(box, scene.cells))
            raise SceneParameterError("cells", f"{name} varies between the cell centres but is uniform at them: its "
                                      f"features are narrower than the cells ({dx:g} m) and would be lost (the scene "
                                      f"would run as a uniform gas); use more cells")
