"""Monte Carlo collision integrals against the exact results they must reproduce.

References are implemented here, independently of the package's closures: the frictionless
limits, the Maxwell-averaged e(v) factor of Eqs. (26), (27)/(A5), and the closed forms
(19), (20) (3D) and (22), (23) (2D, Theta_R per rotational degree of freedom).
All comparisons are within 4 standard errors of the (seeded, reproducible) estimate.
"""

import itertools
import math

import pytest

from kinetic_helpers import gamma_mc

N_GRID = 600_000  # per case: ~0.15 % relative s.e. on Gamma_T; 108 cases in ~15 s
N_FINE = 2_000_000
Z = 4.0
E0, A, VA = 0.9, 0.4, math.sqrt(0.02)  # paper's steel fit, SI (Va^2 = 200 cm^2/s^2)


def _angles(q, e, mu, beta0, lam):
    eta0 = (1.0 + beta0) * q / (2.0 * (1.0 + q))
    tan_c = mu * (1.0 + e) * (1.0 + q) / (q * (1.0 + beta0))
    return eta0, tan_c, math.sqrt(lam + 1.0) / tan_c


def closed_form_3d(q, e, mu, beta0, lam):
    """Eqs. (19), (20): (Gamma_T/K, Gamma_R/K)."""
    eta0, _, s = _angles(q, e, mu, beta0, lam)
    a = 0.5 * (math.atan(s) / s + 1.0 / (s * s + 1.0))
    gt = -12.0 * (1.0 - e * e) - 48.0 * eta0 * (a - (lam + 1.0) * eta0 / (s * s + 1.0))
    gr = -48.0 * eta0 * (a * lam - (lam + 1.0) * eta0 / (q * (s * s + 1.0)))
    return gt, gr


def closed_form_2d(q, e, mu, beta0, lam):
    """Eqs. (22), (23): (Gamma_T/K, Gamma_R/K)."""
    eta0, tan_c, s = _angles(q, e, mu, beta0, lam)
    p = (1.0 + s * s) ** 1.5
    x = 1.0 - (1.0 + 1.5 * s * s) / p
    gt = -4.0 * (1.0 - e * e) - 16.0 * (eta0 / 2.0 * (1.0 + s * s) / p
                                        - eta0 ** 2 / 2.0 * (1.0 + lam) / p
                                        - eta0 ** 2 * tan_c ** 2 * x)
    gr = -16.0 * (lam * eta0 / 2.0 * (1.0 + s * s) / p
                  - eta0 ** 2 / (2.0 * q) * (1.0 + lam) / p
                  - eta0 ** 2 * tan_c ** 2 / q * x)
    return gt, gr


def closed_form(dim, *args):
    return (closed_form_3d if dim == 3 else closed_form_2d)(*args)


def normal_factor(theta):
    """Maxwell average of 1 - e(v)^2 in Eqs. (26), (27), theta in m^2/s^2."""
    va2 = VA * VA
    return 1.0 - E0 ** 2 + A * E0 ** 2 * va2 ** 2 * (
        2.0 / (4.0 * theta + va2) ** 2 - A / (8.0 * theta + va2) ** 2)


def c_of(dim):
    return 12.0 if dim == 3 else 4.0


def assert_within(est, se, ref, what):
    assert abs(est - ref) <= Z * se, (
        f"{what}: MC {est:.6g} +- {se:.2g} vs reference {ref:.6g} "
        f"({(est - ref) / se:+.1f} s.e., {100 * (est / ref - 1):+.3f} %)")


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("e", [0.5, 0.9, 1.0])
@pytest.mark.parametrize("sampling", ["rate", "weighted"])
@pytest.mark.parametrize("mu,beta0,lam", [(0.0, 0.5, 1.0), (0.8, -1.0, 0.3)])
def test_frictionless_limit(dim, e, sampling, mu, beta0, lam):
    r = gamma_mc(dim, 0.4, mu=mu, beta0=beta0, lam=lam, e=e, n_samples=N_GRID, seed=11,
                 sampling=sampling)
    if e == 1.0:
        assert abs(r.gamma_T) < 1e-12  # elastic and smooth: energy conserved to round-off
    else:
        assert_within(r.gamma_T, r.se_T, -c_of(dim) * (1.0 - e * e), "frictionless Gamma_T/K")
        assert r.se_T < 3e-3 * c_of(dim) * (1.0 - e * e)  # and the test has power
    assert r.gamma_R == 0.0


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("theta", [1e-4, 1e-3, 5e-3, 5e-2])
@pytest.mark.parametrize("exact", [False, True])
def test_velocity_dependent_normal_factor(dim, theta, exact):
    r = gamma_mc(dim, 0.4, mu=0.0, beta0=0.1, lam=0.5, e0=E0, A=A, Va=VA, theta_T=theta,
                 exact=exact, n_samples=N_FINE, seed=int(1e6 * theta) + dim)
    assert_within(r.gamma_T, r.se_T, -c_of(dim) * normal_factor(theta),
                  f"e(v) normal factor, theta={theta}")


GRID = list(itertools.product((3, 2), (0.5, 0.9), (0.1, 0.6, 5.0), (-0.5, 0.1, 0.9),
                              (0.0, 0.5, 2.0)))


@pytest.mark.parametrize("i,case", list(enumerate(GRID)),
                         ids=[f"{d}D-e{e}-mu{m}-b{b}-lam{lam}" for d, e, m, b, lam in GRID])
def test_closed_forms(i, case):
    dim, e, mu, beta0, lam = case
    q = 0.4 if dim == 3 else 0.5
    r = gamma_mc(dim, q, mu=mu, beta0=beta0, lam=lam, e=e, n_samples=N_GRID, seed=1000 + i)
    gt, gr = closed_form(dim, q, e, mu, beta0, lam)
    assert_within(r.gamma_T, r.se_T, gt, f"Gamma_T/K {case}")
    assert_within(r.gamma_R, r.se_R, gr, f"Gamma_R/K {case}")


@pytest.mark.parametrize("dim,q", [(2, 0.4), (3, 2.0 / 3.0), (2, 1.0)])
def test_closed_forms_other_q(dim, q):
    """The experiment (a monolayer of steel spheres: 2D, q = 0.4) and the extreme q."""
    e, mu, beta0, lam = 0.9, 0.6, 0.1, 0.8
    r = gamma_mc(dim, q, mu=mu, beta0=beta0, lam=lam, e=e, n_samples=N_FINE, seed=5)
    gt, gr = closed_form(dim, q, e, mu, beta0, lam)
    assert_within(r.gamma_T, r.se_T, gt, "Gamma_T/K")
    assert_within(r.gamma_R, r.se_R, gr, "Gamma_R/K")


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("theta", [1e-4, 1e-2])
def test_paper_approximation_is_eqs_26_27(dim, theta):
    """exact=False: e(v) in the normal term, e0 in theta_c and beta_f, i.e. Eqs. (26), (27)."""
    q, mu, beta0, lam = 0.4, 0.6, 0.1, 0.5
    r = gamma_mc(dim, q, mu=mu, beta0=beta0, lam=lam, e0=E0, A=A, Va=VA, theta_T=theta,
                 exact=False, n_samples=N_FINE, seed=3)
    gt0, gr0 = closed_form(dim, q, E0, mu, beta0, lam)
    gt = gt0 + c_of(dim) * (1.0 - E0 ** 2) - c_of(dim) * normal_factor(theta)
    assert_within(r.gamma_T, r.se_T, gt, "Eq. 26/27 Gamma_T/K")
    assert_within(r.gamma_R, r.se_R, gr0, "Gamma_R/K (paper: unchanged by e(v))")


def test_exact_e_of_v_differs_from_the_paper_with_friction():
    """Per-collision e(v) in the sliding cap changes Gamma_R at low temperature (docs/design.md 3)."""
    kw = dict(mu=0.1, beta0=0.1, lam=0.0, e0=E0, A=A, Va=VA, theta_T=1e-4, n_samples=N_FINE)
    p = gamma_mc(3, 0.4, exact=False, seed=1, **kw)
    x = gamma_mc(3, 0.4, exact=True, seed=1, **kw)
    assert abs(p.gamma_R - x.gamma_R) > 20 * math.hypot(p.se_R, x.se_R)
    assert abs(p.gamma_T - x.gamma_T) > 20 * math.hypot(p.se_T, x.se_T)


def test_seeded_and_reproducible():
    kw = dict(mu=0.6, beta0=0.1, lam=0.5, e=0.9, n_samples=100_000)
    a, b = gamma_mc(2, 0.4, seed=42, **kw), gamma_mc(2, 0.4, seed=42, **kw)
    c = gamma_mc(2, 0.4, seed=43, **kw)
    assert a == b
    assert a.gamma_T != c.gamma_T


@pytest.mark.parametrize("kw,name", [
    (dict(e=1.5), "e \\(normal"), (dict(mu=-1.0), "mu"), (dict(beta0=2.0), "beta0"),
    (dict(q=0.9), "q"), (dict(lam=-0.1), "lam"), (dict(sampling="x"), "sampling"),
    (dict(e=None, e0=0.9, A=0.4, Va=0.1), "theta_t"), (dict(dim=4), "dim"),
    (dict(n_samples=1), "n_samples"),
])
def test_invalid_parameters_raise(kw, name):
    p = dict(dim=3, q=0.4, mu=0.5, beta0=0.1, lam=0.5, e=0.9, n_samples=10)
    p.update(kw)
    dim, q = p.pop("dim"), p.pop("q")
    with pytest.raises(ValueError, match=name):
        gamma_mc(dim, q, **p)
