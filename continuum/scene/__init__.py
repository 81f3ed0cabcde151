"""Scenes: the declaration of a spatially resolved cooling problem, its checks and its run.

Holds: :mod:`~continuum.scene.scene` (the Scene dataclass: geometry, fields, walls, model; its
fields and frame times), :mod:`~continuum.scene.validation` (every declaration checked, one
ParameterError naming the parameter), :mod:`~continuum.scene.levels` (the level policy: the lowest
level that represents a scene, and which stepper and backend fit it), :mod:`~continuum.scene.outputs`
(what a run writes: statistics, figures, params.json).

May import: closures, continuum.errors, continuum.homogeneous, continuum.equations,
continuum.steppers (traits), continuum.backends, continuum.run, continuum.io.
"""

from continuum.errors import ParameterError as SceneParameterError  # noqa: F401
from continuum.scene.scene import (BACKENDS, LEVELS, MAX_FRAMES, MIN_CELLS, Scene, SceneRun,  # noqa: F401
                                   snapshot_frames)
