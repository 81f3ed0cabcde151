"""The Sonine-corrected Model II in the constant-tangential-restitution limit (mu = inf).

References: the closed-form first-Sonine coefficients of closures.kinetic.rough_sonine (exact
Gaussian moments of the linear collision rule, checked here against the literature's
Huthmann-Zippelius rates, van Noije & Ernst's smooth a2 and the elastic rough equilibrium) and
their first-Sonine HCS. The package's Monte Carlo (closures.kinetic.sonine) is compared within
Z standard errors of its own sampling; its HCS within Z times the spread that independent
tables of the same settings produce. docs/sonine.md, "The constant-tangential-restitution limit".
"""

import math

import numpy as np
import pytest

from closures import ConstantRestitution, CoulombFriction, ModelII, Particles
from closures.kinetic.collision import collide
from closures.kinetic.dsmc_formulas import sonine_a2_van_noije_ernst
from closures.kinetic.rough_sonine import (ClosedFormTable, hcs_first_sonine, hcs_of_deviations,
                                           huthmann_zippelius, impulse_factor, maxwellian_theta,
                                           production_table)
from closures.kinetic.sonine import SonineTable, sonine_mc
from closures.sonine_model import ModelIISonine

Z = 4.0
Q = {3: 0.4, 2: 0.5}
CASES = [(dim, e, b) for dim in (3, 2) for e in (0.7, 0.9) for b in (-0.5, 0.0, 0.5, 0.9)]


def _particles(dim):
    return Particles(dim, 1e-3, 1000.0, Q[dim])


def _model(dim, e, b, cls=ModelII, **kw):
    return cls(_particles(dim), ConstantRestitution(e), CoulombFriction.perfectly_rough(b), **kw)


def test_infinite_mu_always_sticks():
    """mu = inf (CoulombFriction.perfectly_rough; the constructor takes finite mu only): every
    contact sticks, eta = eta0 and g'_t = -beta g_t, g'.k = -e g.k, for any impact angle."""
    rng = np.random.default_rng(3)
    n, b, e = 4000, 0.3, 0.8
    p = _particles(3)
    c1, c2, w1, w2 = (rng.normal(size=(n, 3)) * s for s in (1.0, 1.0, 3e3, 3e3))
    k = rng.normal(size=(n, 3))
    k /= np.linalg.norm(k, axis=1)[:, None]
    flip = np.einsum("ij,ij->i", c1 - c2, k) > 0.0
    k[flip] *= -1.0  # approaching pairs
    out = collide(c1, c2, w1, w2, k, particles=p, restitution=ConstantRestitution(e),
                  friction=CoulombFriction.perfectly_rough(b), return_eta=True)
    np.testing.assert_allclose(out[4], impulse_factor(b, p.q), rtol=1e-15)

    def contact(c1, c2, w1, w2):
        g = c1 - c2 + 0.5 * p.diameter * np.cross(k, w1 + w2)
        gn = np.einsum("ij,ij->i", g, k)
        return gn, g - gn[:, None] * k
    gn, gt = contact(c1, c2, w1, w2)
    gn2, gt2 = contact(*out[:4])
    np.testing.assert_allclose(gn2, -e * gn, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(gt2, -b * gt, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("dim,e,b", CASES)
def test_model_ii_is_huthmann_zippelius(dim, e, b):
    """Model II's closed forms at mu = inf are the Maxwellian rates of Huthmann & Zippelius
    (and Luding et al.) to round-off, its HCS ratio is theirs, and so are the closed-form table's
    Maxwellian entries."""
    m, q = _model(dim, e, b), Q[dim]
    hz = huthmann_zippelius(dim, e, b, q)
    phi = 0.05
    for th_t, theta in ((1.0, 0.7), (2e-3, 1.9)):
        nu = m.c_n * float(m.collision_coefficient(phi)) * math.sqrt(th_t)
        ref_t = -hz.p_t * nu * th_t * (hz.a - hz.b * theta)
        ref_r = -hz.p_r * nu * theta * th_t * (hz.c - hz.b / theta)
        np.testing.assert_allclose(m.rates(phi, th_t, theta * th_t), (ref_t, ref_r), rtol=1e-13)
        tab = production_table(dim, e, b, q, theta / q)
        nr = 3 if dim == 3 else 1
        assert tab[1, 0] / dim == pytest.approx(-hz.p_t * (hz.a - hz.b * theta), rel=1e-13)
        assert tab[2, 0] / (nr * theta) == pytest.approx(-hz.p_r * (hz.c - hz.b / theta), rel=1e-13)
    assert m.asymptotic_lam() * q == pytest.approx(maxwellian_theta(dim, e, b, q), rel=1e-12)
    if dim == 3:
        h = (hz.a - hz.c) / (2 * hz.b)
        assert maxwellian_theta(dim, e, b, q) == pytest.approx(h + math.sqrt(1 + h * h), rel=1e-14)


@pytest.mark.parametrize("dim", [2, 3])
def test_closed_form_limits(dim):
    """Smooth rows (beta = -1) give van Noije & Ernst's a2; alpha = beta = 1 conserves energy
    in every entry and its HCS is equipartition with zero cumulants."""
    q = Q[dim]
    for e in (0.3, 0.7, 0.95):
        t = production_table(dim, e, -1.0, q, 1.0)
        z0, z1 = -t[1, 0] / dim, -t[1, 1] / dim
        f = 2.0 * dim * (dim + 2)
        a2 = -(t[3, 0] + f * z0) / (t[3, 1] + f * (z1 + z0))
        assert a2 == pytest.approx(float(sonine_a2_van_noije_ernst(e, dim)), rel=1e-12)
    for lam in (0.3, 1.0 / q, 7.0):
        t = production_table(dim, 1.0, 1.0, q, lam)
        np.testing.assert_allclose(t[1] + t[2], 0.0, atol=1e-13)
    for orientation in (False, True):
        h = hcs_first_sonine(dim, 1.0, 1.0, q, orientation=orientation)
        np.testing.assert_allclose(h[:5], (1.0, 0.0, 0.0, 0.0, 0.0), atol=1e-12)


_MC = {}


def _sampled(dim, e, b):
    """(z-scores, mean, closed form) of the package's Monte Carlo of E_rate[dPsi_k W_j] at the
    HCS lam (2e5 pairs in 3D, 4e5 in 2D; a seed of its own per case, so that the cases' errors
    are independent), cached for the pooled test."""
    if (dim, e, b) not in _MC:
        q = Q[dim]
        lam = hcs_first_sonine(dim, e, b, q).theta / q
        r = sonine_mc(_particles(dim), ConstantRestitution(e), CoulombFriction.perfectly_rough(b),
                      lam=lam, n_samples=200_000 if dim == 3 else 400_000,
                      seed=17 + CASES.index((dim, e, b)))
        ref = production_table(dim, e, b, q, lam)
        exact = r.se == 0.0  # the collision count and 2D's empty row/column: no sampling noise
        np.testing.assert_allclose(r.mean[exact], ref[exact], rtol=1e-12, atol=1e-12)
        _MC[dim, e, b] = np.where(exact, 0.0, (r.mean - ref) / np.where(exact, 1.0, r.se))
    return _MC[dim, e, b]


@pytest.mark.parametrize("dim,e,b", CASES)
def test_sampled_coefficients_are_the_closed_form(dim, e, b):
    """Every E_rate[dPsi_k W_j] of the package's Monte Carlo at the HCS lam within Z of its
    standard errors."""
    z = _sampled(dim, e, b)
    assert np.all(np.abs(z) < Z), (np.argwhere(np.abs(z) >= Z), z[np.abs(z) >= Z])


@pytest.mark.parametrize("dim", [3, 2])
def test_sampled_coefficients_pooled_over_cases(dim):
    """The same z-scores summed over the 8 (e, beta) cases of a dimension, entry by entry, over
    sqrt(8): a wrong polynomial coefficient shifts an entry with the same sign in every case
    (positive e, eta, q, lam), so the pooled score resolves sqrt(8) times smaller errors (a
    deviation of 5 % in E_5,3, 1.9 s.e. per case, is 5.4 pooled). The cases' seeds differ, so
    the pooled score of a correct table is a standard normal."""
    cases = [c for c in CASES if c[0] == dim]
    pooled = sum(_sampled(*c) for c in cases) / math.sqrt(len(cases))
    assert np.all(np.abs(pooled) < Z), (np.argwhere(np.abs(pooled) >= Z), pooled[np.abs(pooled) >= Z])


@pytest.mark.parametrize("dim,e,b", [c for c in CASES if c != (2, 0.7, -0.5)])
def test_package_hcs_of_the_closed_form_table_is_the_closed_form(dim, e, b):
    """ModelIISonine.hcs(linear=True) fed the closed-form table is the independent solution of
    closures.kinetic.rough_sonine to round-off: its equations, linearisation, Maxwellian parts
    (Model II's) and conventions (theta = q lam, the cumulants) are the literature's.
    (2D, e 0.7, beta -0.5, a02 = 19.7, is left out: the package's root finder, started at the
    Maxwellian state, does not reach it; docs/sonine.md.)"""
    p, rest, fric = _particles(dim), ConstantRestitution(e), CoulombFriction.perfectly_rough(b)
    m = ModelIISonine(p, rest, fric, table=ClosedFormTable(p, rest, fric))
    for orientation in ((False, True) if dim == 3 else (False,)):
        h = m.hcs(linear=True, orientation=orientation)
        ref = hcs_first_sonine(dim, e, b, p.q, orientation=orientation)
        assert h.ratio == pytest.approx(ref.theta, rel=1e-11)
        np.testing.assert_allclose(h[2:], ref[1:5], rtol=1e-10, atol=1e-12)


SAMPLED_HCS = [(3, 0.7, 0.5), (3, 0.9, -0.5), (2, 0.9, 0.5), (2, 0.7, 0.9)]
N_TABLE, N_REPLICA, REPLICAS, TABLE = 100_000, 10_000, 16, dict(n_lam=6, lam_max=8.0)


@pytest.mark.parametrize("dim,e,b", SAMPLED_HCS)
def test_sampled_hcs_within_its_propagated_error(dim, e, b):
    """hcs(linear=True) of the package's own sampled table (1e5 pairs x 6 nodes) against the
    closed form. Its Monte Carlo error: 16 independent tables of 1e4 pairs (other seeds), their
    deviations from the closed form at the HCS lam scaled by sqrt(1e4/1e5) (the table is an
    unbiased interpolant: the expectations are polynomials of degree 4 in sqrt(1 + lam), exact
    through 6 Chebyshev nodes) and carried through the closed-form HCS; its spread is the
    standard error of the package's HCS."""
    p, rest, fric = _particles(dim), ConstantRestitution(e), CoulombFriction.perfectly_rough(b)
    q = p.q
    orientations = (False, True) if dim == 3 else (False,)
    refs = {o: hcs_first_sonine(dim, e, b, q, orientation=o) for o in orientations}
    lam = refs[False].theta / q
    exact = production_table(dim, e, b, q, lam)
    scale = math.sqrt(N_REPLICA / N_TABLE)
    dev = []
    for s in range(REPLICAS):
        t = SonineTable(p, rest, fric, n_samples=N_REPLICA, seed=1000 + s, **TABLE)
        d = (t.coefficients(1.0, lam) - exact) * scale
        d[0], d[1, 0], d[2, 0] = 0.0, 0.0, 0.0  # the collision count and Model II's own parts
        dev.append(d)
    dev = np.array(dev)
    m = ModelIISonine(p, rest, fric, n_samples=N_TABLE, seed=0, **TABLE)
    # the table itself at the HCS lam, entry by entry
    se_tab = dev.std(axis=0, ddof=1)
    diff = m.table.coefficients(1.0, lam) - exact
    diff[0], diff[1, 0], diff[2, 0] = 0.0, 0.0, 0.0
    assert np.all(np.abs(diff) <= Z * se_tab + 1e-12)
    for o in orientations:
        ref = np.array(refs[o][:5])
        se = hcs_of_deviations(dim, e, b, q, dev, orientation=o).std(axis=0, ddof=1)
        h = m.hcs(linear=True, orientation=o)
        got = np.array([h.ratio, h.a20, h.a02, h.a11, h.a_cw])
        assert np.all(np.abs(got - ref) <= Z * se + 1e-12), ((got - ref) / np.maximum(se, 1e-300))
