"""Garzo, Santos & Montanero's (2007) modified Sonine approximation of the Garzo-Dufty transport.

closures.garzo_dufty (``sonine="modified"``) and the "-msa" names of the family files. What is
checked, and against what:

* The two modified collision frequencies, derived independently of the package: nu_eta and
  nu_kappa are the projected linearised collision integrals
      nu = int psi . L[f_W psi] dV / int psi . psi f_W dV,   L X = -(J[f0, X] + J[X, f0]),
  evaluated by deterministic quadrature from the collision rule v1' = v1 - (1+e)/2 (s.g) s (the
  nodes of tests/test_conductivity_literature.py) with f0 = f_M (1 + a2 S2) and the trial weight
  f_W = f_M (the first Sonine approximation) or f_W = f0 (the modified one); psi the traceless
  V V (viscosity) or V (m V^2/(2T) - (D+2)(1 + a2_W) T/2) (heat flux), orthogonal to V under
  f_W as the Chapman-Enskog solubility condition requires (a2_W = 0 for the Maxwellian weight).
  d ln nu/d a2 at a2 = 0 (a central difference) is the c*-coefficient of the closed forms. The
  same code recovers the first-Sonine c* terms of Garzo & Dufty (1 - c*/64 and
  (4 + 5D - 3 (4-D) e) c*/1024) in D = 2 and 3 (the D = 2 ones had not been checked before).
* e = 1: the modified approximation equals the first Sonine one (c* = 0), hence Enskog
  (asserted in tests/test_garzo_dufty.py), and they separate at O(1 - e) near it.
* phi -> 0: the dilute closed forms eta* = 1/(nu_eta* - zeta*/2),
  kappa* = ((D-1)/D)(1 + c*)/(nu_kappa* - 2 zeta*), mu* = 2 zeta* (kappa* + (D-1) c*/(2 D zeta*))
  /(2 nu_kappa* - 3 zeta*) with the modified nu's written out here.
* the constructors' refusals where a modified-Sonine coefficient is <= 0 below packing, and
  the selection of the whole set by theory="garzo-dufty-msa".
The paper's own text could not be read here (only its abstract), so no published number is
asserted; what the DSMC says is in docs/transport_families.md (last section).
"""

import math

import numpy as np
import pytest

from closures import ClassicalKT, ConstantRestitution, Particles
from closures.conductivity import REGISTRY as CONDUCTIVITY
from closures.garzo_dufty import numbers
from closures.transport import transport_for_model
from closures.viscosity import SHEAR_REGISTRY
from test_conductivity_literature import _quadrature_nodes
from test_garzo_dufty import bdks, dilute_values

SPHERES = Particles(3, 0.003, 7800.0)
DISKS = Particles.monolayer_spheres(0.003, 7800.0)
NAMES = {3: ("garzo-dufty", "garzo-dufty-msa"), 2: ("garzo-dufty-disks", "garzo-dufty-msa-disks")}
PARTICLES = {3: SPHERES, 2: DISKS}
H = 1e-4  # step of the central difference in a2 (its O(H^2) error: 4e-5 at 1e-3)


def _dot(a, b):
    return np.sum(a * b, axis=1)


def _s2(v, dim):
    """S2(c^2), c = V/v0, v0^2 = 2T/m = 2 (units m = T = 1): f_HCS = f_M (1 + a2 S2)."""
    c2 = 0.5 * _dot(v, v)
    return 0.5 * c2 * c2 - 0.5 * (dim + 2) * c2 + dim * (dim + 2) / 8.0


def _one_particle_nodes(dim, n=10):
    x, w = np.polynomial.hermite.hermgauss(n)
    grid = np.meshgrid(*([x * math.sqrt(2.0)] * dim), indexing="ij")
    v = np.stack([g.ravel() for g in grid], axis=1)
    wv = np.prod(np.meshgrid(*([w / math.sqrt(math.pi)] * dim), indexing="ij"), axis=0).ravel()
    return v, wv


def _nu(kind, dim, e, a2, modified, nodes, one):
    """The projected collision frequency (module docstring) at cumulant ``a2``, up to a constant."""
    G, g, s, sg, w = nodes
    v1, v2 = G + 0.5 * g, G - 0.5 * g
    v1p = v1 - (0.5 * (1.0 + e) * sg)[:, None] * s
    f1, f2 = 1.0 + a2 * _s2(v1, dim), 1.0 + a2 * _s2(v2, dim)
    w1, w2 = (f1, f2) if modified else (1.0, 1.0)  # the trial weight on the carrier of psi
    a0 = 0.5 * (dim + 2) * (1.0 + (a2 if modified else 0.0))
    if kind == "eta":
        def pp(a, b):
            return _dot(a, b) ** 2 - _dot(a, a) * _dot(b, b) / dim
        self_term = pp(v1, v1p) - pp(v1, v1)      # psi(v1) : Delta psi(v1)
        cross_term = pp(v2, v1p) - pp(v2, v1)     # psi(v2) : Delta psi(v1)
        v, wv = one
        norm = np.sum(wv * (1.0 + (a2 * _s2(v, dim) if modified else 0.0))
                      * (_dot(v, v) ** 2 * (1.0 - 1.0 / dim)))
    else:
        def psi(v):
            return v * (0.5 * _dot(v, v) - a0)[:, None]
        dpsi = psi(v1p) - psi(v1)
        self_term, cross_term = _dot(psi(v1), dpsi), _dot(psi(v2), dpsi)
        v, wv = one
        fw = 1.0 + (a2 * _s2(v, dim) if modified else 0.0)
        assert abs(np.sum(wv * fw * _dot(v, psi(v)))) < 1e-10  # psi orthogonal to V under f_W
        norm = np.sum(wv * fw * _dot(psi(v), psi(v)))
    # -int psi L[f_W psi] = int int [f_W psi(v1) f0(v2) + f0(v1) f_W psi(v2)] . Delta psi(v1)
    num = np.sum(w * (self_term * w1 * f2 + cross_term * f1 * w2))
    return -num / norm


def _c_star_coefficient(kind, dim, e, modified, nodes, one):
    """d ln nu / d c* at c* = 0 (c* = 2 a2) by a central difference."""
    hi = _nu(kind, dim, e, H, modified, nodes, one)
    lo = _nu(kind, dim, e, -H, modified, nodes, one)
    return (math.log(hi) - math.log(lo)) / (2.0 * H) / 2.0


def _closed_coefficient(kind, dim, e, sonine):
    """The same coefficient from closures.garzo_dufty.numbers: (nu(c*)/nu(c* = 0) - 1)/c*."""
    d = float(dim)
    g = numbers(dim, e, sonine)
    if kind == "eta":
        bare, full = 3 / (4 * d) * (1 - e + 2 * d / 3) * (1 + e), g.n_eta
    else:
        bare, full = (1 + e) / d * ((d - 1) / 2 + 3 * (d + 8) * (1 - e) / 16), g.n_kappa
    return (full / bare - 1.0) / g.c_star


@pytest.fixture(scope="module", params=[3, 2])
def quadrature(request):
    dim = request.param
    return dim, _quadrature_nodes(dim, n_herm=6), _one_particle_nodes(dim)


@pytest.mark.parametrize("kind", ["eta", "kappa"])
def test_collision_frequencies_by_quadrature(quadrature, kind):
    """Both approximations' c* terms of nu_eta* and nu_kappa* are the projected collision integrals."""
    dim, nodes, one = quadrature
    for e in (0.9, 0.5):
        for sonine, modified in (("standard", False), ("modified", True)):
            got = _c_star_coefficient(kind, dim, e, modified, nodes, one)
            assert got == pytest.approx(_closed_coefficient(kind, dim, e, sonine), rel=1e-5, abs=1e-7)
    # the two approximations do differ: the HCS weight raises both frequencies
    assert _closed_coefficient(kind, dim, 0.5, "modified") > _closed_coefficient(kind, dim, 0.5, "standard") + 0.2


@pytest.mark.parametrize("dim", [3, 2])
def test_near_elastic_the_approximations_separate_at_first_order(dim):
    """e = 1 (c* = 0) is Enskog in both (tests/test_garzo_dufty.py::test_elastic_limit_is_enskog);
    near it they separate at O(c*) = O(1 - e): a tenth of the gap at a tenth of 1 - e."""
    gd, msa = NAMES[dim]
    p = PARTICLES[dim]

    def gap(e):
        return abs(CONDUCTIVITY.create(msa, p, e).kappa_hat(0.1) / CONDUCTIVITY.create(gd, p, e).kappa_hat(0.1) - 1)
    assert 0.0 < gap(0.99) < 1e-2
    assert 0.09 < gap(0.999) / gap(0.99) < 0.11


def _msa_nu_kappa_a2(d, a):
    """The modified Sonine a2 term of nu_kappa*'s bracket, written out (c* = 2 a2)."""
    return (296 + 217 * d - 3 * (160 + 11 * d) * a) / 256


@pytest.mark.parametrize("dim", [3, 2])
@pytest.mark.parametrize("e", [0.9, 0.6, 0.5])
def test_dilute_limit_closed_forms(dim, e):
    """phi -> 0: eta* = 1/(nu_eta* - zeta*/2) etc. with nu_eta* (1 + 7 a2/16) and the modified nu_kappa*."""
    p = PARTICLES[dim]
    gd, msa = NAMES[dim]
    got = dilute_values(msa, p, e)
    assert got == pytest.approx(bdks(dim, e, 7 / 16, _msa_nu_kappa_a2), rel=1e-7)
    # below e ~ 0.7 (c* > 0) the modified approximation lowers kappa and mu (dilute)
    if e <= 0.6:
        first = dilute_values(gd, p, e)
        assert got[1] < 0.95 * first[1] and got[2] < 0.9 * first[2]


@pytest.mark.parametrize("dim", [3, 2])
def test_refusals_and_positivity(dim):
    """e = 0.3: mu <= 0 below packing in both approximations, refused with the approximation named;
    e = 0.5: accepted, eta, kappa, mu > 0 up to packing."""
    p = PARTICLES[dim]
    gd, msa = NAMES[dim]
    with pytest.raises(ValueError, match=r"mu <= 0 below packing at e = 0.3 \(the modified-Sonine"):
        CONDUCTIVITY.create(msa, p, 0.3)
    with pytest.raises(ValueError, match=r"mu <= 0 below packing at e = 0.3 \(the first-Sonine"):
        CONDUCTIVITY.create(gd, p, 0.3)
    cond, visc = CONDUCTIVITY.create(msa, p, 0.5), SHEAR_REGISTRY.create(msa, p, 0.5)
    phi = np.linspace(1e-6, cond.radial.packing * (1 - 1e-9), 500)
    assert np.all(cond.kappa_hat(phi) > 0) and np.all(cond.mu_hat(phi) > 0)
    assert np.all(visc.shear_viscosity_hat(phi) > 0)
    with pytest.raises(ValueError, match="sonine must be one of standard, modified"):
        numbers(dim, 0.5, "msa")


def test_selection_by_theory_name():
    for dim in (3, 2):
        model = ClassicalKT(PARTICLES[dim], ConstantRestitution(0.8))
        tr = transport_for_model(model, theory="garzo-dufty-msa")
        assert all(c.registry_name == NAMES[dim][1] for c in tr)
        assert tr.has_density_heat
        assert tr.shear_viscosity.sonine == tr.conductivity.sonine == "modified"
        gd = transport_for_model(model, theory="garzo-dufty")
        assert gd.conductivity.sonine == "standard"
        assert tr.pressure.pressure_hat(0.2) == gd.pressure.pressure_hat(0.2)
        assert tr.bulk_viscosity.bulk_viscosity_hat(0.2) == gd.bulk_viscosity.bulk_viscosity_hat(0.2)
        assert tr.shear_viscosity.shear_viscosity_hat(0.2) != gd.shear_viscosity.shear_viscosity_hat(0.2)
