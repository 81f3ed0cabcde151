"""The domain of the FEniCSx backend: a DOLFINx mesh with its walls, and what a wall asks of the weak form.

:class:`Domain` is a mesh whose boundary facets are tagged, with the wall of each tag;
:func:`box_domain` builds one on an interval, rectangle or box (the gmsh disk and cylinder are in
continuum.backends.fenicsx.meshes). Walls state their own condition (closures.walls):
:func:`wall_condition` reads each wall's ``py_pde_condition`` (the same statement the py-pde solver
gets) as the weak term continuum.backends.fenicsx.conduction adds, with the outward normal n:
    {"value": theta_w}                     Dirichlet Theta = theta_w (thermal wall)
    {"derivative": g}                      dTheta/dn = g: -int kappa g v ds (adiabatic: g = 0, natural)
    {"type": "mixed", "value": C, "const": k}
                                           dTheta/dn = k - C Theta: -int kappa (k - C Theta) v ds
                                           (Johnson-Jackson: C = c_w rho phi g0 / kappa_hat, k = 0,
                                           i.e. +int c_w rho phi g0 Theta^{3/2} v ds)
Periodic walls would need dolfinx_mpc's multi-point constraints and are refused here. Importing
this module does not import DOLFINx.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from continuum.backends.fenicsx.runtime import import_dolfinx


@dataclass
class Domain:
    """A DOLFINx mesh, its boundary facets tagged (``facet_tags``) and the wall of each tag."""

    mesh: object
    facet_tags: object
    walls: dict


def box_domain(box, cells, walls, cell_type="triangle", comm=None) -> Domain:
    """A DOLFINx interval/rectangle/box mesh of ``box`` ((lo, hi) per axis [m]) with ``cells``
    cells per axis ("triangle"/"quadrilateral" in 2D, "tetrahedron"/"hexahedron" in 3D), and
    ``walls`` per axis a wall or a (lower, upper) pair (continuum.equations.boundaries.normalise). The
    facets of axis ``ax``'s lower side get tag 1 + 2 ax, the upper side 2 + 2 ax."""
    dolfinx = import_dolfinx()
    from mpi4py import MPI

    from continuum.equations import boundaries

    comm = MPI.COMM_WORLD if comm is None else comm
    n = len(box)
    walls = boundaries.normalise(walls, n)
    if any(lo.periodic for lo, _ in walls):
        raise NotImplementedError("periodic boundaries need dolfinx_mpc (multi-point constraints), which is not on "
                                  "PyPI (the package installs from PyPI alone); the FEniCSx backend supports thermal, "
                                  "adiabatic and Johnson-Jackson walls, the py-pde backend periodic axes")
    m = dolfinx.mesh
    if n == 1:
        mesh = m.create_interval(comm, int(cells[0]), [float(box[0][0]), float(box[0][1])])
    elif n == 2:
        ct = {"triangle": m.CellType.triangle, "quadrilateral": m.CellType.quadrilateral}[cell_type]
        mesh = m.create_rectangle(comm, [[float(b[0]) for b in box], [float(b[1]) for b in box]],
                                  [int(c) for c in cells], cell_type=ct)
    else:
        ct = {"triangle": m.CellType.tetrahedron, "tetrahedron": m.CellType.tetrahedron,
              "quadrilateral": m.CellType.hexahedron, "hexahedron": m.CellType.hexahedron}[cell_type]
        mesh = m.create_box(comm, [[float(b[0]) for b in box], [float(b[1]) for b in box]],
                            [int(c) for c in cells], cell_type=ct)
    fdim = mesh.topology.dim - 1
    mesh.topology.create_connectivity(fdim, mesh.topology.dim)
    indices, values, by_tag = [], [], {}
    for ax, (lo_w, hi_w) in enumerate(walls):
        length = float(box[ax][1]) - float(box[ax][0])
        for side, (wall, x0) in enumerate(((lo_w, box[ax][0]), (hi_w, box[ax][1]))):
            tag = 1 + 2 * ax + side
            facets = m.locate_entities_boundary(
                mesh, fdim, lambda x, ax=ax, x0=x0, length=length: np.isclose(x[ax], float(x0), rtol=0,
                                                                              atol=1e-10 * length))
            indices.append(facets)
            values.append(np.full(facets.size, tag, dtype=np.int32))
            by_tag[tag] = wall
    idx = np.concatenate(indices)
    val = np.concatenate(values)
    # a facet belongs to one side (corners in 2D/3D are vertices/edges, not facets)
    order = np.argsort(idx, kind="stable")
    idx, val = idx[order], val[order]
    keep = np.concatenate(([True], np.diff(idx) > 0)) if idx.size else np.zeros(0, bool)
    tags = m.meshtags(mesh, fdim, idx[keep].astype(np.int32), val[keep])
    return Domain(mesh, tags, by_tag)


def wall_condition(cond, wall):
    """("dirichlet", (value,)) or ("flux", (g, c)) with dTheta/dn = g - c Theta, from a wall's
    py-pde condition (continuum.equations.conduction.py_pde_conditions: the walls' own statement)."""
    if cond == "periodic":
        raise NotImplementedError("periodic walls need dolfinx_mpc, which is not on PyPI (the package installs from "
                                  "PyPI alone): use the py-pde backend")
    if not isinstance(cond, dict):
        raise TypeError(f"{wall!r}: unsupported boundary condition {cond!r}")
    kind = cond.get("type")
    if kind is None and set(cond) == {"value"}:
        value = np.asarray(cond["value"], float)
        if value.ndim and not np.allclose(value, value.flat[0]):
            raise NotImplementedError(f"{wall!r}: a Dirichlet value varying along the wall")
        return "dirichlet", (float(value.flat[0]),)
    if kind is None and set(cond) == {"derivative"}:
        return "flux", (cond["derivative"], 0.0)
    if kind == "mixed" and set(cond) <= {"type", "value", "const"}:
        return "flux", (cond.get("const", 0.0), cond["value"])
    raise TypeError(f"{wall!r}: unsupported boundary condition {cond!r}")

