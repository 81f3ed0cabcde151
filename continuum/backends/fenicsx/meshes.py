"""Unstructured meshes from gmsh for the FEniCSx backend: the round monolayer cell and a cylinder.

Each function builds a gmsh (PyPI ``gmsh``) model on rank 0 of ``comm``, meshes it with linear
simplices of target size ``h`` [m] (gmsh's MeshSizeMin = MeshSizeMax = h, one thread, no output
on the terminal), turns it into a DOLFINx mesh through ``dolfinx.io.gmsh.model_to_mesh`` (0.11:
``model_to_mesh(model, comm, rank, gdim)``, which distributes the cells over the ranks) and
returns a :class:`continuum.backends.fenicsx.Domain` whose facet tags are the gmsh physical groups of the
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

from continuum.errors import ParameterError
from continuum.backends.fenicsx.domain import Domain
from continuum.backends.fenicsx.runtime import import_dolfinx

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
    dolfinx = import_dolfinx()
    from dolfinx.io import gmsh as io_gmsh

    # one layer of ghost cells across facets on every rank (as DOLFINx's box meshes): the
    # hydrodynamic level's finite volumes need every owned cell's face neighbours
    partitioner = (dolfinx.mesh.create_cell_partitioner(dolfinx.mesh.GhostMode.shared_facet, 2)
                   if comm.size > 1 else None)
    data = io_gmsh.model_to_mesh(gmsh.model if gmsh is not None else None, comm, 0, gdim=gdim,
                                 partitioner=partitioner)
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
    radius, h = _positive("radius", radius, "m"), _positive("h", h, "m")
    DiskMesh(radius, h)  # checks them against each other
    _check_wall("wall", wall)
    comm = _comm(comm)
    import_dolfinx()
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
    spec = CylinderMesh(radius, height, h)  # checks radius, height and h
    radius, height, h = spec.radius, spec.height, spec.h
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
    import_dolfinx()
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


# -- mesh declarations of a scene (continuum.scene.Scene(mesh=...)) -------------------------------
class MeshSpec:
    """A body a scene runs on with the FEniCSx backend: its named boundaries, bounding box,
    sample points (for the level choice and mean values, without building the mesh) and the
    gmsh mesh itself (:meth:`domain`). Subclasses: :class:`DiskMesh`, :class:`CylinderMesh`."""

    dim = 0
    boundaries: tuple = ()

    def bounding_box(self):
        """(lo, hi) per axis [m]."""
        raise NotImplementedError

    def inside(self, *x):
        """True where the points (one coordinate array per axis) are inside the body."""
        raise NotImplementedError

    def sample_points(self, per_axis=24):
        """Coordinates (one 1D array per axis) of the points of a regular ``per_axis``^dim grid
        over the bounding box that lie inside the body: equal weights, so their mean of a field is
        its volume (area) mean to O(1/per_axis)."""
        import numpy as np

        axes = [lo + (np.arange(per_axis) + 0.5) * (hi - lo) / per_axis for lo, hi in self.bounding_box()]
        grid = np.meshgrid(*axes, indexing="ij")
        keep = self.inside(*grid)
        return tuple(g[keep] for g in grid)

    def walls_by_tag(self, walls, tags):
        """{tag: wall} of ``walls`` (one wall, or {boundary name: wall} naming every boundary)."""
        if isinstance(walls, dict):
            if set(walls) != set(self.boundaries):
                raise ParameterError("walls", f"walls must be one wall or a dict with the walls of "
                                     f"{', '.join(self.boundaries)}, got keys {sorted(walls)}")
            return {tags[name]: w for name, w in walls.items()}
        return {tags[name]: walls for name in self.boundaries}


class DiskMesh(MeshSpec):
    """The disk of ``radius`` [m] centred at the origin, triangles of size ``h`` [m]; boundary "rim"."""

    dim = 2
    boundaries = tuple(DISK_TAGS)

    def __init__(self, radius, h):
        self.radius = _positive("radius", radius, "m")
        self.h = _positive("h", h, "m")
        _check_size(self.h, self.radius, self.estimated_cells(), "the radius")

    def estimated_cells(self):
        return 7.5 * (self.radius / self.h) ** 2

    def bounding_box(self):
        return [(-self.radius, self.radius)] * 2

    def inside(self, x, y):
        return x * x + y * y <= self.radius ** 2

    def domain(self, walls, comm=None):
        """The :class:`continuum.backends.fenicsx.Domain` (disk_domain) with ``walls`` ({"rim": wall} or a wall)."""
        by_tag = self.walls_by_tag(walls, DISK_TAGS)
        return disk_domain(self.radius, self.h, by_tag[DISK_TAGS["rim"]], comm)

    def describe(self):
        return f"disk R = {self.radius:g} m, triangles h = {self.h:g} m (about {self.estimated_cells():.0f})"

    def __repr__(self):
        return f"DiskMesh(radius={self.radius!r}, h={self.h!r})"


class CylinderMesh(MeshSpec):
    """The cylinder x^2 + y^2 <= R^2, 0 <= z <= ``height`` (``radius`` R [m]), tetrahedra of size
    ``h`` [m]; boundaries "side", "bottom" (z = 0) and "top" (z = height)."""

    dim = 3
    boundaries = tuple(CYLINDER_TAGS)

    def __init__(self, radius, height, h):
        self.radius = _positive("radius", radius, "m")
        self.height = _positive("height", height, "m")
        self.h = _positive("h", h, "m")
        _check_size(self.h, min(self.radius, self.height), self.estimated_cells(), "min(radius, height)")

    def estimated_cells(self):
        return 6.0 * math.pi * self.radius ** 2 * self.height / self.h ** 3

    def bounding_box(self):
        return [(-self.radius, self.radius)] * 2 + [(0.0, self.height)]

    def inside(self, x, y, z):
        return (x * x + y * y <= self.radius ** 2) & (z >= 0) & (z <= self.height)

    def domain(self, walls, comm=None):
        """The :class:`continuum.backends.fenicsx.Domain` (cylinder_domain) with ``walls`` (a wall or a dict by boundary)."""
        by_tag = self.walls_by_tag(walls, CYLINDER_TAGS)
        return cylinder_domain(self.radius, self.height, self.h,
                               {name: by_tag[tag] for name, tag in CYLINDER_TAGS.items()}, comm)

    def describe(self):
        return (f"cylinder R = {self.radius:g} m, H = {self.height:g} m, tetrahedra h = {self.h:g} m "
                f"(about {self.estimated_cells():.0f})")

    def __repr__(self):
        return f"CylinderMesh(radius={self.radius!r}, height={self.height!r}, h={self.h!r})"
