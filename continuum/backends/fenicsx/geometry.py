"""The finite-volume geometry of a DOLFINx simplex mesh: cells, faces and walls as flat arrays.

:func:`fv_geometry` reads a :class:`continuum.backends.fenicsx.domain.Domain` (an interval,
triangle or tetrahedron mesh, affine, with its boundary facets tagged) into the arrays of
continuum.discretisation.mesh_kernels: per local cell (the rank's owned cells, then its ghost
cells) the centroid and volume [m, m^2 or m^3 per the mesh's dimension], per face the cells it joins,
its unit normal, area and centroid, per wall face its cell, outward normal, area, centroid and the
distance of the cell centroid from it, the inverse least-squares matrix of each owned cell and the
rate sums of the step. Faces are those of an owned cell: a face between two ghosts, or a wall face
of a ghost, is another rank's. A parallel mesh must carry one layer of ghost cells across facets
(DOLFINx's GhostMode.shared_facet) so that every owned cell's neighbours are local.
Importing this module does not import DOLFINx.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from continuum.backends.fenicsx.runtime import import_dolfinx

#: the simplex cells the finite volumes take (vertices per cell), by topological dimension
SIMPLEX_VERTICES = {1: 2, 2: 3, 3: 4}


@dataclass
class FVGeometry:
    """Flat geometry arrays of a mesh (module docstring); ``wall_faces[tag]``: the indices into the
    wall-face arrays of the faces of wall ``tag``."""

    nd: int
    n_owned: int
    xc: np.ndarray
    vol: np.ndarray
    fa: np.ndarray
    fb: np.ndarray
    fn: np.ndarray
    farea: np.ndarray
    fx: np.ndarray
    ba: np.ndarray
    bn: np.ndarray
    barea: np.ndarray
    bx: np.ndarray
    bdist: np.ndarray
    btag: np.ndarray
    minv: np.ndarray
    s_area: np.ndarray
    s_normal: np.ndarray
    s_diff: np.ndarray
    wall_faces: dict = field(default_factory=dict)
    cell_vertices: np.ndarray | None = None

    @property
    def n_local(self) -> int:
        return int(self.vol.size)


def _facet_normals(pts, nd):
    """(unnormalised normals, areas) of facets with vertex coordinates pts (n, nd, nd)."""
    n = pts.shape[0]
    if nd == 1:
        return np.ones((n, 1)), np.ones(n)
    if nd == 2:
        t = pts[:, 1] - pts[:, 0]
        normal = np.stack([t[:, 1], -t[:, 0]], axis=1)
        return normal, np.linalg.norm(t, axis=1)
    normal = 0.5 * np.cross(pts[:, 1] - pts[:, 0], pts[:, 2] - pts[:, 0])
    return normal, np.linalg.norm(normal, axis=1)


def _volumes(pts, nd):
    """Simplex volumes [m^nd] of cells with vertex coordinates pts (n, nd + 1, nd)."""
    edges = pts[:, 1:] - pts[:, :1]
    return np.abs(np.linalg.det(edges)) / {1: 1.0, 2: 2.0, 3: 6.0}[nd]


def fv_geometry(domain) -> FVGeometry:
    """The :class:`FVGeometry` of a Domain's mesh (simplices of its topological dimension; ValueError
    for other cells or a boundary facet without a wall tag)."""
    dolfinx = import_dolfinx()
    mesh = domain.mesh
    top = mesh.topology
    nd = top.dim
    fdim = nd - 1
    name = mesh.basix_cell().name if hasattr(mesh.basix_cell(), "name") else str(mesh.basix_cell())
    if nd not in SIMPLEX_VERTICES or name not in ("interval", "triangle", "tetrahedron"):
        raise ValueError(f"the hydrodynamic level on a mesh needs intervals, triangles or tetrahedra, got {name} "
                         "cells (give cell_type='triangle')")
    top.create_connectivity(fdim, nd)
    top.create_connectivity(nd, fdim)
    cmap = top.index_map(nd)
    n_owned = int(cmap.size_local)
    nc = n_owned + int(cmap.num_ghosts)
    fmap = top.index_map(fdim)
    nf = int(fmap.size_local + fmap.num_ghosts)
    x = np.asarray(mesh.geometry.x, float)[:, :nd]
    cgeo = dolfinx.mesh.entities_to_geometry(mesh, nd, np.arange(nc, dtype=np.int32))
    if cgeo.shape[1] != SIMPLEX_VERTICES[nd]:
        raise ValueError("the hydrodynamic level on a mesh needs affine (first-order) simplices")
    cpts = x[cgeo]
    xc = cpts.mean(axis=1)
    vol = _volumes(cpts, nd)
    fpts = x[dolfinx.mesh.entities_to_geometry(mesh, fdim, np.arange(nf, dtype=np.int32))]
    fxs = fpts.mean(axis=1)
    normal, area = _facet_normals(fpts, nd)
    unit = normal / np.linalg.norm(normal, axis=1)[:, None]
    f2c = top.connectivity(fdim, nd)
    offsets = np.asarray(f2c.offsets)
    links = np.asarray(f2c.array)
    count = np.diff(offsets)
    first = links[offsets[:-1]]
    second = np.where(count > 1, links[np.minimum(offsets[:-1] + 1, links.size - 1)], -1)
    interior = (count == 2) & ((first < n_owned) | (second < n_owned))
    wall = (count == 1) & (first < n_owned)
    fa, fb = first[interior].astype(np.int64), second[interior].astype(np.int64)
    fn = unit[interior].copy()
    flip = np.einsum("ij,ij->i", fn, xc[fb] - xc[fa]) < 0
    fn[flip] *= -1.0
    tags = np.full(nf, -1, dtype=np.int64)
    tags[np.asarray(domain.facet_tags.indices)] = np.asarray(domain.facet_tags.values)
    ba = first[wall].astype(np.int64)
    bn = unit[wall].copy()
    bx = fxs[wall]
    out = np.einsum("ij,ij->i", bn, bx - xc[ba]) < 0
    bn[out] *= -1.0
    bdist = np.einsum("ij,ij->i", bn, bx - xc[ba])
    btag = tags[wall]
    if np.any(btag < 0):
        raise ValueError("a boundary facet of the mesh has no wall tag (every wall facet must be tagged)")
    unknown = set(np.unique(btag).tolist()) - set(domain.walls)
    if unknown:
        raise ValueError(f"boundary facets with tags {sorted(unknown)} have no wall (walls: {sorted(domain.walls)})")
    geo = FVGeometry(nd=nd, n_owned=n_owned, xc=np.ascontiguousarray(xc), vol=vol, fa=fa, fb=fb,
                     fn=np.ascontiguousarray(fn), farea=area[interior].copy(), fx=np.ascontiguousarray(fxs[interior]),
                     ba=ba, bn=np.ascontiguousarray(bn), barea=area[wall].copy(), bx=np.ascontiguousarray(bx),
                     bdist=bdist, btag=btag, minv=None, s_area=None, s_normal=None, s_diff=None,
                     cell_vertices=cgeo)
    geo.wall_faces = {int(t): np.flatnonzero(btag == t).astype(np.int64) for t in domain.walls}
    _least_squares(geo)
    _rate_sums(geo)
    return geo


def _least_squares(geo):
    """minv[q] = (sum_nb w d d^T)^-1 of owned cell q (w = 1/|d|^2: face neighbours and the walls'
    mirror images at d = 2 bdist n)."""
    nd, nc = geo.nd, geo.n_local
    m = np.zeros((nc, nd, nd))
    d = geo.xc[geo.fb] - geo.xc[geo.fa]
    outer = np.einsum("fi,fj->fij", d, d) / np.einsum("fi,fi->f", d, d)[:, None, None]
    np.add.at(m, geo.fa, outer)
    np.add.at(m, geo.fb, outer)
    np.add.at(m, geo.ba, np.einsum("fi,fj->fij", geo.bn, geo.bn))
    own = geo.n_owned
    minv = np.zeros_like(m)
    minv[:own] = np.linalg.inv(m[:own])
    geo.minv = np.ascontiguousarray(minv)


def _rate_sums(geo):
    """s_area = sum_f A/V, s_normal[:, j] = sum_f |n_j| A/V, s_diff = sum_f A/(|d| V) per cell."""
    nc = geo.n_local
    s_a, s_d = np.zeros(nc), np.zeros(nc)
    s_n = np.zeros((nc, geo.nd))
    dist = np.linalg.norm(geo.xc[geo.fb] - geo.xc[geo.fa], axis=1)
    for cells, area, normal, length in ((geo.fa, geo.farea, geo.fn, dist), (geo.fb, geo.farea, geo.fn, dist),
                                        (geo.ba, geo.barea, geo.bn, 2.0 * geo.bdist)):
        np.add.at(s_a, cells, area)
        np.add.at(s_d, cells, area / length)
        np.add.at(s_n, cells, np.abs(normal) * area[:, None])
    geo.s_area = s_a / geo.vol
    geo.s_diff = s_d / geo.vol
    geo.s_normal = np.ascontiguousarray(s_n / geo.vol[:, None])
