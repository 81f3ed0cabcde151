"""Unstructured meshes from gmsh for the FEniCSx backend: the round monolayer cell and a cylinder.

Each function builds a gmsh (PyPI ``gmsh``) model on rank 0 of ``comm``, meshes it with linear
simplices of target size ``h`` [m] (gmsh's MeshSizeMin = MeshSizeMax = h, one thread, no output
on the terminal), turns it into a DOLFINx mesh through ``dolfinx.io.gmsh.model_to_mesh`` (0.11:
``model_to_mesh(model, comm, rank, gdim)``, which distributes the cells over the ranks) and
returns a :class:`continuum.fenicsx.Domain` whose facet tags are the gmsh physical groups of the
boundary, each with its wall:

    disk_domain:     the disk x^2 + y^2 <= R^2 (centre at the origin), tag 1 the rim;
    cylinder_domain: x^2 + y^2 <= R^2, 0 <= z <= H, tags 1 side, 2 bottom (z = 0), 3 top (z = H).

The names of the tags are in ``DISK_TAGS`` and ``CYLINDER_TAGS`` and in the returned Domain's
``names`` attribute ({name: tag}). With linear elements the mesh is
a polygon (polyhedron) inscribed in the curved boundary: its area (volume) and rim length (side
area) converge to pi R^2, 2 pi R (pi R^2 H, 2 pi R H) at second order in h
(tests/test_fenicsx_meshes.py measures it).

gmsh is a process-wide library: if it is already initialised (by the caller) the model is built
in a model of its own and removed afterwards, and gmsh is left initialised; otherwise it is
initialised here (without its SIGINT handler, so that Ctrl-C stays Python's KeyboardInterrupt)
and finalised again, so that the functions can be called any number of times in one process.
"""

from __future__ import annotations

import contextlib
import itertools
import math

from .errors import ParameterError
from .fenicsx import Domain, _import_dolfinx

#: the facet tags of disk_domain and cylinder_domain, by name
DISK_TAGS = {"rim": 1}
CYLINDER_TAGS = {"side": 1, "bottom": 2, "top": 3}
#: the most cells a mesh may have (about 1 GB of DOLFINx mesh and P1 problem); a smaller h is refused
MAX_CELLS = 5_000_000
_MODEL = itertools.count()


def _import_gmsh():
    try:
        import gmsh
    except ImportError as err:  # pragma: no cover - gmsh is in the fenicsx extra
        raise ImportError(f"the gmsh meshes need the gmsh package ({err}): pip install \".[fenicsx]\" "
                          "(Python >= 3.12)") from None
    return gmsh


def _positive(name, value, unit):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise ParameterError(name, f"{name} must be a finite number > 0 [{unit}], got {value!r}")
    return float(value)


def _check_size(h, smallest, cells, what):
    """``h`` [m] against the smallest length of the body and the number of cells it would make."""
    if h > smallest:
        raise ParameterError("h", f"h (mesh size) must be in (0, {smallest:g}] m (at most {what}), got {h!r}")
    if cells > MAX_CELLS:
        raise ParameterError("h", f"h = {h:g} m would make about {cells:.3g} cells, more than {MAX_CELLS:.3g}: "
                             "use a larger h")


@contextlib.contextmanager
def _gmsh_model(comm, name):
    """gmsh with a fresh model on rank 0 (yields the gmsh module there, None on the other ranks)."""
    if comm.rank != 0:
        yield None
        return
    gmsh = _import_gmsh()
    ours = not gmsh.isInitialized()
    if ours:
        gmsh.initialize(argv=[""], readConfigFiles=False, interruptible=False)
    previous = gmsh.model.getCurrent() if not ours else None
    model = f"{name}_{next(_MODEL)}"
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.Verbosity", 0)
        gmsh.option.setNumber("General.NumThreads", 1)
        gmsh.model.add(model)
        yield gmsh
    finally:
        if ours:
            gmsh.finalize()
        else:
            gmsh.model.setCurrent(model)
            gmsh.model.remove()
            if previous:
                gmsh.model.setCurrent(previous)


def _mesh_size(gmsh, h):
    gmsh.option.setNumber("Mesh.MeshSizeMin", h)
    gmsh.option.setNumber("Mesh.MeshSizeMax", h)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 1)
    gmsh.option.setNumber("Mesh.ElementOrder", 1)


def _to_domain(gmsh, comm, gdim, walls_by_tag, names):
    """The DOLFINx mesh of gmsh's current model (built on rank 0, distributed to ``comm``)."""
    _import_dolfinx()
    from dolfinx.io import gmsh as io_gmsh

    data = io_gmsh.model_to_mesh(gmsh.model if gmsh is not None else None, comm, 0, gdim=gdim)
    domain = Domain(data.mesh, data.facet_tags, dict(walls_by_tag))
    domain.names = dict(names)
    return domain


def _comm(comm):
    from mpi4py import MPI

    return MPI.COMM_WORLD if comm is None else comm


def disk_domain(radius, h, wall, comm=None) -> Domain:
    """The disk of ``radius`` R [m] centred at the origin, triangles of size ``h`` [m], the rim
    (tag DISK_TAGS["rim"] = 1) carrying ``wall`` (a closures.walls wall: thermal, adiabatic or
    Johnson-Jackson). h must be in (0, R]; the mesh has about 7.5 (R/h)^2 triangles (pi/(sqrt(3)/4) = 7.3
    for equilateral ones; 9 at h = R/4).
    """
    radius = _positive("radius", radius, "m")
    h = _positive("h", h, "m")
    _check_size(h, radius, 7.5 * (radius / h) ** 2, "the radius")
    _check_wall("wall", wall)
    comm = _comm(comm)
    _import_dolfinx()
    with _gmsh_model(comm, "disk") as gmsh:
        if gmsh is not None:
            occ = gmsh.model.occ
            surface = occ.addDisk(0.0, 0.0, 0.0, radius, radius)
            occ.synchronize()
            rim = [tag for dim, tag in gmsh.model.getBoundary([(2, surface)], oriented=False)]
            gmsh.model.addPhysicalGroup(2, [surface], tag=1, name="cell")
            gmsh.model.addPhysicalGroup(1, rim, tag=DISK_TAGS["rim"], name="rim")
            _mesh_size(gmsh, h)
            gmsh.model.mesh.generate(2)
        return _to_domain(gmsh, comm, 2, {DISK_TAGS["rim"]: wall}, DISK_TAGS)


def cylinder_domain(radius, height, h, walls, comm=None) -> Domain:
    """The cylinder x^2 + y^2 <= R^2, 0 <= z <= ``height`` H [m] (``radius`` R [m]) in tetrahedra
    of size ``h`` [m]; ``walls``: one wall for the whole boundary, or a dict with the walls of
    "side" (tag 1), "bottom" (z = 0, tag 2) and "top" (z = H, tag 3). h must be in
    (0, min(R, H)]; the mesh has about 5-7 pi R^2 H / h^3 tetrahedra (measured for h in
    [R/8, R/3]).
    """
    radius = _positive("radius", radius, "m")
    height = _positive("height", height, "m")
    h = _positive("h", h, "m")
    _check_size(h, min(radius, height), 6.0 * math.pi * radius ** 2 * height / h ** 3, "min(radius, height)")
    if isinstance(walls, dict):
        if set(walls) != set(CYLINDER_TAGS):
            raise ParameterError("walls", "walls must be one wall or a dict with the walls of "
                                 f"{', '.join(CYLINDER_TAGS)}, got keys {sorted(walls)}")
        by_name = dict(walls)
    else:
        by_name = {name: walls for name in CYLINDER_TAGS}
    for name, wall in by_name.items():
        _check_wall(f"walls[{name!r}]", wall)
    comm = _comm(comm)
    _import_dolfinx()
    with _gmsh_model(comm, "cylinder") as gmsh:
        if gmsh is not None:
            occ = gmsh.model.occ
            volume = occ.addCylinder(0.0, 0.0, 0.0, 0.0, 0.0, height, radius)
            occ.synchronize()
            faces = {"side": [], "bottom": [], "top": []}
            for _, tag in gmsh.model.getBoundary([(3, volume)], oriented=False):
                z = gmsh.model.occ.getCenterOfMass(2, tag)[2]
                key = ("bottom" if abs(z) < 1e-9 * height else "top" if abs(z - height) < 1e-9 * height
                       else "side")
                faces[key].append(tag)
            gmsh.model.addPhysicalGroup(3, [volume], tag=1, name="cell")
            for name, tag in CYLINDER_TAGS.items():
                gmsh.model.addPhysicalGroup(2, faces[name], tag=tag, name=name)
            _mesh_size(gmsh, h)
            gmsh.model.mesh.generate(3)
        return _to_domain(gmsh, comm, 3, {CYLINDER_TAGS[n]: w for n, w in by_name.items()}, CYLINDER_TAGS)


def _check_wall(name, wall):
    from closures.walls.base import Wall

    if not isinstance(wall, Wall):
        raise ParameterError(name, f"{name} must be a closures.walls wall (thermal, adiabatic or Johnson-Jackson), "
                             f"got {wall!r}")
    if wall.periodic:
        raise ParameterError(name, f"{name}: a curved boundary cannot be periodic; use a thermal, adiabatic or "
                             "Johnson-Jackson wall")
