"""The backend protocol and the registry of backends by name.

A backend is where a scene is discretised and advanced: py-pde's Cartesian grids
(:mod:`continuum.backends.pypde`) or DOLFINx meshes (:mod:`continuum.backends.fenicsx`). The
Scene asks its backend, never compares a backend's name: which levels and walls it runs, whether
it takes gmsh bodies, how much memory a run needs, how to build the equation, the initial state
and the driver that the one run loop (continuum.run.loop.FieldRun) calls between frames.
"""

from __future__ import annotations


class Backend:
    """What a backend states and does. Traits (class attributes):

    - ``name``: its registry name (the ``backend`` argument, ``--backend``);
    - ``levels``: the field levels it runs;
    - ``periodic``: whether it runs periodic axes;
    - ``takes_meshes``: whether it runs gmsh bodies (continuum.backends.fenicsx.meshes);
    - ``own_stepper``: the name of its own time integrator, or None when it runs the steppers of
      the registry (continuum.steppers);
    - ``own_stepper_summary``, ``own_stepper_accuracy``: that integrator in words, and whether it
      takes an accuracy (``solver_options["accuracy"]``);
    - ``install_hint``: how to install it when :meth:`available` is False.
    """

    name = ""
    levels: tuple = ()
    periodic = True
    takes_meshes = False
    own_stepper: str | None = None
    own_stepper_summary = ""
    own_stepper_accuracy = False
    install_hint = ""

    def available(self) -> bool:
        """Whether its libraries can be imported here."""
        return True

    def validate(self, scene):
        """Refuse (continuum.errors.ParameterError) what this backend cannot run of ``scene``."""

    def memory_estimate(self, scene, kept_snapshots):
        """Bytes a field run of ``scene`` needs, about, with ``kept_snapshots`` frames kept."""
        raise NotImplementedError

    def discretisation(self, scene) -> str:
        """The grid or mesh in words (the command line's first line)."""
        raise NotImplementedError

    def scale_lines(self, scene, phi, theta_t):
        """Extra lines of the scale report for the mean state (phi, theta_t [m^2/s^2])."""
        return []

    def build(self, scene):
        """(equation, initial state, driver) of ``scene`` at its field level, for FieldRun."""
        raise NotImplementedError


class Driver:
    """What the one run loop (continuum.run.loop.FieldRun) asks of a backend's driver, the part
    of a run that differs per backend. ``checkpoint_names``: the float arrays it adds to each
    checkpoint (its solver state beyond the field)."""

    checkpoint_names: tuple = ()

    def comm(self):
        """The MPI communicator of a parallel run, or None (serial)."""
        return None

    def series(self, out_dir, eq):
        """The VTK series frames are written to (``write_frame``, ``entries``, ``stem``)."""
        raise NotImplementedError

    def dt_fixed(self):
        """The fixed step [s] (0: none): the tolerance of a frame time a fixed stepper ends near."""
        return 0.0

    def checkpoint_extra(self, run):
        """{name: float array} of ``checkpoint_names``, saved with each checkpoint."""
        return {}

    def restore(self, run, state, t0, extra):
        """Take a resumed checkpoint's state, time [s] and extra arrays back into the solver."""

    def check(self, run, state):
        """Refuse (ParameterError) a run that cannot succeed, before the first step."""

    def integrate(self, run, state, t0, remaining):
        """Advance ``state`` from ``t0`` [s] through the frame times ``remaining``, handing each to
        ``run.on_frame``; returns (final state, its time [s], info dict)."""
        raise NotImplementedError


_REGISTRY: dict[str, Backend] = {}


def register(backend: Backend):
    """Add a backend to the registry (by its ``name``); returns it."""
    _REGISTRY[backend.name] = backend
    return backend


def backends():
    """The registered backends by name, in registration order."""
    _load()
    return dict(_REGISTRY)


def backend_names():
    return tuple(backends())


def get_backend(name) -> Backend:
    """The backend of a name (ValueError listing the valid names)."""
    found = backends().get(name)
    if found is None:
        raise ValueError(f"backend must be one of {', '.join(backend_names())}, got {name!r}")
    return found


def default_backend(has_mesh: bool) -> Backend:
    """The first registered backend for a box scene (``has_mesh`` False) or a gmsh body."""
    for backend in backends().values():
        if backend.takes_meshes == has_mesh:
            return backend
    raise ValueError("no backend runs this kind of scene")


def _load():
    if not _REGISTRY:
        import continuum.backends.pypde  # noqa: F401  (registers "py-pde")
        import continuum.backends.fenicsx.bridge  # noqa: F401  (registers "fenicsx")
