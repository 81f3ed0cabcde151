"""gmsh meshes of the FEniCSx backend (continuum.backends.fenicsx.meshes): measure, tags, errors, MPI.

Skipped without DOLFINx/gmsh. Meshes are small (a few hundred to a few thousand cells).
"""

import math
from pathlib import Path

import numpy as np
import pytest

from closures.walls import AdiabaticWall, JohnsonJacksonWall, PeriodicBoundary, ThermalWall
from continuum.backends import fenicsx as fx
from continuum.errors import ParameterError

from fenicsx_helpers import serial_and_two_ranks

needs_dolfinx = pytest.mark.skipif(not fx.available(), reason="DOLFINx is not installed (pip install "
                                   "\".[fenicsx]\", Python >= 3.12)")
pytestmark = needs_dolfinx

R, H = 0.05, 0.03
JJ = JohnsonJacksonWall(0.9)


def _measures(domain, tags):
    """(cells, |Omega|, {tag: |boundary with tag|}) over every rank."""
    import ufl
    from dolfinx import fem

    mesh = domain.mesh
    ds = ufl.Measure("ds", domain=mesh, subdomain_data=domain.facet_tags)
    one = fem.Constant(mesh, 1.0)
    red = lambda form: mesh.comm.allreduce(fem.assemble_scalar(fem.form(form)))  # noqa: E731
    cells = mesh.topology.index_map(mesh.topology.dim).size_global
    return cells, red(one * ufl.dx), {t: red(one * ds(t)) for t in tags}


def _orders(hs, errors):
    return [math.log(errors[i] / errors[i + 1]) / math.log(hs[i] / hs[i + 1]) for i in range(len(hs) - 1)]


def test_disk_area_and_rim_converge_at_second_order():
    """The triangulation is the polygon inscribed in the circle: with n rim facets its area is
    (n/2) R^2 sin(2 pi/n) and its rim n 2R sin(pi/n) exactly, and both converge to pi R^2 and
    2 pi R at order 2 in h."""
    from continuum.backends.fenicsx.meshes import disk_domain

    hs = [R / 4, R / 8, R / 16]
    area_err, rim_err = [], []
    for h in hs:
        dom = disk_domain(R, h, JJ)
        cells, area, rims = _measures(dom, [1])
        n = dom.facet_tags.find(1).size
        assert n == math.ceil(2 * math.pi * R / h) or abs(n - 2 * math.pi * R / h) <= 1
        assert area == pytest.approx(0.5 * n * R ** 2 * math.sin(2 * math.pi / n), rel=1e-12)
        assert rims[1] == pytest.approx(2 * n * R * math.sin(math.pi / n), rel=1e-12)
        assert 6.5 < cells / (R / h) ** 2 < 9.5  # the docstring: about 7.5 (R/h)^2, 9 at R/4
        area_err.append(math.pi * R ** 2 - area)
        rim_err.append(2 * math.pi * R - rims[1])
    assert all(e > 0 for e in area_err + rim_err)  # inscribed: always smaller
    for order in _orders(hs, area_err) + _orders(hs, rim_err):
        assert 1.8 < order < 2.2


def test_cylinder_volume_and_boundary_converge_at_second_order():
    from continuum.backends.fenicsx.meshes import CYLINDER_TAGS, cylinder_domain

    hs = [0.01, 0.0075, 0.005]  # R/3 .. R/6 (R/2 is not yet asymptotic)
    errs = {"volume": [], "side": [], "bottom": [], "top": []}
    for h in hs:
        dom = cylinder_domain(0.03, H, h, AdiabaticWall())  # R = H = 0.03 m
        cells, vol, areas = _measures(dom, CYLINDER_TAGS.values())
        assert 4.5 < cells * h ** 3 / (math.pi * 0.03 ** 2 * H) < 7.5  # the docstring: 5-7
        errs["volume"].append(math.pi * 0.03 ** 2 * H - vol)
        errs["side"].append(2 * math.pi * 0.03 * H - areas[1])
        errs["bottom"].append(math.pi * 0.03 ** 2 - areas[2])
        errs["top"].append(math.pi * 0.03 ** 2 - areas[3])
    for name, e in errs.items():
        assert all(v > 0 for v in e), name
        for order in _orders(hs, e):
            assert 1.7 < order < 2.3, (name, e)


def _check_tags_cover_boundary_once(dom, tags):
    from dolfinx import mesh as dmesh

    m = dom.mesh
    fdim = m.topology.dim - 1
    m.topology.create_connectivity(fdim, m.topology.dim)
    exterior = np.sort(dmesh.exterior_facet_indices(m.topology))
    tagged = dom.facet_tags.indices
    assert np.unique(tagged).size == tagged.size  # no facet twice
    np.testing.assert_array_equal(np.sort(tagged), exterior)  # every boundary facet, nothing inside
    assert set(np.unique(dom.facet_tags.values)) == set(tags)
    assert set(dom.walls) == set(tags)


def test_tags_cover_the_boundary_exactly_once():
    from continuum.backends.fenicsx.meshes import CYLINDER_TAGS, cylinder_domain, disk_domain

    _check_tags_cover_boundary_once(disk_domain(R, R / 6, JJ), [1])
    walls = {"side": JJ, "bottom": ThermalWall(1e-3), "top": AdiabaticWall()}
    dom = cylinder_domain(0.02, H, 0.01, walls)
    _check_tags_cover_boundary_once(dom, CYLINDER_TAGS.values())
    assert dom.walls == {1: JJ, 2: walls["bottom"], 3: walls["top"]}
    assert dom.names == CYLINDER_TAGS
    # the facets of tag 2 lie on z = 0, those of tag 3 on z = H, those of tag 1 on the side
    from dolfinx import mesh as dmesh

    m = dom.mesh
    for tag, test in ((2, lambda x: np.abs(x[2])), (3, lambda x: np.abs(x[2] - H)),
                      (1, lambda x: np.abs(np.hypot(x[0], x[1]) - 0.02))):
        verts = dmesh.entities_to_geometry(m, 2, dom.facet_tags.find(tag)).ravel()
        assert np.max(test(m.geometry.x[verts].T)) < 1e-12


def test_gmsh_state_is_left_as_found():
    """Twice in one process works; gmsh is finalised again, or, if the caller had it initialised,
    left initialised with the caller's model current."""
    import gmsh

    from continuum.backends.fenicsx.meshes import disk_domain

    a = disk_domain(R, R / 5, JJ)
    assert not gmsh.isInitialized()
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("mine")
        b = disk_domain(R, R / 5, JJ)
        assert gmsh.isInitialized() and gmsh.model.getCurrent() == "mine"
    finally:
        gmsh.finalize()
    assert a.mesh.topology.index_map(2).size_global == b.mesh.topology.index_map(2).size_global


def test_meshing_prints_nothing(capfd):
    from continuum.backends.fenicsx.meshes import disk_domain

    disk_domain(R, R / 5, JJ)
    out, err = capfd.readouterr()
    assert out == "" and err == ""


@pytest.mark.parametrize("call, param", [
    (lambda m: m.disk_domain(0.0, 0.01, JJ), "radius"),
    (lambda m: m.disk_domain(-1.0, 0.01, JJ), "radius"),
    (lambda m: m.disk_domain(float("nan"), 0.01, JJ), "radius"),
    (lambda m: m.disk_domain(0.05, 0.0, JJ), "h"),
    (lambda m: m.disk_domain(0.05, 0.06, JJ), "h"),  # h > R
    (lambda m: m.disk_domain(0.05, 1e-6, JJ), "h"),  # too many cells
    (lambda m: m.disk_domain(0.05, 0.01, "jj"), "wall"),
    (lambda m: m.disk_domain(0.05, 0.01, PeriodicBoundary()), "wall"),
    (lambda m: m.cylinder_domain(0.05, 0.0, 0.01, JJ), "height"),
    (lambda m: m.cylinder_domain(0.05, 0.005, 0.01, JJ), "h"),  # h > H
    (lambda m: m.cylinder_domain(0.05, 0.05, 0.01, {"side": JJ}), "walls"),
])
def test_bad_input_names_the_parameter(call, param):
    from continuum.backends.fenicsx import meshes as m

    with pytest.raises(ParameterError) as err:
        call(m)
    assert err.value.parameter.startswith(param)
    assert param in str(err.value) and "\n" not in str(err.value)


_MPI_CODE = """
import json, sys
sys.path.insert(0, {tests!r})
from test_fenicsx_meshes import _measures, _check_tags_cover_boundary_once
from closures.walls import AdiabaticWall, JohnsonJacksonWall
from continuum.backends.fenicsx.meshes import disk_domain, cylinder_domain
from mpi4py import MPI
d = disk_domain(0.05, 0.05 / 8, JohnsonJacksonWall(0.9))
c = cylinder_domain(0.02, 0.03, 0.01, AdiabaticWall())
out = {{}}
for name, dom, tags in (("disk", d, [1]), ("cylinder", c, [1, 2, 3])):
    cells, vol, bnd = _measures(dom, tags)
    out[name] = [cells, vol, *bnd.values()]
if MPI.COMM_WORLD.rank == 0:
    print("MESH " + json.dumps(out))
"""


def test_two_ranks_build_the_same_mesh():
    """mpirun -n 2: rank 0 builds the gmsh model, DOLFINx distributes it; the total cells and the
    measures equal the serial ones."""
    runs = serial_and_two_ranks(_MPI_CODE.format(tests=str(Path(__file__).parent)), "MESH ")
    for name in ("disk", "cylinder"):
        assert runs[1][name][0] == runs[0][name][0]
        np.testing.assert_allclose(runs[1][name][1:], runs[0][name][1:], rtol=1e-12)
