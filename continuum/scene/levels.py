"""The level policy: the lowest level that represents a scene, and the stepper it runs with.

docs/design.md section 2: a scene whose phi and initial temperatures are uniform, at rest, and
whose walls are periodic or adiabatic is homogeneous (closed form or ODE) unless a field level is
forced; any other scene runs the hydrodynamic level (a temperature difference is a pressure
difference and moves the gas), or the conduction level (frozen phi, no flow) when asked for, or
where the backend has no hydrodynamic level.
"""

from __future__ import annotations

import numpy as np

from closures.walls import AdiabaticWall, PeriodicBoundary

from continuum.errors import ParameterError as SceneParameterError
from continuum.steppers import default_solver


def homogeneous_reason(scene):
    """Why the scene is homogeneous (a string), or None if it needs a field level."""
    phi, th, tr = scene.fields()
    walls = scene.walls.values() if isinstance(scene.walls, dict) else [w for pair in scene.walls for w in pair]
    closed = all(isinstance(w, (PeriodicBoundary, AdiabaticWall)) for w in walls)
    uniform = all(np.ptp(a) <= 1e-14 * max(abs(a).max(), 1e-300) for a in (phi, th, tr))
    at_rest = scene.mesh is not None or not np.any(scene.velocity(scene.grid()))
    if closed and uniform and at_rest:
        return "uniform phi and temperatures, at rest, with periodic/adiabatic walls: nothing flows"
    return None


def level_choice(scene):
    """(level, why): the declared level, or the lowest one that represents the scene."""
    reason = scene.homogeneous_reason()
    if scene.level == "homogeneous":
        if reason is None:
            raise SceneParameterError("level", "{level=homogeneous} needs a uniform scene at rest with periodic "
                                      "or adiabatic walls; this one is not (use 'hydrodynamic' or 'conduction')")
        return "homogeneous", reason
    backend = scene.backend_impl()
    if "hydrodynamic" not in backend.levels and reason is None and scene.level is None:
        raise SceneParameterError("backend", f"{{backend={backend.name}}} runs the {' and '.join(backend.levels)} level "
                                  f"only, and {scene.name} "
                                  "would run the hydrodynamic one: add {level=conduction}, or use {backend=py-pde}")
    if scene.level == "conduction":
        if scene.mesh is None and np.any(scene.velocity(scene.grid())):
            raise SceneParameterError("level", "{level=conduction} has no mean flow, but this scene starts "
                                      "moving (velocity0 is not 0): use the hydrodynamic level")
        return "conduction", ("asked for: phi frozen, no mean flow (right while the box is smaller than a "
                              "few mean free paths or for times short against the acoustic time L/sqrt(Theta))")
    if scene.level == "hydrodynamic":
        return "hydrodynamic", "asked for"
    if reason is not None:
        return "homogeneous", reason
    return "hydrodynamic", ("the scene is inhomogeneous: a temperature or density difference is a pressure "
                            "difference and moves the gas on the acoustic time (docs/design.md section 2)")


def field_level(scene):
    """The level of the field solver: 'conduction' or 'hydrodynamic' (a homogeneous scene
    forced onto a field solver runs the hydrodynamic level unless level='conduction'; a backend
    without the hydrodynamic level runs the conduction level)."""
    if scene.level == "conduction" or "hydrodynamic" not in scene.backend_impl().levels:
        return "conduction"
    return "hydrodynamic"


def field_solver(scene):
    """The field solver's name: the backend's own stepper (fenicsx), else the registry's
    stepper asked for or the default of the field level (continuum.steppers)."""
    own = scene.backend_impl().own_stepper
    if own is not None:
        return own
    return scene.solver or default_solver(scene.field_level())

